//! Topological improvement of the straight interior of a P2 mesh: 2-3 flips and edge removal.
//!
//! Vertex smoothing ([`crate::quality::smoothing`]) cannot repair every element: a tetrahedron whose
//! four vertices are well placed relative to their other neighbours but badly relative to each
//! other (a "cap" with one vertex near the opposite face, a "wedge" with two opposite edges
//! nearly crossing) keeps its large dihedral angle wherever any single vertex goes. Changing
//! which vertices are joined does repair it (Shewchuk 2002, "Two discrete optimization
//! algorithms for the topological improvement of tetrahedral meshes"):
//!
//! * **2-3 flip.** Two tetrahedra `abcd`, `abce` sharing the face `abc` become the three
//!   `abde`, `bcde`, `cade` around the new edge `de` (valid when `de` crosses `abc`).
//! * **Edge removal.** The `m` tetrahedra `a b r_i r_{i+1}` around an edge `ab` with the closed
//!   ring `r_0 .. r_{m-1}` become `2m - 4` tetrahedra `a t` and `b t` over a triangulation `t` of
//!   the ring polygon. Among the Catalan-many triangulations the one maximising the worst
//!   element is found by dynamic programming over the polygon's sub-chains,
//!
//!   ```text
//!   Q(i, j) = max_{i<k<j} min( Q(i, k), Q(k, j), q(r_i r_k r_j a), q(r_i r_k r_j b) ),
//!   Q(i, i+1) = +inf,
//!   ```
//!
//!   `O(m^3)` per edge. `m = 3` is the 3-2 flip.
//!
//! A move is made only if it raises the worst score `q = min(theta_min / 8, (180 - theta_max) / 15)`
//! ([`quality`]: 1 on the target bounds 8 and 165 degrees) of the tetrahedra it replaces, so no element gets worse
//! than the worst one it replaces and the passes terminate. Only straight tetrahedra take part
//! and only interior faces and edges are flipped: every boundary triangle, its marker and its
//! nodes, and every curved element stay exactly as they are (a boundary triangle may pass to a
//! new tetrahedron), and the new edges' mid-nodes are their midpoints. A move that would make a
//! tetrahedron with all six edges on the boundary is refused (see [`crate::carving::closed_elements`]).

use std::collections::BTreeMap;

use crate::mesh::{dihedral_range, tet_volume, TetMesh};
use crate::p2::{TET_EDGES, TET_FACES};

/// What the topological pass did.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct FlipStats {
    /// 2-3 flips made.
    pub flips_23: usize,
    /// Edge removals made (3-2 flips included).
    pub edge_removals: usize,
    /// Tetrahedra scoring below the target before.
    pub bad_before: usize,
    /// Tetrahedra scoring below the target after.
    pub bad_after: usize,
}

/// Largest ring considered for edge removal (Shewchuk finds little beyond 7; 8 occurs here).
const MAX_RING: usize = 8;
/// A move must raise the worst score by at least this much.
const GAIN: f64 = 1e-4;

/// The dihedral-angle bounds of the mesher's target (docs/methods/meshing.md).
pub const MIN_DIHEDRAL: f64 = 8.0;
/// See [`MIN_DIHEDRAL`].
pub const MAX_DIHEDRAL: f64 = 165.0;

/// `min(theta_min / 8, (180 - theta_max) / 15)`: the worse of the two angles relative to its
/// bound (1 on the bound), `-inf` unless positively oriented. Measured against the bounds, not in
/// degrees, so that a move never trades a 9-degree small angle for a 167-degree large one.
pub fn quality(p: [[f64; 3]; 4]) -> f64 {
    dihedral_range(p).map_or(f64::NEG_INFINITY, |(lo, hi)| bounds_score(lo, hi))
}

/// [`quality`] of a dihedral range `lo..hi` (degrees): at least 1 exactly when the range is
/// within the targets. Also scores a whole mesh by its smallest and largest angle.
pub fn bounds_score(lo: f64, hi: f64) -> f64 {
    (lo / MIN_DIHEDRAL).min((180.0 - hi) / (180.0 - MAX_DIHEDRAL))
}

/// A replacement of some tetrahedra by others (vertex ids, positively oriented).
struct Move {
    old: Vec<usize>,
    new: Vec<[u32; 4]>,
    score: f64,
    is_flip_23: bool,
}

struct Work<'a> {
    points: &'a [[f64; 3]],
    /// Vertex ids of each tetrahedron; `None` once replaced.
    tets: Vec<Option<[u32; 4]>>,
    /// May the tetrahedron take part (straight)?
    movable: Vec<bool>,
    /// Edges of boundary triangles (sorted vertex pairs).
    boundary_edges: std::collections::HashSet<(u32, u32)>,
    /// Tetrahedra around each vertex (live and dead; filtered on use).
    star: Vec<Vec<u32>>,
}

impl Work<'_> {
    fn q(&self, v: [u32; 4]) -> f64 {
        quality(v.map(|i| self.points[i as usize]))
    }

    fn live(&self, t: u32) -> Option<[u32; 4]> {
        self.tets[t as usize]
    }

    /// Live tetrahedra containing all of `vs`.
    fn around(&self, vs: &[u32]) -> Vec<u32> {
        let mut out: Vec<u32> = self.star[vs[0] as usize]
            .iter()
            .copied()
            .filter(|&t| self.live(t).is_some_and(|tv| vs.iter().all(|v| tv.contains(v))))
            .collect();
        out.sort_unstable();
        out.dedup();
        out
    }

    /// The 2-3 flip of face `f` of tetrahedron `t`, if it is possible.
    fn flip_23(&self, t: u32, face: [u32; 3]) -> Option<Move> {
        let pair = self.around(&face);
        if pair.len() != 2 || !pair.iter().all(|&s| self.movable[s as usize]) {
            return None;
        }
        let apex = |s: u32| self.live(s).unwrap().into_iter().find(|v| !face.contains(v)).unwrap();
        let other = if pair[0] == t { pair[1] } else { pair[0] };
        let (d, e) = (apex(t), apex(other));
        // If `de` is already an edge (the pair is two of the three tetrahedra around it), the
        // flip would duplicate the third.
        if !self.around(&[d, e]).is_empty() {
            return None;
        }
        // With abcd positive, replacing one face vertex by e gives the new tetrahedra with their
        // orientation; all three are positive exactly when de crosses abc (no re-orienting,
        // which would hide an invalid flip).
        let [mut a, mut b, c] = face;
        if tet_volume([a, b, c, d].map(|i| self.points[i as usize])) < 0.0 {
            std::mem::swap(&mut a, &mut b);
        }
        let new = vec![[a, b, e, d], [b, c, e, d], [c, a, e, d]];
        let score = new.iter().map(|&v| self.q(v)).fold(f64::INFINITY, f64::min);
        if new.iter().any(|&v| self.closed(v)) {
            return None;
        }
        Some(Move { old: pair.iter().map(|&s| s as usize).collect(), new, score, is_flip_23: true })
    }

    /// The best edge removal of edge `(a, b)`, if its ring is closed and small enough.
    fn remove_edge(&self, a: u32, b: u32) -> Option<Move> {
        let ring_tets = self.around(&[a, b]);
        let m = ring_tets.len();
        if !(3..=MAX_RING).contains(&m) || !ring_tets.iter().all(|&s| self.movable[s as usize]) {
            return None;
        }
        // Ring edges (c, d) oriented so that a b c d is positive; `next[c] = d`.
        let mut next: BTreeMap<u32, u32> = BTreeMap::new();
        for &s in &ring_tets {
            let v = self.live(s).unwrap();
            let cd: Vec<u32> = v.into_iter().filter(|&x| x != a && x != b).collect();
            let (c, d) = if tet_volume([a, b, cd[0], cd[1]].map(|i| self.points[i as usize])) > 0.0 {
                (cd[0], cd[1])
            } else {
                (cd[1], cd[0])
            };
            if next.insert(c, d).is_some() {
                return None;
            }
        }
        let start = *next.keys().next()?;
        let mut ring = vec![start];
        while ring.len() < m {
            let n = *next.get(ring.last().unwrap())?;
            if n == start {
                return None;
            }
            ring.push(n);
        }
        if next.get(ring.last().unwrap()) != Some(&start) {
            return None;
        }
        // A diagonal of the ring polygon that is already an edge elsewhere may not be created.
        let mut taken = vec![vec![false; m]; m];
        for i in 0..m {
            for j in i + 2..m {
                if !(i == 0 && j == m - 1) {
                    let t = !self.around(&[ring[i], ring[j]]).is_empty();
                    taken[i][j] = t;
                    taken[j][i] = t;
                }
            }
        }
        // Seen from b the ring runs counter-clockwise, so a triangle (r_i, r_k, r_j), i < k < j,
        // faces b: r_i r_k r_j b and r_i r_j r_k a are the positive orientations.
        let pair = |i: usize, k: usize, j: usize| {
            let (ri, rk, rj) = (ring[i], ring[k], ring[j]);
            ([ri, rk, rj, b], [ri, rj, rk, a])
        };
        let mut best = vec![vec![f64::INFINITY; m]; m];
        let mut split = vec![vec![usize::MAX; m]; m];
        for len in 2..m {
            for i in 0..m - len {
                let j = i + len;
                let (mut q, mut arg) = (f64::NEG_INFINITY, usize::MAX);
                for k in i + 1..j {
                    if taken[i][k] || taken[k][j] || taken[i][j] {
                        continue;
                    }
                    let (tb, ta) = pair(i, k, j);
                    let s = best[i][k].min(best[k][j]).min(self.q(tb)).min(self.q(ta));
                    if s > q {
                        (q, arg) = (s, k);
                    }
                }
                best[i][j] = q;
                split[i][j] = arg;
            }
        }
        let mut new = Vec::with_capacity(2 * m - 4);
        let mut todo = vec![(0, m - 1)];
        while let Some((i, j)) = todo.pop() {
            if j <= i + 1 {
                continue;
            }
            let k = split[i][j];
            if k == usize::MAX {
                return None;
            }
            let (tb, ta) = pair(i, k, j);
            if self.closed(tb) || self.closed(ta) {
                return None;
            }
            new.extend([tb, ta]);
            todo.extend([(i, k), (k, j)]);
        }
        Some(Move {
            old: ring_tets.iter().map(|&s| s as usize).collect(),
            new,
            score: best[0][m - 1],
            is_flip_23: false,
        })
    }

    /// Would `v` have all six edges on the boundary?
    fn closed(&self, v: [u32; 4]) -> bool {
        TET_EDGES.iter().all(|&(i, j)| self.boundary_edges.contains(&(v[i].min(v[j]), v[i].max(v[j]))))
    }

    fn apply(&mut self, mv: &Move) {
        for &t in &mv.old {
            self.tets[t] = None;
        }
        for &v in &mv.new {
            let id = self.tets.len() as u32;
            self.tets.push(Some(v));
            self.movable.push(true);
            for &x in &v {
                self.star[x as usize].push(id);
            }
        }
    }
}

/// Flip and remove edges among the straight tetrahedra of `m` while that raises the worst
/// [`quality`] of tetrahedra scoring below `target` (1 = on the angle bounds), for at most
/// `passes` passes.
pub fn improve_topology(m: &mut TetMesh, target: f64, passes: usize) -> FlipStats {
    let nv = m.n_vertices;
    m.update_curved();
    let mut boundary_edges = std::collections::HashSet::new();
    for f in &m.faces {
        let v = m.face_global_nodes(f);
        for (a, b) in [(v[0], v[1]), (v[1], v[2]), (v[0], v[2])] {
            boundary_edges.insert((a.min(b), a.max(b)));
        }
    }
    let mut w = Work {
        points: &m.points[..nv],
        tets: m.tets.iter().map(|t| Some([t[0], t[1], t[2], t[3]])).collect(),
        movable: m.curved.iter().map(|&c| !c).collect(),
        boundary_edges,
        star: vec![Vec::new(); nv],
    };
    for (i, t) in m.tets.iter().enumerate() {
        for &v in &t[..4] {
            w.star[v as usize].push(i as u32);
        }
    }
    let bad = |w: &Work| -> Vec<usize> {
        (0..w.tets.len()).filter(|&t| w.tets[t].is_some_and(|v| w.q(v) < target)).collect()
    };
    let mut stats = FlipStats { bad_before: bad(&w).len(), ..Default::default() };
    for _ in 0..passes {
        let mut changed = false;
        for t in bad(&w) {
            let Some(v) = w.tets[t] else { continue };
            if !w.movable[t] {
                continue;
            }
            let old = w.q(v);
            let faces = [[v[0], v[1], v[2]], [v[0], v[1], v[3]], [v[1], v[2], v[3]], [v[0], v[2], v[3]]];
            let moves = faces
                .iter()
                .filter_map(|&f| w.flip_23(t as u32, f))
                .chain(TET_EDGES.iter().filter_map(|&(i, j)| w.remove_edge(v[i], v[j])));
            let mut best: Option<Move> = None;
            for mv in moves {
                let worst_old = mv.old.iter().map(|&s| w.q(w.tets[s].unwrap())).fold(old, f64::min);
                if mv.score > worst_old + GAIN && best.as_ref().is_none_or(|b| mv.score > b.score) {
                    best = Some(mv);
                }
            }
            if let Some(mv) = best {
                if mv.is_flip_23 {
                    stats.flips_23 += 1;
                } else {
                    stats.edge_removals += 1;
                }
                w.apply(&mv);
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    stats.bad_after = bad(&w).len();
    if stats.flips_23 + stats.edge_removals > 0 {
        rebuild(m, &w.tets);
    }
    stats
}

/// Write the tetrahedra of the work list back into `m`: unchanged ones keep their nodes, new
/// ones get their mid-nodes (existing edges' nodes where the edge existed, midpoints of new
/// edges otherwise); unused mid-nodes are dropped and the boundary faces renumbered.
fn rebuild(m: &mut TetMesh, work: &[Option<[u32; 4]>]) {
    let n_old = m.tets.len();
    // A new tetrahedron lies in the cavity of the ones it replaced, and no move creates an edge
    // that exists outside it: its existing edges are all edges of replaced tetrahedra.
    let mut edge_node: BTreeMap<(u32, u32), u32> = BTreeMap::new();
    for t in (0..n_old).filter(|&i| work[i].is_none()).map(|i| &m.tets[i]) {
        for (k, &(a, b)) in TET_EDGES.iter().enumerate() {
            edge_node.insert((t[a].min(t[b]), t[a].max(t[b])), t[4 + k]);
        }
    }
    let mut points = m.points.clone();
    let mut tets: Vec<[u32; 10]> = Vec::with_capacity(work.len());
    let mut curved = Vec::with_capacity(work.len());
    let mut new_index = vec![u32::MAX; n_old];
    for (i, v) in work.iter().enumerate() {
        let Some(v) = v else { continue };
        if i < n_old {
            new_index[i] = tets.len() as u32;
            tets.push(m.tets[i]);
            curved.push(m.curved[i]);
            continue;
        }
        let mut q = [0u32; 10];
        q[..4].copy_from_slice(v);
        for (k, &(a, b)) in TET_EDGES.iter().enumerate() {
            let key = (v[a].min(v[b]), v[a].max(v[b]));
            q[4 + k] = *edge_node.entry(key).or_insert_with(|| {
                let (pa, pb) = (points[key.0 as usize], points[key.1 as usize]);
                points.push([0, 1, 2].map(|c| 0.5 * (pa[c] + pb[c])));
                (points.len() - 1) as u32
            });
        }
        tets.push(q);
        curved.push(false);
    }
    // A boundary triangle of a replaced tetrahedron now belongs to one of the new ones.
    let key = |t: &[u32; 10], local: usize| {
        let mut k = TET_FACES[local].map(|i| t[i]);
        k.sort_unstable();
        k
    };
    let mut new_faces: BTreeMap<[u32; 3], (u32, u8)> = BTreeMap::new();
    let first_new = new_index.iter().filter(|&&i| i != u32::MAX).count();
    for (i, t) in tets.iter().enumerate().skip(first_new) {
        for local in 0..4 {
            new_faces.insert(key(t, local), (i as u32, local as u8));
        }
    }
    for f in &mut m.faces {
        let old = new_index[f.tet as usize];
        if old != u32::MAX {
            f.tet = old;
        } else {
            let k = key(&m.tets[f.tet as usize], f.local as usize);
            (f.tet, f.local) = new_faces[&k];
        }
    }
    m.faces.sort_unstable_by_key(|f| (f.tet, f.local));
    // Compact the mid-nodes in their old order, new ones last.
    let nv = m.n_vertices;
    let mut used = vec![false; points.len()];
    for t in &tets {
        for &n in t {
            used[n as usize] = true;
        }
    }
    let mut renumber = vec![u32::MAX; points.len()];
    let mut kept = Vec::with_capacity(points.len());
    for (i, p) in points.into_iter().enumerate() {
        if i < nv || used[i] {
            renumber[i] = kept.len() as u32;
            kept.push(p);
        }
    }
    for t in &mut tets {
        for n in t.iter_mut() {
            *n = renumber[*n as usize];
        }
    }
    m.points = kept;
    m.tets = tets;
    m.curved = curved;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::markers;

    fn mesh_of(points: Vec<[f64; 3]>, tets: Vec<[u32; 4]>) -> TetMesh {
        TetMesh::from_linear(points, tets, |_| markers::WALL, |_, p, _| p).unwrap()
    }

    /// A ball of tetrahedra around an interior edge `ab` (vertical, length 1.4) through a planar
    /// regular ring of `m` vertices (radius 1), closed off by two apexes so that the ring's
    /// tetrahedra have no boundary face. `off` moves the edge from the centre (0) towards the
    /// middle of the ring edge `r_0 r_1` (1 = on it): the tetrahedron `a b r_0 r_1` flattens.
    fn ring(m: usize, off: f64) -> TetMesh {
        let phi = std::f64::consts::PI / m as f64;
        let (x, y) = (off * phi.cos() * phi.cos(), off * phi.cos() * phi.sin());
        let mut points = vec![[x, y, -0.7], [x, y, 0.7]];
        for i in 0..m {
            let phi = 2.0 * std::f64::consts::PI * i as f64 / m as f64;
            points.push([phi.cos(), phi.sin(), 0.0]);
        }
        // The apexes right below and above the edge, so that the shells are valid at any `off`.
        points.push([x, y, -2.0]);
        points.push([x, y, 2.0]);
        let (lo, hi) = (m as u32 + 2, m as u32 + 3);
        let mut tets = Vec::new();
        for i in 0..m as u32 {
            let (c, d) = (2 + i, 2 + (i + 1) % m as u32);
            tets.push([0, 1, c, d]);
            tets.push([0, lo, c, d]);
            tets.push([1, hi, c, d]);
        }
        mesh_of(points, tets)
    }

    fn volume(m: &TetMesh) -> f64 {
        (0..m.tets.len())
            .map(|t| {
                let x = m.tet_points(t);
                tet_volume([x[0], x[1], x[2], x[3]])
            })
            .sum()
    }

    #[test]
    fn edge_removal_raises_the_worst_element_and_keeps_the_boundary_and_volume() {
        for m in [3, 4, 5] {
            let mut mesh = ring(m, 0.95);
            let (faces, vol) = (mesh.faces.len(), volume(&mesh));
            // The ball is a valid mesh: the double pyramid over the ring polygon, height 2 + 2.
            let area = 0.5 * m as f64 * (2.0 * std::f64::consts::PI / m as f64).sin();
            assert!((vol - area * 4.0 / 3.0).abs() < 1e-12, "ring {m}: test mesh overlaps");
            // Worst score among the tetrahedra without an apex (before: the ring around ab) and
            // over all.
            let apexes = [m as u32 + 2, m as u32 + 3];
            let worst = |mesh: &TetMesh, inner: bool| {
                (0..mesh.tets.len())
                    .filter(|&t| !inner || !mesh.tets[t][..4].iter().any(|v| apexes.contains(v)))
                    .map(|t| {
                        let x = mesh.tet_points(t);
                        quality([x[0], x[1], x[2], x[3]])
                    })
                    .fold(f64::INFINITY, f64::min)
            };
            let (inner, all) = (worst(&mesh, true), worst(&mesh, false));
            let triangles = |mesh: &TetMesh| {
                let mut t: Vec<[u32; 4]> = mesh
                    .faces
                    .iter()
                    .map(|f| {
                        let n = mesh.face_global_nodes(f);
                        let mut v = [n[0], n[1], n[2]];
                        v.sort_unstable();
                        [v[0], v[1], v[2], f.marker as u32]
                    })
                    .collect();
                t.sort_unstable();
                t
            };
            let boundary = triangles(&mesh);
            let stats = improve_topology(&mut mesh, 20.0, 4);
            assert!(stats.edge_removals + stats.flips_23 > 0, "ring {m}: nothing done");
            println!("ring {m}: {inner} -> {}", worst(&mesh, true));
            assert!(worst(&mesh, true) > inner + 1.0, "ring {m}: {inner} -> {}", worst(&mesh, true));
            assert!(worst(&mesh, false) >= all, "ring {m}: worst {all} -> {}", worst(&mesh, false));
            mesh.check_topology().unwrap();
            assert_eq!(mesh.faces.len(), faces, "ring {m}: boundary changed");
            assert_eq!(triangles(&mesh), boundary, "ring {m}: boundary triangles changed");
            assert!((volume(&mesh) - vol).abs() < 1e-12 * vol, "ring {m}: volume changed");
            assert!(mesh.tets.iter().all(|t| t.iter().all(|&n| (n as usize) < mesh.points.len())));
            // Every mid-node is its edge's midpoint and used.
            let mut used = vec![false; mesh.points.len()];
            for t in &mesh.tets {
                for (k, &(a, b)) in TET_EDGES.iter().enumerate() {
                    let (pa, pb, pm) =
                        (mesh.points[t[a] as usize], mesh.points[t[b] as usize], mesh.points[t[4 + k] as usize]);
                    assert!((0..3).all(|c| (0.5 * (pa[c] + pb[c]) - pm[c]).abs() < 1e-14));
                }
                for &n in t {
                    used[n as usize] = true;
                }
            }
            assert!(used.iter().all(|&u| u), "ring {m}: unused node left");
        }
    }

    #[test]
    fn a_well_shaped_mesh_is_left_alone() {
        let mut mesh = ring(4, 0.0);
        let before = mesh.clone();
        let stats = improve_topology(&mut mesh, 1.0, 4);
        assert_eq!(stats.flips_23 + stats.edge_removals, 0);
        assert_eq!(mesh, before);
    }

    #[test]
    fn two_three_flip_replaces_a_flat_pair() {
        // Two tetrahedra on a wide, nearly flat shared face: the pair abcd + abce is much worse
        // than the three around de. Closed off by a shell so neither has a boundary face.
        let points = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, 0.9, 0.0], [0.5, 0.3, 0.15], [0.5, 0.3, -0.15]];
        let pair = vec![[0, 1, 2, 3], [0, 2, 1, 4]];
        let mut w = Work {
            points: &points,
            tets: pair.iter().map(|&t| Some(t)).collect(),
            movable: vec![true, true],
            boundary_edges: Default::default(),
            star: vec![vec![0, 1]; 5],
        };
        let mv = w.flip_23(0, [0, 1, 2]).expect("the shared face flips");
        let old = pair.iter().map(|&t| w.q(t)).fold(f64::INFINITY, f64::min);
        assert_eq!(mv.new.len(), 3);
        assert!(mv.score > old, "{} vs {old}", mv.score);
        let vol = |ts: &[[u32; 4]]| ts.iter().map(|&t| tet_volume(t.map(|i| points[i as usize]))).sum::<f64>();
        assert!((vol(&mv.new) - vol(&pair)).abs() < 1e-14);
        assert!(mv.new.iter().all(|&t| tet_volume(t.map(|i| points[i as usize])) > 0.0));
        w.apply(&mv);
        assert_eq!(w.tets.iter().flatten().count(), 3);
    }
}
