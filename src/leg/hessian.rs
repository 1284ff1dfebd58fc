//! Second-order sensitivities of the ZOH_α leg: the Hessian of `λᵀ mc` with respect to the
//! leg inputs, exactly (up to round-off) for the discretised propagation (docs/nlp.md#the-exact-hessian).
//!
//! The leg inputs are `w = (x0, x1, t_0 … t_n, (a_i, c_i)_i, β)` ([`LegIndex`]). Each
//! segment is the flow of an autonomous ODE over its signed duration `τ_i`,
//! `x_end = G_i(x_start, a_i, c_i, β, τ_i)` with `τ_i = t_{i+1} − t_i` forward and
//! `t_i − t_{i+1}` backward. A half-leg is a composition of these maps; for the composition
//! `x_fwd = G_{n_f−1} ∘ … ∘ G_0` and a linear terminal function `μ_{n_f}·x_fwd`:
//! ```text
//! ∇²_w (μ·x_fwd) = Σ_i W_iᵀ K_i W_i,    K_i = μ_{i+1} · ∇²G_i      (10 × 10 in y_i = (x, a, c, β, τ))
//! μ_i = μ_{i+1} Φ_i,                    W_i = ∂y_i/∂w = [S_i; e_{a_i}; e_{c_i}; e_β; e_{t_end} − e_{t_start}]
//! S_{i+1} = Φ_i S_i + Ψ_i [e_{a_i}; e_{c_i}; e_β] + f_i(x_{i+1}) (e_{t_end} − e_{t_start}),   S_0 = ∂x0/∂w
//! ```
//! (the second derivatives of `y_i(w)` beyond `S_i` are carried by the earlier segments'
//! terms). With `mc = x_bck − x_fwd` the forward half has `μ_{n_f} = −λ` and the backward
//! half `+λ`. The blocks of `K_i`:
//!
//! * `(x, u) × (x, u)`, `u = (a, c, β)`: `μ · T`, `T_ab = ∂²x_end/∂y_a∂y_b`, without `T`:
//!   a variational pass per segment gives `Φ`, `Ψ` (and so the adjoints `μ`), then
//!   [`propagate_adjoint_second_order`] integrates the adjoint `λ(t)`, `λ(t_start) = Φᵀ μ`,
//!   with the quadratures `μ·T_ab = ∫ λ·f_zz[Y_a, Y_b] dt` (`Y_a` column `a` of `[Φ Ψ]`
//!   extended by the unit control direction, `f_zz` the hand-derived second derivatives of
//!   the acceleration contracted with `λ_v`, [`crate::dynamics::ContractedSecond`]). Both
//!   passes take the step sequence of the `f64` Jacobian pass; `μ · T` agrees with the
//!   forward-mode derivative of the discrete map to the integration error
//!   (`tests/leg_hessian.rs`);
//! * `τ × (x, u)`: `μ · (∂f/∂x(x_end) [Φ Ψ] + [0 ∂f/∂u(x_end)])`, since `∂G/∂τ = f(G)`;
//! * `τ × τ`: `μ · ∂f/∂x(x_end) f(x_end)`.
//!
//! The gradient `λᵀ ∂mc/∂w = λᵀ (S_bck − S_fwd)` comes out of the same pass.

use super::{LegInput, LegShape};
use crate::dynamics::{rhs_jacobians, SailControl};
use crate::error::Result;
use crate::propagate::{
    pair_index, propagate_adjoint_second_order, propagate_variational, Tolerances,
    SECOND_ORDER_PAIRS,
};
use nalgebra::{DMatrix, Matrix6, Matrix6x3, SMatrix, SVector, Vector6};

/// Positions of the leg inputs in `w` for `n` segments:
/// `x0` 0–5, `x1` 6–11, `t_i` 12 + i, `a_i` 13 + n + 2i, `c_i` 14 + n + 2i, `β` 13 + 3n.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegIndex {
    n: usize,
}

impl LegIndex {
    /// The layout for `n` segments.
    pub fn new(n: usize) -> Self {
        Self { n }
    }
    /// Number of leg inputs `3n + 14`.
    pub fn len(&self) -> usize {
        3 * self.n + 14
    }
    /// Never empty (`n ≥ 1`); for clippy's `len_without_is_empty`.
    pub fn is_empty(&self) -> bool {
        false
    }
    /// Component `d` of the start state.
    pub fn x0(&self, d: usize) -> usize {
        d
    }
    /// Component `d` of the end state.
    pub fn x1(&self, d: usize) -> usize {
        6 + d
    }
    /// Node time `t_i`, `i = 0 … n`.
    pub fn time(&self, i: usize) -> usize {
        12 + i
    }
    /// Cone angle of segment `i`.
    pub fn cone(&self, i: usize) -> usize {
        13 + self.n + 2 * i
    }
    /// Clock angle of segment `i`.
    pub fn clock(&self, i: usize) -> usize {
        14 + self.n + 2 * i
    }
    /// The lightness number.
    pub fn beta(&self) -> usize {
        13 + 3 * self.n
    }
}

/// `λᵀ mc`, its gradient and its Hessian with respect to the leg inputs. Reusable:
/// [`LegHessian::evaluate`] overwrites it and allocates only when the leg shape grows.
#[derive(Debug, Clone)]
pub struct LegHessian {
    /// `mc = x_bck − x_fwd`.
    pub mc: Vector6<f64>,
    /// `λᵀ ∂mc/∂w` ([`LegIndex`] order).
    pub gradient: Vec<f64>,
    /// `∇²_w (λᵀ mc)`, dense and symmetric.
    pub hessian: DMatrix<f64>,
    /// Right-hand-side evaluations (the variational and the contracted second-order pass of
    /// every segment) of the last evaluation.
    pub evaluations: usize,
    // per segment: the start state and first step of its propagation, Φ, Ψ, the state
    // reached and the contracted second derivatives μ_{i+1}·T_{mj}, T_{mj} = ∂²x_end/∂y_m∂y_j
    // (entry pair_index(m, j))
    start: Vec<Vector6<f64>>,
    first_step: Vec<f64>,
    phi: Vec<Matrix6<f64>>,
    psi: Vec<Matrix6x3<f64>>,
    reached: Vec<Vector6<f64>>,
    second: Vec<SVector<f64, SECOND_ORDER_PAIRS>>,
    mu_end: Vec<Vector6<f64>>,
    sens: DMatrix<f64>,
    active: Vec<usize>,
    is_active: Vec<bool>,
    w_cols: Vec<SVector<f64, 10>>,
    kw_cols: Vec<SVector<f64, 10>>,
}

impl Default for LegHessian {
    fn default() -> Self {
        Self {
            mc: Vector6::zeros(),
            gradient: Vec::new(),
            hessian: DMatrix::zeros(0, 0),
            evaluations: 0,
            start: Vec::new(),
            first_step: Vec::new(),
            phi: Vec::new(),
            psi: Vec::new(),
            reached: Vec::new(),
            second: Vec::new(),
            mu_end: Vec::new(),
            sens: DMatrix::zeros(6, 0),
            active: Vec::new(),
            is_active: Vec::new(),
            w_cols: Vec::new(),
            kw_cols: Vec::new(),
        }
    }
}

impl LegHessian {
    /// Evaluate `mc`, `λᵀ ∂mc/∂w` and `∇²_w(λᵀ mc)` at `inp`, the segments propagated with
    /// tolerance `tol` (the step-size hints follow [`super::LegJacobian::evaluate`], so the
    /// real parts are the ones of the analytic Jacobian pass).
    pub fn evaluate(
        &mut self,
        shape: &LegShape,
        inp: &LegInput<f64>,
        lambda: &Vector6<f64>,
        tol: &Tolerances,
    ) -> Result<()> {
        inp.check(shape)?;
        let n = shape.n_seg;
        let nf = shape.n_fwd();
        let ix = LegIndex::new(n);
        let p = ix.len();
        self.start.resize(n, Vector6::zeros());
        self.first_step.resize(n, 0.0);
        self.phi.resize(n, Matrix6::zeros());
        self.psi.resize(n, Matrix6x3::zeros());
        self.reached.resize(n, Vector6::zeros());
        self.second.resize(n, SVector::zeros());
        self.gradient.clear();
        self.gradient.resize(p, 0.0);
        if self.hessian.nrows() != p {
            self.hessian = DMatrix::zeros(p, p);
            self.sens = DMatrix::zeros(6, p);
        }
        self.hessian.fill(0.0);
        self.evaluations = 0;

        // the variational propagations: forward half from x0, backward half from x1
        let mut x = inp.x0;
        let mut hint = None;
        for i in 0..nf {
            hint = Some(self.propagate(inp, i, true, &x, tol, hint)?);
            x = self.reached[i];
        }
        let x_fwd = x;
        let mut x = inp.x1;
        let mut hint = None;
        for i in (nf..n).rev() {
            hint = Some(self.propagate(inp, i, false, &x, tol, hint)?);
            x = self.reached[i];
        }
        let x_bck = x;
        self.mc = x_bck - x_fwd;

        // forward half: adjoints μ_{i+1} from the match point back, then the sum over
        // segments with the sensitivities S_i built from x0 forward
        let mut mu_end = std::mem::take(&mut self.mu_end);
        mu_end.clear();
        mu_end.resize(n, Vector6::zeros());
        let mut mu = -lambda;
        for (m, phi) in mu_end[..nf].iter_mut().zip(&self.phi[..nf]).rev() {
            *m = mu;
            mu = phi.transpose() * mu;
        }
        let mut mu = *lambda;
        for (m, phi) in mu_end[nf..].iter_mut().zip(&self.phi[nf..]) {
            *m = mu;
            mu = phi.transpose() * mu;
        }
        // the contracted second-order pass of every segment, from its start with its first step
        for (i, mu) in mu_end.iter().enumerate() {
            let (t_a, t_b) = inp.span(i, i < nf);
            let lambda_start = self.phi[i].transpose() * mu;
            let (q, stats) = propagate_adjoint_second_order(
                &self.start[i],
                &inp.control(i),
                &lambda_start,
                t_a,
                t_b,
                tol,
                Some(self.first_step[i]),
            )?;
            self.evaluations += stats.evaluations;
            self.second[i] = q;
        }
        self.half(inp, &ix, 0..nf, true, &mu_end, lambda)?;
        self.half(inp, &ix, (nf..n).rev(), false, &mu_end, lambda)?;
        self.mu_end = mu_end;
        // symmetrise (the two triangles agree to round-off)
        for a in 0..p {
            for b in 0..a {
                let v = 0.5 * (self.hessian[(a, b)] + self.hessian[(b, a)]);
                self.hessian[(a, b)] = v;
                self.hessian[(b, a)] = v;
            }
        }
        Ok(())
    }

    /// Mark column `col` of `w` as touched by the current half-leg.
    fn activate(&mut self, col: usize) {
        if !self.is_active[col] {
            self.is_active[col] = true;
            self.active.push(col);
        }
    }

    /// One variational propagation of segment `i` from `x` (forward or backward); stores the
    /// start, the first step, `Φ`, `Ψ` and the reached state, returns the proposed next step.
    fn propagate(
        &mut self,
        inp: &LegInput<f64>,
        i: usize,
        forward: bool,
        x: &Vector6<f64>,
        tol: &Tolerances,
        hint: Option<f64>,
    ) -> Result<f64> {
        let (t_a, t_b) = inp.span(i, forward);
        let first_step = hint.unwrap_or((t_b - t_a).abs());
        let (y, stats) =
            propagate_variational(x, &inp.control(i), t_a, t_b, tol, Some(first_step))?;
        self.evaluations += stats.evaluations;
        self.start[i] = *x;
        self.first_step[i] = first_step;
        self.reached[i] = y.column(0).into_owned();
        self.phi[i] = y.fixed_view::<6, 6>(0, 1).into_owned();
        self.psi[i] = y.fixed_view::<6, 3>(0, 7).into_owned();
        Ok(stats.h_next)
    }

    /// Add `Σ_i W_iᵀ K_i W_i` of one half-leg (segments in propagation order) and its part
    /// `∓ λᵀ S_match` of the gradient (− forward, + backward).
    fn half(
        &mut self,
        inp: &LegInput<f64>,
        ix: &LegIndex,
        segments: impl Iterator<Item = usize>,
        forward: bool,
        mu_end: &[Vector6<f64>],
        lambda: &Vector6<f64>,
    ) -> Result<()> {
        // mc = x_bck − x_fwd
        let sign = if forward { -1.0 } else { 1.0 };
        // only the columns a half has touched so far are non-zero in S and W
        self.sens.fill(0.0);
        self.active.clear();
        self.is_active.clear();
        self.is_active.resize(ix.len(), false);
        for d in 0..6 {
            let col = if forward { ix.x0(d) } else { ix.x1(d) };
            self.sens[(d, col)] = 1.0;
            self.activate(col);
        }
        for i in segments {
            let (start, end) = if forward { (i, i + 1) } else { (i + 1, i) };
            for col in [
                ix.cone(i),
                ix.clock(i),
                ix.beta(),
                ix.time(start),
                ix.time(end),
            ] {
                self.activate(col);
            }
            let mu = mu_end[i];
            let x_end = self.reached[i];
            let u: SailControl<f64> = inp.control(i);
            let j = rhs_jacobians(&x_end, &u)?;
            let (dfdx, dfdu) = (j.dfdx(), j.dfdu());
            // K (10 × 10): y = (x 0–5, a 6, c 7, β 8, τ 9)
            let mut k = SMatrix::<f64, 10, 10>::zeros();
            let mu_t = &self.second[i];
            for m in 0..9 {
                for jj in 0..9 {
                    k[(jj, m)] = mu_t[pair_index(m, jj)];
                }
            }
            let mut cols = SMatrix::<f64, 6, 9>::zeros();
            cols.fixed_view_mut::<6, 6>(0, 0).copy_from(&self.phi[i]);
            cols.fixed_view_mut::<6, 3>(0, 6).copy_from(&self.psi[i]);
            let mut dtau = dfdx * cols;
            for m in 0..3 {
                let mut c = dtau.column_mut(6 + m);
                c += dfdu.column(m);
            }
            let k_tau = dtau.transpose() * mu;
            for m in 0..9 {
                k[(9, m)] = k_tau[m];
                k[(m, 9)] = k_tau[m];
            }
            k[(9, 9)] = mu.dot(&(dfdx * j.f));
            // the active columns of W and of K W; H += Wᵀ K W on them
            self.w_cols.clear();
            self.kw_cols.clear();
            for &col in &self.active {
                let mut w = SVector::<f64, 10>::zeros();
                w.fixed_rows_mut::<6>(0).copy_from(&self.sens.column(col));
                w[6] = f64::from(col == ix.cone(i));
                w[7] = f64::from(col == ix.clock(i));
                w[8] = f64::from(col == ix.beta());
                w[9] = f64::from(col == ix.time(end)) - f64::from(col == ix.time(start));
                self.kw_cols.push(k * w);
                self.w_cols.push(w);
            }
            for (a, &ca) in self.active.iter().enumerate() {
                for (b, &cb) in self.active.iter().enumerate() {
                    self.hessian[(ca, cb)] += self.w_cols[a].dot(&self.kw_cols[b]);
                }
            }
            // S_end = Φ S + Ψ [e_a; e_c; e_β] + f(x_end) (e_t_end − e_t_start)
            let phi = self.phi[i];
            for &col in &self.active {
                let next = phi * self.sens.column(col);
                self.sens.set_column(col, &next);
            }
            for (m, col) in [ix.cone(i), ix.clock(i), ix.beta()].into_iter().enumerate() {
                for r in 0..6 {
                    self.sens[(r, col)] += self.psi[i][(r, m)];
                }
            }
            for r in 0..6 {
                self.sens[(r, ix.time(end))] += j.f[r];
                self.sens[(r, ix.time(start))] -= j.f[r];
            }
        }
        // gradient: sign · λᵀ S at the match point
        for (g, col) in self.gradient.iter_mut().zip(self.sens.column_iter()) {
            *g += sign * lambda.dot(&col);
        }
        Ok(())
    }
}
