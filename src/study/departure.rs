//! Where a cell's reported solution departs: its epoch as a date and its place in the
//! cell's departure window.

use super::cells::CellSpec;
use crate::error::Result;
use serde::Serialize;

/// The departure of a cell's reported solution: its epoch t0 and where it lies in the
/// cell's t0 window (a departure on the window's edge means the slice's optimum is cut
/// off by the slice: the unconstrained optimum lies beyond it).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Departure {
    /// TDB date `YYYY-MM-DDThh:mm:ss` (truncated to the second).
    pub date: String,
    /// Days since the system epoch (2000-01-01 00:00:00 TDB).
    pub days: f64,
    /// Julian epoch `2000 + (JD − 2451545.0)/365.25` (decimal year; JD on TDB, so J2000.0
    /// is 2000-01-01 12:00 TDB, half a day after the system epoch).
    pub julian_year: f64,
    /// `start`, `end` (within [`EDGE_TOL_DAYS`] of the window's first or last date) or `no`.
    pub at_edge: &'static str,
}

/// A departure within this many days of a window end counts as on the edge.
pub const EDGE_TOL_DAYS: f64 = 1e-3;

impl Departure {
    /// The departure of the decision vector `x` of the chain of `cell`; `None` for a system
    /// without a calendar.
    pub fn of(cell: &CellSpec, x: &[f64]) -> Result<Option<Departure>> {
        let chain = cell.problem.to_chain()?;
        let t0 = x[chain.layout().t0()];
        let u = chain.system.units();
        let Some(date) = chain.system.calendar_date(t0) else {
            return Ok(None);
        };
        let days = u.nd_to_days(t0);
        let near = |w: f64| (u.nd_to_days(w) - days).abs() <= EDGE_TOL_DAYS;
        Ok(Some(Departure {
            date: date.split(['.', ' ']).next().unwrap_or(&date).to_string(),
            days,
            julian_year: 2000.0 + (days - 0.5) / 365.25,
            at_edge: if near(chain.t0_window.0) {
                "start"
            } else if near(chain.t0_window.1) {
                "end"
            } else {
                "no"
            },
        }))
    }
}
