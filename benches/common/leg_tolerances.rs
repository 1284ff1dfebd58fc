//! The integrator tolerances of the leg benchmarks, shared by `benches/leg.rs` (which times
//! them) and `benches/leg_accuracy.rs` (which reads those times and, for each pykep
//! tolerance, picks the loosest of ours that is at least as accurate).

/// Every decade from 1e-6 to 1e-13, loosest first, with criterion's name of each.
pub const LEG_TOLERANCES: [(f64, &str); 8] = [
    (1e-6, "1e-6"),
    (1e-7, "1e-7"),
    (1e-8, "1e-8"),
    (1e-9, "1e-9"),
    (1e-10, "1e-10"),
    (1e-11, "1e-11"),
    (1e-12, "1e-12"),
    (1e-13, "1e-13"),
];
