//! The thesis' robots as case files: one per robot and data set, built from the embedded
//! reference tables. `helisim cases --out cases` writes them; a test checks that the files in
//! `cases/` are exactly what this module produces, so the two cannot drift apart.

use crate::case::*;
use crate::reference::{Table, TableError};

/// Channel radius of the thesis' channel 1 or 2 (length units of 1 cm).
pub fn channel_radius(channel: u8) -> f64 {
    if channel == 1 {
        1.8
    } else {
        1.2
    }
}

/// The thesis' RFT settings for a channel (Tables/eqs 5.1, 5.2, 5.6, 5.7 and the reconstruction
/// in `cases/reference/README.md`).
pub fn thesis_rft(channel: u8) -> RftSettings {
    let (li, la, offset) =
        if channel == 1 { ((9.0, 2.83e-4), (9.0, 2.27e-4), 1.2) } else { ((119.36, 3.4e-4), (128.5, 2.267e-4), 0.0) };
    RftSettings {
        variant: RftVariant::Thesis,
        coefficients: Coefficients::Lighthill,
        body_drag: BodyDrag::Tuned,
        tuned_viscosity: 5.6,
        lighthill: LighthillSettings {
            drag: TunedDrag { axial_drag: li.0, rotational_drag: li.1 },
            thesis_viscosity: Some(5.7494),
            periods: 10.0,
        },
        lauga: LaugaSettings { drag: TunedDrag { axial_drag: la.0, rotational_drag: la.1 }, helix_axis_offset: offset },
        trajectory_revolutions: 10.0,
    }
}

/// A thesis robot in a set, with tail geometry in mm and the tail frequency in Hz.
fn thesis_case(name: &str, set: CaseSet, b_mm: f64, lambda_mm: f64, f_hz: f64, notes: String) -> Case {
    let channel = set.channel().expect("thesis sets have a channel");
    Case {
        case: CaseInfo { name: name.to_string(), set, notes },
        fluid: Fluid { density: 900.0, viscosity: 5.6, frequency: f_hz, length_unit: 0.01 },
        channel: Channel { radius: channel_radius(channel), length: 50.0 },
        body: Body { radius: 0.79, cylinder_length: 3.21, nose: Nose::Hemisphere },
        tail: Tail {
            amplitude: b_mm / 10.0,
            wavelength: lambda_mm / 10.0,
            length: 4.8,
            filament_radius: 0.05,
            envelope: EnvelopeKind::Exponential,
            envelope_rate: None,
            envelope_width: None,
            handedness: HandednessKind::Left,
            phase_deg: 0.0,
        },
        placement: Placement { offset: if set == CaseSet::Channel1Offcenter { 0.4 } else { 0.0 } },
        rft: thesis_rft(channel),
        mesh: MeshSettings::default(),
        solver: SolverSettings::default(),
        ale: crate::case::AleSettings {
            motion: if set == CaseSet::Channel1Offcenter {
                crate::case::AleMotion::Wave
            } else {
                crate::case::AleMotion::RigidRotation
            },
            ..Default::default()
        },
        output: OutputSettings::default(),
    }
}

fn num(t: &Table, key: &str, col: &str) -> Result<f64, TableError> {
    t.number(key, col)?.ok_or_else(|| TableError::NotANumber {
        table: t.name.clone(),
        row: key.into(),
        column: col.into(),
        value: String::new(),
    })
}

/// Every thesis case: 15 + 9 experiments, and the CFD sets (15 channel-1 center, 11 off-center,
/// 5 channel-2 center). COMSOL rows flagged as duplicates in the source are left out.
pub fn thesis_cases() -> Result<Vec<Case>, TableError> {
    let mut out = Vec::new();
    for (table, set) in
        [("experiments_channel1", CaseSet::Channel1Experiment), ("experiments_channel2", CaseSet::Channel2Experiment)]
    {
        let t = Table::builtin(table)?;
        for key in t.keys() {
            let mut notes = format!("Thesis experiment ({table}.csv): measured tail frequency.");
            if let Some(flag) = t.flag(key) {
                notes.push_str(&format!(" Data flag: {flag}."));
            }
            out.push(thesis_case(
                key,
                set,
                num(&t, key, "amplitude_mm")?,
                num(&t, key, "wavelength_mm")?,
                num(&t, key, "f_hz")?,
                notes,
            ));
        }
    }
    for (table, set) in [
        ("comsol_channel1_center", CaseSet::Channel1Center),
        ("comsol_channel1_offcenter", CaseSet::Channel1Offcenter),
        ("comsol_channel2_center", CaseSet::Channel2Center),
    ] {
        let t = Table::builtin(table)?;
        for key in t.keys() {
            let flag = t.flag(key);
            if flag.is_some_and(|f| f.contains("duplicate")) {
                continue;
            }
            let mut notes = format!("Thesis COMSOL set ({table}.csv): frequency of the COMSOL run.");
            if let Some(flag) = flag {
                notes.push_str(&format!(" Data flag: {flag}."));
            }
            out.push(thesis_case(
                key,
                set,
                num(&t, key, "B")? * 10.0,
                num(&t, key, "lambda")? * 10.0,
                num(&t, key, "f")?,
                notes,
            ));
        }
    }
    Ok(out)
}

/// File name of a case: the robot name with `*` spelled `star` (`B3*` -> `B3star.toml`).
pub fn file_name(case: &Case) -> String {
    format!("{}.toml", case.case.name.replace('*', "star"))
}

fn opt_line(key: &str, v: Option<f64>, comment: &str) -> String {
    match v {
        Some(v) => format!("{key} = {}   # {comment}\n", toml_num(v)),
        None => format!("# {key} =   # {comment}\n"),
    }
}

fn toml_num(v: f64) -> String {
    let s = format!("{v:?}");
    if s.contains('.') || s.contains('e') || s.contains("inf") || s.contains("NaN") {
        s
    } else {
        format!("{s}.0")
    }
}

fn kebab<T: serde::Serialize>(v: &T) -> String {
    serde_json::to_value(v).ok().and_then(|j| j.as_str().map(str::to_string)).unwrap_or_default()
}

/// A case as a commented TOML file (every field written out, with its unit).
pub fn render(case: &Case) -> String {
    let c = case;
    let mut s = String::new();
    s.push_str("# helisim case file. Fields, units, defaults and ranges: docs/case-files.md\n");
    s.push_str("# Lengths are in units of fluid.length_unit (1 cm); SI otherwise.\n\n");
    s.push_str("[case]\n");
    s.push_str(&format!("name = {:?}\n", c.case.name));
    s.push_str(&format!("set = {:?}\n", c.case.set.as_str()));
    s.push_str(&format!("notes = {:?}\n\n", c.case.notes));
    s.push_str("[fluid]\n");
    s.push_str(&format!("density = {}   # kg/m^3\n", toml_num(c.fluid.density)));
    s.push_str(&format!("viscosity = {}   # Pa s\n", toml_num(c.fluid.viscosity)));
    s.push_str(&format!("frequency = {}   # Hz, tail rotation rate in the lab frame\n", toml_num(c.fluid.frequency)));
    s.push_str(&format!("length_unit = {}   # m\n\n", toml_num(c.fluid.length_unit)));
    s.push_str("[channel]\n");
    s.push_str(&format!("radius = {}\n", toml_num(c.channel.radius)));
    s.push_str(&format!("length = {}\n\n", toml_num(c.channel.length)));
    s.push_str("[body]\n");
    s.push_str(&format!("radius = {}\n", toml_num(c.body.radius)));
    s.push_str(&format!("cylinder_length = {}\n", toml_num(c.body.cylinder_length)));
    s.push_str(&format!("nose = {:?}\n\n", kebab(&c.body.nose)));
    s.push_str("[tail]\n");
    s.push_str(&format!("amplitude = {}\n", toml_num(c.tail.amplitude)));
    s.push_str(&format!("wavelength = {}\n", toml_num(c.tail.wavelength)));
    s.push_str(&format!("length = {}   # apparent (axial) length\n", toml_num(c.tail.length)));
    s.push_str(&format!("filament_radius = {}\n", toml_num(c.tail.filament_radius)));
    s.push_str(&format!("envelope = {:?}   # exponential | gaussian | uniform\n", kebab(&c.tail.envelope)));
    s.push_str(&opt_line("envelope_rate", c.tail.envelope_rate, "C of B(1 - exp(-C s)); default 100 / length"));
    s.push_str(&opt_line("envelope_width", c.tail.envelope_width, "s0 of B(1 - exp(-(s/s0)^2)); default 0.3"));
    s.push_str(&format!("handedness = {:?}\n", kebab(&c.tail.handedness)));
    s.push_str(&format!("phase_deg = {}\n\n", toml_num(c.tail.phase_deg)));
    s.push_str("[placement]\n");
    s.push_str(&format!(
        "offset = {}   # swimmer axis from channel axis, towards -z\n\n",
        toml_num(c.placement.offset)
    ));
    let r = &c.rft;
    s.push_str("[rft]\n");
    s.push_str(&format!("variant = {:?}   # thesis | corrected\n", kebab(&r.variant)));
    s.push_str(&format!("coefficients = {:?}   # lighthill | lauga\n", kebab(&r.coefficients)));
    s.push_str(&format!("body_drag = {:?}   # tuned | prolate\n", kebab(&r.body_drag)));
    s.push_str(&format!(
        "tuned_viscosity = {}   # Pa s, viscosity at which the tuned drags were fitted\n",
        toml_num(r.tuned_viscosity)
    ));
    s.push_str(&format!("trajectory_revolutions = {}\n\n", toml_num(r.trajectory_revolutions)));
    s.push_str("[rft.lighthill]\n");
    s.push_str(&format!("axial_drag = {}   # kg/s, tuned body drag\n", toml_num(r.lighthill.drag.axial_drag)));
    s.push_str(&format!(
        "rotational_drag = {}   # kg m^2/s, tuned body rotation drag\n",
        toml_num(r.lighthill.drag.rotational_drag)
    ));
    s.push_str(&opt_line(
        "thesis_viscosity",
        r.lighthill.thesis_viscosity,
        "Pa s, the viscosity the thesis' Cn, Ct imply",
    ));
    s.push_str(&format!(
        "periods = {}   # upper limit 2 pi periods of Lighthill's integrals\n\n",
        toml_num(r.lighthill.periods)
    ));
    s.push_str("[rft.lauga]\n");
    s.push_str(&format!("axial_drag = {}   # kg/s\n", toml_num(r.lauga.drag.axial_drag)));
    s.push_str(&format!("rotational_drag = {}   # kg m^2/s\n", toml_num(r.lauga.drag.rotational_drag)));
    s.push_str(&format!(
        "helix_axis_offset = {}   # helix axis from channel axis in the wall-distance average\n\n",
        toml_num(r.lauga.helix_axis_offset)
    ));
    s.push_str("[mesh]\n");
    s.push_str(&format!("preset = {:?}   # coarse | standard | fine\n", kebab(&c.mesh.preset)));
    s.push_str(&format!("tail_form = {:?}   # helix | straight\n", kebab(&c.mesh.tail_form)));
    s.push_str("# shell = false   # the helical tube's shell of prisms is the default (layers by preset); false: isotropic mesh\n");
    s.push_str("# refill_above = 120000   # economy fill: above this many tetrahedra the carved part is refilled (preset's: 120000, none at fine); 0: never\n");
    s.push_str(
        "# tail_size =   # explicit sizes replace the preset's: tail_size, body_size, wall_size, far_size, grading, far_aspect\n\n",
    );
    s.push_str("[solver]\n");
    s.push_str(&format!("tail_model = {:?}   # rigid-helix | travelling-wave\n", kebab(&c.solver.tail_model)));
    s.push_str(&format!("phases = {}   # tail phases per revolution (off-center cases)\n\n", c.solver.phases));
    let a = &c.ale;
    s.push_str("[ale]   # transient ALE Navier-Stokes (`helisim ale`)\n");
    s.push_str(&format!(
        "motion = {:?}   # wave (thesis: straight cylinder deformed) | rigid-rotation (mesh turns with the tail; off the axis with a radial wall map; tail kinematics from solver.tail_model)\n",
        kebab(&a.motion)
    ));
    s.push_str(&format!("steps_per_revolution = {}\n", a.steps_per_revolution));
    s.push_str(&format!("revolutions = {}\n\n", toml_num(a.revolutions)));
    s.push_str("[output]\n");
    s.push_str(&format!("vtk = {}\n", c.output.vtk));
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thesis_sets_have_the_expected_sizes() {
        let cases = thesis_cases().unwrap();
        let count = |s| cases.iter().filter(|c| c.case.set == s).count();
        assert_eq!(count(CaseSet::Channel1Experiment), 15);
        assert_eq!(count(CaseSet::Channel2Experiment), 9);
        assert_eq!(count(CaseSet::Channel1Center), 15);
        assert_eq!(count(CaseSet::Channel1Offcenter), 11);
        assert_eq!(count(CaseSet::Channel2Center), 5);
    }

    #[test]
    fn rendered_files_parse_back_to_the_same_case() {
        for case in thesis_cases().unwrap() {
            let text = render(&case);
            let back = Case::from_toml_str(&text, "rendered").unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(back, case);
        }
    }
}
