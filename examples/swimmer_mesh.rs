//! Mesh one thesis-like swimmer and print the report.
//! `cargo run --release --example swimmer_mesh -- B LAMBDA RC OFFSET [coarse|standard|fine] [helix|straight|sheared]`
use meshing::geometry::{SwimmerDomain, TailShape};
use meshing::swimmer::{swimmer_mesh, MeshSizes, Preset};
use meshing::{Envelope, Handedness, Helix};

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let num = |i: usize, d: f64| a.get(i).and_then(|x| x.parse().ok()).unwrap_or(d);
    let preset = match a.get(4).map(|s| s.as_str()) {
        Some("coarse") => Preset::Coarse,
        Some("fine") => Preset::Fine,
        _ => Preset::Standard,
    };
    let tail = match a.get(5).map(|s| s.as_str()) {
        Some("straight") => TailShape::Straight,
        Some("sheared") => TailShape::Sheared,
        _ => TailShape::Helical,
    };
    let envelope = if tail == TailShape::Sheared {
        Envelope::Exponential { rate: 100.0 / 4.8 }
    } else {
        Envelope::Gaussian { width: 0.3 }
    };
    let d = SwimmerDomain {
        channel_radius: num(2, 1.8),
        channel_length: 50.0,
        offset: num(3, 0.0),
        axial: 0.0,
        body_radius: 0.79,
        cylinder_length: 3.21,
        hemisphere: true,
        rim_radius: 0.08,
        helix: Helix::new(num(0, 0.2), num(1, 1.6), 4.8, envelope, Handedness::Left, 0.0).unwrap(),
        filament_radius: 0.05,
        root_taper: None,
        tail,
    };
    let (m, r) = swimmer_mesh(&d, &MeshSizes::preset(preset)).unwrap();
    let q = &r.quality;
    println!(
        "{} tets, {} nodes, {} TH dofs, dihedral {:.2}..{:.2}, min jac {:.3}, errors vol/tail/body {:?}, edges around {:.1}, straight {}, straightened {}, {:?}, {:.2} s",
        q.tets, q.nodes, r.taylor_hood_dofs, q.min_dihedral, q.max_dihedral, q.min_jacobian_ratio,
        r.errors().map(|e| format!("{:.2e}", e)), r.tail_edges_around, r.straight_boundary_edges, r.straightened_edges, (&r.carve, &r.smoothing), r.seconds
    );
    println!("histogram {:?}", q.histogram);
    census(&m, &d);
    m.check_topology().unwrap();
}

#[allow(dead_code)]
fn census(m: &meshing::TetMesh, d: &SwimmerDomain) {
    let mut c = [0usize; 4];
    for t in 0..m.tets.len() {
        let x = m.tet_points(t);
        let p = [0, 1, 2].map(|i| (x[0][i] + x[1][i] + x[2][i] + x[3][i]) / 4.0);
        let k = if d.tail_distance(p) < 0.3 {
            0
        } else if d.body_distance(p) < 0.3 {
            1
        } else if p[0] > -6.0 && p[0] < 5.0 {
            2
        } else {
            3
        };
        c[k] += 1;
    }
    println!("census: tail<0.3 {}, body<0.3 {}, near {}, far {}", c[0], c[1], c[2], c[3]);
    // Where the elements near the tail are: by the centroid's distance from the tail surface.
    let edges = [0.0, 0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.5, 1.0, 2.0, f64::INFINITY];
    let mut bins = vec![0usize; edges.len() - 1];
    for t in 0..m.tets.len() {
        let x = m.tet_points(t);
        let p = [0, 1, 2].map(|i| (x[0][i] + x[1][i] + x[2][i] + x[3][i]) / 4.0);
        let dt = d.tail_distance(p).max(0.0);
        let k = edges.windows(2).position(|w| dt < w[1]).unwrap_or(edges.len() - 2);
        bins[k] += 1;
    }
    println!("tetrahedra by the centroid's distance from the tail, bin edges {edges:?}: {bins:?}");
}
