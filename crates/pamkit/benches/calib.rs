//! Speed of calibration and estimation: a degree-(3, 3) surface fit to a blocked-force test
//! of 3,000 points (thesis §3.1.4), and the arm estimator over a 10-minute, 100 Hz log.

use criterion::{Criterion, criterion_group, criterion_main};
use pamkit::calib::arm::Arm2Dof;
use pamkit::calib::calibration::MuscleCalibration;
use pamkit::calib::estimate::{ArmLog, EstimateOptions, estimate_arm};
use pamkit::calib::fit::fit_surface;
use pamkit::calib::polynomial::{Polynomial2, Terms};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let (mut x, mut y, mut z) = (vec![], vec![], vec![]);
    for i in 0..3000 {
        let (u, v) = ((i % 50) as f64 / 50.0 * 3.0, (i / 50) as f64 / 60.0 * 3.0);
        x.push(u);
        y.push(v);
        z.push((u * 0.7).exp() - v * v + 0.01 * (i as f64).sin());
    }
    let terms = Terms::per_dimension(3, 3);
    c.bench_function("fit_surface_3000_points_10_terms", |b| {
        b.iter(|| fit_surface(black_box(&x), black_box(&y), black_box(&z), &terms).unwrap())
    });

    let arm = Arm2Dof::thesis();
    let n = 60_000;
    let cal = |name: &str| MuscleCalibration {
        name: name.into(),
        contraction: Polynomial2 {
            terms: Terms::per_dimension(3, 3)
                .0
                .iter()
                .map(|&(i, j)| (i, j, 1e-3 / (1 + i + j) as f64))
                .collect(),
        },
        force: Polynomial2 {
            terms: Terms::per_dimension(3, 3)
                .0
                .iter()
                .map(|&(i, j)| (i, j, 10.0 / (1 + i + j) as f64))
                .collect(),
        },
    };
    let cals: Vec<MuscleCalibration> = ["m1", "m2", "m3", "m4"].iter().map(|n| cal(n)).collect();
    let wave = |k: usize, s: f64| {
        (0..n)
            .map(|i| 1.5 + 0.5 * (i as f64 * 1e-3 * s + k as f64).sin())
            .collect()
    };
    let log = ArmLog {
        time: (0..n).map(|i| i as f64 * 0.01).collect(),
        trial: vec![1.0; n],
        point: None,
        voltages: std::array::from_fn(|k| [wave(k, 1.0), wave(k, 2.0)]),
        encoders: Some([wave(5, 1.0), wave(6, 1.0)]),
        force: Some([wave(7, 3.0), wave(8, 3.0)]),
    };
    let opt = EstimateOptions::default();
    c.bench_function("estimate_arm_60000_samples", |b| {
        b.iter(|| estimate_arm(&arm, &cals, black_box(&log), &opt).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
