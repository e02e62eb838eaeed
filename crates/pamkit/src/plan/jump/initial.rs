//! Initializing the trajectory graph as the thesis does (§5.2): simulate a jump with default
//! valve times, split it into contact phases at the liftoff events, and take every knot's
//! state — rigid body, pneumatics, muscles — from that trajectory.

use super::PlanError;
use super::assemble::Collocation;
use super::mesh::{equidistribute, interval_errors, knot_shares, uniform};
use crate::actuation::{ActuatorOutput, Switching};
use crate::model::{RobotWorkspace, robot_derivative};
use crate::multibody::Workspace;
use crate::plan::factors::rigid::knot::{KnotState, fill_knot};
use crate::sim::{
    ContactEventKind, EndCondition, EndReason, Friction, JumpResult, PreparedJump, SimWorkspace, simulate,
};

/// One contact phase of the plan: which contacts are held, and its knots.
#[derive(Debug, Clone, PartialEq)]
pub struct Phase {
    /// Contacts held (model contact indices).
    pub held: Vec<usize>,
    /// Start and end time in the initial trajectory, s.
    pub span: (f64, f64),
    /// Each knot-to-knot step's share of the phase duration (they sum to 1; knots = steps + 1,
    /// the last shared with the next phase; two equal steps per interval for Hermite–Simpson).
    pub shares: Vec<f64>,
}

impl Phase {
    /// Knot-to-knot steps in the phase.
    pub fn steps(&self) -> usize {
        self.shares.len()
    }

    /// The knot times of the phase from its start `t0` over `duration`, s (steps + 1 of them).
    pub fn knot_times(&self, t0: f64, duration: f64) -> Vec<f64> {
        let mut t = Vec::with_capacity(self.shares.len() + 1);
        let mut acc = 0.0;
        t.push(t0);
        for (k, s) in self.shares.iter().enumerate() {
            acc += s;
            // The last knot is the phase's end exactly, whatever the rounding of the shares.
            t.push(if k + 1 == self.shares.len() {
                t0 + duration
            } else {
                t0 + duration * acc
            });
        }
        t
    }
}

/// Everything one knot needs, from the simulated trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct KnotInit {
    /// Time, s.
    pub time: f64,
    /// Phase index.
    pub phase: usize,
    /// Simulator state vector at this time.
    pub y: Vec<f64>,
    /// Rigid-body variables.
    pub rigid: KnotState,
    /// Per actuator: pressures, flows, contraction, force, torque.
    pub actuators: Vec<ActuatorOutput>,
    /// Tank air mass, kg.
    pub tank_mass: f64,
    /// Tank pressure, Pa absolute.
    pub tank_pressure: f64,
}

/// The phases of a simulated jump up to `end` (its apex, or its first touchdown for a plan
/// that runs to the landing, [`plan_end`]): all contacts held, then each liftoff ends a phase
/// (simultaneous liftoffs within `merge` seconds count as one); `steps` equal steps each.
pub fn phases_of(
    result: &JumpResult,
    n_contacts: usize,
    steps: usize,
    merge: f64,
    end: f64,
) -> Result<Vec<Phase>, PlanError> {
    let mut held: Vec<usize> = (0..n_contacts).collect();
    let mut phases = Vec::new();
    let mut start = 0.0;
    let mut i = 0;
    let events: Vec<_> = result
        .events
        .iter()
        .filter(|e| e.time < end && matches!(e.kind, ContactEventKind::Liftoff | ContactEventKind::Touchdown))
        .collect();
    while i < events.len() {
        let e = events[i];
        if e.kind == ContactEventKind::Touchdown {
            return Err(PlanError::Initialization(format!(
                "the initial jump touches down again at {:.1} ms, before the plan's end at {:.1} ms: only liftoff sequences are planned",
                e.time * 1e3,
                end * 1e3
            )));
        }
        let t = e.time;
        let mut lifted = vec![e.contact];
        while i + 1 < events.len() && events[i + 1].time - t <= merge && events[i + 1].kind == ContactEventKind::Liftoff
        {
            i += 1;
            lifted.push(events[i].contact);
        }
        phases.push(Phase {
            held: held.clone(),
            span: (start, t),
            shares: uniform(steps),
        });
        held.retain(|c| !lifted.contains(c));
        start = t;
        i += 1;
    }
    if phases.is_empty() {
        return Err(PlanError::Initialization(
            "the initial simulation never lifts off".into(),
        ));
    }
    phases.push(Phase {
        held,
        span: (start, end),
        shares: uniform(steps),
    });
    Ok(phases)
}

/// Split the last phase (the flight) at `apex` into a rising and a falling flight phase of
/// `steps` equal steps each.
fn split_at(phases: &mut Vec<Phase>, apex: Option<f64>, steps: usize) -> Result<(), PlanError> {
    let last = phases.last_mut().ok_or(PlanError::NoKnots)?;
    let apex = apex
        .filter(|&t| last.held.is_empty() && t > last.span.0 && t < last.span.1)
        .ok_or_else(|| {
            PlanError::Initialization("the initial jump has no apex inside its flight to split at".into())
        })?;
    let fall = Phase {
        held: Vec::new(),
        span: (apex, last.span.1),
        shares: uniform(steps),
    };
    last.span.1 = apex;
    phases.push(fall);
    Ok(())
}

/// When a plan of the simulated `result` ends, s: at its first flight's touchdown when
/// `to_touchdown` (a forward jump's plan), else at its apex.
pub fn plan_end(result: &JumpResult, to_touchdown: bool) -> Result<f64, PlanError> {
    let end = if to_touchdown {
        result.flights.first().and_then(|f| f.touchdown)
    } else {
        result.apex_time
    };
    end.ok_or_else(|| {
        PlanError::Initialization(format!(
            "the initial simulation did not reach {} (ended: {:?}); the default valve times must produce a jump",
            if to_touchdown {
                "a touchdown after its flight"
            } else {
                "an apex"
            },
            result.end
        ))
    })
}

/// Liftoffs closer than this count as one (s): a phase of a fraction of a millisecond (one foot
/// of an asymmetric robot leaving 0.4 ms before the other) is below what the graph's phase
/// durations resolve, and holding the early foot that long changes the jump by micrometres.
pub const LIFTOFF_MERGE: f64 = 2e-3;

/// How the initial knots are laid out: intervals per phase, the collocation method, and how
/// many refinement passes move the intervals to where the method's error is (0: uniform).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshPlan {
    /// Collocation intervals per phase.
    pub intervals: usize,
    /// The collocation method.
    pub method: Collocation,
    /// Equidistribution passes ([`super::mesh`]).
    pub passes: usize,
    /// Split a flight that runs on to the touchdown at its apex (two flight phases, the apex
    /// a knot), for a forward jump with a height goal.
    pub split_at_apex: bool,
}

/// Simulate `job` with its feet pinned (as the graph pins them) — to its apex, or to its first
/// touchdown when the scenario ends at the landing — cut it into phases of
/// `mesh.intervals` intervals each, place the intervals by [`super::mesh`] refinement on the
/// simulated trajectory, and fill every knot.
pub fn initial_knots(job: &PreparedJump, mesh: MeshPlan) -> Result<(Vec<Phase>, Vec<KnotInit>, JumpResult), PlanError> {
    let robot = &job.robot;
    let mut fine = job.clone();
    fine.scenario.friction = Friction::Pinned;
    fine.scenario.output_interval = fine.scenario.output_interval.min(2.5e-4);
    let mut sw = SimWorkspace::new(robot);
    let result = simulate(&fine, &mut sw, true).map_err(|source| PlanError::Simulation {
        stage: "initial",
        source,
    })?;
    if result.end == EndReason::Fell {
        return Err(PlanError::Initialization("the initial simulation falls over".into()));
    }
    let steps = mesh.method.knot_steps(mesh.intervals);
    let end = plan_end(&result, job.scenario.end == EndCondition::Landing)?;
    let mut phases = phases_of(&result, robot.model.contacts.len(), steps, LIFTOFF_MERGE, end)?;
    if mesh.split_at_apex {
        split_at(&mut phases, result.flights.first().map(|f| f.apex_time), steps)?;
    }
    let mut knots = sample_knots(job, &result, &phases)?;
    let mut intervals: Vec<Vec<f64>> = phases.iter().map(|_| uniform(mesh.intervals)).collect();
    for _ in 0..mesh.passes {
        let mut start = 0;
        for (p, phase) in phases.iter_mut().enumerate() {
            let end = start + phase.steps();
            let errors = interval_errors(&knots[start..=end], mesh.method);
            intervals[p] = equidistribute(&intervals[p], &errors, mesh.method);
            phase.shares = knot_shares(&intervals[p], mesh.method);
            start = end;
        }
        knots = sample_knots(job, &result, &phases)?;
    }
    Ok((phases, knots, result))
}

/// Every knot of `phases`, filled from the simulated `result`.
fn sample_knots(job: &PreparedJump, result: &JumpResult, phases: &[Phase]) -> Result<Vec<KnotInit>, PlanError> {
    let robot = &job.robot;
    let mut rw = RobotWorkspace::new(robot);
    let mut ws = Workspace::new(&robot.model);
    let mut dy = vec![0.0; job.y0.len()];
    let mut knots = Vec::new();
    for (p, phase) in phases.iter().enumerate() {
        let first = if p == 0 { 0 } else { 1 };
        let times = phase.knot_times(phase.span.0, phase.span.1 - phase.span.0);
        for (k, &t) in times.iter().enumerate().skip(first) {
            // A knot on a phase boundary belongs to the phase that ends there.
            let held = if k == 0 && p > 0 {
                &phases[p - 1].held
            } else {
                &phase.held
            };
            let layout = rw.layout;
            let y = state_at(result, t, &layout, &mut |time, y, dy| {
                robot_derivative(robot, &mut rw, time, Switching::Hard, y, held, &[], dy)
                    .map(|_| ())
                    .map_err(|source| PlanError::InitialDynamics {
                        time_ms: time * 1e3,
                        source,
                    })
            })?;
            robot_derivative(robot, &mut rw, t, Switching::Hard, &y, held, &[], &mut dy).map_err(|source| {
                PlanError::InitialDynamics {
                    time_ms: t * 1e3,
                    source,
                }
            })?;
            let forces: Vec<f64> = rw.ws.contact_force.as_slice().to_vec();
            let qdd: Vec<f64> = rw.ws.qdd.as_slice().to_vec();
            let rigid =
                fill_knot(&robot.model, &mut ws, &rw.config, &rw.v, &qdd, held, &forces).map_err(PlanError::Rigid)?;
            let tank_mass = y[rw.layout.tank()];
            knots.push(KnotInit {
                time: t,
                phase: if k == 0 && p > 0 { p - 1 } else { p },
                y,
                rigid,
                actuators: rw.actuators.clone(),
                tank_mass,
                tank_pressure: robot.actuation.tank.pressure(&robot.actuation.gas, tank_mass),
            });
        }
    }
    Ok(knots)
}

/// `rate(t, y, dy)`: the state derivative dy at (t, y).
type StateRate<'a> = dyn FnMut(f64, &[f64], &mut [f64]) -> Result<(), PlanError> + 'a;

/// The simulated state at time `t`: the cubic Hermite interpolant between the recorded samples
/// around it, with the state derivatives `rate(t, y, dy)` at both (fourth-order, so the knots
/// carry the simulator's accuracy rather than a linear interpolation's 10⁻⁷ floor that would
/// hide Hermite–Simpson's defects); the quaternion renormalized.
fn state_at(
    result: &JumpResult,
    t: f64,
    layout: &crate::model::StateLayout,
    rate: &mut StateRate<'_>,
) -> Result<Vec<f64>, PlanError> {
    let s = &result.samples;
    if s.is_empty() {
        return Err(PlanError::Initialization(
            "the initial simulation recorded no samples".into(),
        ));
    }
    let i = s.partition_point(|x| x.time <= t);
    let mut y = if i == 0 {
        s[0].y.clone()
    } else if i >= s.len() {
        s[s.len() - 1].y.clone()
    } else {
        let (a, b) = (&s[i - 1], &s[i]);
        let h = b.time - a.time;
        if h <= 0.0 {
            a.y.clone()
        } else {
            let (mut da, mut db) = (vec![0.0; a.y.len()], vec![0.0; b.y.len()]);
            rate(a.time, &a.y, &mut da)?;
            rate(b.time, &b.y, &mut db)?;
            let w = (t - a.time) / h;
            let (w2, w3) = (w * w, w * w * w);
            let (h00, h10, h01, h11) = (
                2.0 * w3 - 3.0 * w2 + 1.0,
                w3 - 2.0 * w2 + w,
                3.0 * w2 - 2.0 * w3,
                w3 - w2,
            );
            (0..a.y.len())
                .map(|k| h00 * a.y[k] + h10 * h * da[k] + h01 * b.y[k] + h11 * h * db[k])
                .collect()
        }
    };
    layout.normalize(&mut y);
    Ok(y)
}
