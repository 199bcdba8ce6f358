//! Side-by-side comparison of results with the thesis' tables: markdown and long-form CSV tables
//! with relative differences, and the plots of the thesis' Figures 5.8, 5.9, 5.16, 5.17.
//!
//! Every source (a model's result records, or a series of a reference table) becomes a
//! [`Source`]: robots with their tail geometry and whichever quantities it has, all in helisim's
//! sign conventions ([`crate::record`]: U > 0 nose first, Omega > 0 against the tail, Q > 0
//! towards the nose). How each reference table's columns map to these, and with which sign, is
//! declared in data, `cases/reference/tables.csv` ([`Declaration`]): COMSOL counts Q positive
//! from nose to tail, so its Q values (and min/max) change sign before any difference is taken,
//! and the tables say so. A reference row is compared with a result of the same robot in a set
//! the table applies to (COMSOL's centre table with `channel1-center` results only, ...).
//!
//! Result series are named by model and preset ("helisim (rigid helix, standard)"); two inputs
//! of the same model and preset are both kept, labelled by their file names.

use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::fmt::Write;
use std::path::PathBuf;

use crate::plot::{Chart, ErrorBar, Marker, Model, Series, XAxis};
use crate::record::{wave_speed, Summary};
use crate::reference::{Table, TableError};

/// The compared quantities.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Quantity {
    /// U / (f D).
    UStar,
    /// Body angular velocity per tail period.
    OmegaStar,
    /// Flow rate / (f D^3).
    QStar,
    /// Forward speed, m/s.
    U,
    /// Body rotation, Hz.
    Omega,
    /// U / V.
    UOverV,
}

impl Quantity {
    /// All quantities, in table order.
    pub const ALL: [Quantity; 6] =
        [Quantity::UStar, Quantity::OmegaStar, Quantity::QStar, Quantity::U, Quantity::Omega, Quantity::UOverV];

    /// Column name (`comparison.csv`'s `quantity`).
    pub fn key(self) -> &'static str {
        match self {
            Quantity::U => "U_m_s",
            Quantity::Omega => "Omega_hz",
            Quantity::UOverV => "U_over_V",
            Quantity::UStar => "U_star",
            Quantity::OmegaStar => "Omega_star",
            Quantity::QStar => "Q_star",
        }
    }

    /// The quantity of a column name.
    pub fn of_key(k: &str) -> Option<Quantity> {
        Quantity::ALL.into_iter().find(|q| q.key() == k)
    }

    /// Axis label.
    pub fn label(self) -> &'static str {
        match self {
            Quantity::U => "forward speed U [m/s]",
            Quantity::Omega => "body rotation Omega [Hz]",
            Quantity::UOverV => "U / V",
            Quantity::UStar => "U* = U / (f D)",
            Quantity::OmegaStar => "Omega* [rad per tail period]",
            Quantity::QStar => "Q* = Q / (f D^3), positive towards the nose",
        }
    }
}

/// One robot of one source.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Point {
    /// Data set of a result (empty for a reference row).
    pub set: String,
    /// Tail amplitude, mm.
    pub amplitude_mm: f64,
    /// Tail wavelength, mm.
    pub wavelength_mm: f64,
    /// Tail frequency, Hz.
    pub f_hz: f64,
    /// Values by quantity, in helisim's sign conventions, with their error bars.
    pub values: BTreeMap<Quantity, (f64, ErrorBar)>,
}

impl Point {
    fn new(set: &str, b: f64, l: f64, f: f64) -> Self {
        Self { set: set.into(), amplitude_mm: b, wavelength_mm: l, f_hz: f, values: BTreeMap::new() }
    }
    fn put(&mut self, q: Quantity, v: f64, e: ErrorBar) {
        if v.is_finite() {
            self.values.insert(q, (v, e));
        }
    }
    /// Fill the quantities that follow from the given ones (`U*` from `U`, `U/V`, `Omega*` ...).
    fn derive(&mut self) {
        let (f, b, l) = (self.f_hz, self.amplitude_mm * 1e-3, self.wavelength_mm * 1e-3);
        let scaled = |e: ErrorBar, s: f64| e.map(|(lo, hi)| (lo * s, hi * s));
        let d = 0.01;
        let v = wave_speed(f, b, l);
        if let Some(&(u, e)) = self.values.get(&Quantity::U) {
            if !self.values.contains_key(&Quantity::UStar) {
                self.put(Quantity::UStar, u / (f * d), scaled(e, 1.0 / (f * d)));
            }
        } else if let Some(&(u, e)) = self.values.get(&Quantity::UStar) {
            self.put(Quantity::U, u * f * d, scaled(e, f * d));
        }
        if let Some(&(u, e)) = self.values.get(&Quantity::U) {
            if !self.values.contains_key(&Quantity::UOverV) {
                self.put(Quantity::UOverV, u / v, scaled(e, 1.0 / v));
            }
        }
        if let Some(&(w, e)) = self.values.get(&Quantity::Omega) {
            if !self.values.contains_key(&Quantity::OmegaStar) {
                self.put(Quantity::OmegaStar, w * 2.0 * PI / f, scaled(e, 2.0 * PI / f));
            }
        } else if let Some(&(w, e)) = self.values.get(&Quantity::OmegaStar) {
            self.put(Quantity::Omega, w * f / (2.0 * PI), scaled(e, f / (2.0 * PI)));
        }
    }
}

/// A named list of robots: a model's results, or a series of a reference table.
#[derive(Debug, Clone, PartialEq)]
pub struct Source {
    /// Legend label.
    pub label: String,
    /// Colour of its plots.
    pub model: Model,
    /// For a reference: its table's name (`comsol_channel2_center`) and the sets it applies to.
    pub reference: Option<(String, Vec<String>)>,
    /// For results: the mesh preset and tail model they were computed with.
    pub preset: String,
    /// Tail model of a finite-element result.
    pub tail_model: String,
    /// Robots in order.
    pub points: Vec<(String, Point)>,
    /// Notes on its conventions (conversions made), for the report.
    pub notes: Vec<String>,
}

impl Source {
    fn point(&self, case: &str, set: &str) -> Option<&Point> {
        self.points.iter().find(|(c, p)| c == case && (p.set.is_empty() || p.set == set)).map(|(_, p)| p)
    }
    fn applies_to(&self, set: &str) -> bool {
        self.reference.as_ref().is_none_or(|(_, sets)| sets.iter().any(|s| s == set))
    }

    /// The source's part for one data set: a result's points of that set, a reference table that
    /// applies to it whole (`None` where nothing is left).
    pub fn restricted_to(&self, set: &str) -> Option<Source> {
        match &self.reference {
            Some((_, sets)) => sets.iter().any(|s| s == set).then(|| self.clone()),
            None => {
                let points: Vec<(String, Point)> = self.points.iter().filter(|(_, p)| p.set == set).cloned().collect();
                (!points.is_empty()).then(|| Source { points, ..self.clone() })
            }
        }
    }
}

/// How a reference table's column maps to a helisim quantity (one row of
/// `cases/reference/tables.csv`).
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
pub struct Declaration {
    /// Table name.
    pub table: String,
    /// Series within the table (`comsol`, `rft`, `rftwall`, `experiment`).
    pub series: String,
    /// Legend label.
    pub label: String,
    /// Model (`comsol`, `experiment`, `thesis-rft`, `thesis-rft-wall`).
    pub model: String,
    /// Sets it applies to, separated by spaces.
    pub applies_to: String,
    /// The helisim quantity.
    pub quantity: String,
    /// The column of its value.
    pub column: String,
    /// Column of the lower end of its error bar (COMSOL's minimum over a period).
    pub low: String,
    /// Column of the upper end.
    pub high: String,
    /// Column of a standard deviation (error bar of plus or minus one).
    pub std: String,
    /// `1` if the table counts the quantity as helisim does, `-1` if with the opposite sign.
    pub sign: f64,
    /// The table's convention, in words.
    pub convention: String,
}

/// The embedded declarations.
pub fn declarations() -> Vec<Declaration> {
    let text = include_str!("../cases/reference/tables.csv");
    csv::Reader::from_reader(text.as_bytes())
        .deserialize()
        .collect::<Result<Vec<Declaration>, _>>()
        .expect("cases/reference/tables.csv is valid")
}

fn model_of(name: &str) -> Model {
    match name {
        "comsol" => Model::Comsol,
        "thesis-rft" => Model::ThesisRft,
        "thesis-rft-wall" => Model::ThesisRftWall,
        _ => Model::Experiment,
    }
}

/// The sources of a reference table, from its declarations; an error if the table is not
/// declared (its conventions would be unknown).
pub fn sources_from_table(t: &Table) -> Result<Vec<Source>, TableError> {
    let decls: Vec<Declaration> = declarations().into_iter().filter(|d| d.table == t.name).collect();
    if decls.is_empty() {
        let known: Vec<String> = {
            let mut v: Vec<String> = declarations().into_iter().map(|d| d.table).collect();
            v.dedup();
            v
        };
        return Err(TableError::Undeclared { table: t.name.clone(), known: known.join(", ") });
    }
    let mut out: Vec<Source> = Vec::new();
    for d in &decls {
        let idx = match out.iter().position(|s| s.label == d.label) {
            Some(i) => i,
            None => {
                out.push(Source {
                    label: d.label.clone(),
                    model: model_of(&d.model),
                    reference: Some((t.name.clone(), d.applies_to.split_whitespace().map(str::to_string).collect())),
                    preset: String::new(),
                    tail_model: String::new(),
                    points: Vec::new(),
                    notes: Vec::new(),
                });
                out.len() - 1
            }
        };
        let q = Quantity::of_key(&d.quantity)
            .ok_or_else(|| TableError::MissingColumn { table: "tables.csv".into(), column: d.quantity.clone() })?;
        if d.sign < 0.0 {
            out[idx].notes.push(format!(
                "{} {}: {}; shown here with the opposite sign, in helisim's convention",
                d.label,
                q.key(),
                d.convention
            ));
        }
        for key in t.keys() {
            if t.flag(key).is_some_and(|f| f.contains("duplicate") || f.contains("copy")) {
                continue;
            }
            let (b, l, f) = if t.has("B") {
                (
                    t.number(key, "B")?.unwrap_or(0.0) * 10.0,
                    t.number(key, "lambda")?.unwrap_or(0.0) * 10.0,
                    t.number(key, "f")?,
                )
            } else {
                (
                    t.number(key, "amplitude_mm")?.unwrap_or(0.0),
                    t.number(key, "wavelength_mm")?.unwrap_or(0.0),
                    t.number(key, "f_hz")?,
                )
            };
            let Some(v) = t.number(key, &d.column)? else { continue };
            let num = |c: &str| if c.is_empty() { Ok(None) } else { t.number(key, c) };
            let err = match (num(&d.low)?, num(&d.high)?, num(&d.std)?) {
                (Some(lo), Some(hi), _) => Some((lo, hi)),
                (_, _, Some(sd)) => Some((v - sd, v + sd)),
                _ => None,
            };
            // In helisim's convention: a change of sign swaps the ends of the bar.
            let s = d.sign;
            let err = err.map(|(lo, hi)| if s < 0.0 { (s * hi, s * lo) } else { (lo, hi) });
            let src = &mut out[idx];
            let p = match src.points.iter().position(|(c, _)| c == key) {
                Some(i) => &mut src.points[i].1,
                None => {
                    src.points.push((key.to_string(), Point::new("", b, l, f.unwrap_or(f64::NAN))));
                    &mut src.points.last_mut().expect("just pushed").1
                }
            };
            p.put(q, s * v, err);
        }
    }
    for s in &mut out {
        for (_, p) in &mut s.points {
            p.derive();
        }
        s.notes.dedup();
    }
    Ok(out)
}

/// A readable name of a model label with its preset.
pub fn series_label(model: &str, preset: Option<&str>) -> (String, Model) {
    let p = preset.map(|p| format!(", {p}")).unwrap_or_default();
    match model {
        "fem-mobility-rigid-helix" => (format!("helisim (rigid helix{p})"), Model::Helisim),
        "fem-mobility-travelling-wave" => (format!("helisim (travelling wave{p})"), Model::HelisimWave),
        m if m.starts_with("fem-ale") => {
            let wave = m.contains("travelling-wave") || m.contains("wave");
            (
                format!("helisim ALE ({}{p})", m.trim_start_matches("fem-ale-")),
                if wave { Model::HelisimWave } else { Model::Helisim },
            )
        }
        m if m.starts_with("rft-") => {
            let parts: Vec<&str> = m.trim_start_matches("rft-").split('-').collect();
            let name = |s: &str| match s {
                "lighthill" => "Lighthill".to_string(),
                "lauga" => "Lauga".to_string(),
                other => other.to_string(),
            };
            (
                format!("helisim RFT ({})", parts.iter().map(|s| name(s)).collect::<Vec<_>>().join(", ")),
                Model::HelisimRft,
            )
        }
        m => (format!("{m}{p}"), Model::Helisim),
    }
}

/// Sources from result files: one per model and preset; where two files hold the same model and
/// preset, each keeps its series, labelled with its file name.
pub fn sources_from_result_files(inputs: &[(PathBuf, Vec<Summary>)]) -> Vec<Source> {
    let mut keyed: Vec<((String, String, usize), Source)> = Vec::new();
    let mut files_of: BTreeMap<(String, String), Vec<usize>> = BTreeMap::new();
    for (k, (_, recs)) in inputs.iter().enumerate() {
        for r in recs {
            let key = (r.model.clone(), r.preset.clone().unwrap_or_default());
            let v = files_of.entry(key).or_default();
            if !v.contains(&k) {
                v.push(k);
            }
        }
    }
    for (k, (path, recs)) in inputs.iter().enumerate() {
        for r in recs {
            let pair = (r.model.clone(), r.preset.clone().unwrap_or_default());
            let shared = files_of[&pair].len() > 1;
            let key = (pair.0.clone(), pair.1.clone(), if shared { k } else { 0 });
            let idx = match keyed.iter().position(|(kk, _)| *kk == key) {
                Some(i) => i,
                None => {
                    let (mut label, model) = series_label(&r.model, r.preset.as_deref());
                    if shared {
                        label = format!(
                            "{label} [{}]",
                            path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default()
                        );
                    }
                    keyed.push((
                        key,
                        Source {
                            label,
                            model,
                            reference: None,
                            preset: pair.1.clone(),
                            tail_model: tail_model_of(&r.model),
                            points: Vec::new(),
                            notes: Vec::new(),
                        },
                    ));
                    keyed.len() - 1
                }
            };
            let mut p = Point::new(&r.set, r.amplitude_mm, r.wavelength_mm, r.f_hz);
            p.put(Quantity::UStar, r.u_star, None);
            p.put(Quantity::OmegaStar, r.omega_star, None);
            if let Some(q) = r.q_star {
                p.put(Quantity::QStar, q, None);
            }
            p.put(Quantity::U, r.u_m_s, None);
            p.put(Quantity::Omega, r.omega_hz, None);
            p.put(Quantity::UOverV, r.u_over_v, None);
            keyed[idx].1.points.push((r.case.clone(), p));
        }
    }
    // One colour per series: where there are several helisim series, each its own shade.
    let mut out: Vec<Source> = keyed.into_iter().map(|(_, s)| s).collect();
    if out.len() > 1 {
        for (k, s) in out.iter_mut().enumerate() {
            s.model = Model::HelisimSeries(k as u8);
        }
    }
    out
}

fn tail_model_of(model: &str) -> String {
    if model.contains("travelling-wave") {
        "travelling-wave".into()
    } else if model.starts_with("fem-") {
        "rigid-helix".into()
    } else {
        String::new()
    }
}

/// A plot of a report.
#[derive(Debug, Clone, PartialEq)]
pub struct Plot {
    /// File stem (`U_star_by_robot`).
    pub name: String,
    /// The chart.
    pub chart: Chart,
}

/// A rendered comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// Markdown tables.
    pub markdown: String,
    /// Long-form CSV, one row per result, quantity and reference ([`ComparisonRow`]).
    pub csv: Vec<u8>,
    /// The rows of the CSV.
    pub rows: Vec<ComparisonRow>,
    /// Plots.
    pub plots: Vec<Plot>,
}

/// One row of `comparison.csv`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ComparisonRow {
    /// Data set of the result.
    pub set: String,
    /// Robot.
    pub case: String,
    /// Quantity ([`Quantity::key`]).
    pub quantity: String,
    /// The result's value.
    pub helisim: f64,
    /// The reference table's name.
    pub reference: String,
    /// The reference series (`COMSOL`, `thesis RFT (Lauga)`, `experiment`).
    pub reference_series: String,
    /// The reference value, in helisim's sign convention.
    pub reference_value: f64,
    /// `100 (helisim - reference) / reference` (negative: smaller in magnitude, the signs alike).
    pub rel_diff_pct: f64,
    /// Mesh preset of the result.
    pub preset: String,
    /// Tail model of the result.
    pub tail_model: String,
    /// The result series.
    pub model: String,
}

fn fmt(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if v.abs() >= 1e-2 && v.abs() < 1e4 {
        format!("{v:.4}")
    } else {
        format!("{v:.4e}")
    }
}

/// The sign conventions, stated once at the top of a report.
pub const CONVENTIONS: &str = "Signs (helisim's, for every column): U > 0 swimming nose first; Omega > 0 for the body \
turning against the tail; Q > 0 for net flow through the channel towards the nose (lab frame; a swimmer pumping fluid \
backwards has Q < 0). Non-dimensional: U* = U/(f D), Omega* in rad per tail period, Q* = Q/(f D^3), D = 1 cm. \
Differences are (helisim - reference) / reference, both in these conventions: with the signs alike, a negative \
difference is a smaller magnitude.";

/// The amplitude groups of the points of `sources`, in mm, sorted.
fn amplitude_groups(sources: &[Source]) -> Vec<i64> {
    let mut g: Vec<i64> =
        sources.iter().flat_map(|s| s.points.iter().map(|(_, p)| (p.amplitude_mm * 1000.0).round() as i64)).collect();
    g.sort_unstable();
    g.dedup();
    g
}

/// Build the tables and plots for `sources` (results and references mixed; every result is
/// compared with every reference that applies to its set).
pub fn report(title: &str, sources: &[Source]) -> Report {
    let results: Vec<&Source> = sources.iter().filter(|s| s.reference.is_none()).collect();
    let refs: Vec<&Source> = sources.iter().filter(|s| s.reference.is_some()).collect();
    // Rows: (set, case) of the results in order, then reference robots not in any result.
    let mut rows_cases: Vec<(String, String)> = Vec::new();
    for s in &results {
        for (c, p) in &s.points {
            let key = (p.set.clone(), c.clone());
            if !rows_cases.contains(&key) {
                rows_cases.push(key);
            }
        }
    }
    if results.is_empty() {
        for s in &refs {
            for (c, _) in &s.points {
                let set = s.reference.as_ref().and_then(|r| r.1.first().cloned()).unwrap_or_default();
                if !rows_cases.iter().any(|(_, cc)| cc == c) {
                    rows_cases.push((set, c.clone()));
                }
            }
        }
    }
    let mut md = format!("# {title}\n\n{CONVENTIONS}\n\n");
    let notes: Vec<&String> = refs.iter().flat_map(|s| s.notes.iter()).collect();
    if !notes.is_empty() {
        md.push_str("Conversions of the reference tables:\n\n");
        let mut seen = Vec::new();
        for n in notes {
            if !seen.contains(&n) {
                let _ = writeln!(md, "- {n}");
                seen.push(n);
            }
        }
        md.push('\n');
    }
    let mut csv_rows = Vec::new();
    let mut plots = Vec::new();
    let groups = amplitude_groups(sources);
    let marker_of = |p: &Point| {
        Marker::nth(groups.iter().position(|&g| g == (p.amplitude_mm * 1000.0).round() as i64).unwrap_or(0))
    };
    for q in Quantity::ALL {
        let has = |s: &&Source| s.points.iter().any(|(_, p)| p.values.contains_key(&q));
        let present: Vec<&Source> = sources.iter().filter(has).collect();
        if present.is_empty() {
            continue;
        }
        let rs: Vec<&&Source> = results.iter().filter(|s| has(s)).collect();
        let fs: Vec<&&Source> = refs.iter().filter(|s| has(s)).collect();
        let value = |s: &Source, set: &str, c: &str| {
            if !s.applies_to(set) {
                return None;
            }
            s.point(c, set).and_then(|p| p.values.get(&q)).map(|x| x.0)
        };
        let _ = writeln!(md, "## {}\n", q.label());
        let mut head = String::from("| set | case |");
        let mut rule = String::from("|---|---|");
        for s in &present {
            head.push_str(&format!(" {} |", s.label));
            rule.push_str("---:|");
        }
        let _ = writeln!(md, "{head}\n{rule}");
        for (set, c) in &rows_cases {
            let mut row = format!("| {set} | {c} |");
            for s in &present {
                match value(s, set, c) {
                    Some(v) => row.push_str(&format!(" {} |", fmt(v))),
                    None => row.push_str(" |"),
                }
            }
            let _ = writeln!(md, "{row}");
        }
        md.push('\n');
        for f in &fs {
            if rs.is_empty() {
                break;
            }
            let (table, _) = f.reference.clone().expect("a reference");
            let mut body = String::new();
            for (set, c) in &rows_cases {
                let mut row = format!("| {set} | {c} |");
                let mut any = false;
                for r in &rs {
                    match (value(r, set, c), value(f, set, c)) {
                        (Some(a), Some(b)) if b != 0.0 => {
                            let d = 100.0 * (a - b) / b;
                            any = true;
                            row.push_str(&format!(" {d:+.2} % |"));
                            csv_rows.push(ComparisonRow {
                                set: set.clone(),
                                case: c.clone(),
                                quantity: q.key().into(),
                                helisim: a,
                                reference: table.clone(),
                                reference_series: f.label.clone(),
                                reference_value: b,
                                rel_diff_pct: d,
                                preset: r.preset.clone(),
                                tail_model: r.tail_model.clone(),
                                model: r.label.clone(),
                            });
                        }
                        _ => row.push_str(" |"),
                    }
                }
                if any {
                    let _ = writeln!(body, "{row}");
                }
            }
            if body.is_empty() {
                continue;
            }
            let _ = writeln!(md, "Relative difference from {} (`{table}`):\n", f.label);
            let mut head = String::from("| set | case |");
            let mut rule = String::from("|---|---|");
            for r in &rs {
                head.push_str(&format!(" {} |", r.label));
                rule.push_str("---:|");
            }
            let _ = writeln!(md, "{head}\n{rule}\n{body}");
        }

        let cases: Vec<String> = rows_cases.iter().map(|(_, c)| c.clone()).collect();
        let mut series = Vec::new();
        for s in &present {
            let pts: Vec<(f64, f64, ErrorBar, Marker)> = rows_cases
                .iter()
                .enumerate()
                .filter_map(|(i, (set, c))| {
                    if !s.applies_to(set) {
                        return None;
                    }
                    let p = s.point(c, set)?;
                    p.values.get(&q).map(|(v, e)| (i as f64, *v, *e, marker_of(p)))
                })
                .collect();
            series.extend(split_by_marker(&s.label, s.model, pts, false));
        }
        plots.push(Plot {
            name: format!("{}_by_robot", q.key()),
            chart: Chart {
                title: format!("{title}: {}", q.label()),
                x_label: "robot".into(),
                y_label: q.label().into(),
                x_axis: XAxis::Categories(cases),
                y_log: false,
                series,
                marker_legend: marker_legend(&groups),
            },
        });
    }

    // U/V against the tail's geometry (thesis Figures 5.8, 5.9, 5.16, 5.17).
    let with_uv: Vec<&Source> =
        sources.iter().filter(|s| s.points.iter().any(|(_, p)| p.values.contains_key(&Quantity::UOverV))).collect();
    if !with_uv.is_empty() {
        let mut series = Vec::new();
        for s in &with_uv {
            let pts = s
                .points
                .iter()
                .filter_map(|(_, p)| {
                    p.values
                        .get(&Quantity::UOverV)
                        .map(|(v, e)| (p.amplitude_mm / p.wavelength_mm, *v, *e, marker_of(p)))
                })
                .collect();
            series.extend(split_by_marker(&s.label, s.model, pts, false));
        }
        plots.push(Plot {
            name: "U_over_V_vs_B_over_lambda".into(),
            chart: Chart {
                title: format!("{title}: U/V against B/lambda"),
                x_label: "B / lambda".into(),
                y_label: "U / V".into(),
                x_axis: XAxis::Log,
                y_log: true,
                series,
                marker_legend: marker_legend(&groups),
            },
        });
        for (name, xlabel, by_amplitude) in [
            ("U_over_V_vs_wavelength", "wavelength lambda [mm]", true),
            ("U_over_V_vs_amplitude", "amplitude B [mm]", false),
        ] {
            let wavelengths: Vec<i64> = {
                let mut g: Vec<i64> = with_uv
                    .iter()
                    .flat_map(|s| s.points.iter().map(|(_, p)| (p.wavelength_mm * 1000.0).round() as i64))
                    .collect();
                g.sort_unstable();
                g.dedup();
                g
            };
            let mut series = Vec::new();
            for s in &with_uv {
                let mut grouped: BTreeMap<i64, Vec<(f64, f64, ErrorBar)>> = BTreeMap::new();
                for (_, p) in &s.points {
                    if let Some((v, e)) = p.values.get(&Quantity::UOverV) {
                        let (key, x) = if by_amplitude {
                            ((p.amplitude_mm * 1000.0).round() as i64, p.wavelength_mm)
                        } else {
                            ((p.wavelength_mm * 1000.0).round() as i64, p.amplitude_mm)
                        };
                        grouped.entry(key).or_default().push((x, *v, *e));
                    }
                }
                for (k, (key, mut pts)) in grouped.into_iter().enumerate() {
                    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                    let marker = if by_amplitude {
                        Marker::nth(groups.iter().position(|&g| g == key).unwrap_or(k))
                    } else {
                        Marker::nth(wavelengths.iter().position(|&g| g == key).unwrap_or(k))
                    };
                    series.push(Series {
                        label: s.label.clone(),
                        model: s.model,
                        marker,
                        points: pts,
                        line: true,
                        in_legend: k == 0,
                    });
                }
            }
            let legend = if by_amplitude {
                marker_legend(&groups)
            } else {
                wavelengths
                    .iter()
                    .enumerate()
                    .map(|(k, w)| (Marker::nth(k), format!("lambda = {} mm", *w as f64 / 1000.0)))
                    .collect()
            };
            plots.push(Plot {
                name: name.into(),
                chart: Chart {
                    title: format!("{title}: U/V against {}", if by_amplitude { "wavelength" } else { "amplitude" }),
                    x_label: xlabel.into(),
                    y_label: "U / V".into(),
                    x_axis: XAxis::Linear,
                    y_log: false,
                    series,
                    marker_legend: legend,
                },
            });
        }
    }
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in &csv_rows {
        w.serialize(r).expect("a comparison row serialises");
    }
    if csv_rows.is_empty() {
        w.write_record([
            "set",
            "case",
            "quantity",
            "helisim",
            "reference",
            "reference_series",
            "reference_value",
            "rel_diff_pct",
            "preset",
            "tail_model",
            "model",
        ])
        .expect("writing to memory");
    }
    let csv = w.into_inner().expect("writing to memory");
    Report { markdown: md, csv, rows: csv_rows, plots }
}

/// One series per marker of `pts`, only the first in the legend (the colour names the model,
/// the marker legend the amplitude groups).
fn split_by_marker(label: &str, model: Model, pts: Vec<(f64, f64, ErrorBar, Marker)>, line: bool) -> Vec<Series> {
    let mut out: Vec<Series> = Vec::new();
    for (x, y, e, m) in pts {
        match out.iter_mut().find(|s| s.marker == m) {
            Some(s) => s.points.push((x, y, e)),
            None => out.push(Series {
                label: label.to_string(),
                model,
                marker: m,
                points: vec![(x, y, e)],
                line,
                in_legend: false,
            }),
        }
    }
    if let Some(first) = out.first_mut() {
        first.in_legend = true;
    }
    out
}

fn marker_legend(groups: &[i64]) -> Vec<(Marker, String)> {
    groups.iter().enumerate().map(|(k, g)| (Marker::nth(k), format!("B = {} mm", *g as f64 / 1000.0))).collect()
}
