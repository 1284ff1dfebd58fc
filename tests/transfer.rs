//! Sail transfers (src/transfer/): derivatives against finite differences, a spiral whose
//! answer is known by direct propagation, bad inputs refused, and a TOPS problem solved.

use nalgebra::Vector6;
use sailcycler::leg::hessian::LegHessian;
use sailcycler::leg::LegJacobian;
use sailcycler::propagate::Tolerances;
use sailcycler::transfer::{self, TransferConfig, TransferProblem};

/// A softmax-grid min-β transfer from a circular orbit to a free point on an inclined
/// ellipse, or to Mars of the `solar` system at the arrival epoch.
fn derivative_case(moving: bool) -> TransferProblem {
    let target = if moving {
        "body = \"Mars\""
    } else {
        "elements = { a = 1.3, e = 0.1, i_deg = 3.0, raan_deg = 20.0, argp_deg = 40.0, nu_deg = 200.0 }\nfree_phase = true"
    };
    let start = if moving {
        "body = \"Earth\"\nepoch = \"2030-01-01\""
    } else {
        "elements = { a = 1.0, nu_deg = 10.0 }\nfree_phase = true"
    };
    let objective = if moving { "min_time" } else { "min_beta" };
    let time = if moving {
        "tof_min = 3.0\ntof_max = 6.0"
    } else {
        "tof = 4.5"
    };
    let text = format!(
        "objective = \"{objective}\"\nsystem = \"solar\"\n[sail]\nc_sail = 0.05\n[start]\n{start}\n[target]\n{target}\n[time]\n{time}\n[leg]\nn_seg = 5\ncut = 0.4\ngrid = \"softmax\"\n"
    );
    TransferConfig::from_toml(&text)
        .unwrap()
        .to_problem()
        .unwrap()
}

/// A point of `p` with seeded, non-trivial entries inside the bounds.
fn interior_point(p: &TransferProblem) -> Vec<f64> {
    let mut y = transfer::solve::random_start(p, 7, 3);
    let l = p.layout();
    for j in 0..l.logits {
        y[l.logit(j)] = 0.3 * (j as f64 + 1.0).sin();
    }
    for s in [l.start_phase, l.target_phase].into_iter().flatten() {
        y[s] = 0.2;
    }
    y
}

#[test]
fn jacobian_and_hessian_match_central_differences() {
    let tol = Tolerances::new(1e-13);
    for moving in [false, true] {
        let p = derivative_case(moving);
        let y = interior_point(&p);
        let n = y.len();
        let mut work = LegJacobian::default();
        let (_, jac) = p.mismatch_jacobian(&y, &mut work, &tol).unwrap();
        let lambda = Vector6::new(0.3, -0.7, 0.2, 1.1, -0.4, 0.5);
        let h = p
            .lagrangian_hessian(&y, &lambda, &mut LegHessian::default(), &tol)
            .unwrap();
        for k in 0..n {
            let step = 1e-6;
            let mut yp = y.clone();
            let mut ym = y.clone();
            yp[k] += step;
            ym[k] -= step;
            let (mp, jp) = p.mismatch_jacobian(&yp, &mut work, &tol).unwrap();
            let (mm, jm) = p.mismatch_jacobian(&ym, &mut work, &tol).unwrap();
            for r in 0..6 {
                let fd = (mp[r] - mm[r]) / (2.0 * step);
                let an = jac[r * n + k];
                assert!(
                    (fd - an).abs() <= 1e-6 * (1.0 + an.abs()),
                    "moving {moving}: ∂mc_{r}/∂y_{k}: analytic {an}, differences {fd}"
                );
            }
            // column k of the Hessian: ∂/∂y_k of λᵀ ∂mc/∂y
            for c in 0..n {
                let fd: f64 = (0..6)
                    .map(|r| lambda[r] * (jp[r * n + c] - jm[r * n + c]) / (2.0 * step))
                    .sum();
                let an = h[(c, k)];
                assert!(
                    (fd - an).abs() <= 1e-5 * (1.0 + an.abs()),
                    "moving {moving}: H[{c}, {k}]: exact {an}, differences {fd}"
                );
            }
        }
    }
}
