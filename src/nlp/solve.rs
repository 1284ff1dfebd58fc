//! Solving a chain: one IPOPT solve from a starting point, followed by the independent
//! validation (the multi-start of `sailcycler solve` and the studies is [`super::multistart`]).

use super::ipopt::{self, IpoptOptions, IpoptStatus, OptionValue};
use super::problem::{ChainNlp, Multipliers};
use super::validate::{validate, Validation};
use crate::chain::Chain;
use crate::config::{HessianMode, IntegratorConfig, SolverConfig, SteeringVariables};
use crate::error::{Error, Result};
use serde::Serialize;

/// Why the minimum-β iteration of a trial stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// The stop test of the pure minimum-β problem held: a round solved with ρ ≤ ρ_min
    /// changed β by at most `proximal_beta_tol` (relative).
    Converged,
    /// `proximal_rounds` were used up while β still moved (or ρ never reached ρ_min): the
    /// point is the best validated one found, **not** a proven minimum.
    RoundCap,
    /// IPOPT failed repeatedly at the largest proximal weight: no further progress possible.
    SolverFailure,
    /// The stop test held, but at a round whose β is higher than the returned point's (the
    /// feasible start or an earlier round, kept as the lowest validated point): the
    /// iteration settled in another, worse minimum, so the returned point is a validated
    /// cycler, **not** a proven minimum.
    SettledHigher,
    /// A screening solve (`screen = { iterations, keep }`, [`crate::config::Screening`])
    /// whose β was not among the lowest: the trial was not solved further. Its point is the
    /// screening solve's (validated, a cycler if feasible, never a proven minimum).
    Screened,
}

impl StopReason {
    /// The name used in JSON and CSV output.
    pub fn name(self) -> &'static str {
        match self {
            StopReason::Converged => "converged",
            StopReason::RoundCap => "round_cap",
            StopReason::SolverFailure => "solver_failure",
            StopReason::SettledHigher => "settled_higher",
            StopReason::Screened => "screened_out",
        }
    }
}

/// Which solve produced the point a trial returns (`status` of a trial in `solution.json`
/// and the cell files, written and read as its text: [`IpoptStatus::name`], `start` or
/// `child process failed: <error>`).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum SolveStatus {
    /// A round's IPOPT solve (or ripopt's, its status mapped onto Ipopt's), written as Ipopt's
    /// identifier, e.g. `Solve_Succeeded` or `Maximum_Iterations_Exceeded` (the round's
    /// iteration cap).
    Ipopt(IpoptStatus),
    /// The validated-feasible start itself, which no round improved on (`start`).
    Start,
    /// The trial's child process failed twice and no round was solved
    /// (`child process failed: <error>`).
    ChildProcessFailed(String),
}

/// The text of [`SolveStatus::Start`].
const START: &str = "start";
/// The prefix of [`SolveStatus::ChildProcessFailed`].
const CHILD_PROCESS_FAILED: &str = "child process failed: ";

impl std::fmt::Display for SolveStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SolveStatus::Ipopt(s) => f.write_str(s.name()),
            SolveStatus::Start => f.write_str(START),
            SolveStatus::ChildProcessFailed(e) => write!(f, "{CHILD_PROCESS_FAILED}{e}"),
        }
    }
}

impl std::str::FromStr for SolveStatus {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        if s == START {
            return Ok(SolveStatus::Start);
        }
        if let Some(e) = s.strip_prefix(CHILD_PROCESS_FAILED) {
            return Ok(SolveStatus::ChildProcessFailed(e.to_string()));
        }
        IpoptStatus::from_name(s)
            .map(SolveStatus::Ipopt)
            .ok_or_else(|| {
                Error::invalid(
                    "status",
                    s,
                    "an Ipopt status, `start` or `child process failed: …`",
                )
            })
    }
}

impl TryFrom<String> for SolveStatus {
    type Error = Error;
    fn try_from(s: String) -> Result<Self> {
        s.parse()
    }
}

impl From<SolveStatus> for String {
    fn from(s: SolveStatus) -> Self {
        s.to_string()
    }
}

/// One proximal round of a trial.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct RoundRecord {
    /// Proximal weight ρ of the round.
    pub weight: f64,
    /// IPOPT status.
    pub status: IpoptStatus,
    /// IPOPT iterations.
    pub iterations: usize,
    /// Objective at the end of the round (β with a single sail).
    pub beta: f64,
    /// Validated feasible.
    pub feasible: bool,
    /// Hessian evaluations of the round (0 with the quasi-Newton approximation).
    #[serde(default)]
    pub hessians: usize,
    /// Clock weight floor κ_c of the round (`solver.clock_weight_floor` until the floored
    /// iteration settles, 0 after).
    #[serde(default)]
    pub clock_floor: f64,
    /// The round is the trial's screening solve, taken over instead of solved again (it
    /// ended before the screening's iteration cap, so the first round of the full solve is
    /// the same IPOPT run: [`crate::config::Screening`]).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub from_screen: bool,
}

/// The end of one round's IPOPT solve, in the chain's coordinates: what the proximal
/// iteration of [`solve_from`] takes from it, and what a screening solve hands on to the full
/// solve of its kept trial ([`solve_from_round`]).
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct RoundSolve {
    /// Final point (chain coordinates, non-dimensional).
    pub x: Vec<f64>,
    /// IPOPT status, e.g. `Solve_Succeeded`.
    pub status: IpoptStatus,
    /// IPOPT reported a success (and no callback panicked).
    pub success: bool,
    /// IPOPT iterations.
    pub iterations: usize,
    /// Wall time of the solve \[s\].
    pub wall_time_s: f64,
    /// Constraint evaluations that failed inside the solve.
    pub failed_evaluations: usize,
    /// The proximal term's stationarity residual at `x` ([`TrialOutcome::kkt_residual`]).
    pub residual: f64,
    /// Hessian evaluations.
    pub hessians: usize,
}

impl RoundSolve {
    /// The solve stopped for a reason of its own, not at its iteration or CPU-time cap, so a
    /// solve of the same problem from the same start with a larger cap takes the same
    /// deterministic path to the same end (IPOPT tests the cap only after its convergence
    /// tests, and nothing else in the round depends on the cap).
    pub fn ended_before_its_cap(&self) -> bool {
        ![
            IpoptStatus::MaximumIterationsExceeded,
            IpoptStatus::MaximumCpuTimeExceeded,
        ]
        .contains(&self.status)
    }
}

/// Outcome of one trial.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct TrialOutcome {
    /// Trial index.
    pub trial: usize,
    /// Which solve produced the returned point: IPOPT's return status of its round, e.g.
    /// `Solve_Succeeded`, or `start`.
    pub status: SolveStatus,
    /// Whether the minimum-β stop test held (`stop == Converged`). A trial stopped by its
    /// round cap is *not* converged even if every IPOPT round succeeded.
    pub converged: bool,
    /// Why the iteration stopped.
    pub stop: StopReason,
    /// Objective value of the returned point: its β with a single sail; with separate sails
    /// `max(β_out, β_in)` (the epigraph variable), `β_out + β_in` or the weighted sum.
    pub beta: f64,
    /// `(β_out, β_in)` of the returned point with separate sails (absent with a single sail).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub class_betas: Option<[f64; 2]>,
    /// IPOPT iterations, summed over the rounds.
    pub iterations: usize,
    /// Proximal rounds solved.
    pub rounds: usize,
    /// Proximal weight ρ of the last round.
    pub final_weight: f64,
    /// Stationarity residual the proximal term leaves in the KKT conditions of the pure
    /// minimum-β problem at the returned point, `max_i ρ_i |x_i − x̄_i| / s_i²` with the
    /// per-variable weights ρ_i of [`super::problem::proximal_weights`] (the gradient of β is
    /// 1): zero at an exact minimum. `None` when the returned point is the start
    /// itself (validated feasible, and no round found a lower β), which no round solved.
    #[serde(default)]
    pub kkt_residual: Option<f64>,
    /// Wall time of the solve \[s\] (a first round taken over from the screening solve counts
    /// with the screening solve's wall time).
    pub wall_time_s: f64,
    /// Constraint evaluations that failed inside the solve.
    pub failed_evaluations: usize,
    /// Every round: weight, IPOPT status, iterations, β, feasibility.
    pub history: Vec<RoundRecord>,
    /// Independent validation of the returned point (None if the re-propagation failed).
    pub validation: Option<Validation>,
    /// Final decision vector (non-dimensional).
    #[serde(skip)]
    pub x: Vec<f64>,
    /// The first round's IPOPT solve (`None` if no round was solved, e.g. a failed child
    /// process): a screening solve's, handed on to its kept trial.
    #[serde(skip)]
    pub first_round: Option<RoundSolve>,
    /// The trial's screening solve, when the multi-start screened (absent otherwise): its
    /// place in the screening order and its outcome — for a kept trial what the screen saw
    /// before the full solve, so other `keep` and batch rules can be evaluated afterwards.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub screen: Option<ScreenRecord>,
}

/// A trial's screening solve as the multi-start records it
/// ([`crate::config::Screening`]).
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct ScreenRecord {
    /// Place in the screening order ([`crate::nlp::multistart::screening_rank`]; 0 first,
    /// the first `keep` are kept).
    pub rank: usize,
    /// β at the end of the screening solve.
    pub beta: f64,
    /// Largest constraint violation in its independent validation (`None` if that failed).
    pub max_violation: Option<f64>,
    /// Validated feasible.
    pub feasible: bool,
    /// Which solve produced the screening outcome's point.
    pub status: SolveStatus,
    /// IPOPT iterations.
    pub iterations: usize,
}

impl ScreenRecord {
    /// The record of screening outcome `t` at place `rank`.
    pub fn of(t: &TrialOutcome, rank: usize) -> Self {
        Self {
            rank,
            beta: t.beta,
            max_violation: t.validation.as_ref().map(|v| v.max_violation),
            feasible: t.is_feasible(),
            status: t.status.clone(),
            iterations: t.iterations,
        }
    }
}

impl TrialOutcome {
    /// The returned point passed the independent validation: it is a cycler of this β
    /// (an upper bound on the minimum β, a proven local minimum only if [`Self::converged`]).
    pub fn is_feasible(&self) -> bool {
        self.validation.as_ref().is_some_and(|v| v.feasible)
    }
}

/// IPOPT options of a [`SolverConfig`].
pub fn ipopt_options(cfg: &SolverConfig) -> IpoptOptions {
    IpoptOptions {
        tol: cfg.tol,
        acceptable_tol: cfg.acceptable_tol,
        max_iter: cfg.max_iter,
        print_level: cfg.print_level,
        max_cpu_time: cfg.max_cpu_time,
        nlp_scaling_method: cfg.scaling.clone(),
        ..IpoptOptions::default()
    }
    .with("constr_viol_tol", OptionValue::Num(cfg.constr_viol_tol))
    .with(
        "limited_memory_max_history",
        OptionValue::Int(cfg.lbfgs_history as i32),
    )
    .with("mu_strategy", OptionValue::Str(cfg.mu_strategy.clone()))
    .with(
        "acceptable_iter",
        OptionValue::Int(cfg.acceptable_iter as i32),
    )
    // IPOPT relaxes bounds by 1e-8 and projects x back onto them at the end, which moves
    // the mismatch of solutions with controls or speeds at a bound by ~1e-7: solve with the
    // exact bounds instead.
    .with("bound_relax_factor", OptionValue::Num(0.0))
    .with(
        "acceptable_constr_viol_tol",
        OptionValue::Num(cfg.acceptable_constr_viol_tol),
    )
    .with(
        "acceptable_obj_change_tol",
        OptionValue::Num(cfg.acceptable_obj_change_tol),
    )
}

/// Options of a round that starts from the centre's primal-dual solution: IPOPT takes the
/// given multipliers and pushes the point and the bound multipliers only 1e-6 into the
/// interior (instead of its default 1e-2 / 1 for a cold start), so a round that starts at a
/// KKT point of the previous round's problem starts next to one of its own.
fn warm_start_options(options: &IpoptOptions) -> IpoptOptions {
    options
        .clone()
        .with("warm_start_init_point", OptionValue::Str("yes".into()))
        .with("warm_start_bound_push", OptionValue::Num(WARM_PUSH))
        .with("warm_start_bound_frac", OptionValue::Num(WARM_PUSH))
        .with("warm_start_mult_bound_push", OptionValue::Num(WARM_PUSH))
}

/// How far a warm-started round moves the point and the multipliers off their bounds.
const WARM_PUSH: f64 = 1e-6;

/// Successful rounds at a raised weight floor after which a smaller weight is tried again.
const FLOOR_RETRY: usize = 4;

/// The last round's point: decision vector, IPOPT status, validation, KKT residual.
type RoundEnd = (Vec<f64>, SolveStatus, Option<Validation>, Option<f64>);

/// A validated point of the iteration.
struct Point {
    x: Vec<f64>,
    beta: f64,
    status: SolveStatus,
    validation: Validation,
    kkt_residual: Option<f64>,
}

/// Solve from `start` by an adaptive proximal-point iteration (see [`super::problem`] and
/// `docs/nlp.md`). Round r solves, with IPOPT,
///
/// ```text
/// min β + ρ_r/2 Σ_i ((x_i − x̄_i)/s_i)²   s.t. the chain's constraints and bounds
/// ```
///
/// (with separate sails β stands for the chain's linear objective, [`Chain::objective`]:
/// every β below, the stop test's included, is the objective value)
///
/// around the anchor `x̄` (first the start). A successful round (IPOPT successful and β not
/// above the centre's) re-centres on its solution and shrinks the weight,
/// `ρ ← max(ρ/γ, ρ_floor)`: while β falls the steps grow, instead of being held to
/// ~ρ s_β² per round by a fixed weight. A failed round keeps the centre — unless its last
/// iterate is validated feasible with a lower β — grows the weight, `ρ ← min(ρ γ, ρ₀ γ²)`,
/// and raises the floor `ρ_floor` (initially ρ_min) to that weight: the quasi-Newton
/// iteration could not settle at the smaller one (flat directions, e.g. the clock angle of an
/// edge-on segment); after `FLOOR_RETRY` successes at a raised floor — or one that confirms
/// its centre — it is lowered by γ again. With `solver.warm_multipliers` rounds after the
/// first start from the multipliers of the centre's solve. Rounds at the floor are
/// accelerated: the next anchor is extrapolated along the last step,
/// `x̄ = x + θ (x − x_prev)`, `θ = min(θ_max, k/(k+3))` after k such rounds.
///
/// **Clock weight floor.** With `solver.clock_weight_floor = κ_c > 0` the rounds give every
/// clock angle a proximal weight of at least κ_c ([`super::problem::proximal_weights`])
/// until the stop test first holds; the floor is then lifted and the iteration goes on
/// without it from that point, so the stop test is always passed by a round of the real
/// problem's proximal problem (a floored fixed point that the unfloored re-solve cannot
/// confirm ends as a solver failure or round cap, not converged).
///
/// **Stop test.** At a round's solution `x` the KKT conditions of the proximal problem are
/// those of the pure minimum-β problem with the extra stationarity residual
/// `ρ S⁻²(x − x̄)`; the iteration has converged when a successful round solved with
/// `ρ ≤ ρ_min` changes β by at most `proximal_beta_tol` relative (so β no longer moves even
/// with the proximal term practically switched off). Stopping on `proximal_rounds` is
/// reported as [`StopReason::RoundCap`], not converged; a stop test that holds at a higher β
/// than the returned (lower, earlier) point as [`StopReason::SettledHigher`], not converged.
///
/// Every candidate point is validated independently; the returned point is the
/// **lowest-β validated-feasible** point of the start and all rounds (not the last round),
/// or the last round's point if none validates (status [`SolveStatus::Start`] if it is the
/// start).
pub fn solve_from(
    chain: &Chain,
    start: Vec<f64>,
    trial: usize,
    solver: &SolverConfig,
    integ: &IntegratorConfig,
) -> Result<TrialOutcome> {
    solve_from_round(chain, start, trial, solver, integ, None)
}

/// [`solve_from`] whose first round is `first` instead of an IPOPT solve, when given: the
/// screening solve of the same trial (the same problem from the same start, one round with a
/// smaller iteration cap) that ended before its cap ([`RoundSolve::ended_before_its_cap`]),
/// so the outcome is bit for bit the one [`solve_from`] returns, without solving that round
/// twice. Ignored with `solver.warm_multipliers` (the next round would need the round's
/// multipliers, which a [`RoundSolve`] does not carry).
pub fn solve_from_round(
    chain: &Chain,
    start: Vec<f64>,
    trial: usize,
    solver: &SolverConfig,
    integ: &IntegratorConfig,
    first: Option<RoundSolve>,
) -> Result<TrialOutcome> {
    let mut iteration = ProximalIteration::new(chain, start, solver, integ, first)?;
    let mut stop = StopReason::RoundCap;
    for _ in 0..solver.proximal_rounds.max(1) {
        if let Some(s) = iteration.step()? {
            stop = s;
            break;
        }
    }
    Ok(iteration.outcome(trial, stop))
}

/// The state of a trial's adaptive proximal-point iteration ([`solve_from_round`]): the
/// centre `x̄_c` (with its β and, with `solver.warm_multipliers`, its solve's multipliers),
/// the weight ρ and its floor, the extrapolated anchor, the clock weight floor κ_c, the
/// lowest-β validated-feasible point so far and the record of every round solved.
/// [`Self::step`] solves and judges one round.
struct ProximalIteration<'a> {
    chain: &'a Chain,
    solver: &'a SolverConfig,
    integ: &'a IntegratorConfig,
    /// IPOPT options of the next round (relaxed after the first, [`Self::relax_options`]).
    options: IpoptOptions,
    /// Lower and upper variable bounds (the extrapolated anchor is clamped to them).
    bounds: (Vec<f64>, Vec<f64>),
    /// Weight factor γ.
    gamma: f64,
    /// Weight ρ_min of the stop test.
    rho_min: f64,
    /// Largest weight, ρ₀ γ².
    rho_max: f64,
    /// A screening solve taken over as the first round ([`solve_from_round`]).
    given: Option<RoundSolve>,
    /// Centre `x̄_c` of the next round.
    centre: Vec<f64>,
    /// β of the centre (∞ until a round re-centres).
    centre_beta: f64,
    /// Multipliers of the centre's solve (with `warm_multipliers`; rounds after the first
    /// start from them).
    centre_mult: Option<Multipliers>,
    /// Weight ρ of the next round.
    rho: f64,
    /// Smallest weight currently tried (raised after a failed round).
    floor: f64,
    /// Successes at a raised floor (after `FLOOR_RETRY` the floor is lowered again).
    floor_successes: usize,
    /// Extrapolated anchor of the next round (`None`: anchor at the centre).
    anchor: Option<Vec<f64>>,
    /// Consecutive successful rounds at the floor that feed the extrapolation.
    streak: usize,
    /// Clock weight floor κ_c, lifted once the floored iteration has settled.
    clock_floor: f64,
    /// Consecutive failed rounds at ρ_max.
    failures_at_max: usize,
    /// β of the round at which the stop test held (NaN before).
    settled_beta: f64,
    /// Lowest-β validated-feasible point of the start and the rounds.
    best: Option<Point>,
    /// The last round's point.
    last: Option<RoundEnd>,
    /// Rounds solved.
    rounds: usize,
    /// IPOPT iterations, summed over the rounds.
    iterations: usize,
    /// Wall time of the rounds \[s\].
    wall_time_s: f64,
    /// Failed constraint evaluations, summed over the rounds.
    failed_evaluations: usize,
    /// Every round.
    history: Vec<RoundRecord>,
    /// The first round's solve.
    first_round: Option<RoundSolve>,
}

impl<'a> ProximalIteration<'a> {
    /// The iteration from `start` (centre and anchor at the start, weight ρ₀, floor ρ_min),
    /// with `first` taken over as its first round when it ended before its cap; a
    /// validated-feasible start is a candidate too: a trial never returns a worse point than
    /// the one it was given (a warm start from an earlier solution, a neighbour's solution).
    fn new(
        chain: &'a Chain,
        start: Vec<f64>,
        solver: &'a SolverConfig,
        integ: &'a IntegratorConfig,
        first: Option<RoundSolve>,
    ) -> Result<Self> {
        let given = first.filter(|r| {
            !solver.warm_multipliers && r.ended_before_its_cap() && r.x.len() == start.len()
        });
        solver.backend.ensure_built()?;
        solver.check_clock_floor()?;
        let gamma = solver.proximal_weight_factor;
        let (rho0, rho_min) = solver.proximal_weights();
        let mut iteration = Self {
            chain,
            solver,
            integ,
            options: ipopt_options(solver),
            bounds: chain.variable_bounds(),
            gamma,
            rho_min,
            rho_max: rho0 * gamma * gamma,
            given,
            centre: start,
            centre_beta: f64::INFINITY,
            centre_mult: None,
            rho: rho0,
            floor: rho_min,
            floor_successes: 0,
            anchor: None,
            streak: 0,
            clock_floor: solver.clock_weight_floor,
            failures_at_max: 0,
            settled_beta: f64::NAN,
            best: None,
            last: None,
            rounds: 0,
            iterations: 0,
            wall_time_s: 0.0,
            failed_evaluations: 0,
            history: Vec::new(),
            first_round: None,
        };
        let start = &iteration.centre;
        iteration.best = iteration
            .validate(start)
            .filter(|v| v.feasible)
            .map(|validation| Point {
                beta: chain.objective(start),
                x: start.clone(),
                status: SolveStatus::Start,
                validation,
                kkt_residual: None,
            });
        Ok(iteration)
    }

    /// The independent validation of `x` (`None` if the re-propagation failed).
    fn validate(&self, x: &[f64]) -> Option<Validation> {
        validate(
            self.chain,
            x,
            self.integ.validation_tol,
            self.integ.feasibility_tol,
        )
        .ok()
    }

    /// Solve one round and judge it: a successful round (IPOPT successful and β not above
    /// the centre's, or back within the stop test's tolerance of it) re-centres
    /// ([`Self::accept`]), a failed one raises the weight ([`Self::reject`]). Returns why the
    /// iteration stops, `None` to go on.
    fn step(&mut self) -> Result<Option<StopReason>> {
        let first = self.rounds == 0;
        let extrapolated = self.anchor.is_some();
        let (s, mult, from_screen) = self.solve_next_round()?;
        if first {
            self.first_round = Some(s.clone());
        }
        let beta = self.chain.objective(&s.x);
        let feasible = self.record(&s, beta, from_screen);
        // a "successful" round may jump to another basin with a higher β: not progress —
        // unless β is back within the stop test's tolerance of the centre's (a re-solve
        // that confirms the centre up to rounding)
        let settled =
            (beta - self.centre_beta).abs() <= self.solver.proximal_beta_tol * beta.abs().max(1e-6);
        let success = s.success && (beta <= self.centre_beta || settled);
        let stop = if success {
            self.accept(s, mult, beta, settled)
        } else {
            self.reject(s, mult, beta, feasible, extrapolated)
        };
        if stop.is_none() && first {
            self.relax_options();
        }
        Ok(stop)
    }

    /// The next round's solve around the centre, anchored at the extrapolated anchor (or the
    /// centre), or the screening solve taken over; with its multipliers (with
    /// `warm_multipliers`) and whether it is the screening solve.
    fn solve_next_round(&mut self) -> Result<(RoundSolve, Option<Multipliers>, bool)> {
        let anchored = self.anchor.take().unwrap_or_else(|| self.centre.clone());
        if let Some(r) = self.given.take() {
            return Ok((r, None, true));
        }
        let (s, mult) = solve_round(
            self.chain,
            (&self.centre, &anchored, self.rho, self.clock_floor),
            self.solver,
            self.integ,
            &self.options,
            self.centre_mult.clone(),
        )?;
        Ok((s, mult, false))
    }

    /// Count round `s` of objective `beta` in the totals and the history, validate its point
    /// and keep it as the best if it is validated feasible with a lower β; returns whether it
    /// is validated feasible.
    fn record(&mut self, s: &RoundSolve, beta: f64, from_screen: bool) -> bool {
        self.rounds += 1;
        self.iterations += s.iterations;
        self.wall_time_s += s.wall_time_s;
        self.failed_evaluations += s.failed_evaluations;
        let validation = self.validate(&s.x);
        let feasible = validation.as_ref().is_some_and(|v| v.feasible);
        if feasible && self.best.as_ref().is_none_or(|b| beta < b.beta) {
            self.best = Some(Point {
                x: s.x.clone(),
                beta,
                status: SolveStatus::Ipopt(s.status),
                validation: validation.clone().expect("feasible implies validated"),
                kkt_residual: Some(s.residual),
            });
        }
        self.history.push(RoundRecord {
            weight: self.rho,
            status: s.status,
            iterations: s.iterations,
            beta,
            feasible,
            hessians: s.hessians,
            clock_floor: self.clock_floor,
            from_screen,
        });
        self.last = Some((
            s.x.clone(),
            SolveStatus::Ipopt(s.status),
            validation,
            Some(s.residual),
        ));
        feasible
    }

    /// A successful round: the stop test (settled at ρ ≤ ρ_min without a clock weight floor;
    /// with one, the floor is lifted instead), the floor lowered by γ after `FLOOR_RETRY`
    /// successes at a raised floor, the extrapolated anchor at the floor, then re-centre on
    /// the round's solution and shrink the weight, `ρ ← max(ρ/γ, ρ_floor)`.
    fn accept(
        &mut self,
        s: RoundSolve,
        mult: Option<Multipliers>,
        beta: f64,
        settled: bool,
    ) -> Option<StopReason> {
        self.failures_at_max = 0;
        if settled && self.rho <= self.rho_min * (1.0 + 1e-12) {
            if self.clock_floor == 0.0 {
                self.settled_beta = beta;
                return Some(StopReason::Converged);
            }
            // the floored iteration settled: from here on the rounds solve the real
            // problem's proximal problem, and only a round of it passes the stop test
            self.clock_floor = 0.0;
        }
        let at_floor = self.rho <= self.floor * (1.0 + 1e-12);
        if at_floor && self.floor > self.rho_min * (1.0 + 1e-12) {
            // after FLOOR_RETRY successes at a raised floor — or as soon as a round there
            // confirms its centre (nothing more to gain at this weight) — try a smaller
            // weight again
            self.floor_successes += if settled { FLOOR_RETRY } else { 1 };
            if self.floor_successes >= FLOOR_RETRY {
                self.floor = (self.floor / self.gamma).max(self.rho_min);
                self.floor_successes = 0;
            }
        }
        if at_floor && self.solver.proximal_extrapolation > 0.0 {
            self.streak += 1;
            self.anchor = Some(self.extrapolated_anchor(&s.x));
        }
        self.centre_mult = mult;
        self.centre = s.x;
        self.centre_beta = beta;
        self.rho = (self.rho / self.gamma).max(self.floor);
        None
    }

    /// Accelerated proximal point: the next anchor beyond the solution `x`, along the step
    /// just taken from the centre, `x̄ = x + θ (x − x̄_c)` with `θ = min(θ_max, k/(k+3))` after
    /// k rounds at the floor, clamped to the bounds.
    fn extrapolated_anchor(&self, x: &[f64]) -> Vec<f64> {
        let k = self.streak as f64;
        let theta = self.solver.proximal_extrapolation.min(k / (k + 3.0));
        let (lo, hi) = &self.bounds;
        x.iter()
            .zip(&self.centre)
            .zip(lo.iter().zip(hi))
            .map(|((x, c), (a, b))| (x + theta * (x - c)).clamp(*a, *b))
            .collect()
    }

    /// A failed round: the quasi-Newton iteration could not settle at this weight, so the
    /// floor is raised to the next larger one, `ρ_floor ← max(ρ_floor, min(ρ γ, ρ_max))`; the
    /// centre moves only to a validated-feasible point of lower β; the weight grows,
    /// `ρ ← min(ρ γ, ρ_max)`. Two failures at ρ_max — or one that leaves the next round
    /// identical to this one — end the iteration as a solver failure.
    fn reject(
        &mut self,
        s: RoundSolve,
        mult: Option<Multipliers>,
        beta: f64,
        feasible: bool,
        extrapolated: bool,
    ) -> Option<StopReason> {
        self.streak = 0;
        self.floor_successes = 0;
        // do not go below the next larger weight until FLOOR_RETRY rounds there have
        // succeeded
        self.floor = self.floor.max((self.rho * self.gamma).min(self.rho_max));
        let moved = feasible && beta < self.centre_beta;
        if moved {
            self.centre_mult = mult;
            self.centre = s.x;
            self.centre_beta = beta;
        }
        if self.rho >= self.rho_max * (1.0 - 1e-12) {
            self.failures_at_max += 1;
            // a failed round at the largest weight that neither moved the centre nor was
            // anchored beyond it leaves the next round the same centre, anchor, weight,
            // options and multipliers: IPOPT would repeat this round bit for bit
            if self.failures_at_max >= 2 || !(moved || extrapolated) {
                return Some(StopReason::SolverFailure);
            }
        }
        self.rho = (self.rho * self.gamma).min(self.rho_max);
        None
    }

    /// After the first round: later rounds start next to a solution, so a small barrier
    /// parameter, no "acceptable" early stop (which truncates the proximal steps) and the
    /// round cap `min(round_max_iter, max_iter)`.
    fn relax_options(&mut self) {
        self.options = self
            .options
            .clone()
            .with("mu_init", OptionValue::Num(1e-6))
            .with("acceptable_iter", OptionValue::Int(0))
            .with(
                "max_iter",
                OptionValue::Int(self.solver.round_max_iter.min(self.solver.max_iter) as i32),
            );
    }

    /// The trial's outcome after the iteration stopped for `stop`: the lowest-β
    /// validated-feasible point (the last round's if none validates). The stop test speaks
    /// for the returned point only if it is, within the tolerance, the settled round's point;
    /// otherwise the rounds settled above it ([`StopReason::SettledHigher`]) or the returned
    /// point failed validation ([`StopReason::RoundCap`]).
    fn outcome(self, trial: usize, stop: StopReason) -> TrialOutcome {
        let chain = self.chain;
        let (x, status, validation, kkt_residual) = match self.best {
            Some(p) => (p.x, p.status, Some(p.validation), p.kkt_residual),
            None => self.last.expect("at least one round"),
        };
        let settled_beta = self.settled_beta;
        let converged = stop == StopReason::Converged
            && validation.as_ref().is_some_and(|v| v.feasible)
            && (chain.objective(&x) - settled_beta).abs()
                <= self.solver.proximal_beta_tol * settled_beta.abs().max(1e-6);
        let stop = match stop {
            StopReason::Converged if !converged && chain.objective(&x) < settled_beta => {
                StopReason::SettledHigher
            }
            StopReason::Converged if !converged => StopReason::RoundCap,
            other => other,
        };
        TrialOutcome {
            trial,
            status,
            converged,
            stop,
            beta: chain.objective(&x),
            class_betas: chain.class_betas(&x),
            iterations: self.iterations,
            rounds: self.rounds,
            final_weight: self.rho,
            kkt_residual,
            wall_time_s: self.wall_time_s,
            failed_evaluations: self.failed_evaluations,
            history: self.history,
            validation,
            x,
            first_round: self.first_round,
            screen: None,
        }
    }
}

/// One round's IPOPT solve (or ripopt's, per `solver.backend`): the proximal problem around
/// the centre `x̄_c` with the anchor `x̄`, weight ρ and clock weight floor κ_c, started from the
/// centre (with `warm`: from the centre's solve's multipliers, [`warm_start_options`]). Returns
/// the round's end in the chain's coordinates and, with `solver.warm_multipliers`, its
/// multipliers for the next round.
fn solve_round(
    chain: &Chain,
    (centre, anchor, rho, clock_floor): (&[f64], &[f64], f64, f64),
    solver: &SolverConfig,
    integ: &IntegratorConfig,
    options: &IpoptOptions,
    warm: Option<Multipliers>,
) -> Result<(RoundSolve, Option<Multipliers>)> {
    let mut nlp = ChainNlp::with_centre(chain, centre.to_vec(), anchor.to_vec(), rho, clock_floor);
    if solver.steering_variables == SteeringVariables::Stereographic {
        nlp = nlp.with_stereographic_steering();
    }
    let hessian_tol = solver.hessian_tol.max(integ.tol);
    nlp = match solver.hessian {
        HessianMode::FiniteDifference => nlp.with_difference_hessian(hessian_tol),
        HessianMode::Exact => nlp.with_exact_hessian(hessian_tol),
        HessianMode::LimitedMemory => nlp,
    };
    let round_options = match warm {
        Some(m) => {
            nlp = nlp.with_multipliers(m);
            warm_start_options(options)
        }
        _ => options.clone(),
    };
    // (a backend this binary lacks was refused before the first round)
    let s = match solver.backend {
        #[cfg(feature = "ripopt")]
        crate::config::Backend::Ripopt => super::ripopt::solve(&mut nlp, &round_options)?,
        _ => ipopt::solve(&mut nlp, &round_options)?,
    };
    let mult = solver.warm_multipliers.then(|| Multipliers::of(&s));
    // the residual in the solver's coordinates, everything else in the chain's
    let round = RoundSolve {
        residual: nlp.proximal_residual(&s.x),
        x: nlp.chain_point(&s.x),
        status: s.status,
        success: s.is_success(),
        iterations: s.iterations,
        wall_time_s: s.wall_time.as_secs_f64(),
        failed_evaluations: nlp.failed_evaluations,
        hessians: nlp.hessian_evaluations(),
    };
    Ok((round, mult))
}

/// Result of a multi-start.
#[derive(Debug, Clone, Serialize)]
pub struct MultiStart {
    /// Index (into `trials`) of the best validated-feasible trial (lowest β).
    pub best: Option<usize>,
    /// Every trial.
    pub trials: Vec<TrialOutcome>,
}

impl MultiStart {
    /// Pick the best feasible trial.
    pub fn from_trials(trials: Vec<TrialOutcome>) -> Self {
        let best = trials
            .iter()
            .enumerate()
            .filter(|(_, t)| t.is_feasible())
            .min_by(|a, b| a.1.beta.total_cmp(&b.1.beta).then(a.0.cmp(&b.0)))
            .map(|(i, _)| i);
        Self { best, trials }
    }
    /// The best trial, if any.
    pub fn best_trial(&self) -> Option<&TrialOutcome> {
        self.best.map(|i| &self.trials[i])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every status text of the committed solution and cell files reads back as itself.
    #[test]
    fn solve_status_keeps_its_text() {
        for text in [
            "Solve_Succeeded",
            "Maximum_Iterations_Exceeded",
            "Solved_To_Acceptable_Level",
            "Infeasible_Problem_Detected",
            "Invalid_Number_Detected",
            "Restoration_Failed",
            "start",
            "child process failed: /tmp/sailcycler: invalid type: null, expected f64",
        ] {
            let json = format!("\"{text}\"");
            let status: SolveStatus = serde_json::from_str(&json).unwrap();
            assert_eq!(status.to_string(), text);
            assert_eq!(serde_json::to_string(&status).unwrap(), json);
        }
        assert_eq!("start".parse::<SolveStatus>().unwrap(), SolveStatus::Start);
        assert!("neighbour solution".parse::<SolveStatus>().is_err());
    }
}
