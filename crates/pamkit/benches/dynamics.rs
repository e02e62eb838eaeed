//! Speed of the rigid-body core on the built-in jumping robot (5 links, nv = 10).

use criterion::{Criterion, criterion_group, criterion_main};
use pamkit::multibody::*;
use pamkit::robots::jumping;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let model = jumping::model().expect("built-in robot");
    let mut ws = Workspace::new(&model);
    let config = jumping::crouch(&model, &mut ws, 1.0).expect("crouch");
    let feet = jumping::feet(&model).expect("feet");
    let v: Vec<f64> = (0..model.nv).map(|k| 0.1 * k as f64 - 0.3).collect();
    let a: Vec<f64> = (0..model.nv).map(|k| 0.2 * k as f64 - 1.0).collect();
    let tau: Vec<f64> = (0..model.nv).map(|k| if k < 6 { 0.0 } else { 1.5 }).collect();

    c.bench_function("rnea", |b| {
        b.iter(|| {
            rnea(&model, &mut ws, black_box(&config), black_box(&v), black_box(&a), None);
        })
    });
    c.bench_function("mass_matrix_crba", |b| {
        b.iter(|| {
            mass_matrix(&model, &mut ws, black_box(&config));
        })
    });
    c.bench_function("forward_dynamics_free", |b| {
        b.iter(|| {
            forward_dynamics(&model, &mut ws, black_box(&config), black_box(&v), black_box(&tau)).ok();
        })
    });
    c.bench_function("forward_dynamics_both_feet_pinned", |b| {
        b.iter(|| {
            constrained_forward_dynamics(
                &model,
                &mut ws,
                black_box(&config),
                black_box(&v),
                black_box(&tau),
                &feet,
            )
            .ok();
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
