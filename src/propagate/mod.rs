//! Propagation: an adaptive DOP853 integrator over fixed-size states, and the variational
//! (state transition matrix) propagation of one ZOH sail segment.
//!
//! We write our own DOP853 rather than use a crate: the crates available allocate per step
//! (they store every output point) and are not generic over dual numbers. Ours works on any
//! `nalgebra::SMatrix<D, R, C>` with `D: Scalar` — the 6-state for AD checks, the 6×10
//! augmented state `[x | Φ | Ψ]` for the production Jacobians — and keeps its stages in a
//! stack array: no heap allocation per step.

pub mod dop853;
pub mod segment;
mod tableau;

pub use dop853::{integrate, IntegrationStats, Leading, OdeState, Tolerances};
pub use segment::{
    pair_index, propagate_adjoint_second_order, propagate_segment, propagate_segment_hinted,
    propagate_segment_stm, propagate_variational, sample_segment, SegmentStm, SECOND_ORDER_PAIRS,
};
