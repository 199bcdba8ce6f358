//! One-dimensional quadrature used by the resistive-force-theory integrals.

#[allow(clippy::excessive_precision)]
/// Nodes and weights of the 8-point Gauss-Legendre rule on [-1, 1].
const GL8: [(f64, f64); 8] = [
    (-0.960_289_856_497_536_3, 0.101_228_536_290_376_3),
    (-0.796_666_477_413_626_7, 0.222_381_034_453_374_5),
    (-0.525_532_409_916_329_0, 0.313_706_645_877_887_3),
    (-0.183_434_642_495_649_8, 0.362_683_783_378_362_0),
    (0.183_434_642_495_649_8, 0.362_683_783_378_362_0),
    (0.525_532_409_916_329_0, 0.313_706_645_877_887_3),
    (0.796_666_477_413_626_7, 0.222_381_034_453_374_5),
    (0.960_289_856_497_536_3, 0.101_228_536_290_376_3),
];

/// `panels` equal panels of 8-point Gauss-Legendre on `[a, b]` (error O(h^16) per panel for
/// smooth integrands).
pub fn gauss_legendre(a: f64, b: f64, panels: usize, mut f: impl FnMut(f64) -> f64) -> f64 {
    let h = (b - a) / panels as f64;
    let mut sum = 0.0;
    for p in 0..panels {
        let mid = a + (p as f64 + 0.5) * h;
        for (x, w) in GL8 {
            sum += w * f(mid + 0.5 * h * x);
        }
    }
    0.5 * h * sum
}

/// Visit the nodes and weights of [`gauss_legendre`] instead of summing a scalar, for integrands
/// that are matrices.
pub fn gauss_legendre_nodes(a: f64, b: f64, panels: usize, mut visit: impl FnMut(f64, f64)) {
    let h = (b - a) / panels as f64;
    for p in 0..panels {
        let mid = a + (p as f64 + 0.5) * h;
        for (x, w) in GL8 {
            visit(mid + 0.5 * h * x, 0.5 * h * w);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integrates_polynomials_of_degree_15_exactly() {
        let exact = 1.0 / 16.0;
        let q = gauss_legendre(0.0, 1.0, 1, |x| x.powi(15));
        assert!((q - exact).abs() < 1e-15);
    }

    #[test]
    fn integrates_a_smooth_function() {
        let q = gauss_legendre(0.0, std::f64::consts::PI, 4, f64::sin);
        assert!((q - 2.0).abs() < 1e-13);
    }
}
