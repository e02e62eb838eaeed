//! One pulley radius, 1–8 cm, for every joint, at the robot's own tendons (thesis Fig. 6.15).

use super::finding::{Finding, fmt_opt};
use super::{SweepJobs, var};
use crate::design::problem::Evaluation;
use crate::design::pso::Bound;
use crate::design::sweep::grid_1d;
use crate::design::thesis_setup::StudySetup;
use crate::design::variables::{JointGroup, Parameter};
use crate::sim::SimError;

/// The pulley sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct PulleyStudy {
    /// (radius cm, height m) per radius (NaN without liftoff).
    pub series: Vec<(f64, f64)>,
    /// Evaluations, in radius order.
    pub evals: Vec<Evaluation>,
    /// Best (radius cm, height m).
    pub best: Option<(f64, f64)>,
}

impl PulleyStudy {
    /// The radius bounds: 1 to 8 cm.
    pub fn bound() -> Bound {
        Bound::linear(0.01, 0.08)
    }

    /// The designs: `points` radii.
    pub fn jobs(setup: &StudySetup, points: usize) -> Result<SweepJobs, SimError> {
        let b = Self::bound();
        let p = setup.problem(
            setup.true_stiffness(),
            vec![var(Parameter::PulleyRadius, JointGroup::All, b)],
        )?;
        let jobs = grid_1d(&b, super::sweep_points(points)?)
            .into_iter()
            .map(|r| (0, vec![r]))
            .collect();
        Ok(SweepJobs {
            problems: vec![p],
            jobs,
        })
    }

    /// The study from the evaluations of [`PulleyStudy::jobs`].
    pub fn analyze(setup: &StudySetup, jobs: &SweepJobs, evals: Vec<Evaluation>) -> PulleyStudy {
        let series: Vec<(f64, f64)> = jobs
            .jobs
            .iter()
            .zip(&evals)
            .map(|((_, x), e)| (x[0] * 100.0, setup.height(e)))
            .collect();
        let best = super::highest(series.iter().copied());
        PulleyStudy { series, evals, best }
    }

    /// The finding of Fig. 6.15.
    pub fn findings(&self) -> Vec<Finding> {
        let r = self.best.map(|b| b.0);
        vec![Finding {
            study: "pulley",
            finding: "best single pulley radius",
            thesis: "4.5 cm (Fig. 6.15)".into(),
            ours: format!("{} cm", fmt_opt(r, 1)),
            value: r,
            agrees: r.is_some_and(|r| (r - 4.5).abs() <= 1.0),
        }]
    }
}
