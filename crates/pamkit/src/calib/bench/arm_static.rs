//! Static position experiment (thesis §3.2.1): 16 end-effector points across the workspace,
//! 10 trials, each point commanded open loop, given 5 s to settle, then held. As for the
//! nominal window (thesis §3.2 "Arm initialization": settle 5 s, then record 5 s), only the
//! holds are logged; `time_s` keeps the true trial time, so it jumps over each settle.

use super::arm_log::ArmLog;
use super::arm_trial::{Step, hold, run_trials};
use super::commands::pressures_for_pose;
use super::noise::Noise;
use super::rig::{Reading, Truth};
use super::{BASELINE_WINDOW_S, Dataset};
use crate::calib::arm::Arm2Dof;
use rand_chacha::ChaCha8Rng;

/// Trials (thesis §3.2.1).
pub const STATIC_TRIALS: usize = 10;
/// Settling time per point, s (thesis §3.2.1).
pub const STATIC_SETTLE_S: f64 = 5.0;
/// Logged hold after settling, s (chosen: the measurement window; the arm is static by then).
pub const STATIC_HOLD_S: f64 = 2.0;
/// Joint offsets from nominal of the 4 × 4 grid of points, deg (chosen: the centres of four
/// equal bins across the ±45° range, so the points spread over the workspace).
pub const STATIC_GRID_DEG: [f64; 4] = [-33.75, -11.25, 11.25, 33.75];

/// Virtual bench: the 16 target joint poses (rad), in visiting order (a serpentine over the
/// grid so consecutive points are neighbours).
pub fn static_targets(arm: &Arm2Dof) -> Vec<[f64; 2]> {
    let mut out = Vec::new();
    for (i, a) in STATIC_GRID_DEG.iter().enumerate() {
        for k in 0..4 {
            let b = STATIC_GRID_DEG[if i % 2 == 0 { k } else { 3 - k }];
            out.push([
                arm.nominal_angles[0] + a.to_radians(),
                arm.nominal_angles[1] + b.to_radians(),
            ]);
        }
    }
    out
}

/// Virtual bench: one trial's script: the nominal window (point 0), then each point's
/// setpoints held for the settle (unlogged) and the hold (logged, points 1–16).
pub fn static_trial(arm: &Arm2Dof) -> Vec<Step> {
    let mut steps = hold(pressures_for_pose(arm, arm.nominal_angles), BASELINE_WINDOW_S, false, 0);
    for (i, q) in static_targets(arm).iter().enumerate() {
        let p = pressures_for_pose(arm, *q);
        let settle = hold(p, STATIC_SETTLE_S, false, i + 1);
        steps.extend(settle.into_iter().map(|s| Step { logged: false, ..s }));
        steps.extend(hold(p, STATIC_HOLD_S, false, i + 1));
    }
    steps
}

pub(crate) fn run(noise: &Noise, rng: &mut ChaCha8Rng, observe: &mut dyn FnMut(&Truth, &Reading)) -> ArmLog {
    let trial = static_trial(&Arm2Dof::thesis());
    run_trials(noise, rng, &vec![trial; STATIC_TRIALS], true, observe)
}

/// Virtual bench: the `arm_static_points` dataset.
pub fn arm_static_points(noise: &Noise, rng: &mut ChaCha8Rng) -> Dataset {
    run(noise, rng, &mut |_, _| {}).into_dataset(
        "arm_static_points",
        format!(
            "Virtual 2-DOF arm (thesis §3.2.1 static position experiment): {STATIC_TRIALS} trials; each starts with a \
             {BASELINE_WINDOW_S}-s window at the nominal pose (point 0), then 16 joint-grid points (offsets \
             {STATIC_GRID_DEG:?} deg per joint) commanded open loop (nominal-model pressures for 7.5 N), each \
             {STATIC_SETTLE_S} s settle (not logged; time_s jumps over it) then {STATIC_HOLD_S} s hold (logged). 100 Hz; \
             encoders are ground truth; fx/fy zero (no contact)."
        ),
        noise.logger_decimals,
    )
}
