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
        // Each column range belongs to one task, which adds its entries element by element in
        // element order: the sums, and so the bits, do not depend on the number of tasks.
        let dofs: Vec<[usize; 34]> = (start..end).map(|t| th.element_dofs(&mesh.tets[t])).collect();
        let CscMatrix { col_ptr, row_idx, values, .. } = &mut *matrix;
        let (col_ptr, row_idx) = (&*col_ptr, &*row_idx);
        column_ranges(col_ptr, values, rayon::current_num_threads()).into_par_iter().for_each(
            |(cols, offset, values)| {
                for (m, dofs) in mats.iter().zip(&dofs) {
                    for (j, &cj) in dofs.iter().enumerate() {
                        if !cols.contains(&cj) {
                            continue;
                        }
                        let (a, b) = (col_ptr[cj], col_ptr[cj + 1]);
                        let rows = &row_idx[a..b];
                        let at =
                            |row: usize| a + rows.binary_search(&row).expect("pattern covers the element") - offset;
                        // A node's three velocity rows are adjacent in every column of the pattern:
                        // one search per node.
                        for node in 0..10 {
                            let v = [0, 1, 2].map(|c| m[(3 * node + c) * 34 + j]);
                            if v != [0.0; 3] {
                                let k = at(dofs[3 * node]);
                                for (c, v) in v.into_iter().enumerate() {
                                    if v != 0.0 {
                                        values[k + c] += v;
                                    }
                                }
                            }
                        }
                        for i in 30..34 {
                            let v = m[i * 34 + j];
                            if v != 0.0 {
                                values[at(dofs[i])] += v;
                            }
                        }
                    }
                }
            },
        );
    }
}

/// Split the columns of a compressed-column matrix (pointers `col_ptr`) into `parts` ranges of
/// about equal numbers of entries: each range, the offset of its first entry and its slice of
/// `values`.
fn column_ranges<'v>(
    col_ptr: &[usize],
    values: &'v mut [f64],
    parts: usize,
) -> Vec<(std::ops::Range<usize>, usize, &'v mut [f64])> {
    let n = col_ptr.len() - 1;
    let nnz = values.len();
    let mut out = Vec::with_capacity(parts);
    let mut rest: &mut [f64] = values;
    let mut first = 0;
    for p in 1..=parts {
        let last = if p == parts { n } else { col_ptr.partition_point(|&e| e < nnz * p / parts).min(n).max(first) };
        let (offset, end) = (col_ptr[first], col_ptr[last]);
        let (mine, tail) = rest.split_at_mut(end - offset);
        out.push((first..last, offset, mine));
        rest = tail;
        first = last;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The scatter splits the columns among the threads, each adding in element order: the
    /// assembled values must not depend on the number of threads, to the bit.
    #[test]
    fn assembled_values_do_not_depend_on_the_thread_count() {
        let mesh = meshing::structured::sphere_in_closed_tube(0.3, 1.0, 4.0, 4, 8).expect("mesh");
        let th = TaylorHood::new(&mesh);
        let assemble = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
            pool.install(|| {
                let mut a = stokes_pattern(&mesh, &th);
                assemble_stokes(&mesh, &th, 1.3, &Rules::default(), &mut a);
                a
            })
        };
        let one = assemble(1);
        assert!(one.values.iter().any(|&v| v != 0.0));
        for threads in [2, 3, 5] {
            let many = assemble(threads);
            assert_eq!(one.col_ptr, many.col_ptr);
            let same = one.values.iter().zip(&many.values).all(|(a, b)| a.to_bits() == b.to_bits());
            assert!(same, "{threads} threads");
        }
    }
}
