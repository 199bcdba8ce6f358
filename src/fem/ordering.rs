//! Fill-reducing orderings for the Taylor–Hood systems.
//!
//! METIS' nested dissection (`METIS_NodeND`, through `metis-sys` with the vendored METIS) is
//! computed on the graph of the mesh *vertices* (two vertices adjacent when they share a
//! tetrahedron), and the mid-edge nodes are placed by the rule
//!
//! ```text
//! key(vertex v)         = (pos(v), 1)
//! key(mid-node of a-b)  = (min(pos(a), pos(b)), 0, max(pos(a), pos(b)))
//! ```
//!
//! (nodes eliminated in increasing key order): each mid-edge node just before the earlier of its
//! two end vertices. That keeps nested dissection's structure: a tetrahedron touching a vertex of
//! one part of a separated graph has no vertex in the other part, so a mid-node with an end in a
//! part couples only to that part and the separator, and is eliminated with the part; a mid-node
//! with both ends on the separator joins it. Each node's DOFs stay together (three velocity
//! components, then the pressure for a vertex).
//!
//! Against METIS on the graph of all nodes (B3 standard, 25 256
//! vertices against 179 361 nodes) the vertex graph takes 0.3 s instead of 2.8 s, the factor has
//! 346 M entries instead of 340 M, and the single-precision factor's refinement needs 2 steps
//! instead of 5 (docs/performance.md, "Ordering").

use meshing::TetMesh;

/// The fill-reducing ordering of the factorisation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Ordering {
    /// METIS nested dissection of the node graph (default).
    #[default]
    NestedDissection,
    /// faer's approximate minimum degree on the DOF graph.
    Amd,
}

use super::taylor_hood::TaylorHood;

/// Held during every METIS call. METIS draws from GKlib's random-number generator, whose state
/// is one process-wide static array (`vendor/GKlib/random.c`, reseeded from the options' fixed
/// seed at each call). Two calls at once, as in `helisim sweep --jobs 2`, would interleave their
/// draws and give orderings, and so results, that differ in the last digits from run to run.
static METIS: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// Separators METIS tries at each bisection (`METIS_OPTION_NSEPS`; it keeps the smallest).
/// Measured on the vertex graph: B3 standard nnz(L) 365.2 M with 1, 345.8 M with 2, 350.5 M with
/// 3; D3 480.1 M with 1, 471.9 M with 2; each extra separator costs about 0.1 s.
const SEPARATORS: metis_sys::idx_t = 2;

/// The nested-dissection permutation of the nodes of `mesh`: `perm[k]` is the node eliminated
/// `k`-th (METIS on the vertex graph, mid-edge nodes placed as the module documentation says).
/// `None` if METIS fails.
pub fn node_nested_dissection(mesh: &TetMesh) -> Option<Vec<usize>> {
    let nv = mesh.n_vertices;
    let mut adj: Vec<Vec<u32>> = vec![Vec::new(); nv];
    for t in &mesh.tets {
        for &a in &t[..4] {
            for &b in &t[..4] {
                if a != b {
                    adj[a as usize].push(b);
                }
            }
        }
    }
    let vertex_order = vertex_nested_dissection(&mut adj)?;
    let mut pos = vec![0usize; nv];
    for (k, &v) in vertex_order.iter().enumerate() {
        pos[v] = k;
    }
    // Vertices come first in the node numbering, so the vertex keys need no mid-node entry.
    let mut key: Vec<(usize, u8, usize)> =
        (0..mesh.points.len()).map(|i| (pos.get(i).copied().unwrap_or(0), 1, 0)).collect();
    for t in &mesh.tets {
        for (k, &(a, b)) in meshing::p2::TET_EDGES.iter().enumerate() {
            let (pa, pb) = (pos[t[a] as usize], pos[t[b] as usize]);
            key[t[4 + k] as usize] = (pa.min(pb), 0, pa.max(pb));
        }
    }
    let mut order: Vec<usize> = (0..key.len()).collect();
    // Keys are distinct (an edge is fixed by its two end positions), so the order is total.
    order.sort_unstable_by_key(|&i| key[i]);
    Some(order)
}

/// METIS' nested dissection of the graph with adjacency lists `adj` (sorted and deduplicated
/// here): `perm[new] = old`.
fn vertex_nested_dissection(adj: &mut [Vec<u32>]) -> Option<Vec<usize>> {
    let nn = adj.len();
    let mut xadj: Vec<metis_sys::idx_t> = Vec::with_capacity(nn + 1);
    let mut adjncy: Vec<metis_sys::idx_t> = Vec::new();
    xadj.push(0);
    for v in adj.iter_mut() {
        v.sort_unstable();
        v.dedup();
        adjncy.extend(v.iter().map(|&x| x as metis_sys::idx_t));
        xadj.push(adjncy.len() as metis_sys::idx_t);
    }
    let mut n = nn as metis_sys::idx_t;
    let mut perm = vec![0 as metis_sys::idx_t; nn];
    let mut iperm = vec![0 as metis_sys::idx_t; nn];
    let mut options = [0 as metis_sys::idx_t; metis_sys::METIS_NOPTIONS as usize];
    // A panic elsewhere while holding the lock leaves METIS' state as good as any other call.
    let _serial = METIS.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
    // SAFETY: the arrays have the lengths METIS documents (xadj n+1, adjncy xadj[n], perm and
    // iperm n, options METIS_NOPTIONS) and outlive the call; METIS writes only perm and iperm.
    let status = unsafe {
        metis_sys::METIS_SetDefaultOptions(options.as_mut_ptr());
        // Deterministic: fixed seed (the default options already use one).
        options[metis_sys::moptions_et_METIS_OPTION_NSEPS as usize] = SEPARATORS;
        metis_sys::METIS_NodeND(
            &mut n,
            xadj.as_mut_ptr(),
            adjncy.as_mut_ptr(),
            std::ptr::null_mut(),
            options.as_mut_ptr(),
            perm.as_mut_ptr(),
            iperm.as_mut_ptr(),
        )
    };
    if status != metis_sys::rstatus_et_METIS_OK {
        return None;
    }
    // METIS defines A(perm, perm) as the reordered matrix, so perm[new] = old.
    Some(perm.into_iter().map(|p| p as usize).collect())
}

/// Expand a node order to an order of the free DOFs: `free_index[dof]` is the free index of a DOF
/// (`usize::MAX` for eliminated DOFs). Returns `perm[new] = old` over the free DOFs.
pub fn expand_to_free_dofs(node_order: &[usize], th: &TaylorHood, free_index: &[usize]) -> Vec<usize> {
    let mut out = Vec::with_capacity(free_index.len());
    for &node in node_order {
        let n = node as u32;
        for c in 0..3 {
            let f = free_index[th.u(n, c)];
            if f != usize::MAX {
                out.push(f);
            }
        }
        if node < th.vertices {
            let f = free_index[th.p(n)];
            if f != usize::MAX {
                out.push(f);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The node order is a permutation, and each mid-edge node comes after every vertex placed
    /// before the earlier of its two end vertices and before that vertex: the rule of the module
    /// documentation, which keeps nested dissection's separators.
    #[test]
    fn mid_nodes_come_just_before_their_earlier_end_vertex() {
        let mesh = meshing::structured::sphere_in_closed_tube(0.3, 1.0, 4.0, 4, 8).expect("mesh");
        let order = node_nested_dissection(&mesh).expect("METIS");
        let mut pos = vec![usize::MAX; mesh.points.len()];
        for (k, &node) in order.iter().enumerate() {
            assert_eq!(pos[node], usize::MAX, "node {node} twice");
            pos[node] = k;
        }
        assert!(pos.iter().all(|&p| p != usize::MAX), "every node ordered");
        // Vertex positions among the vertices alone.
        let nv = mesh.n_vertices;
        let mut vertices_before = vec![0usize; order.len() + 1];
        for (k, &node) in order.iter().enumerate() {
            vertices_before[k + 1] = vertices_before[k] + usize::from(node < nv);
        }
        for t in &mesh.tets {
            for (k, &(a, b)) in meshing::p2::TET_EDGES.iter().enumerate() {
                let (pm, pa, pb) = (pos[t[4 + k] as usize], pos[t[a] as usize], pos[t[b] as usize]);
                let first = pa.min(pb);
                assert!(pm < first, "mid-node after its end vertex");
                assert_eq!(vertices_before[pm], vertices_before[first], "a vertex between a mid-node and its end");
            }
        }
    }
}
