//! Chains of cells (docs/model.md §8): the exact equivalences and limits of §8.4.

use std::f64::consts::FRAC_PI_4;
use turgor::chain::model::ChainDatum;
use turgor::chain::{
    solve_chain, solve_chain_from, Chain, ChainEquilibrium, ChainLoad, ChainStart, Gravity,
    SharedWalls,
};
use turgor::{solve, Cell, Equilibrium, Load, Natural, SolveOptions, Variant};
use turgor_bvp::multiseg::check_multi_jacobians;

fn consistent(natural: Natural) -> SolveOptions {
    SolveOptions {
        variant: Variant::consistent(natural),
        ..SolveOptions::default()
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The chain's load for uniform dimensionless pressure `p_hat` and couple `mu_hat`
/// (`μ̂ = M/(Ȳ L_L)`, the cell's `moment_scale`).
fn load(cell: &Cell, n: usize, p_hat: f64, mu_hat: f64) -> ChainLoad {
    ChainLoad {
        pressures: vec![cell.pressure_from_hat(p_hat); n],
        couple: mu_hat * cell.moment_scale(),
        ..ChainLoad::default()
    }
}

/// Gravity on the cells' contents only, of dimensionless `g_hat` (`𝒢 = ρ_c g L̄²/Ȳ`).
fn gravity(cell: &Cell, g_hat: f64) -> Gravity {
    Gravity {
        acceleration: 1.0,
        content_density: g_hat * cell.mean_stretching_modulus() / cell.mean_length().powi(2),
        wall_density: 0.0,
    }
}

/// A uniform chain of `cell` at `𝒫 = p_hat` under gravity `g_hat` on its contents, solved
/// to an error estimate below 1e-10 (asserted).
fn under_gravity(
    cell: &Cell,
    n: usize,
    walls: SharedWalls,
    p_hat: f64,
    g_hat: f64,
) -> ChainEquilibrium {
    let chain = Chain::uniform(cell, n, walls, Natural::Flaccid).unwrap();
    let l = ChainLoad {
        gravity: gravity(cell, g_hat),
        ..load(cell, n, p_hat, 0.0)
    };
    let opts = SolveOptions {
        error_tol: 1e-10,
        ..consistent(Natural::Flaccid)
    };
    let c = solve_chain(&chain, &l, &opts).unwrap();
    assert!(c.error_estimate < 1e-10, "{}", c.error_estimate);
    c
}

fn cell_at(cell: &Cell, p_hat: f64, mu_hat: f64, natural: Natural) -> Equilibrium {
    solve(
        cell,
        &Load {
            pressure: cell.pressure_from_hat(p_hat),
            moment: mu_hat * cell.moment_scale(),
        },
        &consistent(natural),
    )
    .unwrap()
}

fn asymmetric() -> Vec<(&'static str, Cell)> {
    let base = Cell::symmetric(0.5, 1e-4, FRAC_PI_4).unwrap();
    let mut re = base;
    re.bottom.youngs_modulus *= 2.0;
    let mut rt = base;
    rt.bottom.clamp_angle = 1.2;
    let mut rl = base;
    rl.bottom.length *= 1.15;
    vec![
        ("symmetric", base),
        ("R_E = 2", re),
        ("R_Θ", rt),
        ("R_L", rl),
    ]
}

/// Compare a chain cell with the periodic consistent cell: `ŵ`, `Â`, `κ̂` and the rotation
/// `Δ = 2φ`, within the two error estimates (the chain's outputs are absolute for κ̂, Δ).
fn assert_same_cell(c: &ChainEquilibrium, j: usize, e: &Equilibrium, what: &str) {
    let tol = 3.0 * (c.error_estimate + e.error_estimate) + 1e-12;
    let cj = &c.cells[j];
    assert!(
        rel(cj.w_hat, e.w_hat) < tol,
        "{what}: ŵ {} vs {}",
        cj.w_hat,
        e.w_hat
    );
    assert!(
        rel(cj.area_hat, e.area_hat) < tol,
        "{what}: Â {} vs {}",
        cj.area_hat,
        e.area_hat
    );
    assert!(
        (cj.kappa_hat - e.kappa_eff_hat).abs() < tol,
        "{what}: κ̂ {} vs {}",
        cj.kappa_hat,
        e.kappa_eff_hat
    );
    let delta = c.walls[j].phi - c.walls[j + 1].phi;
    assert!(
        (delta - 2.0 * e.phi).abs() < tol,
        "{what}: Δ {delta} vs 2φ {}",
        2.0 * e.phi
    );
}

/// `N = 1` with a couple is the consistent cell with `μ = M`, rigidly rotated: symmetric and
/// asymmetric cells, both natural curvatures.
#[test]
fn one_cell_with_a_couple_is_the_consistent_cell() {
    for (name, cell) in asymmetric() {
        for natural in [Natural::Flaccid, Natural::Straight] {
            let chain = Chain::uniform(&cell, 1, SharedWalls::Double, natural).unwrap();
            for (p, mu) in [(0.0, 0.0), (0.05, 0.0), (0.05, 2e-3)] {
                let c = solve_chain(&chain, &load(&cell, 1, p, mu), &consistent(natural)).unwrap();
                let e = cell_at(&cell, p, mu, natural);
                assert_same_cell(&c, 0, &e, &format!("{name} {natural} 𝒫 {p} μ̂ {mu}"));
            }
        }
    }
}

/// A uniform double-walled chain under pressure and a couple is N copies of the consistent
/// cell, every cell (no end effect).
#[test]
fn a_uniform_double_walled_chain_is_n_copies_of_the_cell() {
    let (_, cell) = asymmetric()[1];
    let n = 5;
    let chain = Chain::uniform(&cell, n, SharedWalls::Double, Natural::Flaccid).unwrap();
    let c = solve_chain(
        &chain,
        &load(&cell, n, 0.05, 1e-3),
        &consistent(Natural::Flaccid),
    )
    .unwrap();
    let e = cell_at(&cell, 0.05, 1e-3, Natural::Flaccid);
    for j in 0..n {
        assert_same_cell(&c, j, &e, &format!("cell {}", j + 1));
    }
    // The whole chain: β = N Δ, the mean curvature L_L β/Σw = 𝒜 2φ/ŵ.
    let aspect = cell.lateral.length / cell.mean_length();
    assert!((c.rotation - 2.0 * n as f64 * e.phi).abs() < 1e-8);
    assert!((c.mean_kappa_hat - aspect * 2.0 * e.phi / e.w_hat).abs() < 1e-8);
}

/// The clamp's reaction balances the loads: force = −(end force) + weights, to round-off (the
/// cells' areas are the collocation's own quadrature, the one that integrates the pressure
/// loads); the couple balances M and the end force's moment without gravity.
#[test]
fn the_reaction_balances_the_loads() {
    let (_, cell) = asymmetric()[2];
    let n = 3;
    let chain = Chain::uniform(&cell, n, SharedWalls::Single, Natural::Flaccid).unwrap();
    let scale_f = cell.mean_stretching_modulus();
    let mut l = load(&cell, n, 0.04, 2e-3);
    l.force = [3e-3 * scale_f, -2e-3 * scale_f];
    let c = solve_chain(&chain, &l, &consistent(Natural::Flaccid)).unwrap();
    let (fx, fz) = (l.force[0] / scale_f, l.force[1] / scale_f);
    assert!(
        (c.reaction.force_x_hat + fx).abs() < 1e-13,
        "{}",
        c.reaction.force_x_hat
    );
    assert!(
        (c.reaction.force_z_hat + fz).abs() < 1e-13,
        "{}",
        c.reaction.force_z_hat
    );
    // C − M + c_N × F = 0 (moments about the clamped wall's centre; over Ȳ L_L).
    let aspect = cell.lateral.length / cell.mean_length();
    let tip = [c.tip_x_hat, c.tip_z_hat];
    let m = 2e-3; // μ̂
    let moment_f = (tip[0] * fz - tip[1] * fx) / aspect;
    let residual = c.reaction.couple_hat - m + moment_f;
    assert!(
        residual.abs() < 10.0 * c.error_estimate + 1e-12,
        "{residual}"
    );

    // Gravity on the contents and the walls' own weight: R_z = 𝒢 Σ A_j + wall weights.
    let g = Gravity {
        acceleration: 1.0,
        content_density: 2e-3 * cell.mean_stretching_modulus() / cell.mean_length().powi(2),
        wall_density: 0.3,
    };
    let gl = ChainLoad {
        gravity: g,
        ..load(&cell, n, 0.04, 0.0)
    };
    let c = solve_chain(&chain, &gl, &consistent(Natural::Flaccid)).unwrap();
    let lref = cell.mean_length();
    let contents: f64 =
        c.cells.iter().map(|x| x.area).sum::<f64>() * g.content_density * g.acceleration;
    let walls_weight = g.wall_density
        * g.acceleration
        * ((cell.top.thickness * cell.top.length + cell.bottom.thickness * cell.bottom.length)
            * n as f64
            + (n + 1) as f64 * cell.lateral.thickness * cell.lateral.length);
    let expect = (contents + walls_weight) / cell.mean_stretching_modulus();
    assert!(
        (c.reaction.force_z_hat - expect).abs() < 1e-12 * expect.abs().max(1.0),
        "{} vs {expect}",
        c.reaction.force_z_hat
    );
    assert!(c.reaction.force_x_hat.abs() < 1e-13);
    let _ = lref;
}

/// The lateral walls' Hooke tension is the axial force of the surface walls at their top end
/// (docs/model.md §8.1; the mean with the bottom end's only with wall weights). The two differ
/// at the clamped wall 0 under gravity, whose reaction acts at its centre: this 3-cell
/// single-walled chain's wall 0 is 1.04430 L_L long by the top end's tension, 1.04487 by the
/// mean. Reference: the independent scipy peer (`bench/peer/chain_peer.py --cells 3 --aspect
/// 0.5 --bending 1e-4 --theta 0.785 --pressure 0.1 --gravity 5e-4 --shared-walls single --tol
/// 1e-9`), which agrees with turgor on every output to 1.2e-11.
#[test]
fn the_clamped_wall_stretches_by_its_top_end_tension_under_gravity() {
    let cell = Cell::symmetric(0.5, 1e-4, 0.785).unwrap();
    let n = 3;
    let c = under_gravity(&cell, n, SharedWalls::Single, 0.1, 5e-4);
    for (what, got, peer) in [
        ("wall 0 t̂", c.walls[0].t_hat, 1.0442951750263816),
        ("wall 3 t̂", c.walls[3].t_hat, 1.0449276733304649),
        ("tip ẑ", c.tip_z_hat, -0.08264345612378092),
        ("rotation", c.rotation, 0.030633981781294905),
    ] {
        assert!(
            (got - peer).abs() < 1e-9,
            "{what}: {got} vs the peer's {peer}"
        );
    }
}

/// A floppy chain hangs from its clamp: 4 thin-walled (ℬ = 1e-7) cells at 𝒫 = 1e-6 under
/// 𝒢 = 0.3 sag far under the smallest loads. The end loads' linear steps fail from the
/// unloaded chain even at τ = 1e-5, and the loads are then applied in steps of ln τ from
/// τ = 1e-7 up to τ = 1e-3, linear ones from there. The chain ends 2.65 L̄ below its clamp, its last cell folded (w = 0.10,
/// κ̂ = −5.18). Reference: the independent scipy peer (`bench/peer/chain_peer.py --cells 4
/// --bending 1e-7 --pressure 1e-6 --gravity 0.3 --tol 1e-8`); the two agree to 3.1e-11 on
/// every output but the last cell's curvature, which differs by 7.7e-10 (1.5e-10 relative:
/// the peer's own error at tol 1e-8; turgor at error_tol 1e-12 moves it by 2.9e-13).
#[test]
fn a_floppy_chain_hangs_from_its_clamp() {
    let cell = Cell::symmetric(0.5, 1e-7, FRAC_PI_4).unwrap();
    let n = 4;
    let c = under_gravity(&cell, n, SharedWalls::Double, 1e-6, 0.3);
    for (what, got, peer) in [
        ("tip ẑ", c.tip_z_hat, -2.6548312089622423),
        ("rotation", c.rotation, -0.7040739301788356),
        ("cell 1 ŵ", c.cells[0].w_hat, 0.8914950190274329),
        ("cell 4 ŵ", c.cells[3].w_hat, 0.10379797468088849),
    ] {
        assert!(
            (got - peer).abs() < 1e-9,
            "{what}: {got} against the peer's {peer}"
        );
    }
    let (got, peer) = (c.cells[3].kappa_hat, -5.184284739535886);
    assert!(
        rel(got, peer) < 1e-9,
        "cell 4 κ̂: {got} against the peer's {peer}"
    );
}

/// A cell that curls into a loop under a couple (census case `sym008`: one single-walled
/// cell, ℬ = 3.2e-6, 𝒫 = 2.0e-4, rotated by −2.03 rad past a branch point; its top wall crosses
/// itself): at the default `tol` 1e-4, Newton failed on the meshes the final solve refined
/// to (and, at μ̂ = −1.8e-3, on those of the arclength leg past the linear steps' failure at
/// τ = 0.782); both are tried again on meshes refined to a tenth of `tol`. The state agrees
/// with the independent scipy peer (`bench/peer/chain_peer.py --cells 1 --aspect 0.982074
/// --bending 3.22104e-06 --theta 0.707 --pressure 0.000201145 --moment=… --shared-walls
/// single --tol 1e-08`) to 3e-12, and the warnings say that the wall crosses itself and that
/// the path passed a singular point.
#[test]
fn a_cell_curled_into_a_loop_is_solved_and_flagged() {
    let cell = Cell::symmetric(0.982074, 3.22104e-06, 0.707).unwrap();
    let chain = Chain::uniform(&cell, 1, SharedWalls::Single, Natural::Flaccid).unwrap();
    for (mu_hat, peer) in [
        (-0.001820131, -2.0288722236771894),
        (-0.0018, -2.0237913171876634),
    ] {
        let c = solve_chain(
            &chain,
            &load(&cell, 1, 0.000201145, mu_hat),
            &SolveOptions::default(),
        )
        .unwrap();
        assert!(
            (c.rotation - peer).abs() < 1e-9,
            "μ̂ = {mu_hat}: rotation {} against the peer's {peer}",
            c.rotation
        );
        assert_eq!(c.crossing_cells().len(), 1, "μ̂ = {mu_hat}");
        for needle in ["a wall intersects itself", "passed a singular point"] {
            assert!(
                c.warnings.iter().any(|w| w.contains(needle)),
                "μ̂ = {mu_hat}: {needle}: {:?}",
                c.warnings
            );
        }
    }
}

/// Maxwell reciprocity of the chain, `∂A_total/∂M |_p = ∂β/∂p |_M`, with exact derivatives:
/// single and double walls, symmetric and asymmetric cells, with and without a couple. The
/// collocation equations are not exactly variational: the ratio's distance from 1 is a
/// discretization error of order h⁴, 35–700× the outputs' estimate (measured, error targets
/// 1e-8 … 1e-12: symmetric single-walled with a couple 1.9e-7, 1.2e-8, 1.3e-9, 7e-11; R_L
/// single-walled 2.2e-6, 1.4e-7, 3.8e-8, 2.8e-9, 1.0e-10), so the test asks for outputs to
/// 1e-11 and the ratio to 1e-8.
#[test]
fn the_chain_is_reciprocal() {
    let opts = SolveOptions {
        tol: 1e-6,
        error_tol: 1e-11,
        ..consistent(Natural::Flaccid)
    };
    for (name, cell) in asymmetric() {
        for shared in [SharedWalls::Single, SharedWalls::Double] {
            for mu in [0.0, 1e-3] {
                let chain = Chain::uniform(&cell, 3, shared, Natural::Flaccid).unwrap();
                let c = solve_chain(&chain, &load(&cell, 3, 0.05, mu), &opts).unwrap();
                let dm = c.sensitivity(ChainDatum::Couple).unwrap();
                let dp = c.sensitivity(ChainDatum::Pressure).unwrap();
                if dm.area.abs() < 1e-12 && dp.rotation.abs() < 1e-12 {
                    continue; // symmetric without a couple: both sides vanish
                }
                let ratio = dm.area / dp.rotation;
                assert!(
                    (ratio - 1.0).abs() < 1e-8,
                    "{name} {shared} μ̂ {mu}: {} vs {}",
                    dm.area,
                    dp.rotation
                );
            }
        }
    }
}

/// The analytic Jacobians of the chain problem (rods, clamps, junctions with gravity, end
/// loads, wall weights) against central differences at a loaded state.
#[test]
fn chain_jacobians_match_differences() {
    let (_, cell) = asymmetric()[1];
    let chain = Chain::uniform(&cell, 3, SharedWalls::Single, Natural::Straight).unwrap();
    let l = ChainLoad {
        pressures: [0.05, 0.07, 0.04]
            .map(|p| cell.pressure_from_hat(p))
            .to_vec(),
        couple: 2e-3 * cell.moment_scale(),
        force: [1e-3, -2e-3],
        gravity: Gravity {
            acceleration: 1.0,
            content_density: 0.02,
            wall_density: 0.5,
        },
    };
    let c = solve_chain(&chain, &l, &SolveOptions::default()).unwrap();
    let (worst, at) = check_multi_jacobians(c.model(), c.solution());
    assert!(worst < 1e-8, "{worst:e} at {at}");
}

/// A symmetric chain without a couple or gravity stays straight (every cell's curvature zero,
/// for any pressures), and reversing its cells mirrors it (the free chain has no preferred
/// end: the clamp only fixes a rigid motion).
#[test]
fn mirror_symmetry() {
    let cell = Cell::symmetric(0.5, 1e-4, 1.0).unwrap();
    let n = 4;
    let chain = Chain::uniform(&cell, n, SharedWalls::Single, Natural::Flaccid).unwrap();
    let pressures = [0.02, 0.05, 0.1, 0.03].map(|p| cell.pressure_from_hat(p));
    let forward = ChainLoad {
        pressures: pressures.to_vec(),
        ..ChainLoad::default()
    };
    let mut reversed = forward.clone();
    reversed.pressures.reverse();
    let opts = consistent(Natural::Flaccid);
    let a = solve_chain(&chain, &forward, &opts).unwrap();
    let b = solve_chain(&chain, &reversed, &opts).unwrap();
    let tol = 3.0 * (a.error_estimate + b.error_estimate) + 1e-12;
    for j in 0..n {
        assert!(
            a.cells[j].kappa_hat.abs() < 1e-12,
            "κ̂ {}",
            a.cells[j].kappa_hat
        );
        let (x, y) = (&a.cells[j], &b.cells[n - 1 - j]);
        assert!(rel(x.w_hat, y.w_hat) < tol && rel(x.area_hat, y.area_hat) < tol);
    }
    assert!(a.rotation.abs() < 1e-12 && a.tip_z_hat.abs() < 1e-12);
}

/// Every output of a chain against a reference: the largest difference in the error
/// estimate's measure (relative widths, areas and lengths, absolute angles and curvatures).
fn distance(a: &ChainEquilibrium, b: &ChainEquilibrium) -> f64 {
    let mut d = (a.rotation - b.rotation).abs();
    for (x, y) in a.cells.iter().zip(&b.cells) {
        d = d
            .max(rel(x.w_hat, y.w_hat))
            .max(rel(x.area_hat, y.area_hat))
            .max((x.kappa_hat - y.kappa_hat).abs())
            .max((x.strain_max - y.strain_max).abs());
    }
    for (x, y) in a.walls.iter().zip(&b.walls) {
        d = d.max((x.phi - y.phi).abs()).max(rel(x.t_hat, y.t_hat));
    }
    d
}

#[test]
fn sixth_order_outputs_are_within_their_estimate_and_agree_with_fourth_order() {
    // The §V device's 2-cell chain at 8 kPa (single walls): the default (6th-order) outputs
    // at error_tol 1e-8 and the 4th-order ones both lie within their estimates of a tight
    // 6th-order solve (error_tol 1e-12), and the 6th order's estimate is the smaller.
    let device = turgor::paper::actuator_cell(0.8e6);
    let chain = Chain::uniform(&device, 2, SharedWalls::Single, Natural::Flaccid).unwrap();
    let load = ChainLoad::uniform(2, 8e3);
    let at = |order, error_tol| {
        let opts = SolveOptions {
            order,
            error_tol,
            ..SolveOptions::default()
        };
        solve_chain(&chain, &load, &opts).unwrap()
    };
    let reference = at(turgor::Order::Auto, 1e-12);
    assert!(reference.sixth_order && reference.error_estimate <= 1e-12);
    let sixth = at(turgor::Order::Auto, 1e-8);
    let fourth = at(turgor::Order::Fourth, 1e-8);
    assert!(sixth.sixth_order && !fourth.sixth_order);
    for (what, eq) in [("6th", &sixth), ("4th", &fourth)] {
        let err = distance(eq, &reference);
        assert!(
            err <= eq.error_estimate + 1e-12,
            "{what} order: error {err:e} above its estimate {:e}",
            eq.error_estimate
        );
        assert!(eq.error_estimate <= 1e-8, "{what}: {:e}", eq.error_estimate);
    }
    assert!(sixth.error_estimate < fourth.error_estimate);
}

/// A uniform chain of `n` cells `c` at `pressure` solved at `error_tol` with `order`, within
/// its estimate of a tight solve (error_tol 1e-12) by at least the factor `margin`, and on
/// its adapted meshes: the reference bisects them (2N segments) at least once, the solution
/// at `error_tol` does not. Returns the solution.
fn within_estimate_on_the_adapted_meshes(
    (c, n, walls, pressure): (&Cell, usize, SharedWalls, f64),
    error_tol: f64,
    order: turgor::Order,
    margin: f64,
) -> ChainEquilibrium {
    let chain = Chain::uniform(c, n, walls, Natural::Flaccid).unwrap();
    let load = ChainLoad::uniform(n, pressure);
    let at = |error_tol| {
        let opts = SolveOptions {
            order,
            error_tol,
            ..SolveOptions::default()
        };
        solve_chain(&chain, &load, &opts).unwrap()
    };
    let (eq, reference) = (at(error_tol), at(1e-12));
    assert!(
        2 * eq.nodes - 2 * n <= reference.nodes,
        "{n} cells: {} nodes, reference {}",
        eq.nodes,
        reference.nodes
    );
    let err = distance(&eq, &reference);
    assert!(
        margin * err <= eq.error_estimate && eq.error_estimate <= error_tol,
        "{n} cells: error {err:e}, estimate {:e}",
        eq.error_estimate
    );
    eq
}

#[test]
fn the_estimate_from_the_halved_meshes_bounds_the_error_of_the_adapted_ones() {
    // Where the two orders' outputs predict it, the 6th-order estimate comes from the pair
    // (halved meshes, adapted meshes) and the adapted meshes' solution is reported, instead of
    // bisecting them. Each such solution lies within its estimate of a tight solve (error_tol
    // 1e-12): the symmetric 4-cell chain (double walls, 𝒫 = 0.1) at the default error_tol,
    // and the §V device's 2-cell chain at 8 kPa at 2e-8 with the 6th order.
    let cell = Cell::symmetric(0.5, 1e-4, std::f64::consts::FRAC_PI_4).unwrap();
    let device = turgor::paper::actuator_cell(0.8e6);
    let sixth = turgor::Order::Sixth;
    within_estimate_on_the_adapted_meshes((&cell, 4, SharedWalls::Double, 0.1), 1e-9, sixth, 1.0);
    within_estimate_on_the_adapted_meshes((&device, 2, SharedWalls::Single, 8e3), 2e-8, sixth, 1.0);
}

#[test]
fn at_loose_tolerances_the_distance_between_the_orders_bounds_the_sixth_orders_error() {
    // Where the 4th- and 6th-order outputs on the adapted meshes differ by at most error_tol,
    // the 6th-order ones are reported with that distance as their estimate, and nothing more is
    // solved (the default order, Auto, is the 6th for chains at every error_tol). The distance
    // is about the 4th order's error, far above the 6th's: within a tenth of it of a tight
    // solve (error_tol 1e-12) — the §V device's 4-cell chain at 8 kPa at 1e-5 (measured:
    // estimate 1.1e-6, error 2.4e-9), the symmetric 4-cell chain at 𝒫 = 0.1 at 1e-7 (4.2e-8,
    // 6.7e-11).
    let cell = Cell::symmetric(0.5, 1e-4, std::f64::consts::FRAC_PI_4).unwrap();
    let device = turgor::paper::actuator_cell(0.8e6);
    let auto = turgor::Order::Auto;
    for (case, error_tol) in [
        ((&device, 4, SharedWalls::Single, 8e3), 1e-5),
        ((&cell, 4, SharedWalls::Double, 0.1), 1e-7),
    ] {
        let eq = within_estimate_on_the_adapted_meshes(case, error_tol, auto, 10.0);
        assert!(eq.sixth_order, "at {error_tol:e}: the 6th order");
    }
}

/// A uniform chain under a uniform pressure is solved from its periodic cell copied along it
/// (`solve_chain`); `ChainStart::Flaccid` follows the continuation from the flaccid chain
/// instead. Two routes, one state: every output agrees within the two error estimates — the
/// §V device's 4-cell chain (single shared walls, whose end cells differ from the periodic
/// one), an asymmetric cell's single-walled 3-cell chain with straight natural walls, and one
/// with double walls under gravity and a couple (loads applied after the pressure in both).
/// A sweep of a uniform chain (the periodic cell's path, each row from its copies) gives the
/// continuation's states at each pressure.
#[test]
fn a_uniform_chain_from_its_periodic_cell_is_the_chain_from_flaccid() {
    let device = turgor::paper::actuator_cell(0.8e6);
    let (_, asym) = asymmetric()[0];
    let gravity = gravity(&asym, 3e-4);
    let cases = [
        (
            device,
            4,
            SharedWalls::Single,
            Natural::Flaccid,
            ChainLoad::uniform(4, 8e3),
        ),
        (
            asym,
            3,
            SharedWalls::Single,
            Natural::Straight,
            load(&asym, 3, 0.05, 0.0),
        ),
        (
            asym,
            3,
            SharedWalls::Double,
            Natural::Flaccid,
            ChainLoad {
                gravity,
                ..load(&asym, 3, 0.05, 2e-3)
            },
        ),
    ];
    let opts = SolveOptions::default();
    let agree = |a: &ChainEquilibrium, b: &ChainEquilibrium, what: &str| {
        let d = distance(a, b);
        let bound = a.error_estimate + b.error_estimate + 1e-12;
        assert!(
            d <= bound,
            "{what}: the two routes differ by {d:e} (estimates {:e}, {:e})",
            a.error_estimate,
            b.error_estimate
        );
    };
    for (cell, n, shared, natural, load) in cases {
        let chain = Chain::uniform(&cell, n, shared, natural).unwrap();
        let periodic = solve_chain(&chain, &load, &opts).unwrap();
        let flaccid = solve_chain_from(&chain, &load, &opts, ChainStart::Flaccid).unwrap();
        agree(&periodic, &flaccid, &format!("{n} cells, {shared} walls"));
    }
    let chain = Chain::uniform(&device, 3, SharedWalls::Single, Natural::Flaccid).unwrap();
    let pressures = [0.0, 2e3, 8e3];
    let mut rows = vec![];
    turgor::chain::sweep_chain(
        &chain,
        &pressures,
        &ChainLoad::uniform(3, 0.0),
        &opts,
        |row| {
            rows.push(row?);
            Ok(())
        },
    )
    .unwrap();
    assert_eq!(rows.len(), 3);
    for (row, p) in rows.iter().zip(pressures) {
        let flaccid = solve_chain_from(
            &chain,
            &ChainLoad::uniform(3, p),
            &opts,
            ChainStart::Flaccid,
        )
        .unwrap();
        agree(
            row,
            &flaccid,
            &format!("the device's 3-cell sweep at {p} Pa"),
        );
    }
}
