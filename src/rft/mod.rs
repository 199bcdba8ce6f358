//! Resistive force theory (thesis chapter 3): a 6-DOF model of the swimmer in which the tail is a
//! slender filament with local drag coefficients and the body a spheroid.
//!
//! - [`coefficients`]: Lighthill's and Lauga's resistive coefficients;
//! - [`resistance`]: 6x6 resistance matrices of the tail and the body;
//! - [`swimmer`]: the force- and torque-free swimming state (the thesis' eq 3.76), in a `thesis`
//!   variant that reproduces its tables and a physically `corrected` one;
//! - [`trajectory`]: the lab-frame path by quaternion integration.
//!
//! The derivations, the reproduction of the thesis' tables and the differences between the
//! variants are in `docs/methods/rft.md`.

pub mod coefficients;
pub mod resistance;
pub mod swimmer;
pub mod trajectory;

pub use swimmer::{solve, RftError, RftOptions, RftSolution};
