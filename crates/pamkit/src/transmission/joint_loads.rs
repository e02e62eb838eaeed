//! Joint torque from the muscle through its transmission, plus the joint's viscous damping
//! (thesis Eq. 5.18), the jumping robot's antagonistic torsion spring (thesis ch. 5,
//! Fig. 5.1: "an elastic element ... opposes leg swing") and an optional mechanical stop
//! ([`JointStop`]).
//!
//! The spring is a physical part on the joint: it engages at a fixed joint angle in the
//! robot description's own convention (0 = the straight pose for the built-in robot) and
//! acts only beyond that angle in the muscle's pulling direction, so it never fights the
//! push from a crouch and only stops the leg over-extending (the public reference
//! implementation's rule, `q_anta_limit = 0`; see `docs/fidelity.md`).
//!
//! Torques here are in the **joint's** convention. The muscle's pulling direction is given by
//! its stretch sign `s` ([`crate::actuation::Actuator::stretch_sign`]): `s = +1` pulls toward
//! negative joint angles, `s = −1` toward positive ones.

use super::{JointStop, TransmissionError, TransmissionState, require_finite, require_non_negative};

/// Passive loads at one joint: viscous damping, a one-sided antagonistic spring and, if the
/// frame has one, a stop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLoads {
    /// Antagonistic spring stiffness k, N·m/rad (0: no spring).
    pub spring_stiffness: f64,
    /// Joint angle at which the spring engages, rad, in the robot description's convention
    /// (independent of the start pose). Beyond it in the muscle's pulling direction the spring
    /// pushes back with `k·(q_e − q)`; on the other side it is slack.
    pub spring_engage_angle: f64,
    /// Viscous joint damping b, N·m·s/rad (thesis §5.2 estimates ≈ 0.03).
    pub damping: f64,
    /// Mechanical stop beyond which the joint cannot swing in the muscle's pulling direction
    /// (`None`: free, as the thesis' model).
    pub stop: Option<JointStop>,
}

/// Partial derivatives of the joint torque (joint convention).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TorquePartials {
    /// ∂τ/∂F, m (= −s·a).
    pub d_force: f64,
    /// ∂τ/∂q, N·m/rad (with F held fixed).
    pub d_angle: f64,
    /// ∂τ/∂q̇, N·m·s/rad (−b, plus the stop's part while it is engaged).
    pub d_rate: f64,
}

impl JointLoads {
    /// Validated loads: `spring_stiffness` (N·m/rad) and `damping` (N·m·s/rad) finite and ≥ 0,
    /// `spring_engage_angle` (rad, joint convention) finite.
    pub fn new(spring_stiffness: f64, spring_engage_angle: f64, damping: f64) -> Result<Self, TransmissionError> {
        require_non_negative("spring stiffness", spring_stiffness, "N·m/rad")?;
        require_finite("spring engagement angle", spring_engage_angle, "rad")?;
        require_non_negative("joint damping", damping, "N·m·s/rad")?;
        Ok(Self {
            spring_stiffness,
            spring_engage_angle,
            damping,
            stop: None,
        })
    }

    /// The same loads with the frame's stop `stop`.
    pub fn with_stop(self, stop: JointStop) -> Self {
        Self {
            stop: Some(stop),
            ..self
        }
    }

    /// Damping only (no spring), N·m·s/rad.
    pub fn damping_only(damping: f64) -> Result<Self, TransmissionError> {
        Self::new(0.0, 0.0, damping)
    }

    /// Whether the spring is engaged at joint angle `q` (rad) for a muscle of stretch sign `s`:
    /// `q` lies beyond the engagement angle in the muscle's pulling direction, `s·(q − q_e) < 0`.
    #[inline]
    pub fn spring_engaged(&self, q: f64, stretch_sign: f64) -> bool {
        self.spring_stiffness > 0.0 && stretch_sign * (q - self.spring_engage_angle) < 0.0
    }

    /// Antagonistic spring torque at joint angle `q`, N·m (joint convention): `k·(q_e − q)` when
    /// engaged ([`JointLoads::spring_engaged`]), else 0; continuous at `q_e`.
    #[inline]
    pub fn spring_torque(&self, q: f64, stretch_sign: f64) -> f64 {
        if self.spring_engaged(q, stretch_sign) {
            self.spring_stiffness * (self.spring_engage_angle - q)
        } else {
            0.0
        }
    }

    /// The stop's torque at `q` (rad) and `q̇` (rad/s), N·m; 0 without a stop.
    #[inline]
    pub fn stop_torque(&self, q: f64, q_dot: f64, stretch_sign: f64) -> f64 {
        self.stop.map_or(0.0, |st| st.torque(q, q_dot, stretch_sign))
    }

    /// Joint torque (N·m, joint convention) from muscle tension `muscle_force` (N) through
    /// `state` (the transmission at θ = s·(q − q_attach)), at joint angle `q` (rad) and rate `q̇`
    /// (rad/s): `τ = −s·a(θ)·F − b·q̇ + τ_spring(q) + τ_stop(q, q̇)`. Thesis Eq. 5.18 with the
    /// spring and the stop added.
    #[inline]
    pub fn torque(&self, muscle_force: f64, state: &TransmissionState, q: f64, q_dot: f64, stretch_sign: f64) -> f64 {
        -stretch_sign * state.moment_arm * muscle_force - self.damping * q_dot
            + self.spring_torque(q, stretch_sign)
            + self.stop_torque(q, q_dot, stretch_sign)
    }

    /// ∂τ/∂F, ∂τ/∂q (F held fixed; uses `state.d_moment_arm`) and ∂τ/∂q̇ of [`JointLoads::torque`].
    /// At q = q_e exactly the slack side's slope is returned.
    pub fn torque_partials(
        &self,
        muscle_force: f64,
        state: &TransmissionState,
        q: f64,
        q_dot: f64,
        stretch_sign: f64,
    ) -> TorquePartials {
        let spring_slope = if self.spring_engaged(q, stretch_sign) {
            -self.spring_stiffness
        } else {
            0.0
        };
        let (stop_q, stop_qd) = self
            .stop
            .map_or((0.0, 0.0), |st| st.torque_partials(q, q_dot, stretch_sign));
        // dθ/dq = s, so d(−s·a(θ)·F)/dq = −s²·a′·F = −a′·F.
        TorquePartials {
            d_force: -stretch_sign * state.moment_arm,
            d_angle: -state.d_moment_arm * muscle_force + spring_slope + stop_q,
            d_rate: -self.damping + stop_qd,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::transmission::test_support::central_difference;
    use crate::transmission::{Lever, LinearCam, Pulley, Transmission};

    fn transmissions() -> Vec<Transmission> {
        vec![
            Pulley::new(0.045).unwrap().into(),
            LinearCam::new(0.013, 0.038, 0.55).unwrap().into(),
            LinearCam::new(0.06, -0.05, 0.55).unwrap().into(),
            Lever::knee_exoskeleton().into(),
        ]
    }

    #[test]
    fn torque_signs_follow_the_convention() {
        let loads = JointLoads::new(2.0, 0.0, 0.03).unwrap();
        let pulley = Pulley::new(0.045).unwrap();
        let s = pulley.state(-0.5);
        // a knee extensor (s = +1) pulls toward −q, a hip extensor (s = −1) toward +q
        assert!((loads.torque(100.0, &s, 1.0, 0.0, 1.0) - (-4.5)).abs() < 1e-12);
        assert!((loads.torque(100.0, &s, -1.0, 0.0, -1.0) - 4.5).abs() < 1e-12);
        // damping opposes velocity
        assert!((loads.torque(0.0, &s, 1.0, 2.0, 1.0) - (-0.06)).abs() < 1e-15);
        // knee (s = +1): slack in flexion (q > 0), pushes toward +q when hyperextended (q < 0)
        assert_eq!(loads.spring_torque(2.09, 1.0), 0.0);
        assert!((loads.spring_torque(-0.5, 1.0) - 1.0).abs() < 1e-15);
        // hip (s = −1): slack in a crouch (q < 0), pushes toward −q past straight (q > 0)
        assert_eq!(loads.spring_torque(-1.05, -1.0), 0.0);
        assert!((loads.spring_torque(0.5, -1.0) - (-1.0)).abs() < 1e-15);
    }

    #[test]
    fn spring_depends_on_the_joint_angle_not_the_attach_pose() {
        // The same joint angle gives the same spring torque whatever the transmission state
        // (the attach pose only enters through θ, i.e. through the muscle).
        let loads = JointLoads::new(2.1, 0.0, 0.0).unwrap();
        let pulley = Pulley::new(0.04).unwrap();
        for theta in [-2.0, -1.0, 0.0] {
            let tau = loads.torque(0.0, &pulley.state(theta), -0.2, 0.0, 1.0);
            assert!((tau - 2.1 * 0.2).abs() < 1e-15);
        }
    }

    #[test]
    fn torque_is_continuous_at_spring_engagement() {
        let loads = JointLoads::new(5.0, -0.8, 0.03).unwrap();
        for tx in transmissions() {
            let e = loads.spring_engage_angle;
            for s in [1.0, -1.0] {
                for eps in [1e-6, 1e-9, 1e-12] {
                    let below = loads.torque(50.0, &tx.state(e - eps), e - eps, 0.1, s);
                    let above = loads.torque(50.0, &tx.state(e + eps), e + eps, 0.1, s);
                    assert!(
                        (below - above).abs() < 2e3 * eps,
                        "{tx:?}: jump {} at ε {eps}",
                        below - above
                    );
                }
                assert_eq!(loads.spring_torque(e, s), 0.0);
            }
        }
    }

    #[test]
    fn torque_partials_match_finite_differences() {
        let stop = JointStop::new(-0.25, 500.0, 0.8).unwrap();
        for loads in [
            JointLoads::new(3.0, -0.7, 0.03).unwrap(),
            JointLoads::new(3.0, -0.7, 0.03).unwrap().with_stop(stop),
        ] {
            partials_match_finite_differences(loads);
        }
    }

    fn partials_match_finite_differences(loads: JointLoads) {
        let h = 1e-6;
        let attach = -0.4;
        for tx in transmissions() {
            for s in [1.0, -1.0] {
                for q in [-1.3, -1.0, -0.4, -0.1, 0.2] {
                    for (force, q_dot) in [(0.0, 0.0), (120.0, -3.0), (800.0, 5.0)] {
                        let tau = |f: f64, qq: f64, qd: f64| loads.torque(f, &tx.state(s * (qq - attach)), qq, qd, s);
                        let p = loads.torque_partials(force, &tx.state(s * (q - attach)), q, q_dot, s);
                        let fd_f = central_difference(|f| tau(f, q, q_dot), force, h);
                        let fd_q = central_difference(|qq| tau(force, qq, q_dot), q, h);
                        let fd_qd = central_difference(|qd| tau(force, q, qd), q_dot, h);
                        // round-off of a central difference grows with the torque (the stop's, 10² N·m)
                        let tol = 1e-8 * (1.0 + tau(force, q, q_dot).abs());
                        assert!((p.d_force - fd_f).abs() < tol, "{tx:?} q {q}: ∂τ/∂F");
                        assert!(
                            (p.d_angle - fd_q).abs() < 1e-5 * (1.0 + force),
                            "{tx:?} q {q} s {s}: ∂τ/∂q {} vs {fd_q}",
                            p.d_angle
                        );
                        assert!((p.d_rate - fd_qd).abs() < tol, "{tx:?} q {q}: ∂τ/∂q̇");
                    }
                }
            }
        }
    }

    #[test]
    fn invalid_loads_are_rejected() {
        assert!(matches!(
            JointLoads::new(-1.0, 0.0, 0.0),
            Err(TransmissionError::Parameter {
                name: "spring stiffness",
                ..
            })
        ));
        assert!(matches!(
            JointLoads::new(1.0, f64::NAN, 0.0),
            Err(TransmissionError::Parameter {
                name: "spring engagement angle",
                ..
            })
        ));
        assert!(matches!(
            JointLoads::damping_only(-0.03),
            Err(TransmissionError::Parameter {
                name: "joint damping",
                ..
            })
        ));
        let loads = JointLoads::damping_only(0.03).unwrap();
        assert_eq!(loads.spring_torque(-10.0, 1.0), 0.0);
        assert_eq!(loads.spring_torque(10.0, -1.0), 0.0);
    }
}
