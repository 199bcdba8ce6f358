//! Quadratic tetrahedral meshes with marked boundary faces.
//!
//! A [`TetMesh`] stores 10-node tetrahedra in VTK order ([`crate::p2`]). The mesh vertices come
//! first (`0..n_vertices`), the mid-edge nodes after them, so the P1 pressure of a Taylor–Hood
//! discretisation lives on the nodes `0..n_vertices`. Boundary faces refer to their tetrahedron and
//! local face and carry a [`Marker`].
//!
//! [`TetMesh::from_linear`] builds the quadratic mesh from a conforming linear one: it adds the
//! mid-edge nodes, finds the boundary faces (faces of exactly one tetrahedron), marks them with a
//! caller's rule, and moves the mid-edge nodes of boundary edges onto the exact curved surface.

use std::collections::HashMap;

use crate::p2::{self, det3, face_nodes, TET_EDGES, TET_FACES};
use crate::quadrature::{tet_gm, tri_gm};
use crate::vec3::{cross, dot, norm, sub};

/// Boundary marker. The swimmer problems use the named constants of [`markers`].
pub type Marker = u8;

/// The boundary markers of helisim's domains.
pub mod markers {
    use super::Marker;
    /// Channel wall (no slip).
    pub const WALL: Marker = 1;
    /// Channel inlet (the end at -x).
    pub const INLET: Marker = 2;
    /// Channel outlet (the end at +x).
    pub const OUTLET: Marker = 3;
    /// The swimmer's body (or a test's solid).
    pub const BODY: Marker = 4;
    /// The swimmer's tail.
    pub const TAIL: Marker = 5;
    /// Name of a marker.
    pub fn name(m: Marker) -> &'static str {
        match m {
            WALL => "wall",
            INLET => "inlet",
            OUTLET => "outlet",
            BODY => "body",
            TAIL => "tail",
            _ => "other",
        }
    }
}

/// A boundary face: local face `local` of tetrahedron `tet`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BoundaryFace {
    /// Tetrahedron index.
    pub tet: u32,
    /// Local face (index into [`p2::TET_FACES`]).
    pub local: u8,
    /// Marker.
    pub marker: Marker,
}

/// Errors of mesh construction and checks.
#[derive(Debug, Clone, PartialEq)]
pub enum MeshError {
    /// A tetrahedron has (nearly) zero volume.
    Degenerate {
        /// Tetrahedron index.
        tet: usize,
    },
    /// A face is shared by more than two tetrahedra.
    NonManifold {
        /// Face vertices.
        face: [u32; 3],
    },
    /// A curved element has a non-positive Jacobian somewhere.
    InvertedCurved {
        /// Tetrahedron index.
        tet: usize,
        /// Minimum ratio of the curved to the straight Jacobian.
        ratio: f64,
    },
    /// A boundary face has marker 0.
    Unmarked {
        /// Tetrahedron index.
        tet: usize,
    },
    /// A mesher parameter is out of range.
    Parameter(String),
    /// The tail shell's offset tube has triangles that face into the tube, over which the shell's
    /// prisms would fold ([`crate::shell`]).
    FoldedShell {
        /// How many.
        triangles: usize,
        /// The centre-line parameter of the first.
        s: f64,
    },
}

impl std::fmt::Display for MeshError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MeshError::Degenerate { tet } => write!(f, "tetrahedron {tet} has zero volume"),
            MeshError::Parameter(msg) => write!(f, "{msg}"),
            MeshError::FoldedShell { triangles, s } => write!(
                f,
                "the tail shell would fold: {triangles} triangles of its offset tube face into the tube (the first at \
                 s = {s:.3} along the tail); another mesh.shell_size or mesh.shell_ratio may avoid it"
            ),
            MeshError::NonManifold { face } => write!(f, "face {face:?} is shared by more than two tetrahedra"),
            MeshError::InvertedCurved { tet, ratio } => {
                write!(f, "curved tetrahedron {tet} is inverted (Jacobian ratio {ratio:.3e})")
            }
            MeshError::Unmarked { tet } => write!(f, "a boundary face of tetrahedron {tet} has no marker"),
        }
    }
}
impl std::error::Error for MeshError {}

/// A quadratic tetrahedral mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct TetMesh {
    /// Node coordinates: vertices first, then mid-edge nodes.
    pub points: Vec<[f64; 3]>,
    /// Number of vertices (the first nodes).
    pub n_vertices: usize,
    /// 10-node tetrahedra in VTK order, positively oriented.
    pub tets: Vec<[u32; 10]>,
    /// Boundary faces.
    pub faces: Vec<BoundaryFace>,
    /// Whether each tetrahedron has a curved (non-midpoint) edge node.
    pub curved: Vec<bool>,
}

/// Quality figures of a mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshQuality {
    /// Number of tetrahedra.
    pub tets: usize,
    /// Number of nodes (P2).
    pub nodes: usize,
    /// Number of vertices.
    pub vertices: usize,
    /// Smallest dihedral angle of the straight tetrahedra, degrees.
    pub min_dihedral: f64,
    /// Largest dihedral angle, degrees.
    pub max_dihedral: f64,
    /// Histogram of all dihedral angles in 10-degree bins (0-10, ..., 170-180).
    pub histogram: [usize; 18],
    /// Smallest ratio of the curved to the straight Jacobian determinant over the quadrature
    /// points of the curved elements (1 when there are none).
    pub min_jacobian_ratio: f64,
}

/// Two unit vectors spanning the plane normal to the unit vector `n`: `t1 = n x h / |n x h|`
/// with `h` the x axis (the y axis where `n` is near the x axis), and `t2 = n x t1`.
pub(crate) fn tangent_basis(n: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    let helper = if n[0].abs() < 0.9 { [1.0, 0.0, 0.0] } else { [0.0, 1.0, 0.0] };
    let t1 = cross(n, helper);
    let t1 = t1.map(|x| x / dot(t1, t1).sqrt());
    (t1, cross(n, t1))
}

/// Signed volume of a straight tetrahedron.
pub fn tet_volume(p: [[f64; 3]; 4]) -> f64 {
    dot(sub(p[1], p[0]), cross(sub(p[2], p[0]), sub(p[3], p[0]))) / 6.0
}

/// Signed volume of the straight tetrahedron on the first four node ids of `t`.
fn vertex_volume(points: &[[f64; 3]], t: &[u32]) -> f64 {
    tet_volume([points[t[0] as usize], points[t[1] as usize], points[t[2] as usize], points[t[3] as usize]])
}

/// Smallest ratio of the curved to the straight Jacobian determinant of the 10-node tetrahedron
/// `x` (VTK order) over a degree-2 quadrature rule's points and the vertices.
pub fn jacobian_ratio(x: &[[f64; 3]; 10]) -> f64 {
    let straight = 6.0 * tet_volume([x[0], x[1], x[2], x[3]]);
    // The shape gradients at the points are computed once: this is called for every element by
    // the quality passes, and for every trial position of the smoothing's pattern search.
    static GRADIENTS: std::sync::OnceLock<Vec<[[f64; 3]; 10]>> = std::sync::OnceLock::new();
    let gradients = GRADIENTS.get_or_init(|| {
        let rule = tet_gm(2);
        rule.points.iter().chain(&p2::REF_VERTICES).map(|&xi| p2::shape_gradients(xi)).collect()
    });
    let mut min = f64::INFINITY;
    for g in gradients {
        min = min.min(p2::jacobian_det_with(x, g) / straight);
    }
    min
}

/// Smallest and largest dihedral angle of a straight tetrahedron (degrees), `None` unless it is
/// positively oriented.
pub fn dihedral_range(p: [[f64; 3]; 4]) -> Option<(f64, f64)> {
    if tet_volume(p) <= 0.0 {
        return None;
    }
    // The angle `180 - acos(c)` grows with the cosine `c`, so the extremes need two `acos`, not
    // six (the quality passes call this millions of times).
    let (lo, hi) =
        dihedral_cosines(p).iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &c| (l.min(c), h.max(c)));
    Some((dihedral_of_cosine(lo), dihedral_of_cosine(hi)))
}

/// The six dihedral angles of a straight tetrahedron, degrees.
pub fn dihedral_angles(p: [[f64; 3]; 4]) -> [f64; 6] {
    dihedral_cosines(p).map(dihedral_of_cosine)
}

/// The two faces of [`TET_FACES`] that contain each edge of [`TET_EDGES`], in face order.
const EDGE_FACES: [[usize; 2]; 6] = [[0, 1], [0, 2], [0, 3], [1, 3], [1, 2], [2, 3]];

/// The dihedral angle (degrees) whose outward face normals make the angle `acos(c)`.
fn dihedral_of_cosine(c: f64) -> f64 {
    180.0 - c.acos().to_degrees()
}

/// Cosines of the angles between the outward normals of the two faces at each edge.
fn dihedral_cosines(p: [[f64; 3]; 4]) -> [f64; 6] {
    // The dihedral angle at edge (a, b) is the angle between the faces containing it, i.e.
    // pi minus the angle between their outward normals.
    let normals: [[f64; 3]; 4] = std::array::from_fn(|f| {
        let [a, b, c] = TET_FACES[f];
        let n = cross(sub(p[b], p[a]), sub(p[c], p[a]));
        let opp = p[p2::OPPOSITE[f]];
        if dot(n, sub(opp, p[a])) > 0.0 {
            [-n[0], -n[1], -n[2]]
        } else {
            n
        }
    });
    EDGE_FACES.map(|[f1, f2]| {
        let (n1, n2) = (normals[f1], normals[f2]);
        (dot(n1, n2) / (norm(n1) * norm(n2))).clamp(-1.0, 1.0)
    })
}

impl TetMesh {
    /// Build a quadratic mesh from a conforming linear one.
    ///
    /// `mark` gives the marker of a boundary face from its three vertices; `project(marker, mid,
    /// ends)` moves the mid-edge node `mid` of a boundary edge with end vertices `ends` onto the
    /// exact surface of the marker (the identity for flat faces). Tetrahedra are reoriented to
    /// positive volume.
    pub fn from_linear(
        points: Vec<[f64; 3]>,
        tets: Vec<[u32; 4]>,
        mark: impl Fn([[f64; 3]; 3]) -> Marker,
        project: impl Fn(Marker, [f64; 3], [[f64; 3]; 2]) -> [f64; 3],
    ) -> Result<Self, MeshError> {
        let mesh = Self::from_linear_unchecked(points, tets, mark, project)?;
        mesh.check_jacobians()?;
        Ok(mesh)
    }

    /// [`TetMesh::from_linear`] without the curved-Jacobian check, for meshers that repair
    /// inverted curved elements themselves.
    pub fn from_linear_unchecked(
        points: Vec<[f64; 3]>,
        tets: Vec<[u32; 4]>,
        mark: impl Fn([[f64; 3]; 3]) -> Marker,
        project: impl Fn(Marker, [f64; 3], [[f64; 3]; 2]) -> [f64; 3],
    ) -> Result<Self, MeshError> {
        let n_vertices = points.len();
        let mut points = points;
        let mut lin = tets;
        for (i, t) in lin.iter_mut().enumerate() {
            let v = vertex_volume(&points, t);
            if v.abs() < 1e-300 {
                return Err(MeshError::Degenerate { tet: i });
            }
            if v < 0.0 {
                t.swap(1, 2);
            }
        }
        // Mid-edge nodes.
        let mut edge_ids: HashMap<(u32, u32), u32> = HashMap::with_capacity(lin.len() * 2);
        let mut tets = Vec::with_capacity(lin.len());
        for t in &lin {
            let mut q = [0u32; 10];
            q[..4].copy_from_slice(t);
            for (k, &(a, b)) in TET_EDGES.iter().enumerate() {
                let (u, v) = (t[a].min(t[b]), t[a].max(t[b]));
                let id = *edge_ids.entry((u, v)).or_insert_with(|| {
                    let (pu, pv) = (points[u as usize], points[v as usize]);
                    points.push([(pu[0] + pv[0]) / 2.0, (pu[1] + pv[1]) / 2.0, (pu[2] + pv[2]) / 2.0]);
                    (points.len() - 1) as u32
                });
                q[4 + k] = id;
            }
            tets.push(q);
        }
        // Faces: those of exactly one tetrahedron are the boundary.
        let face_count = count_faces(lin.iter().map(|t| [t[0], t[1], t[2], t[3]]))?;
        let mut faces: Vec<BoundaryFace> = face_count
            .values()
            .filter(|&&(_, _, c)| c == 1)
            .map(|&(tet, local, _)| {
                let t = &lin[tet as usize];
                let tri = TET_FACES[local as usize];
                let marker = mark([points[t[tri[0]] as usize], points[t[tri[1]] as usize], points[t[tri[2]] as usize]]);
                BoundaryFace { tet, local, marker }
            })
            .collect();
        // Deterministic order regardless of the hash map.
        faces.sort_unstable_by_key(|f| (f.tet, f.local));
        if let Some(f) = faces.iter().find(|f| f.marker == 0) {
            return Err(MeshError::Unmarked { tet: f.tet as usize });
        }
        // Curved boundary: move the mid-edge nodes of boundary edges onto their surfaces.
        let mut edge_markers: HashMap<u32, (Vec<Marker>, [u32; 2])> = HashMap::new();
        for f in &faces {
            let nodes = face_nodes(f.local as usize);
            let t = &tets[f.tet as usize];
            for (k, (a, b)) in [(3, (0, 1)), (4, (1, 2)), (5, (0, 2))] {
                let id = t[nodes[k]];
                let e = edge_markers.entry(id).or_insert_with(|| (Vec::new(), [t[nodes[a]], t[nodes[b]]]));
                if !e.0.contains(&f.marker) {
                    e.0.push(f.marker);
                }
            }
        }
        let mut ids: Vec<u32> = edge_markers.keys().copied().collect();
        ids.sort_unstable();
        for id in ids {
            let mut p = points[id as usize];
            let (mut ms, [a, b]) = edge_markers[&id].clone();
            let ends = [points[a as usize], points[b as usize]];
            ms.sort_unstable();
            for m in ms {
                p = project(m, p, ends);
            }
            points[id as usize] = p;
        }
        let curved = curved_flags(&points, &tets);
        Ok(TetMesh { points, n_vertices, tets, faces, curved })
    }

    /// Error if a curved element has a non-positive Jacobian determinant somewhere.
    pub fn check_jacobians(&self) -> Result<(), MeshError> {
        let (tet, ratio) = self.worst_jacobian();
        if ratio <= 0.0 {
            return Err(MeshError::InvertedCurved { tet, ratio });
        }
        Ok(())
    }

    /// Recompute which elements are curved (after moving mid-edge nodes).
    pub fn update_curved(&mut self) {
        self.curved = curved_flags(&self.points, &self.tets);
    }

    /// Build a mesh from given quadratic tetrahedra (VTK node order, any node numbering) and
    /// marked quadratic boundary triangles (only their vertices are used to match the faces).
    /// Nodes are renumbered so that the vertices come first; tetrahedra must be positively
    /// oriented. Every boundary face must appear among `triangles`.
    pub fn from_quadratic(
        points: Vec<[f64; 3]>,
        tets: Vec<[u32; 10]>,
        triangles: &[([u32; 3], Marker)],
    ) -> Result<Self, MeshError> {
        let mesh = Self::from_quadratic_unchecked(points, tets, triangles)?;
        mesh.check_jacobians()?;
        Ok(mesh)
    }

    /// [`TetMesh::from_quadratic`] without the curved-Jacobian check, for meshers that repair
    /// inverted curved elements themselves.
    pub fn from_quadratic_unchecked(
        points: Vec<[f64; 3]>,
        tets: Vec<[u32; 10]>,
        triangles: &[([u32; 3], Marker)],
    ) -> Result<Self, MeshError> {
        // Negatively oriented elements (another mesher's convention) are turned over: vertices 1
        // and 2 swap, and with them the edge nodes (0,1) <-> (0,2) and (1,3) <-> (2,3).
        let mut tets = tets;
        for t in &mut tets {
            if t.iter().any(|&n| n as usize >= points.len()) {
                return Err(MeshError::Parameter(format!(
                    "an element refers to node {} of {}",
                    t.iter().max().copied().unwrap_or(0),
                    points.len()
                )));
            }
            if vertex_volume(&points, t) < 0.0 {
                *t = [0, 2, 1, 3, 6, 5, 4, 7, 9, 8].map(|k| t[k]);
            }
        }
        // A conforming P2 mesh: each edge has one mid node, which is no element's vertex.
        let mut vertex = vec![false; points.len()];
        for t in &tets {
            for &n in &t[..4] {
                vertex[n as usize] = true;
            }
        }
        let mut mid_of: HashMap<(u32, u32), u32> = HashMap::new();
        let mut edge_of: HashMap<u32, (u32, u32)> = HashMap::new();
        for (i, t) in tets.iter().enumerate() {
            for (k, &(a, b)) in TET_EDGES.iter().enumerate() {
                let m = t[4 + k];
                let key = (t[a].min(t[b]), t[a].max(t[b]));
                if vertex[m as usize]
                    || *mid_of.entry(key).or_insert(m) != m
                    || *edge_of.entry(m).or_insert(key) != key
                    || key.0 == key.1
                {
                    return Err(MeshError::Parameter(format!(
                        "tetrahedron {i} is not a conforming quadratic element: edge ({}, {}) has mid node {m}, which is a \
                         vertex or another element's mid node of that edge",
                        key.0, key.1
                    )));
                }
            }
        }
        // Vertices first, in order of first appearance; then the other nodes.
        let mut new_id = vec![u32::MAX; points.len()];
        let mut order = Vec::with_capacity(points.len());
        for pass in 0..2 {
            for t in &tets {
                let range = if pass == 0 { 0..4 } else { 4..10 };
                for &n in &t[range] {
                    if new_id[n as usize] == u32::MAX {
                        new_id[n as usize] = order.len() as u32;
                        order.push(n);
                    }
                }
            }
        }
        let n_vertices = {
            let mut seen = vec![false; points.len()];
            tets.iter()
                .flat_map(|t| t[..4].iter())
                .filter(|&&n| !std::mem::replace(&mut seen[n as usize], true))
                .count()
        };
        let new_points: Vec<[f64; 3]> = order.iter().map(|&o| points[o as usize]).collect();
        let tets: Vec<[u32; 10]> = tets.iter().map(|t| t.map(|n| new_id[n as usize])).collect();
        for (i, t) in tets.iter().enumerate() {
            let v = vertex_volume(&new_points, t);
            if v.is_nan() || v <= 0.0 {
                return Err(MeshError::Degenerate { tet: i });
            }
        }
        let mut marks: HashMap<[u32; 3], Marker> = HashMap::new();
        for (tri, m) in triangles {
            let mut key = tri.map(|n| new_id.get(n as usize).copied().unwrap_or(u32::MAX));
            key.sort_unstable();
            marks.insert(key, *m);
        }
        let count = count_faces(tets.iter().map(|t| [t[0], t[1], t[2], t[3]]))?;
        let mut faces = Vec::new();
        for (key, &(tet, local, c)) in &count {
            if c == 1 {
                let marker = *marks.get(key).ok_or(MeshError::Unmarked { tet: tet as usize })?;
                faces.push(BoundaryFace { tet, local, marker });
            }
        }
        faces.sort_unstable_by_key(|f| (f.tet, f.local));
        let curved = curved_flags(&new_points, &tets);
        Ok(TetMesh { points: new_points, n_vertices, tets, faces, curved })
    }

    /// The ten node coordinates of tetrahedron `t`.
    pub fn tet_points(&self, t: usize) -> [[f64; 3]; 10] {
        let mut out = [[0.0; 3]; 10];
        for (k, &n) in self.tets[t].iter().enumerate() {
            out[k] = self.points[n as usize];
        }
        out
    }

    /// The six global nodes of a boundary face, in triangle order.
    pub fn face_global_nodes(&self, f: &BoundaryFace) -> [u32; 6] {
        let l = face_nodes(f.local as usize);
        let t = &self.tets[f.tet as usize];
        [t[l[0]], t[l[1]], t[l[2]], t[l[3]], t[l[4]], t[l[5]]]
    }

    /// Smallest ratio of the curved to the straight Jacobian determinant of element `t` over the
    /// quadrature points and vertices (1 for a straight element).
    pub fn jacobian_ratios(&self, t: usize) -> f64 {
        if !self.curved[t] {
            return 1.0;
        }
        jacobian_ratio(&self.tet_points(t))
    }

    fn worst_jacobian(&self) -> (usize, f64) {
        use rayon::prelude::*;
        (0..self.tets.len())
            .into_par_iter()
            .map(|t| (t, self.jacobian_ratios(t)))
            .reduce(|| (0, f64::INFINITY), |a, b| if b.1 < a.1 || (b.1 == a.1 && b.0 < a.0) { b } else { a })
    }

    /// Quality figures: dihedral angles of the straight elements and the curved Jacobians.
    pub fn quality(&self) -> MeshQuality {
        let mut min_d = f64::INFINITY;
        let mut max_d: f64 = 0.0;
        let mut hist = [0usize; 18];
        let mut min_j = f64::INFINITY;
        for t in 0..self.tets.len() {
            let x = self.tet_points(t);
            for a in dihedral_angles([x[0], x[1], x[2], x[3]]) {
                min_d = min_d.min(a);
                max_d = max_d.max(a);
                hist[((a / 10.0) as usize).min(17)] += 1;
            }
        }
        {
            use rayon::prelude::*;
            min_j = min_j.min(
                (0..self.tets.len())
                    .into_par_iter()
                    .map(|t| self.jacobian_ratios(t))
                    .reduce(|| f64::INFINITY, f64::min),
            );
        }
        MeshQuality {
            tets: self.tets.len(),
            nodes: self.points.len(),
            vertices: self.n_vertices,
            min_dihedral: min_d,
            max_dihedral: max_d,
            histogram: hist,
            min_jacobian_ratio: min_j,
        }
    }

    /// Volume of the (curved) mesh, by degree-5 quadrature of the Jacobian.
    pub fn volume(&self) -> f64 {
        let rule = tet_gm(2);
        (0..self.tets.len())
            .map(|t| {
                let x = self.tet_points(t);
                rule.points.iter().zip(&rule.weights).map(|(&xi, w)| w * p2::jacobian(&x, xi).1).sum::<f64>()
            })
            .sum()
    }

    /// Area of the boundary faces with `marker`, on the curved P2 surface.
    pub fn area(&self, marker: Marker) -> f64 {
        let rule = tri_gm(3);
        self.faces
            .iter()
            .filter(|f| f.marker == marker)
            .map(|f| {
                let n = self.face_global_nodes(f);
                let x: Vec<[f64; 3]> = n.iter().map(|&i| self.points[i as usize]).collect();
                rule.points
                    .iter()
                    .zip(&rule.weights)
                    .map(|(&[s, t], w)| {
                        let (ds, dt) = tri_p2_tangents(&x, s, t);
                        w * norm(cross(ds, dt))
                    })
                    .sum::<f64>()
            })
            .sum()
    }

    /// Every boundary face is marked and every interior face is shared by exactly two
    /// tetrahedra (checked again from scratch).
    pub fn check_topology(&self) -> Result<(), MeshError> {
        let count = count_faces(self.tets.iter().map(|t| [t[0], t[1], t[2], t[3]]))?;
        let boundary = count.values().filter(|&&(_, _, c)| c == 1).count();
        if boundary != self.faces.len() {
            return Err(MeshError::Unmarked { tet: 0 });
        }
        if let Some(f) = self.faces.iter().find(|f| f.marker == 0) {
            return Err(MeshError::Unmarked { tet: f.tet as usize });
        }
        Ok(())
    }
}

/// For each face (sorted vertex triple): the first tetrahedron having it, its local face, and
/// the number of tetrahedra sharing it.
type FaceCount = HashMap<[u32; 3], (u32, u8, u8)>;

/// Count the faces of `tets`; a face of more than two tetrahedra is an error.
fn count_faces(tets: impl Iterator<Item = [u32; 4]>) -> Result<FaceCount, MeshError> {
    let mut count = FaceCount::new();
    for (i, t) in tets.enumerate() {
        for (f, tri) in TET_FACES.iter().enumerate() {
            let mut key = [t[tri[0]], t[tri[1]], t[tri[2]]];
            key.sort_unstable();
            let e = count.entry(key).or_insert((i as u32, f as u8, 0));
            e.2 += 1;
            if e.2 > 2 {
                return Err(MeshError::NonManifold { face: key });
            }
        }
    }
    Ok(count)
}

/// Whether each tetrahedron has an edge node off its edge's midpoint.
fn curved_flags(points: &[[f64; 3]], tets: &[[u32; 10]]) -> Vec<bool> {
    tets.iter()
        .map(|t| {
            TET_EDGES.iter().enumerate().any(|(k, &(a, b))| {
                let (pa, pb, pm) = (points[t[a] as usize], points[t[b] as usize], points[t[4 + k] as usize]);
                let mid = [(pa[0] + pb[0]) / 2.0, (pa[1] + pb[1]) / 2.0, (pa[2] + pb[2]) / 2.0];
                norm(sub(pm, mid)) > 1e-12 * norm(sub(pa, pb))
            })
        })
        .collect()
}

/// Tangents `dx/ds`, `dx/dt` of a 6-node triangle at `(s, t)`.
pub fn tri_p2_tangents(x: &[[f64; 3]], s: f64, t: f64) -> ([f64; 3], [f64; 3]) {
    let l0 = 1.0 - s - t;
    // d/ds and d/dt of N = [l0(2l0-1), s(2s-1), t(2t-1), 4 l0 s, 4 s t, 4 l0 t].
    let dns = [-(4.0 * l0 - 1.0), 4.0 * s - 1.0, 0.0, 4.0 * (l0 - s), 4.0 * t, -4.0 * t];
    let dnt = [-(4.0 * l0 - 1.0), 0.0, 4.0 * t - 1.0, -4.0 * s, 4.0 * s, 4.0 * (l0 - t)];
    let mut a = [0.0; 3];
    let mut b = [0.0; 3];
    for k in 0..6 {
        for i in 0..3 {
            a[i] += dns[k] * x[k][i];
            b[i] += dnt[k] * x[k][i];
        }
    }
    (a, b)
}

/// Determinant helper re-exported for callers that build their own maps.
pub fn det(j: &[[f64; 3]; 3]) -> f64 {
    det3(j)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Deterministic points in the unit cube (a linear congruential generator).
    fn points(n: usize) -> Vec<[f64; 3]> {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..n).map(|_| [next(), next(), next()]).collect()
    }

    #[test]
    fn edge_faces_are_the_faces_containing_each_edge() {
        for (k, &(a, b)) in TET_EDGES.iter().enumerate() {
            let fs: Vec<usize> = (0..4).filter(|&f| TET_FACES[f].contains(&a) && TET_FACES[f].contains(&b)).collect();
            assert_eq!(fs, EDGE_FACES[k].to_vec(), "edge {k}");
        }
    }

    /// `dihedral_range` takes `acos` of the extreme cosines only; it must give exactly the
    /// extremes of the six angles (the meshes and the quality passes depend on its bits).
    #[test]
    fn dihedral_range_is_exactly_the_extremes_of_the_six_angles() {
        let p = points(4000);
        let mut checked = 0;
        for t in p.chunks(4) {
            let t = [t[0], t[1], t[2], t[3]];
            match dihedral_range(t) {
                None => assert!(tet_volume(t) <= 0.0),
                Some((lo, hi)) => {
                    let angles = dihedral_angles(t);
                    let expected = angles.iter().fold((180.0f64, 0.0f64), |(l, h), &d| (l.min(d), h.max(d)));
                    assert_eq!((lo.to_bits(), hi.to_bits()), (expected.0.to_bits(), expected.1.to_bits()), "{t:?}");
                    // The dihedral angles of a tetrahedron sum to between 2 pi and 3 pi.
                    let sum: f64 = angles.iter().sum();
                    assert!(sum > 360.0 && sum < 540.0, "dihedral angles summing to {sum}");
                    checked += 1;
                }
            }
        }
        assert!(checked > 400, "{checked} positive tetrahedra");
    }

    /// The stored shape gradients give exactly the determinants of `p2::jacobian` at the points.
    #[test]
    fn jacobian_ratio_equals_the_pointwise_jacobian_minimum() {
        let p = points(10);
        let mut x = [[0.0; 3]; 10];
        x[..4].copy_from_slice(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
        for (k, &(a, b)) in TET_EDGES.iter().enumerate() {
            // Mid-nodes displaced off their edges by up to 0.1: a curved element.
            x[4 + k] = [0, 1, 2].map(|i| 0.5 * (x[a][i] + x[b][i]) + 0.2 * (p[k][i] - 0.5));
        }
        let straight = 6.0 * tet_volume([x[0], x[1], x[2], x[3]]);
        let rule = tet_gm(2);
        let expected = rule
            .points
            .iter()
            .chain(&p2::REF_VERTICES)
            .map(|&xi| p2::jacobian(&x, xi).1 / straight)
            .fold(f64::INFINITY, f64::min);
        assert_eq!(jacobian_ratio(&x).to_bits(), expected.to_bits());
        assert!(expected < 1.0 && expected > 0.0, "{expected}");
    }
}
