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
    /// Not MSH 4.1 ASCII, or a malformed section: the line (1-based; the last line plus one at
    /// the end of the file) and what is wrong.
    Format {
        /// Line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// The mesh itself is invalid.
    Mesh(MeshError),
}

impl std::fmt::Display for MshError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MshError::Format { line, message } => write!(f, "line {line}: {message}"),
            MshError::Mesh(e) => write!(f, "not a valid mesh: {e}"),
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

/// The lines of a MSH file, with their numbers, blank lines skipped.
struct Lines<'a> {
    it: std::iter::Enumerate<std::str::Lines<'a>>,
    last: usize,
    /// The number of the file's last line when the file does not end with a newline: a file cut
    /// short usually ends in the middle of a line.
    unfinished: Option<usize>,
}

impl<'a> Lines<'a> {
    fn new(text: &'a str) -> Self {
        let unfinished = (!text.is_empty() && !text.ends_with('\n')).then(|| text.lines().count());
        Lines { it: text.lines().enumerate(), last: 0, unfinished }
    }

    /// An error on `line` about `what`: the end of the file if the line is an unfinished last one.
    fn bad_line(&self, line: usize, what: &str, message: String) -> MshError {
        if self.unfinished == Some(line) {
            self.err(line, format!("the file ends in the middle of {what} (the last line is cut short)"))
        } else {
            self.err(line, message)
        }
    }

    fn err(&self, line: usize, message: impl Into<String>) -> MshError {
        MshError::Format { line, message: message.into() }
    }

    /// The next non-blank line, or `None` at the end.
    fn next(&mut self) -> Option<(usize, &'a str)> {
        for (i, l) in self.it.by_ref() {
            self.last = i + 1;
            let t = l.trim();
            if !t.is_empty() {
                return Some((i + 1, t));
            }
        }
        None
    }

    /// The next line; the end of the file is an error naming what was expected.
    fn expect(&mut self, what: &str) -> Result<(usize, &'a str), MshError> {
        let end = self.last + 1;
        self.next().ok_or_else(|| self.err(end, format!("the file ends where {what} was expected")))
    }

    /// The next line as at least `n` numbers of type `T`.
    fn numbers<T: std::str::FromStr>(&mut self, n: usize, what: &str) -> Result<(usize, Vec<T>), MshError> {
        let (line, l) = self.expect(what)?;
        let v: Vec<T> = l
            .split_whitespace()
            .map(|w| {
                w.parse::<T>().map_err(|_| self.bad_line(line, what, format!("`{w}` is not a valid number in {what}")))
            })
            .collect::<Result<_, _>>()?;
        if v.len() < n {
            return Err(self.bad_line(line, what, format!("{what} needs {n} numbers, found {}", v.len())));
        }
        Ok((line, v))
    }

    /// Skip to the line `end` (the end of an unread section).
    fn skip_to(&mut self, end: &str) -> Result<(), MshError> {
        loop {
            let (_, l) = self.expect(end)?;
            if l == end {
                return Ok(());
            }
        }
    }

    /// The next line must be `end`.
    fn close(&mut self, end: &str) -> Result<(), MshError> {
        let (line, l) = self.expect(end)?;
        if l == end {
            Ok(())
        } else {
            Err(self.err(line, format!("expected {end}, found `{l}`")))
        }
    }
}

/// A count read from the file, refused when more entries than the file has lines could follow
/// (so that a corrupted count cannot ask for any amount of memory).
fn count(lines: &Lines, line: usize, v: u64, text_lines: usize, what: &str) -> Result<usize, MshError> {
    if v as u128 > text_lines as u128 {
        return Err(lines.err(line, format!("{what} = {v} is more than the file's {text_lines} lines can hold")));
    }
    Ok(v as usize)
}

/// The marker of a surface physical group: by its name (`wall`, `inlet`, `outlet`, `body`,
/// `tail`) if it has one of them, else by its number if 1 to 5.
fn marker_of_group(tag: i64, names: &HashMap<i64, String>) -> Option<Marker> {
    if let Some(n) = names.get(&tag) {
        if let Some(m) = (1..=5).find(|&m| markers::name(m) == n.as_str()) {
            return Some(m);
        }
    }
    (1..=5).contains(&tag).then_some(tag as Marker)
}

/// Nodes, 10-node tetrahedra (VTK order) and marked triangles of MSH 4.1 ASCII text.
#[allow(clippy::type_complexity)]
fn parse_msh(text: &str) -> Result<(Vec<[f64; 3]>, Vec<[u32; 10]>, Vec<([u32; 3], Marker)>), MshError> {
    let total_lines = text.lines().count().max(1);
    let mut lines = Lines::new(text);
    let mut group_names: HashMap<i64, String> = HashMap::new();
    let mut surface_group: HashMap<i64, i64> = HashMap::new();
    let mut node_index: HashMap<u64, u32> = HashMap::new();
    let mut points: Vec<[f64; 3]> = Vec::new();
    let mut tet_nodes: Vec<(usize, [u64; 10])> = Vec::new();
    let mut tri_nodes: Vec<(usize, [u64; 3], i64)> = Vec::new();
    let mut format_seen = false;
    while let Some((line, l)) = lines.next() {
        match l {
            "$MeshFormat" => {
                let (fl, v) = lines.expect("the version line of $MeshFormat")?;
                let w: Vec<&str> = v.split_whitespace().collect();
                if w.first() != Some(&"4.1") || w.get(1) != Some(&"0") {
                    return Err(lines.err(fl, format!("only MSH 4.1 ASCII (`4.1 0 8`) is read, found `{v}`")));
                }
                lines.close("$EndMeshFormat")?;
                format_seen = true;
            }
            "$PhysicalNames" => {
                let (hl, h) = lines.numbers::<u64>(1, "the count of $PhysicalNames")?;
                for _ in 0..count(&lines, hl, h[0], total_lines, "the count of physical names")? {
                    let (pl, p) = lines.expect("a physical name")?;
                    let mut w = p.splitn(3, char::is_whitespace);
                    let (Some(dim), Some(tag), Some(name)) = (w.next(), w.next(), w.next()) else {
                        return Err(lines.err(pl, "a physical name is `dim tag \"name\"`"));
                    };
                    let tag: i64 = tag.parse().map_err(|_| lines.err(pl, format!("`{tag}` is not a group tag")))?;
                    if dim == "2" {
                        group_names.insert(tag, name.trim().trim_matches('"').to_string());
                    }
                }
                lines.close("$EndPhysicalNames")?;
            }
            "$Entities" => {
                let (hl, c) = lines.numbers::<u64>(4, "the counts of $Entities")?;
                let np = count(&lines, hl, c[0], total_lines, "points")?;
                let nc = count(&lines, hl, c[1], total_lines, "curves")?;
                let ns = count(&lines, hl, c[2], total_lines, "surfaces")?;
                let nv = count(&lines, hl, c[3], total_lines, "volumes")?;
                for _ in 0..np + nc {
                    lines.expect("an entity")?;
                }
                for _ in 0..ns {
                    let (el, e) = lines.numbers::<f64>(8, "a surface entity")?;
                    let nphys = e[7];
                    if nphys < 0.0 || nphys.fract() != 0.0 || e.len() < 8 + nphys as usize {
                        return Err(lines.err(el, "a surface entity's physical tags do not match their count"));
                    }
                    if nphys >= 1.0 {
                        surface_group.insert(e[0] as i64, e[8] as i64);
                    }
                }
                for _ in 0..nv {
                    lines.expect("a volume entity")?;
                }
                lines.close("$EndEntities")?;
            }
            "$Nodes" => {
                let (hl, h) = lines.numbers::<u64>(4, "the header of $Nodes")?;
                let blocks = count(&lines, hl, h[0], total_lines, "node blocks")?;
                count(&lines, hl, h[1], total_lines, "nodes")?;
                for _ in 0..blocks {
                    let (bl, b) = lines.numbers::<i64>(4, "a node block header")?;
                    if b[2] != 0 {
                        return Err(lines.err(bl, "parametric nodes are not read"));
                    }
                    let k = count(&lines, bl, b[3].max(0) as u64, total_lines, "nodes in the block")?;
                    let mut tags = Vec::with_capacity(k);
                    for _ in 0..k {
                        tags.push(lines.numbers::<u64>(1, "a node tag")?.1[0]);
                    }
                    for tag in tags {
                        let (xl, x) = lines.numbers::<f64>(3, "node coordinates")?;
                        if !x[..3].iter().all(|v| v.is_finite()) {
                            return Err(lines.err(xl, "node coordinates must be finite"));
                        }
                        if node_index.insert(tag, points.len() as u32).is_some() {
                            return Err(lines.err(xl, format!("node {tag} is defined twice")));
                        }
                        points.push([x[0], x[1], x[2]]);
                    }
                }
                lines.close("$EndNodes")?;
            }
            "$Elements" => {
                let (hl, h) = lines.numbers::<u64>(4, "the header of $Elements")?;
                let blocks = count(&lines, hl, h[0], total_lines, "element blocks")?;
                for _ in 0..blocks {
                    let (bl, b) = lines.numbers::<i64>(4, "an element block header")?;
                    let (dim, entity, etype) = (b[0], b[1], b[2]);
                    let k = count(&lines, bl, b[3].max(0) as u64, total_lines, "elements in the block")?;
                    for _ in 0..k {
                        let (el, e) = lines.numbers::<u64>(1, "an element")?;
                        match (dim, etype) {
                            (3, 11) => {
                                if e.len() != 11 {
                                    return Err(lines.bad_line(
                                        el,
                                        "an element",
                                        format!("a 10-node tetrahedron has 10 nodes, found {}", e.len() - 1),
                                    ));
                                }
                                let mut t = [0u64; 10];
                                for (i, &g) in TET10_SWAP.iter().enumerate() {
                                    t[i] = e[1 + g];
                                }
                                tet_nodes.push((el, t));
                            }
                            (2, 9) => {
                                if e.len() != 7 {
                                    return Err(lines.bad_line(
                                        el,
                                        "an element",
                                        format!("a 6-node triangle has 6 nodes, found {}", e.len() - 1),
                                    ));
                                }
                                let group = surface_group.get(&entity).copied().unwrap_or(entity);
                                tri_nodes.push((el, [e[1], e[2], e[3]], group));
                            }
                            (3, 4) | (2, 2) => {
                                return Err(lines.err(
                                    el,
                                    "linear elements: helisim reads quadratic meshes (10-node tetrahedra, 6-node \
                                     triangles; gmsh -order 2)",
                                ))
                            }
                            _ => {}
                        }
                    }
                }
                lines.close("$EndElements")?;
            }
            s if s.starts_with("$End") => return Err(lines.err(line, format!("`{s}` closes no section"))),
            s if s.starts_with('$') => lines.skip_to(&format!("$End{}", &s[1..]))?,
            other => return Err(lines.err(line, format!("expected a section such as $Nodes, found `{other}`"))),
        }
    }
    let end = lines.last + 1;
    if !format_seen {
        return Err(lines.err(1, "no $MeshFormat section: not a MSH file"));
    }
    let idx = |line: usize, tag: u64| {
        node_index.get(&tag).copied().ok_or_else(|| lines.err(line, format!("element refers to unknown node {tag}")))
    };
    let mut tets = Vec::with_capacity(tet_nodes.len());
    for (line, t) in tet_nodes {
        let mut q = [0u32; 10];
        for i in 0..10 {
            q[i] = idx(line, t[i])?;
        }
        tets.push(q);
    }
    if tets.is_empty() {
        return Err(lines.err(end, "no 10-node tetrahedra (element type 11) in the file"));
    }
    let mut marked = Vec::with_capacity(tri_nodes.len());
    for (line, t, g) in tri_nodes {
        let m = marker_of_group(g, &group_names).ok_or_else(|| {
            lines.err(
                line,
                format!(
                    "surface physical group {g}{} is not one of wall (1), inlet (2), outlet (3), body (4), tail (5)",
                    group_names.get(&g).map(|n| format!(" (\"{n}\")")).unwrap_or_default()
                ),
            )
        })?;
        marked.push(([idx(line, t[0])?, idx(line, t[1])?, idx(line, t[2])?], m));
    }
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
        assert!(e.to_string().contains("4.1") && e.to_string().starts_with("line 2:"), "{e}");
    }

    #[test]
    fn a_truncated_file_names_the_line_where_it_ends() {
        let m = structured::pipe(1.0, 0.0, 2.0, 4, 3).unwrap();
        let text = write_msh(&m);
        // Cut anywhere: in the middle of a line (the last line unfinished) or after one.
        for tenth in 1..10 {
            let cut = &text[..text.len() * tenth / 10];
            let e = read_msh(cut).unwrap_err();
            assert!(matches!(e, MshError::Format { .. }), "{e}");
            assert!(e.to_string().contains("the file ends"), "cut at {tenth}/10: {e}");
        }
    }

    #[test]
    fn groups_are_read_by_name_whatever_their_numbers() {
        let m = structured::pipe(1.0, 0.0, 2.0, 4, 3).unwrap();
        let text = write_msh(&m);
        // The wall's group renumbered 41 (its name and its surface entity's physical tag).
        let mut out = Vec::new();
        let mut in_entities = false;
        for l in text.lines() {
            if l == "$Entities" {
                in_entities = true;
            } else if l == "$EndEntities" {
                in_entities = false;
            }
            let mut w: Vec<String> = l.split_whitespace().map(str::to_string).collect();
            if l == "2 1 \"wall\"" {
                out.push("2 41 \"wall\"".to_string());
            } else if in_entities && w.len() == 10 && w[0] == "1" {
                w[8] = "41".into();
                out.push(w.join(" "));
            } else {
                out.push(l.to_string());
            }
        }
        let back = read_msh(&out.join("\n")).unwrap();
        assert!((back.area(markers::WALL) - m.area(markers::WALL)).abs() < 1e-12);
        // A group that is neither named nor numbered as a marker is refused by line.
        let unnamed = out.join("\n").replace("2 41 \"wall\"", "2 41 \"side\"");
        let e = read_msh(&unnamed).unwrap_err().to_string();
        assert!(e.contains("group 41 (\"side\")") && e.starts_with("line "), "{e}");
    }

    mod fuzz {
        use super::*;
        use proptest::prelude::*;

        fn small_mesh_text() -> String {
            write_msh(&structured::pipe(1.0, 0.0, 2.0, 3, 2).unwrap())
        }

        proptest! {
            #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

            /// Any prefix of a valid file is an error or a mesh, never a panic.
            #[test]
            fn a_truncated_file_never_panics(cut in 0.0f64..1.0) {
                let text = small_mesh_text();
                let n = ((text.len() as f64) * cut) as usize;
                let mut k = n.min(text.len());
                while !text.is_char_boundary(k) {
                    k -= 1;
                }
                let r = read_msh(&text[..k]);
                if k < text.len() / 2 {
                    prop_assert!(r.is_err());
                }
            }

            /// Tokens replaced by other numbers, words or nothing give an error or a mesh, never a
            /// panic.
            #[test]
            fn a_mutated_file_never_panics(
                edits in proptest::collection::vec((0usize..100_000, prop_oneof![
                    Just(String::new()),
                    Just("-1".to_string()),
                    Just("999999999999".to_string()),
                    Just("1e308".to_string()),
                    Just("nan".to_string()),
                    Just("x".to_string()),
                    Just("$EndNodes".to_string()),
                    (0u32..50).prop_map(|v| v.to_string()),
                ]), 1..6)
            ) {
                let text = small_mesh_text();
                let mut tokens: Vec<String> = text.split(' ').map(str::to_string).collect();
                for (at, word) in edits {
                    let i = at % tokens.len();
                    tokens[i] = word;
                }
                let _ = read_msh(&tokens.join(" "));
            }
        }
    }
}
