//! Forward dynamics `q̈ = M(q)⁻¹ (τ − h(q, v))` of the free tree.

use super::crba::mass_matrix_from_kinematics;
use super::model::{Configuration, Model};
use super::rnea::bias_forces;
use super::workspace::Workspace;
use crate::linalg::{NotPositiveDefinite, cholesky_in_place, cholesky_solve};
use nalgebra::DVector;

/// Why the dynamics could not be solved.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DynamicsError {
    /// The mass matrix lost positive definiteness (a massless chain or NaN state).
    #[error("mass matrix is singular: {0}")]
    SingularMass(#[from] NotPositiveDefinite),
    /// An input was not finite.
    #[error("{0} contains a non-finite value")]
    NotFinite(&'static str),
}

/// Forward dynamics with no contacts: `ws.qdd = M⁻¹(τ − h)`. Thesis Eqs. 4.21–4.25 solved for q̈.
pub fn forward_dynamics<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    config: &Configuration,
    v: &[f64],
    tau: &[f64],
) -> Result<&'w DVector<f64>, DynamicsError> {
    free_accelerations(model, ws, config, v, tau)?;
    Ok(&ws.qdd)
}

/// The contact-free part every forward dynamics shares: check the inputs, compute the bias
/// forces and the factored mass matrix, and leave `q̈₀ = M⁻¹(τ − h)` in `ws.qdd`.
pub(crate) fn free_accelerations(
    model: &Model,
    ws: &mut Workspace,
    config: &Configuration,
    v: &[f64],
    tau: &[f64],
) -> Result<(), DynamicsError> {
    assert_eq!(tau.len(), model.nv, "τ has the wrong length");
    if tau.iter().chain(v).chain(&config.q).any(|x| !x.is_finite()) {
        return Err(DynamicsError::NotFinite("state or torque"));
    }
    bias_forces(model, ws, config, v);
    factor_mass_matrix(model, ws)?;
    let nv = model.nv;
    for k in 0..nv {
        ws.qdd[k] = tau[k] - ws.bias[k];
    }
    cholesky_solve(&ws.mass_chol, nv, ws.qdd.as_mut_slice());
    Ok(())
}

/// Mass matrix from the current `ws.x_parent`, and its Cholesky factor in `ws.mass_chol`.
pub(crate) fn factor_mass_matrix(model: &Model, ws: &mut Workspace) -> Result<(), NotPositiveDefinite> {
    mass_matrix_from_kinematics(model, ws);
    ws.mass_chol.copy_from(&ws.mass_matrix);
    cholesky_in_place(&mut ws.mass_chol, model.nv)
}
