//! Chain benchmarks (issue 16), single-threaded, best of a few runs of each case in one
//! process (ratios from one run; the machine is noisy):
//!
//! * `scaling`: a uniform 100-cell chain (double shared walls) at 𝒫 = 0.1 with its error
//!   estimate, and 1000 cells (the cost should stay linear in N), best of 3 each: started from
//!   its periodic cell (`solve_chain`, as a uniform chain is) and along the continuation from
//!   the flaccid chain (`ChainStart::Flaccid`, as any other chain is);
//! * `peer`: the cases `bench/chain/run` also gives to the scipy peer
//!   (`bench/peer/chain_peer.py`): the §V device (E = 0.8 MPa, single shared walls) at
//!   Δp = 8 kPa and the symmetric cell (𝒜 = 1/2, ℬ = 10⁻⁴, Θ = π/4, double shared walls) at
//!   𝒫 = 0.1, N = 2, 4, 6, each a whole solve from the flaccid chain.
//!
//! `cargo run --release --example chains -- scaling|peer [error_tol [tol]]` prints one JSON
//! object.
use std::time::Instant;
use turgor::chain::{
    solve_chain, solve_chain_from, Chain, ChainEquilibrium, ChainLoad, ChainStart, SharedWalls,
};
use turgor::{Cell, Natural, SolveOptions};

fn best<T>(runs: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut out = None;
    let mut t = f64::INFINITY;
    for _ in 0..runs {
        let start = Instant::now();
        let v = f();
        t = t.min(start.elapsed().as_secs_f64());
        out = Some(v);
    }
    (t, out.expect("at least one run"))
}

/// The outputs compared with the peer (its JSON keys).
fn summary(eq: &ChainEquilibrium) -> serde_json::Value {
    serde_json::json!({
        "rotation": eq.rotation,
        "mean_kappa_hat": eq.mean_kappa_hat,
        "area_hat": eq.area_hat,
        "tip_x_hat": eq.tip_x_hat,
        "tip_z_hat": eq.tip_z_hat,
        "w_hat": eq.cells.iter().map(|c| c.w_hat).collect::<Vec<_>>(),
        "kappa_hat": eq.cells.iter().map(|c| c.kappa_hat).collect::<Vec<_>>(),
        "cell_area_hat": eq.cells.iter().map(|c| c.area_hat).collect::<Vec<_>>(),
        "t_hat": eq.walls.iter().map(|w| w.t_hat).collect::<Vec<_>>(),
        "error_estimate": eq.error_estimate,
        "nodes": eq.nodes,
    })
}

fn main() {
    let mode = std::env::args().nth(1).unwrap_or_else(|| "peer".into());
    let error_tol: f64 = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1e-8);
    // The mesh tolerance (the default unless given): the peer runs are compared with turgor's
    // over both knobs.
    let tol: f64 = std::env::args()
        .nth(3)
        .and_then(|s| s.parse().ok())
        .unwrap_or(SolveOptions::default().tol);
    let opts = SolveOptions {
        error_tol,
        tol,
        ..SolveOptions::default()
    };
    let cell = Cell::symmetric(0.5, 1e-4, std::f64::consts::FRAC_PI_4).unwrap();
    let out = if mode == "scaling" {
        let uniform = |n: usize, runs: usize| {
            let chain = Chain::uniform(&cell, n, SharedWalls::Double, Natural::Flaccid).unwrap();
            let load = ChainLoad::uniform(n, 0.1);
            best(runs, || solve_chain(&chain, &load, &opts).unwrap())
        };
        let path = |n: usize, runs: usize| {
            let chain = Chain::uniform(&cell, n, SharedWalls::Double, Natural::Flaccid).unwrap();
            let load = ChainLoad::uniform(n, 0.1);
            best(runs, || {
                solve_chain_from(&chain, &load, &opts, ChainStart::Flaccid).unwrap()
            })
        };
        let (t100, e100) = uniform(100, 3);
        let (t1000, e1000) = uniform(1000, 3);
        let (p100, f100) = path(100, 3);
        let (p1000, f1000) = path(1000, 3);
        let entry = |t: f64, e: &ChainEquilibrium| serde_json::json!({"seconds": t, "nodes": e.nodes, "error_estimate": e.error_estimate});
        serde_json::json!({
            "error_tol": error_tol,
            "uniform_100": entry(t100, &e100),
            "uniform_1000": entry(t1000, &e1000),
            "ratio_1000_100": t1000 / t100,
            "path_100": entry(p100, &f100),
            "path_1000": entry(p1000, &f1000),
            "path_ratio_1000_100": p1000 / p100,
        })
    } else {
        let device = turgor::paper::actuator_cell(0.8e6);
        let mut cases = vec![];
        for (name, c, shared, p) in [
            ("device", &device, SharedWalls::Single, 8e3),
            ("symmetric", &cell, SharedWalls::Double, 0.1),
        ] {
            for n in [2usize, 4, 6] {
                let chain = Chain::uniform(c, n, shared, Natural::Flaccid).unwrap();
                let load = ChainLoad::uniform(n, p);
                let (t, e) = best(5, || solve_chain(&chain, &load, &opts).unwrap());
                cases.push(serde_json::json!({"case": name, "cells": n, "seconds": t, "state": summary(&e)}));
            }
        }
        serde_json::json!({"error_tol": error_tol, "tol": tol, "cases": cases})
    };
    println!("{out}");
}
