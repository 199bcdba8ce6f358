//! Criterion benches of the finite-element core on the sphere-in-tube meshes of
//! `meshing::structured` (docs/performance.md). Default: about 68k DOFs; set
//! `HELISIM_BENCH_LARGE=1` for about 160k and 310k DOFs as well (minutes per sample), and
//! `HELISIM_BENCH_HUGE=1` for about 530k.
//!
//! `cargo bench --bench fem`

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use helisim::fem::assembly::{assemble_stokes, stokes_pattern};
use helisim::fem::element::Rules;
use helisim::fem::stokes::Loads;
use helisim::fem::{Stokes, TaylorHood};
use meshing::mesh::markers;
use meshing::structured::sphere_in_closed_tube;

fn sizes() -> Vec<(usize, usize)> {
    let mut s = vec![(6, 12)];
    if std::env::var_os("HELISIM_BENCH_LARGE").is_some() {
        s.extend([(8, 16), (10, 20)]);
    }
    if std::env::var_os("HELISIM_BENCH_HUGE").is_some() {
        s.push((12, 24));
    }
    s
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("stokes");
    g.sample_size(10);
    for (n, layers) in sizes() {
        let mesh = sphere_in_closed_tube(0.3, 1.0, 4.0, n, layers).unwrap();
        let th = TaylorHood::new(&mesh);
        let dofs = th.len();
        let rules = Rules::default();
        let mut matrix = stokes_pattern(&mesh, &th);
        g.bench_with_input(BenchmarkId::new("assembly", dofs), &dofs, |b, _| {
            b.iter(|| assemble_stokes(&mesh, &th, 1.0, &rules, &mut matrix))
        });
        g.bench_with_input(BenchmarkId::new("pattern+assembly+factorisation+solve", dofs), &dofs, |b, _| {
            b.iter(|| {
                let s = Stokes::new(&mesh, 1.0, &[markers::WALL, markers::BODY], true).unwrap();
                let loads = Loads {
                    dirichlet: &|m, _| if m == markers::BODY { [1.0, 0.0, 0.0] } else { [0.0; 3] },
                    traction: &[],
                    body_force: None,
                };
                s.solve(&loads).unwrap()
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
