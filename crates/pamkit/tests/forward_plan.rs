//! The forward jump in the planner (issue 19): the torso's travel at the first touchdown as the
//! goal, planned through the flight to the touchdown guard and checked by simulation — with
//! the graph's pinned feet and with the scenario's Coulomb feet (μ = 0.9).

use pamkit::model::Robot;
use pamkit::plan::jump::assemble::{PlanSettings, is_left};
use pamkit::plan::jump::explain::miss_message;
use pamkit::plan::jump::forward::travel_of;
use pamkit::plan::jump::maneuver::{Maneuver, with_maneuver};
use pamkit::plan::jump::solve::{GOAL_TOLERANCE, job_with_windows, plan_jump, planner_lm};
use pamkit::sim::{EndCondition, Friction, PreparedJump, Scenario, SimWorkspace, prepare, simulate};

fn job() -> PreparedJump {
    let robot = Robot::jumping_robot().unwrap();
    let joints: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
    prepare(&robot, &Scenario::default_jump(&joints)).unwrap()
}

fn forward(travel: f64) -> PlanSettings {
    PlanSettings {
        travel: Some(travel),
        steps_per_phase: pamkit::plan::jump::forward::INTERVALS,
        mesh_passes: pamkit::plan::jump::forward::MESH_PASSES,
        ..PlanSettings::default()
    }
}

#[test]
fn a_forward_plan_travels_its_distance_in_the_graph_and_in_both_simulations() {
    let job = job();
    assert!(matches!(job.scenario.friction, Friction::Coulomb(mu) if mu == 0.9));
    for target in [0.2, -0.12] {
        let plan = plan_jump(&job, &forward(target), planner_lm(40)).unwrap();
        let t = plan.travel.expect("a forward plan reports its travel");
        assert_eq!(t.target, target);
        assert!(plan.dynamics_satisfied);
        assert!(
            (t.planned - target).abs() <= GOAL_TOLERANCE,
            "{target}: planned {}",
            t.planned
        );
        // The hard-valve run with the graph's pinned feet, to its touchdown.
        let pinned = t.simulated.expect("the verification touches down");
        assert!((pinned - target).abs() < 2e-3, "{target}: simulated {pinned}");
        assert!(plan.phases.last().unwrap().0.is_empty(), "the last phase is the flight");
        // The side that trails the direction of travel opens later: the left for +x.
        for (a, &(open, _)) in job.robot.actuation.actuators.iter().zip(&plan.windows) {
            let trails = is_left(&a.name) == Some(target > 0.0);
            let lead = plan
                .windows
                .iter()
                .zip(&job.robot.actuation.actuators)
                .filter(|(_, b)| is_left(&b.name) != is_left(&a.name))
                .map(|(w, _)| w.0)
                .fold(f64::INFINITY, f64::min);
            assert_eq!(open > lead, trails, "{}: {:?}", a.name, plan.windows);
        }
        // The schedule with the scenario's Coulomb feet: the travel within 2 cm (the issue's
        // forward jump), the feet sliding only the millimetre every jump of this robot slides
        // before liftoff (the `liftoff_slip` example).
        let mut coulomb = job_with_windows(&job, &plan.windows).unwrap();
        coulomb.scenario.end = EndCondition::Landing;
        let r = simulate(&coulomb, &mut SimWorkspace::new(&coulomb.robot), false).unwrap();
        let x = travel_of(&r).expect("the Coulomb run touches down");
        assert!((x - target).abs() < 0.02, "{target}: {x} m with Coulomb feet");
        let slid = r.largest_slide();
        assert!(slid < 3e-3, "{target}: slid {slid} m");
        // The plan's own check on the scenario's feet is that run.
        assert_eq!(travel_of(&plan.on_scenario_feet), Some(x));
        assert_eq!(plan.on_scenario_feet.jump_height, r.jump_height);
    }
}

#[test]
fn a_forward_jump_out_of_reach_fails_with_the_closest_travel() {
    let job = job();
    let plan = plan_jump(&job, &forward(2.0), planner_lm(40)).unwrap();
    let t = plan.travel.unwrap();
    let (closest, why) = plan.explanation.limiting_bound.clone().expect("2 m is out of reach");
    let simulated = t.simulated.unwrap();
    assert!(closest < 2.0 && closest >= simulated, "{closest} vs {simulated} m");
    assert!(why.contains("warm start's farthest"), "{why}");
    let message = miss_message(&plan, 0.01).expect("a miss");
    assert!(
        message.starts_with(&format!(
            "no plan reaches 2.000 m: the closest reachable travel is {closest:.3} m"
        )),
        "{message}"
    );
    // A hit has no message.
    let near = plan_jump(&job, &forward(0.2), planner_lm(40)).unwrap();
    assert_eq!(miss_message(&near, 0.01), None);
}

#[test]
fn a_forward_plan_with_a_height_goal_plans_the_flights_apex_too() {
    let job = job();
    let both = |travel: f64, height: f64| PlanSettings {
        travel_height: Some(height),
        ..forward(travel)
    };
    let plan = plan_jump(&job, &both(0.2, 0.15), planner_lm(40)).unwrap();
    let t = plan.travel.unwrap();
    assert!((t.planned - 0.2).abs() <= GOAL_TOLERANCE, "{}", t.planned);
    assert!(
        (plan.planned_height - 0.15).abs() <= GOAL_TOLERANCE,
        "{}",
        plan.planned_height
    );
    assert!((t.simulated.unwrap() - 0.2).abs() < 2e-3, "{:?}", t.simulated);
    assert!((plan.simulated_height - 0.15).abs() < 2e-3, "{}", plan.simulated_height);
    assert_eq!(plan.target_height, 0.15);
    assert_eq!(miss_message(&plan, 0.01), None);
    // The flight is split at its apex: two flight phases.
    let flights = plan.phases.iter().filter(|(held, _)| held.is_empty()).count();
    assert_eq!(flights, 2, "{:?}", plan.phases);
    // 0.5 m high is out of reach with the travel: the message names the height.
    let plan = plan_jump(&job, &both(0.2, 0.5), planner_lm(40)).unwrap();
    let message = miss_message(&plan, 0.01).expect("a miss");
    assert!(message.contains("0.500 m jump"), "{message}");
}

#[test]
fn a_goal_must_fit_its_maneuver() {
    let job = job();
    let e = with_maneuver(&job, &PlanSettings::default(), Maneuver::Forward).unwrap_err();
    assert!(e.to_string().contains("forward jump's goal is a distance"), "{e}");
    for m in [Maneuver::Squat, Maneuver::Countermovement] {
        let e = with_maneuver(&job, &forward(0.2), m).unwrap_err();
        assert!(e.to_string().contains("distance goal"), "{e}");
    }
    let (s, sink) = with_maneuver(&job, &forward(0.2), Maneuver::Forward).unwrap();
    assert_eq!((s.travel, sink), (Some(0.2), None));
}

#[test]
fn the_biarticular_robots_forward_plan_meets_its_travel_in_the_graph() {
    // Its 0.81 s flight to the touchdown needs the forward jump's 8 mesh passes: with 3 the
    // graph's travel stalls 2.6 mm off the target (two projections stop short of the dynamics).
    let robot = Robot::jumping_biarticular().unwrap();
    let names: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
    let job = prepare(&robot, &Scenario::default_jump(&names)).unwrap();
    let plan = plan_jump(&job, &forward(0.2), planner_lm(40)).unwrap();
    let t = plan.travel.expect("a forward plan reports its travel");
    assert!(plan.dynamics_satisfied);
    assert!((t.planned - 0.2).abs() <= GOAL_TOLERANCE, "planned {}", t.planned);
    let simulated = t.simulated.expect("touched down");
    assert!((simulated - 0.2).abs() < 2e-3, "simulated {simulated}");
}
