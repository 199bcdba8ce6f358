//! Restarted GMRES with right preconditioning, for the systems a factorisation only
//! approximates: the symmetric saddle-point matrix after a regularised LDL^T (see
//! [`super::solver`]) and the non-symmetric Navier–Stokes steps of the ALE solver, which are
//! preconditioned by the factorisation of an earlier step's symmetric part.
//!
//! With `M^{-1}` the preconditioner, GMRES minimises `|b - A M^{-1} y|` over the Krylov space of
//! `A M^{-1}` and returns `x = x0 + M^{-1} y`: the residual it reports is the true residual of
//! `A x = b` (right preconditioning does not change the norm being minimised).

/// Outcome of a GMRES run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GmresOutcome {
    /// Final relative residual `|b - A x| / |b|`.
    pub residual: f64,
    /// Iterations (one preconditioner application and one product each).
    pub iterations: usize,
}

fn dot(u: &[f64], v: &[f64]) -> f64 {
    u.iter().zip(v).map(|(a, b)| a * b).sum()
}

/// GMRES(`restart`) for `A x = b` from the initial guess in `x`, with `apply(v, out)` computing
/// `out = A v` and `precondition(v)` replacing `v` by `M^{-1} v`. Stops at relative residual
/// `tol` or after `max_iter` iterations.
pub fn gmres(
    apply: impl Fn(&[f64], &mut [f64]),
    precondition: impl Fn(&mut [f64]),
    b: &[f64],
    x: &mut [f64],
    tol: f64,
    max_iter: usize,
    restart: usize,
) -> GmresOutcome {
    let n = b.len();
    let bn = dot(b, b).sqrt();
    if bn == 0.0 {
        x.fill(0.0);
        return GmresOutcome { residual: 0.0, iterations: 0 };
    }
    let mut total = 0;
    let mut r = vec![0.0; n];
    loop {
        apply(x, &mut r);
        for (ri, bi) in r.iter_mut().zip(b) {
            *ri = bi - *ri;
        }
        let beta = dot(&r, &r).sqrt();
        if beta / bn < tol || total >= max_iter {
            return GmresOutcome { residual: beta / bn, iterations: total };
        }
        let mut v: Vec<Vec<f64>> = vec![r.iter().map(|ri| ri / beta).collect()];
        let mut z: Vec<Vec<f64>> = Vec::new();
        let mut h = vec![vec![0.0; restart]; restart + 1];
        let (mut cs, mut sn) = (vec![0.0; restart], vec![0.0; restart]);
        let mut g = vec![0.0; restart + 1];
        g[0] = beta;
        let mut k = 0;
        while k < restart && total < max_iter {
            let mut zk = v[k].clone();
            precondition(&mut zk);
            let mut w = vec![0.0; n];
            apply(&zk, &mut w);
            z.push(zk);
            // Modified Gram-Schmidt.
            for (i, vi) in v.iter().enumerate() {
                h[i][k] = dot(&w, vi);
                for (wj, vj) in w.iter_mut().zip(vi) {
                    *wj -= h[i][k] * vj;
                }
            }
            h[k + 1][k] = dot(&w, &w).sqrt();
            for i in 0..k {
                let t = cs[i] * h[i][k] + sn[i] * h[i + 1][k];
                h[i + 1][k] = -sn[i] * h[i][k] + cs[i] * h[i + 1][k];
                h[i][k] = t;
            }
            let d = h[k][k].hypot(h[k + 1][k]);
            cs[k] = h[k][k] / d;
            sn[k] = h[k + 1][k] / d;
            h[k][k] = d;
            g[k + 1] = -sn[k] * g[k];
            g[k] *= cs[k];
            let wn = h[k + 1][k];
            k += 1;
            total += 1;
            if g[k].abs() / bn < tol || wn == 0.0 {
                break;
            }
            v.push(w.iter().map(|wi| wi / wn).collect());
        }
        // Back substitution and x += Z y.
        let mut y = vec![0.0; k];
        for i in (0..k).rev() {
            let s: f64 = (i + 1..k).map(|j| h[i][j] * y[j]).sum();
            y[i] = (g[i] - s) / h[i][i];
        }
        for (j, yj) in y.iter().enumerate() {
            for (xi, zi) in x.iter_mut().zip(&z[j]) {
                *xi += yj * zi;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_nonsymmetric_system_with_a_rough_preconditioner() {
        // Tridiagonal, non-symmetric, diagonally dominant; Jacobi preconditioner.
        let n = 200;
        let apply = |v: &[f64], out: &mut [f64]| {
            for i in 0..n {
                let mut s = 4.0 * v[i];
                if i > 0 {
                    s -= 1.5 * v[i - 1];
                }
                if i + 1 < n {
                    s -= 0.5 * v[i + 1];
                }
                out[i] = s;
            }
        };
        let b: Vec<f64> = (0..n).map(|i| ((i as f64) * 0.37).sin()).collect();
        let mut x = vec![0.0; n];
        let out = gmres(apply, |v: &mut [f64]| v.iter_mut().for_each(|x| *x /= 4.0), &b, &mut x, 1e-12, 500, 20);
        assert!(out.residual < 1e-12, "{out:?}");
        let mut ax = vec![0.0; n];
        apply(&x, &mut ax);
        let err = ax.iter().zip(&b).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(err < 1e-10, "{err}");
    }
}
