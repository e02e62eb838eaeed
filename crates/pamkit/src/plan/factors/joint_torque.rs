//! Joint torque (thesis Eq. 5.18, `τ = f_m r − c θ̇`) as pamkit's actuation computes it: the
//! muscle's pull through the transmission's moment arm, the joint's viscous damping and the
//! one-sided antagonistic spring and the frame's stop ([`crate::transmission::JointLoads::torque`]),
//! expressed in the joint's own angle convention ([`crate::actuation::ActuatorOutput::joint_torque`]).

use super::kinematics::kinematics;
use crate::actuation::Actuator;
use crate::plan::graph::factor_base;
use crate::plan::graph::factors::check_noise;
use crate::plan::graph::scalar::c as lift;
use crate::plan::graph::{AdScalar, Factor, GraphError, Inputs, Key, Noise, ScalarKey};
use crate::transmission::{JointLoads, Transmission};

/// Joint-torque factor (thesis Eq. 5.18, Fig. 5.4): keys `(τ, F, q, q̇)` — joint torque (N·m,
/// joint convention), muscle force (N), joint angle (rad) and rate (rad/s).
///
/// With θ = s·(q − q_attach): `r = τ − (−s·a(θ)·F + τ_passive(q, q̇))`, in N·m, with the
/// passive torque of [`JointLoads::torque`] (damping, spring and stop). For a pulley a = r, so
/// with s = −1 and no spring or stop this is Eq. 5.18, `τ = F·r − b·q̇`.
#[derive(Debug, Clone)]
pub struct JointTorque {
    keys: [Key; 4],
    torque: ScalarKey,
    force: ScalarKey,
    angle: ScalarKey,
    rate: ScalarKey,
    stretch_sign: f64,
    attach_angle: f64,
    transmission: Transmission,
    loads: JointLoads,
    noise: Noise,
}

impl JointTorque {
    /// The torque of `actuator` on its joint; 1-D noise.
    pub fn new(
        torque: ScalarKey,
        force: ScalarKey,
        angle: ScalarKey,
        rate: ScalarKey,
        actuator: &Actuator,
        noise: Noise,
    ) -> Result<Self, GraphError> {
        check_noise("joint_torque", &noise, 1)?;
        super::require_finite("joint_torque", "attach angle", actuator.attach_angle)?;
        if actuator.stretch_sign.abs() != 1.0 {
            return Err(GraphError::InvalidParameter {
                factor: "joint_torque",
                reason: format!("stretch sign = {} must be +1 or −1", actuator.stretch_sign),
            });
        }
        let l = &actuator.loads;
        for (name, v) in [("spring stiffness", l.spring_stiffness), ("damping", l.damping)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(GraphError::InvalidParameter {
                    factor: "joint_torque",
                    reason: format!("{name} = {v} must be finite and ≥ 0"),
                });
            }
        }
        super::require_finite("joint_torque", "spring engagement angle", l.spring_engage_angle)?;
        if let Some(st) = l.stop {
            crate::transmission::JointStop::new(st.angle, st.stiffness, st.damping).map_err(|e| {
                GraphError::InvalidParameter {
                    factor: "joint_torque",
                    reason: e.to_string(),
                }
            })?;
        }
        Ok(Self {
            keys: [torque.into(), force.into(), angle.into(), rate.into()],
            torque,
            force,
            angle,
            rate,
            stretch_sign: actuator.stretch_sign,
            attach_angle: actuator.attach_angle,
            transmission: actuator.transmission.clone(),
            loads: actuator.loads,
            noise,
        })
    }
}

factor_base!(JointTorque, "joint_torque", 1);

/// `tau` plus the joint's passive torque (N·m, joint convention) for a muscle of stretch sign
/// `s`, as [`JointLoads::torque`] adds it: `−b·q̇`, the spring's `k_s·(q_e − q)` while
/// `s·(q − q_e) < 0` and the stop's `s·k·δ·(1 + α·δ̇)` while δ = s·(q_stop − q) > 0 and the
/// bracket is positive (in that order, so a joint without a stop sums as before the stop).
pub(super) fn with_passive_torque<T: AdScalar>(mut tau: T, loads: &JointLoads, q: T, q_dot: T, s: f64) -> T {
    tau -= q_dot * loads.damping;
    if loads.spring_engaged(q.re(), s) {
        tau += (lift::<T>(loads.spring_engage_angle) - q) * loads.spring_stiffness;
    }
    if let Some(st) = loads.stop {
        let depth = (lift::<T>(st.angle) - q) * s;
        let push = lift::<T>(1.0) - q_dot * (st.damping * s);
        if depth.re() > 0.0 && push.re() > 0.0 {
            tau += depth * push * (st.stiffness * s);
        }
    }
    tau
}

impl Factor for JointTorque {
    const TANGENT_DIM: usize = 4;
    /// `τ − (−s·a(θ)·F + τ_passive(q, q̇))`.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        let s = self.stretch_sign;
        let q = x.scalar(self.angle)?;
        let theta = (q - self.attach_angle) * s;
        let arm = kinematics(&self.transmission, theta).arm;
        let muscle = -arm * x.scalar(self.force)? * s;
        r[0] = x.scalar(self.torque)? - with_passive_torque(muscle, &self.loads, q, x.scalar(self.rate)?, s);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::factors::test_util::{Lcg, assert_jacobians_with_step, robot, sim_point, transmissions};
    use crate::plan::graph::{Linearize, Values};

    #[test]
    fn zero_on_simulated_states_with_every_transmission() {
        let mut rng = Lcg::new(71);
        for tr in transmissions() {
            let mut act = robot();
            for a in &mut act.actuators {
                a.transmission = tr.clone();
                a.attach_angle = rng.range(-0.5, 0.5);
                a.loads.spring_engage_angle = rng.range(-0.6, 0.1);
                let stop = crate::transmission::JointStop::new(rng.range(-0.6, 0.3), 800.0, 0.5).unwrap();
                a.loads = a.loads.with_stop(stop);
            }
            for _ in 0..25 {
                let s = sim_point(&act, &mut rng);
                for (i, o) in s.out.iter().enumerate() {
                    let mut v = Values::new();
                    let k = [o.joint_torque, o.balance.force, s.q[i], s.qd[i]].map(|x| v.add_scalar(x));
                    let f =
                        JointTorque::new(k[0], k[1], k[2], k[3], &s.act.actuators[i], Noise::constraint(1)).unwrap();
                    let mut r = [0.0];
                    f.evaluate(&v, &mut r).unwrap();
                    assert!(
                        r[0].abs() <= 1e-12 * o.joint_torque.abs().max(1.0),
                        "{tr:?} actuator {i}: r = {}",
                        r[0]
                    );
                    let loads = &s.act.actuators[i].loads;
                    let stop = loads.stop.unwrap();
                    let sign = s.act.actuators[i].stretch_sign;
                    let kinks = [
                        s.q[i] - loads.spring_engage_angle,
                        s.q[i] - stop.angle,
                        1.0 - stop.damping * sign * s.qd[i],
                    ];
                    // the stop's torques (10² N·m) need a larger step than round-off allows at 1e-7
                    if kinks.iter().all(|k| k.abs() > 1e-5) {
                        assert_jacobians_with_step(&f, &v, 1e-6, 1e-5);
                    }
                }
            }
        }
    }

    #[test]
    fn pulley_without_spring_is_eq_5_18() {
        let mut act = robot();
        let a = &mut act.actuators[1]; // a hip: drives toward positive angles (s = −1)
        a.loads.spring_stiffness = 0.0;
        let mut v = Values::new();
        let (force, qd) = (300.0, 4.0);
        let k = [0.04 * force - 0.03 * qd, force, -0.3, qd].map(|x| v.add_scalar(x));
        let f = JointTorque::new(k[0], k[1], k[2], k[3], a, Noise::unit(1)).unwrap();
        let mut r = [0.0];
        f.evaluate(&v, &mut r).unwrap();
        assert!(r[0].abs() < 1e-12, "{}", r[0]);
    }

    #[test]
    fn degenerate_and_bad_construction() {
        let act = robot();
        let mut v = Values::new();
        let k = [0.0, 0.0, 0.0, 0.0].map(|x| v.add_scalar(x));
        let f = JointTorque::new(k[0], k[1], k[2], k[3], &act.actuators[0], Noise::unit(1)).unwrap();
        let (mut r, mut j) = ([0.0], [0.0; 4]);
        f.linearize(&v, &mut r, &mut j).unwrap();
        assert!(r[0].is_finite() && j.iter().all(|x| x.is_finite()));
        let mut bad = act.actuators[0].clone();
        bad.stretch_sign = 0.5;
        assert!(matches!(
            JointTorque::new(k[0], k[1], k[2], k[3], &bad, Noise::unit(1)),
            Err(GraphError::InvalidParameter {
                factor: "joint_torque",
                ..
            })
        ));
        assert!(JointTorque::new(k[0], k[1], k[2], k[3], &act.actuators[0], Noise::unit(4)).is_err());
    }
}
