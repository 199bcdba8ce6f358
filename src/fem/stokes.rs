//! Steady Stokes flow with Dirichlet (velocity) and Neumann (traction) boundaries, and the
//! post-processing swimmers need: forces and torques on marked boundaries (from the variational
//! reaction and from the traction integral) and flow rates.
//!
//! Weak form (symmetric-gradient viscous term, `docs/methods/fem.md`): find `u = g` on the Dirichlet
//! boundary and `p` such that for all test functions `v` vanishing there and all `q`
//!
//! ```text
//! int mu (grad u + grad u^T) : grad v  -  int p div v  =  int f . v  +  int_N t . v,
//! -int q div u = 0,
//! ```
//!
//! where `t = sigma n` is the prescribed Cauchy traction on the Neumann boundary (zero on open
//! ends). Dirichlet DOFs are eliminated: the free block is factorised once (one symbolic and one
//! numeric factorisation per mesh and Dirichlet set) and every further right-hand side, e.g.
//! another rigid motion of the swimmer, costs one solve.
//!
//! **Reaction.** With `R = K U - F` the residual of the *full* assembled system, the momentum
//! residual at a Dirichlet DOF is `R_i = int_boundary (sigma n) . phi_i` (`n` out of the fluid),
//! so the force of the fluid on a marked solid is `F = -sum_i R_i` over its DOFs and the torque
//! `T = -sum_i (x_i - o) x R_i`: exact contractions with the rigid modes, since the P2 basis
//! reproduces them on the curved boundary.

use meshing::mesh::{BoundaryFace, Marker};
use meshing::p2::{self, inv3, jacobian, shape, shape_p1, TET_FACES};
use meshing::quadrature::{tet_gm, tri_gm};
use meshing::vec3::{cross, dot, norm};
use meshing::TetMesh;

use super::assembly::{assemble_stokes, stokes_pattern, CscMatrix};
use super::element::{physical_gradients, Rules};
use super::ordering::{expand_to_free_dofs, node_nested_dissection, Ordering};
use super::solver::{FactorPrecision, Ldlt, LowerBlock, SolveStats, SolverError};
use super::taylor_hood::TaylorHood;

/// A 3-vector.
pub type V3 = [f64; 3];

/// A prescribed traction `t(x, n)`.
pub type TractionFn<'a> = &'a (dyn Fn(V3, V3) -> V3 + Sync);

/// A Stokes problem on one mesh with a fixed set of Dirichlet markers, factorised.
pub struct Stokes<'m> {
    mesh: &'m TetMesh,
    th: TaylorHood,
    mu: f64,
    /// The assembled matrix' columns of the Dirichlet DOFs; its free-free block is in `ldlt`.
    dirichlet_columns: DirichletColumns,
    /// Stored entries of the assembled matrix (full symmetric storage).
    assembled_nnz: usize,
    /// Marker owning each node on a Dirichlet boundary (0: free node).
    node_marker: Vec<Marker>,
    /// Free DOF index of each DOF (`usize::MAX` for Dirichlet DOFs).
    free_index: Vec<usize>,
    free: Vec<usize>,
    /// The factorisation of the free-free block of the assembled matrix (which keeps that block).
    ldlt: Ldlt,
    rules: Rules,
    /// Seconds spent in assembly and in the factorisation.
    pub timings: (f64, f64),
}

/// A solution: the full DOF vector and the residual of the full system.
#[derive(Debug, Clone)]
pub struct StokesSolution {
    /// DOF values (velocity then pressure, [`TaylorHood`] layout).
    pub values: Vec<f64>,
    /// `K U - F` of the full system (zero at free DOFs up to the solver tolerance).
    pub residual: Vec<f64>,
    /// Solver statistics.
    pub stats: SolveStats,
}

/// The prescribed data of one solve.
pub struct Loads<'a> {
    /// Dirichlet velocity on each Dirichlet marker at a node.
    pub dirichlet: &'a (dyn Fn(Marker, V3) -> V3 + Sync),
    /// Traction `t(x, n)` on Neumann markers (`n` out of the fluid); markers not listed and not
    /// Dirichlet are traction-free.
    pub traction: &'a [(Marker, TractionFn<'a>)],
    /// Body force per unit volume.
    pub body_force: Option<&'a (dyn Fn(V3) -> V3 + Sync)>,
}

/// Quadrature point on a boundary face: reference point in the tetrahedron, physical point,
/// unit normal out of the fluid, and weight times the surface element.
pub(crate) struct FacePoint {
    pub(crate) xi: V3,
    pub(crate) x: V3,
    pub(crate) n: V3,
    pub(crate) w: f64,
}

pub(crate) fn face_points(mesh: &TetMesh, f: &BoundaryFace, rule: &meshing::quadrature::Rule<2>) -> Vec<FacePoint> {
    face_points_at(mesh, f, &rule.points, &rule.weights)
}

/// The six nodes of a P2 triangle in face coordinates, in [`TetMesh::face_global_nodes`]'s order.
const FACE_NODES: [[f64; 2]; 6] = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.5, 0.0], [0.5, 0.5], [0.0, 0.5]];

/// [`face_points`] at the face coordinates `points` with weights `weights`.
fn face_points_at(mesh: &TetMesh, f: &BoundaryFace, points: &[[f64; 2]], weights: &[f64]) -> Vec<FacePoint> {
    let x = mesh.tet_points(f.tet as usize);
    let [a, b, c] = TET_FACES[f.local as usize];
    let (ra, rb, rc) = (p2::REF_VERTICES[a], p2::REF_VERTICES[b], p2::REF_VERTICES[c]);
    let opp = p2::REF_VERTICES[p2::OPPOSITE[f.local as usize]];
    let e1: V3 = std::array::from_fn(|i| rb[i] - ra[i]);
    let e2: V3 = std::array::from_fn(|i| rc[i] - ra[i]);
    // Outward reference normal: away from the opposite vertex.
    let mut nref = cross(e1, e2);
    let centroid: V3 = std::array::from_fn(|i| (ra[i] + rb[i] + rc[i]) / 3.0 - opp[i]);
    if dot(nref, centroid) < 0.0 {
        nref = [-nref[0], -nref[1], -nref[2]];
    }
    points
        .iter()
        .zip(weights)
        .map(|(&[s, t], &w)| {
            let xi: V3 = std::array::from_fn(|i| ra[i] + s * e1[i] + t * e2[i]);
            let (j, det) = jacobian(&x, xi);
            let t1 = matvec(&j, e1);
            let t2 = matvec(&j, e2);
            let mut n = cross(t1, t2);
            let area = norm(n);
            let ji = inv3(&j, det);
            // Physical outward direction J^{-T} n_ref.
            let out: V3 = std::array::from_fn(|i| ji[0][i] * nref[0] + ji[1][i] * nref[1] + ji[2][i] * nref[2]);
            if dot(n, out) < 0.0 {
                n = [-n[0], -n[1], -n[2]];
            }
            FacePoint { xi, x: p2::map_point(&x, xi), n: [n[0] / area, n[1] / area, n[2] / area], w: w * area }
        })
        .collect()
}

fn matvec(j: &[[f64; 3]; 3], v: V3) -> V3 {
    std::array::from_fn(|i| j[i][0] * v[0] + j[i][1] * v[1] + j[i][2] * v[2])
}

impl<'m> Stokes<'m> {
    /// Assemble and factorise Stokes flow of viscosity `mu` on `mesh` with velocity prescribed
    /// on `dirichlet` markers (a node on several gets the largest marker). With `pin_pressure`
    /// the first pressure DOF is fixed at zero (for problems without any traction boundary,
    /// whose pressure is defined up to a constant).
    pub fn new(mesh: &'m TetMesh, mu: f64, dirichlet: &[Marker], pin_pressure: bool) -> Result<Self, SolverError> {
        Self::with_solver(mesh, mu, dirichlet, pin_pressure, Ordering::default(), FactorPrecision::default())
    }

    /// As [`Self::new`], with a choice of fill-reducing ordering and of the factor's precision.
    pub fn with_solver(
        mesh: &'m TetMesh,
        mu: f64,
        dirichlet: &[Marker],
        pin_pressure: bool,
        ordering: Ordering,
        precision: FactorPrecision,
    ) -> Result<Self, SolverError> {
        let th = TaylorHood::new(mesh);
        let rules = Rules::default();
        let DirichletDofs { node_marker, free_index, free } = DirichletDofs::new(mesh, dirichlet, pin_pressure);
        let signs: Vec<i8> = free.iter().map(|&i| if i < th.velocity_len() { 1 } else { -1 }).collect();
        let t0 = std::time::Instant::now();
        // METIS is sequential and needs only the mesh, so it runs beside the (parallel) assembly.
        let ((full, t_assembly), (order, t_ordering)) = rayon::join(
            || {
                let mut full = stokes_pattern(mesh, &th);
                if super::solver::solve_debug() {
                    log::debug!("pattern {:.2} s", t0.elapsed().as_secs_f64());
                }
                assemble_stokes(mesh, &th, mu, &rules, &mut full);
                (full, t0.elapsed().as_secs_f64())
            },
            || {
                let order = match ordering {
                    Ordering::NestedDissection => {
                        node_nested_dissection(mesh).map(|nodes| expand_to_free_dofs(&nodes, &th, &free_index))
                    }
                    Ordering::Amd => None,
                };
                (order, t0.elapsed().as_secs_f64())
            },
        );
        if super::solver::solve_debug() {
            log::debug!("assembly {t_assembly:.2} s, ordering {t_ordering:.2} s (side by side)");
        }
        // The assembled matrix is not kept: the factor keeps the free-free block, and the lifting
        // and the reactions need only the Dirichlet columns besides (B3: 3.2 -> 2.6 GB peak).
        let lower = LowerBlock::of_block(&full, &free, &free_index);
        let dirichlet_columns = DirichletColumns::of(&full, &free_index);
        let assembled_nnz = full.nnz();
        drop(full);
        let ldlt = Ldlt::factor(lower, signs, order, precision)?;
        let t_factor = t0.elapsed().as_secs_f64() - t_assembly;
        Ok(Self {
            mesh,
            th,
            mu,
            dirichlet_columns,
            assembled_nnz,
            node_marker,
            free_index,
            free,
            ldlt,
            rules,
            timings: (t_assembly, t_factor),
        })
    }

    /// The DOF layout.
    pub fn dofs(&self) -> TaylorHood {
        self.th
    }

    /// Number of free (solved-for) DOFs.
    pub fn free_dofs(&self) -> usize {
        self.free.len()
    }

    /// Viscosity.
    pub fn viscosity(&self) -> f64 {
        self.mu
    }

    /// Number of stored entries of the assembled matrix (full symmetric storage).
    pub fn matrix_nnz(&self) -> usize {
        self.assembled_nnz
    }

    /// The free-free block that is factorised (its lower triangle).
    pub fn factorised_block(&self) -> &LowerBlock {
        self.ldlt.matrix()
    }

    /// `y = K u` with the assembled matrix `K` (all DOFs), from the factorised free-free block and
    /// the Dirichlet columns (`K` is symmetric, so they also give the Dirichlet rows).
    fn mul(&self, u: &[f64], y: &mut [f64]) {
        let d = &self.dirichlet_columns;
        y.fill(0.0);
        for (c, &col) in d.cols.iter().enumerate() {
            let uc = u[col];
            let mut yc = 0.0;
            for k in d.col_ptr[c]..d.col_ptr[c + 1] {
                let row = d.row_idx[k];
                y[row] += d.values[k] * uc;
                if self.free_index[row] != usize::MAX {
                    yc += d.values[k] * u[row];
                }
            }
            y[col] += yc;
        }
        let uf: Vec<f64> = self.free.iter().map(|&i| u[i]).collect();
        let mut yf = vec![0.0; uf.len()];
        self.ldlt.mul(&uf, &mut yf);
        for (&i, v) in self.free.iter().zip(yf) {
            y[i] += v;
        }
    }

    /// Reassemble with a new viscosity and refactorise, reusing the symbolic analysis.
    pub fn set_viscosity(&mut self, mu: f64) -> Result<(), SolverError> {
        self.mu = mu;
        let mut full = stokes_pattern(self.mesh, &self.th);
        assemble_stokes(self.mesh, &self.th, mu, &self.rules, &mut full);
        self.dirichlet_columns = DirichletColumns::of(&full, &self.free_index);
        self.ldlt.refactor(&full)
    }

    /// The load vector of body force and tractions.
    fn load(&self, loads: &Loads) -> Vec<f64> {
        let mut f = vec![0.0; self.th.len()];
        if let Some(bf) = loads.body_force {
            let rule = tet_gm(2);
            for (t, tet) in self.mesh.tets.iter().enumerate() {
                let x = self.mesh.tet_points(t);
                for (&xi, &w) in rule.points.iter().zip(&rule.weights) {
                    let (_, det) = jacobian(&x, xi);
                    let g = bf(p2::map_point(&x, xi));
                    let n = shape(xi);
                    for a in 0..10 {
                        for c in 0..3 {
                            f[self.th.u(tet[a], c)] += w * det * n[a] * g[c];
                        }
                    }
                }
            }
        }
        let rule = tri_gm(2);
        for (m, t) in loads.traction {
            for face in self.mesh.faces.iter().filter(|f| f.marker == *m) {
                let tet = &self.mesh.tets[face.tet as usize];
                for q in face_points(self.mesh, face, &rule) {
                    let g = t(q.x, q.n);
                    let n = shape(q.xi);
                    for a in 0..10 {
                        for c in 0..3 {
                            f[self.th.u(tet[a], c)] += q.w * n[a] * g[c];
                        }
                    }
                }
            }
        }
        f
    }

    /// Solve for the given loads.
    pub fn solve(&self, loads: &Loads) -> Result<StokesSolution, SolverError> {
        let mut out = self.solve_many(&[loads])?;
        Ok(out.pop().expect("one load case"))
    }

    /// Solve for several load cases with one pass of the factorisation over all of them
    /// ([`Ldlt::solve_many`]).
    pub fn solve_many(&self, loads: &[&Loads]) -> Result<Vec<StokesSolution>, SolverError> {
        let mut lifted = Vec::with_capacity(loads.len());
        for l in loads {
            let f = self.load(l);
            let mut u = vec![0.0; self.th.len()];
            for (n, &m) in self.node_marker.iter().enumerate() {
                if m != 0 {
                    let g = (l.dirichlet)(m, self.mesh.points[n]);
                    for c in 0..3 {
                        u[self.th.u(n as u32, c)] = g[c];
                    }
                }
            }
            // Lift the Dirichlet values: b_F = f_F - K_FD u_D.
            let mut ku = vec![0.0; self.th.len()];
            self.mul(&u, &mut ku);
            let b: Vec<f64> = self.free.iter().map(|&i| f[i] - ku[i]).collect();
            lifted.push((f, u, b));
        }
        let rhs: Vec<&[f64]> = lifted.iter().map(|(_, _, b)| b.as_slice()).collect();
        let solved = self.ldlt.solve_many(&rhs)?;
        let mut out = Vec::with_capacity(loads.len());
        for ((f, mut u, _), (x, stats)) in lifted.into_iter().zip(solved) {
            for (k, &i) in self.free.iter().enumerate() {
                u[i] = x[k];
            }
            let mut ku = vec![0.0; self.th.len()];
            self.mul(&u, &mut ku);
            let residual: Vec<f64> = ku.iter().zip(&f).map(|(a, b)| a - b).collect();
            out.push(StokesSolution { values: u, residual, stats });
        }
        Ok(out)
    }

    /// Nodes owned by marker `m` (for reactions).
    fn marker_nodes(&self, m: Marker) -> impl Iterator<Item = usize> + '_ {
        self.node_marker.iter().enumerate().filter(move |(_, &k)| k == m).map(|(n, _)| n)
    }

    /// Force and torque (about `origin`) of the fluid on the Dirichlet marker `m`, from the
    /// variational reaction.
    pub fn reaction(&self, sol: &StokesSolution, m: Marker, origin: V3) -> (V3, V3) {
        let mut force = [0.0; 3];
        let mut torque = [0.0; 3];
        for n in self.marker_nodes(m) {
            let r: V3 = std::array::from_fn(|c| -sol.residual[self.th.u(n as u32, c)]);
            let x = self.mesh.points[n];
            let arm: V3 = std::array::from_fn(|i| x[i] - origin[i]);
            let t = cross(arm, r);
            for i in 0..3 {
                force[i] += r[i];
                torque[i] += t[i];
            }
        }
        (force, torque)
    }

    /// Force and torque of the fluid on marker `m` by integrating the traction `sigma n` of the
    /// discrete solution over its faces (for comparison with [`Self::reaction`]).
    pub fn traction_integral(&self, sol: &StokesSolution, m: Marker, origin: V3) -> (V3, V3) {
        let rule = tri_gm(3);
        let mut force = [0.0; 3];
        let mut torque = [0.0; 3];
        for face in self.mesh.faces.iter().filter(|f| f.marker == m) {
            let t = face.tet as usize;
            let x = self.mesh.tet_points(t);
            let tet = &self.mesh.tets[t];
            for q in face_points(self.mesh, face, &rule) {
                let (g, _) = physical_gradients(&x, q.xi);
                let psi = shape_p1(q.xi);
                let mut grad = [[0.0; 3]; 3];
                for a in 0..10 {
                    for (i, row) in grad.iter_mut().enumerate() {
                        let ui = sol.values[self.th.u(tet[a], i)];
                        for (j, gij) in row.iter_mut().enumerate() {
                            *gij += ui * g[a][j];
                        }
                    }
                }
                let p: f64 = (0..4).map(|k| psi[k] * sol.values[self.th.p(tet[k])]).sum();
                // Traction on the solid: sigma n_solid with n_solid = -n (n out of the fluid).
                let tr: V3 = std::array::from_fn(|i| {
                    -((0..3).map(|j| self.mu * (grad[i][j] + grad[j][i]) * q.n[j]).sum::<f64>() - p * q.n[i])
                });
                let arm: V3 = std::array::from_fn(|i| q.x[i] - origin[i]);
                let tq = cross(arm, tr);
                for i in 0..3 {
                    force[i] += q.w * tr[i];
                    torque[i] += q.w * tq[i];
                }
            }
        }
        (force, torque)
    }

    /// The traction `sigma n` of the fluid on the boundary of the markers `ms` at its nodes
    /// (`n` out of the solid, `sigma = -p I + mu (grad u + grad u^T)`), each node's value the mean
    /// over the faces that share it of the value in each face's element; sorted by node.
    pub fn nodal_traction(&self, sol: &StokesSolution, ms: &[Marker]) -> Vec<(u32, V3)> {
        self.nodal_traction_of(&sol.values, ms)
    }

    /// [`Self::nodal_traction`] of a DOF vector.
    pub fn nodal_traction_of(&self, values: &[f64], ms: &[Marker]) -> Vec<(u32, V3)> {
        nodal_traction(self.mesh, &self.th, self.mu, values, ms)
    }

    /// Flux `int u . n` over the faces of marker `m` (`n` out of the fluid).
    pub fn flux(&self, sol: &StokesSolution, m: Marker) -> f64 {
        boundary_flux(self.mesh, &sol.values, m)
    }

    /// Flow rate through the cross-section at `x = c`, in weak form: with a smooth step `phi(x)`
    /// rising from 0 at `c - delta` to 1 at `c + delta` (`phi = 3t^2 - 2t^3`),
    /// `Q = int u . grad phi dV = int_{x > c + delta} (boundary flux) - int phi div u`, which for
    /// a discretely divergence-free field in a slab without moving boundaries is the flux through
    /// every plane of the slab, positive along +x. Cheaper and more accurate than cutting the
    /// elements with the plane (it is the reaction-style functional of the flux).
    pub fn flux_at(&self, sol: &StokesSolution, c: f64, delta: f64) -> f64 {
        let rule = tet_gm(3);
        let mut q = 0.0;
        for (t, tet) in self.mesh.tets.iter().enumerate() {
            let x = self.mesh.tet_points(t);
            let (lo, hi) = x.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p[0]), b.max(p[0])));
            if hi < c - delta || lo > c + delta {
                continue;
            }
            for (&xi, &w) in rule.points.iter().zip(&rule.weights) {
                let (_, det) = jacobian(&x, xi);
                let px = p2::map_point(&x, xi)[0];
                let s = (px - (c - delta)) / (2.0 * delta);
                if !(0.0..=1.0).contains(&s) {
                    continue;
                }
                let dphi = 6.0 * s * (1.0 - s) / (2.0 * delta);
                let n = shape(xi);
                let ux: f64 = (0..10).map(|a| n[a] * sol.values[self.th.u(tet[a], 0)]).sum();
                q += w * det * ux * dphi;
            }
        }
        q
    }

    /// L2 velocity error, H1-seminorm velocity error and L2 pressure error against an exact
    /// solution (`grad_u[i][j] = d u_i / d x_j`), by degree-7 quadrature. With
    /// `pressure_mean_free` both pressures are compared after removing their means.
    pub fn errors(
        &self,
        sol: &StokesSolution,
        u: impl Fn(V3) -> V3,
        grad_u: impl Fn(V3) -> [[f64; 3]; 3],
        p: impl Fn(V3) -> f64,
        pressure_mean_free: bool,
    ) -> (f64, f64, f64) {
        let rule = tet_gm(3);
        let (mut eu, mut eg, mut ep) = (0.0, 0.0, 0.0);
        let (mut vol, mut mean_h, mut mean_e) = (0.0, 0.0, 0.0);
        let mut samples = Vec::new();
        for (t, tet) in self.mesh.tets.iter().enumerate() {
            let x = self.mesh.tet_points(t);
            for (&xi, &w) in rule.points.iter().zip(&rule.weights) {
                let (g, det) = physical_gradients(&x, xi);
                let n = shape(xi);
                let psi = shape_p1(xi);
                let pt = p2::map_point(&x, xi);
                let ue = u(pt);
                let ge = grad_u(pt);
                for c in 0..3 {
                    let uh: f64 = (0..10).map(|a| n[a] * sol.values[self.th.u(tet[a], c)]).sum();
                    eu += w * det * (uh - ue[c]).powi(2);
                    for j in 0..3 {
                        let gh: f64 = (0..10).map(|a| g[a][j] * sol.values[self.th.u(tet[a], c)]).sum();
                        eg += w * det * (gh - ge[c][j]).powi(2);
                    }
                }
                let ph: f64 = (0..4).map(|k| psi[k] * sol.values[self.th.p(tet[k])]).sum();
                let pe = p(pt);
                vol += w * det;
                mean_h += w * det * ph;
                mean_e += w * det * pe;
                samples.push((w * det, ph, pe));
            }
        }
        let shift = if pressure_mean_free { (mean_h - mean_e) / vol } else { 0.0 };
        for (wd, ph, pe) in samples {
            ep += wd * (ph - shift - pe).powi(2);
        }
        (eu.sqrt(), eg.sqrt(), ep.sqrt())
    }

    /// The free-DOF index of a DOF (`None` for a Dirichlet DOF).
    pub fn free_index(&self, dof: usize) -> Option<usize> {
        Some(self.free_index[dof]).filter(|&k| k != usize::MAX)
    }
}

/// The traction `sigma n` (`n` out of the solid, `sigma = -p I + mu (grad u + grad u^T)`) of the
/// Taylor–Hood DOF vector `values` on the boundary faces of the markers `ms`, at their nodes: each
/// node's value is the mean over the faces sharing it of the value in each face's element.
/// Sorted by node.
pub fn nodal_traction(mesh: &TetMesh, th: &TaylorHood, mu: f64, values: &[f64], ms: &[Marker]) -> Vec<(u32, V3)> {
    let mut sum: std::collections::BTreeMap<u32, (V3, usize)> = std::collections::BTreeMap::new();
    for face in mesh.faces.iter().filter(|f| ms.contains(&f.marker)) {
        let t = face.tet as usize;
        let x = mesh.tet_points(t);
        let tet = &mesh.tets[t];
        let nodes = mesh.face_global_nodes(face);
        for (q, &node) in face_points_at(mesh, face, &FACE_NODES, &[1.0; 6]).iter().zip(&nodes) {
            let (g, _) = physical_gradients(&x, q.xi);
            let psi = shape_p1(q.xi);
            let mut grad = [[0.0; 3]; 3];
            for a in 0..10 {
                for (i, row) in grad.iter_mut().enumerate() {
                    let ui = values[th.u(tet[a], i)];
                    for (j, gij) in row.iter_mut().enumerate() {
                        *gij += ui * g[a][j];
                    }
                }
            }
            let p: f64 = (0..4).map(|k| psi[k] * values[th.p(tet[k])]).sum();
            let tr: V3 = std::array::from_fn(|i| {
                -((0..3).map(|j| mu * (grad[i][j] + grad[j][i]) * q.n[j]).sum::<f64>() - p * q.n[i])
            });
            let e = sum.entry(node).or_insert(([0.0; 3], 0));
            for (acc, t) in e.0.iter_mut().zip(tr) {
                *acc += t;
            }
            e.1 += 1;
        }
    }
    sum.into_iter().map(|(n, (v, k))| (n, v.map(|x| x / k as f64))).collect()
}

/// Flux `int u . n` of the velocity in `values` (the [`TaylorHood`] layout) over the faces of
/// marker `m` of `mesh` (`n` out of the fluid).
pub fn boundary_flux(mesh: &TetMesh, values: &[f64], m: Marker) -> f64 {
    let th = TaylorHood::new(mesh);
    let rule = tri_gm(2);
    let mut q_total = 0.0;
    for face in mesh.faces.iter().filter(|f| f.marker == m) {
        let tet = &mesh.tets[face.tet as usize];
        for q in face_points(mesh, face, &rule) {
            let n = shape(q.xi);
            let u: V3 = std::array::from_fn(|c| (0..10).map(|a| n[a] * values[th.u(tet[a], c)]).sum());
            q_total += q.w * dot(u, q.n);
        }
    }
    q_total
}

/// Which DOFs a set of Dirichlet markers fixes.
pub(crate) struct DirichletDofs {
    /// Marker owning each node on a Dirichlet boundary (0: free node; a node on several
    /// Dirichlet markers gets the largest).
    pub(crate) node_marker: Vec<Marker>,
    /// Free DOF index of each DOF (`usize::MAX` for Dirichlet DOFs).
    pub(crate) free_index: Vec<usize>,
    /// The free DOFs in increasing order.
    pub(crate) free: Vec<usize>,
}

impl DirichletDofs {
    /// The velocity DOFs of every node on a face of a `dirichlet` marker, and with
    /// `pin_pressure` the first pressure DOF.
    pub(crate) fn new(mesh: &TetMesh, dirichlet: &[Marker], pin_pressure: bool) -> Self {
        let th = TaylorHood::new(mesh);
        let mut node_marker = vec![0 as Marker; th.nodes];
        for f in mesh.faces.iter().filter(|f| dirichlet.contains(&f.marker)) {
            for n in mesh.face_global_nodes(f) {
                let m = &mut node_marker[n as usize];
                *m = (*m).max(f.marker);
            }
        }
        let mut is_dirichlet = vec![false; th.len()];
        for (n, _) in node_marker.iter().enumerate().filter(|(_, &m)| m != 0) {
            for c in 0..3 {
                is_dirichlet[th.u(n as u32, c)] = true;
            }
        }
        if pin_pressure {
            is_dirichlet[th.p(0)] = true;
        }
        let mut free_index = vec![usize::MAX; th.len()];
        let mut free = Vec::new();
        for (i, _) in is_dirichlet.iter().enumerate().filter(|(_, &d)| !d) {
            free_index[i] = free.len();
            free.push(i);
        }
        Self { node_marker, free_index, free }
    }
}

/// The columns of the Dirichlet DOFs of an assembled matrix (all rows).
struct DirichletColumns {
    /// The Dirichlet DOFs, ascending.
    cols: Vec<usize>,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    values: Vec<f64>,
}

impl DirichletColumns {
    /// The columns of `a` whose DOF is not free (`free_index[dof] == usize::MAX`).
    fn of(a: &CscMatrix, free_index: &[usize]) -> Self {
        let cols: Vec<usize> = (0..a.n).filter(|&j| free_index[j] == usize::MAX).collect();
        let mut col_ptr = Vec::with_capacity(cols.len() + 1);
        col_ptr.push(0);
        let (mut row_idx, mut values) = (Vec::new(), Vec::new());
        for &j in &cols {
            let range = a.col_ptr[j]..a.col_ptr[j + 1];
            row_idx.extend_from_slice(&a.row_idx[range.clone()]);
            values.extend_from_slice(&a.values[range]);
            col_ptr.push(row_idx.len());
        }
        Self { cols, col_ptr, row_idx, values }
    }
}

/// The free-free block of `a` and, for each of its entries, its position in `a.values`.
pub(crate) fn restrict(a: &CscMatrix, free: &[usize], free_index: &[usize]) -> (CscMatrix, Vec<usize>) {
    let mut col_ptr = Vec::with_capacity(free.len() + 1);
    let mut row_idx = Vec::new();
    let mut take = Vec::new();
    col_ptr.push(0);
    for &j in free {
        for k in a.col_ptr[j]..a.col_ptr[j + 1] {
            let fi = free_index[a.row_idx[k]];
            if fi != usize::MAX {
                row_idx.push(fi);
                take.push(k);
            }
        }
        col_ptr.push(row_idx.len());
    }
    let values = take.iter().map(|&k| a.values[k]).collect();
    (CscMatrix { n: free.len(), col_ptr, row_idx, values }, take)
}
