//! The finite-element core against exact solutions (docs/verification.md): manufactured solutions
//! with observed orders, a solution in the discrete space, Poiseuille flow, a sphere in a tube
//! (Haberman–Sayre), a sphere rotating in a concentric sphere, and reaction forces against
//! traction integrals. The problems live in `helisim::validation` (also run by
//! `helisim validate`); `cargo test --release fem_verification -- --nocapture` prints the tables
//! quoted in docs/methods/fem.md.

use helisim::validation::{self, Check};

fn assert_all(checks: &[Check]) {
    for c in checks {
        eprintln!(
            "{} | {} | {:.6e} | {:?} | {:?} | {:?} | {} DOFs | {:.1} s",
            c.problem, c.quantity, c.computed, c.exact, c.rel_error, c.tolerance, c.dofs, c.seconds
        );
    }
    for c in checks {
        assert!(
            c.passed,
            "{}: {} = {} against {:?} (error {:?} > {:?})",
            c.problem, c.quantity, c.computed, c.exact, c.rel_error, c.tolerance
        );
    }
}

fn convergence(m: &validation::Manufactured) {
    let (checks, table) = validation::manufactured_convergence(m);
    eprintln!(
        "\nmanufactured solution ({})\n| cubes | DOFs | L2 error of u | H1 error of u | L2 error of p |\n|---|---:|---:|---:|---:|",
        m.name
    );
    for (n, dofs, e) in table {
        eprintln!("| {n}^3 | {dofs} | {:.3e} | {:.3e} | {:.3e} |", e[0], e[1], e[2]);
    }
    assert_all(&checks);
}

#[test]
fn manufactured_trigonometric_solution_converges_at_the_taylor_hood_rates() {
    convergence(&validation::TRIGONOMETRIC);
}

#[test]
fn manufactured_polynomial_solution_converges_at_the_taylor_hood_rates() {
    convergence(&validation::POLYNOMIAL);
}

#[test]
fn a_solution_in_the_discrete_space_is_reproduced_exactly() {
    assert_all(&validation::discrete_space_exactness());
}

#[test]
fn poiseuille_flow_rate_is_exact_up_to_the_geometry_error() {
    let (c4, e4) = validation::poiseuille(4);
    let (c8, e8) = validation::poiseuille(8);
    eprintln!("\nPoiseuille: relative L2 velocity error {e4:.3e} (4 cells across), {e8:.3e} (8 cells)");
    assert_all(&c4);
    assert_all(&c8);
    // The velocity error is the geometry error of the P2 boundary: O(h^3) or better.
    assert!(e8 < e4 / 8.0, "{e4} {e8}");
}

#[test]
fn sphere_in_a_tube_has_the_haberman_sayre_drag_and_less_with_open_ends() {
    let checks = validation::sphere_in_tube_checks();
    assert_all(&checks);
    // Open ends let the sphere push fluid through the tube instead of back past itself.
    let ratio = checks.iter().find(|c| c.quantity == "K open / K closed").unwrap().computed;
    assert!(ratio < 0.95, "open/closed drag ratio {ratio}");
}

/// Brenner's series against the values Brenner tabulates (h/a = cosh 0.5, cosh 1, cosh 1.5).
#[test]
fn brenners_series_gives_his_tabulated_drags() {
    for (alpha, lambda) in [(0.5, 9.2518), (1.0, 3.0361), (1.5, 1.8375)] {
        let b = validation::brenner(f64::cosh(alpha)).unwrap();
        assert!((b - lambda).abs() < 1e-4 * lambda, "alpha {alpha}: {b} against {lambda}");
    }
    // Far from the wall, the method of reflections: lambda = 1 + x + x^2 + O(x^3), x = 9/8 (a/h).
    let x = 9.0 / 800.0;
    let b = validation::brenner(100.0).unwrap();
    assert!((b - (1.0 + x + x * x)).abs() < 1e-5, "{b}");
    assert!(validation::brenner(1.0).is_none() && validation::brenner(f64::NAN).is_none());
    // Close to the wall, Cox & Brenner's lubrication expansion (its error O(delta ln delta)).
    for delta in [0.05, 0.02, 0.01] {
        let (b, cb) = (validation::brenner(1.0 + delta).unwrap(), validation::cox_brenner(delta));
        assert!((b - cb).abs() < 0.05 * delta * (1.0 / delta).ln() * b, "gap {delta}: Brenner {b}, Cox-Brenner {cb}");
    }
}

/// A sphere approaching a plane wall has Brenner's drag within 1 % at the two nearest gaps of
/// `helisim validate` (h/a 1.1276, 1.5431); the far boundary moves it by less than a fifth of that.
#[test]
fn a_sphere_approaching_a_wall_has_brenners_drag() {
    let checks = validation::sphere_near_wall_checks(&validation::NEAR_WALL[..2]);
    for c in &checks {
        eprintln!("{} {}: {:.5} (exact {:?})", c.problem, c.quantity, c.computed, c.exact);
    }
    assert_all(&checks);
    let far = checks.iter().find(|c| c.quantity.starts_with("lambda no-slip")).unwrap().computed;
    assert!((far - 1.0).abs() < 2e-3, "far boundary's effect {far}");
}

#[test]
fn rotating_sphere_torque_is_exact_and_the_reaction_beats_the_traction_integral() {
    let (checks, rows) = validation::rotating_sphere();
    eprintln!("\nsphere rotating in a concentric sphere\n| mesh | DOFs | reaction error | traction error |\n|---|---:|---:|---:|");
    for (m, d, er, et) in &rows {
        eprintln!("| {m} | {d} | {er:+.3e} | {et:+.3e} |");
    }
    assert_all(&checks);
    let (coarse, fine) = (&rows[0], &rows[1]);
    assert!(fine.2.abs() < fine.3.abs(), "reaction {} traction {}", fine.2, fine.3);
    // Observed orders: the reaction converges faster than the traction integral.
    let order_r = (coarse.2.abs() / fine.2.abs()).log2();
    let order_t = (coarse.3.abs() / fine.3.abs()).log2();
    eprintln!("observed orders: reaction {order_r:.2}, traction {order_t:.2}");
    assert!(order_r > order_t, "reaction order {order_r} traction order {order_t}");
}

/// The blocked solve of several load cases (one pass of the factor over all of them) gives each
/// load case's own solve to the accuracy of the refinement's residual, and a zero load its zero
/// solution.
#[test]
fn solving_load_cases_together_equals_solving_them_one_by_one() {
    use helisim::fem::stokes::{Loads, Stokes};
    use meshing::mesh::markers;
    let mesh = meshing::structured::pipe(1.0, 0.0, 4.0, 4, 4).expect("pipe mesh");
    let stokes = Stokes::new(&mesh, 1.3, &[markers::WALL], false).expect("factorisation");
    let swirl = |_: u8, x: [f64; 3]| [0.0, -x[2], x[1]];
    let drift = |_: u8, x: [f64; 3]| [1.0 - x[1] * x[1], 0.2, 0.0];
    let still = |_: u8, _: [f64; 3]| [0.0; 3];
    let push = |x: [f64; 3], _n: [f64; 3]| [1.0 + x[1], 0.0, 0.5];
    let cases = [
        Loads { dirichlet: &swirl, traction: &[], body_force: None },
        Loads { dirichlet: &drift, traction: &[(markers::INLET, &push)], body_force: None },
        Loads { dirichlet: &still, traction: &[], body_force: None },
    ];
    let together = stokes.solve_many(&[&cases[0], &cases[1], &cases[2]]).expect("blocked solve");
    for (k, (l, t)) in cases.iter().zip(&together).enumerate() {
        let alone = stokes.solve(l).expect("solve");
        let scale = alone.values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let diff = alone.values.iter().zip(&t.values).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        // Both solutions meet the 1e-12 relative residual, which bounds their difference only through
        // the condition number: 2.1e-10 was measured once the refinement's product came from the
        // factor's own lower triangle (a different rounding than the full matrix').
        assert!(diff <= 1e-9 * scale.max(1.0), "load case {k}: max difference {diff:e} (scale {scale:e})");
        assert!(t.stats.residual < 1e-9, "load case {k}: residual {}", t.stats.residual);
    }
    assert!(together[2].values.iter().all(|&v| v == 0.0), "zero load, non-zero solution");
}

/// Mixed-precision refinement: a single-precision factor gives the double-precision solution
/// (both refined against the same double-precision matrix to the 1e-12 residual), in a few more
/// steps; the double-precision factor needs at most one (src/fem/solver.rs).
#[test]
fn single_precision_factor_gives_the_double_precision_solution() {
    use helisim::fem::ordering::Ordering;
    use helisim::fem::solver::FactorPrecision;
    use helisim::fem::stokes::{Loads, Stokes};
    use meshing::mesh::markers;
    let mesh = meshing::structured::sphere_in_closed_tube(0.3, 1.0, 4.0, 4, 8).expect("sphere-in-tube mesh");
    let drag = |m: u8, _: [f64; 3]| if m == markers::BODY { [1.0, 0.0, 0.0] } else { [0.0; 3] };
    let loads = Loads { dirichlet: &drag, traction: &[], body_force: None };
    let solve = |p| {
        let s = Stokes::with_solver(&mesh, 1.0, &[markers::WALL, markers::BODY], true, Ordering::default(), p)
            .expect("factorisation");
        s.solve(&loads).expect("solve")
    };
    let (double, single) = (solve(FactorPrecision::Double), solve(FactorPrecision::Single));
    println!("refinement steps: double {:?}, single {:?}", double.stats, single.stats);
    assert!(double.stats.refinements <= 1, "{:?}", double.stats);
    assert!(single.stats.refinements <= 8, "{:?}", single.stats);
    assert!(single.stats.residual < 1e-12, "{:?}", single.stats);
    let scale = double.values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let diff = double.values.iter().zip(&single.values).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(diff <= 1e-10 * scale, "max difference {diff:e} (scale {scale:e})");
}
