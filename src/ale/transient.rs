//! Implicit ALE time stepping of Navier–Stokes on a prescribed moving mesh, with an optional
//! free rigid swimmer (2 DOF: translation along and rotation about x) solved implicitly with
//! the flow.
//!
//! **Step.** From `t^n` to `t^{n+1} = t^n + dt` (BDF1 on the first step, BDF2 after):
//!
//! 1. predict the swimmer's speed `U* = 2 U^n - U^{n-1}` and displacement, and move every mesh
//!    node to `x(X, t^{n+1})` (the predicted displacement enters only the accordion stretch,
//!    `O(dt^3)` per step);
//! 2. assemble `K = S + C` on the new mesh (see [`super::navier_stokes`]) with the advecting
//!    velocity `w - u_m`, `w = 2 u^n - u^{n-1}` (linearly implicit, second order; optional
//!    Picard iterations with `w` = the latest iterate, to a tolerance);
//! 3. solve three systems with the same matrix: the particular one (history load, the tail's
//!    prescribed motion, walls at rest) and the two unit ones (swimmer translating at `e_x`,
//!    body turning at unit rate), by GMRES preconditioned by an LDL^T factorisation of the
//!    symmetric part `S` of an earlier step (refactorised when the iterations grow; for a mesh in
//!    rigid rotation the factor is turned with the mesh, `K(t) = Q K(t_f) Q^T`);
//! 4. with the variational reactions `F = F_0 + U F_U + W F_W` and `T = ...` (force of the fluid
//!    along x and torque about x on body + tail, inertia of the fluid included), solve the
//!    swimmer's equations of motion with the same BDF:
//!    `m (a_0 U + a_1 U^n + a_2 U^{n-1}) / dt = F`, `I (a_0 W + ...) / dt = T`
//!    (neutrally buoyant: `m = rho V_swimmer`; `I` the body's moment of inertia; the tail turns
//!    at its prescribed rate, so its own inertia does not enter the torque balance);
//! 5. superpose `u^{n+1} = u_0 + U u_U + W u_W` and advance the swimmer's displacement with the
//!    same BDF.
//!
//! This is implicit in `U` and `W`: no force feedback with a relaxation time (the thesis'
//! eq. 4.43), which at `Re ~ 0.01` would need a time step below the viscous time of the
//! swimmer's added mass.

use meshing::mesh::{dihedral_angles, tet_volume, Marker};
use meshing::TetMesh;
use rayon::prelude::*;

use super::motion::V3;
use super::navier_stokes::{StepAssembly, StepCoefficients};
use crate::fem::assembly::{stokes_pattern, CscMatrix};
use crate::fem::krylov::gmres;
use crate::fem::ordering::{expand_to_free_dofs, node_nested_dissection};
use crate::fem::solver::{FactorPrecision, Ldlt, SolverError};
use crate::fem::stokes::{boundary_flux, restrict, DirichletDofs};
use crate::fem::taylor_hood::TaylorHood;

/// A prescribed motion of the mesh points (see [`super::motion::MeshMotion`]).
pub trait Motion: Sync {
    /// Position at time `t` of the reference point `x`, the swimmer displaced by `x_sw`.
    fn position(&self, x: V3, t: f64, x_sw: f64) -> V3;
    /// Mesh velocity at time `t` of the reference point `x`, the swimmer moving at `u_sw`.
    fn velocity(&self, x: V3, t: f64, u_sw: f64) -> V3;
    /// If the mesh turns about x at this rate (apart from the accordion and, off the channel
    /// axis, the wall map), the factorisation can be turned with it: exactly for a rigid
    /// rotation, as a preconditioner that ignores the wall map's deformation otherwise.
    fn rigid_rotation_rate(&self) -> Option<f64> {
        None
    }
}

impl Motion for super::motion::MeshMotion {
    fn position(&self, x: V3, t: f64, x_sw: f64) -> V3 {
        super::motion::MeshMotion::position(self, x, t, x_sw)
    }
    fn velocity(&self, x: V3, t: f64, u_sw: f64) -> V3 {
        super::motion::MeshMotion::velocity(self, x, t, u_sw)
    }
    fn rigid_rotation_rate(&self) -> Option<f64> {
        matches!(self.kind, super::motion::MotionKind::RigidRotation { .. }).then_some(self.tail_rate)
    }
}

/// Errors of the ALE solver.
#[derive(Debug, thiserror::Error)]
pub enum AleError {
    /// The prescribed motion inverted an element.
    #[error("the mesh motion inverted element {tet} (reference centroid {at:.3?}) at t = {t:.4} (curved Jacobian ratio {ratio:.3e}); use a finer reference mesh or a smaller amplitude")]
    Inverted {
        /// Element.
        tet: usize,
        /// Its reference centroid.
        at: [f64; 3],
        /// Time.
        t: f64,
        /// Smallest Jacobian ratio.
        ratio: f64,
    },
    /// The linear solver failed.
    #[error(transparent)]
    Solver(#[from] SolverError),
    /// Meshing the reference geometry failed.
    #[error("{0}")]
    Mesh(String),
    /// Writing results failed.
    #[error("{0}")]
    Output(String),
    /// A checkpoint cannot be restarted from (another case, altered, unreadable).
    #[error("{0}")]
    Restart(String),
    /// GMRES did not reach the tolerance even with a fresh factorisation.
    #[error("GMRES stalled at relative residual {0:.3e} at t = {1:.4} with a fresh factorisation")]
    Stalled(f64, f64),
}

/// Time integration scheme.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Scheme {
    /// Backward Euler.
    Bdf1,
    /// Second-order backward differentiation (BDF1 on the first step).
    Bdf2,
}

/// Numerical settings of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AleSettings {
    /// Viscosity (non-dimensional `1/Re` for the swimmer).
    pub mu: f64,
    /// Density.
    pub rho: f64,
    /// Time step.
    pub dt: f64,
    /// Scheme.
    pub scheme: Scheme,
    /// Picard iterations per step (1: the linearly implicit extrapolated step).
    pub picard_iterations: usize,
    /// Relative velocity change that ends the Picard iterations.
    pub picard_tolerance: f64,
    /// Relative residual of the GMRES solves.
    pub gmres_tolerance: f64,
    /// Refactorise the preconditioner when a solve takes more iterations than this.
    pub refactor_iterations: usize,
    /// Fix the first pressure DOF (for problems without a traction boundary).
    pub pin_pressure: bool,
    /// How mid-edge nodes follow the motion.
    pub mid_nodes: MidNodes,
}

/// How the mid-edge nodes of the P2 mesh follow the prescribed motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MidNodes {
    /// Every node moves with the motion: `x = x(X, t)` (exact for a rigid motion).
    Exact,
    /// Nodes move with the motion, except in elements that the exact motion brings to
    /// (near-)inversion at one of 16 sampled phases of a revolution (curved Jacobian ratio at
    /// most 0.05, or a non-positive straight volume), decided once for the whole run:
    /// 1. their mid-edge nodes follow the mean displacement of their edge's end vertices,
    ///    `x = X + (d(X_a) + d(X_b)) / 2` (the reference curvature kept) — the thesis' root ramp
    ///    `B (1 - exp(-C s))` rises over `1/C = 0.05`, less than an element there; counted by
    ///    [`AleFlow::linearised_mid_nodes`];
    /// 2. if that is not enough for an element on the body that does not touch the tail, the
    ///    deformation `x(X, t) - X - sw x_sw e_x` of its interior nodes (on no boundary face) is
    ///    halved, up to 12 times: the fragile elements are curved boundary elements at the
    ///    body's rear rim, beside nodes the tail's wave moves by about 0.01. Kept only if it
    ///    leaves fewer inverted elements than step 1 alone (near the tail's root it moves the
    ///    inversion elsewhere). Counted by [`AleFlow::damped_nodes`]. The mesh velocity is the
    ///    exact derivative of the damped motion, and the boundary moves exactly, so the flow
    ///    problem is unchanged.
    Guarded,
}

impl AleSettings {
    /// BDF2, one linearly implicit pass, GMRES to a relative residual of 1e-9 (U, Omega to about
    /// 1e-8), refactorisation after 12 iterations.
    pub fn new(mu: f64, rho: f64, dt: f64) -> Self {
        Self {
            mu,
            rho,
            dt,
            scheme: Scheme::Bdf2,
            picard_iterations: 1,
            picard_tolerance: 1e-8,
            gmres_tolerance: 1e-9,
            refactor_iterations: 12,
            pin_pressure: false,
            mid_nodes: MidNodes::Exact,
        }
    }
}

/// A free swimmer: its boundary markers and inertia.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreeSwimmer {
    /// Body marker (turns at the unknown rate `W` about the x axis through the origin).
    pub body: Marker,
    /// Tail marker (its velocity is the mesh velocity: the prescribed motion).
    pub tail: Marker,
    /// Mass (neutrally buoyant: density times volume).
    pub mass: f64,
    /// The body's moment of inertia about x.
    pub inertia: f64,
}

/// Where a Dirichlet value is asked for.
#[derive(Debug, Clone, Copy)]
pub struct BoundaryPoint {
    /// Marker of the node.
    pub marker: Marker,
    /// Reference position.
    pub reference: V3,
    /// Current position.
    pub position: V3,
    /// Mesh velocity without the swimmer's translation.
    pub mesh_velocity: V3,
    /// Time.
    pub t: f64,
}

/// The particular Dirichlet value at a boundary point (for a swimmer: the tail's motion, the
/// rest of the swimmer and the walls at rest; the unit problems are added by the solver).
pub type BoundaryValue<'a> = &'a (dyn Fn(&BoundaryPoint) -> V3 + Sync);

/// The time-stepping state (what a checkpoint holds).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AleState {
    /// Steps taken.
    pub step: usize,
    /// Time.
    pub t: f64,
    /// DOF values at `t^n` and `t^{n-1}`.
    pub u: [Vec<f64>; 2],
    /// Swimmer displacement at `t^n`, `t^{n-1}`.
    pub x_sw: [f64; 2],
    /// Swimmer speed at `t^n`, `t^{n-1}`.
    pub speed: [f64; 2],
    /// Body rate at `t^n`, `t^{n-1}`.
    pub rate: [f64; 2],
}

/// What one step computed.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct StepReport {
    /// Time.
    pub t: f64,
    /// Swimmer displacement.
    pub x_sw: f64,
    /// Swimmer speed along x.
    pub u: f64,
    /// Body rate about x.
    pub w: f64,
    /// Flux through the outlet (out of the fluid).
    pub outlet_flux: f64,
    /// Force along x of the fluid on the body and on the tail.
    pub force: [f64; 2],
    /// Torque about x of the fluid on the body and on the tail.
    pub torque: [f64; 2],
    /// Smallest dihedral angle of the vertex tetrahedra, degrees.
    pub min_dihedral: f64,
    /// Smallest curved Jacobian ratio.
    pub min_jacobian: f64,
    /// GMRES iterations of the step (all solves).
    pub gmres_iterations: usize,
    /// Picard passes.
    pub picard: usize,
    /// Whether the preconditioner was refactorised in this step.
    pub refactorised: bool,
    /// Wall time of the step, seconds.
    pub seconds: f64,
    /// Of which: moving the mesh and checking it, assembling, solving (factorisation included).
    pub split: [f64; 3],
}

/// The ALE flow solver.
pub struct AleFlow<'a> {
    reference: &'a TetMesh,
    /// The mesh at the current time.
    pub mesh: TetMesh,
    motion: &'a dyn Motion,
    settings: AleSettings,
    boundary: BoundaryValue<'a>,
    swimmer: Option<FreeSwimmer>,
    th: TaylorHood,
    node_marker: Vec<Marker>,
    free: Vec<usize>,
    sym: CscMatrix,
    full: CscMatrix,
    sym_ff: CscMatrix,
    full_ff: CscMatrix,
    take: Vec<usize>,
    order: Option<Vec<usize>>,
    signs: Vec<i8>,
    ldlt: Option<(Ldlt, f64)>,
    refactor_next: bool,
    baseline_iterations: usize,
    rotation_pairs: Vec<(usize, usize)>,
    /// How each node follows the motion.
    rule: NodeRule,
    assembly: StepAssembly,
    /// The time-stepping state.
    pub state: AleState,
    /// Factorisations so far.
    pub factorisations: usize,
}

fn spin_x(w: f64, x: V3) -> V3 {
    [0.0, -w * x[2], w * x[1]]
}

/// Smallest ratio of the curved to the straight Jacobian determinant of element `t`, or -1 if its
/// vertices are inverted: the validity measure of a moved element (valid if positive).
pub fn element_ratio(mesh: &TetMesh, t: usize) -> f64 {
    let x = mesh.tet_points(t);
    if tet_volume([x[0], x[1], x[2], x[3]]) <= 0.0 {
        -1.0
    } else {
        mesh.jacobian_ratios(t)
    }
}

/// Smallest dihedral angle (vertex tetrahedra) and curved Jacobian ratio of `mesh`, and the
/// first element with a non-positive one.
pub fn deformed_quality(mesh: &TetMesh) -> (f64, f64, Option<usize>) {
    (0..mesh.tets.len())
        .into_par_iter()
        .map(|t| {
            let x = mesh.tet_points(t);
            let v = [x[0], x[1], x[2], x[3]];
            let ratio = element_ratio(mesh, t);
            let d = dihedral_angles(v).into_iter().fold(180.0, f64::min);
            (d, ratio, if ratio <= 0.0 { Some(t) } else { None })
        })
        .reduce(|| (180.0, f64::INFINITY, None), |a, b| (a.0.min(b.0), a.1.min(b.1), a.2.or(b.2)))
}

/// How each node follows the prescribed motion (see [`MidNodes`]).
#[derive(Debug, Clone, PartialEq)]
struct NodeRule {
    /// Mid-nodes moved by the mean displacement of these two vertices.
    mean: Vec<Option<(u32, u32)>>,
    /// Factor on each node's deformation (the motion without the accordion): 1 but for interior
    /// nodes of elements the motion would invert.
    damping: Vec<f64>,
    /// Mid-nodes given the mean rule.
    linearised: usize,
    /// Nodes damped.
    damped: usize,
}

impl NodeRule {
    fn exact(n: usize) -> Self {
        Self { mean: vec![None; n], damping: vec![1.0; n], linearised: 0, damped: 0 }
    }

    /// Position of reference node `i` (at `x`) at `t`, the swimmer displaced by `x_sw`.
    fn position(&self, motion: &dyn Motion, x: V3, i: usize, t: f64, x_sw: f64) -> V3 {
        let p = motion.position(x, t, x_sw);
        let f = self.damping[i];
        if f == 1.0 {
            return p;
        }
        // Split off the accordion (the part proportional to x_sw), which is never damped.
        let p0 = motion.position(x, t, 0.0);
        std::array::from_fn(|c| x[c] + f * (p0[c] - x[c]) + (p[c] - p0[c]))
    }

    /// Displacement of reference node `i` (at `x`) at `t`.
    fn displacement(&self, motion: &dyn Motion, x: V3, i: usize, t: f64, x_sw: f64) -> V3 {
        let p = self.position(motion, x, i, t, x_sw);
        std::array::from_fn(|c| p[c] - x[c])
    }

    fn velocity(&self, motion: &dyn Motion, x: V3, i: usize, t: f64, u_sw: f64) -> V3 {
        let v = motion.velocity(x, t, u_sw);
        let f = self.damping[i];
        if f == 1.0 {
            return v;
        }
        let v0 = motion.velocity(x, t, 0.0);
        std::array::from_fn(|c| f * v0[c] + (v[c] - v0[c]))
    }
}

/// Move `mesh` to time `t` by `rule`.
fn place(reference: &TetMesh, mesh: &mut TetMesh, motion: &dyn Motion, rule: &NodeRule, t: f64, x_sw: f64) {
    let r = &reference.points;
    mesh.points.par_iter_mut().enumerate().for_each(|(i, p)| {
        *p = match rule.mean[i] {
            None => rule.position(motion, r[i], i, t, x_sw),
            Some((a, b)) => {
                let (a, b) = (a as usize, b as usize);
                let (da, db) =
                    (rule.displacement(motion, r[a], a, t, x_sw), rule.displacement(motion, r[b], b, t, x_sw));
                std::array::from_fn(|c| r[i][c] + 0.5 * (da[c] + db[c]))
            }
        };
    });
    mesh.update_curved();
}

/// The mesh velocity of every node, consistent with [`place`].
fn node_velocities(reference: &TetMesh, motion: &dyn Motion, rule: &NodeRule, t: f64, u_sw: f64) -> Vec<V3> {
    let r = &reference.points;
    (0..r.len())
        .into_par_iter()
        .map(|i| match rule.mean[i] {
            None => rule.velocity(motion, r[i], i, t, u_sw),
            Some((a, b)) => {
                let (a, b) = (a as usize, b as usize);
                let (va, vb) = (rule.velocity(motion, r[a], a, t, u_sw), rule.velocity(motion, r[b], b, t, u_sw));
                std::array::from_fn(|c| 0.5 * (va[c] + vb[c]))
            }
        })
        .collect()
}

/// Phases per revolution at which [`guarded_rule`] checks the moved mesh.
const GUARD_PHASES: usize = 16;

/// The [`MidNodes::Guarded`] rule. Elements that the motion curves into (near-)inversion at one of
/// [`GUARD_PHASES`] phases first get the mean rule for their mid-nodes; an element still bad with
/// all its mid-nodes on that rule, a node on the body and none on the tail has the deformation of
/// its interior nodes halved (repeatedly, up to 12 times), where that leaves fewer inverted
/// elements than the mid-node rule alone. Boundary nodes always move exactly.
fn guarded_rule(reference: &TetMesh, motion: &dyn Motion) -> NodeRule {
    // Damping can also make things worse (moving the deformation elsewhere): keep it only where
    // it leaves fewer inverted elements than the mid-node rule alone.
    let damped = guarded_rule_with(reference, motion, true);
    if damped.damped == 0 {
        // Nothing was damped: the two rules took the same steps.
        return damped;
    }
    let plain = guarded_rule_with(reference, motion, false);
    if inverted_over_revolution(reference, motion, &damped) < inverted_over_revolution(reference, motion, &plain) {
        damped
    } else {
        plain
    }
}

/// Most elements inverted (curved Jacobian ratio or straight volume not positive) at one of the
/// [`GUARD_PHASES`] phases.
fn inverted_over_revolution(reference: &TetMesh, motion: &dyn Motion, rule: &NodeRule) -> usize {
    let mut mesh = reference.clone();
    (0..GUARD_PHASES)
        .map(|k| {
            place(reference, &mut mesh, motion, rule, k as f64 / GUARD_PHASES as f64, 0.0);
            (0..mesh.tets.len()).into_par_iter().filter(|&t| element_ratio(&mesh, t) <= 0.0).count()
        })
        .max()
        .unwrap_or(0)
}

fn guarded_rule_with(reference: &TetMesh, motion: &dyn Motion, allow_damping: bool) -> NodeRule {
    let n = reference.points.len();
    let mut ends = vec![None; n];
    for t in &reference.tets {
        for (k, &(a, b)) in meshing::p2::TET_EDGES.iter().enumerate() {
            ends[t[4 + k] as usize] = Some((t[a], t[b]));
        }
    }
    let (mut on_boundary, mut on_tail, mut on_body) = (vec![false; n], vec![false; n], vec![false; n]);
    for f in &reference.faces {
        for v in reference.face_global_nodes(f) {
            on_boundary[v as usize] = true;
            on_tail[v as usize] |= f.marker == meshing::mesh::markers::TAIL;
            on_body[v as usize] |= f.marker == meshing::mesh::markers::BODY;
        }
    }
    let mut rule = NodeRule::exact(n);
    let mut mesh = reference.clone();
    for _ in 0..12 {
        let mut changed = false;
        for k in 0..GUARD_PHASES {
            place(reference, &mut mesh, motion, &rule, k as f64 / GUARD_PHASES as f64, 0.0);
            let bad: Vec<usize> =
                (0..mesh.tets.len()).into_par_iter().filter(|&t| element_ratio(&mesh, t) <= 0.05).collect();
            for t in bad {
                let nodes = &reference.tets[t];
                if nodes[4..].iter().any(|&m| rule.mean[m as usize].is_none()) {
                    for &m in &nodes[4..] {
                        if rule.mean[m as usize].is_none() {
                            rule.mean[m as usize] = ends[m as usize];
                            rule.linearised += 1;
                        }
                    }
                    changed = true;
                } else if allow_damping
                    && nodes.iter().any(|&m| on_body[m as usize])
                    && !nodes.iter().any(|&m| on_tail[m as usize])
                {
                    // The fragile elements are the curved ones on the body's rim. Next to the
                    // tail, which moves exactly, damping the neighbours only shears an element
                    // more (and the next ones with it: tried, it cascaded through thousands).
                    for &m in nodes.iter().filter(|&&m| !on_boundary[m as usize]) {
                        if rule.damping[m as usize] == 1.0 {
                            rule.damped += 1;
                        }
                        rule.damping[m as usize] *= 0.5;
                        changed = true;
                    }
                }
            }
        }
        if !changed {
            break;
        }
    }
    rule
}

/// The meshes the solver moves through: `reference` moved by `motion` to each of `times` (swimmer
/// not displaced), with the node rule of `mid_nodes` decided once as in [`AleFlow::new`]; and the
/// numbers of mid-nodes that rule linearised and of nodes it damped.
pub fn moved_meshes(
    reference: &TetMesh,
    motion: &dyn Motion,
    mid_nodes: MidNodes,
    times: &[f64],
) -> (Vec<TetMesh>, usize, usize) {
    let rule = match mid_nodes {
        MidNodes::Exact => NodeRule::exact(reference.points.len()),
        MidNodes::Guarded => guarded_rule(reference, motion),
    };
    let meshes = times
        .iter()
        .map(|&t| {
            let mut m = reference.clone();
            place(reference, &mut m, motion, &rule, t, 0.0);
            m
        })
        .collect();
    (meshes, rule.linearised, rule.damped)
}

impl<'a> AleFlow<'a> {
    /// Set up the solver on the reference mesh `reference` (its points are the reference
    /// positions `X`), with velocity prescribed on `dirichlet` markers, starting from rest at
    /// `t = 0` (the mesh at `x(X, 0)`).
    pub fn new(
        reference: &'a TetMesh,
        motion: &'a dyn Motion,
        dirichlet: &[Marker],
        boundary: BoundaryValue<'a>,
        swimmer: Option<FreeSwimmer>,
        settings: AleSettings,
    ) -> Result<Self, AleError> {
        let th = TaylorHood::new(reference);
        let DirichletDofs { node_marker, free_index, free } =
            DirichletDofs::new(reference, dirichlet, settings.pin_pressure);
        let sym = stokes_pattern(reference, &th);
        let full = sym.clone();
        let (sym_ff, take) = restrict(&sym, &free, &free_index);
        let full_ff = sym_ff.clone();
        let signs: Vec<i8> = free.iter().map(|&i| if i < th.velocity_len() { 1 } else { -1 }).collect();
        let order = node_nested_dissection(reference).map(|nodes| expand_to_free_dofs(&nodes, &th, &free_index));
        let rotation_pairs = (0..th.nodes as u32)
            .filter(|&n| free_index[th.u(n, 1)] != usize::MAX)
            .map(|n| (free_index[th.u(n, 1)], free_index[th.u(n, 2)]))
            .collect();
        let rule = match settings.mid_nodes {
            MidNodes::Exact => NodeRule::exact(reference.points.len()),
            MidNodes::Guarded => guarded_rule(reference, motion),
        };
        let mut mesh = reference.clone();
        place(reference, &mut mesh, motion, &rule, 0.0, 0.0);
        Ok(Self {
            reference,
            mesh,
            motion,
            settings,
            boundary,
            swimmer,
            th,
            node_marker,
            sym,
            full,
            sym_ff,
            full_ff,
            take,
            order,
            signs,
            ldlt: None,
            refactor_next: true,
            baseline_iterations: 0,
            rotation_pairs,
            rule,
            free,
            assembly: StepAssembly::default(),
            state: AleState {
                step: 0,
                t: 0.0,
                u: [vec![0.0; th.len()], vec![0.0; th.len()]],
                x_sw: [0.0; 2],
                speed: [0.0; 2],
                rate: [0.0; 2],
            },
            factorisations: 0,
        })
    }

    /// Restart from a saved state (the mesh is moved to its time).
    pub fn restore(&mut self, state: AleState) {
        place(self.reference, &mut self.mesh, self.motion, &self.rule, state.t, state.x_sw[0]);
        self.state = state;
        self.refactor_next = true;
    }

    /// The DOF layout.
    /// The viscosity `mu*` of the solve (in units of `rho f D^2`).
    pub fn viscosity(&self) -> f64 {
        self.settings.mu
    }

    pub fn dofs(&self) -> TaylorHood {
        self.th
    }

    /// Number of free DOFs per solve.
    pub fn free_dofs(&self) -> usize {
        self.free.len()
    }

    /// Mid-nodes that follow the mean displacement of their edge (see [`MidNodes::Guarded`]).
    pub fn linearised_mid_nodes(&self) -> usize {
        self.rule.linearised
    }

    /// Interior nodes whose deformation is damped (see [`MidNodes::Guarded`]).
    pub fn damped_nodes(&self) -> usize {
        self.rule.damped
    }

    fn precondition(&self, v: &mut [f64]) {
        let (ldlt, angle) = self.ldlt.as_ref().expect("factorised before solving");
        let rot = self.motion.rigid_rotation_rate().map(|w| w * self.state_time_of_solve() - angle);
        let turn = |v: &mut [f64], a: f64| {
            let (s, c) = a.sin_cos();
            for &(y, z) in &self.rotation_pairs {
                let (vy, vz) = (v[y], v[z]);
                v[y] = c * vy - s * vz;
                v[z] = s * vy + c * vz;
            }
        };
        if let Some(a) = rot {
            turn(v, -a);
        }
        ldlt.apply_inverse(v);
        if let Some(a) = rot {
            turn(v, a);
        }
    }

    /// Time of the step being solved (the mesh's time).
    fn state_time_of_solve(&self) -> f64 {
        self.state.t + self.settings.dt
    }

    fn refactorise(&mut self) -> Result<(), AleError> {
        let t = self.state_time_of_solve();
        let angle = self.motion.rigid_rotation_rate().map_or(0.0, |w| w * t);
        match &mut self.ldlt {
            Some((l, a)) => {
                l.refactor(&self.sym_ff)?;
                *a = angle;
            }
            // Double precision: the step's GMRES takes the factor as its preconditioner and was
            // measured with it (5-6 iterations); single precision is not measured here.
            None => {
                let ldlt = Ldlt::new(&self.sym_ff, self.signs.clone(), self.order.clone(), FactorPrecision::Double)?;
                self.ldlt = Some((ldlt, angle))
            }
        }
        self.factorisations += 1;
        self.refactor_next = false;
        Ok(())
    }

    /// Solve `K_FF x = b` from the guess `x`; returns the iterations.
    fn solve_free(&mut self, b: &[f64], x: &mut [f64], refactorised: &mut bool) -> Result<usize, AleError> {
        let tol = self.settings.gmres_tolerance;
        let mut total = 0;
        for attempt in 0..2 {
            let budget = self.iteration_budget(*refactorised);
            let out = gmres(|v, y| self.full_ff.mul(v, y), |v| self.precondition(v), b, x, tol, budget, 50);
            total += out.iterations;
            if out.residual <= tol {
                self.after_solve(out.iterations, *refactorised);
                return Ok(total);
            }
            if attempt == 0 && !*refactorised {
                self.refactorise()?;
                *refactorised = true;
            } else {
                return Err(AleError::Stalled(out.residual, self.state_time_of_solve()));
            }
        }
        unreachable!("two attempts return")
    }

    /// Advance one time step.
    pub fn step(&mut self) -> Result<StepReport, AleError> {
        let clock = std::time::Instant::now();
        let dt = self.settings.dt;
        let first = self.state.step == 0 || self.settings.scheme == Scheme::Bdf1;
        let (a0, a1, a2) = if first { (1.0, -1.0, 0.0) } else { (1.5, -2.0, 0.5) };
        let t1 = self.state.t + dt;
        let st = &self.state;
        let extrapolate = |now: f64, before: f64| if first { now } else { 2.0 * now - before };
        let u_pred = extrapolate(st.speed[0], st.speed[1]);
        let bdf_position = |x: &[f64; 2], v: f64| -> f64 { (-(a1 * x[0] + a2 * x[1]) + dt * v) / a0 };
        let x_pred = bdf_position(&st.x_sw, u_pred);
        let motion = self.motion;
        place(self.reference, &mut self.mesh, motion, &self.rule, t1, x_pred);
        let (min_dihedral, min_jacobian, inverted) = deformed_quality(&self.mesh);
        let t_move = clock.elapsed().as_secs_f64();
        let mut t_assemble = 0.0;
        if let Some(tet) = inverted {
            let v = self.reference.tet_points(tet);
            let at = std::array::from_fn(|i| 0.25 * (v[0][i] + v[1][i] + v[2][i] + v[3][i]));
            return Err(AleError::Inverted { tet, at, t: t1, ratio: min_jacobian });
        }
        let th = self.th;
        let n_nodes = th.nodes;
        let reference = self.reference;
        // Nodal mesh velocity (predicted swimmer speed) and without the translation.
        let vm = node_velocities(reference, motion, &self.rule, t1, u_pred);
        let vm0 = node_velocities(reference, motion, &self.rule, t1, 0.0);
        let (u_now, u_before) = (&self.state.u[0], &self.state.u[1]);
        let history: Vec<f64> = (0..3 * n_nodes).map(|i| (a1 * u_now[i] + a2 * u_before[i]) / dt).collect();
        let mut w: Vec<f64> = (0..3 * n_nodes).map(|i| extrapolate(u_now[i], u_before[i])).collect();

        // Dirichlet data: the particular one (tail motion, walls), and for a swimmer the unit
        // translation of body and tail and the unit rotation of the body.
        let mut g0 = vec![0.0; th.len()];
        let mut g_u = vec![0.0; th.len()];
        let mut g_w = vec![0.0; th.len()];
        for (n, &m) in self.node_marker.iter().enumerate() {
            if m == 0 {
                continue;
            }
            let x = self.mesh.points[n];
            let bp =
                BoundaryPoint { marker: m, reference: reference.points[n], position: x, mesh_velocity: vm0[n], t: t1 };
            g0[3 * n..3 * n + 3].copy_from_slice(&(self.boundary)(&bp));
            if let Some(s) = &self.swimmer {
                if m == s.body || m == s.tail {
                    g_u[3 * n] = 1.0;
                }
                if m == s.body {
                    g_w[3 * n..3 * n + 3].copy_from_slice(&spin_x(1.0, x));
                }
            }
        }
        let k = StepCoefficients { mu: self.settings.mu, rho: self.settings.rho, mass: self.settings.rho * a0 / dt };
        let mut load = vec![0.0; th.len()];
        let mut total_iterations = 0;
        let mut refactorised = false;
        let mut picard = 0;
        let (mut su, mut sw) = (u_pred, extrapolate(self.state.rate[0], self.state.rate[1]));
        let mut u_new;
        loop {
            picard += 1;
            let advect: Vec<f64> = (0..3 * n_nodes).map(|i| w[i] - vm[i / 3][i % 3]).collect();
            let ta = std::time::Instant::now();
            self.assembly.assemble(&self.mesh, &th, k, &advect, &history, &mut self.sym, &mut self.full, &mut load);
            t_assemble += ta.elapsed().as_secs_f64();
            for ((s, f), &p) in self.sym_ff.values.iter_mut().zip(self.full_ff.values.iter_mut()).zip(&self.take) {
                *s = self.sym.values[p];
                *f = self.full.values[p];
            }
            if self.refactor_next && !refactorised {
                self.refactorise()?;
                refactorised = true;
            }
            let mut kg0 = vec![0.0; th.len()];
            self.full.mul(&g0, &mut kg0);
            let rhs: Vec<f64> = self.free.iter().map(|&i| load[i] - kg0[i]).collect();
            let mut x: Vec<f64> = self.free.iter().map(|&i| w.get(i).copied().unwrap_or(self.state.u[0][i])).collect();
            if self.swimmer.is_some() {
                let (its, uu, ww) = self.solve_swimmer(
                    &rhs,
                    &mut x,
                    [&g0, &g_u, &g_w],
                    &kg0,
                    &load,
                    [a0, a1, a2],
                    [su, sw],
                    &mut refactorised,
                )?;
                total_iterations += its;
                (su, sw) = (uu, ww);
            } else {
                total_iterations += self.solve_free(&rhs, &mut x, &mut refactorised)?;
            }
            u_new = g0.clone();
            for (kf, &i) in self.free.iter().enumerate() {
                u_new[i] = x[kf];
            }
            for i in 0..th.len() {
                u_new[i] += su * g_u[i] + sw * g_w[i];
            }
            let change = (0..3 * n_nodes).map(|i| (u_new[i] - w[i]).powi(2)).sum::<f64>().sqrt()
                / (0..3 * n_nodes).map(|i| u_new[i].powi(2)).sum::<f64>().sqrt().max(1e-300);
            w.copy_from_slice(&u_new[..3 * n_nodes]);
            if picard >= self.settings.picard_iterations || change < self.settings.picard_tolerance {
                break;
            }
        }
        // Reactions of the final state: the force of the fluid is minus the residual.
        let mut residual = vec![0.0; th.len()];
        self.full.mul(&u_new, &mut residual);
        let mut force = [0.0; 2];
        let mut torque = [0.0; 2];
        if let Some(s) = &self.swimmer {
            for (n, &m) in self.node_marker.iter().enumerate() {
                let slot = if m == s.body {
                    0
                } else if m == s.tail {
                    1
                } else {
                    continue;
                };
                let x = self.mesh.points[n];
                let r: V3 = std::array::from_fn(|c| load[3 * n + c] - residual[3 * n + c]);
                force[slot] += r[0];
                torque[slot] += x[1] * r[2] - x[2] * r[1];
            }
        }
        let x_new = bdf_position(&self.state.x_sw, su);
        let st = &mut self.state;
        st.u.swap(0, 1);
        st.u[0] = u_new;
        st.x_sw = [x_new, st.x_sw[0]];
        st.speed = [su, st.speed[0]];
        st.rate = [sw, st.rate[0]];
        st.step += 1;
        st.t = t1;
        let outlet_flux = boundary_flux(&self.mesh, &st.u[0], meshing::mesh::markers::OUTLET);
        Ok(StepReport {
            t: t1,
            x_sw: x_new,
            u: su,
            w: sw,
            outlet_flux,
            force,
            torque,
            min_dihedral,
            min_jacobian,
            gmres_iterations: total_iterations,
            picard,
            refactorised,
            seconds: clock.elapsed().as_secs_f64(),
            split: [t_move, t_assemble, clock.elapsed().as_secs_f64() - t_move - t_assemble],
        })
    }

    /// The bordered system of a swimmer step: the free velocity and pressure `x` and the
    /// swimmer's `U`, `W` together,
    ///
    /// ```text
    /// [ K_FF   k_U    k_W  ] [x]   [b_F]
    /// [ c_F^T  D_UU   D_UW ] [U] = [b_U]      c_F^T x = sum over swimmer nodes of (K x)_x,
    /// [ c_T^T  D_WU   D_WW ] [W]   [b_W]      D_UU = m a_0/dt + s_F^T K g_U, ...
    /// ```
    ///
    /// (the last two rows are Newton's law with the force of the fluid `-sum (K u - f)` on the
    /// swimmer), solved by one GMRES with the block preconditioner: the LDL^T for `K_FF` and the
    /// 2 x 2 Schur complement `D - C P^{-1} B` formed with it.
    #[allow(clippy::too_many_arguments)]
    fn solve_swimmer(
        &mut self,
        rhs: &[f64],
        x: &mut Vec<f64>,
        g: [&[f64]; 3],
        kg0: &[f64],
        load: &[f64],
        a: [f64; 3],
        guess: [f64; 2],
        refactorised: &mut bool,
    ) -> Result<(usize, f64, f64), AleError> {
        let s = self.swimmer.expect("a swimmer");
        let th = self.th;
        let dt = self.settings.dt;
        // Functionals of a full residual vector: the x-force and the x-torque on the swimmer.
        let mut fx = vec![0.0; th.len()];
        let mut tx = vec![0.0; th.len()];
        for (n, &m) in self.node_marker.iter().enumerate() {
            if m == s.body || m == s.tail {
                let p = self.mesh.points[n];
                fx[3 * n] = 1.0;
                tx[3 * n + 1] = -p[2];
                tx[3 * n + 2] = p[1];
            }
        }
        let dotv = |u: &[f64], v: &[f64]| u.iter().zip(v).map(|(a, b)| a * b).sum::<f64>();
        let mut kgu = vec![0.0; th.len()];
        let mut kgw = vec![0.0; th.len()];
        self.full.mul(g[1], &mut kgu);
        self.full.mul(g[2], &mut kgw);
        let mut ktf = vec![0.0; th.len()];
        let mut ktt = vec![0.0; th.len()];
        self.full.mul_transpose(&fx, &mut ktf);
        self.full.mul_transpose(&tx, &mut ktt);
        let restrict = |v: &[f64]| -> Vec<f64> { self.free.iter().map(|&i| v[i]).collect() };
        let (bu, bw, cf, ct) = (restrict(&kgu), restrict(&kgw), restrict(&ktf), restrict(&ktt));
        let (mass, inertia) = (s.mass * a[0] / dt, s.inertia * a[0] / dt);
        let d = [[mass + dotv(&fx, &kgu), dotv(&fx, &kgw)], [dotv(&tx, &kgu), inertia + dotv(&tx, &kgw)]];
        let st = &self.state;
        let r0: Vec<f64> = kg0.iter().zip(load).map(|(k, f)| k - f).collect();
        let b_u = -dotv(&fx, &r0) - s.mass * (a[1] * st.speed[0] + a[2] * st.speed[1]) / dt;
        let b_w = -dotv(&tx, &r0) - s.inertia * (a[1] * st.rate[0] + a[2] * st.rate[1]) / dt;
        let nf = self.free.len();
        let mut b = rhs.to_vec();
        b.extend([b_u, b_w]);
        let mut z = std::mem::take(x);
        z.extend(guess);
        let tol = self.settings.gmres_tolerance;
        let mut total = 0;
        for attempt in 0..2 {
            // Schur complement with the current factorisation.
            let mut pbu = bu.clone();
            let mut pbw = bw.clone();
            self.precondition(&mut pbu);
            self.precondition(&mut pbw);
            let schur = [
                [d[0][0] - dotv(&cf, &pbu), d[0][1] - dotv(&cf, &pbw)],
                [d[1][0] - dotv(&ct, &pbu), d[1][1] - dotv(&ct, &pbw)],
            ];
            let det = schur[0][0] * schur[1][1] - schur[0][1] * schur[1][0];
            let apply = |v: &[f64], y: &mut [f64]| {
                let (xv, u, w) = (&v[..nf], v[nf], v[nf + 1]);
                self.full_ff.mul(xv, &mut y[..nf]);
                for i in 0..nf {
                    y[i] += u * bu[i] + w * bw[i];
                }
                y[nf] = dotv(&cf, xv) + d[0][0] * u + d[0][1] * w;
                y[nf + 1] = dotv(&ct, xv) + d[1][0] * u + d[1][1] * w;
            };
            let precondition = |v: &mut [f64]| {
                let (ru, rw) = (v[nf], v[nf + 1]);
                self.precondition(&mut v[..nf]);
                let (eu, ew) = (ru - dotv(&cf, &v[..nf]), rw - dotv(&ct, &v[..nf]));
                let zu = (schur[1][1] * eu - schur[0][1] * ew) / det;
                let zw = (schur[0][0] * ew - schur[1][0] * eu) / det;
                for i in 0..nf {
                    v[i] -= pbu[i] * zu + pbw[i] * zw;
                }
                v[nf] = zu;
                v[nf + 1] = zw;
            };
            let budget = self.iteration_budget(*refactorised);
            let out = gmres(apply, precondition, &b, &mut z, tol, budget, 50);
            total += out.iterations;
            if out.residual <= tol {
                self.after_solve(out.iterations, *refactorised);
                let (u, w) = (z[nf], z[nf + 1]);
                z.truncate(nf);
                *x = z;
                return Ok((total, u, w));
            }
            if attempt == 0 && !*refactorised {
                self.refactorise()?;
                *refactorised = true;
            } else {
                return Err(AleError::Stalled(out.residual, self.state_time_of_solve()));
            }
        }
        unreachable!("two attempts return")
    }

    /// GMRES iterations allowed: with a stale factorisation a few times what a fresh one needed
    /// (beyond that refactorising is cheaper than iterating on), with a fresh one 300.
    fn iteration_budget(&self, fresh: bool) -> usize {
        if fresh || self.baseline_iterations == 0 {
            300
        } else {
            (3 * self.baseline_iterations).max(40)
        }
    }

    /// Refactorisation policy: a fresh factorisation's iteration count is the baseline; refactor
    /// before the next step once a solve needs more than twice that (and more than the
    /// configured floor).
    fn after_solve(&mut self, iterations: usize, fresh: bool) {
        if fresh {
            self.baseline_iterations = iterations;
        }
        if iterations > self.settings.refactor_iterations.max(2 * self.baseline_iterations) {
            self.refactor_next = true;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A motion with a deformation and an accordion part: `x(X, t) = X + sin(2 pi t) a(X) + x_sw e_x`.
    struct Wobble;
    impl Motion for Wobble {
        fn position(&self, x: V3, t: f64, x_sw: f64) -> V3 {
            let s = (2.0 * std::f64::consts::PI * t).sin();
            [x[0] + x_sw, x[1] + s * 0.1 * x[0], x[2] + s * 0.05 * x[1] * x[1]]
        }
        fn velocity(&self, x: V3, t: f64, u_sw: f64) -> V3 {
            let c = 2.0 * std::f64::consts::PI * (2.0 * std::f64::consts::PI * t).cos();
            [u_sw, c * 0.1 * x[0], c * 0.05 * x[1] * x[1]]
        }
    }

    #[test]
    fn damped_node_velocity_is_the_derivative_of_its_position_and_the_accordion_is_not_damped() {
        let mut rule = NodeRule::exact(2);
        rule.damping[1] = 0.25;
        let x = [0.7, -0.3, 0.4];
        let (t, h, x_sw, u_sw) = (0.13, 1e-6, 0.02, 0.5);
        for i in 0..2 {
            let d1 = rule.displacement(&Wobble, x, i, t + h, x_sw + u_sw * h);
            let d0 = rule.displacement(&Wobble, x, i, t - h, x_sw - u_sw * h);
            let v = rule.velocity(&Wobble, x, i, t, u_sw);
            for c in 0..3 {
                assert!(((d1[c] - d0[c]) / (2.0 * h) - v[c]).abs() < 1e-7, "node {i} component {c}");
            }
        }
        // The damped node moves a quarter of the deformation and all of the accordion.
        let exact = rule.displacement(&Wobble, x, 0, t, x_sw);
        let damped = rule.displacement(&Wobble, x, 1, t, x_sw);
        assert_eq!(damped[0], exact[0]);
        for c in 1..3 {
            assert!((damped[c] - 0.25 * exact[c]).abs() < 1e-15);
        }
    }
}
