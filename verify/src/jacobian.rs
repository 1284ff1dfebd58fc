//! Reference Jacobians of maps with an output length known only at run time (the node
//! times of a leg with `n` segments). `sailcycler::check::{jacobian_ad, jacobian_fd}` cover
//! the fixed-size outputs (6-vectors, 3-vectors); these are their dynamic-size twins, with
//! the same conventions: column-major `m × n`, AD one direction per column, central
//! differences with step `h·max(1, |p_k|)`.

use num_dual::Dual64;

/// Jacobian of `g: R^n → R^m` by forward-mode AD, column-major.
pub fn jacobian_ad_dyn(p: &[f64], g: impl Fn(&[Dual64]) -> Vec<Dual64>) -> Vec<f64> {
    let mut out = Vec::new();
    for k in 0..p.len() {
        let pd: Vec<Dual64> = p
            .iter()
            .enumerate()
            .map(|(i, &x)| Dual64::new(x, if i == k { 1.0 } else { 0.0 }))
            .collect();
        out.extend(g(&pd).iter().map(|d| d.eps));
    }
    out
}

/// Jacobian of `g` by central differences with step `h·max(1, |p_k|)`, column-major.
pub fn jacobian_fd_dyn(p: &[f64], h: f64, g: impl Fn(&[f64]) -> Vec<f64>) -> Vec<f64> {
    let mut out = Vec::new();
    let mut q = p.to_vec();
    for k in 0..p.len() {
        let hk = h * p[k].abs().max(1.0);
        q[k] = p[k] + hk;
        let yp = g(&q);
        q[k] = p[k] - hk;
        let ym = g(&q);
        q[k] = p[k];
        out.extend(yp.iter().zip(&ym).map(|(a, b)| (a - b) / (2.0 * hk)));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::DualNum;

    #[test]
    fn jacobians_of_a_known_map() {
        // g(x, y) = (x y, x², sin y): J = [[y, x], [2x, 0], [0, cos y]], column-major
        let p = [1.5, -0.7];
        let exact = [p[1], 2.0 * p[0], 0.0, p[0], 0.0, p[1].cos()];
        let ad = jacobian_ad_dyn(&p, |q| vec![q[0] * q[1], q[0] * q[0], q[1].sin()]);
        let fd = jacobian_fd_dyn(&p, 1e-6, |q| vec![q[0] * q[1], q[0] * q[0], q[1].sin()]);
        for k in 0..6 {
            assert!((ad[k] - exact[k]).abs() < 1e-15, "AD entry {k}");
            assert!((fd[k] - exact[k]).abs() < 1e-9, "FD entry {k}");
        }
    }
}
