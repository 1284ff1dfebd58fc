//! The library front door: `Problem::solve` reports every solve to its observer, applies its
//! tolerance overrides (recorded in the solution's configuration), and refuses an override
//! out of range before any solve starts.

use sailcycler::{Problem, SolveOptions, SolveTolerances, TrialEvent};
use std::sync::{Arc, Mutex};

const EARTH: &str = r#"system = "simple"
sequence = ["Earth", "Earth", "Earth", "Earth"]
n_seg = 4
cut = 0.5
t_max = { orbital_periods = 1 }
[vinf.Earth]
lower_km_s = 1.0"#;

/// What the observer records of an event: (trial, screening, trials, β).
type Seen = (usize, bool, usize, f64);

#[test]
fn progress_sees_every_trial_as_it_finishes() {
    let problem = Problem::from_toml(EARTH).unwrap();
    let seen: Arc<Mutex<Vec<Seen>>> = Arc::default();
    let log = Arc::clone(&seen);
    let opts = SolveOptions {
        trials: Some(3),
        progress: Some(Arc::new(move |e: &TrialEvent| {
            log.lock()
                .unwrap()
                .push((e.outcome.trial, e.screening, e.trials, e.outcome.beta))
        })),
        ..SolveOptions::default()
    };
    let solution = problem.solve(&opts).unwrap();
    let mut seen = seen.lock().unwrap().clone();
    seen.sort_by_key(|e| e.0);
    assert_eq!(seen.len(), 3, "{seen:?}");
    for (i, (trial, screening, trials, beta)) in seen.into_iter().enumerate() {
        assert_eq!((trial, screening, trials), (i, false, 3));
        assert_eq!(beta, solution.multi_start.trials[i].beta, "trial {i}");
    }
    assert!(format!("{opts:?}").contains("progress: Some"));
}

#[test]
fn tolerance_overrides_reach_the_solver_and_the_validation() {
    let problem = Problem::from_toml(EARTH).unwrap();
    let defaults = problem.config().clone();
    let tolerances = SolveTolerances {
        kkt: Some(1e-7),
        constraint_violation: Some(1e-9),
        beta_change: Some(1e-4),
        integrator: Some(1e-11),
        feasibility: Some(1e-7),
    };
    let solution = problem
        .solve(&SolveOptions {
            trials: Some(1),
            tolerances,
            ..SolveOptions::default()
        })
        .unwrap();
    let used = &solution.report.config;
    assert_eq!(used.solver.tol, 1e-7);
    assert_eq!(used.solver.constr_viol_tol, 1e-9);
    assert_eq!(used.solver.proximal_beta_tol, 1e-4);
    assert_eq!(used.integrator.tol, 1e-11);
    assert_eq!(used.integrator.feasibility_tol, 1e-7);
    assert_ne!(
        defaults.integrator.tol, 1e-11,
        "the override differs from the default"
    );
    let v = solution.validation().unwrap();
    assert!(v.feasible && v.max_violation <= 1e-7, "{v:?}");
    assert_eq!(
        problem.config(),
        &defaults,
        "the problem itself is unchanged"
    );
}

#[test]
fn an_override_out_of_range_is_refused_before_any_solve() {
    let problem = Problem::from_toml(EARTH).unwrap();
    let calls: Arc<Mutex<usize>> = Arc::default();
    let count = Arc::clone(&calls);
    let err = problem
        .solve(&SolveOptions {
            tolerances: SolveTolerances {
                feasibility: Some(0.5),
                ..SolveTolerances::default()
            },
            progress: Some(Arc::new(move |_: &TrialEvent| *count.lock().unwrap() += 1)),
            ..SolveOptions::default()
        })
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("integrator.feasibility_tol") && err.contains("0.5"),
        "{err}"
    );
    assert_eq!(*calls.lock().unwrap(), 0);
}
