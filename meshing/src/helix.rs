//! The helical centre line of the tail.
//!
//! At axial distance `s >= 0` behind the joint the centre line is
//!
//! ```text
//! c(s) = ( -s,  B(s) cos(chi k s + phi),  B(s) sin(chi k s + phi) ),   k = 2 pi / lambda,
//! ```
//!
//! with `chi = +1` for a left-handed helix (the thesis' robots) and `chi = -1` for a right-handed
//! one. Walking along `+x` (towards the body) the polar angle of a left-handed centre line
//! *decreases* at rate `k`, which is the handedness of the thesis' eqs 3.7-3.11 after the proper
//! rotation that takes its frame (tail along `+s`) to helisim's (tail along `-x`).
//!
//! The amplitude envelope `B(s)` makes the tail leave the axis at the joint:
//! - [`Envelope::Exponential`]: `B(s) = B_max (1 - exp(-C s))` (thesis eqs 3.9-3.10). It leaves
//!   the axis at an angle (a kink), which a tube of finite radius cannot follow.
//! - [`Envelope::Gaussian`]: `B(s) = B_max (1 - exp(-(s/s0)^2))`, smooth at the root.
//! - [`Envelope::Uniform`]: `B(s) = B_max`.

use nalgebra::Vector3;
use std::f64::consts::PI;

/// Errors of [`Helix::new`].
#[derive(Debug, Clone, PartialEq)]
pub enum HelixError {
    /// A parameter is outside its allowed range.
    OutOfRange {
        /// Parameter name.
        name: &'static str,
        /// Offending value.
        value: f64,
        /// Allowed range, human readable.
        allowed: &'static str,
    },
}

impl std::fmt::Display for HelixError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            HelixError::OutOfRange { name, value, allowed } => {
                write!(f, "helix parameter `{name}` = {value} is out of range ({allowed})")
            }
        }
    }
}

impl std::error::Error for HelixError {}

/// Handedness of the helix.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Handedness {
    /// Left-handed (the thesis' robots).
    Left,
    /// Right-handed.
    Right,
}

impl Handedness {
    /// `chi` of the module formula: `+1` left, `-1` right.
    pub fn chi(self) -> f64 {
        match self {
            Handedness::Left => 1.0,
            Handedness::Right => -1.0,
        }
    }
}

/// Amplitude envelope `B(s) / B_max`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Envelope {
    /// `1 - exp(-rate s)` (thesis eqs 3.9-3.10); `rate` is `C`.
    Exponential {
        /// The envelope constant `C` (1 / length).
        rate: f64,
    },
    /// `1 - exp(-(s / width)^2)`, smooth at the root.
    Gaussian {
        /// The ramp length `s0`.
        width: f64,
    },
    /// No ramp: `B(s) = B_max`.
    Uniform,
}

impl Envelope {
    /// Envelope value and its derivative with respect to `s`.
    pub fn value_and_slope(self, s: f64) -> (f64, f64) {
        match self {
            Envelope::Exponential { rate } => {
                let e = (-rate * s).exp();
                (1.0 - e, rate * e)
            }
            Envelope::Gaussian { width } => {
                let u = s / width;
                let e = (-u * u).exp();
                (1.0 - e, 2.0 * u / width * e)
            }
            Envelope::Uniform => (1.0, 0.0),
        }
    }
}

/// A helical tail centre line, in the swimmer frame (joint at the origin, tail along `-x`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Helix {
    amplitude: f64,
    wavelength: f64,
    length: f64,
    envelope: Envelope,
    handedness: Handedness,
    phase: f64,
}

impl Helix {
    /// A helix of maximum amplitude `amplitude`, pitch `wavelength` and apparent (axial) length
    /// `length`, with the given envelope, handedness and phase angle `phase` (radians).
    pub fn new(
        amplitude: f64,
        wavelength: f64,
        length: f64,
        envelope: Envelope,
        handedness: Handedness,
        phase: f64,
    ) -> Result<Self, HelixError> {
        let check = |name, value: f64, ok: bool, allowed| {
            if ok && value.is_finite() {
                Ok(())
            } else {
                Err(HelixError::OutOfRange { name, value, allowed })
            }
        };
        check("amplitude", amplitude, amplitude >= 0.0, ">= 0")?;
        check("wavelength", wavelength, wavelength > 0.0, "> 0")?;
        check("length", length, length > 0.0, "> 0")?;
        check("phase", phase, true, "finite")?;
        match envelope {
            Envelope::Exponential { rate } => check("envelope rate", rate, rate > 0.0, "> 0")?,
            Envelope::Gaussian { width } => check("envelope width", width, width > 0.0, "> 0")?,
            Envelope::Uniform => {}
        }
        Ok(Self { amplitude, wavelength, length, envelope, handedness, phase })
    }

    /// Maximum amplitude `B_max`.
    pub fn amplitude(&self) -> f64 {
        self.amplitude
    }
    /// Pitch `lambda`.
    pub fn wavelength(&self) -> f64 {
        self.wavelength
    }
    /// Apparent (axial) length `L`.
    /// The curvature radius of the centre line at `s` (infinite where it is straight), by a
    /// central difference of the tangent.
    pub fn curvature_radius(&self, s: f64) -> f64 {
        let l = self.length();
        let e = 1e-5;
        let (a, b) = ((s - e).max(0.0), (s + e).min(l));
        let d1 = self.derivative(s);
        let d2 = (self.derivative(b) - self.derivative(a)) / (b - a);
        let k = d1.cross(&d2).norm() / d1.norm().powi(3);
        if k > 0.0 {
            1.0 / k
        } else {
            f64::INFINITY
        }
    }

    pub fn length(&self) -> f64 {
        self.length
    }
    /// Amplitude envelope.
    pub fn envelope(&self) -> Envelope {
        self.envelope
    }
    /// Handedness.
    pub fn handedness(&self) -> Handedness {
        self.handedness
    }
    /// Phase angle `phi` (radians).
    pub fn phase(&self) -> f64 {
        self.phase
    }
    /// Wave number `k = 2 pi / lambda`.
    pub fn wave_number(&self) -> f64 {
        2.0 * PI / self.wavelength
    }

    /// The same helix turned by `angle` about `+x` (the tail's rigid rotation).
    pub fn rotated(&self, angle: f64) -> Self {
        // A rotation by `angle` about +x adds `angle` to the polar angle of every point.
        Self { phase: self.phase + angle, ..*self }
    }

    /// Amplitude `B(s)` and its slope `dB/ds`.
    pub fn amplitude_at(&self, s: f64) -> (f64, f64) {
        let (e, de) = self.envelope.value_and_slope(s);
        (self.amplitude * e, self.amplitude * de)
    }

    fn angle(&self, s: f64) -> f64 {
        self.handedness.chi() * self.wave_number() * s + self.phase
    }

    /// Centre-line point `c(s)`.
    pub fn point(&self, s: f64) -> Vector3<f64> {
        let (b, _) = self.amplitude_at(s);
        let a = self.angle(s);
        Vector3::new(-s, b * a.cos(), b * a.sin())
    }

    /// Exact derivative `dc/ds`, including the envelope slope.
    pub fn derivative(&self, s: f64) -> Vector3<f64> {
        let (b, db) = self.amplitude_at(s);
        let a = self.angle(s);
        let ka = self.handedness.chi() * self.wave_number();
        Vector3::new(-1.0, db * a.cos() - b * ka * a.sin(), db * a.sin() + b * ka * a.cos())
    }

    /// Derivative with the envelope slope dropped, `(-1, -B k' sin, B k' cos)`: the tangent the
    /// thesis used (its eq 3.15 without the `dB/ds` terms).
    pub fn derivative_without_envelope_slope(&self, s: f64) -> Vector3<f64> {
        let (b, _) = self.amplitude_at(s);
        let a = self.angle(s);
        let ka = self.handedness.chi() * self.wave_number();
        Vector3::new(-1.0, -b * ka * a.sin(), b * ka * a.cos())
    }

    /// Arc length of the centre line from the joint to `s = length`, by composite Gauss-Legendre
    /// quadrature of `|c'(s)|`.
    pub fn arc_length(&self) -> f64 {
        crate::quadrature::gauss_legendre(0.0, self.length, 1000, |s| self.derivative(s).norm())
    }

    /// Effective length of an un-ramped helix, `sqrt((2 pi B)^2 + lambda^2) L / lambda`
    /// (thesis eq 3.81).
    pub fn effective_length(&self) -> f64 {
        ((2.0 * PI * self.amplitude).powi(2) + self.wavelength.powi(2)).sqrt() * self.length / self.wavelength
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn helix(env: Envelope) -> Helix {
        Helix::new(0.2, 1.6, 4.8, env, Handedness::Left, 0.3).unwrap()
    }

    #[test]
    fn derivative_matches_finite_difference() {
        for env in [Envelope::Exponential { rate: 20.0 }, Envelope::Gaussian { width: 0.3 }] {
            let h = helix(env);
            for &s in &[0.05, 0.7, 2.3, 4.1] {
                let eps = 1e-6;
                let fd = (h.point(s + eps) - h.point(s - eps)) / (2.0 * eps);
                assert!((fd - h.derivative(s)).norm() < 1e-7, "{env:?} at s={s}");
            }
        }
    }

    #[test]
    fn left_handed_angle_decreases_towards_the_body() {
        // Walking towards +x (decreasing s) a left-handed centre line turns by +k per unit s,
        // i.e. its polar angle decreases as x increases.
        let h = Helix::new(0.2, 1.6, 4.8, Envelope::Uniform, Handedness::Left, 0.0).unwrap();
        let p1 = h.point(1.0);
        let p2 = h.point(1.1); // further back, smaller x
        let a1 = p1.z.atan2(p1.y);
        let a2 = p2.z.atan2(p2.y);
        assert!(a2 > a1);
        // Right-handedness from the triple product: for a right-handed helix along +x the
        // torsion is positive. Check sign of (c' x c'') . c''' via finite differences.
        let torsion_sign = |h: &Helix| {
            let e = 1e-3;
            let d1 = h.derivative(2.0);
            let d2 = (h.derivative(2.0 + e) - h.derivative(2.0 - e)) / (2.0 * e);
            let d3 = (h.derivative(2.0 + e) - 2.0 * h.derivative(2.0) + h.derivative(2.0 - e)) / (e * e);
            d1.cross(&d2).dot(&d3).signum()
        };
        let right = Helix::new(0.2, 1.6, 4.8, Envelope::Uniform, Handedness::Right, 0.0).unwrap();
        assert_eq!(torsion_sign(&right), 1.0);
        assert_eq!(torsion_sign(&h), -1.0);
    }

    #[test]
    fn uniform_arc_length_equals_effective_length() {
        let h = Helix::new(0.3, 1.2, 4.8, Envelope::Uniform, Handedness::Left, 0.0).unwrap();
        assert!((h.arc_length() / h.effective_length() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn rejects_non_positive_wavelength() {
        let e = Helix::new(0.3, 0.0, 4.8, Envelope::Uniform, Handedness::Left, 0.0).unwrap_err();
        assert!(e.to_string().contains("wavelength"));
    }
}
