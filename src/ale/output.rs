//! What an ALE run writes: the time series (CSV), VTK snapshots with their ParaView collections
//! (`flow.pvd` for the flow, `swimmer.pvd` for the swimmer's surface), and checkpoints to restart
//! from. Every file is written to a temporary name and renamed, so an interrupted run never leaves
//! a half-written file.
//!
//! A checkpoint holds the fingerprint of the case it belongs to (every setting but the run's
//! length and its output intervals, which a restart may change) and a checksum of its state:
//! `--restart` refuses a checkpoint of another case or one whose state was altered.

use std::path::{Path, PathBuf};

use super::swimmer::Sample;
use super::transient::{AleError, AleFlow, AleState};
use crate::output::write_atomic;
use crate::vtk::{self, names, Field};

fn io(e: impl std::fmt::Display) -> AleError {
    AleError::Output(e.to_string())
}

/// One row of `series.csv`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SeriesRow {
    /// Step number (1-based).
    pub step: usize,
    /// Time, tail revolutions.
    pub t: f64,
    /// Swimmer displacement along x, length units.
    pub x_sw: f64,
    /// Forward speed.
    #[serde(rename = "U_star")]
    pub u_star: f64,
    /// Body rate.
    #[serde(rename = "Omega_star")]
    pub omega_star: f64,
    /// Flow rate.
    #[serde(rename = "Q_star")]
    pub q_star: f64,
    /// Force along x on the body (units of `rho f^2 D^4`).
    #[serde(rename = "F_body")]
    pub f_body: f64,
    /// Force along x on the tail.
    #[serde(rename = "F_tail")]
    pub f_tail: f64,
    /// Torque about x on the body (units of `rho f^2 D^5`).
    #[serde(rename = "T_body")]
    pub t_body: f64,
    /// Torque about x on the tail.
    #[serde(rename = "T_tail")]
    pub t_tail: f64,
    /// Smallest dihedral angle of the deformed mesh, degrees.
    pub min_dihedral_deg: f64,
    /// Smallest curved Jacobian ratio of the deformed mesh.
    pub min_jacobian: f64,
    /// GMRES iterations.
    pub gmres_iterations: usize,
    /// 1 if the preconditioner was refactorised at this step.
    pub refactorised: u8,
    /// Wall time of the step, s.
    pub seconds: f64,
    /// Of which mesh motion and quality check.
    pub seconds_motion: f64,
    /// Of which assembly.
    pub seconds_assembly: f64,
    /// Of which solves.
    pub seconds_solve: f64,
}

impl From<&Sample> for SeriesRow {
    fn from(s: &Sample) -> Self {
        SeriesRow {
            step: s.step,
            t: s.t,
            x_sw: s.x_sw,
            u_star: s.u_star,
            omega_star: s.omega_star,
            q_star: s.q_star,
            f_body: s.force[0],
            f_tail: s.force[1],
            t_body: s.torque[0],
            t_tail: s.torque[1],
            min_dihedral_deg: s.min_dihedral,
            min_jacobian: s.min_jacobian,
            gmres_iterations: s.gmres_iterations,
            refactorised: u8::from(s.refactorised),
            seconds: s.seconds,
            seconds_motion: s.split[0],
            seconds_assembly: s.split[1],
            seconds_solve: s.split[2],
        }
    }
}

/// Write the samples as `series.csv` (one [`SeriesRow`] per step).
pub fn write_series(path: &Path, samples: &[Sample]) -> Result<(), AleError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for s in samples {
        w.serialize(SeriesRow::from(s)).map_err(io)?;
    }
    write_atomic(path, &w.into_inner().map_err(io)?).map_err(io)
}

/// A restartable checkpoint: the case it belongs to, the solver state and the samples so far.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Checkpoint {
    /// Case name.
    pub case: String,
    /// Fingerprint of the case's settings, without the run's length and output intervals
    /// ([`restart_fingerprint`]).
    pub fingerprint: String,
    /// Time steps per revolution of the run (a restart must use the same).
    pub steps_per_revolution: usize,
    /// DOFs of the mesh (a restart must mesh the same).
    pub dofs: usize,
    /// Checksum of `state` and `samples` as saved.
    pub checksum: String,
    /// Solver state.
    pub state: AleState,
    /// Samples so far.
    pub samples: Vec<Sample>,
}

/// The fingerprint a checkpoint of `case` carries: every setting but `ale.revolutions`,
/// `ale.snapshot_every` and `ale.checkpoint_every`, which a restart may change.
pub fn restart_fingerprint(case: &crate::case::Case) -> Result<String, AleError> {
    let mut c = case.clone();
    c.ale.revolutions = 1.0;
    c.ale.snapshot_every = 0;
    c.ale.checkpoint_every = None;
    crate::fingerprint::of_case(&c, "ale").map_err(io)
}

fn checksum(state: &AleState, samples: &[Sample]) -> Result<String, AleError> {
    let mut bytes = serde_json::to_vec(state).map_err(io)?;
    bytes.extend(serde_json::to_vec(samples).map_err(io)?);
    Ok(crate::fingerprint::of_bytes(&bytes))
}

impl Checkpoint {
    /// A checkpoint of `state` and `samples` (its checksum computed).
    pub fn new(
        case: &crate::case::Case,
        steps_per_revolution: usize,
        dofs: usize,
        state: AleState,
        samples: Vec<Sample>,
    ) -> Result<Self, AleError> {
        Ok(Checkpoint {
            case: case.case.name.clone(),
            fingerprint: restart_fingerprint(case)?,
            steps_per_revolution,
            dofs,
            checksum: checksum(&state, &samples)?,
            state,
            samples,
        })
    }

    /// Save to `path`.
    pub fn save(&self, path: &Path) -> Result<(), AleError> {
        let text = serde_json::to_vec(self).map_err(io)?;
        write_atomic(path, &text).map_err(io)
    }

    /// Load from `path` and check that it belongs to `case` (with `steps_per_revolution` steps
    /// per revolution and `dofs` DOFs) and that its state is as it was saved.
    pub fn load_for(
        path: &Path,
        case: &crate::case::Case,
        steps_per_revolution: usize,
        dofs: usize,
    ) -> Result<Self, AleError> {
        let text = std::fs::read(path)
            .map_err(|e| AleError::Restart(format!("{}: cannot read the checkpoint: {e}", path.display())))?;
        let c: Checkpoint = serde_json::from_slice(&text)
            .map_err(|e| AleError::Restart(format!("{}: not a helisim checkpoint: {e}", path.display())))?;
        if c.checksum != checksum(&c.state, &c.samples)? {
            return Err(AleError::Restart(format!(
                "{}: its state does not match its checksum (altered or damaged); start the run again without --restart",
                path.display()
            )));
        }
        let fp = restart_fingerprint(case)?;
        if c.fingerprint != fp || c.steps_per_revolution != steps_per_revolution || c.dofs != dofs {
            return Err(AleError::Restart(format!(
                "{} belongs to another run (case {}, {} steps per revolution, {} DOFs, settings {}; this one: {}, {}, {}, \
                 settings {fp}): the case file or the command line changed since it was written",
                path.display(),
                c.case,
                c.steps_per_revolution,
                c.dofs,
                c.fingerprint,
                case.case.name,
                steps_per_revolution,
                dofs
            )));
        }
        Ok(c)
    }
}

/// VTK snapshots of a run in `dir`: `snapshots/flow_NNNNN.vtu` on the moving mesh (lab- and
/// swimmer-frame velocity, pressure, cell vorticity) and `snapshots/swimmer_NNNNN.vtu` (the
/// swimmer's surface with its markers, pressure and traction), listed with their times by
/// `flow.pvd` and `swimmer.pvd` (rewritten after each snapshot). Pressure and traction are in
/// units of `mu f`, as `helisim run` writes them.
pub struct Snapshots {
    dir: PathBuf,
    entries: Vec<(f64, usize)>,
    notes: Vec<String>,
    /// `1 / mu*`: the factor from the solver's pressure unit `rho f^2 D^2` to `mu f`.
    reynolds: f64,
}

impl Snapshots {
    /// Snapshots of `case` into `dir`, continuing a collection whose files up to `step` exist (a
    /// restart; the snapshot of step `k` is at time `k dt`).
    pub fn resume(dir: &Path, case: &crate::case::Case, step: usize, dt: f64) -> Self {
        let mut entries = Vec::new();
        for k in 1..=step {
            if dir.join(Self::flow_name(k)).exists() && dir.join(Self::swimmer_name(k)).exists() {
                entries.push((k as f64 * dt, k));
            }
        }
        Snapshots {
            dir: dir.to_path_buf(),
            entries,
            notes: vtk::units_note(case, "ale"),
            reynolds: 1.0 / super::swimmer::mu_star(case),
        }
    }

    fn flow_name(step: usize) -> String {
        format!("snapshots/flow_{step:05}.vtu")
    }

    fn swimmer_name(step: usize) -> String {
        format!("snapshots/swimmer_{step:05}.vtu")
    }

    /// The files of the snapshots so far (relative to the run's folder), and the collections.
    pub fn files(&self) -> Vec<String> {
        let mut v: Vec<String> =
            self.entries.iter().flat_map(|&(_, k)| [Self::flow_name(k), Self::swimmer_name(k)]).collect();
        if !self.entries.is_empty() {
            v.push("flow.pvd".into());
            v.push("swimmer.pvd".into());
        }
        v
    }

    /// Write the current state of `flow` (swimmer speed `u_sw` for the swimmer frame).
    pub fn write(&mut self, flow: &AleFlow, step: usize, u_sw: f64) -> Result<(), AleError> {
        let th = flow.dofs();
        let values = &flow.state.u[0];
        let mut nf = crate::swimming::nodal_flow(&flow.mesh, &th, values);
        for p in &mut nf.pressure {
            *p *= self.reynolds;
        }
        let swimmer: Vec<f64> = nf.velocity.chunks(3).flat_map(|u| [u[0] - u_sw, u[1], u[2]]).collect();
        let cells = [Field::vector(names::VORTICITY, crate::swimming::vorticity(&flow.mesh, &nf.velocity))];
        let fields = [
            Field::vector(names::VELOCITY_LAB, nf.velocity.clone()),
            Field::vector(names::VELOCITY_SWIMMER, swimmer),
            Field::scalar(names::PRESSURE, nf.pressure.clone()),
        ];
        let flow_path = self.dir.join(Self::flow_name(step));
        vtk::write(vtk::volume(&flow.mesh, &fields, &cells).with_notes(&self.notes), &flow_path).map_err(io)?;
        use meshing::mesh::markers;
        let mut traction = crate::fem::stokes::nodal_traction(
            &flow.mesh,
            &th,
            flow.viscosity(),
            values,
            &[markers::BODY, markers::TAIL],
        );
        for (_, t) in &mut traction {
            *t = t.map(|x| x * self.reynolds);
        }
        let surface_path = self.dir.join(Self::swimmer_name(step));
        vtk::write(vtk::swimmer_surface(&flow.mesh, &nf, &traction).with_notes(&self.notes), &surface_path)
            .map_err(io)?;
        self.entries.retain(|&(_, k)| k != step);
        self.entries.push((flow.state.t, step));
        let flows: Vec<(f64, usize, String)> = self.entries.iter().map(|&(t, k)| (t, 0, Self::flow_name(k))).collect();
        let surfaces: Vec<(f64, usize, String)> =
            self.entries.iter().map(|&(t, k)| (t, 0, Self::swimmer_name(k))).collect();
        vtk::write_pvd(&self.dir.join("flow.pvd"), &flows).map_err(io)?;
        vtk::write_pvd(&self.dir.join("swimmer.pvd"), &surfaces).map_err(io)
    }
}
