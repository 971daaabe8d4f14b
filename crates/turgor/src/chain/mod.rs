//! Finite sheets: chains of `N` cells (`docs/model.md` §8).
//!
//! A chain is a row of cells along `x` — each with its own surface walls, pressure and natural
//! curvature — joined by lateral walls: end walls `0` and `N` and shared walls between them.
//! Wall 0 is clamped; wall `N` may carry an end couple and an end force; gravity acts on the
//! cells' contents through hydrostatics (and optionally on the walls). Nothing is reduced by
//! symmetry: the `2N` surface walls are rods on their own adaptive meshes, coupled through the
//! lateral walls' unknowns and balances ([`model::ChainModel`], a
//! [`turgor_bvp::multiseg`] problem). [`solve_chain`] starts a uniform chain from its
//! periodic cell copied along it, any other by continuation from the stress-free flaccid chain
//! in pressure ([`ChainStart`]), then continues in the end loads and gravity, and reports the outputs of
//! `docs/model.md` §8.5 with an error estimate ([`ChainEquilibrium`]). [`trace_couple`]
//! follows a chain's branch through folds in its end couple.

pub mod config;
pub mod model;
mod outputs;
mod solve;
mod start;
pub mod studies;
mod trace;

pub use outputs::{CellOutputs, ChainEquilibrium, Reaction, RodProfile, WallOutputs};
pub use solve::{
    solve_chain, solve_chain_from, solve_chain_without_fold_search, sweep_chain, ChainSensitivity,
    ChainStart,
};
pub use trace::{trace_couple, ChainFold, ChainTrace, ChainTracePoint};

use crate::closure::Natural;
use crate::error::{require_finite, require_non_negative, InputError};
use crate::walls::{Cell, LateralWall, SurfaceWall};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// The largest number of cells a chain may have (the solver's cost is linear in it; 10 000
/// cells take minutes).
pub const MAX_CELLS: usize = 10_000;

/// How a wall shared by two cells is built from the periodic cell's lateral walls
/// (`docs/model.md` §8.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SharedWalls {
    /// Two of the periodic cell's walls back to back: twice the end walls' thickness, hence
    /// twice their stretching modulus and their weight.
    #[default]
    Double,
    /// One wall shared by two cells: the end walls' modulus (the printed device).
    Single,
}

impl SharedWalls {
    /// The wall two cells share, built from the periodic cell's lateral wall `wall`
    /// (`docs/model.md` §8.3): two of them back to back (`Double`: twice the thickness, so
    /// twice the stretching modulus `E h` and twice the weight) or one (`Single`).
    pub fn shared(self, wall: LateralWall) -> LateralWall {
        match self {
            SharedWalls::Double => LateralWall {
                thickness: 2.0 * wall.thickness,
                ..wall
            },
            SharedWalls::Single => wall,
        }
    }
}

impl FromStr for SharedWalls {
    type Err = InputError;
    fn from_str(s: &str) -> Result<Self, InputError> {
        match s.trim().to_ascii_lowercase().as_str() {
            "double" => Ok(SharedWalls::Double),
            "single" => Ok(SharedWalls::Single),
            _ => Err(InputError::Config(format!(
                "invalid shared walls = {s:?}: valid values are double, single"
            ))),
        }
    }
}

impl fmt::Display for SharedWalls {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            SharedWalls::Double => "double",
            SharedWalls::Single => "single",
        })
    }
}

/// One cell of a chain: its surface walls and their natural curvature.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ChainCell {
    /// Top surface wall.
    pub top: SurfaceWall,
    /// Bottom surface wall.
    pub bottom: SurfaceWall,
    /// The walls' natural curvature (`docs/model.md` §3.3).
    pub natural: Natural,
}

/// A chain of `N` cells: `N` cells and `N + 1` lateral walls (physical units).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Chain {
    /// The cells, left to right.
    pub cells: Vec<ChainCell>,
    /// The lateral walls `0 … N` (wall 0 clamped).
    pub walls: Vec<LateralWall>,
}

/// Gravity on a chain (along `−z`).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Gravity {
    /// Acceleration `g` (m/s²).
    pub acceleration: f64,
    /// Density `ρ_c` of the cells' contents (kg/m³): their weight acts through hydrostatics.
    pub content_density: f64,
    /// Density of the walls (kg/m³), for their own weight; 0 for weightless walls.
    pub wall_density: f64,
}

/// The loads on a chain (per unit depth).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ChainLoad {
    /// Each cell's pressure at the height of its centre (Pa).
    pub pressures: Vec<f64>,
    /// The couple at wall `N` (N·m per m), positive bending the chain concave down.
    pub couple: f64,
    /// The force at wall `N`'s centre (N per m), `[x, z]`.
    pub force: [f64; 2],
    /// Gravity, if any.
    pub gravity: Gravity,
}

impl ChainLoad {
    /// A uniform pressure `p` in `cells` cells, no other load.
    pub fn uniform(cells: usize, p: f64) -> Self {
        Self {
            pressures: vec![p; cells],
            ..Self::default()
        }
    }

    /// Check the loads for a chain of `cells` cells.
    pub fn validate(&self, cells: usize) -> Result<(), InputError> {
        if self.pressures.len() != cells {
            return Err(InputError::Config(format!(
                "the load has {} pressures for a chain of {cells} cells",
                self.pressures.len()
            )));
        }
        for p in &self.pressures {
            require_non_negative("pressure", *p)?;
        }
        require_finite("couple", self.couple)?;
        require_finite("force x", self.force[0])?;
        require_finite("force z", self.force[1])?;
        require_non_negative("gravity", self.gravity.acceleration)?;
        require_non_negative("content density", self.gravity.content_density)?;
        require_non_negative("wall density", self.gravity.wall_density)?;
        Ok(())
    }
}

impl Chain {
    /// `n` copies of `cell` (its lateral wall the end walls; a shared wall
    /// [`SharedWalls::shared`] from it).
    pub fn uniform(
        cell: &Cell,
        n: usize,
        shared: SharedWalls,
        natural: Natural,
    ) -> Result<Self, InputError> {
        if !(1..=MAX_CELLS).contains(&n) {
            return Err(InputError::range(
                "cells",
                n as f64,
                format!("an integer in [1, {MAX_CELLS}]"),
            ));
        }
        let end = cell.lateral;
        let inner = shared.shared(end);
        let walls = (0..=n)
            .map(|i| if i == 0 || i == n { end } else { inner })
            .collect();
        let chain = Self {
            cells: vec![
                ChainCell {
                    top: cell.top,
                    bottom: cell.bottom,
                    natural,
                };
                n
            ],
            walls,
        };
        chain.validate()?;
        Ok(chain)
    }

    /// The same chain with every cell's natural curvature `natural`.
    pub fn with_natural(&self, natural: Natural) -> Self {
        let mut c = self.clone();
        for cell in &mut c.cells {
            cell.natural = natural;
        }
        c
    }

    /// Number of cells `N`.
    pub fn len(&self) -> usize {
        self.cells.len()
    }

    /// Whether the chain has no cells (never, for a validated chain).
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    /// Cell `j` (0-based) as a periodic cell with its left lateral wall: what its flaccid
    /// shape and natural curvature are computed from.
    pub fn periodic_cell(&self, j: usize) -> Cell {
        Cell {
            top: self.cells[j].top,
            bottom: self.cells[j].bottom,
            lateral: self.walls[j],
        }
    }

    /// Check the chain: `1 ≤ N ≤ MAX_CELLS`, `N + 1` walls of one relaxed length, every cell
    /// a valid cell with every one of its walls.
    pub fn validate(&self) -> Result<(), InputError> {
        let n = self.cells.len();
        if !(1..=MAX_CELLS).contains(&n) {
            return Err(InputError::range(
                "cells",
                n as f64,
                format!("an integer in [1, {MAX_CELLS}]"),
            ));
        }
        if self.walls.len() != n + 1 {
            return Err(InputError::Config(format!(
                "a chain of {n} cells needs {} lateral walls, not {}",
                n + 1,
                self.walls.len()
            )));
        }
        let ll = self.walls[0].length;
        for (i, w) in self.walls.iter().enumerate() {
            if w.length != ll {
                return Err(InputError::Config(format!(
                    "lateral wall {i} has length {:e} m, wall 0 {ll:e} m: all lateral walls of \
                     a chain must have the same relaxed length",
                    w.length
                )));
            }
        }
        for j in 0..n {
            for wall in [j, j + 1] {
                Cell {
                    lateral: self.walls[wall],
                    ..self.periodic_cell(j)
                }
                .validate()
                .map_err(|e| InputError::Config(format!("cell {} (wall {wall}): {e}", j + 1)))?;
            }
        }
        Ok(())
    }

    /// The reference length `L̄` (the first cell's mean surface-wall length).
    pub fn mean_length(&self) -> f64 {
        self.periodic_cell(0).mean_length()
    }

    /// The reference stretching modulus `Ȳ` (the first cell's).
    pub fn mean_stretching_modulus(&self) -> f64 {
        self.periodic_cell(0).mean_stretching_modulus()
    }

    /// The lateral walls' relaxed length `L_L`.
    pub fn lateral_length(&self) -> f64 {
        self.walls[0].length
    }
}
