//! Two-way continuation of a v∞-continuation study (`kind = "continuation"`,
//! `sweeps = K`; see `docs/studies.md`).
//!
//! The forward pass solves cell (i, j) from the solutions of (i − 1, j) and (i, j − 1): each
//! start is feasible for the looser bounds' neighbour only, and a cell whose best family is
//! reached from the *relaxed* side stays above it. After the forward pass, sweep 1 visits
//! the cells in reverse order and re-solves each from the current solutions of (i + 1, j)
//! and (i, j + 1) (clamped into the cell's tighter bounds: infeasible, but close), sweep 2
//! goes forward again from (i − 1, j) and (i, j − 1), and so on, until a sweep improves no
//! cell or K sweeps are done. A cell's solution is replaced only by a validated-feasible
//! one with a lower β; every sweep's trials are appended to the cell's trial list.
//!
//! Resumable: a cell records the last sweep that visited it (`sweep`), finished sweeps are
//! recorded in `sweeps.json` (cells visited, cells improved, largest and total relative
//! gain of β, wall time).

use super::multistart::{self, Executor};
use super::{cell_path, read_cell, CellResult, CellSpec, StudyConfig, TrialSummary};
use crate::error::{Error, Result};
use crate::report::output::write_json;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The record of one finished sweep (`sweeps.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepRecord {
    /// Sweep number, 1-based.
    pub sweep: usize,
    /// `backward` (from (i + 1, j), (i, j + 1)) or `forward` (from (i − 1, j), (i, j − 1)).
    pub direction: String,
    /// Cells visited.
    pub cells: usize,
    /// Cells whose β fell.
    pub improved: usize,
    /// Largest relative decrease of β of a cell, `(β_old − β_new)/β_old`.
    pub max_relative_gain: f64,
    /// Sum of the relative decreases.
    pub total_relative_gain: f64,
    /// Wall time of the sweep \[s\].
    pub wall_time_s: f64,
}

/// Relative decrease of β below which a sweep's solution does not count as an improvement.
const MIN_GAIN: f64 = 1e-9;

fn read_records(out: &Path) -> Vec<SweepRecord> {
    std::fs::read_to_string(out.join("sweeps.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or_default()
}

/// One sweep over a study's cells: what visiting a cell needs.
struct SweepPass<'a> {
    cfg: &'a StudyConfig,
    cells: &'a [CellSpec],
    out: &'a Path,
    executor: &'a Executor,
    /// Sweep number, 1-based.
    sweep: usize,
    /// From the looser neighbours (i + 1, j), (i, j + 1) (odd sweeps) or the tighter ones.
    backward: bool,
}

/// Run (or resume) the sweeps of `cfg` on the finished forward pass in `out`, the trials
/// run by `executor`; `progress` is called after each visited cell with (sweep, cells
/// visited, cells in the sweep, the cell's result, whether it improved). Returns every
/// finished sweep's record.
pub fn run_sweeps(
    cfg: &StudyConfig,
    out: &Path,
    executor: &Executor,
    mut progress: impl FnMut(usize, usize, usize, &CellResult, bool),
) -> Result<Vec<SweepRecord>> {
    let cells = cfg.cells()?;
    if cfg.study.sweeps() == 0 {
        return Ok(read_records(out));
    }
    if let Some(c) = cells.iter().find(|c| read_cell(out, &c.key).is_none()) {
        return Err(Error::invalid(
            "study.sweeps",
            format!("cell {} unfinished", c.key),
            "sweeps after a complete forward pass (run every shard first)",
        ));
    }
    let mut records = read_records(out);
    while records.len() < cfg.study.sweeps() {
        if records.last().is_some_and(|r| r.improved == 0) {
            break;
        }
        let sweep = records.len() + 1;
        let backward = sweep % 2 == 1;
        let started = std::time::Instant::now();
        let order: Vec<&CellSpec> = if backward {
            cells.iter().rev().collect()
        } else {
            cells.iter().collect()
        };
        let pass = SweepPass {
            cfg,
            cells: &cells,
            out,
            executor,
            sweep,
            backward,
        };
        let (mut improved, mut max_gain, mut total_gain) = (0, 0.0_f64, 0.0);
        for (n, cell) in order.iter().enumerate() {
            let mut result = read_cell(out, &cell.key).expect("checked above");
            if result.sweep >= sweep {
                progress(sweep, n + 1, order.len(), &result, false);
                continue;
            }
            let gain = pass.visit(cell, &mut result)?;
            result.sweep = sweep;
            write_json(&cell_path(out, &cell.key), &result)?;
            if gain > MIN_GAIN {
                improved += 1;
                max_gain = max_gain.max(gain);
                total_gain += gain;
            }
            progress(sweep, n + 1, order.len(), &result, gain > MIN_GAIN);
        }
        // cells visited before an interruption: count them from their sources
        records.push(SweepRecord {
            sweep,
            direction: if backward { "backward" } else { "forward" }.into(),
            cells: order.len(),
            improved: improved.max(count_improved(&cells, out, sweep)),
            max_relative_gain: max_gain,
            total_relative_gain: total_gain,
            wall_time_s: started.elapsed().as_secs_f64(),
        });
        write_json(&out.join("sweeps.json"), &records)?;
    }
    Ok(records)
}

/// Cells whose reported solution comes from sweep `sweep`.
fn count_improved(cells: &[CellSpec], out: &Path, sweep: usize) -> usize {
    let tag = format!("sweep {sweep} ");
    cells
        .iter()
        .filter_map(|c| read_cell(out, &c.key))
        .filter(|r| r.source.starts_with(&tag))
        .count()
}

impl SweepPass<'_> {
    /// Re-solve one cell from its sweep neighbours; returns the relative gain of β (0 if none).
    fn visit(&self, cell: &CellSpec, result: &mut CellResult) -> Result<f64> {
        let (cfg, cells, out, sweep, backward) =
            (self.cfg, self.cells, self.out, self.sweep, self.backward);
        let (i, j) = cell.index;
        let step = |d: usize| {
            if backward {
                d.checked_add(1)
            } else {
                d.checked_sub(1)
            }
        };
        let neighbours = [step(i).map(|a| (a, j)), step(j).map(|b| (i, b))];
        let chain = cell.problem.to_chain()?;
        let mut warm = Vec::new();
        let mut from = Vec::new();
        for index in neighbours.into_iter().flatten() {
            let Some(spec) = cells.iter().find(|c| c.index == index) else {
                continue;
            };
            if let Some(x) = read_cell(out, &spec.key).and_then(|r| r.x) {
                let other = spec.problem.to_chain()?;
                if other.layout() == chain.layout() {
                    warm.push(super::map_warm_start(
                        &other,
                        &x,
                        &chain,
                        &cell.problem,
                        &cell.key,
                    ));
                    from.push(spec.key.clone());
                }
            }
        }
        if warm.is_empty() {
            return Ok(0.0);
        }
        let key = format!("{}#sweep{sweep}", cell.key);
        let run = multistart::run_cell_on(
            self.executor,
            &chain,
            &cell.problem,
            &key,
            &warm,
            multistart::TrialPlan {
                trials: warm.len(),
                fresh: 0,
                stale: 0,
                screen: None,
            },
            &cfg.study.perturbation,
        )?;
        result.core_seconds = Some(result.core_seconds.unwrap_or(0.0) + run.core_seconds);
        let ms = run.multi_start;
        let offset = result.trials.len();
        for t in &ms.trials {
            let mut s = TrialSummary::from(t);
            s.trial += offset;
            result.trials.push(s);
        }
        result.feasible_trials += ms.trials.iter().filter(|t| t.is_feasible()).count();
        let Some(best) = ms.best_trial() else {
            return Ok(0.0);
        };
        match result.beta {
            Some(b) if best.beta >= b * (1.0 - MIN_GAIN) => Ok(0.0),
            old => {
                let gain = old.map_or(1.0, |b| (b - best.beta) / b);
                result.beta = Some(best.beta);
                result.source = format!(
                    "sweep {sweep} ({}) from {}",
                    if backward { "backward" } else { "forward" },
                    from[best.trial]
                );
                result.status = best.status.to_string();
                result.converged = Some(best.converged);
                result.max_violation = best.validation.as_ref().map(|v| v.max_violation);
                result.x = Some(best.x.clone());
                result.refresh_cross_model(&chain, &best.x)?;
                Ok(gain)
            }
        }
    }
}
