//! Side-by-side comparison of results with the thesis' tables: markdown and CSV tables with
//! relative differences, and SVG plots like the thesis' Figures 5.1-5.9 and 5.16-5.17.
//!
//! Every source (a model's result records, or a reference table) becomes a [`Source`]: a list of
//! robots with their tail geometry and whichever of the quantities it has. Reference tables are
//! recognised by their columns:
//! - experiments (`U_m_s`, `U_std_m_s`, `Omega_hz`, ...): one source, with one-sigma error bars;
//! - the thesis' RFT (`U_rft_m_s`, `U_rftwall_m_s`, ...): two sources, `thesis RFT` and
//!   `thesis RFTwall`;
//! - COMSOL (`U_avg`, `W_avg`, `Q_avg` or `X1_avg`): one source with min/max bars; its
//!   non-dimensional values are converted with the row's frequency and `D = 1 cm`. The
//!   off-center table's `X1`, `X2` have lost their labels in the source and are not compared.

use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::fmt::Write;

use crate::plot::{Chart, ErrorBar, Series, XAxis};
use crate::record::{wave_speed, ResultRecord};
use crate::reference::{Table, TableError};

/// Length unit of the thesis' non-dimensionalisation, m.
const D: f64 = 0.01;

/// One robot of one source.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Point {
    /// Tail amplitude, mm.
    pub amplitude_mm: f64,
    /// Tail wavelength, mm.
    pub wavelength_mm: f64,
    /// Tail frequency, Hz.
    pub f_hz: f64,
    /// Values by quantity.
    pub values: BTreeMap<Quantity, (f64, ErrorBar)>,
}

/// The compared quantities.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Quantity {
    /// Forward speed, m/s.
    U,
    /// Body rotation, Hz.
    Omega,
    /// U / V.
    UOverV,
    /// U / (f D).
    UStar,
    /// Body angular velocity per non-dimensional time.
    OmegaStar,
    /// Flow rate / (f D^3).
    QStar,
}

impl Quantity {
    /// All quantities, in table order.
    pub const ALL: [Quantity; 6] =
        [Quantity::U, Quantity::Omega, Quantity::UOverV, Quantity::UStar, Quantity::OmegaStar, Quantity::QStar];

    /// Column name.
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

    /// Axis label.
    pub fn label(self) -> &'static str {
        match self {
            Quantity::U => "forward speed U [m/s]",
            Quantity::Omega => "body rotation Omega [Hz]",
            Quantity::UOverV => "U / V",
            Quantity::UStar => "U* = U / (f D)",
            Quantity::OmegaStar => "Omega* [rad per 1/f]",
            Quantity::QStar => "Q* = Q / (f D^3)",
        }
    }
}

/// A named list of robots (a model's results or a reference table).
#[derive(Debug, Clone, PartialEq)]
pub struct Source {
    /// Legend label.
    pub label: String,
    /// Reference data (compared against) or results (compared).
    pub reference: bool,
    /// Robots in order.
    pub points: Vec<(String, Point)>,
}

impl Point {
    fn new(b: f64, l: f64, f: f64) -> Self {
        Self { amplitude_mm: b, wavelength_mm: l, f_hz: f, values: BTreeMap::new() }
    }
    fn set(&mut self, q: Quantity, v: f64, e: ErrorBar) {
        if v.is_finite() {
            self.values.insert(q, (v, e));
        }
    }
    /// Fill the quantities derivable from U and Omega in SI.
    fn derive_from_si(&mut self) {
        let (f, b, l) = (self.f_hz, self.amplitude_mm * 1e-3, self.wavelength_mm * 1e-3);
        if let Some(&(u, e)) = self.values.get(&Quantity::U) {
            let scale = |s: f64| e.map(|(lo, hi)| (lo * s, hi * s));
            let v = wave_speed(f, b, l);
            self.set(Quantity::UOverV, u / v, scale(1.0 / v));
            self.set(Quantity::UStar, u / (f * D), scale(1.0 / (f * D)));
        }
        if let Some(&(w, e)) = self.values.get(&Quantity::Omega) {
            let s = 2.0 * PI / f;
            self.set(Quantity::OmegaStar, w * s, e.map(|(lo, hi)| (lo * s, hi * s)));
        }
    }
    /// Fill SI quantities from the non-dimensional ones.
    fn derive_from_star(&mut self) {
        let (f, b, l) = (self.f_hz, self.amplitude_mm * 1e-3, self.wavelength_mm * 1e-3);
        if let Some(&(u, e)) = self.values.get(&Quantity::UStar) {
            let s = f * D;
            self.set(Quantity::U, u * s, e.map(|(lo, hi)| (lo * s, hi * s)));
            let v = wave_speed(f, b, l);
            self.set(Quantity::UOverV, u * s / v, e.map(|(lo, hi)| (lo * s / v, hi * s / v)));
        }
        if let Some(&(w, e)) = self.values.get(&Quantity::OmegaStar) {
            let s = f / (2.0 * PI);
            self.set(Quantity::Omega, w * s, e.map(|(lo, hi)| (lo * s, hi * s)));
        }
    }
}

/// Sources from result records, one per model label.
pub fn sources_from_records(records: &[ResultRecord]) -> Vec<Source> {
    let mut out: Vec<Source> = Vec::new();
    for r in records {
        let mut p = Point::new(r.amplitude_mm, r.wavelength_mm, r.f_hz);
        p.set(Quantity::U, r.u_m_s, None);
        p.set(Quantity::Omega, r.omega_hz, None);
        p.set(Quantity::UOverV, r.u_over_v, None);
        p.set(Quantity::UStar, r.u_star, None);
        p.set(Quantity::OmegaStar, r.omega_star, None);
        if let Some(q) = r.q_star {
            p.set(Quantity::QStar, q, None);
        }
        match out.iter_mut().find(|s| s.label == r.model) {
            Some(s) => s.points.push((r.case.clone(), p)),
            None => out.push(Source { label: r.model.clone(), reference: false, points: vec![(r.case.clone(), p)] }),
        }
    }
    out
}

/// Sources from a reference table (see the module docs for the recognised layouts).
pub fn sources_from_table(t: &Table) -> Result<Vec<Source>, TableError> {
    let get = |k: &str, c: &str| t.number(k, c);
    let mut out = Vec::new();
    if t.has("Omega_std_hz") {
        let mut s = Source { label: format!("experiment ({})", t.name), reference: true, points: vec![] };
        for k in t.keys() {
            let f = get(k, "f_hz")?.unwrap_or(f64::NAN);
            let mut p = Point::new(get(k, "amplitude_mm")?.unwrap_or(0.0), get(k, "wavelength_mm")?.unwrap_or(0.0), f);
            if let (Some(u), Some(sd)) = (get(k, "U_m_s")?, get(k, "U_std_m_s")?) {
                p.set(Quantity::U, u, Some((u - sd, u + sd)));
            }
            if let (Some(w), Some(sd)) = (get(k, "Omega_hz")?, get(k, "Omega_std_hz")?) {
                p.set(Quantity::Omega, w, Some((w - sd, w + sd)));
            }
            p.derive_from_si();
            s.points.push((k.to_string(), p));
        }
        out.push(s);
    } else if t.has("U_rft_m_s") {
        for (label, uc, wc) in
            [("thesis RFT", "U_rft_m_s", "Omega_rft_hz"), ("thesis RFTwall", "U_rftwall_m_s", "Omega_rftwall_hz")]
        {
            let mut s = Source { label: label.to_string(), reference: true, points: vec![] };
            for k in t.keys() {
                let f = get(k, "f_hz")?.unwrap_or(f64::NAN);
                let mut p =
                    Point::new(get(k, "amplitude_mm")?.unwrap_or(0.0), get(k, "wavelength_mm")?.unwrap_or(0.0), f);
                if let Some(u) = get(k, uc)? {
                    p.set(Quantity::U, u, None);
                }
                if let Some(w) = get(k, wc)? {
                    p.set(Quantity::Omega, w, None);
                }
                p.derive_from_si();
                s.points.push((k.to_string(), p));
            }
            out.push(s);
        }
    } else if t.has("U_avg") {
        let mut s = Source { label: format!("COMSOL ({})", t.name), reference: true, points: vec![] };
        for k in t.keys() {
            if t.flag(k).is_some_and(|f| f.contains("duplicate")) {
                continue;
            }
            let f = get(k, "f")?.unwrap_or(f64::NAN);
            let mut p = Point::new(get(k, "B")?.unwrap_or(0.0) * 10.0, get(k, "lambda")?.unwrap_or(0.0) * 10.0, f);
            let minmax = |c: &str| -> Result<Option<(f64, ErrorBar)>, TableError> {
                let avg = get(k, &format!("{c}_avg"))?;
                let lo = get(k, &format!("{c}_min"))?;
                let hi = get(k, &format!("{c}_max"))?;
                Ok(avg.map(|a| (a, lo.zip(hi))))
            };
            if let Some((v, e)) = minmax("U")? {
                p.set(Quantity::UStar, v, e);
            }
            if t.has("W_avg") {
                if let Some((v, e)) = minmax("W")? {
                    p.set(Quantity::OmegaStar, v, e);
                }
            }
            if t.has("Q_avg") {
                if let Some((v, e)) = minmax("Q")? {
                    p.set(Quantity::QStar, v, e);
                }
            }
            p.derive_from_star();
            s.points.push((k.to_string(), p));
        }
        out.push(s);
    }
    Ok(out)
}

/// A rendered comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// Markdown tables.
    pub markdown: String,
    /// Long-format CSV: case, quantity, source, value, reference, reference value, relative difference.
    pub csv: String,
    /// SVG plots: (file name, content).
    pub plots: Vec<(String, String)>,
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

fn lookup<'a>(s: &'a Source, case: &str) -> Option<&'a Point> {
    s.points.iter().find(|(c, _)| c == case).map(|(_, p)| p)
}

/// Build the tables and plots for `sources` (results and references mixed; every result is
/// compared with every reference).
pub fn report(title: &str, sources: &[Source]) -> Report {
    let mut cases: Vec<String> = Vec::new();
    for s in sources.iter().filter(|s| s.reference).chain(sources.iter().filter(|s| !s.reference)) {
        for (c, _) in &s.points {
            if !cases.contains(c) {
                cases.push(c.clone());
            }
        }
    }
    let results: Vec<&Source> = sources.iter().filter(|s| !s.reference).collect();
    let refs: Vec<&Source> = sources.iter().filter(|s| s.reference).collect();
    let mut md = format!("# {title}\n\n");
    let mut csv = String::from("case,quantity,source,value,reference,reference_value,rel_diff\n");
    let mut plots = Vec::new();
    for q in Quantity::ALL {
        let has = |s: &&Source| s.points.iter().any(|(_, p)| p.values.contains_key(&q));
        let present: Vec<&Source> = sources.iter().filter(has).collect();
        if present.is_empty() {
            continue;
        }
        let rs: Vec<&&Source> = results.iter().filter(|s| has(s)).collect();
        let fs: Vec<&&Source> = refs.iter().filter(|s| has(s)).collect();
        let _ = writeln!(md, "## {}\n", q.label());
        let value = |s: &Source, c: &str| lookup(s, c).and_then(|p| p.values.get(&q)).map(|x| x.0);
        // Values of every source side by side ...
        let mut head = String::from("| case |");
        let mut rule = String::from("|---|");
        for s in &present {
            head.push_str(&format!(" {} |", s.label));
            rule.push_str("---:|");
        }
        let _ = writeln!(md, "{head}\n{rule}");
        for c in &cases {
            let mut row = format!("| {c} |");
            for s in &present {
                match value(s, c) {
                    Some(v) => row.push_str(&format!(" {} |", fmt(v))),
                    None => row.push_str(" |"),
                }
            }
            let _ = writeln!(md, "{row}");
        }
        md.push('\n');
        // ... then, per reference, the relative difference of every result from it.
        for f in &fs {
            if rs.is_empty() {
                break;
            }
            let _ = writeln!(md, "Relative difference from {}:\n", f.label);
            let mut head = String::from("| case |");
            let mut rule = String::from("|---|");
            for r in &rs {
                head.push_str(&format!(" {} |", r.label));
                rule.push_str("---:|");
            }
            let _ = writeln!(md, "{head}\n{rule}");
            for c in &cases {
                let mut row = format!("| {c} |");
                for r in &rs {
                    match (value(r, c), value(f, c)) {
                        (Some(a), Some(b)) if b != 0.0 => {
                            let d = (a - b) / b;
                            row.push_str(&format!(" {:+.2} % |", 100.0 * d));
                            let _ = writeln!(csv, "{c},{},{},{a:e},{},{b:e},{d:e}", q.key(), r.label, f.label);
                        }
                        _ => row.push_str(" |"),
                    }
                }
                let _ = writeln!(md, "{row}");
            }
            md.push('\n');
        }

        let series = present
            .iter()
            .map(|s| Series {
                label: s.label.clone(),
                points: cases
                    .iter()
                    .enumerate()
                    .filter_map(|(i, c)| lookup(s, c).and_then(|p| p.values.get(&q)).map(|(v, e)| (i as f64, *v, *e)))
                    .collect(),
                line: false,
            })
            .collect();
        let chart = Chart {
            title: format!("{title}: {}", q.label()),
            x_label: "robot".into(),
            y_label: q.label().into(),
            x_axis: XAxis::Categories(cases.clone()),
            y_log: false,
            series,
        };
        plots.push((format!("{}_by_robot.svg", q.key()), chart.to_svg()));
    }

    // U/V against the tail's geometry (thesis Figures 5.7-5.9, 5.15-5.17).
    let with_uv: Vec<&Source> =
        sources.iter().filter(|s| s.points.iter().any(|(_, p)| p.values.contains_key(&Quantity::UOverV))).collect();
    if !with_uv.is_empty() {
        let loglog = Chart {
            title: format!("{title}: log(U/V) against log(B/lambda)"),
            x_label: "B / lambda".into(),
            y_label: "U / V".into(),
            x_axis: XAxis::Log,
            y_log: true,
            series: with_uv
                .iter()
                .map(|s| Series {
                    label: s.label.clone(),
                    points: s
                        .points
                        .iter()
                        .filter_map(|(_, p)| {
                            p.values.get(&Quantity::UOverV).map(|(v, e)| (p.amplitude_mm / p.wavelength_mm, *v, *e))
                        })
                        .collect(),
                    line: false,
                })
                .collect(),
        };
        plots.push(("U_over_V_vs_B_over_lambda.svg".into(), loglog.to_svg()));
        for (file, xlabel, by_amplitude) in [
            ("U_over_V_vs_wavelength.svg", "wavelength lambda [mm]", true),
            ("U_over_V_vs_amplitude.svg", "amplitude B [mm]", false),
        ] {
            let mut series = Vec::new();
            for s in &with_uv {
                let mut groups: BTreeMap<i64, Vec<(f64, f64, ErrorBar)>> = BTreeMap::new();
                for (_, p) in &s.points {
                    if let Some((v, e)) = p.values.get(&Quantity::UOverV) {
                        let (key, x) = if by_amplitude {
                            (p.amplitude_mm, p.wavelength_mm)
                        } else {
                            (p.wavelength_mm, p.amplitude_mm)
                        };
                        groups.entry((key * 1000.0).round() as i64).or_default().push((x, *v, *e));
                    }
                }
                for (key, mut pts) in groups {
                    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                    let g = if by_amplitude {
                        format!("B = {} mm", key as f64 / 1000.0)
                    } else {
                        format!("lambda = {} mm", key as f64 / 1000.0)
                    };
                    series.push(Series { label: format!("{}, {g}", s.label), points: pts, line: true });
                }
            }
            let chart = Chart {
                title: format!("{title}: U/V against {}", if by_amplitude { "wavelength" } else { "amplitude" }),
                x_label: xlabel.into(),
                y_label: "U / V".into(),
                x_axis: XAxis::Linear,
                y_log: false,
                series,
            };
            plots.push((file.into(), chart.to_svg()));
        }
    }
    Report { markdown: md, csv, plots }
}
