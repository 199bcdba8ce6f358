//! The verification problems of the finite-element core (docs/verification.md), as library code
//! so that the tests assert them and `helisim validate` prints them from one source.
//!
//! Each problem returns [`Check`]s: a computed quantity, the exact value it is held against, and
//! a tolerance. Errors are relative (`|computed - exact| / |exact|`, absolute where the exact
//! value is 0); convergence orders pass when they reach `exact * (1 - tolerance)` (a higher order
//! than the theory is superconvergence, not a failure). Checks without an exact value are
//! reported, not judged.

use std::f64::consts::PI;
use std::time::Instant;

use meshing::mesh::markers;
use meshing::structured;
use serde::Serialize;

use crate::fem::stokes::{Loads, V3};
use crate::fem::Stokes;

/// One verified number.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Check {
    /// Problem name.
    pub problem: String,
    /// Quantity name.
    pub quantity: String,
    /// Computed value.
    pub computed: f64,
    /// Exact (reference) value, if there is one.
    pub exact: Option<f64>,
    /// Relative error (absolute where the exact value is 0; for orders, the shortfall).
    pub rel_error: Option<f64>,
    /// Tolerance on `rel_error`.
    pub tolerance: Option<f64>,
    /// DOFs of the (finest) discretisation.
    pub dofs: usize,
    /// Wall time of the problem, s.
    pub seconds: f64,
    /// Whether the check passed (`true` for reported-only quantities).
    pub passed: bool,
}

impl Check {
    fn error(
        problem: &str,
        quantity: &str,
        computed: f64,
        exact: f64,
        tolerance: f64,
        dofs: usize,
        seconds: f64,
    ) -> Self {
        let rel = if exact == 0.0 { computed.abs() } else { ((computed - exact) / exact).abs() };
        Check {
            problem: problem.into(),
            quantity: quantity.into(),
            computed,
            exact: Some(exact),
            rel_error: Some(rel),
            tolerance: Some(tolerance),
            dofs,
            seconds,
            passed: rel <= tolerance,
        }
    }
    fn order(
        problem: &str,
        quantity: &str,
        computed: f64,
        exact: f64,
        tolerance: f64,
        dofs: usize,
        seconds: f64,
    ) -> Self {
        let short = ((exact - computed) / exact).max(0.0);
        Check {
            problem: problem.into(),
            quantity: quantity.into(),
            computed,
            exact: Some(exact),
            rel_error: Some(short),
            tolerance: Some(tolerance),
            dofs,
            seconds,
            passed: short <= tolerance,
        }
    }
    fn report(problem: &str, quantity: &str, computed: f64, dofs: usize, seconds: f64) -> Self {
        Check {
            problem: problem.into(),
            quantity: quantity.into(),
            computed,
            exact: None,
            rel_error: None,
            tolerance: None,
            dofs,
            seconds,
            passed: true,
        }
    }
}

const NEUMANN: u8 = 2;

fn box_markers(f: [[f64; 3]; 3]) -> u8 {
    if f.iter().all(|p| (p[0] - 1.0).abs() < 1e-12) {
        NEUMANN
    } else {
        1
    }
}

/// The Cauchy traction `sigma n` of an exact solution.
pub fn exact_traction(
    mu: f64,
    grad: impl Fn(V3) -> [[f64; 3]; 3] + Sync,
    p: impl Fn(V3) -> f64 + Sync,
) -> impl Fn(V3, V3) -> V3 + Sync {
    move |x, n| {
        let g = grad(x);
        std::array::from_fn(|i| (0..3).map(|j| mu * (g[i][j] + g[j][i]) * n[j]).sum::<f64>() - p(x) * n[i])
    }
}

/// A manufactured solution: velocity, its gradient `g[i][j] = d u_i / d x_j`, pressure, and the
/// body force `f = -mu lap u + grad p` (for divergence-free `u`).
#[derive(Clone, Copy)]
pub struct Manufactured {
    /// Name.
    pub name: &'static str,
    /// Velocity.
    pub u: fn(V3) -> V3,
    /// Velocity gradient.
    pub grad: fn(V3) -> [[f64; 3]; 3],
    /// Pressure.
    pub p: fn(V3) -> f64,
    /// Body force at viscosity `mu`.
    pub f: fn(V3, f64) -> V3,
}

fn trig_parts(x: V3) -> (f64, f64, f64, f64, f64, f64) {
    ((PI * x[0]).sin(), (PI * x[0]).cos(), (PI * x[1]).sin(), (PI * x[1]).cos(), (PI * x[2]).sin(), (PI * x[2]).cos())
}

/// `u = (sin pi x cos pi y cos pi z, -cos pi x sin pi y cos pi z, 0)`,
/// `p = sin pi x sin pi y sin pi z`; `lap u = -3 pi^2 u`.
pub const TRIGONOMETRIC: Manufactured = Manufactured {
    name: "trigonometric",
    u: |x| {
        let (sx, cx, sy, cy, _, cz) = trig_parts(x);
        [sx * cy * cz, -cx * sy * cz, 0.0]
    },
    grad: |x| {
        let (sx, cx, sy, cy, sz, cz) = trig_parts(x);
        [
            [PI * cx * cy * cz, -PI * sx * sy * cz, -PI * sx * cy * sz],
            [PI * sx * sy * cz, -PI * cx * cy * cz, PI * cx * sy * sz],
            [0.0, 0.0, 0.0],
        ]
    },
    p: |x| (PI * x[0]).sin() * (PI * x[1]).sin() * (PI * x[2]).sin(),
    f: |x, mu| {
        let (sx, cx, sy, cy, sz, cz) = trig_parts(x);
        let u = [sx * cy * cz, -cx * sy * cz, 0.0];
        let gp = [PI * cx * sy * sz, PI * sx * cy * sz, PI * sx * sy * cz];
        std::array::from_fn(|i| 3.0 * PI * PI * mu * u[i] + gp[i])
    },
};

/// `u = (x^2 y, -x y^2, 0)`, `p = x + y z` (cubic velocity: not in the P2 space).
pub const POLYNOMIAL: Manufactured = Manufactured {
    name: "polynomial",
    u: |x| [x[0] * x[0] * x[1], -x[0] * x[1] * x[1], 0.0],
    grad: |x| [[2.0 * x[0] * x[1], x[0] * x[0], 0.0], [-x[1] * x[1], -2.0 * x[0] * x[1], 0.0], [0.0; 3]],
    p: |x| x[0] + x[1] * x[2],
    f: |x, mu| [-2.0 * mu * x[1] + 1.0, 2.0 * mu * x[0] + x[2], x[1]],
};

/// `u = (y^2 + z^2, x^2, 0)`, `p = 2x - y`: in the Taylor–Hood space, so reproduced exactly.
pub const QUADRATIC: Manufactured = Manufactured {
    name: "quadratic (in the discrete space)",
    u: |x| [x[1] * x[1] + x[2] * x[2], x[0] * x[0], 0.0],
    grad: |x| [[0.0, 2.0 * x[1], 2.0 * x[2]], [2.0 * x[0], 0.0, 0.0], [0.0; 3]],
    p: |x| 2.0 * x[0] - x[1],
    f: |_, mu| [-4.0 * mu + 2.0, -2.0 * mu - 1.0, 0.0],
};

/// One manufactured-solution run on the unit cube with `n^3` cubes (Dirichlet on five faces,
/// the exact traction on x = 1): errors (u L2, u H1, p L2) and DOFs.
pub fn manufactured_errors(m: &Manufactured, n: usize, mu: f64) -> (f64, f64, f64, usize) {
    let mesh = structured::box_mesh([0.0; 3], [1.0; 3], [n; 3], box_markers).expect("box mesh");
    let stokes = Stokes::new(&mesh, mu, &[1], false).expect("factorisation");
    let (u, grad, p, f) = (m.u, m.grad, m.p, m.f);
    let traction = exact_traction(mu, grad, p);
    let body = move |x: V3| f(x, mu);
    let loads = Loads { dirichlet: &|_, x| u(x), traction: &[(NEUMANN, &traction)], body_force: Some(&body) };
    let sol = stokes.solve(&loads).expect("solve");
    let (a, b, c) = stokes.errors(&sol, u, grad, p, false);
    (a, b, c, stokes.dofs().len())
}

/// One row of a convergence table: cubes per side, DOFs, errors (u L2, u H1, p L2).
pub type ConvergenceRow = (usize, usize, [f64; 3]);

/// One row of the rotating-sphere table: mesh, DOFs, reaction error, traction error.
pub type TorqueRow = (String, usize, f64, f64);

/// Observed orders of a manufactured solution over 2^3, 4^3, 8^3 cubes.
pub fn manufactured_convergence(m: &Manufactured) -> (Vec<Check>, Vec<ConvergenceRow>) {
    let t0 = Instant::now();
    let ns = [2usize, 4, 8];
    let errs: Vec<_> = ns.iter().map(|&n| manufactured_errors(m, n, 1.3)).collect();
    let s = t0.elapsed().as_secs_f64();
    let last = errs.len() - 1;
    let ord = |a: f64, b: f64| (a / b).log2();
    let dofs = errs[last].3;
    let problem = format!("manufactured {} (unit cube, 2-4-8)", m.name);
    let checks = vec![
        Check::order(&problem, "order of the L2 error of u", ord(errs[last - 1].0, errs[last].0), 3.0, 0.1, dofs, s),
        Check::order(&problem, "order of the H1 error of u", ord(errs[last - 1].1, errs[last].1), 2.0, 0.1, dofs, s),
        Check::order(&problem, "order of the L2 error of p", ord(errs[last - 1].2, errs[last].2), 2.0, 0.1, dofs, s),
    ];
    let table = ns.iter().zip(&errs).map(|(&n, e)| (n, e.3, [e.0, e.1, e.2])).collect();
    (checks, table)
}

/// A solution in the discrete space is reproduced to rounding.
pub fn discrete_space_exactness() -> Vec<Check> {
    let t0 = Instant::now();
    let (eu, eg, ep, dofs) = manufactured_errors(&QUADRATIC, 3, 0.7);
    let s = t0.elapsed().as_secs_f64();
    let problem = "P2 velocity / P1 pressure reproduced (unit cube, 3^3)";
    vec![
        Check::error(problem, "L2 error of u", eu, 0.0, 1e-10, dofs, s),
        Check::error(problem, "H1 error of u", eg, 0.0, 1e-9, dofs, s),
        Check::error(problem, "L2 error of p", ep, 0.0, 1e-9, dofs, s),
    ]
}

/// Poiseuille flow in a pipe of radius 1 and length 4, driven by the exact traction of a
/// pressure drop: flow rate against `pi R^4 dp / (8 mu L)`; `n` cells across, 4 along.
pub fn poiseuille(n: usize) -> (Vec<Check>, f64) {
    let t0 = Instant::now();
    let (mu, dp, len, r) = (1.7, 3.0, 4.0, 1.0);
    let g = dp / (4.0 * mu * len);
    let u = move |x: V3| [g * (r * r - x[1] * x[1] - x[2] * x[2]), 0.0, 0.0];
    let grad = move |x: V3| [[0.0, -2.0 * g * x[1], -2.0 * g * x[2]], [0.0; 3], [0.0; 3]];
    let p = move |x: V3| dp * (1.0 - x[0] / len);
    let t = exact_traction(mu, grad, p);
    let mesh = structured::pipe(r, 0.0, len, n, 4).expect("pipe mesh");
    let stokes = Stokes::new(&mesh, mu, &[markers::WALL], false).expect("factorisation");
    let loads = Loads {
        dirichlet: &|_, _| [0.0; 3],
        traction: &[(markers::INLET, &t), (markers::OUTLET, &t)],
        body_force: None,
    };
    let sol = stokes.solve(&loads).expect("solve");
    let q_exact = PI * r.powi(4) * dp / (8.0 * mu * len);
    let q = stokes.flux(&sol, markers::OUTLET);
    let q_mid = stokes.flux_at(&sol, 0.5 * len, 0.25 * len);
    let (eu, _, _) = stokes.errors(&sol, u, grad, p, false);
    let unorm = g * (PI * len * r.powi(6) / 3.0).sqrt();
    let s = t0.elapsed().as_secs_f64();
    let dofs = stokes.dofs().len();
    let problem = format!("Poiseuille pipe R=1 L=4 ({n} cells across)");
    (
        vec![
            Check::error(&problem, "flow rate Q (outlet)", q, q_exact, 1e-3, dofs, s),
            Check::error(&problem, "flow rate Q (cross-section x = L/2)", q_mid, q_exact, 1e-3, dofs, s),
        ],
        eu / unorm,
    )
}

/// Haberman & Sayre's wall-correction factor for a sphere on the axis of a tube.
pub fn haberman_sayre(l: f64) -> f64 {
    (1.0 - 0.75857 * l.powi(5)) / (1.0 - 2.1050 * l + 2.0865 * l.powi(3) - 1.7068 * l.powi(5) + 0.72603 * l.powi(6))
}

/// Drag of a sphere of radius `a` translating along the axis of a tube of radius 1 with ends at
/// `+-l` (closed: no slip; open: traction-free), in units of `6 pi mu a U`, from the reaction
/// and from the traction integral; and the DOFs.
pub fn sphere_in_tube(a: f64, l: f64, n: usize, layers: usize, open_ends: bool) -> (f64, f64, usize) {
    let (mu, speed, r) = (1.0, 1.0, 1.0);
    let outer = move |d: V3| {
        let rho = d[1].hypot(d[2]);
        (if rho > 0.0 { r / rho } else { f64::INFINITY }).min(if d[0] != 0.0 { l / d[0].abs() } else { f64::INFINITY })
    };
    // An end-cap face has at least two vertices on the cap plane (faces across the rim circle
    // go to whichever side has the majority).
    let cap = move |f: [[f64; 3]; 3], x: f64| f.iter().filter(|p| (p[0] - x).abs() < 1e-9).count() >= 2;
    let mesh = structured::radial_shell(
        a,
        outer,
        n,
        layers,
        move |f| {
            if open_ends && cap(f, l) {
                markers::OUTLET
            } else if open_ends && cap(f, -l) {
                markers::INLET
            } else {
                markers::WALL
            }
        },
        move |m, p, ends| if m == markers::WALL { structured::on_cylinder_midpoint(p, ends, r, 1e-9) } else { p },
    )
    .expect("sphere-in-tube mesh");
    let stokes = Stokes::new(&mesh, mu, &[markers::WALL, markers::BODY], !open_ends).expect("factorisation");
    let loads = Loads {
        dirichlet: &|m, _| if m == markers::BODY { [speed, 0.0, 0.0] } else { [0.0; 3] },
        traction: &[],
        body_force: None,
    };
    let sol = stokes.solve(&loads).expect("solve");
    let stokes_drag = 6.0 * PI * mu * a * speed;
    let (fr, _) = stokes.reaction(&sol, markers::BODY, [0.0; 3]);
    let (ft, _) = stokes.traction_integral(&sol, markers::BODY, [0.0; 3]);
    (-fr[0] / stokes_drag, -ft[0] / stokes_drag, stokes.dofs().len())
}

/// The sphere-in-tube checks: Haberman–Sayre at a/R = 0.3 (0.5 %) and 0.5 (2 %: the formula is
/// itself an approximation there), closed ends at +-4R; and the open-end drag, reported.
pub fn sphere_in_tube_checks() -> Vec<Check> {
    let mut out = Vec::new();
    for (a, tol, n, layers) in [(0.3, 5e-3, 6, 12), (0.5, 2e-2, 6, 9)] {
        let t0 = Instant::now();
        let (kr, kt, dofs) = sphere_in_tube(a, 4.0, n, layers, false);
        let s = t0.elapsed().as_secs_f64();
        let problem = format!("sphere a/R={a} in a closed tube (ends +-4R)");
        out.push(Check::error(&problem, "drag K (reaction)", kr, haberman_sayre(a), tol, dofs, s));
        out.push(Check::report(&problem, "drag K (traction integral)", kt, dofs, s));
    }
    let t0 = Instant::now();
    let (closed, _, _) = sphere_in_tube(0.5, 2.0, 8, 9, false);
    let (open, _, dofs) = sphere_in_tube(0.5, 2.0, 8, 9, true);
    let s = t0.elapsed().as_secs_f64();
    let problem = "sphere a/R=0.5, tube ends +-2R";
    out.push(Check::report(problem, "drag K, closed ends", closed, dofs, s));
    out.push(Check::report(problem, "drag K, open traction-free ends", open, dofs, s));
    out.push(Check::report(problem, "K open / K closed", open / closed, dofs, s));
    out
}

/// Brenner's (1961) exact drag on a sphere of radius `a` moving towards a plane wall, its centre
/// `h` from the wall, in units of `6 pi mu a U`: with `cosh(alpha) = h / a`,
///
/// ```text
/// lambda = 4/3 sinh(alpha) sum_{n>=1} n (n + 1) / ((2n - 1)(2n + 3))
///          [ (2 sinh((2n + 1) alpha) + (2n + 1) sinh(2 alpha))
///            / (4 sinh^2((n + 1/2) alpha) - (2n + 1)^2 sinh^2(alpha)) - 1 ]
/// ```
///
/// summed until the terms fall below 1e-15 of the sum. `None` for `h <= a`.
pub fn brenner(h_over_a: f64) -> Option<f64> {
    if !(h_over_a > 1.0 && h_over_a.is_finite()) {
        return None;
    }
    let alpha = h_over_a.acosh();
    let mut sum = 0.0;
    for n in 1..100_000 {
        let n = n as f64;
        let k = 2.0 * n + 1.0;
        let num = 2.0 * (k * alpha).sinh() + k * (2.0 * alpha).sinh();
        let den = 4.0 * ((n + 0.5) * alpha).sinh().powi(2) - k * k * alpha.sinh().powi(2);
        let term = n * (n + 1.0) / ((2.0 * n - 1.0) * (2.0 * n + 3.0)) * (num / den - 1.0);
        sum += term;
        if !term.is_finite() {
            return None;
        }
        if term.abs() < 1e-15 * sum.abs() {
            break;
        }
    }
    Some(4.0 / 3.0 * alpha.sinh() * sum)
}

/// Drag of a sphere of radius 1 at the origin moving at unit speed along `+x` towards the plane
/// wall `x = h`, in units of `6 pi mu a U` (from the reaction), and the DOFs. The fluid is the
/// ball of radius `far` cut by the wall; the wall and the far sphere are at rest. The mesh is
/// [`structured::radial_shell_mapped`]: its layers crowd into the gap on the rays that meet the
/// wall.
pub fn sphere_near_wall(h: f64, far: f64, n: usize, layers: usize, open_far: bool) -> (f64, usize) {
    let outer = move |d: V3| if d[0] > 0.0 { (h / d[0]).min(far) } else { far };
    // A far-sphere face has at least two vertices off the wall plane.
    let on_wall = move |f: [[f64; 3]; 3]| f.iter().filter(|p| (p[0] - h).abs() < 1e-9 * h).count() >= 2;
    let mark = move |f: [[f64; 3]; 3]| if open_far && !on_wall(f) { markers::OUTLET } else { markers::WALL };
    let mesh = structured::radial_shell_mapped(1.0, outer, n, layers, mark).expect("sphere-near-wall mesh");
    let stokes = Stokes::new(&mesh, 1.0, &[markers::WALL, markers::BODY], !open_far).expect("factorisation");
    let loads = Loads {
        dirichlet: &|m, _| if m == markers::BODY { [1.0, 0.0, 0.0] } else { [0.0; 3] },
        traction: &[],
        body_force: None,
    };
    let sol = stokes.solve(&loads).expect("solve");
    let (fr, _) = stokes.reaction(&sol, markers::BODY, [0.0; 3]);
    (-fr[0] / (6.0 * PI), stokes.dofs().len())
}

/// One near-wall check: the sphere's centre `h` from the wall (in radii), the cells per cube
/// face, and the tolerance against Brenner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NearWall {
    /// Centre-to-wall distance over the radius.
    pub h: f64,
    /// Cells per cube face of the mesh.
    pub cells: usize,
    /// Relative tolerance against Brenner's drag.
    pub tolerance: f64,
    /// Also solve with a traction-free far boundary (reported: the truncation's effect).
    pub far_boundary_study: bool,
}

/// The near-wall checks of `helisim validate`: Brenner's tabulated gaps `h / a = cosh(alpha)`,
/// `alpha` = 0.5, 1, 1.5 (`lambda` = 9.2518, 3.0361, 1.8375) within 1 %, and two gaps of the
/// lubrication range, a/20 (1 %) and a/50 (2 %, with 10 cells per face: the error falls as the
/// square of the cell size, -2.0 % with 8 cells in a ball of 10a, -1.3 % with 10).
pub const NEAR_WALL: [NearWall; 5] = [
    NearWall { h: 1.1276259652063807, cells: 8, tolerance: 1e-2, far_boundary_study: false },
    NearWall { h: 1.5430806348152437, cells: 8, tolerance: 1e-2, far_boundary_study: true },
    NearWall { h: 2.352409615243247, cells: 8, tolerance: 1e-2, far_boundary_study: false },
    NearWall { h: 1.05, cells: 8, tolerance: 1e-2, far_boundary_study: false },
    NearWall { h: 1.02, cells: 10, tolerance: 2e-2, far_boundary_study: false },
];

/// Radius of the fluid ball around the sphere of the near-wall checks, in sphere radii: with a
/// traction-free instead of a no-slip far boundary `lambda` at `h / a = 1.5431` moves by 2e-4.
pub const NEAR_WALL_FAR: f64 = 20.0;

/// Cox & Brenner's (1967) lubrication limit of Brenner's drag for a gap `delta = h - a`:
/// `lambda = a / delta + (1/5) ln(a / delta) + 0.971264 + O(delta ln delta)`.
pub fn cox_brenner(delta_over_a: f64) -> f64 {
    1.0 / delta_over_a + 0.2 * (1.0 / delta_over_a).ln() + 0.971264
}

/// The sphere approaching a plane wall against Brenner's exact drag, for each of `cases`
/// (16 layers); and, where a case asks for it, the drag with a traction-free far boundary.
pub fn sphere_near_wall_checks(cases: &[NearWall]) -> Vec<Check> {
    let mut out = Vec::new();
    for c in cases {
        let t0 = Instant::now();
        let (k, dofs) = sphere_near_wall(c.h, NEAR_WALL_FAR, c.cells, 16, false);
        let s = t0.elapsed().as_secs_f64();
        let exact = brenner(c.h).expect("h > a");
        let problem = format!(
            "sphere approaching a plane wall, h/a={:.4} ({} cells per cube face, fluid ball of radius {NEAR_WALL_FAR}a)",
            c.h, c.cells
        );
        out.push(Check::error(&problem, "drag lambda (Brenner 1961)", k, exact, c.tolerance, dofs, s));
        if c.h < 1.1 {
            out.push(Check::report(
                &problem,
                "Cox-Brenner lubrication limit of lambda",
                cox_brenner(c.h - 1.0),
                0,
                0.0,
            ));
        }
        if c.far_boundary_study {
            let t0 = Instant::now();
            let (open, dofs) = sphere_near_wall(c.h, NEAR_WALL_FAR, c.cells, 16, true);
            let s = t0.elapsed().as_secs_f64();
            out.push(Check::report(&problem, "drag lambda, traction-free far boundary", open, dofs, s));
            out.push(Check::report(&problem, "lambda no-slip / traction-free far boundary", k / open, dofs, s));
        }
    }
    out
}

/// A sphere of radius 0.5 rotating inside a fixed concentric sphere of radius 1: torque against
/// `8 pi mu a^3 Omega / (1 - (a/b)^3)`, from the reaction and the traction integral, on two
/// meshes: `(mesh, DOFs, reaction error, traction error)`.
pub fn rotating_sphere() -> (Vec<Check>, Vec<TorqueRow>) {
    let (a, b, mu, w): (f64, f64, f64, f64) = (0.5, 1.0, 1.3, 0.7);
    let exact = 8.0 * PI * mu * a.powi(3) * w / (1.0 - (a / b).powi(3));
    let mut rows = Vec::new();
    let mut out = Vec::new();
    for (n, layers) in [(4, 4), (8, 8)] {
        let t0 = Instant::now();
        let mesh = structured::spherical_shell(a, b, n, layers).expect("shell mesh");
        let stokes = Stokes::new(&mesh, mu, &[markers::WALL, markers::BODY], true).expect("factorisation");
        let rot = move |m: u8, x: V3| if m == markers::BODY { [-w * x[1], w * x[0], 0.0] } else { [0.0; 3] };
        let sol = stokes.solve(&Loads { dirichlet: &rot, traction: &[], body_force: None }).expect("solve");
        let (_, tr) = stokes.reaction(&sol, markers::BODY, [0.0; 3]);
        let (_, tt) = stokes.traction_integral(&sol, markers::BODY, [0.0; 3]);
        let s = t0.elapsed().as_secs_f64();
        let dofs = stokes.dofs().len();
        rows.push((format!("{n}x{n}x6 cells, {layers} layers"), dofs, -tr[2] / exact - 1.0, -tt[2] / exact - 1.0));
        if n == 8 {
            let problem = "sphere rotating in a concentric sphere, a/b=0.5";
            out.push(Check::error(problem, "torque (reaction)", -tr[2], exact, 5e-3, dofs, s));
            out.push(Check::error(problem, "torque (traction integral)", -tt[2], exact, 5e-2, dofs, s));
        }
    }
    (out, rows)
}

/// The checks as a markdown table (`helisim validate`).
pub fn table(checks: &[Check]) -> String {
    let mut s =
        String::from("| problem | quantity | computed | exact | rel. error | tolerance | DOFs | time [s] | |\n");
    s.push_str("|---|---|---:|---:|---:|---:|---:|---:|---|\n");
    let opt = |v: Option<f64>| v.map_or("-".to_string(), |x| format!("{x:.4e}"));
    for c in checks {
        let verdict = if c.exact.is_none() {
            "reported"
        } else if c.passed {
            "ok"
        } else {
            "FAILED"
        };
        s.push_str(&format!(
            "| {} | {} | {:.6e} | {} | {} | {} | {} | {:.1} | {verdict} |\n",
            c.problem,
            c.quantity,
            c.computed,
            opt(c.exact),
            opt(c.rel_error),
            opt(c.tolerance),
            c.dofs,
            c.seconds
        ));
    }
    s.trim_end().to_string()
}

/// Every check, in the order `helisim validate` prints them.
pub fn all_checks() -> Vec<Check> {
    let mut out = Vec::new();
    out.extend(manufactured_convergence(&TRIGONOMETRIC).0);
    out.extend(manufactured_convergence(&POLYNOMIAL).0);
    out.extend(discrete_space_exactness());
    out.extend(poiseuille(8).0);
    out.extend(sphere_in_tube_checks());
    out.extend(rotating_sphere().0);
    out.extend(sphere_near_wall_checks(&NEAR_WALL));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checks_serialise_with_the_documented_keys() {
        let c = Check::error("p", "q", 1.0, 1.0, 0.1, 10, 0.5);
        let v = serde_json::to_value(&c).unwrap();
        for key in ["problem", "quantity", "computed", "exact", "rel_error", "tolerance", "dofs", "seconds"] {
            assert!(v.get(key).is_some(), "{key}");
        }
        assert!(c.passed);
        assert!(!Check::error("p", "q", 1.2, 1.0, 0.1, 10, 0.5).passed);
        // Orders: higher than the theory passes, lower than 90 % of it fails.
        assert!(Check::order("p", "q", 3.3, 2.0, 0.1, 1, 0.0).passed);
        assert!(!Check::order("p", "q", 1.7, 2.0, 0.1, 1, 0.0).passed);
    }
}
