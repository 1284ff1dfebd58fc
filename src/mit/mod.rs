//! Multi-impulse comparator (MIT, docs/studies.md): the multi-leg flyby chain of the sail NLP
//! with every sail segment replaced by a Keplerian coast and one impulse at its midpoint.
//!
//! # Transcription
//!
//! Same planet sequence, epochs and flyby structure as [`Chain`]: node epochs
//! `t_k = t0 + Σ_{q<k} T_q`. Leg k is split into `n` equal segments of `h = T_k/n`; segment
//! i is *coast h/2, impulse Δv_{k,i}, coast h/2*, so the leg is
//! ```text
//! y₀ = [r_{P_k}(t_k), v_{P_k}(t_k) + v∞⁺_k]
//! z₁ = φ(y₀, h/2),  y_i = z_i + [0, Δv_{k,i}],  z_{i+1} = φ(y_i, c_i h),  c_i = 1 (i < n), ½ (i = n)
//! mc_k = z_{n+1} − [r_{P_{k+1}}(t_{k+1}), v_{P_{k+1}}(t_{k+1}) + v∞⁻_{k+1}] = 0      (6 rows)
//! ```
//! with φ the universal-variable Kepler flow ([`kepler::propagate`]). The excess velocities
//! are Cartesian 3-vectors (no magnitude/direction split: the SCP needs no `|d̂| = 1`).
//!
//! At every intermediate flyby node ([`Chain::flyby_nodes`]) the flyby model of the chain:
//! ```text
//! equality    |v∞⁻| − |v∞⁺| = 0
//! inequality  cos δ_max(|v∞⁻|) − v∞⁻·v∞⁺ / (|v∞⁻||v∞⁺|) ≤ 0     (chain::flyby::turning_inequality,
//!             e_min = 1 + (r_p,min/μ)|v∞⁻|², cos δ_max = 1 − 2/e_min², same r_p,min rule)
//! ```
//! Excess-speed lower bounds `v_lo − |v∞| ≤ 0` (only where `v_lo > 0`) join the
//! inequalities; upper bounds `|v∞| ≤ v_up` are convex and are kept exactly by the SCP.
//! Linear constraints: `Σ T_k ≤ T_max`, `T_k ≥ T_min`, `t0 ∈ window`.
//! Objective: `J = Σ_{k,i} |Δv_{k,i}|`.
//!
//! # Decision vector
//! ```text
//! [ t0 | T_0 … T_{N−1} | (v∞⁺_k, v∞⁻_{k+1}) for k < N  (6N) | Δv_{k,i} for k < N, i < n (3nN) ]
//! ```
//! Units: non-dimensional (AU, TU, VU); positions rows in AU, velocity rows in VU.
//!
//! # Jacobian
//! Sensitivities are carried along the leg with the Kepler STMs Φ of
//! [`kepler::propagate_with_stm`]: with `M = ∂y/∂(t_k, T_k, v∞⁺, Δv_{k,·})`,
//! `∂z_{i+1} = Φ_i ∂y_i + ẋ(z_{i+1}) c_i/n e_T`, `∂y_i = ∂z_i + [0; I] e_{Δv_i}`,
//! `∂y₀/∂t_k = ẋ_{P_k}(t_k) = [v_P, a_P]`, and at the end
//! `∂mc/∂t_{k+1} = −ẋ_{P_{k+1}}(t_{k+1})`, `∂mc/∂v∞⁻ = −[0; I]`; then `∂t_k/∂t0 = 1`,
//! `∂t_k/∂T_q = 1 (q < k)`. Checked against forward-mode AD of the same generic
//! [`MitProblem::constraints`] and against central differences ([`check_linearisation`]).

pub mod compare;
pub mod scp;
pub mod smooth;
pub mod warm_start;

use crate::chain::flyby::{turning_inequality, turning_inequality_gradient, FlybyVars};
use crate::chain::Chain;
use crate::error::{Error, Result};
use crate::kepler;
use crate::scalar::Scalar;
use nalgebra::{DMatrix, SVector, Vector3, Vector6};

/// An MIT problem: a resolved chain plus the number of impulses per leg.
#[derive(Debug, Clone)]
pub struct MitProblem {
    /// The chain (planets, bounds, flyby bodies, T_max, t0 window, minimum leg duration).
    pub chain: Chain,
    /// Impulses (segments) per leg, n ≥ 1.
    pub n_seg: usize,
}

/// Values of the nonlinear constraints: equalities `= 0` and inequalities `≤ 0`.
#[derive(Debug, Clone)]
pub struct Constraints<D> {
    /// Leg mismatches (6 per leg) then flyby energy equalities (one per flyby node).
    pub eq: Vec<D>,
    /// Turning inequalities (one per flyby node) then excess-speed lower bounds.
    pub ineq: Vec<D>,
}

/// An excess-speed lower bound `v_lo − |v∞| ≤ 0`: the column of the vector and `v_lo`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedBound {
    /// First column of the excess-velocity vector.
    pub col: usize,
    /// The bound \[VU\].
    pub value: f64,
}

impl MitProblem {
    /// An MIT problem over `chain` with `n_seg` impulses per leg.
    pub fn new(chain: Chain, n_seg: usize) -> Result<Self> {
        if n_seg == 0 {
            return Err(Error::invalid("n_seg", n_seg, "≥ 1 impulse per leg"));
        }
        chain.validate()?;
        Ok(Self { chain, n_seg })
    }
    /// Number of legs N.
    pub fn n_legs(&self) -> usize {
        self.chain.n_legs()
    }
    /// Number of decision variables `1 + N + 6N + 3nN`.
    pub fn n_var(&self) -> usize {
        1 + self.n_legs() * (7 + 3 * self.n_seg)
    }
    /// Number of impulses `nN`.
    pub fn n_impulses(&self) -> usize {
        self.n_legs() * self.n_seg
    }
    /// Column of t0.
    pub fn t0(&self) -> usize {
        0
    }
    /// Column of T_k.
    pub fn duration(&self, k: usize) -> usize {
        1 + k
    }
    /// First column of v∞⁺ at node `j < N`.
    pub fn v_out(&self, j: usize) -> usize {
        1 + self.n_legs() + 6 * j
    }
    /// First column of v∞⁻ at node `j ≥ 1`.
    pub fn v_in(&self, j: usize) -> usize {
        1 + self.n_legs() + 6 * (j - 1) + 3
    }
    /// First column of impulse `i` of leg `k`.
    pub fn impulse(&self, k: usize, i: usize) -> usize {
        1 + 7 * self.n_legs() + 3 * (k * self.n_seg + i)
    }
    /// Whether column `c` is an epoch/duration (time) variable.
    pub fn is_time(&self, c: usize) -> bool {
        c <= self.n_legs()
    }

    /// Node epochs `t_k = t0 + Σ_{q<k} T_q`, k = 0 … N.
    pub fn node_epochs<D: Scalar>(&self, x: &[D]) -> Vec<D> {
        let mut t = vec![x[self.t0()]];
        for k in 0..self.n_legs() {
            let last = t[k];
            t.push(last + x[self.duration(k)]);
        }
        t
    }

    /// Excess-speed lower bounds that are active in the model (`v_lo > 0`).
    pub fn speed_lower_bounds(&self) -> Vec<SpeedBound> {
        let mut out = Vec::new();
        for j in 0..=self.n_legs() {
            let lo = self.chain.speed_bounds[j].lower;
            if lo > 0.0 {
                if j >= 1 {
                    out.push(SpeedBound {
                        col: self.v_in(j),
                        value: lo,
                    });
                }
                if j < self.n_legs() {
                    out.push(SpeedBound {
                        col: self.v_out(j),
                        value: lo,
                    });
                }
            }
        }
        out
    }

    /// Excess-speed upper bounds `(column, v_up)` that are finite (kept as second-order cones).
    pub fn speed_upper_bounds(&self) -> Vec<(usize, f64)> {
        let mut out = Vec::new();
        for j in 0..=self.n_legs() {
            let up = self.chain.speed_bounds[j].upper;
            if up.is_finite() {
                if j >= 1 {
                    out.push((self.v_in(j), up));
                }
                if j < self.n_legs() {
                    out.push((self.v_out(j), up));
                }
            }
        }
        out
    }

    /// States along leg `k`: `[y₀, z₁, y₁, …]` is not needed by callers, so this returns the
    /// start state, the state just before and just after each impulse, and the end state.
    /// Generic over [`Scalar`]; `t_k` and `T_k` are read from `x`.
    pub fn leg_states<D: Scalar>(&self, x: &[D], k: usize) -> Result<LegStates<D>> {
        let t = self.node_epochs(x);
        let n = self.n_seg;
        let h = x[self.duration(k)] / n as f64;
        let p = self.chain.planets[k].state_at(t[k]);
        let vo = vec3(x, self.v_out(k));
        let start = sv6(p.r, p.v + vo);
        let mut y = kepler::propagate(&start, h * 0.5, 1.0)?;
        let mut impulses = Vec::with_capacity(n);
        for i in 0..n {
            let before = y;
            let dv = vec3(x, self.impulse(k, i));
            let mut after = y;
            for d in 0..3 {
                after[3 + d] += dv[d];
            }
            impulses.push((t[k] + h * (i as f64 + 0.5), before, after));
            let dt = if i + 1 < n { h } else { h * 0.5 };
            y = kepler::propagate(&after, dt, 1.0)?;
        }
        Ok(LegStates {
            start,
            impulses,
            end: y,
        })
    }

    /// The nonlinear constraints at `x` (generic over [`Scalar`], for AD checks).
    pub fn constraints<D: Scalar>(&self, x: &[D]) -> Result<Constraints<D>> {
        let t = self.node_epochs(x);
        let mut eq = Vec::with_capacity(6 * self.n_legs() + self.n_legs());
        for k in 0..self.n_legs() {
            let end = self.leg_states(x, k)?.end;
            let q = self.chain.planets[k + 1].state_at(t[k + 1]);
            let target = sv6(q.r, q.v + vec3(x, self.v_in(k + 1)));
            eq.extend((0..6).map(|r| end[r] - target[r]));
        }
        let mut ineq = Vec::new();
        for j in self.chain.flyby_nodes() {
            let vi = vec3(x, self.v_in(j));
            let vo = vec3(x, self.v_out(j));
            eq.push(vi.dot(&vi).sqrt() - vo.dot(&vo).sqrt());
            let f = FlybyVars {
                v_in: D::one(),
                d_in: vi,
                v_out: D::one(),
                d_out: vo,
            };
            ineq.push(turning_inequality(&self.chain.bodies[j], &f));
        }
        for b in self.speed_lower_bounds() {
            let v = vec3(x, b.col);
            ineq.push(-v.dot(&v).sqrt() + b.value);
        }
        Ok(Constraints { eq, ineq })
    }

    /// Objective `Σ |Δv|` \[VU\].
    pub fn objective(&self, x: &[f64]) -> f64 {
        self.impulse_vectors(x).iter().map(|v| v.norm()).sum()
    }

    /// All impulse vectors, leg-major.
    pub fn impulse_vectors(&self, x: &[f64]) -> Vec<Vector3<f64>> {
        (0..self.n_legs())
            .flat_map(|k| (0..self.n_seg).map(move |i| (k, i)))
            .map(|(k, i)| vec3(x, self.impulse(k, i)))
            .collect()
    }

    /// Constraint values and their Jacobians (dense; rows as in [`MitProblem::constraints`])
    /// from the Kepler STMs, see the module doc.
    pub fn linearise(&self, x: &[f64]) -> Result<Linearisation> {
        let nv = self.n_var();
        let n = self.n_seg;
        let nl = self.n_legs();
        let t = self.node_epochs(x);
        let c = self.constraints(x)?;
        let mut jeq = DMatrix::zeros(c.eq.len(), nv);
        let mut jin = DMatrix::zeros(c.ineq.len(), nv);
        for k in 0..nl {
            // local columns: 0 = t_k, 1 = T_k, 2..5 = v∞⁺, 5 + 3i.. = Δv_i
            let m_loc = 5 + 3 * n;
            let duration = x[self.duration(k)];
            let h = duration / n as f64;
            let p = self.chain.planets[k].state_at(t[k]);
            let mut y = sv6(p.r, p.v + vec3(x, self.v_out(k)));
            let mut sens = nalgebra::Matrix6xX::<f64>::zeros(m_loc);
            for d in 0..3 {
                sens[(d, 0)] = p.v[d];
                sens[(3 + d, 0)] = p.a[d];
                sens[(3 + d, 2 + d)] = 1.0;
            }
            for i in 0..=n {
                let ci = if i == 0 || i == n { 0.5 } else { 1.0 };
                let (z, phi) = kepler::propagate_with_stm(&y, ci * h, 1.0)?;
                sens = phi * sens;
                let f = kepler::state_rate(&z, 1.0);
                for r in 0..6 {
                    sens[(r, 1)] += f[r] * ci / n as f64;
                }
                y = z;
                if i < n {
                    let dv = vec3(x, self.impulse(k, i));
                    for d in 0..3 {
                        y[3 + d] += dv[d];
                        sens[(3 + d, 5 + 3 * i + d)] += 1.0;
                    }
                }
            }
            let q = self.chain.planets[k + 1].state_at(t[k + 1]);
            let qdot = [q.v[0], q.v[1], q.v[2], q.a[0], q.a[1], q.a[2]];
            for r in 0..6 {
                let row = 6 * k + r;
                // t_k = t0 + Σ_{q<k} T_q ;  t_{k+1} = t_k + T_k
                let dtk = sens[(r, 0)] - qdot[r];
                jeq[(row, self.t0())] += dtk;
                for qq in 0..k {
                    jeq[(row, self.duration(qq))] += dtk;
                }
                jeq[(row, self.duration(k))] += sens[(r, 1)] - qdot[r];
                for d in 0..3 {
                    jeq[(row, self.v_out(k) + d)] = sens[(r, 2 + d)];
                    for i in 0..n {
                        jeq[(row, self.impulse(k, i) + d)] = sens[(r, 5 + 3 * i + d)];
                    }
                }
                if r >= 3 {
                    jeq[(row, self.v_in(k + 1) + r - 3)] = -1.0;
                }
            }
        }
        for (m, j) in self.chain.flyby_nodes().into_iter().enumerate() {
            let (ci, co) = (self.v_in(j), self.v_out(j));
            let vi = vec3(x, ci);
            let vo = vec3(x, co);
            let row = 6 * nl + m;
            let (ui, uo) = (unit(&vi), unit(&vo));
            let f = FlybyVars {
                v_in: 1.0,
                d_in: vi,
                v_out: 1.0,
                d_out: vo,
            };
            let g = turning_inequality_gradient(&self.chain.bodies[j], &f);
            for d in 0..3 {
                jeq[(row, ci + d)] = ui[d];
                jeq[(row, co + d)] = -uo[d];
                jin[(m, ci + d)] = g[1 + d];
                jin[(m, co + d)] = g[5 + d];
            }
        }
        let nf = self.chain.flyby_nodes().len();
        for (m, b) in self.speed_lower_bounds().into_iter().enumerate() {
            let u = unit(&vec3(x, b.col));
            for d in 0..3 {
                jin[(nf + m, b.col + d)] = -u[d];
            }
        }
        Ok(Linearisation {
            eq: c.eq,
            ineq: c.ineq,
            jac_eq: jeq,
            jac_ineq: jin,
        })
    }

    /// Largest violation of the nonlinear constraints (equalities in absolute value,
    /// inequalities positive part) and of the linear ones.
    pub fn max_violation(&self, x: &[f64]) -> Result<f64> {
        let c = self.constraints(x)?;
        let nonlinear =
            c.eq.iter()
                .map(|e| e.abs())
                .chain(c.ineq.iter().map(|g| g.max(0.0)))
                .fold(0.0, f64::max);
        Ok(nonlinear.max(self.linear_violation(x)))
    }

    /// Largest violation of the linear constraints (T_max, T_min, t0 window, speed upper bounds).
    pub fn linear_violation(&self, x: &[f64]) -> f64 {
        let ch = &self.chain;
        let total: f64 = (0..self.n_legs()).map(|k| x[self.duration(k)]).sum();
        let mut v = (total - ch.t_max).max(0.0);
        for k in 0..self.n_legs() {
            v = v.max(ch.min_leg_duration - x[self.duration(k)]);
        }
        v = v
            .max(ch.t0_window.0 - x[self.t0()])
            .max(x[self.t0()] - ch.t0_window.1);
        for (col, up) in self.speed_upper_bounds() {
            v = v.max(vec3(x, col).norm() - up);
        }
        v
    }
}

/// States along one leg (see [`MitProblem::leg_states`]).
#[derive(Debug, Clone)]
pub struct LegStates<D: Scalar> {
    /// Start state `[r_P(t_k), v_P(t_k) + v∞⁺_k]`.
    pub start: SVector<D, 6>,
    /// Per impulse: epoch, state before, state after.
    pub impulses: Vec<(D, SVector<D, 6>, SVector<D, 6>)>,
    /// Propagated end state (before matching).
    pub end: SVector<D, 6>,
}

/// Constraint values and dense Jacobians at one point.
#[derive(Debug, Clone)]
pub struct Linearisation {
    /// Equality values.
    pub eq: Vec<f64>,
    /// Inequality values.
    pub ineq: Vec<f64>,
    /// ∂eq/∂x.
    pub jac_eq: DMatrix<f64>,
    /// ∂ineq/∂x.
    pub jac_ineq: DMatrix<f64>,
}

/// Result of [`check_linearisation`]: max abs errors of the STM Jacobian against AD and
/// central differences, and the largest Jacobian entry.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct LinearisationCheck {
    /// max |J_STM − J_AD|.
    pub abs_ad: f64,
    /// max |J_STM − J_FD|.
    pub abs_fd: f64,
    /// max |J_AD| (scale).
    pub max_entry: f64,
}

/// Check [`MitProblem::linearise`] against forward-mode AD (`Dual64`, one column at a time,
/// through the generic [`MitProblem::constraints`]) and central differences of step `h`.
pub fn check_linearisation(p: &MitProblem, x: &[f64], h: f64) -> Result<LinearisationCheck> {
    let lin = p.linearise(x)?;
    let full = |l: &Linearisation, r: usize, c: usize| {
        if r < l.eq.len() {
            l.jac_eq[(r, c)]
        } else {
            l.jac_ineq[(r - l.eq.len(), c)]
        }
    };
    let rows = lin.eq.len() + lin.ineq.len();
    let (mut abs_ad, mut abs_fd, mut max_entry) = (0.0_f64, 0.0_f64, 0.0_f64);
    for c in 0..p.n_var() {
        let xd: Vec<num_dual::Dual64> = x
            .iter()
            .enumerate()
            .map(|(i, &v)| {
                if i == c {
                    num_dual::Dual64::new(v, 1.0)
                } else {
                    num_dual::Dual64::from(v)
                }
            })
            .collect();
        let cd = p.constraints(&xd)?;
        let ad: Vec<f64> = cd.eq.iter().chain(cd.ineq.iter()).map(|e| e.eps).collect();
        let mut xp = x.to_vec();
        let mut xm = x.to_vec();
        xp[c] += h;
        xm[c] -= h;
        let (cp, cm) = (p.constraints(&xp)?, p.constraints(&xm)?);
        let fp: Vec<f64> = cp.eq.iter().chain(cp.ineq.iter()).copied().collect();
        let fm: Vec<f64> = cm.eq.iter().chain(cm.ineq.iter()).copied().collect();
        for r in 0..rows {
            let a = full(&lin, r, c);
            abs_ad = abs_ad.max((a - ad[r]).abs());
            abs_fd = abs_fd.max((a - (fp[r] - fm[r]) / (2.0 * h)).abs());
            max_entry = max_entry.max(ad[r].abs());
        }
    }
    Ok(LinearisationCheck {
        abs_ad,
        abs_fd,
        max_entry,
    })
}

/// `x[c..c+3]` as a vector.
pub(crate) fn vec3<D: Scalar>(x: &[D], c: usize) -> Vector3<D> {
    Vector3::new(x[c], x[c + 1], x[c + 2])
}

/// `[r, v]` as a 6-vector.
pub(crate) fn sv6<D: Scalar>(r: Vector3<D>, v: Vector3<D>) -> SVector<D, 6> {
    SVector::<D, 6>::new(r[0], r[1], r[2], v[0], v[1], v[2])
}

/// `v/|v|`, or zero for `v = 0` (a subgradient of `|v|`).
fn unit(v: &Vector3<f64>) -> Vector3<f64> {
    let n = v.norm();
    if n > 0.0 {
        v / n
    } else {
        Vector3::zeros()
    }
}

/// Independent re-propagation of an MIT solution: every leg is propagated again from its
/// departure state with the impulses applied, in `substeps` Kepler sub-arcs per half-coast
/// (a different sequence of calls than the solver's), and the arrival state is compared
/// with the planet's state plus v∞⁻. Returns the largest position \[AU\] and velocity \[VU\]
/// mismatch.
pub fn repropagate(p: &MitProblem, x: &[f64], substeps: usize) -> Result<(f64, f64)> {
    let t = p.node_epochs(x);
    let n = p.n_seg;
    let (mut dr, mut dv) = (0.0_f64, 0.0_f64);
    for k in 0..p.n_legs() {
        let h = x[p.duration(k)] / n as f64;
        let s = p.chain.planets[k].state_at(t[k]);
        let mut y: Vector6<f64> = sv6(s.r, s.v + vec3(x, p.v_out(k)));
        for i in 0..=n {
            let dt = if i == 0 || i == n { 0.5 * h } else { h };
            for _ in 0..substeps {
                y = kepler::propagate(&y, dt / substeps as f64, 1.0)?;
            }
            if i < n {
                let imp = vec3(x, p.impulse(k, i));
                for d in 0..3 {
                    y[3 + d] += imp[d];
                }
            }
        }
        let q = p.chain.planets[k + 1].state_at(t[k + 1]);
        let target = sv6(q.r, q.v + vec3(x, p.v_in(k + 1)));
        dr = dr.max((y.fixed_rows::<3>(0) - target.fixed_rows::<3>(0)).norm());
        dv = dv.max((y.fixed_rows::<3>(3) - target.fixed_rows::<3>(3)).norm());
    }
    Ok((dr, dv))
}
