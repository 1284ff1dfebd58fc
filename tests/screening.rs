//! Screening of a multi-start (`screen = { iterations, keep }`): every trial runs a short
//! first round, only the `keep` lowest screened β are solved in full — from their original
//! starts, so each kept trial's outcome is exactly the one it has without screening — and
//! the others are reported as screened out (never converged).

use sailcycler::config::ProblemConfig;
use sailcycler::nlp::guess::PerturbationSizes;
use sailcycler::nlp::multistart::{trial_starts, Screening};
use sailcycler::nlp::solve::{multi_start_default, solve_from, StopReason};

fn self_cycler(trials: usize) -> ProblemConfig {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/earth_self_cycler.toml"
    );
    let mut cfg = ProblemConfig::from_toml(&std::fs::read_to_string(path).unwrap()).unwrap();
    cfg.guess.trials = trials;
    cfg
}

#[test]
fn kept_trials_are_the_unscreened_trials_and_the_rest_is_marked() {
    let full_cfg = self_cycler(4);
    let chain = full_cfg.to_chain().unwrap();
    let full = multi_start_default(&chain, &full_cfg).unwrap();
    let mut cfg = full_cfg.clone();
    cfg.guess.screen = Some(Screening {
        iterations: 20,
        keep: 2,
    });
    let screened = multi_start_default(&chain, &cfg).unwrap();
    assert_eq!(screened.trials.len(), 4);
    let (out, kept): (Vec<_>, Vec<_>) = screened
        .trials
        .iter()
        .partition(|t| t.stop == StopReason::Screened);
    assert_eq!(out.len(), 2, "two of four screened out");
    for (i, t) in screened.trials.iter().enumerate() {
        assert_eq!(t.trial, i, "outcomes in trial order");
    }
    for t in &out {
        assert!(!t.converged);
        assert!(
            t.iterations <= 20,
            "a screening solve: {} iterations",
            t.iterations
        );
    }
    for t in &kept {
        let f = &full.trials[t.trial];
        assert_eq!(t.beta.to_bits(), f.beta.to_bits(), "trial {}", t.trial);
        assert_eq!(t.iterations, f.iterations, "trial {}", t.trial);
        assert_eq!(t.stop, f.stop, "trial {}", t.trial);
    }
    // the kept trials are the two lowest screened β: screen every start independently
    let starts = trial_starts(&chain, &cfg, "", &[], 4, 0, &PerturbationSizes::default());
    let mut solver = cfg.solver.clone();
    solver.max_iter = 20;
    solver.round_max_iter = 20;
    solver.proximal_rounds = 1;
    let beta: Vec<f64> = starts
        .into_iter()
        .enumerate()
        .map(|(i, x)| {
            solve_from(&chain, x, i, &solver, &cfg.integrator)
                .unwrap()
                .beta
        })
        .collect();
    for t in &out {
        assert_eq!(
            t.beta.to_bits(),
            beta[t.trial].to_bits(),
            "trial {}",
            t.trial
        );
        for k in &kept {
            assert!(beta[k.trial] <= beta[t.trial], "{beta:?}");
        }
    }
}
