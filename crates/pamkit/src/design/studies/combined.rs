//! Hip and knee stiffness, both cams and the hip activation offset in one swarm (thesis §6.3.3).

use super::finding::Finding;
use super::swarm::SwarmOutcome;
use super::{cam_variables, var};
use crate::design::problem::DesignProblem;
use crate::design::pso::Bound;
use crate::design::thesis_setup::{MAX_TENDON_STIFFNESS, StudySetup};
use crate::design::variables::{DesignVariable, JointGroup, Parameter};
use crate::sim::SimError;

/// The combined study.
#[derive(Debug, Clone, PartialEq)]
pub struct CombinedStudy {
    /// The swarm's best design (hip k, knee k, hip r0, hip m, knee r0, knee m, hip offset).
    pub swarm: SwarmOutcome,
    /// Its height by the set-up's objective, m.
    pub height: f64,
}

impl CombinedStudy {
    /// The seven variables.
    pub fn variables() -> Vec<DesignVariable> {
        let k = Bound::log(1e3, MAX_TENDON_STIFFNESS);
        let mut v = vec![
            var(Parameter::TendonStiffness, JointGroup::Hips, k),
            var(Parameter::TendonStiffness, JointGroup::Knees, k),
        ];
        v.extend(cam_variables());
        v.push(var(Parameter::HipOffset, JointGroup::All, Bound::linear(-0.1, 0.1)));
        v
    }

    /// The swarm's problem.
    pub fn problem(setup: &StudySetup) -> Result<DesignProblem, SimError> {
        setup.problem(setup.true_stiffness(), Self::variables())
    }

    /// The study from the swarm's outcome.
    pub fn analyze(setup: &StudySetup, swarm: SwarmOutcome) -> CombinedStudy {
        let height = setup.height(&swarm.eval);
        CombinedStudy { swarm, height }
    }

    /// The three findings of §6.3.3.
    pub fn findings(&self) -> Vec<Finding> {
        let b = &self.swarm.best;
        let stiff = b[0] >= 0.5 * MAX_TENDON_STIFFNESS && b[1] >= 0.5 * MAX_TENDON_STIFFNESS;
        let grows = b[3] > 0.0 && b[5] > 0.0 && b[2] < 0.02 && b[4] < 0.03;
        let offset_ms = b[6] * 1e3;
        vec![
            Finding {
                study: "combined",
                finding: "maximum series stiffness",
                thesis: "maximum".into(),
                ours: format!("hip {:.0}, knee {:.0} N/cm", b[0] / 100.0, b[1] / 100.0),
                value: Some(b[0].min(b[1]) / 100.0),
                agrees: stiff,
            },
            Finding {
                study: "combined",
                finding: "moment arm grows from a small initial radius",
                thesis: "increasing, small r0".into(),
                ours: format!(
                    "hip r0 {:.1} cm, m {:.1} cm/rad; knee r0 {:.1} cm, m {:.1} cm/rad",
                    b[2] * 100.0,
                    b[3] * 100.0,
                    b[4] * 100.0,
                    b[5] * 100.0
                ),
                value: None,
                agrees: grows,
            },
            Finding {
                study: "combined",
                finding: "minimal hip–knee activation offset",
                thesis: "minimal offset".into(),
                ours: format!("{offset_ms:+.0} ms"),
                value: Some(offset_ms),
                agrees: offset_ms.abs() <= 20.0,
            },
        ]
    }
}
