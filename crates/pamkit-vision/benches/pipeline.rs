//! Speed of issue 17's full pipeline on a 1 s jump filmed at 240 fps: the true robot's jump and
//! pressure log, 241 rendered frames, marker tracking, marker kinematics (both passes of the
//! projection model), identification of three parameters and the fitted model's simulation.
//! Each stage's share is printed from one run before criterion's samples.

use criterion::{Criterion, criterion_group, criterion_main};
use pamkit_vision::synth_pipeline::{PipelineSettings, run_pipeline};
use std::hint::black_box;
use std::time::Duration;

fn bench(c: &mut Criterion) {
    let s = PipelineSettings::default();
    let r = run_pipeline(&s).expect("the pipeline runs");
    let total: Duration = r.stages.iter().map(|(_, t)| *t).sum();
    eprintln!(
        "{} frames, {} tracked positions; jump height true {:.4} m, video {:.4} m, fitted model {:.4} m (model before the fit {:.4} m)",
        r.frames, r.tracked, r.true_height_m, r.video_height_m, r.fitted_height_m, r.model_height_m
    );
    for (name, t) in &r.stages {
        eprintln!(
            "  {name:<45} {:>7.2} s ({:>4.1} %)",
            t.as_secs_f64(),
            100.0 * t.as_secs_f64() / total.as_secs_f64()
        );
    }
    let mut g = c.benchmark_group("pipeline");
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(1));
    g.bench_function("one_second_jump_240_fps", |b| {
        b.iter(|| black_box(run_pipeline(&s).expect("the pipeline runs").fitted_height_m))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
