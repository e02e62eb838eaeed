//! Forward kinematics, link twists and accelerations, Jacobians and centre of mass
//! (thesis Eqs. 4.20–4.22).

use super::model::{Configuration, JointKind, Model};
use super::workspace::Workspace;
use crate::spatial::{Pose, Twist, ad_twist, angular, linear, so3_exp};
use nalgebra::{DMatrix, DVector, Vector3};

/// `T_{λ,i}(θ) = M_{λ,i} e^{[A_i]θ}`: the inverse of thesis Eq. 4.20's `T_{i,i−1}`.
#[inline]
pub fn joint_transform(model: &Model, i: usize, config: &Configuration) -> Pose {
    let j = &model.joints[i];
    match j.kind {
        JointKind::Fixed => j.home,
        JointKind::Floating => config.base,
        JointKind::Revolute => {
            let th = config.q[model.q_index[i].unwrap_or(0)];
            // Rotation about the axis through `origin`: R = exp([a]θ), p = (I − R) q.
            let r = so3_exp(&(j.axis * th));
            let p = j.origin - r * j.origin;
            j.home.compose(&Pose::new(r, p))
        }
        JointKind::Prismatic => {
            let d = config.q[model.q_index[i].unwrap_or(0)];
            j.home.compose(&Pose::from_translation(j.axis * d))
        }
    }
}

/// The velocity of joint i in its child frame: `A_i θ̇_i`, or the root twist when floating.
#[inline]
pub fn joint_velocity(model: &Model, i: usize, v: &[f64]) -> Twist {
    let k = model.v_index[i];
    match model.joints[i].kind {
        JointKind::Fixed => Twist::zeros(),
        JointKind::Floating => Twist::from_column_slice(&v[k..k + 6]),
        JointKind::Revolute | JointKind::Prismatic => model.screws[i] * v[k],
    }
}

/// Poses of every link: `ws.x_parent` (in the parent) and `ws.pose` (in the world).
pub fn forward_kinematics(model: &Model, ws: &mut Workspace, config: &Configuration) {
    assert_eq!(
        config.q.len(),
        model.nq,
        "configuration has the wrong number of joint positions"
    );
    for i in 0..model.n_links() {
        let x = joint_transform(model, i, config);
        ws.x_parent[i] = x;
        ws.pose[i] = match model.parent[i] {
            Some(p) => ws.pose[p].compose(&x),
            None => x,
        };
    }
}

/// Poses and body twists of every link, thesis Eq. 4.21.
pub fn forward_velocity(model: &Model, ws: &mut Workspace, config: &Configuration, v: &[f64]) {
    assert_eq!(v.len(), model.nv, "velocity has the wrong length");
    forward_kinematics(model, ws, config);
    for i in 0..model.n_links() {
        let vj = joint_velocity(model, i, v);
        ws.twist[i] = match model.parent[i] {
            Some(p) => ws.x_parent[i].inv_act_twist(&ws.twist[p]) + vj,
            None => vj,
        };
    }
}

/// Body accelerations given twists already computed, thesis Eq. 4.22. The world
/// accelerates at `base_accel` (use `(0, −g)` to fold gravity into the dynamics).
pub(crate) fn acceleration_pass(
    model: &Model,
    x_parent: &[Pose],
    twist: &[Twist],
    v: &[f64],
    a: Option<&[f64]>,
    base_accel: &Twist,
    out: &mut [Twist],
) {
    for i in 0..model.n_links() {
        let parent_acc = match model.parent[i] {
            Some(p) => out[p],
            None => *base_accel,
        };
        let mut acc = x_parent[i].inv_act_twist(&parent_acc);
        let vj = joint_velocity(model, i, v);
        if model.joints[i].kind != JointKind::Floating {
            acc += ad_twist(&twist[i], &vj);
        }
        if let Some(a) = a {
            acc += joint_velocity(model, i, a);
        }
        out[i] = acc;
    }
}

/// Poses, twists and body accelerations (without gravity) of every link, Eqs. 4.20–4.22.
pub fn forward_acceleration(model: &Model, ws: &mut Workspace, config: &Configuration, v: &[f64], a: &[f64]) {
    assert_eq!(a.len(), model.nv, "acceleration has the wrong length");
    forward_velocity(model, ws, config, v);
    acceleration_pass(
        model,
        &ws.x_parent,
        &ws.twist,
        v,
        Some(a),
        &Twist::zeros(),
        &mut ws.accel,
    );
}

/// Call `f(column, A)` for every velocity coordinate that moves `link`, with `A` the
/// unit motion of that coordinate in the link's frame, from the world poses `pose`.
pub(crate) fn jacobian_columns(model: &Model, pose: &[Pose], link: usize, mut f: impl FnMut(usize, Twist)) {
    let inv_i = pose[link].inverse();
    let mut j = Some(link);
    while let Some(jj) = j {
        let t_ij = inv_i.compose(&pose[jj]);
        let k = model.v_index[jj];
        match model.joints[jj].kind {
            JointKind::Fixed => {}
            JointKind::Revolute | JointKind::Prismatic => f(k, t_ij.act_twist(&model.screws[jj])),
            JointKind::Floating => {
                for c in 0..6 {
                    let mut e = Twist::zeros();
                    e[c] = 1.0;
                    f(k + c, t_ij.act_twist(&e));
                }
            }
        }
        j = model.parent[jj];
    }
}

/// Body Jacobian of `link` (6 × nv): `V_link = J_b v` in the link frame. Needs kinematics.
pub fn body_jacobian(model: &Model, ws: &Workspace, link: usize, out: &mut DMatrix<f64>) {
    assert_eq!(out.shape(), (6, model.nv), "body Jacobian must be 6 × nv");
    out.fill(0.0);
    jacobian_columns(model, &ws.pose, link, |k, col| out.set_column(k, &col));
}

/// World-frame linear velocity of a point `p` (link frame) of a link with body twist `v`.
#[inline]
pub fn point_velocity(pose: &Pose, twist: &Twist, p: &Vector3<f64>) -> Vector3<f64> {
    pose.rot * (linear(twist) + angular(twist).cross(p))
}

/// World-frame acceleration of point `p` given the link's body twist and acceleration.
#[inline]
pub fn point_acceleration(pose: &Pose, twist: &Twist, accel: &Twist, p: &Vector3<f64>) -> Vector3<f64> {
    let w = angular(twist);
    let vp = linear(twist) + w.cross(p);
    pose.rot * (linear(accel) + angular(accel).cross(p) + w.cross(&vp))
}

/// Centre of mass of the whole robot in the world, m. Needs kinematics.
pub fn center_of_mass(model: &Model, ws: &Workspace) -> Vector3<f64> {
    let mut s = Vector3::zeros();
    for (i, l) in model.links.iter().enumerate() {
        s += ws.pose[i].transform_point(&l.inertia.com) * l.inertia.mass;
    }
    s / model.total_mass()
}

/// Centre-of-mass velocity in the world, m/s. Needs [`forward_velocity`].
pub fn com_velocity(model: &Model, ws: &Workspace) -> Vector3<f64> {
    let mut s = Vector3::zeros();
    for (i, l) in model.links.iter().enumerate() {
        s += point_velocity(&ws.pose[i], &ws.twist[i], &l.inertia.com) * l.inertia.mass;
    }
    s / model.total_mass()
}

/// Centre-of-mass acceleration in the world, m/s². Needs [`forward_acceleration`].
pub fn com_acceleration(model: &Model, ws: &Workspace) -> Vector3<f64> {
    let mut s = Vector3::zeros();
    for (i, l) in model.links.iter().enumerate() {
        s += point_acceleration(&ws.pose[i], &ws.twist[i], &ws.accel[i], &l.inertia.com) * l.inertia.mass;
    }
    s / model.total_mass()
}

/// Kinetic energy ½ Σ Vᵢᵀ Gᵢ Vᵢ, J. Needs [`forward_velocity`].
pub fn kinetic_energy(model: &Model, ws: &Workspace) -> f64 {
    model
        .links
        .iter()
        .enumerate()
        .map(|(i, l)| l.inertia.kinetic_energy(&ws.twist[i]))
        .sum()
}

/// Gravitational potential energy −Σ mᵢ g·cᵢ, J (zero at the world origin). Needs kinematics.
pub fn potential_energy(model: &Model, ws: &Workspace) -> f64 {
    model
        .links
        .iter()
        .enumerate()
        .map(|(i, l)| -l.inertia.mass * model.gravity.dot(&ws.pose[i].transform_point(&l.inertia.com)))
        .sum()
}

/// Advance a configuration by velocity `v` for time `dt`: the root by `T·exp([V]dt)`,
/// joints by `q + q̇ dt` (the exponential map keeps the root pose on SE(3)).
pub fn integrate_configuration(model: &Model, config: &mut Configuration, v: &[f64], dt: f64) {
    if model.is_floating() {
        let xi = Twist::from_column_slice(&v[0..6]) * dt;
        config.base = config.base.compose(&crate::spatial::se3_exp(&xi));
    }
    for k in 0..model.nq {
        config.q[k] += v[model.v_of_q(k)] * dt;
    }
}

/// The velocity `v` that carries `from` to `to` in unit time (inverse of [`integrate_configuration`]).
pub fn configuration_difference(model: &Model, from: &Configuration, to: &Configuration) -> DVector<f64> {
    let mut d = DVector::zeros(model.nv);
    if model.is_floating() {
        let xi = crate::spatial::se3_log(&from.base.inverse().compose(&to.base));
        d.fixed_rows_mut::<6>(0).copy_from(&xi);
    }
    for k in 0..model.nq {
        d[model.v_of_q(k)] = to.q[k] - from.q[k];
    }
    d
}
