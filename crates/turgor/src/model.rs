//! The cell as a boundary-value problem (`docs/model.md` §1–4), in dimensionless form.
//!
//! Lengths are scaled by the mean surface-wall length `L̄`, forces (per unit depth) by the
//! mean surface-wall stretching modulus `Ȳ = (Y₊ + Y₋)/2`; for the symmetric cell these are
//! the paper's `L` and `Y` (paper eq. 6). Each surface wall's half, `S ∈ [0, L_σ/2]`, is mapped
//! to `s ∈ [0, 1]` (`S = s L_σ/2`), so both walls share one mesh.
//!
//! States (`n = 8`): `[x₊, z₊, θ₊, m₊, x₋, z₋, θ₋, m₋]`, with `m = B (θ' − κ)` the bending
//! moment (`κ` the natural curvature, zero for the paper's closure). Parameters: `[w, φ, t]`
//! for the paper's closure, `[w, φ, t, D]` with `D = T₊ − T₋` for the consistent one
//! ([`Closure`]). The wall–lateral-wall forces are eliminated with the closing relations
//! (docs/model.md §3):
//!
//! ```text
//!   N_σ = σ p (w/2 + σ (t/2) sin φ)                       (no shear at the midpoint)
//!   T₊ + T₋ = p t cos φ                                   (horizontal balance)
//!   paper:       μ = (t/2) [p w sin φ + cos φ (T₊ − T₋)]  ⇒ T_σ = ½ [p t cos φ + σ (2μ/t − p w sin φ)/cos φ]
//!   consistent:  T_σ = ½ [p t cos φ + σ D],   μ = (t/2) [p w sin φ + D cos φ] − m₊(0) − m₋(0)
//! ```
//!
//! Each wall is the rod of [`crate::rod`] with the internal force `n = (T + σ p z, N − σ p x)`
//! (paper eqs. 2–4, docs/model.md §2), `' = d/dS`:
//!
//! ```text
//!   x' = α cos θ,  z' = α sin θ,  θ' = m/B + κ,  m' = α [T sin θ − N cos θ + σ p (x cos θ + z sin θ)]
//!   α  = 1 + [T cos θ + N sin θ + σ p (z cos θ − x sin θ)] / Y
//! ```
//!
//! Boundary conditions (paper eq. 5): left `x = z = 0`, `θ = σ(π/2 − Θ_σ) + φ` for each wall
//! (6 rows, and the consistent moment balance: 7); right `θ₊ = θ₋ = 0`,
//! `x_σ = w/2 + σ (t/2) sin φ`, and the lateral wall's Hooke law `t = L_L (1 + T̃/Y_L)` with
//! `T̃ = p w/(2 cos φ) − μ tan φ / t` (paper) or `T̃ = (p w cos φ − D sin φ)/2` (consistent:
//! `N₊ cos φ − T₊ sin φ`; paper eq. 1; 5 rows).

pub use crate::closure::Closure;
use crate::rod::{Rod, RodJacobian, RodPoint};
use crate::walls::{Cell, Load};
use std::f64::consts::FRAC_PI_2;
use turgor_bvp::{BvpProblem, DataDerivative};

/// Number of ODE states.
pub const N_STATES: usize = 8;
/// Number of unknown parameters `[w, φ, t]` of the paper's closure (the consistent closure
/// adds `D`: [`CellModel::n_params`]).
pub const N_PARAMS: usize = 3;
/// Index of `w` in the parameter vector.
pub const W: usize = 0;
/// Index of `φ`.
pub const PHI: usize = 1;
/// Index of `t`.
pub const T: usize = 2;
/// Index of `D = T₊ − T₋` (consistent closure only).
pub const D: usize = 3;

/// Whether parameters `[w, φ, t, …]` describe a cell that is not turned inside out (docs/model.md
/// §1): the lateral walls' midpoints a positive distance `w` apart, a positive lateral length
/// `t`, and the lateral walls short of horizontal, `|φ| < π/2` (the closing relations divide
/// by `cos φ`). Newton, started far from the solution, can converge to roots of the discrete
/// system outside this set (e.g. `w < 0`, `φ ≈ π`); the pressure and moment continuations
/// reject them.
pub fn admissible(params: &[f64]) -> bool {
    params[W] > 0.0 && params[T] > 0.0 && params[PHI].abs() < FRAC_PI_2
}

/// One surface wall in dimensionless form: its rod (half the wall, `s ∈ [0, 1]`) and its
/// clamping angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallParams {
    /// The rod (`scale = c = L_σ / (2 L̄)`, the `ds → dS` factor).
    pub rod: Rod,
    /// Clamping angle `Θ_σ`.
    pub clamp_angle: f64,
}

impl WallParams {
    /// Clamp inclination at zero `φ`: `σ (π/2 − Θ_σ)`.
    pub fn clamp_inclination(&self) -> f64 {
        self.rod.sigma * (FRAC_PI_2 - self.clamp_angle)
    }
}

/// The dimensionless cell problem at one load.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellModel {
    /// Top (index 0) and bottom (index 1) walls.
    pub walls: [WallParams; 2],
    /// `L_L / L̄`.
    pub lateral_length: f64,
    /// `Y_L / Ȳ`.
    pub lateral_stretching: f64,
    /// `p L̄ / Ȳ`.
    pub pressure: f64,
    /// `μ / (Ȳ L̄)`.
    pub moment: f64,
    /// Applied in-plane tension per unit depth `τ / Ȳ`, pulling on the lateral wall from the
    /// neighbouring cell, uniformly along it (`T₊ + T₋ = p t cos φ + τ`, shared equally);
    /// zero except when computing `Y_eff` (docs/moduli.md).
    pub tension: f64,
    /// The closing relations.
    pub closure: Closure,
}

/// Wall forces `T_σ`, `N_σ` and their derivatives with respect to the parameters
/// `[w, φ, t, D]` (the last column zero for the paper's closure), `p`, `μ`.
#[derive(Debug, Clone, Copy, Default)]
pub struct Forces {
    /// `T_σ` (index 0 top, 1 bottom).
    pub t: [f64; 2],
    /// `N_σ`.
    pub n: [f64; 2],
    /// `∂T_σ/∂[w, φ, t, D]`.
    pub dt: [[f64; 4]; 2],
    /// `∂N_σ/∂[w, φ, t, D]`.
    pub dn: [[f64; 4]; 2],
    /// `∂T_σ/∂p`.
    pub dt_dp: [f64; 2],
    /// `∂N_σ/∂p`.
    pub dn_dp: [f64; 2],
    /// `∂T_σ/∂μ`.
    pub dt_dmu: [f64; 2],
}

impl Forces {
    /// `∂f/∂p_j` of wall `i` through its loads, `∂f/∂T ∂T/∂p_j + ∂f/∂N ∂N/∂p_j`, from the
    /// wall's load derivatives `d_t = ∂f/∂T`, `d_n = ∂f/∂N` (row `r` of the wall's RHS).
    pub(crate) fn param_rate(
        &self,
        i: usize,
        d_t: &[f64; 4],
        d_n: &[f64; 4],
        r: usize,
        j: usize,
    ) -> f64 {
        d_t[r] * self.dt[i][j] + d_n[r] * self.dn[i][j]
    }
}

/// `(sin φ, cos φ)`, exact and without a libm call at `φ = 0` (symmetric cells).
fn sin_cos_phi(phi: f64) -> (f64, f64) {
    if phi == 0.0 {
        (0.0, 1.0)
    } else {
        phi.sin_cos()
    }
}

impl CellModel {
    /// The dimensionless model of a (validated) cell under a load, with the paper's closure
    /// (no natural curvature: [`CellModel::with_closure`] sets both).
    pub fn new(cell: &Cell, load: &Load) -> Self {
        let lref = cell.mean_length();
        let yref = cell.mean_stretching_modulus();
        // The ratios come from ratios of like quantities (`Cell::ratios`): the same model for
        // any rescaling of the cell's lengths or moduli, with no `E h³` to underflow.
        let r = cell.ratios();
        let wall = |i: usize, w: &crate::walls::SurfaceWall, sigma: f64| WallParams {
            rod: Rod {
                sigma,
                scale: r.half_length[i],
                stretching: r.stretching[i],
                bending: r.bending[i],
                natural: 0.0,
            },
            clamp_angle: w.clamp_angle,
        };
        Self {
            walls: [wall(0, &cell.top, 1.0), wall(1, &cell.bottom, -1.0)],
            lateral_length: r.lateral_length,
            lateral_stretching: r.lateral_stretching,
            pressure: cell.pressure_hat(load.pressure),
            moment: load.moment / (yref * lref),
            tension: 0.0,
            closure: Closure::Paper,
        }
    }

    /// The same model with another closure and the walls' natural curvatures `κ_σ L̄`
    /// (ignored, set to zero, for the paper's closure, where they have no effect on the shape).
    pub fn with_closure(mut self, closure: Closure, natural: [f64; 2]) -> Self {
        self.closure = closure;
        for (w, k) in self.walls.iter_mut().zip(natural) {
            w.rod.natural = if closure == Closure::Consistent {
                k
            } else {
                0.0
            };
        }
        self
    }

    /// The same model at another dimensionless pressure.
    pub fn with_pressure(mut self, pressure: f64) -> Self {
        self.pressure = pressure;
        self
    }

    /// The same model at another dimensionless moment.
    pub fn with_moment(mut self, moment: f64) -> Self {
        self.moment = moment;
        self
    }

    /// Whether the closure is the consistent one (`D` an unknown).
    fn consistent(&self) -> bool {
        self.closure == Closure::Consistent
    }

    /// The loads `(T_σ, N_σ)` of both walls from the closing relations at parameters
    /// `[w, φ, t, (D)]` (without derivatives: what the RHS needs).
    pub fn loads(&self, params: &[f64]) -> ([f64; 2], [f64; 2]) {
        let (w, phi, t) = (params[W], params[PHI], params[T]);
        let p = self.pressure;
        let (sp, cp) = sin_cos_phi(phi);
        let mut tt = [0.0; 2];
        let mut nn = [0.0; 2];
        for (i, sigma) in [1.0, -1.0].into_iter().enumerate() {
            // N_σ = σ p w/2 + p (t/2) sin φ
            nn[i] = sigma * p * w / 2.0 + p * t / 2.0 * sp;
            tt[i] = if self.consistent() {
                // T_σ = ½ [p t cos φ + τ + σ D]
                0.5 * (p * t * cp + self.tension + sigma * params[D])
            } else {
                // T_σ = ½ [p t cos φ + τ + σ (2μ/t − p w sin φ)/cos φ]
                let d = 2.0 * self.moment / t - p * w * sp;
                0.5 * (p * t * cp + self.tension + sigma * d / cp)
            };
        }
        (tt, nn)
    }

    /// Forces from the closing relations at parameters `[w, φ, t, (D)]`, with their
    /// derivatives.
    pub fn forces(&self, params: &[f64]) -> Forces {
        let (w, phi, t) = (params[W], params[PHI], params[T]);
        let p = self.pressure;
        let mu = self.moment;
        let (sp, cp) = sin_cos_phi(phi);
        let (tt, nn) = self.loads(params);
        let mut f = Forces {
            t: tt,
            n: nn,
            ..Forces::default()
        };
        for (i, sigma) in [1.0, -1.0].into_iter().enumerate() {
            f.dn[i] = [sigma * p / 2.0, p * t / 2.0 * cp, p / 2.0 * sp, 0.0];
            f.dn_dp[i] = sigma * w / 2.0 + t / 2.0 * sp;
            if self.consistent() {
                f.dt[i] = [0.0, -0.5 * p * t * sp, 0.5 * p * cp, 0.5 * sigma];
                f.dt_dp[i] = 0.5 * t * cp;
            } else {
                let d = 2.0 * mu / t - p * w * sp;
                f.dt[i] = [
                    -0.5 * sigma * p * sp / cp,
                    0.5 * (-p * t * sp + sigma * (d * sp / (cp * cp) - p * w)),
                    0.5 * (p * cp - sigma * 2.0 * mu / (t * t * cp)),
                    0.0,
                ];
                f.dt_dp[i] = 0.5 * (t * cp - sigma * w * sp / cp);
                f.dt_dmu[i] = sigma / (t * cp);
            }
        }
        f
    }

    /// Lateral-wall tension `T̃`: `p w/(2 cos φ) − μ tan φ / t` for the paper's closure (paper
    /// eq. 1), `(p w cos φ − D sin φ)/2` for the consistent one: the mean of the axial forces
    /// `N₊ cos φ − T₊ sin φ` and `−N₋ cos φ + T₋ sin φ` at its two ends (equal without an
    /// applied tension; with one, distributed along the wall, they differ by its axial part
    /// `τ sin φ` and the mean is unchanged).
    pub fn lateral_tension(&self, params: &[f64]) -> f64 {
        let (w, phi, t) = (params[W], params[PHI], params[T]);
        if self.consistent() {
            let (sp, cp) = sin_cos_phi(phi);
            0.5 * (self.pressure * w * cp - params[D] * sp)
        } else {
            self.pressure * w / (2.0 * phi.cos()) - self.moment * phi.tan() / t
        }
    }

    /// `∂T̃/∂[w, φ, t, D]`, `∂T̃/∂p` and `∂T̃/∂μ` of [`Self::lateral_tension`].
    fn lateral_tension_rates(&self, params: &[f64]) -> ([f64; 4], f64, f64) {
        let (w, phi, t) = (params[W], params[PHI], params[T]);
        let (pr, mu) = (self.pressure, self.moment);
        let (sp, cp) = phi.sin_cos();
        if self.consistent() {
            let dd = params[D];
            (
                [
                    0.5 * pr * cp,
                    -0.5 * (pr * w * sp + dd * cp),
                    0.0,
                    -0.5 * sp,
                ],
                0.5 * w * cp,
                0.0,
            )
        } else {
            (
                [
                    pr / (2.0 * cp),
                    pr * w * sp / (2.0 * cp * cp) - mu / (t * cp * cp),
                    mu * sp / (cp * t * t),
                    0.0,
                ],
                w / (2.0 * cp),
                -phi.tan() / t,
            )
        }
    }

    /// The consistent closure's moment balance (module documentation) as a left boundary
    /// row: `(t/2)[p w sin φ + D cos φ] − m₊(0) − m₋(0) − μ`.
    fn moment_balance(&self, ya: &[f64], params: &[f64]) -> f64 {
        let (w, phi, t) = (params[W], params[PHI], params[T]);
        let (sp, cp) = sin_cos_phi(phi);
        0.5 * t * (self.pressure * w * sp + params[D] * cp) - ya[3] - ya[7] - self.moment
    }

    /// The internal force `n = (T + σ p z, N − σ p x)` of wall `i` at `(x, z)` under its end
    /// loads `(T, N)` (module documentation).
    #[inline]
    fn internal_force(&self, i: usize, tt: f64, nn: f64, yw: &[f64]) -> [f64; 2] {
        let sp = self.walls[i].rod.sigma * self.pressure;
        [tt + sp * yw[1], nn - sp * yw[0]]
    }

    /// The rod state of wall `i` at its state `yw = (x, z, θ, m)` under its end loads.
    #[inline]
    pub(crate) fn wall_point(&self, i: usize, tt: f64, nn: f64, yw: &[f64]) -> RodPoint {
        self.walls[i]
            .rod
            .point(yw[2], self.internal_force(i, tt, nn, yw))
    }
}

/// Axial stretch `α` of a wall at a state (docs/model.md §2).
pub fn stretch(model: &CellModel, wall: usize, y_wall: &[f64], forces: &Forces) -> f64 {
    model
        .wall_point(wall, forces.t[wall], forces.n[wall], y_wall)
        .alpha
}

/// Derivatives of one wall's RHS with respect to its loads: `∂f/∂T`, `∂f/∂N` and the direct
/// `∂f/∂p` (at fixed `T`, `N`), from the rod's Jacobian (`n = (T + σpz, N − σpx)`).
fn wall_load_derivatives(
    wp: &WallParams,
    j: &RodJacobian,
    y: &[f64],
) -> ([f64; 4], [f64; 4], [f64; 4]) {
    let (x, z) = (y[0], y[1]);
    let sigma = wp.rod.sigma;
    let [d_t, d_n] = j.d_n;
    let mut d_p = [0.0; 4];
    for r in 0..4 {
        d_p[r] = sigma * (d_t[r] * z - d_n[r] * x);
    }
    (d_t, d_n, d_p)
}

impl CellModel {
    /// One wall's RHS `[x', z', θ', m']` (docs/model.md §2) under the loads `T = tt`, `N = nn`.
    pub(crate) fn wall_rhs(&self, i: usize, tt: f64, nn: f64, yw: &[f64], out: &mut [f64]) {
        let pt = self.wall_point(i, tt, nn, yw);
        self.walls[i].rod.kinematics(&pt, yw[3], out);
    }

    /// One wall's `∂f/∂y` (4 × 4), written into `dfdy` with row stride `stride` from column
    /// `col` (other entries untouched); returns `∂f/∂T`, `∂f/∂N` and the direct `∂f/∂p`.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn wall_jacobian(
        &self,
        i: usize,
        tt: f64,
        nn: f64,
        yw: &[f64],
        dfdy: &mut [f64],
        stride: usize,
        col: usize,
    ) -> ([f64; 4], [f64; 4], [f64; 4]) {
        let wp = &self.walls[i];
        let pt = self.wall_point(i, tt, nn, yw);
        let j = wp.rod.kinematics_jacobian(&pt);
        let sp = wp.rod.sigma * self.pressure;
        // ∂n/∂x = (0, −σp), ∂n/∂z = (σp, 0)
        for r in [0, 1, 3] {
            let row = r * stride + col;
            dfdy[row] = -sp * j.d_n[1][r];
            dfdy[row + 1] = sp * j.d_n[0][r];
            dfdy[row + 2] = j.d_theta[r];
        }
        dfdy[2 * stride + col + 3] = j.d_m;
        wall_load_derivatives(wp, &j, yw)
    }

    /// `∂f/∂q` of wall `i` (4 entries) for a load datum `q`, at the forces of the current
    /// parameters.
    pub(crate) fn wall_data_derivative(
        &self,
        datum: Datum,
        forces: &Forces,
        i: usize,
        yw: &[f64],
        out: &mut [f64],
    ) {
        let wp = &self.walls[i];
        let pt = self.wall_point(i, forces.t[i], forces.n[i], yw);
        let j = wp.rod.kinematics_jacobian(&pt);
        datum_derivative(datum, forces, i, wall_load_derivatives(wp, &j, yw), out);
    }
}

/// `∂f/∂q` of wall `i` from its load derivatives `(∂f/∂T, ∂f/∂N, direct ∂f/∂p)`.
pub(crate) fn datum_derivative(
    datum: Datum,
    forces: &Forces,
    i: usize,
    (d_t, d_n, d_p): ([f64; 4], [f64; 4], [f64; 4]),
    out: &mut [f64],
) {
    for r in 0..4 {
        out[r] = match datum {
            Datum::Pressure => d_p[r] + d_t[r] * forces.dt_dp[i] + d_n[r] * forces.dn_dp[i],
            Datum::Moment => d_t[r] * forces.dt_dmu[i],
            Datum::Tension => d_t[r] * 0.5,
        };
    }
}

impl BvpProblem for CellModel {
    fn n_states(&self) -> usize {
        N_STATES
    }
    /// `[w, φ, t]`, and `D` for the consistent closure.
    fn n_params(&self) -> usize {
        N_PARAMS + usize::from(self.consistent())
    }
    fn n_left(&self) -> usize {
        6 + usize::from(self.consistent())
    }

    fn rhs(&self, s: f64, y: &[f64], p: &[f64], f: &mut [f64]) {
        self.rhs_batch(&[s], y, p, f);
    }

    /// The walls' equations do not involve the arclength explicitly.
    fn rhs_ds(&self, _s: f64, _y: &[f64], _p: &[f64], out: &mut [f64]) {
        out.fill(0.0);
    }

    /// The loads depend on the parameters only: computed once per batch.
    fn rhs_batch(&self, _s: &[f64], y: &[f64], p: &[f64], f: &mut [f64]) {
        let (t, n) = self.loads(p);
        for (y, f) in y.chunks_exact(N_STATES).zip(f.chunks_exact_mut(N_STATES)) {
            for i in 0..2 {
                let (y, f) = (&y[4 * i..4 * i + 4], &mut f[4 * i..4 * i + 4]);
                self.wall_rhs(i, t[i], n[i], y, f);
            }
        }
    }

    fn rhs_jacobian(&self, s: f64, y: &[f64], p: &[f64], dfdy: &mut [f64], dfdp: &mut [f64]) {
        self.rhs_jacobian_batch(&[s], y, p, dfdy, dfdp);
    }

    fn rhs_jacobian_batch(
        &self,
        _s: &[f64],
        y: &[f64],
        p: &[f64],
        dfdy: &mut [f64],
        dfdp: &mut [f64],
    ) {
        let forces = self.forces(p);
        let n = N_STATES;
        let k = self.n_params();
        let points = y
            .chunks_exact(n)
            .zip(dfdy.chunks_exact_mut(n * n))
            .zip(dfdp.chunks_exact_mut(n * k));
        for ((y, dfdy), dfdp) in points {
            for i in 0..2 {
                let o = 4 * i;
                let (d_t, d_n, _) = self.wall_jacobian(
                    i,
                    forces.t[i],
                    forces.n[i],
                    &y[o..o + 4],
                    &mut dfdy[o * n..],
                    n,
                    o,
                );
                for r in 0..4 {
                    for j in 0..k {
                        dfdp[(o + r) * k + j] = forces.param_rate(i, &d_t, &d_n, r, j);
                    }
                }
            }
        }
    }

    fn bc_left(&self, ya: &[f64], p: &[f64], g: &mut [f64]) {
        for i in 0..2 {
            g[3 * i] = ya[4 * i];
            g[3 * i + 1] = ya[4 * i + 1];
            g[3 * i + 2] = ya[4 * i + 2] - self.walls[i].clamp_inclination() - p[PHI];
        }
        if self.consistent() {
            g[6] = self.moment_balance(ya, p);
        }
    }

    fn bc_left_jacobian(&self, _ya: &[f64], p: &[f64], dgdy: &mut [f64], dgdp: &mut [f64]) {
        let k = self.n_params();
        for i in 0..2 {
            for j in 0..3 {
                dgdy[(3 * i + j) * N_STATES + 4 * i + j] = 1.0;
            }
            dgdp[(3 * i + 2) * k + PHI] = -1.0;
        }
        if self.consistent() {
            let (w, phi, t, dd) = (p[W], p[PHI], p[T], p[D]);
            let pr = self.pressure;
            let (sp, cp) = phi.sin_cos();
            dgdy[6 * N_STATES + 3] = -1.0;
            dgdy[6 * N_STATES + 7] = -1.0;
            dgdp[6 * k + W] = 0.5 * t * pr * sp;
            dgdp[6 * k + PHI] = 0.5 * t * (pr * w * cp - dd * sp);
            dgdp[6 * k + T] = 0.5 * (pr * w * sp + dd * cp);
            dgdp[6 * k + D] = 0.5 * t * cp;
        }
    }

    fn bc_right(&self, yb: &[f64], p: &[f64], g: &mut [f64]) {
        let (w, phi, t) = (p[W], p[PHI], p[T]);
        g[0] = yb[2];
        g[1] = yb[6];
        g[2] = yb[0] - w / 2.0 - t / 2.0 * phi.sin();
        g[3] = yb[4] - w / 2.0 + t / 2.0 * phi.sin();
        let a = self.lateral_length;
        g[4] = t - a * (1.0 + self.lateral_tension(p) / self.lateral_stretching);
    }

    fn bc_right_jacobian(&self, _yb: &[f64], p: &[f64], dgdy: &mut [f64], dgdp: &mut [f64]) {
        let (phi, t) = (p[PHI], p[T]);
        let (sp, cp) = phi.sin_cos();
        let k = self.n_params();
        dgdy[2] = 1.0;
        dgdy[N_STATES + 6] = 1.0;
        dgdy[2 * N_STATES] = 1.0;
        dgdy[3 * N_STATES + 4] = 1.0;
        dgdp[2 * k + W] = -0.5;
        dgdp[2 * k + PHI] = -t / 2.0 * cp;
        dgdp[2 * k + T] = -sp / 2.0;
        dgdp[3 * k + W] = -0.5;
        dgdp[3 * k + PHI] = t / 2.0 * cp;
        dgdp[3 * k + T] = sp / 2.0;
        let r = self.lateral_length / self.lateral_stretching;
        let (dtension, _, _) = self.lateral_tension_rates(p);
        for j in 0..k {
            dgdp[4 * k + j] = -r * dtension[j];
        }
        dgdp[4 * k + T] += 1.0;
    }
}

/// Which datum of the cell model a [`ModelDerivative`] differentiates with respect to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Datum {
    /// The dimensionless pressure `p L̄/Ȳ`.
    Pressure,
    /// The dimensionless moment `μ/(Ȳ L̄)`.
    Moment,
    /// The dimensionless applied tension `τ/Ȳ` (for `Y_eff`).
    Tension,
}

/// `∂(cell problem)/∂(datum)`, for continuation tangents and exact sensitivities.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelDerivative {
    /// The model at which to differentiate.
    pub model: CellModel,
    /// With respect to what.
    pub datum: Datum,
}

impl DataDerivative for ModelDerivative {
    fn rhs_dq(&self, s: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
        self.rhs_dq_batch(&[s], y, p, out);
    }

    fn rhs_dq_batch(&self, _s: &[f64], y: &[f64], p: &[f64], out: &mut [f64]) {
        let forces = self.model.forces(p);
        for (y, out) in y.chunks_exact(N_STATES).zip(out.chunks_exact_mut(N_STATES)) {
            for i in 0..2 {
                let (y, out) = (&y[4 * i..4 * i + 4], &mut out[4 * i..4 * i + 4]);
                self.model
                    .wall_data_derivative(self.datum, &forces, i, y, out);
            }
        }
    }

    fn bc_left_dq(&self, _ya: &[f64], p: &[f64], out: &mut [f64]) {
        if self.model.consistent() {
            // ∂/∂q of (t/2)[p w sin φ + D cos φ] − m₊(0) − m₋(0) − μ
            out[6] = match self.datum {
                Datum::Pressure => 0.5 * p[T] * p[W] * p[PHI].sin(),
                Datum::Moment => -1.0,
                Datum::Tension => 0.0,
            };
        }
    }

    fn bc_right_dq(&self, _yb: &[f64], p: &[f64], out: &mut [f64]) {
        let m = &self.model;
        let r = m.lateral_length / m.lateral_stretching;
        let (_, dtension_dp, dtension_dmu) = m.lateral_tension_rates(p);
        out[4] = match self.datum {
            Datum::Pressure => -r * dtension_dp,
            Datum::Moment => -r * dtension_dmu,
            Datum::Tension => 0.0,
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::walls::{LateralWall, SurfaceWall};
    use turgor_bvp::check_jacobians;

    #[test]
    fn inside_out_cells_are_inadmissible() {
        assert!(admissible(&[0.9, 0.0, 0.5]));
        assert!(admissible(&[0.9, -1.5, 0.5]));
        // A root of the discrete system that a too-long continuation step once reached
        // (census case 5 with steps of e² in pressure): w < 0, φ ≈ π.
        assert!(!admissible(&[-0.81, 2.98, 0.2]));
        assert!(!admissible(&[0.9, FRAC_PI_2, 0.5]));
        assert!(!admissible(&[0.9, 0.0, -0.1]));
        assert!(!admissible(&[0.0, 0.0, 0.5]));
        assert!(!admissible(&[f64::NAN, 0.0, 0.5]));
    }

    fn asymmetric_model() -> CellModel {
        let top = SurfaceWall {
            youngs_modulus: 2.0,
            thickness: 0.03,
            length: 1.2,
            clamp_angle: 0.4,
        };
        let bottom = SurfaceWall {
            youngs_modulus: 1.0,
            thickness: 0.05,
            length: 0.9,
            clamp_angle: 1.1,
        };
        let lateral = LateralWall {
            youngs_modulus: 1.5,
            thickness: 0.04,
            length: 0.6,
        };
        let m = CellModel::new(
            &Cell::new(top, bottom, lateral).unwrap(),
            &Load {
                pressure: 0.02,
                moment: 0.003,
            },
        );
        CellModel {
            tension: 0.004,
            ..m
        }
    }

    /// The asymmetric model with the consistent closure and natural curvatures.
    fn consistent_model() -> CellModel {
        asymmetric_model().with_closure(Closure::Consistent, [-0.9, 1.4])
    }

    #[test]
    fn analytic_jacobians_match_finite_differences() {
        let y = [0.1, 0.05, 0.7, -0.002, 0.2, -0.03, -0.4, 0.001];
        let m = asymmetric_model();
        let worst = check_jacobians(&m, 0.3, &y, &[0.8, 0.12, 0.55]);
        assert!(worst < 1e-7, "worst discrepancy {worst:e}");
        let m = consistent_model();
        assert_eq!((m.n_params(), m.n_left()), (4, 7));
        let worst = check_jacobians(&m, 0.3, &y, &[0.8, 0.12, 0.55, -0.013]);
        assert!(worst < 1e-7, "consistent: worst discrepancy {worst:e}");
    }

    #[test]
    fn the_paper_closure_ignores_natural_curvature() {
        let m = asymmetric_model().with_closure(Closure::Paper, [-0.9, 1.4]);
        assert_eq!(m, asymmetric_model());
    }

    #[test]
    fn consistent_closing_relations_hold() {
        // T₊ + T₋ = p t cos φ + τ, T₊ − T₋ = D, T̃ the mean of the end forces, and the moment
        // balance row is (t/2)[p w sin φ + D cos φ] − m₊(0) − m₋(0) − μ.
        let m = consistent_model();
        let p = [0.8, 0.12, 0.55, -0.013];
        let f = m.forces(&p);
        let (w, phi, t) = (p[0], p[1], p[2]);
        assert!((f.t[0] + f.t[1] - m.pressure * t * phi.cos() - m.tension).abs() < 1e-15);
        assert!((f.t[0] - f.t[1] - p[3]).abs() < 1e-15);
        let top = f.n[0] * phi.cos() - f.t[0] * phi.sin();
        let bottom = -f.n[1] * phi.cos() + f.t[1] * phi.sin();
        assert!((0.5 * (top + bottom) - m.lateral_tension(&p)).abs() < 1e-15);
        let ya = [0.0, 0.0, 0.3, 0.004, 0.0, 0.0, -0.2, -0.001];
        let mut g = [0.0; 7];
        m.bc_left(&ya, &p, &mut g);
        let mu = t / 2.0 * (m.pressure * w * phi.sin() + p[3] * phi.cos()) - ya[3] - ya[7];
        assert!((g[6] - (mu - m.moment)).abs() < 1e-15);
    }

    #[test]
    fn data_derivatives_match_finite_differences() {
        let y = [0.1, 0.05, 0.7, -0.002, 0.2, -0.03, -0.4, 0.001];
        let models = [
            (asymmetric_model(), vec![0.8, 0.12, 0.55]),
            (consistent_model(), vec![0.8, 0.12, 0.55, -0.013]),
        ];
        for (m, p) in models {
            data_derivatives_of(m, &y, &p);
        }
    }

    fn data_derivatives_of(m: CellModel, y: &[f64], p: &[f64]) {
        for datum in [Datum::Pressure, Datum::Moment, Datum::Tension] {
            let d = ModelDerivative { model: m, datum };
            let h = 1e-6;
            let (mp, mm) = match datum {
                Datum::Pressure => (
                    m.with_pressure(m.pressure + h),
                    m.with_pressure(m.pressure - h),
                ),
                Datum::Moment => (m.with_moment(m.moment + h), m.with_moment(m.moment - h)),
                Datum::Tension => (
                    CellModel {
                        tension: m.tension + h,
                        ..m
                    },
                    CellModel {
                        tension: m.tension - h,
                        ..m
                    },
                ),
            };
            let mut an = [0.0; 8];
            d.rhs_dq(0.3, y, p, &mut an);
            let (mut fp, mut fm) = ([0.0; 8], [0.0; 8]);
            mp.rhs(0.3, y, p, &mut fp);
            mm.rhs(0.3, y, p, &mut fm);
            for r in 0..8 {
                let fd = (fp[r] - fm[r]) / (2.0 * h);
                assert!(
                    (an[r] - fd).abs() < 1e-7 * (1.0 + fd.abs()),
                    "{datum:?} row {r}: {} vs {fd}",
                    an[r]
                );
            }
            let mut an = [0.0; 5];
            d.bc_right_dq(y, p, &mut an);
            let (mut gp, mut gm) = ([0.0; 5], [0.0; 5]);
            mp.bc_right(y, p, &mut gp);
            mm.bc_right(y, p, &mut gm);
            for r in 0..5 {
                let fd = (gp[r] - gm[r]) / (2.0 * h);
                assert!(
                    (an[r] - fd).abs() < 1e-7 * (1.0 + fd.abs()),
                    "{datum:?} bc row {r}"
                );
            }
            let nl = m.n_left();
            let mut an = [0.0; 7];
            d.bc_left_dq(y, p, &mut an[..nl]);
            let (mut gp, mut gm) = ([0.0; 7], [0.0; 7]);
            mp.bc_left(y, p, &mut gp[..nl]);
            mm.bc_left(y, p, &mut gm[..nl]);
            for r in 0..nl {
                let fd = (gp[r] - gm[r]) / (2.0 * h);
                assert!(
                    (an[r] - fd).abs() < 1e-7 * (1.0 + fd.abs()),
                    "{datum:?} left bc row {r}"
                );
            }
        }
    }

    #[test]
    fn closing_relations_hold() {
        let m = asymmetric_model();
        let p = [0.8, 0.12, 0.55];
        let f = m.forces(&p);
        let (w, phi, t) = (p[0], p[1], p[2]);
        // Horizontal balance (with the applied tension) and moment balance (docs/model.md §3).
        assert!((f.t[0] + f.t[1] - m.pressure * t * phi.cos() - m.tension).abs() < 1e-15);
        let mu = t / 2.0 * (m.pressure * w * phi.sin() + phi.cos() * (f.t[0] - f.t[1]));
        assert!((mu - m.moment).abs() < 1e-15);
        // T̃ is the mean of N₊ cos φ − T₊ sin φ and −N₋ cos φ + T₋ sin φ, which differ by the
        // axial part of the applied tension, τ sin φ.
        let tt = m.lateral_tension(&p);
        let top = f.n[0] * phi.cos() - f.t[0] * phi.sin();
        let bottom = -f.n[1] * phi.cos() + f.t[1] * phi.sin();
        assert!((0.5 * (top + bottom) - tt).abs() < 1e-15);
        assert!((bottom - top - m.tension * phi.sin()).abs() < 1e-15);
    }
}
