//! The chain studies of `turgor::chain::studies` against what must hold exactly or in a limit
//! (docs/model.md §8.4): the device's stress-free flaccid state, the decay of end effects into
//! the periodic cell, and a sagging chain tending to the Euler–Bernoulli cantilever.

use std::f64::consts::FRAC_PI_4;
use turgor::chain::studies::{cantilever_sag, device, end_effects, row_mean_kappa};
use turgor::chain::{Gravity, SharedWalls};
use turgor::{paper, Cell, Natural, SolveOptions};

fn opts() -> SolveOptions {
    SolveOptions {
        error_tol: 1e-10,
        ..SolveOptions::default()
    }
}

/// At Δp = 0 the flaccid chain is stress-free: every cell is the periodic flaccid cell, so the
/// chain's mean curvature is the row's `2φ/w` under either closure (both have the same
/// flaccid state); with pressure the end cells make the chain curl more than the row.
#[test]
fn the_device_starts_as_its_periodic_cell() {
    let cell = paper::actuator_cell(0.8e6);
    let pts = device(&cell, 4, Natural::Flaccid, &[0.0, 5.87e3], &opts()).unwrap();
    let flaccid = &pts[0];
    for eq in [&flaccid.paper, &flaccid.consistent] {
        let row = row_mean_kappa(eq);
        assert!(
            (flaccid.chain.mean_kappa / row - 1.0).abs() < 1e-9,
            "chain {} row {row}",
            flaccid.chain.mean_kappa
        );
    }
    // κ_eff = 2 sin φ / w is the circle through the junctions: smaller by sin φ/φ.
    let e = &flaccid.consistent;
    assert!((e.kappa_eff / row_mean_kappa(e) - e.phi.sin() / e.phi).abs() < 1e-14);
    // Pressurized (5.87 kPa): the independent scipy peer (bench/peer/chain_peer.py, tol
    // 1e-8, converged to ~1e-11) gives −10.1968101069 1/m; the periodic row uncurls less.
    let p = &pts[1];
    assert!(
        (p.chain.mean_kappa / -10.1968101069 - 1.0).abs() < 1e-9,
        "{}",
        p.chain.mean_kappa
    );
    assert!(p.chain.mean_kappa.abs() < row_mean_kappa(&p.consistent).abs());
    assert!(p.chain.error_estimate < 1e-9);
}

/// Single shared walls: the interior cells tend to the consistent periodic cell with half the
/// lateral modulus, geometrically, by about 90 per cell at 𝒫 = 0.1 (docs/model.md §8.4).
#[test]
fn end_effects_decay_into_the_periodic_cell() {
    let cell = Cell::symmetric(0.5, 1e-4, FRAC_PI_4).unwrap();
    let ee = end_effects(&cell, &[12], 0.1, 1e-3, &opts()).unwrap();
    let w = &ee[0].width;
    for j in 0..4 {
        let ratio = w[j].abs() / w[j + 1].abs();
        assert!(ratio > 30.0, "cell {}: decay {ratio}", j + 1);
    }
    // The middle cells are the periodic cell to the solver's accuracy.
    assert!(w[5].abs() < 1e-8 && w[6].abs() < 1e-8, "{w:?}");
    assert!(ee[0].curvature[5].abs() < 1e-8, "{:?}", ee[0].curvature);
    // Mirror: a symmetric cell's chain has the same end effects at both ends.
    assert!((w[0] / w[11] - 1.0).abs() < 1e-6, "{} {}", w[0], w[11]);
}

/// A uniform chain's sag under its weight over the cantilever's `qℓ⁴/(8B_eff)`: `1 + c/N²`
/// (the cells' shear compliance), `c` the same from N = 4, 8 and 16 (𝒢 ∝ N⁻⁴ keeps the
/// deflection small and linear).
#[test]
fn a_sagging_chain_tends_to_the_cantilever() {
    let cell = Cell::symmetric(0.5, 1e-4, FRAC_PI_4).unwrap();
    let p = cell.pressure_from_hat(0.1);
    let rho_g = cell.mean_stretching_modulus() / cell.mean_length().powi(2);
    let c: Vec<f64> = [4usize, 8, 16]
        .iter()
        .map(|&n| {
            let g = Gravity {
                acceleration: 1.0,
                content_density: rho_g * 1e-6 * (4.0 / n as f64).powi(4),
                wall_density: 0.0,
            };
            let s = cantilever_sag(&cell, n, SharedWalls::Double, p, g, &opts()).unwrap();
            assert!(s.sag > 0.0 && s.sag < 1e-3, "sag {}", s.sag);
            (s.sag / s.beam - 1.0) * (n * n) as f64
        })
        .collect();
    eprintln!("c(N = 4, 8, 16) = {c:?}");
    // Measured: c = 4.007901, 4.007881, 4.007876 (the Timoshenko shear term is exactly ∝ ℓ²;
    // the clamped wall 0's stretch by its top end's tension under the weight, docs/model.md
    // §8.1, adds a term that falls faster with N).
    assert!((c[0] / c[2] - 1.0).abs() < 1e-5, "{c:?}");
    assert!(c[2] > 0.0);
}
