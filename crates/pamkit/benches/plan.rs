//! Time to plan one jump target from initialization to convergence (thesis §5.2), with the
//! default settings (Hermite–Simpson, 10 intervals per phase on a refined mesh, eight valve
//! times): the warm start, the seed simulations, the projections and steps of the
//! goal-constrained graph and the hard-valve verification — for the thesis' targets and an
//! eight-point grid from 0.1 m to 95 % of the jump with every valve open over the horizon —
//! the countermovement to 0.35 m, its sink search included, and a 0.30 m jump of the robot
//! with bi-articular muscles (`models/jumping_biarticular.toml`, twelve valve times) and its
//! 0.20 m forward jump, and
//! forward jumps of 0.10, 0.20 and 0.30 m of torso travel (30 intervals per phase, planned to
//! the first touchdown), and a 0.15 m jump whose valves inflate, vent and inflate again
//! (`models/reinflate_plan.toml`'s windows, 24 valve times), and with those windows a 0.20 m
//! forward jump and a 0.35 m countermovement; the robot with stops at the straight pose
//! (`models/jumping_stops.toml`): its 0.20 m jump, and the land goal of a 0.15 m jump at rest
//! by 1.5 s (`pamkit plan --goal land`, a swarm of 2560 simulated runs).

use criterion::{Criterion, criterion_group, criterion_main};
use pamkit::design::landing::{LandGoal, LandSearch, plan_landing};
use pamkit::model::Robot;
use pamkit::plan::jump::assemble::PlanSettings;
use pamkit::plan::jump::maneuver::{Maneuver, with_maneuver};
use pamkit::plan::jump::solve::{plan_jump, planner_lm, simulate_windows};
use pamkit::pneumatics::{ValveAction, ValveSchedule};
use pamkit::sim::{PreparedJump, Scenario, prepare};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let robot = Robot::jumping_robot().expect("built-in robot");
    let joints: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
    let job = prepare(&robot, &Scenario::default_jump(&joints)).expect("default scenario");
    let defaults = PlanSettings::default();
    let open = simulate_windows(&job, &vec![(0.0, defaults.horizon); joints.len()])
        .expect("valves open over the horizon")
        .jump_height;
    let mut targets: Vec<(&str, f64)> = vec![("thesis", 0.10), ("thesis", 0.15), ("thesis", 0.20)];
    targets.extend((0..8).map(|i| ("grid", 0.1 + (0.95 * open - 0.1) * f64::from(i) / 7.0)));
    let mut group = c.benchmark_group("plan_jump");
    group.sample_size(10);
    for (kind, target) in targets {
        let settings = PlanSettings {
            target_height: target,
            ..defaults.clone()
        };
        let plan = plan_jump(&job, &settings, planner_lm(40)).expect("plan");
        println!(
            "target {target:.4} m: graph {:.4} m, simulated {:.4} m, {} variables, {} factors, {} solves, {} LM iterations",
            plan.planned_height, plan.simulated_height, plan.size.0, plan.size.1, plan.solves, plan.report.iterations
        );
        group.bench_function(format!("{kind}_{:.2}cm", target * 100.0), |b| {
            b.iter(|| plan_jump(black_box(&job), &settings, planner_lm(40)).expect("plan"))
        });
    }
    let asked = PlanSettings {
        target_height: 0.35,
        ..defaults
    };
    let countermovement = |job: &PreparedJump| -> f64 {
        let (settings, _) = with_maneuver(job, &asked, Maneuver::Countermovement).expect("sink");
        plan_jump(job, &settings, planner_lm(40))
            .expect("plan")
            .simulated_height
    };
    println!("countermovement 0.35 m: simulated {:.4} m", countermovement(&job));
    group.bench_function("countermovement_35.00cm", |b| {
        b.iter(|| countermovement(black_box(&job)))
    });
    let bi = Robot::jumping_biarticular().expect("bi-articular robot");
    let names: Vec<&str> = bi.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
    let bi_job = prepare(&bi, &Scenario::default_jump(&names)).expect("default scenario");
    let bi_settings = PlanSettings {
        target_height: 0.30,
        ..asked.clone()
    };
    let plan = plan_jump(&bi_job, &bi_settings, planner_lm(40)).expect("plan");
    println!(
        "bi-articular 0.30 m: graph {:.4} m, simulated {:.4} m, {} variables",
        plan.planned_height, plan.simulated_height, plan.size.0
    );
    group.bench_function("biarticular_30.00cm", |b| {
        b.iter(|| plan_jump(black_box(&bi_job), &bi_settings, planner_lm(40)).expect("plan"))
    });
    let bi_forward = PlanSettings {
        travel: Some(0.2),
        steps_per_phase: pamkit::plan::jump::forward::INTERVALS,
        mesh_passes: pamkit::plan::jump::forward::MESH_PASSES,
        ..PlanSettings::default()
    };
    let plan = plan_jump(&bi_job, &bi_forward, planner_lm(40)).expect("plan");
    let t = plan.travel.expect("a forward plan's travel");
    println!(
        "bi-articular forward 0.20 m: graph {:.4} m, simulated {:.4} m, {} solves",
        t.planned,
        t.simulated.unwrap_or(f64::NAN),
        plan.solves
    );
    group.bench_function("biarticular_forward_20.00cm", |b| {
        b.iter(|| plan_jump(black_box(&bi_job), &bi_forward, planner_lm(40)).expect("plan"))
    });
    for travel in [0.1, 0.2, 0.3] {
        let settings = PlanSettings {
            travel: Some(travel),
            steps_per_phase: pamkit::plan::jump::forward::INTERVALS,
            mesh_passes: pamkit::plan::jump::forward::MESH_PASSES,
            ..PlanSettings::default()
        };
        let plan = plan_jump(&job, &settings, planner_lm(40)).expect("plan");
        let t = plan.travel.expect("a forward plan's travel");
        println!(
            "forward {travel:.2} m: graph {:.4} m, simulated {:.4} m, {} variables, {} solves",
            t.planned,
            t.simulated.unwrap_or(f64::NAN),
            plan.size.0,
            plan.solves
        );
        group.bench_function(format!("forward_{:.2}cm", travel * 100.0), |b| {
            b.iter(|| plan_jump(black_box(&job), &settings, planner_lm(40)).expect("plan"))
        });
    }
    let mut windowed = job.clone();
    let events = [
        (0.0, ValveAction::Inflate),
        (0.04, ValveAction::Seal),
        (0.05, ValveAction::Vent),
        (0.07, ValveAction::Seal),
        (0.08, ValveAction::Inflate),
        (0.14, ValveAction::Seal),
    ];
    for a in &mut windowed.robot.actuation.actuators {
        a.valve = ValveSchedule::from_pairs(&events).expect("schedule");
    }
    for target in [0.15, 0.30] {
        let settings = PlanSettings {
            target_height: target,
            ..PlanSettings::default()
        };
        let plan = plan_jump(&windowed, &settings, planner_lm(40)).expect("plan");
        println!(
            "inflate, vent, inflate {target:.2} m: graph {:.4} m, simulated {:.4} m, {} valve times, {} variables, {} solves",
            plan.planned_height,
            plan.simulated_height,
            2 * plan.windows.len(),
            plan.size.0,
            plan.solves
        );
        group.bench_function(format!("reinflate_{:.2}cm", target * 100.0), |b| {
            b.iter(|| plan_jump(black_box(&windowed), &settings, planner_lm(40)).expect("plan"))
        });
    }
    let forward = PlanSettings {
        travel: Some(0.2),
        steps_per_phase: pamkit::plan::jump::forward::INTERVALS,
        mesh_passes: pamkit::plan::jump::forward::MESH_PASSES,
        ..PlanSettings::default()
    };
    let plan = plan_jump(&windowed, &forward, planner_lm(40)).expect("plan");
    let t = plan.travel.expect("a forward plan's travel");
    println!(
        "inflate, vent, inflate forward 0.20 m: graph {:.4} m, simulated {:.4} m, {} solves",
        t.planned,
        t.simulated.unwrap_or(f64::NAN),
        plan.solves
    );
    group.bench_function("reinflate_forward_20.00cm", |b| {
        b.iter(|| plan_jump(black_box(&windowed), &forward, planner_lm(40)).expect("plan"))
    });
    println!(
        "inflate, vent, inflate countermovement 0.35 m: simulated {:.4} m",
        countermovement(&windowed)
    );
    group.bench_function("reinflate_countermovement_35.00cm", |b| {
        b.iter(|| countermovement(black_box(&windowed)))
    });
    let stops = Robot::jumping_stops().expect("built-in stopped robot");
    let stopped = prepare(&stops, &Scenario::default_jump(&joints)).expect("default scenario");
    let twenty = PlanSettings {
        target_height: 0.2,
        ..PlanSettings::default()
    };
    let plan = plan_jump(&stopped, &twenty, planner_lm(40)).expect("plan");
    println!(
        "stops 0.20 m: graph {:.4} m, simulated {:.4} m, {} solves, landing {:?}",
        plan.planned_height,
        plan.simulated_height,
        plan.solves,
        plan.landing.landing()
    );
    group.bench_function("stops_20.00cm", |b| {
        b.iter(|| plan_jump(black_box(&stopped), &twenty, planner_lm(40)).expect("plan"))
    });
    let goal = LandGoal::new(0.15, 1.5);
    let land = || plan_landing(&stopped, &goal, &LandSearch::default(), |_| true).expect("land search");
    let found = land();
    println!(
        "stops land 0.15 m by 1.5 s: met {}, jump {:.4} m, at rest at {:.3} s",
        found.met, found.result.jump_height, found.result.end_time
    );
    group.bench_function("stops_land_15.00cm", |b| b.iter(|| black_box(land())));
    let double = LandGoal::double(0.15, 0.10, 3.0);
    let twice = || plan_landing(&stopped, &double, &LandSearch::default(), |_| true).expect("double-jump search");
    let found = twice();
    let heights: Vec<String> = found
        .result
        .flights
        .iter()
        .map(|f| format!("{:.4} m", f.apex_height))
        .collect();
    println!(
        "stops double jump 0.15 then 0.10 m by 3 s: met {}, flights {}, at rest at {:.3} s, {} runs",
        found.met,
        heights.join(", "),
        found.result.end_time,
        found.evaluations
    );
    group.bench_function("stops_double_15_10cm", |b| b.iter(|| black_box(twice())));
    let ahead = LandGoal::forward(0.2, None, 1.5);
    let forward = || plan_landing(&stopped, &ahead, &LandSearch::default(), |_| true).expect("forward land search");
    let found = forward();
    println!(
        "stops forward 0.20 m landing by 1.5 s: met {}, travel {:.4} m, at rest at {:.3} s, {} runs",
        found.met,
        found.result.flights[0].travel.map_or(f64::NAN, |t| t[0]),
        found.result.end_time,
        found.evaluations
    );
    group.bench_function("stops_forward_land_20cm", |b| b.iter(|| black_box(forward())));
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
