//! The coloured finite-difference Hessian of the Lagrangian (`nlp::hessian`): every entry
//! against hyper-dual second derivatives of the generic constraints and against uncoloured
//! central differences, per constraint family, and its structure (lower triangle, no
//! duplicates, every diagonal entry).

use sailcycler::check::{check_chain_hessian, random_chain_point, HESSIAN};
use sailcycler::config::ProblemConfig;
use sailcycler::nlp::hessian::ColouredHessian;
use sailcycler::nlp::problem::variable_scales;

const PROBLEMS: [(&str, u64); 3] = [
    (
        r#"system = "simple"
sequence = ["Earth", "Mars", "Earth"]
n_seg = 4
cut = 0.5
t_max = { synodic_periods = 2 }
integrator = { tol = 1e-13 }"#,
        1,
    ),
    (
        r#"system = "solar"
sequence = ["Earth", "Earth", "Earth", "Earth"]
n_seg = 3
cut = 0.34
t_max = { orbital_periods = 1 }
integrator = { tol = 1e-13 }"#,
        2,
    ),
    (
        r#"system = "altaira"
sequence = ["Eden", "Yavin", "Eden"]
n_seg = 3
cut = 0.7
t_max = { synodic_periods = 1 }
integrator = { tol = 1e-13 }
[vinf.Yavin]
upper_km_s = 0.0"#,
        3,
    ),
];

#[test]
fn coloured_hessian_matches_hyperdual_and_plain_differences() {
    for (text, seed) in PROBLEMS {
        let chain = ProblemConfig::from_toml(text).unwrap().to_chain().unwrap();
        let x = random_chain_point(&chain, seed);
        let checks = check_chain_hessian(&chain, &x, seed).unwrap();
        assert!(!checks.is_empty());
        for b in checks {
            eprintln!("{b:?}");
            assert!(b.passes_ad(&HESSIAN), "{b:?}");
            assert!(b.passes_fd(&HESSIAN), "{b:?}");
        }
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
