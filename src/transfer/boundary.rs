//! The two ends of a transfer: a fixed state, a point sliding on a Keplerian orbit, or a
//! planet met at the arrival epoch (docs/transfer.md).
//!
//! Each boundary state is a function `x(s)` of at most one scalar `s`:
//! ```text
//! Fixed:   x = x̄                                   (no parameter)
//! Phase:   x(τ) = kepler(elements, τ)              (τ: time along the orbit from ν₀, a decision variable)
//! Moving:  x(T) = planet(t_dep + T)                (T: the time of flight; with a free
//!                                                   departure also t_dep, a decision variable)
//! Departure: x(t) = planet(t)                      (t: the departure epoch, a decision
//!                                                   variable within its window)
//! ```
//! with `dx/ds = [v; a]` and `d²x/ds² = [a; ȧ]` (exact, by a second-order dual number
//! through the same generic ephemeris code).

use crate::scalar::Scalar;
use crate::system::ephemeris::Elements;
use crate::system::Planet;
use nalgebra::Vector6;
use num_dual::Dual2_64;

/// One end of a transfer.
#[derive(Debug, Clone, PartialEq)]
pub enum Boundary {
    /// A fixed Cartesian state.
    Fixed(Vector6<f64>),
    /// A point on a Keplerian orbit (μ = 1) whose phase is free: the state `τ` TU after the
    /// orbit's epoch point (true anomaly `ν₀`).
    Phase {
        /// The orbit, with the starting true anomaly.
        elements: Elements,
    },
    /// A planet, met where it is at `epoch + s` (rendezvous target): `s = T` after a fixed
    /// departure at `epoch`, or `s = t_dep + T` with `epoch = 0` after a free one.
    Moving {
        /// The planet (its ephemeris).
        planet: Box<Planet>,
        /// The fixed departure epoch \[TU since the system epoch\] (0 when it is free).
        epoch: f64,
    },
    /// A planet left at a free departure epoch `t ∈ window` (a decision variable): the
    /// state `planet(t)`.
    Departure {
        /// The planet (its ephemeris).
        planet: Box<Planet>,
        /// Earliest and latest departure epoch \[TU since the system epoch\].
        window: [f64; 2],
    },
}

/// A boundary state with its first and second derivative along its parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundaryState {
    /// `x(s)`.
    pub x: Vector6<f64>,
    /// `dx/ds`.
    pub dx: Vector6<f64>,
    /// `d²x/ds²`.
    pub d2x: Vector6<f64>,
}

impl Boundary {
    /// The state `x(s)` for any scalar `s` (ignored for [`Boundary::Fixed`]): the one
    /// definition of the boundary, differentiated by [`Self::eval`] and by the AD checks.
    pub fn state<D: Scalar>(&self, s: D) -> Vector6<D> {
        match self {
            Boundary::Fixed(x) => x.map(D::from),
            Boundary::Phase { elements } => elements.state_at(s).rv(),
            Boundary::Moving { planet, epoch } => planet.state_at(s + D::from(*epoch)).rv(),
            Boundary::Departure { planet, .. } => planet.state_at(s).rv(),
        }
    }

    /// The state at parameter `s` (ignored for [`Boundary::Fixed`]) and its derivatives.
    pub fn eval(&self, s: f64) -> BoundaryState {
        if let Boundary::Fixed(x) = self {
            return BoundaryState {
                x: *x,
                dx: Vector6::zeros(),
                d2x: Vector6::zeros(),
            };
        }
        let x = self.state(Dual2_64::new(s, 1.0, 0.0));
        BoundaryState {
            x: x.map(|d| d.re),
            dx: x.map(|d| d.v1),
            d2x: x.map(|d| d.v2),
        }
    }

    /// The period of the orbit of a sliding or moving boundary \[TU\].
    pub fn period(&self) -> Option<f64> {
        match self {
            Boundary::Fixed(_) => None,
            Boundary::Phase { elements } => Some(elements.period()),
            Boundary::Moving { planet, .. } | Boundary::Departure { planet, .. } => {
                Some(planet.period())
            }
        }
    }
}
