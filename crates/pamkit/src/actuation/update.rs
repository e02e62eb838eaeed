//! One evaluation of the actuation: flows, muscle states and joint torques at an instant.

use super::Actuation;
use crate::muscle::{TendonBalance, tendon_balance};
use crate::pneumatics::tube_mass_flow;
use crate::transmission::TransmissionState;

/// How valve switching is modelled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Switching {
    /// Instantaneous switches (simulation).
    Hard,
    /// Sigmoid blend with the actuation's time constant (planning, thesis Eqs. 5.12–5.13).
    Sigmoid,
}

/// The state of one actuator at an instant (also carries warm starts between calls).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ActuatorOutput {
    /// Muscle–tendon balance (contraction, pressure, volume, force).
    pub balance: TendonBalance,
    /// Transmission state at the current angle.
    pub transmission: TransmissionState,
    /// Transmission angle θ (from the attach pose, positive stretches the muscle), rad.
    pub theta: f64,
    /// Flow from the tank into the muscle, kg/s.
    pub flow_from_tank: f64,
    /// Flow from the muscle to atmosphere, kg/s.
    pub flow_to_vent: f64,
    /// Net rate of change of the muscle's air mass, kg/s.
    pub mass_rate: f64,
    /// Torque on the joint, N·m (in the joint's own angle convention).
    pub joint_torque: f64,
    /// A bi-articular muscle's transmission state at its second joint (zero for one joint).
    pub second_transmission: TransmissionState,
    /// Torque on the second joint, N·m (joint convention; zero for one joint): `−s₂·a₂·F`.
    pub second_joint_torque: f64,
    /// Reynolds numbers of the last fill and vent solves (warm starts).
    pub(crate) warm_fill: f64,
    pub(crate) warm_vent: f64,
}

/// Evaluate every actuator at time `t` (s): `muscle_mass[i]` (kg), joint angle `q[i]` and rate
/// `qd[i]` of actuator i's joint, and `q2[i]` the angle of its second joint (read only for a
/// bi-articular muscle); results (and warm starts) in `out[i]`. Returns the tank's air-mass
/// rate (kg/s, thesis Eq. 5.14). Allocation-free.
#[allow(clippy::too_many_arguments)]
pub fn actuation_update(
    act: &Actuation,
    t: f64,
    switching: Switching,
    tank_mass: f64,
    muscle_mass: &[f64],
    q: &[f64],
    qd: &[f64],
    q2: &[f64],
    out: &mut [ActuatorOutput],
) -> f64 {
    let gas = &act.gas;
    let p_tank = act.tank.pressure(gas, tank_mass);
    let mut tank_rate = 0.0;
    for (i, a) in act.actuators.iter().enumerate() {
        let o = &mut out[i];
        let theta = a.transmission_angle(q[i]);
        let tr = a.transmission.state(theta);
        let tr2 = a.second.as_ref().map_or(TransmissionState::default(), |s| {
            s.transmission.state(s.transmission_angle(q2[i]))
        });
        let bal = tendon_balance(
            &a.muscle,
            gas,
            a.tendon_stiffness,
            muscle_mass[i],
            tr.displacement + tr2.displacement,
            o.balance.contraction,
        );
        let opening = match switching {
            Switching::Hard => a.valve.opening(t),
            Switching::Sigmoid => a.valve.blended_opening(t, act.valve_time_constant),
        };
        let (mut fill, mut vent) = (0.0, 0.0);
        if opening.inflate > 0.0 {
            let f = tube_mass_flow(&a.tube, gas, p_tank, bal.pressure, o.warm_fill);
            o.warm_fill = f.reynolds;
            fill = opening.inflate * f.mass_flow;
        }
        if opening.vent > 0.0 {
            let f = tube_mass_flow(&a.tube, gas, bal.pressure, gas.atmosphere, o.warm_vent);
            o.warm_vent = f.reynolds;
            vent = opening.vent * f.mass_flow;
        }
        *o = ActuatorOutput {
            balance: bal,
            transmission: tr,
            theta,
            flow_from_tank: fill,
            flow_to_vent: vent,
            mass_rate: fill - vent,
            joint_torque: a.loads.torque(bal.force, &tr, q[i], qd[i], a.stretch_sign),
            second_transmission: tr2,
            second_joint_torque: a
                .second
                .as_ref()
                .map_or(0.0, |s| -s.stretch_sign * tr2.moment_arm * bal.force),
            warm_fill: o.warm_fill,
            warm_vent: o.warm_vent,
        };
        tank_rate -= fill;
    }
    tank_rate
}
