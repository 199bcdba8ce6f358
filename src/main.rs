//! The `helisim` command line.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand, ValueEnum};

use helisim::case::{load_cases, BodyDrag, CaseError, Coefficients, RftVariant};
use helisim::{atomic, catalogue, compare, record, reference, rft};

/// helisim: helical swimmers in circular channels at low Reynolds number.
///
/// Every command that reads case files (TOML, see docs/case-files.md) validates them all before
/// it computes or writes anything; a bad file gives a one-line error naming the field, the value
/// and the allowed range, and exit status 2.
#[derive(Parser)]
#[command(name = "helisim", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Resistive-force theory: forward speed U and body rotation Omega of each case.
    ///
    /// Prints a table, or one JSON object per line with --json. The thesis' own numbers are
    /// reproduced by `--variant thesis` (the default in the thesis' case files).
    Rft {
        /// Case files or folders (searched recursively for *.toml).
        #[arg(required = true)]
        inputs: Vec<PathBuf>,
        /// Model variant (default: the case file's `rft.variant`).
        #[arg(long, value_enum)]
        variant: Option<VariantArg>,
        /// Resistive coefficients (default: the case file's `rft.coefficients`).
        #[arg(long, value_enum)]
        coefficients: Option<CoefficientsArg>,
        /// Body drag model (default: the case file's `rft.body_drag`).
        #[arg(long, value_enum)]
        body_drag: Option<BodyDragArg>,
        /// One JSON object per line and case.
        #[arg(long)]
        json: bool,
        /// Also write each case's trajectory (t, position, quaternion) as CSV into this folder,
        /// over `rft.trajectory_revolutions` tail revolutions.
        #[arg(long, value_name = "DIR")]
        trajectory: Option<PathBuf>,
    },
    /// Compare result records (JSON lines) with reference tables: markdown + CSV + SVG plots.
    Compare {
        /// Result files, one JSON object per line (e.g. `helisim rft --json` output).
        #[arg(required = true)]
        results: Vec<PathBuf>,
        /// Reference CSV files, or built-in table names (experiments_channel1, rft_channel1,
        /// comsol_channel1_center, ...). Repeatable.
        #[arg(long = "reference", short = 'r', required = true)]
        references: Vec<String>,
        /// Output folder for comparison.md, comparison.csv and the plots.
        #[arg(long, short = 'o')]
        out: PathBuf,
        /// Title of the report.
        #[arg(long, default_value = "helisim comparison")]
        title: String,
    },
    /// Write the thesis' case files (every robot of every set) into a folder.
    Cases {
        /// Output folder (one sub-folder per set).
        #[arg(long, short = 'o', default_value = "cases")]
        out: PathBuf,
    },
    /// Run the finite-element verification problems and print their table.
    ///
    /// Manufactured solutions (observed orders), a solution in the discrete space, Poiseuille
    /// flow, a sphere in a tube (Haberman-Sayre), a sphere rotating in a concentric sphere; about
    /// three minutes on 2 cores. Exit status 1 if a check fails.
    Validate {
        /// Print a JSON array instead of the table.
        #[arg(long)]
        json: bool,
    },
    /// Mesh a case: graded quadratic tetrahedra of the channel, body and tail.
    ///
    /// Writes a VTK XML unstructured grid (VTK_QUADRATIC_TETRA, a `marker` cell field on the
    /// boundary file OUT.boundary.vtu) and optionally gmsh MSH 4.1; prints the statistics
    /// (tetrahedra, nodes, Taylor-Hood DOFs, dihedral range and histogram, minimum curved Jacobian,
    /// volume and area errors against the exact geometry, time). Preset from `mesh.preset`; the
    /// helical tube gets a shell of prisms around the filament, out to twice its radius (1, 2 and
    /// 3 layers at the coarse, standard and fine presets), unless `mesh.shell = false`
    /// (docs/meshing.md, "The default mesh" and "Layers that refine with the preset").
    Mesh {
        /// Case file.
        case: PathBuf,
        /// Output .vtu file.
        #[arg(long, short = 'o')]
        out: PathBuf,
        /// Also write gmsh MSH 4.1 here.
        #[arg(long)]
        msh: Option<PathBuf>,
        /// Print the statistics as one JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Free swimming by quasi-steady Stokes mobility: U*, Omega*, Q* of a case.
    ///
    /// Meshes the case, solves the three unit problems (swimmer translating, body turning, tail
    /// turning) with one factorisation and balances force and torque. Off-centre cases are solved
    /// at `solver.phases` tail phases over a revolution (average in U_star etc., min/max and the
    /// per-phase values in result.json). Writes DIR/result.json, DIR/result.csv, and with
    /// `output.vtk` DIR/flow.vtu (lab- and swimmer-frame velocity, pressure, cell vorticity) and DIR/swimmer.vtu
    /// (the boundary, with a `marker` field). Tail kinematics from `solver.tail_model` (or
    /// --tail-model): the rigid helix, or the thesis' travelling wave on its displaced cylinder.
    Run {
        /// Case file.
        case: PathBuf,
        /// Output folder.
        #[arg(long, short = 'o', default_value = "results")]
        out: PathBuf,
        #[command(flatten)]
        overrides: Overrides,
        /// Print the result record as one JSON line.
        #[arg(long)]
        json: bool,
        /// Off-centre phases solved side by side, each on its share of the cores (`--jobs 2` on
        /// 2 cores: one thread per phase; B3 off the axis with 4 phases in 91 s instead of 120 s,
        /// for 5.0 GB instead of 2.7 GB; docs/performance.md). The thread count changes only the
        /// rounding of the numbers.
        #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=64))]
        jobs: u32,
    },
    /// Run many cases with `run`: a progress line per case, resumable (cases whose
    /// DIR/<set>/<robot>/result.json exists are skipped), continuing past a failing case (listed
    /// at the end, exit status 1). Writes DIR/summary.csv and DIR/results.jsonl (for `compare`).
    Sweep {
        /// Case files or folders.
        #[arg(required = true)]
        inputs: Vec<PathBuf>,
        /// Output folder.
        #[arg(long, short = 'o', default_value = "sweep")]
        out: PathBuf,
        #[command(flatten)]
        overrides: Overrides,
        /// Cases run side by side, each on its share of the cores (`--jobs 2` on 2 cores: one
        /// thread per case, the costliest cases first). On this project's 2-core machine the 31
        /// thesis cases at the standard preset took 1072 s instead of 1831 s, for 5.5 GB instead
        /// of 3.5 GB (docs/performance.md). The thread count changes only the rounding of the
        /// numbers; `peak_rss_mb` in the records is then the peak of all the cases running
        /// together.
        #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=64))]
        jobs: u32,
    },
    /// Transient ALE Navier-Stokes: the thesis' CFD method, from rest over `ale.revolutions`.
    ///
    /// Meshes the reference geometry (the thesis' straight tail cylinder for `ale.motion = wave`,
    /// the tail of `solver.tail_model` for `rigid-rotation`: the whole mesh turns with the tail,
    /// off the channel axis with a radial map that keeps the wall in place — use 16 steps per
    /// revolution there), moves it with the prescribed mesh motion, and steps
    /// Navier-Stokes (BDF2, mu* = 1/Re from the case's fluid and frequency) with the swimmer's
    /// forward speed U and body rate Omega solved implicitly at every step. Prints a progress
    /// line per step (U*, Omega*, Q*, mesh quality); writes DIR/series.csv (every step),
    /// DIR/result.json (min / max / average over the last revolution, cost), DIR/checkpoint.json
    /// (every revolution; --restart continues from it) and, with `output.vtk`, VTK snapshots
    /// DIR/snapshots/*.vtu every `ale.snapshot_every` steps (and the last) with DIR/flow.pvd for
    /// ParaView.
    Ale {
        /// Case file.
        case: PathBuf,
        /// Output folder.
        #[arg(long, short = 'o', default_value = "results-ale")]
        out: PathBuf,
        /// Override `mesh.preset`.
        #[arg(long, value_enum)]
        preset: Option<PresetArg>,
        /// Override `ale.motion`.
        #[arg(long, value_enum)]
        motion: Option<AleMotionArg>,
        /// Override `solver.tail_model` (with `--motion rigid-rotation`: the true helix or the
        /// thesis' wave-displaced cylinder; `wave` is always the travelling wave).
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
        /// Also solve the quasi-steady Stokes mobility of the same tail model on the initial
        /// mesh (the Re -> 0 limit) and report the difference.
        #[arg(long)]
        quasi_steady: bool,
        /// Continue from DIR/checkpoint.json.
        #[arg(long)]
        restart: bool,
        /// Print the result record as one JSON line.
        #[arg(long)]
        json: bool,
    },
    /// Validate case files without running anything.
    Check {
        /// Case files or folders.
        #[arg(required = true)]
        inputs: Vec<PathBuf>,
    },
}

/// Case-file settings that `run` and `sweep` can override from the command line.
#[derive(clap::Args)]
struct Overrides {
    /// Override `mesh.preset`.
    #[arg(long, value_enum)]
    preset: Option<PresetArg>,
    /// Override `solver.phases` (tail phases per revolution, off-centre cases).
    #[arg(long)]
    phases: Option<u32>,
    /// Override `solver.tail_model`.
    #[arg(long, value_enum)]
    tail_model: Option<TailModelArg>,
}

impl Overrides {
    /// Apply to `c` (read from `path`) and validate again, so an out-of-range override is the
    /// same clear error as in a case file.
    fn apply(&self, path: &Path, c: &mut helisim::case::Case) -> Result<(), CaseError> {
        if let Some(p) = self.preset {
            c.mesh.preset = preset_of(p);
        }
        if let Some(n) = self.phases {
            c.solver.phases = n;
        }
        if let Some(t) = self.tail_model {
            c.solver.tail_model = tail_model_of(t);
        }
        c.validate().map_err(|e| e.with_path(&format!("{} with command-line overrides", path.display())))
    }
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
    /// The whole mesh turning with the tail (off the axis with the wall map).
    RigidRotation,
}

#[derive(Clone, Copy, ValueEnum)]
enum TailModelArg {
    RigidHelix,
    TravellingWave,
}

fn tail_model_of(t: TailModelArg) -> helisim::case::TailModel {
    match t {
        TailModelArg::RigidHelix => helisim::case::TailModel::RigidHelix,
        TailModelArg::TravellingWave => helisim::case::TailModel::TravellingWave,
    }
}

fn preset_of(p: PresetArg) -> helisim::case::MeshPreset {
    match p {
        PresetArg::Coarse => helisim::case::MeshPreset::Coarse,
        PresetArg::Standard => helisim::case::MeshPreset::Standard,
        PresetArg::Fine => helisim::case::MeshPreset::Fine,
    }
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

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // A closed pipe (`helisim rft ... | head`) is the reader's choice, not an error.
            if e.downcast_ref::<std::io::Error>().is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe) {
                return ExitCode::SUCCESS;
            }
            if let Some(ce) = e.downcast_ref::<CaseError>() {
                eprintln!("error: {ce}");
                return ExitCode::from(2);
            }
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}

/// The thesis' numbers for the table view of `helisim rft` (experiment sets only).
fn thesis_column(case: &helisim::case::Case, opts: rft::RftOptions) -> String {
    use helisim::case::CaseSet;
    let channel = match case.case.set {
        CaseSet::Channel1Experiment => 1,
        CaseSet::Channel2Experiment => 2,
        _ => return String::new(),
    };
    let v = reference::thesis_values(channel, &case.case.name, opts.coefficients == Coefficients::Lauga);
    let rft = v.rft.map_or("-".into(), |(u, w, f)| format!("{u:.4e}, {w:.4} ({f} Hz)"));
    let exp = v.experiment.map_or("-".into(), |(u, w)| format!("{u:.4e}, {w:.4}"));
    format!("{rft} | {exp}")
}

fn run(cli: Cli) -> Result<()> {
    let stdout = std::io::stdout();
    let mut so = stdout.lock();
    match cli.command {
        Command::Rft { inputs, variant, coefficients, body_drag, json, trajectory } => {
            let cases = load_cases(&inputs)?;
            let mut lines = Vec::new();
            if !json {
                writeln!(
                    so,
                    "{:<8} {:<20} {:<26} {:>9} {:>12} {:>10} {:>10} {:>10} {:>9} {:>9} {:>8}   thesis RFT U, Omega (at its f) | measured U, Omega",
                    "case",
                    "set",
                    "model",
                    "f [Hz]",
                    "U [m/s]",
                    "Omega[Hz]",
                    "U*",
                    "Omega*",
                    "Cn",
                    "Ct",
                    "U/V",
                )?;
            }
            for (path, case) in &cases {
                let mut opts = rft::RftOptions::from_case(case);
                if let Some(v) = variant {
                    opts.variant = match v {
                        VariantArg::Thesis => RftVariant::Thesis,
                        VariantArg::Corrected => RftVariant::Corrected,
                    };
                }
                if let Some(c) = coefficients {
                    opts.coefficients = match c {
                        CoefficientsArg::Lighthill => Coefficients::Lighthill,
                        CoefficientsArg::Lauga => Coefficients::Lauga,
                    };
                }
                if let Some(b) = body_drag {
                    opts.body_drag = match b {
                        BodyDragArg::Tuned => BodyDrag::Tuned,
                        BodyDragArg::Prolate => BodyDrag::Prolate,
                    };
                }
                let sol = rft::solve(case, opts).with_context(|| format!("{}", path.display()))?;
                let rec = sol.to_record(case);
                if json {
                    writeln!(so, "{}", serde_json::to_string(&rec)?)?;
                } else {
                    writeln!(
                        so,
                        "{:<8} {:<20} {:<26} {:>9.4} {:>12.4e} {:>10.5} {:>10.5} {:>10.5} {:>9.4} {:>9.4} {:>8.4}   {}",
                        rec.case,
                        rec.set,
                        rec.model,
                        rec.f_hz,
                        rec.u_m_s,
                        rec.omega_hz,
                        rec.u_star,
                        rec.omega_star,
                        rec.cn.unwrap_or(f64::NAN),
                        rec.ct.unwrap_or(f64::NAN),
                        rec.u_over_v,
                        thesis_column(case, opts)
                    )?;
                }
                if let Some(dir) = &trajectory {
                    let revs = case.rft.trajectory_revolutions;
                    let duration = revs / case.fluid.frequency;
                    let samples = ((revs * 50.0).ceil() as usize).clamp(10, 100_000);
                    let traj = rft::trajectory::integrate(&sol, duration, samples);
                    let mut csv = String::from("t_s,x_m,y_m,z_m,q_w,q_x,q_y,q_z\n");
                    for p in &traj {
                        let q = p.orientation.quaternion();
                        csv.push_str(&format!(
                            "{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e}\n",
                            p.t, p.position.x, p.position.y, p.position.z, q.w, q.i, q.j, q.k
                        ));
                    }
                    let file = dir.join(format!(
                        "{}_{}_{}_trajectory.csv",
                        case.case.set.as_str(),
                        case.case.name.replace('*', "star"),
                        rec.model
                    ));
                    lines.push(file.clone());
                    atomic::write(&file, csv.as_bytes()).with_context(|| format!("writing {}", file.display()))?;
                }
            }
            for f in lines {
                eprintln!("wrote {}", f.display());
            }
            Ok(())
        }
        Command::Compare { results, references, out, title } => {
            let mut records = Vec::new();
            for p in &results {
                let text = std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
                records.extend(record::parse_json_lines(&text, &p.display().to_string()).map_err(anyhow::Error::msg)?);
            }
            let mut sources = compare::sources_from_records(&records);
            for r in &references {
                let table = if Path::new(r).exists() {
                    let text = std::fs::read_to_string(r).with_context(|| format!("reading {r}"))?;
                    let stem = Path::new(r).file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
                    reference::Table::parse(&stem, &text)?
                } else {
                    reference::Table::builtin(r)?
                };
                let s = compare::sources_from_table(&table)?;
                anyhow::ensure!(!s.is_empty(), "{r}: not a recognised reference table (experiments, rft or comsol)");
                sources.extend(s);
            }
            let rep = compare::report(&title, &sources);
            atomic::write(&out.join("comparison.md"), rep.markdown.as_bytes())?;
            atomic::write(&out.join("comparison.csv"), rep.csv.as_bytes())?;
            for (name, svg) in &rep.plots {
                atomic::write(&out.join(name), svg.as_bytes())?;
            }
            write!(so, "{}", rep.markdown)?;
            eprintln!("wrote {} (comparison.md, comparison.csv, {} plots)", out.display(), rep.plots.len());
            Ok(())
        }
        Command::Cases { out } => {
            let cases = catalogue::thesis_cases()?;
            for c in &cases {
                let p = out.join(c.case.set.as_str()).join(catalogue::file_name(c));
                atomic::write(&p, catalogue::render(c).as_bytes())?;
            }
            eprintln!("wrote {} case files under {}", cases.len(), out.display());
            Ok(())
        }
        Command::Validate { json } => {
            let checks = helisim::validation::all_checks();
            if json {
                writeln!(so, "{}", serde_json::to_string_pretty(&checks)?)?;
            } else {
                writeln!(so, "| problem | quantity | computed | exact | rel. error | tolerance | DOFs | time [s] | |")?;
                writeln!(so, "|---|---|---:|---:|---:|---:|---:|---:|---|")?;
                let opt = |v: Option<f64>| v.map_or("-".to_string(), |x| format!("{x:.4e}"));
                for c in &checks {
                    writeln!(
                        so,
                        "| {} | {} | {:.6e} | {} | {} | {} | {} | {:.1} | {} |",
                        c.problem,
                        c.quantity,
                        c.computed,
                        opt(c.exact),
                        opt(c.rel_error),
                        opt(c.tolerance),
                        c.dofs,
                        c.seconds,
                        if c.exact.is_none() {
                            "reported"
                        } else if c.passed {
                            "ok"
                        } else {
                            "FAILED"
                        }
                    )?;
                }
            }
            let failed = checks.iter().filter(|c| !c.passed).count();
            anyhow::ensure!(failed == 0, "{failed} verification checks failed");
            Ok(())
        }
        Command::Mesh { case, out, msh, json } => {
            let (_, case) = load_cases(&[case])?.remove(0);
            let (mesh, report) = build_mesh(&case)?;
            write_mesh_files(&mesh, &out, msh.as_deref())?;
            let stats = mesh_json(&case, &report);
            let mut o = std::io::stdout().lock();
            if json {
                writeln!(o, "{stats}")?;
            } else {
                let z = helisim::swimming::mesh_sizes(&case);
                writeln!(
                    o,
                    "sizes: tail {} body {} wall {} far {} grading {} (preset {:?}, replaced by any explicit mesh sizes)",
                    z.tail, z.body, z.wall, z.far, z.grading, case.mesh.preset
                )?;
                writeln!(o, "{}", mesh_table(&report))?;
                writeln!(o, "wrote {}", out.display())?;
            }
            Ok(())
        }
        Command::Run { case, out, overrides, json, jobs } => {
            let (path, mut case) = load_cases(&[case])?.remove(0);
            overrides.apply(&path, &mut case)?;
            run_case(&case, &out, if json { Print::Json } else { Print::Line }, "", jobs as usize).map(|_| ())
        }
        Command::Sweep { inputs, out, overrides, jobs } => {
            let mut cases = load_cases(&inputs)?;
            for (path, c) in &mut cases {
                overrides.apply(path, c)?;
            }
            // The sweep's workers print their result lines themselves: a held stdout lock would
            // block them for good.
            drop(so);
            sweep(&cases, &out, jobs as usize)
        }
        Command::Ale {
            case,
            out,
            preset,
            motion,
            tail_model,
            steps_per_revolution,
            revolutions,
            snapshot_every,
            quasi_steady,
            restart,
            json,
        } => {
            let (path, mut case) = load_cases(&[case])?.remove(0);
            if let Some(t) = tail_model {
                case.solver.tail_model = tail_model_of(t);
            }
            if let Some(p) = preset {
                case.mesh.preset = preset_of(p);
            }
            if let Some(m) = motion {
                case.ale.motion = match m {
                    AleMotionArg::Wave => helisim::case::AleMotion::Wave,
                    AleMotionArg::RigidRotation => helisim::case::AleMotion::RigidRotation,
                };
            }
            if let Some(n) = steps_per_revolution {
                case.ale.steps_per_revolution = n;
            }
            if let Some(r) = revolutions {
                case.ale.revolutions = r;
            }
            if let Some(n) = snapshot_every {
                case.ale.snapshot_every = n;
            }
            case.validate().map_err(|e| e.with_path(&format!("{} with command-line overrides", path.display())))?;
            ale_case(&case, &out, quasi_steady, restart, json)
        }
        Command::Check { inputs } => {
            let cases = load_cases(&inputs)?;
            writeln!(so, "{} case files are valid", cases.len())?;
            Ok(())
        }
    }
}

/// Relative inlet-outlet flux imbalance above which `run` warns: valid meshes balance to the
/// solver's precision (at most 1.5e-9 over the 31-case sweep's 64 phase solves, docs/validation.md);
/// A2 with `mesh.shell_size = 1.3`, whose tail surface covered spots twice (tail area +0.69 %)
/// until the shell's fold was mended (2026-12-22), lost 2.0e-3.
const FLUX_IMBALANCE_WARNING: f64 = 1e-6;

/// The warning `run` prints for a phase whose flow loses more than [`FLUX_IMBALANCE_WARNING`] of
/// its flux between the inlet and the outlet (`FreeSwimming::flux_imbalance`), if it does.
fn flux_warning(case: &str, phase_deg: f64, imbalance: f64) -> Option<String> {
    (imbalance.abs() > FLUX_IMBALANCE_WARNING).then(|| {
        format!(
            "warning: the flow on the mesh of {case} (tail phase {phase_deg} deg) loses {:.2e} of its flux between the \
             inlet and the outlet, which a valid mesh does not: does the tail surface cover itself twice? \
             (docs/meshing.md)",
            imbalance.abs()
        )
    })
}

/// The case's mesh; a mesh that misses the mesher's targets (angles, volume and areas; the
/// presets meet them on every thesis robot, explicit sizes need not) is used, with a warning on
/// stderr naming each miss.
fn build_mesh(case: &helisim::case::Case) -> Result<(meshing::TetMesh, meshing::swimmer::MeshReport)> {
    let d = helisim::swimming::domain(case);
    let (mesh, report) = meshing::swimmer::swimmer_mesh(&d, &helisim::swimming::mesh_sizes(case))
        .map_err(|e| anyhow::anyhow!("meshing case {}: {e}", case.case.name))?;
    for miss in report.target_misses() {
        eprintln!(
            "warning: the mesh of {} (tail phase {} deg) misses a target: {miss} (docs/meshing.md)",
            case.case.name, case.tail.phase_deg
        );
    }
    Ok((mesh, report))
}

fn write_mesh_files(mesh: &meshing::TetMesh, out: &Path, msh: Option<&Path>) -> Result<()> {
    use helisim::vtk;
    vtk::write(vtk::volume(mesh, &[], &[]), out).with_context(|| format!("writing {}", out.display()))?;
    let boundary = out.with_extension("boundary.vtu");
    vtk::write(vtk::boundary(mesh, &[]), &boundary).with_context(|| format!("writing {}", boundary.display()))?;
    if let Some(m) = msh {
        atomic::write(m, meshing::gmsh::write_msh(mesh).as_bytes())
            .with_context(|| format!("writing {}", m.display()))?;
    }
    Ok(())
}

fn mesh_json(case: &helisim::case::Case, r: &meshing::swimmer::MeshReport) -> serde_json::Value {
    let q = &r.quality;
    let [ev, et, eb] = r.errors();
    serde_json::json!({
        "case": case.case.name, "set": case.case.set.as_str(),
        "sizes": sizes_json(&helisim::swimming::mesh_sizes(case)),
        "tets": q.tets, "nodes": q.nodes, "vertices": q.vertices, "taylor_hood_dofs": r.taylor_hood_dofs,
        "min_dihedral_deg": q.min_dihedral, "max_dihedral_deg": q.max_dihedral,
        "dihedral_histogram_10deg": q.histogram.to_vec(), "min_curved_jacobian_ratio": q.min_jacobian_ratio,
        "volume": r.volume.0, "volume_exact": r.volume.1, "volume_error": ev,
        "tail_area": r.tail_area.0, "tail_area_exact": r.tail_area.1, "tail_area_error": et,
        "body_area": r.body_area.0, "body_area_exact": r.body_area.1, "body_area_error": eb,
        "tail_edges_around": r.tail_edges_around, "straight_boundary_edges": r.straight_boundary_edges,
        "lattice_shift": r.lattice_shift, "target_misses": r.target_misses(),
        "straightened_edges": r.straightened_edges, "closed_tets_split": r.closed_split, "seconds": r.seconds,
        "shell": r.shell.map(|s| serde_json::json!({
            "ratio": s.ratio, "triangles": s.triangles, "tets": s.tets, "max_rho_kappa": s.rho_kappa,
            "resplit_prisms": s.resplit, "surface_flips": s.surface_flips, "surface_slides": s.surface_slides, "filament_slides": s.filament_slides, "rim_gap": s.rim_gap,
        })),
        "refill_dropped": r.refill_dropped,
        "refill": r.refill.as_ref().map(|f| serde_json::json!({
            "carved_tets": f.tets[0], "stripped_tets": f.tets[1], "refined_tets": f.tets[2], "refilled_tets": f.tets[3],
            "collapsed": f.collapsed, "inserted": f.refine.inserted, "shape_flips": f.shape_flips, "moves": f.moves,
        })),
    })
}

/// The sizes a mesh was made with, for the records: presets alone do not say it once explicit
/// sizes override them.
fn sizes_json(z: &meshing::swimmer::MeshSizes) -> serde_json::Value {
    let mut v = serde_json::json!({"tail": z.tail, "body": z.body, "wall": z.wall, "far": z.far, "grading": z.grading, "root": z.root, "far_aspect": z.far_aspect, "refill_above": z.refill_above});
    if let Some(shell) = z.shell {
        v["shell_ratio"] = shell.ratio.into();
        v["shell_layers"] = shell.layers.into();
        v["shell_size"] = shell.size.into();
    }
    v
}

fn mesh_table(r: &meshing::swimmer::MeshReport) -> String {
    let q = &r.quality;
    let [ev, et, eb] = r.errors();
    let mut s = format!(
        "tetrahedra {}  nodes {}  vertices {}  Taylor-Hood DOFs {}\n\
         dihedral angles {:.2} .. {:.2} deg, min curved Jacobian ratio {:.3}\n\
         volume error {:+.2e}, tail area {:+.2e}, body area {:+.2e}; {:.1} edges around the filament\n\
         boundary edges left straight: {} at creases, {} to keep elements valid; {} closed tetrahedra split; {:.2} s\n\
         dihedral histogram (10-degree bins):",
        q.tets,
        q.nodes,
        q.vertices,
        r.taylor_hood_dofs,
        q.min_dihedral,
        q.max_dihedral,
        q.min_jacobian_ratio,
        ev,
        et,
        eb,
        r.tail_edges_around,
        r.straight_boundary_edges,
        r.straightened_edges,
        r.closed_split,
        r.seconds
    );
    for (k, n) in q.histogram.iter().enumerate() {
        if *n > 0 {
            s += &format!(" {}-{}: {n}", 10 * k, 10 * k + 10);
        }
    }
    if let Some(shell) = r.shell {
        s += &format!(
            "\ntail shell: radius ratio {:.2}, {} offset-tube triangles swept into {} tetrahedra ({} surface flips and {} slides before, {} prisms split otherwise than by the minimum-index rule, {} filament slides after), largest rho kappa {:.2}, rim {:.1e} from the rear face",
            shell.ratio, shell.triangles, shell.tets, shell.surface_flips, shell.surface_slides, shell.resplit, shell.filament_slides, shell.rho_kappa, shell.rim_gap
        );
    }
    if let Some(f) = &r.refill {
        s += &format!(
            "\neconomy fill (mesh.refill_above): the carved part's {} tetrahedra refilled to {} ({} collapses, {} insertions, {} shape flips)",
            f.tets[0], f.tets[3], f.collapsed, f.refine.inserted, f.shape_flips
        );
    }
    if r.refill_dropped {
        s += "\neconomy fill dropped: the refilled mesh missed the angle targets, remade without it";
    }
    s
}

/// `helisim run` on one case, its off-centre phases `jobs` at a time ([`helisim::side_by_side`]);
/// `tag` starts every progress line (the case's name when cases run side by side).
fn run_case(
    case: &helisim::case::Case,
    out: &Path,
    print: Print,
    tag: &str,
    jobs: usize,
) -> Result<record::ResultRecord> {
    use helisim::case::TailModel;
    let travelling = case.solver.tail_model == TailModel::TravellingWave;
    if !travelling && case.mesh.tail_form != helisim::case::TailForm::Helix {
        anyhow::bail!("`run` with the rigid-helix model needs mesh.tail_form = \"helix\"");
    }
    let t0 = std::time::Instant::now();
    // On the axis one tail phase is exact (rotation symmetry); off the axis the tail's angle
    // relative to the wall matters, and the quasi-steady state is averaged over `solver.phases`
    // equally spaced phases of one revolution.
    let phases: Vec<f64> = if case.placement.offset == 0.0 {
        vec![case.tail.phase_deg]
    } else {
        let n = case.solver.phases;
        (0..n).map(|k| case.tail.phase_deg + 360.0 * k as f64 / n as f64).collect()
    };
    let chi = case.tail.helix().handedness().chi();
    // One phase: its row of `per_phase`, and for the first phase the mesh and flow that the
    // VTK output shows (the others are dropped as soon as they are solved).
    let solve_phase = |k: usize| -> Result<_> {
        let phase = phases[k];
        let mut c = case.clone();
        c.tail.phase_deg = phase;
        eprintln!("{tag}[phase {}/{}, {phase:.1} deg] meshing {} ...", k + 1, phases.len(), case.case.name);
        let (mesh, report) = build_mesh(&c)?;
        eprintln!(
            "{tag}      {} tetrahedra, {} Taylor-Hood DOFs, {:.1} s; factorising and solving three unit problems ...",
            report.quality.tets, report.taylor_hood_dofs, report.seconds
        );
        let d = helisim::swimming::domain(&c);
        let motion = if travelling {
            helisim::swimming::TailMotion::TravellingWave(&d.helix)
        } else {
            helisim::swimming::TailMotion::RigidRotation
        };
        let fs =
            helisim::swimming::free_swimming_with(&mesh, chi, motion).map_err(|e| anyhow::anyhow!("solver: {e}"))?;
        eprintln!(
            "{tag}      U* = {:.5e}, Omega* = {:.5}, Q* = {:.4e} ({:.1} s + {:.1} s; refinement steps, residuals {:?})",
            fs.u_star, fs.omega_star, fs.q_star, fs.seconds.0, fs.seconds.1, fs.solves
        );
        if let Some(warning) = flux_warning(&case.case.name, phase, fs.flux_imbalance) {
            eprintln!("{warning}");
        }
        // Each phase has a mesh of its own (the tail turned in the lattice), so each row says
        // what its mesh was: off the axis a phase's mesh can be worse than the first one's.
        let q = &report.quality;
        let row = serde_json::json!({
            "phase_deg": phase, "U_star": fs.u_star, "Omega_star": fs.omega_star, "Q_star": fs.q_star,
            "flux_imbalance": fs.flux_imbalance,
            "tets": q.tets, "min_dihedral_deg": q.min_dihedral, "max_dihedral_deg": q.max_dihedral,
            "min_curved_jacobian_ratio": q.min_jacobian_ratio, "target_misses": report.target_misses(),
        });
        Ok((row, (k == 0).then_some((mesh, report, fs))))
    };
    let mut per_phase = Vec::new();
    let mut first = None;
    for solved in helisim::side_by_side::run(phases.len(), jobs, solve_phase)? {
        let (row, kept) = solved?;
        per_phase.push(row);
        first = first.or(kept);
    }
    let (mesh, report, mut fs) = first.expect("the first phase keeps its mesh");
    let stat = |key: &str| {
        let v: Vec<f64> = per_phase.iter().map(|p| p[key].as_f64().unwrap_or(f64::NAN)).collect();
        let avg = v.iter().sum::<f64>() / v.len() as f64;
        (avg, v.iter().copied().fold(f64::INFINITY, f64::min), v.iter().copied().fold(f64::NEG_INFINITY, f64::max))
    };
    let (u_avg, u_min, u_max) = stat("U_star");
    let (w_avg, w_min, w_max) = stat("Omega_star");
    let (q_avg, q_min, q_max) = stat("Q_star");
    // The worst angles over every phase's mesh: the quality the averaged result stands on.
    let (_, min_dihedral, _) = stat("min_dihedral_deg");
    let (_, _, max_dihedral) = stat("max_dihedral_deg");
    let phase0 = (fs.u_star, fs.omega_star, fs.q_star);
    fs.u_star = u_avg;
    fs.omega_star = w_avg;
    fs.q_star = q_avg;
    let f = case.fluid.frequency;
    let d = case.fluid.length_unit;
    let mut rec = record::ResultRecord {
        case: case.case.name.clone(),
        set: case.case.set.as_str().to_string(),
        model: if travelling { "fem-mobility-travelling-wave" } else { "fem-mobility-rigid-helix" }.into(),
        f_hz: f,
        amplitude_mm: case.tail.amplitude * d * 1e3,
        wavelength_mm: case.tail.wavelength * d * 1e3,
        u_m_s: fs.u_star * f * d,
        omega_hz: fs.omega_star * f / (2.0 * std::f64::consts::PI),
        u_star: fs.u_star,
        omega_star: fs.omega_star,
        q_star: Some(fs.q_star),
        cn: None,
        ct: None,
        u_over_v: 0.0,
        extra: serde_json::Map::new(),
    };
    rec.u_over_v = fs.u_star / record::wave_speed(1.0, case.tail.amplitude, case.tail.wavelength);
    let peak = peak_rss_mb();
    let extra = serde_json::json!({
        "Q_m3_s": fs.q_star * f * d.powi(3),
        "U_star_traction": fs.u_star_traction, "Omega_star_traction": fs.omega_star_traction,
        "motor_torque_star": fs.motor_torque, "power_star": fs.power,
        "loads": fs.loads, "unit_loads_translation_body_tail": fs.unit_loads,
        "tets": report.quality.tets, "dofs": fs.dofs.0, "free_dofs": fs.dofs.1, "solves": fs.solves,
        "mesh_seconds": report.seconds, "factor_seconds": fs.seconds.0, "solve_seconds": fs.seconds.1,
        "total_seconds": t0.elapsed().as_secs_f64(), "peak_rss_mb": peak, "threads": rayon::current_num_threads(),
        "mesh_preset": format!("{:?}", case.mesh.preset).to_lowercase(),
        "mesh_sizes": sizes_json(&helisim::swimming::mesh_sizes(case)),
        "min_dihedral_deg": min_dihedral, "max_dihedral_deg": max_dihedral,
        "phases": per_phase.len(), "per_phase": per_phase,
        "U_star_min": u_min, "U_star_max": u_max, "Omega_star_min": w_min, "Omega_star_max": w_max,
        "Q_star_min": q_min, "Q_star_max": q_max,
    });
    if let serde_json::Value::Object(m) = extra {
        rec.extra = m;
    }
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let line = serde_json::to_string(&rec)?;
    atomic::write(&out.join("result.json"), format!("{line}\n").as_bytes())?;
    let csv = format!(
        "case,set,model,U_star,Omega_star,Q_star,U_m_s,Omega_hz,tets,dofs,seconds\n{},{},{},{:.8e},{:.8e},{:.8e},{:.8e},{:.8e},{},{},{:.2}\n",
        rec.case, rec.set, rec.model, rec.u_star, rec.omega_star, fs.q_star, rec.u_m_s, rec.omega_hz,
        report.quality.tets, fs.dofs.0, t0.elapsed().as_secs_f64()
    );
    atomic::write(&out.join("result.csv"), csv.as_bytes())?;
    if case.output.vtk {
        eprintln!("{tag}[3/3] writing VTK ...");
        use helisim::vtk::{self, Field};
        let lab = fs.flow.velocity.clone();
        let swimmer: Vec<f64> = lab.chunks(3).flat_map(|u| [u[0] - phase0.0, u[1], u[2]]).collect();
        let fields = [
            Field::vector("velocity_lab", lab),
            Field::vector("velocity_swimmer_frame", swimmer),
            Field::scalar("pressure", fs.flow.pressure.clone()),
        ];
        let vort = [Field::vector("vorticity", helisim::swimming::vorticity(&mesh, &fs.flow.velocity))];
        let flow = out.join("flow.vtu");
        vtk::write(vtk::volume(&mesh, &fields, &vort), &flow).with_context(|| format!("writing {}", flow.display()))?;
        let surface = out.join("swimmer.vtu");
        vtk::write(vtk::boundary(&mesh, &fields), &surface)
            .with_context(|| format!("writing {}", surface.display()))?;
    }
    match print {
        Print::Json => println!("{line}"),
        Print::Line => println!(
            "{}: U* = {:.5e} ({:.4e} m/s), Omega* = {:.5} ({:.4} Hz), Q* = {:.4e}; {} tets, {} DOFs, {:.1} s, peak {:.0} MB",
            rec.case, rec.u_star, rec.u_m_s, rec.omega_star, rec.omega_hz, fs.q_star, report.quality.tets, fs.dofs.0,
            t0.elapsed().as_secs_f64(), peak
        ),
    }
    Ok(rec)
}

/// `helisim ale`: one transient run with progress, series, snapshots and checkpoints.
fn ale_case(case: &helisim::case::Case, out: &Path, quasi_steady: bool, restart: bool, json: bool) -> Result<()> {
    use helisim::ale::output::{write_series, Checkpoint, Snapshots};
    use helisim::ale::swimmer::{last_revolution, AleCase};
    use std::io::IsTerminal;
    let t0 = std::time::Instant::now();
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    eprintln!("meshing {} ({:?} reference, {:?} preset) ...", case.case.name, case.ale.motion, case.mesh.preset);
    let run = AleCase::new(case)?;
    let q = &run.report.quality;
    let dofs = helisim::fem::TaylorHood::new(&run.mesh).len();
    eprintln!(
        "      {} tetrahedra, {} Taylor-Hood DOFs, dihedral {:.1}-{:.1} deg, {:.1} s; mu* = 1/Re = {:.4}, dt = 1/{}, {} steps",
        q.tets, dofs, q.min_dihedral, q.max_dihedral, run.report.seconds, run.settings.mu, run.steps_per_revolution, run.total_steps
    );
    let checkpoint_path = out.join("checkpoint.json");
    let resumed = if restart {
        let c = Checkpoint::load(&checkpoint_path)?;
        if c.case != case.case.name || c.steps_per_revolution != run.steps_per_revolution || c.dofs != dofs {
            anyhow::bail!(
                "{} belongs to another run (case {}, {} steps per revolution, {} DOFs; this one: {}, {}, {})",
                checkpoint_path.display(),
                c.case,
                c.steps_per_revolution,
                c.dofs,
                case.case.name,
                run.steps_per_revolution,
                dofs
            );
        }
        eprintln!("      restarting from step {} (t = {:.4})", c.state.step, c.state.t);
        Some((c.state, c.samples))
    } else {
        None
    };
    let start_step = resumed.as_ref().map_or(0, |(s, _)| s.step);
    let mut snapshots = Snapshots::resume(out, start_step, run.settings.dt);
    let tty = std::io::stderr().is_terminal();
    let every = case.ale.snapshot_every as usize;
    let steps_per_rev = run.steps_per_revolution;
    let total = run.total_steps;
    let vtk = case.output.vtk;
    let name = case.case.name.clone();
    let samples = run.run(resumed, |flow, s, all| {
        let done = s.step - start_step;
        let eta = t0.elapsed().as_secs_f64() / done as f64 * (total - s.step) as f64;
        let line = format!(
            "step {:>5}/{total} t = {:.4}  U* = {:+.5e}  Omega* = {:+.5}  Q* = {:+.4e}  min dihedral {:.1}  GMRES {:>3}{}  {:.1} s/step, ~{:.0} s to go",
            s.step, s.t, s.u_star, s.omega_star, s.q_star, s.min_dihedral, s.gmres_iterations,
            if s.refactorised { " (refactorised)" } else { "" }, s.seconds, eta
        );
        if tty {
            eprint!("\r{line}\x1b[K");
        } else {
            eprintln!("{line}");
        }
        write_series(&out.join("series.csv"), all)?;
        let last = s.step == total;
        if vtk && ((every > 0 && s.step % every == 0) || last) {
            snapshots.write(flow, s.step, s.u_star)?;
        }
        if s.step % steps_per_rev == 0 || last {
            Checkpoint { case: name.clone(), steps_per_revolution: steps_per_rev, dofs, state: flow.state.clone(), samples: all.to_vec() }
                .save(&checkpoint_path)?;
        }
        Ok(())
    })?;
    if tty {
        eprintln!();
    }
    let summary = last_revolution(&samples, steps_per_rev);
    // The reference is an extra: its failure is reported in the record, the run's results stand.
    let (reference, reference_error) = if quasi_steady {
        eprintln!("quasi-steady Stokes mobility on the initial mesh ...");
        match run.quasi_steady() {
            Ok(r) => (Some(r), None),
            Err(e) => {
                eprintln!("   quasi-steady reference failed: {e}");
                (None, Some(e.to_string()))
            }
        }
    } else {
        (None, None)
    };
    let (u, w, qq) = match &summary {
        Some(s) => (s.u_star.avg, s.omega_star.avg, s.q_star.avg),
        None => {
            let l = samples.last().expect("at least one step");
            (l.u_star, l.omega_star, l.q_star)
        }
    };
    let f = case.fluid.frequency;
    let d = case.fluid.length_unit;
    let step_seconds: Vec<f64> = samples.iter().map(|s| s.seconds).collect();
    let mut rec = record::ResultRecord {
        case: case.case.name.clone(),
        set: case.case.set.as_str().to_string(),
        model: helisim::ale::swimmer::model_label(case).into(),
        f_hz: f,
        amplitude_mm: case.tail.amplitude * d * 1e3,
        wavelength_mm: case.tail.wavelength * d * 1e3,
        u_m_s: u * f * d,
        omega_hz: w * f / (2.0 * std::f64::consts::PI),
        u_star: u,
        omega_star: w,
        q_star: Some(qq),
        cn: None,
        ct: None,
        u_over_v: u / record::wave_speed(1.0, case.tail.amplitude, case.tail.wavelength),
        extra: serde_json::Map::new(),
    };
    let worst_dihedral = samples.iter().map(|s| s.min_dihedral).fold(f64::INFINITY, f64::min);
    let worst_jacobian = samples.iter().map(|s| s.min_jacobian).fold(f64::INFINITY, f64::min);
    let extra = serde_json::json!({
        "last_revolution": summary, "Re": 1.0 / run.settings.mu,
        "steps_per_revolution": steps_per_rev, "steps": samples.len(), "revolutions": samples.len() as f64 / steps_per_rev as f64,
        "factorisations_this_run": samples.iter().filter(|s| s.refactorised).count(),
        "gmres_iterations_total": samples.iter().map(|s| s.gmres_iterations).sum::<usize>(),
        "seconds_per_step_mean": step_seconds.iter().sum::<f64>() / step_seconds.len() as f64,
        "tets": q.tets, "dofs": dofs, "mesh_seconds": run.report.seconds,
        "total_seconds": t0.elapsed().as_secs_f64(), "peak_rss_mb": peak_rss_mb(),
        "mesh_preset": format!("{:?}", case.mesh.preset).to_lowercase(),
        "mesh_sizes": sizes_json(&helisim::ale::swimmer::reference_sizes(case, &helisim::ale::swimmer::reference_domain(case))),
        "reference_min_dihedral_deg": q.min_dihedral,
        "deformed_min_dihedral_deg": worst_dihedral, "deformed_min_jacobian": worst_jacobian,
        "quasi_steady": reference.as_ref().map(|r| serde_json::json!({"U_star": r.u_star, "Omega_star": r.omega_star, "Q_star": r.q_star})),
        "quasi_steady_error": reference_error,
    });
    if let serde_json::Value::Object(m) = extra {
        rec.extra = m;
    }
    let line = serde_json::to_string(&rec)?;
    atomic::write(&out.join("result.json"), format!("{line}\n").as_bytes())?;
    if json {
        println!("{line}");
    } else {
        match &summary {
            Some(s) => println!(
                "{}: last revolution U* = {:.5e} [{:.5e}, {:.5e}], Omega* = {:.5} [{:.5}, {:.5}], Q* = {:.4e} [{:.4e}, {:.4e}]",
                rec.case, s.u_star.avg, s.u_star.min, s.u_star.max, s.omega_star.avg, s.omega_star.min, s.omega_star.max,
                s.q_star.avg, s.q_star.min, s.q_star.max
            ),
            None => println!("{}: after {} steps (less than a revolution) U* = {u:.5e}, Omega* = {w:.5}, Q* = {qq:.4e}", rec.case, samples.len()),
        }
        if let Some(r) = &reference {
            println!(
                "   quasi-steady on the initial mesh: U* = {:.5e} ({:+.2} %), Omega* = {:.5} ({:+.2} %), Q* = {:.4e}",
                r.u_star,
                100.0 * (u / r.u_star - 1.0),
                r.omega_star,
                100.0 * (w / r.omega_star - 1.0),
                r.q_star
            );
        }
        println!(
            "   {} tets, {} DOFs, {} steps, {:.1} s per step, {:.0} s total, peak {:.0} MB; deformed mesh min dihedral {:.1} deg, min Jacobian ratio {:.3}",
            q.tets, dofs, samples.len(), rec.extra["seconds_per_step_mean"].as_f64().unwrap_or(0.0), t0.elapsed().as_secs_f64(),
            peak_rss_mb(), worst_dihedral, worst_jacobian
        );
    }
    Ok(())
}

/// What `run_case` prints on success.
#[derive(Clone, Copy, PartialEq)]
enum Print {
    Json,
    Line,
}

/// Where `sweep` keeps a case's results: DIR/<set>/<robot>.
fn result_dir(out: &Path, case: &helisim::case::Case) -> PathBuf {
    out.join(case.case.set.as_str()).join(catalogue::file_name(case).trim_end_matches(".toml"))
}

/// `helisim sweep`: every case, skipping those with a result (resume), continuing past
/// failures; summary.csv and results.jsonl over all cases with a result.
///
/// With `jobs > 1` the cases run side by side ([`helisim::side_by_side`]), the costliest first
/// (an off-centre case costs one mesh and factorisation per phase), so that the last ones to
/// finish are short. The schedule changes the times, and the numbers only in their rounding
/// (the thread count per case).
fn sweep(cases: &[(PathBuf, helisim::case::Case)], out: &Path, jobs: usize) -> Result<()> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let t0 = std::time::Instant::now();
    // Work of a case in meshes-and-factorisations, for the schedule and the time estimate.
    let cost = |c: &helisim::case::Case| if c.placement.offset == 0.0 { 1 } else { c.solver.phases as usize };
    let mut todo = Vec::new();
    let mut skipped = 0usize;
    for (k, (_, case)) in cases.iter().enumerate() {
        if result_dir(out, case).join("result.json").exists() {
            eprintln!("== {} {}: result exists, skipped", case.case.set.as_str(), case.case.name);
            skipped += 1;
        } else {
            todo.push(k);
        }
    }
    if jobs > 1 {
        todo.sort_by_key(|&k| std::cmp::Reverse(cost(&cases[k].1)));
    }
    let total_cost: usize = todo.iter().map(|&k| cost(&cases[k].1)).sum();
    let done_cost = AtomicUsize::new(0);
    let outcomes = helisim::side_by_side::run(todo.len(), jobs, |i| {
        let (path, case) = &cases[todo[i]];
        let elapsed = t0.elapsed().as_secs_f64();
        let finished = done_cost.load(Ordering::SeqCst);
        let eta = if finished > 0 { elapsed / finished as f64 * (total_cost - finished) as f64 } else { f64::NAN };
        eprintln!(
            "== [{}/{}] {} {}  ({elapsed:.0} s elapsed, ~{eta:.0} s to go)",
            i + 1 + skipped,
            cases.len(),
            case.case.set.as_str(),
            case.case.name
        );
        let tag = if jobs > 1 { format!("{} {}: ", case.case.set.as_str(), case.case.name) } else { String::new() };
        let result = run_case(case, &result_dir(out, case), Print::Line, &tag, 1);
        done_cost.fetch_add(cost(case), Ordering::SeqCst);
        result.map(|_| ()).map_err(|e| {
            eprintln!("   {tag}FAILED: {e:#}");
            format!("{}: {e:#}", path.display())
        })
    })?;
    let done = outcomes.iter().filter(|o| o.is_ok()).count();
    let failed: Vec<String> = outcomes.into_iter().filter_map(Result::err).collect();
    // Summary over everything in the folder that has a result (this run's and earlier ones).
    let mut csv =
        String::from("case,set,model,U_star,Omega_star,Q_star,U_m_s,Omega_hz,tets,dofs,total_seconds,peak_rss_mb\n");
    let mut jsonl = String::new();
    for (_, case) in cases {
        let file = result_dir(out, case).join("result.json");
        let Ok(text) = std::fs::read_to_string(&file) else { continue };
        let recs = record::parse_json_lines(&text, &file.display().to_string()).map_err(|e| anyhow::anyhow!(e))?;
        for r in recs {
            let x = |k: &str| r.extra.get(k).map_or(String::new(), |v| v.to_string());
            csv += &format!(
                "{},{},{},{:.8e},{:.8e},{},{:.8e},{:.8e},{},{},{},{}\n",
                r.case,
                r.set,
                r.model,
                r.u_star,
                r.omega_star,
                r.q_star.map_or(String::new(), |q| format!("{q:.8e}")),
                r.u_m_s,
                r.omega_hz,
                x("tets"),
                x("dofs"),
                x("total_seconds"),
                x("peak_rss_mb")
            );
            jsonl += &serde_json::to_string(&r)?;
            jsonl.push('\n');
        }
    }
    atomic::write(&out.join("summary.csv"), csv.as_bytes())?;
    atomic::write(&out.join("results.jsonl"), jsonl.as_bytes())?;
    eprintln!(
        "sweep: {done} run, {skipped} skipped (had results), {} failed; {:.0} s; wrote {}/summary.csv and results.jsonl",
        failed.len(),
        t0.elapsed().as_secs_f64(),
        out.display()
    );
    for f in &failed {
        eprintln!("  failed: {f}");
    }
    if failed.is_empty() {
        Ok(())
    } else {
        anyhow::bail!("{} of {} cases failed", failed.len(), cases.len())
    }
}

/// Peak resident memory of this process (Linux `VmHWM`), MB; 0 where unavailable.
fn peak_rss_mb() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines().find(|l| l.starts_with("VmHWM:")).and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
        })
        .map_or(0.0, |kb| kb / 1024.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The flux check's threshold sits between the sweep's largest imbalance (1.5e-9) and the
    /// folded A2 mesh's (2.0e-3, before the fold was mended), either sign.
    #[test]
    fn flux_warning_names_the_case_phase_and_loss_above_the_threshold_only() {
        assert_eq!(flux_warning("B3", 0.0, 1.5e-9), None);
        assert_eq!(flux_warning("B3", 0.0, -9e-7), None);
        for loss in [2.0e-3, -2.0e-3] {
            let w = flux_warning("A2", 45.0, loss).expect("a warning");
            assert!(w.starts_with("warning: the flow on the mesh of A2 (tail phase 45 deg) loses 2.00e-3"), "{w}");
        }
    }
}
