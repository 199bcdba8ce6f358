//! A structured, anisotropic, curved mesh of the shell around the helical tail: rings of prisms
//! swept along the centre line — the first building block of the swimmer mesher (docs/meshing.md:
//! an isotropic background fine enough for the filament is ten times over budget, so the tail
//! gets elements that are small around it and long along it).
//!
//! The shell is the image of the box `(s, rho, theta)` under the sweep map
//!
//! ```text
//! X(s, rho, theta) = c(s) + rho (cos theta u(s) + sin theta w(s)),    r <= rho <= r_out,
//! ```
//!
//! with `c` the centre line, `(u, w)` a rotation-minimising frame normal to its tangent (double
//! reflection, Wang, Jüttler, Zheng & Liu 2008). Stations are spaced `along` in arc length,
//! refined where the centre line bends (the amplitude ramp at the root); the annulus has
//! `around` points per ring and `rings` geometric layers; prisms are split by the
//! minimum-index rule. **Every** mid-edge node is the image of its edge's parametric midpoint,
//! so the P2 elements follow the smooth map (tube nodes lie exactly on the tube) and stay valid
//! where projecting only the boundary nodes inverts thin elements. Markers: tube
//! [`markers::TAIL`], outer surface [`markers::WALL`], root annulus [`markers::INLET`], tip
//! annulus [`markers::OUTLET`]. The outer radius must stay below the centre line's curvature
//! radius (0.11 for the thesis' D6 tail at its root ramp).

use std::collections::HashMap;

use nalgebra::Vector3;

use crate::helix::Helix;
use crate::mesh::{markers, Marker, MeshError, TetMesh};
use crate::p2::{TET_EDGES, TET_FACES};
use crate::structured::split_prism;

/// The curvature radius of the centre line at `s`.
pub fn curvature_radius(h: &Helix, s: f64) -> f64 {
    let l = h.length();
    let e = 1e-5;
    let (a, b) = ((s - e).max(0.0), (s + e).min(l));
    let d1 = h.derivative(s);
    let d2 = (h.derivative(b) - h.derivative(a)) / (b - a);
    let k = d1.cross(&d2).norm() / d1.norm().powi(3);
    if k > 0.0 {
        1.0 / k
    } else {
        f64::INFINITY
    }
}

/// Centre-line parameters of the stations (vertex stations at even indices, edge midpoints at odd
/// ones): arc-length spacing `along`, refined to a quarter of the curvature radius.
fn stations(h: &Helix, along: f64) -> Vec<f64> {
    let fine = 4000;
    let l = h.length();
    let mut sigma = vec![0.0; fine + 1];
    for k in 1..=fine {
        let (a, b) = (l * (k - 1) as f64 / fine as f64, l * k as f64 / fine as f64);
        let darc = crate::quadrature::gauss_legendre(a, b, 1, |s| h.derivative(s).norm());
        let spacing = along.min(0.25 * curvature_radius(h, 0.5 * (a + b)));
        sigma[k] = sigma[k - 1] + darc / spacing;
    }
    let total = sigma[fine];
    let m = total.ceil().max(1.0) as usize;
    (0..=2 * m)
        .map(|k| {
            let target = total * k as f64 / (2 * m) as f64;
            let i = sigma.partition_point(|&a| a < target).clamp(1, fine);
            let (a0, a1) = (sigma[i - 1], sigma[i]);
            let f = if a1 > a0 { (target - a0) / (a1 - a0) } else { 0.0 };
            l * ((i - 1) as f64 + f) / fine as f64
        })
        .collect()
}

/// Rotation-minimising frames `(c, t, u)` at the given parameters.
fn frames(h: &Helix, s: &[f64]) -> Vec<(Vector3<f64>, Vector3<f64>, Vector3<f64>)> {
    let t0 = h.derivative(s[0]).normalize();
    let seed = if t0.y.abs() < 0.9 { Vector3::y() } else { Vector3::z() };
    let mut out = vec![(h.point(s[0]), t0, (seed - t0 * t0.dot(&seed)).normalize())];
    for k in 1..s.len() {
        let (x0, t_prev, u_prev) = out[k - 1];
        let x1 = h.point(s[k]);
        let t1 = h.derivative(s[k]).normalize();
        let v1 = x1 - x0;
        let c1 = v1.dot(&v1);
        let ul = u_prev - v1 * (2.0 / c1 * v1.dot(&u_prev));
        let tl = t_prev - v1 * (2.0 / c1 * v1.dot(&t_prev));
        let v2 = t1 - tl;
        let c2 = v2.dot(&v2);
        let u = if c2 > 0.0 { ul - v2 * (2.0 / c2 * v2.dot(&ul)) } else { ul };
        out.push((x1, t1, (u - t1 * t1.dot(&u)).normalize()));
    }
    out
}

/// The swept shell mesh `r <= rho <= r_out` around `helix` (see the module docs).
pub fn tube_shell(
    helix: &Helix,
    r: f64,
    r_out: f64,
    along: f64,
    around: usize,
    rings: usize,
) -> Result<TetMesh, MeshError> {
    let s = stations(helix, along);
    let fr = frames(helix, &s);
    let m = (s.len() - 1) / 2; // vertex stations 0..=m at even indices
                               // Parametric grid: station index on the doubled grid, radius index on a doubled radial grid,
                               // angle index on a doubled angular grid, so that every edge midpoint is a grid point.
    let radius = |j2: usize| r * (r_out / r).powf(j2 as f64 / (2 * rings) as f64);
    let map = |k2: usize, j2: usize, i2: usize| {
        let (c, t, u) = fr[k2];
        let w = t.cross(&u);
        let th = std::f64::consts::PI * i2 as f64 / around as f64;
        let p = c + (u * th.cos() + w * th.sin()) * radius(j2);
        [p.x, p.y, p.z]
    };
    let per = (rings + 1) * around;
    let vid = |k: usize, j: usize, i: usize| (k * per + j * around + i % around) as u32;
    let mut points = Vec::with_capacity((m + 1) * per);
    let mut param = Vec::with_capacity((m + 1) * per);
    for k in 0..=m {
        for j in 0..=rings {
            for i in 0..around {
                points.push(map(2 * k, 2 * j, 2 * i));
                param.push((k, j, i));
            }
        }
    }
    let mut lin = Vec::new();
    for k in 0..m {
        for j in 0..rings {
            for i in 0..around {
                let q = [(j, i), (j, i + 1), (j + 1, i + 1), (j + 1, i)];
                let tris = if (i + j) % 2 == 0 {
                    [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]
                } else {
                    [[q[0], q[1], q[3]], [q[1], q[2], q[3]]]
                };
                for tri in tris {
                    let b = tri.map(|(jj, ii)| vid(k, jj, ii));
                    let t = tri.map(|(jj, ii)| vid(k + 1, jj, ii));
                    lin.extend(split_prism([b[0], b[1], b[2], t[0], t[1], t[2]]));
                }
            }
        }
    }
    // Mid-edge nodes at the images of the parametric midpoints (angles unwrapped across 0).
    let mut mids: HashMap<(u32, u32), u32> = HashMap::new();
    let mut tets = Vec::with_capacity(lin.len());
    for t in &lin {
        let mut q = [0u32; 10];
        q[..4].copy_from_slice(t);
        for (e, &(a, b)) in TET_EDGES.iter().enumerate() {
            let key = (t[a].min(t[b]), t[a].max(t[b]));
            let id = *mids.entry(key).or_insert_with(|| {
                let (ka, ja, ia) = param[t[a] as usize];
                let (kb, jb, ib) = param[t[b] as usize];
                let (ia, ib) = (ia as i64, ib as i64);
                let ib = if ib - ia > around as i64 / 2 {
                    ib - around as i64
                } else if ia - ib > around as i64 / 2 {
                    ib + around as i64
                } else {
                    ib
                };
                let i2 = (ia + ib).rem_euclid(2 * around as i64) as usize;
                points.push(map(ka + kb, ja + jb, i2));
                (points.len() - 1) as u32
            });
            q[4 + e] = id;
        }
        tets.push(q);
    }
    // Boundary triangles, classified by the grid indices of their vertices.
    let mut triangles: Vec<([u32; 3], Marker)> = Vec::new();
    for t in &lin {
        for f in TET_FACES {
            let v = [t[f[0]], t[f[1]], t[f[2]]];
            let p = v.map(|n| param[n as usize]);
            let marker = if p.iter().all(|x| x.1 == 0) {
                markers::TAIL
            } else if p.iter().all(|x| x.1 == rings) {
                markers::WALL
            } else if p.iter().all(|x| x.0 == 0) {
                markers::INLET
            } else if p.iter().all(|x| x.0 == m) {
                markers::OUTLET
            } else {
                continue;
            };
            triangles.push((v, marker));
        }
    }
    // Orientation: from_quadratic requires positive tetrahedra; swap vertices 1 and 2 (with
    // their edge nodes) where needed.
    for q in tets.iter_mut() {
        let x: Vec<[f64; 3]> = q[..4].iter().map(|&n| points[n as usize]).collect();
        if crate::mesh::tet_volume([x[0], x[1], x[2], x[3]]) < 0.0 {
            // Swapping local vertices 1 and 2 exchanges edges (0,1)<->(0,2) and (1,3)<->(2,3).
            q.swap(1, 2);
            q.swap(4, 6);
            q.swap(8, 9);
        }
    }
    TetMesh::from_quadratic(points, tets, &triangles)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::helix::{Envelope, Handedness};
    use std::f64::consts::PI;

    #[test]
    fn shell_has_the_exact_volume_and_tube_area_for_the_thesis_extremes() {
        for (b, lambda) in [(0.1, 4.8), (0.2, 1.6), (0.4, 0.8)] {
            let h = Helix::new(b, lambda, 4.8, Envelope::Gaussian { width: 0.3 }, Handedness::Left, 0.0).unwrap();
            // The outer radius stays well inside the smallest curvature radius, where the sweep
            // map's Jacobian 1 - rho kappa cos(...) would vanish (0.11 for D6 at the root ramp).
            let min_rc = (1..400).map(|k| curvature_radius(&h, 4.8 * k as f64 / 400.0)).fold(f64::INFINITY, f64::min);
            let (r, r_out) = (0.05, (0.1f64).min(0.7 * min_rc));
            let m = tube_shell(&h, r, r_out, 0.08, 12, 2).unwrap();
            m.check_topology().unwrap();
            let s = h.arc_length();
            let vol = PI * (r_out * r_out - r * r) * s;
            let area = 2.0 * PI * r * s;
            let q = m.quality();
            eprintln!(
                "tube shell B={b} lambda={lambda}: {} tets, dihedral {:.1}..{:.1} deg, min Jacobian ratio {:.3}, volume error {:+.2e}, tube area error {:+.2e}",
                q.tets,
                q.min_dihedral,
                q.max_dihedral,
                q.min_jacobian_ratio,
                m.volume() / vol - 1.0,
                m.area(markers::TAIL) / area - 1.0
            );
            assert!(q.min_jacobian_ratio > 0.0);
            assert!((m.volume() / vol - 1.0).abs() < 3e-3, "volume {} vs {vol}", m.volume());
            assert!((m.area(markers::TAIL) / area - 1.0).abs() < 3e-3, "area {} vs {area}", m.area(markers::TAIL));
        }
    }
}
