//! Small SVG charts: markers or lines with optional error bars, on categorical, linear or
//! logarithmic axes. Self-contained so that the plots are deterministic byte for byte.

use std::fmt::Write;

/// Horizontal axis.
#[derive(Debug, Clone, PartialEq)]
pub enum XAxis {
    /// Named categories at x = 0, 1, 2, ...
    Categories(Vec<String>),
    /// A linear numeric axis.
    Linear,
    /// A base-10 logarithmic axis (x must be positive).
    Log,
}

/// An optional `(low, high)` error bar.
pub type ErrorBar = Option<(f64, f64)>;

/// One data series.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Points `(x, y, optional (low, high) error bar)`.
    pub points: Vec<(f64, f64, ErrorBar)>,
    /// Join the points with a line.
    pub line: bool,
}

/// A chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    /// Title.
    pub title: String,
    /// x label.
    pub x_label: String,
    /// y label.
    pub y_label: String,
    /// x axis kind.
    pub x_axis: XAxis,
    /// Logarithmic y axis.
    pub y_log: bool,
    /// Data.
    pub series: Vec<Series>,
}

const COLORS: [&str; 8] = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf"];
const W: f64 = 760.0;
const H: f64 = 460.0;
const LEFT: f64 = 80.0;
const RIGHT: f64 = 200.0;
const TOP: f64 = 40.0;
const BOTTOM: f64 = 70.0;

fn nice_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let span = (hi - lo).max(1e-300);
    let raw = span / 6.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0].iter().map(|m| m * mag).find(|s| *s >= raw).unwrap_or(10.0 * mag);
    let mut t = (lo / step).ceil() * step;
    let mut out = Vec::new();
    while t <= hi + 1e-9 * step {
        out.push(if t.abs() < 1e-12 * step { 0.0 } else { t });
        t += step;
    }
    out
}

/// Ticks of a log10 axis (positions in log10 units): decades, or 1-2-5 within a short range.
fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let mut out = Vec::new();
    let mults: &[f64] = if hi - lo > 3.0 { &[1.0] } else { &[1.0, 2.0, 5.0] };
    for e in (lo.floor() as i32)..=(hi.ceil() as i32) {
        for m in mults {
            let t = (m * 10f64.powi(e)).log10();
            if t >= lo - 1e-9 && t <= hi + 1e-9 {
                out.push(t);
            }
        }
    }
    out
}

fn fmt_tick(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e4).contains(&a) {
        format!("{v:.1e}")
    } else {
        let s = format!("{v:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

impl Chart {
    /// Render to an SVG document.
    pub fn to_svg(&self) -> String {
        let tx = |x: f64| {
            if self.x_axis == XAxis::Log {
                x.log10()
            } else {
                x
            }
        };
        let ty = |y: f64| if self.y_log { y.log10() } else { y };
        let ok = |x: f64, y: f64| {
            x.is_finite() && y.is_finite() && (self.x_axis != XAxis::Log || x > 0.0) && (!self.y_log || y > 0.0)
        };
        let mut xs = Vec::new();
        let mut ys = Vec::new();
        for s in &self.series {
            for &(x, y, e) in &s.points {
                if !ok(x, y) {
                    continue;
                }
                xs.push(tx(x));
                ys.push(ty(y));
                if let Some((lo, hi)) = e {
                    if ok(x, lo) {
                        ys.push(ty(lo));
                    }
                    if ok(x, hi) {
                        ys.push(ty(hi));
                    }
                }
            }
        }
        let (mut x0, mut x1) = match &self.x_axis {
            XAxis::Categories(c) => (-0.5, c.len() as f64 - 0.5),
            _ => {
                (xs.iter().cloned().fold(f64::INFINITY, f64::min), xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max))
            }
        };
        let (mut y0, mut y1) =
            (ys.iter().cloned().fold(f64::INFINITY, f64::min), ys.iter().cloned().fold(f64::NEG_INFINITY, f64::max));
        if !x0.is_finite() {
            (x0, x1) = (0.0, 1.0);
        }
        if !y0.is_finite() {
            (y0, y1) = (0.0, 1.0);
        }
        // Linear y axes start at zero so that bar-like comparisons are not exaggerated.
        if !self.y_log && y0 > 0.0 {
            y0 = 0.0;
        }
        let pad = |a: f64, b: f64| {
            let d = if (b - a).abs() < 1e-300 { a.abs().max(1.0) * 0.1 } else { (b - a) * 0.06 };
            (a - d, b + d)
        };
        if !matches!(self.x_axis, XAxis::Categories(_)) {
            (x0, x1) = pad(x0, x1);
        }
        (y0, y1) = pad(y0, y1);
        let pw = W - LEFT - RIGHT;
        let ph = H - TOP - BOTTOM;
        let px = |x: f64| LEFT + (x - x0) / (x1 - x0) * pw;
        let py = |y: f64| TOP + (1.0 - (y - y0) / (y1 - y0)) * ph;

        let mut s = String::new();
        let _ = writeln!(
            s,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" viewBox="0 0 {W} {H}" font-family="sans-serif" font-size="12">"#
        );
        let _ = writeln!(s, r#"<rect width="{W}" height="{H}" fill="white"/>"#);
        let _ = writeln!(
            s,
            r#"<text x="{}" y="22" text-anchor="middle" font-size="15">{}</text>"#,
            LEFT + pw / 2.0,
            esc(&self.title)
        );
        let _ = writeln!(s, r##"<rect x="{LEFT}" y="{TOP}" width="{pw}" height="{ph}" fill="none" stroke="#333"/>"##);
        // y ticks
        for t in if self.y_log { log_ticks(y0, y1) } else { nice_ticks(y0, y1) } {
            let y = py(t);
            let label = if self.y_log { fmt_tick(10f64.powf(t)) } else { fmt_tick(t) };
            let _ = writeln!(
                s,
                r##"<line x1="{LEFT}" x2="{}" y1="{y:.1}" y2="{y:.1}" stroke="#ddd"/><text x="{}" y="{:.1}" text-anchor="end">{label}</text>"##,
                LEFT + pw,
                LEFT - 6.0,
                y + 4.0
            );
        }
        // x ticks
        match &self.x_axis {
            XAxis::Categories(c) => {
                for (i, name) in c.iter().enumerate() {
                    let x = px(i as f64);
                    let _ = writeln!(
                        s,
                        r#"<text x="{x:.1}" y="{:.1}" text-anchor="end" transform="rotate(-45 {x:.1} {:.1})">{}</text>"#,
                        TOP + ph + 16.0,
                        TOP + ph + 16.0,
                        esc(name)
                    );
                }
            }
            _ => {
                for t in if self.x_axis == XAxis::Log { log_ticks(x0, x1) } else { nice_ticks(x0, x1) } {
                    let x = px(t);
                    let label = if self.x_axis == XAxis::Log { fmt_tick(10f64.powf(t)) } else { fmt_tick(t) };
                    let _ = writeln!(
                        s,
                        r##"<line x1="{x:.1}" x2="{x:.1}" y1="{TOP}" y2="{}" stroke="#eee"/><text x="{x:.1}" y="{}" text-anchor="middle">{label}</text>"##,
                        TOP + ph,
                        TOP + ph + 18.0
                    );
                }
            }
        }
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
            LEFT + pw / 2.0,
            H - 12.0,
            esc(&self.x_label)
        );
        let _ = writeln!(
            s,
            r#"<text x="18" y="{}" text-anchor="middle" transform="rotate(-90 18 {})">{}</text>"#,
            TOP + ph / 2.0,
            TOP + ph / 2.0,
            esc(&self.y_label)
        );
        // data
        let n = self.series.len().max(1) as f64;
        for (k, ser) in self.series.iter().enumerate() {
            let color = COLORS[k % COLORS.len()];
            // Dodge categorical series sideways so error bars do not overlap.
            let dodge =
                if matches!(self.x_axis, XAxis::Categories(_)) { (k as f64 - (n - 1.0) / 2.0) * 0.08 } else { 0.0 };
            let pts: Vec<(f64, f64)> = ser
                .points
                .iter()
                .filter(|(x, y, _)| ok(*x, *y))
                .map(|(x, y, _)| (px(tx(*x) + dodge), py(ty(*y))))
                .collect();
            if ser.line && pts.len() > 1 {
                let d: Vec<String> = pts.iter().map(|(x, y)| format!("{x:.1},{y:.1}")).collect();
                let _ = writeln!(
                    s,
                    r#"<polyline points="{}" fill="none" stroke="{color}" stroke-width="1.5"/>"#,
                    d.join(" ")
                );
            }
            for &(x, y, e) in &ser.points {
                if !ok(x, y) {
                    continue;
                }
                let (cx, cy) = (px(tx(x) + dodge), py(ty(y)));
                if let Some((lo, hi)) = e {
                    if ok(x, lo) && ok(x, hi) {
                        let (a, b) = (py(ty(lo)), py(ty(hi)));
                        let _ = writeln!(
                            s,
                            r#"<line x1="{cx:.1}" x2="{cx:.1}" y1="{a:.1}" y2="{b:.1}" stroke="{color}"/><line x1="{:.1}" x2="{:.1}" y1="{a:.1}" y2="{a:.1}" stroke="{color}"/><line x1="{:.1}" x2="{:.1}" y1="{b:.1}" y2="{b:.1}" stroke="{color}"/>"#,
                            cx - 4.0,
                            cx + 4.0,
                            cx - 4.0,
                            cx + 4.0
                        );
                    }
                }
                let _ = writeln!(s, r#"<circle cx="{cx:.1}" cy="{cy:.1}" r="3.5" fill="{color}"/>"#);
            }
            let ly = TOP + 14.0 + 20.0 * k as f64;
            let lx = LEFT + pw + 14.0;
            let _ = writeln!(
                s,
                r#"<circle cx="{lx}" cy="{ly}" r="4" fill="{color}"/><text x="{}" y="{}">{}</text>"#,
                lx + 10.0,
                ly + 4.0,
                esc(&ser.label)
            );
        }
        s.push_str("</svg>\n");
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_a_valid_looking_svg_with_every_point() {
        let c = Chart {
            title: "t".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            x_axis: XAxis::Categories(vec!["A".into(), "B".into()]),
            y_log: false,
            series: vec![Series {
                label: "s".into(),
                points: vec![(0.0, 1.0, Some((0.5, 1.5))), (1.0, 2.0, None)],
                line: false,
            }],
        };
        let svg = c.to_svg();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert_eq!(svg.matches("<circle").count(), 3); // 2 points + legend
    }

    #[test]
    fn ticks_cover_the_range() {
        let t = nice_ticks(0.0, 0.0113);
        assert!(t.first().unwrap() >= &0.0 && *t.last().unwrap() <= 0.0113 + 1e-12);
        assert!(t.len() >= 3);
    }
}
