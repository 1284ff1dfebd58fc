use sailcycler::config::ProblemConfig;
use sailcycler::nlp::solve::multi_start_default;
fn main() {
    let path = std::env::args().nth(1).unwrap();
    let cfg = ProblemConfig::from_toml(&std::fs::read_to_string(path).unwrap()).unwrap();
    let chain = cfg.to_chain().unwrap();
    let ms = multi_start_default(&chain, &cfg).unwrap();
    for t in &ms.trials {
        println!(
            "trial {} {} beta {:.6} it {} {:.1}s fail {} val {:?}",
            t.trial,
            t.status,
            t.beta,
            t.iterations,
            t.wall_time_s,
            t.failed_evaluations,
            t.validation.as_ref().map(|v| (v.max_violation, v.feasible))
        );
    }
    println!("best {:?}", ms.best);
    let t = &ms.trials[0];
    let g = chain
        .constraints(&t.x, &sailcycler::propagate::Tolerances::new(1e-13))
        .unwrap();
    let g2 = chain
        .constraints(&t.x, &sailcycler::propagate::Tolerances::new(1e-12))
        .unwrap();
    let mut vals = vec![0.0; chain.jacobian_structure().len()];
    let gj = chain
        .jacobian_values(&t.x, &mut vals, &mut Vec::new())
        .unwrap();
    println!("jac-path g rows 0..6: {:?}", &gj[..6]);
    let (lo, hi) = chain.constraint_bounds();
    for i in 0..g.len() {
        println!(
            "row {i}: {:.3e} (tol12 {:.3e}) [{:.2e},{:.2e}]",
            g[i], g2[i], lo[i], hi[i]
        );
    }
    let (xl, xu) = chain.variable_bounds();
    for i in 0..t.x.len() {
        if t.x[i] < xl[i] - 1e-9 || t.x[i] > xu[i] + 1e-9 {
            println!("var {i} {} [{},{}]", t.x[i], xl[i], xu[i]);
        }
    }
}
#[allow(dead_code)]
fn dbg_rows() {}
