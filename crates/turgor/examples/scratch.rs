use turgor::*;
use std::f64::consts::*;
fn main() {
    let opts = SolveOptions::default();
    for (a, b) in [(0.5, 1e-4), (1.0, 1e-3)] {
        for th in [FRAC_PI_2, 0.0] {
            let c = Cell::symmetric(a, b, th).unwrap();
            let e = solve(&c, &Load::default(), &opts).unwrap();
            println!("a={a} b={b} th={th}: Beff={:.12} theta0-formula={:.12} area={:.12} (flaccid {:.12}) w={:.12} err={:.2e} nodes={}",
              e.b_eff_hat.unwrap(), asymptotics::flaccid_bending_modulus_theta0(a,b), e.area_hat, asymptotics::flaccid_area(th,a), e.w_hat, e.error_estimate, e.nodes);
        }
    }
    let t0 = std::time::Instant::now();
    let c = Cell::symmetric(0.5, 1e-4, FRAC_PI_4).unwrap();
    let ps: Vec<f64> = (0..61).map(|i| 10f64.powf(-6.0 + 6.0 * i as f64 / 60.0)).collect();
    let mut n = 0;
    sweep_pressures(&c, &ps, 0.0, &opts, |e| { n+=1; if n % 10 == 1 { println!("P={:.3e} w={:.10} t={:.10} A={:.10} B={:.6e} eps={:.3e} err={:.1e} nodes={}", e.pressure_hat, e.w_hat, e.t_hat, e.area_hat, e.b_eff_hat.unwrap(), e.strain_max, e.error_estimate, e.nodes);} Ok(()) }).unwrap();
    println!("sweep {:?}", t0.elapsed());
}
