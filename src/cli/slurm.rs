//! `sailcycler slurm`: write a study's Slurm job array and merge job, and submit them.

use sailcycler::study::slurm::{self, JobPaths, SbatchOptions};
use sailcycler::Error;
use std::path::{Path, PathBuf};

/// The arguments of `sailcycler slurm`.
#[derive(clap::Args)]
pub struct SlurmArgs {
    /// The study file (TOML).
    pub config: PathBuf,
    /// The results folder every slice writes into (on a filesystem shared by the nodes);
    /// the scripts, logs and jobs.json go to OUT/slurm.
    #[arg(short, long)]
    pub out: PathBuf,
    /// Number of slices N: array tasks 1 … N, task I running `--shard I/N` (1 ≤ N ≤ the
    /// study's cells).
    #[arg(long, value_name = "N")]
    pub slices: usize,
    /// Slurm partition of both jobs.
    #[arg(long, value_name = "P")]
    pub partition: Option<String>,
    /// Time limit of each job: M, M:S, H:M:S, D-H, D-H:M or D-H:M:S.
    #[arg(long, value_name = "T")]
    pub time: Option<String>,
    /// CPUs of each task (the cell's trials run on them).
    #[arg(long, value_name = "C")]
    pub cpus_per_task: Option<u32>,
    /// Slurm account to charge.
    #[arg(long, value_name = "A")]
    pub account: Option<String>,
    /// A further `#SBATCH` option for both jobs (repeatable), e.g.
    /// `--extra-sbatch=--mem=4G --extra-sbatch=--qos=long`.
    #[arg(long, value_name = "ARG", allow_hyphen_values = true)]
    pub extra_sbatch: Vec<String>,
    /// Write the scripts and say what would be submitted, without submitting anything (no
    /// jobs.json; merge.sbatch then names its dependency ARRAY_JOB_ID).
    #[arg(long)]
    pub dry_run: bool,
}

/// An absolute form of `p` (relative to the current directory), without requiring it to exist.
fn absolute(p: &Path) -> sailcycler::Result<PathBuf> {
    std::path::absolute(p).map_err(|source| Error::Io {
        path: p.into(),
        source,
    })
}

/// Run `sailcycler slurm`.
pub fn run(a: SlurmArgs) -> sailcycler::Result<()> {
    let cfg = super::read_study(&a.config)?;
    let io = |path: &str, source| Error::Io {
        path: path.into(),
        source,
    };
    let paths = JobPaths {
        exe: std::env::current_exe().map_err(|e| io("current executable", e))?,
        config: absolute(&a.config)?,
        out: absolute(&a.out)?,
        workdir: std::env::current_dir().map_err(|e| io("current directory", e))?,
    };
    let opts = SbatchOptions {
        slices: a.slices,
        partition: a.partition,
        time: a.time,
        cpus_per_task: a.cpus_per_task,
        account: a.account,
        extra: a.extra_sbatch,
    };
    let o = slurm::submit_study(&cfg, &opts, &paths, a.dry_run)?;
    let p = &o.progress;
    out!(
        "{}: {} of {} cells done; slices with missing cells: {}",
        cfg.study.name,
        p.done,
        p.cells,
        if o.run.is_empty() {
            "none".to_string()
        } else {
            slurm::sbatch::array_spec(&o.run)
        }
    );
    for f in &o.files {
        out!("wrote {}", f.display());
    }
    if o.waits_across_slices {
        out!(
            "note: cells of this study warm-start from cells of other slices, so the slices wait \
             for each other in {}: all {} must be able to run at the same time (a slice whose \
             cells wait for a pending slice holds its allocation until that one runs or --time ends)",
            paths.out.display(),
            opts.slices
        );
    }
    for l in &o.removed_locks {
        out!("removed the stale run lock {}", l.display());
    }
    let dir = slurm::slurm_dir(&paths.out);
    if a.dry_run {
        if o.run.is_empty() {
            out!("dry run: every cell is done; would submit only the merge job:");
            out!("  sbatch --parsable {}", dir.join("merge.sbatch").display());
        } else {
            out!("dry run: would submit");
            out!("  sbatch --parsable {}", dir.join("array.sbatch").display());
            out!(
                "  sbatch --parsable {}   (its {} replaced by the array's job id)",
                dir.join("merge.sbatch").display(),
                slurm::ARRAY_ID_PLACEHOLDER
            );
        }
        return Ok(());
    }
    match &o.array_job {
        Some(id) => out!(
            "submitted array job {id} (slices {} of {})",
            slurm::sbatch::array_spec(&o.run),
            opts.slices
        ),
        None => out!("every cell is done: no slice submitted, only the merge job"),
    }
    if let Some(id) = &o.merge_job {
        out!("submitted merge job {id}");
    }
    out!(
        "recorded in {}; follow with: sailcycler status {}",
        slurm::jobs::jobs_path(&paths.out).display(),
        paths.out.display()
    );
    Ok(())
}
