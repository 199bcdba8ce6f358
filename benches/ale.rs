//! Criterion bench of one ALE Navier–Stokes step with the implicit 2-DOF swimmer: a sphere
//! (the "swimmer", free to translate and turn about x) in a closed tube whose mesh turns rigidly
//! about x (the rotating-mesh mode of docs/methods/ale.md), the tube wall sliding axially. About 68k
//! DOFs; the step is assembly + the bordered GMRES with a reused, rotated factorisation.
//!
//! `cargo bench --bench ale`

use criterion::{criterion_group, criterion_main, Criterion};
use helisim::ale::transient::BoundaryPoint;
use helisim::ale::{Accordion, AleFlow, AleSettings, FreeSwimmer, MeshMotion, MotionKind};
use meshing::mesh::markers;
use meshing::structured::sphere_in_closed_tube;

fn bench(c: &mut Criterion) {
    let mesh = sphere_in_closed_tube(0.3, 1.0, 4.0, 6, 12).unwrap();
    let motion = MeshMotion {
        kind: MotionKind::RigidRotation { wall: None },
        accordion: Accordion { ends: (-4.0, 4.0), swimmer: (-1.0, 1.0) },
        tail_rate: -2.0 * std::f64::consts::PI,
    };
    let bc = |p: &BoundaryPoint| {
        if p.marker == markers::WALL {
            [(2.0 * std::f64::consts::PI * p.t).sin(), 0.0, 0.0]
        } else {
            [0.0; 3]
        }
    };
    let a: f64 = 0.3;
    let swimmer = FreeSwimmer {
        body: markers::BODY,
        tail: markers::TAIL,
        mass: 4.0 / 3.0 * std::f64::consts::PI * a.powi(3),
        inertia: 8.0 / 15.0 * std::f64::consts::PI * a.powi(5),
    };
    let mut settings = AleSettings::new(1.0 / 0.05, 1.0, 1.0 / 16.0);
    settings.pin_pressure = true;
    let mut flow = AleFlow::new(&mesh, &motion, &[markers::WALL, markers::BODY], &bc, Some(swimmer), settings).unwrap();
    // The first step factorises; the benchmark measures the steps that reuse it.
    flow.step().unwrap();
    let dofs = flow.dofs().len();
    let mut g = c.benchmark_group("ale");
    g.sample_size(10);
    g.bench_function(format!("step (rotating mesh, {dofs} DOFs)"), |b| b.iter(|| flow.step().unwrap()));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
