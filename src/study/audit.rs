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

use super::multistart::{self, Executor, TrialPlan};
use super::spec::StudyConfig;
use super::storage::{cell_path, read_cell, CellResult, TrialSummary};
use super::CellSpec;
use crate::chain::Chain;
use crate::error::{Error, Result};
use crate::mit::compare::CrossModel;
use crate::nlp::solve::TrialOutcome;
use crate::nlp::validate::validate;
use crate::report::output::write_json;
use rand::seq::index::sample;
use rand::SeedableRng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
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
             infeasible**, {} updated; {} re-solves met the stop test; {:.0} core-seconds.\n",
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
    };
    Ok((audit, trial))
}

/// Audit the cell `r` of the folder `dir`; with `update`, replace it by its re-solved point
/// while it falls (at most [`MAX_UPDATES`] times) and write it back.
fn audit_and_update(
    cfg: &StudyConfig,
    cell: &CellSpec,
    mut r: CellResult,
    dir: &Path,
    opts: &AuditOptions,
    executor: &Executor,
) -> Result<CellAudit> {
    let chain = cell.problem.to_chain()?;
    let mut core_seconds = 0.0;
    let mut updates = 0;
    loop {
        let x = r.x.as_deref().expect("cells with a stored solution");
        let (mut audit, trial) = audit_cell(cfg, cell, &chain, x, opts.tolerance, executor)?;
        core_seconds += audit.wall_time_s;
        if !opts.update || audit.verdict != Verdict::Falls || updates == MAX_UPDATES {
            audit.updates = updates;
            audit.wall_time_s = core_seconds;
            return Ok(audit);
        }
        replace_by_resolve(&mut r, &chain, trial)?;
        write_json(&cell_path(dir, &cell.key), &r)?;
        updates += 1;
    }
}

/// Make the re-solve `trial` (validated feasible and lower) the cell's reported solution.
fn replace_by_resolve(r: &mut CellResult, chain: &Chain, trial: TrialOutcome) -> Result<()> {
    let mut summary = TrialSummary::from(&trial);
    summary.trial = r.trials.len();
    r.trials.push(summary);
    r.beta = Some(trial.beta);
    r.source = "re-solved from the stored point".into();
    r.status = trial.status.to_string();
    r.converged = Some(trial.converged);
    r.max_violation = trial.validation.as_ref().map(|v| v.max_violation);
    r.feasible_trials += 1;
    r.wall_time_s += trial.wall_time_s;
    if let Some(cm) = &r.cross_model {
        let mit_dv = chain.system.units().kms_to_nd(cm.mit_dv_m_s / 1000.0);
        r.cross_model = Some(CrossModel::new(chain, &trial.x, mit_dv)?);
    }
    r.x = Some(trial.x);
    Ok(())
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
            if r.x.is_some() {
                stored.push((cell, r));
            }
        }
    }
    let with_solution = stored.len();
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
    let audited: Vec<CellAudit> = pool.install(|| {
        todo.par_iter()
            .map(|(cell, r)| {
                let a = audit_and_update(cfg, cell, r.clone(), dir, opts, executor)?;
                let k = done.fetch_add(1, std::sync::atomic::Ordering::SeqCst) + 1;
                progress(k, n, &a);
                Ok(a)
            })
            .collect::<Result<Vec<_>>>()
    })?;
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
        resolve_converged: audited.iter().filter(|a| a.resolve_converged).count(),
        core_seconds: audited.iter().map(|a| a.wall_time_s).sum(),
        audited,
    })
}
