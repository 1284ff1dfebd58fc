//! Trials run as child processes (`sailcycler trial`) give exactly the results of trials run
//! as threads. Its own test binary: `use_processes` is process-wide.

use sailcycler::study::multistart;

#[path = "common/one_cell.rs"]
mod one_cell;

#[test]
fn process_trials_equal_thread_trials() {
    let run = || one_cell::run_cell().unwrap();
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
