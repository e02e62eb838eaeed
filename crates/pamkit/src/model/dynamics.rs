//! Continuous dynamics of the whole robot in one contact mode: pneumatics → muscles →
//! joint torques → constrained rigid-body dynamics (thesis Figs. 4.1, 5.3–5.4).

use super::robot::Robot;
use super::state::StateLayout;
use crate::actuation::{ActuatorOutput, Switching, actuation_update};
use crate::multibody::{
    Configuration, DynamicsError, Slide, Workspace, frictional_forward_dynamics, ground_forces, point_velocity,
};
use crate::spatial::{angular, linear};
use nalgebra::Vector3;

/// Preallocated buffers and the last evaluation's by-products (forces, guards).
#[derive(Debug, Clone)]
pub struct RobotWorkspace {
    /// Multibody buffers.
    pub ws: Workspace,
    /// State layout.
    pub layout: StateLayout,
    /// Configuration unpacked from the state.
    pub config: Configuration,
    /// Velocity unpacked from the state.
    pub v: Vec<f64>,
    /// Generalised forces applied (joint torques from the actuators).
    pub tau: Vec<f64>,
    /// Actuated joint angles and rates.
    q_act: Vec<f64>,
    qd_act: Vec<f64>,
    /// Bi-articular muscles' second joint angles (0 for the others).
    q2_act: Vec<f64>,
    /// Muscle air masses unpacked from the state.
    muscle_mass: Vec<f64>,
    /// Per-actuator results of the last evaluation.
    pub actuators: Vec<ActuatorOutput>,
    /// Per contact: world ground force on the robot (x, y, z) when held, else zero.
    pub contact_force: Vec<Vector3<f64>>,
    /// Per contact: world position of the contact point, m.
    pub contact_position: Vec<Vector3<f64>>,
    /// Per contact: world velocity of the contact point, m/s (its horizontal part is the slip).
    pub contact_velocity: Vec<Vector3<f64>>,
    /// Per contact: height of the contact point above the ground, m.
    pub contact_height: Vec<f64>,
    /// Per contact: vertical velocity of the contact point, m/s.
    pub contact_vz: Vec<f64>,
    /// Vertical velocity of the root's centre of mass, m/s.
    pub root_vz: f64,
}

impl RobotWorkspace {
    /// Buffers for `robot`.
    pub fn new(robot: &Robot) -> Self {
        let model = &robot.model;
        let na = robot.actuation.actuators.len();
        let nc = model.contacts.len();
        Self {
            ws: Workspace::new(model),
            layout: StateLayout::new(model, na),
            config: model.neutral(),
            v: vec![0.0; model.nv],
            tau: vec![0.0; model.nv],
            q_act: vec![0.0; na],
            qd_act: vec![0.0; na],
            q2_act: vec![0.0; na],
            muscle_mass: vec![0.0; na],
            actuators: vec![ActuatorOutput::default(); na],
            contact_force: vec![Vector3::zeros(); nc],
            contact_position: vec![Vector3::zeros(); nc],
            contact_velocity: vec![Vector3::zeros(); nc],
            contact_height: vec![0.0; nc],
            contact_vz: vec![0.0; nc],
            root_vz: 0.0,
        }
    }
}

/// dy/dt of the robot state `y` at time `t` with the `stuck` contacts held fixed and the
/// `sliding` ones on the ground with Coulomb friction. Valves are read at `valve_time` (the
/// integrator keeps it inside the current step so a step never straddles a switch). Fills
/// the by-products in `rw`. Allocation-free.
#[allow(clippy::too_many_arguments)]
pub fn robot_derivative(
    robot: &Robot,
    rw: &mut RobotWorkspace,
    valve_time: f64,
    switching: Switching,
    y: &[f64],
    stuck: &[usize],
    sliding: &[Slide],
    dy: &mut [f64],
) -> Result<(), DynamicsError> {
    let l = rw.layout;
    let model = &robot.model;
    l.configuration(y, &mut rw.config);
    rw.v.copy_from_slice(&y[l.v()..l.v() + l.nv]);
    for (i, (&qi, &vi)) in robot.actuator_q.iter().zip(&robot.actuator_v).enumerate() {
        rw.q_act[i] = rw.config.q[qi];
        rw.qd_act[i] = rw.v[vi];
        rw.muscle_mass[i] = y[l.muscles() + i];
        rw.q2_act[i] = robot.actuator_second[i].map_or(0.0, |(_, q2)| rw.config.q[q2]);
    }
    let tank_rate = actuation_update(
        &robot.actuation,
        valve_time,
        switching,
        y[l.tank()],
        &rw.muscle_mass,
        &rw.q_act,
        &rw.qd_act,
        &rw.q2_act,
        &mut rw.actuators,
    );
    rw.tau.fill(0.0);
    for (i, &vi) in robot.actuator_v.iter().enumerate() {
        rw.tau[vi] += rw.actuators[i].joint_torque;
        if let Some((v2, _)) = robot.actuator_second[i] {
            rw.tau[v2] += rw.actuators[i].second_joint_torque;
        }
    }
    frictional_forward_dynamics(model, &mut rw.ws, &rw.config, &rw.v, &rw.tau, stuck, sliding)?;
    // Kinematics: ṗ = R v_lin, q̇uat = ½ q ⊗ (0, ω), joint positions by their rates.
    let ws = &rw.ws;
    let root = ws.pose[0];
    let tw = ws.twist[0];
    let p_dot = root.rot * linear(&tw);
    let w = angular(&tw);
    let (qw, qx, qy, qz) = (y[3], y[4], y[5], y[6]);
    dy[0..3].copy_from_slice(p_dot.as_slice());
    dy[3] = 0.5 * (-qx * w.x - qy * w.y - qz * w.z);
    dy[4] = 0.5 * (qw * w.x + qy * w.z - qz * w.y);
    dy[5] = 0.5 * (qw * w.y + qz * w.x - qx * w.z);
    dy[6] = 0.5 * (qw * w.z + qx * w.y - qy * w.x);
    for k in 0..l.nq {
        dy[l.q() + k] = rw.v[model.v_of_q(k)];
    }
    dy[l.v()..l.v() + l.nv].copy_from_slice(ws.qdd.as_slice());
    let mut vented = 0.0;
    for (i, a) in rw.actuators.iter().enumerate() {
        dy[l.muscles() + i] = a.mass_rate;
        vented += a.flow_to_vent;
    }
    dy[l.tank()] = tank_rate;
    dy[l.vented()] = vented;
    // By-products: ground forces, contact positions and velocities, root vertical velocity.
    ground_forces(model, ws, stuck, sliding, &mut rw.contact_force);
    for (c, contact) in model.contacts.iter().enumerate() {
        let pose = &ws.pose[contact.link];
        let p = pose.transform_point(&contact.point);
        let vel = point_velocity(pose, &ws.twist[contact.link], &contact.point);
        rw.contact_position[c] = p;
        rw.contact_velocity[c] = vel;
        rw.contact_height[c] = p.z;
        rw.contact_vz[c] = vel.z;
    }
    rw.root_vz = point_velocity(&root, &tw, &model.links[0].inertia.com).z;
    Ok(())
}
