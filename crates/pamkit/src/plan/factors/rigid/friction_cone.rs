//! The stance inequalities of a pinned foot, by the simulator's Coulomb rule
//! ([`crate::sim`]: a foot sticks while `|F_t| ≤ μ F_n`): the ground pushes, `F_n ≥ 0`, and the
//! tangential force stays inside the friction cone, `|F_t| ≤ μ F_n`. The thesis' graph pins the
//! feet without either (§5.1.3); as hinge residuals they vanish inside the cone and grow
//! linearly outside it.

use super::spatial::lin;
use super::{RigidError, check_noise};
use crate::plan::graph::factor_base;
use crate::plan::graph::lie::mat_vec;
use crate::plan::graph::scalar::c;
use crate::plan::graph::{AdScalar, Factor, GraphError, Inputs, Key, Noise, PoseKey, VectorKey};

/// Smoothing of |F_t| at zero, N (keeps its derivative finite where the foot carries no
/// tangential force).
const TANGENTIAL_EPS: f64 = 1e-6;

/// `max(x, 0)`.
#[inline]
fn hinge<T: AdScalar>(x: T) -> T {
    if x.re() > 0.0 { x } else { c(0.0) }
}

/// Friction cone of a held contact (ground normal +z): `r = [max(−F_n, 0), max(|F_t| − μ F_n, 0)]`
/// (N) with `F = R f` the world ground force of the contact wrench. Keys: foot link pose,
/// contact wrench.
#[derive(Debug, Clone)]
pub struct FrictionCone {
    mu: f64,
    pose: PoseKey,
    wrench: VectorKey<6>,
    keys: [Key; 2],
    noise: Noise,
}

impl FrictionCone {
    /// The cone of coefficient `mu` (finite, ≥ 0) for the contact whose link has pose `pose` and
    /// contact wrench `wrench`; 2-D noise.
    pub fn new(mu: f64, pose: PoseKey, wrench: VectorKey<6>, noise: Noise) -> Result<Self, RigidError> {
        check_noise("friction_cone", &noise, 2)?;
        if !(mu.is_finite() && mu >= 0.0) {
            return Err(RigidError::Graph(GraphError::InvalidParameter {
                factor: "friction_cone",
                reason: format!("friction coefficient {mu} must be finite and ≥ 0"),
            }));
        }
        Ok(Self {
            mu,
            pose,
            wrench,
            keys: [pose.into(), wrench.into()],
            noise,
        })
    }
}

factor_base!(FrictionCone, "friction_cone", 2, "Foot pose, then contact wrench.");

impl Factor for FrictionCone {
    const TANGENT_DIM: usize = 12;
    /// Unilateral normal force, then the cone.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        let t = x.pose(self.pose)?;
        let f = mat_vec(&t.rot, &lin(&x.vector(self.wrench)?));
        let eps = c::<T>(TANGENTIAL_EPS);
        let tangential = (f[0] * f[0] + f[1] * f[1] + eps * eps).sqrt() - eps;
        r[0] = hinge(-f[2]);
        r[1] = hinge(tangential - f[2] * self.mu);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::graph::{Linearize, Values, assert_jacobians_match_fd};
    use crate::spatial::Pose;

    fn residual(f: &FrictionCone, v: &Values) -> [f64; 2] {
        let mut r = [0.0; 2];
        f.evaluate(v, &mut r).unwrap();
        r
    }

    #[test]
    fn zero_inside_the_cone_and_the_excess_outside_it() {
        // A foot rotated about z: the world force is R f whatever the link's orientation.
        let pose = Pose::from_xyz_rpy(
            nalgebra::Vector3::new(0.1, 0.0, 0.02),
            nalgebra::Vector3::new(0.0, 0.0, 0.7),
        );
        let world = |fx: f64, fz: f64| {
            let f = pose.rot.transpose() * nalgebra::Vector3::new(fx, 0.0, fz);
            [0.0, 0.0, 0.0, f.x, f.y, f.z]
        };
        let mut v = Values::new();
        let p = v.add_pose(pose);
        let inside = v.add_vector(world(8.0, 10.0));
        let sliding = v.add_vector(world(12.0, 10.0));
        let pulling = v.add_vector(world(0.0, -3.0));
        let noise = Noise::unit(2);
        let cone = |w| FrictionCone::new(0.9, p, w, noise.clone()).unwrap();
        assert_eq!(residual(&cone(inside), &v), [0.0, 0.0]);
        let r = residual(&cone(sliding), &v);
        assert!(r[0] == 0.0 && (r[1] - (12.0 - 9.0)).abs() < 1e-5, "{r:?}");
        let r = residual(&cone(pulling), &v);
        assert!((r[0] - 3.0).abs() < 1e-12 && (r[1] - 2.7).abs() < 1e-5, "{r:?}");
        assert_jacobians_match_fd(&cone(sliding), &v, 1e-6);
        assert_jacobians_match_fd(&cone(pulling), &v, 1e-6);
        assert!(FrictionCone::new(-0.1, p, inside, Noise::unit(2)).is_err());
        assert!(FrictionCone::new(0.9, p, inside, Noise::unit(1)).is_err());
    }
}
