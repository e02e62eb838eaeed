//! Running metrics of a jump, updated after every accepted step: heights, centre-of-mass
//! rise and power, muscle peaks, pinned-foot drift, and each foot's friction demand and slip.

use super::contact_state::FootMode;
use super::prepare::PreparedJump;
use super::result::{ContactEvent, EndReason, Flight, FootReport, IntegratorStats, JumpResult, MusclePeaks, Sample};
use super::run::{Run, SimWorkspace};
use super::step::interpolate;
use crate::description::scenario::{EndCondition, LOADED_FRACTION};
use crate::golden::golden_min;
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
    /// Largest normal force on a foot after a landing, N.
    peak_landing: f64,
    /// Height of the lowest link frame that is not at one of its own contact points, m.
    lowest_link: f64,
    /// The last valve event of any muscle, s (a run that never flies can rest after it).
    last_valve_event: f64,
    /// Since when the robot has been still on its feet, s.
    still_since: Option<f64>,
    /// The flights so far (the last one open while no foot is on the ground).
    flights: Vec<Flight>,
    /// The root's start position in the ground plane, m.
    start_xy: [f64; 2],
}

/// How closely a flight's top is located inside a step, as a fraction of the step.
const THETA_TOLERANCE: f64 = 1e-9;

/// A link frame this close to one of its own contact points is that contact (a foot link), m.
const FRAME_AT_CONTACT: f64 = 0.01;

/// Whether velocity `v` is still by `rule`: a floating root's translation (entries 3–5, its
/// body twist being angular-first) within the rest speed, every other entry (the root's
/// rotation, the joint rates) within the rest rate.
fn still_velocity(v: &[f64], floating: bool, rule: &crate::sim::RestRule) -> bool {
    v.iter().enumerate().all(|(i, x)| {
        let bound = if floating && (3..6).contains(&i) {
            rule.speed
        } else {
            rule.rate
        };
        x.abs() <= bound
    })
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
        let mut flights = std::mem::take(&mut out.flights);
        flights.clear();
        if sw.modes.in_flight() {
            flights.push(Flight {
                liftoff: 0.0,
                apex_time: 0.0,
                apex_height: sw.y[2] - run.robot.standing_height,
                touchdown: None,
                travel: None,
            });
        }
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
            // The root has fallen when it drops below the scenario's fall height, by default
            // 10 % of the standing height, or half its start height for a start that low (the
            // thesis' ch. 6 crouch starts at 7 cm).
            fall_height: run
                .scenario
                .rest
                .fall_height
                .unwrap_or((0.1 * run.robot.standing_height).min(0.5 * job.y0[2])),
            air0: air(run, &sw.y),
            peaks,
            feet,
            last_position,
            last_normal,
            peak_landing: 0.0,
            lowest_link: f64::INFINITY,
            last_valve_event: last_valve_event(run),
            still_since: None,
            flights,
            start_xy: [job.y0[0], job.y0[1]],
        }
    }

    /// After an accepted step of `hs` ending at `t` (state `sw.y`, by-products in `sw.rw`, the
    /// contact modes those of the step).
    pub fn after_step(&mut self, run: &Run, sw: &mut SimWorkspace, hs: f64, t: f64, stats: &mut IntegratorStats) {
        stats.steps += 1;
        stats.min_step = stats.min_step.min(hs);
        stats.max_step = stats.max_step.max(hs);
        for c in 0..sw.armed.len() {
            let h = sw.rw.contact_height[c];
            let coming_back = h > RISEN && sw.rw.contact_vz[c] < 0.0;
            if !sw.modes.on_ground(c) && (h > TOUCHDOWN_CLEARANCE || coming_back) {
                sw.armed[c] = true;
            }
        }
        self.feet_after_step(run, sw, hs, t);
        self.flight_after_step(run, sw, t);
        update_peaks(&sw.rw, run.robot.actuation.gas.atmosphere, &mut self.peaks);
        self.max_root = self.max_root.max(sw.y[2]);
        let model = &run.robot.model;
        let rw = &mut sw.rw;
        forward_kinematics(model, &mut rw.ws, &rw.config);
        self.lowest_link = lowest_link(model, &rw.ws);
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
        let landed = sw.impacts.iter().any(|i| i.after_flight);
        for (c, foot) in self.feet.iter_mut().enumerate() {
            let f = sw.rw.contact_force[c];
            let p = sw.rw.contact_position[c];
            if landed && sw.modes.on_ground(c) {
                self.peak_landing = self.peak_landing.max(f.z);
            }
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

    /// The open flight's highest root point so far, with the state at the step's end `t`.
    fn flight_after_step(&mut self, run: &Run, sw: &SimWorkspace, t: f64) {
        if let Some(f) = self.open_flight() {
            let height = sw.y[2] - run.robot.standing_height;
            if height > f.apex_height {
                (f.apex_time, f.apex_height) = (t, height);
            }
        }
    }

    /// The open flight's highest root point inside the step of `step` s from `t` that the run
    /// keeps up to `until` s, where the root stops rising: a golden-section search of the root
    /// height on the step's dense output (the recorded samples' interpolant).
    pub fn flight_top_in_step(&mut self, run: &Run, sw: &mut SimWorkspace, t: f64, step: f64, until: f64) {
        let Some(f) = self.open_flight() else {
            return;
        };
        // Only a step whose root rate turns from rising to falling holds a top (a step cut
        // short at an event is searched whatever its end rate).
        let kept_whole = until >= step;
        if !sw.modes.in_flight() || sw.f0[2] <= 0.0 || step <= 0.0 || (kept_whole && sw.f_new[2] > 0.0) {
            return;
        }
        let mut y = std::mem::take(&mut sw.y_try);
        let mut depth = |theta: f64| {
            interpolate(run, sw, step, theta, &mut y);
            -y[2]
        };
        let (theta, depth) = golden_min(&mut depth, 0.0, (until / step).clamp(0.0, 1.0), THETA_TOLERANCE);
        sw.y_try = y;
        let top = -depth - run.robot.standing_height;
        if top > f.apex_height {
            (f.apex_time, f.apex_height) = (t + theta * step, top);
        }
    }

    /// The flight under way (no touchdown yet), if any.
    fn open_flight(&mut self) -> Option<&mut Flight> {
        self.flights.last_mut().filter(|f| f.touchdown.is_none())
    }

    /// After a mode switch at time `t` and the current state: the forces the next step starts
    /// from; a flight opens when the last foot has left the ground and closes
    /// at the next touchdown.
    pub fn after_switch(&mut self, run: &Run, sw: &SimWorkspace, t: f64) {
        for (c, f) in sw.rw.contact_force.iter().enumerate().take(32) {
            self.last_normal[c] = f.z;
        }
        let start = self.start_xy;
        let open = self.open_flight().is_some();
        if !open && sw.modes.in_flight() {
            self.flights.push(Flight {
                liftoff: t,
                apex_time: t,
                apex_height: sw.y[2] - run.robot.standing_height,
                touchdown: None,
                travel: None,
            });
        } else if !sw.modes.in_flight()
            && let Some(f) = self.open_flight()
        {
            land(f, t, &sw.y, start);
        }
    }

    /// Whether the robot has fallen: the root is down, or, in a run to rest (which goes on
    /// through the landing), a link frame (a knee, a hip) has reached the ground.
    pub fn fallen(&self, run: &Run, sw: &SimWorkspace) -> bool {
        sw.y[2] < self.fall_height || (run.scenario.end == EndCondition::Rest && self.lowest_link <= 0.0)
    }

    /// Whether the robot, at time `t`, has been at rest on its feet for the scenario's
    /// [`RestRule::dwell`](crate::sim::RestRule): every foot stuck, the torso's translation
    /// within its rest speed and every rotation and joint rate within its rest rate, after a
    /// landing (or after the last valve event, if it has never flown).
    pub fn at_rest(&mut self, run: &Run, sw: &SimWorkspace, t: f64, had_flight: bool) -> bool {
        let landed = sw.impacts.iter().any(|i| i.after_flight);
        let armed = landed || (!had_flight && t >= self.last_valve_event);
        let l = run.layout;
        let rule = &run.scenario.rest;
        let still = (0..sw.armed.len()).all(|c| sw.modes.mode(c) == FootMode::Stuck)
            && still_velocity(&sw.y[l.v()..l.v() + l.nv], run.robot.model.is_floating(), rule);
        if !(armed && still) {
            self.still_since = None;
            return false;
        }
        t - *self.still_since.get_or_insert(t) >= rule.dwell - 1e-12
    }

    /// Write the result.
    #[allow(clippy::too_many_arguments)]
    pub fn finish(
        mut self,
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
        let start = self.start_xy;
        if let Some(f) = self.open_flight().filter(|_| end == EndReason::Landing) {
            // The run stopped at the touchdown, before the modes switched.
            land(f, end_time, &sw.y, start);
        }
        let flights = self.flights;
        // The flights' tops lie between steps; the stance's highest root is a step's end.
        let top = flights
            .iter()
            .map(|f| f.apex_height + run.robot.standing_height)
            .fold(self.max_root, f64::max);
        let mut out_impacts = std::mem::take(&mut out.impacts);
        out_impacts.clear();
        out_impacts.extend_from_slice(&sw.impacts);
        *out = JumpResult {
            end,
            end_time,
            events,
            apex_time,
            max_root_height: top,
            jump_height: top - run.robot.standing_height,
            com_rise: self.max_com - self.com0,
            peak_com_power: self.peak_power,
            peaks: self.peaks,
            air_used: job.y0[tank] - sw.y[tank],
            air_mass: (self.air0, air(run, &sw.y)),
            feet: self.feet,
            stats,
            max_contact_drift: self.max_drift,
            impacts: out_impacts,
            flights,
            peak_landing_force: self.peak_landing,
            end_tilt: tilt(&sw.y),
            end_root_height: sw.y[2],
            samples,
        };
    }
}

/// Close flight `f` at a touchdown at `t` in state `y`: the root's travel from `start` (x, y m).
fn land(f: &mut Flight, t: f64, y: &[f64], start: [f64; 2]) {
    f.touchdown = Some(t);
    f.travel = Some([y[0] - start[0], y[1] - start[1]]);
}

/// Angle of the root's z axis from the vertical in state `y`, rad.
fn tilt(y: &[f64]) -> f64 {
    let (w, x, yq, z) = (y[3], y[4], y[5], y[6]);
    let n2 = w * w + x * x + yq * yq + z * z;
    // R₃₃ of the unit quaternion (w, x, y, z).
    let r33 = if n2 > 0.0 {
        1.0 - 2.0 * (x * x + yq * yq) / n2
    } else {
        1.0
    };
    r33.clamp(-1.0, 1.0).acos()
}

/// The lowest link frame origin that is not at one of its own contact points, m.
fn lowest_link(model: &crate::multibody::Model, ws: &crate::multibody::Workspace) -> f64 {
    let mut lowest = f64::INFINITY;
    for (i, pose) in ws.pose.iter().enumerate() {
        let at_contact = model
            .contacts
            .iter()
            .any(|c| c.link == i && c.point.norm() < FRAME_AT_CONTACT);
        if !at_contact {
            lowest = lowest.min(pose.trans.z);
        }
    }
    lowest
}

/// The latest valve event of any muscle, s (0 with no events).
fn last_valve_event(run: &Run) -> f64 {
    run.robot
        .actuation
        .actuators
        .iter()
        .flat_map(|a| a.valve.events().iter().map(|e| e.time))
        .fold(0.0, f64::max)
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
/// leaves the ground with zero speed from "touching down" again on round-off), unless it
/// comes back down from above [`RISEN`] first.
const TOUCHDOWN_CLEARANCE: f64 = 1e-3;

/// A lifted foot that has risen above this height (m, far above round-off and the pinned
/// feet's drift) and is coming down again can touch down: a hop lower than
/// [`TOUCHDOWN_CLEARANCE`] lands instead of sinking through the ground. A foot that dips
/// below the ground as it leaves (released from a pin with a tangential load) is not armed
/// by this and lands only once it has cleared [`TOUCHDOWN_CLEARANCE`].
const RISEN: f64 = 1e-9;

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::run::fixture::job;
    use crate::sim::run::{SimWorkspace, simulate};

    /// Centre-of-mass height of the robot in state `y`, m.
    fn com_height(job: &PreparedJump, y: &[f64]) -> f64 {
        let model = &job.robot.model;
        let (mut ws, mut config) = (crate::multibody::Workspace::new(model), model.neutral());
        crate::model::StateLayout::new(model, job.robot.actuation.actuators.len()).configuration(y, &mut config);
        forward_kinematics(model, &mut ws, &config);
        center_of_mass(model, &ws).z
    }

    #[test]
    fn jump_height_is_the_apex_root_height_over_the_standing_height() {
        let job = job(|_| {});
        let res = simulate(&job, &mut SimWorkspace::new(&job.robot), true).unwrap();
        assert_eq!(res.end, EndReason::Apex);
        // Standing height, independently: the torso over the lowest foot in the neutral pose.
        let model = &job.robot.model;
        let mut ws = crate::multibody::Workspace::new(model);
        forward_kinematics(model, &mut ws, &model.neutral());
        let feet = model
            .contacts
            .iter()
            .map(|c| ws.pose[c.link].transform_point(&c.point).z);
        let standing = ws.pose[0].trans.z - feet.fold(f64::INFINITY, f64::min);
        assert!((standing - job.robot.standing_height).abs() < 1e-12);
        // The highest recorded torso height (1-ms samples) and the start's.
        let sampled = res.samples.iter().map(|s| s.y[2]).fold(f64::MIN, f64::max);
        assert!(
            res.max_root_height >= sampled - 1e-9,
            "{} below a sample {sampled}",
            res.max_root_height
        );
        // The apex lies within half a sample interval of one: ½·g·(0.5 ms)² below it at most.
        assert!(res.max_root_height - sampled < 0.5 * 9.81 * 0.5e-3f64.powi(2) * 2.0);
        assert!((res.jump_height - (res.max_root_height - standing)).abs() < 1e-12);
        assert!(
            res.samples[0].y[2] < standing && res.jump_height > 0.0,
            "starts crouched, jumps"
        );
    }

    #[test]
    fn com_rise_is_the_highest_centre_of_mass_at_a_step_end_over_its_start() {
        // Through the flight's top, ending on an output time so the last sample is the end.
        let job = job(|s| {
            s.end = EndCondition::TimeLimit;
            s.time_limit = 0.7;
        });
        let res = simulate(&job, &mut SimWorkspace::new(&job.robot), true).unwrap();
        assert!(
            res.events
                .iter()
                .all(|e| e.kind != crate::sim::ContactEventKind::Touchdown)
        );
        let start = com_height(&job, &job.y0);
        let heights: Vec<f64> = res.samples.iter().map(|s| com_height(&job, &s.y)).collect();
        let top = heights.iter().copied().fold(f64::MIN, f64::max);
        assert!(heights.last() < Some(&top), "the centre of mass peaks inside the run");
        println!("com rise {} m, from the samples {} m", res.com_rise, top - start);
        // Taken at step ends only (≤ 20 ms apart): never above the trajectory's top, and below it
        // by at most ½·g·(10 ms)², the drop of a flight's parabola half a step from its top.
        assert!(
            res.com_rise <= top - start + 1e-9,
            "{} above {}",
            res.com_rise,
            top - start
        );
        assert!(
            top - start - res.com_rise < 0.5 * 9.81 * 0.01f64.powi(2),
            "{}",
            res.com_rise
        );
    }

    #[test]
    fn air_used_is_the_tank_mass_drop_and_the_muscles_and_vent_gain() {
        let job = job(|s| {
            s.end = EndCondition::TimeLimit;
            s.time_limit = 0.3;
        });
        let res = simulate(&job, &mut SimWorkspace::new(&job.robot), true).unwrap();
        let l = crate::model::StateLayout::new(&job.robot.model, job.robot.actuation.actuators.len());
        let last = res.samples.last().unwrap();
        assert!((last.time - 0.3).abs() < 1e-9 && (res.end_time - 0.3).abs() < 1e-12);
        let tank_drop = job.y0[l.tank()] - last.y[l.tank()];
        let gained: f64 = (l.muscles()..l.tank())
            .chain([l.vented()])
            .map(|i| last.y[i] - job.y0[i])
            .sum();
        assert!(res.air_used > 0.0);
        assert!(
            (res.air_used - tank_drop).abs() < 1e-12 * job.y0[l.tank()],
            "{} vs {tank_drop}",
            res.air_used
        );
        assert!(
            (res.air_used - gained).abs() < 1e-9 * res.air_used,
            "{} vs {gained}",
            res.air_used
        );
    }

    #[test]
    fn a_schedule_that_inflates_seals_vents_and_reinflates_conserves_air() {
        let schedule = crate::pneumatics::ValveSchedule::new(
            [
                (0.0, "inflate"),
                (0.04, "seal"),
                (0.1, "vent"),
                (0.2, "inflate"),
                (0.26, "seal"),
            ]
            .into_iter()
            .map(|(time, a)| crate::pneumatics::ValveEvent {
                time,
                action: crate::pneumatics::ValveAction::parse(a).unwrap(),
            })
            .collect(),
        )
        .unwrap();
        let job = job(|s| {
            s.valves.iter_mut().for_each(|(_, v)| *v = schedule.clone());
            s.end = EndCondition::TimeLimit;
            s.time_limit = 0.4;
        });
        let res = simulate(&job, &mut SimWorkspace::new(&job.robot), true).unwrap();
        let l = crate::model::StateLayout::new(&job.robot.model, job.robot.actuation.actuators.len());
        let at = |t: f64| &res.samples.iter().find(|s| (s.time - t).abs() < 1e-9).unwrap().y;
        let muscles = |y: &[f64]| y[l.muscles()..l.tank()].iter().sum::<f64>();
        // Each phase does what it says: fills, holds, empties to the vent, fills again.
        assert!(muscles(at(0.04)) > muscles(at(0.0)));
        assert!(at(0.1)[l.vented()] == 0.0 && at(0.2)[l.vented()] > 0.0);
        assert!(muscles(at(0.2)) < muscles(at(0.1)) && muscles(at(0.26)) > muscles(at(0.2)));
        assert_eq!(at(0.26)[l.tank()], at(0.4)[l.tank()], "sealed: the tank gives nothing");
        // Tank + muscles + vented air is what it was, at every sample.
        let total0: f64 = job.y0[l.muscles()..=l.vented()].iter().sum();
        for s in &res.samples {
            let total: f64 = s.y[l.muscles()..=l.vented()].iter().sum();
            assert!(
                (total - total0).abs() < 1e-12 * total0,
                "{} kg at {} s of {total0}",
                total,
                s.time
            );
        }
        assert!((res.air_mass.1 - res.air_mass.0).abs() < 1e-12 * res.air_mass.0);
    }

    /// The built-in robot with viscous joint damping `b` (N·m·s/rad) instead of its own.
    fn damped(b: f64, edit: impl FnOnce(&mut crate::description::scenario::Scenario)) -> PreparedJump {
        let mut job = job(edit);
        for a in &mut job.robot.actuation.actuators {
            a.loads.damping = b;
        }
        job
    }

    #[test]
    fn the_rest_condition_waits_for_the_robot_to_stand_still_or_says_it_is_still_moving() {
        let small_push = |s: &mut crate::description::scenario::Scenario| {
            let window = crate::pneumatics::ValveSchedule::window(0.0, 0.02).unwrap();
            s.valves.iter_mut().for_each(|(_, v)| *v = window.clone());
            s.end = EndCondition::Rest;
            s.time_limit = 3.0;
        };
        // A push too small to jump: the robot rises and bobs on its air springs.
        let damped_job = damped(0.5, small_push);
        let res = simulate(&damped_job, &mut SimWorkspace::new(&damped_job.robot), true).unwrap();
        assert_eq!(res.end, EndReason::Rest, "{:?} at {} s", res.end, res.end_time);
        let rule = crate::sim::RestRule::default();
        assert!(res.end_time > 0.02 + rule.dwell && res.end_time < 3.0);
        assert!(res.liftoff_time().is_none() && res.landing().is_none());
        let l = crate::model::StateLayout::new(&damped_job.robot.model, damped_job.robot.actuation.actuators.len());
        let still = |y: &[f64]| {
            y[l.v()..l.v() + l.nv]
                .iter()
                .all(|v| v.abs() <= rule.speed.max(rule.rate))
        };
        let last = res.samples.last().unwrap();
        assert!(still(&last.y), "{:?}", &last.y[l.v()..l.v() + l.nv]);
        // It was still for the whole dwell, and not for a dwell before that.
        let tail: Vec<_> = res
            .samples
            .iter()
            .filter(|s| s.time >= res.end_time - rule.dwell + 1e-3)
            .collect();
        assert!(tail.iter().all(|s| still(&s.y)));
        assert!(res.samples.iter().any(|s| !still(&s.y)));
        // The scenario's bounds: looser ones find it at rest sooner; a fall height above where
        // it came to rest counts that run as a fall.
        let loose = damped(0.5, |s| {
            small_push(s);
            s.rest.speed = 0.1;
            s.rest.rate = 0.1;
            s.rest.dwell = 0.02;
        });
        let early = simulate(&loose, &mut SimWorkspace::new(&loose.robot), false).unwrap();
        assert_eq!(early.end, EndReason::Rest);
        assert!(
            early.end_time < res.end_time - 0.05,
            "{} vs {} s",
            early.end_time,
            res.end_time
        );
        let rested = last.y[2];
        let high = damped(0.5, |s| {
            small_push(s);
            s.rest.fall_height = Some(rested + 0.02);
        });
        let fell = simulate(&high, &mut SimWorkspace::new(&high.robot), false).unwrap();
        assert_eq!(fell.end, EndReason::Fell, "torso rested at {rested} m");
        // That bound is above the crouch's start: the scenario is warned it falls at once.
        assert!(high.y0[2] < rested + 0.02);
        assert!(
            high.warnings().iter().any(|w| w.contains("end.fall_height")),
            "{:?}",
            high.warnings()
        );
        assert!(!damped_job.warnings().iter().any(|w| w.contains("fall_height")));
        // With its own light damping the bobbing outlasts the time limit: still moving.
        let light = job(small_push);
        let res = simulate(&light, &mut SimWorkspace::new(&light.robot), true).unwrap();
        assert_eq!(res.end, EndReason::TimeLimit);
        assert!(!still(&res.samples.last().unwrap().y));
    }

    #[test]
    fn a_knee_on_the_ground_is_a_fall_even_with_the_torso_up() {
        // Venting every muscle right after liftoff lets the legs fold in flight: the knees
        // come down before the feet.
        let job = job(|s| {
            let vent = crate::pneumatics::ValveSchedule::new(vec![
                crate::pneumatics::ValveEvent {
                    time: 0.0,
                    action: crate::pneumatics::ValveAction::Inflate,
                },
                crate::pneumatics::ValveEvent {
                    time: 0.067,
                    action: crate::pneumatics::ValveAction::Seal,
                },
                crate::pneumatics::ValveEvent {
                    time: 0.256,
                    action: crate::pneumatics::ValveAction::Vent,
                },
            ])
            .unwrap();
            s.valves.iter_mut().for_each(|(_, v)| *v = vent.clone());
            s.end = EndCondition::Rest;
            s.time_limit = 1.5;
        });
        let res = simulate(&job, &mut SimWorkspace::new(&job.robot), true).unwrap();
        assert_eq!(res.end, EndReason::Fell);
        assert!(
            res.liftoff_time().is_some() && res.impacts.is_empty(),
            "{:?}",
            res.impacts
        );
        assert!(
            res.end_root_height > 0.1 * job.robot.standing_height,
            "{} m",
            res.end_root_height
        );
        // The lowest link frame (a knee: the shank frames sit there) is at the ground at the
        // end and was well above it at the start.
        let model = &job.robot.model;
        let (mut ws, mut config) = (crate::multibody::Workspace::new(model), model.neutral());
        let l = crate::model::StateLayout::new(model, job.robot.actuation.actuators.len());
        let mut lowest = |y: &[f64]| {
            l.configuration(y, &mut config);
            forward_kinematics(model, &mut ws, &config);
            lowest_link(model, &ws)
        };
        assert!(lowest(&job.y0) > 0.2, "{} m", lowest(&job.y0));
        let last = res.samples.last().unwrap();
        assert!(res.end_time - last.time < 1e-3);
        assert!(lowest(&last.y) < 0.01, "{} m", lowest(&last.y));
    }

    #[test]
    fn loaded_fraction_is_the_share_of_a_linear_ramp_above_the_level() {
        let measured = |a: f64, b: f64, level: f64| {
            let n = 100_000;
            (0..n)
                .filter(|&k| a + (b - a) * (k as f64 + 0.5) / n as f64 > level)
                .count() as f64
                / n as f64
        };
        for (a, b, level) in [
            (3.0, 1.0, 2.0),
            (1.0, 5.0, 4.0),
            (5.0, 6.0, 1.0),
            (0.5, 0.2, 1.0),
            (2.0, -2.0, 1.5),
        ] {
            let f = loaded_fraction(a, b, level);
            assert!((f - measured(a, b, level)).abs() < 1e-4, "{a} → {b} over {level}: {f}");
            assert_eq!(
                f,
                loaded_fraction(b, a, level),
                "a ramp and its reverse spend as long above"
            );
        }
    }
}
