//! Everything a researcher wants to see at one recorded instant, recomputed from the state.

use super::contact_state::{ContactModes, FootMode};
use super::result::Sample;
use crate::description::scenario::Scenario;
use crate::model::{Robot, RobotWorkspace, robot_derivative};
use crate::multibody::{
    DynamicsError, Model, Workspace, center_of_mass, com_acceleration, com_velocity, forward_acceleration,
};
use crate::spatial::{Pose, angular, linear};
use nalgebra::Vector3;

/// One muscle at an instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MuscleObservation {
    /// Gauge pressure, Pa.
    pub pressure_gauge: f64,
    /// Air mass, kg.
    pub air_mass: f64,
    /// Air volume (with dead volume), m³.
    pub volume: f64,
    /// Contraction, m.
    pub contraction: f64,
    /// Force, N.
    pub force: f64,
    /// Net mass flow into the muscle, kg/s.
    pub mass_flow: f64,
    /// Tendon stretch, m.
    pub tendon_stretch: f64,
    /// Moment arm, m.
    pub moment_arm: f64,
}

/// The robot at an instant.
#[derive(Debug, Clone, PartialEq)]
pub struct Observation {
    /// Time, s.
    pub time: f64,
    /// Bit mask of the contacts on the ground.
    pub held: u32,
    /// Each contact's mode.
    pub modes: Vec<FootMode>,
    /// Joint angle, rate, acceleration and applied torque, in `Configuration::q` order.
    pub joints: Vec<[f64; 4]>,
    /// Per muscle (actuator order).
    pub muscles: Vec<MuscleObservation>,
    /// Tank gauge pressure (Pa) and air mass (kg).
    pub tank: (f64, f64),
    /// Root position (m) and roll-pitch-yaw (rad).
    pub root_position: Vector3<f64>,
    /// Root orientation as roll, pitch, yaw, rad.
    pub root_rpy: Vector3<f64>,
    /// Root body twist (ω, v).
    pub root_twist: [f64; 6],
    /// Centre-of-mass position and velocity, world.
    pub com: (Vector3<f64>, Vector3<f64>),
    /// Per contact: ground force on the robot (world) — zero when not held.
    pub contact_force: Vec<Vector3<f64>>,
    /// Per contact: world position of the contact point.
    pub contact_position: Vec<Vector3<f64>>,
    /// Per contact: world velocity of the contact point (its horizontal part is the slip), m/s.
    pub contact_velocity: Vec<Vector3<f64>>,
    /// Rate of change of the centre of mass's kinetic energy, W: m a_com · v_com.
    pub com_power: f64,
    /// Segments of every link from its joint to its end (child joint or contact point), x–z.
    pub segments: Vec<[Vector3<f64>; 2]>,
}

/// Recompute the full observation of a sample recorded in a run of `scenario` (its friction
/// coefficient and valve switching).
pub fn observe(
    robot: &Robot,
    rw: &mut RobotWorkspace,
    s: &Sample,
    scenario: &Scenario,
) -> Result<Observation, DynamicsError> {
    let model = &robot.model;
    let l = rw.layout;
    let mut modes = ContactModes::new(s.modes.len(), scenario.friction.check_coefficient());
    for (c, m) in s.modes.iter().enumerate() {
        modes.set(c, *m);
    }
    let mut dy = vec![0.0; l.len()];
    robot_derivative(
        robot,
        rw,
        s.time,
        scenario.valve_switching,
        &s.y,
        modes.stuck(),
        modes.sliding(),
        &mut dy,
    )?;
    let qdd: Vec<f64> = dy[l.v()..l.v() + l.nv].to_vec();
    let config = rw.config.clone();
    let v = rw.v.clone();
    forward_acceleration(model, &mut rw.ws, &config, &v, &qdd);
    let ws = &rw.ws;
    let joints = (0..model.nq)
        .map(|k| {
            let iv = model.v_of_q(k);
            [config.q[k], v[iv], qdd[iv], rw.tau[iv]]
        })
        .collect();
    let muscles = muscle_observations(robot, rw, s);
    let tank_mass = s.y[l.tank()];
    let tank_p = robot.actuation.tank.pressure(&robot.actuation.gas, tank_mass) - robot.actuation.gas.atmosphere;
    let root = ws.pose[0];
    let rpy = roll_pitch_yaw(&root);
    let tw = ws.twist[0];
    let com = center_of_mass(model, ws);
    let vcom = com_velocity(model, ws);
    let mtot = model.total_mass();
    let acom = com_acceleration(model, ws);
    let contact_position = rw.contact_position.clone();
    let segments = link_segments(model, ws);
    Ok(Observation {
        time: s.time,
        held: s.held(),
        modes: s.modes.clone(),
        joints,
        muscles,
        tank: (tank_p, tank_mass),
        root_position: root.trans,
        root_rpy: rpy,
        root_twist: [tw[0], tw[1], tw[2], tw[3], tw[4], tw[5]],
        com: (com, vcom),
        contact_force: rw.contact_force.clone(),
        contact_position,
        contact_velocity: rw.contact_velocity.clone(),
        com_power: mtot * acom.dot(&vcom),
        segments,
    })
}

/// Each muscle's state at the sample (gauge pressure, air, volume, contraction, force, flow).
fn muscle_observations(robot: &Robot, rw: &RobotWorkspace, s: &Sample) -> Vec<MuscleObservation> {
    let l = rw.layout;
    rw.actuators
        .iter()
        .enumerate()
        .map(|(i, a)| MuscleObservation {
            pressure_gauge: a.balance.pressure - robot.actuation.gas.atmosphere,
            air_mass: s.y[l.muscles() + i],
            volume: a.balance.volume,
            contraction: a.balance.contraction,
            force: a.balance.force,
            mass_flow: a.mass_rate,
            tendon_stretch: a.balance.stretch,
            moment_arm: a.transmission.moment_arm,
        })
        .collect()
}

/// Roll, pitch and yaw (x–y–z Euler angles) of a pose, rad.
pub fn roll_pitch_yaw(root: &Pose) -> Vector3<f64> {
    let r = root.rot;
    Vector3::new(
        r[(2, 1)].atan2(r[(2, 2)]),
        (-r[(2, 0)]).asin(),
        r[(1, 0)].atan2(r[(0, 0)]),
    )
}

/// Each link drawn from its frame origin to its first child's origin, or its contact point
/// (the root spans its children's origins: the torso between the hips), x–z.
fn link_segments(model: &Model, ws: &Workspace) -> Vec<[Vector3<f64>; 2]> {
    (0..model.n_links())
        .map(|i| {
            let a = ws.pose[i].trans;
            let b = if let Some(&c) = model.children[i].first() {
                if i == 0 && model.children[i].len() > 1 {
                    // The root spans its children's origins (the torso between the hips).
                    let last = *model.children[i].last().unwrap_or(&c);
                    return [ws.pose[c].trans, ws.pose[last].trans];
                }
                ws.pose[c].trans
            } else if let Some(ct) = model.contacts.iter().find(|ct| ct.link == i) {
                ws.pose[i].transform_point(&ct.point)
            } else {
                ws.pose[i].transform_point(&(model.links[i].inertia.com * 2.0))
            };
            [a, b]
        })
        .collect()
}

/// Angular and linear parts of a twist array (helpers for reports).
pub fn twist_parts(t: &[f64; 6]) -> (Vector3<f64>, Vector3<f64>) {
    let v = nalgebra::Vector6::from_column_slice(t);
    (angular(&v), linear(&v))
}
