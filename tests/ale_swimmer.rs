//! The ALE method on a thesis robot: in the Stokes limit it must reproduce
//! the quasi-steady mobility of the same tail model on the same mesh, and at the thesis'
//! Reynolds number approach it within the inertial correction.

use helisim::ale::swimmer::{last_revolution, AleCase};
use helisim::case::AleMotion;
use helisim::swimming::{free_swimming_with, TailMotion};

use crate::util::{load, rel};

/// B3 on the channel-1 axis in a shortened channel (length 16: the comparison is on one mesh,
/// so the channel length only has to be the same for both methods), coarse preset.
fn short_b3(motion: AleMotion) -> helisim::case::Case {
    short_b3_in("channel1-center", motion)
}

fn short_b3_in(set: &str, motion: AleMotion) -> helisim::case::Case {
    let mut c = load(set, "B3");
    c.channel.length = 16.0;
    c.mesh.preset = helisim::case::MeshPreset::Coarse;
    c.ale.motion = motion;
    c.validate().unwrap();
    c
}

#[test]
fn ale_without_inertia_is_the_quasi_steady_mobility_on_the_same_mesh() {
    // Off the axis: the rotating mesh with its wall map and the thesis' travelling wave (the
    // mesh slides along the tail), whose mesh deforms outside the body's radius.
    let mut off = short_b3_in("channel1-offcenter", AleMotion::RigidRotation);
    off.solver.tail_model = helisim::case::TailModel::TravellingWave;
    for (label, case) in [
        ("rotating", short_b3(AleMotion::RigidRotation)),
        ("deforming", short_b3(AleMotion::Wave)),
        ("rotating off-centre", off),
    ] {
        let mut run = AleCase::new(&case).unwrap();
        // Stokes limit: no fluid or swimmer inertia; every step is then a Stokes solve.
        run.settings.rho = 0.0;
        // An identity to check, not a physical tolerance: solve tightly (the default 1e-9
        // leaves U at the 1e-6 level).
        run.settings.gmres_tolerance = 1e-11;
        run.swimmer.mass = 0.0;
        run.swimmer.inertia = 0.0;
        run.total_steps = 1;
        let mut mesh = None;
        let samples = run
            .run(None, |flow, _, _| {
                mesh = Some(flow.mesh.clone());
                Ok(())
            })
            .unwrap();
        let mesh = mesh.unwrap();
        let t = samples[0].t;
        let chi = case.tail.helix().handedness().chi();
        let helix = helisim::ale::swimmer::travelling_wave(&case)
            .then(|| run.reference_helix.rotated(run.motion.tail_rate * t));
        let tail = helix.as_ref().map_or(TailMotion::RigidRotation, TailMotion::TravellingWave);
        let qs = free_swimming_with(&mesh, chi, tail).unwrap();
        let s = samples[0];
        println!(
            "{label}: ALE U* {:.6e} Omega* {:.6} Q* {:.5e}; quasi-steady {:.6e} {:.6} {:.5e}",
            s.u_star, s.omega_star, s.q_star, qs.u_star, qs.omega_star, qs.q_star
        );
        assert!(rel(s.u_star, qs.u_star).abs() < 1e-6, "{label} U");
        assert!(rel(s.omega_star, qs.omega_star).abs() < 1e-6, "{label} Omega");
        assert!(rel(s.q_star, qs.q_star).abs() < 1e-5, "{label} Q");
    }
}

#[test]
fn ale_at_the_thesis_reynolds_number_approaches_the_quasi_steady_state() {
    // Rigid rotation on the axis: the periodic state is steady in the rotating frame, reached
    // on the viscous time scale (about half a revolution at Re = 0.05).
    let case = short_b3(AleMotion::RigidRotation);
    let mut run = AleCase::new(&case).unwrap();
    // 16 steps per revolution are within 0.2 % of the converged time step (docs/methods/ale.md).
    run.steps_per_revolution = 16;
    run.settings.dt = 1.0 / 16.0;
    run.total_steps = 16;
    let samples = run.run(None, |_, _, _| Ok(())).unwrap();
    // The second half revolution (steady in the rotating frame after the start-up).
    let last = last_revolution(&samples[8..], 8).unwrap();
    let qs = run.quasi_steady().unwrap();
    let (du, dw) = (rel(last.u_star.avg, qs.u_star), rel(last.omega_star.avg, qs.omega_star));
    println!(
        "Re = {:.4}: ALE U* {:.6e} Omega* {:.6} over t = 0.5..1; quasi-steady {:.6e} {:.6}; differences {:+.3} % {:+.3} %",
        1.0 / run.settings.mu,
        last.u_star.avg,
        last.omega_star.avg,
        qs.u_star,
        qs.omega_star,
        100.0 * du,
        100.0 * dw
    );
    assert!(du.abs() < 0.01 && dw.abs() < 0.01);
    // Steady in the rotating frame: the spread over the half revolution is small.
    assert!((last.u_star.max - last.u_star.min) / qs.u_star < 2e-3);
}
