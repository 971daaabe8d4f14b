//! # turgor
//!
//! Mechanics of pressurized cellular sheets: the two-dimensional cell of Chandler et al.,
//! "Mechanics of pressurized cellular sheets" (the paper), closed as in `docs/model.md`.
//!
//! * [`walls`]: the cell in physical units ([`SurfaceWall`], [`LateralWall`], [`Cell`], [`Load`]);
//! * [`model`]: the dimensionless boundary-value problem (paper eqs. 1–5, docs/model.md §1–3);
//! * [`flaccid`]: the closed-form flaccid state, where continuation starts;
//! * [`solve`](mod@solve): continuation in pressure and moment, error estimates, `B_eff`;
//! * [`equilibrium`]: outputs (area, strain, curvature, shapes);
//! * [`energy`]: the potential energy of a consistent-closure state (docs/model.md §3.6);
//! * [`asymptotics`]: the paper's closed-form limits;
//! * [`draw`]: the cell outline to scale as SVG (the explorer page and notebooks);
//! * [`units`], [`config`]: parsing physical quantities and TOML cell descriptions.
//!
//! The numerical machinery (collocation, Newton, continuation) is the separate crate
//! [`turgor_bvp`], which knows nothing about cells.

pub mod actuator;
pub mod asymptotics;
pub mod chain;
pub mod closure;
pub mod config;
pub mod design;
pub mod draw;
pub mod energy;
pub mod equilibrium;
pub mod error;
pub mod flaccid;
pub mod folds;
pub mod leaf;
pub mod membrane;
pub mod model;
pub mod paper;
pub mod reciprocity;
pub mod rod;
pub mod solve;
pub mod symmetric;
pub mod table;
pub mod units;
pub mod validity;
pub mod walls;

pub use closure::{Closure, Natural, Variant};
pub use error::{ConvergenceError, Error, InputError};
pub use solve::{
    flaccid_response, solve, sweep_pressure_rows, sweep_pressures, Equilibrium, FlaccidResponse,
    Order, SolveOptions,
};
pub use walls::{Cell, LateralWall, Load, SurfaceWall};
