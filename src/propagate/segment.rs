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

use super::dop853::{integrate, IntegrationStats, Tolerances};
use crate::dynamics::{steered_rhs, steered_rhs_jacobians, SailControl, Steering};
use crate::error::Result;
use crate::scalar::Scalar;
use nalgebra::{Matrix6, Matrix6x3, SMatrix, SVector, Vector3, Vector6};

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
    let mut y0 = SMatrix::<D, 6, 10>::from_element(D::from(0.0));
    y0.set_column(0, x);
    for i in 0..6 {
        y0[(i, 1 + i)] = D::from(1.0);
    }
    let s = Steering::new(u);
    integrate(
        |y: &SMatrix<D, 6, 10>, out: &mut SMatrix<D, 6, 10>| variational_rhs(y, &s, out),
        y0,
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
    let j = steered_rhs_jacobians(&x, s)?;
    out.set_column(0, &j.f);
    for c in 1..10 {
        let m = y.fixed_columns::<1>(c);
        let top = Vector3::new(m[0], m[1], m[2]);
        let bottom = Vector3::new(m[3], m[4], m[5]);
        let mut acc = j.dacc_dr * top + j.dacc_dv * bottom;
        if c >= 7 {
            acc += j.dacc_du.column(c - 7);
        }
        let mut o = out.fixed_columns_mut::<1>(c);
        o.fixed_rows_mut::<3>(0).copy_from(&bottom);
        o.fixed_rows_mut::<3>(3).copy_from(&acc);
    }
    Ok(())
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
