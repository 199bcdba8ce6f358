//! The finite-element core: Taylor–Hood (P2 velocity / P1 pressure) Stokes flow on curved
//! isoparametric tetrahedra (`docs/methods/fem.md`).
//!
//! - [`taylor_hood`]: the degrees of freedom;
//! - [`element`]: element matrices of the viscous and divergence blocks;
//! - [`assembly`]: the global sparse matrix, pattern built once, values assembled in parallel;
//! - [`solver`]: sparse LDL^T with reused symbolic analysis and iterative refinement;
//! - [`stokes`]: boundary conditions, solution, forces, torques and flow rates.

pub mod assembly;
pub mod element;
pub mod krylov;
pub mod mobility;
pub mod ordering;
pub mod solver;
pub mod stokes;
pub mod taylor_hood;
pub mod vector_state;

pub use stokes::{Stokes, StokesSolution};
pub use taylor_hood::TaylorHood;
