//! `helisim trajectory`: the swimmer's path through the channel, one quasi-steady Stokes
//! configuration per time step (docs/methods/trajectory.md).
//!
//! At each step the swimmer is meshed where it is (its axis `r` from the channel's, at the polar
//! angle `phi`, the tail at its lab-frame angle), the seven unit problems give the grand
//! resistance matrix `R` and the tail's coupling column `c` in the swimmer's axes
//! ([`crate::swimming::SixDof`]), and the velocity follows from the balance of the fluid's load
//! with the external one (the weight less the buoyancy, `F_g`):
//!
//! ```text
//! (R V)_S = (-w c + F_g)_S,     S = {U_x, U_y, U_z, W_x},
//! ```
//!
//! the swimmer free along and across the channel and about its axis, its axis held parallel to
//! the channel's (the tilting rates `W_y`, `W_z` of the wholly free swimmer are reported, not
//! integrated: the mesher places the swimmer with its axis along the channel's). Positions
//! advance by the second-order Adams–Bashforth rule, `p_{k+1} = p_k + dt (3 v_k - v_{k-1}) / 2`
//! (the first step by Euler's), in time steps of a fixed fraction of the tail's revolution; the
//! tail's angle by its prescribed rate. A step that would bring the swimmer closer to the wall
//! than [`CONTACT_GAP`] is cut at that clearance (the wall's reaction removes the approach).

use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::{Error, Result};
use crate::case::Case;
use crate::fem::mobility::{loaded_swimming, TailMotion};

/// The smallest clearance between the swimmer and the wall a trajectory keeps: twice the
/// smallest gap the mesher resolves ([`meshing::swimmer::MIN_WALL_GAP`]), so that every step's
/// configuration is one the mesher meshes within its targets.
pub const CONTACT_GAP: f64 = 2.0 * meshing::swimmer::MIN_WALL_GAP;

/// Options of [`trajectory`].
#[derive(Debug, Clone, Default)]
pub struct TrajectoryOptions {
    /// Continue from the checkpoint in the output folder.
    pub restart: bool,
    /// Run even where the memory estimate says the solve cannot fit.
    pub force: bool,
}

/// One time step: where the swimmer is and how it moves (lab frame, the channel's axis along x
/// through `y = z = 0`, gravity towards -z).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepRow {
    /// Step number from 0.
    pub step: usize,
    /// Time, tail revolutions.
    pub t: f64,
    /// Position of the body's rear-face centre along the channel (from its start), length units.
    pub x: f64,
    /// Position across the channel.
    pub y: f64,
    /// Position across the channel (up).
    pub z: f64,
    /// Orientation quaternion (the body's roll about x).
    pub qw: f64,
    /// Quaternion, x part.
    pub qx: f64,
    /// Quaternion, y part (0: the axis is held along the channel's).
    pub qy: f64,
    /// Quaternion, z part.
    pub qz: f64,
    /// Polar angle of the tail's root in the lab frame, degrees.
    pub tail_phase_deg: f64,
    /// Smallest distance between the swimmer and the wall, length units.
    pub wall_clearance: f64,
    /// Velocity along the channel, units of `f D`.
    pub u_x: f64,
    /// Velocity across, `f D`.
    pub u_y: f64,
    /// Velocity across (up), `f D`.
    pub u_z: f64,
    /// The body's rotation rate about x, rad per tail period.
    pub omega_x: f64,
    /// The tilting rates of the swimmer free in all six DOFs, rad per tail period (not
    /// integrated: the axis is held).
    pub tilt_rate_y: f64,
    /// See [`StepRow::tilt_rate_y`].
    pub tilt_rate_z: f64,
    /// 1 where the step that led here was cut at [`CONTACT_GAP`].
    pub contact: u8,
    /// Tetrahedra of the step's mesh.
    pub tets: usize,
    /// Taylor–Hood DOFs.
    pub dofs: usize,
    /// Wall time of the step, s.
    pub seconds: f64,
}

/// One line of `resistance.jsonl`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResistanceRow {
    /// Step number.
    pub step: usize,
    /// Time, tail revolutions.
    pub t: f64,
    /// The grand resistance matrix, by rows, in the swimmer's axes (the mesh frame: the nearest
    /// wall towards -z), `mu* = 1`, about the body's rear-face centre.
    #[serde(rename = "R")]
    pub r: [[f64; 6]; 6],
    /// The tail's coupling column.
    pub coupling: [f64; 6],
    /// `max |R - R^T| / max |R|`.
    pub asymmetry: f64,
    /// Smallest over largest eigenvalue of `R`'s symmetric part.
    pub smallest_eigenvalue_ratio: f64,
}

/// The checkpoint: every finished step; the next one follows from the last two.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct Checkpoint {
    fingerprint: String,
    steps: Vec<StepRow>,
    resistance: Vec<ResistanceRow>,
}

/// What [`trajectory`] produced.
#[derive(Debug, Clone)]
pub struct TrajectoryOutcome {
    /// The steps.
    pub steps: Vec<StepRow>,
    /// The resistance of each step.
    pub resistance: Vec<ResistanceRow>,
    /// Files written.
    pub files: Vec<PathBuf>,
}

/// The swimmer's weight less its buoyancy, non-dimensional (`mu f D^2`), towards -z: from the
/// body's and tail's volumes and densities.
pub fn net_weight_star(case: &Case) -> f64 {
    let d = crate::swimming::domain(case);
    let rho = case.fluid.density;
    let dy = &case.dynamics;
    let excess = (dy.body_density.unwrap_or(rho) - rho) * d.body_volume()
        + (dy.tail_density.unwrap_or(rho) - rho) * d.tail_volume();
    let l = case.fluid.length_unit;
    excess * l.powi(3) * dy.gravity / (case.fluid.viscosity * case.fluid.frequency * l * l)
}

/// The lateral extent of the swimmer from its axis that the wall must clear: the body, or the
/// tail's largest amplitude with its wire (the bound the case checks use).
fn reach(case: &Case) -> f64 {
    case.body.radius.max(case.tail.amplitude + case.tail.filament_radius)
}

/// The smallest distance between the swimmer at lateral distance `r` from the channel axis and
/// the wall: the body's, and the tail's, sampled along its centre line (tail at the mesh-frame
/// phase of `c`).
fn wall_clearance(c: &Case, r: f64) -> f64 {
    let d = crate::swimming::domain(c);
    let body = c.channel.radius - r - c.body.radius;
    let n = 400;
    let tail = (0..=n)
        .map(|k| {
            let p = d.helix.point(d.helix.length() * k as f64 / n as f64);
            c.channel.radius - p[1].hypot(p[2] - r) - c.tail.filament_radius
        })
        .fold(f64::INFINITY, f64::min);
    body.min(tail)
}

/// The lateral position `(y, z)` cut back to the distance `limit` from the channel axis (the
/// contact clearance), keeping its polar angle; 1 where it was cut.
pub fn cut_at_wall(y: f64, z: f64, limit: f64) -> (f64, f64, u8) {
    let r = y.hypot(z);
    if r > limit {
        (y * limit / r, z * limit / r, 1)
    } else {
        (y, z, 0)
    }
}

fn rotate(angle: f64, y: f64, z: f64) -> (f64, f64) {
    let (s, c) = angle.sin_cos();
    (c * y - s * z, s * y + c * z)
}

/// The case as the mesher places the swimmer of lab position `(y, z)` and tail angle `tail`
/// (rad): its axis `offset` towards -z of the channel's, the frame turned by `alpha` about x
/// from the lab's (lab = R(alpha) mesh).
fn configuration(case: &Case, x: f64, y: f64, z: f64, tail: f64) -> (Case, f64) {
    let r = y.hypot(z);
    let alpha = if r == 0.0 { 0.0 } else { z.atan2(y) + 0.5 * PI };
    let mut c = case.clone();
    c.placement.offset = r;
    c.placement.axial = case.placement.axial + x;
    c.tail.phase_deg = (tail - alpha).to_degrees().rem_euclid(360.0);
    (c, alpha)
}

/// Integrate the trajectory of `case` (its `[dynamics]`), writing into `out`: `trajectory.csv`,
/// `resistance.jsonl`, `trajectory.pvd` with a swimmer surface per step, the plots
/// `trajectory-section.png` and `trajectory-side.png`, and `checkpoint.json` after every step.
pub fn trajectory(case: &Case, out: &Path, opts: &TrajectoryOptions) -> Result<TrajectoryOutcome> {
    std::fs::create_dir_all(out).map_err(|e| crate::output::IoError::new(out, e))?;
    // The duration is not part of the settings a checkpoint must match: a restart may extend it.
    let mut settings = case.clone();
    settings.dynamics.revolutions = crate::case::DynamicsSettings::default().revolutions;
    let fingerprint = crate::fingerprint::of_case(&settings, "trajectory")?;
    let ck_path = out.join("checkpoint.json");
    let mut ck = if opts.restart && ck_path.exists() {
        let text = std::fs::read_to_string(&ck_path).map_err(|e| crate::output::IoError::new(&ck_path, e))?;
        let ck: Checkpoint = serde_json::from_str(&text)
            .map_err(|e| Error::Input(format!("{}: not a trajectory checkpoint: {e}", ck_path.display())))?;
        if ck.fingerprint != fingerprint {
            return Err(Error::Input(format!(
                "{}: the checkpoint is of other settings; run without --restart to start again",
                ck_path.display()
            )));
        }
        log::info!("restarting after step {} of {}", ck.steps.len(), out.display());
        ck
    } else {
        Checkpoint { fingerprint, ..Default::default() }
    };
    let dy = &case.dynamics;
    let per_rev = dy.steps_per_revolution as usize;
    let total = (dy.revolutions * per_rev as f64).round().max(1.0) as usize;
    let dt = 1.0 / per_rev as f64;
    let chi = case.tail.helix().handedness().chi();
    // The sense that drives the swimmer nose first (`swimming::free_swimming_in`), or reversed.
    let sense = if dy.swimming == crate::case::Swimming::Puller { -1.0 } else { 1.0 };
    let tail_rate = -sense * chi * 2.0 * PI;
    let relative = case.solver.tail_rate == crate::case::TailRate::Relative;
    let weight = net_weight_star(case);
    let setup = crate::swimming::Setup { six_dof: true, ..crate::swimming::Setup::of_case(case) };
    let bar = super::progress::bar(total as u64 + 1, "steps");
    bar.set_position(ck.steps.len() as u64);
    let limit = case.channel.radius - reach(case) - CONTACT_GAP;
    if limit <= 0.0 {
        return Err(Error::Input(format!(
            "the swimmer (reach {} from its axis) leaves no room of {CONTACT_GAP} to the wall of radius {}",
            reach(case),
            case.channel.radius
        )));
    }
    while ck.steps.len() <= total {
        let k = ck.steps.len();
        let t0 = Instant::now();
        // The configuration of step k from the last two.
        let (x, y, z, tail, roll, contact) = match ck.steps.as_slice() {
            [] => (0.0, 0.0, -case.placement.offset, case.tail.phase_deg.to_radians(), 0.0, 0),
            [.., prev] => {
                let older = (k >= 2).then(|| &ck.steps[k - 2]);
                let ab = |now: f64, before: Option<f64>| match before {
                    Some(b) => 1.5 * now - 0.5 * b,
                    None => now,
                };
                let vx = ab(prev.u_x, older.map(|o| o.u_x));
                let vy = ab(prev.u_y, older.map(|o| o.u_y));
                let vz = ab(prev.u_z, older.map(|o| o.u_z));
                let wx = ab(prev.omega_x, older.map(|o| o.omega_x));
                let (y, z, contact) = cut_at_wall(prev.y + dt * vy, prev.z + dt * vz, limit);
                let roll = 2.0 * prev.qx.atan2(prev.qw) + dt * wx;
                // The tail turns at its rate in the lab, or at it relative to the body.
                let tail = prev.tail_phase_deg.to_radians() + dt * if relative { tail_rate + wx } else { tail_rate };
                (prev.x + dt * vx, y, z, tail, roll, contact)
            }
        };
        let (c, alpha) = configuration(case, x, y, z, tail);
        crate::case::checks::check(&c, crate::case::schema::Uses::RUN)
            .map_err(|e| Error::Compute(format!("step {k}: the swimmer's configuration is refused: {e}")))?;
        bar.set_message(format!("meshing step {k}"));
        let built = super::mesh::build(&c)?;
        super::memory::check(
            super::memory::run_peak_mb(built.record.taylor_hood_dofs),
            &format!("the solve of step {k} ({} DOFs)", built.record.taylor_hood_dofs),
            opts.force,
        )?;
        bar.set_message(format!("solving step {k}"));
        let fs = crate::swimming::free_swimming_in(&built.mesh, chi, TailMotion::RigidRotation, setup)
            .map_err(|e| Error::Compute(format!("{}: step {k}: solver: {e}", case.case.name)))?;
        // The same check of the flow as `run`'s: a mesh whose flow loses flux is named.
        if let Some(w) =
            super::run::flux_warning(&format!("{} (step {k})", case.case.name), c.tail.phase_deg, fs.flux_imbalance)
        {
            log::warn!("{w}");
        }
        let six = fs.six_dof.as_ref().expect("a six-DOF set-up");
        let r = nalgebra::Matrix6::from_fn(|i, j| six.resistance[i][j]);
        let cc = nalgebra::Vector6::from_column_slice(&six.coupling);
        // The weight in the mesh frame: lab (0, 0, -W) turned by -alpha.
        let (gy, gz) = rotate(-alpha, 0.0, -weight);
        let external = [0.0, gy, gz, 0.0, 0.0, 0.0];
        let v = loaded_swimming(&r, &cc, tail_rate, relative, &external, &[0, 1, 2, 3])
            .ok_or_else(|| Error::Compute(format!("step {k}: the resistance matrix is singular")))?;
        let free = loaded_swimming(&r, &cc, tail_rate, relative, &external, &[0, 1, 2, 3, 4, 5])
            .ok_or_else(|| Error::Compute(format!("step {k}: the resistance matrix is singular")))?;
        let (uy, uz) = rotate(alpha, v[1], v[2]);
        let (ty, tz) = rotate(alpha, free[4], free[5]);
        let row = StepRow {
            step: k,
            t: k as f64 * dt,
            x,
            y,
            z,
            qw: (0.5 * roll).cos(),
            qx: (0.5 * roll).sin(),
            qy: 0.0,
            qz: 0.0,
            tail_phase_deg: tail.to_degrees(),
            wall_clearance: wall_clearance(&c, c.placement.offset),
            u_x: v[0],
            u_y: uy,
            u_z: uz,
            omega_x: v[3],
            tilt_rate_y: ty,
            tilt_rate_z: tz,
            contact,
            tets: built.record.tets,
            dofs: built.record.taylor_hood_dofs,
            seconds: t0.elapsed().as_secs_f64(),
        };
        log::info!(
            "step {k}/{total}: t = {:.3}, (y, z) = ({:+.4}, {:+.4}), clearance {:.4}, U* = {:.5e}, lateral ({:+.3e}, {:+.3e}){}",
            row.t,
            row.y,
            row.z,
            row.wall_clearance,
            row.u_x,
            row.u_y,
            row.u_z,
            if contact == 1 { ", at the wall" } else { "" }
        );
        if case.output.vtk {
            write_surface(out, k, &built.mesh, &row, alpha)?;
        }
        ck.resistance.push(ResistanceRow {
            step: k,
            t: row.t,
            r: six.resistance,
            coupling: six.coupling,
            asymmetry: six.asymmetry,
            smallest_eigenvalue_ratio: six.smallest_eigenvalue_ratio,
        });
        ck.steps.push(row);
        write_tables(out, &ck, case)?;
        let json = serde_json::to_vec(&ck).expect("a checkpoint serialises");
        crate::output::write_atomic(&ck_path, &json)?;
        bar.inc(1);
    }
    bar.finish_and_clear();
    // A restart of a finished trajectory writes its tables and plots again.
    write_tables(out, &ck, case)?;
    let mut files: Vec<PathBuf> =
        ["trajectory.csv", "resistance.jsonl", "checkpoint.json"].iter().map(|f| out.join(f)).collect();
    if case.output.vtk {
        files.push(out.join("trajectory.pvd"));
    }
    for name in ["trajectory-section.png", "trajectory-side.png"] {
        if out.join(name).exists() {
            files.push(out.join(name));
        }
    }
    Ok(TrajectoryOutcome { steps: ck.steps, resistance: ck.resistance, files })
}

/// The swimmer's surface of step `k` in the lab frame, `swimmer_KKKK.vtu`.
fn write_surface(out: &Path, k: usize, mesh: &meshing::TetMesh, row: &StepRow, alpha: f64) -> Result<()> {
    let mut m = mesh.clone();
    // Mesh frame: the swimmer's axis along x through the origin; lab: turned by alpha about x
    // and moved to the swimmer's position.
    for p in m.points.iter_mut() {
        let (y, z) = rotate(alpha, p[1], p[2]);
        *p = [p[0] + row.x, y + row.y, z + row.z];
    }
    let name = format!("swimmer_{k:04}.vtu");
    crate::vtk::write(crate::vtk::swimmer_markers(&m), &out.join(&name))?;
    Ok(())
}

/// `trajectory.csv`, `resistance.jsonl`, `trajectory.pvd` and the plots of the steps so far.
fn write_tables(out: &Path, ck: &Checkpoint, case: &Case) -> Result<()> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for row in &ck.steps {
        w.serialize(row).expect("a step row serialises");
    }
    let bytes = w.into_inner().expect("an in-memory CSV");
    crate::output::write_atomic(&out.join("trajectory.csv"), &bytes)?;
    let mut jsonl = String::new();
    for r in &ck.resistance {
        jsonl.push_str(&serde_json::to_string(r).expect("a resistance row serialises"));
        jsonl.push('\n');
    }
    crate::output::write_atomic(&out.join("resistance.jsonl"), jsonl.as_bytes())?;
    if case.output.vtk {
        let entries: Vec<(f64, usize, String)> =
            ck.steps.iter().map(|s| (s.t, 0, format!("swimmer_{:04}.vtu", s.step))).collect();
        crate::vtk::write_pvd(&out.join("trajectory.pvd"), &entries)?;
    }
    plots(out, &ck.steps, case)
}

fn plots(out: &Path, steps: &[StepRow], case: &Case) -> Result<()> {
    use crate::plot::{Chart, Marker, Model, Series, XAxis};
    let path = |points: Vec<(f64, f64)>, label: &str, model: Model| Series {
        label: label.into(),
        model,
        marker: Marker::Circle,
        points: points.into_iter().map(|(a, b)| (a, b, None)).collect(),
        line: true,
        in_legend: true,
    };
    let rc = case.channel.radius;
    let wall: Vec<(f64, f64)> =
        (0..=180).map(|k| (2.0 * PI * k as f64 / 180.0).sin_cos()).map(|(s, c)| (rc * c, rc * s)).collect();
    let section = Chart {
        title: format!("{}: the swimmer's axis seen along the channel", case.case.name),
        x_label: "y (length units)".into(),
        y_label: "z (length units, up)".into(),
        x_axis: XAxis::Linear,
        y_log: false,
        series: vec![
            Series { marker: Marker::Hidden, ..path(wall, "channel wall", Model::Experiment) },
            path(steps.iter().map(|s| (s.y, s.z)).collect(), "swimmer axis", Model::Helisim),
        ],
        marker_legend: Vec::new(),
    };
    let side = Chart {
        title: format!("{}: the swimmer's axis from the side", case.case.name),
        x_label: "x along the channel (length units)".into(),
        y_label: "offset from the channel axis (length units)".into(),
        x_axis: XAxis::Linear,
        y_log: false,
        series: vec![
            path(steps.iter().map(|s| (s.x, s.z)).collect(), "z (up)", Model::Helisim),
            path(steps.iter().map(|s| (s.x, s.y)).collect(), "y", Model::HelisimSeries(1)),
        ],
        marker_legend: Vec::new(),
    };
    for (chart, name) in [(section, "trajectory-section.png"), (side, "trajectory-side.png")] {
        chart.write_png(&out.join(name)).map_err(|e| Error::Compute(format!("plot {name}: {e}")))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_step_through_the_wall_is_cut_at_the_contact_clearance() {
        assert_eq!(cut_at_wall(0.1, -0.2, 0.5), (0.1, -0.2, 0));
        let (y, z, cut) = cut_at_wall(0.3, -0.4, 0.25);
        assert_eq!(cut, 1);
        assert!((y.hypot(z) - 0.25).abs() < 1e-15 && (z.atan2(y) - (-0.4f64).atan2(0.3)).abs() < 1e-15);
    }

    #[test]
    fn the_mesh_frame_puts_the_swimmer_below_the_axis_and_turns_the_tail_with_it() {
        let case = crate::catalogue::thesis_cases().unwrap().into_iter().find(|c| c.case.name == "B3").unwrap();
        // At the floor (z < 0) the frame is the lab's; to the side (+y) it is turned by 90 degrees about x.
        let (c, alpha) = configuration(&case, 0.0, 0.0, -0.3, 0.5);
        assert!((c.placement.offset - 0.3).abs() < 1e-15 && alpha.abs() < 1e-15);
        assert!((c.tail.phase_deg - 0.5f64.to_degrees()).abs() < 1e-12);
        let (c, alpha) = configuration(&case, 0.0, 0.3, 0.0, 0.5);
        assert!((alpha - 0.5 * PI).abs() < 1e-15, "{alpha}");
        // The mesh's swimmer position (0, -offset) turned by alpha is the lab's.
        let (y, z) = rotate(alpha, 0.0, -c.placement.offset);
        assert!((y - 0.3).abs() < 1e-15 && z.abs() < 1e-15, "({y}, {z})");
        // Gravity (lab -z) in the mesh frame of a swimmer at the floor points to its wall (-z).
        let (gy, gz) = rotate(-0.0, 0.0, -1.0);
        assert!(gy.abs() < 1e-15 && gz < 0.0);
    }
}
