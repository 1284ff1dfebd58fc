//! The one scalar trait of the crate.
//!
//! [`Scalar`] is any `num_dual::DualNum` whose primitive is `f64` and which is `Copy`:
//! `f64`, `Dual64`, `DualSVec64<N>`, `HyperDual64`, `Dual2_64`, … The physics is written once
//! over it; the analytic Jacobians are written for `f64` and checked against AD.

use num_dual::DualNum;

/// A real number or a (hyper-)dual number over `f64`.
pub trait Scalar: DualNum<Primitive = f64> + Copy {}

impl<T: DualNum<Primitive = f64> + Copy> Scalar for T {}

/// The real part of any [`Scalar`].
#[inline]
pub fn re<D: Scalar>(x: D) -> f64 {
    x.re()
}

/// Lift an `f64` constant into the scalar type.
#[inline]
pub fn c<D: Scalar>(x: f64) -> D {
    D::from(x)
}
