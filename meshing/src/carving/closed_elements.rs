//! Elements whose every node lies on the boundary, and their removal by a centroid split.
//!
//! In a Taylor–Hood P2-P1 discretisation the pressure of vertex `v` enters only the continuity
//! rows `sum_j B_vj u_j` over the velocity nodes of the tetrahedra around `v`. If each of those
//! tetrahedra has all six edges on boundary faces ("closed"), every one of their ten nodes carries a
//! prescribed velocity where the whole boundary is a wall: the row of `v` has no unknown, and
//! unless the prescribed velocity happens to be discretely divergence-free on the patch (a
//! rigid motion is, the thesis' travelling wave is not) the linear system has no solution. Such
//! elements appear in concave creases (the tail root on the body's rear face). Splitting each
//! closed tetrahedron at its centroid gives it an interior vertex, and every edge to that vertex
//! an interior mid-node.

use std::collections::HashSet;

use crate::background::bisection::LinearMesh;
use crate::mesh::TetMesh;

const EDGES: [(usize, usize); 6] = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)];

fn sorted_edge(a: u32, b: u32) -> (u32, u32) {
    (a.min(b), a.max(b))
}

/// Indices of the tetrahedra of `mesh` whose six edges all lie on boundary faces (faces of one
/// tetrahedron only), in increasing order.
pub fn closed_tets(mesh: &LinearMesh) -> Vec<usize> {
    let mut boundary_edges = HashSet::new();
    for f in mesh.boundary_faces() {
        for (a, b) in [(0, 1), (0, 2), (1, 2)] {
            boundary_edges.insert(sorted_edge(f[a], f[b]));
        }
    }
    (0..mesh.tets.len())
        .filter(|&t| {
            let v = mesh.tets[t];
            EDGES.iter().all(|&(a, b)| boundary_edges.contains(&sorted_edge(v[a], v[b])))
        })
        .collect()
}

/// Split every closed tetrahedron (see [`closed_tets`]) into four at its centroid; returns the
/// number split. Each sub-tetrahedron replaces one vertex by the centroid, so orientation and
/// total volume are preserved.
pub fn split_closed_tets(mesh: &mut LinearMesh) -> usize {
    let closed = closed_tets(mesh);
    for &t in &closed {
        let v = mesh.tets[t];
        let p = v.map(|i| mesh.points[i as usize]);
        let c = [0, 1, 2].map(|k| 0.25 * (p[0][k] + p[1][k] + p[2][k] + p[3][k]));
        let ci = mesh.points.len() as u32;
        mesh.points.push(c);
        for k in 0..4 {
            let mut sub = v;
            sub[k] = ci;
            if k == 0 {
                mesh.tets[t] = sub;
            } else {
                mesh.tets.push(sub);
            }
        }
    }
    closed.len()
}

/// Vertices of a quadratic mesh whose tetrahedra have all ten nodes on boundary faces (of any
/// marker): the P1 pressures that a velocity prescribed on the whole boundary leaves without an
/// unknown. Empty for every mesh of [`crate::swimmer::swimmer_mesh`].
pub fn vertices_without_interior_node(mesh: &TetMesh) -> Vec<u32> {
    let mut on_boundary = vec![false; mesh.points.len()];
    for f in &mesh.faces {
        for n in mesh.face_global_nodes(f) {
            on_boundary[n as usize] = true;
        }
    }
    let mut reaches_interior = vec![false; mesh.n_vertices];
    for t in mesh.tets.iter().filter(|t| t.iter().any(|&n| !on_boundary[n as usize])) {
        for &v in &t[..4] {
            reaches_interior[v as usize] = true;
        }
    }
    (0..mesh.n_vertices as u32).filter(|&v| !reaches_interior[v as usize]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::tet_volume;

    fn volume(m: &LinearMesh) -> f64 {
        m.tets.iter().map(|t| tet_volume(t.map(|i| m.points[i as usize]))).sum()
    }

    /// The unit cube as five tetrahedra: the four corner tetrahedra have three boundary faces
    /// (closed), the central one has only interior faces but all its edges are face diagonals
    /// of the cube (closed as well).
    fn cube() -> LinearMesh {
        let points = (0..8).map(|i| [(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64]).collect();
        let mut m =
            LinearMesh { points, tets: vec![[0, 1, 2, 4], [3, 1, 2, 7], [5, 1, 4, 7], [6, 2, 4, 7], [1, 2, 4, 7]] };
        for t in &mut m.tets {
            if tet_volume(t.map(|i| m.points[i as usize])) < 0.0 {
                t.swap(0, 1);
            }
        }
        m
    }

    #[test]
    fn cube_of_five_tets_is_all_closed_and_splits_volume_preserving() {
        let mut m = cube();
        assert_eq!(closed_tets(&m), vec![0, 1, 2, 3, 4]);
        let v0 = volume(&m);
        assert!((v0 - 1.0).abs() < 1e-14);
        assert_eq!(split_closed_tets(&mut m), 5);
        assert_eq!(m.tets.len(), 20);
        assert!((volume(&m) - v0).abs() < 1e-14);
        // Orientation kept: every sub-tetrahedron has the sign of its parent.
        assert!(m.tets.iter().all(|t| tet_volume(t.map(|i| m.points[i as usize])) > 0.0));
        assert!(closed_tets(&m).is_empty());
    }

    #[test]
    fn tets_with_an_interior_edge_are_not_closed() {
        // Two tetrahedra sharing the face (0, 1, 2): that face is interior, but each of its edges
        // is also an edge of a boundary face, so both tetrahedra are closed.
        let points = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.3, 0.3, 1.0], [0.3, 0.3, -1.0]];
        let two = LinearMesh { points, tets: vec![[0, 1, 2, 3], [0, 2, 1, 4]] };
        assert_eq!(closed_tets(&two), vec![0, 1]);
        // A ring of tetrahedra around the interior edge (5, 6): that edge is in no boundary face.
        let mut points = vec![[0.0, 0.0, -1.0], [0.0, 0.0, 1.0]];
        for k in 0..6 {
            let a = k as f64 * std::f64::consts::PI / 3.0;
            points.push([a.cos(), a.sin(), 0.0]);
        }
        let tets = (0..6).map(|k| [0, 1, 2 + k, 2 + (k + 1) % 6]).collect();
        let ring = LinearMesh { points, tets };
        assert!(closed_tets(&ring).is_empty());
    }
}
