//! Rigid-body resistance from unit Stokes problems (`helisim::fem::mobility`), the machinery of
//! the free-swimming solver: the translational resistance of a sphere in a tube is the
//! Haberman–Sayre drag, the resistance matrix is symmetric positive definite (Lorentz
//! reciprocity), it scales exactly with viscosity (refactorisation with the reused symbolic
//! analysis), and the symmetry of a centred sphere decouples translation from rotation.

use std::f64::consts::PI;

use helisim::fem::mobility::{free_motion, resistance, RigidBody};
use helisim::fem::Stokes;
use helisim::validation::haberman_sayre;
use meshing::mesh::markers;
use meshing::structured;

fn body() -> RigidBody {
    RigidBody { markers: vec![markers::BODY], origin: [0.0; 3] }
}

#[test]
fn centred_sphere_resistance_is_haberman_sayre_and_decoupled() {
    let (a, mu) = (0.3, 1.0);
    let mesh = structured::sphere_in_closed_tube(a, 1.0, 4.0, 6, 12).unwrap();
    let mut stokes = Stokes::new(&mesh, mu, &[markers::WALL, markers::BODY], true).unwrap();
    let r = resistance(&stokes, &body()).unwrap();
    let k = r[(0, 0)] / (6.0 * PI * mu * a);
    assert!((k / haberman_sayre(a) - 1.0).abs() < 5e-3, "K = {k}");
    // Axisymmetry: no coupling of axial translation with any rotation.
    let scale = r[(0, 0)] * a;
    for j in 3..6 {
        assert!(r[(0, j)].abs() < 1e-3 * scale, "R[0,{j}] = {}", r[(0, j)]);
    }
    // Stokes flow is linear in the viscosity: refactorise at 2 mu.
    stokes.set_viscosity(2.0 * mu).unwrap();
    let r2 = resistance(&stokes, &body()).unwrap();
    assert!((r2 - 2.0 * r).norm() < 1e-9 * r.norm());
    // A pulled, torque-free sphere: U = F / R_xx.
    let v = free_motion(&r, &[1.0, 0.0, 0.0, 0.0, 0.0, 0.0], &[0, 3]).unwrap();
    assert!((v[0] * r[(0, 0)] - 1.0).abs() < 1e-12);
}

#[test]
fn off_centre_resistance_is_symmetric_positive_definite_and_coupled() {
    let (a, mu) = (0.3, 1.0);
    // The tube axis is 0.3 above the sphere centre: the sphere sits 0.3 off the axis.
    let mesh = structured::sphere_in_offset_closed_tube(a, 1.0, 4.0, 0.3, 6, 12).unwrap();
    let stokes = Stokes::new(&mesh, mu, &[markers::WALL, markers::BODY], true).unwrap();
    let r = resistance(&stokes, &body()).unwrap();
    let asym = (r - r.transpose()).norm() / r.norm();
    assert!(asym < 1e-8, "asymmetry {asym:e}");
    let eig = r.symmetric_eigenvalues();
    assert!(eig.iter().all(|&l| l > 0.0), "{eig}");
    // (The axial drag is *lower* than on the axis here: with no net flow through the tube the
    // drag of an eccentric sphere has its minimum near b/R = 0.4 (Happel & Brenner, Famularo),
    // so no inequality is asserted.)
    // Translation along x near the wall couples to rotation about y.
    assert!(r[(0, 4)].abs() > 1e-3 * r[(0, 0)] * a, "R[0,4] = {}", r[(0, 4)]);
    eprintln!(
        "off-centre sphere a/R = 0.3, offset 0.3R: K_xx = {:.4}, R[0,4] / (R[0,0] a) = {:+.4}",
        r[(0, 0)] / (6.0 * PI * mu * a),
        r[(0, 4)] / (r[(0, 0)] * a)
    );
}
