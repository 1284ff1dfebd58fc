//! Periodic closure (`[closure] mode = "periodic"`, docs/chain.md#periodic-closure): the
//! closing flyby rows and the cycle-time row against AD and finite differences (Jacobian and
//! Hessian), the geometry of the rotation, and bad input refused naming the field.

use sailcycler::check::{
    chain_hessian_thresholds, check_chain, check_chain_hessian, random_chain_point, Thresholds,
};
use sailcycler::config::ProblemConfig;

const CLOSED: &str = r#"system = "simple"
sequence = ["Earth", "Mars", "Earth"]
n_seg = 4
cut = 0.5
t_max = { synodic_periods = 2 }
integrator = { tol = 1e-13 }
[closure]
mode = "periodic"
"#;

fn chain_of(text: &str) -> sailcycler::chain::Chain {
    ProblemConfig::from_toml(text).unwrap().to_chain().unwrap()
}

#[test]
fn closing_rows_match_ad_and_fd() {
    for (text, seed) in [
        (CLOSED.to_string(), 5),
        (format!("{CLOSED}\n[sails]\nmode = \"per_class\"\n"), 6),
    ] {
        let chain = chain_of(&text);
        assert!(chain.has_closing_flyby() && chain.rows().closing_flyby);
        let x = random_chain_point(&chain, seed);
        for b in check_chain(&chain, &x, 1e-6).unwrap() {
            eprintln!("{b:?}");
            assert!(b.passes_ad(&Thresholds::PROPAGATED), "{b:?}");
            assert!(b.passes_fd(&Thresholds::PROPAGATED), "{b:?}");
        }
        for b in check_chain_hessian(&chain, &x, seed).unwrap() {
            eprintln!("{b:?}");
            let t = &chain_hessian_thresholds(&b);
            assert!(b.passes_ad(t), "{b:?}");
            assert!(b.passes_fd(t), "{b:?}");
        }
    }
}

#[test]
fn the_closing_flyby_rotates_by_the_first_planets_motion() {
    let chain = chain_of(CLOSED);
    let (l, rows) = (chain.layout(), chain.rows());
    let c = chain.closure.unwrap();
    assert_eq!(c.synodic_periods, 2);
    let mut x = random_chain_point(&chain, 9);
    let total: f64 = (0..2).map(|k| x[l.duration(k)]).sum();
    let theta = chain.closure.unwrap().mean_motion * total;
    let (o, i) = (l.v_out(0), l.v_in(2));
    // equal speeds, both directions in the ecliptic
    x[i] = x[o];
    let phi: f64 = 0.7;
    let d = [phi.cos(), phi.sin(), 0.0];
    x[o + 1..o + 4].copy_from_slice(&d);
    // arrival along the departure direction: the closing turn is the rotation angle itself
    x[i + 1..i + 4].copy_from_slice(&d);
    let g = chain.constraints(&x, &chain.tol).unwrap();
    assert_eq!(g[rows.closing_equality()], 0.0);
    let e = 1.0 + chain.bodies[0].rp_over_mu * x[i] * x[i];
    let cos_dmax = 1.0 - 2.0 / (e * e);
    let cos_turn = cos_dmax - g[rows.closing_inequality()];
    assert!(
        (cos_turn - theta.cos()).abs() < 1e-12,
        "{cos_turn} vs {}",
        theta.cos()
    );
    // arrival rotated forward by n_A Σ T: after the rotation back it is the departure, no turn
    x[i + 1..i + 4].copy_from_slice(&[(phi + theta).cos(), (phi + theta).sin(), 0.0]);
    let g = chain.constraints(&x, &chain.tol).unwrap();
    assert!((g[rows.closing_inequality()] - (cos_dmax - 1.0)).abs() < 1e-12);
    // the cycle-time row is an equality at k S
    let (lo, hi) = chain.constraint_bounds();
    assert_eq!(lo[rows.total_time()], c.cycle_time);
    assert_eq!(hi[rows.total_time()], c.cycle_time);
    let s = chain.system.synodic_period("Earth", "Mars").unwrap();
    assert!((c.cycle_time - 2.0 * s).abs() < 1e-12 * s);
}

#[test]
fn open_is_the_default_and_zero_speed_ends_close_by_time_alone() {
    let open = chain_of(CLOSED.split("[closure]").next().unwrap());
    let explicit = chain_of(&CLOSED.replace("\"periodic\"", "\"open\""));
    assert!(open.closure.is_none() && explicit.closure.is_none());
    assert_eq!(open.rows(), explicit.rows());
    assert_eq!(open.constraint_bounds(), explicit.constraint_bounds());
    let closed = chain_of(CLOSED);
    assert_eq!(closed.rows().len(), open.rows().len() + 2);
    // zero excess speed at the closing planet: no closing flyby rows, the cycle time remains
    let stop = chain_of(&format!("{CLOSED}\n[vinf.Earth]\nupper_km_s = 0.0\n"));
    assert!(!stop.has_closing_flyby());
    assert_eq!(stop.rows().len(), open.rows().len());
    let (lo, _) = stop.constraint_bounds();
    assert_eq!(
        lo[stop.rows().total_time()],
        stop.closure.unwrap().cycle_time
    );
}

#[test]
fn bad_closure_input_names_the_field() {
    let base = CLOSED.split("[closure]").next().unwrap();
    for (text, field, allowed) in [
        (
            format!("{base}[closure]\nmode = \"loop\"\n"),
            "unknown variant `loop`",
            "periodic",
        ),
        (
            format!("{base}[closure]\nsynodic_periods = 2\n"),
            "closure.synodic_periods",
            "mode = \"periodic\"",
        ),
        (
            format!("{base}[closure]\nmode = \"periodic\"\nsynodic_periods = 3\n"),
            "closure.synodic_periods",
            "≤ T_max",
        ),
        (
            format!("{base}[closure]\nmode = \"periodic\"\nsynodic_periods = 0\n"),
            "closure.synodic_periods",
            "[1, 1000]",
        ),
        (
            format!("{base}[closure]\nmode = \"periodic\"\n")
                .replace("{ synodic_periods = 2 }", "{ days = 1500 }"),
            "closure.synodic_periods",
            "missing",
        ),
        (
            format!("{base}[closure]\nmode = \"periodic\"\n")
                .replace("\"Mars\", \"Earth\"]", "\"Mars\"]"),
            "closure.mode",
            "ends at its first planet",
        ),
    ] {
        let err = ProblemConfig::from_toml(&text)
            .and_then(|c| c.to_chain())
            .unwrap_err()
            .to_string();
        assert!(
            err.contains(field) && err.contains(allowed),
            "{text}: {err}"
        );
    }
}

/// `max_t |r_P(t + k S) − R(n_A k S) r_P(t)|` [AU] over one synodic period, for A and B of
/// `system`'s chain `A, B, A`: zero when the geometry repeats exactly after one cycle.
fn repetition_error(system: &str, a: &str, b: &str, k: u32) -> [f64; 2] {
    let text = format!(
        "system = \"{system}\"\nsequence = [\"{a}\", \"{b}\", \"{a}\"]\nn_seg = 2\n\
         t_max = {{ synodic_periods = {k} }}\n[closure]\nmode = \"periodic\"\n"
    );
    let chain = chain_of(&text);
    let c = chain.closure.unwrap();
    let theta = c.mean_motion * c.cycle_time;
    let (cos, sin) = (theta.cos(), theta.sin());
    let s = c.cycle_time / f64::from(k);
    let mut worst = [0.0f64; 2];
    for (p, worst) in chain.planets[..2].iter().zip(&mut worst) {
        for i in 0..200 {
            let t = s * f64::from(i) / 200.0;
            let r0 = p.state_at(t).r;
            let r1 = p.state_at(t + c.cycle_time).r;
            let rotated =
                nalgebra::Vector3::new(cos * r0[0] - sin * r0[1], sin * r0[0] + cos * r0[1], r0[2]);
            *worst = worst.max((r1 - rotated).norm());
        }
    }
    worst
}

#[test]
fn the_simple_model_repeats_exactly_after_the_cycle() {
    let simple = repetition_error("simple", "Earth", "Mars", 2);
    let solar = repetition_error("solar", "Earth", "Mars", 2);
    eprintln!(
        "repetition error after 2 synodic periods [AU] (Earth, Mars): simple {simple:?}, \
         solar {solar:.4?}"
    );
    assert!(simple.iter().all(|&e| e < 1e-9), "{simple:?}");
    // eccentric orbits with fixed perihelia do not repeat as a rotation
    assert!(solar.iter().all(|&e| e > 1e-3), "{solar:?}");
    // solution.json's planet_repeat_miss_au says the same of any point of a closed chain
    use sailcycler::report::solution::SolutionReport;
    for (system, repeats) in [("simple", true), ("solar", false)] {
        let cfg = ProblemConfig::from_toml(&CLOSED.replace("\"simple\"", &format!("\"{system}\"")))
            .unwrap();
        let chain = cfg.to_chain().unwrap();
        let x = random_chain_point(&chain, 3);
        let miss = SolutionReport::of_solution(&chain, &cfg, &x, None, None)
            .closure
            .unwrap()
            .planet_repeat_miss_au;
        assert_eq!(miss < 1e-9, repeats, "{system}: miss {miss} AU");
    }
}

#[test]
fn closing_costs_beta_and_closes_the_cycle() {
    use sailcycler::nlp::guess::PerturbationSizes;
    use sailcycler::nlp::multistart::trial_starts;
    use sailcycler::nlp::solve::solve_from;
    let open_text = "system = \"simple\"\nsequence = [\"Earth\", \"Mars\", \"Earth\"]\nn_seg = 4\n\
        cut = 0.5\nt_max = { synodic_periods = 2 }\n[vinf.Earth]\nupper_km_s = 3.0\n\
        [guess]\nseed = 1\nbeta = 0.05\n";
    let open_cfg = ProblemConfig::from_toml(open_text).unwrap();
    let open = open_cfg.to_chain().unwrap();
    let start = trial_starts(
        &open,
        &open_cfg,
        "",
        &[],
        1,
        0,
        &PerturbationSizes::default(),
    )
    .remove(0);
    let clock = std::time::Instant::now();
    let o = solve_from(&open, start, 0, &open_cfg.solver, &open_cfg.integrator).unwrap();
    let open_time = clock.elapsed().as_secs_f64();
    assert!(o.converged && o.is_feasible(), "{:?}", o.history);
    let cfg =
        ProblemConfig::from_toml(&format!("{open_text}[closure]\nmode = \"periodic\"\n")).unwrap();
    let closed = cfg.to_chain().unwrap();
    let clock = std::time::Instant::now();
    let t = solve_from(&closed, o.x.clone(), 0, &cfg.solver, &cfg.integrator).unwrap();
    eprintln!(
        "open β = {:.6} ({open_time:.1} s), closed β = {:.6} ({:.1} s, {:?})",
        o.beta,
        t.beta,
        clock.elapsed().as_secs_f64(),
        t.stop
    );
    assert!(t.is_feasible(), "{:?}", t.history);
    // the open optimum does not close: its arrival at Earth is not a flyby away from its departure
    let g = closed.constraints(&o.x, &closed.tol).unwrap();
    assert!(closed.max_violation(&o.x, &g) > 1e-6);
    // independent check of the closed cycle with the reporting geometry (acos): one cycle is
    // k S, equal speeds, and the turn from the rotated arrival to the departure ≤ δ_max
    let (l, x) = (closed.layout(), &t.x);
    let c = closed.closure.unwrap();
    let total: f64 = (0..2).map(|k| x[l.duration(k)]).sum();
    assert!((total - c.cycle_time).abs() < 1e-8 * c.cycle_time);
    let (i, o0) = (l.v_in(2), l.v_out(0));
    assert!((x[i] - x[o0]).abs() < 1e-8);
    let theta = -c.mean_motion * total;
    let d = nalgebra::Vector3::new(x[i + 1], x[i + 2], x[i + 3]);
    let rotated = nalgebra::Vector3::new(
        theta.cos() * d[0] - theta.sin() * d[1],
        theta.sin() * d[0] + theta.cos() * d[1],
        d[2],
    );
    let out = nalgebra::Vector3::new(x[o0 + 1], x[o0 + 2], x[o0 + 3]);
    let turn = rotated.angle(&out);
    let dmax = sailcycler::chain::flyby::max_turning_angle(&closed.bodies[0], x[i]);
    assert!(turn <= dmax + 1e-6, "turn {turn} > δ_max {dmax}");
    // solution.json reports the same closure (and an open chain none)
    use sailcycler::report::solution::SolutionReport;
    let r = SolutionReport::of_solution(&closed, &cfg, x, None, None)
        .closure
        .expect("a closed chain reports its closure");
    eprintln!("{r:?}");
    assert_eq!(r.synodic_periods, 2);
    assert!(r.closing_flyby);
    assert!((r.total_time_days - r.cycle_time_days).abs() < 1e-6);
    assert!((r.turning_angle_deg.unwrap() - turn.to_degrees()).abs() < 1e-9);
    assert!((r.max_turning_angle_deg.unwrap() - dmax.to_degrees()).abs() < 1e-9);
    assert!((r.v_inf_arrival_km_s - r.v_inf_departure_km_s).abs() < 1e-6);
    assert!(r.planet_repeat_miss_au < 1e-9);
    let open_report = SolutionReport::of_solution(&open, &open_cfg, &o.x, None, None);
    assert!(open_report.closure.is_none());
}
