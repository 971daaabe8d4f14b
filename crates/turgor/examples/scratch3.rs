use turgor::*;
use std::f64::consts::*;
fn main() {
    let opts = SolveOptions::default();
    let t0 = std::time::Instant::now();
    let mut fails = 0; let mut total = 0;
    for a in [0.1, 0.3, 1.0, 2.0] { for b in [1e-7, 1e-5, 1e-3, 1e-2] { for th in [0.0, 0.4, FRAC_PI_4, 1.2, FRAC_PI_2] {
        let c = Cell::symmetric(a, b, th).unwrap();
        let t = std::time::Instant::now();
        total += 1;
        match solve(&c, &Load { pressure: 1.0, moment: 0.0 }, &opts) {
            Ok(e) => { if e.error_estimate > 1e-9 || t.elapsed().as_millis() > 300 { println!("a={a} b={b:e} th={th:.3}: w={:.6} B={:.4e} err={:.1e} nodes={} {:?}", e.w_hat, e.b_eff_hat.unwrap(), e.error_estimate, e.nodes, t.elapsed()); } }
            Err(er) => { fails += 1; println!("a={a} b={b:e} th={th:.3}: FAIL {er}"); }
        }
    }}}
    println!("{fails}/{total} failed, {:?}", t0.elapsed());
}
