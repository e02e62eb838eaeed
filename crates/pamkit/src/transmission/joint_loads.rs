//! Joint torque from the muscle through its transmission, plus the joint's viscous damping
//! (thesis Eq. 5.18) and the jumping robot's antagonistic torsion spring (thesis ch. 5,
//! Fig. 5.1: "an elastic element ... opposes leg swing").
//!
//! Signs follow the module convention of [`crate::transmission`]: the muscle pulls toward
//! negative θ; the spring, once engaged, pushes back toward positive θ.

use super::{TransmissionError, TransmissionState, require_finite, require_non_negative};

/// Passive loads at one joint: viscous damping and a one-sided antagonistic spring.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLoads {
    /// Antagonistic spring stiffness k, N·m/rad (0: no spring).
    pub spring_stiffness: f64,
    /// Angle (rad, from the attach pose) below which the spring acts: it opposes further motion
    /// in the muscle's pulling direction (θ < `spring_engage`) and is slack otherwise.
    pub spring_engage: f64,
    /// Viscous joint damping b, N·m·s/rad (thesis §5.2 estimates ≈ 0.03).
    pub damping: f64,
}

/// Partial derivatives of the joint torque.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TorquePartials {
    /// ∂τ/∂F, m (= −a).
    pub d_force: f64,
    /// ∂τ/∂θ, N·m/rad.
    pub d_theta: f64,
    /// ∂τ/∂θ̇, N·m·s/rad (= −b).
    pub d_theta_dot: f64,
}

impl JointLoads {
    /// Validated loads: `spring_stiffness` (N·m/rad) and `damping` (N·m·s/rad) finite and ≥ 0,
    /// `spring_engage` (rad) finite.
    pub fn new(spring_stiffness: f64, spring_engage: f64, damping: f64) -> Result<Self, TransmissionError> {
        require_non_negative("spring stiffness", spring_stiffness, "N·m/rad")?;
        require_finite("spring engagement angle", spring_engage, "rad")?;
        require_non_negative("joint damping", damping, "N·m·s/rad")?;
        Ok(Self {
            spring_stiffness,
            spring_engage,
            damping,
        })
    }

    /// Damping only (no spring), N·m·s/rad.
    pub fn damping_only(damping: f64) -> Result<Self, TransmissionError> {
        Self::new(0.0, 0.0, damping)
    }

    /// Antagonistic spring torque at θ, N·m: `k·(θ_e − θ)` for θ < θ_e, else 0 (continuous at θ_e).
    pub fn spring_torque(&self, theta: f64) -> f64 {
        if theta < self.spring_engage {
            self.spring_stiffness * (self.spring_engage - theta)
        } else {
            0.0
        }
    }

    /// Joint torque (N·m) from muscle tension `muscle_force` (N) through `state` at θ (rad) and θ̇
    /// (rad/s): `τ = −a(θ)·F − b·θ̇ + τ_spring(θ)`. Thesis Eq. 5.18 in this module's signs.
    pub fn torque(&self, muscle_force: f64, state: &TransmissionState, theta: f64, theta_dot: f64) -> f64 {
        -state.moment_arm * muscle_force - self.damping * theta_dot + self.spring_torque(theta)
    }

    /// ∂τ/∂F, ∂τ/∂θ (with F held fixed; uses `state.d_moment_arm`) and ∂τ/∂θ̇ of [`JointLoads::torque`].
    /// At θ = θ_e exactly the slack side's slope is returned.
    pub fn torque_partials(&self, muscle_force: f64, state: &TransmissionState, theta: f64) -> TorquePartials {
        let spring_slope = if theta < self.spring_engage {
            -self.spring_stiffness
        } else {
            0.0
        };
        TorquePartials {
            d_force: -state.moment_arm,
            d_theta: -state.d_moment_arm * muscle_force + spring_slope,
            d_theta_dot: -self.damping,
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
        let loads = JointLoads::new(2.0, -1.0, 0.03).unwrap();
        let pulley = Pulley::new(0.045).unwrap();
        let s = pulley.state(-0.5);
        // muscle pulls toward −θ
        assert!((loads.torque(100.0, &s, -0.5, 0.0) - (-4.5)).abs() < 1e-12);
        // damping opposes velocity
        assert!((loads.torque(0.0, &s, -0.5, 2.0) - (-0.06)).abs() < 1e-15);
        // spring slack above the engagement angle, pushing toward +θ below it
        assert_eq!(loads.spring_torque(-0.5), 0.0);
        assert!((loads.spring_torque(-1.5) - 1.0).abs() < 1e-15);
        assert!((loads.torque(0.0, &pulley.state(-1.5), -1.5, 0.0) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn torque_is_continuous_at_spring_engagement() {
        let loads = JointLoads::new(5.0, -0.8, 0.03).unwrap();
        for tx in transmissions() {
            let e = loads.spring_engage;
            for eps in [1e-6, 1e-9, 1e-12] {
                let below = loads.torque(50.0, &tx.state(e - eps), e - eps, 0.1);
                let above = loads.torque(50.0, &tx.state(e + eps), e + eps, 0.1);
                assert!(
                    (below - above).abs() < 2e3 * eps,
                    "{tx:?}: jump {} at ε {eps}",
                    below - above
                );
            }
            assert_eq!(loads.spring_torque(e), 0.0);
        }
    }

    #[test]
    fn torque_partials_match_finite_differences() {
        let loads = JointLoads::new(3.0, -0.7, 0.03).unwrap();
        let h = 1e-6;
        for tx in transmissions() {
            for theta in [-1.3, -1.0, -0.4, -0.1, 0.2] {
                for (force, theta_dot) in [(0.0, 0.0), (120.0, -3.0), (800.0, 5.0)] {
                    let tau = |f: f64, t: f64, td: f64| loads.torque(f, &tx.state(t), t, td);
                    let p = loads.torque_partials(force, &tx.state(theta), theta);
                    let fd_f = central_difference(|f| tau(f, theta, theta_dot), force, h);
                    let fd_t = central_difference(|t| tau(force, t, theta_dot), theta, h);
                    let fd_td = central_difference(|td| tau(force, theta, td), theta_dot, h);
                    assert!((p.d_force - fd_f).abs() < 1e-8, "{tx:?} θ {theta}: ∂τ/∂F");
                    assert!(
                        (p.d_theta - fd_t).abs() < 1e-5 * (1.0 + force),
                        "{tx:?} θ {theta}: ∂τ/∂θ"
                    );
                    assert!((p.d_theta_dot - fd_td).abs() < 1e-8, "{tx:?} θ {theta}: ∂τ/∂θ̇");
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
        assert_eq!(loads.spring_torque(-10.0), 0.0);
    }
}
