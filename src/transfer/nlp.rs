//! The transfer NLP (docs/transfer.md): one ZOH_α sail leg from a start to a target state.
//!
//! ```text
//! minimise  T  (min_time, β = c_sail fixed)   or   β  (min_beta, T fixed)
//! s.t.      mc(y) = x_bck − x_fwd = 0                                   (6 equalities)
//!           −π/2 + 10⁻³ ≤ a_i ≤ π/2 − 10⁻³,  0 ≤ c_i ≤ 2π,  T_min ≤ T ≤ T_max,
//!           |w_j| ≤ 4 (softmax grid),  0 ≤ β ≤ β_max,  |τ| ≤ P (free phase on an orbit of period P),
//!           t_lo ≤ t_dep ≤ t_hi (free departure epoch of a body start)
//! ```
//! Decision vector
//! `y = (a_0, c_0, …, a_{n−1}, c_{n−1}, T, w_0 … w_{n−2}, β, t_dep, τ_start, τ_target)`,
//! the logits only on the softmax grid, β only for `min_beta`, `t_dep` only for a body start
//! with an epoch window, each τ only for a boundary with a free phase. The cone may be negative (`n̂·û_r = cos a ≥ 0` either way), as in
//! pykep's `zoh_ss_point2point`, so the steering direction crosses the sun line smoothly.
//!
//! The leg inputs `w = (x0, x1, t_0 … t_n, (a_i, c_i), β)` ([`LegIndex`]) are functions of
//! `y`: `t_i = T S_i(w)` (softmax grid, [`grid`]; uniform: `S_i = i/n`), `x0 = x0(τ_s)` or
//! `x0(t_dep)`, `x1 = x1(τ_t)`, `x1(T)` or `x1(t_dep + T)` ([`Boundary`]; the dynamics are
//! autonomous, so the leg's own clock starts at 0). Jacobian (`J = ∂w/∂y`):
//! ```text
//! ∂mc/∂y = ∂mc/∂w · J                   (the leg's analytic blocks, the grid's chain rule)
//! ```
//! Hessian of the Lagrangian (the objective is linear), `g = λᵀ ∂mc/∂w`, `H_w = ∇²_w(λᵀ mc)`:
//! ```text
//! ∇²_y(λᵀ mc) = Jᵀ H_w J + Σ_k g_k ∇²_y w_k
//! Σ_i g_i ∂²t_i/∂T∂w_j   = σ_j D_j,                       D_j = Σ_{i>j} g_i − Σ_i S_i g_i
//! Σ_i g_i ∂²t_i/∂w_j∂w_k = T (δ_jk σ_j D_j − σ_j σ_k (D_j + D_k))
//! Σ_d g_{x,d} ∂²x_d/∂s²  = g_x · [a; ȧ]                   (s = τ, t_dep or T of a boundary)
//! ```
//! A target met at `t_dep + T` depends on both: its curvature `g_x1 · [a; ȧ]` enters all
//! four entries of the (T, t_dep) block.

use super::boundary::{Boundary, BoundaryState};
pub use super::problem::{Objective, TimeGrid, TransferProblem};
use crate::error::Result;
use crate::leg::grid::{chain_to_grid, node_times, partial_sums, softmax};
use crate::leg::hessian::{LegHessian, LegIndex};
use crate::leg::{mismatch, LegInput, LegJacobian};
use crate::nlp::ipopt::NlpProblem;
use crate::propagate::Tolerances;
use crate::scalar::Scalar;
use nalgebra::{DMatrix, Vector6};
use std::f64::consts::{FRAC_PI_2, PI};

/// Margin of the cone bounds from ±π/2 (pykep's `zoh_ss_point2point` uses the same).
pub const CONE_MARGIN: f64 = 1e-3;
/// Bound of the free softmax logits, `|w_j| ≤ 4` (the chain's `LOGIT_BOUND`).
pub const LOGIT_BOUND: f64 = 4.0;

/// Positions of the decision variables in `y`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layout {
    /// Number of segments.
    pub n: usize,
    /// Number of free logits (0 or n − 1).
    pub logits: usize,
    /// Slot of β, if free.
    pub beta: Option<usize>,
    /// Slot of the departure epoch of a body start, if free.
    pub departure: Option<usize>,
    /// Slot of the start's phase, if free.
    pub start_phase: Option<usize>,
    /// Slot of the target's phase, if free.
    pub target_phase: Option<usize>,
    len: usize,
}

impl Layout {
    /// Cone of segment `i`.
    pub fn cone(&self, i: usize) -> usize {
        2 * i
    }
    /// Clock of segment `i`.
    pub fn clock(&self, i: usize) -> usize {
        2 * i + 1
    }
    /// The time of flight.
    pub fn tof(&self) -> usize {
        2 * self.n
    }
    /// Free logit `j < n − 1`.
    pub fn logit(&self, j: usize) -> usize {
        2 * self.n + 1 + j
    }
    /// Number of decision variables.
    pub fn len(&self) -> usize {
        self.len
    }
    /// Never empty (there is always a time of flight).
    pub fn is_empty(&self) -> bool {
        false
    }
}

/// The leg inputs of a point `y`, with the boundary derivatives needed by the chain rule.
pub struct Point {
    /// Node times `t_0 … t_n`.
    pub times: Vec<f64>,
    /// Segment shares σ.
    pub sigma: Vec<f64>,
    /// Per-segment `[cone, clock]`.
    pub controls: Vec<[f64; 2]>,
    /// Lightness number.
    pub beta: f64,
    /// Start state and its derivatives along its parameter.
    pub start: BoundaryState,
    /// Target state and its derivatives along its parameter.
    pub target: BoundaryState,
}

impl Point {
    /// The leg input of this point.
    pub fn input(&self) -> LegInput<'_, f64> {
        LegInput {
            x0: self.start.x,
            x1: self.target.x,
            times: &self.times,
            controls: &self.controls,
            beta: self.beta,
        }
    }
}

impl TransferProblem {
    /// The decision-vector layout.
    pub fn layout(&self) -> Layout {
        let n = self.shape.n_seg;
        let logits = match self.grid {
            TimeGrid::Uniform => 0,
            TimeGrid::Softmax => n - 1,
        };
        let mut len = 2 * n + 1 + logits;
        let mut slot = |free: bool| {
            free.then(|| {
                len += 1;
                len - 1
            })
        };
        let beta = slot(self.objective == Objective::MinBeta);
        let departure = slot(matches!(self.start, Boundary::Departure { .. }));
        let start_phase = slot(matches!(self.start, Boundary::Phase { .. }));
        let target_phase = slot(matches!(self.target, Boundary::Phase { .. }));
        Layout {
            n,
            logits,
            beta,
            departure,
            start_phase,
            target_phase,
            len,
        }
    }

    /// Variable bounds `(lower, upper)`.
    pub fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        let l = self.layout();
        let mut lo = vec![0.0; l.len()];
        let mut hi = vec![0.0; l.len()];
        for i in 0..l.n {
            lo[l.cone(i)] = -FRAC_PI_2 + CONE_MARGIN;
            hi[l.cone(i)] = FRAC_PI_2 - CONE_MARGIN;
            lo[l.clock(i)] = 0.0;
            hi[l.clock(i)] = 2.0 * PI;
        }
        lo[l.tof()] = self.tof_min;
        hi[l.tof()] = self.tof_max;
        for j in 0..l.logits {
            lo[l.logit(j)] = -LOGIT_BOUND;
            hi[l.logit(j)] = LOGIT_BOUND;
        }
        if let Some(b) = l.beta {
            hi[b] = self.c_sail_max;
        }
        if let (Some(s), Boundary::Departure { window, .. }) = (l.departure, &self.start) {
            lo[s] = window[0];
            hi[s] = window[1];
        }
        for (slot, b) in [(l.start_phase, &self.start), (l.target_phase, &self.target)] {
            if let (Some(s), Some(p)) = (slot, b.period()) {
                lo[s] = -p;
                hi[s] = p;
            }
        }
        (lo, hi)
    }

    /// The objective `f(y)` (linear) and the slot whose coefficient is 1.
    pub fn objective_slot(&self) -> usize {
        let l = self.layout();
        match (self.objective, l.beta) {
            (Objective::MinBeta, Some(b)) => b,
            _ => l.tof(),
        }
    }

    /// The leg inputs of `y`.
    pub fn point(&self, y: &[f64]) -> Point {
        let l = self.layout();
        let (w, times, controls, beta) = self.leg_parts(&l, y);
        let sigma = softmax(&w);
        let start = self.start.eval(self.start_argument(&l, y));
        let target = self.target.eval(self.target_argument(&l, y));
        Point {
            times,
            sigma,
            controls,
            beta,
            start,
            target,
        }
    }

    /// The leg inputs of `y` apart from the boundary states: the grid logits `w` (0 beyond
    /// the free ones), the node times `t_i = T S_i(w)`, the per-segment `[cone, clock]` and β.
    fn leg_parts<D: Scalar>(&self, l: &Layout, y: &[D]) -> (Vec<D>, Vec<D>, Vec<[D; 2]>, D) {
        let mut w = vec![D::zero(); l.n];
        w[..l.logits].copy_from_slice(&y[l.tof() + 1..l.tof() + 1 + l.logits]);
        let times = node_times(D::zero(), y[l.tof()], &w);
        let controls = (0..l.n).map(|i| [y[l.cone(i)], y[l.clock(i)]]).collect();
        let beta = l.beta.map_or(D::from(self.c_sail.unwrap_or(0.0)), |b| y[b]);
        (w, times, controls, beta)
    }

    /// The start state's parameter at `y` (0 when it has none).
    fn start_argument<D: Scalar>(&self, l: &Layout, y: &[D]) -> D {
        self.start_parameter(l).map_or(D::zero(), |s| y[s])
    }

    /// The target state's parameter at `y`: its phase, `T` or `t_dep + T` (0 when it has
    /// none).
    fn target_argument<D: Scalar>(&self, l: &Layout, y: &[D]) -> D {
        self.target_parameters(l)
            .iter()
            .fold(D::zero(), |sum, &s| sum + y[s])
    }

    /// The mismatch `mc(y)` for any scalar: the constraint map itself, with which the
    /// validation re-propagates and through which the AD checks differentiate
    /// ([`Self::mismatch_jacobian`] and [`Self::lagrangian_hessian`] are its hand-derived
    /// derivatives).
    pub fn mismatch_at<D: Scalar>(&self, y: &[D], tol: &Tolerances) -> Result<Vector6<D>> {
        let l = self.layout();
        let (_, times, controls, beta) = self.leg_parts(&l, y);
        let input = LegInput {
            x0: self.start.state(self.start_argument(&l, y)),
            x1: self.target.state(self.target_argument(&l, y)),
            times: &times,
            controls: &controls,
            beta,
        };
        mismatch(&self.shape, &input, tol)
    }

    /// The slot of the parameter of the start state, if it has one (its phase, or its
    /// free departure epoch).
    fn start_parameter(&self, l: &Layout) -> Option<usize> {
        l.start_phase.or(l.departure)
    }

    /// The slots the target state's parameter is the sum of: its phase; or, for a moving
    /// target, the time of flight and, after a free departure, the departure epoch.
    fn target_parameters(&self, l: &Layout) -> Vec<usize> {
        match (&self.target, l.target_phase) {
            (_, Some(s)) => vec![s],
            (Boundary::Moving { .. }, None) => {
                [Some(l.tof()), l.departure].into_iter().flatten().collect()
            }
            _ => Vec::new(),
        }
    }

    /// `J = ∂w/∂y` (dense, `LegIndex` rows × `Layout` columns) at `p`.
    fn input_jacobian(&self, p: &Point, y: &[f64]) -> DMatrix<f64> {
        let l = self.layout();
        let ix = LegIndex::new(l.n);
        let mut j = DMatrix::zeros(ix.len(), l.len());
        for d in 0..6 {
            if let Some(s) = self.start_parameter(&l) {
                j[(ix.x0(d), s)] = p.start.dx[d];
            }
            for s in self.target_parameters(&l) {
                j[(ix.x1(d), s)] = p.target.dx[d];
            }
        }
        let s = partial_sums(&p.sigma);
        let tof = y[l.tof()];
        for i in 0..=l.n {
            j[(ix.time(i), l.tof())] += s[i];
            for k in 0..l.logits {
                let below = if k < i { 1.0 } else { 0.0 };
                j[(ix.time(i), l.logit(k))] = tof * p.sigma[k] * (below - s[i]);
            }
        }
        for i in 0..l.n {
            j[(ix.cone(i), l.cone(i))] = 1.0;
            j[(ix.clock(i), l.clock(i))] = 1.0;
        }
        if let Some(b) = l.beta {
            j[(ix.beta(), b)] = 1.0;
        }
        j
    }

    /// `mc` and its dense Jacobian `∂mc/∂y` (row-major 6 × len) at `y`.
    pub fn mismatch_jacobian(
        &self,
        y: &[f64],
        work: &mut LegJacobian,
        tol: &Tolerances,
    ) -> Result<(Vector6<f64>, Vec<f64>)> {
        let l = self.layout();
        let p = self.point(y);
        work.evaluate(&self.shape, &p.input(), tol)?;
        let mut jac = vec![0.0; 6 * l.len()];
        let mut put = |r: usize, c: usize, v: f64| jac[r * l.len() + c] += v;
        let tof = y[l.tof()];
        let (_, d_tof, d_w) = chain_to_grid(tof, &p.sigma, &work.d_times);
        for r in 0..6 {
            for i in 0..l.n {
                put(r, l.cone(i), work.d_controls[i][(r, 0)]);
                put(r, l.clock(i), work.d_controls[i][(r, 1)]);
            }
            put(r, l.tof(), d_tof[r]);
            for (k, dw) in d_w.iter().take(l.logits).enumerate() {
                put(r, l.logit(k), dw[r]);
            }
            if let Some(b) = l.beta {
                put(r, b, work.d_beta[r]);
            }
            if let Some(s) = self.start_parameter(&l) {
                put(r, s, (work.d_x0 * p.start.dx)[r]);
            }
            for s in self.target_parameters(&l) {
                put(r, s, (work.d_x1 * p.target.dx)[r]);
            }
        }
        Ok((work.mc, jac))
    }

    /// `∇²_y(λᵀ mc)` (dense, symmetric) at `y`.
    pub fn lagrangian_hessian(
        &self,
        y: &[f64],
        lambda: &Vector6<f64>,
        work: &mut LegHessian,
        tol: &Tolerances,
    ) -> Result<DMatrix<f64>> {
        let l = self.layout();
        let ix = LegIndex::new(l.n);
        let p = self.point(y);
        work.evaluate(&self.shape, &p.input(), lambda, tol)?;
        let j = self.input_jacobian(&p, y);
        let mut h = j.transpose() * &work.hessian * &j;
        let g = &work.gradient;
        // the grid's curvature: D_j = Σ_{i>j} g_i − Σ_i S_i g_i
        if l.logits > 0 {
            let s = partial_sums(&p.sigma);
            let gt: Vec<f64> = (0..=l.n).map(|i| g[ix.time(i)]).collect();
            let gs: f64 = gt.iter().zip(&s).map(|(a, b)| a * b).sum();
            let mut dj = vec![0.0; l.n];
            let mut suffix = 0.0;
            for jj in (0..l.n).rev() {
                suffix += gt[jj + 1];
                dj[jj] = suffix - gs;
            }
            let tof = y[l.tof()];
            let sg = &p.sigma;
            for a in 0..l.logits {
                let v = sg[a] * dj[a];
                h[(l.tof(), l.logit(a))] += v;
                h[(l.logit(a), l.tof())] += v;
                for b in 0..l.logits {
                    let diag = if a == b { sg[a] * dj[a] } else { 0.0 };
                    h[(l.logit(a), l.logit(b))] += tof * (diag - sg[a] * sg[b] * (dj[a] + dj[b]));
                }
            }
        }
        // the boundaries' curvature along their parameters
        let gx0 = Vector6::from_fn(|d, _| g[ix.x0(d)]);
        let gx1 = Vector6::from_fn(|d, _| g[ix.x1(d)]);
        if let Some(s) = self.start_parameter(&l) {
            h[(s, s)] += gx0.dot(&p.start.d2x);
        }
        let target = self.target_parameters(&l);
        let curvature = gx1.dot(&p.target.d2x);
        for &a in &target {
            for &b in &target {
                h[(a, b)] += curvature;
            }
        }
        Ok(h)
    }

    /// The lower-triangle Hessian structure (dense).
    pub fn hessian_structure(&self) -> Vec<(usize, usize)> {
        let n = self.layout().len();
        (0..n).flat_map(|r| (0..=r).map(move |c| (r, c))).collect()
    }
}

/// The IPOPT adapter of a [`TransferProblem`] from one starting point.
pub struct TransferNlp<'a> {
    problem: &'a TransferProblem,
    start: Vec<f64>,
    tol: Tolerances,
    work: LegJacobian,
    hessian: LegHessian,
    cache: Option<(Vec<f64>, Vector6<f64>, Vec<f64>)>,
    /// Evaluations that failed (integrator failure, singular sail frame).
    pub failed_evaluations: usize,
}

impl<'a> TransferNlp<'a> {
    /// The NLP starting at `start`, its evaluations propagated at `integrator_tol`.
    pub fn new(problem: &'a TransferProblem, start: Vec<f64>, integrator_tol: f64) -> Self {
        Self {
            problem,
            start,
            tol: Tolerances::new(integrator_tol),
            work: LegJacobian::default(),
            hessian: LegHessian::default(),
            cache: None,
            failed_evaluations: 0,
        }
    }

    /// Constraints and Jacobian at `y`, cached on `y`.
    fn evaluate(&mut self, y: &[f64]) -> Option<&(Vec<f64>, Vector6<f64>, Vec<f64>)> {
        if self.cache.as_ref().is_none_or(|c| c.0 != y) {
            match self.problem.mismatch_jacobian(y, &mut self.work, &self.tol) {
                Ok((mc, jac)) => self.cache = Some((y.to_vec(), mc, jac)),
                Err(_) => {
                    self.failed_evaluations += 1;
                    self.cache = None;
                    return None;
                }
            }
        }
        self.cache.as_ref()
    }
}

impl NlpProblem for TransferNlp<'_> {
    fn num_variables(&self) -> usize {
        self.problem.layout().len()
    }
    fn num_constraints(&self) -> usize {
        6
    }
    fn bounds(&self, x_l: &mut [f64], x_u: &mut [f64]) {
        let (lo, hi) = self.problem.bounds();
        x_l.copy_from_slice(&lo);
        x_u.copy_from_slice(&hi);
    }
    fn constraint_bounds(&self, g_l: &mut [f64], g_u: &mut [f64]) {
        g_l.fill(0.0);
        g_u.fill(0.0);
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.start);
    }
    fn objective(&mut self, x: &[f64]) -> Option<f64> {
        Some(x[self.problem.objective_slot()])
    }
    fn objective_grad(&mut self, _x: &[f64], grad: &mut [f64]) -> bool {
        grad.fill(0.0);
        grad[self.problem.objective_slot()] = 1.0;
        true
    }
    fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> bool {
        match self.evaluate(x) {
            Some((_, mc, _)) => {
                g.copy_from_slice(mc.as_slice());
                true
            }
            None => false,
        }
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        let n = self.problem.layout().len();
        (0..6).flat_map(|r| (0..n).map(move |c| (r, c))).collect()
    }
    fn jacobian_values(&mut self, x: &[f64], vals: &mut [f64]) -> bool {
        match self.evaluate(x) {
            Some((_, _, jac)) => {
                vals.copy_from_slice(jac);
                true
            }
            None => false,
        }
    }
    fn hessian_structure(&self) -> Option<Vec<(usize, usize)>> {
        self.problem
            .exact_hessian
            .then(|| self.problem.hessian_structure())
    }
    /// `Σ_r λ_r ∇²mc_r` (the objective is linear).
    fn hessian_values(&mut self, x: &[f64], _obj: f64, lambda: &[f64], vals: &mut [f64]) -> bool {
        let lambda = Vector6::from_column_slice(lambda);
        match self
            .problem
            .lagrangian_hessian(x, &lambda, &mut self.hessian, &self.tol)
        {
            Ok(h) => {
                for (v, (r, c)) in vals.iter_mut().zip(self.problem.hessian_structure()) {
                    *v = h[(r, c)];
                }
                true
            }
            Err(_) => {
                self.failed_evaluations += 1;
                false
            }
        }
    }
}
