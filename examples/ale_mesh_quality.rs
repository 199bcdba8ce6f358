//! Quality of the thesis' deforming ALE mesh over one revolution: for each case, the reference
//! mesh (straight tail, coarse preset) moved by the exact motion at 16 phases; prints the
//! smallest dihedral angle and curved Jacobian ratio and the number of inverted elements.
//!
//! `cargo run --release --example ale_mesh_quality -- cases/channel1-center/*.toml`; with
//! `HISTORY=file.csv` also writes `t, min dihedral, min Jacobian ratio` of the last case per phase.

use helisim::ale::swimmer::AleCase;
use helisim::ale::transient::deformed_quality;
use meshing::mesh::tet_volume;

fn main() {
    for f in std::env::args().skip(1) {
        let mut case = match helisim::case::Case::load(std::path::Path::new(&f)) {
            Ok(c) => c,
            Err(e) => {
                eprintln!("{e}");
                std::process::exit(2);
            }
        };
        case.mesh.preset = helisim::case::MeshPreset::Coarse;
        case.ale.motion = helisim::case::AleMotion::Wave;
        let run = match AleCase::new(&case) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("{f}: {e}");
                continue;
            }
        };
        let (mut ratio, mut at, mut inverted, mut dihedral) = (f64::INFINITY, 0.0, 0, 180.0f64);
        let mut history = String::from("t,min_dihedral_deg,min_jacobian,inverted\n");
        for k in 0..16 {
            let t = k as f64 / 16.0;
            let mut m = run.mesh.clone();
            for p in &mut m.points {
                *p = run.motion.position(*p, t, 0.0);
            }
            m.update_curved();
            let (d, r, _) = deformed_quality(&m);
            let bad = (0..m.tets.len())
                .filter(|&t| {
                    let x = m.tet_points(t);
                    tet_volume([x[0], x[1], x[2], x[3]]) <= 0.0 || m.jacobian_ratios(t) <= 0.0
                })
                .count();
            history.push_str(&format!("{t},{d:.4},{r:.4},{bad}\n"));
            if r < ratio {
                (ratio, at) = (r, t);
            }
            inverted = inverted.max(bad);
            dihedral = dihedral.min(d);
        }
        println!(
            "{} {}: {} tets; min dihedral {dihedral:.2} deg, min Jacobian ratio {ratio:.3} (t = {at:.3}), at most {inverted} inverted elements",
            case.case.set.as_str(),
            case.case.name,
            run.mesh.tets.len(),
        );
        if let Ok(path) = std::env::var("HISTORY") {
            std::fs::write(path, &history).expect("history file");
        }
    }
}
