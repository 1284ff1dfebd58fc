//! Exact second-order sensitivities of the ZOH_α leg (`leg::hessian`): `∇²(λᵀ mc)` over the
//! leg inputs against hyper-dual second derivatives of the generic mismatch and against
//! central differences of the analytic Jacobian, on random legs with every cut (all
//! forward, all backward, split), and its gradient against the analytic Jacobian.

use sailcycler::check::{GridLeg, LEG_HESSIAN};
use sailcycler::leg::LegShape;
use sailcycler::propagate::Tolerances;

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
