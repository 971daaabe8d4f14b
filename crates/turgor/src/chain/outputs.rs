//! The outputs of a chain (`docs/model.md` §8.5): per cell, per wall and for the whole chain,
//! from a discrete solution and its stages; their exact derivatives along a sensitivity.

use super::model::{wall_centres, ChainModel, WallGeometry, NX, NZ};
use crate::equilibrium::{interpolant_max, Shape, SolutionData, WallProfile};
use crate::validity::Warning;
use serde::Serialize;
use turgor_bvp::multiseg::{
    MultiLinearization, MultiSegmentProblem, MultiSensitivity, MultiSolution,
};
use turgor_bvp::solver::Scheme;
use turgor_bvp::stages::interpolate;
use turgor_bvp::{Stages, LOBATTO4};

/// Per rod, what the outputs of the discrete solution `lin` linearizes need besides its
/// node values: the scheme, the stages, the quintic interpolant's second derivatives (6th
/// order).
pub(crate) fn solution_data<S: Scheme, P: MultiSegmentProblem + ?Sized>(
    problem: &P,
    lin: &mut MultiLinearization<S>,
) -> Vec<SolutionData> {
    let stages = lin.stages();
    let second = lin.second_derivatives(problem);
    stages
        .into_iter()
        .enumerate()
        .map(|(r, stages)| SolutionData {
            scheme: S::STAGES,
            stages,
            second: second.as_ref().map(|v| v[r].clone()),
        })
        .collect()
}

/// [`SolutionData`] of a 4th-order solution from its stages (cubic interpolant).
pub(crate) fn lobatto_data(stages: Vec<Stages>) -> Vec<SolutionData> {
    stages
        .into_iter()
        .map(|stages| SolutionData {
            scheme: LOBATTO4,
            stages,
            second: None,
        })
        .collect()
}

/// One cell's outputs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CellOutputs {
    /// `ŵ = |c_j − c_{j−1}|/L̄`.
    pub w_hat: f64,
    /// `Â = A_j/(L_L L̄)`.
    pub area_hat: f64,
    /// `κ̂ = L_L κ_j`, `κ_j = 2 sin(Δ_j/2)/w_j`, `Δ_j = φ_{j−1} − φ_j` (positive: concave down).
    pub kappa_hat: f64,
    /// `ε_max` over the cell's two surface walls.
    pub strain_max: f64,
    /// `w_j` (m).
    pub w: f64,
    /// `A_j` (m² per m).
    pub area: f64,
    /// `κ_j` (1/m).
    pub kappa: f64,
}

/// One lateral wall's outputs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WallOutputs {
    /// Centre `x/L̄`.
    pub x_hat: f64,
    /// Centre `z/L̄`.
    pub z_hat: f64,
    /// Tilt `φ_i` (rad, counter-clockwise).
    pub phi: f64,
    /// `t̂ = t_i/L_L`.
    pub t_hat: f64,
}

/// The clamp's reaction on wall 0.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Reaction {
    /// Force `x` over `Ȳ`.
    pub force_x_hat: f64,
    /// Force `z` over `Ȳ`.
    pub force_z_hat: f64,
    /// Couple (counter-clockwise) over `Ȳ L_L`.
    pub couple_hat: f64,
}

/// The dimensionless measures of a discrete chain solution, in model units (lengths over
/// `L̄`, forces over `Ȳ`), in the order the error estimate compares them.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Measures {
    /// Per cell `(w, area, κ, ε_max)`.
    pub cells: Vec<[f64; 4]>,
    /// Per wall `(c_x, c_z, φ, t)`.
    pub walls: Vec<[f64; 4]>,
    /// `(R_x, R_z, C)`.
    pub reaction: [f64; 3],
}

/// `∫ z x' ds` over one rod by its scheme's quadrature (Simpson with the midpoint stage at
/// 4th order, Boole's rule on the three stages at 6th), and, given a derivative
/// `(dy, d_stages)` of the solution, its derivative.
fn rod_z_dx(
    sol: &turgor_bvp::Solution,
    data: &SolutionData,
    d: Option<(&[f64], &Stages)>,
) -> (f64, f64) {
    let n = sol.n;
    let (w, st) = (&data.scheme, &data.stages);
    let term = |y: &[f64], f: &[f64], k: usize| y[k * n + 1] * f[k * n];
    let dterm = |y: &[f64], f: &[f64], dy: &[f64], df: &[f64], k: usize| {
        let a = k * n;
        dy[a + 1] * f[a] + y[a + 1] * df[a]
    };
    let (mut v, mut dv) = (0.0, 0.0);
    for i in 0..sol.nodes() - 1 {
        let h = sol.x[i + 1] - sol.x[i];
        let node = |k| term(&sol.y, &sol.f, k);
        v += w.interval(h, node(i), node(i + 1), |r| term(&st.y[r], &st.f[r], i));
        if let Some((dy, ds)) = d {
            let node = |k| dterm(&sol.y, &sol.f, dy, &ds.f_nodes, k);
            let stage = |r: usize| dterm(&st.y[r], &st.f[r], &ds.y[r], &ds.f[r], i);
            dv += w.interval(h, node(i), node(i + 1), stage);
        }
    }
    (v, dv)
}

/// `−∫ z dx` along the straight segment from `p` to `q` (and its derivative along `(dp, dq)`).
fn segment_z_dx(p: [f64; 2], q: [f64; 2], dp: [f64; 2], dq: [f64; 2]) -> (f64, f64) {
    let v = -0.5 * (p[1] + q[1]) * (q[0] - p[0]);
    let dv = -0.5 * (dp[1] + dq[1]) * (q[0] - p[0]) - 0.5 * (p[1] + q[1]) * (dq[0] - dp[0]);
    (v, dv)
}

/// The area of every cell, `A = −∮ z dx` counter-clockwise (bottom wall left to right, right
/// lateral wall up, top wall right to left, left lateral wall down), and, along a
/// sensitivity `d` with its stage derivatives, the areas' derivatives. On the rods the
/// integral is the scheme's own quadrature of `z x'`, the one that integrates their
/// pressure loads `σ p (z', −x')`: the hydrostatic force on the walls of a discrete cell is
/// exactly `ρ_c g` times this area.
pub(crate) fn cell_areas(
    model: &ChainModel,
    sol: &MultiSolution,
    data: &[SolutionData],
    d: Option<(&MultiSensitivity, &[Stages])>,
) -> (Vec<f64>, Vec<f64>) {
    let n = model.cells();
    let g = &sol.globals;
    let dg = d.map(|(s, _)| &s.globals[..]);
    let mut areas = Vec::with_capacity(n);
    let mut rates = Vec::with_capacity(n);
    for j in 1..=n {
        let (top, bottom) = (2 * (j - 1), 2 * (j - 1) + 1);
        let rod = |r: usize| {
            rod_z_dx(
                &sol.segments[r],
                &data[r],
                d.map(|(s, st)| (&s.segments[r].dy[..], &st[r])),
            )
        };
        let ((vt, dvt), (vb, dvb)) = (rod(top), rod(bottom));
        // In the cell's frame, from its left wall's centre (the rods' origin).
        let (bl, tl) = (
            wall_end(g, dg, j - 1, -1.0, false),
            wall_end(g, dg, j - 1, 1.0, false),
        );
        let (br, tr) = (
            wall_end(g, dg, j, -1.0, true),
            wall_end(g, dg, j, 1.0, true),
        );
        let (vr, dvr) = segment_z_dx(br.0, tr.0, br.1, tr.1);
        let (vl, dvl) = segment_z_dx(tl.0, bl.0, tl.1, bl.1);
        areas.push(-(vb - vt) + vr + vl);
        rates.push(-(dvb - dvt) + dvr + dvl);
    }
    (areas, rates)
}

/// Wall `i`'s top (`sign = 1`) or bottom end, from its own centre or (`from_previous`) from
/// the previous wall's, and its derivative along `dg` (zero without).
fn wall_end(
    g: &[f64],
    dg: Option<&[f64]>,
    i: usize,
    sign: f64,
    from_previous: bool,
) -> ([f64; 2], [f64; 2]) {
    let w = WallGeometry::of(i, &g[4 * i..4 * i + 4]);
    let p = if from_previous {
        w.end_from_previous(sign)
    } else {
        w.arm(sign)
    };
    let Some(dg) = dg else {
        return (p, [0.0; 2]);
    };
    // d(end) = dΔc + (sign t/2) dd + (sign/2) d dt, dd = −e dφ
    let (dc, dphi, dt) = if i == 0 {
        ([0.0, 0.0], 0.0, dg[3])
    } else {
        ([dg[4 * i], dg[4 * i + 1]], dg[4 * i + 2], dg[4 * i + 3])
    };
    let dc = if from_previous { dc } else { [0.0; 2] };
    let h = 0.5 * sign;
    let dp = [
        dc[0] - h * w.t * w.e[0] * dphi + h * w.d[0] * dt,
        dc[1] - h * w.t * w.e[1] * dphi + h * w.d[1] * dt,
    ];
    (p, dp)
}

/// The largest strain `|α − 1|` of one rod on its scheme's interpolant (cubic Hermite at
/// 4th order, quintic at 6th).
fn rod_strain(
    model: &ChainModel,
    r: usize,
    sol: &turgor_bvp::Solution,
    data: &SolutionData,
) -> f64 {
    let rod = &model.rods[r].rod;
    let n = sol.n;
    let (mut v, mut d) = (vec![0.0; n], vec![0.0; n]);
    interpolant_max(sol.nodes() - 1, |i, t| {
        interpolate(
            &sol.x,
            &sol.y,
            &sol.f,
            data.second.as_deref(),
            n,
            i,
            t,
            &mut v,
            &mut d,
        );
        (rod.point(v[2], [v[NX], v[NZ]]).alpha - 1.0).abs()
    })
}

/// The measures of a converged solution with its stages (per rod, [`solution_data`]).
pub(crate) fn measures(model: &ChainModel, sol: &MultiSolution, data: &[SolutionData]) -> Measures {
    let n = model.cells();
    let g = &sol.globals;
    let centres = wall_centres(g);
    let geometry = |i: usize| WallGeometry::of(i, &g[4 * i..4 * i + 4]);
    let walls: Vec<[f64; 4]> = (0..=n)
        .map(|i| {
            let w = geometry(i);
            [centres[i][0], centres[i][1], w.phi, w.t]
        })
        .collect();
    let (areas, _) = cell_areas(model, sol, data, None);
    let cells = (1..=n)
        .map(|j| {
            let dc = geometry(j).dc;
            let w = dc[0].hypot(dc[1]);
            let delta = walls[j - 1][2] - walls[j][2];
            let strain = |r: usize| rod_strain(model, r, &sol.segments[r], &data[r]);
            let strain = strain(2 * (j - 1)).max(strain(2 * j - 1));
            [w, areas[j - 1], 2.0 * (0.5 * delta).sin() / w, strain]
        })
        .collect();
    Measures {
        cells,
        walls,
        reaction: [g[0], g[1], g[2]],
    }
}

impl Measures {
    /// The error estimate's distance between two measures: relative for widths, areas and
    /// lengths; absolute in radians and per `L̄` for angles and curvatures; the walls'
    /// positions relative to `1 +` the chain's extent (the tip of a long chain is as accurate
    /// as its length); the reaction relative to `1 + |·|`.
    pub(crate) fn distance(&self, other: &Measures) -> f64 {
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(f64::MIN_POSITIVE);
        let abs = |a: f64, b: f64| (a - b).abs();
        let extent = other
            .walls
            .iter()
            .map(|w| w[0].hypot(w[1]))
            .fold(0.0f64, f64::max);
        let pos = |a: f64, b: f64| (a - b).abs() / (1.0 + extent);
        let mut d = 0.0f64;
        for (a, b) in self.cells.iter().zip(&other.cells) {
            d = d
                .max(rel(a[0], b[0]))
                .max(rel(a[1], b[1]))
                .max(abs(a[2], b[2]))
                .max(abs(a[3], b[3]));
        }
        for (a, b) in self.walls.iter().zip(&other.walls) {
            d = d
                .max(pos(a[0], b[0]))
                .max(pos(a[1], b[1]))
                .max(abs(a[2], b[2]))
                .max(rel(a[3], b[3]));
        }
        for (a, b) in self.reaction.iter().zip(&other.reaction) {
            d = d.max(abs(*a, *b) / (1.0 + b.abs()));
        }
        d
    }
}

/// A chain's equilibrium: its outputs (`docs/model.md` §8.5), dimensionless and, where a
/// length or a curvature, in SI units.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChainEquilibrium {
    /// Per cell.
    pub cells: Vec<CellOutputs>,
    /// Per lateral wall `0 … N`.
    pub walls: Vec<WallOutputs>,
    /// `β = φ₀ − φ_N` (rad).
    pub rotation: f64,
    /// Wall `N`'s centre `x/L̄`.
    pub tip_x_hat: f64,
    /// Wall `N`'s centre `z/L̄`.
    pub tip_z_hat: f64,
    /// Total area over `N L_L L̄`.
    pub area_hat: f64,
    /// The clamp's reaction on wall 0.
    pub reaction: Reaction,
    /// `L_L β / Σ w_j`.
    pub mean_kappa_hat: f64,
    /// `β / Σ w_j` (1/m).
    pub mean_kappa: f64,
    /// The estimated error of the outputs ([`Measures::distance`] of the solutions on the
    /// reported meshes and on their bisection, `3|Δ|/15`).
    pub error_estimate: f64,
    /// Mesh nodes (all rods).
    pub nodes: usize,
    /// Validity warnings (large strain).
    pub warnings: Vec<String>,
    /// Whether the outputs come from the 6th-order scheme (MIRK6; else the 4th-order
    /// collocation): unless [`crate::SolveOptions::order`] is [`crate::Order::Fourth`].
    #[serde(skip)]
    pub sixth_order: bool,
    #[serde(skip)]
    pub(crate) model: ChainModel,
    #[serde(skip)]
    pub(crate) solution: MultiSolution,
}

impl ChainEquilibrium {
    /// Build the outputs from measures (model units), the chain's scales and the solution.
    pub(crate) fn new(
        m: &Measures,
        lref: f64,
        lateral: f64,
        error_estimate: f64,
        model: ChainModel,
        solution: MultiSolution,
    ) -> Self {
        let a = lateral / lref; // 𝒜 = L_L/L̄
        let cells: Vec<CellOutputs> = m
            .cells
            .iter()
            .map(|c| CellOutputs {
                w_hat: c[0],
                area_hat: c[1] / a,
                kappa_hat: c[2] * a,
                strain_max: c[3],
                w: c[0] * lref,
                area: c[1] * lref * lref,
                kappa: c[2] / lref,
            })
            .collect();
        let walls: Vec<WallOutputs> = m
            .walls
            .iter()
            .map(|w| WallOutputs {
                x_hat: w[0],
                z_hat: w[1],
                phi: w[2],
                t_hat: w[3] / a,
            })
            .collect();
        let n = cells.len();
        let rotation = walls[0].phi - walls[n].phi;
        let total_w: f64 = m.cells.iter().map(|c| c[0]).sum();
        let total_area: f64 = m.cells.iter().map(|c| c[1]).sum();
        let worst = cells.iter().map(|c| c.strain_max).fold(0.0, f64::max);
        let warnings = if worst > crate::validity::STRAIN_WARNING {
            vec![format!(
                "ε_max = {worst:.3} > {}: Hooke's law is doubtful",
                crate::validity::STRAIN_WARNING
            )]
        } else {
            vec![]
        };
        let mut eq = Self {
            rotation,
            tip_x_hat: walls[n].x_hat,
            tip_z_hat: walls[n].z_hat,
            area_hat: total_area / (n as f64 * a),
            reaction: Reaction {
                force_x_hat: m.reaction[0],
                force_z_hat: m.reaction[1],
                couple_hat: m.reaction[2] / a,
            },
            mean_kappa_hat: a * rotation / total_w,
            mean_kappa: rotation / (total_w * lref),
            error_estimate,
            nodes: solution.nodes(),
            warnings,
            cells,
            walls,
            sixth_order: false,
            model,
            solution,
        };
        eq.warnings.extend(eq.contact_warning());
        eq
    }

    /// The cells whose outline crosses itself ([`crate::validity::crossing`], as for the
    /// single cell: a surface wall looping, or crossing the other or a lateral wall), with
    /// the kind of crossing: such a state is past wall contact, which the model (rods that
    /// pass through each other) does not describe. Crossings between different cells are
    /// not looked for.
    pub fn crossing_cells(&self) -> Vec<(usize, Warning)> {
        let mut shapes: Vec<Shape> = vec![Shape::default(); self.model.cells()];
        for p in self.profiles(1.0, 1.0) {
            let wall = WallProfile {
                x: p.x,
                z: p.z,
                ..WallProfile::default()
            };
            let shape = &mut shapes[p.cell - 1];
            if p.top {
                shape.top = wall;
            } else {
                shape.bottom = wall;
            }
        }
        shapes
            .iter()
            .enumerate()
            .filter_map(|(j, s)| crate::validity::crossing(s).map(|w| (j + 1, w)))
            .collect()
    }

    /// The warning of [`Self::crossing_cells`], if any cell's outline crosses itself.
    fn contact_warning(&self) -> Option<String> {
        let crossing = self.crossing_cells();
        let (_, first) = crossing.first()?;
        let cells: Vec<String> = crossing
            .iter()
            .take(10)
            .map(|(j, _)| j.to_string())
            .collect();
        let more = if crossing.len() > 10 { ", …" } else { "" };
        Some(format!(
            "cell{} {}{more}: {first} (the model has no wall contact)",
            if crossing.len() > 1 { "s" } else { "" },
            cells.join(", ")
        ))
    }

    /// The discrete solution (dimensionless, [`ChainModel`]).
    pub fn solution(&self) -> &MultiSolution {
        &self.solution
    }

    /// The dimensionless model solved.
    pub fn model(&self) -> &ChainModel {
        &self.model
    }
}

/// One surface wall of a chain, in physical units (`x` along the chain from the clamped
/// wall's centre, `z` up).
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct RodProfile {
    /// The cell (1-based).
    pub cell: usize,
    /// Whether it is the top wall.
    pub top: bool,
    /// Reference arclength from the cell's left wall (m).
    pub s: Vec<f64>,
    /// Position (m).
    pub x: Vec<f64>,
    /// Position (m).
    pub z: Vec<f64>,
    /// Inclination (rad).
    pub theta: Vec<f64>,
    /// Stretch `α`.
    pub alpha: Vec<f64>,
    /// Bending moment (N per m).
    pub moment: Vec<f64>,
    /// Internal force (N per m).
    pub n_x: Vec<f64>,
    /// Internal force (N per m).
    pub n_z: Vec<f64>,
}

impl ChainEquilibrium {
    /// Every surface wall's profile at its mesh nodes, in physical units (lengths ×`L̄`,
    /// forces ×`Ȳ`) given the chain's reference scales `(L̄, Ȳ)`.
    pub fn profiles(&self, lref: f64, yref: f64) -> Vec<RodProfile> {
        let centres = wall_centres(&self.solution.globals);
        self.solution
            .segments
            .iter()
            .enumerate()
            .map(|(r, sol)| {
                let rod = &self.model.rods[r].rod;
                let mut p = RodProfile {
                    cell: r / 2 + 1,
                    top: r.is_multiple_of(2),
                    ..RodProfile::default()
                };
                // The rod's positions are from its cell's left wall's centre.
                let origin = centres[r / 2];
                for i in 0..sol.nodes() {
                    let y = sol.node(i);
                    p.s.push(sol.x[i] * rod.scale * lref);
                    p.x.push((origin[0] + y[0]) * lref);
                    p.z.push((origin[1] + y[1]) * lref);
                    p.theta.push(y[2]);
                    p.alpha.push(rod.point(y[2], [y[NX], y[NZ]]).alpha);
                    p.moment.push(y[super::model::M] * yref * lref);
                    p.n_x.push(y[NX] * yref);
                    p.n_z.push(y[NZ] * yref);
                }
                p
            })
            .collect()
    }

    /// The lateral walls' end points `[(x, z) top, (x, z) bottom]` in physical units.
    pub fn lateral_walls(&self, lref: f64) -> Vec<[[f64; 2]; 2]> {
        let g = &self.solution.globals;
        let centres = wall_centres(g);
        (0..=self.model.cells())
            .map(|i| {
                let w = WallGeometry::of(i, &g[4 * i..4 * i + 4]);
                let c = centres[i];
                let (a, b) = (w.arm(1.0), w.arm(-1.0));
                [
                    [(c[0] + a[0]) * lref, (c[1] + a[1]) * lref],
                    [(c[0] + b[0]) * lref, (c[1] + b[1]) * lref],
                ]
            })
            .collect()
    }
}
