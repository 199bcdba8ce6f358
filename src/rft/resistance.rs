//! Resistance matrices of the tail and the body about the joint.
//!
//! A rigid motion with velocity `U` of the joint and angular velocity `W` moves a point `r` with
//! `v = U + W x r = U - [r]x W`. Resistive force theory gives the force per unit length on the
//! filament `f = M v` with
//!
//! ```text
//! M = -( C_n (I - t t^T) + C_t t t^T ),      (thesis eq 3.43, C_RCR = R C_nt R^T)
//! ```
//!
//! `t` the unit tangent. The force and the torque about the joint of the tail are then
//! `[F; T] = K [U; W]` with the 6x6 resistance matrix
//!
//! ```text
//! K = int [  M        -M [r]x       ]  w(s) ds      (thesis eqs 3.44-3.47 with Q = -[r]x)
//!         [ [r]x M   -[r]x M [r]x   ]
//! ```
//!
//! where `w(s) ds` is the length element: the thesis integrates over the axial coordinate
//! (`w = 1`), the physically consistent choice is the arc length (`w = |c'(s)|`).
//!
//! The body is a prolate spheroid of semi-axes `c` (along x) and `a`, centred at `x_c`. Its drag
//! about its centre is diagonal; moved to the joint,
//!
//! ```text
//! K_body = [ -D_U            D_U [x_c]x              ]
//!          [ -[x_c]x D_U     [x_c]x D_U [x_c]x - D_W ]
//! ```

use meshing::Helix;
use nalgebra::{Matrix3, Matrix6, Vector3};

use crate::quadrature::gauss_legendre_nodes;

/// The length element of the tail integrals.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LengthElement {
    /// `ds` along the axis (the thesis' eqs 3.26, 3.44).
    Axial,
    /// Arc length `|c'(s)| ds`.
    Arc,
}

/// Which tangent enters `M`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TangentForm {
    /// The thesis' eq 3.15 without the `dB/ds` terms.
    WithoutEnvelopeSlope,
    /// The exact tangent of the centre line.
    Exact,
}

/// Skew matrix `[r]x` with `[r]x v = r x v`.
pub fn skew(r: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -r.z, r.y, r.z, 0.0, -r.x, -r.y, r.x, 0.0)
}

/// Add `m` to the 3x3 block `(i, j)` of `k`.
fn block(k: &mut Matrix6<f64>, i: usize, j: usize, m: &Matrix3<f64>) {
    let mut view = k.fixed_view_mut::<3, 3>(3 * i, 3 * j);
    view += m;
}

/// Number of Gauss-Legendre panels along the tail. The thesis' exponential envelope has an
/// e-folding length of L/100, so panels are graded: a fine first stretch resolves the root.
const ROOT_PANELS: usize = 200;
const BODY_PANELS: usize = 800;

/// 6x6 resistance of the tail about the joint; `scale` converts the helix' length unit to
/// metres, `cn`, `ct` in kg/(m s). The result is in SI (force in N per m/s etc.).
pub fn tail_resistance(
    helix: &Helix,
    cn: f64,
    ct: f64,
    scale: f64,
    element: LengthElement,
    tangent: TangentForm,
) -> Matrix6<f64> {
    let mut k = Matrix6::zeros();
    let l = helix.length();
    let root = (0.1 * l).min(l);
    let mut visit = |s: f64, w: f64| {
        let r = helix.point(s) * scale;
        let d = helix.derivative(s);
        let dt = match tangent {
            TangentForm::Exact => d,
            TangentForm::WithoutEnvelopeSlope => helix.derivative_without_envelope_slope(s),
        };
        let t = dt.normalize();
        let m = -(cn * (Matrix3::identity() - t * t.transpose()) + ct * t * t.transpose());
        let ds = match element {
            LengthElement::Axial => w,
            LengthElement::Arc => w * d.norm(),
        } * scale;
        let rx = skew(&r);
        block(&mut k, 0, 0, &(m * ds));
        block(&mut k, 0, 1, &(-m * rx * ds));
        block(&mut k, 1, 0, &(rx * m * ds));
        block(&mut k, 1, 1, &(-rx * m * rx * ds));
    };
    gauss_legendre_nodes(0.0, root, ROOT_PANELS, &mut visit);
    gauss_legendre_nodes(root, l, BODY_PANELS, &mut visit);
    k
}

/// Diagonal drag coefficients of a body about its centre (positive numbers; the force is minus
/// these times the velocity).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyDragCoefficients {
    /// Axial translation, kg/s.
    pub axial: f64,
    /// Lateral translation, kg/s.
    pub lateral: f64,
    /// Rotation about the axis, kg m^2/s.
    pub axial_rotation: f64,
    /// Rotation about a lateral axis, kg m^2/s.
    pub lateral_rotation: f64,
}

/// A prolate spheroid of semi-major axis `c` (along the swimming axis) and semi-minor axis `a`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProlateSpheroid {
    /// Semi-major axis, m.
    pub c: f64,
    /// Semi-minor axis, m.
    pub a: f64,
}

impl ProlateSpheroid {
    /// The thesis' slender-body drag (eqs 3.55-3.56, Berg), with `L = ln(2c/a)`:
    /// axial `4 pi mu c / (L - 1/2)`, lateral `8 pi mu c / (L + 1/2)`, axial rotation
    /// `16/3 pi mu a^2 c`, lateral rotation as printed in eq 3.56, `8 pi mu a^3 / (L - 1/2)`.
    pub fn thesis_slender(&self, mu: f64) -> BodyDragCoefficients {
        let l = (2.0 * self.c / self.a).ln();
        BodyDragCoefficients {
            axial: 4.0 * std::f64::consts::PI * mu * self.c / (l - 0.5),
            lateral: 8.0 * std::f64::consts::PI * mu * self.c / (l + 0.5),
            axial_rotation: 16.0 / 3.0 * std::f64::consts::PI * mu * self.a * self.a * self.c,
            lateral_rotation: 8.0 * std::f64::consts::PI * mu * self.a.powi(3) / (l - 0.5),
        }
    }

    /// The slender-body limit of the exact drag (as [`Self::thesis_slender`] but with the
    /// lateral rotation `8/3 pi mu c^3 / (L - 1/2)`, the limit of [`Self::exact`]).
    pub fn slender(&self, mu: f64) -> BodyDragCoefficients {
        let l = (2.0 * self.c / self.a).ln();
        BodyDragCoefficients {
            lateral_rotation: 8.0 / 3.0 * std::f64::consts::PI * mu * self.c.powi(3) / (l - 0.5),
            ..self.thesis_slender(mu)
        }
    }

    /// Exact Stokes drag of the spheroid (Chwang & Wu 1974), eccentricity
    /// `e = sqrt(1 - a^2/c^2)`, `L_e = ln((1+e)/(1-e))`:
    /// axial `16 pi mu c e^3 / ((1+e^2) L_e - 2e)`, lateral `32 pi mu c e^3 / (2e + (3e^2-1) L_e)`,
    /// axial rotation `32/3 pi mu c^3 e^3 (1-e^2) / (2e - (1-e^2) L_e)`, lateral rotation
    /// `32/3 pi mu c^3 e^3 (2-e^2) / ((1+e^2) L_e - 2e)`.
    pub fn exact(&self, mu: f64) -> BodyDragCoefficients {
        use std::f64::consts::PI;
        let e = (1.0 - (self.a / self.c).powi(2)).sqrt();
        if e < 1e-3 {
            // Sphere limit; the closed forms cancel catastrophically.
            let r = self.c;
            return BodyDragCoefficients {
                axial: 6.0 * PI * mu * r,
                lateral: 6.0 * PI * mu * r,
                axial_rotation: 8.0 * PI * mu * r.powi(3),
                lateral_rotation: 8.0 * PI * mu * r.powi(3),
            };
        }
        let le = ((1.0 + e) / (1.0 - e)).ln();
        let (c, e2, e3) = (self.c, e * e, e * e * e);
        BodyDragCoefficients {
            axial: 16.0 * PI * mu * c * e3 / ((1.0 + e2) * le - 2.0 * e),
            lateral: 32.0 * PI * mu * c * e3 / (2.0 * e + (3.0 * e2 - 1.0) * le),
            axial_rotation: 32.0 / 3.0 * PI * mu * c.powi(3) * e3 * (1.0 - e2) / (2.0 * e - (1.0 - e2) * le),
            lateral_rotation: 32.0 / 3.0 * PI * mu * c.powi(3) * e3 * (2.0 - e2) / ((1.0 + e2) * le - 2.0 * e),
        }
    }
}

/// 6x6 resistance about the joint of a body with the given drag about its centre `centre`
/// (metres). `centre = 0` gives the thesis' block-diagonal form.
pub fn body_resistance(drag: &BodyDragCoefficients, centre: Vector3<f64>) -> Matrix6<f64> {
    let du = Matrix3::from_diagonal(&Vector3::new(drag.axial, drag.lateral, drag.lateral));
    let dw = Matrix3::from_diagonal(&Vector3::new(drag.axial_rotation, drag.lateral_rotation, drag.lateral_rotation));
    let cx = skew(&centre);
    let mut k = Matrix6::zeros();
    block(&mut k, 0, 0, &(-du));
    block(&mut k, 0, 1, &(du * cx));
    block(&mut k, 1, 0, &(-cx * du));
    block(&mut k, 1, 1, &(cx * du * cx - dw));
    k
}

#[cfg(test)]
mod tests {
    use super::*;
    use meshing::{Envelope, Handedness};

    #[test]
    fn straight_rod_resistance_is_the_slender_rod_formula() {
        // B = 0: a straight rod along -x of length L: axial force -Ct L U, lateral -Cn L U,
        // lateral rotation about the joint -Cn L^3/3.
        let h = Helix::new(0.0, 1.0, 4.8, Envelope::Uniform, Handedness::Left, 0.0).unwrap();
        let k = tail_resistance(&h, 30.0, 20.0, 0.01, LengthElement::Arc, TangentForm::Exact);
        let l = 0.048;
        assert!((k[(0, 0)] + 20.0 * l).abs() < 1e-12);
        assert!((k[(1, 1)] + 30.0 * l).abs() < 1e-12);
        assert!((k[(4, 4)] + 30.0 * l.powi(3) / 3.0).abs() < 1e-14);
        // No coupling of axial translation to axial rotation: a straight rod has no chirality.
        assert!(k[(0, 3)].abs() < 1e-15 && k[(3, 0)].abs() < 1e-15);
    }

    #[test]
    fn resistance_is_symmetric_negative_definite() {
        let h = Helix::new(0.2, 1.6, 4.8, Envelope::Gaussian { width: 0.3 }, Handedness::Left, 0.4).unwrap();
        let k = tail_resistance(&h, 30.0, 18.0, 0.01, LengthElement::Arc, TangentForm::Exact);
        assert!((k - k.transpose()).norm() < 1e-12 * k.norm());
        let body = ProlateSpheroid { c: 0.02, a: 0.0079 }.exact(5.6);
        let kb = body_resistance(&body, Vector3::new(0.02, 0.0, 0.0));
        let total = k + kb;
        assert!((kb - kb.transpose()).norm() < 1e-12 * kb.norm());
        let eig = total.symmetric_eigenvalues();
        assert!(eig.iter().all(|&l| l < 0.0), "{eig}");
    }

    #[test]
    fn exact_spheroid_tends_to_slender_body_formulas() {
        let s = ProlateSpheroid { c: 1.0, a: 0.01 };
        let (ex, sl) = (s.exact(1.0), s.slender(1.0));
        for (name, a, b, tol) in [
            ("axial", ex.axial, sl.axial, 2e-3),
            ("lateral", ex.lateral, sl.lateral, 2e-3),
            ("axial rotation", ex.axial_rotation, sl.axial_rotation, 2e-3),
            ("lateral rotation", ex.lateral_rotation, sl.lateral_rotation, 2e-3),
        ] {
            assert!((a / b - 1.0).abs() < tol, "{name}: exact {a} slender {b}");
        }
    }

    #[test]
    fn exact_spheroid_tends_to_sphere() {
        use std::f64::consts::PI;
        let s = ProlateSpheroid { c: 1.0, a: 0.9995 };
        let ex = s.exact(1.0);
        // e^2 = 1e-3: within O(e^2) of the sphere values 6 pi and 8 pi.
        assert!((ex.axial / (6.0 * PI) - 1.0).abs() < 2e-3);
        assert!((ex.lateral / (6.0 * PI) - 1.0).abs() < 2e-3);
        assert!((ex.axial_rotation / (8.0 * PI) - 1.0).abs() < 2e-3);
        assert!((ex.lateral_rotation / (8.0 * PI) - 1.0).abs() < 2e-3);
    }
}
