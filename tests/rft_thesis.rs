//! The `thesis` RFT variant reproduces the thesis' tables (cases/reference/rft_channel*.csv).
//!
//! Each row is run from the checked-in case file of the experiment set, with the tail frequency
//! the thesis' RFT run used (the table's `f_hz`: for B2 3.7023 Hz against the measured 3.805, and
//! small roundings elsewhere). `cargo test --release rft_thesis -- --nocapture` prints the tables
//! quoted in docs/methods/rft.md.

use std::f64::consts::PI;

use helisim::case::{Case, Coefficients, RftVariant};
use helisim::reference::Table;
use helisim::rft::{solve, RftOptions, RftSolution};

use crate::util::{load, rel};

fn run(set: &str, robot: &str, f: f64, coefficients: Coefficients, viscosity_override: Option<f64>) -> RftSolution {
    let mut case: Case = load(set, robot);
    case.fluid.frequency = f;
    if let Some(mu) = viscosity_override {
        case.rft.lighthill.thesis_viscosity = Some(mu);
    }
    let opts = RftOptions { variant: RftVariant::Thesis, coefficients, body_drag: case.rft.body_drag };
    solve(&case, opts).unwrap()
}

fn num(t: &Table, k: &str, c: &str) -> f64 {
    t.number(k, c).unwrap().unwrap()
}

/// One robot: (name, U, U of the table, Omega, Omega of the table).
type Row = (String, f64, f64, f64, f64);

/// Run every robot of `table` and print the comparison.
fn reproduce(table: &str, set: &str, coefficients: Coefficients, u_col: &str, w_col: &str) -> Vec<Row> {
    let t = Table::builtin(table).unwrap();
    let mut rows = Vec::new();
    for k in t.keys() {
        let s = run(set, k, num(&t, k, "f_hz"), coefficients, None);
        // B3* in channel 2: the appendix prints U_rftwall = 7.772e-5; Table 5.3's model-error
        // percentage implies 7.728e-5 (flagged in the table), the value the thesis' model gave.
        let u_ref = if k == "B3*" && u_col == "U_rftwall_m_s" { 7.728e-5 } else { num(&t, k, u_col) };
        rows.push((k.to_string(), s.forward_speed(), u_ref, s.body_rate() / (2.0 * PI), num(&t, k, w_col)));
    }
    let mut out = format!(
        "\n{table}, {coefficients:?}\n| robot | U helisim [m/s] | U thesis | dU | Omega helisim [Hz] | Omega thesis | dOmega |\n|---|---:|---:|---:|---:|---:|---:|\n"
    );
    for (k, u, ut, w, wt) in &rows {
        out.push_str(&format!(
            "| {k} | {u:.5e} | {ut:.5e} | {:+.3} % | {w:.5} | {wt:.5} | {:+.3} % |\n",
            100.0 * rel(*u, *ut),
            100.0 * rel(*w, *wt)
        ));
    }
    eprintln!("{out}");
    rows
}

fn assert_within(rows: &[Row], u_tol: f64, w_tol: f64, except_omega: &[&str]) {
    for (k, u, ut, w, wt) in rows {
        let (du, dw) = (rel(*u, *ut), rel(*w, *wt));
        assert!(du.abs() < u_tol, "{k}: U {du:+.2e}");
        if !except_omega.contains(&k.as_str()) {
            assert!(dw.abs() < w_tol, "{k}: Omega {dw:+.2e}");
        }
    }
}

#[test]
fn lighthill_coefficients_match_the_channel1_table_at_the_implied_viscosity() {
    // The tabulated Cn, Ct correspond to mu = 5.7494 Pa s (the case files' thesis_viscosity).
    let t = Table::builtin("rft_channel1").unwrap();
    for k in t.keys() {
        let s = run("channel1-experiment", k, num(&t, k, "f_hz"), Coefficients::Lighthill, None);
        let (dn, dt) = (rel(s.coefficients.cn, num(&t, k, "Cn")), rel(s.coefficients.ct, num(&t, k, "Ct")));
        assert!(dn.abs() < 5e-4 && dt.abs() < 5e-4, "{k}: Cn {dn:+.2e}, Ct {dt:+.2e}");
    }
}

#[test]
fn lighthill_coefficients_at_the_stated_viscosity_are_2_6_percent_lower() {
    let t = Table::builtin("rft_channel1").unwrap();
    for k in t.keys() {
        let s = run("channel1-experiment", k, num(&t, k, "f_hz"), Coefficients::Lighthill, Some(5.6));
        let (dn, dt) = (rel(s.coefficients.cn, num(&t, k, "Cn")), rel(s.coefficients.ct, num(&t, k, "Ct")));
        assert!(dn.abs() < 0.03 && dt.abs() < 0.03, "{k}: Cn {dn:+.3}, Ct {dt:+.3}");
        assert!((dn + 0.0261).abs() < 5e-4, "{k}: {dn}");
    }
}

#[test]
fn lighthill_speed_and_rotation_match_the_channel1_table() {
    let rows = reproduce("rft_channel1", "channel1-experiment", Coefficients::Lighthill, "U_rft_m_s", "Omega_rft_hz");
    assert_within(&rows, 2e-3, 1e-2, &[]);
}

#[test]
fn lauga_speed_and_rotation_match_the_channel1_rftwall_columns() {
    let rows =
        reproduce("rft_channel1", "channel1-experiment", Coefficients::Lauga, "U_rftwall_m_s", "Omega_rftwall_hz");
    assert_within(&rows, 2e-3, 1e-2, &[]);
}

#[test]
fn lauga_speed_matches_the_channel2_rftwall_column() {
    let rows =
        reproduce("rft_channel2", "channel2-experiment", Coefficients::Lauga, "U_rftwall_m_s", "Omega_rftwall_hz");
    assert_within(&rows, 2e-3, 1e-2, &[]);
}

#[test]
fn lighthill_channel2_is_reproduced_as_far_as_the_stated_model_allows() {
    // The thesis' channel-2 Lighthill U column is not fully reproducible from its stated model
    // (up to 3.5 % off), and its C6* Omega is 13 % above what the model gives (docs/methods/rft.md).
    let rows = reproduce("rft_channel2", "channel2-experiment", Coefficients::Lighthill, "U_rft_m_s", "Omega_rft_hz");
    assert_within(&rows, 0.04, 1e-2, &["C6*"]);
    let c6 = rows.iter().find(|r| r.0 == "C6*").unwrap();
    assert!(rel(c6.3, c6.4) < -0.10, "C6* Omega now agrees ({:+.3}): update docs/methods/rft.md", rel(c6.3, c6.4));
}
