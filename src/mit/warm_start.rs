//! Starting points of the MIT ([`MitProblem`]) decision vector: the ballistic Aldrin-type
//! reference, a candidate of the Lambert-arc chain search, or the generic Lambert chain.

use super::scp::{self, ScpResult, ScpSettings};
use super::MitProblem;
use crate::ballistic::{self, ChainCandidate, Reference, N_PAIRS};
use crate::config::ProblemConfig;
use crate::error::{Error, Result};
use crate::lambert;
use nalgebra::Vector3;
use serde::Serialize;

/// The starting point of an MIT solve (`sailcycler mit --warm-start`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum MitWarmStart {
    /// The ballistic Aldrin-type reference ([`ballistic_warm_start`]; simple Earth–Mars chains).
    Ballistic,
    /// The generic Lambert chain ([`lambert_warm_start`]).
    Lambert,
    /// The best candidate of the ballistic Lambert-arc chain search
    /// ([`ballistic::search_chain`], as `sailcycler ballistic` lists them; any alternating
    /// chain A, B, …, A).
    Search,
}

impl std::fmt::Display for MitWarmStart {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            MitWarmStart::Ballistic => "ballistic",
            MitWarmStart::Lambert => "lambert",
            MitWarmStart::Search => "search",
        })
    }
}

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

/// Warm start from the best candidate of the ballistic chain search of `p`'s chain
/// ([`ballistic::search_chain`] with the default settings, then [`seed_warm_start`]).
pub fn search_warm_start(p: &MitProblem) -> Result<Vec<f64>> {
    let best = ballistic::search_chain(&p.chain, &ballistic::SearchSettings::default())?;
    let first = best
        .first()
        .ok_or_else(|| Error::Lambert("the chain search found no candidate".into()))?;
    seed_warm_start(p, first)
}

/// Solve the MIT problem of `cfg` from `warm_start` and return the problem and the SCP result.
pub fn solve_problem(
    cfg: &ProblemConfig,
    warm_start: MitWarmStart,
    settings: &ScpSettings,
) -> Result<(MitProblem, ScpResult)> {
    let p = MitProblem::new(cfg.to_chain()?, cfg.n_seg)?;
    let x0 = match warm_start {
        MitWarmStart::Ballistic => ballistic_warm_start(&p, &ballistic::compute()?)?,
        MitWarmStart::Lambert => lambert_warm_start(&p)?,
        MitWarmStart::Search => search_warm_start(&p)?,
    };
    let res = scp::solve(&p, &x0, settings)?;
    Ok((p, res))
}
