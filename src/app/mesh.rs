//! `helisim mesh`, and the mesh of every finite-element run: the case's mesh from the mesher or
//! from its `mesh.file`, checked against the exact geometry, with its statistics as a typed
//! record.
//!
//! A mesh that misses the mesher's targets (dihedral angles 8-165 degrees, volume and areas within
//! [`meshing::swimmer::GEOMETRY_TARGETS`]) is used with a warning; one whose volume or area errors
//! exceed [`REFUSE_FACTOR`] times their targets (a surface lost or doubled) is refused.

use std::path::{Path, PathBuf};

use meshing::mesh::markers;
use meshing::swimmer::{MeshReport, GEOMETRY_TARGETS};
use meshing::TetMesh;
use serde::{Deserialize, Serialize};

use super::{Error, Result};
use crate::case::Case;
use crate::record::MeshSizesRecord;

/// Volume or area errors beyond this many times their targets make a mesh an error, not a
/// warning: at 10 the surface is not the swimmer's any more (A2's isotropic mesh at tail size
/// 0.12 misses its tail area by 13 times; a lost tail by 200).
pub const REFUSE_FACTOR: f64 = 10.0;

/// The statistics of a mesh (`helisim mesh --json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MeshRecord {
    /// Layout version.
    pub schema_version: u32,
    /// Robot.
    pub case: String,
    /// Data set.
    pub set: String,
    /// Tail phase of this mesh, degrees.
    pub phase_deg: f64,
    /// Where the mesh came from: `helisim` or the mesh file's path.
    pub source: String,
    /// The mesher's sizes (none for a mesh file).
    pub sizes: Option<MeshSizesRecord>,
    /// Tetrahedra.
    pub tets: usize,
    /// Nodes (P2).
    pub nodes: usize,
    /// Vertices.
    pub vertices: usize,
    /// Taylor–Hood DOFs: 3 per node and 1 per vertex.
    pub taylor_hood_dofs: usize,
    /// Smallest dihedral angle, degrees.
    pub min_dihedral_deg: f64,
    /// Largest dihedral angle, degrees.
    pub max_dihedral_deg: f64,
    /// Dihedral angles in 10-degree bins.
    pub dihedral_histogram_10deg: Vec<usize>,
    /// Smallest ratio of curved to straight Jacobian.
    pub min_curved_jacobian_ratio: f64,
    /// Mesh volume (length units cubed).
    pub volume: f64,
    /// Exact fluid volume.
    pub volume_exact: f64,
    /// Relative volume error.
    pub volume_error: f64,
    /// Tail area.
    pub tail_area: f64,
    /// Exact tail area.
    pub tail_area_exact: f64,
    /// Relative tail-area error.
    pub tail_area_error: f64,
    /// Body area.
    pub body_area: f64,
    /// Exact body area.
    pub body_area_exact: f64,
    /// Relative body-area error.
    pub body_area_error: f64,
    /// Mean number of edges around the filament (mesher only).
    pub tail_edges_around: Option<f64>,
    /// The mesher's targets this mesh misses.
    pub target_misses: Vec<String>,
    /// The mesher's own statistics (none for a mesh file).
    pub mesher: Option<MesherStats>,
    /// Wall time, s.
    pub seconds: f64,
}

/// What the mesher did (`helisim mesh --json`'s `mesher`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MesherStats {
    /// Boundary edges left straight at creases.
    pub straight_boundary_edges: usize,
    /// Boundary edges straightened to keep elements valid.
    pub straightened_edges: usize,
    /// Closed tetrahedra split at their centroid.
    pub closed_tets_split: usize,
    /// Shift of the background lattice, cells.
    pub lattice_shift: f64,
    /// Tail shell: radius ratio, offset-tube triangles, tetrahedra, largest rho kappa.
    pub shell: Option<ShellRecord>,
    /// Economy fill: carved, stripped, refined, refilled tetrahedra.
    pub refill: Option<[usize; 4]>,
    /// Whether the economy fill was dropped (its mesh missed the angle targets).
    pub refill_dropped: bool,
}

/// The tail shell's figures.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ShellRecord {
    /// Outer radius over the filament radius.
    pub ratio: f64,
    /// Offset-tube triangles.
    pub triangles: usize,
    /// Tetrahedra of the shell.
    pub tets: usize,
    /// Largest rho kappa of the offset tube.
    pub max_rho_kappa: f64,
}

/// A case's mesh and its record.
pub struct CaseMesh {
    /// The mesh.
    pub mesh: TetMesh,
    /// Its statistics.
    pub record: MeshRecord,
}

/// The mesh of `case` at its tail phase: from `mesh.file` if set, else from the mesher. Target
/// misses are logged as warnings (and kept in the record); errors beyond [`REFUSE_FACTOR`] times
/// the targets are refused.
pub fn build(case: &Case) -> Result<CaseMesh> {
    let d = crate::swimming::domain(case);
    let built = match &case.mesh.file {
        Some(file) => from_file(case, &d, Path::new(file))?,
        None => {
            let sizes = crate::swimming::mesh_sizes(case);
            let (mesh, report) = meshing::swimmer::swimmer_mesh(&d, &sizes)
                .map_err(|e| Error::Compute(format!("meshing {}: {e}", case.case.name)))?;
            let record = record_of_report(case, &report, Some(&sizes));
            CaseMesh { mesh, record }
        }
    };
    for miss in &built.record.target_misses {
        log::warn!(
            "the mesh of {} (tail phase {} deg) misses a target: {miss} (docs/methods/meshing.md)",
            case.case.name,
            case.tail.phase_deg
        );
    }
    let errors = [built.record.volume_error, built.record.tail_area_error, built.record.body_area_error];
    for ((name, target), e) in GEOMETRY_TARGETS.iter().zip(errors) {
        if e.abs() >= REFUSE_FACTOR * target || e.is_nan() {
            return Err(Error::Compute(format!(
                "the mesh of {} (tail phase {} deg) is not the case's geometry: {name} error {e:+.2e}, more than {} \
                 times the target {target:.0e}; refine the mesh (mesh.tail_size, mesh.preset) or check the mesh file",
                case.case.name, case.tail.phase_deg, REFUSE_FACTOR
            )));
        }
    }
    Ok(built)
}

fn record_of_report(case: &Case, r: &MeshReport, sizes: Option<&meshing::swimmer::MeshSizes>) -> MeshRecord {
    let q = &r.quality;
    let [ev, et, eb] = r.errors();
    MeshRecord {
        schema_version: crate::record::SCHEMA_VERSION,
        case: case.case.name.clone(),
        set: case.case.set.as_str().to_string(),
        phase_deg: case.tail.phase_deg,
        source: "helisim".into(),
        sizes: sizes.map(MeshSizesRecord::from),
        tets: q.tets,
        nodes: q.nodes,
        vertices: q.vertices,
        taylor_hood_dofs: r.taylor_hood_dofs,
        min_dihedral_deg: q.min_dihedral,
        max_dihedral_deg: q.max_dihedral,
        dihedral_histogram_10deg: q.histogram.to_vec(),
        min_curved_jacobian_ratio: q.min_jacobian_ratio,
        volume: r.volume.0,
        volume_exact: r.volume.1,
        volume_error: ev,
        tail_area: r.tail_area.0,
        tail_area_exact: r.tail_area.1,
        tail_area_error: et,
        body_area: r.body_area.0,
        body_area_exact: r.body_area.1,
        body_area_error: eb,
        tail_edges_around: Some(r.tail_edges_around),
        target_misses: r.target_misses(),
        mesher: Some(MesherStats {
            straight_boundary_edges: r.straight_boundary_edges,
            straightened_edges: r.straightened_edges,
            closed_tets_split: r.closed_split,
            lattice_shift: r.lattice_shift,
            shell: r.shell.map(|s| ShellRecord {
                ratio: s.ratio,
                triangles: s.triangles,
                tets: s.tets,
                max_rho_kappa: s.rho_kappa,
            }),
            refill: r.refill.as_ref().map(|f| f.tets),
            refill_dropped: r.refill_dropped,
        }),
        seconds: r.seconds,
    }
}

/// Read and check a mesh file: MSH 4.1 with the five boundary markers, positive curved
/// Jacobians, the swimmer inside the channel.
fn from_file(case: &Case, d: &meshing::geometry::SwimmerDomain, path: &Path) -> Result<CaseMesh> {
    let t0 = std::time::Instant::now();
    let text = std::fs::read_to_string(path).map_err(|e| Error::Input(format!("{}: {e}", path.display())))?;
    let mesh = meshing::io::gmsh::read_msh(&text).map_err(|e| Error::Input(format!("{}: {e}", path.display())))?;
    let bad = |why: String| Error::Input(format!("{}: {why}", path.display()));
    for m in [markers::WALL, markers::INLET, markers::OUTLET, markers::BODY, markers::TAIL] {
        if !mesh.faces.iter().any(|f| f.marker == m) {
            return Err(bad(format!(
                "no boundary triangles of physical group {m} (\"{}\"); docs/reference/mesh-files.md",
                markers::name(m)
            )));
        }
    }
    mesh.check_topology().map_err(|e| bad(e.to_string()))?;
    let r = case.channel.radius;
    let off = case.placement.offset;
    for f in mesh.faces.iter().filter(|f| f.marker == markers::BODY || f.marker == markers::TAIL) {
        for n in mesh.face_global_nodes(f) {
            let p = mesh.points[n as usize];
            if p[1].powi(2) + (p[2] - off).powi(2) >= r * r {
                return Err(bad(format!(
                    "a {} node at ({:.4}, {:.4}, {:.4}) is outside the case's channel (radius {r}, axis at z = {off})",
                    markers::name(f.marker),
                    p[0],
                    p[1],
                    p[2]
                )));
            }
        }
    }
    let q = mesh.quality();
    let volume = (mesh.volume(), d.fluid_volume());
    let tail_area = (mesh.area(markers::TAIL), d.tail_area());
    let body_area = (mesh.area(markers::BODY), d.body_area());
    let errors = [volume, tail_area, body_area].map(|(m, e)| (m - e) / e);
    let target_misses = meshing::swimmer::target_misses(&q, errors);
    let record = MeshRecord {
        schema_version: crate::record::SCHEMA_VERSION,
        case: case.case.name.clone(),
        set: case.case.set.as_str().to_string(),
        phase_deg: case.tail.phase_deg,
        source: path.display().to_string(),
        sizes: None,
        tets: q.tets,
        nodes: q.nodes,
        vertices: q.vertices,
        taylor_hood_dofs: 3 * q.nodes + q.vertices,
        min_dihedral_deg: q.min_dihedral,
        max_dihedral_deg: q.max_dihedral,
        dihedral_histogram_10deg: q.histogram.to_vec(),
        min_curved_jacobian_ratio: q.min_jacobian_ratio,
        volume: volume.0,
        volume_exact: volume.1,
        volume_error: errors[0],
        tail_area: tail_area.0,
        tail_area_exact: tail_area.1,
        tail_area_error: errors[1],
        body_area: body_area.0,
        body_area_exact: body_area.1,
        body_area_error: errors[2],
        tail_edges_around: None,
        target_misses,
        mesher: None,
        seconds: t0.elapsed().as_secs_f64(),
    };
    Ok(CaseMesh { mesh, record })
}

/// The statistics as a table for the terminal.
pub fn table(r: &MeshRecord) -> String {
    let mut s = format!(
        "tetrahedra {}, nodes {}, vertices {}, Taylor-Hood DOFs {}\n\
         dihedral angles {:.2} to {:.2} degrees, smallest curved Jacobian ratio {:.3}\n\
         volume error {:+.2e}, tail area error {:+.2e}, body area error {:+.2e}\n",
        r.tets,
        r.nodes,
        r.vertices,
        r.taylor_hood_dofs,
        r.min_dihedral_deg,
        r.max_dihedral_deg,
        r.min_curved_jacobian_ratio,
        r.volume_error,
        r.tail_area_error,
        r.body_area_error,
    );
    if let Some(e) = r.tail_edges_around {
        s += &format!("{e:.1} edges around the filament\n");
    }
    s += "dihedral angles per 10-degree bin:";
    for (k, n) in r.dihedral_histogram_10deg.iter().enumerate() {
        if *n > 0 {
            s += &format!(" {}-{}: {n}", 10 * k, 10 * k + 10);
        }
    }
    s.push('\n');
    if let Some(m) = &r.mesher {
        if let Some(sh) = m.shell {
            s += &format!(
                "tail shell: radius ratio {:.2}, {} offset-tube triangles swept into {} tetrahedra\n",
                sh.ratio, sh.triangles, sh.tets
            );
        }
        if let Some(f) = m.refill {
            s += &format!(
                "economy fill (mesh.refill_above): the carved part's {} tetrahedra refilled to {}\n",
                f[0], f[3]
            );
        }
        if m.refill_dropped {
            s += "economy fill dropped: the refilled mesh missed the angle targets and was remade without it\n";
        }
    }
    s += &format!("{:.1} s", r.seconds);
    s
}

/// The files `helisim mesh` writes.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshFiles {
    /// The volume mesh (`.vtu`).
    pub vtu: PathBuf,
    /// Its boundary with the markers (`.boundary.vtu`).
    pub boundary: PathBuf,
    /// gmsh MSH 4.1, if asked for.
    pub msh: Option<PathBuf>,
}

/// Write `mesh` as VTK (volume and boundary) and, if asked, gmsh MSH 4.1.
pub fn write(mesh: &TetMesh, vtu: &Path, msh: Option<&Path>) -> Result<MeshFiles> {
    use crate::vtk;
    vtk::write(vtk::volume(mesh, &[], &[]), vtu)?;
    let boundary = vtu.with_extension("boundary.vtu");
    vtk::write(vtk::boundary(mesh), &boundary)?;
    if let Some(m) = msh {
        crate::output::write_atomic(m, meshing::io::gmsh::write_msh(mesh).as_bytes())?;
    }
    Ok(MeshFiles { vtu: vtu.to_path_buf(), boundary, msh: msh.map(Path::to_path_buf) })
}
