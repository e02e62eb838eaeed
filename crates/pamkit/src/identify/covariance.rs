//! How well the data determine the fitted parameters: Σ = s²(JᵀJ)⁻¹ from the Jacobian at the
//! fit, its condition number, and the parameters along directions the data do not see.

use super::lm::jacobian;
use super::residuals::Problem;

/// cond(JᵀJ) above which a fit is reported as ill-conditioned.
pub const CONDITION_WARNING: f64 = 1e12;

/// Singular values of J below this share of the largest are directions the data do not see
/// (σ² ratio 1e-12, the warning's condition number).
const NULL_RATIO: f64 = 1e-6;

/// The uncertainty of a fit.
#[derive(Debug, Clone, PartialEq)]
pub struct Uncertainty {
    /// Standard error of each parameter (SI); `None` for an unidentifiable one.
    pub std: Vec<Option<f64>>,
    /// cond(JᵀJ) of the scaled Jacobian.
    pub condition: f64,
    /// s² = ‖r‖² / (m − n).
    pub residual_variance: f64,
    /// Indices of the parameters the data cannot determine.
    pub unidentifiable: Vec<usize>,
}

/// Standard errors from the pseudo-inverse of JᵀJ over the directions the data see; a
/// parameter that weighs on an unseen direction (|v| > 0.3 in a null singular vector) is
/// unidentifiable.
pub(super) fn uncertainty(problem: &mut Problem, x: &[f64], scale: &[f64]) -> Result<Uncertainty, String> {
    let n = x.len();
    let bounds: Vec<(f64, f64)> = x.iter().map(|_| (f64::NEG_INFINITY, f64::INFINITY)).collect();
    let j = jacobian(problem, x, &bounds, scale)?;
    let mut r = Vec::new();
    problem.residuals(x, &mut r)?;
    let m = r.len();
    let s2 = r.iter().map(|v| v * v).sum::<f64>() / (m.saturating_sub(n)).max(1) as f64;
    Ok(from_jacobian(&j, s2, scale))
}

/// [`uncertainty`] from a Jacobian (scaled columns), the residual variance and the scales.
pub(super) fn from_jacobian(j: &nalgebra::DMatrix<f64>, s2: f64, scale: &[f64]) -> Uncertainty {
    let n = j.ncols();
    let svd = j.clone().svd(false, true);
    let sv = &svd.singular_values;
    let smax = sv.iter().copied().fold(0.0, f64::max);
    let smin = sv.iter().copied().fold(f64::INFINITY, f64::min);
    let condition = if smin > 0.0 {
        (smax / smin).powi(2)
    } else {
        f64::INFINITY
    };
    let mut unidentifiable = Vec::new();
    let mut cov = nalgebra::DMatrix::<f64>::zeros(n, n);
    if let Some(vt) = &svd.v_t {
        for (k, &s) in sv.iter().enumerate() {
            let v = vt.row(k);
            if smax == 0.0 || s <= NULL_RATIO * smax {
                for i in 0..n {
                    if v[i].abs() > 0.3 && !unidentifiable.contains(&i) {
                        unidentifiable.push(i);
                    }
                }
                continue;
            }
            cov += v.transpose() * v * (s2 / (s * s));
        }
    }
    unidentifiable.sort_unstable();
    let std = (0..n)
        .map(|i| (!unidentifiable.contains(&i)).then(|| cov[(i, i)].max(0.0).sqrt() * scale[i]))
        .collect();
    Uncertainty {
        std,
        condition,
        residual_variance: s2,
        unidentifiable,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    #[test]
    fn a_linear_model_gives_the_textbook_standard_errors() {
        // y = a + b t at t = 0..9: Var(b) = s² / Σ(t − t̄)², Var(a) = s² Σt² / (n Σ(t − t̄)²).
        let t: Vec<f64> = (0..10).map(f64::from).collect();
        let j = DMatrix::from_fn(10, 2, |i, k| if k == 0 { 1.0 } else { t[i] });
        let u = from_jacobian(&j, 4.0, &[1.0, 1.0]);
        let sxx: f64 = t.iter().map(|v| (v - 4.5).powi(2)).sum();
        let st2: f64 = t.iter().map(|v| v * v).sum();
        assert!((u.std[1].unwrap() - (4.0 / sxx).sqrt()).abs() < 1e-12);
        assert!((u.std[0].unwrap() - (4.0 * st2 / (10.0 * sxx)).sqrt()).abs() < 1e-12);
        assert!(u.unidentifiable.is_empty());
        // A scale maps the scaled parameter's error back to SI.
        let v = from_jacobian(&j, 4.0, &[1.0, 1e-3]);
        assert!((v.std[1].unwrap() - 1e-3 * (4.0 / sxx).sqrt()).abs() < 1e-15);
    }

    #[test]
    fn two_parameters_the_data_only_see_as_a_sum_are_named_not_given_a_number() {
        // r depends on a + b only (and c separately): a and b are unidentifiable, c is not.
        let j = DMatrix::from_fn(20, 3, |i, k| match k {
            0 | 1 => (i as f64).sin() + 2.0,
            _ => i as f64,
        });
        let u = from_jacobian(&j, 1.0, &[1.0, 1.0, 1.0]);
        assert_eq!(u.unidentifiable, [0, 1]);
        assert!(u.condition > CONDITION_WARNING, "{}", u.condition);
        assert!(u.std[2].is_some() && u.std[0].is_none() && u.std[1].is_none());
    }
}
