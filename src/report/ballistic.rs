//! Reports of `sailcycler ballistic`: the `ballistic.json` and figure of the simple-model
//! Aldrin-type reference, and the `seeds.json` of the Lambert-arc search of a problem's chain.

use super::mit::{node_reports, NodeReport};
use super::output;
use crate::ballistic::{self, SearchSettings};
use crate::config::ProblemConfig;
use crate::error::Result;
use crate::lambert;
use crate::mit::warm_start::seed_warm_start;
use crate::mit::MitProblem;
use serde::Serialize;
use std::path::Path;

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

#[cfg(feature = "plots")]
/// Compute the reference (S5) and write `<out>/ballistic.json`, `<out>/trajectory_xy.{png,svg}`.
pub fn write_reference(out: &Path) -> Result<BallisticReport> {
    use super::figure::{self, Marker, TrajectoryFigure};
    use super::plots::{planet_orbits, sample_arc};
    use crate::mit::sv6;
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
        length_unit: "AU".into(),
        star_name: "star".into(),
        planet_orbits: planet_orbits(&[earth, mars]),
        legs,
        sail: None,
        encounters,
        encounter_notes: vec![],
        impulses: vec![],
    };
    figure::trajectory_xy(out.join("trajectory_xy"), &fig)?;
    Ok(rep)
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

/// Deficit components of a candidate [m/s] (see `ballistic`).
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
    /// |c|, the refined ballistic residual (module doc of `ballistic`) [m/s].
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

/// Search the chain of the problem `cfg` for its `top` ballistic candidates and write
/// `<out>/seeds.json`.
pub fn write_seeds(cfg: &ProblemConfig, out: &Path, top: usize) -> Result<SeedsReport> {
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
