//! Trials run as child processes (`sailcycler trial`) give exactly the results of trials run
//! as threads. Its own test binary: `use_processes` is process-wide.

use sailcycler::study::{multistart, StudyConfig};

#[path = "common/one_cell.rs"]
mod one_cell;

#[test]
fn process_trials_equal_thread_trials() {
    let cfg = StudyConfig::from_toml(one_cell::ONE_CELL).unwrap();
    let cell = &cfg.cells().unwrap()[0];
    let chain = cell.problem.to_chain().unwrap();
    let run = || {
        multistart::run_cell(
            &chain,
            &cell.problem,
            &cell.key,
            &[],
            multistart::TrialPlan {
                trials: 2,
                fresh: 0,
                stale: 0,
            },
            &cfg.study.perturbation,
        )
        .unwrap()
        .0
    };
    let threads = run();
    multistart::use_processes(env!("CARGO_BIN_EXE_sailcycler").into());
    let processes = run();
    assert_eq!(threads.best, processes.best);
    for (a, b) in threads.trials.iter().zip(&processes.trials) {
        assert_eq!(a.x, b.x);
        assert_eq!(a.status, b.status);
        assert_eq!(a.validation, b.validation);
        assert!(!b.x.is_empty());
    }
}
