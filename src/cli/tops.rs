//! `sailcycler tops P0…P5|all`: the TOPS solar-sail problems of pykep's gym solved as
//! transfers (papers/tops/README.md).

use sailcycler::report::output;
use sailcycler::transfer::config::SolverConfig;
use sailcycler::transfer::{self, tops, TransferReport};
use sailcycler::Error;
use serde::Serialize;
use std::path::PathBuf;

/// The arguments of `sailcycler tops`.
#[derive(clap::Args)]
pub struct TopsArgs {
    /// Problem: P0 … P5, or `all`.
    pub problem: String,
    /// The TOPS solar-sail data file (pykep's `_tops_ss.json`).
    #[arg(long, default_value = "papers/tops/data/_tops_ss.json")]
    pub data: PathBuf,
    /// Random starts per problem.
    #[arg(long, default_value_t = 20)]
    pub trials: usize,
    /// Seed of the random starts.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Segments of the leg (pykep's default 10).
    #[arg(long, default_value_t = 10)]
    pub n_seg: usize,
    /// `exact` (the leg's exact Hessian) or `lbfgs` (IPOPT's quasi-Newton, as pygmo uses).
    #[arg(long, default_value = "exact")]
    pub hessian: String,
    /// Free the time of flight to [F·T, T] and minimise it (the data fix it at T).
    #[arg(long, value_name = "F")]
    pub min_time: Option<f64>,
    /// IPOPT iteration limit per start.
    #[arg(long, default_value_t = 500)]
    pub max_iter: u32,
    /// Output directory (one JSON per problem and summary.json).
    #[arg(short, long, default_value = "results/tops")]
    pub out: PathBuf,
}

/// One row of the summary table.
#[derive(Serialize)]
struct Row {
    problem: String,
    info: String,
    trials: usize,
    feasible: usize,
    best: Option<f64>,
    median: Option<f64>,
    median_iterations: Option<f64>,
    median_wall_s: Option<f64>,
    published_direct: Option<f64>,
}

/// The median of `v` (sorted in place), `None` when empty.
fn median(v: &mut [f64]) -> Option<f64> {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    (n > 0).then(|| 0.5 * (v[(n - 1) / 2] + v[n / 2]))
}

/// Solve the chosen problems, write their reports and `summary.json`, print the table.
pub fn run(args: TopsArgs) -> sailcycler::Result<()> {
    let entries = tops::load(&args.data)?;
    let names: Vec<String> = if args.problem == "all" {
        entries.keys().cloned().collect()
    } else if entries.contains_key(&args.problem) {
        vec![args.problem.clone()]
    } else {
        return Err(Error::Unknown {
            kind: "TOPS problem",
            name: args.problem,
            known: format!(
                "all, {}",
                entries.keys().cloned().collect::<Vec<_>>().join(", ")
            ),
        });
    };
    if args.trials == 0 {
        return Err(Error::invalid("--trials", 0, "≥ 1"));
    }
    if !matches!(args.hessian.as_str(), "exact" | "lbfgs") {
        return Err(Error::invalid("--hessian", &args.hessian, "exact or lbfgs"));
    }
    output::ensure_writable_dir(&args.out)?;
    let settings = SolverConfig {
        trials: args.trials,
        seed: args.seed,
        max_iter: args.max_iter,
        hessian: args.hessian.clone(),
        ..SolverConfig::default()
    };
    let mut rows = Vec::new();
    out!("| problem | feasible / trials | best T | median T | median iterations | median wall [s] | published (direct) |");
    out!("|---|---|---|---|---|---|---|");
    for name in names {
        let entry = &entries[&name];
        let problem = tops::problem(&name, entry, args.n_seg, settings.clone(), args.min_time)?;
        let result = transfer::solve(&problem)?;
        let report = TransferReport::new(&name, &problem, &result);
        output::write_json(&args.out.join(format!("{name}.json")), &report)?;
        if let Some(best) = result.best {
            let title = format!("TOPS {name}: {} ({})", entry.info, report.objective);
            sailcycler::transfer::figures::write_transfer_figures(
                &problem,
                &result.trials[best].y,
                &args.out,
                &name,
                &title,
            )?;
        }
        let ok: Vec<_> = report
            .trial_summaries
            .iter()
            .filter(|t| t.feasible)
            .collect();
        let (_, time, _, _) = tops::units(entry);
        let row = Row {
            problem: name.clone(),
            info: entry.info.clone(),
            trials: report.trials,
            feasible: ok.len(),
            best: ok.iter().map(|t| t.objective).min_by(f64::total_cmp),
            median: median(&mut ok.iter().map(|t| t.objective).collect::<Vec<_>>()),
            median_iterations: median(
                &mut ok.iter().map(|t| t.iterations as f64).collect::<Vec<_>>(),
            ),
            median_wall_s: median(&mut ok.iter().map(|t| t.wall_s).collect::<Vec<_>>()),
            published_direct: (entry.solution_direct > 0.0).then(|| entry.solution_direct / time),
        };
        let f = |v: Option<f64>, p: usize| v.map_or("-".to_owned(), |x| format!("{x:.p$}"));
        out!(
            "| {} | {}/{} | {} | {} | {} | {} | {} |",
            row.problem,
            row.feasible,
            row.trials,
            f(row.best, 6),
            f(row.median, 6),
            f(row.median_iterations, 0),
            f(row.median_wall_s, 3),
            f(row.published_direct, 6)
        );
        rows.push(row);
    }
    output::write_json(&args.out.join("summary.json"), &rows)
}
