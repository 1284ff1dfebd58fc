//! The `transfer` problem file: TOML data and its validation (docs/transfer.md).
//!
//! Every field is checked before any propagation: a bad value is refused with an error
//! naming the field, the value and the allowed range ([`TransferConfig::to_problem`]).

use super::boundary::Boundary;
pub use super::problem::SolverConfig;
use super::problem::{Objective, TimeGrid, TransferProblem};
use crate::error::{Error, Result};
use crate::leg::LegShape;
use crate::system::ephemeris::Elements;
use crate::system::{sail, StarSystem};
use serde::{Deserialize, Serialize};

/// A transfer problem as written in its TOML file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TransferConfig {
    /// Problem kind; must be `"transfer"` when given.
    #[serde(default)]
    pub kind: Option<String>,
    /// `"min_time"` (c_sail fixed, time of flight free within its bounds) or `"min_beta"`
    /// (time of flight fixed, c_sail free).
    pub objective: String,
    /// Star system for bodies, calendar epochs and physical sail data; without it the
    /// problem is non-dimensional with μ = 1.
    #[serde(default)]
    pub system: Option<String>,
    /// The sail.
    #[serde(default)]
    pub sail: SailConfig,
    /// Departure boundary.
    pub start: BoundaryConfig,
    /// Arrival boundary.
    pub target: BoundaryConfig,
    /// Time of flight.
    pub time: TimeConfig,
    /// Transcription of the leg.
    #[serde(default)]
    pub leg: LegConfig,
    /// Solver and multi-start settings.
    #[serde(default)]
    pub solver: SolverConfig,
}

/// The sail strength: `c_sail` (non-dimensional characteristic acceleration, the lightness
/// number β of the acceleration `β cos²a / r² n̂`) or, with a system, the characteristic
/// acceleration at 1 AU in mm/s².
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SailConfig {
    /// Non-dimensional characteristic acceleration (β).
    #[serde(default)]
    pub c_sail: Option<f64>,
    /// Characteristic acceleration at 1 AU \[mm/s²\] (needs `system`).
    #[serde(default)]
    pub characteristic_acceleration_mm_s2: Option<f64>,
    /// Upper bound of c_sail for `min_beta` \[non-dimensional\] (default 1).
    #[serde(default)]
    pub c_sail_max: Option<f64>,
}

/// Classical elements of a boundary orbit (μ = 1, lengths in the problem's length unit).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ElementsConfig {
    /// Semi-major axis `a > 0`.
    pub a: f64,
    /// Eccentricity `0 ≤ e < 1`.
    #[serde(default)]
    pub e: f64,
    /// Inclination \[deg\].
    #[serde(default)]
    pub i_deg: f64,
    /// Right ascension of the ascending node \[deg\].
    #[serde(default)]
    pub raan_deg: f64,
    /// Argument of periapsis \[deg\].
    #[serde(default)]
    pub argp_deg: f64,
    /// True anomaly \[deg\] (the starting value when the phase is free).
    #[serde(default)]
    pub nu_deg: f64,
}

/// One boundary: exactly one of `state`, `elements`, `body`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundaryConfig {
    /// Cartesian state `[x, y, z, vx, vy, vz]` (non-dimensional).
    #[serde(default)]
    pub state: Option<Vec<f64>>,
    /// A point on a Keplerian orbit.
    #[serde(default)]
    pub elements: Option<ElementsConfig>,
    /// A planet of `system` (the start at `epoch`, the target at `epoch` + time of flight).
    #[serde(default)]
    pub body: Option<String>,
    /// Departure epoch of a body start: a TDB date `YYYY-MM-DD` of the system's calendar.
    #[serde(default)]
    pub epoch: Option<String>,
    /// Instead of `epoch`: the departure epoch is a decision variable between these two
    /// TDB dates (`["2030-01-01", "2031-12-31"]`; a window one synodic period long leaves it
    /// free, the ephemerides' geometry repeating with that period).
    #[serde(default)]
    pub epoch_window: Option<Vec<String>>,
    /// With `elements`: the phase on the orbit is a decision variable (the point may slide
    /// along the orbit; `nu_deg` is its starting value).
    #[serde(default)]
    pub free_phase: bool,
}

/// Time of flight: `tof` fixed, or `tof_min`/`tof_max` bounds.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeConfig {
    /// Fixed time of flight.
    #[serde(default)]
    pub tof: Option<f64>,
    /// Lower bound of the time of flight.
    #[serde(default)]
    pub tof_min: Option<f64>,
    /// Upper bound of the time of flight.
    #[serde(default)]
    pub tof_max: Option<f64>,
    /// Unit of the times: `"tu"` (default, non-dimensional) or `"days"` (needs `system`).
    #[serde(default)]
    pub unit: Option<String>,
}

/// The ZOH_α leg of the transfer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LegConfig {
    /// Number of constant-steering segments (default 10); every field has its default.
    pub n_seg: usize,
    /// Forward–backward cut α_cut ∈ \[0, 1\] (default 0.5).
    pub cut: f64,
    /// `"uniform"` (segments of equal length) or `"softmax"` (free segment shares).
    pub grid: String,
}

impl Default for LegConfig {
    fn default() -> Self {
        Self {
            n_seg: 10,
            cut: 0.5,
            grid: "uniform".to_owned(),
        }
    }
}

/// The departure epoch of a transfer \[TU since the system epoch\]: fixed, or free within a
/// window.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Departure {
    Fixed(f64),
    Window([f64; 2]),
}

/// Largest number of segments accepted.
pub const MAX_SEGMENTS: usize = 400;

/// Check that `v` is finite and, with `positive`, `> 0`.
fn finite(field: &str, v: f64, positive: bool) -> Result<f64> {
    if !v.is_finite() {
        return Err(Error::invalid(field, v, "a finite number"));
    }
    if positive && v <= 0.0 {
        return Err(Error::invalid(field, v, "> 0"));
    }
    Ok(v)
}

impl TransferConfig {
    /// Parse a problem file (no validation; see [`Self::to_problem`]).
    pub fn from_toml(text: &str) -> Result<Self> {
        toml::from_str(text).map_err(|e| {
            Error::invalid(
                "transfer file",
                e.message(),
                "valid TOML of the transfer schema (docs/transfer.md)",
            )
        })
    }

    /// The system named by `system`, if any.
    fn star_system(&self) -> Result<Option<StarSystem>> {
        self.system.as_deref().map(StarSystem::by_name).transpose()
    }

    /// Validate every field and build the problem.
    pub fn to_problem(&self) -> Result<TransferProblem> {
        if let Some(k) = &self.kind {
            if k != "transfer" {
                return Err(Error::invalid("kind", k, "\"transfer\""));
            }
        }
        let system = self.star_system()?;
        let objective = match self.objective.as_str() {
            "min_time" => Objective::MinTime,
            "min_beta" => Objective::MinBeta,
            o => {
                return Err(Error::invalid(
                    "objective",
                    o,
                    "\"min_time\" or \"min_beta\"",
                ))
            }
        };
        let (tof_min, tof_max) = self.time_bounds(system.as_ref())?;
        let c_sail = self.sail_strength(system.as_ref())?;
        let c_sail_max = finite("sail.c_sail_max", self.sail.c_sail_max.unwrap_or(1.0), true)?;
        match objective {
            Objective::MinTime if c_sail.is_none() => {
                return Err(Error::invalid(
                    "sail.c_sail",
                    "missing",
                    "a value > 0 for min_time (or sail.characteristic_acceleration_mm_s2 with a system)",
                ))
            }
            Objective::MinBeta if tof_min != tof_max => {
                return Err(Error::invalid(
                    "time.tof",
                    format!("[{tof_min}, {tof_max}]"),
                    "a fixed time of flight (time.tof) for min_beta",
                ))
            }
            _ => {}
        }
        if let Some(c) = c_sail {
            if c > c_sail_max {
                return Err(Error::invalid(
                    "sail.c_sail",
                    c,
                    format!("≤ sail.c_sail_max = {c_sail_max}"),
                ));
            }
        }
        let departure = self.departure(system.as_ref())?;
        let start = self.boundary("start", &self.start, system.as_ref(), departure)?;
        let target = self.boundary("target", &self.target, system.as_ref(), departure)?;
        let l = &self.leg;
        if l.n_seg == 0 || l.n_seg > MAX_SEGMENTS {
            return Err(Error::invalid(
                "leg.n_seg",
                l.n_seg,
                format!("1 ≤ n_seg ≤ {MAX_SEGMENTS}"),
            ));
        }
        let shape = LegShape::new(l.n_seg, l.cut)
            .map_err(|_| Error::invalid("leg.cut", l.cut, "0 ≤ cut ≤ 1"))?;
        let grid = match l.grid.as_str() {
            "uniform" => TimeGrid::Uniform,
            "softmax" => TimeGrid::Softmax,
            g => return Err(Error::invalid("leg.grid", g, "\"uniform\" or \"softmax\"")),
        };
        let s = &self.solver;
        if s.trials == 0 {
            return Err(Error::invalid("solver.trials", 0, "≥ 1"));
        }
        for (field, v) in [
            ("solver.tol", s.tol),
            ("solver.integrator_tol", s.integrator_tol),
            ("solver.validation_tol", s.validation_tol),
            ("solver.feasibility_tol", s.feasibility_tol),
        ] {
            if !(v > 0.0 && v < 1.0) {
                return Err(Error::invalid(field, v, "0 < value < 1"));
            }
        }
        if s.max_iter == 0 {
            return Err(Error::invalid("solver.max_iter", 0, "≥ 1"));
        }
        let exact_hessian = match s.hessian.as_str() {
            "exact" => true,
            "lbfgs" => false,
            h => {
                return Err(Error::invalid(
                    "solver.hessian",
                    h,
                    "\"exact\" or \"lbfgs\"",
                ))
            }
        };
        Ok(TransferProblem {
            objective,
            c_sail,
            c_sail_max,
            start,
            target,
            tof_min,
            tof_max,
            shape,
            grid,
            exact_hessian,
            settings: s.clone(),
            departure_epoch: match departure {
                Departure::Fixed(t) => t,
                Departure::Window(w) => w[0],
            },
            system,
        })
    }

    /// `(tof_min, tof_max)` in TU.
    fn time_bounds(&self, system: Option<&StarSystem>) -> Result<(f64, f64)> {
        let t = &self.time;
        let scale = match t.unit.as_deref().unwrap_or("tu") {
            "tu" => 1.0,
            "days" => match system {
                Some(s) => 1.0 / s.units().time_days(),
                None => {
                    return Err(Error::invalid(
                        "time.unit",
                        "days",
                        "\"tu\" without a system (days need `system`)",
                    ))
                }
            },
            u => return Err(Error::invalid("time.unit", u, "\"tu\" or \"days\"")),
        };
        let (lo, hi) = match (t.tof, t.tof_min, t.tof_max) {
            (Some(tof), None, None) => {
                let tof = finite("time.tof", tof, true)?;
                (tof, tof)
            }
            (None, Some(lo), Some(hi)) => {
                let lo = finite("time.tof_min", lo, true)?;
                let hi = finite("time.tof_max", hi, true)?;
                if hi < lo {
                    return Err(Error::invalid(
                        "time.tof_max",
                        hi,
                        format!("≥ time.tof_min = {lo}"),
                    ));
                }
                (lo, hi)
            }
            _ => {
                return Err(Error::invalid(
                    "time",
                    format!(
                        "tof = {:?}, tof_min = {:?}, tof_max = {:?}",
                        t.tof, t.tof_min, t.tof_max
                    ),
                    "either `tof` alone or both `tof_min` and `tof_max`",
                ))
            }
        };
        Ok((lo * scale, hi * scale))
    }

    /// The fixed c_sail, if given.
    fn sail_strength(&self, system: Option<&StarSystem>) -> Result<Option<f64>> {
        match (
            self.sail.c_sail,
            self.sail.characteristic_acceleration_mm_s2,
        ) {
            (Some(_), Some(_)) => Err(Error::invalid(
                "sail",
                "c_sail and characteristic_acceleration_mm_s2",
                "one of the two",
            )),
            (Some(c), None) => finite("sail.c_sail", c, true).map(Some),
            (None, Some(a)) => {
                let a = finite("sail.characteristic_acceleration_mm_s2", a, true)?;
                match system {
                    Some(s) => Ok(Some(a / sail::characteristic_acceleration_mm_s2(s, 1.0))),
                    None => Err(Error::invalid(
                        "sail.characteristic_acceleration_mm_s2",
                        a,
                        "only with `system` (otherwise give sail.c_sail)",
                    )),
                }
            }
            (None, None) => Ok(None),
        }
    }

    /// The departure epoch \[TU since the system epoch\] of a body start (0 without one),
    /// or its window.
    fn departure(&self, system: Option<&StarSystem>) -> Result<Departure> {
        if let Some(e) = &self.target.epoch {
            return Err(Error::invalid(
                "target.epoch",
                e,
                "no epoch on the target (it is start.epoch + time of flight)",
            ));
        }
        if self.target.epoch_window.is_some() {
            return Err(Error::invalid(
                "target.epoch_window",
                format!("{:?}", self.target.epoch_window),
                "no window on the target (bound the time of flight, or the start's epoch)",
            ));
        }
        let date = |field: &str, d: &str| match system {
            Some(s) => s.time_of_date(field, d),
            None => Err(Error::invalid(field, d, "only with `system`")),
        };
        match (&self.start.epoch, &self.start.epoch_window) {
            (None, None) => Ok(Departure::Fixed(0.0)),
            (Some(d), None) => date("start.epoch", d).map(Departure::Fixed),
            (Some(_), Some(_)) => Err(Error::invalid(
                "start.epoch_window",
                "given with start.epoch",
                "one of `epoch` (fixed) and `epoch_window` (free within it)",
            )),
            (None, Some(w)) => {
                if w.len() != 2 {
                    return Err(Error::invalid(
                        "start.epoch_window",
                        format!("{} dates", w.len()),
                        "two TDB dates [earliest, latest]",
                    ));
                }
                let lo = date("start.epoch_window[0]", &w[0])?;
                let hi = date("start.epoch_window[1]", &w[1])?;
                if hi <= lo {
                    return Err(Error::invalid(
                        "start.epoch_window[1]",
                        &w[1],
                        format!("a date after start.epoch_window[0] = {}", w[0]),
                    ));
                }
                Ok(Departure::Window([lo, hi]))
            }
        }
    }

    /// Validate one boundary and build it.
    fn boundary(
        &self,
        side: &str,
        b: &BoundaryConfig,
        system: Option<&StarSystem>,
        departure: Departure,
    ) -> Result<Boundary> {
        let given = [b.state.is_some(), b.elements.is_some(), b.body.is_some()];
        if given.iter().filter(|&&g| g).count() != 1 {
            return Err(Error::invalid(
                side,
                format!(
                    "state: {}, elements: {}, body: {}",
                    given[0], given[1], given[2]
                ),
                "exactly one of `state`, `elements`, `body`",
            ));
        }
        if b.free_phase && b.elements.is_none() {
            return Err(Error::invalid(
                format!("{side}.free_phase"),
                true,
                "only with `elements`",
            ));
        }
        if b.epoch.is_some() && b.body.is_none() {
            return Err(Error::invalid(
                format!("{side}.epoch"),
                b.epoch.as_deref().unwrap_or(""),
                "only with `body`",
            ));
        }
        if b.epoch_window.is_some() && b.body.is_none() {
            return Err(Error::invalid(
                format!("{side}.epoch_window"),
                format!("{:?}", b.epoch_window),
                "only with `body`",
            ));
        }
        if let Some(x) = &b.state {
            if x.len() != 6 {
                return Err(Error::invalid(
                    format!("{side}.state"),
                    format!("{} numbers", x.len()),
                    "6 numbers [x, y, z, vx, vy, vz]",
                ));
            }
            for (d, v) in x.iter().enumerate() {
                finite(&format!("{side}.state[{d}]"), *v, false)?;
            }
            let s = nalgebra::Vector6::from_column_slice(x);
            let r = s.fixed_rows::<3>(0).norm();
            let h = s.fixed_rows::<3>(0).cross(&s.fixed_rows::<3>(3)).norm();
            if r == 0.0 || h == 0.0 {
                return Err(Error::invalid(
                    format!("{side}.state"),
                    format!("{x:?}"),
                    "|r| > 0 and r × v ≠ 0 (the sail frame must exist)",
                ));
            }
            return Ok(Boundary::Fixed(s));
        }
        if let Some(el) = &b.elements {
            let f = |n: &str, v: f64| finite(&format!("{side}.elements.{n}"), v, false);
            let a = finite(&format!("{side}.elements.a"), el.a, true)?;
            let e = f("e", el.e)?;
            if !(0.0..1.0).contains(&e) {
                return Err(Error::invalid(format!("{side}.elements.e"), e, "0 ≤ e < 1"));
            }
            let deg = std::f64::consts::PI / 180.0;
            let elements = Elements {
                a,
                e,
                i: f("i_deg", el.i_deg)? * deg,
                raan: f("raan_deg", el.raan_deg)? * deg,
                argp: f("argp_deg", el.argp_deg)? * deg,
                nu0: f("nu_deg", el.nu_deg)? * deg,
            };
            return Ok(if b.free_phase {
                Boundary::Phase { elements }
            } else {
                Boundary::Fixed(elements.state_at(0.0).rv())
            });
        }
        let name = b.body.as_deref().unwrap_or_default();
        let Some(sys) = system else {
            return Err(Error::invalid(
                format!("{side}.body"),
                name,
                "only with `system`",
            ));
        };
        let planet = sys.planet(name)?.clone();
        if side == "start" {
            if b.epoch.is_none() && b.epoch_window.is_none() {
                return Err(Error::invalid(
                    "start.epoch",
                    "missing",
                    "a TDB date YYYY-MM-DD (or start.epoch_window) with a body start",
                ));
            }
            Ok(match departure {
                Departure::Fixed(t) => Boundary::Fixed(planet.state_at(t).rv()),
                Departure::Window(window) => Boundary::Departure {
                    planet: Box::new(planet),
                    window,
                },
            })
        } else {
            Ok(Boundary::Moving {
                planet: Box::new(planet),
                epoch: match departure {
                    Departure::Fixed(t) => t,
                    Departure::Window(_) => 0.0,
                },
            })
        }
    }
}
