//! `sailcycler ballistic [PROBLEM.toml]`: the ballistic Aldrin-type reference, or the
//! Lambert-arc search of a problem's chain.

use sailcycler::ballistic::SearchSettings;
use sailcycler::report::{ballistic as report, output};
use sailcycler::{Error, Result};
use std::path::{Path, PathBuf};

/// `sailcycler ballistic [PROBLEM.toml] [--out DIR] [--top K]`: without a problem the
/// simple-model reference (S5), with one the chain search of that problem (its table printed).
pub fn run(problem: Option<PathBuf>, out: Option<PathBuf>, top: Option<usize>) -> Result<()> {
    let Some(problem) = problem else {
        if let Some(k) = top {
            return Err(Error::invalid(
                "--top",
                k,
                "only with a problem file (the reference has one cycler)",
            ));
        }
        return reference_main(out);
    };
    let top = top.unwrap_or(SearchSettings::default().top);
    if top == 0 {
        return Err(Error::invalid("--top", 0, "≥ 1"));
    }
    let out = out.unwrap_or_else(|| {
        output::default_out_dir(Path::new("results/ballistic"), &problem, "problem")
    });
    output::ensure_writable_dir(&out)?;
    let started = std::time::Instant::now();
    let cfg = super::read_problem(&problem)?;
    let r = report::write_seeds(&cfg, &out, top)?;
    eprintln!(
        "ballistic search {}: {} pairs of {}–{}, S = {:.3} d, {} candidates in {:.1} s",
        r.system,
        r.n_pairs,
        r.sequence[0],
        r.sequence[1],
        r.synodic_period_days,
        r.candidates.len(),
        started.elapsed().as_secs_f64()
    );
    out!(
        "{:>4}  {:<42} {:>9} {:>9} {:>9} {:>8} {:>8} {:>9} {:>9} {:>9} {:>9} {:>10}",
        "rank",
        "revolutions",
        "t0 [d]",
        "T_AB [d]",
        "T_BA [d]",
        "v∞A max",
        "v∞B max",
        "D_B",
        "D_turn",
        "D_speed",
        "D_bound",
        "D [m/s]"
    );
    for c in &r.candidates {
        let vmax = |parity: usize| {
            c.nodes
                .iter()
                .enumerate()
                .filter(|(j, _)| j % 2 == parity)
                .flat_map(|(_, n)| [n.vinf_in_km_s, n.vinf_out_km_s])
                .flatten()
                .fold(0.0, f64::max)
        };
        let d = &c.deficit_m_s;
        out!(
            "{:>4}  {:<42} {:>9.3} {:>9.3} {:>9.3} {:>8.3} {:>8.3} {:>9.2} {:>9.2} {:>9.2} {:>9.2} {:>10.2}",
            c.rank,
            c.revolutions,
            c.t0_days,
            c.leg_durations_days[0],
            c.leg_durations_days[1],
            vmax(0),
            vmax(1),
            d.b_jump_m_s,
            d.turn_excess_m_s,
            d.speed_mismatch_m_s,
            d.vinf_bounds_m_s,
            d.total_m_s
        );
    }
    eprintln!(
        "(T_AB, T_BA of pair 0; v∞ in km/s; deficits in m/s) wrote {}",
        out.join("seeds.json").display()
    );
    Ok(())
}

/// `sailcycler ballistic` without a problem: the reference, as before.
fn reference_main(out: Option<PathBuf>) -> Result<()> {
    let out = out.unwrap_or_else(|| Path::new("results").join("ballistic"));
    output::ensure_writable_dir(&out)?;
    let r = report::write_reference(&out)?;
    eprintln!(
        "ballistic Aldrin-type cycler: t0 = {:.3} d, E→M {:.3} d, M→E {:.3} d ({}); v∞ Earth {:.4} km/s, Mars {:.4} km/s; Earth turn {:.3}° (unpowered r_p would be {:.0} km)",
        r.t0_days, r.earth_mars_days, r.mars_earth_days, r.revolutions, r.vinf_earth_departure_km_s, r.vinf_mars_km_s, r.earth_turn_deg[0], r.required_periapsis_km
    );
    for c in &r.flyby_costs {
        eprintln!("  r_p,min = {:<10} ({:.0} km): δ_max = {:.3}°, Δv = {:.2} m/s per flyby, {:.1} m/s per 7-flyby cycle, {:.1} m/s over the open chain", c.rule, c.r_p_min_km, c.max_turn_deg, c.dv_per_flyby_m_s, c.dv_per_cycle_m_s, c.dv_open_chain_m_s);
    }
    eprintln!("wrote {}", out.join("ballistic.json").display());
    Ok(())
}
