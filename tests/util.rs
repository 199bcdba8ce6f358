//! Shared helpers of the integration tests.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use helisim::case::Case;

/// The repository root.
pub fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The case file of `robot` (thesis name, `B3*` allowed) in `set`.
pub fn case_path(set: &str, robot: &str) -> PathBuf {
    repo().join("cases").join(set).join(format!("{}.toml", robot.replace('*', "star")))
}

/// Load a checked-in thesis case.
pub fn load(set: &str, robot: &str) -> Case {
    let p = case_path(set, robot);
    Case::load(&p).unwrap_or_else(|e| panic!("{e}"))
}

/// Relative difference `(a - b) / b`.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b) / b
}

/// Run the helisim binary.
pub fn helisim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_helisim")).args(args).current_dir(repo()).output().expect("helisim runs")
}

/// A fresh, empty temporary folder, removed when dropped.
pub fn tempdir() -> tempfile::TempDir {
    tempfile::tempdir().expect("temp dir")
}

/// A valid minimal case file text, for the bad-input tests to break one field of.
pub const MINIMAL_CASE: &str = r#"
[case]
name = "T1"

[fluid]
frequency = 2.0

[channel]
radius = 1.8

[tail]
amplitude = 0.2
wavelength = 1.6
"#;
