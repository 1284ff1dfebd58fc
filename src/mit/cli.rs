//! Commands `sailcycler mit PROBLEM.toml` and `sailcycler ballistic`: warm starts, JSON
//! reports (units in the field names) and trajectory figures with the impulses marked.

use super::ballistic::{self, ChainCandidate, Reference, SearchSettings, N_PAIRS};
use super::scp::{self, ScpIteration, ScpResult, ScpSettings};
use super::{repropagate, smooth, sv6, vec3, MitProblem};
use crate::chain::flyby::max_turning_angle;
use crate::config::ProblemConfig;
use crate::error::{Error, Result};
use crate::kepler;
use crate::lambert;
use crate::report::figure::{self, Marker, NamedCurve, TrajectoryFigure};
use crate::report::output;
use nalgebra::{Vector3, Vector6};
use serde::Serialize;
use std::path::Path;

/// `println!` that exits quietly on a closed pipe ([`output::stdout_line`]).
macro_rules! out {
    ($($arg:tt)*) => {
        output::stdout_line(format_args!($($arg)*))
    };
}

/// Smoothing ε of the IPOPT cross-check [m/s].
pub const CROSS_CHECK_EPS_M_S: f64 = 0.01;
/// Largest number of revolutions of the Lambert warm start.
const WARM_START_MAX_REVS: u32 = 3;

/// Warm start from the ballistic Aldrin-type reference: requires a `simple` chain
/// E, M, E, …, E; pair p starts at `t0 + pS` with durations `T₁`, `S − T₁`, impulses zero.
pub fn ballistic_warm_start(p: &MitProblem, r: &Reference) -> Result<Vec<f64>> {
    let ch = &p.chain;
    let alternating = ch
        .planets
        .iter()
        .enumerate()
        .all(|(j, pl)| pl.name == if j % 2 == 0 { "Earth" } else { "Mars" });
    if ch.system.name != "simple"
        || !alternating
        || !p.n_legs().is_multiple_of(2)
        || p.n_legs() > 2 * N_PAIRS
    {
        return Err(Error::invalid(
            "warm_start",
            "ballistic",
            "a simple-system chain Earth, Mars, …, Earth of at most 7 pairs",
        ));
    }
    let model = ballistic::Model::simple()?;
    let mut x = vec![0.0; p.n_var()];
    x[p.t0()] = r.candidate.t0;
    for (q, pair) in r.pairs.iter().take(p.n_legs() / 2).enumerate() {
        let (k0, k1) = (2 * q, 2 * q + 1);
        x[p.duration(k0)] = pair.t1;
        x[p.duration(k1)] = model.synodic - pair.t1;
        let e0 = ch.planets[k0].state_at(pair.t0).v;
        let m1 = ch.planets[k1].state_at(pair.t0 + pair.t1).v;
        let e2 = ch.planets[k1 + 1].state_at(pair.t0 + model.synodic).v;
        set3(&mut x, p.v_out(k0), pair.v_dep_a - e0);
        set3(&mut x, p.v_in(k1), pair.v_arr_b - m1);
        set3(&mut x, p.v_out(k1), pair.v_dep_b - m1);
        set3(&mut x, p.v_in(k1 + 1), pair.v_arr_a - e2);
    }
    Ok(x)
}

/// Warm start from a candidate of the chain search ([`ballistic::search_chain`] of the
/// problem's chain): its t0, leg durations and the Lambert arcs' excess velocities,
/// impulses zero.
pub fn seed_warm_start(p: &MitProblem, c: &ChainCandidate) -> Result<Vec<f64>> {
    if c.durations.len() != p.n_legs() || c.arcs.vinf.len() != p.n_legs() {
        return Err(Error::invalid(
            "warm_start",
            format!("a ballistic candidate of {} legs", c.durations.len()),
            format!("a candidate of this chain's {} legs", p.n_legs()),
        ));
    }
    let mut x = vec![0.0; p.n_var()];
    x[p.t0()] = c.t0;
    for (k, (d, [vout, vin])) in c.durations.iter().zip(&c.arcs.vinf).enumerate() {
        x[p.duration(k)] = *d;
        set3(&mut x, p.v_out(k), *vout);
        set3(&mut x, p.v_in(k + 1), *vin);
    }
    Ok(x)
}

/// Generic warm start: t0 in the middle of its window, equal leg durations `T_max/N`, each leg
/// the Lambert arc (prograde, up to 3 revolutions) of smallest `|v∞⁺| + |v∞⁻|`, no impulses.
pub fn lambert_warm_start(p: &MitProblem) -> Result<Vec<f64>> {
    let ch = &p.chain;
    let mut x = vec![0.0; p.n_var()];
    x[p.t0()] = 0.5 * (ch.t0_window.0 + ch.t0_window.1);
    let dt = ch.t_max / p.n_legs() as f64;
    for k in 0..p.n_legs() {
        x[p.duration(k)] = dt;
    }
    let t = p.node_epochs(&x);
    for k in 0..p.n_legs() {
        let (a, b) = (
            ch.planets[k].state_at(t[k]),
            ch.planets[k + 1].state_at(t[k + 1]),
        );
        let best = lambert::solve(&a.r, &b.r, dt, 1.0, true, WARM_START_MAX_REVS)?
            .into_iter()
            .min_by(|s1, s2| {
                let c = |s: &lambert::LambertSolution| (s.v1 - a.v).norm() + (s.v2 - b.v).norm();
                c(s1).total_cmp(&c(s2))
            })
            .ok_or_else(|| Error::Lambert("no solution for the warm start".into()))?;
        set3(&mut x, p.v_out(k), best.v1 - a.v);
        set3(&mut x, p.v_in(k + 1), best.v2 - b.v);
    }
    Ok(x)
}

fn set3(x: &mut [f64], c: usize, v: Vector3<f64>) {
    x[c..c + 3].copy_from_slice(v.as_slice());
}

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
    pub warm_start: String,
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

/// Options of `sailcycler mit`.
#[derive(Debug, Clone)]
pub struct MitOptions {
    /// "ballistic" (simple E–M chains) or "lambert".
    pub warm_start: String,
    /// SCP settings.
    pub settings: ScpSettings,
    /// Run the IPOPT cross-check.
    pub cross_check: bool,
    /// Print progress.
    pub verbose: bool,
}

/// Build the MIT report of a solved problem.
pub fn report(
    p: &MitProblem,
    cfg: &ProblemConfig,
    warm_start: &str,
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
        warm_start: warm_start.to_string(),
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
fn node_reports(p: &MitProblem, x: &[f64]) -> Vec<NodeReport> {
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

/// Solve the MIT problem of `cfg` and return the problem, the warm start and the SCP result.
pub fn solve_problem(cfg: &ProblemConfig, opts: &MitOptions) -> Result<(MitProblem, ScpResult)> {
    let p = MitProblem::new(cfg.to_chain()?, cfg.n_seg)?;
    let x0 = match opts.warm_start.as_str() {
        "ballistic" => ballistic_warm_start(&p, &ballistic::compute()?)?,
        "lambert" => lambert_warm_start(&p)?,
        other => return Err(Error::invalid("warm_start", other, "ballistic | lambert")),
    };
    let res = scp::solve(&p, &x0, &opts.settings)?;
    Ok((p, res))
}

/// `sailcycler mit`: solve, cross-check, write `<out>/solution.json` and `<out>/trajectory_xy.{png,svg}`.
pub fn run(problem: &Path, out: &Path, opts: &MitOptions) -> Result<MitReport> {
    let text = std::fs::read_to_string(problem).map_err(|source| Error::Io {
        path: problem.into(),
        source,
    })?;
    let cfg = ProblemConfig::from_toml(&text)?;
    let (p, res) = solve_problem(&cfg, opts)?;
    let u = p.chain.system.units();
    if opts.verbose {
        for h in &res.history {
            eprintln!(
                "  it {:>3}: Σ|Δv| = {:>10.3} m/s  viol = {:.2e}  Δ = {:.2e}  μ = {:.0e}  pred = {:.2e}  ared = {:.2e}  {}",
                h.iteration,
                1000.0 * u.nd_to_kms(h.objective),
                h.violation,
                h.trust_radius,
                h.penalty,
                h.predicted,
                h.actual,
                if h.accepted { "accepted" } else { "rejected" }
            );
        }
        eprintln!("SCP: {}", res.message);
    }
    let cross = if opts.cross_check {
        let eps = u.kms_to_nd(CROSS_CHECK_EPS_M_S / 1000.0);
        let sm = smooth::solve(&p, &res.x, eps, 3000)?;
        let (a, b) = (
            1000.0 * u.nd_to_kms(sm.objective),
            1000.0 * u.nd_to_kms(res.objective),
        );
        let rel = if b > 0.0 { (a - b) / b } else { a };
        Some(CrossCheckReport {
            ipopt_status: sm.status,
            ipopt_iterations: sm.iterations,
            eps_m_s: CROSS_CHECK_EPS_M_S,
            smoothing_bias_bound_m_s: CROSS_CHECK_EPS_M_S * p.n_impulses() as f64,
            total_dv_m_s: a,
            violation_nd: sm.violation,
            relative_difference: rel,
            agree_within_1_percent: rel.abs() <= 0.01 && sm.violation <= 1e-8,
        })
    } else {
        None
    };
    let rep = report(&p, &cfg, &opts.warm_start, &opts.settings, &res, cross)?;
    output::write_json(&out.join("solution.json"), &rep)?;
    let title = format!(
        "MIT {}: {} legs × {} impulses, Σ|Δv| = {:.1} m/s",
        p.chain.system.name,
        p.n_legs(),
        p.n_seg,
        rep.total_dv_m_s
    );
    mit_figure(&p, &res.x, &out.join("trajectory_xy"), &title)?;
    Ok(rep)
}

/// Planet orbits (one per distinct planet) for a figure.
fn orbits(planets: &[crate::system::Planet]) -> Vec<NamedCurve> {
    let mut out: Vec<NamedCurve> = Vec::new();
    for pl in planets {
        if out.iter().any(|o| o.name == pl.name) {
            continue;
        }
        let per = pl.period();
        let points = (0..=240).map(|i| {
            let s = pl.state_at(per * i as f64 / 240.0);
            [s.r[0], s.r[1]]
        });
        out.push(NamedCurve {
            name: pl.name.to_string(),
            points: points.collect(),
        });
    }
    out
}

/// Sample a Kepler arc from `y` over `dt` in `n` steps, appending x–y points.
fn sample_arc(
    y: &Vector6<f64>,
    dt: f64,
    n: usize,
    pts: &mut Vec<[f64; 2]>,
) -> Result<Vector6<f64>> {
    let mut z = *y;
    for _ in 0..n {
        z = kepler::propagate(&z, dt / n as f64, 1.0)?;
        pts.push([z[0], z[1]]);
    }
    Ok(z)
}

/// The MIT trajectory figure: legs, encounters, impulses (labelled with |Δv| in m/s when
/// above 1 m/s).
pub fn mit_figure(p: &MitProblem, x: &[f64], stem: &Path, title: &str) -> Result<()> {
    let u = p.chain.system.units();
    let t = p.node_epochs(x);
    let mut legs = Vec::new();
    let mut impulses = Vec::new();
    for k in 0..p.n_legs() {
        let h = x[p.duration(k)] / p.n_seg as f64;
        let s = p.chain.planets[k].state_at(t[k]);
        let mut y = sv6(s.r, s.v + vec3(x, p.v_out(k)));
        let mut pts = vec![[y[0], y[1]]];
        for i in 0..=p.n_seg {
            let dt = if i == 0 || i == p.n_seg { 0.5 * h } else { h };
            y = sample_arc(&y, dt, 40, &mut pts)?;
            if i < p.n_seg {
                let dv = vec3(x, p.impulse(k, i));
                let m = 1000.0 * u.nd_to_kms(dv.norm());
                if m > 1.0 {
                    impulses.push(Marker {
                        label: format!("{m:.0}"),
                        position: [y[0], y[1]],
                    });
                }
                for d in 0..3 {
                    y[3 + d] += dv[d];
                }
            }
        }
        legs.push(pts);
    }
    let encounters = (0..=p.n_legs())
        .map(|j| {
            let s = p.chain.planets[j].state_at(t[j]);
            Marker {
                label: format!("{}{}", &p.chain.planets[j].name[..1], j),
                position: [s.r[0], s.r[1]],
            }
        })
        .collect();
    let fig = TrajectoryFigure {
        title: title.to_string(),
        size: (900, 800),
        star_name: "star".into(),
        planet_orbits: orbits(&p.chain.planets),
        legs,
        encounters,
        impulses,
    };
    figure::trajectory_xy(stem, &fig)?;
    Ok(())
}

/// The `ballistic.json` of `sailcycler ballistic`.
#[derive(Debug, Clone, Serialize)]
pub struct BallisticReport {
    /// Model description.
    pub model: String,
    /// Search description.
    pub search: String,
    /// Departure epoch of pair 0 \[days\].
    pub t0_days: f64,
    /// Earth→Mars duration \[days\].
    pub earth_mars_days: f64,
    /// Mars→Earth duration \[days\].
    pub mars_earth_days: f64,
    /// Synodic period \[days\].
    pub synodic_period_days: f64,
    /// Revolutions (E→M, M→E) and branch of the M→E arc.
    pub revolutions: String,
    /// All ballistic candidates: (revs, t0 days, T₁ days, Mars jump m/s).
    pub candidates: Vec<(String, f64, f64, f64)>,
    /// v∞ leaving Earth [km/s].
    pub vinf_earth_departure_km_s: f64,
    /// v∞ arriving at Earth [km/s].
    pub vinf_earth_arrival_km_s: f64,
    /// v∞ at Mars [km/s].
    pub vinf_mars_km_s: f64,
    /// Velocity jump at Mars (ballistic: ~0) [m/s].
    pub mars_jump_m_s: f64,
    /// Earth turning angle needed \[deg\] at each of the 7 flybys of a cycle.
    pub earth_turn_deg: Vec<f64>,
    /// Largest | |v∞⁻| − |v∞⁺| | at Earth [m/s].
    pub earth_speed_mismatch_m_s: f64,
    /// Periapsis radius an unpowered flyby would need \[km\] (Earth R = 6378 km).
    pub required_periapsis_km: f64,
    /// Δv per Earth flyby and per cycle for the r_p,min rules.
    pub flyby_costs: Vec<ballistic::FlybyCost>,
}

/// `sailcycler ballistic`: compute S5 and write `<out>/ballistic.json`, `<out>/trajectory_xy.{png,svg}`.
pub fn run_ballistic(out: &Path) -> Result<BallisticReport> {
    let r = ballistic::compute()?;
    let model = ballistic::Model::simple()?;
    let u = model.system.units();
    let c = r.candidate;
    let revs = |ch: &ballistic::RevChoice| {
        format!(
            "E→M {} rev {:?}, M→E {} rev {:?}",
            ch.revs_ab, ch.branch_ab, ch.revs_ba, ch.branch_ba
        )
    };
    let rep = BallisticReport {
        model: "simple (circular coplanar), zero sphere of influence; Earth flyby Δv = 2 v∞ sin((δ − δ_max)/2), the impulse rotating v∞ at constant |v∞| beyond the unpowered turn δ_max(r_p,min)".into(),
        search: format!(
            "revs E→M ∈ {{0,1}}, M→E ∈ {{0..2−m₁}}, both branches; grid t0 ∈ [0,S) × T₁ ∈ [{d} d, S−{d} d], {g0}×{g1} points; grid local minima of |v⁺_M − v⁻_M| refined by Gauss–Newton; ballistic if the jump < {tol:.0e} VU; reference = smallest Earth Δv at 1.1 R, ties → shortest T₁",
            d = ballistic::MIN_ARC_DAYS,
            g0 = ballistic::GRID_T0,
            g1 = ballistic::GRID_T1,
            tol = ballistic::BALLISTIC_TOL
        ),
        t0_days: u.nd_to_days(c.t0),
        earth_mars_days: u.nd_to_days(c.t1),
        mars_earth_days: u.nd_to_days(model.synodic - c.t1),
        synodic_period_days: u.nd_to_days(model.synodic),
        revolutions: revs(&c.choice),
        candidates: r.candidates.iter().map(|k| (revs(&k.choice), u.nd_to_days(k.t0), u.nd_to_days(k.t1), 1000.0 * u.nd_to_kms(k.mars_jump))).collect(),
        vinf_earth_departure_km_s: u.nd_to_kms(r.vinf_earth.0),
        vinf_earth_arrival_km_s: u.nd_to_kms(r.vinf_earth.1),
        vinf_mars_km_s: u.nd_to_kms(r.vinf_mars),
        mars_jump_m_s: 1000.0 * u.nd_to_kms(c.mars_jump),
        earth_turn_deg: r.earth_turns.iter().map(|d| d.to_degrees()).collect(),
        earth_speed_mismatch_m_s: 1000.0 * u.nd_to_kms(r.earth_speed_mismatch),
        required_periapsis_km: r.required_rp_km,
        flyby_costs: r.costs.clone(),
    };
    output::write_json(&out.join("ballistic.json"), &rep)?;
    // figure: the 7 pairs
    let earth = model.system.planet("Earth")?.clone();
    let mars = model.system.planet("Mars")?.clone();
    let mut legs = Vec::new();
    let mut encounters = Vec::new();
    for (q, pair) in r.pairs.iter().enumerate() {
        let e0 = earth.state_at(pair.t0);
        let m1 = mars.state_at(pair.t0 + pair.t1);
        let mut pts = vec![[e0.r[0], e0.r[1]]];
        sample_arc(&sv6(e0.r, pair.v_dep_a), pair.t1, 120, &mut pts)?;
        legs.push(pts);
        let mut pts = vec![[m1.r[0], m1.r[1]]];
        sample_arc(
            &sv6(m1.r, pair.v_dep_b),
            model.synodic - pair.t1,
            240,
            &mut pts,
        )?;
        legs.push(pts);
        encounters.push(Marker {
            label: format!("E{}", 2 * q),
            position: [e0.r[0], e0.r[1]],
        });
        encounters.push(Marker {
            label: format!("M{}", 2 * q + 1),
            position: [m1.r[0], m1.r[1]],
        });
    }
    let fig = TrajectoryFigure {
        title: format!(
            "Ballistic Aldrin-type cycler (simple), 7 synodic periods, v∞E = {:.2} km/s",
            rep.vinf_earth_departure_km_s
        ),
        size: (900, 800),
        star_name: "star".into(),
        planet_orbits: orbits(&[earth, mars]),
        legs,
        encounters,
        impulses: vec![],
    };
    figure::trajectory_xy(out.join("trajectory_xy"), &fig)?;
    Ok(rep)
}

/// Entry point of `sailcycler mit` (arguments as parsed by the CLI); prints the total Δv [m/s].
#[allow(clippy::too_many_arguments)]
pub fn main_mit(
    problem: &Path,
    out: Option<std::path::PathBuf>,
    warm_start: String,
    penalty: Option<f64>,
    max_iter: Option<usize>,
    cross_check: bool,
    quiet: bool,
) -> Result<()> {
    let mut settings = ScpSettings::default();
    if let Some(p) = penalty {
        settings.penalty = p;
    }
    if let Some(m) = max_iter {
        settings.max_iter = m;
    }
    let stem = problem
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "problem".into());
    let out = out.unwrap_or_else(|| Path::new("results").join("mit").join(stem));
    output::ensure_writable_dir(&out)?;
    let rep = run(
        problem,
        &out,
        &MitOptions {
            warm_start,
            settings,
            cross_check,
            verbose: !quiet,
        },
    )?;
    if !quiet {
        eprintln!(
            "MIT: Σ|Δv| = {:.3} m/s over {} impulses, {} SCP iterations, converged = {}, max violation {:.1e}, re-propagation {:.2e} km / {:.2e} m/s",
            rep.total_dv_m_s,
            rep.impulses.len(),
            rep.scp_iterations,
            rep.converged,
            rep.max_violation_nd,
            rep.repropagation_position_km,
            rep.repropagation_velocity_m_s
        );
        if let Some(c) = &rep.cross_check {
            eprintln!("IPOPT smoothed-ℓ1 cross-check: {} ({} it.), Σ|Δv| = {:.3} m/s, relative difference {:+.2e}, within 1 %: {}", c.ipopt_status, c.ipopt_iterations, c.total_dv_m_s, c.relative_difference, c.agree_within_1_percent);
        }
        eprintln!("wrote {}", out.join("solution.json").display());
    }
    out!("{:.6}", rep.total_dv_m_s);
    if rep.converged {
        Ok(())
    } else {
        Err(Error::invalid(
            "mit",
            rep.message,
            "a converged SCP (outputs were written)",
        ))
    }
}

/// Rev choice of a candidate in `seeds.json` (A = first planet of the sequence).
#[derive(Debug, Clone, Serialize)]
pub struct RevChoiceReport {
    /// Revolutions of the A→B arcs.
    pub revs_ab: u32,
    /// Branch of the A→B arcs (`left`/`right`; none for 0 revolutions).
    pub branch_ab: Option<&'static str>,
    /// Revolutions of the B→A arcs.
    pub revs_ba: u32,
    /// Branch of the B→A arcs.
    pub branch_ba: Option<&'static str>,
}

fn branch_name(b: Option<lambert::Branch>) -> Option<&'static str> {
    b.map(|b| match b {
        lambert::Branch::Left => "left",
        lambert::Branch::Right => "right",
    })
}

/// Deficit components of a candidate [m/s] (see `mit::ballistic`).
#[derive(Debug, Clone, Serialize)]
pub struct DeficitReport {
    /// `D_B`: Σ velocity jumps at B.
    pub b_jump_m_s: f64,
    /// `D_turn`: Σ 2 v⁻ sin(max(0, δ − δ_max)/2) at the intermediate A flybys.
    pub turn_excess_m_s: f64,
    /// `D_speed`: Σ | |v∞⁻| − |v∞⁺| | at the intermediate A flybys.
    pub speed_mismatch_m_s: f64,
    /// `D_bound`: Σ excess speed outside the problem's bounds.
    pub vinf_bounds_m_s: f64,
    /// `D`, the sum.
    pub total_m_s: f64,
}

/// One candidate of `seeds.json`.
#[derive(Debug, Clone, Serialize)]
pub struct SeedReport {
    /// Rank (0 = smallest deficit).
    pub rank: usize,
    /// Rev choice, readable.
    pub revolutions: String,
    /// Rev choice.
    pub rev_choice: RevChoiceReport,
    /// Start epoch [days since the system epoch].
    pub t0_days: f64,
    /// Start epoch as a TDB calendar date (none for a system without a calendar).
    pub t0_calendar_tdb: Option<String>,
    /// Leg durations \[days\].
    pub leg_durations_days: Vec<f64>,
    /// Total flight time \[days\].
    pub total_time_days: f64,
    /// Encounters: epochs \[days since the system epoch\], |v∞| \[km/s\], turns \[deg\].
    pub nodes: Vec<NodeReport>,
    /// Deficit components [m/s].
    pub deficit_m_s: DeficitReport,
    /// |c|, the refined ballistic residual (module doc of `mit::ballistic`) [m/s].
    pub ballistic_residual_m_s: f64,
    /// The MIT decision vector `[t0 | T_k | (v∞⁺_k, v∞⁻_{k+1}) | Δv = 0]` (non-dimensional).
    pub mit_decision_vector: Vec<f64>,
}

/// The `seeds.json` of `sailcycler ballistic PROBLEM.toml`.
#[derive(Debug, Clone, Serialize)]
pub struct SeedsReport {
    /// System.
    pub system: String,
    /// Planet sequence.
    pub sequence: Vec<String>,
    /// Pairs n of (A → B)ⁿ → A.
    pub n_pairs: usize,
    /// Synodic period A–B \[days\].
    pub synodic_period_days: f64,
    /// Pair period of the grid, min(S, T_max/n) \[days\].
    pub pair_period_days: f64,
    /// Shortest arc T_lo \[days\].
    pub shortest_arc_days: f64,
    /// t0 window [days since the system epoch].
    pub t0_window_days: [f64; 2],
    /// T_max \[days\].
    pub t_max_days: f64,
    /// Minimum periapsis rule.
    pub r_p_min: crate::chain::flyby::PeriapsisRule,
    /// Impulses per leg of the MIT decision vectors.
    pub n_seg: usize,
    /// Definition of the deficit.
    pub deficit: String,
    /// Description of the search.
    pub search: String,
    /// Search settings.
    pub settings: SearchSettings,
    /// The candidates, smallest deficit first.
    pub candidates: Vec<SeedReport>,
}

/// `sailcycler ballistic PROBLEM.toml`: search the problem's chain and write
/// `<out>/seeds.json`.
pub fn run_seeds(problem: &Path, out: &Path, top: usize) -> Result<SeedsReport> {
    let text = std::fs::read_to_string(problem).map_err(|source| Error::Io {
        path: problem.into(),
        source,
    })?;
    let cfg = ProblemConfig::from_toml(&text)?;
    let p = MitProblem::new(cfg.to_chain()?, cfg.n_seg)?;
    let settings = SearchSettings {
        top,
        ..SearchSettings::default()
    };
    let found = ballistic::search_chain(&p.chain, &settings)?;
    let cm = ballistic::ChainModel::new(&p.chain)?;
    let ch = &p.chain;
    let u = ch.system.units();
    let ms = |v: f64| 1000.0 * u.nd_to_kms(v);
    let (a, b) = (cm.model.a.name, cm.model.b.name);
    let candidates = found
        .iter()
        .enumerate()
        .map(|(rank, c)| {
            let x = seed_warm_start(&p, c)?;
            let d = &c.deficit;
            Ok(SeedReport {
                rank,
                revolutions: c.choice.describe(a, b),
                rev_choice: RevChoiceReport {
                    revs_ab: c.choice.revs_ab,
                    branch_ab: branch_name(c.choice.branch_ab),
                    revs_ba: c.choice.revs_ba,
                    branch_ba: branch_name(c.choice.branch_ba),
                },
                t0_days: u.nd_to_days(c.t0),
                t0_calendar_tdb: ch.system.calendar_date(c.t0),
                leg_durations_days: c.durations.iter().map(|&t| u.nd_to_days(t)).collect(),
                total_time_days: u.nd_to_days(c.durations.iter().sum()),
                nodes: node_reports(&p, &x),
                deficit_m_s: DeficitReport {
                    b_jump_m_s: ms(d.b_jump),
                    turn_excess_m_s: ms(d.turn_excess),
                    speed_mismatch_m_s: ms(d.speed_mismatch),
                    vinf_bounds_m_s: ms(d.vinf_bounds),
                    total_m_s: ms(d.total()),
                },
                ballistic_residual_m_s: ms(c.residual),
                mit_decision_vector: x,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let rep = SeedsReport {
        system: ch.system.name.to_string(),
        sequence: ch.planets.iter().map(|q| q.name.to_string()).collect(),
        n_pairs: cm.n_pairs,
        synodic_period_days: u.nd_to_days(cm.model.synodic),
        pair_period_days: u.nd_to_days(cm.period),
        shortest_arc_days: u.nd_to_days(cm.min_arc),
        t0_window_days: [u.nd_to_days(ch.t0_window.0), u.nd_to_days(ch.t0_window.1)],
        t_max_days: u.nd_to_days(ch.t_max),
        r_p_min: cfg.r_p_min,
        n_seg: p.n_seg,
        deficit: "D = D_B + D_turn + D_speed + D_bound: D_B = Σ_B |v∞⁺ − v∞⁻| (velocity jump, B is passed); at every intermediate A flyby D_turn += 2 v⁻ sin(max(0, δ − δ_max(v⁻, r_p,min))/2), δ = ∠(v∞⁻, v∞⁺), D_speed += | |v∞⁻| − |v∞⁺| |; D_bound = Σ over node sides of the excess speed outside [lower, upper]".into(),
        search: format!(
            "prograde Lambert arcs, the same rev choice for every pair (A→B ∈ {{0,1}} rev, B→A ∈ {{0..2−m_AB}} rev, both branches); grid t0 over the window × T₁ ∈ [T_lo, P − T_lo] of uniform chains (pair p starts at t0 + pP); per rev choice the {r} best grid minima of the ballistic residual |c| (B jumps, A speed mismatches) refined by projected Levenberg–Marquardt on (t0, T_0 … T_{{N−1}}) within the window, T_k ≥ T_lo, ΣT ≤ T_max; candidates within {dd} d are one; ranked by D",
            r = settings.refine,
            dd = ballistic::DEDUP_DAYS
        ),
        settings,
        candidates,
    };
    output::write_json(&out.join("seeds.json"), &rep)?;
    Ok(rep)
}

/// Entry point of `sailcycler ballistic [PROBLEM.toml] [--out DIR] [--top K]`: without a
/// problem the simple-model reference (S5), with one the chain search of that problem.
pub fn main_ballistic(
    problem: Option<std::path::PathBuf>,
    out: Option<std::path::PathBuf>,
    top: Option<usize>,
) -> Result<()> {
    let Some(problem) = problem else {
        if let Some(k) = top {
            return Err(Error::invalid(
                "--top",
                k,
                "only with a problem file (the reference has one cycler)",
            ));
        }
        return reference_main(out);
    };
    let top = top.unwrap_or(SearchSettings::default().top);
    if top == 0 {
        return Err(Error::invalid("--top", 0, "≥ 1"));
    }
    let stem = problem
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "problem".into());
    let out = out.unwrap_or_else(|| Path::new("results").join("ballistic").join(stem));
    output::ensure_writable_dir(&out)?;
    let started = std::time::Instant::now();
    let r = run_seeds(&problem, &out, top)?;
    eprintln!(
        "ballistic search {}: {} pairs of {}–{}, S = {:.3} d, {} candidates in {:.1} s",
        r.system,
        r.n_pairs,
        r.sequence[0],
        r.sequence[1],
        r.synodic_period_days,
        r.candidates.len(),
        started.elapsed().as_secs_f64()
    );
    out!(
        "{:>4}  {:<42} {:>9} {:>9} {:>9} {:>8} {:>8} {:>9} {:>9} {:>9} {:>9} {:>10}",
        "rank",
        "revolutions",
        "t0 [d]",
        "T_AB [d]",
        "T_BA [d]",
        "v∞A max",
        "v∞B max",
        "D_B",
        "D_turn",
        "D_speed",
        "D_bound",
        "D [m/s]"
    );
    for c in &r.candidates {
        let vmax = |parity: usize| {
            c.nodes
                .iter()
                .enumerate()
                .filter(|(j, _)| j % 2 == parity)
                .flat_map(|(_, n)| [n.vinf_in_km_s, n.vinf_out_km_s])
                .flatten()
                .fold(0.0, f64::max)
        };
        let d = &c.deficit_m_s;
        out!(
            "{:>4}  {:<42} {:>9.3} {:>9.3} {:>9.3} {:>8.3} {:>8.3} {:>9.2} {:>9.2} {:>9.2} {:>9.2} {:>10.2}",
            c.rank,
            c.revolutions,
            c.t0_days,
            c.leg_durations_days[0],
            c.leg_durations_days[1],
            vmax(0),
            vmax(1),
            d.b_jump_m_s,
            d.turn_excess_m_s,
            d.speed_mismatch_m_s,
            d.vinf_bounds_m_s,
            d.total_m_s
        );
    }
    eprintln!(
        "(T_AB, T_BA of pair 0; v∞ in km/s; deficits in m/s) wrote {}",
        out.join("seeds.json").display()
    );
    Ok(())
}

/// `sailcycler ballistic` without a problem: the reference, as before.
fn reference_main(out: Option<std::path::PathBuf>) -> Result<()> {
    let out = out.unwrap_or_else(|| Path::new("results").join("ballistic"));
    output::ensure_writable_dir(&out)?;
    let r = run_ballistic(&out)?;
    eprintln!(
        "ballistic Aldrin-type cycler: t0 = {:.3} d, E→M {:.3} d, M→E {:.3} d ({}); v∞ Earth {:.4} km/s, Mars {:.4} km/s; Earth turn {:.3}° (unpowered r_p would be {:.0} km)",
        r.t0_days, r.earth_mars_days, r.mars_earth_days, r.revolutions, r.vinf_earth_departure_km_s, r.vinf_mars_km_s, r.earth_turn_deg[0], r.required_periapsis_km
    );
    for c in &r.flyby_costs {
        eprintln!("  r_p,min = {:<10} ({:.0} km): δ_max = {:.3}°, Δv = {:.2} m/s per flyby, {:.1} m/s per 7-flyby cycle, {:.1} m/s over the open chain", c.rule, c.r_p_min_km, c.max_turn_deg, c.dv_per_flyby_m_s, c.dv_per_cycle_m_s, c.dv_open_chain_m_s);
    }
    eprintln!("wrote {}", out.join("ballistic.json").display());
    Ok(())
}
