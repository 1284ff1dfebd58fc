//! Whole-NLP Jacobian of the multi-leg chain vs AD and finite differences.

#[path = "common/small_chains.rs"]
mod small_chains;

use sailcycler::check::{check_chain, random_chain_point, Thresholds};
use sailcycler::config::ProblemConfig;

#[test]
fn chain_jacobian_matches_ad_and_fd() {
    for (text, seed) in [
        small_chains::FLYBY,
        small_chains::SELF_CYCLER,
        small_chains::STOPOVER,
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
