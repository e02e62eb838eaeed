//! The jumping-robot set-up of the thesis' design studies (§6.3): a squat jump from a
//! static deep crouch with the torso about 7 cm above the ground, the 1.475 L tank at
//! 550 kPa gauge, every valve open from 0 to 150 ms, 4.5 cm pulleys, and the feet pinned to
//! the ground until liftoff as in the thesis' model (§5.1.3; the reference implementation's
//! simulator does the same).

use crate::model::Robot;
use crate::sim::{Friction, PreparedJump, Scenario, SimError, StartPose, prepare};
use crate::transmission::Pulley;
use crate::units::ATMOSPHERIC_PRESSURE;

/// Torso height of the study's start crouch above the ground, m (thesis §6.3: "approximately 7 cm").
pub const STUDY_TORSO_HEIGHT: f64 = 0.07;
/// Source pressure of the studies, Pa gauge (thesis §6.3).
pub const STUDY_SOURCE_GAUGE: f64 = 550e3;
/// Pulley radius of the stiffness and timing studies, m (thesis §6.3.1).
pub const STUDY_PULLEY_RADIUS: f64 = 0.045;
/// Largest tendon stiffness of the studies, N/m (10,000 N/cm, thesis §6.3.1).
pub const MAX_TENDON_STIFFNESS: f64 = 1e6;

/// The crouch angle θ that puts the torso at `height` above the ground: 2·0.55·cos θ = height.
pub fn crouch_for_torso_height(robot: &Robot, height: f64) -> f64 {
    let legs = robot.standing_height.max(1e-9);
    (height / legs).clamp(-1.0, 1.0).acos()
}

/// The study jump: the deep crouch, 550 kPa, 0–150 ms valves, 4.5 cm pulleys and the
/// given tendon stiffness (N/m) at every joint.
pub fn study_jump(robot: &Robot, tendon_stiffness: f64) -> Result<PreparedJump, SimError> {
    let mut robot = robot.clone();
    for a in &mut robot.actuation.actuators {
        a.transmission = Pulley::new(STUDY_PULLEY_RADIUS)
            .map_err(|e| SimError::Scenario(e.to_string()))?
            .into();
        a.tendon_stiffness = tendon_stiffness;
    }
    let joints: Vec<String> = robot.actuation.actuators.iter().map(|a| a.joint.clone()).collect();
    let names: Vec<&str> = joints.iter().map(String::as_str).collect();
    let mut scenario = Scenario::default_jump(&names);
    scenario.start = StartPose::Crouch(crouch_for_torso_height(&robot, STUDY_TORSO_HEIGHT));
    scenario.source_pressure = Some(STUDY_SOURCE_GAUGE + ATMOSPHERIC_PRESSURE);
    scenario.friction = Friction::Pinned;
    prepare(&robot, &scenario)
}
