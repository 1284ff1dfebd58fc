//! Softmax time grid of a leg (docs/leg.md).
//!
//! ```text
//! σ_i = exp(w_i) / Σ_j exp(w_j),   Δt_i = T σ_i,   t_0 = t_s,   t_{i+1} = t_i + Δt_i
//! ∂t_i/∂t_s = 1,   ∂t_i/∂T = S_i := Σ_{p<i} σ_p,   ∂t_i/∂w_j = T σ_j ([j < i] − S_i)
//! ```
//! Durations are positive and sum to `T` by construction. Softmax is invariant under
//! `w → w + const`; the NLP fixes this gauge by **pinning the last logit to 0**
//! (`w_{n−1} = 0` is not a decision variable), so its Jacobian has no null direction.

use crate::scalar::Scalar;

/// `σ = softmax(w)`, computed stably (shifted by `max w`).
pub fn softmax<D: Scalar>(w: &[D]) -> Vec<D> {
    let wmax = w.iter().map(|x| x.re()).fold(f64::NEG_INFINITY, f64::max);
    let e: Vec<D> = w.iter().map(|&x| (x - wmax).exp()).collect();
    let sum: D = e.iter().copied().sum();
    e.into_iter().map(|x| x / sum).collect()
}

/// Node times `t_0 … t_n` of a leg starting at `t_s` with duration `T` and logits `w`.
pub fn node_times<D: Scalar>(t_s: D, duration: D, w: &[D]) -> Vec<D> {
    let sigma = softmax(w);
    let mut t = Vec::with_capacity(w.len() + 1);
    let mut acc = t_s;
    t.push(acc);
    for (i, s) in sigma.iter().enumerate() {
        acc = if i + 1 == sigma.len() {
            t_s + duration
        } else {
            acc + duration * *s
        };
        t.push(acc);
    }
    t
}

/// Partial sums `S_i = Σ_{p<i} σ_p` for `i = 0 … n` (`S_0 = 0`, `S_n = 1`).
pub fn partial_sums(sigma: &[f64]) -> Vec<f64> {
    let mut s = Vec::with_capacity(sigma.len() + 1);
    let mut acc = 0.0;
    s.push(0.0);
    for (i, x) in sigma.iter().enumerate() {
        acc = if i + 1 == sigma.len() { 1.0 } else { acc + x };
        s.push(acc);
    }
    s
}

/// `∂t_i/∂w_j = T σ_j ([j < i] − S_i)`, as a row-major `(n+1) × n` table.
pub fn node_time_logit_jacobian(duration: f64, sigma: &[f64]) -> Vec<Vec<f64>> {
    let s = partial_sums(sigma);
    (0..=sigma.len())
        .map(|i| {
            sigma
                .iter()
                .enumerate()
                .map(|(j, sj)| duration * sj * (if j < i { 1.0 } else { 0.0 } - s[i]))
                .collect()
        })
        .collect()
}

/// Chain rule from node-time sensitivities `g_i = ∂y/∂t_i` (any vector type) to
/// `(∂y/∂t_s, ∂y/∂T, ∂y/∂w_j)` in O(n):
/// ```text
/// ∂y/∂t_s = Σ_i g_i,   ∂y/∂T = Σ_i S_i g_i,   ∂y/∂w_j = T σ_j (Σ_{i>j} g_i − ∂y/∂T)
/// ```
pub fn chain_to_grid<V>(duration: f64, sigma: &[f64], g: &[V]) -> (V, V, Vec<V>)
where
    V: Copy
        + std::ops::Add<Output = V>
        + std::ops::Sub<Output = V>
        + std::ops::Mul<f64, Output = V>,
{
    assert_eq!(
        g.len(),
        sigma.len() + 1,
        "one node-time sensitivity per grid node"
    );
    let s = partial_sums(sigma);
    let zero = g[0] * 0.0;
    let d_start = g.iter().fold(zero, |a, &b| a + b);
    let d_duration = g.iter().zip(&s).fold(zero, |a, (&b, &si)| a + b * si);
    let mut d_w = vec![zero; sigma.len()];
    let mut suffix = zero; // Σ_{i>j} g_i
    for j in (0..sigma.len()).rev() {
        suffix = suffix + g[j + 1];
        d_w[j] = (suffix - d_duration) * (duration * sigma[j]);
    }
    (d_start, d_duration, d_w)
}
