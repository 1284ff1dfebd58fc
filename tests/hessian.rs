//! The coloured finite-difference Hessian of the Lagrangian (`nlp::hessian`): every entry
//! against hyper-dual second derivatives of the generic constraints and against uncoloured
//! central differences, per constraint family, and its structure (lower triangle, no
//! duplicates, every diagonal entry).

#[path = "common/small_chains.rs"]
mod small_chains;

use sailcycler::check::{
    chain_hessian_thresholds, check_chain_hessian, random_chain_point, EXACT_HESSIAN,
};
use sailcycler::config::ProblemConfig;
use sailcycler::nlp::hessian::ColouredHessian;
use sailcycler::nlp::problem::variable_scales;

const PROBLEMS: [(&str, u64); 3] = [
    small_chains::FLYBY,
    small_chains::SELF_CYCLER,
    small_chains::STOPOVER,
];

#[test]
fn coloured_and_exact_hessians_match_hyperdual_and_plain_differences() {
    for (text, seed) in PROBLEMS {
        let chain = ProblemConfig::from_toml(text).unwrap().to_chain().unwrap();
        let x = random_chain_point(&chain, seed);
        let checks = check_chain_hessian(&chain, &x, seed).unwrap();
        assert!(!checks.is_empty());
        assert!(checks.iter().any(|b| b.name.starts_with("exact")));
        for b in checks {
            eprintln!("{b:?}");
            let t = &chain_hessian_thresholds(&b);
            assert!(b.passes_ad(t), "{b:?}");
            assert!(b.passes_fd(t), "{b:?}");
        }
    }
}

/// The real-date ephemerides (JPL elements with secular rates): the planet jerk enters the
/// exact Hessian through the node epochs.
#[test]
fn exact_hessian_with_jpl_ephemerides_matches_hyperdual() {
    let text = r#"system = "solar-jpl"
sequence = ["Earth", "Mars", "Earth"]
n_seg = 3
cut = 0.5
t_max = { synodic_periods = 2 }
t0_window = ["2030-01-01", "2032-01-01"]
integrator = { tol = 1e-13 }"#;
    let chain = ProblemConfig::from_toml(text).unwrap().to_chain().unwrap();
    let x = random_chain_point(&chain, 5);
    let checks = check_chain_hessian(&chain, &x, 5).unwrap();
    for b in checks.iter().filter(|b| b.name.starts_with("exact")) {
        eprintln!("{b:?}");
        assert!(b.passes_ad(&EXACT_HESSIAN), "{b:?}");
        assert!(b.passes_fd(&EXACT_HESSIAN), "{b:?}");
    }
}

#[test]
fn hessian_structure_is_a_lower_triangle_with_every_diagonal_and_fewer_colours() {
    for (text, _) in PROBLEMS {
        let chain = ProblemConfig::from_toml(text).unwrap().to_chain().unwrap();
        let h = ColouredHessian::new(&chain, &variable_scales(&chain), 1e-12);
        let n = chain.layout().len();
        let mut seen = std::collections::BTreeSet::new();
        for &(i, j) in h.structure() {
            assert!(i >= j && i < n, "({i}, {j})");
            assert!(seen.insert((i, j)), "({i}, {j}) listed twice");
        }
        assert!((0..n).all(|i| seen.contains(&(i, i))));
        assert!(h.colours() < n, "{} colours for {n}", h.colours());
    }
    // the 14-leg Earth–Mars chain: 534 variables in 57 colours (16 dense + 41)
    let text = std::fs::read_to_string("examples/earth_mars_near_ballistic.toml").unwrap();
    let chain = ProblemConfig::from_toml(&text).unwrap().to_chain().unwrap();
    let h = ColouredHessian::new(&chain, &variable_scales(&chain), 1e-12);
    assert_eq!(chain.layout().len(), 534);
    assert!(h.colours() <= 60, "{} colours", h.colours());
}

/// A minimum found with one Hessian is a minimum for the other: on the small flyby chain
/// with v∞ ≤ 1 km/s (unbounded, it is ballistic) each mode's converged solution, re-solved
/// from itself with the other mode, does not lower β by more than 1e-4 relative (the two
/// modes may end in different local minima from the same guess: 0.05395 and 0.05309 here).
#[test]
fn exact_and_difference_hessian_minima_are_fixed_points_of_each_other() {
    use sailcycler::config::HessianMode;
    use sailcycler::nlp::guess::default_guess;
    use sailcycler::nlp::solve::solve_from;
    let text = format!(
        "{}\n[vinf.Earth]\nupper_km_s = 1.0\n[vinf.Mars]\nupper_km_s = 1.0\n",
        small_chains::FLYBY.0
    );
    let solve = |hessian, start: Option<Vec<f64>>| {
        let mut cfg = ProblemConfig::from_toml(&text).unwrap();
        cfg.solver.hessian = hessian;
        cfg.integrator.tol = 1e-12;
        let chain = cfg.to_chain().unwrap();
        let start = start.unwrap_or_else(|| {
            let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(3);
            default_guess(&chain, &cfg.guess, &mut rng)
        });
        let t = solve_from(&chain, start, 0, &cfg.solver, &cfg.integrator).unwrap();
        eprintln!(
            "{hessian:?}: β = {} ({:?}, {} iterations, {} rounds)",
            t.beta,
            t.stop,
            t.iterations,
            t.history.len()
        );
        assert!(t.is_feasible(), "{hessian:?}: {:?}", t.validation);
        assert!(t.converged, "{hessian:?}: {:?}", t.history);
        t
    };
    for (first, second) in [
        (HessianMode::Exact, HessianMode::FiniteDifference),
        (HessianMode::FiniteDifference, HessianMode::Exact),
    ] {
        let a = solve(first, None);
        let b = solve(second, Some(a.x.clone()));
        assert!(
            b.beta >= a.beta * (1.0 - 1e-4),
            "{first:?} minimum {} lowered to {} by {second:?}",
            a.beta,
            b.beta
        );
    }
}
