//! VTK output for ParaView: XML unstructured grids (`.vtu`) with quadratic cells in VTK's node
//! order, through `vtkio`, and `.pvd` collections. Files are written atomically.
//!
//! Every file opens with its notes as an XML comment: the unit and frame of each array and the
//! marker codes (docs/reference/outputs.md lists them). A comment rather than a VTK string array
//! in `FieldData`, because readers other than VTK's (meshio) refuse string arrays. Boundary files
//! have an Int32 cell array `marker`: 1 wall, 2 inlet, 3 outlet, 4 body, 5 tail ([`meshing::mesh::markers`]).

use std::collections::BTreeMap;
use std::path::Path;

use meshing::mesh::{markers, Marker};
use meshing::TetMesh;
use vtkio::model::{
    Attribute, Attributes, ByteOrder, CellType, Cells, DataArray, DataSet, UnstructuredGridPiece, Version,
    VertexNumbers, Vtk,
};

use crate::output::IoError;

/// The names of the arrays helisim writes.
pub mod names {
    /// Velocity in the lab frame (3 components).
    pub const VELOCITY_LAB: &str = "velocity_lab";
    /// Velocity relative to the swimmer's forward motion (the lab velocity minus `U e_x`).
    pub const VELOCITY_SWIMMER: &str = "velocity_swimmer_frame";
    /// Pressure.
    pub const PRESSURE: &str = "pressure";
    /// Vorticity `curl u` at each element's centroid (cell data).
    pub const VORTICITY: &str = "vorticity";
    /// Traction of the fluid on the swimmer, force per area (3 components).
    pub const TRACTION: &str = "traction";
    /// Velocity of the moving mesh (ALE).
    pub const MESH_VELOCITY: &str = "mesh_velocity";
    /// Boundary marker of each face (cell data, Int32).
    pub const MARKER: &str = "marker";
}

/// A named field on points or cells: `components` values per entry.
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    /// Name shown in ParaView.
    pub name: String,
    /// Components per point or cell (1 scalar, 3 vector).
    pub components: u32,
    /// Values, `components` per entry.
    pub values: Vec<f64>,
}

impl Field {
    /// A scalar field.
    pub fn scalar(name: &str, values: Vec<f64>) -> Self {
        Self { name: name.into(), components: 1, values }
    }
    /// A vector field.
    pub fn vector(name: &str, values: Vec<f64>) -> Self {
        Self { name: name.into(), components: 3, values }
    }
    fn attribute(&self) -> Attribute {
        let arr = if self.components == 1 {
            DataArray::scalars(self.name.clone(), 1)
        } else {
            DataArray::new(self.name.clone(), self.components)
        };
        Attribute::DataArray(arr.with_data(self.values.clone()))
    }
    /// The same field on a subset of the points (`old` indices, in the new order).
    fn restricted(&self, old: &[u32]) -> Field {
        let c = self.components as usize;
        let values =
            old.iter().flat_map(|&i| self.values[c * i as usize..c * (i as usize + 1)].iter().copied()).collect();
        Field { name: self.name.clone(), components: self.components, values }
    }
}

/// A grid to write, with its notes (an XML comment at the top of the file).
pub struct Document {
    vtk: Vtk,
    notes: Vec<String>,
}

impl Document {
    /// The same grid with `notes` added.
    pub fn with_notes(mut self, notes: &[String]) -> Self {
        self.notes.extend_from_slice(notes);
        self
    }
}

fn grid(
    points: Vec<f64>,
    connectivity: Vec<u64>,
    offsets: Vec<u64>,
    types: Vec<CellType>,
    point: Vec<Attribute>,
    cell: Vec<Attribute>,
) -> Vtk {
    Vtk {
        version: Version::new((1, 0)),
        title: "helisim".into(),
        byte_order: ByteOrder::LittleEndian,
        file_path: None,
        data: DataSet::inline(UnstructuredGridPiece {
            points: points.into(),
            cells: Cells { cell_verts: VertexNumbers::XML { connectivity, offsets }, types },
            data: Attributes { point, cell },
        }),
    }
}

/// The volume mesh as VTK_QUADRATIC_TETRA cells with the given point and cell fields.
pub fn volume(mesh: &TetMesh, point_data: &[Field], cell_data: &[Field]) -> Document {
    let connectivity: Vec<u64> = mesh.tets.iter().flat_map(|t| t.iter().map(|&n| n as u64)).collect();
    let offsets: Vec<u64> = (1..=mesh.tets.len() as u64).map(|k| 10 * k).collect();
    let flat = mesh.points.iter().flat_map(|p| p.iter().copied()).collect();
    let vtk = grid(
        flat,
        connectivity,
        offsets,
        vec![CellType::QuadraticTetra; mesh.tets.len()],
        point_data.iter().map(Field::attribute).collect(),
        cell_data.iter().map(Field::attribute).collect(),
    );
    Document { vtk, notes: Vec::new() }
}

/// The boundary faces with the markers `keep` as VTK_QUADRATIC_TRIANGLE cells, on the points they
/// use only, with an Int32 `marker` cell array and `point_data` (given on every mesh node)
/// restricted to those points; `extra` gives values on some nodes only (node, value), zero
/// elsewhere on the surface.
/// Values on some nodes of a surface: `(name, [(node, value)])`.
type NodeValues<'a> = (String, &'a [(u32, [f64; 3])]);

fn surface(mesh: &TetMesh, keep: &[Marker], point_data: &[Field], extra: &[NodeValues]) -> Document {
    let faces: Vec<_> = mesh.faces.iter().filter(|f| keep.contains(&f.marker)).collect();
    let mut new_index: BTreeMap<u32, u32> = BTreeMap::new();
    let mut old: Vec<u32> = Vec::new();
    let mut connectivity = Vec::with_capacity(6 * faces.len());
    for f in &faces {
        for n in mesh.face_global_nodes(f) {
            let k = *new_index.entry(n).or_insert_with(|| {
                old.push(n);
                (old.len() - 1) as u32
            });
            connectivity.push(k as u64);
        }
    }
    let flat: Vec<f64> = old.iter().flat_map(|&i| mesh.points[i as usize]).collect();
    let mut point: Vec<Attribute> = point_data.iter().map(|f| f.restricted(&old).attribute()).collect();
    for (name, values) in extra {
        let mut v = vec![0.0; 3 * old.len()];
        for (n, x) in values.iter() {
            if let Some(&k) = new_index.get(n) {
                v[3 * k as usize..3 * k as usize + 3].copy_from_slice(x);
            }
        }
        point.push(Field::vector(name, v).attribute());
    }
    let marker: Vec<i32> = faces.iter().map(|f| f.marker as i32).collect();
    let cell = vec![Attribute::DataArray(DataArray::scalars(names::MARKER, 1).with_data(marker))];
    let offsets: Vec<u64> = (1..=faces.len() as u64).map(|k| 6 * k).collect();
    let vtk = grid(flat, connectivity, offsets, vec![CellType::QuadraticTriangle; faces.len()], point, cell);
    Document { vtk, notes: vec![marker_note()] }
}

/// The whole boundary with its markers (`helisim mesh`'s `.boundary.vtu`).
pub fn boundary(mesh: &TetMesh) -> Document {
    let all = [markers::WALL, markers::INLET, markers::OUTLET, markers::BODY, markers::TAIL];
    surface(mesh, &all, &[], &[])
}

/// The swimmer's surface (body and tail) with the pressure and velocity of `flow` and the
/// traction `traction` (per surface node).
pub fn swimmer_surface(mesh: &TetMesh, flow: &crate::swimming::NodalFlow, traction: &[(u32, [f64; 3])]) -> Document {
    let fields = [
        Field::scalar(names::PRESSURE, flow.pressure.clone()),
        Field::vector(names::VELOCITY_LAB, flow.velocity.clone()),
    ];
    surface(mesh, &[markers::BODY, markers::TAIL], &fields, &[(names::TRACTION.to_string(), traction)])
}

/// The swimmer's surface alone, with its markers (ALE snapshots add their fields through
/// [`swimmer_surface`]).
pub fn swimmer_markers(mesh: &TetMesh) -> Document {
    surface(mesh, &[markers::BODY, markers::TAIL], &[], &[])
}

/// The channel's boundary: wall, inlet, outlet.
pub fn channel_surface(mesh: &TetMesh) -> Document {
    surface(mesh, &[markers::WALL, markers::INLET, markers::OUTLET], &[], &[])
}

fn marker_note() -> String {
    let codes: Vec<String> = (1..=5).map(|m| format!("{m} {}", markers::name(m))).collect();
    format!("marker (cell data, Int32): {}", codes.join(", "))
}

/// The notes on units and frames of a run's arrays (`workflow`: `run` or `ale`).
pub fn units_note(case: &crate::case::Case, workflow: &str) -> Vec<String> {
    use crate::case::schema::fmt_num;
    let f = case.fluid.frequency;
    let d = case.fluid.length_unit;
    let mu = case.fluid.viscosity;
    let pressure_zero = match case.channel.ends {
        crate::case::Ends::Open => "zero at the channel's open ends",
        // Closed ends leave the pressure defined up to a constant, fixed at one node.
        crate::case::Ends::Closed => "up to a constant: closed channel ends",
    };
    let mut v = vec![
        format!(
            "lengths: in units of D = {} m; velocities (velocity_lab, velocity_swimmer_frame{}): in units of f D = {} m/s",
            fmt_num(d),
            if workflow == "ale" { ", mesh_velocity" } else { "" },
            fmt_num(f * d)
        ),
        "velocity_lab: lab frame (channel at rest); velocity_swimmer_frame: velocity_lab minus U e_x, x along the \
         swimmer axis towards the nose"
            .to_string(),
        format!(
            "pressure: in units of mu f = {} Pa ({pressure_zero}); traction: force per area of the fluid on the \
             swimmer, lab frame, in units of mu f",
            fmt_num(mu * f)
        ),
        format!("vorticity: in units of f = {} Hz, at element centroids", fmt_num(f)),
    ];
    v.push(format!("case {} ({}), helisim {}", case.case.name, case.case.set.as_str(), crate::record::HELISIM_VERSION));
    v
}

/// Write a document as a `.vtu` file, atomically.
pub fn write(doc: Document, path: &Path) -> Result<(), IoError> {
    let mut buf = Vec::new();
    doc.vtk
        .write_xml(&mut buf)
        .map_err(|e| IoError::new(path, std::io::Error::other(format!("VTK serialisation: {e:?}"))))?;
    let text = with_notes_comment(&String::from_utf8_lossy(&buf), &doc.notes);
    crate::output::write_atomic(path, text.as_bytes())
}

/// The XML preceded by a comment holding `notes`, one per line (`--` may not appear in an XML
/// comment, so it is written `- -`).
fn with_notes_comment(xml: &str, notes: &[String]) -> String {
    if notes.is_empty() {
        return xml.to_string();
    }
    let mut s = String::from("<!-- helisim notes\n");
    for n in notes {
        s.push_str("  ");
        s.push_str(&n.replace("--", "- -"));
        s.push('\n');
    }
    s.push_str("-->\n");
    s.push_str(xml);
    s
}

/// A ParaView collection (`.pvd`) of `(time, part, file)` entries, file names relative to the
/// collection's folder.
pub fn pvd(entries: &[(f64, usize, String)]) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n",
    );
    for (t, part, file) in entries {
        s.push_str(&format!("    <DataSet timestep=\"{t:e}\" group=\"\" part=\"{part}\" file=\"{file}\"/>\n"));
    }
    s.push_str("  </Collection>\n</VTKFile>\n");
    s
}

/// Write a ParaView collection atomically.
pub fn write_pvd(path: &Path, entries: &[(f64, usize, String)]) -> Result<(), IoError> {
    crate::output::write_atomic(path, pvd(entries).as_bytes())
}
