//! No silent wrong result, no lost result, no crash on any input: each test is one way a careful
//! user found to break helisim, and what it does now.

use helisim::case::{Case, CaseError, Uses};

use crate::util::{case_path, helisim, tempdir, with_fields, write_cheap_case, MINIMAL_CASE};

fn refused(text: &str, uses: Uses) -> String {
    match Case::from_toml_str_for(text, "bad.toml", uses) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => {
            let msg = e.to_string();
            assert!(!msg.contains('\n'), "not one line: {msg}");
            msg
        }
    }
}

fn channel2(fields: &[(&str, &str)]) -> String {
    let text = std::fs::read_to_string(case_path("channel2-center", "B3*")).unwrap();
    with_fields(&text, fields)
}

#[test]
fn two_cases_of_one_set_and_name_in_a_sweep_are_refused_before_anything_runs() {
    let dir = tempdir();
    let b3 = std::fs::read_to_string(case_path("channel2-center", "B3*")).unwrap();
    std::fs::write(dir.path().join("a.toml"), with_fields(&b3, &[("tail.amplitude", "0.2")])).unwrap();
    std::fs::write(dir.path().join("b.toml"), with_fields(&b3, &[("tail.amplitude", "0.3")])).unwrap();
    let out = dir.path().join("out");
    let o = helisim(&["sweep", dir.path().to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("a.toml") && err.contains("b.toml") && err.contains("would both write"), "{err}");
    assert!(!out.join("summary.csv").exists());
}

/// A result folder with `result.json` but no completion marker (killed while its VTK files were
/// written, or a full disk) is redone, not skipped, and never summarised as a success.
#[test]
fn an_interrupted_result_is_redone_not_skipped() {
    let dir = tempdir();
    let case = write_cheap_case(dir.path());
    let out = dir.path().join("out");
    let b3 = out.join("channel1-center").join("B3");
    std::fs::create_dir_all(&b3).unwrap();
    let fake = r#"{"case":"B3","set":"channel1-center","model":"fem-mobility-rigid-helix","f_hz":3.27,"amplitude_mm":2.0,"wavelength_mm":16.0,"U_m_s":7.0e-4,"Omega_hz":0.09,"U_star":0.5,"Omega_star":0.17,"Q_star":-0.01,"U_over_V":0.01}"#;
    std::fs::write(b3.join("result.json"), fake).unwrap();
    let o = helisim(&["sweep", case.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    assert!(!summary.contains(",0.5,"), "the unfinished record was summarised: {summary}");
    assert!(b3.join("complete.json").exists());
}

#[test]
fn an_array_or_a_value_where_a_table_belongs_is_refused_by_name() {
    for bad in ["placement = [0.6, 99.0, \"junk\"]", "placement = []", "placement = 0.4"] {
        let e = refused(&format!("{bad}\n{MINIMAL_CASE}"), Uses::ALL);
        assert!(e.contains("`placement`") && e.contains("expected a table"), "{e}");
    }
    let e = refused(&MINIMAL_CASE.replace("[tail]", "[tail]\nphase_deg = [1, 2]"), Uses::ALL);
    assert!(e.contains("tail.phase_deg") && e.contains("expected a number"), "{e}");
}

/// What `check` accepts, the mesher meshes: the geometries that passed `check` and then gave
/// no tail (filament radius 1e-6), overlapping turns (wavelength 0.05) or a body 1e-4 from the
/// wall are refused before meshing, with the field, the value and the bound.
#[test]
fn geometry_the_mesher_cannot_mesh_is_refused_before_meshing() {
    let e = refused(&channel2(&[("tail.filament_radius", "1e-6"), ("mesh.shell", "false")]), Uses::RUN);
    assert!(e.contains("tail.filament_radius") && e.contains("1e-6") && e.contains("tail element size"), "{e}");
    let e = refused(&channel2(&[("tail.wavelength", "0.05"), ("mesh.shell", "false")]), Uses::ALL);
    assert!(e.contains("tail.wavelength") && e.contains("turns would touch"), "{e}");
    let e = refused(&channel2(&[("placement.offset", "0.3999")]), Uses::RUN);
    assert!(e.contains("placement.offset") && e.contains("meshes gaps down to 0.02"), "{e}");
    let e = refused(&channel2(&[("tail.amplitude", "1.149")]), Uses::RUN);
    assert!(e.contains("tail.amplitude") && e.contains("meshes gaps down to"), "{e}");
    // A tail whose root ramp bends more than the shell's offset tube allows (envelope width 0.1)
    // is refused by check, naming the way out, not by the mesher after the set-up.
    let narrow = channel2(&[("tail.envelope_width", "0.1")]);
    let e = refused(&narrow, Uses::RUN);
    assert!(e.contains("mesh.shell") && e.contains("rho kappa") && e.contains("false"), "{e}");
    Case::from_toml_str_for(&channel2(&[("tail.envelope_width", "0.1"), ("mesh.shell", "false")]), "ok", Uses::RUN)
        .unwrap();
    // The six-DOF balance moves the tail rigidly: not with the travelling wave.
    let e =
        refused(&channel2(&[("solver.motion", "\"free\""), ("solver.tail_model", "\"travelling-wave\"")]), Uses::RUN);
    assert!(e.contains("solver.motion") && e.contains("rigid"), "{e}");
    // The RFT has no mesh: the same offset is a valid RFT case.
    Case::from_toml_str_for(
        &channel2(&[("placement.offset", "0.3999"), ("rft.lauga.helix_axis_offset", "0")]),
        "ok",
        Uses::RFT,
    )
    .unwrap();
}

/// Values that kept every check happy and then crashed or failed late (a 1e308 channel radius,
/// viscosity or density) are out of their documented physical ranges, and print short.
#[test]
fn values_beyond_the_physical_ranges_are_refused_and_print_short() {
    for (field, value, printed) in [
        ("channel.radius", "1e308", "= 1e308 "),
        ("channel.radius", "1e4", "= 10000 "),
        ("fluid.viscosity", "1e308", "= 1e308 "),
        ("channel.length", "1e300", "= 1e300 "),
    ] {
        let e = refused(&channel2(&[(field, value)]), Uses::ALL);
        assert!(e.contains(field) && e.contains(printed) && e.len() < 300, "{e}");
    }
    let e = refused(&channel2(&[("fluid.density", "1e308")]), Uses::ALE);
    assert!(e.contains("fluid.density"), "{e}");
}

/// A setting only the RFT reads cannot stop a finite-element run (a user's B3 in a channel of
/// radius 1.4 with amplitude 0.25 keeps channel 1's Lauga offset of 1.2); `rft` still refuses it.
#[test]
fn an_rft_setting_does_not_stop_a_finite_element_run() {
    let text = std::fs::read_to_string(case_path("channel1-center", "B3")).unwrap();
    let own = with_fields(&text, &[("channel.radius", "1.4"), ("tail.amplitude", "0.25"), ("case.set", "\"custom\"")]);
    Case::from_toml_str_for(&own, "own.toml", Uses::RUN.or(Uses::MESH)).unwrap();
    let e = refused(&own, Uses::RFT);
    assert!(e.contains("rft.lauga.helix_axis_offset"), "{e}");
    let c = Case::from_toml_str_for(&own, "own.toml", Uses::MESH).unwrap();
    let w = c.warnings_for(Uses::RFT).join(" ");
    assert!(w.contains("channel.radius = 1.4") && w.contains("fitted"), "{w}");
}

#[test]
fn check_reports_each_command_and_exits_2_when_one_refuses() {
    let dir = tempdir();
    let text = std::fs::read_to_string(case_path("channel1-center", "B3")).unwrap();
    let own = dir.path().join("own.toml");
    std::fs::write(&own, with_fields(&text, &[("channel.radius", "1.4"), ("tail.amplitude", "0.25")])).unwrap();
    let o = helisim(&["check", own.to_str().unwrap()]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(2), "{out}");
    assert!(out.contains("valid for mesh, run, ale") && out.contains("refused by rft: field `rft.lauga"), "{out}");
    let o = helisim(&["check", "cases"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stdout));
    assert!(String::from_utf8_lossy(&o.stdout).contains("55 case files checked, 0 refused"));
}

/// `--out` pointing at a file is bad input found before any computing.
#[test]
fn an_unusable_output_folder_is_refused_before_computing() {
    let dir = tempdir();
    let file = dir.path().join("a-file");
    std::fs::write(&file, "x").unwrap();
    let t0 = std::time::Instant::now();
    let o = helisim(&["run", case_path("channel1-center", "B3").to_str().unwrap(), "--out", file.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("a-file") && err.contains("not a folder"), "{err}");
    assert!(t0.elapsed().as_secs_f64() < 2.0, "it meshed before looking at --out");
    assert_eq!(err.matches("a-file").count(), 1, "the path is said once: {err}");
}

/// A run whose factorisation cannot fit in the memory it may use is refused with the estimate,
/// before factorising (exit status 2), unless `--force`.
#[test]
fn a_run_that_cannot_fit_in_memory_is_refused_with_the_estimate() {
    let dir = tempdir();
    let case = case_path("channel1-center", "B3");
    let out = dir.path().join("out");
    let script = format!(
        "ulimit -v 1200000; exec {:?} run {:?} --out {:?}",
        env!("CARGO_BIN_EXE_helisim"),
        case.to_str().unwrap(),
        out.to_str().unwrap()
    );
    let o = std::process::Command::new("sh").args(["-c", &script]).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("needs about") && err.contains("GB") && err.contains("--force"), "{err}");
    assert!(!err.contains("panicked") && !err.contains("memory allocation"), "{err}");
}

mod fuzz {
    use super::*;
    use proptest::prelude::*;

    /// A mutation of the minimal case file: a field set to a value that may be out of range,
    /// of another type, or a table where a value belongs.
    fn mutation() -> impl Strategy<Value = (usize, String)> {
        let keys = helisim::case::schema::FIELDS.len();
        (
            0..keys,
            prop_oneof![
                (-1e3f64..1e3).prop_map(|v| format!("{v:?}")),
                prop_oneof![
                    Just("1e308"),
                    Just("-1e308"),
                    Just("nan"),
                    Just("inf"),
                    Just("0"),
                    Just("-0.0"),
                    Just("1e-300")
                ]
                .prop_map(str::to_string),
                (0i64..1_000_000).prop_map(|v| v.to_string()),
                prop_oneof![
                    Just("\"coarse\""),
                    Just("\"\""),
                    Just("true"),
                    Just("[1, 2]"),
                    Just("{ a = 1 }"),
                    Just("[]")
                ]
                .prop_map(str::to_string),
            ],
        )
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

        /// Parsing and validating any such file is an answer, never a panic.
        #[test]
        fn no_case_file_panics(edits in proptest::collection::vec(mutation(), 1..4)) {
            let mut doc: toml_edit::DocumentMut = MINIMAL_CASE.parse().unwrap();
            for (k, value) in &edits {
                let key = helisim::case::schema::FIELDS[*k].key;
                let (section, name) = key.rsplit_once('.').unwrap();
                let mut t = doc.as_table_mut();
                for part in section.split('.') {
                    t = t.entry(part).or_insert_with(toml_edit::table).as_table_mut().unwrap();
                }
                if let Ok(v) = value.parse::<toml_edit::Value>() {
                    t[name] = toml_edit::value(v);
                }
            }
            let text = doc.to_string();
            for uses in [Uses::ALL, Uses::RFT, Uses::RUN, Uses::ALE] {
                match Case::from_toml_str_for(&text, "fuzz.toml", uses) {
                    Ok(c) => { let _ = c.to_toml(); }
                    Err(CaseError::Range { .. } | CaseError::Parse { .. }) => {}
                    Err(e) => prop_assert!(false, "unexpected error {e}"),
                }
            }
        }
    }

    /// Cases around the valid ranges that `check` accepts are meshed at the coarse preset: a
    /// bounded sample here (each mesh takes a few seconds), the long run behind `--ignored`.
    fn accepted_cases_mesh(n: usize, seed: u64) {
        use proptest::strategy::ValueTree;
        use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
        let strategy = (
            0.0f64..0.45,  // amplitude
            0.3f64..5.0,   // wavelength
            0.02f64..0.08, // filament radius
            2.0f64..6.0,   // tail length
            0.0f64..0.5,   // offset
            1.1f64..2.2,   // channel radius
        );
        let mut runner =
            TestRunner::new_with_rng(Config::default(), TestRng::from_seed(RngAlgorithm::ChaCha, &[seed as u8; 32]));
        let mut meshed = 0;
        let mut tried = 0;
        while meshed < n && tried < 50 * n {
            tried += 1;
            let (b, l, r, len, off, rc) = strategy.new_tree(&mut runner).unwrap().current();
            let text = format!("{MINIMAL_CASE}\n[placement]\noffset = {off}\n[mesh]\npreset = \"coarse\"\n")
                .replace("amplitude = 0.2", &format!("amplitude = {b}"))
                .replace("wavelength = 1.6", &format!("wavelength = {l}\nfilament_radius = {r}\nlength = {len}"))
                .replace("radius = 1.8", &format!("radius = {rc}\nlength = 20.0"));
            let Ok(case) = Case::from_toml_str_for(&text, "sample.toml", Uses::MESH) else { continue };
            let m = helisim::app::mesh::build(&case);
            assert!(m.is_ok(), "check accepted a case the mesher refuses: {}\n{text}", m.err().unwrap());
            meshed += 1;
        }
        assert_eq!(meshed, n, "too few accepted samples");
    }

    #[test]
    fn a_sample_of_accepted_cases_meshes() {
        accepted_cases_mesh(4, 7);
    }

    #[test]
    #[ignore = "a long fuzz run: about 100 meshes"]
    fn accepted_cases_mesh_long_run() {
        accepted_cases_mesh(100, 11);
    }
}
