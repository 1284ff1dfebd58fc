//! Sail transfers: one ZOH_α leg from a start state to a target state, in minimum time or
//! with the weakest sail (docs/transfer.md), and the TOPS solar-sail problems ([`tops`]).
//!
//! ```text
//! TOML (config) → TransferProblem (problem) → NLP (nlp) → seeded multi-start with IPOPT (solve)
//!               → independent tight re-propagation of every final point → JSON (report)
//! ```

pub mod boundary;
pub mod config;
#[cfg(feature = "plots")]
pub mod figures;
pub mod nlp;
pub mod problem;
pub mod report;
pub mod solve;
pub mod tops;

pub use config::TransferConfig;
pub use nlp::TransferNlp;
pub use problem::{Objective, SolverConfig, TimeGrid, TransferProblem};
pub use report::TransferReport;
pub use solve::{solve, MultiStart, TransferValidation, Trial};
