//! Solving a chain: continuation from the flaccid chain in pressure, then in the end loads and
//! gravity together (a homotopy `τ ∈ [0, 1]`), with the bisected-mesh error estimate, and
//! exact derivatives of the outputs with respect to the loads.

use super::model::{
    wall_centres, ChainDatum, ChainDerivative, ChainLoads, ChainModel, WallGeometry,
};
use super::outputs::{
    cell_areas, lobatto_data, measures, solution_data, ChainEquilibrium, Measures,
};
use super::start::{chain_model, flaccid_chain, periodic_chain, tiled_chain};
use super::trace::{det_sign, COUPLE};
use super::{Chain, ChainLoad};
use crate::closure::Natural;
use crate::error::{ConvergenceError, Error, InputError};
use crate::folds::trace_arclength_options;
use crate::solve::{inflation_suggestion, Order, SolveOptions, INFLATED_WIDTH, MIN_TOL};
use std::ops::ControlFlow;
use turgor_bvp::arclength::{first_branch_point, ArclengthError, StopReason};
use turgor_bvp::continuation::{ContinuationFailure, MAX_PATH_DEFECT};
use turgor_bvp::multiseg::{
    multi_continuation, solve_multi_fixed_mesh, solve_multi_linearized, MultiFamily,
    MultiLinearization, MultiSolution,
};
use turgor_bvp::multiseg_arc::{multi_arclength, MultiBranchPoint};
use turgor_bvp::solver::{Lobatto4, Mirk6, Scheme};
use turgor_bvp::{
    BvpError, ContinuationError, ContinuationOptions, SolverOptions, Stages, StepScale,
};

/// Continuation of the pressures `λ · profile` (other loads zero).
struct PressureFamily {
    base: ChainModel,
    profile: Vec<f64>,
}

fn with(
    base: &ChainModel,
    pressures: Vec<f64>,
    [couple, fx, fz, gravity, weights]: [f64; 5],
) -> ChainModel {
    base.with_loads(ChainLoads {
        pressures,
        couple,
        force: [fx, fz],
        gravity,
        weights,
    })
}

impl MultiFamily for PressureFamily {
    type Problem = ChainModel;
    type Derivative = ChainDerivative;
    fn problem(&self, lambda: f64) -> ChainModel {
        with(
            &self.base,
            self.profile.iter().map(|p| lambda * p).collect(),
            [0.0; 5],
        )
    }
    fn derivative(&self, lambda: f64) -> ChainDerivative {
        ChainDerivative {
            model: self.problem(lambda),
            datum: ChainDatum::Pressure,
            direction: self.profile.clone(),
        }
    }
    fn admissible(&self, _lambda: f64, sol: &MultiSolution) -> bool {
        admissible(&self.base, sol)
    }
}

/// Continuation of the end loads and gravity `τ · (M, F, 𝒢, weights)` at fixed pressures.
struct LoadFamily {
    base: ChainModel,
    target: [f64; 5],
}

impl MultiFamily for LoadFamily {
    type Problem = ChainModel;
    type Derivative = ChainDerivative;
    fn problem(&self, tau: f64) -> ChainModel {
        with(
            &self.base,
            self.base.loads.pressures.clone(),
            self.target.map(|v| tau * v),
        )
    }
    fn derivative(&self, tau: f64) -> ChainDerivative {
        ChainDerivative {
            model: self.problem(tau),
            datum: ChainDatum::Loads,
            direction: self.target.to_vec(),
        }
    }
    fn admissible(&self, _tau: f64, sol: &MultiSolution) -> bool {
        admissible(&self.base, sol)
    }
}

/// A chain that is not turned inside out: positive lateral-wall lengths, and every cell of
/// positive width along its own axis with its walls less than a right angle apart.
pub(super) fn admissible(model: &ChainModel, sol: &MultiSolution) -> bool {
    let g = &sol.globals;
    let w = |i: usize| WallGeometry::of(i, &g[4 * i..4 * i + 4]);
    (0..=model.cells()).all(|i| w(i).t > 0.0)
        && (1..=model.cells()).all(|j| {
            let (a, b) = (w(j - 1), w(j));
            let rho = 0.5 * (a.phi + b.phi);
            let forward = b.dc[0] * rho.cos() + b.dc[1] * rho.sin();
            forward > 0.0 && (a.phi - b.phi).abs() < std::f64::consts::PI
        })
}

/// The solver's options for a chain of `cells` cells: the node budget `max_nodes` is per cell
/// (the single cell's budget for each of them).
pub(super) fn solver_options(opts: &SolveOptions, cells: usize) -> SolverOptions {
    SolverOptions {
        tol: opts.tol,
        max_nodes: opts.max_nodes.saturating_mul(cells),
        ..SolverOptions::default()
    }
}

/// The residual tolerance of the continuation paths is `max(tol, PATH_TOL)`: their states
/// are the predictors of the next step, and only the state reported from must meet `tol`
/// (a final solve, [`finish`], refines its meshes to it). The §V device's 4-cell chain at
/// `tol` 1e-4: the path's meshes have 88–229 nodes instead of 328–520, 35 % less time.
const PATH_TOL: f64 = 1e-3;

/// The solver's options on a continuation path (tolerance `max(tol, PATH_TOL)`).
fn path_solver(opts: &SolveOptions, cells: usize) -> SolverOptions {
    let s = solver_options(opts, cells);
    SolverOptions {
        tol: s.tol.max(PATH_TOL),
        ..s
    }
}

/// The state `sol` of a continuation path at `model` (its linearization `lin`) solved to
/// the tolerance `opts.tol` (its meshes refined; nothing to do if the path's tolerance is
/// `tol`).
fn finish(
    model: &ChainModel,
    sol: MultiSolution,
    lin: MultiLinearization,
    opts: &SolveOptions,
    cells: usize,
) -> Result<(MultiSolution, MultiLinearization), Error> {
    if opts.tol >= PATH_TOL {
        return Ok((sol, lin));
    }
    to_tol(model, sol, &lin, opts, cells)
}

/// Where the final solve of [`to_tol`] fails with Newton not converging on one of the
/// meshes it refines, it is tried again this many times, each on meshes refined to a tenth of
/// the previous tolerance (the state reported then meets `tol` with room to spare). Census
/// case `sym008` (one single-walled cell, ℬ = 3.2e-6, 𝒫 = 2.0e-4, μ̂ = −1.82e-3, rotated by
/// −2.03 rad past a branch point): Newton failed on the meshes of 164 and 79 nodes that
/// `tol` 1e-4 refined to, and converged on those of `tol` 1e-5 (185 and 83 nodes, then 340
/// and 167), agreeing with the scipy peer to 3e-12.
const FINAL_SOLVE_RETRIES: i32 = 2;

/// `attempt(tol)`, and while `retry` says its result failed on the meshes of that tolerance,
/// `attempt` again on meshes refined to a tenth of it, at most `times` more times (never
/// below [`MIN_TOL`]): the final solve ([`to_tol`], [`FINAL_SOLVE_RETRIES`]) and the
/// arclength leg past a failure of the linear steps ([`load_path`]).
fn on_finer_meshes<T>(
    tol: f64,
    times: i32,
    mut attempt: impl FnMut(f64) -> T,
    retry: impl Fn(&T) -> bool,
) -> T {
    let mut result = attempt(tol);
    for k in 1..=times {
        let finer = tol * 10f64.powi(-k);
        if finer < MIN_TOL || !retry(&result) {
            break;
        }
        result = attempt(finer);
    }
    result
}

/// [`finish`] for a path state `sol` (linearization `previous`) that needs the final solve.
fn to_tol(
    model: &ChainModel,
    sol: MultiSolution,
    previous: &MultiLinearization,
    opts: &SolveOptions,
    cells: usize,
) -> Result<(MultiSolution, MultiLinearization), Error> {
    let solve = |tol: f64, guess: MultiSolution| {
        let sopts = SolverOptions {
            tol,
            ..solver_options(opts, cells)
        };
        solve_multi_linearized(model, guess, &sopts, Some(previous))
    };
    on_finer_meshes(
        opts.tol,
        FINAL_SOLVE_RETRIES,
        |tol| solve(tol, sol.clone()),
        |r| {
            matches!(
                r,
                Err(BvpError::NewtonFailed { .. } | BvpError::Singular { .. })
            )
        },
    )
    .map_err(|cause| {
        single_failure(
            "the final solve at --tol (the loads asked)",
            cause,
            "the final solve at --tol failed, also on meshes refined to a tenth and a \
             hundredth of it: a looser or tighter tolerance (--tol) or a larger node budget \
             (--max-nodes)",
        )
    })
}

fn pressure_options(opts: &SolveOptions, cells: usize) -> ContinuationOptions {
    ContinuationOptions {
        // From the flaccid chain straight to 𝒫 = 1e-4 (lowered 100× if that step fails): a
        // chain's steps cost ~2N single-wall factorizations each (19 % fewer instructions than
        // starting at 1e-6 on an 8-cell chain).
        scale: StepScale::Log { floor: 1e-4 },
        initial_step: 0.5,
        // Steps of up to a factor e^1.5 ≈ 4.5 in pressure: the symmetric chains' correctors
        // converge in one chord step all the way to 𝒫 = 0.1, and a failed step of the device
        // costs three Newton iterations (`Persistence::Corrector`); 10–20 % fewer instructions
        // than e^1 on the benchmark's chains of 2–6 cells, 18 % less time at 300 cells.
        max_step: 1.5,
        min_step: 1e-4,
        max_newton_per_step: 12,
        max_path_defect: MAX_PATH_DEFECT,
        solver: path_solver(opts, cells),
    }
}

fn load_options(opts: &SolveOptions, cells: usize) -> ContinuationOptions {
    ContinuationOptions {
        scale: StepScale::Linear,
        initial_step: 0.25,
        max_step: 1.0,
        min_step: 1e-5,
        max_newton_per_step: 12,
        max_path_defect: MAX_PATH_DEFECT,
        solver: path_solver(opts, cells),
    }
}

/// The options of the end loads' continuation where its linear steps ([`load_options`]) fail
/// near the unloaded chain ([`load_path`]): steps in `ln τ`, the first to `τ = 1e-7` (100×
/// below the linear steps' smallest, lowered 100-fold while it fails, down to 1e-30), then
/// growing as in pressure ([`pressure_options`]), up to [`LOG_PHASE_END`]. 60 cells of the
/// default cell (ℬ = 1e-4) at 𝒫 = 1e-3 under 𝒢 = 0.3, whose linear steps fail even at
/// τ = 1e-5, so reach τ = 0.146 before a cell turns inside out, as the pseudo-arclength path
/// does.
fn first_load_options(opts: &SolveOptions, cells: usize) -> ContinuationOptions {
    ContinuationOptions {
        scale: StepScale::Log { floor: 1e-7 },
        ..pressure_options(opts, cells)
    }
}

/// Linear steps of the end loads that fail before this `τ` (Newton failing or a step leaving
/// the branch) are taken again from the unloaded chain in steps of `ln τ` up to
/// [`LOG_PHASE_END`] ([`load_path`]): the linear path barely moved.
const LOG_RETRY_BELOW: f64 = 1e-4;

/// Chains of at most this many cells take [`load_path`]'s log-started path where their linear
/// steps fail: its pseudo-arclength leg is a solve of the whole chain per point (150 cells of
/// the default cell at 𝒫 = 1e-3 under 𝒢 = 0.01: 9–16 s to τ = 1; 400 cells: 96 s, failing).
/// Longer chains keep the linear steps' error, at once.
const LOG_RETRY_CELLS: usize = 150;

/// The end of the steps in `ln τ` of [`load_path`]: past it the loads go on by
/// pseudo-arclength, which follows the branch through a fold where natural-parameter steps
/// can jump it unseen. 12 double-walled cells with ℬ = 1e-7 at 𝒫 = 1e-4 under 𝒢 = 0.3, whose
/// path folds at 𝒢 = 9.88e-3: ln τ steps all the way jumped from 𝒢 = 2.6e-3 to 1.2e-2 and
/// returned the snapped-through chain with no warning (the determinant's sign the same at
/// both ends). Linear steps from here, with the sign checked 16 times per decade of τ, still
/// jumped a pair of folds of 16 such cells at 𝒫 = 1e-5 (𝒢 = 3.49e-3). By arclength every
/// one of these stops at its fold.
const LOG_PHASE_END: f64 = 1e-3;

/// The end loads' path of `family` from its unloaded state `sol` (its linearization `lin`)
/// to `τ = to`: linear steps ([`load_options`]), or, where those fail below
/// [`LOG_RETRY_BELOW`], steps of `ln τ` to [`LOG_PHASE_END`] ([`first_load_options`]) and
/// pseudo-arclength from there to `to`, stopping at its first fold (reported as a failed
/// step past the last point before it, `BvpError::SignChange`) or after [`LOG_PATH_POINTS`]
/// points. The arclength costs more than natural steps (150 cells under 𝒢 = 0.01: 9–16 s
/// against 3.6 s), and is taken only where the linear steps failed.
fn load_path(
    family: &LoadFamily,
    sol: &MultiSolution,
    lin: Option<MultiLinearization>,
    to: f64,
    opts: &SolveOptions,
) -> Result<(MultiSolution, MultiLinearization), ContinuationError<Error>> {
    let cells = family.base.cells();
    let linear = load_options(opts, cells);
    let run = |start: MultiSolution,
               lin: Option<MultiLinearization>,
               from: f64,
               to: f64,
               options: &ContinuationOptions| {
        multi_continuation(family, start, lin, from, &[to], options, |_, _, _, _| {
            Ok::<(), Error>(())
        })
    };
    match run(sol.clone(), lin, 0.0, to, &linear) {
        Err(ContinuationError::Failed(f))
            if cells <= LOG_RETRY_CELLS
                && matches!(
                    f.cause,
                    BvpError::NewtonFailed { .. } | BvpError::PathDefect { .. }
                ) =>
        {
            if f.reached < LOG_RETRY_BELOW {
                let switch = LOG_PHASE_END.min(to);
                let (s, l) = run(
                    sol.clone(),
                    None,
                    0.0,
                    switch,
                    &first_load_options(opts, cells),
                )?;
                if switch >= to {
                    return Ok((s, l));
                }
                return arclength_leg(family, s, switch, to, path_solver(opts, cells));
            }
            // The linear steps failed further on, with no fold seen yet: at a fold, or where
            // the branch turns sharply (a pair of folds close together, which the fold
            // search's longer arclength steps can jump). For chains of up to
            // FOLD_SEARCH_CELLS_FROM_REACHED cells: from their state at `reached` (found
            // again) by arclength on meshes adapted to `tol`, to `to` or the first fold; else
            // their own failure stands.
            if cells > FOLD_SEARCH_CELLS_FROM_REACHED {
                return Err(ContinuationError::Failed(f));
            }
            let Ok((s, _)) = run(sol.clone(), None, 0.0, f.reached, &linear) else {
                return Err(ContinuationError::Failed(f));
            };
            // A leg that fails short of a fold is tried once more on meshes refined to a
            // tenth of `tol` (as the final solve, FINAL_SOLVE_RETRIES): census case `sym008`
            // at μ̂ = −1.8e-3, whose linear steps left the branch at τ = 0.782, goes on to
            // τ = 1 so, and not on the meshes of `tol` 1e-4.
            let short_of_fold = |r: &Result<_, ContinuationError<Error>>| {
                matches!(r, Err(ContinuationError::Failed(g))
                    if !matches!(g.cause, BvpError::SignChange { .. }))
            };
            let leg = on_finer_meshes(
                opts.tol,
                1,
                |tol| {
                    let solver = SolverOptions {
                        tol,
                        ..solver_options(opts, cells)
                    };
                    arclength_leg(family, s.clone(), f.reached, to, solver)
                },
                short_of_fold,
            );
            if short_of_fold(&leg) {
                Err(ContinuationError::Failed(f))
            } else {
                leg
            }
        }
        other => other,
    }
}

/// [`load_path`]'s pseudo-arclength leg from the state `s` at `τ = from` to `to`, stopping
/// at its first fold (a failed step past the last point before it, `BvpError::SignChange`)
/// or after [`LOG_PATH_POINTS`] points: it follows the branch through a fold where natural
/// steps can jump it unseen (a floppy chain's path may fold: a cell snapping through under
/// gravity), and through a sharp turn where they fail.
fn arclength_leg(
    family: &LoadFamily,
    s: MultiSolution,
    from: f64,
    to: f64,
    solver: SolverOptions,
) -> Result<(MultiSolution, MultiLinearization), ContinuationError<Error>> {
    let aopts = trace_arclength_options((-1.0, to), (LOG_PATH_POINTS, Some(1)), solver);
    let stop = |reached: &MultiBranchPoint, attempted: f64, cause: BvpError| {
        ContinuationError::Failed(ContinuationFailure {
            reached: reached.lambda,
            target: to,
            attempted,
            step: attempted - reached.lambda,
            cause,
            residual: reached.solution.max_residual,
            params: reached.solution.globals.clone(),
        })
    };
    let branch = multi_arclength(family, s, from, 1.0, &aopts, |_| ControlFlow::Continue(()))
        .map_err(|e| {
            let (at, cause) = match e {
                ArclengthError::Stalled { cause, branch, .. } => match branch.points.last() {
                    Some(p) => return stop(p, p.lambda, cause),
                    None => (from, cause),
                },
                ArclengthError::Start(cause) => (from, cause),
                other => (from, BvpError::Invalid(other.to_string())),
            };
            ContinuationError::Failed(ContinuationFailure {
                reached: at,
                target: to,
                attempted: at,
                step: 0.0,
                cause,
                residual: f64::NAN,
                params: Vec::new(),
            })
        })?;
    let last = branch.points.last().expect("a trace has its start");
    if let Some(fold) = branch.folds.first() {
        let before = &branch.points[fold.point_index.saturating_sub(1)];
        return Err(stop(
            before,
            fold.lambda,
            BvpError::SignChange {
                from: before.lambda,
                to: fold.lambda,
            },
        ));
    }
    match branch.stop {
        StopReason::LambdaBound { landed: true, .. } => {
            let sol = last.solution.clone();
            let lin = MultiLinearization::new(&family.problem(to), &sol)
                .map_err(|c| stop(last, to, c))?;
            Ok((sol, lin))
        }
        _ => Err(stop(
            last,
            to,
            BvpError::NewtonFailed {
                iterations: 0,
                step_norm: f64::NAN,
            },
        )),
    }
}

/// Points of the pseudo-arclength part of [`load_path`]'s log-started path (at most; each a
/// solve of the whole chain on the path's meshes).
const LOG_PATH_POINTS: usize = 400;

fn convergence<E>(
    e: ContinuationError<E>,
    what: &'static str,
    suggestion: &str,
) -> Result<Error, E> {
    match e {
        ContinuationError::Callback(c) => Err(c),
        ContinuationError::Failed(f) => Ok(Error::Convergence(ConvergenceError {
            what,
            reached: f.reached,
            target: f.target,
            attempted: f.attempted,
            step: f.step,
            residual: f.residual,
            cause: f.cause.to_string(),
            suggestion: suggestion.into(),
            fold: None,
        })),
    }
}

fn single_failure(what: &'static str, cause: BvpError, suggestion: &str) -> Error {
    Error::Convergence(ConvergenceError {
        what,
        reached: 0.0,
        target: 0.0,
        attempted: 0.0,
        step: 0.0,
        residual: f64::NAN,
        cause: cause.to_string(),
        suggestion: suggestion.into(),
        fold: None,
    })
}

/// Continuation of the rods' natural curvatures from the flaccid arcs' `from` to the model's
/// (the stress-free flaccid chain to one whose walls are naturally straight).
struct NaturalFamily {
    base: ChainModel,
    from: Vec<f64>,
    to: Vec<f64>,
}

impl MultiFamily for NaturalFamily {
    type Problem = ChainModel;
    type Derivative = ChainDerivative;
    fn problem(&self, lambda: f64) -> ChainModel {
        let k: Vec<f64> = self
            .from
            .iter()
            .zip(&self.to)
            .map(|(a, b)| a + lambda * (b - a))
            .collect();
        self.base.with_natural(&k)
    }
    fn derivative(&self, lambda: f64) -> ChainDerivative {
        ChainDerivative {
            model: self.problem(lambda),
            datum: ChainDatum::Natural,
            direction: self.from.iter().zip(&self.to).map(|(a, b)| b - a).collect(),
        }
    }
    fn admissible(&self, _lambda: f64, sol: &MultiSolution) -> bool {
        admissible(&self.base, sol)
    }
}

/// The converged flaccid chain (zero loads): the stress-free arcs solved on their meshes, and,
/// where walls are naturally straight, continued from the arcs' natural curvature to theirs.
fn flaccid(
    chain: &Chain,
    base: &ChainModel,
    opts: &SolveOptions,
) -> Result<(MultiSolution, MultiLinearization), Error> {
    let fail = |cause| {
        single_failure(
            "pressure 𝒫",
            cause,
            "check the chain's geometry (its flaccid state could not be solved)",
        )
    };
    let stress_free = chain_model(
        &chain.with_natural(Natural::Flaccid),
        &ChainLoad::uniform(chain.len(), 0.0),
    )?;
    let arcs: Vec<f64> = stress_free.rods.iter().map(|r| r.rod.natural).collect();
    let target: Vec<f64> = base.rods.iter().map(|r| r.rod.natural).collect();
    let start_model = base.with_natural(&arcs);
    // Every rod starts on the single cell's initial mesh (the meshes are refined on the
    // path): 21 nodes instead of 41 saved a third of the §V device's 4-cell solve. (11 saved
    // a little more, but the fold of a 2-cell chain's couple trace then failed to re-solve on
    // its bisected meshes, Newton's corrections stalling at 2e-8.)
    let guess = flaccid_chain(chain, &start_model, opts.initial_nodes)?;
    let (sol, lin) =
        solve_multi_linearized(&start_model, guess, &path_solver(opts, chain.len()), None)
            .map_err(fail)?;
    if arcs == target {
        return Ok((sol, lin));
    }
    let family = NaturalFamily {
        base: base.clone(),
        from: arcs,
        to: target,
    };
    multi_continuation(
        &family,
        sol,
        Some(lin),
        0.0,
        &[1.0],
        &load_options(opts, chain.len()),
        |_, _, _, _| Ok::<(), Error>(()),
    )
    .map_err(|e| {
        convergence(
            e,
            "natural curvature λ (from the flaccid arcs to straight walls)",
            "natural = flaccid: the flaccid chain with straight walls could not be reached",
        )
        .unwrap_or_else(|c| c)
    })
}

/// Whether a chain's outputs come from the 6th-order scheme: unless `opts.order` is
/// [`Order::Fourth`] (for chains [`Order::Auto`] is the 6th order at every `error_tol`, where
/// the single cell keeps the 4th above [`crate::solve::SIXTH_ORDER_BELOW`]). With the
/// two orders' distance as the estimate where it suffices ([`evaluate`]) and the halved pair
/// ([`estimate`]) the 6th order was the cheaper at every `error_tol` measured (callgrind,
/// one solve): the §V device's 4-cell chain at 8 kPa at 1e-5 42.2 M instructions against the
/// 4th order's 44.8 M, at 1e-7 48.5 M against 70.5 M (estimates 1.1e-6 and 6.6e-9 on 448
/// nodes, where the 4th order's were 2.0e-7 on 888 and 1.3e-8 on 1768); the symmetric 4-cell
/// chain at 𝒫 = 0.1 and 1e-7 32.2 M against 34.5 M; the 100-cell one at 1e-6 452 M against
/// 512 M (all before the rods' Jacobians were written whole, 3–5 % less since).
pub(super) fn sixth_order(opts: &SolveOptions) -> bool {
    opts.order != Order::Fourth
}

/// The reported equilibrium at a converged 4th-order state `sol` of `model`, from
/// the 6th-order scheme (MIRK6 on the adapted meshes, from the 4th-order solution) unless
/// [`sixth_order`] says otherwise, else the 4th-order one, with its error estimate.
///
/// The 6th-order estimate:
/// - The distance between the two orders' outputs on the adapted meshes, where it meets
///   `error_tol`. It estimates the 4th-order outputs' error there, so it bounds the 6th's,
///   smaller by a factor of order `(ℓ/h)²` (`ℓ` the solution's length scale; on the §V
///   device's 4-cell chain 1.1e-6 against a halved-pair estimate of 6.6e-9); nothing more
///   is solved.
/// - Else Richardson's from the pair (halved meshes, adapted meshes), where that distance
///   predicts the pair meets `error_tol` ([`HALVED_PAIR_PREDICTION`]): the 6th-order meshes
///   have an even number of intervals (a node added where not), so that they have a halved
///   mesh.
/// - Else from bisections of the adapted meshes ([`estimate`]).
///
/// `stages` are the 4th-order solution's (`MultiLinearization::stages`): a caller that owns
/// the linearization drops it first ([`evaluate_owned`]), and so does this with the 6th
/// order's before the estimate's re-solves (a 1000-cell chain's peak memory 0.64 → 0.41 GB).
fn evaluate(
    chain: &Chain,
    model: &ChainModel,
    sol: &MultiSolution,
    stages: Vec<Stages>,
    opts: &SolveOptions,
) -> Result<ChainEquilibrium, Error> {
    let fourth = measures(model, sol, &lobatto_data(stages));
    if sixth_order(opts) {
        let sopts = solver_options(opts, chain.len());
        let (s6, mut l6) =
            solve_multi_fixed_mesh::<Mirk6, _>(model, sol.with_even_meshes(), &sopts).map_err(
                |cause| {
                    single_failure(
                    "pressure 𝒫",
                    cause,
                    "the 6th-order re-solve on the adapted meshes failed: tighten --tol, or use \
                     the 4th-order outputs (--order 4)",
                )
                },
            )?;
        let sixth = measures(model, &s6, &solution_data(model, &mut l6));
        drop(l6);
        let distance = fourth.distance(&sixth);
        if distance <= opts.error_tol {
            let noise = round_off(&s6);
            return report::<Mirk6>(chain, model, s6, &sixth, distance, noise, opts);
        }
        let halve_first = distance / HALVED_PAIR_PREDICTION <= opts.error_tol;
        estimate::<Mirk6>(chain, model, s6, sixth, opts, halve_first)
    } else {
        estimate::<Lobatto4>(chain, model, sol.clone(), fourth, opts, false)
    }
}

/// [`evaluate`] from the 4th-order linearization `lin` of `sol`, dropped before the
/// re-solves (only its stages are needed).
fn evaluate_owned(
    chain: &Chain,
    model: &ChainModel,
    sol: &MultiSolution,
    lin: MultiLinearization,
    opts: &SolveOptions,
) -> Result<ChainEquilibrium, Error> {
    let stages = lin.stages();
    drop(lin);
    evaluate(chain, model, sol, stages, opts)
}

/// The 6th-order outputs' error estimate from the pair (halved mesh, adapted mesh) is tried
/// first when the distance between the 4th- and 6th-order outputs on the adapted meshes,
/// divided by this, is at most `error_tol`. That distance is about the 4th-order error; the
/// pair's estimate came out 170–260 times smaller on the §V device's chains (N = 2, 4, 6) and
/// the symmetric ones (N = 2, 4, 30). A wrong prediction costs time, never accuracy: the
/// estimate is always the pair's Richardson estimate, and where it misses `error_tol` the
/// adapted meshes are bisected as without the prediction (the halved solve, a third of the
/// cost of the bisected one, wasted).
const HALVED_PAIR_PREDICTION: f64 = 100.0;

/// The error estimate of the scheme `S`'s solution `coarse_sol` (its measures `coarse`):
/// Richardson's, from the solution on the halved meshes if `halve_first` and that meets
/// `opts.error_tol` (`coarse_sol` is then reported), else from re-solves on bisected meshes
/// until the estimate meets `opts.error_tol` (or the node budget is reached; the finest
/// solution is reported).
fn estimate<S: Scheme>(
    chain: &Chain,
    model: &ChainModel,
    coarse_sol: MultiSolution,
    mut coarse: Measures,
    opts: &SolveOptions,
    halve_first: bool,
) -> Result<ChainEquilibrium, Error> {
    let sopts = solver_options(opts, chain.len());
    // Order p: after k bisections the error falls (2^p)^k-fold, and |Δ|/((2^p)^k − 1) is
    // Richardson's estimate of the finer solution's error; × 3 safety (k = 1: |Δ|/5 at 4th
    // order, |Δ|/21 at 6th).
    let fall = 2f64.powi(S::STAGES.order);
    let divisor = |k: i32| (fall.powi(k) - 1.0) / 3.0;
    // Round-off: a long chain's Newton iterations stop at the noise of its linear solve
    // (`MultiSolution::noise`: 1e-8 – 1e-7 in the weighted norm at 1000 cells, and the
    // symmetric chain's rotation, exactly 0, comes out that large), which bisection does not
    // reduce. The estimate covers it (× 3, as the discretization part); bisecting goes on only
    // for the discretization part.
    let mut noise = round_off(&coarse_sol);
    // Bisect `sol` (error `error`) as often as the fall per bisection says the tolerance
    // needs, at least once (within the node budget): the levels in between are not solved
    // (the §V device's 4-cell chain at error_tol 1e-8 and 4th order needs two more bisections
    // after the first; the middle one cost 30 % of its error estimate).
    let bisect = |sol: &MultiSolution, error: f64| {
        let mut next = sol.bisected();
        let mut k = 1;
        while error / fall.powi(k) > opts.error_tol && 2 * next.nodes() <= sopts.max_nodes {
            next = next.bisected();
            k += 1;
        }
        (next, k)
    };
    // The pair (halved, adapted): a failed solve on the halved meshes only means bisecting.
    let halved = halve_first
        .then(|| coarse_sol.halved())
        .flatten()
        .and_then(|half| solve_multi_fixed_mesh::<S, _>(model, half, &sopts).ok())
        .map(|(half_sol, mut half_lin)| {
            let half = measures(model, &half_sol, &solution_data(model, &mut half_lin));
            (half.distance(&coarse) / divisor(1), round_off(&half_sol))
        });
    let (mut current, mut bisections) = match halved {
        Some((richardson, half_noise)) if richardson <= opts.error_tol => {
            noise = noise.max(half_noise);
            return report::<S>(chain, model, coarse_sol, &coarse, richardson, noise, opts);
        }
        Some((richardson, _)) => bisect(&coarse_sol, richardson),
        None => bisect(&coarse_sol, 0.0),
    };
    loop {
        let (fine_sol, mut fine_lin) =
            solve_multi_fixed_mesh::<S, _>(model, current, &sopts).map_err(estimate_failure)?;
        let fine = measures(model, &fine_sol, &solution_data(model, &mut fine_lin));
        let richardson = coarse.distance(&fine) / divisor(bisections);
        noise = noise.max(round_off(&fine_sol));
        if richardson <= opts.error_tol || 2 * fine_sol.nodes() > sopts.max_nodes {
            return report::<S>(chain, model, fine_sol, &fine, richardson, noise, opts);
        }
        (current, bisections) = bisect(&fine_sol, richardson);
        coarse = fine;
    }
}

/// The round-off part of a solution's error estimate: 3 × its Newton iteration's noise
/// level ([`MultiSolution::noise`]).
fn round_off(s: &MultiSolution) -> f64 {
    3.0 * if s.noise.is_finite() { s.noise } else { 0.0 }
}

/// A failed re-solve of the error estimate.
fn estimate_failure(cause: BvpError) -> Error {
    single_failure(
        "pressure 𝒫",
        cause,
        "the re-solve on the bisected meshes for the error estimate failed: tighten --tol",
    )
}

/// The reported equilibrium: the scheme `S`'s solution `sol` (its measures `m`), its error
/// estimate the larger of the discretization part `richardson` and the round-off `noise` (a
/// warning where only the latter misses `opts.error_tol`).
fn report<S: Scheme>(
    chain: &Chain,
    model: &ChainModel,
    sol: MultiSolution,
    m: &Measures,
    richardson: f64,
    noise: f64,
    opts: &SolveOptions,
) -> Result<ChainEquilibrium, Error> {
    let all_finite = m
        .cells
        .iter()
        .chain(&m.walls)
        .flatten()
        .chain(&m.reaction)
        .all(|v| v.is_finite());
    if !all_finite || !admissible(model, &sol) {
        return Err(estimate_failure(BvpError::NonFinite));
    }
    let estimate = richardson.max(noise);
    let mut eq = ChainEquilibrium::new(
        m,
        chain.mean_length(),
        chain.lateral_length(),
        estimate,
        model.clone(),
        sol,
    );
    eq.sixth_order = S::STAGES.order == 6;
    if estimate > opts.error_tol && richardson <= opts.error_tol {
        eq.warnings.push(format!(
            "the solve's round-off noise ({noise:.1e}, the error estimate) is above error_tol \
             {:.1e}: double precision cannot meet it for this chain (a long chain's linear \
             solve amplifies rounding)",
            opts.error_tol
        ));
    }
    Ok(eq)
}

/// The loads `(M, F_x, F_z, 𝒢, weights)` of `model` (model units).
fn end_loads(model: &ChainModel) -> [f64; 5] {
    let l = &model.loads;
    [l.couple, l.force[0], l.force[1], l.gravity, l.weights]
}

/// The name of the end loads' continuation parameter in messages.
const END_LOADS: &str = "end loads τ (fraction of the couple, force and gravity)";

/// Apply the end loads and gravity of `target` to the converged state `sol` of `at` (same
/// pressures, no end loads; `lin` its linearization, if at hand) by continuation: the state
/// and its linearization there, and a warning if the path passed a singular point
/// ([`passed_singular_point`]). Where the continuation stops at a fold, the error says where
/// if `locate_fold` ([`first_load_fold`]; not for a sweep's rows, a trace's start or the
/// explorer: a second or more per failure for a 4-cell chain).
fn apply_loads(
    at: &ChainModel,
    target: &ChainModel,
    sol: &MultiSolution,
    lin: Option<MultiLinearization>,
    opts: &SolveOptions,
    locate_fold: bool,
) -> Result<(MultiSolution, MultiLinearization, Option<String>), Error> {
    let family = LoadFamily {
        base: at.clone(),
        target: end_loads(target),
    };
    let fail = |e: ContinuationError<Error>, start_sign: Option<f64>| {
        // A fold stops the continuation past τ = 0 with Newton failing (no state beyond it on
        // the branch), its step leaving the branch, or a singular Newton matrix; other
        // failures (an inadmissible state — a cell turned inside out —, the node budget) and a
        // first step that fails are no sign of one, and are not searched.
        let at_fold = locate_fold
            && matches!(&e, ContinuationError::Failed(f)
                if f.reached > 0.0 && matches!(f.cause, BvpError::NewtonFailed { .. }
                    | BvpError::PathDefect { .. } | BvpError::Singular { .. }
                    | BvpError::SignChange { .. }));
        // The fold where `load_path`'s arclength leg stopped, if it did.
        let (params, leg_fold) = match &e {
            ContinuationError::Failed(f) => (
                f.params.clone(),
                match f.cause {
                    BvpError::SignChange { to, .. } => Some(to),
                    _ => None,
                },
            ),
            ContinuationError::Callback(_) => (Vec::new(), None),
        };
        let mut e = convergence(
            e,
            END_LOADS,
            "smaller end loads or gravity: the chain may fold (snap through) or sag beyond \
             small deflections under them",
        )
        .unwrap_or_else(|c| c);
        if let (Error::Convergence(c), true) = (&mut e, at_fold) {
            // A fold that stops the continuation lies past the last τ it reached, near the
            // failed attempt.
            let range = (c.reached, (c.attempted + FOLD_SEARCH_BEYOND).min(1.0));
            let found = first_load_fold(&family, sol, range, &params, start_sign, opts).or(
                // The arclength leg of `load_path` stopped at a fold the search's longer
                // steps jumped (on meshes adapted to `tol` past a failure beyond
                // LOG_RETRY_BELOW, on the path's below it): 4 single-walled cells,
                // ℬ = 4.5e-7, 𝒫 = 8.0e-6, fold at τ = 0.0447402 and back at 0.0446742.
                leg_fold.map(|fold| LoadFold {
                    fold,
                    branch_point: None,
                    searched_from: c.reached,
                    signs_compared: false,
                    jumped_to: None,
                }),
            );
            if let Some(found) = found {
                c.suggestion = fold_suggestion(target, &found);
                c.fold = Some(found.fold);
            }
        }
        e
    };
    // The start's factorization is the one the continuation's first tangent needs.
    let mut lin = match lin {
        Some(l) => l,
        None => MultiLinearization::new(at, sol).map_err(|cause| {
            single_failure(
                END_LOADS,
                cause,
                "the unloaded chain's Newton matrix is singular: other pressures",
            )
        })?,
    };
    let start_sign = lin.det_sign(at).ok();
    let (loaded, mut lin) =
        load_path(&family, sol, Some(lin), 1.0, opts).map_err(|e| fail(e, start_sign))?;
    let end_sign = lin.det_sign(target).ok();
    let warning = match (start_sign, end_sign) {
        (Some(a), Some(b)) if a != b => {
            // A fold the steps jumped is located as a failed path's is (chains of up to
            // FOLD_SEARCH_CELLS cells, from the unloaded chain): census case `force000` at
            // half its loads folds at τ = 0.86696 of them. A branch point passed with no fold
            // before τ = 1, or a fold the search's own steps jump (the 3-cell chain of
            // `a_couple_path_past_a_singular_point_is_said`, whose couple's trace folds at
            // τ = 0.551: 56 points to τ = 1, no fold seen, 0.7 s), leaves the warning as it
            // is.
            let fold = (locate_fold && target.cells() <= FOLD_SEARCH_CELLS)
                .then(|| first_load_fold(&family, sol, (0.0, 1.0), &[], start_sign, opts))
                .flatten()
                .map(|f| f.fold);
            Some(passed_singular_point(
                fold.map(|tau| (tau, loads_at(target, tau))),
            ))
        }
        _ => None,
    };
    Ok((loaded, lin, warning))
}

/// Chains of at most this many cells have the fold of a failed end-loads path located
/// ([`first_load_fold`]; each of its up to [`FOLD_SEARCH_POINTS`] points is a solve of the
/// whole chain, and each point up to the fold one more factorization for the branch-point
/// check). The points needed grow with the chain: whole runs of `turgor chain --bending
/// 2.36e-6 --pressure 0.0599 --moment 0.04`, whose path folds at τ = 0.754, take 0.25 s for 2
/// cells, 1.4 s for 4, 5.0 s for 8, 8.9 s for 10, 13.7 s for 12 and 61 s for 60 cells (which
/// ran out of points before the fold). Longer chains search from where the continuation
/// stopped ([`FOLD_SEARCH_CELLS_FROM_REACHED`]).
const FOLD_SEARCH_CELLS: usize = 8;

/// Chains of more than [`FOLD_SEARCH_CELLS`] and at most this many cells have the fold looked
/// for from the last state the failed continuation reached, continued there again, instead of
/// from the unloaded chain: the fold is then a few points away, and a branch point before it
/// is only known to lie between the unloaded chain and that state, where the determinant's
/// sign differs ([`first_load_fold`]). The example above: 0.74 s for 9 cells, 4.5 s for 12
/// (instead of 13.7 s; its search passes a branch point just before the fold), 2.2 s for 20;
/// 60 cells would take 23.6 s (61 s from the unloaded chain, without reaching the fold), 100
/// cells 67 s, so longer chains keep the generic advice.
const FOLD_SEARCH_CELLS_FROM_REACHED: usize = 20;

/// How close (relative, in every global unknown) the state at `reached` found again for the
/// fold search must be to the failed continuation's: the path's own tolerance (`PATH_TOL`)
/// bounds how far two converged states of the same branch on different steps' meshes lie
/// apart.
const REACHED_AGAIN: f64 = 1e-3;

/// Points of the pseudo-arclength path that looks for the fold ([`first_load_fold`]).
const FOLD_SEARCH_POINTS: usize = 400;

/// How far in `τ` past a failed attempt the fold is looked for ([`first_load_fold`]).
const FOLD_SEARCH_BEYOND: f64 = 0.05;

/// A fold the search finds below the `τ` the continuation reached, by more than this
/// relative margin (the search's meshes are adapted to `tol`, the continuation's to the
/// looser path tolerance), is not the one that stopped it: the continuation jumped it.
/// The two meshes put one fold up to 1.1e-5 apart (census case `sym059`: 2 single-walled
/// cells, ℬ = 1.1e-5, whose path reached τ = 0.6543984 past the search's fold at 0.6543912;
/// with a margin of 1e-6 its fold went unreported).
const FOLD_BELOW_REACHED: f64 = 1e-3;

/// The first fold of an end loads' path ([`first_load_fold`]).
struct LoadFold {
    /// `τ` at the fold.
    fold: f64,
    /// The `τ` of the two points of the path between which it passed a branch point before
    /// the fold (the Newton matrix's determinant changed sign with no fold between them), if
    /// it did.
    branch_point: Option<(f64, f64)>,
    /// Where the search started (0: the unloaded chain): branch points before it are only
    /// seen if the determinant's signs at 0 and there differ (an even number of sign changes
    /// is not).
    searched_from: f64,
    /// Whether the determinant's signs at `τ = 0` and at `searched_from` were compared.
    signs_compared: bool,
    /// The continuation in `τ` that failed had reached this `τ`, past the fold (by more than
    /// [`FOLD_BELOW_REACHED`]): its steps jumped the fold onto another branch, and failed
    /// there. `None` where it stopped at the fold.
    jumped_to: Option<f64>,
}

/// The first fold in `τ` of the end loads' path `family` from its unloaded state `sol`
/// (pseudo-arclength, [`multi_arclength`]), with `reached ≤ τ < upto ≤ 1` (`range`; below
/// `reached` by at most [`FOLD_BELOW_REACHED`]): where a failed continuation in `τ` that
/// reached `reached` stopped because the branch turns back (the chain's counterpart of
/// [`crate::folds::first_moment_fold`]) — or, below `reached`, the fold its steps jumped
/// ([`LoadFold::jumped_to`]) —, and the first branch point before it, if any
/// ([`first_branch_point`]): a uniform chain's branch meets branch points near its fold (its
/// cells are copies: several eigenvalues vanish nearly together, docs/model.md §9.5), and a
/// path through one may go on to a fold of another branch (4 double-walled cells at
/// 𝒫 = 1e-3: the couple's trace folds at μ̂ = 7.7175e-3, the `τ` path passes a branch point
/// between μ̂ = 7.61e-3 and 7.71e-3 and folds at 1.1868e-2). `None` if the path's first fold
/// is not below `upto` (or below `reached` in a search from there), it is not found
/// within [`FOLD_SEARCH_POINTS`] points, the pseudo-arclength continuation fails, or the
/// chain has more than [`FOLD_SEARCH_CELLS_FROM_REACHED`] cells. Chains of more than
/// [`FOLD_SEARCH_CELLS`] cells start the search from the state at `reached`, found again by
/// the continuation `path` that failed; a branch point before it is then given as lying
/// between `τ = 0` and `reached` when the determinant's signs there differ.
fn first_load_fold(
    family: &LoadFamily,
    sol: &MultiSolution,
    (reached, upto): (f64, f64),
    reached_globals: &[f64],
    start_sign: Option<f64>,
    opts: &SolveOptions,
) -> Option<LoadFold> {
    let cells = family.base.cells();
    if cells > FOLD_SEARCH_CELLS_FROM_REACHED {
        return None;
    }
    let from_unloaded = cells <= FOLD_SEARCH_CELLS;
    let (start, lambda0) = if from_unloaded {
        (sol.clone(), 0.0)
    } else {
        let (last, _) = load_path(family, sol, None, reached, opts).ok()?;
        // The same state as the failed continuation's (its steps to `reached` need not be
        // the same ones): else another branch, and no fold is reported.
        let same = last.globals.len() == reached_globals.len()
            && last
                .globals
                .iter()
                .zip(reached_globals)
                .all(|(a, b)| (a - b).abs() <= REACHED_AGAIN * (1.0 + b.abs()));
        if !same {
            return None;
        }
        (last, reached)
    };
    let aopts = trace_arclength_options(
        (-1.0, upto),
        (FOLD_SEARCH_POINTS, Some(1)),
        solver_options(opts, cells),
    );
    let branch = multi_arclength(family, start, lambda0, 1.0, &aopts, |_| {
        ControlFlow::Continue(())
    })
    .ok()?;
    let fold = branch.folds.first().filter(|f| f.lambda < upto)?;
    // A fold below `reached`: the continuation's steps jumped it (census case `force000`: one
    // asymmetric cell under a couple and an end force, whose branch folds at τ = 0.43348
    // while the linear steps went on, past a sign change of the determinant, to 0.874); only
    // a search from the unloaded chain sees it.
    let jumped_to = (fold.lambda < reached * (1.0 - FOLD_BELOW_REACHED)).then_some(reached);
    if jumped_to.is_some() && !from_unloaded {
        return None;
    }
    let sign = |pt: &MultiBranchPoint| det_sign(&family.problem(pt.lambda), &pt.solution);
    let branch_point = if from_unloaded {
        first_branch_point(&branch, fold.point_index, sign)
            .map(|(a, b)| (branch.points[a].lambda, branch.points[b].lambda))
    } else {
        let last = branch.points.first().and_then(sign);
        match (start_sign, last) {
            (Some(a), Some(b)) if a != b => Some((0.0, reached)),
            _ => first_branch_point(&branch, fold.point_index, sign)
                .map(|(a, b)| (branch.points[a].lambda, branch.points[b].lambda)),
        }
    };
    Some(LoadFold {
        fold: fold.lambda,
        branch_point,
        searched_from: lambda0,
        signs_compared: start_sign.is_some(),
        jumped_to,
    })
}

/// The end loads of `target` at the fraction `tau` of them, dimensionless as `turgor chain`'s
/// flags (": couple …, gravity …"; empty if it has none).
fn loads_at(target: &ChainModel, tau: f64) -> String {
    let l = &target.loads;
    let mut at = Vec::new();
    if l.couple != 0.0 {
        at.push(format!("{COUPLE} = {:.6e}", couple_hat(target, tau)));
    }
    if l.gravity != 0.0 {
        at.push(format!("gravity 𝒢 = ρ_c g L̄²/Ȳ = {:.6e}", tau * l.gravity));
    }
    if l.force != [0.0; 2] {
        at.push(format!(
            "end force F/Ȳ = ({:.6e}, {:.6e})",
            tau * l.force[0],
            tau * l.force[1]
        ));
    }
    if l.weights != 0.0 {
        at.push(format!("the walls' own weight × {tau:.6}"));
    }
    if at.is_empty() {
        String::new()
    } else {
        format!(": {}", at.join(", "))
    }
}

/// The couple `μ̂ = M/(Ȳ L_L)` of `target` at the fraction `tau` of its end loads (the
/// model's couple is `M/(Ȳ L̄)` and its wall lengths are over `L̄`).
fn couple_hat(target: &ChainModel, tau: f64) -> f64 {
    tau * target.loads.couple / target.walls[0].length
}

/// What to try when the end loads' path of `target` folds (`found`): the loads there,
/// dimensionless (as `turgor chain`'s flags), a branch point passed before it, and, with a
/// couple, the trace that follows its branch through its folds.
fn fold_suggestion(target: &ChainModel, found: &LoadFold) -> String {
    let tau = found.fold;
    let l = &target.loads;
    let loads = loads_at(target, tau);
    let before = found.branch_point.map_or(String::new(), |(a, b)| {
        // Digits enough to tell the two ends apart (4 at least, 10 at most).
        let digits = (b.abs().max(a.abs()) / (b - a).abs()).log10().ceil() + 1.0;
        let p = if digits.is_finite() {
            digits.clamp(4.0, 10.0) as usize
        } else {
            10
        };
        let couple = if l.couple != 0.0 {
            format!(
                " (μ̂ = {:.p$e} – {:.p$e})",
                couple_hat(target, a),
                couple_hat(target, b)
            )
        } else {
            String::new()
        };
        format!(
            "; before it the path passed a branch point, between τ = {a:.p$e} and {b:.p$e}{couple} \
             (the Newton matrix's determinant changed sign with no fold): past it the path is \
             on another branch or its equilibria are unstable, and the branch of the unloaded \
             chain may fold sooner"
        )
    });
    let unchecked = if found.searched_from > 0.0 && found.branch_point.is_none() {
        let compared = if found.signs_compared {
            ", only the determinant's signs there and at τ = 0 compared"
        } else {
            ""
        };
        format!(
            " (branch points before τ = {:.4e} were not looked for{compared})",
            found.searched_from
        )
    } else {
        String::new()
    };
    let jumped = found.jumped_to.map_or(String::new(), |to| {
        format!(
            "; the continuation's steps jumped this fold onto another branch and failed on it \
             at τ = {to:.6e}"
        )
    });
    let trace = if l.couple != 0.0 {
        "; `turgor trace --cells N --vary moment` follows the couple's branch through its folds"
    } else {
        ""
    };
    format!(
        "smaller end loads or gravity: the branch folds (snap-through) at τ = {tau:.10e} of the \
         loads asked{loads} (located by pseudo-arclength continuation), the largest fraction \
         of them the chain carries on this branch{unchecked}{before}{jumped}{trace}"
    )
}

/// The warning of a load path whose end's Newton matrix has the other determinant sign than
/// its start's: the path passed a singular point — a fold its steps jumped over, or a branch
/// point (docs/model.md §9.2). Under load control the chain is a gradient system, the sign
/// is that of its energy's Hessian up to a fixed factor, and the number of unstable
/// directions has changed by an odd number: from a stable unloaded chain, the state reported
/// is unstable.
/// `fold`: where the branch of the unloaded chain folds first, if located (the fraction `τ`
/// of the loads asked, and those loads there, [`loads_at`]).
fn passed_singular_point(fold: Option<(f64, String)>) -> String {
    let located = fold.map_or(String::new(), |(tau, loads)| {
        format!(
            "; the branch of the unloaded chain folds (snap-through) at τ = {tau:.10e} of the \
             loads asked{loads} (located by pseudo-arclength continuation), which the steps \
             jumped"
        )
    });
    format!(
        "the continuation in the end loads and gravity passed a singular point (the determinant \
         of the Newton matrix changed sign between the unloaded and the loaded chain): the \
         chain snaps through or branches on the way, and this equilibrium, past that point, is \
         unstable if the unloaded chain is stable{located}; `turgor trace --cells N` follows \
         the branch through its folds"
    )
}

/// Where a chain's solve starts (docs/model.md §8.6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ChainStart {
    /// A uniform chain under a uniform pressure from its periodic cell copied along it, any
    /// other chain (or where that fails) from the flaccid chain.
    #[default]
    Auto,
    /// Always the continuation from the flaccid chain in the pressures (the route of a
    /// non-uniform chain; for comparisons and timings).
    Flaccid,
}

/// Solve the chain under `load` (docs/model.md §8): its state at the pressures — a uniform
/// chain's from its periodic cell, else by continuation from the flaccid chain in the
/// pressures (all scaled together) — then continuation in the end loads and gravity.
pub fn solve_chain(
    chain: &Chain,
    load: &ChainLoad,
    opts: &SolveOptions,
) -> Result<ChainEquilibrium, Error> {
    solve_chain_from(chain, load, opts, ChainStart::Auto)
}

/// [`solve_chain`] from the start `start`.
pub fn solve_chain_from(
    chain: &Chain,
    load: &ChainLoad,
    opts: &SolveOptions,
    start: ChainStart,
) -> Result<ChainEquilibrium, Error> {
    solved(chain, load, opts, start, true)
}

/// [`solve_chain`] without locating the fold where its continuation in the end loads stops
/// at one (the error then only says that the chain may fold): for callers that must answer
/// quickly, as the explorer does — locating a fold takes up to [`FOLD_SEARCH_POINTS`]
/// solves of the whole chain ([`first_load_fold`]).
pub fn solve_chain_without_fold_search(
    chain: &Chain,
    load: &ChainLoad,
    opts: &SolveOptions,
) -> Result<ChainEquilibrium, Error> {
    solved(chain, load, opts, ChainStart::Auto, false)
}

/// [`solve_chain_from`], locating a fold where the end loads' continuation stops at one if
/// `locate_fold`.
fn solved(
    chain: &Chain,
    load: &ChainLoad,
    opts: &SolveOptions,
    start: ChainStart,
    locate_fold: bool,
) -> Result<ChainEquilibrium, Error> {
    let (target, sol, lin, warnings) = loaded_chain(chain, load, opts, start, locate_fold)?;
    let mut eq = evaluate_owned(chain, &target, &sol, lin, opts)?;
    eq.warnings.extend(warnings);
    Ok(eq)
}

/// The converged state of the chain under `load` on its adapted meshes, its model and its
/// linearization: what [`solve_chain`] reports from (and a trace starts from); `locate_fold`
/// as [`apply_loads`]'s.
pub(super) fn loaded_chain(
    chain: &Chain,
    load: &ChainLoad,
    opts: &SolveOptions,
    start: ChainStart,
    locate_fold: bool,
) -> Result<(ChainModel, MultiSolution, MultiLinearization, Vec<String>), Error> {
    chain.validate()?;
    load.validate(chain.len())?;
    opts.validate()?;
    let target = chain_model(chain, load)?;
    let pressurized = with(&target, target.loads.pressures.clone(), [0.0; 5]);
    let periodic = match start {
        ChainStart::Auto => from_periodic_cell(chain, load, &pressurized, opts),
        ChainStart::Flaccid => None,
    };
    let (mut sol, mut lin, at, solved_to_tol) = match periodic {
        Some((sol, lin)) => (sol, lin, pressurized, true),
        None => {
            let (sol, lin, at) = pressure_path(chain, &target, opts)?;
            (sol, lin, at, false)
        }
    };
    let loaded = end_loads(&target).iter().any(|v| *v != 0.0);
    let mut warnings = Vec::new();
    if loaded {
        let warning;
        (sol, lin, warning) = apply_loads(&at, &target, &sol, Some(lin), opts, locate_fold)?;
        warnings.extend(warning);
    }
    if loaded || !solved_to_tol {
        (sol, lin) = finish(&target, sol, lin, opts, chain.len())?;
    }
    Ok((target, sol, lin, warnings))
}

/// A uniform chain under a uniform pressure, solved from its periodic cell's state
/// ([`periodic_chain`], solved as a chain of one cell) copied along it ([`tiled_chain`]):
/// one Newton solve of the whole chain (meshes refined to `opts.tol`) instead of a
/// continuation from the flaccid chain. `None` if the chain is not uniform, or the periodic
/// cell or the Newton solve from it fails (the caller then continues from the flaccid chain).
fn from_periodic_cell(
    chain: &Chain,
    load: &ChainLoad,
    pressurized: &ChainModel,
    opts: &SolveOptions,
) -> Option<(MultiSolution, MultiLinearization)> {
    let p = *load.pressures.first()?;
    if p <= 0.0 || load.pressures.iter().any(|q| *q != p) {
        return None;
    }
    let one = periodic_chain(chain)?;
    let (_, cell, _, _) = loaded_chain(
        &one,
        &ChainLoad::uniform(1, p),
        opts,
        ChainStart::Flaccid,
        false,
    )
    .ok()?;
    from_copies(pressurized, &cell, opts)
}

/// The chain `pressurized` solved by Newton from copies of its periodic cell's state `cell`
/// ([`tiled_chain`]; meshes refined to `opts.tol`): `None` if that fails or leaves the branch.
fn from_copies(
    pressurized: &ChainModel,
    cell: &MultiSolution,
    opts: &SolveOptions,
) -> Option<(MultiSolution, MultiLinearization)> {
    let n = pressurized.cells();
    let guess = tiled_chain(cell, n);
    solve_multi_linearized(pressurized, guess, &solver_options(opts, n), None)
        .ok()
        .filter(|(sol, _)| admissible(pressurized, sol))
}

/// From the flaccid chain along the pressures `λ · target's` (λ from 0 to the largest
/// pressure): the state there on the path's meshes, its linearization and the model solved.
fn pressure_path(
    chain: &Chain,
    target: &ChainModel,
    opts: &SolveOptions,
) -> Result<(MultiSolution, MultiLinearization, ChainModel), Error> {
    let base = with(target, vec![0.0; chain.len()], [0.0; 5]);
    let (mut sol, mut lin) = flaccid(chain, &base, opts)?;
    let scale = target.loads.pressures.iter().copied().fold(0.0, f64::max);
    let mut at = base.clone();
    if scale > 0.0 {
        let family = PressureFamily {
            base: base.clone(),
            profile: target.loads.pressures.iter().map(|p| p / scale).collect(),
        };
        (sol, lin) = multi_continuation(
            &family,
            sol,
            Some(lin),
            0.0,
            &[scale],
            &pressure_options(opts, chain.len()),
            |_, _, _, _| Ok::<(), Error>(()),
        )
        .map_err(|e| pressure_failure(chain, e, "pressure (largest cell pressure, 𝒫)"))?;
        at = family.problem(scale);
    }
    Ok((sol, lin, at))
}

/// The error of a pressure continuation of `chain` (`what`: the parameter followed) that
/// failed: where a cell of its last converged state is wider than [`INFLATED_WIDTH`] times its
/// own mean length, the chain has no equilibrium at higher pressure, and the suggestion says
/// so.
fn pressure_failure(chain: &Chain, e: ContinuationError<Error>, what: &'static str) -> Error {
    let inflated = match &e {
        ContinuationError::Failed(f) => widest_cell(chain, &f.params)
            .filter(|w| *w > INFLATED_WIDTH)
            .map(|w| inflation_suggestion("a cell", w, f.reached)),
        ContinuationError::Callback(_) => None,
    };
    let default = "a smaller pressure, a larger node budget (--max-nodes) or a looser tolerance \
                   (--tol)";
    convergence(e, what, inflated.as_deref().unwrap_or(default)).unwrap_or_else(|c| c)
}

/// The largest cell width of `chain` at the globals `g`, each cell's `|c_j − c_{j−1}|` over its
/// own mean length (`None` for no cells).
fn widest_cell(chain: &Chain, g: &[f64]) -> Option<f64> {
    let lref = chain.mean_length();
    (1..g.len() / 4)
        .map(|i| {
            let dc = WallGeometry::of(i, &g[4 * i..4 * i + 4]).dc;
            let own = chain.periodic_cell(i - 1).mean_length() / lref;
            dc[0].hypot(dc[1]) / own
        })
        .reduce(f64::max)
}

/// The end couple `λ` (the model's `M/(Ȳ L̄)`) at the other loads of `base`: the family of a
/// couple trace ([`super::trace`]).
pub(super) struct CoupleFamily {
    pub(super) base: ChainModel,
}

impl MultiFamily for CoupleFamily {
    type Problem = ChainModel;
    type Derivative = ChainDerivative;
    fn problem(&self, lambda: f64) -> ChainModel {
        let mut loads = self.base.loads.clone();
        loads.couple = lambda;
        self.base.with_loads(loads)
    }
    fn derivative(&self, lambda: f64) -> ChainDerivative {
        ChainDerivative {
            model: self.problem(lambda),
            datum: ChainDatum::Couple,
            direction: vec![],
        }
    }
    fn admissible(&self, _lambda: f64, sol: &MultiSolution) -> bool {
        admissible(&self.base, sol)
    }
}

/// Solve a chain at each of the uniform pressures `pressures` (Pa, non-decreasing) with the
/// end loads and gravity of `loads` (its `pressures` ignored), following one continuation path
/// in pressure; `on_row` receives each state (or its own failure: end loads beyond a fold at
/// one pressure do not end the sweep) and may stop the sweep by returning an error.
pub fn sweep_chain(
    chain: &Chain,
    pressures: &[f64],
    loads: &ChainLoad,
    opts: &SolveOptions,
    mut on_row: impl FnMut(Result<ChainEquilibrium, Error>) -> Result<(), Error>,
) -> Result<(), Error> {
    chain.validate()?;
    opts.validate()?;
    let n = chain.len();
    for &p in pressures {
        ChainLoad {
            pressures: vec![p; n],
            ..loads.clone()
        }
        .validate(n)?;
    }
    if pressures.windows(2).any(|w| w[1] < w[0]) {
        return Err(InputError::Config("sweep pressures must be non-decreasing".into()).into());
    }
    let template = chain_model(
        chain,
        &ChainLoad {
            pressures: vec![0.0; n],
            ..loads.clone()
        },
    )?;
    let base = with(&template, vec![0.0; n], [0.0; 5]);
    let lref = chain.mean_length();
    let yref = chain.mean_stretching_modulus();
    let targets: Vec<f64> = pressures.iter().map(|p| p * lref / yref).collect();
    let family = PressureFamily {
        base: base.clone(),
        profile: vec![1.0; n],
    };
    let loaded = end_loads(&template).iter().any(|v| *v != 0.0);
    // One row's equilibrium from the chain's state at the pressure `p` (`at_tol`: already
    // solved to `tol`).
    let row = |p: f64,
               sol: &MultiSolution,
               lin: &MultiLinearization,
               at_tol: bool|
     -> Result<ChainEquilibrium, Error> {
        let at = family.problem(p);
        let target = with(&template, vec![p; n], end_loads(&template));
        if loaded {
            let (s, l, warning) = apply_loads(&at, &target, sol, None, opts, false)?;
            let (s, l) = finish(&target, s, l, opts, n)?;
            let mut eq = evaluate_owned(chain, &target, &s, l, opts)?;
            eq.warnings.extend(warning);
            Ok(eq)
        } else if at_tol || opts.tol >= PATH_TOL {
            evaluate(chain, &at, sol, lin.stages(), opts)
        } else {
            to_tol(&at, sol.clone(), lin, opts, n)
                .and_then(|(s, l)| evaluate_owned(chain, &at, &s, l, opts))
        }
    };
    let zeros = targets.iter().take_while(|p| **p == 0.0).count();
    // The flaccid chain, and the rows at zero pressure from it.
    let flaccid_start =
        |on_row: &mut dyn FnMut(Result<ChainEquilibrium, Error>) -> Result<(), Error>| {
            let (start, start_lin) = flaccid(chain, &base, opts)?;
            for _ in 0..zeros {
                on_row(row(0.0, &start, &start_lin, false))?;
            }
            Ok::<_, Error>((start, start_lin))
        };
    let failed = |e| pressure_failure(chain, e, "pressure 𝒫");
    if let Some(one) = periodic_chain(chain) {
        if zeros > 0 {
            flaccid_start(&mut on_row)?;
        }
        if zeros == targets.len() {
            return Ok(());
        }
        // A uniform chain: the periodic cell's path (a chain of one cell), each row the chain
        // solved from the cell's state there copied along it (`from_periodic_cell`); a row
        // where that fails is solved from the flaccid chain (`solve_chain`).
        let one_base = chain_model(&one, &ChainLoad::uniform(1, 0.0))?;
        let one_family = PressureFamily {
            base: one_base.clone(),
            profile: vec![1.0],
        };
        let (start, start_lin) = flaccid(&one, &one_base, opts)?;
        return multi_continuation(
            &one_family,
            start,
            Some(start_lin),
            0.0,
            &targets[zeros..],
            &pressure_options(opts, 1),
            |idx, p, cell, cell_lin| {
                let at = family.problem(p);
                let cell_at_tol = if opts.tol < PATH_TOL {
                    to_tol(&one_family.problem(p), cell.clone(), cell_lin, opts, 1)
                        .ok()
                        .map(|(s, _)| s)
                } else {
                    Some(cell.clone())
                };
                let copied = cell_at_tol.and_then(|c| from_copies(&at, &c, opts));
                match copied {
                    Some((sol, lin)) => on_row(row(p, &sol, &lin, true)),
                    None => {
                        let load = ChainLoad {
                            pressures: vec![pressures[zeros + idx]; n],
                            ..loads.clone()
                        };
                        on_row(solved(chain, &load, opts, ChainStart::Auto, false))
                    }
                }
            },
        )
        .map(|_| ())
        .map_err(failed);
    }
    let (start, start_lin) = flaccid_start(&mut on_row)?;
    if zeros == targets.len() {
        return Ok(());
    }
    multi_continuation(
        &family,
        start,
        Some(start_lin),
        0.0,
        &targets[zeros..],
        &pressure_options(opts, chain.len()),
        |_, p, sol, lin| on_row(row(p, sol, lin, false)),
    )
    .map(|_| ())
    .map_err(failed)
}

/// Exact derivatives of a chain's whole-chain outputs with respect to one load, in model units
/// (lengths over `L̄`, forces over `Ȳ`; the load as in [`ChainModel`]'s loads).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainSensitivity {
    /// `dβ/dq`.
    pub rotation: f64,
    /// `d(total area)/dq` (area over `L̄²`).
    pub area: f64,
    /// `d(tip x, tip z)/dq`.
    pub tip: [f64; 2],
}

impl ChainEquilibrium {
    /// The exact derivatives of the whole-chain outputs with respect to `datum` at this
    /// state (one factorization of the reported solution's Newton matrix, one solve): for
    /// [`ChainDatum::Pressure`] all cells' pressures together (`dP_j/dq = 1`).
    pub fn sensitivity(&self, datum: ChainDatum) -> Result<ChainSensitivity, Error> {
        if self.sixth_order {
            self.sensitivity_of::<Mirk6>(datum)
        } else {
            self.sensitivity_of::<Lobatto4>(datum)
        }
    }

    /// [`Self::sensitivity`] of the solution of the scheme `S` (the one it was solved with).
    fn sensitivity_of<S: Scheme>(&self, datum: ChainDatum) -> Result<ChainSensitivity, Error> {
        let model = &self.model;
        let sol = &self.solution;
        let mut lin = MultiLinearization::<S>::new(model, sol)
            .map_err(|cause| single_failure("sensitivity", cause, "the state is singular"))?;
        let direction = match datum {
            ChainDatum::Pressure => vec![1.0; model.cells()],
            _ => vec![0.0; 5],
        };
        let d = ChainDerivative {
            model: model.clone(),
            datum,
            direction,
        };
        let data = solution_data(model, &mut lin);
        let (ds, dstages) = lin
            .sensitivity_with_stages(model, &d)
            .map_err(|cause| single_failure("sensitivity", cause, "the state is singular"))?;
        let (_, rates) = cell_areas(model, sol, &data, Some((&ds, &dstages)));
        let n = model.cells();
        Ok(ChainSensitivity {
            rotation: -ds.globals[4 * n + 2],
            area: rates.iter().sum(),
            // The tip c_N = Σ Δc_i.
            tip: wall_centres(&ds.globals)[n],
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::chain::{Gravity, SharedWalls};
    use crate::walls::Cell;

    fn start(chain: &Chain, p: f64) -> Option<(MultiSolution, MultiLinearization)> {
        let load = ChainLoad::uniform(chain.len(), p);
        let target = chain_model(chain, &load).unwrap();
        let pressurized = with(&target, target.loads.pressures.clone(), [0.0; 5]);
        from_periodic_cell(chain, &load, &pressurized, &SolveOptions::default())
    }

    /// A double-walled chain's periodic cell is exactly each of its cells: the copies of its
    /// state are the chain's solution (Newton moves no lateral wall by more than its own
    /// convergence), and the cells are turned by the periodic cell's `2φ` one after another.
    #[test]
    fn the_copied_periodic_cell_solves_a_double_walled_chain() {
        let cell = Cell::symmetric(0.5, 1e-4, 0.6).unwrap();
        let asym = Cell {
            bottom: crate::walls::SurfaceWall {
                thickness: 1.3 * cell.bottom.thickness,
                ..cell.bottom
            },
            ..cell
        };
        let chain = Chain::uniform(&asym, 5, SharedWalls::Double, Natural::Flaccid).unwrap();
        let p = asym.pressure_from_hat(0.05);
        let one = periodic_chain(&chain).unwrap();
        assert_eq!(one.walls, vec![chain.walls[0]; 2]);
        let (_, cell_state, _, _) = loaded_chain(
            &one,
            &ChainLoad::uniform(1, p),
            &SolveOptions::default(),
            ChainStart::Flaccid,
            false,
        )
        .unwrap();
        let guess = tiled_chain(&cell_state, 5);
        let (sol, _) = start(&chain, p).expect("the periodic start succeeds");
        let phi1 = cell_state.globals[6];
        assert!(phi1.abs() > 1e-3, "the asymmetric cell bends: φ₁ = {phi1}");
        for i in 1..=5 {
            let (g, s) = (
                &guess.globals[4 * i..4 * i + 4],
                &sol.globals[4 * i..4 * i + 4],
            );
            assert!((g[2] - i as f64 * phi1).abs() < 1e-14);
            for (a, b) in g.iter().zip(s) {
                assert!((a - b).abs() < 1e-9, "wall {i}: {g:?} against {s:?}");
            }
        }
    }

    #[test]
    fn a_couple_path_past_a_singular_point_is_said() {
        // A single-walled 3-cell chain with straight natural walls (from a census draw): its
        // branch folds at μ̂ = −8.262e-4 (`turgor trace`); the continuation in the couple
        // reaches −8e-4 on the branch, and jumps to −1.5e-3 past the fold, where the
        // Newton matrix's determinant has the other sign.
        let cell = Cell::symmetric(0.78618, 1.16094e-5, 0.526918).unwrap();
        let chain = Chain::uniform(&cell, 3, SharedWalls::Single, Natural::Straight).unwrap();
        let at = |mu: f64| {
            let load = ChainLoad {
                couple: mu * cell.moment_scale(),
                ..ChainLoad::uniform(3, 0.000175659)
            };
            solve_chain(&chain, &load, &SolveOptions::default()).unwrap()
        };
        let said = |eq: &ChainEquilibrium| eq.warnings.iter().any(|w| w.contains("singular point"));
        let (before, past) = (at(-8e-4), at(-1.5e-3));
        assert!(!said(&before), "{:?}", before.warnings);
        assert!(said(&past), "{:?}", past.warnings);
        assert!((past.rotation + 4.4567).abs() < 1e-3, "{}", past.rotation);
    }

    /// A couple past the branch's fold (a census draw, a thin-walled single cell): the continuation
    /// in the end loads fails at τ ≈ 0.6706, and the error locates the fold there. The
    /// couple at that fold is the one `trace_couple` finds along the couple's own branch (a
    /// different parametrization: the couple as the arclength family's load, its fold on the
    /// bisected meshes); they agree to 1.5e-7 relative (the discretization error of the path's
    /// meshes at `tol` 1e-4), asserted to 1e-6.
    #[test]
    fn a_load_path_that_folds_says_where() {
        let cell = Cell::symmetric(0.460343, 4.33002e-07, 0.702166).unwrap();
        let chain = Chain::uniform(&cell, 1, SharedWalls::Single, Natural::Flaccid).unwrap();
        let mu = 0.001467018;
        let load = ChainLoad {
            couple: mu * cell.moment_scale(),
            ..ChainLoad::uniform(1, 0.00184498)
        };
        let solve = SolveOptions::default();
        let Err(Error::Convergence(c)) = solve_chain(&chain, &load, &solve) else {
            panic!("the couple lies past the fold");
        };
        let tau = c.fold.expect("the fold is located");
        assert!((0.6706..0.6707).contains(&tau), "{tau}");
        assert!(c.reached <= tau, "{} > {tau}", c.reached);
        assert!(
            c.suggestion.contains("folds (snap-through)"),
            "{}",
            c.suggestion
        );
        let opts = crate::folds::TraceOptions {
            vary: crate::folds::Vary::Moment,
            direction: 1.0,
            range: (-1.0, 1.0),
            max_points: 400,
            max_folds: Some(1),
            solve,
        };
        let unloaded = ChainLoad::uniform(1, 0.00184498);
        let tr =
            super::super::trace::trace_couple(&chain, &unloaded, &opts, |_, _| Ok(())).unwrap();
        let traced = tr.folds[0].couple_hat;
        assert!(
            (tau * mu - traced).abs() < 1e-6 * traced,
            "τ μ̂ = {:.10e}, traced {traced:.10e}",
            tau * mu
        );
        let said = format!("μ̂ = M/(Ȳ L_L) = {:.6e}", tau * mu);
        assert!(
            c.suggestion.contains(&said),
            "{} lacks {said}",
            c.suggestion
        );
    }

    /// A uniform double-walled chain meets a branch point near its fold (its cells are
    /// copies): 4 cells at 𝒫 = 1e-3 under μ̂ = 0.05. The couple's own trace folds at
    /// μ̂ = 7.7175e-3 (`turgor trace --cells 4`); the path in `τ` passes a branch point
    /// between μ̂ = 7.61e-3 and 7.71e-3 and folds at 1.1868e-2, and the message says both.
    #[test]
    fn a_fold_past_a_branch_point_says_so() {
        let cell = Cell::symmetric(0.5, 1e-4, std::f64::consts::FRAC_PI_4).unwrap();
        let chain = Chain::uniform(&cell, 4, SharedWalls::Double, Natural::Flaccid).unwrap();
        let mu = 0.05;
        let load = ChainLoad {
            couple: mu * cell.moment_scale(),
            ..ChainLoad::uniform(4, 1e-3)
        };
        let Err(Error::Convergence(c)) = solve_chain(&chain, &load, &SolveOptions::default())
        else {
            panic!("the couple lies past the fold");
        };
        let tau = c.fold.expect("the fold is located");
        assert!(c.reached <= tau, "{} > {tau}", c.reached);
        assert!((tau * mu - 1.1868e-2).abs() < 1e-5, "{}", tau * mu);
        assert!(
            c.suggestion
                .contains("passed a branch point, between τ = 1.52"),
            "{}",
            c.suggestion
        );
    }

    /// A chain longer than [`FOLD_SEARCH_CELLS`] has its fold looked for from the last state
    /// its continuation reached. A uniform double-walled chain under an end couple is its
    /// cells' copies, each under that couple, so it folds where one cell does: 9 cells of
    /// ℬ = 2.36e-6 at 𝒫 = 0.0599 under μ̂ = 0.04 fold at the τ of the one-cell chain, whose
    /// fold is searched for from its unloaded state (the two agree to 6.9e-10 relative, asserted
    /// to 1e-6: the two searches' meshes and paths differ).
    #[test]
    fn a_long_chain_finds_its_fold_from_where_it_stopped() {
        let cell = Cell::symmetric(0.5, 2.36e-6, std::f64::consts::FRAC_PI_4).unwrap();
        let fold = |n: usize| {
            let chain = Chain::uniform(&cell, n, SharedWalls::Double, Natural::Flaccid).unwrap();
            let load = ChainLoad {
                couple: 0.04 * cell.moment_scale(),
                ..ChainLoad::uniform(n, cell.pressure_from_hat(0.0599))
            };
            let Err(Error::Convergence(c)) = solve_chain(&chain, &load, &SolveOptions::default())
            else {
                panic!("the couple lies past the fold");
            };
            assert!(c.reached <= c.fold.unwrap(), "{c:?}");
            c.fold.expect("the fold is located")
        };
        let n = FOLD_SEARCH_CELLS + 1;
        let (one, long) = (fold(1), fold(n));
        assert!(
            (long - one).abs() < 1e-6 * one,
            "{n} cells: τ = {long}, one cell: {one}"
        );
    }

    /// A floppy chain's log-started path does not jump its fold: 12 double-walled cells with
    /// ℬ = 1e-7 at 𝒫 = 1e-4 fold under gravity at 𝒢 = 9.877e-3. Under 𝒢 = 0.0099 the linear
    /// steps alone reach that fold; under 𝒢 = 0.3 they fail at once, and a path in steps of
    /// ln τ all the way jumped it (returning the snapped-through chain, no warning); past
    /// τ = 1e-3 it now goes on by pseudo-arclength. Both stop at the same fold in 𝒢 (1.3e-7
    /// relative apart, asserted to 1e-5: two paths on their own meshes).
    #[test]
    fn a_floppy_chain_stops_at_its_fold_under_gravity() {
        let cell = Cell::symmetric(0.5, 1e-7, std::f64::consts::FRAC_PI_4).unwrap();
        let n = 12;
        let chain = Chain::uniform(&cell, n, SharedWalls::Double, Natural::Flaccid).unwrap();
        let fold = |g_hat: f64| {
            let load = ChainLoad {
                gravity: Gravity {
                    acceleration: 1.0,
                    content_density: g_hat * cell.mean_stretching_modulus()
                        / cell.mean_length().powi(2),
                    wall_density: 0.0,
                },
                ..ChainLoad::uniform(n, cell.pressure_from_hat(1e-4))
            };
            let Err(Error::Convergence(c)) = solve_chain(&chain, &load, &SolveOptions::default())
            else {
                panic!("𝒢 = {g_hat} lies past the fold");
            };
            g_hat * c.fold.expect("the fold is located")
        };
        let (near, far) = (fold(0.0099), fold(0.3));
        assert!((9.87e-3..9.885e-3).contains(&near), "{near}");
        assert!(
            (far - near).abs() < 1e-5 * near,
            "𝒢 at the fold: {far} against {near}"
        );
    }

    /// A pair of folds close together: 4 single-walled cells, ℬ = 4.5e-7 at 𝒫 = 8.0e-6, under
    /// a couple and gravity (μ̂ = 3.3e-4, 𝒢 = 0.157), fold at τ = 0.0447402 and back at
    /// 0.0446742, then go on to τ = 1 (a small snap-through). The linear steps fail at the
    /// first fold, and the fold search from the unloaded chain jumps the pair; the arclength
    /// from where they failed, on meshes adapted to `tol`, stops at it. The same fold in
    /// 𝒢 from the loads asked and from 4.5 % of them (two paths, their own steps); just
    /// below it the chain solves. (The scipy peer, ramping the loads together, solves at
    /// 0.99 of the fold's loads to 4.6e-10, and its natural steps jump the pair too.)
    #[test]
    fn a_pair_of_folds_close_together_stops_the_loads_at_the_first() {
        let cell = Cell::symmetric(0.571628, 4.50823e-7, 0.71152).unwrap();
        let chain = Chain::uniform(&cell, 4, SharedWalls::Single, Natural::Flaccid).unwrap();
        let (mu_hat, g_hat) = (3.30132e-4, 0.156737);
        let load = |scale: f64| ChainLoad {
            couple: scale * mu_hat * cell.moment_scale(),
            gravity: Gravity {
                acceleration: 1.0,
                content_density: scale * g_hat * cell.mean_stretching_modulus()
                    / cell.mean_length().powi(2),
                wall_density: 0.0,
            },
            ..ChainLoad::uniform(4, cell.pressure_from_hat(8.04595e-6))
        };
        let opts = SolveOptions::default();
        let fold = |scale: f64| {
            let Err(Error::Convergence(c)) = solve_chain(&chain, &load(scale), &opts) else {
                panic!("{scale} of the loads lies past the fold");
            };
            scale * c.fold.expect("the fold is located")
        };
        let (asked, near) = (fold(1.0), fold(0.045));
        assert!((0.04474..0.044741).contains(&asked), "{asked}");
        assert!(
            (near - asked).abs() < 1e-5 * asked,
            "{near} against {asked}"
        );
        assert!(solve_chain(&chain, &load(0.0447), &opts).is_ok());
    }

    /// The fold message gives a branch point's ends with digits enough to tell them apart,
    /// and says where branch points were not looked for.
    #[test]
    fn the_fold_message_tells_the_branch_points_ends_apart() {
        let cell = Cell::symmetric(0.5, 1e-4, std::f64::consts::FRAC_PI_4).unwrap();
        let chain = Chain::uniform(&cell, 2, SharedWalls::Double, Natural::Flaccid).unwrap();
        let load = ChainLoad {
            couple: 0.04 * cell.moment_scale(),
            ..ChainLoad::uniform(2, cell.pressure_from_hat(0.05))
        };
        let target = chain_model(&chain, &load).unwrap();
        let say = |branch_point, searched_from, signs_compared| {
            fold_suggestion(
                &target,
                &LoadFold {
                    fold: 0.754,
                    branch_point,
                    searched_from,
                    signs_compared,
                    jumped_to: None,
                },
            )
        };
        let close = say(Some((0.75393967, 0.75394099)), 0.0, true);
        assert!(
            close.contains("between τ = 7.5393967e-1 and 7.5394099e-1"),
            "{close}"
        );
        assert!(!close.contains("not looked for"), "{close}");
        let wide = say(Some((0.0, 0.7539)), 0.7539, true);
        assert!(
            wide.contains("between τ = 0.0000e0 and 7.5390e-1"),
            "{wide}"
        );
        let same = say(Some((0.75, 0.75)), 0.0, true);
        assert!(
            same.contains("between τ = 7.5000000000e-1 and 7.5000000000e-1"),
            "{same}"
        );
        let unchecked = say(None, 0.7539, true);
        assert!(
            unchecked.contains(
                "branch points before τ = 7.5390e-1 were not looked for, only the determinant's \
                 signs there and at τ = 0 compared"
            ),
            "{unchecked}"
        );
        let uncompared = say(None, 0.7539, false);
        assert!(
            uncompared.contains("branch points before τ = 7.5390e-1 were not looked for)"),
            "{uncompared}"
        );
    }

    /// The periodic start is taken for single shared walls too (the §V device), and not for
    /// a chain that is not uniform: other cells, other pressures, or one cell.
    #[test]
    fn the_periodic_start_is_taken_for_uniform_chains_only() {
        let device = crate::paper::actuator_cell(0.8e6);
        let chain = Chain::uniform(&device, 4, SharedWalls::Single, Natural::Flaccid).unwrap();
        let one = periodic_chain(&chain).unwrap();
        assert_eq!(one.walls[0].thickness, 0.5 * chain.walls[1].thickness);
        assert!(start(&chain, 8e3).is_some());
        let mut other = chain.clone();
        other.cells[2].top.thickness *= 1.1;
        assert!(periodic_chain(&other).is_none());
        let mut load = ChainLoad::uniform(4, 8e3);
        load.pressures[3] = 7e3;
        let target = chain_model(&chain, &load).unwrap();
        let pressurized = with(&target, target.loads.pressures.clone(), [0.0; 5]);
        assert!(
            from_periodic_cell(&chain, &load, &pressurized, &SolveOptions::default()).is_none()
        );
        let single = Chain::uniform(&device, 1, SharedWalls::Single, Natural::Flaccid).unwrap();
        assert!(periodic_chain(&single).is_none());
    }

    #[test]
    fn a_cell_is_inflated_relative_to_its_own_length() {
        // Two cells, the second ten times as long: 6 L̄ wide is inflated for the first (its
        // mean length is L̄), 30 L̄ wide is not for the second (3 of its own lengths).
        let cell = Cell::symmetric(0.5, 1e-4, std::f64::consts::FRAC_PI_4).unwrap();
        let mut chain = Chain::uniform(&cell, 2, SharedWalls::Double, Natural::Flaccid).unwrap();
        chain.cells[1].top.length *= 10.0;
        chain.cells[1].bottom.length *= 10.0;
        // Globals per wall [Δc_x, Δc_z, φ, t] (wall 0: the clamp's reaction and t₀).
        let mut g = vec![0.0; 12];
        g[4] = 6.0;
        g[8] = 30.0;
        assert_eq!(widest_cell(&chain, &g), Some(6.0));
        g[4] = 1.0;
        assert_eq!(widest_cell(&chain, &g), Some(3.0));
    }
}
