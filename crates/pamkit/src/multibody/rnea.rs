//! Recursive Newton–Euler inverse dynamics (thesis Eqs. 4.21–4.25).

use super::kinematics::{acceleration_pass, forward_velocity};
use super::model::{Configuration, JointKind, Model};
use super::workspace::Workspace;
use crate::spatial::{Twist, Wrench, ad_transpose_wrench, stack};
use nalgebra::{DVector, Vector3};

/// Recursive Newton–Euler: the generalised forces τ = M(q)a + h(q, v) − (external),
/// written to `ws.tau` (length nv; the floating root's entries are the wrench on it).
///
/// `external[i]`, if given, is a wrench applied to link i in its own frame.
/// Thesis Eqs. 4.21–4.22 forward, 4.24 backward, 4.25 for the joint forces.
pub fn rnea<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    config: &Configuration,
    v: &[f64],
    a: &[f64],
    external: Option<&[Wrench]>,
) -> &'w DVector<f64> {
    assert_eq!(a.len(), model.nv, "acceleration has the wrong length");
    forward_velocity(model, ws, config, v);
    let g = gravity_twist(&model.gravity);
    acceleration_pass(model, &ws.x_parent, &ws.twist, v, Some(a), &g, &mut ws.accel);
    backward_pass(model, ws, external);
    &ws.tau
}

/// Bias forces h(q, v) = Coriolis + centrifugal + gravity, written to `ws.bias`.
pub fn bias_forces<'w>(model: &Model, ws: &'w mut Workspace, config: &Configuration, v: &[f64]) -> &'w DVector<f64> {
    forward_velocity(model, ws, config, v);
    let g = gravity_twist(&model.gravity);
    acceleration_pass(model, &ws.x_parent, &ws.twist, v, None, &g, &mut ws.accel);
    backward_pass(model, ws, None);
    ws.bias.copy_from(&ws.tau);
    &ws.bias
}

/// The world's apparent acceleration `(0, −g)` that folds gravity into Eq. 4.22.
#[inline]
pub(crate) fn gravity_twist(g: &Vector3<f64>) -> Twist {
    stack(&Vector3::zeros(), &(-g))
}

/// Eq. 4.24 from the leaves to the root, then Eq. 4.25, using `ws.twist` and `ws.accel`.
fn backward_pass(model: &Model, ws: &mut Workspace, external: Option<&[Wrench]>) {
    let n = model.n_links();
    for i in 0..n {
        let g = &model.links[i].inertia;
        let mut f = g.momentum(&ws.accel[i]) - ad_transpose_wrench(&ws.twist[i], &g.momentum(&ws.twist[i]));
        if let Some(ext) = external {
            f -= ext[i];
        }
        ws.wrench[i] = f;
    }
    for i in (0..n).rev() {
        let f = ws.wrench[i];
        let k = model.v_index[i];
        match model.joints[i].kind {
            JointKind::Fixed => {}
            JointKind::Revolute | JointKind::Prismatic => ws.tau[k] = model.screws[i].dot(&f),
            JointKind::Floating => ws.tau.fixed_rows_mut::<6>(k).copy_from(&f),
        }
        if let Some(p) = model.parent[i] {
            let fp = ws.x_parent[i].inv_coadjoint_wrench(&f);
            ws.wrench[p] += fp;
        }
    }
}
