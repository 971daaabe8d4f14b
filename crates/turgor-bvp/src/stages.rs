//! What the two schemes have in common for a problem's own post-processing: the interior
//! stages of a discrete solution, the quadrature they define, and its factored Newton matrix
//! ([`Linearized`]: exact derivatives of the discrete solution and of its stages).
//!
//! A functional `∫ g(s, y) ds` integrated as an extra state of the scheme is
//! `Σ_i h_i (w₀ g_i + w₁ g_{i+1} + Σ_r b_r g(Y_r))` with the scheme's weights
//! ([`StageScheme`]) and stages ([`Stages`]); it converges at the scheme's order, and its
//! derivative along a sensitivity is the same sum over the stage derivatives.

use crate::error::BvpError;
use crate::problem::{BvpProblem, DataDerivative};
use crate::solver::{Sensitivity, Solution, SolverOptions};

/// The interior stages of a scheme on one interval: their positions and quadrature weights
/// (fractions of `h`), and the weights of the two nodes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StageScheme {
    /// Order of the scheme's global error.
    pub order: i32,
    /// Positions of the stages in the interval, in the order of [`Stages`].
    pub abscissae: &'static [f64],
    /// Weights of `f` at the interval's left and right nodes.
    pub node_weights: [f64; 2],
    /// Weights of `f` at the stages.
    pub stage_weights: &'static [f64],
}

impl StageScheme {
    /// The scheme's quadrature of `g` over one interval of length `h`,
    /// `h (w₀ g_i + w₁ g_{i+1} + Σ_r b_r g(Y_r))`, from `g` at its left and right nodes and
    /// `at_stage(r)` at stage `r`.
    pub fn interval(&self, h: f64, left: f64, right: f64, at_stage: impl Fn(usize) -> f64) -> f64 {
        let [a, b] = self.node_weights;
        let mut sum = a * left + b * right;
        for (r, w) in self.stage_weights.iter().enumerate() {
            sum += w * at_stage(r);
        }
        h * sum
    }
}

/// The value at relative position `t ∈ [0, 1]` of interval `i` of a discrete solution's
/// interpolant (`n` states per node in `y` and its slopes `f`) into `val`, for its first
/// `val.len()` states: the quintic Hermite interpolant of the 6th-order scheme given the
/// nodes' second derivatives `second` ([`crate::mirk6::quintic_hermite`]), the cubic one of
/// the 4th-order scheme without ([`crate::collocation::hermite`]; `scratch` as long as `val`).
#[allow(clippy::too_many_arguments)]
pub fn interpolate(
    x: &[f64],
    y: &[f64],
    f: &[f64],
    second: Option<&[f64]>,
    n: usize,
    i: usize,
    t: f64,
    val: &mut [f64],
    scratch: &mut [f64],
) {
    match second {
        Some(ypp) => crate::mirk6::quintic_hermite(x, y, f, ypp, n, i, t, val),
        None => crate::collocation::hermite(x, y, f, n, i, t, val, scratch),
    }
}

/// 3-stage Lobatto IIIA ([`crate::collocation`]): Simpson's rule on the midpoint stage.
pub const LOBATTO4: StageScheme = StageScheme {
    order: 4,
    abscissae: &[0.5],
    node_weights: [1.0 / 6.0, 1.0 / 6.0],
    stage_weights: &[2.0 / 3.0],
};

/// MIRK6 ([`crate::mirk6`]): Boole's rule on the stages at 1/4, 3/4, 1/2.
pub const MIRK6: StageScheme = StageScheme {
    order: 6,
    abscissae: &[0.25, 0.75, 0.5],
    node_weights: [7.0 / 90.0, 7.0 / 90.0],
    stage_weights: &[16.0 / 45.0, 16.0 / 45.0, 2.0 / 15.0],
};

/// Stage values (or their derivatives along a sensitivity) of a discrete solution: `y[r]`,
/// `f[r]` are stage `r`'s `Y_r` and `F_r = f(s_r, Y_r)` on every interval (interval-major,
/// `n` per interval); `f_nodes` is `f` at the nodes (node-major).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Stages {
    /// `f` (or its derivative) at the nodes.
    pub f_nodes: Vec<f64>,
    /// Stage values `Y_r` (or their derivatives), one vector per stage.
    pub y: Vec<Vec<f64>>,
    /// `F_r` (or their derivatives), one vector per stage.
    pub f: Vec<Vec<f64>>,
}

/// A converged discrete solution's factored Newton matrix, for either scheme: exact
/// derivatives of the discrete solution with respect to the problem's data
/// (implicit-function theorem, `J dZ/dq = −∂F/∂q`) and the solution's stages.
pub trait Linearized: Sized {
    /// The scheme's stages and quadrature.
    const SCHEME: StageScheme;
    /// Solve on the mesh of `guess` (Newton from `guess`, no refinement) and linearize there.
    fn solve_fixed_mesh<P: BvpProblem + ?Sized>(
        problem: &P,
        guess: Solution,
        opts: &SolverOptions,
    ) -> Result<(Solution, Self), BvpError>;
    /// The factored Newton matrix of `problem` at `sol`, a converged solution of this scheme.
    fn new<P: BvpProblem + ?Sized>(problem: &P, sol: &Solution) -> Result<Self, BvpError>;
    /// The factored Newton matrix of a linear, homogeneous problem at `Z = 0` on the mesh of
    /// `zero` (a solution that is zero everywhere).
    fn of_linear_problem<P: BvpProblem + ?Sized>(
        problem: &P,
        zero: &Solution,
    ) -> Result<Self, BvpError>;
    /// The node slopes, stage values and stage slopes of the solution.
    fn stages(&self) -> &Stages;
    /// `dZ/dq` for one datum of the same problem.
    fn sensitivity<P: BvpProblem + ?Sized, D: DataDerivative + ?Sized>(
        &mut self,
        problem: &P,
        d: &D,
    ) -> Sensitivity;
    /// [`Self::sensitivity`] and the derivatives of the slopes and stages along it.
    fn sensitivity_with_stages<P: BvpProblem + ?Sized, D: DataDerivative + ?Sized>(
        &mut self,
        problem: &P,
        d: &D,
    ) -> (Sensitivity, Stages);
    /// `y''` at the nodes when the scheme's interpolant needs it (MIRK6's quintic Hermite
    /// interpolant, [`crate::mirk6::quintic_hermite`]); `None` for the cubic Hermite
    /// interpolant of the 4th-order scheme ([`crate::collocation::hermite`]).
    fn second_derivatives<P: BvpProblem + ?Sized>(&self, problem: &P) -> Option<Vec<f64>>;
}
