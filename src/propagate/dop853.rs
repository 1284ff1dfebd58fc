//! Adaptive Dormand–Prince 8(5,3) integrator (DOP853) for autonomous ODEs `y' = f(y)`.
//!
//! One step of size `h` from `y`:
//! ```text
//! k_i = f(y + h Σ_{j<i} a_ij k_j),   i = 0 … 11
//! y⁺  = y + h Σ b_i k_i                                    (8th order)
//! err5 = h Σ E5_i k_i / sc,  err3 = h Σ E3_i k_i / sc,     sc = atol + rtol·max(|y|, |y⁺|)
//! ‖err‖ = ‖err5‖² / sqrt(N (‖err5‖² + 0.01 ‖err3‖²))        (Hairer's combined estimate)
//! h_new = h · min(10, max(0.2, 0.9 ‖err‖^(−1/8)))
//! ```
//! The step is accepted when `‖err‖ ≤ 1`. `k_0` of a step is `f(y⁺)` of the previous one
//! (FSAL), so an accepted step costs 12 evaluations of `f`; after the step that reaches `t1`
//! `f(y⁺)` is not evaluated (a call costs `12·accepted + 11·rejected` evaluations, plus
//! one for the starting-step estimate when no hint is given).
//!
//! **Dual numbers.** The span `t1 − t0` may be a dual number. Step control uses real parts
//! only, and each step is `h = (t1 − t0)·θ` with a real fraction θ, so forward-mode AD
//! through [`integrate`] differentiates the discrete map exactly, including its dependence
//! on the end times.
//!
//! **Controlled part.** The error norm (and the starting step) runs over the leading
//! [`OdeState::controlled_dim`] components, all of them for a plain matrix. [`Leading`]
//! restricts it to a leading block, so an augmented system (state, first- and second-order
//! sensitivities) takes exactly the steps of its leading part: the trailing part is then the
//! exact derivative of the leading part's discrete map.

use super::tableau::{A, B, E3, E5, STAGES};
use crate::error::{Error, Result};
use crate::scalar::Scalar;
use nalgebra::SMatrix;

/// Tolerances and limits of the integrator.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Tolerances {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Maximum number of steps (accepted + rejected) per call.
    pub max_steps: usize,
}

impl Tolerances {
    /// Equal relative and absolute tolerance `tol`, at most 100 000 steps.
    pub const fn new(tol: f64) -> Self {
        Self {
            rtol: tol,
            atol: tol,
            max_steps: 100_000,
        }
    }
    /// Check the tolerances are usable.
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [("rtol", self.rtol), ("atol", self.atol)] {
            if v.is_nan() || v <= 0.0 || v >= 1.0 {
                return Err(Error::invalid(
                    format!("tolerances.{name}"),
                    v,
                    "0 < tol < 1",
                ));
            }
        }
        if self.max_steps == 0 {
            return Err(Error::invalid("tolerances.max_steps", 0, "≥ 1"));
        }
        Ok(())
    }
}

impl Default for Tolerances {
    fn default() -> Self {
        Self::new(1e-10)
    }
}

/// Counters of one integration.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct IntegrationStats {
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Evaluations of the right-hand side.
    pub evaluations: usize,
    /// Step magnitude the controller proposes after the last step (real time units; the
    /// desired step before the last step was shortened to land on `t1`). A good `h_hint`
    /// for a following integration of a similar arc.
    pub h_next: f64,
}

/// A fixed-size ODE state: the arithmetic the integrator needs.
pub trait OdeState<D: Scalar>: Copy {
    /// The zero state.
    fn zero() -> Self;
    /// `self + h Σ_j coeffs[j]·ks[j]` over the first `coeffs.len()` entries of `ks`.
    fn combine(&self, h: D, coeffs: &[f64], ks: &[Self]) -> Self;
    /// Number of scalar components.
    fn dim(&self) -> usize;
    /// Number of leading components the step-size control (error norm, starting step) uses:
    /// all of them unless a state says otherwise ([`Leading`]).
    fn controlled_dim(&self) -> usize {
        self.dim()
    }
    /// Real part of component `i`.
    fn re_at(&self, i: usize) -> f64;
}

/// A state whose step sizes are controlled on its leading `L` components only: the rest is
/// carried along with the steps chosen for the leading part. For augmented systems whose
/// leading part is itself an ODE (e.g. `[x | Φ | Ψ]` followed by an adjoint and quadratures,
/// [`crate::propagate::propagate_adjoint_second_order`]): the step sequence, and so the
/// leading part, is exactly that of integrating the leading part alone (a trailing part that
/// is the higher-order variational system of the leading part is then the exact derivative of
/// that discrete map).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Leading<S, const L: usize>(pub S);

impl<D: Scalar, const R: usize, const K: usize, const L: usize> OdeState<D>
    for Leading<SMatrix<D, R, K>, L>
{
    #[inline]
    fn zero() -> Self {
        Self(SMatrix::from_element(D::from(0.0)))
    }
    #[inline]
    fn combine(&self, h: D, coeffs: &[f64], ks: &[Self]) -> Self {
        let mut out = self.0;
        combine_into(
            out.as_mut_slice(),
            h,
            coeffs,
            ks.iter().map(|k| k.0.as_slice()),
        );
        Self(out)
    }
    #[inline]
    fn dim(&self) -> usize {
        R * K
    }
    #[inline]
    fn controlled_dim(&self) -> usize {
        L.min(R * K)
    }
    #[inline]
    fn re_at(&self, i: usize) -> f64 {
        self.0.as_slice()[i].re()
    }
}

/// `out += h Σ_j coeffs[j]·ks[j]`, stage-major: one vectorisable axpy per nonzero coefficient.
#[inline]
fn combine_into<'a, D: Scalar>(
    out: &mut [D],
    h: D,
    coeffs: &[f64],
    ks: impl Iterator<Item = &'a [D]>,
) {
    for (cj, kj) in coeffs.iter().zip(ks) {
        if *cj != 0.0 {
            let hc = h * *cj;
            for (o, k) in out.iter_mut().zip(kj) {
                *o += *k * hc;
            }
        }
    }
}

impl<D: Scalar, const R: usize, const K: usize> OdeState<D> for SMatrix<D, R, K> {
    #[inline]
    fn zero() -> Self {
        SMatrix::from_element(D::from(0.0))
    }
    #[inline]
    fn combine(&self, h: D, coeffs: &[f64], ks: &[Self]) -> Self {
        let mut out = *self;
        combine_into(
            out.as_mut_slice(),
            h,
            coeffs,
            ks.iter().map(|k| k.as_slice()),
        );
        out
    }
    #[inline]
    fn dim(&self) -> usize {
        R * K
    }
    #[inline]
    fn re_at(&self, i: usize) -> f64 {
        self.as_slice()[i].re()
    }
}

/// `(Σ_e (w5_e / sc_e)², Σ_e (w3_e / sc_e)²)` of `w5 = Σ_j E5_j k_j`, `w3 = Σ_j E3_j k_j`,
/// scaled by `sc_e = atol + rtol·max(|y_e|, |y⁺_e|)`, over the controlled components
/// ([`OdeState::controlled_dim`]) only: `w5`, `w3` are formed component by component from
/// the real parts, so the trailing part of a [`Leading`] state (270 of the 330 components of
/// the second-order state) and the derivative parts of a dual state cost nothing here. The
/// sums run over the stages in index order, as [`OdeState::combine`] does (same values).
fn error_norms2<D: Scalar, S: OdeState<D>>(
    ks: &[S; STAGES],
    y: &S,
    y1: &S,
    tol: &Tolerances,
) -> (f64, f64) {
    let (mut e5, mut e3) = (0.0, 0.0);
    for e in 0..y.controlled_dim() {
        let (mut w5, mut w3) = (0.0, 0.0);
        for (k, (c5, c3)) in ks.iter().zip(E5.iter().zip(&E3)) {
            let ke = k.re_at(e);
            if *c5 != 0.0 {
                w5 += ke * c5;
            }
            if *c3 != 0.0 {
                w3 += ke * c3;
            }
        }
        let sc = tol.atol + tol.rtol * y.re_at(e).abs().max(y1.re_at(e).abs());
        let (q5, q3) = (w5 / sc, w3 / sc);
        e5 += q5 * q5;
        e3 += q3 * q3;
    }
    (e5, e3)
}

/// Integrate `y' = f(y)` from `t0` to `t1` (either direction) starting at `y0`.
///
/// `f(y, out)` writes `f(y)` into `out` (in place: the 6×10 variational state is not moved
/// through a `Result`). `h_hint` is an optional initial step magnitude (real time units);
/// without it Hairer's starting-step heuristic is used. Returns the final state and the
/// counters.
pub fn integrate<D, S, F>(
    mut f: F,
    y0: S,
    t0: D,
    t1: D,
    tol: &Tolerances,
    h_hint: Option<f64>,
) -> Result<(S, IntegrationStats)>
where
    D: Scalar,
    S: OdeState<D>,
    F: FnMut(&S, &mut S) -> Result<()>,
{
    let span = t1 - t0;
    let span_re = span.re();
    let mut stats = IntegrationStats::default();
    if span_re == 0.0 {
        // still carry the derivative of the (zero-length) span: y(t1) = y0 + f(y0)·(t1 − t0)
        let mut k0 = S::zero();
        f(&y0, &mut k0)?;
        stats.evaluations = 1;
        return Ok((y0.combine(span, &[1.0], &[k0]), stats));
    }
    if !span_re.is_finite() {
        return Err(Error::invalid("integration span", span_re, "a finite time"));
    }
    let len = span_re.abs();
    let n = y0.controlled_dim() as f64;
    let mut ks: [S; STAGES] = [S::zero(); STAGES];
    f(&y0, &mut ks[0])?;
    stats.evaluations += 1;
    // initial step as a fraction of the span
    let mut hf = match h_hint {
        Some(h) if h > 0.0 => (h / len).min(1.0),
        _ => initial_fraction(&mut f, &y0, &ks[0], span, len, tol, &mut stats)?,
    };
    let mut s = 0.0; // fraction of the span done
    let mut y = y0;
    let mut last_rejected = false;
    while s < 1.0 {
        if stats.accepted + stats.rejected >= tol.max_steps {
            return Err(Error::Integrator(format!(
                "more than {} steps between t = {:.6} and t = {:.6} (rtol {:e}, atol {:e})",
                tol.max_steps,
                t0.re(),
                t1.re(),
                tol.rtol,
                tol.atol
            )));
        }
        let mut theta = hf.min(1.0 - s);
        let last = 1.0 - s - theta < 1e-12;
        if last {
            theta = 1.0 - s;
        }
        let truncated = theta < hf;
        let desired = hf;
        let h = span * theta;
        for i in 1..STAGES {
            let yi = y.combine(h, &A[i][..i], &ks[..i]);
            f(&yi, &mut ks[i])?;
        }
        stats.evaluations += STAGES - 1;
        let y1 = y.combine(h, &B, &ks);
        let (e5, e3) = error_norms2(&ks, &y, &y1, tol);
        let hlen = theta * len;
        let denom = e5 + 0.01 * e3;
        let err = if denom > 0.0 {
            hlen * e5 / (denom * n).sqrt()
        } else {
            0.0
        };
        if !err.is_finite() {
            // a stage left the domain (e.g. too close to the star): shrink hard
            hf = theta * 0.1;
            stats.rejected += 1;
            last_rejected = true;
            if hf * len < 1e-14 * (1.0 + len) {
                return Err(Error::Integrator(
                    "step size underflow (non-finite derivatives)".into(),
                ));
            }
            continue;
        }
        let mut factor = if err == 0.0 {
            10.0
        } else {
            // err^(−1/8) as three square roots (cheaper than powf)
            (0.9 / err.sqrt().sqrt().sqrt()).clamp(0.2, 10.0)
        };
        if err <= 1.0 {
            if last_rejected {
                factor = factor.min(1.0);
            }
            s = if last { 1.0 } else { s + theta };
            y = y1;
            if !last {
                f(&y, &mut ks[0])?;
                stats.evaluations += 1;
            }
            stats.accepted += 1;
            last_rejected = false;
        } else {
            stats.rejected += 1;
            last_rejected = true;
            if theta * len < 1e-14 * (1.0 + len) {
                return Err(Error::Integrator("step size underflow".into()));
            }
        }
        hf = theta * factor;
        stats.h_next = if truncated && err <= 1.0 {
            desired.max(hf)
        } else {
            hf
        } * len;
    }
    Ok((y, stats))
}

/// Hairer's starting step (Solving ODEs I, §II.4), returned as a fraction of the span.
fn initial_fraction<D, S, F>(
    f: &mut F,
    y0: &S,
    f0: &S,
    span: D,
    len: f64,
    tol: &Tolerances,
    stats: &mut IntegrationStats,
) -> Result<f64>
where
    D: Scalar,
    S: OdeState<D>,
    F: FnMut(&S, &mut S) -> Result<()>,
{
    let n = y0.controlled_dim();
    let sc = |i: usize| tol.atol + tol.rtol * y0.re_at(i).abs();
    let d0 = ((0..n).map(|i| (y0.re_at(i) / sc(i)).powi(2)).sum::<f64>() / n as f64).sqrt();
    let d1 = ((0..n).map(|i| (f0.re_at(i) / sc(i)).powi(2)).sum::<f64>() / n as f64).sqrt();
    let h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    }
    .min(len);
    let theta0 = h0 / len;
    let y1 = y0.combine(span * theta0, &[1.0], std::slice::from_ref(f0));
    let mut f1 = S::zero();
    f(&y1, &mut f1)?;
    stats.evaluations += 1;
    let d2 = ((0..n)
        .map(|i| ((f1.re_at(i) - f0.re_at(i)) / sc(i)).powi(2))
        .sum::<f64>()
        / n as f64)
        .sqrt()
        / h0;
    let h1 = if d1.max(d2) <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / d1.max(d2)).powf(1.0 / 8.0)
    };
    Ok((100.0 * h0).min(h1).min(len) / len)
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::Dual64;

    /// The error norms from the controlled components alone equal the norms of `w5`, `w3`
    /// formed over the whole state with [`OdeState::combine`] (bit for bit: same products,
    /// same order), for a [`Leading`] state and for a dual one.
    #[test]
    fn error_norms_match_the_whole_state_combinations() {
        fn reference<D: Scalar, S: OdeState<D>>(
            ks: &[S; STAGES],
            y: &S,
            y1: &S,
            tol: &Tolerances,
        ) -> (f64, f64) {
            let w5 = S::zero().combine(D::from(1.0), &E5, ks);
            let w3 = S::zero().combine(D::from(1.0), &E3, ks);
            let (mut e5, mut e3) = (0.0, 0.0);
            for e in 0..y.controlled_dim() {
                let sc = tol.atol + tol.rtol * y.re_at(e).abs().max(y1.re_at(e).abs());
                let (q5, q3) = (w5.re_at(e) / sc, w3.re_at(e) / sc);
                e5 += q5 * q5;
                e3 += q3 * q3;
            }
            (e5, e3)
        }
        let value = |i: usize, j: usize| ((i * 31 + j * 17) as f64 * 0.37).sin();
        let tol = Tolerances {
            rtol: 1e-9,
            atol: 1e-11,
            max_steps: 10,
        };
        type L = Leading<SMatrix<f64, 6, 5>, 12>;
        let ks: [L; STAGES] =
            std::array::from_fn(|j| Leading(SMatrix::from_fn(|r, c| value(6 * c + r, j))));
        let (y, y1) = (ks[3], ks[7]);
        assert_eq!(
            error_norms2(&ks, &y, &y1, &tol),
            reference(&ks, &y, &y1, &tol)
        );
        type V = SMatrix<Dual64, 6, 1>;
        let ks: [V; STAGES] = std::array::from_fn(|j| {
            SMatrix::from_fn(|r, _| Dual64::new(value(r, j), value(r + 7, j)))
        });
        let (y, y1) = (ks[2], ks[5]);
        let got = error_norms2(&ks, &y, &y1, &tol);
        assert!(got.0 > 0.0 && got.1 > 0.0);
        assert_eq!(got, reference(&ks, &y, &y1, &tol));
    }
}
