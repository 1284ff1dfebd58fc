//! Solving a chain: one IPOPT solve from a starting point, followed by the independent
//! validation; and a seeded multi-start over several trials run in parallel (rayon).

use super::guess::default_guess;
use super::ipopt::{self, IpoptOptions, OptionValue};
use super::problem::ChainNlp;
use super::validate::{validate, Validation};
use crate::chain::Chain;
use crate::config::{IntegratorConfig, ProblemConfig, SolverConfig};
use crate::error::Result;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::Serialize;

/// Outcome of one trial.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrialOutcome {
    /// Trial index.
    pub trial: usize,
    /// IPOPT's return status, e.g. `Solve_Succeeded`.
    pub status: String,
    /// Whether IPOPT reported success (succeeded or acceptable level).
    pub converged: bool,
    /// β at the end of the solve.
    pub beta: f64,
    /// IPOPT iterations.
    pub iterations: usize,
    /// Wall time of the solve [s].
    pub wall_time_s: f64,
    /// Constraint evaluations that failed inside the solve.
    pub failed_evaluations: usize,
    /// Independent validation (None if the re-propagation itself failed).
    pub validation: Option<Validation>,
    /// Final decision vector (non-dimensional).
    #[serde(skip)]
    pub x: Vec<f64>,
}

impl TrialOutcome {
    /// Converged and validated.
    pub fn is_feasible(&self) -> bool {
        self.converged && self.validation.as_ref().is_some_and(|v| v.feasible)
    }
}

/// IPOPT options of a [`SolverConfig`].
pub fn ipopt_options(cfg: &SolverConfig) -> IpoptOptions {
    IpoptOptions {
        tol: cfg.tol,
        acceptable_tol: cfg.acceptable_tol,
        max_iter: cfg.max_iter,
        print_level: cfg.print_level,
        max_cpu_time: cfg.max_cpu_time,
        nlp_scaling_method: cfg.scaling.clone(),
        ..IpoptOptions::default()
    }
    .with("constr_viol_tol", OptionValue::Num(cfg.constr_viol_tol))
    .with("limited_memory_max_history", OptionValue::Int(cfg.lbfgs_history as i32))
    .with("mu_strategy", OptionValue::Str(cfg.mu_strategy.clone()))
    .with("acceptable_iter", OptionValue::Int(cfg.acceptable_iter as i32))
    .with("acceptable_constr_viol_tol", OptionValue::Num(cfg.constr_viol_tol))
}

/// Solve from `start`, then validate independently.
pub fn solve_from(chain: &Chain, start: Vec<f64>, trial: usize, solver: &SolverConfig, integ: &IntegratorConfig) -> Result<TrialOutcome> {
    let mut nlp = ChainNlp::new(chain, start, solver.regularization);
    let sol = ipopt::solve(&mut nlp, &ipopt_options(solver))?;
    let validation = validate(chain, &sol.x, integ.validation_tol, integ.feasibility_tol).ok();
    Ok(TrialOutcome {
        trial,
        status: sol.status.name().to_string(),
        converged: sol.status.is_success(),
        beta: sol.x[chain.layout().beta()],
        iterations: sol.iterations,
        wall_time_s: sol.wall_time.as_secs_f64(),
        failed_evaluations: nlp.failed_evaluations,
        validation,
        x: sol.x,
    })
}

/// Result of a multi-start.
#[derive(Debug, Clone, Serialize)]
pub struct MultiStart {
    /// Index (into `trials`) of the best validated-feasible trial (lowest β).
    pub best: Option<usize>,
    /// Every trial.
    pub trials: Vec<TrialOutcome>,
}

impl MultiStart {
    /// Pick the best feasible trial.
    pub fn from_trials(trials: Vec<TrialOutcome>) -> Self {
        let best = trials
            .iter()
            .enumerate()
            .filter(|(_, t)| t.is_feasible())
            .min_by(|a, b| a.1.beta.total_cmp(&b.1.beta).then(a.0.cmp(&b.0)))
            .map(|(i, _)| i);
        Self { best, trials }
    }
    /// The best trial, if any.
    pub fn best_trial(&self) -> Option<&TrialOutcome> {
        self.best.map(|i| &self.trials[i])
    }
}

/// Multi-start from the default guess: trial `i` uses the seed `cfg.guess.seed + i`.
pub fn multi_start_default(chain: &Chain, cfg: &ProblemConfig) -> Result<MultiStart> {
    let trials = (0..cfg.guess.trials)
        .into_par_iter()
        .map(|i| {
            let mut rng = ChaCha8Rng::seed_from_u64(cfg.guess.seed.wrapping_add(i as u64));
            let start = default_guess(chain, &cfg.guess, &mut rng);
            solve_from(chain, start, i, &cfg.solver, &cfg.integrator)
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(MultiStart::from_trials(trials))
}
