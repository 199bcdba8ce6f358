//! The `helisim` command line: the argument definitions and the dispatch to [`helisim::app`].

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand, ValueEnum};

use helisim::app::{self, Error};
use helisim::case::{load_cases, Case, Uses};

/// helisim: finite-element CFD and resistive-force theory for helical swimmers in circular
/// channels at low Reynolds number.
///
/// Every command that reads case files (TOML; `helisim fields` lists every field) validates them
/// all before it computes or writes anything. Exit status: 0 on success, 2 for bad input (a case
/// file or option out of range, a missing or malformed file, an unusable output folder), 1 for a
/// computation that failed. Results go to `out/<command>/...` unless `--out` says otherwise.
#[derive(Parser)]
#[command(name = "helisim", version, about, long_about)]
struct Cli {
    /// Worker threads (default: every core).
    #[arg(long, global = true, value_parser = clap::value_parser!(u32).range(1..=1024))]
    threads: Option<u32>,
    /// Print the diagnostics of the mesher and the solver too (-vv: and the costliest ones).
    #[arg(long, short = 'v', global = true, action = clap::ArgAction::Count)]
    verbose: u8,
    /// Print only warnings and errors.
    #[arg(long, short = 'q', global = true, conflicts_with = "verbose")]
    quiet: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Resistive-force theory: forward speed U and body rotation Omega of each case, in
    /// milliseconds; the thesis' own RFT and the measurements beside them.
    Rft {
        /// Case files or folders (searched recursively for *.toml).
        #[arg(required = true)]
        inputs: Vec<PathBuf>,
        #[command(flatten)]
        model: RftModel,
        /// One JSON record per line instead of the table.
        #[arg(long)]
        json: bool,
        /// Also write each case's trajectory (time, position, quaternion) as CSV into this
        /// folder, over `rft.trajectory_revolutions` tail revolutions.
        #[arg(long, value_name = "DIR")]
        trajectory: Option<PathBuf>,
    },
    /// Mesh a case: graded curved quadratic tetrahedra of the channel, body and tail, and their
    /// statistics (dihedral angles, curved Jacobians, volume and area errors).
    ///
    /// Writes the volume mesh (VTK_QUADRATIC_TETRA) to OUT, its boundary with an Int32 `marker`
    /// (1 wall, 2 inlet, 3 outlet, 4 body, 5 tail) to OUT with the extension .boundary.vtu, and
    /// with --msh gmsh MSH 4.1, which `[mesh] file` reads back.
    Mesh {
        /// Case file.
        case: PathBuf,
        /// Output .vtu file (default out/mesh/<set>/<robot>.vtu).
        #[arg(long, short = 'o')]
        out: Option<PathBuf>,
        #[command(flatten)]
        mesh: MeshOverrides,
        /// Also write gmsh MSH 4.1 here.
        #[arg(long)]
        msh: Option<PathBuf>,
        /// Print the statistics as one JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Free swimming by quasi-steady Stokes mobility: U*, Omega*, Q* of one case.
    ///
    /// Meshes the case, solves the unit problems (swimmer translating, body turning, tail
    /// turning) on one factorisation and balances force and torque along the axis. Off the
    /// channel axis the result is the average over `solver.phases` tail phases (each on its own
    /// mesh). Writes result.json, result.csv and, with `output.vtk`, flow.vtu, swimmer.vtu,
    /// channel.vtu and run.pvd (open it in ParaView) into the output folder.
    Run {
        /// Case file.
        case: PathBuf,
        /// Output folder (default out/run/<set>/<robot>).
        #[arg(long, short = 'o')]
        out: Option<PathBuf>,
        #[command(flatten)]
        mesh: MeshOverrides,
        #[command(flatten)]
        solver: SolverOverrides,
        /// Off-axis phases solved side by side, each on its share of the threads (more memory,
        /// less time; the numbers change only in their rounding).
        #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=64))]
        jobs: u32,
        /// Print the result record as one JSON line.
        #[arg(long)]
        json: bool,
        /// Run even where the memory estimate says the solve cannot fit.
        #[arg(long)]
        force: bool,
    },
    /// Run many cases with `run`, or a parameter grid of one case (--vary): resumable,
    /// continuing past failing cases, with summary.csv and results.jsonl.
    ///
    /// A case is skipped only when its folder holds a complete result of the same settings (its
    /// fingerprint); otherwise it is recomputed and the terminal says why. Each case runs in a
    /// process of its own. Exit status 1 if a case failed (the others are reported).
    Sweep {
        /// Case files or folders, or with --vary one template case file.
        #[arg(required = true)]
        inputs: Vec<PathBuf>,
        /// A grid axis: `KEY=V1,V2,...` or `KEY=START:STOP:N` (N values, ends included), KEY a
        /// numeric case field (`tail.amplitude`). Repeat for a grid of several axes.
        #[arg(long, value_name = "KEY=VALUES")]
        vary: Vec<String>,
        /// Output folder (default out/sweep).
        #[arg(long, short = 'o')]
        out: Option<PathBuf>,
        #[command(flatten)]
        mesh: MeshOverrides,
        #[command(flatten)]
        solver: SolverOverrides,
        /// Cases side by side, each on its share of the threads.
        #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=64))]
        jobs: u32,
    },
    /// The thesis benchmark: every CFD case of the thesis' sets with `run`, the RFT of every
    /// experiment, and the comparison with the COMSOL, RFT and experimental tables
    /// (comparison.csv, report.md, report.html, plots/).
    Benchmark(BenchmarkArgs),
    /// Transient ALE Navier–Stokes, the thesis' CFD method, from rest over `ale.revolutions`.
    ///
    /// Writes series.csv (every step), checkpoint.json (every `ale.checkpoint_every` steps),
    /// VTK snapshots with flow.pvd and swimmer.pvd, and result.json (min / max / average over
    /// the last revolution). --restart continues from the checkpoint of the same case.
    Ale {
        /// Case file.
        case: PathBuf,
        /// Output folder (default out/ale/<set>/<robot>).
        #[arg(long, short = 'o')]
        out: Option<PathBuf>,
        #[command(flatten)]
        mesh: MeshOverrides,
        /// Override `ale.motion`.
        #[arg(long, value_enum)]
        motion: Option<AleMotionArg>,
        /// Override `solver.tail_model`.
        #[arg(long, value_enum)]
        tail_model: Option<TailModelArg>,
        /// Override `ale.steps_per_revolution`.
        #[arg(long)]
        steps_per_revolution: Option<u32>,
        /// Override `ale.revolutions`.
        #[arg(long)]
        revolutions: Option<f64>,
        /// Override `ale.snapshot_every`.
        #[arg(long)]
        snapshot_every: Option<u32>,
        /// Also solve the quasi-steady Stokes mobility on the initial mesh and report the
        /// difference.
        #[arg(long)]
        quasi_steady: bool,
        /// Continue from the output folder's checkpoint.
        #[arg(long)]
        restart: bool,
        /// Run even where the memory estimate says the run cannot fit.
        #[arg(long)]
        force: bool,
        /// Print the result record as one JSON line.
        #[arg(long)]
        json: bool,
    },
    /// Compare result records (JSON lines) with reference tables: comparison.md,
    /// comparison.csv and plots (SVG and PNG).
    Compare {
        /// Result files, one JSON record per line (results.jsonl of a sweep, `rft --json`).
        #[arg(required = true)]
        results: Vec<PathBuf>,
        /// Built-in reference tables (comsol_channel1_center, comsol_channel1_offcenter,
        /// comsol_channel2_center, experiments_channel1, experiments_channel2, rft_channel1,
        /// rft_channel2) or a CSV file of one of their layouts. Repeatable.
        #[arg(long = "reference", short = 'r', required = true)]
        references: Vec<String>,
        /// Output folder (default out/compare).
        #[arg(long, short = 'o')]
        out: Option<PathBuf>,
        /// Title of the report.
        #[arg(long, default_value = "helisim comparison")]
        title: String,
    },
    /// Write the thesis' case files (every robot of every set) into a folder.
    Cases {
        /// Output folder (default out/cases); one sub-folder per set.
        #[arg(long, short = 'o')]
        out: Option<PathBuf>,
        /// Overwrite the case files of a folder that has some.
        #[arg(long)]
        force: bool,
    },
    /// Validate case files without running anything, for each command.
    Check {
        /// Case files or folders.
        #[arg(required = true)]
        inputs: Vec<PathBuf>,
    },
    /// Run the finite-element verification problems (manufactured solutions, Poiseuille flow,
    /// Haberman–Sayre, rotating spheres) and print computed against exact; exit status 1 if one
    /// fails.
    Validate {
        /// Print a JSON array instead of the table.
        #[arg(long)]
        json: bool,
    },
    /// List every case-file field: type, unit, default, allowed range, the commands that use it.
    Fields {
        /// The reference page as markdown (docs/reference/case-files.md).
        #[arg(long)]
        markdown: bool,
    },
}

#[derive(Args)]
struct BenchmarkArgs {
    /// Sets, comma-separated (default: channel1-center, channel1-offcenter, channel2-center).
    #[arg(long, value_delimiter = ',')]
    sets: Vec<String>,
    /// Robots, comma-separated (`B3`, `B3*`; default: all of the sets).
    #[arg(long, value_delimiter = ',')]
    cases: Vec<String>,
    #[command(flatten)]
    mesh: MeshOverrides,
    #[command(flatten)]
    solver: SolverOverrides,
    /// Cases side by side, each on its share of the threads.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=64))]
    jobs: u32,
    /// Where the cases run: here, or as a Slurm job array.
    #[arg(long, value_enum, default_value_t = SchedulerArg::Local)]
    scheduler: SchedulerArg,
    /// Slurm: partition (sbatch --partition).
    #[arg(long)]
    partition: Option<String>,
    /// Slurm: account (sbatch --account).
    #[arg(long)]
    account: Option<String>,
    /// Slurm: time limit per case (sbatch --time, e.g. 00:30:00).
    #[arg(long)]
    time_limit: Option<String>,
    /// Slurm: submit and return without waiting (collect later with --collect).
    #[arg(long)]
    no_wait: bool,
    /// Build the report from the results already in the output folder.
    #[arg(long)]
    collect: bool,
    /// Skip the RFT of the experiment cases.
    #[arg(long)]
    no_rft: bool,
    /// Output folder (default out/benchmark).
    #[arg(long, short = 'o')]
    out: Option<PathBuf>,
}

/// `mesh.preset` from the command line.
#[derive(Args)]
struct MeshOverrides {
    /// Override `mesh.preset`.
    #[arg(long, value_enum)]
    preset: Option<PresetArg>,
}

/// `solver.*` from the command line.
#[derive(Args)]
struct SolverOverrides {
    /// Override `solver.phases` (tail phases per revolution off the channel axis).
    #[arg(long)]
    phases: Option<u32>,
    /// Override `solver.tail_model`.
    #[arg(long, value_enum)]
    tail_model: Option<TailModelArg>,
}

#[derive(Clone, Copy, ValueEnum)]
enum PresetArg {
    Coarse,
    Standard,
    Fine,
}
#[derive(Clone, Copy, ValueEnum)]
enum AleMotionArg {
    /// The thesis' deformation of a straight tail cylinder.
    Wave,
    /// The whole mesh turning with the tail.
    RigidRotation,
}
#[derive(Clone, Copy, ValueEnum)]
enum TailModelArg {
    RigidHelix,
    TravellingWave,
}
#[derive(Clone, Copy, ValueEnum)]
enum SchedulerArg {
    Local,
    Slurm,
}

#[derive(Args)]
struct RftModel {
    /// Model variant (default: the case file's `rft.variant`).
    #[arg(long, value_enum)]
    variant: Option<VariantArg>,
    /// Resistive coefficients (default: the case file's `rft.coefficients`).
    #[arg(long, value_enum)]
    coefficients: Option<CoefficientsArg>,
    /// Body drag model (default: the case file's `rft.body_drag`).
    #[arg(long, value_enum)]
    body_drag: Option<BodyDragArg>,
}
#[derive(Clone, Copy, ValueEnum)]
enum VariantArg {
    Thesis,
    Corrected,
}
#[derive(Clone, Copy, ValueEnum)]
enum CoefficientsArg {
    Lighthill,
    Lauga,
}
#[derive(Clone, Copy, ValueEnum)]
enum BodyDragArg {
    Tuned,
    Prolate,
}

/// The name a value enum has in case files and on the command line.
fn name_of(v: &impl ValueEnum) -> String {
    v.to_possible_value().map(|p| p.get_name().to_string()).unwrap_or_default()
}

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
            if json {
                print(&serde_json::to_string(r).expect("a record serialises"))?;
            } else {
                print(&format!(
                    "{}: U* = {:.5e} ({:.4e} m/s), Omega* = {:.5} ({:.4} Hz), Q* = {:.4e}; {} tetrahedra, {} DOFs, {:.1} s, peak {:.0} MB",
                    r.summary.case,
                    r.summary.u_star,
                    r.summary.u_m_s,
                    r.summary.omega_star,
                    r.summary.omega_hz,
                    r.summary.q_star.unwrap_or(f64::NAN),
                    r.tets,
                    r.dofs,
                    r.total_seconds,
                    r.peak_rss_mb
                ))?;
            }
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
            if json {
                print(&serde_json::to_string(r).expect("a record serialises"))?;
            } else {
                let s = &r.summary;
                let head = match &r.last_revolution {
                    Some(l) => format!(
                        "{}: last revolution U* = {:.5e} ({:.5e} to {:.5e}), Omega* = {:.5} ({:.5} to {:.5}), Q* = {:.4e} ({:.4e} to {:.4e})",
                        s.case, l.u_star.avg, l.u_star.min, l.u_star.max, l.omega_star.avg, l.omega_star.min,
                        l.omega_star.max, l.q_star.avg, l.q_star.min, l.q_star.max
                    ),
                    None => format!(
                        "{}: after {} steps (less than a revolution) U* = {:.5e}, Omega* = {:.5}, Q* = {:.4e}",
                        s.case,
                        r.steps,
                        s.u_star,
                        s.omega_star,
                        s.q_star.unwrap_or(f64::NAN)
                    ),
                };
                print(&head)?;
                if let Some(q) = &r.quasi_steady {
                    print(&format!(
                        "   quasi-steady on the initial mesh: U* = {:.5e} ({:+.2} %), Omega* = {:.5} ({:+.2} %), Q* = {:.4e}",
                        q.u_star,
                        100.0 * (s.u_star / q.u_star - 1.0),
                        q.omega_star,
                        100.0 * (s.omega_star / q.omega_star - 1.0),
                        q.q_star
                    ))?;
                }
                print(&format!(
                    "   {} tetrahedra, {} DOFs, {} steps, {:.1} s per step, {:.0} s in all, peak {:.0} MB; deformed mesh: smallest dihedral angle {:.1} degrees, smallest Jacobian ratio {:.3}",
                    r.tets, r.dofs, r.steps, r.seconds_per_step_mean, r.total_seconds, r.peak_rss_mb,
                    r.deformed_min_dihedral_deg, r.deformed_min_jacobian
                ))?;
            }
            log::info!("wrote {}", out.display());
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
