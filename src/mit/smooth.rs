//! Cross-check of the SCP: the same MIT problem as a smooth NLP solved by IPOPT
//! (`crate::nlp::ipopt`), with the smoothed norm
//! ```text
//! min  Σ_i sqrt(|Δv_i|² + ε²)        s.t.  eq(x) = 0,  ineq(x) ≤ 0,  Σ T_k ≤ T_max,
//!                                          |v∞|² ≤ v_up²,  T_k ≥ T_min,  t0 ∈ window
//! ```
//! The smoothed optimum bounds the ℓ1 optimum: `J_s − nε ≤ J* ≤ J_s`, so with
//! `nε ≪ 1% J*` both answers must agree within 1%. The Jacobian is the STM Jacobian of
//! [`MitProblem::linearise`] on its structural pattern; the Hessian is limited-memory.
//! IPOPT runs without NLP scaling and with a monotone barrier from μ = 1e-9, so that a
//! start at the SCP answer is not pushed away from it.

use super::{vec3, MitProblem};
use crate::error::Result;
use crate::nlp::ipopt::{self, IpoptOptions, NlpProblem};

/// The smooth NLP.
pub struct SmoothMit<'a> {
    problem: &'a MitProblem,
    x0: Vec<f64>,
    eps: f64,
    structure: Vec<(usize, usize)>,
    n_eq: usize,
    n_ineq: usize,
}

/// Result of the smooth solve.
#[derive(Debug, Clone, serde::Serialize)]
pub struct SmoothResult {
    /// IPOPT status.
    pub status: String,
    /// Iterations.
    pub iterations: usize,
    /// Σ|Δv| at the IPOPT solution \[VU\].
    pub objective: f64,
    /// Max constraint violation at the IPOPT solution.
    pub violation: f64,
    /// ε \[VU\].
    pub eps: f64,
    /// The solution vector.
    #[serde(skip)]
    pub x: Vec<f64>,
}

impl<'a> SmoothMit<'a> {
    /// The smooth NLP starting at `x0`, smoothing `eps` \[VU\].
    pub fn new(problem: &'a MitProblem, x0: &[f64], eps: f64) -> Result<Self> {
        let c = problem.constraints(x0)?;
        let (n_eq, n_ineq) = (c.eq.len(), c.ineq.len());
        let mut structure = Vec::new();
        for k in 0..problem.n_legs() {
            let mut cols = vec![problem.t0()];
            cols.extend((0..=k).map(|q| problem.duration(q)));
            cols.extend((0..3).map(|d| problem.v_out(k) + d));
            cols.extend((0..3).map(|d| problem.v_in(k + 1) + d));
            cols.extend(
                (0..problem.n_seg).flat_map(|i| (0..3).map(move |d| problem.impulse(k, i) + d)),
            );
            for r in 0..6 {
                structure.extend(cols.iter().map(|&c| (6 * k + r, c)));
            }
        }
        let nodes = problem.chain.flyby_nodes();
        for (m, &j) in nodes.iter().enumerate() {
            for d in 0..3 {
                for row in [6 * problem.n_legs() + m, n_eq + m] {
                    structure.push((row, problem.v_in(j) + d));
                    structure.push((row, problem.v_out(j) + d));
                }
            }
        }
        for (m, b) in problem.speed_lower_bounds().iter().enumerate() {
            structure.extend((0..3).map(|d| (n_eq + nodes.len() + m, b.col + d)));
        }
        let row_t = n_eq + n_ineq;
        structure.extend((0..problem.n_legs()).map(|k| (row_t, problem.duration(k))));
        for (m, (col, _)) in problem.speed_upper_bounds().iter().enumerate() {
            structure.extend((0..3).map(|d| (row_t + 1 + m, col + d)));
        }
        Ok(Self {
            problem,
            x0: x0.to_vec(),
            eps,
            structure,
            n_eq,
            n_ineq,
        })
    }
}

impl NlpProblem for SmoothMit<'_> {
    fn num_variables(&self) -> usize {
        self.problem.n_var()
    }
    fn num_constraints(&self) -> usize {
        self.n_eq + self.n_ineq + 1 + self.problem.speed_upper_bounds().len()
    }
    fn bounds(&self, x_l: &mut [f64], x_u: &mut [f64]) {
        let ch = &self.problem.chain;
        x_l[self.problem.t0()] = ch.t0_window.0;
        x_u[self.problem.t0()] = ch.t0_window.1;
        for k in 0..self.problem.n_legs() {
            x_l[self.problem.duration(k)] = ch.min_leg_duration;
        }
    }
    fn constraint_bounds(&self, g_l: &mut [f64], g_u: &mut [f64]) {
        g_l[..self.n_eq].fill(0.0);
        g_u[..self.n_eq + self.n_ineq].fill(0.0);
        let row_t = self.n_eq + self.n_ineq;
        g_u[row_t] = self.problem.chain.t_max;
        for (m, (_, up)) in self.problem.speed_upper_bounds().iter().enumerate() {
            g_u[row_t + 1 + m] = up * up;
        }
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.x0);
    }
    fn objective(&mut self, x: &[f64]) -> Option<f64> {
        Some(
            self.problem
                .impulse_vectors(x)
                .iter()
                .map(|v| (v.norm_squared() + self.eps * self.eps).sqrt())
                .sum(),
        )
    }
    fn objective_grad(&mut self, x: &[f64], grad: &mut [f64]) -> bool {
        grad.fill(0.0);
        for k in 0..self.problem.n_legs() {
            for i in 0..self.problem.n_seg {
                let c = self.problem.impulse(k, i);
                let v = vec3(x, c);
                let n = (v.norm_squared() + self.eps * self.eps).sqrt();
                for d in 0..3 {
                    grad[c + d] = v[d] / n;
                }
            }
        }
        true
    }
    fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> bool {
        let Ok(c) = self.problem.constraints(x) else {
            return false;
        };
        let mut r = 0;
        for v in c.eq.iter().chain(c.ineq.iter()) {
            g[r] = *v;
            r += 1;
        }
        g[r] = (0..self.problem.n_legs())
            .map(|k| x[self.problem.duration(k)])
            .sum();
        for (m, (col, _)) in self.problem.speed_upper_bounds().iter().enumerate() {
            g[r + 1 + m] = vec3(x, *col).norm_squared();
        }
        true
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.structure.clone()
    }
    fn jacobian_values(&mut self, x: &[f64], vals: &mut [f64]) -> bool {
        let Ok(lin) = self.problem.linearise(x) else {
            return false;
        };
        let row_t = self.n_eq + self.n_ineq;
        for (v, &(r, c)) in vals.iter_mut().zip(self.structure.iter()) {
            *v = if r < self.n_eq {
                lin.jac_eq[(r, c)]
            } else if r < row_t {
                lin.jac_ineq[(r - self.n_eq, c)]
            } else if r == row_t {
                1.0
            } else {
                2.0 * x[c]
            };
        }
        true
    }
}

/// Solve the smooth NLP from `x0` with IPOPT, by continuation in ε: `ε_j = 100ε, 10ε, ε`,
/// each solve warm-started from the previous one (`max_iter` per solve).
pub fn solve(problem: &MitProblem, x0: &[f64], eps: f64, max_iter: u32) -> Result<SmoothResult> {
    let options = IpoptOptions {
        tol: 1e-9,
        acceptable_tol: 1e-7,
        max_iter,
        mu_strategy: "monotone".into(),
        nlp_scaling_method: "none".into(),
        ..IpoptOptions::default()
    }
    .with("constr_viol_tol", 1e-10)
    .with("acceptable_constr_viol_tol", 1e-9)
    .with("limited_memory_max_history", 50)
    .with("bound_push", 1e-10)
    .with("bound_frac", 1e-10)
    .with("mu_init", 1e-9);
    let mut x = x0.to_vec();
    let mut status = String::new();
    let mut iterations = 0;
    for factor in [100.0, 10.0, 1.0] {
        let mut nlp = SmoothMit::new(problem, &x, factor * eps)?;
        let sol = ipopt::solve(&mut nlp, &options)?;
        status = sol.status.name().to_string();
        iterations += sol.iterations;
        x = sol.x;
    }
    let violation = problem.max_violation(&x)?;
    Ok(SmoothResult {
        status,
        iterations,
        objective: problem.objective(&x),
        violation,
        eps,
        x,
    })
}
