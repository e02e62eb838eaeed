//! The planar two-degree-of-freedom arm of thesis §3.2: two links in the horizontal plane, one
//! antagonistic pair of sensorized muscles per joint pulling on a pulley through inextensible
//! cables. Kinematics, the geometric Jacobian, the statics of Eqs. 3.1–3.2 and the
//! muscle-contraction ↔ joint-angle relations of §3.2.1.
//!
//! Frames and signs: the base frame has x along the outstretched arm at zero joint angles and
//! y to its left (angles positive counter-clockwise). At each joint the LEFT muscle's
//! contraction rotates the joint positively, the RIGHT muscle's negatively.

/// Why an arm computation has no answer.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ArmError {
    /// The target lies outside the annulus the two links can reach.
    #[error(
        "point ({x} m, {y} m) is {distance} m from the base: expected a distance between {min_reach} m and {max_reach} m"
    )]
    Unreachable {
        /// Target x, m.
        x: f64,
        /// Target y, m.
        y: f64,
        /// Distance of the target from the base, m.
        distance: f64,
        /// |l1 − l2|, m.
        min_reach: f64,
        /// l1 + l2, m.
        max_reach: f64,
    },
    /// The Jacobian is (nearly) singular: the arm is (nearly) outstretched or folded.
    #[error(
        "elbow angle {q2_deg} deg makes the Jacobian singular (|det J| = {det} m² < {limit} m²): expected |sin q2| >= 1e-3"
    )]
    NearSingular {
        /// Elbow angle, deg.
        q2_deg: f64,
        /// |det J|, m².
        det: f64,
        /// The threshold 1e-3·l1·l2, m².
        limit: f64,
    },
    /// A joint index other than 0 or 1.
    #[error("joint index {joint}: expected 0 (shoulder) or 1 (elbow)")]
    NoSuchJoint {
        /// The index given.
        joint: usize,
    },
    /// NaN or infinite input.
    #[error("{what} = {value}: expected a finite number")]
    NonFinite {
        /// Which input.
        what: &'static str,
        /// Its value.
        value: f64,
    },
}

/// The 2-DOF arm of thesis §3.2 (SI units: m, rad, N).
#[derive(Debug, Clone, PartialEq)]
pub struct Arm2Dof {
    /// Link lengths l1, l2, m (not given in the thesis; see [`Arm2Dof::thesis`]).
    pub link_lengths: [f64; 2],
    /// Joint pulley radii, m (thesis: 4-cm diameter pulleys).
    pub pulley_radius: [f64; 2],
    /// Nominal joint angles (equal pressures in each antagonistic pair), rad.
    pub nominal_angles: [f64; 2],
    /// Joint range, ± about the nominal angle, rad.
    pub joint_range: [f64; 2],
    /// Muscle pre-tension at the nominal pose, N.
    pub pretension: f64,
    /// Muscle contraction at the nominal pose, m.
    pub nominal_contraction: f64,
    /// Muscle names, `[joint][left, right]`.
    pub muscles: [[String; 2]; 2],
}

impl Arm2Dof {
    /// Thesis §3.2 arm: 2-cm pulleys, nominal angles −22.5°/45°, ±45° range, 7.5 N
    /// pre-tension at 1.75 cm (50 %) contraction; link lengths 0.30 m and 0.25 m (chosen).
    ///
    /// The thesis gives no link lengths. 0.30 m and 0.25 m make a lightweight arm whose
    /// ±45° workspace is about 37 cm across in x and 87 cm in y, so a 20-cm commanded
    /// displacement fits inside it from each of the four force-test locations, and whose
    /// end effector moves about 1 cm per 1° of joint error (0.55 m reach), the centimetre
    /// level of the thesis' position errors.
    pub fn thesis() -> Self {
        Self {
            link_lengths: [0.30, 0.25],
            pulley_radius: [0.02, 0.02],
            nominal_angles: [(-22.5f64).to_radians(), 45f64.to_radians()],
            joint_range: [45f64.to_radians(), 45f64.to_radians()],
            pretension: 7.5,
            nominal_contraction: 0.0175,
            muscles: [
                ["m1".to_string(), "m2".to_string()],
                ["m3".to_string(), "m4".to_string()],
            ],
        }
    }

    /// Thesis §3.2 arm, standard two-link forward kinematics: end-effector position (m), base frame.
    pub fn end_effector(&self, q: [f64; 2]) -> [f64; 2] {
        let [l1, l2] = self.link_lengths;
        let q12 = q[0] + q[1];
        [l1 * q[0].cos() + l2 * q12.cos(), l1 * q[0].sin() + l2 * q12.sin()]
    }

    /// Thesis Eq. 3.2's geometric Jacobian (position rows) `J[row][joint]`, m/rad.
    pub fn jacobian(&self, q: [f64; 2]) -> [[f64; 2]; 2] {
        let [l1, l2] = self.link_lengths;
        let q12 = q[0] + q[1];
        let (s1, c1) = q[0].sin_cos();
        let (s12, c12) = q12.sin_cos();
        [[-l1 * s1 - l2 * s12, -l2 * s12], [l1 * c1 + l2 * c12, l2 * c12]]
    }

    /// Thesis §3.2 arm, standard two-link closed-form inverse kinematics (rad).
    ///
    /// `elbow_up` selects the branch
    /// with q2 ≤ 0 (the elbow above the base-to-target line when reaching along +x);
    /// the thesis' nominal pose (q2 = +45°) is on the other branch, `elbow_up = false`.
    pub fn inverse_kinematics(&self, p: [f64; 2], elbow_up: bool) -> Result<[f64; 2], ArmError> {
        finite("x", p[0])?;
        finite("y", p[1])?;
        let [l1, l2] = self.link_lengths;
        let d2 = p[0] * p[0] + p[1] * p[1];
        let distance = d2.sqrt();
        let (min_reach, max_reach) = ((l1 - l2).abs(), l1 + l2);
        let cos_q2 = (d2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
        if !(-1.0..=1.0).contains(&cos_q2) {
            return Err(ArmError::Unreachable {
                x: p[0],
                y: p[1],
                distance,
                min_reach,
                max_reach,
            });
        }
        let q2_abs = cos_q2.acos();
        let q2 = if elbow_up { -q2_abs } else { q2_abs };
        let q1 = p[1].atan2(p[0]) - (l2 * q2.sin()).atan2(l1 + l2 * q2.cos());
        Ok([q1, q2])
    }

    /// Thesis Eq. 3.2: end-effector force f = (Jᵀ)⁻¹τ (N) for joint torques `tau` (N·m).
    ///
    /// f is the force the end effector exerts on its surroundings. Refused when
    /// |det J| = l1·l2·|sin q2| < 1e-3·l1·l2, i.e. |sin q2| < 1e-3 (within 0.057° of
    /// outstretched or folded), where the forces would exceed 1000× the torque/length scale.
    pub fn end_effector_force(&self, q: [f64; 2], tau: [f64; 2]) -> Result<[f64; 2], ArmError> {
        finite("q1", q[0])?;
        finite("q2", q[1])?;
        finite("tau1", tau[0])?;
        finite("tau2", tau[1])?;
        let j = self.jacobian(q);
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        let limit = 1e-3 * self.link_lengths[0] * self.link_lengths[1];
        if det.abs() < limit {
            return Err(ArmError::NearSingular {
                q2_deg: q[1].to_degrees(),
                det: det.abs(),
                limit,
            });
        }
        // Jᵀ f = τ:  [j00 j10; j01 j11] f = τ, solved by Cramer's rule (det Jᵀ = det J).
        let fx = (j[1][1] * tau[0] - j[1][0] * tau[1]) / det;
        let fy = (j[0][0] * tau[1] - j[0][1] * tau[0]) / det;
        Ok([fx, fy])
    }

    /// Thesis Eq. 3.1: joint torque τ = (f_l − f_r)·r (N·m) from the left and right muscle
    /// tensions (N) and the pulley radius `r` (m).
    pub fn joint_torque(f_left: f64, f_right: f64, r: f64) -> f64 {
        (f_left - f_right) * r
    }

    /// Thesis §3.2.1: joint angle (rad) as the average of the two muscles' estimates,
    /// q = q0 + ((c_l − c_l0) − (c_r − c_r0)) / (2r), from contractions `c` = [left, right]
    /// (m) and their values `c0` at the reference angle `q0`.
    pub fn joint_angle_from_contractions(
        &self,
        joint: usize,
        c: [f64; 2],
        c0: [f64; 2],
        q0: f64,
    ) -> Result<f64, ArmError> {
        let r = self.radius(joint)?;
        Ok(q0 + ((c[0] - c0[0]) - (c[1] - c0[1])) / (2.0 * r))
    }

    /// Thesis §3.2 (inextensible cables on the pulley): muscle contractions [left, right]
    /// (m) at joint angle `q` (rad), [c_nom + r(q − q_nom), c_nom − r(q − q_nom)].
    pub fn muscle_contractions(&self, joint: usize, q: f64) -> Result<[f64; 2], ArmError> {
        let r = self.radius(joint)?;
        let d = r * (q - self.nominal_angles[joint]);
        Ok([self.nominal_contraction + d, self.nominal_contraction - d])
    }

    fn radius(&self, joint: usize) -> Result<f64, ArmError> {
        self.pulley_radius
            .get(joint)
            .copied()
            .ok_or(ArmError::NoSuchJoint { joint })
    }
}

fn finite(what: &'static str, value: f64) -> Result<(), ArmError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(ArmError::NonFinite { what, value })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn random_q(rng: &mut ChaCha8Rng) -> [f64; 2] {
        [
            rng.random_range(-3.0..3.0),
            rng.random_range(0.2..2.9) * if rng.random_bool(0.5) { 1.0 } else { -1.0 },
        ]
    }

    #[test]
    fn jacobian_matches_central_differences() {
        let arm = Arm2Dof::thesis();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let h = 1e-6;
        for _ in 0..200 {
            let q = random_q(&mut rng);
            let j = arm.jacobian(q);
            for k in 0..2 {
                let (mut qp, mut qm) = (q, q);
                qp[k] += h;
                qm[k] -= h;
                let (xp, xm) = (arm.end_effector(qp), arm.end_effector(qm));
                for row in 0..2 {
                    let fd = (xp[row] - xm[row]) / (2.0 * h);
                    assert!(
                        (fd - j[row][k]).abs() < 1e-8,
                        "J[{row}][{k}] = {} vs FD {fd}",
                        j[row][k]
                    );
                }
            }
        }
    }

    #[test]
    fn inverse_kinematics_inverts_forward_kinematics_on_both_branches() {
        let arm = Arm2Dof::thesis();
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        for _ in 0..500 {
            let q1 = rng.random_range(-3.0..3.0);
            let q2_abs = rng.random_range(0.05..3.1);
            for (elbow_up, q2) in [(false, q2_abs), (true, -q2_abs)] {
                let p = arm.end_effector([q1, q2]);
                let sol = arm.inverse_kinematics(p, elbow_up).unwrap();
                assert_relative_eq!(sol[1], q2, epsilon = 1e-7);
                let dq1 = (sol[0] - q1).rem_euclid(std::f64::consts::TAU);
                assert!(dq1.min(std::f64::consts::TAU - dq1) < 1e-7, "q1 {q1} -> {}", sol[0]);
                let back = arm.end_effector(sol);
                assert!((back[0] - p[0]).abs() < 1e-12 && (back[1] - p[1]).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn unreachable_points_report_their_distance() {
        let arm = Arm2Dof::thesis();
        for p in [[0.6, 0.0], [0.0, 0.01], [-0.4, -0.4]] {
            match arm.inverse_kinematics(p, false) {
                Err(ArmError::Unreachable { distance, .. }) => {
                    assert_relative_eq!(distance, (p[0] * p[0] + p[1] * p[1]).sqrt())
                }
                other => panic!("expected Unreachable, got {other:?}"),
            }
        }
        assert!(matches!(
            arm.inverse_kinematics([f64::NAN, 0.3], false),
            Err(ArmError::NonFinite { what: "x", .. })
        ));
    }

    #[test]
    fn end_effector_force_obeys_virtual_work() {
        let arm = Arm2Dof::thesis();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for _ in 0..300 {
            let q = random_q(&mut rng);
            let tau = [rng.random_range(-0.5..0.5), rng.random_range(-0.5..0.5)];
            let f = arm.end_effector_force(q, tau).unwrap();
            let j = arm.jacobian(q);
            for k in 0..2 {
                assert!((j[0][k] * f[0] + j[1][k] * f[1] - tau[k]).abs() < 1e-12);
            }
            // f·δx = τ·δq for a small joint displacement, δx from forward kinematics.
            let dq = [rng.random_range(-1e-6..1e-6), rng.random_range(-1e-6..1e-6)];
            let (xp, xm) = (
                arm.end_effector([q[0] + dq[0], q[1] + dq[1]]),
                arm.end_effector([q[0] - dq[0], q[1] - dq[1]]),
            );
            let work = f[0] * (xp[0] - xm[0]) / 2.0 + f[1] * (xp[1] - xm[1]) / 2.0;
            let joint_work = tau[0] * dq[0] + tau[1] * dq[1];
            let scale = tau[0].abs() * dq[0].abs() + tau[1].abs() * dq[1].abs();
            assert!(
                (work - joint_work).abs() <= 1e-6 * scale + 1e-20,
                "{work} vs {joint_work}"
            );
        }
    }

    #[test]
    fn outstretched_arm_is_refused() {
        let arm = Arm2Dof::thesis();
        for q2 in [0.0, 5e-4, -5e-4, std::f64::consts::PI] {
            match arm.end_effector_force([0.3, q2], [0.1, 0.1]) {
                Err(ArmError::NearSingular { q2_deg, .. }) => assert_relative_eq!(q2_deg, q2.to_degrees()),
                other => panic!("q2 = {q2}: expected NearSingular, got {other:?}"),
            }
        }
        assert!(arm.end_effector_force([0.3, 2e-3], [0.1, 0.1]).is_ok());
    }

    #[test]
    fn contractions_and_angles_invert_each_other() {
        let arm = Arm2Dof::thesis();
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        for joint in 0..2 {
            let q0 = arm.nominal_angles[joint];
            let c0 = arm.muscle_contractions(joint, q0).unwrap();
            assert_eq!(c0, [arm.nominal_contraction; 2]);
            for _ in 0..100 {
                let q = q0 + rng.random_range(-0.8..0.8);
                let c = arm.muscle_contractions(joint, q).unwrap();
                // Cables are inextensible: the pair's total contraction is constant.
                assert_relative_eq!(c[0] + c[1], 2.0 * arm.nominal_contraction, epsilon = 1e-15);
                let back = arm.joint_angle_from_contractions(joint, c, c0, q0).unwrap();
                assert_relative_eq!(back, q, epsilon = 1e-14);
            }
        }
        assert_eq!(arm.muscle_contractions(2, 0.0), Err(ArmError::NoSuchJoint { joint: 2 }));
        assert!(arm.joint_angle_from_contractions(7, [0.0; 2], [0.0; 2], 0.0).is_err());
    }

    #[test]
    fn left_muscle_pulls_the_joint_positive() {
        // More left tension than right gives a positive torque, and contracting the left
        // muscle (c_l up, c_r down) is a positive rotation.
        assert!(Arm2Dof::joint_torque(10.0, 7.5, 0.02) > 0.0);
        assert_relative_eq!(Arm2Dof::joint_torque(10.0, 7.5, 0.02), 0.05);
        let arm = Arm2Dof::thesis();
        let q = arm
            .joint_angle_from_contractions(0, [0.018, 0.017], [0.0175; 2], 0.0)
            .unwrap();
        assert!(q > 0.0);
    }
}
