//! Following a chain's equilibria through folds in its end couple ([`trace_couple`]): the
//! chain's counterpart of [`crate::folds::trace`] (docs/model.md §9), at fixed pressures (and
//! any fixed end force and gravity).
//!
//! The numerical method is [`turgor_bvp::multiseg_arc`]: the couple `M` becomes one more
//! global unknown of the chain's multi-segment problem, the branch is parametrized by its
//! pseudo-arclength (the inner product: the sum over the `2N` surface walls of each wall's
//! mean, plus the lateral walls' unknowns and the couple), and folds are located by the sign
//! change of `dM/dσ`.
//!
//! **Outputs and their error.** Each point is reported from the same point of the branch on
//! the bisected meshes ([`turgor_bvp::multiseg_arc::multi_resolve_on_mesh`]: the
//! augmented problem about the point, well posed at a fold, where a re-solve at the point's
//! fixed couple may have no solution), at that solution's own couple; at a located fold, the
//! bisected meshes' fold is located. The error estimate is the distance of the outputs
//! between the two meshes ([`ChainEquilibrium::error_estimate`]'s measure) and the couple's
//! change, over 5 (4th order: Richardson's `|Δ|/15`, × 3). Unlike [`super::solve_chain`],
//! the meshes are bisected once (not until `error_tol` is met).
//!
//! **Stability.** Under load control the chain is a gradient system,
//! `Π = U − Σ_j p_j A_j − M β` with `β = φ₀ − φ_N` the chain's rotation conjugate to the
//! couple (the chain's reciprocity `∂A/∂M = ∂β/∂p`). The number of unstable directions
//! starts at 0 (the start is reached from the stress-free flaccid chain by natural-parameter
//! continuation, which never passes a fold) and changes by one at each simple fold
//! ([`turgor_bvp::arclength::unstable_directions`]); branch points (symmetry-breaking
//! bifurcations) are not detected: the count assumes there are none on the path. Past the
//! first fold of a chain of more than one cell the count is not given (several directions
//! can go unstable together there: `N` for a uniform chain, whose cells are copies).

use std::ops::ControlFlow;

use super::outputs::{lobatto_data, measures};
use super::solve::{admissible, loaded_chain, solver_options, ChainStart, CoupleFamily};
use super::{Chain, ChainEquilibrium, ChainLoad};
use crate::error::{ConvergenceError, Error, InputError};
use crate::folds::{
    branch_point_note, trace_arclength_options, trace_outcome, FoldKind, TraceOptions, Vary,
};
use turgor_bvp::arclength::{first_branch_point, unstable_directions};
use turgor_bvp::multiseg::{MultiFamily, MultiLinearization};
use turgor_bvp::multiseg_arc::{
    multi_arclength, multi_resolve_on_mesh, multi_stages, MultiBranch, MultiBranchPoint,
};
use turgor_bvp::solver::Lobatto4;
use turgor_bvp::{BvpError, SolverOptions};

/// The name of the traced load in messages.
pub(super) const COUPLE: &str = "end couple μ̂ = M/(Ȳ L_L)";

/// One state of a chain's traced branch.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainTracePoint {
    /// The end couple `μ̂ = M/(Ȳ L_L)` (that of [`Self::equilibrium`], the state on the
    /// bisected meshes: within the error estimate of the trace's own value).
    pub couple_hat: f64,
    /// Pseudo-arclength from the start (module documentation).
    pub arclength: f64,
    /// `Some` at a located fold (a maximum or a minimum of the couple along the branch).
    pub fold: Option<FoldKind>,
    /// The number of unstable directions under load control; `None` when the count could not
    /// be followed ([`ChainTrace::stability_note`]).
    pub unstable_directions: Option<usize>,
    /// The state's outputs, with their error estimate.
    pub equilibrium: ChainEquilibrium,
}

/// A located fold of a chain's trace.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainFold {
    /// The couple `μ̂` at the fold.
    pub couple_hat: f64,
    /// Its index in [`ChainTrace::points`].
    pub point: usize,
    /// A maximum or a minimum of the couple along the branch.
    pub kind: FoldKind,
    /// The validity warnings of the fold's state.
    pub warnings: Vec<String>,
}

/// A chain's traced branch.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainTrace {
    /// The states in order of arclength, folds included.
    pub points: Vec<ChainTracePoint>,
    /// The located folds.
    pub folds: Vec<ChainFold>,
    /// Why the trace ended.
    pub stop: String,
    /// Whether the trace ended as asked (a bound, the point or fold budget) rather than where
    /// the branch could not be followed.
    pub complete: bool,
    /// Why the stability column is empty, if it is.
    pub stability_note: Option<String>,
}

/// Follow the equilibrium branch of `chain` from its state under `load` (reached as
/// [`super::solve_chain`] does) in the end couple, through folds, at the load's pressures,
/// end force and gravity, until the couple `μ̂ = M/(Ȳ L_L)` leaves `opts.range` or a budget
/// is reached. `opts.vary` must be [`Vary::Moment`]. `on_point(count, couple_hat)` is called
/// for each point found and may stop the trace by returning an error (Ctrl-C).
///
/// When the branch cannot be followed further, the points found are returned with
/// [`ChainTrace::complete`] false and [`ChainTrace::stop`] saying where and why.
pub fn trace_couple(
    chain: &Chain,
    load: &ChainLoad,
    opts: &TraceOptions,
    mut on_point: impl FnMut(usize, f64) -> Result<(), Error>,
) -> Result<ChainTrace, Error> {
    opts.validate()?;
    if opts.vary != Vary::Moment {
        return Err(InputError::Config(
            "a chain's trace varies its end couple (vary = moment); tracing its pressure is \
             not supported"
                .into(),
        )
        .into());
    }
    // From the flaccid chain, also for a uniform one: the count of unstable directions
    // starts at 0 because the start is reached by continuation, which passes no fold (a
    // uniform chain's start from its periodic cell is the same state wherever it has been
    // compared, but is not reached along a path).
    let (model, start, _, start_warnings) =
        loaded_chain(chain, load, &opts.solve, ChainStart::Flaccid, false)?;
    // λ is the model's M/(Ȳ L̄) = 𝒜 μ̂.
    let scale = chain.lateral_length() / chain.mean_length();
    let family = CoupleFamily { base: model };
    let lambda0 = family.base.loads.couple;
    let (lo, hi) = opts.range;
    let sopts = solver_options(&opts.solve, chain.len());
    let aopts = trace_arclength_options(
        (lo * scale, hi * scale),
        (opts.max_points, opts.max_folds),
        sopts,
    );
    let mut count = 0;
    let mut stopped = None;
    let traced =
        multi_arclength(
            &family,
            start,
            lambda0,
            opts.direction,
            &aopts,
            |pt| match on_point(count, pt.lambda / scale) {
                Ok(()) => {
                    count += 1;
                    ControlFlow::Continue(())
                }
                Err(e) => {
                    stopped = Some(e);
                    ControlFlow::Break(())
                }
            },
        );
    let (branch, stop, complete) = trace_outcome(
        traced,
        stopped,
        COUPLE,
        scale,
        lambda0,
        "a cell of the chain turns inside out there or its lateral walls reach a right angle \
         (the model's admissible set ends), else try a tighter --tol",
    )?;
    let assembly = Assembly {
        chain,
        family: &family,
        scale,
        fold_tol: aopts.fold_tol,
        lambda_weight: aopts.lambda_weight,
        solver: sopts,
        start_warnings,
    };
    assembly.run(&branch, stop, complete)
}

/// What the outputs of a traced branch are made with.
struct Assembly<'a> {
    chain: &'a Chain,
    family: &'a CoupleFamily,
    scale: f64,
    fold_tol: f64,
    lambda_weight: f64,
    solver: SolverOptions,
    /// The start's warnings: its end loads' continuation passed a singular point if any.
    start_warnings: Vec<String>,
}

impl Assembly<'_> {
    /// The outputs of one branch point with their error estimate (module documentation).
    fn equilibrium(&self, pt: &MultiBranchPoint) -> Result<ChainEquilibrium, Error> {
        let fail = |cause: BvpError| {
            Error::Convergence(ConvergenceError {
                what: COUPLE,
                reached: pt.lambda / self.scale,
                target: pt.lambda / self.scale,
                attempted: pt.lambda / self.scale,
                step: 0.0,
                residual: f64::NAN,
                cause: cause.to_string(),
                suggestion: "the re-solve on the bisected meshes for the error estimate \
                             failed: tighten --tol"
                    .into(),
                fold: None,
            })
        };
        let model = self.family.problem(pt.lambda);
        let coarse = measures(
            &model,
            &pt.solution,
            &lobatto_data(multi_stages(&model, &pt.solution)),
        );
        let meshes = (pt.solution.segments.iter())
            .map(|s| s.bisected_mesh())
            .collect();
        let (lambda, fine_sol, stages) = multi_resolve_on_mesh(
            self.family,
            pt,
            self.lambda_weight,
            meshes,
            pt.is_fold.then_some(self.fold_tol),
            &self.solver,
        )
        .map_err(fail)?;
        let fine_model = self.family.problem(lambda);
        let fine = measures(&fine_model, &fine_sol, &lobatto_data(stages));
        let all_finite = (fine.cells.iter().chain(&fine.walls).flatten())
            .chain(&fine.reaction)
            .all(|v| v.is_finite());
        if !all_finite || !admissible(&fine_model, &fine_sol) {
            return Err(fail(BvpError::NonFinite));
        }
        // 4th order: |Δ|/15 is Richardson's estimate of the bisected meshes' error; × 3.
        let change = (lambda - pt.lambda).abs() / self.scale;
        let estimate = coarse.distance(&fine).max(change) / 5.0;
        Ok(ChainEquilibrium::new(
            &fine,
            self.chain.mean_length(),
            self.chain.lateral_length(),
            estimate,
            fine_model,
            fine_sol,
        ))
    }

    /// The first branch point among the first `evaluated` points of `branch`
    /// ([`first_branch_point`], from [`det_sign`]; the sign is the same on the bisected
    /// meshes of every point compared, the unit test below).
    fn branch_point(&self, branch: &MultiBranch, evaluated: usize) -> Option<(usize, usize)> {
        first_branch_point(branch, evaluated, |pt| {
            det_sign(&self.family.problem(pt.lambda), &pt.solution)
        })
    }

    /// The outputs, folds and stability counts of a traced `branch`.
    fn run(&self, branch: &MultiBranch, stop: String, complete: bool) -> Result<ChainTrace, Error> {
        let (mut stop, mut complete) = (stop, complete);
        let mut points = Vec::with_capacity(branch.points.len());
        for pt in &branch.points {
            let equilibrium = match self.equilibrium(pt) {
                Ok(eq) => eq,
                // The first state without outputs ends the trace.
                Err(e) if !points.is_empty() => {
                    stop = format!(
                        "the state at {COUPLE} = {:.6e} has no reliable outputs ({e})",
                        pt.lambda / self.scale
                    );
                    complete = false;
                    break;
                }
                Err(e) => return Err(e),
            };
            points.push(ChainTracePoint {
                couple_hat: equilibrium.model.loads.couple / self.scale,
                arclength: pt.arclength,
                fold: None,
                unstable_directions: None,
                equilibrium,
            });
        }
        let mut folds = Vec::with_capacity(branch.folds.len());
        let evaluated = points.len();
        for f in branch.folds.iter().filter(|f| f.point_index < evaluated) {
            let p = &mut points[f.point_index];
            p.fold = Some(f.kind);
            folds.push(ChainFold {
                couple_hat: p.couple_hat,
                point: f.point_index,
                kind: f.kind,
                warnings: p.equilibrium.warnings.clone(),
            });
        }
        // The conjugate of the couple: β = φ₀ − φ_N = −φ_N (wall 0 clamped level), of the
        // branch's own points.
        let n = self.chain.len();
        let beta = |p: &MultiBranchPoint| -p.solution.globals[4 * n + 2];
        // Up to the first fold the count is 0; past it, only for a single cell: the cells of a
        // chain are nearly independent under a couple (exact copies of the periodic cell with
        // double shared walls), so at its fold several eigenvalues vanish nearly together (N
        // for a uniform chain) and the exchange of stability at a simple fold (one direction)
        // would undercount.
        let first_fold = branch.folds.first().map(|f| f.point_index);
        // A branch point past which counts would be given (for N > 1 only up to the first
        // fold, so only those points are looked at; none without a count from the start)
        // ends them.
        let looked_at = match first_fold {
            Some(f) if n > 1 => points.len().min(f + 1),
            _ => points.len(),
        };
        let branch_point = if self.start_warnings.is_empty() {
            self.branch_point(branch, looked_at)
        } else {
            None
        };
        let known = |j: usize| {
            (n == 1 || first_fold.is_none_or(|f| j <= f))
                && branch_point.is_none_or(|(_, after)| j < after)
        };
        let stability_note = match unstable_directions(branch, beta, 0) {
            // The count starts at 0 only for a start reached along a regular path.
            _ if !self.start_warnings.is_empty() => Some(format!(
                "the stability count is not given: {}",
                self.start_warnings.join("; ")
            )),
            Ok(counts) => {
                for (j, (p, c)) in points.iter_mut().zip(counts).enumerate() {
                    if known(j) {
                        p.unstable_directions = Some(c);
                    }
                }
                match branch_point {
                    Some((before, after)) => Some(branch_point_note(
                        COUPLE,
                        points[before].couple_hat,
                        points[after].couple_hat,
                    )),
                    None => (n > 1 && first_fold.is_some()).then(|| {
                        "past the first fold of a chain of N > 1 cells the count is not given: \
                         several directions (N for a uniform chain) may become unstable \
                         together there"
                            .to_string()
                    }),
                }
            }
            Err(e) => Some(format!("the stability count could not be followed: {e}")),
        };
        Ok(ChainTrace {
            points,
            folds,
            stop,
            complete,
            stability_note,
        })
    }
}

/// The sign of the determinant of `model`'s (4th-order) Newton matrix at `sol`
/// ([`MultiLinearization::det_sign`]; `None` if it is singular).
pub(super) fn det_sign(
    model: &super::model::ChainModel,
    sol: &turgor_bvp::multiseg::MultiSolution,
) -> Option<f64> {
    MultiLinearization::<Lobatto4>::new(model, sol)
        .and_then(|mut lin| lin.det_sign(model))
        .ok()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::chain::SharedWalls;
    use crate::{Cell, Natural, SolveOptions, Variant};

    /// The sign of the determinant of the Newton matrix at an equilibrium's state.
    fn sign_at(eq: &ChainEquilibrium) -> f64 {
        det_sign(&eq.model, &eq.solution).unwrap()
    }

    #[test]
    fn a_branch_point_ends_the_count_of_unstable_directions() {
        // One cell's trace through its fold of the couple (𝒜 = ½, ℬ = 1e-4, Θ = π/2,
        // 𝒫 = 1e-6, where a surface wall buckles under the couple): the count goes 0 → 1 at
        // the fold (μ̂ = 3.6129e-3), and the determinant's sign with its parity, on every
        // point's meshes (82 to 806 nodes) and on their bisections alike. Then the sign
        // changes again near μ̂ = 2.70e-3 without a fold: a branch point, past which the
        // count is not given, and the note says where.
        let cell = Cell::symmetric(0.5, 1e-4, std::f64::consts::FRAC_PI_2).unwrap();
        let chain = Chain::uniform(&cell, 1, SharedWalls::Double, Natural::Flaccid).unwrap();
        let load = ChainLoad::uniform(1, cell.pressure_from_hat(1e-6));
        let solve = SolveOptions {
            tol: 1e-6,
            variant: Variant::consistent(Natural::Flaccid),
            ..SolveOptions::default()
        };
        let opts = TraceOptions {
            vary: Vary::Moment,
            direction: 1.0,
            range: (-1.0, 1.0),
            max_points: 400,
            max_folds: Some(3),
            solve,
        };
        let tr = trace_couple(&chain, &load, &opts, |_, _| Ok(())).unwrap();
        assert_eq!(tr.folds.len(), 1);
        let fine = |eq: &ChainEquilibrium| {
            let sopts = solver_options(&solve, 1);
            let (_, mut lin) = turgor_bvp::multiseg::solve_multi_fixed_mesh::<Lobatto4, _>(
                &eq.model,
                eq.solution.bisected(),
                &sopts,
            )
            .unwrap();
            lin.det_sign(&eq.model).unwrap()
        };
        let start = sign_at(&tr.points[0].equilibrium);
        let given: Vec<_> = (tr.points.iter().enumerate())
            .filter_map(|(i, p)| Some((i, p.unstable_directions?)))
            .collect();
        let last = given.last().unwrap().0;
        assert!(given.iter().any(|&(_, c)| c == 1), "a count past the fold");
        for &(i, count) in &given {
            let p = &tr.points[i];
            if p.fold.is_some() {
                continue;
            }
            let parity = if count % 2 == 0 { 1.0 } else { -1.0 };
            assert_eq!(
                sign_at(&p.equilibrium) * start,
                parity,
                "point {i}, count {count}"
            );
        }
        // The first point without a count is past the branch point: the sign there has
        // turned without a fold, on both meshes.
        let next = &tr.points[last + 1];
        assert!(next.unstable_directions.is_none() && next.fold.is_none());
        let before = &tr.points[last].equilibrium;
        assert_eq!(sign_at(&next.equilibrium), -sign_at(before));
        assert_eq!(fine(&next.equilibrium), -fine(before));
        assert!(tr.points[last + 1..]
            .iter()
            .all(|p| p.unstable_directions.is_none()));
        let mu = next.couple_hat;
        assert!(mu > 2.6e-3 && mu < 2.75e-3, "{mu}");
        let note = tr.stability_note.as_deref().unwrap();
        assert!(note.contains("branch point"), "{note}");
        // The paper's periodic cell is left–right symmetric by construction: its own trace
        // (the same branch, the same fold) sees no branch point, so the mode that crosses
        // zero in the chain of one cell breaks that symmetry, and the cell's count stays 1.
        let load = crate::Load {
            pressure: cell.pressure_from_hat(1e-6),
            moment: 0.0,
        };
        let own = crate::folds::trace(&cell, &load, &opts, |_, _| Ok(())).unwrap();
        assert!(own.stability_note.is_none(), "{:?}", own.stability_note);
        assert!((own.folds[0].load_hat - tr.folds[0].couple_hat).abs() < 1e-8);
        let counts = |t: &[Option<usize>]| t.iter().filter(|c| **c == Some(1)).count();
        let own_counts: Vec<_> = own.points.iter().map(|p| p.unstable_directions).collect();
        assert!(counts(&own_counts) > last, "{own_counts:?}");
    }
}
