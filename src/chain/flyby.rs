//! Patched-conic, instantaneous, unpowered flyby (docs/chain.md).
//!
//! Excess velocities are magnitude × direction, `v∞^± = v^± d̂^±` (|d̂| = 1 is a separate
//! constraint, [`direction_norm`]). At an intermediate node:
//! ```text
//! equality:    |v∞⁻|² − |v∞⁺|² = 0   ⇔   v⁻ − v⁺ = 0   (given |d̂^±| = 1, v^± ≥ 0)
//! e_min = 1 + (r_p,min/μ) |v∞⁻|²,    cos δ_max = 1 − 2/e_min²
//! inequality:  cos δ_max − (d̂⁻·d̂⁺)/(|d̂⁻| |d̂⁺|) ≤ 0
//! ```
//! The equality is imposed in the linear form `v⁻ − v⁺`: it is zero exactly when the
//! magnitudes match, and its gradient `(1, −1)` never vanishes, whereas the gradient of the
//! squared form vanishes at v∞ = 0 and breaks the constraint qualification there.
//! No arccos/arcsin; the inequality is written with the directions only, so it stays
//! well defined as v∞ → 0 (then e_min → 1, cos δ_max → −1: any turn is allowed).
//! Units: μ and r_p,min non-dimensional (μ_k/μ*, AU), speeds in VU.

use crate::error::{Error, Result};
use crate::scalar::Scalar;
use nalgebra::Vector3;

/// Rule for the minimum periapsis radius of a flyby.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "rule", rename_all = "snake_case")]
pub enum PeriapsisRule {
    /// `r_p,min = k · R` (the default is `k = 1.1`).
    RadiusFactor {
        /// The factor k ≥ 1.
        factor: f64,
    },
    /// `r_p,min = R + h` with the altitude `h` in km.
    Altitude {
        /// The altitude h ≥ 0 \[km\].
        altitude_km: f64,
    },
}

impl Default for PeriapsisRule {
    fn default() -> Self {
        PeriapsisRule::RadiusFactor { factor: 1.1 }
    }
}

/// Largest periapsis factor k: beyond ~1000 radii a "flyby" is outside any planet's sphere
/// of influence, and the turning it allows is nil.
pub const MAX_RADIUS_FACTOR: f64 = 1000.0;

/// Largest periapsis altitude \[km\] (≈ 7 Earth Hill-sphere radii).
pub const MAX_ALTITUDE_KM: f64 = 1e7;

impl PeriapsisRule {
    /// `r_p,min` in km for a planet of radius `radius_km`.
    pub fn min_radius_km(&self, radius_km: f64) -> Result<f64> {
        match *self {
            PeriapsisRule::RadiusFactor { factor }
                if (1.0..=MAX_RADIUS_FACTOR).contains(&factor) =>
            {
                Ok(factor * radius_km)
            }
            PeriapsisRule::RadiusFactor { factor } => Err(Error::invalid(
                "r_p_min.factor",
                factor,
                format!("a factor ≥ 1 and ≤ {MAX_RADIUS_FACTOR}"),
            )),
            PeriapsisRule::Altitude { altitude_km }
                if (0.0..=MAX_ALTITUDE_KM).contains(&altitude_km) =>
            {
                Ok(radius_km + altitude_km)
            }
            PeriapsisRule::Altitude { altitude_km } => Err(Error::invalid(
                "r_p_min.altitude_km",
                altitude_km,
                format!("an altitude ≥ 0 and ≤ {MAX_ALTITUDE_KM:e} km"),
            )),
        }
    }
}

/// The flyby variables of one node: `(v⁻, d̂⁻, v⁺, d̂⁺)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlybyVars<D: Scalar> {
    /// Incoming excess-speed magnitude.
    pub v_in: D,
    /// Incoming direction (unit at feasibility).
    pub d_in: Vector3<D>,
    /// Outgoing excess-speed magnitude.
    pub v_out: D,
    /// Outgoing direction.
    pub d_out: Vector3<D>,
}

/// Planet data of a flyby: `r_p,min/μ` (non-dimensional, AU · μ*/μ_k).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlybyBody {
    /// `r_p,min / μ_k` in non-dimensional units [TU²/AU²].
    pub rp_over_mu: f64,
}

/// The energy equality in its linear form `v⁻ − v⁺` (see the module doc).
pub fn energy_equality<D: Scalar>(f: &FlybyVars<D>) -> D {
    f.v_in - f.v_out
}

/// `cos δ_max(|v∞⁻|) − cos(turn)`, ≤ 0 when the turn is achievable.
pub fn turning_inequality<D: Scalar>(body: &FlybyBody, f: &FlybyVars<D>) -> D {
    let s = f.v_in * f.v_in * f.d_in.dot(&f.d_in);
    let e = s * body.rp_over_mu + 1.0;
    let cos_dmax = -(e * e).recip() * 2.0 + 1.0;
    let cos_turn = f.d_in.dot(&f.d_out) / (f.d_in.dot(&f.d_in) * f.d_out.dot(&f.d_out)).sqrt();
    cos_dmax - cos_turn
}

/// `|d̂|² − 1`.
pub fn direction_norm<D: Scalar>(d: &Vector3<D>) -> D {
    d.dot(d) - 1.0
}

/// Gradient of a flyby function w.r.t. `(v⁻, d̂⁻(3), v⁺, d̂⁺(3))`, in that order.
pub type FlybyGradient = [f64; 8];

/// Analytic gradient of [`energy_equality`]: `∂/∂v⁻ = 1`, `∂/∂v⁺ = −1`.
pub fn energy_equality_gradient(_f: &FlybyVars<f64>) -> FlybyGradient {
    [1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0]
}

/// Analytic gradient of [`turning_inequality`], with `s = (v⁻)²|d̂⁻|²`,
/// `e = 1 + (r_p/μ) s`, `∂cos δ_max/∂s = 4 (r_p/μ)/e³` and
/// `∂cos θ/∂a = b/(|a||b|) − cos θ · a/|a|²` for `cos θ = a·b/(|a||b|)`.
pub fn turning_inequality_gradient(body: &FlybyBody, f: &FlybyVars<f64>) -> FlybyGradient {
    let na2 = f.d_in.norm_squared();
    let nb2 = f.d_out.norm_squared();
    let s = f.v_in * f.v_in * na2;
    let e = 1.0 + body.rp_over_mu * s;
    let dcos_ds = 4.0 * body.rp_over_mu / (e * e * e);
    let inv = 1.0 / (na2 * nb2).sqrt();
    let cos_t = f.d_in.dot(&f.d_out) * inv;
    let dcos_da = f.d_out * inv - f.d_in * (cos_t / na2);
    let dcos_db = f.d_in * inv - f.d_out * (cos_t / nb2);
    let dv = dcos_ds * 2.0 * f.v_in * na2;
    let dd = f.d_in * (dcos_ds * 2.0 * f.v_in * f.v_in) - dcos_da;
    [
        dv,
        dd[0],
        dd[1],
        dd[2],
        0.0,
        -dcos_db[0],
        -dcos_db[1],
        -dcos_db[2],
    ]
}

/// Maximum turning angle `δ_max` \[rad\] for an incoming excess speed `v` (for reports; uses
/// `acos`, never inside the NLP).
pub fn max_turning_angle(body: &FlybyBody, v: f64) -> f64 {
    let e = 1.0 + body.rp_over_mu * v * v;
    (1.0 - 2.0 / (e * e)).clamp(-1.0, 1.0).acos()
}
