//! Timing of one full multi-start (32 trials) of the 7-pair simple Earth–Mars stop-over
//! problem, warm-started from the S2 solution, on 1 thread and on all cores.
//!
//! `cargo run --release --example multistart_timing -- STUDY.toml CELL.json OUT.json [SAILCYCLER]`
//! (the S2 study file and its `cells/p7.json`; with the path of a `sailcycler` binary it also
//! times the trials as child processes, the mode `sailcycler study` uses).

use sailcycler::study::{multistart, CellResult, StudyConfig};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let (study, cell, out, exe) = match args.as_slice() {
        [_, s, c, o] => (s, c, o, None),
        [_, s, c, o, e] => (s, c, o, Some(e)),
        _ => {
            return Err(
                "usage: multistart_timing STUDY.toml CELL.json OUT.json [SAILCYCLER]".into(),
            )
        }
    };
    let cfg = StudyConfig::from_toml(&std::fs::read_to_string(study)?)?;
    let result: CellResult = serde_json::from_str(&std::fs::read_to_string(cell)?)?;
    let spec = cfg
        .cells()?
        .into_iter()
        .find(|c| c.key == result.key)
        .ok_or("cell not in the study")?;
    let chain = spec.problem.to_chain()?;
    let warm = vec![result.x.ok_or("cell has no solution")?];
    let trials = 32;
    let mut rows = Vec::new();
    let cores = std::thread::available_parallelism()?.get();
    let mut modes = vec![("threads", 1), ("threads", cores)];
    if exe.is_some() {
        modes.push(("processes", cores));
    }
    for (mode, threads) in modes {
        let executor = if mode == "processes" {
            sailcycler::Executor::ChildProcesses(exe.expect("checked").into())
        } else {
            sailcycler::Executor::Threads
        };
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()?;
        let t = Instant::now();
        let ms = pool
            .install(|| {
                multistart::run_cell_on(
                    &executor,
                    &chain,
                    &spec.problem,
                    &spec.key,
                    &warm,
                    multistart::TrialPlan {
                        trials,
                        fresh: 0,
                        stale: 0,
                        screen: None,
                    },
                    &cfg.study.perturbation,
                )
            })?
            .multi_start;
        let wall = t.elapsed().as_secs_f64();
        let feasible = ms.trials.iter().filter(|t| t.is_feasible()).count();
        let best = ms.best_trial().map(|t| t.beta);
        eprintln!("{threads} {mode}: {wall:.1} s for {trials} trials, {feasible} feasible, best beta {best:?}");
        rows.push(serde_json::json!({ "mode": mode, "workers": threads, "wall_time_s": wall, "trials": trials, "feasible": feasible, "best_beta": best }));
    }
    let t1 = rows[0]["wall_time_s"].as_f64().unwrap_or(f64::NAN);
    let speedups: Vec<f64> = rows
        .iter()
        .map(|r| t1 / r["wall_time_s"].as_f64().unwrap_or(f64::NAN))
        .collect();
    eprintln!("speed-ups over 1 thread: {speedups:.2?}");
    let doc = serde_json::json!({ "problem": spec.key, "study": cfg.study.name, "runs": rows, "speedup_over_one_thread": speedups });
    sailcycler::report::output::write_json(std::path::Path::new(out), &doc)?;
    Ok(())
}
