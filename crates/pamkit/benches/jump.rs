//! Simulated jumps per second: the default scenario of the built-in robot (Coulomb feet, and
//! pinned), and the cost of one evaluation of the robot's dynamics (actuation + constrained
//! rigid bodies).

use criterion::{Criterion, criterion_group, criterion_main};
use pamkit::actuation::Switching;
use pamkit::model::{Robot, RobotWorkspace, robot_derivative};
use pamkit::sim::{Friction, Scenario, SimWorkspace, prepare, simulate};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let robot = Robot::jumping_robot().expect("built-in robot");
    let joints: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
    let scenario = Scenario::default_jump(&joints);
    let job = prepare(&robot, &scenario).expect("default scenario");
    let mut sw = SimWorkspace::new(&job.robot);
    c.bench_function("jump_default_scenario", |b| {
        b.iter(|| simulate(black_box(&job), &mut sw, false).expect("jump"))
    });
    // The same jump with the thesis' pinned feet (no friction cone, no slip events).
    let mut pinned = scenario.clone();
    pinned.friction = Friction::Pinned;
    let pinned_job = prepare(&robot, &pinned).expect("pinned scenario");
    c.bench_function("jump_default_scenario_pinned", |b| {
        b.iter(|| simulate(black_box(&pinned_job), &mut sw, false).expect("jump"))
    });
    let mut rw = RobotWorkspace::new(&job.robot);
    let mut dy = vec![0.0; job.y0.len()];
    let mut y = job.y0.clone();
    let l = rw.layout;
    for i in 0..l.na {
        y[l.muscles() + i] *= 3.0;
    }
    c.bench_function("robot_derivative_double_support", |b| {
        b.iter(|| {
            robot_derivative(
                &job.robot,
                &mut rw,
                0.05,
                Switching::Hard,
                black_box(&y),
                &[0, 1],
                &[],
                &mut dy,
            )
        })
    });
    c.bench_function("robot_derivative_flight", |b| {
        b.iter(|| {
            robot_derivative(
                &job.robot,
                &mut rw,
                0.05,
                Switching::Hard,
                black_box(&y),
                &[],
                &[],
                &mut dy,
            )
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
