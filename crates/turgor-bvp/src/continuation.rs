//! Natural-parameter continuation with a tangent predictor and adaptive steps.
//!
//! A [`Family`] is a BVP depending on one datum `λ` (a pressure, a moment…). Starting from a
//! converged solution at `λ₀`, [`continuation`] walks to each target in turn: it predicts with
//! the exact tangent `dZ/dλ` (one solve with the factored Newton matrix), corrects with
//! [`solve`] (Newton plus mesh refinement), and adapts the step to the Newton effort. Steps are
//! taken in `λ` or in `ln λ` ([`StepScale`]). A corrector that converges outside the family's
//! admissible set ([`Family::admissible`]: typically a state on another solution branch,
//! reached by a step too long for the predictor) is rejected like a failed one: the step is
//! retried shorter.

use crate::error::BvpError;
use crate::problem::{BvpProblem, DataDerivative};
use crate::solver::{solve_linearized, Linearization, Solution, SolverOptions};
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
    for (idx, &target) in targets.iter().enumerate() {
        while lambda != target {
            let problem = family.problem(lambda);
            let tangent = lin.sensitivity(&problem, &family.derivative(lambda));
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
                    .and_then(|(new, new_lin)| {
                        if family.admissible(next, &new) {
                            Ok((new, new_lin))
                        } else {
                            Err(BvpError::Inadmissible)
                        }
                    });
                match corrected {
                    Ok((new, new_lin)) => {
                        let iters = new.newton_iterations;
                        lin = new_lin;
                        sol = new;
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
