//! Richardson extrapolation of a three-mesh refinement sequence with a fixed size ratio `r`
//! (docs/verification.md, "The swimmer's mesh convergence").
//!
//! With `f_h = f + C h^p`, three values `f_c, f_s, f_f` at sizes `r^2 h, r h, h` give the observed
//! order and the extrapolated value
//!
//! ```text
//! p = ln((f_c - f_s) / (f_s - f_f)) / ln r,        f = f_f - (f_s - f_f) / (r^p - 1).
//! ```

/// Observed order and extrapolated value of a refinement sequence.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Richardson {
    /// Observed order of convergence `p`.
    pub order: f64,
    /// Extrapolated value `f`.
    pub limit: f64,
}

/// [`Richardson`] of the values on the coarse, middle and fine meshes with size ratio `ratio`
/// (> 1); `None` unless the sequence is monotone with shrinking steps (the only case the formula
/// means anything for).
pub fn extrapolate(coarse: f64, middle: f64, fine: f64, ratio: f64) -> Option<Richardson> {
    let (d1, d2) = (coarse - middle, middle - fine);
    // `ratio` NaN is refused too: the comparison is false.
    let refined = ratio > 1.0;
    if !refined || d2 == 0.0 || d1 * d2 <= 0.0 || d1.abs() <= d2.abs() {
        return None;
    }
    let order = (d1 / d2).ln() / ratio.ln();
    Some(Richardson { order, limit: fine - d2 / (ratio.powf(order) - 1.0) })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_order_and_limit_of_an_exact_power_law() {
        for (p, r) in [(2.0, 1.5), (3.3, 2.0), (1.0, 1.2)] {
            let f = |h: f64| 0.7 - 4.0 * h.powf(p);
            let x = extrapolate(f(0.1 * r * r), f(0.1 * r), f(0.1), r).unwrap();
            assert!((x.order - p).abs() < 1e-9 && (x.limit - 0.7).abs() < 1e-12, "{x:?}");
        }
    }

    #[test]
    fn refuses_sequences_that_are_not_converging() {
        assert_eq!(extrapolate(1.0, 2.0, 1.5, 1.5), None); // oscillating
        assert_eq!(extrapolate(1.0, 1.1, 1.3, 1.5), None); // growing steps
        assert_eq!(extrapolate(1.0, 1.0, 1.0, 1.5), None); // no change
        assert_eq!(extrapolate(1.2, 1.1, 1.05, 1.0), None); // no refinement
    }
}
