//! Warm starts of the sail NLP from other solutions of the same chain (see
//! `docs/seeds.md`): a ballistic or multi-impulse (MIT) chain, or an earlier solution file.
//!
//! # From an MIT solution
//! The MIT ([`crate::mit`]) flies the same planet sequence with the same epochs, leg
//! durations and excess velocities, every sail segment replaced by a coast with one impulse
//! `Δv_{k,i}` at its midpoint. With the same `n_seg` and a uniform time grid (all logits 0)
//! segment `i` of sail leg `k` spans exactly the coast–impulse–coast of MIT segment `i`, so:
//!
//! * t0, `T_k` and the excess velocities are copied (`v = |v∞|`, `d̂ = v∞/|v∞|`);
//! * a segment whose impulse is significant (`|Δv| ≥ 10⁻³ max |Δv|`) points the sail's push
//!   along `d = Δv/|Δv|`: with `θ = ∠(d, û_r)` at the impulse, the sail acceleration along
//!   `d` is `∝ cos²a cos(θ − a)` in the plane of `û_r` and `d`, maximal at the cone angle
//!   that solves `tan(θ − a) = 2 tan a` (35.26° for a transverse `d`); the clock angle is the
//!   direction of `d` in the (û_h, û_t) plane, `c = atan2(d·û_t, d·û_h)`;
//! * the other segments are nearly edge-on (cone [`EDGE_ON_CONE`]);
//! * β is the largest lightness number any significant impulse needs to be delivered over
//!   its segment, `β_i = |Δv_i| r² / (h cos²a (n̂·d))` (`h = T_k/n`; the face-on
//!   acceleration at distance r is `β/r²`), clamped to `[BETA_FLOOR, β_max]`.
//!
//! A ballistic chain is the MIT vector with all impulses zero: every segment edge-on and
//! β = [`BALLISTIC_BETA`]. For the simple model's Earth, Mars, …, Earth chains of at most 7
//! pairs it is the Aldrin-type reference ([`ballistic::compute`]); for every other
//! alternating chain A, B, …, A it is the candidate of smallest deficit of the Lambert-arc
//! search of that chain ([`ballistic::search_chain`]).

use crate::ballistic;
use crate::chain::Chain;
use crate::config::WarmStart;
use crate::error::{Error, Result};
use crate::mit::scp::{self, ScpSettings};
use crate::mit::warm_start::{ballistic_warm_start, lambert_warm_start, search_warm_start};
use crate::mit::MitProblem;
use nalgebra::Vector3;
use std::f64::consts::FRAC_PI_2;
use std::path::Path;

/// Whether `chain` is a simple-model Earth, Mars, …, Earth chain of whole pairs (≤ 7), the
/// chains the ballistic Aldrin-type reference covers.
fn has_simple_reference(chain: &Chain) -> bool {
    chain.system.name == "simple"
        && chain.n_legs().is_multiple_of(2)
        && chain.n_legs() <= 2 * ballistic::N_PAIRS
        && chain
            .planets
            .iter()
            .enumerate()
            .all(|(j, p)| p.name == if j % 2 == 0 { "Earth" } else { "Mars" })
}

/// Whether `chain` has a ballistic start: a simple-model Earth–Mars chain of the reference,
/// or any chain the Lambert-arc search accepts ([`ballistic::ChainModel::new`]: alternating
/// A, B, …, A with `T_max ≥ n` synodic periods).
pub fn has_ballistic_reference(chain: &Chain) -> bool {
    has_simple_reference(chain) || ballistic::ChainModel::new(chain).is_ok()
}

/// The MIT problem of `chain` with one impulse per sail segment.
fn mit_of(chain: &Chain) -> Result<MitProblem> {
    MitProblem::new(chain.clone(), chain.shape.n_seg)
}

/// The ballistic chain of `chain` as an impulse-free MIT vector: the simple model's
/// reference for its Earth–Mars chains, else the best candidate of the chain search (errors
/// name the problem field that makes the chain unsearchable, e.g. a non-alternating
/// `sequence[j]`).
pub fn ballistic_chain(chain: &Chain) -> Result<(MitProblem, Vec<f64>)> {
    let p = mit_of(chain)?;
    let xm = if has_simple_reference(chain) {
        ballistic_warm_start(&p, &ballistic::compute()?)?
    } else {
        search_warm_start(&p)?
    };
    Ok((p, xm))
}

/// Largest excess of an MIT vector's excess speeds over the chain's upper bounds \[VU\]: how
/// far clamping moves a start built from it (0 when every |v∞| is within its bound).
pub fn speed_bound_excess(chain: &Chain, mit: &MitProblem, xm: &[f64]) -> f64 {
    (0..chain.n_legs())
        .flat_map(|k| [(mit.v_out(k), k), (mit.v_in(k + 1), k + 1)])
        .map(|(col, node)| {
            let v = Vector3::from_column_slice(&xm[col..col + 3]).norm();
            (v - chain.speed_bounds[node].upper).max(0.0)
        })
        .fold(0.0, f64::max)
}

/// The sail start from the ballistic chain ([`ballistic_chain`]).
pub fn ballistic_start(chain: &Chain) -> Result<Vec<f64>> {
    let (p, xm) = ballistic_chain(chain)?;
    from_mit(chain, &p, &xm)
}

/// Solve the MIT of `chain` and return its decision vector, total Δv \[VU\] and whether the
/// SCP converged. Simple-model Earth–Mars chains start from the ballistic reference; other
/// chains are solved from the best candidate of the ballistic chain search (when the chain
/// can be searched) and from the generic Lambert chain, and the better answer is kept: a
/// converged one before an unconverged one, then the lower Σ|Δv|. (On the solar 7-pair
/// chain at v∞ ≤ 8/12 km/s the search start gives 1167 m/s, the Lambert start 24061 m/s.)
pub fn solve_mit(chain: &Chain) -> Result<(MitProblem, Vec<f64>, f64, bool)> {
    solve_mit_from(chain, ballistic_chain(chain).map(|(_, xm)| xm))
}

/// [`solve_mit`] with the MIT vector of the chain's [`ballistic_chain`] already at hand (a
/// study cell that also seeds from the ballistic chain searches once): it is the start of the
/// simple model's solve, and the second start beside the Lambert chain otherwise (an error
/// there leaves the Lambert start alone; in the simple model it is the error).
pub fn solve_mit_from(
    chain: &Chain,
    ballistic: Result<Vec<f64>>,
) -> Result<(MitProblem, Vec<f64>, f64, bool)> {
    let p = mit_of(chain)?;
    let settings = ScpSettings::default();
    let solved = |x0: Vec<f64>| -> Result<(Vec<f64>, f64, bool)> {
        let res = scp::solve(&p, &x0, &settings)?;
        let ok = res.converged && res.violation < 1e-8;
        Ok((res.x, res.objective, ok))
    };
    let best = if has_simple_reference(chain) {
        solved(ballistic?)?
    } else {
        let lambert = solved(lambert_warm_start(&p)?)?;
        match ballistic.and_then(solved) {
            Ok(search) if better_mit(&search, &lambert) => search,
            _ => lambert,
        }
    };
    let (x, objective, converged) = best;
    Ok((p, x, objective, converged))
}

/// Whether MIT answer `a` (vector, Σ|Δv|, converged) is better than `b`: converged before
/// unconverged, then the lower Σ|Δv|.
fn better_mit(a: &(Vec<f64>, f64, bool), b: &(Vec<f64>, f64, bool)) -> bool {
    match (a.2, b.2) {
        (true, false) => true,
        (false, true) => false,
        _ => a.1 < b.1,
    }
}

/// Whether the constraints of `chain` evaluate to finite values at `x`: a start that fails
/// this (e.g. the steering of an unconverged MIT solution with a β that sends a leg into the
/// Sun) would end at IPOPT's first evaluation (`Invalid_Number_Detected`), so a study drops
/// such a seed before its trials.
pub fn usable_start(chain: &Chain, x: &[f64]) -> bool {
    x.len() == chain.layout().len()
        && x.iter().all(|v| v.is_finite())
        && chain
            .constraints(x, &chain.tol)
            .is_ok_and(|g| g.iter().all(|v| v.is_finite()))
}

/// The sail start from the MIT optimum of the same chain.
pub fn mit_start(chain: &Chain) -> Result<Vec<f64>> {
    let (p, xm, _, _) = solve_mit(chain)?;
    from_mit(chain, &p, &xm)
}

/// The decision vector of an earlier solution: `decision_vector` of a `solution.json` or
/// `x` of a study cell file; it must have this chain's layout — or, for a chain with
/// separate sails, the single-sail layout of the same chain, whose β then starts both sails
/// ([`Chain::from_single_sail`]). Clamped into the bounds.
pub fn file_start(chain: &Chain, path: &Path) -> Result<Vec<f64>> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.into(),
        source,
    })?;
    let value: serde_json::Value = serde_json::from_str(&text).map_err(|e| {
        Error::invalid("--warm-start", path.display(), format!("a JSON file ({e})"))
    })?;
    let x: Vec<f64> = value
        .get("decision_vector")
        .or_else(|| value.get("x"))
        .and_then(|v| serde_json::from_value(v.clone()).ok())
        .ok_or_else(|| {
            Error::invalid(
                "--warm-start",
                path.display(),
                "a solution.json (decision_vector) or a study cell file (x) with a solution",
            )
        })?;
    let n = chain.layout().len();
    let x = if x.len() == n {
        x
    } else {
        chain.from_single_sail(&x).unwrap_or(x)
    };
    if x.len() != n {
        return Err(Error::invalid(
            "--warm-start",
            format!("{} ({} variables)", path.display(), x.len()),
            format!("a solution of this chain's layout ({n} variables)"),
        ));
    }
    let (lo, hi) = chain.variable_bounds();
    Ok(x.iter()
        .zip(lo.iter().zip(&hi))
        .map(|(v, (a, b))| v.clamp(*a, *b))
        .collect())
}

/// The starting point `ws` of `chain`; `None` for [`WarmStart::Default`] (the caller draws
/// seeded default guesses).
pub fn start(chain: &Chain, ws: &WarmStart) -> Result<Option<Vec<f64>>> {
    Ok(match ws {
        WarmStart::Default => None,
        WarmStart::Ballistic => Some(ballistic_start(chain)?),
        WarmStart::Mit => Some(mit_start(chain)?),
        WarmStart::File(p) => Some(file_start(chain, p)?),
    })
}

/// Cone angle of the segments without an impulse to fly \[rad\]: nearly edge-on.
pub const EDGE_ON_CONE: f64 = 1.3;
/// β of a warm start from a ballistic chain.
pub const BALLISTIC_BETA: f64 = 0.005;
/// Smallest β of a warm start (β = 0 is the bound, where IPOPT's barrier cannot start).
pub const BETA_FLOOR: f64 = 1e-4;
/// Impulses below this fraction of the largest are treated as absent.
const SIGNIFICANT_FRACTION: f64 = 1e-3;

/// Cone angle `a ∈ [0, π/2]` that maximises `cos²a cos(θ − a)`, the sail acceleration along
/// a direction at angle `θ ∈ [0, π]` from the sun line: the root of
/// `f(a) = tan(θ − a) − 2 tan a` on `[0, min(θ, π/2))` (found by bisection; `f` decreases).
/// Directions with `θ ≥ π` (straight at the star) cannot be flown: edge-on.
pub fn best_cone(theta: f64) -> f64 {
    if theta <= 0.0 {
        return 0.0;
    }
    if theta >= std::f64::consts::PI - 1e-9 {
        return FRAC_PI_2;
    }
    // g(a) = sin(θ − a) cos a − 2 sin a cos(θ − a): the numerator of f, no poles
    let g = |a: f64| (theta - a).sin() * a.cos() - 2.0 * a.sin() * (theta - a).cos();
    let (mut lo, mut hi) = (0.0, theta.min(FRAC_PI_2));
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if g(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Cone and clock angles and the acceleration efficiency `cos²a (n̂·d)` that push along the
/// unit vector `d` at the heliocentric state `(r, v)`.
pub fn steering_along(r: &Vector3<f64>, v: &Vector3<f64>, d: &Vector3<f64>) -> (f64, f64, f64) {
    let ur = r.normalize();
    let uh = r.cross(v).normalize();
    let ut = uh.cross(&ur);
    let dr = d.dot(&ur).clamp(-1.0, 1.0);
    let theta = dr.acos();
    let a = best_cone(theta);
    let clock = d.dot(&ut).atan2(d.dot(&uh));
    let n = ur * a.cos() + (ut * clock.sin() + uh * clock.cos()) * a.sin();
    (a, clock, a.cos().powi(2) * n.dot(d))
}

/// Clock angle of the edge-on segments of leg `k`: prograde (+π/2) outward, retrograde
/// (−π/2) inward, 0 between orbits of equal size (the rule of the default guess).
fn leg_clock(chain: &Chain, k: usize) -> f64 {
    let (a0, a1) = (chain.planets[k].elements.a, chain.planets[k + 1].elements.a);
    if a1 > 1.05 * a0 {
        FRAC_PI_2
    } else if a1 < a0 / 1.05 {
        -FRAC_PI_2
    } else {
        0.0
    }
}

/// The sail decision vector of `chain` from an MIT decision vector `xm` of `mit` (same
/// planets and `n_seg`; see the module doc), clamped into the chain's bounds.
pub fn from_mit(chain: &Chain, mit: &MitProblem, xm: &[f64]) -> Result<Vec<f64>> {
    let l = chain.layout();
    if mit.n_legs() != chain.n_legs() || mit.n_seg != l.n_seg || xm.len() != mit.n_var() {
        return Err(Error::invalid(
            "warm_start",
            format!("MIT of {} legs × {} impulses", mit.n_legs(), mit.n_seg),
            format!("the chain's {} legs × {} segments", chain.n_legs(), l.n_seg),
        ));
    }
    let mut x = vec![0.0; l.len()];
    x[l.t0()] = xm[mit.t0()];
    let largest = mit
        .impulse_vectors(xm)
        .iter()
        .map(|v| v.norm())
        .fold(0.0, f64::max);
    let mut beta: f64 = 0.0;
    for k in 0..chain.n_legs() {
        let h = xm[mit.duration(k)] / l.n_seg as f64;
        x[l.duration(k)] = xm[mit.duration(k)];
        let states = mit.leg_states(xm, k)?;
        for (i, (_, before, _)) in states.impulses.iter().enumerate() {
            let dv = Vector3::from_column_slice(&xm[mit.impulse(k, i)..mit.impulse(k, i) + 3]);
            let r = before.fixed_rows::<3>(0).into_owned();
            let v = before.fixed_rows::<3>(3).into_owned();
            let (cone, clock) = if largest > 0.0 && dv.norm() >= SIGNIFICANT_FRACTION * largest {
                let (a, c, eff) = steering_along(&r, &v, &dv.normalize());
                if eff > 1e-3 {
                    beta = beta.max(dv.norm() * r.norm_squared() / (h * eff));
                    (a, c)
                } else {
                    (EDGE_ON_CONE, leg_clock(chain, k))
                }
            } else {
                (EDGE_ON_CONE, leg_clock(chain, k))
            };
            x[l.cone(k, i)] = cone;
            x[l.clock(k, i)] = clock;
        }
        for i in 0..l.n_seg - 1 {
            x[l.logit(k, i)] = 0.0;
        }
        for (slot, col) in [(l.v_out(k), mit.v_out(k)), (l.v_in(k + 1), mit.v_in(k + 1))] {
            let vinf = Vector3::from_column_slice(&xm[col..col + 3]);
            let speed = vinf.norm();
            x[slot] = speed;
            let d = if speed > 1e-12 {
                vinf / speed
            } else {
                Vector3::x()
            };
            x[slot + 1..slot + 4].copy_from_slice(d.as_slice());
        }
    }
    let beta = if largest > 0.0 { beta } else { BALLISTIC_BETA };
    chain.set_sails(
        &mut x,
        beta.clamp(BETA_FLOOR, chain.beta_max.max(BETA_FLOOR)),
    );
    let (lo, hi) = chain.variable_bounds();
    for ((v, a), b) in x.iter_mut().zip(&lo).zip(&hi) {
        *v = v.clamp(*a, *b);
    }
    Ok(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A start with a non-finite entry, of the wrong length, or whose legs cannot be
    /// propagated is not usable; a default guess is.
    #[test]
    fn usable_starts() {
        let cfg = crate::config::ProblemConfig::from_toml(
            "system = \"simple\"\nsequence = [\"Earth\", \"Mars\", \"Earth\"]\nn_seg = 3\n\
             t_max = { synodic_periods = 1 }\n",
        )
        .unwrap();
        let chain = cfg.to_chain().unwrap();
        let mut rng = crate::nlp::multistart::trial_rng(1, "test", 0);
        let x = crate::nlp::guess::default_guess(&chain, &cfg.guess, &mut rng);
        assert!(usable_start(&chain, &x));
        assert!(!usable_start(&chain, &x[1..]));
        let mut bad = x.clone();
        bad[chain.layout().cone(0, 1)] = f64::NAN;
        assert!(!usable_start(&chain, &bad));
        // nor can a leg of infinite duration be propagated
        let mut zero = x.clone();
        zero[chain.layout().duration(0)] = f64::INFINITY;
        assert!(!usable_start(&chain, &zero));
    }

    /// `best_cone` maximises `cos²a cos(θ − a)` (checked against a fine scan).
    #[test]
    fn best_cone_maximises_the_push() {
        for theta in [0.0, 0.3, 1.0, FRAC_PI_2, 2.0, 2.8, 3.1] {
            let f = |a: f64| a.cos().powi(2) * (theta - a).cos();
            let a = best_cone(theta);
            let scan = (0..=20000)
                .map(|i| FRAC_PI_2 * i as f64 / 20000.0)
                .map(f)
                .fold(f64::NEG_INFINITY, f64::max);
            assert!(f(a) >= scan - 1e-9, "θ = {theta}: {} < {scan}", f(a));
        }
        // the classical transverse optimum: tan a = 1/√2
        assert!((best_cone(FRAC_PI_2) - (0.5f64).sqrt().atan()).abs() < 1e-12);
    }

    /// The steering points the sail normal into the half-plane of `d`, with the clock angle
    /// measured from û_h towards û_t: a prograde push gives c = +π/2.
    #[test]
    fn steering_conventions() {
        let r = Vector3::new(1.0, 0.0, 0.0);
        let v = Vector3::new(0.0, 1.0, 0.0);
        let (a, c, eff) = steering_along(&r, &v, &Vector3::new(0.0, 1.0, 0.0));
        assert!((c - FRAC_PI_2).abs() < 1e-12 && (a - 0.6155).abs() < 1e-3 && eff > 0.38);
        let (_, c, _) = steering_along(&r, &v, &Vector3::new(0.0, -1.0, 0.0));
        assert!((c + FRAC_PI_2).abs() < 1e-12);
        let (a, _, eff) = steering_along(&r, &v, &Vector3::new(1.0, 0.0, 0.0));
        assert!(a.abs() < 1e-12 && (eff - 1.0).abs() < 1e-12);
    }
}
