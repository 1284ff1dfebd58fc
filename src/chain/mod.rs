//! The multi-leg flyby chain (docs/chain.md): planet sequence, boundary states from the
//! ephemerides, the constraint vector and its sparse analytic Jacobian.
//!
//! Node epochs `t_k = t0 + Σ_{q<k} T_q`; boundary states of leg k
//! ```text
//! x0^(k) = [r_{P_k}(t_k), v_{P_k}(t_k) + v⁺_k d̂⁺_k],   x1^(k) = [r_{P_{k+1}}(t_{k+1}), v_{P_{k+1}}(t_{k+1}) + v⁻_{k+1} d̂⁻_{k+1}]
//! ```
//! Chain rule for the mismatch of leg k (g_i = ∂mc/∂t_{k,i} from the leg, ẋ_P = [v_P, a_P]):
//! ```text
//! ∂mc/∂t0 = ∂mc/∂T_q (q < k) = Σ_i g_i + (∂mc/∂x0) ẋ_{P_k}(t_k) + (∂mc/∂x1) ẋ_{P_{k+1}}(t_{k+1})
//! ∂mc/∂T_k = Σ_i S_i g_i + (∂mc/∂x1) ẋ_{P_{k+1}}(t_{k+1}),     ∂mc/∂w_j = T σ_j (Σ_{i>j} g_i − Σ_i S_i g_i)
//! ∂mc/∂v⁺ = (∂mc/∂x0)[:, v] d̂⁺,   ∂mc/∂d̂⁺ = v⁺ (∂mc/∂x0)[:, v]   (and likewise for x1)
//! ```

pub mod flyby;
pub mod hessian;
pub mod layout;

use crate::error::{Error, Result};
use crate::leg::{grid, mismatch, LegInput, LegJacobian, LegShape};
use crate::propagate::Tolerances;
use crate::scalar::Scalar;
use crate::system::{Planet, StarSystem};
use flyby::{FlybyBody, FlybyVars};
use layout::{Layout, Rows, SailClass, SailSlots};
use nalgebra::{SVector, Vector3, Vector6};

/// Bounds of the excess speed at one node, non-dimensional (VU).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedBounds {
    /// Lower bound ≥ 0.
    pub lower: f64,
    /// Upper bound (may be +∞).
    pub upper: f64,
}

/// The objective of a chain with separate sails (docs/chain.md#separate-sails).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ClassObjective {
    /// `max(β_out, β_in)` through the epigraph variable `s`: minimise `s` subject to
    /// `β_out − s ≤ 0`, `β_in − s ≤ 0`.
    Max,
    /// `β_out + β_in`.
    Sum,
    /// `w_out β_out + w_in β_in` with weights `[w_out, w_in]`, both finite and > 0.
    Weighted([f64; 2]),
}

impl ClassObjective {
    /// The name used in reports: `max`, `sum` or `weighted`.
    pub fn name(&self) -> &'static str {
        match self {
            ClassObjective::Max => "max",
            ClassObjective::Sum => "sum",
            ClassObjective::Weighted(_) => "weighted",
        }
    }
}

/// The sails of a chain: one β for every leg, or one per [`SailClass`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Sails {
    /// One lightness number for every leg; the objective is β.
    #[default]
    Single,
    /// One lightness number per class, with this objective.
    PerClass(ClassObjective),
}

/// A periodic closure of a chain `A, …, A` into a repeating cycler
/// (docs/chain.md#periodic-closure): the flight time is `k` synodic periods, and node N's
/// arrival excess velocity, rotated by `−n_A (t_N − t_0)` about the ecliptic pole, is turned
/// by a flyby of A into node 0's departure excess velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Closure {
    /// The number k of synodic periods of one cycle.
    pub synodic_periods: u32,
    /// The cycle time `k S` \[TU\].
    pub cycle_time: f64,
    /// Mean motion of the first planet `n_A = 2π / T_A` \[rad/TU\].
    pub mean_motion: f64,
}

/// The closing flyby's variables from node N's arrival `v_in = (v⁻, d̂⁻)`, node 0's
/// departure `v_out = (v⁺, d̂⁺)` and the chain's total time `Σ_k T_k`: the arrival direction
/// rotated by `θ = −n_A Σ_k T_k` about the ecliptic pole. Also returns `(cos θ, sin θ)`.
fn closing_flyby_vars<D: Scalar>(
    c: &Closure,
    v_in: &[D],
    v_out: &[D],
    total: D,
) -> (FlybyVars<D>, D, D) {
    let theta = -(total * c.mean_motion);
    let (sin, cos) = (theta.sin(), theta.cos());
    let d = Vector3::new(v_in[1], v_in[2], v_in[3]);
    let f = FlybyVars {
        v_in: v_in[0],
        d_in: Vector3::new(d[0] * cos - d[1] * sin, d[0] * sin + d[1] * cos, d[2]),
        v_out: v_out[0],
        d_out: Vector3::new(v_out[1], v_out[2], v_out[3]),
    };
    (f, cos, sin)
}

/// A fully resolved, non-dimensional chain problem.
#[derive(Debug, Clone)]
pub struct Chain {
    /// The star system.
    pub system: StarSystem,
    /// Planet sequence P_0 … P_N.
    pub planets: Vec<Planet>,
    /// Leg shape (n_seg, cut), the same for every leg.
    pub shape: LegShape,
    /// Maximum total flight time T_max \[TU\].
    pub t_max: f64,
    /// Excess-speed bounds per node (index j = 0 … N).
    pub speed_bounds: Vec<SpeedBounds>,
    /// Flyby data per node (`r_p,min/μ`).
    pub bodies: Vec<FlybyBody>,
    /// Window of the start epoch t0 \[TU\].
    pub t0_window: (f64, f64),
    /// Lower bound of each leg duration \[TU\].
    pub min_leg_duration: f64,
    /// Upper bound of β (of every sail).
    pub beta_max: f64,
    /// One sail or one per leg class, and the objective.
    pub sails: Sails,
    /// Periodic closure (None: an open chain).
    pub closure: Option<Closure>,
    /// Integrator tolerances of the NLP evaluations.
    pub tol: Tolerances,
}

/// The decoded variables of one leg.
#[derive(Debug, Clone)]
pub struct LegVars<D> {
    /// Start boundary state.
    pub x0: SVector<D, 6>,
    /// End boundary state.
    pub x1: SVector<D, 6>,
    /// Grid node times.
    pub times: Vec<D>,
    /// `[cone, clock]` per segment.
    pub controls: Vec<[D; 2]>,
    /// Full logits (last pinned to 0).
    pub logits: Vec<D>,
    /// Start epoch t_k.
    pub t_start: D,
    /// Duration T_k.
    pub duration: D,
}

impl<D: Scalar> LegVars<D> {
    /// The leg input for the propagators, with the lightness number `beta` of the leg's sail.
    pub fn input(&self, beta: D) -> LegInput<'_, D> {
        LegInput {
            x0: self.x0,
            x1: self.x1,
            times: &self.times,
            controls: &self.controls,
            beta,
        }
    }
}

impl Chain {
    /// Number of legs N.
    pub fn n_legs(&self) -> usize {
        self.planets.len() - 1
    }
    /// Decision-vector layout.
    pub fn layout(&self) -> Layout {
        Layout {
            n_legs: self.n_legs(),
            n_seg: self.shape.n_seg,
            sails: match self.sails {
                Sails::Single => SailSlots::Single,
                Sails::PerClass(o) => SailSlots::PerClass {
                    epigraph: o == ClassObjective::Max,
                },
            },
        }
    }
    /// Constraint-row layout.
    pub fn rows(&self) -> Rows {
        Rows {
            n_legs: self.n_legs(),
            flyby_nodes: self.flyby_nodes(),
            epigraph: self.layout().epigraph().is_some(),
            closing_flyby: self.has_closing_flyby(),
        }
    }

    /// Whether the closure carries closing flyby rows: a periodic closure whose first and
    /// last excess speeds are not fixed at zero (at v∞ ≡ 0 the rows would vanish identically,
    /// as at a stop-over; the closure is then the cycle time alone).
    pub fn has_closing_flyby(&self) -> bool {
        let n = self.n_legs();
        self.closure.is_some()
            && self.speed_bounds[0].upper > 0.0
            && self.speed_bounds[n].upper > 0.0
    }

    /// The closing flyby variables: node N's arrival `(v⁻_N, R(θ) d̂⁻_N)` with
    /// `θ = −n_A Σ_k T_k`, and node 0's departure `(v⁺_0, d̂⁺_0)`. Also returns `(cos θ, sin θ)`.
    fn closing_vars<D: Scalar>(&self, x: &[D], c: &Closure) -> (FlybyVars<D>, D, D) {
        let l = self.layout();
        let n = self.n_legs();
        let (i, o) = (l.v_in(n), l.v_out(0));
        let total: D = (0..n).map(|k| x[l.duration(k)]).sum();
        closing_flyby_vars(c, &x[i..i + 4], &x[o..o + 4], total)
    }

    /// The class of leg `k`: outbound when it departs the sequence's first planet
    /// (`P_k = P_0`), inbound otherwise.
    pub fn leg_class(&self, k: usize) -> SailClass {
        if self.planets[k].name == self.planets[0].name {
            SailClass::Outbound
        } else {
            SailClass::Inbound
        }
    }

    /// Slot of the lightness number that drives leg `k` (slot 0 with a single sail).
    pub fn sail_slot(&self, k: usize) -> usize {
        self.layout().sail(self.leg_class(k))
    }

    /// The objective as linear terms `(slot, coefficient)`: `β` (single sail), `s` (`max`),
    /// `β_out + β_in` (`sum`), `w_out β_out + w_in β_in` (`weighted`).
    pub fn objective_terms(&self) -> Vec<(usize, f64)> {
        let l = self.layout();
        let (o, i) = (l.sail(SailClass::Outbound), l.sail(SailClass::Inbound));
        match self.sails {
            Sails::Single => vec![(l.beta(), 1.0)],
            Sails::PerClass(ClassObjective::Max) => {
                vec![(l.epigraph().expect("max has an epigraph slot"), 1.0)]
            }
            Sails::PerClass(ClassObjective::Sum) => vec![(o, 1.0), (i, 1.0)],
            Sails::PerClass(ClassObjective::Weighted([wo, wi])) => vec![(o, wo), (i, wi)],
        }
    }

    /// The objective value at `x` (β with a single sail).
    pub fn objective(&self, x: &[f64]) -> f64 {
        self.objective_terms().iter().map(|&(s, c)| c * x[s]).sum()
    }

    /// `(β_out, β_in)` at `x` with separate sails, `None` with a single sail.
    pub fn class_betas(&self, x: &[f64]) -> Option<[f64; 2]> {
        let l = self.layout();
        match self.sails {
            Sails::Single => None,
            Sails::PerClass(_) => Some([
                x[l.sail(SailClass::Outbound)],
                x[l.sail(SailClass::Inbound)],
            ]),
        }
    }

    /// Set every sail's β (and the epigraph variable) of `x` to `beta`.
    pub fn set_sails(&self, x: &mut [f64], beta: f64) {
        let l = self.layout();
        for s in l.sail_slots().into_iter().chain(l.epigraph()) {
            x[s] = beta;
        }
    }

    /// The decision vector of this chain from one in the single-sail layout of the same chain
    /// (a single-sail solution): both sails take its β, `s = β`, so a feasible single-sail
    /// point stays feasible. `None` if `x` does not have the single-sail length.
    pub fn from_single_sail(&self, x: &[f64]) -> Option<Vec<f64>> {
        let single = Layout {
            sails: SailSlots::Single,
            ..self.layout()
        };
        if x.len() != single.len() {
            return None;
        }
        let mut y = x.to_vec();
        y.resize(self.layout().len(), 0.0);
        self.set_sails(&mut y, x[single.beta()]);
        Some(y)
    }

    /// Intermediate nodes with flyby constraints: all but instantaneous stop-overs
    /// (excess speed fixed at zero by its bounds).
    pub fn flyby_nodes(&self) -> Vec<usize> {
        (1..self.n_legs())
            .filter(|&j| self.speed_bounds[j].upper > 0.0)
            .collect()
    }

    /// Check the dimensions of the chain definition.
    pub fn validate(&self) -> Result<()> {
        if self.planets.len() < 2 {
            return Err(Error::invalid(
                "sequence",
                self.planets.len(),
                "at least two encounters",
            ));
        }
        if self.speed_bounds.len() != self.planets.len() || self.bodies.len() != self.planets.len()
        {
            return Err(Error::invalid(
                "chain",
                "per-node data",
                "one entry per encounter",
            ));
        }
        if !(self.t_max > 0.0 && self.t_max.is_finite()) {
            return Err(Error::invalid("t_max", self.t_max, "a finite time > 0"));
        }
        if self.t0_window.0 > self.t0_window.1 {
            return Err(Error::invalid(
                "t0_window",
                format!("{:?}", self.t0_window),
                "lower ≤ upper",
            ));
        }
        // every epoch the chain can reach, [t0_lo, t0_hi + T_max], within each ephemeris' validity
        let (first, last) = (self.t0_window.0, self.t0_window.1 + self.t_max);
        for p in &self.planets {
            if let Some((lo, hi)) = p.validity() {
                if first < lo || last > hi {
                    let date = |t: f64| {
                        self.system
                            .calendar_date(t)
                            .unwrap_or_else(|| format!("{t} TU"))
                    };
                    return Err(Error::invalid(
                        "t0_window",
                        format!(
                            "epochs from {} to {} (t0 window and T_max)",
                            date(first),
                            date(last)
                        ),
                        format!(
                            "epochs within the validity of the {} ephemeris of {}: {} to {}{}",
                            self.system.name,
                            p.name,
                            date(lo),
                            date(hi),
                            if self.system.name == "solar-jpl" {
                                " (system `solar-jpl-long` covers 3000 BC – 3000 AD)"
                            } else {
                                ""
                            }
                        ),
                    ));
                }
            }
        }
        if let Some(c) = self.closure {
            let (first, last) = (self.planets[0].name, self.planets[self.n_legs()].name);
            if first != last {
                return Err(Error::invalid(
                    "closure.mode",
                    "periodic",
                    format!("a sequence that ends at its first planet ({first}), not at {last}"),
                ));
            }
            let shortest = self.min_leg_duration * self.n_legs() as f64;
            if !(c.cycle_time <= self.t_max * (1.0 + 1e-12) && c.cycle_time >= shortest) {
                return Err(Error::invalid(
                    "closure.synodic_periods",
                    c.synodic_periods,
                    "k with N · (shortest leg) ≤ k S ≤ T_max",
                ));
            }
        }
        if let Sails::PerClass(_) = self.sails {
            // leg 0 is always outbound
            if (0..self.n_legs()).all(|k| self.leg_class(k) == SailClass::Outbound) {
                return Err(Error::invalid(
                    "sails.mode",
                    "per_class",
                    format!(
                        "a sequence with inbound legs (departing a planet other than {}): \
                         every leg of this one departs {}, so use mode = \"single\"",
                        self.planets[0].name, self.planets[0].name
                    ),
                ));
            }
        }
        self.tol.validate()
    }

    /// Node epochs `t_k = t0 + Σ_{q<k} T_q`, k = 0 … N.
    pub fn node_epochs<D: Scalar>(&self, x: &[D]) -> Vec<D> {
        let l = self.layout();
        let mut t = Vec::with_capacity(self.n_legs() + 1);
        let mut acc = x[l.t0()];
        t.push(acc);
        for k in 0..self.n_legs() {
            acc += x[l.duration(k)];
            t.push(acc);
        }
        t
    }

    /// Flyby variables at node `j` (for intermediate nodes).
    pub fn flyby_vars<D: Scalar>(&self, x: &[D], j: usize) -> FlybyVars<D> {
        let l = self.layout();
        let (i, o) = (l.v_in(j), l.v_out(j));
        FlybyVars {
            v_in: x[i],
            d_in: Vector3::new(x[i + 1], x[i + 2], x[i + 3]),
            v_out: x[o],
            d_out: Vector3::new(x[o + 1], x[o + 2], x[o + 3]),
        }
    }

    /// Decode the variables of leg `k`.
    pub fn leg_vars<D: Scalar>(&self, x: &[D], k: usize) -> LegVars<D> {
        let l = self.layout();
        let n = self.shape.n_seg;
        let epochs = self.node_epochs(x);
        let (ta, tb) = (epochs[k], epochs[k + 1]);
        let pa = self.planets[k].state_at(ta);
        let pb = self.planets[k + 1].state_at(tb);
        let (o, i) = (l.v_out(k), l.v_in(k + 1));
        let vout = Vector3::new(x[o + 1], x[o + 2], x[o + 3]) * x[o];
        let vin = Vector3::new(x[i + 1], x[i + 2], x[i + 3]) * x[i];
        let x0 = SVector::<D, 6>::from_iterator(
            pa.r.iter().copied().chain((pa.v + vout).iter().copied()),
        );
        let x1 = SVector::<D, 6>::from_iterator(
            pb.r.iter().copied().chain((pb.v + vin).iter().copied()),
        );
        let mut logits: Vec<D> = (0..n - 1).map(|q| x[l.logit(k, q)]).collect();
        logits.push(D::from(0.0));
        let duration = x[l.duration(k)];
        let times = grid::node_times(ta, duration, &logits);
        let controls = (0..n)
            .map(|q| [x[l.cone(k, q)], x[l.clock(k, q)]])
            .collect();
        LegVars {
            x0,
            x1,
            times,
            controls,
            logits,
            t_start: ta,
            duration,
        }
    }

    /// The constraint vector `g(x)` (rows as in [`Rows`]), generic over [`Scalar`].
    pub fn constraints<D: Scalar>(&self, x: &[D], tol: &Tolerances) -> Result<Vec<D>> {
        let rows = self.rows();
        let l = self.layout();
        let n_legs = self.n_legs();
        let mut g = vec![D::from(0.0); rows.len()];
        for k in 0..n_legs {
            let lv = self.leg_vars(x, k);
            let inp = lv.input(x[l.sail(self.leg_class(k))]);
            let mc = mismatch(&self.shape, &inp, tol)?;
            for d in 0..6 {
                g[rows.mismatch(k) + d] = mc[d];
            }
        }
        self.node_rows(x, &mut g);
        Ok(g)
    }

    /// The rows that do not need a propagation — flybys, direction norms, total time, the
    /// epigraph rows `β_class − s` — written into `g`.
    fn node_rows<D: Scalar>(&self, x: &[D], g: &mut [D]) {
        let rows = self.rows();
        let l = self.layout();
        for &j in &rows.flyby_nodes {
            let f = self.flyby_vars(x, j);
            g[rows.flyby_equality(j)] = flyby::energy_equality(&f);
            g[rows.flyby_inequality(j)] = flyby::turning_inequality(&self.bodies[j], &f);
        }
        if let Some(c) = self.closure.filter(|_| rows.closing_flyby) {
            let (f, _, _) = self.closing_vars(x, &c);
            g[rows.closing_equality()] = flyby::energy_equality(&f);
            g[rows.closing_inequality()] = flyby::turning_inequality(&self.bodies[0], &f);
        }
        for j in 0..self.n_legs() {
            for (row, s) in [
                (rows.norm_out(j), l.v_out(j)),
                (rows.norm_in(j + 1), l.v_in(j + 1)),
            ] {
                g[row] = flyby::direction_norm(&Vector3::new(x[s + 1], x[s + 2], x[s + 3]));
            }
        }
        g[rows.total_time()] = (0..self.n_legs()).map(|k| x[l.duration(k)]).sum();
        if let Some(s) = l.epigraph() {
            for class in [SailClass::Outbound, SailClass::Inbound] {
                g[rows.epigraph(class)] = x[l.sail(class)] - x[s];
            }
        }
    }

    /// Columns on which the mismatch of leg `k` depends, in the order of the values written
    /// by [`Chain::jacobian_values`].
    pub(crate) fn leg_columns(&self, k: usize) -> Vec<usize> {
        let l = self.layout();
        let n = self.shape.n_seg;
        let mut c = vec![l.sail(self.leg_class(k)), l.t0()];
        c.extend((0..k).map(|q| l.duration(q)));
        for i in 0..n {
            c.push(l.cone(k, i));
            c.push(l.clock(k, i));
        }
        c.push(l.duration(k));
        c.extend((0..n - 1).map(|i| l.logit(k, i)));
        c.extend((0..8).map(|d| l.v_out(k) + d));
        c
    }

    /// Sparsity pattern of the constraint Jacobian, `(row, col)`.
    pub fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        let rows = self.rows();
        let l = self.layout();
        let mut s = Vec::new();
        for k in 0..self.n_legs() {
            for col in self.leg_columns(k) {
                for d in 0..6 {
                    s.push((rows.mismatch(k) + d, col));
                }
            }
        }
        for &j in &rows.flyby_nodes {
            for row in [rows.flyby_equality(j), rows.flyby_inequality(j)] {
                s.extend((0..4).map(|d| (row, l.v_in(j) + d)));
                s.extend((0..4).map(|d| (row, l.v_out(j) + d)));
            }
        }
        if rows.closing_flyby {
            let n = self.n_legs();
            for row in [rows.closing_equality(), rows.closing_inequality()] {
                s.extend((0..4).map(|d| (row, l.v_in(n) + d)));
                s.extend((0..4).map(|d| (row, l.v_out(0) + d)));
            }
            // the rotation angle −n_A Σ T_k
            s.extend((0..n).map(|k| (rows.closing_inequality(), l.duration(k))));
        }
        for j in 0..self.n_legs() {
            s.extend((1..4).map(|d| (rows.norm_out(j), l.v_out(j) + d)));
            s.extend((1..4).map(|d| (rows.norm_in(j + 1), l.v_in(j + 1) + d)));
        }
        s.extend((0..self.n_legs()).map(|k| (rows.total_time(), l.duration(k))));
        if let Some(e) = l.epigraph() {
            for class in [SailClass::Outbound, SailClass::Inbound] {
                s.push((rows.epigraph(class), l.sail(class)));
                s.push((rows.epigraph(class), e));
            }
        }
        s
    }

    /// Analytic Jacobian values in the order of [`Chain::jacobian_structure`]; also returns
    /// the constraint vector. `work` holds one reusable [`LegJacobian`] per leg.
    pub fn jacobian_values(
        &self,
        x: &[f64],
        vals: &mut [f64],
        work: &mut Vec<LegJacobian>,
    ) -> Result<Vec<f64>> {
        let n_legs = self.n_legs();
        let n = self.shape.n_seg;
        let l = self.layout();
        let rows = self.rows();
        work.resize(n_legs, LegJacobian::default());
        let mut g = vec![0.0; rows.len()];
        let mut p = 0usize;
        let mut put = |v: &Vector6<f64>, p: &mut usize| {
            vals[*p..*p + 6].copy_from_slice(v.as_slice());
            *p += 6;
        };
        for (k, jac) in work.iter_mut().enumerate() {
            let lv = self.leg_vars(x, k);
            let inp = lv.input(x[l.sail(self.leg_class(k))]);
            jac.evaluate(&self.shape, &inp, &self.tol)?;
            for d in 0..6 {
                g[rows.mismatch(k) + d] = jac.mc[d];
            }
            let sigma = grid::softmax(&lv.logits);
            let (d_start, d_grid_t, d_w) = grid::chain_to_grid(lv.duration, &sigma, &jac.d_times);
            let pa = self.planets[k].state_at(lv.t_start);
            let pb = self.planets[k + 1].state_at(lv.t_start + lv.duration);
            let xdot_a = Vector6::new(pa.v[0], pa.v[1], pa.v[2], pa.a[0], pa.a[1], pa.a[2]);
            let xdot_b = Vector6::new(pb.v[0], pb.v[1], pb.v[2], pb.a[0], pb.a[1], pb.a[2]);
            let through_b = jac.d_x1 * xdot_b;
            let shift = d_start + jac.d_x0 * xdot_a + through_b;
            put(&jac.d_beta, &mut p);
            put(&shift, &mut p); // t0
            for _ in 0..k {
                put(&shift, &mut p); // earlier durations shift the whole leg
            }
            for i in 0..n {
                put(&jac.d_controls[i].column(0).into_owned(), &mut p);
                put(&jac.d_controls[i].column(1).into_owned(), &mut p);
            }
            put(&(d_grid_t + through_b), &mut p);
            for dw in d_w.iter().take(n - 1) {
                put(dw, &mut p);
            }
            let dv0 = jac.d_x0.fixed_columns::<3>(3).into_owned();
            let dv1 = jac.d_x1.fixed_columns::<3>(3).into_owned();
            let (o, i) = (l.v_out(k), l.v_in(k + 1));
            for (dv, s) in [(dv0, o), (dv1, i)] {
                let mag = x[s];
                let dir = Vector3::new(x[s + 1], x[s + 2], x[s + 3]);
                put(&(dv * dir), &mut p);
                for c in 0..3 {
                    put(&(dv.column(c) * mag), &mut p);
                }
            }
        }
        self.node_rows(x, &mut g);
        for &j in &rows.flyby_nodes {
            let f = self.flyby_vars(x, j);
            for grad in [
                flyby::energy_equality_gradient(&f),
                flyby::turning_inequality_gradient(&self.bodies[j], &f),
            ] {
                vals[p..p + 8].copy_from_slice(&grad);
                p += 8;
            }
        }
        if let Some(c) = self.closure.filter(|_| rows.closing_flyby) {
            // g(v⁻, R(θ) d̂⁻, v⁺, d̂⁺): ∂g/∂d̂⁻ = Rᵀ ∂g/∂(R d̂⁻), ∂g/∂T_k = −n_A ∂g/∂(R d̂⁻) · R′ d̂⁻
            let (f, cos, sin) = self.closing_vars(x, &c);
            vals[p..p + 8].copy_from_slice(&flyby::energy_equality_gradient(&f));
            p += 8;
            let mut grad = flyby::turning_inequality_gradient(&self.bodies[0], &f);
            let (gx, gy) = (grad[1], grad[2]);
            grad[1] = cos * gx + sin * gy;
            grad[2] = -sin * gx + cos * gy;
            vals[p..p + 8].copy_from_slice(&grad);
            p += 8;
            let d = &x[l.v_in(n_legs) + 1..l.v_in(n_legs) + 3];
            let d_rot_d_theta = [-sin * d[0] - cos * d[1], cos * d[0] - sin * d[1]];
            let d_theta = gx * d_rot_d_theta[0] + gy * d_rot_d_theta[1];
            vals[p..p + n_legs].fill(-c.mean_motion * d_theta);
            p += n_legs;
        }
        for j in 0..n_legs {
            for s in [l.v_out(j), l.v_in(j + 1)] {
                for d in 1..4 {
                    vals[p] = 2.0 * x[s + d];
                    p += 1;
                }
            }
        }
        vals[p..p + n_legs].fill(1.0);
        p += n_legs;
        if l.epigraph().is_some() {
            // β_out − s, β_in − s: (∂/∂β_class, ∂/∂s) = (1, −1)
            vals[p..p + 4].copy_from_slice(&[1.0, -1.0, 1.0, -1.0]);
            p += 4;
        }
        debug_assert_eq!(p, vals.len());
        Ok(g)
    }

    /// Variable bounds `(lower, upper)`.
    pub fn variable_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        let l = self.layout();
        let n = self.shape.n_seg;
        let mut lo = vec![f64::NEG_INFINITY; l.len()];
        let mut hi = vec![f64::INFINITY; l.len()];
        for s in l.sail_slots().into_iter().chain(l.epigraph()) {
            lo[s] = 0.0;
            hi[s] = self.beta_max;
        }
        lo[l.t0()] = self.t0_window.0;
        hi[l.t0()] = self.t0_window.1;
        for k in 0..self.n_legs() {
            for i in 0..n {
                lo[l.cone(k, i)] = 0.0;
                hi[l.cone(k, i)] = std::f64::consts::FRAC_PI_2;
            }
            lo[l.duration(k)] = self.min_leg_duration;
            hi[l.duration(k)] = self.t_max;
            for i in 0..n - 1 {
                lo[l.logit(k, i)] = -LOGIT_BOUND;
                hi[l.logit(k, i)] = LOGIT_BOUND;
            }
            for (s, b) in [
                (l.v_out(k), self.speed_bounds[k]),
                (l.v_in(k + 1), self.speed_bounds[k + 1]),
            ] {
                lo[s] = b.lower;
                hi[s] = b.upper;
                for d in 1..4 {
                    lo[s + d] = -DIRECTION_BOUND;
                    hi[s + d] = DIRECTION_BOUND;
                }
            }
        }
        (lo, hi)
    }

    /// Constraint bounds `(lower, upper)`.
    pub fn constraint_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        let rows = self.rows();
        let mut lo = vec![0.0; rows.len()];
        let mut hi = vec![0.0; rows.len()];
        for &j in &rows.flyby_nodes {
            lo[rows.flyby_inequality(j)] = f64::NEG_INFINITY;
        }
        match self.closure {
            // one cycle of the repeating cycler lasts exactly k S
            Some(c) => {
                lo[rows.total_time()] = c.cycle_time;
                hi[rows.total_time()] = c.cycle_time;
            }
            None => {
                lo[rows.total_time()] = f64::NEG_INFINITY;
                hi[rows.total_time()] = self.t_max;
            }
        }
        if rows.closing_flyby {
            lo[rows.closing_inequality()] = f64::NEG_INFINITY;
        }
        if rows.epigraph {
            for class in [SailClass::Outbound, SailClass::Inbound] {
                lo[rows.epigraph(class)] = f64::NEG_INFINITY;
            }
        }
        (lo, hi)
    }

    /// Largest violation of the constraint and variable bounds at `x`, given `g(x)`.
    /// A violation is measured relative to `max(1, |bound|)` (IPOPT itself relaxes bounds
    /// by 1e-8 of that size), so equality rows with zero bounds count absolutely.
    pub fn max_violation(&self, x: &[f64], g: &[f64]) -> f64 {
        let (gl, gu) = self.constraint_bounds();
        let (xl, xu) = self.variable_bounds();
        let rel = |b: f64| if b.is_finite() { b.abs().max(1.0) } else { 1.0 };
        let over = |v: f64, lo: f64, hi: f64| ((lo - v) / rel(lo)).max((v - hi) / rel(hi)).max(0.0);
        let gv = g
            .iter()
            .zip(gl.iter().zip(&gu))
            .map(|(&v, (&lo, &hi))| over(v, lo, hi))
            .fold(0.0, f64::max);
        let xv = x
            .iter()
            .zip(xl.iter().zip(&xu))
            .map(|(&v, (&lo, &hi))| over(v, lo, hi))
            .fold(0.0, f64::max);
        gv.max(xv)
    }
}

/// Bound on the free softmax logits: segment durations may differ by up to e^(2·4) ≈ 3000×.
pub const LOGIT_BOUND: f64 = 4.0;
/// Box on the components of the direction vectors (they are unit vectors at feasibility).
pub const DIRECTION_BOUND: f64 = 1.1;

impl Chain {
    /// Densely sampled trajectory, one `(t, x)` list per leg in increasing time (forward
    /// arc, then backward arc; they meet at the match point when the leg is feasible).
    pub fn sample_trajectory(
        &self,
        x: &[f64],
        per_segment: usize,
        tol: &Tolerances,
    ) -> Result<Vec<crate::leg::Arc>> {
        (0..self.n_legs())
            .map(|k| {
                let lv = self.leg_vars(x, k);
                let inp = lv.input(x[self.sail_slot(k)]);
                let (mut fwd, bck) = crate::leg::sample(&self.shape, &inp, per_segment, tol)?;
                fwd.extend(bck);
                Ok(fwd)
            })
            .collect()
    }
}
