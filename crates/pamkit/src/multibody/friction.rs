//! Coulomb friction at sliding ground contacts: the contact keeps its normal constraint (and
//! a pin's two moment rows) while the ground pushes back along the slip with `−μ·λ_n·d`.
//!
//! With `C` the constraint rows (the normal row of a sliding contact) and `W` the rows the
//! contact force acts through (`W = C` for stuck rows, `C_n − μ·dᵀJ_t` for a sliding normal
//! row), the dynamics are `M q̈ + h = τ + Wᵀλ`, `C q̈ + Ċv = 0`, solved through the
//! non-symmetric Schur complement `C M⁻¹ Wᵀ` with complete pivoting (redundant rows, as for a
//! planar robot in 3-D, drop out). The slip direction `d` is held for the whole sliding
//! phase: exact for planar slip along one tangent, which is every robot pamkit ships.

use super::contact::{constrained_forward_dynamics, contact_jacobian};
use super::forward::{DynamicsError, factor_mass_matrix, free_accelerations};
use super::kinematics::forward_velocity;
use super::model::{Configuration, ContactKind, Model};
use super::workspace::Workspace;
use crate::linalg::{backward_substitute, forward_substitute, pivoted_solve};
use nalgebra::{DVector, Vector3};

/// A held contact that slides on the ground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slide {
    /// Index of the contact in the model.
    pub contact: usize,
    /// Unit slip direction in the ground plane (world, z = 0): friction acts along `−d`.
    pub direction: Vector3<f64>,
    /// Coulomb friction coefficient μ (≥ 0).
    pub friction: f64,
}

/// Constraint rows a sliding contact keeps: the normal, plus a pin's two moment rows.
pub fn sliding_rows(kind: ContactKind) -> usize {
    kind.rows() - 2
}

/// Forward dynamics with the `stuck` contacts held fixed and the `sliding` ones held on the
/// ground with Coulomb friction: `ws.qdd`, and in `ws.contact_force` the multipliers in row
/// order (each stuck contact's rows as in [`contact_jacobian`], then per sliding contact its
/// normal force and a pin's two moments). [`ground_forces`] turns them into world forces.
/// With no sliding contact this is [`constrained_forward_dynamics`]. Allocation-free.
pub fn frictional_forward_dynamics<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    config: &Configuration,
    v: &[f64],
    tau: &[f64],
    stuck: &[usize],
    sliding: &[Slide],
) -> Result<&'w DVector<f64>, DynamicsError> {
    if sliding.is_empty() {
        return constrained_forward_dynamics(model, ws, config, v, tau, stuck);
    }
    let nv = model.nv;
    free_accelerations(model, ws, config, v, tau)?;
    let m = mixed_rows(model, ws, v, stuck, sliding);
    // C λ-system: (C M⁻¹ Wᵀ) λ = −(Ċv + C q̈₀), then q̈ = q̈₀ + M⁻¹ Wᵀ λ.
    for r in 0..m {
        let mut s = ws.contact_bias[r];
        for k in 0..nv {
            s += ws.contact_jac[(r, k)] * ws.qdd[k];
        }
        ws.tmp_c[r] = -s;
    }
    solve_mixed_response(nv, m, ws);
    for k in 0..nv {
        ws.qdd[k] += ws.tmp_v[k];
    }
    Ok(&ws.qdd)
}

/// Perfectly plastic impact with the `sliding` contacts' impulses limited to Coulomb's law
/// along their slip directions (`v⁺ = v⁻ + M⁻¹WᵀΛ`, `C v⁺ = 0`); the `stuck` ones are brought
/// fully to rest. Writes v⁺ into `v` and the impulses (N·s, row order as in
/// [`frictional_forward_dynamics`]) into `ws.contact_force`. Allocation-free.
pub fn frictional_plastic_impact(
    model: &Model,
    ws: &mut Workspace,
    config: &Configuration,
    v: &mut [f64],
    stuck: &[usize],
    sliding: &[Slide],
) -> Result<(), DynamicsError> {
    if sliding.is_empty() {
        return super::contact::plastic_impact(model, ws, config, v, stuck);
    }
    let nv = model.nv;
    forward_velocity(model, ws, config, v);
    factor_mass_matrix(model, ws)?;
    let m = mixed_rows(model, ws, v, stuck, sliding);
    for r in 0..m {
        let mut s = 0.0;
        for k in 0..nv {
            s += ws.contact_jac[(r, k)] * v[k];
        }
        ws.tmp_c[r] = -s;
    }
    solve_mixed_response(nv, m, ws);
    for k in 0..nv {
        v[k] += ws.tmp_v[k];
    }
    Ok(())
}

/// World-frame ground force on the robot at every contact (zero where not held), from the
/// multipliers of the last [`frictional_forward_dynamics`] (or impulses of an impact) with the
/// same `stuck` and `sliding` lists. Rows beyond a contact's force (pin moments) are skipped.
pub fn ground_forces(model: &Model, ws: &Workspace, stuck: &[usize], sliding: &[Slide], out: &mut [Vector3<f64>]) {
    for f in out.iter_mut() {
        *f = Vector3::zeros();
    }
    let lam = &ws.contact_force;
    let mut r = 0;
    for &c in stuck {
        out[c] = Vector3::new(lam[r], lam[r + 1], lam[r + 2]);
        r += model.contacts[c].kind.rows();
    }
    for s in sliding {
        let n = lam[r];
        out[s.contact] = Vector3::new(0.0, 0.0, n) - s.direction * (s.friction * n);
        r += sliding_rows(model.contacts[s.contact].kind);
    }
}

/// Build the constraint rows C (in `ws.contact_jac`, with `ws.contact_bias`) and the force rows
/// W (in `ws.force_jac`) of the stuck then sliding contacts; needs [`forward_velocity`] (done by
/// the bias pass). Returns the number of rows.
fn mixed_rows(model: &Model, ws: &mut Workspace, v: &[f64], stuck: &[usize], sliding: &[Slide]) -> usize {
    let nv = model.nv;
    ws.active_scratch.clear();
    ws.active_scratch.extend_from_slice(stuck);
    ws.active_scratch.extend(sliding.iter().map(|s| s.contact));
    let active = std::mem::take(&mut ws.active_scratch);
    contact_jacobian(model, ws, v, &active);
    ws.active_scratch = active;
    let stuck_rows = model.contact_rows(stuck);
    for r in 0..stuck_rows {
        for k in 0..nv {
            ws.force_jac[(r, k)] = ws.contact_jac[(r, k)];
        }
    }
    // Compress each sliding contact's full rows (x, y, z[, m1, m2]) to (z[, m1, m2]) in place;
    // the write position p never passes the read position o.
    let (mut o, mut p) = (stuck_rows, stuck_rows);
    for s in sliding {
        let kind = model.contacts[s.contact].kind;
        let (dx, dy, mu) = (s.direction.x, s.direction.y, s.friction);
        for k in 0..nv {
            let (jx, jy, jz) = (
                ws.contact_jac[(o, k)],
                ws.contact_jac[(o + 1, k)],
                ws.contact_jac[(o + 2, k)],
            );
            ws.force_jac[(p, k)] = jz - mu * (dx * jx + dy * jy);
            ws.contact_jac[(p, k)] = jz;
        }
        ws.contact_bias[p] = ws.contact_bias[o + 2];
        let extra = sliding_rows(kind) - 1;
        for e in 0..extra {
            for k in 0..nv {
                let x = ws.contact_jac[(o + 3 + e, k)];
                ws.contact_jac[(p + 1 + e, k)] = x;
                ws.force_jac[(p + 1 + e, k)] = x;
            }
            ws.contact_bias[p + 1 + e] = ws.contact_bias[o + 3 + e];
        }
        o += kind.rows();
        p += 1 + extra;
    }
    ws.contact_rows = p;
    p
}

/// With M factored and C, W built: solve `(C M⁻¹ Wᵀ) λ = ws.tmp_c`, store λ in
/// `ws.contact_force`, and leave `M⁻¹Wᵀλ` in `ws.tmp_v`.
fn solve_mixed_response(nv: usize, m: usize, ws: &mut Workspace) {
    for r in 0..m {
        for k in 0..nv {
            ws.y[(k, r)] = ws.contact_jac[(r, k)];
            ws.y_w[(k, r)] = ws.force_jac[(r, k)];
        }
        forward_substitute(&ws.mass_chol, nv, &mut ws.y.as_mut_slice()[r * nv..(r + 1) * nv]);
        forward_substitute(&ws.mass_chol, nv, &mut ws.y_w.as_mut_slice()[r * nv..(r + 1) * nv]);
    }
    let ld = ws.y.nrows();
    for a in 0..m {
        for b in 0..m {
            let ca = &ws.y.as_slice()[a * ld..a * ld + nv];
            let cb = &ws.y_w.as_slice()[b * ld..b * ld + nv];
            ws.k[(a, b)] = ca.iter().zip(cb).map(|(p, q)| p * q).sum();
        }
    }
    pivoted_solve(&mut ws.k, m, &mut ws.tmp_c.as_mut_slice()[..m], 1e-10);
    for r in 0..m {
        ws.contact_force[r] = ws.tmp_c[r];
    }
    // M⁻¹Wᵀλ = L⁻ᵀ(Y_W λ): one backward substitution on the columns already formed.
    let v = ws.tmp_v.as_mut_slice();
    v[..nv].fill(0.0);
    for r in 0..m {
        let l = ws.contact_force[r];
        for (x, &y) in v[..nv].iter_mut().zip(&ws.y_w.as_slice()[r * ld..r * ld + nv]) {
            *x += y * l;
        }
    }
    backward_substitute(&ws.mass_chol, nv, v);
}
