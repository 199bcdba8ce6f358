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
    /// Validate case files without running anything.
    Check {
        /// Case files or folders.
        #[arg(required = true)]
        inputs: Vec<PathBuf>,
    },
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
        Command::Check { inputs } => {
            let cases = load_cases(&inputs)?;
            writeln!(so, "{} case files are valid", cases.len())?;
            Ok(())
        }
    }
}
