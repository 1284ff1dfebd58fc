//! Hessian of the constraint part of the Lagrangian by coloured central differences of the
//! analytic Jacobian (docs/nlp.md#second-order-information-the-newton-solve).
//!
//! IPOPT's exact-Hessian mode asks for `H = σ ∇²f + Σ_r λ_r ∇²g_r`. The chain's constraint
//! gradient is known exactly (the variational propagation of [`Chain::jacobian_values`]), so
//! the constraint part is the Jacobian of `G(x) = J(x)ᵀ λ`, here by central differences:
//!
//! ```text
//! H d ≈ (G(x + h d) − G(x − h d)) / 2,     d = Σ_{j ∈ colour} h_j e_j
//! ```
//!
//! One pair of Jacobian evaluations gives every column of a *colour*: a set of columns no two
//! of which have a non-zero in the same row of `H`, so each entry of the difference belongs to
//! exactly one column. The structure of `H` is the union over the non-linear constraint rows of
//! the pairs of columns in that row. β (every sail's), t0 and the leg durations touch every
//! later leg (a sail's β every leg of its class), and any
//! column sharing a row with them would conflict with everything; they are *dense* columns,
//! each its own colour, and the entries of their rows are read from their own columns
//! (symmetry of `H`). The remaining columns are coloured greedily, ignoring conflicts through
//! dense rows. For a 14-leg chain (534 variables) this is ~60 colours, i.e. ~120 Jacobian
//! evaluations per Hessian.
//!
//! It is the second-order information of the default (Newton) minimum-β solve. Its accuracy is
//! that of the differences (step `h_j = 1e-5 s_j` with the variable scales `s_j`): relative
//! error ~1e-8 with the Jacobians at integrator tolerance 1e-13 (`tests/hessian.rs`, against
//! hyper-dual numbers through the generic constraints); the solve differences Jacobians
//! propagated at `solver.hessian_tol` (1e-8), enough for Newton steps.

use std::collections::BTreeSet;

use crate::chain::Chain;
use crate::error::Result;
use crate::leg::LegJacobian;
use crate::propagate::Tolerances;

/// Relative central-difference step (times the variable scale).
const STEP: f64 = 1e-5;

/// Where an entry of `H` is read: the colour whose difference holds it, the component of
/// that difference, and the column whose step divides it.
#[derive(Debug, Clone, Copy)]
struct Source {
    colour: usize,
    component: usize,
    column: usize,
}

/// Coloured central-difference Hessian of `λᵀ g(x)` for one chain. It owns its workspace
/// (the chain at the Hessian's integrator tolerance, the perturbed point, two Jacobians, one
/// difference of `Jᵀλ` per colour), so repeated evaluations allocate nothing.
#[derive(Debug, Clone)]
pub struct ColouredHessian {
    n: usize,
    entries: Vec<(usize, usize)>,
    sources: Vec<Source>,
    colours: Vec<Vec<usize>>,
    jac_structure: Vec<(usize, usize)>,
    steps: Vec<f64>,
    chain: Chain,
    point: Vec<f64>,
    plus: Vec<f64>,
    minus: Vec<f64>,
    /// `(G(x + h d_c) − G(x − h d_c)) / 2` of colour c, at `c * n ..`.
    grads: Vec<f64>,
}

impl ColouredHessian {
    /// The sparsity pattern and colouring for `chain` (variable scales `scales` set the
    /// steps); the differenced Jacobians are propagated with integrator tolerance `tol`.
    pub fn new(chain: &Chain, scales: &[f64], tol: f64) -> Self {
        let n = chain.layout().len();
        let jac_structure = chain.jacobian_structure();
        let adj = chain.hessian_adjacency();
        let l = chain.layout();
        let mut dense = vec![false; n];
        for s in l.sail_slots() {
            dense[s] = true;
        }
        dense[l.t0()] = true;
        for k in 0..chain.n_legs() {
            dense[l.duration(k)] = true;
        }
        let mut colour_of = vec![usize::MAX; n];
        let mut colours: Vec<Vec<usize>> = Vec::new();
        for j in (0..n).filter(|&j| dense[j]) {
            colour_of[j] = colours.len();
            colours.push(vec![j]);
        }
        let first_sparse = colours.len();
        for j in (0..n).filter(|&j| !dense[j]) {
            let mut forbidden = BTreeSet::new();
            for &r in adj[j].iter().filter(|&&r| !dense[r]) {
                for &k in adj[r]
                    .iter()
                    .filter(|&&k| !dense[k] && colour_of[k] != usize::MAX)
                {
                    forbidden.insert(colour_of[k]);
                }
            }
            let c = (first_sparse..)
                .find(|c| !forbidden.contains(c))
                .expect("an unused colour exists");
            if c == colours.len() {
                colours.push(Vec::new());
            }
            colours[c].push(j);
            colour_of[j] = c;
        }
        let mut entries = Vec::new();
        let mut sources = Vec::new();
        for (i, a) in adj.iter().enumerate() {
            for &j in a.range(..=i) {
                entries.push((i, j));
                sources.push(if dense[j] || !dense[i] {
                    Source {
                        colour: colour_of[j],
                        component: i,
                        column: j,
                    }
                } else {
                    Source {
                        colour: colour_of[i],
                        component: j,
                        column: i,
                    }
                });
            }
        }
        let steps = scales.iter().map(|s| STEP * s).collect();
        let mut chain = chain.clone();
        chain.tol = Tolerances::new(tol);
        let nnz = jac_structure.len();
        let grads = vec![0.0; colours.len() * n];
        Self {
            n,
            entries,
            sources,
            colours,
            jac_structure,
            steps,
            chain,
            point: vec![0.0; n],
            plus: vec![0.0; nnz],
            minus: vec![0.0; nnz],
            grads,
        }
    }

    /// Lower-triangle structure `(row, col)`, `row ≥ col`; every diagonal entry is present.
    pub fn structure(&self) -> &[(usize, usize)] {
        &self.entries
    }

    /// Number of colours (pairs of Jacobian evaluations per Hessian).
    pub fn colours(&self) -> usize {
        self.colours.len()
    }

    /// Write the entries of `Σ_r λ_r ∇²g_r(x)` into `out`, in the order of
    /// [`Self::structure`]: for every colour c the difference of `G = Jᵀλ` at `x ± h d_c`
    /// (two analytic Jacobian evaluations), then each entry read from its colour's difference.
    pub fn values_into(
        &mut self,
        x: &[f64],
        lambda: &[f64],
        work: &mut Vec<LegJacobian>,
        out: &mut [f64],
    ) -> Result<()> {
        let n = self.n;
        self.point.copy_from_slice(x);
        for (c, colour) in self.colours.iter().enumerate() {
            for &j in colour {
                self.point[j] = x[j] + self.steps[j];
            }
            self.chain
                .jacobian_values(&self.point, &mut self.plus, work)?;
            for &j in colour {
                self.point[j] = x[j] - self.steps[j];
            }
            self.chain
                .jacobian_values(&self.point, &mut self.minus, work)?;
            for &j in colour {
                self.point[j] = x[j];
            }
            let g = &mut self.grads[c * n..(c + 1) * n];
            g.fill(0.0);
            for ((&(r, col), p), q) in self.jac_structure.iter().zip(&self.plus).zip(&self.minus) {
                // the same operations, in the same order, as differencing first
                let d = 0.5 * (p - q);
                g[col] += lambda[r] * d;
            }
        }
        for (o, s) in out.iter_mut().zip(&self.sources) {
            *o = self.grads[s.colour * n + s.component] / self.steps[s.column];
        }
        Ok(())
    }

    /// [`Self::values_into`] into a new vector.
    pub fn values(
        &mut self,
        x: &[f64],
        lambda: &[f64],
        work: &mut Vec<LegJacobian>,
    ) -> Result<Vec<f64>> {
        let mut out = vec![0.0; self.entries.len()];
        self.values_into(x, lambda, work, &mut out)?;
        Ok(out)
    }
}
