//! The `t0_sweep` study kind: validation of its fields and template, the departure slices
//! (tiling, keys, windows) and a small end-to-end run that writes grid.csv and the figure.

use sailcycler::study::{outputs, run_study, Shard, StudyConfig, StudyKind};
use sailcycler::system::StarSystem;
use sailcycler::Executor;

const SWEEP: &str = r#"
[study]
kind = "t0_sweep"
name = "test sweep"
departure_from = "2003-01-01"
departure_to = "2003-12-31"
slice_days = 120
trials = 1
[problem]
system = "solar-jpl"
sequence = ["Earth", "Mars", "Earth"]
n_seg = 3
t_max = { synodic_periods = 1 }
[problem.vinf.Earth]
upper_km_s = 5.0
[problem.vinf.Mars]
upper_km_s = 5.0
"#;

fn with(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "{from}");
    text.replacen(from, to, 1)
}

fn error_of(text: &str) -> String {
    match StudyConfig::from_toml(text) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_sweeps_are_refused_naming_the_field() {
    let cases: Vec<(String, &[&str])> = vec![
        (
            with(SWEEP, "\"2003-01-01\"", "\"2003-13-01\""),
            &["study.departure_from", "2003-13-01"],
        ),
        (
            with(SWEEP, "\"2003-12-31\"", "\"2003-02-30\""),
            &["study.departure_to", "2003-02-30"],
        ),
        (
            with(SWEEP, "\"2003-12-31\"", "\"31.12.2003\""),
            &["study.departure_to", "YYYY-MM-DD"],
        ),
        // from ≥ to
        (
            with(SWEEP, "\"2003-12-31\"", "\"2003-01-01\""),
            &["study.departure_to", "after study.departure_from"],
        ),
        (
            with(SWEEP, "\"2003-12-31\"", "\"2002-06-01\""),
            &["study.departure_to", "after"],
        ),
        (
            with(SWEEP, "slice_days = 120", "slice_days = 0"),
            &["study.slice_days", "[1, 364]"],
        ),
        (
            with(SWEEP, "slice_days = 120", "slice_days = -30"),
            &["study.slice_days", "-30"],
        ),
        // longer than the range
        (
            with(SWEEP, "slice_days = 120", "slice_days = 365"),
            &["study.slice_days", "365"],
        ),
        (
            with(SWEEP, "slice_days = 120\n", ""),
            &["study.slice_days", "missing"],
        ),
        (
            with(SWEEP, "departure_from = \"2003-01-01\"\n", ""),
            &["study.departure_from", "missing"],
        ),
        // a system without a calendar
        (
            with(SWEEP, "system = \"solar-jpl\"", "system = \"altaira\""),
            &["problem.system", "altaira", "calendar"],
        ),
        // a range beyond Table 1's validity (the chain of the last slice is refused)
        (
            with(SWEEP, "\"2003-12-31\"", "\"2060-12-31\"")
                .replace("slice_days = 120", "slice_days = 3000"),
            &["t0_window"],
        ),
        // the template must give the chain …
        (
            with(SWEEP, "sequence = [\"Earth\", \"Mars\", \"Earth\"]\n", ""),
            &["problem.sequence", "missing"],
        ),
        (
            with(SWEEP, "t_max = { synodic_periods = 1 }\n", ""),
            &["problem.t_max", "missing"],
        ),
        // … but not the window every cell sets, nor a warm start
        (
            with(
                SWEEP,
                "n_seg = 3\n",
                "n_seg = 3\nt0_window = [\"2003-01-01\", \"2004-01-01\"]\n",
            ),
            &["problem.t0_window", "slice"],
        ),
        (
            with(
                SWEEP,
                "n_seg = 3\n",
                "n_seg = 3\nt0_window_days = [0.0, 100.0]\n",
            ),
            &["problem.t0_window_days"],
        ),
        (
            format!("{SWEEP}[problem.guess]\nwarm_start = \"mit\"\n"),
            &["problem.guess.warm_start"],
        ),
        // fields of other kinds are refused by name
        (
            with(SWEEP, "trials = 1\n", "trials = 1\nplanet = \"Earth\"\n"),
            &["study.planet", "self_cycler"],
        ),
        (
            with(SWEEP, "trials = 1\n", "trials = 1\nn_pairs = 2\n"),
            &["study.n_pairs", "continuation"],
        ),
        (
            with(SWEEP, "trials = 1\n", "trials = 1\nsweeps = 2\n"),
            &["study.sweeps"],
        ),
    ];
    for (text, needles) in cases {
        let e = error_of(&text);
        for n in needles {
            assert!(e.contains(n), "error `{e}` lacks `{n}`");
        }
    }
}

#[test]
fn sweep_fields_are_refused_in_other_kinds() {
    let extension = r#"
[study]
kind = "extension"
name = "x"
planets = ["Earth", "Mars"]
n_pairs_max = 3
slice_days = 100
[problem]
system = "simple"
n_seg = 3
"#;
    let e = error_of(extension);
    assert!(
        e.contains("study.slice_days") && e.contains("t0_sweep"),
        "{e}"
    );
    let e = error_of(&with(
        extension,
        "slice_days = 100",
        "departure_from = \"2000-01-01\"",
    ));
    assert!(e.contains("study.departure_from"), "{e}");
    // a grid study's template may still set its own t0 window, and not the sequence
    let ok = with(extension, "slice_days = 100\n", "").replace(
        "n_seg = 3\n",
        "n_seg = 3\nt0_window = [\"2000-01-01\", \"2001-01-01\"]\n",
    );
    StudyConfig::from_toml(&ok).unwrap();
    let e = error_of(&format!("{ok}sequence = [\"Earth\", \"Mars\"]\n"));
    assert!(e.contains("problem.sequence"), "{e}");
}

#[test]
fn slices_tile_the_range_with_exact_windows() {
    let cfg = StudyConfig::from_toml(SWEEP).unwrap();
    assert_eq!(cfg.study.kind.name(), "t0_sweep");
    let cells = cfg.cells().unwrap();
    // 364 days in slices of 120: 120, 120, 120, 4
    let windows: Vec<[String; 2]> = cells
        .iter()
        .map(|c| c.problem.t0_window.clone().unwrap())
        .collect();
    let expected = [
        ["2003-01-01T00:00:00", "2003-05-01T00:00:00"],
        ["2003-05-01T00:00:00", "2003-08-29T00:00:00"],
        ["2003-08-29T00:00:00", "2003-12-27T00:00:00"],
        ["2003-12-27T00:00:00", "2003-12-31T00:00:00"],
    ];
    assert_eq!(windows, expected.map(|w| w.map(String::from)));
    let keys: Vec<&str> = cells.iter().map(|c| c.key.as_str()).collect();
    assert_eq!(
        keys,
        ["t0_20030101", "t0_20030501", "t0_20030829", "t0_20031227"]
    );
    let system = StarSystem::by_name("solar-jpl").unwrap();
    let u = system.units();
    for (k, c) in cells.iter().enumerate() {
        // each cell's chain is the template's, with the slice as its t0 window
        let chain = c.problem.to_chain().unwrap();
        let [from, to] = &windows[k];
        assert_eq!(chain.t0_window.0, system.time_of_date("", from).unwrap());
        assert_eq!(chain.t0_window.1, system.time_of_date("", to).unwrap());
        assert_eq!(c.problem.sequence, ["Earth", "Mars", "Earth"]);
        assert_eq!(c.index, (k, 0));
        assert!((c.axes.0 - u.nd_to_days(chain.t0_window.0)).abs() < 1e-9);
        // 2003-01-01 is day 1096 after 2000-01-01
        assert!(
            (c.axes.0 - (1096.0 + 120.0 * k as f64)).abs() < 1e-6,
            "{c:?}"
        );
        // warm start from the earlier slice
        let deps: Vec<String> = (k > 0)
            .then(|| keys[k - 1].to_string())
            .into_iter()
            .collect();
        assert_eq!(c.deps, deps);
    }
    // a range of whole slices has no short last slice
    let cfg = StudyConfig::from_toml(&with(SWEEP, "\"2003-12-31\"", "\"2003-12-27\"")).unwrap();
    let cells = cfg.cells().unwrap();
    assert_eq!(cells.len(), 3);
    assert_eq!(
        cells[2].problem.t0_window.clone().unwrap()[1],
        "2003-12-27T00:00:00"
    );
    // the study file written back reads as the same study
    let again = StudyConfig::from_toml(&toml::to_string(&cfg).unwrap()).unwrap();
    assert_eq!(again, cfg);
    assert!(matches!(
        again.study.kind,
        StudyKind::T0Sweep {
            slice_days: 120,
            ..
        }
    ));
}

#[test]
fn a_two_slice_sweep_writes_its_grid_and_figure() {
    let text = with(SWEEP, "\"2003-12-31\"", "\"2003-09-01\"")
        .replace("slice_days = 120", "slice_days = 122")
        .replace(
            "trials = 1",
            "trials = 1\nseeds = [\"continuation\", \"ballistic\"]",
        )
        .replace(
            "[problem.vinf.Earth]",
            "[problem.solver]\nproximal_rounds = 6\n[problem.vinf.Earth]",
        );
    let cfg = StudyConfig::from_toml(&text).unwrap();
    let cells = cfg.cells().unwrap();
    assert_eq!(cells.len(), 2);
    let dir = tempfile::tempdir().unwrap();
    let results = run_study(
        &cfg,
        dir.path(),
        Shard::ALL,
        &Executor::Threads,
        |_, _, _| {},
    )
    .unwrap();
    assert_eq!(results.len(), 2);
    // the second slice started from the first one's solution too: one trial from it moved
    // by the slice offset, one from it clamped, one from the ballistic search if it fits
    assert!(results[1].trials.len() >= 2, "{:?}", results[1].trials);
    let summary = outputs::write_outputs(&cfg, dir.path(), true).unwrap();
    assert_eq!(summary.kind, "t0_sweep");
    assert_eq!(summary.finished, 2);
    let grid = std::fs::read_to_string(dir.path().join("grid.csv")).unwrap();
    let mut lines = grid.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert!(header.ends_with(&[
        "slice_from",
        "slice_to",
        "departure",
        "departure_days",
        "departure_at_edge"
    ]));
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 2);
    for (row, cell) in rows.iter().zip(&cells) {
        assert_eq!(row.len(), header.len());
        assert_eq!(row[col("key")], cell.key);
        let [from, to] = cell.problem.t0_window.clone().unwrap();
        assert_eq!(
            (row[col("slice_from")], row[col("slice_to")]),
            (&*from, &*to)
        );
        if !row[col("beta")].is_empty() {
            // the departure found lies in the slice
            let d: f64 = row[col("departure_days")].parse().unwrap();
            let lo: f64 = row[col("slice_from_days")].parse().unwrap();
            assert!(d >= lo - 1e-6 && d <= lo + 122.0 + 1e-6, "{row:?}");
            assert!(row[col("departure")].starts_with("2003-"), "{row:?}");
        }
    }
    assert!(
        summary.feasible > 0,
        "no feasible slice: {grid}\n(the figure needs one)"
    );
    let minimum = summary.t0_sweep.unwrap().minimum.unwrap();
    assert!(rows
        .iter()
        .any(|r| r[col("key")] == minimum.key && r[col("departure")] == minimum.departure.date));
    for ext in ["png", "svg"] {
        let fig = dir.path().join(format!("figures/beta_vs_departure.{ext}"));
        assert!(std::fs::metadata(&fig).unwrap().len() > 1000, "{fig:?}");
    }
    let svg = std::fs::read_to_string(dir.path().join("figures/beta_vs_departure.svg")).unwrap();
    assert!(svg.contains("2003"), "the x axis is in calendar years");
}
