//! Gaussian noise models: a factor's residual r is whitened to r/σ (component-wise), so its
//! error is ½‖r/σ‖². Hard constraints are factors with a very small σ ([`CONSTRAINT_SIGMA`]),
//! the usual device of factor-graph planners (thesis §5.1.1, after GTSAM's constrained noise).

use super::error::GraphError;

/// σ used by [`Noise::constraint`]: small enough that a constraint holds to ~1e-6 when the other
/// factors have σ ≈ 1, large enough to keep the normal equations well within double precision.
pub const CONSTRAINT_SIGMA: f64 = 1e-6;

/// A diagonal Gaussian noise model on a residual of fixed dimension.
#[derive(Debug, Clone, PartialEq)]
pub enum Noise {
    /// The same σ on every component.
    Isotropic {
        /// Residual dimension.
        dim: usize,
        /// Standard deviation σ.
        sigma: f64,
    },
    /// One σ per component.
    Diagonal {
        /// Standard deviations σᵢ.
        sigmas: Box<[f64]>,
    },
}

/// Check one σ: finite and positive.
fn check_sigma(index: usize, sigma: f64) -> Result<(), GraphError> {
    if sigma.is_finite() && sigma > 0.0 {
        Ok(())
    } else {
        Err(GraphError::InvalidSigma { index, sigma })
    }
}

impl Noise {
    /// Isotropic noise `σ I` on a `dim`-dimensional residual.
    pub fn isotropic(dim: usize, sigma: f64) -> Result<Noise, GraphError> {
        check_sigma(0, sigma)?;
        Ok(Noise::Isotropic { dim, sigma })
    }

    /// Unit noise (σ = 1): the residual is already whitened.
    pub fn unit(dim: usize) -> Noise {
        Noise::Isotropic { dim, sigma: 1.0 }
    }

    /// A (near-)hard constraint: isotropic with σ = [`CONSTRAINT_SIGMA`].
    pub fn constraint(dim: usize) -> Noise {
        Noise::Isotropic {
            dim,
            sigma: CONSTRAINT_SIGMA,
        }
    }

    /// Diagonal noise `diag(σ₀, σ₁, …)`.
    pub fn diagonal(sigmas: &[f64]) -> Result<Noise, GraphError> {
        for (i, &s) in sigmas.iter().enumerate() {
            check_sigma(i, s)?;
        }
        Ok(Noise::Diagonal { sigmas: sigmas.into() })
    }

    /// Residual dimension the model applies to.
    pub fn dim(&self) -> usize {
        match self {
            Noise::Isotropic { dim, .. } => *dim,
            Noise::Diagonal { sigmas } => sigmas.len(),
        }
    }

    /// σ of component `i` (the last σ for an out-of-range `i`, which the solver never asks for).
    pub fn sigma(&self, i: usize) -> f64 {
        match self {
            Noise::Isotropic { sigma, .. } => *sigma,
            Noise::Diagonal { sigmas } => sigmas.get(i).or(sigmas.last()).copied().unwrap_or(1.0),
        }
    }

    /// Whitening weight 1/σᵢ of component `i`.
    pub fn inv_sigma(&self, i: usize) -> f64 {
        1.0 / self.sigma(i)
    }

    /// Whiten a residual in place: rᵢ ← rᵢ/σᵢ.
    pub fn whiten(&self, r: &mut [f64]) {
        match self {
            Noise::Isotropic { sigma, .. } => {
                let w = 1.0 / sigma;
                r.iter_mut().for_each(|x| *x *= w);
            }
            Noise::Diagonal { sigmas } => r.iter_mut().zip(sigmas.iter()).for_each(|(x, s)| *x /= s),
        }
    }

    /// The error ½‖r/σ‖² of an unwhitened residual.
    pub fn error(&self, r: &[f64]) -> f64 {
        0.5 * r
            .iter()
            .enumerate()
            .map(|(i, x)| {
                let w = x / self.sigma(i);
                w * w
            })
            .sum::<f64>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Whitening divides by σ, including the 1e-6 constraint σ.
    #[test]
    fn whitening_divides_by_sigma() {
        let n = Noise::diagonal(&[0.5, 2.0]).unwrap();
        let mut r = [1.0, 1.0];
        n.whiten(&mut r);
        assert_eq!(r, [2.0, 0.5]);
        assert!((n.error(&[1.0, 1.0]) - 0.5 * (4.0 + 0.25)).abs() < 1e-15);
        let c = Noise::constraint(1);
        let mut r = [1e-6];
        c.whiten(&mut r);
        assert!((r[0] - 1.0).abs() < 1e-12);
        assert_eq!(c.dim(), 1);
    }

    /// Non-positive or NaN σ are refused, naming their position.
    #[test]
    fn bad_sigmas_are_refused_with_their_position() {
        assert!(matches!(
            Noise::isotropic(2, 0.0),
            Err(GraphError::InvalidSigma { index: 0, .. })
        ));
        assert!(matches!(
            Noise::diagonal(&[1.0, f64::NAN]),
            Err(GraphError::InvalidSigma { index: 1, .. })
        ));
        assert!(Noise::diagonal(&[1.0, -1.0]).unwrap_err().to_string().contains("σ[1]"));
    }
}
