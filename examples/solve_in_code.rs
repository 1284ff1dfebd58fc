//! Solve a minimum-β cycler from Rust: a problem file → `Problem::solve` → the solution, its
//! independent validation and `solution.json`.
//!
//! `cargo run --release --example solve_in_code [PROBLEM.toml]`
//! (default `examples/earth_self_cycler.toml`).

use sailcycler::{Problem, SolveOptions};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "examples/earth_self_cycler.toml".into());
    let problem = Problem::from_file(&path)?;
    let solution = problem.solve(&SolveOptions {
        trials: Some(2),
        ..SolveOptions::default()
    })?;
    let v = solution.validation().ok_or("no validation")?;
    println!(
        "β = {:.6} ({:?}), A/m = {:.2} m²/kg, validated: max violation {:.1e}",
        solution.beta(),
        solution.stop(),
        solution.report.area_to_mass_m2_kg,
        v.max_violation
    );
    std::fs::write("solution.json", solution.to_json()?)?;
    Ok(())
}
