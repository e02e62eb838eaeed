//! Joint-space mass matrix by the composite-rigid-body algorithm (Featherstone ch. 6,
//! in the body-frame screw notation of thesis §4.4).

use super::kinematics::forward_kinematics;
use super::model::{Configuration, JointKind, Model};
use super::workspace::Workspace;
use crate::spatial::Twist;
use nalgebra::DMatrix;

/// Mass matrix M(q) (nv × nv, symmetric positive definite), written to `ws.mass_matrix`.
pub fn mass_matrix<'w>(model: &Model, ws: &'w mut Workspace, config: &Configuration) -> &'w DMatrix<f64> {
    forward_kinematics(model, ws, config);
    mass_matrix_from_kinematics(model, ws);
    &ws.mass_matrix
}

/// CRBA using the transforms already in `ws.x_parent`.
pub(crate) fn mass_matrix_from_kinematics(model: &Model, ws: &mut Workspace) {
    let n = model.n_links();
    for i in 0..n {
        ws.composite[i] = model.links[i].inertia;
    }
    for i in (1..n).rev() {
        if let Some(p) = model.parent[i] {
            // Ic_λ += Ad_{T_{i,λ}}ᵀ Ic_i Ad_{T_{i,λ}}: the subtree seen from the parent frame.
            let moved = ws.composite[i].transformed(&ws.x_parent[i]);
            ws.composite[p] = ws.composite[p].combined(&moved);
        }
    }
    ws.mass_matrix.fill(0.0);
    for i in 0..n {
        let dof = model.joints[i].kind.dof();
        for c in 0..dof {
            let s = motion_column(model, i, c);
            let col = model.v_index[i] + c;
            let mut f = ws.composite[i].momentum(&s);
            let mut j = i;
            loop {
                let kind = model.joints[j].kind;
                for r in 0..kind.dof() {
                    let row = model.v_index[j] + r;
                    let val = motion_column(model, j, r).dot(&f);
                    ws.mass_matrix[(row, col)] = val;
                    ws.mass_matrix[(col, row)] = val;
                }
                match model.parent[j] {
                    Some(p) => {
                        f = ws.x_parent[j].inv_coadjoint_wrench(&f);
                        j = p;
                    }
                    None => break,
                }
            }
        }
    }
}

/// Column `c` of joint i's motion subspace in its child frame.
#[inline]
fn motion_column(model: &Model, i: usize, c: usize) -> Twist {
    match model.joints[i].kind {
        JointKind::Floating => {
            let mut e = Twist::zeros();
            e[c] = 1.0;
            e
        }
        _ => model.screws[i],
    }
}
