//! Core physics and Jacobian tests (dynamics, propagation, ZOH_α leg).

use nalgebra::{SVector, Vector3, Vector6};
use num_dual::HyperDual64;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sailcycler::check::{check_rhs, GridLeg, Thresholds};
use sailcycler::dynamics::{rhs, rhs_jacobians, sail_acceleration, SailControl};
use sailcycler::leg::{mismatch, LegShape};
use sailcycler::propagate::{propagate_segment, propagate_segment_stm, Tolerances};
use sailcycler::system::ephemeris::Elements;
use sailcycler::Error;

fn random_state(rng: &mut ChaCha8Rng) -> Vector6<f64> {
    let r = Vector3::new(
        rng.random_range(-1.5..1.5),
        rng.random_range(-1.5..1.5),
        rng.random_range(-0.3..0.3),
    );
    let v = Vector3::new(
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-0.3..0.3),
    );
    Vector6::new(r[0] + 0.3, r[1], r[2], v[0], v[1], v[2])
}

fn random_control(rng: &mut ChaCha8Rng) -> SailControl<f64> {
    SailControl {
        cone: rng.random_range(0.0..1.5),
        clock: rng.random_range(-3.1..3.1),
        beta: rng.random_range(0.0..0.2),
    }
}

#[test]
fn rhs_jacobians_match_ad_to_1e12_and_fd() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for _ in 0..200 {
        let x = random_state(&mut rng);
        let u = random_control(&mut rng);
        for b in check_rhs(&x, &u).unwrap() {
            assert!(
                b.rel_ad <= 1e-12,
                "{} vs AD: rel {:e} at x = {x:?}",
                b.name,
                b.rel_ad
            );
            assert!(b.passes_fd(&Thresholds::RHS), "{} vs FD: {b:?}", b.name);
        }
    }
}

#[test]
fn hyperdual_second_derivatives_match_fd_of_analytic_jacobian() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for _ in 0..20 {
        let x = random_state(&mut rng);
        let u = random_control(&mut rng);
        let h = 1e-5;
        for i in 0..6 {
            for j in 0..6 {
                let xh = SVector::<HyperDual64, 6>::from_fn(|k, _| {
                    HyperDual64::new(
                        x[k],
                        if k == i { 1.0 } else { 0.0 },
                        if k == j { 1.0 } else { 0.0 },
                        0.0,
                    )
                });
                let uh = SailControl {
                    cone: u.cone.into(),
                    clock: u.clock.into(),
                    beta: u.beta.into(),
                };
                let f2 = rhs(&xh, &uh).unwrap();
                let mut xp = x;
                xp[j] += h;
                let mut xm = x;
                xm[j] -= h;
                let jp = rhs_jacobians(&xp, &u).unwrap().dfdx();
                let jm = rhs_jacobians(&xm, &u).unwrap().dfdx();
                for k in 0..6 {
                    let fd = (jp[(k, i)] - jm[(k, i)]) / (2.0 * h);
                    let hd = f2[k].eps1eps2;
                    assert!(
                        (fd - hd).abs() <= 1e-6 * (1.0 + hd.abs()),
                        "d2 f{k}/dx{i}dx{j}: hyperdual {hd} vs fd {fd}"
                    );
                }
            }
        }
    }
}

#[test]
fn sail_pushes_away_from_the_star() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..1000 {
        let x = random_state(&mut rng);
        let u = random_control(&mut rng);
        let a = sail_acceleration(&x, &u).unwrap();
        let ur = Vector3::new(x[0], x[1], x[2]).normalize();
        let radial = a.dot(&ur);
        assert!(
            radial >= 0.0,
            "sail acceleration has a sunward component {radial}"
        );
        // and its magnitude: β cos³a/r² radially
        let r2 = x.fixed_rows::<3>(0).norm_squared();
        assert!((radial - u.beta * u.cone.cos().powi(3) / r2).abs() < 1e-14);
    }
    // face-on sail at 1 AU: the acceleration is exactly β radially outward
    let x = Vector6::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0);
    let a = sail_acceleration(
        &x,
        &SailControl {
            cone: 0.0,
            clock: 0.3,
            beta: 0.05,
        },
    )
    .unwrap();
    assert!((a - Vector3::new(0.05, 0.0, 0.0)).norm() < 1e-16);
}

#[test]
fn clock_angle_convention() {
    // c = π/2 tilts the normal towards û_t (prograde), c = 0 towards û_h (orbit normal).
    let x = Vector6::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0); // û_r = x̂, û_t = ŷ, û_h = ẑ
    let a = sail_acceleration(
        &x,
        &SailControl {
            cone: 0.5,
            clock: std::f64::consts::FRAC_PI_2,
            beta: 1.0,
        },
    )
    .unwrap();
    assert!(a[1] > 0.0 && a[2].abs() < 1e-15);
    let a = sail_acceleration(
        &x,
        &SailControl {
            cone: 0.5,
            clock: 0.0,
            beta: 1.0,
        },
    )
    .unwrap();
    assert!(a[2] > 0.0 && a[1].abs() < 1e-15);
}

#[test]
fn singular_frame_is_an_error_not_nan() {
    let u = SailControl {
        cone: 0.3,
        clock: 0.1,
        beta: 0.05,
    };
    let radial = Vector6::new(1.0, 0.0, 0.0, 0.5, 0.0, 0.0);
    assert!(matches!(rhs(&radial, &u), Err(Error::SingularFrame(_))));
    assert!(matches!(
        rhs_jacobians(&radial, &u),
        Err(Error::SingularFrame(_))
    ));
    let origin = Vector6::new(0.0, 0.0, 0.0, 0.0, 1.0, 0.0);
    assert!(matches!(rhs(&origin, &u), Err(Error::SingularFrame(_))));
    // propagation reports it too
    let r = propagate_segment_stm(&radial, &u, 0.0, 1.0, &Tolerances::new(1e-10), None);
    assert!(r.is_err());
}

#[test]
fn keplerian_limit_matches_analytic_kepler_over_a_revolution() {
    let el = Elements {
        a: 1.3,
        e: 0.25,
        i: 0.3,
        raan: 0.7,
        argp: 1.1,
        nu0: 0.4,
    };
    let x0 = el.state_at(0.0).rv();
    let period = el.period();
    let expected = el.state_at(period * 1.0).rv();
    let tol = Tolerances::new(1e-13);
    for u in [
        SailControl {
            cone: 0.4,
            clock: 0.2,
            beta: 0.0,
        }, // β = 0
        SailControl {
            cone: std::f64::consts::FRAC_PI_2,
            clock: 0.2,
            beta: 0.3,
        }, // edge-on
    ] {
        let x = propagate_segment(&x0, &u, 0.0, period, &tol).unwrap();
        let err = (x - expected).norm();
        assert!(err <= 1e-10, "Kepler limit error {err:e} for {u:?}");
    }
}

#[test]
fn forward_then_backward_returns_to_start() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let tol = Tolerances::new(1e-13);
    for _ in 0..20 {
        let x = Vector6::new(1.0, 0.1, 0.0, -0.1, 1.0, 0.05);
        let u = random_control(&mut rng);
        let t = rng.random_range(0.5..5.0);
        let fwd = propagate_segment(&x, &u, 0.0, t, &tol).unwrap();
        let back = propagate_segment(&fwd, &u, t, 0.0, &tol).unwrap();
        assert!((back - x).norm() <= 1e-10, "{:e}", (back - x).norm());
        // and the STM of the round trip is the identity
        let s1 = propagate_segment_stm(&x, &u, 0.0, t, &tol, None).unwrap();
        let s2 = propagate_segment_stm(&s1.x, &u, t, 0.0, &tol, None).unwrap();
        assert!((s2.phi * s1.phi - nalgebra::Matrix6::identity()).norm() < 1e-9);
    }
}

#[test]
fn cut_limits_are_pure_forward_and_pure_backward() {
    let leg = GridLeg::benchmark();
    let tol = Tolerances::new(1e-12);
    let times = leg.times();
    let n = leg.shape.n_seg;
    let inp = leg.input(&times);
    let mut xf = leg.x0;
    for i in 0..n {
        let u = SailControl {
            cone: leg.controls[i][0],
            clock: leg.controls[i][1],
            beta: leg.beta,
        };
        xf = propagate_segment(&xf, &u, times[i], times[i + 1], &tol).unwrap();
    }
    let mut xb = leg.x1;
    for i in (0..n).rev() {
        let u = SailControl {
            cone: leg.controls[i][0],
            clock: leg.controls[i][1],
            beta: leg.beta,
        };
        xb = propagate_segment(&xb, &u, times[i + 1], times[i], &tol).unwrap();
    }
    let fwd = mismatch(&LegShape::new(n, 1.0).unwrap(), &inp, &tol).unwrap();
    let bck = mismatch(&LegShape::new(n, 0.0).unwrap(), &inp, &tol).unwrap();
    // same integrator, same tolerance; only the step sequences differ (step hints)
    assert!((fwd - (leg.x1 - xf)).norm() < 1e-10);
    assert!((bck - (xb - leg.x0)).norm() < 1e-10);
    assert_eq!(LegShape::new(n, 1.0).unwrap().n_fwd(), n);
    assert_eq!(LegShape::new(n, 0.0).unwrap().n_fwd(), 0);
    assert_eq!(LegShape::new(n, 0.5).unwrap().n_fwd(), 5);
    assert_eq!(LegShape::new(7, 0.5).unwrap().n_fwd(), 3);
    assert!(LegShape::new(0, 0.5).is_err());
    assert!(LegShape::new(3, 1.5).is_err());
}

#[test]
fn leg_jacobians_match_ad_and_fd() {
    // Analytic and AD at tol 1e-13; FD: central differences, step 1e-5, integrator at 1e-13.
    // Thresholds (Thresholds::PROPAGATED): relative to each block's largest entry 1e-6 for
    // both, or absolute 1e-10 (AD) / 1e-8 (FD) for blocks that vanish.
    let tol = Tolerances::new(1e-13);
    let mut legs = vec![GridLeg::benchmark()];
    for seed in 0..6 {
        legs.push(GridLeg::random(seed, 3 + seed as usize).unwrap());
    }
    for (k, leg) in legs.iter().enumerate() {
        for cut in [0.0, 0.5, 1.0, leg.shape.cut] {
            let mut leg = leg.clone();
            leg.shape.cut = cut;
            for b in leg.check(&tol, &tol, 1e-5).unwrap() {
                assert!(
                    b.passes_ad(&Thresholds::PROPAGATED),
                    "leg {k} cut {cut}: vs AD {b:?}"
                );
                assert!(
                    b.passes_fd(&Thresholds::PROPAGATED),
                    "leg {k} cut {cut}: vs FD {b:?}"
                );
            }
            let b = leg.check_node_times(&tol, 1e-5).unwrap();
            let t = Thresholds::PROPAGATED;
            assert!(
                b.passes_ad(&t) && b.passes_fd(&t),
                "leg {k} cut {cut}: {b:?}"
            );
        }
    }
}

#[test]
fn time_shift_invariance_of_a_leg() {
    // With fixed boundary states the dynamics are autonomous: Σ_i ∂mc/∂t_i = 0.
    let leg = GridLeg::random(11, 6).unwrap();
    let (jac, _) = leg.analytic(&Tolerances::new(1e-12)).unwrap();
    let sum: Vector6<f64> = jac.d_times.iter().sum();
    let scale = jac.d_times.iter().map(|v| v.amax()).fold(0.0, f64::max);
    assert!(sum.amax() <= 1e-9 * scale.max(1.0), "Σ ∂mc/∂t_i = {sum:?}");
}
