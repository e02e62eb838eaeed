//! The marker-on-link factor of thesis §5.2: a marker's world point is its link-frame point
//! carried by the link's pose.

use pamkit::plan::graph::factors::check_noise;
use pamkit::plan::graph::{AdScalar, Factor, GraphError, Inputs, Key, Noise, PoseKey, VectorKey, factor_base};

/// `r = T_{0,l} · p_l − X` (3, m): link pose `T_{0,l}`, the marker's point on the link `p_l`
/// (a variable shared by every frame, so a misplaced marker can be estimated) and its world
/// point `X` in one frame.
///
/// Keys: link pose, link-frame point, world point.
#[derive(Debug, Clone)]
pub struct MarkerOnLink {
    link: PoseKey,
    local: VectorKey<3>,
    world: VectorKey<3>,
    keys: [Key; 3],
    noise: Noise,
}

impl MarkerOnLink {
    /// The factor tying `world` to `local` on `link` (3-D noise, m).
    pub fn new(link: PoseKey, local: VectorKey<3>, world: VectorKey<3>, noise: Noise) -> Result<Self, GraphError> {
        check_noise("marker_on_link", &noise, 3)?;
        Ok(Self {
            link,
            local,
            world,
            keys: [link.into(), local.into(), world.into()],
            noise,
        })
    }
}

factor_base!(
    MarkerOnLink,
    "marker_on_link",
    3,
    "Link pose, link-frame point, world point."
);

impl Factor for MarkerOnLink {
    const TANGENT_DIM: usize = 12;
    /// `T · p_l − X`.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        let t = x.pose(self.link)?;
        let p = t.transform_point(&x.vector(self.local)?);
        let w = x.vector(self.world)?;
        for d in 0..3 {
            r[d] = p[d] - w[d];
        }
        Ok(())
    }
}
