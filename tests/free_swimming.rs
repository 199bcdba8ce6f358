//! Free swimming by mobility: symmetry checks (coarse and standard meshes) and the presets' mesh
//! convergence (ignored; the thesis comparison is docs/validation/README.md).

use helisim::swimming::{domain, free_swimming};
use meshing::swimmer::{swimmer_mesh, MeshSizes, Preset};

use crate::util::{cheap_case, helisim, load, tempdir};

/// The coarse preset: the mirror test checks a symmetry, not converged values. (A coarser mesh has
/// elements poor enough that the LDL^T refinement stalls at a residual of 1e-6.)
fn sizes() -> MeshSizes {
    MeshSizes::preset(Preset::Coarse)
}

#[test]
fn centre_case_does_not_depend_on_the_tail_phase() {
    let mut results = Vec::new();
    for phase in [0.0, 90.0] {
        let mut c = load("channel1-center", "B3");
        c.tail.phase_deg = phase;
        // The standard preset: the reaction-traction check below needs it (at the coarse preset
        // the traction-based U* is 12.7 % above the reaction; docs/verification.md).
        let (m, r) = swimmer_mesh(&domain(&c), &MeshSizes::preset(Preset::Standard)).unwrap();
        let fs = free_swimming(&m, 1.0).unwrap();
        println!(
            "B3 phase {phase}: U* {:.5e} Omega* {:.5} Q* {:.4e} ({} tets, {} DOFs)",
            fs.u_star, fs.omega_star, fs.q_star, r.quality.tets, fs.dofs.0
        );
        results.push(fs);
    }
    let (a, b) = (&results[0], &results[1]);
    // The single-precision factor is close enough to the matrix that refinement reaches the
    // 1e-12 residual in a few steps without GMRES: on the isotropic mesh 2 with METIS on the
    // vertex graph (src/fem/ordering.rs), 4-5 with the node graph before it, and 54-74 with the
    // regularisation `delta = 1e-6`, most of them GMRES (src/fem/solver.rs
    // `REGULARISATION_DELTA_SINGLE`). The default mesh's tail shell, with its elements long along
    // the filament, takes more: with one layer 3-4 here and 2-8 over the 93 solves of the 31 CFD
    // cases; with two, whose first layer is 0.021 thick, 7-10 here and 2-11 over the 93 solves.
    for (steps, residual) in a.solves.iter().chain(&b.solves) {
        assert!(*steps <= 12 && *residual < 1e-12, "solve took {steps} steps to residual {residual:.2e}");
    }
    // On the axis the configuration is rotation invariant: only the mesh differs.
    assert!(((a.u_star - b.u_star) / a.u_star).abs() < 0.03, "U* {} vs {}", a.u_star, b.u_star);
    assert!(((a.omega_star - b.omega_star) / a.omega_star).abs() < 0.03, "Omega* {} vs {}", a.omega_star, b.omega_star);
    // Nose-first swimming, body turning against the tail, and the reaction and traction
    // forces close.
    assert!(a.u_star > 0.0 && a.omega_star > 0.0);
    assert!(((a.u_star_traction - a.u_star) / a.u_star).abs() < 0.1);
}

#[test]
fn mirror_image_swims_the_same_way() {
    // A right-handed tail turning the other way is the mirror image (z -> -z) of the left-handed
    // one: same U, same Omega magnitude (positive against its tail).
    let mut results = Vec::new();
    for hand in [helisim::case::HandednessKind::Left, helisim::case::HandednessKind::Right] {
        let mut c = load("channel1-center", "B3");
        c.tail.handedness = hand;
        let chi = c.tail.helix().handedness().chi();
        let (m, _) = swimmer_mesh(&domain(&c), &sizes()).unwrap();
        results.push(free_swimming(&m, chi).unwrap());
    }
    let (l, r) = (&results[0], &results[1]);
    println!(
        "left U* {:.6e} Omega* {:.6}, right U* {:.6e} Omega* {:.6}",
        l.u_star, l.omega_star, r.u_star, r.omega_star
    );
    assert!(((l.u_star - r.u_star) / l.u_star).abs() < 0.03);
    assert!(((l.omega_star - r.omega_star) / l.omega_star).abs() < 0.03);
}

#[test]
fn vorticity_of_a_rigid_rotation_is_twice_the_rate() {
    // u = w e_x x x on a curved swimmer mesh: P2 holds it exactly, its curl is (2 w, 0, 0).
    let c = load("channel1-center", "B3");
    let (m, _) = swimmer_mesh(
        &domain(&c),
        &MeshSizes {
            tail: 0.12,
            body: 0.45,
            wall: 1.0,
            far: 1.0,
            grading: 0.8,
            root: 0.12,
            far_aspect: 3.0,
            shell: None,
            refill_above: None,
            gap_cells: 2.0,
        },
    )
    .unwrap();
    let w = 0.7;
    let u: Vec<f64> = m.points.iter().flat_map(|p| [0.0, -w * p[2], w * p[1]]).collect();
    let curl = helisim::swimming::vorticity(&m, &u);
    for c in curl.chunks(3) {
        assert!((c[0] - 2.0 * w).abs() < 1e-9 && c[1].abs() < 1e-9 && c[2].abs() < 1e-9, "{c:?}");
    }
}

/// B3 on three meshes whose sizes are in the ratio 1.5: per quantity (U*, Omega*, Q*) the
/// observed order and the standard level's distance from the Richardson-extrapolated value,
/// with the order asserted between 1.5 and 5.
fn richardson_study(levels: [MeshSizes; 3]) -> [(f64, f64); 3] {
    let c = load("channel1-center", "B3");
    let chi = c.tail.helix().handedness().chi();
    let runs: Vec<_> = levels
        .iter()
        .map(|sizes| {
            let (m, r) = swimmer_mesh(&domain(&c), sizes).unwrap();
            let fs = free_swimming(&m, chi).unwrap();
            println!(
                "{sizes:?}: {} tets, U* {:.6e} Omega* {:.6} Q* {:.6e}",
                r.quality.tets, fs.u_star, fs.omega_star, fs.q_star
            );
            [fs.u_star, fs.omega_star, fs.q_star]
        })
        .collect();
    std::array::from_fn(|k| {
        let name = ["U*", "Omega*", "Q*"][k];
        let [c, s, f] = [runs[0][k], runs[1][k], runs[2][k]];
        let r = helisim::richardson::extrapolate(c, s, f, meshing::swimmer::PRESET_RATIO)
            .unwrap_or_else(|| panic!("{name}: {c} {s} {f} is not a converging sequence"));
        let off = s / r.limit - 1.0;
        println!("{name}: observed order {:.2}, extrapolated {:.6e}, standard {:+.2} %", r.order, r.limit, 100.0 * off);
        assert!((1.5..5.0).contains(&r.order), "{name}: observed order {}", r.order);
        (r.order, off)
    })
}

/// A preset as a level of the convergence studies: the coarse preset with the standard preset's
/// two shell layers. Its own single layer makes a radial step twice the standard's (in `ln r`)
/// where its other sizes are 1.5 times, and an error that the other levels have almost none of
/// (one layer +0.48 % in B3's U* at the standard preset, two layers within 0.03 % of three), so
/// the presets themselves are not one asymptotic sequence: B3's U* steps 2.9e-4 and 3.4e-5,
/// "order" 5.3 (docs/verification.md).
fn study_level(p: Preset) -> MeshSizes {
    let mut s = MeshSizes::preset(p);
    let standard_layers = MeshSizes::preset(Preset::Standard).shell.map_or(1, |shell| shell.layers);
    if let Some(shell) = s.shell.as_mut() {
        shell.layers = shell.layers.max(standard_layers);
    }
    s
}

/// The presets' mesh-convergence claim: on B3 the three presets (sizes in the ratio 1.5) converge
/// with an observed order between 1.5 and 5, and the standard preset is within 1 % of the
/// Richardson-extrapolated U*, Omega*, Q* (docs/verification.md; on the default
/// layered shell at grading 1.0, with the coarse level's two layers of [`study_level`], +0.22 /
/// +0.14 / +0.33 % at orders 3.21 / 3.57 / 2.73, 88 s, the fine mesh 799k DOFs; at grading 0.8
/// +0.26 / +0.18 / +0.32 %; with one layer at every preset +0.50 / +0.27 / +0.50 %; on the
/// isotropic mesh +0.73 / +0.38 / +0.75 %, 930k DOFs and 7 GB). The presets keep the grading, so
/// this sequence does not refine the elements' growth away from the surfaces; the next test does.
#[test]
#[ignore = "three B3 meshes up to 800k DOFs: about 1.5 minutes, 4 GB"]
fn standard_preset_is_within_one_percent_of_the_extrapolated_values() {
    let levels = [Preset::Coarse, Preset::Standard, Preset::Fine].map(study_level);
    for (k, (_, off)) in richardson_study(levels).into_iter().enumerate() {
        assert!(
            off.abs() < 0.01,
            "{}: standard {:+.2} % from the extrapolated value",
            ["U*", "Omega*", "Q*"][k],
            100.0 * off
        );
    }
}

/// The same study refined uniformly: the grading scales with the sizes too (1.5, 1.0, 0.667), so
/// the elements at a distance from the swimmer refine as well (docs/verification.md).
/// Measured on the default layered shell at grading 1.0: standard +0.41 / +0.23 / +0.56 % from the extrapolated U*, Omega*, Q* (orders 2.98 /
/// 3.33 / 2.70; 107 s, 5.0 GB); at grading 0.8 +0.40 / +0.23 / +0.51 %; with one layer at every
/// preset +0.61 / +0.29 / +0.65 %; on the isotropic mesh +0.85 / +0.45 / +0.93 %. The layered and
/// the isotropic families' limits differ by 0.08-0.17 % (0.05-0.11 % at grading 0.8, 0.19-0.42 %
/// with one layer).
#[test]
#[ignore = "three B3 meshes, 208k tetrahedra the finest: about 2 minutes, 5 GB"]
fn uniform_refinement_keeps_the_standard_preset_near_one_percent() {
    let levels = [Preset::Coarse, Preset::Standard, Preset::Fine].map(|p| {
        let s = study_level(p);
        let standard = MeshSizes::preset(Preset::Standard);
        MeshSizes { grading: standard.grading * s.tail / standard.tail, ..s }
    });
    let [(_, u), (_, w), (_, q)] = richardson_study(levels);
    println!("uniform refinement: standard U* {:+.2} %, Omega* {:+.2} %, Q* {:+.2} %", 100.0 * u, 100.0 * w, 100.0 * q);
    assert!(
        u.abs() < 0.01 && w.abs() < 0.01 && q.abs() < 0.01,
        "standard U* {:+.2} %, Omega* {:+.2} %, Q* {:+.2} %",
        100.0 * u,
        100.0 * w,
        100.0 * q
    );
}

/// The swimmer free in all six DOFs (`solver.motion = "free"`), B3* on the axis of channel 2 at
/// the coarse preset: the grand resistance matrix is symmetric (Lorentz reciprocity) to 1e-9 and
/// positive definite; the axial speed is the two-DOF one within 2 % (the lateral motion barely
/// couples back); and turning the tail by 90 degrees turns the lateral velocity by 90 degrees with
/// the same magnitude (the configuration is rotation invariant on the axis; only the mesh
/// differs).
#[test]
fn the_six_dof_swimmer_has_a_symmetric_resistance_and_a_lateral_velocity_turning_with_the_tail() {
    use helisim::swimming::{free_swimming_in, Setup, TailMotion};
    let mut lateral = Vec::new();
    for phase in [0.0, 90.0] {
        let mut c = load("channel2-center", "B3*");
        c.tail.phase_deg = phase;
        let chi = c.tail.helix().handedness().chi();
        let (m, _) = swimmer_mesh(&domain(&c), &sizes()).unwrap();
        let setup = Setup { six_dof: true, ..Setup::default() };
        let fs = free_swimming_in(&m, chi, TailMotion::RigidRotation, setup).unwrap();
        let six = fs.six_dof.clone().expect("six-DOF state");
        println!("B3* phase {phase}: two-DOF U* {:.5e}, six-DOF {:?}", fs.u_star, six);
        assert!(six.asymmetry < 1e-9, "R asymmetric by {:.2e}", six.asymmetry);
        assert!(six.smallest_eigenvalue_ratio > 0.0, "R not positive definite: {six:?}");
        let u = six.velocity[0];
        assert!(((u - fs.u_star) / fs.u_star).abs() < 0.02, "six-DOF U {u} against two-DOF {}", fs.u_star);
        assert!((six.velocity[3] - fs.omega_star).abs() < 0.02 * fs.omega_star, "{six:?} {}", fs.omega_star);
        lateral.push((six.velocity[1], six.velocity[2]));
    }
    let (a, b) = (lateral[0], lateral[1]);
    let (ra, rb) = (a.0.hypot(a.1), b.0.hypot(b.1));
    assert!(((ra - rb) / ra).abs() < 0.02, "lateral speeds {ra} and {rb}");
    let turn = (b.1.atan2(b.0) - a.1.atan2(a.0)).to_degrees().rem_euclid(360.0);
    let turn = turn.min(360.0 - turn);
    assert!((turn - 90.0).abs() < 2.0, "the lateral velocity turned by {turn} degrees, not 90");
}

/// A swimmer 0.11 from the wall (B3 0.9 off the axis of channel 1), which the mesher once gave a
/// body area 6.6 % wrong with one element across the gap: `run` exits 0, with every mesh target
/// met, the flux balanced and no warning.
#[test]
fn a_swimmer_near_the_wall_runs_within_the_mesh_targets() {
    let dir = tempdir();
    let case = dir.path().join("B3.toml");
    std::fs::write(&case, cheap_case("channel1-center", &[("placement.offset", "0.9"), ("solver.phases", "1")]))
        .unwrap();
    let out = dir.path().join("out");
    let o = helisim(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap(), "-q"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r: helisim::record::RunRecord =
        serde_json::from_str(&std::fs::read_to_string(out.join("result.json")).unwrap()).unwrap();
    println!("B3 0.11 from the wall: U* {:.5e}, Omega* {:.4}", r.summary.u_star, r.summary.omega_star);
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
    for p in &r.per_phase {
        assert!(p.target_misses.is_empty(), "{:?}", p.target_misses);
        assert!(p.flux_imbalance.abs() < 1e-6, "flux imbalance {:.2e}", p.flux_imbalance);
    }
}
