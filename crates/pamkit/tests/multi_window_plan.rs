//! Several valve windows per muscle in the planner (issue 19): a valve that inflates, vents
//! and inflates again before liftoff, each window with its own open and close times in the
//! graph, planned to a target height and checked by simulation and by the air's conservation
//! across tank, muscles and vent.

use pamkit::model::{Robot, StateLayout};
use pamkit::plan::jump::assemble::{PlanSettings, is_left};
use pamkit::plan::jump::maneuver::{Maneuver, with_maneuver};
use pamkit::plan::jump::solve::{GOAL_TOLERANCE, JumpPlan, plan_jump, planner_lm};
use pamkit::pneumatics::{ValveAction, ValveSchedule};
use pamkit::sim::{PreparedJump, Scenario, prepare};

/// The built-in robot with every valve on `events` ((time s, action)).
fn job(events: &[(f64, ValveAction)]) -> PreparedJump {
    let robot = Robot::jumping_robot().unwrap();
    let joints: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
    let mut job = prepare(&robot, &Scenario::default_jump(&joints)).unwrap();
    for a in &mut job.robot.actuation.actuators {
        a.valve = ValveSchedule::from_pairs(events).unwrap();
    }
    job
}

fn plan(job: &PreparedJump, height: f64) -> JumpPlan {
    let s = PlanSettings {
        target_height: height,
        ..PlanSettings::default()
    };
    plan_jump(job, &s, planner_lm(40)).unwrap()
}

/// Every muscle keeps its windows' actions, in order, each at least 2 ms long and none
/// overlapping the next, inside the horizon.
fn assert_windows(plan: &JumpPlan, actions: &[ValveAction]) {
    for w in plan.valve_windows() {
        assert_eq!(w.iter().map(|x| x.0).collect::<Vec<_>>(), actions, "{w:?}");
        for (i, &(_, o, c)) in w.iter().enumerate() {
            assert!(
                o >= 0.0 && c <= plan.settings.horizon + 1e-12 && c - o >= 2e-3 - 1e-9,
                "{w:?}"
            );
            if let Some(next) = w.get(i + 1) {
                assert!(next.1 >= c - 1e-9, "windows overlap: {w:?}");
            }
        }
    }
}

/// The graph's apex meets `target` (m) within the goal tolerance, and the hard-valve
/// simulation within `simulated` m.
fn assert_height(p: &JumpPlan, target: f64, simulated: f64) {
    assert!(
        (p.planned_height - target).abs() <= GOAL_TOLERANCE,
        "planned {}",
        p.planned_height
    );
    assert!(
        (p.simulated_height - target).abs() < simulated,
        "simulated {}",
        p.simulated_height
    );
}

#[test]
fn inflate_vent_inflate_plans_its_height_and_conserves_air_with_the_vent() {
    use ValveAction::{Inflate, Vent};
    let job = reinflate_job();
    let target = 0.15;
    let p = plan(&job, target);
    assert!(p.dynamics_satisfied);
    assert_height(&p, target, 3e-3);
    assert_eq!(p.windows.len(), 12, "three windows per muscle");
    assert_windows(&p, &[Inflate, Vent, Inflate]);
    // The consistency solve of the same scenario holds all three windows too.
    let c = pamkit::plan::jump::solve::solve_consistent(&job, &PlanSettings::default(), None, planner_lm(40)).unwrap();
    assert_eq!(c.graph.slots.len(), 12);
    assert!(
        c.report.final_error < 100.0,
        "consistency error {}",
        c.report.final_error
    );
    // The schedules the plan reports are what its verification simulated.
    let sched = p.schedules().unwrap();
    assert_eq!(sched[0].events().len(), 6);

    // Air in the graph: tank + muscles + vented is the same at every knot, and the vent has
    // let out about what the verification's vent did by the apex.
    let g = &p.graph;
    let v = &g.values;
    let total = |k: &pamkit::plan::jump::assemble::KnotVars| {
        let muscles: f64 = k.muscles.iter().map(|m| v.scalar(m.mass).unwrap()).sum();
        v.scalar(k.tank_mass).unwrap() + muscles + v.scalar(k.vented.expect("a vented node")).unwrap()
    };
    let first = total(&g.knots[0]);
    for k in &g.knots {
        assert!((total(k) - first).abs() < 1e-9, "air {} vs {first} kg", total(k));
    }
    let last = g.knots.last().unwrap();
    let vented = v.scalar(last.vented.unwrap()).unwrap();
    let layout = StateLayout::new(&job.robot.model, job.robot.actuation.actuators.len());
    let simulated = p.verification.samples.last().unwrap().y[layout.vented()];
    assert!(vented > 1e-5, "the vent let out {vented} kg");
    assert!(
        (vented - simulated).abs() < 0.02 * simulated,
        "vented {vented} kg in the graph, {simulated} kg simulated"
    );
}

#[test]
fn two_inflations_plan_and_symmetric_valves_need_the_same_windows() {
    use ValveAction::{Inflate, Seal};
    let job = job(&[(0.0, Inflate), (0.03, Seal), (0.06, Inflate), (0.1, Seal)]);
    let p = plan(&job, 0.12);
    assert_height(&p, 0.12, 3e-3);
    assert_windows(&p, &[Inflate, Inflate]);
    assert!(p.graph.knots[0].vented.is_none(), "no vent, no vented node");
    // With --symmetric the left and right valves share their times, so they must have the same
    // windows.
    let mut lopsided = job.clone();
    let knee_l = lopsided
        .robot
        .actuation
        .actuators
        .iter_mut()
        .find(|a| a.name == "knee_l")
        .unwrap();
    knee_l.valve = ValveSchedule::window(0.0, 0.1).unwrap();
    let s = PlanSettings {
        symmetric: true,
        ..PlanSettings::default()
    };
    let e = plan_jump(&lopsided, &s, planner_lm(40))
        .err()
        .expect("refused")
        .to_string();
    assert!(
        e.contains("knee_r and knee_l") && e.contains("knee_l has inflate"),
        "{e}"
    );
}

/// The scenario's inflate, vent, inflate on every valve.
fn reinflate_job() -> PreparedJump {
    use ValveAction::{Inflate, Seal, Vent};
    job(&[
        (0.0, Inflate),
        (0.04, Seal),
        (0.05, Vent),
        (0.07, Seal),
        (0.08, Inflate),
        (0.14, Seal),
    ])
}

#[test]
fn a_forward_jump_plans_every_window_the_trailing_side_later() {
    use ValveAction::{Inflate, Vent};
    let job = reinflate_job();
    let s = PlanSettings {
        travel: Some(0.2),
        steps_per_phase: pamkit::plan::jump::forward::INTERVALS,
        mesh_passes: pamkit::plan::jump::forward::MESH_PASSES,
        ..PlanSettings::default()
    };
    let p = plan_jump(&job, &s, planner_lm(40)).unwrap();
    let t = p.travel.expect("a forward plan reports its travel");
    assert!((t.planned - 0.2).abs() <= GOAL_TOLERANCE, "planned {}", t.planned);
    let simulated = t.simulated.expect("touched down");
    assert!((simulated - 0.2).abs() < 3e-3, "simulated {simulated}");
    assert_windows(&p, &[Inflate, Vent, Inflate]);
    // Toward +x the left side trails: each of its windows opens later than the right side's.
    let act = &job.robot.actuation.actuators;
    let w = p.valve_windows();
    for (l, left) in act.iter().enumerate().filter(|(_, a)| is_left(&a.name) == Some(true)) {
        let r = act
            .iter()
            .position(|a| a.name == left.name.replace("_l", "_r"))
            .unwrap();
        for (a, b) in w[l].iter().zip(&w[r]) {
            assert!(a.1 > b.1 + 0.01, "{}: {:?} vs {:?}", left.name, w[l], w[r]);
        }
    }
}

#[test]
fn a_countermovement_plans_every_window_the_first_opening_at_its_sink() {
    use ValveAction::{Inflate, Vent};
    let job = reinflate_job();
    let asked = PlanSettings {
        target_height: 0.35,
        ..PlanSettings::default()
    };
    let (s, sink) = with_maneuver(&job, &asked, Maneuver::Countermovement).unwrap();
    let sink = sink.expect("a countermovement sinks").time;
    assert!(sink > 0.05, "sinks for {sink} s");
    let p = plan_jump(&job, &s, planner_lm(40)).unwrap();
    assert!(p.dynamics_satisfied);
    assert_height(&p, 0.35, 5e-3);
    assert_windows(&p, &[Inflate, Vent, Inflate]);
    // The sink bounds each muscle's first opening only: its vent and second inflation come after.
    for w in p.valve_windows() {
        assert!(w[0].1 <= sink + 1e-9, "{w:?} opens after the {sink} s sink");
        assert!(w[1].1 > sink && w[2].1 > sink, "{w:?}");
    }
}

#[test]
fn a_height_beyond_the_windows_reach_starts_them_later_so_the_robot_sinks_first() {
    use ValveAction::{Inflate, Vent};
    let job = reinflate_job();
    // Every last inflation held open to the horizon jumps about 0.21 m from the crouch.
    let p = plan(&job, 0.30);
    assert_height(&p, 0.30, 3e-3);
    assert_windows(&p, &[Inflate, Vent, Inflate]);
    for w in p.valve_windows() {
        assert!(w[0].1 > 0.05, "the first inflation opens at {} s", w[0].1);
    }
    // The sink keeps the feet: on the scenario's Coulomb feet they slide less than the 3 mm a
    // countermovement's sink allows.
    let slid = p.on_scenario_feet.largest_slide();
    assert!(slid < pamkit::plan::jump::maneuver::FOOT_HOLD, "slid {slid} m");
    assert!((p.on_scenario_feet.jump_height - 0.30).abs() < 0.01);
}
