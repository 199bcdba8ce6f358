//! The geometry of a helical swimmer in a circular channel, and its graded, curved, quadratic
//! tetrahedral meshes.
//!
//! The shape lives here, so that the resistive-force theory and the mesh generator can never
//! disagree about where the filament is: the tail's centre line with its amplitude ramp
//! ([`helix`]) and the fluid domain as signed distances with its exact volume and areas
//! ([`geometry`]). Conventions: `x` is the swimmer axis pointing forward (tail to nose), the
//! body's rear face is at `x = 0`, the tail runs from the joint back to `x = -L`; off the channel
//! axis the swimmer axis is displaced towards `-z`.
//!
//! # The mesher's pipeline
//!
//! [`swimmer::swimmer_mesh`] runs the stages in this order; each module is one stage:
//!
//! ```text
//!  case geometry ──► background ──► carving ──► markers + curved P2 ──► quality ──┬─► (refill) ──► shell ──► quality ──► TetMesh
//!  (geometry,        (bisection     (snap, cut,  (TetMesh::from_linear)  (smoothing, │   (economy     (prisms around
//!   helix)            of a Kuhn      split;                               flips,     │    fill of the   the helical
//!                     lattice)       closed                               coarsening)│    carved part)  tube)
//!                                    elements)                                       └─ isotropic mesh: no shell
//! ```
//!
//! 1. [`background`]: a Kuhn triangulation of near-cubes over the channel, bisected until every
//!    longest edge is below the size field `h(x)` (graded from the tail, body and wall).
//! 2. [`carving`]: the background cut to the fluid domain by its signed distance (isosurface
//!    stuffing); elements whose nodes all lie on the boundary are split ([`carving::closed_elements`]).
//! 3. [`mesh::TetMesh::from_linear`]: boundary markers from the nearest surface and mid-edge nodes
//!    projected onto the exact surfaces.
//! 4. [`quality`]: vertex smoothing, flips and edge removal until the dihedral angles are within
//!    8-165 degrees where the boundary allows it.
//! 5. [`refill`] (large meshes only, `MeshSizes::refill_above`): the carved part's interior
//!    stripped by edge collapse and refilled by the Delaunay kernel at its own sizes.
//! 6. [`shell`]: for the helical tube, the fluid within twice the filament radius meshed apart, as
//!    layers of prisms swept from an offset tube onto the filament ([`shell::prism`]), then joined
//!    to the carved part and polished by the quality stage again.
//! 7. [`io`]: gmsh MSH 4.1 in and out.
//!
//! # Invariants of every mesh it returns
//!
//! - conforming and watertight: every interior face is shared by two tetrahedra, every boundary
//!   face carries one of the five markers ([`mesh::markers`]);
//! - positively oriented tetrahedra with positive curved Jacobians at every quadrature point;
//! - vertices numbered before the mid-edge nodes (the P1 pressure lives on the first
//!   `n_vertices` nodes);
//! - deterministic: the same domain and sizes give the same mesh, node for node, on any number of
//!   threads.
//!
//! [`swimmer::MeshReport`] measures the targets (dihedral angles, volume and area errors against
//! [`geometry`]'s exact values, edges around the filament); [`structured`] has the simple meshes
//! (boxes, pipes, spheres) of the solver's verification problems.
//!
//! Diagnostics go to the `log` facade at the `debug` level (`helisim -v` shows them).

pub mod background;
pub mod carving;
pub mod geometry;
pub mod helix;
pub mod io;
pub mod mesh;
pub mod p2;
pub mod quadrature;
pub mod quality;
pub mod refill;
pub mod shell;
pub mod structured;
pub mod swimmer;
pub mod vec3;

pub use helix::{Envelope, Handedness, Helix, HelixError};
pub use mesh::{BoundaryFace, Marker, MeshError, MeshQuality, TetMesh};
