//! # turgor-bvp
//!
//! A two-point boundary-value solver for first-order systems with unknown parameters and
//! separated boundary conditions, free of any one application:
//!
//! * [`problem`]: the [`BvpProblem`] trait (RHS, boundary conditions, analytic Jacobians) and
//!   [`DataDerivative`] (derivatives with respect to fixed data, for sensitivities);
//! * [`collocation`]: 3-stage Lobatto IIIA collocation (4th order), as in MATLAB's `bvp4c`
//!   and scipy's `solve_bvp`, with its residual estimate;
//! * [`mirk6`]: 5-stage mono-implicit Runge–Kutta collocation (6th order), to finish a
//!   solution on a mesh adapted with the 4th-order scheme;
//! * [`stages`]: what both schemes offer a problem's post-processing (stages, quadrature,
//!   exact sensitivities: the [`Linearized`] trait);
//! * [`abd`]: the almost-block-diagonal LU that makes one Newton step O(N);
//! * [`estimate`]: a global error estimate of the node values by a re-solve on the bisected
//!   mesh ([`bisection_estimate`]);
//! * [`solver`]: damped Newton, residual-controlled mesh refinement, bisected-mesh re-solves
//!   and exact sensitivities of the discrete solution;
//! * [`continuation`](mod@continuation): natural-parameter continuation with a tangent predictor;
//! * [`arclength`](mod@arclength): pseudo-arclength continuation through folds (AUTO's
//!   integral condition as an augmented two-point problem, solved by the same O(N) Newton and
//!   mesh refinement), fold location, and the count of unstable directions along a branch
//!   ([`unstable_directions`]);
//! * [`multiseg_arc`]: the same continuation for multi-segment problems
//!   ([`multiseg_arc::multi_arclength`]: the augmented problem with `ξ` in every segment and
//!   `λ` one more global).
//!
//! ```
//! use turgor_bvp::{BvpProblem, Solution, SolverOptions, solve};
//! // y'' = -y on [0, π/2], y(0) = 0, y(π/2) = 1  →  y = sin s.
//! struct Harmonic;
//! impl BvpProblem for Harmonic {
//!     fn n_states(&self) -> usize { 2 }
//!     fn n_params(&self) -> usize { 0 }
//!     fn n_left(&self) -> usize { 1 }
//!     fn rhs(&self, _s: f64, y: &[f64], _p: &[f64], f: &mut [f64]) { f[0] = y[1]; f[1] = -y[0]; }
//!     fn rhs_jacobian(&self, _s: f64, _y: &[f64], _p: &[f64], j: &mut [f64], _jp: &mut [f64]) {
//!         j[1] = 1.0; j[2] = -1.0;
//!     }
//!     fn bc_left(&self, ya: &[f64], _p: &[f64], g: &mut [f64]) { g[0] = ya[0]; }
//!     fn bc_left_jacobian(&self, _ya: &[f64], _p: &[f64], gy: &mut [f64], _gp: &mut [f64]) { gy[0] = 1.0; }
//!     fn bc_right(&self, yb: &[f64], _p: &[f64], g: &mut [f64]) { g[0] = yb[0] - 1.0; }
//!     fn bc_right_jacobian(&self, _yb: &[f64], _p: &[f64], gy: &mut [f64], _gp: &mut [f64]) { gy[0] = 1.0; }
//! }
//! let x: Vec<f64> = (0..11).map(|i| i as f64 * std::f64::consts::FRAC_PI_2 / 10.0).collect();
//! let guess = Solution::guess(x.clone(), vec![0.0; 22], vec![], 2).unwrap();
//! let sol = solve(&Harmonic, guess, &SolverOptions { tol: 1e-8, ..Default::default() }).unwrap();
//! assert!((sol.eval(0.5)[0] - 0.5f64.sin()).abs() < 1e-8);
//! ```

pub mod abd;
pub mod arclength;
pub mod banded;
pub mod collocation;
pub mod continuation;
pub mod error;
pub mod estimate;
pub mod mirk6;
pub mod multiseg;
pub mod multiseg_arc;
mod newton;
mod pool;
pub mod problem;
pub mod solver;
pub mod stages;

pub use arclength::{
    arclength, unstable_directions, ArcPath, ArclengthError, ArclengthOptions, Branch, BranchPoint,
    Fold, FoldKind, StabilityError, StopReason,
};
pub use continuation::{
    continuation, ContinuationError, ContinuationFailure, ContinuationOptions, Family, StepScale,
};
pub use error::BvpError;
pub use estimate::{bisection_estimate, EstimateOrder, Estimated};
pub use problem::{check_jacobians, BvpProblem, DataDerivative};
pub use solver::{
    newton, solve, solve_fixed_mesh, solve_fixed_mesh_linearized, solve_linearized, Linearization,
    Sensitivity, Solution, SolverOptions,
};
pub use stages::{Linearized, StageScheme, Stages, LOBATTO4, MIRK6};
