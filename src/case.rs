//! Case files: one TOML file describes one run (fluid, channel, body, tail, placement, and the
//! settings of each model).
//!
//! Lengths are non-dimensional in the length unit `fluid.length_unit` (DESIGN.md section 2:
//! `D = 1 cm`); the fluid properties and the tail frequency are in SI. Every field, its default
//! and its allowed range are listed in `docs/case-files.md`.
//!
//! Reading a case is two steps, both fallible with a [`CaseError`] that names the field, the
//! value and the allowed range: [`Case::from_toml_str`] parses (unknown keys are rejected, so a
//! typo never silently falls back to a default) and then [`Case::validate`] checks the ranges and
//! the geometry (the tail must not reach the channel wall, the body must fit in the channel).

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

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
    fn range(field: &str, value: impl std::fmt::Display, allowed: impl Into<String>) -> Self {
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
    #[serde(default = "default_set")]
    pub set: CaseSet,
    /// Free text.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub notes: String,
}

fn default_set() -> CaseSet {
    CaseSet::Custom
}

/// `[fluid]`: fluid properties, tail frequency and the length unit (SI).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fluid {
    /// Density, kg/m^3.
    #[serde(default = "d_density")]
    pub density: f64,
    /// Dynamic viscosity, Pa s.
    #[serde(default = "d_viscosity")]
    pub viscosity: f64,
    /// Tail rotation frequency in the lab frame, Hz (revolutions per second).
    pub frequency: f64,
    /// Length unit `D`, m.
    #[serde(default = "d_length_unit")]
    pub length_unit: f64,
}
fn d_density() -> f64 {
    900.0
}
fn d_viscosity() -> f64 {
    5.6
}
fn d_length_unit() -> f64 {
    0.01
}

/// `[channel]`: circular channel, axis along x, centred on the swimmer's mid-length.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Channel {
    /// Radius (length units).
    pub radius: f64,
    /// Length (length units).
    #[serde(default = "d_channel_length")]
    pub length: f64,
}
fn d_channel_length() -> f64 {
    50.0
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
    #[serde(default = "d_body_radius")]
    pub radius: f64,
    /// Length of the cylindrical part (length units).
    #[serde(default = "d_cylinder_length")]
    pub cylinder_length: f64,
    /// Front end.
    #[serde(default = "d_nose")]
    pub nose: Nose,
}
fn d_body_radius() -> f64 {
    0.79
}
fn d_cylinder_length() -> f64 {
    3.21
}
fn d_nose() -> Nose {
    Nose::Hemisphere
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
    /// Apparent (axial) length (length units).
    #[serde(default = "d_tail_length")]
    pub length: f64,
    /// Filament radius (length units).
    #[serde(default = "d_filament_radius")]
    pub filament_radius: f64,
    /// Amplitude envelope.
    #[serde(default = "d_envelope")]
    pub envelope: EnvelopeKind,
    /// `C` of the exponential envelope (1 / length unit). Default `100 / length`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub envelope_rate: Option<f64>,
    /// `s0` of the Gaussian envelope (length units). Default 0.3.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub envelope_width: Option<f64>,
    /// Handedness.
    #[serde(default = "d_handedness")]
    pub handedness: HandednessKind,
    /// Phase angle of the helix at the root, degrees.
    #[serde(default)]
    pub phase_deg: f64,
}
fn d_tail_length() -> f64 {
    4.8
}
fn d_filament_radius() -> f64 {
    0.05
}
fn d_envelope() -> EnvelopeKind {
    EnvelopeKind::Exponential
}
fn d_handedness() -> HandednessKind {
    HandednessKind::Left
}

impl Tail {
    /// The exponential envelope constant `C` in use.
    pub fn envelope_rate(&self) -> f64 {
        self.envelope_rate.unwrap_or(100.0 / self.length)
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
        meshing::Helix::new(self.amplitude, self.wavelength, self.length, envelope, hand, self.phase_deg.to_radians())
            .expect("validated by Case::validate")
    }
}

/// `[placement]`: where the swimmer sits in the channel.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Placement {
    /// Distance of the swimmer axis from the channel axis, towards -z (length units).
    #[serde(default)]
    pub offset: f64,
}

/// Which RFT model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RftVariant {
    /// The thesis' model as it was computed (see docs/rft.md).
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
    #[serde(default = "d_periods")]
    pub periods: f64,
}
fn d_periods() -> f64 {
    10.0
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
    #[serde(default)]
    pub helix_axis_offset: f64,
}

/// `[rft]`: the resistive-force-theory model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RftSettings {
    /// Model variant.
    #[serde(default = "d_variant")]
    pub variant: RftVariant,
    /// Coefficients.
    #[serde(default = "d_coefficients")]
    pub coefficients: Coefficients,
    /// Body drag model.
    #[serde(default = "d_body_drag")]
    pub body_drag: BodyDrag,
    /// Viscosity at which the tuned drags were fitted, Pa s; the `corrected` variant scales the
    /// tuned drags by `fluid.viscosity / tuned_viscosity`.
    #[serde(default = "d_viscosity")]
    pub tuned_viscosity: f64,
    /// Lighthill settings.
    #[serde(default = "d_lighthill")]
    pub lighthill: LighthillSettings,
    /// Lauga settings.
    #[serde(default = "d_lauga")]
    pub lauga: LaugaSettings,
    /// Duration of the trajectory integration, in tail revolutions.
    #[serde(default = "d_revolutions")]
    pub trajectory_revolutions: f64,
}
fn d_variant() -> RftVariant {
    RftVariant::Thesis
}
fn d_coefficients() -> Coefficients {
    Coefficients::Lighthill
}
fn d_body_drag() -> BodyDrag {
    BodyDrag::Tuned
}
fn d_lighthill() -> LighthillSettings {
    LighthillSettings {
        drag: TunedDrag { axial_drag: 9.0, rotational_drag: 2.83e-4 },
        thesis_viscosity: None,
        periods: 10.0,
    }
}
fn d_lauga() -> LaugaSettings {
    LaugaSettings { drag: TunedDrag { axial_drag: 9.0, rotational_drag: 2.27e-4 }, helix_axis_offset: 0.0 }
}
fn d_revolutions() -> f64 {
    10.0
}

impl Default for RftSettings {
    fn default() -> Self {
        Self {
            variant: d_variant(),
            coefficients: d_coefficients(),
            body_drag: d_body_drag(),
            tuned_viscosity: d_viscosity(),
            lighthill: d_lighthill(),
            lauga: d_lauga(),
            trajectory_revolutions: d_revolutions(),
        }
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
    #[serde(default = "d_preset")]
    pub preset: MeshPreset,
    /// Tail form.
    #[serde(default = "d_tail_form")]
    pub tail_form: TailForm,
    /// Radius of the fillet rounding the body's rear rim (length units; 0 = sharp). The mesher
    /// needs it: a sharp rim is chamfered by the local element size and leaves slivers.
    #[serde(default = "d_rim_fillet")]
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
    #[serde(default = "d_shell_size")]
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
/// measured, docs/meshing.md, "The tail shell"). Below
/// 2 the shell saves little (B6, lowered to 2.04 by its turns: 143k -> 138k tetrahedra); beyond
/// 3.5 the mesher would lower the ratio for most thesis tails anyway (`rho kappa <= 0.6`; B3 at
/// 4 reaches 0.65).
pub const SHELL_RATIO_RANGE: (f64, f64) = (2.0, 3.5);
/// Allowed range of `mesh.shell_layers`.
pub const SHELL_LAYERS_RANGE: (usize, usize) = (1, 6);
/// Allowed range of `mesh.shell_size` (with ratio 3, 1 and 1.15 are measured, and at 1.3 the
/// standard D6 shell has elements of 4.55 degrees; with ratio 2 and one layer, 1 to 1.3,
/// docs/meshing.md). Narrowed further by the tail size: `shell_size h_tail` at most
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
fn d_rim_fillet() -> f64 {
    0.08
}
fn d_shell_size() -> f64 {
    meshing::shell::Shell::DEFAULT.size
}
fn d_preset() -> MeshPreset {
    MeshPreset::Standard
}
fn d_tail_form() -> TailForm {
    TailForm::Helix
}
impl Default for MeshSettings {
    fn default() -> Self {
        Self {
            preset: d_preset(),
            tail_form: d_tail_form(),
            rim_fillet: d_rim_fillet(),
            tail_size: None,
            body_size: None,
            wall_size: None,
            far_size: None,
            grading: None,
            far_aspect: None,
            shell: None,
            shell_ratio: None,
            shell_layers: None,
            shell_size: d_shell_size(),
            refill_above: None,
        }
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
    #[serde(default = "d_tail_model")]
    pub tail_model: TailModel,
    /// Tail phases per revolution for off-center cases.
    #[serde(default = "d_phases")]
    pub phases: u32,
}
fn d_tail_model() -> TailModel {
    TailModel::RigidHelix
}
fn d_phases() -> u32 {
    8
}
impl Default for SolverSettings {
    fn default() -> Self {
        Self { tail_model: d_tail_model(), phases: d_phases() }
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
    #[serde(default = "d_ale_motion")]
    pub motion: AleMotion,
    /// Time steps per tail revolution (`dt = 1 / steps`, in units of the tail period).
    #[serde(default = "d_steps")]
    pub steps_per_revolution: u32,
    /// Tail revolutions to simulate from rest.
    #[serde(default = "d_ale_revolutions")]
    pub revolutions: f64,
    /// Picard passes per step (1: the linearly implicit step with extrapolated convection).
    #[serde(default = "d_picard")]
    pub picard_iterations: u32,
    /// Relative velocity change that ends the Picard passes.
    #[serde(default = "d_picard_tol")]
    pub picard_tolerance: f64,
    /// Relative residual at which GMRES ends a step's bordered solve.
    #[serde(default = "d_gmres_tol")]
    pub gmres_tolerance: f64,
    /// Steps between VTK snapshots (0: only the last step).
    #[serde(default)]
    pub snapshot_every: u32,
    /// Outer radius of the tail's y-z deformation envelope about the swimmer axis (default: the
    /// distance to the nearest wall, `channel.radius - placement.offset`).
    #[serde(default)]
    pub outer_radius: Option<f64>,
    /// Length beyond the tail's tip over which the deformation tapers to zero.
    #[serde(default = "d_tip_box")]
    pub tip_box: f64,
}
fn d_ale_motion() -> AleMotion {
    AleMotion::Wave
}
fn d_steps() -> u32 {
    16
}
fn d_ale_revolutions() -> f64 {
    1.5
}
fn d_picard() -> u32 {
    1
}
fn d_picard_tol() -> f64 {
    1e-8
}
fn d_gmres_tol() -> f64 {
    1e-9
}
fn d_tip_box() -> f64 {
    1.0
}
impl Default for AleSettings {
    fn default() -> Self {
        Self {
            motion: d_ale_motion(),
            steps_per_revolution: d_steps(),
            revolutions: d_ale_revolutions(),
            picard_iterations: d_picard(),
            picard_tolerance: d_picard_tol(),
            gmres_tolerance: d_gmres_tol(),
            snapshot_every: 0,
            outer_radius: None,
            tip_box: d_tip_box(),
        }
    }
}

impl AleSettings {
    /// The y-z envelope's outer radius for `case`.
    pub fn outer_radius_of(&self, case: &Case) -> f64 {
        self.outer_radius.unwrap_or(case.channel.radius - case.placement.offset)
    }
}

/// `[output]`: what a CFD run writes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSettings {
    /// Write VTK files for ParaView.
    #[serde(default = "d_true")]
    pub vtk: bool,
}
fn d_true() -> bool {
    true
}
impl Default for OutputSettings {
    fn default() -> Self {
        Self { vtk: true }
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
    #[serde(default = "d_body")]
    pub body: Body,
    /// Tail.
    pub tail: Tail,
    /// Placement.
    #[serde(default)]
    pub placement: Placement,
    /// Resistive force theory.
    #[serde(default)]
    pub rft: RftSettings,
    /// Mesh.
    #[serde(default)]
    pub mesh: MeshSettings,
    /// CFD solver.
    #[serde(default)]
    pub solver: SolverSettings,
    /// Transient ALE solver.
    #[serde(default)]
    pub ale: AleSettings,
    /// Output.
    #[serde(default)]
    pub output: OutputSettings,
}
fn d_body() -> Body {
    Body { radius: d_body_radius(), cylinder_length: d_cylinder_length(), nose: d_nose() }
}

impl Case {
    /// Parse and validate a case from TOML text; `path` only labels the errors.
    pub fn from_toml_str(text: &str, path: &str) -> Result<Self, CaseError> {
        let de = toml::Deserializer::new(text);
        let case: Case = serde_path_to_error::deserialize(de).map_err(|e| {
            let field = e.path().to_string();
            let inner = e.into_inner();
            let location = inner
                .span()
                .map(|sp| {
                    let (line, col) = line_col(text, sp.start);
                    format!("line {line}, column {col}: ")
                })
                .unwrap_or_default();
            let reason = inner.message().replace('\n', " ").trim().to_string();
            let field = if field == "." { "(top level)".to_string() } else { field };
            CaseError::Parse { path: path.to_string(), location, field, reason }
        })?;
        case.validate().map_err(|e| e.with_path(path))?;
        Ok(case)
    }

    /// Read, parse and validate a case file.
    pub fn load(path: &Path) -> Result<Self, CaseError> {
        let p = path.display().to_string();
        let text =
            std::fs::read_to_string(path).map_err(|e| CaseError::Io { path: p.clone(), reason: e.to_string() })?;
        Self::from_toml_str(&text, &p)
    }

    /// Serialise to TOML.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a case always serialises")
    }

    /// Check every range and the geometric feasibility.
    pub fn validate(&self) -> Result<(), CaseError> {
        fn positive(field: &str, v: f64) -> Result<(), CaseError> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(CaseError::range(field, v, "> 0 (a finite positive number)"))
            }
        }
        fn non_negative(field: &str, v: f64) -> Result<(), CaseError> {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(CaseError::range(field, v, ">= 0 (a finite number)"))
            }
        }
        if self.case.name.trim().is_empty() {
            return Err(CaseError::range("case.name", "\"\"", "a non-empty robot name"));
        }
        positive("fluid.density", self.fluid.density)?;
        positive("fluid.viscosity", self.fluid.viscosity)?;
        positive("fluid.frequency", self.fluid.frequency)?;
        positive("fluid.length_unit", self.fluid.length_unit)?;
        positive("channel.radius", self.channel.radius)?;
        positive("channel.length", self.channel.length)?;
        positive("body.radius", self.body.radius)?;
        non_negative("body.cylinder_length", self.body.cylinder_length)?;
        non_negative("tail.amplitude", self.tail.amplitude)?;
        positive("tail.wavelength", self.tail.wavelength)?;
        positive("tail.length", self.tail.length)?;
        positive("tail.filament_radius", self.tail.filament_radius)?;
        if let Some(c) = self.tail.envelope_rate {
            positive("tail.envelope_rate", c)?;
        }
        if let Some(w) = self.tail.envelope_width {
            positive("tail.envelope_width", w)?;
        }
        if !self.tail.phase_deg.is_finite() {
            return Err(CaseError::range("tail.phase_deg", self.tail.phase_deg, "a finite angle in degrees"));
        }
        non_negative("placement.offset", self.placement.offset)?;
        let max_fillet = 0.5 * self.body.radius.min(self.body.cylinder_length);
        if !(self.mesh.rim_fillet.is_finite() && self.mesh.rim_fillet >= 0.0 && self.mesh.rim_fillet <= max_fillet) {
            return Err(CaseError::range(
                "mesh.rim_fillet",
                self.mesh.rim_fillet,
                format!("0 to {max_fillet} (half the body radius or cylinder length)"),
            ));
        }

        for ((field, lo, hi), v) in MESH_SIZE_RANGES.iter().zip(self.mesh.explicit_sizes()) {
            if let Some(v) = v {
                if !(v.is_finite() && v >= *lo && v <= *hi) {
                    return Err(CaseError::range(field, v, format!("{lo} to {hi}")));
                }
            }
        }

        if let Some(v) = self.mesh.shell_ratio {
            let (lo, hi) = SHELL_RATIO_RANGE;
            if !(v.is_finite() && v >= lo && v <= hi) {
                return Err(CaseError::range("mesh.shell_ratio", v, format!("{lo} to {hi}")));
            }
            if self.mesh.tail_form != TailForm::Helix {
                return Err(CaseError::range(
                    "mesh.shell_ratio",
                    v,
                    "unset with mesh.tail_form = \"straight\" (the shell is for the helical tube)",
                ));
            }
            if self.mesh.shell == Some(false) {
                return Err(CaseError::range("mesh.shell_ratio", v, "unset with mesh.shell = false (no shell)"));
            }
        }
        if self.mesh.shell == Some(true) && self.mesh.tail_form != TailForm::Helix {
            return Err(CaseError::range(
                "mesh.shell",
                true,
                "false or unset with mesh.tail_form = \"straight\" (the shell is for the helical tube)",
            ));
        }
        if let Some(layers) = self.mesh.shell_layers {
            let (lo, hi) = SHELL_LAYERS_RANGE;
            if !(lo..=hi).contains(&layers) {
                return Err(CaseError::range("mesh.shell_layers", layers, format!("{lo} to {hi}")));
            }
        }
        let (lo, hi) = SHELL_SIZE_RANGE;
        let v = self.mesh.shell_size;
        if !(v.is_finite() && v >= lo && v <= hi) {
            return Err(CaseError::range("mesh.shell_size", v, format!("{lo} to {hi}")));
        }
        if let Some(n) = self.mesh.refill_above {
            let (lo, hi) = REFILL_ABOVE_RANGE;
            if n != 0 && !(lo..=hi).contains(&n) {
                return Err(CaseError::range("mesh.refill_above", n, format!("0 (never) or {lo} to {hi}")));
            }
        }

        // Body, wall and far sizes do not depend on the tail form.
        let sizes = self.mesh.sizes(meshing::geometry::TailShape::Helical);
        if sizes.shell.is_some() {
            let most = meshing::shell::largest_size_factor(sizes.tail, self.tail.filament_radius);
            if self.mesh.shell_size > most {
                let (lo, hi) = SHELL_SIZE_RANGE;
                let bound = meshing::shell::MAX_SIZE_OVER_RADIUS;
                let why = format!(
                    "the shell's offset tube needs elements of at most {bound} times its radius: shell_size x tail \
                     size <= {bound} x tail.filament_radius"
                );
                let allowed = if most >= lo {
                    format!(
                        "{lo} to {:.3} at the tail size {} ({why}; or mesh.shell = false)",
                        most.min(hi),
                        sizes.tail
                    )
                } else {
                    format!(
                        "none at the tail size {}: at most {most:.3}, below the smallest {lo} ({why}); set mesh.shell \
                         = false, or a tail size of at most {:.4}",
                        sizes.tail,
                        bound * self.tail.filament_radius / self.mesh.shell_size,
                    )
                };
                return Err(CaseError::range("mesh.shell_size", self.mesh.shell_size, allowed));
            }
        }
        for (field, v) in
            [("mesh.tail_size", sizes.tail), ("mesh.body_size", sizes.body), ("mesh.wall_size", sizes.wall)]
        {
            if v > sizes.far {
                return Err(CaseError::range(
                    field,
                    fmt_num(v),
                    format!("<= the far-field size {} (mesh.far_size or the preset's)", fmt_num(sizes.far)),
                ));
            }
        }

        // Geometry before any meshing: the body and the tail must fit in the channel.
        let r = self.channel.radius;
        let off = self.placement.offset;
        if self.body.radius + off >= r {
            return Err(CaseError::range(
                "body.radius",
                self.body.radius,
                format!(
                    "< channel.radius - placement.offset = {} (the body would touch or cross the channel wall)",
                    fmt_num(r - off)
                ),
            ));
        }
        let reach = self.tail.amplitude + self.tail.filament_radius;
        if reach + off >= r {
            return Err(CaseError::range(
                "tail.amplitude",
                self.tail.amplitude,
                format!(
                    "< channel.radius - placement.offset - tail.filament_radius = {} (the tail would reach the channel wall)",
                    fmt_num(r - off - self.tail.filament_radius)
                ),
            ));
        }
        if self.tail.filament_radius >= self.body.radius {
            return Err(CaseError::range(
                "tail.filament_radius",
                self.tail.filament_radius,
                format!("< body.radius = {} (the tail is attached to the body's rear face)", fmt_num(self.body.radius)),
            ));
        }
        let half_body = self.body.total_length();
        if self.tail.length + half_body >= self.channel.length {
            return Err(CaseError::range(
                "channel.length",
                self.channel.length,
                format!(
                    "> body length + tail length = {} (the swimmer must fit in the channel)",
                    fmt_num(self.tail.length + half_body)
                ),
            ));
        }

        let rft = &self.rft;
        positive("rft.tuned_viscosity", rft.tuned_viscosity)?;
        positive("rft.lighthill.axial_drag", rft.lighthill.drag.axial_drag)?;
        positive("rft.lighthill.rotational_drag", rft.lighthill.drag.rotational_drag)?;
        if let Some(mu) = rft.lighthill.thesis_viscosity {
            positive("rft.lighthill.thesis_viscosity", mu)?;
        }
        if !(rft.lighthill.periods.is_finite() && rft.lighthill.periods >= 1.0 && rft.lighthill.periods <= 1000.0) {
            return Err(CaseError::range("rft.lighthill.periods", rft.lighthill.periods, "1 to 1000"));
        }
        positive("rft.lauga.axial_drag", rft.lauga.drag.axial_drag)?;
        positive("rft.lauga.rotational_drag", rft.lauga.drag.rotational_drag)?;
        non_negative("rft.lauga.helix_axis_offset", rft.lauga.helix_axis_offset)?;
        // Lauga's log(2d/r) needs d > r/2 everywhere on the helix turn.
        let min_wall_distance = r - rft.lauga.helix_axis_offset - self.tail.amplitude;
        if min_wall_distance <= 0.5 * self.tail.filament_radius {
            return Err(CaseError::range(
                "rft.lauga.helix_axis_offset",
                rft.lauga.helix_axis_offset,
                format!(
                    "< channel.radius - tail.amplitude - tail.filament_radius/2 = {} (Lauga's ln(2d/r) needs a wall distance d > r/2)",
                    fmt_num(r - self.tail.amplitude - 0.5 * self.tail.filament_radius)
                ),
            ));
        }
        if !(rft.trajectory_revolutions.is_finite()
            && rft.trajectory_revolutions > 0.0
            && rft.trajectory_revolutions <= 1e6)
        {
            return Err(CaseError::range("rft.trajectory_revolutions", rft.trajectory_revolutions, "> 0 and <= 1e6"));
        }
        if self.solver.phases == 0 || self.solver.phases > 360 {
            return Err(CaseError::range("solver.phases", self.solver.phases, "1 to 360"));
        }
        let ale = &self.ale;
        if !(4..=100_000).contains(&ale.steps_per_revolution) {
            return Err(CaseError::range("ale.steps_per_revolution", ale.steps_per_revolution, "4 to 100000"));
        }
        if !(ale.revolutions > 0.0 && ale.revolutions <= 1000.0) {
            return Err(CaseError::range("ale.revolutions", ale.revolutions, "> 0 and <= 1000"));
        }
        if !(1..=50).contains(&ale.picard_iterations) {
            return Err(CaseError::range("ale.picard_iterations", ale.picard_iterations, "1 to 50"));
        }
        if !(ale.picard_tolerance > 0.0 && ale.picard_tolerance < 1.0) {
            return Err(CaseError::range("ale.picard_tolerance", ale.picard_tolerance, "> 0 and < 1"));
        }
        if !(ale.gmres_tolerance >= 1e-14 && ale.gmres_tolerance <= 1e-3) {
            return Err(CaseError::range("ale.gmres_tolerance", ale.gmres_tolerance, "1e-14 to 1e-3"));
        }
        let wall = self.channel.radius - self.placement.offset;
        let inner = self.tail.filament_radius + self.tail.amplitude;
        let r = ale.outer_radius_of(self);
        if !(r > inner && r <= wall) {
            return Err(CaseError::range(
                "ale.outer_radius",
                r,
                format!("> tail.amplitude + tail.filament_radius = {inner} and <= channel.radius - placement.offset = {wall}"),
            ));
        }
        let nose = if self.body.nose == Nose::Hemisphere { self.body.radius } else { 0.0 };
        let behind = 0.5 * self.channel.length - 0.5 * (self.body.cylinder_length + nose + self.tail.length);
        if !(ale.tip_box > 0.0 && ale.tip_box < behind) {
            return Err(CaseError::range(
                "ale.tip_box",
                ale.tip_box,
                format!("> 0 and < {behind:.3} (the channel behind the tail)"),
            ));
        }
        Ok(())
    }

    /// The thesis name of the robot, e.g. `B3*`.
    pub fn name(&self) -> &str {
        &self.case.name
    }
}

fn fmt_num(x: f64) -> String {
    let s = format!("{x:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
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

/// Load every case of `inputs`; the first error stops the load (so nothing is computed or
/// written for a batch with a bad file).
pub fn load_cases(inputs: &[PathBuf]) -> Result<Vec<(PathBuf, Case)>, CaseError> {
    let files = collect_case_files(inputs)?;
    if files.is_empty() {
        return Err(CaseError::Io {
            path: inputs.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", "),
            reason: "no .toml case files found".into(),
        });
    }
    files.into_iter().map(|p| Case::load(&p).map(|c| (p, c))).collect()
}
