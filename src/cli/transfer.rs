//! `sailcycler transfer PROBLEM.toml`: the seeded multi-start of one sail transfer
//! (docs/transfer.md).

use sailcycler::report::output;
use sailcycler::transfer::{self, TransferConfig, TransferReport};
use sailcycler::Error;
use std::path::{Path, PathBuf};

/// The arguments of `sailcycler transfer`.
#[derive(clap::Args)]
pub struct TransferArgs {
    /// The transfer file (TOML).
    pub problem: PathBuf,
    /// Output directory [default: results/<problem file stem>].
    #[arg(short, long)]
    pub out: Option<PathBuf>,
    /// Number of random starts (overrides `solver.trials`).
    #[arg(long)]
    pub trials: Option<usize>,
    /// Seed of the random starts (overrides `solver.seed`).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Print nothing but errors.
    #[arg(short, long)]
    pub quiet: bool,
}

/// Solve the transfer, write `solution.json` to the output directory and print the best
/// validated transfer; an error naming every trial's IPOPT status when none is feasible.
pub fn run(args: TransferArgs) -> sailcycler::Result<()> {
    let mut cfg = TransferConfig::from_toml(&super::read_text(&args.problem)?)?;
    if let Some(t) = args.trials {
        cfg.solver.trials = t;
    }
    if let Some(s) = args.seed {
        cfg.solver.seed = s;
    }
    let problem = cfg.to_problem()?;
    let out = args.out.unwrap_or_else(|| {
        output::default_out_dir(Path::new("results"), &args.problem, "transfer")
    });
    output::ensure_writable_dir(&out)?;
    let name = args.problem.file_stem().map_or_else(
        || "transfer".to_owned(),
        |s| s.to_string_lossy().into_owned(),
    );
    let result = transfer::solve(&problem)?;
    let report = TransferReport::new(&name, &problem, &result);
    output::write_json(&out.join("solution.json"), &report)?;
    if let Some(best) = result.best {
        let title = format!("{name}: {}", report.objective);
        transfer::figures::write_transfer_figures(
            &problem,
            &result.trials[best].y,
            &out,
            "transfer",
            &title,
        )?;
    }
    if !args.quiet {
        for t in &report.trial_summaries {
            out!(
                "trial {:>3}: {:<28} {:>4} it {:>8.2} s  objective {:.10}  mismatch {}",
                t.trial,
                t.status,
                t.iterations,
                t.wall_s,
                t.objective,
                t.max_mismatch
                    .map_or("-".to_owned(), |m| format!("{m:.1e}"))
            );
        }
    }
    match &report.best {
        Some(b) => {
            if !args.quiet {
                out!(
                    "{name}: {} = {:.10} (tof {:.6} TU{}{}, c_sail {:.6}), {}/{} trials feasible, mismatch {:.1e}; wrote {}",
                    report.objective,
                    b.objective,
                    b.tof,
                    b.tof_days.map_or(String::new(), |d| format!(" = {d:.3} days")),
                    match (&b.departure_date, &b.arrival_date) {
                        (Some(d), Some(a)) => format!(", {d} → {a} TDB"),
                        _ => String::new(),
                    },
                    b.c_sail,
                    report.feasible_trials,
                    report.trials,
                    b.validation.max_mismatch,
                    out.join("solution.json").display()
                );
            }
            Ok(())
        }
        None => Err(Error::NoFeasibleTrial {
            statuses: report
                .trial_summaries
                .iter()
                .map(|t| t.status.as_str())
                .collect::<Vec<_>>()
                .join(", "),
        }),
    }
}
