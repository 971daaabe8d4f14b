//! Following a cell's equilibria through folds (docs/model.md §9): pseudo-arclength
//! continuation in the moment or the pressure ([`trace`]), the largest moment a cell carries
//! on its natural branch ([`fold_moment`]) and the number of unstable directions of each state.
//!
//! The numerical method is [`turgor_bvp::arclength`] (no physics there): the load becomes an
//! unknown, the branch is parametrized by its pseudo-arclength, and limit points (folds) are
//! detected by the sign change of `dλ/dσ` and located to solver accuracy. Here the family is
//! the whole cell (no mirror-symmetry reduction: a moment or an asymmetric mode breaks it) in
//! the moment `μ/(Ȳ L̄)` or the pressure `𝒫`, every other datum fixed.
//!
//! **Stability** (consistent closure only). Under load control the consistent cell is a
//! gradient system, `Π = U − p A − μ β` (docs/model.md §3.2, §9.2), with `A` conjugate to `p`
//! and `β = 2φ` to `μ`. The number of unstable directions changes by one at each simple fold,
//! up if `dD/dσ · dλ/dσ > 0` just before it and down otherwise (Maddocks 1987,
//! [`turgor_bvp::arclength::unstable_directions`]; `D = 2φ` for the moment, `A` for the
//! pressure). The count starts at 0: the start is reached from the stress-free flaccid cell
//! (the energy's minimum, `Π = 0`) by natural-parameter continuation, which never passes a
//! fold. Branch points (symmetry-breaking bifurcations) are not detected; the count assumes
//! there are none on the path. The paper's closure has no energy: its states get no count.
//!
//! **Validity at folds.** Some folds are a surface wall buckling at a small rotation; others
//! sit where the walls touch or cross, which the model (rods that may pass through each
//! other) does not forbid. Each located fold carries the validity checks of its state
//! ([`crate::validity`]): a fold past wall contact is the model's fold, not the cell's.

use std::ops::ControlFlow;

use crate::closure::Closure;
use crate::error::{ConvergenceError, Error, InputError};
use crate::model::{Datum, PHI};
use crate::solve::{branch_equilibrium, loaded_state, Equilibrium, LoadFamily, SolveOptions};
use crate::validity::Warning;
use crate::walls::{Cell, Load};
pub use turgor_bvp::arclength::FoldKind;
use turgor_bvp::arclength::{
    arclength, first_branch_point, unstable_directions, ArclengthError, ArclengthOptions, Branch,
    StopReason,
};
use turgor_bvp::continuation::Family;
use turgor_bvp::solver::Linearization;

/// The load a trace varies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Vary {
    /// The applied moment `μ̂ = μ/(Ȳ L_L)` at fixed pressure.
    Moment,
    /// The pressure `𝒫 = p L̄/Ȳ` at fixed moment.
    Pressure,
}

impl Vary {
    fn datum(self) -> Datum {
        match self {
            Vary::Moment => Datum::Moment,
            Vary::Pressure => Datum::Pressure,
        }
    }

    /// The name of the varied load in messages.
    pub fn name(self) -> &'static str {
        match self {
            Vary::Moment => "moment μ̂ = μ/(Ȳ L_L)",
            Vary::Pressure => "pressure 𝒫",
        }
    }
}

/// Options of [`trace`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TraceOptions {
    /// The load varied.
    pub vary: Vary,
    /// The sign of the first change of the load (+1 or −1).
    pub direction: f64,
    /// The trace stops when the load (`μ̂` or `𝒫`) leaves `[lo, hi]` (landing on the bound).
    pub range: (f64, f64),
    /// Largest number of points (folds included).
    pub max_points: usize,
    /// Stop after this many folds (with the point past the last one).
    pub max_folds: Option<usize>,
    /// The solver's options (tolerances, node budget, the model variant).
    pub solve: SolveOptions,
}

/// Largest number of points of a trace.
pub const MAX_TRACE_POINTS: usize = 100_000;

impl TraceOptions {
    /// Check the options.
    pub fn validate(&self) -> Result<(), InputError> {
        self.solve.validate()?;
        if self.direction != 1.0 && self.direction != -1.0 {
            return Err(InputError::range("direction", self.direction, "+1 or −1"));
        }
        let (lo, hi) = self.range;
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(InputError::Config(format!(
                "the trace's range [{lo}, {hi}] must be finite with lo < hi"
            )));
        }
        if self.vary == Vary::Pressure && lo < 0.0 {
            return Err(InputError::range(
                "range (pressure)",
                lo,
                "≥ 0 (the model has no negative pressures)",
            ));
        }
        if !(2..=MAX_TRACE_POINTS).contains(&self.max_points) {
            return Err(InputError::range(
                "max_points",
                self.max_points as f64,
                format!("an integer in [2, {MAX_TRACE_POINTS}]"),
            ));
        }
        Ok(())
    }
}

/// One state of a traced branch.
#[derive(Debug, Clone, PartialEq)]
pub struct TracePoint {
    /// The varied load: `μ̂ = μ/(Ȳ L_L)` or `𝒫` (that of [`Self::equilibrium`], the state on
    /// the bisected mesh: within the error estimate of the trace's own value).
    pub load_hat: f64,
    /// Pseudo-arclength from the start (the continuation's inner product, docs/model.md §9.1).
    pub arclength: f64,
    /// `Some` at a located fold (a maximum or a minimum of the load along the branch).
    pub fold: Option<FoldKind>,
    /// The number of unstable directions under load control (consistent closure); `None` for
    /// the paper's closure, which has no energy, or when the count could not be followed
    /// ([`Trace::stability_note`]).
    pub unstable_directions: Option<usize>,
    /// The total potential energy `Π/(Ȳ L̄)` under load control (docs/model.md §3.6;
    /// consistent closure only): past a fold, the unstable branch lies above the stable one at
    /// the same load, by the energy barrier of a snap-through.
    pub energy: Option<f64>,
    /// The state's outputs, with their error estimate (no moduli: they are infinite at folds).
    pub equilibrium: Equilibrium,
}

/// A located fold of a trace.
#[derive(Debug, Clone, PartialEq)]
pub struct Fold {
    /// The load at the fold (`μ̂` or `𝒫`).
    pub load_hat: f64,
    /// Its index in [`Trace::points`].
    pub point: usize,
    /// A maximum or a minimum of the load along the branch.
    pub kind: FoldKind,
    /// The validity checks of the fold's state (wall crossing, strain): empty for a fold of
    /// the cell; a crossing makes it a fold of the model only.
    pub warnings: Vec<Warning>,
}

impl Fold {
    /// Whether the walls touch or cross at the fold (the model's fold, not the cell's).
    pub fn past_contact(&self) -> bool {
        self.warnings.iter().any(Warning::is_contact)
    }
}

/// A traced branch.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// The load varied.
    pub vary: Vary,
    /// The states in order of arclength, folds included.
    pub points: Vec<TracePoint>,
    /// The located folds.
    pub folds: Vec<Fold>,
    /// Why the trace ended (a bound, the point or fold budget, or the place where the branch
    /// could not be followed further and why).
    pub stop: String,
    /// Whether the trace ended as asked (a bound, the point or fold budget) rather than where
    /// the branch could not be followed.
    pub complete: bool,
    /// Why the stability column is empty, if it is.
    pub stability_note: Option<String>,
}

/// The load's scale: `λ` of the family (the model's `μ/(Ȳ L̄)` or `𝒫`) per user unit.
fn load_scale(cell: &Cell, vary: Vary) -> f64 {
    match vary {
        Vary::Moment => cell.lateral.length / cell.mean_length(),
        Vary::Pressure => 1.0,
    }
}

/// Follow the equilibrium branch of `cell` from its state under `load` (reached as [`solve`]
/// does: pressure from the flaccid cell, then moment) in the load `opts.vary`, through folds,
/// until the load leaves `opts.range` or a budget is reached. `on_point(count, load_hat)` is
/// called for each point found and may stop the trace by returning an error (Ctrl-C).
///
/// When the branch cannot be followed further (the continuation stalls: walls reaching
/// `|φ| = π/2`, an unbounded inflation…), the points found are returned with
/// [`Trace::complete`] false and [`Trace::stop`] saying where and why.
///
/// [`solve`]: crate::solve()
pub fn trace(
    cell: &Cell,
    load: &Load,
    opts: &TraceOptions,
    mut on_point: impl FnMut(usize, f64) -> Result<(), Error>,
) -> Result<Trace, Error> {
    trace_with(cell, load, opts, |p| match p {
        Progress::Point { count, load_hat } => on_point(count, load_hat),
        Progress::Evaluated { .. } => Ok(()),
    })
}

/// The progress of a trace, for [`trace_with`]'s callback.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Progress {
    /// The continuation found its `count`-th point (from 0), at the load `load_hat`.
    Point {
        /// Points found before this one.
        count: usize,
        /// The point's load (`μ̂` or `𝒫`).
        load_hat: f64,
    },
    /// The outputs (with their error estimate) of point `index` of `total` are computed: the
    /// second phase, once the branch is found.
    Evaluated {
        /// The point's index.
        index: usize,
        /// The number of points found.
        total: usize,
    },
}

/// [`trace`] with a callback told of both phases ([`Progress`]): the continuation, then the
/// outputs of each point found (the longer phase at tight error targets). An error returned in
/// either phase stops the trace, which returns the points evaluated until then with
/// [`Trace::complete`] false (Ctrl-C at any time).
pub fn trace_with(
    cell: &Cell,
    load: &Load,
    opts: &TraceOptions,
    mut on_progress: impl FnMut(Progress) -> Result<(), Error>,
) -> Result<Trace, Error> {
    opts.validate()?;
    let (model, start) = loaded_state(cell, load, &opts.solve)?;
    let scale = load_scale(cell, opts.vary);
    let family = LoadFamily {
        base: model,
        datum: opts.vary.datum(),
    };
    let (lo, hi) = opts.range;
    let (branch, stop, complete) = follow_branch(
        &family,
        start,
        opts.vary,
        scale,
        opts.direction,
        (lo * scale, hi * scale),
        (opts.max_points, opts.max_folds),
        &opts.solve,
        |count, load_hat| on_progress(Progress::Point { count, load_hat }),
    )?;
    assemble(
        cell,
        &family,
        &branch,
        opts,
        scale,
        (stop, complete),
        &mut on_progress,
    )
}

/// Trace `family` (in `vary`, `λ = scale × load_hat`) from its converged state `start` at the
/// family's base load: the branch, why it ended (text) and whether as asked. `budget`: the
/// largest number of points and of folds.
#[allow(clippy::too_many_arguments)]
fn follow_branch(
    family: &LoadFamily,
    start: turgor_bvp::Solution,
    vary: Vary,
    scale: f64,
    direction: f64,
    bounds: (f64, f64),
    budget: (usize, Option<usize>),
    solve: &SolveOptions,
    mut on_point: impl FnMut(usize, f64) -> Result<(), Error>,
) -> Result<(Branch, String, bool), Error> {
    let lambda0 = match vary {
        Vary::Moment => family.base.moment,
        Vary::Pressure => family.base.pressure,
    };
    let aopts = trace_arclength_options(bounds, budget, solve.solver());
    let mut count = 0;
    let mut stopped = None;
    let traced = arclength(
        family,
        start,
        lambda0,
        direction,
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
    trace_outcome(
        traced,
        stopped,
        vary.name(),
        scale,
        lambda0,
        "at |φ| → π/2, w → 0 or t → 0 the cell turns inside out (the model's admissible set \
         ends), else try a tighter --tol",
    )
}

/// The arclength options of a trace (of a cell or a chain): `λ` within `bounds`, at most
/// `budget = (points, folds)`, corrector solves with `solver`.
pub(crate) fn trace_arclength_options(
    bounds: (f64, f64),
    budget: (usize, Option<usize>),
    solver: turgor_bvp::SolverOptions,
) -> ArclengthOptions {
    ArclengthOptions {
        initial_step: 1e-2,
        max_step: 0.1,
        min_step: 1e-8,
        max_points: budget.0,
        lambda_bounds: bounds,
        max_folds: budget.1,
        solver,
        ..ArclengthOptions::default()
    }
}

/// A finished trace (of a cell or a chain) in the load `name` (`λ = scale × load_hat`, from
/// `λ₀`): the branch, why it ended (text) and whether as asked. `stopped`: the callback's
/// error, if it stopped the trace; `stall_hint`: what a stalled branch may mean.
pub(crate) fn trace_outcome<S: std::fmt::Debug, T: std::fmt::Debug>(
    traced: Result<Branch<S, T>, ArclengthError<S, T>>,
    stopped: Option<Error>,
    name: &'static str,
    scale: f64,
    lambda0: f64,
    stall_hint: &str,
) -> Result<(Branch<S, T>, String, bool), Error> {
    Ok(match traced {
        Ok(branch) if branch.stop == StopReason::Callback => {
            let why = stopped.map_or_else(|| "stopped".to_string(), |e| e.to_string());
            (branch, format!("stopped by the caller: {why}"), false)
        }
        Ok(branch) => {
            let stop = match branch.stop {
                StopReason::MaxPoints => format!("{} points (the budget)", branch.points.len()),
                StopReason::LambdaBound { bound, .. } => {
                    format!("the {name} reached {:.6e}", bound / scale)
                }
                StopReason::MaxFolds => format!("{} fold(s) (the budget)", branch.folds.len()),
                StopReason::Arclength | StopReason::Callback => "stopped".into(),
            };
            (branch, stop, true)
        }
        Err(ArclengthError::Stalled {
            lambda,
            arclength,
            cause,
            branch,
            ..
        }) => (
            *branch,
            format!(
                "the branch could not be followed beyond {name} = {:.6e} (arclength \
                 {arclength:.4e}): {cause}; {stall_hint}",
                lambda / scale
            ),
            false,
        ),
        Err(ArclengthError::FoldLocation {
            lambda,
            cause,
            branch,
            ..
        }) => (
            *branch,
            format!(
                "a fold after {name} = {:.6e} could not be located: {cause}; try a tighter --tol",
                lambda / scale
            ),
            false,
        ),
        Err(e) => {
            return Err(Error::Convergence(ConvergenceError {
                what: name,
                reached: lambda0 / scale,
                target: lambda0 / scale,
                attempted: lambda0 / scale,
                step: 0.0,
                residual: f64::NAN,
                cause: e.to_string(),
                suggestion: "a tighter --tol or a larger --max-nodes".into(),
                fold: None,
            }))
        }
    })
}

/// The first fold in the moment (the model's `μ/(Ȳ L̄)`) of the branch from the converged
/// state `sol` of `model` towards `direction` (±1), within `|μ| ≤ bound`; `None` if there
/// is none there or it cannot be found. For the messages of a failed moment continuation.
pub(crate) fn first_moment_fold(
    model: &crate::model::CellModel,
    sol: &turgor_bvp::Solution,
    direction: f64,
    bound: f64,
    opts: &SolveOptions,
) -> Option<f64> {
    let family = LoadFamily {
        base: *model,
        datum: Datum::Moment,
    };
    let (branch, _, _) = follow_branch(
        &family,
        sol.clone(),
        Vary::Moment,
        1.0,
        direction,
        (-bound, bound),
        (2000, Some(1)),
        opts,
        |_, _| Ok(()),
    )
    .ok()?;
    branch.folds.first().map(|f| f.lambda)
}

/// The outputs, folds and stability counts of a traced `branch` (`ended`: why the
/// continuation ended and whether as asked). `on_progress` is told of each point evaluated and
/// may stop the evaluation (the points evaluated until then are the trace).
fn assemble(
    cell: &Cell,
    family: &LoadFamily,
    branch: &Branch,
    opts: &TraceOptions,
    scale: f64,
    ended: (String, bool),
    on_progress: &mut impl FnMut(Progress) -> Result<(), Error>,
) -> Result<Trace, Error> {
    let (mut stop, mut complete) = ended;
    let mut points = Vec::with_capacity(branch.points.len());
    for (index, pt) in branch.points.iter().enumerate() {
        let equilibrium = match branch_equilibrium(cell, family, pt, &opts.solve) {
            Ok(eq) => eq,
            // The first state without outputs ends the trace (the branch runs into a
            // singular geometry, e.g. |φ| → π/2 where the closing relations divide by cos φ).
            Err(e) if !points.is_empty() => {
                stop = format!(
                    "the state at {} = {:.6e} has no reliable outputs ({e}); the branch \
                     approaches a singular geometry (|φ| = {:.6} → π/2: lateral walls lying flat)",
                    opts.vary.name(),
                    pt.lambda / scale,
                    pt.solution.p[PHI].abs()
                );
                complete = false;
                break;
            }
            Err(e) => return Err(e),
        };
        // The reported state is the bisected mesh's (its load moved by the discretization
        // error from the trace's `λ`).
        let load_hat = match opts.vary {
            Vary::Moment => equilibrium.moment_hat,
            Vary::Pressure => equilibrium.pressure_hat,
        };
        let energy = match opts.solve.variant.closure {
            Closure::Paper => None,
            Closure::Consistent => Some(equilibrium.energy()?.total),
        };
        points.push(TracePoint {
            load_hat,
            arclength: pt.arclength,
            fold: None,
            unstable_directions: None,
            energy,
            equilibrium,
        });
        let total = branch.points.len();
        if let Err(e) = on_progress(Progress::Evaluated { index, total }) {
            stop = format!(
                "stopped by the caller after {} of {total} points: {e}",
                index + 1
            );
            complete = false;
            break;
        }
    }
    let mut folds = Vec::with_capacity(branch.folds.len());
    let evaluated = points.len();
    for f in branch.folds.iter().filter(|f| f.point_index < evaluated) {
        let p = &mut points[f.point_index];
        p.fold = Some(f.kind);
        folds.push(Fold {
            load_hat: p.load_hat,
            point: f.point_index,
            kind: f.kind,
            warnings: p.equilibrium.warnings(),
        });
    }
    let stability_note = if opts.solve.variant.closure == Closure::Paper {
        Some("the paper's closure has no energy: stability is not defined".to_string())
    } else {
        // The conjugate of the load in Π = U − p A − μ β (the positive factors of the
        // dimensionless scales do not change signs): β = 2φ, or the area.
        let conjugate: Vec<(f64, f64)> = branch
            .points
            .iter()
            .zip(&points)
            .map(|(b, t)| {
                let d = match opts.vary {
                    Vary::Moment => 2.0 * b.solution.p[PHI],
                    Vary::Pressure => t.equilibrium.area_hat,
                };
                (b.arclength, d)
            })
            .collect();
        let lookup = |pt: &turgor_bvp::arclength::BranchPoint| {
            conjugate
                .binary_search_by(|(s, _)| s.total_cmp(&pt.arclength))
                .map_or(f64::NAN, |i| conjugate[i].1)
        };
        // A branch point (the sign of the Newton matrix's determinant changing without a
        // fold, docs/model.md §9.2) ends the count.
        let branch_point = first_branch_point(branch, points.len(), |pt| {
            Linearization::new(&family.problem(pt.lambda), &pt.solution)
                .ok()
                .map(|lin| lin.det_sign())
        });
        match unstable_directions(branch, lookup, 0) {
            Ok(counts) => {
                let end = branch_point.map_or(points.len(), |(_, after)| after);
                for (p, c) in points.iter_mut().zip(counts).take(end) {
                    p.unstable_directions = Some(c);
                }
                branch_point.map(|(before, after)| {
                    branch_point_note(
                        opts.vary.name(),
                        points[before].load_hat,
                        points[after].load_hat,
                    )
                })
            }
            Err(e) => Some(format!("the stability count could not be followed: {e}")),
        }
    };
    Ok(Trace {
        vary: opts.vary,
        points,
        folds,
        stop,
        complete,
        stability_note,
    })
}

/// The stability note of a trace with a branch point between the loads `before` and `after`
/// of the load `name` (single cells and chains alike).
pub(crate) fn branch_point_note(name: &str, before: f64, after: f64) -> String {
    format!(
        "a branch point lies between {name} = {before:.6e} and {after:.6e} (the determinant of \
         the Newton matrix changes sign there without a fold): past it the count is not given"
    )
}

/// The largest number of points of [`fold_moment`]'s search.
const FOLD_SEARCH_POINTS: usize = 2000;

/// The search bound of [`fold_moment`]: moments `μ̂ = μ/(Ȳ L_L)` up to this.
pub const FOLD_MOMENT_BOUND: f64 = 1.0;

/// The result of [`fold_moment`].
#[derive(Debug, Clone, PartialEq)]
pub struct FoldMoment {
    /// `μ̂ = μ/(Ȳ L_L)` at the first fold, if there is one below [`FOLD_MOMENT_BOUND`].
    pub moment_hat: Option<f64>,
    /// The fold's state (outputs with their error estimate).
    pub equilibrium: Option<Equilibrium>,
    /// The validity checks at the fold (wall contact makes it the model's fold).
    pub warnings: Vec<Warning>,
    /// How far the search went and why it ended, when there is no fold.
    pub note: Option<String>,
}

/// The fold moment of `cell` at `pressure` (Pa): `μ̂ = μ/(Ȳ L_L)` at the first fold of the
/// branch from `μ = 0` towards positive `μ` — the largest moment the cell carries on its
/// natural branch (a wilting leaf's strength). Searched up to [`FOLD_MOMENT_BOUND`]; `None` if
/// the branch reaches the bound, or leaves the admissible set, first (the note says which).
pub fn fold_moment(cell: &Cell, pressure: f64, opts: &SolveOptions) -> Result<FoldMoment, Error> {
    fold_moment_with(cell, pressure, opts, |_| Ok(()))
}

/// [`fold_moment`] with the callback of [`trace_with`], which may stop the search by
/// returning an error (Ctrl-C); the search then ends without a fold unless it has found one
/// (the note says it was stopped).
pub fn fold_moment_with(
    cell: &Cell,
    pressure: f64,
    opts: &SolveOptions,
    mut on_progress: impl FnMut(Progress) -> Result<(), Error>,
) -> Result<FoldMoment, Error> {
    let load = Load {
        pressure,
        moment: 0.0,
    };
    TraceOptions {
        vary: Vary::Moment,
        direction: 1.0,
        range: (-FOLD_MOMENT_BOUND, FOLD_MOMENT_BOUND),
        max_points: FOLD_SEARCH_POINTS,
        max_folds: Some(1),
        solve: *opts,
    }
    .validate()?;
    let (model, start) = loaded_state(cell, &load, opts)?;
    let scale = load_scale(cell, Vary::Moment);
    let family = LoadFamily {
        base: model,
        datum: Datum::Moment,
    };
    let mut stopped = false;
    let (branch, stop, _) = follow_branch(
        &family,
        start,
        Vary::Moment,
        scale,
        1.0,
        (-FOLD_MOMENT_BOUND * scale, FOLD_MOMENT_BOUND * scale),
        (FOLD_SEARCH_POINTS, Some(1)),
        opts,
        |count, load_hat| {
            let r = on_progress(Progress::Point { count, load_hat });
            stopped |= r.is_err();
            r
        },
    )?;
    // Only the fold's own state is evaluated (outputs and error estimate on the refined mesh).
    match branch.folds.first() {
        Some(f) if !stopped => {
            let eq = branch_equilibrium(cell, &family, &branch.points[f.point_index], opts)?;
            on_progress(Progress::Evaluated { index: 0, total: 1 })?;
            Ok(FoldMoment {
                moment_hat: Some(eq.moment_hat),
                warnings: eq.warnings(),
                equilibrium: Some(eq),
                note: None,
            })
        }
        _ => Ok(FoldMoment {
            moment_hat: None,
            equilibrium: None,
            warnings: vec![],
            note: Some(if stopped {
                format!("the search for a fold was {stop}")
            } else {
                format!("no fold up to μ̂ = {FOLD_MOMENT_BOUND}: {stop}")
            }),
        }),
    }
}
