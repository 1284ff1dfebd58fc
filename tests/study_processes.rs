//! Trials run as child processes (`sailcycler trial`) give exactly the results of trials run
//! as threads.

use sailcycler::Executor;

#[path = "common/one_cell.rs"]
mod one_cell;

#[test]
fn process_trials_equal_thread_trials() {
    let threads = one_cell::run_cell(&Executor::Threads).unwrap();
    let children = Executor::ChildProcesses(env!("CARGO_BIN_EXE_sailcycler").into());
    let processes = one_cell::run_cell(&children).unwrap();
    assert_eq!(threads.best, processes.best);
    for (a, b) in threads.trials.iter().zip(&processes.trials) {
        assert_eq!(a.x, b.x);
        assert_eq!(a.status, b.status);
        assert_eq!(a.validation, b.validation);
        assert!(!b.x.is_empty());
    }
}
