//! What an ALE run writes: the time series (CSV), VTK snapshots with their ParaView collection
//! (.pvd), and checkpoints to restart from. Every file is written to a temporary name and
//! renamed, so an interrupted run never leaves a half-written file.

use std::path::{Path, PathBuf};

use super::swimmer::Sample;
use super::transient::{AleError, AleFlow, AleState};
use crate::atomic;
use crate::vtk::{self, Field};

fn io(path: &Path, e: impl std::fmt::Display) -> AleError {
    AleError::Output(format!("writing {}: {e}", path.display()))
}

/// Write the samples as `series.csv` ([`Sample::CSV_HEADER`]).
pub fn write_series(path: &Path, samples: &[Sample]) -> Result<(), AleError> {
    let mut s = String::from(Sample::CSV_HEADER);
    s.push('\n');
    for x in samples {
        s.push_str(&x.csv_row());
        s.push('\n');
    }
    atomic::write(path, s.as_bytes()).map_err(|e| io(path, e))
}

/// A restartable checkpoint: the case it belongs to, the solver state and the samples so far.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Checkpoint {
    /// Case name and set.
    pub case: String,
    /// Time steps per revolution of the run (a restart must use the same).
    pub steps_per_revolution: usize,
    /// DOFs of the mesh (a restart must mesh the same).
    pub dofs: usize,
    /// Solver state.
    pub state: AleState,
    /// Samples so far.
    pub samples: Vec<Sample>,
}

impl Checkpoint {
    /// Save to `path`.
    pub fn save(&self, path: &Path) -> Result<(), AleError> {
        let text = serde_json::to_vec(self).map_err(|e| io(path, e))?;
        atomic::write(path, &text).map_err(|e| io(path, e))
    }

    /// Load from `path`.
    pub fn load(path: &Path) -> Result<Self, AleError> {
        let text =
            std::fs::read(path).map_err(|e| AleError::Output(format!("reading checkpoint {}: {e}", path.display())))?;
        serde_json::from_slice(&text)
            .map_err(|e| AleError::Output(format!("checkpoint {} is not readable: {e}", path.display())))
    }
}

/// VTK snapshots of a run in `dir`: `snapshots/flow_NNNNN.vtu` on the moving mesh (lab- and
/// swimmer-frame velocity, pressure, mesh velocity of the tail, cell vorticity) and `flow.pvd`
/// listing them with their times (rewritten after each snapshot).
pub struct Snapshots {
    dir: PathBuf,
    entries: Vec<(f64, String)>,
}

impl Snapshots {
    /// Snapshots into `dir`.
    pub fn new(dir: &Path) -> Self {
        Self { dir: dir.to_path_buf(), entries: Vec::new() }
    }

    /// Snapshots into `dir`, continuing a collection whose files up to `step` exist (a restart;
    /// the snapshot of step `k` is at time `k dt`).
    pub fn resume(dir: &Path, step: usize, dt: f64) -> Self {
        let mut s = Self::new(dir);
        for k in 1..=step {
            let name = format!("snapshots/flow_{k:05}.vtu");
            if dir.join(&name).exists() {
                s.entries.push((k as f64 * dt, name));
            }
        }
        s
    }

    /// Write the current state of `flow` (swimmer speed `u_sw` for the swimmer frame).
    pub fn write(&mut self, flow: &AleFlow, step: usize, u_sw: f64) -> Result<(), AleError> {
        let name = format!("snapshots/flow_{step:05}.vtu");
        let path = self.dir.join(&name);
        let nf = crate::swimming::nodal_flow(&flow.mesh, &flow.dofs(), &flow.state.u[0]);
        let swimmer: Vec<f64> = nf.velocity.chunks(3).flat_map(|u| [u[0] - u_sw, u[1], u[2]]).collect();
        let cells = [Field::vector("vorticity", crate::swimming::vorticity(&flow.mesh, &nf.velocity))];
        let fields = [
            Field::vector("velocity_lab", nf.velocity),
            Field::vector("velocity_swimmer_frame", swimmer),
            Field::scalar("pressure", nf.pressure),
        ];
        vtk::write(vtk::volume(&flow.mesh, &fields, &cells), &path).map_err(|e| io(&path, e))?;
        self.entries.retain(|(_, n)| n != &name);
        self.entries.push((flow.state.t, name));
        let pvd = self.dir.join("flow.pvd");
        vtk::write_pvd(&pvd, &self.entries).map_err(|e| io(&pvd, e))
    }
}
