//! Nonlinear programming (docs/nlp.md).
//!
//! The cycler NLP (minimise β subject to the leg-matching, flyby, time and bound
//! constraints) is solved with IPOPT. [`ipopt`] is a thin, safe wrapper over Ipopt's C
//! interface: problems implement [`ipopt::NlpProblem`] (sparse constraint Jacobian with
//! its exact sparsity pattern, optional exact Hessian, limited-memory quasi-Newton
//! otherwise) and are solved with [`ipopt::solve`].

pub mod guess;
pub mod hessian;
pub mod ipopt;
pub mod multistart;
pub mod problem;
#[cfg(feature = "ripopt")]
pub mod ripopt;
pub mod solve;
pub mod steering;
pub mod validate;
pub mod warm_start;
