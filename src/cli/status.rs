//! `sailcycler status`: cells done and missing per slice of a results folder, and its jobs.

use sailcycler::study::slurm::{self, StatusReport};
use std::path::PathBuf;

/// The arguments of `sailcycler status`.
#[derive(clap::Args)]
pub struct StatusArgs {
    /// The results folder (with slurm/study.toml from `sailcycler slurm`, or study.toml).
    pub dir: PathBuf,
    /// Break the cells down into N slices [default: those of the latest submission in
    /// DIR/slurm/jobs.json, else 1].
    #[arg(long, value_name = "N")]
    pub slices: Option<usize>,
    /// Print the report as JSON (for scripts).
    #[arg(long)]
    pub json: bool,
    /// Do not ask Slurm (sacct, scontrol) for the states of the recorded jobs.
    #[arg(long)]
    pub no_jobs: bool,
}

/// Run `sailcycler status`; `Ok(true)` when every cell is done.
pub fn run(a: StatusArgs) -> sailcycler::Result<bool> {
    let r = slurm::status(&a.dir, a.slices, !a.no_jobs)?;
    if a.json {
        let text = serde_json::to_string_pretty(&r).map_err(|e| sailcycler::Error::Io {
            path: "stdout".into(),
            source: std::io::Error::other(e),
        })?;
        out!("{text}");
    } else {
        print_human(&r, !a.no_jobs);
    }
    Ok(r.complete())
}

fn print_human(r: &StatusReport, queried: bool) {
    let p = &r.progress;
    out!(
        "{} ({}): {} of {} cells done, {} missing, in {} slice{} — {}",
        r.study,
        r.dir.display(),
        p.done,
        p.cells,
        p.cells - p.done,
        r.slice_count,
        if r.slice_count == 1 { "" } else { "s" },
        if r.complete() {
            "complete"
        } else {
            "incomplete"
        }
    );
    for s in &p.slices {
        if s.complete() {
            out!(
                "  slice {}/{}: {} of {} done",
                s.slice,
                r.slice_count,
                s.done,
                s.cells
            );
        } else {
            out!(
                "  slice {}/{}: {} of {} done, missing {}",
                s.slice,
                r.slice_count,
                s.done,
                s.cells,
                s.missing.join(", ")
            );
        }
    }
    let Some(last) = r.jobs.as_ref().and_then(|j| j.latest()) else {
        out!("jobs: none recorded");
        return;
    };
    let count = r.jobs.as_ref().map_or(0, |j| j.submissions.len());
    out!(
        "jobs (submission {count}): array {} (slices {}), merge {}",
        last.array_job.as_deref().unwrap_or("none"),
        if last.array_slices.is_empty() {
            "none".to_string()
        } else {
            slurm::sbatch::array_spec(&last.array_slices)
        },
        last.merge_job.as_deref().unwrap_or("none")
    );
    match &r.states {
        Some((source, states)) => {
            for s in states {
                out!(
                    "  {} {}{} ({source})",
                    s.job,
                    s.state,
                    s.exit_code
                        .as_ref()
                        .map_or(String::new(), |c| format!(", exit {c}"))
                );
            }
        }
        None if queried => out!("  states: not available (no sacct or scontrol answered)"),
        None => out!("  states: not asked (--no-jobs)"),
    }
}
