//! Progress bars for long runs (`indicatif`), drawn on stderr when it is a terminal and hidden
//! otherwise; the log lines of the binary are printed above them through the same
//! [`indicatif::MultiProgress`] (`indicatif-log-bridge`), so the two never garble each other.

use std::sync::OnceLock;

use indicatif::{MultiProgress, ProgressBar, ProgressStyle};

static MULTI: OnceLock<MultiProgress> = OnceLock::new();

/// The bars' common owner (the binary hands the same one to its logger).
pub fn multi() -> &'static MultiProgress {
    MULTI.get_or_init(MultiProgress::new)
}

/// A bar of `len` steps, labelled `what` (`cases`, `steps`, `phases`), with elapsed time and the
/// estimate of what is left.
pub fn bar(len: u64, what: &str) -> ProgressBar {
    let style = ProgressStyle::with_template(&format!(
        "{{spinner}} [{{elapsed_precise}}] {{bar:30}} {{pos}}/{{len}} {what}, {{eta}} to go  {{msg}}"
    ))
    .expect("a valid template");
    multi().add(ProgressBar::new(len).with_style(style))
}

/// Seconds as a person reads them: `42 s`, `3 min 20 s`, `1 h 05 min`.
pub fn human_seconds(s: f64) -> String {
    if !s.is_finite() {
        return "unknown time".into();
    }
    let s = s.max(0.0).round() as u64;
    match s {
        0..=99 => format!("{s} s"),
        100..=3599 => format!("{} min {:02} s", s / 60, s % 60),
        _ => format!("{} h {:02} min", s / 3600, (s % 3600) / 60),
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn seconds_read_as_people_read_them() {
        assert_eq!(super::human_seconds(42.4), "42 s");
        assert_eq!(super::human_seconds(200.0), "3 min 20 s");
        assert_eq!(super::human_seconds(3900.0), "1 h 05 min");
        assert_eq!(super::human_seconds(f64::NAN), "unknown time");
    }
}
