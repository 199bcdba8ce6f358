//! helisim: finite-element CFD and resistive-force theory for helical swimmers in circular
//! channels at low Reynolds number.
//!
//! The crate is organised by concept:
//! - [`case`]: TOML case files, their validation;
//! - [`rft`]: the resistive-force-theory model;
//! - [`reference`]: the thesis' data tables (embedded);
//! - [`catalogue`]: the thesis' robots as case files;
//! - [`record`]: the result record every model writes;
//! - [`compare`] and [`plot`]: side-by-side tables and SVG plots;
//! - [`atomic`]: writing files without leaving half-written results;
//! - [`richardson`]: observed order and extrapolated value of a mesh sequence;
//! - [`side_by_side`]: independent solves at once, each on its share of the cores.

pub mod ale;
pub mod app;
pub mod case;
pub mod catalogue;
pub mod compare;
pub mod fem;
pub mod fingerprint;
pub mod output;
pub mod plot;
pub mod quadrature;
pub mod record;
pub mod reference;
pub mod rft;
pub mod richardson;
pub mod side_by_side;
pub mod swimming;
pub mod validation;
pub mod vtk;
