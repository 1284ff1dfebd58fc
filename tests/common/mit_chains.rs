//! MIT fixtures shared by `tests/mit.rs` and `benches/nlp.rs`: the near-ballistic example's
//! chain with other v∞ caps, and the SCP as it was before its second-order correction.

use sailcycler::ballistic;
use sailcycler::config::ProblemConfig;
use sailcycler::mit::warm_start::ballistic_warm_start;
use sailcycler::mit::{scp, MitProblem};

/// The 7-pair simple Earth–Mars chain of the near-ballistic example with v∞ caps
/// `earth`/`mars` km/s (14 legs, 10 impulses each), started from the ballistic reference.
pub fn seven_pairs(earth: f64, mars: f64) -> (MitProblem, Vec<f64>) {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/earth_mars_near_ballistic.toml"
    ))
    .unwrap()
    .replace("upper_km_s = 8.0", &format!("upper_km_s = {earth:.1}"))
    .replace("upper_km_s = 12.0", &format!("upper_km_s = {mars:.1}"));
    let cfg = ProblemConfig::from_toml(&text).unwrap();
    let p = MitProblem::new(cfg.to_chain().unwrap(), cfg.n_seg).unwrap();
    let x0 = ballistic_warm_start(&p, &ballistic::compute().unwrap()).unwrap();
    (p, x0)
}

/// The SCP without its second-order correction and violation-driven penalty update (its
/// earlier, first-order form).
pub fn first_order_settings() -> scp::ScpSettings {
    scp::ScpSettings {
        second_order_correction: false,
        penalty_window: 0,
        ..scp::ScpSettings::default()
    }
}
