//! The problem file of `sailcycler solve` (TOML), its validation and its resolution into a
//! non-dimensional [`Chain`].
//!
//! ```toml
//! system   = "simple"                   # simple | solar | solar-jpl | solar-jpl-long | altaira
//! sequence = ["Earth", "Mars", "Earth"] # encounters P_0 … P_N (N ≥ 1 legs)
//! n_seg    = 10                         # ZOH segments per leg (≥ 1)
//! cut      = 0.5                        # α_cut ∈ [0, 1]
//! t_max    = { synodic_periods = 2 }    # or { days = 730 } or { orbital_periods = 1 }
//! t0_window_days = [0.0, 780.0]         # optional; default [0, one synodic/orbital period]
//! # or, for a system with a calendar: t0_window = ["2030-01-01", "2031-12-31"]  (TDB dates)
//! r_p_min  = { rule = "radius_factor", factor = 1.1 }   # or { rule = "altitude", altitude_km = 200 }
//!
//! [vinf.Earth]                          # per-planet excess-speed bounds [km/s]
//! lower_km_s = 0.0
//! upper_km_s = 0.0                      # omit for no upper bound
//!
//! [sails]                               # optional; default: one sail for every leg
//! mode = "per_class"                    # single | per_class (outbound: legs departing P_0)
//! objective = "max"                     # max | sum | { weighted = [w_out, w_in] } (per_class)
//!
//! [closure]                             # optional; default: an open chain
//! mode = "periodic"                     # open | periodic (sequence A, …, A)
//! synodic_periods = 2                   # cycle k S; default: t_max's whole synodic periods
//!
//! [guess]                               # initial guess and multi-start
//! seed = 1
//! trials = 4                            # seeded trials; the best validated one wins
//! beta = 0.05
//! warm_start = "default"                # default | ballistic | mit | path of a solution file
//! # screen = { iterations = 100, keep = 2 }  # optional: solve only the 2 trials lowest after 100 iterations
//!
//! [solver]                              # IPOPT options
//! tol = 1e-6
//! max_iter = 1500
//! print_level = 0
//! steering_variables = "stereographic"  # or "angles" (the cone and clock themselves)
//!
//! [integrator]
//! tol = 1e-12                           # NLP evaluations
//! validation_tol = 1e-13                # independent re-propagation
//! feasibility_tol = 1e-8                # max violation for "feasible" (1e-8 AU ≈ 1.5 km)
//! ```

use crate::chain::flyby::{FlybyBody, PeriapsisRule};
use crate::chain::{Chain, ClassObjective, Closure, Sails, SpeedBounds};
use crate::error::{Error, Result};
use crate::leg::LegShape;
use crate::propagate::Tolerances;
use crate::system::{Planet, StarSystem};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// Maximum total flight time: `t_max = { days = 730 }`, `{ synodic_periods = 2 }` or
/// `{ orbital_periods = 1 }` (exactly one).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeSpec {
    /// In days.
    Days(f64),
    /// In synodic periods of the first two distinct planets of the sequence.
    SynodicPeriods(f64),
    /// In orbital periods of the first planet of the sequence.
    OrbitalPeriods(f64),
}

impl TimeSpec {
    /// The problem-file field, e.g. `t_max.days`.
    pub fn field(&self) -> &'static str {
        match self {
            TimeSpec::Days(_) => "t_max.days",
            TimeSpec::SynodicPeriods(_) => "t_max.synodic_periods",
            TimeSpec::OrbitalPeriods(_) => "t_max.orbital_periods",
        }
    }

    /// The number (days or periods).
    pub fn value(&self) -> f64 {
        match *self {
            TimeSpec::Days(v) | TimeSpec::SynodicPeriods(v) | TimeSpec::OrbitalPeriods(v) => v,
        }
    }
}

impl std::fmt::Display for TimeSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let key = self.field().trim_start_matches("t_max.");
        write!(f, "{{ {key} = {} }}", self.value())
    }
}

/// `t_max` as it stands in the file: a table of at most one of three fields (an empty or
/// absent table: no T_max, which a study template leaves to its cells). Serialised in this
/// form too, so the recorded configurations and the cell fingerprints keep their text.
mod t_max_table {
    use super::TimeSpec;
    use serde::{de::Error as _, Deserialize, Deserializer, Serialize, Serializer};

    #[derive(Default, Serialize, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Table {
        days: Option<f64>,
        synodic_periods: Option<f64>,
        orbital_periods: Option<f64>,
    }

    pub fn serialize<S: Serializer>(t: &Option<TimeSpec>, s: S) -> Result<S::Ok, S::Error> {
        let mut table = Table::default();
        match *t {
            Some(TimeSpec::Days(v)) => table.days = Some(v),
            Some(TimeSpec::SynodicPeriods(v)) => table.synodic_periods = Some(v),
            Some(TimeSpec::OrbitalPeriods(v)) => table.orbital_periods = Some(v),
            None => {}
        }
        table.serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<TimeSpec>, D::Error> {
        let t = Table::deserialize(d)?;
        match (t.days, t.synodic_periods, t.orbital_periods) {
            (None, None, None) => Ok(None),
            (Some(v), None, None) => Ok(Some(TimeSpec::Days(v))),
            (None, Some(v), None) => Ok(Some(TimeSpec::SynodicPeriods(v))),
            (None, None, Some(v)) => Ok(Some(TimeSpec::OrbitalPeriods(v))),
            (d, s, o) => {
                let set: Vec<String> =
                    [("days", d), ("synodic_periods", s), ("orbital_periods", o)]
                        .iter()
                        .filter_map(|(k, v)| v.map(|v| format!("{k} = {v}")))
                        .collect();
                Err(D::Error::custom(format!(
                    "`t_max` = {{ {} }}: allowed exactly one of days, synodic_periods, \
                     orbital_periods",
                    set.join(", ")
                )))
            }
        }
    }
}

/// Excess-speed bounds of one planet [km/s].
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VinfBounds {
    /// Lower bound [km/s] (default 0).
    #[serde(default)]
    pub lower_km_s: f64,
    /// Upper bound [km/s] (default: none).
    pub upper_km_s: Option<f64>,
}

/// How many sails: one for every leg, or one per leg class (docs/chain.md#separate-sails).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SailMode {
    /// One β for every leg (the historical problem).
    #[default]
    Single,
    /// One β for the outbound legs (departing the first planet) and one for the others.
    PerClass,
}

/// `[sails]` of the problem file.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SailsConfig {
    /// `single` (default) or `per_class`.
    #[serde(default)]
    pub mode: SailMode,
    /// The objective of `per_class`: `max` (default), `sum` or `{ weighted = [w_out, w_in] }`;
    /// not allowed with `single` (whose objective is its one β).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub objective: Option<ClassObjective>,
}

impl SailsConfig {
    /// The default: one sail, no objective given (left out of the written configuration,
    /// so single-sail problem files and results are unchanged).
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }

    /// What a study minimises, for labels: `β` with one sail, otherwise the objective of the
    /// two sails (`max(β_out, β_in)`, `β_out + β_in`, `w_out β_out + w_in β_in`).
    pub fn objective_label(&self) -> &'static str {
        match (self.mode, self.objective) {
            (SailMode::Single, _) => "β",
            (SailMode::PerClass, None | Some(ClassObjective::Max)) => "max(β_out, β_in)",
            (SailMode::PerClass, Some(ClassObjective::Sum)) => "β_out + β_in",
            (SailMode::PerClass, Some(ClassObjective::Weighted(_))) => "w_out β_out + w_in β_in",
        }
    }

    /// The resolved sails, every field checked: weights finite and > 0, no objective with a
    /// single sail.
    pub fn resolve(&self) -> Result<Sails> {
        match (self.mode, self.objective) {
            (SailMode::Single, None) => Ok(Sails::Single),
            (SailMode::Single, Some(o)) => Err(Error::invalid(
                "sails.objective",
                o.name(),
                "no objective with mode = \"single\" (its objective is the one β); \
                 set mode = \"per_class\"",
            )),
            (SailMode::PerClass, o) => {
                let o = o.unwrap_or(ClassObjective::Max);
                if let ClassObjective::Weighted(w) = o {
                    for (i, w) in w.iter().enumerate() {
                        if !(w.is_finite() && *w > 0.0 && *w <= MAX_WEIGHT) {
                            return Err(Error::invalid(
                                format!("sails.objective.weighted[{i}]"),
                                w,
                                format!("a finite weight, 0 < w ≤ {MAX_WEIGHT:e}"),
                            ));
                        }
                    }
                }
                Ok(Sails::PerClass(o))
            }
        }
    }
}

/// Open chain or periodic closure (docs/chain.md#periodic-closure).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ClosureMode {
    /// The first departure and the last arrival are free (the historical problem).
    #[default]
    Open,
    /// The chain closes into a repeating cycler after k synodic periods.
    Periodic,
}

/// `[closure]` of the problem file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClosureConfig {
    /// `open` (default) or `periodic`.
    #[serde(default)]
    pub mode: ClosureMode,
    /// k, the cycle in synodic periods of the first two distinct planets; default: `t_max`
    /// when it is a whole number of synodic periods.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub synodic_periods: Option<u32>,
}

impl ClosureConfig {
    /// The default: an open chain (left out of the written configuration).
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }
}

/// Largest number of synodic periods of a periodic closure.
pub const MAX_CLOSURE_PERIODS: u32 = 1000;

/// Check that the integer setting `field` lies in `[lo, hi]`; the error names the field, the
/// value and the range.
pub(crate) fn count(field: &str, v: u64, lo: u64, hi: u64) -> Result<()> {
    if (lo..=hi).contains(&v) {
        Ok(())
    } else {
        Err(Error::invalid(
            field,
            v,
            format!("an integer in [{lo}, {hi}]"),
        ))
    }
}

/// Check that the setting `field` is a finite number in `[lo, hi]`; the error names the
/// field, the value and `allowed`.
fn range(field: &str, v: f64, lo: f64, hi: f64, allowed: &str) -> Result<()> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(Error::invalid(field, v, allowed))
    }
}

/// Largest weight of the weighted objective of separate sails.
pub const MAX_WEIGHT: f64 = 1e6;

/// Where the starting point of a solve comes from (`guess.warm_start`, `--warm-start`;
/// written and read as its name or the file's path).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum WarmStart {
    /// The seeded default guess (`guess` section of the problem).
    #[default]
    Default,
    /// A ballistic Aldrin-type chain (alternating A, B, …, A chains), sail edge-on.
    Ballistic,
    /// The multi-impulse (MIT) optimum of the same chain, impulses mapped to steering.
    Mit,
    /// The decision vector of an earlier `solution.json` or study cell file.
    File(PathBuf),
}

impl std::str::FromStr for WarmStart {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Ok(match s {
            "default" => WarmStart::Default,
            "ballistic" => WarmStart::Ballistic,
            "mit" => WarmStart::Mit,
            "" => {
                return Err(Error::invalid(
                    "guess.warm_start (--warm-start)",
                    "\"\"",
                    "default | ballistic | mit | path of a solution file",
                ))
            }
            path => WarmStart::File(PathBuf::from(path)),
        })
    }
}

impl TryFrom<String> for WarmStart {
    type Error = Error;
    fn try_from(s: String) -> Result<Self> {
        s.parse()
    }
}

impl From<WarmStart> for String {
    fn from(w: WarmStart) -> Self {
        w.to_string()
    }
}

impl std::fmt::Display for WarmStart {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            WarmStart::Default => f.write_str("default"),
            WarmStart::Ballistic => f.write_str("ballistic"),
            WarmStart::Mit => f.write_str("mit"),
            WarmStart::File(p) => write!(f, "{}", p.display()),
        }
    }
}

/// Screening of a cell's trials (`screen = { iterations, keep }` in `[guess]` or `[study]`):
/// every trial first runs one minimum-β round cut at `iterations` IPOPT iterations, from its
/// own start; only the first `keep` trials in [`crate::nlp::multistart::screening_rank`] order (validated-feasible
/// screens by β, then the others by violation) are then solved in full, **from their
/// original starts**, so a kept trial's outcome is exactly the one it has without
/// screening. A kept trial whose screening solve ended before the cap (IPOPT stopped for a
/// reason of its own) takes that solve over as its first round instead of repeating it — the
/// same IPOPT run, only its cap differs ([`crate::nlp::solve::solve_from_round`]; the round is
/// marked `from_screen` in the trial's history). The others keep their screening outcome
/// (stop reason [`crate::nlp::solve::StopReason::Screened`]). Measured (with the earlier order by β alone) on the relaxed
/// 7-pair Earth–Mars cells with 8 fresh trials and 100 iterations (benches/NLP.md): in the
/// simple model the two lowest screened β were the two lowest final β (keep 2: same best β
/// for ~1/6 of the trial time); in the solar model the best trial ranked 4th after screening
/// (keep 2: best β 21 % higher; keep 4: same best β for ~3/4 of the time). Off by default.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Screening {
    /// IPOPT iteration budget of a trial's screening solve (one round).
    pub iterations: u32,
    /// Trials solved in full after the screening.
    pub keep: usize,
}

impl Screening {
    /// Check the ranges (`field` names the table in the error).
    pub fn validate(&self, field: &str) -> Result<()> {
        count(
            &format!("{field}.iterations"),
            self.iterations.into(),
            1,
            100_000,
        )?;
        count(
            &format!("{field}.keep"),
            self.keep as u64,
            1,
            MAX_TRIALS as u64,
        )
    }

    /// The problem of a screening solve: `cfg` with one proximal round of at most
    /// `iterations` IPOPT iterations.
    pub fn problem(&self, cfg: &ProblemConfig) -> ProblemConfig {
        let mut p = cfg.clone();
        p.solver.max_iter = self.iterations;
        p.solver.round_max_iter = self.iterations;
        p.solver.proximal_rounds = 1;
        p
    }
}

/// Initial guess and multi-start settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GuessConfig {
    /// Seed of the random parts of the guess.
    pub seed: u64,
    /// Number of seeded trials.
    pub trials: usize,
    /// Nominal β of the guess.
    pub beta: f64,
    /// Cone angle of the guess \[rad\].
    pub cone: f64,
    /// Starting point of trial 0 (the others perturb it): `default` (seeded default
    /// guesses for every trial), `ballistic`, `mit` or the path of a solution file; see
    /// `sailcycler solve --help` and `docs/seeds.md`. `sailcycler solve --warm-start`
    /// overrides it.
    pub warm_start: WarmStart,
    /// Screen the trials before solving them (`screen = { iterations = 100, keep = 2 }`;
    /// absent: solve every trial): [`Screening`].
    pub screen: Option<Screening>,
}

impl Default for GuessConfig {
    fn default() -> Self {
        Self {
            seed: 1,
            trials: 4,
            beta: 0.05,
            cone: 0.6,
            warm_start: WarmStart::Default,
            screen: None,
        }
    }
}

impl GuessConfig {
    /// The ranges of `[guess]`: the number of trials, `0 ≤ beta ≤ beta_max`, the cone
    /// angle and the screening.
    pub fn validate(&self, beta_max: f64) -> Result<()> {
        let g = self;
        count("guess.trials", g.trials as u64, 1, MAX_TRIALS as u64)?;
        range(
            "guess.beta",
            g.beta,
            0.0,
            beta_max,
            &format!(
                "0 ≤ guess.beta ≤ beta_max = {} (guess.beta defaults to 0.05: set it with a \
                 smaller beta_max)",
                beta_max
            ),
        )?;
        range(
            "guess.cone",
            g.cone,
            0.0,
            std::f64::consts::FRAC_PI_2,
            "0 ≤ cone ≤ π/2 rad",
        )?;
        if let Some(s) = &g.screen {
            s.validate("guess.screen")?;
        }
        Ok(())
    }
}

/// IPOPT settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SolverConfig {
    /// Convergence tolerance (IPOPT's scaled KKT error).
    pub tol: f64,
    /// IPOPT's `acceptable_tol`: a solve stops as "acceptable" after `acceptable_iter`
    /// consecutive iterates below it (with the constraint violation below `constr_viol_tol`).
    pub acceptable_tol: f64,
    /// IPOPT's `acceptable_iter`.
    pub acceptable_iter: u32,
    /// IPOPT's `acceptable_constr_viol_tol` (non-dimensional).
    pub acceptable_constr_viol_tol: f64,
    /// IPOPT's `acceptable_obj_change_tol`: relative change of the objective between
    /// iterates below which the minimum-β iteration counts as stagnated.
    pub acceptable_obj_change_tol: f64,
    /// Constraint violation tolerance.
    pub constr_viol_tol: f64,
    /// Maximum iterations.
    pub max_iter: u32,
    /// IPOPT print level (0 = silent).
    pub print_level: i32,
    /// Maximum CPU time per solve \[s\].
    pub max_cpu_time: f64,
    /// `nlp_scaling_method` (gradient-based | none).
    pub scaling: String,
    /// `limited_memory_max_history` of the quasi-Newton Hessian.
    pub lbfgs_history: u32,
    /// `mu_strategy` (monotone | adaptive).
    pub mu_strategy: String,
    /// Initial weight ρ₀ of the proximal term (see `nlp::problem` and `docs/nlp.md`);
    /// unset: 1e-9 with the exact or finite-difference Hessian (Newton steps need no proximal term
    /// but a trace of curvature in exactly flat directions), 1e-2 with the quasi-Newton one.
    pub proximal_weight: Option<f64>,
    /// Smallest weight ρ_min: the minimum-β stop test is only checked on a round solved
    /// with ρ ≤ ρ_min, where the proximal term no longer holds β back; unset: 1e-9 with
    /// the exact or finite-difference Hessian, 1e-4 with the quasi-Newton one.
    pub proximal_weight_min: Option<f64>,
    /// Factor γ > 1 by which ρ shrinks after a successful round (and grows after a failed one).
    pub proximal_weight_factor: f64,
    /// Least curvature κ_c of the proximal term along every clock angle \[1/rad²\] while
    /// the iteration has not yet settled: the clock's weight is `max(ρ, κ_c s_c²)`
    /// (`nlp::problem::proximal_weights`); once the stop test holds the floor is lifted and
    /// the rounds go on without it, so only an unfloored round passes the stop test
    /// (`nlp::solve::solve_from`). 0, the default, never sets it. For chains whose Newton
    /// rounds wander along the clock angles — a clock acts through `β cos²a sin a / r²`, weak
    /// near either cone bound, and with ρ ≈ 1e-9 a Newton step can move it by thousands of
    /// radians — 1e-4 reaches a settled point in a few rounds (docs/nlp.md, benches/NLP.md).
    pub clock_weight_floor: f64,
    /// The steering variables the solver works with: the chain's cone and clock angles, or
    /// the stereographic coordinates `(p, q) = tan(a/2) (sin c, cos c)` in the box
    /// `|p|, |q| ≤ 1.5` (`nlp::steering`, docs/nlp.md#stereographic-steering-coordinates),
    /// which have no polar point at the face-on cone and no periodic direction — the default:
    /// in angles a face-on segment is a KKT point at any clock, and such points were found
    /// above true minima. Results are reported in angles either way.
    pub steering_variables: SteeringVariables,
    /// Maximum number of proximal-point rounds; stopping on this cap is reported as
    /// *not converged* (`stop = "round_cap"`).
    pub proximal_rounds: u32,
    /// Relative change of β over a round at ρ ≤ ρ_min below which the minimum-β
    /// iteration has converged.
    pub proximal_beta_tol: f64,
    /// IPOPT iteration limit of the proximal rounds after the first (which uses
    /// `max_iter`): a round that cannot settle at its weight is cut short and the weight
    /// raised instead.
    pub round_max_iter: u32,
    /// Largest extrapolation θ_max of the accelerated proximal rounds at ρ_min (the next
    /// anchor is `x + θ (x − x_prev)`); 0 switches the acceleration off.
    pub proximal_extrapolation: f64,
    /// Second-order information IPOPT uses: the exact Hessian of the Lagrangian from
    /// second-order leg sensitivities (`chain::hessian`), the same by coloured central
    /// differences of the analytic Jacobian (`nlp::hessian`), or IPOPT's limited-memory
    /// quasi-Newton approximation.
    pub hessian: HessianMode,
    /// With an exact or finite-difference Hessian: integrator tolerance of its propagations
    /// (the second-order pass, or the Jacobians differenced); the Newton steps need far less
    /// accuracy than the constraints, and tighter than `integrator.tol` is never used.
    pub hessian_tol: f64,
    /// The interior-point solver: Debian's Ipopt (default) or the pure-Rust ripopt (needs
    /// the cargo feature `ripopt`).
    pub backend: Backend,
    /// Start each proximal round after the first from the multipliers of the solve that
    /// produced its centre (primal-dual warm start) instead of the solver's own estimate.
    /// Off by default: a warm-started round at a KKT point stops at once, so the confirming
    /// re-solve of the stop test becomes weaker than a cold re-solve, which found lower
    /// minima on 2 of the 4 problems measured (benches/NLP.md).
    pub warm_multipliers: bool,
}

/// The steering coordinates of the NLP (see [`SolverConfig::steering_variables`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SteeringVariables {
    /// Cone and clock angles `(a, c)`, the chain's own variables. A face-on segment sits on
    /// the bound `a = 0`, where its clock has no effect and `∂g/∂a` flips sign with the
    /// opposite clock: a KKT point there with a positive bound multiplier is not a minimum
    /// (tilting towards the opposite clock lowers the Lagrangian), yet passes the stop test.
    Angles,
    /// `(p, q) = tan(a/2) (sin c, cos c)` in the box `|p|, |q| ≤ 1.5` (the unit circle is the
    /// edge-on sail; the box's parts beyond it are mirrored sail normals); the default.
    #[default]
    Stereographic,
}

/// The interior-point solver of the NLP rounds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Backend {
    /// The system Ipopt (C interface, MUMPS).
    #[default]
    Ipopt,
    /// ripopt, a pure-Rust primal-dual interior-point solver (cargo feature `ripopt`).
    Ripopt,
}

impl Backend {
    /// `Ok` if this binary contains the backend: ripopt only with the cargo feature `ripopt`.
    pub fn ensure_built(self) -> Result<()> {
        if self == Backend::Ripopt && !cfg!(feature = "ripopt") {
            return Err(Error::invalid(
                "solver.backend",
                "\"ripopt\"",
                "\"ipopt\" (this binary was built without the cargo feature `ripopt`)",
            ));
        }
        Ok(())
    }
}

impl SolverConfig {
    /// The ranges of `[solver]`: tolerances, iteration and time caps, the proximal weights
    /// and their schedule, the clock weight floor, the extrapolation and the IPOPT strategy
    /// names; the backend must be built into this binary.
    pub fn validate(&self) -> Result<()> {
        let v = self;
        let positive =
            |field: &str, x: f64| range(field, x, f64::MIN_POSITIVE, 1.0, "0 < value ≤ 1");
        positive("solver.tol", v.tol)?;
        positive("solver.acceptable_tol", v.acceptable_tol)?;
        positive("solver.constr_viol_tol", v.constr_viol_tol)?;
        positive(
            "solver.acceptable_constr_viol_tol",
            v.acceptable_constr_viol_tol,
        )?;
        range(
            "solver.acceptable_obj_change_tol",
            v.acceptable_obj_change_tol,
            0.0,
            1.0,
            "0 ≤ value ≤ 1",
        )?;
        count("solver.max_iter", v.max_iter as u64, 1, 1_000_000)?;
        count(
            "solver.round_max_iter",
            v.round_max_iter as u64,
            1,
            1_000_000,
        )?;
        if !(0..=12).contains(&v.print_level) {
            return Err(Error::invalid(
                "solver.print_level",
                v.print_level,
                "an integer in [0, 12]",
            ));
        }
        range(
            "solver.max_cpu_time",
            v.max_cpu_time,
            1e-3,
            1e7,
            "0.001 ≤ seconds ≤ 1e7",
        )?;
        count("solver.lbfgs_history", v.lbfgs_history as u64, 1, 1000)?;
        let (w0, wmin) = v.proximal_weights();
        range("solver.proximal_weight", w0, 1e-12, 1e6, "1e-12 ≤ ρ₀ ≤ 1e6")?;
        range(
            "solver.proximal_weight_min",
            wmin,
            1e-12,
            w0,
            "1e-12 ≤ ρ_min ≤ proximal_weight",
        )?;
        v.backend.ensure_built()?;
        range(
            "solver.hessian_tol",
            v.hessian_tol,
            1e-15,
            1e-3,
            "1e-15 ≤ tolerance ≤ 1e-3",
        )?;
        range(
            "solver.proximal_weight_factor",
            v.proximal_weight_factor,
            1.0 + 1e-9,
            1e6,
            "1 < γ ≤ 1e6",
        )?;
        count(
            "solver.proximal_rounds",
            v.proximal_rounds as u64,
            1,
            100_000,
        )?;
        range(
            "solver.proximal_beta_tol",
            v.proximal_beta_tol,
            1e-15,
            1.0,
            "0 < tol ≤ 1",
        )?;
        range(
            "solver.clock_weight_floor",
            v.clock_weight_floor,
            0.0,
            1.0,
            "0 ≤ κ_c ≤ 1 (1/rad²)",
        )?;
        v.check_clock_floor()?;
        range(
            "solver.proximal_extrapolation",
            v.proximal_extrapolation,
            0.0,
            0.99,
            "0 ≤ θ_max ≤ 0.99",
        )?;
        for (field, value) in [
            ("solver.scaling", &v.scaling),
            ("solver.mu_strategy", &v.mu_strategy),
        ] {
            let allowed: &[&str] = if field == "solver.scaling" {
                &["gradient-based", "none", "equilibration-based"]
            } else {
                &["monotone", "adaptive"]
            };
            if !allowed.contains(&value.as_str()) {
                return Err(Error::invalid(field, value, allowed.join(" | ")));
            }
        }
        Ok(())
    }

    /// The clock weight floor acts on clock angles: with the stereographic steering
    /// coordinates it must be 0.
    pub fn check_clock_floor(&self) -> Result<()> {
        if self.clock_weight_floor > 0.0
            && self.steering_variables == SteeringVariables::Stereographic
        {
            return Err(Error::invalid(
                "solver.clock_weight_floor",
                self.clock_weight_floor,
                "0 with solver.steering_variables = \"stereographic\" (the floor acts on clock \
                 angles; set solver.steering_variables = \"angles\" to use it)",
            ));
        }
        Ok(())
    }
    /// `(ρ₀, ρ_min)`: the configured proximal weights, or the defaults of the Hessian mode.
    pub fn proximal_weights(&self) -> (f64, f64) {
        let (w0, wmin): (f64, f64) = match self.hessian {
            HessianMode::Exact | HessianMode::FiniteDifference => (1e-9, 1e-9),
            HessianMode::LimitedMemory => (1e-2, 1e-4),
        };
        let w0 = self.proximal_weight.unwrap_or(w0);
        (w0, self.proximal_weight_min.unwrap_or(wmin.min(w0)))
    }
}

/// Which Hessian of the Lagrangian IPOPT works with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum HessianMode {
    /// IPOPT's limited-memory quasi-Newton (L-BFGS) approximation.
    LimitedMemory,
    /// Coloured central differences of the analytic constraint Jacobian (docs/nlp.md).
    FiniteDifference,
    /// Exact second-order sensitivities of the legs and of the node rows (docs/nlp.md).
    #[default]
    Exact,
}

impl Default for SolverConfig {
    fn default() -> Self {
        Self {
            tol: 1e-6,
            acceptable_tol: 1e-2,
            acceptable_iter: 5,
            acceptable_constr_viol_tol: 1e-8,
            acceptable_obj_change_tol: 1e-5,
            constr_viol_tol: 1e-9,
            max_iter: 1500,
            print_level: 0,
            max_cpu_time: 600.0,
            scaling: "gradient-based".into(),
            lbfgs_history: 30,
            mu_strategy: "adaptive".into(),
            proximal_weight: None,
            proximal_weight_min: None,
            proximal_weight_factor: 10.0,
            proximal_rounds: 40,
            proximal_beta_tol: 1e-5,
            round_max_iter: 500,
            proximal_extrapolation: 0.9,
            clock_weight_floor: 0.0,
            steering_variables: SteeringVariables::Stereographic,
            hessian: HessianMode::Exact,
            hessian_tol: 1e-8,
            backend: Backend::Ipopt,
            warm_multipliers: false,
        }
    }
}

/// Integrator settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IntegratorConfig {
    /// Tolerance of the NLP evaluations.
    pub tol: f64,
    /// Tolerance of the independent validation re-propagation.
    pub validation_tol: f64,
    /// Largest constraint violation accepted as feasible (non-dimensional).
    pub feasibility_tol: f64,
}

impl IntegratorConfig {
    /// The ranges of `[integrator]`: the NLP and validation tolerances and the feasibility
    /// tolerance.
    pub fn validate(&self) -> Result<()> {
        let i = self;
        range("integrator.tol", i.tol, 1e-15, 1e-3, "1e-15 ≤ tol ≤ 1e-3")?;
        range(
            "integrator.validation_tol",
            i.validation_tol,
            1e-15,
            1e-3,
            "1e-15 ≤ tol ≤ 1e-3",
        )?;
        range(
            "integrator.feasibility_tol",
            i.feasibility_tol,
            1e-15,
            1e-2,
            "1e-15 ≤ tol ≤ 1e-2",
        )?;
        Ok(())
    }
}

impl Default for IntegratorConfig {
    fn default() -> Self {
        Self {
            tol: 1e-12,
            validation_tol: 1e-13,
            feasibility_tol: 1e-8,
        }
    }
}

/// A problem file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProblemConfig {
    /// Star system name.
    pub system: String,
    /// Planet sequence (a study template may leave it empty; the study fills it).
    #[serde(default)]
    pub sequence: Vec<String>,
    /// Segments per leg.
    pub n_seg: usize,
    /// Cut parameter α_cut.
    #[serde(default = "default_cut")]
    pub cut: f64,
    /// Maximum total flight time (a study template leaves it out: its cells set it).
    #[serde(default, with = "t_max_table")]
    pub t_max: Option<TimeSpec>,
    /// Window of t0 \[days\]; default \[0, the period that defines T_max's reference\].
    pub t0_window_days: Option<[f64; 2]>,
    /// Window of t0 as TDB calendar dates (`"YYYY-MM-DD"` or `"YYYY-MM-DDThh:mm:ss"`), for
    /// systems with a calendar; at most one of this and `t0_window_days`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub t0_window: Option<[String; 2]>,
    /// Minimum periapsis rule (all planets).
    #[serde(default)]
    pub r_p_min: PeriapsisRule,
    /// Excess-speed bounds per planet name.
    #[serde(default)]
    pub vinf: BTreeMap<String, VinfBounds>,
    /// Minimum leg duration as a fraction of T_max.
    #[serde(default = "default_min_leg")]
    pub min_leg_fraction: f64,
    /// Upper bound of β.
    #[serde(default = "default_beta_max")]
    pub beta_max: f64,
    /// One sail or one per leg class.
    #[serde(default, skip_serializing_if = "SailsConfig::is_default")]
    pub sails: SailsConfig,
    /// Open chain or periodic closure.
    #[serde(default, skip_serializing_if = "ClosureConfig::is_default")]
    pub closure: ClosureConfig,
    /// Initial guess.
    #[serde(default)]
    pub guess: GuessConfig,
    /// Solver.
    #[serde(default)]
    pub solver: SolverConfig,
    /// Integrator.
    #[serde(default)]
    pub integrator: IntegratorConfig,
}

/// Largest number of segments per leg.
pub const MAX_SEGMENTS: usize = 200;
/// Largest number of legs of a chain.
pub const MAX_LEGS: usize = 200;
/// Largest number of multi-start trials.
pub const MAX_TRIALS: usize = 10_000;
/// Largest excess-speed bound [km/s].
pub const MAX_VINF_KM_S: f64 = 100.0;
/// Largest |time| in days (t0 window, T_max): 10⁵ years.
pub const MAX_DAYS: f64 = 3.6525e7;

fn default_cut() -> f64 {
    0.5
}
fn default_min_leg() -> f64 {
    0.01
}
fn default_beta_max() -> f64 {
    1.0
}

impl ProblemConfig {
    /// Parse a TOML document; syntax and type errors name the line and the field.
    pub fn from_toml(text: &str) -> Result<Self> {
        toml::from_str(text).map_err(|e| {
            Error::invalid(
                "problem file",
                e.message().to_string() + &span_hint(text, e.span()),
                "a valid problem TOML (see `sailcycler solve --help`)",
            )
        })
    }

    /// Check the sizes and the `guess`, `solver` and `integrator` settings before any work:
    /// every number finite and in its documented range (the chain's own fields are checked
    /// by [`Self::to_chain`], which calls this first).
    pub fn validate_settings(&self) -> Result<()> {
        self.check_chain_settings()?;
        self.guess.validate(self.beta_max)?;
        self.solver.validate()?;
        self.integrator.validate()?;
        self.check_times()
    }

    /// The ranges of the chain's own settings: `n_seg`, the number of encounters, the
    /// `[vinf.<planet>]` tables (one per planet, `0 ≤ lower ≤ upper ≤ MAX_VINF_KM_S`), `cut`,
    /// `beta_max` and `[sails]`.
    fn check_chain_settings(&self) -> Result<()> {
        count("n_seg", self.n_seg as u64, 1, MAX_SEGMENTS as u64)?;
        if self.sequence.len() > MAX_LEGS + 1 {
            return Err(Error::invalid(
                "sequence",
                format!("{} encounters", self.sequence.len()),
                format!("at most {} encounters ({MAX_LEGS} legs)", MAX_LEGS + 1),
            ));
        }
        let mut names: Vec<String> = self.vinf.keys().map(|k| k.to_lowercase()).collect();
        names.sort();
        if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
            return Err(Error::invalid(
                format!("vinf.{}", w[0]),
                "given twice (planet names are case-insensitive)",
                "one [vinf.<planet>] table per planet",
            ));
        }
        for (name, b) in &self.vinf {
            range(
                &format!("vinf.{name}.lower_km_s"),
                b.lower_km_s,
                0.0,
                MAX_VINF_KM_S,
                &format!("0 ≤ lower_km_s ≤ {MAX_VINF_KM_S} km/s"),
            )?;
            if let Some(up) = b.upper_km_s {
                range(
                    &format!("vinf.{name}.upper_km_s"),
                    up,
                    b.lower_km_s,
                    MAX_VINF_KM_S,
                    &format!("lower_km_s ≤ upper_km_s ≤ {MAX_VINF_KM_S} km/s"),
                )?;
            }
        }
        range("cut", self.cut, 0.0, 1.0, "0 ≤ cut ≤ 1")?;
        range(
            "beta_max",
            self.beta_max,
            f64::MIN_POSITIVE,
            10.0,
            "0 < beta_max ≤ 10",
        )?;
        self.sails.resolve()?;
        Ok(())
    }

    /// The ranges of the departure window in days and of `t_max`.
    fn check_times(&self) -> Result<()> {
        if let Some([a, b]) = self.t0_window_days {
            for (field, x) in [("t0_window_days[0]", a), ("t0_window_days[1]", b)] {
                range(
                    field,
                    x,
                    -MAX_DAYS,
                    MAX_DAYS,
                    &format!("|days| ≤ {MAX_DAYS:e}"),
                )?;
            }
        }
        match self.t_max {
            Some(TimeSpec::Days(d)) => range(
                "t_max.days",
                d,
                f64::MIN_POSITIVE,
                MAX_DAYS,
                &format!("0 < days ≤ {MAX_DAYS:e}"),
            )?,
            Some(t) => range(
                t.field(),
                t.value(),
                f64::MIN_POSITIVE,
                1000.0,
                "0 < periods ≤ 1000",
            )?,
            None => {}
        }
        Ok(())
    }

    /// Resolve into a non-dimensional chain, validating every field.
    pub fn to_chain(&self) -> Result<Chain> {
        self.validate_settings()?;
        let system = StarSystem::by_name(&self.system)?;
        let planets = self.sequence_planets(&system)?;
        let shape = LegShape::new(self.n_seg, self.cut)?;
        for name in self.vinf.keys() {
            if !planets.iter().any(|p| p.name.eq_ignore_ascii_case(name)) {
                return Err(Error::invalid(
                    format!("vinf.{name}"),
                    name,
                    format!("a planet of the sequence ({})", self.sequence.join(", ")),
                ));
            }
        }
        // reference period of the time specification
        let first = &planets[0];
        let distinct = planets.iter().find(|p| p.name != first.name);
        let reference_period = match distinct {
            Some(b) => system.synodic_period(first.name, b.name)?,
            None => first.period(),
        };
        let (t, t_max) = self.resolve_t_max(&system, first, distinct)?;
        let (speed_bounds, bodies) = self.encounter_bounds(&system, &planets)?;
        let t0_window = self.departure_window(&system, reference_period)?;
        // N legs of at least fraction · T_max each must fit into T_max
        let n_legs = planets.len().saturating_sub(1).max(1) as f64;
        if !(self.min_leg_fraction > 0.0 && self.min_leg_fraction * n_legs <= 1.0 + 1e-12) {
            return Err(Error::invalid(
                "min_leg_fraction",
                self.min_leg_fraction,
                "0 < fraction ≤ 1/(number of legs)",
            ));
        }
        if self.beta_max.is_nan() || self.beta_max <= 0.0 {
            return Err(Error::invalid("beta_max", self.beta_max, "> 0"));
        }
        let tol = Tolerances::new(self.integrator.tol);
        tol.validate()
            .map_err(|_| Error::invalid("integrator.tol", self.integrator.tol, "0 < tol < 1"))?;
        Tolerances::new(self.integrator.validation_tol)
            .validate()
            .map_err(|_| {
                Error::invalid(
                    "integrator.validation_tol",
                    self.integrator.validation_tol,
                    "0 < tol < 1",
                )
            })?;
        if self.guess.trials == 0 {
            return Err(Error::invalid("guess.trials", 0, "≥ 1"));
        }
        let closure = self.resolve_closure(&system, first, distinct, t)?;
        let chain = Chain {
            system,
            planets,
            shape,
            t_max,
            speed_bounds,
            bodies,
            t0_window,
            min_leg_duration: self.min_leg_fraction * t_max,
            beta_max: self.beta_max,
            sails: self.sails.resolve()?,
            closure,
            tol,
        };
        chain.validate()?;
        Ok(chain)
    }

    /// The planets of `sequence` in `system` (at least two encounters); an unknown name is
    /// refused with the system's planets.
    fn sequence_planets(&self, system: &StarSystem) -> Result<Vec<Planet>> {
        if self.sequence.len() < 2 {
            return Err(Error::invalid(
                "sequence",
                format!("{:?}", self.sequence),
                "at least two encounters, e.g. [\"Earth\", \"Mars\"]",
            ));
        }
        self.sequence
            .iter()
            .enumerate()
            .map(|(i, n)| {
                system.planet(n).cloned().map_err(|_| {
                    let known: Vec<&str> = system.planets.iter().map(|p| p.name).collect();
                    Error::invalid(
                        format!("sequence[{i}]"),
                        n,
                        format!("a planet of system `{}`: {}", system.name, known.join(", ")),
                    )
                })
            })
            .collect()
    }

    /// `t_max` and its non-dimensional value `T_max`: days, synodic periods of the first
    /// planet and the first `distinct` one, or orbital periods of the `first` planet.
    fn resolve_t_max(
        &self,
        system: &StarSystem,
        first: &Planet,
        distinct: Option<&Planet>,
    ) -> Result<(TimeSpec, f64)> {
        let u = system.units();
        let t = self.t_max.ok_or_else(|| {
            Error::invalid(
                "t_max",
                "missing",
                "exactly one of days, synodic_periods, orbital_periods",
            )
        })?;
        let t_max = match t {
            TimeSpec::Days(d) => u.days_to_nd(d),
            TimeSpec::SynodicPeriods(s) => {
                let b = distinct.ok_or_else(|| {
                    Error::invalid(
                        "t_max.synodic_periods",
                        s,
                        "a sequence with two different planets",
                    )
                })?;
                s * system.synodic_period(first.name, b.name)?
            }
            TimeSpec::OrbitalPeriods(o) => o * first.period(),
        };
        if !(t_max > 0.0 && t_max.is_finite()) {
            return Err(Error::invalid(
                t.field(),
                t.value(),
                "a positive, finite time",
            ));
        }
        Ok((t, t_max))
    }

    /// Per encounter, the non-dimensional excess-speed bounds of its `[vinf.<planet>]`
    /// table (unbounded by default) and its flyby body, `r_p,min / μ` by the `r_p_min` rule.
    fn encounter_bounds(
        &self,
        system: &StarSystem,
        planets: &[Planet],
    ) -> Result<(Vec<SpeedBounds>, Vec<FlybyBody>)> {
        let u = system.units();
        let mut speed_bounds = Vec::new();
        let mut bodies = Vec::new();
        for p in planets {
            let b = self
                .vinf
                .iter()
                .find(|(k, _)| k.eq_ignore_ascii_case(p.name))
                .map(|(_, v)| v.clone())
                .unwrap_or_default();
            let upper = b.upper_km_s.unwrap_or(f64::INFINITY);
            if b.lower_km_s.is_nan() || b.lower_km_s < 0.0 || upper.is_nan() || upper < b.lower_km_s
            {
                return Err(Error::invalid(
                    format!("vinf.{}", p.name),
                    match b.upper_km_s {
                        Some(up) => format!("lower_km_s = {}, upper_km_s = {up}", b.lower_km_s),
                        None => format!("lower_km_s = {} (no upper bound)", b.lower_km_s),
                    },
                    "0 ≤ lower_km_s ≤ upper_km_s",
                ));
            }
            speed_bounds.push(SpeedBounds {
                lower: u.kms_to_nd(b.lower_km_s),
                upper: if upper.is_finite() {
                    u.kms_to_nd(upper)
                } else {
                    f64::INFINITY
                },
            });
            let rp = self.r_p_min.min_radius_km(p.radius_km)?;
            bodies.push(FlybyBody {
                rp_over_mu: u.km_to_nd(rp) / u.mu_to_nd(p.mu_km3_s2),
            });
        }
        Ok((speed_bounds, bodies))
    }

    /// The departure window `[t0_min, t0_max]` (non-dimensional): `t0_window_days`,
    /// `t0_window` (calendar dates) or by default `[0, reference_period]`.
    fn departure_window(&self, system: &StarSystem, reference_period: f64) -> Result<(f64, f64)> {
        let u = system.units();
        Ok(match (self.t0_window_days, &self.t0_window) {
            (Some(_), Some(dates)) => {
                return Err(Error::invalid(
                    "t0_window",
                    format!("{dates:?} together with t0_window_days"),
                    "at most one of t0_window (dates) and t0_window_days",
                ))
            }
            (Some([a, b]), None) if a <= b && a.is_finite() && b.is_finite() => {
                (u.days_to_nd(a), u.days_to_nd(b))
            }
            (Some(w), None) => {
                return Err(Error::invalid(
                    "t0_window_days",
                    format!("{w:?}"),
                    "[lower, upper] with lower ≤ upper, in days",
                ))
            }
            (None, Some([a, b])) => calendar_window(system, a, b)?,
            (None, None) => (0.0, reference_period),
        })
    }

    /// The periodic closure: k synodic periods of the `first` planet and the first `distinct`
    /// one (`closure.synodic_periods`, or `t_max`'s whole synodic periods), the rotation rate
    /// of the `first` planet; `None` for an open chain.
    fn resolve_closure(
        &self,
        system: &StarSystem,
        first: &Planet,
        distinct: Option<&Planet>,
        t: TimeSpec,
    ) -> Result<Option<Closure>> {
        Ok(match (self.closure.mode, self.closure.synodic_periods) {
            (ClosureMode::Open, None) => None,
            (ClosureMode::Open, Some(k)) => {
                return Err(Error::invalid(
                    "closure.synodic_periods",
                    k,
                    "no cycle length with mode = \"open\"; set mode = \"periodic\"",
                ))
            }
            (ClosureMode::Periodic, given) => {
                let b = distinct.ok_or_else(|| {
                    Error::invalid(
                        "closure.mode",
                        "periodic",
                        "a sequence with two different planets (the cycle is k synodic periods)",
                    )
                })?;
                let k = match (given, t) {
                    (Some(k), _) => k,
                    (None, TimeSpec::SynodicPeriods(p)) if p.fract() == 0.0 => p as u32,
                    (None, _) => {
                        return Err(Error::invalid(
                            "closure.synodic_periods",
                            "missing",
                            "a whole number k ≥ 1 of synodic periods (or t_max = \
                             { synodic_periods = k } with k whole)",
                        ))
                    }
                };
                if !(1..=MAX_CLOSURE_PERIODS).contains(&k) {
                    return Err(Error::invalid(
                        "closure.synodic_periods",
                        k,
                        format!("an integer in [1, {MAX_CLOSURE_PERIODS}]"),
                    ));
                }
                Some(Closure {
                    synodic_periods: k,
                    cycle_time: f64::from(k) * system.synodic_period(first.name, b.name)?,
                    mean_motion: std::f64::consts::TAU / first.period(),
                })
            }
        })
    }
}

/// The t0 window `[a, b]` given as TDB dates, in TU since the system epoch: both dates
/// valid, `a ≤ b`, within ±[`MAX_DAYS`] of the epoch.
fn calendar_window(system: &StarSystem, a: &str, b: &str) -> Result<(f64, f64)> {
    let u = system.units();
    let lo = system.time_of_date("t0_window[0]", a)?;
    let hi = system.time_of_date("t0_window[1]", b)?;
    for (field, date, t) in [("t0_window[0]", a, lo), ("t0_window[1]", b, hi)] {
        if u.nd_to_days(t).abs() > MAX_DAYS {
            return Err(Error::invalid(
                field,
                date,
                format!("a date within {MAX_DAYS:e} days of the system epoch"),
            ));
        }
    }
    if lo > hi {
        return Err(Error::invalid(
            "t0_window",
            format!("[\"{a}\", \"{b}\"]"),
            "[earliest, latest] with earliest ≤ latest",
        ));
    }
    Ok((lo, hi))
}

/// ` (line N: `source line`)` of a TOML error's span, for error messages.
pub fn span_hint(text: &str, span: Option<std::ops::Range<usize>>) -> String {
    match span {
        Some(s) => {
            let line = text[..s.start.min(text.len())].matches('\n').count() + 1;
            // quote the line when the error points into it (a key or a value): it names the field
            let one_line = !text.get(s.clone()).unwrap_or("\n").contains('\n');
            match text
                .lines()
                .nth(line - 1)
                .map(str::trim)
                .filter(|l| one_line && !l.is_empty())
            {
                Some(src) => format!(" (line {line}: `{src}`)"),
                None => format!(" (line {line})"),
            }
        }
        None => String::new(),
    }
}
