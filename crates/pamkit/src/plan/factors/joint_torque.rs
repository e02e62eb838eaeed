//! Joint torque (thesis Eq. 5.18, `τ = f_m r − c θ̇`) as pamkit's actuation computes it: the
//! muscle's pull through the transmission's moment arm, the joint's viscous damping and the
//! one-sided antagonistic spring ([`crate::transmission::JointLoads::torque`]), expressed in
//! the joint's own angle convention ([`crate::actuation::ActuatorOutput::joint_torque`]).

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
/// With θ = s·(q − q_attach): `r = τ − (−s·a(θ)·F − b·q̇ + τ_spring(q))`, in N·m, where the
/// spring torque `k_s·(q_e − q)` acts only while `s·(q − q_e) < 0` (joint angle past the
/// engagement angle in the muscle's pulling direction). For a pulley a = r, so with s = −1 and
/// no spring this is Eq. 5.18, `τ = F·r − b·q̇`.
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

impl Factor for JointTorque {
    const TANGENT_DIM: usize = 4;
    /// `τ − (−s·a(θ)·F − b·q̇ + τ_spring(q))`.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        let s = self.stretch_sign;
        let q = x.scalar(self.angle)?;
        let theta = (q - self.attach_angle) * s;
        let arm = kinematics(&self.transmission, theta).arm;
        let spring = if self.loads.spring_engaged(q.re(), s) {
            (lift::<T>(self.loads.spring_engage_angle) - q) * self.loads.spring_stiffness
        } else {
            lift(0.0)
        };
        let tau = -arm * x.scalar(self.force)? * s - x.scalar(self.rate)? * self.loads.damping + spring;
        r[0] = x.scalar(self.torque)? - tau;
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
                    if (s.q[i] - s.act.actuators[i].loads.spring_engage_angle).abs() > 1e-6 {
                        assert_jacobians_with_step(&f, &v, 1e-7, 1e-6);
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
