//! Linear least squares by Householder QR on an equilibrated design matrix, with its
//! condition number, so polynomial fits are stable and say when they are not.

use nalgebra::{DMatrix, DVector};

/// Why a least-squares problem could not be solved.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LsqError {
    /// Fewer observations than unknowns.
    #[error("{rows} data points cannot determine {unknowns} coefficients: need at least {unknowns}")]
    TooFewPoints {
        /// Observations.
        rows: usize,
        /// Unknowns.
        unknowns: usize,
    },
    /// The columns are (numerically) linearly dependent.
    #[error(
        "the design matrix is rank-deficient (condition number {condition:.3e}): the data do not vary enough to determine every coefficient; use a lower degree or more varied data"
    )]
    RankDeficient {
        /// σ_max / σ_min of the equilibrated matrix.
        condition: f64,
    },
}

/// The solution of `min ‖A x − b‖₂`.
#[derive(Debug, Clone, PartialEq)]
pub struct LsqSolution {
    /// The coefficients x.
    pub x: Vec<f64>,
    /// 2-norm condition number of A after scaling every column to unit length.
    pub condition: f64,
}

/// Condition number above which the fit is refused as rank-deficient.
pub const RANK_DEFICIENT_CONDITION: f64 = 1e13;

/// Solve `min ‖A x − b‖₂` (A is `rows × unknowns`) by Householder QR: columns are scaled to
/// unit norm first (which leaves the solution unchanged and bounds the condition number the
/// QR sees), then `R x = Qᵀ b` is back-substituted.
pub fn least_squares(a: &DMatrix<f64>, b: &[f64]) -> Result<LsqSolution, LsqError> {
    let (m, n) = a.shape();
    if m < n || n == 0 {
        return Err(LsqError::TooFewPoints { rows: m, unknowns: n });
    }
    let mut scaled = a.clone();
    let mut col_scale = vec![1.0; n];
    for j in 0..n {
        let norm = scaled.column(j).norm();
        if norm > 0.0 {
            col_scale[j] = 1.0 / norm;
            scaled.column_mut(j).scale_mut(col_scale[j]);
        }
    }
    let qr = scaled.qr();
    let r = qr.r();
    let sv = r.singular_values();
    let (smax, smin) = sv
        .iter()
        .fold((0.0f64, f64::INFINITY), |(hi, lo), &s| (hi.max(s), lo.min(s)));
    let condition = if smin > 0.0 { smax / smin } else { f64::INFINITY };
    if !(condition < RANK_DEFICIENT_CONDITION) {
        return Err(LsqError::RankDeficient { condition });
    }
    let qtb = qr.q().transpose() * DVector::from_column_slice(b);
    let y = r
        .solve_upper_triangular(&qtb)
        .ok_or(LsqError::RankDeficient { condition })?;
    Ok(LsqSolution {
        x: y.iter().zip(&col_scale).map(|(v, s)| v * s).collect(),
        condition,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn exact_system_is_recovered() {
        let a = DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 1.0, 1.0, 1.0, 2.0]);
        let s = least_squares(&a, &[1.0, 3.0, 5.0]).unwrap();
        assert_relative_eq!(s.x[0], 1.0, epsilon = 1e-14);
        assert_relative_eq!(s.x[1], 2.0, epsilon = 1e-14);
    }

    #[test]
    fn overdetermined_solution_satisfies_normal_equations() {
        let a = DMatrix::from_fn(7, 3, |i, j| {
            ((i + 1) as f64).powi(j as i32) * if j == 2 { 1e3 } else { 1.0 }
        });
        let b: Vec<f64> = (0..7).map(|i| (i as f64 * 1.3).sin()).collect();
        let s = least_squares(&a, &b).unwrap();
        let r = &a * DVector::from_vec(s.x.clone()) - DVector::from_vec(b);
        let g = a.transpose() * r;
        assert!(g.norm() < 1e-9, "{g}");
        assert!(s.condition >= 1.0);
    }

    #[test]
    fn dependent_columns_and_too_few_rows_are_errors() {
        let a = DMatrix::from_row_slice(3, 2, &[1.0, 2.0, 2.0, 4.0, 3.0, 6.0]);
        assert!(matches!(
            least_squares(&a, &[1.0, 2.0, 3.0]),
            Err(LsqError::RankDeficient { .. })
        ));
        let a = DMatrix::from_row_slice(1, 2, &[1.0, 2.0]);
        assert!(matches!(
            least_squares(&a, &[1.0]),
            Err(LsqError::TooFewPoints { rows: 1, unknowns: 2 })
        ));
    }
}
