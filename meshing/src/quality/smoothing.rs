//! Local quality improvement of a P2 mesh by moving interior vertices.
//!
//! Carving leaves a few poor elements next to the surface: flat tetrahedra, and thin ones whose
//! curved face (the mid-edge nodes projected onto the surface) bulges through the opposite
//! vertex. Each element gets the score
//!
//! ```text
//! q(T) = min(theta_min, 180 - theta_max, 50 J_min)      (degrees; -inf if inverted)
//! ```
//!
//! with `theta` its dihedral angles and `J_min` the smallest ratio of the curved to the straight
//! Jacobian determinant. Every interior vertex (not on a boundary face) of an element scoring
//! below the target is moved, by a deterministic pattern search starting with the centroid of its
//! neighbours, to the position maximising the smallest score of its star; the mid-edge nodes of
//! its (interior) edges follow as midpoints. Boundary vertices never move there, so the geometry
//! is untouched; [`slide_on_surface`] moves them along a smooth part of the boundary instead, every
//! trial and the moved vertex's surface mid-nodes projected onto it, so the geometry stays exact.

use rayon::prelude::*;

use std::collections::HashSet;

use crate::mesh::{dihedral_range, jacobian_ratio, Marker, TetMesh};
use crate::p2::TET_EDGES;

/// Weight of the smallest curved Jacobian ratio in the score, `q = min(angles, 50 J_min)`: a
/// ratio of 0.2 counts as a 10-degree angle.
pub(crate) const JACOBIAN_WEIGHT: f64 = 50.0;

/// What the improvement did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SmoothStats {
    /// Vertex moves accepted.
    pub moves: usize,
    /// Elements below the target before and after.
    pub bad_before: usize,
    /// Elements below the target after.
    pub bad_after: usize,
}

/// How the straight part of the score weighs the smallest and the largest dihedral angle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AngleMeasure {
    /// `min(theta_min, 180 - theta_max)`: both ends alike.
    Symmetric,
    /// `min(theta_min, (180 - theta_max) 8 / 15)` = `8 q` with `q` the bound-relative
    /// [`crate::quality::flips::quality`]: 8 degrees on either bound of the 8..165 target, so that a move
    /// never trades a small angle for a large one beyond it.
    TargetBounds,
}

/// The straight part of the score (degrees), `-inf` if inverted.
pub fn angle_score(m: &TetMesh, t: usize, measure: AngleMeasure) -> f64 {
    let x = m.tet_points(t);
    angle_score_of(&x, measure)
}

fn angle_score_of(x: &[[f64; 3]; 10], measure: AngleMeasure) -> f64 {
    let v = [x[0], x[1], x[2], x[3]];
    match measure {
        AngleMeasure::Symmetric => dihedral_range(v).map_or(f64::NEG_INFINITY, |(lo, hi)| lo.min(180.0 - hi)),
        AngleMeasure::TargetBounds => crate::quality::flips::MIN_DIHEDRAL * crate::quality::flips::quality(v),
    }
}

/// The score `q(T)` of element `t`.
pub fn score(m: &TetMesh, t: usize, measure: AngleMeasure) -> f64 {
    score_of(&m.tet_points(t), m.curved[t], measure)
}

/// Whether `score_of(x, curved, measure) < target`, computing the curved Jacobian only when the
/// angles alone do not decide it.
fn scores_below(x: &[[f64; 3]; 10], curved: bool, measure: AngleMeasure, target: f64) -> bool {
    angle_score_of(x, measure) < target || (curved && JACOBIAN_WEIGHT * jacobian_ratio(x) < target)
}

fn score_of(x: &[[f64; 3]; 10], curved: bool, measure: AngleMeasure) -> f64 {
    let q = angle_score_of(x, measure);
    if curved {
        q.min(JACOBIAN_WEIGHT * jacobian_ratio(x))
    } else {
        q
    }
}

/// Move interior vertices of elements scoring below `target` (degrees), `passes` times.
pub fn improve(m: &mut TetMesh, target: f64, passes: usize, measure: AngleMeasure) -> SmoothStats {
    let mut boundary = vec![false; m.n_vertices];
    for f in &m.faces {
        for &v in &m.face_global_nodes(f)[..3] {
            boundary[v as usize] = true;
        }
    }
    relocate(
        m,
        target,
        passes,
        measure,
        |_, v| !boundary[v as usize],
        |m, v, star| best_position(m, v, star, measure),
        |m, v, p, star| place(m, v, p, star, |_, _| false, |q| q),
    )
}

/// The passes of [`improve`] and [`slide_on_surface`]: the vertices of the elements scoring below
/// `target` that `movable` admits go to the position `best` finds for them (`None`: they stay),
/// written by `put`. Vertices sharing no element do not see each other's moves: each colour class
/// of a greedy colouring (in vertex order, so deterministic) is relocated in parallel.
fn relocate(
    m: &mut TetMesh,
    target: f64,
    passes: usize,
    measure: AngleMeasure,
    movable: impl Fn(&TetMesh, u32) -> bool,
    best: impl Fn(&TetMesh, u32, &[u32]) -> Option<[f64; 3]> + Sync,
    put: impl Fn(&mut TetMesh, u32, [f64; 3], &[u32]),
) -> SmoothStats {
    let mut star: Vec<Vec<u32>> = vec![Vec::new(); m.n_vertices];
    for (i, t) in m.tets.iter().enumerate() {
        for &v in &t[..4] {
            star[v as usize].push(i as u32);
        }
    }
    let find_bad = |m: &TetMesh| -> Vec<usize> {
        (0..m.tets.len())
            .into_par_iter()
            .filter(|&t| scores_below(&m.tet_points(t), m.curved[t], measure, target))
            .collect()
    };
    let mut stats = SmoothStats::default();
    let mut bad = find_bad(m);
    stats.bad_before = bad.len();
    for pass in 0..passes {
        if pass > 0 {
            bad = find_bad(m);
        }
        if bad.is_empty() {
            break;
        }
        let mut verts: Vec<u32> = bad.iter().flat_map(|&t| m.tets[t][..4].to_vec()).collect();
        verts.sort_unstable();
        verts.dedup();
        verts.retain(|&v| movable(m, v));
        for class in colour_classes(m, &verts, &star) {
            let moves: Vec<(u32, [f64; 3])> =
                class.par_iter().filter_map(|&v| best(m, v, &star[v as usize]).map(|p| (v, p))).collect();
            for (v, p) in moves {
                put(m, v, p, &star[v as usize]);
                stats.moves += 1;
            }
        }
    }
    // Moves put the mid-nodes of a vertex's interior edges at their midpoints, which can
    // straighten an element whose interior mid-nodes `spread_curvature` had bent: keep the flags
    // true.
    m.update_curved();
    stats.bad_after = find_bad(m).len();
    stats
}

/// Greedy colouring of `verts` (sorted) such that two vertices of one element get different
/// colours; the classes in colour order.
fn colour_classes(m: &TetMesh, verts: &[u32], star: &[Vec<u32>]) -> Vec<Vec<u32>> {
    let mut colour: std::collections::HashMap<u32, usize> = std::collections::HashMap::with_capacity(verts.len());
    let mut classes: Vec<Vec<u32>> = Vec::new();
    let mut taken = Vec::new();
    for &v in verts {
        taken.clear();
        for &t in &star[v as usize] {
            for w in &m.tets[t as usize][..4] {
                if let Some(&c) = colour.get(w) {
                    taken.push(c);
                }
            }
        }
        let c = (0..).find(|c| !taken.contains(c)).unwrap();
        colour.insert(v, c);
        if c == classes.len() {
            classes.push(Vec::new());
        }
        classes[c].push(v);
    }
    classes
}

/// The star of a vertex copied out of the mesh, so that trial positions are scored without
/// writing to it.
struct Patch {
    /// Nodes of each element of the star, and its curved flag.
    tets: Vec<([[f64; 3]; 10], bool)>,
    /// Per element: the slot of the vertex, and its edges.
    slots: Vec<(usize, Vec<StarEdge>)>,
}

/// An edge of a star's vertex in one element: the mid-node's slot, the other end's slot, and
/// whether the edge lies on the surface the vertex slides on.
type StarEdge = (usize, usize, bool);

impl Patch {
    /// The star of `v`; `on_surface(a, b)` says which of its edges lie on the surface it slides
    /// on (none for an interior vertex).
    fn new(m: &TetMesh, v: u32, star: &[u32], on_surface: impl Fn(u32, u32) -> bool) -> Self {
        let mut tets = Vec::with_capacity(star.len());
        let mut slots = Vec::with_capacity(star.len());
        for &t in star {
            let tet = m.tets[t as usize];
            let j = (0..4).find(|&j| tet[j] == v).expect("the vertex is in its star");
            let edges = TET_EDGES
                .iter()
                .enumerate()
                .filter_map(|(k, &(a, b))| match (a == j, b == j) {
                    (true, _) => Some((4 + k, b, on_surface(v, tet[b]))),
                    (_, true) => Some((4 + k, a, on_surface(v, tet[a]))),
                    _ => None,
                })
                .collect();
            tets.push((m.tet_points(t as usize), m.curved[t as usize]));
            slots.push((j, edges));
        }
        Patch { tets, slots }
    }

    /// Put the vertex at `p`, its edges' mid-nodes at the midpoints, `project`ed onto the
    /// surface for the surface's edges.
    fn set(&mut self, p: [f64; 3], project: &impl Fn([f64; 3]) -> [f64; 3]) {
        for ((x, _), (j, edges)) in self.tets.iter_mut().zip(&self.slots) {
            x[*j] = p;
            for &(mid, other, on_surface) in edges {
                let q = x[other];
                let m = [0, 1, 2].map(|i| 0.5 * (p[i] + q[i]));
                x[mid] = if on_surface { project(m) } else { m };
            }
        }
    }

    fn score(&self, measure: AngleMeasure) -> f64 {
        self.tets.iter().map(|(x, c)| score_of(x, *c, measure)).fold(f64::INFINITY, f64::min)
    }

    /// Each element's floor for [`Patch::score_beating`]: a move may not trade a straight
    /// element's shape for a curved neighbour's Jacobian, so no element's angle score may drop
    /// below the smaller of its current one and 9 degrees.
    fn floor(&self, measure: AngleMeasure) -> Vec<f64> {
        self.tets.iter().map(|(x, _)| angle_score_of(x, measure).min(9.0)).collect()
    }

    /// The star's score at its current position if every element keeps its `floor` and the score
    /// beats `best`, decided without the curved Jacobians (the expensive part) wherever an angle
    /// already fails.
    fn score_beating(&self, floor: &[f64], measure: AngleMeasure, best: f64) -> Option<f64> {
        let mut s = f64::INFINITY;
        for ((x, _), &f) in self.tets.iter().zip(floor) {
            let a = angle_score_of(x, measure);
            if a < f {
                return None;
            }
            s = s.min(a);
        }
        for (x, _) in self.tets.iter().filter(|(_, curved)| *curved) {
            if s <= best {
                return None;
            }
            s = s.min(JACOBIAN_WEIGHT * jacobian_ratio(x));
        }
        (s > best).then_some(s)
    }
}

/// Put vertex `v` at `p`, with the mid-nodes of its edges at the midpoints, `project`ed for the
/// edges `on_surface`.
fn place(
    m: &mut TetMesh,
    v: u32,
    p: [f64; 3],
    star: &[u32],
    on_surface: impl Fn(u32, u32) -> bool,
    project: impl Fn([f64; 3]) -> [f64; 3],
) {
    m.points[v as usize] = p;
    for &t in star {
        let t = m.tets[t as usize];
        for (k, &(a, b)) in TET_EDGES.iter().enumerate() {
            if t[a] == v || t[b] == v {
                let (pa, pb) = (m.points[t[a] as usize], m.points[t[b] as usize]);
                let mid = [0, 1, 2].map(|i| 0.5 * (pa[i] + pb[i]));
                m.points[t[4 + k] as usize] = if on_surface(t[a], t[b]) { project(mid) } else { mid };
            }
        }
    }
}

/// Pattern search for a better position of `v`: `None` if it stays.
fn best_position(m: &TetMesh, v: u32, star: &[u32], measure: AngleMeasure) -> Option<[f64; 3]> {
    let start = m.points[v as usize];
    let mut patch = Patch::new(m, v, star, |_, _| false);
    let mut best = (patch.score(measure), start);
    let mut neighbours: Vec<u32> = star.iter().flat_map(|&t| m.tets[t as usize][..4].to_vec()).collect();
    neighbours.sort_unstable();
    neighbours.dedup();
    neighbours.retain(|&w| w != v);
    let centroid = {
        let mut c = [0.0; 3];
        for &w in &neighbours {
            for (ci, pi) in c.iter_mut().zip(m.points[w as usize]) {
                *ci += pi / neighbours.len() as f64;
            }
        }
        c
    };
    let mean = neighbours
        .iter()
        .map(|&w| {
            let q = m.points[w as usize];
            ((q[0] - start[0]).powi(2) + (q[1] - start[1]).powi(2) + (q[2] - start[2]).powi(2)).sqrt()
        })
        .sum::<f64>()
        / neighbours.len() as f64;
    let floor = patch.floor(measure);
    let mut try_at = |p: [f64; 3], best: &mut (f64, [f64; 3])| {
        patch.set(p, &|q| q);
        match patch.score_beating(&floor, measure, best.0) {
            Some(s) => {
                *best = (s, p);
                true
            }
            None => false,
        }
    };
    for f in [1.0, 0.5, 0.25] {
        let p = [0, 1, 2].map(|i| start[i] + f * (centroid[i] - start[i]));
        try_at(p, &mut best);
    }
    let axes = (0..3).flat_map(|d| [1.0, -1.0].map(|sgn| std::array::from_fn(|i| if i == d { sgn } else { 0.0 })));
    let directions: Vec<[f64; 3]> = axes.collect();
    pattern_search(&mut best, mean, &directions, Some, try_at);
    (best.1 != start).then_some(best.1)
}

/// The pattern search of both relocations: from the best point so far, a trial at `step` along
/// each of `directions` (`map`ped, onto a surface; `None` drops it), `try_at` deciding and
/// recording; the step grows by 1.2 after a round that improved and halves after one that did
/// not, from a quarter of `mean` (the vertex's mean edge length), 12 rounds at most or until
/// it falls below `1e-4 mean`.
fn pattern_search(
    best: &mut (f64, [f64; 3]),
    mean: f64,
    directions: &[[f64; 3]],
    map: impl Fn([f64; 3]) -> Option<[f64; 3]>,
    mut try_at: impl FnMut([f64; 3], &mut (f64, [f64; 3])) -> bool,
) {
    let mut step = 0.25 * mean;
    for _ in 0..12 {
        let here = best.1;
        let mut improved = false;
        for dir in directions {
            if let Some(p) = map([0, 1, 2].map(|i| here[i] + step * dir[i])) {
                improved |= try_at(p, best);
            }
        }
        if improved {
            step *= 1.2;
        } else {
            step *= 0.5;
        }
        if step < 1e-4 * mean {
            break;
        }
    }
}

/// A smooth part of the boundary on which vertices may slide ([`slide_on_surface`]): the
/// marker of its faces, the vertices that may move (a predicate on the position, checked at the
/// start and at every trial: away from the surface's edges and from where its projection changes
/// form), and the projection onto it.
pub struct SlidingSurface<'a> {
    pub marker: Marker,
    pub movable: &'a (dyn Fn([f64; 3]) -> bool + Sync),
    pub project: &'a (dyn Fn([f64; 3]) -> [f64; 3] + Sync),
}

/// Move the vertices of `surface` that belong to elements scoring below `target` (degrees) along
/// the surface, `passes` times: the same pattern search and acceptance as for the interior
/// vertices, in the surface's tangent plane (8 directions) with each trial projected onto it, the
/// mid-nodes of the vertex's surface edges projected too (the geometry stays exact; only where
/// its vertices sit on it changes). A vertex on a face of another marker (a crease) stays.
///
/// Why: where every vertex of a poor element lies on the boundary, or its free vertices are
/// pinned by their other elements, interior smoothing cannot reach it (the tail shell's flat
/// triangles on the filament, docs/methods/meshing.md).
pub fn slide_on_surface(
    m: &mut TetMesh,
    surface: &SlidingSurface,
    target: f64,
    passes: usize,
    measure: AngleMeasure,
) -> SmoothStats {
    let nv = m.n_vertices;
    // 0: interior, 1: on the surface only, 2: on another marker's face.
    let mut class = vec![0u8; nv];
    let mut surface_edges: HashSet<(u32, u32)> = HashSet::new();
    let mut normal = vec![[0.0; 3]; nv];
    for f in &m.faces {
        let g = m.face_global_nodes(f);
        let on = f.marker == surface.marker;
        for &v in &g[..3] {
            class[v as usize] = if on && class[v as usize] != 2 { 1 } else { 2 };
        }
        if on {
            for (a, b) in [(g[0], g[1]), (g[1], g[2]), (g[0], g[2])] {
                surface_edges.insert((a.min(b), a.max(b)));
            }
            // Area-weighted normal (its sign is irrelevant: only the tangent plane is used).
            let [a, b, c] = [g[0], g[1], g[2]].map(|v| m.points[v as usize]);
            let n = crate::vec3::cross([0, 1, 2].map(|i| b[i] - a[i]), [0, 1, 2].map(|i| c[i] - a[i]));
            for &v in &g[..3] {
                let w = &mut normal[v as usize];
                let sign = if w[0] * n[0] + w[1] * n[1] + w[2] * n[2] < 0.0 { -1.0 } else { 1.0 };
                for i in 0..3 {
                    w[i] += sign * n[i];
                }
            }
        }
    }
    let on_surface = |a: u32, b: u32| surface_edges.contains(&(a.min(b), a.max(b)));
    relocate(
        m,
        target,
        passes,
        measure,
        |m, v| class[v as usize] == 1 && (surface.movable)(m.points[v as usize]),
        |m, v, star| {
            let patch = Patch::new(m, v, star, on_surface);
            best_surface_position(m, v, patch, normal[v as usize], surface, measure)
        },
        |m, v, p, star| place(m, v, p, star, on_surface, surface.project),
    )
}

/// [`best_position`] on a surface: a pattern search in the tangent plane (normal `normal`, 8
/// directions), each trial projected onto the surface; `None` if the vertex stays.
fn best_surface_position(
    m: &TetMesh,
    v: u32,
    mut patch: Patch,
    normal: [f64; 3],
    surface: &SlidingSurface,
    measure: AngleMeasure,
) -> Option<[f64; 3]> {
    let start = m.points[v as usize];
    let length = |w: [f64; 3]| (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
    let (t1, t2) = crate::mesh::tangent_basis(normal.map(|x| x / length(normal)));
    let mut best = (patch.score(measure), start);
    let floor = patch.floor(measure);
    let (mut sum, mut count) = (0.0, 0usize);
    for (x, _) in &patch.tets {
        for q in &x[..4] {
            if *q != start {
                sum += length([0, 1, 2].map(|i| q[i] - start[i]));
                count += 1;
            }
        }
    }
    let mean = sum / count.max(1) as f64;
    let directions: Vec<[f64; 3]> = (0..8)
        .map(|k| {
            let (sin, cos) = (std::f64::consts::FRAC_PI_4 * k as f64).sin_cos();
            [0, 1, 2].map(|i| cos * t1[i] + sin * t2[i])
        })
        .collect();
    let onto = |q: [f64; 3]| Some((surface.project)(q)).filter(|&p| (surface.movable)(p));
    pattern_search(&mut best, mean, &directions, onto, |p, best| {
        patch.set(p, &surface.project);
        match patch.score_beating(&floor, measure, best.0) {
            Some(s) => {
                *best = (s, p);
                true
            }
            None => false,
        }
    });
    (best.1 != start).then_some(best.1)
}

/// Spread the boundary curvature into the interior: the displacement of every mid-edge node from
/// its edge midpoint (non-zero only at projected boundary mid-nodes) is relaxed by `iterations`
/// Jacobi sweeps of neighbour averaging on the interior mid-edge nodes of curved elements and
/// their neighbours `layers` deep, with the boundary nodes and all vertices held. A thin element under a strongly curved
/// face then bends with it instead of inverting (the linear-elastic analogy of high-order
/// meshing, in its simplest form). Returns the number of nodes moved.
pub fn spread_curvature(m: &mut TetMesh, layers: usize, iterations: usize) -> usize {
    let n = m.points.len();
    let mut on_boundary = vec![false; n];
    for f in &m.faces {
        for v in m.face_global_nodes(f) {
            on_boundary[v as usize] = true;
        }
    }
    // Straight positions: vertices as they are, mid-nodes at their edge midpoints.
    let mut straight = m.points.clone();
    for t in &m.tets {
        for (k, &(a, b)) in TET_EDGES.iter().enumerate() {
            let (pa, pb) = (m.points[t[a] as usize], m.points[t[b] as usize]);
            straight[t[4 + k] as usize] = [0, 1, 2].map(|i| 0.5 * (pa[i] + pb[i]));
        }
    }
    let disp: Vec<[f64; 3]> = (0..n).map(|i| [0, 1, 2].map(|d| m.points[i][d] - straight[i][d])).collect();
    // The region: curved elements grown by `layers` rings of node neighbours.
    let mut in_region: Vec<bool> = vec![false; m.tets.len()];
    let mut node_in = vec![false; n];
    for (t, &c) in m.curved.iter().enumerate() {
        if c {
            in_region[t] = true;
            for &v in &m.tets[t] {
                node_in[v as usize] = true;
            }
        }
    }
    for _ in 0..layers {
        for (t, tet) in m.tets.iter().enumerate() {
            if !in_region[t] && tet.iter().any(|&v| node_in[v as usize]) {
                in_region[t] = true;
            }
        }
        for (t, tet) in m.tets.iter().enumerate() {
            if in_region[t] {
                for &v in tet {
                    node_in[v as usize] = true;
                }
            }
        }
    }
    // Neighbour lists of the free nodes in the region (nodes sharing an element).
    // Only mid-edge nodes move: moving vertices as well can flatten the straight elements.
    let free: Vec<usize> = (m.n_vertices..n).filter(|&i| node_in[i] && !on_boundary[i]).collect();
    let mut index = vec![usize::MAX; n];
    for (k, &i) in free.iter().enumerate() {
        index[i] = k;
    }
    let mut nbrs: Vec<Vec<u32>> = vec![Vec::new(); free.len()];
    for (t, tet) in m.tets.iter().enumerate() {
        if !in_region[t] {
            continue;
        }
        for &v in tet {
            let k = index[v as usize];
            if k != usize::MAX {
                nbrs[k].extend(tet.iter().filter(|&&w| w != v));
            }
        }
    }
    for l in &mut nbrs {
        l.sort_unstable();
        l.dedup();
    }
    let mut d = disp;
    for _ in 0..iterations {
        let next: Vec<[f64; 3]> = free
            .iter()
            .enumerate()
            .map(|(k, _)| {
                let mut s = [0.0; 3];
                for &w in &nbrs[k] {
                    for i in 0..3 {
                        s[i] += d[w as usize][i];
                    }
                }
                s.map(|x| x / nbrs[k].len() as f64)
            })
            .collect();
        for (k, &i) in free.iter().enumerate() {
            d[i] = next[k];
        }
    }
    let mut moved = 0;
    for &i in &free {
        if d[i] != [0.0; 3] {
            moved += 1;
        }
        m.points[i] = [0, 1, 2].map(|c| straight[i][c] + d[i][c]);
    }
    m.update_curved();
    moved
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::markers;
    use crate::structured::spherical_shell;

    fn on_sphere(p: [f64; 3]) -> [f64; 3] {
        let n = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        p.map(|x| x / n)
    }

    fn worst(m: &TetMesh) -> f64 {
        (0..m.tets.len()).map(|t| score(m, t, AngleMeasure::TargetBounds)).fold(f64::INFINITY, f64::min)
    }

    /// Nodes of the faces marked `marker`, by their distance from the unit sphere.
    fn farthest_off_sphere(m: &TetMesh, marker: Marker) -> f64 {
        m.faces
            .iter()
            .filter(|f| f.marker == marker)
            .flat_map(|f| m.face_global_nodes(f))
            .map(|v| {
                let p = m.points[v as usize];
                ((p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt() - 1.0).abs()
            })
            .fold(0.0, f64::max)
    }

    /// One layer of elements between two spheres: every vertex is on the boundary, so a sphere
    /// vertex pushed along the sphere towards a neighbour leaves flat elements that only a slide
    /// on the sphere can repair.
    #[test]
    fn a_vertex_pushed_along_a_sphere_slides_back_and_stays_on_it() {
        let mut m = spherical_shell(1.0, 1.3, 6, 1).expect("shell mesh");
        let before = worst(&m);
        // A sphere vertex with a neighbour on the sphere: pushed 85 % of the way to it.
        let (v, w) = m
            .faces
            .iter()
            .filter(|f| f.marker == markers::BODY)
            .map(|f| m.face_global_nodes(f))
            .map(|g| (g[0], g[1]))
            .min()
            .expect("sphere faces");
        let (pv, pw) = (m.points[v as usize], m.points[w as usize]);
        let pushed = on_sphere([0, 1, 2].map(|i| pv[i] + 0.85 * (pw[i] - pv[i])));
        let body_edges: HashSet<(u32, u32)> = m
            .faces
            .iter()
            .filter(|f| f.marker == markers::BODY)
            .flat_map(|f| {
                let g = m.face_global_nodes(f);
                [(g[0], g[1]), (g[1], g[2]), (g[0], g[2])].map(|(a, b)| (a.min(b), a.max(b)))
            })
            .collect();
        m.points[v as usize] = pushed;
        for t in 0..m.tets.len() {
            let q = m.tets[t];
            for (k, &(a, b)) in TET_EDGES.iter().enumerate() {
                if q[a] == v || q[b] == v {
                    let (pa, pb) = (m.points[q[a] as usize], m.points[q[b] as usize]);
                    let mid = [0, 1, 2].map(|i| 0.5 * (pa[i] + pb[i]));
                    let key = (q[a].min(q[b]), q[a].max(q[b]));
                    m.points[q[4 + k] as usize] = if body_edges.contains(&key) { on_sphere(mid) } else { mid };
                }
            }
        }
        m.update_curved();
        let pushed_score = worst(&m);
        assert!(pushed_score < 0.5 * before, "the push made no poor element: {pushed_score} against {before}");
        // Interior smoothing has nothing to move here.
        let interior = improve(&mut m, 10.0, 4, AngleMeasure::TargetBounds);
        assert_eq!(interior.moves, 0);
        // A surface that may not move is left alone.
        let (stay, project) = (|_: [f64; 3]| false, on_sphere);
        let pinned = SlidingSurface { marker: markers::BODY, movable: &stay, project: &project };
        assert_eq!(slide_on_surface(&mut m, &pinned, 10.0, 4, AngleMeasure::TargetBounds).moves, 0);
        let free = |_: [f64; 3]| true;
        let surface = SlidingSurface { marker: markers::BODY, movable: &free, project: &project };
        let stats = slide_on_surface(&mut m, &surface, 10.0, 4, AngleMeasure::TargetBounds);
        let after = worst(&m);
        assert!(stats.moves > 0);
        assert!(after > 0.95 * before, "the slide left {after} against {before} before the push");
        assert!(farthest_off_sphere(&m, markers::BODY) < 1e-12, "a sphere node left the sphere");
        assert!(m.check_jacobians().is_ok() && m.check_topology().is_ok());
    }
}
