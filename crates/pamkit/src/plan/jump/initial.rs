//! Initializing the trajectory graph as the thesis does (§5.2): simulate a jump with default
//! valve times, split it into contact phases at the liftoff events, and take every knot's
//! state — rigid body, pneumatics, muscles — from that trajectory.

use super::PlanError;
use crate::actuation::{ActuatorOutput, Switching};
use crate::model::{RobotWorkspace, robot_derivative};
use crate::multibody::Workspace;
use crate::plan::factors::rigid::knot::{KnotState, fill_knot};
use crate::sim::{ContactEventKind, EndReason, Friction, JumpResult, PreparedJump, SimWorkspace, simulate};

/// One contact phase of the plan: which contacts are held, and its knots.
#[derive(Debug, Clone, PartialEq)]
pub struct Phase {
    /// Contacts held (model contact indices).
    pub held: Vec<usize>,
    /// Start and end time in the initial trajectory, s.
    pub span: (f64, f64),
    /// Steps in the phase (knots = steps + 1, the last shared with the next phase).
    pub steps: usize,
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

/// The phases of a simulated jump up to its apex: all contacts held, then each liftoff ends a
/// phase (simultaneous liftoffs within `merge` seconds count as one).
pub fn phases_of(result: &JumpResult, n_contacts: usize, steps: usize, merge: f64) -> Result<Vec<Phase>, PlanError> {
    let apex = result.apex_time.ok_or_else(|| {
        PlanError::Initialization(format!(
            "the initial simulation did not reach an apex (ended: {:?}); the default valve times must produce a jump",
            result.end
        ))
    })?;
    let mut held: Vec<usize> = (0..n_contacts).collect();
    let mut phases = Vec::new();
    let mut start = 0.0;
    let mut i = 0;
    let events: Vec<_> = result
        .events
        .iter()
        .filter(|e| e.time < apex && matches!(e.kind, ContactEventKind::Liftoff | ContactEventKind::Touchdown))
        .collect();
    while i < events.len() {
        let e = events[i];
        if e.kind == ContactEventKind::Touchdown {
            return Err(PlanError::Initialization(format!(
                "the initial jump touches down again at {:.1} ms before its apex: only liftoff sequences are planned",
                e.time * 1e3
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
            steps,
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
        span: (start, apex),
        steps,
    });
    Ok(phases)
}

/// Simulate `job` with its feet pinned (as the graph pins them), cut it into phases of `steps`
/// steps each and fill every knot.
pub fn initial_knots(job: &PreparedJump, steps: usize) -> Result<(Vec<Phase>, Vec<KnotInit>, JumpResult), PlanError> {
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
    let phases = phases_of(&result, robot.model.contacts.len(), steps, 1e-4)?;
    let mut rw = RobotWorkspace::new(robot);
    let mut ws = Workspace::new(&robot.model);
    let mut dy = vec![0.0; job.y0.len()];
    let mut knots = Vec::new();
    for (p, phase) in phases.iter().enumerate() {
        let first = if p == 0 { 0 } else { 1 };
        for k in first..=phase.steps {
            let t = phase.span.0 + (phase.span.1 - phase.span.0) * k as f64 / phase.steps as f64;
            let y = state_at(&result, t, &rw.layout)?;
            // A knot on a phase boundary belongs to the phase that ends there.
            let held = if k == 0 && p > 0 {
                &phases[p - 1].held
            } else {
                &phase.held
            };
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
    Ok((phases, knots, result))
}

/// The simulated state at time `t`, linear between recorded samples (quaternion renormalized).
fn state_at(result: &JumpResult, t: f64, layout: &crate::model::StateLayout) -> Result<Vec<f64>, PlanError> {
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
        let w = if b.time > a.time {
            (t - a.time) / (b.time - a.time)
        } else {
            0.0
        };
        a.y.iter().zip(&b.y).map(|(u, v)| u + w * (v - u)).collect()
    };
    layout.normalize(&mut y);
    Ok(y)
}
