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
        channel: Channel { radius: channel_radius(channel), length: 50.0, ends: Ends::Open },
        body: Body { radius: 0.79, cylinder_length: 3.21, nose: Nose::Hemisphere },
        tail: Tail {
            amplitude: b_mm / 10.0,
            wavelength: lambda_mm / 10.0,
            length: 4.8,
            length_is: LengthIs::Apparent,
            filament_radius: 0.05,
            envelope: EnvelopeKind::Exponential,
            envelope_rate: None,
            envelope_width: None,
            handedness: HandednessKind::Left,
            phase_deg: 0.0,
        },
        placement: Placement { offset: if set == CaseSet::Channel1Offcenter { 0.4 } else { 0.0 }, axial: 0.0 },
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
        dynamics: crate::case::DynamicsSettings::default(),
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

fn toml_value(v: &toml::Value) -> String {
    match v {
        toml::Value::Float(x) => {
            let s = format!("{x:?}");
            if s.contains('.') || s.contains('e') || s.contains("inf") || s.contains("NaN") {
                s
            } else {
                format!("{s}.0")
            }
        }
        other => other.to_string(),
    }
}

/// A case as a commented TOML file, from the schema ([`crate::case::schema::FIELDS`]): every
/// field of the generated files' template with its value, unit and meaning, every other field
/// only where it differs from its default (the reference page lists them all).
pub fn render(case: &Case) -> String {
    use crate::case::schema::{FieldDefault, FIELDS, SECTIONS};
    let table = case.to_table();
    let mut s = String::new();
    s.push_str("# helisim case file. Every field, unit, default and range: docs/reference/case-files.md\n");
    s.push_str("# Lengths are in units of fluid.length_unit (1 cm); SI otherwise.\n");
    for (section, doc) in SECTIONS {
        let mut lines = Vec::new();
        for f in FIELDS.iter().filter(|f| f.split().0 == section) {
            let name = f.split().1;
            let unit = if f.unit.is_empty() { String::new() } else { format!("[{}] ", f.unit) };
            let value = crate::case::schema::lookup(&table, f.key);
            match (value, f.default) {
                (Some(v), d) if f.template || f.default_value().as_ref() != Some(v) || d == FieldDefault::Required => {
                    lines.push(format!("{name} = {}   # {unit}{}", toml_value(v), f.doc));
                }
                (None, FieldDefault::Unset(why)) if f.template => {
                    lines.push(format!("# {name} =   # {unit}{}; unset: {why}", f.doc));
                }
                _ => {}
            }
        }
        if !lines.is_empty() {
            s.push_str(&format!("\n[{section}]   # {doc}\n"));
            for l in lines {
                s.push_str(&l);
                s.push('\n');
            }
        }
    }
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
