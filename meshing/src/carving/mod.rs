//! Carving a body-fitted tetrahedral mesh out of a background mesh with a signed distance
//! function: snap the vertices close to the surface onto it, cut the remaining crossing edges,
//! and split the cut tetrahedra (the scheme of isosurface stuffing, Labelle & Shewchuk 2007,
//! applied to a graded bisection mesh).
//!
//! With `phi < 0` in the domain:
//!
//! 1. **Cut points.** Every edge whose end values have strictly opposite signs gets the root of
//!    `phi` on it (Illinois regula falsi to `1e-13` of the edge length).
//! 2. **Snapping.** A vertex whose nearest cut point lies within `alpha` times the edge length is
//!    moved onto it and gets `phi = 0`; cut points on the edges of snapped vertices disappear.
//!    Snapping is what keeps the split tetrahedra away from slivers. A vertex on a *feature
//!    plane* (a flat boundary that the background resolves exactly, e.g. the body's rear face)
//!    only snaps along edges inside that plane, so the plane stays flat; a snap that would
//!    flatten or invert a neighbouring tetrahedron is skipped.
//! 3. **Splitting.** The domain part of each tetrahedron (vertices with `phi <= 0` and the cut
//!    points) is convex; it is split by coning from its lowest-numbered vertex over the faces
//!    that do not contain it, each face triangulated from *its* lowest-numbered vertex. Cut
//!    points are numbered after all vertices, so the diagonal of a quadrilateral on a shared
//!    face depends on that face only and neighbours agree: the result is conforming.
//!    Tetrahedra with only `phi >= 0` vertices are dropped, those with only zeros are kept when
//!    their centroid is inside.
//!
//! A surface meeting a feature plane at a crease (a rod standing on a face) is where this scheme
//! has no vertices to give: the plane's vertices all have `phi >= 0` on both sides of the crease.
//! [`PlaneSide`] carves the tetrahedra on the rod's side of the plane with the rod's function
//! alone, which cuts the plane's edges on the crease.

pub mod closed_elements;

use std::collections::HashMap;

use rayon::prelude::*;

use crate::background::bisection::LinearMesh;
use crate::mesh::{dihedral_angles, tet_volume};

/// A plane `x[axis] = value` that the background resolves with faces and that must stay flat.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FeaturePlane {
    /// Coordinate axis of the normal.
    pub axis: usize,
    /// Position.
    pub value: f64,
}

/// Counts from a carving, for the mesh report.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CarveStats {
    /// Vertices snapped onto the surface.
    pub snapped: usize,
    /// Snaps skipped because they would have degraded a neighbour.
    pub snaps_skipped: usize,
    /// Edges cut.
    pub cuts: usize,
}

fn lerp(a: [f64; 3], b: [f64; 3], t: f64) -> [f64; 3] {
    [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2])]
}

/// The root of `phi` on the segment `a`-`b` as a fraction from `a` (`phi(a) < 0 < phi(b)` or the
/// reverse).
fn root(phi: &impl Fn([f64; 3]) -> f64, a: [f64; 3], b: [f64; 3], fa: f64, fb: f64) -> f64 {
    let (mut t0, mut t1, mut f0, mut f1) = (0.0, 1.0, fa, fb);
    let mut side = 0;
    for _ in 0..100 {
        let t = (t0 * f1 - t1 * f0) / (f1 - f0);
        let f = phi(lerp(a, b, t));
        if f == 0.0 || (t1 - t0) < 1e-13 {
            return t;
        }
        if (f < 0.0) == (f0 < 0.0) {
            t0 = t;
            f0 = f;
            if side == -1 {
                f1 *= 0.5;
            }
            side = -1;
        } else {
            t1 = t;
            f1 = f;
            if side == 1 {
                f0 *= 0.5;
            }
            side = 1;
        }
    }
    (t0 * f1 - t1 * f0) / (f1 - f0)
}

fn min_dihedral(p: [[f64; 3]; 4]) -> f64 {
    dihedral_angles(p).into_iter().fold(180.0, f64::min)
}

/// The side of a feature plane that is carved with its own function: where a surface meets the
/// plane at a crease (the tail shell's offset tube on the body's rear face), the plane's vertices
/// on both sides of the crease lie on the boundary or outside the domain (`phi >= 0`), so no cut
/// point falls on the crease and the carving chamfers it, with faces across the fluid from the
/// plane to the other surface. On the side of the plane away from the solid behind it, the domain
/// is that of the other surface alone: its function `phi` is negative on the plane beyond the
/// crease, so the plane's edges are cut on the crease and the carving resolves it. Vertices on
/// the plane carry both values; a tetrahedron takes the values of its side. Plane vertices snap
/// onto this side's cut points only along the plane's edges, so the plane stays flat.
pub struct PlaneSide<'a> {
    /// The plane, a grid plane of the background.
    pub plane: FeaturePlane,
    /// Which side: `x[axis] <= value` (true) or `x[axis] >= value`.
    pub below: bool,
    /// The domain function on that side.
    pub phi: &'a (dyn Fn([f64; 3]) -> f64 + Sync),
}

/// Carve the domain `phi < 0` out of `background`. Returns the carved linear mesh (unused
/// vertices removed, numbering in background order, cut points after the vertices) and counts.
/// With a [`PlaneSide`], the tetrahedra on that side of its plane are carved with its function.
pub fn carve(
    background: &LinearMesh,
    phi: impl Fn([f64; 3]) -> f64 + Sync,
    planes: &[FeaturePlane],
    side: Option<PlaneSide<'_>>,
    alpha: f64,
) -> (LinearMesh, CarveStats) {
    let mut points = background.points.clone();
    let tets = &background.tets;
    let phis: [&(dyn Fn([f64; 3]) -> f64 + Sync); 2] = [&phi, side.as_ref().map_or(&phi, |s| s.phi)];
    // Values at round-off level are zeros: a root found at such a vertex would duplicate it.
    let zero_small = |v: f64| if v.abs() < 1e-12 { 0.0 } else { v };
    let mut f: [Vec<f64>; 2] = [0, 1].map(|k| {
        if k == 1 && side.is_none() {
            return Vec::new();
        }
        points.par_iter().map(|&p| zero_small(phis[k](p))).collect()
    });
    // Which values each tetrahedron takes: 1 on the plane side, 0 elsewhere.
    let tet_side: Vec<usize> = match &side {
        None => vec![0; tets.len()],
        Some(s) => tets
            .par_iter()
            .map(|t| {
                let x = |v: u32| points[v as usize][s.plane.axis];
                let on_side = |v: u32| if s.below { x(v) <= s.plane.value } else { x(v) >= s.plane.value };
                t.iter().all(|&v| on_side(v)) as usize
            })
            .collect(),
    };
    // Unique edges of each side, in a deterministic order.
    let edges: [Vec<(u32, u32)>; 2] = [0, 1].map(|k| {
        let mut e: Vec<(u32, u32)> = tets
            .iter()
            .zip(&tet_side)
            .filter(|&(_, &s)| s == k)
            .flat_map(|(t, _)| {
                [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)].map(|(i, j)| (t[i].min(t[j]), t[i].max(t[j])))
            })
            .collect();
        e.par_sort_unstable();
        e.dedup();
        e
    });
    let crossing = |f: &[f64], (u, v): (u32, u32)| {
        let (a, b) = (f[u as usize], f[v as usize]);
        (a < 0.0 && b > 0.0) || (a > 0.0 && b < 0.0)
    };
    let cut_t: [Vec<((u32, u32), f64)>; 2] = [0, 1].map(|k| {
        edges[k]
            .par_iter()
            .filter(|&&e| crossing(&f[k], e))
            .map(|&(u, v)| {
                let (a, b) = (points[u as usize], points[v as usize]);
                ((u, v), root(&phis[k], a, b, f[k][u as usize], f[k][v as usize]))
            })
            .collect()
    });
    // Snap candidates: for each vertex the nearest cut (as a fraction of its edge) and its side.
    let mut best: HashMap<u32, (f64, [f64; 3], usize)> = HashMap::new();
    for (k, cuts) in cut_t.iter().enumerate() {
        let side_plane = side.as_ref().filter(|_| k == 1).map(|s| s.plane);
        let features: Vec<FeaturePlane> = planes.iter().copied().chain(side_plane).collect();
        let on_plane = |p: [f64; 3]| features.iter().any(|q| p[q.axis] == q.value);
        let same_plane =
            |a: [f64; 3], b: [f64; 3]| features.iter().any(|q| a[q.axis] == q.value && b[q.axis] == q.value);
        for &((u, v), t) in cuts {
            let (pu, pv) = (points[u as usize], points[v as usize]);
            let allowed = |w: [f64; 3]| !on_plane(w) || same_plane(pu, pv);
            let x = lerp(pu, pv, t);
            for (w, frac) in [(u, t), (v, 1.0 - t)] {
                if frac < alpha && allowed(points[w as usize]) {
                    let e = best.entry(w).or_insert((f64::INFINITY, x, k));
                    if frac < e.0 {
                        *e = (frac, x, k);
                    }
                }
            }
        }
    }
    // Vertex -> incident tetrahedra, to check a snap against its neighbours.
    let mut star: Vec<Vec<u32>> = vec![Vec::new(); points.len()];
    for (i, t) in tets.iter().enumerate() {
        for &v in t {
            star[v as usize].push(i as u32);
        }
    }
    let mut stats = CarveStats::default();
    let mut order: Vec<(u32, f64)> = best.iter().map(|(&v, &(frac, _, _))| (v, frac)).collect();
    order.sort_unstable_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
    for (v, _) in order {
        let (_, target, k) = best[&v];
        let old = points[v as usize];
        let before: f64 = star[v as usize]
            .iter()
            .map(|&t| min_dihedral(tets[t as usize].map(|i| points[i as usize])))
            .fold(180.0, f64::min);
        points[v as usize] = target;
        let ok = star[v as usize].iter().all(|&t| {
            let p = tets[t as usize].map(|i| points[i as usize]);
            let q = tets[t as usize].map(|i| if i == v { old } else { points[i as usize] });
            // Same orientation, and not flattened below a fraction of the old quality.
            tet_volume(p) * tet_volume(q) > 0.0 && min_dihedral(p) > (0.25 * before).min(5.0)
        });
        if ok {
            f[k][v as usize] = 0.0;
            // The other side's value where the vertex now is (on the crease: zero too).
            if side.is_some() {
                f[1 - k][v as usize] = zero_small(phis[1 - k](target));
            }
            stats.snapped += 1;
        } else {
            points[v as usize] = old;
            stats.snaps_skipped += 1;
        }
    }
    // Remaining cuts: new vertices after all background vertices, each side's in turn.
    let mut cut_id: [HashMap<(u32, u32), u32>; 2] = [HashMap::new(), HashMap::new()];
    for k in 0..2 {
        for &((u, v), t) in &cut_t[k] {
            if crossing(&f[k], (u, v)) {
                // An edge in the plane cut on both sides (where another surface crosses the plane,
                // as the channel's wall does, both functions have the same root there) gets one
                // point, so the plane's faces split alike on both sides.
                if let Some(&id) = cut_id[0].get(&(u, v)).filter(|_| k == 1) {
                    cut_id[1].insert((u, v), id);
                    continue;
                }
                // The positions are those the root was found on: neither end has moved.
                points.push(lerp(points[u as usize], points[v as usize], t));
                cut_id[k].insert((u, v), (points.len() - 1) as u32);
            }
        }
    }
    stats.cuts = points.len() - background.points.len();
    let mut out: Vec<[u32; 4]> = Vec::with_capacity(tets.len());
    for (t, &k) in tets.iter().zip(&tet_side) {
        let s = t.map(|i| f[k][i as usize]);
        let neg = s.iter().filter(|&&x| x < 0.0).count();
        let pos = s.iter().filter(|&&x| x > 0.0).count();
        if pos == 0 {
            if neg > 0 || {
                let p = t.map(|i| points[i as usize]);
                phis[k]([0, 1, 2].map(|d| (p[0][d] + p[1][d] + p[2][d] + p[3][d]) / 4.0)) < 0.0
            } {
                out.push(*t);
            }
            continue;
        }
        if neg == 0 {
            continue;
        }
        split(t, &s, &cut_id[k], &mut out);
    }
    // Drop unused vertices, keeping the order.
    let mut new_id = vec![u32::MAX; points.len()];
    let mut kept = Vec::new();
    for t in &out {
        for &v in t {
            new_id[v as usize] = 0;
        }
    }
    for (i, p) in points.iter().enumerate() {
        if new_id[i] == 0 {
            new_id[i] = kept.len() as u32;
            kept.push(*p);
        }
    }
    let tets = out.into_iter().map(|t| t.map(|v| new_id[v as usize])).collect();
    (LinearMesh { points: kept, tets }, stats)
}

/// Split the domain part of the tetrahedron `t` (values `s`, at least one negative and one
/// positive) by coning from its lowest-numbered vertex.
fn split(t: &[u32; 4], s: &[f64; 4], cut_id: &HashMap<(u32, u32), u32>, out: &mut Vec<[u32; 4]>) {
    const FACES: [[usize; 3]; 4] = [[1, 2, 3], [0, 2, 3], [0, 1, 3], [0, 1, 2]];
    let cut = |i: usize, j: usize| -> Option<u32> {
        let opposite = (s[i] < 0.0 && s[j] > 0.0) || (s[i] > 0.0 && s[j] < 0.0);
        opposite.then(|| cut_id[&(t[i].min(t[j]), t[i].max(t[j]))])
    };
    // Faces of the clipped polytope: the clipped tetrahedron faces, in cyclic order...
    let mut faces: Vec<Vec<u32>> = Vec::new();
    for f in FACES {
        let mut poly = Vec::new();
        for k in 0..3 {
            let (i, j) = (f[k], f[(k + 1) % 3]);
            if s[i] <= 0.0 {
                poly.push(t[i]);
            }
            if let Some(c) = cut(i, j) {
                poly.push(c);
            }
        }
        if poly.len() >= 3 {
            faces.push(poly);
        }
    }
    // ...and the cut surface: zeros and cut points. Two of its points are neighbours when they
    // lie on a common tetrahedron face.
    let mut surf: Vec<(u32, [bool; 4])> = Vec::new();
    for i in 0..4 {
        if s[i] == 0.0 {
            surf.push((t[i], [0, 1, 2, 3].map(|f| FACES[f].contains(&i))));
        }
        for j in i + 1..4 {
            if let Some(c) = cut(i, j) {
                surf.push((c, [0, 1, 2, 3].map(|f| FACES[f].contains(&i) && FACES[f].contains(&j))));
            }
        }
    }
    if surf.len() >= 3 {
        let mut ring = vec![surf.remove(0)];
        while !surf.is_empty() {
            let last = ring.last().unwrap().1;
            let k = surf.iter().position(|(_, m)| (0..4).any(|f| m[f] && last[f])).unwrap_or(0);
            ring.push(surf.remove(k));
        }
        faces.push(ring.into_iter().map(|(v, _)| v).collect());
    }
    let apex = faces.iter().flatten().copied().min().unwrap();
    for poly in faces.iter().filter(|p| !p.contains(&apex)) {
        // Fan from the face's lowest-numbered vertex.
        let k0 = (0..poly.len()).min_by_key(|&k| poly[k]).unwrap();
        let n = poly.len();
        for k in 1..n - 1 {
            out.push([apex, poly[k0], poly[(k0 + k) % n], poly[(k0 + k + 1) % n]]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::TetMesh;

    fn ball(alpha: f64) -> (LinearMesh, CarveStats) {
        let bg = crate::background::bisection::graded_box([-1.0; 3], [1.0; 3], [4, 4, 4], |_| 0.15, 20);
        carve(&bg, |p| (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt() - 0.7, &[], None, alpha)
    }

    #[test]
    fn carved_ball_is_conforming_with_its_boundary_on_the_sphere() {
        let (m, stats) = ball(0.25);
        assert!(stats.snapped > 0 && stats.cuts > 0, "{stats:?}");
        let q = TetMesh::from_linear(
            m.points.clone(),
            m.tets.clone(),
            |_| 1,
            |_, p, _| {
                let r = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
                p.map(|x| x * 0.7 / r)
            },
        )
        .unwrap();
        q.check_topology().unwrap();
        // Boundary vertices on the sphere, and the curved P2 volume close to the ball's.
        for f in &q.faces {
            for v in q.face_global_nodes(f) {
                let p = q.points[v as usize];
                let r = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
                assert!((r - 0.7).abs() < 1e-10, "boundary node at radius {r}");
            }
        }
        let exact = 4.0 / 3.0 * std::f64::consts::PI * 0.7f64.powi(3);
        assert!((q.volume() - exact).abs() / exact < 1e-4, "volume {} vs {exact}", q.volume());
        let quality = q.quality();
        assert!(quality.min_dihedral > 5.0, "min dihedral {}", quality.min_dihedral);
    }

    #[test]
    fn feature_plane_stays_flat() {
        // Half ball x <= 0: the plane x = 0 is a grid plane of the background.
        let axes: Vec<f64> = (0..=8).map(|i| -1.0 + 0.25 * i as f64).collect();
        let bg = crate::background::bisection::graded_grid([&axes, &axes, &axes], |_| 0.15, 20);
        let phi = |p: [f64; 3]| ((p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt() - 0.7).max(p[0]);
        let (m, _) = carve(&bg, phi, &[FeaturePlane { axis: 0, value: 0.0 }], None, 0.25);
        let q = TetMesh::from_linear(m.points.clone(), m.tets.clone(), |_| 1, |_, p, _| p).unwrap();
        q.check_topology().unwrap();
        let flat: f64 = q
            .faces
            .iter()
            .filter(|f| q.face_global_nodes(f)[..3].iter().all(|&v| q.points[v as usize][0].abs() < 1e-9))
            .count() as f64;
        assert!(flat > 0.0);
        // The disk face is exactly in the plane: every boundary vertex is on the sphere or at x = 0.
        for f in &q.faces {
            for &v in &q.face_global_nodes(f)[..3] {
                let p = q.points[v as usize];
                let r = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
                assert!(p[0] == 0.0 || (r - 0.7).abs() < 1e-10, "{p:?}");
            }
        }
    }

    /// A body (`x >= 0`, `r < 0.6`) with a rod of radius 0.3 standing out of its face `x = 0`
    /// along `-x`, in a channel of radius 0.9. Carved with the plane's rod side, every boundary
    /// face near the rod's root lies in the face or on the rod and the crease has vertices
    /// (without it the carving chamfers the crease with faces across the fluid); the plane's
    /// faces in the fluid, where the wall crosses the plane, are shared by both sides (an edge
    /// cut by both sides' functions once each left a crack along the wall, found through a 2 %
    /// drop of the flow rate in the narrow channel's free-swimming results).
    #[test]
    fn plane_side_resolves_the_crease_of_a_rod_on_a_plane() {
        let axes: Vec<f64> = (0..=8).map(|i| -1.0 + 0.25 * i as f64).collect();
        let bg = crate::background::bisection::graded_grid([&axes, &axes, &axes], |_| 0.12, 20);
        let r = |p: [f64; 3]| p[1].hypot(p[2]);
        let rod = |p: [f64; 3]| 0.3 - r(p);
        let wall = |p: [f64; 3]| r(p) - 0.9;
        let phi = |p: [f64; 3]| wall(p).max(-((-p[0]).max(r(p) - 0.6))).max(-(p[0].max(r(p) - 0.3)));
        let rod_side = |p: [f64; 3]| wall(p).max(rod(p));
        let plane = FeaturePlane { axis: 0, value: 0.0 };
        let carved = |side: Option<PlaneSide<'_>>| {
            let (m, _) = carve(&bg, phi, &[], side, 0.3);
            let q = TetMesh::from_linear(m.points.clone(), m.tets.clone(), |_| 1, |_, p, _| p).unwrap();
            q.check_topology().unwrap();
            let on_rod = |p: [f64; 3]| rod(p).abs() < 1e-9;
            let crease = m.points.iter().filter(|p| p[0] == 0.0 && on_rod(**p)).count();
            let faces: Vec<Vec<[f64; 3]>> = q
                .faces
                .iter()
                .map(|f| q.face_global_nodes(f)[..3].iter().map(|&v| q.points[v as usize]).collect())
                .collect();
            let centre_r = |c: &[[f64; 3]]| r([0, 1, 2].map(|k| c.iter().map(|p| p[k]).sum::<f64>() / 3.0));
            let in_plane = |c: &[[f64; 3]]| c.iter().all(|p| p[0] == 0.0);
            let off = faces
                .iter()
                .filter(|c| c.iter().all(|&p| r(p) < 0.45 && p[0] > -0.5))
                .filter(|c| !(in_plane(c) || c.iter().all(|&p| on_rod(p))))
                .count();
            let cracks = faces.iter().filter(|c| in_plane(c) && (0.7..0.9).contains(&centre_r(c))).count();
            (off, crease, cracks, q.volume())
        };
        let (off, crease, cracks, volume) = carved(Some(PlaneSide { plane, below: true, phi: &rod_side }));
        assert_eq!(off, 0, "faces neither on the plane nor on the rod");
        assert_eq!(cracks, 0, "boundary faces on the plane in the fluid");
        assert!(crease >= 12, "{crease} vertices on the crease");
        // The channel without the body and the rod (polygons of chords: within 1 %).
        let exact = std::f64::consts::PI * (0.81 * 2.0 - 0.36 - 0.09);
        assert!((volume / exact - 1.0).abs() < 1e-2, "volume {volume} vs {exact}");
        println!("with the side: {crease} crease vertices, volume {volume:.5} ({exact:.5})");
        let (off, crease, cracks, _) = carved(None);
        println!("without: {off} faces off the surfaces, {crease} crease vertices, {cracks} on the plane in the fluid");
        assert!(off > 0 && crease == 0, "the plain carving resolved the crease: {off} faces off, {crease} on it");
    }
}
