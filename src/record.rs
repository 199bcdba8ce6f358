//! Result records: what each workflow writes as one line of JSON (`result.json`,
//! `results.jsonl`), typed, with units, and shared by the JSON, CSV and report writers.
//!
//! Every record starts with the same [`Summary`] (flattened into the JSON object), which is all
//! that `helisim compare` needs, so any record, of any workflow and any schema version, compares.
//! Non-dimensional quantities: `U_star = U / (f D)`, `Omega_star` = body angular velocity in
//! radians per tail period `1/f` (`= 2 pi Omega_hz / f`), `Q_star = Q / (f D^3)` (the tail at
//! the lab-frame rate `2 pi`), with `D = fluid.length_unit`. Signs: `U > 0` nose first, `Omega > 0`
//! against the tail's rotation, `Q > 0` towards the nose (the lab frame; a swimmer pumping fluid
//! backwards has `Q < 0`). `U_over_V` is the forward speed over the wave speed
//! `V = f lambda alpha` (thesis eq 5.3), `alpha = lambda / sqrt((2 pi B)^2 + lambda^2)`.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The version of the record layout written by this helisim. Records without one are the
/// layout before it was versioned (version 0), which [`Summary`] still reads.
pub const SCHEMA_VERSION: u32 = 1;

/// helisim's version, as the records carry it.
pub const HELISIM_VERSION: &str = env!("CARGO_PKG_VERSION");

fn schema_version() -> u32 {
    SCHEMA_VERSION
}

/// What every record has: the case, the model, and the swimming state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Robot, as the thesis names it (`B3`, `B3*`).
    pub case: String,
    /// Data set (`channel1-experiment`, ...).
    pub set: String,
    /// Model label (`rft-thesis-lighthill`, `fem-mobility-rigid-helix`, ...).
    pub model: String,
    /// Mesh preset of a finite-element result (`coarse`, `standard`, `fine`; `file` for a mesh
    /// read from a file).
    #[serde(default, alias = "mesh_preset", skip_serializing_if = "Option::is_none")]
    pub preset: Option<String>,
    /// Tail frequency, Hz.
    pub f_hz: f64,
    /// Tail amplitude, mm.
    pub amplitude_mm: f64,
    /// Tail wavelength, mm.
    pub wavelength_mm: f64,
    /// Forward speed, m/s (positive nose first).
    #[serde(rename = "U_m_s")]
    pub u_m_s: f64,
    /// Body counter-rotation rate, Hz (revolutions per second; positive against the tail).
    #[serde(rename = "Omega_hz")]
    pub omega_hz: f64,
    /// `U / (f D)`.
    #[serde(rename = "U_star")]
    pub u_star: f64,
    /// Body angular velocity, rad per tail period.
    #[serde(rename = "Omega_star")]
    pub omega_star: f64,
    /// Flow rate through the channel / (f D^3), positive towards the nose (finite-element models).
    #[serde(rename = "Q_star", default, skip_serializing_if = "Option::is_none")]
    pub q_star: Option<f64>,
    /// Normal resistive coefficient, kg/(m s) (RFT).
    #[serde(rename = "Cn", default, skip_serializing_if = "Option::is_none")]
    pub cn: Option<f64>,
    /// Tangential resistive coefficient, kg/(m s) (RFT).
    #[serde(rename = "Ct", default, skip_serializing_if = "Option::is_none")]
    pub ct: Option<f64>,
    /// Forward speed over wave speed.
    #[serde(rename = "U_over_V")]
    pub u_over_v: f64,
}

impl Summary {
    /// The summary of a case in the model `model` with non-dimensional `U*`, `Omega*`, `Q*`.
    pub fn from_star(case: &crate::case::Case, model: &str, u: f64, w: f64, q: Option<f64>) -> Self {
        let f = case.fluid.frequency;
        let d = case.fluid.length_unit;
        Summary {
            case: case.case.name.clone(),
            set: case.case.set.as_str().to_string(),
            model: model.to_string(),
            preset: None,
            f_hz: f,
            amplitude_mm: case.tail.amplitude * d * 1e3,
            wavelength_mm: case.tail.wavelength * d * 1e3,
            u_m_s: u * f * d,
            omega_hz: w * f / (2.0 * PI),
            u_star: u,
            omega_star: w,
            q_star: q,
            cn: None,
            ct: None,
            u_over_v: u / wave_speed(1.0, case.tail.amplitude, case.tail.wavelength),
        }
    }
}

/// An RFT result (`helisim rft --json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RftRecord {
    /// Layout version ([`SCHEMA_VERSION`]).
    #[serde(default = "schema_version")]
    pub schema_version: u32,
    /// The common part.
    #[serde(flatten)]
    pub summary: Summary,
    /// Swimmer velocity along y and z, m/s (zero on the axis).
    pub lateral_velocity_m_s: [f64; 2],
    /// Swimmer angular velocity about y and z, rad/s.
    pub lateral_angular_velocity_rad_s: [f64; 2],
    /// Tail rotation rate in the lab frame, rad/s.
    pub tail_rate_rad_s: f64,
}

/// Force along and torque about the swimmer axis x, on the body and on the tail
/// (non-dimensional: force in `mu f D^2`, torque in `mu f D^3`).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct AxialLoad {
    /// Force on the body.
    pub body_force: f64,
    /// Torque on the body.
    pub body_torque: f64,
    /// Force on the tail.
    pub tail_force: f64,
    /// Torque on the tail.
    pub tail_torque: f64,
}

/// One linear solve: iterative-refinement steps and the final relative residual.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SolveStats {
    /// Refinement steps.
    pub refinements: usize,
    /// Final relative residual.
    pub residual: f64,
}

/// The mesher's sizes a mesh was made with (length units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MeshSizesRecord {
    /// At the tail surface.
    pub tail: f64,
    /// At the body surface.
    pub body: f64,
    /// At the channel wall.
    pub wall: f64,
    /// Largest, far from the swimmer.
    pub far: f64,
    /// Growth with the distance from a surface.
    pub grading: f64,
    /// At the tail's root.
    pub root: f64,
    /// Largest aspect ratio of the far-field cells.
    pub far_aspect: f64,
    /// Economy-fill budget, tetrahedra.
    pub refill_above: Option<usize>,
    /// Tail shell: outer radius over the filament radius.
    pub shell_ratio: Option<f64>,
    /// Tail shell: prism layers.
    pub shell_layers: Option<usize>,
    /// Tail shell: offset-tube size factor.
    pub shell_size: Option<f64>,
}

impl From<&meshing::swimmer::MeshSizes> for MeshSizesRecord {
    fn from(z: &meshing::swimmer::MeshSizes) -> Self {
        MeshSizesRecord {
            tail: z.tail,
            body: z.body,
            wall: z.wall,
            far: z.far,
            grading: z.grading,
            root: z.root,
            far_aspect: z.far_aspect,
            refill_above: z.refill_above,
            shell_ratio: z.shell.map(|s| s.ratio),
            shell_layers: z.shell.map(|s| s.layers),
            shell_size: z.shell.map(|s| s.size),
        }
    }
}

/// One tail phase of a `run`: its mesh and its free-swimming state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PhaseRecord {
    /// Tail phase, degrees.
    pub phase_deg: f64,
    /// Forward speed at this phase.
    #[serde(rename = "U_star")]
    pub u_star: f64,
    /// Body rate at this phase.
    #[serde(rename = "Omega_star")]
    pub omega_star: f64,
    /// Flow rate at this phase.
    #[serde(rename = "Q_star")]
    pub q_star: f64,
    /// `(Q_inlet + Q_outlet) / max |Q|`: flux the discrete flow loses between inlet and outlet.
    pub flux_imbalance: f64,
    /// Tetrahedra of this phase's mesh.
    pub tets: usize,
    /// Smallest dihedral angle of the mesh, degrees.
    pub min_dihedral_deg: f64,
    /// Largest dihedral angle, degrees.
    pub max_dihedral_deg: f64,
    /// Smallest ratio of curved to straight Jacobian.
    pub min_curved_jacobian_ratio: f64,
    /// Mesher targets this mesh misses (empty when it meets them all).
    pub target_misses: Vec<String>,
    /// With `solver.motion = "free"`: the swimmer free in all six DOFs at this phase.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub six_dof: Option<SixDofRecord>,
}

/// The swimmer free in all six degrees of freedom (`solver.motion = "free"`): non-dimensional,
/// in the channel's axes (x along the swimmer's axis towards the nose; off the axis, the nearest
/// wall towards `-z`), rotations about the centre of the body's rear face.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SixDofRecord {
    /// `[U_x, U_y, U_z]`, units of `f D`.
    pub velocity_star: [f64; 3],
    /// `[W_x, W_y, W_z]`: the body's rotation rate, rad per tail period, signed in these axes
    /// (for a left-handed tail `W_x` is `Omega_star`'s counterpart).
    pub rotation_star: [f64; 3],
    /// `max |R - R^T| / max |R|` of the grand resistance matrix (the largest over the phases).
    pub asymmetry: f64,
    /// Smallest over largest eigenvalue of `R`'s symmetric part (the smallest over the phases;
    /// positive: `R` is positive definite).
    pub smallest_eigenvalue_ratio: f64,
}

/// A `helisim run` result (`result.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// Layout version ([`SCHEMA_VERSION`]).
    #[serde(default = "schema_version")]
    pub schema_version: u32,
    /// The common part (averages over the phases off the axis).
    #[serde(flatten)]
    pub summary: Summary,
    /// helisim version that computed it.
    pub helisim_version: String,
    /// Fingerprint of everything that determines the result ([`crate::fingerprint`]).
    pub fingerprint: String,
    /// Tail kinematics (`rigid-helix`, `travelling-wave`).
    pub tail_model: String,
    /// Tail phases averaged.
    pub phases: usize,
    /// Flow rate, m^3/s.
    #[serde(rename = "Q_m3_s")]
    pub q_m3_s: f64,
    /// Smallest and largest U* over the phases.
    #[serde(rename = "U_star_min")]
    pub u_star_min: f64,
    /// Largest U* over the phases.
    #[serde(rename = "U_star_max")]
    pub u_star_max: f64,
    /// Smallest Omega* over the phases.
    #[serde(rename = "Omega_star_min")]
    pub omega_star_min: f64,
    /// Largest Omega* over the phases.
    #[serde(rename = "Omega_star_max")]
    pub omega_star_max: f64,
    /// Smallest Q* over the phases.
    #[serde(rename = "Q_star_min")]
    pub q_star_min: f64,
    /// Largest Q* over the phases.
    #[serde(rename = "Q_star_max")]
    pub q_star_max: f64,
    /// U* from the traction integral instead of the reaction (a discretisation indicator; first
    /// phase).
    #[serde(rename = "U_star_traction")]
    pub u_star_traction: f64,
    /// Omega* from the traction integral (first phase).
    #[serde(rename = "Omega_star_traction")]
    pub omega_star_traction: f64,
    /// Motor torque on the tail (equal and opposite on the body), `mu f D^3` (first phase).
    pub motor_torque_star: f64,
    /// Motor torque, N m.
    pub motor_torque_n_m: f64,
    /// Mechanical power delivered to the fluid, `mu f^2 D^3` (first phase).
    pub power_star: f64,
    /// Power, W.
    pub power_w: f64,
    /// Loads of the free-swimming state (first phase; body and tail cancel in sum).
    pub loads: AxialLoad,
    /// Loads of the unit problems: translation, body rotation, tail rotation (first phase).
    pub unit_loads: [AxialLoad; 3],
    /// Tetrahedra (first phase's mesh).
    pub tets: usize,
    /// Taylor–Hood DOFs.
    pub dofs: usize,
    /// DOFs without the Dirichlet ones.
    pub free_dofs: usize,
    /// The unit solves of the first phase.
    pub solves: Vec<SolveStats>,
    /// Mesh time of the first phase, s.
    pub mesh_seconds: f64,
    /// Factorisation time of the first phase, s.
    pub factor_seconds: f64,
    /// Solve time of the first phase, s.
    pub solve_seconds: f64,
    /// Wall time of the whole run, s.
    pub total_seconds: f64,
    /// Peak resident memory of the process, MB.
    pub peak_rss_mb: f64,
    /// Threads of the run.
    pub threads: usize,
    /// Mesh sizes (the case's preset with its explicit sizes).
    pub mesh_sizes: MeshSizesRecord,
    /// The mesh file read instead of meshing, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mesh_file: Option<String>,
    /// Smallest dihedral angle over every phase's mesh, degrees.
    pub min_dihedral_deg: f64,
    /// Largest dihedral angle over every phase's mesh, degrees.
    pub max_dihedral_deg: f64,
    /// Each phase.
    pub per_phase: Vec<PhaseRecord>,
    /// With `solver.motion = "free"`: the six-DOF state averaged over the phases.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub six_dof: Option<SixDofRecord>,
    /// Warnings raised during the run (mesher target misses, flux imbalance).
    pub warnings: Vec<String>,
}

/// U*, Omega*, Q* of a quasi-steady solve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct QuasiSteady {
    /// Forward speed.
    #[serde(rename = "U_star")]
    pub u_star: f64,
    /// Body rate.
    #[serde(rename = "Omega_star")]
    pub omega_star: f64,
    /// Flow rate.
    #[serde(rename = "Q_star")]
    pub q_star: f64,
}

/// A `helisim ale` result (`result.json`): averages over the last revolution.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AleRecord {
    /// Layout version ([`SCHEMA_VERSION`]).
    #[serde(default = "schema_version")]
    pub schema_version: u32,
    /// The common part (last-revolution averages, or the last step's values before one).
    #[serde(flatten)]
    pub summary: Summary,
    /// helisim version that computed it.
    pub helisim_version: String,
    /// Fingerprint of the case and settings.
    pub fingerprint: String,
    /// Min / max / average over the last revolution (none before the first is complete).
    pub last_revolution: Option<crate::ale::swimmer::RevolutionSummary>,
    /// Reynolds number `rho f D^2 / mu`.
    #[serde(rename = "Re")]
    pub re: f64,
    /// Time steps per revolution.
    pub steps_per_revolution: usize,
    /// Steps taken.
    pub steps: usize,
    /// Revolutions simulated.
    pub revolutions: f64,
    /// Numeric factorisations of this run (a restart counts its own).
    pub factorisations_this_run: usize,
    /// GMRES iterations over every step.
    pub gmres_iterations_total: usize,
    /// Mean wall time per step, s.
    pub seconds_per_step_mean: f64,
    /// Tetrahedra.
    pub tets: usize,
    /// Taylor–Hood DOFs.
    pub dofs: usize,
    /// Mesh time, s.
    pub mesh_seconds: f64,
    /// Wall time of the run, s.
    pub total_seconds: f64,
    /// Peak resident memory, MB.
    pub peak_rss_mb: f64,
    /// Mesh sizes of the reference mesh.
    pub mesh_sizes: MeshSizesRecord,
    /// Smallest dihedral angle of the reference mesh, degrees.
    pub reference_min_dihedral_deg: f64,
    /// Smallest dihedral angle of the deformed mesh over the run, degrees.
    pub deformed_min_dihedral_deg: f64,
    /// Smallest curved Jacobian ratio of the deformed mesh over the run.
    pub deformed_min_jacobian: f64,
    /// The quasi-steady Stokes mobility on the initial mesh (`--quasi-steady`).
    pub quasi_steady: Option<QuasiSteady>,
    /// Why the quasi-steady reference failed, if it did.
    pub quasi_steady_error: Option<String>,
    /// Warnings raised during the run.
    pub warnings: Vec<String>,
}

/// The cosine of the pitch angle, `alpha = lambda / sqrt((2 pi B)^2 + lambda^2)`.
pub fn pitch_cosine(b: f64, lambda: f64) -> f64 {
    lambda / ((2.0 * PI * b).powi(2) + lambda * lambda).sqrt()
}

/// Wave speed `V = f lambda alpha` (thesis eq 5.3), in the units of `lambda` per second.
pub fn wave_speed(f: f64, b: f64, lambda: f64) -> f64 {
    f * lambda * pitch_cosine(b, lambda)
}

/// Read the summaries of JSON-lines records of any workflow (blank lines skipped).
pub fn parse_json_lines(text: &str, source: &str) -> Result<Vec<Summary>, String> {
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, l)| serde_json::from_str(l).map_err(|e| format!("{source}: line {}: {e}", i + 1)))
        .collect()
}

/// Peak resident memory of this process (Linux `VmHWM`), MB; 0 where unavailable.
pub fn peak_rss_mb() -> f64 {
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

    /// The records shipped in the repository's docs (written before the layout was versioned)
    /// still read as summaries.
    #[test]
    fn version_0_records_read_as_summaries() {
        let old = r#"{"case":"B3","set":"channel1-center","model":"fem-mobility-rigid-helix","f_hz":3.27133,"amplitude_mm":2.0,"wavelength_mm":16.0,"U_m_s":0.0007,"Omega_hz":0.09,"U_star":0.0218,"Omega_star":0.175,"Q_star":-0.01,"U_over_V":0.015,"mesh_preset":"standard","tets":94747}"#;
        let s = parse_json_lines(old, "old").unwrap();
        assert_eq!(s[0].case, "B3");
        assert_eq!(s[0].q_star, Some(-0.01));
        assert_eq!(s[0].preset.as_deref(), Some("standard"));
    }
}
