//! Kepler propagation and Lambert solver: checks against independent methods, invariants,
//! AD and finite differences, round trips and a published example.

use nalgebra::{Matrix3, Matrix6, SVector, Vector3, Vector6};
use num_dual::{Dual64, HyperDual64};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sailcycler::kepler::{propagate, propagate_with_stm, state_rate};
use sailcycler::lambert::{solve, Branch, LambertSolution};
use sailcycler::Error;

const TAU: f64 = std::f64::consts::TAU;

// ---------------------------------------------------------------------------------------
// Independent reference: classical elements and Kepler's equation.
// ---------------------------------------------------------------------------------------

/// Classical orbital elements; `a < 0` with `e > 1` for hyperbolas. `anomaly` is the mean
/// anomaly `M` (ellipse) or the hyperbolic mean anomaly `N` (hyperbola) at epoch.
#[derive(Debug, Clone, Copy)]
struct Elements {
    a: f64,
    e: f64,
    i: f64,
    raan: f64,
    argp: f64,
    anomaly: f64,
}

/// Rotation perifocal → inertial, `R₃(Ω) R₁(i) R₃(ω)`.
fn perifocal_to_inertial(el: &Elements) -> Matrix3<f64> {
    let r3 = |t: f64| Matrix3::new(t.cos(), -t.sin(), 0.0, t.sin(), t.cos(), 0.0, 0.0, 0.0, 1.0);
    let r1 = |t: f64| Matrix3::new(1.0, 0.0, 0.0, 0.0, t.cos(), -t.sin(), 0.0, t.sin(), t.cos());
    r3(el.raan) * r1(el.i) * r3(el.argp)
}

/// `x − sin x` without cancellation near 0 (series `Σ (−1)ᵏ x^{2k+3}/(2k+3)!` for `|x| < 1`).
fn x_minus_sin(x: f64) -> f64 {
    if x.abs() >= 1.0 {
        return x - x.sin();
    }
    let mut term = x * x * x / 6.0;
    let mut sum = term;
    for k in 1..20 {
        let k = k as f64;
        term *= -x * x / ((2.0 * k + 2.0) * (2.0 * k + 3.0));
        sum += term;
    }
    sum
}

/// `sinh x − x` without cancellation near 0 (series `Σ x^{2k+3}/(2k+3)!` for `|x| < 1`).
fn sinh_minus_x(x: f64) -> f64 {
    if x.abs() >= 1.0 {
        return x.sinh() - x;
    }
    let mut term = x * x * x / 6.0;
    let mut sum = term;
    for k in 1..20 {
        let k = k as f64;
        term *= x * x / ((2.0 * k + 2.0) * (2.0 * k + 3.0));
        sum += term;
    }
    sum
}

/// State at mean anomaly `el.anomaly + n Δt`, from Kepler's equation `E − e sin E = M`
/// (ellipse) or `e sinh H − H = N` (hyperbola), solved by Newton to round-off. Written
/// without cancellation near the parabola: `E − e sin E = (1 − e)E + e(E − sin E)`,
/// `a(cos E − e) = q − 2a sin²(E/2)`, `r = q + 2ae sin²(E/2)` with `q = a(1 − e)`, and the
/// hyperbolic analogues.
fn reference_state(el: &Elements, dt: f64, mu: f64) -> Vector6<f64> {
    let pi = std::f64::consts::PI;
    let (p, v) = if el.e < 1.0 {
        let a = el.a;
        let q = a * (1.0 - el.e);
        let n = (mu / (a * a * a)).sqrt();
        let mut m = el.anomaly + n * dt;
        if m.abs() > pi {
            m = (m + pi).rem_euclid(TAU) - pi;
        }
        let mut ecc_anom = if el.e > 0.8 { pi.copysign(m) } else { m };
        for _ in 0..100 {
            let half = (0.5 * ecc_anom).sin();
            let residual = (1.0 - el.e) * ecc_anom + el.e * x_minus_sin(ecc_anom) - m;
            let step = residual / ((1.0 - el.e) + 2.0 * el.e * half * half);
            ecc_anom -= step;
            if step.abs() < 1e-16 * ecc_anom.abs().max(1e-300) {
                break;
            }
        }
        let (s, c) = ecc_anom.sin_cos();
        let half = (0.5 * ecc_anom).sin();
        let b = (1.0 - el.e * el.e).sqrt();
        let r = q + 2.0 * a * el.e * half * half;
        let k = (mu * a).sqrt() / r;
        (
            Vector3::new(q - 2.0 * a * half * half, a * b * s, 0.0),
            Vector3::new(-k * s, k * b * c, 0.0),
        )
    } else {
        let a = -el.a;
        let q = a * (el.e - 1.0);
        let n = (mu / (a * a * a)).sqrt();
        let m = el.anomaly + n * dt;
        let mut h = (2.0 * m / el.e).asinh();
        for _ in 0..100 {
            let half = (0.5 * h).sinh();
            let residual = (el.e - 1.0) * h + el.e * sinh_minus_x(h) - m;
            let step = residual / ((el.e - 1.0) + 2.0 * el.e * half * half);
            h -= step;
            if step.abs() < 1e-16 * h.abs().max(1e-300) {
                break;
            }
        }
        let half = (0.5 * h).sinh();
        let b = (el.e * el.e - 1.0).sqrt();
        let r = q + 2.0 * a * el.e * half * half;
        let k = (mu * a).sqrt() / r;
        (
            Vector3::new(q - 2.0 * a * half * half, a * b * h.sinh(), 0.0),
            Vector3::new(-k * h.sinh(), k * b * h.cosh(), 0.0),
        )
    };
    let rot = perifocal_to_inertial(el);
    let (p, v) = (rot * p, rot * v);
    Vector6::new(p.x, p.y, p.z, v.x, v.y, v.z)
}

/// Position and velocity errors relative to the reference magnitudes.
fn relative_errors(x: &Vector6<f64>, reference: &Vector6<f64>) -> (f64, f64) {
    let dr = (x.fixed_rows::<3>(0) - reference.fixed_rows::<3>(0)).norm();
    let dv = (x.fixed_rows::<3>(3) - reference.fixed_rows::<3>(3)).norm();
    (
        dr / reference.fixed_rows::<3>(0).norm(),
        dv / reference.fixed_rows::<3>(3).norm(),
    )
}

fn random_angles(rng: &mut ChaCha8Rng) -> (f64, f64, f64) {
    (
        rng.random_range(0.0..std::f64::consts::PI),
        rng.random_range(0.0..TAU),
        rng.random_range(0.0..TAU),
    )
}

fn random_ellipse(rng: &mut ChaCha8Rng, max_e: f64) -> Elements {
    let (i, raan, argp) = random_angles(rng);
    Elements {
        a: rng.random_range(0.3..5.0),
        e: rng.random_range(0.0..max_e),
        i,
        raan,
        argp,
        anomaly: rng.random_range(0.0..TAU),
    }
}

fn random_hyperbola(rng: &mut ChaCha8Rng) -> Elements {
    let (i, raan, argp) = random_angles(rng);
    Elements {
        a: -rng.random_range(0.3..5.0),
        e: rng.random_range(1.05..4.0),
        i,
        raan,
        argp,
        anomaly: rng.random_range(-3.0..3.0),
    }
}

fn period(a: f64, mu: f64) -> f64 {
    TAU * (a * a * a / mu).sqrt()
}

// ---------------------------------------------------------------------------------------
// Kepler propagation
// ---------------------------------------------------------------------------------------

#[test]
fn ellipses_match_keplers_equation_over_several_revolutions() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for mu in [1.0, 0.3] {
        for _ in 0..400 {
            let el = random_ellipse(&mut rng, 0.95);
            let dt = rng.random_range(-6.0..6.0) * period(el.a, mu);
            let x0 = reference_state(&el, 0.0, mu);
            let x = propagate(&x0, dt, mu).unwrap();
            let (er, ev) = relative_errors(&x, &reference_state(&el, dt, mu));
            assert!(er <= 1e-10 && ev <= 1e-10, "{el:?} dt={dt}: {er:e} {ev:e}");
        }
    }
}

#[test]
fn hyperbolas_match_hyperbolic_keplers_equation() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for _ in 0..400 {
        let el = random_hyperbola(&mut rng);
        let n = (1.0 / (-el.a).powi(3)).sqrt();
        let dt = rng.random_range(-20.0..20.0) / n;
        let x0 = reference_state(&el, 0.0, 1.0);
        let x = propagate(&x0, dt, 1.0).unwrap();
        let (er, ev) = relative_errors(&x, &reference_state(&el, dt, 1.0));
        assert!(er <= 1e-10 && ev <= 1e-10, "{el:?} dt={dt}: {er:e} {ev:e}");
    }
}

/// Fast swings through a close periapsis (large hyperbolic anomaly on both sides), where the
/// terms of the universal Kepler equation anchored at r₀ cancel by many orders of magnitude.
#[test]
fn close_hyperbolic_flybys_match_the_reference() {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    for _ in 0..300 {
        let (i, raan, argp) = random_angles(&mut rng);
        let e = 10f64.powf(rng.random_range(0.2..4.0));
        let a = -10f64.powf(rng.random_range(-5.0..-1.0));
        let h0: f64 = rng.random_range(3.0..12.0);
        let anomaly = -(e * h0.sinh() - h0);
        let el = Elements {
            a,
            e,
            i,
            raan,
            argp,
            anomaly,
        };
        let n = (1.0 / (-a).powi(3)).sqrt();
        let dt = rng.random_range(1.0..3.0) * (-anomaly) / n;
        let x0 = reference_state(&el, 0.0, 1.0);
        let x = propagate(&x0, dt, 1.0).unwrap();
        let (er, ev) = relative_errors(&x, &reference_state(&el, dt, 1.0));
        assert!(er <= 1e-10 && ev <= 1e-10, "{el:?} dt={dt}: {er:e} {ev:e}");
    }
}

#[test]
fn near_parabolic_arcs_match_the_reference() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for e in [0.999, 0.9999, 1.0001, 1.001] {
        for _ in 0..50 {
            let (i, raan, argp) = random_angles(&mut rng);
            // Periapsis radius q between 0.2 and 1.
            let q = rng.random_range(0.2..1.0);
            let el = Elements {
                a: q / (1.0 - e),
                e,
                i,
                raan,
                argp,
                anomaly: 0.0,
            };
            let dt = rng.random_range(-10.0..10.0);
            let x0 = reference_state(&el, 0.0, 1.0);
            let x = propagate(&x0, dt, 1.0).unwrap();
            let (er, ev) = relative_errors(&x, &reference_state(&el, dt, 1.0));
            assert!(er <= 1e-10 && ev <= 1e-10, "{el:?} dt={dt}: {er:e} {ev:e}");
        }
    }
}

#[test]
fn forward_then_backward_returns_to_start() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for k in 0..600 {
        let el = match k % 3 {
            0 => random_ellipse(&mut rng, 0.95),
            1 => random_hyperbola(&mut rng),
            _ => {
                let mut el = random_ellipse(&mut rng, 0.1);
                el.e = 0.99995 + 1e-4 * rng.random::<f64>();
                el.a = 0.5 / (1.0 - el.e);
                el
            }
        };
        let x0 = reference_state(&el, 0.0, 1.0);
        let dt = rng.random_range(-15.0..15.0);
        let x1 = propagate(&x0, dt, 1.0).unwrap();
        let back = propagate(&x1, -dt, 1.0).unwrap();
        let (er, ev) = relative_errors(&back, &x0);
        assert!(er <= 1e-11 && ev <= 1e-11, "{el:?} dt={dt}: {er:e} {ev:e}");
    }
}

#[test]
fn zero_time_of_flight_is_the_identity() {
    let x0 = Vector6::new(1.0, 0.2, -0.1, 0.1, 0.9, 0.3);
    let x = propagate(&x0, 0.0, 1.0).unwrap();
    assert!((x - x0).norm() <= 1e-15, "{x}");
}

#[test]
fn bad_input_is_an_error_not_nan() {
    let x0 = Vector6::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0);
    assert!(matches!(
        propagate(&Vector6::new(0.0, 0.0, 0.0, 0.0, 1.0, 0.0), 1.0, 1.0),
        Err(Error::InvalidInput { .. })
    ));
    assert!(matches!(
        propagate(&x0, f64::NAN, 1.0),
        Err(Error::InvalidInput { .. })
    ));
    assert!(matches!(
        propagate(&x0, 1.0, 0.0),
        Err(Error::InvalidInput { .. })
    ));
    assert!(matches!(
        propagate(&x0, 1.0, -1.0),
        Err(Error::InvalidInput { .. })
    ));
    let mut bad = x0;
    bad[4] = f64::INFINITY;
    assert!(matches!(
        propagate(&bad, 1.0, 1.0),
        Err(Error::InvalidInput { .. })
    ));
    // Radial fall into the centre: r → 0 is reported, not returned as NaN.
    let radial = Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    let fall_time = std::f64::consts::PI / 2.0 / 2f64.sqrt();
    match propagate(&radial, fall_time, 1.0) {
        Err(Error::Kepler(_)) => {}
        Ok(x) => assert!(x.iter().all(|e| e.is_finite()), "{x}"),
        Err(e) => panic!("unexpected error {e}"),
    }
    assert!(matches!(
        propagate_with_stm(&x0, f64::INFINITY, 1.0),
        Err(Error::InvalidInput { .. })
    ));
}

fn energy(x: &Vector6<f64>, mu: f64) -> f64 {
    let r = x.fixed_rows::<3>(0).norm();
    0.5 * x.fixed_rows::<3>(3).norm_squared() - mu / r
}

fn angular_momentum(x: &Vector6<f64>) -> Vector3<f64> {
    let r: Vector3<f64> = x.fixed_rows::<3>(0).into_owned();
    let v: Vector3<f64> = x.fixed_rows::<3>(3).into_owned();
    r.cross(&v)
}

fn seeded(cases: u32, seed: u64) -> ProptestConfig {
    ProptestConfig {
        cases,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(seeded(500, 5))]

    #[test]
    fn energy_and_angular_momentum_are_conserved(
        a in 0.3f64..5.0,
        e in 0.0f64..3.0,
        i in 0.0f64..3.1,
        raan in 0.0f64..TAU,
        argp in 0.0f64..TAU,
        anomaly in -2.0f64..2.0,
        dt in -40.0f64..40.0,
        mu in 0.1f64..3.0,
    ) {
        prop_assume!((e - 1.0).abs() > 1e-3);
        let a = if e < 1.0 { a } else { -a };
        let el = Elements { a, e, i, raan, argp, anomaly };
        let x0 = reference_state(&el, 0.0, mu);
        let x = propagate(&x0, dt, mu).unwrap();
        let e0 = energy(&x0, mu);
        let h0 = angular_momentum(&x0);
        prop_assert!((energy(&x, mu) - e0).abs() <= 1e-11 * (mu / x0.fixed_rows::<3>(0).norm()));
        prop_assert!((angular_momentum(&x) - h0).norm() <= 1e-11 * h0.norm());
    }
}

// ---------------------------------------------------------------------------------------
// State transition matrix
// ---------------------------------------------------------------------------------------

fn stm_cases() -> Vec<(Vector6<f64>, f64)> {
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let mut cases = Vec::new();
    for k in 0..60 {
        let el = if k % 2 == 0 {
            random_ellipse(&mut rng, 0.8)
        } else {
            random_hyperbola(&mut rng)
        };
        let dt = if el.e < 1.0 {
            rng.random_range(-3.0..3.0) * period(el.a, 1.0)
        } else {
            rng.random_range(-5.0..5.0)
        };
        cases.push((reference_state(&el, 0.0, 1.0), dt));
    }
    cases
}

fn max_abs(m: &Matrix6<f64>) -> f64 {
    m.iter().fold(0.0, |acc, e| acc.max(e.abs()))
}

#[test]
fn stm_matches_forward_ad_column_by_column() {
    for (x0, dt) in stm_cases() {
        let (x, stm) = propagate_with_stm(&x0, dt, 1.0).unwrap();
        assert!((x - propagate(&x0, dt, 1.0).unwrap()).norm() <= 1e-14 * x.norm());
        let mut ad = Matrix6::zeros();
        for j in 0..6 {
            let xd = SVector::<Dual64, 6>::from_fn(|i, _| {
                if i == j {
                    Dual64::from_re(x0[i]).derivative()
                } else {
                    Dual64::from_re(x0[i])
                }
            });
            let column = propagate(&xd, Dual64::from_re(dt), 1.0).unwrap();
            for i in 0..6 {
                ad[(i, j)] = column[i].eps;
            }
        }
        let err = max_abs(&(stm - ad)) / max_abs(&ad);
        assert!(err <= 1e-10, "x0={x0} dt={dt}: {err:e}");
    }
}

#[test]
fn stm_matches_central_finite_differences() {
    for (x0, dt) in stm_cases() {
        let (_, stm) = propagate_with_stm(&x0, dt, 1.0).unwrap();
        let mut fd = Matrix6::zeros();
        for j in 0..6 {
            let h = 1e-6 * x0.fixed_rows::<3>(if j < 3 { 0 } else { 3 }).norm();
            let mut xp = x0;
            let mut xm = x0;
            xp[j] += h;
            xm[j] -= h;
            let column =
                (propagate(&xp, dt, 1.0).unwrap() - propagate(&xm, dt, 1.0).unwrap()) / (2.0 * h);
            fd.set_column(j, &column);
        }
        let err = max_abs(&(stm - fd)) / max_abs(&stm);
        assert!(err <= 1e-6, "x0={x0} dt={dt}: {err:e}");
    }
}

#[test]
fn stm_is_symplectic() {
    let mut j = Matrix6::zeros();
    for k in 0..3 {
        j[(k, k + 3)] = 1.0;
        j[(k + 3, k)] = -1.0;
    }
    for (x0, dt) in stm_cases() {
        let (_, stm) = propagate_with_stm(&x0, dt, 1.0).unwrap();
        let err = max_abs(&(stm.transpose() * j * stm - j)) / max_abs(&stm).powi(2);
        assert!(err <= 1e-12, "x0={x0} dt={dt}: {err:e}");
    }
}

/// Second derivatives through `HyperDual64` match central differences of the STM, which
/// needs the derivative parts of `χ` to be converged to second order.
#[test]
fn second_derivatives_match_finite_differences_of_the_stm() {
    for (x0, dt) in stm_cases().into_iter().take(20) {
        for (i, j) in [(0, 0), (1, 4), (3, 5), (5, 2)] {
            let xh = SVector::<HyperDual64, 6>::from_fn(|k, _| {
                HyperDual64::new(
                    x0[k],
                    if k == i { 1.0 } else { 0.0 },
                    if k == j { 1.0 } else { 0.0 },
                    0.0,
                )
            });
            let hessian = propagate(&xh, HyperDual64::from(dt), 1.0)
                .unwrap()
                .map(|e| e.eps1eps2);
            let h = 1e-6 * x0.fixed_rows::<3>(if j < 3 { 0 } else { 3 }).norm();
            let mut xp = x0;
            let mut xm = x0;
            xp[j] += h;
            xm[j] -= h;
            let fd = (propagate_with_stm(&xp, dt, 1.0).unwrap().1.column(i)
                - propagate_with_stm(&xm, dt, 1.0).unwrap().1.column(i))
                / (2.0 * h);
            let err = (hessian - fd).norm() / fd.norm().max(1e-3);
            assert!(err <= 1e-5, "x0={x0} dt={dt} ({i},{j}): {err:e}");
        }
    }
}

#[test]
fn time_derivative_is_the_state_rate() {
    for (x0, dt) in stm_cases() {
        let x0d = x0.map(Dual64::from_re);
        let xt = propagate(&x0d, Dual64::from_re(dt).derivative(), 1.0).unwrap();
        let ad = xt.map(|e| e.eps);
        let rate = state_rate(&xt.map(|e| e.re), 1.0);
        assert!((ad - rate).norm() <= 1e-10 * rate.norm(), "{ad} vs {rate}");
        let h = 1e-5;
        let fd = (propagate(&x0, dt + h, 1.0).unwrap() - propagate(&x0, dt - h, 1.0).unwrap())
            / (2.0 * h);
        assert!((fd - rate).norm() <= 1e-6 * rate.norm(), "{fd} vs {rate}");
    }
}

// ---------------------------------------------------------------------------------------
// Lambert
// ---------------------------------------------------------------------------------------

/// Propagate `(r₁, v₁)` for `tof` and check arrival at `r₂` with velocity `v₂`.
fn assert_round_trip(r1: &Vector3<f64>, r2: &Vector3<f64>, tof: f64, mu: f64, s: &LambertSolution) {
    let x0 = Vector6::new(r1.x, r1.y, r1.z, s.v1.x, s.v1.y, s.v1.z);
    let x = propagate(&x0, tof, mu).unwrap();
    let dr = (x.fixed_rows::<3>(0) - r2).norm() / r2.norm();
    let dv = (x.fixed_rows::<3>(3) - s.v2).norm() / s.v2.norm();
    assert!(
        dr <= 1e-9 && dv <= 1e-9,
        "{s:?} r1={r1:?} r2={r2:?} tof={tof} mu={mu}: {dr:e} {dv:e}"
    );
}

/// The revolution count implied by the orbit: `M P < tof < (M + 1) P`.
fn assert_revolutions(r1: &Vector3<f64>, tof: f64, mu: f64, s: &LambertSolution) {
    let x0 = Vector6::new(r1.x, r1.y, r1.z, s.v1.x, s.v1.y, s.v1.z);
    let e = energy(&x0, mu);
    if e < 0.0 {
        let p = period(-mu / (2.0 * e), mu);
        let m = s.revs as f64;
        assert!(
            m * p < tof && tof < (m + 1.0) * p,
            "{s:?}: P = {p}, tof = {tof}"
        );
    } else {
        assert_eq!(s.revs, 0);
    }
}

fn assert_sense(r1: &Vector3<f64>, prograde: bool, s: &LambertSolution) {
    let hz = r1.cross(&s.v1).z;
    assert!(
        if prograde { hz > 0.0 } else { hz < 0.0 },
        "{s:?} prograde={prograde}"
    );
}

fn random_position(rng: &mut ChaCha8Rng) -> Vector3<f64> {
    let r = rng.random_range(0.5..3.0);
    let lon = rng.random_range(0.0..TAU);
    let lat = rng.random_range(-1.0f64..1.0).asin() * 0.8;
    Vector3::new(
        r * lat.cos() * lon.cos(),
        r * lat.cos() * lon.sin(),
        r * lat.sin(),
    )
}

#[test]
fn zero_rev_round_trips_prograde_and_retrograde() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut tested = 0;
    while tested < 1000 {
        let r1 = random_position(&mut rng);
        let r2 = random_position(&mut rng);
        if r1.normalize().cross(&r2.normalize()).norm() < 1e-3 {
            continue;
        }
        // From very short (hyperbolic) to long (x near −1) transfers.
        let tof = 10f64.powf(rng.random_range(-2.0..1.0));
        let mu = rng.random_range(0.5..2.0);
        for prograde in [true, false] {
            let sols = solve(&r1, &r2, tof, mu, prograde, 0).unwrap();
            assert_eq!(sols.len(), 1);
            assert_eq!(sols[0].revs, 0);
            assert_eq!(sols[0].branch, None);
            assert_round_trip(&r1, &r2, tof, mu, &sols[0]);
            assert_sense(&r1, prograde, &sols[0]);
        }
        tested += 1;
    }
}

#[test]
fn multi_rev_round_trips_both_branches() {
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let mut found = [0usize; 4];
    for _ in 0..300 {
        let r1 = random_position(&mut rng);
        let r2 = random_position(&mut rng);
        if r1.normalize().cross(&r2.normalize()).norm() < 1e-3 {
            continue;
        }
        let tof = rng.random_range(5.0..40.0);
        for prograde in [true, false] {
            let sols = solve(&r1, &r2, tof, 1.0, prograde, 3).unwrap();
            assert_eq!(sols.len() % 2, 1);
            for (k, s) in sols.iter().enumerate() {
                let expected_revs = (k as u32).div_ceil(2);
                assert_eq!(s.revs, expected_revs);
                let expected_branch = match k {
                    0 => None,
                    k if k % 2 == 1 => Some(Branch::Left),
                    _ => Some(Branch::Right),
                };
                assert_eq!(s.branch, expected_branch);
                assert_round_trip(&r1, &r2, tof, 1.0, s);
                assert_revolutions(&r1, tof, 1.0, s);
                assert_sense(&r1, prograde, s);
                found[s.revs as usize] += 1;
            }
            for pair in sols[1..].chunks(2) {
                assert!((pair[0].v1 - pair[1].v1).norm() > 1e-6, "branches coincide");
            }
        }
    }
    assert!(
        found.iter().all(|&n| n > 50),
        "too few multi-rev cases: {found:?}"
    );
}

#[test]
fn multi_rev_solutions_exist_only_above_the_minimum_time() {
    // Circular-orbit geometry r1 = r2 = 1, θ = 90°: a 1-rev transfer needs about one period.
    let r1 = Vector3::new(1.0, 0.0, 0.0);
    let r2 = Vector3::new(0.0, 1.0, 0.0);
    assert_eq!(solve(&r1, &r2, 2.0, 1.0, true, 3).unwrap().len(), 1);
    let many = solve(&r1, &r2, 4.0 * TAU, 1.0, true, 3).unwrap();
    assert_eq!(many.len(), 7);
    // max_revs caps the search.
    assert_eq!(solve(&r1, &r2, 4.0 * TAU, 1.0, true, 1).unwrap().len(), 3);
    // Exactly 1.25 circular periods: the 1-rev right/left pair contains the circle.
    let sols = solve(&r1, &r2, 1.25 * TAU, 1.0, true, 1).unwrap();
    assert_eq!(sols.len(), 3);
    let circular = sols[1..]
        .iter()
        .map(|s| (s.v1 - Vector3::new(0.0, 1.0, 0.0)).norm())
        .fold(f64::INFINITY, f64::min);
    assert!(circular <= 1e-9, "no 1-rev circular solution: {circular:e}");
}

/// Curtis, "Orbital Mechanics for Engineering Students", Example 5.2:
/// r1 = (5000, 10000, 2100) km, r2 = (−14600, 2500, 7000) km, Δt = 1 h, μ = 398600 km³/s²
/// ⇒ v1 = (−5.9925, 1.9254, 3.2456) km/s, v2 = (−3.3125, −4.1966, −0.38529) km/s.
#[test]
fn curtis_example_5_2() {
    let r1 = Vector3::new(5000.0, 10000.0, 2100.0);
    let r2 = Vector3::new(-14600.0, 2500.0, 7000.0);
    let sols = solve(&r1, &r2, 3600.0, 398600.0, true, 0).unwrap();
    let v1 = Vector3::new(-5.9925, 1.9254, 3.2456);
    let v2 = Vector3::new(-3.3125, -4.1966, -0.38529);
    assert!((sols[0].v1 - v1).norm() <= 1e-4, "{}", sols[0].v1);
    assert!((sols[0].v2 - v2).norm() <= 1e-4, "{}", sols[0].v2);
}

/// Vallado, "Fundamentals of Astrodynamics and Applications" (4th ed.), Example 7-5:
/// r0 = 15945.34 î km, r = 12214.83899 î + 10249.46731 ĵ km, Δt = 76 min, short way,
/// μ = 398600.4418 km³/s² ⇒ v0 = (2.058913, 2.915965, 0) km/s, v = (−3.451565, 0.910315, 0) km/s.
#[test]
fn vallado_example_7_5() {
    let r1 = Vector3::new(15945.34, 0.0, 0.0);
    let r2 = Vector3::new(12214.83899, 10249.46731, 0.0);
    let sols = solve(&r1, &r2, 76.0 * 60.0, 398600.4418, true, 0).unwrap();
    let v1 = Vector3::new(2.058913, 2.915965, 0.0);
    let v2 = Vector3::new(-3.451565, 0.910315, 0.0);
    assert!((sols[0].v1 - v1).norm() <= 2e-6, "{}", sols[0].v1);
    assert!((sols[0].v2 - v2).norm() <= 2e-6, "{}", sols[0].v2);
}

#[test]
fn lambert_rejects_undefined_problems() {
    let r1 = Vector3::new(1.0, 0.0, 0.0);
    let r2 = Vector3::new(0.0, 1.5, 0.0);
    let zero = Vector3::zeros();
    for tof in [0.0, -1.0, f64::NAN] {
        assert!(matches!(
            solve(&r1, &r2, tof, 1.0, true, 0),
            Err(Error::InvalidInput { .. })
        ));
    }
    assert!(matches!(
        solve(&zero, &r2, 1.0, 1.0, true, 0),
        Err(Error::InvalidInput { .. })
    ));
    assert!(matches!(
        solve(&r1, &zero, 1.0, 1.0, true, 0),
        Err(Error::InvalidInput { .. })
    ));
    assert!(matches!(
        solve(&r1, &r2, 1.0, 0.0, true, 0),
        Err(Error::InvalidInput { .. })
    ));
    // Transfer angle 0 and π.
    assert!(matches!(
        solve(&r1, &(r1 * 2.0), 1.0, 1.0, true, 0),
        Err(Error::Lambert(_))
    ));
    assert!(matches!(
        solve(&r1, &(r1 * -1.3), 1.0, 1.0, true, 0),
        Err(Error::Lambert(_))
    ));
}

#[test]
fn lambert_solutions_are_finite_for_hard_geometries() {
    // Near-π transfer, very long multi-rev, very short hyperbolic.
    let r1 = Vector3::new(1.0, 0.0, 0.0);
    let cases = [
        (Vector3::new(-1.2, 1e-6, 0.0), 3.0, 2),
        (Vector3::new(0.3, 2.0, 0.5), 200.0, 3),
        (Vector3::new(0.0, 1.0, 0.0), 0.02, 0),
    ];
    for (r2, tof, revs) in cases {
        for prograde in [true, false] {
            for s in solve(&r1, &r2, tof, 1.0, prograde, revs).unwrap() {
                assert!(s.v1.iter().chain(s.v2.iter()).all(|e| e.is_finite()));
                let x0 = Vector6::new(r1.x, r1.y, r1.z, s.v1.x, s.v1.y, s.v1.z);
                let x = propagate(&x0, tof, 1.0).unwrap();
                let dr = (x.fixed_rows::<3>(0) - r2).norm() / r2.norm();
                assert!(dr <= 1e-7, "{s:?}: {dr:e}");
            }
        }
    }
}
