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

/// A trial's start goes to its child process and its point comes back as JSON, and study
/// cells are warm-started from points read back from JSON files: every `f64` must survive
/// that bit for bit, or the child solves from a start one ulp away and (IPOPT's iteration
/// path being chaotic) threads and processes, or a resumed and an uninterrupted study, part
/// ways. serde_json's default float parser misreads about 19 % of such values by one ulp
/// (measured: 192 645 of 10⁶ seeded values), hence its `float_roundtrip` feature.
#[test]
fn trial_messages_carry_every_f64_bit_for_bit() {
    use rand::{Rng, SeedableRng};
    use sailcycler::nlp::multistart::TrialRequest;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    // including values the default parser is known to misread
    let mut start = vec![
        2.2342087589891268e-7,
        -9.945952283110959,
        1.0824545758198033e-12,
    ];
    start.extend((0..20_000).map(|_| {
        let sign = if rng.random::<bool>() { 1.0 } else { -1.0 };
        sign * rng.random::<f64>() * 10f64.powi(rng.random_range(-12..3))
    }));
    let req = TrialRequest {
        problem: sailcycler::config::ProblemConfig::from_toml(
            &std::fs::read_to_string(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/examples/earth_self_cycler.toml"
            ))
            .unwrap(),
        )
        .unwrap(),
        start: start.clone(),
        trial: 0,
        first_round: None,
    };
    let back: TrialRequest = serde_json::from_str(&serde_json::to_string(&req).unwrap()).unwrap();
    let differ = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .filter(|(x, y)| x.to_bits() != y.to_bits())
            .count()
    };
    assert_eq!(back.start.len(), start.len());
    assert_eq!(
        differ(&back.start, &start),
        0,
        "starts changed in the round trip"
    );
    let x: Vec<f64> = serde_json::from_str(&serde_json::to_string(&start).unwrap()).unwrap();
    assert_eq!(
        differ(&x, &start),
        0,
        "a point (a trial reply's, a cell's) read back from JSON changed"
    );
}
