//! The minimum-β solve is a real minimum: a solve stopped by its round cap is reported
//! *not* converged; a reported optimum re-solved from itself does not lower β by more than
//! 1e-4 (relative); from the MIT seed the simple Earth–Mars 7-pair cycler with relaxed v∞
//! bounds reaches β < 0.01 (an order of magnitude below the default-guess continuation).

use sailcycler::config::{HessianMode, ProblemConfig};
use sailcycler::nlp::ipopt::IpoptStatus;
use sailcycler::nlp::solve::{solve_from, SolveStatus, StopReason};
use sailcycler::nlp::warm_start;

fn example(file: &str) -> ProblemConfig {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/").to_string() + file;
    ProblemConfig::from_toml(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The default guess of trial 0 of `cfg`.
fn default_start(cfg: &ProblemConfig) -> Vec<f64> {
    use rand::SeedableRng;
    let chain = cfg.to_chain().unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(cfg.guess.seed);
    sailcycler::nlp::guess::default_guess(&chain, &cfg.guess, &mut rng)
}

#[test]
fn round_cap_is_not_convergence() {
    // the quasi-Newton mode, whose rounds are short proximal steps: two rounds both succeed
    // while β still falls
    let mut cfg = example("earth_self_cycler.toml");
    cfg.solver.hessian = HessianMode::LimitedMemory;
    cfg.solver.proximal_rounds = 2;
    let chain = cfg.to_chain().unwrap();
    let t = solve_from(&chain, default_start(&cfg), 0, &cfg.solver, &cfg.integrator).unwrap();
    assert_eq!(t.rounds, 2);
    assert_eq!(t.history.len(), 2);
    // both rounds succeed and β still falls: the old driver called this converged
    assert!(
        t.history.iter().all(|r| r.status.is_success()),
        "{:?}",
        t.history
    );
    assert_eq!(t.stop, StopReason::RoundCap, "{:?}", t.history);
    assert!(!t.converged);
    // the returned point is the best validated round, not necessarily the last
    let best = t
        .history
        .iter()
        .filter(|r| r.feasible)
        .map(|r| r.beta)
        .fold(f64::INFINITY, f64::min);
    assert_eq!(t.beta, best);
    assert!(t.is_feasible());
}

#[test]
fn one_newton_round_is_not_convergence() {
    // the Newton mode converges only when a second round, re-solved from the first one's
    // solution, confirms β: a single round is a round cap whatever IPOPT reports
    let mut cfg = example("earth_self_cycler.toml");
    assert_eq!(cfg.solver.hessian, HessianMode::Exact);
    cfg.solver.proximal_rounds = 1;
    let chain = cfg.to_chain().unwrap();
    let t = solve_from(&chain, default_start(&cfg), 0, &cfg.solver, &cfg.integrator).unwrap();
    assert_eq!(t.history.len(), 1);
    assert_eq!(t.history[0].status, IpoptStatus::SolveSucceeded);
    assert!(t.history[0].hessians > 0, "the Hessian was used");
    assert_eq!(t.stop, StopReason::RoundCap);
    assert!(!t.converged);
}

/// A failed round at the largest proximal weight that neither moved the centre nor was
/// anchored beyond it is not run again: the next round would start from the same centre,
/// anchor, weight and multipliers, and IPOPT would repeat it exactly. The 2-leg stop-over
/// from a default guess with 5 IPOPT iterations per round fails every round; the trial climbs
/// to ρ_max, stops there with `solver_failure` after one failure (the old rule ran a second,
/// identical round) and its history has no two identical consecutive rounds.
#[test]
fn a_failed_round_at_the_largest_weight_is_not_repeated() {
    let mut cfg = example("earth_mars_stopover.toml");
    cfg.solver.max_iter = 5;
    cfg.solver.round_max_iter = 5;
    let chain = cfg.to_chain().unwrap();
    let t = solve_from(&chain, default_start(&cfg), 0, &cfg.solver, &cfg.integrator).unwrap();
    assert_eq!(t.stop, StopReason::SolverFailure, "{:?}", t.history);
    assert!(!t.converged);
    assert!(t.history.iter().all(|r| !r.feasible), "{:?}", t.history);
    let (rho0, _) = cfg.solver.proximal_weights();
    let rho_max = rho0 * cfg.solver.proximal_weight_factor.powi(2);
    let at_max: Vec<_> = t
        .history
        .iter()
        .filter(|r| r.weight >= rho_max * (1.0 - 1e-12))
        .collect();
    assert_eq!(at_max.len(), 1, "{:?}", t.history);
    for w in t.history.windows(2) {
        assert!(
            !(w[0].weight == w[1].weight
                && w[0].beta == w[1].beta
                && w[0].iterations == w[1].iterations),
            "a repeated round: {:?}",
            t.history
        );
    }
}

/// The problem of cell `key` of the committed results folder `dir` (relative to the
/// repository; the folder's own `study.toml`) and the cell's result file.
fn committed_cell(dir: &str, key: &str) -> (ProblemConfig, sailcycler::study::CellResult) {
    use sailcycler::study::{read_cell, StudyConfig};
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(dir);
    let cfg =
        StudyConfig::from_toml(&std::fs::read_to_string(dir.join("study.toml")).unwrap()).unwrap();
    let cell = cfg
        .cells()
        .unwrap()
        .into_iter()
        .find(|c| c.key == key)
        .expect("cell of the grid");
    (cell.problem, read_cell(&dir, key).expect("committed cell"))
}

/// A stop test that holds in a worse minimum than the point returned is not convergence: the
/// S3 simple cell a6_b10 of the earlier angle-coordinate grid (v∞ ≤ 6/10 km/s, β = 0.005452,
/// `tests/data/s3-simple-angles-grid`), re-solved from itself in angles,
/// settles at β ≈ 0.0213 in two confirming rounds; the start is kept (it is lower) and the
/// trial reports `settled_higher`, not `converged` (nor a round cap: no cap was hit).
#[test]
fn settling_in_a_higher_minimum_is_not_convergence() {
    let (p, r) = committed_cell("tests/data/s3-simple-angles-grid", "a6_b10");
    let (beta, x) = (r.beta.unwrap(), r.x.unwrap());
    let chain = p.to_chain().unwrap();
    let t = solve_from(&chain, x, 0, &p.solver, &p.integrator).unwrap();
    let settled = t.history.last().unwrap();
    assert!(
        settled.feasible && settled.beta > 1.5 * beta,
        "{:?}",
        t.history
    );
    assert_eq!(t.status, SolveStatus::Start);
    assert_eq!(t.beta, beta);
    assert_eq!(t.stop, StopReason::SettledHigher, "{:?}", t.history);
    assert!(!t.converged);
    assert!(t.is_feasible());
}

/// Solve to convergence, then re-solve from the optimum: β must not drop by > 1e-4 relative.
fn fixed_point(cfg: &ProblemConfig, start: Vec<f64>) -> (f64, f64) {
    let chain = cfg.to_chain().unwrap();
    let first = solve_from(&chain, start, 0, &cfg.solver, &cfg.integrator).unwrap();
    assert!(first.converged, "{:?} {:?}", first.stop, first.history);
    assert!(first.is_feasible());
    let again = solve_from(&chain, first.x.clone(), 0, &cfg.solver, &cfg.integrator).unwrap();
    assert!(again.is_feasible());
    assert!(
        again.beta >= first.beta * (1.0 - 1e-4),
        "re-solve lowered β from {} to {} ({:?})",
        first.beta,
        again.beta,
        again.history
    );
    (first.beta, again.beta)
}

#[test]
fn earth_self_cycler_optimum_is_a_fixed_point() {
    let cfg = example("earth_self_cycler.toml");
    let (b0, b1) = fixed_point(&cfg, default_start(&cfg));
    eprintln!("Earth self-cycler: β = {b0} → re-solved {b1}");
    assert!((0.040..0.047).contains(&b0), "{b0}");
}

#[test]
fn near_ballistic_earth_mars_from_the_mit_seed() {
    let cfg = example("earth_mars_near_ballistic.toml");
    let chain = cfg.to_chain().unwrap();
    let start = warm_start::mit_start(&chain).unwrap();
    let again = warm_start::mit_start(&chain).unwrap();
    assert_eq!(start, again, "the MIT seed is deterministic");
    let t = solve_from(&chain, start, 0, &cfg.solver, &cfg.integrator).unwrap();
    eprintln!(
        "near-ballistic Earth–Mars: β = {} ({:?}, {} rounds, {} iterations)",
        t.beta, t.stop, t.rounds, t.iterations
    );
    assert!(t.is_feasible(), "{:?}", t.validation);
    assert!(t.beta < 0.01, "β = {}", t.beta);
    assert!(t.converged, "{:?} {:?}", t.stop, t.history);
    // and it is a fixed point: re-solved from itself β does not fall by > 1e-4
    let again = solve_from(&chain, t.x.clone(), 0, &cfg.solver, &cfg.integrator).unwrap();
    assert!(again.is_feasible());
    assert!(
        again.beta >= t.beta * (1.0 - 1e-4),
        "{} → {}",
        t.beta,
        again.beta
    );
}

/// Committed optima are fixed points: re-solved from the reported optimum with the study's own
/// settings, β does not fall by > 1e-6 absolute (the audit's rule). A sample of the canonical
/// folders, one or two cells each, among them the lowest-β cell of every S3 grid (the relaxed
/// corners, where the families are many); `sailcycler audit` (audit.json in each folder)
/// covers every cell.
#[test]
fn canonical_cells_are_fixed_points() {
    for (study, keys) in [
        ("s1-earth", &["n3_v1", "n7_v1.5"][..]),
        ("s1-venus", &["n5_v4"][..]),
        ("s1-eden", &["n6_v3"][..]),
        ("s2-altaira-eden-yavin", &["p8"][..]),
        ("s3-simple-earth-mars", &["a4_b6", "a8_b12"][..]),
        ("s3-solar-earth-mars", &["a8_b12"][..]),
        ("s3-altaira-eden-yavin", &["a10_b12"][..]),
    ] {
        let dir = format!("papers/sail-cyclers/results/{study}");
        for &key in keys {
            let (p, r) = committed_cell(&dir, key);
            let beta = r.beta.unwrap();
            let chain = p.to_chain().unwrap();
            let again = solve_from(&chain, r.x.unwrap(), 0, &p.solver, &p.integrator).unwrap();
            eprintln!(
                "{study} {key}: committed β = {beta} ({}), re-solved {} ({:?})",
                r.source, again.beta, again.stop
            );
            assert!(again.is_feasible());
            assert!(
                again.beta >= beta - 1e-6,
                "{study} {key}: re-solve lowered β from {beta} to {}",
                again.beta
            );
        }
    }
}

/// A trial never returns a worse point than the feasible start it was given: with one IPOPT
/// iteration allowed, the re-solve of an optimum returns the optimum itself (status "start")
/// or a validated point of no higher β.
#[test]
fn a_feasible_start_is_never_lost() {
    let mut cfg = example("earth_self_cycler.toml");
    let chain = cfg.to_chain().unwrap();
    let first = solve_from(&chain, default_start(&cfg), 0, &cfg.solver, &cfg.integrator).unwrap();
    assert!(first.is_feasible());
    cfg.solver.max_iter = 1;
    cfg.solver.proximal_rounds = 1;
    let again = solve_from(&chain, first.x.clone(), 0, &cfg.solver, &cfg.integrator).unwrap();
    assert_eq!(
        again.history[0].status,
        IpoptStatus::MaximumIterationsExceeded
    );
    assert!(again.is_feasible(), "{:?}", again.validation);
    assert!(again.beta <= first.beta, "{} > {}", again.beta, first.beta);
    assert!(!again.converged);
    if again.beta == first.beta {
        assert_eq!(again.status, SolveStatus::Start);
        assert_eq!(again.x, first.x);
    }
}

/// A reported optimum that was none: a fresh-start S3 simple cell a2_b2 of an early reduced
/// grid (v∞ ≤ 8/12 km/s, β = 0.0417, stopped by an old 30-round cap while β still fell;
/// `tests/data/s3-simple-round-capped`). Solved from it, the converging solve must pass its stop test below that β,
/// and the optimum it returns must be a fixed point (re-solved, β does not fall by > 1e-4).
#[test]
fn the_old_round_capped_fresh_cell_solves_to_a_fixed_point() {
    let (p, r) = committed_cell("tests/data/s3-simple-round-capped", "a2_b2");
    let old = r.beta.unwrap();
    let (beta, again) = fixed_point(&p, r.x.unwrap());
    eprintln!("round-capped a2_b2: committed {old}, converged {beta}, re-solved {again}");
    assert!(beta < old, "{beta} vs the committed {old}");
}

/// The clock weight floor (`solver.clock_weight_floor`): every clock angle's proximal weight
/// is `max(ρ, κ_c s_c²)`, every other variable's stays ρ, and 0 leaves every weight at ρ.
#[test]
fn clock_weight_floor_acts_on_the_clock_angles_only() {
    use sailcycler::nlp::problem::{proximal_weights, variable_scales};
    let cfg = example("earth_self_cycler.toml");
    let chain = cfg.to_chain().unwrap();
    let s = variable_scales(&chain);
    let l = chain.layout();
    let clocks: Vec<usize> = (0..chain.n_legs())
        .flat_map(|k| (0..chain.shape.n_seg).map(move |i| (k, i)))
        .map(|(k, i)| l.clock(k, i))
        .collect();
    assert_eq!(clocks.len(), 30);
    for (rho, floor) in [(1e-9, 1e-4), (1e-2, 1e-4), (1e-9, 0.0)] {
        let w = proximal_weights(&chain, &s, rho, floor);
        for (i, &wi) in w.iter().enumerate() {
            let expected = if clocks.contains(&i) {
                rho.max(floor * s[i] * s[i])
            } else {
                rho
            };
            assert_eq!(wi, expected, "slot {i}, ρ = {rho}, κ = {floor}");
        }
    }
    // the floor binds where it should: in the Newton mode, not in the quasi-Newton one
    let w = proximal_weights(&chain, &s, 1e-9, 1e-4);
    assert!(clocks.iter().all(|&c| w[c] == 1e-4));
    let w = proximal_weights(&chain, &s, 1e-2, 1e-4);
    assert!(clocks.iter().all(|&c| w[c] == 1e-2));
}

/// The stop-over cell a6_b0 of a 32-trial simple grid in the angle coordinates
/// (`tests/data/s3-simple-angles-32`; v∞ ≤ 6 km/s at Earth, ≤ 0 at Mars),
/// solved from its neighbour a5_b0's solution: without the floor its Newton rounds wander
/// along the clock angles and the trial ends on a solver failure (benches/NLP.md: 2 013
/// iterations for this start); with the floor 1e-4 the floored rounds settle, the floor is
/// lifted, and a round of the real problem's proximal problem confirms the point — the stop
/// test is passed without the floor — at the grid's β (0.2026107, 32 trials) within 1e-5.
#[test]
fn clock_weight_floor_settles_a_stop_over_cell() {
    let (mut p, cell) = committed_cell("tests/data/s3-simple-angles-32", "a6_b0");
    let (_, neighbour) = committed_cell("tests/data/s3-simple-angles-32", "a5_b0");
    p.solver.clock_weight_floor = 1e-4;
    p.solver.steering_variables = sailcycler::config::SteeringVariables::Angles;
    let chain = p.to_chain().unwrap();
    let t = solve_from(&chain, neighbour.x.unwrap(), 0, &p.solver, &p.integrator).unwrap();
    let beta = cell.beta.unwrap();
    assert!(t.converged, "{:?} {:?}", t.stop, t.history);
    assert!(t.is_feasible());
    let floors: Vec<f64> = t.history.iter().map(|r| r.clock_floor).collect();
    assert_eq!(floors[0], 1e-4, "{floors:?}");
    assert_eq!(
        *floors.last().unwrap(),
        0.0,
        "the stop test's round is unfloored"
    );
    assert!(
        floors.windows(2).all(|w| w[1] <= w[0]),
        "lifted once, never restored: {floors:?}"
    );
    assert!(
        (t.beta - beta).abs() <= 1e-5 * beta,
        "β = {} against the grid's {beta}",
        t.beta
    );
    assert!(t.kkt_residual.unwrap() < 1e-5, "{:?}", t.kkt_residual);
}

/// The same stop-over cell a6_b0 from a5_b0's solution in the stereographic steering
/// coordinates (`solver.steering_variables`, docs/nlp.md): no floor needed — the trial
/// converges at the grid's β or lower (benches/NLP.md: 8 of 8 trials, against 0 of 8 in
/// angles), and its optimum is a fixed point: re-solved from itself, β does not fall by more
/// than 1e-4.
#[test]
fn stereographic_coordinates_settle_a_stop_over_cell() {
    let (mut p, cell) = committed_cell("tests/data/s3-simple-angles-32", "a6_b0");
    let (_, neighbour) = committed_cell("tests/data/s3-simple-angles-32", "a5_b0");
    p.solver.steering_variables = sailcycler::config::SteeringVariables::Stereographic;
    let (beta, again) = fixed_point(&p, neighbour.x.unwrap());
    let grid = cell.beta.unwrap();
    assert!(
        beta <= grid * (1.0 + 1e-5),
        "β = {beta} against the grid's {grid}"
    );
    eprintln!("a6_b0 stereographic: {beta}, re-solved {again}, grid {grid}");
}

/// Why the stereographic coordinates are the default: in angles a face-on segment sits on the
/// bound `a = 0`, where its clock has no effect, so the KKT conditions there only ask that
/// turning off face-on *at the segment's current clock* does not lower β — a descent at
/// another clock goes unseen. Regular cell a2_b3 (v∞ ≤ 2/3 km/s) from a2_b2's solution: the
/// angle solve passes its stop test with face-on segments; the stereographic solve from that
/// point (the face-on sail an ordinary interior point) goes on to a β lower by more than
/// 1e-4, and that point is a fixed point of the angle solve too (its stop test holds there
/// without lowering β), so it is the angle point that was not a minimum.
#[test]
fn face_on_stops_of_the_angle_coordinates_are_not_minima() {
    use sailcycler::config::SteeringVariables;
    let (mut p, _) = committed_cell("tests/data/s3-simple-angles-32", "a2_b3");
    let (_, neighbour) = committed_cell("tests/data/s3-simple-angles-32", "a2_b2");
    let chain = p.to_chain().unwrap();
    let layout = chain.layout();
    let face_on = |x: &[f64]| {
        (0..chain.n_legs())
            .flat_map(|k| (0..chain.shape.n_seg).map(move |i| (k, i)))
            .filter(|&(k, i)| x[layout.cone(k, i)] < 1e-6)
            .count()
    };
    let mut solve = |steering, start: Vec<f64>| {
        p.solver.steering_variables = steering;
        let t = solve_from(&chain, start, 0, &p.solver, &p.integrator).unwrap();
        eprintln!(
            "{steering:?}: β = {} ({:?}, {} iterations), {} face-on segments",
            t.beta,
            t.stop,
            t.iterations,
            face_on(&t.x)
        );
        assert!(
            t.converged && t.is_feasible(),
            "{steering:?}: {:?}",
            t.history
        );
        t
    };
    let angles = solve(SteeringVariables::Angles, neighbour.x.unwrap());
    assert!(
        face_on(&angles.x) > 0,
        "the angle stop has face-on segments"
    );
    let stereographic = solve(SteeringVariables::Stereographic, angles.x.clone());
    assert!(
        stereographic.beta < angles.beta * (1.0 - 1e-4),
        "{} against the angle stop's {}",
        stereographic.beta,
        angles.beta
    );
    let again = solve(SteeringVariables::Angles, stereographic.x.clone());
    assert!(
        again.beta >= stereographic.beta * (1.0 - 1e-5),
        "the angle solve lowered the stereographic point {} to {}",
        stereographic.beta,
        again.beta
    );
}
