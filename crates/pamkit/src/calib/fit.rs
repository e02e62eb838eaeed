//! Least-squares polynomial fits of calibration data: curves y(x) of any degree (volume
//! Eq. 4.15, sensor curves Fig. 2.7) and surfaces z(x, y) over a chosen term set (Eq. 4.17,
//! "degree three in both dimensions" §3.1.4).
//!
//! Stability: each input is mapped affinely onto [−1, 1] before the design matrix is built,
//! the matrix is solved by Householder QR ([`super::lsq`]), and the coefficients are then
//! expanded back to plain monomials in the original SI variables.

use nalgebra::DMatrix;

use super::lsq::{LsqError, least_squares};
use super::polynomial::{MAX_POWER, Polynomial1, Polynomial2, Terms};
use super::quality::FitQuality;

/// Why a fit could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// Input slices of different lengths.
    #[error("{what}: {a} values against {b}")]
    LengthMismatch {
        /// Which inputs.
        what: &'static str,
        /// First length.
        a: usize,
        /// Second length.
        b: usize,
    },
    /// An input takes one value only, so no curve through it is determined.
    #[error("{input} does not vary (every value is {value:e}): a fit needs a range of {input}")]
    NoVariation {
        /// Which input.
        input: &'static str,
        /// Its only value (SI).
        value: f64,
    },
    /// A NaN or infinite value.
    #[error("{input} value {index} is {value}: expected a finite number")]
    NonFinite {
        /// Which input.
        input: &'static str,
        /// Index of the value.
        index: usize,
        /// The value.
        value: f64,
    },
    /// Degree beyond what is supported.
    #[error("degree {0} is not supported: expected 0–{MAX_POWER}")]
    Degree(u32),
    /// The least-squares problem itself.
    #[error(transparent)]
    Lsq(#[from] LsqError),
    /// The fitted coefficients overflowed (inputs spanning hundreds of decades).
    #[error("fitted coefficient {index} came out {value}: the data span too many decades to fit (values near 1e300?)")]
    Overflow {
        /// Index of the coefficient.
        index: usize,
        /// Its value.
        value: f64,
    },
}

/// The fitted coefficients, or [`FitError::Overflow`] naming the first that is not finite.
fn finite_coefficients(c: impl IntoIterator<Item = f64>) -> Result<(), FitError> {
    match c.into_iter().enumerate().find(|(_, v)| !v.is_finite()) {
        Some((index, value)) => Err(FitError::Overflow { index, value }),
        None => Ok(()),
    }
}

/// A fitted curve and its quality.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveFit {
    /// The curve, plain monomials in SI.
    pub polynomial: Polynomial1,
    /// R², RMSE, warnings.
    pub quality: FitQuality,
}

/// A fitted surface and its quality.
#[derive(Debug, Clone, PartialEq)]
pub struct SurfaceFit {
    /// The surface, plain monomials in SI.
    pub polynomial: Polynomial2,
    /// R², RMSE, warnings.
    pub quality: FitQuality,
}

/// The affine map t = (x − center)/half_range onto [−1, 1].
#[derive(Debug, Clone, Copy)]
struct Scaling {
    center: f64,
    half_range: f64,
}

impl Scaling {
    fn of(v: &[f64], input: &'static str, centred: bool) -> Result<Self, FitError> {
        check_finite(input, v)?;
        let (lo, hi) = v
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| (l.min(x), h.max(x)));
        let s = if centred {
            Self {
                center: 0.5 * (lo + hi),
                half_range: 0.5 * (hi - lo),
            }
        } else {
            Self {
                center: 0.0,
                half_range: lo.abs().max(hi.abs()),
            }
        };
        if s.half_range <= 0.0 || hi - lo <= 1e-12 * hi.abs().max(lo.abs()) {
            return Err(FitError::NoVariation { input, value: lo });
        }
        Ok(s)
    }

    #[inline]
    fn apply(&self, x: f64) -> f64 {
        (x - self.center) / self.half_range
    }

    /// Coefficients of xᵏ (k = 0..=i) in ((x − center)/half_range)ⁱ.
    fn expand(&self, i: u32) -> Vec<f64> {
        let mut out = vec![0.0; i as usize + 1];
        let mut binom = 1.0;
        for k in 0..=i {
            out[k as usize] = binom * (-self.center).powi((i - k) as i32) / self.half_range.powi(i as i32);
            binom = binom * (i - k) as f64 / (k + 1) as f64;
        }
        out
    }
}

fn check_finite(input: &'static str, v: &[f64]) -> Result<(), FitError> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(FitError::NonFinite {
            input,
            index,
            value: v[index],
        }),
        None => Ok(()),
    }
}

fn check_len(what: &'static str, a: usize, b: usize) -> Result<(), FitError> {
    if a == b {
        Ok(())
    } else {
        Err(FitError::LengthMismatch { what, a, b })
    }
}

/// Least-squares polynomial y(x) of `degree`, by QR on the scaled Vandermonde matrix.
pub fn fit_curve(x: &[f64], y: &[f64], degree: u32) -> Result<CurveFit, FitError> {
    if degree > MAX_POWER {
        return Err(FitError::Degree(degree));
    }
    check_len("x and y", x.len(), y.len())?;
    let sx = Scaling::of(x, "x", true)?;
    check_finite("y", y)?;
    let n = degree as usize + 1;
    let a = DMatrix::from_fn(x.len(), n, |r, k| sx.apply(x[r]).powi(k as i32));
    let sol = least_squares(&a, y)?;
    let mut coefficients = vec![0.0; n];
    for (i, b) in sol.x.iter().enumerate() {
        for (k, e) in sx.expand(i as u32).into_iter().enumerate() {
            coefficients[k] += b * e;
        }
    }
    finite_coefficients(coefficients.iter().copied())?;
    let polynomial = Polynomial1 { coefficients };
    let fitted: Vec<f64> = x.iter().map(|&v| polynomial.eval(v)).collect();
    let quality = FitQuality::assess(y, &fitted, &[x], n, sol.condition);
    Ok(CurveFit { polynomial, quality })
}

/// Least-squares surface z(x, y) over `terms`, by QR on the scaled design matrix. Term sets
/// closed under lowering a power (all the named ones) are fitted in centred variables;
/// other sets in variables scaled only, so the expansion stays within the set.
pub fn fit_surface(x: &[f64], y: &[f64], z: &[f64], terms: &Terms) -> Result<SurfaceFit, FitError> {
    check_len("x and y", x.len(), y.len())?;
    check_len("inputs and outputs", x.len(), z.len())?;
    if let Some(&(i, j)) = terms.0.iter().find(|&&(i, j)| i > MAX_POWER || j > MAX_POWER) {
        return Err(FitError::Degree(i.max(j)));
    }
    let centred = terms.is_downward_closed();
    let sx = Scaling::of(x, "first input", centred)?;
    let sy = Scaling::of(y, "second input", centred)?;
    check_finite("output", z)?;
    let n = terms.0.len();
    let a = DMatrix::from_fn(x.len(), n, |r, k| {
        let (i, j) = terms.0[k];
        sx.apply(x[r]).powi(i as i32) * sy.apply(y[r]).powi(j as i32)
    });
    let sol = least_squares(&a, z)?;
    let mut raw: Vec<(u32, u32, f64)> = terms.0.iter().map(|&(i, j)| (i, j, 0.0)).collect();
    for (&(i, j), b) in terms.0.iter().zip(&sol.x) {
        let (ex, ey) = (sx.expand(i), sy.expand(j));
        for (k, a) in ex.iter().enumerate() {
            for (l, c) in ey.iter().enumerate() {
                let slot = raw.iter_mut().find(|t| t.0 == k as u32 && t.1 == l as u32);
                // Downward-closed sets contain (k, l) ≤ (i, j); scale-only sets only need (i, j).
                if let Some(t) = slot {
                    t.2 += b * a * c;
                }
            }
        }
    }
    finite_coefficients(raw.iter().map(|t| t.2))?;
    let polynomial = Polynomial2 { terms: raw };
    let fitted: Vec<f64> = x.iter().zip(y).map(|(&u, &v)| polynomial.eval(u, v)).collect();
    let quality = FitQuality::assess(z, &fitted, &[x, y], n, sol.condition);
    Ok(SurfaceFit { polynomial, quality })
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
        let (u, v): (f64, f64) = (rng.random(), rng.random());
        (-2.0 * (1.0 - u).ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }

    #[test]
    fn fits_that_overflow_are_errors() {
        // Found by the fuzz tests: one contraction of 1e305 m (a sensor log's row) gave NaN
        // coefficients, and Ok.
        let x = [
            0.344, 0.3664, 0.348, 0.3658, 0.3333, 0.3539, 0.3529, 0.3491, 0.3869, 0.3694, 0.3615, 0.3644, 0.3974,
            0.3694,
        ];
        let y = [
            2.7951, 2.7888, 2.8192, 2.7246, 2.7606, 2.7642, 2.7824, 2.7701, 2.821, 2.7322, 2.785, 2.8142, 2.7352,
            2.7258,
        ];
        let z: Vec<f64> = (0..14).map(|k| if k == 0 { 1e305 } else { k as f64 * 1e-4 }).collect();
        let e = fit_surface(&x, &y, &z, &Terms::per_dimension(3, 3)).unwrap_err();
        assert!(matches!(e, FitError::Overflow { .. }), "{e}");
        assert!(e.to_string().contains("decades"), "{e}");
        let z: Vec<f64> = z.iter().map(|v| v * 1e3).collect();
        assert!(matches!(fit_curve(&x, &z, 3), Err(FitError::Overflow { .. })));
    }

    #[test]
    fn table_4_1_volume_is_recovered_from_noise_free_data() {
        // Thesis Table 4.1 in SI: V = 42.43 + 31.41c − 3.25c² + 0.13c³ (cm³, c in cm).
        let truth = [42.43e-6, 31.41e-4, -3.25e-2, 0.13];
        let x: Vec<f64> = (0..=70).map(|k| k as f64 * 1e-3).collect();
        let y: Vec<f64> = x
            .iter()
            .map(|&c| truth.iter().rev().fold(0.0, |a, b| a * c + b))
            .collect();
        let f = fit_curve(&x, &y, 3).unwrap();
        for (a, b) in f.polynomial.coefficients.iter().zip(truth) {
            assert_relative_eq!(*a, b, max_relative = 1e-9);
        }
        assert_relative_eq!(f.quality.r_squared, 1.0, epsilon = 1e-12);
    }

    #[test]
    fn eq_4_17_surface_is_recovered_from_noise_free_data() {
        let beta = [-5.0, 2.0e3, 4.0e-4, -6.0e4, -0.01, 3.0e5, 0.05];
        let truth = Polynomial2 {
            terms: Terms::eq_4_17()
                .0
                .iter()
                .zip(beta)
                .map(|(&(i, j), b)| (i, j, b))
                .collect(),
        };
        let (mut c, mut p, mut f) = (vec![], vec![], vec![]);
        for a in 0..15 {
            for b in 0..12 {
                let (cc, pp) = (a as f64 * 5e-3, 50e3 * b as f64);
                c.push(cc);
                p.push(pp);
                f.push(truth.eval(cc, pp));
            }
        }
        let fit = fit_surface(&c, &p, &f, &Terms::eq_4_17()).unwrap();
        for &(i, j, b) in &truth.terms {
            assert_relative_eq!(fit.polynomial.coefficient(i, j), b, max_relative = 1e-9);
        }
        assert_relative_eq!(fit.quality.r_squared, 1.0, epsilon = 1e-12);
        assert!(fit.quality.condition < 1e3, "{}", fit.quality.condition);
    }

    #[test]
    fn non_closed_term_set_is_recovered_too() {
        let terms = Terms(vec![(0, 0), (2, 0), (1, 2)]);
        let truth = Polynomial2 {
            terms: vec![(0, 0, 1.5), (2, 0, -0.5), (1, 2, 0.25)],
        };
        let (mut x, mut y, mut z) = (vec![], vec![], vec![]);
        for a in 0..10 {
            for b in 0..10 {
                let (u, v) = (0.3 + a as f64 * 0.4, 1.0 + b as f64 * 0.2);
                x.push(u);
                y.push(v);
                z.push(truth.eval(u, v));
            }
        }
        let fit = fit_surface(&x, &y, &z, &terms).unwrap();
        for &(i, j, b) in &truth.terms {
            assert_relative_eq!(fit.polynomial.coefficient(i, j), b, max_relative = 1e-9);
        }
    }

    #[test]
    fn rmse_estimates_injected_noise() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let sigma = 2.5;
        let (mut x, mut y, mut z) = (vec![], vec![], vec![]);
        for _ in 0..4000 {
            let (u, v): (f64, f64) = (rng.random(), rng.random());
            x.push(u * 0.04);
            y.push(v * 55e3);
            z.push(120.0 * v - 2000.0 * u * 0.04 + sigma * gaussian(&mut rng));
        }
        let fit = fit_surface(&x, &y, &z, &Terms::per_dimension(3, 3)).unwrap();
        assert!(
            (fit.quality.rmse / sigma - 1.0).abs() < 0.1,
            "rmse {}",
            fit.quality.rmse
        );
        let curve = fit_curve(
            &y,
            &z.iter().zip(&x).map(|(f, c)| f + 2000.0 * c).collect::<Vec<_>>(),
            1,
        )
        .unwrap();
        assert!(
            (curve.quality.rmse / sigma - 1.0).abs() < 0.1,
            "rmse {}",
            curve.quality.rmse
        );
    }

    #[test]
    fn bad_inputs_are_errors() {
        assert!(matches!(
            fit_curve(&[1.0, 1.0, 1.0], &[1.0, 2.0, 3.0], 1),
            Err(FitError::NoVariation { .. })
        ));
        assert!(matches!(
            fit_curve(&[1.0, 2.0], &[1.0], 1),
            Err(FitError::LengthMismatch { .. })
        ));
        assert!(matches!(
            fit_curve(&[1.0, f64::NAN], &[1.0, 2.0], 1),
            Err(FitError::NonFinite { index: 1, .. })
        ));
        assert!(matches!(
            fit_curve(&[1.0, 2.0], &[1.0, 2.0], 3),
            Err(FitError::Lsq(LsqError::TooFewPoints { .. }))
        ));
        assert!(matches!(
            fit_curve(&[1.0, 2.0], &[1.0, 2.0], 12),
            Err(FitError::Degree(12))
        ));
        let e = fit_surface(
            &[0.0, 1.0, 2.0, 3.0],
            &[1.0; 4],
            &[0.0, 1.0, 2.0, 3.0],
            &Terms::eq_4_17(),
        )
        .unwrap_err();
        assert!(e.to_string().contains("second input does not vary"), "{e}");
    }

    #[test]
    fn a_constant_output_is_fitted_exactly() {
        let f = fit_curve(&[0.0, 1.0, 2.0], &[4.0, 4.0, 4.0], 1).unwrap();
        assert_relative_eq!(f.polynomial.coefficients[0], 4.0, epsilon = 1e-14);
        assert_eq!(f.quality.r_squared, 1.0);
    }
}
