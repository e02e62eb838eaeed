//! The planner's output formats, for any front end: `plan.json` (targets, valve times,
//! phases, the solver's report) and the planned trajectory per knot, as numbers and as CSV.

use super::assemble::SLACK_CONTRACTION_SIGMA;
use super::solve::JumpPlan;
use crate::plan::graph::GraphError;
use crate::sim::{LOADED_FRACTION, PreparedJump};
use crate::units::abs_to_gauge;
use serde_json::json;
use std::fmt::Write as _;

/// The planned trajectory at the knots, SI (pressures gauge).
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedTrajectory {
    /// Knot times, s.
    pub time: Vec<f64>,
    /// Torso (root) height, m.
    pub torso_height: Vec<f64>,
    /// Torso (root) world x, m (a forward jump's travel is its change).
    pub torso_x: Vec<f64>,
    /// The actuated joints, each once, in the order their first muscle comes (a bi-articular
    /// muscle's joints are those of other muscles too).
    pub joint_angle: Vec<PlannedJoint>,
    /// Per actuator, its muscle pressure at each knot, Pa gauge.
    pub muscle_pressure_gauge: Vec<Vec<f64>>,
    /// Source-tank pressure at each knot, Pa gauge.
    pub tank_pressure_gauge: Vec<f64>,
}

/// One joint's planned angles.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedJoint {
    /// Joint name.
    pub name: String,
    /// Its index among the model's joint positions.
    pub q: usize,
    /// Its angle at each knot, rad.
    pub angle: Vec<f64>,
}

impl PlannedTrajectory {
    /// Read the solved graph's knots of `plan` for the robot of `job`.
    pub fn of(plan: &JumpPlan, job: &PreparedJump) -> Result<Self, GraphError> {
        let n = job.robot.actuator_q.len();
        let names = job.robot.model.q_names();
        let mut joints: Vec<usize> = Vec::with_capacity(n);
        for &q in &job.robot.actuator_q {
            if !joints.contains(&q) {
                joints.push(q);
            }
        }
        let mut t = Self {
            time: Vec::new(),
            torso_height: Vec::new(),
            torso_x: Vec::new(),
            joint_angle: joints
                .iter()
                .map(|&q| PlannedJoint {
                    name: names[q].to_string(),
                    q,
                    angle: Vec::new(),
                })
                .collect(),
            muscle_pressure_gauge: vec![Vec::new(); n],
            tank_pressure_gauge: Vec::new(),
        };
        let v = &plan.graph.values;
        for k in &plan.graph.knots {
            t.time.push(v.scalar(k.time)?);
            let torso = v.pose(k.rigid.pose[0])?.trans;
            t.torso_height.push(torso.z);
            t.torso_x.push(torso.x);
            for j in &mut t.joint_angle {
                j.angle.push(v.scalar(k.rigid.q[j.q])?);
            }
            for (i, m) in k.muscles.iter().enumerate() {
                t.muscle_pressure_gauge[i].push(abs_to_gauge(v.scalar(m.pressure)?));
            }
            t.tank_pressure_gauge.push(abs_to_gauge(v.scalar(k.tank_pressure)?));
        }
        Ok(t)
    }

    /// `planned_trajectory.csv`: time, torso height and x, then each actuated joint's angle (deg)
    /// and each muscle's pressure (kPa gauge, under the `muscles`' names), then the tank's.
    pub fn csv(&self, muscles: &[String]) -> String {
        let mut header = vec![
            "time_s".to_string(),
            "torso_height_m".to_string(),
            "torso_x_m".to_string(),
        ];
        header.extend(self.joint_angle.iter().map(|j| format!("{}_angle_deg", j.name)));
        header.extend(muscles.iter().map(|m| format!("{m}_pressure_kPa")));
        header.push("tank_pressure_kPa".into());
        let mut s = header.join(",");
        s.push('\n');
        for k in 0..self.time.len() {
            let _ = write!(s, "{},{},{}", self.time[k], self.torso_height[k], self.torso_x[k]);
            for j in &self.joint_angle {
                let _ = write!(s, ",{}", j.angle[k].to_degrees());
            }
            for p in &self.muscle_pressure_gauge {
                let _ = write!(s, ",{}", p[k] * 1e-3);
            }
            let _ = writeln!(s, ",{}", self.tank_pressure_gauge[k] * 1e-3);
        }
        s
    }
}

/// `plan.json`: the target, the sink time (0 s but for a countermovement), planned and
/// simulated heights, a forward jump's travel (target, planned, simulated; null for the
/// others), the verification run's friction, the same valve times on the scenario's own feet
/// and run on through the landing (`landing`: landed, fallen or still moving, null without a
/// touchdown),
/// the valve windows under the `joints`' names (the first window's times, and every window
/// with its action), the phases and the solver's report.
pub fn plan_json(plan: &JumpPlan, joints: &[String], job: &PreparedJump) -> serde_json::Value {
    let r = &plan.report;
    json!({
        "target_height_m": plan.target_height,
        "sink_s": plan.settings.sink,
        "latest_opening_s": plan.settings.latest_opening.min(plan.settings.horizon),
        "planned_height_m": plan.planned_height,
        "simulated_height_m": plan.simulated_height,
        "travel": plan.travel.map(|t| json!({"target_m": t.target, "planned_m": t.planned, "simulated_m": t.simulated})),
        "friction_demand": plan.verification.friction_demand(),
        "friction_demand_rule": format!("largest |tangential|/normal force of the pinned feet while the normal force exceeds {} % of the robot's weight", LOADED_FRACTION * 100.0),
        "feet_slip_at_scenario_friction": plan.verification.slipped(job.scenario.friction.check_coefficient()),
        "on_scenario_feet": {
            "friction": job.scenario.friction.describe(),
            "jump_height_m": plan.on_scenario_feet.jump_height,
            "travel_m": super::forward::travel_of(&plan.on_scenario_feet),
            "largest_slide_m": plan.on_scenario_feet.largest_slide(),
            "end": plan.on_scenario_feet.end.name(),
        },
        "landing": {
            "outcome": plan.landing.landing().map(|o| o.name()),
            "end": plan.landing.end.name(),
            "end_s": plan.landing.end_time,
            "touchdown_s": plan.landing.flights.first().and_then(|f| f.touchdown),
            "torso_height_m": plan.landing.end_root_height,
            "tilt_deg": plan.landing.end_tilt.to_degrees(),
            "peak_normal_force_after_touchdown_N": plan.landing.peak_landing_force,
        },
        "valves": joints.iter().zip(plan.valve_windows()).map(|(j, w)| json!({
            "joint": j,
            "open_s": w.first().map(|x| x.1),
            "close_s": w.first().map(|x| x.2),
            "windows": w.iter().map(|(a, o, c)| json!({"action": a.name(), "open_s": o, "close_s": c})).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
        "phases": plan.phases.iter().map(|(h, d)| json!({"contacts_held": h, "duration_s": d})).collect::<Vec<_>>(),
        "graph_vs_simulation_m": plan.planned_height - plan.simulated_height,
        "tie_breaks": tie_breaks(plan).iter().map(|(what, sigma, unit)| json!({"prior": what, "sigma": sigma, "unit": unit})).collect::<Vec<_>>(),
        "time_shares": {
            "linearize": plan.timing.shares()[0],
            "factorize": plan.timing.shares()[1],
            "build": plan.timing.shares()[2],
            "simulate": plan.timing.shares()[3],
        },
        "solver": {
            "symbolic_analyses": plan.symbolic_analyses,
            "converged": plan.dynamics_satisfied,
            "solves": plan.solves,
            "termination": r.termination.to_string(),
            "iterations": r.iterations,
            "initial_error": r.initial_error,
            "final_error": r.final_error,
            "time_s": r.time.as_secs_f64(),
            "variables": plan.size.0,
            "factors": plan.size.1,
            "remaining_by_factor_kind": r.by_kind.iter().map(|k| json!({"kind": k.kind, "factors": k.factors, "error": k.error, "max_abs_whitened": k.max_abs_whitened})).collect::<Vec<_>>(),
        },
    })
}

/// The plan's tie-break priors — the weak priors that choose among the plans the goal allows —
/// as (what, σ, unit), for its report.
pub fn tie_breaks(plan: &JumpPlan) -> Vec<(String, f64, &'static str)> {
    vec![
        (
            if plan.settings.valve_slots.is_empty() {
                format!("each valve opening toward {} s", plan.settings.sink)
            } else {
                format!("each valve's first opening toward {} s", plan.settings.sink)
            },
            plan.settings.open_prior_sigma,
            "s",
        ),
        (
            if plan.settings.valve_slots.is_empty() {
                "the valve groups' close times toward each other".into()
            } else {
                "the valve groups' close times of each window toward each other".into()
            },
            plan.settings.open_prior_sigma,
            "s",
        ),
        (
            "each muscle's contraction toward its simulated value (only a slack muscle's is free)".into(),
            SLACK_CONTRACTION_SIGMA,
            "m",
        ),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Robot;
    use crate::plan::jump::assemble::PlanSettings;
    use crate::plan::jump::solve::{plan_jump, planner_lm};
    use crate::sim::{Scenario, prepare};

    #[test]
    fn the_outputs_hold_the_plan() {
        let robot = Robot::jumping_robot().unwrap();
        let joints: Vec<String> = robot.actuation.actuators.iter().map(|a| a.name.clone()).collect();
        let names: Vec<&str> = joints.iter().map(String::as_str).collect();
        let job = prepare(&robot, &Scenario::default_jump(&names)).unwrap();
        let settings = PlanSettings {
            target_height: 0.12,
            ..PlanSettings::default()
        };
        let plan = plan_jump(&job, &settings, planner_lm(40)).unwrap();
        let j = plan_json(&plan, &joints, &job);
        assert_eq!(j["target_height_m"], 0.12);
        assert_eq!(j["simulated_height_m"], plan.simulated_height);
        assert_eq!(j["valves"][0]["open_s"], plan.windows[0].0);
        assert_eq!(j["solver"]["variables"], plan.size.0);
        let t = PlannedTrajectory::of(&plan, &job).unwrap();
        assert_eq!(t.time.len(), plan.graph.knots.len());
        assert!(t.time.windows(2).all(|w| w[0] < w[1]), "knot times increase");
        let standing = plan.initial.max_root_height - plan.initial.jump_height;
        let last = t.torso_height.last().unwrap() - standing;
        assert!(
            (last - plan.planned_height).abs() < 1e-12,
            "the last knot is the planned apex"
        );
        let csv = t.csv(&joints);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), t.time.len() + 1);
        assert!(lines.iter().all(|l| l.split(',').count() == 4 + 2 * joints.len()));
        assert!(lines[0].starts_with("time_s,torso_height_m,torso_x_m,knee_r_angle_deg"));
        assert!(j["travel"].is_null(), "a jump to the apex has no travel goal");
        // The same valve times on the default scenario's Coulomb feet jump within millimetres.
        assert_eq!(j["on_scenario_feet"]["friction"], "Coulomb μ = 0.9");
        let coulomb = j["on_scenario_feet"]["jump_height_m"].as_f64().unwrap();
        assert!((coulomb - plan.simulated_height).abs() < 5e-3, "{coulomb}");
        assert!(j["on_scenario_feet"]["travel_m"].is_null(), "stopped at the apex");
    }
}
