//! The Fig. 3 sweep at chosen settings: its time (best of 5, one core) and its largest
//! relative error on ŵ, Â, B̂_eff, Y_eff against a tight solve (`tol` 1e-8, `error_tol`
//! 1e-13), with the largest claimed error estimate and its ratio to the error. For choosing an accuracy/speed trade-off:
//!
//! ```text
//! cargo run --release --example explore -- 1e-4 3e-7 21     # tol, error_tol, initial nodes
//! ```
use std::time::Instant;
use turgor::paper::{log_space, FIGURE_THETAS};
use turgor::{sweep_pressures, Cell, SolveOptions};

/// Rows `[ŵ, Â, B̂_eff, Y_eff]` of the sweep with their error estimates, its time in seconds.
type Rows = (Vec<[f64; 4]>, Vec<f64>);

fn run(opts: &SolveOptions) -> Result<(Rows, f64, f64), turgor::Error> {
    let pressures = log_space(1e-6, 1.0, 61);
    let mut rows = vec![];
    let mut estimates = vec![];
    let mut estimate: f64 = 0.0;
    let t0 = Instant::now();
    for &theta in &FIGURE_THETAS {
        let cell = Cell::symmetric(0.5, 1e-4, theta)?;
        sweep_pressures(&cell, &pressures, 0.0, opts, |eq| {
            let m = |v: Option<f64>| v.unwrap_or(f64::NAN);
            rows.push([eq.w_hat, eq.area_hat, m(eq.b_eff_hat), m(eq.y_eff_hat)]);
            estimate = estimate.max(eq.error_estimate);
            estimates.push(eq.error_estimate);
            Ok(())
        })?;
    }
    Ok(((rows, estimates), t0.elapsed().as_secs_f64(), estimate))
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
    let (_, t_default, _) = run(&SolveOptions::default())?;
    let tight = SolveOptions { tol: 1e-8, error_tol: 1e-13, ..SolveOptions::default() };
    let ((reference, _), _, _) = run(&tight)?;
    let mut best = f64::INFINITY;
    let mut last = None;
    for _ in 0..5 {
        let (rows, t, estimate) = run(&opts)?;
        best = best.min(t);
        last = Some((rows, estimate));
    }
    let ((rows, estimates), estimate) = last.ok_or("no run")?;
    let mut worst = [0.0f64; 4];
    let mut honesty: f64 = 0.0;
    for ((r, q), e) in reference.iter().zip(&rows).zip(&estimates) {
        for k in 0..4 {
            let err = (q[k] / r[k] - 1.0).abs();
            worst[k] = worst[k].max(err);
            // Errors at round-off (the reference's own accuracy, ~1e-13) are not judged.
            if err > 1e-12 {
                if err / e > honesty && std::env::var_os("EXPLORE_DEBUG").is_some() {
                    eprintln!("row {} output {k}: error {err:.2e} estimate {e:.2e}", rows.iter().position(|x| x == q).unwrap_or(0));
                }
                honesty = honesty.max(err / e);
            }
        }
    }
    println!(
        "tol {tol} error_tol {error_tol} initial nodes {nodes}: {:.1} ms (default settings {:.1} ms); \
         error w {:.1e} A {:.1e} B {:.1e} Y {:.1e}; largest estimate {estimate:.1e}; worst error/estimate {:.2}",
        best * 1e3,
        t_default * 1e3,
        worst[0],
        worst[1],
        worst[2],
        worst[3],
        honesty
    );
    Ok(())
}
