//! The command line: outputs, exit codes, and that bad input writes nothing.

use crate::util::{case_path, cheap_case, helisim, tempdir, with_fields, MINIMAL_CASE};

#[test]
fn rft_json_has_the_documented_keys() {
    let p = case_path("channel2-experiment", "B3*");
    let out = helisim(&["rft", "--json", "--coefficients", "lauga", p.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let line = String::from_utf8(out.stdout).unwrap();
    let v: serde_json::Value = serde_json::from_str(line.trim()).unwrap();
    for key in ["case", "set", "model", "U_m_s", "Omega_hz", "U_star", "Omega_star", "Cn", "Ct", "U_over_V"] {
        assert!(v.get(key).is_some(), "missing {key} in {v}");
    }
    assert_eq!(v["case"], "B3*");
    assert_eq!(v["set"], "channel2-experiment");
    assert_eq!(v["model"], "rft-thesis-lauga");
}

#[test]
fn rft_on_a_folder_runs_every_case_in_order() {
    let out = helisim(&["rft", "--json", "cases/channel1-experiment"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let names: Vec<String> = text
        .lines()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap()["case"].as_str().unwrap().to_string())
        .collect();
    assert_eq!(names.len(), 15);
    assert_eq!(names[0], "A2");
    assert_eq!(names[14], "D6");
}

#[test]
fn bad_case_exits_2_with_one_line_and_writes_nothing() {
    let dir = tempdir();
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, MINIMAL_CASE.replace("amplitude = 0.2", "amplitude = 1.9")).unwrap();
    let good = case_path("channel1-experiment", "B3");
    let traj = dir.path().join("traj");
    let out = helisim(&["rft", good.to_str().unwrap(), bad.to_str().unwrap(), "--trajectory", traj.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("tail.amplitude") && err.contains("1.9"), "{err}");
    assert!(out.stdout.is_empty(), "computed before validating everything");
    assert!(!traj.exists(), "wrote output for a batch with a bad file");
}

#[test]
fn missing_file_is_an_input_error() {
    let out = helisim(&["rft", "no/such/case.toml"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no/such/case.toml"));
}

#[test]
fn compare_writes_tables_and_plots() {
    let dir = tempdir();
    let results = dir.path().join("rft.jsonl");
    let out = helisim(&["rft", "--json", "cases/channel1-experiment"]);
    std::fs::write(&results, &out.stdout).unwrap();
    let report = dir.path().join("report");
    let out = helisim(&[
        "compare",
        results.to_str().unwrap(),
        "-r",
        "rft_channel1",
        "-r",
        "cases/reference/experiments_channel1.csv",
        "-o",
        report.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let md = std::fs::read_to_string(report.join("comparison.md")).unwrap();
    assert!(md.contains("Relative difference from thesis RFT (Lighthill)"), "{md}");
    assert!(md.contains("| channel1-experiment | B3 |"), "{md}");
    let csv = std::fs::read_to_string(report.join("comparison.csv")).unwrap();
    assert!(csv.lines().count() > 15);
    for plot in ["U_m_s_by_robot", "Omega_hz_by_robot", "U_over_V_by_robot", "U_over_V_vs_B_over_lambda"] {
        let svg = std::fs::read_to_string(report.join("plots").join(format!("{plot}.svg"))).unwrap();
        assert!(svg.starts_with("<svg"), "{plot}");
        let png = std::fs::read(report.join("plots").join(format!("{plot}.png"))).unwrap();
        assert!(png.starts_with(b"\x89PNG"), "{plot}");
    }
}

#[test]
fn help_explains_the_commands() {
    let out = helisim(&["--help"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    for cmd in ["rft", "compare", "cases", "check", "mesh", "run", "sweep", "validate"] {
        assert!(text.contains(cmd), "{cmd}");
    }
}

#[test]
fn closed_stdout_is_not_a_panic() {
    // `helisim rft cases | head -1` used to panic with "failed printing to stdout".
    use std::io::{BufRead, BufReader};
    use std::process::{Command, Stdio};
    // 20 copies of the 55 cases print well over a pipe buffer (64 KiB), so the writer must
    // meet the closed pipe.
    let mut args = vec!["rft"];
    args.extend(std::iter::repeat_n("cases", 20));
    let mut child = Command::new(env!("CARGO_BIN_EXE_helisim"))
        .args(&args)
        .current_dir(crate::util::repo())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = String::new();
    BufReader::new(child.stdout.take().unwrap()).read_line(&mut first).unwrap();
    // The reader is dropped here, closing the pipe.
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert!(out.status.success(), "{:?} {err}", out.status);
}

#[test]
fn sweep_skips_a_complete_result_of_the_same_settings_and_continues_past_a_failing_case() {
    let dir = crate::util::tempdir();
    let cases = dir.path().join("cases");
    std::fs::create_dir_all(&cases).unwrap();
    std::fs::write(cases.join("B3.toml"), cheap_case("channel1-center", &[])).unwrap();
    let out = dir.path().join("out");
    let first = crate::util::helisim(&["sweep", cases.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(first.status.success(), "{}", String::from_utf8_lossy(&first.stderr));
    let record = std::fs::read_to_string(out.join("results.jsonl")).unwrap();
    // A case whose mesh file is cut in half: it passes `check` (the file exists), and fails when
    // it is read; the sweep reports it and goes on.
    let msh = dir.path().join("half.msh");
    std::fs::write(&msh, "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 10 1 10\n3 1 0 10\n1\n").unwrap();
    let bad = with_fields(
        &cheap_case("channel1-center", &[]),
        &[("case.name", "\"B2\""), ("mesh.file", &format!("{:?}", msh.to_str().unwrap()))],
    );
    std::fs::write(cases.join("B2.toml"), bad).unwrap();
    let o = crate::util::helisim(&["sweep", cases.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("B3: complete result of the same settings"), "{err}");
    assert!(err.contains("1 run") || err.contains("0 run"), "{err}");
    assert!(err.contains("1 failed") && err.contains("half.msh") && err.contains("line"), "{err}");
    let summary = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    assert!(summary.lines().count() == 2 && summary.contains("channel1-center,B3"), "{summary}");
    assert_eq!(std::fs::read_to_string(out.join("results.jsonl")).unwrap(), record, "the skipped result is kept");
}

#[test]
fn out_of_range_command_line_override_is_a_clear_error() {
    let dir = crate::util::tempdir();
    let out = dir.path().join("out");
    let case = crate::util::case_path("channel1-offcenter", "B3");
    let o = crate::util::helisim(&["run", case.to_str().unwrap(), "--phases", "0", "--out", out.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("solver.phases") && err.contains("1 to 360") && err.contains("command-line"), "{err}");
    assert!(!out.exists(), "nothing may be written");
}

#[test]
fn ale_writes_series_snapshots_and_a_checkpoint_and_restarts_from_it() {
    // A short run of a centre case end to end (B3, rotating mesh, thesis' travelling wave,
    // channel shortened to 16 to keep the mesh small), then a restart that continues it.
    let dir = crate::util::tempdir();
    let b3 = std::fs::read_to_string(crate::util::case_path("channel1-center", "B3")).unwrap();
    let short = b3.replacen("length = 50", "length = 16", 1);
    assert_ne!(short, b3);
    let case = dir.path().join("B3.toml");
    std::fs::write(&case, short).unwrap();
    let out = dir.path().join("out");
    let args = |revs: &str, restart: bool| {
        let mut a = vec![
            "ale".to_string(),
            case.to_str().unwrap().into(),
            "--preset".into(),
            "coarse".into(),
            "--motion".into(),
            "rigid-rotation".into(),
            "--tail-model".into(),
            "travelling-wave".into(),
            "--steps-per-revolution".into(),
            "4".into(),
            "--revolutions".into(),
            revs.into(),
            "--snapshot-every".into(),
            "1".into(),
            "--out".into(),
            out.to_str().unwrap().into(),
            "--json".into(),
        ];
        if restart {
            a.push("--restart".into());
        }
        a
    };
    let run = |a: Vec<String>| {
        let refs: Vec<&str> = a.iter().map(String::as_str).collect();
        let o = crate::util::helisim(&refs);
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        assert!(o.status.success(), "{err}");
        let rec: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        (rec, err)
    };
    let (rec, _) = run(args("0.5", false));
    assert_eq!(rec["model"], "fem-ale-rotating-travelling-wave");
    assert_eq!(rec["steps"], 2);
    let series = std::fs::read_to_string(out.join("series.csv")).unwrap();
    assert_eq!(series.lines().count(), 3, "{series}");
    assert!(series.starts_with("step,t,x_sw,U_star,Omega_star,Q_star"));
    let pvd = std::fs::read_to_string(out.join("flow.pvd")).unwrap();
    assert!(pvd.contains("snapshots/flow_00001.vtu") && pvd.contains("snapshots/flow_00002.vtu"), "{pvd}");
    assert!(out.join("snapshots/flow_00002.vtu").exists() && out.join("checkpoint.json").exists());
    let u2 = rec["U_star"].as_f64().unwrap();
    assert!(u2 > 0.0 && rec["Omega_star"].as_f64().unwrap() > 0.0, "{rec}");
    // Continue to one revolution: steps 3 and 4 only.
    let (rec, err) = run(args("1", true));
    assert!(err.contains("restarting from step 2"), "{err}");
    assert_eq!(rec["steps"], 4);
    let series = std::fs::read_to_string(out.join("series.csv")).unwrap();
    assert_eq!(series.lines().count(), 5);
    let pvd = std::fs::read_to_string(out.join("flow.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), 4, "{pvd}");
    assert!(rec["last_revolution"]["U_star"]["avg"].as_f64().unwrap() > 0.0);
    // A checkpoint of another run is refused.
    let mut other = args("1", true);
    other[9] = "8".into();
    let refs: Vec<&str> = other.iter().map(String::as_str).collect();
    let o = crate::util::helisim(&refs);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("belongs to another run"));
    // A restart cannot shorten the run: the checkpoint is at step 4, half a revolution is 2 steps.
    let run_err = |a: Vec<String>| {
        let refs: Vec<&str> = a.iter().map(String::as_str).collect();
        let o = crate::util::helisim(&refs);
        (o.status.code(), String::from_utf8_lossy(&o.stderr).into_owned())
    };
    let (code, err) = run_err(args("0.5", true));
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("cannot shorten a run"), "{err}");
    // The case file edited since the checkpoint (the viscosity, so mu* changes): refused.
    let edited = std::fs::read_to_string(&case).unwrap().replace("viscosity = 5.6", "viscosity = 0.56");
    std::fs::write(&case, &edited).unwrap();
    let (code, err) = run_err(args("1.5", true));
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("belongs to another run") && err.contains("case file"), "{err}");
    std::fs::write(&case, edited.replace("viscosity = 0.56", "viscosity = 5.6")).unwrap();
    // A checkpoint whose state was edited into other valid JSON: refused by its checksum.
    let cp = out.join("checkpoint.json");
    let mut v: serde_json::Value = serde_json::from_slice(&std::fs::read(&cp).unwrap()).unwrap();
    let x = v["state"]["speed"][0].as_f64().unwrap();
    v["state"]["speed"][0] = serde_json::json!(1000.0 * x);
    std::fs::write(&cp, serde_json::to_vec(&v).unwrap()).unwrap();
    let (code, err) = run_err(args("1.5", true));
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("checksum"), "{err}");
}

#[test]
fn ale_rejects_an_out_of_range_override_before_meshing() {
    // (A rotating mesh off the axis was refused here until it got its wall map; it is a valid
    // run now, so the bad input is an override out of range.)
    let dir = crate::util::tempdir();
    let out = dir.path().join("out");
    let case = crate::util::case_path("channel1-offcenter", "B3");
    let o = crate::util::helisim(&[
        "ale",
        case.to_str().unwrap(),
        "--motion",
        "rigid-rotation",
        "--steps-per-revolution",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("ale.steps_per_revolution") && err.contains("4 to 100000"), "{err}");
    assert!(!out.exists());
}

/// Two cheap centre cases in `dir`, B3 and a copy named B4.
fn write_cheap_cases(dir: &std::path::Path) {
    let cheap = cheap_case("channel1-center", &[]);
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join("B3.toml"), &cheap).unwrap();
    std::fs::write(dir.join("B4.toml"), with_fields(&cheap, &[("case.name", "\"B4\"")])).unwrap();
}

/// `helisim` with `args`, killed (and the test failed) if it has not finished in `limit`.
fn helisim_within(args: &[&str], limit: std::time::Duration) -> std::process::Output {
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_helisim"))
        .args(args)
        .current_dir(crate::util::repo())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    while child.try_wait().unwrap().is_none() {
        if t0.elapsed() > limit {
            child.kill().unwrap();
            panic!("helisim {args:?} still running after {limit:?}");
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    child.wait_with_output().unwrap()
}

/// U*, Omega*, Q* of a result record.
fn numbers(v: &serde_json::Value) -> [f64; 3] {
    ["U_star", "Omega_star", "Q_star"].map(|k| v[k].as_f64().unwrap_or_else(|| panic!("{k} in {v}")))
}

/// A thread count changes only the rounding. faer appears to split a one-column solve by the
/// thread count, and on two threads a block of columns goes through two half calls
/// (`Ldlt::apply_inverse_block`), so the two schedules take different roundings to the same
/// 1e-12 residual. Measured: 3.4e-16 relative over the 31 thesis cases before the half calls,
/// 1.4e-15 on B3 standard and 1.5e-14 on the cheap off-centre case with them. Two solves that
/// both stop at that residual agree only to about it, hence 1e-10, as the solver tests compare
/// such solutions; the schedule's real guard is that identical cases side by side agree bitwise.
fn assert_same_up_to_rounding(a: [f64; 3], b: [f64; 3], what: &str) {
    for (x, y) in a.iter().zip(&b) {
        assert!(((x - y) / y).abs() < 1e-10, "{what}: {a:?} against {b:?}");
    }
}

#[test]
fn sweep_side_by_side_finishes_with_the_one_at_a_time_numbers() {
    // Guards three things: the workers of `--jobs 2` once blocked for good on the stdout lock
    // that the main thread held; two identical cases side by side must give identical numbers
    // (they did not while two METIS calls could run at once); and the thread count (one per case
    // side by side, all of them one case at a time) may change only the rounding.
    let dir = crate::util::tempdir();
    let cases = dir.path().join("cases");
    write_cheap_cases(&cases);
    let mut records = Vec::new();
    for jobs in ["1", "2"] {
        let out = dir.path().join(format!("out{jobs}"));
        let args = ["sweep", cases.to_str().unwrap(), "--jobs", jobs, "--out", out.to_str().unwrap()];
        let o = helisim_within(&args, std::time::Duration::from_secs(300));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "--jobs {jobs}: {err}");
        assert!(err.contains("2 run, 0 skipped"), "{err}");
        let text = std::fs::read_to_string(out.join("results.jsonl")).unwrap();
        let found: Vec<[f64; 3]> = text.lines().map(|l| numbers(&serde_json::from_str(l).unwrap())).collect();
        assert_eq!(found.len(), 2, "{text}");
        assert_eq!(found[0], found[1], "--jobs {jobs}: B3 and its copy B4");
        records.push(found[0]);
    }
    assert_same_up_to_rounding(records[0], records[1], "one case at a time against side by side");
}
/// Off the axis each phase is meshed anew; the record's angles must be the worst of those meshes
/// (they were the first phase's only, which hid a phase mesh of 6.49 degrees: docs/methods/meshing.md).
#[test]
fn off_centre_record_reports_the_worst_mesh_over_its_phases() {
    let dir = crate::util::tempdir();
    let case = dir.path().join("B3.toml");
    std::fs::write(&case, cheap_case("channel1-offcenter", &[])).unwrap();
    let out = dir.path().join("out");
    // Five phases: on this mesh the ones at 72 and 288 degrees have worse angles than the first.
    let args = ["run", case.to_str().unwrap(), "--phases", "5", "--json", "--out", out.to_str().unwrap()];
    let o = helisim_within(&args, std::time::Duration::from_secs(300));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let rows = v["per_phase"].as_array().unwrap();
    assert_eq!(rows.len(), 5, "{v}");
    let field = |r: &serde_json::Value, k: &str| r[k].as_f64().unwrap_or_else(|| panic!("{k} in {r}"));
    let lo = rows.iter().map(|r| field(r, "min_dihedral_deg")).fold(f64::INFINITY, f64::min);
    let hi = rows.iter().map(|r| field(r, "max_dihedral_deg")).fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(field(&v, "min_dihedral_deg"), lo, "{v}");
    assert_eq!(field(&v, "max_dihedral_deg"), hi, "{v}");
    // Without a later phase worse than the first this test could not tell the two apart.
    assert!(lo < field(&rows[0], "min_dihedral_deg"), "the first phase is the worst: {v}");
    // The record's `tets` is the first phase's, the mesh of flow.vtu.
    let tets: Vec<f64> = rows.iter().map(|r| field(r, "tets")).collect();
    assert_eq!(field(&v, "tets"), tets[0], "{v}");
    assert!(rows.iter().all(|r| field(r, "min_curved_jacobian_ratio") > 0.0), "{v}");
    // Valid meshes keep the flow: the inlet's flux leaves through the outlet; a phase whose mesh
    // does not (this coarse mesh at 0 degrees loses 3.7e-3: its curved elements at the tail) is
    // named in the record's warnings.
    let warnings: Vec<String> = serde_json::from_value(v["warnings"].clone()).unwrap();
    for r in rows {
        let phase = field(r, "phase_deg");
        if field(r, "flux_imbalance").abs() >= 1e-8 {
            assert!(
                warnings.iter().any(|w| w.contains(&format!("tail phase {phase} deg")) && w.contains("flux")),
                "{v}"
            );
        }
    }
}

/// The flow on A2 with `mesh.shell_size = 1.3`, whose filament surface covered spots twice until
/// the shell's fold was mended (docs/methods/meshing.md), keeps its flux: the inlet's leaves through the
/// outlet, and `run` warns of nothing (it lost 2.0e-3 and warned).
#[test]
fn run_on_a2_with_the_coarser_shell_keeps_its_flux() {
    let dir = crate::util::tempdir();
    let case = a2_with_shell_size_1_3(dir.path());
    let out = dir.path().join("out");
    let args = ["run", case.to_str().unwrap(), "--json", "--out", out.to_str().unwrap()];
    let o = helisim_within(&args, std::time::Duration::from_secs(300));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let imbalance = v["per_phase"][0]["flux_imbalance"].as_f64().unwrap();
    assert!(imbalance.abs() < 1e-8, "{v}");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!stderr.contains("warning"), "{stderr}");
}

#[test]
fn off_centre_phases_side_by_side_give_the_one_at_a_time_numbers() {
    let dir = crate::util::tempdir();
    let case = dir.path().join("B3.toml");
    std::fs::write(&case, cheap_case("channel1-offcenter", &[])).unwrap();
    let mut rows = Vec::new();
    for jobs in ["1", "2"] {
        let out = dir.path().join(format!("out{jobs}"));
        let args =
            ["run", case.to_str().unwrap(), "--phases", "2", "--jobs", jobs, "--json", "--out", out.to_str().unwrap()];
        let o = helisim_within(&args, std::time::Duration::from_secs(300));
        assert!(o.status.success(), "--jobs {jobs}: {}", String::from_utf8_lossy(&o.stderr));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(v["phases"], 2, "{v}");
        let phases: Vec<[f64; 3]> = v["per_phase"].as_array().unwrap().iter().map(numbers).collect();
        rows.push((numbers(&v), phases));
    }
    assert_same_up_to_rounding(rows[0].0, rows[1].0, "the average");
    for (a, b) in rows[0].1.iter().zip(&rows[1].1) {
        assert_same_up_to_rounding(*a, *b, "a phase");
    }
}

/// A2 with `mesh.shell_size = 1.3` (its tail surface covered spots twice until the shell's fold
/// was mended; docs/methods/meshing.md, "The grading of the shelled mesh"), without VTK output, written
/// into `dir`.
fn a2_with_shell_size_1_3(dir: &std::path::Path) -> std::path::PathBuf {
    let text = std::fs::read_to_string(case_path("channel1-center", "A2")).unwrap();
    let case = dir.join("A2.toml");
    let coarse_shell = with_fields(&text, &[("mesh.shell_size", "1.3"), ("output.vtk", "false")]);
    std::fs::write(&case, coarse_shell).unwrap();
    case
}

/// A mesh outside the mesher's targets is used but named on stderr and in the statistics: A2
/// with the body's elements at the largest allowed size, 1.0, misses the body area by -4.8e-3
/// (target 3e-3), while its default mesh meets every target and prints no warning.
#[test]
fn mesh_outside_the_targets_is_named_in_a_warning() {
    let dir = tempdir();
    let text = std::fs::read_to_string(case_path("channel1-center", "A2")).unwrap();
    let coarse_body = dir.path().join("A2.toml");
    std::fs::write(&coarse_body, with_fields(&text, &[("mesh.body_size", "1.0"), ("output.vtk", "false")])).unwrap();
    for (case, expected) in [(case_path("channel1-center", "A2"), None), (coarse_body, Some("body area error"))] {
        let vtu = dir.path().join("m.vtu");
        let o = helisim(&["mesh", case.to_str().unwrap(), "-o", vtu.to_str().unwrap(), "--json"]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let stderr = String::from_utf8_lossy(&o.stderr);
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let misses: Vec<String> = serde_json::from_value(v["target_misses"].clone()).unwrap();
        match expected {
            None => assert!(misses.is_empty() && !stderr.contains("warning"), "{misses:?} {stderr}"),
            Some(what) => {
                assert!(misses.len() == 1 && misses[0].contains(what), "{misses:?}");
                assert!(stderr.contains("warning: the mesh of A2") && stderr.contains(what), "{stderr}");
            }
        }
    }
}

/// A mesh that misses a geometry target by more than ten times is not the case's geometry: A2's
/// isotropic mesh at the tail size 0.12 (2.6 edges around the filament) has its tail area off by
/// +6.5e-2. `run` refuses it with exit status 1 and writes no result.
#[test]
fn a_mesh_far_outside_the_targets_is_refused_and_nothing_is_written() {
    let dir = tempdir();
    let text = std::fs::read_to_string(case_path("channel1-center", "A2")).unwrap();
    let case = dir.path().join("A2.toml");
    std::fs::write(&case, with_fields(&text, &[("mesh.shell", "false"), ("mesh.tail_size", "0.12")])).unwrap();
    let out = dir.path().join("out");
    let o = helisim(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("tail area error") && err.contains("more than 10 times"), "{err}");
    assert!(!out.join("result.json").exists() && !out.join("complete.json").exists());
}
