//! The planner against its acceptance: the graph's own apex agrees with the simulation, the
//! collocation defects fall at each method's order, targets are planned without any bias
//! correction, asymmetric robots get their own valve times, unreachable targets explain
//! themselves, fixed joints plan, and every factor of the jump graph responds to its inputs.

use super::assemble::{Collocation, PlanSettings, assemble};
use super::initial::{MeshPlan, initial_knots};
use super::mesh::interval_errors;
use super::solve::{
    GOAL_TOLERANCE, apex_height, inflate_window, plan_jump, planner_lm, simulate_windows, solve_consistent,
};
use crate::description::scenario::IntegratorChoice;
use crate::model::Robot;
use crate::plan::graph::{Key, LmParams, Values, optimize};
use crate::sim::{PreparedJump, Scenario, prepare};
use crate::transmission::{Pulley, Transmission};

fn job_of(robot: &Robot) -> PreparedJump {
    let joints: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
    prepare(robot, &Scenario::default_jump(&joints)).unwrap()
}

fn default_job() -> PreparedJump {
    job_of(&Robot::jumping_robot().unwrap())
}

/// `job` simulated to a tight tolerance (rtol 1e-10, steps ≤ 0.2 ms), for the reference apex.
fn tight(job: &PreparedJump) -> PreparedJump {
    let mut j = job.clone();
    j.scenario.integrator = IntegratorChoice::Dopri5 {
        rtol: 1e-10,
        max_step: 2e-4,
    };
    j
}

/// The built-in robot with its left knee pulley 10 % smaller.
fn small_left_knee() -> Robot {
    let mut robot = Robot::jumping_robot().unwrap();
    let a = robot
        .actuation
        .actuators
        .iter_mut()
        .find(|a| a.name == "knee_l")
        .unwrap();
    let Transmission::Pulley(p) = &a.transmission else {
        panic!("the built-in knee has a pulley")
    };
    a.transmission = Pulley::new(0.9 * p.radius()).unwrap().into();
    robot
}

/// The first quartile of the per-interval defects of the tightly simulated jump's stance
/// phase with `n` equal intervals: the smooth part of the push-off, away from the valve switch
/// and the approach to liftoff.
fn stance_defect(job: &PreparedJump, n: usize, method: Collocation) -> f64 {
    let mesh = MeshPlan {
        split_at_apex: false,
        intervals: n,
        method,
        passes: 0,
    };
    let (phases, knots, _) = initial_knots(&tight(job), mesh).unwrap();
    let mut e = interval_errors(&knots[..=phases[0].steps()], method);
    e.sort_by(f64::total_cmp);
    e[e.len() / 4]
}

#[test]
fn collocation_defects_fall_at_each_methods_order_as_the_intervals_double() {
    // The simulator's own trajectory in the collocation equations: the local defect of an
    // interval of length h is O(h³) for the trapezoid (×8 per halving) and O(h⁵) for
    // Hermite–Simpson (×32), whose global errors are then second and fourth order.
    let job = default_job();
    for (method, lo, hi) in [
        (Collocation::Trapezoidal, 5.0, 13.0),
        (Collocation::HermiteSimpson, 18.0, 48.0),
    ] {
        let (coarse, fine) = (stance_defect(&job, 12, method), stance_defect(&job, 24, method));
        let ratio = coarse / fine;
        assert!(
            ratio > lo && ratio < hi,
            "{method:?}: {coarse:e} → {fine:e}, ratio {ratio}"
        );
    }
}

#[test]
fn the_graphs_own_apex_agrees_with_a_tight_simulation_within_3_mm() {
    let job = default_job();
    let settings = PlanSettings::default();
    for close in [0.05, 0.08, 0.12, 0.3] {
        let w = vec![(0.0, close); 4];
        let c = solve_consistent(&job, &settings, Some(&w), planner_lm(40)).unwrap();
        assert!(c.report.final_error < 100.0, "close {close}: {}", c.report);
        let planned = apex_height(&c.graph, c.standing).unwrap();
        let simulated = simulate_windows(&tight(&job), &w).unwrap().jump_height;
        assert!(
            (planned - simulated).abs() < 3e-3,
            "close {close}: graph {planned} simulation {simulated}"
        );
    }
}

#[test]
fn the_thesis_targets_are_planned_by_the_graph_itself_with_eight_valve_times() {
    let job = default_job();
    for target in [0.10, 0.15, 0.20] {
        let settings = PlanSettings {
            target_height: target,
            ..PlanSettings::default()
        };
        assert!(!settings.symmetric, "eight independent valve times by default");
        let plan = plan_jump(&job, &settings, planner_lm(40)).unwrap();
        assert!(plan.dynamics_satisfied, "{target}: {}", plan.report);
        assert_eq!(plan.graph.valve_keys().len(), 8);
        // The graph's own trajectory is at the target — no shifted goal — and the simulation of
        // its valve times agrees.
        assert!(
            (plan.planned_height - target).abs() <= GOAL_TOLERANCE,
            "{target}: planned {}",
            plan.planned_height
        );
        let simulated = simulate_windows(&tight(&job), &plan.windows).unwrap().jump_height;
        assert!((plan.planned_height - simulated).abs() < 3e-3, "{target}: {simulated}");
        assert!((plan.simulated_height - target).abs() < 0.01);
        // A symmetric robot gets a symmetric plan (right and left within 0.1 ms).
        let w = &plan.windows;
        for (r, l) in [(0, 3), (1, 2)] {
            assert!(
                (w[r].0 - w[l].0).abs() < 1e-4 && (w[r].1 - w[l].1).abs() < 1e-4,
                "{w:?}"
            );
        }
        assert!(plan.timing.total >= plan.timing.factorize + plan.timing.linearize);
        assert!(plan.symbolic_analyses >= 1 && plan.symbolic_analyses < plan.solves + 1);
    }
}

#[test]
fn a_smaller_left_knee_pulley_gets_its_own_valve_times_and_a_still_torso() {
    let job = job_of(&small_left_knee());
    let settings = PlanSettings {
        target_height: 0.15,
        ..PlanSettings::default()
    };
    let plan = plan_jump(&job, &settings, planner_lm(40)).unwrap();
    assert!(
        (plan.planned_height - 0.15).abs() <= GOAL_TOLERANCE,
        "{}",
        plan.planned_height
    );
    assert!((plan.simulated_height - 0.15).abs() < 0.01);
    let joints: Vec<&str> = job.robot.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
    let at = |name: &str| plan.windows[joints.iter().position(|j| *j == name).unwrap()];
    let (kr, kl) = (at("knee_r"), at("knee_l"));
    assert!(
        (kr.0 - kl.0).abs() + (kr.1 - kl.1).abs() > 2e-3,
        "the weaker left knee needs other times: right {kr:?}, left {kl:?}"
    );
    // The symmetric jump the goal asks for: the torso neither spins nor drifts at the apex.
    let last = plan.graph.knots.last().unwrap();
    let twist = plan.graph.values.vector(last.rigid.twist[0]).unwrap();
    assert!(twist.iter().all(|v| v.abs() < 0.02), "{twist:?}");
    // The same valve times with the left and right windows tied cannot stop the spin.
    let tied = PlanSettings {
        symmetric: true,
        ..settings.clone()
    };
    let sym = plan_jump(&job, &tied, planner_lm(40)).unwrap();
    let last = sym.graph.knots.last().unwrap();
    let spin = sym.graph.values.vector(last.rigid.twist[0]).unwrap()[1].abs();
    assert!(spin > 5.0 * twist[1].abs(), "tied {spin} against {}", twist[1]);
}

#[test]
fn an_unreachable_target_returns_the_closest_height_and_the_bound_that_limits_it() {
    let job = default_job();
    // 0.8 m: above the 0.575 m a pattern search over the valve times finds with the simulator.
    let settings = PlanSettings {
        target_height: 0.8,
        ..PlanSettings::default()
    };
    let plan = plan_jump(&job, &settings, planner_lm(40)).unwrap();
    let open = simulate_windows(&job, &[(0.0, settings.horizon); 4])
        .unwrap()
        .jump_height;
    assert!(
        plan.simulated_height < 0.6 && plan.simulated_height > open - 0.01,
        "best {} open to the horizon {open}, windows {:?}",
        plan.simulated_height,
        plan.windows
    );
    assert!(plan.dynamics_satisfied, "the closest plan still obeys the dynamics");
    let (closest, why) = plan.explanation.limiting_bound.clone().expect("the horizon limits it");
    assert_eq!(closest, open.max(plan.simulated_height));
    assert!(why.contains("planning horizon (400 ms)"), "{why}");
    assert_eq!(plan.explanation.shares.first().map(|s| s.0), Some("goal"));
    assert!(super::explain::miss_message(&plan, 0.01).is_some());
}

#[test]
fn a_countermovement_jumps_higher_than_the_best_squat_jump_the_planner_finds() {
    use super::maneuver::{FOOT_HOLD, Maneuver, with_maneuver};
    let job = default_job();
    let asked = PlanSettings {
        target_height: 0.35,
        ..PlanSettings::default()
    };
    let squat = plan_jump(&job, &asked, planner_lm(40)).unwrap();
    let (best_squat, why) = squat.explanation.limiting_bound.clone().expect("beyond a squat jump");
    assert!(
        best_squat < 0.3 && why.contains("countermovement"),
        "{best_squat} m: {why}"
    );
    let (settings, sink) = with_maneuver(&job, &asked, Maneuver::Countermovement).unwrap();
    let sink = sink.unwrap();
    assert_eq!(settings.sink, sink.time);
    let plan = plan_jump(&job, &settings, planner_lm(40)).unwrap();
    assert!(
        (plan.simulated_height - 0.35).abs() < 0.01 && (plan.planned_height - plan.simulated_height).abs() < 3e-3,
        "planned {} simulated {}",
        plan.planned_height,
        plan.simulated_height
    );
    // It sinks first, and no longer than the sink search allows.
    assert!(
        plan.windows
            .iter()
            .all(|w| w.0 > 0.5 * sink.time && w.0 <= sink.time + 1e-12),
        "{:?}",
        plan.windows
    );
    // With the scenario's Coulomb feet the same schedule jumps as high, its feet holding.
    let mut coulomb = super::solve::job_with_windows(&job, &plan.windows).unwrap();
    coulomb.scenario.friction = crate::sim::Friction::Coulomb(0.9);
    let r = crate::sim::simulate(&coulomb, &mut crate::sim::SimWorkspace::new(&coulomb.robot), false).unwrap();
    assert!(
        (r.jump_height - 0.35).abs() < 0.01,
        "{} m with Coulomb feet",
        r.jump_height
    );
    assert!(r.feet.iter().all(|f| f.slip_distance <= FOOT_HOLD), "{:?}", r.feet);
    // Out of a countermovement's reach: the closest height, limited at the sink.
    let far = PlanSettings {
        target_height: 0.5,
        ..settings
    };
    let plan = plan_jump(&job, &far, planner_lm(40)).unwrap();
    let (closest, why) = plan.explanation.limiting_bound.clone().expect("out of reach");
    assert!(closest > 0.35 && closest < 0.4, "{closest} m");
    assert!(why.contains("stop at the sink"), "{why}");
}

#[test]
fn a_robot_with_a_fixed_joint_plans() {
    // The built-in robot with an electronics box welded to the torso by a fixed joint.
    let urdf = include_str!("../../../../../models/jumping_robot.urdf").replace(
        "  <joint name=\"hip_r\"",
        "  <link name=\"electronics\">\n    <inertial>\n      <origin xyz=\"0 0 0.05\" rpy=\"0 0 0\"/>\n      <mass value=\"0.05\"/>\n      <inertia ixx=\"1e-5\" ixy=\"0\" ixz=\"0\" iyy=\"1e-5\" iyz=\"0\" izz=\"1e-5\"/>\n    </inertial>\n  </link>\n  <joint name=\"box\" type=\"fixed\">\n    <parent link=\"torso\"/>\n    <child link=\"electronics\"/>\n    <origin xyz=\"0 0 0.02\" rpy=\"0 0 0\"/>\n  </joint>\n  <joint name=\"hip_r\"",
    );
    let model = crate::description::parse_urdf(&urdf, "boxed.urdf").unwrap();
    assert!(
        model
            .joints
            .iter()
            .any(|j| j.kind == crate::multibody::JointKind::Fixed)
    );
    let robot = Robot::new(model, Robot::jumping_robot().unwrap().actuation).unwrap();
    let job = job_of(&robot);
    let settings = PlanSettings {
        target_height: 0.12,
        ..PlanSettings::default()
    };
    let plan = plan_jump(&job, &settings, planner_lm(40)).unwrap();
    assert!(
        (plan.planned_height - 0.12).abs() <= GOAL_TOLERANCE,
        "{}",
        plan.planned_height
    );
    assert!((plan.simulated_height - 0.12).abs() < 0.01);
}

/// Perturb `key` in `values` by `delta` along every tangent direction at once.
fn perturbed(values: &Values, key: Key, delta: f64) -> Values {
    let mut v = values.clone();
    let d = vec![delta; key.tangent_dim()];
    v.retract(key, &d).unwrap();
    v
}

#[test]
fn every_factor_of_the_jump_graph_responds_to_its_inputs() {
    // Both methods, with the apex, the whole goal and the projection's holds, on the simulated
    // jump: each factor's residual must change when some input moves (by up to 10 units, so
    // the hinges of the bounds are crossed too).
    let job = default_job();
    for method in [Collocation::HermiteSimpson, Collocation::Trapezoidal] {
        let settings = PlanSettings {
            steps_per_phase: 3,
            collocation: method,
            friction_cone: Some(0.9),
            ..PlanSettings::default()
        };
        let (phases, knots, sim) = initial_knots(&job, settings.mesh()).unwrap();
        let windows: Vec<(f64, f64)> = job
            .robot
            .actuation
            .actuators
            .iter()
            .map(|a| inflate_window(&a.valve).unwrap())
            .collect();
        let mut tg = assemble(&job.robot, &phases, &knots, &windows, &settings).unwrap();
        tg.add_apex(1e-2).unwrap();
        tg.add_height_goal(sim.max_root_height + 0.01, 1e-3).unwrap();
        tg.add_still_torso(1e-2).unwrap();
        tg.add_friction_cone(&job.robot.model, 0.9, 1e-4).unwrap();
        tg.hold_valves(&windows, 1e-6).unwrap();
        let mut kinds = std::collections::BTreeSet::new();
        for (i, f) in tg.graph.factors().iter().enumerate() {
            let mut r0 = vec![0.0; f.residual_dim()];
            f.evaluate(&tg.values, &mut r0).unwrap();
            let responds = f.keys().iter().any(|&k| {
                [1e-4, 1e-2, 1.0, 10.0, -1e-4, -1e-2, -1.0, -10.0].iter().any(|&d| {
                    let mut r = vec![0.0; f.residual_dim()];
                    f.evaluate(&perturbed(&tg.values, k, d), &mut r).is_ok()
                        && r.iter().zip(&r0).any(|(a, b)| (a - b).abs() > 1e-12 * (1.0 + b.abs()))
                })
            });
            assert!(responds, "factor #{i} ({}) ignores its inputs", f.kind());
            kinds.insert(f.kind());
        }
        let expected: &[&str] = match method {
            Collocation::HermiteSimpson => &[
                "pose_hermite_simpson",
                "valve_interval_mass",
                "goal_torso_twist",
                "friction_cone",
            ],
            Collocation::Trapezoidal => &["pose_trapezoid", "valve_step_mass", "liftoff_guard"],
        };
        for k in expected {
            assert!(kinds.contains(k), "{method:?}: no {k} in {kinds:?}");
        }
    }
}

#[test]
fn a_bare_evaluation_reports_every_factor_kind() {
    // The remaining error by kind that failure messages read covers the whole graph.
    let job = default_job();
    let settings = PlanSettings::default();
    let (phases, knots, _) = initial_knots(&job, settings.mesh()).unwrap();
    let w = vec![(0.0, 0.15); 4];
    let mut tg = assemble(&job.robot, &phases, &knots, &w, &settings).unwrap();
    let r = optimize(
        &tg.graph,
        &mut tg.values,
        LmParams {
            max_iterations: 0,
            ..LmParams::default()
        },
    )
    .unwrap();
    let total: usize = r.by_kind.iter().map(|k| k.factors).sum();
    assert_eq!(total, tg.graph.len());
}
