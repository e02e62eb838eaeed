//! Stops at the straight pose (`models/jumping_stops.toml`, issue 19's landing): the robot as
//! built swings its legs past straight and across each other in the air — the thesis' legs do
//! not (§5.1, the springs "prevent leg collisions mid-air") — and falls when it comes down;
//! with the stops its legs stay at straight, it lands upright and comes to rest on Coulomb feet,
//! and the planner's graph, which carries the stops too, still agrees with the simulator.

use pamkit::model::{Robot, RobotWorkspace};
use pamkit::plan::jump::assemble::PlanSettings;
use pamkit::plan::jump::solve::{GOAL_TOLERANCE, plan_jump, planner_lm};
use pamkit::pneumatics::ValveSchedule;
use pamkit::sim::{
    EndCondition, EndReason, JumpResult, LandingOutcome, PreparedJump, Scenario, SimWorkspace, observe, prepare,
    simulate,
};

/// The squat jump from the default crouch, every valve open 0–68 ms, run to rest (3 s) on the
/// scenario's Coulomb feet (μ = 0.9).
fn squat_to_rest(robot: &Robot) -> (PreparedJump, Scenario) {
    let joints: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
    let mut scenario = Scenario::default_jump(&joints);
    scenario.end = EndCondition::Rest;
    scenario.time_limit = 3.0;
    scenario.valves = joints
        .iter()
        .map(|j| (j.to_string(), ValveSchedule::window(0.0, 0.068).unwrap()))
        .collect();
    (prepare(robot, &scenario).unwrap(), scenario)
}

/// The run, and per actuator the farthest its joint swung past straight in the muscle's pulling
/// direction, rad (both the springs and the stops engage at straight).
fn run_and_overswing(robot: &Robot) -> (JumpResult, Vec<f64>) {
    let (job, scenario) = squat_to_rest(robot);
    let res = simulate(&job, &mut SimWorkspace::new(&job.robot), true).unwrap();
    let mut rw = RobotWorkspace::new(&job.robot);
    let mut past = vec![f64::NEG_INFINITY; job.robot.actuation.actuators.len()];
    for s in &res.samples {
        let o = observe(&job.robot, &mut rw, s, &scenario).unwrap();
        for (i, a) in job.robot.actuation.actuators.iter().enumerate() {
            past[i] = past[i].max(-a.stretch_sign * o.joints[job.robot.actuator_q[i]][0]);
        }
    }
    (res, past)
}

#[test]
fn the_robot_as_built_swings_its_legs_across_and_falls_and_with_stops_it_lands_upright() {
    let (built, swing) = run_and_overswing(&Robot::jumping_robot().unwrap());
    // Knees hyperextend and hips swing the legs past the vertical by more than 50° each: the
    // legs cross under the torso (59° and 67° on this machine).
    assert!(swing.iter().all(|&p| p > 50f64.to_radians()), "{swing:?}");
    assert_eq!(built.end, EndReason::Fell);
    assert_eq!(built.landing(), Some(LandingOutcome::Fallen));

    let (stopped, swing) = run_and_overswing(&Robot::jumping_stops().unwrap());
    // The compliant stops (100 N·m/rad) give a few degrees under the sealed muscles' pull.
    assert!(swing.iter().all(|&p| p > 0.0 && p < 5f64.to_radians()), "{swing:?}");
    // The jump, then at most a hop on the sealed muscles' stiff legs whose top stays below
    // standing height (one, at 1.26 s, on this machine).
    assert!(stopped.flights[0].apex_height > 0.15, "{:?}", stopped.flights);
    assert!(
        stopped.flights[1..].iter().all(|f| f.apex_height < 0.0),
        "{:?}",
        stopped.flights
    );
    assert_eq!(stopped.end, EndReason::Rest);
    assert_eq!(stopped.landing(), Some(LandingOutcome::Landed));
    // Upright: standing on (nearly) straight legs, the torso level.
    let standing = Robot::jumping_stops().unwrap().standing_height;
    assert!(stopped.end_root_height > standing - 0.03, "{}", stopped.end_root_height);
    assert!(stopped.end_tilt.abs() < 1f64.to_radians());
    // Every touchdown takes energy, none gives it (the plastic impact).
    assert!(!stopped.impacts.is_empty());
    assert!(
        stopped.impacts.iter().all(|i| i.energy_lost >= 0.0),
        "{:?}",
        stopped.impacts
    );
    // Air is conserved across tank, muscles and vents, stops or not.
    let (start, end) = stopped.air_mass;
    assert!((end - start).abs() < 1e-9 * start, "{start} → {end}");
}

#[test]
fn the_planner_carries_the_stops_and_its_0_2_m_jump_lands() {
    let robot = Robot::jumping_stops().unwrap();
    let joints: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
    let job = prepare(&robot, &Scenario::default_jump(&joints)).unwrap();
    let settings = PlanSettings {
        target_height: 0.2,
        ..PlanSettings::default()
    };
    let plan = plan_jump(&job, &settings, planner_lm(40)).unwrap();
    assert!(plan.dynamics_satisfied);
    assert!(
        (plan.planned_height - 0.2).abs() <= GOAL_TOLERANCE,
        "{}",
        plan.planned_height
    );
    // The stops engage before the apex and change it (every valve 0–68 ms: 0.155 m without them,
    // 0.168 m with them); the graph carries them and is within 3 mm of the simulation.
    assert!(
        (plan.simulated_height - plan.planned_height).abs() < 3e-3,
        "planned {} simulated {}",
        plan.planned_height,
        plan.simulated_height
    );
    assert_eq!(
        plan.landing.landing(),
        Some(LandingOutcome::Landed),
        "{:?}",
        plan.landing.end
    );
}

#[test]
fn the_land_goal_is_missed_as_built_and_its_score_orders_landing_above_falling() {
    use pamkit::design::landing::{LandGoal, LandSearch, meets, plan_landing, score};
    let robot = Robot::jumping_robot().unwrap();
    let (job, _) = squat_to_rest(&robot);
    let goal = LandGoal::new(0.15, 1.5);
    let small = LandSearch {
        particles: 12,
        iterations: 4,
        seed: 1,
    };
    let plan = plan_landing(&job, &goal, &small, |_| true).unwrap();
    // 16 bisections of the push, its run, and the swarm's 12 × 4 in full: as built no candidate
    // lands, so the search never stops early.
    assert_eq!(plan.evaluations, 16 + 1 + 48);
    assert!(!plan.met, "{:?}", plan.result.end);
    // The score is the best run's, and a fall scores worse than the stopped robot's landing.
    assert_eq!(plan.score, score(&goal, &plan.result, robot.standing_height));
    let (stopped, _) = run_and_overswing(&Robot::jumping_stops().unwrap());
    let (fell, _) = run_and_overswing(&robot);
    let standing = robot.standing_height;
    assert!(score(&goal, &stopped, standing) < 10.0 && score(&goal, &fell, standing) > 100.0);
    // The 0–68 ms landing jumps 0.168 m and rests at 1.71 s: not the 0.15 m by 1.5 s case, but
    // it is with a 2 cm tolerance and a 2 s deadline.
    assert!(!meets(&goal, &stopped, standing));
    let loose = LandGoal {
        height_tolerance: 0.02,
        rest_by: 2.0,
        ..goal.clone()
    };
    assert!(meets(&loose, &stopped, standing));
    assert!(plan_landing(&job, &LandGoal::new(-0.1, 1.5), &small, |_| true).is_err());
}
