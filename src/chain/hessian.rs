//! The exact Hessian of the constraint part of the Lagrangian, `Σ_r λ_r ∇²g_r(x)`
//! (docs/nlp.md#the-exact-hessian).
//!
//! **Structure.** The union over the non-linear rows of the pairs of variables in each row
//! ([`Chain::hessian_structure`]); shared with the coloured finite-difference Hessian.
//!
//! **Leg rows.** Leg k's mismatch depends on the chain variables through its inputs
//! `w(z)` ([`LegIndex`]), and those through the reduced variables
//! `z = (β, t_a, T, (a_i, c_i)_i, w_0 … w_{n−2}, v⁺_k, d̂⁺_k, v⁻_{k+1}, d̂⁻_{k+1})`, where
//! `t_a = t0 + Σ_{q<k} T_q` (so t0 and the earlier durations act through `t_a` alone). With
//! `H_w = ∇²_w(λ_kᵀ mc)` and `c = λ_kᵀ ∂mc/∂w` from the second-order leg pass
//! ([`LegHessian`]):
//! ```text
//! ∇²_z(λ_kᵀ mc) = J_wᵀ H_w J_w + Σ_m c_m ∇²_z w_m(z),        J_w = ∂w/∂z
//! ```
//! The second term is small and explicit:
//! * `x0 = (r_A(t_a), v_A(t_a) + v⁺ d̂⁺)`: `∂²/∂t_a² = c_x0·(a_A, ȧ_A)`, `∂²/∂v⁺∂d̂⁺_e = c_{v0,e}`;
//! * `x1 = (r_B(t_a + T), v_B + v⁻ d̂⁻)`: `∂²/∂(t_a, T)² = c_x1·(a_B, ȧ_B)` (all four entries),
//!   `∂²/∂v⁻∂d̂⁻_e = c_{v1,e}`;
//! * node times `Σ_i c_i t_i = t_a Σ c_i + T ψ(w)`, `ψ = Σ_p C_p σ_p`, `C_p = Σ_{i>p} c_i`:
//!   `∂²/∂T∂w_j = σ_j (C_j − ψ)`, `∂²/∂w_j∂w_l = T (δ_jl σ_j (C_j − ψ) − σ_j σ_l (C_j + C_l − 2ψ))`.
//!
//! The planet jerk `ȧ` is the derivative of the ephemeris acceleration, by a dual number.
//!
//! **Node rows.** The flyby rows (8 variables each; the closing flyby 9: the arrival, the
//! departure and `Σ_k T_k`) by second-order dual numbers (`Dual2SVec64`) through the same
//! generic row functions; `|d̂|²` rows `2λ` on their diagonal; the linear rows none.

use std::collections::{BTreeSet, HashMap};

use super::flyby::{self, FlybyVars};
use super::{closing_flyby_vars, Chain};
use crate::error::Result;
use crate::leg::grid;
use crate::leg::hessian::{LegHessian, LegIndex};
use crate::propagate::Tolerances;
use nalgebra::{DMatrix, SVector, Vector3, Vector6};
use num_dual::{Dual2SVec64, Dual64};

/// `(entry, z_a, z_b)`: the structure entry a pair of reduced variables adds into.
type Pair = (usize, usize, usize);

impl Chain {
    /// For every variable, the variables it shares a non-linear constraint row with
    /// (itself included): the sparsity of `Σ_r λ_r ∇²g_r`. Linear rows (total time, the
    /// epigraph rows) have no second derivative.
    pub fn hessian_adjacency(&self) -> Vec<BTreeSet<usize>> {
        let n = self.layout().len();
        let rows = self.rows();
        let linear = |r: usize| r >= rows.total_time();
        let mut row_cols: Vec<Vec<usize>> = vec![Vec::new(); rows.len()];
        for (r, c) in self
            .jacobian_structure()
            .into_iter()
            .filter(|(r, _)| !linear(*r))
        {
            row_cols[r].push(c);
        }
        let mut adj: Vec<BTreeSet<usize>> = (0..n).map(|j| BTreeSet::from([j])).collect();
        for cols in &row_cols {
            for &a in cols {
                adj[a].extend(cols.iter().copied());
            }
        }
        adj
    }

    /// Lower-triangle structure `(row, col)`, `row ≥ col`, of the Hessian of the
    /// Lagrangian, row by row; every diagonal entry is present.
    pub fn hessian_structure(&self) -> Vec<(usize, usize)> {
        self.hessian_adjacency()
            .iter()
            .enumerate()
            .flat_map(|(i, a)| a.range(..=i).map(move |&j| (i, j)))
            .collect()
    }

    /// Leg k's reduced variable of each of its columns ([`Chain::leg_columns`] order):
    /// β 0, t0 and the earlier durations 1 (`t_a`), `T_k` 2, `(a_i, c_i)` 3 + 2i (+1),
    /// logits 3 + 2n + j, then the 8 excess-speed variables.
    fn leg_reduced(&self, k: usize) -> Vec<usize> {
        let n = self.shape.n_seg;
        let mut z = vec![0, 1];
        z.extend((0..k).map(|_| 1));
        z.extend(3..3 + 2 * n);
        z.push(2);
        z.extend((0..n - 1).map(|j| 3 + 2 * n + j));
        z.extend((0..8).map(|d| 3 + 3 * n - 1 + d));
        z
    }
}

/// The exact Hessian of `Σ_r λ_r g_r` for one chain, in the order of
/// [`Chain::hessian_structure`]. It owns its workspace (the chain at the Hessian's
/// integrator tolerance, the leg pass, the reduced-variable matrices), so repeated
/// evaluations allocate only inside the leg pass's first use.
#[derive(Debug, Clone)]
pub struct ChainHessian {
    chain: Chain,
    entries: Vec<(usize, usize)>,
    legs: Vec<Vec<Pair>>,
    flybys: Vec<(usize, Vec<Pair>)>,
    closing: Option<Vec<Pair>>,
    norms: Vec<(usize, [usize; 3])>,
    leg: LegHessian,
    /// `∂w/∂z` by rows of `w`: `(z, value)` pairs.
    jw: Vec<Vec<(usize, f64)>>,
    hz: DMatrix<f64>,
    tmp: DMatrix<f64>,
}

impl ChainHessian {
    /// The structure and scatter tables of `chain`; the legs' second-order pass propagates
    /// with integrator tolerance `tol`.
    pub fn new(chain: &Chain, tol: f64) -> Self {
        let entries = chain.hessian_structure();
        let index: HashMap<(usize, usize), usize> =
            entries.iter().enumerate().map(|(e, &p)| (p, e)).collect();
        let at = |a: usize, b: usize| index[&(a.max(b), a.min(b))];
        let pairs = |cols: &[usize], red: &[usize]| -> Vec<Pair> {
            let mut out = Vec::new();
            for a in 0..cols.len() {
                for b in 0..=a {
                    out.push((at(cols[a], cols[b]), red[a], red[b]));
                }
            }
            out
        };
        let l = chain.layout();
        let n_legs = chain.n_legs();
        let legs = (0..n_legs)
            .map(|k| pairs(&chain.leg_columns(k), &chain.leg_reduced(k)))
            .collect();
        let rows = chain.rows();
        let flyby_cols =
            |i: usize, o: usize| -> Vec<usize> { (i..i + 4).chain(o..o + 4).collect() };
        let flybys = rows
            .flyby_nodes
            .iter()
            .map(|&j| {
                (
                    j,
                    pairs(
                        &flyby_cols(l.v_in(j), l.v_out(j)),
                        &(0..8).collect::<Vec<_>>(),
                    ),
                )
            })
            .collect();
        let closing = rows.closing_flyby.then(|| {
            let mut cols = flyby_cols(l.v_in(n_legs), l.v_out(0));
            let mut red: Vec<usize> = (0..8).collect();
            cols.extend((0..n_legs).map(|k| l.duration(k)));
            red.extend((0..n_legs).map(|_| 8));
            pairs(&cols, &red)
        });
        let norms = (0..n_legs)
            .flat_map(|j| {
                [
                    (rows.norm_out(j), l.v_out(j)),
                    (rows.norm_in(j + 1), l.v_in(j + 1)),
                ]
            })
            .map(|(row, s)| (row, [at(s + 1, s + 1), at(s + 2, s + 2), at(s + 3, s + 3)]))
            .collect();
        let mut chain = chain.clone();
        chain.tol = Tolerances::new(tol);
        let n = chain.shape.n_seg;
        let (p, z) = (LegIndex::new(n).len(), 3 * n + 10);
        Self {
            chain,
            entries,
            legs,
            flybys,
            closing,
            norms,
            leg: LegHessian::default(),
            jw: vec![Vec::new(); p],
            hz: DMatrix::zeros(z, z),
            tmp: DMatrix::zeros(p, z),
        }
    }

    /// Lower-triangle structure `(row, col)`, `row ≥ col`.
    pub fn structure(&self) -> &[(usize, usize)] {
        &self.entries
    }

    /// Write the entries of `Σ_r λ_r ∇²g_r(x)` into `out`, in the order of
    /// [`Self::structure`].
    pub fn values_into(&mut self, x: &[f64], lambda: &[f64], out: &mut [f64]) -> Result<()> {
        out.fill(0.0);
        let rows = self.chain.rows();
        for k in 0..self.chain.n_legs() {
            let r = rows.mismatch(k);
            let lam = Vector6::from_column_slice(&lambda[r..r + 6]);
            if lam.iter().all(|&v| v == 0.0) {
                continue;
            }
            self.leg_rows(x, k, &lam)?;
            for &(e, a, b) in &self.legs[k] {
                out[e] += self.hz[(a, b)];
            }
        }
        let l = self.chain.layout();
        for (j, pairs) in &self.flybys {
            let body = self.chain.bodies[*j];
            let (le, li) = (
                lambda[rows.flyby_equality(*j)],
                lambda[rows.flyby_inequality(*j)],
            );
            let z = flyby_point(x, l.v_in(*j), l.v_out(*j), None);
            let (_, _, h) = num_dual::hessian(
                |z: SVector<Dual2SVec64<8>, 8>| {
                    let f = FlybyVars {
                        v_in: z[0],
                        d_in: Vector3::new(z[1], z[2], z[3]),
                        v_out: z[4],
                        d_out: Vector3::new(z[5], z[6], z[7]),
                    };
                    flyby::energy_equality(&f) * le + flyby::turning_inequality(&body, &f) * li
                },
                &SVector::<f64, 8>::from_column_slice(&z[..8]),
            );
            for &(e, a, b) in pairs {
                out[e] += h[(a, b)];
            }
        }
        if let (Some(pairs), Some(c)) = (&self.closing, self.chain.closure) {
            let n_legs = self.chain.n_legs();
            let body = self.chain.bodies[0];
            let (le, li) = (
                lambda[rows.closing_equality()],
                lambda[rows.closing_inequality()],
            );
            let total = (0..n_legs).map(|k| x[l.duration(k)]).sum::<f64>();
            let z = flyby_point(x, l.v_in(n_legs), l.v_out(0), Some(total));
            let (_, _, h) = num_dual::hessian(
                |z: SVector<Dual2SVec64<9>, 9>| {
                    let (f, _, _) =
                        closing_flyby_vars(&c, &z.as_slice()[0..4], &z.as_slice()[4..8], z[8]);
                    flyby::energy_equality(&f) * le + flyby::turning_inequality(&body, &f) * li
                },
                &SVector::<f64, 9>::from_column_slice(&z),
            );
            for &(e, a, b) in pairs {
                out[e] += h[(a, b)];
            }
        }
        for (row, diag) in &self.norms {
            for &e in diag {
                out[e] += 2.0 * lambda[*row];
            }
        }
        Ok(())
    }

    /// [`Self::values_into`] into a new vector.
    pub fn values(&mut self, x: &[f64], lambda: &[f64]) -> Result<Vec<f64>> {
        let mut out = vec![0.0; self.entries.len()];
        self.values_into(x, lambda, &mut out)?;
        Ok(out)
    }

    /// `∇²_z(λ_kᵀ mc_k)` of leg k over its reduced variables, into `self.hz`.
    fn leg_rows(&mut self, x: &[f64], k: usize, lam: &Vector6<f64>) -> Result<()> {
        let chain = &self.chain;
        let n = chain.shape.n_seg;
        let ix = LegIndex::new(n);
        let l = chain.layout();
        let lv = chain.leg_vars(x, k);
        let inp = lv.input(x[l.sail(chain.leg_class(k))]);
        self.leg.evaluate(&chain.shape, &inp, lam, &chain.tol)?;
        let (t_a, duration) = (lv.t_start, lv.duration);
        // planet state derivatives (x', x'') at both ends
        let ends = [(k, t_a), (k + 1, t_a + duration)].map(|(q, t)| {
            let s = chain.planets[q].state_at(Dual64::new(t, 1.0));
            let d1 = Vector6::new(
                s.v[0].re, s.v[1].re, s.v[2].re, s.a[0].re, s.a[1].re, s.a[2].re,
            );
            let d2 = Vector6::new(
                s.v[0].eps, s.v[1].eps, s.v[2].eps, s.a[0].eps, s.a[1].eps, s.a[2].eps,
            );
            (d1, d2)
        });
        let sigma = grid::softmax(&lv.logits);
        let partial = grid::partial_sums(&sigma);
        let dt_dw = grid::node_time_logit_jacobian(duration, &sigma);
        let (o, i) = (l.v_out(k), l.v_in(k + 1));
        // reduced indices
        let (zb, zta, zt) = (0, 1, 2);
        let zlogit = |j: usize| 3 + 2 * n + j;
        let zv = |d: usize| 3 + 3 * n - 1 + d; // 0–3 departure, 4–7 arrival
                                               // J_w = ∂w/∂z, sparse by rows of w
        let jw = &mut self.jw;
        for row in jw.iter_mut() {
            row.clear();
        }
        for d in 0..6 {
            jw[ix.x0(d)].push((zta, ends[0].0[d]));
            jw[ix.x1(d)].push((zta, ends[1].0[d]));
            jw[ix.x1(d)].push((zt, ends[1].0[d]));
        }
        for (side, s, wrow) in [(0, o, 0), (4, i, 6)] {
            for e in 0..3 {
                jw[wrow + 3 + e].push((zv(side), x[s + 1 + e]));
                jw[wrow + 3 + e].push((zv(side + 1 + e), x[s]));
            }
        }
        for t in 0..=n {
            jw[ix.time(t)].push((zta, 1.0));
            jw[ix.time(t)].push((zt, partial[t]));
            for (j, &d) in dt_dw[t].iter().take(n - 1).enumerate() {
                jw[ix.time(t)].push((zlogit(j), d));
            }
        }
        for s in 0..n {
            jw[ix.cone(s)].push((3 + 2 * s, 1.0));
            jw[ix.clock(s)].push((4 + 2 * s, 1.0));
        }
        jw[ix.beta()].push((zb, 1.0));
        // J_wᵀ H_w J_w: T = H_w J_w, then J_wᵀ T
        let h = &self.leg.hessian;
        self.tmp.fill(0.0);
        for (b, row) in jw.iter().enumerate() {
            for &(z, v) in row {
                let mut col = self.tmp.column_mut(z);
                col.axpy(v, &h.column(b), 1.0);
            }
        }
        self.hz.fill(0.0);
        for (b, row) in jw.iter().enumerate() {
            for &(z, v) in row {
                for q in 0..self.hz.ncols() {
                    self.hz[(z, q)] += v * self.tmp[(b, q)];
                }
            }
        }
        // Σ_m c_m ∇²_z w_m
        let c = &self.leg.gradient;
        let hz = &mut self.hz;
        let c0 = (0..6).map(|d| c[ix.x0(d)] * ends[0].1[d]).sum::<f64>();
        let c1 = (0..6).map(|d| c[ix.x1(d)] * ends[1].1[d]).sum::<f64>();
        hz[(zta, zta)] += c0 + c1;
        hz[(zta, zt)] += c1;
        hz[(zt, zta)] += c1;
        hz[(zt, zt)] += c1;
        for (side, wrow) in [(0, 0), (4, 6)] {
            for e in 0..3 {
                let v = c[wrow + 3 + e];
                hz[(zv(side), zv(side + 1 + e))] += v;
                hz[(zv(side + 1 + e), zv(side))] += v;
            }
        }
        // node times: C_p = Σ_{i>p} c_i, ψ = Σ_p C_p σ_p
        let ct: Vec<f64> = (0..=n).map(|t| c[ix.time(t)]).collect();
        let big_c: Vec<f64> = (0..n).map(|p| ct[p + 1..].iter().sum()).collect();
        let psi: f64 = big_c.iter().zip(&sigma).map(|(a, b)| a * b).sum();
        for j in 0..n - 1 {
            let g = sigma[j] * (big_c[j] - psi);
            hz[(zt, zlogit(j))] += g;
            hz[(zlogit(j), zt)] += g;
            hz[(zlogit(j), zlogit(j))] += duration * g;
            for q in 0..n - 1 {
                hz[(zlogit(j), zlogit(q))] -=
                    duration * sigma[j] * sigma[q] * (big_c[j] + big_c[q] - 2.0 * psi);
            }
        }
        Ok(())
    }
}

/// The flyby variables `(v⁻, d̂⁻, v⁺, d̂⁺)` at columns `i` (arrival) and `o` (departure),
/// followed by `total` when given (the closing flyby).
fn flyby_point(x: &[f64], i: usize, o: usize, total: Option<f64>) -> Vec<f64> {
    x[i..i + 4]
        .iter()
        .chain(&x[o..o + 4])
        .copied()
        .chain(total)
        .collect()
}
