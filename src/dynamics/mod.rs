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
//! `∂f/∂x` and `∂f/∂(a, c, β)` for `f64`, checked against AD in the tests and in `verify/`.

use crate::error::{Error, Result};
use crate::scalar::Scalar;
use nalgebra::{Matrix3, SVector, Vector3, Vector6};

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

/// A [`SailControl`] with its trigonometric functions evaluated once per segment
/// (the propagators call the right-hand side hundreds of times with the same controls).
#[derive(Debug, Clone, Copy)]
pub struct Steering<D> {
    /// The controls.
    pub control: SailControl<D>,
    /// `(sin a, cos a)`.
    pub cone_sc: (D, D),
    /// `(sin c, cos c)`.
    pub clock_sc: (D, D),
}

impl<D: Scalar> Steering<D> {
    /// Precompute the trigonometric functions of `u`.
    pub fn new(u: &SailControl<D>) -> Self {
        Self {
            control: *u,
            cone_sc: u.cone.sin_cos(),
            clock_sc: u.clock.sin_cos(),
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
    let r = Vector3::new(x[0], x[1], x[2]);
    let v = Vector3::new(x[3], x[4], x[5]);
    let rn = r.dot(&r).sqrt();
    if rn.re() == 0.0 || !rn.re().is_finite() {
        return Err(Error::SingularFrame(
            "r = 0 (or not finite): the sail frame is undefined",
        ));
    }
    let h = r.cross(&v);
    let hn = h.dot(&h).sqrt();
    let vn = v.dot(&v).sqrt().re();
    if hn.re().is_nan() || hn.re() <= SINGULAR_FRAME_TOL * rn.re() * vn {
        return Err(Error::SingularFrame(
            "r × v = 0 (radial motion): û_h is undefined",
        ));
    }
    let ur = r / rn;
    let uh = h / hn;
    let ut = uh.cross(&ur);
    Ok(OrbitalFrame { ur, ut, uh })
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
    let fr = orbital_frame(x)?;
    let r2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
    let (sa, ca) = s.cone_sc;
    let (sc, cc) = s.clock_sc;
    let n = fr.ur * ca + fr.ut * (sa * sc) + fr.uh * (sa * cc);
    Ok(n * (s.control.beta * ca * ca / r2))
}

/// Right-hand side `f(x; a, c, β)` of the sail equations of motion (μ* = 1).
pub fn rhs<D: Scalar>(x: &SVector<D, 6>, u: &SailControl<D>) -> Result<SVector<D, 6>> {
    steered_rhs(x, &Steering::new(u))
}

/// [`rhs`] with precomputed steering trigonometry.
pub fn steered_rhs<D: Scalar>(x: &SVector<D, 6>, s: &Steering<D>) -> Result<SVector<D, 6>> {
    let r = Vector3::new(x[0], x[1], x[2]);
    let r2 = r.dot(&r);
    let rn = r2.sqrt();
    let grav = r * (-(r2 * rn).recip());
    let acc = grav + steered_sail_acceleration(x, s)?;
    Ok(SVector::<D, 6>::new(
        x[3], x[4], x[5], acc[0], acc[1], acc[2],
    ))
}

/// Analytic derivatives of the acceleration part of `f` (the velocity part is `r' = v`).
#[derive(Debug, Clone, Copy)]
pub struct RhsJacobians {
    /// `f(x)`.
    pub f: Vector6<f64>,
    /// `∂v'/∂r` (3×3).
    pub dacc_dr: Matrix3<f64>,
    /// `∂v'/∂v` (3×3).
    pub dacc_dv: Matrix3<f64>,
    /// `∂v'/∂(a, c, β)` (3×3, columns cone, clock, β).
    pub dacc_du: Matrix3<f64>,
}

impl RhsJacobians {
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

/// `f` and its hand-derived Jacobians at `x`, for `f64`.
///
/// With `ρ = |r|`, `h = r×v`, `k = β cos²a`:
/// ```text
/// ∂(−r/ρ³)/∂r = −I/ρ³ + 3 r rᵀ/ρ⁵
/// ∂û_r/∂r = (I − û_r û_rᵀ)/ρ
/// ∂û_h/∂r = −P_h [v]× / |h|,  ∂û_h/∂v = P_h [r]× / |h|,   P_h = I − û_h û_hᵀ
/// ∂û_t   = [û_h]× ∂û_r − [û_r]× ∂û_h
/// ∂a_s/∂r = k (n̂ (−2 rᵀ/ρ⁴) + ρ⁻² ∂n̂/∂r),   ∂a_s/∂v = k ρ⁻² ∂n̂/∂v
/// ∂a_s/∂a = β/ρ² (−2 cos a sin a n̂ + cos²a (−sin a û_r + cos a sin c û_t + cos a cos c û_h))
/// ∂a_s/∂c = β cos²a/ρ² (sin a cos c û_t − sin a sin c û_h),   ∂a_s/∂β = cos²a/ρ² n̂
/// ```
pub fn rhs_jacobians(x: &Vector6<f64>, u: &SailControl<f64>) -> Result<RhsJacobians> {
    steered_rhs_jacobians(x, &Steering::new(u))
}

/// [`rhs_jacobians`] with precomputed steering trigonometry.
pub fn steered_rhs_jacobians(x: &Vector6<f64>, s: &Steering<f64>) -> Result<RhsJacobians> {
    let u = &s.control;
    let r = Vector3::new(x[0], x[1], x[2]);
    let v = Vector3::new(x[3], x[4], x[5]);
    let fr = orbital_frame(x)?;
    let r2 = r.norm_squared();
    let rho = r2.sqrt();
    let h = r.cross(&v);
    let hn = h.norm();
    let (sa, ca) = s.cone_sc;
    let (sc, cc) = s.clock_sc;
    let n = fr.ur * ca + fr.ut * (sa * sc) + fr.uh * (sa * cc);
    let k = u.beta * ca * ca;
    let inv_r2 = 1.0 / r2;
    let acc_s = n * (k * inv_r2);
    let grav = -r / (r2 * rho);

    let eye = Matrix3::identity();
    let dgrav_dr = -eye / (r2 * rho) + r * r.transpose() * (3.0 / (r2 * r2 * rho));
    let dur_dr = (eye - fr.ur * fr.ur.transpose()) / rho;
    let ph = (eye - fr.uh * fr.uh.transpose()) / hn;
    let duh_dr = -ph * v.cross_matrix();
    let duh_dv = ph * r.cross_matrix();
    let uh_x = fr.uh.cross_matrix();
    let ur_x = fr.ur.cross_matrix();
    let dut_dr = uh_x * dur_dr - ur_x * duh_dr;
    let dut_dv = -ur_x * duh_dv;
    let dn_dr = dur_dr * ca + dut_dr * (sa * sc) + duh_dr * (sa * cc);
    let dn_dv = dut_dv * (sa * sc) + duh_dv * (sa * cc);
    let dacc_dr = dgrav_dr + (n * r.transpose() * (-2.0 * inv_r2 * inv_r2) + dn_dr * inv_r2) * k;
    let dacc_dv = dn_dv * (k * inv_r2);

    let dn_da = fr.ur * (-sa) + fr.ut * (ca * sc) + fr.uh * (ca * cc);
    let d_cone = (n * (-2.0 * ca * sa) + dn_da * (ca * ca)) * (u.beta * inv_r2);
    let d_clock = (fr.ut * (sa * cc) - fr.uh * (sa * sc)) * (k * inv_r2);
    let d_beta = n * (ca * ca * inv_r2);
    let acc = grav + acc_s;
    Ok(RhsJacobians {
        f: Vector6::new(v[0], v[1], v[2], acc[0], acc[1], acc[2]),
        dacc_dr,
        dacc_dv,
        dacc_du: Matrix3::from_columns(&[d_cone, d_clock, d_beta]),
    })
}
