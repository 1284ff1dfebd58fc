//! Randomly mutated problem and study files (values, types, names, deleted lines) give a
//! clean error or a valid configuration — never a panic — through parsing, validation and
//! the resolution into a chain (proptest, fixed seed, no failure-persistence files).

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, RngSeed};
use sailcycler::config::ProblemConfig;
use sailcycler::study::StudyConfig;

const PROBLEM: &str = r#"system = "solar"
sequence = ["Earth", "Mars", "Earth"]
n_seg = 10
cut = 0.5
t_max = { synodic_periods = 2 }
t0_window_days = [0.0, 780.0]
r_p_min = { rule = "altitude", altitude_km = 200.0 }
min_leg_fraction = 0.01
beta_max = 1.0
[vinf.Earth]
lower_km_s = 0.0
upper_km_s = 3.0
[vinf.Mars]
upper_km_s = 5.0
[guess]
seed = 1
trials = 4
beta = 0.05
cone = 0.6
warm_start = "default"
[solver]
tol = 1e-6
max_iter = 1500
proximal_weight = 1e-2
proximal_weight_min = 1e-4
proximal_rounds = 40
[integrator]
tol = 1e-12
feasibility_tol = 1e-8
"#;

const STUDY: &str = r#"[study]
kind = "continuation"
name = "mutated"
planets = ["Earth", "Mars"]
n_pairs = 2
vinf_upper_a_km_s = [0.0, 4.0]
vinf_upper_b_km_s = [0.0, 6.0]
trials = 2
fresh_trials = 0
sweeps = 1
seeds = ["continuation", "mit"]
[problem]
system = "simple"
n_seg = 4
cut = 0.5
"#;

/// Replacement values of every type, including the awkward ones.
const VALUES: &[&str] = &[
    "0",
    "-1",
    "1",
    "1e308",
    "-1e308",
    "nan",
    "inf",
    "-inf",
    "1e-320",
    "3.5",
    "18446744073709551615",
    "-9223372036854775808",
    "\"\"",
    "\"Earth\"",
    "\"earth\"",
    "\"Venus\"",
    "true",
    "[]",
    "[1.0]",
    "[\"Mars\", \"Mars\"]",
    "{}",
    "{ days = 1 }",
    "[0.0, 0.0]",
    "\"x\"",
];

/// Key renames (unknown, case-changed, another field's name).
const KEYS: &[&str] = &[
    "n_seg", "cut", "beta", "trials", "Earth", "system", "sweeps", "unknown",
];

#[derive(Debug, Clone)]
enum Mutation {
    Value(usize, usize),
    Key(usize, usize),
    Delete(usize),
    Duplicate(usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (0..64usize, 0..VALUES.len()).prop_map(|(l, v)| Mutation::Value(l, v)),
        (0..64usize, 0..KEYS.len()).prop_map(|(l, k)| Mutation::Key(l, k)),
        (0..64usize).prop_map(Mutation::Delete),
        (0..64usize).prop_map(Mutation::Duplicate),
    ]
}

fn apply(text: &str, mutations: &[Mutation]) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    for m in mutations {
        let n = lines.len().max(1);
        match *m {
            Mutation::Value(l, v) => {
                let line = &mut lines[l % n];
                if let Some((k, _)) = line.split_once('=') {
                    *line = format!("{}= {}", k, VALUES[v]);
                }
            }
            Mutation::Key(l, k) => {
                let line = &mut lines[l % n];
                if let Some((_, v)) = line.split_once('=') {
                    *line = format!("{} ={}", KEYS[k], v);
                }
            }
            Mutation::Delete(l) => {
                if !lines.is_empty() {
                    lines.remove(l % n);
                }
            }
            Mutation::Duplicate(l) => {
                let line = lines[l % n].clone();
                lines.insert(l % n, line);
            }
        }
    }
    lines.join("\n") + "\n"
}

fn config() -> Config {
    Config {
        cases: 512,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(20261216),
        failure_persistence: None,
        ..Config::default()
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn mutated_problem_files_never_panic(ms in prop::collection::vec(mutation(), 1..4)) {
        let text = apply(PROBLEM, &ms);
        let outcome = std::panic::catch_unwind(|| {
            ProblemConfig::from_toml(&text).and_then(|cfg| cfg.to_chain().map(|_| ()))
        });
        prop_assert!(outcome.is_ok(), "panic on:\n{text}");
        if let Ok(Err(e)) = outcome {
            // a clean error names what is wrong
            prop_assert!(!e.to_string().is_empty());
        }
    }

    #[test]
    fn mutated_study_files_never_panic(ms in prop::collection::vec(mutation(), 1..4)) {
        let text = apply(STUDY, &ms);
        let outcome = std::panic::catch_unwind(|| {
            StudyConfig::from_toml(&text).and_then(|cfg| {
                for c in cfg.cells()? {
                    c.problem.to_chain()?;
                }
                Ok(())
            })
        });
        prop_assert!(outcome.is_ok(), "panic on:\n{text}");
    }
}
