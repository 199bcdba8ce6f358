//! The quadratic (P2) Lagrange tetrahedron and triangle, in VTK's node order.
//!
//! Tetrahedron nodes: vertices 0-3, then the mid-edge nodes of the edges
//! `(0,1) (1,2) (0,2) (0,3) (1,3) (2,3)` (VTK_QUADRATIC_TETRA). With the barycentric coordinates
//! `L0 = 1 - xi - eta - zeta, L1 = xi, L2 = eta, L3 = zeta` the shape functions are
//! `N_i = L_i (2 L_i - 1)` at the vertices and `N_ij = 4 L_i L_j` at the edges.
//!
//! Triangle nodes (VTK_QUADRATIC_TRIANGLE): vertices 0-2, then edges `(0,1) (1,2) (0,2)`.

/// Vertex pairs of the six tetrahedron edges, in node order 4..9.
pub const TET_EDGES: [(usize, usize); 6] = [(0, 1), (1, 2), (0, 2), (0, 3), (1, 3), (2, 3)];

/// The four faces of a tetrahedron as vertex triples; face `f` is opposite vertex `OPPOSITE[f]`.
pub const TET_FACES: [[usize; 3]; 4] = [[0, 1, 2], [0, 1, 3], [1, 2, 3], [0, 2, 3]];
/// The vertex opposite each face of [`TET_FACES`].
pub const OPPOSITE: [usize; 4] = [3, 2, 0, 1];

/// Local tetrahedron node of the edge `(a, b)` (vertex indices 0..4).
pub fn edge_node(a: usize, b: usize) -> usize {
    let (a, b) = if a < b { (a, b) } else { (b, a) };
    4 + TET_EDGES.iter().position(|&e| e == (a, b)).expect("an edge of the tetrahedron")
}

/// The six P2 nodes (tetrahedron-local) of face `f`, in triangle node order.
pub fn face_nodes(f: usize) -> [usize; 6] {
    let [a, b, c] = TET_FACES[f];
    [a, b, c, edge_node(a, b), edge_node(b, c), edge_node(a, c)]
}

/// Barycentric coordinates of a reference point.
#[inline]
pub fn barycentric(xi: [f64; 3]) -> [f64; 4] {
    [1.0 - xi[0] - xi[1] - xi[2], xi[0], xi[1], xi[2]]
}

/// Reference coordinates of the tetrahedron's vertices.
pub const REF_VERTICES: [[f64; 3]; 4] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// Gradients of the barycentric coordinates with respect to `xi`.
const DL: [[f64; 3]; 4] = [[-1.0, -1.0, -1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// P2 shape function values at `xi`.
pub fn shape(xi: [f64; 3]) -> [f64; 10] {
    let l = barycentric(xi);
    let mut n = [0.0; 10];
    for i in 0..4 {
        n[i] = l[i] * (2.0 * l[i] - 1.0);
    }
    for (k, &(a, b)) in TET_EDGES.iter().enumerate() {
        n[4 + k] = 4.0 * l[a] * l[b];
    }
    n
}

/// P2 shape function gradients with respect to `xi` at `xi`.
pub fn shape_gradients(xi: [f64; 3]) -> [[f64; 3]; 10] {
    let l = barycentric(xi);
    let mut g = [[0.0; 3]; 10];
    for i in 0..4 {
        for d in 0..3 {
            g[i][d] = (4.0 * l[i] - 1.0) * DL[i][d];
        }
    }
    for (k, &(a, b)) in TET_EDGES.iter().enumerate() {
        for d in 0..3 {
            g[4 + k][d] = 4.0 * (DL[a][d] * l[b] + l[a] * DL[b][d]);
        }
    }
    g
}

/// P1 shape functions (the barycentric coordinates) at `xi`.
pub fn shape_p1(xi: [f64; 3]) -> [f64; 4] {
    barycentric(xi)
}

/// Jacobian `dx/dxi` (row `i` = component `i` of x) of the P2 map of `nodes` at `xi`, and its
/// determinant.
pub fn jacobian(nodes: &[[f64; 3]; 10], xi: [f64; 3]) -> ([[f64; 3]; 3], f64) {
    jacobian_with(nodes, &shape_gradients(xi))
}

/// The determinant of [`jacobian`], with the shape gradients `g` at the point given.
pub fn jacobian_det_with(nodes: &[[f64; 3]; 10], g: &[[f64; 3]; 10]) -> f64 {
    jacobian_with(nodes, g).1
}

fn jacobian_with(nodes: &[[f64; 3]; 10], g: &[[f64; 3]; 10]) -> ([[f64; 3]; 3], f64) {
    let mut j = [[0.0; 3]; 3];
    for a in 0..10 {
        for i in 0..3 {
            for d in 0..3 {
                j[i][d] += nodes[a][i] * g[a][d];
            }
        }
    }
    let det = det3(&j);
    (j, det)
}

/// Determinant of a 3x3 matrix.
#[inline]
pub fn det3(j: &[[f64; 3]; 3]) -> f64 {
    j[0][0] * (j[1][1] * j[2][2] - j[1][2] * j[2][1]) - j[0][1] * (j[1][0] * j[2][2] - j[1][2] * j[2][0])
        + j[0][2] * (j[1][0] * j[2][1] - j[1][1] * j[2][0])
}

/// Inverse of a 3x3 matrix with determinant `det`.
#[inline]
pub fn inv3(j: &[[f64; 3]; 3], det: f64) -> [[f64; 3]; 3] {
    let d = 1.0 / det;
    [
        [
            (j[1][1] * j[2][2] - j[1][2] * j[2][1]) * d,
            (j[0][2] * j[2][1] - j[0][1] * j[2][2]) * d,
            (j[0][1] * j[1][2] - j[0][2] * j[1][1]) * d,
        ],
        [
            (j[1][2] * j[2][0] - j[1][0] * j[2][2]) * d,
            (j[0][0] * j[2][2] - j[0][2] * j[2][0]) * d,
            (j[0][2] * j[1][0] - j[0][0] * j[1][2]) * d,
        ],
        [
            (j[1][0] * j[2][1] - j[1][1] * j[2][0]) * d,
            (j[0][1] * j[2][0] - j[0][0] * j[2][1]) * d,
            (j[0][0] * j[1][1] - j[0][1] * j[1][0]) * d,
        ],
    ]
}

/// Point of the P2 map at `xi`.
pub fn map_point(nodes: &[[f64; 3]; 10], xi: [f64; 3]) -> [f64; 3] {
    let n = shape(xi);
    let mut x = [0.0; 3];
    for a in 0..10 {
        for i in 0..3 {
            x[i] += n[a] * nodes[a][i];
        }
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shape_functions_are_nodal_and_sum_to_one() {
        let mut refs = REF_VERTICES.to_vec();
        for &(a, b) in &TET_EDGES {
            let p = REF_VERTICES[a];
            let q = REF_VERTICES[b];
            refs.push([(p[0] + q[0]) / 2.0, (p[1] + q[1]) / 2.0, (p[2] + q[2]) / 2.0]);
        }
        for (i, r) in refs.iter().enumerate() {
            let n = shape(*r);
            for (j, v) in n.iter().enumerate() {
                assert!((v - if i == j { 1.0 } else { 0.0 }).abs() < 1e-14);
            }
        }
        let g = shape_gradients([0.2, 0.3, 0.1]);
        for d in 0..3 {
            assert!(g.iter().map(|x| x[d]).sum::<f64>().abs() < 1e-14);
        }
    }

    #[test]
    fn gradients_match_finite_differences() {
        let x = [0.21, 0.17, 0.33];
        let g = shape_gradients(x);
        for d in 0..3 {
            let mut a = x;
            let mut b = x;
            a[d] += 1e-6;
            b[d] -= 1e-6;
            let (na, nb) = (shape(a), shape(b));
            for k in 0..10 {
                assert!(((na[k] - nb[k]) / 2e-6 - g[k][d]).abs() < 1e-8);
            }
        }
    }

    #[test]
    fn face_nodes_are_the_face_vertices_and_edges() {
        assert_eq!(face_nodes(0), [0, 1, 2, 4, 5, 6]);
        assert_eq!(face_nodes(2), [1, 2, 3, 5, 9, 8]);
    }
}
