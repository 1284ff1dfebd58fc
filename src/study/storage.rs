//! The results folder of a study: one atomically written file a cell (`cells/<key>.json`),
//! reading finished cells back for resume and merge, and the run lock of a shard.

use super::cells::{cell_fingerprint, CellSpec, RESULT_FORMAT};
use super::shard::Shard;
use super::spec::StudyConfig;
use crate::error::{Error, Result};
use crate::mit::compare::CrossModel;
use crate::nlp::solve::{RoundRecord, ScreenRecord, StopReason, TrialOutcome};
use crate::report::output::write_atomic;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The result of one cell (`cells/<key>.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CellResult {
    /// Cell key.
    pub key: String,
    /// Grid index.
    pub index: (usize, usize),
    /// Axis values.
    pub axes: (f64, f64),
    /// Best validated β (None: no feasible trial nor neighbour candidate).
    pub beta: Option<f64>,
    /// Best β found by the cell's own trials.
    pub solver_beta: Option<f64>,
    /// Where the reported solution comes from: `trial <i>` or `neighbour <key>`.
    pub source: String,
    /// IPOPT status of the reported trial (or of trial 0 if none is feasible).
    pub status: String,
    /// Largest constraint violation of the reported solution (independent validation).
    pub max_violation: Option<f64>,
    /// Whether the reported solution passed the minimum-β stop test (`false`: the best
    /// validated point of a trial stopped by its round cap or a solver failure, or a
    /// neighbour's solution; absent in files written before the test existed).
    #[serde(default)]
    pub converged: Option<bool>,
    /// Number of validated-feasible trials.
    pub feasible_trials: usize,
    /// Trials not run because a batch of `study.stale_trials` trials did not improve β.
    #[serde(default)]
    pub skipped_trials: usize,
    /// Trials screened out by `study.screen` (not solved in full; 0 without screening).
    #[serde(default)]
    pub screened_out_trials: usize,
    /// Fingerprint of the cell's problem ([`cell_fingerprint`]); resume and merge refuse a
    /// cell file whose fingerprint differs (absent in files written before it existed).
    #[serde(default)]
    pub fingerprint: Option<String>,
    /// The last two-way continuation sweep that visited the cell (0: forward pass only).
    #[serde(default)]
    pub sweep: usize,
    /// The reported solution's delivered Δv against the MIT optimum of the cell's chain
    /// (cells with the `mit` seed whose SCP converged).
    #[serde(default)]
    pub cross_model: Option<CrossModel>,
    /// Wall time of the cell \[s\].
    pub wall_time_s: f64,
    /// Core-seconds of the cell's solves ([`crate::nlp::multistart::CellRun::core_seconds`]:
    /// screening and full solves, each on one core), with those of the sweeps and updating
    /// audits that re-solved it (absent in files written before it was recorded).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub core_seconds: Option<f64>,
    /// Every trial's outcome.
    pub trials: Vec<TrialSummary>,
    /// Decision vector of the reported solution (non-dimensional).
    pub x: Option<Vec<f64>>,
}

impl CellResult {
    /// After the reported point changed to `x`: its cross-model check against the MIT
    /// optimum the cell already carries, recomputed for `x` (nothing without one).
    pub fn refresh_cross_model(&mut self, chain: &crate::chain::Chain, x: &[f64]) -> Result<()> {
        if let Some(cm) = &self.cross_model {
            let mit_dv = chain.system.units().kms_to_nd(cm.mit_dv_m_s / 1000.0);
            self.cross_model = Some(CrossModel::new(chain, x, mit_dv)?);
        }
        Ok(())
    }
}

/// A trial's outcome as stored in a cell file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrialSummary {
    /// Trial index.
    pub trial: usize,
    /// IPOPT status.
    pub status: String,
    /// β at the end.
    pub beta: f64,
    /// Max violation in the independent validation (None if it failed).
    pub max_violation: Option<f64>,
    /// Validated feasible.
    pub feasible: bool,
    /// Why the trial stopped: `converged`, `round_cap`, `solver_failure`, `settled_higher`,
    /// `screened_out` (absent in files written before the stop test existed).
    #[serde(default)]
    pub stop: Option<StopReason>,
    /// Iterations.
    pub iterations: usize,
    /// Wall time \[s\].
    pub wall_time_s: f64,
    /// The trial's screening solve (with `study.screen`): place in the screening order, β,
    /// violation, status, iterations.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub screen: Option<ScreenRecord>,
    /// Every proximal round of its full solve (of its screening solve for a screened-out
    /// trial): weight, IPOPT status, iterations, β, feasibility — where a trial's
    /// iterations go (absent in files written before rounds were recorded).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub rounds: Vec<RoundRecord>,
}

impl From<&TrialOutcome> for TrialSummary {
    fn from(t: &TrialOutcome) -> Self {
        TrialSummary {
            trial: t.trial,
            status: t.status.to_string(),
            beta: t.beta,
            max_violation: t.validation.as_ref().map(|v| v.max_violation),
            feasible: t.is_feasible(),
            stop: Some(t.stop),
            iterations: t.iterations,
            wall_time_s: t.wall_time_s,
            screen: t.screen.clone(),
            rounds: t.history.clone(),
        }
    }
}

/// Path of a cell's result file.
pub fn cell_path(out: &Path, key: &str) -> PathBuf {
    out.join("cells").join(format!("{key}.json"))
}

/// Refuse a finished cell computed for another problem (a results folder of another study).
///
/// A cell file of an older result format (a fingerprint without the `v3:` prefix: format 2
/// hashed the problem's JSON with the operational sections reset to their defaults, so it
/// changed whenever a solver setting was added) cannot be recomputed; it is accepted when the
/// folder's own `study.toml` — the study that wrote it — defines a cell of the same key with
/// today's fingerprint equal to this cell's.
pub fn check_fingerprint(cell: &CellSpec, r: &CellResult, dir: &Path) -> Result<()> {
    let current = cell_fingerprint(cell);
    let accepted = match &r.fingerprint {
        None => true,
        Some(f) if *f == current => true,
        Some(f) if f.starts_with(&format!("v{RESULT_FORMAT}:")) => false,
        Some(_) => std::fs::read_to_string(dir.join("study.toml"))
            .ok()
            .and_then(|t| StudyConfig::from_toml(&t).ok())
            .and_then(|folder| folder.cells().ok())
            .and_then(|cells| cells.into_iter().find(|c| c.key == cell.key))
            .is_some_and(|c| cell_fingerprint(&c) == current),
    };
    if accepted {
        return Ok(());
    }
    Err(Error::invalid(
        format!("{}", cell_path(dir, &cell.key).display()),
        format!("fingerprint {}", r.fingerprint.as_deref().unwrap_or("")),
        format!(
            "a cell of this study (fingerprint {current}): the folder holds results of a \
             different study (system, sequence, bounds, n_seg, …); use another --out, or \
             --fresh to discard them"
        ),
    ))
}

/// The finished cell of the results folder `out` whose axis values are `axes`, if any.
pub fn read_cell_at(out: &Path, axes: (f64, f64)) -> Option<CellResult> {
    std::fs::read_dir(out.join("cells"))
        .ok()?
        .filter_map(|e| e.ok())
        .filter_map(|e| std::fs::read_to_string(e.path()).ok())
        .filter_map(|t| serde_json::from_str::<CellResult>(&t).ok())
        .find(|r| r.axes == axes)
}

/// Read a finished cell, if its file exists and parses.
pub fn read_cell(out: &Path, key: &str) -> Option<CellResult> {
    let text = std::fs::read_to_string(cell_path(out, key)).ok()?;
    serde_json::from_str(&text).ok()
}

/// The lock of one shard of a run on its results folder: `OUT/.lock-shard-I-of-N` holds the
/// process id; a second run of the same shard into the same folder is refused while that
/// process lives (a lock left by a dead process is taken over). Shards of one study share
/// a folder, so each shard has its own lock. Removed when the run ends.
pub(super) struct RunLock {
    path: PathBuf,
}

impl RunLock {
    /// Take the lock of `shard` on `out` (refused while another live process holds it).
    pub(super) fn acquire(out: &Path, shard: Shard) -> Result<Self> {
        let io = |path: &Path, source| Error::Io {
            path: path.into(),
            source,
        };
        std::fs::create_dir_all(out).map_err(|e| io(out, e))?;
        let path = out.join(format!(".lock-shard-{}-of-{}", shard.index, shard.count));
        if let Ok(text) = std::fs::read_to_string(&path) {
            if let Ok(pid) = text.trim().parse::<u32>() {
                let alive = Path::new(&format!("/proc/{pid}")).exists();
                if alive && pid != std::process::id() {
                    return Err(Error::invalid(
                        path.display().to_string(),
                        format!("held by process {pid}"),
                        "one run per shard and results folder at a time (wait for it, or \
                         stop it, then re-run: finished cells are kept)",
                    ));
                }
            }
        }
        write_atomic(&path, std::process::id().to_string().as_bytes())?;
        Ok(Self { path })
    }
}

impl Drop for RunLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// Block until another shard has written cell `key` into `out` (polling once a second).
pub(super) fn wait_for_cell(out: &Path, key: &str, shard: Shard) {
    let mut told = false;
    while read_cell(out, key).is_none() {
        if !told {
            eprintln!(
                "shard {}/{}: waiting for cell {key} of another shard to appear in {}",
                shard.index,
                shard.count,
                out.display()
            );
            told = true;
        }
        std::thread::sleep(std::time::Duration::from_secs(1));
    }
}
