//! The free-swimming RFT problem: given the tail's rotation rate, find the swimmer's velocity.
//!
//! Unknowns `X = [U; Omega_b, Omega_y, Omega_z]`: the joint's velocity, the body's spin about
//! its axis and the lateral angular velocity shared by body and tail. The tail spins about the
//! axis at the prescribed lab-frame rate `omega_t` (the measured tail frequency, `2 pi f`). With
//! `K_t`, `K_b` the resistance matrices of [`super::resistance`], force and torque balance read
//!
//! ```text
//! K_t (P X + omega_t e4) + K_b X = 0   =>   (K_t P + K_b) X = -omega_t K_t e4,
//! ```
//!
//! `P` the identity with its 4th diagonal entry zero (the tail does not share the body's spin).
//! This is the thesis' system 3.74-3.76. The two variants differ in:
//!
//! | | `thesis` | `corrected` |
//! |---|---|---|
//! | length element | axial `ds` | arc length |
//! | tangent | without `dB/ds` | exact |
//! | 4th row of `K_t P` | zeroed (the thesis' "mod" matrix) | kept |
//! | Lighthill viscosity | `rft.lighthill.thesis_viscosity` | `fluid.viscosity` |
//! | lateral body drag | rigid (lateral velocities locked at 0) | exact prolate spheroid |
//! | body drag reference | block-diagonal at the joint | spheroid centre, moved to the joint |
//! | tuned axial drags | as fitted | scaled by `fluid.viscosity / rft.tuned_viscosity` |
//!
//! In both, the tuned axial drags replace only the axial-translation and axial-rotation entries
//! of the body (with `body_drag = "tuned"`).

use nalgebra::{DMatrix, DVector, Matrix6, Vector3, Vector6};
use std::f64::consts::PI;

use super::coefficients::{lauga_wall_average, lighthill, ResistiveCoefficients};
use super::resistance::{body_resistance, tail_resistance, LengthElement, ProlateSpheroid, TangentForm};
use crate::case::{BodyDrag, Case, Coefficients, RftVariant};

/// Errors of the RFT model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RftError {
    /// Lauga's coefficients are undefined for a filament this close to the wall.
    #[error("Lauga's wall coefficients need the filament farther than r/2 from the wall (rft.lauga.helix_axis_offset too large)")]
    WallTooClose,
    /// The linear system is singular.
    #[error("the RFT force/torque balance is singular")]
    Singular,
}

/// Model choices, from the case file's `[rft]` section or overridden on the command line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RftOptions {
    /// Variant.
    pub variant: RftVariant,
    /// Coefficients.
    pub coefficients: Coefficients,
    /// Body drag.
    pub body_drag: BodyDrag,
}

impl RftOptions {
    /// The options written in a case file.
    pub fn from_case(case: &Case) -> Self {
        Self { variant: case.rft.variant, coefficients: case.rft.coefficients, body_drag: case.rft.body_drag }
    }

    /// A short model label, e.g. `rft-thesis-lighthill`.
    pub fn label(&self) -> String {
        let v = match self.variant {
            RftVariant::Thesis => "thesis",
            RftVariant::Corrected => "corrected",
        };
        let c = match self.coefficients {
            Coefficients::Lighthill => "lighthill",
            Coefficients::Lauga => "lauga",
        };
        let b = match self.body_drag {
            BodyDrag::Tuned => "",
            BodyDrag::Prolate => "-prolate",
        };
        format!("rft-{v}-{c}{b}")
    }
}

/// The solved swimming state at tail phase 0, in the swimmer frame (x forward, SI units).
#[derive(Debug, Clone, PartialEq)]
pub struct RftSolution {
    /// Options used.
    pub options: RftOptions,
    /// Resistive coefficients used.
    pub coefficients: ResistiveCoefficients,
    /// Tail angular velocity about x in the lab frame, rad/s (its sign drives the swimmer forward).
    pub tail_rate: f64,
    /// Velocity of the joint, m/s.
    pub velocity: Vector3<f64>,
    /// Angular velocity of the body, rad/s.
    pub angular_velocity: Vector3<f64>,
    /// Tail resistance about the joint (SI).
    pub tail_resistance: Matrix6<f64>,
    /// Body resistance about the joint (SI).
    pub body_resistance: Matrix6<f64>,
}

impl RftSolution {
    /// Forward speed, m/s (positive nose-first).
    pub fn forward_speed(&self) -> f64 {
        self.velocity.x
    }

    /// The body's counter-rotation rate, rad/s: positive when the body turns opposite to the tail.
    pub fn body_rate(&self) -> f64 {
        -self.angular_velocity.x * self.tail_rate.signum()
    }

    /// Velocities when the tail has turned by `psi` relative to the body: the whole problem is
    /// rotated about the axis (the body is axisymmetric), so the solution rotates with it.
    pub fn at_relative_phase(&self, psi: f64) -> (Vector3<f64>, Vector3<f64>) {
        let r = nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), psi);
        (r * self.velocity, r * self.angular_velocity)
    }
}

/// Solve the free-swimming problem of `case` with `options`.
pub fn solve(case: &Case, options: RftOptions) -> Result<RftSolution, RftError> {
    let d = case.fluid.length_unit;
    let mu = case.fluid.viscosity;
    let b = case.tail.amplitude * d;
    let lambda = case.tail.wavelength * d;
    let r = case.tail.filament_radius * d;
    let thesis = options.variant == RftVariant::Thesis;

    let coefficients = match options.coefficients {
        Coefficients::Lighthill => {
            let mu_l = if thesis { case.rft.lighthill.thesis_viscosity.unwrap_or(mu) } else { mu };
            lighthill(mu_l, b, lambda, r, case.rft.lighthill.periods)
        }
        Coefficients::Lauga => {
            lauga_wall_average(mu, b, r, case.channel.radius * d, case.rft.lauga.helix_axis_offset * d)
                .ok_or(RftError::WallTooClose)?
        }
    };

    let helix = case.tail.helix();
    let (element, tangent) = if thesis {
        (LengthElement::Axial, TangentForm::WithoutEnvelopeSlope)
    } else {
        (LengthElement::Arc, TangentForm::Exact)
    };
    let kt = tail_resistance(&helix, coefficients.cn, coefficients.ct, d, element, tangent);

    // Body drag about its centre.
    let spheroid = ProlateSpheroid { c: 0.5 * case.body.total_length() * d, a: case.body.radius * d };
    let tuned = match options.coefficients {
        Coefficients::Lighthill => &case.rft.lighthill.drag,
        Coefficients::Lauga => &case.rft.lauga.drag,
    };
    let tuned_scale = if thesis { 1.0 } else { mu / case.rft.tuned_viscosity };
    let mut drag = if thesis { spheroid.thesis_slender(mu) } else { spheroid.exact(mu) };
    if options.body_drag == BodyDrag::Tuned {
        drag.axial = tuned.axial_drag * tuned_scale;
        drag.axial_rotation = tuned.rotational_drag * tuned_scale;
    }
    let centre = if thesis { Vector3::zeros() } else { Vector3::new(spheroid.c, 0.0, 0.0) };
    let kb = body_resistance(&drag, centre);

    // Left-handed helices swim forward when the tail turns about -x (module docs of
    // meshing::helix); the body counter-rotates.
    let tail_rate = -case.tail.helix().handedness().chi() * 2.0 * PI * case.fluid.frequency;

    let mut a = kt;
    a.column_mut(3).fill(0.0);
    if thesis {
        a.row_mut(3).fill(0.0);
    }
    a += kb;
    let rhs: Vector6<f64> = -tail_rate * kt.column(3);

    // The thesis' rigid lateral body drag locks the lateral velocities at zero.
    let free: Vec<usize> = if thesis { vec![0, 3] } else { (0..6).collect() };
    let n = free.len();
    let am = DMatrix::from_fn(n, n, |i, j| a[(free[i], free[j])]);
    let bm = DVector::from_fn(n, |i, _| rhs[free[i]]);
    let x = am.lu().solve(&bm).ok_or(RftError::Singular)?;
    let mut full = Vector6::zeros();
    for (i, &k) in free.iter().enumerate() {
        full[k] = x[i];
    }
    if !full.iter().all(|v| v.is_finite()) {
        return Err(RftError::Singular);
    }
    Ok(RftSolution {
        options,
        coefficients,
        tail_rate,
        velocity: Vector3::new(full[0], full[1], full[2]),
        angular_velocity: Vector3::new(full[3], full[4], full[5]),
        tail_resistance: kt,
        body_resistance: kb,
    })
}

impl RftSolution {
    /// The result record of this solution for `case`.
    pub fn to_record(&self, case: &Case) -> crate::record::RftRecord {
        let f = case.fluid.frequency;
        let d = case.fluid.length_unit;
        let u = self.forward_speed();
        let w = self.body_rate();
        crate::record::RftRecord {
            schema_version: crate::record::SCHEMA_VERSION,
            summary: crate::record::Summary {
                case: case.case.name.clone(),
                set: case.case.set.as_str().to_string(),
                model: self.options.label(),
                preset: None,
                f_hz: f,
                amplitude_mm: case.tail.amplitude * d * 1e3,
                wavelength_mm: case.tail.wavelength * d * 1e3,
                u_m_s: u,
                omega_hz: w / (2.0 * PI),
                u_star: u / (f * d),
                omega_star: w / f,
                q_star: None,
                cn: Some(self.coefficients.cn),
                ct: Some(self.coefficients.ct),
                u_over_v: u / crate::record::wave_speed(f, case.tail.amplitude * d, case.tail.wavelength * d),
            },
            lateral_velocity_m_s: [self.velocity.y, self.velocity.z],
            lateral_angular_velocity_rad_s: [self.angular_velocity.y, self.angular_velocity.z],
            tail_rate_rad_s: self.tail_rate,
        }
    }
}
