//! Longer muscles (1×–5× the nominal 21 cm): the best pulley (sweep) against the best cams
//! (swarm) at each length (thesis §6.3.2, Figs. 6.18–6.21).

use super::cam::best_radius;
use super::finding::{Finding, fmt_opt};
use super::{SweepJobs, cam_variables, var};
use crate::design::problem::DesignProblem;
use crate::design::pso::Bound;
use crate::design::sweep::grid_1d;
use crate::design::thesis_setup::StudySetup;
use crate::design::variables::{DesignError, JointGroup, Parameter, apply_design};
use crate::sim::SimError;

/// Muscle length scales of the study.
pub const MUSCLE_LENGTH_SCALES: [f64; 6] = [1.0, 1.5, 2.0, 3.0, 4.0, 5.0];

/// Pulley radii of each length's sweep (1–15 cm).
pub const MUSCLE_LENGTH_PULLEYS: usize = 57;

/// One muscle length.
#[derive(Debug, Clone, PartialEq)]
pub struct MuscleLengthRow {
    /// Length scale.
    pub scale: f64,
    /// Best pulley radius, m, and its height, m (NaN without liftoff).
    pub pulley: (f64, f64),
    /// Best cams (hip r0, hip m, knee r0, knee m) and their height, m.
    pub cams: (Vec<f64>, f64),
}

impl MuscleLengthRow {
    /// Gain of the cams over the pulley, %.
    pub fn gain(&self) -> f64 {
        100.0 * (self.cams.1 / self.pulley.1 - 1.0)
    }
}

/// The muscle-length study.
#[derive(Debug, Clone, PartialEq)]
pub struct MuscleLengthStudy {
    /// One row per scale, in [`MUSCLE_LENGTH_SCALES`] order.
    pub rows: Vec<MuscleLengthRow>,
}

/// The problems of one length: the pulley sweep and the cam swarm.
#[derive(Debug, Clone)]
pub struct LengthProblems {
    /// Length scale.
    pub scale: f64,
    /// One pulley radius for every joint, 1–15 cm.
    pub pulleys: SweepJobs,
    /// Both cams.
    pub cams: DesignProblem,
}

fn error(e: DesignError) -> SimError {
    SimError::Scenario(e.to_string())
}

impl MuscleLengthStudy {
    /// The problems at length `scale` (the robot's own tendons).
    pub fn problems(setup: &StudySetup, scale: f64) -> Result<LengthProblems, SimError> {
        let base = setup.problem(
            setup.true_stiffness(),
            vec![var(Parameter::LengthScale, JointGroup::All, Bound::linear(1.0, 5.0))],
        )?;
        let mut scaled = base.base.clone();
        apply_design(&base.base, &mut scaled, &base.variables, &[scale]).map_err(error)?;
        let radius = Bound::linear(0.01, 0.15);
        let pulleys = SweepJobs {
            problems: vec![DesignProblem {
                base: scaled.clone(),
                variables: vec![var(Parameter::PulleyRadius, JointGroup::All, radius)],
                ..base.clone()
            }],
            jobs: grid_1d(&radius, MUSCLE_LENGTH_PULLEYS)
                .into_iter()
                .map(|r| (0, vec![r]))
                .collect(),
        };
        let cams = DesignProblem {
            base: scaled,
            variables: cam_variables(),
            ..base
        };
        Ok(LengthProblems { scale, pulleys, cams })
    }

    /// One row from a length's pulley evaluations and its swarm's best cams.
    pub fn row(
        setup: &StudySetup,
        p: &LengthProblems,
        pulley_evals: &[crate::design::problem::Evaluation],
        cams: &super::swarm::SwarmOutcome,
    ) -> MuscleLengthRow {
        MuscleLengthRow {
            scale: p.scale,
            pulley: best_radius(setup, &p.pulleys, pulley_evals).unwrap_or((f64::NAN, f64::NAN)),
            cams: (cams.best.clone(), setup.height(&cams.eval)),
        }
    }

    /// The findings of Figs. 6.18–6.21.
    pub fn findings(&self) -> Vec<Finding> {
        let row = |s: f64| self.rows.iter().find(|r| r.scale == s);
        let h1 = row(1.0).map_or(f64::NAN, |r| r.cams.1);
        let ratio = |s: f64| row(s).map(|r| r.cams.1 / h1);
        let gain = |s: f64| row(s).map(MuscleLengthRow::gain);
        let best_scale = self
            .rows
            .iter()
            .filter(|r| r.cams.1.is_finite())
            .max_by(|x, y| x.cams.1.total_cmp(&y.cams.1))
            .map(|r| r.scale);
        vec![
            Finding {
                study: "muscle-length",
                finding: "cam gain over pulleys at 1.5× and 2× length",
                thesis: "12.5 % and 14.7 %".into(),
                ours: format!("{} % and {} %", fmt_opt(gain(1.5), 1), fmt_opt(gain(2.0), 1)),
                value: gain(2.0),
                agrees: gain(1.5)
                    .zip(gain(2.0))
                    .is_some_and(|(a, b)| (a - 12.5).abs() < 5.0 && (b - 14.7).abs() < 5.0),
            },
            Finding {
                study: "muscle-length",
                finding: "jump height relative to nominal muscles at 1.5× and 2× (cams)",
                thesis: "1.8 and 2.3".into(),
                ours: format!("{} and {}", fmt_opt(ratio(1.5), 2), fmt_opt(ratio(2.0), 2)),
                value: ratio(1.5),
                agrees: ratio(1.5)
                    .zip(ratio(2.0))
                    .is_some_and(|(a, b)| (a - 1.8).abs() < 0.3 && (b - 2.3).abs() < 0.4),
            },
            Finding {
                study: "muscle-length",
                finding: "longer muscles help up to about 4–5× nominal length",
                thesis: "marginal gains to 4–5×".into(),
                ours: format!("highest at {}×", fmt_opt(best_scale, 1)),
                value: best_scale,
                agrees: best_scale.is_some_and(|s| s >= 3.0),
            },
        ]
    }
}
