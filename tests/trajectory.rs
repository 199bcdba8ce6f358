//! `helisim trajectory`: the path of a swimmer free along, across and about the channel's axis.

use helisim::app::trajectory::{trajectory, TrajectoryOptions};
use helisim::case::schema::Uses;
use helisim::case::Case;

use crate::util::{cheap_case, helisim, tempdir};

fn cheap(fields: &[(&str, &str)]) -> Case {
    let text = cheap_case("channel2-center", fields);
    Case::from_toml_str_for(&text, "B3star.toml", Uses::RUN).unwrap()
}

/// A centred swimmer without weight stays on the axis (its lateral velocity turns with the tail
/// and averages out), swims at `run`'s speed, and every step's resistance matrix is symmetric
/// and positive definite.
#[test]
fn a_weightless_centred_swimmer_stays_on_the_axis_at_runs_speed() {
    let dir = tempdir();
    let case = cheap(&[("dynamics.revolutions", "0.5"), ("dynamics.steps_per_revolution", "4")]);
    let o = trajectory(&case, dir.path(), &TrajectoryOptions::default()).unwrap();
    assert_eq!(o.steps.len(), 3);
    let run = helisim::app::run::run(
        &case,
        &dir.path().join("run"),
        &helisim::app::run::RunOptions { jobs: 1, tag: String::new(), force: false },
    )
    .unwrap();
    let u = run.record.summary.u_star;
    for s in &o.steps {
        println!("t {:.2}: ({:+.2e}, {:+.2e}), U* {:.5e} against run's {u:.5e}", s.t, s.y, s.z, s.u_x);
        assert!(s.y.hypot(s.z) < 0.005, "left the axis: {s:?}");
        assert!(((s.u_x - u) / u).abs() < 0.02, "U* {} against run's {u}", s.u_x);
        assert_eq!(s.contact, 0);
    }
    for r in &o.resistance {
        assert!(r.asymmetry < 1e-6, "asymmetric by {:.1e}", r.asymmetry);
        assert!(r.smallest_eigenvalue_ratio > 0.0, "not positive definite");
    }
    let csv = std::fs::read_to_string(dir.path().join("trajectory.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    for col in ["t", "x", "y", "z", "qw", "qx", "qy", "qz", "wall_clearance", "u_x", "u_y", "u_z"] {
        assert!(header.split(',').any(|c| c == col), "trajectory.csv lacks {col}: {header}");
    }
    assert_eq!(std::fs::read_to_string(dir.path().join("resistance.jsonl")).unwrap().lines().count(), 3);
}

/// A swimmer heavier than the oil sinks towards the floor, its clearance shrinking but never
/// negative (the cut at the wall itself: `app::trajectory`'s unit tests).
#[test]
fn a_heavy_swimmer_sinks_towards_the_floor() {
    let dir = tempdir();
    let case = cheap(&[
        ("dynamics.revolutions", "0.5"),
        ("dynamics.steps_per_revolution", "2"),
        ("dynamics.gravity", "9.81"),
        ("dynamics.body_density", "1400"),
        ("output.vtk", "true"),
    ]);
    let o = trajectory(&case, dir.path(), &TrajectoryOptions::default()).unwrap();
    println!("{:?}", o.steps.iter().map(|s| (s.z, s.u_z, s.wall_clearance, s.contact)).collect::<Vec<_>>());
    let (first, last) = (&o.steps[0], o.steps.last().unwrap());
    assert!(first.u_z < 0.0 && last.z < first.z, "does not sink: {first:?} {last:?}");
    assert!(last.wall_clearance < first.wall_clearance && last.wall_clearance > 0.0);
    let pvd = std::fs::read_to_string(dir.path().join("trajectory.pvd")).unwrap();
    assert_eq!(pvd.matches("swimmer_").count(), 2, "{pvd}");
    assert!(dir.path().join("trajectory-section.png").exists());
}

/// A restart continues only from a checkpoint of the same settings; densities must be
/// positive.
#[test]
fn a_trajectory_refuses_a_foreign_checkpoint_and_a_negative_density() {
    let dir = tempdir();
    let case = dir.path().join("B3.toml");
    std::fs::write(&case, cheap_case("channel2-center", &[])).unwrap();
    std::fs::write(dir.path().join("checkpoint.json"), r#"{"fingerprint": "other", "steps": [], "resistance": []}"#)
        .unwrap();
    let o = helisim(&["trajectory", case.to_str().unwrap(), "--out", dir.path().to_str().unwrap(), "--restart"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("checkpoint") && err.contains("other settings"), "{err}");
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, cheap_case("channel2-center", &[("dynamics.body_density", "-1")])).unwrap();
    let o = helisim(&["trajectory", bad.to_str().unwrap(), "--out", dir.path().join("o").to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("dynamics.body_density") && err.contains("-1"), "{err}");
}
