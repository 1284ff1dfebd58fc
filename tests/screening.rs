//! Screening of a multi-start (`screen = { iterations, keep }`): every trial runs a short
//! first round, only the first `keep` in the screening order (validated-feasible screens by
//! β, then the others by violation) are solved in full — from their original starts, so each
//! kept trial's outcome is exactly the one it has without screening — and the others are
//! reported as screened out (never converged).

use sailcycler::config::ProblemConfig;
use sailcycler::config::Screening;
use sailcycler::nlp::guess::PerturbationSizes;
use sailcycler::nlp::ipopt::IpoptStatus;
use sailcycler::nlp::multistart::{multi_start_default, screening_rank, trial_starts};
use sailcycler::nlp::solve::{solve_from, SolveStatus, StopReason, TrialOutcome};
use sailcycler::nlp::validate::Validation;

fn self_cycler(trials: usize) -> ProblemConfig {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/earth_self_cycler.toml"
    );
    let mut cfg = ProblemConfig::from_toml(&std::fs::read_to_string(path).unwrap()).unwrap();
    cfg.guess.trials = trials;
    cfg
}

/// A kept trial whose screening solve ended before the cap takes it over as its first round
/// (marked `from_screen`), and its outcome is still, bit for bit, the one it has without
/// screening: the same point, β, iterations, stop and rounds. With a cap the screens reach
/// before they end, nothing is taken over.
#[test]
fn a_kept_trial_takes_over_its_screening_solve_that_ended_before_the_cap() {
    let full_cfg = self_cycler(4);
    let chain = full_cfg.to_chain().unwrap();
    let full = multi_start_default(&chain, &full_cfg).unwrap();
    for (iterations, expect_taken) in [(1500, true), (5, false)] {
        let mut cfg = full_cfg.clone();
        cfg.guess.screen = Some(Screening {
            iterations,
            keep: 3,
        });
        let screened = multi_start_default(&chain, &cfg).unwrap();
        let kept: Vec<&TrialOutcome> = screened
            .trials
            .iter()
            .filter(|t| t.stop != StopReason::Screened)
            .collect();
        assert_eq!(kept.len(), 3);
        let mut taken = 0;
        for t in &kept {
            let f = &full.trials[t.trial];
            let differ =
                t.x.iter()
                    .zip(&f.x)
                    .filter(|(a, b)| a.to_bits() != b.to_bits());
            assert_eq!(t.x.len(), f.x.len());
            assert_eq!(differ.count(), 0, "trial {}: entries of the point", t.trial);
            assert_eq!(t.beta.to_bits(), f.beta.to_bits(), "trial {}", t.trial);
            assert_eq!(t.iterations, f.iterations, "trial {}", t.trial);
            assert_eq!((t.stop, t.rounds), (f.stop, f.rounds), "trial {}", t.trial);
            assert_eq!(t.history.len(), f.history.len());
            for (a, b) in t.history.iter().zip(&f.history) {
                assert_eq!(
                    (&a.status, a.iterations, a.beta.to_bits(), a.hessians),
                    (&b.status, b.iterations, b.beta.to_bits(), b.hessians),
                    "trial {}: a round",
                    t.trial
                );
            }
            assert!(t.history[1..].iter().all(|r| !r.from_screen));
            assert!(f.history.iter().all(|r| !r.from_screen), "unscreened");
            let first = &f.history[0];
            let ended_before_cap = first.status != IpoptStatus::MaximumIterationsExceeded
                && first.iterations <= iterations as usize;
            assert_eq!(
                t.history[0].from_screen, ended_before_cap,
                "trial {}: screen cap {iterations}, first round {} in {} iterations",
                t.trial, first.status, first.iterations
            );
            taken += usize::from(t.history[0].from_screen);
        }
        assert_eq!(
            taken > 0,
            expect_taken,
            "screen cap {iterations}: {taken} taken over"
        );
    }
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
    // the kept trials are the first two of the screening order: screen every start
    // independently
    let starts = trial_starts(&chain, &cfg, "", &[], 4, 0, &PerturbationSizes::default());
    let mut solver = cfg.solver.clone();
    solver.max_iter = 20;
    solver.round_max_iter = 20;
    solver.proximal_rounds = 1;
    let screens: Vec<TrialOutcome> = starts
        .into_iter()
        .enumerate()
        .map(|(i, x)| solve_from(&chain, x, i, &solver, &cfg.integrator).unwrap())
        .collect();
    for t in &out {
        assert_eq!(
            t.beta.to_bits(),
            screens[t.trial].beta.to_bits(),
            "trial {}",
            t.trial
        );
    }
    // every trial records its screening solve: its place in the order and its outcome
    let order = screening_rank(&screens);
    for t in &screened.trials {
        let r = t.screen.as_ref().expect("a screening record");
        assert_eq!(order[r.rank], t.trial, "trial {}: its place", t.trial);
        assert_eq!(
            r.rank < 2,
            t.stop != StopReason::Screened,
            "kept = first two"
        );
        let s = &screens[t.trial];
        assert_eq!(
            (r.beta.to_bits(), r.iterations, &r.status, r.feasible),
            (s.beta.to_bits(), s.iterations, &s.status, s.is_feasible()),
            "trial {}: the screening outcome",
            t.trial
        );
    }
    assert!(full.trials.iter().all(|t| t.screen.is_none()), "unscreened");
    let mut kept_trials: Vec<usize> = kept.iter().map(|t| t.trial).collect();
    let mut first_two = screening_rank(&screens)[..2].to_vec();
    kept_trials.sort();
    first_two.sort();
    assert_eq!(kept_trials, first_two);
}

/// A screening outcome with the given β and validation (`None`: the re-propagation failed).
fn screened(trial: usize, beta: f64, violation: Option<f64>) -> TrialOutcome {
    TrialOutcome {
        trial,
        status: SolveStatus::Ipopt(IpoptStatus::MaximumIterationsExceeded),
        converged: false,
        stop: StopReason::RoundCap,
        beta,
        class_betas: None,
        iterations: 100,
        rounds: 1,
        final_weight: 1e-9,
        kkt_residual: None,
        wall_time_s: 0.0,
        failed_evaluations: 0,
        history: Vec::new(),
        validation: violation.map(|v| Validation {
            integrator_tol: 1e-13,
            max_violation: v,
            feasibility_tol: 1e-8,
            feasible: v <= 1e-8,
            position_error_km: Vec::new(),
            velocity_error_m_s: Vec::new(),
        }),
        x: Vec::new(),
        first_round: None,
        screen: None,
    }
}

#[test]
fn screening_keeps_feasible_screens_first_then_the_least_violated() {
    let outcomes = vec![
        screened(0, 0.30, Some(1e-10)), // feasible, high β
        screened(1, 0.13, Some(0.32)),  // infeasible, lowest β
        screened(2, 0.15, Some(5e-3)),  // infeasible, small violation
        screened(3, 0.20, Some(1e-9)),  // feasible, lower β
        screened(4, 0.01, None),        // validation failed
        screened(5, 0.20, Some(0.0)),   // feasible, same β as 3: index breaks the tie
        screened(6, 0.14, Some(5e-3)),  // same violation as 2: index breaks the tie
    ];
    assert_eq!(screening_rank(&outcomes), vec![3, 5, 0, 2, 6, 1, 4]);
    // by β alone (the earlier rule) the infeasible trials 1, 6, 2 would have come before
    // every feasible one: the rule must not be that
    let mut by_beta: Vec<usize> = (0..outcomes.len()).collect();
    by_beta.sort_by(|&a, &b| outcomes[a].beta.total_cmp(&outcomes[b].beta));
    assert_ne!(screening_rank(&outcomes), by_beta);
}
