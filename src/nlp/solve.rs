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
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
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
    .with(
        "limited_memory_max_history",
        OptionValue::Int(cfg.lbfgs_history as i32),
    )
    .with("mu_strategy", OptionValue::Str(cfg.mu_strategy.clone()))
    .with(
        "acceptable_iter",
        OptionValue::Int(cfg.acceptable_iter as i32),
    )
    // IPOPT relaxes bounds by 1e-8 and projects x back onto them at the end, which moves
    // the mismatch of solutions with controls or speeds at a bound by ~1e-7: solve with the
    // exact bounds instead.
    .with("bound_relax_factor", OptionValue::Num(0.0))
    .with(
        "acceptable_constr_viol_tol",
        OptionValue::Num(cfg.acceptable_constr_viol_tol),
    )
    .with(
        "acceptable_obj_change_tol",
        OptionValue::Num(cfg.acceptable_obj_change_tol),
    )
}

/// Solve from `start` by proximal-point iteration (see [`super::problem`]): IPOPT solves
/// `min β + ρ R(x; x̄)` with `x̄` re-centred on each result, until β changes by less than
/// `solver.proximal_beta_tol` (relative) between two rounds or `solver.proximal_rounds` are
/// done; then validates independently. Iterations and time are summed over the rounds.
pub fn solve_from(
    chain: &Chain,
    start: Vec<f64>,
    trial: usize,
    solver: &SolverConfig,
    integ: &IntegratorConfig,
) -> Result<TrialOutcome> {
    let beta_slot = chain.layout().beta();
    let mut centre = start;
    let mut iterations = 0;
    let mut wall = 0.0;
    let mut failed = 0;
    let mut last_beta = f64::INFINITY;
    let mut options = ipopt_options(solver);
    let mut sol = None;
    for round in 0..solver.proximal_rounds.max(1) {
        let mut nlp = ChainNlp::new(chain, centre.clone(), solver.proximal_weight);
        let s = ipopt::solve(&mut nlp, &options)?;
        iterations += s.iterations;
        wall += s.wall_time.as_secs_f64();
        failed += nlp.failed_evaluations;
        let beta = s.x[beta_slot];
        let converged = s.status.is_success();
        let settled = (beta - last_beta).abs() <= solver.proximal_beta_tol * beta.abs().max(1e-6);
        last_beta = beta;
        centre = s.x.clone();
        sol = Some(s);
        if !converged || settled {
            break;
        }
        if round == 0 {
            // later rounds start next to the solution: a small barrier parameter
            options = options.with("mu_init", OptionValue::Num(1e-6));
        }
    }
    let sol = sol.expect("at least one round");
    let validation = validate(chain, &sol.x, integ.validation_tol, integ.feasibility_tol).ok();
    Ok(TrialOutcome {
        trial,
        status: sol.status.name().to_string(),
        converged: sol.status.is_success(),
        beta: sol.x[beta_slot],
        iterations,
        wall_time_s: wall,
        failed_evaluations: failed,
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
