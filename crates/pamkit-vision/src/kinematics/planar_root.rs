//! A planar robot's root stays in its plane: the jumping robot of thesis ch. 5 moves in the
//! x–z plane, and out-of-plane drift of the real robot is allowed only as much as its σ says.

use nalgebra::Vector3;
use pamkit::multibody::pin_normals;
use pamkit::plan::graph::factors::check_noise;
use pamkit::plan::graph::lie::mat_vec;
use pamkit::plan::graph::scalar::c;
use pamkit::plan::graph::{AdScalar, Factor, GraphError, Inputs, Key, Noise, PoseKey, factor_base};

/// `r = (n·p, e₁·R n, e₂·R n)` (3; m, then rad to first order): the root's origin on the plane
/// through the world origin with normal `n`, and its `n` axis along `n` (it turns only about
/// the normal). `e₁, e₂` span the plane.
///
/// Key: the root link's pose.
#[derive(Debug, Clone)]
pub struct PlanarRoot {
    pose: PoseKey,
    normal: [f64; 3],
    in_plane: [[f64; 3]; 2],
    keys: [Key; 1],
    noise: Noise,
}

impl PlanarRoot {
    /// The factor for plane normal `normal` (any length but zero) with 3-D noise (m, rad, rad).
    pub fn new(pose: PoseKey, normal: [f64; 3], noise: Noise) -> Result<Self, GraphError> {
        check_noise("planar_root", &noise, 3)?;
        let len = normal.iter().map(|x| x * x).sum::<f64>().sqrt();
        if !(len.is_finite() && len > 0.0) {
            return Err(GraphError::InvalidParameter {
                factor: "planar_root",
                reason: format!("plane normal {normal:?}: expected a finite, nonzero direction"),
            });
        }
        let n = normal.map(|x| x / len);
        let (e1, e2) = pin_normals(&Vector3::from(n));
        Ok(Self {
            pose,
            normal: n,
            in_plane: [e1.into(), e2.into()],
            keys: [pose.into()],
            noise,
        })
    }
}

factor_base!(PlanarRoot, "planar_root", 3, "The root link's pose.");

impl Factor for PlanarRoot {
    const TANGENT_DIM: usize = 6;
    /// Offset from the plane and tilt of the normal axis.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        let t = x.pose(self.pose)?;
        let n = self.normal.map(c::<T>);
        r[0] = t.trans[0] * self.normal[0] + t.trans[1] * self.normal[1] + t.trans[2] * self.normal[2];
        let rn = mat_vec(&t.rot, &n);
        for (k, e) in self.in_plane.iter().enumerate() {
            r[1 + k] = rn[0] * e[0] + rn[1] * e[1] + rn[2] * e[2];
        }
        Ok(())
    }
}
