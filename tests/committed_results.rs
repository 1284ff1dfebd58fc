//! The committed study results stay usable and verified: every
//! `papers/{sail-cyclers,real-dates}/{results,inputs}/*/study.toml` still loads, every cell
//! file that carries a fingerprint matches the fingerprint the current code computes for that
//! cell — so a rerun resumes the folder instead of refusing it as "a different study" (a change
//! to how a problem serialises would break that silently) — and every canonical results
//! folder carries a passing audit of exactly its committed cells.

#[path = "common/backend.rs"]
mod backend;

use sailcycler::study::audit::AuditReport;
use sailcycler::study::{cell_path, check_fingerprint, read_cell, StudyConfig};
use std::path::PathBuf;

#[test]
fn committed_study_folders_load_and_keep_their_fingerprints() {
    let papers = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("papers");
    let (mut studies, mut checked) = (0, 0);
    let mut refused = Vec::new();
    let dirs = [
        "sail-cyclers/results",
        "sail-cyclers/inputs",
        "real-dates/results",
        "real-dates/inputs",
    ]
    .iter()
    .flat_map(|r| std::fs::read_dir(papers.join(r)).expect("results folder"))
    .map(|e| e.unwrap().path());
    for dir in dirs {
        let toml = dir.join("study.toml");
        if !toml.exists() {
            continue;
        }
        let text = std::fs::read_to_string(&toml).unwrap();
        if !backend::loads_in_this_build(&text) {
            continue;
        }
        let cfg = StudyConfig::from_toml(&text)
            .unwrap_or_else(|e| panic!("{} no longer loads: {e}", toml.display()));
        studies += 1;
        for cell in cfg.cells().unwrap() {
            if !cell_path(&dir, &cell.key).exists() {
                continue;
            }
            let result = read_cell(&dir, &cell.key).unwrap_or_else(|| {
                panic!("{} does not parse", cell_path(&dir, &cell.key).display())
            });
            if result.fingerprint.is_some() {
                if let Err(e) = check_fingerprint(&cell, &result, &dir) {
                    refused.push(e.to_string());
                }
                checked += 1;
            }
        }
    }
    assert!(
        refused.is_empty(),
        "{} cells refused:\n{}",
        refused.len(),
        refused.join("\n")
    );
    // the committed folders hold 25+ studies and hundreds of fingerprinted cells; a test that
    // found none would prove nothing
    assert!(studies >= 20, "only {studies} committed studies found");
    assert!(checked >= 100, "only {checked} fingerprinted cells checked");
}

/// The stop-over cell 0/7 of the canonical S3 simple grid (7 pairs, v∞ ≤ 0 km/s at Earth and
/// ≤ 7 km/s at Mars) passes the independent validation at 1e-13 and lies below β = 0.143392,
/// the lowest value of that cell before the stereographic steering coordinates
/// (papers/sail-cyclers/README.md, S3).
#[test]
fn the_stop_over_cycler_of_cell_0_7_validates() {
    use sailcycler::nlp::validate::validate;
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("papers/sail-cyclers/results/s3-simple-earth-mars");
    let cfg =
        StudyConfig::from_toml(&std::fs::read_to_string(dir.join("study.toml")).unwrap()).unwrap();
    let cell = cfg
        .cells()
        .unwrap()
        .into_iter()
        .find(|c| c.key == "a0_b7")
        .expect("cell 0/7");
    let x = read_cell(&dir, "a0_b7").unwrap().x.unwrap();
    let chain = cell.problem.to_chain().unwrap();
    let v = validate(&chain, &x, 1e-13, 1e-8).unwrap();
    assert!(v.feasible, "max violation {}", v.max_violation);
    let beta = chain.objective(&x);
    assert!(beta < 0.143392, "β = {beta}");
}

/// The canonical results folders of the studies (README.md of each paper folder).
const CANONICAL: [&str; 15] = [
    "sail-cyclers/results/s1-earth",
    "sail-cyclers/results/s1-venus",
    "sail-cyclers/results/s1-eden",
    "sail-cyclers/results/s2-simple-earth-mars",
    "sail-cyclers/results/s2-solar-earth-mars",
    "sail-cyclers/results/s2-altaira-eden-yavin",
    "sail-cyclers/results/s3-simple-earth-mars",
    "sail-cyclers/results/s3-solar-earth-mars",
    "sail-cyclers/results/s3-altaira-eden-yavin",
    "real-dates/results/aldrin-2000-2007",
    "real-dates/results/eme-2030-2045",
    "real-dates/results/cycler7-2030-2045",
    "real-dates/results/eme-open",
    "real-dates/results/eme-closed",
    "real-dates/results/eme-sails-sum",
];

/// Every canonical folder holds `audit.json` (`sailcycler audit`), and it is a passing audit of
/// the committed cells themselves: every cell with a solution audited (no sample), none
/// falling or infeasible, each audited objective the one the cell file reports.
#[test]
fn every_canonical_folder_carries_a_passing_audit_of_its_cells() {
    let papers = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("papers");
    for rel in CANONICAL {
        let dir = papers.join(rel);
        let cfg = StudyConfig::from_toml(&std::fs::read_to_string(dir.join("study.toml")).unwrap())
            .unwrap_or_else(|e| panic!("{rel}/study.toml: {e}"));
        let text = std::fs::read_to_string(dir.join("audit.json"))
            .unwrap_or_else(|e| panic!("{rel}/audit.json: {e}"));
        let report: AuditReport = serde_json::from_str(&text).unwrap();
        assert!(
            report.all_pass(),
            "{rel}: {} fall, {} infeasible",
            report.fell,
            report.infeasible
        );
        assert_eq!(report.sample, None, "{rel}: a sample, not every cell");
        let stored: Vec<(String, f64)> = cfg
            .cells()
            .unwrap()
            .iter()
            .filter_map(|c| read_cell(&dir, &c.key))
            .filter_map(|r| Some((r.key, r.beta?)))
            .collect();
        assert!(!stored.is_empty(), "{rel}: no cells");
        assert_eq!(report.audited.len(), stored.len(), "{rel}: audited cells");
        for (a, (key, beta)) in report.audited.iter().zip(&stored) {
            assert_eq!(&a.key, key, "{rel}");
            assert!(
                (a.stored - beta).abs() <= 1e-12 * beta.abs(),
                "{rel} {key}: audited {} but the cell reports {beta}",
                a.stored
            );
        }
    }
}

/// The canonical S3 continuation grids are monotone: no cell's β lies above a tighter
/// neighbour's (cell (i, j) has looser v∞ caps than (i − 1, j) and (i, j − 1), whose points are
/// feasible in it), read from the cell files with the studies' margin (10⁻⁹ relative).
#[test]
fn the_canonical_continuation_grids_are_monotone() {
    let papers = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("papers");
    for grid in [
        "s3-simple-earth-mars",
        "s3-solar-earth-mars",
        "s3-altaira-eden-yavin",
    ] {
        let dir = papers.join("sail-cyclers/results").join(grid);
        let cfg = StudyConfig::from_toml(&std::fs::read_to_string(dir.join("study.toml")).unwrap())
            .unwrap();
        let beta: std::collections::HashMap<(usize, usize), f64> = cfg
            .cells()
            .unwrap()
            .iter()
            .map(|c| (c.index, read_cell(&dir, &c.key).unwrap().beta.unwrap()))
            .collect();
        for (&(i, j), &b) in &beta {
            for n in [
                i.checked_sub(1).map(|i| (i, j)),
                j.checked_sub(1).map(|j| (i, j)),
            ]
            .into_iter()
            .flatten()
            {
                let tighter = beta[&n];
                assert!(
                    b <= tighter * (1.0 + 1e-9) + 1e-12,
                    "{grid}: a{i}_b{j} β = {b} above its tighter neighbour {n:?} ({tighter})"
                );
            }
        }
    }
}
