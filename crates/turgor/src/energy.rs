//! The total potential energy of a state of the energy-consistent cell (`docs/model.md` §3.2,
//! §3.6), per period of the sheet and per unit depth.
//!
//! # The energy
//!
//! Under load control at pressure `p` and moment `μ` (docs/model.md §1),
//!
//! ```text
//!   Π = Σ_σ ∫₀^{L_σ} [ B_σ/2 (θ_σ' − κ_σ)² + Y_σ/2 (α_σ − 1)² ] dS  +  (Y_L/L_L) (t − L_L)²  −  p A  −  μ β,
//! ```
//!
//! with `A` the area of the whole cell (docs/model.md §5, output 3) and `β = 2φ` the relative
//! rotation of its two lateral walls, the variable conjugate to `μ` (CHAIN.md §1
//! "Reciprocity"; the left wall turns by `φ`, the right one by `−φ`). The surface-wall integrals are over the whole
//! walls; the solution holds their left halves (`S ∈ [0, L_σ/2]`, docs/model.md §1), and the
//! right halves are their mirror images, so each is twice the half-wall integral. In the
//! solution's states `B_σ(θ' − κ_σ) = m` and `Y_σ(α − 1) = q`, the axial force, so the
//! integrand is `m²/(2B) + q²/(2Y)`.
//!
//! **The lateral walls.** `(Y_L/L_L)(t − L_L)² = 2 × Y_L/(2L_L) (t − L_L)²`: both of the cell's
//! lateral walls, each of relaxed length `L_L` and modulus `Y_L`, counted whole. That is what
//! Hooke's law of the model, `t/L_L = 1 + T̃/Y_L` with `T̃` the pull of *this* cell's surface
//! walls (docs/model.md §3), requires (below). In the sheet, each lateral wall is shared by two
//! cells; one period holds one shared wall carrying `2T̃`, i.e. a double wall of modulus `2Y_L`
//! (two of the model's walls back to back, docs/model.md §8 `shared walls = double`), whose
//! energy `2Y_L/(2L_L)(t − L_L)²` is the same number.
//!
//! # Why this is the consistent closure's energy
//!
//! By the mirror symmetry `Π = 2Π½`, `Π½ = Σ_σ ∫₀^{L_σ/2} […] dS + Y_L/(2L_L)(t − L_L)² − p A/2 −
//! μ φ`, with `A/2 = w t cos φ/2 − Σ_σ σ ∫₀^{L_σ/2} X_σ z_σ' dS` (Green's theorem on the left
//! half, `X_σ = x_σ − w/2 − σ (t/2) sin φ` the abscissa from the cell's mid-line; the lateral
//! wall contributes `w t cos φ/2`). Adjoin the kinematics `r_σ' = α_σ (cos θ_σ, sin θ_σ)` with a
//! multiplier `n_σ(S)`, subject to the clamp conditions `r_σ(0) = 0`, `θ_σ(0) = σ(π/2 − Θ_σ) +
//! φ` and the mid-point conditions `θ_σ(L_σ/2) = 0`, `x_σ(L_σ/2) = w/2 + σ(t/2) sin φ`
//! (docs/model.md §2). The Euler–Lagrange equations are the rod's (docs/model.md §2): `∂/∂α`
//! gives Hooke's law `Y(α − 1) = n·τ`, `∂/∂θ` the moment balance `m' = α (n_x sin θ − n_z cos θ)`
//! with `m = B(θ' − κ)`, `∂/∂r` the pressure load `n' = σ p (z', −x')`, so `n = (T + σ p z,
//! N − σ p x)` with `(T_σ, N_σ) = n_σ(0)` the force on the lateral wall. On them, the first
//! variation reduces to its boundary terms,
//!
//! ```text
//!   δΠ½ = Σ_σ [ −m_σ(0) δφ + T_σ δx_σ(L_σ/2) + (N_σ − σ p x_σ(L_σ/2)) δz_σ(L_σ/2) ]
//!         + Y_L (t − L_L)/L_L δt − (p/2) δ(w t cos φ) − μ δφ,
//! ```
//!
//! (the pressure's `δX` terms cancel the `σ p z` part of `n_x`), with `δx_σ(L_σ/2) = δw/2 +
//! σ δ(t sin φ)/2`. Stationarity with respect to the free variables gives, one by one, the
//! closing relations of the consistent cell (docs/model.md §3, §3.2):
//!
//! * `δz_σ(L_σ/2)`: `N_σ = σ p x_σ(L_σ/2)`, no shear at the mid-point;
//! * `δw`: `T₊ + T₋ = p t cos φ`, horizontal balance;
//! * `δφ`: `μ = (t/2)[p w sin φ + cos φ (T₊ − T₋)] − m₊(0) − m₋(0)`, the moment balance *with*
//!   the clamp moments;
//! * `δt`: `Y_L (t − L_L)/L_L = (p w cos φ − D sin φ)/2 = T̃`, Hooke's law with `D = T₊ − T₋`
//!   not eliminated.
//!
//! The paper's closure (docs/model.md §3.1) drops the clamp moments from the `δφ` relation and
//! eliminates `D` through `μ` in Hooke's law; no functional has those equations as its
//! stationarity conditions (its `p`–`μ` reciprocity fails, docs/model.md §5, output 7), so
//! [`potential_energy`] refuses it. The natural curvature (docs/model.md §3.3) enters only
//! through `m = B(θ' − κ)`: the stress-free state of the walls.
//!
//! **Envelope theorem.** At an equilibrium the value `V(p, μ) = Π` satisfies `∂V/∂p = −A` and
//! `∂V/∂μ = −β`: the tests check both by differences of separate solves.
//!
//! # Units and quadrature
//!
//! Dimensionless as [`CellModel`] (docs/model.md §4): lengths over `L̄`, forces per unit depth
//! over `Ȳ`, so energies per unit depth over `Ȳ L̄` ([`Energy::scale`], in J/m), with
//! `p̃ = p L̄/Ȳ` (the `pressure_hat` 𝒫), areas over `L̄²` and `μ̃ = μ/(Ȳ L̄)` (the model's
//! moment, not the reported `μ̂ = μ/(Ȳ L_L)`).
//!
//! The wall integrals are 5-point Gauss–Legendre sums on every interval of the solution's own
//! interpolant: the quintic Hermite one of the 6th-order (MIRK6) outputs, with `y'' = ∂f/∂y f`
//! at the nodes, or the cubic Hermite one — the collocation polynomial — of the 4th-order
//! outputs, with `z'` from the RHS at the interpolated state. Its own error is ~1e-15
//! (against the same rule on quarter intervals), far below the solution's. The scheme's stage
//! quadrature (Boole on the MIRK6 stages, as the area of [`crate::equilibrium`]) was tried
//! first: on a 49-node mesh its bending energy was 3.8e-11 off (the outer MIRK6 stages are
//! only cubic-Hermite accurate), the Gauss rule's ~1e-12, the solution's own error. Computing
//! the energy costs a few RHS and Jacobian evaluations per interval, no factorization: it is
//! evaluated on request only ([`crate::solve::Equilibrium::energy`]).

use crate::closure::Closure;
use crate::error::{Error, InputError};
use crate::model::{CellModel, N_STATES, PHI, T, W};
use crate::solve::Equilibrium;
use turgor_bvp::stages::interpolate;
use turgor_bvp::{BvpProblem, Solution};

/// The potential energy of a state and its parts (docs/model.md §3.6), per period of the
/// sheet and per unit depth, in units of `Ȳ L̄` ([`Energy::scale`]; module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Energy {
    /// Bending energy of both whole surface walls, `Σ_σ ∫ B_σ/2 (θ' − κ_σ)² dS`.
    pub bending: f64,
    /// Stretching energy of both whole surface walls, `Σ_σ ∫ Y_σ/2 (α − 1)² dS`.
    pub stretching: f64,
    /// Stretching energy of the lateral walls per period, `(Y_L/L_L)(t − L_L)²` (both of the
    /// cell's walls of modulus `Y_L`; module documentation).
    pub lateral: f64,
    /// Work of the pressure, `p A` (`A` the whole cell's area).
    pub pressure_work: f64,
    /// Work of the moment, `μ β` with `β = 2φ`.
    pub moment_work: f64,
    /// `Π = bending + stretching + lateral − pressure_work − moment_work`.
    pub total: f64,
    /// The unit of the energies, `Ȳ L̄` (J/m: energy per metre of depth).
    pub scale: f64,
}

impl Energy {
    /// The elastic (strain) energy, `bending + stretching + lateral`.
    pub fn elastic(&self) -> f64 {
        self.bending + self.stretching + self.lateral
    }
}

/// The total potential energy `Π` of the equilibrium `eq` (module documentation), which must
/// be a state of the energy-consistent closure (docs/model.md §3.2): the paper's closure has
/// no potential energy, and asking for one is an [`InputError`] naming the closure.
///
/// ```
/// use turgor::{Cell, Load, Natural, SolveOptions, Variant, solve};
/// use turgor::energy::potential_energy;
/// let cell = Cell::symmetric(0.5, 1e-4, std::f64::consts::FRAC_PI_4).unwrap();
/// let opts = SolveOptions { variant: Variant::consistent(Natural::Flaccid), ..SolveOptions::default() };
/// let flaccid = solve(&cell, &Load::default(), &opts).unwrap();
/// assert!(potential_energy(&flaccid).unwrap().total.abs() < 1e-12); // stress-free
/// let paper = solve(&cell, &Load::default(), &SolveOptions::default()).unwrap();
/// assert!(potential_energy(&paper).is_err());
/// ```
pub fn potential_energy(eq: &Equilibrium) -> Result<Energy, Error> {
    let model = eq.model();
    if model.closure != Closure::Consistent {
        return Err(InputError::OutOfRange {
            parameter: "closure".into(),
            value: model.closure.to_string(),
            range: "consistent for an energy: the paper's closure leaves the clamp moments out \
                    of the lateral walls' moment balance and is not the stationarity condition \
                    of any energy (its reciprocity fails, docs/model.md §3.1 and §5, output 7)"
                .into(),
        }
        .into());
    }
    let mut e = energy_of(model, eq.solution(), eq.order() == 6);
    e.scale = eq.cell.mean_stretching_modulus() * eq.cell.mean_length();
    if !e.total.is_finite() {
        return Err(InputError::Config("the state is not finite: it has no energy".into()).into());
    }
    Ok(e)
}

/// Nodes (on `[0, 1]`) and weights of 5-point Gauss–Legendre quadrature: exact for degree 9.
const GAUSS5: ([f64; 5], [f64; 5]) = {
    // ±0.906179845938664, ±0.538469310105683, 0 on [−1, 1], weights 0.236926885056189,
    // 0.478628670499366, 0.568888888888889 (= 128/225).
    let (x1, x2) = (0.906_179_845_938_664, 0.538_469_310_105_683);
    let (w1, w2, w3) = (0.236_926_885_056_189, 0.478_628_670_499_366, 128.0 / 225.0);
    (
        [
            0.5 * (1.0 - x1),
            0.5 * (1.0 - x2),
            0.5,
            0.5 * (1.0 + x2),
            0.5 * (1.0 + x1),
        ],
        [0.5 * w1, 0.5 * w2, 0.5 * w3, 0.5 * w2, 0.5 * w1],
    )
};

/// `y'' = ∂f/∂y f + ∂f/∂s` at the nodes of `sol` (node-major), for the quintic Hermite
/// interpolant of the 6th-order solution ([`turgor_bvp::mirk6::quintic_hermite`]); `f_nodes`:
/// `f` at the nodes.
fn second_derivatives(model: &CellModel, sol: &Solution, f_nodes: &[f64]) -> Vec<f64> {
    let n = N_STATES;
    let k = model.n_params();
    let mut out = vec![0.0; sol.y.len()];
    let (mut dfdy, mut dfdp) = (vec![0.0; n * n], vec![0.0; n * k]);
    for i in 0..sol.nodes() {
        let (a, b) = (i * n, (i + 1) * n);
        dfdy.fill(0.0);
        model.rhs_jacobian(sol.x[i], &sol.y[a..b], &sol.p, &mut dfdy, &mut dfdp);
        model.rhs_ds(sol.x[i], &sol.y[a..b], &sol.p, &mut out[a..b]);
        for r in 0..n {
            out[a + r] += (0..n)
                .map(|c| dfdy[r * n + c] * f_nodes[a + c])
                .sum::<f64>();
        }
    }
    out
}

/// The energy of the discrete solution `sol` of `model` (a consistent-closure model, without
/// applied tension), in model units ([`Energy::scale`] left at 1): 5-point Gauss–Legendre on
/// every interval of the solution's interpolant — the quintic Hermite one of the 6th-order
/// scheme (`sixth_order`), else the cubic Hermite one of the 4th-order collocation (its
/// collocation polynomial) — with `z'` from the RHS at the interpolated state.
pub(crate) fn energy_of(model: &CellModel, sol: &Solution, sixth_order: bool) -> Energy {
    energy_with(model, sol, sixth_order, 1)
}

/// [`energy_of`] with the Gauss rule on each of `pieces` equal parts of every interval (to
/// measure the quadrature's own error).
fn energy_with(model: &CellModel, sol: &Solution, sixth_order: bool, pieces: usize) -> Energy {
    debug_assert_eq!(
        model.tension, 0.0,
        "the energy has no term for an applied tension"
    );
    let p = &sol.p;
    let (w, phi, t) = (p[W], p[PHI], p[T]);
    let forces = model.forces(p);
    let (sp, cp) = phi.sin_cos();
    let corner = [-w / 2.0 - t / 2.0 * sp, -w / 2.0 + t / 2.0 * sp];
    let n = N_STATES;
    let mut f_nodes = vec![0.0; sol.y.len()];
    model.rhs_batch(&sol.x, &sol.y, p, &mut f_nodes);
    let ypp = sixth_order.then(|| second_derivatives(model, sol, &f_nodes));
    let (mut y, mut d, mut f) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    // Per unit s, summed over both walls: bending and stretching energy densities
    // (dS = c ds) and the walls' part of the half cell's area, −σ X z'.
    let mut half = [0.0; 3];
    let (gx, gw) = GAUSS5;
    for iv in 0..sol.nodes() - 1 {
        let h = sol.x[iv + 1] - sol.x[iv];
        let points = (0..pieces).flat_map(|j| {
            gx.iter()
                .zip(&gw)
                .map(move |(&x, &w)| ((j as f64 + x) / pieces as f64, w / pieces as f64))
        });
        for (tt, wt) in points {
            interpolate(
                &sol.x,
                &sol.y,
                &f_nodes,
                ypp.as_deref(),
                n,
                iv,
                tt,
                &mut y,
                &mut d,
            );
            model.rhs(sol.x[iv] + tt * h, &y, p, &mut f);
            for (i, wp) in model.walls.iter().enumerate() {
                let yw = &y[4 * i..4 * i + 4];
                let pt = model.wall_point(i, forces.t[i], forces.n[i], yw);
                let c = wp.rod.scale;
                half[0] += h * wt * c * yw[3] * yw[3] / (2.0 * wp.rod.bending);
                half[1] += h * wt * c * pt.q * pt.q / (2.0 * wp.rod.stretching);
                half[2] += h * wt * -wp.rod.sigma * (corner[i] + yw[0]) * f[4 * i + 1];
            }
        }
    }
    // Whole walls and whole cell: twice the left halves.
    let bending = 2.0 * half[0];
    let stretching = 2.0 * half[1];
    let area = 2.0 * (w * t * cp / 2.0 + half[2]);
    // Y_L (t − L_L)²/L_L = L_L T̃²/Y_L by the lateral walls' Hooke law (a boundary condition of
    // the solution), written with the tension: no cancellation in t − L_L.
    let tension = model.lateral_tension(p);
    let lateral = model.lateral_length * tension * tension / model.lateral_stretching;
    let pressure_work = model.pressure * area;
    let moment_work = model.moment * 2.0 * phi;
    Energy {
        bending,
        stretching,
        lateral,
        pressure_work,
        moment_work,
        total: bending + stretching + lateral - pressure_work - moment_work,
        scale: 1.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::closure::{Natural, Variant};
    use crate::solve::{solve, Order, SolveOptions};
    use crate::walls::{Cell, Load};
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

    fn consistent(natural: Natural) -> SolveOptions {
        SolveOptions {
            variant: Variant::consistent(natural),
            ..SolveOptions::default()
        }
    }

    fn at(cell: &Cell, pressure: f64, moment: f64, opts: &SolveOptions) -> Equilibrium {
        solve(cell, &Load { pressure, moment }, opts).unwrap()
    }

    /// An asymmetric cell: the bottom wall twice as stiff (`R_E = 2`).
    fn stiff_bottom() -> Cell {
        let mut cell = Cell::symmetric(0.5, 1e-4, FRAC_PI_4).unwrap();
        cell.bottom.youngs_modulus *= 2.0;
        cell
    }

    #[test]
    fn the_paper_closure_has_no_energy() {
        let cell = Cell::symmetric(0.5, 1e-4, FRAC_PI_4).unwrap();
        let eq = at(&cell, 0.01, 0.0, &SolveOptions::default());
        let e = potential_energy(&eq).unwrap_err();
        let text = e.to_string();
        assert!(
            matches!(&e, Error::Input(InputError::OutOfRange { parameter, .. }) if parameter == "closure"),
            "{e:?}"
        );
        assert!(
            text.contains("paper") && text.contains("clamp moments"),
            "{text}"
        );
    }

    #[test]
    fn the_flaccid_cell_is_stress_free() {
        // natural = flaccid: every wall in its stress-free arc, Π = 0 up to the Newton
        // tolerance of the discrete solution (m and q are O(1e-13) there at most).
        for cell in [
            Cell::symmetric(0.5, 1e-4, FRAC_PI_4).unwrap(),
            Cell::symmetric(1.0, 1e-3, 0.2).unwrap(),
            stiff_bottom(),
        ] {
            let eq = at(&cell, 0.0, 0.0, &consistent(Natural::Flaccid));
            let e = potential_energy(&eq).unwrap();
            assert!(e.total.abs() < 1e-14, "{e:?}");
            assert!(
                e.bending.abs() < 1e-14 && e.stretching.abs() < 1e-14,
                "{e:?}"
            );
            assert_eq!((e.pressure_work, e.moment_work), (0.0, 0.0));
        }
    }

    #[test]
    fn flaccid_arcs_of_straight_walls_carry_their_bending_energy() {
        // natural = straight, symmetric cell: the flaccid state is still the arcs (the clamp
        // moments cancel, D = 0), each whole wall an arc of curvature 2θ₀/L, θ₀ = π/2 − Θ, with
        // bending energy B/2 (2θ₀/L)² L; both walls: 4ℬ θ₀² in units of Y L. No stretching.
        for (a, b, theta) in [(0.5, 1e-4, FRAC_PI_4), (1.0, 1e-3, 0.2), (0.5, 1e-2, 0.0)] {
            let cell = Cell::symmetric(a, b, theta).unwrap();
            let e = potential_energy(&at(&cell, 0.0, 0.0, &consistent(Natural::Straight))).unwrap();
            let theta0 = FRAC_PI_2 - theta;
            let exact = 4.0 * b * theta0 * theta0;
            // The arc is a polynomial-free curve but θ is linear in S and m constant: the
            // quadrature is exact, the discrete solution the arc to Newton tolerance.
            assert!(
                (e.bending / exact - 1.0).abs() < 1e-12,
                "{} vs {exact}",
                e.bending
            );
            assert!((e.total / exact - 1.0).abs() < 1e-12, "{e:?}");
            assert!(
                e.stretching.abs() < 1e-20 && e.lateral.abs() < 1e-20,
                "{e:?}"
            );
        }
    }

    /// Tight options: the residual-controlled mesh at 1e-9 and the reported values' error
    /// estimate below 1e-11, so that `V` is smooth in the load to far better than the checks.
    fn tight(natural: Natural, order: Order) -> SolveOptions {
        SolveOptions {
            tol: 1e-9,
            error_tol: 1e-11,
            order,
            ..consistent(natural)
        }
    }

    /// `d/dx` of `f` at 0 by the 4-point central difference `[8(f(h) − f(−h)) − (f(2h) −
    /// f(−2h))]/(12h)`, truncation error `h⁴ f⁽⁵⁾/30`.
    fn derivative(f: impl Fn(f64) -> f64, h: f64) -> f64 {
        (8.0 * (f(h) - f(-h)) - (f(2.0 * h) - f(-2.0 * h))) / (12.0 * h)
    }

    /// The envelope theorem at `(p, μ)` in model units (`p = 𝒫 = p L̄/Ȳ`, `μ = μ/(Ȳ L̄)`):
    /// `(|∂V/∂p + A|/A, |∂V/∂μ + β|, β)`, `A` over `L̄²`, with `V` the energy of separate
    /// solves.
    fn envelope(cell: &Cell, p: f64, mu: f64, opts: &SolveOptions) -> (f64, f64, f64) {
        let (lref, yref) = (cell.mean_length(), cell.mean_stretching_modulus());
        let solve_at =
            |p: f64, mu: f64| at(cell, cell.pressure_from_hat(p), mu * yref * lref, opts);
        let v = |p: f64, mu: f64| potential_energy(&solve_at(p, mu)).unwrap().total;
        let eq = solve_at(p, mu);
        let (area, beta) = (eq.area / (lref * lref), 2.0 * eq.phi);
        // Steps: 1% of the pressure, 1e-5 in moment (V is nearly quadratic in μ there). The
        // pressure difference's truncation error is ~6e-12 relative (measured: the same in all
        // cases, and ~8e-13 with 10× smaller steps); the mesh-to-mesh noise of V between
        // separate solves, ~1e-17 absolute at these error targets, contributes ~1e-17/h.
        let dv_dp = derivative(|h| v(p + h, mu), 1e-2 * p);
        let dv_dmu = derivative(|h| v(p, mu + h), 1e-5);
        ((dv_dp + area).abs() / area, (dv_dmu + beta).abs(), beta)
    }

    #[test]
    fn envelope_theorem_the_energy_is_the_potential_of_the_loads() {
        // ∂V/∂p = −A and ∂V/∂μ = −β = −2φ at equilibrium (module documentation), by
        // differences of separately solved states: independent of how the energy is
        // computed except through its value. The symmetric cell at μ = 0 is solved on its top
        // wall (crate::symmetric) and mirrored; with a moment, and the R_E = 2 cell, on the
        // whole cell. Measured (both naturals): |∂V/∂p + A|/A ≤ 6.1e-12 (the differences'
        // truncation), |∂V/∂μ + β| ≤ 8e-12 with β ~ 3e-3…1.4e-2; the bounds leave ~100×.
        let sym = Cell::symmetric(0.5, 1e-4, FRAC_PI_4).unwrap();
        let cases = [
            ("symmetric", sym, 0.0),
            ("symmetric", sym, 1e-4),
            ("R_E = 2", stiff_bottom(), 0.0),
            ("R_E = 2", stiff_bottom(), 1e-4),
        ];
        for natural in [Natural::Flaccid, Natural::Straight] {
            for (name, cell, mu) in cases {
                let (dp, dmu, beta) = envelope(&cell, 0.05, mu, &tight(natural, Order::Auto));
                eprintln!(
                    "envelope {name} {natural:?} 𝒫 = 0.05, μ/(ȲL̄) = {mu:e}: \
                     |∂V/∂p + A|/A = {dp:.1e}, |∂V/∂μ + β| = {dmu:.1e} (β = {beta:.3e})"
                );
                assert!(dp < 1e-9, "{name} {natural:?} μ = {mu}: {dp:e}");
                assert!(dmu < 1e-9, "{name} {natural:?} μ = {mu}: {dmu:e}");
            }
        }
    }

    #[test]
    fn envelope_theorem_holds_at_fourth_order() {
        // The 4th-order outputs integrate the energy on the Lobatto IIIA midpoint stage
        // (Simpson); the same checks on the asymmetric cell with a moment.
        let (dp, dmu, beta) = envelope(
            &stiff_bottom(),
            0.05,
            1e-4,
            &tight(Natural::Straight, Order::Fourth),
        );
        eprintln!("envelope 4th order: |∂V/∂p + A|/A = {dp:.1e}, |∂V/∂μ + β| = {dmu:.1e} (β = {beta:.3e})");
        assert!(dp < 1e-9 && dmu < 1e-9, "{dp:e} {dmu:e}");
    }

    #[test]
    fn the_energy_is_as_accurate_as_the_solution() {
        // The energy at the default options (6th order) and at 4th order against a tight
        // solve (1729 nodes, its own error ~1e-15), relative to the size of the energy (the sum
        // of its parts' magnitudes): within the state's error estimate. Measured: 9e-14 against
        // an estimate of 8.5e-13 (6th order, 49 nodes), 9e-12 against 3.4e-10 (4th, 97). Alone,
        // the bending energy (concentrated in the clamps' boundary layers, and not among the
        // outputs the estimate covers) is less accurate: 2.7e-12 and 2.5e-9 relative — the
        // solution's error in `m`, not the quadrature's
        // (`the_quadrature_error_is_far_below_the_solution_error`).
        let cell = stiff_bottom();
        let tight = at(&cell, 0.05, 1e-4, &tight(Natural::Straight, Order::Auto));
        let reference = potential_energy(&tight).unwrap();
        let size = reference.elastic() + reference.pressure_work + reference.moment_work.abs();
        for order in [Order::Auto, Order::Fourth] {
            let opts = SolveOptions {
                order,
                ..consistent(Natural::Straight)
            };
            let eq = at(&cell, 0.05, 1e-4, &opts);
            let e = potential_energy(&eq).unwrap();
            let err = (e.total - reference.total).abs() / size;
            eprintln!(
                "{order:?} ({} nodes): energy error {err:.1e}, error estimate {:.1e}",
                eq.nodes, eq.error_estimate
            );
            assert!(
                err <= eq.error_estimate,
                "{order:?}: {err:e} vs {:e}",
                eq.error_estimate
            );
        }
    }

    #[test]
    fn the_parts_add_up_and_scale_to_si() {
        let mut cell = stiff_bottom();
        // Scale every length by 1e-5 and every modulus by 1e9: the same dimensionless state,
        // energies in units of Ȳ L̄.
        for w in [&mut cell.top, &mut cell.bottom] {
            w.length *= 1e-5;
            w.thickness *= 1e-5;
            w.youngs_modulus *= 1e9;
        }
        cell.lateral.length *= 1e-5;
        cell.lateral.thickness *= 1e-5;
        cell.lateral.youngs_modulus *= 1e9;
        let opts = consistent(Natural::Flaccid);
        let load = |c: &Cell| (c.pressure_from_hat(0.05), 1e-4 * c.moment_scale());
        let (p, mu) = load(&cell);
        let scaled = at(&cell, p, mu, &opts);
        let e = scaled.energy().unwrap();
        let (p, mu) = load(&stiff_bottom());
        let unit = potential_energy(&at(&stiff_bottom(), p, mu, &opts)).unwrap();
        assert!(
            (e.scale / (cell.mean_stretching_modulus() * cell.mean_length()) - 1.0).abs() < 1e-15
        );
        assert!((e.total / unit.total - 1.0).abs() < 1e-9, "{e:?} {unit:?}");
        let sum = e.bending + e.stretching + e.lateral - e.pressure_work - e.moment_work;
        assert_eq!(e.total, sum);
        assert!((e.pressure_work - 0.05 * scaled.area / cell.mean_length().powi(2)).abs() < 1e-12);
        assert!(e.bending > 0.0 && e.stretching > 0.0 && e.lateral > 0.0);
    }

    #[test]
    fn the_quadrature_error_is_far_below_the_solution_error() {
        // The Gauss rule on each interval against the same rule on its quarters (the same
        // interpolant integrated ~256× more accurately for a smooth integrand): the difference
        // is the quadrature's own error. Measured: ≤ 1e-15 relative for every part, against
        // error estimates of ~1e-12 (6th order) and ~3e-10 (4th order).
        let cell = stiff_bottom();
        for order in [Order::Auto, Order::Fourth] {
            let opts = SolveOptions {
                order,
                ..consistent(Natural::Straight)
            };
            let eq = at(&cell, 0.05, 1e-4, &opts);
            let sixth = eq.order() == 6;
            let (coarse, fine) = (
                energy_with(eq.model(), eq.solution(), sixth, 1),
                energy_with(eq.model(), eq.solution(), sixth, 4),
            );
            for (a, b) in [
                (coarse.bending, fine.bending),
                (coarse.stretching, fine.stretching),
                (coarse.pressure_work, fine.pressure_work),
            ] {
                let err = (a - b).abs() / b.abs();
                eprintln!(
                    "{order:?}: quadrature error {err:.1e} (estimate {:.1e})",
                    eq.error_estimate
                );
                assert!(err < 1e-2 * eq.error_estimate, "{order:?}: {err:e}");
            }
        }
    }
}
