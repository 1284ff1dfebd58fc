//! Non-dimensional units (docs/units.md).
//!
//! Length unit `L = 1 AU = 149 597 870.7 km`, the star's gravitational parameter is 1,
//! time unit `TU = sqrt(L³/μ*)`, velocity unit `VU = L/TU`. The sail reference distance
//! is `r0 = 1 AU`, so the face-on sail acceleration at 1 AU equals β.
//! A [`Units`] value exists per star system because μ* differs between systems.

/// One astronomical unit in km (IAU 2012).
pub const AU_KM: f64 = 149_597_870.7;
/// Seconds per day.
pub const DAY_S: f64 = 86_400.0;
/// Days per Julian year.
pub const YEAR_DAYS: f64 = 365.25;

/// The unit system of one star system.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Units {
    /// μ* of the star in km³/s².
    pub mu_km3_s2: f64,
}

impl Units {
    /// Units for a star of gravitational parameter `mu_km3_s2` (km³/s²).
    pub fn new(mu_km3_s2: f64) -> Self {
        Self { mu_km3_s2 }
    }
    /// Length unit in km (1 AU).
    pub fn length_km(&self) -> f64 {
        AU_KM
    }
    /// Time unit `TU = sqrt(L³/μ*)` in seconds.
    pub fn time_s(&self) -> f64 {
        (AU_KM.powi(3) / self.mu_km3_s2).sqrt()
    }
    /// Time unit in days.
    pub fn time_days(&self) -> f64 {
        self.time_s() / DAY_S
    }
    /// Velocity unit `VU = L/TU` in km/s.
    pub fn velocity_km_s(&self) -> f64 {
        AU_KM / self.time_s()
    }
    /// Acceleration unit `L/TU²` in m/s².
    pub fn acceleration_m_s2(&self) -> f64 {
        AU_KM * 1e3 / self.time_s().powi(2)
    }
    /// Gravitational parameter of a planet, km³/s² → non-dimensional.
    pub fn mu_to_nd(&self, mu_km3_s2: f64) -> f64 {
        mu_km3_s2 / self.mu_km3_s2
    }
    /// km → non-dimensional length.
    pub fn km_to_nd(&self, km: f64) -> f64 {
        km / AU_KM
    }
    /// km/s → non-dimensional velocity.
    pub fn kms_to_nd(&self, v: f64) -> f64 {
        v / self.velocity_km_s()
    }
    /// non-dimensional velocity → km/s.
    pub fn nd_to_kms(&self, v: f64) -> f64 {
        v * self.velocity_km_s()
    }
    /// days → non-dimensional time.
    pub fn days_to_nd(&self, d: f64) -> f64 {
        d / self.time_days()
    }
    /// non-dimensional time → days.
    pub fn nd_to_days(&self, t: f64) -> f64 {
        t * self.time_days()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sun_units_match_known_values() {
        let u = Units::new(1.32712e11);
        // TU ≈ 58.13 days, VU ≈ 29.78 km/s for the Sun.
        assert!((u.time_days() - 58.1324).abs() < 1e-3, "{}", u.time_days());
        assert!(
            (u.velocity_km_s() - 29.7847).abs() < 1e-3,
            "{}",
            u.velocity_km_s()
        );
        // One Earth year is 2π TU.
        let year_tu = u.days_to_nd(365.25);
        assert!((year_tu - 2.0 * std::f64::consts::PI).abs() < 2e-3);
        assert!((u.nd_to_kms(u.kms_to_nd(3.7)) - 3.7).abs() < 1e-14);
    }
}
