//! VTK output for ParaView: XML unstructured grids (`.vtu`) with quadratic cells in VTK's node
//! order, through `vtkio`, and `.pvd` collections for time series. Files are written atomically
//! ([`crate::atomic`]).

use std::path::Path;

use meshing::mesh::markers;
use meshing::TetMesh;
use vtkio::model::{
    Attribute, Attributes, ByteOrder, CellType, Cells, DataArray, DataSet, UnstructuredGridPiece, Version,
    VertexNumbers, Vtk,
};

/// Errors writing VTK files.
#[derive(Debug, thiserror::Error)]
pub enum VtkError {
    /// vtkio failed to serialise.
    #[error("VTK serialisation failed: {0}")]
    Vtk(String),
    /// Writing the file failed.
    #[error("writing {path}: {source}")]
    Io {
        /// File.
        path: String,
        /// OS error.
        source: std::io::Error,
    },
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
}

fn grid(
    points: &[[f64; 3]],
    connectivity: Vec<u64>,
    offsets: Vec<u64>,
    types: Vec<CellType>,
    point_data: &[Field],
    cell_data: &[Field],
) -> Vtk {
    let flat: Vec<f64> = points.iter().flat_map(|p| p.iter().copied()).collect();
    Vtk {
        version: Version::new((1, 0)),
        title: "helisim".into(),
        byte_order: ByteOrder::LittleEndian,
        file_path: None,
        data: DataSet::inline(UnstructuredGridPiece {
            points: flat.into(),
            cells: Cells { cell_verts: VertexNumbers::XML { connectivity, offsets }, types },
            data: Attributes {
                point: point_data.iter().map(Field::attribute).collect(),
                cell: cell_data.iter().map(Field::attribute).collect(),
            },
        }),
    }
}

/// The volume mesh as VTK_QUADRATIC_TETRA cells, with a `region` cell field (1: fluid) and
/// the given fields.
pub fn volume(mesh: &TetMesh, point_data: &[Field], cell_data: &[Field]) -> Vtk {
    let connectivity: Vec<u64> = mesh.tets.iter().flat_map(|t| t.iter().map(|&n| n as u64)).collect();
    let offsets: Vec<u64> = (1..=mesh.tets.len() as u64).map(|k| 10 * k).collect();
    let mut cells = vec![Field::scalar("region", vec![1.0; mesh.tets.len()])];
    cells.extend_from_slice(cell_data);
    grid(&mesh.points, connectivity, offsets, vec![CellType::QuadraticTetra; mesh.tets.len()], point_data, &cells)
}

/// The boundary as VTK_QUADRATIC_TRIANGLE cells with a `marker` cell field (1 wall, 2 inlet,
/// 3 outlet, 4 body, 5 tail) and the given point fields (on all mesh nodes).
pub fn boundary(mesh: &TetMesh, point_data: &[Field]) -> Vtk {
    let connectivity: Vec<u64> =
        mesh.faces.iter().flat_map(|f| mesh.face_global_nodes(f).into_iter().map(|n| n as u64)).collect();
    let offsets: Vec<u64> = (1..=mesh.faces.len() as u64).map(|k| 6 * k).collect();
    let marker = Field::scalar("marker", mesh.faces.iter().map(|f| f.marker as f64).collect());
    grid(
        &mesh.points,
        connectivity,
        offsets,
        vec![CellType::QuadraticTriangle; mesh.faces.len()],
        point_data,
        &[marker],
    )
}

/// Write a `.vtu` file atomically.
pub fn write(vtk: Vtk, path: &Path) -> Result<(), VtkError> {
    let mut buf = Vec::new();
    vtk.write_xml(&mut buf).map_err(|e| VtkError::Vtk(format!("{e:?}")))?;
    crate::atomic::write(path, &buf).map_err(|source| VtkError::Io { path: path.display().to_string(), source })
}

/// Write a ParaView collection (`.pvd`) of `(time, file)` entries, file names relative to the
/// collection's folder.
pub fn write_pvd(path: &Path, entries: &[(f64, String)]) -> Result<(), VtkError> {
    let mut s = String::from("<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n");
    for (t, file) in entries {
        s.push_str(&format!("    <DataSet timestep=\"{t:e}\" group=\"\" part=\"0\" file=\"{file}\"/>\n"));
    }
    s.push_str("  </Collection>\n</VTKFile>\n");
    crate::atomic::write(path, s.as_bytes()).map_err(|source| VtkError::Io { path: path.display().to_string(), source })
}

/// Names of the boundary markers, for legends.
pub fn marker_legend() -> String {
    (1..=5).map(|m| format!("{m} = {}", markers::name(m))).collect::<Vec<_>>().join(", ")
}
