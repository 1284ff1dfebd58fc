//! Study engine: continuation monotonicity, resume, shards + merge, reproducibility.

use sailcycler::study::{multistart, outputs, read_cell, run_study, Shard, StudyConfig};
use sailcycler::Executor;
use std::path::Path;

const SELF_CYCLER: &str = r#"
[study]
kind = "self_cycler"
name = "test"
planet = "Earth"
n_legs = [3]
vinf_lower_km_s = [0.5, 1.0, 1.5]
trials = 1
[problem]
system = "simple"
n_seg = 3
"#;

/// The same grid with independent cells (no neighbour warm starts), for shards run into
/// separate directories and merged.
fn self_cycler_independent() -> StudyConfig {
    StudyConfig::from_toml(
        &SELF_CYCLER.replace("trials = 1\n", "trials = 1\nwarm_from_neighbours = false\n"),
    )
    .unwrap()
}

#[path = "common/continuation.rs"]
mod continuation;

/// The small continuation study (2 × 2 cells) with 2 trials per cell.
fn continuation_study() -> String {
    continuation::CONTINUATION.replace("trials = 1", "trials = 2")
}

/// Its problem on one cell (v∞ ≤ 3 km/s at both planets), one trial.
fn one_cell_study() -> String {
    continuation::CONTINUATION.replace(
        "vinf_upper_a_km_s = [2.0, 4.0]\nvinf_upper_b_km_s = [2.0, 4.0]",
        "vinf_upper_a_km_s = [3.0]\nvinf_upper_b_km_s = [3.0]",
    )
}

fn run(cfg: &StudyConfig, dir: &Path, shard: Shard) {
    run_study(cfg, dir, shard, &Executor::Threads, |_, _, _| {}).unwrap();
}

#[test]
fn continuation_grid_is_monotone() {
    let cfg = StudyConfig::from_toml(&continuation_study()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    run(&cfg, dir.path(), Shard::ALL);
    let s = outputs::write_outputs(&cfg, dir.path(), false).unwrap();
    assert_eq!(s.finished, 4);
    assert_eq!(s.monotonicity_violations, 0);
    let beta = |k: &str| read_cell(dir.path(), k).and_then(|r| r.beta);
    let b00 = beta("a0_b0").expect("the tightest cell is solved");
    for k in ["a1_b0", "a0_b1", "a1_b1"] {
        let b =
            beta(k).expect("relaxed cells are feasible: the neighbours' solutions are candidates");
        assert!(b <= b00 * (1.0 + 1e-9), "{k}: {b} > {b00}");
        eprintln!("{k}: beta = {b}");
    }
    assert!(beta("a1_b1").unwrap() <= beta("a1_b0").unwrap() * (1.0 + 1e-9));
    assert!(beta("a1_b1").unwrap() <= beta("a0_b1").unwrap() * (1.0 + 1e-9));
    // every feasible cell's solution in named units: same β, validated, within its bounds
    for (k, bound_a, bound_b) in [("a0_b0", 2.0, 2.0), ("a1_b1", 4.0, 4.0)] {
        let text = std::fs::read_to_string(dir.path().join(format!("solutions/{k}.json"))).unwrap();
        let report: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(report["beta"].as_f64(), beta(k), "{k}");
        assert_eq!(report["validation"]["feasible"], true, "{k}");
        assert!(report["total_time_days"].as_f64() <= report["t_max_days"].as_f64());
        for node in report["nodes"].as_array().unwrap() {
            let bound = if node["planet"] == "Earth" {
                bound_a
            } else {
                bound_b
            };
            for side in ["v_inf_in_magnitude_km_s", "v_inf_out_magnitude_km_s"] {
                if let Some(v) = node[side].as_f64() {
                    assert!(
                        v <= bound * (1.0 + 1e-6),
                        "{k}: {side} = {v} km/s > {bound}"
                    );
                }
            }
        }
    }
}

#[test]
fn resume_reruns_only_unfinished_cells() {
    let cfg = StudyConfig::from_toml(SELF_CYCLER).unwrap();
    let dir = tempfile::tempdir().unwrap();
    run(&cfg, dir.path(), Shard::ALL);
    let cells = dir.path().join("cells");
    let before: Vec<(String, std::time::SystemTime)> = ["n3_v0.5", "n3_v1.5"]
        .iter()
        .map(|k| {
            (
                k.to_string(),
                std::fs::metadata(cells.join(format!("{k}.json")))
                    .unwrap()
                    .modified()
                    .unwrap(),
            )
        })
        .collect();
    let old = read_cell(dir.path(), "n3_v1").unwrap();
    // simulate an interruption: the middle cell never got written (and a stray temp file)
    std::fs::remove_file(cells.join("n3_v1.json")).unwrap();
    std::fs::write(cells.join(".n3_v1.json.tmp999"), "{ half-written").unwrap();
    std::thread::sleep(std::time::Duration::from_millis(20));
    let mut solved = Vec::new();
    run_study(
        &cfg,
        dir.path(),
        Shard::ALL,
        &Executor::Threads,
        |_, _, r| solved.push(r.key.clone()),
    )
    .unwrap();
    assert_eq!(solved.len(), 3);
    for (k, t) in before {
        assert_eq!(
            std::fs::metadata(cells.join(format!("{k}.json")))
                .unwrap()
                .modified()
                .unwrap(),
            t,
            "{k} was re-run"
        );
    }
    let new = read_cell(dir.path(), "n3_v1").unwrap();
    assert_eq!(new.beta, old.beta, "the re-run cell reproduces its result");
    assert_eq!(new.x, old.x);
}

#[test]
fn shards_merged_equal_the_unsharded_run() {
    let cfg = self_cycler_independent();
    let whole = tempfile::tempdir().unwrap();
    run(&cfg, whole.path(), Shard::ALL);
    let (a, b, merged) = (
        tempfile::tempdir().unwrap(),
        tempfile::tempdir().unwrap(),
        tempfile::tempdir().unwrap(),
    );
    run(&cfg, a.path(), "1/2".parse().unwrap());
    run(&cfg, b.path(), "2/2".parse().unwrap());
    // one shard alone is missing cells: refused, nothing written, the missing cells named
    let lone = tempfile::tempdir().unwrap();
    let err = outputs::merge(&cfg, &[a.path()], lone.path(), false, false)
        .unwrap_err()
        .to_string();
    assert!(err.contains("missing") && err.contains("n3_v1"), "{err}");
    assert!(
        !lone.path().join("cells").exists(),
        "a failed merge writes nothing"
    );
    // … unless partial; a stray file in a shard is skipped and named
    std::fs::write(a.path().join("cells/stray.json"), "{}").unwrap();
    let (p, skipped) = outputs::merge(&cfg, &[a.path()], lone.path(), false, true).unwrap();
    assert!(p.finished < 3);
    assert!(
        skipped.iter().any(|f| f.contains("stray.json")),
        "{skipped:?}"
    );
    let (s, _) = outputs::merge(&cfg, &[a.path(), b.path()], merged.path(), false, false).unwrap();
    assert_eq!(s.finished, 3);
    for k in ["n3_v0.5", "n3_v1", "n3_v1.5"] {
        let (x, y) = (
            read_cell(whole.path(), k).unwrap(),
            read_cell(merged.path(), k).unwrap(),
        );
        assert_eq!(x.beta, y.beta, "{k}");
        assert_eq!(x.x, y.x, "{k}");
        assert_eq!(
            x.trials.iter().map(|t| t.beta).collect::<Vec<_>>(),
            y.trials.iter().map(|t| t.beta).collect::<Vec<_>>()
        );
    }
    assert!(
        "0/2".parse::<Shard>().is_err()
            && "3/2".parse::<Shard>().is_err()
            && "x".parse::<Shard>().is_err()
    );
}

#[test]
fn concurrent_shards_sharing_a_directory_equal_the_unsharded_run() {
    // continuation cells depend on their neighbours: each shard waits for the cells of the
    // other one, so the two shards together reproduce the unsharded run exactly
    let cfg = StudyConfig::from_toml(&continuation_study()).unwrap();
    let (whole, shared) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    run(&cfg, whole.path(), Shard::ALL);
    std::thread::scope(|s| {
        for shard in ["1/2", "2/2"] {
            let (cfg, dir) = (&cfg, shared.path());
            s.spawn(move || run(cfg, dir, shard.parse().unwrap()));
        }
    });
    for k in ["a0_b0", "a1_b0", "a0_b1", "a1_b1"] {
        let (x, y) = (
            read_cell(whole.path(), k).unwrap(),
            read_cell(shared.path(), k).unwrap(),
        );
        assert_eq!((x.beta, &x.source, &x.x), (y.beta, &y.source, &y.x), "{k}");
    }
}

#[test]
fn self_cycler_cells_warm_start_from_the_lower_v_inf_neighbour() {
    let cells = StudyConfig::from_toml(SELF_CYCLER)
        .unwrap()
        .cells()
        .unwrap();
    let deps: Vec<(&str, Vec<String>)> = cells
        .iter()
        .map(|c| (c.key.as_str(), c.deps.clone()))
        .collect();
    assert_eq!(
        deps,
        [
            ("n3_v0.5", vec![]),
            ("n3_v1", vec!["n3_v0.5".to_string()]),
            ("n3_v1.5", vec!["n3_v1".to_string()]),
        ]
    );
    let independent = self_cycler_independent();
    assert!(independent
        .cells()
        .unwrap()
        .iter()
        .all(|c| c.deps.is_empty()));
    // the switch belongs to self-cycler studies only
    let wrong =
        continuation_study().replace("trials = 2", "trials = 2\nwarm_from_neighbours = true");
    let err = StudyConfig::from_toml(&wrong)
        .and_then(|c| c.cells())
        .unwrap_err();
    assert!(
        err.to_string().contains("study.warm_from_neighbours"),
        "{err}"
    );
}

#[test]
fn a_batch_that_does_not_improve_stops_the_cell() {
    let cfg = StudyConfig::from_toml(SELF_CYCLER).unwrap();
    let cell = &cfg.cells().unwrap()[1];
    let chain = cell.problem.to_chain().unwrap();
    let plan = |trials, stale| multistart::TrialPlan {
        trials,
        fresh: 0,
        stale,
        screen: None,
    };
    let run = |warm: &[Vec<f64>], p| {
        multistart::run_cell_on(
            &Executor::Threads,
            &chain,
            &cell.problem,
            &cell.key,
            warm,
            p,
            &cfg.study.perturbation,
        )
        .unwrap()
    };
    let first = run(&[], plan(1, 0)).multi_start;
    let x = first.best_trial().expect("a feasible trial").x.clone();
    // four trials from the same solution, batches of one: the second batch repeats the first
    // one's β exactly, so the cell stops there
    let multistart::CellRun {
        multi_start: ms,
        skipped,
        ..
    } = run(&vec![x; 4], plan(4, 1));
    assert_eq!(
        ms.trials.len(),
        2,
        "{:?}",
        ms.trials.iter().map(|t| t.beta).collect::<Vec<_>>()
    );
    assert_eq!(skipped, 2);
    assert_eq!(ms.trials[0].beta, ms.trials[1].beta);
}

#[test]
fn solve_and_a_study_cell_draw_the_same_trials() {
    let cfg = StudyConfig::from_toml(SELF_CYCLER).unwrap();
    let cell = &cfg.cells().unwrap()[0];
    let chain = cell.problem.to_chain().unwrap();
    let mut problem = cell.problem.clone();
    problem.guess.trials = 2;
    let solved = sailcycler::nlp::multistart::multi_start(&chain, &problem, None).unwrap();
    let plan = multistart::TrialPlan {
        trials: 2,
        fresh: 0,
        stale: 0,
        screen: None,
    };
    let cell_run = multistart::run_cell_on(
        &Executor::Threads,
        &chain,
        &problem,
        "",
        &[],
        plan,
        &cfg.study.perturbation,
    )
    .unwrap()
    .multi_start;
    assert_eq!(solved.trials.len(), 2);
    for (a, b) in solved.trials.iter().zip(&cell_run.trials) {
        assert_eq!(a.x, b.x);
        assert_eq!(a.beta, b.beta);
    }
}

#[test]
fn multistart_with_a_fixed_seed_is_reproducible() {
    let cfg = StudyConfig::from_toml(SELF_CYCLER).unwrap();
    let cell = &cfg.cells().unwrap()[1];
    let chain = cell.problem.to_chain().unwrap();
    let run = || {
        multistart::run_cell_on(
            &Executor::Threads,
            &chain,
            &cell.problem,
            &cell.key,
            &[],
            multistart::TrialPlan {
                trials: 1,
                fresh: 0,
                stale: 0,
                screen: None,
            },
            &cfg.study.perturbation,
        )
        .unwrap()
    };
    let (first, second) = (run(), run());
    assert_eq!(first.skipped, 0);
    let (r1, r2) = (first.multi_start, second.multi_start);
    assert_eq!(r1.best, r2.best);
    for (a, b) in r1.trials.iter().zip(&r2.trials) {
        assert_eq!(a.x, b.x);
        assert_eq!(a.status, b.status);
    }
    // another seed gives other starting points
    let mut other = cell.problem.clone();
    other.guess.seed += 1;
    let s1 = multistart::trial_starts(
        &chain,
        &cell.problem,
        &cell.key,
        &[],
        2,
        0,
        &cfg.study.perturbation,
    );
    let s2 = multistart::trial_starts(
        &chain,
        &other,
        &cell.key,
        &[],
        2,
        0,
        &cfg.study.perturbation,
    );
    assert_ne!(s1, s2);
}

#[test]
fn a_study_of_separate_sails_labels_its_objective_and_reports_each_sail() {
    let text = one_cell_study() + "[problem.sails]\nmode = \"per_class\"\nobjective = \"sum\"\n";
    let cfg = StudyConfig::from_toml(&text).unwrap();
    let dir = tempfile::tempdir().unwrap();
    run(&cfg, dir.path(), Shard::ALL);
    outputs::write_outputs(&cfg, dir.path(), false).unwrap();
    let csv = std::fs::read_to_string(dir.path().join("grid.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let row: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| {
        let i = header.iter().position(|h| *h == name).unwrap_or_else(|| {
            panic!("grid.csv has no column {name}: {header:?}");
        });
        row[i].parse::<f64>().unwrap()
    };
    assert!(!header.contains(&"beta"), "{header:?}");
    let (objective, out, inb) = (col("objective"), col("beta_out"), col("beta_in"));
    eprintln!("objective {objective}, β_out {out}, β_in {inb}");
    assert!((objective - (out + inb)).abs() < 1e-9, "{csv}");
    assert!(out > 0.0 && inb > 0.0);
}

#[test]
fn a_single_sail_run_seeds_and_bounds_a_separate_sails_study() {
    let single_text = one_cell_study();
    let single = StudyConfig::from_toml(&single_text).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("single"), dir.path().join("sum"));
    run(&single, &a, Shard::ALL);
    let beta = read_cell(&a, "a0_b0")
        .and_then(|r| r.beta)
        .expect("single-sail cell solved");
    let sum_text = single_text.replace(
        "trials = 1",
        &format!(
            "trials = 1\nseeds = [\"previous\"]\nprevious_run = \"{}\"",
            a.display()
        ),
    ) + "[problem.sails]\nmode = \"per_class\"\nobjective = \"sum\"\n";
    let sum = StudyConfig::from_toml(&sum_text).unwrap();
    run(&sum, &b, Shard::ALL);
    let r = read_cell(&b, "a0_b0").unwrap();
    let chain = sum.cells().unwrap()[0].problem.to_chain().unwrap();
    let x =
        r.x.as_ref()
            .expect("a feasible point: at least the single-sail one");
    let objective = chain.objective(x);
    eprintln!(
        "single β {beta}, separate sails {:?}, source {}",
        chain.class_betas(x),
        r.source
    );
    // the reported value is the objective β_out + β_in of the reported point …
    assert!((r.beta.unwrap() - objective).abs() < 1e-12, "{r:?}");
    // … and never worse than the single sail flying both legs
    assert!(
        objective <= 2.0 * beta * (1.0 + 1e-9),
        "{objective} > 2 × {beta}"
    );
}

#[test]
fn a_study_records_core_seconds_and_every_round() {
    let cfg = StudyConfig::from_toml(continuation::CONTINUATION).unwrap();
    let dir = tempfile::tempdir().unwrap();
    run(&cfg, dir.path(), Shard::ALL);
    let s = outputs::write_outputs(&cfg, dir.path(), false).unwrap();
    let mut total = 0.0;
    for key in ["a0_b0", "a0_b1", "a1_b0", "a1_b1"] {
        let r = read_cell(dir.path(), key).unwrap();
        let core = r.core_seconds.expect("core-seconds recorded");
        let trial_walls: f64 = r.trials.iter().map(|t| t.wall_time_s).sum();
        // the solves' own clock, measured around each solve: about the trials' walls
        assert!(
            core > 0.0 && core >= 0.5 * trial_walls,
            "{key}: {core} vs {trial_walls}"
        );
        assert!(
            core <= 1.5 * trial_walls + 0.05,
            "{key}: {core} vs {trial_walls}"
        );
        total += core;
        for t in &r.trials {
            assert!(
                !t.rounds.is_empty(),
                "{key}: trial {} has no rounds",
                t.trial
            );
            let its: usize = t.rounds.iter().map(|x| x.iterations).sum();
            assert_eq!(its, t.iterations, "{key}: trial {}", t.trial);
        }
    }
    let recorded = s.total_core_seconds.unwrap();
    assert!((recorded - total).abs() < 1e-9, "{recorded} vs {total}");
    let csv = std::fs::read_to_string(dir.path().join("grid.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "core_seconds").unwrap();
    for row in csv.lines().skip(1) {
        let v: f64 = row.split(',').nth(col).unwrap().parse().unwrap();
        assert!(v > 0.0, "{row}");
    }
}
