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
    /// Reynolds numbers of the last fill and vent solves (warm starts).
    pub(crate) warm_fill: f64,
    pub(crate) warm_vent: f64,
}

/// Evaluate every actuator at time `t` (s): `muscle_mass[i]` (kg), joint angle `q[i]` and rate
/// `qd[i]` of actuator i's joint; results (and warm starts) in `out[i]`. Returns the tank's
/// air-mass rate (kg/s, thesis Eq. 5.14). Allocation-free.
#[allow(clippy::too_many_arguments)]
pub fn actuation_update(
    act: &Actuation,
    t: f64,
    switching: Switching,
    tank_mass: f64,
    muscle_mass: &[f64],
    q: &[f64],
    qd: &[f64],
    out: &mut [ActuatorOutput],
) -> f64 {
    let gas = &act.gas;
    let p_tank = act.tank.pressure(gas, tank_mass);
    let mut tank_rate = 0.0;
    for (i, a) in act.actuators.iter().enumerate() {
        let o = &mut out[i];
        let theta = a.transmission_angle(q[i]);
        let tr = a.transmission.state(theta);
        let bal = tendon_balance(
            &a.muscle,
            gas,
            a.tendon_stiffness,
            muscle_mass[i],
            tr.displacement,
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
            warm_fill: o.warm_fill,
            warm_vent: o.warm_vent,
        };
        tank_rate -= fill;
    }
    tank_rate
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::description::actuation::{JUMPING_ROBOT_ACTUATION, parse_actuation};
    use crate::pneumatics::ValveSchedule;

    fn robot() -> Actuation {
        let mut a = parse_actuation(JUMPING_ROBOT_ACTUATION, "built-in").unwrap();
        for x in &mut a.actuators {
            x.valve = ValveSchedule::window(0.0, 0.15).unwrap();
        }
        a
    }

    #[test]
    fn air_is_conserved_between_tank_and_muscles_while_inflating() {
        let a = robot();
        let n = a.actuators.len();
        let mut out = vec![ActuatorOutput::default(); n];
        let mut tank = a.initial_tank_mass();
        let mut m: Vec<f64> = (0..n).map(|i| a.initial_muscle_mass(i)).collect();
        let total0 = tank + m.iter().sum::<f64>();
        let q = [0.0; 4];
        let dt = 1e-5;
        let mut prev_p = vec![0.0; n];
        for k in 0..8000 {
            let t = k as f64 * dt;
            let rate = actuation_update(&a, t, Switching::Hard, tank, &m, &q, &q, &mut out);
            let into: f64 = out.iter().map(|o| o.flow_from_tank).sum();
            assert!(
                (rate + into).abs() <= 1e-15,
                "tank rate must be minus the flow it feeds"
            );
            tank += rate * dt;
            for i in 0..n {
                m[i] += out[i].mass_rate * dt;
                assert!(
                    out[i].balance.pressure >= prev_p[i] - 1e-6 || t > 0.15,
                    "pressure falls while inflating"
                );
                prev_p[i] = out[i].balance.pressure;
            }
            let total = tank + m.iter().sum::<f64>();
            assert!(
                (total - total0).abs() < 1e-12 * total0,
                "air mass drifted by {}",
                total - total0
            );
        }
        // Sealed after 0.15 s: no flow.
        let _ = actuation_update(&a, 0.2, Switching::Hard, tank, &m, &q, &q, &mut out);
        assert!(out.iter().all(|o| o.mass_rate == 0.0));
    }

    #[test]
    fn muscles_drive_their_joints_toward_extension() {
        let a = robot();
        let mut out = vec![ActuatorOutput::default(); 4];
        let m: Vec<f64> = (0..4).map(|i| a.initial_muscle_mass(i) * 4.0).collect();
        actuation_update(
            &a,
            0.05,
            Switching::Hard,
            a.initial_tank_mass(),
            &m,
            &[0.0; 4],
            &[0.0; 4],
            &mut out,
        );
        for (x, o) in a.actuators.iter().zip(&out) {
            assert!(o.balance.force > 100.0, "pressurized muscle pulls");
            // Knees extend toward negative angles, hips toward positive.
            let expect = if x.joint.starts_with("knee") { -1.0 } else { 1.0 };
            assert_eq!(o.joint_torque.signum(), expect, "{}", x.joint);
            assert!((o.joint_torque.abs() - 0.04 * o.balance.force).abs() < 1e-9);
        }
    }

    #[test]
    fn sigmoid_switching_agrees_away_from_switches() {
        let a = robot();
        let m: Vec<f64> = (0..4).map(|i| a.initial_muscle_mass(i)).collect();
        for t in [0.05, 0.1, 0.3] {
            let mut hard = vec![ActuatorOutput::default(); 4];
            let mut soft = vec![ActuatorOutput::default(); 4];
            let rh = actuation_update(
                &a,
                t,
                Switching::Hard,
                a.initial_tank_mass(),
                &m,
                &[0.0; 4],
                &[0.0; 4],
                &mut hard,
            );
            let rs = actuation_update(
                &a,
                t,
                Switching::Sigmoid,
                a.initial_tank_mass(),
                &m,
                &[0.0; 4],
                &[0.0; 4],
                &mut soft,
            );
            assert!((rh - rs).abs() <= 1e-6 * rh.abs().max(1e-9), "t = {t}: {rh} vs {rs}");
        }
    }
}
