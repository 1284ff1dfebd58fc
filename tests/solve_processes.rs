//! `sailcycler solve` runs its trials in child processes: a trial's outcome must not depend on
//! the other trials solved with it. (In one process the trials' Ipopt solves are serialised
//! but interleaved, and Ipopt 3.11 / MUMPS are not re-entrant: on
//! `examples/earth_mars_stopover.toml` trials 2 and 3 ended at β = 0.199899 and 0.082753 in a
//! 7-trial in-process run and at 0.000000 and 0.965220 in an 8-trial one, and at the latter in
//! child processes either way.)

use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_sailcycler");

/// The per-trial lines of `solve … --trials n` on stderr, without their wall times.
fn trial_lines(problem: &str, n: usize, extra: &[&str]) -> (String, Vec<String>) {
    let dir = tempfile::tempdir().unwrap();
    let o = Command::new(BIN)
        .args(["solve", problem, "--trials", &n.to_string(), "--out"])
        .arg(dir.path().join("out"))
        .args(extra)
        .output()
        .expect("run sailcycler");
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{stderr}");
    let lines = stderr
        .lines()
        .filter(|l| l.trim_start().starts_with("trial "))
        .map(|l| {
            // drop the wall time ("  6.4 s")
            let words: Vec<&str> = l.split_whitespace().collect();
            let s = words.iter().position(|w| *w == "s").expect("a wall time");
            [&words[..s - 1], &words[s + 1..]].concat().join(" ")
        })
        .collect();
    (stderr, lines)
}

#[test]
fn a_trial_does_not_depend_on_the_trials_beside_it() {
    let problem = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/earth_self_cycler.toml"
    );
    let (header, three) = trial_lines(problem, 3, &[]);
    assert!(header.contains("in child processes"), "{header}");
    let (_, two) = trial_lines(problem, 2, &[]);
    assert_eq!(three.len(), 3, "{three:?}");
    assert_eq!(
        two[..],
        three[..2],
        "trials 0 and 1 alone vs beside trial 2"
    );
    let (header, _) = trial_lines(problem, 1, &["--in-process"]);
    assert!(header.contains("in this process"), "{header}");
}
