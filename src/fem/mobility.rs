//! Rigid-body resistance and free motion from unit Stokes problems.
//!
//! A rigid body (a set of boundary markers moving together) with velocity `V = [U; W]` about the
//! reference point `o` has the boundary velocity `U + W x (x - o)`. By linearity the force and
//! torque of the fluid on it are `[F; T] = -R V` with the 6x6 **resistance matrix** `R`, whose
//! columns are the six unit problems (one factorisation, six right-hand sides). The discrete `R`
//! is symmetric (Lorentz reciprocity holds exactly for the Galerkin system: `R_ij = u_i^T K u_j`
//! with `K` the assembled matrix) and positive definite, up to the solver tolerance.
//!
//! **Free motion.** If the body also carries a prescribed active boundary motion (a turning tail)
//! that exerts `[F_a; T_a]` with the body held still, force- and torque-freedom on the free DOFs
//! `S` (e.g. the thesis' 2 DOFs: axial translation and axial rotation) gives
//! `R_SS V_S = [F_a; T_a]_S`.

use meshing::mesh::Marker;
use nalgebra::{DMatrix, DVector, Matrix6};

use super::solver::SolverError;
use super::stokes::{Loads, Stokes, StokesSolution, V3};

/// A rigid body: the markers that move together, and the reference point of its rotation and
/// torque.
#[derive(Debug, Clone, PartialEq)]
pub struct RigidBody {
    /// Markers of its boundary (each must be a Dirichlet marker of the [`Stokes`] problem).
    pub markers: Vec<Marker>,
    /// Reference point.
    pub origin: V3,
}

/// The velocity of rigid motion `v = [U; W]` at `x` about `o`.
pub fn rigid_velocity(v: &[f64; 6], o: V3, x: V3) -> V3 {
    let r = [x[0] - o[0], x[1] - o[1], x[2] - o[2]];
    [v[0] + v[4] * r[2] - v[5] * r[1], v[1] + v[5] * r[0] - v[3] * r[2], v[2] + v[3] * r[1] - v[4] * r[0]]
}

/// Solve with `body` in rigid motion `v` and every other Dirichlet boundary at rest.
pub fn solve_rigid(stokes: &Stokes, body: &RigidBody, v: [f64; 6]) -> Result<StokesSolution, SolverError> {
    let o = body.origin;
    let markers = body.markers.clone();
    let dirichlet = move |m: Marker, x: V3| if markers.contains(&m) { rigid_velocity(&v, o, x) } else { [0.0; 3] };
    stokes.solve(&Loads { dirichlet: &dirichlet, traction: &[], body_force: None })
}

/// Force and torque (about the body's origin) of the fluid on the body, from the reactions.
pub fn body_load(stokes: &Stokes, body: &RigidBody, sol: &StokesSolution) -> [f64; 6] {
    let mut out = [0.0; 6];
    for &m in &body.markers {
        let (f, t) = stokes.reaction(sol, m, body.origin);
        for i in 0..3 {
            out[i] += f[i];
            out[3 + i] += t[i];
        }
    }
    out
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
