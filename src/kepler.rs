//! Two-body (Kepler) propagation in universal variables.
//!
//! With `α = 2/r₀ − v₀²/μ` (inverse semi-major axis), `σ₀ = r₀·v₀/√μ`, the universal anomaly
//! `χ` and `z = αχ²`, the time of flight obeys the universal Kepler equation
//!
//! ```text
//! √μ Δt = σ₀ χ² C(z) + (1 − α r₀) χ³ S(z) + r₀ χ
//! ```
//!
//! with the Stumpff functions `C`, `S`. It holds for ellipses (`α > 0`), parabolas (`α = 0`)
//! and hyperbolas (`α < 0`) alike. Once `χ` is known the final state follows from the
//! Lagrange coefficients `r = f r₀ + g v₀`, `v = ḟ r₀ + ġ v₀`.
//!
//! Everything is generic over [`Scalar`]; the state transition matrix is obtained by running
//! the same code on `DualSVec64<6>` (forward-mode AD, stack-allocated).

use nalgebra::{Matrix6, SVector, Vector3, Vector6};
use num_dual::DualSVec64;

use crate::{Error, Result, Scalar};

/// Largest number of root-finding iterations on the universal Kepler equation.
const MAX_ITERATIONS: usize = 60;
/// Relative step size on `χ` below which the real part has converged.
const TOLERANCE: f64 = 1e-13;
/// Residual of the Kepler equation, relative to the sum of its terms' magnitudes, that is
/// indistinguishable from round-off; reached, the iteration has converged.
const ROUND_OFF: f64 = 4.0 * f64::EPSILON;
/// Largest tolerated cancellation `(|σ₀χ²C| + |(1 − αr₀)χ³S|) / (|r₀χ| + √μ|Δt|)` in the
/// Kepler equation before an arc is split in two.
const CANCELLATION_LIMIT: f64 = 100.0;
/// Largest number of recursive halvings of one arc.
const MAX_SPLIT_DEPTH: u32 = 30;
/// Order `n` of the Laguerre–Conway iteration.
const LAGUERRE_ORDER: f64 = 5.0;
/// Below this `|z|` the Stumpff functions are evaluated by their power series.
const STUMPFF_SERIES_LIMIT: f64 = 1.0;
/// Number of power-series terms; for `|z| < 1` the first neglected term is below
/// `1/22! ≈ 8.9e-22`.
const STUMPFF_SERIES_TERMS: usize = 10;
/// Term ratios of the Stumpff series: `1/((2k+1)(2k+2))` for `C`, `1/((2k+2)(2k+3))` for `S`.
const STUMPFF_RATIOS: [(f64, f64); STUMPFF_SERIES_TERMS] = {
    let mut ratios = [(0.0, 0.0); STUMPFF_SERIES_TERMS];
    let mut k = 1;
    while k < STUMPFF_SERIES_TERMS {
        let kf = k as f64;
        ratios[k] = (
            1.0 / ((2.0 * kf + 1.0) * (2.0 * kf + 2.0)),
            1.0 / ((2.0 * kf + 2.0) * (2.0 * kf + 3.0)),
        );
        k += 1;
    }
    ratios
};
/// `|α r₀|` below which the orbit is treated as near-parabolic for the initial guess.
const NEAR_PARABOLIC: f64 = 1e-3;

/// The Stumpff functions `(C(z), S(z))`.
///
/// `C(z) = (1 − cos√z)/z`, `S(z) = (√z − sin√z)/√z³` for `z > 0`,
/// `C(z) = (cosh√−z − 1)/(−z)`, `S(z) = (sinh√−z − √−z)/√(−z)³` for `z < 0`, and near `z = 0`
/// the series `C = Σₖ (−z)ᵏ/(2k+2)!`, `S = Σₖ (−z)ᵏ/(2k+3)!`.
pub fn stumpff<D: Scalar>(z: D) -> (D, D) {
    let zr = z.re();
    if zr.abs() < STUMPFF_SERIES_LIMIT {
        let mut term_c = D::from(0.5);
        let mut term_s = D::from(1.0 / 6.0);
        let mut c = term_c;
        let mut s = term_s;
        for &(ratio_c, ratio_s) in &STUMPFF_RATIOS[1..] {
            term_c = term_c * (-z) * ratio_c;
            term_s = term_s * (-z) * ratio_s;
            c += term_c;
            s += term_s;
        }
        (c, s)
    } else if zr > 0.0 {
        let sz = z.sqrt();
        let (sin, cos) = sz.sin_cos();
        ((D::one() - cos) / z, (sz - sin) / (z * sz))
    } else {
        let mz = -z;
        let sz = mz.sqrt();
        ((sz.cosh() - D::one()) / mz, (sz.sinh() - sz) / (mz * sz))
    }
}

/// Right-hand side of the two-body problem, `ẋ = [v, −μ r/|r|³]`.
///
/// This is also `∂x(t)/∂t` of [`propagate`], i.e. the derivative of the propagated state with
/// respect to the time of flight.
pub fn state_rate<D: Scalar>(x: &SVector<D, 6>, mu: f64) -> SVector<D, 6> {
    let r = position(x);
    let rn = r.dot(&r).sqrt();
    let acc = r * (-(rn * rn * rn).recip() * mu);
    SVector::<D, 6>::new(x[3], x[4], x[5], acc[0], acc[1], acc[2])
}

/// Propagate the two-body state `x₀ = [r₀, v₀]` by `Δt` (any sign, any length).
///
/// Solves the universal Kepler equation `√μ Δt = σ₀χ²C(z) + (1 − αr₀)χ³S(z) + r₀χ` for `χ`
/// by Laguerre–Conway iteration (`n = 5`), then applies the Lagrange coefficients
/// `f = 1 − χ²C/r₀`, `g = (σ₀χ²C + r₀χ(1 − zS))/√μ`, `ḟ = √μ χ(zS − 1)/(r r₀)`,
/// `ġ = 1 − χ²C/r`, with `r = σ₀χ(1 − zS) + (1 − αr₀)χ²C + r₀`.
/// For ellipses `Δt` is first reduced by whole periods `P = 2π/√(μα³)` to `|Δt| ≤ P/2`.
///
/// Hyperbolic arcs whose Kepler-equation terms cancel by more than `CANCELLATION_LIMIT`
/// (long swings through a close periapsis) are split into halves, `x(Δt) = x(Δt/2)∘x(Δt/2)`,
/// recursively, to keep the round-off of `χ` small.
///
/// For dual numbers the iteration runs on the full dual value until the real part has
/// converged, plus one more step per derivative order (`D::NDERIV`) so that the derivative
/// parts have converged too.
pub fn propagate<D: Scalar>(x0: &SVector<D, 6>, dt: D, mu: f64) -> Result<SVector<D, 6>> {
    check_inputs(x0, dt, mu)?;
    propagate_arc(x0, dt, mu, 0)
}

/// One arc of [`propagate`]; `depth` counts the halvings so far.
fn propagate_arc<D: Scalar>(
    x0: &SVector<D, 6>,
    dt: D,
    mu: f64,
    depth: u32,
) -> Result<SVector<D, 6>> {
    let sqrt_mu = mu.sqrt();
    let r0v = position(x0);
    let v0v = velocity(x0);
    let r0 = r0v.dot(&r0v).sqrt();
    let alpha = r0.recip() * 2.0 - v0v.dot(&v0v) / mu;
    let sigma0 = r0v.dot(&v0v) / sqrt_mu;
    let dt = reduce_by_periods(dt, alpha, mu);

    let (chi, cancellation) = solve_universal_kepler(r0, sigma0, alpha, dt, sqrt_mu)?;
    if cancellation > CANCELLATION_LIMIT && depth < MAX_SPLIT_DEPTH {
        let half = dt * 0.5;
        let middle = propagate_arc(x0, half, mu, depth + 1)?;
        return propagate_arc(&middle, half, mu, depth + 1);
    }

    let z = alpha * chi * chi;
    let (c, s) = stumpff(z);
    let chi2c = chi * chi * c;
    let one_minus_zs = D::one() - z * s;
    let r = sigma0 * chi * one_minus_zs + (D::one() - alpha * r0) * chi2c + r0;
    let f = D::one() - chi2c / r0;
    let g = (sigma0 * chi2c + r0 * chi * one_minus_zs) / sqrt_mu;
    let fdot = chi * (z * s - D::one()) * sqrt_mu / (r * r0);
    let gdot = D::one() - chi2c / r;
    let rv = r0v * f + v0v * g;
    let vv = r0v * fdot + v0v * gdot;
    let x = SVector::<D, 6>::new(rv[0], rv[1], rv[2], vv[0], vv[1], vv[2]);
    if x.iter().all(|e| e.re().is_finite()) {
        Ok(x)
    } else {
        Err(Error::Kepler(format!(
            "non-finite state after propagating by Δt = {}",
            dt.re()
        )))
    }
}

/// Propagate `x₀` by `Δt` and return `(x(t), Φ)` with the state transition matrix
/// `Φᵢⱼ = ∂xᵢ(t)/∂x₀ⱼ`.
///
/// `Φ` is computed by forward-mode AD: [`propagate`] is evaluated once on `DualSVec64<6>`
/// seeded with the identity, so `Φ` is exact to round-off (no heap allocation).
/// The derivative with respect to `Δt` is `∂x(t)/∂Δt = ẋ(t)`, see [`state_rate`].
pub fn propagate_with_stm(
    x0: &Vector6<f64>,
    dt: f64,
    mu: f64,
) -> Result<(Vector6<f64>, Matrix6<f64>)> {
    let seeded =
        SVector::<DualSVec64<6>, 6>::from_fn(|i, _| DualSVec64::<6>::from_re(x0[i]).derivative(i));
    let xt = propagate(&seeded, DualSVec64::<6>::from(dt), mu)?;
    let state = xt.map(|e| e.re);
    let mut stm = Matrix6::<f64>::zeros();
    for (i, e) in xt.iter().enumerate() {
        let row = e.eps.unwrap_generic(nalgebra::Const::<6>, nalgebra::U1);
        stm.set_row(i, &row.transpose());
    }
    Ok((state, stm))
}

/// Position part `r` of a state `[r, v]`.
fn position<D: Scalar>(x: &SVector<D, 6>) -> Vector3<D> {
    Vector3::new(x[0], x[1], x[2])
}

/// Velocity part `v` of a state `[r, v]`.
fn velocity<D: Scalar>(x: &SVector<D, 6>) -> Vector3<D> {
    Vector3::new(x[3], x[4], x[5])
}

/// Reject non-finite input, `μ ≤ 0` and `r₀ = 0`.
fn check_inputs<D: Scalar>(x0: &SVector<D, 6>, dt: D, mu: f64) -> Result<()> {
    if !(mu.is_finite() && mu > 0.0) {
        return Err(Error::invalid("mu", mu, "finite and > 0"));
    }
    if !dt.re().is_finite() {
        return Err(Error::invalid("dt", dt.re(), "finite"));
    }
    if !x0.iter().all(|e| e.re().is_finite()) {
        return Err(Error::invalid(
            "x0",
            format!("{:?}", x0.map(|e| e.re())),
            "finite",
        ));
    }
    if x0.iter().take(3).all(|e| e.re() == 0.0) {
        return Err(Error::invalid("x0.r", "|r| = 0", "nonzero position"));
    }
    Ok(())
}

/// For an ellipse reduce `Δt` by `n = round(Δt/P)` whole periods `P = 2π/√(μα³)`:
/// `Δt' = Δt − nP`, which leaves the final state unchanged (also its derivatives, since
/// `P(x₀)` is differentiated along).
fn reduce_by_periods<D: Scalar>(dt: D, alpha: D, mu: f64) -> D {
    if alpha.re() <= 0.0 {
        return dt;
    }
    let period = (alpha * alpha * alpha * mu).sqrt().recip() * std::f64::consts::TAU;
    if dt.re().abs() <= 0.5 * period.re() {
        return dt;
    }
    let n = (dt.re() / period.re()).round();
    dt - period * n
}

/// Initial guess for `χ` (real part only): `√μ α Δt` for ellipses; for hyperbolas
/// `sign(Δt) √(−a) ln(−2μαΔt / (r₀·v₀ + sign(Δt)√(−μa)(1 − r₀α)))` (Vallado, Alg. 8);
/// `√μ Δt / r₀` near the parabola or when the logarithm is undefined.
fn initial_guess(r0: f64, sigma0: f64, alpha: f64, dt: f64, sqrt_mu: f64) -> f64 {
    let linear = sqrt_mu * dt / r0;
    if alpha * r0 > NEAR_PARABOLIC {
        sqrt_mu * alpha * dt
    } else if alpha * r0 < -NEAR_PARABOLIC {
        let a = alpha.recip();
        let sign = dt.signum();
        let mu = sqrt_mu * sqrt_mu;
        let denominator = sigma0 * sqrt_mu + sign * (-mu * a).sqrt() * (1.0 - r0 * alpha);
        let argument = -2.0 * mu * alpha * dt / denominator;
        if argument > 0.0 && argument.is_finite() {
            sign * (-a).sqrt() * argument.ln()
        } else {
            linear
        }
    } else {
        linear
    }
}

/// Solve `F(χ) = σ₀χ²C + (1 − αr₀)χ³S + r₀χ − √μΔt = 0` by the Laguerre–Conway step
/// `χ ← χ − nF / (F' + √|(n−1)²F'² − n(n−1)FF''|)` with `F' = σ₀χ(1 − zS) + (1 − αr₀)χ²C + r₀`
/// (= r > 0) and `F'' = σ₀(1 − zC) + (1 − αr₀)χ(1 − zS)`.
///
/// `F` increases monotonically (`F' = r > 0`) and `F(0) = −√μΔt`, so the root lies on the
/// side of 0 given by the sign of `Δt`; every iterate narrows a bracket, and a step that
/// leaves it is replaced by bisection. Converged when the step is below [`TOLERANCE`] or
/// `|F|` is at round-off level of its terms; then `D::NDERIV` unbracketed steps follow
/// (none for `f64`, one for first-order duals, two for hyper-duals): each makes one more
/// order of the derivative parts exact.
/// Returns `χ` and the cancellation `(|σ₀χ²C| + |(1 − αr₀)χ³S|) / (|r₀χ| + √μ|Δt|)`.
fn solve_universal_kepler<D: Scalar>(
    r0: D,
    sigma0: D,
    alpha: D,
    dt: D,
    sqrt_mu: f64,
) -> Result<(D, f64)> {
    let n = LAGUERRE_ORDER;
    let guess = initial_guess(r0.re(), sigma0.re(), alpha.re(), dt.re(), sqrt_mu);
    let mut chi = D::from(guess);
    let one_minus_alpha_r0 = D::one() - alpha * r0;
    let target = dt * sqrt_mu;
    let (mut lo, mut hi) = if dt.re() >= 0.0 {
        (Some(D::zero()), None)
    } else {
        (None, Some(D::zero()))
    };
    let mut polishing: Option<usize> = None;
    for _ in 0..MAX_ITERATIONS {
        let z = alpha * chi * chi;
        let (c, s) = stumpff(z);
        let one_minus_zs = D::one() - z * s;
        let terms = [
            sigma0 * chi * chi * c,
            one_minus_alpha_r0 * chi * chi * chi * s,
            r0 * chi,
            -target,
        ];
        let f = terms[0] + terms[1] + terms[2] + terms[3];
        let round_off = ROUND_OFF * terms.iter().map(|t| t.re().abs()).sum::<f64>();
        let df = sigma0 * chi * one_minus_zs + one_minus_alpha_r0 * chi * chi * c + r0;
        let ddf = sigma0 * (D::one() - z * c) + one_minus_alpha_r0 * chi * one_minus_zs;
        if !(df.re() > 0.0 && df.re().is_finite() && f.re().is_finite()) {
            return Err(Error::Kepler(format!(
                "universal Kepler equation degenerate at χ = {} (r = {}, Δt = {})",
                chi.re(),
                df.re(),
                dt.re()
            )));
        }
        let discriminant = (df * df * ((n - 1.0) * (n - 1.0)) - f * ddf * (n * (n - 1.0))).abs();
        let step = f * n / (df + discriminant.sqrt());
        let cancellation = || {
            let large = terms[0].re().abs() + terms[1].re().abs();
            let small = terms[2].re().abs() + terms[3].re().abs();
            if large == 0.0 {
                0.0
            } else {
                large / small
            }
        };
        if let Some(left) = polishing {
            chi -= step;
            if left == 0 {
                return Ok((chi, cancellation()));
            }
            polishing = Some(left - 1);
            continue;
        }
        if f.re() < 0.0 {
            lo = Some(chi);
        } else {
            hi = Some(chi);
        }
        let mut next = chi - step;
        if let (Some(l), Some(h)) = (lo, hi) {
            if !(next.re() >= l.re() && next.re() <= h.re()) {
                next = (l + h) * 0.5;
            }
        }
        let moved = (next - chi).re().abs();
        chi = next;
        if moved <= TOLERANCE * chi.re().abs().max(1.0) || f.re().abs() <= round_off {
            if D::NDERIV == 0 {
                return Ok((chi, cancellation()));
            }
            polishing = Some(D::NDERIV - 1);
        }
    }
    Err(Error::Kepler(format!(
        "universal Kepler equation did not converge in {MAX_ITERATIONS} iterations \
         (Δt = {}, r₀ = {}, σ₀ = {}, α = {})",
        dt.re(),
        r0.re(),
        sigma0.re(),
        alpha.re()
    )))
}
