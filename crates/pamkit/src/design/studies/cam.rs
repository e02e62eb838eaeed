//! Linear hip and knee cams by particle swarm against the best single pulley (thesis
//! §6.3.2, Table 6.1, Fig. 6.15).

use super::finding::{Finding, fmt_opt};
use super::swarm::SwarmOutcome;
use super::{SweepJobs, cam_variables, var};
use crate::design::problem::{DesignProblem, Evaluation};
use crate::design::pso::Bound;
use crate::design::sweep::grid_1d;
use crate::design::thesis_setup::StudySetup;
use crate::design::variables::{JointGroup, Parameter};
use crate::sim::SimError;

/// Radii of the reference pulley sweep (1–8 cm).
pub const CAM_REFERENCE_PULLEYS: usize = 71;

/// The cam study.
#[derive(Debug, Clone, PartialEq)]
pub struct CamStudy {
    /// The swarm's best cams (hip r0, hip m, knee r0, knee m; m and m/rad) and their evaluation.
    pub swarm: SwarmOutcome,
    /// Its height by the set-up's objective, m.
    pub height: f64,
    /// The best reference pulley (radius m, height m).
    pub best_pulley: Option<(f64, f64)>,
    /// Gain of the cams over that pulley, %.
    pub improvement: Option<f64>,
}

impl CamStudy {
    /// The swarm's problem: both cams at the robot's own tendons.
    pub fn problem(setup: &StudySetup) -> Result<DesignProblem, SimError> {
        setup.problem(setup.true_stiffness(), cam_variables())
    }

    /// The reference sweep: one pulley radius for every joint.
    pub fn pulley_jobs(setup: &StudySetup) -> Result<SweepJobs, SimError> {
        let b = Bound::linear(0.01, 0.08);
        let p = setup.problem(
            setup.true_stiffness(),
            vec![var(Parameter::PulleyRadius, JointGroup::All, b)],
        )?;
        let jobs = grid_1d(&b, CAM_REFERENCE_PULLEYS)
            .into_iter()
            .map(|r| (0, vec![r]))
            .collect();
        Ok(SweepJobs {
            problems: vec![p],
            jobs,
        })
    }

    /// The study from the swarm's outcome and the reference sweep's evaluations.
    pub fn analyze(setup: &StudySetup, swarm: SwarmOutcome, pulleys: &SweepJobs, evals: &[Evaluation]) -> CamStudy {
        let height = setup.height(&swarm.eval);
        let best_pulley = best_radius(setup, pulleys, evals);
        let improvement = best_pulley.map(|(_, h)| 100.0 * (height / h - 1.0));
        CamStudy {
            swarm,
            height,
            best_pulley,
            improvement,
        }
    }

    /// The findings of Table 6.1 and the 8.6 % gain.
    pub fn findings(&self) -> Vec<Finding> {
        let b = &self.swarm.best;
        let grows = b[1] > 0.0 && b[3] > 0.0 && b[0] < 0.02 && b[2] < 0.03;
        vec![
            Finding {
                study: "cam",
                finding: "optimal cams start small and grow with rotation (positive slope)",
                thesis: "hip r0 0.0 cm, m 3.0 cm/rad; knee r0 1.3 cm, m 3.8 cm/rad (Table 6.1)".into(),
                ours: format!(
                    "hip r0 {:.1} cm, m {:.1} cm/rad; knee r0 {:.1} cm, m {:.1} cm/rad",
                    b[0] * 100.0,
                    b[1] * 100.0,
                    b[2] * 100.0,
                    b[3] * 100.0
                ),
                value: None,
                agrees: grows,
            },
            Finding {
                study: "cam",
                finding: "improvement of the cams over the best single pulley",
                thesis: "8.6 %".into(),
                ours: format!("{} %", fmt_opt(self.improvement, 1)),
                value: self.improvement,
                agrees: self.improvement.is_some_and(|x| (x - 8.6).abs() <= 5.0),
            },
        ]
    }
}

/// The best radius of a pulley sweep: (radius m, height m).
pub(crate) fn best_radius(setup: &StudySetup, jobs: &SweepJobs, evals: &[Evaluation]) -> Option<(f64, f64)> {
    super::highest(jobs.jobs.iter().zip(evals).map(|((_, x), e)| (x[0], setup.height(e))))
}
