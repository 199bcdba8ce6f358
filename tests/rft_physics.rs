//! RFT against cases with known answers, and the symmetries any correct model must have.

use helisim::case::{BodyDrag, Case, Coefficients, HandednessKind, RftVariant};
use helisim::rft::resistance::{tail_resistance, LengthElement, TangentForm};
use helisim::rft::{solve, trajectory, RftOptions};
use meshing::{Envelope, Handedness, Helix};

use crate::util::{load, rel};

fn opts(variant: RftVariant, coefficients: Coefficients) -> RftOptions {
    RftOptions { variant, coefficients, body_drag: BodyDrag::Tuned }
}

const ALL: [(RftVariant, Coefficients); 4] = [
    (RftVariant::Thesis, Coefficients::Lighthill),
    (RftVariant::Thesis, Coefficients::Lauga),
    (RftVariant::Corrected, Coefficients::Lighthill),
    (RftVariant::Corrected, Coefficients::Lauga),
];

#[test]
fn straight_rod_does_not_propel() {
    let mut case = load("channel1-experiment", "B3");
    case.tail.amplitude = 0.0;
    for (v, c) in ALL {
        let s = solve(&case, opts(v, c)).unwrap();
        assert!(s.velocity.norm() < 1e-15, "{v:?} {c:?}: {}", s.velocity);
        // A straight rod spinning on the axis exerts a torque only through the tail's own
        // rotation, which the thesis' model has no term for (it has no filament spin).
        assert!(s.angular_velocity.x.abs() < 1e-12, "{v:?} {c:?}");
    }
}

#[test]
fn uniform_helix_resistance_matches_the_closed_form() {
    // For a uniform helix t_x^2 = alpha^2 along the whole tail, so over the arc length L / alpha
    // K_xx = -(Cn (1 - alpha^2) + Ct alpha^2) L / alpha and the thrust coupling
    // K_x,wx = -(Cn - Ct) B^2 k alpha L.
    let (b, lambda, l, cn, ct) = (0.3, 1.2, 4.8, 30.0, 18.0);
    let h = Helix::new(b, lambda, l, Envelope::Uniform, Handedness::Left, 0.0).unwrap();
    let k = tail_resistance(&h, cn, ct, 1.0, LengthElement::Arc, TangentForm::Exact);
    let kw = 2.0 * std::f64::consts::PI / lambda;
    let alpha = 1.0 / (1.0 + b * b * kw * kw).sqrt();
    let kxx = -(cn * (1.0 - alpha * alpha) + ct * alpha * alpha) * l / alpha;
    let kxw = -(cn - ct) * b * b * kw * alpha * l;
    assert!(rel(k[(0, 0)], kxx).abs() < 1e-12, "{} {kxx}", k[(0, 0)]);
    assert!(rel(k[(0, 3)], kxw).abs() < 1e-12, "{} {kxw}", k[(0, 3)]);
}

#[test]
fn corrected_variant_is_independent_of_viscosity() {
    // Every drag of the corrected model scales with viscosity (the tuned ones through
    // rft.tuned_viscosity), so U and Omega do not change.
    let case = load("channel1-experiment", "C3");
    let mut thick = case.clone();
    thick.fluid.viscosity *= 2.0;
    for c in [Coefficients::Lighthill, Coefficients::Lauga] {
        let a = solve(&case, opts(RftVariant::Corrected, c)).unwrap();
        let b = solve(&thick, opts(RftVariant::Corrected, c)).unwrap();
        assert!(rel(b.forward_speed(), a.forward_speed()).abs() < 1e-12);
        assert!(rel(b.body_rate(), a.body_rate()).abs() < 1e-12);
        assert!((b.velocity - a.velocity).norm() < 1e-12 * a.velocity.norm());
    }
}

#[test]
fn a_mirrored_swimmer_swims_the_same_way_with_reversed_rotations() {
    let case = load("channel1-experiment", "B4");
    let mut mirror: Case = case.clone();
    mirror.tail.handedness = HandednessKind::Right;
    for (v, c) in ALL {
        let a = solve(&case, opts(v, c)).unwrap();
        let b = solve(&mirror, opts(v, c)).unwrap();
        assert!(a.forward_speed() > 0.0, "{v:?} {c:?}: the swimmer must go nose first");
        assert!(a.body_rate() > 0.0, "{v:?} {c:?}: the body must counter-rotate");
        assert!(rel(b.forward_speed(), a.forward_speed()).abs() < 1e-10);
        assert!(rel(b.body_rate(), a.body_rate()).abs() < 1e-10);
        assert_eq!(a.tail_rate, -b.tail_rate);
        assert!((a.angular_velocity.x + b.angular_velocity.x).abs() < 1e-10 * a.angular_velocity.x.abs());
    }
}

#[test]
fn speed_scales_with_frequency() {
    let case = load("channel1-experiment", "D4");
    let mut fast = case.clone();
    fast.fluid.frequency *= 3.0;
    for (v, c) in ALL {
        let a = solve(&case, opts(v, c)).unwrap();
        let b = solve(&fast, opts(v, c)).unwrap();
        assert!(rel(b.forward_speed(), 3.0 * a.forward_speed()).abs() < 1e-12);
        assert!(rel(b.body_rate(), 3.0 * a.body_rate()).abs() < 1e-12);
    }
}

#[test]
fn thesis_tuned_drags_act_on_their_own_velocity_only() {
    // The thesis (section 5.1.1.1): tuning the rotational drag changes only Omega, the linear
    // drag only U.
    let case = load("channel1-experiment", "C2");
    let mut tuned = case.clone();
    tuned.rft.lighthill.drag.rotational_drag *= 2.0;
    let a = solve(&case, opts(RftVariant::Thesis, Coefficients::Lighthill)).unwrap();
    let b = solve(&tuned, opts(RftVariant::Thesis, Coefficients::Lighthill)).unwrap();
    assert_eq!(a.forward_speed(), b.forward_speed());
    assert!(rel(b.body_rate(), 0.5 * a.body_rate()).abs() < 1e-12);
}

#[test]
fn corrected_model_has_lateral_motion_and_differs_from_the_thesis() {
    let case = load("channel1-experiment", "D3");
    let t = solve(&case, opts(RftVariant::Thesis, Coefficients::Lighthill)).unwrap();
    let c = solve(&case, opts(RftVariant::Corrected, Coefficients::Lighthill)).unwrap();
    assert_eq!(t.velocity.y, 0.0);
    assert!(c.velocity.y.hypot(c.velocity.z) > 1e-3 * c.velocity.x.abs());
    assert!(rel(c.forward_speed(), t.forward_speed()).abs() > 1e-3);
}

#[test]
fn prolate_body_drag_is_the_exact_spheroid_in_the_corrected_model() {
    let case = load("channel1-experiment", "B3");
    let s = solve(
        &case,
        RftOptions { body_drag: BodyDrag::Prolate, ..opts(RftVariant::Corrected, Coefficients::Lighthill) },
    )
    .unwrap();
    let spheroid = helisim::rft::resistance::ProlateSpheroid { c: 0.02, a: 0.0079 }.exact(5.6);
    assert!(rel(-s.body_resistance[(0, 0)], spheroid.axial).abs() < 1e-14);
    assert!(rel(-s.body_resistance[(3, 3)], spheroid.axial_rotation).abs() < 1e-14);
}

#[test]
fn thesis_trajectory_is_a_straight_screw_motion() {
    let case = load("channel1-experiment", "A4");
    let s = solve(&case, opts(RftVariant::Thesis, Coefficients::Lighthill)).unwrap();
    let duration = 10.0 / case.fluid.frequency;
    let path = trajectory::integrate(&s, duration, 100);
    let end = path.last().unwrap();
    assert!(rel(end.position.x, s.forward_speed() * duration).abs() < 1e-10);
    assert!(end.position.y.abs() < 1e-15 && end.position.z.abs() < 1e-15);
    let (axis, angle) = end.orientation.axis_angle().unwrap();
    let turned = angle * axis.x.signum();
    let expected = (s.angular_velocity.x * duration).rem_euclid(2.0 * std::f64::consts::PI);
    let got = turned.rem_euclid(2.0 * std::f64::consts::PI);
    assert!((got - expected).abs() < 1e-8, "{got} {expected}");
}

#[test]
fn corrected_trajectory_advances_on_a_helical_path() {
    let case = load("channel1-experiment", "D3");
    let s = solve(&case, opts(RftVariant::Corrected, Coefficients::Lighthill)).unwrap();
    let duration = 20.0 / case.fluid.frequency;
    let path = trajectory::integrate(&s, duration, 400);
    let end = path.last().unwrap();
    // Mean advance along x within a few percent of U (the wobble tilts the axis a little).
    let mean = end.position.x / duration;
    assert!(rel(mean, s.forward_speed()).abs() < 0.05, "{mean} {}", s.forward_speed());
    // The lateral excursion stays bounded (a helix around a straight mean path).
    let max_r = path.iter().map(|p| p.position.y.hypot(p.position.z)).fold(0.0, f64::max);
    assert!(max_r < 0.1 * end.position.x.abs());
}

#[test]
fn projector_form_equals_the_frenet_serret_frame_form() {
    // The thesis builds C_RCR = R C_nt R^T with R = [b n t] the Frenet-Serret frame (eqs
    // 3.12-3.16, 3.43). Since the binormal and normal coefficients are equal, this is the
    // projector -(Cn (I - t t^T) + Ct t t^T) used in resistance.rs: check it at points of a helix.
    use nalgebra::{Matrix3, Vector3};
    let h = Helix::new(0.3, 1.2, 4.8, Envelope::Gaussian { width: 0.3 }, Handedness::Left, 0.0).unwrap();
    let (cn, ct) = (30.0, 18.0);
    for k in 1..20 {
        let s = 4.8 * k as f64 / 20.0;
        let e = 1e-4;
        let d1 = h.derivative(s);
        let d2 = (h.derivative(s + e) - h.derivative(s - e)) / (2.0 * e);
        let t = d1.normalize();
        let b = d1.cross(&d2).normalize();
        let n = b.cross(&t);
        let r = Matrix3::from_columns(&[b, n, t]);
        let c = Matrix3::from_diagonal(&Vector3::new(-cn, -cn, -ct));
        let frenet = r * c * r.transpose();
        let projector = -(cn * (Matrix3::identity() - t * t.transpose()) + ct * t * t.transpose());
        assert!((frenet - projector).norm() < 1e-9, "s = {s}");
    }
}
