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
//! its (interior) edges follow as midpoints. Boundary vertices never move, so the geometry is
//! untouched.

use rayon::prelude::*;

use crate::mesh::{dihedral_range, jacobian_ratio, TetMesh};
use crate::p2::TET_EDGES;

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
    /// [`crate::flips::quality`]: 8 degrees on either bound of the 8..165 target, so that a move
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
        AngleMeasure::TargetBounds => crate::flips::MIN_DIHEDRAL * crate::flips::quality(v),
    }
}

/// The score `q(T)` of element `t`.
pub fn score(m: &TetMesh, t: usize, measure: AngleMeasure) -> f64 {
    score_of(&m.tet_points(t), m.curved[t], measure)
}

/// Whether `score_of(x, curved, measure) < target`, computing the curved Jacobian only when the
/// angles alone do not decide it.
fn scores_below(x: &[[f64; 3]; 10], curved: bool, measure: AngleMeasure, target: f64) -> bool {
    angle_score_of(x, measure) < target || (curved && 50.0 * jacobian_ratio(x) < target)
}

fn score_of(x: &[[f64; 3]; 10], curved: bool, measure: AngleMeasure) -> f64 {
    let q = angle_score_of(x, measure);
    if curved {
        q.min(50.0 * jacobian_ratio(x))
    } else {
        q
    }
}

/// Move interior vertices of elements scoring below `target` (degrees), `passes` times.
pub fn improve(m: &mut TetMesh, target: f64, passes: usize, measure: AngleMeasure) -> SmoothStats {
    let nv = m.n_vertices;
    let mut boundary = vec![false; nv];
    for f in &m.faces {
        for &v in &m.face_global_nodes(f)[..3] {
            boundary[v as usize] = true;
        }
    }
    let mut star: Vec<Vec<u32>> = vec![Vec::new(); nv];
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
        verts.retain(|&v| !boundary[v as usize]);
        // Vertices sharing no element do not see each other's moves: relocate each colour class
        // of a greedy colouring (in vertex order, so deterministic) in parallel.
        for class in colour_classes(m, &verts, &star) {
            let moves: Vec<(u32, [f64; 3])> = class
                .par_iter()
                .filter_map(|&v| best_position(m, v, &star[v as usize], measure).map(|p| (v, p)))
                .collect();
            for (v, p) in moves {
                place(m, v, p, &star[v as usize]);
                stats.moves += 1;
            }
        }
    }
    // Moves put the mid-nodes of a vertex's edges at their midpoints, which can straighten an
    // element whose interior mid-nodes `spread_curvature` had bent: keep the flags true.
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
    /// Per element: the slot of the vertex, and (mid-node slot, other end's slot) of its edges.
    slots: Vec<(usize, Vec<(usize, usize)>)>,
}

impl Patch {
    fn new(m: &TetMesh, v: u32, star: &[u32]) -> Self {
        let mut tets = Vec::with_capacity(star.len());
        let mut slots = Vec::with_capacity(star.len());
        for &t in star {
            let tet = m.tets[t as usize];
            let j = (0..4).find(|&j| tet[j] == v).expect("the vertex is in its star");
            let edges = TET_EDGES
                .iter()
                .enumerate()
                .filter_map(|(k, &(a, b))| match (a == j, b == j) {
                    (true, _) => Some((4 + k, b)),
                    (_, true) => Some((4 + k, a)),
                    _ => None,
                })
                .collect();
            tets.push((m.tet_points(t as usize), m.curved[t as usize]));
            slots.push((j, edges));
        }
        Patch { tets, slots }
    }

    /// Put the vertex at `p` (its edges' mid-nodes at the midpoints).
    fn set(&mut self, p: [f64; 3]) {
        for ((x, _), (j, edges)) in self.tets.iter_mut().zip(&self.slots) {
            x[*j] = p;
            for &(mid, other) in edges {
                let q = x[other];
                x[mid] = [0, 1, 2].map(|i| 0.5 * (p[i] + q[i]));
            }
        }
    }

    fn score(&self, measure: AngleMeasure) -> f64 {
        self.tets.iter().map(|(x, c)| score_of(x, *c, measure)).fold(f64::INFINITY, f64::min)
    }
}

/// Put vertex `v` at `p`, with the mid-nodes of its edges at the midpoints.
fn place(m: &mut TetMesh, v: u32, p: [f64; 3], star: &[u32]) {
    m.points[v as usize] = p;
    for &t in star {
        let t = m.tets[t as usize];
        for (k, &(a, b)) in TET_EDGES.iter().enumerate() {
            if t[a] == v || t[b] == v {
                let (pa, pb) = (m.points[t[a] as usize], m.points[t[b] as usize]);
                m.points[t[4 + k] as usize] = [0, 1, 2].map(|i| 0.5 * (pa[i] + pb[i]));
            }
        }
    }
}

/// Pattern search for a better position of `v`: `None` if it stays.
fn best_position(m: &TetMesh, v: u32, star: &[u32], measure: AngleMeasure) -> Option<[f64; 3]> {
    let start = m.points[v as usize];
    let mut patch = Patch::new(m, v, star);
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
    // A move may not trade a straight element's shape for a curved neighbour's Jacobian: no
    // element's angle score may drop below the smaller of its current one and 9 degrees.
    let floor: Vec<f64> = patch.tets.iter().map(|(x, _)| angle_score_of(x, measure).min(9.0)).collect();
    // Accepts `p` if every element keeps its floor and the star's score beats the best, which is
    // decided without the curved Jacobians (the expensive part) wherever an angle already fails.
    let mut try_at = |p: [f64; 3], best: &mut (f64, [f64; 3])| {
        patch.set(p);
        let mut s = f64::INFINITY;
        for ((x, _), &f) in patch.tets.iter().zip(&floor) {
            let a = angle_score_of(x, measure);
            if a < f {
                return false;
            }
            s = s.min(a);
        }
        for (x, _) in patch.tets.iter().filter(|(_, curved)| *curved) {
            if s <= best.0 {
                return false;
            }
            s = s.min(50.0 * jacobian_ratio(x));
        }
        if s > best.0 {
            *best = (s, p);
            true
        } else {
            false
        }
    };
    for f in [1.0, 0.5, 0.25] {
        let p = [0, 1, 2].map(|i| start[i] + f * (centroid[i] - start[i]));
        try_at(p, &mut best);
    }
    let mut step = 0.25 * mean;
    for _ in 0..12 {
        let here = best.1;
        let mut improved = false;
        for d in 0..3 {
            for sgn in [1.0, -1.0] {
                let mut p = here;
                p[d] += sgn * step;
                improved |= try_at(p, &mut best);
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
