//! The anisotropic shell around the helical tail: layers of prisms between the filament and an
//! offset tube, so that the elements next to the filament are small around it and long along it.
//!
//! An isotropic mesh spends most of its elements on the filament's surface layer (D6 at the
//! standard preset: 93.5k of its 204k tetrahedra lie within 0.1 of the tail), although along the
//! filament the flow varies on the scale of the helix, not of the radius. The shell keeps the
//! number of edges *around* the filament and stretches the elements *along* it by the ratio of
//! the radii.
//!
//! Status: **the helical tube's default** ([`Shell::DEFAULT`]: out to twice the
//! filament radius, in 1, 2 and 3 layers at the coarse, standard and fine presets,
//! [`crate::swimmer::SHELL_LAYERS`]; `mesh.shell = false` in a case file meshes isotropically).
//! On all 55 case files it meets the 8-165 degree targets at the standard and coarse presets
//! with every area within its target; at the standard preset it has 88k-162k tetrahedra
//! (105k-204k isotropic) and puts 9 of the 55 above 120k. With one layer at every preset (the
//! default for a day) it had 78k-138k, but the presets never refined its radial step, which
//! biased U* by about +0.5 % at the standard preset (docs/methods/meshing.md, "Layers that refine with
//! the preset"; the two-layer shell at ratio 3 and the measurements behind the shape: "The tail
//! shell", "One thin layer", "The default mesh").
//!
//! Construction:
//!
//! 1. The swimmer mesher meshes the fluid outside the **offset tube** of radius `rho(s)` around
//!    the same centre line ([`offset_tube`]: `rho = R r` away from the root, tapered towards
//!    the root so that `rho kappa <= 0.6` everywhere, `kappa` the centre line's curvature,
//!    [`RootTaper`]; it meets the rear face at a right angle, and the carving puts vertices on
//!    that crease, `carving::PlaneSide`). Its surface triangles are isotropic at the offset
//!    tube's size, which the root taper scales down with the shell's thickness.
//! 2. **Surface flips** (`flip_offset_surface`): the rays shrink the offset tube `R` times
//!    around the filament, so a triangle flat across it becomes a sliver on the filament; boundary
//!    2-2 flips of the offset mesh re-join such triangles (the offset tube is an interface, not
//!    a surface to resolve), and its vertices then slide along the tube to reshape the triangles
//!    that are still poor (`slide_on_offset_tube`).
//! 3. Every vertex `X` of that surface is mapped along its normal ray to the filament: with
//!    `c(s*)` the closest centre-line point, `n = (X - c) / |X - c|` and `d = |X - c|`, layer `j`
//!    of `J` lies at
//!
//!    ```text
//!    G(X, t) = c(s*) + n r (d / r)^(t / J),       t = j = 0..J,
//!    ```
//!
//!    geometric layers from the filament (`t = 0`, exactly on the tube of radius `r`) to `X`
//!    (`t = J`). On the body's rear plane the ray is taken in that plane (`s* = 0`), so the
//!    shell's side faces there are flat body faces, from the crease down to the filament's root.
//! 4. Each surface triangle sweeps `J` prisms, split into three tetrahedra each with the side
//!    diagonals chosen for the worst element (`split_prisms`, [`crate::shell::prism`]; the
//!    minimum-index rule is the start), so neighbouring prisms agree. Every mid-edge node is
//!    the image under `G` of its edge's parametric midpoint: a radial edge's at `t = j + 1/2`,
//!    an edge between two rays at the offset mesh's own mid-node of their surface edge. So the
//!    P2 elements follow the smooth map, the filament's nodes lie exactly on it and the outer
//!    layer matches the offset mesh node for node.
//! 5. The swimmer mesher then runs its smoothing and flips once more over the whole mesh
//!    (`swimmer::polish_shell`), and slides the filament's vertices of the elements still below
//!    the targets along the tube (`swimmer::slide_on_filament`,
//!    [`crate::quality::smoothing::slide_on_surface`]).

pub mod prism;

use std::collections::{BTreeMap, BTreeSet, HashMap};

use crate::geometry::{RootTaper, SwimmerDomain, TailShape};
use crate::mesh::{markers, Marker, MeshError, TetMesh};
use crate::p2::{TET_EDGES, TET_FACES};
use crate::shell::prism::PrismSplits;
use crate::vec3::{dot, sub};

/// Largest `rho kappa` of the offset tube: the normal rays of a curve cross at `1 / kappa`, and
/// the layers on the inside of a bend are compressed by `1 - rho kappa`.
pub const MAX_RHO_KAPPA: f64 = 0.6;

/// Longest edge at the offset tube's tip cap over the cap's radius.
pub const CAP_SIZE: f64 = 0.7;

/// Longest edge of the offset tube's elements over the centre line's curvature radius.
pub const BEND_FRACTION: f64 = 0.5;

/// Smallest gap between the offset tube's radius and the helix amplitude `B`, over `B`: within
/// it, the radius is set to `B (1 + AXIS_CLEARANCE)` where the turns allow it, else to
/// `B / (1 + AXIS_CLEARANCE)`. At `rho = B` the offset tube touches the
/// swimmer's axis along every turn, where the background lattice's y and z planes meet (they run
/// through the axis). Measured (A6 centred, amplitude 0.1, ratio 2 with one layer):
/// there the shell keeps elements of 4.28 degrees at the coarse preset and at the standard one
/// with `Shell::size` 1.2-1.3; at ratios 2.05 and 2.1 (`rho = 1.025 B, 1.05 B`), or with
/// amplitudes 0.095 and 0.105 at ratio 2 (`rho = 1.05 B, B / 1.05`), 9.0-10.6 degrees.
pub const AXIS_CLEARANCE: f64 = 0.05;

/// The layered shell's shape: outer radius over the filament radius, and the number of layers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shell {
    /// Offset tube radius over the filament radius, `R > 1` (away from the root taper).
    pub ratio: f64,
    /// Prism layers between the filament and the offset tube.
    pub layers: usize,
    /// The offset tube's tail size over `R h_tail`, `R` the radius ratio used (1: the default).
    /// At 1 the offset tube has more edges around than the isotropic mesh's filament at
    /// `h_tail` (standard preset: 11.5-13.0 against 10.6-11.2 on A6, B3, B6 centred
    /// and off the axis, C6, D3, D6; the cause is not isolated, the bisection's discrete sizes are
    /// a candidate); at 1.15, 10.5-11.9, and 2 instead of 6 of the 55 case files above 120k
    /// tetrahedra, but more elements outside the angle targets at the coarse preset
    /// (docs/methods/meshing.md, "The tail shell").
    pub size: f64,
}

impl Shell {
    /// The helical tube's default at the standard preset: two layers out to twice the filament
    /// radius, with the offset tube's elements 1.15 times the isotropic tail size scaled by the
    /// ratio. The presets refine the layers with the sizes
    /// ([`crate::swimmer::SHELL_LAYERS`]: one at the coarse preset, three at the fine one).
    ///
    /// Why two: the shell's radial step is the one size the presets did not refine while it had
    /// one layer at every preset, and it was the largest error of the standard mesh (B3: U* 0.48 %
    /// lower with two layers, 0.03 % lower again with three; docs/methods/meshing.md, "Layers that
    /// refine with the preset"). One layer at ratio 2 is what the coarse preset needs for its
    /// angles ("One thin layer": all 55 case files within 8-165 degrees, 5 of 55 with two).
    pub const DEFAULT: Shell = Shell { ratio: 2.0, layers: 2, size: 1.15 };
}

/// Samples of the centre line's curvature radius along it: [`CURVATURE_SAMPLES`] intervals of
/// the parameter, ends included.
pub fn curvature_radii(h: &crate::helix::Helix) -> Vec<f64> {
    let l = h.length();
    (0..=CURVATURE_SAMPLES).map(|k| h.curvature_radius(l * k as f64 / CURVATURE_SAMPLES as f64)).collect()
}

/// Intervals of [`curvature_radii`].
pub const CURVATURE_SAMPLES: usize = 2000;

/// Smallest radius ratio the shell is made with; below, the centre line bends too much for it.
pub const MIN_RATIO: f64 = 1.5;

/// Largest element size of the offset tube over its radius, `S R h_tail / (R r) = S h_tail / r`
/// (independent of the ratio). Measured (all 55 case files, ratio 2 and 1 layer): at
/// 1.9 (the coarse preset with [`Shell::size`] 1.15; ratio 3 as well) every mesh is valid; at
/// 2.15 (coarse, 1.3) the offset tube's bisection level is 0.204, about 3 elements around it,
/// and 12 of the 55 meshes fail with faces shared by three tetrahedra.
pub const MAX_SIZE_OVER_RADIUS: f64 = 2.0;

/// The largest [`Shell::size`] for the tail size `h_tail`: `S h_tail / r` at most
/// [`MAX_SIZE_OVER_RADIUS`].
pub fn largest_size_factor(h_tail: f64, filament_radius: f64) -> f64 {
    MAX_SIZE_OVER_RADIUS * filament_radius / h_tail
}

/// The offset tube's element size for the tail size `h_tail`, `S R h_tail` with `R` the ratio used
/// where the turns lowered it and the ratio asked for where the axis clearance raised it (a
/// tube moved 5 % outward with its elements 5 % longer moved the A robots' U* by up to +0.76 %,
/// docs/methods/meshing.md "The default mesh"), or an error where the size factor exceeds
/// [`largest_size_factor`].
pub fn offset_tube_size(
    offset: &OffsetTube,
    shell: Shell,
    h_tail: f64,
    filament_radius: f64,
) -> Result<f64, MeshError> {
    let most = largest_size_factor(h_tail, filament_radius);
    if shell.size > most {
        return Err(MeshError::Parameter(format!(
            "the tail shell's offset tube would have elements of more than {MAX_SIZE_OVER_RADIUS} times its radius: \
             its size factor {} must stay at most {most:.3} for the tail size {h_tail}",
            shell.size
        )));
    }
    Ok(h_tail * offset.ratio.min(shell.ratio) * shell.size)
}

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
    if !(shell.ratio > 1.0
        && shell.ratio.is_finite()
        && shell.layers >= 1
        && shell.size > 0.0
        && shell.size.is_finite())
    {
        return Err(MeshError::Parameter(format!(
            "the tail shell needs a radius ratio > 1, at least one layer and a positive size factor (got {shell:?})"
        )));
    }
    let width = match d.helix.envelope() {
        crate::helix::Envelope::Gaussian { width } => width,
        _ => 0.3,
    };
    let l = d.helix.length();
    let n = CURVATURE_SAMPLES;
    let kappa: Vec<f64> = curvature_radii(&d.helix).iter().map(|r| 1.0 / r).collect();
    // The offset tube of a ratio, and the largest `rho kappa` it reaches.
    let tube = |ratio: f64| {
        let outer = ratio * d.filament_radius;
        let root_radius = (MAX_RHO_KAPPA / kappa[0]).clamp(d.filament_radius, outer);
        let offset = SwimmerDomain {
            filament_radius: outer,
            root_taper: Some(RootTaper { root_radius, width, inner_radius: d.filament_radius }),
            ..d.clone()
        };
        let worst = kappa
            .iter()
            .enumerate()
            .map(|(k, &kap)| offset.tail_radius_at(l * k as f64 / n as f64) * kap)
            .fold(0.0, f64::max);
        (offset, worst)
    };
    let fits = |worst: f64| worst <= MAX_RHO_KAPPA + 1e-9;
    let mut ratio = shell.ratio;
    let mut current = tube(ratio);
    loop {
        let worst = current.1;
        if fits(worst) {
            break;
        }
        // rho scales with the ratio away from the root: one step lands close, a few more settle.
        ratio *= 0.995 * MAX_RHO_KAPPA / worst;
        if ratio < MIN_RATIO {
            return Err(MeshError::Parameter(format!(
                "the tail shell's offset tube would reach rho kappa = {worst:.3} > {MAX_RHO_KAPPA} on this centre \
                 line even at a radius ratio of {MIN_RATIO}: set mesh.shell = false"
            )));
        }
        current = tube(ratio);
    }
    // Off the swimmer's axis by a margin: outward where the turns allow it, else inward. (Inward
    // alone left A3 off the axis with elements of 7.50 degrees at the coarse preset.)
    let b = d.helix.amplitude();
    if (ratio * d.filament_radius - b).abs() < AXIS_CLEARANCE * b {
        let outward = b * (1.0 + AXIS_CLEARANCE) / d.filament_radius;
        let inward = b / (1.0 + AXIS_CLEARANCE) / d.filament_radius;
        let out = tube(outward);
        (ratio, current) = if fits(out.1) { (outward, out) } else { (inward, tube(inward)) };
        if ratio < MIN_RATIO {
            return Err(MeshError::Parameter(format!(
                "the tail shell's offset tube would touch the swimmer's axis (amplitude {b}) and cannot be moved \
                 off it within this centre line's bends above a radius ratio of {MIN_RATIO}: set mesh.shell = false"
            )));
        }
    }
    let (domain, rho_kappa) = current;
    Ok(OffsetTube { domain, ratio, rho_kappa })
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

/// The centre-line parameters `s` of the offset tube's triangles (marked [`markers::TAIL`] in `m`)
/// that face into the tube: a ray of a vertex leaves the triangle on the side away from its
/// element ([`transverse`] below 0). The prisms swept over such a triangle lie over its
/// neighbours' (each would be a positive element only once its vertices are reordered), so the
/// filament surface covers spots twice and the mesh, though every element is positive, is folded
/// (A2 with `mesh.shell_size = 1.3` before this test existed).
fn inward_faces(m: &TetMesh, d: &SwimmerDomain) -> Vec<f64> {
    m.faces
        .iter()
        .filter(|f| f.marker == markers::TAIL)
        .filter_map(|f| {
            let g = m.face_global_nodes(f);
            let t = &m.tets[f.tet as usize];
            let apex = t[..4].iter().copied().find(|v| !g[..3].contains(v)).expect("a face of its element");
            let corners = [g[0], g[1], g[2]].map(|n| m.points[n as usize]);
            let rays = corners.map(|p| Ray::through(d, p).n);
            (transverse(corners, m.points[apex as usize], rays) < 0.0).then(|| {
                let centroid = [0, 1, 2].map(|k| (corners[0][k] + corners[1][k] + corners[2][k]) / 3.0);
                d.closest_on_centre_line(centroid).0
            })
        })
        .collect()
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
    /// Prisms split otherwise than by the minimum-index rule.
    pub resplit: usize,
    /// Boundary 2-2 flips of the offset tube's triangles before the sweep.
    pub surface_flips: usize,
    /// Moves of the offset tube's vertices along it before the sweep.
    pub surface_slides: usize,
    /// Moves of the filament's vertices along it after the sweep (by the swimmer mesher, for the
    /// elements its quality pass left below the targets).
    pub filament_slides: usize,
    /// Largest `rho kappa` of the offset tube.
    pub rho_kappa: f64,
    /// The radius ratio used (the asked one, or lower where the tail's turns need it).
    pub ratio: f64,
    /// Edges around the filament: `2 pi` over the mean of (edge length / ray length) over the
    /// offset tube's edges, which the rays carry to the filament.
    pub edges_around: f64,
    /// Largest distance from the rear face of a vertex on the swept patch's rim: 0 when the
    /// shell reaches the face all round (a chamfered crease would leave it short).
    pub rim_gap: f64,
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
    let j_top = layers;
    let (flipped, surface_flips, surface_slides) = flip_offset_surface(outer, offset, d)?;
    let outer = &flipped;
    let folded = inward_faces(outer, d);
    if let Some(&s) = folded.first() {
        return Err(MeshError::FoldedShell { triangles: folded.len(), s });
    }
    // The offset tube's triangles that are swept, as (vertices, mid-nodes of edges 01, 12, 02).
    let swept = |f: &crate::mesh::BoundaryFace| f.marker == markers::TAIL;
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
    let prisms: Vec<[u32; 6]> = faces
        .iter()
        .flat_map(|f| {
            (0..j_top).map(move |j| {
                [node(f[0], j), node(f[1], j), node(f[2], j), node(f[0], j + 1), node(f[1], j + 1), node(f[2], j + 1)]
            })
        })
        .collect();
    let (lin, resplit) = split_prisms(&prisms, &points);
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
    if log::log_enabled!(log::Level::Debug) {
        print_worst(&tets, &points, |n| {
            let (v, j) = decode(n);
            (j, outer.points[v as usize])
        });
        let triangles: Vec<[[f64; 3]; 3]> =
            faces.iter().map(|f| [f[0], f[1], f[2]].map(|n| outer.points[n as usize])).collect();
        let ray_directions: Vec<[[f64; 3]; 3]> =
            faces.iter().map(|f| [f[0], f[1], f[2]].map(|n| rays[index[&n]].n)).collect();
        let apexes: Vec<[f64; 3]> = outer
            .faces
            .iter()
            .filter(|f| swept(f))
            .map(|f| {
                let g = outer.face_global_nodes(f);
                let t = &outer.tets[f.tet as usize];
                outer.points[t[..4].iter().copied().find(|v| !g[..3].contains(v)).expect("its element") as usize]
            })
            .collect();
        print_surface(&triangles, &apexes, &ray_directions);
    }
    // The swept patch's rim, the edges of one swept triangle: on the rear face where the carving
    // put the crease's vertices there.
    let mut uses: BTreeMap<(u32, u32), usize> = BTreeMap::new();
    for f in &faces {
        for (a, b) in [(f[0], f[1]), (f[1], f[2]), (f[0], f[2])] {
            *uses.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    let rim_gap = uses
        .iter()
        .filter(|e| *e.1 == 1)
        .flat_map(|(&(a, b), _)| [a, b])
        .map(|v| outer.points[v as usize][0].abs())
        .fold(0.0, f64::max);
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
        resplit,
        surface_flips,
        surface_slides,
        filament_slides: 0,
        triangles: faces.len(),
        tets: shell_tets,
        rho_kappa: offset.rho_kappa,
        ratio: offset.ratio,
        edges_around: 2.0 * std::f64::consts::PI / rel,
        rim_gap,
    };
    Ok((mesh, stats))
}

/// [`sweep_score`] of the swept triangle `t` (vertex ids) with the vertices' rays.
fn triangle_score(t: [u32; 3], apex: u32, points: &[[f64; 3]], ray_of: &HashMap<u32, Ray>, r: f64) -> f64 {
    let rays = t.map(|v| &ray_of[&v]);
    let corners = t.map(|v| points[v as usize]);
    sweep_score(corners, points[apex as usize], rays.map(|ray| ray.at(r, 0.0, 1)), rays.map(|ray| ray.n))
}

/// A swept triangle's fitness for the sweep, in degrees: the smaller of its image's smallest angle
/// on the filament (where the rays carry it, shrunk around the filament by the radius ratio) and
/// the smallest angle between its plane and its vertices' rays (a prism over a triangle whose
/// plane contains the rays is flat), negative where a ray crosses the plane towards the
/// triangle's element (`apex`, its fourth vertex in the offset mesh), i.e. where the triangle
/// faces into the tube: the prisms over such a triangle fold back over their neighbours.
fn sweep_score(corners: [[f64; 3]; 3], apex: [f64; 3], feet: [[f64; 3]; 3], rays: [[f64; 3]; 3]) -> f64 {
    smallest_angle(feet).min(transverse(corners, apex, rays).clamp(-1.0, 1.0).asin().to_degrees())
}

/// The smallest angle of a triangle, in degrees.
fn smallest_angle([a, b, c]: [[f64; 3]; 3]) -> f64 {
    let angle = |a: [f64; 3], b: [f64; 3], c: [f64; 3]| {
        let (u, v) = (sub(b, a), sub(c, a));
        (dot(u, v) / (dot(u, u) * dot(v, v)).sqrt()).clamp(-1.0, 1.0).acos().to_degrees()
    };
    angle(a, b, c).min(angle(b, c, a)).min(angle(c, a, b))
}

/// `min n . ray` over a triangle's vertices, `n` its unit normal turned towards `apex` (the
/// fourth vertex of its element, on the fluid's side): how transverse the rays are to it (0 when
/// its plane contains one), negative when a ray leaves the triangle on the side away from its
/// element, i.e. the triangle faces into the tube.
fn transverse(corners: [[f64; 3]; 3], apex: [f64; 3], rays: [[f64; 3]; 3]) -> f64 {
    let (u, v) = (sub(corners[1], corners[0]), sub(corners[2], corners[0]));
    let mut n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
    if dot(n, sub(apex, corners[0])) < 0.0 {
        n = n.map(|x| -x);
    }
    rays.iter().map(|&r| dot(n, r) / dot(n, n).sqrt()).fold(1.0, f64::min)
}

/// Swept triangles scoring at least this ([`sweep_score`], degrees) are left as they are.
const SWEEP_TARGET: f64 = 20.0;

/// Improve the offset tube's triangulation for the sweep by boundary 2-2 flips in the offset
/// mesh: two swept triangles `abc`, `abd` whose elements `abce`, `abde` are the only two around
/// the edge `ab` become `acd`, `bcd`, the elements `acde`, `bcde`. The offset tube is an interface
/// inside the fluid, not a surface to be resolved, so its triangles may leave it; what matters is
/// the prisms they sweep. The carving triangulates it isotropically at `R h_tail`, and the rays
/// shrink it `R` times around the filament, so a triangle that is flat across the filament
/// (an edge along it, the opposite vertex near that edge) becomes a sliver there (C1: filament
/// triangles of 178.5 degrees, elements of 1.2). A flip is made when it raises the worse
/// [`sweep_score`] of the pair by a degree or more and both new elements are positively oriented
/// with a quality ([`crate::quality::flips::quality`]) at least the smaller of the old ones' and 1 (8 and
/// 165 degrees); the new edge `cd` is straight. Passes until none is made (at most 8); then the
/// vertices slide along the tube ([`slide_on_offset_tube`]). Returns the mesh (renumbered), the
/// number of flips and the number of slides.
fn flip_offset_surface(
    outer: &TetMesh,
    offset: &OffsetTube,
    d: &SwimmerDomain,
) -> Result<(TetMesh, usize, usize), MeshError> {
    let mut points = outer.points.clone();
    let mut tets = outer.tets.clone();
    let r = d.filament_radius;
    // The swept faces by their sorted vertices, with their markers; the other boundary faces.
    // Each swept face's apex: the fourth vertex of its element, which tells the fluid's side.
    let mut swept: BTreeSet<[u32; 3]> = BTreeSet::new();
    let mut apex: HashMap<[u32; 3], u32> = HashMap::new();
    let mut others: Vec<([u32; 3], Marker)> = Vec::new();
    for f in &outer.faces {
        let g = outer.face_global_nodes(f);
        let mut key = [g[0], g[1], g[2]];
        if f.marker == markers::TAIL {
            key.sort_unstable();
            swept.insert(key);
            let t = &outer.tets[f.tet as usize];
            apex.insert(key, t[..4].iter().copied().find(|v| !key.contains(v)).expect("a face of its element"));
        } else {
            others.push((key, f.marker));
        }
    }
    // Rays of the swept vertices (the flips do not move them), and their feet on the filament.
    let mut ray_of: HashMap<u32, Ray> = HashMap::new();
    for key in &swept {
        for &v in key {
            ray_of.entry(v).or_insert_with(|| Ray::through(d, points[v as usize]));
        }
    }
    let score = |t: [u32; 3], e: u32, points: &[[f64; 3]]| triangle_score(t, e, points, &ray_of, r);
    let mut star: Vec<Vec<u32>> = vec![Vec::new(); points.len()];
    for (i, t) in tets.iter().enumerate() {
        for &v in &t[..4] {
            star[v as usize].push(i as u32);
        }
    }
    let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
    for t in &tets {
        for (e, &(a, b)) in TET_EDGES.iter().enumerate() {
            mid.insert((t[a].min(t[b]), t[a].max(t[b])), t[4 + e]);
        }
    }
    let sorted = |mut k: [u32; 3]| {
        k.sort_unstable();
        k
    };
    let tets_with = |star: &[Vec<u32>], vs: &[u32]| -> Vec<u32> {
        star[vs[0] as usize]
            .iter()
            .copied()
            .filter(|&t| vs[1..].iter().all(|v| star[*v as usize].contains(&t)))
            .collect()
    };
    let straight = |q: [u32; 4], points: &[[f64; 3]]| q.map(|v| points[v as usize]);
    let mut flips = 0;
    for _ in 0..8 {
        let mut made = 0;
        // The swept edges, each with its two triangles, worst pair first.
        let mut by_edge: BTreeMap<(u32, u32), Vec<u32>> = BTreeMap::new();
        for key in &swept {
            for (a, b) in [(key[0], key[1]), (key[1], key[2]), (key[0], key[2])] {
                by_edge.entry((a, b)).or_default().push(key[0] ^ key[1] ^ key[2] ^ a ^ b);
            }
        }
        let mut queue: Vec<(f64, (u32, u32))> = by_edge
            .iter()
            .filter(|(_, opp)| opp.len() == 2)
            .map(|(&(a, b), opp)| {
                let (c, dd) = (opp[0], opp[1]);
                let worst = score([a, b, c], apex[&sorted([a, b, c])], &points).min(score(
                    [a, b, dd],
                    apex[&sorted([a, b, dd])],
                    &points,
                ));
                (worst, (a, b))
            })
            .filter(|x| x.0 < SWEEP_TARGET)
            .collect();
        queue.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        for (_, (a, b)) in queue {
            let opp = &by_edge[&(a, b)];
            let (c, dd) = (opp[0], opp[1]);
            // Earlier flips in this pass may have changed the pair.
            if !swept.contains(&sorted([a, b, c])) || !swept.contains(&sorted([a, b, dd])) {
                continue;
            }
            let around = tets_with(&star, &[a, b]);
            if around.len() != 2 || mid.contains_key(&(c.min(dd), c.max(dd))) {
                continue;
            }
            let (t1, t2) = (around[0] as usize, around[1] as usize);
            let e1: Vec<u32> = tets[t1][..4].iter().copied().filter(|v| ![a, b, c, dd].contains(v)).collect();
            let e2: Vec<u32> = tets[t2][..4].iter().copied().filter(|v| ![a, b, c, dd].contains(v)).collect();
            if e1.len() != 1 || e1 != e2 {
                continue;
            }
            let e = e1[0];
            let before = score([a, b, c], e, &points).min(score([a, b, dd], e, &points));
            let after = score([a, c, dd], e, &points).min(score([b, c, dd], e, &points));
            if after < before + 1.0 {
                continue;
            }
            let old_quality = [t1, t2]
                .map(|t| {
                    let q = tets[t];
                    let x = straight([q[0], q[1], q[2], q[3]], &points);
                    crate::quality::flips::quality(x)
                })
                .into_iter()
                .fold(f64::INFINITY, f64::min);
            let orient = |mut q: [u32; 4]| {
                if crate::mesh::tet_volume(straight(q, &points)) < 0.0 {
                    q.swap(1, 2);
                }
                q
            };
            let (n1, n2) = (orient([a, c, dd, e]), orient([b, c, dd, e]));
            // a and b on opposite sides of c d e: the two new elements fill the old two.
            let side = |v: u32| crate::mesh::tet_volume(straight([c, dd, e, v], &points));
            if side(a) * side(b) >= 0.0 {
                continue;
            }
            let new_quality = crate::quality::flips::quality(straight(n1, &points))
                .min(crate::quality::flips::quality(straight(n2, &points)));
            if new_quality < old_quality.min(1.0) {
                continue;
            }
            let cd = (c.min(dd), c.max(dd));
            let (pc, pd) = (points[c as usize], points[dd as usize]);
            points.push([0, 1, 2].map(|k| 0.5 * (pc[k] + pd[k])));
            mid.insert(cd, (points.len() - 1) as u32);
            star.push(Vec::new());
            mid.remove(&(a.min(b), a.max(b)));
            for (slot, q) in [(t1, n1), (t2, n2)] {
                let mut full = [0u32; 10];
                full[..4].copy_from_slice(&q);
                for (k, &(u, v)) in TET_EDGES.iter().enumerate() {
                    full[4 + k] = mid[&(q[u].min(q[v]), q[u].max(q[v]))];
                }
                tets[slot] = full;
            }
            star[a as usize].retain(|&t| t as usize != t2);
            star[b as usize].retain(|&t| t as usize != t1);
            let (ta, tb) = (tets[t1][..4].to_vec(), tets[t2][..4].to_vec());
            for (slot, vs) in [(t1, ta), (t2, tb)] {
                for v in vs {
                    if !star[v as usize].contains(&(slot as u32)) {
                        star[v as usize].push(slot as u32);
                    }
                }
            }
            for old in [sorted([a, b, c]), sorted([a, b, dd])] {
                swept.remove(&old);
                apex.remove(&old);
            }
            for new in [sorted([a, c, dd]), sorted([b, c, dd])] {
                swept.insert(new);
                apex.insert(new, e);
            }
            made += 1;
        }
        flips += made;
        if made == 0 {
            break;
        }
    }
    let slid = slide_on_offset_tube(&mut points, &tets, &star, &mid, &swept, &apex, &mut ray_of, offset, d);
    let mut triangles = others;
    triangles.extend(swept.iter().map(|&k| (k, markers::TAIL)));
    Ok((TetMesh::from_quadratic_unchecked(points, tets, &triangles)?, flips, slid))
}

/// Slide the offset tube's vertices along it where that raises the worst [`sweep_score`] of their
/// triangles: a pattern search in the tangent plane (8 directions, steps of 0.3, 0.15 and 0.075
/// of the shortest edge), each trial projected back onto the tube, accepted if it raises the
/// vertex's worst triangle by half a degree and keeps its elements' [`crate::quality::flips::quality`] at
/// least the smaller of the old worst and 1. The rear plane's vertices stay (the crease). The
/// moved vertex's edges get their mid-nodes back: on the tube for swept edges, straight inside.
/// Returns the number of moves.
#[allow(clippy::too_many_arguments)]
fn slide_on_offset_tube(
    points: &mut [[f64; 3]],
    tets: &[[u32; 10]],
    star: &[Vec<u32>],
    mid: &HashMap<(u32, u32), u32>,
    swept: &BTreeSet<[u32; 3]>,
    apex: &HashMap<[u32; 3], u32>,
    ray_of: &mut HashMap<u32, Ray>,
    offset: &OffsetTube,
    d: &SwimmerDomain,
) -> usize {
    let r = d.filament_radius;
    let tube = &offset.domain;
    let project = |p: [f64; 3]| tube.project_on_helical_tube(p);
    // The crease: the tube's circle on the rear plane, about the root.
    let root = tube.helix.point(0.0);
    let rho_0 = tube.tail_radius_at(0.0);
    let on_crease = |p: [f64; 3]| {
        let (y, z) = (p[1] - root[1], p[2] - root[2]);
        let n = y.hypot(z);
        [0.0, root[1] + rho_0 * y / n, root[2] + rho_0 * z / n]
    };
    let mut fan: BTreeMap<u32, Vec<[u32; 3]>> = BTreeMap::new();
    for t in swept {
        for &v in t {
            fan.entry(v).or_default().push(*t);
        }
    }
    let swept_edge: BTreeSet<(u32, u32)> =
        swept.iter().flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[0], t[2])]).collect();
    let worst = |ts: &[[u32; 3]], points: &[[f64; 3]], ray_of: &HashMap<u32, Ray>| {
        ts.iter().map(|&t| triangle_score(t, apex[&t], points, ray_of, r)).fold(f64::INFINITY, f64::min)
    };
    let worst_tet = |v: u32, points: &[[f64; 3]]| {
        star[v as usize]
            .iter()
            .map(|&t| crate::quality::flips::quality([0, 1, 2, 3].map(|k| points[tets[t as usize][k] as usize])))
            .fold(f64::INFINITY, f64::min)
    };
    let mut moves = 0;
    for _ in 0..3 {
        let mut order: Vec<(f64, u32)> =
            fan.iter().map(|(&v, ts)| (worst(ts, points, ray_of), v)).filter(|x| x.0 < SWEEP_TARGET).collect();
        order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut made = 0;
        for (_, v) in order {
            let ts = &fan[&v];
            let here = points[v as usize];
            let old_score = worst(ts, points, ray_of);
            let floor = worst_tet(v, points).min(1.0);
            let shortest = ts
                .iter()
                .flat_map(|t| t.iter().filter(|&&w| w != v).map(|&w| sub(points[w as usize], here)))
                .map(|e| dot(e, e).sqrt())
                .fold(f64::INFINITY, f64::min);
            let crease = on_rear_plane(here);
            let n = ray_of[&v].n;
            let (t1, t2) = crate::mesh::tangent_basis(n);
            let mut best = (old_score + 0.5, None);
            for step in [0.3, 0.15, 0.075].map(|f| f * shortest) {
                // On the crease, along it only (its ray lies in the plane: n x e_x is the tangent).
                for k in 0..8 {
                    if crease && k % 4 != 0 {
                        continue;
                    }
                    let (sin, cos) = (std::f64::consts::FRAC_PI_4 * k as f64).sin_cos();
                    let dir = if crease {
                        crate::vec3::cross(n, [1.0, 0.0, 0.0]).map(|x| x * cos)
                    } else {
                        [0, 1, 2].map(|i| cos * t1[i] + sin * t2[i])
                    };
                    let trial_point = [0, 1, 2].map(|i| here[i] + step * dir[i]);
                    let q = if crease { on_crease(trial_point) } else { project(trial_point) };
                    points[v as usize] = q;
                    let ray = Ray::through(d, q);
                    let old_ray = ray_of.insert(v, ray);
                    let trial = worst(ts, points, ray_of);
                    if trial > best.0 && worst_tet(v, points) >= floor {
                        best = (trial, Some(q));
                    }
                    ray_of.insert(v, old_ray.unwrap());
                    points[v as usize] = here;
                }
            }
            if let (_, Some(q)) = best {
                points[v as usize] = q;
                ray_of.insert(v, Ray::through(d, q));
                for &t in &star[v as usize] {
                    let tv = tets[t as usize];
                    for &(a, b) in &TET_EDGES {
                        let (u, w) = (tv[a], tv[b]);
                        if u != v && w != v {
                            continue;
                        }
                        let key = (u.min(w), u.max(w));
                        let (pu, pw) = (points[u as usize], points[w as usize]);
                        let m = [0, 1, 2].map(|i| 0.5 * (pu[i] + pw[i]));
                        points[mid[&key] as usize] = match swept_edge.contains(&key) {
                            true if on_rear_plane(pu) && on_rear_plane(pw) => on_crease(m),
                            true => project(m),
                            false => m,
                        };
                    }
                }
                made += 1;
            }
        }
        moves += made;
        if made == 0 {
            break;
        }
    }
    moves
}

/// Prisms scoring below this ([`crate::quality::flips::quality`] of their worst tetrahedron: 2 is 16
/// degrees, or 150) have their side diagonals reconsidered.
const PRISM_TARGET: f64 = 2.0;

/// Passes over the prisms below [`PRISM_TARGET`].
const PRISM_PASSES: usize = 8;

/// Split the shell's `prisms` (node ids, bottom layer then top, the top vertex above the bottom
/// one) into tetrahedra, choosing each side quadrilateral's diagonal for the worst element of the
/// prisms that share it ([`crate::shell::prism`]: any acyclic choice is conforming). The minimum-index
/// rule is the start; a prism below [`PRISM_TARGET`] tries every other acyclic choice of its three
/// diagonals and keeps the one that most raises the worst score of the prisms sharing them (its
/// own and up to three neighbours). The sheared and twisted prisms near the root and in the
/// tighter turns are where the fixed rule makes flat elements that another split avoids
/// (docs/methods/meshing.md, "The tail shell").
fn split_prisms(prisms: &[[u32; 6]], points: &[[f64; 3]]) -> (Vec<[u32; 4]>, usize) {
    let splits = PrismSplits::new();
    // Quadrilateral k of a prism is keyed by its bottom edge's sorted node ids; its state is
    // whether the diagonal leaves the bottom node with the lower id.
    let quad_key = |p: &[u32; 6], k: usize| {
        let (a, b) = (p[k], p[(k + 1) % 3]);
        (a.min(b), a.max(b))
    };
    let mut state: BTreeMap<(u32, u32), bool> = BTreeMap::new();
    let mut sharing: BTreeMap<(u32, u32), Vec<usize>> = BTreeMap::new();
    for (i, p) in prisms.iter().enumerate() {
        for k in 0..3 {
            let key = quad_key(p, k);
            sharing.entry(key).or_default().push(i);
            state.entry(key).or_insert_with(|| {
                // The minimum-index rule: the diagonal leaves the quadrilateral's lowest node.
                let (lo, hi) = if p[k] == key.0 { (k, (k + 1) % 3) } else { ((k + 1) % 3, k) };
                let lowest = [p[lo], p[hi], p[lo + 3], p[hi + 3]].into_iter().min().expect("four nodes");
                lowest == p[lo] || lowest == p[hi + 3]
            });
        }
    }
    let rising = |p: &[u32; 6], state: &BTreeMap<(u32, u32), bool>| -> [bool; 3] {
        // Rising runs from the bottom of p[k]: the state's sense when p[k] is the lower id.
        std::array::from_fn(|k| {
            let key = quad_key(p, k);
            state[&key] == (p[k] == key.0)
        })
    };
    // The worst element's quality, -inf for a cyclic choice.
    let score = |p: &[u32; 6], rising: [bool; 3]| -> f64 {
        let Some(tets) = splits.tets(rising) else { return f64::NEG_INFINITY };
        let at = |t: &[usize; 4]| t.map(|i| points[p[i] as usize]);
        // The splits are oriented on a prism turning like the reference; a mirrored one flips all.
        let mirrored = tets.iter().map(|t| crate::mesh::tet_volume(at(t))).sum::<f64>() < 0.0;
        tets.iter()
            .map(|t| {
                let mut q = at(t);
                if mirrored {
                    q.swap(1, 2);
                }
                crate::quality::flips::quality(q)
            })
            .fold(f64::INFINITY, f64::min)
    };
    let mut scores: Vec<f64> = prisms.iter().map(|p| score(p, rising(p, &state))).collect();
    let rule = state.clone();
    for _ in 0..PRISM_PASSES {
        let mut changed = false;
        for i in 0..prisms.len() {
            if scores[i] >= PRISM_TARGET {
                continue;
            }
            let keys: [(u32, u32); 3] = std::array::from_fn(|k| quad_key(&prisms[i], k));
            let mut affected: Vec<usize> = keys.iter().flat_map(|key| sharing[key].iter().copied()).collect();
            affected.sort_unstable();
            affected.dedup();
            let current: [bool; 3] = keys.map(|key| state[&key]);
            let mut best = (affected.iter().map(|&o| scores[o]).fold(f64::INFINITY, f64::min) + 1e-4, None);
            for c in 0..8 {
                let choice: [bool; 3] = std::array::from_fn(|k| c & (1 << k) != 0);
                for (key, &v) in keys.iter().zip(&choice) {
                    state.insert(*key, v);
                }
                let s: Vec<f64> = affected.iter().map(|&o| score(&prisms[o], rising(&prisms[o], &state))).collect();
                let worst = s.iter().copied().fold(f64::INFINITY, f64::min);
                if choice != current && worst > best.0 {
                    best = (worst, Some((choice, s)));
                }
            }
            let choice = match best.1 {
                Some((choice, s)) => {
                    for (&o, v) in affected.iter().zip(s) {
                        scores[o] = v;
                    }
                    changed = true;
                    choice
                }
                None => current,
            };
            for (key, &v) in keys.iter().zip(&choice) {
                state.insert(*key, v);
            }
        }
        if !changed {
            break;
        }
    }
    let resplit = prisms.iter().filter(|p| rising(p, &state) != rising(p, &rule)).count();
    let tets = prisms
        .iter()
        .flat_map(|p| {
            let tets = splits.tets(rising(p, &state)).expect("only acyclic choices are kept");
            tets.iter().map(|t| t.map(|i| p[i])).collect::<Vec<_>>()
        })
        .collect();
    (tets, resplit)
}

/// Split each tetrahedron of `tets` whose six edges all lie on the boundary `triangles` into four
/// at its centroid, as [`crate::carving::closed_elements`] does for the carved mesh: at the root's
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

/// Debug output (`log` at the debug level, `helisim -v`): the shell's dihedral range and its worst elements, each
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
    log::debug!("shell: dihedral {lo:.2}..{hi:.2}, {} elements outside 8..165", bad.len());
    for &(score, i) in bad.iter().take(6) {
        let at: Vec<(usize, [f64; 3])> = tets[i][..4].iter().map(|&n| origin(n)).collect();
        log::debug!("  score {score:.2}: (layer, ray origin on the offset tube) {at:?}");
    }
}

/// Debug output (`log` at the debug level, `helisim -v`): the swept triangles of the offset tube by their smallest
/// angle, and by how transverse the rays are to them, `min n . ray` over their vertices (a prism
/// over a triangle whose plane contains the rays is flat; below 0 it folds).
fn print_surface(triangles: &[[[f64; 3]; 3]], apexes: &[[f64; 3]], rays: &[[[f64; 3]; 3]]) {
    let (mut by_angle, mut by_ray) = ([0usize; 4], [0usize; 5]);
    for ((&corners, &apex), &directions) in triangles.iter().zip(apexes).zip(rays) {
        let smallest = smallest_angle(corners);
        by_angle[[5.0, 10.0, 20.0].iter().filter(|&&bound| smallest >= bound).count()] += 1;
        let t = transverse(corners, apex, directions);
        by_ray[[0.2, 0.4, 0.6, 0.8].iter().filter(|&&bound| t >= bound).count()] += 1;
    }
    log::debug!("shell: offset-tube triangles by smallest angle (<5, 5-10, 10-20, >=20 degrees) {by_angle:?}");
    log::debug!("shell: ... by min |n . ray| (<0.2, 0.2-0.4, 0.4-0.6, 0.6-0.8, >=0.8) {by_ray:?}");
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::tests::domain;
    use crate::structured::split_prism;

    /// A fan of six prisms around an axis, its top turned by `twist` degrees and shrunk: the
    /// rule's fixed diagonals make flatter elements in some prisms than another choice would.
    fn twisted_fan(twist: f64) -> (Vec<[f64; 3]>, Vec<[u32; 6]>) {
        let n = 6;
        let ring = |z: f64, turn: f64, scale: f64| {
            let mut ps = vec![[0.0, 0.0, z]];
            ps.extend((0..n).map(|k| {
                let a = std::f64::consts::TAU * k as f64 / n as f64 + turn.to_radians();
                [scale * a.cos(), scale * a.sin(), z]
            }));
            ps
        };
        let mut points = ring(0.0, 0.0, 1.0);
        points.extend(ring(0.4, twist, 0.7));
        let top = (n + 1) as u32;
        let prisms =
            (0..n as u32).map(|k| [0, 1 + k, 1 + (k + 1) % 6, top, top + 1 + k, top + 1 + (k + 1) % 6]).collect();
        (points, prisms)
    }

    #[test]
    fn chosen_prism_splits_conform_and_beat_the_minimum_index_rule() {
        let (points, prisms) = twisted_fan(35.0);
        let worst = |tets: &[[u32; 4]]| {
            tets.iter()
                .map(|t| {
                    let mut x = t.map(|i| points[i as usize]);
                    if crate::mesh::tet_volume(x) < 0.0 {
                        x.swap(1, 2);
                    }
                    crate::quality::flips::quality(x)
                })
                .fold(f64::INFINITY, f64::min)
        };
        let rule: Vec<[u32; 4]> = prisms.iter().flat_map(|&p| split_prism(p)).collect();
        let (chosen, resplit) = split_prisms(&prisms, &points);
        println!(
            "twisted fan: worst quality {:.3} by the rule, {:.3} chosen ({resplit} of 6 prisms resplit)",
            worst(&rule),
            worst(&chosen)
        );
        assert_eq!(chosen.len(), 3 * prisms.len());
        assert!(resplit > 0, "the twisted fan kept the rule's splits");
        assert!(
            worst(&chosen) > worst(&rule) + 0.05,
            "worst quality {} against the rule's {}",
            worst(&chosen),
            worst(&rule)
        );
        // Conforming: every face is shared by two elements, or lies on the fan's boundary (the
        // bottom, the top, or an outer side quadrilateral: no axis vertex).
        let mut count: BTreeMap<[u32; 3], usize> = BTreeMap::new();
        for t in &chosen {
            for f in TET_FACES {
                let mut key = [t[f[0]], t[f[1]], t[f[2]]];
                key.sort_unstable();
                *count.entry(key).or_default() += 1;
            }
        }
        let top = 7;
        for (key, c) in count {
            let bottom = key.iter().all(|&v| v < top);
            let lid = key.iter().all(|&v| v >= top);
            let outer = !key.contains(&0) && !key.contains(&top);
            assert!(c == 2 || (c == 1 && (bottom || lid || outer)), "face {key:?} in {c} elements");
        }
        // An untwisted fan keeps the rule's split (nothing below the target to improve).
        let (points, prisms) = twisted_fan(0.0);
        assert_eq!(split_prisms(&prisms, &points).1, 0);
    }

    /// A triangle in `z = 0` with rays along `+z`: transverse (1) when its element lies above it,
    /// where the rays go, and -1 when the element lies below, so that the triangle faces into the
    /// tube; the unsigned measure could not tell the two apart. A tilted ray lowers both alike.
    #[test]
    fn a_triangle_facing_into_the_tube_scores_below_zero() {
        let corners = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let up = [[0.0, 0.0, 1.0]; 3];
        assert_eq!(transverse(corners, [0.2, 0.2, 1.0], up), 1.0);
        assert_eq!(transverse(corners, [0.2, 0.2, -1.0], up), -1.0);
        let tilted = [[0.0, 0.0, 1.0], [0.0, 0.6, 0.8], [0.0, 0.0, 1.0]];
        assert!((transverse(corners, [0.2, 0.2, 1.0], tilted) - 0.8).abs() < 1e-15);
        let feet = corners;
        assert!(sweep_score(corners, [0.2, 0.2, 1.0], feet, up) > 0.0);
        assert!(sweep_score(corners, [0.2, 0.2, -1.0], feet, up) < -89.0);
    }

    #[test]
    fn offset_tube_stays_within_the_bends_or_is_refused() {
        // B3 and D3: the root radius follows the root ramp's curvature radius (0.225 and 0.11).
        for (b, lambda, root) in [(0.2, 1.6, 0.6 * 0.225), (0.4, 1.6, 0.6 * 0.1125)] {
            let d = domain(b, lambda, TailShape::Helical);
            let OffsetTube { domain: o, ratio, rho_kappa } =
                offset_tube(&d, Shell { ratio: 3.0, layers: 3, size: 1.0 }).unwrap();
            assert_eq!(ratio, 3.0);
            assert!(rho_kappa <= MAX_RHO_KAPPA + 1e-9, "rho kappa {rho_kappa}");
            let t = o.root_taper.unwrap();
            assert!((t.root_radius / root - 1.0).abs() < 0.02, "root radius {} vs {root}", t.root_radius);
            assert!((o.tail_radius_at(4.8) - 0.15).abs() < 1e-12);
        }
        // D6's turns (curvature radius 0.44) take a ratio of 3; B6's (0.2 x 0.8 waves) need a
        // smaller one, which is what they get.
        let d6 = domain(0.4, 0.8, TailShape::Helical);
        assert_eq!(offset_tube(&d6, Shell { ratio: 3.0, layers: 3, size: 1.0 }).unwrap().ratio, 3.0);
        let OffsetTube { ratio, rho_kappa, .. } =
            offset_tube(&domain(0.2, 0.8, TailShape::Helical), Shell { ratio: 3.0, layers: 3, size: 1.0 }).unwrap();
        assert!((MIN_RATIO..3.0).contains(&ratio) && rho_kappa <= MAX_RHO_KAPPA + 1e-9, "{ratio} {rho_kappa}");
        assert!(rho_kappa > 0.95 * MAX_RHO_KAPPA, "lowered no further than needed: {rho_kappa}");
        // Only the helical tube has a shell.
        assert!(
            offset_tube(&domain(0.2, 1.6, TailShape::Straight), Shell { ratio: 3.0, layers: 3, size: 1.0 }).is_err()
        );
        // Nor a size factor that is not positive.
        let b3 = domain(0.2, 1.6, TailShape::Helical);
        assert!(offset_tube(&b3, Shell { ratio: 3.0, layers: 2, size: 0.0 }).is_err());
        assert!(offset_tube(&b3, Shell { ratio: 3.0, layers: 2, size: f64::NAN }).is_err());
    }

    #[test]
    fn offset_tube_keeps_off_the_swimmers_axis() {
        let shell = |ratio| Shell { ratio, layers: 1, size: 1.15 };
        let gap = |o: &OffsetTube, b: f64| (o.ratio * 0.05 - b).abs() / b;
        // A6 (amplitude 0.1): ratio 2 puts the offset tube on the axis; its turns allow it
        // outward, to `rho = 1.05 B`, and its elements keep the size of the ratio asked for.
        let a6 = domain(0.1, 0.8, TailShape::Helical);
        let o = offset_tube(&a6, shell(2.0)).unwrap();
        assert!((o.ratio - 2.1).abs() < 1e-12 && o.rho_kappa <= MAX_RHO_KAPPA, "{} {}", o.ratio, o.rho_kappa);
        let h = offset_tube_size(&o, shell(2.0), 0.055, 0.05).unwrap();
        assert!((h - 0.055 * 2.0 * 1.15).abs() < 1e-15, "offset tube size {h}");
        // Far enough already: left alone.
        assert_eq!(offset_tube(&a6, shell(2.2)).unwrap().ratio, 2.2);
        // Turns for which `rho = B` fits but `rho = 1.05 B` does not (`B kappa_max` in (0.6 / 1.05,
        // 0.6), found by a scan of the wavelength): the tube moves inward, its elements shrinking
        // with it.
        let kappa_max = |d: &SwimmerDomain| curvature_radii(&d.helix).iter().map(|r| 1.0 / r).fold(0.0, f64::max);
        let tight = (0..400)
            .map(|k| domain(0.1, 0.3 + 0.002 * k as f64, TailShape::Helical))
            .find(|d| (MAX_RHO_KAPPA / 1.05 + 0.005..MAX_RHO_KAPPA - 0.005).contains(&(0.1 * kappa_max(d))))
            .expect("a wavelength with B kappa_max just below 0.6");
        let o = offset_tube(&tight, shell(2.0)).unwrap();
        assert!((o.ratio - 2.0 / 1.05).abs() < 1e-12, "{} {}", o.ratio, gap(&o, 0.1));
        assert!(o.rho_kappa <= MAX_RHO_KAPPA + 1e-9, "{}", o.rho_kappa);
        let h = offset_tube_size(&o, shell(2.0), 0.055, 0.05).unwrap();
        assert!((h - 0.055 * o.ratio * 1.15).abs() < 1e-15, "offset tube size {h}");
        // B3 (amplitude 0.2) is far from it at any allowed ratio.
        assert_eq!(offset_tube(&domain(0.2, 1.6, TailShape::Helical), shell(2.0)).unwrap().ratio, 2.0);
    }
}
