//! A circle of `radius` AU sampled at `n` points (the planet orbits of synthetic figures).

use std::f64::consts::TAU;

/// `n` points of the circle of `radius` about the origin.
pub fn circle(radius: f64, n: usize) -> Vec<[f64; 2]> {
    (0..n)
        .map(|k| {
            let a = TAU * k as f64 / n as f64;
            [radius * a.cos(), radius * a.sin()]
        })
        .collect()
}
