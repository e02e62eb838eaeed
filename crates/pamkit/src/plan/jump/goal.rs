//! Goal factors of a jump plan (thesis §5.2): the torso at a height, with no vertical velocity
//! (the apex) and, for the whole goal, no twist at all; or, for a forward jump, the torso's
//! horizontal position at touchdown.

use crate::plan::graph::lie::mat_vec;
use crate::plan::graph::{AdScalar, Factor, GraphError, Inputs, Key, Noise, PoseKey, VectorKey, factor_base};

/// A coordinate of the torso origin in the world: `r = p_axis − target` (m), the height for an
/// apex goal, x for a forward jump's travel.
#[derive(Debug, Clone)]
pub struct TorsoPosition {
    pose: PoseKey,
    axis: usize,
    target: f64,
    keys: [Key; 1],
    noise: Noise,
}

impl TorsoPosition {
    /// The torso (pose `pose`) at `target` m above the ground (thesis §5.2's height goal).
    pub fn height(pose: PoseKey, target: f64, noise: Noise) -> Result<Self, GraphError> {
        Self::along(pose, 2, target, noise)
    }

    /// The torso (pose `pose`) at world x = `target` m (a forward jump's travel at touchdown).
    pub fn forward(pose: PoseKey, target: f64, noise: Noise) -> Result<Self, GraphError> {
        Self::along(pose, 0, target, noise)
    }

    fn along(pose: PoseKey, axis: usize, target: f64, noise: Noise) -> Result<Self, GraphError> {
        if noise.dim() != 1 || !target.is_finite() {
            return Err(GraphError::InvalidParameter {
                factor: "goal_torso_position",
                reason: format!(
                    "target {target} m with a {}-D noise: expected a finite coordinate and 1-D noise",
                    noise.dim()
                ),
            });
        }
        Ok(Self {
            pose,
            axis,
            target,
            keys: [pose.into()],
            noise,
        })
    }
}

factor_base!(TorsoPosition, "goal_torso_position", 1, "The torso pose.");

impl Factor for TorsoPosition {
    const TANGENT_DIM: usize = 6;
    /// Thesis §5.2 goal: `r = p_axis − target`.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        r[0] = x.pose(self.pose)?.trans[self.axis] - self.target;
        Ok(())
    }
}

/// Vertical velocity of the torso origin: `r = (R v)_z` with the body twist (ω, v) (m/s).
#[derive(Debug, Clone)]
pub struct VerticalVelocity {
    pose: PoseKey,
    twist: VectorKey<6>,
    keys: [Key; 2],
    noise: Noise,
}

impl VerticalVelocity {
    /// Zero vertical velocity of the link with pose `pose` and body twist `twist`.
    pub fn new(pose: PoseKey, twist: VectorKey<6>, noise: Noise) -> Result<Self, GraphError> {
        if noise.dim() != 1 {
            return Err(GraphError::InvalidParameter {
                factor: "goal_vertical_velocity",
                reason: format!("a {}-D noise: expected 1-D", noise.dim()),
            });
        }
        Ok(Self {
            pose,
            twist,
            keys: [pose.into(), twist.into()],
            noise,
        })
    }
}

factor_base!(VerticalVelocity, "goal_vertical_velocity", 1, "Pose, then twist.");

impl Factor for VerticalVelocity {
    const TANGENT_DIM: usize = 12;
    /// Thesis §5.2 apex: `r = (R v)_z`.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        let t = x.pose(self.pose)?;
        let tw = x.vector(self.twist)?;
        r[0] = mat_vec(&t.rot, &[tw[3], tw[4], tw[5]])[2];
        Ok(())
    }
}

/// The torso at rest at the apex (thesis §5.2: the final state's whole twist is zero):
/// `r = V`, the body twist (ω, v) in rad/s and m/s.
#[derive(Debug, Clone)]
pub struct TorsoTwist {
    twist: VectorKey<6>,
    keys: [Key; 1],
    noise: Noise,
}

impl TorsoTwist {
    /// Zero body twist `twist`; 6-D noise.
    pub fn new(twist: VectorKey<6>, noise: Noise) -> Result<Self, GraphError> {
        if noise.dim() != 6 {
            return Err(GraphError::InvalidParameter {
                factor: "goal_torso_twist",
                reason: format!("a {}-D noise: expected 6-D", noise.dim()),
            });
        }
        Ok(Self {
            twist,
            keys: [twist.into()],
            noise,
        })
    }
}

factor_base!(TorsoTwist, "goal_torso_twist", 6, "The torso's body twist.");

impl Factor for TorsoTwist {
    const TANGENT_DIM: usize = 6;
    /// Thesis §5.2 final state: `r = V`.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        r.copy_from_slice(&x.vector(self.twist)?);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::graph::{Values, assert_jacobians_match_fd};
    use crate::spatial::{Pose, Twist, se3_exp};

    #[test]
    fn goal_factors_match_finite_differences_and_their_closed_forms() {
        let mut v = Values::new();
        let pose = se3_exp(&Twist::new(0.2, -0.3, 0.1, 0.05, 0.4, 1.1));
        let p = v.add_pose(pose);
        let tw = v.add_vector([0.3, -0.2, 0.5, 0.7, -0.4, 1.3]);
        let h = TorsoPosition::height(p, 1.2, Noise::unit(1)).unwrap();
        let ahead = TorsoPosition::forward(p, 0.3, Noise::unit(1)).unwrap();
        let z = VerticalVelocity::new(p, tw, Noise::unit(1)).unwrap();
        assert_jacobians_match_fd(&h, &v, 1e-6);
        assert_jacobians_match_fd(&z, &v, 1e-6);
        assert_jacobians_match_fd(&ahead, &v, 1e-6);
        let mut r = [0.0];
        crate::plan::graph::Linearize::evaluate(&h, &v, &mut r).unwrap();
        assert!((r[0] - (pose.trans.z - 1.2)).abs() < 1e-12);
        crate::plan::graph::Linearize::evaluate(&ahead, &v, &mut r).unwrap();
        assert!((r[0] - (pose.trans.x - 0.3)).abs() < 1e-12);
        crate::plan::graph::Linearize::evaluate(&z, &v, &mut r).unwrap();
        let world = pose.rot * nalgebra::Vector3::new(0.7, -0.4, 1.3);
        assert!((r[0] - world.z).abs() < 1e-12);
        let _ = Pose::identity();
        assert!(TorsoPosition::height(p, f64::NAN, Noise::unit(1)).is_err());
        assert!(TorsoPosition::forward(p, 0.1, Noise::unit(2)).is_err());
        assert!(VerticalVelocity::new(p, tw, Noise::unit(2)).is_err());
        let still = TorsoTwist::new(tw, Noise::unit(6)).unwrap();
        assert_jacobians_match_fd(&still, &v, 1e-6);
        let mut r6 = [0.0; 6];
        crate::plan::graph::Linearize::evaluate(&still, &v, &mut r6).unwrap();
        assert_eq!(r6, [0.3, -0.2, 0.5, 0.7, -0.4, 1.3]);
        assert!(TorsoTwist::new(tw, Noise::unit(1)).is_err());
    }
}
