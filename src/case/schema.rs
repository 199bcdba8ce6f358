//! One definition per case-file field: its key, type, unit, default, allowed range, the commands
//! that use it and its documentation line.
//!
//! Everything else about a field follows from its [`Field`] entry in [`FIELDS`]:
//! - reading: [`check_document`] refuses unknown keys, values of the wrong type and values where a
//!   table belongs, naming the field, and fills in the defaults before the typed structs of
//!   [`crate::case`] are deserialised (they carry no defaults of their own);
//! - validation: [`check_ranges`] checks every field that the requested commands use against its
//!   [`Range`] (cross-field rules, such as the tail clearing the wall, are in `case::checks`);
//! - writing: `catalogue::render` writes case files from these entries, and
//!   [`reference_markdown`] is the case-file reference page `docs/reference/case-files.md` (a test
//!   fails when the page and this table disagree).

use std::fmt::Write as _;

/// The commands that read a field (a bit set). A field that a command does not use is neither
/// range-checked nor able to stop that command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Uses(u8);

impl Uses {
    /// `helisim rft`.
    pub const RFT: Uses = Uses(1);
    /// `helisim mesh` (and the mesh of every finite-element command).
    pub const MESH: Uses = Uses(2);
    /// `helisim run`, `sweep`, `benchmark` (quasi-steady Stokes mobility).
    pub const RUN: Uses = Uses(4);
    /// `helisim ale` (transient Navier–Stokes).
    pub const ALE: Uses = Uses(8);
    /// Every finite-element command.
    pub const CFD: Uses = Uses(2 | 4 | 8);
    /// Every command.
    pub const ALL: Uses = Uses(15);

    /// Both sets.
    pub const fn or(self, o: Uses) -> Uses {
        Uses(self.0 | o.0)
    }
    /// Whether the two sets share a command.
    pub fn meets(self, o: Uses) -> bool {
        self.0 & o.0 != 0
    }
    /// Command names, for the reference page.
    pub fn names(self) -> String {
        if self == Uses::ALL {
            return "all".into();
        }
        [(Uses::RFT, "rft"), (Uses::MESH, "mesh"), (Uses::RUN, "run"), (Uses::ALE, "ale")]
            .iter()
            .filter(|(u, _)| self.meets(*u))
            .map(|(_, n)| *n)
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// The TOML type of a field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind {
    /// A number (TOML float or integer).
    Number,
    /// A non-negative integer.
    Integer,
    /// `true` or `false`.
    Bool,
    /// A string.
    Text,
    /// One of these strings.
    Choice(&'static [&'static str]),
}

impl Kind {
    fn describe(self) -> String {
        match self {
            Kind::Number => "a number".into(),
            Kind::Integer => "an integer".into(),
            Kind::Bool => "true or false".into(),
            Kind::Text => "a string".into(),
            Kind::Choice(c) => format!("one of {}", quoted_list(c)),
        }
    }
}

fn quoted_list(c: &[&str]) -> String {
    c.iter().map(|s| format!("\"{s}\"")).collect::<Vec<_>>().join(", ")
}

/// A field's default.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FieldDefault {
    /// The field must be given.
    Required,
    /// A number.
    Number(f64),
    /// An integer.
    Integer(i64),
    /// A boolean.
    Bool(bool),
    /// A string (also a choice).
    Text(&'static str),
    /// Left unset; the text says what applies then.
    Unset(&'static str),
}

impl FieldDefault {
    fn value(self) -> Option<toml::Value> {
        match self {
            FieldDefault::Number(v) => Some(toml::Value::Float(v)),
            FieldDefault::Integer(v) => Some(toml::Value::Integer(v)),
            FieldDefault::Bool(v) => Some(toml::Value::Boolean(v)),
            FieldDefault::Text(v) => Some(toml::Value::String(v.into())),
            FieldDefault::Required | FieldDefault::Unset(_) => None,
        }
    }

    fn describe(self) -> String {
        match self {
            FieldDefault::Required => "required".into(),
            FieldDefault::Number(v) => fmt_num(v),
            FieldDefault::Integer(v) => v.to_string(),
            FieldDefault::Bool(v) => v.to_string(),
            FieldDefault::Text(v) => format!("\"{v}\""),
            FieldDefault::Unset(why) => format!("unset: {why}"),
        }
    }
}

/// The values a field allows (beyond its [`Kind`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Range {
    /// Anything of the kind (finite, for numbers).
    Any,
    /// `0 < v <= max`.
    Positive(f64),
    /// `0 <= v <= max`.
    NonNegative(f64),
    /// `lo <= v <= hi`.
    Closed(f64, f64),
    /// `lo < v < hi`.
    Open(f64, f64),
    /// `lo < v <= hi`.
    AboveUpTo(f64, f64),
    /// `|v| <= max`.
    Magnitude(f64),
    /// Integers `lo..=hi`.
    Integers(i64, i64),
    /// 0, or integers `lo..=hi`.
    ZeroOrIntegers(i64, i64),
    /// A non-empty string.
    NonEmpty,
}

impl Range {
    /// The allowed values in words, as the error messages print them.
    pub fn describe(self) -> String {
        match self {
            Range::Any => "any finite value".into(),
            Range::Positive(max) => format!("> 0 and <= {}", fmt_num(max)),
            Range::NonNegative(max) => format!("0 to {}", fmt_num(max)),
            Range::Closed(lo, hi) => format!("{} to {}", fmt_num(lo), fmt_num(hi)),
            Range::Open(lo, hi) => format!("> {} and < {}", fmt_num(lo), fmt_num(hi)),
            Range::AboveUpTo(lo, hi) => format!("> {} and <= {}", fmt_num(lo), fmt_num(hi)),
            Range::Magnitude(max) => format!("-{0} to {0}", fmt_num(max)),
            Range::Integers(lo, hi) => format!("{lo} to {hi}"),
            Range::ZeroOrIntegers(lo, hi) => format!("0 (never) or {lo} to {hi}"),
            Range::NonEmpty => "a non-empty string".into(),
        }
    }

    fn admits_number(self, v: f64) -> bool {
        v.is_finite()
            && match self {
                Range::Any | Range::NonEmpty => true,
                Range::Positive(max) => v > 0.0 && v <= max,
                Range::NonNegative(max) => (0.0..=max).contains(&v),
                Range::Closed(lo, hi) => (lo..=hi).contains(&v),
                Range::Open(lo, hi) => v > lo && v < hi,
                Range::AboveUpTo(lo, hi) => v > lo && v <= hi,
                Range::Magnitude(max) => v.abs() <= max,
                Range::Integers(lo, hi) => v >= lo as f64 && v <= hi as f64,
                Range::ZeroOrIntegers(lo, hi) => v == 0.0 || (v >= lo as f64 && v <= hi as f64),
            }
    }
}

/// One case-file field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Field {
    /// Dotted key, `section.name` (`rft.lighthill.axial_drag`).
    pub key: &'static str,
    /// TOML type.
    pub kind: Kind,
    /// Unit (`""` for none; `length` is the case's length unit `fluid.length_unit`).
    pub unit: &'static str,
    /// Default.
    pub default: FieldDefault,
    /// Allowed values.
    pub range: Range,
    /// Commands that read it.
    pub uses: Uses,
    /// Written into generated case files even at its default.
    pub template: bool,
    /// One documentation line.
    pub doc: &'static str,
}

impl Field {
    /// The section (`rft.lighthill`) and the name (`axial_drag`).
    pub fn split(&self) -> (&'static str, &'static str) {
        self.key.rsplit_once('.').expect("every key has a section")
    }
    /// The default as a TOML value, if it has one.
    pub fn default_value(&self) -> Option<toml::Value> {
        self.default.value()
    }
    /// Whether `v` is in range (numbers and integers; strings for [`Range::NonEmpty`]).
    pub fn admits(&self, v: &toml::Value) -> bool {
        match v {
            toml::Value::Float(x) => self.range.admits_number(*x),
            toml::Value::Integer(x) => self.range.admits_number(*x as f64),
            toml::Value::String(s) => self.range != Range::NonEmpty || !s.trim().is_empty(),
            _ => true,
        }
    }
}

/// The sections, in file order, with their documentation line.
pub const SECTIONS: [(&str, &str); 14] = [
    ("case", "identification"),
    ("fluid", "fluid properties, tail frequency and the length unit (SI)"),
    ("channel", "the circular channel, axis along x, centred on the swimmer's mid-length"),
    ("body", "the bullet-shaped body, rear face at x = 0"),
    ("tail", "the helical tail, from the body's rear face towards -x"),
    ("placement", "where the swimmer sits in the channel"),
    ("rft", "the resistive-force-theory model (`helisim rft`)"),
    ("rft.lighthill", "Lighthill's coefficients and the body drags tuned with them"),
    ("rft.lauga", "Lauga's wall coefficients and the body drags tuned with them"),
    ("mesh", "the finite-element mesh"),
    ("solver", "the quasi-steady Stokes mobility (`helisim run`)"),
    ("ale", "the transient ALE Navier–Stokes solver (`helisim ale`)"),
    ("dynamics", "what moves the swimmer besides its tail, and the time steps (`helisim trajectory`)"),
    ("output", "what a finite-element run writes"),
];

const fn f(
    key: &'static str,
    kind: Kind,
    unit: &'static str,
    default: FieldDefault,
    range: Range,
    uses: Uses,
    doc: &'static str,
) -> Field {
    Field { key, kind, unit, default, range, uses, template: true, doc }
}

/// The same field, written into generated case files only where it differs from its default.
const fn hidden(field: Field) -> Field {
    Field { template: false, ..field }
}

use FieldDefault as D;
use Kind as K;
use Range as R;

/// Sets of the thesis' data.
pub const SETS: [&str; 6] = [
    "channel1-experiment",
    "channel2-experiment",
    "channel1-center",
    "channel1-offcenter",
    "channel2-center",
    "custom",
];

const GEOMETRY: Uses = Uses::ALL;
const FEM: Uses = Uses::RUN.or(Uses::ALE);

/// Every field, in file order.
pub const FIELDS: &[Field] = &[
    f("case.name", K::Text, "", D::Required, R::NonEmpty, Uses::ALL, "robot name as the thesis writes it (`B3`, `B3*`)"),
    f("case.set", K::Choice(&SETS), "", D::Text("custom"), R::Any, Uses::ALL, "data set the case belongs to (tables, comparisons, output folders)"),
    f("case.notes", K::Text, "", D::Text(""), R::Any, Uses::ALL, "free text"),
    f("fluid.density", K::Number, "kg/m^3", D::Number(900.0), R::Positive(25_000.0), Uses::ALE, "fluid density (the silicone oil of the thesis: 900)"),
    f("fluid.viscosity", K::Number, "Pa s", D::Number(5.6), R::Positive(1e4), Uses::ALL, "dynamic viscosity (the thesis' oil: 5.6)"),
    f("fluid.frequency", K::Number, "Hz", D::Required, R::Positive(1000.0), Uses::ALL, "tail rotation frequency in the lab frame (revolutions per second)"),
    f("fluid.length_unit", K::Number, "m", D::Number(0.01), R::Positive(1.0), Uses::ALL, "length unit D of every length in the file (thesis: 1 cm)"),
    f("channel.radius", K::Number, "length", D::Required, R::Positive(20.0), GEOMETRY, "channel radius (thesis: 1.8 channel 1, 1.2 channel 2)"),
    f("channel.length", K::Number, "length", D::Number(50.0), R::Positive(500.0), Uses::CFD, "channel length"),
    hidden(f("channel.ends", K::Choice(&["open", "closed"]), "", D::Text("open"), R::Any, Uses::RUN.or(Uses::ALE), "open (traction-free: the swimmer pumps fluid through the channel) or closed by no-slip lids")),
    f("body.radius", K::Number, "length", D::Number(0.79), R::Positive(10.0), GEOMETRY, "body radius"),
    f("body.cylinder_length", K::Number, "length", D::Number(3.21), R::NonNegative(100.0), GEOMETRY, "length of the body's cylindrical part"),
    f("body.nose", K::Choice(&["hemisphere", "flat"]), "", D::Text("hemisphere"), R::Any, GEOMETRY, "front end: a hemisphere of the body radius, or flat"),
    f("tail.amplitude", K::Number, "length", D::Required, R::NonNegative(10.0), GEOMETRY, "largest helix amplitude B (radius of the centre line)"),
    f("tail.wavelength", K::Number, "length", D::Required, R::Positive(100.0), GEOMETRY, "wavelength (pitch) lambda of the helix"),
    f("tail.length", K::Number, "length", D::Number(4.8), R::Positive(100.0), GEOMETRY, "length of the tail: apparent (axial) by default"),
    hidden(f("tail.length_is", K::Choice(&["apparent", "arc"]), "", D::Text("apparent"), R::Any, GEOMETRY, "whether tail.length is measured along the axis (the thesis' apparent length) or along the centre line (the wire's)")),
    f("tail.filament_radius", K::Number, "length", D::Number(0.05), R::Positive(1.0), GEOMETRY, "radius of the tail's wire"),
    f("tail.envelope", K::Choice(&["exponential", "gaussian", "uniform"]), "", D::Text("exponential"), R::Any, GEOMETRY, "amplitude ramp from the root: B(1 - exp(-C s)) (thesis eq 3.9), B(1 - exp(-(s/s0)^2)), or B; the helical-tube mesh always takes the Gaussian"),
    f("tail.envelope_rate", K::Number, "1/length", D::Unset("100 / tail.length"), R::Positive(1e4), GEOMETRY, "C of the exponential ramp"),
    f("tail.envelope_width", K::Number, "length", D::Unset("0.3"), R::Positive(10.0), GEOMETRY, "s0 of the Gaussian ramp (also the helical-tube mesh's ramp)"),
    f("tail.handedness", K::Choice(&["left", "right"]), "", D::Text("left"), R::Any, GEOMETRY, "handedness of the helix (the thesis' robots: left)"),
    f("tail.phase_deg", K::Number, "deg", D::Number(0.0), R::Magnitude(3600.0), GEOMETRY, "polar angle of the helix at the root"),
    f("placement.offset", K::Number, "length", D::Number(0.0), R::NonNegative(20.0), GEOMETRY, "distance of the swimmer axis from the channel axis, towards -z"),
    hidden(f("placement.axial", K::Number, "length", D::Number(0.0), R::Magnitude(250.0), Uses::CFD, "distance of the swimmer's mid-length from the channel's middle, towards the end ahead of the nose")),
    f("rft.variant", K::Choice(&["thesis", "corrected"]), "", D::Text("thesis"), R::Any, Uses::RFT, "the thesis' model as computed, or the physically consistent one (docs/methods/rft.md)"),
    f("rft.coefficients", K::Choice(&["lighthill", "lauga"]), "", D::Text("lighthill"), R::Any, Uses::RFT, "resistive coefficients: Lighthill (free space) or Lauga (wall)"),
    f("rft.body_drag", K::Choice(&["tuned", "prolate"]), "", D::Text("tuned"), R::Any, Uses::RFT, "body drag: the thesis' tuned drags, or a prolate spheroid"),
    f("rft.tuned_viscosity", K::Number, "Pa s", D::Number(5.6), R::Positive(1e4), Uses::RFT, "viscosity at which the tuned drags were fitted (the corrected variant scales them)"),
    f("rft.trajectory_revolutions", K::Number, "revolutions", D::Number(10.0), R::Positive(1e6), Uses::RFT, "duration of `helisim rft --trajectory`"),
    f("rft.lighthill.axial_drag", K::Number, "kg/s", D::Number(9.0), R::Positive(1e6), Uses::RFT, "tuned axial translation drag of the body (fitted to the thesis' channel)"),
    f("rft.lighthill.rotational_drag", K::Number, "kg m^2/s", D::Number(2.83e-4), R::Positive(1e3), Uses::RFT, "tuned axial rotation drag of the body (fitted to the thesis' channel)"),
    f("rft.lighthill.thesis_viscosity", K::Number, "Pa s", D::Unset("fluid.viscosity"), R::Positive(1e4), Uses::RFT, "viscosity of Cn, Ct in the thesis variant (its tables imply 5.7494)"),
    f("rft.lighthill.periods", K::Number, "", D::Number(10.0), R::Closed(1.0, 1000.0), Uses::RFT, "helix periods c of the integrals of eqs 3.84-3.85 (upper limit 2 pi c)"),
    f("rft.lauga.axial_drag", K::Number, "kg/s", D::Number(9.0), R::Positive(1e6), Uses::RFT, "tuned axial translation drag of the body (fitted to the thesis' channel)"),
    f("rft.lauga.rotational_drag", K::Number, "kg m^2/s", D::Number(2.27e-4), R::Positive(1e3), Uses::RFT, "tuned axial rotation drag of the body (fitted to the thesis' channel)"),
    f("rft.lauga.helix_axis_offset", K::Number, "length", D::Number(0.0), R::NonNegative(20.0), Uses::RFT, "helix axis from the channel axis in the wall-distance average (thesis' channel 1: 1.2)"),
    f("mesh.preset", K::Choice(&["coarse", "standard", "fine"]), "", D::Text("standard"), R::Any, Uses::CFD, "resolution; coarse and fine are standard scaled by 1.5 and 1/1.5"),
    f("mesh.tail_form", K::Choice(&["helix", "straight"]), "", D::Text("helix"), R::Any, Uses::CFD, "the true helical tube, or the thesis' straight reference cylinder"),
    f("mesh.file", K::Text, "", D::Unset("helisim meshes the case"), R::NonEmpty, Uses::CFD, "a gmsh MSH 4.1 mesh to use instead (path relative to the case file; docs/reference/mesh-files.md)"),
    hidden(f("mesh.rim_fillet", K::Number, "length", D::Number(0.08), R::NonNegative(10.0), Uses::CFD, "fillet radius of the body's rear rim (0 = sharp, which leaves slivers)")),
    hidden(f("mesh.tail_size", K::Number, "length", D::Unset("the preset's"), R::Closed(0.02, 0.2), Uses::CFD, "element size at the tail surface")),
    hidden(f("mesh.body_size", K::Number, "length", D::Unset("the preset's"), R::Closed(0.05, 1.0), Uses::CFD, "element size at the body surface")),
    hidden(f("mesh.wall_size", K::Number, "length", D::Unset("the preset's"), R::Closed(0.2, 4.0), Uses::CFD, "element size at the channel wall")),
    hidden(f("mesh.far_size", K::Number, "length", D::Unset("the preset's"), R::Closed(0.3, 4.0), Uses::CFD, "largest element size, far from the swimmer")),
    hidden(f("mesh.grading", K::Number, "", D::Unset("the preset's: 1.0 with the tail shell, 0.8 without"), R::Closed(0.2, 2.0), Uses::CFD, "growth of the element size with the distance from a surface")),
    hidden(f("mesh.far_aspect", K::Number, "", D::Unset("the preset's"), R::Closed(1.0, 6.0), Uses::CFD, "largest aspect ratio of the far-field cells (long along x)")),
    hidden(f("mesh.shell", K::Bool, "", D::Unset("true for the helical tube"), R::Any, Uses::CFD, "layers of prisms around the helical tube; false meshes it isotropically")),
    hidden(f("mesh.shell_ratio", K::Number, "", D::Unset("2"), R::Closed(2.0, 3.5), Uses::CFD, "the shell's outer radius over the filament radius")),
    hidden(f("mesh.shell_layers", K::Integer, "", D::Unset("the preset's: 1, 2, 3"), R::Integers(1, 6), Uses::CFD, "prism layers of the shell")),
    hidden(f("mesh.shell_size", K::Number, "", D::Number(1.15), R::Closed(0.8, 1.3), Uses::CFD, "the shell's offset-tube element size over shell_ratio times the tail size")),
    hidden(f("mesh.refill_above", K::Integer, "tetrahedra", D::Unset("the preset's: 120000, none at fine or with explicit sizes"), R::ZeroOrIntegers(10_000, 10_000_000), Uses::CFD, "economy fill: above this many tetrahedra the carved part is refilled; 0: never")),
    f("solver.tail_model", K::Choice(&["rigid-helix", "travelling-wave"]), "", D::Text("rigid-helix"), R::Any, FEM, "tail kinematics: rigid rotation of the helix, or the thesis' travelling wave on a cylinder"),
    f("solver.phases", K::Integer, "", D::Integer(8), R::Integers(1, 360), Uses::RUN, "tail phases averaged over a revolution off the channel axis"),
    hidden(f("solver.tail_rate", K::Choice(&["lab", "relative"]), "", D::Text("lab"), R::Any, Uses::RUN.or(Uses::ALE), "fluid.frequency is the tail's rotation in the lab frame (as the experiments measured it), or relative to the body (as the motor imposes it)")),
    hidden(f("solver.motion", K::Choice(&["axial", "free"]), "", D::Text("axial"), R::Any, Uses::RUN, "the thesis' two degrees of freedom (along and about the axis), or in addition the swimmer free in all six, reported beside them (four more unit problems)")),
    f("ale.motion", K::Choice(&["wave", "rigid-rotation"]), "", D::Text("wave"), R::Any, Uses::ALE, "mesh motion: the thesis' deformed straight cylinder, or the whole mesh turning with the tail"),
    f("ale.steps_per_revolution", K::Integer, "", D::Integer(16), R::Integers(4, 100_000), Uses::ALE, "time steps per tail revolution"),
    f("ale.revolutions", K::Number, "revolutions", D::Number(1.5), R::AboveUpTo(0.0, 1000.0), Uses::ALE, "tail revolutions simulated from rest"),
    hidden(f("ale.picard_iterations", K::Integer, "", D::Integer(1), R::Integers(1, 50), Uses::ALE, "Picard passes per step (1: linearly implicit, extrapolated convection)")),
    hidden(f("ale.picard_tolerance", K::Number, "", D::Number(1e-8), R::Open(0.0, 1.0), Uses::ALE, "relative velocity change that ends the Picard passes")),
    hidden(f("ale.gmres_tolerance", K::Number, "", D::Number(1e-9), R::Closed(1e-14, 1e-3), Uses::ALE, "relative residual that ends a step's GMRES solve")),
    hidden(f("ale.snapshot_every", K::Integer, "steps", D::Integer(0), R::Integers(0, 1_000_000), Uses::ALE, "steps between VTK snapshots (0: only the last step)")),
    hidden(f("ale.checkpoint_every", K::Integer, "steps", D::Unset("a quarter revolution"), R::Integers(1, 1_000_000), Uses::ALE, "steps between restart checkpoints")),
    hidden(f("ale.outer_radius", K::Number, "length", D::Unset("channel.radius - placement.offset"), R::Positive(20.0), Uses::ALE, "outer radius of the tail's y-z deformation envelope")),
    hidden(f("ale.tip_box", K::Number, "length", D::Number(1.0), R::Positive(100.0), Uses::ALE, "length beyond the tail tip over which the deformation tapers to zero")),
    hidden(f("dynamics.gravity", K::Number, "m/s^2", D::Number(0.0), R::NonNegative(100.0), Uses::RUN, "gravitational acceleration, pulling towards -z (the side `placement.offset` moves the swimmer to)")),
    hidden(f("dynamics.body_density", K::Number, "kg/m^3", D::Unset("fluid.density"), R::Positive(25_000.0), Uses::RUN, "density of the body (with the tail's: the swimmer's weight less its buoyancy)")),
    hidden(f("dynamics.tail_density", K::Number, "kg/m^3", D::Unset("fluid.density"), R::Positive(25_000.0), Uses::RUN, "density of the tail")),
    hidden(f("dynamics.swimming", K::Choice(&["pusher", "puller"]), "", D::Text("pusher"), R::Any, Uses::RUN, "the tail turned the way that drives the swimmer nose first (pushing), or the other way (the motor reversed: the swimmer pulled tail first)")),
    hidden(f("dynamics.revolutions", K::Number, "revolutions", D::Number(2.0), R::AboveUpTo(0.0, 1000.0), Uses::RUN, "tail revolutions of `helisim trajectory`")),
    hidden(f("dynamics.steps_per_revolution", K::Integer, "", D::Integer(8), R::Integers(2, 1000), Uses::RUN, "time steps per tail revolution of `helisim trajectory` (each a new mesh and factorisation)")),
    f("output.vtk", K::Bool, "", D::Bool(true), R::Any, Uses::CFD, "write VTK files for ParaView"),
];

/// The field of `key`.
pub fn field(key: &str) -> Option<&'static Field> {
    FIELDS.iter().find(|f| f.key == key)
}

/// Whether `path` is a section (`rft`, `rft.lighthill`).
pub fn is_section(path: &str) -> bool {
    SECTIONS.iter().any(|(s, _)| *s == path)
}

/// Names allowed directly in `section` (`""`: the top level), for error messages.
fn allowed_in(section: &str) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for (s, _) in SECTIONS {
        let parent = s.rsplit_once('.').map_or("", |(p, _)| p);
        if parent == section {
            out.push(format!("[{s}]"));
        }
    }
    for fd in FIELDS {
        if fd.split().0 == section {
            out.push(fd.split().1.to_string());
        }
    }
    out
}

/// A number as the messages and the reference page print it: rounded to 10 significant digits
/// (so that `1.8 - 0.4 - 0.05` prints as 1.35), in exponent notation below 0.01 and from 1e6.
pub fn fmt_num(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let x: f64 = format!("{x:.9e}").parse().expect("a formatted float parses");
    let a = x.abs();
    if !(0.01..1e6).contains(&a) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// What went wrong in a document, before the typed structs are read.
#[derive(Debug, Clone, PartialEq)]
pub struct DocumentError {
    /// Byte span of the offending key or value, if known.
    pub span: Option<std::ops::Range<usize>>,
    /// Dotted field path.
    pub field: String,
    /// What is wrong.
    pub reason: String,
}

fn type_name(item: &toml_edit::Item) -> &'static str {
    match item {
        toml_edit::Item::None => "nothing",
        toml_edit::Item::Table(_) => "a table",
        toml_edit::Item::ArrayOfTables(_) => "an array of tables",
        toml_edit::Item::Value(v) => match v {
            toml_edit::Value::String(_) => "a string",
            toml_edit::Value::Integer(_) => "an integer",
            toml_edit::Value::Float(_) => "a float",
            toml_edit::Value::Boolean(_) => "a boolean",
            toml_edit::Value::Datetime(_) => "a date",
            toml_edit::Value::Array(_) => "an array",
            toml_edit::Value::InlineTable(_) => "a table",
        },
    }
}

/// Check a parsed document against the schema: every key known, every section a table, every
/// value of its field's kind (numbers finite or not, ranges come later). Returns the document
/// as a TOML table with every default filled in.
pub fn check_document(doc: &toml_edit::DocumentMut) -> Result<toml::Table, DocumentError> {
    let mut out = toml::Table::new();
    walk(doc.as_table(), "", &mut out)?;
    fill_defaults(&mut out);
    Ok(out)
}

fn walk(table: &dyn toml_edit::TableLike, section: &str, out: &mut toml::Table) -> Result<(), DocumentError> {
    for (name, item) in table.iter() {
        let key = if section.is_empty() { name.to_string() } else { format!("{section}.{name}") };
        let span = table.key(name).and_then(|k| k.span()).or_else(|| item.span());
        if is_section(&key) {
            let Some(sub) = item.as_table_like() else {
                return Err(DocumentError {
                    span: item.span().or(span),
                    field: key.clone(),
                    reason: format!("expected a table ([{key}] with its fields), found {}", type_name(item)),
                });
            };
            let mut t = toml::Table::new();
            walk(sub, &key, &mut t)?;
            out.insert(name.to_string(), toml::Value::Table(t));
        } else if let Some(fd) = field(&key) {
            let value = item.as_value().ok_or_else(|| DocumentError {
                span: span.clone(),
                field: key.clone(),
                reason: format!("expected {}, found {}", fd.kind.describe(), type_name(item)),
            })?;
            out.insert(
                name.to_string(),
                convert(fd, value).map_err(|reason| DocumentError {
                    span: value.span().or(span),
                    field: key.clone(),
                    reason,
                })?,
            );
        } else {
            let allowed = allowed_in(section);
            let place = if section.is_empty() { "the top level".to_string() } else { format!("[{section}]") };
            return Err(DocumentError {
                span,
                field: key.clone(),
                reason: format!("unknown field `{name}` in {place}; allowed: {}", allowed.join(", ")),
            });
        }
    }
    Ok(())
}

fn convert(fd: &Field, v: &toml_edit::Value) -> Result<toml::Value, String> {
    let wrong = || format!("expected {}, found {}", fd.kind.describe(), type_name(&toml_edit::Item::Value(v.clone())));
    match (fd.kind, v) {
        (Kind::Number, toml_edit::Value::Float(x)) => Ok(toml::Value::Float(*x.value())),
        (Kind::Number, toml_edit::Value::Integer(x)) => Ok(toml::Value::Float(*x.value() as f64)),
        (Kind::Integer, toml_edit::Value::Integer(x)) if *x.value() >= 0 => Ok(toml::Value::Integer(*x.value())),
        (Kind::Integer, toml_edit::Value::Integer(x)) => {
            Err(format!("expected a non-negative integer, found {}", x.value()))
        }
        (Kind::Bool, toml_edit::Value::Boolean(x)) => Ok(toml::Value::Boolean(*x.value())),
        (Kind::Text, toml_edit::Value::String(x)) => Ok(toml::Value::String(x.value().clone())),
        (Kind::Choice(c), toml_edit::Value::String(x)) => {
            if c.contains(&x.value().as_str()) {
                Ok(toml::Value::String(x.value().clone()))
            } else {
                Err(format!("\"{}\" is not {}", x.value(), fd.kind.describe()))
            }
        }
        _ => Err(wrong()),
    }
}

/// Insert every missing field that has a default (and every missing section).
fn fill_defaults(out: &mut toml::Table) {
    for fd in FIELDS {
        let Some(v) = fd.default_value() else { continue };
        let (section, name) = fd.split();
        let mut t = &mut *out;
        for part in section.split('.') {
            t = t
                .entry(part.to_string())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                .as_table_mut()
                .expect("sections are tables (checked)");
        }
        t.entry(name.to_string()).or_insert(v);
    }
}

/// The value at a dotted key of a table, if present.
pub fn lookup<'a>(table: &'a toml::Table, key: &str) -> Option<&'a toml::Value> {
    let (first, rest) = key.split_once('.').map_or((key, None), |(a, b)| (a, Some(b)));
    let v = table.get(first)?;
    match rest {
        None => Some(v),
        Some(r) => lookup(v.as_table()?, r),
    }
}

/// Set the value at a dotted key (creating sections as needed).
pub fn set(table: &mut toml::Table, key: &str, value: toml::Value) {
    match key.split_once('.') {
        None => {
            table.insert(key.to_string(), value);
        }
        Some((first, rest)) => {
            let sub = table.entry(first.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
            if !sub.is_table() {
                *sub = toml::Value::Table(toml::Table::new());
            }
            set(sub.as_table_mut().expect("made a table"), rest, value)
        }
    }
}

/// A value as the messages print it.
pub fn fmt_value(v: &toml::Value) -> String {
    match v {
        toml::Value::Float(x) => fmt_num(*x),
        toml::Value::String(s) => format!("\"{s}\""),
        other => other.to_string(),
    }
}

/// The first field used by `uses` whose value in `table` (a serialised case) is out of its range:
/// `(field, value, allowed)`.
pub fn check_ranges(table: &toml::Table, uses: Uses) -> Option<(&'static Field, String)> {
    FIELDS.iter().filter(|fd| fd.uses.meets(uses)).find_map(|fd| {
        let v = lookup(table, fd.key)?;
        (!fd.admits(v)).then(|| (fd, fmt_value(v)))
    })
}

/// The case-file reference page (`docs/reference/case-files.md`).
pub fn reference_markdown() -> String {
    let mut s = String::new();
    s.push_str("# Case-file reference\n\n");
    s.push_str(
        "A case file is TOML: one table per section below. Lengths are in the case's length unit \
         `fluid.length_unit` (1 cm in the thesis' files), everything else in SI. Unknown keys, values of the \
         wrong type and values out of range are refused with a one-line message naming the field, the value \
         and the allowed range (exit status 2), before anything is computed. A field is checked only by the \
         commands that use it (column *used by*): an RFT-only setting cannot stop a finite-element run.\n\n",
    );
    s.push_str(
        "This page is generated from the schema in `src/case/schema.rs` (`helisim fields --markdown`); a \
         test fails when the two disagree. Rules that involve several fields (the tail and the body must \
         clear the wall, the mesh must resolve the filament, ...) are listed at the end.\n\n",
    );
    for (section, doc) in SECTIONS {
        let _ = writeln!(s, "## [{section}]\n\n{}.\n", capitalise(doc));
        s.push_str("| field | type | unit | default | allowed | used by | meaning |\n");
        s.push_str("|---|---|---|---|---|---|---|\n");
        for fd in FIELDS.iter().filter(|fd| fd.split().0 == section) {
            let allowed = match fd.kind {
                Kind::Choice(c) => quoted_list(c),
                Kind::Bool => "true, false".into(),
                Kind::Text if fd.range == Range::Any => "any string".into(),
                _ => fd.range.describe(),
            };
            let kind = match fd.kind {
                Kind::Choice(_) => "choice",
                Kind::Number => "number",
                Kind::Integer => "integer",
                Kind::Bool => "bool",
                Kind::Text => "string",
            };
            let _ = writeln!(
                s,
                "| `{}` | {kind} | {} | {} | {allowed} | {} | {} |",
                fd.split().1,
                if fd.unit.is_empty() { "-" } else { fd.unit },
                fd.default.describe(),
                fd.uses.names(),
                fd.doc
            );
        }
        s.push('\n');
    }
    s.push_str("## Rules across fields\n\n");
    for rule in super::checks::RULES {
        let _ = writeln!(
            s,
            "- {} (checked for: {}).",
            rule.text.split_whitespace().collect::<Vec<_>>().join(" "),
            rule.uses.names()
        );
    }
    s
}

/// Every field, one line each, for the terminal (`helisim fields`).
pub fn fields_table() -> String {
    let mut s = String::new();
    for fd in FIELDS {
        let allowed = match fd.kind {
            Kind::Choice(c) => quoted_list(c),
            Kind::Bool => "true, false".into(),
            Kind::Text => "a string".into(),
            _ => fd.range.describe(),
        };
        let unit = if fd.unit.is_empty() { String::new() } else { format!(" [{}]", fd.unit) };
        let _ = writeln!(
            s,
            "{:<34} {}{unit}; default {}; allowed {allowed}; used by {}",
            fd.key,
            fd.doc,
            fd.default.describe(),
            fd.uses.names()
        );
    }
    s.push_str("Rules across fields: `helisim fields --markdown` (docs/reference/case-files.md).");
    s
}

fn capitalise(s: &str) -> String {
    let mut c = s.chars();
    c.next().map_or(String::new(), |first| first.to_uppercase().collect::<String>() + c.as_str())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_field_lives_in_a_known_section_and_is_defined_once() {
        for (i, fd) in FIELDS.iter().enumerate() {
            assert!(is_section(fd.split().0), "{}", fd.key);
            assert!(FIELDS[..i].iter().all(|g| g.key != fd.key), "{} twice", fd.key);
            if let Some(v) = fd.default_value() {
                assert!(fd.admits(&v), "{}: the default is out of its own range", fd.key);
            }
        }
    }

    #[test]
    fn numbers_print_short_and_readable() {
        assert_eq!(fmt_num(0.02), "0.02");
        assert_eq!(fmt_num(1e-3), "1e-3");
        assert_eq!(fmt_num(1e-14), "1e-14");
        assert_eq!(fmt_num(1e6), "1e6");
        assert_eq!(fmt_num(1e308), "1e308");
        assert_eq!(fmt_num(4.0), "4");
    }
}
