//! How many tetrahedra a graded bisection background mesh of a swimmer's channel needs.
//! `cargo run --release --example background_mesh -- B LAMBDA H_TAIL`
use meshing::geometry::{SwimmerDomain, TailShape};
use meshing::{Envelope, Handedness, Helix};

fn main() {
    let a: Vec<f64> = std::env::args().skip(1).map(|x| x.parse().unwrap()).collect();
    let (b, lambda, h_tail) =
        (a.first().copied().unwrap_or(0.4), a.get(1).copied().unwrap_or(0.8), a.get(2).copied().unwrap_or(0.04));
    let d = SwimmerDomain {
        channel_radius: 1.8,
        channel_length: 50.0,
        offset: 0.0,
        axial: 0.0,
        body_radius: 0.79,
        cylinder_length: 3.21,
        hemisphere: true,
        rim_radius: 0.08,
        helix: Helix::new(b, lambda, 4.8, Envelope::Gaussian { width: 0.3 }, Handedness::Left, 0.0).unwrap(),
        filament_radius: 0.05,
        root_taper: None,
        tail: TailShape::Helical,
    };
    let mid = d.mid_x();
    let t = std::time::Instant::now();
    let size = |p: [f64; 3]| {
        let dt = d.tail_distance(p).max(0.0);
        let db = d.body_distance(p).abs();
        (h_tail + 0.25 * dt).min(0.1 + 0.25 * db).min(0.6)
    };
    // Cubes of 0.6 across the channel's bounding box (the cut to the cylinder comes later).
    let m = meshing::background::bisection::graded_box(
        [mid - 25.0, -1.8, -1.8],
        [mid + 25.0, 1.8, 1.8],
        [84, 6, 6],
        size,
        30,
    );
    println!(
        "B {b} lambda {lambda} h_tail {h_tail}: {} tets, {} vertices, {:.2} s",
        m.tets.len(),
        m.points.len(),
        t.elapsed().as_secs_f64()
    );
}
