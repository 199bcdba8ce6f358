//! gmsh MSH 4.1 (ASCII) output and input, so that users can inspect helisim's meshes in gmsh and
//! bring their own.
//!
//! Written: one volume entity (physical group 100, "fluid") holding all nodes and the 10-node
//! tetrahedra (gmsh type 11), and one surface entity per boundary marker (physical group = the
//! marker, named "wall", "inlet", ...) with its 6-node triangles (type 9). gmsh orders the last
//! two edge nodes of a 10-node tetrahedron `(2,3), (1,3)`, VTK `(1,3), (2,3)`; the swap is done
//! here. Read: the same layout, any entity split, nodes of any entity, elements of types 11 and 9
//! (others skipped); the triangles' physical groups become the markers.

use std::collections::HashMap;
use std::fmt::Write;

use crate::mesh::{markers, Marker, MeshError, TetMesh};

/// Physical group of the fluid volume.
pub const FLUID_GROUP: i64 = 100;

/// gmsh's node order of a 10-node tetrahedron from VTK's (and back: the map is an involution).
const TET10_SWAP: [usize; 10] = [0, 1, 2, 3, 4, 5, 6, 7, 9, 8];

/// The mesh as MSH 4.1 ASCII text.
pub fn write_msh(mesh: &TetMesh) -> String {
    let mut used: Vec<Marker> = mesh.faces.iter().map(|f| f.marker).collect();
    used.sort_unstable();
    used.dedup();
    let mut s = String::from("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$PhysicalNames\n");
    let _ = writeln!(s, "{}", used.len() + 1);
    for &m in &used {
        let _ = writeln!(s, "2 {m} \"{}\"", markers::name(m));
    }
    let _ = writeln!(s, "3 {FLUID_GROUP} \"fluid\"\n$EndPhysicalNames\n$Entities\n0 0 {} 1", used.len());
    let (lo, hi) = bounds(&mesh.points);
    for &m in &used {
        let _ = writeln!(s, "{m} {} {} {} {} {} {} 1 {m} 0", lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]);
    }
    let _ = write!(s, "1 {} {} {} {} {} {} 1 {FLUID_GROUP} {}", lo[0], lo[1], lo[2], hi[0], hi[1], hi[2], used.len());
    for &m in &used {
        let _ = write!(s, " {m}");
    }
    s.push_str("\n$EndEntities\n$Nodes\n");
    let n = mesh.points.len();
    let _ = writeln!(s, "1 {n} 1 {n}\n3 1 0 {n}");
    for i in 1..=n {
        let _ = writeln!(s, "{i}");
    }
    for p in &mesh.points {
        let _ = writeln!(s, "{:.17e} {:.17e} {:.17e}", p[0], p[1], p[2]);
    }
    s.push_str("$EndNodes\n$Elements\n");
    let total = mesh.faces.len() + mesh.tets.len();
    let _ = writeln!(s, "{} {total} 1 {total}", used.len() + 1);
    let mut tag = 1;
    for &m in &used {
        let faces: Vec<_> = mesh.faces.iter().filter(|f| f.marker == m).collect();
        let _ = writeln!(s, "2 {m} 9 {}", faces.len());
        for f in faces {
            let nodes = mesh.face_global_nodes(f);
            let _ = write!(s, "{tag}");
            for k in nodes {
                let _ = write!(s, " {}", k + 1);
            }
            s.push('\n');
            tag += 1;
        }
    }
    let _ = writeln!(s, "3 1 11 {}", mesh.tets.len());
    for t in &mesh.tets {
        let _ = write!(s, "{tag}");
        for &k in &TET10_SWAP {
            let _ = write!(s, " {}", t[k] + 1);
        }
        s.push('\n');
        tag += 1;
    }
    s.push_str("$EndElements\n");
    s
}

fn bounds(p: &[[f64; 3]]) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for q in p {
        for i in 0..3 {
            lo[i] = lo[i].min(q[i]);
            hi[i] = hi[i].max(q[i]);
        }
    }
    (lo, hi)
}

/// Errors reading a MSH file.
#[derive(Debug, Clone, PartialEq)]
pub enum MshError {
    /// Not MSH 4.1 ASCII, or a malformed section.
    Format(String),
    /// The mesh itself is invalid.
    Mesh(MeshError),
}

impl std::fmt::Display for MshError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MshError::Format(m) => write!(f, "MSH file: {m}"),
            MshError::Mesh(e) => write!(f, "MSH file: {e}"),
        }
    }
}
impl std::error::Error for MshError {}

/// Parse MSH 4.1 ASCII text into a mesh.
pub fn read_msh(text: &str) -> Result<TetMesh, MshError> {
    let (points, tets, marked) = parse_msh(text)?;
    TetMesh::from_quadratic(points, tets, &marked).map_err(MshError::Mesh)
}

/// [`read_msh`] without the curved-Jacobian check, for a mesh whose inverted curved elements the
/// caller repairs (another mesher's flat elements on a curved boundary can invert; the swimmer
/// mesher's passes after the shell straighten them, `swimmer::shell_on_carved`).
pub fn read_msh_unchecked(text: &str) -> Result<TetMesh, MshError> {
    let (points, tets, marked) = parse_msh(text)?;
    TetMesh::from_quadratic_unchecked(points, tets, &marked).map_err(MshError::Mesh)
}

/// Nodes, 10-node tetrahedra (VTK order) and marked triangles of MSH 4.1 ASCII text.
#[allow(clippy::type_complexity)]
fn parse_msh(text: &str) -> Result<(Vec<[f64; 3]>, Vec<[u32; 10]>, Vec<([u32; 3], Marker)>), MshError> {
    let fmt = |m: &str| MshError::Format(m.to_string());
    let mut lines = text.lines().map(str::trim).filter(|l| !l.is_empty());
    let mut surface_group: HashMap<i64, i64> = HashMap::new();
    let mut node_index: HashMap<u64, u32> = HashMap::new();
    let mut points: Vec<[f64; 3]> = Vec::new();
    let mut tets: Vec<[u32; 10]> = Vec::new();
    let mut tris: Vec<([u32; 3], i64)> = Vec::new();
    let mut tri_nodes: Vec<[u64; 3]> = Vec::new();
    let mut tet_nodes: Vec<[u64; 10]> = Vec::new();
    let nums = |l: &str| -> Result<Vec<f64>, MshError> {
        l.split_whitespace().map(|w| w.parse::<f64>().map_err(|_| fmt(&format!("not a number: `{w}`")))).collect()
    };
    while let Some(l) = lines.next() {
        match l {
            "$MeshFormat" => {
                let v = lines.next().ok_or_else(|| fmt("empty $MeshFormat"))?;
                let w: Vec<&str> = v.split_whitespace().collect();
                if w.first() != Some(&"4.1") || w.get(1) != Some(&"0") {
                    return Err(fmt(&format!("only MSH 4.1 ASCII is read, found `{v}`")));
                }
            }
            "$Entities" => {
                let c = nums(lines.next().ok_or_else(|| fmt("empty $Entities"))?)?;
                let (np, nc, ns, nv) = (c[0] as usize, c[1] as usize, c[2] as usize, c[3] as usize);
                for _ in 0..np + nc {
                    lines.next();
                }
                for _ in 0..ns {
                    let e = nums(lines.next().ok_or_else(|| fmt("short $Entities"))?)?;
                    let nphys = e[7] as usize;
                    if nphys > 0 {
                        surface_group.insert(e[0] as i64, e[8] as i64);
                    }
                }
                for _ in 0..nv {
                    lines.next();
                }
            }
            "$Nodes" => {
                let h = nums(lines.next().ok_or_else(|| fmt("empty $Nodes"))?)?;
                for _ in 0..h[0] as usize {
                    let b = nums(lines.next().ok_or_else(|| fmt("short $Nodes"))?)?;
                    if b[2] != 0.0 {
                        return Err(fmt("parametric nodes are not supported"));
                    }
                    let k = b[3] as usize;
                    let mut tags = Vec::with_capacity(k);
                    for _ in 0..k {
                        tags.push(nums(lines.next().ok_or_else(|| fmt("short node block"))?)?[0] as u64);
                    }
                    for tag in tags {
                        let x = nums(lines.next().ok_or_else(|| fmt("short node block"))?)?;
                        node_index.insert(tag, points.len() as u32);
                        points.push([x[0], x[1], x[2]]);
                    }
                }
            }
            "$Elements" => {
                let h = nums(lines.next().ok_or_else(|| fmt("empty $Elements"))?)?;
                for _ in 0..h[0] as usize {
                    let b = nums(lines.next().ok_or_else(|| fmt("short $Elements"))?)?;
                    let (dim, entity, etype, k) = (b[0] as i64, b[1] as i64, b[2] as i64, b[3] as usize);
                    for _ in 0..k {
                        let e = nums(lines.next().ok_or_else(|| fmt("short element block"))?)?;
                        match (dim, etype) {
                            (3, 11) if e.len() == 11 => {
                                let mut t = [0u64; 10];
                                for (i, &g) in TET10_SWAP.iter().enumerate() {
                                    t[i] = e[1 + g] as u64;
                                }
                                tet_nodes.push(t);
                            }
                            (2, 9) if e.len() == 7 => {
                                tri_nodes.push([e[1] as u64, e[2] as u64, e[3] as u64]);
                                tris.push(([0; 3], *surface_group.get(&entity).unwrap_or(&entity)));
                            }
                            _ => {}
                        }
                    }
                }
            }
            _ => {}
        }
    }
    let idx =
        |tag: u64| node_index.get(&tag).copied().ok_or_else(|| fmt(&format!("element refers to unknown node {tag}")));
    for t in tet_nodes {
        let mut q = [0u32; 10];
        for i in 0..10 {
            q[i] = idx(t[i])?;
        }
        tets.push(q);
    }
    for (k, t) in tri_nodes.into_iter().enumerate() {
        tris[k].0 = [idx(t[0])?, idx(t[1])?, idx(t[2])?];
    }
    if tets.is_empty() {
        return Err(fmt("no 10-node tetrahedra (type 11)"));
    }
    let marked: Vec<([u32; 3], Marker)> = tris
        .into_iter()
        .map(|(t, g)| {
            let m = Marker::try_from(g).map_err(|_| fmt(&format!("physical group {g} is not a marker (1-255)")))?;
            Ok((t, m))
        })
        .collect::<Result<_, MshError>>()?;
    Ok((points, tets, marked))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::structured;

    #[test]
    fn msh_round_trip_preserves_the_mesh() {
        let m = structured::pipe(1.0, 0.0, 2.0, 4, 3).unwrap();
        let back = read_msh(&write_msh(&m)).unwrap();
        assert_eq!(back.tets.len(), m.tets.len());
        assert_eq!(back.faces.len(), m.faces.len());
        assert!((back.volume() - m.volume()).abs() < 1e-12);
        for marker in [markers::WALL, markers::INLET, markers::OUTLET] {
            assert!((back.area(marker) - m.area(marker)).abs() < 1e-12);
        }
        back.check_topology().unwrap();
    }

    #[test]
    fn an_inverted_curved_element_is_refused_unless_read_unchecked() {
        let mut m = structured::pipe(1.0, 0.0, 2.0, 4, 3).unwrap();
        // Push one tetrahedron's first edge node far across the element.
        let t = m.tets[0];
        let (a, b, mid) = (m.points[t[0] as usize], m.points[t[1] as usize], t[4] as usize);
        let c = m.points[t[3] as usize];
        m.points[mid] = std::array::from_fn(|k| 0.5 * (a[k] + b[k]) + 4.0 * (c[k] - 0.5 * (a[k] + b[k])));
        let text = write_msh(&m);
        assert!(matches!(read_msh(&text), Err(MshError::Mesh(MeshError::InvertedCurved { .. }))));
        let back = read_msh_unchecked(&text).unwrap();
        assert_eq!(back.tets.len(), m.tets.len());
        assert!(back.quality().min_jacobian_ratio <= 0.0);
    }

    #[test]
    fn rejects_other_versions() {
        let e = read_msh("$MeshFormat\n2.2 0 8\n$EndMeshFormat\n").unwrap_err();
        assert!(e.to_string().contains("4.1"));
    }
}
