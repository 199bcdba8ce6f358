//! `helisim rft`: the resistive-force-theory model of each case, with the thesis' own RFT numbers
//! and the measurements beside it, and optionally the lab-frame trajectory.

use std::path::{Path, PathBuf};

use super::{Error, Result};
use crate::case::{BodyDrag, Case, CaseSet, Coefficients, RftVariant};
use crate::record::RftRecord;
use crate::rft::RftOptions;

/// Model choices that override the case files'.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RftOverrides {
    /// Model variant.
    pub variant: Option<RftVariant>,
    /// Resistive coefficients.
    pub coefficients: Option<Coefficients>,
    /// Body drag model.
    pub body_drag: Option<BodyDrag>,
}

impl RftOverrides {
    /// The case's options with these in their place.
    pub fn options(&self, case: &Case) -> RftOptions {
        let mut o = RftOptions::from_case(case);
        o.variant = self.variant.unwrap_or(o.variant);
        o.coefficients = self.coefficients.unwrap_or(o.coefficients);
        o.body_drag = self.body_drag.unwrap_or(o.body_drag);
        o
    }
}

/// The RFT of one case.
pub fn solve(case: &Case, overrides: RftOverrides) -> Result<RftRecord> {
    let opts = overrides.options(case);
    let sol = crate::rft::solve(case, opts).map_err(|e| Error::Compute(format!("{}: {e}", case.case.name)))?;
    Ok(sol.to_record(case))
}

/// Write the lab-frame trajectory of `case` over `rft.trajectory_revolutions` as CSV into `dir`
/// (`<set>_<robot>_<model>_trajectory.csv`: time in s, position in m, orientation quaternion).
pub fn write_trajectory(case: &Case, overrides: RftOverrides, dir: &Path) -> Result<PathBuf> {
    let opts = overrides.options(case);
    let sol = crate::rft::solve(case, opts).map_err(|e| Error::Compute(format!("{}: {e}", case.case.name)))?;
    let revs = case.rft.trajectory_revolutions;
    let duration = revs / case.fluid.frequency;
    let samples = ((revs * 50.0).ceil() as usize).clamp(10, 100_000);
    let traj = crate::rft::trajectory::integrate(&sol, duration, samples);
    #[derive(serde::Serialize)]
    struct Row {
        t_s: f64,
        x_m: f64,
        y_m: f64,
        z_m: f64,
        q_w: f64,
        q_x: f64,
        q_y: f64,
        q_z: f64,
    }
    let mut w = csv::Writer::from_writer(Vec::new());
    for p in &traj {
        let q = p.orientation.quaternion();
        w.serialize(Row {
            t_s: p.t,
            x_m: p.position.x,
            y_m: p.position.y,
            z_m: p.position.z,
            q_w: q.w,
            q_x: q.i,
            q_y: q.j,
            q_z: q.k,
        })
        .map_err(|e| Error::Compute(e.to_string()))?;
    }
    let file = dir.join(format!(
        "{}_{}_{}_trajectory.csv",
        case.case.set.as_str(),
        case.case.name.replace('*', "star"),
        opts.label()
    ));
    crate::output::write_atomic(&file, &w.into_inner().map_err(|e| Error::Compute(e.to_string()))?)?;
    Ok(file)
}

/// The header of [`table_row`].
pub fn table_header() -> String {
    format!(
        "{:<8} {:<20} {:<26} {:>9} {:>12} {:>10} {:>10} {:>10} {:>9} {:>9} {:>8}   thesis RFT U, Omega (at its f) | measured U, Omega",
        "case", "set", "model", "f [Hz]", "U [m/s]", "Omega[Hz]", "U*", "Omega*", "Cn", "Ct", "U/V",
    )
}

/// One line of the table view.
pub fn table_row(case: &Case, overrides: RftOverrides, rec: &RftRecord) -> String {
    let s = &rec.summary;
    let opt = |v: Option<f64>| v.map_or("-".to_string(), |x| format!("{x:.4}"));
    format!(
        "{:<8} {:<20} {:<26} {:>9.4} {:>12.4e} {:>10.5} {:>10.5} {:>10.5} {:>9} {:>9} {:>8.4}   {}",
        s.case,
        s.set,
        s.model,
        s.f_hz,
        s.u_m_s,
        s.omega_hz,
        s.u_star,
        s.omega_star,
        opt(s.cn),
        opt(s.ct),
        s.u_over_v,
        thesis_column(case, overrides.options(case))
    )
}

/// The thesis' numbers for the table view (experiment sets only).
fn thesis_column(case: &Case, opts: RftOptions) -> String {
    let channel = match case.case.set {
        CaseSet::Channel1Experiment => 1,
        CaseSet::Channel2Experiment => 2,
        _ => return "-".into(),
    };
    let v = crate::reference::thesis_values(channel, &case.case.name, opts.coefficients == Coefficients::Lauga);
    let rft = v.rft.map_or("-".into(), |(u, w, f)| format!("{u:.4e}, {w:.4} ({f} Hz)"));
    let exp = v.experiment.map_or("-".into(), |(u, w)| format!("{u:.4e}, {w:.4}"));
    format!("{rft} | {exp}")
}
