//! Criterion benchmarks of the hot path, on the benchmark leg of `GridLeg::benchmark`
//! (μ = 1, β = 0.05, 10 segments, cone 0.6, clock 1.2, uniform grid over [0, 5] TU, cut 0.5):
//! the sail RHS, the RHS with its analytic Jacobians, one 0.5-TU segment with STM, and the
//! leg's mismatch alone and with every Jacobian block, at integrator tolerances 1e-6 … 1e-13
//! (every decade). Results and the side-by-side with pykep: `benches/README.md`.
//!
//! ```text
//! cargo bench --bench leg
//! ```

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use sailcycler::check::GridLeg;
use sailcycler::dynamics::{rhs, rhs_jacobians, SailControl};
use sailcycler::leg::{mismatch, LegJacobian};
use sailcycler::propagate::{propagate_segment_stm, Tolerances};
use std::hint::black_box;
use std::time::Duration;

#[path = "common/leg_tolerances.rs"]
mod leg_tolerances;
use leg_tolerances::LEG_TOLERANCES as TOLERANCES;

fn benches(c: &mut Criterion) {
    let leg = GridLeg::benchmark();
    let u = SailControl {
        cone: leg.controls[0][0],
        clock: leg.controls[0][1],
        beta: leg.beta,
    };
    let times = leg.times();
    let inp = leg.input(&times);

    let mut g = c.benchmark_group("dynamics");
    g.bench_function("rhs", |b| {
        b.iter(|| rhs(black_box(&leg.x0), black_box(&u)).unwrap())
    });
    g.bench_function("rhs_jacobians", |b| {
        b.iter(|| rhs_jacobians(black_box(&leg.x0), black_box(&u)).unwrap())
    });
    g.finish();

    let mut g = c.benchmark_group("segment");
    let tol = Tolerances::new(1e-10);
    g.bench_function("stm_0.5TU_1e-10", |b| {
        b.iter(|| {
            propagate_segment_stm(black_box(&leg.x0), &u, times[0], times[1], &tol, None).unwrap()
        })
    });
    g.finish();

    let mut g = c.benchmark_group("leg");
    for (tol, name) in TOLERANCES {
        let tol = Tolerances::new(tol);
        g.bench_with_input(BenchmarkId::new("mismatch", name), &tol, |b, tol| {
            b.iter(|| mismatch(&leg.shape, black_box(&inp), tol).unwrap())
        });
        let mut jac = LegJacobian::default();
        g.bench_with_input(
            BenchmarkId::new("mismatch_and_jacobians", name),
            &tol,
            |b, tol| b.iter(|| jac.evaluate(&leg.shape, black_box(&inp), tol).unwrap()),
        );
    }
    g.finish();
}

criterion_group! {
    name = leg;
    config = Criterion::default().warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(3));
    targets = benches
}
criterion_main!(leg);
