//! Holonomic ground contacts (point and pin) that close kinematic loops, and the
//! dynamics under them with the constraint (ground reaction) forces.
//!
//! With `J` the contact Jacobian (world-frame point velocity, and for a pin the
//! angular velocity about the two axes normal to the pin), the dynamics are
//! `M q̈ + h = τ + Jᵀλ`, `J q̈ + J̇ v = 0`, solved through the Schur complement
//! `J M⁻¹ Jᵀ`. Redundant rows (both feet of a planar robot pinned in 3-D) are
//! handled by a pivoted factorisation; in-plane forces stay unique.

use super::forward::{DynamicsError, factor_mass_matrix, free_accelerations};
use super::kinematics::{acceleration_pass, forward_velocity, jacobian_columns, point_acceleration};
use super::model::{Configuration, ContactKind, Model};
use super::rnea::bias_forces;
use super::workspace::Workspace;
use crate::linalg::{backward_substitute, forward_substitute, semidefinite_solve};
use crate::spatial::{Twist, angular, linear};
use nalgebra::{DMatrix, DVector, Vector3};

/// Two unit vectors completing a pin axis to a right-handed frame (x, z for a y axis).
pub fn pin_normals(axis: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let a = axis.normalize();
    let seed = if a.x.abs() < 0.9 { Vector3::x() } else { Vector3::z() };
    let e1 = (seed - a * seed.dot(&a)).normalize();
    (e1, e1.cross(&a))
}

/// Fill `ws.contact_jac` and `ws.contact_bias` (J̇v) for the `active` contacts.
/// Needs [`forward_velocity`]. Rows per contact: world force x, y, z, then for a
/// pin the moments about its two normal axes ([`pin_normals`]).
pub fn contact_jacobian(model: &Model, ws: &mut Workspace, v: &[f64], active: &[usize]) {
    let rows = model.contact_rows(active);
    assert!(
        rows <= ws.contact_jac.nrows(),
        "more contact rows than the workspace holds"
    );
    acceleration_pass(model, &ws.x_parent, &ws.twist, v, None, &Twist::zeros(), &mut ws.accel0);
    ws.contact_rows = rows;
    let Workspace {
        contact_jac: jac,
        contact_bias: bias,
        pose,
        twist,
        accel0,
        ..
    } = ws;
    jac.fill(0.0);
    let mut r = 0;
    for &c in active {
        let contact = &model.contacts[c];
        let (link, p) = (contact.link, contact.point);
        let rot = pose[link].rot;
        let b = point_acceleration(&pose[link], &twist[link], &accel0[link], &p);
        bias.fixed_rows_mut::<3>(r).copy_from(&b);
        let normals = match contact.kind {
            ContactKind::Point => None,
            ContactKind::Pin { axis } => Some(pin_normals(&axis)),
        };
        if let Some((e1, e2)) = normals {
            let wdot = rot * angular(&accel0[link]);
            bias[r + 3] = e1.dot(&wdot);
            bias[r + 4] = e2.dot(&wdot);
        }
        jacobian_columns(model, pose, link, |k, col| {
            let lin = rot * (linear(&col) + angular(&col).cross(&p));
            for d in 0..3 {
                jac[(r + d, k)] = lin[d];
            }
            if let Some((e1, e2)) = normals {
                let w = rot * angular(&col);
                jac[(r + 3, k)] = e1.dot(&w);
                jac[(r + 4, k)] = e2.dot(&w);
            }
        });
        r += contact.kind.rows();
    }
}

/// The contact response shared by the dynamics and the impact: with the mass matrix
/// factored and the contact Jacobian built, solve `K λ = ws.tmp_c` for
/// `K = J M⁻¹ Jᵀ` (via `Y = L⁻¹Jᵀ`, `K = YᵀY`), store λ in `ws.contact_force`, and leave
/// the velocity change per unit time `M⁻¹Jᵀλ` in `ws.tmp_v`.
fn solve_contact_response(nv: usize, ws: &mut Workspace) {
    let m = ws.contact_rows;
    for r in 0..m {
        for k in 0..nv {
            ws.y[(k, r)] = ws.contact_jac[(r, k)];
        }
        let col = &mut ws.y.as_mut_slice()[r * nv..(r + 1) * nv];
        forward_substitute(&ws.mass_chol, nv, col);
    }
    schur_complement(&ws.y, nv, m, &mut ws.k);
    semidefinite_solve(&mut ws.k, m, &mut ws.tmp_c.as_mut_slice()[..m], 1e-10);
    for r in 0..m {
        ws.contact_force[r] = ws.tmp_c[r];
    }
    // M⁻¹Jᵀλ = L⁻ᵀ(Yλ): one backward substitution on the columns of Y already formed.
    let ld = ws.y.nrows();
    let ys = ws.y.as_slice();
    let v = ws.tmp_v.as_mut_slice();
    v[..nv].fill(0.0);
    for r in 0..m {
        let l = ws.contact_force[r];
        if l != 0.0 {
            for (x, &y) in v[..nv].iter_mut().zip(&ys[r * ld..r * ld + nv]) {
                *x += y * l;
            }
        }
    }
    backward_substitute(&ws.mass_chol, nv, v);
}

/// `K = YᵀY` for the first `m` columns of Y (nv rows), with contiguous column dot products.
fn schur_complement(y: &DMatrix<f64>, nv: usize, m: usize, k: &mut DMatrix<f64>) {
    let ld = y.nrows();
    let ys = y.as_slice();
    for a in 0..m {
        let ca = &ys[a * ld..a * ld + nv];
        for b in a..m {
            let cb = &ys[b * ld..b * ld + nv];
            let s: f64 = ca.iter().zip(cb).map(|(p, q)| p * q).sum();
            k[(a, b)] = s;
            k[(b, a)] = s;
        }
    }
}

/// Forward dynamics with the `active` contacts held: `ws.qdd` and the contact
/// forces `ws.contact_force` (world frame, force on the robot; rows as in
/// [`contact_jacobian`]). Contact-free when `active` is empty.
pub fn constrained_forward_dynamics<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    config: &Configuration,
    v: &[f64],
    tau: &[f64],
    active: &[usize],
) -> Result<&'w DVector<f64>, DynamicsError> {
    let nv = model.nv;
    free_accelerations(model, ws, config, v, tau)?;
    if active.is_empty() {
        ws.contact_rows = 0;
        return Ok(&ws.qdd);
    }
    contact_jacobian(model, ws, v, active);
    // K λ = −(J̇v + J q̈₀), then q̈ = q̈₀ + M⁻¹ Jᵀ λ.
    let m = ws.contact_rows;
    for r in 0..m {
        let mut s = ws.contact_bias[r];
        for k in 0..nv {
            s += ws.contact_jac[(r, k)] * ws.qdd[k];
        }
        ws.tmp_c[r] = -s;
    }
    solve_contact_response(nv, ws);
    for k in 0..nv {
        ws.qdd[k] += ws.tmp_v[k];
    }
    Ok(&ws.qdd)
}

/// Result of [`contact_inverse_dynamics`].
#[derive(Debug, Clone, PartialEq)]
pub struct InverseDynamicsSolution {
    /// Full generalised acceleration (root acceleration solved, joints as given).
    pub qdd: DVector<f64>,
    /// Torque/force at each 1-DOF joint, in `Configuration::q` order.
    pub joint_torque: DVector<f64>,
    /// Contact forces, rows as in [`contact_jacobian`].
    pub contact_force: DVector<f64>,
    /// Norm of the equations left unsatisfied (0 when the request is feasible).
    pub residual: f64,
}

/// Why inverse dynamics has no solution.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InverseDynamicsError {
    /// The requested joint accelerations cannot happen with these contacts held.
    #[error(
        "the requested joint accelerations are not possible with the contacts held: residual {residual:.3e} (in N, N·m and m/s²)"
    )]
    Infeasible {
        /// Norm of the unsatisfied equations.
        residual: f64,
    },
}

/// Inverse dynamics of a floating robot with contacts: given the joint accelerations
/// `joint_qdd` (q order), find the root acceleration, the joint torques and the contact
/// forces with `M q̈ + h = Sᵀτ + Jᵀλ` and `J q̈ + J̇v = 0`.
///
/// With more actuators than closed-chain degrees of freedom the torques are not unique;
/// this returns the minimum-norm torques (and among the forces that realise them, the
/// minimum-norm contact forces). Not a hot-loop routine: it allocates and uses an SVD.
pub fn contact_inverse_dynamics(
    model: &Model,
    ws: &mut Workspace,
    config: &Configuration,
    v: &[f64],
    joint_qdd: &[f64],
    active: &[usize],
) -> Result<InverseDynamicsSolution, InverseDynamicsError> {
    let nv = model.nv;
    let nq = model.nq;
    let nb = nv - nq;
    forward_velocity(model, ws, config, v);
    bias_forces(model, ws, config, v);
    super::crba::mass_matrix_from_kinematics(model, ws);
    let m = model.contact_rows(active);
    if m > 0 {
        contact_jacobian(model, ws, v, active);
    }
    // Unknowns y = (root acceleration (nb), λ (m)); τ (nq) separately.
    // Rows: dynamics (nv), constraints (m). A_y y + A_τ τ = r.
    let rows = nv + m;
    let mut a_y = DMatrix::zeros(rows, nb + m);
    let mut a_t = DMatrix::zeros(rows, nq);
    let mut rhs = DVector::zeros(rows);
    for i in 0..nv {
        for c in 0..nb {
            a_y[(i, c)] = ws.mass_matrix[(i, c)];
        }
        for c in 0..m {
            a_y[(i, nb + c)] = -ws.contact_jac[(c, i)];
        }
        let mut s = -ws.bias[i];
        for k in 0..nq {
            s -= ws.mass_matrix[(i, nb + k)] * joint_qdd[k];
        }
        rhs[i] = s;
    }
    for k in 0..nq {
        a_t[(nb + k, k)] = -1.0;
    }
    for c in 0..m {
        for b in 0..nb {
            a_y[(nv + c, b)] = ws.contact_jac[(c, b)];
        }
        let mut s = -ws.contact_bias[c];
        for k in 0..nq {
            s -= ws.contact_jac[(c, nb + k)] * joint_qdd[k];
        }
        rhs[nv + c] = s;
    }
    let scale = 1.0 + rhs.amax() + ws.mass_matrix.amax();
    let eps = 1e-10 * scale;
    // Project out what y can absorb; τ solves the rest in the least-norm sense.
    let (proj_at, proj_r) = if nb + m > 0 {
        let pinv = a_y
            .clone()
            .svd(true, true)
            .pseudo_inverse(eps)
            .unwrap_or_else(|_| DMatrix::zeros(nb + m, rows));
        let p = DMatrix::identity(rows, rows) - &a_y * &pinv;
        (&p * &a_t, &p * &rhs)
    } else {
        (a_t.clone(), rhs.clone())
    };
    let tau = proj_at
        .svd(true, true)
        .solve(&proj_r, eps)
        .unwrap_or_else(|_| DVector::zeros(nq));
    let rest = &rhs - &a_t * &tau;
    let y = if nb + m > 0 {
        a_y.clone()
            .svd(true, true)
            .solve(&rest, eps)
            .unwrap_or_else(|_| DVector::zeros(nb + m))
    } else {
        DVector::zeros(0)
    };
    let residual = (&a_y * &y + &a_t * &tau - &rhs).norm();
    if residual > 1e-6 * scale {
        return Err(InverseDynamicsError::Infeasible { residual });
    }
    let mut qdd = DVector::zeros(nv);
    for b in 0..nb {
        qdd[b] = y[b];
    }
    for k in 0..nq {
        qdd[nb + k] = joint_qdd[k];
    }
    Ok(InverseDynamicsSolution {
        qdd,
        joint_torque: tau,
        contact_force: y.rows(nb, m).into_owned(),
        residual,
    })
}

/// Degrees of freedom left when the `active` contacts are held at `config`:
/// nv − rank(J) (e.g. 3 for the jumping robot with both feet pinned). Allocates.
pub fn contact_mobility(model: &Model, ws: &mut Workspace, config: &Configuration, active: &[usize]) -> usize {
    if active.is_empty() {
        return model.nv;
    }
    let zero = vec![0.0; model.nv];
    forward_velocity(model, ws, config, &zero);
    contact_jacobian(model, ws, &zero, active);
    let j = ws.contact_jac.rows(0, ws.contact_rows).into_owned();
    let sv = j.singular_values();
    let tol = 1e-9 * sv.max().max(1e-300);
    model.nv - sv.iter().filter(|&&s| s > tol).count()
}

/// Perfectly plastic impact: the velocity just after the `active` contacts engage,
/// `v⁺ = v⁻ + M⁻¹JᵀΛ` with the impulse `Λ` that brings every contact row to rest
/// (`J v⁺ = 0`); writes v⁺ into `v` and the impulse (N·s, world frame) into
/// `ws.contact_force`. This is the velocity projection in the kinetic-energy metric, so
/// kinetic energy never increases. Allocation-free.
pub fn plastic_impact(
    model: &Model,
    ws: &mut Workspace,
    config: &Configuration,
    v: &mut [f64],
    active: &[usize],
) -> Result<(), DynamicsError> {
    if active.is_empty() {
        return Ok(());
    }
    let nv = model.nv;
    forward_velocity(model, ws, config, v);
    factor_mass_matrix(model, ws)?;
    contact_jacobian(model, ws, v, active);
    // K Λ = −J v⁻, then v⁺ = v⁻ + M⁻¹ Jᵀ Λ.
    for r in 0..ws.contact_rows {
        let mut s = 0.0;
        for k in 0..nv {
            s += ws.contact_jac[(r, k)] * v[k];
        }
        ws.tmp_c[r] = -s;
    }
    solve_contact_response(nv, ws);
    for k in 0..nv {
        v[k] += ws.tmp_v[k];
    }
    Ok(())
}
