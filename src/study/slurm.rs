//! Studies on a Slurm cluster (`sailcycler slurm`, `sailcycler status`, docs/cluster.md).
//!
//! A study of N slices runs as one job array of N tasks, task I running
//! `sailcycler study CONFIG --out DIR --shard I/N --quiet --no-figures` into the one shared
//! results folder DIR (cells that warm-start from other slices' cells wait for them there,
//! [`run_study`](super::run_study)), and a merge job that starts once every task succeeded
//! (`--dependency=afterok`) and runs the unsharded study on the complete folder: its sweeps
//! (S3 with `sweeps`), `grid.csv`, `summary.json` and the figures.
//!
//! One concept a module:
//! * [`sbatch`]: the options of the jobs, their validation, and the text of `array.sbatch`
//!   and `merge.sbatch`;
//! * [`slices`]: which cells of each slice are done (a cell file in DIR/cells) and which
//!   slices still have missing cells — what a re-submission submits;
//! * [`jobs`]: `DIR/slurm/jobs.json`, the record of the submitted jobs;
//! * [`scheduler`]: the Slurm commands: `sbatch --parsable`, and the jobs' states from
//!   `sacct` or, without accounting, `scontrol`.

pub mod jobs;
pub mod sbatch;
pub mod scheduler;
pub mod slices;

pub use jobs::{JobsRecord, Submission};
pub use sbatch::{JobPaths, SbatchOptions};
pub use slices::{slice_status, SliceStatus, StudyProgress};

use crate::error::{Error, Result};
use crate::report::output::write_atomic;
use crate::study::StudyConfig;
use jobs::{now_unix, read_jobs, write_jobs};
use scheduler::JobState;
use std::path::{Path, PathBuf};

/// The folder of the Slurm files inside a study's results folder: `DIR/slurm`.
pub fn slurm_dir(out: &Path) -> PathBuf {
    out.join("slurm")
}

/// Exit code of `sailcycler status` when some cells are missing (0: complete, 1: an error).
pub const EXIT_INCOMPLETE: u8 = 3;

/// The placeholder for the array job's id in the `merge.sbatch` of a dry run.
pub const ARRAY_ID_PLACEHOLDER: &str = "ARRAY_JOB_ID";

/// What [`submit_study`] did (or, in a dry run, would do).
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// The study's progress in the folder before the submission.
    pub progress: StudyProgress,
    /// The slices submitted in the array (those with missing cells).
    pub run: Vec<usize>,
    /// The scripts written.
    pub files: Vec<PathBuf>,
    /// The array job's id (`None`: no slice missing cells, or a dry run).
    pub array_job: Option<String>,
    /// The merge job's id (`None` in a dry run).
    pub merge_job: Option<String>,
    /// Stale run locks of re-submitted slices that were removed.
    pub removed_locks: Vec<PathBuf>,
    /// Whether some cell warm-starts from a cell of another slice: the slices then wait for
    /// each other and must run at the same time ([`waits_across_slices`]).
    pub waits_across_slices: bool,
}

/// Whether some cell of `cells` (dependency order) depends on a cell that another of
/// `count` round-robin slices owns. Such slices wait for each other's cells: a slice that
/// runs while the slice it needs is still pending holds its allocation, waiting, until that
/// slice runs (or its time limit ends), so all of them should be able to run at once.
pub fn waits_across_slices(cells: &[crate::study::CellSpec], count: usize) -> bool {
    let slice_of = |key: &str| cells.iter().position(|c| c.key == key).map(|n| n % count);
    cells.iter().enumerate().any(|(n, c)| {
        c.deps
            .iter()
            .any(|d| slice_of(d).is_some_and(|s| s != n % count))
    })
}

/// Write the Slurm scripts of the study `cfg` into `paths.out/slurm` and, unless `dry_run`,
/// submit the array of the slices that still have missing cells (all of them the first time)
/// and the merge job after it, recording both in `jobs.json`.
///
/// Everything is checked before anything is written: the options ([`SbatchOptions::validate`]),
/// the study, the cell files already in the folder (those of another study are refused, as
/// the run would), and, when submitting, that no job of the previous submission is still
/// queued or running (a re-submission beside it would run slices twice). With every cell done
/// only the merge job is submitted. The run lock left by a cancelled slice (`scancel` kills
/// it before it can remove its lock) is removed for the slices submitted again, unless its
/// process is alive on this host.
pub fn submit_study(
    cfg: &StudyConfig,
    opts: &SbatchOptions,
    paths: &JobPaths,
    dry_run: bool,
) -> Result<Outcome> {
    let cells = cfg.cells()?;
    opts.validate(cells.len())?;
    let out = &paths.out;
    let progress = slice_status(&cells, opts.slices, out)?;
    let previous = read_jobs(out)?;
    if !dry_run {
        if let Some(last) = previous.as_ref().and_then(|r| r.latest()) {
            let ids = last.job_ids();
            if let Some((_, states)) = scheduler::job_states(&ids) {
                let live: Vec<&JobState> = states.iter().filter(|s| s.live()).collect();
                if !live.is_empty() {
                    let list: Vec<String> = live
                        .iter()
                        .map(|s| format!("{} {}", s.job, s.state))
                        .collect();
                    return Err(Error::invalid(
                        jobs::jobs_path(out).display().to_string(),
                        format!("jobs still in the queue: {}", list.join(", ")),
                        format!(
                            "no queued or running job of the previous submission (wait for \
                             them, or scancel {}, then submit again)",
                            ids.join(" ")
                        ),
                    ));
                }
            }
        }
    }
    let run = progress.incomplete_slices();
    let dir = slurm_dir(out);
    let io = |path: &Path, source| Error::Io {
        path: path.into(),
        source,
    };
    std::fs::create_dir_all(dir.join("logs")).map_err(|e| io(&dir, e))?;
    write_atomic(&dir.join("study.toml"), toml::to_string(cfg)?.as_bytes())?;
    let (array_path, merge_path) = (dir.join("array.sbatch"), dir.join("merge.sbatch"));
    let name = &cfg.study.name;
    let mut files = Vec::new();
    if run.is_empty() {
        match std::fs::remove_file(&array_path) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(io(&array_path, e)),
            _ => {}
        }
    } else {
        let text = sbatch::array_script(opts, paths, name, &run);
        write_atomic(&array_path, text.as_bytes())?;
        files.push(array_path.clone());
    }
    let write_merge = |after: Option<&str>| {
        let text = sbatch::merge_script(opts, paths, name, after);
        write_atomic(&merge_path, text.as_bytes())
    };
    let mut outcome = Outcome {
        progress,
        run: run.clone(),
        files,
        array_job: None,
        merge_job: None,
        removed_locks: Vec::new(),
        waits_across_slices: waits_across_slices(&cells, opts.slices),
    };
    if dry_run {
        write_merge((!run.is_empty()).then_some(ARRAY_ID_PLACEHOLDER))?;
        outcome.files.push(merge_path);
        return Ok(outcome);
    }
    for &slice in &run {
        let lock = out.join(format!(".lock-shard-{slice}-of-{}", opts.slices));
        let alive = std::fs::read_to_string(&lock)
            .ok()
            .and_then(|t| t.trim().parse::<u32>().ok())
            .is_some_and(|pid| Path::new(&format!("/proc/{pid}")).exists());
        if lock.exists() && !alive {
            std::fs::remove_file(&lock).map_err(|e| io(&lock, e))?;
            outcome.removed_locks.push(lock);
        }
    }
    let mut record = previous.unwrap_or(JobsRecord {
        config: paths.config.clone(),
        out: out.clone(),
        executable: paths.exe.clone(),
        slices: opts.slices,
        submissions: Vec::new(),
    });
    record.config = paths.config.clone();
    record.executable = paths.exe.clone();
    record.slices = opts.slices;
    let array_job = if run.is_empty() {
        None
    } else {
        Some(scheduler::submit(&array_path)?)
    };
    outcome.array_job = array_job.clone();
    write_merge(array_job.as_deref())?;
    outcome.files.push(merge_path.clone());
    let merge = scheduler::submit(&merge_path);
    // a submission that put nothing in the queue is not recorded
    if array_job.is_some() || merge.is_ok() {
        record.submissions.push(Submission {
            submitted_unix: now_unix(),
            array_job,
            array_slices: run,
            merge_job: merge.as_ref().ok().cloned(),
        });
        write_jobs(out, &record)?;
    }
    outcome.merge_job = Some(merge?);
    Ok(outcome)
}

/// What `sailcycler status` reports on a results folder.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StatusReport {
    /// The results folder.
    pub dir: PathBuf,
    /// The study's name.
    pub study: String,
    /// Number of slices N of the breakdown.
    pub slice_count: usize,
    /// Cells done and missing, slice by slice.
    pub progress: StudyProgress,
    /// The recorded jobs (`jobs.json`), if any.
    pub jobs: Option<JobsRecord>,
    /// The command that gave the jobs' states (`sacct`, `scontrol`) and the states of the
    /// latest submission's jobs; `None` without Slurm commands, or without recorded jobs.
    pub states: Option<(String, Vec<JobState>)>,
}

impl StatusReport {
    /// Whether every cell is done.
    pub fn complete(&self) -> bool {
        self.progress.complete()
    }
}

/// The status of the results folder `dir`: the study as submitted (`dir/slurm/study.toml`),
/// else as last run (`dir/study.toml`); the slices `slices`, else those of the latest
/// submission, else 1; with `query`, the states of the latest submission's jobs.
pub fn status(dir: &Path, slices: Option<usize>, query: bool) -> Result<StatusReport> {
    let candidates = [slurm_dir(dir).join("study.toml"), dir.join("study.toml")];
    let path = candidates.iter().find(|p| p.is_file()).ok_or_else(|| {
        Error::invalid(
            "DIR",
            dir.display(),
            "a study's results folder (with slurm/study.toml or study.toml)",
        )
    })?;
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.clone(),
        source,
    })?;
    let cfg = StudyConfig::from_toml(&text)?;
    let cells = cfg.cells()?;
    let jobs = read_jobs(dir)?;
    let count = slices.or(jobs.as_ref().map(|j| j.slices)).unwrap_or(1);
    if count < 1 || count > cells.len() {
        return Err(Error::invalid(
            "--slices",
            count,
            format!("1 ≤ N ≤ {} (the study's cells)", cells.len()),
        ));
    }
    let progress = slice_status(&cells, count, dir)?;
    let states = match (&jobs, query) {
        (Some(j), true) => j.latest().and_then(|s| {
            scheduler::job_states(&s.job_ids()).map(|(src, st)| (src.to_string(), st))
        }),
        _ => None,
    };
    Ok(StatusReport {
        dir: dir.to_path_buf(),
        study: cfg.study.name.clone(),
        slice_count: count,
        progress,
        jobs,
        states,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const ROWS: &str = r#"[study]
kind = "self_cycler"
name = "rows"
planet = "Earth"
n_legs = [3, 4, 5]
vinf_lower_km_s = [0.5, 1.0]
trials = 1
[problem]
system = "simple"
n_seg = 3
"#;

    #[test]
    fn slices_that_wait_for_each_other_are_detected() {
        let rows = StudyConfig::from_toml(ROWS).unwrap().cells().unwrap();
        // slice I of 3 is row I: each cell waits only for its own slice's cell
        assert!(!waits_across_slices(&rows, 3));
        assert!(!waits_across_slices(&rows, 1));
        // in 2 slices row 3's second cell (cell 5, slice 2) waits for cell 2 (slice 1)
        assert!(waits_across_slices(&rows, 2));
        let independent = StudyConfig::from_toml(
            &ROWS.replace("trials = 1\n", "trials = 1\nwarm_from_neighbours = false\n"),
        )
        .unwrap()
        .cells()
        .unwrap();
        assert!(!waits_across_slices(&independent, 2));
    }

    #[test]
    fn a_dry_run_writes_the_scripts_of_the_missing_slices_only() {
        let cfg = StudyConfig::from_toml(ROWS).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let paths = JobPaths {
            exe: "/bin/sailcycler".into(),
            config: "/s/rows.toml".into(),
            out: dir.path().join("out"),
            workdir: "/s".into(),
        };
        let opts = SbatchOptions {
            slices: 3,
            ..Default::default()
        };
        let o = submit_study(&cfg, &opts, &paths, true).unwrap();
        assert_eq!(o.run, [1, 2, 3]);
        assert_eq!(
            (o.array_job.as_deref(), o.merge_job.as_deref()),
            (None, None)
        );
        let slurm = slurm_dir(&paths.out);
        let array = std::fs::read_to_string(slurm.join("array.sbatch")).unwrap();
        assert!(array.contains("#SBATCH --array=1-3\n"));
        let merge = std::fs::read_to_string(slurm.join("merge.sbatch")).unwrap();
        assert!(merge.contains(&format!("--dependency=afterok:{ARRAY_ID_PLACEHOLDER}\n")));
        assert!(!jobs::jobs_path(&paths.out).exists());
        // the study as submitted is what status reads
        let r = status(&paths.out, Some(3), false).unwrap();
        assert_eq!(
            (r.study.as_str(), r.progress.done, r.complete()),
            ("rows", 0, false)
        );
        // refused before anything is written: a bad option
        let other = tempfile::tempdir().unwrap();
        let bad = JobPaths {
            out: other.path().join("out"),
            ..paths.clone()
        };
        let e = submit_study(&cfg, &SbatchOptions { slices: 9, ..opts }, &bad, true)
            .unwrap_err()
            .to_string();
        assert!(e.contains("--slices") && e.contains("1 ≤ N ≤ 6"), "{e}");
        assert!(!bad.out.exists());
    }
}
