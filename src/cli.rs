//! The command-line definitions of the `helisim` binary (`clap`): every command, option and the
//! `--help` text. `main.rs` dispatches them to [`helisim::app`].

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};

/// helisim: finite-element CFD and resistive-force theory for helical swimmers in circular
/// channels at low Reynolds number.
///
/// Every command that reads case files (TOML; `helisim fields` lists every field) validates them
/// all before it computes or writes anything. Exit status: 0 on success, 2 for bad input (a case
/// file or option out of range, a missing or malformed file, an unusable output folder), 1 for a
/// computation that failed. Results go to `out/<command>/...` unless `--out` says otherwise.
#[derive(Parser)]
#[command(name = "helisim", version, about, long_about)]
pub struct Cli {
    /// Worker threads (default: every core).
    #[arg(long, global = true, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
    /// Print the diagnostics of the mesher and the solver too (-vv: and the costliest ones).
    #[arg(long, short = 'v', global = true, action = clap::ArgAction::Count)]
    pub verbose: u8,
    /// Print only warnings and errors.
    #[arg(long, short = 'q', global = true, conflicts_with = "verbose")]
    pub quiet: bool,
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand)]
pub enum Command {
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
    /// The swimmer's path through the channel: a quasi-steady Stokes configuration per time
    /// step, the swimmer free along, across and about the channel's axis under its weight less
    /// its buoyancy (`[dynamics]`), its axis held along the channel's.
    ///
    /// Each step meshes the swimmer where it is, solves the seven unit problems (six rigid
    /// motions and the tail) on one factorisation and advances the position by Adams–Bashforth;
    /// a step that would bring the swimmer within 0.04 of the wall is cut there. Writes
    /// trajectory.csv, resistance.jsonl (the 6x6 matrix and the tail's coupling column per step),
    /// trajectory.pvd with the swimmer's surface per step (ParaView), trajectory-section.png and
    /// trajectory-side.png, and checkpoint.json after every step (--restart continues from it).
    Trajectory {
        /// Case file.
        case: PathBuf,
        /// Output folder (default out/trajectory/<set>/<robot>).
        #[arg(long, short = 'o')]
        out: Option<PathBuf>,
        #[command(flatten)]
        mesh: MeshOverrides,
        /// Override `dynamics.revolutions`.
        #[arg(long)]
        revolutions: Option<f64>,
        /// Override `dynamics.steps_per_revolution`.
        #[arg(long)]
        steps_per_revolution: Option<u32>,
        /// Continue from the output folder's checkpoint.
        #[arg(long)]
        restart: bool,
        /// Run even where the memory estimate says a step cannot fit.
        #[arg(long)]
        force: bool,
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
    /// Haberman–Sayre, rotating spheres, Brenner's sphere approaching a wall) and print computed
    /// against exact; exit status 1 if one fails (about two minutes on 2 cores).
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
pub struct BenchmarkArgs {
    /// Sets, comma-separated (default: channel1-center, channel1-offcenter, channel2-center).
    #[arg(long, value_delimiter = ',')]
    pub sets: Vec<String>,
    /// Robots, comma-separated (`B3`, `B3*`; default: all of the sets).
    #[arg(long, value_delimiter = ',')]
    pub cases: Vec<String>,
    #[command(flatten)]
    pub mesh: MeshOverrides,
    #[command(flatten)]
    pub solver: SolverOverrides,
    /// Cases side by side, each on its share of the threads.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=64))]
    pub jobs: u32,
    /// Where the cases run: here, or as a Slurm job array.
    #[arg(long, value_enum, default_value_t = SchedulerArg::Local)]
    pub scheduler: SchedulerArg,
    /// Slurm: partition (sbatch --partition).
    #[arg(long)]
    pub partition: Option<String>,
    /// Slurm: account (sbatch --account).
    #[arg(long)]
    pub account: Option<String>,
    /// Slurm: time limit per case (sbatch --time, e.g. 00:30:00).
    #[arg(long)]
    pub time_limit: Option<String>,
    /// Slurm: submit and return without waiting (collect later with --collect).
    #[arg(long)]
    pub no_wait: bool,
    /// Build the report from the results already in the output folder.
    #[arg(long)]
    pub collect: bool,
    /// Skip the RFT of the experiment cases.
    #[arg(long)]
    pub no_rft: bool,
    /// Output folder (default out/benchmark).
    #[arg(long, short = 'o')]
    pub out: Option<PathBuf>,
}

/// `mesh.preset` from the command line.
#[derive(Args)]
pub struct MeshOverrides {
    /// Override `mesh.preset`.
    #[arg(long, value_enum)]
    pub preset: Option<PresetArg>,
}

/// `solver.*` from the command line.
#[derive(Args)]
pub struct SolverOverrides {
    /// Override `solver.phases` (tail phases per revolution off the channel axis; `benchmark`:
    /// default 4, converged to 0.02 %).
    #[arg(long)]
    pub phases: Option<u32>,
    /// Override `solver.tail_model`.
    #[arg(long, value_enum)]
    pub tail_model: Option<TailModelArg>,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum PresetArg {
    Coarse,
    Standard,
    Fine,
}
#[derive(Clone, Copy, ValueEnum)]
pub enum AleMotionArg {
    /// The thesis' deformation of a straight tail cylinder.
    Wave,
    /// The whole mesh turning with the tail.
    RigidRotation,
}
#[derive(Clone, Copy, ValueEnum)]
pub enum TailModelArg {
    RigidHelix,
    TravellingWave,
}
#[derive(Clone, Copy, ValueEnum)]
pub enum SchedulerArg {
    Local,
    Slurm,
}

#[derive(Args)]
pub struct RftModel {
    /// Model variant (default: the case file's `rft.variant`).
    #[arg(long, value_enum)]
    pub variant: Option<VariantArg>,
    /// Resistive coefficients (default: the case file's `rft.coefficients`).
    #[arg(long, value_enum)]
    pub coefficients: Option<CoefficientsArg>,
    /// Body drag model (default: the case file's `rft.body_drag`).
    #[arg(long, value_enum)]
    pub body_drag: Option<BodyDragArg>,
}
#[derive(Clone, Copy, ValueEnum)]
pub enum VariantArg {
    Thesis,
    Corrected,
}
#[derive(Clone, Copy, ValueEnum)]
pub enum CoefficientsArg {
    Lighthill,
    Lauga,
}
#[derive(Clone, Copy, ValueEnum)]
pub enum BodyDragArg {
    Tuned,
    Prolate,
}

/// The name a value pub enum has in case files and on the command line.
pub fn name_of(v: &impl ValueEnum) -> String {
    v.to_possible_value().map(|p| p.get_name().to_string()).unwrap_or_default()
}
