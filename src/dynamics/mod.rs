//! Two-body dynamics with an ideal solar sail (docs/dynamics.md).
//!
//! ```text
//! r' = v
//! v' = −r/|r|³ + β cos²(a)/|r|² · n̂
//! û_r = r/|r|,  û_h = (r×v)/|r×v|,  û_t = û_h × û_r
//! n̂  = cos a û_r + sin a sin c û_t + sin a cos c û_h        (n̂·û_r = cos a ≥ 0)
//! ```
//!
//! The sail term carries the **physical** sign: radiation pressure pushes away from the star
//! (`a_sail·û_r = β cos³a/|r|² ≥ 0`). The source paper prints a minus sign; see the spec.
//!
//! [`rhs`] is written once over [`Scalar`]; [`rhs_jacobians`] is the hand-derived analytic
//! `∂f/∂x` and `∂f/∂(a, c, β)` for `f64`, checked against AD in the tests and in `verify/`;
//! [`AccelerationSecond`] the hand-derived second derivatives of the acceleration in
//! `(r, v, a, c, β)` (for the second-order variational equations of the exact Hessian),
//! checked against hyper-dual and dual differentiation.

use crate::error::{Error, Result};
use crate::scalar::Scalar;
use nalgebra::{Matrix3, SVector, Vector3, Vector6};

mod second;
pub use second::{acceleration_second, AccelerationSecond, ContractedSecond};

/// Relative threshold below which `|r×v| / (|r||v|)` counts as a singular frame.
pub const SINGULAR_FRAME_TOL: f64 = 1e-12;

/// Constant controls of one ZOH segment plus the global sail strength.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SailControl<D> {
    /// Cone angle `a` ∈ \[0, π/2\] \[rad\]: angle between n̂ and û_r.
    pub cone: D,
    /// Clock angle `c` \[rad\]: measured in the (û_h, û_t) plane from û_h towards û_t.
    pub clock: D,
    /// Lightness number β ≥ 0.
    pub beta: D,
}

/// A [`SailControl`] with its trigonometric functions and the sail-acceleration coefficients
/// evaluated once per segment (the propagators call the right-hand side hundreds of times with
/// the same controls).
#[derive(Debug, Clone, Copy)]
pub struct Steering<D> {
    /// The controls.
    pub control: SailControl<D>,
    /// `(sin a, cos a)`.
    pub cone_sc: (D, D),
    /// `(sin c, cos c)`.
    pub clock_sc: (D, D),
    /// `|r|²·a_s` in the frame `(û_r, û_t, û_h)`: `β cos²a · (cos a, sin a sin c, sin a cos c)`.
    pub sail_rth: [D; 3],
    /// `∂ sail_rth / ∂(a, c, β)`: rows `(r, t, h)`, columns cone, clock, β.
    pub sail_rth_du: Matrix3<D>,
}

impl<D: Scalar> Steering<D> {
    /// Precompute the trigonometric functions and the sail coefficients of `u`.
    pub fn new(u: &SailControl<D>) -> Self {
        let (sa, ca) = u.cone.sin_cos();
        let (sc, cc) = u.clock.sin_cos();
        let c2 = ca * ca;
        let k = u.beta * c2;
        let [kr, kt, kh] = [k * ca, k * sa * sc, k * sa * cc];
        // ∂(cos²a sin a)/∂a = cos a (cos²a − 2 sin²a)
        let dsa = u.beta * ca * (c2 - sa * sa * 2.0);
        Self {
            control: *u,
            cone_sc: (sa, ca),
            clock_sc: (sc, cc),
            sail_rth: [kr, kt, kh],
            sail_rth_du: Matrix3::new(
                -(u.beta * c2 * sa * 3.0),
                D::from(0.0),
                c2 * ca,
                dsa * sc,
                kh,
                c2 * sa * sc,
                dsa * cc,
                -kt,
                c2 * sa * cc,
            ),
        }
    }
}

/// The local orbital frame `(û_r, û_t, û_h)`.
#[derive(Debug, Clone, Copy)]
pub struct OrbitalFrame<D: Scalar> {
    /// Radial unit vector.
    pub ur: Vector3<D>,
    /// Transverse unit vector `û_h × û_r`.
    pub ut: Vector3<D>,
    /// Orbit-normal unit vector `(r×v)/|r×v|`.
    pub uh: Vector3<D>,
}

/// Build the orbital frame of `x = [r, v]`; an error where it is undefined.
pub fn orbital_frame<D: Scalar>(x: &SVector<D, 6>) -> Result<OrbitalFrame<D>> {
    Ok(frame_and_inverse_radius(x)?.0)
}

/// The orbital frame of `x`, `1/|r|` and `1/|h|`: `û_r = r/|r|`, `û_h = h/|h|` (`h = r×v`),
/// `û_t = û_h × û_r`. Errors where `|r| = 0` or `|h| ≤ SINGULAR_FRAME_TOL·|r||v|`
/// (compared squared, on real parts).
fn frame_and_inverse_radius<D: Scalar>(x: &SVector<D, 6>) -> Result<(OrbitalFrame<D>, D, D)> {
    let r = Vector3::new(x[0], x[1], x[2]);
    let v = Vector3::new(x[3], x[4], x[5]);
    let r2 = r.dot(&r);
    let rn = r2.sqrt();
    if rn.re() == 0.0 || !rn.re().is_finite() {
        return Err(Error::SingularFrame(
            "r = 0 (or not finite): the sail frame is undefined",
        ));
    }
    let h = r.cross(&v);
    let h2 = h.dot(&h);
    let v2 = x[3].re() * x[3].re() + x[4].re() * x[4].re() + x[5].re() * x[5].re();
    if h2.re().is_nan() || h2.re() <= SINGULAR_FRAME_TOL * SINGULAR_FRAME_TOL * r2.re() * v2 {
        return Err(Error::SingularFrame(
            "r × v = 0 (radial motion): û_h is undefined",
        ));
    }
    let inv_rn = rn.recip();
    let inv_hn = h2.sqrt().recip();
    let ur = r * inv_rn;
    let uh = h * inv_hn;
    let ut = uh.cross(&ur);
    Ok((OrbitalFrame { ur, ut, uh }, inv_rn, inv_hn))
}

/// Sail normal `n̂ = cos a û_r + sin a sin c û_t + sin a cos c û_h`.
pub fn sail_normal<D: Scalar>(frame: &OrbitalFrame<D>, cone: D, clock: D) -> Vector3<D> {
    let (sa, ca) = cone.sin_cos();
    let (sc, cc) = clock.sin_cos();
    frame.ur * ca + frame.ut * (sa * sc) + frame.uh * (sa * cc)
}

/// Sail acceleration `β cos²(a)/|r|² · n̂` at `x`.
pub fn sail_acceleration<D: Scalar>(x: &SVector<D, 6>, u: &SailControl<D>) -> Result<Vector3<D>> {
    steered_sail_acceleration(x, &Steering::new(u))
}

fn steered_sail_acceleration<D: Scalar>(x: &SVector<D, 6>, s: &Steering<D>) -> Result<Vector3<D>> {
    let (fr, inv_rn, _) = frame_and_inverse_radius(x)?;
    let [kr, kt, kh] = s.sail_rth;
    Ok((fr.ur * kr + fr.ut * kt + fr.uh * kh) * (inv_rn * inv_rn))
}

/// Right-hand side `f(x; a, c, β)` of the sail equations of motion (μ* = 1).
pub fn rhs<D: Scalar>(x: &SVector<D, 6>, u: &SailControl<D>) -> Result<SVector<D, 6>> {
    steered_rhs(x, &Steering::new(u))
}

/// [`rhs`] with precomputed steering: with `(k_r, k_t, k_h)` = [`Steering::sail_rth`],
/// `v' = ((k_r − 1) û_r + k_t û_t + k_h û_h) / |r|²` (gravity `−r/|r|³ = −û_r/|r|²`).
pub fn steered_rhs<D: Scalar>(x: &SVector<D, 6>, s: &Steering<D>) -> Result<SVector<D, 6>> {
    let (fr, inv_rn, _) = frame_and_inverse_radius(x)?;
    let [kr, kt, kh] = s.sail_rth;
    let acc = (fr.ur * (kr - D::from(1.0)) + fr.ut * kt + fr.uh * kh) * (inv_rn * inv_rn);
    Ok(SVector::<D, 6>::new(
        x[3], x[4], x[5], acc[0], acc[1], acc[2],
    ))
}

/// Analytic derivatives of the acceleration part of `f` (the velocity part is `r' = v`).
#[derive(Debug, Clone, Copy)]
pub struct RhsJacobians<D: Scalar = f64> {
    /// `f(x)`.
    pub f: SVector<D, 6>,
    /// `∂v'/∂r` (3×3).
    pub dacc_dr: Matrix3<D>,
    /// `∂v'/∂v` (3×3).
    pub dacc_dv: Matrix3<D>,
    /// `∂v'/∂(a, c, β)` (3×3, columns cone, clock, β).
    pub dacc_du: Matrix3<D>,
}

impl RhsJacobians<f64> {
    /// Full `∂f/∂x` (6×6): `[[0, I], [∂v'/∂r, ∂v'/∂v]]`.
    pub fn dfdx(&self) -> nalgebra::Matrix6<f64> {
        let mut m = nalgebra::Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&Matrix3::identity());
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&self.dacc_dr);
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.dacc_dv);
        m
    }
    /// Full `∂f/∂(a, c, β)` (6×3).
    pub fn dfdu(&self) -> nalgebra::Matrix6x3<f64> {
        let mut m = nalgebra::Matrix6x3::zeros();
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&self.dacc_du);
        m
    }
}

/// `f` and its hand-derived Jacobians at `x`. Written over [`Scalar`] (with dual numbers the
/// same formulas give second derivatives of `f`; the production second derivatives are the
/// hand-derived [`AccelerationSecond`], checked against these).
///
/// With `ρ = |r|`, `h = r×v`, `k = (k_r − 1, k_t, k_h)` ([`Steering::sail_rth`], gravity
/// folded into the radial coefficient) the acceleration is `v' = S/ρ²`,
/// `S = k_r' û_r + k_t û_t + k_h û_h`. With `∂û_r/∂r = (I − û_r û_rᵀ)/ρ`,
/// `∂û_h/∂r = −P_h [v]×/|h|`, `∂û_h/∂v = P_h [r]×/|h|` (`P_h = I − û_h û_hᵀ`) and
/// `∂û_t = [û_h]× ∂û_r − [û_r]× ∂û_h`:
/// ```text
/// Q       = (k_h I − k_t [û_r]× − (k_h û_h + k_t û_t) û_hᵀ) / |h|
/// ∂v'/∂r  = ((k_r' I + k_t [û_h]× − (k_r' û_r + k_t û_t) û_rᵀ)/ρ − Q [v]×) / ρ² − 2 v' û_rᵀ/ρ
/// ∂v'/∂v  = Q [r]× / ρ²
/// ∂v'/∂u  = [û_r û_t û_h] (∂k/∂u) / ρ²              (u = cone, clock, β; Steering::sail_rth_du)
/// ```
pub fn rhs_jacobians(x: &Vector6<f64>, u: &SailControl<f64>) -> Result<RhsJacobians> {
    steered_rhs_jacobians(x, &Steering::new(u))
}

/// The cross-product matrix `[a]×` (`[a]× b = a × b`), for any [`Scalar`].
fn skew<D: Scalar>(a: &Vector3<D>) -> Matrix3<D> {
    let z = D::from(0.0);
    Matrix3::new(z, -a[2], a[1], a[2], z, -a[0], -a[1], a[0], z)
}

/// [`rhs_jacobians`] with precomputed steering.
pub fn steered_rhs_jacobians<D: Scalar>(
    x: &SVector<D, 6>,
    s: &Steering<D>,
) -> Result<RhsJacobians<D>> {
    let r = Vector3::new(x[0], x[1], x[2]);
    let v = Vector3::new(x[3], x[4], x[5]);
    let (fr, inv_rn, inv_hn) = frame_and_inverse_radius(x)?;
    let (ur, ut, uh) = (fr.ur, fr.ut, fr.uh);
    let inv_r2 = inv_rn * inv_rn;
    let [kr, kt, kh] = s.sail_rth;
    let kr = kr - D::from(1.0);
    let acc = (ur * kr + ut * kt + uh * kh) * inv_r2;

    let eye = Matrix3::<D>::identity();
    let q = (eye * kh - skew(&ur) * kt - (uh * kh + ut * kt) * uh.transpose()) * inv_hn;
    let t_r = (eye * kr + skew(&uh) * kt - (ur * kr + ut * kt) * ur.transpose()) * inv_rn;
    let dacc_dr = (t_r - q * skew(&v)) * inv_r2 - acc * ur.transpose() * (inv_rn * D::from(2.0));
    let dacc_dv = q * skew(&r) * inv_r2;
    let frame = Matrix3::from_columns(&[ur, ut, uh]);
    let dacc_du = frame * s.sail_rth_du * inv_r2;
    Ok(RhsJacobians {
        f: SVector::<D, 6>::new(v[0], v[1], v[2], acc[0], acc[1], acc[2]),
        dacc_dr,
        dacc_dv,
        dacc_du,
    })
}
