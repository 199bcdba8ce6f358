//! Case files: one TOML file describes one run (fluid, channel, body, tail, placement, and the
//! settings of each model).
//!
//! Lengths are non-dimensional in the length unit `fluid.length_unit` (the thesis'
//! `D = 1 cm`); the fluid properties and the tail frequency are in SI. Every field, its default
//! and its allowed range are listed in `docs/reference/case-files.md`.
//!
//! Reading a case is two steps, both fallible with a [`CaseError`] that names the field, the
//! value and the allowed range: [`Case::from_toml_str`] parses (unknown keys are rejected, so a
//! typo never silently falls back to a default) and then [`Case::validate`] checks the ranges and
//! the geometry (the tail must not reach the channel wall, the body must fit in the channel).

pub mod checks;
pub mod schema;

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

pub use schema::Uses;

/// An error in a case file. Its `Display` is one line.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CaseError {
    /// The file could not be read.
    #[error("{path}: cannot read case file: {reason}")]
    Io {
        /// File path.
        path: String,
        /// OS error.
        reason: String,
    },
    /// Not valid TOML, an unknown key, a missing field or a wrong type.
    #[error("{path}: {location}field `{field}`: {reason}")]
    Parse {
        /// File path.
        path: String,
        /// `line L, column C: ` or empty.
        location: String,
        /// Dotted field path, e.g. `tail.amplitude`.
        field: String,
        /// What is wrong.
        reason: String,
    },
    /// A value outside its allowed range.
    #[error("{path}: field `{field}` = {value} is out of range: allowed {allowed}")]
    Range {
        /// File path.
        path: String,
        /// Dotted field path.
        field: String,
        /// The offending value, as written.
        value: String,
        /// The allowed range and why.
        allowed: String,
    },
}

impl CaseError {
    pub(crate) fn range(field: &str, value: impl std::fmt::Display, allowed: impl Into<String>) -> Self {
        CaseError::Range {
            path: String::new(),
            field: field.to_string(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }

    /// The same error, reported against `p` (a file, or where an overriding value came from).
    pub fn with_path(mut self, p: &str) -> Self {
        match &mut self {
            CaseError::Io { path, .. } | CaseError::Parse { path, .. } | CaseError::Range { path, .. } => {
                *path = p.to_string()
            }
        }
        self
    }
}

/// The thesis data set a case belongs to (for tables and comparisons).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CaseSet {
    /// Experiments in channel 1 (diameter 36 mm).
    Channel1Experiment,
    /// Experiments in channel 2 (diameter 24 mm).
    Channel2Experiment,
    /// COMSOL, swimmer on the axis of channel 1.
    Channel1Center,
    /// COMSOL, swimmer axis 0.4 off the axis of channel 1.
    Channel1Offcenter,
    /// COMSOL, swimmer on the axis of channel 2.
    Channel2Center,
    /// Anything else.
    Custom,
}

impl CaseSet {
    /// All thesis sets.
    pub const THESIS: [CaseSet; 5] = [
        CaseSet::Channel1Experiment,
        CaseSet::Channel2Experiment,
        CaseSet::Channel1Center,
        CaseSet::Channel1Offcenter,
        CaseSet::Channel2Center,
    ];

    /// The kebab-case name used in files and JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            CaseSet::Channel1Experiment => "channel1-experiment",
            CaseSet::Channel2Experiment => "channel2-experiment",
            CaseSet::Channel1Center => "channel1-center",
            CaseSet::Channel1Offcenter => "channel1-offcenter",
            CaseSet::Channel2Center => "channel2-center",
            CaseSet::Custom => "custom",
        }
    }

    /// Channel 1 or 2 of the thesis (`None` for custom cases).
    pub fn channel(self) -> Option<u8> {
        match self {
            CaseSet::Channel1Experiment | CaseSet::Channel1Center | CaseSet::Channel1Offcenter => Some(1),
            CaseSet::Channel2Experiment | CaseSet::Channel2Center => Some(2),
            CaseSet::Custom => None,
        }
    }
}

/// `[case]`: identification.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaseInfo {
    /// Robot name as the thesis writes it (`B3`, `B3*`).
    pub name: String,
    /// Data set.
    pub set: CaseSet,
    /// Free text.
    #[serde(skip_serializing_if = "String::is_empty")]
    pub notes: String,
}

/// `[fluid]`: fluid properties, tail frequency and the length unit (SI).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fluid {
    /// Density, kg/m^3.
    pub density: f64,
    /// Dynamic viscosity, Pa s.
    pub viscosity: f64,
    /// Tail rotation frequency in the lab frame, Hz (revolutions per second).
    pub frequency: f64,
    /// Length unit `D`, m.
    pub length_unit: f64,
}

/// `[channel]`: circular channel, axis along x, centred on the swimmer's mid-length.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Channel {
    /// Radius (length units).
    pub radius: f64,
    /// Length (length units).
    pub length: f64,
    /// The channel's ends: open (traction-free) or closed by no-slip lids.
    pub ends: Ends,
}

/// The ends of the channel (`channel.ends`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Ends {
    /// Traction-free: the swimmer pumps fluid through the channel.
    Open,
    /// No-slip lids: no net flow.
    Closed,
}

/// Shape of the body's front end.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Nose {
    /// Hemisphere of the body radius (the thesis' bullet).
    Hemisphere,
    /// Flat front face.
    Flat,
}

/// `[body]`: the bullet-shaped body, rear face at x = 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Body {
    /// Radius (length units).
    pub radius: f64,
    /// Length of the cylindrical part (length units).
    pub cylinder_length: f64,
    /// Front end.
    pub nose: Nose,
}

impl Body {
    /// Total length from the rear face to the nose tip.
    pub fn total_length(&self) -> f64 {
        self.cylinder_length
            + match self.nose {
                Nose::Hemisphere => self.radius,
                Nose::Flat => 0.0,
            }
    }
}

/// Amplitude envelope of the tail.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EnvelopeKind {
    /// `B (1 - exp(-C s))`, thesis eqs 3.9-3.10; `C = tail.envelope_rate`.
    Exponential,
    /// `B (1 - exp(-(s/s0)^2))`, smooth; `s0 = tail.envelope_width`.
    Gaussian,
    /// Constant amplitude.
    Uniform,
}

/// Helix handedness.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum HandednessKind {
    /// Left-handed (the thesis' robots).
    Left,
    /// Right-handed.
    Right,
}

/// `[tail]`: the helical tail.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tail {
    /// Maximum amplitude `B` (length units).
    pub amplitude: f64,
    /// Wavelength (pitch) `lambda` (length units).
    pub wavelength: f64,
    /// Length (length units): apparent (axial) or along the centre line, as `length_is` says.
    pub length: f64,
    /// How `length` is measured.
    pub length_is: LengthIs,
    /// Filament radius (length units).
    pub filament_radius: f64,
    /// Amplitude envelope.
    pub envelope: EnvelopeKind,
    /// `C` of the exponential envelope (1 / length unit). Default `100 / length`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub envelope_rate: Option<f64>,
    /// `s0` of the Gaussian envelope (length units). Default 0.3.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub envelope_width: Option<f64>,
    /// Handedness.
    pub handedness: HandednessKind,
    /// Phase angle of the helix at the root, degrees.
    pub phase_deg: f64,
}

/// How the tail's length is measured (`tail.length_is`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LengthIs {
    /// Along the axis (the thesis' "apparent length").
    Apparent,
    /// Along the centre line (the wire's length).
    Arc,
}

impl Tail {
    /// The apparent (axial) length of the tail: `length`, or with `length_is = "arc"` the axial
    /// length whose centre line is `length` long (by bisection; the envelope's default rate
    /// follows the apparent length, as the thesis' `C = 100 / L`).
    pub fn apparent_length(&self) -> f64 {
        if self.length_is == LengthIs::Apparent {
            return self.length;
        }
        let arc = |l: f64| {
            let mut t = self.clone();
            t.length = l;
            t.length_is = LengthIs::Apparent;
            let h = t.helix();
            let panels = 400;
            (0..panels)
                .map(|k| {
                    let (a, b) = (l * k as f64 / panels as f64, l * (k + 1) as f64 / panels as f64);
                    meshing::quadrature::gauss_legendre(a, b, 4, |s| h.derivative(s).norm())
                })
                .sum::<f64>()
        };
        let (mut lo, mut hi) = (0.0, self.length);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if arc(mid) < self.length {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }

    /// The exponential envelope constant `C` in use.
    pub fn envelope_rate(&self) -> f64 {
        self.envelope_rate.unwrap_or(100.0 / self.apparent_length())
    }
    /// The Gaussian ramp length `s0` in use.
    pub fn envelope_width(&self) -> f64 {
        self.envelope_width.unwrap_or(0.3)
    }
    /// The centre line as a [`meshing::Helix`].
    pub fn helix(&self) -> meshing::Helix {
        let envelope = match self.envelope {
            EnvelopeKind::Exponential => meshing::Envelope::Exponential { rate: self.envelope_rate() },
            EnvelopeKind::Gaussian => meshing::Envelope::Gaussian { width: self.envelope_width() },
            EnvelopeKind::Uniform => meshing::Envelope::Uniform,
        };
        let hand = match self.handedness {
            HandednessKind::Left => meshing::Handedness::Left,
            HandednessKind::Right => meshing::Handedness::Right,
        };
        meshing::Helix::new(
            self.amplitude,
            self.wavelength,
            self.apparent_length(),
            envelope,
            hand,
            self.phase_deg.to_radians(),
        )
        .expect("validated by Case::validate")
    }
}

/// `[placement]`: where the swimmer sits in the channel.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Placement {
    /// Distance of the swimmer axis from the channel axis, towards -z (length units).
    pub offset: f64,
    /// Distance of the swimmer's mid-length from the channel's middle, towards the outlet ahead
    /// of the nose (length units).
    pub axial: f64,
}

/// Which RFT model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RftVariant {
    /// The thesis' model as it was computed (see docs/methods/rft.md).
    Thesis,
    /// The physically consistent model.
    Corrected,
}

/// Which resistive coefficients.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Coefficients {
    /// Lighthill's slender-body coefficients (free space), thesis eqs 3.81-3.87.
    Lighthill,
    /// Lauga's wall coefficients, thesis eqs 3.88-3.89, averaged over a helix turn.
    Lauga,
}

/// Body drag model of the RFT.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BodyDrag {
    /// The thesis' tuned axial translation and rotation drags (`rft.lighthill` / `rft.lauga`).
    Tuned,
    /// Prolate spheroid of the body's radius and length (thesis eqs 3.55-3.56).
    Prolate,
}

/// Tuned body drags fitted by the thesis for one coefficient set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TunedDrag {
    /// Axial translation drag of the body, kg/s.
    pub axial_drag: f64,
    /// Axial rotation drag of the body, kg m^2/s.
    pub rotational_drag: f64,
}

/// `[rft.lighthill]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LighthillSettings {
    /// Tuned body drags used with Lighthill's coefficients.
    #[serde(flatten)]
    pub drag: TunedDrag,
    /// Viscosity used for Cn, Ct in the `thesis` variant, Pa s (the thesis' tabulated Cn, Ct
    /// imply 5.7494 Pa s). Default: `fluid.viscosity`. Ignored by the `corrected` variant.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thesis_viscosity: Option<f64>,
    /// Number of helix periods `c` of the integrals of eqs 3.84-3.85 (upper limit 2 pi c).
    pub periods: f64,
}

/// `[rft.lauga]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LaugaSettings {
    /// Tuned body drags used with Lauga's coefficients.
    #[serde(flatten)]
    pub drag: TunedDrag,
    /// Distance of the helix axis from the channel axis in the wall-distance average
    /// (length units).
    pub helix_axis_offset: f64,
}

/// `[rft]`: the resistive-force-theory model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RftSettings {
    /// Model variant.
    pub variant: RftVariant,
    /// Coefficients.
    pub coefficients: Coefficients,
    /// Body drag model.
    pub body_drag: BodyDrag,
    /// Viscosity at which the tuned drags were fitted, Pa s; the `corrected` variant scales the
    /// tuned drags by `fluid.viscosity / tuned_viscosity`.
    pub tuned_viscosity: f64,
    /// Lighthill settings.
    pub lighthill: LighthillSettings,
    /// Lauga settings.
    pub lauga: LaugaSettings,
    /// Duration of the trajectory integration, in tail revolutions.
    pub trajectory_revolutions: f64,
}

impl Default for RftSettings {
    fn default() -> Self {
        schema_default(SECTION_OF_RFTSETTINGS)
    }
}

/// Mesh resolution preset (used by the mesh generator).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MeshPreset {
    /// Coarse (convergence studies).
    Coarse,
    /// Standard.
    Standard,
    /// Fine (convergence studies).
    Fine,
}

/// Which form of the tail is meshed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TailForm {
    /// The true helical tube (quasi-steady solver).
    Helix,
    /// The thesis' straight reference cylinder (ALE method).
    Straight,
}

/// `[mesh]`: the finite-element mesh (read by the mesh generator).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshSettings {
    /// Resolution preset.
    pub preset: MeshPreset,
    /// Tail form.
    pub tail_form: TailForm,
    /// A gmsh MSH 4.1 mesh to use instead of meshing the case (resolved against the case file's
    /// folder when the case is loaded from a file).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    /// Radius of the fillet rounding the body's rear rim (length units; 0 = sharp). The mesher
    /// needs it: a sharp rim is chamfered by the local element size and leaves slivers.
    pub rim_fillet: f64,
    /// Explicit element size at the tail surface, replacing the preset's (length units).
    #[serde(default)]
    pub tail_size: Option<f64>,
    /// Explicit element size at the body surface.
    #[serde(default)]
    pub body_size: Option<f64>,
    /// Explicit element size at the channel wall.
    #[serde(default)]
    pub wall_size: Option<f64>,
    /// Explicit largest element size (far from the swimmer; also the background grid).
    #[serde(default)]
    pub far_size: Option<f64>,
    /// Explicit growth of the size with the distance from a surface (unset: the preset's, 1.0
    /// with the helical tube's shell and [`meshing::swimmer::ISOTROPIC_GRADING`], 0.8, without).
    #[serde(default)]
    pub grading: Option<f64>,
    /// Explicit largest aspect ratio of the far-field cells (long along x; 1 = cubes).
    #[serde(default)]
    pub far_aspect: Option<f64>,
    /// The anisotropic shell of prisms around the helical tube ([`meshing::shell`]): unset or
    /// `true` for the helical tube's default mesh, `false` for the isotropic mesh down to the
    /// filament. The straight and sheared cylinders take no shell (`true` with
    /// `tail_form = "straight"` is refused).
    #[serde(default)]
    pub shell: Option<bool>,
    /// The shell's outer radius over the filament radius (unset: [`meshing::shell::Shell::DEFAULT`]'s
    /// ratio).
    #[serde(default)]
    pub shell_ratio: Option<f64>,
    /// Prism layers of the shell (unset: the preset's, [`meshing::swimmer::SHELL_LAYERS`]).
    #[serde(default)]
    pub shell_layers: Option<usize>,
    /// The shell's offset tube's element size over `shell_ratio` times the tail size
    /// ([`meshing::shell::Shell::size`]).
    pub shell_size: f64,
    /// The economy fill ([`meshing::swimmer::MeshSizes::refill_above`]): with the shell, the
    /// carved part's interior is refilled at its own sizes when the mesh would have more
    /// tetrahedra than this. Unset: the preset's (120 000 at `coarse` and `standard`, none at
    /// `fine`), none once any explicit size is given (a convergence study by explicit sizes keeps
    /// one method); 0: never.
    #[serde(default)]
    pub refill_above: Option<usize>,
}

/// Allowed range of a non-zero `mesh.refill_above`.
pub const REFILL_ABOVE_RANGE: (usize, usize) = (10_000, 10_000_000);

/// Allowed range of `mesh.shell_ratio` (3 with 2 layers and 2 with one layer, the default, are
/// measured, docs/methods/meshing.md, "The tail shell"). Below
/// 2 the shell saves little (B6, lowered to 2.04 by its turns: 143k -> 138k tetrahedra); beyond
/// 3.5 the mesher would lower the ratio for most thesis tails anyway (`rho kappa <= 0.6`; B3 at
/// 4 reaches 0.65).
pub const SHELL_RATIO_RANGE: (f64, f64) = (2.0, 3.5);
/// Allowed range of `mesh.shell_layers`.
pub const SHELL_LAYERS_RANGE: (usize, usize) = (1, 6);
/// Allowed range of `mesh.shell_size` (with ratio 3, 1 and 1.15 are measured, and at 1.3 the
/// standard D6 shell has elements of 4.55 degrees; with ratio 2 and one layer, 1 to 1.3,
/// docs/methods/meshing.md). Narrowed further by the tail size: `shell_size h_tail` at most
/// [`meshing::shell::MAX_SIZE_OVER_RADIUS`] filament radii (1.21 at the coarse preset).
pub const SHELL_SIZE_RANGE: (f64, f64) = (0.8, 1.3);

/// Allowed ranges of the explicit mesh sizes `(field, lowest, highest)`. The lower ends keep a
/// mistyped size from asking for more memory than a workstation has (B3: 121k tetrahedra and
/// 4.2 GB at tail size 0.055, 181k and 8.7 GB at 0.035 with a double-precision factor; the
/// factor grows faster than the element count); the upper ends keep the filament and the body
/// resolved at all.
pub const MESH_SIZE_RANGES: [(&str, f64, f64); 6] = [
    ("mesh.tail_size", 0.02, 0.2),
    ("mesh.body_size", 0.05, 1.0),
    ("mesh.wall_size", 0.2, 4.0),
    ("mesh.far_size", 0.3, 4.0),
    ("mesh.grading", 0.2, 2.0),
    ("mesh.far_aspect", 1.0, 6.0),
];

impl MeshSettings {
    /// The explicit sizes, in the order of [`MESH_SIZE_RANGES`].
    pub fn explicit_sizes(&self) -> [Option<f64>; 6] {
        [self.tail_size, self.body_size, self.wall_size, self.far_size, self.grading, self.far_aspect]
    }

    /// The mesher's sizes for a tail form: the preset's ([`meshing::swimmer::MeshSizes::preset_for`]),
    /// with each explicit size in its place. The tail's root takes the tail size. A preset's
    /// wall size is capped by the far size; an explicit one must not exceed it
    /// ([`Case::validate`]).
    pub fn sizes(&self, tail: meshing::geometry::TailShape) -> meshing::swimmer::MeshSizes {
        use meshing::swimmer::{MeshSizes, Preset};
        let preset = match self.preset {
            MeshPreset::Coarse => Preset::Coarse,
            MeshPreset::Standard => Preset::Standard,
            MeshPreset::Fine => Preset::Fine,
        };
        let mut s = MeshSizes::preset_for(preset, tail);
        if !self.shell_wanted() {
            s = s.without_shell();
        }
        if let Some(t) = self.tail_size {
            s.tail = t;
            s.root = t;
        }
        s.body = self.body_size.unwrap_or(s.body);
        s.far = self.far_size.unwrap_or(s.far);
        s.wall = self.wall_size.unwrap_or(s.wall.min(s.far));
        s.grading = self.grading.unwrap_or(s.grading);
        s.far_aspect = self.far_aspect.unwrap_or(s.far_aspect);
        // The preset's shell (the helical tube's only), with each explicit setting in its place.
        s.shell = s.shell.map(|preset| meshing::shell::Shell {
            ratio: self.shell_ratio.unwrap_or(preset.ratio),
            layers: self.shell_layers.unwrap_or(preset.layers),
            size: self.shell_size,
        });
        s.refill_above = match self.refill_above {
            Some(0) => None,
            Some(n) => Some(n),
            None if self.explicit_sizes().iter().any(Option::is_some) => None,
            None => s.refill_above,
        };
        s
    }

    /// Whether the helical tube is meshed with the shell: unless `shell = false`, or the tail form
    /// is the straight cylinder and the shell was not asked for.
    fn shell_wanted(&self) -> bool {
        self.shell.unwrap_or(self.tail_form == TailForm::Helix || self.shell_ratio.is_some())
    }
}
impl Default for MeshSettings {
    fn default() -> Self {
        schema_default(SECTION_OF_MESHSETTINGS)
    }
}

/// Tail kinematics of the CFD model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TailModel {
    /// Rigid rotation of the helix about x (what the real wire does).
    RigidHelix,
    /// The thesis' straight cylinder displaced by a travelling wave.
    TravellingWave,
}

/// `[solver]`: the CFD solver (read by the finite-element commands).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverSettings {
    /// Tail kinematics.
    pub tail_model: TailModel,
    /// Tail phases per revolution for off-center cases.
    pub phases: u32,
    /// What `fluid.frequency` prescribes: the tail's rotation in the lab frame, or relative to the
    /// body (the motor's).
    pub tail_rate: TailRate,
    /// The degrees of freedom `run` balances.
    pub motion: Motion,
}

/// The degrees of freedom of `run`'s balance (`solver.motion`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Motion {
    /// The thesis' two: along and about the swimmer's axis.
    Axial,
    /// Those two, and beside them the swimmer free in all six (lateral velocities, tilting rates).
    Free,
}

/// The frame of the prescribed tail rate (`solver.tail_rate`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TailRate {
    /// The tail turns at `2 pi f` in the lab frame (what the experiments measured).
    Lab,
    /// The tail turns at `2 pi f` relative to the body (what the motor imposes).
    Relative,
}
impl Default for SolverSettings {
    fn default() -> Self {
        schema_default(SECTION_OF_SOLVERSETTINGS)
    }
}

/// How the ALE mesh moves the tail (`[ale] motion`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AleMotion {
    /// The thesis' model: a straight reference cylinder deformed by the travelling wave.
    Wave,
    /// The whole mesh turning with the tail (its form from `solver.tail_model`); off the channel
    /// axis with the radial map that keeps the wall in place (`ale::motion::WallMap`).
    RigidRotation,
}

/// `[ale]`: the transient ALE Navier–Stokes solver (`helisim ale`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AleSettings {
    /// Mesh motion.
    pub motion: AleMotion,
    /// Time steps per tail revolution (`dt = 1 / steps`, in units of the tail period).
    pub steps_per_revolution: u32,
    /// Tail revolutions to simulate from rest.
    pub revolutions: f64,
    /// Picard passes per step (1: the linearly implicit step with extrapolated convection).
    pub picard_iterations: u32,
    /// Relative velocity change that ends the Picard passes.
    pub picard_tolerance: f64,
    /// Relative residual at which GMRES ends a step's bordered solve.
    pub gmres_tolerance: f64,
    /// Steps between VTK snapshots (0: only the last step).
    pub snapshot_every: u32,
    /// Steps between checkpoints (unset: a quarter revolution).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub checkpoint_every: Option<u32>,
    /// Outer radius of the tail's y-z deformation envelope about the swimmer axis (default: the
    /// distance to the nearest wall, `channel.radius - placement.offset`).
    #[serde(default)]
    pub outer_radius: Option<f64>,
    /// Length beyond the tail's tip over which the deformation tapers to zero.
    pub tip_box: f64,
}
impl Default for AleSettings {
    fn default() -> Self {
        schema_default(SECTION_OF_ALESETTINGS)
    }
}

impl AleSettings {
    /// The y-z envelope's outer radius for `case`.
    pub fn outer_radius_of(&self, case: &Case) -> f64 {
        self.outer_radius.unwrap_or(case.channel.radius - case.placement.offset)
    }
}

/// `[dynamics]`: what moves the swimmer besides its tail, and the time steps of `helisim
/// trajectory`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DynamicsSettings {
    /// Gravitational acceleration towards -z, m/s^2.
    pub gravity: f64,
    /// Body density, kg/m^3 (`None`: the fluid's).
    pub body_density: Option<f64>,
    /// Tail density, kg/m^3 (`None`: the fluid's).
    pub tail_density: Option<f64>,
    /// The tail's sense of rotation.
    pub swimming: Swimming,
    /// Tail revolutions of a trajectory.
    pub revolutions: f64,
    /// Time steps per tail revolution.
    pub steps_per_revolution: u32,
}
/// Which way the tail turns (`dynamics.swimming`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Swimming {
    /// The sense that drives the swimmer nose first, the tail pushing (the thesis' robots).
    Pusher,
    /// The motor reversed: the swimmer goes tail first, the tail pulling.
    Puller,
}

impl Default for DynamicsSettings {
    fn default() -> Self {
        schema_default(SECTION_OF_DYNAMICSSETTINGS)
    }
}

/// `[output]`: what a CFD run writes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSettings {
    /// Write VTK files for ParaView.
    pub vtk: bool,
}
impl Default for OutputSettings {
    fn default() -> Self {
        schema_default(SECTION_OF_OUTPUTSETTINGS)
    }
}

/// One run: everything a command needs to know about a swimmer in a channel.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// Identification.
    pub case: CaseInfo,
    /// Fluid.
    pub fluid: Fluid,
    /// Channel.
    pub channel: Channel,
    /// Body.
    pub body: Body,
    /// Tail.
    pub tail: Tail,
    /// Placement.
    pub placement: Placement,
    /// Resistive force theory.
    pub rft: RftSettings,
    /// Mesh.
    pub mesh: MeshSettings,
    /// CFD solver.
    pub solver: SolverSettings,
    /// Transient ALE solver.
    pub ale: AleSettings,
    /// Dynamics of a trajectory.
    pub dynamics: DynamicsSettings,
    /// Output.
    pub output: OutputSettings,
}

/// The section of each settings struct, for its [`Default`] from the schema.
const SECTION_OF_RFTSETTINGS: &str = "rft";
const SECTION_OF_MESHSETTINGS: &str = "mesh";
const SECTION_OF_SOLVERSETTINGS: &str = "solver";
const SECTION_OF_ALESETTINGS: &str = "ale";
const SECTION_OF_OUTPUTSETTINGS: &str = "output";
const SECTION_OF_DYNAMICSSETTINGS: &str = "dynamics";

/// A settings section at the schema's defaults: the empty section, read as a case file would be.
fn schema_default<T: serde::de::DeserializeOwned>(section: &str) -> T {
    let mut t = toml::Table::new();
    for f in schema::FIELDS.iter().filter(|f| f.key.starts_with(section) && f.key[section.len()..].starts_with('.')) {
        if let Some(v) = f.default_value() {
            schema::set(&mut t, &f.key[section.len() + 1..], v);
        }
    }
    toml::Value::Table(t).try_into().expect("every settings section has a default for each required field")
}

impl Case {
    /// Parse a case from TOML text and validate it for every command; `path` only labels the
    /// errors.
    pub fn from_toml_str(text: &str, path: &str) -> Result<Self, CaseError> {
        Self::from_toml_str_for(text, path, Uses::ALL)
    }

    /// Parse a case from TOML text and validate what the commands `uses` read.
    pub fn from_toml_str_for(text: &str, path: &str, uses: Uses) -> Result<Self, CaseError> {
        let case = Self::parse(text, path)?;
        case.validate_for(uses).map_err(|e| e.with_path(path))?;
        Ok(case)
    }

    /// Parse a case from TOML text without range checks: the syntax, every key known to the
    /// schema, every section a table and every value of its field's type (the first problem is
    /// the error, naming the field). Missing fields take the schema's defaults.
    pub fn parse(text: &str, path: &str) -> Result<Self, CaseError> {
        let location = |span: Option<std::ops::Range<usize>>| {
            span.map(|sp| {
                let (line, col) = line_col(text, sp.start);
                format!("line {line}, column {col}: ")
            })
            .unwrap_or_default()
        };
        let doc: toml_edit::DocumentMut = text.parse().map_err(|e: toml_edit::TomlError| CaseError::Parse {
            path: path.to_string(),
            location: location(e.span()),
            field: "(syntax)".into(),
            reason: e.message().replace('\n', " ").trim().to_string(),
        })?;
        let table = schema::check_document(&doc).map_err(|e| CaseError::Parse {
            path: path.to_string(),
            location: location(e.span),
            field: e.field,
            reason: e.reason,
        })?;
        for f in schema::FIELDS.iter().filter(|f| f.default == schema::FieldDefault::Required) {
            if schema::lookup(&table, f.key).is_none() {
                return Err(CaseError::Parse {
                    path: path.to_string(),
                    location: String::new(),
                    field: f.key.to_string(),
                    reason: format!("missing field `{}` ({})", f.split().1, f.doc),
                });
            }
        }
        serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(|e| CaseError::Parse {
            path: path.to_string(),
            location: String::new(),
            field: e.path().to_string(),
            reason: e.into_inner().to_string().replace('\n', " ").trim().to_string(),
        })
    }

    /// Read, parse and validate a case file for every command.
    pub fn load(path: &Path) -> Result<Self, CaseError> {
        Self::load_for(path, Uses::ALL)
    }

    /// Read, parse and validate a case file for the commands `uses`. A relative `mesh.file` is
    /// taken relative to the case file's folder.
    pub fn load_for(path: &Path, uses: Uses) -> Result<Self, CaseError> {
        let p = path.display().to_string();
        let text =
            std::fs::read_to_string(path).map_err(|e| CaseError::Io { path: p.clone(), reason: e.to_string() })?;
        let mut case = Self::parse(&text, &p)?;
        if let Some(file) = &case.mesh.file {
            let f = Path::new(file);
            if f.is_relative() {
                let dir = path.parent().unwrap_or(Path::new(""));
                case.mesh.file = Some(dir.join(f).display().to_string());
            }
        }
        case.validate_for(uses).map_err(|e| e.with_path(&p))?;
        Ok(case)
    }

    /// Serialise to TOML.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a case always serialises")
    }

    /// The case as a TOML table (every field with a value).
    pub fn to_table(&self) -> toml::Table {
        toml::Table::try_from(self).expect("a case always serialises")
    }

    /// Check every field and rule, for every command.
    pub fn validate(&self) -> Result<(), CaseError> {
        self.validate_for(Uses::ALL)
    }

    /// Check the fields and rules that the commands `uses` read: each field's range
    /// ([`schema::FIELDS`]), then the rules across fields ([`checks::RULES`]).
    pub fn validate_for(&self, uses: Uses) -> Result<(), CaseError> {
        if let Some((field, value)) = schema::check_ranges(&self.to_table(), uses) {
            return Err(CaseError::range(field.key, value, field.range.describe()));
        }
        checks::check(self, uses)
    }

    /// Warnings about settings that hold for the thesis' channels only, when the channel is
    /// another: the RFT's tuned drags and Lauga's helix-axis offset were fitted to them.
    pub fn warnings_for(&self, uses: Uses) -> Vec<String> {
        let thesis_channel = [1.8, 1.2].contains(&self.channel.radius);
        if !uses.meets(Uses::RFT) || thesis_channel {
            return Vec::new();
        }
        vec![format!(
            "{}: channel.radius = {} is not one of the thesis' channels (1.8, 1.2), but rft.lighthill.axial_drag, \
             rotational_drag, rft.lauga.axial_drag, rotational_drag and helix_axis_offset are fitted to them",
            self.case.name,
            schema::fmt_num(self.channel.radius)
        )]
    }

    /// The case with the field `key` (a dotted schema key) set to `value`, written as in a case
    /// file (`0.25`, `"coarse"`); type-checked by the schema, not range-checked (call
    /// [`Case::validate_for`]). `origin` labels the errors (`--vary`, `command line`).
    pub fn with_field(&self, key: &str, value: &str, origin: &str) -> Result<Case, CaseError> {
        let doc = format!("{} = {value}\n", key.rsplit('.').next().unwrap_or(key));
        let (section, _) = key.rsplit_once('.').unwrap_or(("", key));
        let text = if section.is_empty() { doc } else { format!("[{section}]\n{doc}") };
        let parse_err = |field: &str, reason: String| CaseError::Parse {
            path: origin.to_string(),
            location: String::new(),
            field: field.to_string(),
            reason,
        };
        if schema::field(key).is_none() {
            return Err(parse_err(key, "not a case-file field (`helisim fields` lists them)".into()));
        }
        let one: toml_edit::DocumentMut = text.parse().map_err(|e: toml_edit::TomlError| {
            parse_err(key, format!("`{value}` is not a TOML value: {}", e.message().trim()))
        })?;
        let checked = schema::check_document(&one).map_err(|e| parse_err(&e.field, e.reason))?;
        let v = schema::lookup(&checked, key).cloned().ok_or_else(|| parse_err(key, "no value".into()))?;
        let mut table = self.to_table();
        schema::set(&mut table, key, v);
        serde_path_to_error::deserialize(toml::Value::Table(table))
            .map_err(|e| parse_err(&e.path().to_string(), e.into_inner().to_string()))
    }

    /// The Reynolds number `rho f D^2 / mu` of the tail's rotation.
    pub fn reynolds_number(&self) -> f64 {
        self.fluid.density * self.fluid.frequency * self.fluid.length_unit.powi(2) / self.fluid.viscosity
    }

    /// The thesis name of the robot, e.g. `B3*`.
    pub fn name(&self) -> &str {
        &self.case.name
    }
}

fn line_col(text: &str, byte: usize) -> (usize, usize) {
    let before = &text[..byte.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// Every `.toml` file named by `inputs` (files as they are, folders recursively), sorted within
/// each folder so that runs are deterministic.
pub fn collect_case_files(inputs: &[PathBuf]) -> Result<Vec<PathBuf>, CaseError> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) -> Result<(), CaseError> {
        let io = |e: std::io::Error| CaseError::Io { path: dir.display().to_string(), reason: e.to_string() };
        let mut entries: Vec<PathBuf> =
            std::fs::read_dir(dir).map_err(io)?.filter_map(|e| e.ok().map(|e| e.path())).collect();
        entries.sort();
        for p in entries {
            if p.is_dir() {
                // Reference data and outputs are not cases.
                if p.file_name().is_some_and(|n| n == "reference") {
                    continue;
                }
                walk(&p, out)?;
            } else if p.extension().is_some_and(|e| e == "toml") {
                out.push(p);
            }
        }
        Ok(())
    }
    let mut out = Vec::new();
    for input in inputs {
        if input.is_dir() {
            walk(input, &mut out)?;
        } else if input.exists() {
            out.push(input.clone());
        } else {
            return Err(CaseError::Io { path: input.display().to_string(), reason: "no such file or folder".into() });
        }
    }
    Ok(out)
}

/// Load every case of `inputs`, validated for the commands `uses`; the first error stops the
/// load (so nothing is computed or written for a batch with a bad file).
pub fn load_cases(inputs: &[PathBuf], uses: Uses) -> Result<Vec<(PathBuf, Case)>, CaseError> {
    let files = collect_case_files(inputs)?;
    if files.is_empty() {
        return Err(CaseError::Io {
            path: inputs.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", "),
            reason: "no .toml case files found".into(),
        });
    }
    files.into_iter().map(|p| Case::load_for(&p, uses).map(|c| (p, c))).collect()
}
