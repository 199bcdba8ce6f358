//! The workflows behind the command line, callable from Rust and testable without a subprocess:
//! one module per command. Each takes validated cases and options, writes its outputs (complete
//! or absent, [`crate::output`]) and returns its typed record ([`crate::record`]).
//!
//! Progress goes to the `log` facade (`info` for progress lines, `warn` for warnings, which the
//! records also collect, `debug` for diagnostics) and to `indicatif` bars ([`progress`]); the
//! binary decides where they show.

pub mod ale;
pub mod benchmark;
pub mod compare;
pub mod grid;
pub mod memory;
pub mod mesh;
pub mod progress;
pub mod rft;
pub mod run;
pub mod sweep;
pub mod trajectory;

use std::path::Path;

use crate::case::CaseError;
use crate::output::IoError;

/// Why a workflow failed; [`Error::exit_code`] is the command line's exit status.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A case file or a command-line override is invalid (exit status 2).
    #[error(transparent)]
    Case(#[from] CaseError),
    /// Other bad input: an unknown set or reference table, an unusable output folder, a
    /// malformed mesh or results file (exit status 2).
    #[error("{0}")]
    Input(String),
    /// Reading or writing a file failed while computing (exit status 1).
    #[error(transparent)]
    Io(#[from] IoError),
    /// A computation failed (exit status 1).
    #[error("{0}")]
    Compute(String),
}

impl Error {
    /// 2 for bad input, 1 for a failed computation.
    pub fn exit_code(&self) -> u8 {
        match self {
            Error::Case(_) | Error::Input(_) => 2,
            Error::Io(_) | Error::Compute(_) => 1,
        }
    }
}

/// A workflow's result.
pub type Result<T> = std::result::Result<T, Error>;

/// Check before computing that `dir` can be created and written: a file in its place, or a
/// folder without write permission, is bad input. Leaves no folder behind that was not there.
pub fn check_output_folder(dir: &Path) -> Result<()> {
    let bad = |why: String| Error::Input(format!("output folder {}: {why}", dir.display()));
    if dir.exists() && !dir.is_dir() {
        return Err(bad("exists and is not a folder".into()));
    }
    // The folders this check makes, to be removed again.
    let mut made = Vec::new();
    let mut p = dir.to_path_buf();
    while !p.as_os_str().is_empty() && !p.exists() {
        made.push(p.clone());
        match p.parent() {
            Some(q) => p = q.to_path_buf(),
            None => break,
        }
    }
    // The probe file is removed when it is dropped, at the end of this statement.
    let result = std::fs::create_dir_all(dir).map_err(|e| bad(e.to_string())).and_then(|_| {
        tempfile::Builder::new().prefix(".helisim-probe-").tempfile_in(dir).map(drop).map_err(|e| bad(e.to_string()))
    });
    for m in made {
        let _ = std::fs::remove_dir(m);
    }
    result
}

/// `helisim cases`: write the thesis' case files into `out` (one folder per set). A folder that
/// already holds case files is refused unless `force` (the shipped `cases/` is not overwritten
/// by accident). Returns how many were written.
pub fn cases(out: &Path, force: bool) -> Result<usize> {
    let cases = crate::catalogue::thesis_cases().map_err(|e| Error::Compute(e.to_string()))?;
    if !force {
        if let Ok(found) = crate::case::collect_case_files(&[out.to_path_buf()]) {
            if !found.is_empty() {
                return Err(Error::Input(format!(
                    "{} already holds {} case files; pass --force to overwrite them",
                    out.display(),
                    found.len()
                )));
            }
        }
    }
    check_output_folder(out)?;
    for c in &cases {
        let p = out.join(c.case.set.as_str()).join(crate::catalogue::file_name(c));
        crate::output::write_atomic(&p, crate::catalogue::render(c).as_bytes())?;
    }
    Ok(cases.len())
}

/// What `helisim check` found.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckReport {
    /// One line per case file: which commands take it, and why the others refuse it.
    pub text: String,
    /// Case files read.
    pub files: usize,
    /// Case files refused by at least one command.
    pub refused: usize,
}

/// `helisim check`: every case file against every command (`rft`, `mesh`, `run`, `ale`). A file
/// that does not parse is an error; one that some command refuses is listed with the reason.
pub fn check(inputs: &[std::path::PathBuf]) -> Result<CheckReport> {
    use crate::case::{Case, Uses};
    let files = crate::case::collect_case_files(inputs)?;
    if files.is_empty() {
        return Err(Error::Input(format!(
            "{}: no .toml case files found",
            inputs.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ")
        )));
    }
    let mut text = String::new();
    let mut refused = 0;
    for f in &files {
        let p = f.display().to_string();
        let body = std::fs::read_to_string(f).map_err(|e| Error::Input(format!("{p}: {e}")))?;
        let case = Case::parse(&body, &p)?;
        let mut ok = Vec::new();
        let mut bad = Vec::new();
        for (name, uses) in
            [("rft", Uses::RFT), ("mesh", Uses::MESH), ("run", Uses::RUN.or(Uses::MESH)), ("ale", Uses::ALE)]
        {
            match case.validate_for(uses) {
                Ok(()) => ok.push(name),
                Err(e) => {
                    // Every error names this file once, at the start of the line.
                    let line = e.with_path(&p).to_string();
                    bad.push(format!("{name}: {}", line.trim_start_matches(&format!("{p}: "))))
                }
            }
        }
        if bad.is_empty() {
            text += &format!("{p}: valid for rft, mesh, run and ale\n");
        } else {
            refused += 1;
            let takes = if ok.is_empty() {
                "refused by every command".to_string()
            } else {
                format!("valid for {}", ok.join(", "))
            };
            text += &format!("{p}: {takes}; refused by {}\n", bad.join("; "));
        }
        for w in case.warnings_for(Uses::ALL) {
            text += &format!("  warning: {w}\n");
        }
    }
    let n = files.len();
    text += &format!("{n} case file{} checked, {refused} refused by some command", if n == 1 { "" } else { "s" });
    Ok(CheckReport { text, files: n, refused })
}
