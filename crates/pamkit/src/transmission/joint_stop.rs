//! A joint's mechanical stop (beyond the thesis): the frame part that keeps a leg from swinging
//! past an angle in its muscle's pulling direction — the thesis' legs do not hyperextend or
//! cross in the air (§5.1: the springs "prevent leg collisions mid-air"), which the reference's
//! soft springs alone do not achieve (see `docs/fidelity.md`).
//!
//! The stop is a Hunt–Crossley contact on the joint angle: with penetration δ past the stop
//! angle (rad) and its rate δ̇, it pushes back with `k·δ·max(0, 1 + α·δ̇)` (N·m). The force is
//! continuous at δ = 0 (it never jumps when the joint reaches the stop), it dissipates energy
//! in proportion to the impact speed, and it never pulls the joint into the stop.

use super::{TransmissionError, require_finite, require_non_negative, require_positive};

/// A one-sided stop at a fixed joint angle (robot description's convention).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointStop {
    /// Joint angle of the stop, rad. Beyond it in the muscle's pulling direction the stop
    /// pushes back; on the other side it is free.
    pub angle: f64,
    /// Contact stiffness k, N·m/rad.
    pub stiffness: f64,
    /// Hunt–Crossley damping α, s/rad: the push grows by α·δ̇ relative to the spring part
    /// while the joint moves further in (α·v ≫ 1 is nearly plastic at impact speed v).
    pub damping: f64,
}

impl JointStop {
    /// A validated stop: `angle` (rad) finite, `stiffness` (N·m/rad) finite and > 0,
    /// `damping` (s/rad) finite and ≥ 0.
    pub fn new(angle: f64, stiffness: f64, damping: f64) -> Result<Self, TransmissionError> {
        require_finite("stop angle", angle, "rad")?;
        require_positive("stop stiffness", stiffness, "N·m/rad")?;
        require_non_negative("stop damping", damping, "s/rad")?;
        Ok(Self {
            angle,
            stiffness,
            damping,
        })
    }

    /// Penetration past the stop for a muscle of stretch sign `s` at joint angle `q`, rad:
    /// `δ = s·(q_stop − q)`, positive once `q` lies beyond the stop in the pulling direction.
    #[inline]
    pub fn penetration(&self, q: f64, stretch_sign: f64) -> f64 {
        stretch_sign * (self.angle - q)
    }

    /// Hunt & Crossley (1975), linear-spring form on the joint angle (beyond the thesis): the
    /// stop's torque at joint angle `q` (rad) and rate `q̇` (rad/s), N·m (joint convention),
    /// `s·k·δ·max(0, 1 + α·δ̇)` with δ̇ = −s·q̇ while δ > 0, else 0.
    #[inline]
    pub fn torque(&self, q: f64, q_dot: f64, stretch_sign: f64) -> f64 {
        let d = self.penetration(q, stretch_sign);
        if d <= 0.0 {
            return 0.0;
        }
        stretch_sign * self.stiffness * d * (1.0 - self.damping * stretch_sign * q_dot).max(0.0)
    }

    /// `(∂τ/∂q, ∂τ/∂q̇)` of [`JointStop::torque`], N·m/rad and N·m·s/rad; on the free side, and
    /// where the damping has cancelled the push, both are 0.
    pub fn torque_partials(&self, q: f64, q_dot: f64, stretch_sign: f64) -> (f64, f64) {
        let d = self.penetration(q, stretch_sign);
        let factor = 1.0 - self.damping * stretch_sign * q_dot;
        if d <= 0.0 || factor <= 0.0 {
            return (0.0, 0.0);
        }
        // τ = s·k·δ·factor, ∂δ/∂q = −s, ∂factor/∂q̇ = −α·s, s² = 1.
        (-self.stiffness * factor, -self.stiffness * d * self.damping)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::transmission::test_support::central_difference;

    #[test]
    fn pushes_back_only_past_the_stop_and_never_pulls() {
        let stop = JointStop::new(0.0, 1000.0, 1.0).unwrap();
        // knee (s = +1) pulls toward −q: free in flexion, pushes toward +q when hyperextended
        assert_eq!(stop.torque(0.3, -5.0, 1.0), 0.0);
        assert!((stop.torque(-0.01, 0.0, 1.0) - 10.0).abs() < 1e-12);
        // hip (s = −1) pulls toward +q: pushes toward −q past straight
        assert!((stop.torque(0.01, 0.0, -1.0) + 10.0).abs() < 1e-12);
        // moving further in (δ̇ = 2 rad/s) pushes harder; coming out fast enough never pulls
        assert!((stop.torque(-0.01, -2.0, 1.0) - 30.0).abs() < 1e-12);
        for q_dot in [1.0, 5.0, 50.0] {
            assert!(stop.torque(-0.01, q_dot, 1.0) >= 0.0);
            assert!(stop.torque(0.01, -q_dot, -1.0) <= 0.0);
        }
    }

    #[test]
    fn torque_is_continuous_at_the_stop_whatever_the_rate() {
        let stop = JointStop::new(-0.2, 3000.0, 3.0).unwrap();
        for s in [1.0, -1.0] {
            for q_dot in [-20.0, 0.0, 20.0] {
                for eps in [1e-6, 1e-9] {
                    let inside = stop.torque(stop.angle - s * eps, q_dot, s);
                    assert!(inside.abs() <= 3000.0 * eps * 62.0, "s {s} q̇ {q_dot}: {inside}");
                }
                assert_eq!(stop.torque(stop.angle, q_dot, s), 0.0);
            }
        }
    }

    #[test]
    fn partials_match_finite_differences() {
        let stop = JointStop::new(0.1, 800.0, 0.7).unwrap();
        let h = 1e-7;
        for s in [1.0, -1.0] {
            for q in [-0.3, 0.05, 0.15, 0.4] {
                for q_dot in [-3.0, 0.0, 1.0] {
                    let (dq, dqd) = stop.torque_partials(q, q_dot, s);
                    let fd_q = central_difference(|x| stop.torque(x, q_dot, s), q, h);
                    let fd_qd = central_difference(|x| stop.torque(q, x, s), q_dot, h);
                    assert!((dq - fd_q).abs() < 1e-4, "s {s} q {q} q̇ {q_dot}: {dq} vs {fd_q}");
                    assert!((dqd - fd_qd).abs() < 1e-4, "s {s} q {q} q̇ {q_dot}: {dqd} vs {fd_qd}");
                }
            }
        }
    }

    /// A rigid bar of inertia J swinging into the stop at speed v: it comes back out slower
    /// (energy is lost, never gained), and without damping it comes back at the same speed.
    #[test]
    fn an_impact_returns_at_most_the_incoming_speed() {
        let bounce = |damping: f64| -> f64 {
            let stop = JointStop::new(0.0, 1000.0, damping).unwrap();
            let (inertia, dt) = (0.03, 1e-6);
            let (mut q, mut w) = (0.01, -2.0);
            for _ in 0..10_000_000 {
                if q >= 0.01 && w > 0.0 {
                    break;
                }
                // semi-implicit Euler, knee convention (s = +1)
                w += stop.torque(q, w, 1.0) / inertia * dt;
                q += w * dt;
            }
            w
        };
        let elastic = bounce(0.0);
        assert!((elastic - 2.0).abs() < 1e-2, "{elastic}");
        let mut last = elastic;
        for damping in [0.1, 0.5, 2.0] {
            let out = bounce(damping);
            assert!(out > 0.0 && out < last, "α {damping}: out {out} after {last}");
            last = out;
        }
    }

    #[test]
    fn invalid_stops_are_rejected() {
        for (a, k, c, name) in [
            (f64::NAN, 1.0, 0.0, "stop angle"),
            (0.0, 0.0, 0.0, "stop stiffness"),
            (0.0, 1.0, -1.0, "stop damping"),
        ] {
            assert!(
                matches!(JointStop::new(a, k, c), Err(TransmissionError::Parameter { name: n, .. }) if n == name),
                "{name}"
            );
        }
    }
}
