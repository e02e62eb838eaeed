//! Time to plan one jump target from initialization to convergence (thesis §5.2): the
//! default-valve simulation, the trajectory graph (12 steps per phase), the feasible-path
//! Gauss–Newton iterations and the hard-valve verification, for a low and a high target.

use criterion::{Criterion, criterion_group, criterion_main};
use pamkit::model::Robot;
use pamkit::plan::jump::assemble::PlanSettings;
use pamkit::plan::jump::solve::{plan_jump, planner_lm};
use pamkit::sim::{Scenario, prepare};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let robot = Robot::jumping_robot().expect("built-in robot");
    let joints: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.joint.as_str()).collect();
    let job = prepare(&robot, &Scenario::default_jump(&joints)).expect("default scenario");
    for target in [0.10, 0.14] {
        let settings = PlanSettings {
            target_height: target,
            ..PlanSettings::default()
        };
        let plan = plan_jump(&job, &settings, planner_lm(40)).expect("plan");
        println!(
            "target {target} m: simulated {:.4} m, {} variables, {} factors, {} solves, {} LM iterations",
            plan.simulated_height, plan.size.0, plan.size.1, plan.solves, plan.report.iterations
        );
        c.bench_function(&format!("plan_jump_{:.0}cm", target * 100.0), |b| {
            b.iter(|| plan_jump(black_box(&job), &settings, planner_lm(40)).expect("plan"))
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = bench
}
criterion_main!(benches);
