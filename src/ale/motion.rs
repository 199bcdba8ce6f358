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
//! The rigid-rotation mode turns the whole mesh with the tail about the swimmer axis. On the
//! channel axis the wall maps onto itself. **Off the axis** the turned wall would leave the
//! channel, so outside the body's radius `r_i` every radial line about the swimmer axis is
//! stretched to put it back ([`WallMap`]): in polar coordinates `(r, theta)` about the swimmer
//! axis, a reference point `(r, theta_0)` goes to `theta = theta_0 + w_t t` and
//!
//! ```text
//! r' = r                                                   (r <= r_i)
//! r' = r + phi(xi) (w(theta) - w(theta_0)),  xi = (r - r_i) / (w(theta_0) - r_i)   (r > r_i)
//! ```
//!
//! with `w(theta)` the distance from the swimmer axis to the wall in the direction `theta`, so the
//! reference wall `r = w(theta_0)` lands on the wall `r' = w(theta)` at every instant, the body and
//! the tail (inside `r_i`) turn rigidly and never deform, and the motion is periodic: after a
//! revolution every node is back where it started. The blend `phi` rises from 0 with zero slope
//! (quadratic over the first 30 % of the annulus, then linear: [`wall_blend`]), so the map is
//! smooth across `r_i`. Its velocity at fixed `X` is `dr'/dt = phi(xi) w'(theta) w_t` radially and
//! `r' w_t` around. The radial stretch `1 + phi'(xi) (w(theta) - w(theta_0)) / (w(theta_0) - r_i)`
//! lies within 0.33..2.5 for the thesis' 0.4 offset in channel 1; the tail's root — where the
//! thesis' deformation of a straight cylinder inverts elements for the C robots and B6 — is
//! inside `r_i` and does not deform at all.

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
    /// The whole mesh turning rigidly with the tail about the swimmer axis; off the channel axis
    /// with the radial wall map outside the body's radius (see the module docs).
    RigidRotation {
        /// `None` on the channel axis.
        wall: Option<WallMap>,
    },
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

/// Off the channel axis: the radial stretch about the swimmer axis that takes the turned
/// channel wall back onto the wall (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallMap {
    /// Channel radius.
    pub channel_radius: f64,
    /// The channel axis's `(y, z)` relative to the swimmer axis.
    pub channel_centre: [f64; 2],
    /// Inside this radius about the swimmer axis the mesh turns rigidly (the body's radius, so
    /// that body and tail never deform); it must be less than the smallest wall distance.
    pub inner_radius: f64,
}

impl WallMap {
    /// The distance `w` from the swimmer axis to the wall in the direction `theta`, and
    /// `dw/dtheta`: the positive root of `|w u - c|^2 = R^2`, `u = (cos theta, sin theta)`, i.e.
    /// `w = b + sqrt(b^2 + R^2 - |c|^2)` with `b = u . c`.
    pub fn wall_distance(&self, theta: f64) -> (f64, f64) {
        let (s, c) = theta.sin_cos();
        let [cy, cz] = self.channel_centre;
        let b = c * cy + s * cz;
        let db = -s * cy + c * cz;
        let q = (b * b + self.channel_radius.powi(2) - cy * cy - cz * cz).sqrt();
        (b + q, db * (1.0 + b / q))
    }

    /// Position and velocity (in the plane, about the swimmer axis) of the reference point
    /// `(y, z)` once the mesh has turned by the angle `a = w_t t` at the rate `w_t`.
    fn apply(&self, y: f64, z: f64, a: f64, rate: f64) -> ([f64; 2], [f64; 2]) {
        let r = y.hypot(z);
        let theta0 = z.atan2(y);
        let theta = theta0 + a;
        let (s, c) = theta.sin_cos();
        let ri = self.inner_radius;
        let (r1, dr1) = if r <= ri {
            (r, 0.0)
        } else {
            let (w0, _) = self.wall_distance(theta0);
            let (w, dw) = self.wall_distance(theta);
            let f = wall_blend((r - ri) / (w0 - ri));
            (r + f * (w - w0), f * dw * rate)
        };
        let e_r = [c, s];
        let e_t = [-s, c];
        ([r1 * e_r[0], r1 * e_r[1]], [dr1 * e_r[0] + r1 * rate * e_t[0], dr1 * e_r[1] + r1 * rate * e_t[1]])
    }
}

/// Fraction of the annulus `r_i < r < w` over which the wall map's blend starts smoothly.
const WALL_BLEND_START: f64 = 0.3;

/// The wall map's blend `phi(xi)` from the body's radius (`xi = 0`, `phi = 0`) to the wall
/// (`xi = 1`, `phi = 1`): quadratic with zero slope up to [`WALL_BLEND_START`], linear beyond.
/// A linear blend has a kink at `r_i` which bent the exactly placed mid-nodes of the curved
/// elements at the nose into inversion (A2 off-centre: curved Jacobian ratio -0.025 at t = 0.44).
fn wall_blend(xi: f64) -> f64 {
    let (e, slope) = (WALL_BLEND_START, 1.0 / (1.0 - 0.5 * WALL_BLEND_START));
    if xi < e {
        0.5 * slope * xi * xi / e
    } else {
        slope * (xi - 0.5 * e)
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
            MotionKind::RigidRotation { wall: None } => [x[0], c * x[1] - s * x[2], s * x[1] + c * x[2]],
            MotionKind::RigidRotation { wall: Some(map) } => {
                let ([y, z], _) = map.apply(x[1], x[2], a, self.tail_rate);
                [x[0], y, z]
            }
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
            MotionKind::RigidRotation { wall: None } => spin(self.tail_rate, self.position(x, t, 0.0)),
            MotionKind::RigidRotation { wall: Some(map) } => {
                let (_, [vy, vz]) = map.apply(x[1], x[2], a, self.tail_rate);
                [0.0, vy, vz]
            }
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
        for m in [wave(), MeshMotion { kind: MotionKind::RigidRotation { wall: None }, ..wave() }, off_axis()] {
            for x in [
                [-2.3, 0.03, -0.02],
                [-1.1, 0.4, 0.7],
                [-5.3, 0.1, 0.0],
                [2.0, 0.5, 0.1],
                [-15.0, 1.0, 0.2],
                [1.0, -1.1, 0.9],
            ] {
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

    /// Channel 1 with the swimmer 0.4 off its axis (towards -z: the channel axis at z = +0.4).
    fn off_axis() -> MeshMotion {
        let wall = WallMap { channel_radius: 1.8, channel_centre: [0.0, 0.4], inner_radius: 0.79 };
        MeshMotion { kind: MotionKind::RigidRotation { wall: Some(wall) }, ..wave() }
    }

    #[test]
    fn off_axis_rotation_keeps_the_wall_turns_the_swimmer_rigidly_and_is_periodic() {
        let m = off_axis();
        let MotionKind::RigidRotation { wall: Some(map) } = m.kind else { unreachable!() };
        let on_wall = |p: V3| (p[1].hypot(p[2] - 0.4) - 1.8).abs();
        for k in 0..12 {
            let theta0 = 0.5 * k as f64;
            // A reference wall point, and one inside the body's radius.
            let (s0, c0) = f64::sin_cos(theta0);
            let w0 = map.wall_distance(theta0).0;
            let xw = [-3.0, w0 * c0, w0 * s0];
            assert!(on_wall(xw) < 1e-12);
            let xi = [1.0, 0.6 * c0, 0.6 * s0];
            for t in [0.1, 0.37, 0.5, 0.81] {
                assert!(on_wall(m.position(xw, t, 0.0)) < 1e-12, "wall point {theta0} at {t}");
                // The wall velocity is tangential (the wall slides along itself).
                let (p, v) = (m.position(xw, t, 0.0), m.velocity(xw, t, 0.0));
                let n = [p[1], p[2] - 0.4];
                assert!((n[0] * v[1] + n[1] * v[2]).abs() < 1e-9);
                let a = m.tail_rate * t;
                let pi = m.position(xi, t, 0.0);
                let turned = [xi[1] * a.cos() - xi[2] * a.sin(), xi[1] * a.sin() + xi[2] * a.cos()];
                assert!((pi[1] - turned[0]).abs() < 1e-12 && (pi[2] - turned[1]).abs() < 1e-12);
            }
            // One revolution brings every point back.
            for x in [xw, xi, [0.0, 1.1 * c0, 1.1 * s0]] {
                let p = m.position(x, 1.0, 0.0);
                assert!((p[1] - x[1]).abs() < 1e-12 && (p[2] - x[2]).abs() < 1e-12);
            }
        }
        // The blend starts flat and is smooth where its two pieces meet (a kink bent curved
        // elements into inversion), and reaches the wall.
        let slope = |x: f64| (wall_blend(x + 1e-7) - wall_blend(x - 1e-7)) / 2e-7;
        assert!(wall_blend(0.0) == 0.0 && slope(1e-7).abs() < 1e-6 && (wall_blend(1.0) - 1.0).abs() < 1e-15);
        assert!((slope(WALL_BLEND_START - 1e-6) - slope(WALL_BLEND_START + 1e-6)).abs() < 1e-4);
        // On the axis the map is the identity: the same motion as the plain rotation.
        let centred = WallMap { channel_radius: 1.8, channel_centre: [0.0, 0.0], inner_radius: 0.79 };
        let a = MeshMotion { kind: MotionKind::RigidRotation { wall: Some(centred) }, ..wave() };
        let b = MeshMotion { kind: MotionKind::RigidRotation { wall: None }, ..wave() };
        for x in [[0.0, 1.3, -0.4], [-2.0, 0.3, 0.2]] {
            let (p, q) = (a.position(x, 0.3, 0.0), b.position(x, 0.3, 0.0));
            let (u, v) = (a.velocity(x, 0.3, 0.0), b.velocity(x, 0.3, 0.0));
            for i in 0..3 {
                assert!((p[i] - q[i]).abs() < 1e-12 && (u[i] - v[i]).abs() < 1e-12);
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
