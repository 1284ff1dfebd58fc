//! Reports of `sailcycler mit`: the `solution.json` of an MIT solve (units in the field
//! names), the IPOPT smoothed-ℓ1 cross-check and the trajectory figure with the impulses
//! marked.

use crate::ballistic;
use crate::chain::flyby::max_turning_angle;
use crate::config::ProblemConfig;
use crate::error::Result;
use crate::mit::scp::{ScpIteration, ScpResult, ScpSettings};
use crate::mit::warm_start::MitWarmStart;
use crate::mit::{repropagate, smooth, vec3, MitProblem};
use serde::Serialize;

/// Smoothing ε of the IPOPT cross-check [m/s].
pub const CROSS_CHECK_EPS_M_S: f64 = 0.01;

/// One impulse of the report.
#[derive(Debug, Clone, Serialize)]
pub struct ImpulseReport {
    /// Leg index.
    pub leg: usize,
    /// Segment index within the leg.
    pub segment: usize,
    /// Epoch [days since the system epoch].
    pub epoch_days: f64,
    /// Δv vector (heliocentric x, y, z) [m/s].
    pub dv_m_s: [f64; 3],
    /// |Δv| [m/s].
    pub dv_magnitude_m_s: f64,
}

/// One encounter of the report.
#[derive(Debug, Clone, Serialize)]
pub struct NodeReport {
    /// Planet.
    pub planet: String,
    /// Epoch \[days\].
    pub epoch_days: f64,
    /// |v∞⁻| [km/s] (none at the first node).
    pub vinf_in_km_s: Option<f64>,
    /// |v∞⁺| [km/s] (none at the last node).
    pub vinf_out_km_s: Option<f64>,
    /// Turn ∠(v∞⁻, v∞⁺) \[deg\] (intermediate nodes).
    pub turn_deg: Option<f64>,
    /// δ_max(|v∞⁻|) at r_p,min \[deg\] (intermediate nodes).
    pub max_turn_deg: Option<f64>,
}

/// One SCP iteration in report units.
#[derive(Debug, Clone, Serialize)]
pub struct HistoryReport {
    /// Iteration.
    pub iteration: usize,
    /// Σ|Δv| [m/s].
    pub objective_m_s: f64,
    /// Max constraint violation (non-dimensional: AU, VU, cos).
    pub violation_nd: f64,
    /// Trust radius (scaled: 1 = 1 TU in time, 0.1 VU in velocity).
    pub trust_radius: f64,
    /// Penalty μ.
    pub penalty: f64,
    /// Predicted merit reduction \[VU\].
    pub predicted_reduction: f64,
    /// Actual merit reduction \[VU\] (null if the trial failed).
    pub actual_reduction: Option<f64>,
    /// Step accepted.
    pub accepted: bool,
    /// The step tried is the second-order correction of the subproblem's step.
    pub corrected: bool,
    /// clarabel status.
    pub subproblem_status: String,
}

/// The IPOPT smoothed-ℓ1 cross-check.
#[derive(Debug, Clone, Serialize)]
pub struct CrossCheckReport {
    /// IPOPT status.
    pub ipopt_status: String,
    /// IPOPT iterations.
    pub ipopt_iterations: usize,
    /// ε [m/s].
    pub eps_m_s: f64,
    /// Bound n·ε on the smoothing bias [m/s].
    pub smoothing_bias_bound_m_s: f64,
    /// Σ|Δv| at the IPOPT solution [m/s].
    pub total_dv_m_s: f64,
    /// Max violation at the IPOPT solution.
    pub violation_nd: f64,
    /// (IPOPT − SCP)/SCP.
    pub relative_difference: f64,
    /// |relative difference| ≤ 1 %.
    pub agree_within_1_percent: bool,
}

/// The `solution.json` of `sailcycler mit`.
#[derive(Debug, Clone, Serialize)]
pub struct MitReport {
    /// System.
    pub system: String,
    /// Planet sequence.
    pub sequence: Vec<String>,
    /// Impulses per leg.
    pub n_seg: usize,
    /// Minimum periapsis rule.
    pub r_p_min: crate::chain::flyby::PeriapsisRule,
    /// Warm start used.
    pub warm_start: MitWarmStart,
    /// SCP settings.
    pub scp_settings: ScpSettings,
    /// Convergence criterion met.
    pub converged: bool,
    /// Stop reason.
    pub message: String,
    /// SCP iterations (subproblems solved).
    pub scp_iterations: usize,
    /// Total Δv [m/s].
    pub total_dv_m_s: f64,
    /// Max constraint violation (non-dimensional).
    pub max_violation_nd: f64,
    /// Independent re-propagation: largest arrival position mismatch \[km\].
    pub repropagation_position_km: f64,
    /// Independent re-propagation: largest arrival velocity mismatch [m/s].
    pub repropagation_velocity_m_s: f64,
    /// Start epoch \[days\].
    pub t0_days: f64,
    /// Leg durations \[days\].
    pub leg_durations_days: Vec<f64>,
    /// Total flight time \[days\].
    pub total_time_days: f64,
    /// T_max \[days\].
    pub t_max_days: f64,
    /// Encounters.
    pub nodes: Vec<NodeReport>,
    /// Every impulse.
    pub impulses: Vec<ImpulseReport>,
    /// SCP history.
    pub history: Vec<HistoryReport>,
    /// IPOPT smoothed-ℓ1 cross-check (absent if skipped).
    pub cross_check: Option<CrossCheckReport>,
}

/// Build the MIT report of a solved problem.
pub fn report(
    p: &MitProblem,
    cfg: &ProblemConfig,
    warm_start: MitWarmStart,
    settings: &ScpSettings,
    res: &ScpResult,
    cross: Option<CrossCheckReport>,
) -> Result<MitReport> {
    let u = p.chain.system.units();
    let x = &res.x;
    let ms = |v: f64| 1000.0 * u.nd_to_kms(v);
    let t = p.node_epochs(x);
    let mut impulses = Vec::new();
    for k in 0..p.n_legs() {
        let h = x[p.duration(k)] / p.n_seg as f64;
        for i in 0..p.n_seg {
            let dv = vec3(x, p.impulse(k, i));
            impulses.push(ImpulseReport {
                leg: k,
                segment: i,
                epoch_days: u.nd_to_days(t[k] + h * (i as f64 + 0.5)),
                dv_m_s: [ms(dv[0]), ms(dv[1]), ms(dv[2])],
                dv_magnitude_m_s: ms(dv.norm()),
            });
        }
    }
    let nl = p.n_legs();
    let nodes = node_reports(p, x);
    let history = res.history.iter().map(|h: &ScpIteration| HistoryReport {
        iteration: h.iteration,
        objective_m_s: ms(h.objective),
        violation_nd: h.violation,
        trust_radius: h.trust_radius,
        penalty: h.penalty,
        predicted_reduction: h.predicted,
        actual_reduction: h.actual.is_finite().then_some(h.actual),
        accepted: h.accepted,
        corrected: h.corrected,
        subproblem_status: h.subproblem_status.clone(),
    });
    let (dr, dv) = repropagate(p, x, 4)?;
    let durations: Vec<f64> = (0..nl).map(|k| u.nd_to_days(x[p.duration(k)])).collect();
    Ok(MitReport {
        system: p.chain.system.name.to_string(),
        sequence: p
            .chain
            .planets
            .iter()
            .map(|pl| pl.name.to_string())
            .collect(),
        n_seg: p.n_seg,
        r_p_min: cfg.r_p_min,
        warm_start,
        scp_settings: *settings,
        converged: res.converged,
        message: res.message.clone(),
        scp_iterations: res.history.len(),
        total_dv_m_s: ms(res.objective),
        max_violation_nd: res.violation,
        repropagation_position_km: dr * u.length_km(),
        repropagation_velocity_m_s: ms(dv),
        t0_days: u.nd_to_days(x[p.t0()]),
        total_time_days: durations.iter().sum(),
        leg_durations_days: durations,
        t_max_days: u.nd_to_days(p.chain.t_max),
        nodes,
        impulses,
        history: history.collect(),
        cross_check: cross,
    })
}

/// The encounters of an MIT decision vector `x` of `p`.
pub(super) fn node_reports(p: &MitProblem, x: &[f64]) -> Vec<NodeReport> {
    let u = p.chain.system.units();
    let t = p.node_epochs(x);
    let nl = p.n_legs();
    (0..=nl)
        .map(|j| {
            let vin = (j >= 1).then(|| vec3(x, p.v_in(j)));
            let vout = (j < nl).then(|| vec3(x, p.v_out(j)));
            let (turn, max_turn) = match (vin, vout) {
                (Some(a), Some(b)) => (
                    Some(ballistic::angle(&a, &b).to_degrees()),
                    Some(max_turning_angle(&p.chain.bodies[j], a.norm()).to_degrees()),
                ),
                _ => (None, None),
            };
            NodeReport {
                planet: p.chain.planets[j].name.to_string(),
                epoch_days: u.nd_to_days(t[j]),
                vinf_in_km_s: vin.map(|v| u.nd_to_kms(v.norm())),
                vinf_out_km_s: vout.map(|v| u.nd_to_kms(v.norm())),
                turn_deg: turn,
                max_turn_deg: max_turn,
            }
        })
        .collect()
}

/// The IPOPT smoothed-ℓ1 cross-check of the SCP result `res` of `p` (ε =
/// [`CROSS_CHECK_EPS_M_S`]).
pub fn cross_check(p: &MitProblem, res: &ScpResult) -> Result<CrossCheckReport> {
    let u = p.chain.system.units();
    let eps = u.kms_to_nd(CROSS_CHECK_EPS_M_S / 1000.0);
    let sm = smooth::solve(p, &res.x, eps, 3000)?;
    let (a, b) = (
        1000.0 * u.nd_to_kms(sm.objective),
        1000.0 * u.nd_to_kms(res.objective),
    );
    let rel = if b > 0.0 { (a - b) / b } else { a };
    Ok(CrossCheckReport {
        ipopt_status: sm.status,
        ipopt_iterations: sm.iterations,
        eps_m_s: CROSS_CHECK_EPS_M_S,
        smoothing_bias_bound_m_s: CROSS_CHECK_EPS_M_S * p.n_impulses() as f64,
        total_dv_m_s: a,
        violation_nd: sm.violation,
        relative_difference: rel,
        agree_within_1_percent: rel.abs() <= 0.01 && sm.violation <= 1e-8,
    })
}

#[cfg(feature = "plots")]
/// Write `<out>/solution.json` (the report `rep` of `x`) and `<out>/trajectory_xy.{png,svg}`.
pub fn write(p: &MitProblem, x: &[f64], rep: &MitReport, out: &std::path::Path) -> Result<()> {
    super::output::write_json(&out.join("solution.json"), rep)?;
    let title = format!(
        "MIT {}: {} legs × {} impulses, Σ|Δv| = {:.1} m/s",
        p.chain.system.name,
        p.n_legs(),
        p.n_seg,
        rep.total_dv_m_s
    );
    super::plots::mit_figure(p, x, &out.join("trajectory_xy"), &title)?;
    Ok(())
}
