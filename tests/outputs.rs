//! What a user opens: the ParaView files read by the real VTK reader (the Python package `vtk`,
//! which `.ci/run` installs), the records against the outputs page, the case-file reference page
//! against the schema, and the command line's grammar.

use crate::util::{case_path, helisim, repo, tempdir, with_fields, write_cheap_case};

/// Run a Python script with the `vtk` package; `None` when it is missing outside CI (in CI it must
/// be there: `.ci/run` installs it).
fn with_vtk(script: &str, args: &[&str]) -> Option<String> {
    let available = std::process::Command::new("python3").args(["-c", "import vtk"]).output();
    if !available.as_ref().is_ok_and(|o| o.status.success()) {
        assert!(std::env::var_os("CI").is_none(), "the vtk package must be available in CI (.ci/run installs it)");
        eprintln!("skipping the VTK check: python3 with vtk not found");
        return None;
    }
    let o = std::process::Command::new("python3").arg("-c").arg(script).args(args).output().expect("python3 runs");
    assert!(o.status.success(), "vtk script failed: {}", String::from_utf8_lossy(&o.stderr));
    Some(String::from_utf8(o.stdout).unwrap())
}

/// Prints, per file: points, cells, the cell types, the count of the notes' lines, and each array
/// as `name:type:components:tuples`; and for surfaces whether every point is used.
const READ: &str = r#"
import sys, vtk
for f in sys.argv[1:]:
    r = vtk.vtkXMLUnstructuredGridReader(); r.SetFileName(f); r.Update()
    g = r.GetOutput()
    types = sorted(set(g.GetCellType(i) for i in range(g.GetNumberOfCells())))
    used = set()
    for i in range(g.GetNumberOfCells()):
        ids = g.GetCell(i).GetPointIds()
        used.update(ids.GetId(k) for k in range(ids.GetNumberOfIds()))
    text = open(f, errors="replace").read(20000)
    notes = text.split("-->")[0].splitlines()[1:] if text.startswith("<!-- helisim notes") else []
    arrays = []
    for kind, d in (("point", g.GetPointData()), ("cell", g.GetCellData())):
        for i in range(d.GetNumberOfArrays()):
            a = d.GetArray(i)
            arrays.append("%s:%s:%s:%d:%d" % (kind, a.GetName(), a.GetDataTypeAsString(), a.GetNumberOfComponents(), a.GetNumberOfTuples()))
    marker = g.GetCellData().GetArray("marker")
    markers = sorted(set(int(marker.GetValue(i)) for i in range(marker.GetNumberOfTuples()))) if marker else []
    print(f.split("/")[-1], g.GetNumberOfPoints(), g.GetNumberOfCells(), types, len(used) == g.GetNumberOfPoints(),
          len(notes), markers, " ".join(arrays))
"#;

/// `run`'s ParaView files, read by VTK: the flow on quadratic tetrahedra; the swimmer's surface
/// with only body and tail cells on the points they use, an Int32 marker, pressure and
/// traction; the channel apart; notes on units in every file; a .pvd that opens all three.
#[test]
fn run_writes_paraview_files_the_vtk_reader_opens() {
    let dir = tempdir();
    let text = std::fs::read_to_string(case_path("channel2-center", "B3*")).unwrap();
    let case = dir.path().join("B3star.toml");
    std::fs::write(&case, with_fields(&text, &[("mesh.preset", "\"coarse\""), ("channel.length", "12.0")])).unwrap();
    let out = dir.path().join("out");
    let o = helisim(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains(&format!("wrote {}", out.display())), "run says where it wrote: {err}");
    let pvd = std::fs::read_to_string(out.join("run.pvd")).unwrap();
    for f in ["flow.vtu", "swimmer.vtu", "channel.vtu"] {
        assert!(pvd.contains(f), "{pvd}");
    }
    let files: Vec<String> =
        ["flow.vtu", "swimmer.vtu", "channel.vtu"].iter().map(|f| out.join(f).display().to_string()).collect();
    let args: Vec<&str> = files.iter().map(String::as_str).collect();
    let Some(text) = with_vtk(READ, &args) else { return };
    let lines: Vec<&str> = text.lines().collect();
    let flow = lines[0];
    assert!(flow.contains("[24]"), "quadratic tetrahedra: {flow}");
    for a in [
        "point:velocity_lab:double:3",
        "point:velocity_swimmer_frame:double:3",
        "point:pressure:double:1",
        "cell:vorticity:double:3",
    ] {
        assert!(flow.contains(a), "{a} in {flow}");
    }
    let swimmer = lines[1];
    assert!(
        swimmer.contains("[22] True") && swimmer.contains("[4, 5]"),
        "body and tail only, every point used: {swimmer}"
    );
    for a in ["cell:marker:int:1", "point:pressure:double:1", "point:traction:double:3"] {
        assert!(swimmer.contains(a), "{a} in {swimmer}");
    }
    let channel = lines[2];
    assert!(channel.contains("[22] True") && channel.contains("[1, 2, 3]"), "{channel}");
    for l in &lines {
        let notes: usize = l.split_whitespace().nth(5).unwrap().parse().unwrap();
        assert!(notes >= 4, "units noted in every file: {l}");
    }
}

/// Every top-level field of a run record is named on the outputs page.
#[test]
fn the_outputs_page_lists_every_record_field() {
    let page = std::fs::read_to_string(repo().join("docs/reference/outputs.md")).unwrap();
    let record = helisim::record::RunRecord {
        schema_version: 1,
        summary: helisim::record::Summary::from_star(
            &crate::util::load("channel1-center", "B3"),
            "m",
            0.1,
            0.2,
            Some(0.3),
        ),
        helisim_version: String::new(),
        fingerprint: String::new(),
        tail_model: String::new(),
        phases: 1,
        q_m3_s: 0.0,
        u_star_min: 0.0,
        u_star_max: 0.0,
        omega_star_min: 0.0,
        omega_star_max: 0.0,
        q_star_min: 0.0,
        q_star_max: 0.0,
        u_star_traction: 0.0,
        omega_star_traction: 0.0,
        motor_torque_star: 0.0,
        motor_torque_n_m: 0.0,
        power_star: 0.0,
        power_w: 0.0,
        loads: Default::default(),
        unit_loads: Default::default(),
        tets: 0,
        dofs: 0,
        free_dofs: 0,
        solves: Vec::new(),
        mesh_seconds: 0.0,
        factor_seconds: 0.0,
        solve_seconds: 0.0,
        total_seconds: 0.0,
        peak_rss_mb: 0.0,
        threads: 1,
        mesh_sizes: helisim::record::MeshSizesRecord::from(&helisim::swimming::mesh_sizes(&crate::util::load(
            "channel1-center",
            "B3",
        ))),
        mesh_file: Some(String::new()),
        min_dihedral_deg: 0.0,
        max_dihedral_deg: 0.0,
        per_phase: Vec::new(),
        six_dof: Some(helisim::record::SixDofRecord {
            velocity_star: [0.0; 3],
            rotation_star: [0.0; 3],
            asymmetry: 0.0,
            smallest_eigenvalue_ratio: 1.0,
        }),
        warnings: Vec::new(),
    };
    let v = serde_json::to_value(&record).unwrap();
    for key in v.as_object().unwrap().keys() {
        assert!(page.contains(&format!("`{key}`")), "docs/reference/outputs.md does not list `{key}`");
    }
}

/// The case-file reference page is the schema's (regenerate with `helisim fields --markdown >
/// docs/reference/case-files.md`).
#[test]
fn the_case_file_reference_page_is_current() {
    let page = std::fs::read_to_string(repo().join("docs/reference/case-files.md")).unwrap();
    assert_eq!(
        page.trim_end(),
        helisim::case::schema::reference_markdown().trim_end(),
        "docs/reference/case-files.md is stale: run `helisim fields --markdown > docs/reference/case-files.md`"
    );
}

/// The same options mean the same on every command: `--preset` wherever a mesh is made, and
/// `--threads` everywhere.
#[test]
fn every_command_takes_the_shared_options() {
    for cmd in ["mesh", "run", "sweep", "benchmark", "ale"] {
        let o = helisim(&[cmd, "--help"]);
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(text.contains("--preset") && text.contains("--threads"), "{cmd}: {text}");
        assert!(text.contains("--out"), "{cmd}: {text}");
    }
    for cmd in ["rft", "check", "validate", "compare", "cases", "fields"] {
        let o = helisim(&[cmd, "--help"]);
        assert!(String::from_utf8_lossy(&o.stdout).contains("--threads"), "{cmd}");
    }
    let help = String::from_utf8_lossy(&helisim(&["--help"]).stdout).to_string();
    assert!(help.contains("Exit status") && help.contains("2 for bad input"), "{help}");
    assert!(!help.contains("this project's") && !help.contains("2-core machine"), "{help}");
}

#[test]
fn mesh_takes_the_preset_and_threads_options() {
    let dir = tempdir();
    let vtu = dir.path().join("m.vtu");
    let o = helisim(&[
        "--threads",
        "1",
        "mesh",
        case_path("channel2-center", "B3*").to_str().unwrap(),
        "--preset",
        "coarse",
        "-o",
        vtu.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["tets"].as_u64().unwrap() < 70_000, "the coarse preset: {}", v["tets"]);
    assert!(vtu.exists() && dir.path().join("m.boundary.vtu").exists());
}

/// `helisim cases` refuses a folder that holds case files (the shipped `cases/` when run from the
/// repository root) unless `--force`.
#[test]
fn cases_refuses_to_overwrite_case_files_without_force() {
    let dir = tempdir();
    let out = dir.path().join("c");
    assert!(helisim(&["cases", "--out", out.to_str().unwrap()]).status.success());
    let o = helisim(&["cases", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--force"));
    assert!(helisim(&["cases", "--out", out.to_str().unwrap(), "--force"]).status.success());
    let o = helisim(&["cases", "--out", "cases"]);
    assert_eq!(o.status.code(), Some(2), "the shipped cases are kept");
}

/// What a user reads has no Rust debug formatting or NaN.
#[test]
fn terminal_output_has_no_debug_formatting() {
    let dir = tempdir();
    let case = write_cheap_case(dir.path());
    let out = dir.path().join("s");
    let o = helisim(&["sweep", case.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let all = format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert!(o.status.success(), "{all}");
    for bad in ["NaN", "Some(", "RigidRotation", "Coarse preset", "[(", "case files are valid"] {
        assert!(!all.contains(bad), "`{bad}` in:\n{all}");
    }
    let o = helisim(&["check", case.to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("1 case file checked"));
}
