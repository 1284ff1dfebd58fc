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
//!
//! Solving a problem: [`Problem`] → [`Problem::solve`] with [`SolveOptions`] → [`Solution`]
//! (the module [`problem`] has an example). Underneath, the chain of a problem file, its constraints at a point, and one column of their
//! Jacobian twice — analytic, and by a dual number through the same generic code:
//!
//! ```
//! use num_dual::Dual64;
//! use sailcycler::config::ProblemConfig;
//!
//! let cfg = ProblemConfig::from_toml(
//!     r#"system = "simple"
//!        sequence = ["Earth", "Mars", "Earth"]
//!        n_seg = 4
//!        cut = 0.5
//!        t_max = { synodic_periods = 2 }"#,
//! )?;
//! let chain = cfg.to_chain()?;
//! let x = sailcycler::check::random_chain_point(&chain, 1);
//! let g = chain.constraints(&x, &chain.tol)?;
//! assert_eq!(g.len(), chain.rows().len());
//!
//! // ∂g/∂β: the analytic Jacobian (its β column) vs forward-mode AD
//! let beta = chain.layout().beta();
//! let mut jac = vec![0.0; chain.jacobian_structure().len()];
//! chain.jacobian_values(&x, &mut jac, &mut Vec::new())?;
//! let xd: Vec<Dual64> = x
//!     .iter()
//!     .enumerate()
//!     .map(|(i, &v)| Dual64::new(v, if i == beta { 1.0 } else { 0.0 }))
//!     .collect();
//! let gd = chain.constraints(&xd, &chain.tol)?;
//! for (&(row, col), v) in chain.jacobian_structure().iter().zip(&jac) {
//!     if col == beta {
//!         assert!((v - gd[row].eps).abs() <= 1e-6 * (1.0 + v.abs()));
//!     }
//! }
//! # Ok::<(), sailcycler::Error>(())
//! ```

#![deny(missing_docs)]

pub mod ballistic;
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
pub mod problem;
pub mod propagate;
pub mod report;
pub mod scalar;
pub mod system;
pub mod units;

pub use error::{Error, Result};
pub use nlp::multistart::{Executor, TrialEvent};
pub use problem::{Problem, Solution, SolveOptions, SolveTolerances};
pub use scalar::Scalar;
pub mod study;
pub mod transfer;
