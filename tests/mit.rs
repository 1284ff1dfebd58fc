//! Multi-impulse comparator (MIT): STM linearisation vs AD and finite differences, SCP on a
//! 1-pair problem with independent re-propagation, the IPOPT smoothed-ℓ1 cross-check, and
//! the ballistic Aldrin-type reference (S5).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sailcycler::ballistic;
use sailcycler::config::ProblemConfig;
use sailcycler::mit::{check_linearisation, repropagate, scp, smooth, warm_start, MitProblem};

#[path = "common/mit_chains.rs"]
mod mit_chains;
use mit_chains::{first_order_settings, seven_pairs};

/// One Earth–Mars–Earth pair of the simple model within one synodic period; Mars v∞ capped
/// at 9 km/s (the ballistic Aldrin pair has 9.7 km/s), so impulses are needed.
const ONE_PAIR: &str = r#"
system = "simple"
sequence = ["Earth", "Mars", "Earth"]
n_seg = 3
t_max = { synodic_periods = 1 }
[vinf.Mars]
upper_km_s = 9.0
"#;

fn one_pair() -> MitProblem {
    let cfg = ProblemConfig::from_toml(ONE_PAIR).unwrap();
    MitProblem::new(cfg.to_chain().unwrap(), cfg.n_seg).unwrap()
}

#[test]
fn linearisation_matches_ad_and_finite_differences() {
    let p = one_pair();
    let mut x = warm_start::lambert_warm_start(&p).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for k in 0..p.n_legs() {
        for i in 0..p.n_seg {
            for d in 0..3 {
                x[p.impulse(k, i) + d] = rng.random_range(-0.02..0.02);
            }
        }
    }
    let c = check_linearisation(&p, &x, 1e-6).unwrap();
    assert!(c.max_entry > 1.0, "{c:?}");
    assert!(c.abs_ad <= 1e-9 * c.max_entry, "STM vs AD: {c:?}");
    assert!(c.abs_fd <= 1e-6 * c.max_entry, "STM vs FD: {c:?}");
}

#[test]
fn scp_converges_on_one_pair_and_passes_repropagation() {
    let p = one_pair();
    let reference = ballistic::compute().unwrap();
    let x0 = warm_start::ballistic_warm_start(&p, &reference).unwrap();
    let res = scp::solve(&p, &x0, &scp::ScpSettings::default()).unwrap();
    assert!(res.converged, "{}", res.message);
    let u = p.chain.system.units();
    let total_m_s = 1000.0 * u.nd_to_kms(res.objective);
    assert!(
        total_m_s > 10.0 && total_m_s < 10_000.0,
        "Σ|Δv| = {total_m_s} m/s"
    );
    // independent check: 8 Kepler sub-arcs per half-coast, impulses applied
    let (dr, dv) = repropagate(&p, &res.x, 8).unwrap();
    assert!(
        dr < 1e-9 && dv < 1e-9,
        "re-propagation mismatch {dr:e} AU, {dv:e} VU"
    );
    assert!(p.max_violation(&res.x).unwrap() <= 1e-9);
    // the Mars cap holds and the Mars flyby is feasible
    let vm = sailcycler::mit::MitProblem::v_in(&p, 1);
    assert!(
        u.nd_to_kms((res.x[vm].powi(2) + res.x[vm + 1].powi(2) + res.x[vm + 2].powi(2)).sqrt())
            <= 9.0 + 1e-9
    );
    // history: objective recorded, final violation small
    assert!(res.history.len() >= 2);
    // cross-check with IPOPT on the smoothed objective, from the SCP answer
    let eps = u.kms_to_nd(1e-5);
    let sm = smooth::solve(&p, &res.x, eps, 3000).unwrap();
    assert!(
        sm.violation <= 1e-7,
        "IPOPT: {} violation {:e}",
        sm.status,
        sm.violation
    );
    let rel = (sm.objective - res.objective) / res.objective;
    assert!(
        rel.abs() <= 0.01,
        "SCP {} vs IPOPT {} (rel {rel:e})",
        res.objective,
        sm.objective
    );
}

#[test]
fn ballistic_aldrin_reference_is_sane() {
    let r = ballistic::compute().unwrap();
    let model = ballistic::Model::simple().unwrap();
    let u = model.system.units();
    let (ve, vm) = (u.nd_to_kms(r.vinf_earth.0), u.nd_to_kms(r.vinf_mars));
    assert!((5.0..8.0).contains(&ve), "v∞ Earth {ve} km/s");
    assert!((8.0..11.0).contains(&vm), "v∞ Mars {vm} km/s");
    assert!((u.nd_to_kms(r.vinf_earth.1) - ve).abs() < 1e-6);
    assert!(r.candidate.mars_jump < ballistic::BALLISTIC_TOL);
    // Earth→Mars in a few months, the pair spans one synodic period
    assert!((100.0..250.0).contains(&u.nd_to_days(r.candidate.t1)));
    // the needed turn exceeds δ_max at 1.1 R and needs a periapsis below the surface
    let c11 = r.costs.iter().find(|c| c.rule == "1.1 R").unwrap();
    assert!(r.earth_turns[0].to_degrees() > c11.max_turn_deg);
    assert!(r.required_rp_km < 6378.0);
    // 7 identical flybys (the geometry repeats), costs grow with r_p,min
    assert!(r
        .earth_turns
        .iter()
        .all(|t| (t - r.earth_turns[0]).abs() < 1e-9));
    let dv: Vec<f64> = r.costs.iter().map(|c| c.dv_per_flyby_m_s).collect();
    assert!(dv[0] > 0.0 && dv[0] < dv[1] && dv[1] < dv[2], "{dv:?}");
    assert!((c11.dv_per_cycle_m_s - 7.0 * c11.dv_per_flyby_m_s).abs() < 1e-6);
    // the closed form Δv = 2 v sin((δ − δ_max)/2) is what is reported
    let phi = r.earth_turns[0] - c11.max_turn_deg.to_radians();
    assert!((c11.dv_per_flyby_m_s - 2000.0 * ve * (0.5 * phi).sin()).abs() < 1e-6);
}

#[test]
fn second_order_correction_reaches_the_same_optimum_in_far_fewer_iterations() {
    // near-ballistic caps 8/12 km/s: the first-order SCP creeps along its trust-region box
    // (743 iterations when measured); the corrected steps let the region grow
    let (p, x0) = seven_pairs(8.0, 12.0);
    let plain = scp::solve(&p, &x0, &first_order_settings()).unwrap();
    let corrected = scp::solve(&p, &x0, &scp::ScpSettings::default()).unwrap();
    assert!(
        plain.converged && corrected.converged,
        "{} / {}",
        plain.message,
        corrected.message
    );
    assert!(
        plain.history.len() > 400,
        "first-order: {} iterations",
        plain.history.len()
    );
    assert!(
        corrected.history.len() < 150,
        "corrected: {} iterations",
        corrected.history.len()
    );
    assert!(corrected.history.iter().any(|h| h.corrected && h.accepted));
    // the same local optimum (or a lower one), to the SCP's optimality tolerance
    let rel = (corrected.objective - plain.objective) / plain.objective;
    assert!(
        rel < 1e-5,
        "Σ|Δv| {} vs {} (relative {rel:e})",
        corrected.objective,
        plain.objective
    );
    assert!(corrected.violation <= 1e-10);
}

#[test]
fn a_stalled_violation_raises_the_penalty() {
    // tight caps 1/10 km/s: at the initial μ = 1 the merit's minimum is infeasible and the
    // first-order SCP lowers Σ|Δv| at a constant violation of ~0.1 for ~1000 iterations
    let (p, x0) = seven_pairs(1.0, 10.0);
    let budget = scp::ScpSettings {
        max_iter: 400,
        ..first_order_settings()
    };
    let plain = scp::solve(&p, &x0, &budget).unwrap();
    assert!(
        !plain.converged && plain.violation > 1e-2,
        "{}",
        plain.message
    );
    assert!(plain.history.iter().all(|h| h.penalty == 1.0));
    let res = scp::solve(
        &p,
        &x0,
        &scp::ScpSettings {
            max_iter: 400,
            ..scp::ScpSettings::default()
        },
    )
    .unwrap();
    assert!(res.converged && res.violation <= 1e-10, "{}", res.message);
    // the penalty was raised while the violation stalled, not only at a stationary point
    let window = scp::ScpSettings::default().penalty_window;
    let first_raise = res.history.iter().position(|h| h.penalty > 1.0).unwrap();
    assert!(
        first_raise <= 4 * window,
        "first raise at iteration {first_raise}"
    );
    let v = |i: usize| res.history[i].violation;
    assert!(
        v(first_raise) > 0.5 * v(first_raise - window),
        "the violation had halved in the window before the raise"
    );
}

#[test]
fn scp_settings_out_of_range_are_named() {
    let (p, x0) = seven_pairs(8.0, 12.0);
    for (settings, field) in [
        (
            scp::ScpSettings {
                penalty: -1.0,
                ..Default::default()
            },
            "penalty",
        ),
        (
            scp::ScpSettings {
                feas_tol: f64::NAN,
                ..Default::default()
            },
            "feas_tol",
        ),
        (
            scp::ScpSettings {
                max_iter: 0,
                ..Default::default()
            },
            "max_iter",
        ),
    ] {
        let err = scp::solve(&p, &x0, &settings).unwrap_err().to_string();
        assert!(err.contains(field), "{err}");
    }
}

#[test]
fn solar_mit_starts_from_the_chain_search() {
    // the relaxed S3 solar corner (7 pairs, v∞ ≤ 8/12 km/s): the generic Lambert chain
    // leads the SCP to a far worse local optimum than the best ballistic-search candidate
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/papers/sail-cyclers/configs/s5-chain-search/solar-earth-mars.toml"
    ))
    .unwrap();
    let cfg = ProblemConfig::from_toml(&text).unwrap();
    let settings = scp::ScpSettings::default();
    let m_s = |p: &MitProblem, j: f64| 1000.0 * p.chain.system.units().nd_to_kms(j);
    let (p, search) =
        warm_start::solve_problem(&cfg, warm_start::MitWarmStart::Search, &settings).unwrap();
    let (_, lambert) =
        warm_start::solve_problem(&cfg, warm_start::MitWarmStart::Lambert, &settings).unwrap();
    assert!(
        search.converged && lambert.converged,
        "{} / {}",
        search.message,
        lambert.message
    );
    let (s, l) = (m_s(&p, search.objective), m_s(&p, lambert.objective));
    assert!(
        s < 2000.0 && l > 10.0 * s,
        "search {s} m/s, Lambert {l} m/s"
    );
    // the study's MIT seed keeps the better of the two
    let chain = cfg.to_chain().unwrap();
    let (_, _, dv, converged) = sailcycler::nlp::warm_start::solve_mit(&chain).unwrap();
    assert!(converged);
    assert!((m_s(&p, dv) - s).abs() < 1e-6 * s, "{} vs {s}", m_s(&p, dv));
    // with the ballistic chain already searched (a study cell that also seeds from it) the
    // same answer; with a failed search the Lambert start's
    use sailcycler::nlp::warm_start::{ballistic_chain, solve_mit_from};
    let (_, searched) = ballistic_chain(&chain).unwrap();
    assert_eq!(solve_mit_from(&chain, Ok(searched)).unwrap().2, dv);
    let failed = Err(sailcycler::Error::Lambert("no candidate".into()));
    let (_, _, dv_lambert, _) = solve_mit_from(&chain, failed).unwrap();
    assert!(
        (m_s(&p, dv_lambert) - l).abs() < 1e-6 * l,
        "{} vs {l}",
        m_s(&p, dv_lambert)
    );
}
