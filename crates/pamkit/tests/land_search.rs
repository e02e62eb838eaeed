//! The land goal, the double jump and the forward jump that lands (issue 19), searched one stage
//! at a time on the robot with stops (`models/jumping_stops.toml`): the push is bisected to the
//! first flight's height (a forward push is swarmed to the travel), each catch leaves the earlier
//! flights alone, the search stops once the goal is met, and what it finds is a real landing —
//! upright, at rest, energy lost at every touchdown, air conserved.

use pamkit::design::landing::{
    FORWARD_WINDOW, LandGoal, LandPlan, LandSearch, PUSH_SEAL, Stage, meets, plan_job, plan_landing, score,
};
use pamkit::model::Robot;
use pamkit::pneumatics::{ValveAction, ValveSchedule};
use pamkit::sim::{EndCondition, EndReason, PreparedJump, Scenario, SimWorkspace, prepare, simulate};

/// The stopped robot from the default crouch on the default Coulomb feet (μ = 0.9).
fn stopped_job() -> PreparedJump {
    let robot = Robot::jumping_stops().unwrap();
    let joints: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
    prepare(&robot, &Scenario::default_jump(&joints)).unwrap()
}

/// The physical checks every found plan passes: its run lands upright at rest, every touchdown
/// loses energy, air is conserved across tank, muscles and vents, and simulating its schedules
/// afresh gives the same run.
fn assert_real_landing(job: &PreparedJump, plan: &LandPlan) {
    let r = &plan.result;
    assert_eq!(r.end, EndReason::Rest, "{:?}", r.end);
    assert!(
        r.end_root_height >= 0.8 * job.robot.standing_height,
        "{}",
        r.end_root_height
    );
    assert!(r.end_tilt.abs() < 2f64.to_radians(), "{}", r.end_tilt);
    assert!(r.impacts.iter().filter(|i| i.after_flight).count() >= plan.goal.heights.len());
    assert!(r.impacts.iter().all(|i| i.energy_lost >= 0.0), "{:?}", r.impacts);
    let (start, end) = r.air_mass;
    assert!((end - start).abs() < 1e-9 * start, "{start} → {end}");
    // Every valve is sealed by the time the robot is at rest: nothing moves it afterwards.
    for s in &plan.schedules {
        let last = s.events().last().unwrap();
        assert!(
            last.action == ValveAction::Seal && last.time <= r.end_time,
            "{:?}",
            s.events()
        );
    }
    let again = plan_job(job, plan);
    let rerun = simulate(&again, &mut SimWorkspace::new(&again.robot), false).unwrap();
    assert_eq!((rerun.end, rerun.end_time), (r.end, r.end_time));
}

#[test]
fn the_land_search_bisects_the_push_leaves_the_flight_alone_and_stops_once_met() {
    let job = stopped_job();
    let goal = LandGoal::new(0.15, 1.5);
    let search = LandSearch::default();
    let plan = plan_landing(&job, &goal, &search, |_| true).unwrap();
    assert!(plan.met, "{:?}", plan.result.flights);
    assert!(meets(&goal, &plan.result, job.robot.standing_height));
    assert_eq!(plan.score, score(&goal, &plan.result, job.robot.standing_height));
    assert_real_landing(&job, &plan);
    // It stopped once met with still feet, well short of the swarm's cap (210 runs on this
    // machine, the sealed schedule's check included).
    assert!(
        plan.evaluations < 17 + search.particles * search.iterations / 4,
        "{}",
        plan.evaluations
    );
    // The landing's swarm looked on for still feet: under 2 mm of slide in the whole run (1.54
    // mm here; its first landing, in the first iteration, slid 11.8 mm).
    assert!(plan.result.largest_slide() < 0.002, "{}", plan.result.largest_slide());
    // The push alone, run to its apex, jumps the goal's height: the bisection's 16 steps.
    let seal = plan.design[0];
    assert!(seal > PUSH_SEAL[0] && seal < PUSH_SEAL[1], "{seal}");
    let mut push = job.clone();
    push.scenario.end = EndCondition::Apex;
    for a in &mut push.robot.actuation.actuators {
        a.valve = ValveSchedule::window(0.0, seal).unwrap();
    }
    let alone = simulate(&push, &mut SimWorkspace::new(&push.robot), false).unwrap();
    assert!(
        (alone.flights[0].apex_height - 0.15).abs() < 1e-3,
        "{}",
        alone.flights[0].apex_height
    );
    // Each muscle: inflate, seal, then the catch — vent, inflate, seal — after the liftoff, so the
    // catch cannot change the push.
    use ValveAction::{Inflate, Seal, Vent};
    let liftoff = plan.result.flights[0].liftoff;
    for s in &plan.schedules {
        let actions: Vec<ValveAction> = s.events().iter().map(|e| e.action).collect();
        assert_eq!(actions, [Inflate, Seal, Vent, Inflate, Seal]);
        assert!(
            s.events()[2].time >= liftoff,
            "vent {} before liftoff {liftoff}",
            s.events()[2].time
        );
    }
}

#[test]
fn a_double_jump_flies_twice_within_2_cm_of_each_height_and_lands_upright() {
    let job = stopped_job();
    let goal = LandGoal::double(0.15, 0.10, 3.0);
    let plan = plan_landing(&job, &goal, &LandSearch::default(), |_| true).unwrap();
    assert!(plan.met, "{:?} {:?}", plan.result.flights, plan.result.end);
    let f = &plan.result.flights;
    assert!(
        (f[0].apex_height - 0.15).abs() <= 0.02 && (f[1].apex_height - 0.10).abs() <= 0.02,
        "{f:?}"
    );
    // The second flight starts after the first touchdown: two real flights, not one.
    assert!(f[1].liftoff > f[0].touchdown.unwrap(), "{f:?}");
    assert!(plan.result.end_time <= 3.0);
    assert_real_landing(&job, &plan);
    // Two catches after the push: eight events per muscle.
    assert!(plan.schedules.iter().all(|s| s.events().len() == 8));
    assert_eq!(plan.design.len(), 1 + 2 * 6);
}

#[test]
fn an_out_of_reach_double_jump_is_not_met_and_returns_the_closest_run() {
    let job = stopped_job();
    let goal = LandGoal::double(0.15, 0.6, 3.0);
    let small = LandSearch {
        particles: 12,
        iterations: 3,
        seed: 2,
    };
    let mut seen = Vec::new();
    let plan = plan_landing(&job, &goal, &small, |p| {
        seen.push((p.stage, p.iteration));
        assert_eq!(p.kind, if p.stage == 1 { Stage::NextPush } else { Stage::Landing });
        true
    })
    .unwrap();
    assert!(!plan.met);
    // No early stop: both catches ran their three iterations, in order.
    assert_eq!(seen, [(1, 1), (1, 2), (1, 3), (2, 1), (2, 2), (2, 3)]);
    // The push's bisection and run, both swarms in full, and — the closest run being at rest —
    // its sealed schedule's run.
    let sealed = usize::from(plan.result.end == EndReason::Rest);
    assert_eq!(plan.evaluations, 16 + 1 + 2 * 12 * 3 + sealed);
    // The closest run's second flight falls short of 0.6 m, and the miss says by how much.
    assert!(goal.miss(&plan.result) > 0.3, "{:?}", plan.result.flights);
    // A callback that says stop ends the search after that iteration.
    let mut calls = 0;
    let stopped = plan_landing(&job, &goal, &small, |_| {
        calls += 1;
        false
    })
    .unwrap();
    assert_eq!(calls, 1);
    let sealed = usize::from(stopped.result.end == EndReason::Rest);
    assert_eq!(stopped.evaluations, 16 + 1 + 12 + sealed);
    assert!(plan_landing(&job, &LandGoal::double(0.15, f64::NAN, 3.0), &small, |_| true).is_err());
    let none = LandGoal {
        heights: vec![],
        ..goal
    };
    assert!(plan_landing(&job, &none, &small, |_| true).is_err());
}

#[test]
fn a_forward_jump_travels_within_2_cm_and_lands_upright_at_rest() {
    let job = stopped_job();
    let goal = LandGoal::forward(0.2, None, 1.5);
    let mut kinds = Vec::new();
    let plan = plan_landing(&job, &goal, &LandSearch::default(), |p| {
        kinds.push(p.kind);
        true
    })
    .unwrap();
    assert!(plan.met, "{:?} {:?}", plan.result.flights, plan.result.end);
    let travel = plan.result.flights[0].travel.unwrap()[0];
    assert!((travel - 0.2).abs() <= 0.02, "{travel}");
    assert!(goal.travel_miss(&plan.result) <= goal.distance_tolerance);
    assert_real_landing(&job, &plan);
    // Upright and level: the torso's tilt at rest under 2° (assert_real_landing), not only high.
    assert!(plan.result.end_time <= 1.5);
    // The push stage came first, then the landing; the push's windows lie in their bounds, and
    // each muscle has its own (the sides differ, or the robot would not travel).
    assert_eq!(kinds.first(), Some(&Stage::Push));
    assert_eq!(kinds.last(), Some(&Stage::Landing));
    let n = job.robot.actuation.actuators.len();
    assert_eq!(plan.design.len(), 2 * n + 3 * n);
    for w in plan.design[..2 * n].chunks(2) {
        assert!(w[0] >= FORWARD_WINDOW[0][0] && w[0] <= FORWARD_WINDOW[0][1], "{w:?}");
        assert!(w[1] >= FORWARD_WINDOW[1][0] && w[1] <= FORWARD_WINDOW[1][1], "{w:?}");
    }
    let opens: Vec<f64> = plan.schedules.iter().map(|s| s.events()[0].time).collect();
    assert!(opens.iter().any(|&t| (t - opens[0]).abs() > 1e-3), "{opens:?}");
    // A forward jump lands once, and its distance must be a length.
    let twice = LandGoal {
        heights: vec![0.15, 0.1],
        ..goal.clone()
    };
    assert!(plan_landing(&job, &twice, &LandSearch::default(), |_| true).is_err());
    assert!(
        plan_landing(&job, &LandGoal::forward(0.0, None, 1.5), &LandSearch::default(), |_| {
            true
        })
        .is_err()
    );
}
