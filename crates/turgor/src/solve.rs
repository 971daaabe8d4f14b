//! Solving the cell: continuation in pressure from the flaccid arcs (then in moment), the
//! bisected-mesh error estimate, and the exact effective bending modulus.

use crate::closure::Variant;
use crate::equilibrium::{
    scalars_of_walls, shape, Scalars, Shape, SolutionData, BOTH_WALLS, TOP_WALL_TWICE,
};
use crate::error::{ConvergenceError, Error, InputError};
use crate::flaccid::{flaccid_guess, flaccid_state, natural_curvatures};
use crate::model::{CellModel, Datum, ModelDerivative, PHI, T, W};
use crate::symmetric::{mirror_stages, reflect, HalfCellModel, HalfDerivative, MomentResponse};
use crate::walls::{Cell, Load};
use turgor_bvp::arclength::BranchPoint;
use turgor_bvp::continuation::MAX_PATH_DEFECT;
use turgor_bvp::mirk6::Linearization6;
use turgor_bvp::{
    continuation, BvpProblem, ContinuationError, ContinuationOptions, Family, Sensitivity,
    Solution, SolverOptions, StepScale,
};
use turgor_bvp::{Linearization, Linearized, Stages};

/// Options of a solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveOptions {
    /// RMS relative residual target of the 4th-order collocation solution on every interval
    /// (the mesh the continuation adapts; the reported values come from it and its
    /// bisection(s), refined until the error estimate meets `error_tol`). The default, 1e-4,
    /// with the default 6th-order outputs gives relative errors below 4e-10 on the Fig. 3
    /// sweep (see the convergence-study tests); it was 1e-7 until the fourth session and 1e-5
    /// in it (4th-order outputs), which meet the same `error_tol` at 2–5× the cost.
    pub tol: f64,
    /// Node budget of the mesh.
    pub max_nodes: usize,
    /// Nodes of the initial uniform mesh for the flaccid state.
    pub initial_nodes: usize,
    /// Target of the global error estimate: the reported solution's mesh is bisected until the
    /// estimate is below it (or the node budget is reached; the estimate is then reported).
    pub error_tol: f64,
    /// The order of the discretization the reported values come from.
    pub order: Order,
    /// The model solved: the paper's closure (default) or the consistent one, and the walls'
    /// natural curvature ([`Variant`], docs/model.md §3–4).
    pub variant: Variant,
}

/// The order of the discretization of the reported values ([`SolveOptions::order`]). The
/// continuation and its mesh adaptation always use the 4th-order scheme; the outputs then come
/// either from it (on the bisected mesh) or from the 6th-order MIRK6 scheme on the same meshes
/// ([`turgor_bvp::mirk6`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Order {
    /// 6th order when `error_tol` is below [`SIXTH_ORDER_BELOW`], else 4th: the faster of the
    /// two at that accuracy on the Fig. 3 sweep (fourth/fifth session measurements). A chain's
    /// outputs are the 6th order's at every `error_tol` (the faster there: docs/model.md
    /// §8.6).
    #[default]
    Auto,
    /// The 4th-order Lobatto IIIA collocation of the continuation.
    Fourth,
    /// MIRK6 (5-stage mono-implicit Runge–Kutta).
    Sixth,
}

/// [`Order::Auto`] uses the 6th-order scheme for error targets below this. Measured on the
/// Fig. 3 sweep (one core): at `error_tol` 1e-7 the 4th-order scheme takes 61 ms, the 6th 73
/// ms; at 1e-8, 100 ms and 77 ms; at 1e-9, 188 ms and 87 ms.
pub const SIXTH_ORDER_BELOW: f64 = 3e-8;

/// Smallest [`SolveOptions::tol`] (below about 1e-10 the node budget may not suffice).
pub const MIN_TOL: f64 = 1e-13;

/// Smallest [`SolveOptions::error_tol`]: the round-off of the outputs in double precision
/// (their differences between meshes stop falling near 1e-14).
pub const MIN_ERROR_TOL: f64 = 1e-14;

impl Default for SolveOptions {
    fn default() -> Self {
        Self {
            tol: 1e-4,
            max_nodes: 20_000,
            initial_nodes: 21,
            error_tol: 1e-9,
            order: Order::Auto,
            variant: Variant::PAPER,
        }
    }
}

impl SolveOptions {
    /// Check the options.
    pub fn validate(&self) -> Result<(), InputError> {
        if !(self.tol.is_finite() && self.tol >= MIN_TOL && self.tol <= 1e-2) {
            return Err(InputError::range("tol", self.tol, "in [1e-13, 1e-2]"));
        }
        if self.max_nodes < 10 || self.max_nodes > 10_000_000 {
            return Err(InputError::range(
                "max_nodes",
                self.max_nodes as f64,
                "in [10, 1e7]",
            ));
        }
        if !(self.error_tol.is_finite() && (MIN_ERROR_TOL..=1.0).contains(&self.error_tol)) {
            return Err(InputError::range(
                "error_tol",
                self.error_tol,
                "in [1e-14, 1] (below 1e-14, double-precision round-off in the outputs is \
                 larger than the target)",
            ));
        }
        if self.initial_nodes < 3 || self.initial_nodes > self.max_nodes {
            return Err(InputError::range(
                "initial_nodes",
                self.initial_nodes as f64,
                "in [3, max_nodes]",
            ));
        }
        Ok(())
    }

    /// Whether a single cell's reported values come from the 6th-order scheme (a chain's:
    /// unless `order` is [`Order::Fourth`]).
    pub fn sixth_order(&self) -> bool {
        match self.order {
            Order::Auto => self.error_tol < SIXTH_ORDER_BELOW,
            Order::Fourth => false,
            Order::Sixth => true,
        }
    }

    pub(crate) fn solver(&self) -> SolverOptions {
        SolverOptions {
            tol: self.tol,
            max_nodes: self.max_nodes,
            ..SolverOptions::default()
        }
    }
}

/// A converged equilibrium with its outputs (docs/model.md §5), dimensional and dimensionless.
///
/// Dimensionless outputs follow docs/model.md §4–5: `ŵ = w/L̄`, `t̂ = t/L_L`, `Â = area/(L_L L̄)`,
/// `κ̂_eff = L_L κ_eff`, `B̂_eff = B_eff / (Y L_L²/2)` (symmetric cells only), where `L̄` is the
/// mean surface-wall length (`L` for a symmetric cell).
#[derive(Debug, Clone, PartialEq)]
pub struct Equilibrium {
    /// The cell.
    pub cell: Cell,
    /// The load.
    pub load: Load,
    /// `𝒫 = p L̄ / Ȳ`.
    pub pressure_hat: f64,
    /// `μ̂ = μ / (Ȳ L_L)`.
    pub moment_hat: f64,
    /// Lateral-wall angle `φ` (rad).
    pub phi: f64,
    /// Cell width `w` (m).
    pub w: f64,
    /// Deformed lateral-wall length `t` (m).
    pub t: f64,
    /// Enclosed area per unit depth (m²).
    pub area: f64,
    /// `ŵ = w / L̄`.
    pub w_hat: f64,
    /// `t̂ = t / L_L`.
    pub t_hat: f64,
    /// `Â = area / (L_L L̄)`.
    pub area_hat: f64,
    /// `ε_max = max |α − 1|` over both surface walls.
    pub strain_max: f64,
    /// `κ_eff = 2 sin φ / w` (1/m), positive when the cell curves downwards.
    pub kappa_eff: f64,
    /// `κ̂_eff = L_L κ_eff`.
    pub kappa_eff_hat: f64,
    /// Effective bending modulus `B_eff = (dκ_eff/dμ)⁻¹` at `μ = 0` (N·m, per unit depth):
    /// for a symmetric cell this is the paper's `lim μ w/(2φ)`. `None` at `μ ≠ 0`.
    pub b_eff: Option<f64>,
    /// `B̂_eff = B_eff / (Y L_L²/2)` for a symmetric cell at `μ = 0`.
    pub b_eff_hat: Option<f64>,
    /// Effective bulk modulus `K_2D = A (dA/dp)⁻¹` at `μ = 0` (Pa): the resistance of the
    /// enclosed area to pressure (docs/moduli.md).
    pub k2d: Option<f64>,
    /// `K̂_2D = K_2D L̄ / Ȳ`.
    pub k2d_hat: Option<f64>,
    /// Effective stretching modulus `Y_eff = w (dw/dτ)⁻¹` at `μ = 0` and fixed pressure (N/m):
    /// the resistance of the cell width to an applied in-plane tension `τ` (docs/moduli.md).
    pub y_eff: Option<f64>,
    /// `Ŷ_eff = Y_eff / Ȳ`.
    pub y_eff_hat: Option<f64>,
    /// Horizontal forces `T₊, T₋` between surface and lateral walls (N/m).
    pub tension: [f64; 2],
    /// Vertical forces `N₊, N₋` (N/m).
    pub shear: [f64; 2],
    /// Lateral-wall tension `T̃` (N/m).
    pub lateral_tension: f64,
    /// Estimated error of the outputs: the largest over `ŵ, t̂, Â, B̂_eff, K̂_2D, Ŷ_eff` (relative) and
    /// `φ, κ̂_eff, ε_max` (absolute) of `3 |q_h − q_{h/2}|/(2^p − 1)`: three times the
    /// Richardson estimate of the error of the reported (bisected-mesh) values of the order-p
    /// scheme ([`SolveOptions::order`]: `|Δ|/21` at 6th order, `|Δ|/5` at 4th; the factor 3 is
    /// a safety factor, see the convergence-study tests).
    pub error_estimate: f64,
    /// Mesh nodes of the reported solution.
    pub nodes: usize,
    model: CellModel,
    solution: Solution,
    /// Whether `solution` is the 6th-order scheme's (else the 4th-order one's).
    sixth_order: bool,
    /// RMS residual of the adapted mesh the reported (bisected-mesh) solution came from.
    adapted_residual: f64,
}

impl Equilibrium {
    /// The wall shapes (physical units, cell frame).
    pub fn shape(&self) -> Shape {
        shape(&self.model, &self.cell, &self.solution)
    }

    /// Largest relative ODE defect `|S'(s) − f(s, S(s))| / (1 + |f|)` of the reported solution's
    /// cubic interpolant, sampled at four interior points of every interval — an independent
    /// check of the solution (the solver's own residual control uses other points and the
    /// coarser mesh).
    pub fn max_defect(&self) -> f64 {
        use turgor_bvp::BvpProblem;
        let sol = &self.solution;
        let n = sol.n;
        let mut v = vec![0.0; n];
        let mut d = vec![0.0; n];
        let mut f = vec![0.0; n];
        let mut worst: f64 = 0.0;
        for i in 0..sol.nodes() - 1 {
            for t in [0.1, 0.3, 0.7, 0.9] {
                turgor_bvp::collocation::hermite(&sol.x, &sol.y, &sol.f, n, i, t, &mut v, &mut d);
                let s = sol.x[i] + t * (sol.x[i + 1] - sol.x[i]);
                self.model.rhs(s, &v, &sol.p, &mut f);
                for c in 0..n {
                    worst = worst.max((d[c] - f[c]).abs() / (1.0 + f[c].abs()));
                }
            }
        }
        worst
    }

    /// The discrete solution (dimensionless, see [`CellModel`]).
    pub fn solution(&self) -> &Solution {
        &self.solution
    }

    /// The dimensionless model solved.
    pub fn model(&self) -> &CellModel {
        &self.model
    }

    /// Scalar outputs as `(key, value)` pairs in a fixed order: the keys of the JSON and CSV
    /// output. Optional outputs that are not defined are `None`.
    pub fn record(&self) -> Vec<(&'static str, Option<f64>)> {
        let values = [
            Some(self.pressure_hat),
            Some(self.moment_hat),
            Some(self.phi),
            Some(self.t_hat),
            Some(self.w_hat),
            Some(self.area_hat),
            Some(self.strain_max),
            Some(self.kappa_eff_hat),
            self.b_eff_hat,
            self.k2d_hat,
            self.y_eff_hat,
            Some(self.error_estimate),
            Some(self.load.pressure),
            Some(self.load.moment),
            Some(self.w),
            Some(self.t),
            Some(self.area),
            Some(self.kappa_eff),
            self.b_eff,
            self.k2d,
            self.y_eff,
            Some(self.tension[0]),
            Some(self.tension[1]),
            Some(self.shear[0]),
            Some(self.shear[1]),
            Some(self.lateral_tension),
            Some(self.nodes as f64),
        ];
        Self::RECORD_KEYS.into_iter().zip(values).collect()
    }

    /// The keys of [`Equilibrium::record`], in order.
    pub const RECORD_KEYS: [&'static str; 27] = [
        "pressure",
        "moment",
        "phi",
        "t_hat",
        "w_hat",
        "area_hat",
        "strain_max",
        "kappa_eff_hat",
        "b_eff_hat",
        "k2d_hat",
        "y_eff_hat",
        "error_estimate",
        "p",
        "mu",
        "w",
        "t",
        "area",
        "kappa_eff",
        "b_eff",
        "k2d",
        "y_eff",
        "tension_top",
        "tension_bottom",
        "shear_top",
        "shear_bottom",
        "lateral_tension",
        "nodes",
    ];

    /// The factored Newton matrix of the whole-cell model at the reported discrete solution,
    /// of its scheme `L` (`L::SCHEME.order` must be [`Self::order`]).
    pub(crate) fn linearization<L: Linearized>(&self) -> Result<L, Error> {
        debug_assert_eq!(L::SCHEME.order as usize, self.order());
        L::new(&self.model, &self.solution)
            .map_err(|cause| singular_state(self.pressure_hat, self.adapted_residual, cause))
    }

    /// The order of the scheme of the reported values (4 or 6, [`SolveOptions::order`]).
    pub fn order(&self) -> usize {
        if self.sixth_order {
            6
        } else {
            4
        }
    }

    /// `dZ/d𝒫` of the reported discrete solution (one factorization and solve).
    fn pressure_sensitivity(&self) -> Result<turgor_bvp::Sensitivity, Error> {
        let d = ModelDerivative {
            model: self.model,
            datum: Datum::Pressure,
        };
        Ok(if self.sixth_order {
            self.linearization::<Linearization6>()?
                .sensitivity(&self.model, &d)
        } else {
            self.linearization::<Linearization>()?
                .sensitivity(&self.model, &d)
        })
    }

    /// `dκ_eff/dp` at this state (1/(m·Pa)): an exact derivative of the reported discrete
    /// solution (one extra factorization and solve).
    pub fn kappa_pressure_derivative(&self) -> Result<f64, Error> {
        let d = self.pressure_sensitivity()?;
        // κ = κ̃/L̄ and 𝒫 = p L̄/Ȳ, so dκ/dp = (dκ̃/d𝒫)/Ȳ.
        Ok(kappa_rate(&self.solution.p, &d.dp) / self.cell.mean_stretching_modulus())
    }

    /// The total potential energy of this state and its parts ([`crate::energy`],
    /// docs/model.md §3.6), computed on request (one residual evaluation); an error for the
    /// paper's closure, which has no energy.
    pub fn energy(&self) -> Result<crate::energy::Energy, Error> {
        crate::energy::potential_energy(self)
    }

    /// Limits of validity of this solution (large strain, crossing walls).
    pub fn warnings(&self) -> Vec<crate::validity::Warning> {
        crate::validity::warnings(self)
    }
}

/// One-parameter family of cell problems in a load datum (the whole cell).
pub(crate) struct LoadFamily {
    pub(crate) base: CellModel,
    pub(crate) datum: Datum,
}

impl Family for LoadFamily {
    type Problem = CellModel;
    type Derivative = ModelDerivative;
    fn problem(&self, lambda: f64) -> CellModel {
        match self.datum {
            Datum::Pressure => self.base.with_pressure(lambda),
            Datum::Moment => self.base.with_moment(lambda),
            Datum::Tension => CellModel {
                tension: lambda,
                ..self.base
            },
        }
    }
    fn derivative(&self, lambda: f64) -> ModelDerivative {
        ModelDerivative {
            model: self.problem(lambda),
            datum: self.datum,
        }
    }
    fn admissible(&self, _lambda: f64, sol: &Solution) -> bool {
        crate::model::admissible(&sol.p)
    }
}

/// Pressure continuation of a mirror-symmetric cell on its top wall ([`crate::symmetric`]).
struct HalfPressureFamily {
    base: CellModel,
}

impl Family for HalfPressureFamily {
    type Problem = HalfCellModel;
    type Derivative = HalfDerivative;
    fn problem(&self, lambda: f64) -> HalfCellModel {
        HalfCellModel::new(self.base.with_pressure(lambda))
    }
    fn derivative(&self, lambda: f64) -> HalfDerivative {
        HalfDerivative {
            model: self.problem(lambda),
            datum: Datum::Pressure,
        }
    }
    fn admissible(&self, _lambda: f64, sol: &Solution) -> bool {
        HalfCellModel::admissible(&sol.p)
    }
}

/// The discrete problem a state is solved on: the whole cell, or the top wall of a
/// mirror-symmetric cell at `μ = 0` (the same discrete solution, [`crate::symmetric`]).
trait Discretization {
    type Problem: BvpProblem;
    /// The walls the full solution's wall integrals and maxima are taken over, with weights
    /// ([`scalars_of_walls`]).
    const WALLS: &'static [(usize, f64)];
    /// The problem.
    fn problem(&self) -> &Self::Problem;
    /// The full (two-wall) solution of one of its solutions.
    fn full_solution(&self, sol: &Solution) -> Solution;
    /// The full solution's scheme, stages and second derivatives, from a solution's
    /// linearization.
    fn full_data<L: Linearized>(&self, lin: &L) -> SolutionData;
    /// The solution on the bisected mesh of `coarse` that the error estimate compares it
    /// with, its linearization, and its model if the load moved (by default: the re-solve at
    /// the same load, `None`).
    #[allow(clippy::type_complexity)]
    fn refine<L: Linearized>(
        &self,
        coarse: &Solution,
        opts: &SolveOptions,
    ) -> Result<(Solution, L, Option<CellModel>), turgor_bvp::BvpError> {
        let guess = coarse.resample(coarse.bisected_mesh());
        L::solve_fixed_mesh(self.problem(), guess, &opts.solver()).map(|(s, l)| (s, l, None))
    }
    /// The moduli at `μ = 0` of a solution `sol` (its full solution: `full`, of enclosed area
    /// `area`, with stages `full_stages`), with `sol`'s factored Newton matrix.
    /// `residual`: the adapted mesh's RMS residual, for error messages.
    #[allow(clippy::too_many_arguments)]
    fn moduli<L: Linearized>(
        &self,
        sol: &Solution,
        full: &Solution,
        full_stages: &Stages,
        area: f64,
        lin: &mut L,
        residual: f64,
    ) -> Result<Option<Moduli>, Error>;
}

/// The whole cell.
struct WholeCell(CellModel);

impl Discretization for WholeCell {
    type Problem = CellModel;
    const WALLS: &'static [(usize, f64)] = BOTH_WALLS;
    fn problem(&self) -> &CellModel {
        &self.0
    }
    fn full_solution(&self, sol: &Solution) -> Solution {
        sol.clone()
    }
    fn full_data<L: Linearized>(&self, lin: &L) -> SolutionData {
        SolutionData::of(lin, &self.0)
    }
    fn moduli<L: Linearized>(
        &self,
        sol: &Solution,
        _full: &Solution,
        full_stages: &Stages,
        area: f64,
        lin: &mut L,
        _residual: f64,
    ) -> Result<Option<Moduli>, Error> {
        let model = &self.0;
        let derivative = |datum| ModelDerivative {
            model: *model,
            datum,
        };
        let dm = lin.sensitivity(model, &derivative(Datum::Moment));
        let dt = lin.sensitivity(model, &derivative(Datum::Tension));
        let (dp, stages) = lin.sensitivity_with_stages(model, &derivative(Datum::Pressure));
        let da_dp = area_rate::<L>(model, sol, &dp, &stages, full_stages, Self::WALLS);
        Ok(Some(Moduli::new(
            area,
            kappa_rate(&sol.p, &dm.dp),
            da_dp,
            sol.p[W],
            dt.dp[W],
        )))
    }
}

/// The top wall of a mirror-symmetric cell at `μ = 0`.
struct MirroredCell(HalfCellModel);

impl Discretization for MirroredCell {
    type Problem = HalfCellModel;
    // Both walls contribute equally to the integrals of a symmetric solution (and of its
    // symmetric perturbations).
    const WALLS: &'static [(usize, f64)] = TOP_WALL_TWICE;
    fn problem(&self) -> &HalfCellModel {
        &self.0
    }
    fn full_solution(&self, sol: &Solution) -> Solution {
        self.0.mirror(sol)
    }
    fn full_data<L: Linearized>(&self, lin: &L) -> SolutionData {
        SolutionData {
            scheme: L::SCHEME,
            stages: mirror_stages(lin.stages()),
            second: lin.second_derivatives(&self.0).map(|v| reflect(&v)),
        }
    }
    fn moduli<L: Linearized>(
        &self,
        sol: &Solution,
        full: &Solution,
        full_stages: &Stages,
        area: f64,
        lin: &mut L,
        residual: f64,
    ) -> Result<Option<Moduli>, Error> {
        let half = &self.0;
        let datum = |datum| HalfDerivative {
            model: *half,
            datum,
        };
        let (dp, stages) = lin.sensitivity_with_stages(half, &datum(Datum::Pressure));
        let (dp, stages) = (half.mirror_sensitivity(&dp), mirror_stages(&stages));
        let dt = half.mirror_sensitivity(&lin.sensitivity(half, &datum(Datum::Tension)));
        // The moment response is antisymmetric: only φ moves at first order (δw = δt = 0).
        let dphi = MomentResponse::new(half, sol, lin.stages(), &L::SCHEME)
            .dphi_dmu::<L>()
            .map_err(|cause| singular_state(half.full.pressure, residual, cause))?;
        let dkappa = kappa_rate(&full.p, &[0.0, dphi]);
        let da_dp = area_rate::<L>(&half.full, full, &dp, &stages, full_stages, Self::WALLS);
        Ok(Some(Moduli::new(area, dkappa, da_dp, full.p[W], dt.dp[W])))
    }
}

/// A state on a branch traced through folds ([`crate::folds`]): the whole cell, without the
/// moduli (at a fold the Newton matrix at fixed load is singular and `dκ/dμ`, `dA/dp` are
/// infinite), its error estimate from the re-solve on the bisected mesh at the same load, or,
/// at and near a fold (where the bisected mesh's branch may not reach the coarse mesh's load),
/// from the same point of the branch on the bisected mesh
/// ([`turgor_bvp::arclength::resolve_on_mesh`]).
struct BranchCell<'a> {
    model: CellModel,
    family: &'a LoadFamily,
    point: &'a BranchPoint,
}

impl Discretization for BranchCell<'_> {
    type Problem = CellModel;
    const WALLS: &'static [(usize, f64)] = BOTH_WALLS;
    fn problem(&self) -> &CellModel {
        &self.model
    }
    fn full_solution(&self, sol: &Solution) -> Solution {
        sol.clone()
    }
    fn full_data<L: Linearized>(&self, lin: &L) -> SolutionData {
        SolutionData::of(lin, &self.model)
    }
    fn refine<L: Linearized>(
        &self,
        coarse: &Solution,
        opts: &SolveOptions,
    ) -> Result<(Solution, L, Option<CellModel>), turgor_bvp::BvpError> {
        // The branch's points are 4th-order collocation solutions (`branch_equilibrium`).
        debug_assert_eq!(L::SCHEME.order, 4);
        // Away from a fold, the re-solve at the same load (the load stays exact); where that
        // fails (near a fold the refined mesh's branch may not reach this load) and at a fold,
        // the same point of the branch on the refined mesh.
        if !self.point.is_fold {
            let guess = coarse.resample(coarse.bisected_mesh());
            if let Ok((fine, lin)) = L::solve_fixed_mesh(&self.model, guess, &opts.solver()) {
                return Ok((fine, lin, None));
            }
        }
        let (lambda, fine) = turgor_bvp::arclength::resolve_on_mesh(
            self.family,
            self.point,
            1.0,
            coarse.bisected_mesh(),
            self.point.is_fold.then_some(FOLD_TOL),
            &opts.solver(),
        )?;
        // The load moves by the discretization error: the outputs are those of the bisected
        // mesh's solution at its own load.
        let model = self.family.problem(lambda);
        let lin = L::new(&model, &fine)?;
        Ok((fine, lin, Some(model)))
    }
    fn moduli<L: Linearized>(
        &self,
        _sol: &Solution,
        _full: &Solution,
        _full_stages: &Stages,
        _area: f64,
        _lin: &mut L,
        _residual: f64,
    ) -> Result<Option<Moduli>, Error> {
        Ok(None)
    }
}

/// The smallest load (`𝒫`, `μ/(Ȳ L̄)`) a branch point's load change between meshes is taken
/// relative to ([`evaluate_with`]).
const LOAD_CHANGE_FLOOR: f64 = 1e-9;

/// `|λ̇|` (unit tangent) at which a fold is located on a refined mesh (that of
/// [`turgor_bvp::arclength::ArclengthOptions::fold_tol`] by default).
const FOLD_TOL: f64 = 1e-9;

/// The outputs of a point of a branch of `family` traced through folds: those of [`solve`]
/// from the 4th-order scheme, without the moduli, with the error estimate of the same point
/// of the branch on the bisected mesh(es).
pub(crate) fn branch_equilibrium(
    cell: &Cell,
    family: &LoadFamily,
    point: &BranchPoint,
    opts: &SolveOptions,
) -> Result<Equilibrium, Error> {
    use turgor_bvp::Family;
    let model = family.problem(point.lambda);
    let opts = SolveOptions {
        order: Order::Fourth,
        ..*opts
    };
    let disc = BranchCell {
        model,
        family,
        point,
    };
    evaluate(cell, &model, &disc, &point.solution, None, &opts)
}

/// The converged whole-cell state of `cell` under `load` on the adapted mesh, and its model:
/// continuation in pressure from the flaccid state, then in moment (as [`solve`]).
pub(crate) fn loaded_state(
    cell: &Cell,
    load: &Load,
    opts: &SolveOptions,
) -> Result<(CellModel, Solution), Error> {
    cell.validate()?;
    opts.validate()?;
    load.validate()?;
    let (model0, flaccid) = flaccid_solution(cell, opts)?;
    let p = cell.pressure_hat(load.pressure);
    let family = LoadFamily {
        base: model0,
        datum: Datum::Pressure,
    };
    let mut state = (model0, flaccid.clone());
    let targets = if p == 0.0 { vec![] } else { vec![p] };
    follow(&family, flaccid, 0, &targets, opts, |m, s, _| {
        state = (*m, s.clone());
        Ok(())
    })?;
    let moment_hat = load.moment / (cell.mean_stretching_modulus() * cell.mean_length());
    apply_moment(&state.0, &state.1, moment_hat, opts).map_err(|e| with_user_moment(e, cell))
}

fn singular_state(pressure: f64, residual: f64, cause: turgor_bvp::BvpError) -> Error {
    Error::Convergence(ConvergenceError {
        what: "pressure 𝒫",
        reached: pressure,
        target: pressure,
        attempted: pressure,
        step: 0.0,
        residual,
        cause: cause.to_string(),
        suggestion: "the state is singular (a fold?)".into(),
        fold: None,
    })
}

/// The effective moduli of a converged solution at `μ = 0`, dimensionless (lengths over `L̄`,
/// forces over `Ȳ`), all from one factored Newton matrix (implicit-function theorem):
///
/// * `b = (dκ_eff/dμ)⁻¹`, the effective bending modulus (paper §II.C);
/// * `k2d = A (dA/dp)⁻¹`, the effective bulk modulus of the enclosed area;
/// * `y_eff = w (dw/dτ)⁻¹`, the effective stretching modulus under an applied in-plane
///   tension `τ` (per unit depth, shared by the two surface walls) at fixed pressure.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Moduli {
    b: f64,
    k2d: f64,
    y_eff: f64,
}

impl Moduli {
    /// From the enclosed area `A`, the width `w` and the exact derivatives `dκ_eff/dμ`,
    /// `dA/dp` and `dw/dτ` of the discrete solution.
    fn new(area: f64, dkappa_dmu: f64, darea_dp: f64, w: f64, dw_dtau: f64) -> Self {
        Moduli {
            b: 1.0 / dkappa_dmu,
            k2d: area / darea_dp,
            y_eff: w / dw_dtau,
        }
    }
}

/// `dA/dp` along the exact solution derivative `d = dZ/dp`: the area functional (the
/// quadrature of [`scalars_of_walls`] by the scheme of `L`: `A = 2[w t cos φ/2 + Σ h Σ b g]`,
/// `g = X₋ z₋' − X₊ z₊'` over the nodes and stages) differentiated exactly by the chain rule,
/// through the nodal slopes and the stages (their derivatives are `d_stages`; the values
/// `stages`).
///
/// `walls` lists the walls whose part of `g` is integrated, with a weight: both with weight 1,
/// or, for a mirror-symmetric solution and perturbation (whose two parts are equal), the top
/// wall with weight 2.
pub(crate) fn area_rate<L: Linearized>(
    model: &CellModel,
    sol: &Solution,
    d: &Sensitivity,
    d_stages: &Stages,
    stages: &Stages,
    walls: &[(usize, f64)],
) -> f64 {
    let n = sol.n;
    let (w, phi, t) = (sol.p[W], sol.p[PHI], sol.p[T]);
    let (dw, dphi, dt) = (d.dp[W], d.dp[PHI], d.dp[T]);
    let (sp, cp) = phi.sin_cos();
    let corner = [-w / 2.0 - t / 2.0 * sp, -w / 2.0 + t / 2.0 * sp];
    let dcorner = [
        -dw / 2.0 - dt / 2.0 * sp - t / 2.0 * cp * dphi,
        -dw / 2.0 + dt / 2.0 * sp + t / 2.0 * cp * dphi,
    ];
    let mut integral = 0.0;
    for &(wall, weight) in walls {
        let o = 4 * wall;
        let sigma = model.walls[wall].rod.sigma;
        // This wall's part of the derivative of g = X₋ z₋' − X₊ z₊' at point j of the
        // arrays (y, f, dy, df).
        let dg = |y: &[f64], f: &[f64], dy: &[f64], df: &[f64], j: usize| {
            let a = j * n + o;
            -sigma * ((dcorner[wall] + dy[a]) * f[a + 1] + (corner[wall] + y[a]) * df[a + 1])
        };
        for i in 0..sol.nodes() - 1 {
            let h = sol.x[i + 1] - sol.x[i];
            let node = |j| dg(&sol.y, &sol.f, &d.dy, &d_stages.f_nodes, j);
            let stage = |r: usize| {
                dg(
                    &stages.y[r],
                    &stages.f[r],
                    &d_stages.y[r],
                    &d_stages.f[r],
                    i,
                )
            };
            integral += weight * L::SCHEME.interval(h, node(i), node(i + 1), stage);
        }
    }
    2.0 * ((dw * t * cp + w * dt * cp - w * t * sp * dphi) / 2.0 + integral)
}

/// The derivative of the dimensionless `κ_eff = 2 sin φ / w` along a parameter derivative `dp`.
fn kappa_rate(p: &[f64], dp: &[f64]) -> f64 {
    let (w, phi) = (p[W], p[PHI]);
    2.0 * phi.cos() * dp[PHI] / w - 2.0 * phi.sin() * dp[W] / (w * w)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
}

/// Build the outputs from the adapted solution `coarse` (and its factored Newton matrix, if at
/// hand), with the scheme [`SolveOptions::order`] chooses: 4th order, the reported values
/// those of the bisected mesh; 6th order, the MIRK6 solutions on the adapted and the bisected
/// mesh (Newton from the 4th-order solution), reported the bisected one's. The error estimate
/// is Richardson's from the two; the mesh is bisected again until it meets `error_tol`.
fn evaluate<D: Discretization>(
    cell: &Cell,
    model: &CellModel,
    disc: &D,
    coarse: &Solution,
    coarse_lin: Option<&mut Linearization>,
    opts: &SolveOptions,
) -> Result<Equilibrium, Error> {
    let residual = coarse.max_residual;
    let fail = |cause: turgor_bvp::BvpError| {
        let mut suggestion = if opts.sixth_order() {
            "tighten --tol so that the adapted mesh resolves the solution, or use the \
             4th-order outputs (--order 4)"
                .to_string()
        } else {
            "tighten --tol so that the adapted mesh resolves the solution".to_string()
        };
        // Under a moment, the state is the end of the moment's continuation: a moment just
        // past the branch's fold can be reached on the path's meshes (whose fold lies up to
        // ~2e-6 further, relative, at --tol 1e-4) and have no equilibrium on the finer ones
        // (a census of 100 random cells against the scipy peer: μ̂ = 1.1201506e-3 against
        // `--fold-moment`'s 1.1201505e-3; the message named the pressure).
        let (what, at) = if model.moment != 0.0 {
            suggestion.push_str(
                "; or the moment lies at or just past the fold of its branch, which the \
                 continuation's meshes place slightly further: `turgor solve --fold-moment` \
                 locates it",
            );
            ("moment μ/(Ȳ L̄)", model.moment)
        } else {
            ("pressure", model.pressure)
        };
        Error::Convergence(ConvergenceError {
            what,
            reached: at,
            target: at,
            attempted: at,
            step: 0.0,
            residual,
            cause: format!("the re-solve for the error estimate failed: {cause}"),
            suggestion,
            fold: None,
        })
    };
    if opts.sixth_order() {
        let (sol, mut lin) =
            Linearization6::solve_fixed_mesh(disc.problem(), coarse.clone(), &opts.solver())
                .map_err(fail)?;
        evaluate_with(cell, model, disc, sol, &mut lin, residual, opts, fail)
    } else {
        match coarse_lin {
            Some(lin) => {
                evaluate_with(cell, model, disc, coarse.clone(), lin, residual, opts, fail)
            }
            None => {
                let mut lin = Linearization::new(disc.problem(), coarse).map_err(fail)?;
                evaluate_with(
                    cell,
                    model,
                    disc,
                    coarse.clone(),
                    &mut lin,
                    residual,
                    opts,
                    fail,
                )
            }
        }
    }
}

/// [`evaluate`] with the scheme `L`, from the solution `coarse` of that scheme on the adapted
/// mesh and its linearization. `residual`: the adapted mesh's RMS residual, for messages;
/// `fail`: the error of a failed re-solve.
#[allow(clippy::too_many_arguments)]
fn evaluate_with<D: Discretization, L: Linearized>(
    cell: &Cell,
    model: &CellModel,
    disc: &D,
    coarse: Solution,
    coarse_lin: &mut L,
    residual: f64,
    opts: &SolveOptions,
    fail: impl Fn(turgor_bvp::BvpError) -> Error,
) -> Result<Equilibrium, Error> {
    // The scalars and (at μ = 0) the moduli of one discrete solution.
    let measure = |sol: Solution,
                   lin: &mut L,
                   model: &CellModel|
     -> Result<(Solution, Scalars, Option<Moduli>), Error> {
        let full = disc.full_solution(&sol);
        let data = disc.full_data(lin);
        let sc = scalars_of_walls(model, &full, &data, D::WALLS);
        let m = if model.moment == 0.0 {
            disc.moduli(&sol, &full, &data.stages, sc.area, lin, residual)?
        } else {
            None
        };
        Ok((sol, sc, m))
    };
    let a = model.lateral_length;
    let difference = |(_, sc, mc): &(Solution, Scalars, Option<Moduli>),
                      (_, sf, mf): &(Solution, Scalars, Option<Moduli>)| {
        let mut err = [
            rel(sc.w, sf.w),
            rel(sc.t, sf.t),
            rel(sc.area, sf.area),
            (sc.phi - sf.phi).abs(),
            a * (sc.kappa - sf.kappa).abs(),
            (sc.strain_max - sf.strain_max).abs(),
        ]
        .into_iter()
        .fold(0.0, f64::max);
        if let (Some(c), Some(f)) = (mc, mf) {
            err = err
                .max(rel(c.b, f.b))
                .max(rel(c.k2d, f.k2d))
                .max(rel(c.y_eff, f.y_eff));
        }
        err
    };
    // Bisect until the estimate meets `error_tol` (the residual-controlled mesh usually does
    // at once; coarse meshes of nearly flat cells may need one more bisection). The
    // bisected-mesh error of an order-p method is ≈ |Δ|/(2^p − 1); convergence studies show
    // that can be up to 1.7× optimistic on coarse, pre-asymptotic meshes, so the reported
    // estimate carries a safety factor of 3: |Δ|/5 at 4th order, |Δ|/21 at 6th.
    let divisor = ((1u32 << L::SCHEME.order) - 1) as f64 / 3.0;
    let mut coarse_out = measure(coarse, coarse_lin, model)?;
    // The load of a branch point moves between meshes (`Discretization::refine`).
    let (mut coarse_model, mut fine_model) = (*model, *model);
    let (fine_out, error_estimate) = loop {
        let (fine, mut lin, moved) = disc.refine::<L>(&coarse_out.0, opts).map_err(&fail)?;
        fine_model = moved.unwrap_or(fine_model);
        // Relative to the load, with a floor: a load at round-off from zero (the start of a
        // moment trace at μ = 0) does not have a relative error.
        let change = |f: f64, c: f64| (f - c).abs() / c.abs().max(LOAD_CHANGE_FLOOR);
        let load_change = change(fine_model.pressure, coarse_model.pressure)
            .max(change(fine_model.moment, coarse_model.moment));
        let fine_out = measure(fine, &mut lin, &fine_model)?;
        let estimate = difference(&coarse_out, &fine_out).max(load_change) / divisor;
        coarse_model = fine_model;
        if estimate <= opts.error_tol || 2 * fine_out.0.nodes() > opts.max_nodes {
            break (fine_out, estimate);
        }
        coarse_out = fine_out;
    };
    let (fine, sf, mf) = fine_out;
    let fine = disc.full_solution(&fine);
    let model = &fine_model;

    let lref = cell.mean_length();
    let yref = cell.mean_stretching_modulus();
    let ll = cell.lateral.length;
    let forces = model.forces(&fine.p);
    let b_eff = mf.map(|m| m.b * yref * lref * lref);
    let b_eff_hat = if cell.is_symmetric() {
        b_eff.map(|b| b / cell.bending_modulus_scale())
    } else {
        None
    };
    let out = Equilibrium {
        cell: *cell,
        load: Load {
            pressure: model.pressure * yref / lref,
            moment: model.moment * yref * lref,
        },
        pressure_hat: model.pressure,
        moment_hat: model.moment * lref / ll,
        phi: sf.phi,
        w: sf.w * lref,
        t: sf.t * lref,
        area: sf.area * lref * lref,
        w_hat: sf.w,
        t_hat: sf.t * lref / ll,
        area_hat: sf.area * lref / ll,
        strain_max: sf.strain_max,
        kappa_eff: sf.kappa / lref,
        kappa_eff_hat: sf.kappa * ll / lref,
        b_eff,
        b_eff_hat,
        k2d: mf.map(|m| m.k2d * yref / lref),
        k2d_hat: mf.map(|m| m.k2d),
        y_eff: mf.map(|m| m.y_eff * yref),
        y_eff_hat: mf.map(|m| m.y_eff),
        tension: [forces.t[0] * yref, forces.t[1] * yref],
        shear: [forces.n[0] * yref, forces.n[1] * yref],
        lateral_tension: model.lateral_tension(&fine.p) * yref,
        error_estimate,
        adapted_residual: residual,
        nodes: fine.nodes(),
        model: *model,
        solution: fine,
        sixth_order: L::SCHEME.order == 6,
    };
    let finite = out
        .record()
        .iter()
        .all(|(_, v)| v.is_none_or(f64::is_finite));
    if !finite {
        return Err(fail(turgor_bvp::BvpError::NonFinite));
    }
    if !crate::model::admissible(&out.solution.p) {
        return Err(fail(turgor_bvp::BvpError::Inadmissible));
    }
    Ok(out)
}

/// Width `w/L̄` beyond which a failed pressure continuation is reported as unbounded inflation.
pub(crate) const INFLATED_WIDTH: f64 = 5.0;

/// The suggestion after a pressure continuation that stopped at `reached` (𝒫) with a cell
/// `w` wide (`w/L̄ > INFLATED_WIDTH`): no equilibrium at higher pressure.
pub(crate) fn inflation_suggestion(what: &str, w: f64, reached: f64) -> String {
    format!(
        "a smaller target pressure: {what} inflates without bound (its width is {w:.3e} L̄ at \
         𝒫 = {reached:.4e}); a wall obeying the model's linear Hooke's law has no equilibrium \
         beyond a critical pressure (a membrane arc of relaxed radius R₀ stretches by 1/(1 − pR₀/Y)), \
         and strains this large are outside the model anyway"
    )
}

/// What to try after the continuation in `datum` stopped at `reached` because of `cause`,
/// where the last converged width was `w` (dimensionless).
fn suggestion(datum: Datum, reached: f64, w: f64, cause: &turgor_bvp::BvpError) -> String {
    use turgor_bvp::BvpError::{RefinementsExhausted, TooManyNodes};
    if datum == Datum::Moment && matches!(cause, TooManyNodes { .. } | RefinementsExhausted { .. })
    {
        return "a larger node budget (--max-nodes) or a looser tolerance (--tol); or a smaller \
                moment"
            .into();
    }
    match datum {
        Datum::Pressure if w > INFLATED_WIDTH => inflation_suggestion("the cell", w, reached),
        Datum::Pressure => "a smaller target pressure, a larger node budget (--max-nodes) or a looser \
                            tolerance (--tol); at 𝒫 ≳ 1 strains are large and the model's Hooke's law is doubtful"
            .into(),
        Datum::Moment => format!(
            "a smaller moment: the branch may fold (snap-through) near μ/(Ȳ L̄) = {reached:.4e}, the \
             largest moment the cell then carries on this branch"
        ),
        Datum::Tension => "a smaller applied tension".into(),
    }
}

fn convergence_error<E>(e: ContinuationError<E>, datum: Datum) -> Result<Error, E> {
    match e {
        ContinuationError::Callback(c) => Err(c),
        ContinuationError::Failed(f) => Ok(Error::Convergence(ConvergenceError {
            what: match datum {
                Datum::Pressure => "pressure 𝒫",
                Datum::Moment => "moment μ/(Ȳ L̄)",
                Datum::Tension => "tension τ/Ȳ",
            },
            reached: f.reached,
            target: f.target,
            attempted: f.attempted,
            step: f.step,
            residual: f.residual,
            cause: f.cause.to_string(),
            // `w` has the same index in the whole- and the half-cell models' parameters.
            suggestion: suggestion(
                datum,
                f.reached,
                f.params.get(W).copied().unwrap_or(0.0),
                &f.cause,
            ),
            fold: None,
        })),
    }
}

/// The converged discrete flaccid solution (`p = 0`, `μ = 0`) of the model `opts.variant`
/// chooses: the stress-free arcs of the flaccid cell, solved again as a guess (for the
/// consistent closure with straight natural walls the arcs carry moments and the flaccid
/// state differs from them).
fn flaccid_solution(cell: &Cell, opts: &SolveOptions) -> Result<(CellModel, Solution), Error> {
    let paper = CellModel::new(cell, &Load::default());
    let state = flaccid_state(&paper).ok_or_else(|| {
        InputError::Config(
            "the flaccid cell does not close: no lateral-wall angle |φ| < π/2 fits these wall lengths and angles"
                .into(),
        )
    })?;
    let variant = opts.variant;
    let model = paper.with_closure(
        variant.closure,
        natural_curvatures(&paper, &state, variant.natural),
    );
    let nodes = opts.initial_nodes;
    let mesh: Vec<f64> = (0..nodes).map(|i| i as f64 / (nodes - 1) as f64).collect();
    let guess = flaccid_guess(&model, &state, mesh);
    let sol = turgor_bvp::solve(&model, guess, &opts.solver()).map_err(|cause| {
        use turgor_bvp::BvpError::{RefinementsExhausted, TooManyNodes};
        let (residual, suggestion) = match cause {
            TooManyNodes { residual, .. } | RefinementsExhausted { residual, .. } => (
                residual,
                format!(
                    "a looser --tol (now {:e}; 1e-4 is the default) or a larger --max-nodes (now {}): \
                     the flaccid state needs more nodes than the budget at this tolerance",
                    opts.tol, opts.max_nodes
                ),
            ),
            _ => (f64::NAN, "check the cell geometry".into()),
        };
        Error::Convergence(ConvergenceError {
            what: "pressure 𝒫",
            reached: 0.0,
            target: 0.0,
            attempted: 0.0,
            step: 0.0,
            residual,
            cause: cause.to_string(),
            suggestion,
            fold: None,
        })
    })?;
    Ok((model, sol))
}

fn pressure_options(opts: &SolveOptions) -> ContinuationOptions {
    ContinuationOptions {
        scale: StepScale::Log { floor: 1e-6 },
        initial_step: 0.5,
        max_step: 1.0,
        min_step: 1e-4,
        max_newton_per_step: 12,
        max_path_defect: MAX_PATH_DEFECT,
        solver: opts.solver(),
    }
}

/// Largest first step of a moment continuation (`μ/(Ȳ L̄)`): a larger target is approached
/// from this step (doubling on success), so that a fold far below it is found (the folds of
/// the cells in the usable box lie below ~0.1).
const FIRST_MOMENT_STEP: f64 = 1.0;

fn moment_options(opts: &SolveOptions, target: f64) -> ContinuationOptions {
    let m = target.abs();
    let first = m.min(FIRST_MOMENT_STEP);
    ContinuationOptions {
        scale: StepScale::Linear,
        initial_step: first,
        max_step: m,
        min_step: first * 1e-5,
        max_newton_per_step: 12,
        max_path_defect: MAX_PATH_DEFECT,
        solver: opts.solver(),
    }
}

/// A moment continuation's error with the moments also in the user's units: `μ̂ = μ/(Ȳ L_L)`
/// (the CLI's `--moment`) and `μ` (N).
fn with_user_moment(e: Error, cell: &Cell) -> Error {
    match e {
        Error::Convergence(mut c) if c.what.starts_with("moment") => {
            let to_hat = cell.mean_length() / cell.lateral.length;
            let to_si = cell.mean_stretching_modulus() * cell.mean_length();
            if let Some(f) = c.fold {
                c.suggestion.push_str(&format!(
                    " (the fold: μ̂ = μ/(Ȳ L_L) = {:.10e}, μ = {:.6e} N)",
                    f * to_hat,
                    f * to_si
                ));
            }
            c.suggestion.push_str(&format!(
                " (reached μ̂ = μ/(Ȳ L_L) = {:.4e}, μ = {:.4e} N; asked μ̂ = {:.4e})",
                c.reached * to_hat,
                c.reached * to_si,
                c.target * to_hat
            ));
            Error::Convergence(c)
        }
        other => other,
    }
}

/// Continue from `(model at μ = 0, sol)` in moment to `moment` (dimensionless), if non-zero.
fn apply_moment(
    model: &CellModel,
    sol: &Solution,
    moment: f64,
    opts: &SolveOptions,
) -> Result<(CellModel, Solution), Error> {
    if moment == 0.0 {
        return Ok((*model, sol.clone()));
    }
    let family = LoadFamily {
        base: *model,
        datum: Datum::Moment,
    };
    let end = continuation(
        &family,
        sol.clone(),
        0.0,
        &[moment],
        &moment_options(opts, moment),
        |_, _, _, _, _| Ok::<(), Error>(()),
    )
    .map_err(|e| {
        let mut e = convergence_error(e, Datum::Moment).unwrap_or_else(|c| c);
        if let Error::Convergence(c) = &mut e {
            // Locate the fold (pseudo-arclength) to say exactly where the branch turns.
            if let Some(fold) = crate::folds::first_moment_fold(
                model,
                sol,
                moment.signum(),
                moment.abs(),
                opts,
            ) {
                c.suggestion = format!(
                    "a smaller moment: the branch folds (snap-through) at μ/(Ȳ L̄) = {fold:.10e} \
                     (located by pseudo-arclength continuation), the largest moment the cell \
                     carries on this branch; `turgor trace --vary moment` follows it through the fold"
                );
                c.fold = Some(fold);
            }
        }
        e
    })?;
    Ok((model.with_moment(moment), end))
}

/// Solve one equilibrium of `cell` under `load` (docs/model.md §1–3): continuation in pressure from
/// the flaccid arcs, then in moment.
///
/// ```
/// use turgor::{Cell, Load, solve, SolveOptions};
/// let cell = Cell::symmetric(0.5, 1e-4, std::f64::consts::FRAC_PI_2).unwrap();
/// let eq = solve(&cell, &Load { pressure: 0.0, moment: 0.0 }, &SolveOptions::default()).unwrap();
/// assert!((eq.b_eff_hat.unwrap() - 1.0).abs() < 1e-8); // flaccid Θ = π/2: B̂_eff = 1
/// ```
pub fn solve(cell: &Cell, load: &Load, opts: &SolveOptions) -> Result<Equilibrium, Error> {
    let mut rows = Vec::with_capacity(1);
    sweep_pressures(cell, &[load.pressure], load.moment, opts, |eq| {
        rows.push(eq);
        Ok(())
    })?;
    Ok(rows.pop().expect("one pressure gives one row"))
}

/// Solve `cell` at each pressure of `pressures` (Pa, non-decreasing, ≥ 0) with moment `moment`
/// (N), following one continuation path; `on_row` receives each equilibrium as it is found
/// and may stop the sweep by returning an error. The first state that cannot be solved ends
/// the sweep with its error ([`sweep_pressure_rows`] goes on past states whose moment cannot
/// be applied).
pub fn sweep_pressures(
    cell: &Cell,
    pressures: &[f64],
    moment: f64,
    opts: &SolveOptions,
    mut on_row: impl FnMut(Equilibrium) -> Result<(), Error>,
) -> Result<(), Error> {
    sweep(cell, pressures, moment, opts, true, |row| on_row(row?))
}

/// [`sweep_pressures`], handing `on_row` each state's own failure too: with a moment, a
/// pressure where the moment lies beyond the fold of the loaded branch (typically the low
/// pressures, where thin walls buckle under small moments) gives an `Err` row, and the sweep
/// goes on to the next pressure (the pressure continuation, at μ = 0, is not affected). Only a
/// failure of the pressure continuation itself ends the sweep.
pub fn sweep_pressure_rows(
    cell: &Cell,
    pressures: &[f64],
    moment: f64,
    opts: &SolveOptions,
    on_row: impl FnMut(Result<Equilibrium, Error>) -> Result<(), Error>,
) -> Result<(), Error> {
    sweep(cell, pressures, moment, opts, true, on_row)
}

/// [`sweep_pressure_rows`], with the mirror-symmetry reduction (`reduce`) optional (for tests).
fn sweep(
    cell: &Cell,
    pressures: &[f64],
    moment: f64,
    opts: &SolveOptions,
    reduce: bool,
    mut on_row: impl FnMut(Result<Equilibrium, Error>) -> Result<(), Error>,
) -> Result<(), Error> {
    cell.validate()?;
    opts.validate()?;
    for &p in pressures {
        Load {
            pressure: p,
            moment,
        }
        .validate()?;
    }
    if pressures.windows(2).any(|w| w[1] < w[0]) {
        return Err(InputError::Config("sweep pressures must be non-decreasing".into()).into());
    }
    let (model0, flaccid) = flaccid_solution(cell, opts)?;
    let moment_hat = moment / (cell.mean_stretching_modulus() * cell.mean_length());
    let targets: Vec<f64> = pressures.iter().map(|&p| cell.pressure_hat(p)).collect();
    // Mirror-symmetric cells are continued in pressure on their top wall alone
    // (`crate::symmetric`); a moment, if any, is then applied to the whole cell.
    let mut row = |model: &CellModel, sol: &Solution, lin: Option<&mut Linearization>, half| {
        let eq = if moment_hat != 0.0 {
            let full = if half {
                HalfCellModel::new(*model).mirror(sol)
            } else {
                sol.clone()
            };
            apply_moment(model, &full, moment_hat, opts)
                .and_then(|(m, s)| evaluate(cell, &m, &WholeCell(m), &s, None, opts))
                .map_err(|e| with_user_moment(e, cell))
        } else if half {
            let disc = MirroredCell(HalfCellModel::new(*model));
            evaluate(cell, model, &disc, sol, lin, opts)
        } else {
            evaluate(cell, model, &WholeCell(*model), sol, lin, opts)
        };
        on_row(eq)
    };
    // Leading zero pressures are the flaccid state itself.
    let zeros = targets.iter().take_while(|&&p| p == 0.0).count();
    if reduce && cell.top == cell.bottom {
        let start = half_solution(&HalfCellModel::new(model0), &flaccid, opts)?;
        let family = HalfPressureFamily { base: model0 };
        follow(&family, start, zeros, &targets[zeros..], opts, |m, s, l| {
            row(&m.full, s, l, true)
        })
    } else {
        let family = LoadFamily {
            base: model0,
            datum: Datum::Pressure,
        };
        follow(
            &family,
            flaccid,
            zeros,
            &targets[zeros..],
            opts,
            |m, s, l| row(m, s, l, false),
        )
    }
}

/// Report the flaccid state `start` `zeros` times (with the problem at zero pressure), then
/// follow `family` in pressure from it through `targets`, reporting each state.
fn follow<F: Family>(
    family: &F,
    start: Solution,
    zeros: usize,
    targets: &[f64],
    opts: &SolveOptions,
    mut report: impl FnMut(&F::Problem, &Solution, Option<&mut Linearization>) -> Result<(), Error>,
) -> Result<(), Error> {
    let flaccid = family.problem(0.0);
    for _ in 0..zeros {
        report(&flaccid, &start, None)?;
    }
    if targets.is_empty() {
        return Ok(());
    }
    continuation(
        family,
        start,
        0.0,
        targets,
        &pressure_options(opts),
        |_, _, sol, problem, lin| report(problem, sol, Some(lin)),
    )
    .map(|_| ())
    .map_err(|e| convergence_error(e, Datum::Pressure).unwrap_or_else(|c| c))
}

/// The top-wall solution of a mirror-symmetric cell's converged full solution `full`, solved
/// again on the half model (on the same mesh: the same discrete solution up to round-off).
fn half_solution(
    half: &HalfCellModel,
    full: &Solution,
    opts: &SolveOptions,
) -> Result<Solution, Error> {
    let y: Vec<f64> = full
        .y
        .chunks_exact(8)
        .flat_map(|c| c[..4].to_vec())
        .collect();
    let guess = Solution::guess(full.x.clone(), y, vec![full.p[W], full.p[T]], 4)
        .map_err(|cause| singular_state(0.0, full.max_residual, cause))?;
    turgor_bvp::solve(half, guess, &opts.solver())
        .map_err(|cause| singular_state(0.0, full.max_residual, cause))
}

/// The small-pressure expansion of a cell about its flaccid state: `q(p) ≈ q₀ + p q₁` for the
/// effective curvature and the width. `q₀` is the closed-form flaccid geometry and `q₁` the
/// exact first derivative at `p = 0` (one solve with the flaccid state's Newton matrix).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlaccidResponse {
    /// `κ_eff` at `p = 0` (1/m).
    pub kappa_eff: f64,
    /// `dκ_eff/dp` at `p = 0` (1/(m·Pa)).
    pub dkappa_dp: f64,
    /// `w` at `p = 0` (m).
    pub w: f64,
    /// `dw/dp` at `p = 0` (m/Pa).
    pub dw_dp: f64,
}

impl FlaccidResponse {
    /// The small-pressure asymptote of `κ̂_eff = L_L κ_eff` at pressure `p` (Pa).
    pub fn kappa_eff_hat(&self, cell: &Cell, p: f64) -> f64 {
        cell.lateral.length * (self.kappa_eff + p * self.dkappa_dp)
    }
}

/// The flaccid state and its linear response to pressure (small-pressure asymptotes).
pub fn flaccid_response(cell: &Cell, opts: &SolveOptions) -> Result<FlaccidResponse, Error> {
    cell.validate()?;
    opts.validate()?;
    // The reported flaccid solution (with its error control), linearised in pressure.
    let eq = solve(cell, &Load::default(), opts)?;
    let d = eq.pressure_sensitivity()?;
    let (w, phi) = (eq.solution.p[W], eq.solution.p[PHI]);
    let lref = cell.mean_length();
    // 𝒫 = p L̄/Ȳ: d/dp = (L̄/Ȳ) d/d𝒫.
    let dp_hat = lref / cell.mean_stretching_modulus();
    Ok(FlaccidResponse {
        kappa_eff: 2.0 * phi.sin() / w / lref,
        dkappa_dp: kappa_rate(&eq.solution.p, &d.dp) / lref * dp_hat,
        w: w * lref,
        dw_dp: d.dp[W] * lref * dp_hat,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

    fn rel(a: f64, b: f64) -> f64 {
        (a / b - 1.0).abs()
    }

    fn sweep_rows_with(
        cell: &Cell,
        pressures: &[f64],
        moment: f64,
        reduce: bool,
        opts: &SolveOptions,
    ) -> Vec<Equilibrium> {
        let mut rows = vec![];
        sweep(cell, pressures, moment, opts, reduce, |eq| {
            rows.push(eq?);
            Ok(())
        })
        .unwrap();
        rows
    }

    #[test]
    fn mirror_reduction_gives_the_whole_cell_solution() {
        // Symmetric cells solved on the top wall alone (crate::symmetric) against the whole
        // cell: the same discrete problem, so the outputs agree within the two error
        // estimates (the meshes differ: the residual norm of the whole cell counts both walls).
        let pressures = [0.0, 1e-4, 0.01, 0.3, 1.0];
        let mut lateral_differs = Cell::symmetric(1.0, 1e-5, 0.2).unwrap();
        lateral_differs.lateral.youngs_modulus *= 3.0;
        let consistent = SolveOptions {
            variant: Variant::consistent(crate::Natural::Flaccid),
            ..SolveOptions::default()
        };
        for (cell, moment, opts) in [
            (
                Cell::symmetric(0.5, 1e-4, FRAC_PI_4).unwrap(),
                0.0,
                SolveOptions::default(),
            ),
            (
                Cell::symmetric(2.0, 1e-7, 1.3).unwrap(),
                0.0,
                SolveOptions::default(),
            ),
            (lateral_differs, 0.0, SolveOptions::default()),
            (
                Cell::symmetric(0.5, 1e-3, 0.9).unwrap(),
                1e-4,
                SolveOptions::default(),
            ),
            (
                Cell::symmetric(0.5, 1e-4, FRAC_PI_4).unwrap(),
                0.0,
                consistent,
            ),
            (lateral_differs, 0.0, consistent),
            (Cell::symmetric(0.5, 1e-3, 0.9).unwrap(), 1e-4, consistent),
        ] {
            let half = sweep_rows_with(&cell, &pressures, moment, true, &opts);
            let whole = sweep_rows_with(&cell, &pressures, moment, false, &opts);
            for (h, w) in half.iter().zip(&whole) {
                let tol = h.error_estimate + w.error_estimate + 1e-12;
                let rec = |e: &Equilibrium| e.record();
                for ((key, a), (_, b)) in rec(h).into_iter().zip(rec(w)) {
                    if let (Some(a), Some(b)) = (a, b) {
                        if ["error_estimate", "nodes"].contains(&key) {
                            continue;
                        }
                        let scale = if [
                            "phi",
                            "kappa_eff_hat",
                            "kappa_eff",
                            "strain_max",
                            "moment",
                            "mu",
                        ]
                        .contains(&key)
                        {
                            1.0
                        } else {
                            b.abs().max(1e-300)
                        };
                        assert!(
                            (a - b).abs() <= tol * scale * 2.0 + 1e-13,
                            "{key}: {a} vs {b} (tol {tol}) at 𝒫 = {}",
                            h.pressure_hat
                        );
                    }
                }
                assert!(h.phi.abs() < 1e-13 || moment != 0.0);
            }
        }
    }

    /// The moduli the whole cell's linearization (scheme `L`) gives at a reported solution.
    fn whole_cell_moduli<L: Linearized>(eq: &Equilibrium) -> Moduli {
        let model = eq.model;
        // Newton from the reported solution on its mesh: converged at once.
        let (sol, mut lin) =
            L::solve_fixed_mesh(&model, eq.solution.clone(), &SolverOptions::default()).unwrap();
        let data = SolutionData::of(&lin, &model);
        let area = scalars_of_walls(&model, &sol, &data, BOTH_WALLS).area;
        WholeCell(model)
            .moduli(&sol, &sol, &data.stages, area, &mut lin, 0.0)
            .unwrap()
            .expect("the whole cell has moduli at μ = 0")
    }

    #[test]
    fn moment_response_is_the_exact_discrete_derivative() {
        // B_eff from the antisymmetric top-wall problem equals B_eff from the whole cell's
        // linearization at the same (mirrored) discrete solution, to round-off, for both
        // schemes and all model variants.
        let variants = [
            Variant::PAPER,
            Variant::consistent(crate::Natural::Flaccid),
            Variant::consistent(crate::Natural::Straight),
        ];
        for (order, variant) in [Order::Fourth, Order::Sixth]
            .into_iter()
            .flat_map(|o| variants.map(|v| (o, v)))
        {
            for (a, b, theta, p) in [
                (0.5, 1e-4, FRAC_PI_4, 0.1),
                (1.0, 1e-6, 0.3, 1e-3),
                (0.5, 1e-4, FRAC_PI_2, 0.0),
            ] {
                let cell = Cell::symmetric(a, b, theta).unwrap();
                let eq = solve(
                    &cell,
                    &Load {
                        pressure: p,
                        moment: 0.0,
                    },
                    &SolveOptions {
                        order,
                        variant,
                        ..SolveOptions::default()
                    },
                )
                .unwrap();
                assert_eq!(eq.sixth_order, order == Order::Sixth);
                let whole = if eq.sixth_order {
                    whole_cell_moduli::<Linearization6>(&eq)
                } else {
                    whole_cell_moduli::<Linearization>(&eq)
                };
                let b_scale = cell.mean_stretching_modulus() * cell.mean_length().powi(2);
                assert!(
                    rel(eq.b_eff.unwrap() / b_scale, whole.b) < 1e-10,
                    "{order:?} {variant:?}"
                );
                assert!(rel(eq.k2d_hat.unwrap(), whole.k2d) < 1e-10, "{order:?}");
                assert!(rel(eq.y_eff_hat.unwrap(), whole.y_eff) < 1e-10, "{order:?}");
            }
        }
    }

    #[test]
    fn moduli_of_the_flaccid_flat_cell_are_closed_form() {
        // Θ = π/2, p = 0: flat walls. dA/dp = L⁵/(360B) (two clamped–clamped beams under
        // uniform load) + L_L L·L_L/(2Y) (surface walls stretched by T = pL_L/2) + L·L_L L/(2Y_L)
        // (lateral walls stretched by p w/2); A = L L_L. Y_eff: two walls in parallel, 2Y.
        for (a, b) in [(0.5, 1e-4), (1.0, 1e-3), (2.0, 1e-6)] {
            let eq = solve(
                &Cell::symmetric(a, b, FRAC_PI_2).unwrap(),
                &Load::default(),
                &SolveOptions::default(),
            )
            .unwrap();
            let k = a / (1.0 / (360.0 * b) + a * (a + 1.0) / 2.0);
            assert!(
                rel(eq.k2d_hat.unwrap(), k) < 1e-8,
                "{} vs {k}",
                eq.k2d_hat.unwrap()
            );
            assert!(rel(eq.y_eff_hat.unwrap(), 2.0) < 1e-10);
        }
    }

    #[test]
    fn bulk_modulus_matches_a_finite_difference_of_solves() {
        // A symmetric cell (the half-cell path, both walls from the top one) and an
        // asymmetric one (the whole-cell path, each wall its own part).
        let mut asymmetric = Cell::symmetric(0.5, 1e-4, 1.0).unwrap();
        asymmetric.bottom.youngs_modulus *= 1.5;
        asymmetric.bottom.clamp_angle = 0.6;
        for cell in [Cell::symmetric(0.5, 1e-4, FRAC_PI_4).unwrap(), asymmetric] {
            let opts = SolveOptions::default();
            let p = 0.05;
            let h = 1e-5 * p;
            let at = |p: f64| {
                solve(
                    &cell,
                    &Load {
                        pressure: p,
                        moment: 0.0,
                    },
                    &opts,
                )
                .unwrap()
            };
            let eq = at(p);
            let fd = eq.area / ((at(p + h).area - at(p - h).area) / (2.0 * h));
            assert!(
                rel(eq.k2d.unwrap(), fd) < 1e-6,
                "{} vs {fd}",
                eq.k2d.unwrap()
            );
        }
    }

    #[test]
    fn stretching_modulus_matches_a_finite_difference_in_tension() {
        // An asymmetric cell, so that the applied tension also rotates the lateral walls.
        let mut cell = Cell::symmetric(0.5, 1e-4, 1.0).unwrap();
        cell.bottom.youngs_modulus *= 1.5;
        cell.bottom.clamp_angle = 0.6;
        let eq = solve(
            &cell,
            &Load {
                pressure: 0.02,
                moment: 0.0,
            },
            &SolveOptions::default(),
        )
        .unwrap();
        let h = 1e-6;
        let w_at = |tau: f64| {
            let m = CellModel {
                tension: tau,
                ..eq.model
            };
            turgor_bvp::solve_fixed_mesh(&m, eq.solution.clone(), &SolveOptions::default().solver())
                .unwrap()
                .p[W]
        };
        let fd = eq.solution.p[W] / ((w_at(h) - w_at(-h)) / (2.0 * h));
        assert!(
            rel(eq.y_eff_hat.unwrap(), fd) < 1e-6,
            "{} vs {fd}",
            eq.y_eff_hat.unwrap()
        );
    }
}
