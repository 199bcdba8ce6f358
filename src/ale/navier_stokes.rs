//! Element and global matrices of one implicit ALE Navier–Stokes step on the current mesh.
//!
//! With BDF coefficients `a_0, a_1, a_2` (BDF1: `1, -1, 0`; BDF2: `3/2, -2, 1/2`), nodal values
//! `u^n` carried by the moving nodes (so `(a_0 u^{n+1} + a_1 u^n + a_2 u^{n-1}) / dt` is the time
//! derivative at fixed reference point, the ALE derivative), the advecting velocity `w - u_m`
//! (an extrapolation of `u` minus the mesh velocity) and every integral on the current
//! configuration `Omega^{n+1}`, the step solves for all `v`, `q`:
//!
//! ```text
//! int rho a_0/dt u.v + int rho ((w - u_m).grad u).v + int mu (grad u + grad u^T):grad v
//!   - int p div v - int q div u  =  -int rho (a_1 u^n + a_2 u^{n-1})/dt . v
//! ```
//!
//! (eq. 4.49 of the thesis, linearised). The matrix splits as `K = S + C`: `S` is the symmetric
//! Stokes-plus-mass part, `C` the small non-symmetric convection. This is the non-conservative
//! ALE form: a uniform flow has zero ALE derivative and zero gradient, so it is a discrete
//! solution on any mesh motion — the discrete geometric conservation law holds for it without
//! conditions on how the mesh velocity is computed (tested).

use meshing::p2::shape;
use meshing::quadrature::{tet_gm, Rule};
use meshing::TetMesh;
use rayon::prelude::*;

use crate::fem::assembly::CscMatrix;
use crate::fem::element::{physical_gradients, stokes_element, Rules};
use crate::fem::taylor_hood::TaylorHood;

/// Coefficients of one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepCoefficients {
    /// Viscosity.
    pub mu: f64,
    /// Density.
    pub rho: f64,
    /// `rho a_0 / dt`.
    pub mass: f64,
}

/// Element scalar mass `M[a][b] = int phi_a phi_b` and convection
/// `C[a][b] = int phi_a (c . grad phi_b)` (`c` a P2 field given at the 10 nodes), 10 x 10
/// row-major each, and the element history load `-int phi_a h` (30, node-major) of a P2 field
/// `h`; all with the degree-5 rule (exact for the mass and the convection on straight elements).
pub fn mass_and_convection(
    x: &[[f64; 3]; 10],
    c: &[[f64; 3]; 10],
    h: &[[f64; 3]; 10],
    rule: &Rule<3>,
) -> ([f64; 100], [f64; 100], [f64; 30]) {
    let (mut m, mut cm, mut f) = ([0.0; 100], [0.0; 100], [0.0; 30]);
    for (&xi, &w) in rule.points.iter().zip(&rule.weights) {
        let (g, det) = physical_gradients(x, xi);
        let n = shape(xi);
        let wd = w * det;
        let mut cq = [0.0; 3];
        let mut hq = [0.0; 3];
        for a in 0..10 {
            for i in 0..3 {
                cq[i] += n[a] * c[a][i];
                hq[i] += n[a] * h[a][i];
            }
        }
        let adv: [f64; 10] = std::array::from_fn(|b| cq[0] * g[b][0] + cq[1] * g[b][1] + cq[2] * g[b][2]);
        for a in 0..10 {
            let na = wd * n[a];
            for b in 0..10 {
                m[10 * a + b] += na * n[b];
                cm[10 * a + b] += na * adv[b];
            }
            for i in 0..3 {
                f[3 * a + i] -= na * hq[i];
            }
        }
    }
    (m, cm, f)
}

/// Global assembly of one step.
pub struct StepAssembly {
    rules: Rules,
    dynamic: Rule<3>,
}

impl Default for StepAssembly {
    fn default() -> Self {
        Self { rules: Rules::default(), dynamic: tet_gm(2) }
    }
}

/// Elements per parallel block (bounds the element matrices in flight).
const BLOCK: usize = 4096;

impl StepAssembly {
    /// Assemble `sym = S`, `full = S + C` (both with the pattern of
    /// [`crate::fem::assembly::stokes_pattern`]) and the history load `load` (full DOF length),
    /// for the advecting field `advect` and history field `history` (3 per node each).
    #[allow(clippy::too_many_arguments)]
    pub fn assemble(
        &self,
        mesh: &TetMesh,
        th: &TaylorHood,
        k: StepCoefficients,
        advect: &[f64],
        history: &[f64],
        sym: &mut CscMatrix,
        full: &mut CscMatrix,
        load: &mut [f64],
    ) {
        sym.values.fill(0.0);
        full.values.fill(0.0);
        load.fill(0.0);
        let ntet = mesh.tets.len();
        let nodal = |v: &[f64], tet: &[u32; 10]| -> [[f64; 3]; 10] {
            std::array::from_fn(|a| std::array::from_fn(|i| v[3 * tet[a] as usize + i]))
        };
        type Element = (Box<[f64; 34 * 34]>, [f64; 100], [f64; 100], [f64; 30]);
        for start in (0..ntet).step_by(BLOCK) {
            let end = (start + BLOCK).min(ntet);
            let mats: Vec<Element> = (start..end)
                .into_par_iter()
                .map(|t| {
                    let tet = &mesh.tets[t];
                    let x = mesh.tet_points(t);
                    let rule = if mesh.curved[t] { &self.rules.curved } else { &self.rules.straight };
                    let mut s = Box::new([0.0; 34 * 34]);
                    stokes_element(&x, k.mu, rule, &mut s);
                    let c = nodal(advect, tet);
                    let h = nodal(history, tet);
                    let (m, cm, f) = mass_and_convection(&x, &c, &h, &self.dynamic);
                    (s, m, cm, f)
                })
                .collect();
            for (t, (s, m, cm, f)) in (start..end).zip(mats) {
                let tet = &mesh.tets[t];
                let dofs = th.element_dofs(tet);
                for (a, &n) in tet.iter().enumerate() {
                    for i in 0..3 {
                        load[th.u(n, i)] += k.rho * f[3 * a + i];
                    }
                }
                for (j, &cj) in dofs.iter().enumerate() {
                    let (lo, hi) = (sym.col_ptr[cj], sym.col_ptr[cj + 1]);
                    let rows = &sym.row_idx[lo..hi];
                    for (i, &ri) in dofs.iter().enumerate() {
                        let mut vs = s[i * 34 + j];
                        let mut vc = 0.0;
                        if i < 30 && j < 30 && i % 3 == j % 3 {
                            let (a, b) = (i / 3, j / 3);
                            vs += k.mass * m[10 * a + b];
                            vc = k.rho * cm[10 * a + b];
                        }
                        if vs != 0.0 || vc != 0.0 {
                            let p = lo + rows.binary_search(&ri).expect("pattern covers the element");
                            sym.values[p] += vs;
                            full.values[p] += vs + vc;
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mass_sums_to_volume_and_convection_kills_constants() {
        let v = [[0.1, 0.0, 0.0], [1.0, 0.2, 0.0], [0.0, 1.1, 0.1], [0.2, 0.1, 0.9]];
        let mut x = [[0.0; 3]; 10];
        x[..4].copy_from_slice(&v);
        for (k, &(a, b)) in meshing::p2::TET_EDGES.iter().enumerate() {
            for i in 0..3 {
                x[4 + k][i] = 0.5 * (v[a][i] + v[b][i]);
            }
        }
        // Bend one mid-edge node: the element becomes curved.
        x[4][2] += 0.05;
        let c = [[0.3, -0.2, 0.5]; 10];
        let h = [[1.0, 0.0, 0.0]; 10];
        let (m, cm, f) = mass_and_convection(&x, &c, &h, &tet_gm(3));
        let vol: f64 = m.iter().sum();
        let fx: f64 = (0..10).map(|a| f[3 * a]).sum();
        assert!((vol + fx).abs() < 1e-13, "history load of a unit field is -volume");
        // (c.grad) of a constant field is zero: the rows of C sum to zero.
        for a in 0..10 {
            let s: f64 = (0..10).map(|b| cm[10 * a + b]).sum();
            assert!(s.abs() < 1e-13);
        }
        // The degree-5 rule is exact for these integrands on this (quadratic) element up to
        // the rational Jacobian: compare with degree 7.
        let (m5, _, _) = mass_and_convection(&x, &c, &h, &tet_gm(2));
        let diff = m.iter().zip(&m5).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(diff < 1e-4 * vol, "{diff}");
    }
}
