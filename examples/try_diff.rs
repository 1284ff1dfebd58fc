use sailcycler::config::ProblemConfig;
use sailcycler::nlp::{guess::default_guess, solve::solve_from};
use rand::SeedableRng;
fn main() {
    let path = std::env::args().nth(1).unwrap();
    let mut cfg = ProblemConfig::from_toml(&std::fs::read_to_string(path).unwrap()).unwrap();
    cfg.solver.print_level = 0;
    let chain = cfg.to_chain().unwrap();
    let l = chain.layout();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let start = default_guess(&chain, &cfg.guess, &mut rng);
    let mut prev: Option<Vec<f64>> = None;
    for it in [400, 410, 420, 430] {
        cfg.solver.max_iter = it;
        let t = solve_from(&chain, start.clone(), 0, &cfg.solver, &cfg.integrator).unwrap();
        if let Some(p) = &prev {
            let d: Vec<f64> = t.x.iter().zip(p).map(|(a, b)| (a - b).abs()).collect();
            let n = chain.shape.n_seg;
            let mut cone = 0f64; let mut clock = 0f64; let mut dur = 0f64; let mut lg = 0f64; let mut v = 0f64; let mut dir = 0f64;
            for k in 0..chain.n_legs() { for i in 0..n { cone = cone.max(d[l.cone(k,i)]); clock = clock.max(d[l.clock(k,i)]); } dur = dur.max(d[l.duration(k)]); for i in 0..n-1 { lg = lg.max(d[l.logit(k,i)]); } for s in [l.v_out(k), l.v_in(k+1)] { v = v.max(d[s]); for q in 1..4 { dir = dir.max(d[s+q]); } } }
            println!("it {it}: beta {:.3e} t0 {:.3e} cone {cone:.3e} clock {clock:.3e} dur {dur:.3e} logit {lg:.3e} v {v:.3e} dir {dir:.3e}", d[0], d[1]);
            let cones: Vec<String> = (0..n).map(|i| format!("{:.3}", t.x[l.cone(0,i)])).collect();
            println!("   cones leg0 {}", cones.join(" "));
        }
        prev = Some(t.x);
    }
}
