//! Auditing a finished study: is every stored optimum a minimum?
//!
//! An optimiser's answer is an optimum only if it survives being re-solved from itself. For
//! each finished cell of a results folder (or a seeded sample of them) the audit
//!
//! 1. re-validates the stored decision vector `x*` by the independent tight-tolerance
//!    re-propagation ([`validate`]): every constraint and bound must hold to the cell's
//!    `integrator.feasibility_tol`;
//! 2. runs one minimum-β trial from `x*` with the study's own problem, solver and integrator
//!    settings (the same trial a study runs; in a child process when the binary set one up),
//!    and compares the validated-feasible objective it reaches, `f_re`, with the stored
//!    `f*`.
//!
//! A cell **falls** when `f* − f_re > tolerance` (absolute, default 10⁻⁶): the stored
//! point was not a minimum of its problem. It **passes** when it is feasible and does not
//! fall. Whether the re-solve itself met the minimum-β stop test (`converged`) is reported
//! beside the verdict: a re-solve that stops on its round cap without lowering β does not
//! make the stored point fall, but it is not called converged either.
//!
//! With [`AuditOptions::update`] (`sailcycler audit --update`) a cell that falls is
//! replaced by its re-solved point (validated feasible, lower objective), which is
//! audited again, up to [`MAX_UPDATES`] times; the cell file is rewritten atomically with
//! `source = "re-solved from the stored point"` and the re-solves appended to its trials.
//! Re-solves are deterministic for a given build, so the report of such a run is what a
//! plain audit of the updated folder finds.
//!
//! With [`AuditOptions::carry`] (`sailcycler audit --carry`, continuation grids only) the
//! audit is also the grid's monotone fixed point. Cell (i, j) of a continuation grid has
//! looser v∞ bounds than (i − 1, j) and (i, j − 1), the cells it depends on, so their points
//! are feasible in it and its minimum is at most theirs:
//!
//! ```text
//! β*(i, j) ≤ min(β*(i − 1, j), β*(i, j − 1)).
//! ```
//!
//! The cells are visited in waves of the dependency order (every cell after the cells it
//! depends on, cells of one wave in parallel). A cell whose stored objective is above a
//! tighter neighbour's — as the neighbour stands after its own audit — first takes that
//! neighbour's point (`source = "neighbour <key>"`); the cell is then audited with updates,
//! and a carried point is replaced by its re-solve whenever that is feasible and no higher,
//! so the cell reports a solve of its own problem. Because a cell is visited only after the
//! cells it depends on are final, one pass leaves every cell both audited and no higher than
//! its tighter neighbours.

use super::multistart::{self, Executor, TrialPlan};
use super::spec::StudyConfig;
use super::storage::{cell_path, read_cell, CellResult, TrialSummary};
use super::CellSpec;
use crate::chain::Chain;
use crate::error::{Error, Result};
use crate::nlp::solve::TrialOutcome;
use crate::nlp::validate::validate;
use crate::report::output::write_json;
use rand::seq::index::sample;
use rand::SeedableRng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::Path;

/// What to audit and how strictly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AuditOptions {
    /// Audit only this many finished cells, drawn without replacement with `seed`
    /// (`None`: every finished cell).
    pub sample: Option<usize>,
    /// Seed of the sample (ChaCha8).
    pub seed: u64,
    /// A cell falls when its objective drops by more than this (absolute).
    pub tolerance: f64,
    /// Cells re-solved at once (each re-solve is one trial; with child-process trials they
    /// run in parallel).
    pub jobs: usize,
    /// Replace a cell that falls by its re-solved point and audit that again.
    pub update: bool,
    /// Continuation grids: visit the cells in dependency order and carry a tighter
    /// neighbour's lower point into a cell before auditing it (implies `update`; not with
    /// `sample`). See the module documentation.
    pub carry: bool,
}

/// Re-solves of one cell by an updating audit before it is reported as falling still.
pub const MAX_UPDATES: usize = 6;

impl Default for AuditOptions {
    fn default() -> Self {
        Self {
            sample: None,
            seed: 0,
            tolerance: 1e-6,
            jobs: 1,
            update: false,
            carry: false,
        }
    }
}

impl AuditOptions {
    /// Refuse options outside their ranges, naming the field.
    pub fn validate(&self) -> Result<()> {
        if !(self.tolerance.is_finite() && self.tolerance >= 0.0) {
            return Err(Error::invalid(
                "--tolerance",
                self.tolerance,
                "a finite number >= 0",
            ));
        }
        if self.sample == Some(0) {
            return Err(Error::invalid("--sample", 0, "an integer >= 1"));
        }
        if !(1..=256).contains(&self.jobs) {
            return Err(Error::invalid("--jobs", self.jobs, "1 ..= 256"));
        }
        if let (true, Some(k)) = (self.carry, self.sample) {
            return Err(Error::invalid(
                "--sample",
                k,
                "absent with --carry (a carry visits every cell)",
            ));
        }
        Ok(())
    }
}

/// The verdict on one cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Feasible, and the re-solve did not lower the objective by more than the tolerance.
    Pass,
    /// The re-solve from the stored point found a feasible point lower by more than the
    /// tolerance: the stored point is not a minimum.
    Falls,
    /// The stored point fails the independent re-propagation.
    Infeasible,
}

/// The audit of one cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CellAudit {
    /// Cell key.
    pub key: String,
    /// The stored objective f* (β, or with separate sails their objective).
    pub stored: f64,
    /// Largest violation of the stored point in the independent re-propagation.
    pub stored_max_violation: f64,
    /// The validated-feasible objective the re-solve reached (`None`: no feasible point).
    pub resolved: Option<f64>,
    /// `stored − resolved` (positive: the re-solve went lower).
    pub drop: Option<f64>,
    /// Whether the re-solve met the minimum-β stop test.
    pub resolve_converged: bool,
    /// The re-solve's last IPOPT status.
    pub resolve_status: String,
    /// Iterations of the re-solve.
    pub iterations: usize,
    /// Wall time of the re-solve \[s\].
    pub wall_time_s: f64,
    /// The verdict.
    pub verdict: Verdict,
    /// Times an updating audit replaced the cell's solution by its re-solved point
    /// (`stored` is then the objective of the last replacement).
    #[serde(default)]
    pub updates: usize,
    /// The tighter neighbour whose lower point a carrying audit gave the cell before its
    /// re-solve (`None`: the cell kept its own point).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub carried_from: Option<String>,
}

/// The audit of a results folder (`audit.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AuditReport {
    /// The study's name.
    pub study: String,
    /// Cells of the study.
    pub cells: usize,
    /// Finished cells with a stored solution.
    pub with_solution: usize,
    /// The sample size, if a sample was audited.
    pub sample: Option<usize>,
    /// The sample's seed.
    pub seed: u64,
    /// The fall tolerance (absolute).
    pub tolerance: f64,
    /// Cells that pass.
    pub passed: usize,
    /// Cells that fall.
    pub fell: usize,
    /// Cells whose stored point fails the re-propagation.
    pub infeasible: usize,
    /// Cells an updating audit replaced (0 without `--update`).
    #[serde(default)]
    pub updated: usize,
    /// Cells a carrying audit gave a tighter neighbour's point (0 without `--carry`).
    #[serde(default)]
    pub carried: usize,
    /// Audited cells whose re-solve met the stop test.
    pub resolve_converged: usize,
    /// Sum of the re-solves' wall times \[s\] (core-seconds with one core a re-solve).
    pub core_seconds: f64,
    /// Every audited cell, in the study's cell order.
    pub audited: Vec<CellAudit>,
}

impl AuditReport {
    /// Every audited cell passes.
    pub fn all_pass(&self) -> bool {
        self.fell == 0 && self.infeasible == 0
    }

    /// The report as a Markdown table with a summary line.
    pub fn to_markdown(&self) -> String {
        use std::fmt::Write;
        let mut s = format!("# Audit of {}\n\n", self.study);
        let _ = writeln!(
            s,
            "{} of {} cells audited ({}), tolerance {:e} absolute: **{} pass, {} fall, {} \
             infeasible**, {} updated, {} carried from a tighter neighbour; {} re-solves met \
             the stop test; {:.0} core-seconds.\n",
            self.audited.len(),
            self.with_solution,
            self.sample
                .map_or("every stored solution".to_string(), |k| format!(
                    "a sample of {k}, seed {}",
                    self.seed
                )),
            self.tolerance,
            self.passed,
            self.fell,
            self.infeasible,
            self.updated,
            self.carried,
            self.resolve_converged,
            self.core_seconds
        );
        s.push_str(
            "| cell | stored | re-solved | drop | violation | re-solve | verdict | updates |\n",
        );
        s.push_str("|---|---|---|---|---|---|---|---|\n");
        for c in &self.audited {
            let _ = writeln!(
                s,
                "| {} | {:.8} | {} | {} | {:.1e} | {} ({} it.) | {:?} | {} |",
                c.key,
                c.stored,
                c.resolved.map_or("—".into(), |b| format!("{b:.8}")),
                c.drop.map_or("—".into(), |d| format!("{d:+.1e}")),
                c.stored_max_violation,
                if c.resolve_converged {
                    "converged"
                } else {
                    "not converged"
                },
                c.iterations,
                c.verdict,
                c.updates
            );
        }
        s
    }
}

/// Audit one cell's stored solution `x` (`chain` is the cell's chain; the re-solve run by
/// `executor`); also returns the re-solve's trial.
pub fn audit_cell(
    cfg: &StudyConfig,
    cell: &CellSpec,
    chain: &Chain,
    x: &[f64],
    tolerance: f64,
    executor: &Executor,
) -> Result<(CellAudit, TrialOutcome)> {
    if x.len() != chain.layout().len() {
        return Err(Error::invalid(
            format!("cells/{}.json: x", cell.key),
            format!("{} values", x.len()),
            format!("the {} variables of the cell's chain", chain.layout().len()),
        ));
    }
    let integ = &cell.problem.integrator;
    let check = validate(chain, x, integ.validation_tol, integ.feasibility_tol)?;
    let stored = chain.objective(x);
    let run = multistart::run_cell_on(
        executor,
        chain,
        &cell.problem,
        &format!("{}#audit", cell.key),
        &[x.to_vec()],
        TrialPlan {
            trials: 1,
            fresh: 0,
            stale: 0,
            screen: None,
        },
        &cfg.study.perturbation,
    )?;
    let trial =
        run.multi_start.trials.into_iter().next().ok_or_else(|| {
            Error::invalid(format!("cell {}", cell.key), "no trial", "one re-solve")
        })?;
    let resolved = trial.is_feasible().then_some(trial.beta);
    let drop = resolved.map(|r| stored - r);
    let verdict = if !check.feasible {
        Verdict::Infeasible
    } else if drop.is_some_and(|d| d > tolerance) {
        Verdict::Falls
    } else {
        Verdict::Pass
    };
    let audit = CellAudit {
        key: cell.key.clone(),
        stored,
        stored_max_violation: check.max_violation,
        resolved,
        drop,
        resolve_converged: trial.converged,
        resolve_status: trial.status.to_string(),
        iterations: trial.iterations,
        wall_time_s: trial.wall_time_s,
        verdict,
        updates: 0,
        carried_from: None,
    };
    Ok((audit, trial))
}

/// Audit the cell `r` of the folder `dir`; with `update`, replace it by its re-solved point
/// while it falls (at most [`MAX_UPDATES`] times) and write it back. A point carried from
/// the neighbour `carried_from` is replaced by its first re-solve whenever that is feasible
/// and no higher. Returns the audit and the cell as it stands afterwards.
fn audit_and_update(
    cfg: &StudyConfig,
    cell: &CellSpec,
    mut r: CellResult,
    dir: &Path,
    opts: &AuditOptions,
    executor: &Executor,
    carried_from: Option<String>,
) -> Result<(CellAudit, CellResult)> {
    let chain = cell.problem.to_chain()?;
    let mut core_seconds = 0.0;
    let mut updates = 0;
    let mut adopt = carried_from.is_some();
    loop {
        let x = r.x.as_deref().expect("cells with a stored solution");
        let (mut audit, trial) = audit_cell(cfg, cell, &chain, x, opts.tolerance, executor)?;
        core_seconds += audit.wall_time_s;
        let lower = audit.verdict == Verdict::Falls
            || (adopt && audit.verdict == Verdict::Pass && audit.drop.is_some_and(|d| d >= 0.0));
        adopt = false;
        if !(opts.update || opts.carry) || !lower || updates == MAX_UPDATES {
            audit.updates = updates;
            audit.wall_time_s = core_seconds;
            audit.carried_from = carried_from;
            return Ok((audit, r));
        }
        replace_by_resolve(&mut r, &chain, trial)?;
        write_json(&cell_path(dir, &cell.key), &r)?;
        updates += 1;
    }
}

/// Make the re-solve `trial` (validated feasible and lower) the cell's reported solution;
/// its source says whether the point it started from was a neighbour's.
fn replace_by_resolve(r: &mut CellResult, chain: &Chain, trial: TrialOutcome) -> Result<()> {
    let mut summary = TrialSummary::from(&trial);
    summary.trial = r.trials.len();
    r.trials.push(summary);
    r.beta = Some(trial.beta);
    r.source = match r.source.strip_prefix("neighbour ") {
        Some(key) => format!("re-solved from neighbour {key}"),
        None if r.source.starts_with("re-solved from neighbour ") => r.source.clone(),
        None => "re-solved from the stored point".into(),
    };
    r.status = trial.status.to_string();
    r.converged = Some(trial.converged);
    r.max_violation = trial.validation.as_ref().map(|v| v.max_violation);
    r.feasible_trials += 1;
    r.wall_time_s += trial.wall_time_s;
    r.core_seconds = Some(r.core_seconds.unwrap_or(0.0) + trial.wall_time_s);
    r.refresh_cross_model(chain, &trial.x)?;
    r.x = Some(trial.x);
    Ok(())
}

/// The carrying audit: the cells `todo` (in dependency order) in waves — a cell's wave is one
/// more than the latest wave of the cells it depends on —, each wave's cells in parallel;
/// before its audit a cell takes the lowest point of its audited tighter neighbours if that
/// is lower than its own ([`carry_from_neighbours`]). Returns the audits in `todo`'s order.
fn carry_in_waves<F>(todo: Vec<(CellSpec, CellResult)>, audit_one: &F) -> Result<Vec<CellAudit>>
where
    F: Fn(&CellSpec, CellResult, Option<String>) -> Result<(CellAudit, CellResult)> + Sync,
{
    let mut wave_of: HashMap<String, usize> = HashMap::new();
    let mut waves: Vec<Vec<(usize, CellSpec, CellResult)>> = Vec::new();
    for (order, (cell, r)) in todo.into_iter().enumerate() {
        let w = cell
            .deps
            .iter()
            .filter_map(|d| wave_of.get(d).map(|w| w + 1))
            .max()
            .unwrap_or(0);
        wave_of.insert(cell.key.clone(), w);
        if waves.len() <= w {
            waves.resize_with(w + 1, Vec::new);
        }
        waves[w].push((order, cell, r));
    }
    let mut done: HashMap<String, CellResult> = HashMap::new();
    let mut audited: Vec<(usize, CellAudit)> = Vec::new();
    for wave in waves {
        let results = wave
            .into_par_iter()
            .map(|(order, cell, r)| {
                let (r, from) = carry_from_neighbours(&cell, r, &done)?;
                if r.x.is_none() {
                    return Ok(None);
                }
                audit_one(&cell, r, from).map(|(a, r)| Some((order, a, r)))
            })
            .collect::<Result<Vec<_>>>()?;
        for (order, a, r) in results.into_iter().flatten() {
            done.insert(a.key.clone(), r);
            audited.push((order, a));
        }
    }
    audited.sort_by_key(|(order, _)| *order);
    Ok(audited.into_iter().map(|(_, a)| a).collect())
}

/// The cell `r` with the point of the lowest of its tighter neighbours in `done` (the cells
/// it depends on, as audited) when that is lower than its own stored objective (relative
/// margin 10⁻⁹, as the study's monotonicity count), and that neighbour's key; else `r`
/// unchanged. The neighbour's point is feasible in the looser cell by construction; it is
/// re-validated by the audit that follows.
fn carry_from_neighbours(
    cell: &CellSpec,
    mut r: CellResult,
    done: &HashMap<String, CellResult>,
) -> Result<(CellResult, Option<String>)> {
    let own = r.beta.filter(|_| r.x.is_some()).unwrap_or(f64::INFINITY);
    let best = cell
        .deps
        .iter()
        .filter_map(|d| done.get(d))
        .filter_map(|n| Some((n, n.beta?, n.x.as_ref()?)))
        .filter(|(_, b, _)| *b < own * (1.0 - 1e-9) - 1e-12)
        .min_by(|a, b| a.1.total_cmp(&b.1));
    let Some((n, beta, x)) = best else {
        return Ok((r, None));
    };
    let chain = cell.problem.to_chain()?;
    if x.len() != chain.layout().len() {
        return Ok((r, None));
    }
    r.beta = Some(beta);
    r.x = Some(x.clone());
    r.source = format!("neighbour {}", n.key);
    r.status = "neighbour solution".into();
    r.converged = Some(false);
    r.max_violation = n.max_violation;
    r.refresh_cross_model(&chain, x)?;
    Ok((r, Some(n.key.clone())))
}

/// The cells to audit: (cells of the study, cells with a stored solution, the cells picked
/// with their stored results).
struct Selection {
    cells: usize,
    with_solution: usize,
    picked: Vec<(CellSpec, CellResult)>,
}

/// The cells of `cfg` with a stored solution in `dir`, or the seeded sample of them.
fn cells_to_audit(cfg: &StudyConfig, dir: &Path, opts: &AuditOptions) -> Result<Selection> {
    let cells = cfg.cells()?;
    let total = cells.len();
    let mut stored: Vec<(CellSpec, CellResult)> = Vec::new();
    for cell in cells {
        if let Some(r) = read_cell(dir, &cell.key) {
            super::check_fingerprint(&cell, &r, dir)?;
            // a carrying audit also visits cells without a solution (a neighbour may give one)
            if r.x.is_some() || opts.carry {
                stored.push((cell, r));
            }
        }
    }
    let with_solution = stored.iter().filter(|(_, r)| r.x.is_some()).count();
    if let Some(k) = opts.sample.filter(|&k| k < stored.len()) {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(opts.seed);
        let mut picked = sample(&mut rng, stored.len(), k).into_vec();
        picked.sort_unstable();
        let mut all: Vec<Option<(CellSpec, CellResult)>> = stored.into_iter().map(Some).collect();
        stored = picked.into_iter().filter_map(|i| all[i].take()).collect();
    }
    Ok(Selection {
        cells: total,
        with_solution,
        picked: stored,
    })
}

/// Audit the results folder `dir` of the study `cfg` (the folder's own `study.toml`), the
/// re-solves run by `executor`; `progress` is called after each cell with (cells done,
/// cells to audit, the audit).
pub fn audit_study(
    cfg: &StudyConfig,
    dir: &Path,
    opts: &AuditOptions,
    executor: &Executor,
    progress: impl Fn(usize, usize, &CellAudit) + Sync,
) -> Result<AuditReport> {
    opts.validate()?;
    if opts.carry && !matches!(cfg.study.kind, super::StudyKind::Continuation { .. }) {
        return Err(Error::invalid(
            "--carry",
            format!("a study of kind \"{}\"", cfg.study.kind.name()),
            "a continuation grid (kind = \"continuation\")",
        ));
    }
    let Selection {
        cells,
        with_solution,
        picked: todo,
    } = cells_to_audit(cfg, dir, opts)?;
    let n = todo.len();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.jobs)
        .build()
        .map_err(|e| Error::invalid("--jobs", opts.jobs, e.to_string()))?;
    let audit_one = |cell: &CellSpec, r: CellResult, carried_from: Option<String>| {
        let (a, r) = audit_and_update(cfg, cell, r, dir, opts, executor, carried_from)?;
        let k = done.fetch_add(1, std::sync::atomic::Ordering::SeqCst) + 1;
        progress(k, n, &a);
        Ok((a, r))
    };
    let audited: Vec<CellAudit> = if opts.carry {
        pool.install(|| carry_in_waves(todo, &audit_one))?
    } else {
        pool.install(|| {
            todo.into_par_iter()
                .map(|(cell, r)| audit_one(&cell, r, None).map(|(a, _)| a))
                .collect::<Result<Vec<_>>>()
        })?
    };
    let count = |v: Verdict| audited.iter().filter(|a| a.verdict == v).count();
    Ok(AuditReport {
        study: cfg.study.name.clone(),
        cells,
        with_solution,
        sample: opts.sample,
        seed: opts.seed,
        tolerance: opts.tolerance,
        passed: count(Verdict::Pass),
        fell: count(Verdict::Falls),
        infeasible: count(Verdict::Infeasible),
        updated: audited.iter().filter(|a| a.updates > 0).count(),
        carried: audited.iter().filter(|a| a.carried_from.is_some()).count(),
        resolve_converged: audited.iter().filter(|a| a.resolve_converged).count(),
        core_seconds: audited.iter().map(|a| a.wall_time_s).sum(),
        audited,
    })
}
