//! Whole-NLP Jacobian of the multi-leg chain vs AD and finite differences.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sailcycler::check::{check_chain, Thresholds};
use sailcycler::config::ProblemConfig;

fn random_point(chain: &sailcycler::chain::Chain, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let l = chain.layout();
    let mut x = vec![0.0; l.len()];
    x[l.beta()] = rng.random_range(0.01..0.1);
    x[l.t0()] = rng.random_range(0.0..5.0);
    for k in 0..chain.n_legs() {
        for i in 0..chain.shape.n_seg {
            x[l.cone(k, i)] = rng.random_range(0.1..1.4);
            x[l.clock(k, i)] = rng.random_range(-3.0..3.0);
        }
        x[l.duration(k)] = chain.t_max / chain.n_legs() as f64 * rng.random_range(0.7..0.95);
        for i in 0..chain.shape.n_seg - 1 {
            x[l.logit(k, i)] = rng.random_range(-0.5..0.5);
        }
        for s in [l.v_out(k), l.v_in(k + 1)] {
            x[s] = rng.random_range(0.01..0.2);
            for d in 1..4 {
                x[s + d] = rng.random_range(-1.0..1.0);
            }
        }
    }
    x
}

#[test]
fn chain_jacobian_matches_ad_and_fd() {
    for (text, seed) in [
        (r#"system = "simple"
sequence = ["Earth", "Mars", "Earth"]
n_seg = 4
cut = 0.5
t_max = { synodic_periods = 2 }
integrator = { tol = 1e-13 }"#, 1),
        (r#"system = "solar"
sequence = ["Earth", "Earth", "Earth", "Earth"]
n_seg = 3
cut = 0.34
t_max = { orbital_periods = 1 }
integrator = { tol = 1e-13 }"#, 2),
    ] {
        let chain = ProblemConfig::from_toml(text).unwrap().to_chain().unwrap();
        let x = random_point(&chain, seed);
        let checks = check_chain(&chain, &x, 1e-6).unwrap();
        assert_eq!(checks.len(), 7);
        for b in checks {
            eprintln!("{b:?}");
            assert!(b.passes_ad(&Thresholds::PROPAGATED), "{b:?}");
            assert!(b.passes_fd(&Thresholds::PROPAGATED), "{b:?}");
        }
    }
}
