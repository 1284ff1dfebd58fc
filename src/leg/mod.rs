//! The ZOH_α leg: forward–backward shooting with piecewise-constant sail steering (docs/leg.md).
//!
//! A leg from node time `t_0` to `t_n` has `n` segments with constant `(a_i, c_i)` on
//! `[t_i, t_{i+1}]` and the global β. With `n_fwd = floor(α_cut n)`:
//! ```text
//! x_fwd = F_{n_fwd−1} ∘ … ∘ F_0 (x0)          (forward from x0 at t_0 to t_{n_fwd})
//! x_bck = B_{n_fwd} ∘ … ∘ B_{n−1} (x1)         (backward from x1 at t_n to t_{n_fwd})
//! mc    = x_bck − x_fwd                        (6 mismatch constraints)
//! ```
//! Jacobians (Φ_i, Ψ_i the STM and control sensitivities of segment i along the direction it
//! is propagated; `M_i = Φ_{n_fwd−1}⋯Φ_i` forward, `N_i = Φ^b_{n_fwd}⋯Φ^b_{i−1}` backward;
//! `f_i(x)` the RHS with the controls of segment i):
//! ```text
//! ∂mc/∂x0 = −M_0,   ∂mc/∂x1 = N_n
//! ∂mc/∂u_i = −M_{i+1} Ψ_i (i < n_fwd),   N_i Ψ^b_i (i ≥ n_fwd),   ∂mc/∂β = Σ_i ∂mc/∂β_i
//! ∂mc/∂t_i = −M_i (f_{i−1} − f_i)(x_i)   (0 < i < n_fwd)
//!          =  N_i (f_i − f_{i−1})(x_i)    (n_fwd < i < n)
//! ∂mc/∂t_0 = M_0 f_0(x0),   ∂mc/∂t_n = −N_n f_{n−1}(x1),
//! ∂mc/∂t_{n_fwd} = f_{n_fwd}(x_bck) − f_{n_fwd−1}(x_fwd)     (terms present when the side has segments)
//! ```
//! The node-time sensitivities feed the softmax grid's chain rule ([`grid::chain_to_grid`]).

pub mod grid;
pub mod hessian;

use crate::dynamics::{rhs, SailControl};
use crate::error::{Error, Result};
use crate::propagate::{
    propagate_segment_hinted, propagate_segment_stm, sample_segment, Tolerances,
};
use crate::scalar::Scalar;
use nalgebra::{Matrix6, Matrix6x2, SVector, Vector6};

/// Structure of a leg: number of segments and the cut parameter α_cut.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegShape {
    /// Number of ZOH segments `n ≥ 1`.
    pub n_seg: usize,
    /// Cut parameter α_cut ∈ [0, 1]: `n_fwd = floor(α_cut n)`.
    pub cut: f64,
}

impl LegShape {
    /// A validated leg shape.
    pub fn new(n_seg: usize, cut: f64) -> Result<Self> {
        if n_seg == 0 {
            return Err(Error::invalid("n_seg", n_seg, "an integer ≥ 1"));
        }
        if !(0.0..=1.0).contains(&cut) {
            return Err(Error::invalid("cut", cut, "0 ≤ cut ≤ 1"));
        }
        Ok(Self { n_seg, cut })
    }
    /// Number of forward segments `floor(α_cut n)`.
    pub fn n_fwd(&self) -> usize {
        ((self.cut * self.n_seg as f64 + 1e-12).floor() as usize).min(self.n_seg)
    }
}

/// The inputs of one leg evaluation.
#[derive(Debug, Clone, Copy)]
pub struct LegInput<'a, D> {
    /// Start boundary state at `t_0`.
    pub x0: SVector<D, 6>,
    /// End boundary state at `t_n`.
    pub x1: SVector<D, 6>,
    /// Grid node times `t_0 … t_n` (n + 1 values, non-decreasing).
    pub times: &'a [D],
    /// Per-segment `\[cone, clock\]` (n values) \[rad\].
    pub controls: &'a [[D; 2]],
    /// Global lightness number β.
    pub beta: D,
}

impl<D: Scalar> LegInput<'_, D> {
    fn check(&self, shape: &LegShape) -> Result<()> {
        if self.controls.len() != shape.n_seg || self.times.len() != shape.n_seg + 1 {
            return Err(Error::invalid(
                "leg input",
                format!(
                    "{} controls, {} node times",
                    self.controls.len(),
                    self.times.len()
                ),
                format!(
                    "{} controls and {} node times for n_seg = {}",
                    shape.n_seg,
                    shape.n_seg + 1,
                    shape.n_seg
                ),
            ));
        }
        Ok(())
    }
    /// Times `(t_a, t_b)` of segment `i` in the direction of propagation.
    fn span(&self, i: usize, forward: bool) -> (D, D) {
        if forward {
            (self.times[i], self.times[i + 1])
        } else {
            (self.times[i + 1], self.times[i])
        }
    }

    /// Propagate `x` through `segments` in that order, forward (t_i → t_{i+1}) or backward,
    /// each segment's proposed next step serving as the first step of the following one; the
    /// first segment tries its whole length as its first step.
    fn propagate_through(
        &self,
        mut x: SVector<D, 6>,
        segments: impl Iterator<Item = usize>,
        forward: bool,
        tol: &Tolerances,
    ) -> Result<SVector<D, 6>> {
        let mut hint = None;
        for i in segments {
            let (t_a, t_b) = self.span(i, forward);
            let hint_or_whole = hint.or(Some((t_b - t_a).re().abs()));
            let (y, h) =
                propagate_segment_hinted(&x, &self.control(i), t_a, t_b, tol, hint_or_whole)?;
            x = y;
            hint = Some(h);
        }
        Ok(x)
    }

    fn control(&self, i: usize) -> SailControl<D> {
        SailControl {
            cone: self.controls[i][0],
            clock: self.controls[i][1],
            beta: self.beta,
        }
    }
}

/// Mismatch `mc = x_bck − x_fwd` of a leg, generic over [`Scalar`] (no STM).
pub fn mismatch<D: Scalar>(
    shape: &LegShape,
    inp: &LegInput<D>,
    tol: &Tolerances,
) -> Result<SVector<D, 6>> {
    inp.check(shape)?;
    let nf = shape.n_fwd();
    let xf = inp.propagate_through(inp.x0, 0..nf, true, tol)?;
    let xb = inp.propagate_through(inp.x1, (nf..shape.n_seg).rev(), false, tol)?;
    Ok(xb - xf)
}

/// The mismatch and all its analytic Jacobian blocks. Reusable: [`LegJacobian::evaluate`]
/// overwrites it in place, so repeated evaluations do not allocate.
#[derive(Debug, Clone, Default)]
pub struct LegJacobian {
    /// `mc = x_bck − x_fwd`.
    pub mc: Vector6<f64>,
    /// `∂mc/∂x0`.
    pub d_x0: Matrix6<f64>,
    /// `∂mc/∂x1`.
    pub d_x1: Matrix6<f64>,
    /// `∂mc/∂(cone_i, clock_i)` per segment.
    pub d_controls: Vec<Matrix6x2<f64>>,
    /// `∂mc/∂β`.
    pub d_beta: Vector6<f64>,
    /// `∂mc/∂t_i` per grid node (n + 1).
    pub d_times: Vec<Vector6<f64>>,
    /// Forward-propagated state at the match point.
    pub x_fwd: Vector6<f64>,
    /// Backward-propagated state at the match point.
    pub x_bck: Vector6<f64>,
    /// Total right-hand-side evaluations of the last evaluation.
    pub evaluations: usize,
    // workspace: per-segment STMs/sensitivities and node states
    phi: Vec<Matrix6<f64>>,
    psi: Vec<nalgebra::Matrix6x3<f64>>,
    nodes: Vec<Vector6<f64>>,
}

impl LegJacobian {
    /// Propagate segment `i` with its STM and sensitivities, forward from node `i` to node
    /// `i + 1` or backward from node `i + 1` to node `i`, store `Φ_i`, `Ψ_i` and the reached
    /// node state, and return the integrator's proposed next step. Without a `hint` (the
    /// first segment of a half) the first trial step is the whole segment.
    fn propagate_segment(
        &mut self,
        inp: &LegInput<f64>,
        i: usize,
        forward: bool,
        tol: &Tolerances,
        hint: Option<f64>,
    ) -> Result<f64> {
        let (from, to) = if forward { (i, i + 1) } else { (i + 1, i) };
        let (t_a, t_b) = inp.span(i, forward);
        let hint = hint.or(Some((t_b - t_a).abs()));
        let s = propagate_segment_stm(&self.nodes[from], &inp.control(i), t_a, t_b, tol, hint)?;
        self.phi[i] = s.phi;
        self.psi[i] = s.psi;
        self.nodes[to] = s.x;
        self.evaluations += s.stats.evaluations;
        Ok(s.stats.h_next)
    }

    /// Evaluate `mc` and every Jacobian block of the leg.
    pub fn evaluate(
        &mut self,
        shape: &LegShape,
        inp: &LegInput<f64>,
        tol: &Tolerances,
    ) -> Result<()> {
        inp.check(shape)?;
        let n = shape.n_seg;
        let nf = shape.n_fwd();
        self.d_controls.resize(n, Matrix6x2::zeros());
        self.d_times.clear();
        self.d_times.resize(n + 1, Vector6::zeros());
        self.phi.resize(n, Matrix6::zeros());
        self.psi.resize(n, nalgebra::Matrix6x3::zeros());
        self.nodes.resize(n + 1, Vector6::zeros());
        self.d_beta = Vector6::zeros();
        self.evaluations = 0;
        // forward half, then the backward half (nodes nf..=n hold the backward arc's states)
        self.nodes[0] = inp.x0;
        let mut hint = None;
        for i in 0..nf {
            hint = Some(self.propagate_segment(inp, i, true, tol, hint)?);
        }
        self.x_fwd = self.nodes[nf];
        self.nodes[n] = inp.x1;
        let mut hint = None;
        for i in (nf..n).rev() {
            hint = Some(self.propagate_segment(inp, i, false, tol, hint)?);
        }
        self.x_bck = if nf < n { self.nodes[nf] } else { inp.x1 };
        self.mc = self.x_bck - self.x_fwd;

        let f_at = |i: usize, x: &Vector6<f64>| rhs(x, &inp.control(i));

        // forward sensitivities, accumulated from the match point back to t_0
        let mut m = Matrix6::<f64>::identity();
        if nf > 0 {
            self.d_times[nf] -= f_at(nf - 1, &self.x_fwd)?;
        }
        for i in (0..nf).rev() {
            // here m = M_{i+1}
            let mpsi = m * self.psi[i];
            self.d_controls[i] = -mpsi.fixed_columns::<2>(0);
            self.d_beta -= mpsi.column(2);
            if i + 1 < nf {
                let x = self.nodes[i + 1];
                self.d_times[i + 1] -= m * (f_at(i, &x)? - f_at(i + 1, &x)?);
            }
            m *= self.phi[i];
        }
        self.d_x0 = -m;
        if nf > 0 {
            self.d_times[0] += m * f_at(0, &inp.x0)?;
        }
        // backward sensitivities, accumulated from the match point forward to t_n
        let mut nmat = Matrix6::<f64>::identity();
        if nf < n {
            self.d_times[nf] += f_at(nf, &self.x_bck)?;
        }
        for i in nf..n {
            // here nmat = N_i
            if i > nf {
                let x = self.nodes[i];
                self.d_times[i] += nmat * (f_at(i, &x)? - f_at(i - 1, &x)?);
            }
            let npsi = nmat * self.psi[i];
            self.d_controls[i] = npsi.fixed_columns::<2>(0).into_owned();
            self.d_beta += npsi.column(2);
            nmat *= self.phi[i];
        }
        self.d_x1 = nmat;
        if nf < n {
            self.d_times[n] -= nmat * f_at(n - 1, &inp.x1)?;
        }
        Ok(())
    }
}

impl LegInput<'_, f64> {
    /// `(t, x)` samples (`per_segment` per segment) through `segments` in that order,
    /// starting with `start`, forward or backward.
    fn sample_through(
        &self,
        start: (f64, Vector6<f64>),
        segments: impl Iterator<Item = usize>,
        forward: bool,
        per_segment: usize,
        tol: &Tolerances,
    ) -> Result<Arc> {
        let mut arc = vec![start];
        for i in segments {
            let (t_a, t_b) = self.span(i, forward);
            let x = arc.last().expect("starts non-empty").1;
            let pts = sample_segment(&x, &self.control(i), t_a, t_b, per_segment, tol)?;
            arc.extend(pts.into_iter().skip(1));
        }
        Ok(arc)
    }
}

/// A sampled trajectory arc: `(t, x)` in increasing time.
pub type Arc = Vec<(f64, Vector6<f64>)>;

/// Densely sampled trajectory of a leg for plotting: the forward arc (from `t_0`) and the
/// backward arc (from `t_n`), each as `(t, x)` in increasing time. `per_segment` samples
/// per segment.
pub fn sample(
    shape: &LegShape,
    inp: &LegInput<f64>,
    per_segment: usize,
    tol: &Tolerances,
) -> Result<(Arc, Arc)> {
    inp.check(shape)?;
    let nf = shape.n_fwd();
    let n = shape.n_seg;
    let fwd = inp.sample_through((inp.times[0], inp.x0), 0..nf, true, per_segment, tol)?;
    let mut bck = inp.sample_through(
        (inp.times[n], inp.x1),
        (nf..n).rev(),
        false,
        per_segment,
        tol,
    )?;
    bck.reverse();
    Ok((fwd, bck))
}
