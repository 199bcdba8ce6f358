//! Structured meshes of simple domains, for verifying the finite-element solver against exact
//! solutions: a box (Kuhn's six-tetrahedron cube split), a circular pipe (a disk triangulation
//! extruded along x) and a radial shell around a sphere (a cubed-sphere triangulation extruded
//! along rays to an outer star-shaped boundary: a concentric sphere, or a closed tube).
//!
//! Extruded prisms are split into three tetrahedra by the minimum-global-index rule (Dompierre et
//! al. 1999), which makes neighbouring prisms split their shared quadrilaterals the same way, so
//! the result is conforming.

use crate::mesh::{markers, Marker, MeshError, TetMesh};

/// Split the prism `v[0..3]` (bottom) / `v[3..6]` (top, `v[i+3]` above `v[i]`) into three
/// tetrahedra, consistently with its neighbours.
pub fn split_prism(v: [u32; 6]) -> [[u32; 4]; 3] {
    const ROT: [[usize; 6]; 6] = [
        [0, 1, 2, 3, 4, 5],
        [1, 2, 0, 4, 5, 3],
        [2, 0, 1, 5, 3, 4],
        [3, 5, 4, 0, 2, 1],
        [4, 3, 5, 1, 0, 2],
        [5, 4, 3, 2, 1, 0],
    ];
    let imin = (0..6).min_by_key(|&i| v[i]).expect("six vertices");
    let r = ROT[imin];
    let w: Vec<u32> = r.iter().map(|&i| v[i]).collect();
    if w[1].min(w[5]) < w[2].min(w[4]) {
        [[w[0], w[1], w[2], w[5]], [w[0], w[1], w[5], w[4]], [w[0], w[4], w[5], w[3]]]
    } else {
        [[w[0], w[1], w[2], w[4]], [w[0], w[4], w[2], w[5]], [w[0], w[4], w[5], w[3]]]
    }
}

/// The Kuhn (Freudenthal) triangulation of the box `[lo, hi]` with `n[d]` cubes along each
/// axis: per cube the six simplices `(v, v + e_p1, v + e_p1 + e_p2, v + e_p1 + e_p2 + e_p3)`
/// over the permutations `p`, vertices in that path order (which newest-vertex bisection uses).
pub fn kuhn_box(lo: [f64; 3], hi: [f64; 3], n: [usize; 3]) -> (Vec<[f64; 3]>, Vec<[u32; 4]>) {
    let axis =
        |d: usize| -> Vec<f64> { (0..=n[d]).map(|m| lo[d] + (hi[d] - lo[d]) * m as f64 / n[d] as f64).collect() };
    kuhn_grid([&axis(0), &axis(1), &axis(2)])
}

/// The Kuhn triangulation of the tensor-product grid with the given (increasing) coordinates per
/// axis: six tetrahedra per cell, the same combinatorics as [`kuhn_box`] (so newest-vertex
/// bisection keeps it conforming), with grid planes wherever the caller needs a flat boundary.
pub fn kuhn_grid(axes: [&[f64]; 3]) -> (Vec<[f64; 3]>, Vec<[u32; 4]>) {
    let n = [axes[0].len() - 1, axes[1].len() - 1, axes[2].len() - 1];
    let id = |i: usize, j: usize, k: usize| (i + (n[0] + 1) * (j + (n[1] + 1) * k)) as u32;
    let mut pts = Vec::new();
    for &z in axes[2] {
        for &y in axes[1] {
            for &x in axes[0] {
                pts.push([x, y, z]);
            }
        }
    }
    const PERMS: [[usize; 3]; 6] = [[0, 1, 2], [0, 2, 1], [1, 0, 2], [1, 2, 0], [2, 0, 1], [2, 1, 0]];
    let mut tets = Vec::new();
    for k in 0..n[2] {
        for j in 0..n[1] {
            for i in 0..n[0] {
                for p in PERMS {
                    let mut c = [i, j, k];
                    let mut t = [id(c[0], c[1], c[2]), 0, 0, 0];
                    for (s, &d) in p.iter().enumerate() {
                        c[d] += 1;
                        t[s + 1] = id(c[0], c[1], c[2]);
                    }
                    tets.push(t);
                }
            }
        }
    }
    (pts, tets)
}

/// The box `[lo, hi]` with `n[d]` cubes along each axis, six Kuhn tetrahedra per cube (all
/// straight). Every boundary face gets `marker(face vertices)`.
pub fn box_mesh(
    lo: [f64; 3],
    hi: [f64; 3],
    n: [usize; 3],
    marker: impl Fn([[f64; 3]; 3]) -> Marker,
) -> Result<TetMesh, MeshError> {
    let (pts, tets) = kuhn_box(lo, hi, n);
    TetMesh::from_linear(pts, tets, marker, |_, p, _| p)
}

/// A triangulation of the disk of radius `r` from an `n x n` square grid mapped by the
/// elliptical grid map `x = u sqrt(1 - v^2/2), y = v sqrt(1 - u^2/2)`, diagonals pointing at the
/// square's corners so that no triangle has two edges on the circle.
pub fn disk(r: f64, n: usize) -> (Vec<[f64; 2]>, Vec<[u32; 3]>) {
    let id = |i: usize, j: usize| (i + (n + 1) * j) as u32;
    let mut pts = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            let u = -1.0 + 2.0 * i as f64 / n as f64;
            let v = -1.0 + 2.0 * j as f64 / n as f64;
            pts.push([r * u * (1.0 - v * v / 2.0).sqrt(), r * v * (1.0 - u * u / 2.0).sqrt()]);
        }
    }
    let mut tris = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let uc = -1.0 + (2.0 * i as f64 + 1.0) / n as f64;
            let vc = -1.0 + (2.0 * j as f64 + 1.0) / n as f64;
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            if uc * vc > 0.0 {
                tris.push([a, b, c]);
                tris.push([a, c, d]);
            } else {
                tris.push([a, b, d]);
                tris.push([b, c, d]);
            }
        }
    }
    (pts, tris)
}

/// Extrude a triangulation of the y-z plane along x through the layers `xs` into tetrahedra.
fn extrude_x(section: &(Vec<[f64; 2]>, Vec<[u32; 3]>), xs: &[f64]) -> (Vec<[f64; 3]>, Vec<[u32; 4]>) {
    let (p2, tris) = section;
    let nv = p2.len() as u32;
    let mut pts = Vec::new();
    for &x in xs {
        for p in p2 {
            pts.push([x, p[0], p[1]]);
        }
    }
    let mut tets = Vec::new();
    for l in 0..xs.len() as u32 - 1 {
        for t in tris {
            let b = [t[0] + l * nv, t[1] + l * nv, t[2] + l * nv];
            tets.extend(split_prism([b[0], b[1], b[2], b[0] + nv, b[1] + nv, b[2] + nv]));
        }
    }
    (pts, tets)
}

/// A circular pipe of radius `r` along x from `x0` to `x1`: `n` cells across the diameter,
/// `nx` layers along x. Markers: [`markers::WALL`], [`markers::INLET`] (x0), [`markers::OUTLET`]
/// (x1); wall mid-edge nodes on the exact cylinder.
pub fn pipe(r: f64, x0: f64, x1: f64, n: usize, nx: usize) -> Result<TetMesh, MeshError> {
    let xs: Vec<f64> = (0..=nx).map(|k| x0 + (x1 - x0) * k as f64 / nx as f64).collect();
    let (pts, tets) = extrude_x(&disk(r, n), &xs);
    let tol = 1e-9 * (x1 - x0);
    TetMesh::from_linear(
        pts,
        tets,
        |f| {
            if f.iter().all(|p| (p[0] - x0).abs() < tol) {
                markers::INLET
            } else if f.iter().all(|p| (p[0] - x1).abs() < tol) {
                markers::OUTLET
            } else {
                markers::WALL
            }
        },
        |m, p, _| if m == markers::WALL { radial_yz(p, r) } else { p },
    )
}

fn radial_yz(p: [f64; 3], r: f64) -> [f64; 3] {
    let s = r / p[1].hypot(p[2]);
    [p[0], p[1] * s, p[2] * s]
}

fn normalize(p: [f64; 3]) -> [f64; 3] {
    let n = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
    [p[0] / n, p[1] / n, p[2] / n]
}

/// A cubed-sphere triangulation of the unit sphere with `n x n` cells per cube face
/// (equiangular), each cell split along its shorter diagonal.
pub fn cubed_sphere(n: usize) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    use std::collections::HashMap;
    let mut index: HashMap<[i64; 3], u32> = HashMap::new();
    let mut pts = Vec::new();
    let mut get = |c: [i64; 3], pts: &mut Vec<[f64; 3]>| -> u32 {
        *index.entry(c).or_insert_with(|| {
            let h = n as f64 / 2.0;
            let mut u = [c[0] as f64 / h - 1.0, c[1] as f64 / h - 1.0, c[2] as f64 / h - 1.0];
            for x in u.iter_mut() {
                if x.abs() < 1.0 - 1e-12 {
                    *x = (std::f64::consts::FRAC_PI_4 * *x).tan();
                }
            }
            pts.push(normalize(u));
            (pts.len() - 1) as u32
        })
    };
    let n = n as i64;
    let mut tris = Vec::new();
    for axis in 0..3 {
        for side in [0, n] {
            let (a1, a2) = ((axis + 1) % 3, (axis + 2) % 3);
            for i in 0..n {
                for j in 0..n {
                    let corner = |di: i64, dj: i64| {
                        let mut c = [0i64; 3];
                        c[axis] = side;
                        c[a1] = i + di;
                        c[a2] = j + dj;
                        c
                    };
                    let q = [corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)].map(|c| get(c, &mut pts));
                    let d = |a: u32, b: u32| {
                        let (p, r) = (pts[a as usize], pts[b as usize]);
                        (p[0] - r[0]).powi(2) + (p[1] - r[1]).powi(2) + (p[2] - r[2]).powi(2)
                    };
                    if d(q[0], q[2]) <= d(q[1], q[3]) {
                        tris.push([q[0], q[1], q[2]]);
                        tris.push([q[0], q[2], q[3]]);
                    } else {
                        tris.push([q[0], q[1], q[3]]);
                        tris.push([q[1], q[2], q[3]]);
                    }
                }
            }
        }
    }
    (pts, tris)
}

/// The point of the shell's map at direction `d` and layer parameter `t` in [0, 1]:
/// `a (outer(d) / a)^t d`.
fn shell_point(a: f64, outer: &impl Fn([f64; 3]) -> f64, d: [f64; 3], t: f64) -> [f64; 3] {
    let r = a * (outer(d) / a).powf(t);
    [d[0] * r, d[1] * r, d[2] * r]
}

/// Whether `p` lies on the sphere of radius `a` about the origin.
fn on_sphere(p: &[f64; 3], a: f64) -> bool {
    ((p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt() - a).abs() < 1e-9 * a
}

/// The straight mesh of a radial shell.
struct ShellVertices {
    /// The cubed sphere's directions (vertex `v` lies on ray `v % dirs.len()`).
    dirs: Vec<[f64; 3]>,
    /// The `layers + 1` copies of the directions along the rays, layer by layer.
    points: Vec<[f64; 3]>,
    /// Three tetrahedra per prism between neighbouring layers.
    tets: Vec<[u32; 4]>,
}

fn shell_vertices(a: f64, outer: &impl Fn([f64; 3]) -> f64, n: usize, layers: usize) -> ShellVertices {
    let (dirs, tris) = cubed_sphere(n);
    let nv = dirs.len() as u32;
    let points = (0..=layers)
        .flat_map(|k| dirs.iter().map(move |&d| (d, k as f64 / layers as f64)))
        .map(|(d, t)| shell_point(a, outer, d, t))
        .collect();
    let mut tets = Vec::new();
    for l in 0..layers as u32 {
        for t in &tris {
            let b = [t[0] + l * nv, t[1] + l * nv, t[2] + l * nv];
            tets.extend(split_prism([b[0], b[1], b[2], b[0] + nv, b[1] + nv, b[2] + nv]));
        }
    }
    ShellVertices { dirs, points, tets }
}

/// The region between the sphere of radius `a` (centre at the origin) and an outer boundary that
/// every ray from the centre crosses once, at distance `outer(direction)`: `n x n` cells per
/// cube face, `layers` radial layers spaced geometrically, `r_k = a (outer / a)^(k / layers)`, so
/// that the elements keep their aspect ratio from the sphere outwards. The sphere gets
/// [`markers::BODY`] and its mid-edge nodes lie on it; `mark` and `project` handle the outer
/// boundary.
pub fn radial_shell(
    a: f64,
    outer: impl Fn([f64; 3]) -> f64,
    n: usize,
    layers: usize,
    mark: impl Fn([[f64; 3]; 3]) -> Marker,
    project: impl Fn(Marker, [f64; 3], [[f64; 3]; 2]) -> [f64; 3],
) -> Result<TetMesh, MeshError> {
    let shell = shell_vertices(a, &outer, n, layers);
    TetMesh::from_linear(
        shell.points,
        shell.tets,
        |f| if f.iter().all(|p| on_sphere(p, a)) { markers::BODY } else { mark(f) },
        |m, p, ends| {
            if m == markers::BODY {
                let q = normalize(p);
                [q[0] * a, q[1] * a, q[2] * a]
            } else {
                project(m, p, ends)
            }
        },
    )
}

/// As [`radial_shell`], with every mid-edge node on the shell's map
/// `(d, t) -> a (outer(d) / a)^t d` at the mean direction and layer of the edge's ends, so that
/// the layers are curved like the sphere and the outer boundary (`t = 1`) is met exactly, whatever
/// its shape. [`radial_shell`] curves the sphere's edges only; where a layer is thinner than about
/// four times the sag of the sphere's edges (a sphere close to a wall), its elements invert and
/// this map is needed.
pub fn radial_shell_mapped(
    a: f64,
    outer: impl Fn([f64; 3]) -> f64,
    n: usize,
    layers: usize,
    mark: impl Fn([[f64; 3]; 3]) -> Marker,
) -> Result<TetMesh, MeshError> {
    let ShellVertices { dirs, points, tets } = shell_vertices(a, &outer, n, layers);
    let nv = dirs.len() as u32;
    let mut mesh = TetMesh::from_linear_unchecked(
        points,
        tets,
        |f| if f.iter().all(|p| on_sphere(p, a)) { markers::BODY } else { mark(f) },
        |_, p, _| p,
    )?;
    for t in 0..mesh.tets.len() {
        let q = mesh.tets[t];
        for (k, &(u, v)) in crate::p2::TET_EDGES.iter().enumerate() {
            let (u, v) = (q[u], q[v]);
            let d = normalize([0, 1, 2].map(|i| dirs[(u % nv) as usize][i] + dirs[(v % nv) as usize][i]));
            let layer = (u / nv + v / nv) as f64 / (2 * layers) as f64;
            mesh.points[q[4 + k] as usize] = shell_point(a, &outer, d, layer);
        }
    }
    mesh.curved.iter_mut().for_each(|c| *c = true);
    mesh.check_jacobians()?;
    Ok(mesh)
}

/// A spherical shell `a < r < b`: inner sphere [`markers::BODY`], outer sphere [`markers::WALL`],
/// both curved.
pub fn spherical_shell(a: f64, b: f64, n: usize, layers: usize) -> Result<TetMesh, MeshError> {
    radial_shell(
        a,
        |_| b,
        n,
        layers,
        |_| markers::WALL,
        |_, p, _| {
            let q = normalize(p);
            [q[0] * b, q[1] * b, q[2] * b]
        },
    )
}

/// A sphere of radius `a` at the centre of a closed tube of radius `r` and length `2 l` (axis
/// x): sphere [`markers::BODY`], tube wall and end caps [`markers::WALL`]. Mid-edge nodes of wall
/// edges with both ends on the cylinder lie on it; the others (on the caps, or across the rim
/// circle) stay straight.
pub fn sphere_in_closed_tube(a: f64, r: f64, l: f64, n: usize, layers: usize) -> Result<TetMesh, MeshError> {
    let outer = move |d: [f64; 3]| {
        let rho = d[1].hypot(d[2]);
        let to_wall = if rho > 0.0 { r / rho } else { f64::INFINITY };
        let to_cap = if d[0] != 0.0 { l / d[0].abs() } else { f64::INFINITY };
        to_wall.min(to_cap)
    };
    let tol = 1e-9 * r;
    radial_shell(a, outer, n, layers, |_| markers::WALL, move |_, p, ends| on_cylinder_midpoint(p, ends, r, tol))
}

/// The mid-edge node of a chord with both ends on the cylinder of radius `r` (axis x), moved onto
/// it; any other edge's node unchanged.
pub fn on_cylinder_midpoint(p: [f64; 3], ends: [[f64; 3]; 2], r: f64, tol: f64) -> [f64; 3] {
    on_offset_cylinder_midpoint(p, ends, r, 0.0, tol)
}

/// As [`on_cylinder_midpoint`] for a cylinder whose axis is the line `y = 0, z = z0`.
pub fn on_offset_cylinder_midpoint(p: [f64; 3], ends: [[f64; 3]; 2], r: f64, z0: f64, tol: f64) -> [f64; 3] {
    if ends.iter().all(|e| (e[1].hypot(e[2] - z0) - r).abs() < tol) {
        let q = radial_yz([p[0], p[1], p[2] - z0], r);
        [q[0], q[1], q[2] + z0]
    } else {
        p
    }
}

/// A sphere of radius `a` at the origin inside a closed tube of radius `r` and length `2 l` whose
/// axis is the line `y = 0, z = z0` (`|z0| + a < r`): the sphere sits `|z0|` off the tube axis.
/// Markers and curved nodes as in [`sphere_in_closed_tube`].
pub fn sphere_in_offset_closed_tube(
    a: f64,
    r: f64,
    l: f64,
    z0: f64,
    n: usize,
    layers: usize,
) -> Result<TetMesh, MeshError> {
    // Distance from the origin along d to the cylinder (y^2 + (z - z0)^2 = r^2) or a cap.
    let outer = move |d: [f64; 3]| {
        let q = d[1] * d[1] + d[2] * d[2];
        let to_wall = if q > 0.0 {
            let b = d[2] * z0;
            (b + (b * b - q * (z0 * z0 - r * r)).sqrt()) / q
        } else {
            f64::INFINITY
        };
        let to_cap = if d[0] != 0.0 { l / d[0].abs() } else { f64::INFINITY };
        to_wall.min(to_cap)
    };
    let tol = 1e-9 * r;
    radial_shell(
        a,
        outer,
        n,
        layers,
        |_| markers::WALL,
        move |_, p, ends| on_offset_cylinder_midpoint(p, ends, r, z0, tol),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn box_mesh_is_conforming_and_exact() {
        let m = box_mesh([0.0; 3], [1.0, 2.0, 3.0], [3, 4, 5], |_| 1).unwrap();
        m.check_topology().unwrap();
        assert_eq!(m.tets.len(), 6 * 60);
        assert!((m.volume() - 6.0).abs() < 1e-12);
        assert!((m.area(1) - 22.0).abs() < 1e-12);
    }

    #[test]
    fn pipe_has_the_volume_and_area_of_the_cylinder() {
        let m = pipe(1.0, 0.0, 2.0, 8, 4).unwrap();
        m.check_topology().unwrap();
        let q = m.quality();
        assert!(q.min_jacobian_ratio > 0.3, "{q:?}");
        // P2 geometry: volume and area converge like h^4 (here within 0.1 %).
        assert!((m.volume() / (2.0 * PI) - 1.0).abs() < 1e-3, "{}", m.volume());
        assert!((m.area(markers::WALL) / (4.0 * PI) - 1.0).abs() < 1e-3);
        assert!((m.area(markers::INLET) / PI - 1.0).abs() < 2e-3);
    }

    #[test]
    fn shell_has_the_volume_of_the_shell() {
        let m = spherical_shell(0.5, 1.0, 6, 6).unwrap();
        m.check_topology().unwrap();
        let exact = 4.0 / 3.0 * PI * (1.0 - 0.125);
        assert!((m.volume() / exact - 1.0).abs() < 1e-3, "{}", m.volume() / exact);
        assert!((m.area(markers::BODY) / (PI) - 1.0).abs() < 1e-3);
    }

    #[test]
    fn mapped_shell_is_exact_and_stays_valid_in_a_thin_gap() {
        let m = radial_shell_mapped(0.5, |_| 1.0, 6, 6, |_| markers::WALL).unwrap();
        m.check_topology().unwrap();
        let exact = 4.0 / 3.0 * PI * (1.0 - 0.125);
        assert!((m.volume() / exact - 1.0).abs() < 1e-3, "{}", m.volume() / exact);
        assert!((m.area(markers::WALL) / (4.0 * PI) - 1.0).abs() < 1e-3);
        // A sphere 0.54 radii from the wall x = 1.5431: 16 layers in the gap are thinner than four
        // times the sag of the sphere's edges, which inverts the sphere-only curving.
        let outer = |d: [f64; 3]| if d[0] > 0.0 { (1.5431 / d[0]).min(20.0) } else { 20.0 };
        assert!(matches!(
            radial_shell(1.0, outer, 8, 16, |_| markers::WALL, |_, p, _| p),
            Err(MeshError::InvertedCurved { .. })
        ));
        let m = radial_shell_mapped(1.0, outer, 8, 16, |_| markers::WALL).unwrap();
        assert!(m.quality().min_jacobian_ratio > 0.0);
        assert!((m.area(markers::BODY) / (4.0 * PI) - 1.0).abs() < 1e-3);
    }

    #[test]
    fn prism_split_is_consistent_across_a_shared_face() {
        // Two prisms sharing the quad (1,2,4,5): both must split it along the same diagonal.
        let a = split_prism([0, 1, 2, 3, 4, 5]);
        let b = split_prism([1, 6, 2, 4, 7, 5]);
        let diag = |ts: &[[u32; 4]; 3]| {
            let has = |u: u32, v: u32| ts.iter().any(|t| t.contains(&u) && t.contains(&v));
            (has(1, 5), has(2, 4))
        };
        assert_eq!(diag(&a), diag(&b));
        assert_ne!(diag(&a).0, diag(&a).1);
    }
}
