//! A `trial` child process that dies is run once more, then recorded as a failed trial
//! naming the cell and trial; the cell (and the study) goes on.

use sailcycler::nlp::solve::SolveStatus;
use sailcycler::Executor;

#[path = "common/one_cell.rs"]
mod one_cell;

#[test]
fn dead_trial_children_are_recorded_not_fatal() {
    // a "sailcycler" that always dies at once: every attempt fails
    let dying = Executor::ChildProcesses("/bin/false".into());
    let ms = one_cell::run_cell(&dying).expect("a dead child does not stop the cell");
    assert_eq!(ms.trials.len(), 2);
    assert!(ms.best.is_none());
    for t in &ms.trials {
        assert!(
            matches!(t.status, SolveStatus::ChildProcessFailed(_)),
            "{}",
            t.status
        );
        assert!(!t.is_feasible() && !t.converged);
        assert!(t.beta.is_finite());
    }
}
