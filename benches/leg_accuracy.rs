//! Jacobian accuracy of the benchmark leg, ours and pykep's, against tight references, and
//! the pykep/ours timing ratios (`benches/README.md` is written from its output).
//!
//! ```text
//! cargo bench --bench leg                  # criterion timings (read back here, if present)
//! benches/.venv/bin/python benches/pykep_leg.py   # writes benches/pykep_leg_results.json
//! cargo bench --bench leg_accuracy         # this report
//! ```
//!
//! `PYKEP_RESULTS=<path>` reads another pykep JSON (e.g. one written with `--out`).
//!
//! Our blocks at tol 1e-6 and 1e-10 are compared with ours at 1e-13 and with pykep's at
//! heyoka tol 1e-16 (taken from the JSON in sailcycler's sign: pykep's mismatch is
//! `x_fwd − x_bck`, ours `x_bck − x_fwd`); pykep's own 1e-6 / 1e-10 blocks are compared with
//! its 1e-16 ones. Errors: `abs = max|A − R|`, `rel = abs / max|R|` (norm-wise), as in
//! `sailcycler::check::block_error`.

use sailcycler::check::{block_error, GridLeg};
use sailcycler::leg::{grid, mismatch, LegJacobian};
use sailcycler::propagate::Tolerances;
use serde_json::Value;
use std::path::{Path, PathBuf};

#[path = "common/leg_tolerances.rs"]
mod leg_tolerances;

/// Tolerances compared (ours and pykep's), with pykep's JSON keys.
const TOLERANCES: [(f64, &str, &str); 2] = [(1e-6, "1e-6", "1e-06"), (1e-10, "1e-10", "1e-10")];
// our tolerances, the ones `benches/leg.rs` times (every decade), loosest first
use leg_tolerances::LEG_TOLERANCES as OUR_TOLERANCES;
/// Our reference tolerance.
const OUR_REFERENCE: f64 = 1e-13;
/// pykep's reference key in the JSON (heyoka tol 1e-16).
const PYKEP_REFERENCE: &str = "1e-16";

/// The compared blocks, each flattened column-major; β is ours only (pykep's integrator
/// has no β variations; its JSON holds a tight FD ∂mc/∂β, compared separately).
#[derive(Debug, Clone)]
struct Blocks {
    named: Vec<(&'static str, Vec<f64>)>,
}

const NAMES: [(&str, &str); 6] = [
    ("mc", "mismatch"),
    ("∂mc/∂x0", "dmc_dx0"),
    ("∂mc/∂x1", "dmc_dx1"),
    ("∂mc/∂(cone,clock)", "dmc_dcontrols"),
    ("∂mc/∂t_i", "dmc_dtgrid"),
    ("∂mc/∂T", "dmc_dT"),
];

fn ours(tol: f64) -> (Blocks, Vec<f64>, usize) {
    let leg = GridLeg::benchmark();
    let times = leg.times();
    let inp = leg.input(&times);
    let mut j = LegJacobian::default();
    j.evaluate(&leg.shape, &inp, &Tolerances::new(tol))
        .expect("benchmark leg evaluates");
    let sigma = grid::softmax(&leg.logits);
    let (_, d_t, _) = grid::chain_to_grid(leg.duration, &sigma, &j.d_times);
    let flat = |vs: &[nalgebra::Vector6<f64>]| {
        vs.iter()
            .flat_map(|v| v.iter().copied())
            .collect::<Vec<_>>()
    };
    let named = vec![
        ("mc", j.mc.as_slice().to_vec()),
        ("∂mc/∂x0", j.d_x0.as_slice().to_vec()),
        ("∂mc/∂x1", j.d_x1.as_slice().to_vec()),
        (
            "∂mc/∂(cone,clock)",
            j.d_controls
                .iter()
                .flat_map(|m| m.iter().copied())
                .collect(),
        ),
        ("∂mc/∂t_i", flat(&j.d_times)),
        ("∂mc/∂T", d_t.as_slice().to_vec()),
    ];
    (
        Blocks { named },
        j.d_beta.as_slice().to_vec(),
        j.evaluations,
    )
}

/// The state-only mismatch `leg::mismatch` (its own step-size sequence: error control on
/// the 6 state components only) at `tol`.
fn ours_mismatch_only(tol: f64) -> Vec<f64> {
    let leg = GridLeg::benchmark();
    let times = leg.times();
    let inp = leg.input(&times);
    mismatch(&leg.shape, &inp, &Tolerances::new(tol))
        .expect("benchmark leg evaluates")
        .as_slice()
        .to_vec()
}

/// A JSON number array (vector) or array of rows (matrix), flattened column-major.
fn column_major(v: &Value) -> Vec<f64> {
    let num = |x: &Value| x.as_f64().expect("number");
    let rows = v.as_array().expect("array");
    match rows.first() {
        Some(Value::Array(first)) => (0..first.len())
            .flat_map(|j| rows.iter().map(move |r| num(&r[j])))
            .collect(),
        _ => rows.iter().map(num).collect(),
    }
}

fn pykep(json: &Value, key: &str) -> Blocks {
    let r = &json["results"][key];
    let named = NAMES
        .iter()
        .map(|&(ours, theirs)| {
            let v = if theirs == "mismatch" {
                column_major(&r["mismatch_sailcycler_sign"])
            } else {
                column_major(&r["gradients_sailcycler_sign"][theirs]["data"])
            };
            (ours, v)
        })
        .collect();
    Blocks { named }
}

fn compare(a: &Blocks, b: &Blocks) -> Vec<(f64, f64)> {
    a.named
        .iter()
        .zip(&b.named)
        .map(|((n, x), (m, y))| {
            assert_eq!(n, m);
            assert_eq!(
                x.len(),
                y.len(),
                "block {n}: {} vs {} entries",
                x.len(),
                y.len()
            );
            block_error(x, y)
        })
        .collect()
}

fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("target"))
}

/// Criterion's median estimate [µs] of `leg/<function>/<tol>`, if `cargo bench --bench leg`
/// has been run.
fn criterion_median_us(function: &str, tol: &str) -> Option<f64> {
    let p = target_dir()
        .join("criterion/leg")
        .join(function)
        .join(tol)
        .join("new/estimates.json");
    let v: Value = serde_json::from_str(&std::fs::read_to_string(p).ok()?).ok()?;
    Some(v["median"]["point_estimate"].as_f64()? / 1e3)
}

fn main() {
    let path = std::env::var_os("PYKEP_RESULTS")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/pykep_leg_results.json")
        });
    let json: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e}; run `benches/.venv/bin/python benches/pykep_leg.py` first",
            path.display()
        )
    }))
    .expect("valid JSON");
    let (our_ref, our_ref_beta, _) = ours(OUR_REFERENCE);
    let pk_ref = pykep(&json, PYKEP_REFERENCE);
    let pk_beta = column_major(&json["dmc_dbeta_fd_tight"]["sailcycler_sign"]);
    println!(
        "pykep results: {} (generated {})",
        path.display(),
        json["generated_utc"]
    );
    println!("errors: abs = max|A − R|, rel = abs / max|R| (norm-wise)\n");

    println!(
        "Reference agreement: ours at tol {OUR_REFERENCE:e} vs pykep at tol {PYKEP_REFERENCE}\n"
    );
    println!("| block | abs | rel |\n|---|---|---|");
    for ((name, _), (abs, rel)) in our_ref.named.iter().zip(compare(&our_ref, &pk_ref)) {
        println!("| {name} | {abs:.2e} | {rel:.2e} |");
    }
    let (abs, rel) = block_error(&our_ref_beta, &pk_beta);
    println!("| ∂mc/∂β (pykep: central FD + Richardson at tol 1e-16) | {abs:.2e} | {rel:.2e} |\n");

    for (tol, name, key) in TOLERANCES {
        let (mine, beta, evals) = ours(tol);
        let theirs = pykep(&json, key);
        println!(
            "Accuracy at tol {name} (ours: {evals} RHS evaluations per mismatch + Jacobians)\n"
        );
        println!("| block | ours vs ours {OUR_REFERENCE:e} (abs / rel) | ours vs pykep {PYKEP_REFERENCE} (abs / rel) | pykep vs pykep {PYKEP_REFERENCE} (abs / rel) |");
        println!("|---|---|---|---|");
        let a = compare(&mine, &our_ref);
        let b = compare(&mine, &pk_ref);
        let c = compare(&theirs, &pk_ref);
        for (k, (block, _)) in mine.named.iter().enumerate() {
            println!(
                "| {block} | {:.2e} / {:.2e} | {:.2e} / {:.2e} | {:.2e} / {:.2e} |",
                a[k].0, a[k].1, b[k].0, b[k].1, c[k].0, c[k].1
            );
        }
        let (ab, rb) = block_error(&beta, &our_ref_beta);
        let (ap, rp) = block_error(&beta, &pk_beta);
        println!("| ∂mc/∂β | {ab:.2e} / {rb:.2e} | {ap:.2e} / {rp:.2e} (vs FD) | not provided |\n");
    }

    println!("Timing, median per call [µs] (ours: criterion `cargo bench --bench leg`; pykep: timeit, from the JSON)\n");
    println!("| tol | ours mismatch | pykep mismatch | ratio pykep/ours | ours mismatch + Jacobians | pykep mismatch + gradients | ratio pykep/ours |");
    println!("|---|---|---|---|---|---|---|");
    let pykep_us = |key: &str, what: &str| {
        json["results"][key]["timing_us_per_call"][what]["median_us"]
            .as_f64()
            .expect("pykep timing")
    };
    let ratio =
        |num: f64, den: Option<f64>| den.map_or("–".to_string(), |d| format!("{:.2}", num / d));
    let us = |t: Option<f64>| {
        t.map_or("(run `cargo bench --bench leg`)".to_string(), |t| {
            format!("{t:.1}")
        })
    };
    for (_, name, key) in TOLERANCES {
        let (pk_mc, pk_jac) = (pykep_us(key, "mc_only"), pykep_us(key, "mc_plus_grad"));
        let (mc, jac) = (
            criterion_median_us("mismatch", name),
            criterion_median_us("mismatch_and_jacobians", name),
        );
        println!(
            "| {name} | {} | {pk_mc:.1} | {} | {} | {pk_jac:.1} | {} |",
            us(mc),
            ratio(pk_mc, mc),
            us(jac),
            ratio(pk_jac, jac)
        );
    }

    // Equal or better accuracy: for each pykep tolerance, the loosest of our tolerances whose
    // worst block error (norm-wise relative, vs pykep at 1e-16) is no larger than pykep's.
    println!("\nOur worst norm-wise relative error vs pykep at {PYKEP_REFERENCE} per benchmarked tolerance (criterion medians [µs])\n");
    println!("| our tol | mismatch-only mc rel | mismatch [µs] | worst block rel (mc + Jacobians) | RHS evaluations | mismatch + Jacobians [µs] |");
    println!("|---|---|---|---|---|---|");
    let worst = |e: &[(f64, f64)]| e.iter().map(|x| x.1).fold(0.0, f64::max);
    let pk_mc_ref = &pk_ref.named[0].1;
    // (tol name, mismatch-only mc error, worst block error of the Jacobian pass)
    let ours_worst: Vec<(&str, f64, f64)> = OUR_TOLERANCES
        .iter()
        .map(|&(tol, name)| {
            let (blocks, _, evals) = ours(tol);
            let w = worst(&compare(&blocks, &pk_ref));
            let mc = block_error(&ours_mismatch_only(tol), pk_mc_ref).1;
            println!(
                "| {name} | {mc:.1e} | {} | {w:.1e} | {evals} | {} |",
                us(criterion_median_us("mismatch", name)),
                us(criterion_median_us("mismatch_and_jacobians", name))
            );
            (name, mc, w)
        })
        .collect();

    println!("\nAt equal or better accuracy: mismatch + all Jacobians, worst norm-wise relative block error vs pykep at {PYKEP_REFERENCE}\n");
    println!("| pykep tol | pykep worst rel | pykep [µs] | our tol | our worst rel | ours [µs] | ratio pykep/ours |");
    println!("|---|---|---|---|---|---|---|");
    for (_, _, key) in TOLERANCES {
        let pk_worst = worst(&compare(&pykep(&json, key), &pk_ref));
        let pk_jac = pykep_us(key, "mc_plus_grad");
        match ours_worst.iter().find(|(_, _, w)| *w <= pk_worst) {
            Some(&(name, _, w)) => {
                let jac = criterion_median_us("mismatch_and_jacobians", name);
                println!(
                    "| {key} | {pk_worst:.1e} | {pk_jac:.1} | {name} | {w:.1e} | {} | {} |",
                    us(jac),
                    ratio(pk_jac, jac)
                );
            }
            None => {
                println!("| {key} | {pk_worst:.1e} | {pk_jac:.1} | none benchmarked | – | – | – |")
            }
        }
    }

    println!("\nAt equal or better accuracy: mismatch only (ours `leg::mismatch`), relative mc error vs pykep at {PYKEP_REFERENCE}\n");
    println!("| pykep tol | pykep mc rel | pykep [µs] | our tol | our mc rel | ours [µs] | ratio pykep/ours |");
    println!("|---|---|---|---|---|---|---|");
    for (_, _, key) in TOLERANCES {
        let pk_mc = compare(&pykep(&json, key), &pk_ref)[0].1;
        let pk_t = pykep_us(key, "mc_only");
        match ours_worst.iter().find(|(_, mc, _)| *mc <= pk_mc) {
            Some(&(name, mc, _)) => {
                let t = criterion_median_us("mismatch", name);
                println!(
                    "| {key} | {pk_mc:.1e} | {pk_t:.1} | {name} | {mc:.1e} | {} | {} |",
                    us(t),
                    ratio(pk_t, t)
                );
            }
            None => println!("| {key} | {pk_mc:.1e} | {pk_t:.1} | none benchmarked | – | – | – |"),
        }
    }
}
