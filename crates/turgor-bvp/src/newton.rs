//! Damped Newton's method, written once for every discrete system the crate solves: one
//! two-point problem under either scheme ([`crate::solver`], [`crate::mirk6`]) and
//! multi-segment problems ([`crate::multiseg`]).
//!
//! The iteration: factor the Newton matrix, take the Newton correction `δ`, and damp it with
//! Deuflhard's natural monotonicity test — a step `λδ` is accepted when the simplified Newton
//! correction at the trial point (same factorization) is at most `(1 − λ/4)‖δ‖`. Converged
//! when a correction is below `newton_tol` in the weighted max-norm; the free simplified
//! correction is then applied too (unless it is at round-off level). When a full step's
//! simplified correction is 10× smaller than the step, the iteration continues with chord
//! steps on the same factorization while they contract that fast ([`chord`]); a caller may
//! offer the factorization of a nearby problem (the previous continuation step's) to try
//! chord steps on first.

use crate::error::BvpError;
use crate::solver::SolverOptions;

/// A discrete system at its current iterate, as Newton sees it. Steps are flat vectors in the
/// system's own unknown ordering.
pub(crate) trait NewtonSystem {
    /// A factored Newton matrix.
    type Factor;
    /// Evaluate (and keep) the residual at the current iterate; `false` if it is not finite.
    fn residual(&mut self) -> bool;
    /// Factor the Newton matrix at the current iterate (where the residual was evaluated).
    fn factor(&mut self) -> Result<Self::Factor, BvpError>;
    /// `out = −J⁻¹ F` for the last residual `F`, with the factorization `f`.
    fn correction(&mut self, f: &Self::Factor, out: &mut Vec<f64>);
    /// The weighted max-norm of a step (NaN if any entry is NaN).
    fn norm(&self, step: &[f64]) -> f64;
    /// Follow the iterate's magnitude in the norm's weights ([`rescale_weights`]).
    fn rescale(&mut self);
    /// `iterate += scale · step`.
    fn apply(&mut self, step: &[f64], scale: f64);
    /// Remember the current iterate in backup `slot` (0 or 1).
    fn save(&mut self, slot: usize);
    /// Return to the iterate saved in `slot`.
    fn restore(&mut self, slot: usize);
}

/// A final Newton correction below this fraction of the Newton tolerance (≈ 1e-14 in the
/// weighted norm by default) is not applied: it would not change the solution beyond
/// round-off, and applying it costs a residual evaluation.
const ROUND_OFF: f64 = 1e-4;

/// Chord steps are continued while each simplified-Newton correction is at most this fraction
/// of the previous one (the Jacobian of the factorization is then close enough to the current
/// one that re-factoring would not pay).
const CHORD_CONTRACTION: f64 = 0.1;

/// A Newton correction that a full step does not shrink is taken for round-off noise (and
/// the iterate for converged) if both it and the simplified correction after the step are
/// below this multiple of the Newton tolerance; above it Newton damps and fails as usual. The
/// noise is the Newton matrix's condition times the rounding error: ~1e-10 in the weighted
/// norm on the coarse meshes of the singularly perturbed problems of the Cash test set
/// (`crates/bvp-testset`).
const NOISE_CEILING: f64 = 1e3;

/// The weights of a Newton norm, `1/(1 + scale)` per component, recomputed from the current
/// `scales` when one of them has changed more than twofold (from a guess far from the
/// solution, e.g. zero for a solution of size 1e4, a fixed tolerance in the guess's scale
/// would ask for more digits than the linear solve has).
pub(crate) fn rescale_weights(w: &mut [f64], new: &[f64]) {
    if new
        .iter()
        .zip(w.iter())
        .any(|(a, b)| *a < 0.5 * b || *a > 2.0 * b)
    {
        w.copy_from_slice(new);
    }
}

/// How far [`damped_newton`] persists from a poor starting point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Persistence {
    /// Up to the iteration budget (`max_newton_iterations`).
    Budget,
    /// A continuation corrector from a predicted guess: give up as soon as, after two
    /// damped iterations, the Newton correction is no smaller than the first one. The guess
    /// is then outside the region where Newton converges (the corrections of the failing
    /// corrector steps of a 4- or 6-cell chain grow steadily, from 0.2 to 3–10 in twelve
    /// iterations), and the continuation's shorter retry costs less than iterating to the
    /// budget; a corrector that does converge from a rough guess has its corrections shrink
    /// by then (0.195, 0.206, 0.094, … on the 6-cell device).
    Corrector,
}

/// Damped Newton from the system's current iterate (module documentation), first trying
/// chord steps on `reuse` (a factorization of a nearby problem in the same unknowns). On
/// success the iterate is the converged one, its residual evaluated; returns the iterations,
/// the noise level where the iteration stopped at its noise floor above the tolerance (the
/// corrections' weighted max-norm there: the uncertainty of the iterate; 0 when it converged
/// below the tolerance) and the last factorization made (at the iterate before the last
/// correction; `None` if the chord steps on `reuse` converged).
pub(crate) fn damped_newton<S: NewtonSystem>(
    sys: &mut S,
    opts: &SolverOptions,
    reuse: Option<&S::Factor>,
    persistence: Persistence,
) -> Result<(usize, f64, Option<S::Factor>), BvpError> {
    if !sys.residual() {
        return Err(BvpError::NonFinite);
    }
    let tol = opts.newton_tol;
    if let Some(f) = reuse {
        let mut step = Vec::new();
        sys.correction(f, &mut step);
        let norm = sys.norm(&step);
        if norm.is_finite() {
            if let Some(last) = chord(sys, f, step, norm, tol, false)? {
                return Ok((1, last, None));
            }
        }
    }
    let mut last = f64::INFINITY;
    let mut first = f64::INFINITY;
    let (mut delta, mut simp) = (Vec::new(), Vec::new());
    for it in 0..opts.max_newton_iterations {
        if it > 0 {
            sys.rescale();
        }
        let f = sys.factor()?;
        sys.correction(&f, &mut delta);
        let nrm = sys.norm(&delta);
        if !nrm.is_finite() {
            return Err(BvpError::NonFinite);
        }
        last = nrm;
        if it == 0 {
            first = nrm;
        } else if it >= 2 && persistence == Persistence::Corrector && nrm >= first {
            return Err(BvpError::NewtonFailed {
                iterations: it + 1,
                step_norm: nrm,
            });
        }
        if nrm < tol {
            sys.apply(&delta, 1.0);
            if !sys.residual() {
                return Err(BvpError::NonFinite);
            }
            return Ok((it + 1, 0.0, Some(f)));
        }
        // Damped step with the natural monotonicity test (Deuflhard): accept λ when the
        // simplified Newton correction at the trial point shrinks enough.
        let mut lambda = 1.0;
        let mut noise = false;
        sys.save(0);
        loop {
            sys.restore(0);
            sys.apply(&delta, lambda);
            if sys.residual() {
                sys.correction(&f, &mut simp);
                let ns = sys.norm(&simp);
                if ns.is_finite() && ns <= (1.0 - 0.25 * lambda) * nrm {
                    if lambda == 1.0 && ns < tol {
                        // Converged: take the free simplified-Newton correction too, unless it
                        // is at round-off level (then the residual at hand is the final one).
                        if ns > ROUND_OFF * tol {
                            sys.apply(&simp, 1.0);
                            if !sys.residual() {
                                return Err(BvpError::NonFinite);
                            }
                        }
                        return Ok((it + 1, 0.0, Some(f)));
                    }
                    if lambda == 1.0 && ns <= CHORD_CONTRACTION * nrm {
                        // Fast contraction: continue with simplified-Newton (chord) steps on
                        // this factorization while they keep contracting that fast; a chord
                        // step costs a residual and a solve instead of a new Jacobian and LU.
                        let step = std::mem::take(&mut simp);
                        if let Some(last) = chord(sys, &f, step, ns, tol, true)? {
                            return Ok((it + 1, last, Some(f)));
                        }
                    } else if lambda == 1.0 && nrm <= NOISE_CEILING * tol {
                        // A full step with the Newton matrix of this very iterate contracts
                        // quadratically unless round-off dominates: a correction this small
                        // that shrinks less than tenfold is the linear solve's noise (e.g.
                        // 1e-9 in the weighted norm for a chain of a hundred cells, whose
                        // positions accumulate along it). The iterate after it is as accurate
                        // as this Newton matrix can make it.
                        return Ok((it + 1, nrm.max(ns), Some(f)));
                    }
                    break;
                }
                if lambda == 1.0 && nrm.max(ns) <= NOISE_CEILING * tol {
                    // A correction this small that a full step does not shrink is the noise
                    // of the linear solve (condition × round-off) above the tolerance: the
                    // iterate is as accurate as this Newton matrix can make it.
                    noise = true;
                }
            }
            if noise {
                sys.restore(0);
                if !sys.residual() {
                    return Err(BvpError::NonFinite);
                }
                return Ok((it + 1, nrm, Some(f)));
            }
            lambda *= 0.5;
            if lambda < 1.0 / 256.0 {
                sys.restore(0);
                return Err(BvpError::NewtonFailed {
                    iterations: it + 1,
                    step_norm: nrm,
                });
            }
        }
    }
    Err(BvpError::NewtonFailed {
        iterations: opts.max_newton_iterations,
        step_norm: last,
    })
}

/// Simplified-Newton steps with the factorization `f`, starting by applying `step` (of norm
/// `norm`) to the iterate, whose residual is evaluated. `fresh`: `f` was made at the iterate
/// before `step` (a full Newton step). Returns `Ok(Some(noise))` when converged (the iterate
/// and its residual at the converged point; `noise` as [`damped_newton`]'s), `Ok(None)` when
/// the contraction slowed down (the iterate the last one whose correction contracted, its
/// residual evaluated).
fn chord<S: NewtonSystem>(
    sys: &mut S,
    f: &S::Factor,
    mut step: Vec<f64>,
    mut norm: f64,
    tol: f64,
    fresh: bool,
) -> Result<Option<f64>, BvpError> {
    let mut next = Vec::with_capacity(step.len());
    loop {
        sys.save(1);
        sys.apply(&step, 1.0);
        let ns = if sys.residual() {
            sys.correction(f, &mut next);
            sys.norm(&next)
        } else {
            f64::INFINITY
        };

        // Converged when the correction is below the Newton tolerance and the error it
        // leaves (≈ the contraction rate times the correction) is 100× below that: chord
        // steps then end as accurate as Newton's quadratically converged ones.
        if ns.is_finite() && ns < tol && ns * (ns / norm) < 1e-2 * tol {
            if ns > ROUND_OFF * tol {
                sys.apply(&next, 1.0);
                if !sys.residual() {
                    return Err(BvpError::NonFinite);
                }
            }
            return Ok(Some(0.0));
        }
        if !(ns.is_finite() && ns <= CHORD_CONTRACTION * norm) {
            let small = norm <= NOISE_CEILING * tol && ns <= NOISE_CEILING * tol;
            if ns.is_finite() && small && ns < norm {
                // Stalled at the noise floor (see [`damped_newton`]): converged as far as the
                // linear solve allows.
                return Ok(Some(norm));
            }
            if ns.is_finite() && small && fresh {
                // With a Newton matrix made a few fast-contracting steps back (a full step from
                // its iterate contracted tenfold), a correction this small that grows is noise
                // too (a quadratically converging one would be far below the tolerance):
                // the corrections there are random, and the point kept is the one with the
                // smaller (a 1000-cell chain's stall at its noise of ~1e-9 cost a
                // factorization per solve). With an older matrix (a continuation's previous
                // step's) the iteration may merely contract slowly, and Newton takes over.
                sys.restore(1);
                if !sys.residual() {
                    return Err(BvpError::NonFinite);
                }
                return Ok(Some(ns.max(norm)));
            }
            if !(ns.is_finite() && ns < norm) {
                // Not even monotone: back to the last point, and its residual.
                sys.restore(1);
                if !sys.residual() {
                    return Err(BvpError::NonFinite);
                }
            }
            return Ok(None);
        }
        std::mem::swap(&mut step, &mut next);
        norm = ns;
    }
}
