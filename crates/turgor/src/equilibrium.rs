//! Outputs of a converged cell (docs/model.md §5): `φ, t, w`, enclosed area, maximal strain,
//! effective curvature, wall forces and the wall shapes.

use crate::model::{stretch, CellModel, Forces, N_STATES, PHI, T, W};
use crate::walls::Cell;
use serde::Serialize;
use turgor_bvp::stages::interpolate;
use turgor_bvp::{Linearized, Solution, StageScheme, Stages};

/// Scalar outputs of one discrete solution, dimensionless as in [`CellModel`]
/// (lengths over `L̄`, forces over `Ȳ`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Scalars {
    /// Cell width `w`.
    pub w: f64,
    /// Lateral-wall angle `φ` (rad).
    pub phi: f64,
    /// Deformed lateral-wall length `t`.
    pub t: f64,
    /// Area of the whole closed cell.
    pub area: f64,
    /// `ε_max = max |α − 1|` over both walls.
    pub strain_max: f64,
    /// Effective curvature `κ_eff = 2 sin φ / w` (paper eq. 12).
    pub kappa: f64,
}

fn strain_at(model: &CellModel, forces: &Forces, y: &[f64], walls: &[(usize, f64)]) -> f64 {
    walls
        .iter()
        .map(|&(w, _)| (stretch(model, w, &y[4 * w..4 * w + 4], forces) - 1.0).abs())
        .fold(0.0, f64::max)
}

/// Both walls of a cell, with weight 1 (see [`scalars_of_walls`]).
pub const BOTH_WALLS: &[(usize, f64)] = &[(0, 1.0), (1, 1.0)];
/// The top wall with weight 2: the two equal halves of a mirror-symmetric solution.
pub const TOP_WALL_TWICE: &[(usize, f64)] = &[(0, 2.0)];

/// What the scalars of a discrete solution need besides its node values: its scheme, its
/// stage values and slopes ([`Stages`]) for the area quadrature, and, for the 6th-order
/// scheme, the second derivatives at the nodes of its quintic interpolant (the 4th-order
/// scheme's is the cubic Hermite one). All for the full (two-wall) solution.
#[derive(Debug, Clone, PartialEq)]
pub struct SolutionData {
    /// The scheme.
    pub scheme: StageScheme,
    /// Stages of the solution.
    pub stages: Stages,
    /// `y''` at the nodes (node-major), for the quintic interpolant; `None`: cubic.
    pub second: Option<Vec<f64>>,
}

impl SolutionData {
    /// The data of the solution `lin` linearizes, of `problem`.
    pub fn of<L: Linearized, P: turgor_bvp::BvpProblem>(lin: &L, problem: &P) -> Self {
        Self {
            scheme: L::SCHEME,
            stages: lin.stages().clone(),
            second: lin.second_derivatives(problem),
        }
    }
}

/// The scalar outputs of a converged discrete solution, with the wall integrals (area) and
/// maxima (strain) taken over `walls`, each wall's part of the area weighted: [`BOTH_WALLS`],
/// or [`TOP_WALL_TWICE`] for a mirror-symmetric solution, whose bottom wall is the top wall's
/// mirror image. `data`: the solution's scheme, stages and second derivatives.
pub fn scalars_of_walls(
    model: &CellModel,
    sol: &Solution,
    data: &SolutionData,
    walls: &[(usize, f64)],
) -> Scalars {
    let p = &sol.p;
    let (w, phi, t) = (p[W], p[PHI], p[T]);
    let forces = model.forces(p);
    let (sp, cp) = phi.sin_cos();
    let corner = [-w / 2.0 - t / 2.0 * sp, -w / 2.0 + t / 2.0 * sp];
    let n = N_STATES;
    let nodes = sol.nodes();
    let st = &data.stages;
    // Area by Green's theorem (half cell, counter-clockwise): lateral wall w t cos φ / 2,
    // bottom wall +∫ X dz, top wall −∫ X dz, by the scheme's quadrature on its stages (the
    // integral as an extra state of the scheme: as accurate as the states).
    let part = |w: usize, x: f64, dz: f64| -model.walls[w].rod.sigma * (corner[w] + x) * dz;
    let mut integral = 0.0;
    for i in 0..nodes - 1 {
        let h = sol.x[i + 1] - sol.x[i];
        for &(w, weight) in walls {
            let (a, b) = (i * n + 4 * w, (i + 1) * n + 4 * w);
            let (left, right) = (
                part(w, sol.y[a], sol.f[a + 1]),
                part(w, sol.y[b], sol.f[b + 1]),
            );
            let stage = |r: usize| part(w, st.y[r][a], st.f[r][a + 1]);
            integral += weight * data.scheme.interval(h, left, right, stage);
        }
    }
    let area = 2.0 * (w * t * cp / 2.0 + integral);
    // The maximal strain: sampled at the nodes and the interval midpoints of the scheme's
    // interpolant (as accurate as the node values: quintic for the 6th-order scheme, cubic
    // Hermite for the 4th-order one), then polished around the best sample (golden section on
    // its interval and the two adjacent ones).
    // The interpolant of the listed walls' states only.
    let used = 4 * (1 + walls.iter().map(|&(w, _)| w).max().unwrap_or(0));
    let (mut v, mut d) = (vec![0.0; used], vec![0.0; used]);
    let eval = |i: usize, tt: f64| {
        interpolate(
            &sol.x,
            &sol.y,
            &sol.f,
            data.second.as_deref(),
            n,
            i,
            tt,
            &mut v,
            &mut d,
        );
        strain_at(model, &forces, &v, walls)
    };
    let strain_max = interpolant_max(nodes - 1, eval);
    Scalars {
        w,
        phi,
        t,
        area,
        strain_max,
        kappa: 2.0 * sp / w,
    }
}

/// The largest value of `eval(i, t)` (a function on interval `i` of a mesh at relative position
/// `t ∈ [0, 1]`, e.g. a strain of the solution's interpolant) over `intervals` intervals:
/// sampled at the nodes and the interval midpoints, then polished around the best sample by
/// golden-section search on its interval and the two adjacent ones.
pub(crate) fn interpolant_max(intervals: usize, mut eval: impl FnMut(usize, f64) -> f64) -> f64 {
    let mut best = (0.0f64, 0usize);
    for i in 0..intervals {
        let samples: &[f64] = if i + 1 == intervals {
            &[0.0, 0.5, 1.0]
        } else {
            &[0.0, 0.5]
        };
        for &tt in samples {
            let e = eval(i, tt);
            if e > best.0 {
                best = (e, i);
            }
        }
    }
    let mut largest = best.0;
    let lo_i = best.1.saturating_sub(1);
    let hi_i = (best.1 + 1).min(intervals - 1);
    for i in lo_i..=hi_i {
        let mut at = |tt: f64| eval(i, tt);
        let g = 0.5 * (5.0f64.sqrt() - 1.0);
        let (mut a, mut b) = (0.0, 1.0);
        let mut c1 = b - g * (b - a);
        let mut c2 = a + g * (b - a);
        let (mut f1, mut f2) = (at(c1), at(c2));
        // 25 steps leave a bracket of 0.618²⁵ ≈ 6e-6 of the interval: the value at the best
        // sample is below the maximum by ~½ε''(6e-6 h)² ≲ 4e-11 × (the function's variation
        // over the interval), far below any error target.
        for _ in 0..25 {
            if f1 > f2 {
                b = c2;
                c2 = c1;
                f2 = f1;
                c1 = b - g * (b - a);
                f1 = at(c1);
            } else {
                a = c1;
                c1 = c2;
                f1 = f2;
                c2 = a + g * (b - a);
                f2 = at(c2);
            }
        }
        largest = largest.max(f1).max(f2);
    }
    largest
}

/// One wall's profile, in the cell's frame (origin midway between the lateral walls'
/// midpoints, `z` up), physical units.
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct WallProfile {
    /// Reference arclength from the wall's left end (m).
    pub s: Vec<f64>,
    /// Horizontal position (m).
    pub x: Vec<f64>,
    /// Vertical position (m).
    pub z: Vec<f64>,
    /// Inclination `θ` (rad).
    pub theta: Vec<f64>,
    /// Axial stretch `α`.
    pub alpha: Vec<f64>,
    /// Bending moment `m = B θ'` (N, per unit depth).
    pub moment: Vec<f64>,
}

/// The cell outline: both full surface walls and the two lateral walls' end points.
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct Shape {
    /// Top surface wall, left end to right end.
    pub top: WallProfile,
    /// Bottom surface wall, left end to right end.
    pub bottom: WallProfile,
    /// Left lateral wall `[(x, z) top end, (x, z) bottom end]`.
    pub left_lateral: [[f64; 2]; 2],
    /// Right lateral wall.
    pub right_lateral: [[f64; 2]; 2],
}

/// The wall shapes of a converged solution, in physical units.
pub fn shape(model: &CellModel, cell: &Cell, sol: &Solution) -> Shape {
    let lref = cell.mean_length();
    let yref = cell.mean_stretching_modulus();
    let p = &sol.p;
    let (w, phi, t) = (p[W], p[PHI], p[T]);
    let forces = model.forces(p);
    let (sp, cp) = phi.sin_cos();
    let mut walls = [WallProfile::default(), WallProfile::default()];
    for (wi, prof) in walls.iter_mut().enumerate() {
        let sigma = model.walls[wi].rod.sigma;
        let c = model.walls[wi].rod.scale;
        let x0 = -w / 2.0 - sigma * t / 2.0 * sp;
        let z0 = sigma * t / 2.0 * cp;
        let nodes = sol.nodes();
        let mut push = |s: f64, x: f64, z: f64, th: f64, a: f64, m: f64| {
            prof.s.push(s * lref);
            prof.x.push(x * lref);
            prof.z.push(z * lref);
            prof.theta.push(th);
            prof.alpha.push(a);
            prof.moment.push(m * yref * lref);
        };
        for i in 0..nodes {
            let y = sol.node(i);
            let yw = &y[4 * wi..4 * wi + 4];
            let a = stretch(model, wi, yw, &forces);
            push(sol.x[i] * c, x0 + yw[0], z0 + yw[1], yw[2], a, yw[3]);
        }
        // Mirror image for the right half (skip the shared midpoint).
        for i in (0..nodes - 1).rev() {
            let y = sol.node(i);
            let yw = &y[4 * wi..4 * wi + 4];
            let a = stretch(model, wi, yw, &forces);
            push(
                (2.0 - sol.x[i]) * c,
                -(x0 + yw[0]),
                z0 + yw[1],
                -yw[2],
                a,
                yw[3],
            );
        }
    }
    let [top, bottom] = walls;
    let top_end = [(-w / 2.0 - t / 2.0 * sp) * lref, t / 2.0 * cp * lref];
    let bot_end = [(-w / 2.0 + t / 2.0 * sp) * lref, -t / 2.0 * cp * lref];
    Shape {
        top,
        bottom,
        left_lateral: [top_end, bot_end],
        right_lateral: [[-top_end[0], top_end[1]], [-bot_end[0], bot_end[1]]],
    }
}
