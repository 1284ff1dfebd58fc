//! `sailcycler solve PROBLEM.toml`: the seeded multi-start of one minimum-β problem.

use sailcycler::nlp::solve::{multi_start, StopReason};
use sailcycler::nlp::warm_start::{self, WarmStart};
use sailcycler::report::{output, plots, solution::SolutionReport};
use sailcycler::Error;
use std::path::{Path, PathBuf};

/// The arguments of `sailcycler solve` (documented on the command in `main.rs`).
pub struct SolveArgs {
    pub problem: PathBuf,
    pub out: Option<PathBuf>,
    pub trials: Option<usize>,
    pub seed: Option<u64>,
    pub print_level: Option<i32>,
    pub warm_start: Option<WarmStart>,
    pub quiet: bool,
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
    if !in_process {
        let exe = std::env::current_exe().map_err(|source| Error::Io {
            path: "current executable".into(),
            source,
        })?;
        sailcycler::nlp::multistart::use_processes(exe);
    }

    if let Some(t) = trials {
        cfg.guess.trials = t;
    }
    if let Some(s) = seed {
        cfg.guess.seed = s;
    }
    if let Some(p) = print_level {
        cfg.solver.print_level = p;
    }
    let chain = cfg.to_chain()?;
    // the configuration recorded in solution.json names the warm start actually used
    if let Some(w) = warm_start {
        cfg.guess.warm_start = w;
    }
    let warm_start = cfg.guess.warm_start.clone();
    let out =
        out.unwrap_or_else(|| output::default_out_dir(Path::new("results"), &problem, "problem"));
    output::ensure_writable_dir(&out)?;
    if !quiet {
        eprintln!(
            "solving {} ({} legs × {} segments, {} trials, {} at a time{})…",
            problem.display(),
            chain.n_legs(),
            chain.shape.n_seg,
            cfg.guess.trials,
            rayon::current_num_threads(),
            if in_process {
                " in this process"
            } else {
                " in child processes"
            }
        );
    }
    let warm = warm_start::start(&chain, &warm_start)?;
    if !quiet && warm.is_some() {
        eprintln!("  warm start: {warm_start}");
    }
    let ms = multi_start(&chain, &cfg, warm.as_deref())?;
    if !quiet {
        for t in &ms.trials {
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
    let Some(best) = ms.best else {
        let statuses: Vec<String> = ms.trials.iter().map(|t| t.status.clone()).collect();
        return Err(Error::NoFeasibleTrial {
            statuses: statuses.join(", "),
        });
    };
    let report = SolutionReport::new(&chain, &cfg, &ms, best);
    if !quiet && !ms.trials[best].converged {
        let hint = match ms.trials[best].stop {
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
            ms.trials[best].stop.name(),
            if report.sails.is_some() {
                "the objective"
            } else {
                "β"
            },
            ms.trials[best].beta
        );
    }
    output::write_json(&out.join("solution.json"), &report)?;
    let strength = match &report.sails {
        None => format!("β = {:.5}", report.beta),
        Some(s) => format!(
            "β_out = {:.5}, β_in = {:.5}",
            s.sails[0].beta, s.sails[1].beta
        ),
    };
    let title = format!(
        "{}: {}  ({strength})",
        chain.system.name,
        report.sequence.join("–"),
    );
    plots::write_solution_figures(&chain, &ms.trials[best].x, &out, "trajectory", &title)?;
    if !quiet {
        match &report.sails {
            None => eprintln!(
                "best: trial {best}, beta = {:.6} (A/m = {:.2} m^2/kg, a_c = {:.4} mm/s^2); wrote {}",
                report.beta,
                report.area_to_mass_m2_kg,
                report.characteristic_acceleration_mm_s2,
                out.join("solution.json").display()
            ),
            Some(s) => {
                eprintln!(
                    "best: trial {best}, objective ({}) = {:.6}; wrote {}",
                    s.objective,
                    s.objective_value,
                    out.join("solution.json").display()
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
