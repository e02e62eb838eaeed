//! The factor types shipped with the core: priors, relative ("between") measurements, generic
//! nonlinear scalar residuals, and the one-sided penalties that turn inequalities into
//! least-squares terms (bounds `lo ≤ x ≤ hi` and orderings `a + gap ≤ b`, as the planner needs
//! for valve times `0 ≤ t_o < t_c ≤ T`, thesis §5.1.4).

pub mod between;
pub mod inequality;
pub mod nonlinear;
pub mod prior;

pub use between::{BetweenPose, BetweenScalar};
pub use inequality::{Bounds, Ordering};
pub use nonlinear::{LinearScalar, Polynomial, Range};
pub use prior::{PriorPose, PriorScalar, PriorVector};

use super::error::GraphError;
use super::noise::Noise;

/// Check that a factor's noise model has the residual's dimension (for factor constructors).
pub fn check_noise(factor: &'static str, noise: &Noise, residual_dim: usize) -> Result<(), GraphError> {
    if noise.dim() == residual_dim {
        Ok(())
    } else {
        Err(GraphError::DimensionMismatch {
            what: format!("noise model of factor `{factor}`"),
            expected: residual_dim,
            found: noise.dim(),
        })
    }
}
