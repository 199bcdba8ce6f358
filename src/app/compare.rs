//! `helisim compare`: result records side by side with reference tables: markdown and CSV
//! tables with relative differences, and plots.

use std::path::{Path, PathBuf};

use super::{Error, Result};
use crate::compare::{self, Source};
use crate::record::Summary;
use crate::reference::Table;

/// A results file's summaries, in file order.
pub fn read_results(path: &Path) -> Result<Vec<Summary>> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::Input(format!("{}: {e}", path.display())))?;
    let records = crate::record::parse_json_lines(&text, &path.display().to_string()).map_err(Error::Input)?;
    if records.is_empty() {
        return Err(Error::Input(format!("{}: no result records (an empty results file)", path.display())));
    }
    Ok(records)
}

/// A reference table: a CSV file, or a built-in table's name.
pub fn reference_table(r: &str) -> Result<Table> {
    if Path::new(r).exists() {
        let text = std::fs::read_to_string(r).map_err(|e| Error::Input(format!("{r}: {e}")))?;
        let stem = Path::new(r).file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        Table::parse(&stem, &text).map_err(|e| Error::Input(e.to_string()))
    } else {
        Table::builtin(r).map_err(|e| Error::Input(e.to_string()))
    }
}

/// The files `compare` writes.
#[derive(Debug, Clone, PartialEq)]
pub struct CompareFiles {
    /// The markdown tables.
    pub markdown: PathBuf,
    /// The long-form CSV.
    pub csv: PathBuf,
    /// The plots (SVG and PNG).
    pub plots: Vec<PathBuf>,
}

/// Compare the records of `results` (each a JSON-lines file) with `references`, writing into
/// `out`. Every input series is kept: two files with the same model and preset are labelled by
/// their file names.
pub fn compare(results: &[PathBuf], references: &[String], out: &Path, title: &str) -> Result<(String, CompareFiles)> {
    super::check_output_folder(out)?;
    let mut inputs = Vec::new();
    for p in results {
        inputs.push((p.clone(), read_results(p)?));
    }
    let mut sources = compare::sources_from_result_files(&inputs);
    for r in references {
        let table = reference_table(r)?;
        let s = compare::sources_from_table(&table).map_err(|e| Error::Input(e.to_string()))?;
        if s.is_empty() {
            return Err(Error::Input(format!("{r}: not a recognised reference table (experiments, rft or comsol)")));
        }
        sources.extend(s);
    }
    let rep = compare::report(title, &sources);
    write_report(&rep, out).map(|files| (rep.markdown.clone(), files))
}

/// Write a report's files into `out`.
pub fn write_report(rep: &compare::Report, out: &Path) -> Result<CompareFiles> {
    let markdown = out.join("comparison.md");
    crate::output::write_atomic(&markdown, rep.markdown.as_bytes())?;
    let csv = out.join("comparison.csv");
    crate::output::write_atomic(&csv, &rep.csv)?;
    let mut plots = Vec::new();
    for plot in &rep.plots {
        let svg = out.join("plots").join(format!("{}.svg", plot.name));
        crate::output::write_atomic(&svg, plot.chart.svg().map_err(Error::Compute)?.as_bytes())?;
        let png = out.join("plots").join(format!("{}.png", plot.name));
        plot.chart.write_png(&png).map_err(Error::Compute)?;
        plots.extend([svg, png]);
    }
    Ok(CompareFiles { markdown, csv, plots })
}

/// The sources of result files, for callers that have them in memory.
pub fn sources(inputs: &[(PathBuf, Vec<Summary>)]) -> Vec<Source> {
    compare::sources_from_result_files(inputs)
}
