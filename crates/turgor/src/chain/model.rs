//! A chain of cells as a multi-segment boundary-value problem (`docs/model.md` §8), in
//! dimensionless form (lengths over the reference `L̄`, forces over `Ȳ`).
//!
//! * **Segments**: the `2N` surface walls, rod `2(j−1)` the top wall of cell `j`, rod
//!   `2(j−1) + 1` its bottom wall; each the rod of [`crate::rod`] over its whole reference
//!   length, mapped to `s ∈ [0, 1]`, with states `[x, z, θ, m, n_x, n_z]`, its position
//!   `(x, z)` measured from its cell's left wall's centre `c_{j−1}`.
//! * **Globals**: four per lateral wall, `4i … 4i + 3`: the clamp's reaction `[R_x, R_z, C]`
//!   and the length `t₀` for wall 0, `[Δc_x, Δc_z, φ, t]` for the others, `Δc_i = c_i − c_{i−1}`
//!   the wall's centre from the previous wall's (`c_0 = 0`; the positions along the chain are
//!   their sums, [`wall_centres`]).
//!
//! Every unknown is thus local to its cell: no equation sees an absolute position. (With
//! absolute positions, `|x|` grows to `N w` along the chain and is held to `1e-16 N w`; the
//! long chain amplifies that rounding — a uniform 1000-cell chain's tip rotation, exactly 0 by
//! symmetry, came out 1e-8 – 1e-7, above its error estimate, and Newton's corrections
//! stalled there, above the tolerance.)
//! * **Coupling rows**: four per lateral wall, `4i … 4i + 3`: its force balance (x, z), its
//!   moment balance about its centre and its Hooke law.
//!
//! Each rod depends on the globals of its two walls (positions and angles of its clamps;
//! with gravity, the height of its cell's centre); each wall's rows on the end values of the
//! rods that meet it and on its neighbours' heights (hydrostatics): the reduced system of
//! [`turgor_bvp::multiseg`] is banded.

use crate::rod::{Rod, RodPoint};
use std::f64::consts::{FRAC_PI_2, PI};
use turgor_bvp::multiseg::{
    CouplingJacobian, End, Ends, MultiSegmentDerivative, MultiSegmentProblem, MultiSolution,
};

/// The weight, relative to the positions', of a chain's other unknowns (angles, moments,
/// forces, lengths) in the arclength of a trace through folds ([`turgor_bvp::multiseg_arc`]).
/// With positions measured locally the plain sum of squares weighs a cell's shape no more
/// than its moments and forces, and couple traces of uniform chains through their folds —
/// where the cells fold nearly together — lost their way on the bisected meshes: of 32
/// traces (N = 2, 3; double and single shared walls; Θ = π/2, 3π/8; 𝒫 = 1e-6, 3e-6, 1e-5,
/// 1e-4; to the first fold) 25 completed with every weight 1, all 32 with the positions
/// weighted 100× (others 1, but the N = 4 trace at 𝒫 = 1e-4 then ran out of its 400 points
/// before its fold), and all 32 with the others at 1/100, whose N = 1, 4, 6 traces reached
/// their folds in 6–194 points (with absolute positions and weights 1: 6–255, and none for
/// N = 6 at 𝒫 = 1e-4 within 400).
pub const ARCLENGTH_OTHER_WEIGHT: f64 = 0.01;

/// States per rod: `[x, z, θ, m, n_x, n_z]`.
pub const ROD_STATES: usize = 6;
/// Index of `m` in a rod's states.
pub const M: usize = 3;
/// Index of `n_x`.
pub const NX: usize = 4;
/// Index of `n_z`.
pub const NZ: usize = 5;

/// One surface wall of the chain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainRod {
    /// The rod (`scale = L/L̄`, the whole wall).
    pub rod: Rod,
    /// Its clamping angle `Θ`.
    pub clamp_angle: f64,
    /// Its own weight per unit reference length (`q_w/Ȳ` per `L̄`; 0 without wall weights).
    pub weight: f64,
}

/// One lateral wall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainWall {
    /// `L_L/L̄`.
    pub length: f64,
    /// `Y_L/Ȳ`.
    pub stretching: f64,
    /// Its own weight (over `Ȳ`), acting at its centre.
    pub weight: f64,
}

/// The loads of a chain, dimensionless.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainLoads {
    /// Each cell's pressure at the height of its centre, `P_j L̄/Ȳ`.
    pub pressures: Vec<f64>,
    /// The couple at wall `N`, `M/(Ȳ L̄)`.
    pub couple: f64,
    /// The force at wall `N`'s centre, over `Ȳ`.
    pub force: [f64; 2],
    /// The contents' hydrostatic gradient `𝒢 = ρ_c g L̄²/Ȳ`.
    pub gravity: f64,
    /// The fraction of the walls' own weights applied (1 in a solved state; the load
    /// continuation takes it from 0 with the other loads).
    pub weights: f64,
}

/// The dimensionless chain problem at one load.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainModel {
    /// The `2N` rods, top and bottom of each cell in turn.
    pub rods: Vec<ChainRod>,
    /// The `N + 1` lateral walls.
    pub walls: Vec<ChainWall>,
    /// The loads.
    pub loads: ChainLoads,
    /// Per rod, its globals (its two walls' four each).
    globals: Vec<[usize; 8]>,
    /// The weights `(top, bottom)` of the surface walls' axial forces at a lateral wall's
    /// two ends in its Hooke tension ([`tension_weights`] of `walls`, kept: every wall's
    /// balance needs it, and finding it scans all walls).
    tension: (f64, f64),
}

/// The weights `(top, bottom)` of the axial forces at a lateral wall's ends in its Hooke
/// tension `T = top · axial_top + bottom · axial_bottom` (docs/model.md §8.1, CHAIN.md §2):
/// the top end's alone, `(1, 0)`; with wall weights the mean of the top end's and minus the
/// bottom end's, `(½, −½)`. The two agree wherever nothing but the surface walls loads the
/// wall along itself (the fluid pushes along its normal); they differ at the clamped wall 0
/// under gravity or an end force (its reaction acts at its centre), at wall `N` under an end
/// force, and at walls carrying their own weight.
fn tension_weights(walls: &[ChainWall]) -> (f64, f64) {
    if walls.iter().any(|w| w.weight != 0.0) {
        (0.5, -0.5)
    } else {
        (1.0, 0.0)
    }
}

/// The geometry of one lateral wall: its centre from the previous wall's centre, tilt,
/// length, and the derivatives of its end points and of its direction with respect to its
/// globals `[Δc_x, Δc_z, φ, t]` (zero for the clamped wall 0's reactions).
#[derive(Debug, Clone, Copy)]
pub(crate) struct WallGeometry {
    /// `Δc_i = c_i − c_{i−1}` (zero for wall 0).
    pub dc: [f64; 2],
    pub phi: f64,
    pub t: f64,
    /// `d = (−sin φ, cos φ)`.
    pub d: [f64; 2],
    /// `e = (cos φ, sin φ)` (pointing to the wall's right).
    pub e: [f64; 2],
    /// Whether the wall is the clamped one (its globals are the reaction and `t₀`).
    pub clamped: bool,
}

impl WallGeometry {
    /// Wall `i` from its four globals.
    pub(crate) fn of(i: usize, g: &[f64]) -> Self {
        let (dc, phi, t) = if i == 0 {
            ([0.0, 0.0], 0.0, g[3])
        } else {
            ([g[0], g[1]], g[2], g[3])
        };
        let (sp, cp) = phi.sin_cos();
        Self {
            dc,
            phi,
            t,
            d: [-sp, cp],
            e: [cp, sp],
            clamped: i == 0,
        }
    }

    /// The top (`sign = +1`) or bottom (`−1`) end from the wall's centre, `± (t/2) d`.
    pub(crate) fn arm(&self, sign: f64) -> [f64; 2] {
        [
            sign * 0.5 * self.t * self.d[0],
            sign * 0.5 * self.t * self.d[1],
        ]
    }

    /// The top or bottom end from the previous wall's centre, `Δc ± (t/2) d`.
    pub(crate) fn end_from_previous(&self, sign: f64) -> [f64; 2] {
        let a = self.arm(sign);
        [self.dc[0] + a[0], self.dc[1] + a[1]]
    }

    /// `∂/∂[Δc_x, Δc_z, φ, t]` (columns) of the top or bottom end measured from this wall's
    /// centre ([`Self::arm`], `from_previous` false) or from the previous wall's
    /// ([`Self::end_from_previous`]).
    fn end_rates(&self, sign: f64, from_previous: bool) -> [[f64; 4]; 2] {
        let h = 0.5 * sign;
        let c = if from_previous { 1.0 } else { 0.0 };
        // ∂d/∂φ = (−cos φ, −sin φ) = −e
        let mut r = [
            [c, 0.0, -h * self.t * self.e[0], h * self.d[0]],
            [0.0, c, -h * self.t * self.e[1], h * self.d[1]],
        ];
        if self.clamped {
            for row in &mut r {
                row[0] = 0.0;
                row[1] = 0.0;
                row[2] = 0.0;
            }
        }
        r
    }

    /// The direction angle `ψ = π/2 + φ` of the wall.
    fn psi(&self) -> f64 {
        FRAC_PI_2 + self.phi
    }
}

/// The centres `c_i` of the walls `0 … N` of the solution with globals `g` (the sums of the
/// `Δc`).
pub(crate) fn wall_centres(g: &[f64]) -> Vec<[f64; 2]> {
    let walls = g.len() / 4;
    let mut c = [0.0f64; 2];
    let mut out = Vec::with_capacity(walls);
    out.push(c);
    for i in 1..walls {
        c = [c[0] + g[4 * i], c[1] + g[4 * i + 1]];
        out.push(c);
    }
    out
}

fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

impl ChainModel {
    /// A chain model from its rods (`2N`), walls (`N + 1`) and loads.
    pub fn new(rods: Vec<ChainRod>, walls: Vec<ChainWall>, loads: ChainLoads) -> Self {
        let cells = walls.len() - 1;
        debug_assert_eq!(rods.len(), 2 * cells);
        debug_assert_eq!(loads.pressures.len(), cells);
        let globals = (0..2 * cells)
            .map(|r| {
                let j = r / 2 + 1;
                let (a, b) = (4 * (j - 1), 4 * j);
                [a, a + 1, a + 2, a + 3, b, b + 1, b + 2, b + 3]
            })
            .collect();
        let tension = tension_weights(&walls);
        Self {
            rods,
            walls,
            loads,
            globals,
            tension,
        }
    }

    /// Number of cells `N`.
    pub fn cells(&self) -> usize {
        self.walls.len() - 1
    }

    /// The same model with other natural curvatures `κ_r L̄` (one per rod).
    pub fn with_natural(&self, natural: &[f64]) -> Self {
        let mut m = self.clone();
        for (r, k) in m.rods.iter_mut().zip(natural) {
            r.rod.natural = *k;
        }
        m
    }

    /// The same model at other loads.
    pub fn with_loads(&self, loads: ChainLoads) -> Self {
        Self {
            loads,
            ..self.clone()
        }
    }

    /// The cell of rod `r` (1-based) and whether it is the top wall.
    fn cell_of(r: usize) -> (usize, bool) {
        (r / 2 + 1, r.is_multiple_of(2))
    }

    /// The pressure of cell `j` (1-based) at height `z`, with the cell's centre at `zc`.
    fn pressure(&self, j: usize, z: f64, zc: f64) -> f64 {
        self.loads.pressures[j - 1] - self.loads.gravity * (z - zc)
    }

    /// The rod's two walls' geometries from its local globals.
    fn rod_walls(&self, r: usize, g: &[f64]) -> (WallGeometry, WallGeometry) {
        let (j, _) = Self::cell_of(r);
        (
            WallGeometry::of(j - 1, &g[..4]),
            WallGeometry::of(j, &g[4..]),
        )
    }

    /// The height of the rod's cell centre (the mean of its walls' centres) above the cell's
    /// left wall's centre (the origin of the rod's positions): `Δc_z/2` of its right wall.
    fn centre_height(&self, r: usize, g: &[f64]) -> f64 {
        let (_, b) = self.rod_walls(r, g);
        0.5 * b.dc[1]
    }

    /// The clamp targets of rod `r` at its left (`left`) or right end: `(position from the
    /// left wall's centre, θ)`, and their derivatives with respect to the rod's local globals.
    fn clamp(&self, r: usize, g: &[f64], left: bool) -> ([f64; 3], [[f64; 8]; 3]) {
        let (_, top) = Self::cell_of(r);
        let (wa, wb) = self.rod_walls(r, g);
        let (w, offset) = if left { (wa, 0) } else { (wb, 4) };
        let sign = if top { 1.0 } else { -1.0 };
        let theta = self.rods[r].clamp_angle;
        let p = if left {
            w.arm(sign)
        } else {
            w.end_from_previous(sign)
        };
        // top: θ(0) = ψ − Θ, θ(L) = ψ − π + Θ; bottom: θ(0) = ψ − π + Θ, θ(L) = ψ − Θ.
        let angle = match (top, left) {
            (true, true) | (false, false) => w.psi() - theta,
            _ => w.psi() - PI + theta,
        };
        let rates = w.end_rates(sign, !left);
        let mut d = [[0.0; 8]; 3];
        for k in 0..4 {
            d[0][offset + k] = rates[0][k];
            d[1][offset + k] = rates[1][k];
        }
        if !w.clamped {
            d[2][offset + 2] = 1.0;
        }
        ([p[0], p[1], angle], d)
    }

    /// The rod's state at one point: `(RodPoint, pressure, scale·σ·α)`.
    #[inline]
    fn point(&self, r: usize, y: &[f64], zc: f64) -> (RodPoint, f64) {
        let (j, _) = Self::cell_of(r);
        let rod = &self.rods[r].rod;
        let pt = rod.point(y[2], [y[NX], y[NZ]]);
        (pt, self.pressure(j, y[1], zc))
    }
}

impl MultiSegmentProblem for ChainModel {
    fn n_segments(&self) -> usize {
        self.rods.len()
    }
    fn n_states(&self, _seg: usize) -> usize {
        ROD_STATES
    }
    fn n_left(&self, _seg: usize) -> usize {
        3
    }
    fn n_globals(&self) -> usize {
        4 * self.walls.len()
    }
    fn segment_globals(&self, seg: usize) -> &[usize] {
        &self.globals[seg]
    }

    fn rhs_batch(&self, r: usize, _s: &[f64], y: &[f64], g: &[f64], f: &mut [f64]) {
        let cr = &self.rods[r];
        let zc = self.centre_height(r, g);
        for (y, f) in y
            .chunks_exact(ROD_STATES)
            .zip(f.chunks_exact_mut(ROD_STATES))
        {
            let (pt, p) = self.point(r, y, zc);
            cr.rod.kinematics(&pt, y[M], &mut f[..4]);
            let load = cr.rod.pressure_load(&pt, p);
            f[NX] = load[0];
            f[NZ] = load[1] + cr.rod.scale * cr.weight * self.loads.weights;
        }
    }

    fn rhs_jacobian_batch(&self, r: usize, _s: &[f64], y: &[f64], g: &[f64], dfdy: &mut [f64]) {
        let cr = &self.rods[r];
        let rod = &cr.rod;
        let zc = self.centre_height(r, g);
        let n = ROD_STATES;
        for (y, j) in y.chunks_exact(n).zip(dfdy.chunks_exact_mut(n * n)) {
            // Every entry written (`jacobian_writes_every_entry`): the structural zeros here.
            j.fill(0.0);
            let (pt, p) = self.point(r, y, zc);
            let k = rod.kinematics_jacobian(&pt);
            for row in [0, 1, 3] {
                j[row * n + 2] = k.d_theta[row];
                j[row * n + NX] = k.d_n[0][row];
                j[row * n + NZ] = k.d_n[1][row];
            }
            j[2 * n + M] = k.d_m;
            // n' = c σ p α (sin θ, −cos θ)
            let cs = rod.scale * rod.sigma;
            let inv_y = 1.0 / rod.stretching;
            let dir = [pt.st, -pt.ct];
            let ddir = [pt.ct, pt.st];
            for (row, (dr, ddr)) in [(NX, (dir[0], ddir[0])), (NZ, (dir[1], ddir[1]))] {
                j[row * n + 2] = cs * p * (-pt.g * inv_y * dr + pt.alpha * ddr);
                j[row * n + NX] = cs * p * pt.ct * inv_y * dr;
                j[row * n + NZ] = cs * p * pt.st * inv_y * dr;
                j[row * n + 1] = -cs * self.loads.gravity * pt.alpha * dr;
            }
        }
    }

    /// Each point's block is zeroed and filled in [`Self::rhs_jacobian_batch`].
    fn jacobian_writes_every_entry(&self, _r: usize) -> bool {
        true
    }

    /// The rods' equations do not depend on the arclength explicitly.
    fn rhs_ds(&self, _r: usize, _s: f64, _y: &[f64], _g: &[f64], out: &mut [f64]) {
        out.fill(0.0);
    }

    fn rhs_depends_on_globals(&self, _r: usize) -> bool {
        self.loads.gravity != 0.0
    }

    fn rhs_globals_batch(&self, r: usize, _s: &[f64], y: &[f64], g: &[f64], dfdg: &mut [f64]) {
        let cr = &self.rods[r];
        let zc = self.centre_height(r, g);
        let cs = cr.rod.scale * cr.rod.sigma;
        let half = 0.5 * self.loads.gravity;
        for (y, d) in y
            .chunks_exact(ROD_STATES)
            .zip(dfdg.chunks_exact_mut(ROD_STATES * 8))
        {
            let (pt, _) = self.point(r, y, zc);
            // ∂p/∂Δc_z of the right wall = G/2 (through the centre height).
            d[NX * 8 + 5] = cs * half * pt.alpha * pt.st;
            d[NZ * 8 + 5] = -cs * half * pt.alpha * pt.ct;
        }
    }

    fn bc_left(&self, r: usize, ya: &[f64], g: &[f64], out: &mut [f64]) {
        let (t, _) = self.clamp(r, g, true);
        for k in 0..3 {
            out[k] = ya[k] - t[k];
        }
    }
    fn bc_left_jacobian(&self, r: usize, _ya: &[f64], g: &[f64], dy: &mut [f64], dg: &mut [f64]) {
        let (_, d) = self.clamp(r, g, true);
        for k in 0..3 {
            dy[k * ROD_STATES + k] = 1.0;
            for c in 0..8 {
                dg[k * 8 + c] = -d[k][c];
            }
        }
    }
    fn bc_right(&self, r: usize, yb: &[f64], g: &[f64], out: &mut [f64]) {
        let (t, _) = self.clamp(r, g, false);
        for k in 0..3 {
            out[k] = yb[k] - t[k];
        }
    }
    fn bc_right_jacobian(&self, r: usize, _yb: &[f64], g: &[f64], dy: &mut [f64], dg: &mut [f64]) {
        let (_, d) = self.clamp(r, g, false);
        for k in 0..3 {
            dy[k * ROD_STATES + k] = 1.0;
            for c in 0..8 {
                dg[k * 8 + c] = -d[k][c];
            }
        }
    }

    /// Positions (the rods' `x, z` from their cells' left walls, the walls' `Δc`) are
    /// measured against the largest cell width: a straight chain's heights are zero while
    /// its cells are `w` wide.
    fn scales(&self, sol: &MultiSolution, segments: &mut [Vec<f64>], globals: &mut [f64]) {
        let g = &sol.globals;
        let width = (1..self.walls.len())
            .map(|i| g[4 * i].hypot(g[4 * i + 1]))
            .fold(0.0f64, f64::max);
        for s in segments {
            s[0] = s[0].max(width);
            s[1] = s[1].max(width);
        }
        for i in 1..self.walls.len() {
            globals[4 * i] = globals[4 * i].max(width);
            globals[4 * i + 1] = globals[4 * i + 1].max(width);
        }
    }

    /// In a trace through folds the arclength is measured in the positions — the rods'
    /// `x, z` and the walls' `Δc`, weight 1 — with every other unknown at
    /// [`ARCLENGTH_OTHER_WEIGHT`] (see there).
    fn arclength_weights(&self, states: &mut [Vec<f64>], globals: &mut [f64]) {
        for w in states {
            w.fill(ARCLENGTH_OTHER_WEIGHT);
            w[0] = 1.0;
            w[1] = 1.0;
        }
        globals.fill(ARCLENGTH_OTHER_WEIGHT);
        for i in 1..self.walls.len() {
            globals[4 * i] = 1.0;
            globals[4 * i + 1] = 1.0;
        }
    }

    fn coupling(&self, ends: &Ends, g: &[f64], out: &mut [f64]) {
        for i in 0..self.walls.len() {
            let b = self.wall_balance(ends, g, i, None);
            out[4 * i..4 * i + 4].copy_from_slice(&b);
        }
    }

    fn coupling_jacobian(&self, ends: &Ends, g: &[f64], jac: &mut CouplingJacobian) {
        for i in 0..self.walls.len() {
            self.wall_balance(ends, g, i, Some(jac));
        }
    }
}

impl ChainModel {
    /// The rods meeting wall `i`: `(rod, end of the rod at the wall, top?)`.
    pub(crate) fn rods_at(&self, i: usize) -> impl Iterator<Item = (usize, End, bool)> {
        let n = self.cells();
        let ending = (i >= 1).then(|| {
            [
                (2 * (i - 1), End::Right, true),
                (2 * (i - 1) + 1, End::Right, false),
            ]
        });
        let starting = (i < n).then(|| [(2 * i, End::Left, true), (2 * i + 1, End::Left, false)]);
        ending
            .into_iter()
            .flatten()
            .chain(starting.into_iter().flatten())
    }

    /// The four rows of wall `i` (force x, force z, moment about its centre, Hooke), and,
    /// with `jac`, their Jacobian entries (docs/model.md §8.3).
    pub(crate) fn wall_balance(
        &self,
        ends: &Ends,
        g: &[f64],
        i: usize,
        mut jac: Option<&mut CouplingJacobian>,
    ) -> [f64; 4] {
        let w = WallGeometry::of(i, &g[4 * i..4 * i + 4]);
        let wall = &self.walls[i];
        let row = 4 * i;
        let n = self.cells();
        let mut force = [0.0; 2];
        let mut moment = 0.0;
        // The axial forces of the surface walls at the top and bottom ends.
        let (mut axial_top, mut axial_bottom) = (0.0, 0.0);
        // ∂(moment)/∂φ and ∂/∂t from the lever arms, ∂(axial)/∂φ from d, accumulated.
        let (mut dmom_dphi, mut dmom_dt) = (0.0, 0.0);
        let (mut dax_dphi_top, mut dax_dphi_bot) = (0.0, 0.0);
        for (rod, end, top) in self.rods_at(i) {
            let y = match end {
                End::Left => ends.left(rod),
                End::Right => ends.right(rod),
            };
            // A rod starting here exerts +n(0), +m(0); one ending here −n(L), −m(L).
            let s = if end == End::Left { 1.0 } else { -1.0 };
            let f = [s * y[NX], s * y[NZ]];
            let sign = if top { 1.0 } else { -1.0 };
            let arm = [sign * 0.5 * w.t * w.d[0], sign * 0.5 * w.t * w.d[1]];
            force[0] += f[0];
            force[1] += f[1];
            moment += cross(arm, f) + s * y[M];
            let ax = w.d[0] * f[0] + w.d[1] * f[1];
            // ∂(arm × f)/∂φ with ∂d/∂φ = −e; ∂/∂t = (sign/2) d × f.
            dmom_dphi += sign * 0.5 * w.t * cross([-w.e[0], -w.e[1]], f);
            dmom_dt += sign * 0.5 * cross(w.d, f);
            let dax = -(w.e[0] * f[0] + w.e[1] * f[1]);
            if top {
                axial_top += ax;
                dax_dphi_top += dax;
            } else {
                axial_bottom += ax;
                dax_dphi_bot += dax;
            }
            if let Some(jac) = jac.as_deref_mut() {
                jac.end(row, rod, end, NX, s);
                jac.end(row + 1, rod, end, NZ, s);
                // moment: arm × (s n) + s m
                jac.end(row + 2, rod, end, NX, -s * arm[1]);
                jac.end(row + 2, rod, end, NZ, s * arm[0]);
                jac.end(row + 2, rod, end, M, s);
                // Hooke: −(L_L/Y_L) T with T = a_top axial_top + a_bottom axial_bottom
                let a = if top { self.tension.0 } else { self.tension.1 };
                let k = -wall.length / wall.stretching * a;
                jac.end(row + 3, rod, end, NX, k * s * w.d[0]);
                jac.end(row + 3, rod, end, NZ, k * s * w.d[1]);
            }
        }
        // The cells' contents: the pressure at the wall's centre pushes it along ±e with
        // t p_c, and its gradient adds a couple ±G cos φ t³/12 (docs/model.md §8.3).
        let gz = self.loads.gravity;
        let (sp, cp) = (w.e[1], w.e[0]);
        let mut dforce_dphi = [0.0; 2];
        let mut dforce_dt = [0.0; 2];
        let mut dmom_fluid_phi = 0.0;
        let mut dmom_fluid_t = 0.0;
        // (cell, side: +1 on the wall's left, −1 on its right)
        for (cell, side) in [(i, 1.0), (i + 1, -1.0)] {
            if cell == 0 || cell > n {
                continue;
            }
            // The wall's centre above its cell's centre: ±Δc_z/2 of the cell's right wall
            // (this wall, or the next), the global `col`.
            let col = 4 * if side > 0.0 { i } else { i + 1 } + 1;
            let above = side * 0.5 * g[col];
            let pc = self.pressure(cell, above, 0.0);
            let fmag = side * pc * w.t;
            force[0] += fmag * w.e[0];
            force[1] += fmag * w.e[1];
            moment += side * gz * cp * w.t.powi(3) / 12.0;
            dforce_dphi[0] += fmag * (-sp);
            dforce_dphi[1] += fmag * cp;
            dforce_dt[0] += side * pc * w.e[0];
            dforce_dt[1] += side * pc * w.e[1];
            dmom_fluid_phi += -side * gz * sp * w.t.powi(3) / 12.0;
            dmom_fluid_t += side * gz * cp * w.t * w.t / 4.0;
            if let Some(jac) = jac.as_deref_mut() {
                // ∂p_c/∂g[col] = −G side/2.
                let dp = -gz * side * 0.5;
                jac.global(row, col, side * dp * w.t * w.e[0]);
                jac.global(row + 1, col, side * dp * w.t * w.e[1]);
            }
        }
        force[1] -= wall.weight * self.loads.weights;
        if i == n {
            force[0] += self.loads.force[0];
            force[1] += self.loads.force[1];
            moment -= self.loads.couple;
        }
        if i == 0 {
            force[0] += g[0];
            force[1] += g[1];
            moment += g[2];
        }
        let (at, ab) = self.tension;
        let tension = at * axial_top + ab * axial_bottom;
        let hooke = w.t - wall.length * (1.0 + tension / wall.stretching);
        if let Some(jac) = jac {
            let k = -wall.length / wall.stretching;
            if w.clamped {
                jac.global(row, 0, 1.0);
                jac.global(row + 1, 1, 1.0);
                jac.global(row + 2, 2, 1.0);
            } else {
                let phi = row + 2;
                jac.global(row, phi, dforce_dphi[0]);
                jac.global(row + 1, phi, dforce_dphi[1]);
                jac.global(row + 2, phi, dmom_dphi + dmom_fluid_phi);
                jac.global(row + 3, phi, k * (at * dax_dphi_top + ab * dax_dphi_bot));
            }
            let t = row + 3;
            jac.global(row, t, dforce_dt[0]);
            jac.global(row + 1, t, dforce_dt[1]);
            jac.global(row + 2, t, dmom_dt + dmom_fluid_t);
            jac.global(row + 3, t, 1.0);
        }
        [force[0], force[1], moment, hooke]
    }
}

/// Which datum of the chain a [`ChainDerivative`] differentiates with respect to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ChainDatum {
    /// The cells' pressures along `dP_j/dq = direction_j`.
    Pressure,
    /// The end couple.
    Couple,
    /// The end force's x component.
    ForceX,
    /// The end force's z component.
    ForceZ,
    /// The hydrostatic gradient `𝒢`.
    Gravity,
    /// The rods' natural curvatures along `dκ_r/dq = direction_r` (per rod).
    Natural,
    /// The loads `(M, F_x, F_z, 𝒢, walls' weights)` together along `direction` (the load
    /// homotopy).
    Loads,
}

/// `∂(chain problem)/∂(datum)`.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainDerivative {
    /// The model at which to differentiate.
    pub model: ChainModel,
    /// With respect to what.
    pub datum: ChainDatum,
    /// For [`ChainDatum::Pressure`]: `dP_j/dq` per cell; for [`ChainDatum::Loads`]:
    /// `[dM, dF_x, dF_z, d𝒢, d(weights)]`; unused otherwise.
    pub direction: Vec<f64>,
}

impl ChainDerivative {
    /// `(dP_j/dq, dM/dq, dF/dq, d𝒢/dq, d(weights)/dq)`.
    fn rates(&self) -> (Vec<f64>, f64, [f64; 2], f64, f64) {
        let zero = vec![0.0; self.model.cells()];
        match self.datum {
            ChainDatum::Pressure => (self.direction.clone(), 0.0, [0.0; 2], 0.0, 0.0),
            ChainDatum::Couple => (zero, 1.0, [0.0; 2], 0.0, 0.0),
            ChainDatum::ForceX => (zero, 0.0, [1.0, 0.0], 0.0, 0.0),
            ChainDatum::ForceZ => (zero, 0.0, [0.0, 1.0], 0.0, 0.0),
            ChainDatum::Gravity => (zero, 0.0, [0.0; 2], 1.0, 0.0),
            ChainDatum::Natural => (zero, 0.0, [0.0; 2], 0.0, 0.0),
            ChainDatum::Loads => {
                let d = &self.direction;
                (zero, d[0], [d[1], d[2]], d[3], d[4])
            }
        }
    }
}

impl MultiSegmentDerivative for ChainDerivative {
    fn rhs_dq_batch(&self, r: usize, _s: &[f64], y: &[f64], g: &[f64], out: &mut [f64]) {
        let m = &self.model;
        let (dp, _, _, dg, dw) = self.rates();
        let (j, _) = ChainModel::cell_of(r);
        let zc = m.centre_height(r, g);
        let cr = &m.rods[r];
        let cs = cr.rod.scale * cr.rod.sigma;
        for (y, o) in y
            .chunks_exact(ROD_STATES)
            .zip(out.chunks_exact_mut(ROD_STATES))
        {
            let (pt, _) = m.point(r, y, zc);
            // ∂p/∂q = dP_j/dq − d𝒢/dq (z − z_c)
            let dpq = dp[j - 1] - dg * (y[1] - zc);
            o[NX] = cs * dpq * pt.alpha * pt.st;
            o[NZ] = -cs * dpq * pt.alpha * pt.ct + cr.rod.scale * cr.weight * dw;
            if self.datum == ChainDatum::Natural {
                // θ' = c (m/B + κ)
                o[2] = cr.rod.scale * self.direction[r];
            }
        }
    }
    fn bc_left_dq(&self, _r: usize, _ya: &[f64], _g: &[f64], _out: &mut [f64]) {}
    fn bc_right_dq(&self, _r: usize, _yb: &[f64], _g: &[f64], _out: &mut [f64]) {}
    fn coupling_dq(&self, _ends: &Ends, g: &[f64], out: &mut [f64]) {
        let m = &self.model;
        let (dp, dmu, dforce, dgz, dw) = self.rates();
        let n = m.cells();
        for i in 0..=n {
            let w = WallGeometry::of(i, &g[4 * i..4 * i + 4]);
            let cp = w.e[0];
            for (cell, side) in [(i, 1.0), (i + 1, -1.0)] {
                if cell == 0 || cell > n {
                    continue;
                }
                let col = 4 * if side > 0.0 { i } else { i + 1 } + 1;
                let dpc = dp[cell - 1] - dgz * side * 0.5 * g[col];
                out[4 * i] += side * dpc * w.t * w.e[0];
                out[4 * i + 1] += side * dpc * w.t * w.e[1];
                out[4 * i + 2] += side * dgz * cp * w.t.powi(3) / 12.0;
            }
            out[4 * i + 1] -= m.walls[i].weight * dw;
            if i == n {
                out[4 * i] += dforce[0];
                out[4 * i + 1] += dforce[1];
                out[4 * i + 2] -= dmu;
            }
        }
    }
}
