//! Ballistic Aldrin-type cyclers: the reference of the circular-coplanar `simple` model
//! (docs/studies.md, [`compute`]) and the Lambert-arc search of any alternating chain
//! (A → B)ⁿ → A of any system ([`search_chain`]).
//!
//! # The reference cycler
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
//! ## Search
//! For every rev combination `m₁ ∈ {0, 1}`, `m₂ ∈ {0, …, 2 − m₁}` (and branches), a grid over
//! `t0 ∈ [0, S)` (`GRID_T0` points) × `T₁ ∈ [T₁,min, S − T₁,min]` (`GRID_T1` points)
//! evaluates the Mars velocity jump `|v⁺_M − v⁻_M|`; the best cells are refined by
//! Gauss–Newton on the jump vector (2 unknowns, central differences) to `|Δv_M| < 1e-12`.
//! Among the ballistic solutions the one with the smallest Earth flyby Δv at 1.1 R is the
//! reference (ties: shortest `T₁`, the "up-escalator").
//!
//! ## Earth flyby Δv model
//! The incoming and outgoing excess velocities at Earth have equal magnitude `v` and need the
//! turn `δ = ∠(v∞⁻, v∞⁺)`. An unpowered flyby at `r_p,min` turns by at most
//! `δ_max = 2 asin(1/e)`, `e = 1 + r_p v²/μ`. The rest is done by an impulse that rotates
//! v∞ at constant magnitude (applied with the flyby, outside the planet's sphere of
//! influence): the minimum-Δv rotation of a vector of length v by `φ = max(0, δ − δ_max)` is
//! the chord `Δv = 2 v sin(φ/2)`. (A single tangential periapsis burn cannot be used: it
//! changes |v∞⁺|, which must equal |v∞⁻| for the cycler to repeat.) The periapsis an
//! unpowered flyby would need is `r_p = (μ/v²)(1/sin(δ/2) − 1)`.
//!
//! # Chains (A → B)ⁿ → A of any system
//! The chain of a problem ([`Chain`]: `simple`, `solar` or `altaira`, its own Keplerian
//! ephemerides) has nodes `j = 0 … 2n`, `P_j = A` for even and `B` for odd `j`, epochs
//! `t_j = t0 + Σ_{q<j} T_q` and legs `k = 0 … 2n−1`, each a prograde Lambert arc from
//! `r_{P_k}(t_k)` to `r_{P_{k+1}}(t_{k+1})` with the rev choice `(m_AB, branch)` on A→B and
//! `(m_BA, branch)` on B→A legs (the same [`RevChoice`] for every pair, [`rev_choices`]).
//! With the arc velocities `v_dep,k`, `v_arr,k` the excess velocities are
//! `v∞⁺_k = v_dep,k − v_{P_k}(t_k)`, `v∞⁻_{k+1} = v_arr,k − v_{P_{k+1}}(t_{k+1})`.
//!
//! ## Deficit
//! How far such a chain is from a ballistic cycler that the problem accepts, summed over
//! all pairs (every term is a Δv, reported in m/s; [`Deficit`]):
//! ```text
//! D_B     = Σ_{odd j}         |v∞⁺_j − v∞⁻_j|                      velocity jump at B (B is passed)
//! D_turn  = Σ_{even flyby j}  2 v⁻_j sin(max(0, δ_j − δ_max,j)/2)    δ_j = ∠(v∞⁻_j, v∞⁺_j), v⁻_j = |v∞⁻_j|
//! D_speed = Σ_{even flyby j}  | |v∞⁻_j| − |v∞⁺_j| |
//! D_bound = Σ_{node sides}    max(0, |v∞| − v_up,j) + max(0, v_lo,j − |v∞|)
//! D       = D_B + D_turn + D_speed + D_bound
//! ```
//! `δ_max,j = δ_max(v⁻_j)` at the problem's `r_p,min` (chord formula of [`flyby_dv`]); the
//! flyby nodes are the chain's ([`Chain::flyby_nodes`]: intermediate nodes that are not
//! stop-overs), the bounds `v_lo, v_up` the problem's per-planet excess-speed bounds, on both
//! sides of every node (departure only at node 0, arrival only at node 2n).
//!
//! ## Search
//! * Pair period `P = min(S, T_max/n)` (the problem must allow `T_max ≥ nS`, up to 10⁻⁹);
//!   shortest arc `T_lo = max(T_min of the problem, MIN_ARC_DAYS)`.
//! * For every rev choice, a grid `t0` × `T₁` (`t0` over the problem's window, both ends
//!   included; `T₁ ∈ [T_lo, P − T_lo]`) of uniform chains `T_{2p} = T₁`,
//!   `T_{2p+1} = P − T₁` (pair p starts at `t0 + pP`). In an eccentric model the geometry
//!   does not repeat exactly from pair to pair: the deficit measures it.
//! * Each cell is scored by the ballistic residual
//!   `c = [v∞⁺_j − v∞⁻_j (odd j, 3 rows); |v∞⁻_j| − |v∞⁺_j| (even flyby j)]`,
//!   the conditions of a ballistic cycler (`c = 0` exactly at Aldrin's cycler of the simple
//!   model). The best `refine` local minima of `|c|` (8-neighbourhood) per rev choice are
//!   refined by a projected Levenberg–Marquardt iteration on
//!   `x = (t0, T_0, …, T_{2n−1})` minimising `|c(x)|²` (central differences, step 10⁻⁷ TU,
//!   steps capped at 0.2 TU; bounds `t0 ∈ window`, `T_k ≥ T_lo`, `Σ T_k ≤ T_max` held by an
//!   active set — variables at a bound with an outward gradient fixed, `Σ s_T = 0` when the
//!   chain is at `T_max` and the step would lengthen it — and a projection of every trial).
//!   `c` rather than `D` is refined: `D_turn` and `D_bound` are the price of the geometry
//!   the continuity conditions fix, and in the simple model the refined points are exactly
//!   the ballistic solutions of [`compute`].
//! * The refined points are ranked by `D` (ties within 10⁻⁹ VU: shorter `T_0`, then earlier
//!   `t0`); a point closer than [`DEDUP_DAYS`] in t0 and every duration to a better one of
//!   the same rev choice is dropped, and the best `top` are returned. Everything is
//!   sequential and deterministic.

use crate::chain::flyby::{max_turning_angle, FlybyBody, PeriapsisRule};
use crate::chain::{Chain, SpeedBounds};
use crate::error::{Error, Result};
use crate::lambert::{self, Branch};
use crate::system::{Planet, StarSystem};
use nalgebra::{DMatrix, DVector, Vector3};

/// Points of the t0 grid over one synodic period (the chain search: over the t0 window).
pub const GRID_T0: usize = 120;
/// Points of the T₁ grid (of the reference and of the chain search).
pub const GRID_T1: usize = 120;
/// Shortest A→B (and B→A) arc considered \[days\].
pub const MIN_ARC_DAYS: f64 = 30.0;
/// Jump at Mars \[VU\] below which a refined candidate of the reference counts as ballistic.
pub const BALLISTIC_TOL: f64 = 1e-9;

/// One Lambert rev choice of a pair: revolutions and branches of the A→B and B→A arcs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RevChoice {
    /// Revolutions of the A→B (Earth→Mars) arc.
    pub revs_ab: u32,
    /// Branch of the A→B arc (`None` for 0 revolutions).
    pub branch_ab: Option<Branch>,
    /// Revolutions of the B→A (Mars→Earth) arc.
    pub revs_ba: u32,
    /// Branch of the B→A arc (`None` for 0 revolutions).
    pub branch_ba: Option<Branch>,
}

impl RevChoice {
    /// E.g. `Earth→Mars 0 rev, Mars→Earth 1 rev (right)`.
    pub fn describe(&self, a: &str, b: &str) -> String {
        let one = |revs: u32, branch: Option<Branch>| match branch {
            None => format!("{revs} rev"),
            Some(Branch::Left) => format!("{revs} rev (left)"),
            Some(Branch::Right) => format!("{revs} rev (right)"),
        };
        format!(
            "{a}→{b} {}, {b}→{a} {}",
            one(self.revs_ab, self.branch_ab),
            one(self.revs_ba, self.branch_ba)
        )
    }
}

/// The two arcs of one pair starting at `t0` with A→B duration `t1` (non-dimensional).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pair {
    /// Departure epoch at A \[TU\].
    pub t0: f64,
    /// A→B duration \[TU\].
    pub t1: f64,
    /// Heliocentric velocity leaving A.
    pub v_dep_a: Vector3<f64>,
    /// Heliocentric velocity arriving at B.
    pub v_arr_b: Vector3<f64>,
    /// Heliocentric velocity leaving B.
    pub v_dep_b: Vector3<f64>,
    /// Heliocentric velocity arriving at A.
    pub v_arr_a: Vector3<f64>,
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

/// A system, the two planets A and B of a cycler and their synodic period.
#[derive(Debug, Clone)]
pub struct Model {
    /// The star system.
    pub system: StarSystem,
    /// Planet A (the chain starts and ends there; Earth in the reference).
    pub a: Planet,
    /// Planet B (Mars in the reference).
    pub b: Planet,
    /// Synodic period A–B \[TU\].
    pub synodic: f64,
}

impl Model {
    /// Planets `a` and `b` of `system`.
    pub fn new(system: StarSystem, a: &str, b: &str) -> Result<Self> {
        let pa = system.planet(a)?.clone();
        let pb = system.planet(b)?.clone();
        let synodic = system.synodic_period(pa.name, pb.name)?;
        Ok(Self {
            system,
            a: pa,
            b: pb,
            synodic,
        })
    }

    /// Earth and Mars of the `simple` system (the reference).
    pub fn simple() -> Result<Self> {
        Self::new(StarSystem::by_name("simple")?, "Earth", "Mars")
    }

    /// The system and the planets A, B of an alternating chain A, B, …, A
    /// (see [`alternating_pairs`]).
    pub fn of_chain(chain: &Chain) -> Result<Self> {
        alternating_pairs(chain)?;
        Self::new(
            chain.system.clone(),
            chain.planets[0].name,
            chain.planets[1].name,
        )
    }

    /// Solve the two Lambert arcs of the pair starting at `t0` (A→B in `t1`, B→A in `S − t1`).
    pub fn pair(&self, choice: RevChoice, t0: f64, t1: f64) -> Result<Pair> {
        let (a0, b1, a2) = (
            self.a.state_at(t0),
            self.b.state_at(t0 + t1),
            self.a.state_at(t0 + self.synodic),
        );
        let (v_dep_a, v_arr_b) = arc(&a0.r, &b1.r, t1, choice.revs_ab, choice.branch_ab)?;
        let (v_dep_b, v_arr_a) = arc(
            &b1.r,
            &a2.r,
            self.synodic - t1,
            choice.revs_ba,
            choice.branch_ba,
        )?;
        Ok(Pair {
            t0,
            t1,
            v_dep_a,
            v_arr_b,
            v_dep_b,
            v_arr_a,
        })
    }

    /// Velocity jump at B `v⁺_B − v⁻_B` of a pair.
    pub fn b_jump(&self, choice: RevChoice, t0: f64, t1: f64) -> Result<Vector3<f64>> {
        let p = self.pair(choice, t0, t1)?;
        Ok(p.v_dep_b - p.v_arr_b)
    }
}

/// A ballistic candidate of the search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Candidate {
    /// Rev choice.
    pub choice: RevChoice,
    /// Departure epoch \[TU\] in [0, S).
    pub t0: f64,
    /// Earth→Mars duration \[TU\].
    pub t1: f64,
    /// Remaining jump at Mars \[VU\].
    pub mars_jump: f64,
}

/// All rev choices searched: `m_AB ∈ {0, 1}`, `m_BA ∈ {0, …, 2 − m_AB}`, both branches of
/// every multi-revolution arc.
pub fn rev_choices() -> Vec<RevChoice> {
    let branches = |revs: u32| {
        if revs == 0 {
            vec![None]
        } else {
            vec![Some(Branch::Left), Some(Branch::Right)]
        }
    };
    let mut out = Vec::new();
    for revs_ab in 0..=1 {
        for revs_ba in 0..=2 - revs_ab {
            for branch_ab in branches(revs_ab) {
                for branch_ba in branches(revs_ba) {
                    out.push(RevChoice {
                        revs_ab,
                        branch_ab,
                        revs_ba,
                        branch_ba,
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
        let f = model.b_jump(choice, t0, t1).ok()?;
        if f.norm() < 1e-13 {
            break;
        }
        let d0 = (model.b_jump(choice, t0 + h, t1).ok()?
            - model.b_jump(choice, t0 - h, t1).ok()?)
            / (2.0 * h);
        let d1 = (model.b_jump(choice, t0, t1 + h).ok()?
            - model.b_jump(choice, t0, t1 - h).ok()?)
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
    let jump = model.b_jump(choice, t0, t1).ok()?.norm();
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
                if let Ok(jmp) = model.b_jump(choice, t0, t1) {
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
    /// r_p,min \[km\].
    pub r_p_min_km: f64,
    /// Maximum unpowered turn δ_max \[deg\].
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
    /// Excess speed at Earth departure / arrival, at Mars \[VU\].
    pub vinf_earth: (f64, f64),
    /// Excess speed at Mars \[VU\].
    pub vinf_mars: f64,
    /// Turn needed at each of the 7 Earth flybys (arrival of pair p, departure of pair p+1, the
    /// last one wrapping to pair 0 of the next cycle) \[rad\].
    pub earth_turns: Vec<f64>,
    /// Largest |v∞⁻| − |v∞⁺| at Earth over the flybys \[VU\].
    pub earth_speed_mismatch: f64,
    /// Periapsis radius an unpowered flyby would need \[km\].
    pub required_rp_km: f64,
    /// Costs for the r_p,min rules.
    pub costs: Vec<FlybyCost>,
}

/// Number of pairs of the cycle (7 synodic periods).
pub const N_PAIRS: usize = 7;

/// Flyby Δv \[VU\] for excess speed `v` \[VU\], needed turn `delta` \[rad\] and `body`: the chord
/// `2 v sin(max(0, δ − δ_max(v))/2)` of the rotation beyond the unpowered turn.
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
    let earth = model.a.clone();
    let mars = model.b.clone();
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
    let v_dep = (p0.v_dep_a - earth.state_at(p0.t0).v).norm();
    let vm = (p0.v_arr_b - mars.state_at(p0.t0 + p0.t1).v).norm();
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
    (pair.v_arr_a - ve, next.v_dep_a - earth.state_at(next.t0).v)
}

/// Relative slack of `T_max ≥ nS` accepted by the chain search.
pub const PERIOD_SLACK: f64 = 1e-9;
/// Refined points of one rev choice closer than this in t0 and every duration are one
/// candidate, the one of smaller deficit \[days\]: the refinement crawls along flat valleys of
/// `|c|` in the eccentric models and stops at slightly different points of one valley.
pub const DEDUP_DAYS: f64 = 5.0;
/// Deficits within this of each other [VU] rank as equal (then shorter `T_0`, earlier t0).
const TIE_VU: f64 = 1e-9;
/// Central-difference step of the refinement Jacobian [TU].
const FD_STEP: f64 = 1e-7;
/// Largest refinement step per variable [TU].
const MAX_STEP: f64 = 0.2;
/// Iterations of the refinement.
const LM_ITERATIONS: usize = 200;
/// `|c|` [VU] at which the refinement stops (exactly ballistic).
const LM_TOL: f64 = 1e-13;
/// Relative decrease of `|c|` per iteration below which the refinement has stalled.
const LM_STALL: f64 = 1e-6;

/// Number of pairs `n` of an alternating chain A, B, A, …, A (`2n + 1` encounters, A ≠ B);
/// an error naming the offending `sequence` entry otherwise.
pub fn alternating_pairs(chain: &Chain) -> Result<usize> {
    let p = &chain.planets;
    if p.len() < 3 || p.len().is_multiple_of(2) {
        let names: Vec<&str> = p.iter().map(|q| q.name).collect();
        return Err(Error::invalid(
            "sequence",
            format!("{names:?}"),
            "an alternating sequence A, B, A, …, A of two different planets with at least \
             one pair (an odd number ≥ 3 of encounters)",
        ));
    }
    let (a, b) = (p[0].name, p[1].name);
    if a == b {
        return Err(Error::invalid(
            "sequence[1]",
            b,
            format!("a planet other than {a} (the sequence must alternate A, B, …, A)"),
        ));
    }
    for (j, q) in p.iter().enumerate() {
        let want = if j % 2 == 0 { a } else { b };
        if q.name != want {
            return Err(Error::invalid(
                format!("sequence[{j}]"),
                q.name,
                format!("{want} (the sequence must alternate {a}, {b}, …, {a})"),
            ));
        }
    }
    Ok(p.len() / 2)
}

/// Settings of [`search_chain`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SearchSettings {
    /// Points of the t0 grid over the problem's window (both ends included).
    pub grid_t0: usize,
    /// Points of the `T₁` grid over `[T_lo, P − T_lo]`.
    pub grid_t1: usize,
    /// Grid minima refined per rev choice (the smallest `|c|` first).
    pub refine: usize,
    /// Candidates returned.
    pub top: usize,
}

impl Default for SearchSettings {
    fn default() -> Self {
        Self {
            grid_t0: GRID_T0,
            grid_t1: GRID_T1,
            refine: 6,
            top: 5,
        }
    }
}

impl SearchSettings {
    fn validate(&self) -> Result<()> {
        for (field, value, least) in [
            ("grid_t0", self.grid_t0, 2),
            ("grid_t1", self.grid_t1, 2),
            ("refine", self.refine, 1),
            ("top", self.top, 1),
        ] {
            if value < least {
                return Err(Error::invalid(
                    format!("ballistic search {field}"),
                    value,
                    format!("≥ {least}"),
                ));
            }
        }
        Ok(())
    }
}

/// The excess velocities of a chain flown on Lambert arcs.
#[derive(Debug, Clone, PartialEq)]
pub struct LambertChain {
    /// Node epochs `t_j` \[TU\], j = 0 … N.
    pub epochs: Vec<f64>,
    /// Per leg k: `\[v∞⁺_k, v∞⁻_{k+1}\]` \[VU\] (the MIT's order).
    pub vinf: Vec<[Vector3<f64>; 2]>,
}

impl LambertChain {
    /// `(v∞⁻_j, v∞⁺_j)` at an intermediate node `0 < j < N`.
    pub fn node(&self, j: usize) -> (Vector3<f64>, Vector3<f64>) {
        (self.vinf[j - 1][1], self.vinf[j][0])
    }
}

/// The deficit of a Lambert chain, see the module doc \[VU\].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Deficit {
    /// `D_B`: velocity jumps at the B nodes.
    pub b_jump: f64,
    /// `D_turn`: turns beyond δ_max at the intermediate A flybys, as Δv.
    pub turn_excess: f64,
    /// `D_speed`: `| |v∞⁻| − |v∞⁺| |` at the intermediate A flybys.
    pub speed_mismatch: f64,
    /// `D_bound`: excess speeds outside the problem's bounds.
    pub vinf_bounds: f64,
}

impl Deficit {
    /// `D = D_B + D_turn + D_speed + D_bound`.
    pub fn total(&self) -> f64 {
        self.b_jump + self.turn_excess + self.speed_mismatch + self.vinf_bounds
    }
}

/// A candidate of [`search_chain`].
#[derive(Debug, Clone, PartialEq)]
pub struct ChainCandidate {
    /// Rev choice of every pair.
    pub choice: RevChoice,
    /// Start epoch [TU since the system epoch].
    pub t0: f64,
    /// Leg durations `T_0 … T_{N−1}` \[TU\].
    pub durations: Vec<f64>,
    /// The Lambert arcs' excess velocities.
    pub arcs: LambertChain,
    /// The deficit.
    pub deficit: Deficit,
    /// `|c|` at the refined point \[VU\].
    pub residual: f64,
}

/// An alternating chain prepared for the Lambert search (see the module doc).
#[derive(Debug, Clone)]
pub struct ChainModel<'a> {
    /// The problem's chain.
    pub chain: &'a Chain,
    /// Its planets A, B and their synodic period S.
    pub model: Model,
    /// Number of pairs n.
    pub n_pairs: usize,
    /// Pair period `P = min(S, T_max/n)` \[TU\].
    pub period: f64,
    /// Shortest arc `T_lo` \[TU\].
    pub min_arc: f64,
}

impl<'a> ChainModel<'a> {
    /// Check that `chain` can be searched: alternating A, B, …, A, `T_max ≥ nS` (up to
    /// [`PERIOD_SLACK`]) and `2 T_lo < P`; errors name the problem field.
    pub fn new(chain: &'a Chain) -> Result<Self> {
        let model = Model::of_chain(chain)?;
        let n_pairs = alternating_pairs(chain)?;
        let u = chain.system.units();
        let nominal = n_pairs as f64 * model.synodic;
        if chain.t_max < nominal * (1.0 - PERIOD_SLACK) {
            return Err(Error::invalid(
                "t_max",
                format!("{:.3} d", u.nd_to_days(chain.t_max)),
                format!(
                    "≥ {n_pairs} synodic periods {}–{} ({:.3} d) for the ballistic search",
                    model.a.name,
                    model.b.name,
                    u.nd_to_days(nominal)
                ),
            ));
        }
        let period = model.synodic.min(chain.t_max / n_pairs as f64);
        let min_arc = chain.min_leg_duration.max(u.days_to_nd(MIN_ARC_DAYS));
        if 2.0 * min_arc >= period {
            return Err(Error::invalid(
                "min_leg_fraction",
                format!(
                    "a shortest leg of {:.3} d",
                    u.nd_to_days(chain.min_leg_duration)
                ),
                format!(
                    "legs shorter than half the pair period ({:.3} d) for the ballistic search",
                    u.nd_to_days(0.5 * period)
                ),
            ));
        }
        Ok(Self {
            chain,
            model,
            n_pairs,
            period,
            min_arc,
        })
    }

    /// Rev count and branch of leg `k`.
    fn leg_revs(choice: RevChoice, k: usize) -> (u32, Option<Branch>) {
        if k.is_multiple_of(2) {
            (choice.revs_ab, choice.branch_ab)
        } else {
            (choice.revs_ba, choice.branch_ba)
        }
    }

    /// Fly every leg on its Lambert arc from `t0` with `durations`.
    pub fn arcs(&self, choice: RevChoice, t0: f64, durations: &[f64]) -> Result<LambertChain> {
        let ch = self.chain;
        if durations.len() != ch.n_legs() {
            return Err(Error::invalid(
                "durations",
                durations.len(),
                format!("one per leg ({})", ch.n_legs()),
            ));
        }
        let mut epochs = vec![t0];
        for (k, d) in durations.iter().enumerate() {
            epochs.push(epochs[k] + d);
        }
        let mut vinf = Vec::with_capacity(durations.len());
        for (k, &tof) in durations.iter().enumerate() {
            let (s0, s1) = (
                ch.planets[k].state_at(epochs[k]),
                ch.planets[k + 1].state_at(epochs[k + 1]),
            );
            let (revs, branch) = Self::leg_revs(choice, k);
            let (v1, v2) = arc(&s0.r, &s1.r, tof, revs, branch)?;
            vinf.push([v1 - s0.v, v2 - s1.v]);
        }
        Ok(LambertChain { epochs, vinf })
    }

    /// The deficit of a Lambert chain (module doc).
    pub fn deficit(&self, lc: &LambertChain) -> Deficit {
        let ch = self.chain;
        let n = ch.n_legs();
        let flyby = ch.flyby_nodes();
        let mut d = Deficit::default();
        for j in 1..n {
            let (vin, vout) = lc.node(j);
            if j % 2 == 1 {
                d.b_jump += (vout - vin).norm();
            } else if flyby.contains(&j) {
                let v = vin.norm();
                d.turn_excess += flyby_dv(&ch.bodies[j], v, angle(&vin, &vout));
                d.speed_mismatch += (v - vout.norm()).abs();
            }
        }
        let outside = |s: f64, b: &SpeedBounds| (s - b.upper).max(0.0) + (b.lower - s).max(0.0);
        for (k, [vout, vin]) in lc.vinf.iter().enumerate() {
            d.vinf_bounds += outside(vout.norm(), &ch.speed_bounds[k]);
            d.vinf_bounds += outside(vin.norm(), &ch.speed_bounds[k + 1]);
        }
        d
    }

    /// The ballistic residual `c` (module doc) of a Lambert chain.
    pub fn continuity(&self, lc: &LambertChain) -> Vec<f64> {
        let flyby = self.chain.flyby_nodes();
        let mut c = Vec::new();
        for j in 1..self.chain.n_legs() {
            let (vin, vout) = lc.node(j);
            if j % 2 == 1 {
                c.extend((vout - vin).iter());
            } else if flyby.contains(&j) {
                c.push(vin.norm() - vout.norm());
            }
        }
        c
    }

    /// The uniform chain `x = (t0, T₁, P − T₁, T₁, …)`.
    pub fn uniform(&self, t0: f64, t1: f64) -> Vec<f64> {
        let mut x = vec![t0];
        for _ in 0..self.n_pairs {
            x.extend([t1, self.period - t1]);
        }
        x
    }

    /// `c(x)` for `x = (t0, T_0, …)`.
    fn residual(&self, choice: RevChoice, x: &[f64]) -> Result<Vec<f64>> {
        Ok(self.continuity(&self.arcs(choice, x[0], &x[1..])?))
    }

    /// Euclidean projection onto `t0 ∈ window`, `T_k ≥ T_lo`, `Σ T_k ≤ T_max`: clamp, and
    /// if the sum is too long `T_k = max(T_lo, T_k − μ)` with μ ≥ 0 by bisection.
    fn project(&self, x: &mut [f64]) {
        let (w0, w1) = self.chain.t0_window;
        x[0] = x[0].clamp(w0, w1);
        let (lo, t_max) = (self.min_arc, self.chain.t_max);
        let d = &mut x[1..];
        for t in d.iter_mut() {
            *t = t.max(lo);
        }
        if d.iter().sum::<f64>() > t_max {
            let sum = |mu: f64| d.iter().map(|t| (t - mu).max(lo)).sum::<f64>();
            let (mut a, mut b) = (0.0, d.iter().fold(0.0, |m: f64, t| m.max(*t)) - lo);
            for _ in 0..200 {
                let mid = 0.5 * (a + b);
                if sum(mid) > t_max {
                    a = mid;
                } else {
                    b = mid;
                }
            }
            for t in d.iter_mut() {
                *t = (*t - b).max(lo);
            }
        }
    }

    /// Central-difference Jacobian of `c` at `x`.
    fn jacobian(&self, choice: RevChoice, x: &[f64], rows: usize) -> Option<DMatrix<f64>> {
        let mut jac = DMatrix::zeros(rows, x.len());
        let mut y = x.to_vec();
        for i in 0..x.len() {
            y[i] = x[i] + FD_STEP;
            let fp = self.residual(choice, &y).ok()?;
            y[i] = x[i] - FD_STEP;
            let fm = self.residual(choice, &y).ok()?;
            y[i] = x[i];
            for r in 0..rows {
                jac[(r, i)] = (fp[r] - fm[r]) / (2.0 * FD_STEP);
            }
        }
        Some(jac)
    }

    /// The Levenberg–Marquardt step `(JᵀJ + λ diag JᵀJ) s = −Jᵀc` with the active bounds
    /// held: a variable at its bound whose gradient `g = Jᵀc` points outwards stays fixed, and
    /// if `Σ T_k = T_max` and the step would lengthen the chain it is solved with
    /// `Σ s_T = 0` (Lagrange multiplier). `None` if nothing can move.
    fn lm_step(
        &self,
        a: &DMatrix<f64>,
        g: &DVector<f64>,
        lambda: f64,
        x: &[f64],
    ) -> Option<DVector<f64>> {
        let (w0, w1) = self.chain.t0_window;
        let eps = 1e-12;
        let free: Vec<usize> = (0..x.len())
            .filter(|&i| {
                let at_bound = if i == 0 {
                    (x[0] <= w0 + eps && g[0] > 0.0) || (x[0] >= w1 - eps && g[0] < 0.0)
                } else {
                    x[i] <= self.min_arc + eps && g[i] > 0.0
                };
                !at_bound
            })
            .collect();
        if free.is_empty() {
            return None;
        }
        let m = DMatrix::from_fn(free.len(), free.len(), |r, c| {
            let damping = if r == c {
                lambda * a[(free[r], free[r])].max(1e-12)
            } else {
                0.0
            };
            a[(free[r], free[c])] + damping
        });
        let chol = m.cholesky()?;
        let mut s = -chol.solve(&DVector::from_fn(free.len(), |r, _| g[free[r]]));
        let durations = DVector::from_fn(free.len(), |r, _| if free[r] > 0 { 1.0 } else { 0.0 });
        let total: f64 = x[1..].iter().sum();
        if total >= self.chain.t_max * (1.0 - eps) && durations.dot(&s) > 0.0 {
            let w = chol.solve(&durations);
            s -= &w * (durations.dot(&s) / durations.dot(&w));
        }
        let mut full = DVector::zeros(x.len());
        for (r, &i) in free.iter().enumerate() {
            full[i] = s[r];
        }
        Some(full)
    }

    /// Projected Levenberg–Marquardt on `|c(x)|²` from `x` (module doc); the refined point
    /// and `|c|`, or `None` if the start itself cannot be flown.
    pub fn refine(&self, choice: RevChoice, x: &[f64]) -> Option<(Vec<f64>, f64)> {
        let mut x = x.to_vec();
        self.project(&mut x);
        let mut f = DVector::from_vec(self.residual(choice, &x).ok()?);
        let mut cost = f.norm();
        let mut lambda = 1e-3;
        for _ in 0..LM_ITERATIONS {
            if cost < LM_TOL {
                break;
            }
            let Some(jac) = self.jacobian(choice, &x, f.len()) else {
                break;
            };
            let a = jac.transpose() * &jac;
            let g = jac.transpose() * &f;
            let mut step = None;
            while lambda < 1e12 {
                let trial = self.lm_step(&a, &g, lambda, &x).and_then(|mut s| {
                    let big = s.amax();
                    if big > MAX_STEP {
                        s *= MAX_STEP / big;
                    }
                    let mut xn: Vec<f64> = x.iter().zip(s.iter()).map(|(a, b)| a + b).collect();
                    self.project(&mut xn);
                    let fn_ = DVector::from_vec(self.residual(choice, &xn).ok()?);
                    (fn_.norm() < cost).then_some((xn, fn_))
                });
                match trial {
                    Some(t) => {
                        lambda = (lambda * 0.1).max(1e-12);
                        step = Some(t);
                        break;
                    }
                    None => lambda *= 10.0,
                }
            }
            let Some((xn, fn_)) = step else {
                break;
            };
            let moved = x
                .iter()
                .zip(&xn)
                .fold(0.0, |m: f64, (a, b)| m.max((a - b).abs()));
            let decrease = cost - fn_.norm();
            x = xn;
            f = fn_;
            cost = f.norm();
            if moved < 1e-12 || decrease <= LM_STALL * cost {
                break;
            }
        }
        Some((x, cost))
    }

    /// The candidate at a refined point `x`.
    fn candidate(&self, choice: RevChoice, x: &[f64], residual: f64) -> Result<ChainCandidate> {
        let arcs = self.arcs(choice, x[0], &x[1..])?;
        Ok(ChainCandidate {
            choice,
            t0: x[0],
            durations: x[1..].to_vec(),
            deficit: self.deficit(&arcs),
            arcs,
            residual,
        })
    }
}

/// The Lambert-arc search of an alternating chain (module doc): the best `settings.top`
/// distinct candidates, smallest deficit first. Errors name the problem field that makes
/// the chain unsearchable, or report that no grid cell could be flown.
pub fn search_chain(chain: &Chain, settings: &SearchSettings) -> Result<Vec<ChainCandidate>> {
    settings.validate()?;
    let cm = ChainModel::new(chain)?;
    let (w0, w1) = chain.t0_window;
    let n0 = if w1 > w0 { settings.grid_t0 } else { 1 };
    let n1 = settings.grid_t1;
    let t0_at = |i: usize| {
        if n0 == 1 {
            w0
        } else {
            w0 + (w1 - w0) * i as f64 / (n0 - 1) as f64
        }
    };
    let span = cm.period - 2.0 * cm.min_arc;
    let t1_at = |j: usize| cm.min_arc + span * j as f64 / (n1 - 1) as f64;
    let dedup = chain.system.units().days_to_nd(DEDUP_DAYS);
    let mut found: Vec<ChainCandidate> = Vec::new();
    for choice in rev_choices() {
        let grid: Vec<Vec<f64>> = (0..n0)
            .map(|i| {
                (0..n1)
                    .map(|j| {
                        cm.residual(choice, &cm.uniform(t0_at(i), t1_at(j)))
                            .map(|c| c.iter().map(|v| v * v).sum::<f64>().sqrt())
                            .unwrap_or(f64::INFINITY)
                    })
                    .collect()
            })
            .collect();
        let mut minima = Vec::new();
        for i in 0..n0 {
            for j in 0..n1 {
                let v = grid[i][j];
                let lowest = (i.saturating_sub(1)..=(i + 1).min(n0 - 1)).all(|ii| {
                    (j.saturating_sub(1)..=(j + 1).min(n1 - 1))
                        .all(|jj| (ii, jj) == (i, j) || grid[ii][jj] >= v)
                });
                if v.is_finite() && lowest {
                    minima.push((v, i, j));
                }
            }
        }
        minima.sort_by(|a, b| a.0.total_cmp(&b.0));
        for &(_, i, j) in minima.iter().take(settings.refine) {
            if let Some((x, residual)) = cm.refine(choice, &cm.uniform(t0_at(i), t1_at(j))) {
                if let Ok(c) = cm.candidate(choice, &x, residual) {
                    found.push(c);
                }
            }
        }
    }
    if found.is_empty() {
        return Err(Error::invalid(
            "ballistic search",
            "no Lambert chain on the grid",
            "a problem whose t0_window_days, t_max and min_leg_fraction leave flyable \
             Lambert arcs",
        ));
    }
    let key = |c: &ChainCandidate| (c.deficit.total() / TIE_VU).round() as i64;
    found.sort_by(|p, q| {
        key(p)
            .cmp(&key(q))
            .then(p.durations[0].total_cmp(&q.durations[0]))
            .then(p.t0.total_cmp(&q.t0))
    });
    let mut distinct: Vec<ChainCandidate> = Vec::new();
    for c in found {
        let dup = distinct.iter().any(|d| {
            d.choice == c.choice
                && (d.t0 - c.t0).abs() < dedup
                && d.durations
                    .iter()
                    .zip(&c.durations)
                    .all(|(a, b)| (a - b).abs() < dedup)
        });
        if !dup && distinct.len() < settings.top {
            distinct.push(c);
        }
    }
    Ok(distinct)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::ProblemConfig;

    fn chain(sequence: &str, extra: &str) -> Chain {
        ProblemConfig::from_toml(&format!(
            "system = \"simple\"\nsequence = {sequence}\nn_seg = 2\n{extra}"
        ))
        .unwrap()
        .to_chain()
        .unwrap()
    }

    fn two_pairs() -> Chain {
        chain(
            "[\"Earth\", \"Mars\", \"Earth\", \"Mars\", \"Earth\"]",
            "t_max = { synodic_periods = 2 }",
        )
    }

    #[test]
    fn projection_keeps_the_window_the_shortest_arc_and_t_max() {
        let ch = two_pairs();
        let cm = ChainModel::new(&ch).unwrap();
        let mut x = vec![-1.0, 0.01, 13.0, 12.0, 11.0];
        cm.project(&mut x);
        let total: f64 = x[1..].iter().sum();
        assert_eq!(x[0], ch.t0_window.0);
        assert!(
            total <= ch.t_max && total > ch.t_max * (1.0 - 1e-12),
            "{total}"
        );
        assert!(x[1..].iter().all(|&t| t >= cm.min_arc));
        assert_eq!(x[1], cm.min_arc);
        // the excess is taken equally from the legs above T_lo
        assert!(((13.0 - x[2]) - (11.0 - x[4])).abs() < 1e-12);
        let y = x.clone();
        cm.project(&mut x);
        assert!(x.iter().zip(&y).all(|(a, b)| (a - b).abs() < 1e-15));
    }

    #[test]
    fn the_reference_is_a_zero_of_the_ballistic_residual() {
        let ch = two_pairs();
        let cm = ChainModel::new(&ch).unwrap();
        let r = compute().unwrap();
        let x = cm.uniform(r.candidate.t0, r.candidate.t1);
        let c = cm.residual(r.candidate.choice, &x).unwrap();
        // 3 rows per Mars node, 1 per intermediate Earth flyby
        assert_eq!(c.len(), 3 * 2 + 1);
        assert!(c.iter().all(|v| v.abs() < 1e-10), "{c:?}");
        let lc = cm.arcs(r.candidate.choice, x[0], &x[1..]).unwrap();
        let d = cm.deficit(&lc);
        let (vin, vout) = lc.node(2);
        let want = flyby_dv(&ch.bodies[2], vin.norm(), angle(&vin, &vout));
        assert!((d.turn_excess - want).abs() < 1e-14 && d.b_jump < 1e-10);
        assert_eq!(d.vinf_bounds, 0.0);
    }

    #[test]
    fn chains_that_cannot_be_searched() {
        let e = alternating_pairs(&chain(
            "[\"Earth\", \"Mars\"]",
            "t_max = { synodic_periods = 1 }",
        ))
        .unwrap_err()
        .to_string();
        assert!(e.contains("`sequence`"), "{e}");
        let e = alternating_pairs(&chain(
            "[\"Earth\", \"Earth\", \"Earth\"]",
            "t_max = { orbital_periods = 2 }",
        ))
        .unwrap_err()
        .to_string();
        assert!(e.contains("sequence[1]"), "{e}");
        // a chain built in code may ask for legs longer than half a pair
        let mut ch = chain(
            "[\"Earth\", \"Mars\", \"Earth\"]",
            "t_max = { synodic_periods = 1 }",
        );
        ch.min_leg_duration = 0.6 * ch.t_max;
        let e = ChainModel::new(&ch).unwrap_err().to_string();
        assert!(e.contains("min_leg_fraction"), "{e}");
    }

    #[test]
    fn rev_choices_read_as_text() {
        let all = rev_choices();
        assert_eq!(all.len(), 11);
        assert_eq!(
            all[0].describe("Eden", "Yavin"),
            "Eden→Yavin 0 rev, Yavin→Eden 0 rev"
        );
        assert!(all
            .iter()
            .any(|c| c.describe("A", "B") == "A→B 1 rev (left), B→A 1 rev (right)"));
    }
}
