//! Jump height against the hip activation offset, −100 to +100 ms with 150 ms inflation, at
//! 10,000 N/cm and at the robot's own tendons (thesis §6.3.1, Figs. 6.10 and 6.14).

use super::finding::{Finding, fmt_opt};
use super::{SweepJobs, var};
use crate::design::problem::Evaluation;
use crate::design::pso::Bound;
use crate::design::sweep::grid_1d;
use crate::design::thesis_setup::{MAX_TENDON_STIFFNESS, StudySetup};
use crate::design::variables::{JointGroup, Parameter};
use crate::sim::SimError;

/// One tendon case of the timing sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct TimingCase {
    /// Label, e.g. "10,000 N/cm tendons".
    pub label: String,
    /// Tendon stiffness, N/m.
    pub tendon_stiffness: f64,
    /// (offset ms, height m) per offset (NaN height without liftoff).
    pub series: Vec<(f64, f64)>,
    /// Evaluations, in offset order.
    pub evals: Vec<Evaluation>,
    /// Best (offset ms, height m).
    pub best: Option<(f64, f64)>,
    /// First and last offset (ms) within 2 % of the best height (the thesis' "window").
    pub window: Option<(f64, f64)>,
}

impl TimingCase {
    /// Width of the 2 % window, ms (0 without one).
    pub fn window_width(&self) -> f64 {
        self.window.map_or(0.0, |(a, b)| b - a)
    }
}

/// The timing sweep at both stiffnesses.
#[derive(Debug, Clone, PartialEq)]
pub struct TimingStudy {
    /// Offsets, s (hip opening minus knee opening).
    pub offsets: Vec<f64>,
    /// Stiff tendons, then the robot's own.
    pub cases: Vec<TimingCase>,
}

impl TimingStudy {
    /// The offset bounds: −100 to +100 ms.
    pub fn bound() -> Bound {
        Bound::linear(-0.1, 0.1)
    }

    /// The two tendon cases: 10,000 N/cm and the robot's own stiffness.
    pub fn cases(setup: &StudySetup) -> [(String, f64); 2] {
        let k = setup.true_stiffness();
        [
            ("10,000 N/cm tendons".into(), MAX_TENDON_STIFFNESS),
            (format!("robot's {:.0} N/cm tendons", k / 100.0), k),
        ]
    }

    /// The designs: `points` offsets for each tendon case.
    pub fn jobs(setup: &StudySetup, points: usize) -> Result<SweepJobs, SimError> {
        let b = Self::bound();
        let offsets = grid_1d(&b, super::sweep_points(points)?);
        let problems = Self::cases(setup)
            .iter()
            .map(|(_, k)| setup.problem(*k, vec![var(Parameter::HipOffset, JointGroup::All, b)]))
            .collect::<Result<Vec<_>, _>>()?;
        let jobs = (0..problems.len())
            .flat_map(|c| offsets.iter().map(move |&o| (c, vec![o])))
            .collect();
        Ok(SweepJobs { problems, jobs })
    }

    /// The study from the evaluations of [`TimingStudy::jobs`].
    pub fn analyze(setup: &StudySetup, jobs: &SweepJobs, evals: Vec<Evaluation>) -> TimingStudy {
        let n = jobs.jobs.len() / jobs.problems.len().max(1);
        let offsets: Vec<f64> = jobs.jobs[..n].iter().map(|(_, x)| x[0]).collect();
        let cases = Self::cases(setup)
            .into_iter()
            .enumerate()
            .map(|(c, (label, k))| {
                let evals = evals[c * n..(c + 1) * n].to_vec();
                let series: Vec<(f64, f64)> = offsets
                    .iter()
                    .zip(&evals)
                    .map(|(&o, e)| (o * 1e3, setup.height(e)))
                    .collect();
                let best = super::highest(series.iter().copied());
                let window = best.and_then(|(_, hb)| {
                    let inside: Vec<f64> = series.iter().filter(|s| s.1 >= 0.98 * hb).map(|s| s.0).collect();
                    Some((*inside.first()?, *inside.last()?))
                });
                TimingCase {
                    label,
                    tendon_stiffness: k,
                    series,
                    evals,
                    best,
                    window,
                }
            })
            .collect();
        TimingStudy { offsets, cases }
    }

    /// The findings of Figs. 6.10 and 6.14.
    pub fn findings(&self) -> Vec<Finding> {
        let (stiff, own) = (&self.cases[0], &self.cases[1]);
        let window = |c: &TimingCase| match c.window {
            Some((a, b)) => format!("{a:+.0} to {b:+.0} ms"),
            None => "none".into(),
        };
        let best_offset = stiff.best.map(|b| b.0);
        vec![
            Finding {
                study: "timing",
                finding: "best hip activation offset with stiff tendons",
                thesis: "+5 ms (knees 5 ms before hips), within 2 % from −5 to +15 ms (Fig. 6.10)".into(),
                ours: format!("{} ms, within 2 % {}", fmt_opt(best_offset, 0), window(stiff)),
                value: best_offset,
                agrees: best_offset.is_some_and(|b| (-15.0..=25.0).contains(&b)),
            },
            Finding {
                study: "timing",
                finding: "with the robot's own tendons the 2 % window is broader",
                thesis: "similar, with a broader window (Fig. 6.14)".into(),
                ours: format!("{} against {} with stiff tendons", window(own), window(stiff)),
                value: Some(own.window_width()),
                agrees: own.window_width() > stiff.window_width(),
            },
        ]
    }
}
