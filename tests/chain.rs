//! Whole-NLP Jacobian of the multi-leg chain vs AD and finite differences.

use sailcycler::check::{check_chain, random_chain_point, Thresholds};
use sailcycler::config::ProblemConfig;

#[test]
fn chain_jacobian_matches_ad_and_fd() {
    for (text, seed) in [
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
    ] {
        let chain = ProblemConfig::from_toml(text).unwrap().to_chain().unwrap();
        let x = random_chain_point(&chain, seed);
        let checks = check_chain(&chain, &x, 1e-6).unwrap();
        assert_eq!(checks.len(), 7);
        for b in checks {
            eprintln!("{b:?}");
            assert!(b.passes_ad(&Thresholds::PROPAGATED), "{b:?}");
            assert!(b.passes_fd(&Thresholds::PROPAGATED), "{b:?}");
        }
    }
}
