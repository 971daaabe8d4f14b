//! Natural-parameter continuation with a tangent predictor and adaptive steps.
//!
//! A [`Family`] is a BVP depending on one datum `λ` (a pressure, a moment…). Starting from a
//! converged solution at `λ₀`, [`continuation`] walks to each target in turn: it predicts with
//! the exact tangent `dZ/dλ` (one solve with the factored Newton matrix), corrects with
//! [`crate::solver::solve`] (Newton plus mesh refinement), and adapts the step to the Newton effort. Steps are
//! taken in `λ` or in `ln λ` ([`StepScale`]).
//!
//! Natural-parameter continuation can leave its branch: after a step too long for the
//! predictor, Newton may converge to another root of the discrete system, and near a fold
//! (the largest load the branch carries) it always will. Two checks reject such correctors
//! like failed ones (the step is retried shorter; at the minimum step the continuation stops
//! and says where):
//!
//! * the family's admissible set ([`Family::admissible`], e.g. no inside-out cells);
//! * the path defect of the step: the change `ΔZ` must agree with the trapezoid rule on the
//!   tangents at its two ends, `‖ΔZ − Δλ (Z'₀ + Z'₁)/2‖ ≤ 0.5 ‖ΔZ‖` (weighted max-norms
//!   at the old nodes; the bound is [`ContinuationOptions::max_path_defect`], by default
//!   [`MAX_PATH_DEFECT`]). Along one smooth branch the defect is
//!   `O(Δλ²)` and shrinks with the step; a jump to another branch leaves it `O(1)`. The
//!   tangent at the new end is the next step's predictor, so the check costs nothing extra.

use crate::error::BvpError;
use crate::problem::{BvpProblem, DataDerivative};
use crate::solver::{
    solve_linearized, weights, Linearization, Sensitivity, Solution, SolverOptions,
};
use thiserror::Error;

/// A one-parameter family of boundary-value problems.
pub trait Family {
    /// The problem at one value of `λ`.
    type Problem: BvpProblem;
    /// Its derivative with respect to `λ`.
    type Derivative: DataDerivative;
    /// The problem at `λ`.
    fn problem(&self, lambda: f64) -> Self::Problem;
    /// `∂(problem)/∂λ` at `λ`.
    fn derivative(&self, lambda: f64) -> Self::Derivative;
    /// Whether a converged solution at `λ` belongs to the branch being followed (for a
    /// physical model: is physically admissible). Newton can converge to another root of the
    /// discrete system after a long step; such a corrector is rejected and the step retried
    /// shorter. All solutions are admissible unless the family says otherwise.
    fn admissible(&self, _lambda: f64, _sol: &Solution) -> bool {
        true
    }
}

/// The default largest path defect of a step (module documentation). Steps of the pressure
/// continuations in turgor's census (1000 cells, 7581 steps) reach 0.27; the first moment step
/// that jumped past a fold to another branch had 1.9.
pub const MAX_PATH_DEFECT: f64 = 0.5;

/// Changes `‖ΔZ‖` below this (weighted max-norm) are not checked for a path defect: there the
/// defect would measure the mesh refinement's change of the discrete solution rather than
/// the path (a jump to another branch changes the solution by `O(1)`).
const PATH_DEFECT_FLOOR: f64 = 1e-3;

/// The path defect of a step from `old` (tangent `t0`) to `new` (tangent `t1`) over `Δλ = dl`:
/// `‖ΔZ − Δλ (t0 + t1)/2‖ / max(‖ΔZ‖, floor)`, in the max-norm weighted by `1/(1 + max|·|)`
/// of `old`, over the states at the old nodes (which refinement keeps) and the parameters.
/// `None` if the new mesh does not contain the old nodes.
fn path_defect(
    old: &Solution,
    t0: &Sensitivity,
    new: &Solution,
    t1: &Sensitivity,
    dl: f64,
) -> Option<f64> {
    let n = old.n;
    let w = weights(old, old.p.len());
    let (mut defect, mut change) = (0.0f64, 0.0f64);
    let mut add = |w: f64, dz: f64, d0: f64, d1: f64| {
        defect = defect.max(((dz - 0.5 * dl * (d0 + d1)) * w).abs());
        change = change.max((dz * w).abs());
    };
    let mut j = 0;
    for (i, &x) in old.x.iter().enumerate() {
        while j < new.x.len() && new.x[j] < x {
            j += 1;
        }
        if new.x.get(j) != Some(&x) {
            return None;
        }
        for (c, &wc) in w[..n].iter().enumerate() {
            let (a, b) = (i * n + c, j * n + c);
            add(wc, new.y[b] - old.y[a], t0.dy[a], t1.dy[b]);
        }
    }
    for (c, (&p1, &p0)) in new.p.iter().zip(&old.p).enumerate() {
        add(w[n + c], p1 - p0, t0.dp[c], t1.dp[c]);
    }
    Some(defect / change.max(PATH_DEFECT_FLOOR))
}

/// The coordinate in which steps are measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepScale {
    /// Steps `Δλ`.
    Linear,
    /// Steps `Δ ln λ` for `λ ≥ floor`; from below `floor` the first step goes to `floor`
    /// (or straight to the target if it is smaller).
    Log { floor: f64 },
}

/// Options of [`continuation`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContinuationOptions {
    /// Step coordinate.
    pub scale: StepScale,
    /// First step (in the step coordinate).
    pub initial_step: f64,
    /// Largest step.
    pub max_step: f64,
    /// Smallest step before giving up.
    pub min_step: f64,
    /// A step whose Newton iterations exceed this is retried with a smaller step.
    pub max_newton_per_step: usize,
    /// Largest accepted path defect of a step (module documentation; [`MAX_PATH_DEFECT`] by
    /// default, `f64::INFINITY` turns the check off).
    pub max_path_defect: f64,
    /// Options of each corrector solve.
    pub solver: SolverOptions,
}

impl Default for ContinuationOptions {
    fn default() -> Self {
        Self {
            scale: StepScale::Linear,
            initial_step: 0.1,
            max_step: 1.0,
            min_step: 1e-6,
            max_newton_per_step: 12,
            max_path_defect: MAX_PATH_DEFECT,
            solver: SolverOptions::default(),
        }
    }
}

/// Where and why continuation stopped.
#[derive(Debug, Clone, PartialEq, Error)]
#[error(
    "continuation stopped at λ = {reached:.6e} on the way to {target:.6e} (trying λ = {attempted:.6e}, \
     step {step:.3e}): {cause}"
)]
pub struct ContinuationFailure {
    /// The last value of `λ` with a converged solution.
    pub reached: f64,
    /// The target being walked to.
    pub target: f64,
    /// The value of the last, failed attempt.
    pub attempted: f64,
    /// The last step size tried (in the step coordinate).
    pub step: f64,
    /// The last solver error.
    pub cause: BvpError,
    /// The last solution's RMS residual.
    pub residual: f64,
    /// The unknown parameters of the last converged solution (at `reached`).
    pub params: Vec<f64>,
}

/// Continuation failed, or the per-target callback returned an error.
#[derive(Debug, Error)]
pub enum ContinuationError<E> {
    /// The path could not be followed.
    #[error(transparent)]
    Failed(ContinuationFailure),
    /// The callback asked to stop.
    #[error("stopped by the caller")]
    Callback(E),
}

fn next_lambda(scale: StepScale, lambda: f64, target: f64, step: f64) -> f64 {
    let up = target > lambda;
    let candidate = match scale {
        StepScale::Linear => {
            if up {
                lambda + step
            } else {
                lambda - step
            }
        }
        StepScale::Log { floor } => {
            if lambda < floor {
                if up {
                    floor
                } else {
                    target
                }
            } else if up {
                lambda * step.exp()
            } else {
                let v = lambda * (-step).exp();
                if v < floor {
                    target.max(0.0)
                } else {
                    v
                }
            }
        }
    };
    if up {
        candidate.min(target)
    } else {
        candidate.max(target)
    }
}

/// Follow the family from `(λ₀, start)` through `targets` (monotone in the direction of
/// travel), calling `on_target(index, λ, solution, problem, linearization)` at each, where
/// `linearization` is the factored Newton matrix at that solution (for further exact
/// sensitivities at no extra factorization). Returns the solution at the last target.
pub fn continuation<F, E, C>(
    family: &F,
    start: Solution,
    lambda0: f64,
    targets: &[f64],
    opts: &ContinuationOptions,
    mut on_target: C,
) -> Result<Solution, ContinuationError<E>>
where
    F: Family,
    C: FnMut(usize, f64, &Solution, &F::Problem, &mut Linearization) -> Result<(), E>,
{
    let mut lambda = lambda0;
    let mut sol = start;
    let mut step = opts.initial_step;
    let mut scale = opts.scale;
    let sopts = SolverOptions {
        max_newton_iterations: opts.max_newton_per_step,
        ..opts.solver
    };
    let failed =
        |reached: f64, target: f64, attempted: f64, step: f64, cause: BvpError, sol: &Solution| {
            ContinuationError::Failed(ContinuationFailure {
                reached,
                target,
                attempted,
                step,
                cause,
                residual: sol.max_residual,
                params: sol.p.clone(),
            })
        };
    let mut lin = Linearization::new(&family.problem(lambda), &sol).map_err(|cause| {
        let target = targets.first().copied().unwrap_or(lambda);
        failed(lambda, target, lambda, step, cause, &sol)
    })?;
    let mut tangent = lin.sensitivity(&family.problem(lambda), &family.derivative(lambda));
    for (idx, &target) in targets.iter().enumerate() {
        while lambda != target {
            loop {
                let next = next_lambda(scale, lambda, target, step);
                let dl = next - lambda;
                let mut guess = sol.clone();
                for (v, d) in guess.y.iter_mut().zip(&tangent.dy) {
                    *v += dl * d;
                }
                for (v, d) in guess.p.iter_mut().zip(&tangent.dp) {
                    *v += dl * d;
                }
                let next_problem = family.problem(next);
                let corrected = solve_linearized(&next_problem, guess, &sopts, Some(&lin))
                    .and_then(|(new, mut new_lin)| {
                        if !family.admissible(next, &new) {
                            return Err(BvpError::Inadmissible);
                        }
                        let t1 = new_lin.sensitivity(&next_problem, &family.derivative(next));
                        match path_defect(&sol, &tangent, &new, &t1, dl) {
                            Some(defect) if defect > opts.max_path_defect => {
                                Err(BvpError::PathDefect { defect })
                            }
                            _ => Ok((new, new_lin, t1)),
                        }
                    });
                match corrected {
                    Ok((new, new_lin, t1)) => {
                        let iters = new.newton_iterations;
                        lin = new_lin;
                        sol = new;
                        tangent = t1;
                        lambda = next;
                        if iters <= 3 {
                            step = (step * 2.0).min(opts.max_step);
                        } else if iters >= 7 {
                            step = (step * 0.5).max(opts.min_step);
                        }
                        break;
                    }
                    Err(cause) => {
                        // The first step from below the log floor is shortened by lowering
                        // the floor itself; any other step by shortening it.
                        let give_up = match scale {
                            StepScale::Log { floor } if lambda < floor => {
                                if floor >= 1e-30 {
                                    scale = StepScale::Log {
                                        floor: floor * 1e-2,
                                    };
                                    continue;
                                }
                                true
                            }
                            _ => step <= opts.min_step,
                        };
                        if give_up {
                            return Err(failed(lambda, target, next, step, cause, &sol));
                        }
                        step = (step * 0.25).max(opts.min_step);
                    }
                }
            }
        }
        let problem = family.problem(lambda);
        on_target(idx, lambda, &sol, &problem, &mut lin).map_err(ContinuationError::Callback)?;
    }
    Ok(sol)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(x: Vec<f64>, y: impl Fn(f64) -> f64, p: f64) -> Solution {
        let y = x.iter().map(|&s| y(s)).collect();
        Solution::guess(x, y, vec![p], 1).unwrap()
    }

    fn tangent(x: &[f64], dy: impl Fn(f64) -> f64, dp: f64) -> Sensitivity {
        Sensitivity {
            dy: x.iter().map(|&s| dy(s)).collect(),
            dp: vec![dp],
        }
    }

    #[test]
    fn path_defect_separates_a_smooth_step_from_a_jump() {
        // Z(λ) = λ² (1 + s) along a smooth path: the trapezoid rule on the tangents is exact
        // for a quadratic, on the same mesh and on a refined one.
        let coarse = vec![0.0, 0.5, 1.0];
        let fine = vec![0.0, 0.25, 0.5, 0.75, 1.0];
        let (l0, l1) = (0.3, 0.8);
        let old = state(coarse.clone(), |s| l0 * l0 * (1.0 + s), l0 * l0);
        let t0 = tangent(&coarse, |s| 2.0 * l0 * (1.0 + s), 2.0 * l0);
        for x in [coarse.clone(), fine.clone()] {
            let new = state(x.clone(), |s| l1 * l1 * (1.0 + s), l1 * l1);
            let t1 = tangent(&x, |s| 2.0 * l1 * (1.0 + s), 2.0 * l1);
            let d = path_defect(&old, &t0, &new, &t1, l1 - l0).unwrap();
            assert!(d < 1e-14, "{d}");
        }
        // A jump to a state the tangents do not lead to.
        let new = state(coarse.clone(), |s| -1.0 - s, -1.0);
        let t1 = tangent(&coarse, |s| 2.0 * l1 * (1.0 + s), 2.0 * l1);
        let d = path_defect(&old, &t0, &new, &t1, l1 - l0).unwrap();
        assert!(d > 1.0, "{d}");
        // A mesh without the old nodes cannot be compared.
        let other = vec![0.0, 0.3, 1.0];
        let new = state(other.clone(), |s| s, 0.0);
        assert_eq!(
            path_defect(&old, &t0, &new, &tangent(&other, |_| 0.0, 0.0), 0.5),
            None
        );
        // Changes below the floor are not judged.
        let new = state(coarse.clone(), |s| l0 * l0 * (1.0 + s) + 1e-6, l0 * l0);
        let t1 = tangent(&coarse, |_| 0.0, 0.0);
        let d = path_defect(&old, &t0, &new, &t1, 0.0).unwrap();
        assert!(d <= 1e-6 / PATH_DEFECT_FLOOR * 1.01, "{d}");
    }

    #[test]
    fn log_steps_land_on_targets() {
        let s = StepScale::Log { floor: 1e-6 };
        assert_eq!(next_lambda(s, 0.0, 1.0, 0.5), 1e-6);
        assert_eq!(next_lambda(s, 0.0, 1e-9, 0.5), 1e-9);
        let v = next_lambda(s, 1e-3, 1.0, 0.5);
        assert!((v - 1e-3 * 0.5f64.exp()).abs() < 1e-15);
        assert_eq!(next_lambda(s, 0.9, 1.0, 0.5), 1.0);
        assert_eq!(next_lambda(StepScale::Linear, 0.0, -1.0, 0.3), -0.3);
        assert_eq!(next_lambda(StepScale::Linear, -0.9, -1.0, 0.3), -1.0);
    }
}
