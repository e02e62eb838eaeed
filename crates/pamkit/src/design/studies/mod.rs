//! The thesis' ch. 6 design studies as library code: each study's variables and evaluations
//! on a [`StudySetup`](crate::design::thesis_setup::StudySetup), its findings set beside the
//! thesis', and the studies' files: the study file of the general swarm, swarm checkpoints,
//! the part files of sharded runs and the output tables. Front ends (the CLI, the fidelity
//! report, Python) only run the evaluations with their own progress bars and draw the results.

pub mod cam;
pub mod checkpoint;
pub mod combined;
pub mod finding;
pub mod format_error;
pub mod knee;
pub mod muscle_length;
pub mod parts;
pub mod pulley;
pub mod run_all;
pub mod stiffness;
pub mod study_file;
pub mod swarm;
pub mod tables;
pub mod timing;

pub use cam::CamStudy;
pub use checkpoint::{checkpoint_json, load_checkpoint, parse_checkpoint};
pub use combined::CombinedStudy;
pub use finding::Finding;
pub use format_error::FormatError;
pub use knee::knee_exo_findings;
pub use muscle_length::{MuscleLengthRow, MuscleLengthStudy};
pub use parts::{Merged, MergedSwarm, MergedSweep, PartFile, Shard, SwarmPart, SweepPart, merge_parts};
pub use pulley::PulleyStudy;
pub use run_all::{StudyScale, run_all_studies};
pub use stiffness::StiffnessStudy;
pub use study_file::StudyFile;
pub use swarm::{SwarmOutcome, best_of_restarts, run_swarm};
pub use tables::{evaluation_csv, findings_json, history_csv};
pub use timing::TimingStudy;

use super::problem::{DesignProblem, Evaluation};
use super::pso::Bound;
use super::sweep::evaluate_all;
use super::variables::{DesignVariable, JointGroup, Parameter};

/// A sweep's designs: the problems and (problem index, design) jobs to evaluate.
#[derive(Debug, Clone)]
pub struct SweepJobs {
    /// The problems the jobs refer to.
    pub problems: Vec<DesignProblem>,
    /// (index into `problems`, design values).
    pub jobs: Vec<(usize, Vec<f64>)>,
}

impl SweepJobs {
    /// Evaluate every job in parallel, in batches of 64, calling `progress(done)` after each
    /// batch; results in job order (the same for any thread count).
    pub fn evaluate(&self, progress: &mut dyn FnMut(usize)) -> Vec<Evaluation> {
        evaluate_jobs(&self.problems, &self.jobs, progress)
    }
}

/// Evaluate (problem index, design) `jobs` in parallel batches of 64, calling `progress(done)`
/// after each batch.
pub fn evaluate_jobs(
    problems: &[DesignProblem],
    jobs: &[(usize, Vec<f64>)],
    progress: &mut dyn FnMut(usize),
) -> Vec<Evaluation> {
    let mut out = Vec::with_capacity(jobs.len());
    for chunk in jobs.chunks(64) {
        let pts: Vec<Vec<f64>> = chunk
            .iter()
            .map(|(k, x)| {
                let mut v = vec![*k as f64];
                v.extend_from_slice(x);
                v
            })
            .collect();
        out.extend(evaluate_all(
            &pts,
            &|| problems.iter().map(DesignProblem::scratch).collect::<Vec<_>>(),
            &|s, x| {
                let k = x[0] as usize;
                problems[k].evaluate(&mut s[k], &x[1..])
            },
        ));
        progress(out.len());
    }
    out
}

/// A sweep's points per axis, at least 2 (its two ends): fewer is an error naming the count,
/// rather than a silent two-point run.
pub fn sweep_points(points: usize) -> Result<usize, crate::sim::SimError> {
    if points >= 2 {
        Ok(points)
    } else {
        Err(crate::sim::SimError::Scenario(format!(
            "points = {points}: a sweep needs at least 2 points per axis (its two ends)"
        )))
    }
}

/// A design variable.
pub fn var(parameter: Parameter, group: JointGroup, bound: Bound) -> DesignVariable {
    DesignVariable {
        parameter,
        group,
        bound,
    }
}

/// Linear hip and knee cams: r0 ∈ [0, 8] cm, m ∈ [−8, 8] cm/rad (thesis §6.3.2).
pub fn cam_variables() -> Vec<DesignVariable> {
    let r0 = Bound::linear(0.0, 0.08);
    let m = Bound::linear(-0.08, 0.08);
    vec![
        var(Parameter::CamR0, JointGroup::Hips, r0),
        var(Parameter::CamSlope, JointGroup::Hips, m),
        var(Parameter::CamR0, JointGroup::Knees, r0),
        var(Parameter::CamSlope, JointGroup::Knees, m),
    ]
}

/// The best feasible evaluation (by cost) and its index, if any design lifted off.
pub fn best_of(evals: &[Evaluation]) -> Option<usize> {
    (0..evals.len())
        .filter(|&i| evals[i].lifted_off && evals[i].feasible)
        .min_by(|&i, &j| evals[i].cost.total_cmp(&evals[j].cost))
}

/// The highest finite point of a `(x, height)` series (NaN heights, from runs that never lift
/// off or fail, are skipped).
pub(crate) fn highest(points: impl IntoIterator<Item = (f64, f64)>) -> Option<(f64, f64)> {
    points
        .into_iter()
        .filter(|s| s.1.is_finite())
        .max_by(|x, y| x.1.total_cmp(&y.1))
}
