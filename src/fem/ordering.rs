//! Fill-reducing orderings for the Taylor–Hood systems.
//!
//! METIS' nested dissection (`METIS_NodeND`, through `metis-sys` with the vendored METIS) is
//! computed on the graph of the mesh *nodes* (two nodes adjacent when they share a tetrahedron),
//! and each node's DOFs (three velocity components, then the pressure for a vertex) are kept
//! together in that order. The node graph is a quarter of the DOF graph, and keeping a node's
//! velocity pivots before its pressure pivot suits the sign-regularised LDL^T (docs/performance.md
//! has the measured comparison with faer's AMD).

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

/// The nested-dissection permutation of the nodes of `mesh`: `perm[k]` is the node eliminated
/// `k`-th. `None` if METIS fails.
pub fn node_nested_dissection(mesh: &TetMesh) -> Option<Vec<usize>> {
    let nn = mesh.points.len();
    let mut adj: Vec<Vec<u32>> = vec![Vec::new(); nn];
    for t in &mesh.tets {
        for &a in t {
            for &b in t {
                if a != b {
                    adj[a as usize].push(b);
                }
            }
        }
    }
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
    // METIS' `perm` is the fill-reducing order: perm[k] = node eliminated k-th... METIS defines
    // A(perm, perm) as the reordered matrix, so perm[new] = old.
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
