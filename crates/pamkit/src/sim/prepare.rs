//! Setting a robot up for one scenario: the start pose on the ground, muscles attached
//! there unpressurized, valve schedules and source pressure.

use super::result::SimError;
use crate::description::scenario::{Scenario, StartPose};
use crate::model::{Robot, StateLayout};
use crate::multibody::{Configuration, Model, Workspace, forward_kinematics, ground_anchors, place_on_anchors};
use crate::robots::jumping;

/// A robot prepared for one scenario: valves set, muscles attached at the start pose.
#[derive(Debug, Clone, PartialEq)]
pub struct PreparedJump {
    /// The robot with valve schedules and attach angles set.
    pub robot: Robot,
    /// Initial state.
    pub y0: Vec<f64>,
    /// Scenario settings used by the run.
    pub scenario: Scenario,
    /// Contacts held at the start (bit c for contact c; all feet for a jump from the ground).
    pub start_held: u32,
}

impl PreparedJump {
    /// What about the job is allowed but probably not meant: no valve ever inflates, or a valve
    /// event falls after the time limit. Front ends print these and list them in their summaries.
    pub fn warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        let acts = &self.robot.actuation.actuators;
        let inflates = |a: &crate::actuation::Actuator| {
            a.valve
                .events()
                .iter()
                .any(|e| e.action == crate::pneumatics::ValveAction::Inflate && e.time < self.scenario.time_limit)
        };
        if !acts.is_empty() && !acts.iter().any(inflates) {
            out.push(
                "valves: no valve inflates before the time limit, so no muscle pulls (an empty or missing [valves] table?)"
                    .to_string(),
            );
        }
        for a in acts {
            if let Some(e) = a.valve.events().iter().find(|e| e.time >= self.scenario.time_limit) {
                out.push(format!(
                    "valves.{}: the {} at {} ms is at or after end.time_limit = {} ms and never happens",
                    a.name,
                    e.action.name(),
                    e.time * 1e3,
                    self.scenario.time_limit * 1e3
                ));
            }
        }
        let floating = self.robot.model.is_floating();
        if let Some(h) = self.scenario.rest.fall_height.filter(|&h| floating && h >= self.y0[2]) {
            out.push(format!(
                "end.fall_height = {h} m is not below the torso's start height, {:.3} m: the run counts as fallen at once",
                self.y0[2]
            ));
        }
        out
    }
}

/// Set up `robot` for `scenario`: place the start pose on the ground, attach the muscles
/// there unpressurized, set the valve schedules and the source pressure.
pub fn prepare(robot: &Robot, scenario: &Scenario) -> Result<PreparedJump, SimError> {
    let mut robot = robot.clone();
    let model = &robot.model;
    let mut ws = Workspace::new(model);
    let mut config = match &scenario.start {
        StartPose::Crouch(th) => {
            jumping::crouch(model, &mut ws, *th).map_err(|e| SimError::Scenario(format!("start.crouch: {e}")))?
        }
        StartPose::Joints(list) => start_from_joints(model, &mut ws, list)?,
    };
    // Rest the feet exactly on z = 0.
    forward_kinematics(model, &mut ws, &config);
    let lowest = model
        .contacts
        .iter()
        .map(|c| ws.pose[c.link].transform_point(&c.point).z)
        .fold(f64::INFINITY, f64::min);
    if lowest.is_finite() {
        config.base.trans.z -= lowest;
    }
    apply_scenario_actuation(&mut robot, scenario)?;
    robot.attach_at(&config);
    let layout = StateLayout::new(&robot.model, robot.actuation.actuators.len());
    let mut y0 = vec![0.0; layout.len()];
    layout.set_configuration(&mut y0, &config);
    for i in 0..layout.na {
        y0[layout.muscles() + i] = robot.actuation.initial_muscle_mass(i);
    }
    y0[layout.tank()] = robot.actuation.initial_tank_mass();
    // Finite inputs can still overflow here (a 1e308 m³ tank holds infinite air): refuse them
    // rather than integrate infinities.
    if let Some(k) = y0.iter().position(|x| !x.is_finite()) {
        let what = if k == layout.tank() {
            "the tank's air mass (from the source volume and pressure)"
        } else if k >= layout.muscles() {
            "a muscle's air mass (from its volume and dead volume)"
        } else {
            "the start pose"
        };
        return Err(SimError::Scenario(format!(
            "{what} is {} at the start: check the actuation and scenario values",
            y0[k]
        )));
    }
    let nc = robot.model.contacts.len();
    if nc > 32 {
        return Err(SimError::Scenario(format!(
            "the robot has {nc} contact points; the simulator handles at most 32"
        )));
    }
    let start_held = (0..nc).fold(0, |m, c| m | (1u32 << c));
    Ok(PreparedJump {
        robot,
        y0,
        scenario: scenario.clone(),
        start_held,
    })
}

/// The start pose from named joint angles, centred over the standing feet's places; the feet
/// may stand wider or narrower than there, but all of them must reach the ground together.
fn start_from_joints(model: &Model, ws: &mut Workspace, list: &[(String, f64)]) -> Result<Configuration, SimError> {
    let mut c = model.neutral();
    for (name, angle) in list {
        let k = model.joint_index(name).and_then(|j| model.q_index[j]).ok_or_else(|| {
            SimError::Scenario(format!(
                "start.joints.{name}: not a moving joint of the robot (joints: {})",
                model.q_names().join(", ")
            ))
        })?;
        c.q[k] = *angle;
    }
    let anchors = ground_anchors(model, ws);
    let all: Vec<usize> = (0..model.contacts.len()).collect();
    place_on_anchors(model, ws, &mut c, &all, &anchors);
    forward_kinematics(model, ws, &c);
    let heights: Vec<f64> = model
        .contacts
        .iter()
        .map(|k| ws.pose[k.link].transform_point(&k.point).z)
        .collect();
    let spread =
        heights.iter().fold(f64::NEG_INFINITY, |m, &z| m.max(z)) - heights.iter().fold(f64::INFINITY, |m, &z| m.min(z));
    if spread > 1e-6 {
        return Err(SimError::Scenario(format!(
            "start.joints: with the torso level this pose holds one foot {spread:.4} m above another; a jump starts with every foot on the ground"
        )));
    }
    Ok(c)
}

/// The scenario's valve schedules (by actuator name) and source pressure, written into the robot.
fn apply_scenario_actuation(robot: &mut Robot, scenario: &Scenario) -> Result<(), SimError> {
    for (joint, schedule) in &scenario.valves {
        let a = robot
            .actuation
            .actuators
            .iter_mut()
            .find(|a| &a.name == joint)
            .ok_or_else(|| SimError::Scenario(format!("valves.{joint}: no actuator (muscle) has that name")))?;
        a.valve = schedule.clone();
    }
    if let Some(p) = scenario.source_pressure {
        robot.actuation.source_pressure = p;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_start_state_that_overflows_is_an_error() {
        // Found by the fuzz tests: `[source] volume = 1e308` read fine but held infinite air.
        let mut robot = Robot::jumping_robot().unwrap();
        let joints: Vec<String> = robot.actuation.actuators.iter().map(|a| a.name.clone()).collect();
        let names: Vec<&str> = joints.iter().map(String::as_str).collect();
        let scenario = Scenario::default_jump(&names);
        assert!(prepare(&robot, &scenario).is_ok());
        robot.actuation.tank.volume = 1e308;
        let e = prepare(&robot, &scenario).unwrap_err().to_string();
        assert!(e.contains("tank") && e.contains("inf"), "{e}");
    }
}
