//! The swimmer-in-channel mesh: a graded newest-vertex bisection background carved to the exact
//! geometry, with curved P2 boundary elements — what every CFD number of helisim sits on.
//!
//! Pipeline (docs/methods/meshing.md):
//!
//! 1. **Background.** The Kuhn triangulation of a grid of near-cubes (about `far` across) over
//!    the channel's bounding box, with grid planes at the inlet, the outlet, the body's rear face
//!    `x = 0` and the straight tail's tip `x = -L`, so these flat faces and their rims are
//!    resolved exactly. Bisection refines until the longest edge of every tetrahedron is at most
//!    `h(x) = min(h_tail + g d_tail, h_body + g d_body, h_wall + g d_wall, h_far)` at its
//!    centroid (`d_*` distances to the surfaces, `g` the grading).
//! 2. **Carving** ([`crate::carving`]) with the domain's signed distance: vertices near the
//!    surface snap onto it, remaining crossing edges are cut, the cut tetrahedra split.
//! 3. **Markers and curved P2.** Each boundary face gets the marker of the nearest surface at its
//!    centroid; each boundary edge's mid-node is projected onto the surface (or the crease) that
//!    both of its end vertices lie on.
//!
//! (The quality passes and the helical tube's shell follow, docs/methods/meshing.md.) A helical tube's
//! mesh outside the 8-165 degree targets is made again on the background lattice moved across
//! the channel by part of a cell ([`LATTICE_SHIFTS`]): where the tail crosses the lattice decides
//! the few elements that the quality passes cannot mend.

use std::time::Instant;

use rayon::prelude::*;

use crate::background::bisection::graded_grid_stretched;
use crate::carving::{carve, CarveStats, FeaturePlane, PlaneSide};
use crate::geometry::{SwimmerDomain, TailShape};
use crate::mesh::{markers, Marker, MeshError, MeshQuality, TetMesh};
use crate::quality::flips::{bounds_score, improve_topology, FlipStats};
use crate::quality::smoothing::{improve, AngleMeasure, SmoothStats};
use crate::shell::{Shell, ShellStats};

/// Element sizes (longest edge) and grading of the swimmer mesh.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshSizes {
    /// At the tail surface.
    pub tail: f64,
    /// At the body surface.
    pub body: f64,
    /// At the channel wall.
    pub wall: f64,
    /// Largest size (far from the swimmer); also sets the background grid (cells `far / sqrt 3`).
    pub far: f64,
    /// Growth of the size with the distance from a surface.
    pub grading: f64,
    /// At the tail's root (the centre of the body's rear face); `tail` unless a motion needs
    /// the root finer (the thesis' ALE ramp rises over `1/C = 0.05`).
    pub root: f64,
    /// Largest aspect ratio (length along x over width) of the far-field elements: beyond
    /// [`FAR_MARGIN`] channel radii from the swimmer the background cells grow along x, by
    /// [`FAR_GROWTH`] per cell, up to this many times their width (1 keeps them cubes, as the
    /// presets do: at 3, B3's Q* moves by -0.15 % and channel 2's U* by +0.2 %, an error the
    /// far field's cubes do not have; docs/methods/meshing.md).
    pub far_aspect: f64,
    /// The layered anisotropic shell around the helical tube ([`crate::shell`]; `None`: the
    /// isotropic mesh reaches the filament). With a shell, `tail` and `root` are the sizes the
    /// isotropic mesh would have at the filament; the offset tube gets them scaled by its radius
    /// over the filament's, which keeps the number of edges around.
    pub shell: Option<Shell>,
    /// The economy fill: with the shell, when the carved part's tetrahedra plus the shell's
    /// (three per prism) would exceed this many, the carved part's interior is refilled at its own
    /// sizes ([`crate::refill::refill_interior`]: 22-29 % fewer elements for U* +0.08..+0.17 %;
    /// docs/methods/meshing.md, "The economy fill"). `None`: never. The coarse and standard presets have
    /// [`REFILL_ABOVE`], the fine preset (the convergence studies' finest level) none.
    pub refill_above: Option<usize>,
    /// Elements (longest edges) across a gap narrower than [`NARROW_GAP`] between the swimmer
    /// and the wall: the size there is the gap's width over this number.
    pub gap_cells: f64,
}

/// The presets' [`MeshSizes::refill_above`]: the target of "about 120k tetrahedra" for the standard
/// preset. Only the four experiment-set robots with the longest tails (C6, D4, D6, D6*) pass it
/// at the standard preset, none at the coarse one.
pub const REFILL_ABOVE: usize = 120_000;

/// The smallest gap between the swimmer (body or tail) and the channel wall that the mesher
/// resolves within its targets at every preset, in length units. Case files with a smaller gap
/// are refused before meshing (`helisim check` names this number).
pub const MIN_WALL_GAP: f64 = 0.02;

/// The gap below which the size field resolves it: the thesis' configurations (gaps of 0.2 and
/// more) keep the meshes they were verified on.
pub const NARROW_GAP: f64 = 0.2;

/// The smallest element the gap term of the size field asks for.
const MIN_GAP_SIZE: f64 = 0.004;

/// Distance from the swimmer's ends, in channel radii, within which the background cells stay
/// cubes (the swimmer's disturbance of the Poiseuille flow decays like `exp(-4.47 x / R)`; one
/// radius gave the same results with long cells beyond).
pub const FAR_MARGIN: f64 = 3.0;

/// Shifts of the background lattice's y and z planes, in cells, for the helical tube's mesh: the
/// first mesh is made on the unshifted lattice, and if it misses the angle targets (8-165
/// degrees) it is made again on the lattice moved by the next shift, until one is within them;
/// if none is, the best is kept. Where the tail crosses the lattice decides the few elements the
/// quality passes cannot mend: off the axis 5 of the 88 phase meshes of the thesis robots missed
/// at the standard preset and 4 at the coarse one (docs/methods/meshing.md),
/// on the unshifted lattice. A mesh within the targets on its first lattice is the one made
/// before the retries existed.
pub const LATTICE_SHIFTS: [f64; 4] = [0.0, 0.5, 0.25, 0.75];

/// Growth of the background cells' length along x from one cell to the next beyond the margin.
pub const FAR_GROWTH: f64 = 1.25;

/// Named size sets; `coarse` and `fine` are `standard` scaled by 1.5 and 1/1.5 (all sizes but the
/// far-field cap), so that three presets form a refinement sequence with a fixed ratio.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Preset {
    /// Standard / 1.5 resolution.
    Coarse,
    /// The default.
    Standard,
    /// 1.5 x the standard resolution.
    Fine,
}

/// Ratio between consecutive presets.
pub const PRESET_RATIO: f64 = 1.5;

/// Prism layers of the helical tube's default shell ([`Shell::DEFAULT`]) at the coarse, standard
/// and fine presets. The layers are geometric in the radius, so the first one's thickness over
/// the filament radius, `ln 2 / J` in `ln r`, shrinks by 2 and then by 1.5 from one preset to the
/// next, as the element sizes do by 1.5: with the same layers at every preset the radial step
/// never shrinks and the presets converge to a limit of their own (B3, one layer at every preset:
/// U* 0.35 % above three layers' at the fine preset; docs/methods/meshing.md, "Layers that refine with
/// the preset"). The coarse preset keeps one layer: with two, its prisms are flat (their first
/// layer 0.021 thick against edges of 0.19 along the filament) and 50 of the 55 case files have
/// elements outside 8-165 degrees.
pub const SHELL_LAYERS: [usize; 3] = [1, 2, 3];

/// Grading of the meshes without the shell: the straight cylinder (the ALE method's reference
/// mesh), the sheared cylinder and the helical tube with `mesh.shell = false`. Their meshes were
/// verified at 0.8 (docs/methods/ale.md, docs/methods/meshing.md), and the helical tube's grading of 1.0
/// ([`MeshSizes::preset`]) was measured with the shell only.
pub const ISOTROPIC_GRADING: f64 = 0.8;

/// The standard preset of the helical tube ([`MeshSizes::preset`] says why these sizes).
const STANDARD: MeshSizes = MeshSizes {
    tail: 0.055,
    body: 0.25,
    wall: 1.0,
    far: 1.0,
    grading: 1.0,
    root: 0.055,
    far_aspect: 1.0,
    shell: Some(Shell::DEFAULT),
    refill_above: Some(REFILL_ABOVE),
    gap_cells: 2.0,
};

impl MeshSizes {
    /// Sizes of a preset for the helical tube, with its default shell ([`Shell::DEFAULT`], its
    /// layers by the preset, [`SHELL_LAYERS`]; the sheared cylinder takes the same sizes without
    /// it, [`MeshSizes::preset_for`]). `tail` and `root` are the isotropic mesh's sizes at the
    /// filament; the shell's offset tube takes them scaled (`shell: None` meshes isotropically
    /// down to the filament).
    ///
    /// The grading is 1.0 with the shell: against 0.8 its two layers cost B3 and D3 9 % fewer
    /// elements (B3 94 747 against 103 722 tetrahedra) for +0.08 % in U*, and 4 case files
    /// are above 120k tetrahedra instead of 9 (docs/methods/meshing.md,
    /// "Presets"). At 1.0 A4 off the axis kept a shell element of 7.24 degrees at the
    /// coarse preset on the first lattice; the lattice retry ([`LATTICE_SHIFTS`]) remakes it
    /// within the targets, and every case file and off-axis phase mesh is within them at both
    /// presets. The meshes without the shell keep [`ISOTROPIC_GRADING`].
    ///
    /// The standard tail size, 0.055, realises the same background level at the tail as 0.06,
    /// with which B3's U* is 0.75 % above its Richardson-extrapolated value (0.055: 2.17804e-2
    /// against 0.06's 2.17910e-2; the old 0.065 was 1.7 % above; docs/verification.md, "The
    /// swimmer's mesh convergence"). The bisection background realises sizes in discrete steps: its longest
    /// edges at the tail surface are 0.072, 0.051 and 0.036 at the coarse, standard and fine tail
    /// sizes, one step of `sqrt 2` apart, where 0.065 gave 0.0625, almost the coarse level. 0.055
    /// rather than 0.06: at 0.058-0.062 C1 and B4 off the axis keep elements of 7.4-7.6 and
    /// 165.8-166.4 degrees.
    pub fn preset(p: Preset) -> Self {
        Self::scaled(STANDARD, p)
    }

    /// Sizes of a preset for a tail form: the straight cylinder (the ALE method's reference
    /// mesh) keeps the standard tail size 0.065 with which the ALE method was verified
    /// (docs/methods/ale.md); at the helical tube's 0.055-0.062 its flat tip's rim, a crease, is carved
    /// into elements of 3.5 degrees.
    pub fn preset_for(p: Preset, tail: TailShape) -> Self {
        match tail {
            TailShape::Straight => Self::scaled(MeshSizes { tail: 0.065, root: 0.065, ..STANDARD }, p).without_shell(),
            TailShape::Helical => Self::preset(p),
            TailShape::Sheared => Self::preset(p).without_shell(),
        }
    }

    /// The same sizes meshed isotropically down to the filament: no shell, and the grading of
    /// the meshes without it ([`ISOTROPIC_GRADING`]).
    pub fn without_shell(self) -> Self {
        MeshSizes { shell: None, grading: ISOTROPIC_GRADING, refill_above: None, ..self }
    }

    /// `standard` scaled to a preset (all sizes but the far-field cap).
    fn scaled(standard: MeshSizes, p: Preset) -> Self {
        let (scale, layers) = match p {
            Preset::Coarse => (PRESET_RATIO, SHELL_LAYERS[0]),
            Preset::Standard => (1.0, SHELL_LAYERS[1]),
            Preset::Fine => (1.0 / PRESET_RATIO, SHELL_LAYERS[2]),
        };
        MeshSizes {
            tail: standard.tail * scale,
            body: standard.body * scale,
            wall: (standard.wall * scale).min(standard.far),
            far: standard.far,
            grading: standard.grading,
            root: standard.root * scale,
            far_aspect: standard.far_aspect,
            shell: standard.shell.map(|s| Shell { layers, ..s }),
            refill_above: if p == Preset::Fine { None } else { standard.refill_above },
            gap_cells: standard.gap_cells / scale,
        }
    }

    fn check(&self) -> Result<(), MeshError> {
        let ok = [self.tail, self.body, self.wall, self.far, self.grading, self.root, self.gap_cells]
            .iter()
            .all(|&v| v.is_finite() && v > 0.0);
        if ok
            && (1.0..=6.0).contains(&self.far_aspect)
            && self.tail <= self.far
            && self.body <= self.far
            && self.wall <= self.far
        {
            Ok(())
        } else {
            Err(MeshError::Parameter(format!(
                "mesh sizes must be positive with tail, body, wall <= far and far_aspect in 1..=6 (got {self:?})"
            )))
        }
    }
}

/// What the mesher measured: the numbers `helisim mesh` prints.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshReport {
    /// Element quality (counts, dihedral range and histogram, curved Jacobian).
    pub quality: MeshQuality,
    /// Taylor-Hood P2-P1 degrees of freedom: 3 velocity components per node, pressure per vertex.
    pub taylor_hood_dofs: usize,
    /// Mesh volume (curved) and the exact fluid volume.
    pub volume: (f64, f64),
    /// Tail area (curved) and exact.
    pub tail_area: (f64, f64),
    /// Body area (curved) and exact.
    pub body_area: (f64, f64),
    /// Mean boundary edge length on the tail, and the edges around the filament it implies.
    pub tail_edges_around: f64,
    /// Boundary edges whose end vertices share no surface (their mid-node stays straight).
    pub straight_boundary_edges: usize,
    /// Mid-nodes pulled towards (or onto) their chords because their element would have
    /// inverted.
    pub straightened_edges: usize,
    /// Tetrahedra with every edge on the boundary, split at their centroid
    /// ([`crate::carving::closed_elements`]).
    pub closed_split: usize,
    /// Carving counts.
    pub carve: CarveStats,
    /// Vertex relocations of the quality pass.
    pub smoothing: SmoothStats,
    /// Flips and edge removals of the topological pass ([`crate::quality::flips`]).
    pub flips: FlipStats,
    /// The economy fill of the carved part, if the mesh would have passed
    /// [`MeshSizes::refill_above`].
    pub refill: Option<crate::refill::RefillStats>,
    /// Whether a refilled mesh missed the angle targets and was remade without the refill (the
    /// count then passes the budget; the angles come first).
    pub refill_dropped: bool,
    /// The tail shell, if any.
    pub shell: Option<ShellStats>,
    /// The fraction of a cell by which the background lattice's y and z planes were moved: 0 for
    /// the first mesh, else the retry's shift ([`LATTICE_SHIFTS`]) whose mesh was kept.
    pub lattice_shift: f64,
    /// Wall time, seconds.
    pub seconds: f64,
}

/// The mesher's bounds on the geometry errors: fluid volume, tail area, body area (relative).
pub const GEOMETRY_TARGETS: [(&str, f64); 3] = [("volume", 3e-3), ("tail area", 5e-3), ("body area", 3e-3)];

impl MeshReport {
    /// Relative errors of volume, tail area, body area.
    pub fn errors(&self) -> [f64; 3] {
        [self.volume, self.tail_area, self.body_area].map(|(m, e)| (m - e) / e)
    }

    /// The mesher's targets this mesh misses, one line each: dihedral angles within
    /// [`crate::quality::flips::MIN_DIHEDRAL`]..[`crate::quality::flips::MAX_DIHEDRAL`] degrees, and the errors of
    /// [`GEOMETRY_TARGETS`]. The presets meet them on every thesis robot (docs/methods/meshing.md);
    /// explicit sizes need not (A2 with `mesh.shell_size = 1.3`: tail area +6.9e-3).
    pub fn target_misses(&self) -> Vec<String> {
        target_misses(&self.quality, self.errors())
    }
}

/// The targets a mesh of quality `q` and geometry errors `errors` (volume, tail area, body area;
/// relative) misses, one line each ([`MeshReport::target_misses`]).
pub fn target_misses(q: &MeshQuality, errors: [f64; 3]) -> Vec<String> {
    let (lo, hi) = (crate::quality::flips::MIN_DIHEDRAL, crate::quality::flips::MAX_DIHEDRAL);
    let mut misses = Vec::new();
    // The retry's measure (`swimmer_mesh`): below 1 exactly when an angle is outside.
    if bounds_score(q.min_dihedral, q.max_dihedral) < 1.0 {
        misses.push(format!("dihedral angles {:.2}..{:.2} degrees, target {lo}..{hi}", q.min_dihedral, q.max_dihedral));
    }
    for ((name, bound), e) in GEOMETRY_TARGETS.iter().zip(errors) {
        if e.abs() >= *bound || e.is_nan() {
            misses.push(format!("{name} error {e:+.2e}, target within {bound:.0e}"));
        }
    }
    misses
}

const TOL: f64 = 1e-8;

/// Surfaces of the domain, for membership and projection of boundary nodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Surface {
    Wall,
    Inlet,
    Outlet,
    RearFace,
    RimFillet,
    BodyCylinder,
    Nose,
    FrontFace,
    Tail,
    StraightTip,
}

struct Surfaces<'a> {
    d: &'a SwimmerDomain,
    x_in: f64,
    x_out: f64,
}

impl Surfaces<'_> {
    fn all(&self) -> [Surface; 10] {
        use Surface::*;
        [Wall, Inlet, Outlet, RearFace, RimFillet, BodyCylinder, Nose, FrontFace, Tail, StraightTip]
    }

    /// Distance of `p` from surface `s` (infinite where the surface does not exist or `p` is
    /// beyond its extent).
    fn distance(&self, s: Surface, p: [f64; 3]) -> f64 {
        let d = self.d;
        let a = d.body_radius;
        let c = d.cylinder_length;
        let rho = d.rim_radius;
        let r = p[1].hypot(p[2]);
        let inf = f64::INFINITY;
        match s {
            Surface::Wall => (p[1].hypot(p[2] - d.offset) - d.channel_radius).abs(),
            Surface::Inlet => (p[0] - self.x_in).abs(),
            Surface::Outlet => (p[0] - self.x_out).abs(),
            Surface::RearFace if r <= a - rho + TOL => p[0].abs(),
            Surface::RimFillet if rho > 0.0 && p[0] <= rho + TOL && r >= a - rho - TOL => {
                ((p[0] - rho).hypot(r - (a - rho)) - rho).abs()
            }
            Surface::BodyCylinder if p[0] >= rho - TOL && p[0] <= c + TOL => (r - a).abs(),
            Surface::Nose if d.hemisphere && p[0] >= c - TOL => ((p[0] - c).hypot(r) - a).abs(),
            Surface::FrontFace if !d.hemisphere && r <= a + TOL => (p[0] - c).abs(),
            Surface::Tail => match d.tail {
                TailShape::Helical => d.tail_distance(p).abs(),
                TailShape::Straight if p[0] >= -d.helix.length() - TOL => (r - d.filament_radius).abs(),
                TailShape::Straight => inf,
                TailShape::Sheared if p[0] >= -d.helix.length() - TOL && p[0] <= TOL => {
                    let c = d.helix.point(-p[0].clamp(-d.helix.length(), 0.0));
                    ((p[1] - c[1]).hypot(p[2] - c[2]) - d.filament_radius).abs()
                }
                TailShape::Sheared => inf,
            },
            Surface::StraightTip if d.tail == TailShape::Straight && r <= d.filament_radius + TOL => {
                (p[0] + d.helix.length()).abs()
            }
            Surface::StraightTip if d.tail == TailShape::Sheared => {
                let c = d.helix.point(d.helix.length());
                if (p[1] - c[1]).hypot(p[2] - c[2]) <= d.filament_radius + TOL {
                    (p[0] + d.helix.length()).abs()
                } else {
                    inf
                }
            }
            _ => inf,
        }
    }

    fn marker(s: Surface) -> Marker {
        match s {
            Surface::Wall => markers::WALL,
            Surface::Inlet => markers::INLET,
            Surface::Outlet => markers::OUTLET,
            Surface::RearFace | Surface::RimFillet | Surface::BodyCylinder | Surface::Nose | Surface::FrontFace => {
                markers::BODY
            }
            Surface::Tail | Surface::StraightTip => markers::TAIL,
        }
    }

    fn project(&self, s: Surface, p: [f64; 3]) -> [f64; 3] {
        let d = self.d;
        let radial = |p: [f64; 3], centre: [f64; 3], axis: Option<usize>, radius: f64| {
            let mut v = [p[0] - centre[0], p[1] - centre[1], p[2] - centre[2]];
            if let Some(k) = axis {
                v[k] = 0.0;
            }
            let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            if n == 0.0 {
                return p;
            }
            let mut q = [centre[0] + radius * v[0] / n, centre[1] + radius * v[1] / n, centre[2] + radius * v[2] / n];
            if let Some(k) = axis {
                q[k] = p[k];
            }
            q
        };
        match s {
            Surface::Wall => radial(p, [0.0, 0.0, d.offset], Some(0), d.channel_radius),
            Surface::Inlet => [self.x_in, p[1], p[2]],
            Surface::Outlet => [self.x_out, p[1], p[2]],
            Surface::RearFace => [0.0, p[1], p[2]],
            Surface::RimFillet => {
                // In the meridian plane of p, radially from the fillet's centre circle.
                let r = p[1].hypot(p[2]);
                let (a, rho) = (d.body_radius, d.rim_radius);
                let (dx, dr) = (p[0] - rho, r - (a - rho));
                let n = dx.hypot(dr);
                if n == 0.0 || r == 0.0 {
                    return p;
                }
                let r_new = a - rho + rho * dr / n;
                [rho + rho * dx / n, p[1] * r_new / r, p[2] * r_new / r]
            }
            Surface::BodyCylinder => radial(p, [0.0; 3], Some(0), d.body_radius),
            Surface::Nose => radial(p, [d.cylinder_length, 0.0, 0.0], None, d.body_radius),
            Surface::FrontFace => [d.cylinder_length, p[1], p[2]],
            Surface::Tail => match d.tail {
                TailShape::Helical => d.project_on_helical_tube(p),
                TailShape::Straight => radial(p, [0.0; 3], Some(0), d.filament_radius),
                TailShape::Sheared => {
                    let c = d.helix.point(-p[0].clamp(-d.helix.length(), 0.0));
                    radial(p, [p[0], c[1], c[2]], Some(0), d.filament_radius)
                }
            },
            Surface::StraightTip => [-d.helix.length(), p[1], p[2]],
        }
    }

    fn on(&self, p: [f64; 3]) -> Vec<Surface> {
        self.all().into_iter().filter(|&s| self.distance(s, p) < TOL).collect()
    }
}

/// The background grid's planes along x, with each cell's stretch (its length over the width
/// of the uniform cells next to it; 1 within the swimmer's neighbourhood).
struct XAxis {
    planes: Vec<f64>,
    stretch: Vec<f64>,
}

impl XAxis {
    fn stretch(&self, x: f64) -> f64 {
        let i = self.planes.partition_point(|&p| p <= x).clamp(1, self.planes.len() - 1);
        self.stretch[i - 1]
    }
}

/// Grid planes along x: cells of about `far / sqrt 3` between the swimmer's ends widened by
/// [`FAR_MARGIN`] channel radii, with planes at the rear face and the straight tail's tip; beyond,
/// towards the inlet and the outlet, cells growing by [`FAR_GROWTH`] up to `far_aspect` times
/// that length (shrunk together so that the last one ends at the channel's end).
fn x_axis(d: &SwimmerDomain, sizes: &MeshSizes, x_in: f64, x_out: f64, tip: f64) -> XAxis {
    let cell = sizes.far / 3f64.sqrt();
    let margin = FAR_MARGIN * d.channel_radius;
    // Less than a cell left beyond the margin stays in the uniform part (no sliver cells).
    let (near_in, near_out) = if sizes.far_aspect > 1.0 {
        let (a, b) = (tip - d.filament_radius - margin, d.body_length() + margin);
        (if a - x_in < cell { x_in } else { a }, if x_out - b < cell { x_out } else { b })
    } else {
        (x_in, x_out)
    };
    let mut breaks = vec![near_in, tip, 0.0, near_out];
    breaks.retain(|&x| x >= near_in && x <= near_out);
    breaks.dedup();
    let mut near = vec![near_in];
    for w in breaks.windows(2) {
        let n = ((w[1] - w[0]) / cell).round().max(1.0) as usize;
        near.extend((1..=n).map(|k| if k == n { w[1] } else { w[0] + (w[1] - w[0]) * k as f64 / n as f64 }));
    }
    // Widths of the cells beyond a near end, over `length`: `unit` times 1.25, 1.25^2, ... (capped
    // at `far_aspect`).
    let grown = |length: f64, unit: f64| -> Vec<f64> {
        if length <= 0.0 {
            return Vec::new();
        }
        let mut w = Vec::new();
        let (mut total, mut k) = (0.0, 1);
        while total < length {
            let next = unit * FAR_GROWTH.powi(k).min(sizes.far_aspect);
            w.push(next);
            total += next;
            k += 1;
        }
        // Shrink all to fit (never stretch beyond `far_aspect`).
        let scale = length / total;
        w.iter().map(|x| x * scale).collect()
    };
    let first = near[1] - near[0];
    let last = near[near.len() - 1] - near[near.len() - 2];
    let inlet = grown(near_in - x_in, first);
    let outlet = grown(x_out - near_out, last);
    // Cells from the inlet inwards (the largest first), the uniform ones, then outwards to the
    // outlet; the sums of the grown widths land on the near ends up to rounding, so those planes
    // are set exactly.
    let mut planes = vec![x_in];
    let mut stretch = Vec::new();
    for w in inlet.iter().rev() {
        planes.push(planes[planes.len() - 1] + w);
        stretch.push((w / first).max(1.0));
    }
    *planes.last_mut().unwrap() = near_in;
    planes.extend(&near[1..]);
    stretch.extend(std::iter::repeat_n(1.0, near.len() - 1));
    for w in &outlet {
        planes.push(planes[planes.len() - 1] + w);
        stretch.push((w / last).max(1.0));
    }
    *planes.last_mut().unwrap() = x_out;
    XAxis { planes, stretch }
}

/// Grid planes from `lo` to `hi` through 0 (the swimmer's axis), `w` apart, the outermost cell on
/// each side widened to the end (or a new one, if at least half a cell is left).
fn centred_planes(lo: f64, hi: f64, w: f64) -> Vec<f64> {
    let side = |end: f64| -> Vec<f64> {
        let n = (end.abs() / w).floor() as usize;
        let mut p: Vec<f64> = (1..=n).map(|k| end.signum() * k as f64 * w).collect();
        if end.abs() - n as f64 * w < 0.5 * w && !p.is_empty() {
            p.pop();
        }
        p.push(end);
        p
    };
    let mut planes: Vec<f64> = side(lo).into_iter().rev().collect();
    planes.push(0.0);
    planes.extend(side(hi));
    planes
}

/// Up to `rounds` rounds of topological moves (`improve_topology`), each followed by two smoothing
/// passes with the bound measure, until a round after the first makes no move: what smoothing
/// leaves are elements whose vertices are badly joined, not badly placed. The smoothing's moves
/// are added to `smoothing`; `debug` (the start time) prints each round.
fn rejoin_and_settle(
    mesh: &mut TetMesh,
    rounds: usize,
    smoothing: &mut SmoothStats,
    debug: Option<Instant>,
) -> FlipStats {
    let mut flips = FlipStats::default();
    for round in 0..rounds {
        let f = improve_topology(mesh, 1.25, 4);
        if round == 0 {
            flips.bad_before = f.bad_before;
        }
        flips.flips_23 += f.flips_23;
        flips.edge_removals += f.edge_removals;
        flips.bad_after = f.bad_after;
        if round > 0 && f.flips_23 + f.edge_removals == 0 {
            break;
        }
        if let Some(t0) = debug {
            log::debug!("round {round}: {f:?} {:.2} s", t0.elapsed().as_secs_f64());
        }
        let again = improve(mesh, 10.0, 2, AngleMeasure::TargetBounds);
        smoothing.moves += again.moves;
        smoothing.bad_after = again.bad_after;
    }
    flips
}

/// The quality pass of the carved mesh, again, on the mesh with the shell: the shell's vertices
/// off the filament (its middle layers, and the offset tube's, now interior) move and the
/// straight elements re-join as in [`carved_mesh`]'s steps 4-5, with the bound measure (the
/// shell's prisms are split for their angles, [`crate::shell`]; what is left is mostly where
/// the rays of neighbouring triangles diverge or converge).
fn polish_shell(mesh: &mut TetMesh, parts: &mut CarvedParts) {
    let s = improve(mesh, 10.0, 4, AngleMeasure::TargetBounds);
    parts.smoothing.moves += s.moves;
    parts.smoothing.bad_after = s.bad_after;
    let f = rejoin_and_settle(mesh, 4, &mut parts.smoothing, None);
    parts.flips.flips_23 += f.flips_23;
    parts.flips.edge_removals += f.edge_removals;
    parts.flips.bad_after = f.bad_after;
}

/// Slide the filament's vertices of the elements the shell's polish left below the targets
/// along the helical tube and its tip cap ([`crate::quality::smoothing::slide_on_surface`]; away from the
/// root's crease, two filament radii), then let the interior follow. Returns the number of
/// filament moves.
fn slide_on_filament(mesh: &mut TetMesh, d: &SwimmerDomain, parts: &mut CarvedParts) -> usize {
    let r = d.filament_radius;
    // Beyond the centre line's end the projection is radial from its end point: onto the tip's
    // hemispherical cap, which meets the tube without a crease, so the tip's vertices slide too.
    let movable = |p: [f64; 3]| d.closest_on_centre_line(p).0 > 2.0 * r;
    let project = |p: [f64; 3]| d.project_on_helical_tube(p);
    let surface =
        crate::quality::smoothing::SlidingSurface { marker: markers::TAIL, movable: &movable, project: &project };
    let slid = crate::quality::smoothing::slide_on_surface(mesh, &surface, 10.0, 4, AngleMeasure::TargetBounds);
    let s = improve(mesh, 10.0, 2, AngleMeasure::TargetBounds);
    parts.smoothing.moves += s.moves;
    parts.smoothing.bad_after = s.bad_after;
    slid.moves
}

/// Mesh the fluid domain of `d` with the given sizes.
pub fn swimmer_mesh(d: &SwimmerDomain, sizes: &MeshSizes) -> Result<(TetMesh, MeshReport), MeshError> {
    sizes.check()?;
    let t0 = Instant::now();
    // The helical tube's mesh is remade on a shifted lattice when it misses the angle targets
    // (`LATTICE_SHIFTS`); the first mesh within them is kept, else the best of all.
    let shifts: &[f64] = if d.tail == TailShape::Helical { &LATTICE_SHIFTS } else { &LATTICE_SHIFTS[..1] };
    // A refilled mesh outside them is first remade without the refill on the same lattice. The
    // economy fill's shapes next to the offset tube can leave the shell's prisms worse (D6 with a
    // shell of ratio 3: 5.96 degrees refilled, 10.00 without; docs/methods/meshing.md, "The economy
    // fill"), and the angles come before the count.
    let unrefilled = MeshSizes { refill_above: None, ..*sizes };
    let mut best: Option<(f64, f64, MeshQuality, TetMesh, CarvedParts, Option<ShellStats>)> = None;
    // Once dropped, the refill stays dropped for the shifted lattices too.
    let mut dropped = false;
    let mut refill_dropped = false;
    'shifts: for (k, &shift) in shifts.iter().enumerate() {
        loop {
            let built = mesh_on_lattice(d, if dropped { &unrefilled } else { sizes }, shift, t0);
            // A later attempt that fails outright leaves the earlier ones' best.
            let (mesh, parts, shell) = match built {
                Ok(b) => b,
                Err(e) if k == 0 && best.is_none() => return Err(e),
                Err(_) => continue 'shifts,
            };
            let q = mesh.quality();
            let score = bounds_score(q.min_dihedral, q.max_dihedral);
            let refilled = parts.refill.is_some();
            if best.as_ref().is_none_or(|b| score > b.0) {
                refill_dropped = dropped;
                best = Some((score, shift, q, mesh, parts, shell));
            }
            if score >= 1.0 {
                break 'shifts;
            }
            if !refilled {
                break;
            }
            dropped = true;
        }
    }
    let (_, lattice_shift, quality, mesh, parts, shell) =
        best.expect("the first attempt either meshes or returns its error");
    let edges_around = match shell {
        Some(s) => s.edges_around,
        None => 2.0 * std::f64::consts::PI * d.filament_radius / tail_edge_lengths(&mesh),
    };
    let report = MeshReport {
        taylor_hood_dofs: 3 * quality.nodes + quality.vertices,
        quality,
        volume: (mesh.volume(), d.fluid_volume()),
        tail_area: (mesh.area(markers::TAIL), d.tail_area()),
        body_area: (mesh.area(markers::BODY), d.body_area()),
        tail_edges_around: edges_around,
        straight_boundary_edges: parts.straight_edges,
        straightened_edges: parts.straightened,
        closed_split: parts.closed_split,
        carve: parts.carve,
        smoothing: parts.smoothing,
        flips: parts.flips,
        refill: parts.refill,
        refill_dropped,
        shell,
        lattice_shift,
        seconds: t0.elapsed().as_secs_f64(),
    };
    Ok((mesh, report))
}

/// One mesh of the swimmer on the background lattice with its y and z planes moved by `shift`
/// cells ([`LATTICE_SHIFTS`]): carved, with the shell if the sizes ask for it, checked.
fn mesh_on_lattice(
    d: &SwimmerDomain,
    sizes: &MeshSizes,
    shift: f64,
    t0: Instant,
) -> Result<(TetMesh, CarvedParts, Option<ShellStats>), MeshError> {
    let (mesh, parts, shell) = match sizes.shell {
        Some(shell) if d.tail == TailShape::Helical => {
            // The carved mesh outside the offset tube, at the tail size scaled by the radii (about
            // the same number of edges around) and by the shell's size factor; the root keeps the
            // filament's size, where the offset tube meets the rear face.
            let offset = crate::shell::offset_tube(d, shell)?;
            let outer_sizes = carved_part_sizes(&offset, sizes, d.filament_radius)?;
            let (outer, mut parts) = carved_mesh(&offset.domain, &outer_sizes, 3 * shell.layers, shift, t0)?;
            let (mesh, stats) = sweep_and_polish(&outer, &offset, d, shell.layers, &mut parts)?;
            (mesh, parts, Some(stats))
        }
        _ => {
            let (mesh, parts) = carved_mesh(d, &MeshSizes { refill_above: None, ..*sizes }, 0, shift, t0)?;
            (mesh, parts, None)
        }
    };
    mesh.check_jacobians()?;
    Ok((mesh, parts, shell))
}

/// The sizes of the carved part of a shelled mesh (the fluid outside `offset`'s tube): the tail
/// size scaled to the offset tube (about the same number of edges around), no shell of its own.
pub fn carved_part_sizes(
    offset: &crate::shell::OffsetTube,
    sizes: &MeshSizes,
    filament_radius: f64,
) -> Result<MeshSizes, MeshError> {
    let shell = sizes.shell.ok_or_else(|| MeshError::Parameter("the sizes have no shell".into()))?;
    let outer_tail = crate::shell::offset_tube_size(offset, shell, sizes.tail, filament_radius)?;
    Ok(MeshSizes { tail: outer_tail.min(sizes.far), shell: None, ..*sizes })
}

/// The shell swept onto `outer`, a mesh of `offset`'s domain with the offset tube marked
/// [`markers::TAIL`], and the passes that follow the sweep in [`swimmer_mesh`] (polish, filament
/// slides, straightening of inverted curved elements): the mesh of `d`'s fluid. Public for
/// experiments that bring the carved part from elsewhere (`examples/volume_fill.rs`).
pub fn shell_on_carved(
    outer: &TetMesh,
    offset: &crate::shell::OffsetTube,
    d: &SwimmerDomain,
    layers: usize,
) -> Result<(TetMesh, ShellStats), MeshError> {
    let mut parts = CarvedParts::default();
    let (mesh, stats) = sweep_and_polish(outer, offset, d, layers, &mut parts)?;
    mesh.check_jacobians()?;
    Ok((mesh, stats))
}

fn sweep_and_polish(
    outer: &TetMesh,
    offset: &crate::shell::OffsetTube,
    d: &SwimmerDomain,
    layers: usize,
    parts: &mut CarvedParts,
) -> Result<(TetMesh, ShellStats), MeshError> {
    let (mut mesh, mut stats) = crate::shell::add_shell(outer, offset, d, layers)?;
    polish_shell(&mut mesh, parts);
    stats.filament_slides = slide_on_filament(&mut mesh, d, parts);
    parts.straightened += straighten_inverted(&mut mesh);
    parts.closed_split += stats.closed_split;
    Ok((mesh, stats))
}

/// What the carving pipeline counted (the report's parts before the shell).
#[derive(Default)]
struct CarvedParts {
    straight_edges: usize,
    straightened: usize,
    closed_split: usize,
    carve: CarveStats,
    smoothing: SmoothStats,
    flips: FlipStats,
    refill: Option<crate::refill::RefillStats>,
}

/// The background, carving, curving and quality pipeline of the module docs.
fn carved_mesh(
    d: &SwimmerDomain,
    sizes: &MeshSizes,
    shell_tets_per_face: usize,
    shift: f64,
    t0: Instant,
) -> Result<(TetMesh, CarvedParts), MeshError> {
    let mid = d.mid_x();
    let (x_in, x_out) = (mid - 0.5 * d.channel_length, mid + 0.5 * d.channel_length);
    let cell = sizes.far / 3f64.sqrt();
    let tip = -d.helix.length();
    let xs = x_axis(d, sizes, x_in, x_out, tip);
    let rc = d.channel_radius;
    let n_yz = ((2.0 * rc) / cell).round().max(2.0) as usize;
    // Shifted (a retry, `LATTICE_SHIFTS`), the planes keep their spacing and one more cell
    // covers the channel: the carving cuts the wall wherever the planes lie.
    let ys: Vec<f64> = if shift == 0.0 {
        (0..=n_yz).map(|k| -rc + 2.0 * rc * k as f64 / n_yz as f64).collect()
    } else {
        let w = 2.0 * rc / n_yz as f64;
        (0..=n_yz + 1).map(|k| -rc + w * (k as f64 - 1.0 + shift)).collect()
    };
    // For the straight cylinder off the channel's axis the z planes still run through the
    // swimmer's axis, as the y planes do: a lattice that is not symmetric about the thin
    // cylinder carves it into rows of wide chords (B3 off the axis: tail area +1.3 %, against
    // -0.19 % with these planes). The helical tube, which winds through the lattice anyway, keeps
    // the planes of the channel: centred ones cost it 1-5 % more elements for changes within the
    // remeshing noise (docs/methods/meshing.md).
    let zs = if d.offset != 0.0 && d.tail == TailShape::Straight {
        centred_planes(d.offset - rc, d.offset + rc, ys[1] - ys[0])
    } else {
        ys.iter().map(|y| y + d.offset).collect()
    };
    // The shell's offset tube (the only tapered tail): elements along the centre line short
    // against its bends, or the prisms between normal rays that turn by more than about half a
    // radian fold on the inside of the bend (the D tails' root ramp, curvature radius 0.11).
    let bends: Option<Vec<f64>> = d.root_taper.map(|_| crate::shell::curvature_radii(&d.helix));
    let cap = (d.helix.point(d.helix.length()), d.tail_radius_at(d.helix.length()));
    let size = |p: [f64; 3]| {
        let g = sizes.grading;
        let (dt, s_tail) = d.tail_distance_and_parameter(p);
        let dt = dt.max(0.0);
        // The root: the tail's centre there, or the shell's offset tube's rim on the rear face,
        // which the shell's side faces start from. And the offset tube's tip cap, whose rays all
        // meet at its centre: a cap of few large chords sweeps flat prisms (B4: 0.00 degrees
        // before this size, in development).
        let d_root = match d.root_taper {
            Some(t) => p[0].hypot(p[1].hypot(p[2]) - t.root_radius),
            None => (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt(),
        };
        let h_cap = match d.root_taper {
            Some(_) => {
                let (c, rho) = cap;
                let to_cap = ((p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2) + (p[2] - c[2]).powi(2)).sqrt() - rho;
                crate::shell::CAP_SIZE * rho + g * to_cap.abs()
            }
            None => f64::INFINITY,
        };
        let h_tail = match &bends {
            Some(radii) if dt < 1.0 => {
                // The distance's own closest point where it searched for one.
                let s = s_tail.unwrap_or_else(|| d.closest_on_centre_line(p).0);
                let n = radii.len() - 1;
                let k = (s / d.helix.length() * n as f64).round() as usize;
                // The shell's thickness relative to its thickness beyond the root taper: the
                // prisms keep their proportions where the taper thins the shell (the D tails' is
                // 0.017 thick at the root; at the root's 0.055 its prisms split into elements of
                // 4.7-6.6 degrees, D2 and D3 9.1 and 9.9 with the scaling; docs/methods/meshing.md).
                let thinning = d
                    .root_taper
                    .map_or(1.0, |t| (d.tail_radius_at(s) - t.inner_radius) / (d.filament_radius - t.inner_radius));
                (sizes.tail * thinning).min(crate::shell::BEND_FRACTION * radii[k.min(n)])
            }
            _ => sizes.tail,
        };
        let db = d.body_distance(p).abs();
        let dw = (d.channel_radius - p[1].hypot(p[2] - d.offset)).abs();
        // The rear rim's fillet is the most curved part of the body: keep it fine.
        let d_rim = (p[0] - d.rim_radius).hypot(p[1].hypot(p[2]) - (d.body_radius - d.rim_radius)) - d.rim_radius;
        let d_rim = d_rim.abs();
        // A narrow gap between the swimmer and the wall: `db + dw` (or `dt + dw`) is the gap's
        // width at the points between them, which must hold GAP_CELLS elements across.
        let gap = (db + dw).min(dt + dw);
        // Beyond NARROW_GAP the term grows exponentially (by e every quarter of it), so that it
        // hands over to the surface sizes without a jump and leaves wider gaps alone.
        let h_gap =
            (gap / sizes.gap_cells).max(MIN_GAP_SIZE) * ((gap - NARROW_GAP).max(0.0) / (0.25 * NARROW_GAP)).exp();
        (h_tail + g * dt)
            .min(h_gap)
            .min(sizes.body + g * db)
            .min(sizes.wall + g * dw)
            .min(0.4 * sizes.body + g * d_rim)
            .min(sizes.root + g * d_root)
            .min(h_cap)
            .min(sizes.far)
    };
    let background = graded_grid_stretched([&xs.planes, &ys, &zs], size, |x| xs.stretch(x), 40);
    let debug = log::log_enabled!(log::Level::Debug);
    if debug {
        log::debug!("background {} tets {:.2} s", background.tets.len(), t0.elapsed().as_secs_f64());
    }
    // Flat faces that meet another surface at a crease stay flat (a sharp rear rim too); with a
    // rim fillet the rear face joins the body tangentially and its vertices may snap freely.
    let rear = (d.rim_radius == 0.0).then_some(0.0);
    let planes: Vec<FeaturePlane> = [x_in, x_out]
        .into_iter()
        .chain(rear)
        .chain((d.tail != TailShape::Helical).then_some(tip))
        .map(|value| FeaturePlane { axis: 0, value })
        .collect();

    // The grid ends at the inlet and outlet, so the carving sees an infinite channel: the ends
    // stay grid planes and the wall's rims are cut exactly.
    // The shell's offset tube meets the rear face at a crease: behind the face, the fluid is
    // that outside the tube alone (`carving::PlaneSide`).
    let phi_tail = |p: [f64; 3]| (p[1].hypot(p[2] - d.offset) - d.channel_radius).max(-d.tail_distance(p));
    let phi = |p: [f64; 3]| phi_tail(p).max(-d.body_distance(p));
    let side = d.root_taper.is_some().then_some(PlaneSide {
        plane: FeaturePlane { axis: 0, value: 0.0 },
        below: true,
        phi: &phi_tail,
    });
    let (mut carved, carve_stats) = carve(&background, phi, &planes, side, 0.3);
    if debug {
        log::debug!("carved: {carve_stats:?}");
    }
    // The economy fill, where the whole mesh would pass the budget: the carved part's tetrahedra
    // and the shell's, `shell_tets_per_face` over each triangle of the tail surface (here the
    // shell's offset tube).
    let refill = match sizes.refill_above {
        Some(most) if carved.tets.len() + shell_tets_per_face * faces_on_tail(&carved, d) > most => {
            let stats = crate::refill::refill_interior(&mut carved).map_err(MeshError::Parameter)?;
            if debug {
                log::debug!("refilled: {stats:?} {:.2} s", t0.elapsed().as_secs_f64());
            }
            Some(stats)
        }
        _ => None,
    };
    // A tetrahedron with all its nodes on the boundary can leave a pressure with no unknown
    // velocity to act on (see `closed_elements`): give each one an interior vertex.
    let closed_split = crate::carving::closed_elements::split_closed_tets(&mut carved);
    let surf = Surfaces { d, x_in, x_out };
    if log::log_enabled!(log::Level::Debug) {
        for t in carved
            .tets
            .iter()
            .filter(|t| crate::mesh::tet_volume(t.map(|i| carved.points[i as usize])).abs() < 1e-300)
            .take(3)
        {
            log::debug!(
                "zero-volume {t:?}: {:?}",
                t.map(|i| (carved.points[i as usize], phi(carved.points[i as usize])))
            );
        }
    }
    let mark = |f: [[f64; 3]; 3]| {
        let c = [0, 1, 2].map(|k| (f[0][k] + f[1][k] + f[2][k]) / 3.0);
        let s = surf.all().into_iter().min_by(|&a, &b| surf.distance(a, c).total_cmp(&surf.distance(b, c))).unwrap();
        Surfaces::marker(s)
    };
    // Edges left straight, keyed by their end points: `project` is called once per marker of an
    // edge's faces, and a crease edge has two.
    let straight = std::cell::RefCell::new(std::collections::HashSet::new());
    let project = |_: Marker, mid: [f64; 3], ends: [[f64; 3]; 2]| {
        let (a, b) = (surf.on(ends[0]), surf.on(ends[1]));
        let common: Vec<Surface> = a.iter().copied().filter(|s| b.contains(s)).collect();
        let mut p = mid;
        match common.len() {
            0 => {
                // Across a tangent junction (rear face - fillet - cylinder - nose) the ends lie on
                // neighbouring parts of one smooth surface: project onto the part nearest the
                // midpoint.
                let body = |s: &Surface| Surfaces::marker(*s) == markers::BODY;
                let near = a
                    .iter()
                    .chain(&b)
                    .copied()
                    .filter(body)
                    .min_by(|&x, &y| surf.distance(x, mid).total_cmp(&surf.distance(y, mid)));
                match near {
                    Some(s) if a.iter().any(body) && b.iter().any(body) => p = surf.project(s, p),
                    _ => {
                        straight.borrow_mut().insert([ends[0], ends[1]].map(|e| e.map(f64::to_bits)));
                    }
                }
            }
            1 => p = surf.project(common[0], p),
            _ => {
                // A crease: alternate projections (orthogonal surfaces converge at once).
                for _ in 0..20 {
                    for &s in &common {
                        p = surf.project(s, p);
                    }
                }
            }
        }
        p
    };
    let mut mesh = TetMesh::from_linear_unchecked(carved.points, carved.tets, mark, project)?;
    let flat = |m: &TetMesh| {
        (0..m.tets.len())
            .filter(|&t| {
                let x = m.tet_points(t);
                crate::mesh::dihedral_angles([x[0], x[1], x[2], x[3]]).iter().any(|&a| a < 1.0)
            })
            .count()
    };
    if debug {
        log::debug!("P2 {:.2} s, {} flat", t0.elapsed().as_secs_f64(), flat(&mesh));
    }
    crate::quality::smoothing::spread_curvature(&mut mesh, 2, 10);
    if debug {
        log::debug!("spread: {} flat", flat(&mesh));
    }
    let mut smoothing = improve(&mut mesh, SMOOTHING_TARGET, 4, AngleMeasure::Symmetric);
    if debug {
        log::debug!("improved: {} flat {:.2} s", flat(&mesh), t0.elapsed().as_secs_f64());
    }
    // Last resort where a face is too curved for its element: straighten that element's
    // boundary mid-nodes (counted in the report; the face is then a chord, not the surface).
    // Done before the topological pass too, so that the straightened elements can take part.
    let area_before = debug.then(|| mesh.area(markers::TAIL));
    let mut straightened = straighten_inverted(&mut mesh);
    if let Some(a) = area_before {
        log::debug!("pulled {straightened} mid-nodes: tail area {a:.6} -> {:.6}", mesh.area(markers::TAIL));
    }
    // What smoothing leaves are interior elements whose vertices are badly joined, not badly
    // placed: re-join them, then let the vertices settle into the new connectivity, now measuring
    // the angles against the 8..165 degree target so that a move cannot buy a small-angle gain
    // with a large angle beyond the bound (the symmetric measure above gets more elements
    // curved validly: measured on B3's sheared tail, -0.42 % tail area error against -0.73 %
    // with the bound measure throughout, before the smoothing ran in parallel; docs/methods/meshing.md).
    let flips = rejoin_and_settle(&mut mesh, 6, &mut smoothing, debug.then_some(t0));
    if debug {
        log::debug!("flipped: {flips:?} {:.2} s", t0.elapsed().as_secs_f64());
    }
    straightened += straighten_inverted(&mut mesh);
    if debug {
        log::debug!("smoothed {:.2} s", t0.elapsed().as_secs_f64());
        let mut boundary = vec![false; mesh.n_vertices];
        for f in &mesh.faces {
            for &v in &mesh.face_global_nodes(f)[..3] {
                boundary[v as usize] = true;
            }
        }
        let mut worst: Vec<(f64, usize)> = (0..mesh.tets.len())
            .map(|t| (crate::quality::smoothing::score(&mesh, t, AngleMeasure::Symmetric), t))
            .filter(|x| x.0 < 5.0)
            .collect();
        worst.sort_by(|a, b| a.0.total_cmp(&b.0));
        log::debug!("{} elements below 5", worst.len());
        for &(q, t) in worst.iter().take(12) {
            let x = mesh.tet_points(t);
            let on: Vec<Vec<Surface>> = x[..4].iter().map(|&p| surf.on(p)).collect();
            let b: Vec<bool> = mesh.tets[t][..4].iter().map(|&v| boundary[v as usize]).collect();
            let a = crate::mesh::dihedral_angles([x[0], x[1], x[2], x[3]]);
            log::debug!(
                "score {q:.2} at {:?} on {on:?} boundary {b:?} dihedral {:?}",
                x[0].map(|c| (c * 1000.0).round() / 1000.0),
                a.map(|v| v.round())
            );
        }
    }
    let parts = CarvedParts {
        straight_edges: straight.into_inner().len(),
        straightened,
        closed_split,
        carve: carve_stats,
        smoothing,
        flips,
        refill,
    };
    Ok((mesh, parts))
}

/// The boundary triangles of `m` whose vertices all lie on `d`'s tail surface.
fn faces_on_tail(m: &crate::background::bisection::LinearMesh, d: &SwimmerDomain) -> usize {
    let on_tail: Vec<bool> = m.points.iter().map(|&p| d.tail_distance(p).abs() < 1e-6).collect();
    m.boundary_faces().iter().filter(|f| f.iter().all(|&v| on_tail[v as usize])).count()
}

/// Score (degrees) below which the carved mesh's first smoothing moves an element's vertices.
const SMOOTHING_TARGET: f64 = 16.0;
/// Curved Jacobian ratio below which an element counts as (nearly) inverted.
const INVERTED_RATIO: f64 = 0.05;
/// Ratio an element pulled towards its chords must reach: `16 / 50 = 0.32`, where its Jacobian
/// term (`50 J`) of the quality score no longer holds it below the smoothing's target. Pulled
/// only to 0.1, the elements were the mesh's worst, and the smoothing and flips after the first
/// pull traded angles for them (C3 and B6 at the standard preset: 166 degrees; docs/methods/meshing.md,
/// "Pulled by bisection").
const PULLED_RATIO: f64 = SMOOTHING_TARGET / crate::quality::smoothing::JACOBIAN_WEIGHT;
/// Bisections of the pull factor: the last step is `1/256` of the way to the chord.
const PULL_BISECTIONS: usize = 8;

/// Pull the mid-nodes of each element whose curved Jacobian ratio is below [`INVERTED_RATIO`]
/// towards their chords, `m = c + f (m0 - c)` with `c` the chord's midpoint and `m0` the node's
/// position, by the largest `f` that [`PULL_BISECTIONS`] bisections of `[0, 1]` find with the
/// element's ratio at least [`PULLED_RATIO`] (`f = 0`, the chords, if none); repeated, as a
/// shared node moved can push a neighbour below. Returns the number of mid-nodes moved.
///
/// Why a bisection (and not `f = 1/2, 1/4, ...` and the first that
/// passes): the ratio climbs steeply as the nodes leave `f = 1`, so the halving overshot. The
/// elements of A2's coarse mesh off the axis reached ratios of 0.19-1.0 at `f = 1/2`, and their
/// pulls cost 2.8e-3 of the tail area (-2.3e-3 before them, -5.1e-3 after, over the target of 5e-3);
/// with the bisection they cost 2.2e-3 (-4.5e-3 after).
///
/// Why not straight onto the chord at once: a boundary edge is shared
/// by two boundary faces, and putting it on its chord for one element leaves the neighbouring
/// face with one straight edge beside curved ones. On a thin surface triangle whose curved edges
/// sag by more than its height, that face folds: the normal of its P2 map turns almost into the
/// surface, and the face counts much more area than it covers. B2 at the coarse preset: 434
/// mid-nodes on chords, tail area +1.37 %; pulled only as far as needed, +0.16 %.
fn straighten_inverted(mesh: &mut TetMesh) -> usize {
    let mut moved = std::collections::BTreeSet::new();
    for _ in 0..10 {
        let bad: Vec<usize> =
            (0..mesh.tets.len()).into_par_iter().filter(|&t| mesh.jacobian_ratios(t) < INVERTED_RATIO).collect();
        if bad.is_empty() {
            break;
        }
        for t in bad {
            let tet = mesh.tets[t];
            let start: [[f64; 3]; 6] = std::array::from_fn(|k| mesh.points[tet[4 + k] as usize]);
            let chord: [[f64; 3]; 6] = std::array::from_fn(|k| {
                let (a, b) = crate::p2::TET_EDGES[k];
                let (pa, pb) = (mesh.points[tet[a] as usize], mesh.points[tet[b] as usize]);
                [0, 1, 2].map(|i| 0.5 * (pa[i] + pb[i]))
            });
            let pull = |mesh: &mut TetMesh, f: f64| {
                for k in 0..6 {
                    mesh.points[tet[4 + k] as usize] = [0, 1, 2].map(|i| chord[k][i] + f * (start[k][i] - chord[k][i]));
                }
            };
            // `valid` is always a factor that passed (or the chords, which are straight).
            let (mut valid, mut invalid) = (0.0, 1.0);
            for _ in 0..PULL_BISECTIONS {
                let f = 0.5 * (valid + invalid);
                pull(mesh, f);
                if crate::mesh::jacobian_ratio(&mesh.tet_points(t)) >= PULLED_RATIO {
                    valid = f;
                } else {
                    invalid = f;
                }
            }
            pull(mesh, valid);
            moved.extend((0..6).filter(|&k| start[k] != chord[k]).map(|k| tet[4 + k]));
        }
        mesh.update_curved();
    }
    moved.len()
}

/// Mean length of the (straight) boundary edges on the tail.
fn tail_edge_lengths(m: &TetMesh) -> f64 {
    let mut edges = std::collections::BTreeSet::new();
    for f in m.faces.iter().filter(|f| f.marker == markers::TAIL) {
        let v = m.face_global_nodes(f);
        for (a, b) in [(v[0], v[1]), (v[1], v[2]), (v[0], v[2])] {
            edges.insert((a.min(b), a.max(b)));
        }
    }
    let total: f64 = edges
        .iter()
        .map(|&(a, b)| {
            let (p, q) = (m.points[a as usize], m.points[b as usize]);
            ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
        })
        .sum();
    total / edges.len().max(1) as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::TailShape;

    fn b3() -> SwimmerDomain {
        crate::geometry::tests::domain(0.2, 1.6, TailShape::Helical)
    }

    fn axis(far_aspect: f64) -> (XAxis, f64, f64) {
        let d = b3();
        let sizes = MeshSizes { far_aspect, ..MeshSizes::preset(Preset::Standard) };
        let mid = d.mid_x();
        let (x_in, x_out) = (mid - 25.0, mid + 25.0);
        (x_axis(&d, &sizes, x_in, x_out, -d.helix.length()), x_in, x_out)
    }

    /// One flat tetrahedron whose base face bulges towards its apex by `bulge`: the base edges'
    /// mid-nodes are lifted, the other edges straight.
    fn bulged_tet(bulge: f64) -> TetMesh {
        let points = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.3, 0.3, 0.1]];
        let base = |p: [f64; 3]| p[2] == 0.0;
        TetMesh::from_linear_unchecked(
            points,
            vec![[0, 1, 2, 3]],
            |v| if v.iter().all(|&p| base(p)) { markers::TAIL } else { markers::WALL },
            |_, mid, ends| if ends.iter().all(|&p| base(p)) { [mid[0], mid[1], bulge] } else { mid },
        )
        .unwrap()
    }

    /// The distinct tetrahedra that the segment from `a` to `b` passes through (sampled at
    /// 400 points; each point located by its barycentric coordinates in the vertices).
    fn tets_along(m: &TetMesh, a: [f64; 3], b: [f64; 3]) -> usize {
        let mut hit = std::collections::BTreeSet::new();
        for k in 1..400 {
            let t = k as f64 / 400.0;
            let p = [0, 1, 2].map(|i| a[i] + t * (b[i] - a[i]));
            for (e, tet) in m.tets.iter().enumerate() {
                let v = [0, 1, 2, 3].map(|j| m.points[tet[j] as usize]);
                let inside = (0..3).all(|i| v.iter().any(|q| q[i] <= p[i]) && v.iter().any(|q| q[i] >= p[i]));
                if !inside {
                    continue;
                }
                let m3 = nalgebra::Matrix3::from_fn(|r, c| v[c + 1][r] - v[0][r]);
                let rhs = nalgebra::Vector3::from_fn(|r, _| p[r] - v[0][r]);
                if let Some(l) = m3.lu().solve(&rhs) {
                    if l.min() >= -1e-12 && l.sum() <= 1.0 + 1e-12 {
                        hit.insert(e);
                    }
                }
            }
        }
        hit.len()
    }

    /// A body 0.11 from the wall (B3 0.9 off the axis of channel 1), where the size field without
    /// the gap term left one element across and missed the body area by 6.6 %: within every
    /// target, with elements across the gap all along the body.
    #[test]
    fn a_gap_to_the_wall_is_meshed_with_elements_across_it() {
        let d = SwimmerDomain { offset: 0.9, rim_radius: 0.08, ..b3() };
        let (mesh, report) = swimmer_mesh(&d, &MeshSizes::preset(Preset::Coarse)).unwrap();
        assert!(report.target_misses().is_empty(), "{:?}", report.target_misses());
        let (wall, body) = (d.offset - d.channel_radius, -d.body_radius);
        for x in [0.5, 1.6, 2.7] {
            let n = tets_along(&mesh, [x, 0.0, wall], [x, 0.0, body]);
            assert!(n >= 6, "x = {x}: {n} tetrahedra across the gap of {:.2}", body - wall);
        }
    }

    #[test]
    fn an_inverted_element_is_pulled_only_as_far_as_its_ratio_needs() {
        const BULGE: f64 = 0.038;
        let mut m = bulged_tet(BULGE);
        let lifted: Vec<usize> = (4..10).map(|k| m.tets[0][k] as usize).filter(|&n| m.points[n][2] == BULGE).collect();
        assert_eq!(lifted.len(), 3);
        assert!(m.jacobian_ratios(0) < INVERTED_RATIO, "the test needs an inverted element: {}", m.jacobian_ratios(0));
        // The largest fraction of the bulge that keeps the ratio at PULLED_RATIO, scanned
        // independently of the bisection.
        let ratio_at = |f: f64| bulged_tet(BULGE * f).jacobian_ratios(0);
        let largest = (0..=4096).map(|i| 1.0 - i as f64 / 4096.0).find(|&f| ratio_at(f) >= PULLED_RATIO).unwrap();
        assert!(largest > 0.6, "halving would overshoot here: {largest}");
        assert_eq!(straighten_inverted(&mut m), 3);
        let kept = m.points[lifted[0]][2] / BULGE;
        println!("kept {kept} of the bulge, {largest} possible");
        assert!(lifted.iter().all(|&n| (m.points[n][2] / BULGE - kept).abs() < 1e-12));
        assert!(m.jacobian_ratios(0) >= PULLED_RATIO);
        assert!(
            kept <= largest + 1e-12 && kept > largest - 1.0 / 128.0,
            "kept {kept} of the bulge, {largest} possible"
        );
    }

    #[test]
    fn far_cells_grow_along_x_only_away_from_the_swimmer() {
        let (a, x_in, x_out) = axis(3.0);
        let d = b3();
        assert_eq!((a.planes[0], *a.planes.last().unwrap()), (x_in, x_out));
        assert_eq!(a.stretch.len(), a.planes.len() - 1);
        assert!(a.planes.contains(&0.0) && a.planes.contains(&-4.8), "feature planes kept");
        let cell = 1.0 / 3f64.sqrt();
        let (near_in, near_out) = (-4.8 - 0.05 - FAR_MARGIN * 1.8, d.body_length() + FAR_MARGIN * 1.8);
        let mut widest: f64 = 0.0;
        for (k, w) in a.planes.windows(2).enumerate() {
            let width = w[1] - w[0];
            assert!(width > 0.0, "planes increase");
            if w[0] >= near_in - 1e-12 && w[1] <= near_out + 1e-12 {
                assert_eq!(a.stretch[k], 1.0, "cubes near the swimmer");
                assert!((width / cell - 1.0).abs() < 0.2, "near width {width}");
            } else {
                assert!(a.stretch[k] > 1.0 && a.stretch[k] <= 3.0 * (1.0 + 1e-9), "stretch {}", a.stretch[k]);
                assert!((a.stretch(0.5 * (w[0] + w[1])) - a.stretch[k]).abs() == 0.0);
            }
            widest = widest.max(a.stretch[k]);
        }
        // Long enough a channel reaches the full aspect ratio (up to the fitting scale).
        assert!(widest > 2.5, "widest stretch {widest}");
        // Neighbouring cells differ by at most the growth factor (and the fitting).
        for w in a.planes.windows(3) {
            let r = (w[2] - w[1]) / (w[1] - w[0]);
            assert!(r < 1.3 * FAR_GROWTH && r > 1.0 / (1.3 * FAR_GROWTH), "neighbour ratio {r}");
        }
    }

    #[test]
    fn a_short_channel_leaves_no_sliver_cells() {
        // B3 in a 19.9-long channel: 0.1 and 0.15 beyond the margins, less than a cell.
        let mut d = b3();
        d.channel_length = 19.9;
        let sizes = MeshSizes { far_aspect: 3.0, ..MeshSizes::preset(Preset::Standard) };
        let mid = d.mid_x();
        let a = x_axis(&d, &sizes, mid - 9.95, mid + 9.95, -d.helix.length());
        let narrowest = a.planes.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
        assert!(narrowest > 0.5 / 3f64.sqrt(), "narrowest cell {narrowest}: {:?}", a.planes);
    }

    #[test]
    fn far_aspect_one_keeps_the_uniform_grid() {
        let (a, x_in, x_out) = axis(1.0);
        assert!(a.stretch.iter().all(|&s| s == 1.0));
        assert_eq!((a.planes[0], *a.planes.last().unwrap()), (x_in, x_out));
        let (lo, hi) =
            a.planes.windows(2).map(|w| w[1] - w[0]).fold((f64::INFINITY, 0.0f64), |(l, h), w| (l.min(w), h.max(w)));
        assert!(hi / lo < 1.3, "uniform cells {lo}..{hi}");
    }
}
