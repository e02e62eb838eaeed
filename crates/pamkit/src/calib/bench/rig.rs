//! The virtual 2-DOF arm rig (thesis §3.2, Fig. 3.9): four sensorized muscles on the arm,
//! their pressure loops, quasi-static mechanics, and the recorded channels (optical
//! voltages, encoders, Nano17). Advanced in steps of 1/[`SAMPLE_HZ`]. Virtual bench.

use super::SAMPLE_HZ;
use super::acquisition;
use super::commands::pressures_for_pose;
use super::equilibrium::joint_equilibrium;
use super::muscle::{BenchMuscle, P_GAUGE_FULL};
use super::noise::{Noise, gaussian};
use super::pressure_loop::PressureLoop;
use super::sensor::{SensorPair, SensorState};
use crate::calib::arm::Arm2Dof;
use rand_chacha::ChaCha8Rng;

/// How the end effector moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mechanics {
    /// No contact: each joint settles at its torque balance.
    Free,
    /// The end effector is held by an obstacle at these joint angles (rad).
    Fixed([f64; 2]),
}

/// The true state after one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Truth {
    /// Muscle gauge pressures [m1..m4], Pa.
    pub p_gauge: [f64; 4],
    /// Joint angles, rad.
    pub q: [f64; 2],
    /// Muscle contractions [m1..m4], m: the cable path's, or the free contraction when slack.
    pub contraction: [f64; 4],
    /// Muscle tensions [m1..m4], N.
    pub tension: [f64; 4],
    /// Muscle torques at the joints (thesis Eq. 3.1), N·m.
    pub tau: [f64; 2],
    /// Force the end effector exerts on the obstacle (thesis Eq. 3.2), N; `None` without contact.
    pub f_ee: Option<[f64; 2]>,
    /// Noise-free optical voltages [muscle][length, pressure], V.
    pub clean_v: [[f64; 2]; 4],
}

/// One recorded sample of the arm's channels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reading {
    /// Optical voltages [muscle][length, pressure], V.
    pub optical_v: [[f64; 2]; 4],
    /// Encoder angles, rad.
    pub encoder: [f64; 2],
    /// Nano17 force (base frame), N; exactly zero without contact.
    pub force: [f64; 2],
}

/// The rig and its memory (pressure loops, sensor hysteresis, pose, baseline drifts).
#[derive(Debug, Clone)]
pub struct Rig {
    /// The arm.
    pub arm: Arm2Dof,
    /// True muscles m1..m4 as on the current trial.
    pub muscles: [BenchMuscle; 4],
    /// The muscles' long-run truth, which each trial varies about.
    pub base_muscles: [BenchMuscle; 4],
    /// Their sensors.
    pub sensors: [SensorPair; 4],
    noise: Noise,
    states: [SensorState; 4],
    loops: [PressureLoop; 4],
    q: [f64; 2],
    campaign_offset: [[f64; 2]; 4],
    trial_offset: [[f64; 2]; 4],
    wander: [[f64; 2]; 4],
}

/// Unlogged initialisation before each trial (thesis §3.2 "Arm initialization"): ramp to
/// full pressure, hold, vent, rest, ramp to the nominal commands, settle 5 s; durations in s
/// (chosen except the 5-s settle).
const INIT_PHASES_S: [f64; 6] = [2.0, 1.0, 2.0, 1.0, 1.0, 5.0];

impl Rig {
    /// Virtual bench: the thesis arm with muscles m1–m4, rested and vented, with each
    /// optical channel's campaign baseline drift drawn from `rng`.
    pub fn new(noise: &Noise, rng: &mut ChaCha8Rng) -> Self {
        let sensors = SensorPair::four();
        let arm = Arm2Dof::thesis();
        let mut campaign_offset = [[0.0; 2]; 4];
        for o in campaign_offset.iter_mut().flatten() {
            *o = gaussian(rng, noise.campaign_drift_v);
        }
        Self {
            q: arm.nominal_angles,
            arm,
            muscles: BenchMuscle::four(),
            base_muscles: BenchMuscle::four(),
            states: sensors.map(|s| SensorState::rested(&s.pressure)),
            sensors,
            noise: noise.clone(),
            loops: [PressureLoop::vented(noise.pressure_ripple_pa); 4],
            campaign_offset,
            trial_offset: [[0.0; 2]; 4],
            wander: [[0.0; 2]; 4],
        }
    }

    /// Virtual bench: start a trial: draw its baseline drift and run the thesis' initialisation
    /// (full inflation and venting, then the nominal pose held 5 s), unlogged.
    pub fn begin_trial(&mut self, rng: &mut ChaCha8Rng) {
        for o in self.trial_offset.iter_mut().flatten() {
            *o = gaussian(rng, self.noise.trial_drift_v);
        }
        for m in 0..4 {
            self.muscles[m] = self.base_muscles[m].repeat(&self.noise, rng);
        }
        self.wander = [[0.0; 2]; 4];
        let nominal = pressures_for_pose(&self.arm, self.arm.nominal_angles);
        let full = [P_GAUGE_FULL; 4];
        let zero = [0.0; 4];
        let legs: [([f64; 4], [f64; 4]); 6] = [
            (zero, full),
            (full, full),
            (full, zero),
            (zero, zero),
            (zero, nominal),
            (nominal, nominal),
        ];
        for ((from, to), duration) in legs.iter().zip(INIT_PHASES_S) {
            let n = (duration * SAMPLE_HZ).round() as usize;
            for k in 1..=n {
                let s = k as f64 / n as f64;
                let sp = std::array::from_fn(|m| from[m] + (to[m] - from[m]) * s);
                self.step(sp, Mechanics::Free, rng);
            }
        }
    }

    /// Virtual bench: advance one sample with pressure setpoints `setpoints` (Pa gauge).
    pub fn step(&mut self, setpoints: [f64; 4], mechanics: Mechanics, rng: &mut ChaCha8Rng) -> Truth {
        let dt = 1.0 / SAMPLE_HZ;
        let p_gauge: [f64; 4] = std::array::from_fn(|m| self.loops[m].step(setpoints[m], dt, rng));
        let inflated = std::array::from_fn::<_, 4, _>(|m| self.muscles[m].inflated(p_gauge[m]));
        self.q = match mechanics {
            Mechanics::Free => std::array::from_fn(|j| {
                joint_equilibrium(&self.arm, j, [&inflated[2 * j], &inflated[2 * j + 1]], 0.0, self.q[j])
            }),
            Mechanics::Fixed(q) => q,
        };
        let mut contraction = [0.0; 4];
        let mut tension = [0.0; 4];
        let mut tau = [0.0; 2];
        for j in 0..2 {
            let r = self.arm.pulley_radius[j];
            let d = r * (self.q[j] - self.arm.nominal_angles[j]);
            let c = [self.arm.nominal_contraction + d, self.arm.nominal_contraction - d];
            for side in 0..2 {
                let m = 2 * j + side;
                // A slack muscle (its cable path asks for more than its free contraction)
                // sits at its free contraction, no longer tied to the joint (thesis §3.3.2).
                contraction[m] = if c[side] > inflated[m].free_contraction {
                    inflated[m].free_contraction.max(0.0)
                } else {
                    c[side]
                };
                tension[m] = inflated[m].force(c[side]);
            }
            tau[j] = Arm2Dof::joint_torque(tension[2 * j], tension[2 * j + 1], r);
        }
        let f_ee = match mechanics {
            Mechanics::Free => None,
            Mechanics::Fixed(_) => self.arm.end_effector_force(self.q, tau).ok(),
        };
        let clean_v = std::array::from_fn(|m| self.states[m].step(&self.sensors[m], contraction[m], p_gauge[m]));
        let wander_step = self.noise.wander_v_per_sqrt_s * dt.sqrt();
        for w in self.wander.iter_mut().flatten() {
            *w += gaussian(rng, wander_step);
        }
        Truth {
            p_gauge,
            q: self.q,
            contraction,
            tension,
            tau,
            f_ee,
            clean_v,
        }
    }

    /// Virtual bench: what the channels record for the state `truth`.
    pub fn read(&self, truth: &Truth, rng: &mut ChaCha8Rng) -> Reading {
        let mut optical_v = [[0.0; 2]; 4];
        for m in 0..4 {
            for ch in 0..2 {
                let offset = self.campaign_offset[m][ch] + self.trial_offset[m][ch] + self.wander[m][ch];
                optical_v[m][ch] = acquisition::sample(truth.clean_v[m][ch], offset, ch, &self.noise, rng);
            }
        }
        let quantum = self.noise.encoder_quantum_rad;
        let encoder = truth.q.map(|q| {
            if quantum > 0.0 {
                (q / quantum).round() * quantum
            } else {
                q
            }
        });
        let force = match truth.f_ee {
            Some(f) => f.map(|x| x + gaussian(rng, self.noise.ft_sensor_n)),
            None => [0.0; 2],
        };
        Reading {
            optical_v,
            encoder,
            force,
        }
    }

    /// The current joint angles, rad.
    pub fn q(&self) -> [f64; 2] {
        self.q
    }
}
