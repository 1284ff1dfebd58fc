//! Star systems and their planets (docs/data.md), as data in the crate.
//!
//! Three systems: `simple` (circular-coplanar Earth and Mars, Mars' semi-major axis chosen
//! so that 8 Mars orbits = 15 Earth orbits), `solar` (Venus, Earth, Mars) and `altaira`
//! (Yavin, Eden; the GTOC 13 system). Time is measured in TU from the system epoch:
//! 2000-01-01 00:00:00 TDB for `simple` and `solar`, "t = 0" for `altaira`.

pub mod ephemeris;
pub mod sail;

use crate::error::{Error, Result};
use crate::scalar::Scalar;
use crate::units::Units;
use ephemeris::{BodyState, Elements};

/// A planet: gravitational parameter, radius and Keplerian orbit.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Planet {
    /// Name, e.g. "Earth".
    pub name: &'static str,
    /// Gravitational parameter μ_k [km³/s²].
    pub mu_km3_s2: f64,
    /// Radius R_k \[km\].
    pub radius_km: f64,
    /// Orbital elements at the system epoch.
    pub elements: Elements,
}

impl Planet {
    /// Non-dimensional state (position, velocity, acceleration) at `t` [TU since epoch].
    pub fn state_at<D: Scalar>(&self, t: D) -> BodyState<D> {
        self.elements.state_at(t)
    }
    /// Orbital period \[TU\].
    pub fn period(&self) -> f64 {
        self.elements.period()
    }
}

/// A star system: the star's μ*, its radiation pressure at 1 AU and its planets.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StarSystem {
    /// Name: "simple", "solar" or "altaira".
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
pub const SYSTEM_NAMES: [&str; 3] = ["simple", "solar", "altaira"];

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

impl StarSystem {
    /// The built-in system called `name` (docs/data.md).
    pub fn by_name(name: &str) -> Result<StarSystem> {
        let earth_mu = 3.98600e5;
        let mars_mu = 4.28280e4;
        let sys = match name {
            "simple" => StarSystem {
                name: "simple",
                mu_km3_s2: 1.32712e11,
                pressure_n_m2: 4.5600e-6,
                calendar_epoch: Some((2000, 1, 1)),
                planets: vec![
                    Planet {
                        name: "Earth",
                        mu_km3_s2: earth_mu,
                        radius_km: 6378.0,
                        elements: circular(1.0, -5.07716e-02),
                    },
                    Planet {
                        name: "Mars",
                        mu_km3_s2: mars_mu,
                        radius_km: 3397.0,
                        elements: circular(1.5206, -1.07259),
                    },
                ],
            },
            "solar" => StarSystem {
                name: "solar",
                mu_km3_s2: 1.32712e11,
                pressure_n_m2: 4.5600e-6,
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
                    },
                    Planet {
                        name: "Earth",
                        mu_km3_s2: earth_mu,
                        radius_km: 6378.0,
                        elements: Elements {
                            a: 1.0,
                            e: 1.66998e-02,
                            i: -5.90174e-05,
                            raan: 0.0,
                            argp: 1.79807,
                            nu0: -5.07716e-02,
                        },
                    },
                    Planet {
                        name: "Mars",
                        mu_km3_s2: mars_mu,
                        radius_km: 3397.0,
                        elements: Elements {
                            a: 1.52372,
                            e: 0.0934146,
                            i: 0.0322463,
                            raan: 0.863649,
                            argp: -1.27953,
                            nu0: -1.07259,
                        },
                    },
                ],
            },
            "altaira" => StarSystem {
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
                    },
                ],
            },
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

    /// Calendar date (TDB, ISO 8601) of `t` [TU since the epoch], or `None` for a system
    /// without a calendar.
    pub fn calendar_date(&self, t: f64) -> Option<String> {
        let (y, m, d) = self.calendar_epoch?;
        let epoch = hifitime::Epoch::from_gregorian_hms(y, m, d, 0, 0, 0, hifitime::TimeScale::TDB);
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
