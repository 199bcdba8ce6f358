//! Refilling the interior of a conforming tetrahedral mesh at its own sizes by the Delaunay
//! kernel ([`refill_interior`]: the economy fill of the swimmer mesher's carved part).
//!
//! Inserting a point `p` into a tetrahedral mesh: the *cavity* is the face-connected set of
//! tetrahedra, grown from the one containing `p`, whose circumspheres contain `p`, never grown
//! across a boundary face; it is then shrunk until every face on its boundary sees `p` from
//! inside (`orient(f, p) > 0`), and re-triangulated as the cone from `p` over those faces. A
//! polyhedron all of whose faces see an interior point is star-shaped from it, so the cone is a
//! valid triangulation of the same region; boundary faces are only ever on the cavity's boundary,
//! so every boundary triangle stays exactly as it is. No boundary recovery is needed: the mesh is
//! conforming before and after (George and Borouchaki 1998, "the Delaunay kernel" in a mesh).
//!
//! [`refine`] inserts circumcentres of tetrahedra whose circumradius exceeds `ratio * h(c)`
//! (Delaunay refinement, Shewchuk 1998), rejecting a centre outside the region (the walk to it
//! meets a boundary face) or closer than `spacing * h` to a cavity vertex.
//!
//! Predicates are exact ([`robust`], Shewchuk's adaptive arithmetic).
//!
//! [`refill_interior`] strips the interior by edge collapse ([`crate::quality::coarsening`]), refines it
//! again with [`refine`] to the mesh's own local edge length as it was, and improves the shapes
//! by rounds of [`smooth_shapes`] and [`Kernel::shape_flips`]. Every boundary triangle stays as
//! it is. Measured (docs/methods/meshing.md, "The economy fill"): on the four standard meshes it refills
//! (C6, D4, D6, D6*) 22-29 % fewer elements for U* +0.08..+0.17 %; on B3, which it does not
//! refill by default, 32 % fewer for +0.26 %.

use std::collections::HashMap;

use robust::{insphere, orient3d, Coord3D};

use crate::background::bisection::LinearMesh;

const NONE: u32 = u32::MAX;

fn c(p: [f64; 3]) -> Coord3D<f64> {
    Coord3D { x: p[0], y: p[1], z: p[2] }
}

/// Positive for a positively oriented tetrahedron (`mesh::tet_volume > 0`), exactly.
fn orient(a: [f64; 3], b: [f64; 3], cc: [f64; 3], d: [f64; 3]) -> f64 {
    -orient3d(c(a), c(b), c(cc), c(d))
}

/// `e` strictly inside the circumsphere of the positively oriented `abcd`.
fn in_sphere(a: [f64; 3], b: [f64; 3], cc: [f64; 3], d: [f64; 3], e: [f64; 3]) -> bool {
    insphere(c(a), c(b), c(cc), c(d), c(e)) < 0.0
}

/// Circumcentre and circumradius of a tetrahedron (`None` when flat).
pub fn circumsphere(p: [[f64; 3]; 4]) -> Option<([f64; 3], f64)> {
    use crate::vec3::{cross, dot, sub};
    let (u, v, w) = (sub(p[1], p[0]), sub(p[2], p[0]), sub(p[3], p[0]));
    let det = 2.0 * dot(u, cross(v, w));
    if det.abs() < 1e-300 {
        return None;
    }
    let (cu, cv, cw) = (cross(v, w), cross(w, u), cross(u, v));
    let (a, b, d) = (dot(u, u), dot(v, v), dot(w, w));
    let r = [0, 1, 2].map(|k| (a * cu[k] + b * cv[k] + d * cw[k]) / det);
    let centre = [p[0][0] + r[0], p[0][1] + r[1], p[0][2] + r[2]];
    Some((centre, dot(r, r).sqrt()))
}

/// A tetrahedral mesh with face adjacency, positively oriented.
pub struct Kernel {
    /// Vertices.
    pub points: Vec<[f64; 3]>,
    tets: Vec<[u32; 4]>,
    /// `adj[t][i]`: the tetrahedron across the face opposite vertex `i`, or [`NONE`].
    adj: Vec<[u32; 4]>,
    alive: Vec<bool>,
    free: Vec<u32>,
    mark: Vec<u32>,
    stamp: u32,
    last: u32,
}

/// Why an insertion did not happen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Refused {
    /// The point lies outside the region (or the walk to it did not end).
    Outside,
    /// The point is too close to a vertex of its cavity.
    TooClose,
    /// The cavity shrank away from the tetrahedron containing the point.
    Degenerate,
}

impl Kernel {
    /// Build from a linear mesh (orientations made positive; flat tetrahedra are an error).
    pub fn new(mesh: &LinearMesh) -> Result<Self, String> {
        let mut tets = mesh.tets.clone();
        for t in &mut tets {
            let x = t.map(|v| mesh.points[v as usize]);
            let o = orient(x[0], x[1], x[2], x[3]);
            if o == 0.0 {
                return Err(format!("flat tetrahedron {t:?}"));
            }
            if o < 0.0 {
                t.swap(1, 2);
            }
        }
        let mut adj = vec![[NONE; 4]; tets.len()];
        let mut faces: HashMap<[u32; 3], (u32, usize)> = HashMap::with_capacity(2 * tets.len());
        for (t, v) in tets.iter().enumerate() {
            for i in 0..4 {
                let mut f = [v[(i + 1) % 4], v[(i + 2) % 4], v[(i + 3) % 4]];
                f.sort_unstable();
                if let Some((o, j)) = faces.remove(&f) {
                    adj[t][i] = o;
                    adj[o as usize][j] = t as u32;
                } else {
                    faces.insert(f, (t as u32, i));
                }
            }
        }
        let n = tets.len();
        Ok(Self {
            points: mesh.points.clone(),
            tets,
            adj,
            alive: vec![true; n],
            free: Vec::new(),
            mark: vec![0; n],
            stamp: 0,
            last: 0,
        })
    }

    /// The live tetrahedra.
    pub fn tets(&self) -> impl Iterator<Item = [u32; 4]> + '_ {
        self.tets.iter().zip(&self.alive).filter(|(_, &a)| a).map(|(t, _)| *t)
    }

    /// Number of live tetrahedra.
    pub fn len(&self) -> usize {
        self.alive.iter().filter(|&&a| a).count()
    }

    /// Whether the mesh has no tetrahedra.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn x(&self, t: u32) -> [[f64; 3]; 4] {
        self.tets[t as usize].map(|v| self.points[v as usize])
    }

    /// The tetrahedron containing `p`, by a visibility walk from `start`.
    fn locate(&self, p: [f64; 3], start: u32) -> Option<u32> {
        let mut t = start;
        let mut seed = 0x9e37_79b9u32;
        for _ in 0..100_000 {
            let x = self.x(t);
            let k0 = (seed % 4) as usize;
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            let mut next = None;
            for k in 0..4 {
                let i = (k0 + k) % 4;
                let mut y = x;
                y[i] = p;
                if orient(y[0], y[1], y[2], y[3]) < 0.0 {
                    next = Some(i);
                    break;
                }
            }
            match next {
                None => return Some(t),
                Some(i) => {
                    let n = self.adj[t as usize][i];
                    if n == NONE {
                        return None;
                    }
                    t = n;
                }
            }
        }
        None
    }

    /// Insert `p` (module docs); `min_distance`: refuse if a cavity vertex is closer.
    pub fn insert(&mut self, p: [f64; 3], start: u32, min_distance: f64) -> Result<u32, Refused> {
        let start = if self.alive[start as usize] { start } else { self.last };
        let seed = self.locate(p, start).ok_or(Refused::Outside)?;
        self.stamp += 1;
        let stamp = self.stamp;
        let mut cavity = vec![seed];
        self.mark[seed as usize] = stamp;
        let mut k = 0;
        while k < cavity.len() {
            let t = cavity[k];
            k += 1;
            for i in 0..4 {
                let n = self.adj[t as usize][i];
                if n == NONE || self.mark[n as usize] == stamp {
                    continue;
                }
                let x = self.x(n);
                if in_sphere(x[0], x[1], x[2], x[3], p) {
                    self.mark[n as usize] = stamp;
                    cavity.push(n);
                }
            }
        }
        // Shrink until every boundary face of the cavity sees p (marks: stamp = in the cavity).
        loop {
            let mut drop = None;
            'outer: for &t in &cavity {
                if self.mark[t as usize] != stamp {
                    continue;
                }
                let x = self.x(t);
                for i in 0..4 {
                    let n = self.adj[t as usize][i];
                    if n != NONE && self.mark[n as usize] == stamp {
                        continue;
                    }
                    let mut y = x;
                    y[i] = p;
                    if orient(y[0], y[1], y[2], y[3]) <= 0.0 {
                        drop = Some(t);
                        break 'outer;
                    }
                }
            }
            match drop {
                None => break,
                Some(t) if t == seed => {
                    self.clear(&cavity);
                    return Err(Refused::Degenerate);
                }
                Some(t) => self.mark[t as usize] = 0,
            }
        }
        cavity.retain(|&t| self.mark[t as usize] == stamp);
        let d2 = min_distance * min_distance;
        for &t in &cavity {
            for &v in &self.tets[t as usize] {
                let q = self.points[v as usize];
                if (q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2) + (q[2] - p[2]).powi(2) < d2 {
                    self.clear(&cavity);
                    return Err(Refused::TooClose);
                }
            }
        }
        // The cone from p over the cavity's boundary faces.
        let pv = self.points.len() as u32;
        self.points.push(p);
        let mut faces = Vec::new();
        for &t in &cavity {
            for i in 0..4 {
                let n = self.adj[t as usize][i];
                if n == NONE || self.mark[n as usize] != stamp {
                    faces.push((t, i, n));
                }
            }
        }
        // A pinched cavity (an edge on more than two of its faces) cannot be coned.
        let mut count: HashMap<(u32, u32), u8> = HashMap::with_capacity(3 * faces.len());
        for &(t, i, _) in &faces {
            let v = self.tets[t as usize];
            let f: Vec<u32> = (0..4).filter(|&q| q != i).map(|q| v[q]).collect();
            for (a, b) in [(f[0], f[1]), (f[1], f[2]), (f[0], f[2])] {
                *count.entry((a.min(b), a.max(b))).or_insert(0) += 1;
            }
        }
        if count.values().any(|&n| n != 2) {
            self.points.pop();
            self.clear(&cavity);
            return Err(Refused::Degenerate);
        }
        let mut edges: HashMap<(u32, u32), (u32, usize)> = HashMap::with_capacity(3 * faces.len());
        let mut made = Vec::with_capacity(faces.len());
        for &(t, i, n) in &faces {
            let mut v = self.tets[t as usize];
            v[i] = pv;
            let new = self.alloc(v);
            made.push(new);
            self.adj[new as usize] = [NONE; 4];
            self.adj[new as usize][i] = n;
            if n != NONE {
                let j = (0..4).find(|&j| self.adj[n as usize][j] == t).expect("adjacency is symmetric");
                self.adj[n as usize][j] = new;
            }
            for m in 0..4 {
                if m == i {
                    continue;
                }
                // The face opposite slot m holds p and the two vertices other than v[m], v[i].
                let others: Vec<u32> = (0..4).filter(|&q| q != m && q != i).map(|q| v[q]).collect();
                let key = (others[0].min(others[1]), others[0].max(others[1]));
                if let Some((o, om)) = edges.remove(&key) {
                    self.adj[new as usize][m] = o;
                    self.adj[o as usize][om] = new;
                } else {
                    edges.insert(key, (new, m));
                }
            }
        }
        debug_assert!(edges.is_empty(), "the cavity's boundary is closed");
        for &t in &cavity {
            self.alive[t as usize] = false;
            self.mark[t as usize] = 0;
            self.free.push(t);
        }
        self.last = made[0];
        Ok(pv)
    }

    fn clear(&mut self, cavity: &[u32]) {
        for &t in cavity {
            self.mark[t as usize] = 0;
        }
    }

    fn alloc(&mut self, v: [u32; 4]) -> u32 {
        // Slots of this insertion's cavity are freed only after the cone is built.
        if let Some(t) = self.free.pop() {
            self.tets[t as usize] = v;
            self.alive[t as usize] = true;
            t
        } else {
            self.tets.push(v);
            self.adj.push([NONE; 4]);
            self.alive.push(true);
            self.mark.push(0);
            (self.tets.len() - 1) as u32
        }
    }

    /// Replace the live tetrahedra `old` by `new` (the same polyhedron, positively oriented),
    /// re-linking the faces; returns the new slots.
    fn replace(&mut self, old: &[u32], new: &[[u32; 4]]) -> Vec<u32> {
        let key = |v: [u32; 4], i: usize| {
            let mut f = [v[(i + 1) % 4], v[(i + 2) % 4], v[(i + 3) % 4]];
            f.sort_unstable();
            f
        };
        let mut outside: HashMap<[u32; 3], (u32, u32)> = HashMap::new();
        for &t in old {
            for i in 0..4 {
                let n = self.adj[t as usize][i];
                if n == NONE || !old.contains(&n) {
                    outside.insert(key(self.tets[t as usize], i), (n, t));
                }
            }
        }
        for &t in old {
            self.alive[t as usize] = false;
        }
        let made: Vec<u32> = new.iter().map(|&v| self.alloc(v)).collect();
        let mut inner: HashMap<[u32; 3], (u32, usize)> = HashMap::new();
        for &t in &made {
            self.adj[t as usize] = [NONE; 4];
            for i in 0..4 {
                let f = key(self.tets[t as usize], i);
                if let Some(&(n, was)) = outside.get(&f) {
                    self.adj[t as usize][i] = n;
                    if n != NONE {
                        let j = (0..4).find(|&j| self.adj[n as usize][j] == was).expect("symmetric");
                        self.adj[n as usize][j] = t;
                    }
                } else if let Some((o, j)) = inner.remove(&f) {
                    self.adj[t as usize][i] = o;
                    self.adj[o as usize][j] = t;
                } else {
                    inner.insert(f, (t, i));
                }
            }
        }
        debug_assert!(inner.is_empty());
        for &t in old {
            self.free.push(t);
        }
        self.last = made[0];
        made
    }

    /// One flip of the interior face opposite slot `i` of `t`: 2-3 when the two tetrahedra's
    /// union is convex there, else 3-2 across a face edge of degree three; taken (`delaunay`)
    /// if the face is not locally Delaunay, or else if it raises the worst [`mean_ratio`] of
    /// the tetrahedra it replaces. Returns the new tetrahedra.
    fn flip_if(&mut self, t: u32, i: usize, delaunay: bool) -> Option<Vec<u32>> {
        let n = self.adj[t as usize][i];
        if n == NONE || !self.alive[t as usize] {
            return None;
        }
        let vt = self.tets[t as usize];
        let vn = self.tets[n as usize];
        let e = *vn.iter().find(|v| !vt.contains(v))?;
        let x = self.x(t);
        let pe = self.points[e as usize];
        if delaunay && !in_sphere(x[0], x[1], x[2], x[3], pe) {
            return None;
        }
        let mr = |v: [u32; 4]| mean_ratio(v.map(|q| self.points[q as usize]));
        let better = |old: &[[u32; 4]], new: &[[u32; 4]]| {
            delaunay || {
                let o = old.iter().map(|&v| mr(v)).fold(f64::INFINITY, f64::min);
                let w = new.iter().map(|&v| mr(v)).fold(f64::INFINITY, f64::min);
                w > o + 1e-6
            }
        };
        let face: Vec<usize> = (0..4).filter(|&k| k != i).collect();
        let positive = |v: [u32; 4]| {
            let y = v.map(|q| self.points[q as usize]);
            orient(y[0], y[1], y[2], y[3]) > 0.0
        };
        // `vt` with `e` in each of the given slots in turn.
        let with_e = |slots: &[usize]| -> Vec<[u32; 4]> {
            slots
                .iter()
                .map(|&k| {
                    let mut v = vt;
                    v[k] = e;
                    v
                })
                .collect()
        };
        let three = with_e(&face);
        if three.iter().all(|&v| positive(v)) && better(&[vt, vn], &three) {
            return Some(self.replace(&[t, n], &three));
        }
        // 3-2: for the face vertex at slot k, the edge of the other two has degree three if the
        // tetrahedron across t's face opposite k holds e.
        for &k in &face {
            let s = self.adj[t as usize][k];
            if s == NONE || s == n || !self.tets[s as usize].contains(&e) {
                continue;
            }
            // The ring around that edge is t, n, s: s must also neighbour n.
            if !self.adj[n as usize].contains(&s) {
                continue;
            }
            let others: Vec<usize> = face.iter().copied().filter(|&q| q != k).collect();
            let two = with_e(&others);
            if two.iter().all(|&v| positive(v)) && better(&[vt, vn, self.tets[s as usize]], &two) {
                return Some(self.replace(&[t, n, s], &two));
            }
        }
        None
    }

    /// Lawson flips until every interior face is locally Delaunay or no flip applies (at most
    /// `max` flips). Returns the flips made.
    pub fn delaunay_flips(&mut self, max: usize) -> usize {
        self.flips(max, true)
    }

    /// 2-3 and 3-2 flips that raise the worst [`mean_ratio`] of the tetrahedra they replace.
    pub fn shape_flips(&mut self, max: usize) -> usize {
        self.flips(max, false)
    }

    fn flips(&mut self, max: usize, delaunay: bool) -> usize {
        let mut queue: Vec<(u32, usize)> = (0..self.tets.len() as u32)
            .filter(|&t| self.alive[t as usize])
            .flat_map(|t| (0..4).map(move |i| (t, i)))
            .collect();
        queue.reverse();
        let mut flips = 0;
        while let Some((t, i)) = queue.pop() {
            if flips >= max {
                break;
            }
            if !self.alive[t as usize] {
                continue;
            }
            if let Some(made) = self.flip_if(t, i, delaunay) {
                flips += 1;
                for &m in &made {
                    for j in 0..4 {
                        queue.push((m, j));
                    }
                }
            }
        }
        flips
    }

    /// The mesh as a linear mesh (live tetrahedra in slot order).
    pub fn to_linear(&self) -> LinearMesh {
        LinearMesh { points: self.points.clone(), tets: self.tets().collect() }
    }
}

/// What [`refine`] did.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RefineStats {
    /// Points inserted.
    pub inserted: usize,
    /// Centres refused as outside, too close, degenerate.
    pub refused: (usize, usize, usize),
    /// Rounds run.
    pub rounds: usize,
}

/// Insert circumcentres of tetrahedra with circumradius above `ratio * h(centre)` (module
/// docs), largest `R / h` first, for at most `rounds` rounds.
pub fn refine(
    k: &mut Kernel,
    h: &dyn Fn([f64; 3]) -> f64,
    ratio: f64,
    radius_edge: f64,
    spacing: f64,
    rounds: usize,
) -> RefineStats {
    let shortest = |x: [[f64; 3]; 4]| {
        let mut m = f64::INFINITY;
        for (i, j) in [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)] {
            let l = ((x[i][0] - x[j][0]).powi(2) + (x[i][1] - x[j][1]).powi(2) + (x[i][2] - x[j][2]).powi(2)).sqrt();
            m = m.min(l);
        }
        m
    };
    // Largest first: R / h, or for a skinny element its R / l_min over radius_edge.
    let badness = |x: [[f64; 3]; 4], cen: [f64; 3], r: f64| (r / h(cen) / ratio).max(r / shortest(x) / radius_edge);
    let mut stats = RefineStats::default();
    let mut refused_at: std::collections::HashSet<[u32; 4]> = std::collections::HashSet::new();
    for _ in 0..rounds {
        stats.rounds += 1;
        let mut todo: Vec<(f64, u32)> = Vec::new();
        for t in 0..k.tets.len() {
            if !k.alive[t] || refused_at.contains(&k.tets[t]) {
                continue;
            }
            let x = k.x(t as u32);
            if let Some((cen, r)) = circumsphere(x) {
                let s = badness(x, cen, r);
                if s > 1.0 {
                    todo.push((s, t as u32));
                }
            }
        }
        if todo.is_empty() {
            break;
        }
        todo.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        let before = stats.inserted;
        for &(_, t) in &todo {
            if !k.alive[t as usize] {
                continue;
            }
            let x = k.x(t);
            let Some((cen, r)) = circumsphere(x) else { continue };
            if badness(x, cen, r) <= 1.0 {
                continue;
            }
            let hc = h(cen);
            // A centre outside the region (behind the boundary): the centroid instead, which the
            // tetrahedron itself contains.
            let centroid = [0, 1, 2].map(|d| 0.25 * (x[0][d] + x[1][d] + x[2][d] + x[3][d]));
            let tried = match k.insert(cen, t, spacing * hc) {
                Err(Refused::Outside) => k.insert(centroid, t, spacing * h(centroid)),
                other => other,
            };
            match tried {
                Ok(_) => stats.inserted += 1,
                Err(e) => {
                    refused_at.insert(k.tets[t as usize]);
                    match e {
                        Refused::Outside => stats.refused.0 += 1,
                        Refused::TooClose => stats.refused.1 += 1,
                        Refused::Degenerate => stats.refused.2 += 1,
                    }
                }
            }
        }
        if stats.inserted == before {
            break;
        }
    }
    stats
}

/// What [`refill_interior`] did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RefillStats {
    /// Tetrahedra before, after the strip, after the refinement, and at the end.
    pub tets: [usize; 4],
    /// The strip's collapses.
    pub collapsed: usize,
    /// The refinement.
    pub refine: RefineStats,
    /// Shape flips over the rounds.
    pub shape_flips: usize,
    /// Smoothing moves over the rounds.
    pub moves: usize,
}

/// Rounds of shape smoothing and flips after the refinement (B3's mean shape 0.584 -> 0.707
/// with four; docs/methods/meshing.md).
pub const SHAPE_ROUNDS: usize = 4;

/// Refill the interior of `mesh` (a conforming mesh whose boundary faces are the faces of one
/// element): strip its interior vertices by edge collapse (any length, each new element scoring
/// at least 1.5 of [`crate::quality::flips::quality`], 12 / 157.5 degrees), insert circumcentres where the
/// circumradius exceeds 1.2 `h` (`h` the mean length of the edges at the nearest vertex of the
/// mesh as it came, refused closer than 0.5 `h` to a cavity vertex, the centroid where the
/// centre lies outside), then [`SHAPE_ROUNDS`] rounds of one [`smooth_shapes`] sweep and
/// [`Kernel::shape_flips`]. The boundary's vertices and triangles stay as they are; the
/// interior's vertices are new. Deterministic (no parallelism, ties broken by index).
pub fn refill_interior(mesh: &mut LinearMesh) -> Result<RefillStats, String> {
    let before = mesh.tets.len();
    let movable = interior_vertices(mesh);
    let base = mesh.points.clone();
    let base_h = mean_edge_lengths(mesh);
    let rule =
        crate::quality::coarsening::Collapse { shorter_than: 100.0, longest: 100.0, min_quality: 1.5, passes: 10 };
    let collapsed = crate::quality::coarsening::collapse_short_edges(mesh, &movable, &base_h, rule);
    let stripped = mesh.tets.len();
    let nearest = NearestVertex::new(&base);
    let h = |p: [f64; 3]| base_h[nearest.find(p) as usize];
    let mut k = Kernel::new(mesh)?;
    let refine = refine(&mut k, &h, 1.2, 1e9, 0.5, 30);
    *mesh = k.to_linear();
    let refined = mesh.tets.len();
    let (mut moves, mut shape_flips) = (0, 0);
    for _ in 0..SHAPE_ROUNDS {
        let movable = interior_vertices(mesh);
        moves += smooth_shapes(mesh, &movable, 1);
        let mut k = Kernel::new(mesh)?;
        shape_flips += k.shape_flips(10_000_000);
        *mesh = k.to_linear();
    }
    Ok(RefillStats {
        tets: [before, stripped, refined, mesh.tets.len()],
        collapsed: collapsed.collapsed,
        refine,
        shape_flips,
        moves,
    })
}

/// Whether each vertex is off the boundary (in no face of exactly one element).
pub(crate) fn interior_vertices(m: &LinearMesh) -> Vec<bool> {
    let mut interior = vec![true; m.points.len()];
    for f in m.boundary_faces() {
        for v in f {
            interior[v as usize] = false;
        }
    }
    interior
}

/// The mean length of the edges at each vertex (1 for a vertex without edges).
fn mean_edge_lengths(m: &LinearMesh) -> Vec<f64> {
    let mut sum = vec![0.0; m.points.len()];
    let mut n = vec![0usize; m.points.len()];
    let mut seen = std::collections::HashSet::new();
    for t in &m.tets {
        for (i, j) in [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)] {
            let (a, b) = (t[i].min(t[j]), t[i].max(t[j]));
            if seen.insert((a, b)) {
                let l = distance(m.points[a as usize], m.points[b as usize]);
                for v in [a, b] {
                    sum[v as usize] += l;
                    n[v as usize] += 1;
                }
            }
        }
    }
    sum.iter().zip(&n).map(|(s, &k)| if k > 0 { s / k as f64 } else { 1.0 }).collect()
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// The nearest of a set of points (ties by the lower index, so the answer is unique), by a
/// k-d tree: split at the median along the widest axis, searched nearer side first, the far side
/// only where the splitting plane is nearer than the best so far.
struct NearestVertex<'a> {
    points: &'a [[f64; 3]],
    /// Point indices in tree order: each subrange's median is its node.
    order: Vec<u32>,
    /// Each node's splitting axis, by its position in `order`.
    axis: Vec<u8>,
}

impl<'a> NearestVertex<'a> {
    fn new(points: &'a [[f64; 3]]) -> Self {
        let mut order: Vec<u32> = (0..points.len() as u32).collect();
        let mut axis = vec![0u8; points.len()];
        Self::build(points, &mut order, &mut axis, 0, points.len());
        NearestVertex { points, order, axis }
    }

    /// Arrange `order[start..end]` as a subtree.
    fn build(points: &[[f64; 3]], order: &mut [u32], axis: &mut [u8], start: usize, end: usize) {
        if end - start <= 1 {
            return;
        }
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for &i in &order[start..end] {
            for c in 0..3 {
                lo[c] = lo[c].min(points[i as usize][c]);
                hi[c] = hi[c].max(points[i as usize][c]);
            }
        }
        let a = (0..3).max_by(|&x, &y| (hi[x] - lo[x]).total_cmp(&(hi[y] - lo[y])).then(y.cmp(&x))).expect("3 axes");
        let m = (end - start) / 2;
        order[start..end].select_nth_unstable_by(m, |&x, &y| {
            points[x as usize][a].total_cmp(&points[y as usize][a]).then(x.cmp(&y))
        });
        axis[start + m] = a as u8;
        Self::build(points, order, axis, start, start + m);
        Self::build(points, order, axis, start + m + 1, end);
    }

    fn find(&self, p: [f64; 3]) -> u32 {
        let mut best = (f64::INFINITY, u32::MAX);
        self.search(p, 0, self.order.len(), &mut best);
        best.1
    }

    fn search(&self, p: [f64; 3], start: usize, end: usize, best: &mut (f64, u32)) {
        if start >= end {
            return;
        }
        let m = start + (end - start) / 2;
        let i = self.order[m];
        let q = self.points[i as usize];
        let d = (0..3).map(|c| (q[c] - p[c]).powi(2)).sum::<f64>();
        if d < best.0 || (d == best.0 && i < best.1) {
            *best = (d, i);
        }
        let a = self.axis[m] as usize;
        let gap = p[a] - q[a];
        let (near, far) = if gap < 0.0 { ((start, m), (m + 1, end)) } else { ((m + 1, end), (start, m)) };
        self.search(p, near.0, near.1, best);
        // Points on the far side are at least |gap| away; equal distances matter for the ties.
        if gap * gap <= best.0 {
            self.search(p, far.0, far.1, best);
        }
    }
}

/// Mean-ratio shape `12 (3 V)^(2/3) / sum l^2` (1 for a regular tetrahedron, 0 when flat;
/// negative volumes give 0).
pub fn mean_ratio(x: [[f64; 3]; 4]) -> f64 {
    let v = crate::mesh::tet_volume(x);
    if v <= 0.0 {
        return 0.0;
    }
    let mut s = 0.0;
    for (i, j) in [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)] {
        s += (x[i][0] - x[j][0]).powi(2) + (x[i][1] - x[j][1]).powi(2) + (x[i][2] - x[j][2]).powi(2);
    }
    12.0 * (3.0 * v).powf(2.0 / 3.0) / s
}

/// Move each vertex `movable` admits to lower `sum 1 / mean_ratio` over its star (compass
/// search), `iterations` sweeps in vertex order (experiment). Returns the moves.
pub fn smooth_shapes(m: &mut LinearMesh, movable: &[bool], iterations: usize) -> usize {
    let n = m.points.len();
    let mut star: Vec<Vec<u32>> = vec![Vec::new(); n];
    for (t, v) in m.tets.iter().enumerate() {
        for &i in v {
            star[i as usize].push(t as u32);
        }
    }
    // Orient every tetrahedron positively once.
    for t in &mut m.tets {
        if crate::mesh::tet_volume(t.map(|v| m.points[v as usize])) < 0.0 {
            t.swap(1, 2);
        }
    }
    let cost = |pts: &[[f64; 3]], tets: &[[u32; 4]], s: &[u32]| {
        let mut c = 0.0;
        for &t in s {
            let q = mean_ratio(tets[t as usize].map(|v| pts[v as usize]));
            if q <= 1e-6 {
                return f64::INFINITY;
            }
            c += 1.0 / q;
        }
        c
    };
    let mut moves = 0;
    for _ in 0..iterations {
        for v in 0..n {
            if !movable[v] || star[v].is_empty() {
                continue;
            }
            // Step from the mean edge at the vertex.
            let mut l = 0.0;
            let mut k = 0.0;
            for &t in &star[v] {
                for &u in &m.tets[t as usize] {
                    if u as usize != v {
                        let (p, q) = (m.points[v], m.points[u as usize]);
                        l += ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt();
                        k += 1.0;
                    }
                }
            }
            let mut step = 0.1 * l / k;
            let start = m.points[v];
            let mut best = cost(&m.points, &m.tets, &star[v]);
            while step > 0.005 * l / k {
                let mut improved = false;
                for d in 0..3 {
                    for sgn in [1.0, -1.0] {
                        let old = m.points[v];
                        m.points[v][d] += sgn * step;
                        let c = cost(&m.points, &m.tets, &star[v]);
                        if c < best {
                            best = c;
                            improved = true;
                        } else {
                            m.points[v] = old;
                        }
                    }
                }
                if !improved {
                    step *= 0.5;
                }
            }
            if m.points[v] != start {
                moves += 1;
            }
        }
    }
    moves
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::background::bisection::graded_grid_stretched;
    use crate::mesh::tet_volume;

    fn volume(m: &LinearMesh) -> f64 {
        m.tets.iter().map(|t| tet_volume(t.map(|v| m.points[v as usize])).abs()).sum()
    }

    /// `out` is positively oriented, has the volume `v0` and the boundary triangles `b0` (by index).
    fn assert_same_region(out: &LinearMesh, v0: f64, b0: &[[u32; 3]]) {
        for t in &out.tets {
            assert!(tet_volume(t.map(|v| out.points[v as usize])) > 0.0);
        }
        assert!((volume(out) - v0).abs() < 1e-12 * v0);
        assert_eq!(out.boundary_faces(), b0, "boundary triangles unchanged");
    }

    /// The k-d tree's answer is the brute force's, ties by the lower index (a lattice has many
    /// equidistant points).
    #[test]
    fn the_nearest_vertex_is_the_brute_forces_with_ties_by_index() {
        let planes: Vec<f64> = (0..=6).map(|i| i as f64 * 0.25).collect();
        let m = graded_grid_stretched([&planes, &planes, &planes], |_| 1.0, |x| x, 0);
        let tree = NearestVertex::new(&m.points);
        for k in 0..500 {
            let t = k as f64;
            let q = [(t * 0.618).fract() * 1.6 - 0.05, (t * 0.414).fract() * 1.6 - 0.05, (t * 0.732).fract() * 1.6];
            let q = if k % 5 == 0 { [0.125, 0.375, 0.625] } else { q };
            let brute = (0..m.points.len() as u32)
                .min_by(|&a, &b| {
                    let d = |i: u32| (0..3).map(|c| (m.points[i as usize][c] - q[c]).powi(2)).sum::<f64>();
                    d(a).total_cmp(&d(b)).then(a.cmp(&b))
                })
                .unwrap();
            assert_eq!(tree.find(q), brute, "query {q:?}");
        }
    }

    /// The refill of a graded box: every boundary triangle and the volume kept, every element
    /// positive, fewer elements than the bisection's, and the same mesh twice.
    #[test]
    fn the_refill_keeps_the_boundary_and_the_volume_with_fewer_elements() {
        let planes: Vec<f64> = (0..=4).map(|i| i as f64 * 0.5).collect();
        let size = |p: [f64; 3]| 0.25 + 0.5 * (p[0] - 1.0).abs();
        let m = graded_grid_stretched([&planes, &planes, &planes], size, |_| 1.0, 12);
        let (v0, b0) = (volume(&m), m.boundary_faces());
        let mut out = m.clone();
        let stats = refill_interior(&mut out).unwrap();
        assert!(stats.collapsed > 0 && stats.refine.inserted > 0, "{stats:?}");
        assert!(out.tets.len() < m.tets.len(), "{stats:?}");
        assert_eq!(stats.tets, [m.tets.len(), stats.tets[1], stats.tets[2], out.tets.len()]);
        for t in &out.tets {
            assert!(tet_volume(t.map(|v| out.points[v as usize])) > 0.0);
        }
        assert!((volume(&out) - v0).abs() < 1e-10 * v0);
        // The refill renumbers the vertices: compare the triangles by their corners' coordinates.
        let corners = |m: &LinearMesh, faces: Vec<[u32; 3]>| {
            let mut c: Vec<[[u64; 3]; 3]> = faces
                .into_iter()
                .map(|f| {
                    let mut k = f.map(|v| m.points[v as usize].map(f64::to_bits));
                    k.sort_unstable();
                    k
                })
                .collect();
            c.sort_unstable();
            c
        };
        assert_eq!(corners(&out, out.boundary_faces()), corners(&m, b0), "boundary triangles unchanged");
        let mut again = m.clone();
        refill_interior(&mut again).unwrap();
        assert_eq!((again.points, again.tets), (out.points, out.tets));
    }

    #[test]
    fn insertion_keeps_the_volume_the_boundary_and_the_orientation() {
        let planes: Vec<f64> = (0..=4).map(|i| i as f64 * 0.5).collect();
        let m = graded_grid_stretched([&planes, &planes, &planes], |_| 1.0, |x| x, 0);
        let (v0, b0) = (volume(&m), m.boundary_faces());
        let mut k = Kernel::new(&m).unwrap();
        let stats = refine(&mut k, &|_| 0.2, 1.0, f64::INFINITY, 0.05, 20);
        assert!(stats.inserted > 50, "{stats:?}");
        let out = k.to_linear();
        assert!(out.tets.len() > m.tets.len());
        assert_same_region(&out, v0, &b0);
    }

    #[test]
    fn lawson_flips_keep_the_volume_and_the_boundary() {
        let planes: Vec<f64> = (0..=4).map(|i| i as f64 * 0.5).collect();
        let mut m = graded_grid_stretched([&planes, &planes, &planes], |_| 1.0, |x| x, 0);
        // Perturb the interior vertices so that the lattice's Delaunay property is lost.
        let b: Vec<bool> = {
            let f = m.boundary_faces();
            let mut on = vec![false; m.points.len()];
            for t in f {
                for v in t {
                    on[v as usize] = true;
                }
            }
            on
        };
        for (v, p) in m.points.iter_mut().enumerate() {
            if !b[v] {
                p[0] += 0.12 * ((v * 7 % 5) as f64 - 2.0) / 2.0;
                p[1] += 0.12 * ((v * 3 % 5) as f64 - 2.0) / 2.0;
            }
        }
        let (v0, b0) = (volume(&m), m.boundary_faces());
        let mut k = Kernel::new(&m).unwrap();
        let flips = k.delaunay_flips(100_000);
        assert!(flips > 0);
        let out = k.to_linear();
        assert_same_region(&out, v0, &b0);
        assert_eq!(k.delaunay_flips(100_000), 0, "a second pass finds nothing");
    }

    #[test]
    fn a_shape_flip_replaces_a_flat_bipyramid_by_three_better_tetrahedra() {
        // Two flat tetrahedra on an equilateral triangle, apexes 0.3 above and below (worst
        // mean ratio 0.53): the 2-3 flip around the apexes' edge gives three of 0.61.
        let (h, s3) = (0.3, 3f64.sqrt() / 2.0);
        let m = LinearMesh {
            points: vec![[1.0, 0.0, 0.0], [-0.5, s3, 0.0], [-0.5, -s3, 0.0], [0.0, 0.0, h], [0.0, 0.0, -h]],
            tets: vec![[0, 1, 2, 3], [0, 2, 1, 4]],
        };
        let (v0, b0) = (volume(&m), m.boundary_faces());
        let worst = |m: &LinearMesh| {
            m.tets.iter().map(|t| mean_ratio(t.map(|v| m.points[v as usize]))).fold(f64::INFINITY, f64::min)
        };
        let mut k = Kernel::new(&m).unwrap();
        assert_eq!(k.shape_flips(10), 1);
        let out = k.to_linear();
        assert_eq!(out.tets.len(), 3);
        assert!(worst(&out) > worst(&m) + 0.05, "{} -> {}", worst(&m), worst(&out));
        assert_same_region(&out, v0, &b0);
        assert_eq!(k.shape_flips(10), 0, "the 3-2 flip back would make it worse");
    }

    #[test]
    fn a_point_outside_the_region_is_refused() {
        let planes: Vec<f64> = vec![0.0, 1.0];
        let m = graded_grid_stretched([&planes, &planes, &planes], |_| 1.0, |x| x, 0);
        let mut k = Kernel::new(&m).unwrap();
        assert_eq!(k.insert([2.0, 0.5, 0.5], 0, 0.0), Err(Refused::Outside));
        assert!(k.insert([0.5, 0.4, 0.3], 0, 0.0).is_ok());
    }
}
