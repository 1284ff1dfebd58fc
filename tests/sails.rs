//! Separate sails (`[sails] mode = "per_class"`, docs/chain.md#separate-sails): the single
//! mode keeps the historical layout, rows and values bit for bit; the moved β columns and the
//! epigraph rows match AD and finite differences, and so does the Hessian; bad `[sails]`
//! input is refused naming the field.

#[path = "common/small_chains.rs"]
mod small_chains;

use sailcycler::chain::layout::SailClass;
use sailcycler::chain::{ClassObjective, Sails};
use sailcycler::check::{
    chain_hessian_thresholds, check_chain, check_chain_hessian, random_chain_point, Thresholds,
};
use sailcycler::config::ProblemConfig;

fn chain_of(text: &str) -> sailcycler::chain::Chain {
    ProblemConfig::from_toml(text).unwrap().to_chain().unwrap()
}

/// Four encounters, two classes: E → M (outbound), M → E (inbound), E → M (outbound).
const FOUR: &str = r#"system = "simple"
sequence = ["Earth", "Mars", "Earth", "Mars"]
n_seg = 3
cut = 0.5
t_max = { synodic_periods = 3 }
integrator = { tol = 1e-13 }"#;

const OBJECTIVES: [&str; 3] = [
    "\n[sails]\nmode = \"per_class\"\n",
    "\n[sails]\nmode = \"per_class\"\nobjective = \"sum\"\n",
    "\n[sails]\nmode = \"per_class\"\nobjective = { weighted = [2.0, 0.5] }\n",
];

#[test]
fn single_mode_is_the_historical_problem() {
    let (text, seed) = small_chains::FLYBY;
    let implicit = chain_of(text);
    let explicit = chain_of(&format!("{text}\n[sails]\nmode = \"single\"\n"));
    assert_eq!(explicit.sails, Sails::Single);
    let (l, n) = (implicit.layout(), implicit.shape.n_seg);
    assert_eq!(l, explicit.layout());
    // the documented layout: β at 0, 2 + N (3n + 8) slots, every leg on slot 0
    assert_eq!(l.len(), 2 + 2 * (3 * n + 8));
    assert_eq!(l.sail_slots(), vec![0]);
    assert_eq!(l.epigraph(), None);
    assert!((0..2).all(|k| implicit.sail_slot(k) == 0));
    assert_eq!(implicit.rows(), explicit.rows());
    assert_eq!(implicit.rows().len(), 6 * 2 + 2 + 2 * 2 + 1);
    assert_eq!(implicit.jacobian_structure(), explicit.jacobian_structure());
    assert_eq!(implicit.variable_bounds(), explicit.variable_bounds());
    assert_eq!(implicit.constraint_bounds(), explicit.constraint_bounds());
    let x = random_chain_point(&implicit, seed);
    let tol = implicit.tol;
    let (g0, g1) = (
        implicit.constraints(&x, &tol).unwrap(),
        explicit.constraints(&x, &tol).unwrap(),
    );
    assert_eq!(g0, g1);
    assert_eq!(implicit.objective(&x), x[0]);
    assert_eq!(implicit.class_betas(&x), None);
    // the written configuration of a single-sail problem has no [sails] table
    let cfg = ProblemConfig::from_toml(&format!("{text}\n[sails]\nmode = \"single\"\n")).unwrap();
    assert!(!toml::to_string(&cfg).unwrap().contains("sails"));

    // separate sails with β_out = β_in = β reproduce every single-sail row exactly: only the
    // variable that feeds β moved
    for extra in OBJECTIVES {
        let per = chain_of(&format!("{text}{extra}"));
        let y = per.from_single_sail(&x).unwrap();
        let gp = per.constraints(&y, &tol).unwrap();
        assert_eq!(&gp[..g0.len()], &g0[..]);
        assert!(gp[g0.len()..].iter().all(|&v| v == 0.0), "{gp:?}");
        assert!(per.from_single_sail(&y).is_none());
    }
}

#[test]
fn the_classes_follow_the_first_planet() {
    let chain = chain_of(&format!("{FOUR}{}", OBJECTIVES[0]));
    let classes: Vec<SailClass> = (0..3).map(|k| chain.leg_class(k)).collect();
    assert_eq!(
        classes,
        [SailClass::Outbound, SailClass::Inbound, SailClass::Outbound]
    );
    let l = chain.layout();
    let single_len = 2 + 3 * (3 * 3 + 8);
    assert_eq!(l.sail(SailClass::Outbound), 0);
    assert_eq!(l.sail(SailClass::Inbound), single_len);
    assert_eq!(l.epigraph(), Some(single_len + 1));
    assert_eq!(l.len(), single_len + 2);
    assert_eq!(chain.sail_slot(1), single_len);
    assert_eq!(chain.sail_slot(2), 0);
    assert_eq!(chain.objective_terms(), vec![(single_len + 1, 1.0)]);
    let sum = chain_of(&format!("{FOUR}{}", OBJECTIVES[1]));
    assert_eq!(sum.layout().len(), single_len + 1);
    assert_eq!(sum.objective_terms(), vec![(0, 1.0), (single_len, 1.0)]);
    let weighted = chain_of(&format!("{FOUR}{}", OBJECTIVES[2]));
    assert_eq!(
        weighted.sails,
        Sails::PerClass(ClassObjective::Weighted([2.0, 0.5]))
    );
    assert_eq!(
        weighted.objective_terms(),
        vec![(0, 2.0), (single_len, 0.5)]
    );
}

#[test]
fn separate_sails_jacobian_matches_ad_and_fd() {
    for (text, seed) in [small_chains::FLYBY, small_chains::STOPOVER, (FOUR, 7)] {
        for extra in OBJECTIVES {
            let chain = chain_of(&format!("{text}{extra}"));
            let x = random_chain_point(&chain, seed);
            let checks = check_chain(&chain, &x, 1e-6).unwrap();
            // β_out, β_in (and s for max) instead of β
            let expected = 8 + usize::from(chain.layout().epigraph().is_some());
            assert_eq!(checks.len(), expected);
            for b in checks {
                eprintln!("{b:?}");
                assert!(b.passes_ad(&Thresholds::PROPAGATED), "{b:?}");
                assert!(b.passes_fd(&Thresholds::PROPAGATED), "{b:?}");
            }
        }
    }
}

#[test]
fn separate_sails_hessian_matches_hyperdual_and_plain_differences() {
    for extra in [OBJECTIVES[0], OBJECTIVES[1]] {
        let chain = chain_of(&format!("{}{extra}", small_chains::FLYBY.0));
        let x = random_chain_point(&chain, 11);
        let checks = check_chain_hessian(&chain, &x, 11).unwrap();
        assert_eq!(checks.len(), 8, "4 families × (coloured, exact)");
        for b in checks {
            eprintln!("{b:?}");
            let t = &chain_hessian_thresholds(&b);
            assert!(b.passes_ad(t), "{b:?}");
            assert!(b.passes_fd(t), "{b:?}");
        }
    }
}

#[test]
fn bad_sails_input_names_the_field() {
    let (text, _) = small_chains::FLYBY;
    for (extra, field, allowed) in [
        ("mode = \"twin\"", "unknown variant `twin`", "per_class"),
        (
            "mode = \"per_class\"\nobjective = \"min\"",
            "unknown variant `min`",
            "weighted",
        ),
        (
            "mode = \"per_class\"\nobjective = { weighted = [0.0, 1.0] }",
            "sails.objective.weighted[0]",
            "0 < w",
        ),
        (
            "mode = \"per_class\"\nobjective = { weighted = [1.0, nan] }",
            "sails.objective.weighted[1]",
            "0 < w",
        ),
        (
            "mode = \"per_class\"\nobjective = { weighted = [1.0, -2.0] }",
            "sails.objective.weighted[1]",
            "0 < w",
        ),
        (
            "mode = \"single\"\nobjective = \"sum\"",
            "sails.objective",
            "per_class",
        ),
        (
            "mode = \"per_class\"\nsail = 2",
            "unknown field `sail`",
            "mode",
        ),
    ] {
        let err = ProblemConfig::from_toml(&format!("{text}\n[sails]\n{extra}\n"))
            .and_then(|c| c.to_chain())
            .unwrap_err()
            .to_string();
        assert!(
            err.contains(field) && err.contains(allowed),
            "{extra}: {err}"
        );
    }
    // a chain whose every leg departs the first planet has one class only
    let err = ProblemConfig::from_toml(&format!(
        "{}\n[sails]\nmode = \"per_class\"\n",
        small_chains::SELF_CYCLER.0
    ))
    .unwrap()
    .to_chain()
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("sails.mode") && err.contains("per_class") && err.contains("inbound legs"),
        "{err}"
    );
}

/// The example with 4 segments per leg and `[sails]` replaced by `sails`.
fn example_with(sails: &str) -> ProblemConfig {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/earth_mars_separate_sails.toml"
    );
    let text = std::fs::read_to_string(path).unwrap();
    let (head, tail) = text.split_once("\n[sails]\n").unwrap();
    let guess = &tail[tail.find("[guess]").unwrap()..];
    let mut cfg = ProblemConfig::from_toml(
        &format!("{head}\n{sails}\n{guess}").replace("n_seg = 6", "n_seg = 4"),
    )
    .unwrap();
    // a stop-over chain (v∞ ≡ 0 at Earth): its cold confirming rounds end on solver failures
    // (benches/NLP.md); with the primal-dual warm start they settle, which is what the
    // comparison of the sail modes needs
    cfg.solver.warm_multipliers = true;
    cfg
}

#[test]
fn separate_sails_never_need_more_than_one_sail() {
    use sailcycler::nlp::guess::PerturbationSizes;
    use sailcycler::nlp::multistart::trial_starts;
    use sailcycler::nlp::solve::solve_from;
    use sailcycler::report::solution::SolutionReport;
    let single_cfg = example_with("");
    let single = single_cfg.to_chain().unwrap();
    assert_eq!(single.sails, Sails::Single);
    let start = trial_starts(
        &single,
        &single_cfg,
        "",
        &[],
        1,
        0,
        &PerturbationSizes::default(),
    )
    .remove(0);
    let clock = std::time::Instant::now();
    let one = solve_from(
        &single,
        start,
        0,
        &single_cfg.solver,
        &single_cfg.integrator,
    )
    .unwrap();
    eprintln!(
        "single: β = {:.6} ({:?}, {} iterations, {:.1} s)",
        one.beta,
        one.stop,
        one.iterations,
        clock.elapsed().as_secs_f64()
    );
    assert!(one.converged && one.is_feasible(), "{:?}", one.history);
    assert!(one.class_betas.is_none());
    for (sails, objective) in [
        ("[sails]\nmode = \"per_class\"\n", "max"),
        (
            "[sails]\nmode = \"per_class\"\nobjective = \"sum\"\n",
            "sum",
        ),
    ] {
        let cfg = example_with(sails);
        let chain = cfg.to_chain().unwrap();
        let lifted = chain.from_single_sail(&one.x).unwrap();
        // the lifted single optimum is feasible: β_out = β_in = s = β
        let v = sailcycler::nlp::validate::validate(&chain, &lifted, 1e-13, 1e-8).unwrap();
        assert!(v.feasible, "{v:?}");
        let clock = std::time::Instant::now();
        let t = solve_from(&chain, lifted, 0, &cfg.solver, &cfg.integrator).unwrap();
        let [b_out, b_in] = t.class_betas.unwrap();
        eprintln!(
            "per_class {objective}: objective {:.6}, β_out {b_out:.6}, β_in {b_in:.6} ({:?}, {} iterations, {:.1} s)",
            t.beta,
            t.stop,
            t.iterations,
            clock.elapsed().as_secs_f64()
        );
        assert!(t.is_feasible(), "{:?}", t.history);
        assert_eq!(t.beta, chain.objective(&t.x));
        match objective {
            "max" => {
                assert!(t.beta <= one.beta, "{} > {}", t.beta, one.beta);
                // the epigraph holds at the solution
                assert!(b_out <= t.beta + 1e-8 && b_in <= t.beta + 1e-8);
                assert!(b_out.max(b_in) >= t.beta - 1e-6, "s is tight");
            }
            _ => {
                assert_eq!(t.beta, b_out + b_in);
                // two sails are strictly cheaper than two copies of the single one
                assert!(t.beta < 2.0 * one.beta, "{} ≥ 2 × {}", t.beta, one.beta);
            }
        }
        // the report names each sail with its units
        let report = SolutionReport::of_solution(&chain, &cfg, &t.x, t.validation.clone(), None);
        let json = serde_json::to_value(&report).unwrap();
        let s = &json["sails"];
        assert_eq!(s["objective"], objective);
        assert_eq!(s["sails"][0]["class"], "outbound");
        assert_eq!(s["sails"][1]["legs"], serde_json::json!([1]));
        assert_eq!(s["sails"][1]["beta"], b_in);
        assert!(s["sails"][0]["area_to_mass_m2_kg"].as_f64().unwrap() > 0.0);
        assert!(
            s["sails"][0]["characteristic_acceleration_mm_s2"]
                .as_f64()
                .unwrap()
                > 0.0
        );
        assert_eq!(json["beta"], b_out.max(b_in));
    }
}
