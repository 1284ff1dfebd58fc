//! The families of checks. Each function runs one family over its cases and records every
//! block of every case in the [`Table`]; add a new family (flyby gradients, whole-NLP
//! Jacobian, Kepler STM, …) as one more function here and one call in `main`.

use crate::table::Table;
use nalgebra::{SVector, Vector3, Vector6};
use num_dual::Dual64;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sailcycler::check::{
    check_rhs, check_rhs_second, jacobian_ad, jacobian_fd, BlockCheck, GridLeg, Thresholds,
};
use sailcycler::dynamics::SailControl;
use sailcycler::leg::grid;
use sailcycler::propagate::Tolerances;
use sailcycler::system::{StarSystem, SYSTEM_NAMES};
use sailcycler::Result;

/// Thresholds of blocks given by exact closed-form expressions (the softmax grid, the
/// ephemeris derivatives): the same as the RHS Jacobians', [`Thresholds::RHS`].
pub const EXACT: Thresholds = Thresholds::RHS;

/// Relative FD step of the leg checks (central differences, integrator at the check
/// tolerance), as in the test-suite.
pub const LEG_FD_STEP: f64 = 1e-5;

/// Relative FD step of the softmax-grid and ephemeris checks (smooth closed forms).
pub const SMOOTH_FD_STEP: f64 = 1e-6;

/// A random state near the ecliptic between 0.4 and 2 AU with a velocity that is never
/// radial (a tangential part of 0.3–1.3 VU plus an arbitrary perturbation), so the sail
/// frame is defined.
pub fn random_state(rng: &mut ChaCha8Rng) -> Vector6<f64> {
    let rho = rng.random_range(0.4..2.0);
    let th: f64 = rng.random_range(0.0..std::f64::consts::TAU);
    let z = rng.random_range(-0.3..0.3);
    let r = Vector3::new(rho * th.cos(), rho * th.sin(), z);
    let tangential = Vector3::new(-th.sin(), th.cos(), 0.0) * rng.random_range(0.3..1.3);
    let noise = Vector3::new(
        rng.random_range(-0.3..0.3),
        rng.random_range(-0.3..0.3),
        rng.random_range(-0.3..0.3),
    );
    let v = tangential + noise;
    Vector6::new(r[0], r[1], r[2], v[0], v[1], v[2])
}

/// Random controls: cone in [0, π/2], clock in [−π, π], β in [0, 0.2].
pub fn random_control(rng: &mut ChaCha8Rng) -> SailControl<f64> {
    use std::f64::consts::{FRAC_PI_2, PI};
    SailControl {
        cone: rng.random_range(0.0..=FRAC_PI_2),
        clock: rng.random_range(-PI..PI),
        beta: rng.random_range(0.0..0.2),
    }
}

/// RHS Jacobians `∂f/∂x`, `∂f/∂(cone, clock, β)` and the contracted second derivatives
/// `ℓ·∂²v'/∂z²` (ℓ random) at `cases` random states and controls.
pub fn rhs(table: &mut Table, cases: usize, seed: u64) -> Result<()> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for k in 0..cases {
        let x = random_state(&mut rng);
        let u = random_control(&mut rng);
        let case = format!("state {k}: x = {:?}, u = {u:?}", x.as_slice());
        for b in check_rhs(&x, &u)? {
            table.add("rhs", &case, &b, Thresholds::RHS);
        }
        let l = Vector3::from_fn(|_, _| rng.random_range(-1.0..1.0));
        for b in check_rhs_second(&x, &u, &l)? {
            table.add("rhs second", &case, &b, Thresholds::RHS_SECOND);
        }
    }
    Ok(())
}

/// Every leg block (`GridLeg::check` and `GridLeg::check_node_times`) on the benchmark leg
/// and on `legs` random legs `GridLeg::random(seed + k, n_seg)`, all at integrator
/// tolerance `tol` (analytic, AD and FD alike).
pub fn legs(
    table: &mut Table,
    legs: usize,
    seed: u64,
    n_seg: usize,
    tol: &Tolerances,
) -> Result<()> {
    let cases = leg_cases(legs, seed, n_seg)?;
    for (label, leg) in &cases {
        let label = format!("{label}, cut {}", leg.shape.cut);
        for b in leg.check(tol, tol, LEG_FD_STEP)? {
            table.add("leg", &label, &b, Thresholds::PROPAGATED);
        }
        table.add(
            "leg",
            &label,
            &leg.check_node_times(tol, LEG_FD_STEP)?,
            Thresholds::PROPAGATED,
        );
    }
    Ok(())
}

/// The exact second-order leg sensitivities (`GridLeg::check_hessian`: `∇²(λᵀ mc)` over the
/// leg inputs vs hyper-dual numbers and differences of the analytic Jacobian, and the
/// gradient of the same pass) on the benchmark leg and on `legs` random legs, each with the
/// cuts 0, 0.5 and 1 (all backward, split, all forward), λ random.
pub fn leg_hessians(
    table: &mut Table,
    legs: usize,
    seed: u64,
    n_seg: usize,
    tol: &Tolerances,
) -> Result<()> {
    let cases = leg_cases(legs, seed, n_seg)?;
    for (label, leg) in &cases {
        for cut in [0.0, 0.5, 1.0] {
            let leg = GridLeg {
                shape: sailcycler::leg::LegShape::new(leg.shape.n_seg, cut)?,
                ..leg.clone()
            };
            for b in leg.check_hessian(tol, LEG_FD_STEP, seed)? {
                table.add(
                    "leg hessian",
                    &format!("{label}, cut {cut}"),
                    &b,
                    sailcycler::check::LEG_HESSIAN,
                );
            }
        }
    }
    Ok(())
}

/// The legs both leg checks run on: the benchmark leg, then `legs` random legs
/// (`GridLeg::random(seed + k, n_seg)`), each with its label.
fn leg_cases(legs: usize, seed: u64, n_seg: usize) -> Result<Vec<(String, GridLeg)>> {
    let mut cases = vec![("benchmark leg".to_string(), GridLeg::benchmark())];
    for k in 0..legs as u64 {
        cases.push((
            format!("GridLeg::random({}, {n_seg})", seed + k),
            GridLeg::random(seed + k, n_seg)?,
        ));
    }
    Ok(cases)
}

/// Column-major copy of a row-major table.
fn column_major(rows: &[Vec<f64>]) -> Vec<f64> {
    let ncol = rows.first().map_or(0, Vec::len);
    (0..ncol)
        .flat_map(|j| rows.iter().map(move |r| r[j]))
        .collect()
}

/// The softmax grid at `cases` random `(t_s, T, w)` with `n = 1 … n_max` segments:
/// `∂t_i/∂T = S_i` ([`grid::partial_sums`]) and `∂t_i/∂w_j`
/// ([`grid::node_time_logit_jacobian`]) against AD and FD of [`grid::node_times`], and the
/// O(n) chain rule [`grid::chain_to_grid`] against the explicit sums
/// `Σ_i g_i ∂t_i/∂(T, w_j)` over the AD / FD node-time Jacobians, for random `g_i`.
pub fn softmax_grid(table: &mut Table, cases: usize, seed: u64, n_max: usize) -> Result<()> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for k in 0..cases {
        let n = 1 + k % n_max.max(1);
        let t_s = rng.random_range(-10.0..10.0);
        let duration = rng.random_range(0.1..10.0);
        let w: Vec<f64> = (0..n).map(|_| rng.random_range(-3.0..3.0)).collect();
        let g: Vec<f64> = (0..=n).map(|_| rng.random_range(-1.0..1.0)).collect();
        let label = format!("case {k}: n = {n}, t_s = {t_s}, T = {duration}, w = {w:?}");
        // parameters p = [t_s, T, w_0 … w_{n−1}] → node times t_0 … t_n
        let p: Vec<f64> = [t_s, duration]
            .into_iter()
            .chain(w.iter().copied())
            .collect();
        let ad = jacobian_ad(&p, |q| Ok(grid::node_times(q[0], q[1], &q[2..])))?;
        let fd = jacobian_fd(&p, SMOOTH_FD_STEP, |q| {
            Ok(grid::node_times(q[0], q[1], &q[2..]))
        })?;
        let m = n + 1;
        let sigma = grid::softmax(&w);
        let d_t = grid::partial_sums(&sigma);
        let d_w = column_major(&grid::node_time_logit_jacobian(duration, &sigma));
        table.add(
            "grid",
            &label,
            &BlockCheck::compare("∂t_i/∂T", &d_t, &ad[m..2 * m], &fd[m..2 * m]),
            EXACT,
        );
        table.add(
            "grid",
            &label,
            &BlockCheck::compare("∂t_i/∂w_j", &d_w, &ad[2 * m..], &fd[2 * m..]),
            EXACT,
        );
        // chain rule: reference ∂y/∂p_k = Σ_i g_i ∂t_i/∂p_k with y = Σ_i g_i t_i
        let (_, c_t, c_w) = grid::chain_to_grid(duration, &sigma, &g);
        let chained: Vec<f64> = std::iter::once(c_t).chain(c_w).collect();
        let contract = |jac: &[f64]| -> Vec<f64> {
            (1..p.len())
                .map(|col| {
                    jac[col * m..(col + 1) * m]
                        .iter()
                        .zip(&g)
                        .map(|(a, b)| a * b)
                        .sum()
                })
                .collect()
        };
        table.add(
            "grid",
            &label,
            &BlockCheck::compare(
                "chain_to_grid (T, w)",
                &chained,
                &contract(&ad),
                &contract(&fd),
            ),
            EXACT,
        );
    }
    Ok(())
}

/// The stereographic steering map of the NLP (`nlp::steering`) at `cases` random points of
/// the solver's box `|p|, |q| ≤ DISK_BOUND`, on the disk and beyond it (mirrored normals), away from the
/// origin and the unit circle (where the clock's and the mirror's derivatives are not
/// defined): its Jacobian against AD and FD, its second derivatives against hyper-dual
/// numbers and FD of the Jacobian
/// ([`sailcycler::check::check_stereographic_map`]).
pub fn stereographic_map(table: &mut Table, cases: usize, seed: u64) -> Result<()> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut k = 0;
    let bound = sailcycler::nlp::steering::DISK_BOUND;
    while k < cases {
        let (p, q): (f64, f64) = (
            rng.random_range(-bound..bound),
            rng.random_range(-bound..bound),
        );
        let w = p.hypot(q);
        if w < 0.05 || (w - 1.0).abs() < 0.02 {
            continue;
        }
        let label = format!("case {k}: (p, q) = ({p}, {q}), w = {w}");
        for c in sailcycler::check::check_stereographic_map(p, q, SMOOTH_FD_STEP)? {
            table.add("steering", &label, &c, EXACT);
        }
        k += 1;
    }
    Ok(())
}

/// Ephemerides of every planet of every built-in system at `cases` random times in
/// [−30, 30] TU: velocity against d/dt of the position and acceleration against d/dt of
/// the velocity, by AD and by FD of `Planet::state_at`.
pub fn ephemerides(table: &mut Table, cases: usize, seed: u64) -> Result<()> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for name in SYSTEM_NAMES {
        let system = StarSystem::by_name(name)?;
        for planet in &system.planets {
            for _ in 0..cases {
                let t = rng.random_range(-30.0..30.0);
                let label = format!("{name} {} at t = {t} TU", planet.name);
                let s = planet.state_at(t);
                let pos =
                    |q: &[Dual64]| -> Result<SVector<Dual64, 3>> { Ok(planet.state_at(q[0]).r) };
                let vel =
                    |q: &[Dual64]| -> Result<SVector<Dual64, 3>> { Ok(planet.state_at(q[0]).v) };
                let pos_fd = |q: &[f64]| -> Result<SVector<f64, 3>> { Ok(planet.state_at(q[0]).r) };
                let vel_fd = |q: &[f64]| -> Result<SVector<f64, 3>> { Ok(planet.state_at(q[0]).v) };
                let ad_v = jacobian_ad(&[t], pos)?;
                let fd_v = jacobian_fd(&[t], SMOOTH_FD_STEP, pos_fd)?;
                let ad_a = jacobian_ad(&[t], vel)?;
                let fd_a = jacobian_fd(&[t], SMOOTH_FD_STEP, vel_fd)?;
                table.add(
                    "ephemeris",
                    &label,
                    &BlockCheck::compare("v = dr/dt", s.v.as_slice(), &ad_v, &fd_v),
                    EXACT,
                );
                table.add(
                    "ephemeris",
                    &label,
                    &BlockCheck::compare("a = dv/dt", s.a.as_slice(), &ad_a, &fd_a),
                    EXACT,
                );
            }
        }
    }
    Ok(())
}

/// The small chains of the whole-NLP checks: a flyby chain, a self-cycler, a stop-over, a
/// flyby chain on the JPL real-date ephemerides (epoch columns through the exact `d/dt`
/// of the planet states), two chains with separate sails (the β columns moved to each
/// leg's class, the epigraph rows of `max`; `sum` with three legs, two of them outbound) and
/// a periodic closure (the closing flyby rows, rotated by −n_A Σ T_k).
const NLP_PROBLEMS: [(&str, &str); 7] = [
    ("solar-jpl E-M-E 2030", "system = \"solar-jpl\"\nsequence = [\"Earth\", \"Mars\", \"Earth\"]\nn_seg = 3\ncut = 0.5\nt_max = { synodic_periods = 2 }\nt0_window = [\"2030-01-01\", \"2032-01-01\"]"),
    ("simple E-M-E", "system = \"simple\"\nsequence = [\"Earth\", \"Mars\", \"Earth\"]\nn_seg = 4\ncut = 0.5\nt_max = { synodic_periods = 2 }"),
    ("solar E-E-E-E", "system = \"solar\"\nsequence = [\"Earth\", \"Earth\", \"Earth\", \"Earth\"]\nn_seg = 3\ncut = 0.34\nt_max = { orbital_periods = 1 }"),
    (
        "altaira Eden-Yavin-Eden stop-over",
        "system = \"altaira\"\nsequence = [\"Eden\", \"Yavin\", \"Eden\"]\nn_seg = 3\ncut = 0.7\nt_max = { synodic_periods = 1 }\n[vinf.Yavin]\nupper_km_s = 0.0",
    ),
    (
        "simple E-M-E, separate sails (max)",
        "system = \"simple\"\nsequence = [\"Earth\", \"Mars\", \"Earth\"]\nn_seg = 4\ncut = 0.5\nt_max = { synodic_periods = 2 }\n[sails]\nmode = \"per_class\"\nobjective = \"max\"",
    ),
    (
        "solar E-M-E-M, separate sails (sum)",
        "system = \"solar\"\nsequence = [\"Earth\", \"Mars\", \"Earth\", \"Mars\"]\nn_seg = 3\ncut = 0.5\nt_max = { synodic_periods = 3 }\n[sails]\nmode = \"per_class\"\nobjective = \"sum\"",
    ),
    (
        "simple E-M-E-M-E, periodic closure",
        "system = \"simple\"\nsequence = [\"Earth\", \"Mars\", \"Earth\", \"Mars\", \"Earth\"]\nn_seg = 3\ncut = 0.5\nt_max = { synodic_periods = 3 }\n[closure]\nmode = \"periodic\"\nsynodic_periods = 3",
    ),
];

/// The whole-NLP constraint Jacobian (`Chain::jacobian_values`, scattered to dense) vs AD
/// and FD of the generic constraint vector, per variable group, on seeded random points of
/// six chains: simple Earth–Mars–Earth (flyby at Mars), a solar Earth self-cycler, an
/// altaira Eden–Yavin–Eden stop-over (flyby rows left out), a solar-jpl Earth–Mars–Earth
/// departing in 2030–2031 (real-date ephemerides), two with separate sails and one with a
/// periodic closure.
pub fn nlp(table: &mut Table, cases: usize, seed: u64, tol: &Tolerances) -> Result<()> {
    for (name, text) in NLP_PROBLEMS {
        let mut chain = sailcycler::config::ProblemConfig::from_toml(text)?.to_chain()?;
        chain.tol = *tol;
        for k in 0..cases.min(5) as u64 {
            let x = sailcycler::check::random_chain_point(&chain, seed + k);
            for b in sailcycler::check::check_chain(&chain, &x, LEG_FD_STEP * 0.1)? {
                table.add(
                    "nlp",
                    &format!("{name}, point {}", seed + k),
                    &b,
                    Thresholds::PROPAGATED,
                );
            }
        }
    }
    Ok(())
}

/// Both Hessians of the Lagrangian (`nlp::hessian`, coloured central differences of the
/// analytic Jacobian, and `chain::hessian`, exact second-order sensitivities) vs hyper-dual
/// second derivatives and uncoloured differences, per constraint family, on the small chains
/// of [`nlp`].
pub fn hessian(table: &mut Table, cases: usize, seed: u64, tol: &Tolerances) -> Result<()> {
    for (name, text) in NLP_PROBLEMS {
        let mut chain = sailcycler::config::ProblemConfig::from_toml(text)?.to_chain()?;
        chain.tol = *tol;
        for k in 0..cases.min(2) as u64 {
            let x = sailcycler::check::random_chain_point(&chain, seed + k);
            for b in sailcycler::check::check_chain_hessian(&chain, &x, seed + k)? {
                let thresholds = sailcycler::check::chain_hessian_thresholds(&b);
                table.add(
                    "hessian",
                    &format!("{name}, point {}", seed + k),
                    &b,
                    thresholds,
                );
            }
        }
    }
    Ok(())
}

/// Relative step of the transfer checks' central differences.
pub const TRANSFER_FD_STEP: f64 = 1e-6;

/// The transfers of [`transfer`]: a min-β softmax leg between two free phases on orbits, a
/// min-time leg from Earth on a fixed date to Mars at arrival, and the same with the
/// departure date free (Mars met at `t_dep + T`).
const TRANSFER_PROBLEMS: [(&str, &str); 3] = [
    (
        "orbit to orbit, free phases",
        "objective = \"min_beta\"\n[sail]\nc_sail = 0.05\n[start]\nelements = { a = 1.0, nu_deg = 10.0 }\nfree_phase = true\n[target]\nelements = { a = 1.3, e = 0.1, i_deg = 3.0, raan_deg = 20.0, argp_deg = 40.0, nu_deg = 200.0 }\nfree_phase = true\n[time]\ntof = 4.5\n[leg]\nn_seg = 4\ncut = 0.4\ngrid = \"softmax\"",
    ),
    (
        "Earth 2030-01-01 to Mars",
        "objective = \"min_time\"\nsystem = \"solar\"\n[sail]\nc_sail = 0.05\n[start]\nbody = \"Earth\"\nepoch = \"2030-01-01\"\n[target]\nbody = \"Mars\"\n[time]\ntof_min = 3.0\ntof_max = 6.0\n[leg]\nn_seg = 4\ncut = 0.4\ngrid = \"softmax\"",
    ),
    (
        "Earth to Mars, free departure date",
        "objective = \"min_time\"\nsystem = \"solar\"\n[sail]\nc_sail = 0.05\n[start]\nbody = \"Earth\"\nepoch_window = [\"2030-01-01\", \"2031-06-30\"]\n[target]\nbody = \"Mars\"\n[time]\ntof_min = 3.0\ntof_max = 6.0\n[leg]\nn_seg = 4\ncut = 0.4\ngrid = \"softmax\"",
    ),
];

/// The transfer NLP's hand-derived derivatives (`transfer::nlp`: the leg's blocks through
/// the grid's and the boundaries' chain rule) against the generic constraint map
/// `mismatch_at`: the Jacobian `∂mc/∂y` vs AD (`Dual64`) and central differences, the
/// Hessian of `λᵀ mc` vs hyper-dual second derivatives and central differences of the
/// analytic Jacobian, on seeded random points inside the bounds (logits and boundary
/// parameters moved off their starting values).
pub fn transfer(table: &mut Table, cases: usize, seed: u64, tol: &Tolerances) -> Result<()> {
    use sailcycler::leg::hessian::LegHessian;
    use sailcycler::leg::LegJacobian;
    use sailcycler::transfer::TransferConfig;
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x7472_616e);
    for (name, text) in TRANSFER_PROBLEMS {
        let p = TransferConfig::from_toml(text)?.to_problem()?;
        let l = p.layout();
        for k in 0..cases.min(3) {
            let mut y = sailcycler::transfer::solve::random_start(&p, seed, k);
            for j in 0..l.logits {
                y[l.logit(j)] = rng.random_range(-0.5..0.5);
            }
            for s in [l.start_phase, l.target_phase].into_iter().flatten() {
                y[s] = rng.random_range(-0.5..0.5);
            }
            let lambda = Vector6::from_fn(|_, _| rng.random_range(-1.0..1.0));
            let n = y.len();
            let mut work = LegJacobian::default();
            let (_, rows) = p.mismatch_jacobian(&y, &mut work, tol)?;
            // row-major 6 × n → column-major, as the references
            let jac: Vec<f64> = (0..n * 6).map(|i| rows[(i % 6) * n + i / 6]).collect();
            let ad = jacobian_ad(&y, |q: &[Dual64]| p.mismatch_at(q, tol))?;
            // the step of the smooth maps: legs of several TU with strong curvature leave a
            // truncation error of ~1e-6 relative at the legs' step
            let fd = jacobian_fd(&y, TRANSFER_FD_STEP, |q: &[f64]| p.mismatch_at(q, tol))?;
            let label = format!("{name}, point {k}");
            let b = BlockCheck::compare("transfer ∂mc/∂y", &jac, &ad, &fd);
            table.add("transfer", &label, &b, Thresholds::PROPAGATED);
            let h = p.lagrangian_hessian(&y, &lambda, &mut LegHessian::default(), tol)?;
            let exact: Vec<f64> = (0..n * n).map(|i| h[(i / n, i % n)]).collect();
            let ad = sailcycler::check::hessian_hyperdual(&y, |q| {
                let mc = p.mismatch_at(q, tol)?;
                Ok((0..6).fold(num_dual::HyperDual64::from(0.0), |acc, r| {
                    acc + mc[r] * lambda[r]
                }))
            })?;
            let mut fd = vec![0.0; n * n];
            let mut q = y.clone();
            for c in 0..n {
                let step = TRANSFER_FD_STEP * y[c].abs().max(1.0);
                q[c] = y[c] + step;
                let (_, jp) = p.mismatch_jacobian(&q, &mut work, tol)?;
                q[c] = y[c] - step;
                let (_, jm) = p.mismatch_jacobian(&q, &mut work, tol)?;
                q[c] = y[c];
                for r in 0..n {
                    fd[r * n + c] = (0..6)
                        .map(|i| lambda[i] * (jp[i * n + r] - jm[i * n + r]) / (2.0 * step))
                        .sum();
                }
            }
            let b = BlockCheck::compare("transfer ∇²(λᵀmc)", &exact, &ad, &fd);
            table.add("transfer", &label, &b, sailcycler::check::LEG_HESSIAN);
        }
    }
    Ok(())
}

/// Thresholds of the Kepler STM: AD through the same closed-form-in-χ code agrees to
/// rounding; FD (step 1e-7) over up to three revolutions, where STM entries reach O(100).
pub const KEPLER: Thresholds = Thresholds {
    rtol_ad: 1e-10,
    atol_ad: 1e-12,
    rtol_fd: 1e-5,
    atol_fd: 1e-7,
};

/// The Kepler STM (`kepler::propagate_with_stm`, dual-number based) vs AD and FD of the
/// generic universal-variable propagation, on seeded random elliptic and hyperbolic arcs of
/// up to three revolutions.
pub fn kepler(table: &mut Table, cases: usize, seed: u64) -> Result<()> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x6b65_706c);
    for k in 0..cases {
        let r: f64 = rng.random_range(0.5..2.0);
        let speed = (1.0_f64 / r).sqrt() * rng.random_range(0.6..1.6);
        let x0 = Vector6::new(
            r,
            0.0,
            0.0,
            rng.random_range(-0.3..0.3) * speed,
            speed,
            rng.random_range(-0.2..0.2) * speed,
        );
        let dt = rng.random_range(-20.0..20.0);
        let (_, phi) = sailcycler::kepler::propagate_with_stm(&x0, dt, 1.0)?;
        let p: Vec<f64> = x0.iter().copied().collect();
        let ad = jacobian_ad(&p, |q: &[Dual64]| {
            sailcycler::kepler::propagate(
                &SVector::<Dual64, 6>::from_column_slice(q),
                Dual64::from(dt),
                1.0,
            )
        })?;
        let fd = jacobian_fd(&p, 1e-7, |q: &[f64]| {
            sailcycler::kepler::propagate(&SVector::<f64, 6>::from_column_slice(q), dt, 1.0)
        })?;
        let b = BlockCheck::compare("Kepler STM ∂x(t)/∂x0", phi.as_slice(), &ad, &fd);
        table.add("kepler", &format!("arc {k}, dt = {dt:.2} TU"), &b, KEPLER);
    }
    Ok(())
}

/// The MIT linearisation (STM-chained Jacobian of the impulsive chain's constraints) vs AD
/// and FD, on a one-pair Earth–Mars–Earth problem at the Lambert warm start with seeded
/// random impulses.
pub fn mit(table: &mut Table, cases: usize, seed: u64) -> Result<()> {
    let text = "system = \"simple\"\nsequence = [\"Earth\", \"Mars\", \"Earth\"]\nn_seg = 3\nt_max = { synodic_periods = 1 }\n[vinf.Mars]\nupper_km_s = 9.0";
    let cfg = sailcycler::config::ProblemConfig::from_toml(text)?;
    let p = sailcycler::mit::MitProblem::new(cfg.to_chain()?, cfg.n_seg)?;
    let x_base = sailcycler::mit::warm_start::lambert_warm_start(&p)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x006d_6974);
    for k in 0..cases.min(5) {
        let mut x = x_base.clone();
        for leg in 0..p.n_legs() {
            for i in 0..p.n_seg {
                for d in 0..3 {
                    x[p.impulse(leg, i) + d] = rng.random_range(-0.02..0.02);
                }
            }
        }
        let c = sailcycler::mit::check_linearisation(&p, &x, 1e-6)?;
        let b = BlockCheck {
            name: "MIT ∂c/∂x (linearisation)".into(),
            abs_ad: c.abs_ad,
            rel_ad: c.abs_ad / c.max_entry,
            abs_fd: c.abs_fd,
            rel_fd: c.abs_fd / c.max_entry,
        };
        table.add(
            "mit",
            &format!("one pair, point {k}"),
            &b,
            Thresholds::PROPAGATED,
        );
    }
    Ok(())
}
