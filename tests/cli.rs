//! The `sailcycler` binary on bad problem files: each must exit non-zero, before any solve,
//! with an error on stderr that names the offending field and the allowed values or range.
//! Also `--help` of the binary and of `solve`.

use std::path::Path;
use std::process::{Command, Output};

#[path = "common/stopover.rs"]
mod stopover;

const BIN: &str = env!("CARGO_BIN_EXE_sailcycler");

/// A valid problem (the stop-over example); each test changes one thing.
const VALID: &str = stopover::STOPOVER;

fn run(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .output()
        .expect("run sailcycler")
}

/// Write `text` as `problem.toml` in a fresh temp dir and run `solve` on it (the output
/// directory is inside the temp dir too, so nothing leaks into the work tree).
fn solve_text(text: &str) -> (Output, String) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("problem.toml");
    std::fs::write(&path, text).unwrap();
    let out = dir.path().join("out");
    let o = run(&[
        "solve",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(
        !out.join("solution.json").exists(),
        "a bad problem must not produce a solution"
    );
    (o, stderr)
}

/// Assert failure, and that stderr contains every one of `needles`.
fn assert_rejected(text: &str, needles: &[&str]) -> String {
    let (o, stderr) = solve_text(text);
    assert!(
        !o.status.success(),
        "expected a non-zero exit; stderr: {stderr}"
    );
    assert_eq!(o.status.code(), Some(1), "exit code; stderr: {stderr}");
    assert!(
        stderr.starts_with("error: "),
        "stderr should be one `error:` line: {stderr}"
    );
    for n in needles {
        assert!(stderr.contains(n), "stderr should mention `{n}`:\n{stderr}");
    }
    // no panic, no backtrace: a clean error
    assert!(!stderr.contains("panicked"), "{stderr}");
    eprintln!("{}", stderr.trim_end());
    stderr
}

fn replace(from: &str, to: &str) -> String {
    assert!(
        VALID.contains(from),
        "test bug: `{from}` not in the base problem"
    );
    VALID.replacen(from, to, 1)
}

#[test]
fn unknown_system() {
    let t = replace(r#"system = "simple""#, r#"system = "tatooine""#);
    assert_rejected(&t, &["system", "tatooine", "simple", "solar", "altaira"]);
}

#[test]
fn unknown_planet() {
    let t = replace(
        r#"["Earth", "Mars", "Earth"]"#,
        r#"["Earth", "Vulcan", "Earth"]"#,
    );
    assert_rejected(&t, &["planet", "Vulcan", "Earth", "Mars"]);
}

/// The field of an unknown planet is `sequence`: the message should say so.
#[test]
fn unknown_planet_names_the_sequence_field() {
    let t = replace(
        r#"["Earth", "Mars", "Earth"]"#,
        r#"["Earth", "Vulcan", "Earth"]"#,
    );
    assert_rejected(&t, &["sequence"]);
}

#[test]
fn sequence_shorter_than_two_encounters() {
    let t = replace(r#"["Earth", "Mars", "Earth"]"#, r#"["Earth"]"#)
        .replace("[vinf.Mars]\nupper_km_s = 0.0\n", "");
    assert_rejected(&t, &["sequence", "at least two encounters"]);
    let t = replace(r#"["Earth", "Mars", "Earth"]"#, "[]")
        .replace("[vinf.Mars]\nupper_km_s = 0.0\n", "")
        .replace("[vinf.Earth]\nupper_km_s = 0.0\n", "");
    assert_rejected(&t, &["sequence", "at least two encounters"]);
}

#[test]
fn zero_segments() {
    assert_rejected(&replace("n_seg = 10", "n_seg = 0"), &["n_seg", "[1, 200]"]);
}

#[test]
fn negative_segments_is_a_type_error_naming_the_field() {
    assert_rejected(&replace("n_seg = 10", "n_seg = -3"), &["n_seg"]);
}

#[test]
fn cut_outside_unit_interval() {
    for bad in ["1.5", "-0.1", "nan"] {
        let s = assert_rejected(
            &replace("cut = 0.5", &format!("cut = {bad}")),
            &["cut", "0 ≤ cut ≤ 1"],
        );
        assert!(!s.contains("problem file"), "{s}");
    }
}

#[test]
fn non_positive_t_max() {
    for bad in [
        "{ days = 0 }",
        "{ days = -100 }",
        "{ synodic_periods = 0 }",
        "{ synodic_periods = -1.5 }",
        "{ orbital_periods = 0 }",
    ] {
        assert_rejected(&replace("{ synodic_periods = 2 }", bad), &["t_max", "0 < "]);
    }
}

#[test]
fn t_max_with_two_specifications() {
    assert_rejected(
        &replace(
            "{ synodic_periods = 2 }",
            "{ synodic_periods = 2, days = 700 }",
        ),
        &[
            "t_max",
            "exactly one of days, synodic_periods, orbital_periods",
        ],
    );
}

#[test]
fn vinf_lower_above_upper() {
    let t = replace(
        "[vinf.Mars]\nupper_km_s = 0.0",
        "[vinf.Mars]\nlower_km_s = 2.0\nupper_km_s = 1.0",
    );
    assert_rejected(&t, &["vinf.Mars", "lower_km_s", "upper_km_s", "≤"]);
}

#[test]
fn vinf_negative_lower() {
    let t = replace(
        "[vinf.Mars]\nupper_km_s = 0.0",
        "[vinf.Mars]\nlower_km_s = -1.0",
    );
    assert_rejected(&t, &["vinf.Mars", "0 ≤ lower_km_s"]);
}

#[test]
fn vinf_for_a_planet_not_in_the_sequence() {
    let t = format!("{VALID}\n[vinf.Jupiter]\nupper_km_s = 1.0\n");
    assert_rejected(&t, &["vinf.Jupiter", "Earth, Mars"]);
}

#[test]
fn malformed_toml() {
    let t = replace("n_seg = 10", "n_seg = = 10");
    assert_rejected(&t, &["line 3"]);
    let t = replace(r#"system = "simple""#, r#"system = "simple"#);
    assert_rejected(&t, &["line 1"]);
}

#[test]
fn wrong_type() {
    assert_rejected(&replace("cut = 0.5", "cut = \"half\""), &["cut", "line 4"]);
}

#[test]
fn missing_required_field() {
    assert_rejected(&replace("n_seg = 10\n", ""), &["n_seg"]);
}

#[test]
fn unknown_field() {
    let s = assert_rejected(
        &replace("cut = 0.5", "cut = 0.5\nn_segs = 4"),
        &["n_segs", "line 5"],
    );
    // the allowed fields are listed
    for f in ["system", "sequence", "n_seg", "cut", "t_max"] {
        assert!(s.contains(f), "{s}");
    }
    // nested tables reject unknown fields too
    let s = assert_rejected(
        &format!("{VALID}\n[solver]\ntolerance = 1e-8\n"),
        &["tolerance"],
    );
    assert!(s.contains("tol"), "{s}");
}

#[test]
fn unknown_periapsis_rule() {
    let s = assert_rejected(
        &format!("r_p_min = {{ rule = \"altitdue\", altitude_km = 200 }}\n{VALID}"),
        &["altitdue"],
    );
    assert!(s.contains("radius_factor") && s.contains("altitude"), "{s}");
}

#[test]
fn bad_periapsis_values() {
    assert_rejected(
        &format!("r_p_min = {{ rule = \"radius_factor\", factor = 0.5 }}\n{VALID}"),
        &["r_p_min.factor", "≥ 1"],
    );
    assert_rejected(
        &format!("r_p_min = {{ rule = \"altitude\", altitude_km = -10 }}\n{VALID}"),
        &["r_p_min.altitude_km", "≥ 0"],
    );
}

#[test]
fn zero_trials() {
    assert_rejected(
        &format!("{VALID}\n[guess]\ntrials = 0\n"),
        &["guess.trials", "[1, 10000]"],
    );
}

#[test]
fn missing_problem_file() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("nope.toml");
    let o = run(&["solve", p.to_str().unwrap()]);
    assert!(!o.status.success());
    let s = String::from_utf8_lossy(&o.stderr);
    assert!(s.contains("nope.toml"), "{s}");
    assert!(!Path::new("results/nope").exists());
}

#[test]
fn help_of_binary() {
    let o = run(&["--help"]);
    assert!(o.status.success());
    let s = String::from_utf8_lossy(&o.stdout);
    for w in ["solve", "info", "--help", "--version", "cycler", "TOML"] {
        assert!(
            s.contains(w),
            "`sailcycler --help` should mention `{w}`:\n{s}"
        );
    }
}

#[test]
fn help_of_solve() {
    let o = run(&["solve", "--help"]);
    assert!(o.status.success());
    let s = String::from_utf8_lossy(&o.stdout);
    for w in [
        "PROBLEM",
        "--out",
        "--trials",
        "--seed",
        "--print-level",
        "--quiet",
        "solution.json",
        "TOML",
    ] {
        assert!(
            s.contains(w),
            "`sailcycler solve --help` should mention `{w}`:\n{s}"
        );
    }
}

#[test]
fn help_subcommand_and_no_arguments() {
    assert!(run(&["help", "solve"]).status.success());
    // no subcommand: usage error (clap exits 2) and the usage on stderr
    let o = run(&[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("Usage"));
    // a bad option of solve
    let o = run(&["solve", "x.toml", "--bogus"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--bogus"));
}
