//! Quadrature on the reference tetrahedron and triangle.
//!
//! Grundmann–Möller rules (Grundmann & Möller 1978) of degree `2s + 1` on the `n`-simplex:
//!
//! ```text
//! int_T f = |T| n! sum_{i=0}^{s} (-1)^i 2^{-2s} (d+n-2i)^d / (i! (d+n-i)!)
//!                  sum_{|beta| = s-i} f( (2 beta_j + 1) / (d + n - 2i) ),   d = 2s + 1,
//! ```
//!
//! the inner sum over the compositions `beta` of `s - i` into `n + 1` parts, the points given in
//! barycentric coordinates. They have some negative weights, but are exact to their degree and
//! simple to generate for any degree. The 4-point degree-2 rule (Keast) is used where it suffices:
//! stiffness and divergence blocks on straight Taylor–Hood elements.

/// One-dimensional Gauss-Legendre quadrature (used along the tail centre line).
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

/// A quadrature rule: reference points and weights (the weights sum to the reference volume).
#[derive(Debug, Clone, PartialEq)]
pub struct Rule<const D: usize> {
    /// Points in reference coordinates.
    pub points: Vec<[f64; D]>,
    /// Weights.
    pub weights: Vec<f64>,
}

fn factorial(n: usize) -> f64 {
    (1..=n).map(|k| k as f64).product()
}

fn compositions(total: usize, parts: usize, out: &mut Vec<Vec<usize>>, cur: &mut Vec<usize>) {
    if parts == 1 {
        cur.push(total);
        out.push(cur.clone());
        cur.pop();
        return;
    }
    for k in (0..=total).rev() {
        cur.push(k);
        compositions(total - k, parts - 1, out, cur);
        cur.pop();
    }
}

fn grundmann_moller(n: usize, s: usize) -> (Vec<Vec<f64>>, Vec<f64>) {
    let d = 2 * s + 1;
    let mut pts = Vec::new();
    let mut wts = Vec::new();
    let ref_volume = 1.0 / factorial(n);
    for i in 0..=s {
        let denom = (d + n - 2 * i) as f64;
        let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
        let w = sign * 2f64.powi(-(2 * s as i32)) * denom.powi(d as i32) / (factorial(i) * factorial(d + n - i))
            * factorial(n)
            * ref_volume;
        let mut comps = Vec::new();
        compositions(s - i, n + 1, &mut comps, &mut Vec::new());
        for beta in comps {
            let bary: Vec<f64> = beta.iter().map(|&b| (2 * b + 1) as f64 / denom).collect();
            pts.push(bary);
            wts.push(w);
        }
    }
    (pts, wts)
}

/// Tetrahedron rule of degree `2s + 1` (Grundmann–Möller); reference volume 1/6.
pub fn tet_gm(s: usize) -> Rule<3> {
    let (p, w) = grundmann_moller(3, s);
    Rule { points: p.iter().map(|b| [b[1], b[2], b[3]]).collect(), weights: w }
}

/// Triangle rule of degree `2s + 1` (Grundmann–Möller); reference area 1/2.
pub fn tri_gm(s: usize) -> Rule<2> {
    let (p, w) = grundmann_moller(2, s);
    Rule { points: p.iter().map(|b| [b[1], b[2]]).collect(), weights: w }
}

/// The 4-point tetrahedron rule of degree 2.
pub fn tet_degree2() -> Rule<3> {
    let a = 0.585_410_196_624_968_5;
    let b = 0.138_196_601_125_010_5;
    Rule { points: vec![[b, b, b], [a, b, b], [b, a, b], [b, b, a]], weights: vec![1.0 / 24.0; 4] }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// int over the reference tet of x^a y^b z^c = a! b! c! / (a+b+c+3)!.
    fn exact3(a: usize, b: usize, c: usize) -> f64 {
        factorial(a) * factorial(b) * factorial(c) / factorial(a + b + c + 3)
    }

    #[test]
    fn gauss_legendre_integrates_polynomials_of_degree_15_exactly() {
        let q = gauss_legendre(0.0, 1.0, 1, |x| x.powi(15));
        assert!((q - 1.0 / 16.0).abs() < 1e-15);
        let q = gauss_legendre(0.0, std::f64::consts::PI, 4, f64::sin);
        assert!((q - 2.0).abs() < 1e-13);
    }

    #[test]
    fn tet_rules_are_exact_to_their_degree() {
        for (rule, deg) in [(tet_degree2(), 2), (tet_gm(1), 3), (tet_gm(2), 5), (tet_gm(3), 7)] {
            for a in 0..=deg {
                for b in 0..=deg - a {
                    for c in 0..=deg - a - b {
                        let q: f64 = rule
                            .points
                            .iter()
                            .zip(&rule.weights)
                            .map(|(p, w)| w * p[0].powi(a as i32) * p[1].powi(b as i32) * p[2].powi(c as i32))
                            .sum();
                        assert!((q - exact3(a, b, c)).abs() < 1e-14, "deg {deg}: x^{a} y^{b} z^{c}: {q}");
                    }
                }
            }
        }
    }

    #[test]
    fn triangle_rules_are_exact_to_their_degree() {
        for (rule, deg) in [(tri_gm(1), 3), (tri_gm(2), 5)] {
            for a in 0..=deg {
                for b in 0..=deg - a {
                    let q: f64 = rule
                        .points
                        .iter()
                        .zip(&rule.weights)
                        .map(|(p, w)| w * p[0].powi(a as i32) * p[1].powi(b as i32))
                        .sum();
                    let exact = factorial(a) * factorial(b) / factorial(a + b + 2);
                    assert!((q - exact).abs() < 1e-14, "deg {deg}: x^{a} y^{b}");
                }
            }
        }
    }
}
