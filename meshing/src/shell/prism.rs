//! The splits of a triangular prism into three tetrahedra for a chosen diagonal of each of its
//! three side quadrilaterals.
//!
//! A prism `a0 a1 a2` (bottom) / `b0 b1 b2` (top, `b_i` above `a_i`) has three side
//! quadrilaterals, `k = 0, 1, 2` over the base edge `(p, q) = (k, k + 1 mod 3)`. Each is cut by
//! one diagonal: *rising* from `a_p` to `b_q`, or the other, from `a_q` to `b_p`. Two neighbouring
//! prisms agree on their shared quadrilateral when they choose the same diagonal, whatever else
//! they choose, so a mesher may pick the diagonals for quality and stay conforming. Of the eight
//! choices, six leave a vertex incident to two diagonals and split into three tetrahedra; the two
//! cyclic ones (all rising, or none) cannot be split without a new vertex (Dompierre et al.
//! 1999) and are not offered. (Coning them from the centroid was tried in the tail shell and
//! dropped: its straight edges to the centroid made the curved elements next to the filament
//! invalid, and straightening them lost tail area; docs/methods/meshing.md.)
//!
//! The minimum-index rule ([`crate::structured::split_prism`]) is the special case that takes each
//! quadrilateral's diagonal from its lowest-numbered vertex; it is never cyclic.

use crate::mesh::tet_volume;
use crate::structured::split_prism;

/// The tetrahedra (local vertex indices `0..6`) for each acyclic choice of diagonals,
/// positively oriented on a prism whose bottom `a0 a1 a2` turns counter-clockwise seen from the
/// top.
#[derive(Debug, Clone)]
pub struct PrismSplits {
    by_choice: [Vec<[usize; 4]>; 8],
}

/// Index of a choice of diagonals: bit `k` set when quadrilateral `k`'s diagonal rises.
fn choice_index(rising: [bool; 3]) -> usize {
    (0..3).filter(|&k| rising[k]).map(|k| 1 << k).sum()
}

/// The diagonals that the tetrahedra `tets` (local indices) cut the side quadrilaterals by.
fn diagonals_of(tets: &[[usize; 4]]) -> [bool; 3] {
    let has = |u: usize, v: usize| tets.iter().any(|t| t.contains(&u) && t.contains(&v));
    std::array::from_fn(|k| {
        let (p, q) = (k, (k + 1) % 3);
        debug_assert!(has(p, q + 3) != has(q, p + 3), "one diagonal per quadrilateral");
        has(p, q + 3)
    })
}

/// The right prism over the unit triangle: the reference the splits are oriented on.
fn reference_prism() -> [[f64; 3]; 6] {
    let base = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    std::array::from_fn(|i| if i < 3 { base[i] } else { [base[i - 3][0], base[i - 3][1], 1.0] })
}

impl PrismSplits {
    /// The six splits.
    pub fn new() -> PrismSplits {
        let mut by_choice: [Vec<[usize; 4]>; 8] = Default::default();
        // The minimum-index split depends only on which vertex is lowest and on which of two
        // pairs holds the next lowest: twelve orders give the six acyclic splits.
        for lowest in 0..6 {
            for next in 0..6 {
                if next == lowest {
                    continue;
                }
                let mut rank = [0u32; 6];
                let mut r = 2;
                for (v, slot) in rank.iter_mut().enumerate() {
                    *slot = if v == lowest {
                        0
                    } else if v == next {
                        1
                    } else {
                        r += 1;
                        r
                    };
                }
                let tets: Vec<[usize; 4]> =
                    split_prism(rank).iter().map(|t| t.map(|x| rank.iter().position(|&y| y == x).unwrap())).collect();
                let c = choice_index(diagonals_of(&tets));
                if by_choice[c].is_empty() {
                    by_choice[c] = tets;
                }
            }
        }
        let p = reference_prism();
        for tets in by_choice.iter_mut() {
            for t in tets.iter_mut() {
                if tet_volume(t.map(|i| p[i])) < 0.0 {
                    t.swap(1, 2);
                }
            }
        }
        PrismSplits { by_choice }
    }

    /// The split for the given diagonals (`rising[k]`: quadrilateral `k` cut from `a_k` to
    /// `b_{k+1}`), `None` for the two cyclic choices.
    pub fn tets(&self, rising: [bool; 3]) -> Option<&[[usize; 4]]> {
        let tets = &self.by_choice[choice_index(rising)];
        (!tets.is_empty()).then_some(tets.as_slice())
    }
}

impl Default for PrismSplits {
    fn default() -> Self {
        PrismSplits::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_acyclic_choice_fills_the_prism_once_with_the_diagonals_asked() {
        let splits = PrismSplits::new();
        let p = reference_prism();
        for c in 0..8 {
            let rising: [bool; 3] = std::array::from_fn(|k| c & (1 << k) != 0);
            let cyclic = rising[0] == rising[1] && rising[1] == rising[2];
            let Some(tets) = splits.tets(rising) else {
                assert!(cyclic, "{rising:?} has a split");
                continue;
            };
            assert!(!cyclic && tets.len() == 3, "{rising:?}");
            // Positive volumes summing to the prism's 1/2: no overlap, no gap.
            let vols: Vec<f64> = tets.iter().map(|t| tet_volume(t.map(|i| p[i]))).collect();
            assert!(vols.iter().all(|&v| v > 1e-3), "{rising:?}: {vols:?}");
            assert!((vols.iter().sum::<f64>() - 0.5).abs() < 1e-12, "{rising:?}: {vols:?}");
            assert_eq!(diagonals_of(tets), rising);
        }
    }

    #[test]
    fn the_minimum_index_rule_is_one_of_the_choices() {
        let splits = PrismSplits::new();
        for ids in [[7u32, 3, 9, 1, 8, 2], [0, 1, 2, 3, 4, 5], [5, 4, 3, 2, 1, 0], [10, 30, 20, 11, 31, 21]] {
            let local: Vec<[usize; 4]> =
                split_prism(ids).iter().map(|t| t.map(|x| ids.iter().position(|&y| y == x).unwrap())).collect();
            let rising = diagonals_of(&local);
            let sorted = |ts: &[[usize; 4]]| {
                let mut v: Vec<[usize; 4]> = ts
                    .iter()
                    .map(|t| {
                        let mut s = *t;
                        s.sort_unstable();
                        s
                    })
                    .collect();
                v.sort_unstable();
                v
            };
            assert_eq!(sorted(&local), sorted(splits.tets(rising).expect("acyclic")), "{ids:?}");
        }
    }
}
