//! Running a scripted arm trial through the rig: each trial is a list of per-sample steps
//! (pressure setpoints, contact, static-point index) played after the unlogged initialisation.

use super::SAMPLE_HZ;
use super::arm_log::ArmLog;
use super::noise::Noise;
use super::rig::{Mechanics, Reading, Rig, Truth};
use rand_chacha::ChaCha8Rng;

/// One scripted sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// Pressure setpoints [m1..m4], Pa gauge.
    pub setpoints: [f64; 4],
    /// Whether the end effector is held by the obstacle: fixed at the pose where contact
    /// began (the obstacle is placed where the arm landed).
    pub contact: bool,
    /// Static-point index (0 in the nominal window).
    pub point: usize,
    /// Whether the sample is written to the log (the rig runs either way).
    pub logged: bool,
}

/// Linear interpolation between setpoint sets, `s` in [0, 1].
pub(crate) fn lerp4(a: [f64; 4], b: [f64; 4], s: f64) -> [f64; 4] {
    std::array::from_fn(|m| a[m] + (b[m] - a[m]) * s)
}

/// Smoothstep 3s² − 2s³ on [0, 1] (zero slope at both ends).
pub(crate) fn smoothstep(s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    s * s * (3.0 - 2.0 * s)
}

/// Logged samples holding `setpoints` for `duration_s`.
pub(crate) fn hold(setpoints: [f64; 4], duration_s: f64, contact: bool, point: usize) -> Vec<Step> {
    let n = (duration_s * SAMPLE_HZ).round() as usize;
    vec![
        Step {
            setpoints,
            contact,
            point,
            logged: true,
        };
        n
    ]
}

/// Play `trials` on a fresh rig (one campaign), logging the logged samples at their trial
/// time; `observe` sees each logged sample's truth and reading.
pub(crate) fn run_trials(
    noise: &Noise,
    rng: &mut ChaCha8Rng,
    trials: &[Vec<Step>],
    with_point: bool,
    observe: &mut dyn FnMut(&Truth, &Reading),
) -> ArmLog {
    let mut rig = Rig::new(noise, rng);
    let mut log = ArmLog::new(with_point);
    for (i, steps) in trials.iter().enumerate() {
        rig.begin_trial(rng);
        let mut held: Option<[f64; 2]> = None;
        for (k, step) in steps.iter().enumerate() {
            held = if step.contact { held.or(Some(rig.q())) } else { None };
            let mechanics = held.map_or(Mechanics::Free, Mechanics::Fixed);
            let truth = rig.step(step.setpoints, mechanics, rng);
            if step.logged {
                let reading = rig.read(&truth, rng);
                log.push(k as f64 / SAMPLE_HZ, i + 1, step.point, &reading);
                observe(&truth, &reading);
            }
        }
    }
    log
}
