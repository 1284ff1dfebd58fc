//! A validated transfer problem: what the NLP ([`super::nlp`]) is built from and what a
//! transfer file ([`super::config`]) turns into.

use super::boundary::Boundary;
use crate::leg::LegShape;
use crate::system::StarSystem;
use serde::{Deserialize, Serialize};

/// What is minimised.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Objective {
    /// The time of flight, with the sail's c_sail fixed.
    MinTime,
    /// The sail's c_sail (β), with the time of flight fixed.
    MinBeta,
}

/// How the leg's time grid is parametrised.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TimeGrid {
    /// Segments of equal length `T/n`.
    Uniform,
    /// Segment shares `σ = softmax(w)` with free logits (the last pinned to 0).
    Softmax,
}

/// A validated transfer problem.
#[derive(Debug, Clone, PartialEq)]
pub struct TransferProblem {
    /// What is minimised.
    pub objective: Objective,
    /// Fixed c_sail (min_time) or the starting value of β (min_beta).
    pub c_sail: Option<f64>,
    /// Upper bound of β for min_beta.
    pub c_sail_max: f64,
    /// Departure boundary.
    pub start: Boundary,
    /// Arrival boundary.
    pub target: Boundary,
    /// Lower bound of the time of flight \[TU\].
    pub tof_min: f64,
    /// Upper bound of the time of flight \[TU\].
    pub tof_max: f64,
    /// Segments and cut of the leg.
    pub shape: LegShape,
    /// Time-grid parametrisation.
    pub grid: TimeGrid,
    /// Give IPOPT the exact Hessian (else its limited-memory quasi-Newton).
    pub exact_hessian: bool,
    /// Solver settings.
    pub settings: SolverConfig,
    /// The departure epoch \[TU since the system epoch\]: the fixed one (0 without a
    /// body start), or with a free departure the window's start (the decision vector holds
    /// the epoch itself).
    pub departure_epoch: f64,
    /// The star system of bodies and calendar dates, if any.
    pub system: Option<StarSystem>,
}

/// Solver and multi-start settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SolverConfig {
    /// Number of random starts (default 8).
    pub trials: usize,
    /// Seed of the random starts (default 0).
    pub seed: u64,
    /// IPOPT tolerance (default 1e-9).
    pub tol: f64,
    /// IPOPT iteration limit per start (default 500).
    pub max_iter: u32,
    /// Integrator tolerance of the solver's evaluations (default 1e-12).
    pub integrator_tol: f64,
    /// Integrator tolerance of the independent validation (default 1e-13).
    pub validation_tol: f64,
    /// Largest mismatch a validated transfer may have (default 1e-8).
    pub feasibility_tol: f64,
    /// `"exact"` (the leg's exact Hessian) or `"lbfgs"` (IPOPT's quasi-Newton).
    pub hessian: String,
}

impl Default for SolverConfig {
    fn default() -> Self {
        Self {
            trials: 8,
            seed: 0,
            tol: 1e-9,
            max_iter: 500,
            integrator_tol: 1e-12,
            validation_tol: 1e-13,
            feasibility_tol: 1e-8,
            hessian: "exact".to_owned(),
        }
    }
}

impl TransferProblem {
    /// Days per TU when the problem has a system.
    pub fn time_unit_days(&self) -> Option<f64> {
        self.system.as_ref().map(|s| s.units().time_days())
    }
}
