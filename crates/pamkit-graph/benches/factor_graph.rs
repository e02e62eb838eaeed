//! Speed of the factor-graph core: Levenberg–Marquardt on a 1-D smoothing chain of 2000
//! scalars with 4000 factors (nonlinear measurements), and on a 200-pose SE(3) loop.

use criterion::{Criterion, criterion_group, criterion_main};
use pamkit_graph::problems::{pose_loop, smoothing_chain};
use pamkit_graph::{LmParams, LmSolver, optimize};
use std::hint::black_box;

/// Criterion benchmarks of LM on the smoothing chain and the pose loop.
fn bench(c: &mut Criterion) {
    let chain = smoothing_chain(2000, 1).expect("chain problem");
    let mut solver = LmSolver::new(&chain.graph, &chain.values, LmParams::default()).expect("solver");
    c.bench_function("lm_chain_2000_solve", |b| {
        b.iter(|| {
            let mut v = chain.values.clone();
            black_box(solver.solve(&chain.graph, &mut v).expect("solve"));
        })
    });
    let mut values = chain.values.clone();
    let report = solver.solve(&chain.graph, &mut values).expect("solve");
    eprintln!("smoothing chain, one warm solve:\n{report}");
    let sequential = LmParams {
        parallel_min_factors: usize::MAX,
        ..LmParams::default()
    };
    let mut seq_solver = LmSolver::new(&chain.graph, &chain.values, sequential).expect("solver");
    c.bench_function("lm_chain_2000_solve_sequential", |b| {
        b.iter(|| {
            let mut v = chain.values.clone();
            black_box(seq_solver.solve(&chain.graph, &mut v).expect("solve"));
        })
    });
    let mut values = chain.values.clone();
    let report = seq_solver.solve(&chain.graph, &mut values).expect("solve");
    eprintln!("smoothing chain, one warm sequential solve:\n{report}");
    c.bench_function("lm_chain_2000_build_and_solve", |b| {
        b.iter(|| {
            let mut v = chain.values.clone();
            black_box(optimize(&chain.graph, &mut v, LmParams::default()).expect("solve"));
        })
    });

    let ring = pose_loop(200, 1).expect("pose loop");
    let mut solver = LmSolver::new(&ring.graph, &ring.values, LmParams::default()).expect("solver");
    c.bench_function("lm_pose_loop_200_solve", |b| {
        b.iter(|| {
            let mut v = ring.values.clone();
            black_box(solver.solve(&ring.graph, &mut v).expect("solve"));
        })
    });
    let mut values = ring.values.clone();
    let report = solver.solve(&ring.graph, &mut values).expect("solve");
    eprintln!("pose loop, one warm solve:\n{report}");
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench
}
criterion_main!(benches);
