//! Coarsening a linear tetrahedral mesh by collapsing short edges onto a neighbour.
//!
//! Newest-vertex bisection realises a size field `h(x)` as "every longest edge below `h`", in
//! discrete levels, and grades slowly (neighbours differ by few levels); the carving then cuts the
//! elements at the surfaces into smaller pieces. So the carved mesh is finer than `h` asks nearly
//! everywhere (docs/methods/meshing.md, "What a Delaunay fill would save"). A *half-edge collapse* removes
//! a vertex `a` by moving it onto a neighbour `b`: the tetrahedra around the edge `ab` vanish, and
//! every other tetrahedron of `a`'s star becomes the same tetrahedron with `b` in `a`'s place.
//! That re-triangulates `a`'s star by coning its boundary faces (those without `b`) from `b`, a
//! valid triangulation of the same region when every coned tetrahedron is positively oriented
//! (the same orientation as before: `b` sees every such face from inside; a face shared by `a`'s and `b`'s stars would give two
//! copies of one element, of opposite orientations, so the check refuses it). Where both ends may
//! move they merge at the midpoint instead (the stars of both coned from it: on the bisection
//! lattice a neighbour's own position lies in the planes of many of the star's faces, which would
//! make flat elements). The checks: every new tetrahedron has positive volume and dihedral angles
//! that score at least `min_quality` ([`crate::quality::flips::quality`]). Only interior vertices move
//! (`movable`), so the boundary, its vertices and its triangles stay exactly as they are.
//!
//! Edges are taken shortest first relative to `h` at their midpoint (ties by vertex index, so the
//! result does not depend on anything but the mesh), and a collapse is refused if a new edge would
//! be longer than `longest` times `h` at its midpoint.

use crate::background::bisection::LinearMesh;
use crate::quality::flips::quality;
use crate::vec3::{distance, midpoint};

/// When to collapse an edge, and what the result may be.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Collapse {
    /// Collapse edges shorter than this fraction of `h` at their midpoint.
    pub shorter_than: f64,
    /// Refuse a collapse that makes an edge longer than this fraction of `h` at its midpoint.
    pub longest: f64,
    /// Refuse a collapse that makes an element whose [`quality`] is below this (1: the 8-165
    /// degree targets).
    pub min_quality: f64,
    /// Passes over the edges (each pass collects the short edges anew).
    pub passes: usize,
}

/// What a coarsening did.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct CollapseStats {
    /// Vertices removed.
    pub collapsed: usize,
    /// Tetrahedra before and after.
    pub tets: (usize, usize),
}

/// Collapse the short edges of `mesh` (see the module docs); `movable[v]` says whether vertex `v`
/// may be removed. Vertices left without elements are dropped and the rest renumbered in order.
pub fn collapse_short_edges(mesh: &mut LinearMesh, movable: &[bool], sizes: &[f64], rule: Collapse) -> CollapseStats {
    let before = mesh.tets.len();
    let mut points = mesh.points.clone();
    let mut sizes = sizes.to_vec();
    let mut tets = mesh.tets.clone();
    let mut alive = vec![true; tets.len()];
    let mut star: Vec<Vec<u32>> = vec![Vec::new(); points.len()];
    for (t, v) in tets.iter().enumerate() {
        for &i in v {
            star[i as usize].push(t as u32);
        }
    }
    let mut removed = vec![false; points.len()];
    let mut collapsed = 0;
    for _ in 0..rule.passes {
        // The short edges with a movable end, shortest (relative to h) first.
        let mut edges: Vec<(f64, u32, u32)> = Vec::new();
        for (t, v) in tets.iter().enumerate() {
            if !alive[t] {
                continue;
            }
            for (i, j) in [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)] {
                let (a, b) = (v[i].min(v[j]), v[i].max(v[j]));
                if !(movable[a as usize] || movable[b as usize]) {
                    continue;
                }
                let (pa, pb) = (points[a as usize], points[b as usize]);
                let r = distance(pa, pb) / (0.5 * (sizes[a as usize] + sizes[b as usize]));
                if r < rule.shorter_than {
                    edges.push((r, a, b));
                }
            }
        }
        edges.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)).then(x.2.cmp(&y.2)));
        edges.dedup_by(|x, y| x.1 == y.1 && x.2 == y.2);
        let mut done = 0;
        for &(_, a, b) in &edges {
            if removed[a as usize] || removed[b as usize] {
                continue;
            }
            // Both movable: merged at the midpoint (a lattice neighbour's own position lies in the
            // planes of many of the star's faces); else onto the fixed end.
            let (from, onto, p) = match (movable[a as usize], movable[b as usize]) {
                (true, true) => (a, b, midpoint(points[a as usize], points[b as usize])),
                (true, false) => (a, b, points[b as usize]),
                _ => (b, a, points[a as usize]),
            };
            let h = if p == points[onto as usize] {
                sizes[onto as usize]
            } else {
                0.5 * (sizes[a as usize] + sizes[b as usize])
            };
            if try_collapse(&mut points, &mut tets, &mut alive, &mut star, &mut sizes, from, onto, (p, h), rule) {
                removed[from as usize] = true;
                done += 1;
            }
        }
        collapsed += done;
        if done == 0 {
            break;
        }
    }
    // Keep the surviving tetrahedra and the vertices they use, in order.
    let kept: Vec<[u32; 4]> = tets.iter().zip(&alive).filter(|(_, &a)| a).map(|(t, _)| *t).collect();
    let mut used = vec![u32::MAX; points.len()];
    for t in &kept {
        for &v in t {
            used[v as usize] = 0;
        }
    }
    let mut new_points = Vec::new();
    for (v, u) in used.iter_mut().enumerate() {
        if *u == 0 {
            *u = new_points.len() as u32;
            new_points.push(points[v]);
        }
    }
    mesh.tets = kept.iter().map(|t| t.map(|v| used[v as usize])).collect();
    mesh.points = new_points;
    CollapseStats { collapsed, tets: (before, mesh.tets.len()) }
}

/// Merge `a` into `b` at `p` (the midpoint, or `b`'s own position when only `a` may move) if
/// every new element is valid and good enough (module docs).
#[allow(clippy::too_many_arguments)]
fn try_collapse(
    points: &mut [[f64; 3]],
    tets: &mut [[u32; 4]],
    alive: &mut [bool],
    star: &mut [Vec<u32>],
    sizes: &mut [f64],
    a: u32,
    b: u32,
    (p, h): ([f64; 3], f64),
    rule: Collapse,
) -> bool {
    let mut around: Vec<u32> =
        star[a as usize].iter().chain(&star[b as usize]).copied().filter(|&t| alive[t as usize]).collect();
    around.sort_unstable();
    around.dedup();
    let (gone, kept): (Vec<u32>, Vec<u32>) =
        around.iter().partition(|&&t| tets[t as usize].contains(&a) && tets[t as usize].contains(&b));
    if gone.is_empty() {
        return false; // no longer an edge
    }
    let at = |i: u32| if i == a || i == b { p } else { points[i as usize] };
    for &t in &kept {
        let v = tets[t as usize];
        let x = v.map(at);
        // The linear meshes here need not be positively oriented: the element keeps its sign.
        let old = crate::mesh::tet_volume(v.map(|i| points[i as usize]));
        let positive = if old < 0.0 { [x[0], x[2], x[1], x[3]] } else { x };
        if crate::mesh::tet_volume(positive) <= 0.0 || quality(positive) < rule.min_quality {
            return false;
        }
        for &i in &v {
            if i != a && i != b {
                let q = points[i as usize];
                if distance(p, q) > rule.longest * 0.5 * (h + sizes[i as usize]) {
                    return false;
                }
            }
        }
    }
    for &t in &gone {
        alive[t as usize] = false;
    }
    for &t in &kept {
        for i in tets[t as usize].iter_mut() {
            if *i == a {
                *i = b;
            }
        }
    }
    points[b as usize] = p;
    sizes[b as usize] = h;
    star[b as usize] = kept;
    star[a as usize].clear();
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::background::bisection::graded_grid_stretched;

    /// The boundary vertices of a linear mesh (on a face of one tetrahedron).
    fn on_boundary(m: &LinearMesh) -> Vec<bool> {
        crate::refill::interior_vertices(m).into_iter().map(|interior| !interior).collect()
    }

    fn volume(m: &LinearMesh) -> f64 {
        m.tets.iter().map(|t| crate::mesh::tet_volume(t.map(|i| m.points[i as usize])).abs()).sum()
    }

    #[test]
    fn a_mesh_finer_than_its_size_loses_interior_vertices_and_keeps_its_boundary() {
        // A unit cube refined to h = 0.2, coarsened against h = 0.35.
        let planes: Vec<f64> = (0..=5).map(|k| k as f64 / 5.0).collect();
        let mut m = graded_grid_stretched([&planes[..], &planes[..], &planes[..]], |_| 0.2, |_| 1.0, 20);
        let boundary = on_boundary(&m);
        let surface: Vec<[f64; 3]> = m.points.iter().zip(&boundary).filter(|(_, &b)| b).map(|(p, _)| *p).collect();
        let v0 = volume(&m);
        let rule = Collapse { shorter_than: 0.8, longest: 1.2, min_quality: 1.0, passes: 3 };
        let sizes = vec![0.35; m.points.len()];
        let stats = collapse_short_edges(&mut m, &boundary.iter().map(|b| !b).collect::<Vec<_>>(), &sizes, rule);
        assert!(stats.collapsed > 0 && stats.tets.1 < stats.tets.0, "{stats:?}");
        // The same region, every element positive and within the targets, the boundary vertices
        // all still there and still on the boundary.
        assert!((volume(&m) - v0).abs() < 1e-12, "{} {v0}", volume(&m));
        for t in &m.tets {
            let p = t.map(|i| m.points[i as usize]);
            let p = if crate::mesh::tet_volume(p) < 0.0 { [p[0], p[2], p[1], p[3]] } else { p };
            assert!(crate::mesh::tet_volume(p) > 0.0 && quality(p) >= 1.0);
        }
        let after = on_boundary(&m);
        let kept: Vec<[f64; 3]> = m.points.iter().zip(&after).filter(|(_, &b)| b).map(|(p, _)| *p).collect();
        assert_eq!(kept, surface);
        // Conforming: every face of two elements at most.
        assert!(m.face_counts().values().all(|&n| n <= 2));
    }

    #[test]
    fn a_mesh_at_its_size_is_left_alone() {
        let planes: Vec<f64> = (0..=4).map(|k| k as f64 / 4.0).collect();
        let mut m = graded_grid_stretched([&planes[..], &planes[..], &planes[..]], |_| 0.5, |_| 1.0, 20);
        let before = m.clone();
        let rule = Collapse { shorter_than: 0.5, longest: 1.2, min_quality: 1.0, passes: 3 };
        let stats =
            collapse_short_edges(&mut m, &vec![true; before.points.len()], &vec![0.5; before.points.len()], rule);
        assert_eq!(stats.collapsed, 0);
        assert_eq!(m.tets, before.tets);
    }
}
