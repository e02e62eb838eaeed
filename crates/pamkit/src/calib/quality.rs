//! Fit quality: R², RMSE and maximum error, plus warnings a researcher should see before
//! trusting a fit — an ill-conditioned design matrix, too few points, and parts of the data
//! domain that are sparse or fitted poorly (the thesis' slack-muscle region, §3.2.2).

use super::stats::r_squared;

/// Condition number (of the equilibrated design matrix) above which a fit is flagged.
pub const ILL_CONDITIONED: f64 = 1e8;

/// Cells per input dimension in the coverage check (1-D: 8 bins, 2-D: 4 × 4 cells).
const CELLS_1D: usize = 8;
const CELLS_2D: usize = 4;

/// A caution about a fit, with the region it concerns (SI bounds per input, low to high).
#[derive(Debug, Clone, PartialEq)]
pub enum FitWarning {
    /// σ_max/σ_min of the column-scaled design matrix is large: coefficients are unreliable
    /// even where the fitted values are fine.
    IllConditioned {
        /// The condition number.
        condition: f64,
    },
    /// Fewer than three points per coefficient.
    FewPoints {
        /// Data points.
        points: usize,
        /// Coefficients.
        parameters: usize,
    },
    /// A region holding data, but under a quarter of the typical count (checked when regions
    /// typically hold 8 or more points): the fit there leans on its neighbours.
    SparseRegion {
        /// (low, high) of each input over the region, SI.
        bounds: Vec<(f64, f64)>,
        /// Points in the region.
        count: usize,
        /// Median count over regions holding data.
        typical: usize,
    },
    /// A region whose residual RMSE is more than twice the overall RMSE.
    PoorRegion {
        /// (low, high) of each input over the region, SI.
        bounds: Vec<(f64, f64)>,
        /// RMSE in the region (output units, SI).
        rmse: f64,
        /// Overall RMSE.
        overall: f64,
    },
}

/// How one input or output of a fit is shown in messages: its name, its unit and the factor
/// from SI to that unit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisLabel {
    /// Name, e.g. "contraction".
    pub name: &'static str,
    /// Display unit, e.g. "mm".
    pub unit: &'static str,
    /// SI value × scale = value in `unit`.
    pub scale: f64,
}

impl FitWarning {
    /// The warning in words, with its region in each input's display unit (e.g. "isolated data
    /// at contraction 1.2–3.4 mm, pressure 100–200 kPa: …").
    pub fn describe(&self, axes: &[AxisLabel], out: &AxisLabel) -> String {
        let region = |b: &[(f64, f64)]| {
            b.iter()
                .zip(axes)
                .map(|((lo, hi), a)| format!("{} {:.3}–{:.3} {}", a.name, lo * a.scale, hi * a.scale, a.unit))
                .collect::<Vec<_>>()
                .join(", ")
        };
        match self {
            FitWarning::IllConditioned { condition } => format!(
                "ill-conditioned design matrix (condition number {condition:.2e}): coefficients are unreliable; use fewer terms"
            ),
            FitWarning::FewPoints { points, parameters } => {
                format!("only {points} points for {parameters} coefficients: the fit may follow the noise")
            }
            FitWarning::SparseRegion { bounds, count, typical } if *count <= 2 => format!(
                "isolated data at {}: {count} point(s) where regions typically hold {typical} (an outlier or sensor spike, or a corner the tests barely reach)",
                region(bounds)
            ),
            FitWarning::SparseRegion { bounds, count, typical } => format!(
                "sparse data at {}: {count} points against a typical {typical}; estimates there rest on few measurements",
                region(bounds)
            ),
            FitWarning::PoorRegion { bounds, rmse, overall } => format!(
                "poor fit at {}: RMSE {:.3} {} against {:.3} overall",
                region(bounds),
                rmse * out.scale,
                out.unit,
                overall * out.scale
            ),
        }
    }
}

/// How well a fit matches its data.
#[derive(Debug, Clone, PartialEq)]
pub struct FitQuality {
    /// Data points.
    pub points: usize,
    /// Fitted coefficients.
    pub parameters: usize,
    /// Coefficient of determination 1 − SS_res/SS_tot.
    pub r_squared: f64,
    /// Root-mean-square residual (output units, SI).
    pub rmse: f64,
    /// Largest |residual|.
    pub max_abs_error: f64,
    /// Condition number of the equilibrated design matrix.
    pub condition: f64,
    /// Cautions, most serious first.
    pub warnings: Vec<FitWarning>,
}

impl FitQuality {
    /// Assess a fit from observed and fitted values at the inputs `inputs[d][i]` (one slice
    /// per input dimension, 1 or 2 of them).
    pub fn assess(observed: &[f64], fitted: &[f64], inputs: &[&[f64]], parameters: usize, condition: f64) -> Self {
        let n = observed.len();
        let residual: Vec<f64> = observed.iter().zip(fitted).map(|(o, f)| o - f).collect();
        let ss_res: f64 = residual.iter().map(|r| r * r).sum();
        let r_squared = r_squared(observed, fitted);
        let rmse = (ss_res / n.max(1) as f64).sqrt();
        let max_abs_error = residual.iter().fold(0.0f64, |m, r| m.max(r.abs()));
        let mut warnings = Vec::new();
        if condition > ILL_CONDITIONED {
            warnings.push(FitWarning::IllConditioned { condition });
        }
        if n < 3 * parameters {
            warnings.push(FitWarning::FewPoints { points: n, parameters });
        }
        warnings.extend(coverage_warnings(&residual, inputs, rmse));
        Self {
            points: n,
            parameters,
            r_squared,
            rmse,
            max_abs_error,
            condition,
            warnings,
        }
    }
}

/// Sparse and poorly fitted cells of a regular grid over the inputs' bounding box.
fn coverage_warnings(residual: &[f64], inputs: &[&[f64]], overall: f64) -> Vec<FitWarning> {
    let dims = inputs.len();
    if dims == 0 || dims > 2 || residual.is_empty() {
        return Vec::new();
    }
    let cells = if dims == 1 { CELLS_1D } else { CELLS_2D };
    let ranges: Vec<(f64, f64)> = inputs
        .iter()
        .map(|v| {
            v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
                (lo.min(x), hi.max(x))
            })
        })
        .collect();
    let index = |d: usize, x: f64| {
        let (lo, hi) = ranges[d];
        if hi > lo {
            (((x - lo) / (hi - lo) * cells as f64) as usize).min(cells - 1)
        } else {
            0
        }
    };
    let total = cells.pow(dims as u32);
    let mut count = vec![0usize; total];
    let mut ss = vec![0.0; total];
    for (i, r) in residual.iter().enumerate() {
        let mut cell = 0;
        for d in 0..dims {
            cell = cell * cells + index(d, inputs[d][i]);
        }
        count[cell] += 1;
        ss[cell] += r * r;
    }
    let mut occupied: Vec<usize> = count.iter().copied().filter(|&c| c > 0).collect();
    occupied.sort_unstable();
    let typical = occupied[occupied.len() / 2];
    let bounds = |cell: usize| -> Vec<(f64, f64)> {
        let mut idx = vec![0; dims];
        let mut rest = cell;
        for d in (0..dims).rev() {
            idx[d] = rest % cells;
            rest /= cells;
        }
        (0..dims)
            .map(|d| {
                let (lo, hi) = ranges[d];
                let w = (hi - lo) / cells as f64;
                (lo + w * idx[d] as f64, lo + w * (idx[d] + 1) as f64)
            })
            .collect()
    };
    let mut out = Vec::new();
    for cell in 0..total {
        let c = count[cell];
        if c == 0 {
            continue;
        }
        if typical >= 8 && (c as f64) < 0.25 * typical as f64 {
            out.push(FitWarning::SparseRegion {
                bounds: bounds(cell),
                count: c,
                typical,
            });
        }
        let local = (ss[cell] / c as f64).sqrt();
        if c >= 5 && overall > 0.0 && local > 2.0 * overall {
            out.push(FitWarning::PoorRegion {
                bounds: bounds(cell),
                rmse: local,
                overall,
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn metrics_match_hand_computation() {
        let q = FitQuality::assess(
            &[1.0, 2.0, 3.0, 4.0],
            &[1.5, 2.0, 3.0, 3.5],
            &[&[0.0, 1.0, 2.0, 3.0]],
            2,
            1.0,
        );
        // SS_res = 0.5, SS_tot = 5.
        assert_relative_eq!(q.r_squared, 0.9, epsilon = 1e-15);
        assert_relative_eq!(q.rmse, (0.5f64 / 4.0).sqrt(), epsilon = 1e-15);
        assert_relative_eq!(q.max_abs_error, 0.5);
        assert!(q.warnings.iter().any(|w| matches!(
            w,
            FitWarning::FewPoints {
                points: 4,
                parameters: 2
            }
        )));
    }

    #[test]
    fn a_thin_corner_and_a_badly_fitted_corner_are_flagged() {
        // Dense data on [0,1]² except a nearly empty top-right cell, noisy bottom-left cell.
        let (mut x, mut y, mut r) = (vec![], vec![], vec![]);
        for i in 0..40 {
            for j in 0..40 {
                let (a, b) = (i as f64 / 39.0, j as f64 / 39.0);
                if a > 0.75 && b > 0.75 && (i + j) % 7 != 0 {
                    continue;
                }
                x.push(a);
                y.push(b);
                r.push(if a < 0.25 && b < 0.25 {
                    if (i + j) % 2 == 0 { 1.0 } else { -1.0 }
                } else {
                    0.01
                });
            }
        }
        let zeros = vec![0.0; r.len()];
        let q = FitQuality::assess(&r, &zeros, &[&x, &y], 10, 10.0);
        let sparse: Vec<_> = q
            .warnings
            .iter()
            .filter(|w| matches!(w, FitWarning::SparseRegion { .. }))
            .collect();
        assert_eq!(sparse.len(), 1, "{:?}", q.warnings);
        if let FitWarning::SparseRegion { bounds, .. } = sparse[0] {
            assert!(bounds[0].0 >= 0.74 && bounds[1].0 >= 0.74);
        }
        let poor: Vec<_> = q
            .warnings
            .iter()
            .filter(|w| matches!(w, FitWarning::PoorRegion { .. }))
            .collect();
        assert_eq!(poor.len(), 1, "{:?}", q.warnings);
        if let FitWarning::PoorRegion { bounds, .. } = poor[0] {
            assert!(bounds[0].1 <= 0.26 && bounds[1].1 <= 0.26);
        }
    }

    #[test]
    fn large_condition_is_flagged_and_perfect_fit_has_r2_one() {
        let x = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0];
        let q = FitQuality::assess(&x, &x, &[&x], 1, 1e9);
        assert_eq!(q.r_squared, 1.0);
        assert!(matches!(q.warnings[0], FitWarning::IllConditioned { .. }));
    }
}
