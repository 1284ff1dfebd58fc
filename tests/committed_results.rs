//! The committed study results stay usable: every `papers/{sail-cyclers,real-dates}/results/*/study.toml`
//! still loads, and every cell file that carries a fingerprint matches the fingerprint the
//! current code computes for that cell — so a rerun resumes the folder instead of refusing it
//! as "a different study" (a change to how a problem serialises would break that silently).

#[path = "common/backend.rs"]
mod backend;

use sailcycler::study::{cell_path, check_fingerprint, read_cell, StudyConfig};
use std::path::PathBuf;

#[test]
fn committed_study_folders_load_and_keep_their_fingerprints() {
    let papers = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("papers");
    let (mut studies, mut checked) = (0, 0);
    let mut refused = Vec::new();
    let dirs = ["sail-cyclers/results", "real-dates/results"]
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

/// The lowest known cycler of the stop-over cell 0/7 (simple model, 7 pairs, v∞ ≤ 0 km/s at
/// Earth and ≤ 7 km/s at Mars; papers/sail-cyclers/README.md, sixteenth session) passes the
/// independent validation at 1e-13 and lies more than 5 % below the 32-trial grid's β of the
/// same cell — the claim that the grid's stop-over row is too high from 0/7 on.
#[test]
fn the_lower_stop_over_cycler_of_cell_0_7_validates() {
    use sailcycler::nlp::validate::validate;
    let results = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("papers/sail-cyclers/results");
    let dir = results.join("s3-simple-stopover-row-32-floor-kept");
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
    let grid = read_cell(&results.join("s3-simple-earth-mars-grid-32"), "a0_b7")
        .unwrap()
        .beta
        .unwrap();
    assert!((beta - 0.143392).abs() < 1e-6, "β = {beta}");
    assert!(beta < 0.95 * grid, "β = {beta} against the grid's {grid}");
}
