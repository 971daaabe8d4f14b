use std::f64::consts::FRAC_PI_2;
use turgor::{solve, Cell, Load, SolveOptions};
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }
}
fn main() {
    let samples: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(200);
    let seed: u64 = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(7);
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15 ^ seed);
    let opts = SolveOptions::default();
    let tight = SolveOptions {
        tol: 1e-9,
        error_tol: 1e-12,
        max_nodes: 200_000,
        ..SolveOptions::default()
    };
    let (mut ok, mut fails, mut worst) = (0, 0, 0.0f64);
    for k in 0..samples {
        let aspect = 10f64.powf(rng.range(-1.3, 0.7));
        let bending = 10f64.powf(rng.range(-7.0, -1.5));
        let theta = rng.range(0.0, FRAC_PI_2);
        let p = 10f64.powf(rng.range(-6.0, 0.3));
        let mut cell = Cell::symmetric(aspect, bending, theta).unwrap();
        let asym = k % 3 != 0;
        if asym {
            cell.bottom.youngs_modulus *= rng.range(0.3, 3.0);
            cell.bottom.thickness *= rng.range(0.5, 2.0);
            cell.bottom.length *= rng.range(0.7, 1.4);
            cell.bottom.clamp_angle = rng.range(0.0, FRAC_PI_2);
        }
        let mu = if k % 2 == 0 {
            rng.range(-0.1, 0.1)
        } else {
            0.0
        };
        let load = Load {
            pressure: cell.pressure_from_hat(p),
            moment: mu * cell.mean_stretching_modulus() * cell.lateral.length,
        };
        if std::env::var("ONLY")
            .map(|v| v != k.to_string())
            .unwrap_or(false)
        {
            continue;
        }
        if std::env::var("ONLY").is_ok() {
            for o in [&opts, &tight] {
                match solve(&cell, &load, o) {
                    Ok(e) => println!(
                        "w {:.10} phi {:.10} A {:.10} kappa {:.10} est {:.2e} nodes {}",
                        e.w_hat, e.phi, e.area_hat, e.kappa_eff_hat, e.error_estimate, e.nodes
                    ),
                    Err(e) => println!("{e}"),
                }
            }
            println!("aspect {aspect:?} bending {bending:?} theta {theta:?} p {p:?} mu {mu:?}");
        }
        let desc = format!("k={k} A={aspect:.3} B={bending:.2e} Th={theta:.3} P={p:.3e} mu={mu:.3} asym={asym} cell={cell:?}");
        match solve(&cell, &load, &opts) {
            Ok(e) => {
                ok += 1;
                if !(e.w_hat > 0.0 && e.phi.abs() < FRAC_PI_2) {
                    println!("ODD {desc}: w {} phi {}", e.w_hat, e.phi);
                }
                match solve(&cell, &load, &tight) {
                    Ok(t) => {
                        let d = [
                            (e.w_hat / t.w_hat - 1.0).abs(),
                            (e.area_hat / t.area_hat - 1.0).abs(),
                            (e.phi - t.phi).abs(),
                            (e.kappa_eff_hat - t.kappa_eff_hat).abs(),
                            e.b_eff_hat
                                .zip(t.b_eff_hat)
                                .map(|(a, b)| (a / b - 1.0).abs())
                                .unwrap_or(0.0),
                            e.k2d_hat
                                .zip(t.k2d_hat)
                                .map(|(a, b)| (a / b - 1.0).abs())
                                .unwrap_or(0.0),
                        ]
                        .into_iter()
                        .fold(0.0, f64::max);
                        let r = d / e.error_estimate.max(1e-14);
                        worst = worst.max(r);
                        if r > 1.0 && d > 1e-12 {
                            println!("ESTIMATE {desc}: diff {d:.2e} est {:.2e}", e.error_estimate);
                        }
                    }
                    Err(err) => println!("TIGHTFAIL {desc}: {err}"),
                }
            }
            Err(err) => {
                fails += 1;
                println!("FAIL {desc}: {err}");
            }
        }
    }
    println!("{ok} ok, {fails} failed, worst diff/estimate {worst:.2}");
}
