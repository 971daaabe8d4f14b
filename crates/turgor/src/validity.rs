//! Limits of validity of a solution: warnings, not errors (issue: "warn, not fail").
//!
//! * **Large strain.** The walls obey Hooke's law (paper eqs. 1, 4); the paper shades its
//!   plots by `ε_max` because the model is doubtful once strains are no longer small. turgor
//!   warns above [`STRAIN_WARNING`] = 5 %, a conventional bound of linear elasticity for cell
//!   walls and elastomers alike (at `𝒫 ≈ 0.1` the paper's cells reach `ε_max ≈ 5 %`).
//! * **Self-intersection.** Nothing in the model prevents a wall from crossing itself or the
//!   other wall (very long walls, extreme clamp angles); such a solution is not physical.

use crate::equilibrium::Shape;
use crate::solve::Equilibrium;
use std::fmt;

/// Strain above which Hooke's law is considered doubtful.
pub const STRAIN_WARNING: f64 = 0.05;

/// Why a converged solution may not be physical.
#[derive(Debug, Clone, PartialEq)]
pub enum Warning {
    /// `ε_max` above [`STRAIN_WARNING`].
    LargeStrain {
        /// The maximal strain.
        strain: f64,
    },
    /// A wall crosses itself or a lateral wall.
    SelfIntersection,
    /// The top and bottom surface walls cross each other.
    WallsCross,
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Warning::LargeStrain { strain } => write!(
                f,
                "ε_max = {strain:.3} exceeds {STRAIN_WARNING}: Hooke's law (linear elasticity) is doubtful"
            ),
            Warning::SelfIntersection => write!(f, "a wall intersects itself: the solution is not physical"),
            Warning::WallsCross => write!(f, "the top and bottom surface walls cross: the solution is not physical"),
        }
    }
}

fn segments_cross(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let orient = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| {
        (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
    };
    let (d1, d2) = (orient(c, d, a), orient(c, d, b));
    let (d3, d4) = (orient(a, b, c), orient(a, b, d));
    ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
}

/// The closed outline, subsampled to at most ~`max` vertices per wall, tagged by wall
/// (0 top, 1 right lateral, 2 bottom, 3 left lateral).
fn outline(shape: &Shape, max: usize) -> Vec<([f64; 2], u8)> {
    let sub = |xs: &[f64], zs: &[f64], rev: bool, tag: u8, out: &mut Vec<([f64; 2], u8)>| {
        let n = xs.len();
        let step = n.div_ceil(max).max(1);
        let mut idx: Vec<usize> = (0..n).step_by(step).collect();
        if idx.last() != Some(&(n - 1)) {
            idx.push(n - 1);
        }
        if rev {
            idx.reverse();
        }
        out.extend(idx.into_iter().map(|i| ([xs[i], zs[i]], tag)));
    };
    let mut v = Vec::new();
    sub(&shape.top.x, &shape.top.z, false, 0, &mut v);
    sub(&shape.bottom.x, &shape.bottom.z, true, 2, &mut v);
    v
}

/// Check a solution's limits of validity.
pub fn warnings(eq: &Equilibrium) -> Vec<Warning> {
    let mut w = Vec::new();
    if eq.strain_max > STRAIN_WARNING {
        w.push(Warning::LargeStrain {
            strain: eq.strain_max,
        });
    }
    w.extend(crossing(&eq.shape()));
    w
}

/// Whether the closed outline (top wall left→right, right lateral wall, bottom wall
/// right→left, left lateral wall) crosses itself.
pub fn crossing(shape: &Shape) -> Option<Warning> {
    let pts = outline(shape, 200);
    let n = pts.len();
    let mut found = None;
    'outer: for i in 0..n {
        let (a, ta) = pts[i];
        let (b, _) = pts[(i + 1) % n];
        for j in i + 2..n {
            if i == 0 && j == n - 1 {
                continue; // adjacent through the closing edge
            }
            let (c, tc) = pts[j];
            let (d, _) = pts[(j + 1) % n];
            if segments_cross(a, b, c, d) {
                found = Some(if ta != tc {
                    Warning::WallsCross
                } else {
                    Warning::SelfIntersection
                });
                break 'outer;
            }
        }
    }
    found
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{solve, Cell, Load, SolveOptions};

    #[test]
    fn crossing_segments() {
        assert!(segments_cross(
            [0.0, 0.0],
            [1.0, 1.0],
            [0.0, 1.0],
            [1.0, 0.0]
        ));
        assert!(!segments_cross(
            [0.0, 0.0],
            [1.0, 0.0],
            [0.0, 1.0],
            [1.0, 1.0]
        ));
    }

    #[test]
    fn ordinary_cells_are_clean_and_large_strain_is_flagged() {
        let cell = Cell::symmetric(0.5, 1e-4, 0.7).unwrap();
        let eq = solve(
            &cell,
            &Load {
                pressure: 0.01,
                moment: 0.0,
            },
            &SolveOptions::default(),
        )
        .unwrap();
        assert!(warnings(&eq).is_empty(), "{:?}", warnings(&eq));
        let eq = solve(
            &cell,
            &Load {
                pressure: 0.5,
                moment: 0.0,
            },
            &SolveOptions::default(),
        )
        .unwrap();
        assert!(matches!(warnings(&eq)[..], [Warning::LargeStrain { .. }]));
    }

    #[test]
    fn crossing_walls_are_flagged() {
        // Crossings built by hand from a real outline.
        let cell = Cell::symmetric(0.5, 1e-4, 0.7).unwrap();
        let eq = solve(&cell, &Load::default(), &SolveOptions::default()).unwrap();
        let mut shape = eq.shape();
        let mid = shape.top.z.len() / 2;
        shape.top.z[mid] = -1.0;
        assert_eq!(crossing(&eq.shape()), None);
        // Pull the top wall's midpoint below the bottom wall.
        assert_eq!(crossing(&shape), Some(Warning::WallsCross));
        // A loop in the top wall alone: visit two points of the (convex) arc in reverse order,
        // a → c → b → d, so that the chords a–c and b–d cross.
        let mut shape = eq.shape();
        // (Indices 4 apart and even, so that the subsampling to ≤ 200 points keeps both.)
        let i = (shape.top.x.len() / 4) & !3;
        shape.top.x.swap(i + 4, i + 8);
        shape.top.z.swap(i + 4, i + 8);
        assert_eq!(crossing(&shape), Some(Warning::SelfIntersection));
    }
}
