//! `verify`: the gradient-verification harness of sailcycler.
//!
//! Every analytic derivative of the library is compared with forward-mode AD (`Dual64`,
//! through the same generic code) and with central finite differences, over many seeded
//! random cases; one table row per Jacobian block; exit code 1 if any block fails.
//!
//! ```text
//! cargo run --release -p verify -- [--legs N] [--seed S] [--tol TOL] [--n-seg N]
//! ```

mod checks;
mod table;

use clap::Parser;
use sailcycler::check::Thresholds;
use sailcycler::propagate::Tolerances;
use std::process::ExitCode;
use table::Table;

/// Gradient verification: analytic Jacobians vs forward-mode AD vs finite differences.
#[derive(Debug, Parser)]
#[command(version, about)]
struct Args {
    /// Number of random cases per family (random legs, RHS states, grids, ephemeris times
    /// per planet).
    #[arg(long, default_value_t = 20)]
    legs: usize,
    /// Seed of the random cases (leg k uses seed + k).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Integrator tolerance (relative = absolute) of the analytic, AD and FD leg evaluations.
    #[arg(long, default_value_t = 1e-13)]
    tol: f64,
    /// Number of segments of the random legs (also the largest softmax grid checked).
    #[arg(long, default_value_t = 6)]
    n_seg: usize,
}

fn header(args: &Args) -> String {
    let p = Thresholds::PROPAGATED;
    let r = Thresholds::RHS;
    format!(
        "sailcycler gradient verification: {} random cases per family, seed {}, integrator tol {:e}, {} segments per random leg\n\
         \n\
         Every analytic block A is compared with a forward-mode AD reference (Dual64 through the same generic code)\n\
         and a central finite-difference reference R (step h·max(1, |p|), h = {:e} for legs, {:e} otherwise):\n\
         \x20 abs = max_ij |A_ij − R_ij|,   rel = abs / max_ij |R_ij|   (norm-wise, relative to the block's largest entry).\n\
         A case passes a reference when abs ≤ atol OR rel ≤ rtol; a block PASSes when every case passes AD and FD.\n\
         Columns give the maxima over the cases. Thresholds:\n\
         \x20 rhs, grid, ephemeris (exact formulas): rtol/atol AD {:e}/{:e}, FD {:e}/{:e}\n\
         \x20 leg (propagated, AD and FD through the integrator at the same tol): rtol/atol AD {:e}/{:e}, FD {:e}/{:e}\n\
         \x20 (set for tol ≈ 1e-13: the analytic blocks integrate the variational equations, AD differentiates\n\
         \x20 the discrete integrator map; the two agree to O(tol), so a loose --tol fails the leg rows by design)\n",
        args.legs,
        args.seed,
        args.tol,
        args.n_seg,
        checks::LEG_FD_STEP,
        checks::SMOOTH_FD_STEP,
        r.rtol_ad,
        r.atol_ad,
        r.rtol_fd,
        r.atol_fd,
        p.rtol_ad,
        p.atol_ad,
        p.rtol_fd,
        p.atol_fd,
    )
}

/// The validated integrator tolerances of `args` (and a check of `--n-seg`).
fn tolerances(args: &Args) -> sailcycler::Result<Tolerances> {
    let tol = Tolerances::new(args.tol);
    tol.validate()?;
    sailcycler::leg::LegShape::new(args.n_seg, 0.5)?;
    Ok(tol)
}

fn run(args: &Args, tol: &Tolerances) -> sailcycler::Result<Table> {
    let mut table = Table::default();
    checks::rhs(&mut table, args.legs, args.seed)?;
    checks::legs(&mut table, args.legs, args.seed, args.n_seg, tol)?;
    checks::leg_hessians(&mut table, args.legs, args.seed, args.n_seg, tol)?;
    checks::softmax_grid(&mut table, args.legs, args.seed, args.n_seg)?;
    checks::stereographic_map(&mut table, args.legs, args.seed)?;
    checks::ephemerides(&mut table, args.legs, args.seed)?;
    checks::nlp(&mut table, args.legs, args.seed, tol)?;
    checks::hessian(&mut table, args.legs, args.seed, tol)?;
    checks::transfer(&mut table, args.legs, args.seed, tol)?;
    checks::kepler(&mut table, args.legs, args.seed)?;
    checks::mit(&mut table, args.legs, args.seed)?;
    Ok(table)
}

fn main() -> ExitCode {
    let args = Args::parse();
    let tol = match tolerances(&args) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    println!("{}", header(&args));
    let started = std::time::Instant::now();
    match run(&args, &tol) {
        Ok(table) => {
            print!("{}", table.render());
            let failed = table.rows().iter().filter(|r| !r.passed()).count();
            println!(
                "\n{} blocks, {failed} failed, {:.1} s",
                table.rows().len(),
                started.elapsed().as_secs_f64()
            );
            if table.all_passed() {
                println!("ALL PASS");
                ExitCode::SUCCESS
            } else {
                println!("FAILED");
                ExitCode::FAILURE
            }
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
