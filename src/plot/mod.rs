//! Charts for the comparison reports, drawn with `plotters` as SVG and PNG: markers (or lines)
//! with error bars on categorical, linear or logarithmic axes, a legend beside the plot that
//! never overlaps it, one colour per model and one marker per amplitude group.
//!
//! Text is laid out and drawn with the DejaVu Sans font embedded in the binary (`ab_glyph`), so
//! the plots need no system font and are the same on every machine.

use plotters::coord::Shift;
use plotters::prelude::*;

static FONT: &[u8] = include_bytes!("DejaVuSans.ttf");

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        if plotters::style::register_font("sans-serif", FontStyle::Normal, FONT).is_err() {
            panic!("the embedded font DejaVuSans.ttf is valid");
        }
    });
}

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

/// Which model a series shows: its colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Model {
    /// helisim's finite-element results.
    Helisim,
    /// helisim's finite-element results with the thesis' travelling-wave tail.
    HelisimWave,
    /// helisim's resistive-force theory.
    HelisimRft,
    /// The thesis' COMSOL tables.
    Comsol,
    /// The thesis' RFT with Lighthill's coefficients.
    ThesisRft,
    /// The thesis' RFT with Lauga's wall coefficients.
    ThesisRftWall,
    /// The experiments.
    Experiment,
    /// Any other series: the `k`-th colour of a palette.
    Palette(u8),
    /// The `k`-th of several helisim series in one chart (blues, purples, teals, oranges: never a
    /// reference's red, black, green or brown).
    HelisimSeries(u8),
}

impl Model {
    fn color(self) -> RGBColor {
        match self {
            Model::Helisim => RGBColor(31, 119, 180),
            Model::HelisimWave => RGBColor(23, 190, 207),
            Model::HelisimRft => RGBColor(148, 103, 189),
            Model::Comsol => RGBColor(214, 39, 40),
            Model::ThesisRft => RGBColor(44, 160, 44),
            Model::ThesisRftWall => RGBColor(140, 86, 75),
            Model::Experiment => RGBColor(0, 0, 0),
            Model::Palette(k) => [
                RGBColor(31, 119, 180),
                RGBColor(214, 39, 40),
                RGBColor(44, 160, 44),
                RGBColor(255, 127, 14),
                RGBColor(148, 103, 189),
                RGBColor(140, 86, 75),
                RGBColor(227, 119, 194),
                RGBColor(23, 190, 207),
            ][k as usize % 8],
            Model::HelisimSeries(k) => [
                RGBColor(31, 119, 180),
                RGBColor(148, 103, 189),
                RGBColor(23, 190, 207),
                RGBColor(255, 127, 14),
                RGBColor(227, 119, 194),
                RGBColor(188, 189, 34),
                RGBColor(100, 149, 237),
                RGBColor(106, 61, 154),
            ][k as usize % 8],
        }
    }
}

/// The marker of a series: one per amplitude group.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    /// Filled circle.
    Circle,
    /// Filled square.
    Square,
    /// Filled triangle.
    Triangle,
    /// Cross.
    Cross,
    /// None: the line alone (a wall's outline).
    Hidden,
}

impl Marker {
    /// The marker of the `k`-th amplitude group.
    pub fn nth(k: usize) -> Marker {
        [Marker::Circle, Marker::Square, Marker::Triangle, Marker::Cross][k % 4]
    }
}

/// One data series.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Colour.
    pub model: Model,
    /// Marker.
    pub marker: Marker,
    /// Points `(x, y, optional (low, high) error bar)`.
    pub points: Vec<(f64, f64, ErrorBar)>,
    /// Join the points with a line.
    pub line: bool,
    /// Listed in the legend (one series of each model is).
    pub in_legend: bool,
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
    /// What each marker stands for (drawn in grey below the models).
    pub marker_legend: Vec<(Marker, String)>,
}

const WIDTH: u32 = 1100;
const HEIGHT: u32 = 560;
const LEGEND_WIDTH: u32 = 330;

/// Ticks of a log axis within `[lo, hi]`: 1, 2, 5 times the powers of ten (every decade alone
/// when the range spans more than three), at least two.
pub fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let mut out = Vec::new();
    let decades = (hi / lo).log10();
    let mults: &[f64] = if decades > 3.0 {
        &[1.0]
    } else if decades > 1.0 {
        &[1.0, 2.0, 5.0]
    } else {
        &[1.0, 1.5, 2.0, 3.0, 5.0, 7.0]
    };
    for e in (lo.log10().floor() as i32)..=(hi.log10().ceil() as i32) {
        for m in mults {
            let t = m * 10f64.powi(e);
            if t >= lo * (1.0 - 1e-9) && t <= hi * (1.0 + 1e-9) {
                out.push(t);
            }
        }
    }
    if out.len() < 2 {
        out = vec![lo, hi];
    }
    out
}

fn range_of(values: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite() && (!log || *v > 0.0)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return if log { (0.1, 1.0) } else { (0.0, 1.0) };
    }
    if log {
        let pad = (hi / lo).powf(0.05).max(1.05);
        (lo / pad, hi * pad)
    } else {
        let pad = ((hi - lo) * 0.06).max(hi.abs().max(lo.abs()) * 0.02).max(1e-12);
        (lo - pad, hi + pad)
    }
}

/// A tick label; `scale` is the axis' largest magnitude, which decides one format for all its
/// ticks (exponent notation below 0.01 and from 1e4, decimals otherwise).
fn fmt_tick(v: f64, scale: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if (1e-2..1e4).contains(&scale) {
        let s = format!("{v:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{v:.1e}")
    }
}

type Error = String;

fn err(e: impl std::fmt::Display) -> Error {
    e.to_string()
}

impl Chart {
    /// The chart as SVG text.
    pub fn svg(&self) -> Result<String, Error> {
        register_font();
        let mut s = String::new();
        {
            let root = SVGBackend::with_string(&mut s, (WIDTH, HEIGHT)).into_drawing_area();
            self.draw(&root)?;
            root.present().map_err(err)?;
        }
        Ok(s)
    }

    /// Write the chart as a PNG image to `path`, atomically.
    pub fn write_png(&self, path: &std::path::Path) -> Result<(), Error> {
        register_font();
        let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(std::path::Path::new("."));
        std::fs::create_dir_all(dir).map_err(err)?;
        let tmp = tempfile::Builder::new().prefix(".helisim-").suffix(".png").tempfile_in(dir).map_err(err)?;
        {
            let root = BitMapBackend::new(tmp.path(), (WIDTH, HEIGHT)).into_drawing_area();
            self.draw(&root)?;
            root.present().map_err(err)?;
        }
        tmp.persist(path).map_err(err)?;
        Ok(())
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), Error> {
        root.fill(&WHITE).map_err(err)?;
        let (plot, legend) = root.split_horizontally(WIDTH - LEGEND_WIDTH);
        let ys = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().flat_map(|&(_, y, e)| [Some(y), e.map(|x| x.0), e.map(|x| x.1)]).flatten());
        let (y0, y1) = range_of(ys, self.y_log);
        let xs = self.series.iter().flat_map(|s| s.points.iter().map(|p| p.0));
        let y_scale = y0.abs().max(y1.abs());
        let x_scale = self.series.iter().flat_map(|s| s.points.iter().map(|p| p.0.abs())).fold(0.0, f64::max);
        let ylog = (y0..y1).log_scale().with_key_points(log_ticks(y0, y1));
        match &self.x_axis {
            XAxis::Categories(names) => {
                let n = names.len().max(1) as f64;
                let fmt = |x: &f64| {
                    let k = x.round();
                    if (x - k).abs() < 0.01 && k >= 0.0 && (k as usize) < names.len() {
                        names[k as usize].clone()
                    } else {
                        String::new()
                    }
                };
                // Series side by side around each category, so that their markers do not hide each
                // other.
                let m = self.series.len().max(1) as f64;
                let shift = |k: usize| if m > 1.0 { (k as f64 / (m - 1.0) - 0.5) * 0.5 } else { 0.0 };
                let ticks = Some(names.len().max(1));
                if self.y_log {
                    self.draw_on(&plot, -0.6..n - 0.4, ylog, &fmt, ticks, &shift, y_scale)?;
                } else {
                    self.draw_on(&plot, -0.6..n - 0.4, y0..y1, &fmt, ticks, &shift, y_scale)?;
                }
            }
            XAxis::Linear => {
                let (x0, x1) = range_of(xs, false);
                if self.y_log {
                    self.draw_on(&plot, x0..x1, ylog, &|x| fmt_tick(*x, x_scale), None, &|_| 0.0, y_scale)?;
                } else {
                    self.draw_on(&plot, x0..x1, y0..y1, &|x| fmt_tick(*x, x_scale), None, &|_| 0.0, y_scale)?;
                }
            }
            XAxis::Log => {
                let (x0, x1) = range_of(xs, true);
                let xr = (x0..x1).log_scale().with_key_points(log_ticks(x0, x1));
                if self.y_log {
                    self.draw_on(&plot, xr, ylog, &|x| fmt_tick(*x, x_scale), None, &|_| 0.0, y_scale)?;
                } else {
                    self.draw_on(&plot, xr, y0..y1, &|x| fmt_tick(*x, x_scale), None, &|_| 0.0, y_scale)?;
                }
            }
        }
        self.draw_legend(&legend)
    }

    #[allow(clippy::too_many_arguments)]
    fn draw_on<DB, X, Y>(
        &self,
        area: &DrawingArea<DB, Shift>,
        x: X,
        y: Y,
        x_fmt: &dyn Fn(&f64) -> String,
        x_ticks: Option<usize>,
        shift: &dyn Fn(usize) -> f64,
        y_scale: f64,
    ) -> Result<(), Error>
    where
        DB: DrawingBackend,
        X: plotters::coord::ranged1d::AsRangedCoord<Value = f64>,
        Y: plotters::coord::ranged1d::AsRangedCoord<Value = f64>,
        X::CoordDescType: plotters::coord::ranged1d::ValueFormatter<f64>,
        Y::CoordDescType: plotters::coord::ranged1d::ValueFormatter<f64>,
    {
        let label_font = ("sans-serif", 15).into_font();
        let mut chart = ChartBuilder::on(area)
            .caption(&self.title, ("sans-serif", 18).into_font())
            .margin(12)
            .x_label_area_size(60)
            .y_label_area_size(80)
            .build_cartesian_2d(x, y)
            .map_err(err)?;
        let y_fmt = |y: &f64| fmt_tick(*y, y_scale);
        let mut mesh = chart.configure_mesh();
        mesh.x_label_formatter(x_fmt)
            .y_label_formatter(&y_fmt)
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .label_style(label_font.clone())
            .axis_desc_style(label_font);
        mesh.light_line_style(RGBColor(242, 242, 242));
        if let Some(n) = x_ticks {
            mesh.x_labels(n).disable_x_mesh();
        }
        mesh.draw().map_err(err)?;
        for (k, s) in self.series.iter().enumerate() {
            let dx = shift(k);
            let color = s.model.color();
            let pts: Vec<(f64, f64)> = s
                .points
                .iter()
                .map(|&(x, y, _)| (x + dx, y))
                .filter(|p| p.1.is_finite() && (!self.y_log || p.1 > 0.0))
                .collect();
            if s.line && pts.len() > 1 {
                chart.draw_series(LineSeries::new(pts.clone(), color.stroke_width(2))).map_err(err)?;
            }
            for &(x, y, e) in &s.points {
                if let Some((lo, hi)) = e {
                    if lo.is_finite() && hi.is_finite() && (!self.y_log || lo > 0.0) {
                        chart
                            .draw_series(std::iter::once(plotters::element::ErrorBar::new_vertical(
                                x + dx,
                                lo,
                                y,
                                hi,
                                color.filled(),
                                8,
                            )))
                            .map_err(err)?;
                    }
                }
            }
            match s.marker {
                Marker::Circle => chart.draw_series(pts.iter().map(|&p| Circle::new(p, 5, color.filled()))).map(|_| ()),
                Marker::Square => chart
                    .draw_series(
                        pts.iter().map(|&p| EmptyElement::at(p) + Rectangle::new([(-5, -5), (5, 5)], color.filled())),
                    )
                    .map(|_| ()),
                Marker::Triangle => {
                    chart.draw_series(pts.iter().map(|&p| TriangleMarker::new(p, 7, color.filled()))).map(|_| ())
                }
                Marker::Cross => {
                    chart.draw_series(pts.iter().map(|&p| Cross::new(p, 5, color.stroke_width(2)))).map(|_| ())
                }
                Marker::Hidden => Ok(()),
            }
            .map_err(err)?;
        }
        Ok(())
    }

    fn draw_legend<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), Error> {
        let font = ("sans-serif", 14).into_font().color(&BLACK);
        let mut y = 50i32;
        let entry = |marker: Marker, color: RGBColor, line: bool, text: &str, y: i32| -> Result<(), Error> {
            if line {
                area.draw(&PathElement::new(vec![(8, y), (30, y)], color.stroke_width(2))).map_err(err)?;
            }
            let at = (19, y);
            match marker {
                Marker::Circle => area.draw(&Circle::new(at, 5, color.filled())),
                Marker::Square => area.draw(&Rectangle::new([(14, y - 5), (24, y + 5)], color.filled())),
                Marker::Triangle => area.draw(&TriangleMarker::new(at, 7, color.filled())),
                Marker::Cross => area.draw(&Cross::new(at, 5, color.stroke_width(2))),
                Marker::Hidden => Ok(()),
            }
            .map_err(err)?;
            // The label is shortened until it fits in the legend's width.
            let mut label = text.to_string();
            while area.estimate_text_size(&label, &font).map_err(err)?.0 > LEGEND_WIDTH - 50
                && label.chars().count() > 4
            {
                let keep: String = label.chars().take(label.chars().count() - 2).collect();
                label = format!("{}…", keep.trim_end_matches('…'));
            }
            area.draw(&Text::new(label, (38, y - 8), font.clone())).map_err(err)
        };
        let mut listed: Vec<&str> = Vec::new();
        for s in self.series.iter().filter(|s| s.in_legend) {
            if listed.contains(&s.label.as_str()) {
                continue;
            }
            listed.push(&s.label);
            entry(Marker::Square, s.model.color(), s.line, &s.label, y)?;
            y += 22;
        }
        if !self.marker_legend.is_empty() {
            y += 12;
            for (m, text) in &self.marker_legend {
                entry(*m, RGBColor(110, 110, 110), false, text, y)?;
                y += 22;
            }
        }
        Ok(())
    }
}
