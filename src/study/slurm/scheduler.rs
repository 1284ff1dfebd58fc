//! The Slurm commands: submitting a script (`sbatch --parsable`) and reading the states of
//! jobs (`sacct`, or `scontrol show job` on a cluster without an accounting database).

use crate::error::{Error, Result};
use serde::Serialize;
use std::path::Path;
use std::process::Command;

/// Submit `script` with `sbatch --parsable` and return the job id (the text before any
/// `;cluster`). A missing `sbatch` or a refusal is an error carrying sbatch's message.
pub fn submit(script: &Path) -> Result<String> {
    let out = Command::new("sbatch")
        .arg("--parsable")
        .arg(script)
        .output()
        .map_err(|e| {
            Error::invalid(
                "sbatch",
                e,
                "the Slurm sbatch command on PATH (run on a login node of the cluster, or use --dry-run)",
            )
        })?;
    let stdout = String::from_utf8_lossy(&out.stdout);
    let id = stdout
        .trim()
        .split(';')
        .next()
        .unwrap_or("")
        .trim()
        .to_string();
    if !out.status.success() || id.is_empty() || !id.bytes().all(|b| b.is_ascii_digit()) {
        return Err(Error::invalid(
            format!("sbatch --parsable {}", script.display()),
            format!(
                "{} {}",
                out.status,
                String::from_utf8_lossy(&out.stderr).trim()
            ),
            "a submitted job (its id on stdout)",
        ));
    }
    Ok(id)
}

/// The state of one job or array task as Slurm reports it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JobState {
    /// `ID` of a job, `ID_T` of an array task (`ID_[2-3]` for pending tasks Slurm lists
    /// together).
    pub job: String,
    /// `PENDING`, `RUNNING`, `COMPLETED`, `FAILED`, `CANCELLED`, `TIMEOUT`, …, or `UNKNOWN`
    /// for a job Slurm no longer knows.
    pub state: String,
    /// The exit code `code:signal`, when reported.
    pub exit_code: Option<String>,
}

impl JobState {
    /// Whether the job is still queued or running (may still write cells).
    pub fn live(&self) -> bool {
        let s = self.state.split_whitespace().next().unwrap_or("");
        [
            "PENDING",
            "RUNNING",
            "CONFIGURING",
            "COMPLETING",
            "SUSPENDED",
            "REQUEUED",
            "REQUEUE_HOLD",
            "REQUEUE_FED",
            "RESIZING",
            "SIGNALING",
            "STAGE_OUT",
            "STOPPED",
        ]
        .contains(&s)
    }
}

/// The states of the jobs `ids` (every task of an array) and the command that gave them:
/// `sacct`, else `scontrol` (which knows finished jobs for the cluster's MinJobAge only);
/// `None` when neither is available or answers.
pub fn job_states(ids: &[&str]) -> Option<(&'static str, Vec<JobState>)> {
    if ids.is_empty() {
        return Some(("none", Vec::new()));
    }
    if let Some(states) = sacct(ids) {
        return Some(("sacct", states));
    }
    scontrol(ids).map(|s| ("scontrol", s))
}

fn sacct(ids: &[&str]) -> Option<Vec<JobState>> {
    let out = Command::new("sacct")
        .args(["-n", "-P", "-X", "-o", "JobID,State,ExitCode", "-j"])
        .arg(ids.join(","))
        .output()
        .ok()?;
    if !out.status.success() {
        return None;
    }
    Some(parse_sacct(&String::from_utf8_lossy(&out.stdout)))
}

/// `sacct -n -P -o JobID,State,ExitCode` lines `ID|STATE|code:signal`.
fn parse_sacct(text: &str) -> Vec<JobState> {
    text.lines()
        .filter_map(|l| {
            let mut f = l.split('|');
            let (job, state) = (f.next()?.trim(), f.next()?.trim());
            (!job.is_empty()).then(|| JobState {
                job: job.to_string(),
                state: state.to_string(),
                exit_code: f.next().map(|c| c.trim().to_string()),
            })
        })
        .collect()
}

fn scontrol(ids: &[&str]) -> Option<Vec<JobState>> {
    let mut states = Vec::new();
    let mut answered = false;
    for id in ids {
        let out = Command::new("scontrol")
            .args(["show", "job", "-o", id])
            .output()
            .ok()?;
        let stdout = String::from_utf8_lossy(&out.stdout);
        let stderr = String::from_utf8_lossy(&out.stderr);
        if out.status.success() {
            answered = true;
            states.extend(parse_scontrol(&stdout));
        } else if stderr.contains("Invalid job id") {
            answered = true;
            states.push(JobState {
                job: id.to_string(),
                state: "UNKNOWN".into(),
                exit_code: None,
            });
        }
    }
    answered.then_some(states)
}

/// `scontrol show job -o` lines (`Key=Value` fields, one job or array task a line).
fn parse_scontrol(text: &str) -> Vec<JobState> {
    text.lines()
        .filter_map(|l| {
            let field = |k: &str| {
                l.split_whitespace()
                    .find_map(|f| f.strip_prefix(k).and_then(|v| v.strip_prefix('=')))
            };
            let job = match (field("ArrayJobId"), field("ArrayTaskId")) {
                (Some(a), Some(t)) => format!("{a}_{t}"),
                _ => field("JobId")?.to_string(),
            };
            Some(JobState {
                job,
                state: field("JobState")?.to_string(),
                exit_code: field("ExitCode").map(str::to_string),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sacct_and_scontrol_lines_parse() {
        let s = parse_sacct("12_1|COMPLETED|0:0\n12_2|CANCELLED by 0|0:15\n13|PENDING|0:0\n");
        assert_eq!(s.len(), 3);
        assert_eq!(s[1].job, "12_2");
        assert_eq!(s[1].state, "CANCELLED by 0");
        assert!(!s[1].live() && s[2].live() && !s[0].live());
        let c = parse_scontrol(
            "JobId=14 ArrayJobId=12 ArrayTaskId=3 JobName=x JobState=RUNNING Reason=None ExitCode=0:0\n\
             JobId=12 ArrayJobId=12 ArrayTaskId=4-5 JobState=PENDING ExitCode=0:0\n\
             JobId=20 JobName=m JobState=COMPLETED ExitCode=0:0\n",
        );
        let jobs: Vec<(&str, &str)> = c
            .iter()
            .map(|j| (j.job.as_str(), j.state.as_str()))
            .collect();
        assert_eq!(
            jobs,
            [
                ("12_3", "RUNNING"),
                ("12_4-5", "PENDING"),
                ("20", "COMPLETED")
            ]
        );
        assert_eq!(c[2].exit_code.as_deref(), Some("0:0"));
    }
}
