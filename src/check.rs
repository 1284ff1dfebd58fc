//! Gradient checks: every analytic Jacobian block against forward-mode AD (`Dual64`, one
//! direction per column, through the same generic code) and against central finite
//! differences. Used by the test-suite and by the `verify` harness.
//!
//! Errors are reported per block as the maximum absolute difference and the maximum
//! difference **relative to the block's largest reference entry** (norm-wise relative
//! error, robust to entries that are exactly zero).

use crate::dynamics::{rhs, rhs_jacobians, AccelerationSecond, SailControl, Steering};
use crate::error::Result;
use crate::leg::hessian::{LegHessian, LegIndex};
use crate::leg::{grid, mismatch, LegInput, LegJacobian, LegShape};
use crate::propagate::Tolerances;
use crate::scalar::Scalar;
use nalgebra::{SMatrix, SVector, Vector3, Vector6};
use num_dual::{Dual64, HyperDual64};

/// Pass/fail thresholds of a block check: a block passes a reference when
/// `max|analytic − ref| ≤ atol` **or** `≤ rtol · max|ref|` (an exactly-zero block, e.g. the
/// logit sensitivities of a leg with equal controls on every segment, is judged absolutely).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Thresholds {
    /// Relative threshold against AD.
    pub rtol_ad: f64,
    /// Absolute threshold against AD.
    pub atol_ad: f64,
    /// Relative threshold against FD.
    pub rtol_fd: f64,
    /// Absolute threshold against FD.
    pub atol_fd: f64,
}

impl Thresholds {
    /// Thresholds for the RHS Jacobians (exact formulas: AD agrees to rounding).
    pub const RHS: Thresholds = Thresholds {
        rtol_ad: 1e-12,
        atol_ad: 1e-14,
        rtol_fd: 1e-6,
        atol_fd: 1e-9,
    };
    /// Thresholds for the contracted second derivatives of the RHS ([`check_rhs_second`]:
    /// exact formulas, AD agrees to rounding of the larger terms; FD of the analytic first
    /// derivatives with relative step 1e-6).
    pub const RHS_SECOND: Thresholds = Thresholds {
        rtol_ad: 1e-11,
        atol_ad: 1e-13,
        rtol_fd: 1e-6,
        atol_fd: 1e-8,
    };
    /// Thresholds for propagated blocks (analytic variational vs AD through the integrator,
    /// both at tolerance 1e-13; FD with relative step 1e-5).
    pub const PROPAGATED: Thresholds = Thresholds {
        rtol_ad: 1e-6,
        atol_ad: 1e-10,
        rtol_fd: 1e-6,
        atol_fd: 1e-8,
    };
}

/// An analytic Jacobian block: name, the parameter columns it covers, its entries
/// (column-major, 6 rows).
pub type NamedBlock = (&'static str, std::ops::Range<usize>, Vec<f64>);

/// Comparison of one analytic block with its AD and FD references.
#[derive(Debug, Clone, PartialEq)]
pub struct BlockCheck {
    /// Block name, e.g. `∂mc/∂x0`.
    pub name: String,
    /// max |analytic − AD|.
    pub abs_ad: f64,
    /// max |analytic − AD| / max |AD|.
    pub rel_ad: f64,
    /// max |analytic − FD|.
    pub abs_fd: f64,
    /// max |analytic − FD| / max |FD|.
    pub rel_fd: f64,
}

impl BlockCheck {
    /// Compare the analytic block `analytic` with its AD and FD references (all three
    /// column-major, equally long).
    pub fn compare(name: &str, analytic: &[f64], ad: &[f64], fd: &[f64]) -> Self {
        let (abs_ad, rel_ad) = block_error(analytic, ad);
        let (abs_fd, rel_fd) = block_error(analytic, fd);
        BlockCheck {
            name: name.to_string(),
            abs_ad,
            rel_ad,
            abs_fd,
            rel_fd,
        }
    }

    /// Whether the block passes against AD.
    pub fn passes_ad(&self, t: &Thresholds) -> bool {
        self.abs_ad <= t.atol_ad || self.rel_ad <= t.rtol_ad
    }
    /// Whether the block passes against FD.
    pub fn passes_fd(&self, t: &Thresholds) -> bool {
        self.abs_fd <= t.atol_fd || self.rel_fd <= t.rtol_fd
    }
}

/// `(max |a − b|, max |a − b| / max |b|)` over two equally long column-major blocks.
pub fn block_error(a: &[f64], b: &[f64]) -> (f64, f64) {
    assert_eq!(a.len(), b.len());
    let abs = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    let scale = b.iter().map(|y| y.abs()).fold(0.0, f64::max);
    (abs, if scale > 0.0 { abs / scale } else { abs })
}

/// Jacobian of `g: R^n → R^m` by forward-mode AD, column-major `m × n`: one dual direction
/// per column through the same generic code; `m` is the length of `g`'s output (an
/// `SVector`, a `Vec`, …).
pub fn jacobian_ad<Y>(p: &[f64], g: impl Fn(&[Dual64]) -> Result<Y>) -> Result<Vec<f64>>
where
    for<'a> &'a Y: IntoIterator<Item = &'a Dual64>,
{
    let mut out = Vec::new();
    for k in 0..p.len() {
        let pd: Vec<Dual64> = p
            .iter()
            .enumerate()
            .map(|(i, &x)| Dual64::new(x, if i == k { 1.0 } else { 0.0 }))
            .collect();
        let y = g(&pd)?;
        out.extend((&y).into_iter().map(|d| d.eps));
    }
    Ok(out)
}

/// Jacobian of `g` by central differences with step `h·max(1, |p_k|)`, column-major (the
/// conventions of [`jacobian_ad`]).
pub fn jacobian_fd<Y>(p: &[f64], h: f64, g: impl Fn(&[f64]) -> Result<Y>) -> Result<Vec<f64>>
where
    for<'a> &'a Y: IntoIterator<Item = &'a f64>,
{
    let mut out = Vec::new();
    let mut q = p.to_vec();
    for k in 0..p.len() {
        let hk = h * p[k].abs().max(1.0);
        q[k] = p[k] + hk;
        let yp = g(&q)?;
        q[k] = p[k] - hk;
        let ym = g(&q)?;
        q[k] = p[k];
        out.extend(yp.into_iter().zip(&ym).map(|(a, b)| (a - b) / (2.0 * hk)));
    }
    Ok(out)
}

fn columns(jac: &[f64], m: usize, range: std::ops::Range<usize>) -> &[f64] {
    &jac[range.start * m..range.end * m]
}

/// The dense symmetric Hessian (row-major, `n × n`) of a scalar `g` at `p` by hyper-dual
/// numbers: `∂²g/∂p_a∂p_b` is the `ε₁ε₂` part of `g` with `p_a` seeded in `ε₁` and `p_b` in
/// `ε₂`, for `a ≥ b` (mirrored).
pub fn hessian_hyperdual(
    p: &[f64],
    g: impl Fn(&[HyperDual64]) -> Result<HyperDual64>,
) -> Result<Vec<f64>> {
    let n = p.len();
    let mut out = vec![0.0; n * n];
    for a in 0..n {
        for b in 0..=a {
            let q: Vec<HyperDual64> = p
                .iter()
                .enumerate()
                .map(|(k, &v)| HyperDual64::new(v, f64::from(k == a), f64::from(k == b), 0.0))
                .collect();
            let v = g(&q)?.eps1eps2;
            out[a * n + b] = v;
            out[b * n + a] = v;
        }
    }
    Ok(out)
}

fn check_blocks(blocks: &[NamedBlock], ad: &[f64], fd: &[f64], m: usize) -> Vec<BlockCheck> {
    blocks
        .iter()
        .map(|(name, range, analytic)| {
            BlockCheck::compare(
                name,
                analytic,
                columns(ad, m, range.clone()),
                columns(fd, m, range.clone()),
            )
        })
        .collect()
}

/// The RHS inputs as one vector `(x, cone, clock, β)` (9 entries), for AD and differences.
fn rhs_inputs(x: &Vector6<f64>, u: &SailControl<f64>) -> Vec<f64> {
    x.iter().copied().chain([u.cone, u.clock, u.beta]).collect()
}

/// The inverse of [`rhs_inputs`], in any scalar.
fn split_rhs_inputs<D: Scalar>(p: &[D]) -> (SVector<D, 6>, SailControl<D>) {
    (
        SVector::<D, 6>::from_column_slice(&p[..6]),
        SailControl {
            cone: p[6],
            clock: p[7],
            beta: p[8],
        },
    )
}

/// Check `∂f/∂x` and `∂f/∂(a, c, β)` of the sail RHS at `(x, u)`.
pub fn check_rhs(x: &Vector6<f64>, u: &SailControl<f64>) -> Result<Vec<BlockCheck>> {
    let j = rhs_jacobians(x, u)?;
    let p = rhs_inputs(x, u);
    fn g<D: Scalar>(p: &[D]) -> Result<SVector<D, 6>> {
        let (x, u) = split_rhs_inputs(p);
        rhs(&x, &u)
    }
    let ad = jacobian_ad(&p, g::<Dual64>)?;
    let fd = jacobian_fd(&p, 1e-6, g::<f64>)?;
    let blocks = [
        ("∂f/∂x", 0..6, j.dfdx().as_slice().to_vec()),
        ("∂f/∂(cone,clock,β)", 6..9, j.dfdu().as_slice().to_vec()),
    ];
    Ok(check_blocks(&blocks, &ad, &fd, 6))
}

/// Check the contracted second derivatives `ℓ·∂²v'/∂z²`, `z = (r, v, cone, clock, β)`
/// ([`AccelerationSecond::contract`] along the unit directions: the integrand of the leg
/// Hessian's second-order pass) at `(x, u)` against hyper-dual second derivatives of `ℓ·v'`
/// and against central differences of the analytic first derivatives `ℓᵀ∂v'/∂z`.
pub fn check_rhs_second(
    x: &Vector6<f64>,
    u: &SailControl<f64>,
    l: &Vector3<f64>,
) -> Result<Vec<BlockCheck>> {
    let s = Steering::new(u);
    let dirs = SMatrix::<f64, 9, 9>::identity();
    let second = AccelerationSecond::new(x, &s, &s.sail_rth_duu(), &dirs)?;
    let contracted = second.contract(l);
    // column-major 9 × 9: entry (a, b) at b·9 + a
    let analytic: Vec<f64> = (0..81).map(|k| contracted.pair(k % 9, k / 9)).collect();
    let p = rhs_inputs(x, u);
    // symmetric, so row-major is column-major
    let ad = hessian_hyperdual(&p, |q| {
        let (x, u) = split_rhs_inputs(q);
        let f = rhs(&x, &u)?;
        Ok(f[3] * l[0] + f[4] * l[1] + f[5] * l[2])
    })?;
    let gradient = |q: &[f64]| -> Result<Vec<f64>> {
        let (x, u) = split_rhs_inputs(q);
        let j = rhs_jacobians(&x, &u)?;
        let (r, v, du) = (
            j.dacc_dr.transpose() * l,
            j.dacc_dv.transpose() * l,
            j.dacc_du.transpose() * l,
        );
        Ok(r.iter().chain(v.iter()).chain(du.iter()).copied().collect())
    };
    let fd = jacobian_fd(&p, 1e-6, gradient)?;
    let blocks = [
        ("ℓ·∂²v'/∂z∂(r,v)", 0..6, analytic[..54].to_vec()),
        ("ℓ·∂²v'/∂z∂(cone,clock,β)", 6..9, analytic[54..].to_vec()),
    ];
    Ok(check_blocks(&blocks, &ad, &fd, 9))
}

/// A leg on the softmax grid: the decision-level inputs of one leg.
#[derive(Debug, Clone, PartialEq)]
pub struct GridLeg {
    /// Shape (n_seg, cut).
    pub shape: LegShape,
    /// Start state.
    pub x0: Vector6<f64>,
    /// End state.
    pub x1: Vector6<f64>,
    /// `[cone, clock]` per segment.
    pub controls: Vec<[f64; 2]>,
    /// β.
    pub beta: f64,
    /// Leg start time t_s.
    pub t_start: f64,
    /// Leg duration T.
    pub duration: f64,
    /// Softmax logits (n values; the NLP pins the last to 0).
    pub logits: Vec<f64>,
}

impl GridLeg {
    /// Its grid node times `t_0 … t_n` (softmax of the logits over `[t_s, t_s + T]`).
    pub fn times(&self) -> Vec<f64> {
        grid::node_times(self.t_start, self.duration, &self.logits)
    }

    /// The leg's input on the node times `times` (its own, [`Self::times`], or perturbed ones).
    pub fn input<'a>(&'a self, times: &'a [f64]) -> LegInput<'a, f64> {
        LegInput {
            x0: self.x0,
            x1: self.x1,
            times,
            controls: &self.controls,
            beta: self.beta,
        }
    }

    /// Flat parameter vector `[x0, x1, (cone, clock)_i, β, t_s, T, w]`.
    fn params(&self) -> Vec<f64> {
        let mut p: Vec<f64> = self.x0.iter().chain(self.x1.iter()).copied().collect();
        p.extend(self.controls.iter().flatten());
        p.push(self.beta);
        p.push(self.t_start);
        p.push(self.duration);
        p.extend(&self.logits);
        p
    }

    /// Mismatch as a function of the flat parameter vector (generic).
    fn mismatch_of<D: Scalar>(&self, p: &[D], tol: &Tolerances) -> Result<SVector<D, 6>> {
        let n = self.shape.n_seg;
        let x0 = SVector::<D, 6>::from_column_slice(&p[0..6]);
        let x1 = SVector::<D, 6>::from_column_slice(&p[6..12]);
        let controls: Vec<[D; 2]> = (0..n).map(|i| [p[12 + 2 * i], p[13 + 2 * i]]).collect();
        let k = 12 + 2 * n;
        let times = grid::node_times(p[k + 1], p[k + 2], &p[k + 3..k + 3 + n]);
        mismatch(
            &self.shape,
            &LegInput {
                x0,
                x1,
                times: &times,
                controls: &controls,
                beta: p[k],
            },
            tol,
        )
    }

    /// Analytic mismatch Jacobian, column-major over the flat parameters, with its blocks.
    pub fn analytic(&self, tol: &Tolerances) -> Result<(LegJacobian, Vec<NamedBlock>)> {
        let n = self.shape.n_seg;
        let times = self.times();
        let mut jac = LegJacobian::default();
        jac.evaluate(&self.shape, &self.input(&times), tol)?;
        let sigma = grid::softmax(&self.logits);
        // ∂mc/∂t_s = Σ_i ∂mc/∂t_i vanishes identically (autonomous dynamics, fixed x0 and x1;
        // in a chain t_s acts through the ephemerides), so it is not a block of its own.
        let (_, d_t, d_w) = grid::chain_to_grid(self.duration, &sigma, &jac.d_times);
        let k = 12 + 2 * n;
        let ctrl: Vec<f64> = jac
            .d_controls
            .iter()
            .flat_map(|m| m.as_slice().to_vec())
            .collect();
        let blocks = vec![
            ("∂mc/∂x0", 0..6, jac.d_x0.as_slice().to_vec()),
            ("∂mc/∂x1", 6..12, jac.d_x1.as_slice().to_vec()),
            ("∂mc/∂(cone,clock)", 12..k, ctrl),
            ("∂mc/∂β", k..k + 1, jac.d_beta.as_slice().to_vec()),
            ("∂mc/∂T", k + 2..k + 3, d_t.as_slice().to_vec()),
            (
                "∂mc/∂w",
                k + 3..k + 3 + n,
                d_w.iter().flat_map(|v| v.as_slice().to_vec()).collect(),
            ),
        ];
        Ok((jac, blocks))
    }

    /// Check every Jacobian block of the leg (analytic at `tol`, AD at `tol`, FD with
    /// relative step `h` at `tol_fd`).
    pub fn check(&self, tol: &Tolerances, tol_fd: &Tolerances, h: f64) -> Result<Vec<BlockCheck>> {
        let (_, blocks) = self.analytic(tol)?;
        let p = self.params();
        let ad = jacobian_ad(&p, |q: &[Dual64]| self.mismatch_of(q, tol))?;
        let fd = jacobian_fd(&p, h, |q: &[f64]| self.mismatch_of(q, tol_fd))?;
        Ok(check_blocks(&blocks, &ad, &fd, 6))
    }

    /// Check of the node-grid block alone: `∂mc/∂t_i` (analytic) vs AD/FD on the node times.
    pub fn check_node_times(&self, tol: &Tolerances, h: f64) -> Result<BlockCheck> {
        let n = self.shape.n_seg;
        let (jac, _) = self.analytic(tol)?;
        let times = self.times();
        let g = |t: &[Dual64]| {
            let lift = |v: &Vector6<f64>| v.map(Dual64::from);
            let c: Vec<[Dual64; 2]> = self
                .controls
                .iter()
                .map(|c| [c[0].into(), c[1].into()])
                .collect();
            mismatch(
                &self.shape,
                &LegInput {
                    x0: lift(&self.x0),
                    x1: lift(&self.x1),
                    times: t,
                    controls: &c,
                    beta: self.beta.into(),
                },
                tol,
            )
        };
        let gf = |t: &[f64]| mismatch(&self.shape, &self.input(t), tol);
        let ad = jacobian_ad(&times, g)?;
        let fd = jacobian_fd(&times, h, gf)?;
        let analytic: Vec<f64> = jac
            .d_times
            .iter()
            .flat_map(|v| v.as_slice().to_vec())
            .collect();
        Ok(check_blocks(&[("∂mc/∂t_i", 0..n + 1, analytic)], &ad, &fd, 6).remove(0))
    }
}

impl GridLeg {
    /// The leg inputs `w` in [`LegIndex`] order (node times rather than the grid).
    fn leg_inputs(&self) -> Vec<f64> {
        let ix = LegIndex::new(self.shape.n_seg);
        let mut w = vec![0.0; ix.len()];
        w[..6].copy_from_slice(self.x0.as_slice());
        w[6..12].copy_from_slice(self.x1.as_slice());
        for (i, t) in self.times().into_iter().enumerate() {
            w[ix.time(i)] = t;
        }
        for (i, c) in self.controls.iter().enumerate() {
            w[ix.cone(i)] = c[0];
            w[ix.clock(i)] = c[1];
        }
        w[ix.beta()] = self.beta;
        w
    }

    /// `λᵀ mc` of the leg inputs `w` ([`LegIndex`] order), generic.
    fn weighted_mismatch<D: Scalar>(
        &self,
        w: &[D],
        lambda: &Vector6<f64>,
        tol: &Tolerances,
    ) -> Result<D> {
        let n = self.shape.n_seg;
        let ix = LegIndex::new(n);
        let times: Vec<D> = (0..=n).map(|i| w[ix.time(i)]).collect();
        let controls: Vec<[D; 2]> = (0..n).map(|i| [w[ix.cone(i)], w[ix.clock(i)]]).collect();
        let mc = mismatch(
            &self.shape,
            &LegInput {
                x0: SVector::<D, 6>::from_column_slice(&w[0..6]),
                x1: SVector::<D, 6>::from_column_slice(&w[6..12]),
                times: &times,
                controls: &controls,
                beta: w[ix.beta()],
            },
            tol,
        )?;
        Ok((0..6).map(|d| mc[d] * lambda[d]).sum())
    }

    /// `λᵀ ∂mc/∂w` from the analytic Jacobian ([`LegJacobian`]) at the leg inputs `w`.
    fn weighted_gradient(
        &self,
        w: &[f64],
        lambda: &Vector6<f64>,
        tol: &Tolerances,
    ) -> Result<Vec<f64>> {
        let n = self.shape.n_seg;
        let ix = LegIndex::new(n);
        let times: Vec<f64> = (0..=n).map(|i| w[ix.time(i)]).collect();
        let controls: Vec<[f64; 2]> = (0..n).map(|i| [w[ix.cone(i)], w[ix.clock(i)]]).collect();
        let inp = LegInput {
            x0: Vector6::from_column_slice(&w[0..6]),
            x1: Vector6::from_column_slice(&w[6..12]),
            times: &times,
            controls: &controls,
            beta: w[ix.beta()],
        };
        let mut jac = LegJacobian::default();
        jac.evaluate(&self.shape, &inp, tol)?;
        let mut g = vec![0.0; ix.len()];
        for d in 0..6 {
            g[ix.x0(d)] = lambda.dot(&jac.d_x0.column(d));
            g[ix.x1(d)] = lambda.dot(&jac.d_x1.column(d));
        }
        for (i, dt) in jac.d_times.iter().enumerate() {
            g[ix.time(i)] = lambda.dot(dt);
        }
        for (i, dc) in jac.d_controls.iter().enumerate() {
            g[ix.cone(i)] = lambda.dot(&dc.column(0));
            g[ix.clock(i)] = lambda.dot(&dc.column(1));
        }
        g[ix.beta()] = lambda.dot(&jac.d_beta);
        Ok(g)
    }

    /// The exact second-order leg sensitivities ([`crate::leg::hessian`], at `tol`) vs
    /// hyper-dual second derivatives of the generic mismatch (at `tol`) and vs central
    /// differences (relative step `h`) of the analytic Jacobian, λ random (seeded): one block
    /// per group of rows (states, node times, controls, β) over all columns; also the
    /// gradient `λᵀ ∂mc/∂w` against the analytic Jacobian.
    pub fn check_hessian(&self, tol: &Tolerances, h: f64, seed: u64) -> Result<Vec<BlockCheck>> {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let lambda = Vector6::from_fn(|_, _| rng.random_range(-1.0..1.0));
        let n = self.shape.n_seg;
        let ix = LegIndex::new(n);
        let p = ix.len();
        let w = self.leg_inputs();
        let times = self.times();
        let mut lh = LegHessian::default();
        lh.evaluate(&self.shape, &self.input(&times), &lambda, tol)?;
        let ad = hessian_hyperdual(&w, |wh| self.weighted_mismatch(wh, &lambda, tol))?;
        let mut fd = vec![0.0; p * p];
        let mut q = w.clone();
        for b in 0..p {
            let step = h * w[b].abs().max(1.0);
            q[b] = w[b] + step;
            let gp = self.weighted_gradient(&q, &lambda, tol)?;
            q[b] = w[b] - step;
            let gm = self.weighted_gradient(&q, &lambda, tol)?;
            q[b] = w[b];
            for a in 0..p {
                fd[a * p + b] = (gp[a] - gm[a]) / (2.0 * step);
            }
        }
        let exact: Vec<f64> = (0..p * p).map(|k| lh.hessian[(k / p, k % p)]).collect();
        let rows = |r: std::ops::Range<usize>, m: &[f64]| -> Vec<f64> {
            m[r.start * p..r.end * p].to_vec()
        };
        let mut out: Vec<BlockCheck> = [
            ("leg ∇²(λᵀmc) rows x0, x1", 0..12),
            ("leg ∇²(λᵀmc) rows t_i", ix.time(0)..ix.time(n) + 1),
            (
                "leg ∇²(λᵀmc) rows (cone, clock)",
                ix.cone(0)..ix.clock(n - 1) + 1,
            ),
            ("leg ∇²(λᵀmc) row β", ix.beta()..ix.beta() + 1),
        ]
        .into_iter()
        .map(|(name, r)| {
            BlockCheck::compare(
                name,
                &rows(r.clone(), &exact),
                &rows(r.clone(), &ad),
                &rows(r, &fd),
            )
        })
        .collect();
        let gradient = self.weighted_gradient(&w, &lambda, tol)?;
        let ad_gradient = jacobian_ad(&w, |q: &[Dual64]| {
            self.weighted_mismatch(q, &lambda, tol).map(|v| [v])
        })?;
        out.push(BlockCheck::compare(
            "leg λᵀ∂mc/∂w (second-order pass)",
            &lh.gradient,
            &ad_gradient,
            &gradient,
        ));
        Ok(out)
    }
}

impl GridLeg {
    /// The benchmark leg of the leg benchmarks: μ = 1, β = 0.05, x0 = [1, 0, 0, 0, 1, 0],
    /// x1 = [−1.3, 0.6, 0.02, −0.3, −0.75, 0.01], 10 segments with cone 0.6 and clock 1.2 rad,
    /// uniform grid over [0, 5] TU, cut 0.5.
    pub fn benchmark() -> Self {
        let n = 10;
        GridLeg {
            shape: LegShape { n_seg: n, cut: 0.5 },
            x0: Vector6::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0),
            x1: Vector6::new(-1.3, 0.6, 0.02, -0.3, -0.75, 0.01),
            controls: vec![[0.6, 1.2]; n],
            beta: 0.05,
            t_start: 0.0,
            duration: 5.0,
            logits: vec![0.0; n],
        }
    }

    /// A random, physically sensible leg (seeded): start on a mildly eccentric, inclined
    /// orbit near 1 AU, random controls, β ∈ [0, 0.1], duration 1–6 TU, random logits,
    /// random cut, and an end state obtained by propagating the start with other controls
    /// (so the mismatch is O(0.1), not O(1)).
    pub fn random(seed: u64, n_seg: usize) -> Result<Self> {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let r: f64 = rng.random_range(0.7..1.5);
        let th: f64 = rng.random_range(0.0..std::f64::consts::TAU);
        let vc = (1.0 / r).sqrt() * rng.random_range(0.9..1.1);
        let inc: f64 = rng.random_range(-0.2..0.2);
        let x0 = Vector6::new(
            r * th.cos(),
            r * th.sin(),
            0.0,
            -vc * th.sin() * inc.cos(),
            vc * th.cos() * inc.cos(),
            vc * inc.sin() + rng.random_range(-0.05..0.05),
        );
        let controls: Vec<[f64; 2]> = (0..n_seg)
            .map(|_| [rng.random_range(0.0..1.5), rng.random_range(-3.1..3.1)])
            .collect();
        let beta = rng.random_range(0.0..0.1);
        let duration = rng.random_range(1.0..6.0);
        let logits: Vec<f64> = (0..n_seg).map(|_| rng.random_range(-0.7..0.7)).collect();
        let cut = [0.0, 0.3, 0.5, 0.7, 1.0][rng.random_range(0..5)];
        let t_start = rng.random_range(-3.0..3.0);
        let other: Vec<[f64; 2]> = controls.iter().map(|c| [c[0] * 0.8, c[1] + 0.3]).collect();
        let times = grid::node_times(t_start, duration, &logits);
        let inp = LegInput {
            x0,
            x1: x0,
            times: &times,
            controls: &other,
            beta,
        };
        let full = LegShape { n_seg, cut: 1.0 };
        // with cut = 1 and x1 = x0: mc = x0 − x_fwd(t_n)
        let x1 = x0 - mismatch(&full, &inp, &Tolerances::new(1e-12))?;
        Ok(GridLeg {
            shape: LegShape::new(n_seg, cut)?,
            x0,
            x1,
            controls,
            beta,
            t_start,
            duration,
            logits,
        })
    }
}

/// Check the whole-NLP constraint Jacobian of a chain at `x` (analytic sparse Jacobian,
/// scattered to dense, vs AD and FD of the generic constraint function), one block per
/// variable group. With separate sails the β block splits into `β_out` and `β_in` (each
/// sail's column: the mismatch of its class's legs and its epigraph row), plus the epigraph
/// variable `s` of the `max` objective.
pub fn check_chain(chain: &crate::chain::Chain, x: &[f64], h: f64) -> Result<Vec<BlockCheck>> {
    let l = chain.layout();
    let m = chain.rows().len();
    let n = l.len();
    let structure = chain.jacobian_structure();
    let mut vals = vec![0.0; structure.len()];
    let mut work = Vec::new();
    chain.jacobian_values(x, &mut vals, &mut work)?;
    let mut dense = vec![0.0; m * n]; // column-major
    for (&(r, c), v) in structure.iter().zip(&vals) {
        dense[c * m + r] += v;
    }
    let tol = chain.tol;
    let ad = jacobian_ad(x, |q| chain.constraints(q, &tol))?;
    let fd = jacobian_fd(x, h, |q| chain.constraints(q, &tol))?;
    use crate::chain::layout::SailClass;
    let mut groups: Vec<(&str, Vec<usize>)> = match chain.sails {
        crate::chain::Sails::Single => vec![("NLP ∂g/∂β", vec![l.beta()])],
        crate::chain::Sails::PerClass(_) => vec![
            ("NLP ∂g/∂β_out", vec![l.sail(SailClass::Outbound)]),
            ("NLP ∂g/∂β_in", vec![l.sail(SailClass::Inbound)]),
        ],
    };
    groups.extend(l.epigraph().map(|s| ("NLP ∂g/∂s (epigraph)", vec![s])));
    groups.push(("NLP ∂g/∂t0", vec![l.t0()]));
    let legs = 0..chain.n_legs();
    let segs = 0..chain.shape.n_seg;
    groups.push((
        "NLP ∂g/∂(cone,clock)",
        legs.clone()
            .flat_map(|k| {
                segs.clone()
                    .flat_map(move |i| [l.cone(k, i), l.clock(k, i)])
            })
            .collect(),
    ));
    groups.push(("NLP ∂g/∂T_k", legs.clone().map(|k| l.duration(k)).collect()));
    groups.push((
        "NLP ∂g/∂w",
        legs.clone()
            .flat_map(|k| (0..chain.shape.n_seg - 1).map(move |i| l.logit(k, i)))
            .collect(),
    ));
    let ends: Vec<usize> = legs
        .clone()
        .flat_map(|k| [l.v_out(k), l.v_in(k + 1)])
        .collect();
    groups.push(("NLP ∂g/∂v∞", ends.clone()));
    groups.push((
        "NLP ∂g/∂d̂",
        ends.iter().flat_map(|&s| [s + 1, s + 2, s + 3]).collect(),
    ));
    Ok(groups
        .into_iter()
        .map(|(name, cols)| {
            let pick = |j: &[f64]| {
                cols.iter()
                    .flat_map(|&c| j[c * m..(c + 1) * m].to_vec())
                    .collect::<Vec<f64>>()
            };
            BlockCheck::compare(name, &pick(&dense), &pick(&ad), &pick(&fd))
        })
        .collect())
}

/// Thresholds of the Hessian of the Lagrangian: the coloured central differences of the
/// analytic Jacobian (step 1e-5 s_j, integrator at its tolerance) vs hyper-dual second
/// derivatives (exact for the discretised constraints) and vs plain column-by-column central
/// differences of `Jᵀλ` (the same differences without the colouring).
pub const HESSIAN: Thresholds = Thresholds {
    rtol_ad: 1e-6,
    atol_ad: 1e-9,
    rtol_fd: 1e-6,
    atol_fd: 1e-9,
};

/// Thresholds of the second-order leg sensitivities ([`GridLeg::check_hessian`]):
/// hyper-dual numbers differentiate the state-only propagation, the second-order pass the
/// variational one (other step sequences), so they agree to the integration error (~1e-10
/// relative measured at tolerance 1e-12); central differences of the analytic Jacobian to
/// ~1e-8.
pub const LEG_HESSIAN: Thresholds = Thresholds {
    rtol_ad: 1e-8,
    atol_ad: 1e-10,
    rtol_fd: 1e-6,
    atol_fd: 1e-8,
};

/// Thresholds of the exact Hessian of the Lagrangian ([`crate::chain::hessian`]) against the
/// same references: hyper-dual numbers differentiate the state-only propagation, the exact
/// Hessian the variational one, so they agree to the integration error.
pub const EXACT_HESSIAN: Thresholds = Thresholds {
    rtol_ad: 1e-8,
    atol_ad: 1e-10,
    rtol_fd: 1e-6,
    atol_fd: 1e-9,
};

/// The thresholds of a [`check_chain_hessian`] block: [`EXACT_HESSIAN`] for the exact Hessian's
/// blocks (named `exact …`), [`HESSIAN`] for the coloured ones.
pub fn chain_hessian_thresholds(block: &BlockCheck) -> Thresholds {
    if block.name.starts_with("exact") {
        EXACT_HESSIAN
    } else {
        HESSIAN
    }
}

/// Both Hessians of `λᵀ g` — the coloured finite-difference one ([`crate::nlp::hessian`],
/// blocks named `coloured …`) and the exact one ([`crate::chain::hessian`], `exact …`) — vs
/// hyper-dual second derivatives of the generic constraints and vs uncoloured central
/// differences, one block per constraint family (λ random on that family, zero elsewhere):
/// leg mismatches, flyby rows (with the closing flyby of a periodic closure), direction norms, and the linear rows (total time, epigraph:
/// their Hessian is zero, and the coloured one must be too). Every pair of variables is
/// compared, so an entry missing from the structure shows as an error too. Dense n × n: for
/// small chains.
pub fn check_chain_hessian(
    chain: &crate::chain::Chain,
    x: &[f64],
    seed: u64,
) -> Result<Vec<BlockCheck>> {
    use crate::chain::hessian::ChainHessian;
    use crate::nlp::hessian::ColouredHessian;
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let rows = chain.rows();
    let n = chain.layout().len();
    let scales = crate::nlp::problem::variable_scales(chain);
    let mut hessian = ColouredHessian::new(chain, &scales, chain.tol.rtol);
    let mut exact_hessian = ChainHessian::new(chain, chain.tol.rtol);
    let hessian_structure = chain.hessian_structure();
    assert_eq!(hessian.structure(), &hessian_structure[..]);
    assert_eq!(exact_hessian.structure(), &hessian_structure[..]);
    let structure = chain.jacobian_structure();
    let mismatch: Vec<usize> = (0..chain.n_legs())
        .flat_map(|k| {
            let first = rows.mismatch(k);
            first..first + 6
        })
        .collect();
    let mut flyby: Vec<usize> = rows
        .flyby_nodes
        .iter()
        .flat_map(|&j| [rows.flyby_equality(j), rows.flyby_inequality(j)])
        .collect();
    if rows.closing_flyby {
        flyby.extend([rows.closing_equality(), rows.closing_inequality()]);
    }
    let norms: Vec<usize> = (0..chain.n_legs())
        .flat_map(|j| [rows.norm_out(j), rows.norm_in(j + 1)])
        .collect();
    let linear: Vec<usize> = (rows.total_time()..rows.len()).collect();
    let mut out = Vec::new();
    for (name, family) in [
        ("NLP ∇²(λᵀ mc)", mismatch),
        ("NLP ∇²(λᵀ flyby)", flyby),
        ("NLP ∇²(λᵀ |d̂|²)", norms),
        ("NLP ∇²(λᵀ linear rows)", linear),
    ] {
        if family.is_empty() {
            continue;
        }
        let mut lambda = vec![0.0; rows.len()];
        for &r in &family {
            lambda[r] = rng.random_range(-1.0..1.0);
        }
        let dense = |structure: &[(usize, usize)], values: Vec<f64>| {
            let mut m = vec![0.0; n * n];
            for (&(i, j), v) in structure.iter().zip(values) {
                m[i * n + j] = v;
                m[j * n + i] = v;
            }
            m
        };
        let coloured = dense(
            &hessian_structure,
            hessian.values(x, &lambda, &mut Vec::new())?,
        );
        let exact = dense(&hessian_structure, exact_hessian.values(x, &lambda)?);
        let ad = hessian_hyperdual(x, |xh| {
            let g = chain.constraints(xh, &chain.tol)?;
            Ok(g.iter()
                .zip(&lambda)
                .fold(HyperDual64::from(0.0), |acc, (g, &l)| acc + *g * l))
        })?;
        let gradient = |q: &[f64]| -> Result<Vec<f64>> {
            let mut vals = vec![0.0; structure.len()];
            chain.jacobian_values(q, &mut vals, &mut Vec::new())?;
            let mut g = vec![0.0; n];
            for (&(r, c), v) in structure.iter().zip(&vals) {
                g[c] += lambda[r] * v;
            }
            Ok(g)
        };
        let mut fd = vec![0.0; n * n];
        let mut q = x.to_vec();
        for j in 0..n {
            let h = 1e-5 * scales[j];
            q[j] = x[j] + h;
            let gp = gradient(&q)?;
            q[j] = x[j] - h;
            let gm = gradient(&q)?;
            q[j] = x[j];
            for i in 0..n {
                fd[i * n + j] = (gp[i] - gm[i]) / (2.0 * h);
            }
        }
        for (method, values) in [("coloured", &coloured), ("exact", &exact)] {
            let (abs_ad, rel_ad) = block_error(values, &ad);
            let (abs_fd, rel_fd) = block_error(values, &fd);
            out.push(BlockCheck {
                name: format!("{method} {name}"),
                abs_ad,
                rel_ad,
                abs_fd,
                rel_fd,
            });
        }
    }
    Ok(out)
}

/// A seeded random point inside the bounds of a chain (β ∈ [0.01, 0.1] — each sail's, and
/// the epigraph variable —, cone ∈ [0.1, 1.4], durations 70–95 % of T_max/N, speeds 0.01–0.2
/// VU, random non-unit directions), for Jacobian checks.
pub fn random_chain_point(chain: &crate::chain::Chain, seed: u64) -> Vec<f64> {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let l = chain.layout();
    let mut x = vec![0.0; l.len()];
    x[l.beta()] = rng.random_range(0.01..0.1);
    x[l.t0()] = rng.random_range(0.0..5.0);
    for k in 0..chain.n_legs() {
        for i in 0..chain.shape.n_seg {
            x[l.cone(k, i)] = rng.random_range(0.1..1.4);
            x[l.clock(k, i)] = rng.random_range(-3.0..3.0);
        }
        x[l.duration(k)] = chain.t_max / chain.n_legs() as f64 * rng.random_range(0.7..0.95);
        for i in 0..chain.shape.n_seg - 1 {
            x[l.logit(k, i)] = rng.random_range(-0.5..0.5);
        }
        for s in [l.v_out(k), l.v_in(k + 1)] {
            x[s] = rng.random_range(0.01..0.2);
            for d in 1..4 {
                x[s + d] = rng.random_range(-1.0..1.0);
            }
        }
    }
    // the slots after slot 0 (inbound sail, epigraph) are drawn last: a single sail's point
    // is unchanged
    for s in l.sail_slots().into_iter().skip(1).chain(l.epigraph()) {
        x[s] = rng.random_range(0.01..0.1);
    }
    x
}

/// The stereographic steering map at `(p, q)` ([`crate::nlp::steering`]): the hand-derived
/// `M = ∂(a, c)/∂(p, q)` of [`SegmentMap`](crate::nlp::steering::SegmentMap) against AD and
/// central differences of [`to_angles`](crate::nlp::steering::to_angles), and its second
/// derivatives `∂²a/∂y²`, `∂²c/∂y²` against hyper-dual numbers through the same map and
/// against central differences of `M`. Blocks: `∂(a,c)/∂(p,q)`, `∂²a/∂(p,q)²`,
/// `∂²c/∂(p,q)²` (the 2 × 2 second-derivative matrices row-major).
pub fn check_stereographic_map(p: f64, q: f64, h: f64) -> Result<Vec<BlockCheck>> {
    use crate::nlp::steering::{to_angles, SegmentMap};
    let y = [p, q];
    let m = SegmentMap::at(p, q);
    // the clock is continuous on a neighbourhood of (p, q) off the negative q axis; unwrap it
    // around its value at (p, q) for the differences
    let c0 = to_angles(p, q).1;
    let unwrap =
        |c: f64| c - 2.0 * std::f64::consts::PI * ((c - c0) / (2.0 * std::f64::consts::PI)).round();
    let ad = jacobian_ad(&y, |v| {
        let (a, c) = to_angles(v[0], v[1]);
        Ok(vec![a, c])
    })?;
    let fd = jacobian_fd(&y, h, |v| {
        let (a, c) = to_angles(v[0], v[1]);
        Ok(vec![a, unwrap(c)])
    })?;
    // column-major 2 × 2: [∂a/∂p, ∂c/∂p, ∂a/∂q, ∂c/∂q]
    let analytic = [
        m.jacobian[0][0],
        m.jacobian[1][0],
        m.jacobian[0][1],
        m.jacobian[1][1],
    ];
    let mut checks = vec![BlockCheck::compare("∂(a,c)/∂(p,q)", &analytic, &ad, &fd)];
    let fd_m = jacobian_fd(&y, h, |v| {
        let j = SegmentMap::at(v[0], v[1]).jacobian;
        Ok(vec![j[0][0], j[0][1], j[1][0], j[1][1]])
    })?;
    for (component, name, second) in [
        (0, "∂²a/∂(p,q)²", m.cone_second),
        (1, "∂²c/∂(p,q)²", m.clock_second),
    ] {
        let hd = hessian_hyperdual(&y, |v| {
            let (a, c) = to_angles(v[0], v[1]);
            Ok(if component == 0 { a } else { c })
        })?;
        // fd_m column k (direction y_k) holds ∂M/∂y_k row-major: entry (component, j) at 2·component + j
        let fd_second: Vec<f64> = (0..2)
            .flat_map(|i| (0..2).map(move |j| (i, j)))
            .map(|(i, j)| fd_m[j * 4 + 2 * component + i])
            .collect();
        let analytic = [second[0], second[1], second[1], second[2]];
        checks.push(BlockCheck::compare(name, &analytic, &hd, &fd_second));
    }
    Ok(checks)
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::DualNum;

    #[test]
    fn jacobians_of_a_known_map() {
        // g(x, y) = (x y, x², sin y): J = [[y, x], [2x, 0], [0, cos y]], column-major
        let p = [1.5, -0.7];
        let exact = [p[1], 2.0 * p[0], 0.0, p[0], 0.0, p[1].cos()];
        let ad = jacobian_ad(&p, |q| Ok(vec![q[0] * q[1], q[0] * q[0], q[1].sin()])).unwrap();
        let fd = jacobian_fd(&p, 1e-6, |q| Ok(vec![q[0] * q[1], q[0] * q[0], q[1].sin()])).unwrap();
        for k in 0..6 {
            assert!((ad[k] - exact[k]).abs() < 1e-15, "AD entry {k}");
            assert!((fd[k] - exact[k]).abs() < 1e-9, "FD entry {k}");
        }
    }
}
