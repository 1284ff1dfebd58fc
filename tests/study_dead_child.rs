//! A `trial` child process that dies is run once more, then recorded as a failed trial
//! naming the cell and trial; the cell (and the study) goes on. Its own test binary:
//! `use_processes` is process-wide.

use sailcycler::study::{multistart, StudyConfig};

#[path = "common/one_cell.rs"]
mod one_cell;

#[test]
fn dead_trial_children_are_recorded_not_fatal() {
    let cfg = StudyConfig::from_toml(one_cell::ONE_CELL).unwrap();
    let cell = &cfg.cells().unwrap()[0];
    let chain = cell.problem.to_chain().unwrap();
    // a "sailcycler" that always dies at once: every attempt fails
    multistart::use_processes("/bin/false".into());
    let (ms, _) = multistart::run_cell(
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
    .expect("a dead child does not stop the cell");
    assert_eq!(ms.trials.len(), 2);
    assert!(ms.best.is_none());
    for t in &ms.trials {
        assert!(t.status.starts_with("child process failed"), "{}", t.status);
        assert!(!t.is_feasible() && !t.converged);
        assert!(t.beta.is_finite());
    }
}
