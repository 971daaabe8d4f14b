//! What the 6th-order scheme buys on the cell: on the same meshes (the 4th-order solver's
//! adapted meshes at several `tol`), the error in the half cell's parameters `ŵ`, `t̂` of the
//! 4th-order Lobatto IIIA solution and of the MIRK6 solution (`turgor_bvp::mirk6`, Newton
//! from the 4th-order one), against a tight solve; and the cost of a Newton step of each.
//! States: (ii) 𝒜 = 0.5, ℬ = 1e-4, Θ = π/4, 𝒫 = 0.1; (iv) ℬ = 1e-7, 𝒫 = 0.5; Fig. 3's 𝒫 = 1.
//!
//! ```text
//! cargo run --release --example order6
//! ```
use std::f64::consts::FRAC_PI_4;
use std::time::Instant;
use turgor::symmetric::HalfCellModel;
use turgor::{solve, Cell, Load, SolveOptions};
use turgor_bvp::collocation::{jacobian, residual, system_size, Workspace};
use turgor_bvp::{mirk6, Solution, SolverOptions};

/// Best time of `f` over 100 calls, in seconds.
fn time<T>(mut f: impl FnMut() -> T) -> f64 {
    (0..100)
        .map(|_| {
            let t = Instant::now();
            std::hint::black_box(f());
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

/// The half-cell model of a symmetric cell at `pressure`, and its reference solution.
fn reference(cell: &Cell, pressure: f64) -> (HalfCellModel, Solution) {
    let tight = SolveOptions {
        tol: 1e-9,
        error_tol: 1e-13,
        max_nodes: 100_000,
        ..SolveOptions::default()
    };
    let eq = solve(cell, &Load { pressure, moment: 0.0 }, &tight).expect("solve");
    let full = eq.solution();
    let half = HalfCellModel::new(*eq.model());
    let y: Vec<f64> = (0..full.nodes()).flat_map(|i| full.node(i)[..4].to_vec()).collect();
    let sol = Solution::guess(full.x.clone(), y, vec![full.p[0], full.p[2]], 4).expect("guess");
    (half, sol)
}

fn study(label: &str, bending: f64, pressure: f64) {
    let cell = Cell::symmetric(0.5, bending, FRAC_PI_4).expect("cell");
    let (half, reference) = reference(&cell, pressure);
    let (w_ref, t_ref) = (reference.p[0], reference.p[1]);
    println!("\n{label}: ℬ = {bending:e}, 𝒫 = {pressure} (reference {} nodes)", reference.nodes());
    println!(
        "{:>7} {:>6} {:>10} {:>10} {:>10} {:>10} {:>8} {:>8}",
        "tol", "nodes", "4th: ŵ", "t̂", "6th: ŵ", "t̂", "step4 µs", "step6 µs"
    );
    for tol in [1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7] {
        // The 4th-order adapted mesh at `tol`, from ~21 nodes of the reference mesh (graded
        // like it: a uniform start misses the boundary layers of stiff walls).
        let stride = (reference.nodes() - 1).div_ceil(20);
        let mut x: Vec<f64> = reference.x.iter().step_by(stride).copied().collect();
        if x.last() != reference.x.last() {
            x.push(1.0);
        }
        let opts = SolverOptions { tol, ..Default::default() };
        let sol4 = turgor_bvp::solve(&half, reference.resample(x), &opts).expect("4th order");
        let (sol6, _) = mirk6::solve_fixed_mesh_linearized(&half, sol4.clone(), &opts).expect("6th order");
        let err = |s: &Solution| ((s.p[0] / w_ref - 1.0).abs(), (s.p[1] / t_ref - 1.0).abs());
        let (e4, e6) = (err(&sol4), err(&sol6));
        let size = system_size(&half, sol4.nodes());
        let step4 = time(|| {
            let mut ws = Workspace::default();
            let mut r = vec![0.0; size];
            residual(&half, &sol4.x, &sol4.y, &sol4.p, &mut ws, &mut r);
            let lu = jacobian(&half, &sol4.x, &sol4.y, &sol4.p, &mut ws).factor().expect("factor");
            lu.solve_in_place(&mut r);
            r[0]
        });
        let step6 = time(|| {
            let mut ws = mirk6::Workspace::default();
            let mut r = vec![0.0; size];
            mirk6::residual(&half, &sol4.x, &sol4.y, &sol4.p, &mut ws, &mut r);
            let lu = mirk6::jacobian(&half, &sol4.x, &sol4.y, &sol4.p, &mut ws).factor().expect("factor");
            lu.solve_in_place(&mut r);
            r[0]
        });
        println!(
            "{tol:>7.0e} {:>6} {:>10.2e} {:>10.2e} {:>10.2e} {:>10.2e} {:>8.1} {:>8.1}",
            sol4.nodes(),
            e4.0,
            e4.1,
            e6.0,
            e6.1,
            step4 * 1e6,
            step6 * 1e6
        );
    }
}

fn main() {
    study("state (ii)", 1e-4, 0.1);
    study("state (iv)", 1e-7, 0.5);
    study("Fig. 3, 𝒫 = 1", 1e-4, 1.0);
}
