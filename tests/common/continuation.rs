//! A small continuation study (simple Earth–Mars–Earth, a 2 × 2 grid of v∞ bounds, one trial,
//! 4 segments) for tests that change one thing in it or only need its cells.

/// The study file.
pub const CONTINUATION: &str = r#"[study]
kind = "continuation"
name = "test"
planets = ["Earth", "Mars"]
n_pairs = 1
vinf_upper_a_km_s = [2.0, 4.0]
vinf_upper_b_km_s = [2.0, 4.0]
trials = 1
[problem]
system = "simple"
n_seg = 4
"#;
