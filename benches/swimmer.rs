//! Criterion benches of the swimmer pipeline (docs/performance.md): meshing B3 in channel 1 at
//! the coarse and standard presets, on the axis and 0.11 from the wall, and a whole free-swimming
//! solve at the coarse preset, with the thesis' two degrees of freedom and with all six, and one
//! configuration of a trajectory (B3* in channel 2: mesh, factorisation and seven solves)
//! (`HELISIM_BENCH_SOLVE=1`; 5-15 s per sample).
//!
//! `cargo bench --bench swimmer`

use criterion::{criterion_group, criterion_main, Criterion};
use helisim::case::Case;
use helisim::swimming::{domain, free_swimming, free_swimming_in, Setup, TailMotion};
use meshing::swimmer::{swimmer_mesh, MeshSizes, Preset};

fn b3() -> Case {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/cases/channel1-center/B3.toml");
    Case::load(std::path::Path::new(path)).unwrap()
}

fn bench(c: &mut Criterion) {
    let case = b3();
    let d = domain(&case);
    let mut g = c.benchmark_group("swimmer");
    g.sample_size(10);
    for (name, preset) in [("mesh B3 coarse", Preset::Coarse), ("mesh B3 standard", Preset::Standard)] {
        g.bench_function(name, |b| b.iter(|| swimmer_mesh(&d, &MeshSizes::preset(preset)).unwrap()));
    }
    let near = meshing::geometry::SwimmerDomain { offset: 0.9, ..d.clone() };
    g.bench_function("mesh B3 coarse 0.11 from the wall", |b| {
        b.iter(|| swimmer_mesh(&near, &MeshSizes::preset(Preset::Coarse)).unwrap())
    });
    if std::env::var_os("HELISIM_BENCH_SOLVE").is_some() {
        let (mesh, _) = swimmer_mesh(&d, &MeshSizes::preset(Preset::Coarse)).unwrap();
        g.bench_function("free swimming B3 coarse (factorisation + 3 solves)", |b| {
            b.iter(|| free_swimming(&mesh, 1.0).unwrap())
        });
        let six = Setup { six_dof: true, ..Setup::default() };
        g.bench_function("free swimming B3 coarse, six DOFs (factorisation + 7 solves)", |b| {
            b.iter(|| free_swimming_in(&mesh, 1.0, TailMotion::RigidRotation, six).unwrap())
        });
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/cases/channel2-center/B3star.toml");
        let b3star = Case::load(std::path::Path::new(path)).unwrap();
        let d2 = domain(&b3star);
        g.bench_function("trajectory configuration B3* coarse (mesh + factorisation + 7 solves)", |b| {
            b.iter(|| {
                let (m, _) = swimmer_mesh(&d2, &MeshSizes::preset(Preset::Coarse)).unwrap();
                free_swimming_in(&m, 1.0, TailMotion::RigidRotation, six).unwrap()
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
