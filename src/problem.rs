//! The front door for Rust users: a [`Problem`] (from a TOML file, a string or a
//! [`ProblemConfig`] built in code) → [`Problem::solve`] with [`SolveOptions`] → a
//! [`Solution`].
//!
//! `solve` is the seeded multi-start of `sailcycler solve`: trial 0 from the warm start (or a
//! seeded default guess), the others from seeded perturbations of it; every trial is a
//! minimum-β iteration of proximal IPOPT rounds ([`crate::nlp::solve`]) whose point is
//! re-checked by the independent tight-tolerance validation; the solution is the lowest-β
//! validated-feasible trial. No process-wide state is read: where the trials run is
//! [`SolveOptions::executor`].
//!
//! ```
//! use sailcycler::{Problem, SolveOptions};
//!
//! let problem = Problem::from_toml(
//!     r#"system = "simple"
//!        sequence = ["Earth", "Earth", "Earth", "Earth"]
//!        n_seg = 4
//!        cut = 0.5
//!        t_max = { orbital_periods = 1 }
//!        [vinf.Earth]
//!        lower_km_s = 1.0"#,
//! )?;
//! let solution = problem.solve(&SolveOptions { trials: Some(1), ..SolveOptions::default() })?;
//! assert!(solution.beta() > 0.0 && solution.beta() < 0.2);
//! assert!(solution.validation().is_some_and(|v| v.feasible));
//! let json = solution.to_json()?;
//! assert!(json.contains("\"area_to_mass_m2_kg\""));
//! # Ok::<(), sailcycler::Error>(())
//! ```

use crate::chain::Chain;
use crate::config::{ProblemConfig, WarmStart};
use crate::error::{Error, Result};
use crate::nlp::multistart::{multi_start_on, Executor, TrialEvent};
use crate::nlp::solve::{MultiStart, SolveStatus, StopReason, TrialOutcome};
use crate::nlp::validate::Validation;
use crate::nlp::warm_start;
use crate::report::solution::SolutionReport;
use std::path::Path;
use std::sync::Arc;

/// A validated minimum-β problem: its configuration and the chain it defines.
#[derive(Debug)]
pub struct Problem {
    config: ProblemConfig,
    chain: Chain,
}

impl Problem {
    /// The problem of a TOML text (the schema of [`crate::config`]); every field is
    /// validated, an error names the field, the value and the allowed range.
    pub fn from_toml(text: &str) -> Result<Self> {
        Self::from_config(ProblemConfig::from_toml(text)?)
    }

    /// The problem of a TOML file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.into(),
            source,
        })?;
        Self::from_toml(&text)
    }

    /// The problem of a configuration built in code.
    pub fn from_config(config: ProblemConfig) -> Result<Self> {
        let chain = config.to_chain()?;
        Ok(Self { config, chain })
    }

    /// The configuration.
    pub fn config(&self) -> &ProblemConfig {
        &self.config
    }

    /// The flyby chain (constraints, Jacobian, Hessian of the Lagrangian, layout).
    pub fn chain(&self) -> &Chain {
        &self.chain
    }

    /// Solve by the seeded multi-start; an error when no trial is validated feasible
    /// ([`Error::NoFeasibleTrial`], naming every trial's status). The options' overrides
    /// pass the same range checks as the file's fields, before any solve starts.
    pub fn solve(&self, opts: &SolveOptions) -> Result<Solution> {
        let mut cfg = self.config.clone();
        if let Some(t) = opts.trials {
            cfg.guess.trials = t;
        }
        if let Some(s) = opts.seed {
            cfg.guess.seed = s;
        }
        if let Some(w) = &opts.warm_start {
            cfg.guess.warm_start = w.clone();
        }
        opts.tolerances.apply(&mut cfg);
        let chain = cfg.to_chain()?;
        let warm = warm_start::start(&chain, &cfg.guess.warm_start)?;
        let observe = |e: &TrialEvent| {
            if let Some(p) = &opts.progress {
                p(e)
            }
        };
        let ms = multi_start_on(&opts.executor, &chain, &cfg, warm.as_deref(), &observe)?;
        let Some(best) = ms.best else {
            let statuses: Vec<String> = ms.trials.iter().map(|t| t.status.to_string()).collect();
            return Err(Error::NoFeasibleTrial {
                statuses: statuses.join(", "),
            });
        };
        let report = SolutionReport::new(&chain, &cfg, &ms, best);
        Ok(Solution {
            report,
            multi_start: ms,
            best,
        })
    }
}

/// Overrides of a problem's stopping and feasibility tolerances for one solve (each `None`:
/// the problem file's value).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SolveTolerances {
    /// IPOPT's convergence tolerance on the scaled KKT error (`solver.tol`).
    pub kkt: Option<f64>,
    /// IPOPT's constraint violation tolerance, non-dimensional (`solver.constr_viol_tol`).
    pub constraint_violation: Option<f64>,
    /// Relative change of β over a round at ρ ≤ ρ_min below which the minimum-β iteration
    /// has converged (`solver.proximal_beta_tol`).
    pub beta_change: Option<f64>,
    /// Relative and absolute tolerance of the integrator inside the solver
    /// (`integrator.tol`).
    pub integrator: Option<f64>,
    /// Largest violation, non-dimensional, at which the independent re-propagation still
    /// calls a point feasible (`integrator.feasibility_tol`).
    pub feasibility: Option<f64>,
}

impl SolveTolerances {
    /// Write the overrides into `cfg`.
    fn apply(&self, cfg: &mut ProblemConfig) {
        let set = |field: &mut f64, v: Option<f64>| {
            if let Some(v) = v {
                *field = v;
            }
        };
        set(&mut cfg.solver.tol, self.kkt);
        set(&mut cfg.solver.constr_viol_tol, self.constraint_violation);
        set(&mut cfg.solver.proximal_beta_tol, self.beta_change);
        set(&mut cfg.integrator.tol, self.integrator);
        set(&mut cfg.integrator.feasibility_tol, self.feasibility);
    }
}

/// What [`SolveOptions::progress`] is called with after every solve of a trial.
pub type Progress = dyn Fn(&TrialEvent) + Send + Sync;

/// How [`Problem::solve`] runs: overrides of the problem's `guess` section and tolerances,
/// the executor, and an observer of the trials.
#[derive(Clone, Default)]
pub struct SolveOptions {
    /// Number of trials (`guess.trials` when `None`).
    pub trials: Option<usize>,
    /// Seed of the multi-start (`guess.seed` when `None`).
    pub seed: Option<u64>,
    /// Starting point of trial 0 (`guess.warm_start` when `None`).
    pub warm_start: Option<WarmStart>,
    /// Overrides of the stopping and feasibility tolerances.
    pub tolerances: SolveTolerances,
    /// Where the trials run (threads of this process by default).
    pub executor: Executor,
    /// Called after every screening solve and every full solve of a trial, from the thread
    /// that ran it, as the solves finish (`None`: nothing is called).
    pub progress: Option<Arc<Progress>>,
}

impl std::fmt::Debug for SolveOptions {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SolveOptions")
            .field("trials", &self.trials)
            .field("seed", &self.seed)
            .field("warm_start", &self.warm_start)
            .field("tolerances", &self.tolerances)
            .field("executor", &self.executor)
            .field(
                "progress",
                &self.progress.as_ref().map(|_| "Fn(&TrialEvent)"),
            )
            .finish()
    }
}

/// The outcome of [`Problem::solve`]: the report written as `solution.json` and every trial.
#[derive(Debug, Clone)]
pub struct Solution {
    /// `solution.json`: β, the sail it needs, every encounter, leg and segment in named
    /// units, the validation, the solver's record, the configuration.
    pub report: SolutionReport,
    /// Every trial's outcome, by index.
    pub multi_start: MultiStart,
    /// Index of the reported (lowest-β validated-feasible) trial.
    pub best: usize,
}

impl Solution {
    /// The reported trial.
    pub fn trial(&self) -> &TrialOutcome {
        &self.multi_start.trials[self.best]
    }

    /// The minimised value: β, or with separate sails their objective.
    pub fn beta(&self) -> f64 {
        self.trial().beta
    }

    /// Whether the reported trial passed the minimum-β stop test.
    pub fn converged(&self) -> bool {
        self.trial().converged
    }

    /// Which solve produced the reported point: IPOPT's status of its round, or the start.
    pub fn status(&self) -> &SolveStatus {
        &self.trial().status
    }

    /// Why the reported trial stopped.
    pub fn stop(&self) -> StopReason {
        self.trial().stop
    }

    /// The decision vector (non-dimensional; layout in [`crate::chain::layout`]).
    pub fn x(&self) -> &[f64] {
        &self.trial().x
    }

    /// The independent re-validation of the reported point.
    pub fn validation(&self) -> Option<&Validation> {
        self.trial().validation.as_ref()
    }

    /// `solution.json` as text.
    pub fn to_json(&self) -> Result<String> {
        serde_json::to_string_pretty(&self.report).map_err(|e| {
            Error::invalid("solution", "the report", format!("serialisable JSON ({e})"))
        })
    }
}
