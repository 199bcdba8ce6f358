//! Sparse symmetric indefinite solves: faer's supernodal LDL^T with dynamic regularisation
//! (expected pivot signs +1 for velocity rows, -1 for pressure rows), a fill-reducing ordering
//! (METIS nested dissection, see [`super::ordering`], or AMD), the symbolic analysis kept for refactorisations with new values, the numeric
//! factorisation reused for any number of right-hand sides, and iterative refinement against the
//! unregularised matrix until the relative residual is below `1e-12` (checked on every solve).
//!
//! The factor may be stored in single precision ([`FactorPrecision::Single`], mixed-precision
//! iterative refinement): the matrix, the residuals and the solution stay in double precision, so
//! the accuracy is that of the `1e-12` residual either way, while the numeric factorisation takes
//! half the memory and about half the time (its dense kernels are twice as wide in `f32`), at the
//! price of 4-5 refinement steps instead of one (docs/performance.md has the measurements).

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::ldlt::factor::LdltRegularization;
use faer::perm::PermRef;
use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, LdltRef, SymbolicCholesky, SymmetricOrdering};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::traits::ComplexField;
use faer::{Conj, MatMut, Par, Side};

use super::assembly::CscMatrix;

/// Errors of the linear solver.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolverError {
    /// The factorisation failed.
    #[error("sparse LDL^T factorisation failed: {0}")]
    Factorisation(String),
    /// Iterative refinement did not reach the tolerance.
    #[error("linear solve did not converge: relative residual {0:.3e} after refinement")]
    NotConverged(f64),
    /// The swimmer's force and torque balance has no unique solution.
    #[error("the swimmer's force-torque balance is singular (no unique swimming state)")]
    Singular,
}

/// Refinement steps before GMRES takes over, with a double-precision factor.
const REFINEMENT_STEPS: usize = 5;
/// Refinement steps before GMRES takes over, with a single-precision factor (which needs 4-5,
/// measured on B3).
const REFINEMENT_STEPS_SINGLE: usize = 10;

/// Dynamic regularisation of the LDL^T, relative to the matrix' largest entry: a pivot smaller
/// than `REGULARISATION_EPSILON` or of the wrong sign (+1 velocity, -1 pressure) is replaced by
/// `sign * REGULARISATION_DELTA`. Such pivots can occur where nested dissection eliminates a
/// pressure before the velocities it couples to (the pressure-pressure block is zero), and the
/// replacement perturbs the factorised matrix by `delta` there; iterative refinement against the
/// unperturbed matrix removes that error at the rate `|A^{-1} E|`. Measured on B3 (coarse, 269 294
/// free DOFs; `helisim -v run cases/channel1-center/B3.toml --preset coarse`):
/// `delta = 1e-8` needs 4-6 refinement steps and GMRES per right-hand side (solve 4.9 s),
/// `1e-10` 1-2 steps (2.1 s), `1e-12` (with `epsilon = 1e-14`) and `1e-13` one step, residual
/// 3e-15 (1.4 s); `1e-6` 23-29 steps (33.5 s). The pivots' growth `1 / delta` stays far from
/// spoiling the factor at `1e-12` (the residual after one step is at the round-off level), and
/// GMRES preconditioned by the factor remains the fallback should a matrix need it.
const REGULARISATION_DELTA: f64 = 1e-12;
/// See [`REGULARISATION_DELTA`].
const REGULARISATION_EPSILON: f64 = 1e-14;
/// [`REGULARISATION_DELTA`] for a single-precision factor, whose pivots carry errors of about
/// `1e-7` relative anyway. Measured on B3 (tail size 0.06, 444 871 free DOFs; refinement steps per
/// unit problem): `delta = 1e-6` 54-74 (most of them GMRES), `1e-8` 7-9, `1e-9` 4-5, `1e-10` 10-11
/// (each with `epsilon = delta / 10` or `/ 100`); `epsilon = 1e-13` stops the factorisation at an
/// exactly zero pivot.
const REGULARISATION_DELTA_SINGLE: f64 = 1e-9;
/// See [`REGULARISATION_DELTA_SINGLE`].
const REGULARISATION_EPSILON_SINGLE: f64 = 1e-10;

/// The floating-point type the numeric factor is stored and applied in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FactorPrecision {
    /// `f64` throughout: one refinement step settles the mobility problems.
    Double,
    /// `f32` factor, `f64` matrix, residuals and solution (mixed-precision refinement): half the
    /// factor's memory and time (B3, 306 M entries in L: numeric factorisation 19.6 s -> 9.2 s,
    /// peak memory 5.1 -> 3.9 GB), 4-5 refinement steps.
    #[default]
    Single,
}

/// The numeric factor's values in the chosen precision.
enum FactorValues {
    Double(Vec<f64>),
    Single(Vec<f32>),
}

/// Whether to log the factorisation's phases and size and each solve's refinement steps
/// (`log` at the debug level, `helisim -v`; docs/performance.md).
pub(crate) fn solve_debug() -> bool {
    log::log_enabled!(log::Level::Debug)
}

/// Whether to also time a second numeric factorisation into the same memory (`log` at the trace
/// level, `helisim -vv`). The first one includes the page faults of the factor's first touch,
/// which on a virtual machine whose host has reclaimed its free memory cost more than the
/// arithmetic (docs/performance.md, "First touch of memory").
fn solve_debug_refactor() -> bool {
    log::log_enabled!(log::Level::Trace)
}

/// Statistics of one solve.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SolveStats {
    /// Final relative residual `|b - A x| / |b|`.
    pub residual: f64,
    /// Refinement steps taken.
    pub refinements: usize,
}

/// The lower triangle of a symmetric block of an assembled matrix, in compressed columns, with
/// each entry's position in the assembled matrix' values (so that new values can be taken from a
/// reassembly of the same pattern).
pub struct LowerBlock {
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    take: Vec<usize>,
    values: Vec<f64>,
}

impl LowerBlock {
    /// The lower triangle of the block of `a` (full symmetric storage) whose rows and columns are
    /// `free` (`free_index[free[k]] = k`, `usize::MAX` for the others).
    pub fn of_block(a: &CscMatrix, free: &[usize], free_index: &[usize]) -> Self {
        let n = free.len();
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::new();
        let mut take = Vec::new();
        col_ptr.push(0);
        for (j, &col) in free.iter().enumerate() {
            for k in a.col_ptr[col]..a.col_ptr[col + 1] {
                let i = free_index[a.row_idx[k]];
                if i != usize::MAX && i >= j {
                    row_idx.push(i);
                    take.push(k);
                }
            }
            col_ptr.push(row_idx.len());
        }
        let values = take.iter().map(|&k| a.values[k]).collect();
        Self { col_ptr, row_idx, take, values }
    }

    /// The dimension of the block.
    pub fn dim(&self) -> usize {
        self.col_ptr.len() - 1
    }

    /// The stored entries `(row, column, value)`, `row >= column`.
    pub fn entries(&self) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
        (0..self.dim()).flat_map(move |j| {
            (self.col_ptr[j]..self.col_ptr[j + 1]).map(move |k| (self.row_idx[k], j, self.values[k]))
        })
    }

    /// `y = A x` for the symmetric block `A`, both triangles from the stored lower one.
    pub fn mul(&self, x: &[f64], y: &mut [f64]) {
        y.fill(0.0);
        for (j, &xj) in x.iter().enumerate().take(self.dim()) {
            let mut yj = 0.0;
            for k in self.col_ptr[j]..self.col_ptr[j + 1] {
                let (i, v) = (self.row_idx[k], self.values[k]);
                if i == j {
                    yj += v * xj;
                } else {
                    y[i] += v * xj;
                    yj += v * x[i];
                }
            }
            y[j] += yj;
        }
    }
}

/// A factorised symmetric matrix (its lower triangle is what is factorised, and is kept in `f64`
/// for the refinement).
pub struct Ldlt {
    lower: LowerBlock,
    symbolic: SymbolicCholesky<usize>,
    l_values: FactorValues,
    signs: Vec<i8>,
}

/// faer's numeric LDL^T of `mat` into `l` with the sign-based regularisation `[delta, epsilon]`.
fn factorize<T: ComplexField<Real = T>>(
    symbolic: &SymbolicCholesky<usize>,
    l: &mut [T],
    mat: SparseColMatRef<'_, usize, T>,
    signs: &[i8],
    [delta, epsilon]: [T; 2],
    par: Par,
) -> Result<(), SolverError> {
    let reg = LdltRegularization {
        dynamic_regularization_signs: Some(signs),
        dynamic_regularization_delta: delta,
        dynamic_regularization_epsilon: epsilon,
    };
    let mut mem = MemBuffer::new(symbolic.factorize_numeric_ldlt_scratch::<T>(par, Default::default()));
    symbolic
        .factorize_numeric_ldlt(l, mat, Side::Lower, reg, par, MemStack::new(&mut mem), Default::default())
        .map_err(|e| SolverError::Factorisation(format!("{e:?}")))?;
    Ok(())
}

/// Apply the factor `l` to the `k` columns of `rhs` (`n` rows each) in place.
fn solve_in_place<T: ComplexField>(
    symbolic: &SymbolicCholesky<usize>,
    l: &[T],
    rhs: &mut [T],
    n: usize,
    k: usize,
    par: Par,
) {
    let ldlt = LdltRef::<'_, usize, T>::new(symbolic, l);
    let mut mem = MemBuffer::new(symbolic.solve_in_place_scratch::<T>(k, par));
    let m = MatMut::from_column_major_slice_mut(rhs, n, k);
    ldlt.solve_in_place_with_conj(Conj::No, m, par, MemStack::new(&mut mem));
}

impl Ldlt {
    /// Symbolic analysis of the pattern of `a` (full symmetric storage) and numeric
    /// factorisation of its values; `signs[i]` is the expected sign of pivot `i`; `order`
    /// (`order[new] = old`) a fill-reducing permutation, or `None` for faer's AMD; `precision`
    /// that of the stored factor.
    pub fn new(
        a: &CscMatrix,
        signs: Vec<i8>,
        order: Option<Vec<usize>>,
        precision: FactorPrecision,
    ) -> Result<Self, SolverError> {
        let all: Vec<usize> = (0..a.n).collect();
        Self::of_block(a, &all, &all, signs, order, precision)
    }

    /// As [`Self::new`], for the block of `a` (full symmetric storage) whose rows and columns are
    /// `free` (`free_index[free[k]] = k`, `usize::MAX` for the others). The factor keeps the
    /// block's lower triangle in `f64` for the refinement, so the caller needs no copy of the
    /// block.
    pub fn of_block(
        a: &CscMatrix,
        free: &[usize],
        free_index: &[usize],
        signs: Vec<i8>,
        order: Option<Vec<usize>>,
        precision: FactorPrecision,
    ) -> Result<Self, SolverError> {
        Self::factor(LowerBlock::of_block(a, free, free_index), signs, order, precision)
    }

    /// Symbolic analysis and numeric factorisation of `lower` (see [`Self::new`] for the other
    /// arguments). The assembled matrix `lower` came from need not be alive meanwhile: on B3 it was
    /// 0.8 GB of the 3.2 GB peak while it lived beside the factor.
    pub fn factor(
        lower: LowerBlock,
        signs: Vec<i8>,
        order: Option<Vec<usize>>,
        precision: FactorPrecision,
    ) -> Result<Self, SolverError> {
        let n = lower.dim();
        let sym = SymbolicSparseColMatRef::new_checked(n, n, &lower.col_ptr, None, &lower.row_idx);
        let symbolic = match order {
            Some(fwd) => {
                let mut inv = vec![0usize; fwd.len()];
                for (new, &old) in fwd.iter().enumerate() {
                    inv[old] = new;
                }
                let perm = PermRef::new_checked(&fwd, &inv, n);
                factorize_symbolic_cholesky(sym, Side::Lower, SymmetricOrdering::Custom(perm), Default::default())
            }
            None => factorize_symbolic_cholesky(sym, Side::Lower, SymmetricOrdering::Amd, Default::default()),
        }
        .map_err(|e| SolverError::Factorisation(format!("{e:?}")))?;
        let l_values = match precision {
            FactorPrecision::Double => FactorValues::Double(vec![0.0; symbolic.len_val()]),
            FactorPrecision::Single => FactorValues::Single(vec![0.0; symbolic.len_val()]),
        };
        if solve_debug() {
            log::debug!("symbolic: n {n} nnz(A lower) {} nnz(L) {}", lower.row_idx.len(), symbolic.len_val());
        }
        let mut s = Self { lower, symbolic, l_values, signs };
        let t = std::time::Instant::now();
        s.numeric()?;
        if solve_debug() {
            log::debug!("numeric {:.2} s", t.elapsed().as_secs_f64());
        }
        if solve_debug_refactor() {
            let t = std::time::Instant::now();
            s.numeric()?;
            log::trace!("numeric again, into touched memory: {:.2} s", t.elapsed().as_secs_f64());
        }
        Ok(s)
    }

    /// The factorised matrix (unregularised, `f64`).
    pub fn matrix(&self) -> &LowerBlock {
        &self.lower
    }

    /// Numeric refactorisation with the values of `a` (the matrix this factor was made from, same
    /// pattern, new values), reusing the symbolic analysis.
    pub fn refactor(&mut self, a: &CscMatrix) -> Result<(), SolverError> {
        for (v, &k) in self.lower.values.iter_mut().zip(&self.lower.take) {
            *v = a.values[k];
        }
        self.numeric()
    }

    /// The numeric factorisation of the current values.
    fn numeric(&mut self) -> Result<(), SolverError> {
        let lower = &self.lower;
        let scale = lower.values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let n = lower.dim();
        let sym = SymbolicSparseColMatRef::new_checked(n, n, &lower.col_ptr, None, &lower.row_idx);
        let par = Par::rayon(0);
        // faer's sparse LDL^T returns a view of the factor (not the count of regularised pivots);
        // the refinement against the unregularised matrix in `solve` guards the accuracy.
        match &mut self.l_values {
            FactorValues::Double(l) => factorize(
                &self.symbolic,
                l,
                SparseColMatRef::new(sym, &lower.values),
                &self.signs,
                [REGULARISATION_DELTA * scale, REGULARISATION_EPSILON * scale],
                par,
            )?,
            FactorValues::Single(l) => {
                let values: Vec<f32> = lower.values.iter().map(|&v| v as f32).collect();
                let reg = [REGULARISATION_DELTA_SINGLE * scale, REGULARISATION_EPSILON_SINGLE * scale];
                factorize(
                    &self.symbolic,
                    l,
                    SparseColMatRef::new(sym, &values),
                    &self.signs,
                    reg.map(|v| v as f32),
                    par,
                )?
            }
        }
        super::vector_state::clear_upper_vector_registers();
        Ok(())
    }

    /// Replace `rhs` by `L^{-T} D^{-1} L^{-1} rhs` (one application of the factorisation, no
    /// refinement).
    pub fn apply_inverse(&self, rhs: &mut [f64]) {
        self.apply_inverse_block(rhs, 1);
    }

    /// [`Self::apply_inverse`] on `k` right-hand sides stored column after column in `rhs`: the
    /// triangular solves read the factor once for all of them, which is most of their cost.
    pub fn apply_inverse_block(&self, rhs: &mut [f64], k: usize) {
        let n = rhs.len() / k.max(1);
        let par = Par::rayon(0);
        match &self.l_values {
            FactorValues::Double(l) => solve_in_place(&self.symbolic, l, rhs, n, k, par),
            FactorValues::Single(l) => {
                // The residuals being corrected are small but far above f32's underflow.
                let mut single: Vec<f32> = rhs.iter().map(|&v| v as f32).collect();
                // A solve reads the whole factor once per call, whatever the number of columns.
                // Two single-thread calls on half the columns each, side by side, beat one
                // two-thread call on all of them: B3 standard's three solves 5.2-5.4 s ->
                // 3.9-4.3 s on 2 threads (docs/performance.md). The bits of the result change
                // (U* by 1.4e-15 relative), not its accuracy: refinement runs to the same residual.
                if k >= 2 && rayon::current_num_threads() >= 2 {
                    let ka = k.div_ceil(2);
                    let (a, b) = single.split_at_mut(ka * n);
                    rayon::join(
                        || solve_in_place(&self.symbolic, l, a, n, ka, Par::Seq),
                        || solve_in_place(&self.symbolic, l, b, n, k - ka, Par::Seq),
                    );
                } else {
                    solve_in_place(&self.symbolic, l, &mut single, n, k, par);
                }
                for (d, &x) in rhs.iter_mut().zip(&single) {
                    *d = f64::from(x);
                }
            }
        }
        super::vector_state::clear_upper_vector_registers();
    }

    /// The dimension of the factorised matrix.
    pub fn dim(&self) -> usize {
        self.lower.dim()
    }

    /// `y = A x` with the factorised matrix `A` (unregularised, `f64`).
    pub fn mul(&self, x: &[f64], y: &mut [f64]) {
        self.lower.mul(x, y)
    }

    /// Solve `A x = b` with iterative refinement against the factorised matrix `A`.
    pub fn solve(&self, b: &[f64]) -> Result<(Vec<f64>, SolveStats), SolverError> {
        let mut out = self.solve_many(&[b])?;
        Ok(out.pop().expect("one right-hand side"))
    }

    /// Solve `A x = b` for several right-hand sides at once: the factorisation is applied to all
    /// unconverged ones together (see [`Self::apply_inverse_block`]), with iterative refinement
    /// against `A` and, for a right-hand side that refinement has not settled, GMRES.
    pub fn solve_many(&self, bs: &[&[f64]]) -> Result<Vec<(Vec<f64>, SolveStats)>, SolverError> {
        let n = self.dim();
        let norms: Vec<f64> = bs.iter().map(|b| b.iter().map(|v| v * v).sum::<f64>().sqrt()).collect();
        let mut xs: Vec<Vec<f64>> = bs.iter().map(|b| vec![0.0; b.len()]).collect();
        let mut stats = vec![SolveStats::default(); bs.len()];
        // Right-hand sides still to be corrected, and (in `block`) their current residuals.
        let mut active: Vec<usize> = (0..bs.len()).filter(|&i| norms[i] > 0.0).collect();
        let mut block: Vec<f64> = active.iter().flat_map(|&i| bs[i].iter().copied()).collect();
        let mut r = vec![0.0; n];
        // The first application and a few refinement steps settle most systems; where the
        // regularised factorisation is a poorer approximation, GMRES preconditioned by it converges
        // in fewer solves than continued fixed-point refinement.
        let steps = match self.l_values {
            FactorValues::Double(_) => REFINEMENT_STEPS,
            FactorValues::Single(_) => REFINEMENT_STEPS_SINGLE,
        };
        for step in 0..=steps {
            let last = step == steps;
            if active.is_empty() {
                break;
            }
            self.apply_inverse_block(&mut block, active.len());
            let mut next = Vec::new();
            let mut next_block = Vec::new();
            for (c, &i) in active.iter().enumerate() {
                for (xi, di) in xs[i].iter_mut().zip(&block[c * n..(c + 1) * n]) {
                    *xi += di;
                }
                self.mul(&xs[i], &mut r);
                for (ri, bi) in r.iter_mut().zip(bs[i]) {
                    *ri = bi - *ri;
                }
                let rn = r.iter().map(|v| v * v).sum::<f64>().sqrt() / norms[i];
                stats[i] = SolveStats { residual: rn, refinements: step };
                if rn >= 1e-12 && !last {
                    next.push(i);
                    next_block.extend_from_slice(&r);
                }
            }
            active = next;
            block = next_block;
        }
        // The fixed point converges linearly and stalls where the regularised factorisation is far
        // from `a` (poorly shaped elements); GMRES preconditioned by it does not.
        let unsettled: Vec<usize> = (0..bs.len()).filter(|&i| stats[i].residual >= 1e-12).collect();
        for i in unsettled {
            let out = super::krylov::gmres(
                |v, y| self.mul(v, y),
                |v| self.apply_inverse(v),
                bs[i],
                &mut xs[i],
                1e-12,
                300,
                30,
            );
            stats[i] = SolveStats { residual: out.residual, refinements: stats[i].refinements + out.iterations };
            if out.residual >= 1e-9 {
                return Err(SolverError::NotConverged(out.residual));
            }
        }
        if solve_debug() {
            log::debug!("solve_many: {stats:?}");
        }
        Ok(xs.into_iter().zip(stats).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A symmetric saddle-point matrix in full storage: a 4x4 SPD velocity block coupled to one
    /// pressure row with a zero diagonal, the pattern of a Stokes system.
    fn saddle() -> CscMatrix {
        let dense = [
            [4.0, 1.0, 0.0, 0.5, 1.0],
            [1.0, 3.0, 1.0, 0.0, -1.0],
            [0.0, 1.0, 5.0, 1.0, 2.0],
            [0.5, 0.0, 1.0, 2.0, 1.0],
            [1.0, -1.0, 2.0, 1.0, 0.0],
        ];
        let mut m = CscMatrix { n: 5, col_ptr: vec![0], row_idx: vec![], values: vec![] };
        for j in 0..5 {
            for (i, row) in dense.iter().enumerate() {
                if row[j] != 0.0 || i == j {
                    m.row_idx.push(i);
                    m.values.push(row[j]);
                }
            }
            m.col_ptr.push(m.row_idx.len());
        }
        m
    }

    #[test]
    fn block_factor_multiplies_and_solves_with_the_free_block_only() {
        let a = saddle();
        // Row and column 1 are eliminated (a Dirichlet DOF).
        let free = [0, 2, 3, 4];
        let mut free_index = vec![usize::MAX; 5];
        for (k, &i) in free.iter().enumerate() {
            free_index[i] = k;
        }
        for precision in [FactorPrecision::Double, FactorPrecision::Single] {
            let ldlt = Ldlt::of_block(&a, &free, &free_index, vec![1, 1, 1, -1], None, precision).unwrap();
            assert_eq!(ldlt.dim(), 4);
            let x = [1.0, -2.0, 0.5, 3.0];
            let mut y = [0.0; 4];
            ldlt.mul(&x, &mut y);
            let mut full_x = [0.0; 5];
            for (k, &i) in free.iter().enumerate() {
                full_x[i] = x[k];
            }
            let mut full_y = [0.0; 5];
            a.mul(&full_x, &mut full_y);
            for (k, &i) in free.iter().enumerate() {
                assert!((y[k] - full_y[i]).abs() < 1e-14, "{precision:?}: row {k}");
            }
            let (sol, stats) = ldlt.solve(&y).unwrap();
            assert!(stats.residual < 1e-12, "{precision:?}: {stats:?}");
            for (s, e) in sol.iter().zip(&x) {
                assert!((s - e).abs() < 1e-11, "{precision:?}: {sol:?}");
            }
        }
    }
}
