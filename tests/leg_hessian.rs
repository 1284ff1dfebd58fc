//! Exact second-order sensitivities of the ZOH_α leg (`leg::hessian`): `∇²(λᵀ mc)` over the
//! leg inputs against hyper-dual second derivatives of the generic mismatch and against
//! central differences of the analytic Jacobian, on random legs with every cut (all
//! forward, all backward, split), and its gradient against the analytic Jacobian; and the
//! adjoint-contracted second-order pass of one segment against nine `Dual64` passes of the
//! variational equations (one seeded on each start-state component and control).

use nalgebra::{SMatrix, SVector, Vector6};
use num_dual::Dual64;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sailcycler::check::{GridLeg, LEG_HESSIAN};
use sailcycler::dynamics::SailControl;
use sailcycler::leg::LegShape;
use sailcycler::propagate::{
    pair_index, propagate_adjoint_second_order, propagate_variational, IntegrationStats, Tolerances,
};

#[test]
fn leg_hessian_matches_hyperdual_and_differences_of_the_jacobian() {
    let tol = Tolerances::new(1e-12);
    for (seed, n_seg) in [(1, 4), (2, 3), (3, 5), (4, 4), (5, 2), (6, 1)] {
        let leg = GridLeg::random(seed, n_seg).unwrap();
        for cut in [0.0, 0.5, 1.0] {
            let leg = GridLeg {
                shape: LegShape::new(n_seg, cut).unwrap(),
                ..leg.clone()
            };
            for b in leg.check_hessian(&tol, 1e-5, seed).unwrap() {
                eprintln!("seed {seed} n {n_seg} cut {cut}: {b:?}");
                assert!(b.passes_ad(&LEG_HESSIAN), "seed {seed} cut {cut}: {b:?}");
                assert!(b.passes_fd(&LEG_HESSIAN), "seed {seed} cut {cut}: {b:?}");
            }
        }
    }
}

/// The second derivatives `∂[Φ Ψ]_{r,m}/∂(x, u)_dir` of one segment the way `LegHessian`
/// computed them before the single-pass second-order propagation: nine propagations of the
/// variational equations in `Dual64`, one seeded on each start-state component and control.
/// Returns `[x Φ Ψ]` (real parts) and `d[(r, m, dir)]` as `[[[f64; 9]; 9]; 6]`.
fn nine_dual_passes(
    x: &Vector6<f64>,
    u: &SailControl<f64>,
    t_a: f64,
    t_b: f64,
    tol: &Tolerances,
    hint: Option<f64>,
) -> (SMatrix<f64, 6, 10>, [[[f64; 9]; 9]; 6], IntegrationStats) {
    let mut d = [[[0.0; 9]; 9]; 6];
    let mut re = SMatrix::<f64, 6, 10>::zeros();
    let mut st = IntegrationStats::default();
    for dir in 0..9 {
        let seed = |k: usize, v: f64| Dual64::new(v, f64::from(k == dir));
        let xd = SVector::<Dual64, 6>::from_fn(|k, _| seed(k, x[k]));
        let ud = SailControl {
            cone: seed(6, u.cone),
            clock: seed(7, u.clock),
            beta: seed(8, u.beta),
        };
        let (y, stats) = propagate_variational(&xd, &ud, t_a, t_b, tol, hint).unwrap();
        re = y.map(|v| v.re);
        st = stats;
        for (r, dr) in d.iter_mut().enumerate() {
            for (m, drm) in dr.iter_mut().enumerate() {
                drm[dir] = y[(r, 1 + m)].eps;
            }
        }
    }
    (re, d, st)
}

#[test]
fn contracted_second_order_pass_equals_nine_dual_passes() {
    let tol = Tolerances::new(1e-12);
    let mut rng = ChaCha8Rng::seed_from_u64(10);
    let mut worst: f64 = 0.0;
    for case in 0..40 {
        let leg = GridLeg::random(case, 1).unwrap();
        let x = leg.x0;
        let u = SailControl {
            cone: leg.controls[0][0],
            clock: leg.controls[0][1],
            beta: rng.random_range(0.0..0.2),
        };
        let t_a = leg.t_start;
        let span: f64 = rng.random_range(0.05..2.0) * if case % 2 == 0 { 1.0 } else { -1.0 };
        let hint = if case % 3 == 0 {
            None
        } else {
            Some(span.abs() * 0.3)
        };
        let (old, d, old_stats) = nine_dual_passes(&x, &u, t_a, t_a + span, &tol, hint);
        // μ·∂[Φ Ψ]/∂(x, u) with a random μ on the end state: the K block of the segment
        let mu = Vector6::from_fn(|_, _| rng.random_range(-1.0..1.0));
        let phi = old.fixed_view::<6, 6>(0, 1).into_owned();
        let lambda_start = phi.transpose() * mu;
        let (q, stats) =
            propagate_adjoint_second_order(&x, &u, &lambda_start, t_a, t_a + span, &tol, hint)
                .unwrap();
        // the steps of the variational pass (they are chosen on [x | Φ | Ψ] alone)
        assert_eq!(stats.accepted, old_stats.accepted, "case {case}");
        assert_eq!(stats.rejected, old_stats.rejected, "case {case}");
        assert_eq!(stats.h_next, old_stats.h_next, "case {case}");
        let mut k_err: f64 = 0.0;
        let mut k_scale: f64 = 0.0;
        for m in 0..9 {
            for dir in 0..9 {
                let k_old: f64 = (0..6).map(|r| mu[r] * d[r][m][dir]).sum();
                k_err = k_err.max((q[pair_index(m, dir)] - k_old).abs());
                k_scale = k_scale.max(k_old.abs());
            }
        }
        let k_rel = k_err / k_scale;
        eprintln!(
            "case {case}: span {span:.3}, steps {}, K rel {k_rel:.1e}",
            stats.accepted
        );
        // the adjoint is integrated, not the discrete adjoint: agreement to the integration
        // error, far below the 1e-8 of the leg Hessian's thresholds
        assert!(
            k_rel <= 1e-9,
            "case {case}: K vs nine dual passes, rel {k_rel:e}"
        );
        worst = worst.max(k_rel);
    }
    eprintln!("worst relative difference {worst:e}");
}
