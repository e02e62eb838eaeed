//! Ground-contact factors of the rigid sub-graph (thesis Fig. 5.3, red and blue factors, and
//! the guards of §5.1.2).
//!
//! A pinned foot is pamkit's [`ContactKind::Pin`] (the thesis' "revolute joint with zero
//! torque transmission" to a ground link): the contact point stays at its anchor and the link
//! only rotates about the pin axis, which is fixed in the link frame (`a_l = R_footᵀ a_world` at
//! pinning). A [`ContactKind::Point`] contact keeps only the point constraints. The contact
//! wrench variable `W = (m, f)` is the ground's wrench on the link, in the link frame about its
//! origin, so its moment about the contact point is `m − p × f`.

use super::knot::KnotState;
use super::spatial::{Vec3Ext, ang, lift3, lin};
use super::{RigidError, check_noise};
use crate::multibody::{ContactKind, Model, pin_normals};
use crate::plan::graph::factor_base;
use crate::plan::graph::lie::{Vec3, cross, dot, mat_vec};
use crate::plan::graph::{AdScalar, Factor, GraphError, Inputs, Key, Noise, PoseKey, VectorKey};
use nalgebra::{Matrix3, Vector3};

/// The pin axis of a pinned foot, in the world and in the link frame, with the two normals of
/// pamkit's [`pin_normals`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PinAxis {
    /// Unit pin axis in the world.
    pub world: Vector3<f64>,
    /// The pin axis in the link frame.
    pub link: Vector3<f64>,
    /// The world normals e₁, e₂ of the axis ([`pin_normals`]).
    pub normals_world: [Vector3<f64>; 2],
    /// The same normals in the link frame at pinning.
    pub normals_link: [Vector3<f64>; 2],
}

/// A foot held to the ground: which contact, where, and about which axis it may turn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PinnedFoot {
    /// Contact index in the model.
    pub contact: usize,
    /// The link carrying the contact point.
    pub link: usize,
    /// Contact point in the link frame.
    pub point: Vector3<f64>,
    /// Where the point is held, world frame.
    pub anchor: Vector3<f64>,
    /// The pin axis (`None` for a point contact: free rotation).
    pub pin: Option<PinAxis>,
}

impl PinnedFoot {
    /// Contact `contact` of `model` pinned at `anchor`, with the foot link's orientation
    /// `foot_rot` at pinning fixing the pin axis in the link frame.
    pub fn new(
        model: &Model,
        contact: usize,
        anchor: Vector3<f64>,
        foot_rot: &Matrix3<f64>,
    ) -> Result<Self, RigidError> {
        let c = model.contacts.get(contact).ok_or(RigidError::ContactOutOfRange {
            index: contact,
            len: model.contacts.len(),
        })?;
        if anchor.iter().chain(foot_rot.iter()).any(|x| !x.is_finite()) {
            return Err(RigidError::NotFinite("pinned-foot anchor or orientation"));
        }
        let pin = match c.kind {
            ContactKind::Point => None,
            ContactKind::Pin { axis } => {
                let world = axis.normalize();
                if !world.iter().all(|x| x.is_finite()) {
                    return Err(RigidError::NotFinite("pin axis"));
                }
                let (e1, e2) = pin_normals(&world);
                let rt = foot_rot.transpose();
                Some(PinAxis {
                    world,
                    link: rt * world,
                    normals_world: [e1, e2],
                    normals_link: [rt * e1, rt * e2],
                })
            }
        };
        Ok(Self {
            contact,
            link: c.link,
            point: c.point,
            anchor,
            pin,
        })
    }

    /// Contact `contact` pinned where it is in `state` (anchor and axis from the foot's pose).
    pub fn at(model: &Model, contact: usize, state: &KnotState) -> Result<Self, RigidError> {
        let c = model.contacts.get(contact).ok_or(RigidError::ContactOutOfRange {
            index: contact,
            len: model.contacts.len(),
        })?;
        let pose = state.pose.get(c.link).ok_or(RigidError::LinkOutOfRange {
            index: c.link,
            len: state.pose.len(),
        })?;
        Self::new(model, contact, pose.transform_point(&c.point), &pose.rot)
    }

    /// Number of kinematic constraint rows: 5 for a pin (as pamkit's contact Jacobian), 3 for a point.
    pub fn rows(&self) -> usize {
        if self.pin.is_some() { 5 } else { 3 }
    }
}

/// Pinned-foot pose (Fig. 5.3, red pose factor): `r = (R p + t − anchor, e₁·R a_l, e₂·R a_l)`
/// (5; 3 for a point contact): the point sits on its anchor and the pin axis keeps its world
/// direction. Key: the foot link's pose.
#[derive(Debug, Clone)]
pub struct FootPose {
    foot: PinnedFoot,
    pose: PoseKey,
    keys: [Key; 1],
    noise: Noise,
}

impl FootPose {
    /// The factor on the foot link's pose.
    pub fn new(foot: PinnedFoot, pose: PoseKey, noise: Noise) -> Result<Self, RigidError> {
        check_noise("foot_pose", &noise, foot.rows())?;
        Ok(Self {
            foot,
            pose,
            keys: [pose.into()],
            noise,
        })
    }
}

factor_base!(FootPose, "foot_pose", noise, "The foot link's pose.");

impl Factor for FootPose {
    const TANGENT_DIM: usize = 6;
    /// Point on anchor, axis aligned.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        let t = x.pose(self.pose)?;
        let p = t.transform_point(&lift3(&self.foot.point));
        for d in 0..3 {
            r[d] = p[d] - self.foot.anchor[d];
        }
        if let Some(pin) = &self.foot.pin {
            let a = mat_vec(&t.rot, &lift3(&pin.link));
            for (k, e) in pin.normals_world.iter().enumerate() {
                r[3 + k] = dot(&a, &lift3(e));
            }
        }
        Ok(())
    }
}

/// Pinned-foot twist (red twist factor), pamkit's contact Jacobian rows `J v = 0` in the link
/// frame: `r = (v + ω × p, n₁·ω, n₂·ω)` (5; 3 for a point contact) — the point is still and the
/// link turns only about the pin. Key: the foot link's twist.
#[derive(Debug, Clone)]
pub struct FootTwist {
    foot: PinnedFoot,
    twist: VectorKey<6>,
    keys: [Key; 1],
    noise: Noise,
}

impl FootTwist {
    /// The factor on the foot link's body twist.
    pub fn new(foot: PinnedFoot, twist: VectorKey<6>, noise: Noise) -> Result<Self, RigidError> {
        check_noise("foot_twist", &noise, foot.rows())?;
        Ok(Self {
            foot,
            twist,
            keys: [twist.into()],
            noise,
        })
    }
}

factor_base!(FootTwist, "foot_twist", noise, "The foot link's twist.");

impl Factor for FootTwist {
    const TANGENT_DIM: usize = 6;
    /// Point velocity and off-axis angular velocity (link frame).
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        let v = x.vector(self.twist)?;
        let w = ang(&v);
        let vp = lin(&v).plus(&cross(&w, &lift3(&self.foot.point)));
        r[..3].copy_from_slice(&vp);
        if let Some(pin) = &self.foot.pin {
            for (k, n) in pin.normals_link.iter().enumerate() {
                r[3 + k] = dot(&w, &lift3(n));
            }
        }
        Ok(())
    }
}

/// Pinned-foot acceleration (red acceleration factor), `J q̈ + J̇ v = 0` in the link frame:
/// `r = (v̇ + ω̇ × p + ω × (v + ω × p), n₁·ω̇, n₂·ω̇)` (5; 3 for a point contact), the body-frame
/// form of pamkit's [`crate::multibody::point_acceleration`]. Keys: the foot link's twist and
/// acceleration.
#[derive(Debug, Clone)]
pub struct FootAcceleration {
    foot: PinnedFoot,
    twist: VectorKey<6>,
    accel: VectorKey<6>,
    keys: [Key; 2],
    noise: Noise,
}

impl FootAcceleration {
    /// The factor on the foot link's twist and acceleration.
    pub fn new(foot: PinnedFoot, twist: VectorKey<6>, accel: VectorKey<6>, noise: Noise) -> Result<Self, RigidError> {
        check_noise("foot_acceleration", &noise, foot.rows())?;
        Ok(Self {
            foot,
            twist,
            accel,
            keys: [twist.into(), accel.into()],
            noise,
        })
    }
}

factor_base!(
    FootAcceleration,
    "foot_acceleration",
    noise,
    "The foot link's twist, then acceleration."
);

impl Factor for FootAcceleration {
    const TANGENT_DIM: usize = 12;
    /// Point acceleration and off-axis angular acceleration (link frame).
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        let v = x.vector(self.twist)?;
        let a = x.vector(self.accel)?;
        let p = lift3(&self.foot.point);
        let w = ang(&v);
        let vp = lin(&v).plus(&cross(&w, &p));
        let ap = lin(&a).plus(&cross(&ang(&a), &p)).plus(&cross(&w, &vp));
        r[..3].copy_from_slice(&ap);
        if let Some(pin) = &self.foot.pin {
            for (k, n) in pin.normals_link.iter().enumerate() {
                r[3 + k] = dot(&ang(&a), &lift3(n));
            }
        }
        Ok(())
    }
}

/// Moment of a contact wrench about the contact point, link frame: `m − p × f`.
fn moment_about_point<T: AdScalar>(w: &[T; 6], p: &Vector3<f64>) -> Vec3<T> {
    let pf = cross(&lift3(p), &lin(w));
    let m = ang(w);
    [m[0] - pf[0], m[1] - pf[1], m[2] - pf[2]]
}

/// Zero torque through the pin (red wrench factor): `r = a_l · (m − p × f)` (1) — the ground
/// can push and hold the foot but not turn it about the pin; for a point contact, no moment at
/// all: `r = m − p × f` (3). Key: the contact wrench.
#[derive(Debug, Clone)]
pub struct PinMoment {
    foot: PinnedFoot,
    wrench: VectorKey<6>,
    keys: [Key; 1],
    noise: Noise,
}

impl PinMoment {
    /// The factor on the contact wrench of `foot`.
    pub fn new(foot: PinnedFoot, wrench: VectorKey<6>, noise: Noise) -> Result<Self, RigidError> {
        let dim = if foot.pin.is_some() { 1 } else { 3 };
        check_noise("pin_moment", &noise, dim)?;
        Ok(Self {
            foot,
            wrench,
            keys: [wrench.into()],
            noise,
        })
    }
}

factor_base!(PinMoment, "pin_moment", noise, "The contact wrench.");

impl Factor for PinMoment {
    const TANGENT_DIM: usize = 6;
    /// Moment about the point, along the pin axis (or all of it).
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        let m = moment_about_point(&x.vector(self.wrench)?, &self.foot.point);
        match &self.foot.pin {
            Some(pin) => r[0] = dot(&m, &lift3(&pin.link)),
            None => r.copy_from_slice(&m),
        }
        Ok(())
    }
}

/// Aerial foot (Fig. 5.3, blue factor): the interaction wrench with the ground is zero,
/// `r = W` (6). Key: the contact wrench.
#[derive(Debug, Clone)]
pub struct Aerial {
    wrench: VectorKey<6>,
    keys: [Key; 1],
    noise: Noise,
}

impl Aerial {
    /// The factor on a contact wrench.
    pub fn new(wrench: VectorKey<6>, noise: Noise) -> Result<Self, RigidError> {
        check_noise("aerial", &noise, 6)?;
        Ok(Self {
            wrench,
            keys: [wrench.into()],
            noise,
        })
    }
}

factor_base!(Aerial, "aerial", noise, "The contact wrench.");

impl Factor for Aerial {
    const TANGENT_DIM: usize = 6;
    /// `r = W`.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        r.copy_from_slice(&x.vector(self.wrench)?);
        Ok(())
    }
}

/// Liftoff guard (§5.1.2): the normal ground force vanishes, `r = n · (R f)` (1) with `n` the
/// world ground normal (+z) and `f` the force of the contact wrench. Keys: foot pose, contact wrench.
#[derive(Debug, Clone)]
pub struct LiftoffGuard {
    normal: Vector3<f64>,
    pose: PoseKey,
    wrench: VectorKey<6>,
    keys: [Key; 2],
    noise: Noise,
}

impl LiftoffGuard {
    /// The guard for the contact whose link has pose `pose` and contact wrench `wrench`
    /// (ground normal +z).
    pub fn new(pose: PoseKey, wrench: VectorKey<6>, noise: Noise) -> Result<Self, RigidError> {
        check_noise("liftoff_guard", &noise, 1)?;
        Ok(Self {
            normal: Vector3::z(),
            pose,
            wrench,
            keys: [pose.into(), wrench.into()],
            noise,
        })
    }
}

factor_base!(LiftoffGuard, "liftoff_guard", noise, "Foot pose, then contact wrench.");

impl Factor for LiftoffGuard {
    const TANGENT_DIM: usize = 12;
    /// `r = n · R f`.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        let t = x.pose(self.pose)?;
        let f = mat_vec(&t.rot, &lin(&x.vector(self.wrench)?));
        r[0] = dot(&f, &lift3(&self.normal));
        Ok(())
    }
}

/// Touchdown guard (§5.1.2): the foot point reaches the ground, `r = n · (R p + t) − h` (1) with
/// `n` = +z and `h` the ground height. Key: the foot link's pose.
#[derive(Debug, Clone)]
pub struct TouchdownGuard {
    point: Vector3<f64>,
    height: f64,
    pose: PoseKey,
    keys: [Key; 1],
    noise: Noise,
}

impl TouchdownGuard {
    /// The guard for contact `contact` of `model`, ground at height `height`.
    pub fn new(model: &Model, contact: usize, pose: PoseKey, height: f64, noise: Noise) -> Result<Self, RigidError> {
        check_noise("touchdown_guard", &noise, 1)?;
        let c = model.contacts.get(contact).ok_or(RigidError::ContactOutOfRange {
            index: contact,
            len: model.contacts.len(),
        })?;
        if !height.is_finite() {
            return Err(RigidError::NotFinite("ground height"));
        }
        Ok(Self {
            point: c.point,
            height,
            pose,
            keys: [pose.into()],
            noise,
        })
    }
}

factor_base!(TouchdownGuard, "touchdown_guard", noise, "The foot link's pose.");

impl Factor for TouchdownGuard {
    const TANGENT_DIM: usize = 6;
    /// `r = z_foot − h`.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        let p = x.pose(self.pose)?.transform_point(&lift3(&self.point));
        r[0] = p[2] - self.height;
        Ok(())
    }
}
