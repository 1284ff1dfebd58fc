//! Criterion benchmarks of the multi-leg NLP (docs/nlp.md); figures and the linear fit in
//! `benches/NLP.md`.
//!
//! * `nlp_eval/{constraints,jacobian}/<n_pairs>`: one constraint evaluation
//!   (`Chain::constraints`, f64) and one constraint + sparse Jacobian evaluation
//!   (`Chain::jacobian_values`, what IPOPT's `eval_jac_g` costs) for simple-model Earth–Mars
//!   chains `(E, M)^n E`, n = 2 … 7 pairs (2n legs), n_seg = 10, cut 0.5, T_max = n synodic
//!   periods, no v∞ bounds (so every intermediate node carries flyby rows), integrator
//!   tolerance 1e-12 (the default), at a fixed seeded point inside the variable bounds.
//! * `nlp_hessian/{coloured,exact}/<n_pairs>`: one evaluation of the Hessian of the
//!   Lagrangian `Σ_r λ_r ∇²g_r` (what IPOPT's `eval_h` costs) on the same chains for n = 2
//!   and 7 pairs, λ random (seeded) on every row, at the solve's default `hessian_tol` 1e-8:
//!   coloured central differences of the analytic Jacobian (`nlp::hessian`) vs the exact
//!   second-order sensitivities (`chain::hessian`), run side by side.
//! * `nlp_solve/stopover_trial0`: wall time of one solve of the 2-leg (E, M, E) stop-over example
//!   (`examples/earth_mars_stopover.toml`), its trial 0 from the default guess: all
//!   proximal IPOPT rounds plus the independent validation (`nlp::solve::solve_from`),
//!   10 samples of one solve each.
//! * `mit_scp/{first_order,corrected}/8_12`: one SCP solve of the MIT of the near-ballistic
//!   example's chain (7 pairs, v∞ ≤ 8/12 km/s, 10 impulses per leg) from its ballistic warm
//!   start, without and with the second-order correction and penalty window, side by side.
//! * `nlp_solve/stopover_multistart` (only with `SAILCYCLER_BENCH_MULTISTART=1`, ~10 min):
//!   the whole 4-trial multi-start as `sailcycler solve` runs it.
//!
//! ```text
//! cargo bench --bench nlp
//! cargo bench --bench nlp -- nlp_eval        # evaluations only (~1 min)
//! cargo bench --bench nlp -- nlp_hessian     # the two Hessians side by side (~1 min)
//! ```

use criterion::{
    criterion_group, criterion_main, BenchmarkId, Criterion, SamplingMode, Throughput,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sailcycler::chain::hessian::ChainHessian;
use sailcycler::chain::Chain;
use sailcycler::config::ProblemConfig;
use sailcycler::mit::scp::{self, ScpSettings};
use sailcycler::nlp::guess::default_guess;
use sailcycler::nlp::hessian::ColouredHessian;
use sailcycler::nlp::multistart::multi_start_default;
use sailcycler::nlp::problem::variable_scales;
use sailcycler::nlp::solve::solve_from;
use std::hint::black_box;
use std::time::Duration;

#[path = "../tests/common/mit_chains.rs"]
mod mit_chains;
use mit_chains::{first_order_settings, seven_pairs};

/// The Earth–Mars chain `(E, M)^n E` of the simple model.
fn earth_mars_chain(n_pairs: usize) -> Chain {
    let mut seq: Vec<String> = Vec::new();
    for _ in 0..n_pairs {
        seq.push("\"Earth\"".into());
        seq.push("\"Mars\"".into());
    }
    seq.push("\"Earth\"".into());
    let text = format!(
        "system = \"simple\"\nsequence = [{}]\nn_seg = 10\ncut = 0.5\nt_max = {{ synodic_periods = {n_pairs} }}\n",
        seq.join(", ")
    );
    ProblemConfig::from_toml(&text).unwrap().to_chain().unwrap()
}

/// A fixed seeded point strictly inside the variable bounds: `check::random_chain_point`
/// (β ∈ [0.01, 0.1], cones in [0.1, 1.4], clocks in [−3, 3], durations 70–95 % of T_max/N,
/// logits in ±0.5, excess speeds 0.01–0.2 VU) with its directions made unit vectors.
fn seeded_point(chain: &Chain, seed: u64) -> Vec<f64> {
    let mut x = sailcycler::check::random_chain_point(chain, seed);
    let l = chain.layout();
    for k in 0..chain.n_legs() {
        for s in [l.v_out(k), l.v_in(k + 1)] {
            let norm = x[s + 1..s + 4].iter().map(|d| d * d).sum::<f64>().sqrt();
            x[s + 1..s + 4].iter_mut().for_each(|d| *d /= norm);
        }
    }
    let (lo, hi) = chain.variable_bounds();
    assert!(
        x.iter()
            .zip(lo.iter().zip(&hi))
            .all(|(v, (a, b))| a < v && v < b),
        "point outside the bounds"
    );
    x
}

fn hessian_benches(c: &mut Criterion) {
    let mut g = c.benchmark_group("nlp_hessian");
    g.warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(6))
        .sample_size(20);
    for n_pairs in [2, 7] {
        let chain = earth_mars_chain(n_pairs);
        let x = seeded_point(&chain, 7);
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let lambda: Vec<f64> = (0..chain.rows().len())
            .map(|_| rng.random_range(-1.0..1.0))
            .collect();
        let scales = variable_scales(&chain);
        let mut coloured = ColouredHessian::new(&chain, &scales, 1e-8);
        let mut exact = ChainHessian::new(&chain, 1e-8);
        let mut out = vec![0.0; chain.hessian_structure().len()];
        let mut work = Vec::new();
        g.throughput(Throughput::Elements(chain.n_legs() as u64));
        g.bench_with_input(BenchmarkId::new("coloured", n_pairs), &x, |b, x| {
            b.iter(|| {
                coloured
                    .values_into(black_box(x), &lambda, &mut work, &mut out)
                    .unwrap()
            })
        });
        g.bench_with_input(BenchmarkId::new("exact", n_pairs), &x, |b, x| {
            b.iter(|| exact.values_into(black_box(x), &lambda, &mut out).unwrap())
        });
    }
    g.finish();
}

fn eval_benches(c: &mut Criterion) {
    let mut g = c.benchmark_group("nlp_eval");
    g.warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4));
    for n_pairs in 2..=7 {
        let chain = earth_mars_chain(n_pairs);
        let x = seeded_point(&chain, 7);
        let nnz = chain.jacobian_structure().len();
        g.throughput(Throughput::Elements(chain.n_legs() as u64));
        g.bench_with_input(BenchmarkId::new("constraints", n_pairs), &x, |b, x| {
            b.iter(|| chain.constraints(black_box(x), &chain.tol).unwrap())
        });
        let mut vals = vec![0.0; nnz];
        let mut work = Vec::new();
        g.bench_with_input(BenchmarkId::new("jacobian", n_pairs), &x, |b, x| {
            b.iter(|| {
                chain
                    .jacobian_values(black_box(x), &mut vals, &mut work)
                    .unwrap()
            })
        });
        eprintln!(
            "n_pairs {n_pairs}: {} legs, {} variables, {} constraints, {} Jacobian nonzeros",
            chain.n_legs(),
            chain.layout().len(),
            chain.rows().len(),
            nnz
        );
    }
    g.finish();
}

fn stopover() -> (ProblemConfig, Chain) {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/earth_mars_stopover.toml"
    );
    let cfg = ProblemConfig::from_toml(&std::fs::read_to_string(path).unwrap()).unwrap();
    let chain = cfg.to_chain().unwrap();
    (cfg, chain)
}

fn solve_benches(c: &mut Criterion) {
    let (cfg, chain) = stopover();
    let mut g = c.benchmark_group("nlp_solve");
    g.sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_millis(1))
        .measurement_time(Duration::from_secs(60));
    g.bench_function("stopover_trial0", |b| {
        b.iter(|| {
            let mut rng = ChaCha8Rng::seed_from_u64(cfg.guess.seed);
            let start = default_guess(&chain, &cfg.guess, &mut rng);
            let t = solve_from(&chain, start, 0, &cfg.solver, &cfg.integrator).unwrap();
            assert!(t.is_feasible(), "trial 0: {}", t.status);
            t.beta
        })
    });
    if std::env::var_os("SAILCYCLER_BENCH_MULTISTART").is_some() {
        g.bench_function("stopover_multistart", |b| {
            b.iter(|| {
                let ms = multi_start_default(&chain, &cfg).unwrap();
                assert!(ms.best.is_some());
                ms.best_trial().unwrap().beta
            })
        });
    }
    g.finish();
}

fn mit_benches(c: &mut Criterion) {
    let mut g = c.benchmark_group("mit_scp");
    g.sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_millis(1))
        .measurement_time(Duration::from_secs(30));
    let (p, x0) = seven_pairs(8.0, 12.0);
    for (name, settings) in [
        ("first_order", first_order_settings()),
        ("corrected", ScpSettings::default()),
    ] {
        g.bench_with_input(BenchmarkId::new(name, "8_12"), &settings, |b, s| {
            b.iter(|| {
                let r = scp::solve(&p, &x0, s).unwrap();
                assert!(r.converged, "{}", r.message);
                r.objective
            })
        });
    }
    g.finish();
}

criterion_group!(
    nlp,
    eval_benches,
    hessian_benches,
    solve_benches,
    mit_benches
);
criterion_main!(nlp);
