//! Mesh files read back by an independent reader (the Python package `meshio`, which `.ci/run`
//! installs): the `.vtu` (VTK_QUADRATIC_TETRA) and the gmsh `.msh` 4.1 agree with the mesh on the
//! cell count, the connectivity (VTK order) and the volume of the straight tetrahedra.

use meshing::mesh::tet_volume;
use meshing::structured;

use crate::util::tempdir;

/// Run a meshio script; `None` when Python or meshio is missing outside CI (in CI it must be
/// there: `.ci/run` installs it). A failing script fails the test.
fn meshio(script: &str) -> Option<String> {
    let available = std::process::Command::new("python3").args(["-c", "import meshio"]).output();
    if !available.as_ref().is_ok_and(|o| o.status.success()) {
        assert!(std::env::var_os("CI").is_none(), "meshio must be available in CI (.ci/run installs it)");
        eprintln!("skipping the meshio check: python3 with meshio not found");
        return None;
    }
    let o = std::process::Command::new("python3").args(["-c", script]).output().expect("python3 runs");
    assert!(o.status.success(), "meshio script failed: {}", String::from_utf8_lossy(&o.stderr));
    Some(String::from_utf8(o.stdout).unwrap())
}

const SCRIPT: &str = r#"
import sys, meshio, numpy as np
m = meshio.read(sys.argv[1] if len(sys.argv) > 1 else PATH)
# meshio 5 returns the UInt64 connectivity of a .vtu as floats: cast.
c = m.get_cells_type("tetra10").astype(np.int64)
p = m.points
a, b, cc, d = (p[c[:, k]] for k in range(4))
vol = np.abs(np.einsum("ij,ij->i", b - a, np.cross(cc - a, d - a))).sum() / 6
print(len(c), repr(float(vol)), int(c[:, 8].sum()), int(c[:, 9].sum()))
"#;

#[test]
fn vtu_and_msh_are_read_by_meshio_with_the_same_cells_and_volume() {
    let mesh = structured::pipe(1.0, 0.0, 2.0, 4, 3).unwrap();
    let dir = tempdir();
    let vtu = dir.path().join("pipe.vtu");
    let msh = dir.path().join("pipe.msh");
    helisim::vtk::write(helisim::vtk::volume(&mesh, &[], &[]), &vtu).unwrap();
    helisim::output::write_atomic(&msh, meshing::io::gmsh::write_msh(&mesh).as_bytes()).unwrap();
    let straight: f64 = (0..mesh.tets.len())
        .map(|t| {
            let x = mesh.tet_points(t);
            tet_volume([x[0], x[1], x[2], x[3]])
        })
        .sum();
    // Sums of the 9th and 10th nodes: they differ between VTK and gmsh order, so they check that
    // the edge-node order survives both formats.
    let n8: u64 = mesh.tets.iter().map(|t| t[8] as u64).sum();
    let n9: u64 = mesh.tets.iter().map(|t| t[9] as u64).sum();
    for file in [&vtu, &msh] {
        let script = SCRIPT.replace("PATH", &format!("{:?}", file.display().to_string()));
        let Some(out) = meshio(&script) else { return };
        let w: Vec<&str> = out.split_whitespace().collect();
        assert_eq!(w[0].parse::<usize>().unwrap(), mesh.tets.len(), "{}", file.display());
        let vol: f64 = w[1].parse().unwrap();
        assert!((vol - straight).abs() < 1e-12 * straight, "{}: {vol} {straight}", file.display());
        assert_eq!(w[2].parse::<u64>().unwrap(), n8, "{}: edge node 8", file.display());
        assert_eq!(w[3].parse::<u64>().unwrap(), n9, "{}: edge node 9", file.display());
    }
}

#[test]
fn boundary_vtu_carries_the_markers() {
    let mesh = structured::pipe(1.0, 0.0, 2.0, 4, 3).unwrap();
    let dir = tempdir();
    let vtu = dir.path().join("pipe_boundary.vtu");
    helisim::vtk::write(helisim::vtk::boundary(&mesh), &vtu).unwrap();
    let script = format!(
        "import meshio\nm = meshio.read({:?})\nprint(len(m.get_cells_type('triangle6')), sorted(set(int(v) for v in m.cell_data['marker'][0].ravel())))",
        vtu.display().to_string()
    );
    let Some(out) = meshio(&script) else { return };
    assert_eq!(out.trim(), format!("{} [1, 2, 3]", mesh.faces.len()));
}

/// A mesh helisim writes with `--msh` and reads back with `[mesh] file` gives the same swimming
/// state as the built-in mesh (B3* in channel 2 at the coarse preset, to 1e-6); the same file cut
/// in half is refused as bad input (exit status 2, the line named, nothing written).
#[test]
fn a_mesh_file_written_by_helisim_swims_as_the_built_in_mesh() {
    use crate::util::{case_path, helisim, with_fields};
    let dir = tempdir();
    let case = case_path("channel2-center", "B3*");
    let vtu = dir.path().join("m.vtu");
    let msh = dir.path().join("m.msh");
    let o = helisim(&[
        "mesh",
        case.to_str().unwrap(),
        "--preset",
        "coarse",
        "-o",
        vtu.to_str().unwrap(),
        "--msh",
        msh.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&case).unwrap();
    let own = dir.path().join("own.toml");
    std::fs::write(&own, with_fields(&text, &[("mesh.preset", "\"coarse\""), ("output.vtk", "false")])).unwrap();
    let from_file = dir.path().join("file.toml");
    std::fs::write(&from_file, with_fields(&text, &[("mesh.file", "\"m.msh\""), ("output.vtk", "false")])).unwrap();
    let run = |case: &std::path::Path, out: &str| {
        let o = helisim(&["run", case.to_str().unwrap(), "--json", "--out", dir.path().join(out).to_str().unwrap()]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        ["U_star", "Omega_star", "Q_star"].map(|k| v[k].as_f64().unwrap())
    };
    let built_in = run(&own, "own");
    let read = run(&from_file, "file");
    for (a, b) in built_in.iter().zip(&read) {
        assert!(((a - b) / a).abs() < 1e-6, "{built_in:?} against {read:?}");
    }
    // Cut in half.
    let full = std::fs::read_to_string(&msh).unwrap();
    std::fs::write(&msh, &full[..full.len() / 2]).unwrap();
    let out = dir.path().join("half");
    let o = helisim(&["run", from_file.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("m.msh") && err.contains("line ") && !err.contains("panicked"), "{err}");
    assert!(!out.join("result.json").exists());
}
