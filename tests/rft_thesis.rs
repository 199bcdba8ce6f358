//! The `thesis` RFT variant reproduces the thesis' tables (cases/reference/rft_channel*.csv).
//!
//! Each row is run from the checked-in case file of the experiment set, with the tail frequency
//! the thesis' RFT run used (the table's `f_hz`: for B2 3.7023 Hz against the measured 3.805, and
//! small roundings elsewhere).

use helisim::case::{Case, Coefficients, RftVariant};
use helisim::reference::Table;
use helisim::rft::{solve, RftOptions, RftSolution};

use crate::util::{load, rel};

fn run(
    set: &str,
    robot: &str,
    f: f64,
    coefficients: Coefficients,
    viscosity_override: Option<f64>,
) -> RftSolution {
    let mut case: Case = load(set, robot);
    case.fluid.frequency = f;
    if let Some(mu) = viscosity_override {
        case.rft.lighthill.thesis_viscosity = Some(mu);
    }
    let opts = RftOptions {
        variant: RftVariant::Thesis,
        coefficients,
        body_drag: case.rft.body_drag,
    };
    solve(&case, opts).unwrap()
}

fn num(t: &Table, k: &str, c: &str) -> f64 {
    t.number(k, c).unwrap().unwrap()
}

#[test]
fn lighthill_coefficients_match_the_channel1_table_at_the_implied_viscosity() {
    // The tabulated Cn, Ct correspond to mu = 5.7494 Pa s (the case files' thesis_viscosity).
    let t = Table::builtin("rft_channel1").unwrap();
    for k in t.keys() {
        let s = run(
            "channel1-experiment",
            k,
            num(&t, k, "f_hz"),
            Coefficients::Lighthill,
            None,
        );
        let (dn, dt) = (
            rel(s.coefficients.cn, num(&t, k, "Cn")),
            rel(s.coefficients.ct, num(&t, k, "Ct")),
        );
        assert!(
            dn.abs() < 5e-4 && dt.abs() < 5e-4,
            "{k}: Cn {dn:+.2e}, Ct {dt:+.2e}"
        );
    }
}

#[test]
fn lighthill_coefficients_at_the_stated_viscosity_are_2_6_percent_lower() {
    let t = Table::builtin("rft_channel1").unwrap();
    for k in t.keys() {
        let s = run(
            "channel1-experiment",
            k,
            num(&t, k, "f_hz"),
            Coefficients::Lighthill,
            Some(5.6),
        );
        let (dn, dt) = (
            rel(s.coefficients.cn, num(&t, k, "Cn")),
            rel(s.coefficients.ct, num(&t, k, "Ct")),
        );
        assert!(
            dn.abs() < 0.03 && dt.abs() < 0.03,
            "{k}: Cn {dn:+.3}, Ct {dt:+.3}"
        );
        assert!((dn + 0.0261).abs() < 5e-4, "{k}: {dn}");
    }
}

#[test]
fn lighthill_speed_and_rotation_match_the_channel1_table() {
    let t = Table::builtin("rft_channel1").unwrap();
    for k in t.keys() {
        let s = run(
            "channel1-experiment",
            k,
            num(&t, k, "f_hz"),
            Coefficients::Lighthill,
            None,
        );
        let du = rel(s.forward_speed(), num(&t, k, "U_rft_m_s"));
        let dw = rel(
            s.body_rate() / (2.0 * std::f64::consts::PI),
            num(&t, k, "Omega_rft_hz"),
        );
        assert!(du.abs() < 2e-3, "{k}: U {du:+.2e}");
        assert!(dw.abs() < 1e-2, "{k}: Omega {dw:+.2e}");
    }
}

#[test]
fn lauga_speed_and_rotation_match_the_channel1_rftwall_columns() {
    let t = Table::builtin("rft_channel1").unwrap();
    for k in t.keys() {
        let s = run(
            "channel1-experiment",
            k,
            num(&t, k, "f_hz"),
            Coefficients::Lauga,
            None,
        );
        let du = rel(s.forward_speed(), num(&t, k, "U_rftwall_m_s"));
        let dw = rel(
            s.body_rate() / (2.0 * std::f64::consts::PI),
            num(&t, k, "Omega_rftwall_hz"),
        );
        assert!(du.abs() < 2e-3, "{k}: U {du:+.2e}");
        assert!(dw.abs() < 1e-2, "{k}: Omega {dw:+.2e}");
    }
}

#[test]
fn lauga_speed_matches_the_channel2_rftwall_column() {
    let t = Table::builtin("rft_channel2").unwrap();
    for k in t.keys() {
        let s = run(
            "channel2-experiment",
            k,
            num(&t, k, "f_hz"),
            Coefficients::Lauga,
            None,
        );
        // B3*: the appendix prints 7.772e-5; Table 5.3's model-error percentage implies 7.728e-5
        // (flagged in the table). The implied value is the one the thesis' model produced.
        let target = if k == "B3*" {
            7.728e-5
        } else {
            num(&t, k, "U_rftwall_m_s")
        };
        let du = rel(s.forward_speed(), target);
        let dw = rel(
            s.body_rate() / (2.0 * std::f64::consts::PI),
            num(&t, k, "Omega_rftwall_hz"),
        );
        assert!(du.abs() < 2e-3, "{k}: U {du:+.2e}");
        assert!(dw.abs() < 1e-2, "{k}: Omega {dw:+.2e}");
    }
}

#[test]
fn lighthill_channel2_is_reproduced_as_far_as_the_stated_model_allows() {
    // The thesis' channel-2 Lighthill U column is not fully reproducible from its stated model
    // (up to 3.5 % off), and its C6* Omega is 15 % above what the model gives (docs/rft.md).
    let t = Table::builtin("rft_channel2").unwrap();
    for k in t.keys() {
        let s = run(
            "channel2-experiment",
            k,
            num(&t, k, "f_hz"),
            Coefficients::Lighthill,
            None,
        );
        let du = rel(s.forward_speed(), num(&t, k, "U_rft_m_s"));
        let dw = rel(
            s.body_rate() / (2.0 * std::f64::consts::PI),
            num(&t, k, "Omega_rft_hz"),
        );
        assert!(du.abs() < 0.04, "{k}: U {du:+.3}");
        if k == "C6*" {
            assert!(
                dw < -0.10,
                "C6* Omega now agrees ({dw:+.3}): update docs/rft.md"
            );
        } else {
            assert!(dw.abs() < 1e-2, "{k}: Omega {dw:+.2e}");
        }
    }
}
