//! Muscle-driven joints fed by one source tank (thesis Fig. 4.1, Fig. 5.4): valve and
//! tube flow into each muscle, the muscle–tendon balance, the transmission and the joint's
//! own spring and damping, turned into joint torques.

pub mod update;

pub use update::*;

use crate::muscle::Muscle;
use crate::pneumatics::{Gas, Tank, Tube, ValveSchedule};
use crate::transmission::{JointLoads, Transmission};

/// One muscle acting on one joint, or on two (bi-articular: [`Actuator::second`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Actuator {
    /// The actuator's name: its valve key and output columns (the joint's name unless the
    /// actuation file names it).
    pub name: String,
    /// Name of the driven joint (as in the robot description).
    pub joint: String,
    /// The muscle.
    pub muscle: Muscle,
    /// Series tendon stiffness k, N/m (thesis Eq. 6.12).
    pub tendon_stiffness: f64,
    /// Pulley, cam or lever.
    pub transmission: Transmission,
    /// Antagonistic spring and viscous damping at the joint.
    pub loads: JointLoads,
    /// +1 when the muscle drives the joint toward negative angles (its path lengthens as the
    /// joint angle grows), −1 when it drives toward positive angles.
    pub stretch_sign: f64,
    /// Joint angle at which the muscle is attached taut (zero contraction and stretch), rad.
    pub attach_angle: f64,
    /// Valve-to-muscle tube (also the vent path).
    pub tube: Tube,
    /// When the valve inflates, seals and vents.
    pub valve: ValveSchedule,
    /// A second joint the muscle spans (a bi-articular muscle), or `None`.
    pub second: Option<JointSpan>,
}

/// The second joint a bi-articular muscle crosses: its own transmission and direction. The
/// muscle's path lengthening is the sum over both joints, and its tension turns both
/// (virtual work); passive loads stay with the first joint.
#[derive(Debug, Clone, PartialEq)]
pub struct JointSpan {
    /// Name of the joint (as in the robot description).
    pub joint: String,
    /// Pulley, cam or lever at this joint.
    pub transmission: Transmission,
    /// As [`Actuator::stretch_sign`], at this joint.
    pub stretch_sign: f64,
    /// As [`Actuator::attach_angle`], at this joint, rad.
    pub attach_angle: f64,
}

impl JointSpan {
    /// Transmission angle θ = s·(q − q_attach) at this joint (positive stretches the muscle).
    #[inline]
    pub fn transmission_angle(&self, q: f64) -> f64 {
        self.stretch_sign * (q - self.attach_angle)
    }
}

impl Actuator {
    /// Transmission angle θ = s·(q − q_attach) of joint angle `q` (positive stretches the muscle).
    #[inline]
    pub fn transmission_angle(&self, q: f64) -> f64 {
        self.stretch_sign * (q - self.attach_angle)
    }
}

/// The whole pneumatic actuation of a robot.
#[derive(Debug, Clone, PartialEq)]
pub struct Actuation {
    /// The working gas (temperature, viscosity, atmosphere).
    pub gas: Gas,
    /// The shared source tank.
    pub tank: Tank,
    /// Initial tank pressure, Pa absolute.
    pub source_pressure: f64,
    /// Sigmoid time constant of the valve model used for planning, s (thesis Eq. 5.13).
    pub valve_time_constant: f64,
    /// The actuators (muscles), each with a unique name.
    pub actuators: Vec<Actuator>,
}

impl Actuation {
    /// Initial tank air mass, kg.
    pub fn initial_tank_mass(&self) -> f64 {
        self.tank.mass_at(&self.gas, self.source_pressure)
    }

    /// Air mass of an unpressurized muscle attached taut (zero contraction), kg.
    pub fn initial_muscle_mass(&self, i: usize) -> f64 {
        let v = self.actuators[i].muscle.volume(0.0).0;
        self.gas.mass(self.gas.atmosphere, v)
    }
}
