//! `helisim ale`: the thesis' transient method, Navier–Stokes on a moving (ALE) mesh from rest,
//! with the swimmer's forward speed and body rate solved implicitly at every step.
//!
//! Writes into the output folder as it goes: `series.csv` (every step), `checkpoint.json` (every
//! `ale.checkpoint_every` steps, a quarter revolution by default, and at the end; written before
//! the step's snapshot), VTK snapshots every `ale.snapshot_every` steps and at the end
//! (`snapshots/`, `flow.pvd`, `swimmer.pvd`), and at the end `result.json` ([`AleRecord`]) and the
//! completion marker listing every file.

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::{Error, Result};
use crate::ale::output::{write_series, Checkpoint, Snapshots};
use crate::ale::swimmer::{last_revolution, AleCase};
use crate::case::Case;
use crate::record::{AleRecord, QuasiSteady, Summary};

/// How an ALE run is carried out.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct AleOptions {
    /// Also solve the quasi-steady mobility on the initial mesh.
    pub quasi_steady: bool,
    /// Continue from the folder's checkpoint.
    pub restart: bool,
    /// Run even where the memory estimate says it cannot fit.
    pub force: bool,
}

/// What an ALE run produced.
#[derive(Debug, Clone, PartialEq)]
pub struct AleOutcome {
    /// The record (also in `result.json`).
    pub record: AleRecord,
    /// The files written.
    pub files: Vec<PathBuf>,
}

/// Steps between checkpoints: `ale.checkpoint_every`, or a quarter revolution.
pub fn checkpoint_every(case: &Case) -> usize {
    case.ale.checkpoint_every.map_or((case.ale.steps_per_revolution as usize / 4).max(1), |n| n as usize)
}

fn ale_err(e: crate::ale::transient::AleError) -> Error {
    match e {
        crate::ale::transient::AleError::Restart(m) => Error::Input(m),
        other => Error::Compute(other.to_string()),
    }
}

/// Run `case` with the ALE method into `out`.
pub fn run(case: &Case, out: &Path, opts: AleOptions) -> Result<AleOutcome> {
    let t0 = Instant::now();
    super::check_output_folder(out)?;
    let fingerprint = crate::fingerprint::of_case(case, "ale")?;
    let marker = out.join(crate::output::MARKER);
    if marker.exists() {
        std::fs::remove_file(&marker).map_err(|e| crate::output::IoError::new(&marker, e))?;
    }
    log::info!(
        "meshing {} ({} reference mesh, {} preset) ...",
        case.case.name,
        motion_label(case),
        super::run::preset_label(case)
    );
    let run = AleCase::new(case).map_err(ale_err)?;
    let q = &run.report.quality;
    let dofs = crate::fem::TaylorHood::new(&run.mesh).len();
    log::info!(
        "      {} tetrahedra, {} Taylor-Hood DOFs, dihedral angles {:.1} to {:.1} degrees, {:.1} s; mu* = 1/Re = {:.4}, \
         dt = 1/{} revolution, {} steps",
        q.tets,
        dofs,
        q.min_dihedral,
        q.max_dihedral,
        run.report.seconds,
        run.settings.mu,
        run.steps_per_revolution,
        run.total_steps
    );
    super::memory::check(
        super::memory::ale_peak_mb(dofs),
        &format!("the ALE run of {} ({dofs} DOFs)", case.case.name),
        opts.force,
    )?;
    let checkpoint_path = out.join("checkpoint.json");
    let resumed = if opts.restart {
        let c = Checkpoint::load_for(&checkpoint_path, case, run.steps_per_revolution, dofs).map_err(ale_err)?;
        if c.state.step > run.total_steps {
            return Err(Error::Input(format!(
                "{} is at step {} (t = {:.4}), beyond this run's {} steps (ale.revolutions = {}): a restart cannot \
                 shorten a run; ask for at least {:.4} revolutions",
                checkpoint_path.display(),
                c.state.step,
                c.state.t,
                run.total_steps,
                case.ale.revolutions,
                c.state.step as f64 / run.steps_per_revolution as f64
            )));
        }
        log::info!("      restarting from step {} (t = {:.4})", c.state.step, c.state.t);
        // The series is cut back to the checkpoint: rows of a killed run after it are dropped.
        write_series(&out.join("series.csv"), &c.samples).map_err(ale_err)?;
        Some((c.state, c.samples))
    } else {
        None
    };
    let start_step = resumed.as_ref().map_or(0, |(s, _)| s.step);
    let mut snapshots = Snapshots::resume(out, case, start_step, run.settings.dt);
    let every = case.ale.snapshot_every as usize;
    let checkpoints = checkpoint_every(case);
    let steps_per_rev = run.steps_per_revolution;
    let total = run.total_steps;
    let vtk = case.output.vtk;
    let bar = super::progress::bar((total - start_step) as u64, "steps");
    let samples = run
        .run(resumed, |flow, s, all| {
            bar.set_position((s.step - start_step) as u64);
            log::info!(
                "step {:>5}/{total} t = {:.4}  U* = {:+.5e}  Omega* = {:+.5}  Q* = {:+.4e}  min dihedral {:.1}  GMRES {:>3}{}  {:.1} s",
                s.step,
                s.t,
                s.u_star,
                s.omega_star,
                s.q_star,
                s.min_dihedral,
                s.gmres_iterations,
                if s.refactorised { " (refactorised)" } else { "" },
                s.seconds
            );
            write_series(&out.join("series.csv"), all)?;
            let last = s.step == total;
            if s.step % checkpoints == 0 || last {
                Checkpoint::new(case, steps_per_rev, dofs, flow.state.clone(), all.to_vec())?.save(&checkpoint_path)?;
            }
            if vtk && ((every > 0 && s.step % every == 0) || last) {
                snapshots.write(flow, s.step, s.u_star)?;
            }
            Ok(())
        })
        .map_err(ale_err)?;
    bar.finish_and_clear();
    let summary = last_revolution(&samples, steps_per_rev);
    // The reference is an extra: its failure is reported in the record, the run's results stand.
    let (reference, reference_error) = if opts.quasi_steady {
        log::info!("quasi-steady Stokes mobility on the initial mesh ...");
        match run.quasi_steady() {
            Ok(r) => (Some(QuasiSteady { u_star: r.u_star, omega_star: r.omega_star, q_star: r.q_star }), None),
            Err(e) => {
                log::warn!("the quasi-steady reference failed: {e}");
                (None, Some(e.to_string()))
            }
        }
    } else {
        (None, None)
    };
    let last = samples.last().ok_or_else(|| Error::Compute("the run took no step".into()))?;
    let (u, w, qq) = match &summary {
        Some(s) => (s.u_star.avg, s.omega_star.avg, s.q_star.avg),
        None => (last.u_star, last.omega_star, last.q_star),
    };
    let mut sum = Summary::from_star(case, crate::ale::swimmer::model_label(case), u, w, Some(qq));
    sum.preset = Some(super::run::preset_label(case));
    let step_seconds: f64 = samples.iter().map(|s| s.seconds).sum::<f64>() / samples.len() as f64;
    let record = AleRecord {
        schema_version: crate::record::SCHEMA_VERSION,
        summary: sum,
        helisim_version: crate::record::HELISIM_VERSION.into(),
        fingerprint: fingerprint.clone(),
        last_revolution: summary,
        re: 1.0 / run.settings.mu,
        steps_per_revolution: steps_per_rev,
        steps: samples.len(),
        revolutions: samples.len() as f64 / steps_per_rev as f64,
        factorisations_this_run: samples[start_step..].iter().filter(|s| s.refactorised).count(),
        gmres_iterations_total: samples.iter().map(|s| s.gmres_iterations).sum(),
        seconds_per_step_mean: step_seconds,
        tets: q.tets,
        dofs,
        mesh_seconds: run.report.seconds,
        total_seconds: t0.elapsed().as_secs_f64(),
        peak_rss_mb: crate::record::peak_rss_mb(),
        mesh_sizes: crate::record::MeshSizesRecord::from(&crate::ale::swimmer::reference_sizes(
            case,
            &crate::ale::swimmer::reference_domain(case),
        )),
        reference_min_dihedral_deg: q.min_dihedral,
        deformed_min_dihedral_deg: samples.iter().map(|s| s.min_dihedral).fold(f64::INFINITY, f64::min),
        deformed_min_jacobian: samples.iter().map(|s| s.min_jacobian).fold(f64::INFINITY, f64::min),
        quasi_steady: reference,
        quasi_steady_error: reference_error,
        warnings: run.report.target_misses(),
    };
    let line = serde_json::to_string(&record).expect("a record serialises");
    crate::output::write_atomic(&out.join("result.json"), format!("{line}\n").as_bytes())?;
    let mut names = vec!["series.csv".to_string(), "checkpoint.json".to_string(), "result.json".to_string()];
    names.extend(snapshots.files());
    let mut entries = Vec::new();
    for n in &names {
        let p = out.join(n);
        let bytes = std::fs::metadata(&p).map_err(|e| crate::output::IoError::new(&p, e))?.len();
        entries.push(crate::output::FileEntry { name: n.clone(), bytes });
    }
    let completion = crate::output::Completion {
        fingerprint,
        helisim_version: crate::record::HELISIM_VERSION.into(),
        files: entries,
    };
    crate::output::write_atomic(&marker, serde_json::to_string_pretty(&completion).expect("serialises").as_bytes())?;
    Ok(AleOutcome { record, files: names.iter().map(|n| out.join(n)).collect() })
}

/// The lines `ale` prints for a record.
pub fn summary_lines(r: &AleRecord) -> String {
    let s = &r.summary;
    let q = s.q_star.map_or("-".to_string(), |q| format!("{q:.4e}"));
    let mut out = match &r.last_revolution {
        Some(l) => format!(
            "{}: last revolution U* = {:.5e} ({:.5e} to {:.5e}), Omega* = {:.5} ({:.5} to {:.5}), Q* = {:.4e} ({:.4e} to {:.4e})",
            s.case, l.u_star.avg, l.u_star.min, l.u_star.max, l.omega_star.avg, l.omega_star.min, l.omega_star.max,
            l.q_star.avg, l.q_star.min, l.q_star.max
        ),
        None => format!(
            "{}: after {} steps (less than a revolution) U* = {:.5e}, Omega* = {:.5}, Q* = {q}",
            s.case, r.steps, s.u_star, s.omega_star
        ),
    };
    if let Some(qs) = &r.quasi_steady {
        out += &format!(
            "\n   quasi-steady on the initial mesh: U* = {:.5e} ({:+.2} %), Omega* = {:.5} ({:+.2} %), Q* = {:.4e}",
            qs.u_star,
            100.0 * (s.u_star / qs.u_star - 1.0),
            qs.omega_star,
            100.0 * (s.omega_star / qs.omega_star - 1.0),
            qs.q_star
        );
    }
    out += &format!(
        "\n   {} tetrahedra, {} DOFs, {} steps, {:.1} s per step, {:.0} s in all, peak {:.0} MB; deformed mesh: smallest \
         dihedral angle {:.1} degrees, smallest Jacobian ratio {:.3}",
        r.tets, r.dofs, r.steps, r.seconds_per_step_mean, r.total_seconds, r.peak_rss_mb, r.deformed_min_dihedral_deg,
        r.deformed_min_jacobian
    );
    out
}

fn motion_label(case: &Case) -> &'static str {
    match case.ale.motion {
        crate::case::AleMotion::Wave => "deformed straight cylinder",
        crate::case::AleMotion::RigidRotation => "rotating",
    }
}
