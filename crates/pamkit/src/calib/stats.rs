//! Error statistics of estimates against ground truth, as reported in thesis Tables 3.2–3.3
//! (Max / Avg. / Std. Dev. of the errors), plus RMSE and the coefficient of determination.
//!
//! Statistics are in the unit of the inputs (e.g. N·m for joint torques, N for forces).

/// Why error statistics could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StatsError {
    /// No samples were given.
    #[error("no samples: error statistics need at least one estimate/truth pair")]
    Empty,
    /// Estimate and truth have different lengths.
    #[error("length mismatch: {estimate} estimates but {truth} truth values (expected equal lengths)")]
    LengthMismatch {
        /// Number of estimates.
        estimate: usize,
        /// Number of truth values.
        truth: usize,
    },
    /// A value is NaN or infinite (or an error overflowed).
    #[error("sample {index}: {quantity} = {value} is not finite (expected a finite number, in the inputs' unit)")]
    NotFinite {
        /// 0-based sample index.
        index: usize,
        /// Which value: "estimate", "truth x", "error", ...
        quantity: &'static str,
        /// The offending value.
        value: f64,
    },
    /// An error magnitude is negative.
    #[error("sample {index}: error magnitude {value} is negative (expected |e| ≥ 0, in the inputs' unit)")]
    NegativeMagnitude {
        /// 0-based sample index.
        index: usize,
        /// The offending value.
        value: f64,
    },
}

/// Statistics of error magnitudes |e| (|e| of scalars, Euclidean distance of vectors).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ErrorStats {
    /// Number of samples.
    pub count: usize,
    /// Largest |e|.
    pub max: f64,
    /// Mean |e|.
    pub mean: f64,
    /// Population standard deviation of |e| (divides by `count`).
    pub std_dev: f64,
    /// Root mean square of e, √(mean² + std_dev²).
    pub rmse: f64,
}

/// Thesis Tables 3.2–3.3: Max / Avg. / Std. Dev. of |estimate − truth| (plus RMSE).
pub fn of_scalar_errors(estimate: &[f64], truth: &[f64]) -> Result<ErrorStats, StatsError> {
    check_lengths(estimate.len(), truth.len())?;
    let magnitudes = estimate
        .iter()
        .zip(truth)
        .enumerate()
        .map(|(index, (&e, &t))| {
            finite(index, "estimate", e)?;
            finite(index, "truth", t)?;
            finite(index, "error", e - t).map(f64::abs)
        })
        .collect::<Result<Vec<f64>, StatsError>>()?;
    from_magnitudes(&magnitudes)
}

/// Thesis Tables 3.2–3.3: Max / Avg. / Std. Dev. of planar (e.g. end-effector force) errors, Euclidean.
pub fn of_planar_errors(estimate: &[[f64; 2]], truth: &[[f64; 2]]) -> Result<ErrorStats, StatsError> {
    check_lengths(estimate.len(), truth.len())?;
    let magnitudes = estimate
        .iter()
        .zip(truth)
        .enumerate()
        .map(|(index, (e, t))| {
            finite(index, "estimate x", e[0])?;
            finite(index, "estimate y", e[1])?;
            finite(index, "truth x", t[0])?;
            finite(index, "truth y", t[1])?;
            let dx = finite(index, "error x", e[0] - t[0])?;
            let dy = finite(index, "error y", e[1] - t[1])?;
            finite(index, "error distance", dx.hypot(dy))
        })
        .collect::<Result<Vec<f64>, StatsError>>()?;
    from_magnitudes(&magnitudes)
}

/// Thesis Tables 3.2–3.3 statistics of given error magnitudes (each finite and ≥ 0).
pub fn of_magnitudes(e: impl IntoIterator<Item = f64>) -> Result<ErrorStats, StatsError> {
    let magnitudes = e
        .into_iter()
        .enumerate()
        .map(|(index, value)| {
            finite(index, "error magnitude", value)?;
            if value < 0.0 {
                Err(StatsError::NegativeMagnitude { index, value })
            } else {
                Ok(value)
            }
        })
        .collect::<Result<Vec<f64>, StatsError>>()?;
    from_magnitudes(&magnitudes)
}

/// Coefficient of determination R² = 1 − SS_res/SS_tot (standard definition).
///
/// Constant observations (SS_tot = 0) give 1 for a prediction exact to rounding (relative
/// 1e-12) and 0 otherwise, as nothing is left to explain. Empty or unequal-length inputs give NaN (R² is undefined).
pub fn r_squared(observed: &[f64], predicted: &[f64]) -> f64 {
    if observed.is_empty() || observed.len() != predicted.len() {
        return f64::NAN;
    }
    let mean = observed.iter().sum::<f64>() / observed.len() as f64;
    let ss_tot: f64 = observed.iter().map(|y| (y - mean).powi(2)).sum();
    let ss_res: f64 = observed.iter().zip(predicted).map(|(y, p)| (y - p).powi(2)).sum();
    if ss_tot == 0.0 {
        if ss_res <= (1e-12 * mean).powi(2) * observed.len() as f64 {
            1.0
        } else {
            0.0
        }
    } else {
        1.0 - ss_res / ss_tot
    }
}

/// Two-pass statistics on magnitudes scaled by their maximum (no overflow, exact 0 spread
/// for identical values).
fn from_magnitudes(magnitudes: &[f64]) -> Result<ErrorStats, StatsError> {
    let count = magnitudes.len();
    if count == 0 {
        return Err(StatsError::Empty);
    }
    let max = magnitudes.iter().copied().fold(0.0, f64::max);
    if max == 0.0 {
        return Ok(ErrorStats {
            count,
            max,
            mean: 0.0,
            std_dev: 0.0,
            rmse: 0.0,
        });
    }
    let n = count as f64;
    let scaled_mean = magnitudes.iter().map(|m| m / max).sum::<f64>() / n;
    // Corrected two-pass variance: Σd² − (Σd)²/n removes the rounding error of the mean.
    let (sum_d, sum_d2) = magnitudes.iter().fold((0.0, 0.0), |(s, s2), m| {
        let d = m / max - scaled_mean;
        (s + d, s2 + d * d)
    });
    let scaled_var = ((sum_d2 - sum_d * sum_d / n) / n).max(0.0);
    let mean = scaled_mean * max;
    let std_dev = scaled_var.sqrt() * max;
    Ok(ErrorStats {
        count,
        max,
        mean,
        std_dev,
        rmse: mean.hypot(std_dev),
    })
}

/// Equal, non-zero lengths.
fn check_lengths(estimate: usize, truth: usize) -> Result<(), StatsError> {
    if estimate != truth {
        Err(StatsError::LengthMismatch { estimate, truth })
    } else if estimate == 0 {
        Err(StatsError::Empty)
    } else {
        Ok(())
    }
}

/// `value` if finite, else a [`StatsError::NotFinite`] naming it.
fn finite(index: usize, quantity: &'static str, value: f64) -> Result<f64, StatsError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(StatsError::NotFinite { index, quantity, value })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    #[test]
    fn scalar_errors_match_hand_computation() {
        // |e| = 1, 2, 3, 0: mean 1.5, variance (0.25 + 0.25 + 2.25 + 2.25)/4 = 1.25, mean e² = 14/4.
        let s = of_scalar_errors(&[1.0, -2.0, 3.0, 0.0], &[0.0; 4]).unwrap();
        assert_eq!(s.count, 4);
        assert_eq!(s.max, 3.0);
        assert_relative_eq!(s.mean, 1.5, max_relative = 1e-15);
        assert_relative_eq!(s.std_dev, 1.25_f64.sqrt(), max_relative = 1e-15);
        assert_relative_eq!(s.rmse, 3.5_f64.sqrt(), max_relative = 1e-15);
    }

    #[test]
    fn planar_errors_are_euclidean() {
        // Distances 5, 0, 2: mean 7/3, variance 29/3 − 49/9 = 38/9, mean d² = 29/3.
        let s = of_planar_errors(
            &[[3.0, 4.0], [0.0, 0.0], [1.0, 1.0]],
            &[[0.0, 0.0], [0.0, 0.0], [1.0, -1.0]],
        )
        .unwrap();
        assert_eq!(s.count, 3);
        assert_eq!(s.max, 5.0);
        assert_relative_eq!(s.mean, 7.0 / 3.0, max_relative = 1e-15);
        assert_relative_eq!(s.std_dev, (38.0_f64 / 9.0).sqrt(), max_relative = 1e-15);
        assert_relative_eq!(s.rmse, (29.0_f64 / 3.0).sqrt(), max_relative = 1e-15);
    }

    #[test]
    fn magnitudes_match_scalar_errors() {
        let s = of_magnitudes([1.0, 2.0, 3.0, 0.0]).unwrap();
        assert_eq!(s, of_scalar_errors(&[1.0, -2.0, 3.0, 0.0], &[0.0; 4]).unwrap());
    }

    #[test]
    fn identical_errors_have_zero_spread() {
        let s = of_magnitudes(vec![0.1; 7]).unwrap();
        assert_eq!(s.std_dev, 0.0);
        assert_eq!(s.mean, 0.1);
        assert_eq!(s.max, 0.1);
        assert_eq!(s.rmse, 0.1);
        let zero = of_scalar_errors(&[2.0, 3.0], &[2.0, 3.0]).unwrap();
        assert_eq!((zero.max, zero.mean, zero.std_dev, zero.rmse), (0.0, 0.0, 0.0, 0.0));
    }

    #[test]
    fn huge_errors_do_not_overflow() {
        let s = of_magnitudes([1e300, 3e300]).unwrap();
        assert_relative_eq!(s.mean, 2e300, max_relative = 1e-15);
        assert_relative_eq!(s.std_dev, 1e300, max_relative = 1e-15);
        assert_relative_eq!(s.rmse, 5e300_f64.sqrt() * 1e150, max_relative = 1e-15);
    }

    #[test]
    fn rejects_empty_and_mismatched_inputs() {
        assert_eq!(of_scalar_errors(&[], &[]), Err(StatsError::Empty));
        assert_eq!(of_planar_errors(&[], &[]), Err(StatsError::Empty));
        assert_eq!(of_magnitudes([]), Err(StatsError::Empty));
        let err = of_scalar_errors(&[1.0, 2.0], &[1.0]).unwrap_err();
        assert_eq!(err, StatsError::LengthMismatch { estimate: 2, truth: 1 });
        assert!(err.to_string().contains("2 estimates but 1 truth values"));
    }

    #[test]
    fn rejects_non_finite_values_naming_the_index() {
        let err = of_scalar_errors(&[1.0, 2.0, 3.0], &[1.0, f64::NAN, 3.0]).unwrap_err();
        assert!(matches!(
            err,
            StatsError::NotFinite {
                index: 1,
                quantity: "truth",
                ..
            }
        ));
        assert!(err.to_string().starts_with("sample 1: truth = NaN"));
        let err = of_planar_errors(&[[0.0, 0.0], [f64::INFINITY, 0.0]], &[[0.0; 2]; 2]).unwrap_err();
        assert!(matches!(
            err,
            StatsError::NotFinite {
                index: 1,
                quantity: "estimate x",
                ..
            }
        ));
        let overflow = of_scalar_errors(&[f64::MAX], &[-f64::MAX]).unwrap_err();
        assert!(matches!(
            overflow,
            StatsError::NotFinite {
                index: 0,
                quantity: "error",
                ..
            }
        ));
        let err = of_magnitudes([1.0, 2.0, f64::NAN]).unwrap_err();
        assert!(matches!(err, StatsError::NotFinite { index: 2, .. }));
    }

    #[test]
    fn rejects_negative_magnitudes() {
        let err = of_magnitudes([1.0, -0.5]).unwrap_err();
        assert_eq!(err, StatsError::NegativeMagnitude { index: 1, value: -0.5 });
        assert!(err.to_string().contains("-0.5"));
    }

    #[test]
    fn r_squared_matches_hand_computation() {
        // SS_res = 1, SS_tot = 2.
        assert_eq!(r_squared(&[1.0, 2.0, 3.0], &[1.0, 2.0, 4.0]), 0.5);
        assert_eq!(r_squared(&[1.0, 2.0, 3.0], &[1.0, 2.0, 3.0]), 1.0);
        // Predicting the mean explains nothing.
        assert_eq!(r_squared(&[1.0, 2.0, 3.0], &[2.0; 3]), 0.0);
    }

    #[test]
    fn r_squared_of_constant_observations() {
        assert_eq!(r_squared(&[2.0, 2.0], &[2.0, 2.0]), 1.0);
        assert_eq!(r_squared(&[2.0, 2.0], &[2.0, 3.0]), 0.0);
        assert!(r_squared(&[], &[]).is_nan());
        assert!(r_squared(&[1.0, 2.0], &[1.0]).is_nan());
    }

    fn pairs() -> impl Strategy<Value = Vec<(f64, f64)>> {
        prop::collection::vec((-1e3..1e3_f64, -1e3..1e3_f64), 1..60)
    }

    proptest! {
        #[test]
        fn max_mean_rmse_are_ordered(p in pairs()) {
            let (est, truth): (Vec<f64>, Vec<f64>) = p.into_iter().unzip();
            let s = of_scalar_errors(&est, &truth).unwrap();
            prop_assert!(s.max >= s.mean && s.mean >= 0.0);
            prop_assert!(s.rmse >= s.mean && s.std_dev >= 0.0);
            let sum_sq: f64 = est.iter().zip(&truth).map(|(e, t)| (e - t).powi(2)).sum();
            let direct_rms = (sum_sq / est.len() as f64).sqrt();
            prop_assert!((s.rmse - direct_rms).abs() <= 1e-12 * (1.0 + direct_rms));
        }

        #[test]
        fn shifting_estimate_and_truth_changes_nothing(p in pairs(), shift in -1e3..1e3_f64) {
            let (est, truth): (Vec<f64>, Vec<f64>) = p.into_iter().unzip();
            let a = of_scalar_errors(&est, &truth).unwrap();
            let shifted = |v: &[f64]| v.iter().map(|x| x + shift).collect::<Vec<f64>>();
            let b = of_scalar_errors(&shifted(&est), &shifted(&truth)).unwrap();
            let tol = 1e-12 * 4e3;
            prop_assert_eq!(a.count, b.count);
            for (x, y) in [(a.max, b.max), (a.mean, b.mean), (a.std_dev, b.std_dev), (a.rmse, b.rmse)] {
                prop_assert!((x - y).abs() <= tol, "{} vs {}", x, y);
            }
        }

        #[test]
        fn planar_shift_invariance(p in pairs(), q in pairs(), shift in (-1e3..1e3_f64, -1e3..1e3_f64)) {
            let n = p.len().min(q.len());
            let est: Vec<[f64; 2]> = p[..n].iter().map(|&(x, y)| [x, y]).collect();
            let truth: Vec<[f64; 2]> = q[..n].iter().map(|&(x, y)| [x, y]).collect();
            let moved = |v: &[[f64; 2]]| v.iter().map(|[x, y]| [x + shift.0, y + shift.1]).collect::<Vec<_>>();
            let a = of_planar_errors(&est, &truth).unwrap();
            let b = of_planar_errors(&moved(&est), &moved(&truth)).unwrap();
            prop_assert!((a.mean - b.mean).abs() <= 1e-11 && (a.std_dev - b.std_dev).abs() <= 1e-11);
            prop_assert!(a.max >= a.mean && a.rmse >= a.mean);
        }
    }
}
