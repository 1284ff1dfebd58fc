//! Which cells of each slice of a study are done in a results folder, and so which slices a
//! re-submission runs again.

use crate::error::Result;
use crate::study::shard::Shard;
use crate::study::storage::{check_fingerprint, read_cell};
use crate::study::CellSpec;
use serde::Serialize;
use std::path::Path;

/// The cells of one slice `index/count` and which of them have a cell file.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SliceStatus {
    /// The slice, 1 ≤ index ≤ count.
    pub slice: usize,
    /// Cells of the slice.
    pub cells: usize,
    /// Cells with a finished cell file.
    pub done: usize,
    /// Keys of the cells without one, in dependency order.
    pub missing: Vec<String>,
}

impl SliceStatus {
    /// Whether every cell of the slice is done.
    pub fn complete(&self) -> bool {
        self.missing.is_empty()
    }
}

/// The progress of a study in a results folder, slice by slice.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StudyProgress {
    /// Cells of the study.
    pub cells: usize,
    /// Cells done.
    pub done: usize,
    /// Every slice, in order.
    pub slices: Vec<SliceStatus>,
}

impl StudyProgress {
    /// Whether every cell is done.
    pub fn complete(&self) -> bool {
        self.done == self.cells
    }

    /// The slices that still have missing cells (what a re-submission runs).
    pub fn incomplete_slices(&self) -> Vec<usize> {
        self.slices
            .iter()
            .filter(|s| !s.complete())
            .map(|s| s.slice)
            .collect()
    }
}

/// The cells of `cells` (a study's cells in dependency order, [`StudyConfig::cells`]) split
/// into `count` round-robin slices as `--shard I/count` splits them ([`Shard::owns`]), each
/// cell done when `out/cells/<key>.json` exists and parses. A cell file computed for another
/// problem (fingerprint) is an error naming it, as in the run itself.
///
/// [`StudyConfig::cells`]: crate::study::StudyConfig::cells
pub fn slice_status(cells: &[CellSpec], count: usize, out: &Path) -> Result<StudyProgress> {
    let mut slices: Vec<SliceStatus> = (1..=count)
        .map(|slice| SliceStatus {
            slice,
            cells: 0,
            done: 0,
            missing: Vec::new(),
        })
        .collect();
    let mut done = 0;
    for (n, cell) in cells.iter().enumerate() {
        let Some(s) = slices.iter_mut().find(|s| {
            Shard {
                index: s.slice,
                count,
            }
            .owns(n)
        }) else {
            continue;
        };
        s.cells += 1;
        match read_cell(out, &cell.key) {
            Some(r) => {
                check_fingerprint(cell, &r, out)?;
                s.done += 1;
                done += 1;
            }
            None => s.missing.push(cell.key.clone()),
        }
    }
    Ok(StudyProgress {
        cells: cells.len(),
        done,
        slices,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::output::write_json;
    use crate::study::{cell_path, CellResult, StudyConfig};

    const STUDY: &str = r#"[study]
kind = "continuation"
name = "fake"
planets = ["Earth", "Mars"]
n_pairs = 1
vinf_upper_a_km_s = [2.0, 4.0]
vinf_upper_b_km_s = [2.0, 3.0, 4.0]
trials = 1
[problem]
system = "simple"
n_seg = 4
"#;

    /// A cell file that parses (no solve: a fake result with the cell's fingerprint).
    fn fake_cell(dir: &Path, cell: &CellSpec) {
        let r = CellResult {
            key: cell.key.clone(),
            index: cell.index,
            axes: cell.axes,
            beta: Some(0.1),
            solver_beta: Some(0.1),
            source: "trial 0".into(),
            status: "Solve_Succeeded".into(),
            max_violation: Some(0.0),
            converged: Some(true),
            feasible_trials: 1,
            skipped_trials: 0,
            screened_out_trials: 0,
            fingerprint: Some(crate::study::cell_fingerprint(cell)),
            sweep: 0,
            cross_model: None,
            wall_time_s: 0.0,
            core_seconds: None,
            trials: vec![],
            x: None,
        };
        write_json(&cell_path(dir, &cell.key), &r).unwrap();
    }

    #[test]
    fn missing_cells_are_found_in_the_slices_that_own_them() {
        let cells = StudyConfig::from_toml(STUDY).unwrap().cells().unwrap();
        let keys: Vec<&str> = cells.iter().map(|c| c.key.as_str()).collect();
        // dependency order: anti-diagonals; slice I of 3 owns cells I-1 and I+2
        assert_eq!(keys, ["a0_b0", "a0_b1", "a1_b0", "a0_b2", "a1_b1", "a1_b2"]);
        let dir = tempfile::tempdir().unwrap();
        // an empty folder (not even cells/): every slice incomplete
        let p = slice_status(&cells, 3, dir.path()).unwrap();
        assert_eq!((p.cells, p.done), (6, 0));
        assert_eq!(p.incomplete_slices(), [1, 2, 3]);
        // slices 1 and 3 done, slice 2 half done
        for n in [0, 3, 2, 5, 1] {
            fake_cell(dir.path(), &cells[n]);
        }
        let p = slice_status(&cells, 3, dir.path()).unwrap();
        assert_eq!(p.done, 5);
        assert!(!p.complete());
        assert_eq!(p.incomplete_slices(), [2]);
        assert_eq!(p.slices[1].missing, ["a1_b1"]);
        assert_eq!((p.slices[1].cells, p.slices[1].done), (2, 1));
        assert!(p.slices[0].complete() && p.slices[2].complete());
        // the same folder in 2 slices: slice 1 owns cells 0, 2, 4, the missing a1_b1 among them
        let p2 = slice_status(&cells, 2, dir.path()).unwrap();
        assert_eq!(p2.incomplete_slices(), [1]);
        assert_eq!((p2.slices[0].cells, p2.slices[0].done), (3, 2));
        assert!(p2.slices[1].complete());
        // an unparsable file is not a done cell
        std::fs::write(cell_path(dir.path(), "a1_b1"), "{").unwrap();
        assert_eq!(slice_status(&cells, 3, dir.path()).unwrap().done, 5);
        fake_cell(dir.path(), &cells[4]);
        let p = slice_status(&cells, 3, dir.path()).unwrap();
        assert!(p.complete() && p.incomplete_slices().is_empty());
    }

    #[test]
    fn a_cell_of_another_study_is_refused() {
        let cells = StudyConfig::from_toml(STUDY).unwrap().cells().unwrap();
        let other = StudyConfig::from_toml(&STUDY.replace("n_seg = 4", "n_seg = 5"))
            .unwrap()
            .cells()
            .unwrap();
        let dir = tempfile::tempdir().unwrap();
        fake_cell(dir.path(), &other[0]);
        let e = slice_status(&cells, 3, dir.path()).unwrap_err().to_string();
        assert!(e.contains("a0_b0.json") && e.contains("fingerprint"), "{e}");
    }
}
