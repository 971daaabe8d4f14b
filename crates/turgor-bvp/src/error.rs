//! Error types of the boundary-value solver.

use thiserror::Error;

/// Why a solve did not produce a solution.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum BvpError {
    /// The Newton matrix has a zero or non-finite pivot (at the given unknown index).
    #[error("singular Newton matrix (zero or non-finite pivot at unknown {row})")]
    Singular { row: usize },
    /// Newton's method did not converge.
    #[error("Newton iteration did not converge after {iterations} iterations (last step norm {step_norm:.3e})")]
    NewtonFailed { iterations: usize, step_norm: f64 },
    /// The residual became NaN or infinite.
    #[error("residual is not finite (NaN or infinite state)")]
    NonFinite,
    /// Mesh refinement would exceed the node budget.
    #[error(
        "mesh refinement needs more than {max_nodes} nodes (max relative residual {residual:.3e})"
    )]
    TooManyNodes { max_nodes: usize, residual: f64 },
    /// The residual still exceeded the tolerance after the allowed number of mesh refinements.
    #[error(
        "the residual was still {residual:.3e} after {rounds} mesh refinements ({nodes} nodes)"
    )]
    RefinementsExhausted {
        rounds: usize,
        nodes: usize,
        residual: f64,
    },
    /// Newton converged, but to a state outside the admissible set of the family being followed
    /// ([`crate::continuation::Family::admissible`]).
    #[error("Newton converged to an inadmissible state (another solution branch)")]
    Inadmissible,
    /// A continuation step's change disagrees with the tangents at its ends
    /// ([`crate::continuation::MAX_PATH_DEFECT`]).
    #[error(
        "the step left the solution branch (path defect {defect:.2}: the branch folds or the \
         corrector jumped to another one)"
    )]
    PathDefect { defect: f64 },
    /// The sign of the Newton matrix's determinant differs between two states of a
    /// continuation path: between them it passed a fold, or a branch point, which a
    /// natural-parameter step may jump unseen.
    #[error(
        "the Newton matrix's determinant changed sign between λ = {from:.6e} and {to:.6e} (the \
         path passed a fold or a branch point)"
    )]
    SignChange { from: f64, to: f64 },
    /// The problem or the initial guess is malformed.
    #[error("invalid input: {0}")]
    Invalid(String),
}
