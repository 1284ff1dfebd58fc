//! `sailcycler audit`: re-solve a results folder's stored optima from themselves.

use sailcycler::report::output::{write_atomic, write_json};
use sailcycler::study::audit::{audit_study, AuditOptions, Verdict};
use sailcycler::Error;
use std::path::PathBuf;

/// Audit the results folder `dir` with its own `study.toml`; write `audit.json` and
/// `audit.md` to `out` (default `dir`). An error (non-zero exit) when any audited cell falls
/// or fails the re-propagation.
pub fn run(
    dir: PathBuf,
    out: Option<PathBuf>,
    opts: AuditOptions,
    quiet: bool,
) -> sailcycler::Result<()> {
    opts.validate()?;
    let cfg = super::read_study(&dir.join("study.toml"))?;
    let out = out.unwrap_or_else(|| dir.clone());
    sailcycler::report::output::ensure_writable_dir(&out)?;
    let executor = super::child_process_executor()?;
    let report = audit_study(&cfg, &dir, &opts, &executor, |done, total, a| {
        if !quiet {
            eprintln!(
                "[{done}/{total}] {}{}: stored {:.8}, re-solved {} ({:?}, {:.0} s)",
                a.key,
                a.carried_from
                    .as_ref()
                    .map_or(String::new(), |n| format!(" (carried from {n})")),
                a.stored,
                a.resolved
                    .map_or("infeasible".into(), |b| format!("{b:.8}")),
                a.verdict,
                a.wall_time_s
            );
        }
    })?;
    if (opts.update || opts.carry) && (report.updated > 0 || report.carried > 0) {
        sailcycler::study::outputs::write_outputs(&cfg, &dir, cfg!(feature = "plots"))?;
    }
    write_json(&out.join("audit.json"), &report)?;
    write_atomic(&out.join("audit.md"), report.to_markdown().as_bytes())?;
    out!(
        "{}: {} cells audited, {} pass, {} fall, {} infeasible ({} re-solves converged); report in {}",
        report.study,
        report.audited.len(),
        report.passed,
        report.fell,
        report.infeasible,
        report.resolve_converged,
        out.join("audit.md").display()
    );
    if report.all_pass() {
        return Ok(());
    }
    let failing: Vec<&str> = report
        .audited
        .iter()
        .filter(|a| a.verdict != Verdict::Pass)
        .map(|a| a.key.as_str())
        .collect();
    Err(Error::invalid(
        format!("{}", dir.display()),
        format!("cells {}", failing.join(", ")),
        "stored optima that survive being re-solved from themselves",
    ))
}
