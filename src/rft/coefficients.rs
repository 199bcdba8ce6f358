//! Resistive force coefficients `C_n` (normal) and `C_t` (tangential) of a slender filament,
//! in kg/(m s): force per unit length per unit velocity.
//!
//! **Lighthill** (thesis eqs 3.81-3.87). With `alpha = L / L_eff = lambda / sqrt((2 pi B)^2 +
//! lambda^2)` (the cosine of the pitch angle) and `epsilon = 5.2 alpha r / lambda`,
//!
//! ```text
//! I1 = int_eps^{2 pi c} theta sin(theta) / D(theta)^{3/2} dtheta,
//! I2 = int_eps^{2 pi c} sin(theta)^2   / D(theta)^{3/2} dtheta,
//! D(theta) = alpha^2 theta^2 + 2 (1 - alpha^2)(1 - cos theta),
//! A1 = I1 + ln eps,   A2 = I2 + ln eps,
//! C_t = 2 pi mu / (-ln eps - 1/2 + alpha^2 A1 + (1 - alpha^2) A2),
//! C_n = 4 pi mu / (-ln eps + (2 alpha^2 - 1) A1 + 2 (1 - alpha^2) A2).
//! ```
//!
//! The `ln eps` terms cancel exactly (the coefficients of `ln eps` add to zero), so they are not
//! evaluated. The thesis printed the upper limit as `alpha`; its tables follow from `2 pi c`
//! with `c = 10`.
//!
//! **Lauga** (thesis eqs 3.88-3.89), `C_t = 2 pi mu / ln(2 d / r)`, `C_n = 2 C_t`, with `d` the
//! distance of the filament from the wall. For a helix whose axis is a distance `e` from the
//! axis of a channel of radius `R`, `d(theta) = R - |e + B (cos theta, sin theta)|` varies over a
//! turn; `C_t` is averaged over the turn (periodic trapezoid rule, spectrally accurate).

use crate::quadrature::gauss_legendre;
use std::f64::consts::PI;

/// A pair of resistive coefficients.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResistiveCoefficients {
    /// Normal coefficient `C_n`, kg/(m s).
    pub cn: f64,
    /// Tangential coefficient `C_t`, kg/(m s).
    pub ct: f64,
}

/// Lighthill's coefficients for viscosity `mu` (Pa s), helix amplitude `b`, pitch `lambda` and
/// filament radius `r` (all in metres), with the integrals run over `periods` helix periods.
pub fn lighthill(mu: f64, b: f64, lambda: f64, r: f64, periods: f64) -> ResistiveCoefficients {
    let alpha = lambda / ((2.0 * PI * b).powi(2) + lambda * lambda).sqrt();
    let eps = 5.2 * alpha * r / lambda;
    let a2 = alpha * alpha;
    let denom = |t: f64| (a2 * t * t + 2.0 * (1.0 - a2) * (1.0 - t.cos())).powf(1.5);
    let upper = 2.0 * PI * periods;
    // Near eps both integrands behave like 1/theta: integrate [eps, 1] in u = ln(theta), where
    // the integrand times theta is smooth, and [1, upper] on panels shorter than a period.
    let head = |g: &dyn Fn(f64) -> f64| {
        gauss_legendre(eps.ln(), 0.0, 200, |u| {
            let t = u.exp();
            g(t) * t
        })
    };
    let tail = |g: &dyn Fn(f64) -> f64| gauss_legendre(1.0, upper, (40.0 * periods) as usize + 40, g);
    let g1 = |t: f64| t * t.sin() / denom(t);
    let g2 = |t: f64| t.sin().powi(2) / denom(t);
    let (i1, i2) = if eps < 1.0 {
        (head(&g1) + tail(&g1), head(&g2) + tail(&g2))
    } else {
        let n = (40.0 * periods) as usize + 40;
        (gauss_legendre(eps, upper, n, g1), gauss_legendre(eps, upper, n, g2))
    };
    let ct = 2.0 * PI * mu / (-0.5 + a2 * i1 + (1.0 - a2) * i2);
    let cn = 4.0 * PI * mu / ((2.0 * a2 - 1.0) * i1 + 2.0 * (1.0 - a2) * i2);
    ResistiveCoefficients { cn, ct }
}

/// Lauga's wall coefficients averaged over one helix turn: viscosity `mu`, helix amplitude `b`,
/// filament radius `r`, channel radius `channel_radius` and helix-axis offset `offset` from the
/// channel axis (all in metres). Returns `None` if the filament comes within `r / 2` of the wall
/// somewhere on the turn (the logarithm is not positive there).
pub fn lauga_wall_average(mu: f64, b: f64, r: f64, channel_radius: f64, offset: f64) -> Option<ResistiveCoefficients> {
    const N: usize = 720;
    let mut sum = 0.0;
    for i in 0..N {
        let th = 2.0 * PI * i as f64 / N as f64;
        let d = channel_radius - (offset + b * th.cos()).hypot(b * th.sin());
        let log = (2.0 * d / r).ln();
        if log.is_nan() || log <= 0.0 {
            return None;
        }
        sum += 2.0 * PI * mu / log;
    }
    let ct = sum / N as f64;
    Some(ResistiveCoefficients { cn: 2.0 * ct, ct })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lighthill_integrals_are_converged() {
        // Same coefficients with the quadrature doubled in the helper's own resolution is not
        // reachable from outside; instead check insensitivity to the number of periods beyond
        // the thesis' 10 is small but nonzero (the integrals converge slowly, like 1/theta).
        let a = lighthill(5.6, 2e-3, 16e-3, 0.5e-3, 10.0);
        let b = lighthill(5.6, 2e-3, 16e-3, 0.5e-3, 40.0);
        assert!((a.ct / b.ct - 1.0).abs() < 0.05);
        assert!(a.cn > a.ct && a.cn < 2.0 * a.ct, "Cn/Ct = {}", a.cn / a.ct);
    }

    #[test]
    fn lauga_is_constant_for_a_coaxial_straight_filament() {
        let c = lauga_wall_average(5.6, 0.0, 0.5e-3, 18e-3, 0.0).unwrap();
        let exact = 2.0 * PI * 5.6 / (2.0 * 18e-3 / 0.5e-3_f64).ln();
        assert!((c.ct / exact - 1.0).abs() < 1e-14);
        assert_eq!(c.cn, 2.0 * c.ct);
    }

    #[test]
    fn lauga_refuses_a_filament_touching_the_wall() {
        assert!(lauga_wall_average(5.6, 4e-3, 0.5e-3, 12e-3, 7.9e-3).is_none());
    }
}
