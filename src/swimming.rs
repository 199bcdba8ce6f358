//! Free swimming by quasi-steady Stokes mobility (docs/methods/swimming.md): three unit problems on
//! one mesh and one factorisation, combined so that the swimmer is force- and torque-free along
//! and about its axis.
//!
//! In non-dimensional units (`mu* = 1`, which does not change `U*`, `Omega*`, `Q*`: Stokes flow
//! is linear in the viscosity), with the swimmer translating at `U`, the body turning at `W_b`
//! and the tail at the lab-frame rate `w_t = -chi 2 pi` (`chi = +1` for a left-handed helix: the
//! sense that drives it nose-first), the x-force and x-torque of the fluid on body + tail are
//!
//! ```text
//! F = U F_a + W_b F_b + w_t F_c = 0,     T = U T_a + W_b T_b + w_t T_c = 0,
//! ```
//!
//! with `(F, T)_a` from the whole swimmer translating at `e_x`, `(F, T)_b` from the body turning
//! at unit rate and `(F, T)_c` from the tail turning at unit rate (the variational reactions).
//! The flow rate is the flux through the outlet of the superposed solution; `Omega*` is reported
//! as `-W_b sign(w_t)` (positive against the tail), as the RFT model does.

use std::f64::consts::PI;
use std::time::Instant;

use meshing::geometry::{SwimmerDomain, TailShape};
use meshing::mesh::markers;
use meshing::swimmer::MeshSizes;
use meshing::{Envelope, TetMesh};

use crate::case::{Case, Nose, TailForm};
use crate::fem::mobility::{PartLoads, Resistance};
use crate::fem::solver::SolverError;
use crate::fem::stokes::{Stokes, StokesSolution};

/// The meshed geometry of a case: the true helical tube gets the smooth Gaussian root ramp with
/// the case's `tail.envelope_width` (default `s0 = 0.3`), whatever envelope
/// the RFT uses; the straight form is the thesis' reference cylinder.
pub fn domain(case: &Case) -> SwimmerDomain {
    let t = &case.tail;
    let helix = t.helix();
    let travelling = case.solver.tail_model == crate::case::TailModel::TravellingWave;
    // The thesis' model keeps its own ramp (the sheared cylinder can follow a kink).
    let helix = if travelling {
        helix
    } else {
        meshing::Helix::new(
            t.amplitude,
            t.wavelength,
            t.apparent_length(),
            Envelope::Gaussian { width: t.envelope_width() },
            helix.handedness(),
            helix.phase(),
        )
        .expect("validated by Case::validate")
    };
    SwimmerDomain {
        channel_radius: case.channel.radius,
        channel_length: case.channel.length,
        offset: case.placement.offset,
        axial: case.placement.axial,
        body_radius: case.body.radius,
        cylinder_length: case.body.cylinder_length,
        hemisphere: case.body.nose == Nose::Hemisphere,
        rim_radius: case.mesh.rim_fillet,
        helix,
        filament_radius: t.filament_radius,
        root_taper: None,
        tail: match (travelling, case.mesh.tail_form) {
            (true, _) => TailShape::Sheared,
            (false, TailForm::Helix) => TailShape::Helical,
            (false, TailForm::Straight) => TailShape::Straight,
        },
    }
}

/// The mesh sizes of the case's tail form: its preset with any explicit sizes
/// ([`crate::case::MeshSettings::sizes`]).
pub fn mesh_sizes(case: &Case) -> MeshSizes {
    case.mesh.sizes(domain(case).tail)
}

/// Force along and torque about x of one unit problem, on the body and on the tail.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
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

impl AxialLoad {
    fn scaled(&self, s: f64) -> AxialLoad {
        AxialLoad {
            body_force: s * self.body_force,
            body_torque: s * self.body_torque,
            tail_force: s * self.tail_force,
            tail_torque: s * self.tail_torque,
        }
    }
    fn add(&self, o: &AxialLoad) -> AxialLoad {
        AxialLoad {
            body_force: self.body_force + o.body_force,
            body_torque: self.body_torque + o.body_torque,
            tail_force: self.tail_force + o.tail_force,
            tail_torque: self.tail_torque + o.tail_torque,
        }
    }
}

/// The free-swimming state and what it took.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FreeSwimming {
    /// Forward speed (non-dimensional, positive nose-first).
    pub u_star: f64,
    /// Body rate, rad per time unit, positive against the tail.
    pub omega_star: f64,
    /// Flow rate through the channel, positive towards the nose.
    pub q_star: f64,
    /// Tail rate in the lab frame used (rad per time unit).
    pub tail_rate: f64,
    /// Unit problems: translation, body rotation, tail rotation (mu* = 1).
    pub unit_loads: [AxialLoad; 3],
    /// Loads in the free-swimming state (body and tail separately; they cancel in sum).
    pub loads: AxialLoad,
    /// Motor torque (on the tail, equal and opposite on the body), non-dimensional.
    pub motor_torque: f64,
    /// Mechanical power `-(F.U + T.W)` delivered to the fluid by the tail rotation.
    pub power: f64,
    /// Same with the traction integral instead of the reaction (a discretisation indicator).
    pub u_star_traction: f64,
    /// Omega from the traction integral.
    pub omega_star_traction: f64,
    /// Taylor-Hood DOFs and free DOFs.
    pub dofs: (usize, usize),
    /// Factorisation and solve time, seconds.
    pub seconds: (f64, f64),
    /// Refinement steps and final relative residual of the three solves.
    pub solves: Vec<(usize, f64)>,
    /// `(Q_inlet + Q_outlet) / max |Q|`: the flow the discrete field loses between the inlet and
    /// the outlet. With the constants in the P1 pressure space the boundary fluxes of a solution
    /// sum to zero, so on a valid mesh this is at the solver's precision; a tail surface that
    /// covers itself twice (docs/methods/meshing.md, "The grading of the shelled mesh") breaks that.
    pub flux_imbalance: f64,
    /// With [`Setup::six_dof`]: the swimmer free in all six DOFs.
    pub six_dof: Option<SixDof>,
    /// The lab-frame flow of the free-swimming state at the mesh nodes.
    #[serde(skip)]
    pub flow: NodalFlow,
    /// The traction of the fluid on the swimmer in the free-swimming state, at the nodes of its
    /// surface (`mu* = 1`: in units of `mu f`).
    #[serde(skip)]
    pub traction: Vec<(u32, [f64; 3])>,
}

/// The swimmer free in all six DOFs at one tail phase, from the grand resistance matrix `R` and
/// the coupling column ([`Resistance::six_dof_swimming`]); non-dimensional, in the swimmer's axes,
/// rotations and torques about the body's rear-face centre.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SixDof {
    /// `[U_x, U_y, U_z, W_x, W_y, W_z]`: the swimmer's velocity and rotation rate.
    pub velocity: [f64; 6],
    /// `max |R - R^T| / max |R|`: Lorentz reciprocity makes `R` symmetric; this is how far the
    /// discrete one is from it.
    pub asymmetry: f64,
    /// Smallest eigenvalue of the symmetric part of `R` over its largest (positive: `R` is
    /// positive definite, as dissipation requires).
    pub smallest_eigenvalue_ratio: f64,
    /// The grand resistance matrix `R` (`[F; T] = -R V - c w` of the fluid on the swimmer), by
    /// rows, `mu* = 1`.
    pub resistance: [[f64; 6]; 6],
    /// The tail's coupling column `c`.
    pub coupling: [f64; 6],
}

/// A flow field at the nodes of a P2 mesh: velocity (3 per node) and pressure (the P1 pressure,
/// interpolated linearly to the mid-edge nodes).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct NodalFlow {
    /// Velocity, `[u, v, w]` per node.
    pub velocity: Vec<f64>,
    /// Pressure per node.
    pub pressure: Vec<f64>,
}

/// Vorticity `curl u` of a nodal P2 velocity (3 per node) at each element's centroid, through the
/// isoparametric map: `grad N = J^-T grad_xi N`.
pub fn vorticity(mesh: &TetMesh, velocity: &[f64]) -> Vec<f64> {
    use meshing::p2::{inv3, jacobian, shape_gradients};
    let xi = [0.25; 3];
    let g = shape_gradients(xi);
    let mut out = Vec::with_capacity(3 * mesh.tets.len());
    for (t, tet) in mesh.tets.iter().enumerate() {
        let x = mesh.tet_points(t);
        let (j, det) = jacobian(&x, xi);
        let inv = inv3(&j, det);
        // du[c][i] = d u_c / d x_i
        let mut du = [[0.0; 3]; 3];
        for (a, &n) in tet.iter().enumerate() {
            let gx: [f64; 3] = std::array::from_fn(|i| (0..3).map(|d| inv[d][i] * g[a][d]).sum());
            for c in 0..3 {
                for i in 0..3 {
                    du[c][i] += velocity[3 * n as usize + c] * gx[i];
                }
            }
        }
        out.extend([du[2][1] - du[1][2], du[0][2] - du[2][0], du[1][0] - du[0][1]]);
    }
    out
}

/// The nodal velocity and pressure of a Taylor–Hood DOF vector.
pub fn nodal_flow(mesh: &TetMesh, th: &crate::fem::taylor_hood::TaylorHood, values: &[f64]) -> NodalFlow {
    let n = mesh.points.len();
    let velocity = (0..n).flat_map(|i| (0..3).map(move |c| (i, c))).map(|(i, c)| values[th.u(i as u32, c)]).collect();
    let mut pressure = vec![0.0; n];
    for v in 0..mesh.n_vertices {
        pressure[v] = values[th.p(v as u32)];
    }
    for t in &mesh.tets {
        for (k, &(a, b)) in meshing::p2::TET_EDGES.iter().enumerate() {
            pressure[t[4 + k] as usize] = 0.5 * (pressure[t[a] as usize] + pressure[t[b] as usize]);
        }
    }
    NodalFlow { velocity, pressure }
}

pub use crate::fem::mobility::TailMotion;

/// Solve the free-swimming problem on `mesh` (markers WALL, INLET, OUTLET, BODY, TAIL; the tail
/// rigid, turning about the x axis). `chi` is +1 for a left-handed helix.
pub fn free_swimming(mesh: &TetMesh, chi: f64) -> Result<FreeSwimming, SolverError> {
    free_swimming_with(mesh, chi, TailMotion::RigidRotation)
}

/// The set-up of a free-swimming solve beyond the mesh and the tail's motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Setup {
    /// No-slip lids at the channel's ends instead of open, traction-free ends.
    pub closed_ends: bool,
    /// The tail's rate is prescribed relative to the body (the motor's), not in the lab frame.
    pub relative_tail_rate: bool,
    /// Solve all six rigid columns and report the swimmer free in all six DOFs beside the
    /// thesis' two ([`FreeSwimming::six_dof`]).
    pub six_dof: bool,
}

impl Setup {
    /// The set-up a case asks for.
    pub fn of_case(case: &Case) -> Self {
        Setup {
            closed_ends: case.channel.ends == crate::case::Ends::Closed,
            relative_tail_rate: case.solver.tail_rate == crate::case::TailRate::Relative,
            six_dof: case.solver.motion == crate::case::Motion::Free,
        }
    }
}

/// [`free_swimming`] with the given tail motion: the unit problems of [`Resistance::compute`]
/// (the swimmer translating along x, turning about x, the tail turning) on one factorisation,
/// balanced by [`Resistance::axial_swimming`].
pub fn free_swimming_with(mesh: &TetMesh, chi: f64, motion: TailMotion) -> Result<FreeSwimming, SolverError> {
    free_swimming_in(mesh, chi, motion, Setup::default())
}

/// [`free_swimming_with`] in the set-up `setup`: closed ends are no-slip lids (the pressure,
/// then determined up to a constant, pinned at one vertex); a relative tail rate turns the tail
/// with the body plus the prescribed rate ([`Resistance::axial_swimming_relative`]).
pub fn free_swimming_in(
    mesh: &TetMesh,
    chi: f64,
    motion: TailMotion,
    setup: Setup,
) -> Result<FreeSwimming, SolverError> {
    let t0 = Instant::now();
    let mut dirichlet = vec![markers::WALL, markers::BODY, markers::TAIL];
    if setup.closed_ends {
        dirichlet.extend([markers::INLET, markers::OUTLET]);
    }
    let stokes = Stokes::new(mesh, 1.0, &dirichlet, setup.closed_ends)?;
    let t_factor = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let tail_rate = -chi * 2.0 * PI;
    let columns: &[usize] = if setup.six_dof { &[0, 1, 2, 3, 4, 5] } else { &[0, 3] };
    let res = Resistance::compute(&stokes, [0.0; 3], motion, columns)?;
    // Where each unit solution is: the rigid columns in `columns`' order, then the coupling, then
    // (travelling wave) the body's own rotation.
    let at = |j: usize| columns.iter().position(|&c| c == j).expect("a solved column");
    let (coupling_at, body_at) = (columns.len(), columns.len() + 1);
    let six_dof = if setup.six_dof {
        let r = res.matrix().ok_or(SolverError::Singular)?;
        let scale = r.amax();
        let asymmetry = (r - r.transpose()).amax() / scale;
        let eig = ((r + r.transpose()) * 0.5).symmetric_eigenvalues();
        let velocity = res.six_dof_swimming(tail_rate, setup.relative_tail_rate).ok_or(SolverError::Singular)?;
        let c = res.coupling_column();
        Some(SixDof {
            velocity,
            asymmetry,
            smallest_eigenvalue_ratio: eig.min() / eig.max(),
            resistance: std::array::from_fn(|i| std::array::from_fn(|j| r[(i, j)])),
            coupling: std::array::from_fn(|i| c[i]),
        })
    } else {
        None
    };
    let swim =
        if setup.relative_tail_rate { res.axial_swimming_relative(tail_rate) } else { res.axial_swimming(tail_rate) }
            .ok_or(SolverError::Singular)?;
    let axial = |p: &PartLoads| AxialLoad {
        body_force: p.body[0],
        body_torque: p.body[3],
        tail_force: p.tail[0],
        tail_torque: p.tail[3],
    };
    let reaction: Vec<AxialLoad> = swim.unit.iter().map(axial).collect();
    // The same balance with the traction integrals instead of the reactions: a discretisation
    // indicator.
    let weights = res.superposition(&swim, tail_rate);
    let traction_of = |sol: &StokesSolution| {
        let (fb, tb) = stokes.traction_integral(sol, markers::BODY, [0.0; 3]);
        let (ft, tt) = stokes.traction_integral(sol, markers::TAIL, [0.0; 3]);
        PartLoads { body: [fb[0], fb[1], fb[2], tb[0], tb[1], tb[2]], tail: [ft[0], ft[1], ft[2], tt[0], tt[1], tt[2]] }
    };
    let by_traction = Resistance {
        origin: res.origin,
        rigid: {
            let mut r = [None; 6];
            r[0] = Some(traction_of(&res.solutions[at(0)]));
            r[3] = Some(traction_of(&res.solutions[at(3)]));
            r
        },
        coupling: traction_of(&res.solutions[coupling_at]),
        body_rotation: res.body_rotation.map(|_| traction_of(&res.solutions[body_at])),
        solutions: Vec::new(),
    };
    let by_traction_swim = if setup.relative_tail_rate {
        by_traction.axial_swimming_relative(tail_rate)
    } else {
        by_traction.axial_swimming(tail_rate)
    };
    let (ut, wt) = by_traction_swim.map_or((f64::NAN, f64::NAN), |s| (s.u, s.body_rate));
    let (u, w) = (swim.u, swim.body_rate);
    let values: Vec<f64> = (0..res.solutions[0].values.len())
        .map(|i| weights.iter().zip(&res.solutions).map(|(c, s)| c * s.values[i]).sum())
        .collect();
    let flow = nodal_flow(mesh, &stokes.dofs(), &values);
    let traction = stokes.nodal_traction_of(&values, &[markers::BODY, markers::TAIL]);
    let combined = StokesSolution { values, residual: Vec::new(), stats: res.solutions[0].stats };
    let q = stokes.flux(&combined, markers::OUTLET);
    let q_in = stokes.flux(&combined, markers::INLET);
    // Closed ends carry no flux by their boundary condition: nothing to balance.
    let flux_imbalance =
        if setup.closed_ends { 0.0 } else { (q_in + q) / q_in.abs().max(q.abs()).max(f64::MIN_POSITIVE) };
    // The far field's weak flux through four cross-sections, which a locally conservative field
    // would share with the outlet (docs/methods/meshing.md, "Long far-field cells").
    if log::log_enabled!(log::Level::Debug) {
        let (lo, hi) =
            mesh.points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p[0]), b.max(p[0])));
        let sections: Vec<String> = [0.15, 0.3, 0.7, 0.85]
            .iter()
            .map(|f| {
                let c = lo + f * (hi - lo);
                format!("{c:.2}: {:.6e}", stokes.flux_at(&combined, c, 3.0))
            })
            .collect();
        log::debug!("flux: outlet {q:.6e}, inlet {q_in:.6e}, sections {}", sections.join(", "));
    }
    let loads = reaction[0].scaled(u).add(&reaction[1].scaled(w)).add(&reaction[2].scaled(tail_rate));
    // The tail's load is balanced by the motor: the motor torque on the tail is -T_tail.
    let motor_torque = -loads.tail_torque;
    // The tail's own rate in the lab frame: the prescribed one, plus the body's when relative.
    let tail_lab = if setup.relative_tail_rate { tail_rate + w } else { tail_rate };
    let power = -(loads.body_force * u + loads.tail_force * u + loads.body_torque * w + loads.tail_torque * tail_lab);
    let sign = tail_rate.signum();
    Ok(FreeSwimming {
        u_star: u,
        omega_star: -w * sign,
        q_star: q,
        flux_imbalance,
        tail_rate,
        unit_loads: [reaction[0], reaction[1], reaction[2]],
        loads,
        motor_torque,
        power,
        u_star_traction: ut,
        omega_star_traction: -wt * sign,
        dofs: (stokes.dofs().len(), stokes.free_dofs()),
        seconds: (t_factor, t1.elapsed().as_secs_f64()),
        solves: res.solutions.iter().map(|s| (s.stats.refinements, s.stats.residual)).collect(),
        six_dof,
        flow,
        traction,
    })
}
