//! Solve a minimum-β cycler from Rust: read a problem, build its chain, start from a seeded
//! default guess, run one minimum-β trial and check it by the independent validation.
//!
//! `cargo run --release --example solve_in_code [PROBLEM.toml]`
//! (default `examples/earth_self_cycler.toml`).

use sailcycler::config::ProblemConfig;
use sailcycler::nlp::{guess::default_guess, multistart::trial_rng, solve::solve_from};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "examples/earth_self_cycler.toml".into());
    let cfg = ProblemConfig::from_toml(&std::fs::read_to_string(&path)?)?;
    let chain = cfg.to_chain()?;
    let start = default_guess(
        &chain,
        &cfg.guess,
        &mut trial_rng(cfg.guess.seed, "code", 0),
    );
    let trial = solve_from(&chain, start, 0, &cfg.solver, &cfg.integrator)?;
    let violation = trial.validation.as_ref().map(|v| v.max_violation);
    println!(
        "β = {:.6} ({:?}, {} IPOPT iterations), validated feasible: {} (max violation {:?})",
        trial.beta,
        trial.stop,
        trial.iterations,
        trial.is_feasible(),
        violation
    );
    Ok(())
}
