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

impl Warning {
    /// Whether the walls touch or cross ([`Warning::SelfIntersection`], [`Warning::WallsCross`]):
    /// the state is past wall contact, outside what the model (rods that may pass through each
    /// other) describes physically.
    pub fn is_contact(&self) -> bool {
        matches!(self, Warning::SelfIntersection | Warning::WallsCross)
    }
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
    // Proper crossings need overlapping bounding boxes (a cheap rejection of most pairs).
    for k in 0..2 {
        if a[k].max(b[k]) < c[k].min(d[k]) || c[k].max(d[k]) < a[k].min(b[k]) {
            return false;
        }
    }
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
    let seg = |i: usize| (pts[i].0, pts[(i + 1) % n].0);
    // Sweep in x: only segments whose x-ranges overlap can cross (the walls are nearly
    // x-monotone, so this is ~O(n log n) instead of testing all n² pairs). Of all crossing
    // pairs, the first in outline order decides the kind.
    let xmin = |i: usize| seg(i).0[0].min(seg(i).1[0]);
    let xmax = |i: usize| seg(i).0[0].max(seg(i).1[0]);
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| xmin(a).total_cmp(&xmin(b)));
    let mut first: Option<(usize, usize)> = None;
    for (k, &i) in order.iter().enumerate() {
        let end = xmax(i);
        for &j in &order[k + 1..] {
            if xmin(j) > end {
                break;
            }
            let (lo, hi) = (i.min(j), i.max(j));
            let adjacent = hi == lo + 1 || (lo == 0 && hi == n - 1);
            if adjacent || first.is_some_and(|f| f <= (lo, hi)) {
                continue;
            }
            let ((a, b), (c, d)) = (seg(lo), seg(hi));
            if segments_cross(a, b, c, d) {
                first = Some((lo, hi));
            }
        }
    }
    first.map(|(i, j)| {
        if pts[i].1 != pts[j].1 {
            Warning::WallsCross
        } else {
            Warning::SelfIntersection
        }
    })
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

    #[test]
    fn sweep_finds_the_same_crossing_as_all_pairs() {
        // The x-sweep against the plain all-pairs test, on outlines with random kinks.
        let cell = Cell::symmetric(0.5, 1e-4, 0.7).unwrap();
        let eq = solve(&cell, &Load::default(), &SolveOptions::default()).unwrap();
        let all_pairs = |shape: &Shape| {
            let pts = outline(shape, 200);
            let n = pts.len();
            for i in 0..n {
                for j in i + 2..n {
                    if i == 0 && j == n - 1 {
                        continue;
                    }
                    if segments_cross(pts[i].0, pts[(i + 1) % n].0, pts[j].0, pts[(j + 1) % n].0) {
                        return Some(if pts[i].1 != pts[j].1 {
                            Warning::WallsCross
                        } else {
                            Warning::SelfIntersection
                        });
                    }
                }
            }
            None
        };
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut kinds = std::collections::HashSet::new();
        for _ in 0..200 {
            let mut shape = eq.shape();
            for _ in 0..3 {
                let wall = if rnd() < 0.5 {
                    &mut shape.top
                } else {
                    &mut shape.bottom
                };
                let k = ((rnd() * wall.z.len() as f64) as usize).min(wall.z.len() - 1) & !3;
                wall.z[k] += (rnd() - 0.5) * 0.6;
                wall.x[k] += (rnd() - 0.5) * 0.2;
            }
            let expect = all_pairs(&shape);
            kinds.insert(format!("{expect:?}"));
            assert_eq!(crossing(&shape), expect);
        }
        assert!(kinds.len() == 3, "{kinds:?}");
    }
}
