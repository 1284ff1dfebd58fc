//! Timing of the Kepler propagation with state transition matrix and of a 1-rev Lambert solve.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{Vector3, Vector6};
use sailcycler::kepler::{propagate, propagate_with_stm};
use sailcycler::lambert::solve;

fn kepler(c: &mut Criterion) {
    // Earth-like ellipse (e ≈ 0.2), 1.3 revolutions.
    let x0 = Vector6::new(1.0, 0.1, 0.05, -0.1, 1.1, 0.05);
    let dt = 8.0;
    c.bench_function("kepler/propagate", |b| {
        b.iter(|| propagate(black_box(&x0), black_box(dt), 1.0).unwrap())
    });
    c.bench_function("kepler/propagate_with_stm", |b| {
        b.iter(|| propagate_with_stm(black_box(&x0), black_box(dt), 1.0).unwrap())
    });
    // Earth (1 AU) to Mars-like (1.52 AU) geometry, 120°, ~2.4 years: 0-rev + 1-rev pair.
    let r1 = Vector3::new(1.0, 0.0, 0.0);
    let r2 = 1.52
        * Vector3::new(
            (2.0 * std::f64::consts::FRAC_PI_3).cos(),
            (2.0 * std::f64::consts::FRAC_PI_3).sin(),
            0.02,
        );
    let tof = 15.0;
    assert_eq!(solve(&r1, &r2, tof, 1.0, true, 1).unwrap().len(), 3);
    c.bench_function("lambert/solve_max_revs_0", |b| {
        b.iter(|| solve(black_box(&r1), black_box(&r2), black_box(tof), 1.0, true, 0).unwrap())
    });
    c.bench_function("lambert/solve_max_revs_1", |b| {
        b.iter(|| solve(black_box(&r1), black_box(&r2), black_box(tof), 1.0, true, 1).unwrap())
    });
}

criterion_group!(benches, kepler);
criterion_main!(benches);
