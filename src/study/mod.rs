//! Cycler studies (docs/studies.md): self-cycler grids, stop-over extension and v∞
//! continuation, run like a real tool — progress bar, one atomically written result file
//! per finished cell, resume after an interruption, `--shard I/N` slices and a merge step.
//!
//! Study file (TOML):
//! ```toml
//! [study]
//! kind = "continuation"          # self_cycler | extension | continuation
//! name = "simple-earth-mars-7"
//! trials = 32                    # N_multi per cell
//! planets = ["Earth", "Mars"]    # extension / continuation: A, B
//! n_pairs = 7                    # continuation
//! vinf_upper_a_km_s = [0, 1, 2]  # continuation grid (axis i, planet A)
//! vinf_upper_b_km_s = [0, 1, 2]  # continuation grid (axis j, planet B)
//! # self_cycler: planet = "Earth", n_legs = [3, 4], vinf_lower_km_s = [0.5, 1.0]
//! # extension:   n_pairs_max = 7
//! [study.perturbation]           # optional, see nlp::guess::PerturbationSizes
//! [problem]                      # template: system, n_seg, cut, r_p_min, guess, solver, integrator
//! system = "simple"
//! n_seg = 10
//! ```
//! Cell dependencies (warm starts): extension level n ← level n − 1; continuation cell
//! (i, j) ← (i − 1, j) and (i, j − 1), whose solutions are also kept as candidates (they are
//! feasible for the relaxed bounds), so a cell never reports a β worse than its neighbours'.
//! Self-cycler cells are independent.

pub mod audit;
pub mod cells;
pub mod compare;
pub mod departure;
#[cfg(feature = "plots")]
mod figures;
pub use crate::nlp::multistart;
pub mod outputs;
pub mod run;
pub mod shard;
pub mod slices;
pub mod slurm;
pub mod spec;
pub mod storage;
pub mod sweep;

pub use cells::{cell_fingerprint, CellSpec, RESULT_FORMAT};
pub use run::{map_warm_start, run_study, solve_cell};
pub use shard::Shard;
pub use spec::{SeedKind, StudyConfig, StudyKind, StudySpec, BALLISTIC_SEED_SLACK_KM_S};
pub use storage::{
    cell_path, check_fingerprint, read_cell, read_cell_at, CellResult, TrialSummary,
};
