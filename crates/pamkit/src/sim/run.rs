//! The hybrid jump simulation: integrate the robot in its current contact mode, split
//! steps at valve switches, locate liftoff / touchdown / apex events inside a step, and
//! switch modes (thesis §5.1.2: liftoff when a foot's normal force reaches zero,
//! touchdown when its height does, with a perfectly plastic impact).

use super::integrator::{StepBuffers, dopri5_step, error_norm, hermite, rk4_step};
use super::scenario::{EndCondition, IntegratorChoice, Scenario, StartPose};
use crate::actuation::{ActuatorOutput, Switching};
use crate::model::{Robot, RobotWorkspace, StateLayout, robot_derivative};
use crate::multibody::{
    DynamicsError, Workspace, center_of_mass, com_acceleration, com_velocity, forward_acceleration, forward_kinematics,
    ground_anchors, place_on_anchors, plastic_impact,
};
use crate::robots::jumping;

/// Why a simulation could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// The dynamics could not be solved at some instant.
    #[error("dynamics failed at t = {time:.6} s: {source}")]
    Dynamics {
        /// Time of the failure, s.
        time: f64,
        /// What failed.
        source: DynamicsError,
    },
    /// The scenario does not fit the robot.
    #[error("{0}")]
    Scenario(String),
}

/// Why the simulation stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EndReason {
    /// Apex of the flight reached.
    Apex,
    /// A foot touched down after a flight.
    Landing,
    /// The time limit.
    TimeLimit,
    /// The root fell below 10 % of its standing height (or half its start height).
    Fell,
}

impl EndReason {
    /// Lower-case name for reports.
    pub fn name(self) -> &'static str {
        match self {
            EndReason::Apex => "apex",
            EndReason::Landing => "landing",
            EndReason::TimeLimit => "time_limit",
            EndReason::Fell => "fell",
        }
    }
}

/// A contact event found during the run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactEvent {
    /// Time, s.
    pub time: f64,
    /// Index of the contact in the robot model (`model.contacts[i].name`, e.g. `foot_r`).
    pub contact: usize,
    /// `true` for touchdown, `false` for liftoff.
    pub touchdown: bool,
}

/// Instants where a held foot's friction demand exceeded μ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlipWarning {
    /// Index of the contact in the robot model.
    pub contact: usize,
    /// First and last time the friction limit was exceeded, s.
    pub from: f64,
    /// Last time, s.
    pub to: f64,
    /// Largest |tangential| / normal seen.
    pub max_ratio: f64,
}

/// Work done by the integrator.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct IntegratorStats {
    /// Accepted steps.
    pub steps: usize,
    /// Rejected (too inaccurate) steps.
    pub rejected: usize,
    /// Right-hand-side evaluations.
    pub evaluations: usize,
    /// Smallest and largest accepted step, s.
    pub min_step: f64,
    /// Largest accepted step, s.
    pub max_step: f64,
    /// Steps spent locating events.
    pub event_iterations: usize,
}

/// Per-muscle extremes over the run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MusclePeaks {
    /// Peak gauge pressure, Pa.
    pub pressure_gauge: f64,
    /// Peak muscle force, N.
    pub force: f64,
    /// Peak |joint torque|, N·m.
    pub torque: f64,
    /// Peak contraction, m.
    pub contraction: f64,
}

/// Everything a jump produced.
#[derive(Debug, Clone, PartialEq)]
pub struct JumpResult {
    /// Why it stopped.
    pub end: EndReason,
    /// Final time, s.
    pub end_time: f64,
    /// Liftoff and touchdown events in time order.
    pub events: Vec<ContactEvent>,
    /// Time of the apex, if reached, s.
    pub apex_time: Option<f64>,
    /// Highest root height reached, m.
    pub max_root_height: f64,
    /// Jump height: apex root height minus the standing height (thesis ch. 5), m.
    pub jump_height: f64,
    /// Rise of the centre of mass from the start to its highest point, m.
    pub com_rise: f64,
    /// Largest centre-of-mass power m·a·v over the accepted steps, W (thesis Figs. 6.9, 6.13).
    pub peak_com_power: f64,
    /// Per-muscle peaks (actuator order).
    pub peaks: Vec<MusclePeaks>,
    /// Air taken from the tank, kg.
    pub air_used: f64,
    /// Air mass of tank + muscles + vented at the start and the end, kg.
    pub air_mass: (f64, f64),
    /// Friction warnings.
    pub slips: Vec<SlipWarning>,
    /// Integrator work.
    pub stats: IntegratorStats,
    /// Largest distance a held contact drifted from where it was pinned, m (the contact
    /// constraints are imposed on accelerations, so this measures integration drift).
    pub max_contact_drift: f64,
    /// Recorded samples (empty unless recording).
    pub samples: Vec<Sample>,
}

/// A recorded instant: time, held contacts (bit mask over the model's contacts), state.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Time, s.
    pub time: f64,
    /// Bit c set when contact c is held.
    pub held: u32,
    /// The state vector ([`StateLayout`]).
    pub y: Vec<f64>,
}

/// A robot prepared for one scenario: valves set, muscles attached at the start pose.
#[derive(Debug, Clone, PartialEq)]
pub struct PreparedJump {
    /// The robot with valve schedules and attach angles set.
    pub robot: Robot,
    /// Initial state.
    pub y0: Vec<f64>,
    /// Scenario settings used by the run.
    pub scenario: Scenario,
    /// Contacts held at the start (bit c for contact c; all feet for a jump from the ground).
    pub start_held: u32,
}

/// Set up `robot` for `scenario`: place the start pose on the ground, attach the muscles
/// there unpressurized, set the valve schedules and the source pressure.
pub fn prepare(robot: &Robot, scenario: &Scenario) -> Result<PreparedJump, SimError> {
    let mut robot = robot.clone();
    let model = &robot.model;
    let mut ws = Workspace::new(model);
    let mut config = match &scenario.start {
        StartPose::Crouch(th) => {
            jumping::crouch(model, &mut ws, *th).map_err(|e| SimError::Scenario(format!("start.crouch: {e}")))?
        }
        StartPose::Joints(list) => {
            let mut c = model.neutral();
            for (name, angle) in list {
                let k = model.joint_index(name).and_then(|j| model.q_index[j]).ok_or_else(|| {
                    SimError::Scenario(format!(
                        "start.joints.{name}: not a moving joint of the robot (joints: {})",
                        model.q_names().join(", ")
                    ))
                })?;
                c.q[k] = *angle;
            }
            let anchors = ground_anchors(model, &mut ws);
            let all: Vec<usize> = (0..model.contacts.len()).collect();
            let miss = place_on_anchors(model, &mut ws, &mut c, &all, &anchors);
            if miss > 1e-6 {
                return Err(SimError::Scenario(format!(
                    "start.joints: with the torso level this pose leaves a foot {miss:.4} m from the ground; a jump starts with both feet down"
                )));
            }
            c
        }
    };
    // Rest the feet exactly on z = 0.
    forward_kinematics(model, &mut ws, &config);
    let lowest = model
        .contacts
        .iter()
        .map(|c| ws.pose[c.link].transform_point(&c.point).z)
        .fold(f64::INFINITY, f64::min);
    if lowest.is_finite() {
        config.base.trans.z -= lowest;
    }
    for (joint, schedule) in &scenario.valves {
        let a = robot
            .actuation
            .actuators
            .iter_mut()
            .find(|a| &a.joint == joint)
            .ok_or_else(|| SimError::Scenario(format!("valves.{joint}: no muscle drives a joint of that name")))?;
        a.valve = schedule.clone();
    }
    if let Some(p) = scenario.source_pressure {
        robot.actuation.source_pressure = p;
    }
    robot.attach_at(&config);
    let layout = StateLayout::new(&robot.model, robot.actuation.actuators.len());
    let mut y0 = vec![0.0; layout.len()];
    layout.set_configuration(&mut y0, &config);
    for i in 0..layout.na {
        y0[layout.muscles() + i] = robot.actuation.initial_muscle_mass(i);
    }
    y0[layout.tank()] = robot.actuation.initial_tank_mass();
    let start_held = (0..robot.model.contacts.len()).fold(0, |m, c| m | (1u32 << c));
    Ok(PreparedJump {
        robot,
        y0,
        scenario: scenario.clone(),
        start_held,
    })
}

/// Buffers for [`simulate`], reusable across runs of the same robot (no allocation per
/// step; a run allocates only its result and, when recording, its samples).
#[derive(Debug, Clone)]
pub struct SimWorkspace {
    /// Robot buffers and the last evaluation's by-products.
    pub rw: RobotWorkspace,
    steps: StepBuffers,
    y: Vec<f64>,
    y_new: Vec<f64>,
    y_try: Vec<f64>,
    f0: Vec<f64>,
    f_new: Vec<f64>,
    f_try: Vec<f64>,
    interp: Vec<f64>,
    atol: Vec<f64>,
    held: Vec<usize>,
    armed: Vec<bool>,
    anchor: Vec<nalgebra::Vector3<f64>>,
    guards_old: Vec<f64>,
    guards_new: Vec<f64>,
}

impl SimWorkspace {
    /// Buffers for `robot`.
    pub fn new(robot: &Robot) -> Self {
        let rw = RobotWorkspace::new(robot);
        let n = rw.layout.len();
        let nc = robot.model.contacts.len();
        Self {
            rw,
            steps: StepBuffers::new(n),
            y: vec![0.0; n],
            y_new: vec![0.0; n],
            y_try: vec![0.0; n],
            f0: vec![0.0; n],
            f_new: vec![0.0; n],
            f_try: vec![0.0; n],
            interp: vec![0.0; n],
            atol: vec![0.0; n],
            held: Vec::with_capacity(nc),
            armed: vec![false; nc],
            anchor: vec![nalgebra::Vector3::zeros(); nc],
            guards_old: vec![0.0; nc + 1],
            guards_new: vec![0.0; nc + 1],
        }
    }
}

/// Height a lifted foot must clear before a touchdown can be detected, m (stops a foot
/// that leaves the ground with zero speed from "touching down" again on round-off).
const TOUCHDOWN_CLEARANCE: f64 = 1e-3;

fn mask(held: &[usize]) -> u32 {
    held.iter().fold(0, |m, &c| m | (1 << c))
}

/// Guard values: per contact, the normal force (held) or the height (free); last, the
/// root's vertical velocity (apex) while in flight.
fn guards(rw: &RobotWorkspace, held: &[usize], out: &mut [f64]) {
    let nc = rw.contact_height.len();
    for c in 0..nc {
        out[c] = if held.contains(&c) {
            rw.contact_force[c].z
        } else {
            rw.contact_height[c]
        };
    }
    out[nc] = rw.root_vz;
}

/// Run a prepared jump. `record` keeps a state sample every output interval.
pub fn simulate(job: &PreparedJump, sw: &mut SimWorkspace, record: bool) -> Result<JumpResult, SimError> {
    let mut out = JumpResult::empty();
    simulate_into(job, sw, record, &mut out)?;
    Ok(out)
}

impl JumpResult {
    /// A result with nothing in it, to be filled by [`simulate_into`].
    pub fn empty() -> Self {
        Self {
            end: EndReason::TimeLimit,
            end_time: 0.0,
            events: Vec::new(),
            apex_time: None,
            max_root_height: 0.0,
            jump_height: 0.0,
            com_rise: 0.0,
            peak_com_power: 0.0,
            peaks: Vec::new(),
            air_used: 0.0,
            air_mass: (0.0, 0.0),
            slips: Vec::new(),
            stats: IntegratorStats::default(),
            max_contact_drift: 0.0,
            samples: Vec::new(),
        }
    }
}

/// [`simulate`] into an existing result, reusing its storage: after the first run with a
/// given `out`, a run without recording allocates nothing (design studies run this in a loop).
pub fn simulate_into(
    job: &PreparedJump,
    sw: &mut SimWorkspace,
    record: bool,
    out: &mut JumpResult,
) -> Result<(), SimError> {
    let robot = &job.robot;
    let sc = &job.scenario;
    let model = &robot.model;
    let nc = model.contacts.len();
    let layout = sw.rw.layout;
    let n = layout.len();
    let weight = model.total_mass() * model.gravity.norm();
    let (rtol, max_step, fixed) = match sc.integrator {
        IntegratorChoice::Rk4 { step } => (0.0, step, true),
        IntegratorChoice::Dopri5 { rtol, max_step } => (rtol, max_step, false),
    };
    // Absolute tolerances: rtol times each component's natural scale (1 m, 1 rad, 1 m/s,
    // 1 rad/s; a muscle's or the tank's initial air mass).
    for i in 0..n {
        sw.atol[i] = if i >= layout.muscles() {
            rtol * job.y0[i].abs().max(1e-9)
        } else {
            rtol
        };
    }
    let mut stats = IntegratorStats {
        min_step: f64::INFINITY,
        ..Default::default()
    };
    sw.y.copy_from_slice(&job.y0);
    // Forget the previous run's warm starts, so a result never depends on what ran before
    // in this workspace (bit-identical results whatever the thread scheduling).
    for a in sw.rw.actuators.iter_mut() {
        *a = ActuatorOutput::default();
    }
    sw.held.clear();
    sw.held.extend((0..nc).filter(|c| job.start_held & (1 << c) != 0));
    sw.armed.fill(false);
    let mut had_flight = sw.held.is_empty();
    let mut t = 0.0;
    let mut events = std::mem::take(&mut out.events);
    let mut samples = std::mem::take(&mut out.samples);
    let mut slips = std::mem::take(&mut out.slips);
    let mut peaks = std::mem::take(&mut out.peaks);
    events.clear();
    samples.clear();
    slips.clear();
    peaks.clear();
    peaks.resize(layout.na, MusclePeaks::default());
    let air = |y: &[f64]| y[layout.muscles()..=layout.vented()].iter().sum::<f64>();
    let air0 = air(&sw.y);
    let err_at = |time: f64| move |source| SimError::Dynamics { time, source };

    // Start: drop any foot the start pose would have to pull on.
    settle_contacts(robot, sw, t, &mut stats)?;
    pin_anchors(robot, sw, &[]);
    let mut max_drift: f64 = 0.0;
    forward_kinematics(model, &mut sw.rw.ws, &sw.rw.config);
    let com0 = center_of_mass(model, &sw.rw.ws).z;
    let mut max_com = com0;
    let mut max_root = sw.y[2];
    let mut peak_power = f64::NEG_INFINITY;
    // The root has fallen when it drops below 10 % of the standing height, or below half
    // its start height for a start that low (the thesis' ch. 6 crouch starts at 7 cm).
    let fall_height = (0.1 * robot.standing_height).min(0.5 * job.y0[2]);
    let mut apex_time = None;
    let mut end = EndReason::TimeLimit;
    let mut next_out = 0.0;
    if record {
        samples.push(Sample {
            time: 0.0,
            held: mask(&sw.held),
            y: sw.y.clone(),
        });
        next_out = sc.output_interval;
    }
    let mut h = if fixed { max_step } else { (max_step * 0.1).min(1e-4) };
    guards(&sw.rw, &sw.held, &mut sw.guards_old);
    loop {
        if t >= sc.time_limit - 1e-12 {
            break;
        }
        let t_switch = robot
            .actuation
            .actuators
            .iter()
            .filter_map(|a| a.valve.next_switch_after(t))
            .fold(f64::INFINITY, f64::min);
        let limit = (t_switch - t).min(sc.time_limit - t);
        let mut hs = h.min(max_step).min(limit);
        // One accepted step from (t, y, f0) into y_new with f_new = f(y_new).
        loop {
            step_from(robot, sw, t, hs, fixed, &mut stats)?;
            if !fixed {
                let e = error_norm(&sw.steps.err, &sw.y, &sw.y_new, &sw.atol, rtol);
                if e > 1.0 && hs > 1e-9 {
                    stats.rejected += 1;
                    hs *= (0.9 * e.powf(-0.2)).clamp(0.2, 0.9);
                    continue;
                }
                h = hs * (0.9 * e.max(1e-10).powf(-0.2)).clamp(0.2, 5.0);
            }
            break;
        }
        if fixed {
            layout.normalize(&mut sw.y_new);
            let SimWorkspace {
                rw, y_new, f_new, held, ..
            } = sw;
            eval(robot, rw, held, t, y_new, f_new, &mut stats).map_err(err_at(t + hs))?;
        } else {
            // First same as last: the final stage was evaluated at y_new, so its derivative
            // and by-products (forces, guards) are those of y_new (normalising the
            // quaternion afterwards moves it by round-off only).
            sw.f_new.copy_from_slice(&sw.steps.k[6]);
            layout.normalize(&mut sw.y_new);
        }
        guards(&sw.rw, &sw.held, &mut sw.guards_new);
        // Which guard crossed (first in time, by linear estimate)?
        let in_flight = sw.held.is_empty();
        let mut crossing: Option<(usize, f64)> = None;
        for g in 0..=nc {
            let (a, b) = (sw.guards_old[g], sw.guards_new[g]);
            let active = if g == nc {
                in_flight && had_flight && sc.end == EndCondition::Apex
            } else if sw.held.contains(&g) {
                true
            } else {
                // Touchdown only once the foot has cleared the ground since it lifted off.
                sw.armed[g] && sw.rw.contact_vz[g] < 0.0
            };
            if active && a > 0.0 && b <= 0.0 {
                let frac = a / (a - b);
                if crossing.is_none_or(|(_, f)| frac < f) {
                    crossing = Some((g, frac));
                }
            }
        }
        if let Some((g, _)) = crossing {
            // Illinois (regula falsi) on the guard along the step's cubic Hermite interpolant
            // (one evaluation per iteration), then one real step to the located time.
            let (mut lo, mut hi) = (0.0, hs);
            let (mut g_lo, mut g_hi) = (sw.guards_old[g], sw.guards_new[g]);
            let mut side = 0;
            let g_tol = if g == nc { 1e-6 } else { 1e-6 * weight };
            let mut hh = hs;
            for _ in 0..40 {
                if hi - lo < 1e-7 {
                    break;
                }
                let mut trial = (lo * g_hi - hi * g_lo) / (g_hi - g_lo);
                if !(trial > lo && trial < hi) {
                    trial = 0.5 * (lo + hi);
                }
                stats.event_iterations += 1;
                let SimWorkspace {
                    rw,
                    y,
                    y_new,
                    y_try,
                    f0,
                    f_new,
                    f_try,
                    held,
                    guards_new,
                    ..
                } = sw;
                hermite(y, f0, y_new, f_new, hs, trial / hs, y_try);
                layout.normalize(y_try);
                eval(robot, rw, held, t, y_try, f_try, &mut stats).map_err(err_at(t + trial))?;
                guards(rw, held, guards_new);
                let gt = guards_new[g];
                if gt > 0.0 {
                    lo = trial;
                    g_lo = gt;
                    if side == -1 {
                        g_hi *= 0.5;
                    }
                    side = -1;
                } else {
                    hi = trial;
                    g_hi = gt;
                    hh = trial;
                    if side == 1 {
                        g_lo *= 0.5;
                    }
                    side = 1;
                }
                if gt.abs() < g_tol {
                    hh = trial;
                    break;
                }
            }
            // The real step to the event time.
            hs = hh;
            step_from(robot, sw, t, hs, fixed, &mut stats)?;
            layout.normalize(&mut sw.y_new);
            let SimWorkspace {
                rw, y_new, f_new, held, ..
            } = sw;
            eval(robot, rw, held, t, y_new, f_new, &mut stats).map_err(err_at(t + hs))?;
        }
        // Accept the step: record samples inside it, update extremes.
        stats.steps += 1;
        stats.min_step = stats.min_step.min(hs);
        stats.max_step = stats.max_step.max(hs);
        if record {
            while next_out <= t + hs + 1e-12 && next_out <= sc.time_limit + 1e-12 {
                let theta = ((next_out - t) / hs).clamp(0.0, 1.0);
                hermite(&sw.y, &sw.f0, &sw.y_new, &sw.f_new, hs, theta, &mut sw.interp);
                samples.push(Sample {
                    time: next_out,
                    held: mask(&sw.held),
                    y: sw.interp.clone(),
                });
                next_out += sc.output_interval;
            }
        }
        t += hs;
        std::mem::swap(&mut sw.y, &mut sw.y_new);
        std::mem::swap(&mut sw.f0, &mut sw.f_new);
        for c in 0..nc {
            if !sw.held.contains(&c) && sw.rw.contact_height[c] > TOUCHDOWN_CLEARANCE {
                sw.armed[c] = true;
            }
        }
        for &c in &sw.held {
            let k = &model.contacts[c];
            let p = sw.rw.ws.pose[k.link].transform_point(&k.point);
            max_drift = max_drift.max((p - sw.anchor[c]).norm());
        }
        update_peaks(&sw.rw, &mut peaks);
        check_slip(&sw.rw, &sw.held, t, sc.friction, &mut slips);
        max_root = max_root.max(sw.y[2]);
        forward_kinematics(model, &mut sw.rw.ws, &sw.rw.config);
        max_com = max_com.max(center_of_mass(model, &sw.rw.ws).z);
        {
            // Centre-of-mass power from the last evaluation's accelerations (at this state).
            let rw = &mut sw.rw;
            let qdd = &sw.f0[layout.v()..layout.v() + layout.nv];
            forward_acceleration(model, &mut rw.ws, &rw.config, &rw.v, qdd);
            let power = model.total_mass() * com_acceleration(model, &rw.ws).dot(&com_velocity(model, &rw.ws));
            peak_power = peak_power.max(power);
        }
        // Mode switches.
        let mut stop = false;
        if let Some((g, _)) = crossing {
            if g == nc {
                apex_time = Some(t);
                end = EndReason::Apex;
                stop = true;
            } else {
                let touchdown = !sw.held.contains(&g);
                let before = mask(&sw.held);
                if touchdown {
                    events.push(ContactEvent {
                        time: t,
                        contact: g,
                        touchdown: true,
                    });
                }
                if touchdown && had_flight && sc.end == EndCondition::Landing {
                    end = EndReason::Landing;
                    stop = true;
                } else {
                    if touchdown {
                        sw.held.push(g);
                        sw.held.sort_unstable();
                        sw.armed[g] = false;
                        pin_anchors(robot, sw, &[g]);
                        let SimWorkspace { rw, y, held, .. } = sw;
                        rw.layout.configuration(y, &mut rw.config);
                        let v = &mut y[layout.v()..layout.v() + layout.nv];
                        plastic_impact(model, &mut rw.ws, &rw.config, v, held).map_err(err_at(t))?;
                    } else {
                        // Release the foot, and any other whose normal force has also come
                        // down to the same level (a symmetric jump lifts both at once).
                        let level = sw.rw.contact_force[g].z.max(0.0) + 1e-6 * weight;
                        let forces = &sw.rw.contact_force;
                        sw.held.retain(|&c| c != g && forces[c].z > level);
                    }
                    settle_contacts(robot, sw, t, &mut stats)?;
                    let after = mask(&sw.held);
                    for c in 0..nc {
                        if before & (1 << c) != 0 && after & (1 << c) == 0 {
                            events.push(ContactEvent {
                                time: t,
                                contact: c,
                                touchdown: false,
                            });
                        }
                    }
                    if sw.held.is_empty() {
                        had_flight = true;
                    }
                }
            }
        }
        if !stop && t_switch <= t + 1e-15 {
            // A valve switched at the end of this step: re-evaluate with the new valve state.
            let SimWorkspace { rw, y, f0, held, .. } = sw;
            eval(robot, rw, held, t, y, f0, &mut stats).map_err(err_at(t))?;
        }
        guards(&sw.rw, &sw.held, &mut sw.guards_old);
        if sw.y[2] < fall_height {
            end = EndReason::Fell;
            stop = true;
        }
        if stop {
            break;
        }
    }
    let air1 = air(&sw.y);
    *out = JumpResult {
        end,
        end_time: t,
        events,
        apex_time,
        max_root_height: max_root,
        jump_height: max_root - robot.standing_height,
        com_rise: max_com - com0,
        peak_com_power: peak_power,
        peaks,
        air_used: job.y0[layout.tank()] - sw.y[layout.tank()],
        air_mass: (air0, air1),
        slips,
        stats,
        max_contact_drift: max_drift,
        samples,
    };
    Ok(())
}

/// Record where contacts are pinned: every held one at the start (`only` empty), else
/// just those in `only`, at their current positions (from the last evaluation).
fn pin_anchors(robot: &Robot, sw: &mut SimWorkspace, only: &[usize]) {
    for c in 0..robot.model.contacts.len() {
        if (only.is_empty() && sw.held.contains(&c)) || only.contains(&c) {
            let k = &robot.model.contacts[c];
            sw.anchor[c] = sw.rw.ws.pose[k.link].transform_point(&k.point);
        }
    }
}

/// One counted evaluation of the robot's dynamics with hard-switched valves read at `vt`.
fn eval(
    robot: &Robot,
    rw: &mut RobotWorkspace,
    held: &[usize],
    vt: f64,
    y: &[f64],
    dy: &mut [f64],
    stats: &mut IntegratorStats,
) -> Result<(), DynamicsError> {
    stats.evaluations += 1;
    robot_derivative(robot, rw, vt, Switching::Hard, y, held, dy)
}

/// One step of size `hs` from (t, `sw.y`, `sw.f0`) into `sw.y_new` (valves held at `t`).
fn step_from(
    robot: &Robot,
    sw: &mut SimWorkspace,
    t: f64,
    hs: f64,
    fixed: bool,
    stats: &mut IntegratorStats,
) -> Result<(), SimError> {
    let SimWorkspace {
        rw,
        steps,
        y,
        y_new,
        f0,
        held,
        ..
    } = sw;
    steps.k[0].copy_from_slice(f0);
    let mut f = |yy: &[f64], dy: &mut [f64]| eval(robot, rw, held, t, yy, dy, stats);
    let r = if fixed {
        rk4_step(y, hs, steps, y_new, &mut f)
    } else {
        dopri5_step(y, hs, steps, y_new, &mut f)
    };
    r.map_err(|source| SimError::Dynamics { time: t, source })
}

/// After a mode change: re-evaluate, and release every held contact whose normal force
/// is not positive (it would have to pull on the ground), until the set is consistent.
fn settle_contacts(robot: &Robot, sw: &mut SimWorkspace, t: f64, stats: &mut IntegratorStats) -> Result<(), SimError> {
    let weight = robot.model.total_mass() * robot.model.gravity.norm();
    loop {
        let SimWorkspace { rw, y, f0, held, .. } = sw;
        eval(robot, rw, held, t, y, f0, stats).map_err(|source| SimError::Dynamics { time: t, source })?;
        let before = held.len();
        held.retain(|&c| rw.contact_force[c].z > 1e-9 * weight);
        if held.len() == before {
            return Ok(());
        }
    }
}

fn update_peaks(rw: &RobotWorkspace, peaks: &mut [MusclePeaks]) {
    for (p, a) in peaks.iter_mut().zip(&rw.actuators) {
        p.pressure_gauge = p.pressure_gauge.max(a.balance.pressure - 101_325.0);
        p.force = p.force.max(a.balance.force);
        p.torque = p.torque.max(a.joint_torque.abs());
        p.contraction = p.contraction.max(a.balance.contraction);
    }
}

fn check_slip(rw: &RobotWorkspace, held: &[usize], t: f64, mu: f64, slips: &mut Vec<SlipWarning>) {
    for &c in held {
        let f = rw.contact_force[c];
        let ratio = f.x.hypot(f.y) / f.z.max(1e-12);
        if ratio > mu {
            match slips.iter_mut().find(|s| s.contact == c && (t - s.to) < 0.01) {
                Some(s) => {
                    s.to = t;
                    s.max_ratio = s.max_ratio.max(ratio);
                }
                None => slips.push(SlipWarning {
                    contact: c,
                    from: t,
                    to: t,
                    max_ratio: ratio,
                }),
            }
        }
    }
}
