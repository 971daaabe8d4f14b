//! Convergence study: outputs at the default tolerance against a 100× tighter one, with the
//! claimed error estimates (`cargo run --release -p turgor --example convergence`).
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};
use turgor::{solve, Cell, Load, SolveOptions};

fn main() {
    let loose = SolveOptions::default();
    let tight = SolveOptions {
        tol: loose.tol * 1e-2,
        error_tol: 1e-11,
        max_nodes: 400_000,
        ..loose
    };
    println!(
        "{:>5} {:>7} {:>6} {:>6} | {:>9} {:>9} {:>9} {:>9} | {:>9} {:>6}",
        "𝒜", "ℬ", "Θ", "𝒫", "Δŵ", "ΔÂ", "ΔB̂", "ΔK̂", "estimate", "nodes"
    );
    for (a, b, th, p) in [
        (0.5, 1e-4, FRAC_PI_4, 0.1),
        (0.5, 1e-4, 0.0, 1e-3),
        (0.5, 1e-4, FRAC_PI_2, 1e-6),
        (2.0, 1e-7, FRAC_PI_2, 1.0),
        (0.1, 1e-2, 1.2, 0.3),
        (1.0, 1e-7, 0.3, 0.05),
    ] {
        let cell = Cell::symmetric(a, b, th).unwrap();
        let load = Load {
            pressure: p,
            moment: 0.0,
        };
        let x = solve(&cell, &load, &loose).unwrap();
        let y = solve(&cell, &load, &tight).unwrap();
        let r = |u: f64, v: f64| (u / v - 1.0).abs();
        println!(
            "{a:>5} {b:>7.0e} {th:>6.3} {p:>6.0e} | {:>9.1e} {:>9.1e} {:>9.1e} {:>9.1e} | {:>9.1e} {:>6}",
            r(x.w_hat, y.w_hat),
            r(x.area_hat, y.area_hat),
            r(x.b_eff_hat.unwrap(), y.b_eff_hat.unwrap()),
            r(x.k2d_hat.unwrap(), y.k2d_hat.unwrap()),
            x.error_estimate,
            x.nodes
        );
    }
}
