//! Multi-revolution Lambert solver after Izzo (2015), "Revisiting Lambert's problem",
//! Celest. Mech. Dyn. Astr. 121:1–15.
//!
//! With chord `c = |r₂ − r₁|`, semi-perimeter `s = (r₁ + r₂ + c)/2`, `λ² = 1 − c/s` and the
//! non-dimensional time of flight `T = √(2μ/s³) t`, every solution is a root `x` of
//!
//! ```text
//! T(x) = [ (ψ + Mπ)/√|1 − x²| − x + λy ] / (1 − x²),   y = √(1 − λ²(1 − x²)),
//! ```
//!
//! (`cos ψ = xy + λ(1 − x²)` for `x < 1`, `cosh ψ = xy − λ(x² − 1)` for `x > 1`), found by
//! third-order Householder iterations. `M = 0` has exactly one root in `(−1, ∞)`; `M ≥ 1`
//! has two roots in `(−1, 1)` (left and right of the minimum of `T`) when `T ≥ T_min(M)`.

use nalgebra::Vector3;

use crate::{Error, Result};

/// Largest number of Householder (and Halley) iterations.
const MAX_ITERATIONS: usize = 60;
/// Absolute step on `x` (relative for `|x| > 1`) below which `x` has converged.
const X_TOLERANCE: f64 = 1e-13;
/// `|T(x) − T*|` relative to `T*` that is indistinguishable from round-off: converged.
const ROUND_OFF: f64 = 2.0 * f64::EPSILON;
/// `|sin θ|` of the transfer angle below which `r₁`, `r₂` count as collinear.
const COLLINEAR_TOLERANCE: f64 = 1e-10;
/// Within `|x − 1|` of this the time of flight uses Battin's series instead of the
/// Lagrange form, which loses digits near the parabola.
const BATTIN_RANGE: f64 = 0.2;
/// Largest number of terms of the hypergeometric series.
const MAX_SERIES_TERMS: usize = 500;

/// Which of the two multi-revolution solutions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Branch {
    /// The root `x < x_min(M)` of `T(x) = T` (nearer `x = −1`).
    Left,
    /// The root `x > x_min(M)` of `T(x) = T` (nearer `x = 1`).
    Right,
}

/// One solution of Lambert's problem.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LambertSolution {
    /// Velocity at `r₁` (departure).
    pub v1: Vector3<f64>,
    /// Velocity at `r₂` (arrival).
    pub v2: Vector3<f64>,
    /// Number of complete revolutions `M`.
    pub revs: u32,
    /// `None` for `M = 0`, otherwise the branch of the multi-revolution solution.
    pub branch: Option<Branch>,
}

/// All solutions of Lambert's problem from `r₁` to `r₂` in time `tof` with up to `max_revs`
/// complete revolutions: the `M = 0` solution first, then for each `M = 1, 2, …` the
/// [`Branch::Left`] and [`Branch::Right`] solutions, as long as `T ≥ T_min(M)`.
///
/// `prograde = true` selects the transfer whose angular momentum has a non-negative
/// z-component (`(r₁ × r₂)_z ≥ 0` ⇒ short way), `false` the opposite sense.
/// Velocities follow Izzo's eq. for `γ = √(μs/2)`, `ρ = (r₁ − r₂)/c`, `σ = √(1 − ρ²)`:
/// `v_r1 = γ[(λy − x) − ρ(λy + x)]/r₁`, `v_r2 = −γ[(λy − x) + ρ(λy + x)]/r₂`,
/// `v_t1 = γσ(y + λx)/r₁`, `v_t2 = γσ(y + λx)/r₂`.
///
/// Errors: `tof ≤ 0`, `μ ≤ 0`, non-finite input, `r₁ = 0` or `r₂ = 0`, and collinear
/// `r₁`, `r₂` (transfer angle 0 or π: the transfer plane is undefined).
pub fn solve(
    r1: &Vector3<f64>,
    r2: &Vector3<f64>,
    tof: f64,
    mu: f64,
    prograde: bool,
    max_revs: u32,
) -> Result<Vec<LambertSolution>> {
    let geometry = Geometry::new(r1, r2, tof, mu, prograde)?;
    let lambda = geometry.lambda;
    let t = geometry.t;

    let mut solutions = Vec::with_capacity(1 + 2 * max_revs as usize);
    let x0 = householder(
        zero_rev_guess(t, lambda),
        -1.0,
        f64::INFINITY,
        true,
        t,
        lambda,
        0,
    )?;
    solutions.push(geometry.velocities(x0, 0, None));

    let possible_revs = ((t / std::f64::consts::PI).floor() as u32).min(max_revs);
    for revs in 1..=possible_revs {
        let (x_min, t_min) = minimum_time(lambda, revs)?;
        if t_min > t {
            break;
        }
        let (guess_left, guess_right) = multi_rev_guesses(t, revs);
        let x_left = householder(guess_left, -1.0, x_min, true, t, lambda, revs)?;
        let x_right = householder(guess_right, x_min, 1.0, false, t, lambda, revs)?;
        solutions.push(geometry.velocities(x_left, revs, Some(Branch::Left)));
        solutions.push(geometry.velocities(x_right, revs, Some(Branch::Right)));
    }
    Ok(solutions)
}

/// The transfer geometry: `λ`, non-dimensional `T`, radial and tangential unit vectors.
struct Geometry {
    lambda: f64,
    t: f64,
    r1: f64,
    r2: f64,
    gamma: f64,
    rho: f64,
    sigma: f64,
    ir1: Vector3<f64>,
    ir2: Vector3<f64>,
    it1: Vector3<f64>,
    it2: Vector3<f64>,
}

impl Geometry {
    /// `c = |r₂ − r₁|`, `s = (r₁ + r₂ + c)/2`, `λ = ±√(1 − c/s)`, `T = √(2μ/s³) t`; the sign
    /// of `λ` is negative for transfers longer than π.
    fn new(
        r1v: &Vector3<f64>,
        r2v: &Vector3<f64>,
        tof: f64,
        mu: f64,
        prograde: bool,
    ) -> Result<Self> {
        if !(tof.is_finite() && tof > 0.0) {
            return Err(Error::invalid("tof", tof, "finite and > 0"));
        }
        if !(mu.is_finite() && mu > 0.0) {
            return Err(Error::invalid("mu", mu, "finite and > 0"));
        }
        for (name, r) in [("r1", r1v), ("r2", r2v)] {
            if !r.iter().all(|e| e.is_finite()) || r.norm() == 0.0 {
                return Err(Error::invalid(
                    name,
                    format!("{r:?}"),
                    "finite nonzero vector",
                ));
            }
        }
        let r1 = r1v.norm();
        let r2 = r2v.norm();
        let ir1 = r1v / r1;
        let ir2 = r2v / r2;
        let h = ir1.cross(&ir2);
        let sin_theta = h.norm();
        if sin_theta < COLLINEAR_TOLERANCE {
            return Err(Error::Lambert(format!(
                "r1 and r2 are collinear (|sin θ| = {sin_theta:e}, transfer angle 0 or π): \
                 the transfer plane is undefined"
            )));
        }
        let ih = h / sin_theta;
        let c = (r2v - r1v).norm();
        let s = 0.5 * (r1 + r2 + c);
        let mut lambda = (1.0 - c / s).max(0.0).sqrt();
        let (mut it1, mut it2) = if ih.z < 0.0 {
            lambda = -lambda;
            (ir1.cross(&ih), ir2.cross(&ih))
        } else {
            (ih.cross(&ir1), ih.cross(&ir2))
        };
        if !prograde {
            lambda = -lambda;
            it1 = -it1;
            it2 = -it2;
        }
        let rho = (r1 - r2) / c;
        Ok(Self {
            lambda,
            t: (2.0 * mu / (s * s * s)).sqrt() * tof,
            r1,
            r2,
            gamma: (mu * s / 2.0).sqrt(),
            rho,
            sigma: (1.0 - rho * rho).max(0.0).sqrt(),
            ir1,
            ir2,
            it1,
            it2,
        })
    }

    /// Departure and arrival velocities of the root `x` (Izzo 2015, Alg. 1, last block).
    fn velocities(&self, x: f64, revs: u32, branch: Option<Branch>) -> LambertSolution {
        let l = self.lambda;
        let y = y_of(x, l);
        let vr1 = self.gamma * ((l * y - x) - self.rho * (l * y + x)) / self.r1;
        let vr2 = -self.gamma * ((l * y - x) + self.rho * (l * y + x)) / self.r2;
        let vt = self.gamma * self.sigma * (y + l * x);
        LambertSolution {
            v1: self.ir1 * vr1 + self.it1 * (vt / self.r1),
            v2: self.ir2 * vr2 + self.it2 * (vt / self.r2),
            revs,
            branch,
        }
    }
}

/// `y = √(1 − λ²(1 − x²))`.
fn y_of(x: f64, lambda: f64) -> f64 {
    (1.0 - lambda * lambda * (1.0 - x * x)).max(0.0).sqrt()
}

/// Non-dimensional time of flight `T(x)` for `M` revolutions.
///
/// Lagrange form `T = [(ψ + Mπ)/√|1 − x²| − x + λy]/(1 − x²)` with
/// `ψ = atan2(√(1 − x²)(y − λx), xy + λ(1 − x²))` (ellipse) or
/// `ψ = asinh(√(x² − 1)(y − λx))` (hyperbola); within [`BATTIN_RANGE`] of `x = 1` Battin's
/// series `T = (η³Q + 4λη)/2 + Mπ/(1 − x²)^{3/2}`, `η = y − λx`,
/// `Q = (4/3) ₂F₁(3, 1; 5/2; S₁)`, `S₁ = (1 − λ − xη)/2`.
fn time_of_flight(x: f64, lambda: f64, revs: u32) -> f64 {
    let y = y_of(x, lambda);
    let one_minus_x2 = 1.0 - x * x;
    let m_pi = revs as f64 * std::f64::consts::PI;
    if (x - 1.0).abs() < BATTIN_RANGE {
        let eta = y - lambda * x;
        let s1 = 0.5 * (1.0 - lambda - x * eta);
        let q = 4.0 / 3.0 * hypergeometric_3_1_5half(s1);
        let t0 = 0.5 * (eta * eta * eta * q + 4.0 * lambda * eta);
        if revs == 0 {
            t0
        } else {
            t0 + m_pi / one_minus_x2.powf(1.5)
        }
    } else {
        let root = one_minus_x2.abs().sqrt();
        let psi = if x < 1.0 {
            (root * (y - lambda * x)).atan2(x * y + lambda * one_minus_x2)
        } else {
            (root * (y - lambda * x)).asinh()
        };
        ((psi + m_pi) / root - x + lambda * y) / one_minus_x2
    }
}

/// Gauss hypergeometric series `₂F₁(3, 1; 5/2; z) = Σₖ (3)ₖ/(5/2)ₖ zᵏ` for `|z| < 1`.
fn hypergeometric_3_1_5half(z: f64) -> f64 {
    let mut term = 1.0;
    let mut sum = 1.0;
    for k in 0..MAX_SERIES_TERMS {
        let k = k as f64;
        term *= (3.0 + k) / (2.5 + k) * z;
        sum += term;
        if term.abs() <= f64::EPSILON * 1e-2 * sum.abs() {
            break;
        }
    }
    sum
}

/// Derivatives of `T(x)` (Izzo 2015, eq. 22):
/// `(1 − x²)T' = 3Tx − 2 + 2λ³x/y`, `(1 − x²)T'' = 3T + 5xT' + 2(1 − λ²)λ³/y³`,
/// `(1 − x²)T''' = 7xT'' + 8T' − 6(1 − λ²)λ⁵x/y⁵`.
fn time_derivatives(x: f64, t: f64, lambda: f64) -> (f64, f64, f64) {
    let y = y_of(x, lambda);
    let l2 = lambda * lambda;
    let l3 = l2 * lambda;
    let one_minus_x2 = 1.0 - x * x;
    let dt = (3.0 * t * x - 2.0 + 2.0 * l3 * x / y) / one_minus_x2;
    let ddt = (3.0 * t + 5.0 * x * dt + 2.0 * (1.0 - l2) * l3 / (y * y * y)) / one_minus_x2;
    let dddt =
        (7.0 * x * ddt + 8.0 * dt - 6.0 * (1.0 - l2) * l3 * l2 * x / y.powi(5)) / one_minus_x2;
    (dt, ddt, dddt)
}

/// Initial guess for `M = 0` (Izzo 2015, eq. 30): with `T₀₀ = acos λ + λ√(1 − λ²)` and
/// `T₁ = (2/3)(1 − λ³)`: `x₀ = (T₀₀/T)^{2/3} − 1` if `T ≥ T₀₀`,
/// `x₀ = (5/2) T₁(T₁ − T)/(T(1 − λ⁵)) + 1` if `T < T₁`, else
/// `x₀ = (T₀₀/T)^{ln 2 / ln(T₀₀/T₁)} − 1`.
fn zero_rev_guess(t: f64, lambda: f64) -> f64 {
    let t00 = lambda.acos() + lambda * (1.0 - lambda * lambda).sqrt();
    let t1 = 2.0 / 3.0 * (1.0 - lambda.powi(3));
    if t >= t00 {
        (t00 / t).powf(2.0 / 3.0) - 1.0
    } else if t < t1 {
        2.5 * t1 * (t1 - t) / (t * (1.0 - lambda.powi(5))) + 1.0
    } else {
        (t00 / t).powf(std::f64::consts::LN_2 / (t00 / t1).ln()) - 1.0
    }
}

/// Initial guesses for `M ≥ 1` (Izzo 2015, eq. 31):
/// `x₀ₗ = (a^{2/3} − 1)/(a^{2/3} + 1)`, `a = (M + 1)π/(8T)`, and
/// `x₀ᵣ = (b^{2/3} − 1)/(b^{2/3} + 1)`, `b = 8T/(Mπ)`.
fn multi_rev_guesses(t: f64, revs: u32) -> (f64, f64) {
    let m = revs as f64;
    let pi = std::f64::consts::PI;
    let a = ((m + 1.0) * pi / (8.0 * t)).powf(2.0 / 3.0);
    let b = (8.0 * t / (m * pi)).powf(2.0 / 3.0);
    ((a - 1.0) / (a + 1.0), (b - 1.0) / (b + 1.0))
}

/// The minimum `(x_min, T_min)` of `T(x)` for `M ≥ 1` revolutions, by Halley iterations on
/// `T'(x) = 0`: `x ← x − 2T'T''/(2T''² − T'T''')`, starting at `x = 0`.
fn minimum_time(lambda: f64, revs: u32) -> Result<(f64, f64)> {
    let mut x = 0.0;
    for _ in 0..MAX_ITERATIONS {
        let t = time_of_flight(x, lambda, revs);
        let (dt, ddt, dddt) = time_derivatives(x, t, lambda);
        let step = 2.0 * dt * ddt / (2.0 * ddt * ddt - dt * dddt);
        let next = x - step;
        if !(next.is_finite() && next.abs() < 1.0) {
            break;
        }
        x = next;
        if step.abs() < X_TOLERANCE {
            return Ok((x, time_of_flight(x, lambda, revs)));
        }
    }
    Err(Error::Lambert(format!(
        "minimum time of flight for {revs} revolutions not found (λ = {lambda})"
    )))
}

/// Root of `T(x) = T*` in the bracket `[lo, hi]` by third-order Householder steps
/// `x ← x − δ(T'² − δT''/2) / (T'(T'² − δT'') + δ²T'''/6)`, `δ = T(x) − T*`, safeguarded by
/// bisection whenever a step leaves the bracket; converged when the step is below
/// [`X_TOLERANCE`] or `|T(x) − T*|` is at round-off level. `decreasing` tells whether `T` decreases
/// in `x` on the bracket (the `M = 0` curve and the left branches) or increases (right).
fn householder(
    guess: f64,
    mut lo: f64,
    mut hi: f64,
    decreasing: bool,
    target: f64,
    lambda: f64,
    revs: u32,
) -> Result<f64> {
    // Iterates may land on an end of the bracket once it is an earlier iterate, never on
    // the ends of the domain (x = ±1, where T is infinite).
    let (domain_lo, domain_hi) = (lo, hi);
    let inside = |x: f64, lo: f64, hi: f64| x >= lo && x <= hi && x > domain_lo && x < domain_hi;
    let mut x = if inside(guess, lo, hi) {
        guess
    } else {
        midpoint(lo, hi)
    };
    for _ in 0..MAX_ITERATIONS {
        let t = time_of_flight(x, lambda, revs);
        let delta = t - target;
        if delta.abs() <= ROUND_OFF * target {
            return Ok(x);
        }
        if (delta > 0.0) == decreasing {
            lo = x;
        } else {
            hi = x;
        }
        let (dt, ddt, dddt) = time_derivatives(x, t, lambda);
        let step = delta * (dt * dt - 0.5 * delta * ddt)
            / (dt * (dt * dt - delta * ddt) + dddt * delta * delta / 6.0);
        let mut next = x - step;
        if !(next.is_finite() && inside(next, lo, hi)) {
            next = midpoint(lo, hi);
        }
        let converged = (next - x).abs() <= X_TOLERANCE * x.abs().max(1.0);
        x = next;
        if converged || (hi - lo) <= X_TOLERANCE * x.abs().max(1.0) {
            return Ok(x);
        }
    }
    Err(Error::Lambert(format!(
        "Householder iteration did not converge (λ = {lambda}, T = {target}, M = {revs})"
    )))
}

/// Midpoint of the bracket; for an open upper end, a point beyond `lo`.
fn midpoint(lo: f64, hi: f64) -> f64 {
    if hi.is_finite() {
        0.5 * (lo + hi)
    } else {
        lo + lo.abs().max(1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Battin's series and the Lagrange form agree where both are accurate.
    #[test]
    fn battin_series_matches_lagrange_form() {
        for &lambda in &[-0.9, -0.3, 0.0, 0.4, 0.95] {
            for &x in &[0.7, 0.75, 1.25, 1.3] {
                let y = y_of(x, lambda);
                let one_minus_x2 = 1.0 - x * x;
                let root = one_minus_x2.abs().sqrt();
                let psi = if x < 1.0 {
                    (root * (y - lambda * x)).atan2(x * y + lambda * one_minus_x2)
                } else {
                    (root * (y - lambda * x)).asinh()
                };
                let lagrange = (psi / root - x + lambda * y) / one_minus_x2;
                let eta = y - lambda * x;
                let s1 = 0.5 * (1.0 - lambda - x * eta);
                let q = 4.0 / 3.0 * hypergeometric_3_1_5half(s1);
                let battin = 0.5 * (eta * eta * eta * q + 4.0 * lambda * eta);
                assert!(
                    (battin - lagrange).abs() <= 1e-12 * lagrange.abs(),
                    "λ = {lambda}, x = {x}: Battin {battin} vs Lagrange {lagrange}"
                );
            }
        }
    }

    /// The analytic derivatives of T(x) match central differences.
    #[test]
    fn time_derivatives_match_finite_differences() {
        for &lambda in &[-0.7, 0.2, 0.9] {
            for revs in 0..3 {
                for &x in &[-0.5, 0.1, 0.6] {
                    let h = 1e-5;
                    let t = time_of_flight(x, lambda, revs);
                    let (dt, ddt, _) = time_derivatives(x, t, lambda);
                    let tp = time_of_flight(x + h, lambda, revs);
                    let tm = time_of_flight(x - h, lambda, revs);
                    let fd1 = (tp - tm) / (2.0 * h);
                    let fd2 = (tp - 2.0 * t + tm) / (h * h);
                    assert!(
                        (dt - fd1).abs() <= 1e-6 * dt.abs().max(1.0),
                        "T' {dt} vs {fd1}"
                    );
                    assert!(
                        (ddt - fd2).abs() <= 1e-3 * ddt.abs().max(1.0),
                        "T'' {ddt} vs {fd2}"
                    );
                }
            }
        }
    }
}
