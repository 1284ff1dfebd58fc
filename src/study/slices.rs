//! The departure slices of a `t0_sweep` study: its departure range cut into whole-day
//! windows, one cell each.

use crate::error::{Error, Result};
use crate::system::StarSystem;

/// One departure slice of a `t0_sweep` study: the t0 window of one cell.
#[derive(Debug, Clone, PartialEq)]
pub struct DepartureSlice {
    /// First departure date of the slice (TDB, `YYYY-MM-DDThh:mm:ss`).
    pub from: String,
    /// Last departure date of the slice (TDB, `YYYY-MM-DDThh:mm:ss`).
    pub to: String,
    /// `from` in days since the system epoch (2000-01-01 00:00:00 TDB).
    pub from_days: f64,
}

impl DepartureSlice {
    /// The cell key `t0_YYYYMMDD` of the slice's first date (`t0_mYYYYMMDD` before year 0).
    pub fn key(&self) -> String {
        let (sign, date) = match self.from.strip_prefix('-') {
            Some(rest) => ("m", rest),
            None => ("", self.from.as_str()),
        };
        let day = date.split('T').next().unwrap_or(date);
        format!("t0_{sign}{}", day.replace('-', ""))
    }
}

/// Largest number of departure slices of a `t0_sweep`.
pub const MAX_SLICES: usize = 1000;

/// The departure range `[from, to]` (TDB dates) of a `t0_sweep` cut into `n = ⌈(to −
/// from)/w⌉` consecutive slices of `w = slice_days` whole days: slice k is
/// `[from + k w, min(from + (k + 1) w, to)]`, so the slices tile the range, neighbours share
/// their boundary date and only the last one may be shorter. Refused (errors naming the
/// field, value and allowed range): a system without a calendar, malformed dates,
/// `to ≤ from`, `w < 1` or `w` longer than the range, more than [`MAX_SLICES`] slices.
pub fn departure_slices(
    system: &StarSystem,
    from: &str,
    to: &str,
    slice_days: i64,
) -> Result<Vec<DepartureSlice>> {
    if !system.has_calendar() {
        return Err(Error::invalid(
            "problem.system",
            system.name,
            "a system with a calendar for kind = \"t0_sweep\" (simple, solar, solar-jpl, \
             solar-jpl-long)",
        ));
    }
    let u = system.units();
    let lo = u.nd_to_days(system.time_of_date("study.departure_from", from)?);
    let hi = u.nd_to_days(system.time_of_date("study.departure_to", to)?);
    if hi <= lo {
        return Err(Error::invalid(
            "study.departure_to",
            format!("\"{to}\""),
            format!("a date after study.departure_from = \"{from}\""),
        ));
    }
    let range = hi - lo;
    if slice_days < 1 || slice_days as f64 > range {
        return Err(Error::invalid(
            "study.slice_days",
            slice_days,
            format!(
                "a whole number of days in [1, {}] (the departure range)",
                range.floor()
            ),
        ));
    }
    let w = slice_days as f64;
    // the slice count, robust to the round-off of a range that is a whole number of slices
    let n = ((range / w) - 1e-9).ceil().max(1.0) as usize;
    if n > MAX_SLICES {
        return Err(Error::invalid(
            "study.slice_days",
            slice_days,
            format!(
                "at least {} days ({MAX_SLICES} slices at most over the range)",
                (range / MAX_SLICES as f64).ceil()
            ),
        ));
    }
    let last = system.date_plus_days("study.departure_to", to, 0)?;
    (0..n)
        .map(|k| {
            let start =
                system.date_plus_days("study.departure_from", from, k as i64 * slice_days)?;
            let end = if k + 1 == n {
                last.clone()
            } else {
                system.date_plus_days("study.departure_from", from, (k as i64 + 1) * slice_days)?
            };
            Ok(DepartureSlice {
                from_days: u.nd_to_days(system.time_of_date("study.departure_from", &start)?),
                from: start,
                to: end,
            })
        })
        .collect()
}
