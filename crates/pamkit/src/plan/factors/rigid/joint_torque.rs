//! Joint torque factor, thesis Eq. 5.10.

use super::joint::JointModel;
use super::knot::KnotKeys;
use super::{RigidError, check_noise, key_at};
use crate::multibody::Model;
use crate::plan::graph::factor_base;
use crate::plan::graph::scalar::c;
use crate::plan::graph::{AdScalar, Factor, GraphError, Inputs, Key, Noise, ScalarKey, VectorKey};
use crate::spatial::Twist;

/// Eq. 5.10, `τ_i = F_iᵀ A_i`: `r = τ − A_iᵀ F_i` (1), with `F_i` the wrench through joint i in
/// the child frame (pamkit's RNEA `ws.tau[k] = A·F`). Keys: F_i, τ.
#[derive(Debug, Clone)]
pub struct JointTorque {
    screw: Twist,
    wrench: VectorKey<6>,
    tau: ScalarKey,
    keys: [Key; 2],
    noise: Noise,
}

impl JointTorque {
    /// τ of a joint with screw axis `screw` (child frame) from its wrench.
    pub fn new(screw: Twist, wrench: VectorKey<6>, tau: ScalarKey, noise: Noise) -> Result<Self, RigidError> {
        check_noise("joint_torque", &noise, 1)?;
        if screw.iter().any(|x| !x.is_finite()) {
            return Err(RigidError::NotFinite("joint screw axis"));
        }
        Ok(Self {
            screw,
            wrench,
            tau,
            keys: [wrench.into(), tau.into()],
            noise,
        })
    }

    /// The factor for joint `joint` of `model` on the variables of one knot.
    pub fn for_knot(model: &Model, joint: usize, knot: &KnotKeys, noise: Noise) -> Result<Self, RigidError> {
        let j = JointModel::from_model(model, joint)?;
        let w = key_at(&knot.wrench, joint, "knot wrenches")?.ok_or(RigidError::MissingKey {
            what: "knot wrenches (joint without a wrench variable)",
            index: joint,
            len: knot.wrench.len(),
        })?;
        let Some(k) = j.q_index else {
            return Err(RigidError::UnsupportedJoint {
                name: model.joints[joint].name.clone(),
                kind: j.kind.name(),
                reason: "a fixed joint has no torque (τ = Aᵀ F needs a revolute or prismatic joint)",
            });
        };
        let tau = key_at(&knot.tau, k, "knot joint torques")?;
        Self::new(j.screw, w, tau, noise)
    }
}

factor_base!(JointTorque, "joint_torque", 1, "F_i, τ.");

impl Factor for JointTorque {
    const TANGENT_DIM: usize = 7;
    /// `r = τ − Aᵀ F`.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        let f = x.vector(self.wrench)?;
        let mut s = c::<T>(0.0);
        for (i, fi) in f.iter().enumerate() {
            s += *fi * self.screw[i];
        }
        r[0] = x.scalar(self.tau)? - s;
        Ok(())
    }
}
