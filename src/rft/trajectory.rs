//! Trajectory of the swimmer in the lab frame (thesis eqs 3.62-3.64).
//!
//! The orientation is a unit quaternion `q` (body to lab); with the body-frame angular velocity
//! `w`, `dq/dt = q (0, w) / 2` and `dx/dt = R(q) u`, with `u` the body-frame velocity of the
//! joint. (The thesis' eq 3.63 is printed without the factor 1/2 and with `w x q_v` in place of
//! `q_v x w`, i.e. for a lab-frame `w`; this is the standard body-frame form.)
//!
//! In the body frame the tail turns at the relative rate `omega_t - Omega_b`, so the body-frame
//! velocities are those of [`RftSolution`] rotated by the relative tail angle. The equations are
//! integrated with classical RK4 at 400 steps per relative revolution, renormalising `q`.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use std::f64::consts::PI;

use super::swimmer::RftSolution;

/// One sample of the trajectory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrajectoryPoint {
    /// Time, s.
    pub t: f64,
    /// Position of the joint, m.
    pub position: Vector3<f64>,
    /// Orientation, body to lab.
    pub orientation: UnitQuaternion<f64>,
}

/// Integrate the trajectory for `duration` seconds, returning `samples + 1` points.
pub fn integrate(solution: &RftSolution, duration: f64, samples: usize) -> Vec<TrajectoryPoint> {
    let rel_rate = solution.tail_rate - solution.angular_velocity.x;
    let period = if rel_rate.abs() > 0.0 { 2.0 * PI / rel_rate.abs() } else { duration };
    let steps_per_sample = ((duration / samples as f64) / (period / 400.0)).ceil().max(1.0) as usize;
    let dt = duration / (samples * steps_per_sample) as f64;
    let rates = |t: f64| solution.at_relative_phase(rel_rate * t);
    let deriv = |t: f64, q: &Quaternion<f64>| {
        let (u, w) = rates(t);
        let uq = UnitQuaternion::new_normalize(*q);
        let dx = uq * u;
        let dq = q * Quaternion::from_parts(0.0, w) * 0.5;
        (dx, dq)
    };
    let mut x = Vector3::zeros();
    let mut q = Quaternion::identity();
    let mut out = vec![TrajectoryPoint { t: 0.0, position: x, orientation: UnitQuaternion::identity() }];
    let mut t = 0.0;
    for _ in 0..samples {
        for _ in 0..steps_per_sample {
            let (k1x, k1q) = deriv(t, &q);
            let (k2x, k2q) = deriv(t + 0.5 * dt, &(q + k1q * (0.5 * dt)));
            let (k3x, k3q) = deriv(t + 0.5 * dt, &(q + k2q * (0.5 * dt)));
            let (k4x, k4q) = deriv(t + dt, &(q + k3q * dt));
            x += (k1x + 2.0 * k2x + 2.0 * k3x + k4x) * (dt / 6.0);
            q += (k1q + k2q * 2.0 + k3q * 2.0 + k4q) * (dt / 6.0);
            q = q.normalize();
            t += dt;
        }
        out.push(TrajectoryPoint { t, position: x, orientation: UnitQuaternion::new_normalize(q) });
    }
    out
}
