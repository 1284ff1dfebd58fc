//! `sailcycler` command-line interface.

use clap::{Parser, Subcommand};
use sailcycler::mit::warm_start::MitWarmStart;
use std::path::PathBuf;
use std::process::ExitCode;

/// `println!` that exits quietly on a closed pipe
/// ([`stdout_line`](sailcycler::report::output::stdout_line)).
macro_rules! out {
    ($($arg:tt)*) => {
        sailcycler::report::output::stdout_line(format_args!($($arg)*))
    };
}

mod cli;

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
    Solve(cli::solve::SolveArgs),
    /// Run (or resume) a cycler study (self-cycler grid, extension, v∞ continuation,
    /// departure sweep).
    ///
    /// A self-cycler grid, stop-over extension, v∞ continuation or departure sweep
    /// described by a study TOML file (see `docs/studies.md`, `papers/sail-cyclers/configs/`
    /// and `papers/real-dates/configs/`). `kind = "t0_sweep"` scans the departure date of
    /// the `[problem]` chain (sequence and t_max required) on a system with a calendar:
    /// `departure_from = "2000-01-01"`, `departure_to = "2007-12-31"` (TDB) cut into slices
    /// of `slice_days` whole days, one cell per slice (key t0_YYYYMMDD, t0_window = the
    /// slice), each warm-started from the earlier slice's solution moved by the slice
    /// offset; it writes the departure found per slice to grid.csv and
    /// figures/beta_vs_departure.{png,svg}.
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
    /// Compare two studies' results folders cell by cell.
    ///
    /// Matches the cells of A (the reference) and B by their axis values (the two studies
    /// must be of the same kind; the grids may differ, e.g. a sub-grid rerun against the full
    /// grid: the shared cells are listed under A's keys), prints a Markdown table of each
    /// cell's reported β (or, with separate sails, objective and each sail's β), whether it
    /// converged, and the relative change B/A − 1, with a summary line. With --out also
    /// writes compare.csv, compare.md and compare.{png,svg}: a heatmap of the change over a
    /// two-dimensional grid, both sides' values against the varying axis over a line of
    /// cells. E.g. open vs closed chains, one sail vs separate sails, a rerun vs the run it
    /// replaces.
    Compare {
        /// The reference results folder (with its study.toml and cells/).
        a: PathBuf,
        /// The results folder compared with it.
        b: PathBuf,
        /// Labels of A and B, comma-separated [default: the folders' names].
        #[arg(long, value_name = "A,B")]
        labels: Option<String>,
        /// Write compare.csv, compare.md and the figure to this directory.
        #[arg(short, long)]
        out: Option<PathBuf>,
        /// Skip the figure.
        #[arg(long)]
        no_figures: bool,
    },
    /// Re-solve a results folder's stored optima from themselves and report any that fall.
    ///
    /// Reads DIR/study.toml and DIR/cells/. For every finished cell (or a seeded sample):
    /// re-validates the stored point by the independent tight-tolerance re-propagation,
    /// runs one minimum-β trial from it with the study's own settings, and compares the
    /// objective reached with the stored one. A cell falls when the re-solve is lower by more
    /// than --tolerance. Writes audit.json and audit.md (to --out, default DIR); exits
    /// non-zero when any audited cell falls or fails the re-propagation.
    Audit {
        /// The results folder (with its study.toml and cells/).
        dir: PathBuf,
        /// Audit only K cells, drawn with --seed.
        #[arg(long, value_name = "K")]
        sample: Option<usize>,
        /// Seed of the sample.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Absolute drop of the objective above which a cell falls.
        #[arg(long, default_value_t = 1e-6)]
        tolerance: f64,
        /// Cells re-solved at once (each in a child process).
        #[arg(short, long, default_value_t = 1)]
        jobs: usize,
        /// Where to write audit.json and audit.md [default: DIR].
        #[arg(short, long)]
        out: Option<PathBuf>,
        /// Replace each cell that falls by its re-solved point (rewriting its cell file) and
        /// audit it again, up to 6 times; then rewrite grid.csv and summary.json.
        #[arg(long)]
        update: bool,
        /// Continuation grids: visit the cells in dependency order and give a cell the point
        /// of a tighter neighbour (lower v∞ caps) when that is lower than its own, before
        /// auditing it with updates; one pass leaves the grid audited and monotone (each cell
        /// no higher than its tighter neighbours). Implies --update; not with --sample.
        #[arg(long)]
        carry: bool,
        /// Only the summary line.
        #[arg(short, long)]
        quiet: bool,
    },
    /// Write a study's Slurm job array and merge job, and submit them.
    ///
    /// Writes OUT/slurm/array.sbatch (array tasks 1 … N, task I running `sailcycler study
    /// CONFIG --out OUT --shard I/N --quiet --no-figures` into the one shared folder OUT) and
    /// OUT/slurm/merge.sbatch (after the array succeeded, `--dependency=afterok`: checks that
    /// every cell is done and runs the unsharded study on the complete folder — sweeps,
    /// grid.csv, summary.json, figures), submits both with `sbatch --parsable` and records
    /// their ids in OUT/slurm/jobs.json. Running the same command again after a failed or
    /// cancelled slice submits only the slices that still have missing cells, and the merge;
    /// with every cell done, only the merge. Refused while a job of the previous submission
    /// is still queued or running. See docs/cluster.md.
    Slurm(cli::slurm::SlurmArgs),
    /// Cells done and missing per slice of a results folder, and its Slurm jobs.
    ///
    /// Reads DIR/slurm/study.toml (or DIR/study.toml), DIR/cells/ and DIR/slurm/jobs.json;
    /// prints per slice the cells done and missing, the recorded jobs and, where `sacct` or
    /// `scontrol` answers, their states. Exit code 0 when every cell is done, 3 when some are
    /// missing, 1 on an error.
    Status(cli::status::StatusArgs),
    /// Run one multi-start trial given as JSON on stdin (used internally by `study`).
    #[command(hide = true)]
    Trial,
    /// Print the built-in star systems, planets and known sails.
    ///
    /// Periods, synodic periods, and the sail catalogue with each sail's β.
    Info {
        /// Only this system.
        #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(sailcycler::system::SYSTEM_NAMES))]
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
        /// Warm start: `ballistic` (simple Earth–Mars chains, from the S5 reference), `lambert`
        /// (the generic Lambert chain) or `search` (the best ballistic chain-search candidate).
        #[arg(long, value_enum, default_value_t = MitWarmStart::Ballistic)]
        warm_start: MitWarmStart,
        /// Initial slack penalty μ of the SCP.
        #[arg(long)]
        penalty: Option<f64>,
        /// Maximum SCP iterations.
        #[arg(long)]
        max_iter: Option<usize>,
        /// Iterations without the constraint violation halving after which the SCP raises
        /// its penalty μ tenfold (0: only when the model is stationary at an infeasible point).
        #[arg(long)]
        penalty_window: Option<usize>,
        /// Do not retry a step whose merit ratio is poor with its second-order correction.
        #[arg(long)]
        no_second_order_correction: bool,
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
    /// Solve one sail transfer (minimum time or minimum β) described by a TOML file.
    ///
    /// One ZOH_α sail leg from a start to a target (Cartesian state, Keplerian elements with
    /// a fixed or free phase, or a planet at an epoch; docs/transfer.md); a seeded
    /// multi-start with IPOPT, every final point validated by an independent tight
    /// re-propagation. Writes `solution.json`; exits non-zero (naming every trial's IPOPT
    /// status) when no trial is feasible.
    Transfer(cli::transfer::TransferArgs),
    /// Solve pykep's TOPS solar-sail problems P0–P5 (papers/tops/README.md).
    ///
    /// Formulated as pykep 3.0.1's `trajopt.gym.tops_ss` defines them (10 uniform ZOH
    /// segments, cut 0.5, fixed time of flight, the six mismatch equalities); writes one
    /// report per problem and summary.json, and prints a Markdown table.
    Tops(cli::tops::TopsArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Info { system } => cli::info::info(system),
        Command::Study {
            config,
            out,
            shard,
            quiet,
            no_figures,
            in_process,
            fresh,
        } => cli::study::study(config, out, shard, quiet, no_figures, in_process, fresh),
        Command::Trial => cli::trial::trial(),
        Command::Audit {
            dir,
            sample,
            seed,
            tolerance,
            jobs,
            out,
            update,
            carry,
            quiet,
        } => cli::audit::run(
            dir,
            out,
            sailcycler::study::audit::AuditOptions {
                sample,
                seed,
                tolerance,
                jobs,
                update,
                carry,
            },
            quiet,
        ),
        Command::Compare {
            a,
            b,
            labels,
            out,
            no_figures,
        } => cli::compare::run(a, b, labels, out, no_figures),
        Command::Merge {
            config,
            out,
            shards,
            no_figures,
            partial,
        } => cli::study::merge(config, out, shards, no_figures, partial),
        Command::Solve(args) => cli::solve::solve(args),
        Command::Slurm(args) => cli::slurm::run(args),
        Command::Status(args) => match cli::status::run(args) {
            Ok(true) => Ok(()),
            Ok(false) => return ExitCode::from(sailcycler::study::slurm::EXIT_INCOMPLETE),
            Err(e) => Err(e),
        },
        Command::Mit {
            problem,
            out,
            warm_start,
            penalty,
            max_iter,
            penalty_window,
            no_second_order_correction,
            no_cross_check,
            quiet,
        } => cli::mit::settings(
            penalty,
            max_iter,
            penalty_window,
            !no_second_order_correction,
        )
        .and_then(|settings| {
            cli::mit::run(&problem, out, warm_start, &settings, !no_cross_check, quiet)
        }),
        Command::Ballistic { problem, out, top } => cli::ballistic::run(problem, out, top),
        Command::Transfer(args) => cli::transfer::run(args),
        Command::Tops(args) => cli::tops::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
