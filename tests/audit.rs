//! `sailcycler audit`: a stored point that is not a minimum falls, a minimum passes, a point
//! that fails the re-propagation is infeasible, `--update` replaces a falling cell by its
//! re-solved point, samples are seeded, and options out of range are refused.

use sailcycler::study::audit::{audit_study, AuditOptions, Verdict};
use sailcycler::study::{read_cell, CellResult, StudyConfig};
use sailcycler::Executor;
use std::path::{Path, PathBuf};

/// A results folder in a temporary directory holding cells n3_v0.5 and n3_v1 of the canonical
/// S1 Earth grid, with n3_v1's solution replaced by that of n3_v1.5 (v∞ ≥ 1.5 km/s satisfies
/// n3_v1's v∞ ≥ 1 km/s, so it is feasible there, but β = 0.065 against the cell's 0.0436).
fn folder_with_a_non_minimum() -> (tempfile::TempDir, StudyConfig, f64) {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("papers/sail-cyclers/results/s1-earth");
    let tmp = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(tmp.path().join("cells")).unwrap();
    std::fs::copy(src.join("study.toml"), tmp.path().join("study.toml")).unwrap();
    let cell = |k: &str| read_cell(&src, k).unwrap();
    let write = |r: &CellResult| {
        let path = tmp.path().join("cells").join(format!("{}.json", r.key));
        std::fs::write(path, serde_json::to_string(r).unwrap()).unwrap();
    };
    write(&cell("n3_v0.5"));
    let (mut r, looser) = (cell("n3_v1"), cell("n3_v1.5"));
    let optimum = r.beta.unwrap();
    r.x = looser.x;
    r.beta = looser.beta;
    write(&r);
    let cfg =
        StudyConfig::from_toml(&std::fs::read_to_string(src.join("study.toml")).unwrap()).unwrap();
    (tmp, cfg, optimum)
}

/// A plain audit (default options, threads) of the folder `dir`.
fn plain_audit(cfg: &StudyConfig, dir: &Path) -> sailcycler::study::audit::AuditReport {
    audit_study(
        cfg,
        dir,
        &AuditOptions::default(),
        &Executor::Threads,
        |_, _, _| {},
    )
    .unwrap()
}

fn beta_of(dir: &Path, key: &str) -> f64 {
    read_cell(dir, key).unwrap().beta.unwrap()
}

#[test]
fn a_non_minimum_falls_and_an_update_replaces_it() {
    let (tmp, cfg, optimum) = folder_with_a_non_minimum();
    let dir: PathBuf = tmp.path().into();
    let stored = beta_of(&dir, "n3_v1");
    let report = plain_audit(&cfg, &dir);
    assert_eq!(report.audited.len(), 2);
    let by_key = |k: &str| report.audited.iter().find(|a| a.key == k).unwrap().clone();
    assert_eq!(by_key("n3_v0.5").verdict, Verdict::Pass);
    let fallen = by_key("n3_v1");
    assert_eq!(fallen.verdict, Verdict::Falls, "{fallen:?}");
    assert!(fallen.drop.unwrap() > 0.01, "{fallen:?}");
    assert!(!report.all_pass());
    assert_eq!((report.fell, report.passed, report.updated), (1, 1, 0));
    assert_eq!(
        beta_of(&dir, "n3_v1"),
        stored,
        "a plain audit writes nothing"
    );
    assert!(report.to_markdown().contains("| n3_v1 |"));

    let opts = AuditOptions {
        update: true,
        ..AuditOptions::default()
    };
    let report = audit_study(&cfg, &dir, &opts, &Executor::Threads, |_, _, _| {}).unwrap();
    assert!(report.all_pass(), "{}", report.to_markdown());
    assert_eq!(report.updated, 1);
    let updated = read_cell(&dir, "n3_v1").unwrap();
    assert_eq!(updated.source, "re-solved from the stored point");
    assert!(
        (updated.beta.unwrap() - optimum).abs() < 1e-6,
        "{} vs the grid's {optimum}",
        updated.beta.unwrap()
    );
    let again = plain_audit(&cfg, &dir);
    assert!(again.all_pass(), "the updated folder audits clean");
}

#[test]
fn a_point_off_its_constraints_is_infeasible() {
    let (tmp, cfg, _) = folder_with_a_non_minimum();
    let dir: PathBuf = tmp.path().into();
    let mut r = read_cell(&dir, "n3_v0.5").unwrap();
    let x = r.x.as_mut().unwrap();
    let last = x.len() - 1;
    x[last] += 0.05; // a v∞ component of the last node: the flyby no longer matches
    std::fs::write(
        dir.join("cells/n3_v0.5.json"),
        serde_json::to_string(&r).unwrap(),
    )
    .unwrap();
    let opts = AuditOptions {
        sample: Some(1),
        ..AuditOptions::default()
    };
    // the seeded sample of one: find the seed that picks n3_v0.5 (the first cell)
    let report = (0..20)
        .map(|seed| {
            let o = AuditOptions { seed, ..opts };
            audit_study(&cfg, &dir, &o, &Executor::Threads, |_, _, _| {}).unwrap()
        })
        .find(|r| r.audited[0].key == "n3_v0.5")
        .expect("a seed that samples n3_v0.5");
    assert_eq!(report.audited.len(), 1);
    assert_eq!(report.audited[0].verdict, Verdict::Infeasible);
    assert!(report.audited[0].stored_max_violation > 1e-8);
    assert_eq!(report.infeasible, 1);
    // and the same seed picks the same cell again
    let same = audit_study(
        &cfg,
        &dir,
        &AuditOptions {
            seed: report.seed,
            ..opts
        },
        &Executor::Threads,
        |_, _, _| {},
    )
    .unwrap();
    assert_eq!(same.audited[0].key, "n3_v0.5");
}

#[test]
fn options_out_of_range_are_refused() {
    for (opts, field) in [
        (
            AuditOptions {
                sample: Some(0),
                ..AuditOptions::default()
            },
            "--sample",
        ),
        (
            AuditOptions {
                tolerance: f64::NAN,
                ..AuditOptions::default()
            },
            "--tolerance",
        ),
        (
            AuditOptions {
                jobs: 0,
                ..AuditOptions::default()
            },
            "--jobs",
        ),
    ] {
        let err = opts.validate().unwrap_err().to_string();
        assert!(err.contains(field), "{err}");
    }
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_sailcycler"))
        .args([
            "audit",
            "papers/sail-cyclers/results/s1-earth",
            "--sample",
            "0",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.starts_with("error: ") && err.contains("--sample"),
        "{err}"
    );
}

#[path = "common/continuation.rs"]
mod continuation;

/// A carrying audit gives a continuation cell without a solution its tighter neighbour's
/// point, re-solves it there, and leaves the grid audited and monotone.
#[test]
fn a_carry_fills_a_cell_from_its_tighter_neighbour_and_leaves_the_grid_monotone() {
    let cfg = StudyConfig::from_toml(continuation::CONTINUATION).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    sailcycler::study::run_study(
        &cfg,
        dir,
        sailcycler::study::Shard::ALL,
        &Executor::Threads,
        |_, _, _| {},
    )
    .unwrap();
    let solved = beta_of(dir, "a1_b1");
    let mut r = read_cell(dir, "a1_b1").unwrap();
    (r.x, r.beta) = (None, None);
    std::fs::write(
        dir.join("cells/a1_b1.json"),
        serde_json::to_string(&r).unwrap(),
    )
    .unwrap();

    let opts = AuditOptions {
        carry: true,
        ..AuditOptions::default()
    };
    let order = std::sync::Mutex::new(Vec::new());
    let report = audit_study(&cfg, dir, &opts, &Executor::Threads, |_, _, a| {
        order.lock().unwrap().push(a.key.clone())
    })
    .unwrap();
    assert!(report.all_pass(), "{}", report.to_markdown());
    assert_eq!(report.audited.len(), 4);
    let order = order.into_inner().unwrap();
    assert_eq!(order[0], "a0_b0", "the tightest cell first: {order:?}");
    assert_eq!(order[3], "a1_b1", "the loosest cell last: {order:?}");
    let a11 = report.audited.iter().find(|a| a.key == "a1_b1").unwrap();
    let from = a11
        .carried_from
        .clone()
        .expect("a1_b1 took a neighbour's point");
    assert!(from == "a0_b1" || from == "a1_b0", "{from}");
    assert_eq!(report.carried, 1);
    let filled = read_cell(dir, "a1_b1").unwrap();
    assert!(
        filled.source.ends_with(&format!("neighbour {from}")),
        "{}",
        filled.source
    );
    let b11 = filled.beta.unwrap();
    for k in ["a0_b1", "a1_b0"] {
        assert!(b11 <= beta_of(dir, k) * (1.0 + 1e-9), "{b11} above {k}");
    }
    assert!(b11 <= solved + 1e-6, "{b11} vs the study's own {solved}");
    let s = sailcycler::study::outputs::write_outputs(&cfg, dir, false).unwrap();
    assert_eq!((s.finished, s.monotonicity_violations), (4, 0));
    let again = plain_audit(&cfg, dir);
    assert!(again.all_pass(), "{}", again.to_markdown());
}

#[test]
fn a_carry_is_refused_outside_a_continuation_grid_and_with_a_sample() {
    let (tmp, cfg, _) = folder_with_a_non_minimum();
    let opts = AuditOptions {
        carry: true,
        ..AuditOptions::default()
    };
    let err = audit_study(&cfg, tmp.path(), &opts, &Executor::Threads, |_, _, _| {})
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("--carry") && err.contains("self_cycler"),
        "{err}"
    );
    let err = AuditOptions {
        sample: Some(3),
        ..opts
    }
    .validate()
    .unwrap_err()
    .to_string();
    assert!(err.contains("--sample") && err.contains("--carry"), "{err}");
}
