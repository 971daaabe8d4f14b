//! Error types: bad input (named parameter, value, valid range) and failed solves.

use thiserror::Error;

/// A parameter outside its valid range, or malformed input.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum InputError {
    /// A numeric parameter outside its valid range.
    #[error("invalid {parameter} = {value}: must be {range}")]
    OutOfRange {
        /// The parameter's name as the user wrote it (e.g. `top.E`, `--aspect`).
        parameter: String,
        /// The value given.
        value: String,
        /// The valid range, in words.
        range: String,
    },
    /// A value that could not be parsed.
    #[error("cannot parse {parameter} = {value:?}: {reason}")]
    Parse {
        /// The parameter's name.
        parameter: String,
        /// The text given.
        value: String,
        /// What was expected.
        reason: String,
    },
    /// A configuration problem (unknown or missing key, unreadable file).
    #[error("{0}")]
    Config(String),
}

impl InputError {
    /// Shorthand for [`InputError::OutOfRange`].
    pub fn range(parameter: impl Into<String>, value: f64, range: impl Into<String>) -> Self {
        InputError::OutOfRange {
            parameter: parameter.into(),
            value: show(value),
            range: range.into(),
        }
    }
}

/// A number as a user would write it: plain between 1e-4 and 1e6 (`0.5`, `20000`), else in
/// exponent form (`1e-300`, not 300 digits), always the shortest text that reads back exactly.
pub fn show(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() || (1e-4..1e6).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Check that `value` is finite and strictly positive.
pub fn require_positive(parameter: &str, value: f64) -> Result<f64, InputError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(InputError::range(parameter, value, "a finite number > 0"))
    }
}

/// Check that `value` is finite and non-negative.
pub fn require_non_negative(parameter: &str, value: f64) -> Result<f64, InputError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(InputError::range(parameter, value, "a finite number ≥ 0"))
    }
}

/// Check that `value` is finite.
pub fn require_finite(parameter: &str, value: f64) -> Result<f64, InputError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(InputError::range(parameter, value, "a finite number"))
    }
}

/// The solver could not follow the equilibrium branch to the requested load.
#[derive(Debug, Clone, PartialEq, Error)]
#[error(
    "no converged equilibrium beyond {what} = {reached:.6e} (target {target:.6e}; last attempt \
     {attempted:.6e}, step {step:.3e}, residual {residual:.2e}): {cause}. Try: {suggestion}"
)]
pub struct ConvergenceError {
    /// Which load was being continued (`pressure` or `moment`, dimensionless).
    pub what: &'static str,
    /// The last value with a converged solution.
    pub reached: f64,
    /// The value asked for.
    pub target: f64,
    /// The value of the last, failed attempt (the target itself when nothing was continued).
    pub attempted: f64,
    /// The last continuation step.
    pub step: f64,
    /// The RMS residual of the last converged solution.
    pub residual: f64,
    /// The solver's reason.
    pub cause: String,
    /// What to try.
    pub suggestion: String,
    /// Where the branch folds, if the continuation stopped at a fold that was located
    /// (pseudo-arclength, [`crate::folds`]): the load at the fold, in the units of `reached`.
    pub fold: Option<f64>,
}

/// Any failure of a turgor computation.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Error {
    /// Bad input.
    #[error(transparent)]
    Input(#[from] InputError),
    /// Non-convergence.
    #[error(transparent)]
    Convergence(#[from] ConvergenceError),
    /// The caller stopped the computation (e.g. on Ctrl-C).
    #[error("stopped: {0}")]
    Stopped(String),
}
