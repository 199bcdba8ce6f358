//! `helisim run`: free swimming of one case by quasi-steady Stokes mobility.
//!
//! On the channel axis one tail phase is exact (the configuration is invariant under rotation
//! about x); off the axis the swimming state depends on the tail's angle to the wall, and the
//! result is the average over `solver.phases` equally spaced phases of a revolution, each on a
//! mesh of its own (min, max and every phase in the record). Each phase's mesh is solved for the
//! unit problems on one factorisation and balanced for force and torque ([`crate::swimming`]).
//!
//! Writes into the output folder, complete or absent ([`crate::output::Staging`]):
//! `result.json` ([`RunRecord`]), `result.csv` (its summary row), and with `output.vtk` the
//! ParaView files of the first phase: `flow.vtu` (the flow in the channel), `swimmer.vtu` (the
//! body and tail surface with pressure and traction), `channel.vtu` (wall, inlet, outlet) and
//! `run.pvd` opening all three.

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::{Error, Result};
use crate::case::{Case, TailModel};
use crate::record::{PhaseRecord, RunRecord, SixDofRecord, SolveStats, Summary};
use crate::swimming::{FreeSwimming, TailMotion};

/// Relative inlet-outlet flux imbalance above which a run warns: valid meshes balance to the
/// solver's precision (at most 1.5e-9 over the 31 thesis cases' 64 phase solves), a tail surface
/// that covers itself twice does not (2.0e-3 measured on such a mesh).
pub const FLUX_IMBALANCE_WARNING: f64 = 1e-6;

/// How a run is carried out.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunOptions {
    /// Off-axis phases solved side by side, each on its share of the cores.
    pub jobs: usize,
    /// Prefix of every progress line (the case's name when cases run side by side).
    pub tag: String,
    /// Run even where the memory estimate says it cannot fit.
    pub force: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions { jobs: 1, tag: String::new(), force: false }
    }
}

/// What a run produced.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOutcome {
    /// The record (also in `result.json`).
    pub record: RunRecord,
    /// The files written.
    pub files: Vec<PathBuf>,
}

/// The model label of a case's tail model.
pub fn model_label(case: &Case) -> &'static str {
    match case.solver.tail_model {
        TailModel::RigidHelix => "fem-mobility-rigid-helix",
        TailModel::TravellingWave => "fem-mobility-travelling-wave",
    }
}

/// The tail phases a run solves: the case's phase on the axis, `solver.phases` of a revolution
/// off it (one, the file's, for a mesh file).
pub fn phases(case: &Case) -> Vec<f64> {
    if case.placement.offset == 0.0 || case.mesh.file.is_some() {
        vec![case.tail.phase_deg]
    } else {
        let n = case.solver.phases;
        (0..n).map(|k| case.tail.phase_deg + 360.0 * k as f64 / n as f64).collect()
    }
}

/// The warning for a phase whose flow loses more than [`FLUX_IMBALANCE_WARNING`] of its flux
/// between the inlet and the outlet, if it does.
pub fn flux_warning(case: &str, phase_deg: f64, imbalance: f64) -> Option<String> {
    (imbalance.abs() > FLUX_IMBALANCE_WARNING).then(|| {
        format!(
            "the flow on the mesh of {case} (tail phase {phase_deg} deg) loses {:.2e} of its flux between the inlet \
             and the outlet, which a valid mesh does not: does the tail surface cover itself twice? \
             (docs/methods/meshing.md)",
            imbalance.abs()
        )
    })
}

struct Phase {
    row: PhaseRecord,
    warnings: Vec<String>,
    kept: Option<(meshing::TetMesh, super::mesh::MeshRecord, FreeSwimming)>,
}

/// Run `case` and write its results into `out`.
pub fn run(case: &Case, out: &Path, opts: &RunOptions) -> Result<RunOutcome> {
    let t0 = Instant::now();
    let fingerprint = crate::fingerprint::of_case(case, "run")?;
    let mut staging = crate::output::Staging::begin(out)?;
    let tag = &opts.tag;
    let phases = phases(case);
    let chi = case.tail.helix().handedness().chi();
    let solve_phase = |k: usize| -> Result<Phase> {
        let phase = phases[k];
        let mut c = case.clone();
        c.tail.phase_deg = phase;
        log::info!("{tag}[phase {}/{}, {phase:.1} deg] meshing {} ...", k + 1, phases.len(), case.case.name);
        let built = super::mesh::build(&c)?;
        let m = &built.record;
        log::info!(
            "{tag}      {} tetrahedra, {} Taylor-Hood DOFs, {:.1} s; factorising and solving the unit problems ...",
            m.tets,
            m.taylor_hood_dofs,
            m.seconds
        );
        let jobs = opts.jobs.min(phases.len()).max(1);
        super::memory::check(
            jobs as f64 * super::memory::run_peak_mb(m.taylor_hood_dofs),
            &format!(
                "{tag}the solve of {} ({} DOFs{})",
                case.case.name,
                m.taylor_hood_dofs,
                if jobs > 1 { format!(", {jobs} phases at once") } else { String::new() }
            ),
            opts.force,
        )?;
        let d = crate::swimming::domain(&c);
        let motion = match case.solver.tail_model {
            TailModel::TravellingWave => TailMotion::TravellingWave(&d.helix),
            TailModel::RigidHelix => TailMotion::RigidRotation,
        };
        let fs = crate::swimming::free_swimming_in(&built.mesh, chi, motion, crate::swimming::Setup::of_case(&c))
            .map_err(|e| Error::Compute(format!("{}: solver: {e}", case.case.name)))?;
        log::info!(
            "{tag}      U* = {:.5e}, Omega* = {:.5}, Q* = {:.4e} ({:.1} s factorisation, {:.1} s solves, largest residual {:.1e})",
            fs.u_star,
            fs.omega_star,
            fs.q_star,
            fs.seconds.0,
            fs.seconds.1,
            fs.solves.iter().map(|s| s.1).fold(0.0, f64::max)
        );
        let mut warnings: Vec<String> = m
            .target_misses
            .iter()
            .map(|miss| format!("the mesh of {} (tail phase {phase} deg) misses a target: {miss}", case.case.name))
            .collect();
        if let Some(w) = flux_warning(&case.case.name, phase, fs.flux_imbalance) {
            log::warn!("{w}");
            warnings.push(w);
        }
        let row = PhaseRecord {
            phase_deg: phase,
            u_star: fs.u_star,
            omega_star: fs.omega_star,
            q_star: fs.q_star,
            flux_imbalance: fs.flux_imbalance,
            tets: m.tets,
            min_dihedral_deg: m.min_dihedral_deg,
            max_dihedral_deg: m.max_dihedral_deg,
            min_curved_jacobian_ratio: m.min_curved_jacobian_ratio,
            target_misses: m.target_misses.clone(),
            six_dof: fs.six_dof.as_ref().map(|x| SixDofRecord {
                velocity_star: [x.velocity[0], x.velocity[1], x.velocity[2]],
                rotation_star: [x.velocity[3], x.velocity[4], x.velocity[5]],
                asymmetry: x.asymmetry,
                smallest_eigenvalue_ratio: x.smallest_eigenvalue_ratio,
            }),
        };
        let kept = (k == 0).then_some((built.mesh, built.record, fs));
        Ok(Phase { row, warnings, kept })
    };
    let solved = crate::side_by_side::run(phases.len(), opts.jobs, solve_phase)
        .map_err(|e| Error::Compute(format!("thread pool: {e}")))?;
    let mut per_phase = Vec::new();
    let mut warnings = Vec::new();
    let mut first = None;
    for p in solved {
        let p = p?;
        per_phase.push(p.row);
        warnings.extend(p.warnings);
        first = first.or(p.kept);
    }
    let (mesh, mesh_record, fs) = first.expect("the first phase keeps its mesh");
    let stat = |f: fn(&PhaseRecord) -> f64| {
        let v: Vec<f64> = per_phase.iter().map(f).collect();
        let avg = v.iter().sum::<f64>() / v.len() as f64;
        (avg, v.iter().copied().fold(f64::INFINITY, f64::min), v.iter().copied().fold(f64::NEG_INFINITY, f64::max))
    };
    let (u_avg, u_min, u_max) = stat(|p| p.u_star);
    let (w_avg, w_min, w_max) = stat(|p| p.omega_star);
    let (q_avg, q_min, q_max) = stat(|p| p.q_star);
    let (_, min_dihedral, _) = stat(|p| p.min_dihedral_deg);
    let (_, _, max_dihedral) = stat(|p| p.max_dihedral_deg);
    let f = case.fluid.frequency;
    let d = case.fluid.length_unit;
    let mu = case.fluid.viscosity;
    let mut summary = Summary::from_star(case, model_label(case), u_avg, w_avg, Some(q_avg));
    summary.preset = Some(preset_label(case));
    let peak = crate::record::peak_rss_mb();
    let loads = crate::record::AxialLoad {
        body_force: fs.loads.body_force,
        body_torque: fs.loads.body_torque,
        tail_force: fs.loads.tail_force,
        tail_torque: fs.loads.tail_torque,
    };
    let unit = |l: &crate::swimming::AxialLoad| crate::record::AxialLoad {
        body_force: l.body_force,
        body_torque: l.body_torque,
        tail_force: l.tail_force,
        tail_torque: l.tail_torque,
    };
    let record = RunRecord {
        schema_version: crate::record::SCHEMA_VERSION,
        summary,
        helisim_version: crate::record::HELISIM_VERSION.into(),
        fingerprint: fingerprint.clone(),
        tail_model: tail_model_label(case.solver.tail_model).into(),
        phases: per_phase.len(),
        q_m3_s: q_avg * f * d.powi(3),
        u_star_min: u_min,
        u_star_max: u_max,
        omega_star_min: w_min,
        omega_star_max: w_max,
        q_star_min: q_min,
        q_star_max: q_max,
        u_star_traction: fs.u_star_traction,
        omega_star_traction: fs.omega_star_traction,
        motor_torque_star: fs.motor_torque,
        motor_torque_n_m: fs.motor_torque * mu * f * d.powi(3),
        power_star: fs.power,
        power_w: fs.power * mu * f * f * d.powi(3),
        loads,
        unit_loads: fs.unit_loads.each_ref().map(unit),
        tets: mesh_record.tets,
        dofs: fs.dofs.0,
        free_dofs: fs.dofs.1,
        solves: fs.solves.iter().map(|&(refinements, residual)| SolveStats { refinements, residual }).collect(),
        mesh_seconds: mesh_record.seconds,
        factor_seconds: fs.seconds.0,
        solve_seconds: fs.seconds.1,
        total_seconds: t0.elapsed().as_secs_f64(),
        peak_rss_mb: peak,
        threads: rayon::current_num_threads(),
        mesh_sizes: crate::record::MeshSizesRecord::from(&crate::swimming::mesh_sizes(case)),
        mesh_file: case.mesh.file.clone(),
        min_dihedral_deg: min_dihedral,
        max_dihedral_deg: max_dihedral,
        six_dof: six_dof_average(&per_phase),
        per_phase,
        warnings,
    };
    let line = serde_json::to_string(&record).expect("a record serialises");
    staging.write("result.json", format!("{line}\n").as_bytes())?;
    staging.write("result.csv", &summary_csv(std::slice::from_ref(&record)))?;
    if case.output.vtk {
        log::info!("{tag}writing VTK ...");
        write_vtk(&mut staging, case, &mesh, &fs)?;
    }
    let files = staging.publish(&fingerprint)?;
    Ok(RunOutcome { record, files })
}

/// The line `run` prints for a record.
pub fn summary_line(r: &RunRecord) -> String {
    let q = r.summary.q_star.map_or("-".to_string(), |q| format!("{q:.4e}"));
    let six = r.six_dof.as_ref().map_or(String::new(), |s| {
        let [ux, uy, uz] = s.velocity_star;
        let [wx, wy, wz] = s.rotation_star;
        format!(
            "; free in six DOFs: U = ({ux:.4e}, {uy:.4e}, {uz:.4e}), W = ({wx:.4e}, {wy:.4e}, {wz:.4e}), \
             R asymmetric by {:.1e}",
            s.asymmetry
        )
    });
    format!(
        "{}: U* = {:.5e} ({:.4e} m/s), Omega* = {:.5} ({:.4} Hz), Q* = {q}; {} tetrahedra, {} DOFs, {:.1} s, peak {:.0} MB{six}",
        r.summary.case,
        r.summary.u_star,
        r.summary.u_m_s,
        r.summary.omega_star,
        r.summary.omega_hz,
        r.tets,
        r.dofs,
        r.total_seconds,
        r.peak_rss_mb
    )
}

/// The preset label of a result: the case's preset, or `file` for a mesh file.
pub fn preset_label(case: &Case) -> String {
    if case.mesh.file.is_some() {
        return "file".into();
    }
    match case.mesh.preset {
        crate::case::MeshPreset::Coarse => "coarse",
        crate::case::MeshPreset::Standard => "standard",
        crate::case::MeshPreset::Fine => "fine",
    }
    .into()
}

/// The name of a tail model as case files write it.
pub fn tail_model_label(t: TailModel) -> &'static str {
    match t {
        TailModel::RigidHelix => "rigid-helix",
        TailModel::TravellingWave => "travelling-wave",
    }
}

/// One row per record: the columns of `summary.csv` and `result.csv`.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct SummaryRow {
    /// Data set.
    pub set: String,
    /// Robot.
    pub case: String,
    /// Model label.
    pub model: String,
    /// Mesh preset.
    pub preset: String,
    /// Tail model.
    pub tail_model: String,
    /// Phases averaged.
    pub phases: usize,
    /// Forward speed (average over the phases).
    #[serde(rename = "U_star")]
    pub u_star: f64,
    /// Smallest over the phases.
    #[serde(rename = "U_star_min")]
    pub u_star_min: f64,
    /// Largest over the phases.
    #[serde(rename = "U_star_max")]
    pub u_star_max: f64,
    /// Body rate.
    #[serde(rename = "Omega_star")]
    pub omega_star: f64,
    /// Smallest over the phases.
    #[serde(rename = "Omega_star_min")]
    pub omega_star_min: f64,
    /// Largest over the phases.
    #[serde(rename = "Omega_star_max")]
    pub omega_star_max: f64,
    /// Flow rate.
    #[serde(rename = "Q_star")]
    pub q_star: f64,
    /// Smallest over the phases.
    #[serde(rename = "Q_star_min")]
    pub q_star_min: f64,
    /// Largest over the phases.
    #[serde(rename = "Q_star_max")]
    pub q_star_max: f64,
    /// Forward speed, m/s.
    #[serde(rename = "U_m_s")]
    pub u_m_s: f64,
    /// Body rotation, Hz.
    #[serde(rename = "Omega_hz")]
    pub omega_hz: f64,
    /// Tetrahedra.
    pub tets: usize,
    /// Taylor–Hood DOFs.
    pub dofs: usize,
    /// Wall time, s.
    pub total_seconds: f64,
    /// Peak resident memory, MB.
    pub peak_rss_mb: f64,
    /// Warnings of the run, joined by ` | `.
    pub warnings: String,
    /// The result's fingerprint.
    pub fingerprint: String,
}

impl From<&RunRecord> for SummaryRow {
    fn from(r: &RunRecord) -> Self {
        SummaryRow {
            set: r.summary.set.clone(),
            case: r.summary.case.clone(),
            model: r.summary.model.clone(),
            preset: r.summary.preset.clone().unwrap_or_default(),
            tail_model: r.tail_model.clone(),
            phases: r.phases,
            u_star: r.summary.u_star,
            u_star_min: r.u_star_min,
            u_star_max: r.u_star_max,
            omega_star: r.summary.omega_star,
            omega_star_min: r.omega_star_min,
            omega_star_max: r.omega_star_max,
            q_star: r.summary.q_star.unwrap_or(f64::NAN),
            q_star_min: r.q_star_min,
            q_star_max: r.q_star_max,
            u_m_s: r.summary.u_m_s,
            omega_hz: r.summary.omega_hz,
            tets: r.tets,
            dofs: r.dofs,
            total_seconds: r.total_seconds,
            peak_rss_mb: r.peak_rss_mb,
            warnings: r.warnings.join(" | "),
            fingerprint: r.fingerprint.clone(),
        }
    }
}

/// The summary rows of `records` as CSV (header included).
pub fn summary_csv(records: &[RunRecord]) -> Vec<u8> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in records {
        w.serialize(SummaryRow::from(r)).expect("a summary row serialises");
    }
    w.into_inner().expect("writing to memory")
}

/// The ParaView files of a run's first phase.
fn write_vtk(
    staging: &mut crate::output::Staging,
    case: &Case,
    mesh: &meshing::TetMesh,
    fs: &FreeSwimming,
) -> Result<()> {
    use crate::vtk;
    let lab = fs.flow.velocity.clone();
    let swimmer: Vec<f64> = lab.chunks(3).flat_map(|u| [u[0] - fs.u_star, u[1], u[2]]).collect();
    let fields = [
        vtk::Field::vector(vtk::names::VELOCITY_LAB, lab),
        vtk::Field::vector(vtk::names::VELOCITY_SWIMMER, swimmer),
        vtk::Field::scalar(vtk::names::PRESSURE, fs.flow.pressure.clone()),
    ];
    let vort = [vtk::Field::vector(vtk::names::VORTICITY, crate::swimming::vorticity(mesh, &fs.flow.velocity))];
    let units = vtk::units_note(case, "run");
    vtk::write(vtk::volume(mesh, &fields, &vort).with_notes(&units), &staging.path("flow.vtu"))?;
    vtk::write(vtk::swimmer_surface(mesh, &fs.flow, &fs.traction).with_notes(&units), &staging.path("swimmer.vtu"))?;
    vtk::write(vtk::channel_surface(mesh).with_notes(&units), &staging.path("channel.vtu"))?;
    let pvd = vtk::pvd(&[(0.0, 0, "flow.vtu".into()), (0.0, 1, "swimmer.vtu".into()), (0.0, 2, "channel.vtu".into())]);
    staging.write("run.pvd", pvd.as_bytes())?;
    Ok(())
}

/// The phases' six-DOF states averaged (velocities and rates), with the worst asymmetry and
/// eigenvalue ratio of their resistance matrices; `None` without them.
fn six_dof_average(phases: &[PhaseRecord]) -> Option<SixDofRecord> {
    let all: Vec<&SixDofRecord> = phases.iter().map(|p| p.six_dof.as_ref()).collect::<Option<_>>()?;
    let n = all.len() as f64;
    let mean = |f: &dyn Fn(&SixDofRecord) -> [f64; 3]| -> [f64; 3] {
        std::array::from_fn(|i| all.iter().map(|r| f(r)[i]).sum::<f64>() / n)
    };
    Some(SixDofRecord {
        velocity_star: mean(&|r| r.velocity_star),
        rotation_star: mean(&|r| r.rotation_star),
        asymmetry: all.iter().map(|r| r.asymmetry).fold(0.0, f64::max),
        smallest_eigenvalue_ratio: all.iter().map(|r| r.smallest_eigenvalue_ratio).fold(f64::INFINITY, f64::min),
    })
}
