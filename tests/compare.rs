//! `sailcycler compare` and `study::compare`: two results folders matched cell by cell, the
//! relative change, the summary counts, the CSV/Markdown outputs, a sub-grid matched to the
//! full grid by axis values, and refusals (different kinds, no shared cell, bad labels) that
//! name what is wrong.

use sailcycler::study::compare::compare;
use sailcycler::study::storage::CellResult;
use std::path::Path;
use std::process::Command;

#[path = "common/continuation.rs"]
mod continuation;

const STUDY: &str = continuation::CONTINUATION;

/// A results folder of `study` with the cells `betas` (key, β; `None`: no feasible point).
fn folder(dir: &Path, study: &str, betas: &[(&str, Option<f64>)]) {
    std::fs::create_dir_all(dir.join("cells")).unwrap();
    std::fs::write(dir.join("study.toml"), study).unwrap();
    let cfg = sailcycler::study::StudyConfig::from_toml(study).unwrap();
    for c in cfg.cells().unwrap() {
        let Some(&(_, beta)) = betas.iter().find(|(k, _)| *k == c.key) else {
            continue;
        };
        let r = CellResult {
            key: c.key.clone(),
            index: c.index,
            axes: c.axes,
            beta,
            solver_beta: beta,
            source: "trial 0".into(),
            status: "Solve_Succeeded".into(),
            max_violation: beta.map(|_| 1e-12),
            converged: Some(beta.is_some()),
            feasible_trials: usize::from(beta.is_some()),
            skipped_trials: 0,
            screened_out_trials: 0,
            fingerprint: None,
            sweep: 0,
            cross_model: None,
            wall_time_s: 1.0,
            core_seconds: None,
            trials: vec![],
            x: None,
        };
        std::fs::write(
            dir.join("cells").join(format!("{}.json", c.key)),
            serde_json::to_string(&r).unwrap(),
        )
        .unwrap();
    }
}

/// The comparison of two fresh folders of `a` = (study, cells) and `b`, labelled `labels`.
fn compared(
    a: (&str, &[(&str, Option<f64>)]),
    b: (&str, &[(&str, Option<f64>)]),
    labels: [&str; 2],
) -> sailcycler::study::compare::Comparison {
    let t = tempfile::tempdir().unwrap();
    let dirs = [t.path().join("a"), t.path().join("b")];
    folder(&dirs[0], a.0, a.1);
    folder(&dirs[1], b.0, b.1);
    compare(&dirs[0], &dirs[1], labels).unwrap()
}

#[test]
fn cells_of_one_grid_are_matched_and_the_change_is_b_over_a_minus_one() {
    let a = [
        ("a0_b0", Some(0.2)),
        ("a1_b0", Some(0.1)),
        ("a0_b1", Some(0.1)),
        ("a1_b1", None),
    ];
    let b = [
        ("a0_b0", Some(0.21)),
        ("a1_b0", Some(0.09)),
        ("a1_b1", Some(0.05)),
    ];
    let cmp = compared((STUDY, &a), (STUDY, &b), ["open", "closed"]);
    assert_eq!(cmp.rows.len(), 4);
    let row = |k: &str| cmp.rows.iter().find(|r| r.key == k).unwrap();
    assert!((row("a0_b0").relative_change().unwrap() - 0.05).abs() < 1e-12);
    assert!((row("a1_b0").relative_change().unwrap() + 0.1).abs() < 1e-12);
    assert_eq!(row("a0_b1").value, [Some(0.1), None]);
    assert_eq!(row("a1_b1").relative_change(), None);
    let s = cmp.summary();
    assert_eq!((s.cells, s.both, s.lower, s.higher), (4, 2, 1, 1));
    let [lo, _, hi] = s.relative_change.unwrap();
    assert!((lo + 0.1).abs() < 1e-12 && (hi - 0.05).abs() < 1e-12);
    let csv = cmp.csv();
    assert!(csv.starts_with(
        "key,i,j,vinf_upper_a_km_s,vinf_upper_b_km_s,value_open,value_closed,relative_change"
    ));
    assert_eq!(csv.lines().count(), 5);
    let md = cmp.markdown();
    assert!(md.contains("+5.00 %") && md.contains("-10.00 %"), "{md}");
    assert!(
        md.contains("1 lower and 1 higher in closed than in open"),
        "{md}"
    );
}

/// A rerun of a sub-grid (here the row v∞,Earth ≤ 4 km/s, whose keys are a0_b0, a0_b1)
/// compares with the full grid's cells of the same bounds (a1_b0, a1_b1), under A's keys.
#[test]
fn a_sub_grid_is_matched_to_the_full_grid_by_axis_values() {
    let a = [
        ("a0_b0", Some(0.3)),
        ("a1_b0", Some(0.2)),
        ("a1_b1", Some(0.1)),
    ];
    let row = STUDY.replace(
        "vinf_upper_a_km_s = [2.0, 4.0]",
        "vinf_upper_a_km_s = [4.0]",
    );
    let b = [("a0_b0", Some(0.19)), ("a0_b1", Some(0.1))];
    let cmp = compared((STUDY, &a), (&row, &b), ["full", "row"]);
    let keys: Vec<&str> = cmp.rows.iter().map(|r| r.key.as_str()).collect();
    assert_eq!(keys, ["a1_b0", "a1_b1"]);
    assert_eq!(cmp.rows[0].axes, (4.0, 2.0));
    assert_eq!(cmp.rows[0].value, [Some(0.2), Some(0.19)]);
    assert!((cmp.rows[0].relative_change().unwrap() + 0.05).abs() < 1e-12);
    assert_eq!(cmp.rows[1].relative_change(), Some(0.0));
    let s = cmp.summary();
    assert_eq!((s.cells, s.both, s.lower, s.higher), (2, 2, 1, 0));
}

#[test]
fn different_grids_and_kinds_are_refused_by_name() {
    let t = tempfile::tempdir().unwrap();
    let (a, b, c) = (t.path().join("a"), t.path().join("b"), t.path().join("c"));
    folder(&a, STUDY, &[("a0_b0", Some(0.2))]);
    // the same keys over other v∞ bounds share no cell: nothing to compare
    folder(
        &b,
        &STUDY.replace(
            "vinf_upper_a_km_s = [2.0, 4.0]",
            "vinf_upper_a_km_s = [1.0, 3.0]",
        ),
        &[("a0_b0", Some(0.2))],
    );
    let e = compare(&a, &b, ["a", "b"]).unwrap_err().to_string();
    assert!(e.contains("none in common"), "{e}");
    let extension =
        "[study]\nkind = \"extension\"\nname = \"x\"\nplanets = [\"Earth\", \"Mars\"]\n\
                     n_pairs_max = 2\ntrials = 1\n[problem]\nsystem = \"simple\"\nn_seg = 4\n";
    folder(&c, extension, &[("p1", Some(0.3))]);
    let e = compare(&a, &c, ["a", "c"]).unwrap_err().to_string();
    assert!(e.contains("study.kind"), "{e}");
    let e = compare(&a, &t.path().join("missing"), ["a", "m"])
        .unwrap_err()
        .to_string();
    assert!(e.contains("study.toml"), "{e}");
}

#[test]
fn the_command_writes_its_table_csv_and_figure_and_refuses_bad_labels() {
    let t = tempfile::tempdir().unwrap();
    let (a, b, out) = (t.path().join("a"), t.path().join("b"), t.path().join("out"));
    folder(&a, STUDY, &[("a0_b0", Some(0.2)), ("a1_b1", Some(0.1))]);
    folder(&b, STUDY, &[("a0_b0", Some(0.19)), ("a1_b1", Some(0.1))]);
    let bin = env!("CARGO_BIN_EXE_sailcycler");
    let o = Command::new(bin)
        .args(["compare", a.to_str().unwrap(), b.to_str().unwrap()])
        .args(["--labels", "old,new", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("| a0_b0 | 2 | 2 | 0.200000 | 0.190000 | -5.00 % |"),
        "{stdout}"
    );
    for f in ["compare.csv", "compare.md", "compare.png", "compare.svg"] {
        assert!(out.join(f).exists(), "{f}");
    }
    let o = Command::new(bin)
        .args([
            "compare",
            a.to_str().unwrap(),
            b.to_str().unwrap(),
            "--labels",
            "old",
        ])
        .output()
        .unwrap();
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("--labels") && e.contains("two non-empty labels"),
        "{e}"
    );
}
