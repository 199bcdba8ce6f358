//! Criterion benches of the swimmer pipeline (docs/performance.md): meshing B3 in channel 1 at
//! the coarse and standard presets, and a whole free-swimming solve at the coarse preset, with
//! the thesis' two degrees of freedom and with all six (`HELISIM_BENCH_SOLVE=1`; 5-10 s per
//! sample).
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
    if std::env::var_os("HELISIM_BENCH_SOLVE").is_some() {
        let (mesh, _) = swimmer_mesh(&d, &MeshSizes::preset(Preset::Coarse)).unwrap();
        g.bench_function("free swimming B3 coarse (factorisation + 3 solves)", |b| {
            b.iter(|| free_swimming(&mesh, 1.0).unwrap())
        });
        let six = Setup { six_dof: true, ..Setup::default() };
        g.bench_function("free swimming B3 coarse, six DOFs (factorisation + 7 solves)", |b| {
            b.iter(|| free_swimming_in(&mesh, 1.0, TailMotion::RigidRotation, six).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
