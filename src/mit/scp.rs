//! Sequential convex programming (SCP) for the MIT with clarabel.
//!
//! # Subproblem
//! Around the iterate x̄ (constraints linearised with [`MitProblem::linearise`]), with the
//! step δ, impulse epigraph variables `s_i`, and ℓ1 slacks `p, q ≥ 0` (equalities) and
//! `r ≥ 0` (inequalities):
//! ```text
//! min   Σ_i s_i + μ (Σ p + Σ q + Σ r)
//! s.t.  |Δv̄_i + δΔv_i| ≤ s_i                       (second-order cones, exact)
//!       c(x̄) + J_c δ = p − q                        (mismatches, |v∞⁻| − |v∞⁺|)
//!       g(x̄) + J_g δ ≤ r                            (turning, v∞ lower bounds)
//!       |v̄∞ + δv∞| ≤ v_up                           (second-order cones, exact; only if finite)
//!       Σ (T̄_k + δT_k) ≤ T_max,  T̄_k + δT_k ≥ T_min,  t0 ∈ window   (linear, exact)
//!       |δ_j| / σ_j ≤ Δ                             (trust region, ∞-norm box)
//! ```
//! with scales `σ = 1 TU` for epochs/durations and `σ = 0.1 VU` for velocities.
//! The flyby is *not* simplified: the equality and the turning inequality of the chain
//! are linearised as they are.
//!
//! # Trust region and acceptance
//! Merit `φ(x) = Σ|Δv_i| + μ (‖c(x)‖₁ + ‖max(0, g(x))‖₁)`; predicted reduction
//! `pred = φ(x̄) − m(δ)` (m the subproblem objective), actual `ared = φ(x̄) − φ(x̄ + δ)`,
//! `ρ = ared/pred`. The step is accepted if `ρ > ETA_ACCEPT`; then `Δ ← min(2Δ, Δ_max)` if
//! `ρ > ETA_GROW` and the step reached the box (`‖δ/σ‖∞ ≥ 0.9Δ`); `Δ ← Δ/2` (step
//! rejected) if `ρ ≤ ETA_ACCEPT`, `Δ ← Δ/2` (step accepted) if `ρ < ETA_SHRINK`.
//!
//! # Second-order correction
//! The subproblem has no curvature of the constraints, so along a curved constraint surface
//! a step on the box edge leaves `c(x̄ + δ) = ½ δᵀ∇²c δ + …` of new violation, which the
//! merit charges and the next step repairs: the iteration creeps along the box with
//! ρ ≈ 0.4, neither growing nor shrinking the region. When a step's ρ is below `ETA_GROW`
//! (or its merit cannot be evaluated), the subproblem is solved once more with the constant
//! terms shifted to `c(x̄ + δ) − J_c δ` and `g(x̄ + δ) − J_g δ` (Fletcher's second-order
//! correction; same Jacobians, cones and box), and its step `δ₂` is tried in place of `δ`
//! if its merit is lower; ρ is measured against the first step's `pred`. Measured on the
//! simple 7-pair Earth–Mars chain (v∞ ≤ 8/12 km/s): 743 → 52 iterations, the same optimum
//! (benches/NLP.md).
//!
//! # Penalty update
//! An ℓ1 penalty below the constraints' multipliers makes the merit's minimum infeasible:
//! the iteration then lowers Σ|Δv| at a constant violation. Besides the stationary rule
//! below, μ is multiplied by 10 whenever the violation has not halved within
//! `penalty_window` iterations since the last halving or penalty update (while above
//! `feas_tol` and below `max_penalty`).
//!
//! # Convergence (stated criterion)
//! Converged when the current iterate has max constraint violation ≤ `feas_tol` and the
//! model predicts no further merit decrease, `pred ≤ opt_tol · max(1, φ)`, with a trust
//! radius of at least `confirm_radius` (a small `pred` found inside a smaller region is
//! re-checked once from the same point with `Δ = confirm_radius`; only if that step is
//! rejected and the region shrinks back without any accepted step is the point accepted),
//! or the trust radius fell below `min_radius` at a feasible point. If the model is stationary but the
//! iterate is infeasible, μ is multiplied by 10 (up to `max_penalty`) and the iteration
//! goes on. Otherwise the run stops at `max_iter` (not converged).

use super::{vec3, Linearisation, MitProblem};
use crate::error::{Error, Result};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::DMatrix;

/// Accept a step if ρ exceeds this.
pub const ETA_ACCEPT: f64 = 0.1;
/// Shrink the trust region (after accepting) below this ρ.
pub const ETA_SHRINK: f64 = 0.25;
/// Grow the trust region above this ρ.
pub const ETA_GROW: f64 = 0.75;

/// Excess velocities above their cap are projected to this fraction of it (strictly inside
/// the cone, so the interior-point subproblem starts from an interior-feasible point).
pub const PROJECTION_MARGIN: f64 = 0.999;

/// SCP settings.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ScpSettings {
    /// Initial penalty μ of the slacks (per unit of constraint, objective in VU).
    pub penalty: f64,
    /// Largest penalty.
    pub max_penalty: f64,
    /// Initial trust radius Δ (scaled units).
    pub radius: f64,
    /// Largest trust radius.
    pub max_radius: f64,
    /// Trust radius at which a small predicted reduction is confirmed before convergence.
    pub confirm_radius: f64,
    /// Smallest trust radius before stopping.
    pub min_radius: f64,
    /// Feasibility tolerance (max violation, AU / VU / dimensionless).
    pub feas_tol: f64,
    /// Relative tolerance on the predicted merit reduction.
    pub opt_tol: f64,
    /// Maximum SCP iterations.
    pub max_iter: usize,
    /// Iterations without the violation halving after which μ is multiplied by 10
    /// (0: never; μ then grows only at a stationary infeasible point).
    pub penalty_window: usize,
    /// Try a second-order correction when the step's ratio ρ is below `ETA_GROW`.
    pub second_order_correction: bool,
}

impl Default for ScpSettings {
    fn default() -> Self {
        Self {
            penalty: 1.0,
            max_penalty: 1e6,
            radius: 0.1,
            confirm_radius: 0.01,
            max_radius: 10.0,
            min_radius: 1e-10,
            feas_tol: 1e-10,
            opt_tol: 1e-6,
            max_iter: 3000,
            second_order_correction: true,
            penalty_window: 50,
        }
    }
}

impl ScpSettings {
    /// Check every setting before any work: an error names the field, its value and the
    /// allowed range.
    pub fn validate(&self) -> Result<()> {
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::invalid(name, v, "a finite number > 0"))
            }
        };
        positive("penalty", self.penalty)?;
        positive("max_penalty", self.max_penalty)?;
        positive("radius", self.radius)?;
        positive("max_radius", self.max_radius)?;
        positive("confirm_radius", self.confirm_radius)?;
        positive("min_radius", self.min_radius)?;
        positive("feas_tol", self.feas_tol)?;
        positive("opt_tol", self.opt_tol)?;
        if self.max_iter == 0 {
            return Err(Error::invalid("max_iter", self.max_iter, "≥ 1"));
        }
        Ok(())
    }

    /// The penalty rule of a stalled violation: at iteration `it` the violation (above
    /// `feas_tol`) has not halved within `penalty_window` iterations of iteration `since`
    /// (the last halving or penalty update), and μ is below `max_penalty`.
    fn penalty_stalled(&self, it: usize, violation: f64, since: usize, mu: f64) -> bool {
        self.penalty_window > 0
            && violation > self.feas_tol
            && it >= since + self.penalty_window
            && mu < self.max_penalty
    }
}

/// One SCP iteration, for the convergence history.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ScpIteration {
    /// Iteration number (0-based).
    pub iteration: usize,
    /// Objective Σ|Δv| at the iterate before the step \[VU\].
    pub objective: f64,
    /// Max constraint violation at that iterate.
    pub violation: f64,
    /// Trust radius used for the step.
    pub trust_radius: f64,
    /// Penalty μ used.
    pub penalty: f64,
    /// Predicted merit reduction.
    pub predicted: f64,
    /// Actual merit reduction.
    pub actual: f64,
    /// Whether the step was accepted.
    pub accepted: bool,
    /// Whether the step tried is the second-order correction of the subproblem's step.
    pub corrected: bool,
    /// clarabel status of the subproblem.
    pub subproblem_status: String,
}

impl ScpIteration {
    /// The record of iteration `it` at an iterate of `(objective, violation)` whose
    /// subproblem (trust radius and penalty `(radius, mu)`) ended with `status` and predicts
    /// the merit reduction `pred`; the step not yet tried.
    fn proposed(
        it: usize,
        (objective, violation): (f64, f64),
        (radius, mu): (f64, f64),
        pred: f64,
        status: SolverStatus,
    ) -> Self {
        Self {
            iteration: it,
            objective,
            violation,
            trust_radius: radius,
            penalty: mu,
            predicted: pred,
            actual: f64::NAN,
            accepted: false,
            corrected: false,
            subproblem_status: format!("{status:?}"),
        }
    }
}

/// SCP result.
#[derive(Debug, Clone)]
pub struct ScpResult {
    /// Final iterate.
    pub x: Vec<f64>,
    /// Objective Σ|Δv| \[VU\].
    pub objective: f64,
    /// Max constraint violation.
    pub violation: f64,
    /// Whether the convergence criterion was met.
    pub converged: bool,
    /// Reason of the stop.
    pub message: String,
    /// History.
    pub history: Vec<ScpIteration>,
}

/// Merit `φ = Σ|Δv| + μ (‖c‖₁ + ‖g⁺‖₁)`.
fn merit(p: &MitProblem, x: &[f64], mu: f64) -> Result<f64> {
    let c = p.constraints(x)?;
    let pen: f64 =
        c.eq.iter().map(|e| e.abs()).sum::<f64>() + c.ineq.iter().map(|g| g.max(0.0)).sum::<f64>();
    Ok(p.objective(x) + mu * pen)
}

/// Builder of the sparse constraint matrix of clarabel's `A z + s = b, s ∈ K`.
struct Rows {
    i: Vec<usize>,
    j: Vec<usize>,
    v: Vec<f64>,
    b: Vec<f64>,
}

impl Rows {
    fn entry(&mut self, col: usize, val: f64) {
        if val != 0.0 {
            self.i.push(self.b.len());
            self.j.push(col);
            self.v.push(val);
        }
    }
    fn end(&mut self, rhs: f64) {
        self.b.push(rhs);
    }
    fn dense_row(&mut self, m: &DMatrix<f64>, r: usize) {
        for c in 0..m.ncols() {
            self.entry(c, m[(r, c)]);
        }
    }
}

/// Solve one subproblem around `x` with the Jacobians of `lin` and the constant terms `eq`,
/// `ineq` of the linearised constraints (`lin.eq`, `lin.ineq` for the step itself; the
/// shifted terms of a second-order correction, see [`solve`]); returns
/// `(δ, model value m(δ), status)`.
fn subproblem(
    p: &MitProblem,
    x: &[f64],
    lin: &Linearisation,
    (eq, ineq): (&[f64], &[f64]),
    radius: f64,
    mu: f64,
) -> Result<(Vec<f64>, f64, SolverStatus)> {
    let nv = p.n_var();
    let ni = p.n_impulses();
    let (me, mi) = (lin.eq.len(), lin.ineq.len());
    // columns: δ (nv) | s (ni) | p (me) | q (me) | r (mi)
    let (cs, cp, cq, cr) = (nv, nv + ni, nv + ni + me, nv + ni + 2 * me);
    let nz = cr + mi;
    let mut rows = Rows {
        i: vec![],
        j: vec![],
        v: vec![],
        b: vec![],
    };
    let mut cones: Vec<SupportedConeT<f64>> = Vec::new();
    // zero cone: J δ − p + q = −c
    for (r, c) in eq.iter().enumerate() {
        rows.dense_row(&lin.jac_eq, r);
        rows.entry(cp + r, -1.0);
        rows.entry(cq + r, 1.0);
        rows.end(-c);
    }
    cones.push(SupportedConeT::ZeroConeT(me));
    // non-negative cone rows
    let mut n_nonneg = 0;
    for (r, g) in ineq.iter().enumerate() {
        rows.dense_row(&lin.jac_ineq, r);
        rows.entry(cr + r, -1.0);
        rows.end(-g);
        n_nonneg += 1;
    }
    for c in cp..nz {
        rows.entry(c, -1.0);
        rows.end(0.0);
        n_nonneg += 1;
    }
    n_nonneg += exact_linear_rows(p, x, radius, &mut rows);
    cones.push(SupportedConeT::NonnegativeConeT(n_nonneg));
    // impulse cones (s_i, Δv̄ + δΔv) ∈ SOC(4)
    for k in 0..p.n_legs() {
        for i in 0..p.n_seg {
            let col = p.impulse(k, i);
            let dv = vec3(x, col);
            rows.entry(cs + k * p.n_seg + i, -1.0);
            rows.end(0.0);
            for d in 0..3 {
                rows.entry(col + d, -1.0);
                rows.end(dv[d]);
            }
            cones.push(SupportedConeT::SecondOrderConeT(4));
        }
    }
    for (col, up) in p.speed_upper_bounds() {
        let v = vec3(x, col);
        rows.end(up);
        for d in 0..3 {
            rows.entry(col + d, -1.0);
            rows.end(v[d]);
        }
        cones.push(SupportedConeT::SecondOrderConeT(4));
    }
    let m = rows.b.len();
    let a = CscMatrix::new_from_triplets(m, nz, rows.i, rows.j, rows.v);
    let pm = CscMatrix::<f64>::zeros((nz, nz));
    let mut q = vec![0.0; nz];
    for qi in q.iter_mut().take(cp).skip(cs) {
        *qi = 1.0;
    }
    for qi in q.iter_mut().skip(cp) {
        *qi = mu;
    }
    let (z, status) = solve_conic(&pm, &q, &a, &rows.b, &cones)?;
    let model: f64 = q.iter().zip(z.iter()).map(|(a, b)| a * b).sum();
    Ok((z[..nv].to_vec(), model, status))
}

/// The rows of the constraints the subproblem keeps exactly, all in the non-negative cone:
/// the flight time `Σ (T̄_k + δT_k) ≤ T_max`, the minimum leg durations
/// `T̄_k + δT_k ≥ T_min`, the departure window `t0 ∈ [t0_min, t0_max]` and the trust-region
/// box `|δ_j| ≤ Δ σ_j`; returns their number.
fn exact_linear_rows(p: &MitProblem, x: &[f64], radius: f64, rows: &mut Rows) -> usize {
    let mut n_nonneg = 0;
    let ch = &p.chain;
    let nv = p.n_var();
    let total: f64 = (0..p.n_legs()).map(|k| x[p.duration(k)]).sum();
    for k in 0..p.n_legs() {
        rows.entry(p.duration(k), 1.0);
    }
    rows.end(ch.t_max - total);
    n_nonneg += 1;
    for k in 0..p.n_legs() {
        rows.entry(p.duration(k), -1.0);
        rows.end(x[p.duration(k)] - ch.min_leg_duration);
        n_nonneg += 1;
    }
    rows.entry(p.t0(), 1.0);
    rows.end(ch.t0_window.1 - x[p.t0()]);
    rows.entry(p.t0(), -1.0);
    rows.end(x[p.t0()] - ch.t0_window.0);
    n_nonneg += 2;
    for c in 0..nv {
        let sigma = if p.is_time(c) { 1.0 } else { 0.1 };
        rows.entry(c, 1.0);
        rows.end(radius * sigma);
        rows.entry(c, -1.0);
        rows.end(radius * sigma);
        n_nonneg += 2;
    }
    n_nonneg
}

/// Solve the conic program `min qᵀz + ½ zᵀPz  s.t.  A z + s = b, s ∈ K` with clarabel;
/// returns the primal solution z and clarabel's status.
fn solve_conic(
    pm: &CscMatrix<f64>,
    q: &[f64],
    a: &CscMatrix<f64>,
    b: &[f64],
    cones: &[SupportedConeT<f64>],
) -> Result<(Vec<f64>, SolverStatus)> {
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(200)
        .tol_gap_abs(1e-10)
        .tol_gap_rel(1e-10)
        .tol_feas(1e-10)
        .build()
        .map_err(|e| Error::invalid("clarabel settings", format!("{e:?}"), "valid settings"))?;
    let mut solver = DefaultSolver::new(pm, q, a, b, cones, settings).map_err(|e| {
        Error::invalid(
            "clarabel problem",
            format!("{e:?}"),
            "a well-formed conic problem",
        )
    })?;
    solver.solve();
    Ok((solver.solution.x.clone(), solver.solution.status))
}

/// Second-order correction of the step `δ` (Fletcher): the subproblem at `x` solved again
/// with the constant terms of the linearised constraints shifted to
/// `c(x + δ) − J_c δ` and `g(x + δ) − J_g δ`, so that the new step `δ₂` satisfies
/// `c(x + δ) + J_c (δ₂ − δ) = p − q`: the constraints' curvature along `δ`, which the linear
/// model misses, is corrected to second order. Returns `δ₂` and the merit at `x + δ₂`, or
/// `None` when the constraints cannot be evaluated at `x + δ` or the subproblem fails.
fn second_order_correction(
    p: &MitProblem,
    x: &[f64],
    lin: &Linearisation,
    step: &[f64],
    radius: f64,
    mu: f64,
) -> Result<Option<(Vec<f64>, f64)>> {
    let trial: Vec<f64> = x.iter().zip(step.iter()).map(|(a, b)| a + b).collect();
    let Ok(c) = p.constraints(&trial) else {
        return Ok(None);
    };
    let d = nalgebra::DVector::from_column_slice(step);
    let shift = |values: &[f64], jac: &DMatrix<f64>| -> Vec<f64> {
        let jd = jac * &d;
        values.iter().zip(jd.iter()).map(|(v, j)| v - j).collect()
    };
    let (eq, ineq) = (shift(&c.eq, &lin.jac_eq), shift(&c.ineq, &lin.jac_ineq));
    let (corrected, _, status) = subproblem(p, x, lin, (&eq, &ineq), radius, mu)?;
    if !matches!(status, SolverStatus::Solved | SolverStatus::AlmostSolved) {
        return Ok(None);
    }
    let moved: Vec<f64> = x.iter().zip(corrected.iter()).map(|(a, b)| a + b).collect();
    Ok(merit(p, &moved, mu)
        .ok()
        .filter(|m| m.is_finite())
        .map(|m| (corrected, m)))
}

/// Project `x` onto the exactly kept constraints so that every subproblem is feasible:
/// t0 clamped into its window, `T_k ≥ T_min`, durations scaled down to `Σ T_k ≤ T_max`
/// (when the minimum durations allow it), excess velocities scaled to `|v∞| = PROJECTION_MARGIN · v_up` where above the cap.
pub fn project(p: &MitProblem, x: &[f64]) -> Vec<f64> {
    let ch = &p.chain;
    let mut x = x.to_vec();
    x[p.t0()] = x[p.t0()].clamp(ch.t0_window.0, ch.t0_window.1);
    for k in 0..p.n_legs() {
        x[p.duration(k)] = x[p.duration(k)].max(ch.min_leg_duration);
    }
    let total: f64 = (0..p.n_legs()).map(|k| x[p.duration(k)]).sum();
    if total > ch.t_max {
        for k in 0..p.n_legs() {
            x[p.duration(k)] = (x[p.duration(k)] * ch.t_max / total).max(ch.min_leg_duration);
        }
    }
    for (col, up) in p.speed_upper_bounds() {
        let n = vec3(&x, col).norm();
        if n > up {
            for xi in &mut x[col..col + 3] {
                *xi *= if n > 0.0 {
                    PROJECTION_MARGIN * up / n
                } else {
                    0.0
                };
            }
        }
    }
    x
}

/// A step tried at the iterate x: the step δ, the trial point `x + δ`, its merit (`None`
/// if it cannot be evaluated or the subproblem failed) and whether δ is the second-order
/// correction of the subproblem's step.
struct TrialStep {
    step: Vec<f64>,
    point: Vec<f64>,
    merit: Option<f64>,
    corrected: bool,
}

impl TrialStep {
    /// The step `step` from `x`, its merit not evaluated.
    fn new(x: &[f64], step: Vec<f64>) -> Self {
        let point = x.iter().zip(step.iter()).map(|(a, b)| a + b).collect();
        Self {
            step,
            point,
            merit: None,
            corrected: false,
        }
    }
}

/// The subproblem's step `step` at `x` (merit φ, predicted reduction `pred`) with the merit
/// of its trial point; when the model predicted poorly (ratio below `ETA_GROW`, or a merit
/// that cannot be evaluated) and the settings allow, its [`second_order_correction`] takes
/// its place if the corrected point's merit is lower.
fn trial_step(
    p: &MitProblem,
    x: &[f64],
    lin: &Linearisation,
    step: Vec<f64>,
    (phi, pred): (f64, f64),
    (radius, mu): (f64, f64),
    settings: &ScpSettings,
) -> Result<TrialStep> {
    let mut tried = TrialStep::new(x, step);
    tried.merit = merit(p, &tried.point, mu).ok().filter(|pt| pt.is_finite());
    let poor_model = tried.merit.is_none_or(|pt| (phi - pt) / pred < ETA_GROW);
    if settings.second_order_correction && poor_model {
        if let Some((corrected, pc)) = second_order_correction(p, x, lin, &tried.step, radius, mu)?
        {
            if tried.merit.is_none_or(|pt| pc < pt) {
                tried = TrialStep::new(x, corrected);
                tried.merit = Some(pc);
                tried.corrected = true;
            }
        }
    }
    Ok(tried)
}

/// The step's length in the trust region's norm, `‖δ/σ‖∞` (σ = 1 TU for epochs and
/// durations, 0.1 VU for velocities).
fn scaled_norm(p: &MitProblem, step: &[f64]) -> f64 {
    step.iter()
        .enumerate()
        .map(|(c, d)| d.abs() / if p.is_time(c) { 1.0 } else { 0.1 })
        .fold(0.0, f64::max)
}

/// The trust radius after an accepted step of ratio ρ: `Δ ← min(2Δ, Δ_max)` if
/// `ρ > ETA_GROW` and the step reached the box (`‖δ/σ‖∞ ≥ 0.9Δ`), `Δ ← Δ/2` if
/// `ρ < ETA_SHRINK`, unchanged otherwise.
fn radius_after_accepted(rho: f64, step_norm: f64, radius: f64, max_radius: f64) -> f64 {
    if rho > ETA_GROW && step_norm >= 0.9 * radius {
        (2.0 * radius).min(max_radius)
    } else if rho < ETA_SHRINK {
        radius * 0.5
    } else {
        radius
    }
}

/// Run the SCP from `x0`, first [`project`]ed onto the exactly kept constraints.
pub fn solve(p: &MitProblem, x0: &[f64], settings: &ScpSettings) -> Result<ScpResult> {
    settings.validate()?;
    if x0.len() != p.n_var() {
        return Err(Error::invalid(
            "x0",
            x0.len(),
            format!("{} variables", p.n_var()),
        ));
    }
    let mut x = project(p, x0);
    let mut mu = settings.penalty;
    let mut radius = settings.radius;
    let mut history = Vec::new();
    let mut phi = merit(p, &x, mu)?;
    let mut lin = p.linearise(&x)?;
    let mut converged = false;
    let mut confirming = false;
    let mut message = format!(
        "maximum number of iterations ({}) reached",
        settings.max_iter
    );
    // (iteration, violation) at the last penalty update or halving of the violation (set
    // at iteration 0)
    let mut progress = (0, f64::INFINITY);
    for it in 0..settings.max_iter {
        let violation = p.max_violation(&x)?;
        let objective = p.objective(&x);
        if violation <= 0.5 * progress.1 {
            progress = (it, violation);
        } else if settings.penalty_stalled(it, violation, progress.0, mu) {
            // the violation has not halved in `penalty_window` iterations: the ℓ1 penalty
            // is too weak for the merit's minimum to be feasible
            mu *= 10.0;
            phi = merit(p, &x, mu)?;
            progress = (it, violation);
        }
        let (step, model, status) = subproblem(p, &x, &lin, (&lin.eq, &lin.ineq), radius, mu)?;
        let ok_status = matches!(status, SolverStatus::Solved | SolverStatus::AlmostSolved);
        let pred = phi - model;
        let mut rec =
            ScpIteration::proposed(it, (objective, violation), (radius, mu), pred, status);
        if ok_status && pred <= settings.opt_tol * phi.max(1.0) {
            history.push(rec);
            if radius < settings.confirm_radius && !confirming {
                // a small model decrease inside a small trust region proves nothing: retry
                // from the same point with the confirmation radius
                radius = settings.confirm_radius;
                confirming = true;
                continue;
            }
            if violation <= settings.feas_tol {
                converged = true;
                message = format!(
                    "converged: violation {violation:.2e} ≤ {:.0e}, predicted reduction {pred:.2e}",
                    settings.feas_tol
                );
                break;
            }
            if mu < settings.max_penalty {
                mu *= 10.0;
                phi = merit(p, &x, mu)?;
                continue;
            }
            message = format!(
                "stationary but infeasible (violation {violation:.2e}) at the largest penalty"
            );
            break;
        }
        let tried = if ok_status {
            trial_step(p, &x, &lin, step, (phi, pred), (radius, mu), settings)?
        } else {
            TrialStep::new(&x, step)
        };
        rec.corrected = tried.corrected;
        let step_norm = scaled_norm(p, &tried.step);
        let (trial, phi_trial) = (tried.point, tried.merit);
        match phi_trial {
            Some(pt) if (phi - pt) / pred > ETA_ACCEPT => {
                let rho = (phi - pt) / pred;
                rec.actual = phi - pt;
                rec.accepted = true;
                confirming = false;
                x = trial;
                lin = p.linearise(&x)?;
                phi = pt;
                radius = radius_after_accepted(rho, step_norm, radius, settings.max_radius);
            }
            other => {
                rec.actual = other.map_or(f64::NAN, |pt| phi - pt);
                radius *= 0.5;
            }
        }
        history.push(rec);
        if radius < settings.min_radius {
            let v = p.max_violation(&x)?;
            converged = v <= settings.feas_tol;
            message = format!(
                "trust radius below {:.0e} (violation {v:.2e})",
                settings.min_radius
            );
            break;
        }
    }
    let violation = p.max_violation(&x)?;
    Ok(ScpResult {
        objective: p.objective(&x),
        violation,
        converged,
        message,
        history,
        x,
    })
}
