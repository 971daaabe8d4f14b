//! Success-rate census over the parameter box of the issue (run with
//! `cargo run --release -p turgor --example census [samples]`): symmetric and asymmetric cells
//! at random (𝒜, ℬ, Θ, 𝒫) and ratios; prints failures and the success rate.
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
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    let opts = SolveOptions::default();
    let (mut ok, mut total, mut worst_err, mut worst_defect) = (0, 0, 0.0f64, 0.0f64);
    let start = std::time::Instant::now();
    for k in 0..samples {
        let aspect = rng.range(0.1, 2.0);
        let bending = 10f64.powf(rng.range(-7.0, -2.0));
        let theta = rng.range(0.0, FRAC_PI_2);
        let p = if rng.next() < 0.1 {
            0.0
        } else {
            10f64.powf(rng.range(-6.0, 0.0))
        };
        let mut cell = Cell::symmetric(aspect, bending, theta).unwrap();
        if k % 2 == 1 {
            cell.bottom.youngs_modulus *= rng.range(0.5, 2.0);
            cell.bottom.thickness *= rng.range(0.7, 1.4);
            cell.bottom.length *= rng.range(0.8, 1.25);
            cell.bottom.clamp_angle = rng.range(0.0, FRAC_PI_2);
        }
        let p_dim = cell.pressure_from_hat(p);
        total += 1;
        let t = std::time::Instant::now();
        match solve(&cell, &Load { pressure: p_dim, moment: 0.0 }, &opts) {
            Ok(e) => {
                ok += 1;
                worst_err = worst_err.max(e.error_estimate);
                worst_defect = worst_defect.max(e.max_defect());
                if e.error_estimate > 1e-8 {
                    println!("large error: k={k} 𝒜={aspect:.3} ℬ={bending:.2e} Θ={theta:.3} 𝒫={p:.3e}: {:.1e}", e.error_estimate);
                }
            }
            Err(err) => println!("FAIL k={k} 𝒜={aspect:.3} ℬ={bending:.2e} Θ={theta:.3} 𝒫={p:.3e} asym={}: {err} ({:?})", k % 2, t.elapsed()),
        }
    }
    println!(
        "{ok}/{total} converged ({:.1} %), worst error estimate {worst_err:.1e}, worst defect {worst_defect:.1e}, {:.1} s",
        100.0 * ok as f64 / total as f64,
        start.elapsed().as_secs_f64()
    );
}
