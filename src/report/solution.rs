//! `solution.json`: everything a user needs about one solved chain, with every unit named
//! in the field names (km/s, days, deg, AU, m²/kg, mm/s²).

use crate::chain::{flyby, Chain};
use crate::config::ProblemConfig;
use crate::nlp::solve::{MultiStart, SolveStatus, TrialOutcome};
use crate::nlp::validate::Validation;
use crate::system::sail::{self, KNOWN_SAILS};
use crate::system::StarSystem;
use serde::Serialize;

/// How a catalogue sail compares with the β found.
#[derive(Debug, Clone, Serialize)]
pub struct SailComparison {
    /// Sail name.
    pub name: String,
    /// The sail's β in this system.
    pub beta: f64,
    /// `beta_sail / beta_needed` (≥ 1: strong enough).
    pub ratio_to_needed: f64,
    /// Whether the sail is strong enough.
    pub sufficient: bool,
}

/// One sail of a chain with separate sails.
#[derive(Debug, Clone, Serialize)]
pub struct SailReport {
    /// `outbound` (legs departing the first planet) or `inbound`.
    pub class: crate::chain::layout::SailClass,
    /// The legs this sail flies.
    pub legs: Vec<usize>,
    /// Its lightness number.
    pub beta: f64,
    /// Area-to-mass ratio that β requires [m²/kg].
    pub area_to_mass_m2_kg: f64,
    /// Characteristic acceleration at 1 AU [mm/s²].
    pub characteristic_acceleration_mm_s2: f64,
}

/// The sails and the objective of a chain with separate sails.
#[derive(Debug, Clone, Serialize)]
pub struct SailsReport {
    /// `max`, `sum` or `weighted`.
    pub objective: String,
    /// `[w_out, w_in]` of the weighted objective.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub weights: Option<[f64; 2]>,
    /// The objective's value at the solution (`max`: the epigraph variable s).
    pub objective_value: f64,
    /// The outbound and the inbound sail.
    pub sails: [SailReport; 2],
}

/// The periodic closure at the solution (`[closure] mode = "periodic"`).
#[derive(Debug, Clone, Serialize)]
pub struct ClosureReport {
    /// k, the cycle in synodic periods.
    pub synodic_periods: u32,
    /// The cycle time `k S` that `Σ T` must equal \[days\].
    pub cycle_time_days: f64,
    /// `Σ T` of the solution \[days\].
    pub total_time_days: f64,
    /// The first planet's mean rotation over the cycle, `n_A Σ T` mod 360° \[deg\].
    pub rotation_deg: f64,
    /// Whether the closing flyby rows are imposed (not at v∞ ≡ 0 at the first planet, where
    /// the closure is the cycle time alone).
    pub closing_flyby: bool,
    /// `|v∞⁻|` at the last node \[km/s\].
    pub v_inf_arrival_km_s: f64,
    /// `|v∞⁺|` at node 0 \[km/s\].
    pub v_inf_departure_km_s: f64,
    /// Turning angle of the closing flyby: between the last node's arrival excess velocity
    /// rotated by `−n_A Σ T` and node 0's departure \[deg\] (with closing rows and both speeds
    /// non-zero).
    pub turning_angle_deg: Option<f64>,
    /// Largest turning angle r_p,min allows at the first planet for that arrival speed \[deg\].
    pub max_turning_angle_deg: Option<f64>,
    /// How far the first planet's geometry is from repeating: `|R(−n_A Σ T) r_A(t_N) −
    /// r_A(t_0)|` \[AU\] (0 up to rounding in `simple`; not 0 with eccentric or inclined
    /// orbits, where the closure is imposed in the co-rotating frame only).
    pub planet_repeat_miss_au: f64,
}

/// One encounter.
#[derive(Debug, Clone, Serialize)]
pub struct NodeReport {
    /// Index j.
    pub index: usize,
    /// Planet name.
    pub planet: String,
    /// Epoch [days since the system epoch].
    pub epoch_days: f64,
    /// Calendar date (TDB), for systems with a calendar.
    pub epoch_calendar: Option<String>,
    /// Incoming v∞ vector [km/s] (None at the first node).
    pub v_inf_in_km_s: Option<[f64; 3]>,
    /// Outgoing v∞ vector [km/s] (None at the last node).
    pub v_inf_out_km_s: Option<[f64; 3]>,
    /// |v∞⁻| [km/s].
    pub v_inf_in_magnitude_km_s: Option<f64>,
    /// |v∞⁺| [km/s].
    pub v_inf_out_magnitude_km_s: Option<f64>,
    /// Turning angle between v∞⁻ and v∞⁺ \[deg\] (intermediate nodes).
    pub turning_angle_deg: Option<f64>,
    /// Largest turning angle allowed by r_p,min \[deg\] (intermediate nodes).
    pub max_turning_angle_deg: Option<f64>,
    /// Minimum periapsis radius \[km\].
    pub r_p_min_km: f64,
}

/// One ZOH segment.
#[derive(Debug, Clone, Serialize)]
pub struct SegmentReport {
    /// Start [days since epoch].
    pub t_start_days: f64,
    /// Duration \[days\].
    pub duration_days: f64,
    /// Cone angle \[deg\].
    pub cone_deg: f64,
    /// Clock angle \[deg\].
    pub clock_deg: f64,
}

/// One leg.
#[derive(Debug, Clone, Serialize)]
pub struct LegReport {
    /// Index k.
    pub index: usize,
    /// Departure planet.
    pub from: String,
    /// Arrival planet.
    pub to: String,
    /// Departure [days since epoch].
    pub t_start_days: f64,
    /// Duration \[days\].
    pub duration_days: f64,
    /// Segments.
    pub segments: Vec<SegmentReport>,
}

/// The solver's account.
#[derive(Debug, Clone, Serialize)]
pub struct SolverReport {
    /// Whether the best trial passed the minimum-β stop test (`false`: the best validated
    /// point of a trial stopped by its round cap — a cycler of this β, not a proven minimum).
    pub converged: bool,
    /// Why the best trial stopped: `converged`, `round_cap`, `solver_failure`, `settled_higher`
    /// or `screened_out` ([`crate::nlp::solve::StopReason`]).
    pub stop: String,
    /// Warm start of trial 0 (`default`, `ballistic`, `mit` or a file).
    pub warm_start: String,
    /// Which solve produced the best trial's point: IPOPT's status of its round, or `start`.
    pub status: SolveStatus,
    /// IPOPT iterations of the best trial (summed over proximal rounds).
    pub iterations: usize,
    /// Wall time of the best trial \[s\].
    pub wall_time_s: f64,
    /// Every trial of the multi-start.
    pub trials: Vec<TrialOutcome>,
}

/// `solution.json`.
#[derive(Debug, Clone, Serialize)]
pub struct SolutionReport {
    /// Star system.
    pub system: String,
    /// Planet sequence.
    pub sequence: Vec<String>,
    /// Minimum lightness number found; with separate sails the larger of the two sails'
    /// (each one is in `sails`).
    pub beta: f64,
    /// Area-to-mass ratio that β requires [m²/kg].
    pub area_to_mass_m2_kg: f64,
    /// Characteristic acceleration at 1 AU [mm/s²].
    pub characteristic_acceleration_mm_s2: f64,
    /// Separate sails: each sail's β, A/m and a_c, and the objective (absent with a single
    /// sail).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sails: Option<SailsReport>,
    /// Catalogue sails of this system (compared with `beta`).
    pub known_sails: Vec<SailComparison>,
    /// The periodic closure (absent for an open chain).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub closure: Option<ClosureReport>,
    /// Total flight time \[days\] and its maximum.
    pub total_time_days: f64,
    /// T_max \[days\].
    pub t_max_days: f64,
    /// Encounters.
    pub nodes: Vec<NodeReport>,
    /// Legs.
    pub legs: Vec<LegReport>,
    /// Independent validation (constraint violations).
    pub validation: Option<Validation>,
    /// Solver status, iterations, time (absent in a study's `solutions/<cell>.json`, whose
    /// trials are in `cells/<cell>.json`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub solver: Option<SolverReport>,
    /// The exact problem configuration used.
    pub config: ProblemConfig,
    /// The decision vector (non-dimensional; layout in `sailcycler::chain::layout`).
    pub decision_vector: Vec<f64>,
}

fn angle_between(a: &nalgebra::Vector3<f64>, b: &nalgebra::Vector3<f64>) -> f64 {
    a.cross(b).norm().atan2(a.dot(b))
}

/// The closure at `x` (see [`ClosureReport`]).
fn closure_report(chain: &Chain, x: &[f64], c: &crate::chain::Closure) -> ClosureReport {
    let l = chain.layout();
    let u = chain.system.units();
    let n = chain.n_legs();
    let total: f64 = (0..n).map(|k| x[l.duration(k)]).sum();
    let theta = total * c.mean_motion;
    // R(−θ): the rotation that carries the last node's frame back onto node 0's.
    let rot = nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::z_axis(), -theta);
    let epochs = chain.node_epochs(x);
    let first = &chain.planets[0];
    let miss = (rot * first.state_at(epochs[n]).r - first.state_at(epochs[0]).r).norm();
    let (i, o) = (l.v_in(n), l.v_out(0));
    let dir = |s: usize| nalgebra::Vector3::new(x[s + 1], x[s + 2], x[s + 3]);
    let speeds_nonzero = x[i] > 0.0 && x[o] > 0.0;
    let with_turn = chain.has_closing_flyby() && speeds_nonzero;
    ClosureReport {
        synodic_periods: c.synodic_periods,
        cycle_time_days: u.nd_to_days(c.cycle_time),
        total_time_days: u.nd_to_days(total),
        rotation_deg: theta.to_degrees().rem_euclid(360.0),
        closing_flyby: chain.has_closing_flyby(),
        v_inf_arrival_km_s: x[i] * u.velocity_km_s(),
        v_inf_departure_km_s: x[o] * u.velocity_km_s(),
        turning_angle_deg: with_turn.then(|| angle_between(&(rot * dir(i)), &dir(o)).to_degrees()),
        max_turning_angle_deg: with_turn
            .then(|| flyby::max_turning_angle(&chain.bodies[0], x[i]).to_degrees()),
        planet_repeat_miss_au: miss * u.length_km() / crate::units::AU_KM,
    }
}

impl SolutionReport {
    /// Build the report of trial `best` of `ms`.
    pub fn new(chain: &Chain, cfg: &ProblemConfig, ms: &MultiStart, best: usize) -> Self {
        let t = &ms.trials[best];
        Self::of_solution(
            chain,
            cfg,
            &t.x,
            t.validation.clone(),
            Some(SolverReport {
                converged: t.converged,
                stop: t.stop.name().to_string(),
                warm_start: cfg.guess.warm_start.to_string(),
                status: t.status.clone(),
                iterations: t.iterations,
                wall_time_s: t.wall_time_s,
                trials: ms.trials.clone(),
            }),
        )
    }

    /// Build the report of the decision vector `x` of `chain` (every quantity in named
    /// units), with its validation and, when it comes from a multi-start, the solver's record.
    pub fn of_solution(
        chain: &Chain,
        cfg: &ProblemConfig,
        x: &[f64],
        validation: Option<Validation>,
        solver: Option<SolverReport>,
    ) -> Self {
        let l = chain.layout();
        let u = chain.system.units();
        let sails = sails_report(chain, x);
        let beta = l.sail_slots().iter().map(|&s| x[s]).fold(0.0, f64::max);
        let n_legs = chain.n_legs();
        let nodes = node_reports(chain, x);
        let legs = leg_reports(chain, x);
        let known_sails = known_sails(chain, beta);
        SolutionReport {
            system: chain.system.name.to_string(),
            sequence: chain.planets.iter().map(|p| p.name.to_string()).collect(),
            beta,
            area_to_mass_m2_kg: sail::area_to_mass_from_beta(&chain.system, beta),
            characteristic_acceleration_mm_s2: sail::characteristic_acceleration_mm_s2(
                &chain.system,
                beta,
            ),
            sails,
            known_sails,
            closure: chain.closure.map(|c| closure_report(chain, x, &c)),
            total_time_days: u.nd_to_days((0..n_legs).map(|k| x[l.duration(k)]).sum()),
            t_max_days: u.nd_to_days(chain.t_max),
            nodes,
            legs,
            validation,
            solver,
            config: cfg.clone(),
            decision_vector: x.to_vec(),
        }
    }
}

/// With separate sails, each sail's legs, β, A/m and a_c and the objective at `x` (`None`
/// with a single sail).
fn sails_report(chain: &Chain, x: &[f64]) -> Option<SailsReport> {
    let l = chain.layout();
    match chain.sails {
        crate::chain::Sails::Single => None,
        crate::chain::Sails::PerClass(objective) => {
            use crate::chain::layout::SailClass;
            let sail = |class: SailClass| {
                let beta = x[l.sail(class)];
                SailReport {
                    class,
                    legs: (0..chain.n_legs())
                        .filter(|&k| chain.leg_class(k) == class)
                        .collect(),
                    beta,
                    area_to_mass_m2_kg: sail::area_to_mass_from_beta(&chain.system, beta),
                    characteristic_acceleration_mm_s2: sail::characteristic_acceleration_mm_s2(
                        &chain.system,
                        beta,
                    ),
                }
            };
            Some(SailsReport {
                objective: objective.name().to_string(),
                weights: match objective {
                    crate::chain::ClassObjective::Weighted(w) => Some(w),
                    _ => None,
                },
                objective_value: chain.objective(x),
                sails: [sail(SailClass::Outbound), sail(SailClass::Inbound)],
            })
        }
    }
}

/// Every encounter at `x`: epoch, excess velocities in and out, the turning angle of an
/// intermediate flyby against its maximum at `r_p,min`.
fn node_reports(chain: &Chain, x: &[f64]) -> Vec<NodeReport> {
    let l = chain.layout();
    let u = chain.system.units();
    let epochs = chain.node_epochs(x);
    let vkm = |s: usize| -> nalgebra::Vector3<f64> {
        nalgebra::Vector3::new(x[s + 1], x[s + 2], x[s + 3]) * (x[s] * u.velocity_km_s())
    };
    let n_legs = chain.n_legs();
    (0..=n_legs)
        .map(|j| {
            let vin = (j > 0).then(|| vkm(l.v_in(j)));
            let vout = (j < n_legs).then(|| vkm(l.v_out(j)));
            let planet = &chain.planets[j];
            let body = chain.bodies[j];
            let intermediate = j > 0 && j < n_legs;
            NodeReport {
                index: j,
                planet: planet.name.to_string(),
                epoch_days: u.nd_to_days(epochs[j]),
                epoch_calendar: chain.system.calendar_date(epochs[j]),
                v_inf_in_km_s: vin.map(|v| [v[0], v[1], v[2]]),
                v_inf_out_km_s: vout.map(|v| [v[0], v[1], v[2]]),
                v_inf_in_magnitude_km_s: vin.map(|v| v.norm()),
                v_inf_out_magnitude_km_s: vout.map(|v| v.norm()),
                turning_angle_deg: match (intermediate, vin, vout) {
                    (true, Some(a), Some(b)) if a.norm() > 0.0 && b.norm() > 0.0 => {
                        Some(angle_between(&a, &b).to_degrees())
                    }
                    _ => None,
                },
                max_turning_angle_deg: intermediate
                    .then(|| flyby::max_turning_angle(&body, x[l.v_in(j)]).to_degrees()),
                r_p_min_km: body.rp_over_mu * u.mu_to_nd(planet.mu_km3_s2) * u.length_km(),
            }
        })
        .collect()
}

/// Every leg at `x`: its departure and duration, each segment's time span and steering
/// angles in degrees.
fn leg_reports(chain: &Chain, x: &[f64]) -> Vec<LegReport> {
    let u = chain.system.units();
    let n_legs = chain.n_legs();
    (0..n_legs)
        .map(|k| {
            let lv = chain.leg_vars(x, k);
            LegReport {
                index: k,
                from: chain.planets[k].name.to_string(),
                to: chain.planets[k + 1].name.to_string(),
                t_start_days: u.nd_to_days(lv.t_start),
                duration_days: u.nd_to_days(lv.duration),
                segments: (0..chain.shape.n_seg)
                    .map(|i| SegmentReport {
                        t_start_days: u.nd_to_days(lv.times[i]),
                        duration_days: u.nd_to_days(lv.times[i + 1] - lv.times[i]),
                        cone_deg: lv.controls[i][0].to_degrees(),
                        clock_deg: lv.controls[i][1].to_degrees(),
                    })
                    .collect(),
            }
        })
        .collect()
}

/// The catalogue sails of every system of the same star (μ*, C) as `chain`'s compared
/// with the needed `beta`: their β, its ratio to the needed one, whether it suffices.
fn known_sails(chain: &Chain, beta: f64) -> Vec<SailComparison> {
    KNOWN_SAILS
        .iter()
        .filter(|s| {
            // every system of the same star (μ*, C): the Sun's sails for simple, solar, solar-jpl…
            StarSystem::by_name(s.system).is_ok_and(|own| {
                own.mu_km3_s2 == chain.system.mu_km3_s2
                    && own.pressure_n_m2 == chain.system.pressure_n_m2
            })
        })
        .map(|s| {
            let b = sail::beta_from_area_to_mass(&chain.system, s.area_m2 / s.mass_kg);
            SailComparison {
                name: s.name.to_string(),
                beta: b,
                ratio_to_needed: b / beta.max(1e-300),
                sufficient: b >= beta,
            }
        })
        .collect()
}
