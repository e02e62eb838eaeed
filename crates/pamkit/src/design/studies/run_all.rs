//! Every ch. 6 study on one set-up, end to end, for reports that need all the findings
//! (the fidelity ledger and its ablation).

use super::cam::CamStudy;
use super::combined::CombinedStudy;
use super::finding::Finding;
use super::knee::knee_exo_findings;
use super::muscle_length::{MUSCLE_LENGTH_SCALES, MuscleLengthStudy};
use super::pulley::PulleyStudy;
use super::stiffness::StiffnessStudy;
use super::swarm::run_swarm;
use super::timing::TimingStudy;
use crate::design::knee_exo::{KNEE_EXO_DEFAULT_PRESSURE, knee_exo_study_with};
use crate::design::pso::PsoSettings;
use crate::design::thesis_setup::StudySetup;

/// How large each study runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StudyScale {
    /// Grid points per axis of the sweeps (stiffness, timing, pulley).
    pub points: usize,
    /// Particles and iterations of the cam and combined swarms (thesis: 5000 × 50).
    pub swarm: (usize, usize),
    /// Particles and iterations of each muscle length's cam swarm.
    pub length_swarm: (usize, usize),
    /// Seed of every swarm.
    pub seed: u64,
}

impl StudyScale {
    /// The CLI's defaults: 21 points, the thesis' 5000 × 50 swarms, 1000 × 20 per length.
    pub fn thesis() -> Self {
        Self {
            points: 21,
            swarm: (5000, 50),
            length_swarm: (1000, 20),
            seed: 1,
        }
    }

    /// A quick pass for ablations: 11 points, 500 × 20 swarms, 300 × 15 per length.
    pub fn quick() -> Self {
        Self {
            points: 11,
            swarm: (500, 20),
            length_swarm: (300, 15),
            seed: 1,
        }
    }

    /// Simulations one pass of [`run_all_studies`] runs.
    pub fn jumps(&self) -> usize {
        let n = self.points.max(2);
        let swarms =
            2 * self.swarm.0 * self.swarm.1 + MUSCLE_LENGTH_SCALES.len() * self.length_swarm.0 * self.length_swarm.1;
        n * n
            + 2 * n
            + n
            + super::cam::CAM_REFERENCE_PULLEYS
            + MUSCLE_LENGTH_SCALES.len() * super::muscle_length::MUSCLE_LENGTH_PULLEYS
            + swarms
    }
}

/// Why the studies could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StudyError {
    /// The study jump could not be prepared.
    #[error(transparent)]
    Sim(#[from] crate::sim::SimError),
    /// A swarm setting was invalid.
    #[error(transparent)]
    Pso(#[from] crate::design::pso::PsoError),
    /// The knee exoskeleton could not be built.
    #[error(transparent)]
    Transmission(#[from] crate::transmission::TransmissionError),
}

/// Run every study on `setup` at `scale` and return all findings (stiffness, timing, pulley,
/// cam, muscle length, combined, knee exoskeleton), calling `progress(jumps done)` as it goes.
pub fn run_all_studies(
    setup: &StudySetup,
    scale: &StudyScale,
    progress: &mut dyn FnMut(usize),
) -> Result<Vec<Finding>, StudyError> {
    let mut done = 0;
    let mut findings = Vec::new();
    let sweep = |jobs: &super::SweepJobs, done: &mut usize, progress: &mut dyn FnMut(usize)| {
        let start = *done;
        let evals = jobs.evaluate(&mut |k| progress(start + k));
        *done += jobs.jobs.len();
        evals
    };
    let j = StiffnessStudy::jobs(setup, scale.points)?;
    let e = sweep(&j, &mut done, progress);
    findings.extend(StiffnessStudy::analyze(setup, &j, e).findings());
    let j = TimingStudy::jobs(setup, scale.points)?;
    let e = sweep(&j, &mut done, progress);
    findings.extend(TimingStudy::analyze(setup, &j, e).findings());
    let j = PulleyStudy::jobs(setup, scale.points)?;
    let e = sweep(&j, &mut done, progress);
    findings.extend(PulleyStudy::analyze(setup, &j, e).findings());
    let settings = |(particles, iterations): (usize, usize)| PsoSettings {
        particles,
        iterations,
        seed: scale.seed,
        ..PsoSettings::default()
    };
    let swarm =
        |p: &crate::design::DesignProblem, s: PsoSettings, done: &mut usize, progress: &mut dyn FnMut(usize)| {
            let start = *done;
            let out = run_swarm(p, &s, None, |st| {
                progress(start + st.evaluations);
                true
            });
            *done += s.particles * s.iterations;
            out
        };
    let cams = swarm(&CamStudy::problem(setup)?, settings(scale.swarm), &mut done, progress)?;
    let j = CamStudy::pulley_jobs(setup)?;
    let e = sweep(&j, &mut done, progress);
    findings.extend(CamStudy::analyze(setup, cams, &j, &e).findings());
    let mut rows = Vec::new();
    for &s in &MUSCLE_LENGTH_SCALES {
        let p = MuscleLengthStudy::problems(setup, s)?;
        let e = sweep(&p.pulleys, &mut done, progress);
        let c = swarm(&p.cams, settings(scale.length_swarm), &mut done, progress)?;
        rows.push(MuscleLengthStudy::row(setup, &p, &e, &c));
    }
    findings.extend(MuscleLengthStudy { rows }.findings());
    let c = swarm(
        &CombinedStudy::problem(setup)?,
        settings(scale.swarm),
        &mut done,
        progress,
    )?;
    findings.extend(CombinedStudy::analyze(setup, c).findings());
    let muscle = setup
        .robot
        .actuation
        .actuators
        .first()
        .map(|a| a.muscle.clone())
        .unwrap_or_else(crate::muscle::Muscle::mesh_reference);
    findings.extend(knee_exo_findings(&knee_exo_study_with(
        KNEE_EXO_DEFAULT_PRESSURE,
        &muscle,
    )?));
    Ok(findings)
}
