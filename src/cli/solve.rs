//! `sailcycler solve PROBLEM.toml`: the seeded multi-start of one minimum-β problem.

use sailcycler::config::WarmStart;
use sailcycler::nlp::solve::StopReason;
use sailcycler::report::{output, plots};
use sailcycler::{Executor, Problem, Solution, SolveOptions};
use std::path::{Path, PathBuf};

/// The arguments of `sailcycler solve`.
#[derive(clap::Args)]
pub struct SolveArgs {
    /// The problem file (TOML).
    pub problem: PathBuf,
    /// Output directory [default: results/<problem file stem>].
    #[arg(short, long)]
    pub out: Option<PathBuf>,
    /// Number of multi-start trials (overrides `guess.trials`).
    #[arg(long)]
    pub trials: Option<usize>,
    /// Seed of the multi-start (overrides `guess.seed`; trial i draws from a generator seeded
    /// by the seed and i, the rule of the studies, docs/seeds.md).
    #[arg(long)]
    pub seed: Option<u64>,
    /// IPOPT print level 0–12 (overrides `solver.print_level`; output goes to stdout).
    #[arg(long)]
    pub print_level: Option<i32>,
    /// Starting point: `default` (seeded default guesses), `ballistic` (a ballistic
    /// Aldrin-type chain of Lambert arcs, any alternating A, B, …, A chain), `mit` (the multi-impulse optimum of
    /// the same chain, impulses turned into steering) or the path of an earlier
    /// `solution.json` / study cell file. With a warm start, trial 0 starts from it and
    /// the other trials from seeded perturbations of it.
    /// [default: `guess.warm_start` of the problem file, itself `default`]
    #[arg(long, value_name = "default|ballistic|mit|FILE")]
    pub warm_start: Option<WarmStart>,
    /// Print nothing but errors.
    #[arg(short, long)]
    pub quiet: bool,
    /// Run the trials as threads of this process instead of child processes. Ipopt
    /// 3.11 and its MUMPS are not re-entrant: in one process the trials' solves are
    /// serialised, and a trial's outcome can still depend on which trials run beside it
    /// (measured on examples/earth_mars_stopover.toml); child processes, the default,
    /// make every trial reproducible on its own.
    #[arg(long)]
    pub in_process: bool,
}

/// Solve `problem` (the CLI's overrides applied), write `solution.json` and the figures to
/// `out` (default `results/<stem>`) and print β.
pub fn solve(args: SolveArgs) -> sailcycler::Result<()> {
    let SolveArgs {
        problem,
        out,
        trials,
        seed,
        print_level,
        warm_start,
        quiet,
        in_process,
    } = args;
    let mut cfg = super::read_problem(&problem)?;
    if let Some(p) = print_level {
        cfg.solver.print_level = p;
    }
    let executor = if in_process {
        Executor::Threads
    } else {
        super::child_process_executor()?
    };
    let prob = Problem::from_config(cfg)?;
    let out =
        out.unwrap_or_else(|| output::default_out_dir(Path::new("results"), &problem, "problem"));
    output::ensure_writable_dir(&out)?;
    let opts = SolveOptions {
        trials,
        seed,
        warm_start,
        executor,
        ..SolveOptions::default()
    };
    if !quiet {
        print_plan(&problem, &prob, &opts, in_process);
    }
    let solution = prob.solve(&opts)?;
    if !quiet {
        print_trials(&solution);
        print_stop_note(&solution);
    }
    let report = &solution.report;
    output::write_json(&out.join("solution.json"), report)?;
    let strength = match &report.sails {
        None => format!("β = {:.5}", report.beta),
        Some(s) => format!(
            "β_out = {:.5}, β_in = {:.5}",
            s.sails[0].beta, s.sails[1].beta
        ),
    };
    let chain = prob.chain();
    let title = format!(
        "{}: {}  ({strength})",
        chain.system.name,
        report.sequence.join("–"),
    );
    plots::write_solution_figures(chain, solution.x(), &out, "trajectory", &title)?;
    if !quiet {
        print_best(&solution, &out);
    }
    // stdout: β; with separate sails the objective, β_out and β_in
    match &report.sails {
        None => out!("{:.8}", report.beta),
        Some(s) => out!(
            "{:.8} {:.8} {:.8}",
            s.objective_value,
            s.sails[0].beta,
            s.sails[1].beta
        ),
    }
    Ok(())
}

/// The first lines on stderr: the problem's size, the trials and where they run, the warm
/// start.
fn print_plan(path: &Path, prob: &Problem, opts: &SolveOptions, in_process: bool) {
    let chain = prob.chain();
    eprintln!(
        "solving {} ({} legs × {} segments, {} trials, {} at a time{})…",
        path.display(),
        chain.n_legs(),
        chain.shape.n_seg,
        opts.trials.unwrap_or(prob.config().guess.trials),
        rayon::current_num_threads(),
        if in_process {
            " in this process"
        } else {
            " in child processes"
        }
    );
    let w = opts
        .warm_start
        .as_ref()
        .unwrap_or(&prob.config().guess.warm_start);
    if *w != WarmStart::Default {
        eprintln!("  warm start: {w}");
    }
}

/// One line per trial on stderr: its stop, β (or the objective and both sails' β), rounds,
/// iterations, wall time and the independent validation's largest violation.
fn print_trials(solution: &Solution) {
    for t in &solution.multi_start.trials {
        let v = t
            .validation
            .as_ref()
            .map_or("validation failed".to_string(), |v| {
                format!("max violation {:.1e}", v.max_violation)
            });
        let sails = t.class_betas.map_or(String::new(), |[o, i]| {
            format!(" (beta_out = {o:.6}, beta_in = {i:.6})")
        });
        eprintln!(
            "  trial {:>2}: {:<14} {} = {:.6}{sails}  {:>2} rounds  {:>5} iterations  {:>6.1} s  {}",
            t.trial,
            t.stop.name(),
            if sails.is_empty() { "beta" } else { "objective" },
            t.beta,
            t.rounds,
            t.iterations,
            t.wall_time_s,
            v
        );
    }
}

/// A note on stderr when the best trial did not pass the minimum-β stop test: what it is
/// (a validated cycler, not a proven minimum) and what may help.
fn print_stop_note(solution: &Solution) {
    let best = &solution.multi_start.trials[solution.best];
    if best.converged {
        return;
    }
    let hint = match best.stop {
        StopReason::SolverFailure => {
            "IPOPT failed repeatedly at the largest proximal weight; more trials or another \
             warm start may converge"
        }
        StopReason::Screened => "it was screened out; raise guess.screen.keep",
        StopReason::SettledHigher => {
            "its rounds settled in a higher-β minimum and this lower point was kept; more \
             trials or another warm start may find the minimum here"
        }
        StopReason::RoundCap | StopReason::Converged => "raise solver.proximal_rounds",
    };
    eprintln!(
        "note: the best trial did not pass the minimum-β stop test (stop: {}): {} = {:.6} \
         is a validated cycler, not a proven minimum ({hint})",
        best.stop.name(),
        if solution.report.sails.is_some() {
            "the objective"
        } else {
            "β"
        },
        best.beta
    );
}

/// The best trial on stderr: β with the sail's area-to-mass ratio and characteristic
/// acceleration (with separate sails the objective and each sail), and the file written.
fn print_best(solution: &Solution, out: &Path) {
    let (report, best) = (&solution.report, solution.best);
    let written = out.join("solution.json");
    match &report.sails {
        None => eprintln!(
            "best: trial {best}, beta = {:.6} (A/m = {:.2} m^2/kg, a_c = {:.4} mm/s^2); wrote {}",
            report.beta,
            report.area_to_mass_m2_kg,
            report.characteristic_acceleration_mm_s2,
            written.display()
        ),
        Some(s) => {
            eprintln!(
                "best: trial {best}, objective ({}) = {:.6}; wrote {}",
                s.objective,
                s.objective_value,
                written.display()
            );
            for sail in &s.sails {
                eprintln!(
                    "  {} sail (legs {:?}): beta = {:.6} (A/m = {:.2} m^2/kg, a_c = {:.4} mm/s^2)",
                    sail.class.name(),
                    sail.legs,
                    sail.beta,
                    sail.area_to_mass_m2_kg,
                    sail.characteristic_acceleration_mm_s2
                );
            }
        }
    }
}
