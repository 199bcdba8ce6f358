//! Stage 3 of the swimmer mesher: element quality. Vertex smoothing ([`smoothing`]), topological
//! flips and edge removal ([`flips`], whose element score every stage shares), and the short-edge
//! collapse ([`coarsening`]) that the economy fill strips the interior with.

pub mod coarsening;
pub mod flips;
pub mod smoothing;
