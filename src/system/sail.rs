//! The sail: lightness number β and its link to the physical sail (docs/units.md, docs/data.md).
//!
//! ```text
//! β = (2 C A / m) · r0² / μ*
//! ```
//! with `C` the radiation pressure at `r0` \[N/m²\], `A` the sail area \[m²\], `m` the spacecraft
//! mass \[kg\]. `2 C A/m` is the characteristic acceleration `a_c` (face-on, ideal reflection,
//! at r0) and `μ*/r0²` the star's gravity there, so β = a_c / g*(r0).

use super::StarSystem;

/// A sail from the catalogue of docs/data.md.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct KnownSail {
    /// Name of the mission.
    pub name: &'static str,
    /// Star system the sail is evaluated in.
    pub system: &'static str,
    /// Sail area \[m²\].
    pub area_m2: f64,
    /// Spacecraft mass \[kg\].
    pub mass_kg: f64,
}

/// Sails of docs/data.md.
pub const KNOWN_SAILS: [KnownSail; 4] = [
    KnownSail {
        name: "IKAROS",
        system: "solar",
        area_m2: 196.0,
        mass_kg: 307.0,
    },
    KnownSail {
        name: "NEA Scout",
        system: "solar",
        area_m2: 86.0,
        mass_kg: 14.0,
    },
    KnownSail {
        name: "LightSail 2",
        system: "solar",
        area_m2: 32.0,
        mass_kg: 4.93,
    },
    KnownSail {
        name: "GTOC 13",
        system: "altaira",
        area_m2: 15000.0,
        mass_kg: 500.0,
    },
];

/// The star's gravity at r0 = 1 AU, `μ*/r0²`, in m/s².
pub fn star_gravity_at_r0(system: &StarSystem) -> f64 {
    let r0_m = crate::units::AU_KM * 1e3;
    system.mu_km3_s2 * 1e9 / (r0_m * r0_m)
}

/// β of a sail with area-to-mass ratio `A/m` [m²/kg]: `β = 2 C (A/m) r0²/μ*`.
pub fn beta_from_area_to_mass(system: &StarSystem, area_to_mass_m2_kg: f64) -> f64 {
    2.0 * system.pressure_n_m2 * area_to_mass_m2_kg / star_gravity_at_r0(system)
}

/// Area-to-mass ratio `A/m` [m²/kg] needed for a given β (inverse of
/// [`beta_from_area_to_mass`]).
pub fn area_to_mass_from_beta(system: &StarSystem, beta: f64) -> f64 {
    beta * star_gravity_at_r0(system) / (2.0 * system.pressure_n_m2)
}

/// Characteristic acceleration `a_c = β μ*/r0²` in mm/s².
pub fn characteristic_acceleration_mm_s2(system: &StarSystem, beta: f64) -> f64 {
    beta * star_gravity_at_r0(system) * 1e3
}

impl KnownSail {
    /// β of this sail in its own system.
    pub fn beta(&self) -> f64 {
        let system = StarSystem::by_name(self.system).expect("catalogue systems exist");
        beta_from_area_to_mass(&system, self.area_m2 / self.mass_kg)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ikaros_beta_by_hand() {
        // 2·4.56e-6·196/307 = 5.8225e-6 m/s²; μ*/AU² = 1.32712e20/(1.495978707e11)² = 5.9300e-3 m/s²
        let b = KNOWN_SAILS[0].beta();
        assert!((b / (5.8225e-6 / 5.9300e-3) - 1.0).abs() < 1e-4, "{b}");
    }

    #[test]
    fn conversion_round_trip() {
        let s = StarSystem::by_name("altaira").unwrap();
        let am = area_to_mass_from_beta(&s, 0.037);
        assert!((beta_from_area_to_mass(&s, am) - 0.037).abs() < 1e-15);
    }
}
