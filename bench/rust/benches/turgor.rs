//! Criterion benchmarks (i)–(vi) of the performance issue. `bench/run` runs them with the
//! scipy peer and prints one table.
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use std::hint::black_box;
use turgor_bench::*;
use turgor_bvp::collocation::{jacobian, residual, system_size, Workspace};

fn benches(c: &mut Criterion) {
    // Each case at the default settings (claimed error ≤ 1e-9) and at the peer-matched ones
    // (claimed error ≤ 3e-7).
    for (suffix, opts) in [("", default_options()), ("_matched", matched_options())] {
        let (model, start) = step_start(&opts);
        c.bench_function(&format!("i_continuation_step{suffix}"), |b| {
            b.iter(|| black_box(one_step(&model, &start, opts.tol)))
        });
        c.bench_function(&format!("ii_solve_flaccid_to_0.1{suffix}"), |b| {
            b.iter(|| black_box(solve_to(0.1, 1e-4, &opts)))
        });
        c.bench_function(&format!("iii_fig3_sweep{suffix}"), |b| b.iter(|| black_box(fig3_sweep(&opts))));
        c.bench_function(&format!("iv_stiff_B1e-7_P0.5{suffix}"), |b| {
            b.iter(|| black_box(solve_to(0.5, 1e-7, &opts)))
        });
    }
    let mut g = c.benchmark_group("v_newton_step");
    for nodes in [100usize, 200, 400, 800, 1600, 3200] {
        let (m, sol) = newton_case(nodes);
        g.bench_with_input(BenchmarkId::from_parameter(nodes), &nodes, |b, _| {
            let mut ws = Workspace::default();
            let mut res = vec![0.0; system_size(&m, sol.nodes())];
            b.iter(|| {
                residual(&m, &sol.x, &sol.y, &sol.p, &mut ws, &mut res);
                let lu = jacobian(&m, &sol.x, &sol.y, &sol.p, &mut ws).factor().unwrap();
                let mut d = res.clone();
                lu.solve_in_place(&mut d);
                black_box(d)
            })
        });
    }
    g.finish();
    let mut g = c.benchmark_group("vi_parallel_sweeps");
    for threads in [1usize, 2] {
        g.bench_with_input(BenchmarkId::from_parameter(threads), &threads, |b, &t| b.iter(|| black_box(parallel_sweeps(t))));
    }
    g.finish();
}

criterion_group! {
    name = group;
    config = Criterion::default().sample_size(10).warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(3));
    targets = benches
}
criterion_main!(group);
