//! The Fig. 3 sweep at chosen settings: its time (best of 5, one core) and its largest
//! relative error on ŵ, Â, B̂_eff, Y_eff against the default settings, with the largest
//! claimed error estimate. For choosing an accuracy/speed trade-off:
//!
//! ```text
//! cargo run --release --example explore -- 1e-4 3e-7 21     # tol, error_tol, initial nodes
//! ```
use std::time::Instant;
use turgor::paper::{log_space, FIGURE_THETAS};
use turgor::{sweep_pressures, Cell, SolveOptions};

/// Rows `[ŵ, Â, B̂_eff, Y_eff]` of the sweep, its time in seconds, its largest error estimate.
fn run(opts: &SolveOptions) -> Result<(Vec<[f64; 4]>, f64, f64), turgor::Error> {
    let pressures = log_space(1e-6, 1.0, 61);
    let mut rows = vec![];
    let mut estimate: f64 = 0.0;
    let t0 = Instant::now();
    for &theta in &FIGURE_THETAS {
        let cell = Cell::symmetric(0.5, 1e-4, theta)?;
        sweep_pressures(&cell, &pressures, 0.0, opts, |eq| {
            let m = |v: Option<f64>| v.unwrap_or(f64::NAN);
            rows.push([eq.w_hat, eq.area_hat, m(eq.b_eff_hat), m(eq.y_eff_hat)]);
            estimate = estimate.max(eq.error_estimate);
            Ok(())
        })?;
    }
    Ok((rows, t0.elapsed().as_secs_f64(), estimate))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [tol, error_tol, nodes] = args.as_slice() else {
        return Err("usage: explore <tol> <error_tol> <initial_nodes>".into());
    };
    let opts = SolveOptions {
        tol: tol.parse()?,
        error_tol: error_tol.parse()?,
        initial_nodes: nodes.parse()?,
        ..SolveOptions::default()
    };
    opts.validate()?;
    let (reference, t_default, _) = run(&SolveOptions::default())?;
    let mut best = f64::INFINITY;
    let mut last = None;
    for _ in 0..5 {
        let (rows, t, estimate) = run(&opts)?;
        best = best.min(t);
        last = Some((rows, estimate));
    }
    let (rows, estimate) = last.ok_or("no run")?;
    let mut worst = [0.0f64; 4];
    for (r, q) in reference.iter().zip(&rows) {
        for k in 0..4 {
            worst[k] = worst[k].max((q[k] / r[k] - 1.0).abs());
        }
    }
    println!(
        "tol {tol} error_tol {error_tol} initial nodes {nodes}: {:.1} ms (default settings {:.1} ms); \
         error w {:.1e} A {:.1e} B {:.1e} Y {:.1e}; largest estimate {estimate:.1e}",
        best * 1e3,
        t_default * 1e3,
        worst[0],
        worst[1],
        worst[2],
        worst[3]
    );
    Ok(())
}
