//! `sailcycler` command-line interface.

use clap::{Parser, Subcommand};
use sailcycler::config::ProblemConfig;
use sailcycler::nlp::solve::{multi_start, StopReason};
use sailcycler::nlp::warm_start::{self, WarmStart};
use sailcycler::report::{output, plots, solution::SolutionReport};
use sailcycler::system::{sail, StarSystem, SYSTEM_NAMES};
use sailcycler::Error;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// `println!` that exits quietly on a closed pipe ([`output::stdout_line`]).
macro_rules! out {
    ($($arg:tt)*) => {
        sailcycler::report::output::stdout_line(format_args!($($arg)*))
    };
}

/// Design solar-sail cycler orbits: the weakest sail (minimum lightness number β) that
/// makes a multi-leg flyby cycler exist.
#[derive(Parser)]
#[command(name = "sailcycler", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Solve one minimum-β cycler problem described by a TOML file.
    ///
    /// Schema: the `sailcycler::config` docs, `docs/` and `examples/*.toml`. Runs a seeded
    /// multi-start (from `--warm-start` / `guess.warm_start` when given), validates
    /// every trial by an independent tight-tolerance re-propagation, and writes
    /// `solution.json` plus trajectory figures (`trajectory_xy.{png,svg}`,
    /// `trajectory_r.{png,svg}`) to the output directory. Exits non-zero when no trial
    /// yields a validated feasible solution.
    Solve {
        /// The problem file (TOML).
        problem: PathBuf,
        /// Output directory [default: results/<problem file stem>].
        #[arg(short, long)]
        out: Option<PathBuf>,
        /// Number of multi-start trials (overrides `guess.trials`).
        #[arg(long)]
        trials: Option<usize>,
        /// Seed of the multi-start (overrides `guess.seed`; trial i draws from a generator seeded
        /// by the seed and i, the rule of the studies, docs/seeds.md).
        #[arg(long)]
        seed: Option<u64>,
        /// IPOPT print level 0–12 (overrides `solver.print_level`; output goes to stdout).
        #[arg(long)]
        print_level: Option<i32>,
        /// Starting point: `default` (seeded default guesses), `ballistic` (a ballistic
        /// Aldrin-type chain of Lambert arcs, any alternating A, B, …, A chain), `mit` (the multi-impulse optimum of
        /// the same chain, impulses turned into steering) or the path of an earlier
        /// `solution.json` / study cell file. With a warm start, trial 0 starts from it and
        /// the other trials from seeded perturbations of it.
        /// [default: `guess.warm_start` of the problem file, itself `default`]
        #[arg(long, value_name = "default|ballistic|mit|FILE")]
        warm_start: Option<WarmStart>,
        /// Print nothing but errors.
        #[arg(short, long)]
        quiet: bool,
    },
    /// Run (or resume) a cycler study (self-cycler grid, extension, v∞ continuation).
    ///
    /// A self-cycler grid, stop-over extension or v∞ continuation described by a study
    /// TOML file (see `docs/studies.md` and `papers/sail-cyclers/configs/`).
    /// Each finished cell is written atomically to OUT/cells/<key>.json; re-running the
    /// same command after an interruption (Ctrl-C, kill -9) skips finished cells. Writes
    /// OUT/grid.csv, OUT/summary.json and figures under OUT/figures/.
    Study {
        /// The study file (TOML).
        config: PathBuf,
        /// Output directory [default: results/<study file stem>].
        #[arg(short, long)]
        out: Option<PathBuf>,
        /// Run only slice I of N of the cells (1-based, round robin in dependency order),
        /// e.g. `--shard $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT`. Cells that warm-start
        /// from other cells (S1 neighbours, S2, S3) wait for them to appear in OUT, so the
        /// shards of such a study share one OUT directory; shards of a study with independent
        /// cells may write separate directories, joined with `sailcycler merge`.
        #[arg(long, default_value = "1/1")]
        shard: sailcycler::study::Shard,
        /// No progress bar.
        #[arg(short, long)]
        quiet: bool,
        /// Skip the figures.
        #[arg(long)]
        no_figures: bool,
        /// Run the trials of a cell as threads of this process instead of child processes
        /// (Ipopt's MUMPS is not thread-safe, so threads overlap only in the propagation).
        #[arg(long)]
        in_process: bool,
        /// Start afresh: delete OUT/cells and OUT/sweeps.json first (a study refuses to
        /// resume into a folder whose cells were computed for a different problem).
        #[arg(long)]
        fresh: bool,
    },
    /// Merge the result directories of the shards of one study.
    ///
    /// Copies every finished cell into OUT and writes the grid, summary and figures.
    Merge {
        /// The study file (TOML) the shards ran.
        config: PathBuf,
        /// Output directory.
        #[arg(short, long)]
        out: PathBuf,
        /// Shard result directories.
        #[arg(required = true)]
        shards: Vec<PathBuf>,
        /// Skip the figures.
        #[arg(long)]
        no_figures: bool,
        /// Merge even if some cells are in no shard (they are named); without it that is an
        /// error and nothing is written.
        #[arg(long)]
        partial: bool,
    },
    /// Run one multi-start trial given as JSON on stdin (used internally by `study`).
    #[command(hide = true)]
    Trial,
    /// Print the built-in star systems, planets and known sails.
    ///
    /// Periods, synodic periods, and the sail catalogue with each sail's β.
    Info {
        /// Only this system (simple, solar, altaira).
        #[arg(long)]
        system: Option<String>,
    },
    /// Solve the multi-impulse comparator (MIT, docs/studies.md) of a problem TOML.
    ///
    /// Same schema as `solve` (`n_seg` = impulses per leg). Solves it by sequential convex
    /// programming (clarabel), cross-checks it with IPOPT on a smoothed ℓ1 objective, and
    /// writes `solution.json` and `trajectory_xy.{png,svg}` (impulses marked) to the output
    /// directory.
    Mit {
        /// The problem file (TOML).
        problem: PathBuf,
        /// Output directory [default: results/mit/<problem file stem>].
        #[arg(short, long)]
        out: Option<PathBuf>,
        /// Warm start: `ballistic` (simple Earth–Mars chains, from the S5 reference) or `lambert`.
        #[arg(long, default_value = "ballistic")]
        warm_start: String,
        /// Initial slack penalty μ of the SCP.
        #[arg(long)]
        penalty: Option<f64>,
        /// Maximum SCP iterations.
        #[arg(long)]
        max_iter: Option<usize>,
        /// Skip the IPOPT smoothed-ℓ1 cross-check.
        #[arg(long)]
        no_cross_check: bool,
        /// Print nothing but errors and the total Δv.
        #[arg(short, long)]
        quiet: bool,
    },
    /// Ballistic Aldrin-type cyclers: the simple-model Earth–Mars reference (docs/studies.md), or a
    /// Lambert-arc search of a problem's chain.
    ///
    /// Without PROBLEM: the 7-synodic-period Earth–Mars cycler of the simple model; writes
    /// `ballistic.json` and `trajectory_xy.{png,svg}`.
    ///
    /// With PROBLEM (a `solve` problem TOML whose sequence alternates A, B, A, …, A, any
    /// system): chains of prograde Lambert arcs (0–2 revolutions, both branches), pair p
    /// starting at t0 + p·S (S the A–B synodic period; T_max must allow n·S), gridded over
    /// t0 in the problem's window and the A→B duration, refined on t0 and every leg duration
    /// towards a ballistic chain (no velocity jump at B, |v∞⁻| = |v∞⁺| at A), and ranked by
    /// the deficit D = Σ jumps at B + Σ turns beyond δ_max(r_p,min) at A as Δv + Σ v∞
    /// mismatches at A + Σ v∞ outside the problem's bounds. Writes `seeds.json` (every
    /// candidate: rev choice, t0, leg durations, v∞ at each node, deficit components in m/s
    /// and the MIT decision vector with zero impulses) and prints a table.
    Ballistic {
        /// A problem file (TOML) to search; omit for the simple-model reference.
        problem: Option<PathBuf>,
        /// Output directory [default: results/ballistic, or results/ballistic/<problem file stem>].
        #[arg(short, long)]
        out: Option<PathBuf>,
        /// Number of candidates of the search [default: 5] (only with PROBLEM).
        #[arg(long)]
        top: Option<usize>,
    },
}

fn info(system: Option<String>) -> sailcycler::Result<()> {
    let names: Vec<String> = match system {
        Some(s) => vec![s],
        None => SYSTEM_NAMES.iter().map(|s| s.to_string()).collect(),
    };
    for name in names {
        let sys = StarSystem::by_name(&name)?;
        let u = sys.units();
        out!(
            "system `{}`: mu* = {:.6e} km^3/s^2, C = {:.4e} N/m^2, TU = {:.4} d, VU = {:.4} km/s",
            sys.name,
            sys.mu_km3_s2,
            sys.pressure_n_m2,
            u.time_days(),
            u.velocity_km_s()
        );
        for p in &sys.planets {
            out!(
                "  {:<6} a = {:.6} AU  e = {:.6}  period = {:.3} d  mu = {:.5e} km^3/s^2  R = {} km",
                p.name,
                p.elements.a,
                p.elements.e,
                u.nd_to_days(p.period()),
                p.mu_km3_s2,
                p.radius_km
            );
        }
        for (i, a) in sys.planets.iter().enumerate() {
            for b in &sys.planets[i + 1..] {
                let syn = sys.synodic_period(a.name, b.name)?;
                out!(
                    "  synodic period {}-{}: {:.3} d",
                    a.name,
                    b.name,
                    u.nd_to_days(syn)
                );
            }
        }
        for s in sail::KNOWN_SAILS.iter().filter(|s| s.system == sys.name) {
            let beta = s.beta();
            out!(
                "  sail {:<12} A = {} m^2, m = {} kg: beta = {:.5e}, a_c = {:.4} mm/s^2",
                s.name,
                s.area_m2,
                s.mass_kg,
                beta,
                sail::characteristic_acceleration_mm_s2(&sys, beta)
            );
        }
    }
    Ok(())
}

fn read_problem(path: &Path) -> sailcycler::Result<ProblemConfig> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.into(),
        source,
    })?;
    ProblemConfig::from_toml(&text)
}

fn solve(
    problem: PathBuf,
    out: Option<PathBuf>,
    trials: Option<usize>,
    seed: Option<u64>,
    print_level: Option<i32>,
    warm_start: Option<WarmStart>,
    quiet: bool,
) -> sailcycler::Result<()> {
    let mut cfg = read_problem(&problem)?;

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
    let warm_start = match warm_start {
        Some(w) => w,
        None => cfg.guess.warm_start.parse()?,
    };
    // the configuration recorded in solution.json names the warm start actually used
    cfg.guess.warm_start = warm_start.to_string();
    let stem = problem
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "problem".into());
    let out = out.unwrap_or_else(|| PathBuf::from("results").join(&stem));
    output::ensure_writable_dir(&out)?;
    if !quiet {
        eprintln!(
            "solving {} ({} legs × {} segments, {} trials on {} threads)…",
            problem.display(),
            chain.n_legs(),
            chain.shape.n_seg,
            cfg.guess.trials,
            rayon::current_num_threads()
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
            eprintln!(
                "  trial {:>2}: {:<14} beta = {:.6}  {:>2} rounds  {:>5} iterations  {:>6.1} s  {}",
                t.trial,
                t.stop.name(),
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
            _ => "raise solver.proximal_rounds",
        };
        eprintln!(
            "note: the best trial stopped on its {} before the minimum-β stop test held: β = {:.6} \
             is a validated cycler, not a proven minimum ({hint})",
            ms.trials[best].stop.name().replace('_', " "),
            ms.trials[best].beta
        );
    }
    output::write_json(&out.join("solution.json"), &report)?;
    let title = format!(
        "{}: {}  (β = {:.5})",
        chain.system.name,
        report.sequence.join("–"),
        report.beta
    );
    plots::write_solution_figures(&chain, &ms.trials[best].x, &out, "trajectory", &title)?;
    if !quiet {
        eprintln!(
            "best: trial {best}, beta = {:.6} (A/m = {:.2} m^2/kg, a_c = {:.4} mm/s^2); wrote {}",
            report.beta,
            report.area_to_mass_m2_kg,
            report.characteristic_acceleration_mm_s2,
            out.join("solution.json").display()
        );
    }
    out!("{:.8}", report.beta);
    Ok(())
}

fn read_study(path: &Path) -> sailcycler::Result<sailcycler::study::StudyConfig> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.into(),
        source,
    })?;
    sailcycler::study::StudyConfig::from_toml(&text)
}

fn study(
    config: PathBuf,
    out: Option<PathBuf>,
    shard: sailcycler::study::Shard,
    quiet: bool,
    no_figures: bool,
    in_process: bool,
    fresh: bool,
) -> sailcycler::Result<()> {
    if !in_process {
        let exe = std::env::current_exe().map_err(|source| Error::Io {
            path: "current executable".into(),
            source,
        })?;
        sailcycler::nlp::multistart::use_processes(exe);
    }
    use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
    use std::io::IsTerminal;
    let cfg = read_study(&config)?;
    let stem = config
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "study".into());
    let out = out.unwrap_or_else(|| PathBuf::from("results").join(&stem));
    output::ensure_writable_dir(&out)?;
    if fresh {
        for path in [out.join("cells"), out.join("sweeps.json")] {
            let removed = if path.is_dir() {
                std::fs::remove_dir_all(&path)
            } else {
                std::fs::remove_file(&path)
            };
            match removed {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                    return Err(Error::Io { path, source: e })
                }
                _ => {}
            }
        }
    }
    let bar = ProgressBar::new(0);
    if quiet || !std::io::stderr().is_terminal() {
        bar.set_draw_target(ProgressDrawTarget::hidden());
    }
    bar.set_style(
        ProgressStyle::with_template(
            "{elapsed_precise} [{bar:30}] {pos}/{len} cells, ETA {eta}  {msg}",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    let started = std::time::Instant::now();
    let results = sailcycler::study::run_study(&cfg, &out, shard, |done, total, r| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
        let beta = r
            .beta
            .map_or("infeasible".to_string(), |b| format!("beta = {b:.5}"));
        bar.set_message(format!("{}: {beta}", r.key));
        if !quiet && !std::io::stderr().is_terminal() {
            eprintln!("[{done}/{total}] {} {beta} ({:.0} s)", r.key, r.wall_time_s);
        }
    })?;
    bar.finish_and_clear();
    if cfg.study.sweeps > 0 && shard.count == 1 {
        let records =
            sailcycler::study::sweep::run_sweeps(&cfg, &out, |s, n, total, r, better| {
                if !quiet && better {
                    eprintln!(
                        "sweep {s} [{n}/{total}] {}: beta = {:.6} ({})",
                        r.key,
                        r.beta.unwrap_or(f64::NAN),
                        r.source
                    );
                }
            })?;
        if !quiet {
            for r in &records {
                eprintln!(
                    "sweep {} ({}): {} of {} cells improved, largest gain {:.2} %, {:.0} s",
                    r.sweep,
                    r.direction,
                    r.improved,
                    r.cells,
                    100.0 * r.max_relative_gain,
                    r.wall_time_s
                );
            }
        }
    } else if cfg.study.sweeps > 0 && !quiet {
        eprintln!(
            "note: study.sweeps run after the forward pass of an unsharded run (--shard 1/1) on the complete results folder"
        );
    }
    let summary = sailcycler::study::outputs::write_outputs(&cfg, &out, !no_figures)?;
    if !quiet {
        eprintln!(
            "{}: {} cells of shard {}/{} done in {:.0} s ({} feasible in the study, {} finished of {}); results in {}",
            cfg.study.name,
            results.len(),
            shard.index,
            shard.count,
            started.elapsed().as_secs_f64(),
            summary.feasible,
            summary.finished,
            summary.cells,
            out.display()
        );
    }
    Ok(())
}

fn merge(
    config: PathBuf,
    out: PathBuf,
    shards: Vec<PathBuf>,
    no_figures: bool,
    partial: bool,
) -> sailcycler::Result<()> {
    let cfg = read_study(&config)?;
    let dirs: Vec<&Path> = shards.iter().map(|p| p.as_path()).collect();
    let (s, skipped) = sailcycler::study::outputs::merge(&cfg, &dirs, &out, !no_figures, partial)?;
    for f in &skipped {
        eprintln!("skipped {f}");
    }
    eprintln!(
        "merged {} of {} cells into {}",
        s.finished,
        s.cells,
        out.display()
    );
    Ok(())
}

fn trial() -> sailcycler::Result<()> {
    use std::io::Read;
    // a trial child ends with its parent (a killed study): the watchdog sees the process
    // re-parented and exits instead of solving on for nobody
    let parent = std::os::unix::process::parent_id();
    std::thread::spawn(move || loop {
        std::thread::sleep(std::time::Duration::from_millis(500));
        if std::os::unix::process::parent_id() != parent {
            std::process::exit(3);
        }
    });
    let mut text = String::new();
    std::io::stdin()
        .read_to_string(&mut text)
        .map_err(|source| Error::Io {
            path: "stdin".into(),
            source,
        })?;
    let req: sailcycler::nlp::multistart::TrialRequest = serde_json::from_str(&text)
        .map_err(|e| Error::invalid("trial request", e, "a TrialRequest JSON"))?;
    let reply = sailcycler::nlp::multistart::run_trial_request(&req)?;
    out!(
        "{}",
        serde_json::to_string(&reply).map_err(|e| Error::invalid(
            "trial reply",
            e,
            "serialisable"
        ))?
    );
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Info { system } => info(system),
        Command::Study {
            config,
            out,
            shard,
            quiet,
            no_figures,
            in_process,
            fresh,
        } => study(config, out, shard, quiet, no_figures, in_process, fresh),
        Command::Trial => trial(),
        Command::Merge {
            config,
            out,
            shards,
            no_figures,
            partial,
        } => merge(config, out, shards, no_figures, partial),
        Command::Solve {
            problem,
            out,
            trials,
            seed,
            print_level,
            warm_start,
            quiet,
        } => solve(problem, out, trials, seed, print_level, warm_start, quiet),
        Command::Mit {
            problem,
            out,
            warm_start,
            penalty,
            max_iter,
            no_cross_check,
            quiet,
        } => sailcycler::mit::cli::main_mit(
            &problem,
            out,
            warm_start,
            penalty,
            max_iter,
            !no_cross_check,
            quiet,
        ),
        Command::Ballistic { problem, out, top } => {
            sailcycler::mit::cli::main_ballistic(problem, out, top)
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
