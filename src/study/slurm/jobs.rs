//! `DIR/slurm/jobs.json`: the jobs `sailcycler slurm` submitted for a results folder, one
//! record a submission (the first, then each re-submission), written atomically.

use crate::error::{Error, Result};
use crate::report::output::write_json;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// One submission: the array job of the slices it ran (none when every cell was already
/// done) and the merge job.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Submission {
    /// Seconds since the Unix epoch when it was submitted.
    pub submitted_unix: u64,
    /// The array job's id (`None`: no slice was missing cells).
    pub array_job: Option<String>,
    /// The slices of the array (its task ids).
    pub array_slices: Vec<usize>,
    /// The merge job's id (`None` if its submission failed).
    pub merge_job: Option<String>,
}

impl Submission {
    /// The job ids of the submission: the array's, then the merge's.
    pub fn job_ids(&self) -> Vec<&str> {
        self.array_job
            .iter()
            .chain(&self.merge_job)
            .map(|s| s.as_str())
            .collect()
    }
}

/// The content of `jobs.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JobsRecord {
    /// The study file the jobs run (absolute).
    pub config: PathBuf,
    /// The results folder (absolute).
    pub out: PathBuf,
    /// The executable in the scripts.
    pub executable: PathBuf,
    /// Number of slices N of the latest submission.
    pub slices: usize,
    /// Every submission, oldest first.
    pub submissions: Vec<Submission>,
}

impl JobsRecord {
    /// The latest submission, if any.
    pub fn latest(&self) -> Option<&Submission> {
        self.submissions.last()
    }
}

/// Path of `jobs.json` in the results folder `out`.
pub fn jobs_path(out: &Path) -> PathBuf {
    super::slurm_dir(out).join("jobs.json")
}

/// The record in `out`, `None` when there is none; an unreadable record is an error naming it.
pub fn read_jobs(out: &Path) -> Result<Option<JobsRecord>> {
    let path = jobs_path(out);
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(source) => return Err(Error::Io { path, source }),
    };
    serde_json::from_str(&text).map(Some).map_err(|e| {
        Error::invalid(
            path.display().to_string(),
            e,
            "the jobs record written by sailcycler slurm (delete it to start a new record)",
        )
    })
}

/// Write the record atomically (temporary file, fsync, rename).
pub fn write_jobs(out: &Path, record: &JobsRecord) -> Result<()> {
    write_json(&jobs_path(out), record)
}

/// Seconds since the Unix epoch now.
pub fn now_unix() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_record_round_trips_and_lists_its_jobs() {
        let dir = tempfile::tempdir().unwrap();
        assert_eq!(read_jobs(dir.path()).unwrap(), None);
        let mut r = JobsRecord {
            config: "/a/s.toml".into(),
            out: dir.path().into(),
            executable: "/bin/sailcycler".into(),
            slices: 3,
            submissions: vec![Submission {
                submitted_unix: 1,
                array_job: Some("10".into()),
                array_slices: vec![1, 2, 3],
                merge_job: Some("11".into()),
            }],
        };
        write_jobs(dir.path(), &r).unwrap();
        r.submissions.push(Submission {
            submitted_unix: 2,
            array_job: None,
            array_slices: vec![],
            merge_job: Some("12".into()),
        });
        write_jobs(dir.path(), &r).unwrap();
        let back = read_jobs(dir.path()).unwrap().unwrap();
        assert_eq!(back, r);
        assert_eq!(back.latest().unwrap().job_ids(), ["12"]);
        assert_eq!(back.submissions[0].job_ids(), ["10", "11"]);
        // no temporary file left beside it
        let names: Vec<_> = std::fs::read_dir(dir.path().join("slurm"))
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, ["jobs.json"]);
        std::fs::write(jobs_path(dir.path()), "[").unwrap();
        assert!(read_jobs(dir.path())
            .unwrap_err()
            .to_string()
            .contains("jobs.json"));
    }
}
