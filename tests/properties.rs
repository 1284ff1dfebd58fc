//! Property-based tests (proptest, fixed seed, no failure-persistence files: every run
//! explores the same cases, and a failure is reproduced by re-running).
//!
//! Properties over whole input domains, complementing the fixed-case tests of
//! `tests/core.rs`: the softmax grid (durations, its Jacobian and chain rule), the
//! ephemerides' time derivatives, the sail's outward push, and the RHS Jacobians.

use nalgebra::{SMatrix, SVector, Vector3, Vector6};
use num_dual::{Dual64, HyperDual64};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, RngSeed};
use sailcycler::check::{check_rhs, Thresholds};
use sailcycler::dynamics::{
    acceleration_second, sail_acceleration, steered_rhs, steered_rhs_jacobians, AccelerationSecond,
    SailControl, Steering,
};
use sailcycler::leg::grid;
use sailcycler::system::ephemeris::Elements;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

fn config() -> Config {
    Config {
        cases: 256,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(20261214),
        failure_persistence: None,
        ..Config::default()
    }
}

/// `(t_s, T, logits)`: start in [−100, 100], duration in [1e-3, 100], 1–20 logits in [−10, 10].
fn grid_inputs() -> impl Strategy<Value = (f64, f64, Vec<f64>)> {
    (
        -100.0..100.0f64,
        1e-3..100.0f64,
        prop::collection::vec(-10.0..10.0f64, 1..=20),
    )
}

/// A state between 0.2 and 5 AU with an arbitrary velocity that is not (nearly) radial.
fn state() -> impl Strategy<Value = Vector6<f64>> {
    (
        prop::array::uniform3(-3.0..3.0f64),
        prop::array::uniform3(-2.0..2.0f64),
    )
        .prop_filter("|r| ≥ 0.2 and r × v well away from 0", |(r, v)| {
            let (r, v) = (Vector3::from(*r), Vector3::from(*v));
            r.norm() >= 0.2 && r.cross(&v).norm() >= 1e-3 * r.norm() * v.norm() && v.norm() > 1e-3
        })
        .prop_map(|(r, v)| Vector6::new(r[0], r[1], r[2], v[0], v[1], v[2]))
}

/// Controls with the cone anywhere in [0, π/2] (both ends included), any clock, β in [0, 1].
fn control() -> impl Strategy<Value = SailControl<f64>> {
    (
        prop_oneof![Just(0.0), Just(FRAC_PI_2), 0.0..=FRAC_PI_2],
        -TAU..TAU,
        0.0..1.0f64,
    )
        .prop_map(|(cone, clock, beta)| SailControl { cone, clock, beta })
}

/// A direction in `z = (r, v, cone, clock, β)`, components in [−1, 1].
fn direction() -> impl Strategy<Value = SVector<f64, 9>> {
    prop::array::uniform9(-1.0..1.0f64).prop_map(SVector::from)
}

fn elements() -> impl Strategy<Value = Elements> {
    (
        0.3..5.0f64,
        0.0..0.9f64,
        -PI..PI,
        -TAU..TAU,
        -TAU..TAU,
        -PI..PI,
    )
        .prop_map(|(a, e, i, raan, argp, nu0)| Elements {
            a,
            e,
            i,
            raan,
            argp,
            nu0,
        })
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn softmax_durations_are_positive_and_sum_to_the_duration((t_s, duration, w) in grid_inputs()) {
        let sigma = grid::softmax(&w);
        prop_assert!(sigma.iter().all(|&s| s > 0.0));
        prop_assert!((sigma.iter().sum::<f64>() - 1.0).abs() <= 1e-14);
        let t = grid::node_times(t_s, duration, &w);
        prop_assert_eq!(t.len(), w.len() + 1);
        prop_assert_eq!(t[0], t_s);
        let dt: Vec<f64> = t.windows(2).map(|p| p[1] - p[0]).collect();
        prop_assert!(dt.iter().all(|&d| d > 0.0), "durations {:?}", dt);
        let total: f64 = dt.iter().sum();
        prop_assert!((total - duration).abs() <= 1e-13 * (t_s.abs() + duration), "Σ Δt = {} vs T = {}", total, duration);
    }

    #[test]
    fn softmax_grid_jacobian_equals_ad((t_s, duration, w) in grid_inputs()) {
        let n = w.len();
        let sigma = grid::softmax(&w);
        let d_w = grid::node_time_logit_jacobian(duration, &sigma);
        let d_t = grid::partial_sums(&sigma);
        let lift = |k: Option<usize>| -> Vec<Dual64> {
            w.iter().enumerate().map(|(j, &x)| Dual64::new(x, if Some(j) == k { 1.0 } else { 0.0 })).collect()
        };
        let tol = 1e-14 * duration.max(1.0) * 4.0;
        // ∂t_i/∂T
        let by_t = grid::node_times(Dual64::from(t_s), Dual64::new(duration, 1.0), &lift(None));
        for i in 0..=n {
            prop_assert!((by_t[i].eps - d_t[i]).abs() <= 1e-15 * 4.0, "∂t_{}/∂T: AD {} vs S_i {}", i, by_t[i].eps, d_t[i]);
        }
        // ∂t_i/∂w_j
        for j in 0..n {
            let by_w = grid::node_times(Dual64::from(t_s), Dual64::from(duration), &lift(Some(j)));
            for (i, (ad, row)) in by_w.iter().zip(&d_w).enumerate() {
                prop_assert!((ad.eps - row[j]).abs() <= tol, "∂t_{}/∂w_{}: AD {} vs {}", i, j, ad.eps, row[j]);
            }
        }
    }

    #[test]
    fn chain_to_grid_equals_the_explicit_sum((_t_s, duration, w) in grid_inputs(), g_seed in prop::collection::vec(-1.0..1.0f64, 21)) {
        let n = w.len();
        let sigma = grid::softmax(&w);
        let g = &g_seed[..=n];
        let (d_start, d_duration, d_w) = grid::chain_to_grid(duration, &sigma, g);
        let jac = grid::node_time_logit_jacobian(duration, &sigma);
        let s = grid::partial_sums(&sigma);
        let scale = g.iter().map(|x| x.abs()).sum::<f64>() * duration.max(1.0);
        prop_assert!((d_start - g.iter().sum::<f64>()).abs() <= 1e-14 * scale.max(1.0));
        let explicit_t: f64 = (0..=n).map(|i| g[i] * s[i]).sum();
        prop_assert!((d_duration - explicit_t).abs() <= 1e-14 * scale.max(1.0));
        for j in 0..n {
            let explicit: f64 = (0..=n).map(|i| g[i] * jac[i][j]).sum();
            prop_assert!((d_w[j] - explicit).abs() <= 1e-13 * scale.max(1.0), "w_{}: {} vs {}", j, d_w[j], explicit);
        }
    }

    #[test]
    fn ephemeris_velocity_and_acceleration_are_time_derivatives(el in elements(), t in -50.0..50.0f64) {
        let s = el.state_at(t);
        let d = el.state_at(Dual64::new(t, 1.0));
        for k in 0..3 {
            // the dual and the real evaluation may round differently in the last bits
            prop_assert!((d.r[k].re - s.r[k]).abs() <= 1e-14 * s.r.norm());
            prop_assert!((d.r[k].eps - s.v[k]).abs() <= 1e-12 * s.v.norm(), "dr/dt {} vs v {} ({:?}, t = {})", d.r[k].eps, s.v[k], el, t);
            prop_assert!((d.v[k].eps - s.a[k]).abs() <= 1e-12 * s.a.norm(), "dv/dt {} vs a {} ({:?}, t = {})", d.v[k].eps, s.a[k], el, t);
        }
    }

    #[test]
    fn sail_acceleration_never_points_sunward(x in state(), u in control()) {
        // a·û_r = β cos³a/|r|² ≥ 0 exactly; in floating point the û_t and û_h parts of n̂
        // contribute rounding of order ε|a| (visible only edge-on, at a = π/2 where the
        // exact value is ~1e-50), so the bound allows 4ε|a| below zero.
        let a = sail_acceleration(&x, &u).unwrap();
        let ur = Vector3::new(x[0], x[1], x[2]).normalize();
        let radial = a.dot(&ur);
        prop_assert!(radial >= -4.0 * f64::EPSILON * a.norm(), "radial component {:e} of {:?} at {:?}, {:?}", radial, a, x, u);
        let r2 = x.fixed_rows::<3>(0).norm_squared();
        let exact = u.beta * u.cone.cos().powi(3) / r2;
        prop_assert!((radial - exact).abs() <= 4.0 * f64::EPSILON * (a.norm() + exact), "{:e} vs β cos³a/r² = {:e}", radial, exact);
    }

    #[test]
    fn rhs_jacobians_equal_ad(x in state(), u in control()) {
        for b in check_rhs(&x, &u).unwrap() {
            prop_assert!(b.passes_ad(&Thresholds::RHS), "{:?} at {:?}, {:?}", b, x, u);
        }
    }

    #[test]
    fn acceleration_second_derivatives_equal_hyperdual_and_dual(
        x in state(), u in control(), p in direction(), q in direction()
    ) {
        let new = acceleration_second(&x, &u, &p, &q).unwrap();
        // hyper-dual: ε₁ along p, ε₂ along q through the generic right-hand side
        let hd = |i: usize| HyperDual64::new(x[i], p[i], q[i], 0.0);
        let xh = SVector::<HyperDual64, 6>::from_fn(|i, _| hd(i));
        let uh = SailControl {
            cone: HyperDual64::new(u.cone, p[6], q[6], 0.0),
            clock: HyperDual64::new(u.clock, p[7], q[7], 0.0),
            beta: HyperDual64::new(u.beta, p[8], q[8], 0.0),
        };
        let f = steered_rhs(&xh, &Steering::new(&uh)).unwrap();
        let by_hd = Vector3::new(f[3].eps1eps2, f[4].eps1eps2, f[5].eps1eps2);
        // dual along q through the hand-derived Jacobians, applied to p
        let xd = SVector::<Dual64, 6>::from_fn(|i, _| Dual64::new(x[i], q[i]));
        let ud = SailControl {
            cone: Dual64::new(u.cone, q[6]),
            clock: Dual64::new(u.clock, q[7]),
            beta: Dual64::new(u.beta, q[8]),
        };
        let j = steered_rhs_jacobians(&xd, &Steering::new(&ud)).unwrap();
        let by_dual = Vector3::from_fn(|i, _| {
            (0..3)
                .map(|k| {
                    j.dacc_dr[(i, k)].eps * p[k]
                        + j.dacc_dv[(i, k)].eps * p[3 + k]
                        + j.dacc_du[(i, k)].eps * p[6 + k]
                })
                .sum::<f64>()
        });
        // scale: the size of the individual terms (ρ⁻⁵-ish near the star), so that
        // cancellation to a small result is not counted as a relative error
        let rho = x.fixed_rows::<3>(0).norm();
        let scale = by_hd.norm() + 1e-3 * p.norm() * q.norm() * (1.0 + x.norm().powi(2)) / rho.powi(5);
        prop_assert!((new - by_hd).norm() <= 1e-12 * scale, "vs hyper-dual: {:?} vs {:?} at {:?}, {:?}", new, by_hd, x, u);
        prop_assert!((new - by_dual).norm() <= 1e-12 * scale, "vs dual: {:?} vs {:?} at {:?}, {:?}", new, by_dual, x, u);
    }

    /// The contraction `ℓ·∂²v'/∂z_a∂z_b` of the adjoint-contracted second-order pass equals
    /// `ℓ·` the vector form, in the general and in the short form (no control part in `a`).
    #[test]
    fn contracted_second_derivatives_equal_the_vector_form(
        x in state(), u in control(), p in direction(), q in direction(), l in direction()
    ) {
        let mut dirs = SMatrix::<f64, 9, 3>::from_columns(&[p, q, q]);
        for m in 6..9 {
            dirs[(m, 2)] = 0.0;
        }
        let s = Steering::new(&u);
        let second = AccelerationSecond::new(&x, &s, &s.sail_rth_duu(), &dirs).unwrap();
        let ell = Vector3::new(l[0], l[1], l[2]);
        let c = second.contract(&ell);
        for (a, b) in [(0, 1), (1, 0), (0, 0), (1, 1), (2, 1), (2, 0), (2, 2)] {
            let vector = ell.dot(&second.pair(a, b));
            let contracted = if a == 2 { c.pair_without_control(a, b) } else { c.pair(a, b) };
            // scale: the size of the terms, as in the vector-form test above
            let terms = ell.norm() * (second.pair(a, b).norm()
                + 1e-3 * dirs.column(a).norm() * dirs.column(b).norm()
                    * (1.0 + x.norm().powi(2)) / x.fixed_rows::<3>(0).norm().powi(5));
            prop_assert!(
                (contracted - vector).abs() <= 1e-12 * terms,
                "pair ({a}, {b}): {contracted:e} vs {vector:e} at {:?}, {:?}", x, u
            );
        }
    }

    /// The short form for a direction without a control part (a column of Φ in the
    /// second-order pass) equals the general one bit for bit, with and without a control
    /// part of the other direction.
    #[test]
    fn second_derivatives_without_control_equal_the_general_form(
        x in state(), u in control(), p in direction(), q in direction()
    ) {
        let mut dirs = SMatrix::<f64, 9, 3>::from_columns(&[p, q, q]);
        for m in 6..9 {
            dirs[(m, 0)] = 0.0;
            dirs[(m, 2)] = 0.0;
        }
        let s = Steering::new(&u);
        let second = AccelerationSecond::new(&x, &s, &s.sail_rth_duu(), &dirs).unwrap();
        for (a, b) in [(0, 1), (0, 2), (0, 0), (2, 1)] {
            let general = second.pair(a, b);
            let short = second.pair_without_control(a, b);
            prop_assert!(
                general.iter().zip(short.iter()).all(|(g, h)| g == h),
                "pair ({a}, {b}): {:?} vs {:?}", general, short
            );
        }
    }
}
