//! The `helisim` command line: the argument definitions and the dispatch to [`helisim::app`].

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Parser;

use helisim::app::{self, Error};

mod cli;
use cli::*;
use helisim::case::{load_cases, Case, Uses};

/// Command-line settings as `(case-file key, TOML value)` pairs.
fn overrides(mesh: &MeshOverrides, solver: Option<&SolverOverrides>) -> Vec<(&'static str, String)> {
    let mut v = Vec::new();
    if let Some(p) = &mesh.preset {
        v.push(("mesh.preset", format!("\"{}\"", name_of(p))));
    }
    if let Some(s) = solver {
        if let Some(n) = s.phases {
            v.push(("solver.phases", n.to_string()));
        }
        if let Some(t) = &s.tail_model {
            v.push(("solver.tail_model", format!("\"{}\"", name_of(t))));
        }
    }
    v
}

/// Load the cases of `inputs` for `uses` with the overrides applied, each validated again.
fn load(inputs: &[PathBuf], uses: Uses, set: &[(&str, String)]) -> Result<Vec<(PathBuf, Case)>, Error> {
    let mut cases = load_cases(inputs, uses)?;
    for (path, c) in &mut cases {
        let origin = format!("{} with command-line overrides", path.display());
        for (key, value) in set {
            *c = c.with_field(key, value, &origin)?;
        }
        c.validate_for(uses).map_err(|e| e.with_path(&origin))?;
        for w in c.warnings_for(uses) {
            log::warn!("{w}");
        }
    }
    Ok(cases)
}

fn one(case: &Path, uses: Uses, set: &[(&str, String)]) -> Result<Case, Error> {
    Ok(load(&[case.to_path_buf()], uses, set)?.remove(0).1)
}

fn default_out(command: &str, case: &Case) -> PathBuf {
    PathBuf::from("out").join(command).join(case.case.set.as_str()).join(case.case.name.replace('*', "star"))
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let level = if cli.verbose > 1 {
        log::LevelFilter::Trace
    } else if cli.verbose == 1 {
        log::LevelFilter::Debug
    } else if cli.quiet {
        log::LevelFilter::Warn
    } else {
        log::LevelFilter::Info
    };
    let logger = env_logger::Builder::new()
        .filter_level(log::LevelFilter::Warn)
        .filter_module("helisim", level)
        .filter_module("meshing", level)
        .format(|buf, rec| match rec.level() {
            log::Level::Warn => writeln!(buf, "warning: {}", rec.args()),
            log::Level::Error => writeln!(buf, "error: {}", rec.args()),
            _ => writeln!(buf, "{}", rec.args()),
        })
        .build();
    let max = logger.filter();
    if indicatif_log_bridge::LogWrapper::new(app::progress::multi().clone(), logger).try_init().is_ok() {
        log::set_max_level(max);
    }
    if let Some(n) = cli.threads {
        // Fails only if a pool exists already, which nothing has made yet.
        let _ = rayon::ThreadPoolBuilder::new().num_threads(n as usize).build_global();
    }
    match dispatch(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // A closed pipe (`helisim rft ... | head`) is the reader's choice, not an error.
            if matches!(&e, Error::Io(io) if io.source.kind() == std::io::ErrorKind::BrokenPipe) {
                return ExitCode::SUCCESS;
            }
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}

/// Print `text` to stdout; a closed pipe ends the command quietly.
fn print(text: &str) -> Result<(), Error> {
    let mut so = std::io::stdout().lock();
    so.write_all(text.as_bytes())
        .and_then(|_| so.write_all(b"\n"))
        .map_err(|e| helisim::output::IoError::new(Path::new("standard output"), e).into())
}

fn dispatch(command: Command) -> Result<(), Error> {
    match command {
        Command::Rft { inputs, model, json, trajectory } => {
            let over = app::rft::RftOverrides {
                variant: model.variant.map(|v| match v {
                    VariantArg::Thesis => helisim::case::RftVariant::Thesis,
                    VariantArg::Corrected => helisim::case::RftVariant::Corrected,
                }),
                coefficients: model.coefficients.map(|c| match c {
                    CoefficientsArg::Lighthill => helisim::case::Coefficients::Lighthill,
                    CoefficientsArg::Lauga => helisim::case::Coefficients::Lauga,
                }),
                body_drag: model.body_drag.map(|b| match b {
                    BodyDragArg::Tuned => helisim::case::BodyDrag::Tuned,
                    BodyDragArg::Prolate => helisim::case::BodyDrag::Prolate,
                }),
            };
            let cases = load(&inputs, Uses::RFT, &[])?;
            if let Some(dir) = &trajectory {
                app::check_output_folder(dir)?;
            }
            if !json {
                print(&app::rft::table_header())?;
            }
            for (_, case) in &cases {
                let rec = app::rft::solve(case, over)?;
                if json {
                    print(&serde_json::to_string(&rec).expect("a record serialises"))?;
                } else {
                    print(&app::rft::table_row(case, over, &rec))?;
                }
                if let Some(dir) = &trajectory {
                    let f = app::rft::write_trajectory(case, over, dir)?;
                    log::info!("wrote {}", f.display());
                }
            }
            Ok(())
        }
        Command::Mesh { case, out, mesh, msh, json } => {
            let case = one(&case, Uses::MESH, &overrides(&mesh, None))?;
            let out = out.unwrap_or_else(|| default_out("mesh", &case).with_extension("vtu"));
            if let Some(parent) = out.parent().filter(|p| !p.as_os_str().is_empty()) {
                app::check_output_folder(parent)?;
            }
            let built = app::mesh::build(&case)?;
            let files = app::mesh::write(&built.mesh, &out, msh.as_deref())?;
            if json {
                print(&serde_json::to_string(&built.record).expect("a record serialises"))?;
            } else {
                print(&app::mesh::table(&built.record))?;
            }
            let mut written = vec![files.vtu, files.boundary];
            written.extend(files.msh);
            for f in written {
                log::info!("wrote {}", f.display());
            }
            Ok(())
        }
        Command::Run { case, out, mesh, solver, jobs, json, force } => {
            let case = one(&case, Uses::RUN.or(Uses::MESH), &overrides(&mesh, Some(&solver)))?;
            let out = out.unwrap_or_else(|| default_out("run", &case));
            app::check_output_folder(&out)?;
            let opts = app::run::RunOptions { jobs: jobs as usize, tag: String::new(), force };
            let o = app::run::run(&case, &out, &opts)?;
            let r = &o.record;
            print(&if json {
                serde_json::to_string(r).expect("a record serialises")
            } else {
                app::run::summary_line(r)
            })?;
            log::info!("wrote {} ({} files)", out.display(), o.files.len());
            Ok(())
        }
        Command::Sweep { inputs, vary, out, mesh, solver, jobs } => {
            let set = overrides(&mesh, Some(&solver));
            let out = out.unwrap_or_else(|| PathBuf::from("out/sweep"));
            let cases = if vary.is_empty() {
                load(&inputs, Uses::RUN.or(Uses::MESH), &set)?
                    .into_iter()
                    .map(|(source, case)| app::sweep::SweepCase { source, case, varied: Vec::new() })
                    .collect()
            } else {
                if inputs.len() != 1 {
                    return Err(Error::Input("--vary takes one template case file".into()));
                }
                let template = one(&inputs[0], Uses::RUN.or(Uses::MESH), &set)?;
                app::grid::cases(&inputs[0], &template, &vary, &out)?
            };
            let exe = std::env::current_exe().map_err(|e| Error::Compute(format!("finding helisim's binary: {e}")))?;
            let opts =
                app::sweep::SweepOptions { jobs: jobs as usize, executor: app::sweep::Executor::Subprocess(exe) };
            let o = app::sweep::sweep(&cases, &out, &opts)?;
            if !vary.is_empty() {
                app::grid::plot(&o, &cases, &out)?;
            }
            report_sweep(&o, &out, cases.len())
        }
        Command::Benchmark(b) => {
            let opts = app::benchmark::BenchmarkOptions {
                sets: b.sets,
                cases: b.cases,
                overrides: overrides(&b.mesh, Some(&b.solver)).into_iter().map(|(k, v)| (k.to_string(), v)).collect(),
                jobs: b.jobs as usize,
                slurm: matches!(b.scheduler, SchedulerArg::Slurm).then(|| app::benchmark::Slurm {
                    partition: b.partition,
                    account: b.account,
                    time_limit: b.time_limit,
                    wait: !b.no_wait,
                }),
                collect: b.collect,
                rft: !b.no_rft,
            };
            let out = b.out.unwrap_or_else(|| PathBuf::from("out/benchmark"));
            let o = app::benchmark::benchmark(&opts, &out)?;
            print(&o.summary)?;
            log::info!("wrote {} (report.md, report.html, comparison.csv, summary.csv, plots/)", out.display());
            if o.failed > 0 {
                return Err(Error::Compute(format!("{} of the benchmark's cases failed (see report.md)", o.failed)));
            }
            Ok(())
        }
        Command::Ale {
            case,
            out,
            mesh,
            motion,
            tail_model,
            steps_per_revolution,
            revolutions,
            snapshot_every,
            quasi_steady,
            restart,
            json,
            force,
        } => {
            let mut set = overrides(&mesh, None);
            if let Some(m) = motion {
                set.push(("ale.motion", format!("\"{}\"", name_of(&m))));
            }
            if let Some(t) = tail_model {
                set.push(("solver.tail_model", format!("\"{}\"", name_of(&t))));
            }
            if let Some(n) = steps_per_revolution {
                set.push(("ale.steps_per_revolution", n.to_string()));
            }
            if let Some(r) = revolutions {
                set.push(("ale.revolutions", format!("{r:?}")));
            }
            if let Some(n) = snapshot_every {
                set.push(("ale.snapshot_every", n.to_string()));
            }
            let case = one(&case, Uses::ALE, &set)?;
            let out = out.unwrap_or_else(|| default_out("ale", &case));
            let o = app::ale::run(&case, &out, app::ale::AleOptions { quasi_steady, restart, force })?;
            let r = &o.record;
            print(&if json {
                serde_json::to_string(r).expect("a record serialises")
            } else {
                app::ale::summary_lines(r)
            })?;
            log::info!("wrote {}", out.display());
            Ok(())
        }
        Command::Trajectory { case, out, mesh, revolutions, steps_per_revolution, restart, force } => {
            let mut set = overrides(&mesh, None);
            if let Some(r) = revolutions {
                set.push(("dynamics.revolutions", format!("{r:?}")));
            }
            if let Some(n) = steps_per_revolution {
                set.push(("dynamics.steps_per_revolution", n.to_string()));
            }
            let case = one(&case, Uses::RUN.or(Uses::MESH), &set)?;
            let out = out.unwrap_or_else(|| default_out("trajectory", &case));
            app::check_output_folder(&out)?;
            let opts = app::trajectory::TrajectoryOptions { restart, force };
            let o = app::trajectory::trajectory(&case, &out, &opts)?;
            let last = o.steps.last().expect("at least one step");
            print(&format!(
                "{}: {} steps to t = {} revolutions; the axis moved to (y, z) = ({:+.4}, {:+.4}), x = {:.4}, \
                 smallest wall clearance {:.4}",
                case.case.name,
                o.steps.len(),
                last.t,
                last.y,
                last.z,
                last.x,
                o.steps.iter().map(|s| s.wall_clearance).fold(f64::INFINITY, f64::min)
            ))?;
            log::info!("wrote {} ({} files)", out.display(), o.files.len());
            Ok(())
        }
        Command::Compare { results, references, out, title } => {
            let out = out.unwrap_or_else(|| PathBuf::from("out/compare"));
            let (markdown, files) = app::compare::compare(&results, &references, &out, &title)?;
            print(&markdown)?;
            log::info!("wrote {} (comparison.md, comparison.csv, {} plot files)", out.display(), files.plots.len());
            Ok(())
        }
        Command::Cases { out, force } => {
            let out = out.unwrap_or_else(|| PathBuf::from("out/cases"));
            let n = app::cases(&out, force)?;
            log::info!("wrote {n} case files under {}", out.display());
            Ok(())
        }
        Command::Check { inputs } => {
            let report = app::check(&inputs)?;
            print(&report.text)?;
            if report.refused > 0 {
                return Err(Error::Input(format!(
                    "{} of {} case files are refused by some command (above)",
                    report.refused, report.files
                )));
            }
            Ok(())
        }
        Command::Validate { json } => {
            let checks = helisim::validation::all_checks();
            if json {
                print(&serde_json::to_string_pretty(&checks).expect("checks serialise"))?;
            } else {
                print(&helisim::validation::table(&checks))?;
            }
            let failed = checks.iter().filter(|c| !c.passed).count();
            if failed > 0 {
                return Err(Error::Compute(format!("{failed} verification checks failed")));
            }
            Ok(())
        }
        Command::Fields { markdown } => {
            if markdown {
                print(&helisim::case::schema::reference_markdown())
            } else {
                print(&helisim::case::schema::fields_table())
            }
        }
    }
}

fn report_sweep(o: &app::sweep::SweepOutcome, out: &Path, n: usize) -> Result<(), Error> {
    log::info!(
        "sweep: {} run, {} skipped (complete results of the same settings), {} recomputed, {} failed; {}; wrote {}",
        o.ran,
        o.skipped,
        o.recomputed,
        o.failed.len(),
        app::progress::human_seconds(o.seconds),
        out.join("summary.csv").display()
    );
    for f in &o.failed {
        log::error!("failed: {}: {}", f.source.display(), f.message);
    }
    if o.failed.is_empty() {
        Ok(())
    } else {
        Err(Error::Compute(format!("{} of {n} cases failed", o.failed.len())))
    }
}
