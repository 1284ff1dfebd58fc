//! A one-cell self-cycler study (Earth, 3 legs, v∞ ≥ 1 km/s, 3 segments, 2 trials) for the
//! tests of how trials run.

/// The study file.
pub const ONE_CELL: &str = r#"
[study]
kind = "self_cycler"
name = "test"
planet = "Earth"
n_legs = [3]
vinf_lower_km_s = [1.0]
trials = 2
[problem]
system = "simple"
n_seg = 3
"#;
