//! Study options that reach the near-ballistic families and keep results honest: MIT and
//! ballistic seeds with the cross-model check, two-way sweeps, earlier runs as candidates,
//! the cell fingerprint that refuses a folder of another study.

use sailcycler::study::sweep::run_sweeps;
use sailcycler::study::{
    cell_fingerprint, cell_path, map_warm_start, outputs, read_cell, run_study, Shard, StudyConfig,
};
use sailcycler::Executor;

/// A 1-pair simple Earth–Mars continuation (2 × 2 bounds, 4 segments per leg).
const GRID: &str = r#"
[study]
kind = "continuation"
name = "seeds test"
planets = ["Earth", "Mars"]
n_pairs = 1
vinf_upper_a_km_s = [3.0, 6.0]
vinf_upper_b_km_s = [3.0, 10.0]
trials = 1
seeds = ["continuation", "ballistic", "mit"]
sweeps = 1
[problem]
system = "simple"
n_seg = 4
[problem.solver]
proximal_rounds = 8
"#;

#[test]
fn seeds_sweeps_cross_model_and_fingerprint() {
    let cfg = StudyConfig::from_toml(GRID).unwrap();
    let dir = tempfile::tempdir().unwrap();
    run_study(
        &cfg,
        dir.path(),
        Shard::ALL,
        &Executor::Threads,
        |_, _, _| {},
    )
    .unwrap();
    // one trial per seed even with trials = 1; the ballistic cycler (v∞ 6.5 km/s at Earth,
    // 9.7 km/s at Mars) seeds only the cell whose bounds it nearly fits (6 / 10 km/s)
    let trials = |k: &str| read_cell(dir.path(), k).unwrap().trials.len();
    assert_eq!(trials("a0_b0"), 1, "MIT only");
    assert_eq!(trials("a0_b1"), 2, "MIT + (a0_b0)");
    assert_eq!(trials("a1_b1"), 4, "ballistic + MIT + (a0_b1), (a1_b0)");
    let mut checked = 0;
    for key in ["a0_b0", "a0_b1", "a1_b0", "a1_b1"] {
        let r = read_cell(dir.path(), key).unwrap();
        assert!(r.beta.is_some(), "{key} infeasible");
        assert!(r.fingerprint.is_some());
        assert!(r.converged.is_some());
        // cells whose MIT converged carry the cross-model check, consistent in itself
        if let Some(c) = r.cross_model {
            checked += 1;
            assert!(c.mit_dv_m_s >= 0.0 && c.sail_dv_m_s > 0.0, "{key}: {c:?}");
            assert!((c.ratio - c.sail_dv_m_s / c.mit_dv_m_s).abs() < 1e-9 * c.ratio.max(1.0));
            assert_eq!(c.alarm, c.ratio > sailcycler::mit::compare::ALARM_RATIO);
        }
    }
    assert!(checked >= 1, "no MIT-seeded cell has a cross-model check");

    // two-way sweeps: recorded, resumable (a second call runs nothing new), never worse
    let before: Vec<f64> = ["a0_b0", "a0_b1", "a1_b0", "a1_b1"]
        .iter()
        .map(|k| read_cell(dir.path(), k).unwrap().beta.unwrap())
        .collect();
    let records = run_sweeps(&cfg, dir.path(), &Executor::Threads, |_, _, _, _, _| {}).unwrap();
    assert_eq!(records.len(), 1, "{records:?}");
    assert_eq!(records[0].direction, "backward");
    assert_eq!(records[0].cells, 4);
    let again = run_sweeps(&cfg, dir.path(), &Executor::Threads, |_, _, _, _, _| {}).unwrap();
    assert_eq!(records, again);
    for (k, b) in ["a0_b0", "a0_b1", "a1_b0", "a1_b1"].iter().zip(&before) {
        let r = read_cell(dir.path(), k).unwrap();
        assert!(r.beta.unwrap() <= *b, "{k}: sweep made β worse");
        assert!(r.sweep >= 1, "{k} not visited");
    }
    let s = outputs::write_outputs(&cfg, dir.path(), false).unwrap();
    assert_eq!(s.monotonicity_violations, 0);
    let csv = std::fs::read_to_string(dir.path().join("grid.csv")).unwrap();
    assert!(csv.lines().next().unwrap().contains("converged"));
    assert!(csv.lines().next().unwrap().contains("dv_ratio"));

    // a rerun with the first run as `previous_run` is never worse, cell by cell
    let rerun = StudyConfig::from_toml(
        &GRID
            .replace(
                "seeds = [\"continuation\", \"ballistic\", \"mit\"]",
                "seeds = [\"continuation\"]",
            )
            .replace("sweeps = 1", &format!("previous_run = {:?}", dir.path()))
            .replace("proximal_rounds = 8", "proximal_rounds = 2"),
    )
    .unwrap();
    let dir2 = tempfile::tempdir().unwrap();
    run_study(
        &rerun,
        dir2.path(),
        Shard::ALL,
        &Executor::Threads,
        |_, _, _| {},
    )
    .unwrap();
    for k in ["a0_b0", "a0_b1", "a1_b0", "a1_b1"] {
        let (a, b) = (
            read_cell(dir.path(), k).unwrap().beta.unwrap(),
            read_cell(dir2.path(), k).unwrap().beta.unwrap(),
        );
        assert!(
            b <= a * (1.0 + 1e-12),
            "{k}: rerun {b} worse than previous {a}"
        );
    }

    // the same folder for a study of another system is refused, naming the cell file
    let other =
        StudyConfig::from_toml(&GRID.replace("system = \"simple\"", "system = \"solar\"")).unwrap();
    let err = run_study(
        &other,
        dir.path(),
        Shard::ALL,
        &Executor::Threads,
        |_, _, _| {},
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("a0_b0.json") && err.contains("different study"),
        "{err}"
    );
    // changing only operational settings (trials, solver) keeps the finished cells
    let mut same = cfg.clone();
    same.study.trials = 3;
    same.problem.solver.proximal_rounds = 7;
    run_study(
        &same,
        dir.path(),
        Shard::ALL,
        &Executor::Threads,
        |_, _, _| {},
    )
    .unwrap();

    // a cell file of an older result format (its fingerprint cannot be recomputed) is
    // accepted when the folder's study.toml is this study, and upgraded; in a folder whose
    // study.toml is another study it is refused
    let cell = cfg
        .cells()
        .unwrap()
        .into_iter()
        .find(|c| c.key == "a0_b0")
        .unwrap();
    let path = cell_path(dir.path(), "a0_b0");
    let mut r = read_cell(dir.path(), "a0_b0").unwrap();
    assert_eq!(
        r.fingerprint.as_deref(),
        Some(cell_fingerprint(&cell).as_str())
    );
    assert!(r.fingerprint.as_ref().unwrap().starts_with("v3:"));
    r.fingerprint = Some("dac847cfd3e1aae1".into());
    std::fs::write(&path, serde_json::to_string(&r).unwrap()).unwrap();
    run_study(
        &cfg,
        dir.path(),
        Shard::ALL,
        &Executor::Threads,
        |_, _, _| {},
    )
    .unwrap();
    let upgraded = read_cell(dir.path(), "a0_b0").unwrap();
    assert_eq!(upgraded.fingerprint, Some(cell_fingerprint(&cell)));
    assert_eq!(upgraded.beta, r.beta, "the upgrade keeps the result");
    std::fs::write(&path, serde_json::to_string(&r).unwrap()).unwrap();
    let other_toml = toml::to_string(&other).unwrap();
    std::fs::write(dir.path().join("study.toml"), other_toml).unwrap();
    let err = run_study(
        &cfg,
        dir.path(),
        Shard::ALL,
        &Executor::Threads,
        |_, _, _| {},
    )
    .unwrap_err();
    assert!(err.to_string().contains("different study"), "{err}");
}

/// A second run of the same shard into a folder whose lock is held by a live process is
/// refused before any work, naming the lock and the process.
#[test]
fn a_results_folder_takes_one_run_per_shard() {
    let cfg = StudyConfig::from_toml(GRID).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let lock = dir.path().join(".lock-shard-1-of-1");
    // pid 1 is always alive (init) and is not this process
    std::fs::write(&lock, "1").unwrap();
    let err = run_study(
        &cfg,
        dir.path(),
        Shard::ALL,
        &Executor::Threads,
        |_, _, _| {},
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains(".lock-shard-1-of-1") && err.contains("process 1"),
        "{err}"
    );
    assert!(
        read_cell(dir.path(), "a0_b0").is_none(),
        "no work before the refusal"
    );
}

/// An extension cell starts from the shorter chain with its last pair repeated: in the
/// circular-coplanar model a stop-over pair that lasts exactly one synodic period repeats
/// exactly. The committed 2-pair S2 solution (papers/sail-cyclers/results/s2-simple-earth-mars:
/// pairs within a few 1e-3 TU of the synodic period of 13.4640 TU) mapped to 3 and 7 pairs
/// keeps its β and misses its
/// constraints by about the timing difference — orders of magnitude closer than new legs
/// from a default guess.
#[test]
fn an_extension_repeats_the_last_pair() {
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("papers/sail-cyclers/results/s2-simple-earth-mars");
    let cfg =
        StudyConfig::from_toml(&std::fs::read_to_string(root.join("study.toml")).unwrap()).unwrap();
    let cells = cfg.cells().unwrap();
    let cell = |key: &str| cells.iter().find(|c| c.key == key).unwrap();
    let from = cell("p2").problem.to_chain().unwrap();
    let x = read_cell(&root, "p2").unwrap().x.unwrap();
    let tol = cell("p2").problem.integrator.validation_tol;
    let feas = cell("p2").problem.integrator.feasibility_tol;
    let violation = |chain: &sailcycler::chain::Chain, y: &[f64]| {
        sailcycler::nlp::validate::validate(chain, y, tol, feas)
            .unwrap()
            .max_violation
    };
    assert!(violation(&from, &x) < feas, "the committed p2 solution");
    for (key, bound) in [("p3", 3e-3), ("p7", 2e-2)] {
        let problem = &cell(key).problem;
        let to = problem.to_chain().unwrap();
        let y = map_warm_start(&from, &x, &to, problem, key);
        assert_eq!(y[to.layout().beta()], x[from.layout().beta()]);
        let repeated = violation(&to, &y);
        let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(1);
        let guess = sailcycler::nlp::guess::default_guess(&to, &problem.guess, &mut rng);
        let default = violation(&to, &guess);
        assert!(
            repeated < bound && repeated * 100.0 < default,
            "{key}: repeated pair misses by {repeated:e}, a default guess by {default:e}"
        );
    }
}

/// Per-class sails and periodic closure change the problem, so they change the fingerprint;
/// a single sail and an open chain leave it as it was.
#[test]
fn sails_and_closure_enter_the_fingerprint() {
    let fingerprint = |extra: &str| {
        let cfg = StudyConfig::from_toml(&format!("{GRID}{extra}")).unwrap();
        let cell = cfg.cells().unwrap().into_iter().next().unwrap();
        cell_fingerprint(&cell)
    };
    let plain = fingerprint("");
    assert_eq!(plain, fingerprint("[problem.sails]\nmode = \"single\"\n"));
    let per_class = fingerprint("[problem.sails]\nmode = \"per_class\"\nobjective = \"max\"\n");
    let summed = fingerprint("[problem.sails]\nmode = \"per_class\"\nobjective = \"sum\"\n");
    assert_ne!(plain, per_class);
    assert_ne!(per_class, summed);
    assert_eq!(plain, fingerprint("[problem.closure]\nmode = \"open\"\n"));
    assert_ne!(
        plain,
        fingerprint("[problem.closure]\nmode = \"periodic\"\n")
    );
}
