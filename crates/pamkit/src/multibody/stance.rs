//! Placing a floating robot so that its contact points sit on their ground anchors.

use super::kinematics::forward_kinematics;
use super::model::{Configuration, Model};
use super::workspace::Workspace;
use nalgebra::Vector3;

/// Ground anchor of each contact: where it is in the home configuration, dropped to z = 0.
pub fn ground_anchors(model: &Model, ws: &mut Workspace) -> Vec<Vector3<f64>> {
    forward_kinematics(model, ws, &model.neutral());
    model
        .contacts
        .iter()
        .map(|c| {
            let p = ws.pose[c.link].transform_point(&c.point);
            Vector3::new(p.x, p.y, 0.0)
        })
        .collect()
}

/// Translate the floating root (keeping its orientation) so the `contacts` best match
/// their `anchors` in the least-squares sense. Returns the largest remaining distance
/// of a contact from its anchor, m (0 when the pose fits the ground exactly).
pub fn place_on_anchors(
    model: &Model,
    ws: &mut Workspace,
    config: &mut Configuration,
    contacts: &[usize],
    anchors: &[Vector3<f64>],
) -> f64 {
    if contacts.is_empty() || !model.is_floating() {
        return 0.0;
    }
    forward_kinematics(model, ws, config);
    let mut shift = Vector3::zeros();
    for &c in contacts {
        let k = &model.contacts[c];
        shift += anchors[c] - ws.pose[k.link].transform_point(&k.point);
    }
    config.base.trans += shift / contacts.len() as f64;
    forward_kinematics(model, ws, config);
    contacts
        .iter()
        .map(|&c| {
            let k = &model.contacts[c];
            (ws.pose[k.link].transform_point(&k.point) - anchors[c]).norm()
        })
        .fold(0.0, f64::max)
}

/// The floating root's twist that keeps the `contacts` still for the given joint
/// rates (least squares, in `v[0..6]`). Returns the remaining contact speed, m/s or
/// rad/s (0 when the joint rates are compatible with the held contacts). Needs no prior
/// kinematics; allocates (for set-up, not hot loops).
pub fn root_velocity_for_contacts(
    model: &Model,
    ws: &mut Workspace,
    config: &Configuration,
    v: &mut [f64],
    contacts: &[usize],
) -> f64 {
    if contacts.is_empty() || !model.is_floating() {
        return 0.0;
    }
    v[..6].fill(0.0);
    super::kinematics::forward_velocity(model, ws, config, v);
    super::contact::contact_jacobian(model, ws, v, contacts);
    let m = ws.contact_rows;
    let j = ws.contact_jac.rows(0, m).into_owned();
    let jb = j.columns(0, 6).into_owned();
    let vj = nalgebra::DVector::from_column_slice(v);
    let rhs = -(&j * &vj);
    let scale = 1.0 + jb.amax();
    if let Ok(vb) = jb.svd(true, true).solve(&rhs, 1e-12 * scale) {
        v[..6].copy_from_slice(vb.as_slice());
    }
    let vv = nalgebra::DVector::from_column_slice(v);
    (&j * &vv).amax()
}
