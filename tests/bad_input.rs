//! Table-driven bad input: problem files, study files and CLI flags that must each be
//! refused before any work, with a non-zero exit, no panic, and a message naming the field.

use std::process::{Command, Output};

#[path = "common/continuation.rs"]
mod continuation;
#[path = "common/stopover.rs"]
mod stopover;

const BIN: &str = env!("CARGO_BIN_EXE_sailcycler");

/// The stop-over example; a case appends or replaces one thing.
const PROBLEM: &str = stopover::STOPOVER;

/// A small continuation study; a case appends to `[study]` or replaces one thing.
const STUDY: &str = continuation::CONTINUATION;

fn run(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .output()
        .expect("run sailcycler")
}

/// Run `command` (`solve` or `study`) on `text`; assert a clean refusal naming `needle`.
fn refused(command: &str, text: &str, extra: &[&str], needle: &str) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("input.toml");
    std::fs::write(&path, text).unwrap();
    let out = dir.path().join("out");
    let mut args = vec![
        command,
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ];
    args.extend_from_slice(extra);
    let o = run(&args);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{needle}: accepted; stderr: {stderr}");
    assert!(!stderr.contains("panicked"), "{needle}: {stderr}");
    assert!(
        stderr.contains(needle),
        "{needle}: stderr does not name it:\n{stderr}"
    );
    assert!(
        !out.join("cells").exists() && !out.join("solution.json").exists(),
        "{needle}: work was done before the refusal"
    );
}

fn with(base: &str, from: &str, to: &str) -> String {
    assert!(base.contains(from), "test bug: `{from}`");
    base.replacen(from, to, 1)
}

#[test]
fn problem_files() {
    // (appended text lands in the last table, `[vinf.Mars]`: top-level keys go in with `with`)
    let append = |extra: &str| format!("{PROBLEM}\n{extra}\n");
    let cases: Vec<(String, &str)> = vec![
        (with(PROBLEM, "n_seg = 10", "n_seg = 100000000000"), "n_seg"),
        (with(PROBLEM, "n_seg = 10", "n_seg = 0"), "n_seg"),
        (with(PROBLEM, "cut = 0.5", "cut = nan"), "cut"),
        (with(PROBLEM, "cut = 0.5", "cut = 1.5"), "cut"),
        (
            with(PROBLEM, "synodic_periods = 2", "synodic_periods = inf"),
            "t_max",
        ),
        (
            with(PROBLEM, "synodic_periods = 2", "synodic_periods = 1e9"),
            "t_max",
        ),
        (
            with(
                PROBLEM,
                "t_max = { synodic_periods = 2 }",
                "t_max = { days = -5 }",
            ),
            "t_max",
        ),
        (append("t0_window_days = [0.0, 1e300]"), "t0_window_days"),
        (append("t0_window_days = [10.0, 0.0]"), "t0_window_days"),
        (
            with(
                PROBLEM,
                "cut = 0.5",
                "cut = 0.5\nt0_window_days = [0.0, 10.0]\nt0_window = [\"2030-01-01\", \"2031-01-01\"]",
            ),
            "at most one of t0_window",
        ),
        (
            with(
                PROBLEM,
                "cut = 0.5",
                "cut = 0.5\nt0_window = [\"2030-02-30\", \"2031-01-01\"]",
            ),
            "t0_window[0]",
        ),
        (
            with(
                PROBLEM,
                "cut = 0.5",
                "cut = 0.5\nt0_window = [\"2030-01-01\", \"31 Jan 2031\"]",
            ),
            "t0_window[1]",
        ),
        (
            with(
                PROBLEM,
                "cut = 0.5",
                "cut = 0.5\nt0_window = [\"2031-01-01\", \"2030-01-01\"]",
            ),
            "earliest ≤ latest",
        ),
        (
            "system = \"altaira\"\nsequence = [\"Eden\", \"Yavin\"]\nn_seg = 3\n\
             t_max = { synodic_periods = 1 }\nt0_window = [\"2030-01-01\", \"2031-01-01\"]\n"
                .to_string(),
            "has no calendar",
        ),
        (
            with(
                &with(PROBLEM, "\"simple\"", "\"solar-jpl\""),
                "cut = 0.5",
                "cut = 0.5\nt0_window = [\"2049-01-01\", \"2049-06-01\"]",
            ),
            "validity of the solar-jpl ephemeris",
        ),
        (with(PROBLEM, "cut = 0.5", "cut = 0.5\nbeta_max = 0"), "`beta_max` = 0: allowed 0 < beta_max"),
        (
            with(
                PROBLEM,
                "cut = 0.5",
                "cut = 0.5\nr_p_min = { rule = \"altitude\", altitude_km = 1e12 }",
            ),
            "r_p_min.altitude_km",
        ),
        (
            with(
                PROBLEM,
                "cut = 0.5",
                "cut = 0.5\nr_p_min = { rule = \"radius_factor\", factor = 1e6 }",
            ),
            "r_p_min.factor",
        ),
        (append("[solver]\nhessian = \"newton\""), "hessian"),
        (append("[solver]\nhessian_tol = 0"), "solver.hessian_tol"),
        (with(PROBLEM, "cut = 0.5", "cut = 0.5\nbeta_max = nan"), "`beta_max` = NaN"),
        (
            with(PROBLEM, "cut = 0.5", "cut = 0.5\nmin_leg_fraction = 0"),
            "`min_leg_fraction` = 0",
        ),
        (append("[guess]\nbeta = nan"), "guess.beta"),
        (append("[guess]\nbeta = -1"), "guess.beta"),
        // the default guess β (0.05) above a smaller cap: the message gives the cap
        (with(PROBLEM, "cut = 0.5", "cut = 0.5\nbeta_max = 0.01"), "guess.beta ≤ beta_max = 0.01"),
        (append("[guess]\ncone = nan"), "guess.cone"),
        (append("[guess]\ncone = 3"), "guess.cone"),
        (append("[guess]\ntrials = 0"), "guess.trials"),
        (append("[guess]\ntrials = 100000000"), "guess.trials"),
        (append("[guess]\nwarm_start = \"\""), "guess.warm_start"),
        (
            append("[guess]\nscreen = { iterations = 0, keep = 2 }"),
            "guess.screen.iterations",
        ),
        (
            append("[guess]\nscreen = { iterations = 100, keep = 0 }"),
            "guess.screen.keep",
        ),
        (append("[guess]\nscreen = { iterations = 100 }"), "keep"),
        (
            append("[guess]\nwarm_start = \"missing.json\""),
            "missing.json",
        ),
        (append("[solver]\ntol = nan"), "solver.tol"),
        (append("[solver]\ntol = -1"), "solver.tol"),
        (append("[solver]\nmax_iter = 0"), "solver.max_iter"),
        (append("[solver]\nprint_level = 99"), "solver.print_level"),
        (
            append("[solver]\nproximal_weight = nan"),
            "solver.proximal_weight",
        ),
        (
            append("[solver]\nproximal_weight = 0"),
            "solver.proximal_weight",
        ),
        (
            append("[solver]\nproximal_weight_min = 1"),
            "solver.proximal_weight_min",
        ),
        (
            append("[solver]\nproximal_weight_factor = 1"),
            "solver.proximal_weight_factor",
        ),
        (
            append("[solver]\nproximal_rounds = 0"),
            "solver.proximal_rounds",
        ),
        (
            append("[solver]\nproximal_beta_tol = 0"),
            "solver.proximal_beta_tol",
        ),
        (
            append("[solver]\nproximal_extrapolation = 1.5"),
            "solver.proximal_extrapolation",
        ),
        (
            append("[solver]\nmu_strategy = \"fast\""),
            "solver.mu_strategy",
        ),
        (append("[solver]\nscaling = \"magic\""), "solver.scaling"),
        (append("[solver]\nmax_cpu_time = 0"), "solver.max_cpu_time"),
        (
            append("[integrator]\nfeasibility_tol = nan"),
            "integrator.feasibility_tol",
        ),
        (
            append("[integrator]\nfeasibility_tol = -1e-8"),
            "integrator.feasibility_tol",
        ),
        (append("[integrator]\ntol = 0"), "integrator.tol"),
        (
            append("[integrator]\nvalidation_tol = 2"),
            "integrator.validation_tol",
        ),
        (
            with(
                PROBLEM,
                "[vinf.Mars]\nupper_km_s = 0.0",
                "[vinf.Mars]\nlower_km_s = inf",
            ),
            "vinf.Mars",
        ),
        (
            with(
                PROBLEM,
                "[vinf.Mars]\nupper_km_s = 0.0",
                "[vinf.Mars]\nupper_km_s = nan",
            ),
            "vinf.Mars",
        ),
        (append("[vinf.earth]\nupper_km_s = 1.0"), "vinf.earth"),
        (
            with(PROBLEM, "system = \"simple\"", "system = \"Simple\""),
            "system",
        ),
    ];
    assert!(cases.len() >= 40);
    for (text, needle) in &cases {
        refused("solve", text, &[], needle);
    }
}

/// Values at the edge of their range are accepted: `min_leg_fraction` is bounded by the
/// number of legs (2 for the stop-over), not of encounters (3).
#[test]
fn edge_values_are_accepted() {
    for f in ["0.3", "0.5"] {
        let text = with(
            PROBLEM,
            "cut = 0.5",
            &format!("cut = 0.5\nmin_leg_fraction = {f}"),
        );
        let cfg = sailcycler::config::ProblemConfig::from_toml(&text).unwrap();
        assert!(cfg.to_chain().is_ok(), "min_leg_fraction = {f}");
    }
    let text = with(PROBLEM, "cut = 0.5", "cut = 0.5\nmin_leg_fraction = 0.51");
    let cfg = sailcycler::config::ProblemConfig::from_toml(&text).unwrap();
    assert!(cfg
        .to_chain()
        .unwrap_err()
        .to_string()
        .contains("min_leg_fraction"));
}

#[test]
fn study_files() {
    let add = |extra: &str| with(STUDY, "trials = 1\n", &format!("trials = 1\n{extra}\n"));
    let cases: Vec<(String, &str)> = vec![
        (
            with(STUDY, "trials = 1", "trials = 100000000"),
            "study.trials",
        ),
        (with(STUDY, "trials = 1", "trials = 0"), "study.trials"),
        (add("fresh_trials = 100000000"), "study.fresh_trials"),
        (
            with(
                STUDY,
                "[2.0, 4.0]\nvinf_upper_b",
                "[2.0, 2.0]\nvinf_upper_b",
            ),
            "study.vinf_upper_a_km_s",
        ),
        (
            with(
                STUDY,
                "vinf_upper_b_km_s = [2.0, 4.0]",
                "vinf_upper_b_km_s = [2.0, nan]",
            ),
            "study.vinf_upper_b_km_s",
        ),
        (with(STUDY, "n_pairs = 1", "n_pairs = 0"), "study.n_pairs"),
        (
            with(STUDY, "n_pairs = 1", "n_pairs = 1000000"),
            "study.n_pairs",
        ),
        (add("sweeps = 1000"), "study.sweeps"),
        (add("seeds = [\"magic\"]"), "seeds"),
        (with(STUDY, "n_seg = 4", "n_seg = 100000"), "n_seg"),
        // fields every cell sets are refused, not silently overwritten
        (
            format!("{STUDY}sequence = [\"Earth\", \"Mars\"]\n"),
            "problem.sequence",
        ),
        (
            format!("{STUDY}t_max = {{ days = 100 }}\n"),
            "problem.t_max",
        ),
        (
            format!("{STUDY}[problem.vinf.Earth]\nupper_km_s = 1.0\n"),
            "problem.vinf",
        ),
        (
            format!("{STUDY}[problem.guess]\nwarm_start = \"mit\"\n"),
            "problem.guess.warm_start",
        ),
        (
            format!("{STUDY}[problem.guess]\nscreen = {{ iterations = 100, keep = 2 }}\n"),
            "problem.guess.screen",
        ),
        (
            add("screen = { iterations = 100, keep = 0 }"),
            "study.screen.keep",
        ),
        (add("seeds = [\"previous\"]"), "study.seeds"),
        (
            format!("{STUDY}[problem.solver]\nproximal_weight = nan\n"),
            "solver.proximal_weight",
        ),
        (
            format!("{STUDY}[problem.guess]\nbeta = inf\n"),
            "guess.beta",
        ),
    ];
    for (text, needle) in &cases {
        refused("study", text, &[], needle);
    }
}

#[test]
fn cli_flags() {
    refused(
        "solve",
        PROBLEM,
        &["--warm-start", "no-such-file.json"],
        "no-such-file.json",
    );
    refused(
        "solve",
        PROBLEM,
        &["--print-level", "99"],
        "solver.print_level",
    );
    refused("solve", PROBLEM, &["--trials", "0"], "guess.trials");
    refused("study", STUDY, &["--shard", "3/2"], "--shard");
}

#[test]
fn closed_pipe_is_quiet() {
    use std::io::Read;
    let mut child = Command::new(BIN)
        .arg("info")
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // the reader goes away before the first line
    let status = child.wait().unwrap();
    let mut err = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    assert!(!err.contains("panicked"), "{err}");
    assert!(status.success(), "{status:?}: {err}");
}
