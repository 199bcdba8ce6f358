//! The result record: one line of JSON per case and model, written by every model (RFT now, the
//! finite-element solvers later) and read by `helisim compare`.
//!
//! Non-dimensional quantities follow DESIGN.md section 2: `U_star = U / (f D)`,
//! `Omega_star` = body angular velocity in radians per non-dimensional time unit `1/f`
//! (`= 2 pi Omega_hz / f`), `Q_star = Q / (f D^3)`. `U_over_V` is the forward speed over the
//! wave speed `V = f lambda alpha` (thesis eq 5.3), `alpha = lambda / sqrt((2 pi B)^2 + lambda^2)`.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// One result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResultRecord {
    /// Robot, as the thesis names it (`B3`, `B3*`).
    pub case: String,
    /// Data set (`channel1-experiment`, ...).
    pub set: String,
    /// Model label (`rft-thesis-lighthill`, ...).
    pub model: String,
    /// Tail frequency, Hz.
    pub f_hz: f64,
    /// Tail amplitude, mm.
    pub amplitude_mm: f64,
    /// Tail wavelength, mm.
    pub wavelength_mm: f64,
    /// Forward speed, m/s (positive nose-first).
    #[serde(rename = "U_m_s")]
    pub u_m_s: f64,
    /// Body counter-rotation rate, Hz (revolutions per second; positive against the tail).
    #[serde(rename = "Omega_hz")]
    pub omega_hz: f64,
    /// `U / (f D)`.
    #[serde(rename = "U_star")]
    pub u_star: f64,
    /// Body angular velocity, rad per non-dimensional time unit.
    #[serde(rename = "Omega_star")]
    pub omega_star: f64,
    /// Flow rate / (f D^3), positive towards the nose (CFD models only).
    #[serde(rename = "Q_star", default, skip_serializing_if = "Option::is_none")]
    pub q_star: Option<f64>,
    /// Normal resistive coefficient, kg/(m s) (RFT only).
    #[serde(rename = "Cn", default, skip_serializing_if = "Option::is_none")]
    pub cn: Option<f64>,
    /// Tangential resistive coefficient, kg/(m s) (RFT only).
    #[serde(rename = "Ct", default, skip_serializing_if = "Option::is_none")]
    pub ct: Option<f64>,
    /// Forward speed over wave speed.
    #[serde(rename = "U_over_V")]
    pub u_over_v: f64,
    /// Model-specific extras.
    #[serde(flatten)]
    pub extra: serde_json::Map<String, serde_json::Value>,
}

/// The cosine of the pitch angle, `alpha = lambda / sqrt((2 pi B)^2 + lambda^2)`.
pub fn pitch_cosine(b: f64, lambda: f64) -> f64 {
    lambda / ((2.0 * PI * b).powi(2) + lambda * lambda).sqrt()
}

/// Wave speed `V = f lambda alpha` (thesis eq 5.3), in the units of `lambda` per second.
pub fn wave_speed(f: f64, b: f64, lambda: f64) -> f64 {
    f * lambda * pitch_cosine(b, lambda)
}

/// Read JSON-lines records (blank lines skipped).
pub fn parse_json_lines(text: &str, source: &str) -> Result<Vec<ResultRecord>, String> {
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, l)| serde_json::from_str(l).map_err(|e| format!("{source}: line {}: {e}", i + 1)))
        .collect()
}
