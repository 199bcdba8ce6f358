//! Geometry and (in later work) graded quadratic tetrahedral meshes for helical swimmers in
//! circular channels.
//!
//! This crate owns the *shape* of the problem: the helical centre line of the tail with its
//! amplitude envelope ([`helix`]). Both the resistive-force-theory model and the mesh generator
//! read the tail from here, so that the two can never disagree about where the filament is.
//!
//! Conventions (DESIGN.md section 3): `x` is the swimmer axis pointing forward (tail to nose),
//! the rear face of the body is at `x = 0`, the tail runs from the joint back to `x = -L`.

pub mod bisection;
pub mod carving;
pub mod closed_elements;
pub mod coarsening;
pub mod flips;
pub mod geometry;
pub mod gmsh;
pub mod helix;
pub mod refill;

pub use helix::{Envelope, Handedness, Helix, HelixError};
pub mod mesh;
pub mod p2;
pub mod prism;
pub mod quadrature;
pub mod shell;
pub mod smoothing;
pub mod structured;
pub mod swimmer;
pub mod tube;

pub use mesh::{BoundaryFace, Marker, MeshError, MeshQuality, TetMesh};
