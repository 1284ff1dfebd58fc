//! `sailcycler mit PROBLEM.toml`: the multi-impulse comparator of a problem.

use sailcycler::mit::scp::{ScpResult, ScpSettings};
use sailcycler::mit::warm_start::{solve_problem, MitWarmStart};
use sailcycler::mit::MitProblem;
use sailcycler::report::{mit as report, output};
use sailcycler::{Error, Result};
use std::path::{Path, PathBuf};

/// The SCP settings of the command line: the defaults with the options given, checked
/// ([`ScpSettings::validate`]) before any work.
pub fn settings(
    penalty: Option<f64>,
    max_iter: Option<usize>,
    penalty_window: Option<usize>,
    second_order_correction: bool,
) -> Result<ScpSettings> {
    let mut settings = ScpSettings::default();
    if let Some(p) = penalty {
        settings.penalty = p;
    }
    if let Some(m) = max_iter {
        settings.max_iter = m;
    }
    if let Some(w) = penalty_window {
        settings.penalty_window = w;
    }
    settings.second_order_correction = second_order_correction;
    settings.validate()?;
    Ok(settings)
}

/// Solve the MIT of `problem` from `warm_start`, cross-check it (unless `cross_check` is
/// false), write the report and figure to `out` (default `results/mit/<stem>`) and print the
/// total Δv [m/s]; an unconverged SCP is an error after the outputs are written.
pub fn run(
    problem: &Path,
    out: Option<PathBuf>,
    warm_start: MitWarmStart,
    settings: &ScpSettings,
    cross_check: bool,
    quiet: bool,
) -> Result<()> {
    let out = out
        .unwrap_or_else(|| output::default_out_dir(Path::new("results/mit"), problem, "problem"));
    output::ensure_writable_dir(&out)?;
    let cfg = super::read_problem(problem)?;
    let (p, res) = solve_problem(&cfg, warm_start, settings)?;
    if !quiet {
        print_history(&p, &res);
    }
    let cross = cross_check
        .then(|| report::cross_check(&p, &res))
        .transpose()?;
    let rep = report::report(&p, &cfg, warm_start, settings, &res, cross)?;
    report::write(&p, &res.x, &rep, &out)?;
    if !quiet {
        eprintln!(
            "MIT: Σ|Δv| = {:.3} m/s over {} impulses, {} SCP iterations, converged = {}, max violation {:.1e}, re-propagation {:.2e} km / {:.2e} m/s",
            rep.total_dv_m_s,
            rep.impulses.len(),
            rep.scp_iterations,
            rep.converged,
            rep.max_violation_nd,
            rep.repropagation_position_km,
            rep.repropagation_velocity_m_s
        );
        if let Some(c) = &rep.cross_check {
            eprintln!("IPOPT smoothed-ℓ1 cross-check: {} ({} it.), Σ|Δv| = {:.3} m/s, relative difference {:+.2e}, within 1 %: {}", c.ipopt_status, c.ipopt_iterations, c.total_dv_m_s, c.relative_difference, c.agree_within_1_percent);
        }
        eprintln!("wrote {}", out.join("solution.json").display());
    }
    out!("{:.6}", rep.total_dv_m_s);
    if rep.converged {
        Ok(())
    } else {
        Err(Error::NotConverged {
            method: "MIT SCP",
            message: rep.message,
        })
    }
}

/// Print the SCP iterations and its stop reason to stderr.
fn print_history(p: &MitProblem, res: &ScpResult) {
    let u = p.chain.system.units();
    for h in &res.history {
        eprintln!(
            "  it {:>3}: Σ|Δv| = {:>10.3} m/s  viol = {:.2e}  Δ = {:.2e}  μ = {:.0e}  pred = {:.2e}  ared = {:.2e}  {}{}",
            h.iteration,
            1000.0 * u.nd_to_kms(h.objective),
            h.violation,
            h.trust_radius,
            h.penalty,
            h.predicted,
            h.actual,
            if h.accepted { "accepted" } else { "rejected" },
            if h.corrected { " (corrected)" } else { "" }
        );
    }
    eprintln!("SCP: {}", res.message);
}
