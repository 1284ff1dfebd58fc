//! Running a study: solving a cell from its seeds and dependencies, and the run (or resume)
//! of a shard of cells in dependency order.

use super::cells::{cell_fingerprint, CellSpec};
use super::multistart::{self, Executor};
use super::shard::Shard;
use super::spec::{SeedKind, StudyConfig, BALLISTIC_SEED_SLACK_KM_S};
use super::storage::{
    cell_path, check_fingerprint, read_cell, read_cell_at, wait_for_cell, CellResult, RunLock,
    TrialSummary,
};
use crate::chain::layout::SailClass;
use crate::chain::Chain;
use crate::config::ProblemConfig;
use crate::error::{Error, Result};
use crate::mit::compare::CrossModel;
use crate::nlp::guess::default_guess;
use crate::nlp::validate::validate;
use crate::nlp::warm_start;
use crate::report::output::{write_atomic, write_json};
use std::path::Path;

/// Map the best solution of a dependency into a cell's layout: identical structure is
/// copied and clamped into the new bounds; a longer chain (extension) keeps every shared
/// leg and boundary and fills the new legs by **repeating the last pair** of the shorter
/// chain: leg `k` copies leg `k − 2r` of that pair (steering, time grid, duration), the
/// r-th repetition starting `r Δ` later, `Δ` the pair's flight time, with its excess-velocity
/// directions turned by `r n_A Δ` about the ecliptic pole (`n_A` the first planet's mean
/// motion). In the circular-coplanar model with `Δ` a whole number of synodic periods the
/// whole geometry has turned by that angle, so the repeated chain is as feasible as the
/// short one at the same β; a pair a little shorter or longer than that (a stop-over pair
/// that does not use all of its T_max), or an eccentric model, makes it a close guess that
/// misses by about the timing difference. A chain shorter than one pair takes the new legs from the seeded default guess.
pub fn map_warm_start(
    from: &Chain,
    x: &[f64],
    to: &Chain,
    cfg: &ProblemConfig,
    key: &str,
) -> Vec<f64> {
    let (lf, lt) = (from.layout(), to.layout());
    let mut y = if lf == lt {
        x.to_vec()
    } else {
        default_guess(
            to,
            &cfg.guess,
            &mut multistart::trial_rng(cfg.guess.seed, key, usize::MAX),
        )
    };
    if lf != lt && lf.n_seg == lt.n_seg {
        // every sail of the new layout from the same class of the old one (the single sail
        // for both classes), the epigraph variable from the larger β
        for class in [SailClass::Outbound, SailClass::Inbound] {
            y[lt.sail(class)] = x[lf.sail(class)];
        }
        if let Some(s) = lt.epigraph() {
            y[s] = lf.sail_slots().iter().map(|&i| x[i]).fold(0.0, f64::max);
        }
        y[lt.t0()] = x[lf.t0()];
        // the source leg of each leg and the angle its v∞ directions turn by: shared legs
        // as they are, new legs from the repeated last pair
        let pair = lf.n_legs.saturating_sub(2);
        let delta = if lf.n_legs >= 2 {
            x[lf.duration(pair)] + x[lf.duration(pair + 1)]
        } else {
            0.0
        };
        let n_a = std::f64::consts::TAU / from.planets[0].period();
        let source = |k: usize| match k {
            k if k < lf.n_legs => Some((k, 0.0)),
            k if lf.n_legs >= 2 => {
                Some((pair + (k - pair) % 2, ((k - pair) / 2) as f64 * n_a * delta))
            }
            _ => None,
        };
        for k in 0..lt.n_legs {
            let Some((src, angle)) = source(k) else {
                continue;
            };
            for i in 0..lf.n_seg {
                y[lt.cone(k, i)] = x[lf.cone(src, i)];
                y[lt.clock(k, i)] = x[lf.clock(src, i)];
            }
            y[lt.duration(k)] = x[lf.duration(src)];
            for i in 0..lf.n_seg - 1 {
                y[lt.logit(k, i)] = x[lf.logit(src, i)];
            }
            let (sin, cos) = angle.sin_cos();
            for (to_slot, from_slot) in [
                (lt.v_out(k), lf.v_out(src)),
                (lt.v_in(k + 1), lf.v_in(src + 1)),
            ] {
                let (dx, dy) = (x[from_slot + 1], x[from_slot + 2]);
                y[to_slot] = x[from_slot];
                y[to_slot + 1] = cos * dx - sin * dy;
                y[to_slot + 2] = sin * dx + cos * dy;
                y[to_slot + 3] = x[from_slot + 3];
            }
        }
    }
    let (lo, hi) = to.variable_bounds();
    for ((v, a), b) in y.iter_mut().zip(&lo).zip(&hi) {
        *v = v.clamp(*a, *b);
    }
    y
}

/// The decision vector `x` of `chain` with its departure epoch moved by `dt` \[TU\]: every
/// epoch `t_k = t0 + Σ_{q<k} T_q` moves by `dt`, the leg durations, steering and excess
/// velocities are kept.
pub fn shift_departure(chain: &Chain, x: &[f64], dt: f64) -> Vec<f64> {
    let mut y = x.to_vec();
    y[chain.layout().t0()] += dt;
    y
}

/// Solve one cell: multi-start (trials run by `executor`) from its seeds — the study's
/// initial solution, the ballistic chain, the MIT optimum, an earlier run's solution, the
/// dependencies' solutions (as [`StudySpec::seeds`](super::StudySpec) selects) — then keep
/// feasible dependency solutions and the earlier run's solution as candidates.
pub fn solve_cell(
    cfg: &StudyConfig,
    cell: &CellSpec,
    out: &Path,
    all: &[CellSpec],
    executor: &Executor,
) -> Result<CellResult> {
    let started = std::time::Instant::now();
    let chain = cell.problem.to_chain()?;
    let seeds = &cfg.study.seeds;
    let mut warm = Vec::new();
    if seeds.contains(&SeedKind::Continuation) {
        warm.extend(initial_solution_seed(cfg, cell, &chain)?);
    }
    let (model_seeds, mit_dv) = model_seeds(seeds, &chain)?;
    warm.extend(model_seeds);
    let previous = previous_solution(cfg, cell, &chain);
    if let (true, Some(x)) = (seeds.contains(&SeedKind::Previous), &previous) {
        warm.push(x.clone());
    }
    let DependencySeeds { starts, neighbours } = dependency_seeds(
        cell,
        out,
        all,
        &chain,
        seeds.contains(&SeedKind::Continuation),
    )?;
    warm.extend(starts);
    // a seed at which the constraints cannot be evaluated would fail at once: not a trial
    warm.retain(|x| warm_start::usable_start(&chain, x));
    let run = multistart::run_cell_on(
        executor,
        &chain,
        &cell.problem,
        &cell.key,
        &warm,
        multistart::TrialPlan {
            trials: cfg.study.trials.max(warm.len()),
            fresh: cfg.study.fresh_trials,
            stale: cfg.study.stale_trials,
            screen: cfg.study.screen,
        },
        &cfg.study.perturbation,
    )?;
    let mut result = cell_result(cell, run);
    // neighbours' solutions are feasible for the relaxed bounds: keep them as candidates
    for (key, x) in neighbours {
        let source = format!("neighbour {key}");
        keep_if_better(&mut result, &chain, cell, x, &source, "neighbour solution")?;
    }
    if let Some(x) = previous {
        let status = "previous run's solution";
        keep_if_better(&mut result, &chain, cell, x, "previous run", status)?;
    }
    if let (Some(dv), Some(x)) = (mit_dv, &result.x) {
        result.cross_model = Some(CrossModel::new(&chain, x, dv)?);
    }
    result.wall_time_s = started.elapsed().as_secs_f64();
    Ok(result)
}

/// The study's `initial_solution` (a cell result file) as the seed of a cell without
/// dependencies; `None` for other cells or without one. Refused unless it is a feasible
/// cell of the same chain structure.
fn initial_solution_seed(
    cfg: &StudyConfig,
    cell: &CellSpec,
    chain: &Chain,
) -> Result<Option<Vec<f64>>> {
    let (true, Some(path)) = (cell.deps.is_empty(), &cfg.study.initial_solution) else {
        return Ok(None);
    };
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.into(),
        source,
    })?;
    let r: CellResult = serde_json::from_str(&text)
        .map_err(|e| Error::invalid("study.initial_solution", e, "a cell result file"))?;
    match r.x {
        Some(x) if x.len() == chain.layout().len() => Ok(Some(map_warm_start(
            chain,
            &x,
            chain,
            &cell.problem,
            &cell.key,
        ))),
        _ => Err(Error::invalid(
            "study.initial_solution",
            path.display(),
            "a feasible cell of the same chain structure",
        )),
    }
}

/// The seeds from the model solutions: the ballistic Aldrin-type chain (when the chain
/// has a ballistic reference and it lies within [`BALLISTIC_SEED_SLACK_KM_S`] of the cell's
/// v∞ bounds) and the MIT optimum, with the MIT Δv when it converged (for the cross-model
/// comparison). An MIT failure (e.g. no Lambert chain) leaves the other seeds.
fn model_seeds(seeds: &[SeedKind], chain: &Chain) -> Result<(Vec<Vec<f64>>, Option<f64>)> {
    let mut warm = Vec::new();
    let ballistic = (seeds.contains(&SeedKind::Ballistic)
        && warm_start::has_ballistic_reference(chain))
    .then(|| warm_start::ballistic_chain(chain))
    .transpose()?;
    if let Some((p, xm)) = &ballistic {
        // a ballistic chain far outside the cell's v∞ bounds, clamped into them, is no
        // longer near any cycler: its trial would only climb to β_max
        let slack = chain.system.units().kms_to_nd(BALLISTIC_SEED_SLACK_KM_S);
        if warm_start::speed_bound_excess(chain, p, xm) <= slack {
            warm.push(warm_start::from_mit(chain, p, xm)?);
        }
    }
    let mut mit_dv = None;
    if seeds.contains(&SeedKind::Mit) {
        // the ballistic chain, when searched above, also starts the MIT (not searched again)
        let mit = match ballistic {
            Some((_, xm)) => warm_start::solve_mit_from(chain, Ok(xm)),
            None => warm_start::solve_mit(chain),
        };
        if let Ok((p, xm, dv, converged)) = mit {
            warm.push(warm_start::from_mit(chain, &p, &xm)?);
            mit_dv = converged.then_some(dv);
        }
    }
    Ok((warm, mit_dv))
}

/// The solution an earlier run (`study.previous_run`) found for the cell at the same axes:
/// the same layout, or a single-sail solution seeding separate sails (both sails take its
/// β: still feasible, so it also bounds the new cell's objective).
fn previous_solution(cfg: &StudyConfig, cell: &CellSpec, chain: &Chain) -> Option<Vec<f64>> {
    let dir = cfg.study.previous_run.as_ref()?;
    let x = read_cell_at(dir, cell.axes)?.x?;
    if x.len() == chain.layout().len() {
        Some(x)
    } else {
        chain.from_single_sail(&x)
    }
}

/// What a cell's finished dependencies give it.
struct DependencySeeds {
    /// Starting points (with continuation seeds): each dependency's solution mapped into the
    /// cell's layout and bounds, and for a dependency in another t0 window first moved by
    /// the window offset.
    starts: Vec<Vec<f64>>,
    /// The dependencies of the same layout with their solutions, candidates for the cell.
    neighbours: Vec<(String, Vec<f64>)>,
}

/// The seeds and candidates from the finished dependencies of `cell` in `out`.
fn dependency_seeds(
    cell: &CellSpec,
    out: &Path,
    all: &[CellSpec],
    chain: &Chain,
    continuation: bool,
) -> Result<DependencySeeds> {
    let mut seeds = DependencySeeds {
        starts: Vec::new(),
        neighbours: Vec::new(),
    };
    for dep in &cell.deps {
        let (Some(r), Some(spec)) = (read_cell(out, dep), all.iter().find(|c| &c.key == dep))
        else {
            continue;
        };
        let Some(x) = &r.x else {
            continue;
        };
        let from = spec.problem.to_chain()?;
        if from.layout() == chain.layout() {
            seeds.neighbours.push((dep.clone(), x.clone()));
        }
        if continuation {
            // a dependency in another t0 window (the earlier slice of a t0_sweep): first its
            // solution moved by the window offset (every epoch t0 + Σ T_q shifts with t0),
            // then the solution itself clamped into this window (the continuation across a
            // shared boundary where it departs)
            let offset = chain.t0_window.0 - from.t0_window.0;
            if offset != 0.0 {
                let shifted = shift_departure(&from, x, offset);
                seeds.starts.push(map_warm_start(
                    &from,
                    &shifted,
                    chain,
                    &cell.problem,
                    &cell.key,
                ));
            }
            seeds
                .starts
                .push(map_warm_start(&from, x, chain, &cell.problem, &cell.key));
        }
    }
    Ok(seeds)
}

/// The cell result of a multi-start: the best validated-feasible trial (β, status,
/// violation, decision vector) and every trial's summary.
fn cell_result(cell: &CellSpec, run: multistart::CellRun) -> CellResult {
    let multistart::CellRun {
        multi_start: ms,
        skipped: skipped_trials,
        screened_out: screened_out_trials,
        core_seconds,
    } = run;
    let trials: Vec<TrialSummary> = ms.trials.iter().map(TrialSummary::from).collect();
    let feasible_trials = trials.iter().filter(|t| t.feasible).count();
    let best = ms.best_trial();
    let solver_beta = best.map(|t| t.beta);
    CellResult {
        key: cell.key.clone(),
        index: cell.index,
        axes: cell.axes,
        beta: solver_beta,
        solver_beta,
        source: ms.best.map_or("none".into(), |b| format!("trial {b}")),
        status: best.unwrap_or(&ms.trials[0]).status.to_string(),
        max_violation: best.and_then(|t| t.validation.as_ref().map(|v| v.max_violation)),
        converged: best.map(|t| t.converged),
        feasible_trials,
        skipped_trials,
        screened_out_trials,
        fingerprint: Some(cell_fingerprint(cell)),
        sweep: 0,
        cross_model: None,
        wall_time_s: 0.0,
        core_seconds: Some(core_seconds),
        trials,
        x: best.map(|t| t.x.clone()),
    }
}

/// Report the candidate solution `x` (a neighbour's, an earlier run's) for the cell if it is
/// validated feasible and of lower β than the cell's current result.
fn keep_if_better(
    result: &mut CellResult,
    chain: &Chain,
    cell: &CellSpec,
    x: Vec<f64>,
    source: &str,
    status: &str,
) -> Result<()> {
    let integ = &cell.problem.integrator;
    let v = validate(chain, &x, integ.validation_tol, integ.feasibility_tol)?;
    // the minimised value: β, or with separate sails their objective
    let beta = chain.objective(&x);
    if v.feasible && result.beta.is_none_or(|b| beta < b) {
        result.beta = Some(beta);
        result.source = source.to_string();
        result.status = status.to_string();
        result.converged = Some(false);
        result.max_violation = Some(v.max_violation);
        result.x = Some(x);
    }
    Ok(())
}

/// Run (or resume) a study into `out`: cells of this shard without a result file are
/// solved in dependency order (their trials run by `executor`) and written atomically as
/// they finish; `progress` is called
/// after each cell with (cells done in this shard, cells in this shard, the result).
///
/// A cell whose dependency belongs to another shard waits until that cell's file appears
/// in `out`: shards of a study with dependencies (S1 with neighbour warm starts, S2, S3)
/// must share one results directory (e.g. on the cluster's shared filesystem). With the
/// round-robin split every shard works on its own cells of the same anti-diagonal (S3) or
/// column (S1) at once.
pub fn run_study(
    cfg: &StudyConfig,
    out: &Path,
    shard: Shard,
    executor: &Executor,
    mut progress: impl FnMut(usize, usize, &CellResult),
) -> Result<Vec<CellResult>> {
    let cells = cfg.cells()?;
    let _lock = RunLock::acquire(out, shard)?;
    let mine: Vec<&CellSpec> = cells
        .iter()
        .enumerate()
        .filter(|(n, _)| shard.owns(*n))
        .map(|(_, c)| c)
        .collect();
    let total = mine.len();
    let mut results = Vec::new();
    let mut done = 0;
    let owner: std::collections::HashMap<&str, usize> = cells
        .iter()
        .enumerate()
        .map(|(n, c)| (c.key.as_str(), n))
        .collect();
    // every finished cell is checked against this study before the folder's study.toml
    // (which older cell files are checked against) is replaced; cell files of an older
    // result format that pass are rewritten with today's fingerprint once the whole folder
    // has passed (each shard upgrades its own cells)
    let mut upgrades = Vec::new();
    for (n, cell) in cells.iter().enumerate() {
        if let Some(mut r) = read_cell(out, &cell.key) {
            check_fingerprint(cell, &r, out)?;
            if shard.owns(n) {
                let current = cell_fingerprint(cell);
                if r.fingerprint.as_ref().is_some_and(|f| *f != current) {
                    r.fingerprint = Some(current);
                    upgrades.push((cell, r));
                }
            }
        }
    }
    write_atomic(&out.join("study.toml"), toml::to_string(cfg)?.as_bytes())?;
    for (cell, r) in &upgrades {
        write_json(&cell_path(out, &cell.key), r)?;
    }
    for cell in mine {
        let r = match read_cell(out, &cell.key) {
            Some(r) => r,
            None => {
                for dep in &cell.deps {
                    if !shard.owns(owner[dep.as_str()]) {
                        wait_for_cell(out, dep, shard);
                    }
                }
                let r = solve_cell(cfg, cell, out, &cells, executor)?;
                write_json(&cell_path(out, &cell.key), &r)?;
                r
            }
        };
        done += 1;
        progress(done, total, &r);
        results.push(r);
    }
    Ok(results)
}
