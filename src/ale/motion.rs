//! Prescribed mesh motion of the ALE method (thesis section 4.6.1, eqs 4.30-4.38).
//!
//! A reference point `X` of the mesh moves to
//!
//! ```text
//! x(X, t) = X + sw(X_1) x_sw(t) e_x + tail(X) (0, d(s, t)),          s = -X_1   (wave mode)
//! x(X, t) = R_x(w_t t) X + sw(X_1) x_sw(t) e_x                                   (rigid rotation)
//! ```
//!
//! - `sw` is the accordion envelope (eq. 4.30): 1 on `[swx_1, swx_2]` around the swimmer, linear
//!   to 0 at the channel ends `chx_0`, `chx_1`, so that the swimmer translates by `x_sw` while the
//!   inlet and outlet stay put and the mesh is squeezed ahead of it and stretched behind;
//! - `tail = env_yz(rho) env_x(X_1)` (eqs 4.31-4.32): `env_yz = 1` inside the filament radius
//!   `r_t`, `(rho^2 - R^2) / (r_t^2 - R^2)` out to `R` (the channel radius on the axis; off the
//!   axis the distance from the swimmer axis to the nearest wall, the thesis' `-R*_ch = -1.4`),
//!   0 beyond; `env_x = 1` over the tail `[-L, 0]` and linear to 0 over `box` beyond the tip;
//! - `d(s, t) = R(w_t t) (c_y(s), c_z(s))`: the tail's centre line `c` (the case's helix with its
//!   amplitude envelope, eqs 4.33-4.36) turned about the axis at the tail's lab rate `w_t`. In the
//!   thesis' frame (swimmer towards `-X`) this is `q = B cos(w t - k s)`, `r = B sin(w t - k s)`;
//!   here the swimmer moves towards `+x`, which mirrors one transverse axis.
//!
//! **One deviation in the interior.** Outside the filament (`rho > r_t`) the amplitude ramp is
//! stretched: `B(s)` becomes `B(lambda s)` with `lambda = 1 / (1 + ((rho - r_t) / 0.2)^2)`
//! (flat at the filament, so the sections next to it translate with it; 0.07 at the body's rim). The
//! thesis' ramp `B (1 - exp(-C s))` (`C = 100 / L`) rises over `1/C = 0.05`; applied unchanged
//! across the section it makes the displacement kink from 0 (beside the body, `X > 0`) to a
//! slope `B C ~ 4-8` just behind the rear face, which inverted every element at the body's rim.
//! The tail's own surface (`rho <= r_t`) moves exactly as the thesis prescribes, so the flow
//! problem is the same: in the ALE method the interior mesh motion is free, only its quality
//! matters.
//!
//! The mesh velocity is the exact time derivative at fixed `X`:
//! `u_m = sw U e_x + tail (w_t e_x x (0, d))` (wave) or `u_m = w_t e_x x x + sw U e_x` (rigid),
//! with `U = dx_sw/dt`. On the tail (`tail = 1`, `sw = 1`) the mesh velocity is the material
//! velocity of the tail: the fluid's no-slip value there.
//!
//! The rigid-rotation mode turns the whole mesh of a *true helical* tail with the tail about
//! the swimmer axis — only meaningful on the channel axis, where the wall maps onto itself.

use meshing::Helix;

/// A 3-vector.
pub type V3 = [f64; 3];

/// How the tail region moves.
#[derive(Debug, Clone, PartialEq)]
pub enum MotionKind {
    /// The thesis' model: a straight reference cylinder displaced by the travelling wave.
    Wave {
        /// The tail's centre line in the reference phase (its envelope is the wave amplitude).
        helix: Helix,
        /// Filament radius `r_t`: inside it, sections translate rigidly.
        filament_radius: f64,
        /// Outer radius `R` of the y-z envelope, about the swimmer axis.
        outer_radius: f64,
        /// Length of the taper of `env_x` beyond the tail's tip.
        tip_box: f64,
    },
    /// The whole mesh turning rigidly with the tail about the swimmer axis (true helix, on the
    /// channel axis only).
    RigidRotation,
    /// No deformation apart from the accordion (for verification).
    None,
}

/// The accordion envelope `sw(x)` of eq. 4.30.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Accordion {
    /// Channel ends (`chx_0 < chx_1`).
    pub ends: (f64, f64),
    /// The interval translating with the swimmer (`chx_0 < swx_1 < swx_2 < chx_1`).
    pub swimmer: (f64, f64),
}

impl Accordion {
    /// `sw(x)`.
    pub fn value(&self, x: f64) -> f64 {
        let ((c0, c1), (s1, s2)) = (self.ends, self.swimmer);
        if (s1..=s2).contains(&x) {
            1.0
        } else if (c0..s1).contains(&x) {
            (x - c0) / (s1 - c0)
        } else if x > s2 && x <= c1 {
            (x - c1) / (s2 - c1)
        } else {
            0.0
        }
    }
}

/// The prescribed motion of every mesh point.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshMotion {
    /// Tail region motion.
    pub kind: MotionKind,
    /// Accordion envelope.
    pub accordion: Accordion,
    /// The tail's lab-frame angular rate `w_t` about x.
    pub tail_rate: f64,
}

/// Radial scale of the interior ramp stretch (see the module docs).
const RAMP_STRETCH: f64 = 0.2;

fn spin(w: f64, v: V3) -> V3 {
    [0.0, -w * v[2], w * v[1]]
}

impl MeshMotion {
    /// Tail envelope `env_yz(rho) env_x(X_1)` (wave mode) and the reference displacement
    /// `(c_y, c_z)` of the section at `X_1`.
    fn tail_weight(&self, x: V3) -> (f64, [f64; 2]) {
        let MotionKind::Wave { helix, filament_radius: rt, outer_radius: r_out, tip_box } = &self.kind else {
            return (0.0, [0.0; 2]);
        };
        let l = helix.length();
        if x[0] > 0.0 || x[0] < -l - tip_box {
            return (0.0, [0.0; 2]);
        }
        let rho2 = x[1] * x[1] + x[2] * x[2];
        let yz = if rho2 <= rt * rt {
            1.0
        } else if rho2 <= r_out * r_out {
            (rho2 - r_out * r_out) / (rt * rt - r_out * r_out)
        } else {
            0.0
        };
        let ex = if x[0] >= -l { 1.0 } else { (x[0] + l + tip_box) / tip_box };
        let s = (-x[0]).min(l);
        let c = helix.point(s);
        // Away from the filament the root ramp is stretched by 1/lambda (see the module docs):
        // the thesis' ramp rises over 1/C = 0.05, which would shear the elements at the body's
        // rear rim (rho ~ 0.8, where the displacement would kink from 0 to B C at X = 0).
        let q = (rho2.sqrt() - rt).max(0.0) / RAMP_STRETCH;
        let lambda = 1.0 / (1.0 + q * q);
        let (b, _) = helix.amplitude_at(s);
        let scale = if b > 0.0 { helix.amplitude_at(lambda * s).0 / b } else { 0.0 };
        (yz * ex, [scale * c[1], scale * c[2]])
    }

    /// The position at time `t` of the reference point `x`, with the swimmer displaced by `x_sw`.
    pub fn position(&self, x: V3, t: f64, x_sw: f64) -> V3 {
        let a = self.tail_rate * t;
        let (s, c) = (a.sin(), a.cos());
        let mut p = match &self.kind {
            MotionKind::RigidRotation => [x[0], c * x[1] - s * x[2], s * x[1] + c * x[2]],
            MotionKind::Wave { .. } => {
                let (w, d) = self.tail_weight(x);
                [x[0], x[1] + w * (c * d[0] - s * d[1]), x[2] + w * (s * d[0] + c * d[1])]
            }
            MotionKind::None => x,
        };
        p[0] += self.accordion.value(x[0]) * x_sw;
        p
    }

    /// The mesh velocity at time `t` of the reference point `x`, with the swimmer moving at
    /// `u_sw`: the exact `dx/dt` of [`Self::position`].
    pub fn velocity(&self, x: V3, t: f64, u_sw: f64) -> V3 {
        let a = self.tail_rate * t;
        let (s, c) = (a.sin(), a.cos());
        let mut v = match &self.kind {
            MotionKind::RigidRotation => spin(self.tail_rate, self.position(x, t, 0.0)),
            MotionKind::Wave { .. } => {
                let (w, d) = self.tail_weight(x);
                let dt = [0.0, w * (c * d[0] - s * d[1]), w * (s * d[0] + c * d[1])];
                spin(self.tail_rate, dt)
            }
            MotionKind::None => [0.0; 3],
        };
        v[0] += self.accordion.value(x[0]) * u_sw;
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use meshing::{Envelope, Handedness};

    fn wave() -> MeshMotion {
        let helix = Helix::new(0.2, 1.6, 4.8, Envelope::Exponential { rate: 3.0 }, Handedness::Left, 0.3).unwrap();
        MeshMotion {
            kind: MotionKind::Wave { helix, filament_radius: 0.05, outer_radius: 1.8, tip_box: 1.0 },
            accordion: Accordion { ends: (-25.0, 25.0), swimmer: (-6.0, 5.0) },
            tail_rate: -2.0 * std::f64::consts::PI,
        }
    }

    #[test]
    fn velocity_is_the_time_derivative_of_position() {
        for m in [wave(), MeshMotion { kind: MotionKind::RigidRotation, ..wave() }] {
            for x in [[-2.3, 0.03, -0.02], [-1.1, 0.4, 0.7], [-5.3, 0.1, 0.0], [2.0, 0.5, 0.1], [-15.0, 1.0, 0.2]] {
                let (t, h, xs, u) = (0.37, 1e-6, 0.05, 0.02);
                let p1 = m.position(x, t + h, xs + u * h);
                let p0 = m.position(x, t - h, xs - u * h);
                let v = m.velocity(x, t, u);
                for i in 0..3 {
                    assert!(((p1[i] - p0[i]) / (2.0 * h) - v[i]).abs() < 1e-6, "{x:?} {i}");
                }
            }
        }
    }

    #[test]
    fn tail_sections_follow_the_turning_centre_line_and_walls_stay() {
        let m = wave();
        let MotionKind::Wave { helix, .. } = &m.kind else { unreachable!() };
        let t = 0.125; // a quarter of the way round
        for s in [0.5, 2.0, 4.7] {
            let p = m.position([-s, 0.02, -0.01], t, 0.0);
            let c = helix.rotated(m.tail_rate * t).point(s);
            assert!((p[1] - 0.02 - c[1]).abs() < 1e-12 && (p[2] + 0.01 - c[2]).abs() < 1e-12);
        }
        // The wall, the body and the channel ends do not move in y-z; the ends not in x either.
        for x in [[-2.0, 1.8, 0.0], [1.0, 0.5, 0.2], [-25.0, 0.3, 0.1], [25.0, 0.0, 0.0]] {
            let p = m.position(x, 0.3, 0.1);
            assert_eq!((p[1], p[2]), (x[1], x[2]));
            if x[0].abs() == 25.0 {
                assert_eq!(p[0], x[0]);
            }
        }
    }
}
