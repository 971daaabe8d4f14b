//! Pseudo-arclength continuation: following a [`Family`] through limit points (folds) in `λ`.
//!
//! Natural-parameter continuation ([`continuation`](mod@crate::continuation)) steps in `λ`
//! and must stop at a fold, where the branch turns back and the Newton matrix at fixed `λ`
//! is singular. Here the branch is parametrized by its pseudo-arclength `σ` instead, with
//! `λ` one more unknown.
//!
//! # The augmented two-point problem
//!
//! From a converged point `(y₀, p₀, λ₀)` with unit tangent `(ẏ₀, ṗ₀, λ̇₀)`, a step of length
//! `Δσ` solves AUTO's integral pseudo-arclength condition together with the family's problem,
//! written as one two-point BVP of the same kind (so that the almost-block-diagonal Newton
//! matrix, its O(N) factorization and the residual-controlled mesh refinement of
//! [`crate::solver`] solve it unchanged; no dense bordered solve is needed):
//!
//! ```text
//!     y' = f(s, y, p; λ)                               (the family's n states)
//!     ξ' = Σ_c w_c (y_c(s) − y₀_c(s)) ẏ₀_c(s)          (one extra state)
//!     unknown parameters (p, λ)                         (λ is the extra one)
//!     g_a(y(a), p; λ) = 0,   ξ(a) = 0                   (n_left + 1 rows at a)
//!     g_b(y(b), p; λ) = 0,
//!     ξ(b)/(b − a) + Σ_j w_j (p_j − p₀_j) ṗ₀_j + w_λ (λ − λ₀) λ̇₀ − Δσ = 0
//! ```
//!
//! `y₀(s)` and `ẏ₀(s)` are the cubic Hermite interpolants of the previous point and of its
//! tangent on the previous mesh (the tangent's node slopes are `f_y ẏ + f_p ṗ + f_λ λ̇`, so
//! `ẏ₀(s)` is exactly the derivative along the branch of the interpolant `y₀(s)`). The
//! weights are `w_c = w_j = 1` for states and parameters and `w_λ` =
//! [`ArclengthOptions::lambda_weight`]: the inner product of the continuation is
//!
//! ```text
//!     ⟨u, v⟩ = 1/(b − a) ∫ Σ_c u_c v_c ds + Σ_j u_p,j v_p,j + w_λ u_λ v_λ ,
//! ```
//!
//! with the integral taken by the collocation's own quadrature (Simpson's rule on the
//! Lobatto IIIA midpoint stage), so that the discrete condition above is exactly
//! `⟨Z − Z₀, Ż₀⟩ = Δσ`. The columns of `λ` in the Newton matrix are `∂f/∂λ`, `∂g_a/∂λ`,
//! `∂g_b/∂λ` from [`Family::derivative`]. The meshes only grow (refinement inserts nodes),
//! so every interval of a new mesh lies in one interval of the old one and `ξ'` is smooth on
//! it.
//!
//! # The tangent
//!
//! At a converged point of the augmented problem, only its last boundary row depends on `Δσ`
//! (`∂/∂Δσ = −1`), so the exact derivative of the discrete solution along the branch is
//! one solve with the factored augmented Newton matrix ([`Linearization::sensitivity`] with
//! the datum `Δσ`). The augmented matrix is nonsingular at a simple fold (the fixed-`λ`
//! matrix has a one-dimensional kernel there, which the `λ` column and the arclength row
//! border), so the tangent is well defined through the fold. It satisfies
//! `⟨Ż, Ż₀⟩ = 1 > 0`, i.e. it is already oriented along the previous tangent; it is then
//! normalized, `⟨Ż, Ż⟩ = 1`. The first tangent, at the start, is the fixed-`λ` sensitivity
//! `(dZ/dλ, 1)` normalized, with the sign of `λ̇` given by the caller's `direction`.
//! The predictor of the next step is `Z + Δσ Ż` (with `ξ` its integral).
//!
//! # Steps
//!
//! As [`crate::continuation::follow`]: a step whose Newton iterations exceed
//! [`ArclengthOptions::max_newton_per_step`], that fails, that converges to an inadmissible
//! state ([`Family::admissible`]) or whose path defect exceeds
//! [`ArclengthOptions::max_path_defect`] (the change `ΔZ`, `λ` included, against the
//! trapezoid rule on the unit tangents at both ends, `‖ΔZ − Δσ (Ż₀ + Ż₁)/2‖ ≤ 0.5 ‖ΔZ‖`: a
//! jump to another branch) is retried 4× shorter; steps that took at most 3 Newton iterations
//! double (up to [`ArclengthOptions::max_step`]), those that took 7 or more halve. At
//! [`ArclengthOptions::min_step`] the trace stops with [`ArclengthError::Stalled`], saying
//! the `λ` and arclength reached and handing back the branch traced so far.
//!
//! # Folds
//!
//! A fold is detected by a sign change of `λ̇` between consecutive points. It is located by
//! the Illinois variant of regula falsi on `λ̇(Δσ) = 0`, each evaluation re-solving the
//! augmented problem from the point before the fold with a shorter `Δσ` (the base point, and
//! so the augmented problem, stays the same: `λ̇(Δσ)` is a smooth function, linear near the
//! fold, and the iteration converges superlinearly), until `|λ̇| ≤`
//! [`ArclengthOptions::fold_tol`]. Since `λ − λ_f ≈ ½ λ̈ (σ − σ_f)²`, `λ` at the located
//! point is within `λ̇² / (2|λ̈|)` of the discrete problem's fold: to round-off. The fold
//! point is inserted into [`Branch::points`] (flagged [`BranchPoint::is_fold`]) before the
//! point past it. If a re-solve of the location fails, the step across the fold is retried
//! 4× shorter (a tighter bracket); at [`ArclengthOptions::min_step`] the trace stops with
//! [`ArclengthError::FoldLocation`]. Two folds within one step would go unnoticed (`λ̇` would change sign
//! twice): [`ArclengthOptions::max_step`] bounds the step. The Newton matrix of the family's
//! own problem at fixed `λ` is singular at a fold, so [`Linearization::new`] at a fold point
//! is (nearly) singular; the point is otherwise an ordinary converged solution.
//!
//! # Bounds and stops
//!
//! The trace stops when `λ` leaves [`ArclengthOptions::lambda_bounds`] (landing exactly on
//! the bound with a fixed-`λ` corrector from the tangent predictor when that converges
//! and passes the admissibility and path-defect checks, [`StopReason::LambdaBound`]; else
//! the last point inside stays the last). A step across a fold leaves the bounds if its end
//! or the located fold is outside. If the fold is outside, the trace lands from the point
//! before the fold (the bound is crossed on that side); if only the end is, the fold is
//! kept and the trace lands from the end, backwards along its tangent. The trace also stops
//! after
//! [`ArclengthOptions::max_points`] points, after [`ArclengthOptions::max_folds`] folds (with
//! the point past the last one), at [`ArclengthOptions::stop_after_arclength`] (the last step
//! is shortened to land on it), or when the callback returns [`ControlFlow::Break`].
//!
//! Mesh refinement only inserts nodes, so a point's mesh is the union of the meshes the
//! branch needed up to it (as in [`continuation`](mod@crate::continuation)); a long trace
//! through regions needing fine meshes carries them on.
//!
//! # Stability
//!
//! [`unstable_directions`] counts unstable directions along a branch of a gradient system
//! under load control, `Π(z; λ) = U(z) − λ D(z)` (equilibria `∇U = λ ∇D`), from a known
//! index at the start and the conjugate `D` at the points (Maddocks 1987, "Stability and
//! folds", Arch. Rational Mech. Anal. 99). With `H` the Hessian of `Π`, `dD/dλ = ∇Dᵀ H⁻¹ ∇D`
//! along the branch, whose sign near a simple fold is that of the eigenvalue of `H` crossing
//! zero; along the arclength `Ḋ` keeps its sign through the fold while `λ̇` changes sign, so
//! at each fold the number of negative eigenvalues of `H` **increases by one if `Ḋ λ̇ > 0`
//! just before the fold and decreases by one if `Ḋ λ̇ < 0`**. Assumptions: all folds on the
//! path are simple (quadratic, `∇D` not orthogonal to the kernel), there are no branch points
//! (bifurcations) or other changes of stability on the traced path (eigenvalues crossing zero
//! at `dD/dλ` finite and away from folds would not be seen), the index at the start is known,
//! and `D` is the conjugate of `λ` in the same energy (sign convention `Π = U − λD`).
//!
//! # Other discretizations
//!
//! The stepping, fold location, bounds and bookkeeping ([`trace`]) are written once for any
//! [`ArcPath`]: a branch of discrete problems that can make a start point, take an augmented
//! step of given `Δσ` from a point (with the tangent at the new point), land on a given `λ`,
//! and measure a step's path defect. [`arclength`] traces a [`Family`] of two-point problems
//! ([`FamilyArc`]); a family of multi-segment problems needs only its own [`ArcPath`]: the
//! same augmented problem per segment (`ξ` one more state in each, continuous across the
//! segment junctions, `ξ = 0` at the first segment's start and the arclength row at the last
//! segment's end; `λ` one more global parameter), its tangent the `Δσ`-sensitivity of the
//! multi-segment linearization, and the path defect of [`crate::multiseg`]'s continuation
//! plus the `λ` term.

use std::cell::RefCell;
use std::ops::ControlFlow;

use crate::collocation::{hermite, stage_value};
use crate::continuation::{defect_ratio, path_defect_terms, Family, MAX_PATH_DEFECT};
use crate::error::BvpError;
use crate::problem::{BvpProblem, DataDerivative};
use crate::solver::{solve_linearized, Linearization, Sensitivity, Solution, SolverOptions};
use thiserror::Error;

/// Options of [`arclength`] / [`trace`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArclengthOptions {
    /// First step `Δσ`.
    pub initial_step: f64,
    /// Largest step.
    pub max_step: f64,
    /// Smallest step before giving up ([`ArclengthError::Stalled`]).
    pub min_step: f64,
    /// A step whose Newton iterations exceed this (per mesh) is retried shorter.
    pub max_newton_per_step: usize,
    /// Stop once the branch has this many points (start, fold and landed points included;
    /// a fold and the point past it are added together, so one more may be reached).
    pub max_points: usize,
    /// Stop when `λ` leaves `[lo, hi]` (landing on the bound if possible).
    pub lambda_bounds: (f64, f64),
    /// Stop after this many folds (with the point past the last one).
    pub max_folds: Option<usize>,
    /// Stop at this arclength from the start (the last step lands on it).
    pub stop_after_arclength: f64,
    /// Largest accepted path defect of a step ([`MAX_PATH_DEFECT`] by default;
    /// `f64::INFINITY` turns the check off).
    pub max_path_defect: f64,
    /// Options of each corrector solve (its `max_newton_iterations` is replaced by
    /// `max_newton_per_step` in the steps; the start is solved with these options as given).
    pub solver: SolverOptions,
    /// The weight `w_λ` of `λ` in the continuation's inner product (module documentation).
    pub lambda_weight: f64,
    /// A fold is located when `|λ̇|` at the located point is at most this.
    pub fold_tol: f64,
}

impl Default for ArclengthOptions {
    fn default() -> Self {
        Self {
            initial_step: 0.1,
            max_step: 1.0,
            min_step: 1e-6,
            max_newton_per_step: 12,
            max_points: 1000,
            lambda_bounds: (f64::NEG_INFINITY, f64::INFINITY),
            max_folds: None,
            stop_after_arclength: f64::INFINITY,
            max_path_defect: MAX_PATH_DEFECT,
            solver: SolverOptions::default(),
            lambda_weight: 1.0,
            fold_tol: 1e-9,
        }
    }
}

/// One point of a traced branch.
#[derive(Debug, Clone, PartialEq)]
pub struct BranchPoint<S = Solution, T = Sensitivity> {
    /// `λ` (exactly the value the solution was solved with).
    pub lambda: f64,
    /// Pseudo-arclength from the start.
    pub arclength: f64,
    /// A converged solution of the family's problem at `lambda` (states and parameters of
    /// the family's problem only: without the continuation's `ξ` and `λ`).
    pub solution: S,
    /// `λ̇ = dλ/dσ`.
    pub dlambda_dsigma: f64,
    /// The unit tangent's state and parameter part, `(dy/dσ, dp/dσ)`, on the solution's mesh.
    pub tangent: T,
    /// Whether this is a located fold.
    pub is_fold: bool,
}

/// Which way a branch turns at a fold.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FoldKind {
    /// `λ` has a local maximum (`λ̇` changes from positive to negative).
    Maximum,
    /// `λ` has a local minimum.
    Minimum,
}

/// A located limit point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fold {
    /// `λ` at the fold.
    pub lambda: f64,
    /// Its arclength.
    pub arclength: f64,
    /// Its index in [`Branch::points`].
    pub point_index: usize,
    /// Maximum or minimum of `λ`.
    pub kind: FoldKind,
    /// `λ̇` at the located point (the location's residual).
    pub dlambda_dsigma: f64,
    /// Augmented solves spent locating it.
    pub iterations: usize,
}

/// Why a trace ended normally.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StopReason {
    /// [`ArclengthOptions::max_points`] reached.
    MaxPoints,
    /// `λ` left [`ArclengthOptions::lambda_bounds`] at `bound`; `landed`: the last point is
    /// at `λ = bound` exactly (else it is the last point inside).
    LambdaBound { bound: f64, landed: bool },
    /// [`ArclengthOptions::max_folds`] reached.
    MaxFolds,
    /// [`ArclengthOptions::stop_after_arclength`] reached.
    Arclength,
    /// The callback returned [`ControlFlow::Break`].
    Callback,
}

/// A traced branch.
#[derive(Debug, Clone, PartialEq)]
pub struct Branch<S = Solution, T = Sensitivity> {
    /// The points in order of arclength, located folds included.
    pub points: Vec<BranchPoint<S, T>>,
    /// The located folds, in order.
    pub folds: Vec<Fold>,
    /// Why the trace ended.
    pub stop: StopReason,
}

/// Why a trace failed.
#[derive(Debug, Error)]
pub enum ArclengthError<S: std::fmt::Debug = Solution, T: std::fmt::Debug = Sensitivity> {
    /// Inconsistent arguments or options.
    #[error("invalid arclength continuation input: {0}")]
    Invalid(String),
    /// The start did not converge or its tangent could not be made.
    #[error("arclength continuation could not start: {0}")]
    Start(BvpError),
    /// The step fell to the minimum without an accepted point.
    #[error(
        "arclength continuation stalled at λ = {lambda:.9e}, arclength {arclength:.6e} \
         (step {step:.3e} at the minimum step): {cause}"
    )]
    Stalled {
        /// `λ` of the last accepted point.
        lambda: f64,
        /// Its arclength.
        arclength: f64,
        /// The last step tried.
        step: f64,
        /// The last step's failure.
        cause: BvpError,
        /// The branch up to the last accepted point (stop reason: [`StopReason::MaxPoints`],
        /// meaningless).
        branch: Box<Branch<S, T>>,
    },
    /// A fold was detected but a re-solve locating it failed.
    #[error(
        "a fold after λ = {lambda:.9e}, arclength {arclength:.6e} could not be located: {cause}"
    )]
    FoldLocation {
        /// `λ` of the point before the fold.
        lambda: f64,
        /// Its arclength.
        arclength: f64,
        /// The failure.
        cause: BvpError,
        /// The branch up to the point before the fold.
        branch: Box<Branch<S, T>>,
    },
}

/// A point of a branch as [`trace`] works with it: `λ`, the state, the unit tangent
/// `(state part, λ̇)` and whatever the path keeps with them (e.g. a factored matrix).
pub struct ArcState<S, T, W> {
    /// `λ`.
    pub lambda: f64,
    /// The converged state of the problem at `λ`.
    pub state: S,
    /// The state part of the unit tangent.
    pub tangent: T,
    /// `λ̇`.
    pub dlambda: f64,
    /// The path's own data at this point.
    pub work: W,
}

/// The point type of a path.
pub type ArcPoint<Pa> =
    ArcState<<Pa as ArcPath>::State, <Pa as ArcPath>::Tangent, <Pa as ArcPath>::Work>;

/// The branch of a path.
pub type PathBranch<Pa> = Branch<<Pa as ArcPath>::State, <Pa as ArcPath>::Tangent>;
/// A point of the branch of a path.
pub type PathBranchPoint<Pa> = BranchPoint<<Pa as ArcPath>::State, <Pa as ArcPath>::Tangent>;
/// The error of a path's trace.
pub type PathError<Pa> = ArclengthError<<Pa as ArcPath>::State, <Pa as ArcPath>::Tangent>;

/// A branch of discrete problems as pseudo-arclength continuation walks it ([`trace`]). The
/// two-point implementation is that of [`arclength`]; the module documentation describes
/// what each step solves.
pub trait ArcPath {
    /// A converged discrete solution of the family's problem at one `λ`.
    type State: Clone + std::fmt::Debug;
    /// The state part of a unit tangent.
    type Tangent: Clone + std::fmt::Debug;
    /// Data kept with a point (tangent slopes, factored matrices…).
    type Work;
    /// The start point: `start` converged at `lambda`, with its unit tangent oriented so that
    /// `λ̇` has the sign of `direction`.
    fn start(
        &self,
        lambda: f64,
        start: Self::State,
        direction: f64,
        opts: &SolverOptions,
    ) -> Result<ArcPoint<Self>, BvpError>;
    /// The point at pseudo-arclength `ds` from `from` (the augmented problem solved from the
    /// predictor `from + ds · tangent`), with its unit tangent oriented along `from`'s.
    fn step(
        &self,
        from: &ArcPoint<Self>,
        ds: f64,
        opts: &SolverOptions,
    ) -> Result<ArcPoint<Self>, BvpError>;
    /// The point at `λ = lambda` near `from` (the problem at fixed `λ` solved from the
    /// tangent predictor; no fold between), with its unit tangent oriented as `from`'s, and
    /// its pseudo-arclength from `from`.
    fn land(
        &self,
        from: &ArcPoint<Self>,
        lambda: f64,
        opts: &SolverOptions,
    ) -> Result<(ArcPoint<Self>, f64), BvpError>;
    /// Whether a converged state belongs to the branch ([`Family::admissible`]).
    fn admissible(&self, lambda: f64, state: &Self::State) -> bool;
    /// The path defect of a step of arclength `ds` from `old` to `new` (module
    /// documentation); `None` if the states cannot be compared.
    fn path_defect(&self, old: &ArcPoint<Self>, new: &ArcPoint<Self>, ds: f64) -> Option<f64>;
    /// Newton iterations of the last solve of `state`.
    fn newton_iterations(&self, state: &Self::State) -> usize;
}

/// Augmented solves allowed to locate one fold.
const MAX_FOLD_ITERATIONS: usize = 40;

/// The fold iteration also stops when its bracket in `Δσ` is below this (relative).
const FOLD_SIGMA_TOL: f64 = 1e-13;

/// Collects the branch and calls the caller back.
struct Recorder<S, T, C> {
    branch: Branch<S, T>,
    on_point: C,
}

impl<S: Clone, T: Clone, C: FnMut(&BranchPoint<S, T>) -> ControlFlow<()>> Recorder<S, T, C> {
    /// Add a point; `false` if the callback asks to stop.
    fn push<W>(&mut self, pt: &ArcState<S, T, W>, arclength: f64, is_fold: bool) -> bool {
        let bp = BranchPoint {
            lambda: pt.lambda,
            arclength,
            solution: pt.state.clone(),
            dlambda_dsigma: pt.dlambda,
            tangent: pt.tangent.clone(),
            is_fold,
        };
        let flow = (self.on_point)(&bp);
        self.branch.points.push(bp);
        flow.is_continue()
    }
    fn finish(mut self, stop: StopReason) -> Branch<S, T> {
        self.branch.stop = stop;
        self.branch
    }
}

fn validate(opts: &ArclengthOptions, lambda0: f64, direction: f64) -> Result<(), String> {
    let (lo, hi) = opts.lambda_bounds;
    if !(direction.is_finite() && direction != 0.0) {
        return Err(format!("direction must be ±1 (nonzero), got {direction}"));
    }
    if !lambda0.is_finite() {
        return Err(format!("λ₀ = {lambda0} is not finite"));
    }
    if lo.is_nan() || hi.is_nan() || !(lo <= lambda0 && lambda0 <= hi) {
        return Err(format!(
            "λ₀ = {lambda0} is outside lambda_bounds [{lo}, {hi}]"
        ));
    }
    let steps_ok = opts.min_step > 0.0
        && opts.min_step <= opts.initial_step
        && opts.initial_step <= opts.max_step
        && opts.max_step.is_finite();
    if !steps_ok {
        return Err(format!(
            "steps must satisfy 0 < min_step ≤ initial_step ≤ max_step < ∞ (got {}, {}, {})",
            opts.min_step, opts.initial_step, opts.max_step
        ));
    }
    if !(opts.lambda_weight > 0.0 && opts.lambda_weight.is_finite()) {
        return Err(format!(
            "lambda_weight must be positive, got {}",
            opts.lambda_weight
        ));
    }
    if opts.stop_after_arclength.is_nan() || opts.stop_after_arclength <= 0.0 {
        return Err(format!(
            "stop_after_arclength must be positive, got {}",
            opts.stop_after_arclength
        ));
    }
    if opts.max_points == 0 {
        return Err("max_points must be at least 1".into());
    }
    if opts.max_newton_per_step == 0 {
        return Err("max_newton_per_step must be at least 1".into());
    }
    if opts.fold_tol.is_nan() || opts.fold_tol < 0.0 {
        return Err(format!(
            "fold_tol must be non-negative, got {}",
            opts.fold_tol
        ));
    }
    Ok(())
}

/// Locate a fold between `from` (`λ̇ = from.dlambda`) and the point at `ds` (`λ̇ = f_end`, of
/// the opposite sign): the Illinois iteration on `λ̇(Δσ) = 0` (module documentation).
/// Returns the located point, its `Δσ` from `from` and the solves spent.
fn locate_fold<Pa: ArcPath>(
    path: &Pa,
    from: &ArcPoint<Pa>,
    ds: f64,
    f_end: f64,
    fold_tol: f64,
    sopts: &SolverOptions,
) -> Result<(ArcPoint<Pa>, f64, usize), BvpError> {
    let (mut a, mut fa, mut b, mut fb) = (0.0, from.dlambda, ds, f_end);
    let mut side = 0i8;
    let mut best: Option<(ArcPoint<Pa>, f64)> = None;
    for it in 1..=MAX_FOLD_ITERATIONS {
        let mut c = (a * fb - b * fa) / (fb - fa);
        if !(c > a && c < b) {
            c = 0.5 * (a + b);
        }
        let pc = path.step(from, c, sopts)?;
        let fc = pc.dlambda;
        if fc.abs() <= fold_tol || (b - a) <= FOLD_SIGMA_TOL * (1.0 + ds.abs()) {
            return Ok((pc, c, it));
        }
        if fc * fb > 0.0 {
            b = c;
            fb = fc;
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        } else {
            a = c;
            fa = fc;
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        }
        let better = match &best {
            Some((p, _)) => fc.abs() < p.dlambda.abs(),
            None => true,
        };
        if better {
            best = Some((pc, c));
        }
    }
    match best {
        Some((pc, c)) => Ok((pc, c, MAX_FOLD_ITERATIONS)),
        None => Err(BvpError::Invalid("no fold iterations were made".into())),
    }
}

/// Land on `bound` from `from` (at arclength `sigma`) if the fixed-`λ` corrector converges to
/// an admissible state on the branch; the landed point and its arclength.
fn land_on<Pa: ArcPath>(
    path: &Pa,
    from: &ArcPoint<Pa>,
    sigma: f64,
    bound: f64,
    opts: &ArclengthOptions,
    sopts: &SolverOptions,
) -> Option<(ArcPoint<Pa>, f64)> {
    let (pt, ds) = path.land(from, bound, sopts).ok()?;
    if !path.admissible(bound, &pt.state) {
        return None;
    }
    match path.path_defect(from, &pt, ds) {
        Some(d) if d > opts.max_path_defect => None,
        _ => Some((pt, sigma + ds)),
    }
}

/// Trace any [`ArcPath`] from `(λ₀, start)`, first in the direction of `sign(direction)` in
/// `λ`, calling `on_point` with each point added to the branch (the start first). See the
/// module documentation.
pub fn trace<Pa: ArcPath>(
    path: &Pa,
    start: Pa::State,
    lambda0: f64,
    direction: f64,
    opts: &ArclengthOptions,
    on_point: impl FnMut(&PathBranchPoint<Pa>) -> ControlFlow<()>,
) -> Result<PathBranch<Pa>, PathError<Pa>> {
    validate(opts, lambda0, direction).map_err(ArclengthError::Invalid)?;
    let (lo, hi) = opts.lambda_bounds;
    let inside = |l: f64| (lo..=hi).contains(&l);
    let bound_of = |l: f64| if l > hi { hi } else { lo };
    let sopts = SolverOptions {
        max_newton_iterations: opts.max_newton_per_step,
        ..opts.solver
    };
    let mut cur = path
        .start(lambda0, start, direction, &opts.solver)
        .map_err(ArclengthError::Start)?;
    let mut rec = Recorder {
        branch: Branch {
            points: Vec::new(),
            folds: Vec::new(),
            stop: StopReason::MaxPoints,
        },
        on_point,
    };
    let mut sigma = 0.0;
    if !rec.push(&cur, sigma, false) {
        return Ok(rec.finish(StopReason::Callback));
    }
    // A start on a bound, heading out.
    if (lambda0 == hi && cur.dlambda > 0.0) || (lambda0 == lo && cur.dlambda < 0.0) {
        return Ok(rec.finish(StopReason::LambdaBound {
            bound: lambda0,
            landed: true,
        }));
    }
    let mut step = opts.initial_step;
    // Land on the bound from `$from` and stop (the last point inside stays the last if the
    // landing fails).
    macro_rules! land_and_stop {
        ($from:expr, $sigma:expr, $bound:expr) => {{
            let bound = $bound;
            let landed = match land_on(path, $from, $sigma, bound, opts, &sopts) {
                Some((pt, s)) => {
                    if !rec.push(&pt, s, false) {
                        return Ok(rec.finish(StopReason::Callback));
                    }
                    true
                }
                None => false,
            };
            return Ok(rec.finish(StopReason::LambdaBound { bound, landed }));
        }};
    }
    loop {
        if rec.branch.points.len() >= opts.max_points {
            return Ok(rec.finish(StopReason::MaxPoints));
        }
        let remaining = opts.stop_after_arclength - sigma;
        if remaining <= 0.0 {
            return Ok(rec.finish(StopReason::Arclength));
        }
        let ds = step.min(remaining);
        let attempt = path.step(&cur, ds, &sopts).and_then(|new| {
            if !path.admissible(new.lambda, &new.state) {
                return Err(BvpError::Inadmissible);
            }
            match path.path_defect(&cur, &new, ds) {
                Some(defect) if defect > opts.max_path_defect => {
                    Err(BvpError::PathDefect { defect })
                }
                _ => Ok(new),
            }
        });
        let new = match attempt {
            Ok(new) => new,
            Err(cause) => {
                if step <= opts.min_step {
                    return Err(ArclengthError::Stalled {
                        lambda: cur.lambda,
                        arclength: sigma,
                        step,
                        cause,
                        branch: Box::new(rec.finish(StopReason::MaxPoints)),
                    });
                }
                step = (step * 0.25).max(opts.min_step);
                continue;
            }
        };
        let iters = path.newton_iterations(&new.state);
        if iters <= 3 {
            step = (step * 2.0).min(opts.max_step);
        } else if iters >= 7 {
            step = (step * 0.5).max(opts.min_step);
        }
        let sigma_new = sigma + ds;
        if cur.dlambda * new.dlambda < 0.0 {
            let located = locate_fold(path, &cur, ds, new.dlambda, opts.fold_tol, &sopts);
            let (fold, dsf, iterations) = match located {
                Ok(v) => v,
                // A re-solve inside a long step across the fold failed: cross it again with
                // a shorter step (a tighter bracket, closer predictors).
                Err(_) if ds > opts.min_step => {
                    step = (ds * 0.25).max(opts.min_step);
                    continue;
                }
                Err(cause) => {
                    return Err(ArclengthError::FoldLocation {
                        lambda: cur.lambda,
                        arclength: sigma,
                        cause,
                        branch: Box::new(rec.finish(StopReason::MaxPoints)),
                    })
                }
            };
            if !inside(fold.lambda) {
                // The path leaves the bounds before the fold: land on the side of `cur`.
                land_and_stop!(&cur, sigma, bound_of(fold.lambda));
            }
            let sigma_fold = sigma + dsf;
            rec.branch.folds.push(Fold {
                lambda: fold.lambda,
                arclength: sigma_fold,
                point_index: rec.branch.points.len(),
                kind: if cur.dlambda > 0.0 {
                    FoldKind::Maximum
                } else {
                    FoldKind::Minimum
                },
                dlambda_dsigma: fold.dlambda,
                iterations,
            });
            if !rec.push(&fold, sigma_fold, true) {
                return Ok(rec.finish(StopReason::Callback));
            }
            if !inside(new.lambda) {
                // Past the fold and out: land from the far end, on its side of the fold.
                land_and_stop!(&new, sigma_new, bound_of(new.lambda));
            }
            if !rec.push(&new, sigma_new, false) {
                return Ok(rec.finish(StopReason::Callback));
            }
            cur = new;
            sigma = sigma_new;
            if opts.max_folds.is_some_and(|m| rec.branch.folds.len() >= m) {
                return Ok(rec.finish(StopReason::MaxFolds));
            }
        } else {
            if !inside(new.lambda) {
                land_and_stop!(&cur, sigma, bound_of(new.lambda));
            }
            if !rec.push(&new, sigma_new, false) {
                return Ok(rec.finish(StopReason::Callback));
            }
            cur = new;
            sigma = sigma_new;
        }
    }
}

// ---------------------------------------------------------------------------------------
// Two-point problems.

/// What the two-point path keeps with a point: the tangent's node slopes (for its Hermite
/// interpolant) and the factored augmented Newton matrix (for chord steps of the next step).
pub struct TwoPointWork {
    /// `dF/dσ` at the nodes, node-major (`n` per node).
    df: Vec<f64>,
    /// The augmented linearization at the point (none at the start and landed points).
    lin: Option<Linearization>,
}

/// The [`ArcPath`] of a [`Family`] of two-point problems.
pub struct FamilyArc<'a, F> {
    family: &'a F,
    lambda_weight: f64,
}

impl<'a, F: Family> FamilyArc<'a, F> {
    /// The path of `family`, with `w_λ = lambda_weight` in the inner product.
    pub fn new(family: &'a F, lambda_weight: f64) -> Self {
        Self {
            family,
            lambda_weight,
        }
    }
}

type TwoPointState = ArcState<Solution, Sensitivity, TwoPointWork>;

/// Locate `s` in the mesh `x`: interval and relative position.
pub(crate) fn locate(x: &[f64], s: f64) -> (usize, f64) {
    let nodes = x.len();
    let i = x
        .partition_point(|&v| v <= s)
        .saturating_sub(1)
        .min(nodes - 2);
    let t = ((s - x[i]) / (x[i + 1] - x[i])).clamp(0.0, 1.0);
    (i, t)
}

/// `(1/L) ∫ g(s, u(s)) ds` over the mesh `x` (length `L`) by Simpson's rule on the Lobatto
/// midpoint stages, with `u` given at the nodes (`uy`, slopes `uf`; `n` per node) and
/// `g(s, u, scratch)` (`scratch`: `n` entries).
pub(crate) fn mean_product(
    x: &[f64],
    n: usize,
    uy: &[f64],
    uf: &[f64],
    mut v: impl FnMut(f64, &[f64], &mut [f64]) -> f64,
) -> f64 {
    let nodes = x.len();
    let mut mid = vec![0.0; n];
    let mut scratch = vec![0.0; n];
    let mut total = 0.0;
    let mut left = v(x[0], &uy[..n], &mut scratch);
    for i in 0..nodes - 1 {
        let h = x[i + 1] - x[i];
        let (a, b, e) = (i * n, (i + 1) * n, (i + 2) * n);
        stage_value(h, &uy[a..b], &uy[b..e], &uf[a..b], &uf[b..e], &mut mid);
        let m = v(x[i] + 0.5 * h, &mid, &mut scratch);
        let right = v(x[i + 1], &uy[b..e], &mut scratch);
        total += h / 6.0 * (left + 4.0 * m + right);
        left = right;
    }
    total / (x[nodes - 1] - x[0])
}

/// The previous point of a step and its unit tangent: what the augmented problem refers to.
struct Base<'a> {
    sol: &'a Solution,
    dy: &'a [f64],
    df: &'a [f64],
    dp: &'a [f64],
    lambda: f64,
    dl: f64,
    lambda_weight: f64,
}

impl<'a> Base<'a> {
    fn new(pt: &'a TwoPointState, lambda_weight: f64) -> Self {
        Self {
            sol: &pt.state,
            dy: &pt.tangent.dy,
            df: &pt.work.df,
            dp: &pt.tangent.dp,
            lambda: pt.lambda,
            dl: pt.dlambda,
            lambda_weight,
        }
    }
    fn n(&self) -> usize {
        self.sol.n
    }
    fn length(&self) -> f64 {
        self.sol.x[self.sol.nodes() - 1] - self.sol.x[0]
    }
    /// `y₀(s)` into `y0` and `ẏ₀(s)` into `t0` (`scratch`: `n` entries).
    fn at(&self, s: f64, y0: &mut [f64], t0: &mut [f64], scratch: &mut [f64]) {
        let (x, n) = (&self.sol.x, self.n());
        let (i, t) = locate(x, s);
        hermite(x, &self.sol.y, &self.sol.f, n, i, t, y0, scratch);
        hermite(x, self.dy, self.df, n, i, t, t0, scratch);
    }
    /// The pseudo-arclength `⟨Z − Z₀, Ż₀⟩` of a solution `(sol, λ)` (its mesh containing the
    /// base's nodes), by the quadrature of the augmented problem.
    fn projection(&self, sol: &Solution, lambda: f64) -> f64 {
        let n = self.n();
        let mut y0 = vec![0.0; n];
        let mut t0 = vec![0.0; n];
        let integral = mean_product(&sol.x, n, &sol.y, &sol.f, |s, y, scratch| {
            self.at(s, &mut y0, &mut t0, scratch);
            (0..n).map(|c| (y[c] - y0[c]) * t0[c]).sum()
        });
        let params: f64 = (sol.p.iter().zip(&self.sol.p).zip(self.dp))
            .map(|((p, p0), d)| (p - p0) * d)
            .sum();
        integral + params + self.lambda_weight * (lambda - self.lambda) * self.dl
    }
}

/// A tangent on a mesh: node values and slopes of the states, parameters, `λ̇`.
struct RawTangent {
    dy: Vec<f64>,
    df: Vec<f64>,
    dp: Vec<f64>,
    dl: f64,
}

impl RawTangent {
    /// The point `(lambda, state)` with this tangent normalized in the continuation's inner
    /// product and multiplied by `sign(sign)`.
    fn into_point(
        mut self,
        lambda: f64,
        state: Solution,
        lin: Option<Linearization>,
        lambda_weight: f64,
        sign: f64,
    ) -> Result<TwoPointState, BvpError> {
        let states = mean_product(&state.x, state.n, &self.dy, &self.df, |_, v, _| {
            v.iter().map(|a| a * a).sum()
        });
        let params: f64 = self.dp.iter().map(|a| a * a).sum();
        let norm = (states + params + lambda_weight * self.dl * self.dl).sqrt();
        if !(norm.is_finite() && norm > 0.0) {
            return Err(BvpError::NonFinite);
        }
        let scale = sign.signum() / norm;
        (self.dy.iter_mut())
            .chain(self.df.iter_mut())
            .chain(self.dp.iter_mut())
            .for_each(|v| *v *= scale);
        Ok(ArcState {
            lambda,
            state,
            tangent: Sensitivity {
                dy: self.dy,
                dp: self.dp,
            },
            dlambda: self.dl * scale,
            work: TwoPointWork { df: self.df, lin },
        })
    }
}

/// The family's problem and derivative at one `λ`, made once per `λ` the solver asks about.
struct Cached<F: Family> {
    lambda: f64,
    problem: F::Problem,
    derivative: F::Derivative,
}

/// The augmented two-point problem of one step (module documentation). States `(y, ξ)`,
/// parameters `(p, λ)`.
struct Augmented<'a, F: Family> {
    family: &'a F,
    base: Base<'a>,
    ds: f64,
    n: usize,
    k: usize,
    na: usize,
    nr: usize,
    cache: RefCell<Option<Cached<F>>>,
}

impl<'a, F: Family> Augmented<'a, F> {
    fn new(family: &'a F, base: Base<'a>, ds: f64) -> Self {
        let problem = family.problem(base.lambda);
        let (n, k, na) = (problem.n_states(), problem.n_params(), problem.n_left());
        let nr = problem.n_right();
        let derivative = family.derivative(base.lambda);
        let cache = RefCell::new(Some(Cached {
            lambda: base.lambda,
            problem,
            derivative,
        }));
        Self {
            family,
            base,
            ds,
            n,
            k,
            na,
            nr,
            cache,
        }
    }
    /// Run `g` with the family's problem and derivative at `λ`.
    fn with<R>(&self, lambda: f64, g: impl FnOnce(&F::Problem, &F::Derivative) -> R) -> R {
        let mut cache = self.cache.borrow_mut();
        let fresh = !matches!(&*cache, Some(c) if c.lambda.to_bits() == lambda.to_bits());
        if fresh {
            *cache = Some(Cached {
                lambda,
                problem: self.family.problem(lambda),
                derivative: self.family.derivative(lambda),
            });
        }
        match &*cache {
            Some(c) => g(&c.problem, &c.derivative),
            None => unreachable!("the cache was just filled"),
        }
    }
    /// The family's states at the points of an augmented batch (`n + 1` per point).
    fn strip_states(&self, y: &[f64]) -> Vec<f64> {
        let n = self.n;
        y.chunks(n + 1).flat_map(|c| &c[..n]).copied().collect()
    }
    /// The predictor `from + ds · tangent` as an augmented guess (with `ξ` its integral).
    fn predictor(&self) -> Result<Solution, BvpError> {
        let (n, b, ds) = (self.n, &self.base, self.ds);
        let sol = b.sol;
        let nodes = sol.nodes();
        let n1 = n + 1;
        let mut y = vec![0.0; nodes * n1];
        let mut xi = 0.0;
        let mut mid = vec![0.0; n];
        let sq = |v: &[f64]| v.iter().map(|a| a * a).sum::<f64>();
        for i in 0..nodes {
            for c in 0..n {
                y[i * n1 + c] = sol.y[i * n + c] + ds * b.dy[i * n + c];
            }
            if i > 0 {
                let h = sol.x[i] - sol.x[i - 1];
                let (a, m, e) = ((i - 1) * n, i * n, (i + 1) * n);
                stage_value(
                    h,
                    &b.dy[a..m],
                    &b.dy[m..e],
                    &b.df[a..m],
                    &b.df[m..e],
                    &mut mid,
                );
                xi += ds * h / 6.0 * (sq(&b.dy[a..m]) + 4.0 * sq(&mid) + sq(&b.dy[m..e]));
            }
            y[i * n1 + n] = xi;
        }
        let mut p: Vec<f64> = (sol.p.iter().zip(b.dp)).map(|(p, d)| p + ds * d).collect();
        p.push(b.lambda + ds * b.dl);
        Solution::guess(sol.x.clone(), y, p, n1)
    }
}

impl<F: Family> BvpProblem for Augmented<'_, F> {
    fn n_states(&self) -> usize {
        self.n + 1
    }
    fn n_params(&self) -> usize {
        self.k + 1
    }
    fn n_left(&self) -> usize {
        self.na + 1
    }
    fn rhs(&self, s: f64, y: &[f64], p: &[f64], f: &mut [f64]) {
        self.rhs_batch(&[s], y, p, f);
    }
    fn rhs_batch(&self, s: &[f64], y: &[f64], p: &[f64], f: &mut [f64]) {
        let (n, k) = (self.n, self.k);
        let n1 = n + 1;
        let yo = self.strip_states(y);
        let mut fo = vec![0.0; s.len() * n];
        self.with(p[k], |prob, _| prob.rhs_batch(s, &yo, &p[..k], &mut fo));
        let (mut y0, mut t0, mut scratch) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for (j, &sj) in s.iter().enumerate() {
            f[j * n1..j * n1 + n].copy_from_slice(&fo[j * n..(j + 1) * n]);
            self.base.at(sj, &mut y0, &mut t0, &mut scratch);
            f[j * n1 + n] = (0..n).map(|c| (yo[j * n + c] - y0[c]) * t0[c]).sum();
        }
    }
    fn rhs_jacobian(&self, s: f64, y: &[f64], p: &[f64], dfdy: &mut [f64], dfdp: &mut [f64]) {
        self.rhs_jacobian_batch(&[s], y, p, dfdy, dfdp);
    }
    fn rhs_jacobian_batch(
        &self,
        s: &[f64],
        y: &[f64],
        p: &[f64],
        dfdy: &mut [f64],
        dfdp: &mut [f64],
    ) {
        let (n, k) = (self.n, self.k);
        let (n1, k1) = (n + 1, k + 1);
        let pts = s.len();
        let yo = self.strip_states(y);
        let mut jy = vec![0.0; pts * n * n];
        let mut jp = vec![0.0; pts * n * k];
        let mut fl = vec![0.0; pts * n];
        self.with(p[k], |prob, der| {
            prob.rhs_jacobian_batch(s, &yo, &p[..k], &mut jy, &mut jp);
            der.rhs_dq_batch(s, &yo, &p[..k], &mut fl);
        });
        let (mut y0, mut t0, mut scratch) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for (j, &sj) in s.iter().enumerate() {
            let ay = &mut dfdy[j * n1 * n1..(j + 1) * n1 * n1];
            let ap = &mut dfdp[j * n1 * k1..(j + 1) * n1 * k1];
            for r in 0..n {
                ay[r * n1..r * n1 + n]
                    .copy_from_slice(&jy[j * n * n + r * n..j * n * n + r * n + n]);
                ap[r * k1..r * k1 + k]
                    .copy_from_slice(&jp[j * n * k + r * k..j * n * k + r * k + k]);
                ap[r * k1 + k] = fl[j * n + r];
            }
            self.base.at(sj, &mut y0, &mut t0, &mut scratch);
            ay[n * n1..n * n1 + n].copy_from_slice(&t0);
        }
    }
    fn bc_left(&self, ya: &[f64], p: &[f64], g: &mut [f64]) {
        let (n, k, na) = (self.n, self.k, self.na);
        self.with(p[k], |prob, _| {
            prob.bc_left(&ya[..n], &p[..k], &mut g[..na])
        });
        g[na] = ya[n];
    }
    fn bc_left_jacobian(&self, ya: &[f64], p: &[f64], dgdy: &mut [f64], dgdp: &mut [f64]) {
        let (n, k, na) = (self.n, self.k, self.na);
        let (mut gy, mut gp, mut gl) = (vec![0.0; na * n], vec![0.0; na * k], vec![0.0; na]);
        self.with(p[k], |prob, der| {
            prob.bc_left_jacobian(&ya[..n], &p[..k], &mut gy, &mut gp);
            der.bc_left_dq(&ya[..n], &p[..k], &mut gl);
        });
        scatter_rows(n, k, &gy, &gp, &gl, dgdy, dgdp);
        dgdy[na * (n + 1) + n] = 1.0;
    }
    fn bc_right(&self, yb: &[f64], p: &[f64], g: &mut [f64]) {
        let (n, k, nr) = (self.n, self.k, self.nr);
        self.with(p[k], |prob, _| {
            prob.bc_right(&yb[..n], &p[..k], &mut g[..nr])
        });
        let b = &self.base;
        let params: f64 = (p[..k].iter().zip(&b.sol.p).zip(b.dp))
            .map(|((p, p0), d)| (p - p0) * d)
            .sum();
        g[nr] = yb[n] / b.length() + params + b.lambda_weight * (p[k] - b.lambda) * b.dl - self.ds;
    }
    fn bc_right_jacobian(&self, yb: &[f64], p: &[f64], dgdy: &mut [f64], dgdp: &mut [f64]) {
        let (n, k, nr) = (self.n, self.k, self.nr);
        let (mut gy, mut gp, mut gl) = (vec![0.0; nr * n], vec![0.0; nr * k], vec![0.0; nr]);
        self.with(p[k], |prob, der| {
            prob.bc_right_jacobian(&yb[..n], &p[..k], &mut gy, &mut gp);
            der.bc_right_dq(&yb[..n], &p[..k], &mut gl);
        });
        scatter_rows(n, k, &gy, &gp, &gl, dgdy, dgdp);
        let b = &self.base;
        dgdy[nr * (n + 1) + n] = 1.0 / b.length();
        let row = &mut dgdp[nr * (k + 1)..(nr + 1) * (k + 1)];
        row[..k].copy_from_slice(b.dp);
        row[k] = b.lambda_weight * b.dl;
    }
}

/// Copy the family's boundary Jacobian rows (`gy`: rows × n, `gp`: rows × k — the unknown
/// parameters, or a segment's globals —, `gl`: the `λ` column) into the augmented ones
/// (rows × (n + 1), rows × (k + 1)). Shared with [`crate::multiseg_arc`].
pub(crate) fn scatter_rows(
    n: usize,
    k: usize,
    gy: &[f64],
    gp: &[f64],
    gl: &[f64],
    dgdy: &mut [f64],
    dgdp: &mut [f64],
) {
    for (r, &l) in gl.iter().enumerate() {
        dgdy[r * (n + 1)..r * (n + 1) + n].copy_from_slice(&gy[r * n..(r + 1) * n]);
        dgdp[r * (k + 1)..r * (k + 1) + k].copy_from_slice(&gp[r * k..(r + 1) * k]);
        dgdp[r * (k + 1) + k] = l;
    }
}

/// The derivative of the augmented problem with respect to `Δσ`: only its last boundary row,
/// `−1`.
struct StepDerivative {
    nr: usize,
}

impl DataDerivative for StepDerivative {
    fn rhs_dq(&self, _s: f64, _y: &[f64], _p: &[f64], _out: &mut [f64]) {}
    fn bc_left_dq(&self, _ya: &[f64], _p: &[f64], _out: &mut [f64]) {}
    fn bc_right_dq(&self, _yb: &[f64], _p: &[f64], out: &mut [f64]) {
        out[self.nr] = -1.0;
    }
}

/// Drop every `(n + 1)`-th entry (the `ξ` of each node).
fn drop_xi(v: &[f64], n: usize) -> Vec<f64> {
    v.chunks(n + 1).flat_map(|c| &c[..n]).copied().collect()
}

impl<F: Family> FamilyArc<'_, F> {
    /// The unit tangent at a solution of the family's problem at fixed `λ` (its Newton matrix
    /// `lin`), oriented with `λ̇` of the sign of `sign`.
    fn fixed_lambda_point(
        &self,
        lambda: f64,
        sol: Solution,
        mut lin: Linearization,
        sign: f64,
    ) -> Result<TwoPointState, BvpError> {
        let problem = self.family.problem(lambda);
        let (sens, stages) = lin.sensitivity_with_stages(&problem, &self.family.derivative(lambda));
        let raw = RawTangent {
            dy: sens.dy,
            df: stages.f_nodes,
            dp: sens.dp,
            dl: 1.0,
        };
        raw.into_point(lambda, sol, None, self.lambda_weight, sign)
    }
}

impl<F: Family> ArcPath for FamilyArc<'_, F> {
    type State = Solution;
    type Tangent = Sensitivity;
    type Work = TwoPointWork;

    fn start(
        &self,
        lambda: f64,
        start: Solution,
        direction: f64,
        opts: &SolverOptions,
    ) -> Result<TwoPointState, BvpError> {
        let (sol, lin) = solve_linearized(&self.family.problem(lambda), start, opts, None)?;
        self.fixed_lambda_point(lambda, sol, lin, direction)
    }

    fn step(
        &self,
        from: &TwoPointState,
        ds: f64,
        opts: &SolverOptions,
    ) -> Result<TwoPointState, BvpError> {
        let aug = Augmented::new(self.family, Base::new(from, self.lambda_weight), ds);
        let (n, k) = (aug.n, aug.k);
        let guess = aug.predictor()?;
        let (sol, mut lin) = solve_linearized(&aug, guess, opts, from.work.lin.as_ref())?;
        let (sens, stages) = lin.sensitivity_with_stages(&aug, &StepDerivative { nr: aug.nr });
        let lambda = sol.p[k];
        let state = Solution {
            y: drop_xi(&sol.y, n),
            f: drop_xi(&sol.f, n),
            p: sol.p[..k].to_vec(),
            n,
            x: sol.x,
            max_residual: sol.max_residual,
            newton_iterations: sol.newton_iterations,
        };
        let raw = RawTangent {
            dy: drop_xi(&sens.dy, n),
            df: drop_xi(&stages.f_nodes, n),
            dp: sens.dp[..k].to_vec(),
            dl: sens.dp[k],
        };
        raw.into_point(lambda, state, Some(lin), self.lambda_weight, 1.0)
    }

    fn land(
        &self,
        from: &TwoPointState,
        lambda: f64,
        opts: &SolverOptions,
    ) -> Result<(TwoPointState, f64), BvpError> {
        let dl = (lambda - from.lambda) / from.dlambda;
        if !dl.is_finite() {
            return Err(BvpError::NonFinite);
        }
        let mut guess = from.state.clone();
        for (v, d) in guess.y.iter_mut().zip(&from.tangent.dy) {
            *v += dl * d;
        }
        for (v, d) in guess.p.iter_mut().zip(&from.tangent.dp) {
            *v += dl * d;
        }
        let (sol, lin) = solve_linearized(&self.family.problem(lambda), guess, opts, None)?;
        let ds = Base::new(from, self.lambda_weight).projection(&sol, lambda);
        let pt = self.fixed_lambda_point(lambda, sol, lin, from.dlambda)?;
        Ok((pt, ds))
    }

    fn admissible(&self, lambda: f64, state: &Solution) -> bool {
        self.family.admissible(lambda, state)
    }

    fn path_defect(&self, old: &TwoPointState, new: &TwoPointState, ds: f64) -> Option<f64> {
        let (defect, change) =
            path_defect_terms(&old.state, &old.tangent, &new.state, &new.tangent, ds)?;
        let w = 1.0 / (1.0 + old.lambda.abs());
        let dl = new.lambda - old.lambda;
        let dl_defect = ((dl - 0.5 * ds * (old.dlambda + new.dlambda)) * w).abs();
        Some(defect_ratio(
            defect.max(dl_defect),
            change.max((dl * w).abs()),
        ))
    }

    fn newton_iterations(&self, state: &Solution) -> usize {
        state.newton_iterations
    }
}

/// The same point of a branch on another mesh: the solution on `mesh` (a refinement of the
/// point's mesh, e.g. its bisection) of the augmented problem with `Δσ = 0` about `point`
/// itself, i.e. the point of the discrete branch on `mesh` in the hyperplane through `point`
/// normal to its tangent (inner product with `w_λ = lambda_weight`, that of the trace).
/// Returns its `λ` and its solution of `family.problem(λ)`.
///
/// Unlike a re-solve at fixed `λ`, this is well posed at and near a fold (where the branch on
/// the new mesh may not reach the point's `λ` at all): a branch point's error estimate comes
/// from it (the difference of the outputs, `λ` included, between the two meshes).
///
/// With `fold` set, `point` is a located fold and the fold of the branch on `mesh` is
/// located instead (the hyperplane point lies off it by the fold's shift along the branch,
/// which would leave `λ` in error by `λ̈ δσ²/2`): regula falsi (Illinois) on `λ̇(Δσ) = 0` over
/// the augmented problems about `point` on `mesh`, until `|λ̇| ≤ fold_tol` (unit tangent).
pub fn resolve_on_mesh<F: Family>(
    family: &F,
    point: &BranchPoint,
    lambda_weight: f64,
    mesh: Vec<f64>,
    fold: Option<f64>,
    opts: &SolverOptions,
) -> Result<(f64, Solution), BvpError> {
    let sol = &point.solution;
    let (n, nodes) = (sol.n, sol.nodes());
    // The tangent's node slopes `f_y ẏ + f_p ṗ + f_λ λ̇` (for its Hermite interpolant).
    let problem = family.problem(point.lambda);
    let k = problem.n_params();
    let mut jy = vec![0.0; nodes * n * n];
    let mut jp = vec![0.0; nodes * n * k];
    problem.rhs_jacobian_batch(&sol.x, &sol.y, &sol.p, &mut jy, &mut jp);
    let mut fl = vec![0.0; nodes * n];
    family
        .derivative(point.lambda)
        .rhs_dq_batch(&sol.x, &sol.y, &sol.p, &mut fl);
    let (dy, dp, dl) = (&point.tangent.dy, &point.tangent.dp, point.dlambda_dsigma);
    let mut df = vec![0.0; nodes * n];
    for i in 0..nodes {
        for r in 0..n {
            let row = i * n * n + r * n;
            let mut v = dl * fl[i * n + r];
            v += (0..n).map(|c| jy[row + c] * dy[i * n + c]).sum::<f64>();
            v += (0..k)
                .map(|c| jp[i * n * k + r * k + c] * dp[c])
                .sum::<f64>();
            df[i * n + r] = v;
        }
    }
    let base = || Base {
        sol,
        dy,
        df: &df,
        dp,
        lambda: point.lambda,
        dl,
        lambda_weight,
    };
    // The augmented solution at `Δσ = ds` on `mesh` and its unit tangent's `λ̇`.
    let solve_at = |ds: f64, guess: Option<Solution>| -> Result<(Solution, f64), BvpError> {
        let aug = Augmented::new(family, base(), ds);
        let guess = match guess {
            Some(g) => g,
            None => aug.predictor()?.resample(mesh.clone()),
        };
        let (fine, mut lin) = crate::solver::solve_fixed_mesh_linearized(&aug, guess, opts)?;
        let (sens, stages) = lin.sensitivity_with_stages(&aug, &StepDerivative { nr: aug.nr });
        let raw = RawTangent {
            dy: drop_xi(&sens.dy, n),
            df: drop_xi(&stages.f_nodes, n),
            dp: sens.dp[..k].to_vec(),
            dl: sens.dp[k],
        };
        let state = Solution {
            y: drop_xi(&fine.y, n),
            f: drop_xi(&fine.f, n),
            p: fine.p[..k].to_vec(),
            n,
            x: fine.x.clone(),
            max_residual: fine.max_residual,
            newton_iterations: fine.newton_iterations,
        };
        let unit = raw.into_point(fine.p[k], state, None, lambda_weight, 1.0)?;
        Ok((fine, unit.dlambda))
    };
    let finish = |aug: Solution| {
        (
            aug.p[k],
            Solution {
                y: drop_xi(&aug.y, n),
                f: drop_xi(&aug.f, n),
                p: aug.p[..k].to_vec(),
                n,
                x: aug.x,
                max_residual: aug.max_residual,
                newton_iterations: aug.newton_iterations,
            },
        )
    };
    let (at0, f0) = solve_at(0.0, None)?;
    match fold {
        None => Ok(finish(at0)),
        Some(fold_tol) => refine_fold(solve_at, at0, f0, fold_tol).map(finish),
    }
}

/// The fold of a discrete branch near a point of another discretization's fold (the fold
/// mode of [`resolve_on_mesh`]): `solve_at(Δσ, guess)` solves the augmented problem about
/// the point at `Δσ` on the new discretization and returns its solution and the unit
/// tangent's `λ̇`; `at0`, `f0` are its values at `Δσ = 0`. Regula falsi (Illinois) on
/// `λ̇(Δσ) = 0` after a bracketing search, until `|λ̇| ≤ fold_tol`.
pub(crate) fn refine_fold<S: Clone>(
    mut solve_at: impl FnMut(f64, Option<S>) -> Result<(S, f64), BvpError>,
    at0: S,
    f0: f64,
    fold_tol: f64,
) -> Result<S, BvpError> {
    if f0.abs() <= fold_tol {
        return Ok(at0);
    }
    // Bracket the fine mesh's fold: it lies a short way along the branch, on the side where
    // λ̇ changes sign (λ̇ is linear in Δσ near a simple fold; the coarse fold's own curvature
    // gives the scale, a first secant step from a trial step of 1e-3 of the point's scale).
    let trial = 1e-3;
    let (at1, f1) = solve_at(trial, Some(at0.clone()))?;
    let slope = (f1 - f0) / trial;
    if !(slope.is_finite() && slope != 0.0) {
        return Err(BvpError::Invalid(
            "the fold on the refined mesh could not be bracketed".into(),
        ));
    }
    let mut guess_ds = -f0 / slope;
    let (mut a, mut fa, mut sa) = (0.0, f0, at0);
    let (mut b, mut fb, mut sb) = (trial, f1, at1);
    // Expand until the sign changes (at most a few secant steps).
    for _ in 0..8 {
        if fa * fb <= 0.0 {
            break;
        }
        let (s, f) = solve_at(guess_ds, Some(sb.clone()))?;
        a = b;
        fa = fb;
        sa = sb;
        b = guess_ds;
        fb = f;
        sb = s;
        if fb.abs() <= fold_tol {
            return Ok(sb);
        }
        guess_ds = b - fb * (b - a) / (fb - fa);
    }
    if fa * fb > 0.0 {
        return Err(BvpError::Invalid(
            "the fold on the refined mesh could not be bracketed".into(),
        ));
    }
    let (mut lo, mut flo, mut slo, mut hi, mut fhi) = if a < b {
        (a, fa, sa, b, fb)
    } else {
        (b, fb, sb.clone(), a, fa)
    };
    let mut side = 0i8;
    for _ in 0..MAX_FOLD_ITERATIONS {
        let mut c = (lo * fhi - hi * flo) / (fhi - flo);
        if !(c > lo && c < hi) {
            c = 0.5 * (lo + hi);
        }
        let (sc, fc) = solve_at(c, Some(slo.clone()))?;
        if fc.abs() <= fold_tol || (hi - lo) <= FOLD_SIGMA_TOL * (1.0 + c.abs()) {
            return Ok(sc);
        }
        if fc * fhi > 0.0 {
            hi = c;
            fhi = fc;
            if side == -1 {
                flo *= 0.5;
            }
            side = -1;
        } else {
            lo = c;
            flo = fc;
            slo = sc;
            if side == 1 {
                fhi *= 0.5;
            }
            side = 1;
        }
    }
    Err(BvpError::Invalid(
        "the fold on the refined mesh was not located".into(),
    ))
}

/// Trace the branch of `family` through `(λ₀, start)` by pseudo-arclength continuation,
/// first in the direction `sign(direction)` of `λ` (module documentation), calling
/// `on_point` with each point added (the start first; [`ControlFlow::Break`] stops the trace
/// with [`StopReason::Callback`]). `start` is a solution (or a good guess) at `λ₀`; it is
/// solved again with `opts.solver` first.
///
/// Every [`BranchPoint::solution`] is a converged solution of `family.problem(lambda)`:
/// `Linearization::new(&family.problem(p.lambda), &p.solution)` and the family's own
/// post-processing apply (at a fold point that Newton matrix is singular).
pub fn arclength<F: Family>(
    family: &F,
    start: Solution,
    lambda0: f64,
    direction: f64,
    opts: &ArclengthOptions,
    on_point: impl FnMut(&BranchPoint) -> ControlFlow<()>,
) -> Result<Branch, ArclengthError> {
    trace(
        &FamilyArc::new(family, opts.lambda_weight),
        start,
        lambda0,
        direction,
        opts,
        on_point,
    )
}

// ---------------------------------------------------------------------------------------
// Stability.

/// The number of unstable directions could not be followed through a fold.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum StabilityError {
    /// A fold is the first point, or the last without a point before it.
    #[error("the fold at point {point_index} has no point before it")]
    NoPointBefore { point_index: usize },
    /// `Ḋ λ̇` before the fold is zero or not finite.
    #[error(
        "the sign of dD/dσ · dλ/dσ at the fold at point {point_index} is undetermined \
         ({value:e}): not a simple fold, or the points around it are too far apart"
    )]
    Undetermined { point_index: usize, value: f64 },
    /// The count would become negative: the start index or the conjugate is wrong.
    #[error(
        "the number of unstable directions would become negative at the fold at point \
         {point_index} (wrong start index, or D is not λ's conjugate)"
    )]
    Negative { point_index: usize },
}

/// The number of unstable directions (negative eigenvalues of the energy's Hessian) at each
/// point of `branch`, for a gradient system under load control `Π = U − λ D` (module
/// documentation, with its assumptions), from `start_index` at the first point and the
/// conjugate `D` of `λ` at the points.
///
/// At a fold the count changes by `sign(Ḋ λ̇)` with `λ̇` of the point before it and `Ḋ` by the
/// difference of `D` between the points on either side of the fold (between the fold and the
/// point before it if the fold is the last point); `Ḋ` keeps its sign through a simple fold,
/// so the neighbours decide it as long as the steps are short enough that `D` is monotone
/// between them. The fold point itself gets the smaller of the counts on either side (its
/// zero eigenvalue is not counted).
pub fn unstable_directions<S, T>(
    branch: &Branch<S, T>,
    conjugate: impl Fn(&BranchPoint<S, T>) -> f64,
    start_index: usize,
) -> Result<Vec<usize>, StabilityError> {
    let pts = &branch.points;
    let mut out = Vec::with_capacity(pts.len());
    let mut index = start_index as i64;
    for (j, pt) in pts.iter().enumerate() {
        if !pt.is_fold {
            out.push(index as usize);
            continue;
        }
        if j == 0 {
            return Err(StabilityError::NoPointBefore { point_index: j });
        }
        let before = &pts[j - 1];
        let d_before = conjugate(before);
        let d_after = pts.get(j + 1).map_or_else(|| conjugate(pt), &conjugate);
        let value = (d_after - d_before) * before.dlambda_dsigma;
        if !(value.is_finite() && value != 0.0) {
            return Err(StabilityError::Undetermined {
                point_index: j,
                value,
            });
        }
        let next = index + value.signum() as i64;
        if next < 0 {
            return Err(StabilityError::Negative { point_index: j });
        }
        out.push(index.min(next) as usize);
        index = next;
    }
    Ok(out)
}

/// The first branch point among the first `evaluated` points of `branch`, as the indices of
/// the points on either side of it, from `sign(point)`, the sign of the determinant of the
/// problem's Newton matrix there (`None` where it could not be had): where it changes between
/// two points with no fold between them (neither a fold; each fold between them flips it
/// once). Along a branch the sign changes where an eigenvalue of the linearization crosses
/// zero: at every simple fold, and at every simple branch point, where the load goes on. Two
/// branch points between the same two points are not seen.
pub fn first_branch_point<S, T>(
    branch: &Branch<S, T>,
    evaluated: usize,
    sign: impl Fn(&BranchPoint<S, T>) -> Option<f64>,
) -> Option<(usize, usize)> {
    let mut last: Option<(usize, f64, usize)> = None; // (point, sign, folds before it)
    let mut folds = 0;
    for (j, pt) in branch.points.iter().enumerate().take(evaluated) {
        if pt.is_fold {
            folds += 1;
            continue;
        }
        let Some(s) = sign(pt) else { continue };
        if let Some((i, si, fi)) = last {
            let expected = if (folds - fi) % 2 == 0 { si } else { -si };
            if s != expected {
                return Some((i, j));
            }
        }
        last = Some((j, s, folds));
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::test_problems::{Bratu, BratuDlambda};

    #[test]
    fn a_sign_change_without_a_fold_is_a_branch_point() {
        // Points carry their determinant's sign as their solution (folds: 0, not looked at).
        let branch = |signs: &[f64]| Branch::<f64, ()> {
            points: (signs.iter().enumerate())
                .map(|(i, &s)| BranchPoint {
                    lambda: i as f64,
                    arclength: i as f64,
                    solution: s,
                    dlambda_dsigma: 1.0,
                    tangent: (),
                    is_fold: s == 0.0,
                })
                .collect(),
            folds: Vec::new(),
            stop: StopReason::MaxPoints,
        };
        let first = |signs: &[f64], evaluated| {
            first_branch_point(&branch(signs), evaluated, |p| {
                (p.solution != 9.0).then_some(p.solution)
            })
        };
        // Through a fold the sign flips: no branch point; without one it is.
        assert_eq!(first(&[1.0, 1.0, 0.0, -1.0, -1.0], 5), None);
        assert_eq!(first(&[1.0, 1.0, -1.0, -1.0], 4), Some((1, 2)));
        assert_eq!(first(&[1.0, 0.0, 1.0, 1.0], 4), Some((0, 2)));
        assert_eq!(first(&[1.0, 0.0, 0.0, 1.0], 4), None);
        // Unknown signs (9) are skipped; only the evaluated points count.
        assert_eq!(first(&[1.0, 9.0, -1.0], 3), Some((0, 2)));
        assert_eq!(first(&[1.0, 1.0, -1.0], 2), None);
    }

    fn uniform(a: f64, b: f64, nodes: usize) -> Vec<f64> {
        (0..nodes)
            .map(|i| a + (b - a) * i as f64 / (nodes - 1) as f64)
            .collect()
    }

    /// `∫ g(y(s)) ds` over a solution by Simpson's rule on its interpolant.
    fn integrate(sol: &Solution, g: impl Fn(&[f64]) -> f64) -> f64 {
        sol.x
            .windows(2)
            .map(|w| {
                let m = sol.eval(0.5 * (w[0] + w[1]));
                (w[1] - w[0]) / 6.0 * (g(&sol.eval(w[0])) + 4.0 * g(&m) + g(&sol.eval(w[1])))
            })
            .sum()
    }

    /// Zeros in (0, 1) of φ'' + λ q(y(s)) φ = 0, φ(0) = 0, φ'(0) = 1 (RK4, 4000 steps): by
    /// Sturm's oscillation theorem the number of negative Dirichlet eigenvalues of
    /// −d²/ds² − λ q(y), i.e. of unstable directions of the energy. Also |φ(1)|.
    fn sturm_count(sol: &Solution, lambda: f64, q: impl Fn(f64) -> f64) -> (usize, f64) {
        let steps = 4000;
        let h = 1.0 / steps as f64;
        let a = |s: f64| lambda * q(sol.eval(s)[0]);
        let (mut phi, mut dphi) = (0.0f64, 1.0f64);
        let mut zeros = 0;
        for i in 0..steps {
            let s = i as f64 * h;
            let f = |s: f64, u: f64, v: f64| (v, -a(s) * u);
            let k1 = f(s, phi, dphi);
            let k2 = f(s + h / 2.0, phi + h / 2.0 * k1.0, dphi + h / 2.0 * k1.1);
            let k3 = f(s + h / 2.0, phi + h / 2.0 * k2.0, dphi + h / 2.0 * k2.1);
            let k4 = f(s + h, phi + h * k3.0, dphi + h * k3.1);
            let next = phi + h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
            dphi += h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
            if i > 0 && i < steps - 1 && next * phi < 0.0 {
                zeros += 1;
            }
            phi = next;
        }
        (zeros, phi.abs())
    }

    struct BratuFamily;
    impl Family for BratuFamily {
        type Problem = Bratu;
        type Derivative = BratuDlambda;
        fn problem(&self, lambda: f64) -> Bratu {
            Bratu { lambda }
        }
        fn derivative(&self, _lambda: f64) -> BratuDlambda {
            BratuDlambda
        }
    }

    fn bratu_start() -> Solution {
        Solution::guess(uniform(0.0, 1.0, 21), vec![0.0; 42], vec![], 2).unwrap()
    }

    /// The exact Bratu solution at `λ` on the upper branch (`upper`) or the lower one:
    /// y = −2 ln[cosh((s − ½)θ/2) / cosh(θ/4)], θ = √(2λ) cosh(θ/4).
    fn bratu_exact(lambda: f64, upper: bool, s: f64) -> f64 {
        // θ/cosh(θ/4) = √(2λ) has its maximum at θ_f, θ_f/4 tanh(θ_f/4) = 1.
        let g = |th: f64| th / (th / 4.0).cosh() - (2.0 * lambda).sqrt();
        let mut c = 1.2f64;
        for _ in 0..50 {
            c -= (c * c.tanh() - 1.0) / (c.tanh() + c / c.cosh().powi(2));
        }
        let (mut lo, mut hi) = if upper {
            (4.0 * c, 60.0)
        } else {
            (0.0, 4.0 * c)
        };
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if (g(mid) > 0.0) == upper {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let th = 0.5 * (lo + hi);
        -2.0 * (((s - 0.5) * th / 2.0).cosh() / (th / 4.0).cosh()).ln()
    }

    const BRATU_FOLD: f64 = 3.513830719125162;

    fn tight() -> ArclengthOptions {
        ArclengthOptions {
            initial_step: 0.2,
            max_step: 0.5,
            solver: SolverOptions {
                tol: 1e-10,
                ..Default::default()
            },
            ..Default::default()
        }
    }

    fn print_point(p: &BranchPoint) {
        eprintln!(
            "σ {:.4} λ {:.12} λ̇ {:+.3e} y(0) {:.6} y(½) {:.6} nodes {} it {}{}",
            p.arclength,
            p.lambda,
            p.dlambda_dsigma,
            p.solution.eval(0.0)[0],
            p.solution.eval(0.5)[0],
            p.solution.nodes(),
            p.solution.newton_iterations,
            if p.is_fold { " FOLD" } else { "" }
        );
    }

    /// Each non-fold point is a converged solution of the family's problem at its `λ`: Newton
    /// to 1e-14 at fixed `λ` from it moves it by less than the Newton tolerance of the trace
    /// (1e-10 relative; measured ≤ 5e-12 relative on the Gelfand S-curve); and its tangent is
    /// the fixed-`λ` sensitivity `dZ/dλ` times `λ̇`.
    fn check_points<F: Family>(family: &F, branch: &Branch) {
        let tight = SolverOptions {
            newton_tol: 1e-14,
            ..Default::default()
        };
        for p in branch.points.iter().filter(|p| !p.is_fold) {
            let problem = family.problem(p.lambda);
            let again =
                crate::solver::solve_fixed_mesh(&problem, p.solution.clone(), &tight).unwrap();
            let moved = (p.solution.y.iter().zip(&again.y))
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            let size = p.solution.y.iter().fold(1.0f64, |m, v| m.max(v.abs()));
            assert!(moved < 1e-11 * size, "λ = {}: moved {moved:e}", p.lambda);
            let mut lin = Linearization::new(&problem, &p.solution).unwrap();
            let dzdl = lin.sensitivity(&problem, &family.derivative(p.lambda));
            let scale = dzdl.dy.iter().fold(1.0f64, |m, v| m.max(v.abs()));
            let off = (p.tangent.dy.iter().zip(&dzdl.dy))
                .map(|(t, d)| (t / p.dlambda_dsigma - d).abs())
                .fold(0.0, f64::max);
            // dZ/dλ = Ż/λ̇ loses digits as λ̇ → 0 (condition ~ 1/λ̇²).
            let tol = 1e-9 / p.dlambda_dsigma.powi(2).min(1.0);
            assert!(
                off <= tol * scale,
                "λ = {}: tangent off by {off:e}",
                p.lambda
            );
        }
    }

    #[test]
    fn bratu_fold_upper_branch_and_stability() {
        let opts = ArclengthOptions {
            lambda_bounds: (-1.0, 10.0),
            stop_after_arclength: 8.0,
            ..tight()
        };
        let t = std::time::Instant::now();
        let branch = arclength(&BratuFamily, bratu_start(), 0.0, 1.0, &opts, |p| {
            print_point(p);
            ControlFlow::Continue(())
        })
        .unwrap();
        eprintln!(
            "Bratu: {:?} {:?} in {:?}",
            branch.stop,
            branch.folds,
            t.elapsed()
        );
        assert_eq!(branch.stop, StopReason::Arclength);
        let last = branch.points.last().unwrap();
        assert_eq!(last.arclength, 8.0);
        assert_eq!(branch.folds.len(), 1);
        let fold = branch.folds[0];
        assert_eq!(fold.kind, FoldKind::Maximum);
        assert!(branch.points[fold.point_index].is_fold);
        assert_eq!(branch.points[fold.point_index].lambda, fold.lambda);
        // The discrete fold at tol 1e-10 (measured: within 6e-14 of the exact one).
        let err = (fold.lambda - BRATU_FOLD).abs();
        eprintln!(
            "Bratu fold λ error {err:e}, |λ̇| {:e}",
            fold.dlambda_dsigma.abs()
        );
        assert!(err <= 1e-8, "fold at {} (error {err:e})", fold.lambda);
        assert!(fold.dlambda_dsigma.abs() <= opts.fold_tol);
        // Arclengths increase; λ̇ > 0 before the fold, < 0 after it.
        for (i, w) in branch.points.windows(2).enumerate() {
            assert!(w[1].arclength > w[0].arclength);
            if i + 1 < fold.point_index {
                assert!(w[1].dlambda_dsigma > 0.0);
            } else if i + 1 > fold.point_index {
                assert!(w[1].dlambda_dsigma < 0.0);
            }
        }
        // The last point (λ ≈ 2.4, y(½) ≈ 2.5) is on the upper branch: against the closed
        // form to the solver's accuracy (residual tolerance 1e-10; measured 6e-14).
        assert!(last.lambda < 2.5 && last.dlambda_dsigma < 0.0);
        let upper_err = (0..=100)
            .map(|i| i as f64 / 100.0)
            .map(|s| (last.solution.eval(s)[0] - bratu_exact(last.lambda, true, s)).abs())
            .fold(0.0, f64::max);
        eprintln!(
            "upper branch at λ = {}: max error {upper_err:e}",
            last.lambda
        );
        assert!(upper_err < 1e-10, "{upper_err:e}");
        // A point before the fold is on the lower branch.
        let lower = &branch.points[fold.point_index - 2];
        let lower_err = (0..=100)
            .map(|i| i as f64 / 100.0)
            .map(|s| (lower.solution.eval(s)[0] - bratu_exact(lower.lambda, false, s)).abs())
            .fold(0.0, f64::max);
        assert!(lower_err < 1e-10, "{lower_err:e}");
        check_points(&BratuFamily, &branch);
        // Stability: E = ∫ (y'²/2 − λ eʸ), D = ∫ eʸ; lower branch 0, upper branch 1, as the
        // Sturm count of the linearization −φ'' − λ eʸ φ says at every point.
        let d = |p: &BranchPoint| integrate(&p.solution, |y| y[0].exp());
        let index = unstable_directions(&branch, d, 0).unwrap();
        for (i, (p, &u)) in branch.points.iter().zip(&index).enumerate() {
            let expected = usize::from(i > fold.point_index);
            assert_eq!(u, expected, "point {i} at λ = {}", p.lambda);
            let (zeros, end) = sturm_count(&p.solution, p.lambda, f64::exp);
            if !p.is_fold && end > 1e-3 {
                assert_eq!(zeros, u, "Sturm count at point {i}, λ = {}", p.lambda);
            }
        }
    }

    /// The perturbed Gelfand problem y'' + λ exp(y/(1 + εy)) = 0, y(0) = y(1) = 0.
    struct Gelfand {
        lambda: f64,
        eps: f64,
    }
    fn gelfand_f(eps: f64, y: f64) -> f64 {
        (y / (1.0 + eps * y)).exp()
    }
    impl BvpProblem for Gelfand {
        fn n_states(&self) -> usize {
            2
        }
        fn n_params(&self) -> usize {
            0
        }
        fn n_left(&self) -> usize {
            1
        }
        fn rhs(&self, _s: f64, y: &[f64], _p: &[f64], f: &mut [f64]) {
            f[0] = y[1];
            f[1] = -self.lambda * gelfand_f(self.eps, y[0]);
        }
        fn rhs_jacobian(&self, _s: f64, y: &[f64], _p: &[f64], j: &mut [f64], _jp: &mut [f64]) {
            j[1] = 1.0;
            j[2] = -self.lambda * gelfand_f(self.eps, y[0]) / (1.0 + self.eps * y[0]).powi(2);
        }
        fn bc_left(&self, ya: &[f64], _p: &[f64], g: &mut [f64]) {
            g[0] = ya[0];
        }
        fn bc_left_jacobian(&self, _ya: &[f64], _p: &[f64], gy: &mut [f64], _gp: &mut [f64]) {
            gy[0] = 1.0;
        }
        fn bc_right(&self, yb: &[f64], _p: &[f64], g: &mut [f64]) {
            g[0] = yb[0];
        }
        fn bc_right_jacobian(&self, _yb: &[f64], _p: &[f64], gy: &mut [f64], _gp: &mut [f64]) {
            gy[0] = 1.0;
        }
    }
    struct GelfandDlambda {
        eps: f64,
    }
    impl DataDerivative for GelfandDlambda {
        fn rhs_dq(&self, _s: f64, y: &[f64], _p: &[f64], out: &mut [f64]) {
            out[1] = -gelfand_f(self.eps, y[0]);
        }
        fn bc_left_dq(&self, _ya: &[f64], _p: &[f64], _out: &mut [f64]) {}
        fn bc_right_dq(&self, _yb: &[f64], _p: &[f64], _out: &mut [f64]) {}
    }
    struct GelfandFamily {
        eps: f64,
    }
    impl Family for GelfandFamily {
        type Problem = Gelfand;
        type Derivative = GelfandDlambda;
        fn problem(&self, lambda: f64) -> Gelfand {
            Gelfand {
                lambda,
                eps: self.eps,
            }
        }
        fn derivative(&self, _lambda: f64) -> GelfandDlambda {
            GelfandDlambda { eps: self.eps }
        }
    }

    /// An independent reference for the folds of the Gelfand problem, by shooting from the
    /// symmetric midpoint: with t = √λ (s − ½), u'' = −F(u), u(0) = α, u'(0) = 0, the
    /// solution with maximum α has λ(α) = (2 T(α))², T(α) the first zero of u (RK4 with step
    /// `h`, the last step shortened onto the zero by Newton). Folds are the extrema of λ(α).
    fn gelfand_lambda_of_alpha(eps: f64, alpha: f64, h: f64) -> f64 {
        let rk = |u: f64, v: f64, h: f64| {
            let f = |u: f64| -gelfand_f(eps, u);
            let (k1u, k1v) = (v, f(u));
            let (k2u, k2v) = (v + h / 2.0 * k1v, f(u + h / 2.0 * k1u));
            let (k3u, k3v) = (v + h / 2.0 * k2v, f(u + h / 2.0 * k2u));
            let (k4u, k4v) = (v + h * k3v, f(u + h * k3u));
            (
                u + h / 6.0 * (k1u + 2.0 * k2u + 2.0 * k3u + k4u),
                v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v),
            )
        };
        let (mut t, mut u, mut v) = (0.0, alpha, 0.0);
        loop {
            let (un, vn) = rk(u, v, h);
            if un <= 0.0 {
                let mut tau = h * u / (u - un);
                for _ in 0..8 {
                    let (a, b) = rk(u, v, tau);
                    tau -= a / b;
                }
                let time = t + tau;
                return 4.0 * time * time;
            }
            (t, u, v) = (t + h, un, vn);
        }
    }

    /// The extremum of λ(α) on [a, b] by golden-section search (`max`: a maximum).
    fn gelfand_fold(eps: f64, mut a: f64, mut b: f64, max: bool, h: f64) -> f64 {
        let g = 0.5 * (5.0f64.sqrt() - 1.0);
        let f = |x: f64| {
            let l = gelfand_lambda_of_alpha(eps, x, h);
            if max {
                -l
            } else {
                l
            }
        };
        let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
        let (mut fc, mut fd) = (f(c), f(d));
        while b - a > 1e-7 {
            if fc < fd {
                (b, d, fd) = (d, c, fc);
                c = b - g * (b - a);
                fc = f(c);
            } else {
                (a, c, fc) = (c, d, fd);
                d = a + g * (b - a);
                fd = f(d);
            }
        }
        gelfand_lambda_of_alpha(eps, 0.5 * (a + b), h)
    }

    #[test]
    fn gelfand_s_curve_two_folds_and_stability() {
        let eps = 0.2;
        let family = GelfandFamily { eps };
        let opts = ArclengthOptions {
            max_folds: Some(2),
            ..tight()
        };
        let t = std::time::Instant::now();
        let branch = arclength(&family, bratu_start(), 0.0, 1.0, &opts, |p| {
            print_point(p);
            ControlFlow::Continue(())
        })
        .unwrap();
        let elapsed = t.elapsed();
        eprintln!(
            "Gelfand: {:?} {:?} in {elapsed:?}",
            branch.stop, branch.folds
        );
        assert_eq!(branch.stop, StopReason::MaxFolds);
        assert_eq!(branch.folds.len(), 2);
        let (upper, lower) = (branch.folds[0], branch.folds[1]);
        assert_eq!(upper.kind, FoldKind::Maximum);
        assert_eq!(lower.kind, FoldKind::Minimum);
        // References by shooting: RK4 at h = 2e-4 and 1e-4 agree to ~1e-13 (4th order: the
        // error of the finer one is below 1e-13); the golden section's α-tolerance 1e-7 costs
        // ~|λ''| 1e-14 in λ.
        let t = std::time::Instant::now();
        let ref_upper = gelfand_fold(eps, 1.0, 5.0, true, 1e-4);
        let ref_lower = gelfand_fold(eps, 8.0, 30.0, false, 1e-4);
        let coarse_upper = gelfand_fold(eps, 1.0, 5.0, true, 2e-4);
        let coarse_lower = gelfand_fold(eps, 8.0, 30.0, false, 2e-4);
        eprintln!(
            "shooting: upper {ref_upper:.15} ({:e}), lower {ref_lower:.15} ({:e}) in {:?}",
            ref_upper - coarse_upper,
            ref_lower - coarse_lower,
            t.elapsed()
        );
        assert!((ref_upper - coarse_upper).abs() < 1e-11);
        assert!((ref_lower - coarse_lower).abs() < 1e-11);
        let (e1, e2) = (upper.lambda - ref_upper, lower.lambda - ref_lower);
        eprintln!("Gelfand fold λ errors: upper {e1:e}, lower {e2:e}");
        assert!(e1.abs() <= 1e-8 && e2.abs() <= 1e-8, "{e1:e} {e2:e}");
        check_points(&family, &branch);
        // Stability 0 → 1 → 0 with D = ∫ G(y), G' = F (Gauss–Legendre on [0, y]); the Sturm
        // count of −φ'' − λ F'(y) φ agrees at every point away from the folds.
        let gl = [
            (0.1488743389816312, 0.2955242247147529),
            (0.4333953941292472, 0.2692667193099963),
            (0.6794095682990244, 0.219086362515982),
            (0.8650633666889845, 0.1494513491505806),
            (0.9739065285171717, 0.0666713443086881),
        ];
        let big_g = |y: f64| {
            gl.iter()
                .map(|&(x, w)| {
                    w * 0.5
                        * y
                        * (gelfand_f(eps, 0.5 * y * (1.0 + x))
                            + gelfand_f(eps, 0.5 * y * (1.0 - x)))
                })
                .sum::<f64>()
        };
        let d = |p: &BranchPoint| integrate(&p.solution, |y| big_g(y[0]));
        let index = unstable_directions(&branch, d, 0).unwrap();
        let dfdy = |y: f64| gelfand_f(eps, y) / (1.0 + eps * y).powi(2);
        for (i, (p, &u)) in branch.points.iter().zip(&index).enumerate() {
            // A fold point counts the smaller index of its sides (its zero eigenvalue is not
            // counted).
            let expected = usize::from(i > upper.point_index && i < lower.point_index);
            assert_eq!(u, expected, "point {i} at λ = {}", p.lambda);
            let (zeros, end) = sturm_count(&p.solution, p.lambda, dfdy);
            if !p.is_fold && end > 1e-3 {
                assert_eq!(zeros, u, "Sturm count at point {i}, λ = {}", p.lambda);
            }
        }
        assert!(index.last() == Some(&0) && !branch.points.last().unwrap().is_fold);
    }

    /// y'' + eʸ = 0, y'(0) = 0, y(1) = λ: `λ` only in a boundary condition. Solutions
    /// y = ln(2c²) − 2 ln cosh(cs) with λ(c) = ln 2 + 2 ln(c / cosh c), which has its maximum
    /// (the fold) at c tanh c = 1.
    struct EdgeValue {
        lambda: f64,
    }
    impl BvpProblem for EdgeValue {
        fn n_states(&self) -> usize {
            2
        }
        fn n_params(&self) -> usize {
            0
        }
        fn n_left(&self) -> usize {
            1
        }
        fn rhs(&self, _s: f64, y: &[f64], _p: &[f64], f: &mut [f64]) {
            f[0] = y[1];
            f[1] = -y[0].exp();
        }
        fn rhs_jacobian(&self, _s: f64, y: &[f64], _p: &[f64], j: &mut [f64], _jp: &mut [f64]) {
            j[1] = 1.0;
            j[2] = -y[0].exp();
        }
        fn bc_left(&self, ya: &[f64], _p: &[f64], g: &mut [f64]) {
            g[0] = ya[1];
        }
        fn bc_left_jacobian(&self, _ya: &[f64], _p: &[f64], gy: &mut [f64], _gp: &mut [f64]) {
            gy[1] = 1.0;
        }
        fn bc_right(&self, yb: &[f64], _p: &[f64], g: &mut [f64]) {
            g[0] = yb[0] - self.lambda;
        }
        fn bc_right_jacobian(&self, _yb: &[f64], _p: &[f64], gy: &mut [f64], _gp: &mut [f64]) {
            gy[0] = 1.0;
        }
    }
    struct EdgeValueDlambda;
    impl DataDerivative for EdgeValueDlambda {
        fn rhs_dq(&self, _s: f64, _y: &[f64], _p: &[f64], _out: &mut [f64]) {}
        fn bc_left_dq(&self, _ya: &[f64], _p: &[f64], _out: &mut [f64]) {}
        fn bc_right_dq(&self, _yb: &[f64], _p: &[f64], out: &mut [f64]) {
            out[0] = -1.0;
        }
    }
    struct EdgeValueFamily;
    impl Family for EdgeValueFamily {
        type Problem = EdgeValue;
        type Derivative = EdgeValueDlambda;
        fn problem(&self, lambda: f64) -> EdgeValue {
            EdgeValue { lambda }
        }
        fn derivative(&self, _lambda: f64) -> EdgeValueDlambda {
            EdgeValueDlambda
        }
    }
    fn edge_lambda(c: f64) -> f64 {
        2.0f64.ln() + 2.0 * (c / c.cosh()).ln()
    }
    fn edge_exact(c: f64, s: f64) -> f64 {
        (2.0 * c * c).ln() - 2.0 * (c * s).cosh().ln()
    }

    #[test]
    fn fold_of_a_boundary_condition() {
        let mut c_fold = 1.2f64;
        for _ in 0..50 {
            c_fold -=
                (c_fold * c_fold.tanh() - 1.0) / (c_fold.tanh() + c_fold / c_fold.cosh().powi(2));
        }
        let fold_exact = edge_lambda(c_fold);
        let c0 = 0.5;
        let x = uniform(0.0, 1.0, 21);
        let y = x
            .iter()
            .flat_map(|&s| [edge_exact(c0, s), -2.0 * c0 * (c0 * s).tanh()])
            .collect();
        let start = Solution::guess(x, y, vec![], 2).unwrap();
        let lambda0 = edge_lambda(c0);
        let opts = ArclengthOptions {
            stop_after_arclength: 3.0,
            ..tight()
        };
        let t = std::time::Instant::now();
        let branch = arclength(&EdgeValueFamily, start, lambda0, 1.0, &opts, |p| {
            print_point(p);
            ControlFlow::Continue(())
        })
        .unwrap();
        eprintln!(
            "edge value: {:?} {:?} in {:?}",
            branch.stop,
            branch.folds,
            t.elapsed()
        );
        assert_eq!(branch.stop, StopReason::Arclength);
        assert_eq!(branch.folds.len(), 1);
        let fold = branch.folds[0];
        let err = fold.lambda - fold_exact;
        eprintln!("edge-value fold λ {} error {err:e}", fold.lambda);
        assert!(err.abs() <= 1e-8, "{err:e}");
        // At the fold, y(0) = ln(2c²) with c tanh c = 1.
        let y0 = branch.points[fold.point_index].solution.eval(0.0)[0];
        assert!((y0 - edge_exact(c_fold, 0.0)).abs() < 1e-7, "y(0) = {y0}");
        // The last point is past the fold (c > c_f): against the closed form.
        let last = branch.points.last().unwrap();
        assert!(last.dlambda_dsigma < 0.0);
        let (mut lo, mut hi) = (c_fold, 20.0);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if edge_lambda(mid) > last.lambda {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let c = 0.5 * (lo + hi);
        let e = (0..=50)
            .map(|i| i as f64 / 50.0)
            .map(|s| (last.solution.eval(s)[0] - edge_exact(c, s)).abs())
            .fold(0.0, f64::max);
        eprintln!(
            "edge value past the fold: λ = {}, c = {c}, error {e:e}",
            last.lambda
        );
        assert!(c > c_fold + 0.3 && e < 1e-9, "c = {c}, error {e:e}");
        check_points(&EdgeValueFamily, &branch);
    }

    fn lower_error(p: &BranchPoint) -> f64 {
        (0..=50)
            .map(|i| i as f64 / 50.0)
            .map(|s| (p.solution.eval(s)[0] - bratu_exact(p.lambda, false, s)).abs())
            .fold(0.0, f64::max)
    }

    #[test]
    fn traces_stop_on_lambda_bounds() {
        // Up the lower branch to λ = 2: landed exactly, on the lower branch.
        let opts = ArclengthOptions {
            lambda_bounds: (-1.0, 2.0),
            ..tight()
        };
        let branch = arclength(&BratuFamily, bratu_start(), 0.0, 1.0, &opts, |_| {
            ControlFlow::Continue(())
        })
        .unwrap();
        assert_eq!(
            branch.stop,
            StopReason::LambdaBound {
                bound: 2.0,
                landed: true
            }
        );
        assert!(branch.folds.is_empty());
        let n = branch.points.len();
        let (last, before) = (&branch.points[n - 1], &branch.points[n - 2]);
        assert_eq!(last.lambda, 2.0);
        assert!(last.arclength > before.arclength && before.lambda < 2.0);
        assert!(last.dlambda_dsigma > 0.0);
        assert!(lower_error(last) < 1e-10, "{:e}", lower_error(last));
        // Its arclength is the pseudo-arclength projection on the previous tangent: the
        // chord length to within the curvature's second-order term.
        let chord = (last.lambda - before.lambda) / before.dlambda_dsigma;
        assert!((last.arclength - before.arclength - chord).abs() < 0.05 * chord);
        check_points(&BratuFamily, &branch);

        // Down from λ = 0 (y < 0 for λ < 0) to λ = −0.5.
        let opts = ArclengthOptions {
            lambda_bounds: (-0.5, 10.0),
            ..tight()
        };
        let branch = arclength(&BratuFamily, bratu_start(), 0.0, -1.0, &opts, |_| {
            ControlFlow::Continue(())
        })
        .unwrap();
        assert_eq!(
            branch.stop,
            StopReason::LambdaBound {
                bound: -0.5,
                landed: true
            }
        );
        let last = branch.points.last().unwrap();
        assert_eq!(last.lambda, -0.5);
        assert!(last.dlambda_dsigma < 0.0 && last.solution.eval(0.5)[0] < 0.0);
        check_points(&BratuFamily, &branch);

        // A bound just below the fold (λ_f − 1.3e-4): the trace must not pass the fold; it
        // stops at the bound on the lower branch. (The step from λ = 3.45 crosses the fold
        // and ends at λ = 3.51369 < hi, inside the bounds: the located fold is outside, and
        // the trace lands from the point before it.)
        let hi = 3.5137;
        let opts = ArclengthOptions {
            lambda_bounds: (-1.0, hi),
            ..tight()
        };
        let branch = arclength(&BratuFamily, bratu_start(), 0.0, 1.0, &opts, |_| {
            ControlFlow::Continue(())
        })
        .unwrap();
        eprintln!("bound below the fold: {:?}", branch.stop);
        assert!(branch.folds.is_empty());
        assert!(matches!(branch.stop, StopReason::LambdaBound { bound, .. } if bound == hi));
        let last = branch.points.last().unwrap();
        assert!(last.lambda <= hi && last.dlambda_dsigma > 0.0);
        assert!(lower_error(last) < 1e-9, "{:e}", lower_error(last));
    }

    #[test]
    fn callback_and_point_limits_stop_the_trace() {
        let mut seen = Vec::new();
        let branch = arclength(&BratuFamily, bratu_start(), 0.0, 1.0, &tight(), |p| {
            seen.push(p.lambda);
            if seen.len() == 3 {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        })
        .unwrap();
        assert_eq!(branch.stop, StopReason::Callback);
        assert_eq!(branch.points.len(), 3);
        let lambdas: Vec<f64> = branch.points.iter().map(|p| p.lambda).collect();
        assert_eq!(lambdas, seen);
        assert!(lambdas[0] == 0.0 && lambdas[1] > 0.0 && lambdas[2] > lambdas[1]);

        let opts = ArclengthOptions {
            max_points: 4,
            ..tight()
        };
        let branch = arclength(&BratuFamily, bratu_start(), 0.0, 1.0, &opts, |_| {
            ControlFlow::Continue(())
        })
        .unwrap();
        assert_eq!(branch.stop, StopReason::MaxPoints);
        assert_eq!(branch.points.len(), 4);
    }

    /// Bratu, with solutions admissible only up to λ = 1 (standing in for a physical limit
    /// the trace cannot step past).
    struct Capped;
    impl Family for Capped {
        type Problem = Bratu;
        type Derivative = BratuDlambda;
        fn problem(&self, lambda: f64) -> Bratu {
            Bratu { lambda }
        }
        fn derivative(&self, _lambda: f64) -> BratuDlambda {
            BratuDlambda
        }
        fn admissible(&self, lambda: f64, _sol: &Solution) -> bool {
            lambda <= 1.0
        }
    }

    #[test]
    fn a_step_below_the_minimum_is_an_error_saying_where() {
        let opts = ArclengthOptions {
            initial_step: 0.2,
            min_step: 0.05,
            ..Default::default()
        };
        let err = arclength(&Capped, bratu_start(), 0.0, 1.0, &opts, |_| {
            ControlFlow::Continue(())
        })
        .unwrap_err();
        let text = err.to_string();
        match err {
            ArclengthError::Stalled {
                lambda,
                arclength,
                step,
                cause,
                branch,
            } => {
                // The last accepted point is within one minimum step (in λ, λ̇ < 1) of λ = 1.
                assert!((1.0 - opts.min_step..=1.0).contains(&lambda), "{lambda}");
                assert_eq!(step, opts.min_step);
                assert_eq!(cause, BvpError::Inadmissible);
                let last = branch.points.last().unwrap();
                assert_eq!((last.lambda, last.arclength), (lambda, arclength));
                assert!(arclength > 1.0);
                assert!(text.contains("stalled at λ = ") && text.contains("arclength"));
            }
            other => panic!("{other}"),
        }
        // Inconsistent input is refused before any solve.
        for (direction, opts) in [
            (0.0, ArclengthOptions::default()),
            (
                1.0,
                ArclengthOptions {
                    lambda_bounds: (1.0, 2.0),
                    ..Default::default()
                },
            ),
            (
                1.0,
                ArclengthOptions {
                    min_step: 1.0,
                    ..Default::default()
                },
            ),
        ] {
            let r = arclength(&BratuFamily, bratu_start(), 0.0, direction, &opts, |_| {
                ControlFlow::Continue(())
            });
            assert!(matches!(r, Err(ArclengthError::Invalid(_))), "{r:?}");
        }
    }
}
