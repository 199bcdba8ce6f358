//! Writes docs/methods/convergence.svg and .png: the manufactured-solution errors against the mesh size.
//! `cargo run --release --example fem_convergence_plot`
use helisim::plot::{Chart, Marker, Model, Series, XAxis};
use helisim::validation::{manufactured_convergence, POLYNOMIAL, TRIGONOMETRIC};

fn main() {
    let mut series = Vec::new();
    for m in [TRIGONOMETRIC, POLYNOMIAL] {
        let (_, table) = manufactured_convergence(&m);
        for (k, name) in ["L2 error of u", "H1 error of u", "L2 error of p"].iter().enumerate() {
            series.push(Series {
                label: format!("{}: {name}", m.name),
                model: Model::Palette(series.len() as u8),
                marker: Marker::nth(k),
                points: table.iter().map(|(n, _, e)| (1.0 / *n as f64, e[k], None)).collect(),
                line: true,
                in_legend: true,
            });
        }
    }
    // Reference slopes h^3 and h^2 through the trigonometric values at h = 1/8.
    let (_, t) = manufactured_convergence(&TRIGONOMETRIC);
    let e8 = t[2].2;
    for (order, base, label) in [(3, e8[0], "slope 3"), (2, e8[1], "slope 2")] {
        series.push(Series {
            label: label.into(),
            model: Model::Palette(6 + order as u8 % 2),
            marker: Marker::Cross,
            points: [0.5, 0.25, 0.125].iter().map(|&h: &f64| (h, base * (h / 0.125).powi(order), None)).collect(),
            line: true,
            in_legend: true,
        });
    }
    let chart = Chart {
        title: "Taylor-Hood P2-P1, manufactured solutions on the unit cube".into(),
        x_label: "h (cube edge)".into(),
        y_label: "error".into(),
        x_axis: XAxis::Log,
        y_log: true,
        series,
        marker_legend: Vec::new(),
    };
    let svg = std::path::Path::new("docs/methods/convergence.svg");
    helisim::output::write_atomic(svg, chart.svg().unwrap().as_bytes()).unwrap();
    chart.write_png(&svg.with_extension("png")).unwrap();
    eprintln!("wrote {} and .png", svg.display());
}
