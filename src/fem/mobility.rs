//! Rigid-body resistance and mobility of a swimmer from unit Stokes problems.
//!
//! A rigid motion `V = [U; W]` of the whole swimmer (body and tail) about the reference point
//! `o` has the boundary velocity `U + W x (x - o)`. By linearity the force and torque (about `o`)
//! of the fluid on the swimmer are `[F; T] = -R V - c omega` with the 6x6 **grand resistance
//! matrix** `R`, whose column `j` is minus the load of the unit motion `e_j`, and the tail's
//! **coupling column** `c`: minus the load of the tail turning at unit rate about the swimmer axis
//! (relative to the body, which is held still). One factorisation serves every column: each is
//! one more right-hand side ([`Stokes::solve_many`]). The discrete `R` is symmetric (Lorentz
//! reciprocity holds exactly for the Galerkin system, `R_ij = u_i^T K u_j`) and positive definite,
//! up to the solver tolerance.
//!
//! **The thesis' two degrees of freedom** ([`Resistance::axial_swimming`]): the swimmer moves
//! along its axis at `U` and its body turns about it at `W_b`, while the tail turns at the
//! prescribed lab-frame rate `w_t`; force along and torque about the axis vanish. With the rigid
//! helix the tail is the whole-swimmer rotation at `W_b` plus the relative rotation at
//! `w_t - W_b`, so the body-alone rotation is column 3 minus the coupling; with the thesis'
//! travelling wave the tail's motion is not a rotation, and the body alone takes its own unit
//! problem.
//!
//! **Free motion** on any subset `S` of the six DOFs ([`free_motion`]): `R_SS V_S = -c_S omega`.
//!
//! **The swimmer free in all six DOFs** ([`Resistance::six_dof_swimming`]): the whole swimmer
//! moves rigidly at `V = [U; W]` and the tail turns on top of it at `w_rel` about the swimmer's
//! axis; force and torque vanish, `R V + c w_rel = 0`. With the tail's rate `w_t` prescribed in
//! the lab frame, `w_rel = w_t - W_x`, so `(R - c e_4^T) V = -c w_t`; with the rate prescribed
//! relative to the body (the motor's), `R V = -c w_t`. Restricted to `U_x` and `W_x` this is
//! the thesis' two-DOF balance.

use meshing::mesh::{markers, Marker};
use nalgebra::{DMatrix, DVector, Matrix6, Vector6};

use super::solver::SolverError;
use super::stokes::{Loads, Stokes, StokesSolution, V3};

/// The velocity of rigid motion `v = [U; W]` at `x` about `o`.
pub fn rigid_velocity(v: &[f64; 6], o: V3, x: V3) -> V3 {
    let r = [x[0] - o[0], x[1] - o[1], x[2] - o[2]];
    [v[0] + v[4] * r[2] - v[5] * r[1], v[1] + v[5] * r[0] - v[3] * r[2], v[2] + v[3] * r[1] - v[4] * r[0]]
}

/// A rigid body: the markers that move together, and the reference point of its rotation and
/// torque.
#[derive(Debug, Clone, PartialEq)]
pub struct RigidBody {
    /// Markers of its boundary (each must be a Dirichlet marker of the [`Stokes`] problem).
    pub markers: Vec<Marker>,
    /// Reference point.
    pub origin: V3,
}

/// Solve with `body` in rigid motion `v` and every other Dirichlet boundary at rest.
pub fn solve_rigid(stokes: &Stokes, body: &RigidBody, v: [f64; 6]) -> Result<StokesSolution, SolverError> {
    let o = body.origin;
    let markers = body.markers.clone();
    let dirichlet = move |m: Marker, x: V3| if markers.contains(&m) { rigid_velocity(&v, o, x) } else { [0.0; 3] };
    stokes.solve(&Loads { dirichlet: &dirichlet, traction: &[], body_force: None })
}

/// Force and torque (about `origin`) of the fluid on the boundary of the markers `ms`, from the
/// reactions.
pub fn load_on(stokes: &Stokes, sol: &StokesSolution, ms: &[Marker], origin: V3) -> [f64; 6] {
    let mut out = [0.0; 6];
    for &m in ms {
        let (f, t) = stokes.reaction(sol, m, origin);
        for i in 0..3 {
            out[i] += f[i];
            out[3 + i] += t[i];
        }
    }
    out
}

/// Force and torque (about the body's origin) of the fluid on the body, from the reactions.
pub fn body_load(stokes: &Stokes, body: &RigidBody, sol: &StokesSolution) -> [f64; 6] {
    load_on(stokes, sol, &body.markers, body.origin)
}

/// The 6x6 resistance matrix `R` of `body` (`[F; T] = -R V`), by six unit solves.
pub fn resistance(stokes: &Stokes, body: &RigidBody) -> Result<Matrix6<f64>, SolverError> {
    let mut r = Matrix6::zeros();
    for j in 0..6 {
        let mut v = [0.0; 6];
        v[j] = 1.0;
        let sol = solve_rigid(stokes, body, v)?;
        let load = body_load(stokes, body, &sol);
        for i in 0..6 {
            r[(i, j)] = -load[i];
        }
    }
    Ok(r)
}

/// Free motion on the DOFs `free` (indices into `[U; W]`, the others held at zero) of a body whose
/// active boundary motion exerts `active` (force and torque with the body held still):
/// `R_SS V_S = active_S`. `None` if `R_SS` is singular.
pub fn free_motion(r: &Matrix6<f64>, active: &[f64; 6], free: &[usize]) -> Option<[f64; 6]> {
    let n = free.len();
    let a = DMatrix::from_fn(n, n, |i, j| r[(free[i], free[j])]);
    let b = DVector::from_fn(n, |i, _| active[free[i]]);
    let x = a.lu().solve(&b)?;
    let mut v = [0.0; 6];
    for (k, &i) in free.iter().enumerate() {
        v[i] = x[k];
    }
    Some(v)
}

/// The swimmer of resistance `r` and tail coupling column `c` (`[F; T] = -R V - c w` of the
/// fluid) free on the DOFs `free`, the others held at zero, under the external load `external`
/// (gravity, a wall's reaction) with the tail at `tail_rate`: the loads on the free DOFs balance,
///
/// ```text
/// (R V)_S = (-w c + F_ext)_S,
/// ```
///
/// where, for a lab-frame `tail_rate` (`relative` false), the tail's rate relative to the body
/// is `w - W_x`, so that its coupling moves into the `W_x` column: `R[:, 3] -> R[:, 3] - c`.
/// `None` if the system is singular or the result not finite.
pub fn loaded_swimming(
    r: &Matrix6<f64>,
    c: &Vector6<f64>,
    tail_rate: f64,
    relative: bool,
    external: &[f64; 6],
    free: &[usize],
) -> Option<[f64; 6]> {
    let mut r = *r;
    if !relative {
        let shifted = r.column(3) - c;
        r.set_column(3, &shifted);
    }
    let active: [f64; 6] = std::array::from_fn(|i| -tail_rate * c[i] + external[i]);
    free_motion(&r, &active, free).filter(|v| v.iter().all(|x| x.is_finite()))
}

/// How the tail's surface moves at unit rate.
#[derive(Debug, Clone, Copy)]
pub enum TailMotion<'a> {
    /// Rigid rotation about the swimmer axis x: `v = e_x x x`.
    RigidRotation,
    /// The thesis' travelling wave: each y-z section of the tail translates on a circle with its
    /// centre-line point, `v = e_x x (0, c_y(-x), c_z(-x))` (no spin about the centre line).
    TravellingWave(&'a meshing::Helix),
}

impl TailMotion<'_> {
    /// The velocity of the tail's point `x` at unit rate.
    pub fn velocity(&self, x: V3) -> V3 {
        let spin = |p: V3| [0.0, -p[2], p[1]];
        match self {
            TailMotion::RigidRotation => spin(x),
            TailMotion::TravellingWave(h) => {
                let c = h.point(-x[0].clamp(-h.length(), 0.0));
                spin([x[0], c[1], c[2]])
            }
        }
    }
}

/// A unit problem's loads on the body and on the tail (force and torque about the origin).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PartLoads {
    /// On the body.
    pub body: [f64; 6],
    /// On the tail.
    pub tail: [f64; 6],
}

impl PartLoads {
    /// On both.
    pub fn total(&self) -> [f64; 6] {
        std::array::from_fn(|i| self.body[i] + self.tail[i])
    }
    fn minus(&self, o: &PartLoads) -> PartLoads {
        PartLoads {
            body: std::array::from_fn(|i| self.body[i] - o.body[i]),
            tail: std::array::from_fn(|i| self.tail[i] - o.tail[i]),
        }
    }
}

/// The unit problems of a swimmer (body [`markers::BODY`], tail [`markers::TAIL`]) solved so
/// far, and what follows from them.
#[derive(Debug, Clone)]
pub struct Resistance {
    /// Reference point of the rotations and torques.
    pub origin: V3,
    /// Loads of the whole swimmer's unit rigid motions, by column (`None`: not solved).
    pub rigid: [Option<PartLoads>; 6],
    /// Loads of the tail turning at unit rate about x with the body still (the coupling).
    pub coupling: PartLoads,
    /// Loads of the body alone turning about x at unit rate (the tail still), when the tail's
    /// motion is not a rotation.
    pub body_rotation: Option<PartLoads>,
    /// The solutions of the unit problems, in the order: rigid columns solved, coupling, body
    /// rotation.
    pub solutions: Vec<StokesSolution>,
}

/// The thesis' 2-DOF swimming state (non-dimensional, `mu* = 1`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxialSwimming {
    /// Forward speed.
    pub u: f64,
    /// Body rate about x (lab frame, the sign of the tail's rate opposite).
    pub body_rate: f64,
    /// The loads of the unit problems: translation, body rotation (the body alone with the tail
    /// at the lab rate; the whole swimmer with the relative rate), tail rotation (x force and
    /// torque on body and tail).
    pub unit: [PartLoads; 3],
    /// The tail's rate was relative to the body ([`Resistance::axial_swimming_relative`]).
    pub relative: bool,
}

impl Resistance {
    /// Solve the unit problems for the rigid columns `columns` (0-2 translations, 3-5 rotations
    /// about `origin`), the tail's coupling, and (for a travelling-wave tail) the body's own
    /// rotation, on `stokes`' one factorisation.
    pub fn compute(stokes: &Stokes, origin: V3, tail: TailMotion, columns: &[usize]) -> Result<Self, SolverError> {
        let parts = [markers::BODY, markers::TAIL];
        let mut modes: Vec<Box<dyn Fn(Marker, V3) -> V3 + Sync>> = Vec::new();
        for &j in columns {
            let mut v = [0.0; 6];
            v[j] = 1.0;
            modes.push(Box::new(move |m, x| if parts.contains(&m) { rigid_velocity(&v, origin, x) } else { [0.0; 3] }));
        }
        modes.push(Box::new(move |m, x| if m == markers::TAIL { tail.velocity(x) } else { [0.0; 3] }));
        let wave = matches!(tail, TailMotion::TravellingWave(_));
        if wave {
            let spin = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0];
            modes.push(Box::new(
                move |m, x| if m == markers::BODY { rigid_velocity(&spin, origin, x) } else { [0.0; 3] },
            ));
        }
        let loads: Vec<Loads> =
            modes.iter().map(|f| Loads { dirichlet: f.as_ref(), traction: &[], body_force: None }).collect();
        let refs: Vec<&Loads> = loads.iter().collect();
        let solutions = stokes.solve_many(&refs)?;
        let part = |sol: &StokesSolution| PartLoads {
            body: load_on(stokes, sol, &[markers::BODY], origin),
            tail: load_on(stokes, sol, &[markers::TAIL], origin),
        };
        let mut rigid = [None; 6];
        for (k, &j) in columns.iter().enumerate() {
            rigid[j] = Some(part(&solutions[k]));
        }
        let coupling = part(&solutions[columns.len()]);
        let body_rotation = wave.then(|| part(&solutions[columns.len() + 1]));
        Ok(Resistance { origin, rigid, coupling, body_rotation, solutions })
    }

    /// The grand resistance matrix `R` (`[F; T] = -R V`; every column must have been solved).
    pub fn matrix(&self) -> Option<Matrix6<f64>> {
        let mut r = Matrix6::zeros();
        for j in 0..6 {
            let l = self.rigid[j]?.total();
            for i in 0..6 {
                r[(i, j)] = -l[i];
            }
        }
        Some(r)
    }

    /// The coupling column `c` (`[F; T] = -R V - c omega`).
    pub fn coupling_column(&self) -> Vector6<f64> {
        let t = self.coupling.total();
        Vector6::from_fn(|i, _| -t[i])
    }

    /// The body alone turning about x at unit rate: the whole-swimmer rotation less the tail's
    /// (rigid helix), or its own unit problem (travelling wave).
    fn body_alone(&self) -> Option<PartLoads> {
        self.body_rotation.or_else(|| Some(self.rigid[3]?.minus(&self.coupling)))
    }

    /// The thesis' 2-DOF balance with the tail at the lab-frame rate `tail_rate`: force along and
    /// torque about x vanish,
    ///
    /// ```text
    /// [F_a F_b; T_a T_b] [U; W_b] = -w_t [F_c; T_c]
    /// ```
    ///
    /// with `a` the translation along x, `b` the body turning alone, `c` the tail turning.
    /// Needs columns 0 and 3.
    pub fn axial_swimming(&self, tail_rate: f64) -> Option<AxialSwimming> {
        self.balance(self.rigid[0]?, self.body_alone()?, tail_rate, false)
    }

    /// The 2-DOF balance with the tail turning at `tail_rate` relative to the body (the motor's
    /// rate): the whole swimmer turns at `W_b` and the tail on top of it,
    ///
    /// ```text
    /// [F_a F_B; T_a T_B] [U; W_b] = -w_rel [F_c; T_c]
    /// ```
    ///
    /// with `B` the whole swimmer turning about x. Needs columns 0 and 3.
    pub fn axial_swimming_relative(&self, tail_rate: f64) -> Option<AxialSwimming> {
        self.balance(self.rigid[0]?, self.rigid[3]?, tail_rate, true)
    }

    /// `[F_a F_b; T_a T_b] [U; W_b] = -w [F_c; T_c]` by Cramer's rule: `a` the translation
    /// column, `b` the rotation the body's rate multiplies, `c` the tail's coupling column.
    fn balance(&self, a: PartLoads, b: PartLoads, tail_rate: f64, relative: bool) -> Option<AxialSwimming> {
        let c = self.coupling;
        let (fa, fb, ta, tb) = (a.total()[0], b.total()[0], a.total()[3], b.total()[3]);
        let (e, f) = (-tail_rate * c.total()[0], -tail_rate * c.total()[3]);
        let det = fa * tb - fb * ta;
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        Some(AxialSwimming {
            u: (e * tb - fb * f) / det,
            body_rate: (fa * f - ta * e) / det,
            unit: [a, b, c],
            relative,
        })
    }

    /// The swimmer free in all six DOFs with the tail at `tail_rate` (lab frame, or relative to
    /// the body with `relative`): `V = [U; W]` about [`Self::origin`], in the swimmer's axes.
    /// Needs the six rigid columns; `None` if one is missing or the system is singular.
    pub fn six_dof_swimming(&self, tail_rate: f64, relative: bool) -> Option<[f64; 6]> {
        loaded_swimming(&self.matrix()?, &self.coupling_column(), tail_rate, relative, &[0.0; 6], &[0, 1, 2, 3, 4, 5])
    }

    /// The weights of the unit solutions ([`Self::solutions`]) that superpose to the swimming
    /// state `(u, body_rate, tail_rate)`.
    pub fn superposition(&self, s: &AxialSwimming, tail_rate: f64) -> Vec<f64> {
        let solved: Vec<usize> = (0..6).filter(|&j| self.rigid[j].is_some()).collect();
        let mut w = vec![0.0; self.solutions.len()];
        let k0 = solved.iter().position(|&j| j == 0).expect("column 0 solved");
        w[k0] = s.u;
        let nc = solved.len();
        if s.relative {
            // The whole swimmer turning at W_b and the tail relative at w.
            let k3 = solved.iter().position(|&j| j == 3).expect("column 3 solved");
            w[k3] = s.body_rate;
            w[nc] = tail_rate;
        } else if self.body_rotation.is_some() {
            w[nc] = tail_rate;
            w[nc + 1] = s.body_rate;
        } else {
            // Whole rotation at W_b and the tail relative at w_t - W_b.
            let k3 = solved.iter().position(|&j| j == 3).expect("column 3 solved");
            w[k3] = s.body_rate;
            w[nc] = tail_rate - s.body_rate;
        }
        w
    }
}
