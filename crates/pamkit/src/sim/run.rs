//! The hybrid jump simulation: integrate the robot in its current contact mode, split steps
//! at valve switches, locate contact events inside a step, and switch modes (thesis §5.1.2:
//! liftoff when a foot's normal force reaches zero, touchdown when its height does, with a
//! perfectly plastic impact; plus Coulomb stick–slip, see the `switching` step).

use super::contact_state::ContactModes;
use super::events::{Crossing, PER_CONTACT, first_crossing, guards, locate_apex, locate_event};
use super::integrator::StepBuffers;
use super::metrics::Metrics;
use super::prepare::PreparedJump;
use super::result::{EndReason, IntegratorStats, JumpResult, MAX_STEPS, Sample, SimError};
use super::step::{accepted_step, eval_state, interpolate};
use super::switching::{Switched, on_event, start_modes};
use crate::actuation::ActuatorOutput;
use crate::description::scenario::{EndCondition, Friction, IntegratorChoice, Scenario};
use crate::model::{Robot, RobotWorkspace, StateLayout};
use nalgebra::Vector3;

/// Buffers for [`simulate`], reusable across runs of the same robot (no allocation per
/// step; a run allocates only its result and, when recording, its samples).
#[derive(Debug, Clone)]
pub struct SimWorkspace {
    /// Robot buffers and the last evaluation's by-products.
    pub rw: RobotWorkspace,
    pub(super) steps: StepBuffers,
    pub(super) y: Vec<f64>,
    pub(super) y_new: Vec<f64>,
    pub(super) y_try: Vec<f64>,
    pub(super) f0: Vec<f64>,
    pub(super) f_new: Vec<f64>,
    pub(super) f_try: Vec<f64>,
    pub(super) atol: Vec<f64>,
    /// Each contact's mode and the lists the dynamics take.
    pub(super) modes: ContactModes,
    /// A lifted contact may touch down only once it has cleared the ground.
    pub(super) armed: Vec<bool>,
    /// Where each stuck contact was pinned.
    pub(super) anchor: Vec<Vector3<f64>>,
    pub(super) guards_old: Vec<f64>,
    pub(super) guards_new: Vec<f64>,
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
            atol: vec![0.0; n],
            modes: ContactModes::new(nc, 0.0),
            armed: vec![false; nc],
            anchor: vec![Vector3::zeros(); nc],
            guards_old: vec![0.0; PER_CONTACT * nc + 1],
            guards_new: vec![0.0; PER_CONTACT * nc + 1],
        }
    }
}

/// What stays fixed through one run.
pub(super) struct Run<'a> {
    pub robot: &'a Robot,
    pub scenario: &'a Scenario,
    pub layout: StateLayout,
    /// Robot weight, N.
    pub weight: f64,
    /// Relative tolerance (0 for fixed steps), largest step (s), fixed-step integration.
    pub rtol: f64,
    pub max_step: f64,
    pub fixed: bool,
    /// Coulomb coefficient of sliding feet (0 when pinned).
    pub mu: f64,
    /// Whether feet may slide (Coulomb mode).
    pub coulomb: bool,
}

impl<'a> Run<'a> {
    fn new(job: &'a PreparedJump, layout: StateLayout) -> Self {
        let robot = &job.robot;
        let sc = &job.scenario;
        let (rtol, max_step, fixed) = match sc.integrator {
            IntegratorChoice::Rk4 { step } => (0.0, step, true),
            IntegratorChoice::Dopri5 { rtol, max_step } => (rtol, max_step, false),
        };
        let (mu, coulomb) = match sc.friction {
            Friction::Coulomb(mu) => (mu, true),
            Friction::Pinned => (0.0, false),
        };
        Self {
            robot,
            scenario: sc,
            layout,
            weight: robot.model.total_mass() * robot.model.gravity.norm(),
            rtol,
            max_step,
            fixed,
            mu,
            coulomb,
        }
    }

    /// The first step to try, s: the fixed step, or a tenth of the largest (at most 0.1 ms).
    fn first_step(&self) -> f64 {
        if self.fixed {
            self.max_step
        } else {
            (self.max_step * 0.1).min(1e-4)
        }
    }

    /// Whether stuck feet check the friction cone and sliding feet can stick (Coulomb, μ > 0).
    pub fn stick_slip(&self) -> bool {
        self.coulomb && self.mu > 0.0
    }
}

/// Run a prepared jump. `record` keeps a state sample every output interval.
pub fn simulate(job: &PreparedJump, sw: &mut SimWorkspace, record: bool) -> Result<JumpResult, SimError> {
    let mut out = JumpResult::empty();
    simulate_into(job, sw, record, &mut out)?;
    Ok(out)
}

/// [`simulate`] into an existing result, reusing its storage: after the first run with a
/// given `out`, a run without recording allocates nothing (design studies run this in a loop).
pub fn simulate_into(
    job: &PreparedJump,
    sw: &mut SimWorkspace,
    record: bool,
    out: &mut JumpResult,
) -> Result<(), SimError> {
    let run = Run::new(job, sw.rw.layout);
    let mut stats = IntegratorStats {
        min_step: f64::INFINITY,
        ..Default::default()
    };
    reset(&run, job, sw);
    let mut events = std::mem::take(&mut out.events);
    events.clear();
    start_modes(&run, sw, &mut events, &mut stats)?;
    let mut metrics = Metrics::start(&run, job, sw, out);
    let mut samples = std::mem::take(&mut out.samples);
    samples.clear();
    let mut next_out = if record {
        record_start(sw, &mut samples, run.scenario)
    } else {
        0.0
    };
    let mut had_flight = sw.modes.in_flight();
    let (mut t, mut h) = (0.0, run.first_step());
    let (mut end, mut apex_time) = (EndReason::TimeLimit, None);
    guards(&run, sw, true);
    while t < run.scenario.time_limit - 1e-12 {
        let t_switch = next_valve_switch(run.robot, t);
        let limit = (t_switch - t).min(run.scenario.time_limit - t);
        if stats.steps + stats.rejected >= MAX_STEPS {
            return Err(SimError::Stalled {
                time: t,
                steps: stats.steps + stats.rejected,
                step: h,
                events: events.len(),
            });
        }
        let taken = accepted_step(&run, sw, t, &mut h, limit, &mut stats)?;
        let cut = cut_at_event(&run, sw, t, taken, had_flight, &mut stats)?;
        if record {
            next_out = record_step(&run, sw, &mut samples, t, cut.step, cut.until, next_out);
        }
        if cut.apex {
            stop_inside_step(&run, sw, t, cut.step, cut.until, &mut stats)?;
        }
        let (hs, crossing) = (cut.until, cut.crossing);
        t += hs;
        std::mem::swap(&mut sw.y, &mut sw.y_new);
        std::mem::swap(&mut sw.f0, &mut sw.f_new);
        metrics.after_step(&run, sw, hs, t, &mut stats);
        let mut stop = false;
        if let Some(c) = crossing {
            match on_event(&run, sw, c.guard, t, had_flight, &mut events, &mut stats)? {
                Switched::Apex => (end, apex_time, stop) = (EndReason::Apex, Some(t), true),
                Switched::Landed => (end, stop) = (EndReason::Landing, true),
                Switched::Modes => had_flight |= sw.modes.in_flight(),
            }
            metrics.after_switch(sw);
        }
        if !stop && t_switch <= t + 1e-15 {
            // A valve switched at the end of this step: re-evaluate with the new valve state.
            eval_state(&run, sw, t, &mut stats)?;
        }
        guards(&run, sw, true);
        if metrics.fallen(sw) {
            (end, stop) = (EndReason::Fell, true);
        }
        if stop {
            break;
        }
    }
    metrics.finish(&run, job, sw, out, (end, t, apex_time), events, samples, stats);
    Ok(())
}

/// Where a step ends after looking for events in it.
struct Cut {
    /// The step whose dense output is current (the one taken, or the real step to an event), s.
    step: f64,
    /// Where the run continues from: the end of `step`, or the apex inside it, s.
    until: f64,
    /// The guard that crossed, if any.
    crossing: Option<Crossing>,
    /// Whether that guard is the apex (the run stops inside `step`, on its dense output).
    apex: bool,
}

/// Look for a guard crossing in the step (t, t + `taken`) and locate it: a contact event by a
/// real step to just past it, the apex on the dense output.
fn cut_at_event(
    run: &Run,
    sw: &mut SimWorkspace,
    t: f64,
    taken: f64,
    had_flight: bool,
    stats: &mut IntegratorStats,
) -> Result<Cut, SimError> {
    guards(run, sw, false);
    let crossing = first_crossing(run, sw, had_flight);
    let apex = crossing.is_some_and(|c| c.guard == sw.guards_new.len() - 1);
    let (step, until) = match crossing {
        Some(_) if apex => (taken, locate_apex(run, sw, t, taken, stats)?),
        Some(Crossing { guard }) => {
            let hs = locate_event(run, sw, t, taken, guard, stats)?;
            (hs, hs)
        }
        None => (taken, taken),
    };
    Ok(Cut {
        step,
        until,
        crossing,
        apex,
    })
}

/// Start state: the job's initial state, no warm starts (so a result never depends on what ran
/// before in this workspace, bit-identical whatever the thread scheduling), the start contacts.
fn reset(run: &Run, job: &PreparedJump, sw: &mut SimWorkspace) {
    let layout = run.layout;
    for i in 0..layout.len() {
        sw.atol[i] = if i >= layout.muscles() {
            // A muscle's or the tank's natural scale: its initial air mass.
            run.rtol * job.y0[i].abs().max(1e-9)
        } else {
            // 1 m, 1 rad, 1 m/s, 1 rad/s.
            run.rtol
        };
    }
    sw.y.copy_from_slice(&job.y0);
    for a in sw.rw.actuators.iter_mut() {
        *a = ActuatorOutput::default();
    }
    sw.modes.reset(job.start_held, run.mu);
    sw.armed.fill(false);
}

/// The earliest valve switch after `t`, s (infinite if none).
fn next_valve_switch(robot: &Robot, t: f64) -> f64 {
    robot
        .actuation
        .actuators
        .iter()
        .filter_map(|a| a.valve.next_switch_after(t))
        .fold(f64::INFINITY, f64::min)
}

/// Record the start sample; returns the next output time.
fn record_start(sw: &SimWorkspace, samples: &mut Vec<Sample>, sc: &Scenario) -> f64 {
    samples.push(Sample {
        time: 0.0,
        modes: sw.modes.modes().to_vec(),
        y: sw.y.clone(),
    });
    sc.output_interval
}

/// Record the output samples of the step (t, t + hs) up to t + `until` from its dense output;
/// returns the next output time.
fn record_step(run: &Run, sw: &SimWorkspace, samples: &mut Vec<Sample>, t: f64, hs: f64, until: f64, next: f64) -> f64 {
    let sc = run.scenario;
    let mut next_out = next;
    while next_out <= t + until + 1e-12 && next_out <= sc.time_limit + 1e-12 {
        let theta = ((next_out - t) / hs).clamp(0.0, 1.0);
        let mut y = vec![0.0; sw.y.len()];
        interpolate(run, sw, hs, theta, &mut y);
        samples.push(Sample {
            time: next_out,
            modes: sw.modes.modes().to_vec(),
            y,
        });
        next_out += sc.output_interval;
    }
    next_out
}

/// End the step (t, t + hs) at t + `at` (the apex), on its dense output: `sw.y_new` and
/// `sw.f_new` become the state there and its derivative (one evaluation, no further step).
fn stop_inside_step(
    run: &Run,
    sw: &mut SimWorkspace,
    t: f64,
    hs: f64,
    at: f64,
    stats: &mut IntegratorStats,
) -> Result<(), SimError> {
    let mut y = std::mem::take(&mut sw.y_try);
    interpolate(run, sw, hs, at / hs, &mut y);
    sw.y_new.copy_from_slice(&y);
    sw.y_try = y;
    super::step::eval_new(run, sw, t, at, stats)
}

/// Whether the scenario stops at the first touchdown after a flight.
pub(super) fn stops_at_landing(run: &Run, had_flight: bool) -> bool {
    had_flight && run.scenario.end == EndCondition::Landing
}
