//! A one-cell self-cycler study (Earth, 3 legs, v∞ ≥ 1 km/s, 3 segments, 2 trials) for the
//! tests of how trials run.

/// The study file.
pub const ONE_CELL: &str = r#"
[study]
kind = "self_cycler"
name = "test"
planet = "Earth"
n_legs = [3]
vinf_lower_km_s = [1.0]
trials = 2
[problem]
system = "simple"
n_seg = 3
"#;

/// Run the multi-start of the study's only cell: 2 trials from seeded default guesses, run
/// by `executor`.
pub fn run_cell(
    executor: &sailcycler::Executor,
) -> sailcycler::Result<sailcycler::nlp::solve::MultiStart> {
    use sailcycler::study::{multistart, StudyConfig};
    let cfg = StudyConfig::from_toml(ONE_CELL)?;
    let cell = &cfg.cells()?[0];
    let chain = cell.problem.to_chain()?;
    let plan = multistart::TrialPlan {
        trials: 2,
        fresh: 0,
        stale: 0,
        screen: None,
    };
    let run = multistart::run_cell_on(
        executor,
        &chain,
        &cell.problem,
        &cell.key,
        &[],
        plan,
        &cfg.study.perturbation,
    )?;
    Ok(run.multi_start)
}
