//! The geometry of one joint (revolute, prismatic or fixed) of a [`Model`], with its transform
//! over a generic scalar.

use super::RigidError;
use super::spatial::{Six, lift6};
use crate::multibody::{JointKind, Model};
use crate::plan::graph::AdScalar;
use crate::plan::graph::lie::{PoseT, mat_vec, so3_exp};
use crate::plan::graph::scalar::c;
use crate::spatial::{Pose, Twist};
use nalgebra::Vector3;

/// A revolute, prismatic or fixed joint i of a model: what Eqs. 5.6–5.10 need of it.
#[derive(Debug, Clone, PartialEq)]
pub struct JointModel {
    /// Joint (= child link) index in the model.
    pub index: usize,
    /// Parent link index; `None` when the joint attaches the root to the world.
    pub parent: Option<usize>,
    /// Revolute, prismatic or fixed.
    pub kind: JointKind,
    /// Unit axis in the child frame.
    pub axis: Vector3<f64>,
    /// A point on the axis in the child frame (revolute joints).
    pub origin: Vector3<f64>,
    /// Home transform `M_{λ,i}`.
    pub home: Pose,
    /// Screw axis `A_i` in the child frame.
    pub screw: Twist,
    /// Index of the joint's position in `Configuration::q`; `None` for a fixed joint (no θ).
    pub q_index: Option<usize>,
}

impl JointModel {
    /// Joint `index` of `model`. A floating joint is refused: a floating root's pose, twist and
    /// acceleration are variables themselves, not functions of a θ.
    pub fn from_model(model: &Model, index: usize) -> Result<Self, RigidError> {
        let j = model.joints.get(index).ok_or(RigidError::JointOutOfRange {
            index,
            len: model.joints.len(),
        })?;
        let q_index = match (j.kind, model.q_index.get(index).copied().flatten()) {
            (JointKind::Revolute | JointKind::Prismatic, Some(k)) => Some(k),
            (JointKind::Fixed, _) => None,
            _ => {
                return Err(RigidError::UnsupportedJoint {
                    name: j.name.clone(),
                    kind: j.kind.name(),
                    reason: "joint factors relate links through a revolute, prismatic or fixed joint \
                             (a floating root's pose, twist and acceleration are variables themselves)",
                });
            }
        };
        Ok(Self {
            index,
            parent: model.parent.get(index).copied().flatten(),
            kind: j.kind,
            axis: j.axis,
            origin: j.origin,
            home: j.home,
            screw: model.screws.get(index).copied().unwrap_or_else(|| j.screw()),
            q_index,
        })
    }

    /// `T_{λ,i}(θ) = M_{λ,i} e^{[A_i]θ}` (pamkit's [`crate::multibody::joint_transform`], the
    /// inverse of thesis Eq. 5.6's `T_{i,i−1}`); `M_{λ,i}` for a fixed joint (θ ignored).
    pub fn transform<T: AdScalar>(&self, theta: T) -> PoseT<T> {
        let home = PoseT::<T>::from_pose(&self.home);
        let a = [c::<T>(self.axis[0]), c(self.axis[1]), c(self.axis[2])];
        let rel = match self.kind {
            JointKind::Fixed | JointKind::Floating => return home,
            JointKind::Prismatic => PoseT {
                rot: PoseT::<T>::identity().rot,
                trans: [a[0] * theta, a[1] * theta, a[2] * theta],
            },
            _ => {
                // Rotation about the axis through `origin`: R = exp([a]θ), p = (I − R) q.
                let r = so3_exp(&[a[0] * theta, a[1] * theta, a[2] * theta]);
                let q = [c::<T>(self.origin[0]), c(self.origin[1]), c(self.origin[2])];
                let rq = mat_vec(&r, &q);
                PoseT {
                    rot: r,
                    trans: [q[0] - rq[0], q[1] - rq[1], q[2] - rq[2]],
                }
            }
        };
        home.compose(&rel)
    }

    /// Whether the joint has a θ (revolute or prismatic).
    pub fn has_dof(&self) -> bool {
        self.q_index.is_some()
    }

    /// Check that θ keys are given exactly when the joint has a θ.
    pub(crate) fn check_theta<K>(&self, factor: &'static str, theta: &Option<K>) -> Result<(), RigidError> {
        if theta.is_some() == self.has_dof() {
            Ok(())
        } else {
            Err(RigidError::Graph(crate::plan::graph::GraphError::InvalidParameter {
                factor,
                reason: format!(
                    "joint {} ({}) {} θ variables",
                    self.index,
                    self.kind.name(),
                    if self.has_dof() { "needs" } else { "has no" }
                ),
            }))
        }
    }

    /// The screw axis lifted to `T`.
    pub fn screw_t<T: AdScalar>(&self) -> Six<T> {
        lift6(&self.screw)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::multibody::joint_transform;
    use crate::robots::jumping;

    #[test]
    fn transform_matches_multibody_and_bad_joints_are_refused() {
        let model = jumping::model().unwrap();
        let mut config = model.neutral();
        for (k, q) in config.q.iter_mut().enumerate() {
            *q = 0.3 + 0.2 * k as f64;
        }
        for i in 1..model.n_links() {
            let j = JointModel::from_model(&model, i).unwrap();
            let t = j.transform(config.q[j.q_index.unwrap()]).to_pose();
            let want = joint_transform(&model, i, &config);
            assert!((t.rot - want.rot).norm() < 1e-14 && (t.trans - want.trans).norm() < 1e-14);
        }
        assert!(matches!(
            JointModel::from_model(&model, 99),
            Err(RigidError::JointOutOfRange { index: 99, len: 5 })
        ));
        assert!(matches!(
            JointModel::from_model(&model, 0),
            Err(RigidError::UnsupportedJoint { .. })
        ));
    }
}
