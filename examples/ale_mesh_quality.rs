//! Quality of the thesis' deforming ALE mesh over one revolution: for each case, the reference
//! mesh (straight tail, coarse preset) moved by the case's motion at 16 phases; prints the
//! smallest dihedral angle and curved Jacobian ratio and the number of inverted elements.
//!
//! `cargo run --release --example ale_mesh_quality -- cases/channel1-center/*.toml`; with
//! `HISTORY=file.csv` also writes `t, min dihedral, min Jacobian ratio` of the last case per phase,
//! with `WHERE=1` lists every inverted element with its reference position, with
//! `MOTION=rigid-rotation` moves the rotating mesh instead (off the axis with its wall map). The meshes are the
//! solver's: the run's mid-node rule (`MidNodes::Guarded`) included.

use helisim::ale::swimmer::AleCase;
use helisim::ale::transient::{deformed_quality, element_ratio, moved_meshes};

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
        // MOTION=rigid-rotation: the rotating mesh (off the axis with its wall map) and the thesis'
        // travelling wave; otherwise the thesis' deforming mesh.
        if std::env::var("MOTION").as_deref() == Ok("rigid-rotation") {
            case.ale.motion = helisim::case::AleMotion::RigidRotation;
            case.solver.tail_model = helisim::case::TailModel::TravellingWave;
        } else {
            case.ale.motion = helisim::case::AleMotion::Wave;
        }
        let run = match AleCase::new(&case) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("{f}: {e}");
                continue;
            }
        };
        let (mut ratio, mut at, mut inverted, mut dihedral) = (f64::INFINITY, 0.0, 0, 180.0f64);
        let mut history = String::from("t,min_dihedral_deg,min_jacobian,inverted\n");
        let times: Vec<f64> = (0..16).map(|k| k as f64 / 16.0).collect();
        // The meshes the solver will see: the mid-node rule of the run's settings included.
        let (meshes, linearised, damped) = moved_meshes(&run.mesh, &run.motion, run.settings.mid_nodes, &times);
        for (&t, m) in times.iter().zip(&meshes) {
            let (d, r, _) = deformed_quality(m);
            let inverted_now: Vec<usize> = (0..m.tets.len()).filter(|&t| element_ratio(m, t) <= 0.0).collect();
            let bad = inverted_now.len();
            history.push_str(&format!("{t},{d:.4},{r:.4},{bad}\n"));
            if std::env::var("WHERE").is_ok() {
                for &e in &inverted_now {
                    let x = run.mesh.tet_points(e);
                    let c = [0, 1, 2].map(|i| (x[0][i] + x[1][i] + x[2][i] + x[3][i]) / 4.0);
                    eprintln!(
                        "  t = {t}: tet {e} at reference x {:.3}, rho {:.3} (reference Jacobian ratio {:.3}, now {:.3})",
                        c[0],
                        c[1].hypot(c[2]),
                        run.mesh.jacobian_ratios(e),
                        m.jacobian_ratios(e)
                    );
                }
            }
            if r < ratio {
                (ratio, at) = (r, t);
            }
            inverted = inverted.max(bad);
            dihedral = dihedral.min(d);
        }
        println!(
            "{} {}: {} tets; min dihedral {dihedral:.2} deg, min Jacobian ratio {ratio:.3} (t = {at:.3}), at most {inverted} inverted elements ({linearised} mid-nodes linearised, {damped} nodes damped)",
            case.case.set.as_str(),
            case.case.name,
            run.mesh.tets.len(),
        );
        if let Ok(path) = std::env::var("HISTORY") {
            std::fs::write(path, &history).expect("history file");
        }
    }
}
