//! The two interior-point backends on the same problem: Debian's Ipopt and, with the cargo
//! feature `ripopt`, the pure-Rust ripopt. Without the feature `backend = "ripopt"` is refused
//! when the problem is read.

use sailcycler::config::{Backend, ProblemConfig};

fn self_cycler() -> ProblemConfig {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/earth_self_cycler.toml"
    );
    ProblemConfig::from_toml(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[cfg(feature = "ripopt")]
#[test]
fn ripopt_and_ipopt_reach_the_same_minimum() {
    use sailcycler::config::HessianMode;
    use sailcycler::nlp::solve::solve_from;
    let solve = |backend, hessian| {
        let mut cfg = self_cycler();
        cfg.solver.backend = backend;
        cfg.solver.hessian = hessian;
        let chain = cfg.to_chain().unwrap();
        let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(1);
        let start = sailcycler::nlp::guess::default_guess(&chain, &cfg.guess, &mut rng);
        let t = solve_from(&chain, start, 0, &cfg.solver, &cfg.integrator).unwrap();
        eprintln!(
            "{backend:?} {hessian:?}: β = {} ({:?}, {} iterations)",
            t.beta, t.stop, t.iterations
        );
        assert!(
            t.is_feasible(),
            "{backend:?} {hessian:?}: {:?}",
            t.validation
        );
        assert!(t.converged, "{backend:?} {hessian:?}: {:?}", t.history);
        t.beta
    };
    let ipopt = solve(Backend::Ipopt, HessianMode::FiniteDifference);
    let ripopt = solve(Backend::Ripopt, HessianMode::FiniteDifference);
    assert!(
        (ripopt - ipopt).abs() <= 1e-5 * ipopt,
        "{ripopt} vs {ipopt}"
    );
    // ripopt's own quasi-Newton mode converges too (to the L-BFGS schedule's point)
    let lbfgs = solve(Backend::Ripopt, HessianMode::LimitedMemory);
    assert!(
        lbfgs >= ipopt * (1.0 - 1e-5),
        "{lbfgs} below the Newton minimum {ipopt}"
    );
}

#[cfg(not(feature = "ripopt"))]
#[test]
fn ripopt_is_refused_without_the_feature() {
    let mut cfg = self_cycler();
    cfg.solver.backend = Backend::Ripopt;
    let err = cfg.to_chain().unwrap_err().to_string();
    assert!(
        err.contains("solver.backend") && err.contains("ripopt"),
        "{err}"
    );
}

#[test]
fn ipopt_is_the_default_backend() {
    assert_eq!(self_cycler().solver.backend, Backend::Ipopt);
}
