//! Speed of system identification: tendon stiffness, tube diameter and damping fitted to one
//! noise-free synthetic jump (every muscle's and the tank's pressure, every joint angle and the
//! torso height, 1 ms apart), from the built-in model.

use criterion::{Criterion, criterion_group, criterion_main};
use pamkit::compare::{Column as SeriesColumn, TimeSeries};
use pamkit::identify::{IdParameter, Jump, Settings, apply, identify};
use pamkit::model::{Robot, RobotWorkspace};
use pamkit::sim::outputs::{Column, trajectory_table};
use pamkit::sim::{Scenario, SimWorkspace, observe, prepare, simulate};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let robot = Robot::jumping_robot().expect("the built-in robot");
    let joints: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
    let base = prepare(&robot, &Scenario::default_jump(&joints)).expect("the default jump");
    let params = [
        IdParameter::TendonStiffness,
        IdParameter::TubeDiameter,
        IdParameter::Damping,
    ];
    let mut truth = base.clone();
    let start: Vec<f64> = params.iter().map(|p| p.get(&base)).collect();
    apply(
        &base,
        &mut truth,
        &params,
        &[start[0] * 1.2, start[1] * 0.95, start[2] * 1.5],
    )
    .expect("truth");
    let res = simulate(&truth, &mut SimWorkspace::new(&truth.robot), true).expect("simulates");
    let mut rw = RobotWorkspace::new(&truth.robot);
    let obs: Vec<_> = res
        .samples
        .iter()
        .map(|s| observe(&truth.robot, &mut rw, s, &truth.scenario).expect("observes"))
        .collect();
    let table = trajectory_table(&truth.robot, &obs);
    let mut time = Vec::new();
    let mut columns = Vec::new();
    for (name, col) in table {
        if let Column::Numbers(values) = col {
            if name == "time_s" {
                time = values;
            } else if name.ends_with("_pressure_kPa") || name.ends_with("_angle_rad") || name == "torso_z_m" {
                columns.push(SeriesColumn { name, values });
            }
        }
    }
    let jumps = [Jump {
        name: "synthetic".into(),
        job: base,
        measured: vec![TimeSeries::new("synthetic", time, columns).expect("a series")],
        pressure_filter: None,
    }];
    let settings = Settings::new(&params);
    let mut group = c.benchmark_group("identify");
    group.sample_size(10);
    group.bench_function("three_parameters_one_jump", |b| {
        b.iter(|| identify(black_box(&jumps), &settings, &mut |_, _| {}).expect("fits"))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
