//! Verification of the ALE Navier–Stokes solver (the translating and rotating
//! sphere, and the implicit rigid-body coupling) on small structured meshes.

use std::f64::consts::PI;

use helisim::ale::transient::BoundaryPoint;
use helisim::ale::{AleFlow, AleSettings, FreeSwimmer, Motion, Scheme};
use helisim::fem::stokes::{Loads, Stokes};
use meshing::mesh::markers;
use meshing::structured::{box_mesh, pipe, sphere_in_closed_tube};
use meshing::TetMesh;

type V3 = [f64; 3];

/// Interior wobble of the unit box: `x = X + eps b(X) (sin 2 pi t, cos 2 pi t, sin 4 pi t)` with
/// the bubble `b = 64 X Y Z (1-X)(1-Y)(1-Z)` vanishing on the boundary. Non-affine: the elements
/// become curved.
struct Wobble(f64);

impl Wobble {
    fn bubble(x: V3) -> f64 {
        64.0 * x[0] * x[1] * x[2] * (1.0 - x[0]) * (1.0 - x[1]) * (1.0 - x[2])
    }
    fn dir(t: f64) -> V3 {
        [(2.0 * PI * t).sin(), (2.0 * PI * t).cos(), (4.0 * PI * t).sin()]
    }
}

impl Motion for Wobble {
    fn position(&self, x: V3, t: f64, _x_sw: f64) -> V3 {
        let (b, d) = (self.0 * Self::bubble(x), Self::dir(t));
        [x[0] + b * d[0], x[1] + b * d[1], x[2] + b * d[2]]
    }
    fn velocity(&self, x: V3, t: f64, _u_sw: f64) -> V3 {
        let b = self.0 * Self::bubble(x);
        [b * 2.0 * PI * (2.0 * PI * t).cos(), -b * 2.0 * PI * (2.0 * PI * t).sin(), b * 4.0 * PI * (4.0 * PI * t).cos()]
    }
}

struct Still;
impl Motion for Still {
    fn position(&self, x: V3, _t: f64, _x_sw: f64) -> V3 {
        x
    }
    fn velocity(&self, _x: V3, _t: f64, _u_sw: f64) -> V3 {
        [0.0; 3]
    }
}

fn unit_box(n: usize, lid: bool) -> TetMesh {
    box_mesh([0.0; 3], [1.0; 3], [n; 3], |f| {
        if lid && f.iter().all(|p| (p[2] - 1.0).abs() < 1e-12) {
            markers::INLET
        } else {
            markers::WALL
        }
    })
    .unwrap()
}

#[test]
fn ale_step_without_inertia_on_a_still_mesh_is_the_stokes_solve() {
    let mesh = pipe(0.5, 0.0, 2.0, 4, 4).unwrap();
    let inflow =
        |m: u8, x: V3| if m == markers::INLET { [1.0 - 4.0 * (x[1] * x[1] + x[2] * x[2]), 0.0, 0.0] } else { [0.0; 3] };
    let stokes = Stokes::new(&mesh, 0.7, &[markers::WALL, markers::INLET], false).unwrap();
    let reference = stokes.solve(&Loads { dirichlet: &inflow, traction: &[], body_force: None }).unwrap();
    let bc = |p: &BoundaryPoint| inflow(p.marker, p.position);
    let mut s = AleSettings::new(0.7, 0.0, 0.1);
    s.gmres_tolerance = 1e-12;
    let mut ale = AleFlow::new(&mesh, &Still, &[markers::WALL, markers::INLET], &bc, None, s).unwrap();
    for _ in 0..2 {
        let r = ale.step().unwrap();
        let q_exact = PI * 0.25 * 0.5; // int (1 - 4 rho^2) over the disc of radius 1/2
        assert!((r.outlet_flux - q_exact).abs() < 2e-3, "flux {}", r.outlet_flux);
    }
    let diff = ale.state.u[0].iter().zip(&reference.values).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    let scale = reference.values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(diff < 1e-9 * scale, "max difference {diff:.3e}");
}

#[test]
fn uniform_flow_is_preserved_on_a_wobbling_mesh() {
    // Discrete geometric conservation: a uniform flow u = V (p constant) stays a discrete
    // solution on an arbitrarily moving (curved) mesh, convection by u - u_m included.
    // (An *accelerating* uniform flow needs p linear in x, which the P1 pressure on curved
    // isoparametric elements does not contain: that is a spatial, not an ALE, error.)
    let mesh = unit_box(3, false);
    let v = [1.0, 0.5, -0.3];
    let bc = |_: &BoundaryPoint| v;
    let mut s = AleSettings::new(0.01, 1.0, 0.05);
    s.pin_pressure = true;
    s.gmres_tolerance = 1e-13;
    let wobble = Wobble(0.08);
    let mut ale = AleFlow::new(&mesh, &wobble, &[markers::WALL], &bc, None, s).unwrap();
    for u in &mut ale.state.u {
        for n in 0..mesh.points.len() {
            u[3 * n..3 * n + 3].copy_from_slice(&v);
        }
    }
    let mut worst: f64 = 0.0;
    for _ in 0..10 {
        let r = ale.step().unwrap();
        for u in ale.state.u[0][..3 * mesh.points.len()].chunks(3) {
            worst = u.iter().zip(&v).fold(worst, |w, (a, b)| w.max((a - b).abs()));
        }
        assert!(r.min_jacobian > 0.0);
    }
    let curved = ale.mesh.curved.iter().filter(|&&c| c).count();
    assert!(curved > mesh.tets.len() / 2, "the wobble curves the elements ({curved})");
    assert!(worst < 1e-11, "uniform flow drifted by {worst:.3e}");
}

#[test]
fn accelerating_uniform_flow_is_exact_on_a_still_mesh() {
    // u = V(t) uniform with p = -rho V'(t) . x is exact for straight elements: the BDF
    // acceleration of the nodal values is balanced by the linear pressure.
    let mesh = unit_box(3, false);
    let v = |t: f64| [1.0 + 0.5 * (2.0 * PI * t).sin(), 0.5, -0.3 * (2.0 * PI * t).cos()];
    let bc = |p: &BoundaryPoint| v(p.t);
    let mut s = AleSettings::new(0.01, 1.0, 0.05);
    s.pin_pressure = true;
    s.gmres_tolerance = 1e-13;
    let mut ale = AleFlow::new(&mesh, &Still, &[markers::WALL], &bc, None, s).unwrap();
    let mut worst: f64 = 0.0;
    for _ in 0..10 {
        let r = ale.step().unwrap();
        let exact = v(r.t);
        for u in ale.state.u[0][..3 * mesh.points.len()].chunks(3) {
            worst = u.iter().zip(&exact).fold(worst, |w, (a, b)| w.max((a - b).abs()));
        }
    }
    assert!(worst < 1e-11, "uniform flow drifted by {worst:.3e}");
}

/// The lid (marker INLET, `z = 1`) slides at `sin(2 pi t)` with a bubble profile.
fn lid(p: &BoundaryPoint) -> V3 {
    if p.marker == markers::INLET {
        let x = p.position;
        [(2.0 * PI * p.t).sin() * 16.0 * x[0] * (1.0 - x[0]) * x[1] * (1.0 - x[1]), 0.0, 0.0]
    } else {
        [0.0; 3]
    }
}

/// The velocity at `t = 0.4` of a lid-driven box (lid speed `sin 2 pi t`) on the wobbling mesh.
fn lid_driven(dt: f64, scheme: Scheme) -> Vec<f64> {
    let mesh = unit_box(2, true);
    let bc = lid;
    let mut s = AleSettings::new(0.05, 1.0, dt);
    s.scheme = scheme;
    s.pin_pressure = true;
    s.gmres_tolerance = 1e-13;
    let wobble = Wobble(0.05);
    let mut ale = AleFlow::new(&mesh, &wobble, &[markers::WALL, markers::INLET], &bc, None, s).unwrap();
    let steps = (0.4 / dt).round() as usize;
    for _ in 0..steps {
        ale.step().unwrap();
    }
    ale.state.u[0][..ale.dofs().velocity_len()].to_vec()
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

#[test]
fn bdf2_converges_at_second_order_in_time_on_a_moving_mesh() {
    // Self-convergence: with u_k the solution at dt_k = dt_0 / 2^k, the differences
    // d_k = |u_k - u_{k+1}| fall by 2^p.
    let dts = [0.04, 0.02, 0.01, 0.005, 0.0025];
    for (scheme, order) in [(Scheme::Bdf2, 2.0), (Scheme::Bdf1, 1.0)] {
        let sols: Vec<Vec<f64>> = dts.iter().map(|&dt| lid_driven(dt, scheme)).collect();
        let diffs: Vec<f64> = sols.windows(2).map(|w| max_diff(&w[0], &w[1])).collect();
        let observed: Vec<f64> = diffs.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
        println!("{scheme:?}: successive differences {diffs:?} observed orders {observed:?}");
        let last = observed[observed.len() - 1];
        assert!((last - order).abs() < 0.15, "{scheme:?}: {observed:?}");
    }
}

#[test]
fn a_free_neutrally_buoyant_sphere_moves_with_a_translating_tube() {
    // Tube walls and caps translating at V(t) e_x: the exact solution is the uniform flow
    // u = V(t) e_x, p = -rho V'(t) x, and a free neutrally buoyant sphere moves with it (its
    // inertia m V' is exactly the pressure force rho V' Vol). A wrong inertia or reaction term
    // would let it lag by about m / drag ~ 0.5 time units.
    let a = 0.5;
    let mesh = sphere_in_closed_tube(a, 1.0, 1.5, 4, 4).unwrap();
    let v = |t: f64| (2.0 * PI * t).sin();
    let bc = |p: &BoundaryPoint| if p.marker == markers::WALL { [v(p.t), 0.0, 0.0] } else { [0.0; 3] };
    let swimmer = FreeSwimmer {
        body: markers::BODY,
        tail: markers::TAIL, // none in this mesh
        mass: 4.0 / 3.0 * PI * a.powi(3),
        inertia: 8.0 / 15.0 * PI * a.powi(5),
    };
    let mut s = AleSettings::new(0.01, 1.0, 0.02);
    s.pin_pressure = true;
    let mut ale = AleFlow::new(&mesh, &Still, &[markers::WALL, markers::BODY], &bc, Some(swimmer), s).unwrap();
    let (mut worst, mut worst_w): (f64, f64) = (0.0, 0.0);
    for _ in 0..25 {
        let r = ale.step().unwrap();
        worst = worst.max((r.u - v(r.t)).abs());
        worst_w = worst_w.max(r.w.abs());
    }
    println!("largest |U - V| {worst:.3e}, |W| {worst_w:.3e}");
    // Curved elements do not contain the linear pressure exactly: a small spurious rotation.
    assert!(worst_w < 1e-4, "spurious rotation {worst_w:.3e}");
    // The discrete sphere's volume differs from 4/3 pi a^3 by the geometric error.
    assert!(worst < 5e-3, "sphere lags the tube by {worst:.3e}");
}

#[test]
fn a_restart_from_a_saved_state_continues_the_same_run() {
    let mesh = unit_box(2, true);
    let bc = lid;
    let mut s = AleSettings::new(0.05, 1.0, 0.05);
    s.pin_pressure = true;
    s.gmres_tolerance = 1e-13;
    let wobble = Wobble(0.05);
    let dirichlet = [markers::WALL, markers::INLET];
    let mut whole = AleFlow::new(&mesh, &wobble, &dirichlet, &bc, None, s).unwrap();
    let mut first = AleFlow::new(&mesh, &wobble, &dirichlet, &bc, None, s).unwrap();
    for _ in 0..6 {
        whole.step().unwrap();
    }
    for _ in 0..3 {
        first.step().unwrap();
    }
    // Through the checkpoint format (JSON).
    let saved = serde_json::to_string(&first.state).unwrap();
    let mut second = AleFlow::new(&mesh, &wobble, &dirichlet, &bc, None, s).unwrap();
    second.restore(serde_json::from_str(&saved).unwrap());
    for _ in 0..3 {
        second.step().unwrap();
    }
    assert_eq!(second.state.step, 6);
    let d = max_diff(&whole.state.u[0], &second.state.u[0]);
    assert!(d < 1e-11, "restart differs by {d:.3e}");
}
