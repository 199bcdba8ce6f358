//! Stage 1 of the swimmer mesher: the graded background lattice. Newest-vertex bisection of a
//! Kuhn triangulation, refined by the size field around the swimmer ([`bisection`]).

pub mod bisection;
