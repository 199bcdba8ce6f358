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
/// free DOFs; `HELISIM_SOLVE_DEBUG=1 helisim run cases/channel1-center/B3.toml --preset coarse`):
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

/// `HELISIM_SOLVE_DEBUG` set: print the factorisation's phases and size and each solve's
/// refinement steps to stderr (docs/performance.md).
pub(crate) fn solve_debug() -> bool {
    std::env::var_os("HELISIM_SOLVE_DEBUG").is_some()
}

/// Statistics of one solve.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SolveStats {
    /// Final relative residual `|b - A x| / |b|`.
    pub residual: f64,
    /// Refinement steps taken.
    pub refinements: usize,
}

/// A factorised symmetric matrix (its lower triangle is what is factorised).
pub struct Ldlt {
    lower_col_ptr: Vec<usize>,
    lower_row_idx: Vec<usize>,
    /// For each lower entry, its position in the full matrix' values.
    lower_take: Vec<usize>,
    lower_values: Vec<f64>,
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
        let mut col_ptr = Vec::with_capacity(a.n + 1);
        let mut row_idx = Vec::new();
        let mut take = Vec::new();
        col_ptr.push(0);
        for j in 0..a.n {
            for k in a.col_ptr[j]..a.col_ptr[j + 1] {
                if a.row_idx[k] >= j {
                    row_idx.push(a.row_idx[k]);
                    take.push(k);
                }
            }
            col_ptr.push(row_idx.len());
        }
        let sym = SymbolicSparseColMatRef::new_checked(a.n, a.n, &col_ptr, None, &row_idx);
        let symbolic = match order {
            Some(fwd) => {
                let mut inv = vec![0usize; fwd.len()];
                for (new, &old) in fwd.iter().enumerate() {
                    inv[old] = new;
                }
                let perm = PermRef::new_checked(&fwd, &inv, a.n);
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
            eprintln!("symbolic: n {} nnz(A lower) {} nnz(L) {}", a.n, row_idx.len(), symbolic.len_val());
        }
        let mut s = Self {
            lower_values: vec![0.0; row_idx.len()],
            lower_col_ptr: col_ptr,
            lower_row_idx: row_idx,
            lower_take: take,
            symbolic,
            l_values,
            signs,
        };
        let t = std::time::Instant::now();
        s.refactor(a)?;
        if solve_debug() {
            eprintln!("numeric {:.2} s", t.elapsed().as_secs_f64());
        }
        Ok(s)
    }

    /// Numeric refactorisation with the values of `a` (same pattern), reusing the symbolic
    /// analysis.
    pub fn refactor(&mut self, a: &CscMatrix) -> Result<(), SolverError> {
        for (v, &k) in self.lower_values.iter_mut().zip(&self.lower_take) {
            *v = a.values[k];
        }
        let scale = a.values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let n = a.n;
        let sym = SymbolicSparseColMatRef::new_checked(n, n, &self.lower_col_ptr, None, &self.lower_row_idx);
        let par = Par::rayon(0);
        // faer's sparse LDL^T returns a view of the factor (not the count of regularised pivots);
        // the refinement against the unregularised matrix in `solve` guards the accuracy.
        match &mut self.l_values {
            FactorValues::Double(l) => factorize(
                &self.symbolic,
                l,
                SparseColMatRef::new(sym, &self.lower_values),
                &self.signs,
                [REGULARISATION_DELTA * scale, REGULARISATION_EPSILON * scale],
                par,
            )?,
            FactorValues::Single(l) => {
                let values: Vec<f32> = self.lower_values.iter().map(|&v| v as f32).collect();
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
                solve_in_place(&self.symbolic, l, &mut single, n, k, par);
                for (d, &x) in rhs.iter_mut().zip(&single) {
                    *d = f64::from(x);
                }
            }
        }
        super::vector_state::clear_upper_vector_registers();
    }

    /// Solve `a x = b` with iterative refinement against `a` (the matrix that was factorised).
    pub fn solve(&self, a: &CscMatrix, b: &[f64]) -> Result<(Vec<f64>, SolveStats), SolverError> {
        let mut out = self.solve_many(a, &[b])?;
        Ok(out.pop().expect("one right-hand side"))
    }

    /// Solve `a x = b` for several right-hand sides at once: the factorisation is applied to all
    /// unconverged ones together (see [`Self::apply_inverse_block`]), with iterative refinement
    /// against `a` and, for a right-hand side that refinement has not settled, GMRES.
    pub fn solve_many(&self, a: &CscMatrix, bs: &[&[f64]]) -> Result<Vec<(Vec<f64>, SolveStats)>, SolverError> {
        let n = a.n;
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
                a.mul(&xs[i], &mut r);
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
            let out =
                super::krylov::gmres(|v, y| a.mul(v, y), |v| self.apply_inverse(v), bs[i], &mut xs[i], 1e-12, 300, 30);
            stats[i] = SolveStats { residual: out.residual, refinements: stats[i].refinements + out.iterations };
            if out.residual >= 1e-9 {
                return Err(SolverError::NotConverged(out.residual));
            }
        }
        if solve_debug() {
            eprintln!("solve_many: {stats:?}");
        }
        Ok(xs.into_iter().zip(stats).collect())
    }
}
