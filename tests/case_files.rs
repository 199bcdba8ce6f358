//! The case files in `cases/`: generated from the reference tables, valid, and every kind of bad
//! input rejected with a clear one-line error.

use helisim::case::{Case, CaseError};
use helisim::catalogue;

use crate::util::{repo, MINIMAL_CASE};

#[test]
fn checked_in_case_files_are_what_the_catalogue_generates() {
    for case in catalogue::thesis_cases().unwrap() {
        let p = repo().join("cases").join(case.case.set.as_str()).join(catalogue::file_name(&case));
        let text = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e} (run `helisim cases`)", p.display()));
        assert_eq!(text, catalogue::render(&case), "{} is stale: run `helisim cases --out cases`", p.display());
    }
}

#[test]
fn every_checked_in_case_file_loads() {
    let cases = helisim::case::load_cases(&[repo().join("cases")], helisim::case::Uses::ALL).unwrap();
    assert_eq!(cases.len(), 15 + 9 + 15 + 11 + 5);
}

#[test]
fn minimal_case_takes_documented_defaults() {
    let c = Case::from_toml_str(MINIMAL_CASE, "min").unwrap();
    assert_eq!(c.fluid.viscosity, 5.6);
    assert_eq!(c.fluid.density, 900.0);
    assert_eq!(c.channel.length, 50.0);
    assert_eq!(c.body.radius, 0.79);
    assert_eq!(c.tail.length, 4.8);
    assert_eq!(c.tail.filament_radius, 0.05);
    assert_eq!(c.tail.envelope_rate(), 100.0 / 4.8);
}

fn error_of(text: &str) -> CaseError {
    Case::from_toml_str(text, "bad.toml").expect_err("must be rejected")
}

fn assert_one_line_naming(e: &CaseError, needles: &[&str]) {
    let msg = e.to_string();
    assert!(!msg.contains('\n'), "not one line: {msg}");
    for n in needles {
        assert!(msg.contains(n), "`{msg}` does not mention `{n}`");
    }
}

#[test]
fn malformed_toml_is_rejected_with_its_location() {
    let e = error_of("[case]\nname = \"x\n");
    assert!(matches!(e, CaseError::Parse { .. }));
    assert_one_line_naming(&e, &["bad.toml", "line"]);
}

#[test]
fn unknown_key_is_rejected_by_name() {
    let text = MINIMAL_CASE.replace("wavelength = 1.6", "wavelength = 1.6\namplitud = 0.3");
    assert_one_line_naming(&error_of(&text), &["tail", "amplitud"]);
}

#[test]
fn missing_field_is_rejected_by_name() {
    let text = MINIMAL_CASE.replace("frequency = 2.0", "");
    assert_one_line_naming(&error_of(&text), &["fluid", "frequency"]);
}

#[test]
fn wrong_type_is_rejected_by_field() {
    let text = MINIMAL_CASE.replace("amplitude = 0.2", "amplitude = \"big\"");
    assert_one_line_naming(&error_of(&text), &["tail.amplitude"]);
}

#[test]
fn non_positive_lengths_are_rejected() {
    for (from, to, field) in [
        ("wavelength = 1.6", "wavelength = 0.0", "tail.wavelength"),
        ("radius = 1.8", "radius = -1.8", "channel.radius"),
        ("frequency = 2.0", "frequency = 0.0", "fluid.frequency"),
    ] {
        let e = error_of(&MINIMAL_CASE.replace(from, to));
        assert!(matches!(e, CaseError::Range { .. }), "{e}");
        assert_one_line_naming(&e, &[field, "> 0"]);
    }
}

#[test]
fn tail_reaching_the_wall_is_rejected_before_anything_runs() {
    // 1.76 + 0.05 > 1.8.
    let e = error_of(&MINIMAL_CASE.replace("amplitude = 0.2", "amplitude = 1.76"));
    assert_one_line_naming(&e, &["tail.amplitude", "1.76", "1.75", "wall"]);
    // With an offset the limit moves: 0.4 + 1.4 + 0.05 > 1.8.
    let text = format!("{}\n[placement]\noffset = 0.4\n", MINIMAL_CASE.replace("amplitude = 0.2", "amplitude = 1.4"));
    assert_one_line_naming(&error_of(&text), &["tail.amplitude", "1.35"]);
}

#[test]
fn body_wider_than_the_channel_is_rejected() {
    let text = MINIMAL_CASE.replace("radius = 1.8", "radius = 0.7");
    assert_one_line_naming(&error_of(&text), &["body.radius", "0.79", "< channel.radius"]);
}

#[test]
fn out_of_range_ale_settings_name_the_field_and_the_range() {
    let with = |section: &str| format!("{MINIMAL_CASE}\n[ale]\n{section}\n");
    let c = Case::from_toml_str(&with(""), "min").unwrap();
    assert_eq!((c.ale.steps_per_revolution, c.ale.revolutions), (16, 1.5));
    assert_eq!(c.ale.outer_radius_of(&c), c.channel.radius);
    for (section, field, range) in [
        ("steps_per_revolution = 2", "ale.steps_per_revolution", "4 to 100000"),
        ("revolutions = 0", "ale.revolutions", "> 0"),
        ("picard_iterations = 0", "ale.picard_iterations", "1 to 50"),
        ("gmres_tolerance = 0.1", "ale.gmres_tolerance", "1e-14 to 1e-3"),
        ("outer_radius = 0.1", "ale.outer_radius", "> tail.amplitude + tail.filament_radius"),
        ("tip_box = 30", "ale.tip_box", "the channel behind the tail"),
    ] {
        let e = error_of(&with(section));
        assert_one_line_naming(&e, &[field, range]);
    }
    // Off the axis the rotating mesh maps the turned wall back (ale::motion::WallMap): accepted.
    let off = format!("{}\n[placement]\noffset = 0.4\n", with("motion = \"rigid-rotation\""));
    assert!(Case::from_toml_str(&off, "off").is_ok());
}

/// The helical tube's shelled mesh is graded at 1.0 and every mesh without the shell at 0.8
/// (`meshing::swimmer::ISOTROPIC_GRADING`): `shell = false` must not inherit the shelled mesh's
/// grading, whose measurements (docs/methods/meshing.md, "The grading of the shelled mesh") hold with the
/// shell only. An explicit grading replaces either.
#[test]
fn only_the_shelled_mesh_takes_the_faster_grading() {
    use meshing::geometry::TailShape;
    let with = |section: &str| format!("{MINIMAL_CASE}\n[mesh]\n{section}\n");
    let sizes = |section: &str, tail| Case::from_toml_str(&with(section), "min").unwrap().mesh.sizes(tail);
    let shelled = sizes("", TailShape::Helical);
    assert!(shelled.shell.is_some());
    assert_eq!(shelled.grading, 1.0);
    let isotropic = sizes("shell = false", TailShape::Helical);
    assert_eq!((isotropic.shell, isotropic.grading), (None, meshing::swimmer::ISOTROPIC_GRADING));
    assert_eq!((isotropic.tail, isotropic.body), (shelled.tail, shelled.body));
    // The straight cylinder is the travelling wave's form (the rigid helix turns the helical tube).
    assert_eq!(
        sizes("tail_form = \"straight\"\n[solver]\ntail_model = \"travelling-wave\"", TailShape::Straight).grading,
        0.8
    );
    assert_eq!(sizes("", TailShape::Sheared).grading, 0.8);
    assert_eq!(sizes("shell = false\ngrading = 1.2", TailShape::Helical).grading, 1.2);
    assert_eq!(sizes("grading = 0.6", TailShape::Helical).grading, 0.6);
}

#[test]
fn explicit_mesh_sizes_replace_the_presets_and_are_range_checked() {
    let with = |section: &str| format!("{MINIMAL_CASE}\n[mesh]\n{section}\n");
    let helical = meshing::geometry::TailShape::Helical;
    let preset = Case::from_toml_str(&with("preset = \"coarse\""), "min").unwrap().mesh.sizes(helical);
    let c = Case::from_toml_str(&with("preset = \"coarse\"\ntail_size = 0.05\ngrading = 0.5"), "min").unwrap();
    let s = c.mesh.sizes(helical);
    assert_eq!((s.tail, s.root, s.grading), (0.05, 0.05, 0.5));
    assert_eq!((s.body, s.wall, s.far), (preset.body, preset.wall, preset.far));
    for (section, field, range) in [
        ("tail_size = 0.001", "mesh.tail_size", "0.02 to 0.2"),
        ("body_size = 0", "mesh.body_size", "0.05 to 1"),
        ("wall_size = nan", "mesh.wall_size", "0.2 to 4"),
        ("far_size = 10", "mesh.far_size", "0.3 to 4"),
        ("grading = -1", "mesh.grading", "0.2 to 2"),
        // Consistent with each other: nothing coarser than the far field.
        ("wall_size = 2.0", "mesh.wall_size", "<= the far-field size 1"),
        ("body_size = 0.5\nfar_size = 0.4", "mesh.body_size", "<= the far-field size 0.4"),
    ] {
        assert_range_error(&with(section), field, range);
    }
}

/// `text` is rejected as out of range, in one line naming `field` and `range`.
fn assert_range_error(text: &str, field: &str, range: &str) {
    let e = error_of(text);
    assert!(matches!(e, CaseError::Range { .. }), "{e}");
    assert_one_line_naming(&e, &[field, range]);
}

#[test]
fn tail_shell_settings_reach_the_mesher_and_are_range_checked() {
    let with = |section: &str| format!("{MINIMAL_CASE}\n[mesh]\n{section}\n");
    let helical = meshing::geometry::TailShape::Helical;
    use meshing::geometry::TailShape;
    use meshing::shell::Shell;
    // The helical tube's default is the shell at ratio 2; `shell = false` is the isotropic mesh; the
    // straight and sheared cylinders take none.
    let default = Case::from_toml_str(&with(""), "min").unwrap();
    assert_eq!(default.mesh.sizes(helical).shell, Some(Shell { ratio: 2.0, layers: 2, size: 1.15 }));
    // Its layers follow the preset (one at the coarse preset, three at the fine one), unless set.
    for (preset, layers) in [("coarse", 1), ("fine", 3)] {
        let c = Case::from_toml_str(&with(&format!("preset = \"{preset}\"")), "min").unwrap();
        assert_eq!(c.mesh.sizes(helical).shell, Some(Shell { ratio: 2.0, layers, size: 1.15 }), "{preset}");
        let c = Case::from_toml_str(&with(&format!("preset = \"{preset}\"\nshell_layers = 2")), "min").unwrap();
        assert_eq!(c.mesh.sizes(helical).shell.map(|s| s.layers), Some(2), "{preset} with shell_layers = 2");
    }
    assert_eq!(default.mesh.sizes(TailShape::Sheared).shell, None, "the sheared cylinder takes no shell");
    let off = Case::from_toml_str(&with("shell = false"), "min").unwrap();
    assert_eq!(off.mesh.sizes(helical).shell, None, "shell = false meshes isotropically");
    let straight =
        Case::from_toml_str(&with("tail_form = \"straight\"\n[solver]\ntail_model = \"travelling-wave\""), "min")
            .unwrap();
    assert_eq!(straight.mesh.sizes(TailShape::Straight).shell, None);
    let c = Case::from_toml_str(&with("shell_ratio = 2.5\nshell_layers = 4"), "min").unwrap();
    assert_eq!(c.mesh.sizes(helical).shell, Some(Shell { ratio: 2.5, layers: 4, size: 1.15 }));
    let c =
        Case::from_toml_str(&with("shell = true\nshell_ratio = 3\nshell_layers = 2\nshell_size = 1"), "min").unwrap();
    assert_eq!(c.mesh.sizes(helical).shell, Some(Shell { ratio: 3.0, layers: 2, size: 1.0 }));
    for (section, field, range) in [
        ("shell_ratio = 1.2", "mesh.shell_ratio", "2 to 3.5"),
        ("shell_ratio = 5", "mesh.shell_ratio", "2 to 3.5"),
        ("shell_ratio = 3\nshell_layers = 0", "mesh.shell_layers", "1 to 6"),
        ("shell_ratio = 3\nshell_size = 2", "mesh.shell_size", "0.8 to 1.3"),
        ("shell_ratio = 3\nshell_size = nan", "mesh.shell_size", "0.8 to 1.3"),
        ("shell_ratio = 3\ntail_form = \"straight\"", "mesh.shell_ratio", "helical tube"),
        ("shell = true\ntail_form = \"straight\"", "mesh.shell", "helical tube"),
        ("shell = false\nshell_ratio = 3", "mesh.shell_ratio", "mesh.shell = false"),
        // The default shell at an explicit tail size it does not fit: the error says how out.
        ("tail_size = 0.1", "mesh.shell_size", "mesh.shell = false"),
        ("tail_size = 0.2", "mesh.shell_size", "none at the tail size 0.2: at most 0.500"),
        ("tail_size = 0.2", "mesh.shell_size", "a tail size of at most 0.0870"),
        // The offset tube's elements within twice its radius: at the coarse preset (tail size
        // 0.0825) a size factor of 1.3 made 12 of the 55 case files' meshes fail.
        ("shell_size = 1.3\npreset = \"coarse\"", "mesh.shell_size", "0.8 to 1.212"),
        ("shell_ratio = 2\nshell_size = 1.05\ntail_size = 0.1", "mesh.shell_size", "0.8 to 1.000"),
    ] {
        assert_range_error(&with(section), field, range);
    }
    // The same factor at the standard preset's tail size (0.055) is within it, and so is the
    // default 1.15 at the coarse one; without the shell any tail size in range is.
    for section in ["shell_size = 1.3", "preset = \"coarse\"", "tail_size = 0.1\nshell = false"] {
        Case::from_toml_str(&with(section), "min").unwrap();
    }
    // The mesher refuses it too (for callers of the library that build their sizes themselves).
    let d = helisim::swimming::domain(&Case::from_toml_str(&with(""), "min").unwrap());
    let shell = meshing::shell::Shell { ratio: 2.0, layers: 1, size: 1.3 };
    let offset = meshing::shell::offset_tube(&d, shell).unwrap();
    assert!(meshing::shell::offset_tube_size(&offset, shell, 0.055, d.filament_radius).is_ok());
    let err = meshing::shell::offset_tube_size(&offset, shell, 0.0825, d.filament_radius).unwrap_err().to_string();
    assert!(err.contains("1.212") && err.contains("1.3"), "{err}");
}

/// `mesh.refill_above` (the economy fill's budget): the coarse and standard presets'
/// `meshing::swimmer::REFILL_ABOVE`, the fine preset's none; an explicit size turns it off (the
/// sizes then are the user's, not a preset's), unless it is set too; 0 is never; out of its
/// range it is refused by name.
#[test]
fn the_economy_fill_budget_follows_the_preset_and_is_range_checked() {
    use meshing::swimmer::REFILL_ABOVE;
    let with = |section: &str| format!("{MINIMAL_CASE}\n[mesh]\n{section}\n");
    let budget = |section: &str| {
        Case::from_toml_str(&with(section), "min")
            .unwrap()
            .mesh
            .sizes(meshing::geometry::TailShape::Helical)
            .refill_above
    };
    assert_eq!(budget(""), Some(REFILL_ABOVE));
    assert_eq!(budget("preset = \"coarse\""), Some(REFILL_ABOVE));
    assert_eq!(budget("preset = \"fine\""), None);
    assert_eq!(budget("tail_size = 0.05"), None, "explicit sizes keep their mesh unrefilled");
    assert_eq!(budget("far_size = 2.0\nrefill_above = 50000"), Some(50_000));
    assert_eq!(budget("refill_above = 0"), None, "0 is never");
    assert_eq!(budget("preset = \"fine\"\nrefill_above = 200000"), Some(200_000));
    for section in ["refill_above = 5", "refill_above = 20000000"] {
        assert_range_error(&with(section), "mesh.refill_above", "0 (never) or 10000 to 10000000");
    }
}
