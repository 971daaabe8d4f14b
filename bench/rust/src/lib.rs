//! Benchmark cases of turgor (shared by the criterion benches).
use std::f64::consts::FRAC_PI_4;
use turgor::model::{CellModel, Datum, ModelDerivative};
use turgor::paper::{log_space, FIGURE_THETAS};
use turgor::{solve, sweep_pressures, Cell, Equilibrium, Load, SolveOptions};
use turgor_bvp::{continuation, ContinuationOptions, Family, Solution, StepScale};

/// The settings of turgor's default output: residual tolerance 1e-4, claimed error ≤ 1e-9 (6th order).
pub fn default_options() -> SolveOptions {
    SolveOptions::default()
}

/// Settings matched to the peer's accuracy (its worst error over the Fig. 3 sweep is 3.2e-7):
/// residual tolerance 1e-4 and a claimed error ≤ 3e-7 on every output (measured ≤ 1.0e-7
/// over the Fig. 3 sweep; `bench/run` prints both).
pub fn matched_options() -> SolveOptions {
    SolveOptions { tol: 1e-4, error_tol: 3e-7, ..SolveOptions::default() }
}

/// Pressure continuation of one cell model.
pub struct PressureFamily(pub CellModel);
impl Family for PressureFamily {
    type Problem = CellModel;
    type Derivative = ModelDerivative;
    fn problem(&self, lambda: f64) -> CellModel {
        self.0.with_pressure(lambda)
    }
    fn derivative(&self, lambda: f64) -> ModelDerivative {
        ModelDerivative { model: self.0.with_pressure(lambda), datum: Datum::Pressure }
    }
}

/// (i) The converged state at 𝒫 = 10^{-1.1} (𝒜 = 1/2, ℬ = 1e-4, Θ = π/4), to step from.
pub fn step_start(opts: &SolveOptions) -> (CellModel, Solution) {
    let cell = Cell::symmetric(0.5, 1e-4, FRAC_PI_4).unwrap();
    let eq = solve(&cell, &Load { pressure: 10f64.powf(-1.1), moment: 0.0 }, opts).unwrap();
    (*eq.model(), eq.solution().clone())
}

/// (i) One continuation step to 𝒫 = 0.1: tangent predictor, Newton corrector, mesh adaptation
/// to residual tolerance `tol`.
pub fn one_step(model: &CellModel, sol: &Solution, tol: f64) -> Solution {
    let opts = ContinuationOptions {
        scale: StepScale::Log { floor: 1e-6 },
        initial_step: 1.0,
        max_step: 1.0,
        min_step: 1e-4,
        max_newton_per_step: 12,
        max_path_defect: turgor_bvp::continuation::MAX_PATH_DEFECT,
        solver: turgor_bvp::SolverOptions { tol, ..Default::default() },
    };
    continuation(&PressureFamily(*model), sol.clone(), model.pressure, &[0.1], &opts, |_, _, _, _, _| Ok::<(), ()>(()))
        .unwrap()
}

/// (ii) One solve from the flaccid state to 𝒫 = 0.1.
pub fn solve_to(pressure: f64, bending: f64, opts: &SolveOptions) -> Equilibrium {
    let cell = Cell::symmetric(0.5, bending, FRAC_PI_4).unwrap();
    solve(&cell, &Load { pressure, moment: 0.0 }, opts).unwrap()
}

/// (iii) The Fig. 3 sweep: 5 Θ × 61 𝒫 (1e-6 … 1) with B̂_eff, one core.
pub fn fig3_sweep(opts: &SolveOptions) -> usize {
    let pressures = log_space(1e-6, 1.0, 61);
    let mut n = 0;
    for &theta in &FIGURE_THETAS {
        let cell = Cell::symmetric(0.5, 1e-4, theta).unwrap();
        sweep_pressures(&cell, &pressures, 0.0, opts, |eq| {
            n += eq.b_eff_hat.is_some() as usize;
            Ok(())
        })
        .unwrap();
    }
    n
}

/// (v) A converged solution resampled on a uniform mesh of `nodes` nodes.
pub fn newton_case(nodes: usize) -> (CellModel, Solution) {
    let (model, sol) = step_start(&default_options());
    let x: Vec<f64> = (0..nodes).map(|i| i as f64 / (nodes - 1) as f64).collect();
    (model, sol.resample(x))
}

/// (vi) Many independent (Θ, 𝒜, ℬ) sweeps, in parallel on `threads` threads.
pub fn parallel_sweeps(threads: usize) -> usize {
    use rayon::prelude::*;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    let cases: Vec<(f64, f64, f64)> = [0.2, 0.7, 1.2]
        .iter()
        .flat_map(|&t| [0.3, 1.0].iter().flat_map(move |&a| [1e-5, 1e-3].iter().map(move |&b| (t, a, b))))
        .collect();
    let pressures = log_space(1e-5, 0.5, 21);
    pool.install(|| {
        cases
            .par_iter()
            .map(|&(t, a, b)| {
                let mut n = 0;
                sweep_pressures(&Cell::symmetric(a, b, t).unwrap(), &pressures, 0.0, &SolveOptions::default(), |_| {
                    n += 1;
                    Ok(())
                })
                .unwrap();
                n
            })
            .sum()
    })
}
