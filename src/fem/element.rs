//! Element matrices of Stokes flow on a P2 tetrahedron.
//!
//! With `phi_a` the P2 basis, `psi_k` the P1 basis and the symmetric-gradient viscous form,
//!
//! ```text
//! a(u, v) = int mu (grad u + grad u^T) : grad v
//!   => A[(a,c),(b,d)] = int mu ( delta_cd grad phi_a . grad phi_b + d_d phi_a d_c phi_b ),
//! b(v, q) = -int q div v
//!   => B[k,(b,d)] = -int psi_k d_d phi_b,
//! ```
//!
//! assembled as the symmetric saddle-point matrix `[[A, B^T], [B, 0]]`. The natural boundary
//! condition of this form is the zero *Cauchy traction* `sigma n = (-p I + mu (grad u +
//! grad u^T)) n = 0`. Straight elements use the 4-point degree-2 rule, exact for these
//! integrands; curved (isoparametric) elements the degree-5 Grundmann–Möller rule.

use meshing::p2::{inv3, jacobian, shape_gradients, shape_p1};
use meshing::quadrature::{tet_degree2, tet_gm, Rule};

/// The quadrature rules of the element computations, built once.
#[derive(Debug, Clone)]
pub struct Rules {
    /// Degree 2, for straight elements.
    pub straight: Rule<3>,
    /// Degree 5, for curved elements and loads.
    pub curved: Rule<3>,
}

impl Default for Rules {
    fn default() -> Self {
        Self { straight: tet_degree2(), curved: tet_gm(2) }
    }
}

/// Physical gradients of the P2 basis and the Jacobian determinant at `xi`.
#[inline]
pub fn physical_gradients(x: &[[f64; 3]; 10], xi: [f64; 3]) -> ([[f64; 3]; 10], f64) {
    let (j, det) = jacobian(x, xi);
    let ji = inv3(&j, det);
    let g = shape_gradients(xi);
    let mut out = [[0.0; 3]; 10];
    for a in 0..10 {
        for i in 0..3 {
            // d phi / d x_i = sum_d d phi / d xi_d * d xi_d / d x_i
            out[a][i] = g[a][0] * ji[0][i] + g[a][1] * ji[1][i] + g[a][2] * ji[2][i];
        }
    }
    (out, det)
}

/// The 34 x 34 element matrix (row-major) of viscosity `mu` on the tetrahedron with nodes `x`.
pub fn stokes_element(x: &[[f64; 3]; 10], mu: f64, rule: &Rule<3>, out: &mut [f64; 34 * 34]) {
    out.fill(0.0);
    for (&xi, &w) in rule.points.iter().zip(&rule.weights) {
        let (g, det) = physical_gradients(x, xi);
        let wd = w * det;
        let psi = shape_p1(xi);
        for a in 0..10 {
            for b in 0..10 {
                let dot = g[a][0] * g[b][0] + g[a][1] * g[b][1] + g[a][2] * g[b][2];
                for c in 0..3 {
                    let row = (3 * a + c) * 34;
                    out[row + 3 * b + c] += wd * mu * dot;
                    for d in 0..3 {
                        out[row + 3 * b + d] += wd * mu * g[a][d] * g[b][c];
                    }
                }
            }
        }
        for k in 0..4 {
            for b in 0..10 {
                for d in 0..3 {
                    let v = -wd * psi[k] * g[b][d];
                    out[(30 + k) * 34 + 3 * b + d] += v;
                    out[(3 * b + d) * 34 + 30 + k] += v;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn straight_tet() -> [[f64; 3]; 10] {
        let v = [[0.1, 0.0, 0.0], [1.0, 0.2, 0.0], [0.0, 1.1, 0.1], [0.2, 0.1, 0.9]];
        let mut x = [[0.0; 3]; 10];
        x[..4].copy_from_slice(&v);
        for (k, &(a, b)) in meshing::p2::TET_EDGES.iter().enumerate() {
            for i in 0..3 {
                x[4 + k][i] = 0.5 * (v[a][i] + v[b][i]);
            }
        }
        x
    }

    #[test]
    fn element_matrix_is_symmetric_and_kills_rigid_motions() {
        let x = straight_tet();
        let mut m = [0.0; 34 * 34];
        stokes_element(&x, 2.0, &Rules::default().straight, &mut m);
        for i in 0..34 {
            for j in 0..34 {
                assert!((m[i * 34 + j] - m[j * 34 + i]).abs() < 1e-12);
            }
        }
        // A rigid rotation u = w x r has zero symmetric gradient and zero divergence.
        let w = [0.3, -0.7, 0.5];
        let mut u = [0.0; 34];
        for a in 0..10 {
            let r = x[a];
            let v = [w[1] * r[2] - w[2] * r[1], w[2] * r[0] - w[0] * r[2], w[0] * r[1] - w[1] * r[0]];
            u[3 * a..3 * a + 3].copy_from_slice(&v);
        }
        for i in 0..34 {
            let s: f64 = (0..34).map(|j| m[i * 34 + j] * u[j]).sum();
            assert!(s.abs() < 1e-12, "row {i}: {s}");
        }
    }

    #[test]
    fn curved_rule_agrees_with_the_exact_rule_on_straight_elements() {
        let x = straight_tet();
        let r = Rules::default();
        let (mut a, mut b) = ([0.0; 34 * 34], [0.0; 34 * 34]);
        stokes_element(&x, 1.0, &r.straight, &mut a);
        stokes_element(&x, 1.0, &r.curved, &mut b);
        for i in 0..34 * 34 {
            assert!((a[i] - b[i]).abs() < 1e-12);
        }
    }
}
