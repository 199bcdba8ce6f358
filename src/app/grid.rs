//! Parameter grids (`helisim sweep TEMPLATE --vary KEY=...`): the cases of the Cartesian product
//! of the varied values, written as case files under `DIR/cases/` so that a study can be rerun,
//! every one validated before any is computed, and a plot of U* and Omega* over the grid.

use std::path::Path;

use super::sweep::{SweepCase, SweepOutcome};
use super::{Error, Result};
use crate::case::schema::{self, Kind};
use crate::case::{Case, Uses};
use crate::plot::{Chart, Marker, Model, Series, XAxis};

/// One grid axis: a numeric field and its values.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// Dotted case-file key.
    pub key: String,
    /// Values, as written into the case files.
    pub values: Vec<f64>,
    /// Whether the field is an integer.
    pub integer: bool,
}

/// Parse `KEY=V1,V2,...` or `KEY=START:STOP:N` (N values from START to STOP, both included).
pub fn parse_axis(spec: &str) -> Result<Axis> {
    let bad = |why: String| Error::Input(format!("--vary {spec}: {why}"));
    let (key, values) = spec.split_once('=').ok_or_else(|| bad("expected KEY=V1,V2,... or KEY=START:STOP:N".into()))?;
    let key = key.trim();
    let field = schema::field(key)
        .ok_or_else(|| bad(format!("`{key}` is not a case-file field (`helisim fields` lists them)")))?;
    let integer = match field.kind {
        Kind::Number => false,
        Kind::Integer => true,
        _ => return Err(bad(format!("`{key}` is not numeric; --vary takes numeric fields"))),
    };
    let num = |s: &str| s.trim().parse::<f64>().map_err(|_| bad(format!("`{s}` is not a number")));
    let values: Vec<f64> = if values.contains(':') {
        let parts: Vec<&str> = values.split(':').collect();
        if parts.len() != 3 {
            return Err(bad("a range is START:STOP:N".into()));
        }
        let (a, b) = (num(parts[0])?, num(parts[1])?);
        let n: usize = parts[2].trim().parse().map_err(|_| bad(format!("`{}` is not a count", parts[2])))?;
        if !(1..=1000).contains(&n) {
            return Err(bad(format!("N = {n}: allowed 1 to 1000")));
        }
        // Rounded to 12 significant digits, so that 0.15:0.35:5 gives 0.2 and not 0.19999999999999998
        // in the case files and tables.
        let round = |v: f64| format!("{v:.11e}").parse::<f64>().unwrap_or(v);
        (0..n).map(|k| if n == 1 { a } else { round(a + (b - a) * k as f64 / (n - 1) as f64) }).collect()
    } else {
        values.split(',').map(num).collect::<Result<_>>()?
    };
    if values.is_empty() {
        return Err(bad("no values".into()));
    }
    if integer && values.iter().any(|v| v.fract() != 0.0 || *v < 0.0) {
        return Err(bad(format!("`{key}` takes non-negative integers")));
    }
    Ok(Axis { key: key.to_string(), values, integer })
}

fn value_text(v: f64, integer: bool) -> String {
    if integer {
        format!("{}", v as i64)
    } else {
        let s = format!("{v:?}");
        if s.contains('.') || s.contains('e') {
            s
        } else {
            format!("{s}.0")
        }
    }
}

/// The grid's cases: every combination of the axes' values applied to `template`, named
/// `<robot> [key=value, ...]`, validated for `run` (the first bad point stops the grid, naming
/// its values) and written to `out/cases/`.
pub fn cases(source: &Path, template: &Case, specs: &[String], out: &Path) -> Result<Vec<SweepCase>> {
    let axes: Vec<Axis> = specs.iter().map(|s| parse_axis(s)).collect::<Result<_>>()?;
    let mut points: Vec<Vec<(usize, f64)>> = vec![Vec::new()];
    for (a, axis) in axes.iter().enumerate() {
        points = points
            .into_iter()
            .flat_map(|p| {
                axis.values.iter().map(move |&v| {
                    let mut q = p.clone();
                    q.push((a, v));
                    q
                })
            })
            .collect();
    }
    let mut out_cases = Vec::new();
    for p in points {
        let mut case = template.clone();
        let mut varied = Vec::new();
        let mut label = Vec::new();
        for &(a, v) in &p {
            let axis = &axes[a];
            let text = value_text(v, axis.integer);
            let origin = format!("{} with --vary {}={text}", source.display(), axis.key);
            case = case.with_field(&axis.key, &text, &origin)?;
            varied.push((axis.key.clone(), text.clone()));
            label.push(format!("{}={}", axis.key, crate::case::schema::fmt_num(v)));
        }
        case.case.name = format!("{} [{}]", template.case.name, label.join(", "));
        let origin = format!("{} with --vary {}", source.display(), label.join(" "));
        case.validate_for(Uses::RUN.or(Uses::MESH)).map_err(|e| e.with_path(&origin))?;
        out_cases.push(SweepCase { source: source.to_path_buf(), case, varied });
    }
    for c in &out_cases {
        let file = out.join("cases").join(format!("{}.toml", file_stem(&c.case.case.name)));
        crate::output::write_atomic(&file, crate::catalogue::render(&c.case).as_bytes())?;
    }
    Ok(out_cases)
}

/// A case name as a file or folder name: `*` spelled `star`, spaces and brackets dropped.
pub fn file_stem(name: &str) -> String {
    name.replace('*', "star").replace(", ", "_").replace(' ', "_").replace(['[', ']'], "")
}

/// Plots of U* and Omega* over the grid (`out/plots/grid_U_star.svg` and `.png`, ...): against
/// the first varied key, one line per value of the second.
pub fn plot(o: &SweepOutcome, cases: &[SweepCase], out: &Path) -> Result<()> {
    let Some(first) = cases.first() else { return Ok(()) };
    let keys: Vec<String> = first.varied.iter().map(|(k, _)| k.clone()).collect();
    let Some(x_key) = keys.first() else { return Ok(()) };
    for (name, label, get) in [
        (
            "grid_U_star",
            "U* = U / (f D)",
            (|r: &crate::record::RunRecord| r.summary.u_star) as fn(&crate::record::RunRecord) -> f64,
        ),
        ("grid_Omega_star", "Omega* [rad per tail period]", |r| r.summary.omega_star),
    ] {
        type Line = (String, Vec<(f64, f64, crate::plot::ErrorBar)>);
        let mut lines: Vec<Line> = Vec::new();
        for r in &o.records {
            let Some(c) = cases.iter().find(|c| c.case.case.name == r.summary.case) else { continue };
            let x: f64 = c.varied[0].1.parse().unwrap_or(f64::NAN);
            let group = c.varied.get(1).map(|(k, v)| format!("{k} = {v}")).unwrap_or_else(|| "helisim".into());
            match lines.iter_mut().find(|(g, _)| *g == group) {
                Some((_, pts)) => pts.push((x, get(r), None)),
                None => lines.push((group, vec![(x, get(r), None)])),
            }
        }
        let series = lines
            .into_iter()
            .enumerate()
            .map(|(k, (g, mut pts))| {
                pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                Series {
                    label: g,
                    model: Model::Helisim,
                    marker: Marker::nth(k),
                    points: pts,
                    line: true,
                    in_legend: true,
                }
            })
            .collect();
        let chart = Chart {
            title: format!("{}: {label} over the grid", first.case.case.name.split(" [").next().unwrap_or("")),
            x_label: x_key.clone(),
            y_label: label.into(),
            x_axis: XAxis::Linear,
            y_log: false,
            series,
            marker_legend: Vec::new(),
        };
        let svg = chart.svg().map_err(Error::Compute)?;
        crate::output::write_atomic(&out.join("plots").join(format!("{name}.svg")), svg.as_bytes())?;
        chart.write_png(&out.join("plots").join(format!("{name}.png"))).map_err(Error::Compute)?;
    }
    Ok(())
}
