//! Propagation of one ZOH sail segment (constant cone, clock, β), with or without
//! its variational equations.
//!
//! The augmented state is the 6×10 matrix `Y = [x | Φ | Ψ]` with `Φ = ∂x(t)/∂x(t_a)` and
//! `Ψ = ∂x(t)/∂(a, c, β)`:
//! ```text
//! x' = f(x, u),   Φ' = (∂f/∂x) Φ,   Ψ' = (∂f/∂x) Ψ + ∂f/∂u,   Φ(t_a) = I, Ψ(t_a) = 0
//! ```
//! With `∂f/∂x = [[0, I], [G, H]]` (G = ∂v'/∂r, H = ∂v'/∂v) the product is done blockwise:
//! the top half of `(∂f/∂x) M` is the bottom half of `M`, the bottom half is
//! `G M_top + H M_bottom`.
//!
//! [`propagate_adjoint_second_order`] adds an adjoint and the contractions `μ·∂²x(t_b)/∂w_a∂w_b`,
//! `w = (x(t_a), a, c, β)`, of the second-order sensitivities with a weight `μ` on the end
//! state, in one `f64` pass with the steps of `[x | Φ | Ψ]` alone.

use super::dop853::{integrate, IntegrationStats, Leading, Tolerances};
use crate::dynamics::{
    steered_rhs, steered_rhs_jacobians, AccelerationSecond, RhsJacobians, SailControl, Steering,
};
use crate::error::Result;
use crate::scalar::Scalar;
use nalgebra::{Matrix3, Matrix6, Matrix6x3, SMatrix, SVector, Vector3, Vector6};

/// Result of a segment propagation with sensitivities.
#[derive(Debug, Clone, Copy)]
pub struct SegmentStm {
    /// Final state `x(t_b)`.
    pub x: Vector6<f64>,
    /// State transition matrix `∂x(t_b)/∂x(t_a)`.
    pub phi: Matrix6<f64>,
    /// Control sensitivities `∂x(t_b)/∂(a, c, β)`.
    pub psi: Matrix6x3<f64>,
    /// Integrator counters.
    pub stats: IntegrationStats,
}

/// Propagate `x` from `t_a` to `t_b` (either direction) under constant controls `u`.
/// Generic over [`Scalar`]: with dual numbers this differentiates the discrete map.
pub fn propagate_segment<D: Scalar>(
    x: &SVector<D, 6>,
    u: &SailControl<D>,
    t_a: D,
    t_b: D,
    tol: &Tolerances,
) -> Result<SVector<D, 6>> {
    Ok(propagate_segment_hinted(x, u, t_a, t_b, tol, None)?.0)
}

/// [`propagate_segment`] with an optional first step `h_hint`; also returns the step the
/// controller proposes next (a hint for the following segment).
pub fn propagate_segment_hinted<D: Scalar>(
    x: &SVector<D, 6>,
    u: &SailControl<D>,
    t_a: D,
    t_b: D,
    tol: &Tolerances,
    h_hint: Option<f64>,
) -> Result<(SVector<D, 6>, f64)> {
    let s = Steering::new(u);
    let (y, stats) = integrate(
        |y: &SVector<D, 6>, out: &mut SVector<D, 6>| {
            *out = steered_rhs(y, &s)?;
            Ok(())
        },
        *x,
        t_a,
        t_b,
        tol,
        h_hint,
    )?;
    Ok((y, stats.h_next))
}

/// Propagate the state, its STM and its control sensitivities over one segment (`f64`).
/// `h_hint` is an optional first step (e.g. `stats.h_next` of the previous segment).
pub fn propagate_segment_stm(
    x: &Vector6<f64>,
    u: &SailControl<f64>,
    t_a: f64,
    t_b: f64,
    tol: &Tolerances,
    h_hint: Option<f64>,
) -> Result<SegmentStm> {
    let (y, stats) = propagate_variational(x, u, t_a, t_b, tol, h_hint)?;
    Ok(SegmentStm {
        x: y.column(0).into_owned(),
        phi: y.fixed_view::<6, 6>(0, 1).into_owned(),
        psi: y.fixed_view::<6, 3>(0, 7).into_owned(),
        stats,
    })
}

/// The augmented state `Y = [x | Φ | Ψ]` at `t_b`, generic over [`Scalar`]. With dual
/// numbers seeded on `x(t_a)` and `u` it differentiates the discrete variational map, i.e.
/// gives the second derivatives `∂Φ/∂(x, u)`, `∂Ψ/∂(x, u)` of the segment flow (the step
/// sequence is chosen on real parts, so it is the one of the `f64` propagation).
pub fn propagate_variational<D: Scalar>(
    x: &SVector<D, 6>,
    u: &SailControl<D>,
    t_a: f64,
    t_b: f64,
    tol: &Tolerances,
    h_hint: Option<f64>,
) -> Result<(SMatrix<D, 6, 10>, IntegrationStats)> {
    let s = Steering::new(u);
    integrate(
        |y: &SMatrix<D, 6, 10>, out: &mut SMatrix<D, 6, 10>| variational_rhs(y, &s, out),
        variational_start(x),
        D::from(t_a),
        D::from(t_b),
        tol,
        h_hint,
    )
}

/// `Y' = [f | (∂f/∂x) Φ | (∂f/∂x) Ψ + ∂f/∂u]`, written into `out`: column by column, the top
/// half of `(∂f/∂x) m` is the bottom half of `m`, its bottom half `G m_top + H m_bottom`.
fn variational_rhs<D: Scalar>(
    y: &SMatrix<D, 6, 10>,
    s: &Steering<D>,
    out: &mut SMatrix<D, 6, 10>,
) -> Result<()> {
    let x: SVector<D, 6> = y.fixed_columns::<1>(0).into_owned();
    first_order_columns(&steered_rhs_jacobians(&x, s)?, y, out);
    Ok(())
}

/// `[x | I | 0]`: the start of a variational propagation (columns after the STM zero).
fn variational_start<D: Scalar, const K: usize>(x: &SVector<D, 6>) -> SMatrix<D, 6, K> {
    let mut y0 = SMatrix::<D, 6, K>::from_element(D::from(0.0));
    y0.set_column(0, x);
    for i in 0..6 {
        y0[(i, 1 + i)] = D::from(1.0);
    }
    y0
}

/// Columns 0–9 of `Y' = [f | (∂f/∂x) Φ | (∂f/∂x) Ψ + ∂f/∂u]` written into `out` (`Y`'s
/// columns 1–9 are `[Φ Ψ]`; further columns of `out` are left alone).
fn first_order_columns<D: Scalar, const K: usize>(
    j: &RhsJacobians<D>,
    y: &SMatrix<D, 6, K>,
    out: &mut SMatrix<D, 6, K>,
) {
    out.set_column(0, &j.f);
    for c in 1..10 {
        let mut acc = linear_column(j, y, c, out);
        if c >= 7 {
            acc += j.dacc_du.column(c - 7);
        }
        out.fixed_view_mut::<3, 1>(3, c).copy_from(&acc);
    }
}

/// Number of symmetric pairs `(a, b)`, `a ≤ b`, of the nine directions `(x(t_a), a, c, β)`.
pub const SECOND_ORDER_PAIRS: usize = 45;

/// The column of the pair `(a, b)` (either order, `a, b < 9`) among the
/// [`SECOND_ORDER_PAIRS`] second-order sensitivities: `(0,0) (0,1) … (0,8) (1,1) … (8,8)`.
#[inline]
pub const fn pair_index(a: usize, b: usize) -> usize {
    let (i, j) = if a <= b { (a, b) } else { (b, a) };
    i * 9 - i * i.saturating_sub(1) / 2 + (j - i)
}

/// The state of the adjoint-contracted second-order pass: `[x | Φ | Ψ | λ | q]` (6 × 19),
/// `λ` the adjoint (column 10) and the [`SECOND_ORDER_PAIRS`] quadratures `q_ab` packed
/// column-major into columns 11–18 (pair `k` at row `k mod 6`, column `11 + k / 6`; the
/// last three slots stay zero). Steps are controlled on `[x | Φ | Ψ]` only, as in
/// the variational pass (so the step sequence is its own).
type AdjointSecondOrderState = Leading<SMatrix<f64, 6, 19>, 60>;

/// Column of `λ` in [`AdjointSecondOrderState`].
const ADJOINT_COLUMN: usize = 10;
/// First column of the quadratures in [`AdjointSecondOrderState`].
const QUADRATURE_COLUMN: usize = 11;

/// `μ·T_ab` for one weight `μ` on the end state, without the second-order sensitivities
/// themselves: with the adjoint `λ(t)ᵀ = μᵀ Φ(t_b, t)` (variation of constants,
/// `T_ab(t_a) = 0`),
/// ```text
/// μ·T_ab(t_b) = ∫_{t_a}^{t_b} λ·∂²f/∂z²[Y_a, Y_b] dt,   λ' = −(∂f/∂x)ᵀ λ,  λ(t_a) = Φ(t_b, t_a)ᵀ μ
/// ```
/// (only the velocity rows of `f` are non-linear, so the integrand is
/// `λ_v·∂²v'/∂z_a∂z_b`, [`crate::dynamics::ContractedSecond`]). `lambda_start` is
/// `Φᵀ μ` with `Φ` of a variational pass over the same segment; the steps, chosen on
/// `[x | Φ | Ψ]` from the same hint, are that pass's, so `x`, `Φ`, `Ψ` are its values bit for
/// bit, and `μ·T` agrees with the forward-mode derivative of the discrete map to the
/// integration error (not to round-off: `λ` is integrated forward, not the discrete adjoint).
/// Returns the 45 contractions in [`pair_index`] order.
pub fn propagate_adjoint_second_order(
    x: &Vector6<f64>,
    u: &SailControl<f64>,
    lambda_start: &Vector6<f64>,
    t_a: f64,
    t_b: f64,
    tol: &Tolerances,
    h_hint: Option<f64>,
) -> Result<(SVector<f64, SECOND_ORDER_PAIRS>, IntegrationStats)> {
    let s = Steering::new(u);
    let kuu = s.sail_rth_duu();
    let mut y0: SMatrix<f64, 6, 19> = variational_start(x);
    y0.set_column(ADJOINT_COLUMN, lambda_start);
    let (y, stats) = integrate(
        |y: &AdjointSecondOrderState, out: &mut AdjointSecondOrderState| {
            adjoint_second_order_rhs(&y.0, &s, &kuu, &mut out.0)
        },
        Leading(y0),
        t_a,
        t_b,
        tol,
        h_hint,
    )?;
    let q =
        SVector::<f64, SECOND_ORDER_PAIRS>::from_fn(|k, _| y.0[(k % 6, QUADRATURE_COLUMN + k / 6)]);
    Ok((q, stats))
}

/// The right-hand side of [`propagate_adjoint_second_order`], written into `out`.
fn adjoint_second_order_rhs(
    y: &SMatrix<f64, 6, 19>,
    s: &Steering<f64>,
    kuu: &[Matrix3<f64>; 3],
    out: &mut SMatrix<f64, 6, 19>,
) -> Result<()> {
    let x: Vector6<f64> = y.fixed_columns::<1>(0).into_owned();
    let j = steered_rhs_jacobians(&x, s)?;
    first_order_columns(&j, y, out);
    // λ' = −(∂f/∂x)ᵀ λ with ∂f/∂x = [[0, I], [G, H]]: λ_r' = −Gᵀ λ_v, λ_v' = −λ_r − Hᵀ λ_v
    let lam = y.fixed_columns::<1>(ADJOINT_COLUMN);
    let lr = Vector3::new(lam[0], lam[1], lam[2]);
    let lv = Vector3::new(lam[3], lam[4], lam[5]);
    let dr = -(j.dacc_dr.transpose() * lv);
    let dv = -lr - j.dacc_dv.transpose() * lv;
    out.fixed_view_mut::<3, 1>(0, ADJOINT_COLUMN).copy_from(&dr);
    out.fixed_view_mut::<3, 1>(3, ADJOINT_COLUMN).copy_from(&dv);
    let mut dirs = SMatrix::<f64, 9, 9>::zeros();
    dirs.fixed_view_mut::<6, 9>(0, 0)
        .copy_from(&y.fixed_columns::<9>(1));
    for m in 0..3 {
        dirs[(6 + m, 6 + m)] = 1.0;
    }
    let second = AccelerationSecond::new(&x, s, kuu, &dirs)?;
    let c = second.contract(&lv);
    for a in 0..9 {
        for b in a..9 {
            let k = pair_index(a, b);
            // directions 0–5 (the columns of Φ for x(t_a)) have no control part
            out[(k % 6, QUADRATURE_COLUMN + k / 6)] = if a < 6 {
                c.pair_without_control(a, b)
            } else {
                c.pair(a, b)
            };
        }
    }
    for k in SECOND_ORDER_PAIRS..48 {
        out[(k % 6, QUADRATURE_COLUMN + k / 6)] = 0.0;
    }
    Ok(())
}

/// For column `c` of `y`: write its bottom half (the velocity rows) into the top half of
/// column `c` of `out` and return `G m_top + H m_bottom` (`∂f/∂x = [[0, I], [G, H]]`).
#[inline]
fn linear_column<D: Scalar, const K: usize>(
    j: &RhsJacobians<D>,
    y: &SMatrix<D, 6, K>,
    c: usize,
    out: &mut SMatrix<D, 6, K>,
) -> Vector3<D> {
    let m = y.fixed_columns::<1>(c);
    let top = Vector3::new(m[0], m[1], m[2]);
    let bottom = Vector3::new(m[3], m[4], m[5]);
    out.fixed_view_mut::<3, 1>(0, c).copy_from(&bottom);
    j.dacc_dr * top + j.dacc_dv * bottom
}

/// States at `n + 1` equally spaced times from `t_a` to `t_b` (inclusive), for plotting.
pub fn sample_segment(
    x: &Vector6<f64>,
    u: &SailControl<f64>,
    t_a: f64,
    t_b: f64,
    n: usize,
    tol: &Tolerances,
) -> Result<Vec<(f64, Vector6<f64>)>> {
    let n = n.max(1);
    let mut out = Vec::with_capacity(n + 1);
    let mut xi = *x;
    out.push((t_a, xi));
    for k in 1..=n {
        let ta = t_a + (t_b - t_a) * (k - 1) as f64 / n as f64;
        let tb = t_a + (t_b - t_a) * k as f64 / n as f64;
        xi = propagate_segment(&xi, u, ta, tb, tol)?;
        out.push((tb, xi));
    }
    Ok(out)
}
