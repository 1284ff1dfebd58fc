//! The multi-start engine of `solve` and of the studies: one seeding rule, threads or child
//! processes.
//!
//! A cell's trials are: every warm start given (e.g. the best solutions of neighbouring
//! cells, mapped into this cell's layout), then seeded perturbations of them, or — without
//! warm starts — seeded default guesses, up to `trials` in all. Trials run in parallel over
//! the machine's cores (rayon). The winner is the lowest β among the *validated-feasible*
//! trials; every trial's outcome is kept.
//!
//! **Threads or processes.** Debian's Ipopt 3.11 / MUMPS is not thread-safe, so the IPOPT
//! wrapper serialises everything inside Ipopt with a process-wide lock and threads only
//! overlap in the propagation. With [`Executor::ChildProcesses`] (the CLI passes its own
//! executable) every trial runs in a child process (`sailcycler trial`, JSON over
//! stdin/stdout) instead, so trials run truly in parallel; results are identical. Every
//! entry point takes its executor from the caller; nothing process-wide chooses it.
//!
//! Seeds: trial `i` of the cell with key `k` draws from `ChaCha8(seed ⊕ fnv1a(k) ⊕ i·φ)`,
//! so a cell's result does not depend on which shard or in which order it runs. `sailcycler
//! solve` ([`multi_start`]) is the same engine with the key `""`: a
//! problem solved on its own and as a study cell of key `k` draw the same trials when the
//! keys agree.

use crate::chain::Chain;
use crate::config::{ProblemConfig, Screening};
use crate::error::{Error, Result};
use crate::nlp::guess::{default_guess, perturb, PerturbationSizes};
use crate::nlp::solve::{
    solve_from_round, MultiStart, RoundSolve, ScreenRecord, SolveStatus, StopReason, TrialOutcome,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::PathBuf;

/// Where the trials of a multi-start run.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum Executor {
    /// As threads of this process: Ipopt's solves are serialised by the wrapper's lock (Debian's
    /// Ipopt 3.11 / MUMPS is not thread-safe), only the propagation overlaps, and a trial's
    /// outcome can depend on the trials beside it.
    #[default]
    Threads,
    /// Each trial in a child process of this `sailcycler` executable (`sailcycler trial`,
    /// JSON over stdin/stdout): truly parallel, every trial reproducible on its own.
    ChildProcesses(PathBuf),
}

/// One trial to run: the cell's problem, the starting point and the trial index.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TrialRequest {
    /// The cell's problem.
    pub problem: ProblemConfig,
    /// Starting point.
    pub start: Vec<f64>,
    /// Trial index.
    pub trial: usize,
    /// The trial's screening solve, taken over as its first round
    /// ([`solve_from_round`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub first_round: Option<RoundSolve>,
}

/// A trial's outcome with its decision vector and first round (which [`TrialOutcome`] does
/// not serialise).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TrialReply {
    /// The outcome.
    pub outcome: TrialOutcome,
    /// Final decision vector.
    pub x: Vec<f64>,
    /// The first round's solve.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub first_round: Option<RoundSolve>,
}

/// Serve one [`TrialRequest`] (the body of `sailcycler trial`).
pub fn run_trial_request(req: &TrialRequest) -> Result<TrialReply> {
    let chain = req.problem.to_chain()?;
    let outcome = solve_from_round(
        &chain,
        req.start.clone(),
        req.trial,
        &req.problem.solver,
        &req.problem.integrator,
        req.first_round.clone(),
    )?;
    Ok(TrialReply {
        x: outcome.x.clone(),
        first_round: outcome.first_round.clone(),
        outcome,
    })
}

/// Run a trial in a child process; a child that dies (killed, crashed, unreadable reply) is
/// run once more, and if it dies again the trial is recorded as failed — status
/// `child process failed: …` naming the cell and trial, no validated point — so the cell
/// and the study go on.
fn trial_in_child(exe: &PathBuf, req: &TrialRequest, key: &str) -> TrialOutcome {
    let mut last_error = String::new();
    for _attempt in 0..2 {
        match trial_in_process(exe, req) {
            Ok(t) => return t,
            Err(e) => {
                eprintln!(
                    "cell {key}, trial {}: the `trial` child process failed: {e}",
                    req.trial
                );
                last_error = e.to_string();
            }
        }
    }
    // the start's objective: no solve happened (the problem was read before the trial ran)
    let chain = req
        .problem
        .to_chain()
        .ok()
        .filter(|c| c.layout().len() == req.start.len());
    TrialOutcome {
        trial: req.trial,
        status: SolveStatus::ChildProcessFailed(last_error),
        converged: false,
        stop: StopReason::SolverFailure,
        beta: chain.as_ref().map_or(0.0, |c| c.objective(&req.start)),
        class_betas: chain.as_ref().and_then(|c| c.class_betas(&req.start)),
        iterations: 0,
        rounds: 0,
        final_weight: req.problem.solver.proximal_weights().0,
        kkt_residual: None,
        wall_time_s: 0.0,
        failed_evaluations: 0,
        history: Vec::new(),
        validation: None,
        x: req.start.clone(),
        first_round: None,
        screen: None,
    }
}

fn trial_in_process(exe: &PathBuf, req: &TrialRequest) -> Result<TrialOutcome> {
    let io = |e: std::io::Error| Error::Io {
        path: exe.into(),
        source: e,
    };
    let mut child = std::process::Command::new(exe)
        .arg("trial")
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::inherit())
        .spawn()
        .map_err(io)?;
    let body = serde_json::to_vec(req).map_err(|e| io(std::io::Error::other(e)))?;
    child
        .stdin
        .take()
        .expect("piped stdin")
        .write_all(&body)
        .map_err(io)?;
    let out = child.wait_with_output().map_err(io)?;
    if !out.status.success() {
        return Err(io(std::io::Error::other(format!(
            "`trial` child exited with {}",
            out.status
        ))));
    }
    let reply: TrialReply =
        serde_json::from_slice(&out.stdout).map_err(|e| io(std::io::Error::other(e)))?;
    Ok(TrialOutcome {
        x: reply.x,
        first_round: reply.first_round,
        ..reply.outcome
    })
}

/// FNV-1a hash of a cell key (stable across platforms and runs).
pub fn key_hash(key: &str) -> u64 {
    key.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

/// The seeded generator of trial `trial` of cell `key`.
pub fn trial_rng(seed: u64, key: &str, trial: usize) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(
        seed ^ key_hash(key) ^ (trial as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15),
    )
}

/// Starting points of the trials of one cell: `trials` from the warm starts (seeded
/// default guesses without any), then `fresh` more from seeded default guesses.
pub fn trial_starts(
    chain: &Chain,
    cfg: &ProblemConfig,
    key: &str,
    warm: &[Vec<f64>],
    trials: usize,
    fresh: usize,
    sizes: &PerturbationSizes,
) -> Vec<Vec<f64>> {
    (0..trials + fresh)
        .map(|i| {
            let mut rng = trial_rng(cfg.guess.seed, key, i);
            if warm.is_empty() || i >= trials {
                default_guess(chain, &cfg.guess, &mut rng)
            } else if i < warm.len() {
                warm[i].clone()
            } else {
                perturb(chain, &warm[i % warm.len()], sizes, &mut rng)
            }
        })
        .collect()
}

/// How many trials a cell runs ([`trial_starts`]), the early-stop batch and the screening
/// ([`run_cell_on`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TrialPlan {
    /// Trials from the warm starts (seeded default guesses without any).
    pub trials: usize,
    /// Further trials from seeded default guesses.
    pub fresh: usize,
    /// Early-stop batch size k (`study.stale_trials`; 0: run every trial).
    pub stale: usize,
    /// Screening of the trials before their full solves (`None`: solve every trial).
    pub screen: Option<Screening>,
}

/// The order in which screened trials are kept (Deb's feasibility rules for constrained
/// minimisation): every validated-feasible screening outcome before every other, the
/// feasible ones by β, the others by their largest constraint violation (an outcome whose
/// validation failed last), ties by trial index. The β of an infeasible point is no upper
/// bound on anything — a screen cut at 100 iterations often ends with β below the minimum
/// and a violation of order 0.1 — so ranking by β alone kept exactly those: in 4 of the 21
/// stop-over cells of the 32-trial simple grid (a0_b7, a0_b9–a0_b11) all eight kept trials
/// ended infeasible after 1 242–2 500 iterations each (440–730 s of trial time per cell)
/// while the cell's β came from a feasible screened-out trial.
pub fn screening_rank(outcomes: &[TrialOutcome]) -> Vec<usize> {
    let key = |t: &TrialOutcome| match &t.validation {
        Some(v) if v.feasible => (0, t.beta),
        Some(v) => (1, v.max_violation),
        None => (2, 0.0),
    };
    let mut rank: Vec<usize> = (0..outcomes.len()).collect();
    rank.sort_by(|&a, &b| {
        let (ca, va) = key(&outcomes[a]);
        let (cb, vb) = key(&outcomes[b]);
        ca.cmp(&cb).then(va.total_cmp(&vb)).then(a.cmp(&b))
    });
    rank
}

/// The trials of one cell ([`run_cell_on`]).
#[derive(Debug, Clone)]
pub struct CellRun {
    /// Every trial's outcome (screened-out trials with their screening outcome), by index.
    pub multi_start: MultiStart,
    /// Trials not run because a batch did not improve β (`stale`).
    pub skipped: usize,
    /// Trials screened out (not solved in full).
    pub screened_out: usize,
    /// Core-seconds of the cell's solves: the sum of every screening and full solve's wall
    /// time, measured around the solve where it runs (a solve is single-threaded, in a
    /// thread or a child process: one core).
    pub core_seconds: f64,
}

/// Run the trials of one cell in parallel, where `executor` says, and pick the best
/// validated-feasible one.
///
/// With a [`Screening`] (and more trials than it keeps) every trial is screened first and
/// only the kept ones go on. With `stale = k > 0` the trials (the kept ones) run in batches
/// of k, in trial order (each batch in parallel), and the cell stops after the first batch
/// (not the first one) that did not lower the best validated-feasible β by more than
/// [`STALE_IMPROVEMENT`] relative. Both rules depend only on the trials' outcomes in index
/// order, not on the number of cores.
pub fn run_cell_on(
    executor: &Executor,
    chain: &Chain,
    cfg: &ProblemConfig,
    key: &str,
    warm: &[Vec<f64>],
    plan: TrialPlan,
    sizes: &PerturbationSizes,
) -> Result<CellRun> {
    run_cell_observed(executor, chain, cfg, key, warm, plan, sizes, &|_| {})
}

/// A finished solve of a multi-start, as [`run_cell_observed`] reports it.
#[derive(Debug, Clone, Copy)]
pub struct TrialEvent<'a> {
    /// The trial's outcome (its index is `outcome.trial`).
    pub outcome: &'a TrialOutcome,
    /// `true`: the trial's screening solve (one capped round); `false`: its full solve.
    pub screening: bool,
    /// Trials of the cell (all of them, screened or not).
    pub trials: usize,
}

/// What observes a multi-start's solves as they finish (called from the worker threads, in
/// the order the solves end).
pub type TrialObserver<'a> = dyn Fn(&TrialEvent) + Sync + 'a;

/// [`run_cell_on`], calling `on_trial` after every screening solve and every full solve.
#[allow(clippy::too_many_arguments)]
pub fn run_cell_observed(
    executor: &Executor,
    chain: &Chain,
    cfg: &ProblemConfig,
    key: &str,
    warm: &[Vec<f64>],
    plan: TrialPlan,
    sizes: &PerturbationSizes,
    on_trial: &TrialObserver,
) -> Result<CellRun> {
    let TrialPlan {
        trials,
        fresh,
        stale,
        screen,
    } = plan;
    let starts = trial_starts(chain, cfg, key, warm, trials, fresh, sizes);
    let total = starts.len();
    let batch = if stale == 0 { total.max(1) } else { stale };
    let solve = |problem: &ProblemConfig, (i, x0, first): (usize, Vec<f64>, Option<RoundSolve>)| {
        match executor {
            Executor::ChildProcesses(exe) => Ok(trial_in_child(
                exe,
                &TrialRequest {
                    problem: problem.clone(),
                    start: x0,
                    trial: i,
                    first_round: first,
                },
                key,
            )),
            Executor::Threads => {
                solve_from_round(chain, x0, i, &problem.solver, &problem.integrator, first)
            }
        }
    };
    let core_seconds = std::sync::Mutex::new(0.0_f64);
    let run = |problem: &ProblemConfig, start, screening: bool| {
        let started = std::time::Instant::now();
        let outcome = solve(problem, start)?;
        *core_seconds.lock().unwrap_or_else(|e| e.into_inner()) += started.elapsed().as_secs_f64();
        on_trial(&TrialEvent {
            outcome: &outcome,
            screening,
            trials: total,
        });
        Ok(outcome)
    };
    let best_beta = |outcomes: &[TrialOutcome]| {
        outcomes
            .iter()
            .filter(|t| t.is_feasible())
            .map(|t| t.beta)
            .fold(f64::INFINITY, f64::min)
    };
    let mut starts: Vec<(usize, Vec<f64>, Option<RoundSolve>)> = starts
        .into_iter()
        .enumerate()
        .map(|(i, x)| (i, x, None))
        .collect();
    let mut screened: Vec<TrialOutcome> = Vec::new();
    let mut records: Vec<Option<ScreenRecord>> = vec![None; total];
    if let Some(s) = screen.filter(|s| s.keep < total) {
        let problem = s.problem(cfg);
        let mut outcomes = starts
            .clone()
            .into_par_iter()
            .map(|t| run(&problem, t, true))
            .collect::<Result<Vec<_>>>()?;
        // the screens ran in trial order: position i in `outcomes` is trial i
        let mut kept = vec![false; total];
        for (place, &i) in screening_rank(&outcomes).iter().enumerate() {
            kept[i] = place < s.keep;
            records[i] = Some(ScreenRecord::of(&outcomes[i], place));
        }
        starts.retain(|(i, _, _)| kept[*i]);
        // a kept trial whose screening solve ended before its cap has solved its first round
        // already (solve_from_round)
        for (i, _, first) in &mut starts {
            *first = outcomes[*i].first_round.take();
        }
        outcomes.retain(|t| !kept[t.trial]);
        for t in &mut outcomes {
            t.converged = false;
            t.stop = StopReason::Screened;
        }
        screened = outcomes;
    }
    let screened_out = screened.len();
    let mut outcomes: Vec<TrialOutcome> = Vec::with_capacity(total);
    let mut starts = starts.into_iter().peekable();
    while starts.peek().is_some() {
        let before = best_beta(&outcomes);
        let chunk: Vec<_> = starts.by_ref().take(batch).collect();
        outcomes.extend(
            chunk
                .into_par_iter()
                .map(|t| run(cfg, t, false))
                .collect::<Result<Vec<_>>>()?,
        );
        let after = best_beta(&outcomes);
        let improved = !before.is_finite() || after < before * (1.0 - STALE_IMPROVEMENT);
        if stale > 0 && !improved {
            break;
        }
    }
    let skipped = total - screened_out - outcomes.len();
    outcomes.extend(screened);
    outcomes.sort_by_key(|t| t.trial);
    for t in &mut outcomes {
        t.screen = records[t.trial].take();
    }
    Ok(CellRun {
        multi_start: MultiStart::from_trials(outcomes),
        skipped,
        screened_out,
        core_seconds: core_seconds.into_inner().unwrap_or_else(|e| e.into_inner()),
    })
}

/// Relative decrease of the best β below which a batch of trials counts as no improvement
/// (`study.stale_trials`).
pub const STALE_IMPROVEMENT: f64 = 1e-6;

/// Multi-start of `sailcycler solve` as threads of this process: [`run_cell_on`] with the
/// key `""`
/// and `guess.trials` trials. Without a warm start every trial starts from a seeded default
/// guess; with one, trial 0 starts from it and the others from seeded perturbations of it
/// (default [`PerturbationSizes`]).
pub fn multi_start(chain: &Chain, cfg: &ProblemConfig, warm: Option<&[f64]>) -> Result<MultiStart> {
    multi_start_on(&Executor::Threads, chain, cfg, warm, &|_| {})
}

/// [`multi_start`] with its trials run by `executor`, `on_trial` called after each solve.
pub fn multi_start_on(
    executor: &Executor,
    chain: &Chain,
    cfg: &ProblemConfig,
    warm: Option<&[f64]>,
    on_trial: &TrialObserver,
) -> Result<MultiStart> {
    let warm: Vec<Vec<f64>> = warm.map(|w| vec![w.to_vec()]).unwrap_or_default();
    let plan = TrialPlan {
        trials: cfg.guess.trials,
        fresh: 0,
        stale: 0,
        screen: cfg.guess.screen,
    };
    let run = run_cell_observed(
        executor,
        chain,
        cfg,
        "",
        &warm,
        plan,
        &PerturbationSizes::default(),
        on_trial,
    )?;
    Ok(run.multi_start)
}

/// Multi-start from seeded default guesses ([`multi_start`] without a warm start).
pub fn multi_start_default(chain: &Chain, cfg: &ProblemConfig) -> Result<MultiStart> {
    multi_start(chain, cfg, None)
}
