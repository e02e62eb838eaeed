//! Running metrics of a jump, updated after every accepted step: heights, centre-of-mass
//! rise and power, muscle peaks, pinned-foot drift, and each foot's friction demand and slip.

use super::contact_state::FootMode;
use super::prepare::PreparedJump;
use super::result::{ContactEvent, EndReason, FootReport, IntegratorStats, JumpResult, MusclePeaks, Sample};
use super::run::{Run, SimWorkspace};
use crate::description::scenario::LOADED_FRACTION;
use crate::model::RobotWorkspace;
use crate::multibody::{center_of_mass, com_acceleration, com_velocity, forward_acceleration, forward_kinematics};
use nalgebra::Vector3;

/// Metrics so far (reusing the previous result's vectors, so a run allocates nothing).
pub(super) struct Metrics {
    com0: f64,
    max_com: f64,
    max_root: f64,
    peak_power: f64,
    max_drift: f64,
    fall_height: f64,
    air0: f64,
    peaks: Vec<MusclePeaks>,
    feet: Vec<FootReport>,
    /// Each contact's position and normal force at the end of the previous step.
    last_position: [Vector3<f64>; 32],
    last_normal: [f64; 32],
}

impl Metrics {
    /// Metrics at the start state (after the start modes settled).
    pub fn start(run: &Run, job: &PreparedJump, sw: &mut SimWorkspace, out: &mut JumpResult) -> Self {
        let model = &run.robot.model;
        let mut peaks = std::mem::take(&mut out.peaks);
        peaks.clear();
        peaks.resize(run.layout.na, MusclePeaks::default());
        let mut feet = std::mem::take(&mut out.feet);
        feet.clear();
        feet.resize(model.contacts.len(), FootReport::default());
        forward_kinematics(model, &mut sw.rw.ws, &sw.rw.config);
        let com0 = center_of_mass(model, &sw.rw.ws).z;
        let mut last_position = [Vector3::zeros(); 32];
        let mut last_normal = [0.0; 32];
        for c in 0..model.contacts.len().min(32) {
            last_position[c] = sw.rw.contact_position[c];
            last_normal[c] = sw.rw.contact_force[c].z;
        }
        Self {
            com0,
            max_com: com0,
            max_root: sw.y[2],
            peak_power: f64::NEG_INFINITY,
            max_drift: 0.0,
            // The root has fallen when it drops below 10 % of the standing height, or below
            // half its start height for a start that low (the thesis' ch. 6 crouch starts at 7 cm).
            fall_height: (0.1 * run.robot.standing_height).min(0.5 * job.y0[2]),
            air0: air(run, &sw.y),
            peaks,
            feet,
            last_position,
            last_normal,
        }
    }

    /// After an accepted step of `hs` ending at `t` (state `sw.y`, by-products in `sw.rw`, the
    /// contact modes those of the step).
    pub fn after_step(&mut self, run: &Run, sw: &mut SimWorkspace, hs: f64, t: f64, stats: &mut IntegratorStats) {
        stats.steps += 1;
        stats.min_step = stats.min_step.min(hs);
        stats.max_step = stats.max_step.max(hs);
        for c in 0..sw.armed.len() {
            if !sw.modes.on_ground(c) && sw.rw.contact_height[c] > TOUCHDOWN_CLEARANCE {
                sw.armed[c] = true;
            }
        }
        self.feet_after_step(run, sw, hs, t);
        update_peaks(&sw.rw, run.robot.actuation.gas.atmosphere, &mut self.peaks);
        self.max_root = self.max_root.max(sw.y[2]);
        let model = &run.robot.model;
        let rw = &mut sw.rw;
        forward_kinematics(model, &mut rw.ws, &rw.config);
        self.max_com = self.max_com.max(center_of_mass(model, &rw.ws).z);
        // Centre-of-mass power from the last evaluation's accelerations (at this state).
        let qdd = &sw.f0[run.layout.v()..run.layout.v() + run.layout.nv];
        forward_acceleration(model, &mut rw.ws, &rw.config, &rw.v, qdd);
        let power = model.total_mass() * com_acceleration(model, &rw.ws).dot(&com_velocity(model, &rw.ws));
        self.peak_power = self.peak_power.max(power);
    }

    /// Drift of stuck feet, friction demand of loaded stuck feet, slip of sliding feet.
    fn feet_after_step(&mut self, run: &Run, sw: &SimWorkspace, hs: f64, t: f64) {
        let loaded = LOADED_FRACTION * run.weight;
        for (c, foot) in self.feet.iter_mut().enumerate() {
            let f = sw.rw.contact_force[c];
            let p = sw.rw.contact_position[c];
            match sw.modes.mode(c) {
                FootMode::Stuck => {
                    self.max_drift = self.max_drift.max((p - sw.anchor[c]).norm());
                    let ratio = f.x.hypot(f.y) / f.z;
                    if f.z > loaded && ratio > foot.friction_demand {
                        foot.friction_demand = ratio;
                        foot.friction_demand_time = t;
                    }
                }
                FootMode::Sliding { .. } => {
                    let d = p - self.last_position[c];
                    foot.slip_distance += d.x.hypot(d.y);
                    foot.slip_time += hs;
                    foot.loaded_slip_time += hs * loaded_fraction(self.last_normal[c], f.z, loaded);
                }
                FootMode::Airborne => {}
            }
            self.last_position[c] = p;
            self.last_normal[c] = f.z;
        }
    }

    /// After a mode switch at the current state: the forces the next step starts from.
    pub fn after_switch(&mut self, sw: &SimWorkspace) {
        for (c, f) in sw.rw.contact_force.iter().enumerate().take(32) {
            self.last_normal[c] = f.z;
        }
    }

    /// Whether the root has fallen.
    pub fn fallen(&self, sw: &SimWorkspace) -> bool {
        sw.y[2] < self.fall_height
    }

    /// Write the result.
    #[allow(clippy::too_many_arguments)]
    pub fn finish(
        self,
        run: &Run,
        job: &PreparedJump,
        sw: &SimWorkspace,
        out: &mut JumpResult,
        (end, end_time, apex_time): (EndReason, f64, Option<f64>),
        events: Vec<ContactEvent>,
        samples: Vec<Sample>,
        stats: IntegratorStats,
    ) {
        let tank = run.layout.tank();
        *out = JumpResult {
            end,
            end_time,
            events,
            apex_time,
            max_root_height: self.max_root,
            jump_height: self.max_root - run.robot.standing_height,
            com_rise: self.max_com - self.com0,
            peak_com_power: self.peak_power,
            peaks: self.peaks,
            air_used: job.y0[tank] - sw.y[tank],
            air_mass: (self.air0, air(run, &sw.y)),
            feet: self.feet,
            stats,
            max_contact_drift: self.max_drift,
            samples,
        };
    }
}

/// Fraction of a step over which a normal force going linearly from `a` to `b` exceeds `level`.
fn loaded_fraction(a: f64, b: f64, level: f64) -> f64 {
    match (a > level, b > level) {
        (true, true) => 1.0,
        (false, false) => 0.0,
        (true, false) => (a - level) / (a - b),
        (false, true) => (b - level) / (b - a),
    }
}

/// Height a lifted foot must clear before a touchdown can be detected, m (stops a foot that
/// leaves the ground with zero speed from "touching down" again on round-off).
const TOUCHDOWN_CLEARANCE: f64 = 1e-3;

/// Air mass of the muscles, the tank and the vented air, kg (conserved).
fn air(run: &Run, y: &[f64]) -> f64 {
    y[run.layout.muscles()..=run.layout.vented()].iter().sum()
}

fn update_peaks(rw: &RobotWorkspace, atmosphere: f64, peaks: &mut [MusclePeaks]) {
    for (p, a) in peaks.iter_mut().zip(&rw.actuators) {
        p.pressure_gauge = p.pressure_gauge.max(a.balance.pressure - atmosphere);
        p.force = p.force.max(a.balance.force);
        p.torque = p.torque.max(a.joint_torque.abs());
        p.contraction = p.contraction.max(a.balance.contraction);
    }
}
