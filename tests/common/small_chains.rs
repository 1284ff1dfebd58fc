//! Small chains of the derivative checks (Jacobian and Hessian), each with the seed of its
//! random point: a flyby chain, a self-cycler, and a stop-over.

/// Simple Earth–Mars–Earth with a Mars flyby.
pub const FLYBY: (&str, u64) = (
    r#"system = "simple"
sequence = ["Earth", "Mars", "Earth"]
n_seg = 4
cut = 0.5
t_max = { synodic_periods = 2 }
integrator = { tol = 1e-13 }"#,
    1,
);

/// Solar Earth self-cycler, 3 legs.
pub const SELF_CYCLER: (&str, u64) = (
    r#"system = "solar"
sequence = ["Earth", "Earth", "Earth", "Earth"]
n_seg = 3
cut = 0.34
t_max = { orbital_periods = 1 }
integrator = { tol = 1e-13 }"#,
    2,
);

/// Altaira Eden–Yavin–Eden instantaneous stop-over (no flyby rows).
pub const STOPOVER: (&str, u64) = (
    r#"system = "altaira"
sequence = ["Eden", "Yavin", "Eden"]
n_seg = 3
cut = 0.7
t_max = { synodic_periods = 1 }
integrator = { tol = 1e-13 }
[vinf.Yavin]
upper_km_s = 0.0"#,
    3,
);
