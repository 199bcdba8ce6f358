//! The anisotropic shell around the helical tail: layers of prisms between the filament and an
//! offset tube, so that the elements next to the filament are small around it and long along it.
//!
//! An isotropic mesh spends most of its elements on the filament's surface layer (D6 at the
//! standard preset: 93.5k of its 204k tetrahedra lie within 0.1 of the tail), although along the
//! filament the flow varies on the scale of the helix, not of the radius. The shell keeps the
//! number of edges *around* the filament and stretches the elements *along* it by the ratio of
//! the radii.
//!
//! Status: **experimental**, opt-in with `mesh.shell_ratio`. It meshes every thesis robot
//! validly, with up to 32 % fewer elements (2 % for B6, whose turns limit the ratio) and results nearer the mesh-converged ones, but its
//! swept elements miss the 8-165 degree targets and slow the solver's refinement
//! (docs/meshing.md, "The tail shell", has the measurements and the causes).
//!
//! Construction:
//!
//! 1. The swimmer mesher meshes the fluid outside the **offset tube** of radius `rho(s)` around
//!    the same centre line ([`offset_tube`]: `rho = R r` away from the root, tapered towards
//!    the root so that `rho kappa <= 0.6` everywhere, `kappa` the centre line's curvature, and
//!    joined to the rear face by a conical collar, [`RootTaper`]). Its surface triangles are
//!    isotropic at the offset tube's size; those with a vertex on the rear face beyond the
//!    collar's rim are not swept and stay body faces.
//! 2. Every vertex `X` of that surface is mapped along its normal ray to the filament: with
//!    `c(s*)` the closest centre-line point, `n = (X - c) / |X - c|` and `d = |X - c|`, layer `j`
//!    of `J` lies at
//!
//!    ```text
//!    G(X, t) = c(s*) + n r (d / r)^(t / J),       t = j = 0..J,
//!    ```
//!
//!    geometric layers from the filament (`t = 0`, exactly on the tube of radius `r`) to `X`
//!    (`t = J`). On the body's rear plane the ray is taken in that plane (`s* = 0`), so the
//!    shell's side faces there are flat body faces.
//! 3. Each surface triangle sweeps `J` prisms, split into three tetrahedra each by the
//!    minimum-index rule ([`split_prism`]), so neighbouring prisms agree. Every mid-edge node is
//!    the image under `G` of its edge's parametric midpoint: a radial edge's at `t = j + 1/2`,
//!    an edge between two rays at the offset mesh's own mid-node of their surface edge. So the
//!    P2 elements follow the smooth map, the filament's nodes lie exactly on it and the outer
//!    layer matches the offset mesh node for node.

use std::collections::{BTreeMap, BTreeSet, HashMap};

use crate::geometry::{RootTaper, SwimmerDomain, TailShape};
use crate::mesh::{markers, Marker, MeshError, TetMesh};
use crate::p2::{TET_EDGES, TET_FACES};
use crate::structured::split_prism;

/// Largest `rho kappa` of the offset tube: the normal rays of a curve cross at `1 / kappa`, and
/// the layers on the inside of a bend are compressed by `1 - rho kappa`.
pub const MAX_RHO_KAPPA: f64 = 0.6;

/// Height of the offset tube's collar at the root (the join to the rear face, [`RootTaper`])
/// times the root's curvature. The collar's rays reach `rho_0 + f`, up to `0.85 / kappa(0)`,
/// beyond the `MAX_RHO_KAPPA` of the rest, and the prisms there are skewed (B3's worst, 0.77
/// degrees, `HELISIM_MESH_DEBUG=1 helisim mesh`); a development version that kept the reach
/// within 0.6 left the D tails' root no room (D6 failed with a flat element).
pub const COLLAR_RHO_KAPPA: f64 = 0.25;

/// Largest collar height over the offset tube's root radius: the carving marks the faces across
/// the collar's crease with the rear face as body, and a taller collar has more of them (A1,
/// whose straight root allows a collar of 0.11: body area +0.55 % in development, +0.47 % with the
/// cap).
pub const COLLAR_OVER_ROOT: f64 = 0.4;

/// Longest edge at the offset tube's tip cap over the cap's radius.
pub const CAP_SIZE: f64 = 0.7;

/// Longest edge of the offset tube's elements over the centre line's curvature radius.
pub const BEND_FRACTION: f64 = 0.5;

/// The layered shell's shape: outer radius over the filament radius, and the number of layers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shell {
    /// Offset tube radius over the filament radius, `R > 1` (away from the root taper).
    pub ratio: f64,
    /// Prism layers between the filament and the offset tube.
    pub layers: usize,
}

/// Samples of the centre line's curvature radius along it: [`CURVATURE_SAMPLES`] intervals of
/// the parameter, ends included.
pub fn curvature_radii(h: &crate::helix::Helix) -> Vec<f64> {
    let l = h.length();
    (0..=CURVATURE_SAMPLES).map(|k| crate::tube::curvature_radius(h, l * k as f64 / CURVATURE_SAMPLES as f64)).collect()
}

/// Intervals of [`curvature_radii`].
pub const CURVATURE_SAMPLES: usize = 2000;

/// Smallest radius ratio the shell is made with; below, the centre line bends too much for it.
pub const MIN_RATIO: f64 = 1.5;

/// The offset tube the shell is swept from: a domain whose tail it is, with the ratio it was made
/// with and the largest `rho kappa` it reaches.
#[derive(Debug, Clone)]
pub struct OffsetTube {
    /// `d` with the offset tube as its helical tail.
    pub domain: SwimmerDomain,
    /// The radius ratio used (the asked one, or lower where the tail's turns need it).
    pub ratio: f64,
    /// Largest `rho kappa` along the centre line.
    pub rho_kappa: f64,
}

impl OffsetTube {
    /// The tube's rim on the rear face, where the collar meets it.
    fn rim(&self) -> f64 {
        self.domain.tail_radius_at(0.0) + self.domain.root_taper.map_or(0.0, |t| t.collar)
    }
}

/// Whether `p` lies on the body's rear plane `x = 0` (carved vertices there are exactly on it, up
/// to the projections' round-off).
fn on_rear_plane(p: [f64; 3]) -> bool {
    p[0].abs() < 1e-7
}

/// The offset tube of `shell` around `d`'s helical tail. The taper's width is the root ramp's (the
/// centre line bends most there); its root radius is the largest that keeps
/// `rho(0) kappa(0) <= MAX_RHO_KAPPA`. Where the tail's turns bend more than the ratio allows
/// (A6, B4, B6, C6 at 3: up to `rho kappa = 0.82`, on the ramp's way into the helix), the ratio is
/// lowered until they do not; below [`MIN_RATIO`] the shell is refused.
pub fn offset_tube(d: &SwimmerDomain, shell: Shell) -> Result<OffsetTube, MeshError> {
    if d.tail != TailShape::Helical {
        return Err(MeshError::Parameter("the tail shell needs the helical tube".into()));
    }
    if !(shell.ratio > 1.0 && shell.ratio.is_finite() && shell.layers >= 1) {
        return Err(MeshError::Parameter(format!(
            "the tail shell needs a radius ratio > 1 and at least one layer (got {shell:?})"
        )));
    }
    let width = match d.helix.envelope() {
        crate::helix::Envelope::Gaussian { width } => width,
        _ => 0.3,
    };
    let l = d.helix.length();
    let n = CURVATURE_SAMPLES;
    let kappa: Vec<f64> = curvature_radii(&d.helix).iter().map(|r| 1.0 / r).collect();
    let mut ratio = shell.ratio;
    loop {
        let outer = ratio * d.filament_radius;
        let root_radius = (MAX_RHO_KAPPA / kappa[0]).clamp(d.filament_radius, outer);
        let collar = (COLLAR_RHO_KAPPA / kappa[0]).min(COLLAR_OVER_ROOT * root_radius);
        let offset = SwimmerDomain {
            filament_radius: outer,
            root_taper: Some(RootTaper { root_radius, width, collar }),
            ..d.clone()
        };
        let worst = kappa
            .iter()
            .enumerate()
            .map(|(k, &kap)| offset.tail_radius_at(l * k as f64 / n as f64) * kap)
            .fold(0.0, f64::max);
        if worst <= MAX_RHO_KAPPA + 1e-9 {
            return Ok(OffsetTube { domain: offset, ratio, rho_kappa: worst });
        }
        // rho scales with the ratio away from the root: one step lands close, a few more settle.
        ratio *= 0.995 * MAX_RHO_KAPPA / worst;
        if ratio < MIN_RATIO {
            return Err(MeshError::Parameter(format!(
                "the tail shell's offset tube would reach rho kappa = {worst:.3} > {MAX_RHO_KAPPA} on this centre \
                 line even at a radius ratio of {MIN_RATIO}: leave mesh.shell_ratio unset"
            )));
        }
    }
}

/// The normal ray through a point of the offset tube: where it starts on the centre line, its
/// direction, and its length (the point's distance from the centre line).
struct Ray {
    c: [f64; 3],
    n: [f64; 3],
    length: f64,
}

impl Ray {
    /// The ray through `p`. On the rear plane it stays in the plane, from the root's centre (the
    /// root's tangent is the x axis), so that the shell's side faces there are flat body faces.
    fn through(d: &SwimmerDomain, p: [f64; 3]) -> Ray {
        let on_plane = on_rear_plane(p);
        let s = if on_plane { 0.0 } else { d.closest_on_centre_line(p).0 };
        let c = d.helix.point(s);
        let c = [c[0], c[1], c[2]];
        let mut v = [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
        if on_plane {
            v[0] = 0.0;
        }
        let length = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        Ray { c, n: v.map(|x| x / length), length }
    }

    /// `G(X, t)` of the module docs, for the filament radius `r`.
    fn at(&self, r: f64, t: f64, layers: usize) -> [f64; 3] {
        let rho = r * (self.length / r).powf(t / layers as f64);
        [0, 1, 2].map(|i| self.c[i] + rho * self.n[i])
    }
}

/// What the shell added to the mesh.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ShellStats {
    /// Surface triangles of the offset tube swept.
    pub triangles: usize,
    /// Tetrahedra in the shell.
    pub tets: usize,
    /// Shell tetrahedra with every edge on the boundary, split at their centroid.
    pub closed_split: usize,
    /// Largest `rho kappa` of the offset tube.
    pub rho_kappa: f64,
    /// The radius ratio used (the asked one, or lower where the tail's turns need it).
    pub ratio: f64,
    /// Edges around the filament: `2 pi` over the mean of (edge length / ray length) over the
    /// offset tube's edges, which the rays carry to the filament.
    pub edges_around: f64,
}

/// Fill the space between the filament of `d` and the offset tube of `outer` (a mesh of
/// [`OffsetTube::domain`]'s fluid, its offset tube marked [`markers::TAIL`]) with `layers` layers
/// of prisms; the result is the mesh of `d`'s fluid.
pub fn add_shell(
    outer: &TetMesh,
    offset: &OffsetTube,
    d: &SwimmerDomain,
    layers: usize,
) -> Result<(TetMesh, ShellStats), MeshError> {
    let r = d.filament_radius;
    // The offset tube's rim on the rear face: where the collar meets it.
    let rim = offset.rim();
    let j_top = layers;
    // The offset tube's triangles that are swept, as (vertices, mid-nodes of edges 01, 12, 02).
    // A tail face with a vertex on the rear plane beyond the offset tube's rim cuts across the
    // crease there: it stays a boundary face (body), the crease chamfered as the isotropic mesh
    // chamfers the filament's. Swept, two of its rays on the plane could lie on one radial line
    // and make a flat prism.
    let beyond_rim = |v: u32| {
        let p = outer.points[v as usize];
        let c = d.helix.point(0.0);
        on_rear_plane(p) && (p[1] - c[1]).hypot(p[2] - c[2]) > rim * (1.0 + 1e-6)
    };
    let swept = |f: &crate::mesh::BoundaryFace| {
        f.marker == markers::TAIL && !outer.face_global_nodes(f)[..3].iter().any(|&v| beyond_rim(v))
    };
    let faces: Vec<[u32; 6]> = outer.faces.iter().filter(|f| swept(f)).map(|f| outer.face_global_nodes(f)).collect();
    if faces.is_empty() {
        return Err(MeshError::Parameter("the offset mesh has no tail surface".into()));
    }
    let surface: Vec<u32> =
        faces.iter().flat_map(|f| f[..3].iter().copied()).collect::<BTreeSet<_>>().into_iter().collect();
    let index: HashMap<u32, usize> = surface.iter().enumerate().map(|(i, &v)| (v, i)).collect();
    let mut surface_mid: BTreeMap<(u32, u32), u32> = BTreeMap::new();
    for f in &faces {
        for (k, (a, b)) in [(3, (0, 1)), (4, (1, 2)), (5, (0, 2))] {
            surface_mid.insert((f[a].min(f[b]), f[a].max(f[b])), f[k]);
        }
    }
    let rays: Vec<Ray> = surface.iter().map(|&v| Ray::through(d, outer.points[v as usize])).collect();
    let mut points = outer.points.clone();
    let base = points.len() as u32;
    // Layer j < J of surface vertex i is node base + i J + j; layer J is the vertex itself.
    for ray in &rays {
        for j in 0..j_top {
            points.push(ray.at(r, j as f64, layers));
        }
    }
    let node = |v: u32, j: usize| if j == j_top { v } else { base + (index[&v] * layers + j) as u32 };
    let decode = |id: u32| -> (u32, usize) {
        if id < base {
            (id, j_top)
        } else {
            let k = (id - base) as usize;
            (surface[k / layers], k % layers)
        }
    };
    let mut lin: Vec<[u32; 4]> = Vec::with_capacity(3 * layers * faces.len());
    for f in &faces {
        for j in 0..j_top {
            let prism =
                [node(f[0], j), node(f[1], j), node(f[2], j), node(f[0], j + 1), node(f[1], j + 1), node(f[2], j + 1)];
            lin.extend(split_prism(prism));
        }
    }
    let mut mids: HashMap<(u32, u32), u32> = HashMap::new();
    let mut tets: Vec<[u32; 10]> = Vec::with_capacity(lin.len());
    for t in &lin {
        let mut q = [0u32; 10];
        q[..4].copy_from_slice(t);
        for (e, &(a, b)) in TET_EDGES.iter().enumerate() {
            let key = (t[a].min(t[b]), t[a].max(t[b]));
            let id = match mids.get(&key) {
                Some(&id) => id,
                None => {
                    let ((va, ja), (vb, jb)) = (decode(key.0), decode(key.1));
                    let t_mid = 0.5 * (ja + jb) as f64;
                    let id = if va == vb {
                        points.push(rays[index[&va]].at(r, t_mid, layers));
                        (points.len() - 1) as u32
                    } else {
                        let m = surface_mid[&(va.min(vb), va.max(vb))];
                        if ja == j_top && jb == j_top {
                            m
                        } else {
                            points.push(Ray::through(d, outer.points[m as usize]).at(r, t_mid, layers));
                            (points.len() - 1) as u32
                        }
                    };
                    mids.insert(key, id);
                    id
                }
            };
            q[4 + e] = id;
        }
        tets.push(q);
    }
    // Orientation: swapping local vertices 1 and 2 exchanges edges (0,1)<->(0,2), (1,3)<->(2,3).
    for q in tets.iter_mut() {
        if crate::mesh::tet_volume([0, 1, 2, 3].map(|k| points[q[k] as usize])) < 0.0 {
            q.swap(1, 2);
            q.swap(4, 6);
            q.swap(8, 9);
        }
    }
    // Boundary: the offset mesh's faces but its tail, and the shell's faces of one element: the
    // filament (layer 0) and the side faces on the rear plane (body); the top layer is the
    // offset tube, now interior.
    let mut triangles: Vec<([u32; 3], Marker)> = outer
        .faces
        .iter()
        .filter(|f| !swept(f))
        .map(|f| {
            let g = outer.face_global_nodes(f);
            ([g[0], g[1], g[2]], if f.marker == markers::TAIL { markers::BODY } else { f.marker })
        })
        .collect();
    let mut count: BTreeMap<[u32; 3], usize> = BTreeMap::new();
    for t in &lin {
        for f in TET_FACES {
            let mut key = [t[f[0]], t[f[1]], t[f[2]]];
            key.sort_unstable();
            *count.entry(key).or_default() += 1;
        }
    }
    for (key, c) in count {
        if c != 1 {
            continue;
        }
        let level = key.map(|n| decode(n).1);
        if level.iter().all(|&j| j == j_top) {
            continue;
        }
        let marker = if level.iter().all(|&j| j == 0) { markers::TAIL } else { markers::BODY };
        triangles.push((key, marker));
    }
    if std::env::var("HELISIM_MESH_DEBUG").is_ok() {
        print_worst(&tets, &points, |n| {
            let (v, j) = decode(n);
            (j, outer.points[v as usize])
        });
        let triangles: Vec<[[f64; 3]; 3]> =
            faces.iter().map(|f| [f[0], f[1], f[2]].map(|n| outer.points[n as usize])).collect();
        let ray_directions: Vec<[[f64; 3]; 3]> =
            faces.iter().map(|f| [f[0], f[1], f[2]].map(|n| rays[index[&n]].n)).collect();
        print_surface(&triangles, &ray_directions);
        // The swept patch's rim: where it stops short of the rear face.
        let mut uses: BTreeMap<(u32, u32), usize> = BTreeMap::new();
        for f in &faces {
            for (a, b) in [(f[0], f[1]), (f[1], f[2]), (f[0], f[2])] {
                *uses.entry((a.min(b), a.max(b))).or_default() += 1;
            }
        }
        let rim_x: Vec<f64> = uses
            .iter()
            .filter(|e| *e.1 == 1)
            .flat_map(|(&(a, b), _)| [a, b])
            .map(|v| outer.points[v as usize][0])
            .collect();
        let lowest = rim_x.iter().copied().fold(0.0, f64::min);
        eprintln!("shell: rim of the swept patch at x = {lowest:.4}..0 ({} edge ends)", rim_x.len());
    }
    let closed_split = split_closed(&mut tets, &mut points, &triangles);
    let shell_tets = tets.len();
    let mut all = outer.tets.clone();
    all.extend(tets);
    let mesh = TetMesh::from_quadratic_unchecked(points, all, &triangles)?;
    let rel: f64 = surface_mid
        .keys()
        .map(|&(a, b)| {
            let (p, q) = (outer.points[a as usize], outer.points[b as usize]);
            let len = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt();
            len / (0.5 * (rays[index[&a]].length + rays[index[&b]].length))
        })
        .sum::<f64>()
        / surface_mid.len() as f64;
    let stats = ShellStats {
        closed_split,
        triangles: faces.len(),
        tets: shell_tets,
        rho_kappa: offset.rho_kappa,
        ratio: offset.ratio,
        edges_around: 2.0 * std::f64::consts::PI / rel,
    };
    Ok((mesh, stats))
}

/// Split each tetrahedron of `tets` whose six edges all lie on the boundary `triangles` into four
/// at its centroid, as [`crate::closed_elements`] does for the carved mesh: at the root's
/// rim a prism of three rim rays has all its nodes on the boundary, and a pressure there would
/// have no unknown velocity (the linear system is singular; B3 coarse with a shell: one such
/// vertex, and before this split existed the solve stopped at a residual of 3e-6). Returns the
/// number split.
fn split_closed(tets: &mut Vec<[u32; 10]>, points: &mut Vec<[f64; 3]>, triangles: &[([u32; 3], Marker)]) -> usize {
    let mut edges: BTreeSet<(u32, u32)> = BTreeSet::new();
    for (t, _) in triangles {
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[0], t[2])] {
            edges.insert((a.min(b), a.max(b)));
        }
    }
    let closed: Vec<usize> = (0..tets.len())
        .filter(|&i| {
            let t = tets[i];
            TET_EDGES.iter().all(|&(a, b)| edges.contains(&(t[a].min(t[b]), t[a].max(t[b]))))
        })
        .collect();
    for &i in &closed {
        let t = tets[i];
        // The vertices' centroid: every sub-tetrahedron keeps a positive straight volume. (The
        // curved element's own centre, the P2 map at the barycentre, can lie outside the straight
        // one: B4 off the axis at the phase 270 degrees got a flat sub-tetrahedron.)
        let c: [f64; 3] = std::array::from_fn(|k| 0.25 * (0..4).map(|v| points[t[v] as usize][k]).sum::<f64>());
        points.push(c);
        let centre = (points.len() - 1) as u32;
        let to_centre: [u32; 4] = std::array::from_fn(|v| {
            let p = points[t[v] as usize];
            points.push([0, 1, 2].map(|k| 0.5 * (p[k] + c[k])));
            (points.len() - 1) as u32
        });
        for k in 0..4 {
            let mut q = t;
            q[k] = centre;
            for (e, &(a, b)) in TET_EDGES.iter().enumerate() {
                if a == k {
                    q[4 + e] = to_centre[b];
                } else if b == k {
                    q[4 + e] = to_centre[a];
                }
            }
            if k == 0 {
                tets[i] = q;
            } else {
                tets.push(q);
            }
        }
    }
    closed.len()
}

/// Debug output (`HELISIM_MESH_DEBUG`): the shell's dihedral range and its worst elements, each
/// node as (layer, the point of the offset tube its ray starts from).
fn print_worst(tets: &[[u32; 10]], points: &[[f64; 3]], origin: impl Fn(u32) -> (usize, [f64; 3])) {
    let mut bad: Vec<(f64, usize)> = Vec::new();
    let (mut lo, mut hi) = (180.0f64, 0.0f64);
    for (i, q) in tets.iter().enumerate() {
        let a = crate::mesh::dihedral_angles([0, 1, 2, 3].map(|k| points[q[k] as usize]));
        let (l, h) = a.iter().fold((180.0f64, 0.0f64), |(l, h), &v| (l.min(v), h.max(v)));
        (lo, hi) = (lo.min(l), hi.max(h));
        if l < 8.0 || h > 165.0 {
            bad.push((l.min(180.0 - h), i));
        }
    }
    bad.sort_by(|a, b| a.0.total_cmp(&b.0));
    eprintln!("shell: dihedral {lo:.2}..{hi:.2}, {} elements outside 8..165", bad.len());
    for &(score, i) in bad.iter().take(6) {
        let at: Vec<(usize, [f64; 3])> = tets[i][..4].iter().map(|&n| origin(n)).collect();
        eprintln!("  score {score:.2}: (layer, ray origin on the offset tube) {at:?}");
    }
}

/// Debug output (`HELISIM_MESH_DEBUG`): the swept triangles of the offset tube by their smallest
/// angle, and by how transverse the rays are to them, `min |n . ray|` over their vertices (a prism
/// over a triangle whose plane contains the rays is flat).
fn print_surface(triangles: &[[[f64; 3]; 3]], rays: &[[[f64; 3]; 3]]) {
    let sub = |a: [f64; 3], b: [f64; 3]| [0, 1, 2].map(|k| a[k] - b[k]);
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let angle = |a, b, c| {
        let (u, v) = (sub(b, a), sub(c, a));
        (dot(u, v) / (dot(u, u) * dot(v, v)).sqrt()).clamp(-1.0, 1.0).acos().to_degrees()
    };
    let (mut by_angle, mut by_ray) = ([0usize; 4], [0usize; 5]);
    for (&[a, b, c], directions) in triangles.iter().zip(rays) {
        let smallest = angle(a, b, c).min(angle(b, c, a)).min(angle(c, a, b));
        by_angle[[5.0, 10.0, 20.0].iter().filter(|&&bound| smallest >= bound).count()] += 1;
        let (u, v) = (sub(b, a), sub(c, a));
        let n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
        let transverse = directions.iter().map(|&r| (dot(n, r) / dot(n, n).sqrt()).abs()).fold(1.0, f64::min);
        by_ray[[0.2, 0.4, 0.6, 0.8].iter().filter(|&&bound| transverse >= bound).count()] += 1;
    }
    eprintln!("shell: offset-tube triangles by smallest angle (<5, 5-10, 10-20, >=20 degrees) {by_angle:?}");
    eprintln!("shell: ... by min |n . ray| (<0.2, 0.2-0.4, 0.4-0.6, 0.6-0.8, >=0.8) {by_ray:?}");
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::tests::domain;

    #[test]
    fn offset_tube_stays_within_the_bends_or_is_refused() {
        // B3 and D3: the root radius follows the root ramp's curvature radius (0.225 and 0.11).
        for (b, lambda, root) in [(0.2, 1.6, 0.6 * 0.225), (0.4, 1.6, 0.6 * 0.1125)] {
            let d = domain(b, lambda, TailShape::Helical);
            let OffsetTube { domain: o, ratio, rho_kappa } = offset_tube(&d, Shell { ratio: 3.0, layers: 3 }).unwrap();
            assert_eq!(ratio, 3.0);
            assert!(rho_kappa <= MAX_RHO_KAPPA + 1e-9, "rho kappa {rho_kappa}");
            let t = o.root_taper.unwrap();
            assert!((t.root_radius / root - 1.0).abs() < 0.02, "root radius {} vs {root}", t.root_radius);
            assert!((o.tail_radius_at(4.8) - 0.15).abs() < 1e-12);
        }
        // D6's turns (curvature radius 0.44) take a ratio of 3; B6's (0.2 x 0.8 waves) need a
        // smaller one, which is what they get.
        let d6 = domain(0.4, 0.8, TailShape::Helical);
        assert_eq!(offset_tube(&d6, Shell { ratio: 3.0, layers: 3 }).unwrap().ratio, 3.0);
        let OffsetTube { ratio, rho_kappa, .. } =
            offset_tube(&domain(0.2, 0.8, TailShape::Helical), Shell { ratio: 3.0, layers: 3 }).unwrap();
        assert!((MIN_RATIO..3.0).contains(&ratio) && rho_kappa <= MAX_RHO_KAPPA + 1e-9, "{ratio} {rho_kappa}");
        assert!(rho_kappa > 0.95 * MAX_RHO_KAPPA, "lowered no further than needed: {rho_kappa}");
        // Only the helical tube has a shell.
        assert!(offset_tube(&domain(0.2, 1.6, TailShape::Straight), Shell { ratio: 3.0, layers: 3 }).is_err());
    }

    #[test]
    fn collar_projection_lands_on_the_cone_and_the_distance_has_the_fluid_sign() {
        let t = RootTaper { root_radius: 0.12, width: 0.3, collar: 0.05 };
        for p in [[-0.04, 0.19, 0.0], [-0.03, 0.0, 0.11], [-0.01, -0.1, 0.1]] {
            let q = t.project_on_collar(p);
            let d = t.collar_distance(q).expect("on the cone's segment");
            assert!(d.abs() < 1e-12, "projection {q:?} is {d} off the cone");
            let rho = q[1].hypot(q[2]);
            assert!((rho - (0.12 + 0.05 + q[0])).abs() < 1e-12);
            // The meridian plane is kept.
            assert!((p[2].atan2(p[1]) - q[2].atan2(q[1])).abs() < 1e-12);
        }
        // Outside the cone (larger rho at the same x) is fluid: positive.
        assert!(t.collar_distance([-0.02, 0.17, 0.0]).unwrap() > 0.0);
        assert!(t.collar_distance([-0.02, 0.13, 0.0]).unwrap() < 0.0);
        // Beyond the segment's ends the tube or the rear face is the nearer surface.
        assert_eq!(t.collar_distance([-0.2, 0.2, 0.0]), None);
        assert_eq!(RootTaper { collar: 0.0, ..t }.collar_distance([-0.02, 0.2, 0.0]), None);
    }
}
