//! The jumping-robot set-up of the thesis' design studies (§6.3): a squat jump from a
//! static deep crouch with the torso about 7 cm above the ground, the 1.475 L tank at
//! 550 kPa gauge, every valve open from 0 to 150 ms, 4.5 cm pulleys, and the feet pinned to
//! the ground until liftoff as in the thesis' model (§5.1.3; the reference implementation's
//! simulator does the same).

use super::objective::{Constraints, Objective};
use super::problem::{DesignProblem, Evaluation};
use super::variables::DesignVariable;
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
/// given tendon stiffness (N/m) at every joint ([`StudySetup::thesis`]).
pub fn study_jump(robot: &Robot, tendon_stiffness: f64) -> Result<PreparedJump, SimError> {
    StudySetup::thesis(robot).jump(tendon_stiffness)
}

/// What a design study runs on: the robot, the study jump's scenario, the pulley the fixed
/// studies use and what "jump height" means. [`StudySetup::thesis`] is the thesis' set-up;
/// the ch. 6 ablation changes one field at a time.
#[derive(Debug, Clone, PartialEq)]
pub struct StudySetup {
    /// The robot as built: its tendon stiffness is the studies' "true" stiffness.
    pub robot: Robot,
    /// The study jump's start, valves (0–150 ms), source pressure, contact and end.
    pub scenario: Scenario,
    /// Pulley radius of every joint in the study jump, m (thesis §6.3.1: 4.5 cm).
    pub pulley_radius: f64,
    /// The height the studies maximise (thesis: the torso apex above standing).
    pub objective: Objective,
}

impl StudySetup {
    /// The thesis' §6.3 set-up on `robot`: the crouch with the torso 7 cm up, 550 kPa gauge,
    /// every valve 0–150 ms, 4.5 cm pulleys, pinned feet, jump height = torso apex − standing.
    pub fn thesis(robot: &Robot) -> StudySetup {
        let names: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
        let mut scenario = Scenario::default_jump(&names);
        scenario.start = StartPose::Crouch(crouch_for_torso_height(robot, STUDY_TORSO_HEIGHT));
        scenario.source_pressure = Some(STUDY_SOURCE_GAUGE + ATMOSPHERIC_PRESSURE);
        scenario.friction = Friction::Pinned;
        StudySetup {
            robot: robot.clone(),
            scenario,
            pulley_radius: STUDY_PULLEY_RADIUS,
            objective: Objective::JumpHeight,
        }
    }

    /// The robot's own tendon stiffness (its first actuator's), N/m: what the thesis calls the
    /// true stiffness (8.2 kN/m for the built-in robot, read from its actuation file).
    pub fn true_stiffness(&self) -> f64 {
        self.robot
            .actuation
            .actuators
            .first()
            .map_or(f64::NAN, |a| a.tendon_stiffness)
    }

    /// The study jump with `tendon_stiffness` (N/m) and the set-up's pulley at every joint (both
    /// joints of a bi-articular muscle).
    pub fn jump(&self, tendon_stiffness: f64) -> Result<PreparedJump, SimError> {
        let mut robot = self.robot.clone();
        let pulley = Pulley::new(self.pulley_radius).map_err(|e| SimError::Scenario(e.to_string()))?;
        for a in &mut robot.actuation.actuators {
            a.transmission = pulley.clone().into();
            if let Some(s) = a.second.as_mut() {
                s.transmission = pulley.clone().into();
            }
            a.tendon_stiffness = tendon_stiffness;
        }
        prepare(&robot, &self.scenario)
    }

    /// A design problem on the study jump: `variables` change it, the set-up's objective scores it.
    pub fn problem(&self, tendon_stiffness: f64, variables: Vec<DesignVariable>) -> Result<DesignProblem, SimError> {
        Ok(DesignProblem {
            base: self.jump(tendon_stiffness)?,
            variables,
            objective: self.objective,
            constraints: Constraints::default(),
        })
    }

    /// The height of an evaluated design by the set-up's objective (NaN without liftoff), m.
    pub fn height(&self, e: &Evaluation) -> f64 {
        if !e.lifted_off {
            return f64::NAN;
        }
        match self.objective {
            Objective::ComRise => e.com_rise,
            _ => e.jump_height,
        }
    }
}
