//! The rigid-body dynamics sub-graph of the jump planner (thesis §5.1.3, Eqs. 5.6–5.10,
//! Fig. 5.3) and its trapezoidal collocation between knots (Eq. 5.5), written in pamkit's own
//! conventions so that every residual vanishes on states made by [`crate::multibody`].
//!
//! # Variables of one knot ([`KnotKeys`], filled by [`fill_knot`] + [`KnotKeys::insert`])
//!
//! | per | variable | kind | meaning (pamkit name) |
//! |-----|----------|------|-----------------------|
//! | link i | `pose[i]` | [`PoseKey`](crate::plan::graph::PoseKey) | `T_{0,i}`, link frame in the world (`ws.pose`) |
//! | link i | `twist[i]` | `VectorKey<6>` | body twist `V_i = (ω, v)` in {i} (`ws.twist`) |
//! | link i | `accel[i]` | `VectorKey<6>` | body acceleration `V̇_i` in {i}, **without** gravity ([`forward_acceleration`](crate::multibody::forward_acceleration)) |
//! | link i | `wrench[i]` | `Option<VectorKey<6>>` | wrench `F_i = (m, f)` through joint i on link i, in {i} (`ws.wrench` of RNEA); `None` for a floating root, whose joint transmits nothing |
//! | 1-DOF joint k | `q[k]`, `qd[k]`, `qdd[k]`, `tau[k]` | `ScalarKey` | θ, θ̇, θ̈, τ in `Configuration::q` order |
//! | contact c | `contact_wrench[c]` | `VectorKey<6>` | wrench of the ground on the contact's link, in the link frame about its origin (zero when aerial) |
//!
//! A floating root's pose, twist and acceleration *are* the base configuration and the first
//! six entries of `v` and `a`, so no joint factor ties them to the world.
//!
//! # Factors
//!
//! - [`JointPose`] (5.6), [`JointTwist`] (5.7), [`JointAcceleration`] (5.8): a link's state from
//!   its parent's and the joint's θ, θ̇, θ̈ (revolute or prismatic; fixed joints take no θ).
//!   A root attached to the world by such a joint has no parent keys (the world is at rest).
//! - [`LinkWrench`] (5.9): Newton–Euler balance of one link, with gravity and contacts.
//! - [`JointTorque`] (5.10): τ = Aᵀ F.
//! - [`contact`]: a pinned foot's pose/twist/acceleration and zero pin moment; an aerial foot's
//!   zero wrench; the liftoff and touchdown guards; [`friction_cone`]: a held foot's unilateral
//!   normal force and Coulomb cone.
//! - [`collocation`]: trapezoidal collocation (5.5) of scalar pairs, vectors and poses;
//!   [`hermite_simpson`]: the fourth-order Hermite–Simpson collocation of the same quantities.
//! - [`add_knot_factors`]: every factor of one knot for a given contact mode;
//!   [`add_knot_collocation`]: the collocation factors between two knots.
//!
//! # Thesis ↔ pamkit
//!
//! - Joint transform: the thesis writes `T_{i,i−1}(θ) = e^{−[A_i]θ} M_{i,i−1}`; pamkit stores the
//!   inverse, `T_{λ,i}(θ) = M_{λ,i} e^{[A_i]θ}` ([`joint_transform`](crate::multibody::joint_transform)),
//!   with `A_i = (a, −a × q)` in the child frame. [`JointPose`] therefore writes
//!   `T_{0,i} = T_{0,λ} · T_{λ,i}(θ)`, and `[Ad_{T_{i,i−1}}] = [Ad_{T_{λ,i}⁻¹}]`.
//! - Twists `(ω, v)` and wrenches `(m, f)` are angular-first and in the body frame, as in
//!   [`crate::spatial`]; `ad` and `Ad` are those of thesis Eqs. 4.19 and 4.23.
//! - Gravity: pamkit's RNEA lets the world accelerate at `(0, −g)`; here the acceleration
//!   variables are the true ones (needed by the collocation of the floating base), and
//!   [`LinkWrench`] adds gravity explicitly as `G_i (0, R_iᵀ(−g))` — the same term.
//! - Contacts: the thesis pins the foot to an extra ground link with a zero-torque revolute
//!   joint; pamkit's [`ContactKind::Pin`](crate::multibody::ContactKind) fixes the foot point
//!   and the rotations about the two axes normal to the pin. The contact factors impose exactly
//!   that (point fixed, rotation only about the pin axis, no moment about it); pamkit's contact
//!   force λ (world force, then moments about [`pin_normals`](crate::multibody::pin_normals)) maps
//!   to the link-frame contact wrench `(p × Rᵀf + Rᵀ(m₁e₁ + m₂e₂), Rᵀf)`.
//!
//! ```
//! use pamkit::multibody::{Workspace, constrained_forward_dynamics};
//! use pamkit::plan::factors::rigid::{ContactMode, KnotKeys, PinnedFoot, add_knot_factors, fill_knot};
//! use pamkit::plan::graph::{CONSTRAINT_SIGMA, Graph, Linearize, Values};
//! use pamkit::robots::jumping;
//!
//! // Simulate the crouched robot with both feet pinned and fill a knot from it.
//! let model = jumping::model().unwrap();
//! let mut ws = Workspace::new(&model);
//! let config = jumping::crouch(&model, &mut ws, 0.6).unwrap();
//! let feet = jumping::feet(&model).unwrap();
//! let v = vec![0.0; model.nv];
//! let mut tau = vec![0.0; model.nv];
//! tau[6..].copy_from_slice(&[30.0, -10.0, -10.0, 30.0]);
//! let a = constrained_forward_dynamics(&model, &mut ws, &config, &v, &tau, &feet)?.clone();
//! let lambda = ws.contact_force.clone();
//! let state = fill_knot(&model, &mut ws, &config, &v, a.as_slice(), &feet, lambda.as_slice())?;
//!
//! // Its variables and factors: every residual vanishes on the simulated state.
//! let mut values = Values::new();
//! let keys = KnotKeys::insert(&model, &state, &mut values)?;
//! // One mode per model contact, in the model's contact order: here both feet pinned.
//! let modes: Vec<ContactMode> = (0..model.contacts.len())
//!     .map(|c| PinnedFoot::at(&model, c, &state).map(ContactMode::Pinned))
//!     .collect::<Result<_, _>>()?;
//! let mut graph = Graph::new();
//! add_knot_factors(&mut graph, &model, &keys, &modes, CONSTRAINT_SIGMA)?;
//! for f in graph.factors() {
//!     let mut r = vec![0.0; f.residual_dim()];
//!     f.evaluate(&values, &mut r)?;
//!     assert!(r.iter().all(|x| x.abs() < 1e-9), "{}: {r:?}", f.kind());
//! }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod collocation;
pub mod contact;
pub mod friction_cone;
pub mod hermite_simpson;
pub mod joint;
pub mod joint_acceleration;
pub mod joint_pose;
pub mod joint_torque;
pub mod joint_twist;
pub mod knot;
pub mod link_wrench;
pub mod spatial;

#[cfg(test)]
mod consistency_tests;

pub use collocation::{PoseTrapezoid, ScalarTrapezoid, VectorTrapezoid, add_knot_collocation};
pub use contact::{Aerial, FootAcceleration, FootPose, FootTwist, LiftoffGuard, PinMoment, PinnedFoot, TouchdownGuard};
pub use friction_cone::FrictionCone;
pub use hermite_simpson::{PoseHermiteSimpson, ScalarHermiteSimpson, VectorHermiteSimpson, add_interval_collocation};
pub use joint::JointModel;
pub use joint_acceleration::JointAcceleration;
pub use joint_pose::JointPose;
pub use joint_torque::JointTorque;
pub use joint_twist::JointTwist;
pub use knot::{ContactMode, KnotKeys, KnotState, add_knot_factors, fill_knot};
pub use link_wrench::LinkWrench;

use crate::plan::graph::{GraphError, Noise};

/// Why a rigid-body factor or knot could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RigidError {
    /// A joint index beyond the model's joints.
    #[error("joint index {index} is out of range: the model has {len} joints")]
    JointOutOfRange {
        /// The index given.
        index: usize,
        /// Number of joints.
        len: usize,
    },
    /// A link index beyond the model's links.
    #[error("link index {index} is out of range: the model has {len} links")]
    LinkOutOfRange {
        /// The index given.
        index: usize,
        /// Number of links.
        len: usize,
    },
    /// A contact index beyond the model's contacts.
    #[error("contact index {index} is out of range: the model has {len} contacts")]
    ContactOutOfRange {
        /// The index given.
        index: usize,
        /// Number of contacts.
        len: usize,
    },
    /// A joint kind the factor does not handle (e.g. a floating joint in a joint factor).
    #[error("joint \"{name}\" is {kind}: {reason}")]
    UnsupportedJoint {
        /// Joint name.
        name: String,
        /// Its kind.
        kind: &'static str,
        /// What the factor needs instead.
        reason: &'static str,
    },
    /// A slice or set of keys of the wrong length.
    #[error("{what} has length {found}, expected {expected}")]
    Dimension {
        /// What was sized.
        what: &'static str,
        /// Required length.
        expected: usize,
        /// Length given.
        found: usize,
    },
    /// A non-finite input.
    #[error("{0} contains a non-finite value")]
    NotFinite(&'static str),
    /// A contact listed twice as active.
    #[error("contact {0} is listed more than once as active")]
    DuplicateContact(usize),
    /// A knot's key list has no entry for the index a factor needs.
    #[error("{what} hold {len} keys; index {index} is missing")]
    MissingKey {
        /// Which key list.
        what: &'static str,
        /// The index asked for.
        index: usize,
        /// Length of the list.
        len: usize,
    },
    /// An error of the factor-graph core (noise dimension, key lookup, …).
    #[error(transparent)]
    Graph(#[from] GraphError),
}

/// The noise model must have the residual's dimension.
pub(crate) fn check_noise(factor: &'static str, noise: &Noise, dim: usize) -> Result<(), RigidError> {
    crate::plan::graph::factors::check_noise(factor, noise, dim).map_err(RigidError::from)
}

/// Entry `index` of a knot's key list, or a typed error.
/// The key of `index` in `keys` if there is an index (a root joint has no parent, a fixed
/// joint no coordinate), else `None`.
pub(crate) fn key_if<K: Copy>(keys: &[K], index: Option<usize>, what: &'static str) -> Result<Option<K>, RigidError> {
    index.map(|i| key_at(keys, i, what)).transpose()
}

pub(crate) fn key_at<K: Copy>(keys: &[K], index: usize, what: &'static str) -> Result<K, RigidError> {
    keys.get(index).copied().ok_or(RigidError::MissingKey {
        what,
        index,
        len: keys.len(),
    })
}
