//! One-dimensional quadrature of the resistive-force-theory integrals: the Gauss-Legendre rules
//! of [`meshing::quadrature`], where every quadrature rule of the project lives.

pub use meshing::quadrature::{gauss_legendre, gauss_legendre_nodes};
