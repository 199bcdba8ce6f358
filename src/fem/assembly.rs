//! Global assembly: a compressed-sparse-column pattern built once per mesh (both triangles of the
//! symmetric matrix stored, so products and reactions need no special cases), and element values
//! computed in parallel (rayon) and scattered into it.

use meshing::TetMesh;
use rayon::prelude::*;

use super::element::{stokes_element, Rules};
use super::taylor_hood::TaylorHood;

/// A square sparse matrix in compressed-column form with sorted row indices.
#[derive(Debug, Clone, PartialEq)]
pub struct CscMatrix {
    /// Dimension.
    pub n: usize,
    /// Column pointers (`n + 1`).
    pub col_ptr: Vec<usize>,
    /// Row indices.
    pub row_idx: Vec<usize>,
    /// Values.
    pub values: Vec<f64>,
}

impl CscMatrix {
    /// Position of entry `(row, col)` in `values`.
    #[inline]
    pub fn position(&self, row: usize, col: usize) -> Option<usize> {
        let (a, b) = (self.col_ptr[col], self.col_ptr[col + 1]);
        self.row_idx[a..b].binary_search(&row).ok().map(|k| a + k)
    }

    /// `y = A x`.
    pub fn mul(&self, x: &[f64], y: &mut [f64]) {
        y.fill(0.0);
        for (j, &xj) in x.iter().enumerate().take(self.n) {
            if xj == 0.0 {
                continue;
            }
            for k in self.col_ptr[j]..self.col_ptr[j + 1] {
                y[self.row_idx[k]] += self.values[k] * xj;
            }
        }
    }

    /// `y = A^T x`.
    pub fn mul_transpose(&self, x: &[f64], y: &mut [f64]) {
        for (j, yj) in y.iter_mut().enumerate().take(self.n) {
            *yj = (self.col_ptr[j]..self.col_ptr[j + 1]).map(|k| self.values[k] * x[self.row_idx[k]]).sum();
        }
    }

    /// Number of stored entries.
    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }
}

/// The Taylor–Hood Stokes matrix pattern of `mesh` (values zero).
pub fn stokes_pattern(mesh: &TetMesh, th: &TaylorHood) -> CscMatrix {
    let nn = th.nodes;
    let mut adj: Vec<Vec<u32>> = vec![Vec::new(); nn];
    for t in &mesh.tets {
        for &a in t {
            adj[a as usize].extend_from_slice(t);
        }
    }
    adj.par_iter_mut().for_each(|v| {
        v.sort_unstable();
        v.dedup();
    });
    let nv = th.vertices as u32;
    let n = th.len();
    let mut col_ptr = Vec::with_capacity(n + 1);
    let mut row_idx = Vec::new();
    col_ptr.push(0);
    for col in 0..n {
        if col < th.velocity_len() {
            let node = col / 3;
            for &m in &adj[node] {
                row_idx.extend_from_slice(&[th.u(m, 0), th.u(m, 1), th.u(m, 2)]);
            }
            for &m in adj[node].iter().filter(|&&m| m < nv) {
                row_idx.push(th.p(m));
            }
        } else {
            let v = (col - th.velocity_len()) as u32;
            for &m in &adj[v as usize] {
                row_idx.extend_from_slice(&[th.u(m, 0), th.u(m, 1), th.u(m, 2)]);
            }
            row_idx.push(th.p(v));
        }
        col_ptr.push(row_idx.len());
    }
    let nnz = row_idx.len();
    CscMatrix { n, col_ptr, row_idx, values: vec![0.0; nnz] }
}

/// Elements per parallel block: bounds the memory of the element matrices in flight.
const BLOCK: usize = 4096;

/// Assemble the Stokes matrix of viscosity `mu` into `matrix` (which must have the pattern of
/// [`stokes_pattern`]).
pub fn assemble_stokes(mesh: &TetMesh, th: &TaylorHood, mu: f64, rules: &Rules, matrix: &mut CscMatrix) {
    matrix.values.fill(0.0);
    let ntet = mesh.tets.len();
    for start in (0..ntet).step_by(BLOCK) {
        let end = (start + BLOCK).min(ntet);
        let mats: Vec<Box<[f64; 34 * 34]>> = (start..end)
            .into_par_iter()
            .map(|t| {
                let x = mesh.tet_points(t);
                let rule = if mesh.curved[t] { &rules.curved } else { &rules.straight };
                let mut m = Box::new([0.0; 34 * 34]);
                stokes_element(&x, mu, rule, &mut m);
                m
            })
            .collect();
        for (t, m) in (start..end).zip(mats) {
            let dofs = th.element_dofs(&mesh.tets[t]);
            for (j, &cj) in dofs.iter().enumerate() {
                let (a, b) = (matrix.col_ptr[cj], matrix.col_ptr[cj + 1]);
                let rows = &matrix.row_idx[a..b];
                for (i, &ri) in dofs.iter().enumerate() {
                    let v = m[i * 34 + j];
                    if v != 0.0 {
                        let k = rows.binary_search(&ri).expect("pattern covers the element");
                        matrix.values[a + k] += v;
                    }
                }
            }
        }
    }
}
