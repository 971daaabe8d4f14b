//! A chain's trace through folds in its end couple (`turgor::chain::trace_couple`).

use std::f64::consts::FRAC_PI_2;
use turgor::chain::{trace_couple, Chain, ChainLoad, ChainTrace, SharedWalls};
use turgor::folds::{fold_moment, FoldKind, TraceOptions, Vary};
use turgor::{Cell, Natural, SolveOptions, Variant};

fn opts(tol: f64) -> SolveOptions {
    SolveOptions {
        tol,
        variant: Variant::consistent(Natural::Flaccid),
        ..SolveOptions::default()
    }
}

/// The flat-walled default cell (𝒜 = ½, ℬ = 1e-4, Θ = π/2): at 𝒫 = 1e-6 a surface wall
/// buckles under the couple before the walls meet.
fn cell() -> Cell {
    Cell::symmetric(0.5, 1e-4, FRAC_PI_2).unwrap()
}

fn trace_options(solve: SolveOptions, max_folds: usize) -> TraceOptions {
    TraceOptions {
        vary: Vary::Moment,
        direction: 1.0,
        range: (-1.0, 1.0),
        max_points: 400,
        max_folds: Some(max_folds),
        solve,
    }
}

fn chain_trace(n: usize, shared: SharedWalls, p_hat: f64, solve: SolveOptions) -> ChainTrace {
    let cell = cell();
    let chain = Chain::uniform(&cell, n, shared, Natural::Flaccid).unwrap();
    let load = ChainLoad::uniform(n, cell.pressure_from_hat(p_hat));
    let t = std::time::Instant::now();
    let tr = trace_couple(&chain, &load, &trace_options(solve, 1), |_, _| Ok(())).unwrap();
    eprintln!(
        "N = {n} {shared}: {} points, folds {:?}, stop {:?} in {:?}",
        tr.points.len(),
        tr.folds.iter().map(|f| f.couple_hat).collect::<Vec<_>>(),
        tr.stop,
        t.elapsed()
    );
    tr
}

/// Every point's count: 0 up to the fold (the fold itself counts the smaller side); past a
/// maximum of the couple 1 for a single cell, and not given for longer chains (several
/// directions may go unstable together there), with a note saying so.
fn assert_stability(tr: &ChainTrace, cells: usize) {
    let fold = &tr.folds[0];
    assert_eq!(fold.kind, FoldKind::Maximum);
    for (i, p) in tr.points.iter().enumerate() {
        let expected = match (i > fold.point, cells) {
            (false, _) => Some(0),
            (true, 1) => Some(1),
            (true, _) => None,
        };
        assert_eq!(
            p.unstable_directions, expected,
            "point {i} at μ̂ {}",
            p.couple_hat
        );
    }
    assert_eq!(
        tr.stability_note.is_some(),
        cells > 1,
        "{:?}",
        tr.stability_note
    );
    assert!(tr.points.len() > fold.point + 1, "a point past the fold");
}

#[test]
fn one_cell_chain_folds_at_the_cells_fold_moment() {
    let solve = opts(1e-8);
    let tr = chain_trace(1, SharedWalls::Double, 1e-6, solve);
    assert!(tr.complete, "{}", tr.stop);
    assert_eq!(tr.folds.len(), 1);
    assert_stability(&tr, 1);
    let cell = cell();
    let fm = fold_moment(&cell, cell.pressure_from_hat(1e-6), &solve).unwrap();
    let mu = fm.moment_hat.unwrap();
    let d = tr.folds[0].couple_hat - mu;
    eprintln!(
        "N = 1 couple fold {} vs the cell's fold moment {mu} ({d:e})",
        tr.folds[0].couple_hat
    );
    assert!(d.abs() < 1e-8, "{d:e}");
    let eq = &tr.points[tr.folds[0].point].equilibrium;
    assert!(eq.error_estimate < 1e-8, "{:e}", eq.error_estimate);
}

#[test]
fn chains_fold_and_lose_stability_there() {
    for shared in [SharedWalls::Double, SharedWalls::Single] {
        let tr = chain_trace(2, shared, 1e-6, opts(1e-6));
        assert!(tr.complete, "{}", tr.stop);
        assert_eq!(tr.folds.len(), 1);
        assert_stability(&tr, 2);
        // The rotation grows along the branch up to the fold and beyond.
        let f = tr.folds[0].point;
        assert!(tr.points[f].equilibrium.rotation > tr.points[0].equilibrium.rotation);
        assert!(tr.points[f + 1].equilibrium.rotation > tr.points[f].equilibrium.rotation);
    }
}

/// Four cells, both kinds of shared walls: a fold of the couple, and the count 0 → 1.
#[test]
fn four_cell_chains_fold() {
    for shared in [SharedWalls::Double, SharedWalls::Single] {
        let tr = chain_trace(4, shared, 1e-6, opts(1e-6));
        assert!(tr.complete, "{}", tr.stop);
        assert_eq!(tr.folds.len(), 1);
        assert_stability(&tr, 4);
        let fold = &tr.points[tr.folds[0].point];
        // The outputs balance the load: the clamp's couple is the end couple.
        let eq = &fold.equilibrium;
        assert!((eq.reaction.couple_hat - fold.couple_hat).abs() < 1e-12);
        assert!(eq.error_estimate < 1e-6, "{:e}", eq.error_estimate);
    }
}

/// Two different cells (𝒫 = 1e-6 and 1e-5, fold moments 3.6129e-3 and 3.642e-3): the
/// chain folds at about the weaker cell's fold moment (measured 1.1e-8 above it: the shared
/// wall between different pressures couples the cells), a simple fold (the stronger cell
/// stays stable), count 0 → 1.
#[test]
fn a_chain_of_different_cells_folds_at_the_weakest_cells_fold() {
    let cell = cell();
    let chain = Chain::uniform(&cell, 2, SharedWalls::Double, Natural::Flaccid).unwrap();
    let p = [1e-6, 1e-5].map(|p| cell.pressure_from_hat(p));
    let load = ChainLoad {
        pressures: p.to_vec(),
        ..ChainLoad::default()
    };
    let solve = opts(1e-8);
    let tr = trace_couple(&chain, &load, &trace_options(solve, 1), |_, _| Ok(())).unwrap();
    assert!(tr.complete, "{}", tr.stop);
    assert_stability(&tr, 2);
    let weakest = p
        .iter()
        .map(|&p| fold_moment(&cell, p, &solve).unwrap().moment_hat.unwrap())
        .fold(f64::INFINITY, f64::min);
    let d = tr.folds[0].couple_hat - weakest;
    eprintln!(
        "fold {} vs the weaker cell's {weakest} ({d:e})",
        tr.folds[0].couple_hat
    );
    assert!(d.abs() < 1e-7, "{d:e}");
}
