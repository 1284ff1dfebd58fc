//! `sailcycler study` and `sailcycler merge`: run, resume and join cycler studies.

use sailcycler::report::output;
use sailcycler::Error;
use std::path::{Path, PathBuf};

/// Run (or resume) the study `config` into `out` (default `results/<stem>`), shard `shard`,
/// then its sweeps and outputs.
pub fn study(
    config: PathBuf,
    out: Option<PathBuf>,
    shard: sailcycler::study::Shard,
    quiet: bool,
    no_figures: bool,
    in_process: bool,
    fresh: bool,
) -> sailcycler::Result<()> {
    let executor = if in_process {
        sailcycler::Executor::Threads
    } else {
        super::child_process_executor()?
    };
    use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
    use std::io::IsTerminal;
    let cfg = super::read_study(&config)?;
    let out =
        out.unwrap_or_else(|| output::default_out_dir(Path::new("results"), &config, "study"));
    output::ensure_writable_dir(&out)?;
    if fresh {
        for path in [out.join("cells"), out.join("sweeps.json")] {
            let removed = if path.is_dir() {
                std::fs::remove_dir_all(&path)
            } else {
                std::fs::remove_file(&path)
            };
            match removed {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                    return Err(Error::Io { path, source: e })
                }
                _ => {}
            }
        }
    }
    let bar = ProgressBar::new(0);
    if quiet || !std::io::stderr().is_terminal() {
        bar.set_draw_target(ProgressDrawTarget::hidden());
    }
    bar.set_style(
        ProgressStyle::with_template(
            "{elapsed_precise} [{bar:30}] {pos}/{len} cells, ETA {eta}  {msg}",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    let started = std::time::Instant::now();
    let results = sailcycler::study::run_study(&cfg, &out, shard, &executor, |done, total, r| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
        let beta = r
            .beta
            .map_or("infeasible".to_string(), |b| format!("beta = {b:.5}"));
        bar.set_message(format!("{}: {beta}", r.key));
        if !quiet && !std::io::stderr().is_terminal() {
            eprintln!(
                "[{done}/{total}] {} {beta} ({:.0} s, {:.0} core-s)",
                r.key,
                r.wall_time_s,
                r.core_seconds.unwrap_or(f64::NAN)
            );
        }
    })?;
    bar.finish_and_clear();
    if cfg.study.sweeps() > 0 && shard.count == 1 {
        let records = sailcycler::study::sweep::run_sweeps(
            &cfg,
            &out,
            &executor,
            |s, n, total, r, better| {
                if !quiet && better {
                    eprintln!(
                        "sweep {s} [{n}/{total}] {}: beta = {:.6} ({})",
                        r.key,
                        r.beta.unwrap_or(f64::NAN),
                        r.source
                    );
                }
            },
        )?;
        if !quiet {
            for r in &records {
                eprintln!(
                    "sweep {} ({}): {} of {} cells improved, largest gain {:.2} %, {:.0} s",
                    r.sweep,
                    r.direction,
                    r.improved,
                    r.cells,
                    100.0 * r.max_relative_gain,
                    r.wall_time_s
                );
            }
        }
    } else if cfg.study.sweeps() > 0 && !quiet {
        eprintln!(
            "note: study.sweeps run after the forward pass of an unsharded run (--shard 1/1) on the complete results folder"
        );
    }
    let summary = sailcycler::study::outputs::write_outputs(&cfg, &out, !no_figures)?;
    if !quiet {
        eprintln!(
            "{}: {} cells of shard {}/{} done in {:.0} s, {:.0} core-seconds in solves ({} feasible in the study, {} finished of {}, {} core-seconds recorded over the study); results in {}",
            cfg.study.name,
            results.len(),
            shard.index,
            shard.count,
            started.elapsed().as_secs_f64(),
            results.iter().filter_map(|r| r.core_seconds).sum::<f64>(),
            summary.feasible,
            summary.finished,
            summary.cells,
            summary
                .total_core_seconds
                .map_or("no".into(), |s| format!("{s:.0}")),
            out.display()
        );
    }
    Ok(())
}

/// Merge the shard result directories `shards` of the study `config` into `out`.
pub fn merge(
    config: PathBuf,
    out: PathBuf,
    shards: Vec<PathBuf>,
    no_figures: bool,
    partial: bool,
) -> sailcycler::Result<()> {
    let cfg = super::read_study(&config)?;
    let dirs: Vec<&Path> = shards.iter().map(|p| p.as_path()).collect();
    let (s, skipped) = sailcycler::study::outputs::merge(&cfg, &dirs, &out, !no_figures, partial)?;
    for f in &skipped {
        eprintln!("skipped {f}");
    }
    eprintln!(
        "merged {} of {} cells into {}",
        s.finished,
        s.cells,
        out.display()
    );
    Ok(())
}
