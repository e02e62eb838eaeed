//! Trajectory experiment (thesis §3.2.1, Table 3.2): open-loop elliptical end-effector
//! trajectories at 4, 8 and 16 cm/s, 10 trials each.

use super::arm_log::ArmLog;
use super::arm_trial::{Step, hold, run_trials, smoothstep};
use super::commands::pressures_for_point;
use super::noise::Noise;
use super::rig::{Reading, Truth};
use super::{BASELINE_WINDOW_S, Dataset, SAMPLE_HZ};
use crate::calib::arm::Arm2Dof;
use rand_chacha::ChaCha8Rng;

/// Trials per speed (thesis §3.2.1).
pub const ELLIPSE_TRIALS: usize = 10;
/// End-effector speeds, m/s (thesis §3.2.1).
pub const ELLIPSE_SPEEDS: [f64; 3] = [0.04, 0.08, 0.16];
/// Laps per trial at each speed (chosen: 24, 12 and 9 s of motion).
pub const ELLIPSE_LAPS: [usize; 3] = [2, 2, 3];
/// Ellipse centre, m (chosen: the middle of the workspace band, 5 cm inside the nominal
/// end-effector position).
pub const ELLIPSE_CENTER: [f64; 2] = [0.46, -0.05];
/// Semi-axes along x and y, m (chosen: joint 1 sweeps about 28°, joint 2 about 41°, inside
/// the ±45° range, like the thesis' dynamic test, §3.2.2).
pub const ELLIPSE_SEMI_AXES: [f64; 2] = [0.05, 0.10];
/// Move from the nominal pose to the ellipse's start point, s (chosen).
pub const ELLIPSE_APPROACH_S: f64 = 2.0;

/// Virtual bench: the point on the ellipse at angle `theta` (rad), m.
pub fn ellipse_point(theta: f64) -> [f64; 2] {
    [
        ELLIPSE_CENTER[0] + ELLIPSE_SEMI_AXES[0] * theta.cos(),
        ELLIPSE_CENTER[1] + ELLIPSE_SEMI_AXES[1] * theta.sin(),
    ]
}

/// Arc length along the ellipse from angle 0, tabulated at `n + 1` evenly spaced angles
/// over one lap (midpoint rule), m.
fn arc_table(n: usize) -> Vec<f64> {
    let [a, b] = ELLIPSE_SEMI_AXES;
    let mut s = vec![0.0];
    let h = std::f64::consts::TAU / n as f64;
    for k in 0..n {
        let t = (k as f64 + 0.5) * h;
        let speed = (a * a * t.sin().powi(2) + b * b * t.cos().powi(2)).sqrt();
        s.push(s[k] + speed * h);
    }
    s
}

/// Virtual bench: the ellipse's perimeter, m.
pub fn ellipse_perimeter() -> f64 {
    *arc_table(20_000).last().unwrap_or(&0.0)
}

/// Virtual bench: one trial at `speed` (m/s) for `laps` laps: the nominal window, a
/// smoothstep approach to the start point, then constant-speed laps counter-clockwise.
pub fn ellipse_trial(arm: &Arm2Dof, speed: f64, laps: usize) -> Vec<Step> {
    let nominal_x = arm.end_effector(arm.nominal_angles);
    let command = |x: [f64; 2]| pressures_for_point(arm, x).unwrap_or([0.0; 4]);
    let nominal = command(nominal_x);
    let mut steps = hold(nominal, BASELINE_WINDOW_S, false, 0);
    let start = ellipse_point(0.0);
    let n_approach = (ELLIPSE_APPROACH_S * SAMPLE_HZ).round() as usize;
    for k in 1..=n_approach {
        let s = smoothstep(k as f64 / n_approach as f64);
        let x = [
            nominal_x[0] + (start[0] - nominal_x[0]) * s,
            nominal_x[1] + (start[1] - nominal_x[1]) * s,
        ];
        steps.push(Step {
            setpoints: command(x),
            contact: false,
            point: 0,
            logged: true,
        });
    }
    let n_table = 20_000;
    let table = arc_table(n_table);
    let perimeter = table[n_table];
    let n = (laps as f64 * perimeter / speed * SAMPLE_HZ).round() as usize;
    for k in 1..=n {
        let s = (speed * k as f64 / SAMPLE_HZ) % perimeter;
        let i = table.partition_point(|&x| x <= s).clamp(1, n_table);
        let frac = (s - table[i - 1]) / (table[i] - table[i - 1]);
        let theta = (i as f64 - 1.0 + frac) * std::f64::consts::TAU / n_table as f64;
        steps.push(Step {
            setpoints: command(ellipse_point(theta)),
            contact: false,
            point: 0,
            logged: true,
        });
    }
    steps
}

/// The three trajectory speeds of thesis §3.2.1.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EllipseSpeed {
    /// 4 cm/s.
    Slow,
    /// 8 cm/s.
    Medium,
    /// 16 cm/s.
    Fast,
}

impl EllipseSpeed {
    /// All three, slowest first.
    pub const ALL: [EllipseSpeed; 3] = [EllipseSpeed::Slow, EllipseSpeed::Medium, EllipseSpeed::Fast];

    fn index(self) -> usize {
        match self {
            EllipseSpeed::Slow => 0,
            EllipseSpeed::Medium => 1,
            EllipseSpeed::Fast => 2,
        }
    }

    /// End-effector speed, m/s.
    pub fn speed(self) -> f64 {
        ELLIPSE_SPEEDS[self.index()]
    }

    /// Laps per trial.
    pub fn laps(self) -> usize {
        ELLIPSE_LAPS[self.index()]
    }

    /// Dataset stem, e.g. `arm_ellipse_4cms`.
    pub fn stem(self) -> String {
        format!("arm_ellipse_{}cms", (self.speed() * 100.0).round())
    }
}

pub(crate) fn run(
    speed: EllipseSpeed,
    noise: &Noise,
    rng: &mut ChaCha8Rng,
    observe: &mut dyn FnMut(&Truth, &Reading),
) -> ArmLog {
    let trial = ellipse_trial(&Arm2Dof::thesis(), speed.speed(), speed.laps());
    run_trials(noise, rng, &vec![trial; ELLIPSE_TRIALS], false, observe)
}

/// Virtual bench: the `arm_ellipse_{4,8,16}cms` dataset.
pub fn arm_ellipse(speed: EllipseSpeed, noise: &Noise, rng: &mut ChaCha8Rng) -> Dataset {
    run(speed, noise, rng, &mut |_, _| {}).into_dataset(
        &speed.stem(),
        format!(
            "Virtual 2-DOF arm (thesis §3.2.1 trajectory experiment): {ELLIPSE_TRIALS} trials at {} cm/s; each \
             starts with a {BASELINE_WINDOW_S}-s window at the nominal pose, then a {ELLIPSE_APPROACH_S}-s approach \
             and {} counter-clockwise laps of the ellipse centred at ({}, {}) m with semi-axes {} m (x) and {} m (y), \
             perimeter {:.4} m, commanded open loop (nominal-model pressures for 7.5 N). 100 Hz; encoders are ground \
             truth; fx/fy zero (no contact).",
            speed.speed() * 100.0,
            speed.laps(),
            ELLIPSE_CENTER[0],
            ELLIPSE_CENTER[1],
            ELLIPSE_SEMI_AXES[0],
            ELLIPSE_SEMI_AXES[1],
            ellipse_perimeter(),
        ),
        noise.logger_decimals,
    )
}
