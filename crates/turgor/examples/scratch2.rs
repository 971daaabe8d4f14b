use turgor::*;
use std::f64::consts::*;
fn main() {
    let opts = SolveOptions::default();
    let top = SurfaceWall { youngs_modulus: 9000e6, thickness: 0.2e-6, length: 50e-6, clamp_angle: FRAC_PI_2 };
    let lat = LateralWall { youngs_modulus: 9000e6, thickness: 0.2e-6, length: 20e-6 };
    let c = Cell::new(top, top, lat).unwrap();
    let e = solve(&c, &Load { pressure: 0.65e6, moment: 0.0 }, &opts).unwrap();
    println!("plant: P={} w={:.6} A={:.6} err={:.1e} nodes {}", e.pressure_hat, e.w_hat, e.area_hat, e.error_estimate, e.nodes);
    for b in [1e-6, 1e-7, 1e-8] {
        let c = Cell::symmetric(0.5, b, FRAC_PI_4).unwrap();
        let t0 = std::time::Instant::now();
        for p in [1e-3, 1e-2, 1e-1, 1.0] {
          match solve(&c, &Load { pressure: p, moment: 0.0 }, &opts) {
            Ok(e) => { let tb = asymptotics::turgid_bending_modulus_hat(e.w_hat, e.t_hat, 0.5, p);
              println!("B={b:e} P={p}: Beff={:.8e} turgid={:.8e} rel={:.3e} err={:.1e} nodes={} t={:?}", e.b_eff_hat.unwrap(), tb, e.b_eff_hat.unwrap()/tb-1.0, e.error_estimate, e.nodes, t0.elapsed()); }
            Err(er) => println!("B={b:e} P={p}: {er}"),
          }
        }
    }
    // moment symmetry
    let c = Cell::symmetric(0.5, 1e-4, FRAC_PI_4).unwrap();
    for mu in [1e-4, -1e-4] {
        let e = solve(&c, &Load { pressure: 0.1, moment: mu * 0.5 }, &opts).unwrap();
        println!("mu={mu}: phi={:.12e} w={:.12} kappa_hat={:.6e}", e.phi, e.w_hat, e.kappa_eff_hat);
    }
    let e = solve(&c, &Load { pressure: 0.1, moment: 0.0 }, &opts).unwrap();
    println!("B_eff_hat {:.10}; FD: {:.10}", e.b_eff_hat.unwrap(), {
        let h = 1e-6; let ep = solve(&c, &Load { pressure: 0.1, moment: h * 0.5 }, &opts).unwrap();
        ep.w_hat * h / (0.5 * ep.phi) });
}
