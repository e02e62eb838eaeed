//! Assembling a robot from its description (SDF/URDF) and its actuation file.

use crate::actuation::Actuation;
use crate::description::DescriptionError;
use crate::description::actuation::{ActuationError, builtin_actuation};
use crate::multibody::{Configuration, Model, Workspace, forward_kinematics};
use crate::robots::jumping;

/// Why a robot could not be assembled.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RobotError {
    /// The robot description failed to load.
    #[error(transparent)]
    Description(#[from] DescriptionError),
    /// The actuation file failed to load.
    #[error(transparent)]
    Actuation(#[from] ActuationError),
    /// An actuator names a joint the robot does not have (or one that does not move).
    #[error(
        "actuator {index} drives joint \"{joint}\", which is not a revolute or prismatic joint of the robot (joints: {known})"
    )]
    UnknownJoint {
        /// Actuator index.
        index: usize,
        /// The joint name.
        joint: String,
        /// The robot's moving joints.
        known: String,
    },
    /// The robot must float (it jumps).
    #[error("the robot's root link \"{0}\" is fixed to the world: a jumping robot needs a floating base")]
    NotFloating(String),
}

/// A robot ready to simulate.
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    /// Rigid-body model (its contacts are the feet).
    pub model: Model,
    /// Muscles, tubes, valves and the tank.
    pub actuation: Actuation,
    /// Index in `v` of each actuator's joint.
    pub actuator_v: Vec<usize>,
    /// Index in `Configuration::q` of each actuator's joint.
    pub actuator_q: Vec<usize>,
    /// Indices in `v` and `Configuration::q` of each bi-articular actuator's second joint.
    pub actuator_second: Vec<Option<(usize, usize)>>,
    /// Height of the root link above the lowest contact in the home pose, m (1.1 m for the
    /// jumping robot: the reference for jump height, thesis ch. 5).
    pub standing_height: f64,
}

impl Robot {
    /// Join a model and its actuation, checking that every actuator's joint exists.
    pub fn new(model: Model, actuation: Actuation) -> Result<Robot, RobotError> {
        if !model.is_floating() {
            return Err(RobotError::NotFloating(model.links[0].name.clone()));
        }
        let mut actuator_v = Vec::new();
        let mut actuator_q = Vec::new();
        let mut actuator_second = Vec::new();
        for (i, a) in actuation.actuators.iter().enumerate() {
            let q_of = |joint: &str| {
                model
                    .joint_index(joint)
                    .and_then(|j| model.q_index[j])
                    .ok_or_else(|| RobotError::UnknownJoint {
                        index: i,
                        joint: joint.to_string(),
                        known: model.q_names().join(", "),
                    })
            };
            let q = q_of(&a.joint)?;
            actuator_q.push(q);
            actuator_v.push(model.v_of_q(q));
            let second = match &a.second {
                Some(s) => {
                    let q2 = q_of(&s.joint)?;
                    Some((model.v_of_q(q2), q2))
                }
                None => None,
            };
            actuator_second.push(second);
        }
        let mut ws = Workspace::new(&model);
        forward_kinematics(&model, &mut ws, &model.neutral());
        let ground = model
            .contacts
            .iter()
            .map(|c| ws.pose[c.link].transform_point(&c.point).z)
            .fold(f64::INFINITY, f64::min);
        let standing_height = if ground.is_finite() {
            ws.pose[0].trans.z - ground
        } else {
            0.0
        };
        Ok(Robot {
            model,
            actuation,
            actuator_v,
            actuator_q,
            actuator_second,
            standing_height,
        })
    }

    /// The built-in jumping robot with its built-in actuation.
    pub fn jumping_robot() -> Result<Robot, RobotError> {
        Robot::new(jumping::model()?, builtin_actuation("jumping_robot")?)
    }

    /// The built-in jumping robot with one bi-articular hip–knee muscle per leg added.
    pub fn jumping_biarticular() -> Result<Robot, RobotError> {
        Robot::new(jumping::model()?, builtin_actuation("jumping_biarticular")?)
    }

    /// The built-in jumping robot with a stop at the straight pose on every joint
    /// (`models/jumping_stops.toml`): the legs neither hyperextend nor cross in the air.
    pub fn jumping_stops() -> Result<Robot, RobotError> {
        Robot::new(jumping::model()?, builtin_actuation("jumping_stops")?)
    }

    /// Attach every muscle taut at `config`: zero contraction and tendon stretch there.
    pub fn attach_at(&mut self, config: &Configuration) {
        for (i, a) in self.actuation.actuators.iter_mut().enumerate() {
            a.attach_angle = config.q[self.actuator_q[i]];
            if let (Some(s), Some((_, q2))) = (a.second.as_mut(), self.actuator_second[i]) {
                s.attach_angle = config.q[q2];
            }
        }
    }
}
