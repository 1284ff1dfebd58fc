use sailcycler::check::GridLeg;
use sailcycler::leg::{grid, mismatch, LegInput, LegJacobian};
use sailcycler::propagate::Tolerances;
fn main() {
    let leg = GridLeg::benchmark();
    let times = grid::node_times(leg.t_start, leg.duration, &leg.logits);
    let inp = LegInput {
        x0: leg.x0,
        x1: leg.x1,
        times: &times,
        controls: &leg.controls,
        beta: leg.beta,
    };
    for tol in [1e-6, 1e-10, 1e-13] {
        let t = Tolerances::new(tol);
        let mut j = LegJacobian::default();
        let n = 2000;
        let s = std::time::Instant::now();
        for _ in 0..n {
            j.evaluate(&leg.shape, &inp, &t).unwrap();
        }
        let dt = s.elapsed().as_secs_f64() / n as f64;
        let s = std::time::Instant::now();
        for _ in 0..n {
            std::hint::black_box(mismatch(&leg.shape, &inp, &t).unwrap());
        }
        let dm = s.elapsed().as_secs_f64() / n as f64;
        println!(
            "tol {tol:e}: jac {:.1} us ({} evals), mismatch {:.1} us, mc = {:?}",
            dt * 1e6,
            j.evaluations,
            dm * 1e6,
            j.mc.as_slice()
        );
    }
}
