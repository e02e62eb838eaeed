//! The hybrid jump simulation: integrate the robot in its current contact mode, split steps
//! at valve switches, locate contact events inside a step, and switch modes (thesis §5.1.2:
//! liftoff when a foot's normal force reaches zero, touchdown when its height does, with a
//! perfectly plastic impact; plus Coulomb stick–slip, see the `switching` step).

use super::contact_state::ContactModes;
use super::events::{Crossing, PER_CONTACT, first_crossing, guards, locate_apex, locate_event};
use super::health;
use super::integrator::StepBuffers;
use super::metrics::Metrics;
use super::prepare::PreparedJump;
use super::result::{EndReason, Impact, IntegratorStats, JumpResult, MAX_STEPS, Sample, SimError};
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
    /// The run's touchdown impacts so far.
    pub(super) impacts: Vec<Impact>,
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
            impacts: Vec::new(),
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
    /// Steps (accepted and rejected) after which the run counts as stalled: [`MAX_STEPS`], or
    /// twice a fixed-step run's own count if that is more.
    pub max_steps: usize,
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
        let own = if fixed { 2.0 * sc.time_limit / max_step } else { 0.0 };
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
            max_steps: MAX_STEPS.max(own.min(1e12) as usize),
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
    simulate_with_progress(job, sw, record, out, &mut |_| {})
}

/// Steps between two calls of a run's progress callback.
const PROGRESS_EVERY: usize = 256;

/// [`simulate_into`], calling `progress` with the simulated time (s) every few hundred steps,
/// for front ends that show a progress bar on long runs.
pub fn simulate_with_progress(
    job: &PreparedJump,
    sw: &mut SimWorkspace,
    record: bool,
    out: &mut JumpResult,
    progress: &mut dyn FnMut(f64),
) -> Result<(), SimError> {
    let run = Run::new(job, sw.rw.layout);
    let mut stats = IntegratorStats::starting();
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
        if stats.steps + stats.rejected >= run.max_steps {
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
        metrics.flight_top_in_step(&run, sw, t, cut.step, cut.until);
        if cut.apex {
            stop_inside_step(&run, sw, t, cut.step, cut.until, &mut stats)?;
        }
        let (hs, crossing) = (cut.until, cut.crossing);
        t += hs;
        std::mem::swap(&mut sw.y, &mut sw.y_new);
        std::mem::swap(&mut sw.f0, &mut sw.f_new);
        checkpoint(&run, &sw.y, t, stats.steps, progress)?;
        metrics.after_step(&run, sw, hs, t, &mut stats);
        let mut stop = false;
        if let Some(c) = crossing {
            match on_event(&run, sw, c.guard, t, had_flight, &mut events, &mut stats)? {
                Switched::Apex => (end, apex_time, stop) = (EndReason::Apex, Some(t), true),
                Switched::Landed => (end, stop) = (EndReason::Landing, true),
                Switched::Modes => had_flight |= sw.modes.in_flight(),
            }
            metrics.after_switch(&run, sw, t);
        }
        if !stop && t_switch <= t + 1e-15 {
            // A valve switched at the end of this step: re-evaluate with the new valve state.
            eval_state(&run, sw, t, &mut stats)?;
        }
        guards(&run, sw, true);
        if metrics.fallen(&run, sw) {
            (end, stop) = (EndReason::Fell, true);
        } else if run.scenario.end == EndCondition::Rest && metrics.at_rest(&run, sw, t, had_flight) {
            (end, stop) = (EndReason::Rest, true);
        }
        if stop {
            break;
        }
    }
    metrics.finish(&run, job, sw, out, (end, t, apex_time), events, samples, stats);
    health::check_run(&run, out)
}

/// After each step: the state is finite, and every [`PROGRESS_EVERY`] steps `progress` hears
/// the time reached.
fn checkpoint(run: &Run, y: &[f64], t: f64, steps: usize, progress: &mut dyn FnMut(f64)) -> Result<(), SimError> {
    health::check_finite(run, y, t)?;
    if steps.is_multiple_of(PROGRESS_EVERY) {
        progress(t);
    }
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
    sw.impacts.clear();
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

#[cfg(test)]
pub(super) mod fixture {
    //! Test fixtures: the built-in robot's default jump set up the way [`simulate_into`] sets
    //! it up, a driver that steps it the way the run does, and an independent reference.

    use super::*;
    use crate::sim::events::{first_crossing, locate_event};
    use crate::sim::integrator::error_norm;
    use crate::sim::result::ContactEvent;
    use crate::sim::switching::Switched;

    /// The default jump of the built-in robot, with `edit` applied to its scenario.
    pub(in crate::sim) fn job(edit: impl FnOnce(&mut Scenario)) -> PreparedJump {
        let robot = Robot::jumping_robot().expect("built-in robot");
        let joints: Vec<String> = robot.actuation.actuators.iter().map(|a| a.name.clone()).collect();
        let names: Vec<&str> = joints.iter().map(String::as_str).collect();
        let mut sc = Scenario::default_jump(&names);
        edit(&mut sc);
        crate::sim::prepare::prepare(&robot, &sc).expect("scenario fits the robot")
    }

    /// A run in progress, stepped as [`simulate_into`] steps it.
    pub(in crate::sim) struct Driver {
        pub t: f64,
        pub h: f64,
        pub had_flight: bool,
        pub events: Vec<ContactEvent>,
        pub stats: IntegratorStats,
        pub metrics: Metrics,
    }

    /// Set a run up as [`simulate_into`] does (reset, start modes, metrics, old guards).
    pub(in crate::sim) fn start<'a>(job: &'a PreparedJump, sw: &mut SimWorkspace) -> (Run<'a>, Driver) {
        let run = Run::new(job, sw.rw.layout);
        let mut stats = IntegratorStats::starting();
        reset(&run, job, sw);
        let mut events = Vec::new();
        start_modes(&run, sw, &mut events, &mut stats).expect("start modes settle");
        let mut out = JumpResult::empty();
        let metrics = Metrics::start(&run, job, sw, &mut out);
        guards(&run, sw, true);
        let (t, h, had_flight) = (0.0, run.first_step(), sw.modes.in_flight());
        let d = Driver {
            t,
            h,
            had_flight,
            events,
            stats,
            metrics,
        };
        (run, d)
    }

    impl Driver {
        /// One accepted step from `t` (to at most the next valve switch), its guards in
        /// `sw.guards_new`: the step taken, s.
        pub fn try_step(&mut self, run: &Run, sw: &mut SimWorkspace) -> f64 {
            let limit = (next_valve_switch(run.robot, self.t) - self.t).min(run.scenario.time_limit - self.t);
            let taken = accepted_step(run, sw, self.t, &mut self.h, limit, &mut self.stats).expect("step");
            guards(run, sw, false);
            taken
        }

        /// Continue from the end `hs` into the step (state `sw.y_new`) as the run does, with the
        /// mode switch of guard `crossing` if any.
        pub fn accept(
            &mut self,
            run: &Run,
            sw: &mut SimWorkspace,
            hs: f64,
            crossing: Option<usize>,
        ) -> Option<Switched> {
            let t_switch = next_valve_switch(run.robot, self.t);
            self.t += hs;
            std::mem::swap(&mut sw.y, &mut sw.y_new);
            std::mem::swap(&mut sw.f0, &mut sw.f_new);
            self.metrics.after_step(run, sw, hs, self.t, &mut self.stats);
            let switched = crossing.map(|g| {
                let s = on_event(run, sw, g, self.t, self.had_flight, &mut self.events, &mut self.stats);
                let s = s.expect("mode switch");
                self.had_flight |= s == Switched::Modes && sw.modes.in_flight();
                self.metrics.after_switch(run, sw, self.t);
                s
            });
            if t_switch <= self.t + 1e-15 {
                eval_state(run, sw, self.t, &mut self.stats).expect("evaluation");
            }
            guards(run, sw, true);
            switched
        }

        /// Step as the run does until a step crosses a guard that `want` accepts; that step is
        /// left as taken (not cut, not accepted): its size and the guard.
        pub fn advance_to(
            &mut self,
            run: &Run,
            sw: &mut SimWorkspace,
            want: impl Fn(&SimWorkspace, usize) -> bool,
        ) -> (f64, usize) {
            loop {
                assert!(self.t < run.scenario.time_limit - 1e-12, "no such crossing in time");
                let taken = self.try_step(run, sw);
                match first_crossing(run, sw, self.had_flight) {
                    Some(c) if want(sw, c.guard) => return (taken, c.guard),
                    Some(c) => {
                        let hs = locate_event(run, sw, self.t, taken, c.guard, &mut self.stats).expect("located");
                        self.accept(run, sw, hs, Some(c.guard));
                    }
                    None => {
                        self.accept(run, sw, taken, None);
                    }
                }
            }
        }
    }

    /// The state `to` s after the start (t, `sw.y`, `sw.f0`) by many steps at a tolerance of
    /// 1e-11 (valves read at each step's start, as the run reads them).
    pub(in crate::sim) fn reference(run: &Run, sw: &SimWorkspace, t: f64, to: f64) -> Vec<f64> {
        let tight = Run { rtol: 1e-11, ..*run };
        let mut s = sw.clone();
        for a in &mut s.atol {
            *a *= tight.rtol / run.rtol;
        }
        let (mut done, mut h, mut stats) = (0.0, to / 16.0, IntegratorStats::default());
        while done < to {
            let hs = accepted_step(&tight, &mut s, t + done, &mut h, to - done, &mut stats).expect("step");
            done = if to - (done + hs) < 1e-15 { to } else { done + hs };
            std::mem::swap(&mut s.y, &mut s.y_new);
            std::mem::swap(&mut s.f0, &mut s.f_new);
        }
        s.y
    }

    /// Weighted RMS distance of `a` from `b` in the run's own tolerance units (the norm its step
    /// control keeps at most 1).
    pub(in crate::sim) fn tolerance_units(run: &Run, sw: &SimWorkspace, a: &[f64], b: &[f64]) -> f64 {
        let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).collect();
        error_norm(&d, a, b, &sw.atol, run.rtol)
    }

    /// Kinetic energy of the robot in state `y`, J.
    pub(in crate::sim) fn kinetic(run: &Run, y: &[f64]) -> f64 {
        let model = &run.robot.model;
        let (mut ws, mut config) = (crate::multibody::Workspace::new(model), model.neutral());
        run.layout.configuration(y, &mut config);
        let v = &y[run.layout.v()..run.layout.v() + run.layout.nv];
        crate::multibody::forward_velocity(model, &mut ws, &config, v);
        crate::multibody::kinetic_energy(model, &ws)
    }
}

#[cfg(test)]
mod tests {
    use super::fixture::{Driver, job, reference, start, tolerance_units};
    use super::*;

    /// Step the default jump past 50 ms (the push is under way).
    fn pushing<'a>(job: &'a PreparedJump, sw: &mut SimWorkspace) -> (Run<'a>, Driver) {
        let (run, mut d) = start(job, sw);
        while d.t < 0.05 {
            let hs = d.try_step(&run, sw);
            d.accept(&run, sw, hs, None);
        }
        (run, d)
    }

    #[test]
    fn record_start_keeps_the_start_state_and_asks_for_the_next_interval() {
        let job = job(|_| {});
        let mut sw = SimWorkspace::new(&job.robot);
        let (run, _) = start(&job, &mut sw);
        let mut samples = Vec::new();
        assert_eq!(
            record_start(&sw, &mut samples, run.scenario),
            run.scenario.output_interval
        );
        assert_eq!(samples.len(), 1);
        assert_eq!((samples[0].time, &samples[0].y), (0.0, &job.y0));
        assert_eq!(samples[0].held(), job.start_held);
    }

    #[test]
    fn record_step_samples_the_step_at_the_requested_times() {
        let job = job(|_| {});
        let mut sw = SimWorkspace::new(&job.robot);
        let (run, mut d) = pushing(&job, &mut sw);
        let dt = run.scenario.output_interval;
        d.h = 4.5 * dt;
        let taken = d.try_step(&run, &mut sw);
        let next = (d.t / dt).floor() * dt + dt;
        let mut samples = Vec::new();
        let after = record_step(&run, &sw, &mut samples, d.t, taken, taken, next);
        assert!(samples.len() >= 2, "a {taken} s step holds several 1-ms samples");
        for (k, s) in samples.iter().enumerate() {
            assert!((s.time - (next + k as f64 * dt)).abs() < 1e-12);
            assert!(s.time > d.t && s.time <= d.t + taken + 1e-12);
            let exact = reference(&run, &sw, d.t, s.time - d.t);
            let e = tolerance_units(&run, &sw, &s.y, &exact);
            assert!(
                e < 1.0,
                "sample at {} s off the trajectory by {e} tolerance units",
                s.time
            );
        }
        assert!(
            after > d.t + taken && after - dt <= d.t + taken + 1e-12,
            "next output {after}"
        );
        // Cut at half the step: only the samples up to there.
        let mut half = Vec::new();
        record_step(&run, &sw, &mut half, d.t, taken, 0.5 * taken, next);
        assert!(!half.is_empty() && half.len() < samples.len());
        assert!(half.iter().all(|s| s.time <= d.t + 0.5 * taken + 1e-12));
        assert_eq!(half[..], samples[..half.len()]);
    }

    #[test]
    fn a_recorded_run_has_one_sample_per_output_interval() {
        let job = job(|_| {});
        let res = simulate(&job, &mut SimWorkspace::new(&job.robot), true).unwrap();
        let dt = job.scenario.output_interval;
        assert_eq!(res.samples.len(), (res.end_time / dt + 1e-9).floor() as usize + 1);
        for (k, s) in res.samples.iter().enumerate() {
            assert!((s.time - k as f64 * dt).abs() < 1e-9, "sample {k} at {} s", s.time);
        }
    }

    /// Cut every step of the default jump until the apex and check what each cut keeps.
    #[test]
    fn cut_at_event_keeps_a_quiet_step_and_ends_an_eventful_one_past_its_crossing() {
        let job = job(|_| {});
        let mut sw = SimWorkspace::new(&job.robot);
        let (run, mut d) = start(&job, &mut sw);
        let apex_guard = sw.guards_new.len() - 1;
        let mut contact_events = 0;
        loop {
            assert!(d.t < run.scenario.time_limit, "no apex");
            let taken = d.try_step(&run, &mut sw);
            let cut = cut_at_event(&run, &mut sw, d.t, taken, d.had_flight, &mut d.stats).unwrap();
            let Some(c) = cut.crossing else {
                assert!(cut.step == taken && cut.until == taken && !cut.apex);
                d.accept(&run, &mut sw, taken, None);
                continue;
            };
            if cut.apex {
                assert_eq!(c.guard, apex_guard);
                assert!(cut.step == taken && cut.until > 0.0 && cut.until <= taken);
                break;
            }
            // A contact event: a real step to just past the crossing.
            assert!(cut.step == cut.until && cut.until > 0.0 && cut.until <= taken);
            assert!(sw.guards_new[c.guard] <= 0.0 && sw.guards_old[c.guard] > 0.0);
            contact_events += 1;
            d.accept(&run, &mut sw, cut.until, Some(c.guard));
        }
        assert!(
            contact_events >= 1 && d.had_flight,
            "the jump lifts off before its apex"
        );
    }

    #[test]
    fn stop_inside_step_ends_on_the_dense_output_with_its_derivative() {
        let job = job(|_| {});
        let mut sw = SimWorkspace::new(&job.robot);
        let (run, mut d) = pushing(&job, &mut sw);
        let taken = d.try_step(&run, &mut sw);
        let at = 0.3 * taken;
        let mut expect = vec![0.0; sw.y.len()];
        crate::sim::step::interpolate(&run, &sw, taken, 0.3, &mut expect);
        stop_inside_step(&run, &mut sw, d.t, taken, at, &mut d.stats).unwrap();
        assert_eq!(sw.y_new, expect);
        let mut f = vec![0.0; sw.y.len()];
        let (y, modes) = (sw.y_new.clone(), sw.modes.clone());
        crate::sim::step::eval(&run, &mut sw.rw, &modes, d.t, &y, &mut f, &mut d.stats).unwrap();
        // Evaluations warm-start from the last one, so they agree to round-off only.
        for (a, b) in sw.f_new.iter().zip(&f) {
            assert!(
                (a - b).abs() <= 1e-12 * b.abs().max(1.0),
                "f_new {a} against f(y_new) {b}"
            );
        }
        let exact = reference(&run, &sw, d.t, at);
        assert!(tolerance_units(&run, &sw, &sw.y_new, &exact) < 1.0);
    }

    #[test]
    fn reset_restores_the_start_whatever_ran_before() {
        let job = job(|_| {});
        let mut sw = SimWorkspace::new(&job.robot);
        let (run, _) = pushing(&job, &mut sw);
        reset(&run, &job, &mut sw);
        assert_eq!(sw.y, job.y0);
        assert_eq!(sw.modes.ground_mask(), job.start_held);
        assert!(sw.armed.iter().all(|a| !a));
        let l = run.layout;
        for i in 0..l.len() {
            let scale = if i >= l.muscles() {
                job.y0[i].abs().max(1e-9)
            } else {
                1.0
            };
            assert_eq!(sw.atol[i], run.rtol * scale, "atol[{i}]");
        }
    }
}
