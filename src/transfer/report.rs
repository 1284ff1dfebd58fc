//! The JSON report of a solved transfer (docs/transfer.md).

use super::nlp::{Objective, TransferProblem};
use super::solve::{MultiStart, TransferValidation};
use serde::{Deserialize, Serialize};

/// One constant-steering segment of the reported transfer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SegmentReport {
    /// Start time of the segment \[TU from departure\].
    pub t_start: f64,
    /// Duration \[TU\].
    pub duration: f64,
    /// Cone angle \[deg\] (negative: the same direction as |a| with the clock shifted by 180°).
    pub cone_deg: f64,
    /// Clock angle \[deg\].
    pub clock_deg: f64,
}

/// The best validated transfer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TransferSolution {
    /// Objective value (T in TU, or β).
    pub objective: f64,
    /// Time of flight \[TU\].
    pub tof: f64,
    /// Time of flight \[days\] (with a system).
    pub tof_days: Option<f64>,
    /// The sail's c_sail (β).
    pub c_sail: f64,
    /// Departure epoch \[TU since the system epoch; 0 without a system\] (a decision
    /// variable with `start.epoch_window`).
    pub departure_tu: f64,
    /// Departure date (TDB), with a system that has a calendar.
    pub departure_date: Option<String>,
    /// Arrival date (TDB), with a system that has a calendar.
    pub arrival_date: Option<String>,
    /// Departure state.
    pub start_state: Vec<f64>,
    /// Arrival state.
    pub target_state: Vec<f64>,
    /// The steering profile.
    pub segments: Vec<SegmentReport>,
    /// Independent validation of this transfer.
    pub validation: TransferValidation,
    /// The decision vector.
    pub y: Vec<f64>,
}

/// Summary of one trial.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrialSummary {
    /// Trial index.
    pub trial: usize,
    /// IPOPT's return status.
    pub status: String,
    /// IPOPT iterations.
    pub iterations: usize,
    /// Wall time \[s\].
    pub wall_s: f64,
    /// Objective at the final point.
    pub objective: f64,
    /// Validated mismatch `max |mc_i|` (absent when the re-propagation failed).
    pub max_mismatch: Option<f64>,
    /// Validated feasible.
    pub feasible: bool,
    /// Starts drawn and refused before this trial's start (its leg could not be propagated).
    #[serde(default)]
    pub redraws: usize,
}

/// The report of a transfer solve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TransferReport {
    /// Name of the problem (file stem or TOPS name).
    pub name: String,
    /// `"min_time"` or `"min_beta"`.
    pub objective: String,
    /// Segments of the leg.
    pub n_seg: usize,
    /// Time-of-flight bounds \[TU\].
    pub tof_bounds: [f64; 2],
    /// Random starts.
    pub trials: usize,
    /// Seed of the starts.
    pub seed: u64,
    /// Trials validated feasible.
    pub feasible_trials: usize,
    /// The best validated transfer (absent when no trial is feasible).
    pub best: Option<TransferSolution>,
    /// Every trial.
    pub trial_summaries: Vec<TrialSummary>,
}

impl TransferReport {
    /// The report of `result` for `problem`.
    pub fn new(name: &str, problem: &TransferProblem, result: &MultiStart) -> Self {
        let s = &problem.settings;
        let best = result.best.map(|b| {
            let t = &result.trials[b];
            let p = problem.point(&t.y);
            let l = problem.layout();
            let segments = (0..l.n)
                .map(|i| SegmentReport {
                    t_start: p.times[i],
                    duration: p.times[i + 1] - p.times[i],
                    cone_deg: p.controls[i][0].to_degrees(),
                    clock_deg: p.controls[i][1].to_degrees(),
                })
                .collect();
            let tof = t.y[l.tof()];
            let departure = l.departure.map_or(problem.departure_epoch, |s| t.y[s]);
            let date = |t: f64| problem.system.as_ref().and_then(|s| s.date_of_time(t));
            TransferSolution {
                objective: t.objective,
                tof,
                tof_days: problem.time_unit_days().map(|d| tof * d),
                c_sail: p.beta,
                departure_tu: departure,
                departure_date: date(departure),
                arrival_date: date(departure + tof),
                start_state: p.start.x.as_slice().to_vec(),
                target_state: p.target.x.as_slice().to_vec(),
                segments,
                validation: t.validation.clone().expect("the best trial is validated"),
                y: t.y.clone(),
            }
        });
        Self {
            name: name.to_owned(),
            objective: match problem.objective {
                Objective::MinTime => "min_time",
                Objective::MinBeta => "min_beta",
            }
            .to_owned(),
            n_seg: problem.shape.n_seg,
            tof_bounds: [problem.tof_min, problem.tof_max],
            trials: s.trials,
            seed: s.seed,
            feasible_trials: result.trials.iter().filter(|t| t.feasible()).count(),
            best,
            trial_summaries: result
                .trials
                .iter()
                .map(|t| TrialSummary {
                    trial: t.trial,
                    status: t.status.clone(),
                    iterations: t.iterations,
                    wall_s: t.wall_s,
                    objective: t.objective,
                    max_mismatch: t.validation.as_ref().map(|v| v.max_mismatch),
                    feasible: t.feasible(),
                    redraws: t.redraws,
                })
                .collect(),
        }
    }
}
