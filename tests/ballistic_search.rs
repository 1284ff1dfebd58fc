//! The Lambert-arc search of alternating chains (A → B)ⁿ → A (`ballistic::search_chain`):
//! the simple model's Earth–Mars chain reproduces the Aldrin-type reference of `compute()`;
//! on the eccentric `solar` Earth–Mars and `altaira` Eden–Yavin chains the candidates are
//! real Lambert chains (the MIT leg mismatches vanish with zero impulses) inside the
//! problem's linear constraints; the search is deterministic; bad chains are clear errors;
//! `sailcycler ballistic PROBLEM.toml` writes `seeds.json`.

use sailcycler::ballistic::{self, ChainCandidate, SearchSettings};
use sailcycler::chain::Chain;
use sailcycler::config::{ProblemConfig, TimeSpec};
use sailcycler::mit::warm_start::{ballistic_warm_start, seed_warm_start};
use sailcycler::mit::MitProblem;
use sailcycler::nlp::warm_start;
use std::process::Command;

/// A problem of `n` pairs A, B, …, A over `n` synodic periods (default t0 window, r_p ≥ 1.1 R).
fn problem(system: &str, a: &str, b: &str, n: usize, extra: &str) -> ProblemConfig {
    let mut seq = Vec::new();
    for _ in 0..n {
        seq.push(format!("\"{a}\""));
        seq.push(format!("\"{b}\""));
    }
    seq.push(format!("\"{a}\""));
    let text = format!(
        "system = \"{system}\"\nsequence = [{}]\nn_seg = 3\nt_max = {{ synodic_periods = {n} }}\n{extra}",
        seq.join(", ")
    );
    ProblemConfig::from_toml(&text).unwrap()
}

fn chain_of(cfg: &ProblemConfig) -> Chain {
    cfg.to_chain().unwrap()
}

/// The candidate's MIT vector is a real Lambert chain: leg mismatches ≈ 0 with zero impulses,
/// and the problem's linear constraints hold.
fn check_lambert_chain(chain: &Chain, c: &ChainCandidate) {
    let p = MitProblem::new(chain.clone(), 3).unwrap();
    let x = seed_warm_start(&p, c).unwrap();
    assert_eq!(x.len(), p.n_var());
    assert_eq!(c.durations.len(), chain.n_legs());
    assert!(p.impulse_vectors(&x).iter().all(|v| v.norm() == 0.0));
    let cons = p.constraints(&x).unwrap();
    let mismatch = cons.eq[..6 * p.n_legs()]
        .iter()
        .fold(0.0_f64, |m, e| m.max(e.abs()));
    assert!(mismatch < 1e-11, "leg mismatch {mismatch:e}");
    assert!(
        p.linear_violation(&x) <= 1e-12,
        "{}",
        p.linear_violation(&x)
    );
    let d = &c.deficit;
    for v in [d.b_jump, d.turn_excess, d.speed_mismatch, d.vinf_bounds] {
        assert!(v.is_finite() && v >= 0.0, "{d:?}");
    }
    assert!(d.total().is_finite());
}

#[test]
fn simple_earth_mars_finds_the_reference() {
    let cfg = problem("simple", "Earth", "Mars", 7, "");
    let chain = chain_of(&cfg);
    let found = ballistic::search_chain(&chain, &SearchSettings::default()).unwrap();
    assert!(!found.is_empty() && found.len() <= 5);
    let r = ballistic::compute().unwrap();
    let s = ballistic::Model::simple().unwrap().synodic;
    let c = found
        .iter()
        .find(|c| {
            c.choice == r.candidate.choice
                && (c.t0 - r.candidate.t0).abs() < 1e-6
                && (c.durations[0] - r.candidate.t1).abs() < 1e-6
        })
        .unwrap_or_else(|| panic!("reference not among {found:#?}"));
    for (k, d) in c.durations.iter().enumerate() {
        let want = if k % 2 == 0 {
            r.candidate.t1
        } else {
            s - r.candidate.t1
        };
        assert!((d - want).abs() < 1e-6, "T_{k} = {d} vs {want}");
    }
    // ballistic: no jump at Mars, equal speeds at Earth; the turn costs the reference's Δv
    assert!(c.deficit.b_jump < 1e-9 && c.deficit.speed_mismatch < 1e-9);
    let u = chain.system.units();
    let c11 = r.costs.iter().find(|k| k.rule == "1.1 R").unwrap();
    let turn_m_s = 1000.0 * u.nd_to_kms(c.deficit.turn_excess);
    assert!(
        (turn_m_s - c11.dv_open_chain_m_s).abs() < 1e-3,
        "{turn_m_s} vs {}",
        c11.dv_open_chain_m_s
    );
    // the same MIT vector as the reference's warm start
    let p = MitProblem::new(chain.clone(), 3).unwrap();
    let xs = seed_warm_start(&p, c).unwrap();
    let xr = ballistic_warm_start(&p, &r).unwrap();
    let diff = xs
        .iter()
        .zip(&xr)
        .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(diff < 1e-6, "MIT vectors differ by {diff:e}");
    check_lambert_chain(&chain, c);
}

#[test]
fn solar_earth_mars_seven_pairs() {
    let chain = chain_of(&problem("solar", "Earth", "Mars", 7, ""));
    let found = ballistic::search_chain(&chain, &SearchSettings::default()).unwrap();
    assert!(!found.is_empty());
    for c in &found {
        check_lambert_chain(&chain, c);
    }
    // ranked, smallest deficit first; the eccentric orbits leave a deficit
    assert!(found
        .windows(2)
        .all(|w| w[0].deficit.total() <= w[1].deficit.total() + 1e-9));
    assert!(found[0].deficit.b_jump > 0.0);
    // deterministic
    let again = ballistic::search_chain(&chain, &SearchSettings::default()).unwrap();
    assert_eq!(found, again);
}

#[test]
fn altaira_eden_yavin_eight_pairs() {
    let chain = chain_of(&problem("altaira", "Eden", "Yavin", 8, ""));
    let found = ballistic::search_chain(
        &chain,
        &SearchSettings {
            top: 3,
            ..SearchSettings::default()
        },
    )
    .unwrap();
    assert!(!found.is_empty() && found.len() <= 3);
    for c in &found {
        check_lambert_chain(&chain, c);
    }
    // the sail warm start of the chain comes from the search
    assert!(warm_start::has_ballistic_reference(&chain));
    let x = warm_start::ballistic_start(&chain).unwrap();
    assert_eq!(x.len(), chain.layout().len());
    assert_eq!(x[chain.layout().t0()], found[0].t0);
}

#[test]
fn speed_bounds_enter_the_deficit() {
    let free = chain_of(&problem("solar", "Earth", "Mars", 2, ""));
    let capped = chain_of(&problem(
        "solar",
        "Earth",
        "Mars",
        2,
        "[vinf.Mars]\nupper_km_s = 1.0\n",
    ));
    let s = SearchSettings::default();
    let (a, b) = (
        ballistic::search_chain(&free, &s).unwrap(),
        ballistic::search_chain(&capped, &s).unwrap(),
    );
    assert_eq!(a[0].deficit.vinf_bounds, 0.0);
    assert!(b[0].deficit.vinf_bounds > 0.0);
    let u = capped.system.units();
    // every Mars side above 1 km/s counts: 2 sides × 2 Mars nodes
    let mars: f64 = [1, 3]
        .iter()
        .map(|&j| {
            let (vin, vout) = b[0].arcs.node(j);
            (vin.norm() - u.kms_to_nd(1.0)).max(0.0) + (vout.norm() - u.kms_to_nd(1.0)).max(0.0)
        })
        .sum();
    assert!((b[0].deficit.vinf_bounds - mars).abs() < 1e-12);
}

#[test]
fn unsearchable_chains_are_errors_naming_the_field() {
    let mut cfg = problem("solar", "Earth", "Mars", 2, "");
    cfg.sequence[2] = "Venus".into();
    let chain = chain_of(&cfg);
    let e = ballistic::search_chain(&chain, &SearchSettings::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("sequence[2]") && e.contains("Earth"), "{e}");
    assert!(!warm_start::has_ballistic_reference(&chain));
    assert!(warm_start::ballistic_start(&chain)
        .unwrap_err()
        .to_string()
        .contains("sequence[2]"));
    let mut cfg = problem("solar", "Earth", "Mars", 2, "");
    cfg.t_max = Some(TimeSpec::SynodicPeriods(1.5));
    let e = ballistic::search_chain(&chain_of(&cfg), &SearchSettings::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("t_max"), "{e}");
    let cfg = problem("solar", "Earth", "Mars", 2, "");
    let e = ballistic::search_chain(
        &chain_of(&cfg),
        &SearchSettings {
            top: 0,
            ..SearchSettings::default()
        },
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("top"), "{e}");
}

#[test]
fn cli_writes_seeds_json() {
    let bin = env!("CARGO_BIN_EXE_sailcycler");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("problem.toml");
    std::fs::write(
        &path,
        "system = \"solar\"\nsequence = [\"Earth\", \"Mars\", \"Earth\", \"Mars\", \"Earth\"]\n\
         n_seg = 2\nt_max = { synodic_periods = 2 }\n",
    )
    .unwrap();
    let out = dir.path().join("out");
    let o = Command::new(bin)
        .args(["ballistic", path.to_str().unwrap(), "--out"])
        .arg(&out)
        .args(["--top", "3"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(
        table.contains("D [m/s]") && table.lines().count() >= 2,
        "{table}"
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("seeds.json")).unwrap()).unwrap();
    let cands = v["candidates"].as_array().unwrap();
    assert!(!cands.is_empty() && cands.len() <= 3);
    let c = &cands[0];
    assert_eq!(c["leg_durations_days"].as_array().unwrap().len(), 4);
    assert_eq!(c["nodes"].as_array().unwrap().len(), 5);
    assert!(c["t0_calendar_tdb"].as_str().unwrap().starts_with("20"));
    assert!(c["deficit_m_s"]["total_m_s"].as_f64().unwrap().is_finite());
    // 1 + N + 6N + 3 n N with N = 4 legs, n = 2
    assert_eq!(
        c["mit_decision_vector"].as_array().unwrap().len(),
        1 + 4 * 13
    );
    // a non-alternating sequence is a clear error, no panic
    std::fs::write(
        &path,
        "system = \"solar\"\nsequence = [\"Earth\", \"Mars\", \"Mars\"]\nn_seg = 2\n\
         t_max = { synodic_periods = 1 }\n",
    )
    .unwrap();
    let o = Command::new(bin)
        .args(["ballistic", path.to_str().unwrap(), "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("sequence[2]"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    // --top only with a problem
    let o = Command::new(bin)
        .args(["ballistic", "--top", "2", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("--top"));
}
