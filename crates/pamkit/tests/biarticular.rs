//! Bi-articular muscles (issue 19): a muscle spanning two joints shortens by the sum of its
//! joint paths and turns both joints, so its power is the sum of its joint torques times the
//! joint rates (virtual work); the actuation file names and checks it; the simulator runs it
//! and the planner plans with it.
use approx::assert_relative_eq;
use pamkit::actuation::{ActuatorOutput, JointSpan, Switching, actuation_update};
use pamkit::description::actuation::{JUMPING_BIARTICULAR_ACTUATION, JUMPING_ROBOT_ACTUATION, parse_actuation};
use pamkit::model::Robot;
use pamkit::plan::jump::assemble::PlanSettings;
use pamkit::plan::jump::solve::{plan_jump, planner_lm};
use pamkit::pneumatics::{ValveAction, ValveEvent, ValveSchedule};
use pamkit::sim::{ContactEventKind, EndCondition, Friction, JumpResult, Scenario, SimWorkspace, prepare, simulate};
use pamkit::transmission::{JointLoads, LinearCam};

/// The bi-articular file's right-leg muscle on its own, with no passive loads, a cam at the
/// second joint (so both moment arms change with angle), air sealed in at 250 kPa gauge.
fn lone_biarticular() -> (pamkit::actuation::Actuation, f64) {
    let mut act = parse_actuation(JUMPING_BIARTICULAR_ACTUATION, "bi").unwrap();
    let mut a = act.actuators.iter().find(|a| a.name == "bi_r").unwrap().clone();
    a.loads = JointLoads::new(0.0, 0.0, 0.0).unwrap();
    a.attach_angle = -0.9;
    let second = a.second.as_mut().unwrap();
    second.transmission = LinearCam::new(0.015, 0.03, 0.55).unwrap().into();
    second.attach_angle = 1.8;
    act.actuators = vec![a];
    let gas = act.gas;
    let v = act.actuators[0].muscle.volume(0.03).0;
    (act, gas.mass(gas.atmosphere + 2.5e5, v))
}

/// The hip and knee angles (rad) at time `t` (s) of a push from a crouch.
fn path(t: f64) -> (f64, f64) {
    (
        -0.9 + 0.8 * t + 0.3 * (3.0 * t).sin(),
        1.8 - 1.5 * t + 0.2 * (5.0 * t).cos(),
    )
}

fn evaluate(act: &pamkit::actuation::Actuation, mass: f64, t: f64) -> ActuatorOutput {
    let (q1, q2) = path(t);
    let mut out = [ActuatorOutput::default()];
    actuation_update(
        act,
        0.0,
        Switching::Hard,
        act.initial_tank_mass(),
        &[mass],
        &[q1],
        &[0.0],
        &[q2],
        &mut out,
    );
    out[0]
}

#[test]
fn virtual_work_the_muscle_power_is_the_sum_of_joint_torques_times_rates() {
    let (act, mass) = lone_biarticular();
    let h = 1e-6;
    let mut checked = 0;
    for k in 1..40 {
        let t = k as f64 * 0.025;
        let o = evaluate(&act, mass, t);
        let path_length = |t: f64| {
            let o = evaluate(&act, mass, t);
            o.transmission.displacement + o.second_transmission.displacement
        };
        let path_rate = (path_length(t + h) - path_length(t - h)) / (2.0 * h);
        let (q1a, q2a) = path(t - h);
        let (q1b, q2b) = path(t + h);
        let (q1d, q2d) = ((q1b - q1a) / (2.0 * h), (q2b - q2a) / (2.0 * h));
        // The muscle does work −F·dL/dt as its path shortens; the joints receive Σ τ·q̇.
        let muscle_power = -o.balance.force * path_rate;
        let joint_power = o.joint_torque * q1d + o.second_joint_torque * q2d;
        assert!(o.second_joint_torque != 0.0 || o.balance.force == 0.0);
        assert_relative_eq!(joint_power, muscle_power, max_relative = 1e-6, epsilon = 1e-9);
        if o.balance.force > 10.0 {
            checked += 1;
        }
    }
    assert!(checked > 20, "only {checked} samples had the muscle pulling");
}

#[test]
fn the_path_is_the_sum_of_both_joints_paths() {
    let (act, mass) = lone_biarticular();
    let a = &act.actuators[0];
    let s = a.second.as_ref().unwrap();
    let (q1, q2) = path(0.4);
    let o = evaluate(&act, mass, 0.4);
    let d1 = a.transmission.state(a.transmission_angle(q1)).displacement;
    let d2 = s.transmission.state(s.transmission_angle(q2)).displacement;
    assert_relative_eq!(o.transmission.displacement, d1, max_relative = 1e-15);
    assert_relative_eq!(o.second_transmission.displacement, d2, max_relative = 1e-15);
    // Displacement = tendon stretch − contraction (thesis Eq. 5.17, summed over the joints).
    let stretch = o.balance.force / a.tendon_stiffness;
    assert_relative_eq!(stretch - o.balance.contraction, d1 + d2, epsilon = 1e-9);
}

#[test]
fn the_biarticular_file_reads_names_and_second_joints() {
    let act = parse_actuation(JUMPING_BIARTICULAR_ACTUATION, "bi").unwrap();
    let names: Vec<&str> = act.actuators.iter().map(|a| a.name.as_str()).collect();
    assert_eq!(names, ["knee_r", "hip_r", "hip_l", "knee_l", "bi_r", "bi_l"]);
    let bi = &act.actuators[4];
    assert_eq!((bi.joint.as_str(), bi.stretch_sign), ("hip_r", -1.0));
    let JointSpan {
        joint, stretch_sign, ..
    } = bi.second.as_ref().unwrap();
    assert_eq!((joint.as_str(), *stretch_sign), ("knee_r", 1.0));
    assert_eq!(bi.muscle.length_scale, 2.0);
    assert_eq!(bi.loads.damping, 0.0);
    assert!(
        act.actuators[..4]
            .iter()
            .all(|a| a.second.is_none() && a.name == a.joint)
    );
    // Attached at the 60° crouch (hip −π/3, knee 2π/3), straightening both joints shortens
    // the path by 4 cm × (π/3 + 2π/3).
    use std::f64::consts::{FRAC_PI_3, PI};
    let mut bi = bi.clone();
    bi.attach_angle = -FRAC_PI_3;
    let s = bi.second.as_mut().unwrap();
    s.attach_angle = 2.0 * FRAC_PI_3;
    let s = bi.second.as_ref().unwrap();
    let hip = bi.transmission.state(bi.transmission_angle(0.0)).displacement;
    let knee = s.transmission.state(s.transmission_angle(0.0)).displacement;
    assert_relative_eq!(hip + knee, -0.04 * PI, max_relative = 1e-12);
}

/// The built-in file with `extra` appended (one more `[[actuator]]`).
fn with_actuator(extra: &str) -> String {
    format!("{JUMPING_ROBOT_ACTUATION}\n[[actuator]]\n{extra}\n")
}

#[test]
fn bad_names_and_second_joints_are_clear_errors() {
    let cases = [
        (
            "joint = \"knee_r\"\ndrives = \"negative\"",
            "actuator[4].name",
            "needs its own name",
        ),
        (
            "name = \"hip_l\"\njoint = \"knee_r\"\ndrives = \"negative\"",
            "actuator[4].name",
            "already",
        ),
        (
            "name = \"a b\"\njoint = \"knee_r\"\ndrives = \"negative\"",
            "actuator[4].name",
            "without spaces",
        ),
        (
            "name = \"bi\"\njoint = \"hip_r\"\ndrives = \"positive\"\nsecond = { joint = \"hip_r\", drives = \"negative\" }",
            "actuator[4].second.joint",
            "first joint",
        ),
        (
            "name = \"bi\"\njoint = \"hip_r\"\ndrives = \"positive\"\nsecond = { drives = \"negative\" }",
            "actuator[4].second.joint",
            "missing",
        ),
        (
            "name = \"bi\"\njoint = \"hip_r\"\ndrives = \"positive\"\nsecond = { joint = \"knee_r\", drives = \"up\" }",
            "actuator[4].second.drives",
            "\"up\"",
        ),
        (
            "name = \"bi\"\njoint = \"hip_r\"\ndrives = \"positive\"\nsecond = { joint = \"knee_r\", drives = \"negative\", radius = 1 }",
            "actuator[4].second.radius",
            "unknown",
        ),
        (
            "name = \"bi\"\njoint = \"hip_r\"\ndrives = \"positive\"\nsecond = \"knee_r\"",
            "actuator[4].second",
            "table",
        ),
    ];
    for (extra, key, words) in cases {
        let e = parse_actuation(&with_actuator(extra), "test.toml").unwrap_err();
        assert_eq!(e.key, key, "{e}");
        assert!(e.to_string().contains(words), "{e}");
    }
    let text = JUMPING_ROBOT_ACTUATION.replace("[defaults]", "[defaults]\nname = \"x\"");
    let e = parse_actuation(&text, "test.toml").unwrap_err();
    assert_eq!(e.key, "defaults.name", "{e}");
    let text = with_actuator(
        "name = \"bi\"\njoint = \"hip_r\"\ndrives = \"positive\"\nsecond = { joint = \"ankle_r\", drives = \"negative\" }",
    );
    let act = parse_actuation(&text, "test.toml").unwrap();
    let e = Robot::new(pamkit::robots::jumping::model().unwrap(), act)
        .unwrap_err()
        .to_string();
    assert!(e.contains("ankle_r") && e.contains("knee_r"), "{e}");
}

/// The default 60° crouch jump of `robot` with `valves` (name → schedule).
fn jump(robot: &Robot, valves: &[(&str, ValveSchedule)], friction: Friction) -> JumpResult {
    let names: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
    let mut scenario = Scenario::default_jump(&names);
    scenario.valves = valves.iter().map(|(n, s)| (n.to_string(), s.clone())).collect();
    scenario.friction = friction;
    let job = prepare(robot, &scenario).unwrap();
    simulate(&job, &mut SimWorkspace::new(&job.robot), false).unwrap()
}

#[test]
fn sealed_biarticular_muscles_barely_pull_and_leave_the_jump_as_it_was() {
    let mono = Robot::jumping_robot().unwrap();
    let bi = Robot::jumping_biarticular().unwrap();
    let w = ValveSchedule::window(0.0, 0.15).unwrap();
    let valves: Vec<(&str, ValveSchedule)> = ["knee_r", "hip_r", "hip_l", "knee_l"].map(|n| (n, w.clone())).into();
    let a = jump(&mono, &valves, Friction::Pinned);
    let b = jump(&bi, &valves, Friction::Pinned);
    assert!(a.jump_height > 0.1);
    // Only the first sag of the crouch stretches the sealed, unpressurized bi-articular
    // muscles (by well under a millimetre); the push then shortens their paths and they go slack.
    assert!(
        b.peaks[4].force < 1.0 && b.peaks[4].contraction == 0.0,
        "{:?}",
        &b.peaks[4..]
    );
    assert!(
        (a.jump_height - b.jump_height).abs() < 2e-4,
        "{} vs {}",
        a.jump_height,
        b.jump_height
    );
    assert_relative_eq!(a.air_used, b.air_used, max_relative = 1e-3);
}

#[test]
fn inflated_biarticular_muscles_add_to_the_jump_and_keep_it_symmetric() {
    let bi = Robot::jumping_biarticular().unwrap();
    let w = ValveSchedule::window(0.0, 0.15).unwrap();
    let mono_only: Vec<(&str, ValveSchedule)> = ["knee_r", "hip_r", "hip_l", "knee_l"].map(|n| (n, w.clone())).into();
    let mut all = mono_only.clone();
    all.extend([("bi_r", w.clone()), ("bi_l", w.clone())]);
    let a = jump(&bi, &mono_only, Friction::Pinned);
    let b = jump(&bi, &all, Friction::Pinned);
    assert!(
        b.jump_height > a.jump_height + 0.05,
        "{} vs {}",
        b.jump_height,
        a.jump_height
    );
    assert!(b.peaks[4].force > 100.0);
    assert_relative_eq!(b.peaks[4].force, b.peaks[5].force, max_relative = 1e-9);
    assert!(b.air_used > a.air_used);
    // Both feet leave together: the two legs' muscles mirror each other.
    let liftoffs: Vec<f64> = b
        .events
        .iter()
        .filter(|e| e.kind == ContactEventKind::Liftoff)
        .map(|e| e.time)
        .collect();
    assert_eq!(liftoffs.len(), 2);
    assert_relative_eq!(liftoffs[0], liftoffs[1], epsilon = 1e-12);
}

#[test]
fn an_inflate_seal_vent_schedule_on_a_biarticular_muscle_conserves_air() {
    let bi = Robot::jumping_biarticular().unwrap();
    let at = |time: f64, action: ValveAction| ValveEvent { time, action };
    let s = ValveSchedule::new(vec![
        at(0.0, ValveAction::Inflate),
        at(0.08, ValveAction::Seal),
        at(0.2, ValveAction::Vent),
    ])
    .unwrap();
    let names: Vec<&str> = bi.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
    let mut scenario = Scenario::default_jump(&names);
    scenario.valves = vec![("bi_r".into(), s.clone()), ("bi_l".into(), s)];
    scenario.friction = Friction::Pinned;
    scenario.end = EndCondition::TimeLimit;
    scenario.time_limit = 0.3;
    let job = prepare(&bi, &scenario).unwrap();
    let r = simulate(&job, &mut SimWorkspace::new(&job.robot), false).unwrap();
    // Tank + muscles + vented air, before and after.
    let (a0, a1) = r.air_mass;
    assert_relative_eq!(a0, a1, max_relative = 1e-10);
    assert!(r.air_used > 0.0 && r.peaks[4].force > 50.0);
}

#[test]
fn the_planner_plans_a_biarticular_jump_that_the_simulator_reproduces() {
    let bi = Robot::jumping_biarticular().unwrap();
    let names: Vec<&str> = bi.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
    let job = prepare(&bi, &Scenario::default_jump(&names)).unwrap();
    let target = 0.30;
    let settings = PlanSettings {
        target_height: target,
        ..PlanSettings::default()
    };
    let Ok(plan) = plan_jump(&job, &settings, planner_lm(40)) else {
        panic!("the planner failed on the bi-articular robot");
    };
    assert!(plan.dynamics_satisfied);
    assert_eq!(plan.windows.len(), 6);
    // The graph's own apex and the pinned-feet simulation of its valve times both hit the target.
    assert!(
        (plan.planned_height - target).abs() < 0.002,
        "planned {} m",
        plan.planned_height
    );
    assert!(
        (plan.simulated_height - target).abs() < 0.005,
        "simulated {} m",
        plan.simulated_height
    );
    // The bi-articular muscles pull in the planned jump.
    assert!(plan.verification.peaks[4].force > 100.0 && plan.verification.peaks[5].force > 100.0);
    // The planned trajectory has each joint's angle once (the bi-articular muscles' joints are
    // the hips and knees) and each of the six muscles' pressure.
    let t = pamkit::plan::jump::outputs::PlannedTrajectory::of(&plan, &job).unwrap();
    let joints: Vec<&str> = t.joint_angle.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(joints, ["knee_r", "hip_r", "hip_l", "knee_l"]);
    let muscles: Vec<String> = names.iter().map(|n| n.to_string()).collect();
    let csv = t.csv(&muscles);
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert_eq!(header.len(), 3 + 4 + 6 + 1, "{header:?}");
    assert!(header.contains(&"bi_r_pressure_kPa") && !header.contains(&"bi_r_angle_deg"));
}
