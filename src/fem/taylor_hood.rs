//! Degrees of freedom of the Taylor–Hood P2-P1 element on a [`TetMesh`].
//!
//! Velocity component `c` at node `n` is DOF `3 n + c` (node-interleaved, so a node's three
//! components are adjacent); the pressure at vertex `v` is DOF `3 N + v` with `N` the number of
//! nodes (the vertices are the mesh's first nodes).

use meshing::TetMesh;

/// The DOF layout.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TaylorHood {
    /// Number of P2 nodes.
    pub nodes: usize,
    /// Number of vertices (P1 pressure nodes).
    pub vertices: usize,
}

impl TaylorHood {
    /// The layout for `mesh`.
    pub fn new(mesh: &TetMesh) -> Self {
        Self { nodes: mesh.points.len(), vertices: mesh.n_vertices }
    }
    /// Total number of DOFs.
    pub fn len(&self) -> usize {
        3 * self.nodes + self.vertices
    }
    /// Whether there are no DOFs.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Number of velocity DOFs.
    pub fn velocity_len(&self) -> usize {
        3 * self.nodes
    }
    /// Velocity DOF of node `n`, component `c`.
    #[inline]
    pub fn u(&self, n: u32, c: usize) -> usize {
        3 * n as usize + c
    }
    /// Pressure DOF of vertex `v`.
    #[inline]
    pub fn p(&self, v: u32) -> usize {
        3 * self.nodes + v as usize
    }
    /// The 34 DOFs of a tetrahedron: 30 velocity (node-major) then 4 pressure.
    #[inline]
    pub fn element_dofs(&self, t: &[u32; 10]) -> [usize; 34] {
        let mut d = [0usize; 34];
        for (a, &n) in t.iter().enumerate() {
            for c in 0..3 {
                d[3 * a + c] = self.u(n, c);
            }
        }
        for k in 0..4 {
            d[30 + k] = self.p(t[k]);
        }
        d
    }
}
