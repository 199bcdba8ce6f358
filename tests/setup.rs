//! The set-up readings of the thesis' COMSOL model that a case file can ask for (the study of
//! docs/validation/comsol.md): closed channel ends, the tail's rate relative to the body, the
//! swimmer's place along the channel, the tail's length along the wire.

use helisim::case::{Case, Uses};

use crate::util::{cheap_case, helisim, tempdir};

fn cheap(fields: &[(&str, &str)]) -> String {
    cheap_case("channel1-center", fields)
}

fn run(text: &str) -> serde_json::Value {
    let dir = tempdir();
    let case = dir.path().join("case.toml");
    std::fs::write(&case, text).unwrap();
    let o = helisim(&["run", case.to_str().unwrap(), "--json", "--out", dir.path().join("out").to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

/// No-slip lids at both ends: no net flow (`Q* = 0` to the solver's precision) and, with the
/// swimmer's displaced fluid forced back through the gap, another forward speed.
#[test]
fn closed_ends_have_no_net_flow_and_another_speed() {
    let open = run(&cheap(&[]));
    let closed = run(&cheap(&[("channel.ends", "\"closed\"")]));
    let q = closed["Q_star"].as_f64().unwrap();
    assert!(q.abs() < 1e-12, "Q* = {q}");
    let (uo, uc) = (open["U_star"].as_f64().unwrap(), closed["U_star"].as_f64().unwrap());
    assert!(((uc - uo) / uo).abs() > 0.01, "U* open {uo}, closed {uc}");
    assert!(open["Q_star"].as_f64().unwrap() < 0.0, "the open channel carries the pumped flow");
}

/// The motor's rate prescribed relative to the body: the tail turns slower in the lab frame by
/// the body's counter-rotation, and the swimmer swims slower.
#[test]
fn a_tail_rate_relative_to_the_body_swims_slower() {
    let lab = run(&cheap(&[]));
    let rel = run(&cheap(&[("solver.tail_rate", "\"relative\"")]));
    let (ul, ur) = (lab["U_star"].as_f64().unwrap(), rel["U_star"].as_f64().unwrap());
    let w = lab["Omega_star"].as_f64().unwrap();
    assert!(ur < ul, "relative {ur} against lab {ul}");
    // Stokes flow is linear in the tail's lab rate: relative to the body at 2 pi, the tail turns at
    // 2 pi / (1 + Omega / 2 pi) in the lab, and the whole state scales by that (the same mesh).
    let expected = ul / (1.0 + w / (2.0 * std::f64::consts::PI));
    assert!(((ur - expected) / expected).abs() < 1e-6, "U* {ur}, from the lab state {expected}");
}

/// The tail's length read along the wire: its apparent length is shorter, and its centre line is
/// as long as asked.
#[test]
fn a_tail_length_along_the_wire_has_the_asked_arc_length() {
    let c = Case::from_toml_str_for(&cheap(&[("tail.length_is", "\"arc\"")]), "arc", Uses::MESH).unwrap();
    let apparent = c.tail.apparent_length();
    // |r'| <= sqrt(1 + (2 pi B / lambda)^2) + |rho'| along the wire, and the growing envelope
    // rho adds at most B: so the apparent length is at least (4.8 - B) / sqrt(1 + slope^2).
    let (b, slope) = (c.tail.amplitude, 2.0 * std::f64::consts::PI * c.tail.amplitude / c.tail.wavelength);
    assert!(apparent < 4.8 && apparent > (4.8 - b) / (1.0 + slope * slope).sqrt(), "{apparent}");
    let h = c.tail.helix();
    let n = 20_000;
    let arc: f64 =
        (0..n).map(|k| h.derivative(apparent * (k as f64 + 0.5) / n as f64).norm() * apparent / n as f64).sum();
    assert!((arc - 4.8).abs() < 1e-6, "arc length {arc}");
}

/// The swimmer's place along the channel moves the channel, not the swimmer, and is bounded by
/// the channel's ends.
#[test]
fn the_swimmer_can_sit_anywhere_along_the_channel_within_its_ends() {
    let c =
        Case::from_toml_str_for(&cheap(&[("channel.length", "50.0"), ("placement.axial", "-15.0")]), "a", Uses::MESH)
            .unwrap();
    let d = helisim::swimming::domain(&c);
    let centred = helisim::swimming::domain(
        &Case::from_toml_str_for(&cheap(&[("channel.length", "50.0")]), "c", Uses::MESH).unwrap(),
    );
    assert_eq!(d.mid_x() - centred.mid_x(), 15.0, "the channel's middle is 15 ahead of the swimmer");
    let e = Case::from_toml_str_for(&cheap(&[("placement.axial", "-5.0")]), "far", Uses::MESH).unwrap_err().to_string();
    assert!(e.contains("channel.length") && e.contains("placement.axial"), "{e}");
}
