//! Properties of the flyby constraints (`chain::flyby`, docs/chain.md), checked against
//! independent geometry rather than against the formulas of the module:
//!
//! * the turning inequality is ≤ 0 exactly when the turning angle between v∞⁻ and v∞⁺,
//!   computed with `atan2(|a×b|, a·b)`, is ≤ δ_max obtained by inverting the hyperbola
//!   periapsis relation `r_p = μ/v∞² · (1/sin(δ/2) − 1)`, i.e.
//!   `sin(δ_max/2) = 1/(1 + r_p v∞²/μ)`;
//! * both flyby functions are invariant under a common rotation of the two vectors (and the
//!   direction gradients rotate with them);
//! * the (linear-form) equality vanishes iff the magnitudes |v∞⁻|, |v∞⁺| match;
//! * the analytic gradients equal forward-mode AD (`Dual64`) through the generic functions,
//!   including v∞ → 0 and non-unit direction vectors;
//! * the periapsis rules give 1.1 R, R + h, k R and reject bad values naming the field.
//!
//! All proptest runs use a fixed seed and no failure persistence (deterministic).

use nalgebra::{Matrix3, Quaternion, Rotation3, Unit, UnitQuaternion, Vector3};
use num_dual::Dual64;
use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use sailcycler::chain::flyby::{
    direction_norm, energy_equality, energy_equality_gradient, max_turning_angle,
    turning_inequality, turning_inequality_gradient, FlybyBody, FlybyGradient, FlybyVars,
    PeriapsisRule,
};
use sailcycler::config::ProblemConfig;

fn seeded(cases: u32, seed: u64) -> ProptestConfig {
    ProptestConfig {
        cases,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

// ---------------------------------------------------------------------------------------
// Independent geometry.
// ---------------------------------------------------------------------------------------

/// Turning angle between two vectors, `atan2(|a×b|, a·b)` ∈ [0, π].
fn turn_angle(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.cross(b).norm().atan2(a.dot(b))
}

/// δ_max from the hyperbola: `r_p = μ/v² (1/sin(δ/2) − 1)` ⇒ `sin(δ/2) = 1/(1 + r_p v²/μ)`.
fn delta_max_hyperbola(rp_over_mu: f64, v: f64) -> f64 {
    2.0 * (1.0 / (1.0 + rp_over_mu * v * v)).asin()
}

/// Vector at angle `theta` from `a`, rotated about an axis perpendicular to `a` picked by
/// `phi` (any unit vector ⟂ a), with length `len`.
fn at_angle(a: &Vector3<f64>, theta: f64, phi: f64, len: f64) -> Vector3<f64> {
    let u = a.normalize();
    let helper = if u.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let p = u.cross(&helper).normalize();
    let q = u.cross(&p);
    let axis = p * phi.cos() + q * phi.sin();
    Rotation3::from_axis_angle(&Unit::new_normalize(axis), theta) * a.normalize() * len
}

fn vars(v_in: f64, d_in: Vector3<f64>, v_out: f64, d_out: Vector3<f64>) -> FlybyVars<f64> {
    FlybyVars {
        v_in,
        d_in,
        v_out,
        d_out,
    }
}

// ---------------------------------------------------------------------------------------
// Strategies.
// ---------------------------------------------------------------------------------------

/// A direction vector of arbitrary (non-unit) length in [0.2, 1.9] (the NLP boxes each
/// component to ±1.1).
fn any_vector() -> impl Strategy<Value = Vector3<f64>> {
    (-1.0f64..1.0, 0.0f64..std::f64::consts::TAU, 0.2f64..1.9).prop_map(|(z, phi, len)| {
        let s = (1.0 - z * z).sqrt();
        Vector3::new(s * phi.cos(), s * phi.sin(), z) * len
    })
}

fn unit_vector() -> impl Strategy<Value = Vector3<f64>> {
    any_vector().prop_map(|v| v.normalize())
}

/// `r_p,min / μ` over 4 decades (Jupiter ≈ 0.6 … Earth ≈ 16 … small bodies ≫).
fn rp_over_mu() -> impl Strategy<Value = f64> {
    (-1.0f64..3.0).prop_map(|e| 10f64.powf(e))
}

/// Excess speed [VU]: 0 … 2 VU, log-spread so that both tiny and large v∞ occur.
fn speed() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        (0.0f64..1e-6),
        (-6.0f64..0.3).prop_map(|e| 10f64.powf(e))
    ]
}

/// A uniformly random rotation (normalised Gaussian-free quaternion from 4 uniforms, then
/// normalised; fine for an invariance test).
fn rotation() -> impl Strategy<Value = Rotation3<f64>> {
    (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0)
        .prop_filter("non-degenerate quaternion", |(a, b, c, d)| {
            a * a + b * b + c * c + d * d > 1e-3
        })
        .prop_map(|(w, i, j, k)| {
            UnitQuaternion::from_quaternion(Quaternion::new(w, i, j, k)).to_rotation_matrix()
        })
}

/// Width of the excluded band around the boundary θ = δ_max [rad].
const BAND: f64 = 1e-9;

/// The inequality's verdict against the geometry. Returns `None` inside the boundary band.
/// The band is in angle, plus (near θ ≈ δ_max ≈ 0 or π, where cos is flat and no float
/// evaluation of a cosine can resolve a 1e-9 angle) a band of 1e-13 on the cosines.
fn geometric_verdict(theta: f64, dmax: f64) -> Option<bool> {
    if (theta - dmax).abs() < BAND || (theta.cos() - dmax.cos()).abs() < 1e-13 {
        None
    } else {
        Some(theta <= dmax)
    }
}

// ---------------------------------------------------------------------------------------
// (a) the turning inequality against hyperbola geometry.
// ---------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(seeded(4000, 31))]

    /// Random directions and speeds (non-unit direction vectors; the physical v∞ is
    /// v·d̂ so |v∞⁻| = v⁻|d̂⁻|).
    #[test]
    fn inequality_matches_hyperbola_geometry_random(
        k in rp_over_mu(), v_in in speed(), v_out in speed(), d_in in any_vector(), d_out in any_vector(),
    ) {
        let f = vars(v_in, d_in, v_out, d_out);
        let vinf_in = d_in * v_in;
        // turning angle of the physical vectors (of the directions when a speed is zero)
        let theta = if v_in > 0.0 && v_out > 0.0 { turn_angle(&vinf_in, &(d_out * v_out)) } else { turn_angle(&d_in, &d_out) };
        let dmax = delta_max_hyperbola(k, vinf_in.norm());
        let g = turning_inequality(&FlybyBody { rp_over_mu: k }, &f);
        prop_assert!(g.is_finite());
        if let Some(ok) = geometric_verdict(theta, dmax) {
            prop_assert_eq!(g <= 0.0, ok, "theta {} dmax {} g {:e}", theta, dmax, g);
        }
    }

    /// Targeted cases next to the boundary: θ = δ_max(1 ± ε) with ε log-uniform down to
    /// 1e-8 (relative), directions of random length.
    #[test]
    fn inequality_matches_hyperbola_geometry_near_boundary(
        k in rp_over_mu(), vmag in (-3.0f64..0.3).prop_map(|e| 10f64.powf(e)), d_in in any_vector(),
        phi in 0.0f64..std::f64::consts::TAU, eps_exp in -8.0f64..-0.5, above in any::<bool>(),
        len_out in 0.2f64..1.9,
    ) {
        let v_in = vmag / d_in.norm(); // |v∞⁻| = vmag
        let dmax = delta_max_hyperbola(k, vmag);
        let eps = 10f64.powf(eps_exp);
        let theta_target = if above { dmax * (1.0 + eps) } else { dmax * (1.0 - eps) };
        prop_assume!(theta_target > 0.0 && theta_target < std::f64::consts::PI);
        let d_out = at_angle(&d_in, theta_target, phi, len_out);
        let theta = turn_angle(&(d_in * v_in), &(d_out * vmag));
        let g = turning_inequality(&FlybyBody { rp_over_mu: k }, &vars(v_in, d_in, vmag, d_out));
        if let Some(ok) = geometric_verdict(theta, dmax) {
            prop_assert_eq!(g <= 0.0, ok, "theta {} dmax {} g {:e} eps {:e}", theta, dmax, g, eps);
        }
    }

    /// `max_turning_angle` (for reports) agrees with the hyperbola inversion.
    #[test]
    fn max_turning_angle_matches_hyperbola(k in rp_over_mu(), v in speed()) {
        let a = max_turning_angle(&FlybyBody { rp_over_mu: k }, v);
        let b = delta_max_hyperbola(k, v);
        // acos near ±1 loses ~sqrt(eps) of accuracy
        prop_assert!((a - b).abs() <= 1e-7 + 1e-12 * b, "{} vs {}", a, b);
        // and the hyperbola with that turn has periapsis r_p: r_p/μ = (1/sin(δ/2) − 1)/v²
        if v > 1e-3 && b > 1e-6 {
            let rp = (1.0 / (b / 2.0).sin() - 1.0) / (v * v);
            prop_assert!((rp - k).abs() <= 1e-9 * k, "{} vs {}", rp, k);
        }
    }
}

/// As v∞ → 0, any turn is allowed: the inequality stays finite and ≤ 0 for every turn
/// short of a full reversal (and its gradient finite).
#[test]
fn inequality_well_defined_as_vinf_vanishes() {
    let body = FlybyBody { rp_over_mu: 15.6 };
    let d_in = Vector3::new(0.3, -0.9, 0.4);
    for v in [0.0, 1e-300, 1e-12, 1e-9, 1e-7] {
        for theta in [0.0, 0.5, 2.0, 3.0, std::f64::consts::PI - 1e-3] {
            let d_out = at_angle(&d_in, theta, 0.7, 1.3);
            let f = vars(v, d_in, v, d_out);
            let g = turning_inequality(&body, &f);
            assert!(g.is_finite() && g <= 0.0, "v {v} theta {theta} g {g}");
            assert!(turning_inequality_gradient(&body, &f)
                .iter()
                .all(|x| x.is_finite()));
        }
    }
}

// ---------------------------------------------------------------------------------------
// (b) rotation invariance.
// ---------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(seeded(2000, 32))]

    #[test]
    fn flyby_functions_invariant_under_common_rotation(
        k in rp_over_mu(), v_in in speed(), v_out in speed(), d_in in any_vector(), d_out in any_vector(), r in rotation(),
    ) {
        let body = FlybyBody { rp_over_mu: k };
        let f = vars(v_in, d_in, v_out, d_out);
        let fr = vars(v_in, r * d_in, v_out, r * d_out);
        prop_assert!((energy_equality(&f) - energy_equality(&fr)).abs() <= 1e-15 * (1.0 + v_in.abs()));
        let (g, gr) = (turning_inequality(&body, &f), turning_inequality(&body, &fr));
        prop_assert!((g - gr).abs() <= 1e-13, "{:e} vs {:e}", g, gr);
        prop_assert!((direction_norm(&d_in) - direction_norm(&(r * d_in))).abs() <= 1e-14);
        // the gradient is covariant: ∂/∂v unchanged, ∂/∂d̂ rotated by R
        let (a, b) = (turning_inequality_gradient(&body, &f), turning_inequality_gradient(&body, &fr));
        let scale = a.iter().chain(&b).fold(1.0f64, |m, x| m.max(x.abs()));
        prop_assert!((a[0] - b[0]).abs() <= 1e-12 * scale);
        prop_assert!((a[4] - b[4]).abs() <= 1e-12 * scale);
        for (off, _) in [(1usize, ()), (5, ())] {
            let ga = r * Vector3::new(a[off], a[off + 1], a[off + 2]);
            let gb = Vector3::new(b[off], b[off + 1], b[off + 2]);
            prop_assert!((ga - gb).norm() <= 1e-12 * scale, "{:?} vs {:?}", ga, gb);
        }
    }
}

/// Rotation matrices of the strategy are proper rotations (sanity of the test itself).
#[test]
fn rotation_strategy_is_orthonormal() {
    use proptest::strategy::ValueTree;
    let mut runner = proptest::test_runner::TestRunner::new(seeded(1, 33));
    for _ in 0..100 {
        let r = rotation().new_tree(&mut runner).unwrap().current();
        let m: Matrix3<f64> = *r.matrix();
        assert!((m.transpose() * m - Matrix3::identity()).norm() < 1e-14);
        assert!((m.determinant() - 1.0).abs() < 1e-14);
    }
}

// ---------------------------------------------------------------------------------------
// (c) the equality vanishes iff the magnitudes match.
// ---------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(seeded(3000, 34))]

    /// With unit directions (as imposed by the |d̂| = 1 rows), the linear form v⁻ − v⁺ is
    /// zero exactly when |v∞⁻| = |v∞⁺|, and otherwise has the sign of |v∞⁻| − |v∞⁺|
    /// (the sign of the squared form |v∞⁻|² − |v∞⁺|²).
    #[test]
    fn equality_zero_iff_magnitudes_match(
        v_in in speed(), other in speed(), same in any::<bool>(), d_in in unit_vector(), d_out in unit_vector(),
    ) {
        let v_out = if same { v_in } else { other };
        let f = vars(v_in, d_in, v_out, d_out);
        let h = energy_equality(&f);
        let (m_in, m_out) = ((d_in * v_in).norm(), (d_out * v_out).norm());
        // magnitudes from the vectors; unit directions are exact to a few ulps
        let tol = 4.0 * f64::EPSILON * m_in.max(m_out);
        if same {
            prop_assert_eq!(h, 0.0);
            prop_assert!((m_in - m_out).abs() <= tol);
        } else if (m_in - m_out).abs() > tol {
            prop_assert!(h != 0.0);
            prop_assert_eq!(h > 0.0, m_in > m_out);
            prop_assert_eq!(h > 0.0, m_in * m_in - m_out * m_out > 0.0);
        }
        prop_assert!(direction_norm(&d_in).abs() <= 1e-15 && direction_norm(&d_out).abs() <= 1e-15);
    }

    /// With non-unit directions the linear form alone does not decide (documented); jointly
    /// with the direction-norm rows it does: all three zero ⇒ equal magnitudes, and equal
    /// magnitudes with unit directions ⇒ all three zero.
    #[test]
    fn equality_with_norm_rows_characterises_equal_magnitudes(
        v in speed(), d_in in any_vector(), d_out in any_vector(),
    ) {
        let f = vars(v, d_in, v, d_out);
        prop_assert_eq!(energy_equality(&f), 0.0);
        let rows_zero = direction_norm(&d_in).abs() < 1e-12 && direction_norm(&d_out).abs() < 1e-12;
        let mags_equal = ((d_in * v).norm() - (d_out * v).norm()).abs() <= 1e-12 * (1.0 + v);
        if rows_zero { prop_assert!(mags_equal); }
        let fu = vars(v, d_in.normalize(), v, d_out.normalize());
        prop_assert_eq!(energy_equality(&fu), 0.0);
        prop_assert!(direction_norm(&fu.d_in).abs() < 1e-15 && direction_norm(&fu.d_out).abs() < 1e-15);
    }
}

// ---------------------------------------------------------------------------------------
// (d) analytic gradients vs forward-mode AD.
// ---------------------------------------------------------------------------------------

fn lift(f: &FlybyVars<f64>, seed: usize) -> FlybyVars<Dual64> {
    let d = |x: f64, i: usize| {
        if i == seed {
            Dual64::from_re(x).derivative()
        } else {
            Dual64::from_re(x)
        }
    };
    FlybyVars {
        v_in: d(f.v_in, 0),
        d_in: Vector3::new(d(f.d_in.x, 1), d(f.d_in.y, 2), d(f.d_in.z, 3)),
        v_out: d(f.v_out, 4),
        d_out: Vector3::new(d(f.d_out.x, 5), d(f.d_out.y, 6), d(f.d_out.z, 7)),
    }
}

fn ad_gradient(func: impl Fn(&FlybyVars<Dual64>) -> Dual64, f: &FlybyVars<f64>) -> FlybyGradient {
    let mut g = [0.0; 8];
    for (i, gi) in g.iter_mut().enumerate() {
        *gi = func(&lift(f, i)).eps;
    }
    g
}

fn assert_close(
    analytic: &FlybyGradient,
    ad: &FlybyGradient,
    what: &str,
    f: &FlybyVars<f64>,
) -> Result<(), TestCaseError> {
    let scale = ad.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    for i in 0..8 {
        prop_assert!(
            analytic[i].is_finite(),
            "{} component {} not finite at {:?}",
            what,
            i,
            f
        );
        prop_assert!(
            (analytic[i] - ad[i]).abs() <= 1e-12 * scale,
            "{} component {}: analytic {:e} AD {:e} at {:?}",
            what,
            i,
            analytic[i],
            ad[i],
            f
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(seeded(3000, 35))]

    #[test]
    fn gradients_equal_ad(
        k in rp_over_mu(), v_in in speed(), v_out in speed(), d_in in any_vector(), d_out in any_vector(),
    ) {
        let f = vars(v_in, d_in, v_out, d_out);
        let body = FlybyBody { rp_over_mu: k };
        assert_close(&energy_equality_gradient(&f), &ad_gradient(energy_equality, &f), "equality", &f)?;
        assert_close(&turning_inequality_gradient(&body, &f), &ad_gradient(|x| turning_inequality(&body, x), &f), "inequality", &f)?;
    }

    /// v∞ ∈ [0, 1e-6] at both ends, non-unit directions, including exactly zero.
    #[test]
    fn gradients_equal_ad_near_zero_speed(
        k in rp_over_mu(), v_in in prop_oneof![Just(0.0), 0.0f64..1e-6], v_out in prop_oneof![Just(0.0), 0.0f64..1e-6],
        d_in in any_vector(), d_out in any_vector(),
    ) {
        let f = vars(v_in, d_in, v_out, d_out);
        let body = FlybyBody { rp_over_mu: k };
        assert_close(&energy_equality_gradient(&f), &ad_gradient(energy_equality, &f), "equality", &f)?;
        assert_close(&turning_inequality_gradient(&body, &f), &ad_gradient(|x| turning_inequality(&body, x), &f), "inequality", &f)?;
    }

    /// Nearly parallel and nearly antiparallel directions (cos θ → ±1).
    #[test]
    fn gradients_equal_ad_near_parallel(
        k in rp_over_mu(), v in speed(), d_in in any_vector(), phi in 0.0f64..std::f64::consts::TAU,
        theta in prop_oneof![0.0f64..1e-6, (std::f64::consts::PI - 1e-6)..std::f64::consts::PI], len in 0.2f64..1.9,
    ) {
        let d_out = at_angle(&d_in, theta, phi, len);
        let f = vars(v, d_in, v, d_out);
        let body = FlybyBody { rp_over_mu: k };
        assert_close(&turning_inequality_gradient(&body, &f), &ad_gradient(|x| turning_inequality(&body, x), &f), "inequality", &f)?;
    }
}

/// The direction-norm row: AD gradient is 2 d̂ (what `Chain::jacobian_values` writes).
#[test]
fn direction_norm_gradient_is_two_d() {
    let d = Vector3::new(0.3, -1.05, 0.02);
    for i in 0..3 {
        let dd = Vector3::from_fn(|r, _| {
            if r == i {
                Dual64::from_re(d[r]).derivative()
            } else {
                Dual64::from_re(d[r])
            }
        });
        assert!((direction_norm(&dd).eps - 2.0 * d[i]).abs() < 1e-15);
        assert!((direction_norm(&dd).re - (d.norm_squared() - 1.0)).abs() < 1e-15);
    }
}

// ---------------------------------------------------------------------------------------
// (e) periapsis rules.
// ---------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(seeded(500, 36))]

    #[test]
    fn periapsis_rules_give_their_radius(r in 100.0f64..80000.0, k in 1.0f64..20.0, h in 0.0f64..1e5) {
        let eps = 1e-12 * (r + h + k * r);
        let default = PeriapsisRule::default().min_radius_km(r).unwrap();
        let altitude = PeriapsisRule::Altitude { altitude_km: h }.min_radius_km(r).unwrap();
        let factor = PeriapsisRule::RadiusFactor { factor: k }.min_radius_km(r).unwrap();
        prop_assert!((default - 1.1 * r).abs() <= eps, "default {}", default);
        prop_assert!((altitude - (r + h)).abs() <= eps, "altitude {}", altitude);
        prop_assert!((factor - k * r).abs() <= eps, "factor {}", factor);
    }
}

#[test]
fn periapsis_default_is_radius_factor_1_1() {
    assert_eq!(
        PeriapsisRule::default(),
        PeriapsisRule::RadiusFactor { factor: 1.1 }
    );
    assert_eq!(
        PeriapsisRule::RadiusFactor { factor: 1.0 }
            .min_radius_km(6378.0)
            .unwrap(),
        6378.0
    );
    assert_eq!(
        PeriapsisRule::Altitude { altitude_km: 0.0 }
            .min_radius_km(6378.0)
            .unwrap(),
        6378.0
    );
}

#[test]
fn periapsis_rules_reject_bad_values_naming_the_field() {
    for bad in [0.99, 0.0, -1.1, f64::NAN, f64::INFINITY] {
        let e = PeriapsisRule::RadiusFactor { factor: bad }
            .min_radius_km(6378.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("r_p_min.factor") && e.contains("≥ 1"), "{e}");
    }
    for bad in [-0.1, -200.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let e = PeriapsisRule::Altitude { altitude_km: bad }
            .min_radius_km(6378.0)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("r_p_min.altitude_km") && e.contains("≥ 0"),
            "{e}"
        );
    }
}

/// Through the problem file: each rule yields `r_p,min/μ` = (rule radius)/μ in
/// non-dimensional units; bad values are rejected by `to_chain` naming the field.
#[test]
fn periapsis_rules_through_the_problem_file() {
    let base = |rule: &str| {
        format!("system = \"solar\"\nsequence = [\"Earth\", \"Mars\", \"Earth\"]\nn_seg = 3\nt_max = {{ synodic_periods = 2 }}\n{rule}\n")
    };
    let chain = |rule: &str| ProblemConfig::from_toml(&base(rule)).unwrap().to_chain();
    let default = chain("").unwrap();
    let sys = &default.system;
    let u = sys.units();
    let expect = |planet: &sailcycler::system::Planet, rp_km: f64| {
        u.km_to_nd(rp_km) / u.mu_to_nd(planet.mu_km3_s2)
    };
    for (rule, radius) in [
        ("", Box::new(|r: f64| 1.1 * r) as Box<dyn Fn(f64) -> f64>),
        (
            "r_p_min = { rule = \"radius_factor\", factor = 1.05 }",
            Box::new(|r: f64| 1.05 * r),
        ),
        (
            "r_p_min = { rule = \"altitude\", altitude_km = 200 }",
            Box::new(|r: f64| r + 200.0),
        ),
    ] {
        let c = chain(rule).unwrap();
        for (p, b) in c.planets.iter().zip(&c.bodies) {
            let e = expect(p, radius(p.radius_km));
            assert!(
                (b.rp_over_mu - e).abs() <= 1e-12 * e,
                "{rule}: {} {} vs {}",
                p.name,
                b.rp_over_mu,
                e
            );
        }
    }
    let e = chain("r_p_min = { rule = \"radius_factor\", factor = 0.9 }")
        .unwrap_err()
        .to_string();
    assert!(e.contains("r_p_min.factor"), "{e}");
    let e = chain("r_p_min = { rule = \"altitude\", altitude_km = -1 }")
        .unwrap_err()
        .to_string();
    assert!(e.contains("r_p_min.altitude_km"), "{e}");
}

/// The geometric oracle has power: on near-boundary cases it agrees with the module's
/// inequality everywhere, but flags a plausible wrong formula (`cos δ_max = 1 − 2/e`
/// instead of `1 − 2/e²`) and one that uses |v∞⁺| in e_min with a 10 % speed mismatch;
/// and the excluded boundary band is a small fraction of the cases.
#[test]
fn geometric_oracle_detects_wrong_formulas() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(37);
    let (mut skipped, mut wrong_e, mut wrong_speed, n) = (0, 0, 0, 20000);
    for _ in 0..n {
        let k = 10f64.powf(rng.random_range(-1.0..3.0));
        let v = 10f64.powf(rng.random_range(-3.0..0.3));
        let z: f64 = rng.random_range(-1.0..1.0);
        let phi: f64 = rng.random_range(0.0..std::f64::consts::TAU);
        let d_in = Vector3::new(
            (1.0 - z * z).sqrt() * phi.cos(),
            (1.0 - z * z).sqrt() * phi.sin(),
            z,
        );
        let dmax = delta_max_hyperbola(k, v);
        let theta = (dmax * (1.0 + rng.random_range(-0.3..0.3))).min(std::f64::consts::PI);
        let d_out = at_angle(
            &d_in,
            theta,
            rng.random_range(0.0..std::f64::consts::TAU),
            1.0,
        );
        let body = FlybyBody { rp_over_mu: k };
        let Some(ok) = geometric_verdict(turn_angle(&d_in, &d_out), dmax) else {
            skipped += 1;
            continue;
        };
        assert_eq!(
            turning_inequality(&body, &vars(v, d_in, v, d_out)) <= 0.0,
            ok
        );
        let cos_t = d_in.dot(&d_out) / (d_in.norm() * d_out.norm());
        let e = 1.0 + k * v * v;
        if ((1.0 - 2.0 / e) - cos_t <= 0.0) != ok {
            wrong_e += 1;
        }
        let e_out = 1.0 + k * (1.1 * v) * (1.1 * v);
        if ((1.0 - 2.0 / (e_out * e_out)) - cos_t <= 0.0) != ok {
            wrong_speed += 1;
        }
    }
    assert!(
        skipped * 100 < n,
        "{skipped} of {n} cases in the boundary band"
    );
    assert!(
        wrong_e > n / 20,
        "oracle missed the 1 − 2/e formula ({wrong_e} disagreements)"
    );
    assert!(
        wrong_speed > n / 50,
        "oracle missed |v∞⁺| in e_min ({wrong_speed} disagreements)"
    );
    eprintln!(
        "skipped {skipped}, wrong-e disagreements {wrong_e}, wrong-speed {wrong_speed} of {n}"
    );
}
