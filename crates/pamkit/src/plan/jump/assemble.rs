//! Building the jump's trajectory graph (thesis Fig. 5.2): variables for every knot, the
//! rigid-body and joint-torque sub-graphs per knot, collocation between knots, phase
//! durations, valve times, start priors and apex goals.

use super::PlanError;
use super::goal::{TorsoPosition, TorsoTwist, VerticalVelocity};
use super::initial::{KnotInit, MeshPlan, Phase};
use super::valve_windows::{self, Slot};
use crate::actuation::Actuation;
use crate::model::Robot;
use crate::multibody::Model;
use crate::plan::factors::biarticular::{BiarticularTendon, JointTorqueSum, TorqueTerm};
use crate::plan::factors::collocation::{AirConservation, KnotTime};
use crate::plan::factors::ideal_gas::{IdealGas, TankGas};
use crate::plan::factors::joint_torque::JointTorque as ActuatorTorque;
use crate::plan::factors::muscle_force::MuscleForceFactor;
use crate::plan::factors::muscle_volume::MuscleVolumeFactor;
use crate::plan::factors::rigid::collocation::add_knot_collocation;
use crate::plan::factors::rigid::contact::{LiftoffGuard, PinnedFoot, TouchdownGuard};
use crate::plan::factors::rigid::friction_cone::FrictionCone;
use crate::plan::factors::rigid::hermite_simpson::add_interval_collocation;
use crate::plan::factors::rigid::knot::{ContactMode, KnotKeys, PinLevels, add_knot_factors_with};
use crate::plan::factors::tendon::TendonFactor;
use crate::plan::factors::tube_flow::TubeFlow;
use crate::plan::factors::valve_step::{ValveIntervalMass, ValveStepMass};
use crate::plan::factors::windowed_air::{WindowedFlow, WindowedIntervalAir, WindowedStepAir};
use crate::plan::graph::factors::{BetweenScalar, Bounds, Ordering, PriorPose, PriorScalar, PriorVector};
use crate::plan::graph::{Graph, Noise, ScalarKey, Values};
use crate::pneumatics::{ValveAction, tube_mass_flow};

/// How consecutive knots of a phase are tied in time.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Collocation {
    /// Thesis Eq. 5.5: one step per interval, second-order accurate.
    Trapezoidal,
    /// Hermite–Simpson (separated form): each interval has a midpoint knot with its own
    /// dynamics, fourth-order accurate ([`crate::plan::factors::rigid::hermite_simpson`]).
    HermiteSimpson,
}

impl Collocation {
    /// Knot-to-knot steps in a phase of `intervals` collocation intervals.
    pub fn knot_steps(self, intervals: usize) -> usize {
        match self {
            Collocation::Trapezoidal => intervals,
            Collocation::HermiteSimpson => 2 * intervals,
        }
    }

    /// Name for reports.
    pub fn name(self) -> &'static str {
        match self {
            Collocation::Trapezoidal => "trapezoidal",
            Collocation::HermiteSimpson => "Hermite–Simpson",
        }
    }
}

/// Settings of a plan.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanSettings {
    /// Jump height asked for: apex torso height minus the standing height, m (default 0.2 m,
    /// the thesis' jump of Figs. 5.6–5.8).
    pub target_height: f64,
    /// Collocation intervals per phase (Hermite–Simpson adds a midpoint knot to each).
    pub steps_per_phase: usize,
    /// The collocation method.
    pub collocation: Collocation,
    /// Mesh refinement passes on the initial simulation (0: equal intervals).
    pub mesh_passes: usize,
    /// The stance inequalities at every knot of a held foot — normal force ≥ 0 and
    /// |F_t| ≤ μ F_n with this μ — or none (the default: the thesis' pinned feet; with the cone
    /// the planner trades the height goal for it and most targets are missed, see the README).
    pub friction_cone: Option<f64>,
    /// One valve window per joint group (left = right) instead of one per muscle (the thesis'
    /// eight valve times, the default).
    pub symmetric: bool,
    /// Sigmoid time constant of the valves in the graph, s (thesis Eq. 5.13 c_o, c_c; the window
    /// is integrated over each step, so it may be far shorter than a step).
    pub valve_time_constant: f64,
    /// Latest valve close time, s.
    pub horizon: f64,
    /// σ of the physics constraints (in each factor's own units).
    pub constraint_sigma: f64,
    /// σ of the weak tie-break priors, s: each valve opening toward [`Self::sink`], and the
    /// valve groups' close times toward each other.
    pub open_prior_sigma: f64,
    /// When the valves open in the warm start, and where the tie-break prior pulls each
    /// opening, s: 0 for the thesis' squat jump; later for a countermovement, in which the
    /// robot first sinks from its crouch (see [`super::maneuver`]).
    pub sink: f64,
    /// Latest valve opening, s (infinite: only the window's own bounds): a countermovement's
    /// sink time, past which the feet slide out. It bounds each muscle's first window.
    pub latest_opening: f64,
    /// σ of the height goal, m: 10 µm, so a step of the goal-constrained graph meets the goal
    /// instead of trading a millimetre of it against the dynamics' remaining fractions of
    /// their σ (the planner's apex condition has its own, looser σ).
    pub goal_sigma: f64,
    /// A forward jump's goal: the torso's horizontal travel (world +x, negative for −x) from its
    /// start to the first touchdown, m. When set, the plan's last knot is that touchdown
    /// instead of the apex, and [`Self::target_height`] is no goal ([`super::maneuver`]).
    pub travel: Option<f64>,
    /// A forward jump's apex height goal, m above standing (thesis §5.2's height, reached in
    /// the flight to the touchdown, whose apex is then a knot), or none.
    pub travel_height: Option<f64>,
    /// The valve windows of the plan in order per actuator ([`super::valve_windows`]): several
    /// inflate and vent windows per muscle, each with its own times. Empty: the thesis' one
    /// inflate window per actuator.
    pub valve_slots: Vec<Slot>,
}

impl PlanSettings {
    /// The plan's valve windows for `n` actuators: [`Self::valve_slots`], or one inflate window
    /// each.
    pub fn slots(&self, n: usize) -> Vec<Slot> {
        if self.valve_slots.is_empty() {
            valve_windows::single(n)
        } else {
            self.valve_slots.clone()
        }
    }

    /// Knot-to-knot steps per phase.
    pub fn knot_steps(&self) -> usize {
        self.collocation.knot_steps(self.steps_per_phase)
    }

    /// The initial knots' layout.
    pub fn mesh(&self) -> MeshPlan {
        MeshPlan {
            intervals: self.steps_per_phase,
            method: self.collocation,
            passes: self.mesh_passes,
            split_at_apex: self.travel.is_some() && self.travel_height.is_some(),
        }
    }
}

impl Default for PlanSettings {
    fn default() -> Self {
        Self {
            target_height: 0.2,
            steps_per_phase: 10,
            collocation: Collocation::HermiteSimpson,
            mesh_passes: 3,
            friction_cone: None,
            symmetric: false,
            valve_time_constant: 1e-3,
            horizon: 0.4,
            constraint_sigma: 1e-4,
            open_prior_sigma: 0.05,
            sink: 0.0,
            latest_opening: f64::INFINITY,
            goal_sigma: 1e-5,
            travel: None,
            travel_height: None,
            valve_slots: Vec::new(),
        }
    }
}

/// One muscle's variables at one knot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MuscleKeys {
    /// Air mass, kg.
    pub mass: ScalarKey,
    /// Absolute pressure, Pa.
    pub pressure: ScalarKey,
    /// Air volume (with dead volume), m³.
    pub volume: ScalarKey,
    /// Flow the open valve would pass, kg/s.
    pub open_flow: ScalarKey,
    /// Flow the valve open to atmosphere would pass out, kg/s (a muscle with a vent window).
    pub vent_flow: Option<ScalarKey>,
    /// Contraction, m.
    pub contraction: ScalarKey,
    /// Tension, N.
    pub force: ScalarKey,
}

/// All variables of one knot.
#[derive(Debug, Clone, PartialEq)]
pub struct KnotVars {
    /// Rigid-body variables.
    pub rigid: KnotKeys,
    /// Knot time, s.
    pub time: ScalarKey,
    /// Tank air mass, kg.
    pub tank_mass: ScalarKey,
    /// Tank pressure, Pa absolute.
    pub tank_pressure: ScalarKey,
    /// Per actuator.
    pub muscles: Vec<MuscleKeys>,
    /// Air vented so far by every muscle, kg (a plan with a vent window).
    pub vented: Option<ScalarKey>,
    /// Phase the knot's dynamics belong to.
    pub phase: usize,
}

/// The assembled graph with its variables.
pub struct TrajectoryGraph {
    /// Factors.
    pub graph: Graph,
    /// Variables, initialized from the simulated jump.
    pub values: Values,
    /// Knots in time order.
    pub knots: Vec<KnotVars>,
    /// Phase durations, s.
    pub durations: Vec<ScalarKey>,
    /// Valve (open, close) time keys per window of [`Self::slots`] (shared within a group when
    /// symmetric).
    pub valves: Vec<(ScalarKey, ScalarKey)>,
    /// The valve windows: per actuator one inflate window (the thesis'), or several.
    pub slots: Vec<Slot>,
    /// The phases.
    pub phases: Vec<Phase>,
}

/// Side suffixes of muscle names, with whether each is the left.
const SIDES: [(&str, bool); 4] = [("_l", true), ("_r", false), ("_left", true), ("_right", false)];

/// The side of a muscle by its name's suffix (`_l`/`_left` or `_r`/`_right`): `Some(true)` for
/// the left, `Some(false)` for the right, `None` for neither.
pub fn is_left(name: &str) -> Option<bool> {
    SIDES.iter().find(|(s, _)| name.ends_with(s)).map(|&(_, left)| left)
}

/// The valve group of an actuator: its joint name without a `_l`/`_r` side suffix when
/// symmetric, else the joint name.
pub fn valve_group(joint: &str, symmetric: bool) -> String {
    if symmetric {
        for (s, _) in SIDES {
            if let Some(stem) = joint.strip_suffix(s) {
                return stem.to_string();
            }
        }
    }
    joint.to_string()
}

fn err<E: Into<BuildError>>(e: E) -> PlanError {
    match e.into() {
        BuildError::Graph(g) => PlanError::building(g),
        BuildError::Rigid(r) => PlanError::Rigid(r),
    }
}

/// The two kinds of failure while building: a graph error or a rigid-body factor error.
enum BuildError {
    Graph(crate::plan::graph::GraphError),
    Rigid(crate::plan::factors::rigid::RigidError),
}

impl From<crate::plan::graph::GraphError> for BuildError {
    fn from(e: crate::plan::graph::GraphError) -> Self {
        BuildError::Graph(e)
    }
}

impl From<crate::plan::factors::rigid::RigidError> for BuildError {
    fn from(e: crate::plan::factors::rigid::RigidError) -> Self {
        BuildError::Rigid(e)
    }
}

/// Build the graph for `robot` from the initial phases and knots, valves starting at `windows`
/// (per window of the settings' slots, (open, close) s), without the apex and goal factors
/// ([`TrajectoryGraph::add_apex`], [`TrajectoryGraph::add_height_goal`]).
pub fn assemble(
    robot: &Robot,
    phases: &[Phase],
    init: &[KnotInit],
    windows: &[(f64, f64)],
    s: &PlanSettings,
) -> Result<TrajectoryGraph, PlanError> {
    let model = &robot.model;
    let mut values = Values::new();
    let mut graph = Graph::new();
    let slots = s.slots(robot.actuation.actuators.len());
    if slots.len() != windows.len() {
        return Err(PlanError::Initialization(format!(
            "{} valve windows for {} planned windows",
            windows.len(),
            slots.len()
        )));
    }
    let (durations, valves) =
        decision_variables(&robot.actuation, phases, (&slots, windows), s, &mut values, &mut graph)?;
    let knots = knot_variables(robot, init, &slots, &mut values)?;
    // The vent flows' downstream end, held at the atmosphere's absolute pressure.
    let atmosphere = if knots.first().is_some_and(|k| k.vented.is_some()) {
        let k = values.add_scalar(robot.actuation.gas.atmosphere);
        graph.add(PriorScalar::new(k, robot.actuation.gas.atmosphere, Noise::constraint(1)).map_err(err)?);
        Some(k)
    } else {
        None
    };
    // Feet pinned where they stand at the start.
    let feet: Vec<PinnedFoot> = (0..model.contacts.len())
        .map(|c| PinnedFoot::at(model, c, &init[0].rigid))
        .collect::<Result<_, _>>()
        .map_err(err)?;

    for (n, k) in knots.iter().enumerate() {
        rigid_knot_factors(model, phases, &knots, n, &feet, s.constraint_sigma, &mut graph)?;
        actuator_knot_factors(robot, k, &init[n], s.constraint_sigma, &mut graph)?;
        if let Some(atm) = atmosphere {
            vent_flow_factors(robot, k, atm, s.constraint_sigma, &mut graph)?;
        }
    }
    collocation_factors(robot, &knots, &durations, (&slots, &valves), phases, s, &mut graph)?;
    start_priors(robot, &knots, init, &mut graph)?;
    Ok(TrajectoryGraph {
        graph,
        values,
        knots,
        durations,
        valves,
        slots,
        phases: phases.to_vec(),
    })
}

/// Each venting muscle's vent flow at knot `k`: the valve-to-muscle tube from the muscle to
/// the atmosphere (thesis Eq. 4.14, as the simulator vents), `atm` the atmosphere's key.
fn vent_flow_factors(robot: &Robot, k: &KnotVars, atm: ScalarKey, c: f64, graph: &mut Graph) -> Result<(), PlanError> {
    let act = &robot.actuation;
    for (m, a) in k.muscles.iter().zip(&act.actuators) {
        if let Some(v) = m.vent_flow {
            let noise = Noise::isotropic(1, c).map_err(err)?;
            graph.add(TubeFlow::new(v, m.pressure, atm, &a.tube, &act.gas, noise).map_err(err)?);
        }
    }
    Ok(())
}

/// Phase-duration keys, and (open, close) valve-time keys per window.
type DecisionKeys = (Vec<ScalarKey>, Vec<(ScalarKey, ScalarKey)>);

/// Phase durations (bounded) and valve open/close times (bounded, ordered, a weak prior on
/// each muscle's first opening; one pair per valve group and window), with the groups' close
/// times of each window weakly tied. A muscle's windows follow one another.
fn decision_variables(
    act: &Actuation,
    phases: &[Phase],
    (slots, windows): (&[Slot], &[(f64, f64)]),
    s: &PlanSettings,
    values: &mut Values,
    graph: &mut Graph,
) -> Result<DecisionKeys, PlanError> {
    let durations: Vec<ScalarKey> = phases.iter().map(|p| values.add_scalar(p.span.1 - p.span.0)).collect();
    for &d in &durations {
        graph.add(Bounds::new(d, 1e-3, 2.0, Noise::constraint(1)).map_err(err)?);
    }
    // (group, the window's place among its muscle's) → keys.
    let mut groups: Vec<((String, usize), (ScalarKey, ScalarKey))> = Vec::new();
    let mut valves: Vec<(ScalarKey, ScalarKey)> = Vec::with_capacity(slots.len());
    for (j, slot) in slots.iter().enumerate() {
        let ordinal = slots[..j].iter().filter(|x| x.actuator == slot.actuator).count();
        let g = (valve_group(&act.actuators[slot.actuator].name, s.symmetric), ordinal);
        let keys = match groups.iter().find(|(n, _)| *n == g) {
            Some((_, k)) => *k,
            None => {
                let (o, cl) = windows[j];
                let k = (values.add_scalar(o), values.add_scalar(cl));
                // The latest opening (a countermovement's sink) bounds a muscle's first window.
                let latest = if ordinal == 0 { s.latest_opening } else { f64::INFINITY };
                graph.add(Bounds::new(k.0, 0.0, s.horizon.min(latest), Noise::constraint(1)).map_err(err)?);
                graph.add(Bounds::new(k.1, 0.0, s.horizon, Noise::constraint(1)).map_err(err)?);
                graph.add(Ordering::new(k.0, k.1, valve_windows::MIN_WINDOW, Noise::constraint(1)).map_err(err)?);
                if ordinal == 0 {
                    graph.add(
                        PriorScalar::new(k.0, s.sink, Noise::isotropic(1, s.open_prior_sigma).map_err(err)?)
                            .map_err(err)?,
                    );
                } else if let Some(&(_, before)) = groups.iter().rev().find(|((n, o), _)| *n == g.0 && o + 1 == ordinal)
                {
                    graph.add(Ordering::new(before.1, k.0, 0.0, Noise::constraint(1)).map_err(err)?);
                }
                groups.push((g, k));
                k
            }
        };
        valves.push(keys);
    }
    // Tie-break for the freedom a height goal leaves between valve groups: their close times
    // are pulled weakly together (σ = open_prior_sigma), so one close time sets the jump.
    let tie = Noise::isotropic(1, s.open_prior_sigma).map_err(err)?;
    for (n, (g, k)) in groups.iter().enumerate() {
        if let Some((_, next)) = groups[n + 1..].iter().find(|(h, _)| h.1 == g.1) {
            graph.add(BetweenScalar::new(k.1, next.1, 0.0, tie.clone()).map_err(err)?);
        }
    }

    Ok((durations, valves))
}

/// Every knot's variables, initialized from the simulated knots.
fn knot_variables(
    robot: &Robot,
    init: &[KnotInit],
    slots: &[Slot],
    values: &mut Values,
) -> Result<Vec<KnotVars>, PlanError> {
    let (model, act) = (&robot.model, &robot.actuation);
    let vents = |i: usize| slots.iter().any(|s| s.actuator == i && s.action == ValveAction::Vent);
    let layout = crate::model::StateLayout::new(model, act.actuators.len());
    let mut knots = Vec::with_capacity(init.len());
    for k in init {
        let rigid = KnotKeys::insert(model, &k.rigid, values).map_err(err)?;
        let muscles = k
            .actuators
            .iter()
            .enumerate()
            .map(|(i, o)| MuscleKeys {
                mass: values.add_scalar(k.y[robot_layout_muscles(robot) + i]),
                pressure: values.add_scalar(o.balance.pressure),
                volume: values.add_scalar(o.balance.volume),
                open_flow: values.add_scalar(
                    tube_mass_flow(
                        &act.actuators[i].tube,
                        &act.gas,
                        k.tank_pressure,
                        o.balance.pressure,
                        0.0,
                    )
                    .mass_flow,
                ),
                vent_flow: vents(i).then(|| {
                    let a = &act.actuators[i];
                    values.add_scalar(
                        tube_mass_flow(&a.tube, &act.gas, o.balance.pressure, act.gas.atmosphere, 0.0).mass_flow,
                    )
                }),
                contraction: values.add_scalar(o.balance.contraction),
                force: values.add_scalar(o.balance.force),
            })
            .collect();
        knots.push(KnotVars {
            rigid,
            time: values.add_scalar(k.time),
            tank_mass: values.add_scalar(k.tank_mass),
            tank_pressure: values.add_scalar(k.tank_pressure),
            muscles,
            vented: (0..act.actuators.len())
                .any(vents)
                .then(|| values.add_scalar(k.y[layout.vented()])),
            phase: k.phase,
        });
    }

    Ok(knots)
}

/// Knot `n`'s rigid-body sub-graph (Fig. 5.3) with its contacts held or aerial by phase, and
/// the liftoff guards where a phase ends.
fn rigid_knot_factors(
    model: &Model,
    phases: &[Phase],
    knots: &[KnotVars],
    n: usize,
    feet: &[PinnedFoot],
    c: f64,
    graph: &mut Graph,
) -> Result<(), PlanError> {
    let noise = |d: usize| Noise::isotropic(d, c).map_err(err);
    let k = &knots[n];
    let held = &phases[k.phase].held;
    let modes: Vec<ContactMode> = (0..model.contacts.len())
        .map(|c| {
            if held.contains(&c) {
                ContactMode::Pinned(feet[c])
            } else {
                ContactMode::Aerial
            }
        })
        .collect();
    // Feet: the acceleration-level pin at every knot, position and velocity levels only
    // where the pin starts (the first knot); trapezoidal integration then carries them.
    let levels = if n == 0 {
        PinLevels::All
    } else {
        PinLevels::AccelerationOnly
    };
    add_knot_factors_with(graph, model, &k.rigid, &modes, c, levels).map_err(err)?;
    // Boundary knot: the contacts that lift off there have zero normal force (guard).
    if k.phase + 1 < phases.len() && is_last_of_phase(knots, n) {
        for &cidx in held {
            if !phases[k.phase + 1].held.contains(&cidx) {
                let link = model.contacts[cidx].link;
                graph.add(LiftoffGuard::new(k.rigid.pose[link], k.rigid.contact_wrench[cidx], noise(1)?).map_err(err)?);
            }
        }
    }
    Ok(())
}

/// σ of the prior holding each muscle's contraction near its simulated value, m. A slack muscle
/// (tendon slack, no force) on the flat parts of its force and volume models has a contraction
/// no equation of the graph determines — the simulator puts it at its free contraction or on
/// the path — and without the prior the solver's damping alone holds it, which slows every
/// solve to linear convergence. A taut muscle's contraction is fixed by the tendon balance some
/// 10⁹ times more stiffly, so there the prior moves nothing.
pub const SLACK_CONTRACTION_SIGMA: f64 = 1e-3;

/// One knot's tank and per-muscle joint-torque sub-graph (Fig. 5.4); a joint driven by several
/// muscle spans (a bi-articular muscle's included) gets their sum, an undriven one zero torque.
fn actuator_knot_factors(
    robot: &Robot,
    k: &KnotVars,
    init: &KnotInit,
    c: f64,
    graph: &mut Graph,
) -> Result<(), PlanError> {
    let (model, act) = (&robot.model, &robot.actuation);
    let noise = |d: usize| Noise::isotropic(d, c).map_err(err);
    graph.add(TankGas::new(k.tank_pressure, k.tank_mass, &act.tank, &act.gas, noise(1)?).map_err(err)?);
    // Per joint, the muscles acting on it: (actuator, on its second joint).
    let mut acting: Vec<Vec<(usize, bool)>> = vec![Vec::new(); model.nq];
    for i in 0..act.actuators.len() {
        acting[robot.actuator_q[i]].push((i, false));
        if let Some((_, q2)) = robot.actuator_second[i] {
            acting[q2].push((i, true));
        }
    }
    for (i, a) in act.actuators.iter().enumerate() {
        let m = &k.muscles[i];
        let j = robot.actuator_q[i];
        graph.add(
            IdealGas::new(
                m.pressure,
                m.mass,
                m.volume,
                &act.gas,
                a.muscle.volume.volume(0.0).0,
                noise(1)?,
            )
            .map_err(err)?,
        );
        graph.add(TubeFlow::new(m.open_flow, k.tank_pressure, m.pressure, &a.tube, &act.gas, noise(1)?).map_err(err)?);
        graph.add(MuscleVolumeFactor::new(m.volume, m.contraction, &a.muscle, noise(1)?).map_err(err)?);
        graph.add(
            MuscleForceFactor::new(m.force, m.pressure, m.contraction, &a.muscle, &act.gas, noise(1)?).map_err(err)?,
        );
        match robot.actuator_second[i] {
            Some((_, q2)) => graph.add(
                BiarticularTendon::new(m.force, m.contraction, [k.rigid.q[j], k.rigid.q[q2]], a, noise(1)?)
                    .map_err(err)?,
            ),
            None => graph.add(TendonFactor::new(m.force, m.contraction, k.rigid.q[j], a, noise(1)?).map_err(err)?),
        };
        graph.add(
            PriorScalar::new(
                m.contraction,
                init.actuators[i].balance.contraction,
                Noise::isotropic(1, SLACK_CONTRACTION_SIGMA).map_err(err)?,
            )
            .map_err(err)?,
        );
        if acting[j][..] == [(i, false)] {
            graph.add(
                ActuatorTorque::new(k.rigid.tau[j], m.force, k.rigid.q[j], k.rigid.qd[j], a, noise(1)?).map_err(err)?,
            );
        }
    }
    for (j, on) in acting.iter().enumerate() {
        let (tau, q, qd) = (k.rigid.tau[j], k.rigid.q[j], k.rigid.qd[j]);
        match on[..] {
            [] => graph.add(PriorScalar::new(tau, 0.0, Noise::constraint(1)).map_err(err)?),
            [(_, false)] => continue,
            _ => {
                let mut terms = Vec::with_capacity(on.len());
                for &(i, second) in on {
                    let a = &act.actuators[i];
                    let term = match (&a.second, second) {
                        (Some(s), true) => TorqueTerm::second(s),
                        _ => TorqueTerm::first(a),
                    };
                    terms.push((k.muscles[i].force, term.map_err(err)?));
                }
                graph.add(JointTorqueSum::new(tau, q, qd, terms, noise(1)?).map_err(err)?)
            }
        };
    }
    Ok(())
}

/// Collocation between consecutive knots of a phase: knot times and air conservation between
/// every pair of knots; the rigid-body states and the muscles' air by the trapezoid over each
/// step or by Hermite–Simpson over each interval of two steps.
fn collocation_factors(
    robot: &Robot,
    knots: &[KnotVars],
    durations: &[ScalarKey],
    (slots, valves): (&[Slot], &[(ScalarKey, ScalarKey)]),
    phases: &[Phase],
    s: &PlanSettings,
    graph: &mut Graph,
) -> Result<(), PlanError> {
    let (na, c) = (robot.actuation.actuators.len(), s.constraint_sigma);
    let valves = &ValveKeys::of(slots, valves, na);
    let noise = |d: usize| Noise::isotropic(d, c).map_err(err);
    // The boundary knot ends one phase and starts the next; the step ending at knot n + 1
    // belongs to that knot's phase.
    for n in 0..knots.len().saturating_sub(1) {
        let (a, b) = (&knots[n], &knots[n + 1]);
        let p = b.phase;
        // Knot times are bookkeeping, not physics: held exactly, or the valve sigmoids could
        // be satisfied by sliding the clock instead of changing the valve times.
        let share = phases[p].shares[n - phase_start(phases, p)];
        graph.add(
            KnotTime::with_share(
                [a.time, b.time],
                durations[p],
                share,
                Noise::isotropic(1, 1e-7).map_err(err)?,
            )
            .map_err(err)?,
        );
        let mut masses: Vec<[ScalarKey; 2]> = (0..na).map(|i| [a.muscles[i].mass, b.muscles[i].mass]).collect();
        masses.extend(a.vented.zip(b.vented).map(|(x, y)| [x, y]));
        graph.add(
            AirConservation::new([a.tank_mass, b.tank_mass], &masses, noise(1)?)
                .and_then(|t| t.with_scale(1e-6))
                .map_err(err)?,
        );
    }
    let mut start = 0;
    for (p, phase) in phases.iter().enumerate() {
        let span = Span {
            knots: &knots[start..=start + phase.steps()],
            shares: &phase.shares,
            dt: durations[p],
        };
        match s.collocation {
            Collocation::Trapezoidal => trapezoid_phase(robot, &span, valves, s, graph)?,
            Collocation::HermiteSimpson => hermite_simpson_phase(robot, &span, valves, s, graph)?,
        }
        start += phase.steps();
    }
    Ok(())
}

/// One phase's knots (its first, the boundary it shares, included), step shares and duration.
struct Span<'a> {
    knots: &'a [KnotVars],
    shares: &'a [f64],
    dt: ScalarKey,
}

/// Trapezoidal collocation (Eq. 5.5) of one phase: the rigid-body states and each muscle's air
/// over every step.
fn trapezoid_phase(
    robot: &Robot,
    span: &Span<'_>,
    valves: &ValveKeys,
    s: &PlanSettings,
    graph: &mut Graph,
) -> Result<(), PlanError> {
    let noise = Noise::isotropic(1, s.constraint_sigma).map_err(err)?;
    for (pair, &share) in span.knots.windows(2).zip(span.shares) {
        let (a, b) = (&pair[0], &pair[1]);
        add_knot_collocation(
            graph,
            &robot.model,
            [&a.rigid, &b.rigid],
            span.dt,
            share,
            s.constraint_sigma,
        )
        .map_err(err)?;
        for (i, w) in valves.per_actuator.iter().enumerate() {
            let (ma, mb) = (&a.muscles[i], &b.muscles[i]);
            // Air masses in mg, so σ means the same as for the other residuals.
            if let ([valve], []) = (&w.inflate[..], &w.vent[..]) {
                graph.add(
                    ValveStepMass::new(
                        [ma.mass, mb.mass],
                        [ma.open_flow, mb.open_flow],
                        [a.time, b.time],
                        valve.0,
                        valve.1,
                        s.valve_time_constant,
                        noise.clone(),
                    )
                    .and_then(|t| t.with_scale(1e-6))
                    .map_err(err)?,
                );
                continue;
            }
            let flows = w.flows([ma, mb]);
            graph.add(
                WindowedStepAir::new(
                    [ma.mass, mb.mass],
                    flows,
                    [a.time, b.time],
                    s.valve_time_constant,
                    1e-6,
                    noise.clone(),
                )
                .map_err(err)?,
            );
        }
        if let (Some(va), Some(vb)) = (a.vented, b.vented) {
            let flows = valves.vent_flows([a, b]);
            graph.add(
                WindowedStepAir::new(
                    [va, vb],
                    flows,
                    [a.time, b.time],
                    s.valve_time_constant,
                    1e-6,
                    noise.clone(),
                )
                .map_err(err)?,
            );
        }
    }
    Ok(())
}

/// Hermite–Simpson collocation of one phase: the rigid-body states and each muscle's air over
/// every interval of two steps (its midpoint a knot of its own).
fn hermite_simpson_phase(
    robot: &Robot,
    span: &Span<'_>,
    valves: &ValveKeys,
    s: &PlanSettings,
    graph: &mut Graph,
) -> Result<(), PlanError> {
    let noise = Noise::isotropic(2, s.constraint_sigma).map_err(err)?;
    for (i, triple) in span.knots.windows(3).step_by(2).enumerate() {
        let (a, m, b) = (&triple[0], &triple[1], &triple[2]);
        let share = span.shares[2 * i] + span.shares[2 * i + 1];
        add_interval_collocation(
            graph,
            &robot.model,
            [&a.rigid, &m.rigid, &b.rigid],
            span.dt,
            share,
            s.constraint_sigma,
        )
        .map_err(err)?;
        for (j, w) in valves.per_actuator.iter().enumerate() {
            let (ma, mm, mb) = (&a.muscles[j], &m.muscles[j], &b.muscles[j]);
            let amount = [ma.mass, mm.mass, mb.mass];
            if let ([valve], []) = (&w.inflate[..], &w.vent[..]) {
                graph.add(
                    ValveIntervalMass::new(
                        amount,
                        [ma.open_flow, mm.open_flow, mb.open_flow],
                        [a.time, b.time],
                        valve.0,
                        valve.1,
                        s.valve_time_constant,
                        noise.clone(),
                    )
                    .and_then(|t| t.with_scale(1e-6))
                    .map_err(err)?,
                );
                continue;
            }
            let flows = w.flows([ma, mm, mb]);
            graph.add(
                WindowedIntervalAir::new(
                    amount,
                    flows,
                    [a.time, b.time],
                    s.valve_time_constant,
                    1e-6,
                    noise.clone(),
                )
                .map_err(err)?,
            );
        }
        if let (Some(va), Some(vm), Some(vb)) = (a.vented, m.vented, b.vented) {
            let flows = valves.vent_flows([a, m, b]);
            graph.add(
                WindowedIntervalAir::new(
                    [va, vm, vb],
                    flows,
                    [a.time, b.time],
                    s.valve_time_constant,
                    1e-6,
                    noise.clone(),
                )
                .map_err(err)?,
            );
        }
    }
    Ok(())
}

/// The valve-time keys of each actuator's windows, by the side they open to.
struct ValveKeys {
    per_actuator: Vec<MuscleWindows>,
}

/// One muscle's window keys: inflate and vent, each (open, close).
struct MuscleWindows {
    inflate: Vec<(ScalarKey, ScalarKey)>,
    vent: Vec<(ScalarKey, ScalarKey)>,
}

impl ValveKeys {
    /// The keys of `valves` (one pair per slot) grouped by actuator.
    fn of(slots: &[Slot], valves: &[(ScalarKey, ScalarKey)], na: usize) -> Self {
        let side = |i: usize, action: ValveAction| -> Vec<(ScalarKey, ScalarKey)> {
            slots
                .iter()
                .zip(valves)
                .filter(|(s, _)| s.actuator == i && s.action == action)
                .map(|(_, &k)| k)
                .collect()
        };
        Self {
            per_actuator: (0..na)
                .map(|i| MuscleWindows {
                    inflate: side(i, ValveAction::Inflate),
                    vent: side(i, ValveAction::Vent),
                })
                .collect(),
        }
    }

    /// Every venting muscle's vent flow at `knots` through its vent windows, into the vented
    /// air.
    fn vent_flows<const N: usize>(&self, knots: [&KnotVars; N]) -> Vec<WindowedFlow<N>> {
        (0..self.per_actuator.len())
            .filter_map(|i| {
                let w = &self.per_actuator[i];
                let flow = vent_keys(knots.map(|k| &k.muscles[i]))?;
                (!w.vent.is_empty()).then(|| WindowedFlow {
                    flow,
                    windows: w.vent.clone(),
                    sign: 1.0,
                })
            })
            .collect()
    }
}

impl MuscleWindows {
    /// The muscle's flows at `knots`: the open-valve flow in through its inflate windows and
    /// the vent flow out through its vent windows.
    fn flows<const N: usize>(&self, knots: [&MuscleKeys; N]) -> Vec<WindowedFlow<N>> {
        let mut out = Vec::with_capacity(2);
        if !self.inflate.is_empty() {
            out.push(WindowedFlow {
                flow: knots.map(|k| k.open_flow),
                windows: self.inflate.clone(),
                sign: 1.0,
            });
        }
        if let Some(flow) = vent_keys(knots).filter(|_| !self.vent.is_empty()) {
            out.push(WindowedFlow {
                flow,
                windows: self.vent.clone(),
                sign: -1.0,
            });
        }
        out
    }
}

/// The vent-flow keys of `knots`' muscle, if it has them at every knot.
fn vent_keys<const N: usize>(knots: [&MuscleKeys; N]) -> Option<[ScalarKey; N]> {
    knots
        .iter()
        .all(|k| k.vent_flow.is_some())
        .then(|| knots.map(|k| k.vent_flow.unwrap_or(k.open_flow)))
}

/// The index of phase `p`'s first knot (the boundary knot it shares with the phase before).
fn phase_start(phases: &[Phase], p: usize) -> usize {
    phases[..p].iter().map(Phase::steps).sum()
}

/// Priors fixing the start: t = 0, the simulated pose at rest, the air masses.
fn start_priors(robot: &Robot, knots: &[KnotVars], init: &[KnotInit], graph: &mut Graph) -> Result<(), PlanError> {
    let (model, na) = (&robot.model, robot.actuation.actuators.len());
    let (k0, s0) = (
        knots.first().ok_or(PlanError::NoKnots)?,
        init.first().ok_or(PlanError::NoKnots)?,
    );
    graph.add(PriorScalar::new(k0.time, 0.0, Noise::isotropic(1, 1e-7).map_err(err)?).map_err(err)?);
    if model.is_floating() {
        graph.add(PriorPose::new(k0.rigid.pose[0], s0.rigid.pose[0], Noise::constraint(6)).map_err(err)?);
        graph.add(PriorVector::new(k0.rigid.twist[0], [0.0; 6], Noise::constraint(6)).map_err(err)?);
    }
    for j in 0..model.nq {
        graph.add(PriorScalar::new(k0.rigid.q[j], s0.rigid.q[j], Noise::constraint(1)).map_err(err)?);
        graph.add(PriorScalar::new(k0.rigid.qd[j], 0.0, Noise::constraint(1)).map_err(err)?);
    }
    for i in 0..na {
        graph.add(
            PriorScalar::new(
                k0.muscles[i].mass,
                s0.y[robot_layout_muscles(robot) + i],
                Noise::isotropic(1, 1e-10).map_err(err)?,
            )
            .map_err(err)?,
        );
    }
    graph.add(PriorScalar::new(k0.tank_mass, s0.tank_mass, Noise::isotropic(1, 1e-10).map_err(err)?).map_err(err)?);
    if let Some(v) = k0.vented {
        let vented = s0.y[crate::model::StateLayout::new(model, na).vented()];
        graph.add(PriorScalar::new(v, vented, Noise::isotropic(1, 1e-10).map_err(err)?).map_err(err)?);
    }

    Ok(())
}

impl TrajectoryGraph {
    /// The apex condition on the last knot: zero vertical torso velocity (σ in m/s). This ends
    /// the flight phase, so it fixes the flight duration.
    pub fn add_apex(&mut self, sigma: f64) -> Result<(), PlanError> {
        self.add_apex_at(self.knots.len().checked_sub(1).ok_or(PlanError::NoKnots)?, sigma)
    }

    /// The apex condition on knot `n` (zero vertical torso velocity, σ in m/s).
    pub fn add_apex_at(&mut self, n: usize, sigma: f64) -> Result<(), PlanError> {
        let last = self.knots.get(n).ok_or(PlanError::NoKnots)?;
        self.graph.add(
            VerticalVelocity::new(
                last.rigid.pose[0],
                last.rigid.twist[0],
                Noise::isotropic(1, sigma).map_err(err)?,
            )
            .map_err(err)?,
        );
        Ok(())
    }

    /// The height goal (thesis §5.2): the last knot's torso at `height` (m above the ground
    /// frame's origin, i.e. standing height + jump height), σ in m.
    pub fn add_height_goal(&mut self, height: f64, sigma: f64) -> Result<(), PlanError> {
        self.add_height_goal_at(
            self.knots.len().checked_sub(1).ok_or(PlanError::NoKnots)?,
            height,
            sigma,
        )
    }

    /// The height goal on knot `n` (the torso at `height` m above the ground, σ in m).
    pub fn add_height_goal_at(&mut self, n: usize, height: f64, sigma: f64) -> Result<(), PlanError> {
        let last = self.knots.get(n).ok_or(PlanError::NoKnots)?;
        self.graph.add(
            TorsoPosition::height(last.rigid.pose[0], height, Noise::isotropic(1, sigma).map_err(err)?).map_err(err)?,
        );
        Ok(())
    }

    /// The touchdown condition on the last knot (§5.1.2's guard): contact `contact`'s point on
    /// the ground, σ in m. This ends the flight phase of a plan that runs to its landing.
    pub fn add_touchdown(&mut self, model: &Model, contact: usize, sigma: f64) -> Result<(), PlanError> {
        let last = self.knots.last().ok_or(PlanError::NoKnots)?;
        let link = model
            .contacts
            .get(contact)
            .ok_or(PlanError::Initialization(format!(
                "touchdown of contact {contact}: the model has {}",
                model.contacts.len()
            )))?
            .link;
        let noise = Noise::isotropic(1, sigma).map_err(err)?;
        self.graph
            .add(TouchdownGuard::new(model, contact, last.rigid.pose[link], 0.0, noise).map_err(err)?);
        Ok(())
    }

    /// A forward jump's goal: the last knot's torso origin at world x = `x` m, σ in m.
    pub fn add_forward_goal(&mut self, x: f64, sigma: f64) -> Result<(), PlanError> {
        let last = self.knots.last().ok_or(PlanError::NoKnots)?;
        self.graph
            .add(TorsoPosition::forward(last.rigid.pose[0], x, Noise::isotropic(1, sigma).map_err(err)?).map_err(err)?);
        Ok(())
    }

    /// The stance inequalities (normal force ≥ 0, |F_t| ≤ μ F_n) at every knot of every held
    /// contact, σ in N: part of the goal-constrained graph, not of the dynamics a projection
    /// restores (with the valve times held no state can move into the cone).
    pub fn add_friction_cone(&mut self, model: &Model, mu: f64, sigma: f64) -> Result<(), PlanError> {
        for k in &self.knots {
            for &c in &self.phases[k.phase].held {
                let link = model.contacts[c].link;
                let noise = Noise::isotropic(2, sigma).map_err(err)?;
                self.graph
                    .add(FrictionCone::new(mu, k.rigid.pose[link], k.rigid.contact_wrench[c], noise).map_err(err)?);
            }
        }
        Ok(())
    }

    /// The rest of the thesis' final state (§5.2): the last knot's whole torso twist zero (σ in
    /// rad/s and m/s), so an asymmetric robot must land its apex without spin or drift.
    pub fn add_still_torso(&mut self, sigma: f64) -> Result<(), PlanError> {
        let last = self.knots.last().ok_or(PlanError::NoKnots)?;
        self.graph
            .add(TorsoTwist::new(last.rigid.twist[0], Noise::isotropic(6, sigma).map_err(err)?).map_err(err)?);
        Ok(())
    }

    /// Hold every valve time at `windows` (per actuator, (open, close) s) by tight priors, so
    /// a solve only restores the dynamics.
    pub fn hold_valves(&mut self, windows: &[(f64, f64)], sigma: f64) -> Result<(), PlanError> {
        self.hold_valves_each(windows, &mut |_| sigma)
    }

    /// Hold each distinct valve-time key at its value in `windows` by a prior of σ
    /// `sigma(key)` s (one factor per key, so the structure does not depend on the σ).
    pub fn hold_valves_each(
        &mut self,
        windows: &[(f64, f64)],
        sigma: &mut dyn FnMut(ScalarKey) -> f64,
    ) -> Result<(), PlanError> {
        let mut held: Vec<ScalarKey> = Vec::new();
        for (&(o, c), &(wo, wc)) in self.valves.iter().zip(windows) {
            for (k, w) in [(o, wo), (c, wc)] {
                if !held.contains(&k) {
                    held.push(k);
                    let noise = Noise::isotropic(1, sigma(k)).map_err(err)?;
                    self.graph.add(PriorScalar::new(k, w, noise).map_err(err)?);
                }
            }
        }
        Ok(())
    }

    /// The distinct valve-time keys (a key shared by a symmetric pair once), each with its
    /// actuator and whether it is the close time.
    pub fn valve_keys(&self) -> Vec<(ScalarKey, usize, bool)> {
        let mut out: Vec<(ScalarKey, usize, bool)> = Vec::new();
        for (i, &(o, c)) in self.valves.iter().enumerate() {
            for (k, close) in [(o, false), (c, true)] {
                if !out.iter().any(|x| x.0 == k) {
                    out.push((k, i, close));
                }
            }
        }
        out
    }
}

impl TrajectoryGraph {
    /// The knot between the last two phases (a split flight's apex), if there are two.
    pub fn last_boundary(&self) -> Option<usize> {
        let p = self.phases.len().checked_sub(2)?;
        self.knots.iter().rposition(|k| k.phase == p)
    }
}

/// Whether knot `n` is the last of its phase (the next knot belongs to a later phase).
fn is_last_of_phase(knots: &[KnotVars], n: usize) -> bool {
    n + 1 < knots.len() && knots[n + 1].phase != knots[n].phase
}

fn robot_layout_muscles(robot: &Robot) -> usize {
    crate::model::StateLayout::new(&robot.model, robot.actuation.actuators.len()).muscles()
}
