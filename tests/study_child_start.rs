//! A trial whose best point is its own start (a feasible warm start no round improves on,
//! e.g. a neighbour's optimum) must come back from the `sailcycler trial` child process
//! intact: its outcome once carried a NaN KKT residual, which JSON writes as `null`, and the
//! parent then lost the trial as "child process failed".

use sailcycler::nlp::solve::SolveStatus;
use sailcycler::study::multistart;
use sailcycler::Executor;

#[path = "common/one_cell.rs"]
mod one_cell;

#[test]
fn a_trial_returning_its_own_start_crosses_the_process_boundary() {
    use sailcycler::study::StudyConfig;
    let ms = one_cell::run_cell(&Executor::Threads).unwrap();
    let best = &ms.trials[ms.best.expect("the cell is solved")];
    let cfg = StudyConfig::from_toml(one_cell::ONE_CELL).unwrap();
    let cell = &cfg.cells().unwrap()[0];
    let mut problem = cell.problem.clone();
    // one round of one iteration from the optimum: no round can beat the start
    problem.solver.max_iter = 1;
    problem.solver.round_max_iter = 1;
    problem.solver.proximal_rounds = 1;
    let chain = problem.to_chain().unwrap();
    let children = Executor::ChildProcesses(env!("CARGO_BIN_EXE_sailcycler").into());
    let plan = multistart::TrialPlan {
        trials: 1,
        fresh: 0,
        stale: 0,
        screen: None,
    };
    let child = multistart::run_cell_on(
        &children,
        &chain,
        &problem,
        &cell.key,
        std::slice::from_ref(&best.x),
        plan,
        &cfg.study.perturbation,
    )
    .unwrap()
    .multi_start;
    let t = &child.trials[0];
    assert!(
        !matches!(t.status, SolveStatus::ChildProcessFailed(_)),
        "{}",
        t.status
    );
    assert!(t.is_feasible(), "{t:?}");
    assert_eq!(t.status, SolveStatus::Start);
    assert_eq!(t.kkt_residual, None);
    assert_eq!(t.x, best.x);
}
