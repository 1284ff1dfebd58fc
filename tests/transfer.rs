//! Sail transfers (src/transfer/): derivatives against finite differences, a spiral whose
//! answer is known by direct propagation, bad inputs refused, and a TOPS problem solved.

use nalgebra::Vector6;
use sailcycler::leg::hessian::LegHessian;
use sailcycler::leg::LegJacobian;
use sailcycler::propagate::Tolerances;
use sailcycler::transfer::{self, TransferConfig, TransferProblem};

/// The three kinds of boundary pairs whose derivatives are checked.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Ends {
    /// A circular orbit to a free point on an inclined ellipse (both phases free).
    Phases,
    /// Earth at a fixed date to Mars of the `solar` system at the arrival epoch.
    Moving,
    /// The same with the departure date free in a window (Mars met at `t_dep + T`).
    FreeDeparture,
}

/// A softmax-grid transfer between the ends of `ends` (min-β between orbits, min-time
/// between planets).
fn derivative_case(ends: Ends) -> TransferProblem {
    let moving = ends != Ends::Phases;
    let target = if moving {
        "body = \"Mars\""
    } else {
        "elements = { a = 1.3, e = 0.1, i_deg = 3.0, raan_deg = 20.0, argp_deg = 40.0, nu_deg = 200.0 }\nfree_phase = true"
    };
    let start = match ends {
        Ends::Phases => "elements = { a = 1.0, nu_deg = 10.0 }\nfree_phase = true",
        Ends::Moving => "body = \"Earth\"\nepoch = \"2030-01-01\"",
        Ends::FreeDeparture => "body = \"Earth\"\nepoch_window = [\"2030-01-01\", \"2031-06-30\"]",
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
    if let Some(s) = l.departure {
        y[s] += 0.37;
    }
    y
}

#[test]
fn jacobian_and_hessian_match_central_differences() {
    let tol = Tolerances::new(1e-13);
    for moving in [Ends::Phases, Ends::Moving, Ends::FreeDeparture] {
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
                    "{moving:?}: ∂mc_{r}/∂y_{k}: analytic {an}, differences {fd}"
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
                    "{moving:?}: H[{c}, {k}]: exact {an}, differences {fd}"
                );
            }
        }
    }
}

/// A departure date left free in its window is a minimum along it: the solve's departure
/// lies inside the window, the same transfer written with that date fixed has the same
/// states and mismatch, and fixing the date 10 days earlier or later (re-solved from the
/// optimum's steering and time of flight) gives no shorter flight.
#[test]
fn a_free_departure_date_is_optimal_along_the_date() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/transfer_earth_mars_window.toml"
    ))
    .unwrap();
    let cfg = TransferConfig::from_toml(&text).unwrap();
    let free = cfg.to_problem().unwrap();
    let result = transfer::solve(&free).unwrap();
    let best = &result.trials[result.best.expect("a feasible transfer")];
    let l = free.layout();
    let slot = l.departure.expect("the departure date is a variable");
    let (lo, hi) = free.bounds();
    let t_dep = best.y[slot];
    assert!(
        lo[slot] < t_dep && t_dep < hi[slot],
        "departure {t_dep} at the window's edge"
    );
    let days = free.time_unit_days().unwrap();
    let fixed_at = |shift_days: f64| {
        let mut c = cfg.clone();
        let system = free.system.as_ref().unwrap();
        c.start.epoch_window = None;
        c.start.epoch = system.date_of_time(t_dep + shift_days / days);
        c.to_problem().unwrap()
    };
    // the same point with the date fixed (to the second): the same leg inputs
    let same = fixed_at(0.0);
    let mut y: Vec<f64> = best.y.clone();
    y.remove(slot);
    let (a, b) = (free.point(&best.y), same.point(&y));
    assert!((a.start.x - b.start.x).amax() < 1e-6, "start states differ");
    assert!(
        (a.target.x - b.target.x).amax() < 1e-6,
        "target states differ"
    );
    for shift in [-10.0, 10.0] {
        let p = fixed_at(shift);
        let t = transfer::solve::run_trial(&p, 0, y.clone()).unwrap();
        assert!(t.feasible(), "shift {shift} d: {}", t.status);
        assert!(
            t.objective >= best.objective - 1e-9,
            "departing {shift} days off the optimum flies {} < {} TU",
            t.objective,
            best.objective
        );
    }
}

/// The start of the spiral tests and the constant tangential steering: the cone
/// `a* = atan(1/√2)` that maximises the transverse acceleration `cos²a sin a`, the clock
/// π/2 (in the orbit plane, towards the motion).
fn tangential_spiral(beta: f64, tof: f64) -> (Vector6<f64>, Vector6<f64>) {
    use sailcycler::dynamics::SailControl;
    let x0 = Vector6::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0);
    let u = SailControl {
        cone: (1.0 / 2f64.sqrt()).atan(),
        clock: std::f64::consts::FRAC_PI_2,
        beta,
    };
    let x1 = sailcycler::propagate::propagate_segment(&x0, &u, 0.0, tof, &Tolerances::new(1e-13))
        .unwrap();
    (x0, x1)
}

/// The steering direction `(cos a, sin a sin c, sin a cos c)` in `(û_r, û_t, û_h)`.
fn direction(cone: f64, clock: f64) -> Vector6<f64> {
    Vector6::new(
        cone.cos(),
        cone.sin() * clock.sin(),
        cone.sin() * clock.cos(),
        0.0,
        0.0,
        0.0,
    )
}

fn state_toml(x: &Vector6<f64>) -> String {
    let v: Vec<String> = x.iter().map(|v| format!("{v:.17e}")).collect();
    format!("[{}]", v.join(", "))
}

/// A spiral flown with constant tangential steering for a known time T* (propagated
/// directly, one segment). With three segments and T fixed, the six steering angles meet the
/// six mismatch equations in isolated points, and the NLP recovers the tangential steering;
/// with T free (±30 %) the minimum time is at most T*, and with β free at most β*.
#[test]
fn tangential_spiral_is_reproduced() {
    let (beta, tof) = (0.05, 2.0 * std::f64::consts::PI);
    let (x0, x1) = tangential_spiral(beta, tof);
    assert!(
        x1.fixed_rows::<3>(0).norm() > 1.05,
        "the sail raised the orbit"
    );
    let cases = [
        ("min_time", beta, format!("tof = {tof}")),
        (
            "min_time",
            beta,
            format!("tof_min = {}\ntof_max = {}", 0.7 * tof, 1.3 * tof),
        ),
        ("min_beta", 0.08, format!("tof = {tof}")),
    ];
    for (case, (objective, c_sail, time)) in cases.into_iter().enumerate() {
        let text = format!(
            "objective = \"{objective}\"\n[sail]\nc_sail = {c_sail}\n[start]\nstate = {}\n[target]\nstate = {}\n[time]\n{time}\n[leg]\nn_seg = 3\ncut = 0.5\ngrid = \"uniform\"\n[solver]\ntrials = 4\nseed = 1\n",
            state_toml(&x0),
            state_toml(&x1),
        );
        let p = TransferConfig::from_toml(&text)
            .unwrap()
            .to_problem()
            .unwrap();
        // a random start is not a transfer: the validation can fail
        let start = transfer::solve::random_start(&p, 1, 0);
        assert!(!transfer::solve::validate(&p, &start).unwrap().feasible);
        let r = transfer::solve(&p).unwrap();
        let outcomes: Vec<_> = r
            .trials
            .iter()
            .map(|t| {
                (
                    t.status.clone(),
                    t.validation.as_ref().map(|v| v.max_mismatch),
                )
            })
            .collect();
        let best = &r.trials[r
            .best
            .unwrap_or_else(|| panic!("case {case}: no feasible trial: {outcomes:?}"))];
        let v = best.validation.as_ref().unwrap();
        assert!(
            v.max_mismatch <= 1e-8,
            "case {case}: mismatch {}",
            v.max_mismatch
        );
        let pt = p.point(&best.y);
        let t = pt.times[3];
        match case {
            0 => {
                assert_eq!(t, tof);
                let want = direction((1.0 / 2f64.sqrt()).atan(), std::f64::consts::FRAC_PI_2);
                for [a, c] in pt.controls {
                    assert!(
                        (direction(a, c) - want).norm() < 1e-5,
                        "steering ({a}, {c})"
                    );
                }
            }
            1 => assert!(t <= tof + 1e-9 && t > 0.7 * tof, "T = {t}, T* = {tof}"),
            _ => assert!(pt.beta <= beta + 1e-9 && pt.beta > 0.0, "β = {}", pt.beta),
        }
    }
}

/// The error of parsing and validating `text`, as a string.
fn refusal(text: &str) -> String {
    match TransferConfig::from_toml(text).and_then(|c| c.to_problem()) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

const GOOD: &str = "objective = \"min_time\"\n[sail]\nc_sail = 0.05\n[start]\nstate = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0]\n[target]\nelements = { a = 1.2 }\n[time]\ntof_min = 2.0\ntof_max = 9.0\n";

#[test]
fn bad_inputs_are_refused_naming_field_value_and_range() {
    assert!(TransferConfig::from_toml(GOOD)
        .unwrap()
        .to_problem()
        .is_ok());
    let cases = [
        (
            "tof_min = 2.0\ntof_max = 9.0",
            "tof = 0.0",
            "`time.tof` = 0",
            "> 0",
        ),
        (
            "tof_min = 2.0\ntof_max = 9.0",
            "tof = -3.0",
            "`time.tof` = -3",
            "> 0",
        ),
        (
            "tof_max = 9.0",
            "tof_max = 1.0",
            "`time.tof_max` = 1",
            "≥ time.tof_min",
        ),
        ("c_sail = 0.05", "c_sail = 0.0", "`sail.c_sail` = 0", "> 0"),
        (
            "c_sail = 0.05",
            "c_sail = -0.1",
            "`sail.c_sail` = -0.1",
            "> 0",
        ),
        (
            "[1.0, 0.0, 0.0, 0.0, 1.0, 0.0]",
            "[1.0, 0.0, 0.0, nan, 1.0, 0.0]",
            "`start.state[3]` = NaN",
            "finite",
        ),
        (
            "a = 1.2",
            "a = 1.2, e = 1.5",
            "`target.elements.e` = 1.5",
            "0 ≤ e < 1",
        ),
        ("a = 1.2", "a = -1.0", "`target.elements.a` = -1", "> 0"),
        (
            "\"min_time\"",
            "\"fastest\"",
            "`objective` = fastest",
            "min_beta",
        ),
    ];
    for (from, to, field_value, allowed) in cases {
        let text = GOOD.replacen(from, to, 1);
        let e = refusal(&text);
        assert!(e.contains(field_value) && e.contains(allowed), "{to}: {e}");
    }
    let e = refusal(&format!(
        "{GOOD}[leg]\nn_seg = 0\ncut = 0.5\ngrid = \"uniform\"\n"
    ));
    assert!(e.contains("`leg.n_seg` = 0"), "{e}");
    let e = refusal(&format!(
        "{GOOD}[leg]\nn_seg = 4\ncut = 1.5\ngrid = \"uniform\"\n"
    ));
    assert!(e.contains("`leg.cut` = 1.5"), "{e}");
    let e = refusal(&GOOD.replacen("\"min_time\"", "\"min_beta\"", 1));
    assert!(e.contains("`time.tof`") && e.contains("fixed"), "{e}");
    let e = refusal(&GOOD.replacen(
        "[target]\nelements = { a = 1.2 }",
        "[target]\nbody = \"Mars\"",
        1,
    ));
    assert!(
        e.contains("`target.body` = Mars") && e.contains("system"),
        "{e}"
    );
    let planets = "objective = \"min_time\"\nsystem = \"solar\"\n[sail]\nc_sail = 0.1\n[start]\nbody = \"Earth\"\nepoch_window = [\"2030-01-01\", \"2031-01-01\"]\n[target]\nbody = \"Mars\"\n[time]\ntof_min = 2.0\ntof_max = 9.0\n";
    assert!(TransferConfig::from_toml(planets)
        .unwrap()
        .to_problem()
        .is_ok());
    for (from, to, expected) in [
        (
            "[\"2030-01-01\", \"2031-01-01\"]",
            "[\"2031-01-01\", \"2030-01-01\"]",
            "`start.epoch_window[1]` = 2030-01-01",
        ),
        (
            "[\"2030-01-01\", \"2031-01-01\"]",
            "[\"2030-01-01\"]",
            "two TDB dates",
        ),
        (
            "[\"2030-01-01\", \"2031-01-01\"]",
            "[\"2030-01-01\", \"2031-02-30\"]",
            "`start.epoch_window[1]` = \"2031-02-30\"",
        ),
        (
            "epoch_window",
            "epoch = \"2030-01-01\"\nepoch_window",
            "one of `epoch` (fixed) and `epoch_window`",
        ),
        (
            "body = \"Mars\"",
            "body = \"Mars\"\nepoch_window = [\"2030-01-01\", \"2031-01-01\"]",
            "`target.epoch_window`",
        ),
    ] {
        let e = refusal(&planets.replacen(from, to, 1));
        assert!(e.contains(expected), "{to}: {e}");
    }
}

/// A target out of reach at the bound (r = 1 → r = 3 in 1 TU with a weak sail): every
/// trial ends with IPOPT's status, none is reported as a transfer, and the command exits
/// non-zero naming the statuses.
#[test]
fn unreachable_target_reports_the_solver_status() {
    let text = GOOD
        .replacen("c_sail = 0.05", "c_sail = 0.01", 1)
        .replacen("a = 1.2", "a = 3.0", 1)
        .replacen("tof_min = 2.0\ntof_max = 9.0", "tof_min = 0.5\ntof_max = 1.0", 1)
        + "[leg]\nn_seg = 4\ncut = 0.5\ngrid = \"uniform\"\n[solver]\ntrials = 2\nseed = 0\ntol = 1e-9\nmax_iter = 200\nintegrator_tol = 1e-12\nvalidation_tol = 1e-13\nfeasibility_tol = 1e-8\nhessian = \"exact\"\n";
    let p = TransferConfig::from_toml(&text)
        .unwrap()
        .to_problem()
        .unwrap();
    let r = transfer::solve(&p).unwrap();
    assert_eq!(r.best, None);
    assert!(r
        .trials
        .iter()
        .all(|t| !t.feasible() && !t.status.is_empty()));
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("unreachable.toml");
    std::fs::write(&file, &text).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_sailcycler"))
        .args(["transfer", "--quiet", "--out"])
        .arg(dir.path().join("out"))
        .arg(&file)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("no trial converged"), "{stderr}");
    assert!(stderr.contains(&r.trials[0].status), "{stderr}");
}

/// TOPS P4 (circular to e = 0.3 in 13 TU) as pykep defines it, solved feasibly.
#[test]
fn tops_p4_is_solved_feasibly() {
    use sailcycler::transfer::{config::SolverConfig, tops};
    let data =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("papers/tops/data/_tops_ss.json");
    let entries = tops::load(&data).unwrap();
    assert_eq!(entries.len(), 6);
    let settings = SolverConfig {
        trials: 3,
        ..SolverConfig::default()
    };
    let p = tops::problem("P4", &entries["P4"], 10, settings, None).unwrap();
    assert_eq!((p.tof_min, p.tof_max), (13.0, 13.0));
    let r = transfer::solve(&p).unwrap();
    let best = &r.trials[r.best.expect("a feasible P4 transfer")];
    assert!(best.validation.as_ref().unwrap().max_mismatch <= 1e-8);
    assert_eq!(best.objective, 13.0);
    // its figures: trajectory with the sail's push, r(t), steering; PNG and SVG each
    let dir = tempfile::tempdir().unwrap();
    transfer::figures::write_transfer_figures(&p, &best.y, dir.path(), "P4", "TOPS P4").unwrap();
    for stem in ["P4_xy", "P4_r", "P4_steering"] {
        let png = std::fs::read(dir.path().join(format!("{stem}.png"))).unwrap();
        assert!(
            png.starts_with(b"\x89PNG") && png.len() > 10_000,
            "{stem}.png"
        );
        let svg = std::fs::read_to_string(dir.path().join(format!("{stem}.svg"))).unwrap();
        assert!(svg.contains("<svg"), "{stem}.svg");
    }
    let svg = std::fs::read_to_string(dir.path().join("P4_xy.svg")).unwrap();
    for text in [
        "x (L)",
        "sail push",
        "departure, t = 0.0000 TU",
        "arrival, t = 13.0000 TU",
    ] {
        assert!(svg.contains(text), "P4_xy.svg lacks {text:?}");
    }
}

/// A random start whose leg cannot be propagated (TOPS P1, seed 0, trial 3: the steering
/// drives the spacecraft into the Sun) is redrawn, deterministically, to one that can; a
/// start that propagates is kept as drawn.
#[test]
fn a_start_that_cannot_be_propagated_is_redrawn() {
    use sailcycler::leg::mismatch;
    use sailcycler::propagate::Tolerances;
    use sailcycler::transfer::{solve, tops};
    let data =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("papers/tops/data/_tops_ss.json");
    let entries = tops::load(&data).unwrap();
    let settings = transfer::config::SolverConfig {
        trials: 10,
        seed: 0,
        ..Default::default()
    };
    let p = tops::problem("P1", &entries["P1"], 10, settings, None).unwrap();
    let tol = Tolerances::new(p.settings.integrator_tol);
    let propagates = |y: &[f64]| mismatch(&p.shape, &p.point(y).input(), &tol).is_ok();
    let first = solve::random_start(&p, 0, 3);
    assert!(!propagates(&first), "draw 0 of trial 3 plunges");
    let (start, redraws) = solve::trial_start(&p, 0, 3);
    assert!(redraws >= 1 && propagates(&start), "{redraws} redraws");
    assert_eq!(
        solve::trial_start(&p, 0, 3),
        (start, redraws),
        "deterministic"
    );
    let (kept, none) = solve::trial_start(&p, 0, 0);
    assert_eq!((kept, none), (solve::random_start(&p, 0, 0), 0));
}
