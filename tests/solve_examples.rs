//! The example problems solved through the library, exactly as `sailcycler solve` does
//! (`ProblemConfig::from_toml` → `to_chain` → `nlp::multistart::multi_start_default`): a best
//! trial exists and is validated feasible within the stated tolerance, it reports
//! `converged` exactly when the minimum-β stop test held, T_max, the t0 window, the v∞ bounds
//! and the flyby limits hold, β is sane. Wall and CPU time are printed, not asserted (timings
//! are measured by `benches/nlp.rs`).
//!
//! The tests are serialised (a mutex) so each one's printed wall time is its own; the
//! multi-start inside uses every core (rayon). Run with
//! `cargo test --release --test solve_examples -- --nocapture` to see the β found.

use sailcycler::chain::flyby::max_turning_angle;
use sailcycler::chain::Chain;
use sailcycler::config::ProblemConfig;
use sailcycler::nlp::multistart::multi_start_default;
use sailcycler::nlp::solve::{MultiStart, StopReason};
use std::sync::Mutex;
use std::time::{Duration, Instant};

static SERIAL: Mutex<()> = Mutex::new(());

/// CPU time (user + system, all threads) of this process [s], from `/proc/self/stat`
/// (fields 14 and 15, in clock ticks of 1/100 s on Linux); 0 where unavailable.
fn process_cpu_s() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return 0.0;
    };
    let Some(rest) = stat.rsplit_once(')').map(|(_, r)| r) else {
        return 0.0;
    };
    let f: Vec<&str> = rest.split_whitespace().collect();
    // `rest` starts at field 3 (state): utime is field 14 → index 11
    let ticks = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    (ticks(11) + ticks(12)) / 100.0
}

/// 1-minute load average, if known.
fn load_average() -> Option<f64> {
    std::fs::read_to_string("/proc/loadavg")
        .ok()?
        .split_whitespace()
        .next()?
        .parse()
        .ok()
}

/// Timing of one multi-start.
struct Timing {
    wall: Duration,
    cpu_s: f64,
    threads: usize,
    load_before: Option<f64>,
    load_after: Option<f64>,
}

impl Timing {
    /// Wall time the run would take on a quiet machine with this many threads: at least
    /// the CPU time shared over the threads.
    fn quiet_estimate_s(&self) -> f64 {
        self.cpu_s / self.threads as f64
    }
}

fn solve_example(file: &str) -> (ProblemConfig, Chain, MultiStart, Timing) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/").to_string() + file;
    let text = std::fs::read_to_string(&path).unwrap();
    let cfg = ProblemConfig::from_toml(&text).unwrap();
    let chain = cfg.to_chain().unwrap();
    let _guard = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let load_before = load_average();
    let cpu0 = process_cpu_s();
    let start = Instant::now();
    let ms = multi_start_default(&chain, &cfg).unwrap();
    let wall = start.elapsed();
    let timing = Timing {
        wall,
        cpu_s: process_cpu_s() - cpu0,
        threads: rayon::current_num_threads().min(cfg.guess.trials),
        load_before,
        load_after: load_average(),
    };
    (cfg, chain, ms, timing)
}

/// The common checks; returns β of the best trial.
fn check(name: &str, cfg: &ProblemConfig, chain: &Chain, ms: &MultiStart, timing: &Timing) -> f64 {
    for t in &ms.trials {
        eprintln!(
            "{name}: trial {} {:<28} beta = {:.6}  {:>5} it  {:>5.1} s  {:?}",
            t.trial,
            t.status,
            t.beta,
            t.iterations,
            t.wall_time_s,
            t.validation.as_ref().map(|v| (v.max_violation, v.feasible))
        );
    }
    let best = ms
        .best_trial()
        .unwrap_or_else(|| panic!("{name}: no validated feasible trial"));
    // converged ⇔ the minimum-β stop test held (a round cap is reported as such)
    assert_eq!(
        best.converged,
        best.stop == StopReason::Converged,
        "{name}: {:?}",
        best.stop
    );
    let v = best.validation.as_ref().expect("validation ran");
    assert!(v.feasible, "{name}: {v:?}");
    assert_eq!(
        v.feasibility_tol, cfg.integrator.feasibility_tol,
        "{name}: the stated tolerance is the configured one"
    );
    assert!(
        v.max_violation <= v.feasibility_tol,
        "{name}: max violation {:e} > {:e}",
        v.max_violation,
        v.feasibility_tol
    );
    assert!(
        v.integrator_tol <= cfg.integrator.tol,
        "{name}: validation must be at least as tight as the NLP"
    );

    // the best is the lowest β among the feasible trials
    for t in ms.trials.iter().filter(|t| t.is_feasible()) {
        assert!(
            best.beta <= t.beta,
            "{name}: trial {} has lower β {}",
            t.trial,
            t.beta
        );
    }

    // T_max, from the decision vector directly
    let l = chain.layout();
    let x = &best.x;
    let total: f64 = (0..chain.n_legs()).map(|k| x[l.duration(k)]).sum();
    assert!(
        total <= chain.t_max * (1.0 + 1e-9),
        "{name}: Σ T_k = {total} > T_max = {}",
        chain.t_max
    );
    for k in 0..chain.n_legs() {
        assert!(
            x[l.duration(k)] >= chain.min_leg_duration * (1.0 - 1e-9),
            "{name}: leg {k} too short"
        );
    }
    let (a, b) = chain.t0_window;
    assert!(
        x[l.t0()] >= a - 1e-9 && x[l.t0()] <= b + 1e-9,
        "{name}: t0 outside its window"
    );

    // β
    let beta = best.beta;
    assert_eq!(beta, x[l.beta()]);
    assert!(beta > 0.0 && beta < 0.5, "{name}: β = {beta}");

    // per-node excess speeds (|v∞| = v |d̂|) within the planet's bounds, km/s
    let u = chain.system.units();
    for j in 0..=chain.n_legs() {
        let sb = chain.speed_bounds[j];
        let mut slots = Vec::new();
        if j > 0 {
            slots.push(l.v_in(j));
        }
        if j < chain.n_legs() {
            slots.push(l.v_out(j));
        }
        for s in slots {
            let vinf =
                x[s] * (x[s + 1] * x[s + 1] + x[s + 2] * x[s + 2] + x[s + 3] * x[s + 3]).sqrt();
            let tol = u.kms_to_nd(1e-6);
            assert!(
                vinf >= sb.lower - tol && vinf <= sb.upper + tol,
                "{name}: node {j} |v∞| = {} km/s",
                vinf * u.velocity_km_s()
            );
        }
    }

    // flybys: the turn between v∞⁻ and v∞⁺ (atan2) within δ_max, independent of the NLP row
    for &j in &chain.rows().flyby_nodes {
        let f = chain.flyby_vars(x, j);
        let (a, b) = (f.d_in * f.v_in, f.d_out * f.v_out);
        let turn = a.cross(&b).norm().atan2(a.dot(&b));
        let dmax = max_turning_angle(&chain.bodies[j], a.norm());
        assert!(
            turn <= dmax + 1e-6,
            "{name}: node {j} turn {turn} > δ_max {dmax}"
        );
        assert!(
            (a.norm() - b.norm()).abs() <= u.kms_to_nd(1e-5),
            "{name}: node {j} |v∞⁻| ≠ |v∞⁺|"
        );
        eprintln!(
            "{name}: node {j} |v∞| = {:.4} km/s, turn {:.3}° of δ_max {:.3}°",
            a.norm() * u.velocity_km_s(),
            turn.to_degrees(),
            dmax.to_degrees()
        );
    }

    let wall = timing.wall.as_secs_f64();
    eprintln!(
        "{name}: beta = {beta:.8} (trial {}, {}, {} iterations), max violation {:.2e} ≤ {:.0e}, total flight {:.2} d of T_max {:.2} d",
        best.trial,
        best.status,
        best.iterations,
        v.max_violation,
        v.feasibility_tol,
        u.nd_to_days(total),
        u.nd_to_days(chain.t_max),
    );
    eprintln!(
        "{name}: wall time {wall:.1} s, CPU time {:.1} s on {} threads (quiet-machine estimate ≥ {:.1} s), load average {:?} → {:?}",
        timing.cpu_s,
        timing.threads,
        timing.quiet_estimate_s(),
        timing.load_before,
        timing.load_after
    );
    beta
}

#[test]
fn earth_self_cycler_converges_and_validates() {
    let (cfg, chain, ms, timing) = solve_example("earth_self_cycler.toml");
    assert_eq!(chain.n_legs(), 3);
    let beta = check("earth_self_cycler", &cfg, &chain, &ms, &timing);
    let best = ms.best_trial().unwrap();
    assert!(best.converged, "{:?}: {:?}", best.stop, best.history);
    // 3 legs within one Earth year, v∞ ≥ 1 km/s at every encounter: a nonzero sail is needed
    assert!(beta > 1e-4, "β = {beta}");
}

#[test]
fn earth_mars_stopover_validates() {
    let (cfg, chain, ms, timing) = solve_example("earth_mars_stopover.toml");
    assert_eq!(chain.n_legs(), 2);
    // instantaneous stop-over: v∞ fixed at 0, so no flyby rows at the intermediate node
    assert!(chain.rows().flyby_nodes.is_empty());
    check("earth_mars_stopover", &cfg, &chain, &ms, &timing);
    // zero excess speed at every encounter
    let best = ms.best_trial().unwrap();
    let l = chain.layout();
    for k in 0..chain.n_legs() {
        assert!(best.x[l.v_out(k)].abs() < 1e-12 && best.x[l.v_in(k + 1)].abs() < 1e-12);
    }
}

#[test]
fn earth_mars_jpl_2030_validates_on_real_dates() {
    let (cfg, chain, ms, timing) = solve_example("earth_mars_jpl_2030.toml");
    assert_eq!(chain.system.name, "solar-jpl");
    assert_eq!(chain.n_legs(), 2);
    // the calendar window is the one of the file, exactly
    let sys = &chain.system;
    let lo = sys.time_of_date("t0_window[0]", "2030-01-01").unwrap();
    let hi = sys.time_of_date("t0_window[1]", "2032-01-01").unwrap();
    assert_eq!(chain.t0_window, (lo, hi));
    // a Mars flyby: one flyby node
    assert_eq!(chain.rows().flyby_nodes, vec![1]);
    let beta = check("earth_mars_jpl_2030", &cfg, &chain, &ms, &timing);
    // the encounters are printed as TDB dates, departure inside 2030–2031
    let best = ms.best_trial().unwrap();
    let epochs = chain.node_epochs(&best.x);
    let departure = sys.calendar_date(epochs[0]).unwrap();
    assert!(
        departure.starts_with("2030-") || departure.starts_with("2031-"),
        "{departure}"
    );
    // the solution report: calendar epochs, and the Sun's catalogue sails for comparison
    let best_index = ms.best.expect("a best trial");
    let report = sailcycler::report::solution::SolutionReport::new(&chain, &cfg, &ms, best_index);
    for (node, &t) in report.nodes.iter().zip(&epochs) {
        assert_eq!(node.epoch_calendar, sys.calendar_date(t));
    }
    let sails: Vec<&str> = report.known_sails.iter().map(|s| s.name.as_str()).collect();
    assert!(
        sails.contains(&"IKAROS") && sails.contains(&"NEA Scout"),
        "{sails:?}"
    );
    eprintln!(
        "earth_mars_jpl_2030: beta = {beta:.6}, encounters {:?}",
        epochs
            .iter()
            .map(|&t| sys.calendar_date(t).unwrap())
            .collect::<Vec<_>>()
    );
}
