//! The cycler NLP as an IPOPT problem (spec §6):
//!
//! ```text
//! minimise β + ρ R(x)   s.t.  mc^(k) = 0, flyby equality = 0, flyby inequality ≤ 0, |d̂|² − 1 = 0,
//!                    Σ T_k ≤ T_max, variable bounds (β ≥ 0, 0 ≤ a ≤ π/2, v∞ bounds, t0 window)
//! ```
//! with the regulariser (ρ ≥ 0, default 1e-6; 0 gives the pure minimum-β problem)
//! ```text
//! R(x) = Σ_k [ Σ_i w_{k,i}² + Σ_i ((a_{k,i+1} − a_{k,i})² + (c_{k,i+1} − c_{k,i})²) ]
//! ```
//! The minimum-β problem is extremely flat: many steering profiles and time grids give
//! practically the same β, and IPOPT's quasi-Newton iteration drifts along that manifold
//! without terminating. `R` picks the smoothest steering on the most uniform grid among
//! them; its contribution to the objective is reported with every solution.
//!
//! Constraint values and the Jacobian come from one and the same propagation (the
//! variational one of [`Chain::jacobian_values`]), so the Jacobian is the exact derivative of
//! the discretised constraints IPOPT sees; values and Jacobian are cached per `x` (IPOPT
//! asks for the Jacobian at the point whose constraints it has just evaluated). The Hessian
//! is IPOPT's limited-memory quasi-Newton approximation.

use super::ipopt::NlpProblem;
use crate::chain::Chain;
use crate::leg::LegJacobian;

/// IPOPT adapter of a [`Chain`] with a starting point.
pub struct ChainNlp<'a> {
    chain: &'a Chain,
    rho: f64,
    start: Vec<f64>,
    work: Vec<LegJacobian>,
    structure_len: usize,
    cache: Option<Evaluation>,
    /// Number of constraint evaluations that failed (e.g. singular frame, integrator failure).
    pub failed_evaluations: usize,
}

/// Constraints and Jacobian values at one point.
struct Evaluation {
    x: Vec<f64>,
    g: Vec<f64>,
    jac: Vec<f64>,
}

impl<'a> ChainNlp<'a> {
    /// A problem starting at `start`.
    pub fn new(chain: &'a Chain, start: Vec<f64>, rho: f64) -> Self {
        let structure_len = chain.jacobian_structure().len();
        Self { chain, rho, start, work: Vec::new(), structure_len, cache: None, failed_evaluations: 0 }
    }

    /// Evaluate (or reuse) constraints and Jacobian at `x`.
    fn evaluate(&mut self, x: &[f64]) -> Option<&Evaluation> {
        if self.cache.as_ref().is_none_or(|e| e.x != x) {
            let mut jac = vec![0.0; self.structure_len];
            match self.chain.jacobian_values(x, &mut jac, &mut self.work) {
                Ok(g) => self.cache = Some(Evaluation { x: x.to_vec(), g, jac }),
                Err(_) => {
                    self.failed_evaluations += 1;
                    self.cache = None;
                    return None;
                }
            }
        }
        self.cache.as_ref()
    }
}

impl NlpProblem for ChainNlp<'_> {
    fn num_variables(&self) -> usize {
        self.chain.layout().len()
    }
    fn num_constraints(&self) -> usize {
        self.chain.rows().len()
    }
    fn bounds(&self, x_l: &mut [f64], x_u: &mut [f64]) {
        let (lo, hi) = self.chain.variable_bounds();
        x_l.copy_from_slice(&lo);
        x_u.copy_from_slice(&hi);
    }
    fn constraint_bounds(&self, g_l: &mut [f64], g_u: &mut [f64]) {
        let (lo, hi) = self.chain.constraint_bounds();
        g_l.copy_from_slice(&lo);
        g_u.copy_from_slice(&hi);
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.start);
    }
    fn objective(&mut self, x: &[f64]) -> Option<f64> {
        Some(x[self.chain.layout().beta()] + self.rho * regulariser(self.chain, x, None))
    }
    fn objective_grad(&mut self, x: &[f64], grad: &mut [f64]) -> bool {
        grad.fill(0.0);
        regulariser(self.chain, x, Some(grad));
        grad.iter_mut().for_each(|g| *g *= self.rho);
        grad[self.chain.layout().beta()] += 1.0;
        true
    }
    fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> bool {
        match self.evaluate(x) {
            Some(e) => {
                g.copy_from_slice(&e.g);
                true
            }
            None => false,
        }
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.chain.jacobian_structure()
    }
    fn jacobian_values(&mut self, x: &[f64], vals: &mut [f64]) -> bool {
        match self.evaluate(x) {
            Some(e) => {
                vals.copy_from_slice(&e.jac);
                true
            }
            None => false,
        }
    }
}

/// The regulariser `R(x)` of the module doc; adds `∇R` into `grad` when given.
pub fn regulariser(chain: &Chain, x: &[f64], mut grad: Option<&mut [f64]>) -> f64 {
    let l = chain.layout();
    let n = chain.shape.n_seg;
    let mut r = 0.0;
    for k in 0..chain.n_legs() {
        for i in 0..n - 1 {
            let w = x[l.logit(k, i)];
            r += w * w;
            if let Some(g) = grad.as_deref_mut() {
                g[l.logit(k, i)] += 2.0 * w;
            }
            for slot in [|l: &crate::chain::layout::Layout, k, i| l.cone(k, i), |l: &crate::chain::layout::Layout, k, i| l.clock(k, i)] {
                let (a, b) = (slot(&l, k, i), slot(&l, k, i + 1));
                let d = x[b] - x[a];
                r += d * d;
                if let Some(g) = grad.as_deref_mut() {
                    g[b] += 2.0 * d;
                    g[a] -= 2.0 * d;
                }
            }
        }
    }
    r
}
