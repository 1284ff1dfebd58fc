//! The stereographic steering coordinates of the NLP (`nlp::steering`,
//! docs/nlp.md#stereographic-steering-coordinates): the chart and its inverse, the sail
//! attitude it stands for (the mirrored normal beyond the unit circle), the map's first and
//! second derivatives against finite differences, and the NLP's constraint Jacobian and
//! Hessian of the Lagrangian in these coordinates against finite differences of the same NLP.

use proptest::prelude::*;
use sailcycler::config::ProblemConfig;
use sailcycler::nlp::ipopt::NlpProblem;
use sailcycler::nlp::problem::ChainNlp;
use sailcycler::nlp::steering::{to_angles, to_stereographic, SegmentMap, DISK_BOUND};
use std::f64::consts::{FRAC_PI_2, PI};

/// `(cos a, sin a sin c, sin a cos c)`: the sail normal in `(û_r, û_t, û_h)`.
fn normal(a: f64, c: f64) -> [f64; 3] {
    [a.cos(), a.sin() * c.sin(), a.sin() * c.cos()]
}

/// The inverse stereographic projection `((1 − w²), 2p, 2q)/(1 + w²)` of `(p, q)`.
fn projected(p: f64, q: f64) -> [f64; 3] {
    let u = 1.0 + p * p + q * q;
    [(2.0 - u) / u, 2.0 * p / u, 2.0 * q / u]
}

fn close(a: [f64; 3], b: [f64; 3], tol: f64) -> bool {
    a.iter().zip(&b).all(|(x, y)| (x - y).abs() <= tol)
}

proptest! {
    /// Every point of the box is a sail attitude of the chain (0 ≤ a ≤ π/2): on the disk the
    /// inverse stereographic projection of `(p, q)`, beyond it the mirrored normal — the
    /// same sail seen from its other face, so the chain's one-sided model holds everywhere.
    #[test]
    fn every_box_point_is_a_sunlit_attitude(
        p in -DISK_BOUND..DISK_BOUND,
        q in -DISK_BOUND..DISK_BOUND,
    ) {
        let (a, c) = to_angles(p, q);
        prop_assert!((0.0..=FRAC_PI_2 + 1e-15).contains(&a), "a = {a}");
        let n = normal(a, c);
        let s = projected(p, q);
        if p.hypot(q) <= 1.0 {
            prop_assert!(close(n, s, 1e-14), "{n:?} {s:?}");
        } else {
            prop_assert!(close(n, s.map(|v| -v), 1e-14), "{n:?} {s:?}");
        }
    }

    /// No sunlit attitude lies on a bound of the box: every chart point `(a, c)` of the
    /// disk, edge-on `a = π/2` included, has `|p|, |q|` at least 0.4 inside `DISK_BOUND`
    /// (with a box of 1 an edge-on segment with an in-plane clock sat on the bound
    /// `(±1, 0)`, where IPOPT's barrier pushes it off the attitude it wants).
    #[test]
    fn the_box_holds_every_attitude_strictly_inside(a in 0.0..=FRAC_PI_2, c in -20.0..20.0f64) {
        let (p, q) = to_stereographic(a, c);
        prop_assert!(p.abs().max(q.abs()) <= DISK_BOUND - 0.4, "{a} {c}: ({p}, {q})");
    }

    /// The chart inverts: `(a, c)` → `(p, q)` → `(a, c)`, the clock up to whole turns.
    #[test]
    fn the_chart_round_trips(a in 1e-6..FRAC_PI_2, c in -20.0..20.0f64) {
        let (p, q) = to_stereographic(a, c);
        prop_assert!(p.hypot(q) <= 1.0 + 1e-15);
        let (a2, c2) = to_angles(p, q);
        prop_assert!((a2 - a).abs() <= 1e-14, "{a} {a2}");
        let turns = ((c2 - c) / (2.0 * PI)).round();
        prop_assert!((c2 - c - 2.0 * PI * turns).abs() <= 1e-12, "{c} {c2}");
    }
}

/// The cone angle's sign convention: `w = tan(a/2)`, face-on at the origin, edge-on on the
/// unit circle, the clock measured from `û_h` (the `q` axis) towards `û_t` (the `p` axis).
#[test]
fn the_chart_s_landmarks() {
    let (a, _) = to_angles(0.0, 1e-12);
    assert!(a < 1e-11, "face-on at the origin: {a}");
    let (a, c) = to_angles(0.0, 1.0);
    assert!((a - FRAC_PI_2).abs() < 1e-15 && c.abs() < 1e-15, "{a} {c}");
    let (a, c) = to_angles(1.0, 0.0);
    assert!((a - FRAC_PI_2).abs() < 1e-15 && (c - FRAC_PI_2).abs() < 1e-15);
    let (a, c) = to_angles(0.0, (PI / 8.0).tan());
    assert!((a - PI / 4.0).abs() < 1e-15 && c.abs() < 1e-15, "{a}");
    // the corner (1, 1): w = √2, the mirrored normal at a = π − 2 atan √2
    let (a, c) = to_angles(1.0, 1.0);
    assert!((a - (PI - 2.0 * 2f64.sqrt().atan())).abs() < 1e-15);
    assert!((c - (PI / 4.0 + PI)).abs() < 1e-15);
    // the box's own corner: its points beyond the circle reach down to a cone of 50° only
    let (corner, _) = to_angles(DISK_BOUND, DISK_BOUND);
    assert!(
        corner > 50f64.to_radians() && corner < 51f64.to_radians(),
        "{corner}"
    );
    // a face-on cone starts off the origin, along its clock
    let (p, q) = to_stereographic(0.0, FRAC_PI_2);
    assert!(p > 0.0 && q.abs() < 1e-20 && p.hypot(q) >= sailcycler::nlp::steering::MIN_RADIUS);
}

/// `M = ∂(a, c)/∂(p, q)` and the second derivatives of `a` and `c` against central
/// differences of [`to_angles`] and of `M`, on the disk and beyond it (mirrored).
#[test]
fn segment_map_derivatives_match_finite_differences() {
    let h = 1e-6;
    for &(p, q) in &[
        (0.3, -0.2),
        (-0.05, 0.01),
        (0.6, 0.7),
        (-0.9, 0.8),
        (0.95, -0.99),
        (1e-3, 2e-3),
    ] {
        let m = SegmentMap::at(p, q);
        let unwrap = |c: f64, c0: f64| c - 2.0 * PI * ((c - c0) / (2.0 * PI)).round();
        let (_, c0) = to_angles(p, q);
        for (col, (dp, dq)) in [(h, 0.0), (0.0, h)].into_iter().enumerate() {
            let (ap, cp) = to_angles(p + dp, q + dq);
            let (am, cm) = to_angles(p - dp, q - dq);
            let da = (ap - am) / (2.0 * h);
            let dc = (unwrap(cp, c0) - unwrap(cm, c0)) / (2.0 * h);
            let scale = 1.0 / p.hypot(q).powi(2);
            assert!(
                (da - m.jacobian[0][col]).abs() <= 1e-7 * scale,
                "∂a at ({p}, {q}) col {col}: {da} vs {}",
                m.jacobian[0][col]
            );
            assert!(
                (dc - m.jacobian[1][col]).abs() <= 1e-7 * scale,
                "∂c at ({p}, {q}) col {col}: {dc} vs {}",
                m.jacobian[1][col]
            );
            // second derivatives: differences of M along the same direction
            let mp = SegmentMap::at(p + dp, q + dq);
            let mm = SegmentMap::at(p - dp, q - dq);
            for comp in 0..2 {
                let second = if comp == 0 {
                    m.cone_second
                } else {
                    m.clock_second
                };
                for row in 0..2 {
                    let fd = (mp.jacobian[comp][row] - mm.jacobian[comp][row]) / (2.0 * h);
                    // [pp, pq, qq] indexed by the two directions (row, col)
                    let exact = second[row + col];
                    assert!(
                        (fd - exact).abs() <= 1e-6 * scale * scale.sqrt(),
                        "∂²{} at ({p}, {q}) [{row}{col}]: {fd} vs {exact}",
                        ["a", "c"][comp]
                    );
                }
            }
        }
    }
}

/// The same derivatives against forward-mode AD and hyper-dual numbers through the generic
/// [`to_angles`] (and differences), the blocks of the `verify` family `steering`.
#[test]
fn segment_map_derivatives_match_ad_and_hyper_duals() {
    use sailcycler::check::{check_stereographic_map, Thresholds};
    for &(p, q) in &[
        (0.3, -0.2),
        (-0.6, -0.5),
        (0.9, 0.8),
        (-0.2, -0.99),
        (0.08, 0.05),
        (1.45, -1.3),
    ] {
        for c in check_stereographic_map(p, q, 1e-6).unwrap() {
            assert!(
                c.passes_ad(&Thresholds::RHS) && c.passes_fd(&Thresholds::RHS),
                "({p}, {q}): {c:?}"
            );
        }
    }
}

/// A problem of the Earth self-cycler example in the stereographic coordinates, and a
/// point `y` of it with some segments on the mirrored side of the circle.
fn stereographic_problem() -> (ChainNlp<'static>, Vec<f64>) {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/earth_self_cycler.toml"
    );
    let cfg = ProblemConfig::from_toml(&std::fs::read_to_string(path).unwrap()).unwrap();
    let chain: &'static _ = Box::leak(Box::new(cfg.to_chain().unwrap()));
    let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(7);
    let x = sailcycler::nlp::guess::default_guess(chain, &cfg.guess, &mut rng);
    let nlp = ChainNlp::with_centre(chain, x.clone(), x, 1e-3, 0.0)
        .with_stereographic_steering()
        .with_exact_hessian(1e-13);
    let mut y = vec![0.0; nlp.num_variables()];
    nlp.initial_point(&mut y);
    let l = chain.layout();
    // put the first segment of every leg beyond the unit circle (mirrored normals)
    for k in 0..chain.n_legs() {
        let (a, c) = (l.cone(k, 0), l.clock(k, 0));
        (y[a], y[c]) = [(0.85, -0.8), (-0.9, 0.6), (0.7, 0.95)][k % 3];
        assert!(y[a].hypot(y[c]) > 1.05);
    }
    (nlp, y)
}

/// The NLP's constraint Jacobian in the stereographic coordinates is the derivative of its
/// constraints (central differences of the same NLP), on both sides of the circle.
#[test]
fn stereographic_jacobian_matches_finite_differences() {
    let (mut nlp, y) = stereographic_problem();
    let structure = nlp.jacobian_structure();
    let mut jac = vec![0.0; structure.len()];
    assert!(nlp.jacobian_values(&y, &mut jac));
    let m = nlp.num_constraints();
    let h = 1e-6;
    let mut worst: f64 = 0.0;
    for j in 0..y.len() {
        let (mut yp, mut ym) = (y.clone(), y.clone());
        yp[j] += h;
        ym[j] -= h;
        let (mut gp, mut gm) = (vec![0.0; m], vec![0.0; m]);
        assert!(nlp.constraints(&yp, &mut gp) && nlp.constraints(&ym, &mut gm));
        for (e, &(r, c)) in structure.iter().enumerate() {
            if c == j {
                let fd = (gp[r] - gm[r]) / (2.0 * h);
                worst = worst.max((fd - jac[e]).abs() / (1.0 + jac[e].abs()));
            }
        }
    }
    assert!(worst < 1e-6, "worst relative Jacobian error {worst:e}");
}

/// The NLP's Hessian of the Lagrangian in the stereographic coordinates — the chain's exact
/// Hessian carried over by `Mᵀ H M` plus the map's curvature — is the derivative of the
/// Lagrangian's gradient `σ ∇f + Jᵀλ` (central differences of the same NLP).
#[test]
fn stereographic_hessian_matches_finite_differences() {
    let (mut nlp, y) = stereographic_problem();
    let n = y.len();
    let m = nlp.num_constraints();
    let lambda: Vec<f64> = (0..m)
        .map(|r| ((r * 7919) % 13) as f64 / 6.0 - 1.0)
        .collect();
    let structure = nlp.hessian_structure().unwrap();
    let mut hv = vec![0.0; structure.len()];
    assert!(nlp.hessian_values(&y, 1.0, &lambda, &mut hv));
    let jstruct = nlp.jacobian_structure();
    let grad_l = |nlp: &mut ChainNlp, y: &[f64]| {
        let mut g = vec![0.0; n];
        assert!(nlp.objective_grad(y, &mut g));
        let mut jac = vec![0.0; jstruct.len()];
        assert!(nlp.jacobian_values(y, &mut jac));
        for (e, &(r, c)) in jstruct.iter().enumerate() {
            g[c] += lambda[r] * jac[e];
        }
        g
    };
    let h = 1e-5;
    let mut fd = vec![vec![0.0; n]; n];
    for j in 0..n {
        let (mut yp, mut ym) = (y.to_vec(), y.to_vec());
        yp[j] += h;
        ym[j] -= h;
        let (gp, gm) = (grad_l(&mut nlp, &yp), grad_l(&mut nlp, &ym));
        for i in 0..n {
            fd[i][j] = (gp[i] - gm[i]) / (2.0 * h);
        }
    }
    let scale = hv.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let mut worst: f64 = 0.0;
    for (e, &(i, j)) in structure.iter().enumerate() {
        let sym = 0.5 * (fd[i][j] + fd[j][i]);
        worst = worst.max((sym - hv[e]).abs() / scale);
    }
    assert!(
        worst < 1e-5,
        "worst Hessian error {worst:e} of the largest entry {scale:e}"
    );
    // the structure holds every non-zero of the difference Hessian
    let held: std::collections::HashSet<(usize, usize)> = structure.iter().copied().collect();
    for (i, row) in fd.iter().enumerate() {
        for (j, v) in row.iter().enumerate().take(i + 1) {
            if v.abs() > 1e-6 * scale {
                assert!(
                    held.contains(&(i, j)),
                    "({i}, {j}) = {v:e} outside the structure"
                );
            }
        }
    }
}

/// The stereographic coordinates are the default; the clock weight floor (which acts on
/// clock angles) is refused with them — by the problem file's check, naming the field
/// and the allowed value (before any work, in `to_chain`), and by the solver when the
/// configuration was built in code.
#[test]
fn the_clock_floor_needs_angle_coordinates() {
    use sailcycler::config::SteeringVariables;
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/earth_self_cycler.toml"
    );
    let text = std::fs::read_to_string(path).unwrap();
    let cfg = ProblemConfig::from_toml(&text).unwrap();
    assert_eq!(
        cfg.solver.steering_variables,
        SteeringVariables::Stereographic
    );
    let floored = |steering: &str| {
        ProblemConfig::from_toml(&format!(
            "{text}\n[solver]\nclock_weight_floor = 1e-4\nsteering_variables = \"{steering}\"\n"
        ))
        .unwrap()
        .to_chain()
        .map(|_| ())
    };
    let err = floored("stereographic").unwrap_err().to_string();
    assert!(
        err.contains("solver.clock_weight_floor") && err.contains("angles"),
        "{err}"
    );
    assert!(floored("angles").is_ok());
    let mut solver = cfg.solver.clone();
    solver.clock_weight_floor = 1e-4;
    solver.steering_variables = SteeringVariables::Stereographic;
    let chain = cfg.to_chain().unwrap();
    let start = sailcycler::nlp::guess::default_guess(
        &chain,
        &cfg.guess,
        &mut <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(1),
    );
    let err = sailcycler::nlp::solve::solve_from(&chain, start, 0, &solver, &cfg.integrator)
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert!(err.contains("solver.clock_weight_floor"), "{err}");
}

/// Why a face-on stop in angles is not a minimum: at `a = 0` the constraints' derivative
/// along the cone is `∂g/∂a = β ∂g/∂k · (0, sin c, cos c)`, which flips sign with the clock
/// `c → c + π`. So if the angle KKT conditions hold at a face-on segment with a positive
/// bound multiplier (`∂L/∂a > 0` at its clock), tilting the sail towards the opposite clock
/// lowers the Lagrangian at first order — a direction the angle iteration does not see, the
/// stereographic one does (the face-on sail is its interior point `(0, 0)`).
#[test]
fn a_face_on_segment_s_tilt_reverses_with_the_opposite_clock() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/earth_self_cycler.toml"
    );
    let cfg = ProblemConfig::from_toml(&std::fs::read_to_string(path).unwrap()).unwrap();
    let chain = cfg.to_chain().unwrap();
    let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(7);
    let mut x = sailcycler::nlp::guess::default_guess(&chain, &cfg.guess, &mut rng);
    let l = chain.layout();
    let (cone, clock) = (l.cone(1, 1), l.clock(1, 1));
    let cone_column = |x: &[f64]| {
        let mut nlp = ChainNlp::with_centre(&chain, x.to_vec(), x.to_vec(), 1e-3, 0.0);
        let structure = nlp.jacobian_structure();
        let mut jac = vec![0.0; structure.len()];
        assert!(nlp.jacobian_values(x, &mut jac));
        let mut column = vec![0.0; nlp.num_constraints()];
        for (e, &(r, c)) in structure.iter().enumerate() {
            if c == cone {
                column[r] = jac[e];
            }
        }
        column
    };
    x[cone] = 0.0;
    x[clock] = 0.7;
    let at_c = cone_column(&x);
    x[clock] = 0.7 + PI;
    let at_opposite = cone_column(&x);
    let size = at_c.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(size > 1e-3, "the tilt acts on the constraints: {size}");
    let worst = at_c
        .iter()
        .zip(&at_opposite)
        .fold(0.0f64, |m, (a, b)| m.max((a + b).abs()));
    assert!(
        worst <= 1e-9 * size,
        "∂g/∂a(c) + ∂g/∂a(c + π): {worst:e} of {size:e}"
    );
}
