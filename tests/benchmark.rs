//! The overnight benchmark and the studies around it: `helisim benchmark`, resume by fingerprint,
//! parameter grids, `compare` keeping every series, and the sign conventions of the references.

use crate::util::{case_path, helisim, tempdir, write_cheap_case};

fn csv_rows(path: &std::path::Path) -> Vec<std::collections::BTreeMap<String, String>> {
    let mut rd = csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let header: Vec<String> = rd.headers().unwrap().iter().map(str::to_string).collect();
    rd.records().map(|r| header.iter().cloned().zip(r.unwrap().iter().map(str::to_string)).collect()).collect()
}

/// The benchmark of channel 2 at the coarse preset writes every file of its report; helisim's
/// U* and Q* of B3* are a few tens of percent below COMSOL's with the same sign (COMSOL counts Q
/// positive from nose to tail and is converted); a rerun of B3* at the standard preset recomputes
/// it and never lists the coarse number as standard.
#[test]
fn benchmark_of_channel_2_writes_its_report_and_compares_in_one_sign_convention() {
    let dir = tempdir();
    let out = dir.path().join("B");
    let o = helisim(&[
        "benchmark",
        "--sets",
        "channel2-center",
        "--preset",
        "coarse",
        "--no-rft",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "results.jsonl",
        "summary.csv",
        "comparison.csv",
        "report.md",
        "report.html",
        "plots/channel2-center/U_star_by_robot.svg",
        "plots/channel2-center/U_star_by_robot.png",
        "plots/channel2-center/U_over_V_vs_wavelength.png",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    let summary = csv_rows(&out.join("summary.csv"));
    assert_eq!(summary.len(), 5);
    for col in [
        "set",
        "case",
        "preset",
        "tail_model",
        "phases",
        "U_star",
        "Omega_star",
        "Q_star",
        "U_star_min",
        "Q_star_max",
        "dofs",
        "tets",
        "total_seconds",
        "peak_rss_mb",
        "warnings",
        "fingerprint",
    ] {
        assert!(summary[0].contains_key(col), "summary.csv has no `{col}`");
    }
    assert!(summary.iter().all(|r| r["preset"] == "coarse" && r["tail_model"] == "rigid-helix"));
    let rows = csv_rows(&out.join("comparison.csv"));
    for col in
        ["set", "case", "quantity", "helisim", "reference", "reference_value", "rel_diff_pct", "preset", "tail_model"]
    {
        assert!(rows[0].contains_key(col), "comparison.csv has no `{col}`");
    }
    let row = |q: &str| {
        rows.iter()
            .find(|r| r["case"] == "B3*" && r["quantity"] == q && r["reference"] == "comsol_channel2_center")
            .unwrap_or_else(|| panic!("no B3* {q} row"))
    };
    for q in ["U_star", "Q_star"] {
        let r = row(q);
        let (h, c, d): (f64, f64, f64) =
            (r["helisim"].parse().unwrap(), r["reference_value"].parse().unwrap(), r["rel_diff_pct"].parse().unwrap());
        assert_eq!(h.signum(), c.signum(), "{q}: helisim {h} and COMSOL {c} in one convention");
        assert!((-60.0..-5.0).contains(&d), "{q}: {d} %");
    }
    assert!(row("Q_star")["helisim"].parse::<f64>().unwrap() < 0.0, "the net flow runs nose to tail: Q < 0");
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        report.contains("Q > 0 for net flow through the channel towards the nose") && report.contains("opposite sign"),
        "{report}"
    );
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("<svg") && html.contains("<table>"), "report.html embeds its plots and tables");

    let o = helisim(&[
        "benchmark",
        "--sets",
        "channel2-center",
        "--cases",
        "B3*",
        "--preset",
        "standard",
        "--no-rft",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("B3*: the result in") && err.contains("other settings"), "{err}");
    let summary = csv_rows(&out.join("summary.csv"));
    assert_eq!(summary.len(), 1);
    assert_eq!((summary[0]["case"].as_str(), summary[0]["preset"].as_str()), ("B3*", "standard"));
}

#[test]
fn an_unknown_set_or_case_names_what_exists() {
    let dir = tempdir();
    let o = helisim(&["benchmark", "--sets", "channel3", "--out", dir.path().to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("channel3") && err.contains("channel2-center"), "{err}");
    let o =
        helisim(&["benchmark", "--sets", "channel2-center", "--cases", "Z9", "--out", dir.path().to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("Z9") && err.contains("B3*"), "{err}");
}

#[test]
fn sweep_recomputes_a_result_of_other_settings_and_says_so() {
    let dir = tempdir();
    let case = write_cheap_case(dir.path());
    let out = dir.path().join("out");
    let o = helisim(&["sweep", case.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o =
        helisim(&["sweep", case.to_str().unwrap(), "--tail-model", "travelling-wave", "--out", out.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("computed with other settings") && err.contains("1 recomputed"), "{err}");
    let summary = csv_rows(&out.join("summary.csv"));
    assert_eq!(summary.len(), 1);
    assert_eq!(summary[0]["tail_model"], "travelling-wave");
}

#[test]
fn a_grid_over_the_amplitude_gives_a_row_per_value_with_its_column() {
    let dir = tempdir();
    let out = dir.path().join("G");
    let case = case_path("channel2-center", "B3*");
    let o = helisim(&[
        "sweep",
        case.to_str().unwrap(),
        "--vary",
        "tail.amplitude=0.15,0.25",
        "--preset",
        "coarse",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rows = csv_rows(&out.join("summary.csv"));
    assert_eq!(rows.len(), 2);
    let amplitudes: Vec<&str> = rows.iter().map(|r| r["tail.amplitude"].as_str()).collect();
    assert_eq!(amplitudes, ["0.15", "0.25"]);
    let u: Vec<f64> = rows.iter().map(|r| r["U_star"].parse().unwrap()).collect();
    assert!(u[1] > u[0], "a larger amplitude swims faster here: {u:?}");
    assert_eq!(std::fs::read_dir(out.join("cases")).unwrap().count(), 2, "the grid's case files are kept");
    assert!(out.join("plots/grid_U_star.png").exists() && out.join("plots/grid_Omega_star.svg").exists());
}

/// A range's values are the decimal numbers a user expects: 0.15:0.35:5 gives 0.2, not
/// 0.19999999999999998, in the case files and in summary.csv.
#[test]
fn a_grid_range_gives_round_values() {
    let axis = helisim::app::grid::parse_axis("tail.amplitude=0.15:0.35:5").unwrap();
    assert_eq!(axis.values, [0.15, 0.2, 0.25, 0.3, 0.35]);
    let axis = helisim::app::grid::parse_axis("tail.wavelength=1:2:11").unwrap();
    assert_eq!(axis.values[3], 1.3);
}

#[test]
fn a_bad_grid_point_stops_the_grid_before_anything_runs() {
    let dir = tempdir();
    let out = dir.path().join("G");
    let case = case_path("channel2-center", "B3*");
    let o = helisim(&[
        "sweep",
        case.to_str().unwrap(),
        "--vary",
        "tail.amplitude=0.15,1.1",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("tail.amplitude") && err.contains("--vary") && err.contains("1.1"), "{err}");
    assert!(!out.join("summary.csv").exists(), "nothing is computed for a grid with a bad point");
    let o =
        helisim(&["sweep", case.to_str().unwrap(), "--vary", "tail.handedness=1,2", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("not numeric"));
}

/// Two results files of the same model and preset are two series, each named by its file.
#[test]
fn compare_keeps_every_input_series() {
    let dir = tempdir();
    let o = helisim(&["rft", "--json", "cases/channel1-experiment"]);
    assert!(o.status.success());
    let a = dir.path().join("a.jsonl");
    let b = dir.path().join("b.jsonl");
    std::fs::write(&a, &o.stdout).unwrap();
    std::fs::write(&b, &o.stdout).unwrap();
    let out = dir.path().join("c");
    let o = helisim(&[
        "compare",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "-r",
        "rft_channel1",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = std::fs::read_to_string(out.join("comparison.md")).unwrap();
    assert!(md.contains("[a.jsonl]") && md.contains("[b.jsonl]"), "{md}");
    let empty = dir.path().join("empty.jsonl");
    std::fs::write(&empty, "").unwrap();
    let o = helisim(&["compare", empty.to_str().unwrap(), "-r", "rft_channel1", "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no result records"));
    let o = helisim(&["compare", a.to_str().unwrap(), "-r", "comsol_channel9", "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "an unknown reference is bad input");
}

/// COMSOL's Q is declared in data as counted from nose to tail: its sources hold it in helisim's
/// convention, negative for a swimmer pumping backwards, with the error bar's ends swapped.
#[test]
fn the_comsol_flow_rate_is_converted_to_helisims_sign_by_its_declaration() {
    use helisim::compare::{sources_from_table, Quantity};
    let t = helisim::reference::Table::builtin("comsol_channel2_center").unwrap();
    let s = sources_from_table(&t).unwrap();
    let comsol = &s[0];
    let (_, p) = comsol.points.iter().find(|(c, _)| c == "B3*").unwrap();
    let (q, bar) = p.values[&Quantity::QStar];
    assert_eq!(q, -0.014, "Q_avg 0.014 nose to tail");
    assert_eq!(bar, Some((-0.0147, -0.0132)));
    assert!(comsol.notes.iter().any(|n| n.contains("opposite sign")));
    let u = p.values[&Quantity::UStar].0;
    assert_eq!(u, 0.0033, "U keeps its sign");
}
