//! Ballistic Aldrin-type reference (spec §8 S5) of the circular-coplanar `simple` model.
//!
//! # The cycler
//! One synodic period `S` per Earth–Mars–Earth pair: an Earth→Mars Lambert arc of duration
//! `T₁` (`m₁` revolutions) and a Mars→Earth arc of duration `S − T₁` (`m₂` revolutions,
//! branch left/right for `m₂ ≥ 1`). In the simple model Earth and Mars return to the same
//! configuration after 7 synodic periods (8 Mars orbits in 15 Earth orbits), and between
//! pairs the whole geometry is rotated by Earth's advance `2π S/P_E mod 2π`, so pair p
//! starts at `t0 + pS` with the same `T₁` and the 7 pairs (14 arcs, ≈ 15 years) repeat.
//! "Ballistic" in the zero-sphere-of-influence model means that the heliocentric velocity
//! is continuous at Mars (`v⁻_M = v⁺_M`, Mars is simply passed) and that at Earth
//! `|v∞⁻| = |v∞⁺|` (true by the symmetry), with an arbitrary turn.
//!
//! # Search
//! For every rev combination `m₁ ∈ {0, 1}`, `m₂ ∈ {0, …, 2 − m₁}` (and branches), a grid over
//! `t0 ∈ [0, S)` (`GRID_T0` points) × `T₁ ∈ [T₁,min, S − T₁,min]` (`GRID_T1` points)
//! evaluates the Mars velocity jump `|v⁺_M − v⁻_M|`; the best cells are refined by
//! Gauss–Newton on the jump vector (2 unknowns, central differences) to `|Δv_M| < 1e-12`.
//! Among the ballistic solutions the one with the smallest Earth flyby Δv at 1.1 R is the
//! reference (ties: shortest `T₁`, the "up-escalator").
//!
//! # Earth flyby Δv model
//! The incoming and outgoing excess velocities at Earth have equal magnitude `v` and need the
//! turn `δ = ∠(v∞⁻, v∞⁺)`. An unpowered flyby at `r_p,min` turns by at most
//! `δ_max = 2 asin(1/e)`, `e = 1 + r_p v²/μ`. The rest is done by an impulse that rotates
//! v∞ at constant magnitude (applied with the flyby, outside the planet's sphere of
//! influence): the minimum-Δv rotation of a vector of length v by `φ = max(0, δ − δ_max)` is
//! the chord `Δv = 2 v sin(φ/2)`. (A single tangential periapsis burn cannot be used: it
//! changes |v∞⁺|, which must equal |v∞⁻| for the cycler to repeat.) The periapsis an
//! unpowered flyby would need is `r_p = (μ/v²)(1/sin(δ/2) − 1)`.

use crate::chain::flyby::{max_turning_angle, FlybyBody, PeriapsisRule};
use crate::error::{Error, Result};
use crate::lambert::{self, Branch};
use crate::system::StarSystem;
use nalgebra::Vector3;

/// Points of the t0 grid over one synodic period.
pub const GRID_T0: usize = 120;
/// Points of the T₁ grid.
pub const GRID_T1: usize = 120;
/// Shortest Earth→Mars (and Mars→Earth) arc considered [days].
pub const MIN_ARC_DAYS: f64 = 30.0;
/// Jump at Mars [VU] below which a refined candidate counts as ballistic.
pub const BALLISTIC_TOL: f64 = 1e-9;

/// One Lambert rev choice of a pair: `(m₁, m₂, branch of arc 2)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RevChoice {
    /// Revolutions of the Earth→Mars arc.
    pub revs_em: u32,
    /// Branch of the Earth→Mars arc (`None` for 0 revolutions).
    pub branch_em: Option<Branch>,
    /// Revolutions of the Mars→Earth arc.
    pub revs_me: u32,
    /// Branch of the Mars→Earth arc (`None` for 0 revolutions).
    pub branch_me: Option<Branch>,
}

/// The two arcs of one pair starting at `t0` with Earth→Mars duration `t1` (non-dimensional).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pair {
    /// Departure epoch at Earth [TU].
    pub t0: f64,
    /// Earth→Mars duration [TU].
    pub t1: f64,
    /// Heliocentric velocity leaving Earth.
    pub v_dep_e: Vector3<f64>,
    /// Heliocentric velocity arriving at Mars.
    pub v_arr_m: Vector3<f64>,
    /// Heliocentric velocity leaving Mars.
    pub v_dep_m: Vector3<f64>,
    /// Heliocentric velocity arriving at Earth.
    pub v_arr_e: Vector3<f64>,
}

/// Lambert velocity pair of one arc with the requested rev count and branch.
fn arc(
    r1: &Vector3<f64>,
    r2: &Vector3<f64>,
    tof: f64,
    revs: u32,
    branch: Option<Branch>,
) -> Result<(Vector3<f64>, Vector3<f64>)> {
    let sols = lambert::solve(r1, r2, tof, 1.0, true, revs)?;
    sols.into_iter()
        .find(|s| s.revs == revs && s.branch == branch)
        .map(|s| (s.v1, s.v2))
        .ok_or_else(|| {
            Error::Lambert(format!(
                "no {revs}-revolution solution ({branch:?}) in {tof} TU"
            ))
        })
}

/// The system, Earth and Mars of the simple model, and the synodic period.
pub struct Model {
    /// The star system (`simple`).
    pub system: StarSystem,
    /// Synodic period Earth–Mars [TU].
    pub synodic: f64,
}

impl Model {
    /// The `simple` system.
    pub fn simple() -> Result<Self> {
        let system = StarSystem::by_name("simple")?;
        let synodic = system.synodic_period("Earth", "Mars")?;
        Ok(Self { system, synodic })
    }

    /// Solve the two Lambert arcs of the pair starting at `t0`.
    pub fn pair(&self, choice: RevChoice, t0: f64, t1: f64) -> Result<Pair> {
        let e = self.system.planet("Earth")?;
        let m = self.system.planet("Mars")?;
        let (e0, m1, e2) = (
            e.state_at(t0),
            m.state_at(t0 + t1),
            e.state_at(t0 + self.synodic),
        );
        let (v_dep_e, v_arr_m) = arc(&e0.r, &m1.r, t1, choice.revs_em, choice.branch_em)?;
        let (v_dep_m, v_arr_e) = arc(
            &m1.r,
            &e2.r,
            self.synodic - t1,
            choice.revs_me,
            choice.branch_me,
        )?;
        Ok(Pair {
            t0,
            t1,
            v_dep_e,
            v_arr_m,
            v_dep_m,
            v_arr_e,
        })
    }

    /// Velocity jump at Mars `v⁺_M − v⁻_M` of a pair.
    pub fn mars_jump(&self, choice: RevChoice, t0: f64, t1: f64) -> Result<Vector3<f64>> {
        let p = self.pair(choice, t0, t1)?;
        Ok(p.v_dep_m - p.v_arr_m)
    }
}

/// A ballistic candidate of the search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Candidate {
    /// Rev choice.
    pub choice: RevChoice,
    /// Departure epoch [TU] in [0, S).
    pub t0: f64,
    /// Earth→Mars duration [TU].
    pub t1: f64,
    /// Remaining jump at Mars [VU].
    pub mars_jump: f64,
}

/// All rev choices searched.
pub fn rev_choices() -> Vec<RevChoice> {
    let branches = |revs: u32| {
        if revs == 0 {
            vec![None]
        } else {
            vec![Some(Branch::Left), Some(Branch::Right)]
        }
    };
    let mut out = Vec::new();
    for revs_em in 0..=1 {
        for revs_me in 0..=2 - revs_em {
            for branch_em in branches(revs_em) {
                for branch_me in branches(revs_me) {
                    out.push(RevChoice {
                        revs_em,
                        branch_em,
                        revs_me,
                        branch_me,
                    });
                }
            }
        }
    }
    out
}

/// Gauss–Newton refinement of `(t0, t1)` on the 2 in-plane components of the Mars jump
/// (central differences, step 1e-7 TU). Returns the refined point or `None` if it leaves
/// the admissible range or fails.
fn refine(
    model: &Model,
    choice: RevChoice,
    mut t0: f64,
    mut t1: f64,
    t1_min: f64,
) -> Option<(f64, f64, f64)> {
    let h = 1e-7;
    for _ in 0..40 {
        let f = model.mars_jump(choice, t0, t1).ok()?;
        if f.norm() < 1e-13 {
            break;
        }
        let d0 = (model.mars_jump(choice, t0 + h, t1).ok()?
            - model.mars_jump(choice, t0 - h, t1).ok()?)
            / (2.0 * h);
        let d1 = (model.mars_jump(choice, t0, t1 + h).ok()?
            - model.mars_jump(choice, t0, t1 - h).ok()?)
            / (2.0 * h);
        // normal equations of the 3×2 least-squares problem
        let (a, b, c) = (d0.dot(&d0), d0.dot(&d1), d1.dot(&d1));
        let (g0, g1) = (d0.dot(&f), d1.dot(&f));
        let det = a * c - b * b;
        if det.abs() < 1e-300 {
            return None;
        }
        let mut s0 = -(c * g0 - b * g1) / det;
        let mut s1 = -(a * g1 - b * g0) / det;
        let len = (s0 * s0 + s1 * s1).sqrt();
        if len > 0.2 {
            s0 *= 0.2 / len;
            s1 *= 0.2 / len;
        }
        t0 += s0;
        t1 += s1;
        if t1 < t1_min || t1 > model.synodic - t1_min {
            return None;
        }
    }
    let jump = model.mars_jump(choice, t0, t1).ok()?.norm();
    Some((t0.rem_euclid(model.synodic), t1, jump))
}

/// Grid search plus refinement (see the module doc): every distinct ballistic candidate.
pub fn search(model: &Model) -> Result<Vec<Candidate>> {
    let u = model.system.units();
    let t1_min = u.days_to_nd(MIN_ARC_DAYS);
    let s = model.synodic;
    let mut found: Vec<Candidate> = Vec::new();
    for choice in rev_choices() {
        let mut grid = vec![vec![f64::INFINITY; GRID_T1]; GRID_T0];
        for (i, row) in grid.iter_mut().enumerate() {
            let t0 = s * i as f64 / GRID_T0 as f64;
            for (j, cell) in row.iter_mut().enumerate() {
                let t1 = t1_min + (s - 2.0 * t1_min) * j as f64 / (GRID_T1 - 1) as f64;
                if let Ok(jmp) = model.mars_jump(choice, t0, t1) {
                    *cell = jmp.norm();
                }
            }
        }
        // local minima of the grid (8-neighbourhood, t0 periodic)
        for i in 0..GRID_T0 {
            for j in 1..GRID_T1 - 1 {
                let v = grid[i][j];
                if !v.is_finite() || v > 0.1 {
                    continue;
                }
                let is_min = (-1i64..=1).all(|di| {
                    (-1i64..=1).all(|dj| {
                        let ii = (i as i64 + di).rem_euclid(GRID_T0 as i64) as usize;
                        let jj = (j as i64 + dj) as usize;
                        (di == 0 && dj == 0) || grid[ii][jj] >= v
                    })
                });
                if !is_min {
                    continue;
                }
                let t0 = s * i as f64 / GRID_T0 as f64;
                let t1 = t1_min + (s - 2.0 * t1_min) * j as f64 / (GRID_T1 - 1) as f64;
                if let Some((t0r, t1r, jump)) = refine(model, choice, t0, t1, t1_min) {
                    let dup = found.iter().any(|c| {
                        c.choice == choice && (c.t0 - t0r).abs() < 1e-6 && (c.t1 - t1r).abs() < 1e-6
                    });
                    if jump < BALLISTIC_TOL && !dup {
                        found.push(Candidate {
                            choice,
                            t0: t0r,
                            t1: t1r,
                            mars_jump: jump,
                        });
                    }
                }
            }
        }
    }
    Ok(found)
}

/// Earth flyby of the cycler for one r_p,min rule.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FlybyCost {
    /// The rule, e.g. "R + 200 km".
    pub rule: String,
    /// r_p,min [km].
    pub r_p_min_km: f64,
    /// Maximum unpowered turn δ_max [deg].
    pub max_turn_deg: f64,
    /// Δv per Earth flyby [m/s] (rotation of v∞ by δ − δ_max at constant magnitude).
    pub dv_per_flyby_m_s: f64,
    /// Δv over one 7-synodic-period cycle (7 Earth flybys) [m/s].
    pub dv_per_cycle_m_s: f64,
    /// Δv over the open 7-pair chain E,M,…,E (6 intermediate Earth flybys, as in S4) [m/s].
    pub dv_open_chain_m_s: f64,
}

/// The ballistic reference.
#[derive(Debug, Clone)]
pub struct Reference {
    /// The chosen candidate.
    pub candidate: Candidate,
    /// All ballistic candidates found.
    pub candidates: Vec<Candidate>,
    /// The 7 pairs, p = 0 … 6, starting at `t0 + pS`.
    pub pairs: Vec<Pair>,
    /// Excess speed at Earth departure / arrival, at Mars [VU].
    pub vinf_earth: (f64, f64),
    /// Excess speed at Mars [VU].
    pub vinf_mars: f64,
    /// Turn needed at each of the 7 Earth flybys (arrival of pair p, departure of pair p+1, the
    /// last one wrapping to pair 0 of the next cycle) [rad].
    pub earth_turns: Vec<f64>,
    /// Largest |v∞⁻| − |v∞⁺| at Earth over the flybys [VU].
    pub earth_speed_mismatch: f64,
    /// Periapsis radius an unpowered flyby would need [km].
    pub required_rp_km: f64,
    /// Costs for the r_p,min rules.
    pub costs: Vec<FlybyCost>,
}

/// Number of pairs of the cycle (7 synodic periods).
pub const N_PAIRS: usize = 7;

/// Earth flyby Δv [VU] for excess speed `v` [VU], needed turn `delta` [rad] and `body`.
pub fn flyby_dv(body: &FlybyBody, v: f64, delta: f64) -> f64 {
    let phi = (delta - max_turning_angle(body, v)).max(0.0);
    2.0 * v * (0.5 * phi).sin()
}

/// Angle between two vectors without acos round-off trouble: `atan2(|a×b|, a·b)`.
pub fn angle(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.cross(b).norm().atan2(a.dot(b))
}

/// Compute the reference: search, pick, build the 7 pairs and the Earth flyby costs.
pub fn compute() -> Result<Reference> {
    let model = Model::simple()?;
    let u = model.system.units();
    let earth = model.system.planet("Earth")?.clone();
    let mars = model.system.planet("Mars")?.clone();
    let candidates = search(&model)?;
    let rules = [
        ("R + 200 km", PeriapsisRule::Altitude { altitude_km: 200.0 }),
        ("1.05 R", PeriapsisRule::RadiusFactor { factor: 1.05 }),
        ("1.1 R", PeriapsisRule::RadiusFactor { factor: 1.1 }),
    ];
    let body_of = |rule: &PeriapsisRule| -> Result<FlybyBody> {
        Ok(FlybyBody {
            rp_over_mu: u.km_to_nd(rule.min_radius_km(earth.radius_km)?)
                / u.mu_to_nd(earth.mu_km3_s2),
        })
    };
    let body_11 = body_of(&rules[2].1)?;
    let mut best: Option<(f64, Candidate, Vec<Pair>)> = None;
    for c in &candidates {
        let pairs: Vec<Pair> = (0..N_PAIRS)
            .map(|p| model.pair(c.choice, c.t0 + p as f64 * model.synodic, c.t1))
            .collect::<Result<_>>()?;
        let (vin, vout) = earth_vinf(&earth, &pairs[0], &pairs[1], model.synodic);
        let dv = flyby_dv(&body_11, vin.norm(), angle(&vin, &vout));
        let better = match &best {
            None => true,
            Some((bdv, bc, _)) => dv < bdv - 1e-12 || ((dv - bdv).abs() <= 1e-12 && c.t1 < bc.t1),
        };
        if better {
            best = Some((dv, *c, pairs));
        }
    }
    let (_, candidate, pairs) = best.ok_or_else(|| {
        Error::invalid(
            "ballistic search",
            candidates.len(),
            "at least one ballistic Aldrin-type candidate",
        )
    })?;
    let mut earth_turns = Vec::new();
    let mut speed_mismatch = 0.0_f64;
    let mut vin_e = 0.0;
    for p in 0..N_PAIRS {
        let next = if p + 1 < N_PAIRS {
            pairs[p + 1]
        } else {
            model.pair(
                candidate.choice,
                candidate.t0 + N_PAIRS as f64 * model.synodic,
                candidate.t1,
            )?
        };
        let (vin, vout) = earth_vinf(&earth, &pairs[p], &next, model.synodic);
        earth_turns.push(angle(&vin, &vout));
        speed_mismatch = speed_mismatch.max((vin.norm() - vout.norm()).abs());
        vin_e = vin.norm();
    }
    let p0 = &pairs[0];
    let v_dep = (p0.v_dep_e - earth.state_at(p0.t0).v).norm();
    let vm = (p0.v_arr_m - mars.state_at(p0.t0 + p0.t1).v).norm();
    let delta = earth_turns.iter().cloned().fold(0.0, f64::max);
    let mu = u.mu_to_nd(earth.mu_km3_s2);
    let required_rp_km = u.length_km() * mu / (vin_e * vin_e) * (1.0 / (0.5 * delta).sin() - 1.0);
    let mut costs = Vec::new();
    for (name, rule) in rules {
        let body = body_of(&rule)?;
        let per: Vec<f64> = earth_turns
            .iter()
            .map(|&d| flyby_dv(&body, vin_e, d))
            .collect();
        let to_ms = |v: f64| 1000.0 * u.nd_to_kms(v);
        costs.push(FlybyCost {
            rule: name.to_string(),
            r_p_min_km: rule.min_radius_km(earth.radius_km)?,
            max_turn_deg: max_turning_angle(&body, vin_e).to_degrees(),
            dv_per_flyby_m_s: to_ms(per[0]),
            dv_per_cycle_m_s: to_ms(per.iter().sum()),
            dv_open_chain_m_s: to_ms(per[..N_PAIRS - 1].iter().sum()),
        });
    }
    Ok(Reference {
        candidate,
        candidates,
        pairs,
        vinf_earth: (v_dep, vin_e),
        vinf_mars: vm,
        earth_turns,
        earth_speed_mismatch: speed_mismatch,
        required_rp_km,
        costs,
    })
}

/// `(v∞⁻, v∞⁺)` at the Earth flyby between `pair` (arrival) and `next` (departure).
fn earth_vinf(
    earth: &crate::system::Planet,
    pair: &Pair,
    next: &Pair,
    synodic: f64,
) -> (Vector3<f64>, Vector3<f64>) {
    let ve = earth.state_at(pair.t0 + synodic).v;
    (pair.v_arr_e - ve, next.v_dep_e - earth.state_at(next.t0).v)
}
