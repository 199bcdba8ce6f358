//! `helisim benchmark`: the thesis benchmark in one command.
//!
//! Runs every case of the thesis' CFD sets (`channel1-center` 15 robots, `channel1-offcenter`
//! 11 with the phase average, `channel2-center` 5; the shipped case files, built in) with `run`
//! through [`super::sweep`] (so it resumes by fingerprint and continues past failures), the RFT
//! of every experiment case, and compares them with the thesis' COMSOL, RFT and experimental
//! tables. Writes into its folder:
//! - `<set>/<robot>/`: each case's `run` results;
//! - `summary.csv`, `results.jsonl`: one row / record per case with a complete result;
//! - `rft.jsonl`: the RFT records of the experiment cases;
//! - `comparison.csv`: long form, one row per case, quantity and reference
//!   ([`crate::compare::ComparisonRow`]);
//! - `report.md` and a self-contained `report.html`: provenance, the sign conventions, the gap
//!   to each table in a few numbers, every table, every warning and failure, the plots;
//! - `plots/`: the comparison figures as SVG and PNG.
//!
//! With [`Slurm`] the cases are submitted as one job array (`sbatch --array`, one `helisim run`
//! per task) instead of run here; with `wait` the command blocks until the array is done
//! (`sbatch --wait`) and builds the same report, otherwise `--collect` builds it later.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::sweep::{result_dir, Executor, SweepCase, SweepOptions};
use super::{Error, Result};
use crate::case::{Case, CaseSet, Uses};
use crate::output::{Completion, ResultState};
use crate::record::RunRecord;

/// The thesis' CFD sets, the benchmark's default.
pub const CFD_SETS: [CaseSet; 3] = [CaseSet::Channel1Center, CaseSet::Channel1Offcenter, CaseSet::Channel2Center];

/// Tail phases of the off-centre cases unless `--phases` says otherwise: the phase dependence is
/// smooth and periodic, so equally spaced phases converge spectrally; B3 off the axis at the
/// coarse preset, 4 phases against 8: 0.02 % in U*, 0.003 % in Omega*, 0.01 % in Q*
/// (docs/verification.md, "The phase average").
pub const DEFAULT_PHASES: u32 = 4;

/// Slurm settings.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Slurm {
    /// `--partition`.
    pub partition: Option<String>,
    /// `--account`.
    pub account: Option<String>,
    /// `--time` per task.
    pub time_limit: Option<String>,
    /// Wait for the array (`sbatch --wait`) and build the report.
    pub wait: bool,
}

/// What to benchmark.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BenchmarkOptions {
    /// Set names (default [`CFD_SETS`]).
    pub sets: Vec<String>,
    /// Robot names (default: all).
    pub cases: Vec<String>,
    /// Case-file overrides `(key, TOML value)`: preset, phases, tail model.
    pub overrides: Vec<(String, String)>,
    /// Cases side by side (local runs).
    pub jobs: usize,
    /// Run as a Slurm job array.
    pub slurm: Option<Slurm>,
    /// Build the report from the folder's results only.
    pub collect: bool,
    /// Also the RFT of the experiment cases.
    pub rft: bool,
}

/// What the benchmark did.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchmarkOutcome {
    /// A few lines for the terminal.
    pub summary: String,
    /// Cases without a complete result (failed, or not yet run on Slurm).
    pub failed: usize,
    /// The comparison rows.
    pub rows: Vec<crate::compare::ComparisonRow>,
}

/// The benchmark's cases: the thesis' cases of `sets` (names as in [`CaseSet::as_str`]) whose
/// robot is in `names` (all if empty), with the overrides applied and validated.
pub fn select(sets: &[String], names: &[String], overrides: &[(String, String)]) -> Result<Vec<SweepCase>> {
    let known: Vec<&str> = CaseSet::THESIS.iter().map(|s| s.as_str()).collect();
    let wanted: Vec<CaseSet> = if sets.is_empty() {
        CFD_SETS.to_vec()
    } else {
        sets.iter()
            .map(|s| {
                CaseSet::THESIS.into_iter().find(|k| k.as_str() == s.trim()).ok_or_else(|| {
                    Error::Input(format!("unknown set `{s}`; the thesis' sets are {}", known.join(", ")))
                })
            })
            .collect::<Result<_>>()?
    };
    let all = crate::catalogue::thesis_cases().map_err(|e| Error::Compute(e.to_string()))?;
    let in_sets: Vec<Case> = all.into_iter().filter(|c| wanted.contains(&c.case.set)).collect();
    let mut overrides = overrides.to_vec();
    if !overrides.iter().any(|(k, _)| k == "solver.phases") {
        overrides.insert(0, ("solver.phases".into(), DEFAULT_PHASES.to_string()));
    }
    for n in names {
        if !in_sets.iter().any(|c| c.case.name == *n) {
            let mut have: Vec<&str> = in_sets.iter().map(|c| c.case.name.as_str()).collect();
            have.dedup();
            return Err(Error::Input(format!("no case `{n}` in the sets {:?}; they have {}", sets, have.join(", "))));
        }
    }
    let mut out = Vec::new();
    for mut case in in_sets.into_iter().filter(|c| names.is_empty() || names.contains(&c.case.name)) {
        let source = PathBuf::from(format!("cases/{}/{}", case.case.set.as_str(), crate::catalogue::file_name(&case)));
        let origin = format!("{} with command-line overrides", source.display());
        for (k, v) in &overrides {
            case = case.with_field(k, v, &origin)?;
        }
        case.validate_for(Uses::RUN.or(Uses::MESH)).map_err(|e| e.with_path(&origin))?;
        out.push(SweepCase { source, case, varied: Vec::new() });
    }
    Ok(out)
}

/// Run the benchmark into `out`.
pub fn benchmark(opts: &BenchmarkOptions, out: &Path) -> Result<BenchmarkOutcome> {
    let t0 = Instant::now();
    let cases = select(&opts.sets, &opts.cases, &opts.overrides)?;
    super::check_output_folder(out)?;
    super::sweep::check_unique(&cases, out)?;
    let mut sweep_failures = Vec::new();
    if !opts.collect {
        match &opts.slurm {
            None => {
                let exe =
                    std::env::current_exe().map_err(|e| Error::Compute(format!("finding helisim's binary: {e}")))?;
                let o = super::sweep::sweep(
                    &cases,
                    out,
                    &SweepOptions { jobs: opts.jobs.max(1), executor: Executor::Subprocess(exe) },
                )?;
                sweep_failures = o.failed;
            }
            Some(s) => {
                let submitted = submit(&cases, out, s)?;
                if !s.wait {
                    return Ok(BenchmarkOutcome {
                        summary: format!(
                            "submitted {submitted} cases to Slurm; `helisim benchmark --collect --out {}` with the same \
                             options builds the report once they are done",
                            out.display()
                        ),
                        failed: 0,
                        rows: Vec::new(),
                    });
                }
            }
        }
    }
    let t_report = Instant::now();
    let mut records = Vec::new();
    let mut missing = Vec::new();
    for c in &cases {
        let dir = result_dir(out, &c.case);
        let fp = crate::fingerprint::of_case(&c.case, "run")?;
        match Completion::check(&dir) {
            ResultState::Complete(f) if f == fp => {
                let file = dir.join("result.json");
                let text = std::fs::read_to_string(&file).map_err(|e| crate::output::IoError::new(&file, e))?;
                let r: RunRecord = serde_json::from_str(text.trim())
                    .map_err(|e| Error::Compute(format!("{}: {e}", file.display())))?;
                records.push(r);
            }
            state => {
                let why =
                    sweep_failures.iter().find(|f| f.source == c.source).map(|f| f.message.clone()).unwrap_or_else(
                        || match state {
                            ResultState::Complete(_) => "its result is of other settings".into(),
                            ResultState::Damaged(w) => format!("incomplete result: {w}"),
                            ResultState::Absent => "no result".into(),
                        },
                    );
                missing.push((format!("{} {}", c.case.case.set.as_str(), c.case.case.name), why));
            }
        }
    }
    let varied = vec![Vec::new(); records.len()];
    crate::output::write_atomic(&out.join("summary.csv"), &super::sweep::summary_csv(&records, &varied))?;
    let jsonl: String = records.iter().map(|r| serde_json::to_string(r).expect("serialises") + "\n").collect();
    crate::output::write_atomic(&out.join("results.jsonl"), jsonl.as_bytes())?;
    // The RFT of every experiment case.
    let mut rft = Vec::new();
    if opts.rft {
        let all = crate::catalogue::thesis_cases().map_err(|e| Error::Compute(e.to_string()))?;
        for case in
            all.iter().filter(|c| matches!(c.case.set, CaseSet::Channel1Experiment | CaseSet::Channel2Experiment))
        {
            rft.push(super::rft::solve(case, super::rft::RftOverrides::default())?);
        }
        let jsonl: String = rft.iter().map(|r| serde_json::to_string(r).expect("serialises") + "\n").collect();
        crate::output::write_atomic(&out.join("rft.jsonl"), jsonl.as_bytes())?;
    }
    let summaries: Vec<crate::record::Summary> = records.iter().map(|r| r.summary.clone()).collect();
    let rft_summaries: Vec<crate::record::Summary> = rft.iter().map(|r| r.summary.clone()).collect();
    let mut sources =
        super::compare::sources(&[(out.join("results.jsonl"), summaries), (out.join("rft.jsonl"), rft_summaries)]);
    let mut tables: Vec<String> = Vec::new();
    for c in &cases {
        for t in tables_for(c.case.case.set) {
            if !tables.contains(&t.to_string()) {
                tables.push(t.to_string());
            }
        }
    }
    if opts.rft {
        for t in ["rft_channel1", "rft_channel2", "experiments_channel1", "experiments_channel2"] {
            if !tables.contains(&t.to_string()) {
                tables.push(t.into());
            }
        }
    }
    for t in &tables {
        let table = crate::reference::Table::builtin(t).map_err(|e| Error::Compute(e.to_string()))?;
        sources.extend(crate::compare::sources_from_table(&table).map_err(|e| Error::Compute(e.to_string()))?);
    }
    let rep = crate::compare::report("helisim benchmark", &sources);
    crate::output::write_atomic(&out.join("comparison.csv"), &rep.csv)?;
    // The plots of each data set apart (the thesis' figures are per channel): a set's results,
    // and the reference tables that apply to it.
    let mut plots_md = String::new();
    let mut plots_html = String::new();
    let mut sets: Vec<String> = Vec::new();
    for s in &sources {
        for (_, p) in &s.points {
            if !p.set.is_empty() && !sets.contains(&p.set) {
                sets.push(p.set.clone());
            }
        }
    }
    for set in &sets {
        let part: Vec<crate::compare::Source> = sources.iter().filter_map(|s| s.restricted_to(set)).collect();
        let per_set = crate::compare::report(set, &part);
        let _ = writeln!(plots_md, "### {set}\n");
        let _ = writeln!(plots_html, "<h3>{set}</h3>");
        for p in &per_set.plots {
            let svg = p.chart.svg().map_err(Error::Compute)?;
            let dir = out.join("plots").join(set);
            crate::output::write_atomic(&dir.join(format!("{}.svg", p.name)), svg.as_bytes())?;
            p.chart.write_png(&dir.join(format!("{}.png", p.name))).map_err(Error::Compute)?;
            let _ = writeln!(plots_md, "![{set}: {0}](plots/{set}/{0}.png)\n", p.name);
            let _ = writeln!(plots_html, "<figure>{svg}<figcaption>{set}: {}</figcaption></figure>", p.name);
        }
    }
    let provenance = provenance(&cases, opts, &records);
    let gaps = gap_summary(&rep.rows);
    let mut warnings = String::new();
    for r in &records {
        for w in &r.warnings {
            let _ = writeln!(warnings, "- {} {}: {w}", r.summary.set, r.summary.case);
        }
    }
    if warnings.is_empty() {
        warnings = "None.\n".into();
    }
    let mut failures = String::new();
    for (name, why) in &missing {
        let _ = writeln!(failures, "- {name}: {why}");
    }
    if failures.is_empty() {
        failures = "None.\n".into();
    }
    let body = rep.markdown.split_once('\n').map_or(rep.markdown.as_str(), |(_, b)| b);
    let md = format!(
        "# helisim benchmark\n\n{provenance}\n## How far from the tables\n\n{gaps}\n## Warnings\n\n{warnings}\n## Cases without a result\n\n{failures}\n{body}\n## Plots\n\n{plots_md}"
    );
    crate::output::write_atomic(&out.join("report.md"), md.as_bytes())?;
    let html = html_report(&md.replace(&plots_md, ""), &plots_html);
    crate::output::write_atomic(&out.join("report.html"), html.as_bytes())?;
    log::info!("report built in {:.2} s", t_report.elapsed().as_secs_f64());
    let summary = format!(
        "benchmark: {} of {} cases with results, {} RFT cases; {}\n{gaps}",
        records.len(),
        cases.len(),
        rft.len(),
        super::progress::human_seconds(t0.elapsed().as_secs_f64())
    );
    Ok(BenchmarkOutcome { summary, failed: missing.len(), rows: rep.rows })
}

/// The reference tables a set is compared with.
pub fn tables_for(set: CaseSet) -> &'static [&'static str] {
    match set {
        CaseSet::Channel1Center => &["comsol_channel1_center", "experiments_channel1"],
        CaseSet::Channel1Offcenter => &["comsol_channel1_offcenter", "experiments_channel1"],
        CaseSet::Channel2Center => &["comsol_channel2_center", "experiments_channel2"],
        CaseSet::Channel1Experiment => &["rft_channel1", "experiments_channel1"],
        CaseSet::Channel2Experiment => &["rft_channel2", "experiments_channel2"],
        CaseSet::Custom => &[],
    }
}

/// The gap to each table per set and quantity: median and range of the relative differences.
pub fn gap_summary(rows: &[crate::compare::ComparisonRow]) -> String {
    use std::collections::BTreeMap;
    let mut groups: BTreeMap<(String, String, String, String), Vec<f64>> = BTreeMap::new();
    for r in rows {
        if !["U_star", "Omega_star", "Q_star"].contains(&r.quantity.as_str()) {
            continue;
        }
        groups
            .entry((
                r.model.clone(),
                format!("{} (`{}`)", r.reference_series, r.reference),
                r.set.clone(),
                r.quantity.clone(),
            ))
            .or_default()
            .push(r.rel_diff_pct);
    }
    let mut s = String::from(
        "| model | reference | set | quantity | cases | median | range |\n|---|---|---|---|---:|---:|---|\n",
    );
    for ((model, reference, set, q), mut v) in groups {
        v.sort_by(f64::total_cmp);
        let median = if v.len() % 2 == 1 { v[v.len() / 2] } else { 0.5 * (v[v.len() / 2 - 1] + v[v.len() / 2]) };
        let _ = writeln!(
            s,
            "| {model} | {reference} | {set} | {q} | {} | {median:+.1} % | {:+.1} .. {:+.1} % |",
            v.len(),
            v[0],
            v[v.len() - 1]
        );
    }
    s
}

fn provenance(cases: &[SweepCase], opts: &BenchmarkOptions, records: &[RunRecord]) -> String {
    let cores = std::thread::available_parallelism().map_or(0, |n| n.get());
    let date = humantime::format_rfc3339_seconds(std::time::SystemTime::now());
    let first = cases.first().map(|c| &c.case);
    let preset = first.map(super::run::preset_label).unwrap_or_default();
    let tail = first.map(|c| super::run::tail_model_label(c.solver.tail_model)).unwrap_or_default();
    let mut s = format!(
        "helisim {} (git {}), {date}, {cores} cores{}; preset `{preset}`, tail model `{tail}`, {} cases ({} with results), jobs {}.\n\n",
        crate::record::HELISIM_VERSION,
        env!("HELISIM_GIT_REVISION"),
        if opts.slurm.is_some() { ", Slurm job array" } else { "" },
        cases.len(),
        records.len(),
        opts.jobs.max(1),
    );
    s.push_str(crate::compare::CONVENTIONS);
    s.push_str("\n\nCase files (fingerprint of each case as run, `results.jsonl` holds DOFs, time and memory):\n\n");
    s.push_str("| set | case | fingerprint | tetrahedra | DOFs | wall time [s] | peak memory [MB] |\n|---|---|---|---:|---:|---:|---:|\n");
    for c in cases {
        let fp = crate::fingerprint::of_case(&c.case, "run").unwrap_or_default();
        let r = records.iter().find(|r| r.fingerprint == fp);
        let _ = writeln!(
            s,
            "| {} | {} | `{fp}` | {} | {} | {} | {} |",
            c.case.case.set.as_str(),
            c.case.case.name,
            r.map_or("-".into(), |r| r.tets.to_string()),
            r.map_or("-".into(), |r| r.dofs.to_string()),
            r.map_or("-".into(), |r| format!("{:.1}", r.total_seconds)),
            r.map_or("-".into(), |r| format!("{:.0}", r.peak_rss_mb)),
        );
    }
    s
}

fn html_report(markdown: &str, plots: &str) -> String {
    let mut opts = pulldown_cmark::Options::empty();
    opts.insert(pulldown_cmark::Options::ENABLE_TABLES);
    let parser = pulldown_cmark::Parser::new_ext(markdown, opts);
    let mut body = String::new();
    pulldown_cmark::html::push_html(&mut body, parser);
    format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>helisim benchmark</title><style>\
         body{{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em}}\
         table{{border-collapse:collapse;margin:1em 0}}td,th{{border:1px solid #ccc;padding:2px 8px;text-align:right}}\
         td:first-child,th:first-child,td:nth-child(2){{text-align:left}}figure{{margin:1em 0}}svg{{max-width:100%;height:auto}}\
         </style></head><body>\n{body}\n<h2>Plots</h2>\n{plots}\n</body></html>\n"
    )
}

/// Memory a `run` of a preset needs per task, for Slurm's `--mem` (the largest peak over the
/// thesis cases, measured: coarse 1.2 GB, standard 2.3 GB, fine 5 GB; with a margin).
pub fn memory_per_task(case: &Case) -> &'static str {
    match case.mesh.preset {
        crate::case::MeshPreset::Coarse => "2G",
        crate::case::MeshPreset::Standard => "4G",
        crate::case::MeshPreset::Fine => "8G",
    }
}

/// Submit the cases without a complete result as one Slurm job array; returns how many.
fn submit(cases: &[SweepCase], out: &Path, s: &Slurm) -> Result<usize> {
    let exe = std::env::current_exe().map_err(|e| Error::Compute(format!("finding helisim's binary: {e}")))?;
    let dir = out.join("slurm");
    let mut list = String::new();
    let mut n = 0;
    let mut mem = "2G";
    for c in cases {
        let rd = result_dir(out, &c.case);
        let fp = crate::fingerprint::of_case(&c.case, "run")?;
        if Completion::check(&rd) == ResultState::Complete(fp) {
            log::info!(
                "== {} {}: complete result of the same settings, not submitted",
                c.case.case.set.as_str(),
                c.case.case.name
            );
            continue;
        }
        let case_file = rd.join("case.toml");
        crate::output::write_atomic(&case_file, c.case.to_toml().as_bytes())?;
        let abs = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
        let _ = writeln!(list, "{}\t{}", abs(&case_file).display(), abs(&rd).display());
        mem = memory_per_task(&c.case).max(mem);
        n += 1;
    }
    if n == 0 {
        return Ok(0);
    }
    crate::output::write_atomic(&dir.join("cases.tsv"), list.as_bytes())?;
    let script = format!(
        "#!/bin/sh\n# One helisim run per array task: line SLURM_ARRAY_TASK_ID + 1 of cases.tsv.\nset -e\n\
         line=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" \"{list}\")\ncase_file=$(printf '%s' \"$line\" | cut -f1)\n\
         out_dir=$(printf '%s' \"$line\" | cut -f2)\nexec \"{exe}\" --threads \"${{SLURM_CPUS_PER_TASK:-1}}\" run \"$case_file\" --out \"$out_dir\"\n",
        list = std::fs::canonicalize(dir.join("cases.tsv")).unwrap_or(dir.join("cases.tsv")).display(),
        exe = exe.display()
    );
    let script_path = dir.join("array.sh");
    crate::output::write_atomic(&script_path, script.as_bytes())?;
    let mut cmd = std::process::Command::new("sbatch");
    cmd.arg("--parsable")
        .arg(format!("--array=0-{}", n - 1))
        .arg(format!("--mem={mem}"))
        .arg("--cpus-per-task=1")
        .arg("--job-name=helisim-benchmark")
        .arg(format!("--output={}/task-%a.log", std::fs::canonicalize(&dir).unwrap_or(dir.clone()).display()));
    if let Some(p) = &s.partition {
        cmd.arg(format!("--partition={p}"));
    }
    if let Some(a) = &s.account {
        cmd.arg(format!("--account={a}"));
    }
    if let Some(t) = &s.time_limit {
        cmd.arg(format!("--time={t}"));
    }
    if s.wait {
        cmd.arg("--wait");
    }
    cmd.arg(&script_path);
    log::info!("submitting {n} cases as a Slurm job array{} ...", if s.wait { " and waiting for it" } else { "" });
    let o = cmd.output().map_err(|e| Error::Compute(format!("running sbatch: {e} (is Slurm installed?)")))?;
    if !o.status.success() {
        // With --wait, sbatch's status is the array's: failed tasks are reported by the collection.
        let err = String::from_utf8_lossy(&o.stderr);
        if !s.wait || String::from_utf8_lossy(&o.stdout).trim().is_empty() {
            return Err(Error::Compute(format!("sbatch failed: {}", err.trim())));
        }
        log::warn!("some Slurm tasks failed: {}", err.trim());
    }
    log::info!("Slurm job {}", String::from_utf8_lossy(&o.stdout).trim());
    Ok(n)
}
