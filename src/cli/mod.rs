//! The commands of the `sailcycler` binary, one module a command; `main.rs` parses the
//! arguments and dispatches here.

pub mod audit;
pub mod ballistic;
pub mod compare;
pub mod info;
pub mod mit;
pub mod slurm;
pub mod solve;
pub mod status;
pub mod study;
pub mod tops;
pub mod transfer;
pub mod trial;

use sailcycler::config::ProblemConfig;
use sailcycler::study::StudyConfig;
use sailcycler::Error;
use std::path::Path;

/// The executor that runs every trial in a child process of this executable.
fn child_process_executor() -> sailcycler::Result<sailcycler::Executor> {
    let exe = std::env::current_exe().map_err(|source| Error::Io {
        path: "current executable".into(),
        source,
    })?;
    Ok(sailcycler::Executor::ChildProcesses(exe))
}

/// The problem file at `path`.
fn read_problem(path: &Path) -> sailcycler::Result<ProblemConfig> {
    ProblemConfig::from_toml(&read_text(path)?)
}

/// The study file at `path`.
fn read_study(path: &Path) -> sailcycler::Result<StudyConfig> {
    StudyConfig::from_toml(&read_text(path)?)
}

/// The text of the file at `path`.
fn read_text(path: &Path) -> sailcycler::Result<String> {
    std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.into(),
        source,
    })
}
