//! The thesis' robots with the ALE method: the reference mesh, the mesh motion, the swimmer's
//! inertia and the time loop with its per-step samples and revolution statistics.
//!
//! Non-dimensional units (docs/methods/ale.md): length `D`, time `1/f` (the tail turns once per
//! unit), density `rho`; so `rho* = 1` and `mu* = 1/Re = mu / (rho D^2 f)`. The time step is
//! `1 / ale.steps_per_revolution`.
//!
//! The swimmer is neutrally buoyant: its mass is the volume of body and tail, its moment of
//! inertia about x that of a uniform body (cylinder `pi R^4 L / 2` and hemisphere
//! `4 pi R^5 / 15`); the tail's own inertia does not enter because its rate is prescribed.

use std::f64::consts::PI;

use meshing::geometry::{SwimmerDomain, TailShape};
use meshing::mesh::markers;
use meshing::swimmer::MeshReport;
use meshing::TetMesh;

use super::motion::{Accordion, MeshMotion, MotionKind, WallMap};
use super::transient::{AleError, AleFlow, AleSettings, AleState, BoundaryPoint, FreeSwimmer};
use crate::case::{AleMotion, Case, Nose, TailModel};
use crate::swimming::{self, FreeSwimming, TailMotion};

/// The reference geometry of the ALE run. With the thesis' deforming mesh (`ale.motion =
/// wave`): its straight cylinder, whose envelope is the case's own ramp (eqs 4.35-4.36). With the
/// rotating mesh: the tail at `t = 0` of `solver.tail_model` — the true helical tube (smooth
/// root ramp) or the thesis' wave-displaced cylinder, which on the axis is the same surface
/// turned about x at every instant (each y-z section is a disc about the turning centre line).
pub fn reference_domain(case: &Case) -> SwimmerDomain {
    let mut c = case.clone();
    if case.ale.motion == AleMotion::Wave {
        c.solver.tail_model = TailModel::TravellingWave;
    }
    let mut d = swimming::domain(&c);
    if case.ale.motion == AleMotion::Wave {
        d.tail = TailShape::Straight;
    }
    d
}

/// Whether the tail's material motion is the thesis' travelling wave (sections translating on
/// circles) rather than the rigid rotation of the helix.
pub fn travelling_wave(case: &Case) -> bool {
    case.ale.motion == AleMotion::Wave || case.solver.tail_model == TailModel::TravellingWave
}

/// The result records' model label.
pub fn model_label(case: &Case) -> &'static str {
    match (case.ale.motion, travelling_wave(case)) {
        (AleMotion::Wave, _) => "fem-ale-deforming-travelling-wave",
        (AleMotion::RigidRotation, true) => "fem-ale-rotating-travelling-wave",
        (AleMotion::RigidRotation, false) => "fem-ale-rotating-rigid-helix",
    }
}

/// The tail's lab-frame rate: one revolution per time unit, in the sense that drives the
/// swimmer nose-first (`-2 pi chi`, `chi = +1` for a left-handed helix).
pub fn tail_rate(case: &Case) -> f64 {
    -case.tail.helix().handedness().chi() * 2.0 * PI
}

/// The mesh motion of `case` on its reference domain `d`: the accordion keeps the inlet and
/// outlet still and translates the interval from one unit behind the tail's taper to one unit
/// ahead of the nose with the swimmer.
pub fn mesh_motion(case: &Case, d: &SwimmerDomain) -> MeshMotion {
    let mid = d.mid_x();
    let ends = (mid - 0.5 * d.channel_length, mid + 0.5 * d.channel_length);
    let tail_end = -d.helix.length() - case.ale.tip_box;
    let swimmer = (
        (tail_end - 1.0).max(0.5 * (ends.0 + tail_end)),
        (d.body_length() + 1.0).min(0.5 * (ends.1 + d.body_length())),
    );
    let kind = match case.ale.motion {
        AleMotion::Wave => MotionKind::Wave {
            helix: d.helix,
            filament_radius: d.filament_radius,
            outer_radius: case.ale.outer_radius_of(case),
            tip_box: case.ale.tip_box,
        },
        AleMotion::RigidRotation => MotionKind::RigidRotation {
            // Off the axis, the turned wall is mapped back onto the channel outside the body.
            wall: (d.offset != 0.0).then_some(WallMap {
                channel_radius: d.channel_radius,
                channel_centre: [0.0, d.offset],
                inner_radius: d.body_radius,
            }),
        },
    };
    MeshMotion { kind, accordion: Accordion { ends, swimmer }, tail_rate: tail_rate(case) }
}

/// Root size over the length of the amplitude ramp: half of it still inverted elements at the
/// root of B3 (coarse preset), a quarter did not, an eighth also clears B2 and B4 off the axis
/// (docs/methods/ale.md section 1).
const ROOT_SIZE_PER_RAMP: f64 = 0.125;

/// The mesh sizes of the reference mesh: the case's preset, with the tail's root refined to
/// [`ROOT_SIZE_PER_RAMP`] of the length over which the wave's amplitude ramps up (the thesis' `1/C = 0.05`): the
/// straight cylinder is sheared there by `B C`, which a coarser root cannot follow without
/// inverting.
pub fn reference_sizes(case: &Case, d: &SwimmerDomain) -> meshing::swimmer::MeshSizes {
    let mut sizes = case.mesh.sizes(d.tail);
    if case.ale.motion == AleMotion::Wave {
        let ramp = match d.helix.envelope() {
            meshing::Envelope::Exponential { rate } => 1.0 / rate,
            meshing::Envelope::Gaussian { width } => width,
            meshing::Envelope::Uniform => f64::INFINITY,
        };
        sizes.root = sizes.tail.min(ROOT_SIZE_PER_RAMP * ramp);
    }
    sizes
}

/// Mass and body moment of inertia of the neutrally buoyant swimmer (`rho* = 1`).
pub fn free_swimmer(case: &Case) -> FreeSwimmer {
    let (r, l) = (case.body.radius, case.body.cylinder_length);
    let hemi = case.body.nose == Nose::Hemisphere;
    let body = PI * r * r * l + if hemi { 2.0 / 3.0 * PI * r.powi(3) } else { 0.0 };
    let tail = PI * case.tail.filament_radius.powi(2) * case.tail.helix().arc_length();
    let inertia = 0.5 * PI * r.powi(4) * l + if hemi { 4.0 / 15.0 * PI * r.powi(5) } else { 0.0 };
    FreeSwimmer { body: markers::BODY, tail: markers::TAIL, mass: body + tail, inertia }
}

/// `mu* = 1/Re = mu / (rho D^2 f)`.
pub fn mu_star(case: &Case) -> f64 {
    let f = &case.fluid;
    f.viscosity / (f.density * f.length_unit.powi(2) * f.frequency)
}

/// One time step's results in the thesis' quantities.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Sample {
    /// Step number (1-based).
    pub step: usize,
    /// Time (tail revolutions).
    pub t: f64,
    /// Swimmer displacement along x.
    pub x_sw: f64,
    /// Forward speed (positive nose-first).
    pub u_star: f64,
    /// Body rate, positive against the tail (as [`FreeSwimming::omega_star`]).
    pub omega_star: f64,
    /// Flow rate through the channel, positive towards the nose.
    pub q_star: f64,
    /// Force along x of the fluid on body and tail.
    pub force: [f64; 2],
    /// Torque about x of the fluid on body and tail.
    pub torque: [f64; 2],
    /// Smallest dihedral angle of the deformed mesh (vertex tetrahedra), degrees.
    pub min_dihedral: f64,
    /// Smallest curved Jacobian ratio of the deformed mesh.
    pub min_jacobian: f64,
    /// GMRES iterations of the step.
    pub gmres_iterations: usize,
    /// Whether the preconditioner was refactorised.
    pub refactorised: bool,
    /// Wall time of the step, seconds.
    pub seconds: f64,
    /// Of which: mesh motion and quality check, assembly, solves.
    #[serde(default)]
    pub split: [f64; 3],
}

impl Sample {
    /// The CSV header matching [`Self::csv_row`].
    pub const CSV_HEADER: &'static str = "step,t,x_sw,U_star,Omega_star,Q_star,F_body,F_tail,T_body,T_tail,min_dihedral_deg,min_jacobian,gmres_iterations,refactorised,seconds,seconds_motion,seconds_assembly,seconds_solve";

    /// One CSV row.
    pub fn csv_row(&self) -> String {
        format!(
            "{},{:.6},{:.8e},{:.8e},{:.8e},{:.8e},{:.6e},{:.6e},{:.6e},{:.6e},{:.3},{:.4},{},{},{:.3},{:.3},{:.3},{:.3}",
            self.step,
            self.t,
            self.x_sw,
            self.u_star,
            self.omega_star,
            self.q_star,
            self.force[0],
            self.force[1],
            self.torque[0],
            self.torque[1],
            self.min_dihedral,
            self.min_jacobian,
            self.gmres_iterations,
            u8::from(self.refactorised),
            self.seconds,
            self.split[0],
            self.split[1],
            self.split[2]
        )
    }
}

/// Minimum, maximum and time average of a quantity over one revolution.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Range {
    /// Minimum.
    pub min: f64,
    /// Maximum.
    pub max: f64,
    /// Time average (the mean of equally spaced samples over one period: the trapezoid rule of
    /// a periodic signal).
    pub avg: f64,
}

impl Range {
    fn of(v: impl Iterator<Item = f64> + Clone) -> Self {
        let n = v.clone().count() as f64;
        Self {
            min: v.clone().fold(f64::INFINITY, f64::min),
            max: v.clone().fold(f64::NEG_INFINITY, f64::max),
            avg: v.sum::<f64>() / n,
        }
    }
}

/// The thesis tables' figures: `U*`, `Omega*`, `Q*` over the last full revolution.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RevolutionSummary {
    /// Forward speed.
    #[serde(rename = "U_star")]
    pub u_star: Range,
    /// Body rate.
    #[serde(rename = "Omega_star")]
    pub omega_star: Range,
    /// Flow rate.
    #[serde(rename = "Q_star")]
    pub q_star: Range,
    /// The revolution's end time.
    pub t_end: f64,
}

/// Statistics over the last `steps_per_revolution` samples (`None` before one revolution).
pub fn last_revolution(samples: &[Sample], steps_per_revolution: usize) -> Option<RevolutionSummary> {
    if samples.len() < steps_per_revolution {
        return None;
    }
    let last = &samples[samples.len() - steps_per_revolution..];
    Some(RevolutionSummary {
        u_star: Range::of(last.iter().map(|s| s.u_star)),
        omega_star: Range::of(last.iter().map(|s| s.omega_star)),
        q_star: Range::of(last.iter().map(|s| s.q_star)),
        t_end: last[last.len() - 1].t,
    })
}

/// A meshed ALE case, ready to run.
pub struct AleCase {
    /// The case.
    pub case: Case,
    /// The reference mesh (at `t = 0` before the motion).
    pub mesh: TetMesh,
    /// Its mesher report.
    pub report: MeshReport,
    /// The mesh motion.
    pub motion: MeshMotion,
    /// The swimmer's inertia.
    pub swimmer: FreeSwimmer,
    /// The tail's centre line at `t = 0`.
    pub reference_helix: meshing::Helix,
    /// Solver settings.
    pub settings: AleSettings,
    /// Steps per revolution.
    pub steps_per_revolution: usize,
    /// Steps of the whole run.
    pub total_steps: usize,
}

impl AleCase {
    /// Mesh the reference geometry of `case`.
    pub fn new(case: &Case) -> Result<Self, AleError> {
        let d = reference_domain(case);
        let (mesh, report) = meshing::swimmer::swimmer_mesh(&d, &reference_sizes(case, &d))
            .map_err(|e| AleError::Mesh(format!("meshing case {}: {e}", case.case.name)))?;
        let steps = case.ale.steps_per_revolution as usize;
        let mut settings = AleSettings::new(mu_star(case), 1.0, 1.0 / steps as f64);
        settings.picard_iterations = case.ale.picard_iterations as usize;
        settings.picard_tolerance = case.ale.picard_tolerance;
        settings.gmres_tolerance = case.ale.gmres_tolerance;
        if case.ale.motion == AleMotion::Wave {
            settings.mid_nodes = super::transient::MidNodes::Guarded;
        }
        Ok(Self {
            case: case.clone(),
            motion: mesh_motion(case, &d),
            reference_helix: d.helix,
            swimmer: free_swimmer(case),
            settings,
            steps_per_revolution: steps,
            total_steps: (case.ale.revolutions * steps as f64).round().max(1.0) as usize,
            mesh,
            report,
        })
    }

    /// The mesh at `t = 0` (the tail deformed into its initial phase).
    pub fn initial_mesh(&self) -> TetMesh {
        let mut m = self.mesh.clone();
        for p in &mut m.points {
            *p = self.motion.position(*p, 0.0, 0.0);
        }
        m.update_curved();
        m
    }

    /// The quasi-steady Stokes mobility of the same tail model on the initial mesh: the ALE
    /// run's limit for `Re -> 0` (on the axis, where the configuration is steady).
    pub fn quasi_steady(&self) -> Result<FreeSwimming, AleError> {
        let mesh = self.initial_mesh();
        let chi = self.case.tail.helix().handedness().chi();
        let motion = if travelling_wave(&self.case) {
            TailMotion::TravellingWave(&self.reference_helix)
        } else {
            TailMotion::RigidRotation
        };
        Ok(swimming::free_swimming_with(&mesh, chi, motion)?)
    }

    /// Run from rest, or from `restart` (state and the samples so far), calling `observe` after
    /// every step (progress, snapshots, checkpoints; an error from it stops the run).
    pub fn run(
        &self,
        restart: Option<(AleState, Vec<Sample>)>,
        mut observe: impl FnMut(&AleFlow, &Sample, &[Sample]) -> Result<(), AleError>,
    ) -> Result<Vec<Sample>, AleError> {
        // The tail's no-slip value is its material velocity: the mesh velocity there, except for
        // the travelling wave on a rotating mesh, where the mesh slides along the surface (its
        // velocity differs from the sections' translation by a tangential vector, e_x x (r n)).
        // Walls at rest; the body's rigid motion is added by the solver's unit problems.
        let (w, helix) = (self.motion.tail_rate, self.reference_helix);
        let sliding = self.case.ale.motion == AleMotion::RigidRotation && travelling_wave(&self.case);
        let bc = move |p: &BoundaryPoint| {
            if p.marker != markers::TAIL {
                [0.0; 3]
            } else if sliding {
                let c = helix.rotated(w * p.t).point((-p.reference[0]).clamp(0.0, helix.length()));
                [0.0, -w * c[2], w * c[1]]
            } else {
                p.mesh_velocity
            }
        };
        let mut flow = AleFlow::new(
            &self.mesh,
            &self.motion,
            &[markers::WALL, markers::BODY, markers::TAIL],
            &bc,
            Some(self.swimmer),
            self.settings,
        )?;
        let mut samples = Vec::new();
        if let Some((state, s)) = restart {
            flow.restore(state);
            samples = s;
        }
        let sign = self.motion.tail_rate.signum();
        while flow.state.step < self.total_steps {
            let r = flow.step()?;
            let s = Sample {
                step: flow.state.step,
                t: r.t,
                x_sw: r.x_sw,
                u_star: r.u,
                omega_star: -r.w * sign,
                q_star: r.outlet_flux,
                force: r.force,
                torque: r.torque,
                min_dihedral: r.min_dihedral,
                min_jacobian: r.min_jacobian,
                gmres_iterations: r.gmres_iterations,
                refactorised: r.refactorised,
                seconds: r.seconds,
                split: r.split,
            };
            samples.push(s);
            observe(&flow, &s, &samples)?;
        }
        Ok(samples)
    }
}
