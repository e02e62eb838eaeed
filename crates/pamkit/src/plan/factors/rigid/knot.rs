//! The variables of one knot of the trajectory: their layout ([`KnotKeys`]), their values from
//! pamkit's own kinematics and dynamics ([`fill_knot`] → [`KnotState`]), and every rigid-body
//! factor of the knot ([`add_knot_factors`]).

use super::contact::{Aerial, FootAcceleration, FootPose, FootTwist, PinMoment, PinnedFoot};
use super::joint_acceleration::JointAcceleration;
use super::joint_pose::JointPose;
use super::joint_torque::JointTorque;
use super::joint_twist::JointTwist;
use super::link_wrench::LinkWrench;
use super::{RigidError, key_at};
use crate::multibody::{
    Configuration, ContactKind, JointKind, Model, Workspace, forward_acceleration, pin_normals, rnea,
};
use crate::plan::graph::{Graph, Noise, PoseKey, ScalarKey, Values, VectorKey};
use crate::spatial::{Pose, Twist, Wrench, stack};
use nalgebra::Vector3;

/// The values of one knot, in pamkit's conventions (see the [module docs](super)).
#[derive(Debug, Clone, PartialEq)]
pub struct KnotState {
    /// `T_{0,i}` per link.
    pub pose: Vec<Pose>,
    /// Body twist per link.
    pub twist: Vec<Twist>,
    /// Body acceleration per link, without gravity.
    pub accel: Vec<Twist>,
    /// Wrench through joint i on link i, frame {i}, per link (RNEA with the contact wrenches as
    /// external wrenches). For a floating root this is the unbalanced wrench, ≈ 0 on a
    /// dynamically consistent state.
    pub wrench: Vec<Wrench>,
    /// Joint positions, `Configuration::q` order.
    pub q: Vec<f64>,
    /// Joint rates.
    pub qd: Vec<f64>,
    /// Joint accelerations.
    pub qdd: Vec<f64>,
    /// Joint torques/forces, `τ = Aᵀ F`.
    pub tau: Vec<f64>,
    /// Ground wrench on each model contact's link (link frame, about its origin); zero if inactive.
    pub contact_wrench: Vec<Wrench>,
}

/// Fill every variable of a knot from pamkit's f64 kinematics and dynamics: poses, twists and
/// accelerations from [`forward_acceleration`], contact wrenches from pamkit's contact forces
/// λ (`contact_force`, rows as [`crate::multibody::contact_jacobian`] for the `active`
/// contacts, e.g. `ws.contact_force` after
/// [`constrained_forward_dynamics`](crate::multibody::constrained_forward_dynamics)), and joint
/// wrenches and torques from [`rnea()`] with those contact wrenches applied.
///
/// `a` is the generalized acceleration (e.g. `ws.qdd`); `contact_force` may be longer than
/// the active rows (only the first rows are read).
pub fn fill_knot(
    model: &Model,
    ws: &mut Workspace,
    config: &Configuration,
    v: &[f64],
    a: &[f64],
    active: &[usize],
    contact_force: &[f64],
) -> Result<KnotState, RigidError> {
    let dim = |what, expected, found| {
        if expected == found {
            Ok(())
        } else {
            Err(RigidError::Dimension { what, expected, found })
        }
    };
    dim("configuration q", model.nq, config.q.len())?;
    dim("velocity v", model.nv, v.len())?;
    dim("acceleration a", model.nv, a.len())?;
    if ws.pose.len() != model.n_links() || ws.tau.len() != model.nv {
        return Err(RigidError::Dimension {
            what: "workspace (made for another model?) links",
            expected: model.n_links(),
            found: ws.pose.len(),
        });
    }
    for (i, &c) in active.iter().enumerate() {
        if c >= model.contacts.len() {
            return Err(RigidError::ContactOutOfRange {
                index: c,
                len: model.contacts.len(),
            });
        }
        if active[..i].contains(&c) {
            return Err(RigidError::DuplicateContact(c));
        }
    }
    let rows = model.contact_rows(active);
    if contact_force.len() < rows {
        return Err(RigidError::Dimension {
            what: "contact forces of the active contacts",
            expected: rows,
            found: contact_force.len(),
        });
    }
    let base = &config.base;
    if config
        .q
        .iter()
        .chain(v)
        .chain(a)
        .chain(&contact_force[..rows])
        .chain(base.rot.iter())
        .chain(base.trans.iter())
        .any(|x| !x.is_finite())
    {
        return Err(RigidError::NotFinite(
            "knot state (q, base pose, v, a or contact forces)",
        ));
    }

    forward_acceleration(model, ws, config, v, a);
    let pose = ws.pose.clone();
    let twist = ws.twist.clone();
    let accel = ws.accel.clone();

    let n = model.n_links();
    let mut contact_wrench = vec![Wrench::zeros(); model.contacts.len()];
    let mut external = vec![Wrench::zeros(); n];
    let mut r = 0;
    for &c in active {
        let ct = &model.contacts[c];
        let lam = &contact_force[r..r + ct.kind.rows()];
        let f_world = Vector3::new(lam[0], lam[1], lam[2]);
        let m_world = match ct.kind {
            ContactKind::Point => Vector3::zeros(),
            ContactKind::Pin { axis } => {
                let (e1, e2) = pin_normals(&axis);
                e1 * lam[3] + e2 * lam[4]
            }
        };
        let rt = pose[ct.link].rot.transpose();
        let f = rt * f_world;
        let w = stack(&(ct.point.cross(&f) + rt * m_world), &f);
        contact_wrench[c] = w;
        external[ct.link] += w;
        r += ct.kind.rows();
    }
    rnea(model, ws, config, v, a, Some(&external));

    let mut q = config.q.clone();
    let (mut qd, mut qdd, mut tau) = (vec![0.0; model.nq], vec![0.0; model.nq], vec![0.0; model.nq]);
    for i in 0..n {
        if let Some(k) = model.q_index[i] {
            let vi = model.v_index[i];
            qd[k] = v[vi];
            qdd[k] = a[vi];
            tau[k] = ws.tau[vi];
            q[k] = config.q[k];
        }
    }
    Ok(KnotState {
        pose,
        twist,
        accel,
        wrench: ws.wrench.clone(),
        q,
        qd,
        qdd,
        tau,
        contact_wrench,
    })
}

/// The keys of one knot's variables (layout in the [module docs](super)).
#[derive(Debug, Clone, PartialEq)]
pub struct KnotKeys {
    /// Pose per link.
    pub pose: Vec<PoseKey>,
    /// Body twist per link.
    pub twist: Vec<VectorKey<6>>,
    /// Body acceleration per link (no gravity).
    pub accel: Vec<VectorKey<6>>,
    /// Joint wrench per link; `None` for a floating root.
    pub wrench: Vec<Option<VectorKey<6>>>,
    /// θ per 1-DOF joint (`Configuration::q` order).
    pub q: Vec<ScalarKey>,
    /// θ̇ per 1-DOF joint.
    pub qd: Vec<ScalarKey>,
    /// θ̈ per 1-DOF joint.
    pub qdd: Vec<ScalarKey>,
    /// τ per 1-DOF joint.
    pub tau: Vec<ScalarKey>,
    /// Ground wrench per model contact.
    pub contact_wrench: Vec<VectorKey<6>>,
}

/// Check a knot state's sizes against a model.
fn check_state(model: &Model, s: &KnotState) -> Result<(), RigidError> {
    let (n, nq, nc) = (model.n_links(), model.nq, model.contacts.len());
    for (what, expected, found) in [
        ("knot state poses", n, s.pose.len()),
        ("knot state twists", n, s.twist.len()),
        ("knot state accelerations", n, s.accel.len()),
        ("knot state wrenches", n, s.wrench.len()),
        ("knot state q", nq, s.q.len()),
        ("knot state q̇", nq, s.qd.len()),
        ("knot state q̈", nq, s.qdd.len()),
        ("knot state τ", nq, s.tau.len()),
        ("knot state contact wrenches", nc, s.contact_wrench.len()),
    ] {
        if expected != found {
            return Err(RigidError::Dimension { what, expected, found });
        }
    }
    Ok(())
}

impl KnotKeys {
    /// Add one knot's variables to `values`, initialized from `state`.
    pub fn insert(model: &Model, state: &KnotState, values: &mut Values) -> Result<KnotKeys, RigidError> {
        check_state(model, state)?;
        let six = |w: &Twist| -> [f64; 6] { std::array::from_fn(|i| w[i]) };
        let floating = model.is_floating();
        Ok(KnotKeys {
            pose: state.pose.iter().map(|p| values.add_pose(*p)).collect(),
            twist: state.twist.iter().map(|t| values.add_vector(six(t))).collect(),
            accel: state.accel.iter().map(|t| values.add_vector(six(t))).collect(),
            wrench: state
                .wrench
                .iter()
                .enumerate()
                .map(|(i, w)| (!(floating && i == 0)).then(|| values.add_vector(six(w))))
                .collect(),
            q: state.q.iter().map(|&x| values.add_scalar(x)).collect(),
            qd: state.qd.iter().map(|&x| values.add_scalar(x)).collect(),
            qdd: state.qdd.iter().map(|&x| values.add_scalar(x)).collect(),
            tau: state.tau.iter().map(|&x| values.add_scalar(x)).collect(),
            contact_wrench: state.contact_wrench.iter().map(|w| values.add_vector(six(w))).collect(),
        })
    }

    /// Overwrite this knot's variables in `values` with `state` (e.g. to re-initialize).
    pub fn assign(&self, model: &Model, state: &KnotState, values: &mut Values) -> Result<(), RigidError> {
        check_state(model, state)?;
        let six = |w: &Twist| -> [f64; 6] { std::array::from_fn(|i| w[i]) };
        for (i, p) in state.pose.iter().enumerate() {
            values.set_pose(key_at(&self.pose, i, "knot poses")?, *p)?;
            values.set_vector(key_at(&self.twist, i, "knot twists")?, six(&state.twist[i]))?;
            values.set_vector(key_at(&self.accel, i, "knot accelerations")?, six(&state.accel[i]))?;
            if let Some(k) = key_at(&self.wrench, i, "knot wrenches")? {
                values.set_vector(k, six(&state.wrench[i]))?;
            }
        }
        for k in 0..model.nq {
            values.set_scalar(key_at(&self.q, k, "knot joint angles")?, state.q[k])?;
            values.set_scalar(key_at(&self.qd, k, "knot joint rates")?, state.qd[k])?;
            values.set_scalar(key_at(&self.qdd, k, "knot joint accelerations")?, state.qdd[k])?;
            values.set_scalar(key_at(&self.tau, k, "knot joint torques")?, state.tau[k])?;
        }
        for (c, w) in state.contact_wrench.iter().enumerate() {
            values.set_vector(key_at(&self.contact_wrench, c, "knot contact wrenches")?, six(w))?;
        }
        Ok(())
    }
}

/// What a contact does at a knot.
// A pinned foot is ~200 bytes and a knot holds one mode per contact: boxing buys nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ContactMode {
    /// Held to the ground (red factors of Fig. 5.3).
    Pinned(PinnedFoot),
    /// In the air: zero interaction wrench (blue factor).
    Aerial,
}

/// Add every rigid-body factor of one knot to `graph` (Fig. 5.3): per non-floating joint
/// [`JointPose`], [`JointTwist`], [`JointAcceleration`], and [`JointTorque`] if it has a θ; per link
/// [`LinkWrench`]; per contact ([`ContactMode`], one per model contact) [`FootPose`],
/// [`FootTwist`], [`FootAcceleration`], [`PinMoment`] when pinned, [`Aerial`] otherwise. All
/// with isotropic noise `sigma` (e.g. [`crate::plan::graph::CONSTRAINT_SIGMA`]). Returns the
/// number of factors added. Fixed joints get the pose, twist and acceleration factors (no θ) but
/// no torque factor.
pub fn add_knot_factors(
    graph: &mut Graph,
    model: &Model,
    knot: &KnotKeys,
    modes: &[ContactMode],
    sigma: f64,
) -> Result<usize, RigidError> {
    add_knot_factors_with(graph, model, knot, modes, sigma, PinLevels::All)
}

/// Which levels of a pinned foot's constraint a knot carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PinLevels {
    /// Position, velocity and acceleration ([`FootPose`], [`FootTwist`], [`FootAcceleration`]).
    All,
    /// The acceleration level only: in a collocated trajectory, where the pin started, the
    /// integration carries position and velocity, and imposing them at every knot too would
    /// over-determine the graph.
    AccelerationOnly,
}

/// [`add_knot_factors`] with a choice of the pinned feet's constraint levels.
pub fn add_knot_factors_with(
    graph: &mut Graph,
    model: &Model,
    knot: &KnotKeys,
    modes: &[ContactMode],
    sigma: f64,
    levels: PinLevels,
) -> Result<usize, RigidError> {
    if modes.len() != model.contacts.len() {
        return Err(RigidError::Dimension {
            what: "contact modes (one per model contact)",
            expected: model.contacts.len(),
            found: modes.len(),
        });
    }
    let noise = |d: usize| Noise::isotropic(d, sigma).map_err(RigidError::from);
    let before = graph.len();
    for i in 0..model.n_links() {
        if model.joints[i].kind != JointKind::Floating {
            graph.add(JointPose::for_knot(model, i, knot, noise(6)?)?);
            graph.add(JointTwist::for_knot(model, i, knot, noise(6)?)?);
            graph.add(JointAcceleration::for_knot(model, i, knot, noise(6)?)?);
            if model.q_index[i].is_some() {
                graph.add(JointTorque::for_knot(model, i, knot, noise(1)?)?);
            }
        }
        graph.add(LinkWrench::for_knot(model, i, knot, noise(6)?)?);
    }
    for (c, mode) in modes.iter().enumerate() {
        let w = key_at(&knot.contact_wrench, c, "knot contact wrenches")?;
        match mode {
            ContactMode::Aerial => {
                graph.add(Aerial::new(w, noise(6)?)?);
            }
            ContactMode::Pinned(foot) => {
                if foot.contact != c {
                    return Err(RigidError::Graph(crate::plan::graph::GraphError::InvalidParameter {
                        factor: "add_knot_factors",
                        reason: format!("mode {c} pins contact {} instead", foot.contact),
                    }));
                }
                let link = foot.link;
                let pose = key_at(&knot.pose, link, "knot poses")?;
                let twist = key_at(&knot.twist, link, "knot twists")?;
                let accel = key_at(&knot.accel, link, "knot accelerations")?;
                let rows = foot.rows();
                if levels == PinLevels::All {
                    graph.add(FootPose::new(*foot, pose, noise(rows)?)?);
                    graph.add(FootTwist::new(*foot, twist, noise(rows)?)?);
                }
                graph.add(FootAcceleration::new(*foot, twist, accel, noise(rows)?)?);
                let m = if foot.pin.is_some() { 1 } else { 3 };
                graph.add(PinMoment::new(*foot, w, noise(m)?)?);
            }
        }
    }
    Ok(graph.len() - before)
}
