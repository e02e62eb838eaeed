//! Preallocated buffers for the multibody algorithms, so hot loops never allocate.

use super::model::Model;
use crate::spatial::{Pose, SpatialInertia, Twist, Wrench};
use nalgebra::{DMatrix, DVector};

/// Results and scratch space of the multibody algorithms, sized for one model.
#[derive(Debug, Clone)]
pub struct Workspace {
    /// `T_{λ,i}`: link i's frame in its parent's frame (world for the root).
    pub x_parent: Vec<Pose>,
    /// `T_{0,i}`: link i's frame in the world.
    pub pose: Vec<Pose>,
    /// Body twist `V_i` of each link in its own frame, Eq. 4.21.
    pub twist: Vec<Twist>,
    /// Body acceleration `V̇_i`, Eq. 4.22 (includes −g when computed for dynamics).
    pub accel: Vec<Twist>,
    /// Wrench `F_i` transmitted through joint i, in frame {i}, Eq. 4.24.
    pub wrench: Vec<Wrench>,
    /// Composite spatial inertia of the subtree at each link, in its frame.
    pub composite: Vec<SpatialInertia>,
    /// Generalised forces from [`super::rnea()`], length nv.
    pub tau: DVector<f64>,
    /// Bias forces h(q, v) (Coriolis, centrifugal, gravity), length nv.
    pub bias: DVector<f64>,
    /// Joint-space mass matrix M(q), nv × nv.
    pub mass_matrix: DMatrix<f64>,
    /// Cholesky factor L of M (lower triangle).
    pub mass_chol: DMatrix<f64>,
    /// Generalised accelerations from forward dynamics, length nv.
    pub qdd: DVector<f64>,
    /// Contact Jacobian, rows × nv (first `contact_rows` rows used).
    pub contact_jac: DMatrix<f64>,
    /// Contact acceleration bias J̇v, per row.
    pub contact_bias: DVector<f64>,
    /// Contact forces λ (world frame), per row.
    pub contact_force: DVector<f64>,
    /// Number of contact rows in use.
    pub contact_rows: usize,
    /// Force rows W of sliding contacts (`C_n − μ dᵀJ_t`; equal to the constraint rows when
    /// stuck), rows × nv, as built by [`super::frictional_forward_dynamics`].
    pub force_jac: DMatrix<f64>,
    /// Scratch: L⁻¹Jᵀ, nv × rows.
    pub(crate) y: DMatrix<f64>,
    /// Scratch: L⁻¹Wᵀ, nv × rows.
    pub(crate) y_w: DMatrix<f64>,
    /// Scratch: the active contacts (stuck then sliding), capacity = the model's contacts.
    pub(crate) active_scratch: Vec<usize>,
    /// Scratch: J M⁻¹ Jᵀ, rows × rows.
    pub(crate) k: DMatrix<f64>,
    /// Scratch vectors.
    pub(crate) tmp_v: DVector<f64>,
    pub(crate) tmp_c: DVector<f64>,
    /// Scratch twists (contact-free accelerations without gravity).
    pub(crate) accel0: Vec<Twist>,
}

impl Workspace {
    /// Buffers for `model`, with room for all of its contacts at once.
    pub fn new(model: &Model) -> Self {
        let n = model.n_links();
        let nv = model.nv;
        let rows = model.contacts.iter().map(|c| c.kind.rows()).sum::<usize>().max(1);
        Self {
            x_parent: vec![Pose::identity(); n],
            pose: vec![Pose::identity(); n],
            twist: vec![Twist::zeros(); n],
            accel: vec![Twist::zeros(); n],
            wrench: vec![Wrench::zeros(); n],
            composite: model.links.iter().map(|l| l.inertia).collect(),
            tau: DVector::zeros(nv),
            bias: DVector::zeros(nv),
            mass_matrix: DMatrix::zeros(nv, nv),
            mass_chol: DMatrix::zeros(nv, nv),
            qdd: DVector::zeros(nv),
            contact_jac: DMatrix::zeros(rows, nv),
            contact_bias: DVector::zeros(rows),
            contact_force: DVector::zeros(rows),
            contact_rows: 0,
            force_jac: DMatrix::zeros(rows, nv),
            y: DMatrix::zeros(nv, rows),
            y_w: DMatrix::zeros(nv, rows),
            active_scratch: Vec::with_capacity(model.contacts.len()),
            k: DMatrix::zeros(rows, rows),
            tmp_v: DVector::zeros(nv),
            tmp_c: DVector::zeros(rows),
            accel0: vec![Twist::zeros(); n],
        }
    }
}
