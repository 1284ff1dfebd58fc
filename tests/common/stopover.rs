//! The stop-over example problem (simple Earth–Mars–Earth, v∞ = 0), the base that the
//! bad-input tests change one thing of.

/// The problem file.
pub const STOPOVER: &str = r#"system = "simple"
sequence = ["Earth", "Mars", "Earth"]
n_seg = 10
cut = 0.5
t_max = { synodic_periods = 2 }

[vinf.Earth]
upper_km_s = 0.0

[vinf.Mars]
upper_km_s = 0.0
"#;
