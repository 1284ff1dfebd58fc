//! The cycler NLP as an IPOPT problem (docs/nlp.md):
//!
//! ```text
//! minimise f(x) + ρ R(x)   s.t.  mc^(k) = 0, flyby equality = 0, flyby inequality ≤ 0, |d̂|² − 1 = 0,
//!                    Σ T_k ≤ T_max, variable bounds (β ≥ 0, 0 ≤ a ≤ π/2, v∞ bounds, t0 window)
//! ```
//! — with [`ChainNlp::with_stereographic_steering`] the solver sees each segment's `(a, c)`
//! through the stereographic coordinates `(p, q)`, `|p|, |q| ≤ 1.5` ([`super::steering`]);
//! the objective `f` is linear: β with a single sail, or with separate sails the
//! epigraph variable `s` (`max`), `β_out + β_in` (`sum`) or `w_out β_out + w_in β_in`
//! ([`Chain::objective_terms`]); with a proximal term `R(x) = ½ Σ_i ((x_i − x̄_i)/s_i)²` around a reference point `x̄`
//! (variable scales `s_i` from the bounds). The minimum-β problem is very flat — many
//! steering profiles and time grids give practically the same β — and IPOPT's quasi-Newton
//! iteration drifts along that manifold without terminating. The proximal term gives every
//! direction curvature ρ/s_i² (the clock angles at least κ_c with `solver.clock_weight_floor`,
//! [`proximal_weights`]); the driver ([`super::solve`]) re-centres `x̄` on each solution
//! (proximal-point iteration), so at convergence `x = x̄`, `R = 0` and the point solves the
//! pure minimum-β problem.
//!
//! Constraint values and the Jacobian come from one and the same propagation (the
//! variational one of [`Chain::jacobian_values`]), so the Jacobian is the exact derivative of
//! the discretised constraints IPOPT sees; values and Jacobian are cached per `x` (IPOPT
//! asks for the Jacobian at the point whose constraints it has just evaluated). The Hessian
//! is the Hessian of the Lagrangian (with the proximal term's diagonal added), exact
//! ([`ChainHessian`], [`with_exact_hessian`](ChainNlp::with_exact_hessian)) or by coloured
//! finite differences ([`ColouredHessian`],
//! [`with_difference_hessian`](ChainNlp::with_difference_hessian)), otherwise IPOPT's
//! limited-memory quasi-Newton approximation.

use super::hessian::ColouredHessian;
use super::ipopt::NlpProblem;
use super::steering::{SegmentMap, StereographicCoordinates, DISK_BOUND};
use crate::chain::hessian::ChainHessian;
use crate::chain::Chain;
use crate::leg::LegJacobian;

/// IPOPT adapter of a [`Chain`] with a starting point.
pub struct ChainNlp<'a> {
    chain: &'a Chain,
    centre: Vec<f64>,
    scale: Vec<f64>,
    /// Proximal weight; per variable `ρ_i ≥ ρ` ([`proximal_weights`]).
    rho: f64,
    rho_i: Vec<f64>,
    start: Vec<f64>,
    work: Vec<LegJacobian>,
    structure_len: usize,
    cache: Option<Evaluation>,
    hessian: Option<LagrangianHessian>,
    hessian_evaluations: usize,
    multipliers: Option<Multipliers>,
    /// With stereographic steering coordinates: the map from the solver's `y` to the chain's `x`
    /// (`start`, `centre` and every point the solver sees are then `y`).
    stereographic: Option<StereographicCoordinates>,
    /// With stereographic coordinates: the chain's Hessian values at its point (a buffer
    /// reused across evaluations).
    chain_hessian: Vec<f64>,
    /// Number of constraint evaluations that failed (e.g. singular frame, integrator failure).
    pub failed_evaluations: usize,
}

/// The multipliers of a solution: constraints `λ` and variable bounds `z_L`, `z_U`.
#[derive(Debug, Clone, PartialEq)]
pub struct Multipliers {
    /// `λ`, one per constraint row.
    pub constraints: Vec<f64>,
    /// `z_L ≥ 0`, one per variable.
    pub lower: Vec<f64>,
    /// `z_U ≥ 0`, one per variable.
    pub upper: Vec<f64>,
}

impl Multipliers {
    /// The multipliers of a solve's final point.
    pub fn of(s: &super::ipopt::IpoptSolution) -> Self {
        Self {
            constraints: s.mult_g.clone(),
            lower: s.mult_x_lower.clone(),
            upper: s.mult_x_upper.clone(),
        }
    }
}

/// Constraints and Jacobian values at one point.
struct Evaluation {
    /// The solver's point.
    x: Vec<f64>,
    g: Vec<f64>,
    /// `∂g/∂x` in the solver's coordinates.
    jac: Vec<f64>,
    /// With stereographic coordinates: the chain's point, its Jacobian and the map's derivatives.
    chain: Option<(Vec<f64>, Vec<f64>, Vec<SegmentMap>)>,
}

impl<'a> ChainNlp<'a> {
    /// A problem starting at `start`, with proximal weight `rho` around `centre` and the
    /// clock angles' weight at least `clock_floor` ([`proximal_weights`]).
    pub fn with_centre(
        chain: &'a Chain,
        start: Vec<f64>,
        centre: Vec<f64>,
        rho: f64,
        clock_floor: f64,
    ) -> Self {
        let structure_len = chain.jacobian_structure().len();
        let scale = variable_scales(chain);
        let rho_i = proximal_weights(chain, &scale, rho, clock_floor);
        Self {
            chain,
            centre,
            scale,
            rho,
            rho_i,
            start,
            work: Vec::new(),
            structure_len,
            cache: None,
            hessian: None,
            hessian_evaluations: 0,
            multipliers: None,
            stereographic: None,
            chain_hessian: Vec::new(),
            failed_evaluations: 0,
        }
    }

    /// Let the solver work in the stereographic steering coordinates `(p, q)` of every segment
    /// ([`super::steering`]); the start and centre given in angles are mapped to them, and
    /// the solver's points map back with [`Self::chain_point`]. Call before the Hessian
    /// builders (their structure is the chain's either way).
    pub fn with_stereographic_steering(mut self) -> Self {
        let tc = StereographicCoordinates::new(self.chain);
        self.start = tc.to_stereographic(&self.start);
        self.centre = tc.to_stereographic(&self.centre);
        self.stereographic = Some(tc);
        self
    }

    /// The chain's point (cone and clock angles) of a point of the solver.
    pub fn chain_point(&self, y: &[f64]) -> Vec<f64> {
        match &self.stereographic {
            Some(tc) => tc.to_chain(y),
            None => y.to_vec(),
        }
    }

    /// Give IPOPT the coloured finite-difference Hessian of the Lagrangian
    /// ([`ColouredHessian`]), its Jacobian differences propagated with integrator tolerance
    /// `tol`, instead of its quasi-Newton approximation.
    pub fn with_difference_hessian(mut self, tol: f64) -> Self {
        let h = ColouredHessian::new(self.chain, &self.scale, tol);
        self.hessian = Some(LagrangianHessian::Coloured(Box::new(h)));
        self
    }

    /// Give IPOPT the exact Hessian of the Lagrangian ([`ChainHessian`]), its second-order
    /// leg pass propagated with integrator tolerance `tol`.
    pub fn with_exact_hessian(mut self, tol: f64) -> Self {
        self.hessian = Some(LagrangianHessian::Exact(Box::new(ChainHessian::new(
            self.chain, tol,
        ))));
        self
    }

    /// Start the solver's multipliers from `multipliers` (those of the solution the starting
    /// point comes from) instead of its own estimate; used with the option
    /// `warm_start_init_point = yes`.
    pub fn with_multipliers(mut self, multipliers: Multipliers) -> Self {
        self.multipliers = Some(multipliers);
        self
    }

    /// Number of Hessian evaluations IPOPT asked for (0 without an exact Hessian).
    pub fn hessian_evaluations(&self) -> usize {
        self.hessian_evaluations
    }

    /// The proximal term `P(x) = ½ Σ_i ρ_i ((x_i − x̄_i)/s_i)²`; adds `∇P` into `grad` when
    /// given. Summed as `ρ Σ_i ½ d_i² + Σ_i (ρ_i − ρ) ½ d_i²`, so that without a clock floor
    /// (every `ρ_i = ρ`) it is bit for bit the plain `ρ R(x)`.
    fn proximal(&self, x: &[f64], grad: Option<&mut [f64]>) -> f64 {
        let (mut r, mut extra) = (0.0, 0.0);
        let mut grad = grad;
        for i in 0..x.len() {
            let d = (x[i] - self.centre[i]) / self.scale[i];
            r += 0.5 * d * d;
            extra += (self.rho_i[i] - self.rho) * 0.5 * d * d;
            if let Some(g) = grad.as_deref_mut() {
                g[i] += self.rho_i[i] * d / self.scale[i];
            }
        }
        self.rho * r + extra
    }

    /// The stationarity residual the proximal term leaves in the KKT conditions of the pure
    /// problem at `x`, `‖∇P(x)‖_∞ = max_i ρ_i |x_i − x̄_i| / s_i²`.
    pub fn proximal_residual(&self, x: &[f64]) -> f64 {
        (0..x.len())
            .map(|i| {
                self.rho_i[i] * (x[i] - self.centre[i]).abs() / (self.scale[i] * self.scale[i])
            })
            .fold(0.0, f64::max)
    }

    /// Evaluate (or reuse) constraints and Jacobian at `x`.
    fn evaluate(&mut self, x: &[f64]) -> Option<&Evaluation> {
        if self.cache.as_ref().is_none_or(|e| e.x != x) {
            let mut jac = vec![0.0; self.structure_len];
            // the chain's point: a copy only with stereographic coordinates
            let xc = self.stereographic.as_ref().map(|tc| tc.to_chain(x));
            match self
                .chain
                .jacobian_values(xc.as_deref().unwrap_or(x), &mut jac, &mut self.work)
            {
                Ok(g) => {
                    let chain = xc.zip(self.stereographic.as_ref()).map(|(xc, tc)| {
                        let maps = tc.maps(x);
                        let mut jac_y = vec![0.0; jac.len()];
                        tc.jacobian(&maps, &jac, &mut jac_y);
                        let jac_x = std::mem::replace(&mut jac, jac_y);
                        (xc, jac_x, maps)
                    });
                    self.cache = Some(Evaluation {
                        x: x.to_vec(),
                        g,
                        jac,
                        chain,
                    })
                }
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
    /// The chain's bounds, except that the direction `d̂` of an excess velocity whose speed
    /// is fixed at zero (an instantaneous stop-over) is fixed at its starting value: it has
    /// no effect on any constraint but the normalisation, so it would be an exactly flat
    /// direction of the problem, which the quasi-Newton iteration cannot settle.
    fn bounds(&self, x_l: &mut [f64], x_u: &mut [f64]) {
        let (lo, hi) = self.chain.variable_bounds();
        x_l.copy_from_slice(&lo);
        x_u.copy_from_slice(&hi);
        if let Some(tc) = &self.stereographic {
            for i in (0..x_l.len()).filter(|&i| tc.is_steering(i)) {
                x_l[i] = -DISK_BOUND;
                x_u[i] = DISK_BOUND;
            }
        }
        let l = self.chain.layout();
        for k in 0..self.chain.n_legs() {
            for s in [l.v_out(k), l.v_in(k + 1)] {
                if hi[s] <= 0.0 {
                    let n = (1..4)
                        .map(|d| self.start[s + d].powi(2))
                        .sum::<f64>()
                        .sqrt();
                    for d in 1..4 {
                        let v = if n > 1e-12 {
                            self.start[s + d] / n
                        } else {
                            [1.0, 0.0, 0.0][d - 1]
                        };
                        x_l[s + d] = v;
                        x_u[s + d] = v;
                    }
                }
            }
        }
    }
    fn constraint_bounds(&self, g_l: &mut [f64], g_u: &mut [f64]) {
        let (lo, hi) = self.chain.constraint_bounds();
        g_l.copy_from_slice(&lo);
        g_u.copy_from_slice(&hi);
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.start);
        let (mut lo, mut hi) = (vec![0.0; x.len()], vec![0.0; x.len()]);
        self.bounds(&mut lo, &mut hi);
        for ((v, a), b) in x.iter_mut().zip(&lo).zip(&hi) {
            if a == b {
                *v = *a;
            }
        }
    }
    fn initial_multipliers(
        &self,
        mult_g: &mut [f64],
        mult_x_lower: &mut [f64],
        mult_x_upper: &mut [f64],
    ) -> bool {
        match &self.multipliers {
            Some(m)
                if m.constraints.len() == mult_g.len() && m.lower.len() == mult_x_lower.len() =>
            {
                mult_g.copy_from_slice(&m.constraints);
                mult_x_lower.copy_from_slice(&m.lower);
                mult_x_upper.copy_from_slice(&m.upper);
                true
            }
            _ => false,
        }
    }
    fn objective(&mut self, x: &[f64]) -> Option<f64> {
        Some(self.chain.objective(x) + self.proximal(x, None))
    }
    fn objective_grad(&mut self, x: &[f64], grad: &mut [f64]) -> bool {
        grad.fill(0.0);
        self.proximal(x, Some(grad));
        for (s, c) in self.chain.objective_terms() {
            grad[s] += c;
        }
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
    fn hessian_structure(&self) -> Option<Vec<(usize, usize)>> {
        self.hessian.as_ref().map(|h| h.structure().to_vec())
    }
    /// `σ diag(ρ_i / s_i²) (the proximal term; the objective is linear) + Σ_r λ_r ∇²g_r`.
    fn hessian_values(
        &mut self,
        x: &[f64],
        obj_factor: f64,
        lambda: &[f64],
        vals: &mut [f64],
    ) -> bool {
        if self.hessian.is_none() {
            return false;
        }
        self.hessian_evaluations += 1;
        // with stereographic coordinates the chain's Hessian at its point, carried over by the
        // chain rule (the map's curvature weighted by λᵀ ∂g/∂(a, c) at the same point)
        if self.stereographic.is_some() && self.evaluate(x).is_none() {
            return false;
        }
        // (the cache holds a chain point only with stereographic coordinates)
        let chain_point = self.cache.as_ref().and_then(|e| e.chain.as_ref());
        if chain_point.is_some() {
            self.chain_hessian.clear();
            self.chain_hessian.resize(vals.len(), 0.0);
        }
        let (point, out) = match chain_point {
            Some((xc, _, _)) => (xc.as_slice(), self.chain_hessian.as_mut_slice()),
            None => (x, &mut *vals),
        };
        let evaluated = match self.hessian.as_mut().expect("checked above") {
            LagrangianHessian::Coloured(h) => h.values_into(point, lambda, &mut self.work, out),
            LagrangianHessian::Exact(h) => h.values_into(point, lambda, out),
        };
        if evaluated.is_err() {
            self.failed_evaluations += 1;
            return false;
        }
        if let (Some(tc), Some((_, jac_x, maps))) = (&self.stereographic, chain_point) {
            tc.hessian(maps, jac_x, lambda, &self.chain_hessian, vals);
        }
        self.add_proximal_diagonal(obj_factor, vals)
    }
}

impl ChainNlp<'_> {
    /// Add the proximal term's diagonal `σ ρ_i / s_i²` to Hessian values (the objective
    /// itself is linear).
    fn add_proximal_diagonal(&self, obj_factor: f64, vals: &mut [f64]) -> bool {
        let Some(h) = self.hessian.as_ref() else {
            return false;
        };
        // the proximal term's diagonal σ ρ_i / s_i² (the objective itself is linear)
        for (v, &(i, j)) in vals.iter_mut().zip(h.structure()) {
            if i == j {
                *v += obj_factor * self.rho_i[i] / (self.scale[i] * self.scale[i]);
            }
        }
        true
    }
}

/// The second-order information of a Newton solve.
enum LagrangianHessian {
    Coloured(Box<ColouredHessian>),
    Exact(Box<ChainHessian>),
}

impl LagrangianHessian {
    /// Lower-triangle structure (the same for both: [`Chain::hessian_structure`]).
    fn structure(&self) -> &[(usize, usize)] {
        match self {
            Self::Coloured(h) => h.structure(),
            Self::Exact(h) => h.structure(),
        }
    }
}

/// Proximal weight per variable, `ρ_i = ρ` (curvature `ρ/s_i²` with the scales of
/// [`variable_scales`]), except along the clock angles `c_{k,i}` (scale 1 rad), where the
/// curvature is at least `clock_floor` (κ_c, `solver.clock_weight_floor`, default 0):
/// `ρ_c = max(ρ, κ_c s_c²)`.
///
/// Why the clock: the acceleration's dependence on the clock angle is
/// `∂a/∂c ∝ β cos²a sin a / r²`, which vanishes at either cone bound (edge-on `a = π/2`: no
/// thrust; `a = 0`: purely radial thrust) and is weak near them and on short segments, so in
/// the Newton mode (ρ/s_c² ≈ 1e-9) a Newton step can move a clock by thousands of radians
/// (clock angles of 10⁵° in the stop-over cells of the 32-trial simple grid) and the round
/// wanders. A floor gives every clock a curvature of its own; at a fixed point of the
/// proximal iteration (`x = x̄`) the term and its gradient vanish, so the fixed point is still
/// a KKT point of the pure minimum-β problem — but each round moves the clocks less, so the
/// stop test (β settled over a round) can pass before the minimum, which is why
/// [`super::solve::solve_from`] lifts the floor once the floored iteration has settled
/// (benches/NLP.md: kept to the end, the floor 1e-4 let Earth self-cycler trials stop
/// 0.4–0.8 % above the minimum; a floor only on the clocks of cones within 0.05 rad of a
/// bound did not settle the stop-over cell a6_b0).
pub fn proximal_weights(chain: &Chain, scale: &[f64], rho: f64, clock_floor: f64) -> Vec<f64> {
    let mut w = vec![rho; scale.len()];
    let l = chain.layout();
    for k in 0..chain.n_legs() {
        for i in 0..chain.shape.n_seg {
            let c = l.clock(k, i);
            w[c] = rho.max(clock_floor * scale[c] * scale[c]);
        }
    }
    w
}

/// Typical magnitude of each variable: every β (and the epigraph variable) 0.01, angles and
/// logits 1 rad, durations and t0 T_max/N, excess speeds 0.03 VU (≈ 1 km/s), directions 1.
pub fn variable_scales(chain: &Chain) -> Vec<f64> {
    let l = chain.layout();
    let mut s = vec![1.0; l.len()];
    for b in l.sail_slots().into_iter().chain(l.epigraph()) {
        s[b] = 0.01;
    }
    let t = chain.t_max / chain.n_legs() as f64;
    s[l.t0()] = t;
    for k in 0..chain.n_legs() {
        s[l.duration(k)] = t;
        s[l.v_out(k)] = 0.03;
        s[l.v_in(k + 1)] = 0.03;
    }
    s
}
