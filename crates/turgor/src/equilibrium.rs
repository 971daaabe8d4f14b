//! Outputs of a converged cell (MODEL.md §5): `φ, t, w`, enclosed area, maximal strain,
//! effective curvature, wall forces and the wall shapes.

use crate::model::{stretch, CellModel, Forces, N_STATES, PHI, T, W};
use crate::walls::Cell;
use serde::Serialize;
use turgor_bvp::collocation::{hermite, stage_value};
use turgor_bvp::Solution;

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

/// Midpoint state of interval `i` of the Lobatto IIIA solution (the collocation stage).
fn midpoint(sol: &Solution, i: usize, out: &mut [f64]) {
    let n = sol.n;
    let (a, b, e) = (i * n, (i + 1) * n, (i + 2) * n);
    let (y, f) = (&sol.y, &sol.f);
    stage_value(
        sol.x[i + 1] - sol.x[i],
        &y[a..b],
        &y[b..e],
        &f[a..b],
        &f[b..e],
        out,
    );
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

/// Compute the scalar outputs of a converged solution.
pub fn scalars(model: &CellModel, sol: &Solution) -> Scalars {
    scalars_of_walls(model, sol, BOTH_WALLS)
}

/// [`scalars`], with the wall integrals (area) and maxima (strain) taken over `walls`, each
/// wall's part of the area weighted: [`BOTH_WALLS`], or [`TOP_WALL_TWICE`] for a
/// mirror-symmetric solution, whose bottom wall is the top wall's mirror image.
pub fn scalars_of_walls(model: &CellModel, sol: &Solution, walls: &[(usize, f64)]) -> Scalars {
    use crate::model::wall_rhs;
    let p = &sol.p;
    let (w, phi, t) = (p[W], p[PHI], p[T]);
    let forces = model.forces(p);
    let (sp, cp) = phi.sin_cos();
    let corner = [-w / 2.0 - t / 2.0 * sp, -w / 2.0 + t / 2.0 * sp];
    let n = N_STATES;
    let nodes = sol.nodes();
    let mut ym = vec![0.0; n];
    let mut fm = [0.0; 4];
    // Area by Green's theorem (half cell, counter-clockwise): lateral wall w t cos φ / 2,
    // bottom wall +∫ X dz, top wall −∫ X dz; Simpson's rule on the collocation stages is the
    // Lobatto IIIA quadrature, so the area is 4th-order accurate like the states.
    let mut integral = 0.0;
    let mut best = (0.0f64, 0usize);
    for i in 0..nodes {
        let e = strain_at(model, &forces, sol.node(i), walls);
        if e > best.0 {
            best = (e, i);
        }
    }
    // Wall `w`'s part of the integrand, −σ X z' (σ = +1 top, −1 bottom), from its (x, z').
    let part = |w: usize, x: f64, dz: f64| -model.walls[w].sigma * (corner[w] + x) * dz;
    for i in 0..nodes - 1 {
        let h = sol.x[i + 1] - sol.x[i];
        midpoint(sol, i, &mut ym);
        for &(w, weight) in walls {
            let o = 4 * w;
            wall_rhs(
                &model.walls[w],
                model.pressure,
                forces.t[w],
                forces.n[w],
                &ym[o..o + 4],
                &mut fm,
            );
            let (a, b) = (i * n + o, (i + 1) * n + o);
            let ga = part(w, sol.y[a], sol.f[a + 1]);
            let gm = part(w, ym[o], fm[1]);
            let gb = part(w, sol.y[b], sol.f[b + 1]);
            integral += weight * h / 6.0 * (ga + 4.0 * gm + gb);
        }
        let e = strain_at(model, &forces, &ym, walls);
        if e > best.0 {
            best = (e, i);
        }
    }
    let area = 2.0 * (w * t * cp / 2.0 + integral);
    // Polish the maximal strain on the interpolant around the best sample (golden section on
    // each adjacent interval).
    let mut strain_max = best.0;
    // The interpolant of the listed walls' states only.
    let used = 4 * (1 + walls.iter().map(|&(w, _)| w).max().unwrap_or(0));
    let mut v = vec![0.0; used];
    let mut d = vec![0.0; used];
    let lo_i = best.1.saturating_sub(1);
    let hi_i = (best.1 + 1).min(nodes - 2);
    for i in lo_i..=hi_i {
        let mut eval = |tt: f64| {
            hermite(&sol.x, &sol.y, &sol.f, n, i, tt, &mut v, &mut d);
            strain_at(model, &forces, &v, walls)
        };
        let g = 0.5 * (5.0f64.sqrt() - 1.0);
        let (mut a, mut b) = (0.0, 1.0);
        let mut c1 = b - g * (b - a);
        let mut c2 = a + g * (b - a);
        let (mut f1, mut f2) = (eval(c1), eval(c2));
        // 25 steps leave a bracket of 0.618²⁵ ≈ 6e-6 of the interval: the value at the best
        // sample is below the maximum by ~½ε''(6e-6 h)² ≲ 4e-11 × (the strain's variation
        // over the interval), far below any error target.
        for _ in 0..25 {
            if f1 > f2 {
                b = c2;
                c2 = c1;
                f2 = f1;
                c1 = b - g * (b - a);
                f1 = eval(c1);
            } else {
                a = c1;
                c1 = c2;
                f1 = f2;
                c2 = a + g * (b - a);
                f2 = eval(c2);
            }
        }
        strain_max = strain_max.max(f1).max(f2);
    }
    Scalars {
        w,
        phi,
        t,
        area,
        strain_max,
        kappa: 2.0 * sp / w,
    }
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
        let sigma = model.walls[wi].sigma;
        let c = model.walls[wi].half_length;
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
