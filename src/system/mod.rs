//! Star systems and their planets (docs/data.md), as data in the crate.
//!
//! Five systems: `simple` (circular-coplanar Earth and Mars, Mars' semi-major axis chosen
//! so that 8 Mars orbits = 15 Earth orbits), `solar` (Venus, Earth, Mars on fixed ellipses),
//! `solar-jpl` and `solar-jpl-long` (Mercury–Neptune on JPL's approximate elements with
//! secular rates, Table 1 and Table 2 of Standish, [`jpl`]) and `altaira` (Yavin, Eden; the
//! GTOC 13 system). Time is measured in TU from the system epoch: 2000-01-01 00:00:00 TDB
//! for `simple`, `solar` and the JPL systems, "t = 0" for `altaira`.

pub mod ephemeris;
pub mod jpl;
pub mod sail;

use crate::error::{Error, Result};
use crate::scalar::Scalar;
use crate::units::Units;
use ephemeris::{BodyState, Elements};
use jpl::{JplOrbit, JplTable};

/// How a planet's state is computed.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub enum Ephemeris {
    /// The fixed two-body ellipse of [`Planet::elements`].
    TwoBody,
    /// JPL approximate elements with secular rates ([`jpl`]).
    Jpl(JplOrbit),
}

/// A planet: gravitational parameter, radius and orbit.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Planet {
    /// Name, e.g. "Earth".
    pub name: &'static str,
    /// Gravitational parameter μ_k [km³/s²].
    pub mu_km3_s2: f64,
    /// Radius R_k \[km\].
    pub radius_km: f64,
    /// Orbital elements at the system epoch: the orbit itself for [`Ephemeris::TwoBody`],
    /// the mean elements at t = 0 for a JPL planet (reference size and phase only).
    pub elements: Elements,
    /// How [`Planet::state_at`] is computed.
    pub ephemeris: Ephemeris,
}

impl Planet {
    /// Non-dimensional state (position, velocity, acceleration) at `t` [TU since epoch];
    /// velocity and acceleration are the time derivatives of the position.
    pub fn state_at<D: Scalar>(&self, t: D) -> BodyState<D> {
        match &self.ephemeris {
            Ephemeris::TwoBody => self.elements.state_at(t),
            Ephemeris::Jpl(orbit) => orbit.state_at(t),
        }
    }
    /// Orbital period \[TU\] (for a JPL planet the sidereal period `2π/L̇`).
    pub fn period(&self) -> f64 {
        match &self.ephemeris {
            Ephemeris::TwoBody => self.elements.period(),
            Ephemeris::Jpl(orbit) => orbit.period(),
        }
    }
    /// Interval of validity of the ephemeris [TU since epoch], `None` for all times.
    pub fn validity(&self) -> Option<(f64, f64)> {
        match &self.ephemeris {
            Ephemeris::TwoBody => None,
            Ephemeris::Jpl(orbit) => Some(orbit.validity()),
        }
    }
}

/// A star system: the star's μ*, its radiation pressure at 1 AU and its planets.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StarSystem {
    /// Name: one of [`SYSTEM_NAMES`].
    pub name: &'static str,
    /// μ* [km³/s²].
    pub mu_km3_s2: f64,
    /// Radiation pressure C at r0 = 1 AU [N/m²].
    pub pressure_n_m2: f64,
    /// Calendar epoch (TDB) of t = 0 as (year, month, day), if the system has a calendar.
    pub calendar_epoch: Option<(i32, u8, u8)>,
    /// Planets of the system.
    pub planets: Vec<Planet>,
}

/// Names of the built-in systems.
pub const SYSTEM_NAMES: [&str; 5] = ["simple", "solar", "solar-jpl", "solar-jpl-long", "altaira"];

/// μ* of the Sun [km³/s²] (the `simple`, `solar` and JPL systems).
const SUN_MU: f64 = 1.32712e11;
/// Radiation pressure at 1 AU [N/m²] (the same systems).
const SUN_PRESSURE: f64 = 4.5600e-6;

/// Planets of the JPL systems: name, μ_k [km³/s²], equatorial radius R_k [km]. Venus, Earth
/// and Mars carry the values of `solar`; Mercury and Jupiter–Neptune the planet (not system)
/// GM of JPL's planetary physical parameters and the IAU equatorial radii.
const JPL_PLANETS: [(&str, f64, f64); 8] = [
    ("Mercury", 2.20319e4, 2439.7),
    ("Venus", 3.24859e5, 6052.0),
    ("Earth", 3.98600e5, 6378.0),
    ("Mars", 4.28280e4, 3397.0),
    ("Jupiter", 1.26687e8, 71492.0),
    ("Saturn", 3.79312e7, 60268.0),
    ("Uranus", 5.79395e6, 25559.0),
    ("Neptune", 6.83510e6, 24764.0),
];

/// The Sun with Mercury–Neptune on the JPL approximate elements of `table`.
fn jpl_system(name: &'static str, table: JplTable) -> StarSystem {
    let tu_days = Units::new(SUN_MU).time_days();
    let planets = JPL_PLANETS
        .iter()
        .map(|&(planet, mu, radius)| {
            let orbit = JplOrbit::new(table, planet, tu_days)
                .expect("every JPL planet has a row in both tables");
            Planet {
                name: planet,
                mu_km3_s2: mu,
                radius_km: radius,
                elements: orbit.elements_at_epoch(),
                ephemeris: Ephemeris::Jpl(orbit),
            }
        })
        .collect();
    StarSystem {
        name,
        mu_km3_s2: SUN_MU,
        pressure_n_m2: SUN_PRESSURE,
        calendar_epoch: Some((2000, 1, 1)),
        planets,
    }
}

/// μ_k of the Earth [km³/s²] (`simple` and `solar`).
const EARTH_MU: f64 = 3.98600e5;
/// μ_k of Mars [km³/s²] (`simple` and `solar`).
const MARS_MU: f64 = 4.28280e4;

/// `simple`: the Sun with the Earth and Mars on circular, coplanar orbits.
fn simple_system() -> StarSystem {
    StarSystem {
        name: "simple",
        mu_km3_s2: SUN_MU,
        pressure_n_m2: SUN_PRESSURE,
        calendar_epoch: Some((2000, 1, 1)),
        planets: vec![
            Planet {
                name: "Earth",
                mu_km3_s2: EARTH_MU,
                radius_km: 6378.0,
                elements: circular(1.0, -5.07716e-02),
                ephemeris: Ephemeris::TwoBody,
            },
            Planet {
                name: "Mars",
                mu_km3_s2: MARS_MU,
                radius_km: 3397.0,
                elements: circular(1.5206, -1.07259),
                ephemeris: Ephemeris::TwoBody,
            },
        ],
    }
}

/// `solar`: the Sun with Venus, the Earth and Mars on fixed Keplerian elements (two-body
/// ephemerides).
fn solar_system() -> StarSystem {
    StarSystem {
        name: "solar",
        mu_km3_s2: SUN_MU,
        pressure_n_m2: SUN_PRESSURE,
        calendar_epoch: Some((2000, 1, 1)),
        planets: vec![
            Planet {
                name: "Venus",
                mu_km3_s2: 3.24859e5,
                radius_km: 6052.0,
                elements: Elements {
                    a: 0.723337,
                    e: 0.00676604,
                    i: 0.0592447,
                    raan: 1.33706,
                    argp: 0.959853,
                    nu0: 2.54619,
                },
                ephemeris: Ephemeris::TwoBody,
            },
            Planet {
                name: "Earth",
                mu_km3_s2: EARTH_MU,
                radius_km: 6378.0,
                elements: Elements {
                    a: 1.0,
                    e: 1.66998e-02,
                    i: -5.90174e-05,
                    raan: 0.0,
                    argp: 1.79807,
                    nu0: -5.07716e-02,
                },
                ephemeris: Ephemeris::TwoBody,
            },
            Planet {
                name: "Mars",
                mu_km3_s2: MARS_MU,
                radius_km: 3397.0,
                elements: Elements {
                    a: 1.52372,
                    e: 0.0934146,
                    i: 0.0322463,
                    raan: 0.863649,
                    argp: -1.27953,
                    nu0: -1.07259,
                },
                ephemeris: Ephemeris::TwoBody,
            },
        ],
    }
}

/// `altaira`: Yavin and Eden about the system's star, on fixed Keplerian elements.
fn altaira_system() -> StarSystem {
    StarSystem {
        name: "altaira",
        mu_km3_s2: 1.39348e11,
        pressure_n_m2: 5.4026e-6,
        calendar_epoch: None,
        planets: vec![
            Planet {
                name: "Yavin",
                mu_km3_s2: 6.36304e6,
                radius_km: 18013.2,
                elements: Elements {
                    a: 0.859158,
                    e: 0.05,
                    i: 0.0523599,
                    raan: 1.92857,
                    argp: 2.58544,
                    nu0: 2.75018,
                },
                ephemeris: Ephemeris::TwoBody,
            },
            Planet {
                name: "Eden",
                mu_km3_s2: 4.43854e5,
                radius_km: 6697.4,
                elements: Elements {
                    a: 1.2,
                    e: 0.007,
                    i: 0.0174533,
                    raan: 1.87574,
                    argp: 6.21700,
                    nu0: 0.916850,
                },
                ephemeris: Ephemeris::TwoBody,
            },
        ],
    }
}

fn circular(a: f64, nu0: f64) -> Elements {
    Elements {
        a,
        e: 0.0,
        i: 0.0,
        raan: 0.0,
        argp: 0.0,
        nu0,
    }
}

/// `when` as a TDB date `YYYY-MM-DDThh:mm:ss` (proleptic Gregorian, a leading `-` for a
/// negative year), the form [`StarSystem::time_of_date`] reads.
fn tdb_date(when: hifitime::Epoch) -> String {
    let (y, mo, d, h, mi, s, _) = when.to_gregorian(hifitime::TimeScale::TDB);
    let sign = if y < 0 { "-" } else { "" };
    let y = y.unsigned_abs();
    format!("{sign}{y:04}-{mo:02}-{d:02}T{h:02}:{mi:02}:{s:02}")
}

impl StarSystem {
    /// The built-in system called `name` (docs/data.md).
    pub fn by_name(name: &str) -> Result<StarSystem> {
        let sys = match name {
            "simple" => simple_system(),
            "solar" => solar_system(),
            "solar-jpl" => jpl_system("solar-jpl", JplTable::One),
            "solar-jpl-long" => jpl_system("solar-jpl-long", JplTable::Two),
            "altaira" => altaira_system(),
            other => {
                return Err(Error::Unknown {
                    kind: "system",
                    name: other.to_string(),
                    known: SYSTEM_NAMES.join(", "),
                })
            }
        };
        Ok(sys)
    }

    /// Unit system of this star.
    pub fn units(&self) -> Units {
        Units::new(self.mu_km3_s2)
    }

    /// The planet called `name` (case-insensitive).
    pub fn planet(&self, name: &str) -> Result<&Planet> {
        self.planets
            .iter()
            .find(|p| p.name.eq_ignore_ascii_case(name))
            .ok_or_else(|| Error::Unknown {
                kind: "planet",
                name: format!("{name} (in system `{}`)", self.name),
                known: self
                    .planets
                    .iter()
                    .map(|p| p.name)
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }

    /// Synodic period `1/|1/T_A − 1/T_B|` of two planets \[TU\].
    pub fn synodic_period(&self, a: &str, b: &str) -> Result<f64> {
        let ta = self.planet(a)?.period();
        let tb = self.planet(b)?.period();
        if (1.0 / ta - 1.0 / tb).abs() < 1e-15 {
            return Err(Error::invalid(
                "planets",
                format!("{a}, {b}"),
                "two planets with different periods",
            ));
        }
        Ok(1.0 / (1.0 / ta - 1.0 / tb).abs())
    }

    /// The calendar epoch of t = 0 (00:00:00 TDB of [`Self::calendar_epoch`]).
    fn epoch(&self) -> Option<hifitime::Epoch> {
        let (y, m, d) = self.calendar_epoch?;
        Some(hifitime::Epoch::from_gregorian_hms(
            y,
            m,
            d,
            0,
            0,
            0,
            hifitime::TimeScale::TDB,
        ))
    }

    /// Time [TU since the epoch] of a TDB calendar date `YYYY-MM-DD` or
    /// `YYYY-MM-DDThh:mm:ss` (proleptic Gregorian; the year may be negative), converted
    /// exactly with `hifitime`: `t = (date − epoch) [s] / TU [s]`. Errors name `field`: a
    /// malformed or impossible date, or a system without a calendar.
    pub fn time_of_date(&self, field: &str, date: &str) -> Result<f64> {
        let (when, epoch) = self.parse_date(field, date)?;
        Ok((when - epoch).to_seconds() / self.units().time_s())
    }

    /// `true` for a system whose t = 0 is a calendar date (every system but `altaira`), so
    /// that TDB dates can be used ([`Self::time_of_date`]).
    pub fn has_calendar(&self) -> bool {
        self.calendar_epoch.is_some()
    }

    /// The TDB date and time `t` TU after the system epoch, `YYYY-MM-DDThh:mm:ss` (rounded
    /// to the second), or `None` for a system without a calendar: the inverse of
    /// [`Self::time_of_date`].
    pub fn date_of_time(&self, t: f64) -> Option<String> {
        let when = self.epoch()? + hifitime::Duration::from_seconds(t * self.units().time_s());
        Some(tdb_date(when.round(hifitime::Duration::from_seconds(1.0))))
    }

    /// The TDB date `days` whole days (86 400 s of TDB each) after the date `date`, as
    /// `YYYY-MM-DDThh:mm:ss` (exact: no rounding through TU). Errors as
    /// [`Self::time_of_date`], naming `field`.
    pub fn date_plus_days(&self, field: &str, date: &str, days: i64) -> Result<String> {
        let (when, _) = self.parse_date(field, date)?;
        Ok(tdb_date(when + hifitime::Duration::from_days(days as f64)))
    }

    /// A TDB date parsed (see [`Self::time_of_date`]), with the system's calendar epoch.
    fn parse_date(&self, field: &str, date: &str) -> Result<(hifitime::Epoch, hifitime::Epoch)> {
        let epoch = self.epoch().ok_or_else(|| {
            Error::invalid(
                field,
                date,
                format!(
                    "the numeric form in days (t0_window_days): system `{}` has no calendar",
                    self.name
                ),
            )
        })?;
        let bad = || {
            Error::invalid(
                field,
                format!("\"{date}\""),
                "a TDB date \"YYYY-MM-DD\" or \"YYYY-MM-DDThh:mm:ss\" (e.g. \"2030-01-01\")",
            )
        };
        let (day, time) = date.split_once('T').unwrap_or((date, "00:00:00"));
        let (sign, day) = match day.strip_prefix('-') {
            Some(rest) => (-1, rest),
            None => (1, day),
        };
        let number = |s: &str, digits: std::ops::RangeInclusive<usize>| -> Option<i64> {
            (digits.contains(&s.len()) && s.bytes().all(|b| b.is_ascii_digit()))
                .then(|| s.parse().ok())
                .flatten()
        };
        let ymd: Vec<&str> = day.split('-').collect();
        let hms: Vec<&str> = time.split(':').collect();
        if ymd.len() != 3 || hms.len() != 3 {
            return Err(bad());
        }
        let y = number(ymd[0], 4..=5).ok_or_else(bad)? * sign;
        let part = |s: &str, max: i64| number(s, 2..=2).filter(|&v| v <= max).ok_or_else(bad);
        let (mo, d) = (part(ymd[1], 12)?, part(ymd[2], 31)?);
        let (h, mi, se) = (part(hms[0], 23)?, part(hms[1], 59)?, part(hms[2], 59)?);
        let when = hifitime::Epoch::maybe_from_gregorian(
            y as i32,
            mo as u8,
            d as u8,
            h as u8,
            mi as u8,
            se as u8,
            0,
            hifitime::TimeScale::TDB,
        )
        .map_err(|_| bad())?;
        Ok((when, epoch))
    }

    /// Calendar date (TDB, ISO 8601) of `t` [TU since the epoch], or `None` for a system
    /// without a calendar.
    pub fn calendar_date(&self, t: f64) -> Option<String> {
        let epoch = self.epoch()?;
        let seconds = t * self.units().time_s();
        let when = epoch + hifitime::Duration::from_seconds(seconds);
        Some(when.to_gregorian_str(hifitime::TimeScale::TDB))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn simple_mars_makes_8_orbits_in_15_earth_orbits() {
        let s = StarSystem::by_name("simple").unwrap();
        let te = s.planet("Earth").unwrap().period();
        let tm = s.planet("mars").unwrap().period();
        // a = 1.5206 is the rounded resonance value (15/8)^(2/3) = 1.52048…
        assert!((15.0 * te / (8.0 * tm) - 1.0).abs() < 2e-4);
        let syn = s.synodic_period("Earth", "Mars").unwrap();
        assert!(
            (7.0 * syn / (15.0 * te) - 1.0).abs() < 5e-4,
            "7 synodic periods = 15 years"
        );
    }

    #[test]
    fn earth_year_in_days() {
        let s = StarSystem::by_name("solar").unwrap();
        let days = s.units().nd_to_days(s.planet("Earth").unwrap().period());
        assert!((days - 365.25).abs() < 0.1, "{days}");
    }

    #[test]
    fn unknown_names_are_errors_naming_the_alternatives() {
        let e = StarSystem::by_name("alpha").unwrap_err().to_string();
        assert!(e.contains("simple") && e.contains("altaira"), "{e}");
        let s = StarSystem::by_name("solar").unwrap();
        let e = s.planet("Pluto").unwrap_err().to_string();
        assert!(e.contains("Venus"), "{e}");
    }

    #[test]
    fn dates_convert_to_system_time_and_malformed_ones_are_refused() {
        let s = StarSystem::by_name("solar-jpl").unwrap();
        let u = s.units();
        let day = |d: &str| u.nd_to_days(s.time_of_date("t0_window[0]", d).unwrap());
        assert_eq!(day("2000-01-01"), 0.0);
        assert!((day("2000-01-01T12:00:00") - 0.5).abs() < 1e-12);
        // 2030-01-01 is 10958 days after 2000-01-01 (30 years, 8 leap days)
        assert!((day("2030-01-01") - 10958.0).abs() < 1e-9);
        // year −1 (2 BC), proleptic Gregorian: 730 791 days before (Fliegel–Van Flandern JDN)
        assert!((day("-0001-03-01") + 730_791.0).abs() < 1e-6);
        for bad in [
            "2030-1-01",
            "2030-02-30",
            "2030-13-01",
            "2030-01-01T24:00:00",
            "2030-01-01T12:00",
            "01/01/2030",
            "",
        ] {
            let e = s.time_of_date("t0_window[1]", bad).unwrap_err().to_string();
            assert!(
                e.contains("t0_window[1]") && e.contains("YYYY-MM-DD"),
                "{e}"
            );
        }
        let altaira = StarSystem::by_name("altaira").unwrap();
        let e = altaira
            .time_of_date("t0_window[0]", "2030-01-01")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("t0_window[0]") && e.contains("no calendar"),
            "{e}"
        );
    }

    #[test]
    fn calendar_dates() {
        let s = StarSystem::by_name("solar").unwrap();
        let d = s.calendar_date(s.units().days_to_nd(31.0)).unwrap();
        assert!(d.starts_with("2000-02-01"), "{d}");
        assert!(StarSystem::by_name("altaira")
            .unwrap()
            .calendar_date(1.0)
            .is_none());
    }
}
