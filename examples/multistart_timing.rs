//! Timing of one full multi-start (32 trials) of the 7-pair simple Earth–Mars stop-over
//! problem, warm-started from the S2 solution, on 1 thread and on all cores.
//!
//! `cargo run --release --example multistart_timing -- STUDY.toml CELL.json OUT.json`
//! (the S2 study file and its `cells/p7.json`).

use sailcycler::study::{multistart, CellResult, StudyConfig};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let [_, study, cell, out] = args.as_slice() else {
        return Err("usage: multistart_timing STUDY.toml CELL.json OUT.json".into());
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
    for threads in [1, std::thread::available_parallelism()?.get()] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()?;
        let t = Instant::now();
        let ms = pool.install(|| {
            multistart::run_cell(
                &chain,
                &spec.problem,
                &spec.key,
                &warm,
                trials,
                0,
                &cfg.study.perturbation,
            )
        })?;
        let wall = t.elapsed().as_secs_f64();
        let feasible = ms.trials.iter().filter(|t| t.is_feasible()).count();
        let best = ms.best_trial().map(|t| t.beta);
        eprintln!("{threads} thread(s): {wall:.1} s for {trials} trials, {feasible} feasible, best beta {best:?}");
        rows.push(serde_json::json!({ "threads": threads, "wall_time_s": wall, "trials": trials, "feasible": feasible, "best_beta": best }));
    }
    let speedup = rows[0]["wall_time_s"].as_f64().unwrap_or(f64::NAN)
        / rows[1]["wall_time_s"].as_f64().unwrap_or(f64::NAN);
    eprintln!("speed-up: {speedup:.2}");
    let doc = serde_json::json!({ "problem": spec.key, "study": cfg.study.name, "runs": rows, "speedup": speedup });
    sailcycler::report::output::write_json(std::path::Path::new(out), &doc)?;
    Ok(())
}
