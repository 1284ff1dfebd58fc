//! The multi-start engine of the studies (issue: cycler studies, item 1).
//!
//! A cell's trials are: every warm start given (e.g. the best solutions of neighbouring
//! cells, mapped into this cell's layout), then seeded perturbations of them, or — without
//! warm starts — seeded default guesses, up to `trials` in all. Trials run in parallel over
//! the machine's cores (rayon). The winner is the lowest β among the *validated-feasible*
//! trials; every trial's outcome is kept.
//!
//! Seeds: trial `i` of the cell with key `k` draws from `ChaCha8(seed ⊕ fnv1a(k) ⊕ i)`,
//! so a cell's result does not depend on which shard or in which order it runs.

use crate::chain::Chain;
use crate::config::ProblemConfig;
use crate::error::Result;
use crate::nlp::guess::{default_guess, perturb, PerturbationSizes};
use crate::nlp::solve::{solve_from, MultiStart};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

/// FNV-1a hash of a cell key (stable across platforms and runs).
pub fn key_hash(key: &str) -> u64 {
    key.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

/// The seeded generator of trial `trial` of cell `key`.
pub fn trial_rng(seed: u64, key: &str, trial: usize) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(
        seed ^ key_hash(key) ^ (trial as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15),
    )
}

/// Starting points of the trials of one cell: `trials` from the warm starts (seeded
/// default guesses without any), then `fresh` more from seeded default guesses.
pub fn trial_starts(
    chain: &Chain,
    cfg: &ProblemConfig,
    key: &str,
    warm: &[Vec<f64>],
    trials: usize,
    fresh: usize,
    sizes: &PerturbationSizes,
) -> Vec<Vec<f64>> {
    (0..trials + fresh)
        .map(|i| {
            let mut rng = trial_rng(cfg.guess.seed, key, i);
            if warm.is_empty() || i >= trials {
                default_guess(chain, &cfg.guess, &mut rng)
            } else if i < warm.len() {
                warm[i].clone()
            } else {
                perturb(chain, &warm[i % warm.len()], sizes, &mut rng)
            }
        })
        .collect()
}

/// Run the trials of one cell in parallel and pick the best validated-feasible one.
pub fn run_cell(
    chain: &Chain,
    cfg: &ProblemConfig,
    key: &str,
    warm: &[Vec<f64>],
    trials: usize,
    fresh: usize,
    sizes: &PerturbationSizes,
) -> Result<MultiStart> {
    let starts = trial_starts(chain, cfg, key, warm, trials, fresh, sizes);
    let outcomes = starts
        .into_par_iter()
        .enumerate()
        .map(|(i, x0)| solve_from(chain, x0, i, &cfg.solver, &cfg.integrator))
        .collect::<Result<Vec<_>>>()?;
    Ok(MultiStart::from_trials(outcomes))
}
