//! The memory a finite-element solve will need, estimated from its DOFs before the
//! factorisation, against what the process may use.
//!
//! The sparse LDL^T factor dominates the peak, and its fill grows faster than the DOFs (nested
//! dissection of a 3D mesh: about `n^{4/3}`). Measured peaks of `helisim run` (resident memory,
//! one phase, the thesis' meshes): 268 453 DOFs 0.94 GB, 441 748 DOFs 1.84 GB, 520 109 DOFs
//! 2.25 GB; [`run_peak_mb`] is the power law through the middle point with the larger exponent of
//! the two intervals, 1.34, so that it errs high. The ALE solver keeps a second matrix and the
//! Krylov vectors: 1.3 times as much.

/// Resident memory, MB, of a `run` phase solve of `dofs` Taylor–Hood DOFs.
pub fn run_peak_mb(dofs: usize) -> f64 {
    1840.0 * (dofs as f64 / 441_748.0).powf(1.34)
}

/// Resident memory, MB, of an ALE run of `dofs` DOFs.
pub fn ale_peak_mb(dofs: usize) -> f64 {
    1.3 * run_peak_mb(dofs)
}

/// The memory this process may use, MB, and what bounds it: the address-space limit (`ulimit
/// -v`, with a quarter of it for the address space a process maps beyond its resident memory)
/// or the machine's available memory.
pub fn available_mb() -> Option<(f64, &'static str)> {
    let mut best: Option<(f64, &'static str)> = None;
    if let Ok(limits) = std::fs::read_to_string("/proc/self/limits") {
        if let Some(line) = limits.lines().find(|l| l.starts_with("Max address space")) {
            let soft = line.split_whitespace().nth(3).unwrap_or("unlimited");
            if let Ok(bytes) = soft.parse::<f64>() {
                best = Some((0.75 * bytes / 1e6, "the address-space limit (ulimit -v)"));
            }
        }
    }
    if let Ok(info) = std::fs::read_to_string("/proc/meminfo") {
        if let Some(kb) = info
            .lines()
            .find(|l| l.starts_with("MemAvailable:"))
            .and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
        {
            let mb = kb / 1024.0;
            if best.is_none_or(|(b, _)| mb < b) {
                best = Some((mb, "the machine's available memory"));
            }
        }
    }
    best
}

/// Refuse (as bad input: the case asks for too much) a solve that needs `need_mb` when less is
/// available, unless `force`; `what` names it for the message.
pub fn check(need_mb: f64, what: &str, force: bool) -> super::Result<()> {
    let Some((have, bound)) = available_mb() else { return Ok(()) };
    log::info!("{what}: needs about {:.1} GB of memory ({:.1} GB available)", need_mb / 1e3, have / 1e3);
    if need_mb > have && !force {
        return Err(super::Error::Input(format!(
            "{what} needs about {:.1} GB of memory and {bound} leaves {:.1} GB: use a coarser mesh (mesh.preset, \
             fewer --jobs), a machine with more memory, or --force to try anyway",
            need_mb / 1e3,
            have / 1e3
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_estimate_passes_through_the_measured_peaks_within_a_fifth() {
        for (dofs, mb) in [(268_453, 943.0), (441_748, 1838.0), (520_109, 2250.0)] {
            let e = super::run_peak_mb(dofs);
            assert!(e >= 0.95 * mb && e < 1.2 * mb, "{dofs}: {e} against {mb}");
        }
    }
}
