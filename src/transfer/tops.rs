//! The TOPS solar-sail problems (pykep 3.0.1's `pykep.trajopt.gym.tops_ss`, data
//! `_tops_ss.json`, papers/tops/README.md) as transfers.
//!
//! pykep's problem, reproduced here: rescale the data (μ given, lengths in any unit) to
//! ```text
//! L = |r_s|,  TIME = sqrt(L³/μ),  V = L/TIME,  ACC = V/TIME
//! x_s = [r_s/L, v_s/V],  x_f = [r_f/L, v_f/V],  c = c_sail/ACC,  T ∈ tof_bounds/TIME
//! ```
//! then minimise `T` (fixed by the data: `tof_bounds` has equal ends, so the problem is
//! to find a feasible steering) over a 10-segment ZOH leg on a uniform grid with cut 0.5,
//! the cone in `[−π/2 + 10⁻³, π/2 − 10⁻³]`, the clock in `[0, 2π]`, subject to the six
//! mismatch equalities, with the dynamics `r'' = −r/|r|³ + c cos²a/|r|² n̂`. Note that this
//! scaling makes the sail's acceleration `c_sail L²/|r|²` in the data's units (`c_sail` at
//! `|r| = L`), not `c_sail/|r|²`, when `|r_s| ≠ 1` (P5: `L = 0.7`).

use super::boundary::Boundary;
use super::config::SolverConfig;
use super::nlp::{Objective, TimeGrid, TransferProblem};
use crate::error::{Error, Result};
use crate::leg::LegShape;
use nalgebra::Vector6;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;

/// One TOPS solar-sail problem as stored in `_tops_ss.json`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct TopsEntry {
    /// Start state.
    pub state_s: Vec<f64>,
    /// Target state.
    pub state_f: Vec<f64>,
    /// Sail characteristic acceleration.
    pub c_sail: f64,
    /// Gravitational parameter.
    pub mu: f64,
    /// Description.
    pub info: String,
    /// Time-of-flight bounds.
    pub tof_bounds: [f64; 2],
    /// Published direct-method value (0 when none is given).
    pub solution_direct: f64,
}

/// The problems `P0 … P5` of a `_tops_ss.json` file, by name.
pub fn load(path: &Path) -> Result<BTreeMap<String, TopsEntry>> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.into(),
        source,
    })?;
    Ok(serde_json::from_str(&text)?)
}

/// pykep's units of a TOPS problem: `(L, TIME, V, ACC)`.
pub fn units(entry: &TopsEntry) -> (f64, f64, f64, f64) {
    let l = Vector6::from_column_slice(&entry.state_s)
        .fixed_rows::<3>(0)
        .norm();
    let time = (l.powi(3) / entry.mu).sqrt();
    let v = l / time;
    (l, time, v, v / time)
}

/// The TOPS problem `entry` as a transfer with `n_seg` uniform segments (pykep's default
/// is 10) and the given solver settings. With `min_time_from` = `Some(f)` the time of
/// flight is freed to `[f · T_max, T_max]` (the minimum-time variant, for the published
/// direct value); otherwise it is fixed as in the data.
pub fn problem(
    name: &str,
    entry: &TopsEntry,
    n_seg: usize,
    settings: SolverConfig,
    min_time_from: Option<f64>,
) -> Result<TransferProblem> {
    for (field, x) in [("state_s", &entry.state_s), ("state_f", &entry.state_f)] {
        if x.len() != 6 || x.iter().any(|v| !v.is_finite()) {
            return Err(Error::invalid(
                format!("{name}.{field}"),
                format!("{x:?}"),
                "6 finite numbers",
            ));
        }
    }
    if !(entry.mu > 0.0 && entry.mu.is_finite()) {
        return Err(Error::invalid(format!("{name}.mu"), entry.mu, "> 0"));
    }
    if !(entry.c_sail > 0.0 && entry.c_sail.is_finite()) {
        return Err(Error::invalid(
            format!("{name}.c_sail"),
            entry.c_sail,
            "> 0",
        ));
    }
    let [lo, hi] = entry.tof_bounds;
    if !(lo > 0.0 && hi >= lo && hi.is_finite()) {
        return Err(Error::invalid(
            format!("{name}.tof_bounds"),
            format!("{:?}", entry.tof_bounds),
            "0 < lo ≤ hi",
        ));
    }
    if let Some(f) = min_time_from {
        if !(f > 0.0 && f <= 1.0) {
            return Err(Error::invalid("min_time_from", f, "0 < f ≤ 1"));
        }
    }
    let (l, time, v, acc) = units(entry);
    let scale = |x: &[f64]| Vector6::from_fn(|d, _| x[d] / if d < 3 { l } else { v });
    let (tof_min, tof_max) = match min_time_from {
        Some(f) => (f * hi / time, hi / time),
        None => (lo / time, hi / time),
    };
    Ok(TransferProblem {
        objective: Objective::MinTime,
        c_sail: Some(entry.c_sail / acc),
        c_sail_max: 1.0_f64.max(entry.c_sail / acc),
        start: Boundary::Fixed(scale(&entry.state_s)),
        target: Boundary::Fixed(scale(&entry.state_f)),
        tof_min,
        tof_max,
        shape: LegShape::new(n_seg, 0.5).map_err(|_| Error::invalid("n_seg", n_seg, "≥ 1"))?,
        grid: TimeGrid::Uniform,
        exact_hessian: settings.hessian == "exact",
        settings,
        departure_epoch: 0.0,
        system: None,
    })
}
