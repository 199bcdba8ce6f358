//! The thesis' CFD method: transient Navier–Stokes on a mesh deformed by a prescribed motion
//! (arbitrary Lagrangian–Eulerian), with the swimmer's 2-DOF rigid-body motion solved
//! implicitly with the flow (`docs/methods/ale.md`).
//!
//! - [`motion`]: the thesis' mesh motion (accordion, tail envelope, travelling wave) and a rigid
//!   rotation mode;
//! - [`navier_stokes`]: the matrices of one implicit step on the current mesh;
//! - [`transient`]: the time stepping, the swimmer coupling and the preconditioned solves;
//! - [`swimmer`]: the thesis' robots: reference mesh, motion, inertia, samples and statistics.

pub mod motion;
pub mod navier_stokes;
pub mod output;
pub mod swimmer;
pub mod transient;

pub use motion::{Accordion, MeshMotion, MotionKind, WallMap};
pub use transient::{AleFlow, AleSettings, AleState, FreeSwimmer, Motion, Scheme, StepReport};
