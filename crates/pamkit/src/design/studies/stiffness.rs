//! Hip × knee tendon stiffness, 10–10,000 N/cm on log axes (thesis §6.3.1, Fig. 6.7).

use super::finding::{Finding, fmt_opt};
use super::{SweepJobs, var};
use crate::design::problem::Evaluation;
use crate::design::pso::Bound;
use crate::design::sweep::{grid, grid_1d};
use crate::design::thesis_setup::{MAX_TENDON_STIFFNESS, StudySetup};
use crate::design::variables::{JointGroup, Parameter};
use crate::sim::SimError;

/// The stiffness sweep and what it found.
#[derive(Debug, Clone, PartialEq)]
pub struct StiffnessStudy {
    /// Stiffness of each grid line, N/m (the same for hips and knees).
    pub axis: Vec<f64>,
    /// Every design (hip, knee stiffness), hip varying slowest.
    pub points: Vec<Vec<f64>>,
    /// Their evaluations.
    pub evals: Vec<Evaluation>,
    /// Height of each design by the set-up's objective (NaN without liftoff), m.
    pub heights: Vec<f64>,
    /// Index of the highest design.
    pub best: Option<usize>,
    /// Height at 10,000 N/cm over that at 100 N/cm on the diagonal (log-interpolated).
    pub ratio: Option<f64>,
    /// Whether the softest corner (10 N/cm) lifts off.
    pub lifts_at_softest: bool,
    /// Whether the height never falls along the diagonal.
    pub diagonal_monotone: bool,
}

impl StiffnessStudy {
    /// The stiffness bounds: 10 to 10,000 N/cm, log-spaced.
    pub fn bound() -> Bound {
        Bound::log(1e3, MAX_TENDON_STIFFNESS)
    }

    /// The designs of a `points` × `points` grid.
    pub fn jobs(setup: &StudySetup, points: usize) -> Result<SweepJobs, SimError> {
        let b = Self::bound();
        let variables = vec![
            var(Parameter::TendonStiffness, JointGroup::Hips, b),
            var(Parameter::TendonStiffness, JointGroup::Knees, b),
        ];
        let p = setup.problem(MAX_TENDON_STIFFNESS, variables)?;
        let axis = grid_1d(&b, super::sweep_points(points)?);
        let jobs = grid(&[axis.clone(), axis]).into_iter().map(|x| (0, x)).collect();
        Ok(SweepJobs {
            problems: vec![p],
            jobs,
        })
    }

    /// The study from the evaluations of [`StiffnessStudy::jobs`].
    pub fn analyze(setup: &StudySetup, jobs: &SweepJobs, evals: Vec<Evaluation>) -> StiffnessStudy {
        let points: Vec<Vec<f64>> = jobs.jobs.iter().map(|(_, x)| x.clone()).collect();
        let n = (points.len() as f64).sqrt().round() as usize;
        let axis: Vec<f64> = (0..n).map(|i| points[i * n][0]).collect();
        let heights: Vec<f64> = evals.iter().map(|e| setup.height(e)).collect();
        let best = (0..heights.len())
            .filter(|&i| heights[i].is_finite())
            .max_by(|&i, &j| heights[i].total_cmp(&heights[j]));
        let diag: Vec<f64> = (0..n).map(|i| heights[i * n + i]).collect();
        let diagonal_monotone = diag.windows(2).all(|w| w[0].is_nan() || w[1] >= w[0] - 1e-9);
        // Height on the diagonal at stiffness k, interpolated in log k between grid lines.
        let at = |k: f64| {
            let i = axis.iter().position(|&x| x >= k * (1.0 - 1e-9))?;
            if i == 0 || (axis[i] - k).abs() < 1e-9 * k {
                return Some(heights[i * n + i]);
            }
            let (a, b) = (heights[(i - 1) * n + i - 1], heights[i * n + i]);
            let w = (k.ln() - axis[i - 1].ln()) / (axis[i].ln() - axis[i - 1].ln());
            Some(a + w * (b - a))
        };
        let ratio = match (at(1e4), at(MAX_TENDON_STIFFNESS)) {
            (Some(a), Some(b)) if a > 0.0 => Some(b / a),
            _ => None,
        };
        let lifts_at_softest = evals.first().is_some_and(|e| e.lifted_off);
        StiffnessStudy {
            axis,
            points,
            evals,
            heights,
            best,
            ratio,
            lifts_at_softest,
            diagonal_monotone,
        }
    }

    /// The thesis' four findings of Fig. 6.7.
    pub fn findings(&self) -> Vec<Finding> {
        let n_cm = |k: f64| k / 100.0;
        let corner = self
            .best
            .is_some_and(|i| self.points[i].iter().all(|&k| k >= 0.99 * MAX_TENDON_STIFFNESS));
        let best = self.best.map(|i| {
            format!(
                "hip {:.0}, knee {:.0} N/cm: {:.3} m",
                n_cm(self.points[i][0]),
                n_cm(self.points[i][1]),
                self.heights[i]
            )
        });
        vec![
            Finding {
                study: "stiffness",
                finding: "highest jump at the highest hip and knee stiffness",
                thesis: "10,000 N/cm at both (Fig. 6.7)".into(),
                ours: best.unwrap_or_else(|| "no design lifts off".into()),
                value: self.best.map(|i| self.heights[i]),
                agrees: corner,
            },
            Finding {
                study: "stiffness",
                finding: "jump height at 10,000 N/cm over that at 100 N/cm",
                thesis: "2.4".into(),
                ours: fmt_opt(self.ratio, 2),
                value: self.ratio,
                agrees: self.ratio.is_some_and(|r| (r - 2.4).abs() < 0.5),
            },
            Finding {
                study: "stiffness",
                finding: "no liftoff with 10 N/cm tendons",
                thesis: "does not leave the ground".into(),
                ours: if self.lifts_at_softest {
                    "lifts off"
                } else {
                    "does not lift off"
                }
                .into(),
                value: None,
                agrees: !self.lifts_at_softest,
            },
            Finding {
                study: "stiffness",
                finding: "jump height never decreases along the stiffness diagonal",
                thesis: "monotone (Fig. 6.7)".into(),
                ours: if self.diagonal_monotone {
                    "monotone"
                } else {
                    "not monotone"
                }
                .into(),
                value: None,
                agrees: self.diagonal_monotone,
            },
        ]
    }
}
