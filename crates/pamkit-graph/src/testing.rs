//! Jacobian checks by central finite differences on the tangent space, for every factor's
//! tests (automatic or analytic Jacobians alike).

use super::error::GraphError;
use super::factor::Linearize;
use super::variables::Values;

/// Default finite-difference step: balances O(h²) truncation against O(ε/h) round-off.
pub const FD_STEP: f64 = 1e-5;

/// Outcome of comparing a factor's Jacobian with central differences.
#[derive(Debug, Clone, PartialEq)]
pub struct JacobianCheck {
    /// Largest `|J − J_fd| / max(1, |J_fd|)` over all entries.
    pub max_error: f64,
    /// Row of that entry.
    pub row: usize,
    /// Column (tangent direction) of that entry.
    pub col: usize,
    /// The factor's Jacobian entry there.
    pub linearized: f64,
    /// The finite-difference estimate there.
    pub finite_difference: f64,
    /// Largest `|r_linearize − r_evaluate| / max(1, |r|)`: both paths must agree on the residual.
    pub residual_mismatch: f64,
}

/// Compare `factor.linearize` at `values` with central differences `(r(x ⊞ h e) − r(x ⊞ −h e))/2h`
/// along every tangent direction of every key (unwhitened residuals).
pub fn check_jacobians<L: Linearize + ?Sized>(
    factor: &L,
    values: &Values,
    step: f64,
) -> Result<JacobianCheck, GraphError> {
    let m = factor.residual_dim();
    let k = factor.tangent_dim();
    let mut r = vec![0.0; m];
    let mut jac = vec![0.0; m * k];
    factor.linearize(values, &mut r, &mut jac)?;
    let mut r_eval = vec![0.0; m];
    factor.evaluate(values, &mut r_eval)?;
    let residual_mismatch = r
        .iter()
        .zip(&r_eval)
        .map(|(a, b)| (a - b).abs() / b.abs().max(1.0))
        .fold(0.0, f64::max);

    let mut out = JacobianCheck {
        max_error: 0.0,
        row: 0,
        col: 0,
        linearized: 0.0,
        finite_difference: 0.0,
        residual_mismatch,
    };
    let (mut rp, mut rm) = (vec![0.0; m], vec![0.0; m]);
    let mut col = 0;
    for &key in factor.keys() {
        let dim = key.tangent_dim();
        for j in 0..dim {
            let mut delta = vec![0.0; dim];
            let mut plus = values.clone();
            delta[j] = step;
            plus.retract(key, &delta)?;
            let mut minus = values.clone();
            delta[j] = -step;
            minus.retract(key, &delta)?;
            factor.evaluate(&plus, &mut rp)?;
            factor.evaluate(&minus, &mut rm)?;
            for i in 0..m {
                let fd = (rp[i] - rm[i]) / (2.0 * step);
                let lin = jac[i * k + col];
                let err = (lin - fd).abs() / fd.abs().max(1.0);
                if err.is_nan() || err > out.max_error {
                    out = JacobianCheck {
                        max_error: err,
                        row: i,
                        col,
                        linearized: lin,
                        finite_difference: fd,
                        residual_mismatch,
                    };
                }
            }
            col += 1;
        }
    }
    Ok(out)
}

/// Test assertion: the factor's Jacobian matches central differences (step [`FD_STEP`]) to
/// `tol` (relative, floor 1) and `linearize` and `evaluate` agree on the residual.
///
/// # Panics
/// When the check fails or the factor cannot be evaluated at `values` — it is a test helper.
#[track_caller]
pub fn assert_jacobians_match_fd<L: Linearize + ?Sized>(factor: &L, values: &Values, tol: f64) {
    let check = match check_jacobians(factor, values, FD_STEP) {
        Ok(c) => c,
        Err(e) => panic!("factor `{}` could not be linearized: {e}", factor.kind()),
    };
    assert!(
        check.residual_mismatch <= 1e-12,
        "factor `{}`: linearize and evaluate disagree on the residual by {:e}",
        factor.kind(),
        check.residual_mismatch
    );
    assert!(
        check.max_error <= tol,
        "factor `{}`: Jacobian entry ({}, {}) is {:e} but finite differences give {:e} (error {:e} > {:e})",
        factor.kind(),
        check.row,
        check.col,
        check.linearized,
        check.finite_difference,
        check.max_error,
        tol
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::factor::FactorBase;
    use crate::noise::Noise;
    use crate::variables::{Key, ScalarKey};

    /// An analytic factor `r = x²` whose Jacobian is deliberately right or wrong.
    struct Square {
        key: ScalarKey,
        keys: [Key; 1],
        noise: Noise,
        slope_scale: f64,
    }

    impl FactorBase for Square {
        /// Kind name for reports.
        fn kind(&self) -> &'static str {
            "square"
        }
        /// The factor's keys.
        fn keys(&self) -> &[Key] {
            &self.keys
        }
        /// Residual length.
        fn residual_dim(&self) -> usize {
            1
        }
        /// The noise model.
        fn noise(&self) -> &Noise {
            &self.noise
        }
    }

    impl Linearize for Square {
        /// Residual at `values`.
        fn evaluate(&self, values: &Values, r: &mut [f64]) -> Result<(), GraphError> {
            let x = values.scalar(self.key)?;
            r[0] = x * x;
            Ok(())
        }
        /// Residual and its hand-written Jacobian.
        fn linearize(&self, values: &Values, r: &mut [f64], jac: &mut [f64]) -> Result<(), GraphError> {
            let x = values.scalar(self.key)?;
            r[0] = x * x;
            jac[0] = self.slope_scale * 2.0 * x;
            Ok(())
        }
    }

    /// The FD check passes a right analytic Jacobian and catches a 10 % wrong one.
    #[test]
    fn analytic_jacobians_are_checked_and_wrong_ones_caught() {
        let mut v = Values::new();
        let key = v.add_scalar(1.5);
        let good = Square {
            key,
            keys: [key.into()],
            noise: Noise::unit(1),
            slope_scale: 1.0,
        };
        assert_jacobians_match_fd(&good, &v, 1e-8);
        let bad = Square {
            slope_scale: 1.1,
            ..good
        };
        let check = check_jacobians(&bad, &v, FD_STEP).unwrap();
        assert!(check.max_error > 0.05, "{check:?}");
        assert!(std::panic::catch_unwind(|| assert_jacobians_match_fd(&bad, &v, 1e-6)).is_err());
    }
}
