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

/// A thesis case made cheap: B3 of `set` (B3* in channel 2) at the coarse preset in a 12-long channel, without VTK,
/// and `fields` set on top ([`with_fields`]); it runs in a few seconds. Its numbers are not the
/// thesis' (the channel is short): the tests that use it compare runs with each other.
pub fn cheap_case(set: &str, fields: &[(&str, &str)]) -> String {
    let robot = if set.starts_with("channel2") { "B3*" } else { "B3" };
    let text = std::fs::read_to_string(case_path(set, robot)).unwrap();
    let mut all = vec![("mesh.preset", "\"coarse\""), ("channel.length", "12.0"), ("output.vtk", "false")];
    all.extend_from_slice(fields);
    with_fields(&text, &all)
}

/// [`cheap_case`] of channel 1's centre set written to `dir/B3.toml`.
pub fn write_cheap_case(dir: &Path) -> PathBuf {
    let p = dir.join("B3.toml");
    std::fs::write(&p, cheap_case("channel1-center", &[])).unwrap();
    p
}

/// `text` (a case file) with each `(key, value)` set: a dotted key and a TOML value as written
/// in a file (`("mesh.tail_size", "0.2")`, `("case.name", "\"B4\"")`).
pub fn with_fields(text: &str, fields: &[(&str, &str)]) -> String {
    let mut doc: toml_edit::DocumentMut = text.parse().expect("a valid TOML case file");
    for (key, value) in fields {
        let (section, name) = key.rsplit_once('.').expect("a dotted key");
        let mut table = doc.as_table_mut();
        for part in section.split('.') {
            table = table.entry(part).or_insert_with(toml_edit::table).as_table_mut().expect("a section is a table");
        }
        table[name] = toml_edit::value(value.parse::<toml_edit::Value>().expect("a TOML value"));
    }
    doc.to_string()
}
