//! `helisim sweep`: many `run`s, resumable, continuing past failures.
//!
//! Each case gets its own result folder, `DIR/<set>/<robot>` (a batch whose cases would share one
//! is refused before anything runs). A case is skipped only when its folder holds a complete
//! result ([`crate::output::Completion`]) whose fingerprint is the one this case would have now
//! ([`crate::fingerprint`]): a result of other settings, or an interrupted one, is recomputed, and
//! the terminal says why. With [`Executor::Subprocess`] every case runs in a process of its own,
//! so that nothing one case does (a crash, an abort on memory) can end the batch.
//!
//! Writes `DIR/summary.csv` (one row per case with a complete result, [`SummaryRow`] plus a
//! column per varied key of a grid) and `DIR/results.jsonl` (their records, for `compare`).

use std::io::BufRead;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use super::run::{RunOptions, SummaryRow};
use super::{Error, Result};
use crate::case::Case;
use crate::output::{Completion, ResultState};
use crate::record::RunRecord;

/// How each case is run.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Executor {
    /// In this process, on a rayon pool of its share of the threads.
    InProcess,
    /// As `helisim run` in a child process of this binary.
    Subprocess(PathBuf),
}

/// One case of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepCase {
    /// The case file it came from (for messages).
    pub source: PathBuf,
    /// The case, with every override applied.
    pub case: Case,
    /// Values of the varied keys of a grid (`tail.amplitude`, `0.15`), for `summary.csv`.
    pub varied: Vec<(String, String)>,
}

/// How a sweep runs.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SweepOptions {
    /// Cases side by side.
    pub jobs: usize,
    /// In this process or in child processes.
    pub executor: Executor,
}

/// A case that failed, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Failure {
    /// The case file.
    pub source: PathBuf,
    /// The error.
    pub message: String,
}

/// What a sweep did.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepOutcome {
    /// Cases computed now.
    pub ran: usize,
    /// Cases skipped with a complete result of the same fingerprint.
    pub skipped: usize,
    /// Cases recomputed because their folder held another result or an incomplete one.
    pub recomputed: usize,
    /// Cases that failed.
    pub failed: Vec<Failure>,
    /// The record of every case with a complete result, in case order.
    pub records: Vec<RunRecord>,
    /// Wall time, s.
    pub seconds: f64,
}

/// Where a case's results go: `out/<set>/<robot>` (`*` spelled `star`, [`super::grid::file_stem`]).
pub fn result_dir(out: &Path, case: &Case) -> PathBuf {
    out.join(case.case.set.as_str()).join(super::grid::file_stem(&case.case.name))
}

/// Refuse a batch in which two cases would write into one folder (exit status 2).
pub fn check_unique(cases: &[SweepCase], out: &Path) -> Result<()> {
    let mut seen: std::collections::BTreeMap<PathBuf, &Path> = std::collections::BTreeMap::new();
    for c in cases {
        let dir = result_dir(out, &c.case);
        if let Some(other) = seen.insert(dir.clone(), &c.source) {
            return Err(Error::Input(format!(
                "{} and {} would both write into {} (same case.set and case.name): rename one",
                other.display(),
                c.source.display(),
                dir.display()
            )));
        }
    }
    Ok(())
}

/// Work of a case in meshes and factorisations, for the schedule and the progress estimate.
fn cost(c: &Case) -> usize {
    super::run::phases(c).len()
}

/// Run every case of `cases` into `out` (see the module docs).
pub fn sweep(cases: &[SweepCase], out: &Path, opts: &SweepOptions) -> Result<SweepOutcome> {
    let t0 = Instant::now();
    super::check_output_folder(out)?;
    check_unique(cases, out)?;
    let fingerprints: Vec<String> =
        cases.iter().map(|c| crate::fingerprint::of_case(&c.case, "run")).collect::<std::result::Result<_, _>>()?;
    let mut todo = Vec::new();
    let (mut skipped, mut recomputed) = (0, 0);
    for (k, c) in cases.iter().enumerate() {
        let dir = result_dir(out, &c.case);
        let name = format!("{} {}", c.case.case.set.as_str(), c.case.case.name);
        match Completion::check(&dir) {
            ResultState::Complete(fp) if fp == fingerprints[k] => {
                log::info!("== {name}: complete result of the same settings in {}, skipped", dir.display());
                skipped += 1;
                continue;
            }
            ResultState::Complete(fp) => {
                log::info!(
                    "== {name}: the result in {} was computed with other settings (fingerprint {fp}, now {}); recomputing",
                    dir.display(),
                    fingerprints[k]
                );
                recomputed += 1;
            }
            ResultState::Damaged(why) => {
                log::info!("== {name}: the result in {} is incomplete ({why}); recomputing", dir.display());
                recomputed += 1;
            }
            ResultState::Absent => {}
        }
        todo.push(k);
    }
    if opts.jobs > 1 {
        todo.sort_by_key(|&k| std::cmp::Reverse(cost(&cases[k].case)));
    }
    let total: usize = todo.iter().map(|&k| cost(&cases[k].case)).sum();
    let bar = super::progress::bar(total as u64, "phase solves");
    let done = AtomicUsize::new(0);
    let threads = (rayon::current_num_threads() / opts.jobs.max(1)).max(1);
    let started = AtomicUsize::new(0);
    let outcomes = crate::side_by_side::run(todo.len(), opts.jobs, |i| {
        let c = &cases[todo[i]];
        let n = started.fetch_add(1, Ordering::SeqCst) + 1;
        let name = format!("{} {}", c.case.case.set.as_str(), c.case.case.name);
        log::info!("== [{n}/{}] {name}", todo.len());
        bar.set_message(name.clone());
        let tag = if opts.jobs > 1 { format!("{name}: ") } else { String::new() };
        let dir = result_dir(out, &c.case);
        let result = match &opts.executor {
            Executor::InProcess => run_in_process(&c.case, &dir, &tag),
            Executor::Subprocess(exe) => run_in_child(exe, &c.case, &dir, &tag, threads),
        };
        let finished = done.fetch_add(cost(&c.case), Ordering::SeqCst) + cost(&c.case);
        bar.set_position(finished as u64);
        result.map_err(|message| {
            log::error!("{tag}{name} failed: {message}");
            Failure { source: c.source.clone(), message }
        })
    })
    .map_err(|e| Error::Compute(format!("thread pool: {e}")))?;
    bar.finish_and_clear();
    let ran = outcomes.iter().filter(|o| o.is_ok()).count();
    let failed: Vec<Failure> = outcomes.into_iter().filter_map(|o| o.err()).collect();
    let mut records = Vec::new();
    let mut varied = Vec::new();
    for (k, c) in cases.iter().enumerate() {
        let dir = result_dir(out, &c.case);
        if Completion::check(&dir) != ResultState::Complete(fingerprints[k].clone()) {
            continue;
        }
        let file = dir.join("result.json");
        let text = std::fs::read_to_string(&file).map_err(|e| crate::output::IoError::new(&file, e))?;
        let rec: RunRecord =
            serde_json::from_str(text.trim()).map_err(|e| Error::Compute(format!("{}: {e}", file.display())))?;
        records.push(rec);
        varied.push(c.varied.clone());
    }
    crate::output::write_atomic(&out.join("summary.csv"), &summary_csv(&records, &varied))?;
    let jsonl: String = records.iter().map(|r| serde_json::to_string(r).expect("a record serialises") + "\n").collect();
    crate::output::write_atomic(&out.join("results.jsonl"), jsonl.as_bytes())?;
    Ok(SweepOutcome { ran, skipped, recomputed, failed, records, seconds: t0.elapsed().as_secs_f64() })
}

fn run_in_process(case: &Case, dir: &Path, tag: &str) -> std::result::Result<(), String> {
    let opts = RunOptions { jobs: 1, tag: tag.to_string(), force: false };
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| super::run::run(case, dir, &opts))) {
        Ok(Ok(_)) => Ok(()),
        Ok(Err(e)) => Err(e.to_string()),
        Err(p) => Err(format!(
            "panicked: {}",
            p.downcast_ref::<String>().map(String::as_str).or(p.downcast_ref::<&str>().copied()).unwrap_or("?")
        )),
    }
}

/// `helisim run` on `case` in a child process: the case as it will run (overrides applied) is
/// written to `dir/case.toml` first; the child's log lines are relayed with `tag`.
fn run_in_child(exe: &Path, case: &Case, dir: &Path, tag: &str, threads: usize) -> std::result::Result<(), String> {
    let case_file = dir.join("case.toml");
    crate::output::write_atomic(&case_file, case.to_toml().as_bytes()).map_err(|e| e.to_string())?;
    let mut child = std::process::Command::new(exe)
        .arg("--threads")
        .arg(threads.to_string())
        .arg("run")
        .arg(&case_file)
        .arg("--out")
        .arg(dir)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .map_err(|e| format!("starting {}: {e}", exe.display()))?;
    let mut last = String::new();
    if let Some(err) = child.stderr.take() {
        for line in std::io::BufReader::new(err).lines().map_while(std::result::Result::ok) {
            if line.starts_with("error: ") {
                last = line.trim_start_matches("error: ").to_string();
            } else if let Some(w) = line.strip_prefix("warning: ") {
                log::warn!("{tag}{w}");
            } else {
                log::info!("{tag}{line}");
            }
        }
    }
    let status = child.wait().map_err(|e| e.to_string())?;
    if status.success() {
        Ok(())
    } else if last.is_empty() {
        Err(format!("helisim run ended with {status}"))
    } else {
        Err(last)
    }
}

/// `summary.csv`: the varied keys' columns, then [`SummaryRow`]'s.
pub fn summary_csv(records: &[RunRecord], varied: &[Vec<(String, String)>]) -> Vec<u8> {
    let keys: Vec<String> = varied.first().map(|v| v.iter().map(|(k, _)| k.clone()).collect()).unwrap_or_default();
    let mut w = csv::Writer::from_writer(Vec::new());
    let fields = |row: &SummaryRow| -> (Vec<String>, Vec<String>) {
        let mut tmp = csv::Writer::from_writer(Vec::new());
        tmp.serialize(row).expect("a summary row serialises");
        let bytes = tmp.into_inner().expect("writing to memory");
        let mut rd = csv::Reader::from_reader(bytes.as_slice());
        let header = rd.headers().expect("a header").iter().map(str::to_string).collect();
        let values = rd.records().next().expect("one row").expect("a row").iter().map(str::to_string).collect();
        (header, values)
    };
    for (k, r) in records.iter().enumerate() {
        let (header, values) = fields(&SummaryRow::from(r));
        if k == 0 {
            w.write_record(keys.iter().cloned().chain(header)).expect("writing to memory");
        }
        let extra = keys
            .iter()
            .map(|key| varied[k].iter().find(|(k2, _)| k2 == key).map(|(_, v)| v.clone()).unwrap_or_default());
        w.write_record(extra.chain(values)).expect("writing to memory");
    }
    if records.is_empty() {
        let (header, _) = fields(&SummaryRow::default());
        w.write_record(keys.iter().cloned().chain(header)).expect("writing to memory");
    }
    w.into_inner().expect("writing to memory")
}
