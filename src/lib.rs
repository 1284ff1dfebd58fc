//! # sailcycler
//!
//! Design of solar-sail cycler orbits: the weakest sail (minimum lightness number β)
//! that makes a multi-leg, multi-flyby cycler exist.
//!
//! The data flow follows the method of `docs/` (start at `docs/README.md`):
//!
//! ```text
//! system data → ephemerides → dynamics → propagation → leg (ZOH_α) → chain → NLP → studies
//! ```
//!
//! Every function that carries physics is written once over [`Scalar`], a
//! `num_dual::DualNum` with `f64` primitive, so that every hand-derived Jacobian
//! is checked against forward-mode automatic differentiation.

pub mod chain;
pub mod check;
pub mod config;
pub mod dynamics;
pub mod error;
pub mod kepler;
pub mod lambert;
pub mod leg;
pub mod mit;
pub mod nlp;
pub mod propagate;
pub mod report;
pub mod scalar;
pub mod system;
pub mod units;

pub use error::{Error, Result};
pub use scalar::Scalar;
pub mod study;
