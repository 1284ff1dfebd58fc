//! Multi-start solve of a transfer and its independent validation (docs/transfer.md).
//!
//! Trial `k` starts from a point drawn uniformly within the variable bounds by a ChaCha8
//! generator seeded with `(seed, k)` (cones in `[−π/2 + 10⁻³, π/2 − 10⁻³]`, clocks in
//! `[0, 2π]`, the time of flight in its bounds; logits, phases at 0; β at c_sail or 0.1 β_max),
//! runs IPOPT, projects the final point onto the bounds and validates it: the mismatch is
//! re-evaluated from the decision vector alone by a fresh state-only propagation at the
//! tight validation tolerance; the transfer is feasible when `max |mc_i| ≤ feasibility_tol`.
//! As a diagnostic, the start is also propagated purely forward through every segment and
//! its miss at the target state reported.
//!
//! A drawn start whose leg cannot be propagated (a random steering can drive the spacecraft
//! into the Sun, where the integrator's step size underflows) is no start for IPOPT, which
//! stops at once on it: it is redrawn from the next generator of the same seed, up to
//! [`MAX_REDRAWS`] times, and the trial records how often (`redraws`).

use super::nlp::{TransferNlp, TransferProblem};
use crate::error::Result;
use crate::leg::{mismatch, LegShape};
use crate::nlp::ipopt::{self, IpoptOptions};
use crate::propagate::Tolerances;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Outcome of the independent validation of one point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TransferValidation {
    /// Integrator tolerance of the re-propagation.
    pub integrator_tol: f64,
    /// `max_i |mc_i|` of the forward–backward mismatch (non-dimensional).
    pub max_mismatch: f64,
    /// `|Δr|` of the pure-forward propagation at the target (non-dimensional).
    pub forward_position_miss: f64,
    /// `|Δv|` of the pure-forward propagation at the target (non-dimensional).
    pub forward_velocity_miss: f64,
    /// The feasibility threshold.
    pub feasibility_tol: f64,
    /// `max_mismatch ≤ feasibility_tol`.
    pub feasible: bool,
}

/// One trial of the multi-start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Trial {
    /// Trial index.
    pub trial: usize,
    /// IPOPT's return status.
    pub status: String,
    /// IPOPT iterations.
    pub iterations: usize,
    /// Wall time of the IPOPT solve \[s\].
    pub wall_s: f64,
    /// Objective at the final point (T or β).
    pub objective: f64,
    /// Validation of the final point (absent when the re-propagation failed).
    pub validation: Option<TransferValidation>,
    /// Final decision vector (projected on the bounds).
    pub y: Vec<f64>,
    /// Starts drawn and refused before this one because their leg could not be propagated.
    #[serde(default)]
    pub redraws: usize,
}

impl Trial {
    /// Validated feasible.
    pub fn feasible(&self) -> bool {
        self.validation.as_ref().is_some_and(|v| v.feasible)
    }
}

/// All trials of a solve and the best feasible one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MultiStart {
    /// Every trial in order.
    pub trials: Vec<Trial>,
    /// Index of the feasible trial with the lowest objective.
    pub best: Option<usize>,
}

/// Redraws of a trial's start before the last draw is used as it is.
pub const MAX_REDRAWS: usize = 100;

/// The starting point of trial `k`: the first draw ([`random_start_draw`] 0) at which the
/// leg can be propagated, and the number of draws refused before it (after
/// [`MAX_REDRAWS`] refusals the last draw is used, and IPOPT reports the failure).
pub fn trial_start(problem: &TransferProblem, seed: u64, k: usize) -> (Vec<f64>, usize) {
    let tol = Tolerances::new(problem.settings.integrator_tol);
    let mut draw = 0;
    loop {
        let y = random_start_draw(problem, seed, k, draw);
        let usable = y.iter().all(|v| v.is_finite())
            && mismatch(&problem.shape, &problem.point(&y).input(), &tol)
                .is_ok_and(|m| m.iter().all(|v| v.is_finite()));
        if usable || draw == MAX_REDRAWS {
            return (y, draw);
        }
        draw += 1;
    }
}

/// The first draw of trial `k`'s starting point ([`random_start_draw`] 0).
pub fn random_start(problem: &TransferProblem, seed: u64, k: usize) -> Vec<f64> {
    random_start_draw(problem, seed, k, 0)
}

/// Draw `draw` of trial `k`'s starting point: uniform within the bounds, from a ChaCha8
/// generator seeded with `(seed, k, draw)` (draw 0 from `(seed, k)` alone).
pub fn random_start_draw(problem: &TransferProblem, seed: u64, k: usize, draw: usize) -> Vec<f64> {
    let stream = seed
        ^ (k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ (draw as u64).wrapping_mul(0xD1B5_4A32_D192_ED03);
    let mut rng = ChaCha8Rng::seed_from_u64(stream);
    let (lo, hi) = problem.bounds();
    let l = problem.layout();
    let mut y: Vec<f64> = lo
        .iter()
        .zip(&hi)
        .map(|(a, b)| if a < b { rng.random_range(*a..=*b) } else { *a })
        .collect();
    for j in 0..l.logits {
        y[l.logit(j)] = 0.0;
    }
    if let Some(b) = l.beta {
        y[b] = problem.c_sail.unwrap_or(0.1 * problem.c_sail_max);
    }
    for s in [l.start_phase, l.target_phase].into_iter().flatten() {
        y[s] = 0.0;
    }
    y
}

/// Validate `y` by an independent tight re-propagation.
pub fn validate(problem: &TransferProblem, y: &[f64]) -> Result<TransferValidation> {
    let s = &problem.settings;
    let tol = Tolerances::new(s.validation_tol);
    let mc = problem.mismatch_at(y, &tol)?;
    let p = problem.point(y);
    let forward = LegShape {
        n_seg: problem.shape.n_seg,
        cut: 1.0,
    };
    let miss = mismatch(&forward, &p.input(), &tol)?;
    let max_mismatch = mc.amax();
    Ok(TransferValidation {
        integrator_tol: s.validation_tol,
        max_mismatch,
        forward_position_miss: miss.fixed_rows::<3>(0).norm(),
        forward_velocity_miss: miss.fixed_rows::<3>(3).norm(),
        feasibility_tol: s.feasibility_tol,
        feasible: max_mismatch <= s.feasibility_tol,
    })
}

/// Run one IPOPT solve from `start` and validate its final point.
pub fn run_trial(problem: &TransferProblem, k: usize, start: Vec<f64>) -> Result<Trial> {
    run_trial_redrawn(problem, k, start, 0)
}

/// [`run_trial`] of a start drawn after `redraws` refused ones.
fn run_trial_redrawn(
    problem: &TransferProblem,
    k: usize,
    start: Vec<f64>,
    redraws: usize,
) -> Result<Trial> {
    let s = &problem.settings;
    let mut nlp = TransferNlp::new(problem, start, s.integrator_tol);
    // IPOPT's own test is on the scaled problem (`tol`) with a loose absolute violation
    // limit (`constr_viol_tol` = 1e-4): require 1 % of the feasibility threshold unscaled
    let options = IpoptOptions {
        tol: s.tol,
        max_iter: s.max_iter,
        ..IpoptOptions::default()
    }
    .with("constr_viol_tol", 0.01 * s.feasibility_tol);
    let sol = ipopt::solve(&mut nlp, &options)?;
    let (lo, hi) = problem.bounds();
    let y: Vec<f64> = sol
        .x
        .iter()
        .zip(lo.iter().zip(&hi))
        .map(|(v, (a, b))| v.clamp(*a, *b))
        .collect();
    let validation = if y.iter().all(|v| v.is_finite()) {
        validate(problem, &y).ok()
    } else {
        None
    };
    Ok(Trial {
        trial: k,
        status: sol.status.name().to_owned(),
        iterations: sol.iterations,
        wall_s: sol.wall_time.as_secs_f64(),
        objective: y[problem.objective_slot()],
        validation,
        y,
        redraws,
    })
}

/// Seeded multi-start: `settings.trials` random starts ([`trial_start`]), each solved and
/// validated.
pub fn solve(problem: &TransferProblem) -> Result<MultiStart> {
    let s = &problem.settings;
    let mut trials = Vec::with_capacity(s.trials);
    for k in 0..s.trials {
        let (start, redraws) = trial_start(problem, s.seed, k);
        trials.push(run_trial_redrawn(problem, k, start, redraws)?);
    }
    let best = trials
        .iter()
        .filter(|t| t.feasible())
        .min_by(|a, b| a.objective.total_cmp(&b.objective))
        .map(|t| t.trial);
    Ok(MultiStart { trials, best })
}
