//! Planning one jump end to end (thesis §5.2): initialize from a simulated jump, solve the
//! goal-constrained trajectory graph, read off the valve times, and check them by simulating
//! with hard valves.

use std::rc::Rc;
use std::time::{Duration, Instant};

use super::PlanError;
use super::assemble::{PlanSettings, TrajectoryGraph, assemble};
use super::explain::{Explanation, error_shares, limiting_bound, limiting_travel};
use super::initial::{KnotInit, Phase, initial_knots};
use super::valve_windows::{self, Slot};
use crate::plan::graph::{Damping, Graph, LmParams, LmSolver, ScalarKey, SolveReport, Values, optimize};
use crate::pneumatics::{ValveAction, ValveSchedule};
use crate::sim::{ContactEventKind, EndCondition, Friction, JumpResult, PreparedJump, SimWorkspace, simulate};

/// The first inflate window of a valve schedule: (open, close) s.
pub fn inflate_window(v: &ValveSchedule) -> Option<(f64, f64)> {
    let ev = v.events();
    let open = ev.iter().position(|e| e.action == ValveAction::Inflate)?;
    let close = ev[open + 1..]
        .iter()
        .find(|e| e.action != ValveAction::Inflate)
        .map_or(f64::INFINITY, |e| e.time);
    Some((ev[open].time, close))
}

/// Where a plan's time went, s: linearizing factors (and assembling the normal equations),
/// factorizing and solving them, building graphs and their symbolic analyses, and simulating
/// (the initial jump, the mesh's seed runs and the verification).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PlanTiming {
    /// Factor linearization and normal-equation assembly.
    pub linearize: Duration,
    /// Numeric factorization and triangular solves.
    pub factorize: Duration,
    /// Graph assembly and symbolic analyses.
    pub build: Duration,
    /// Simulations.
    pub simulate: Duration,
    /// The whole plan, wall clock.
    pub total: Duration,
}

impl PlanTiming {
    fn add_solve(&mut self, r: &SolveReport) {
        self.linearize += r.time_linearize + r.time_assemble + r.time_evaluate;
        self.factorize += r.time_solve;
    }

    /// The four parts as shares of the total (linearize, factorize, build, simulate).
    pub fn shares(&self) -> [f64; 4] {
        let t = self.total.as_secs_f64().max(1e-12);
        [self.linearize, self.factorize, self.build, self.simulate].map(|d| d.as_secs_f64() / t)
    }
}

/// A planned jump.
pub struct JumpPlan {
    /// Valve (open, close) times per planned window, s: one per actuator, or, when a valve has
    /// several windows, per window of [`TrajectoryGraph::slots`] ([`Self::valve_windows`]).
    pub windows: Vec<(f64, f64)>,
    /// Per phase: the contacts held and the duration, s.
    pub phases: Vec<(Vec<usize>, f64)>,
    /// Target jump height, m.
    pub target_height: f64,
    /// Jump height of the planned trajectory (the graph's own apex; for a forward jump, which
    /// ends at touchdown, its highest knot), m.
    pub planned_height: f64,
    /// Jump height when the plan's valve times are simulated with hard valves, m.
    pub simulated_height: f64,
    /// A forward jump's travel: target, planned and simulated (`None` for an apex plan).
    pub travel: Option<Travel>,
    /// The last projection's report (remaining error by factor kind); its iteration count and
    /// time are the totals over all solves.
    pub report: SolveReport,
    /// Graph size: variables and factors.
    pub size: (usize, usize),
    /// Linear and nonlinear solves run (Gauss–Newton steps and projections).
    pub solves: usize,
    /// Whether the returned trajectory satisfies the discretized dynamics (its projection
    /// converged); false means the solver failed, not that the target is out of reach.
    pub dynamics_satisfied: bool,
    /// The verification run.
    pub verification: JumpResult,
    /// The planned valve times simulated with the scenario's own feet (Coulomb friction unless
    /// it pins them; to the apex, or to the touchdown for a forward jump): whether the plan
    /// survives real friction.
    pub on_scenario_feet: JumpResult,
    /// The same run on through the touchdown and the landing stance to rest, a fall or
    /// [`LANDING_CHECK_LIMIT`] (issue 19: whether the planned jump lands).
    pub landing: JumpResult,
    /// The initial (default-valve) run.
    pub initial: JumpResult,
    /// The solved graph (for trajectories and plots).
    pub graph: TrajectoryGraph,
    /// Where the remaining error of the goal-constrained graph lies, and the bound that limits
    /// the jump (for plans that miss).
    pub explanation: Explanation,
    /// Where the time went.
    pub timing: PlanTiming,
    /// Symbolic analyses run (one per graph structure; reused across solves).
    pub symbolic_analyses: usize,
    /// The settings it was planned with.
    pub settings: PlanSettings,
}

impl JumpPlan {
    /// Each actuator's planned windows in time order: (inflate or vent, open s, close s).
    pub fn valve_windows(&self) -> Vec<Vec<(ValveAction, f64, f64)>> {
        let slots = &self.graph.slots;
        let n = slots.iter().map(|s| s.actuator + 1).max().unwrap_or(0);
        (0..n)
            .map(|i| {
                slots
                    .iter()
                    .zip(&self.windows)
                    .filter(|(s, _)| s.actuator == i)
                    .map(|(s, &(o, c))| (s.action, o, c))
                    .collect()
            })
            .collect()
    }

    /// Each actuator's planned hard-valve schedule (what the verification simulates).
    pub fn schedules(&self) -> Result<Vec<ValveSchedule>, PlanError> {
        let n = self.graph.slots.iter().map(|s| s.actuator + 1).max().unwrap_or(0);
        (0..n)
            .map(|i| {
                valve_windows::schedule_of(&self.graph.slots, &self.windows, i).map_err(|source| {
                    PlanError::ValveWindow {
                        joint: format!("actuator {i}"),
                        source,
                    }
                })
            })
            .collect()
    }
}

/// A forward jump's horizontal torso travel from its start to its first touchdown, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Travel {
    /// Asked for.
    pub target: f64,
    /// The graph's own (its last knot, on the touchdown guard).
    pub planned: f64,
    /// The verification run's (`None` if it never touched down).
    pub simulated: Option<f64>,
}

/// The solver settings the planner uses: Levenberg's damping λI in whitened units, started
/// small, so the solves are Gauss–Newton on the stiff constraints (λ ≈ 1e-8 against weights of
/// 1e8) and damped only along directions with little curvature; they stop once every
/// constraint holds far inside its σ.
pub fn planner_lm(max_iterations: usize) -> LmParams {
    LmParams {
        max_iterations,
        step_tol: 1e-12,
        relative_error_tol: 1e-6,
        initial_lambda: 1e-7,
        min_lambda: 2e-8,
        damping: Damping::Identity,
        absolute_error_tol: 1e-4,
        ..LmParams::default()
    }
}

/// Most outer (Gauss–Newton step + projection) iterations of one plan.
pub const MAX_OUTER: usize = 20;
/// Largest change of any valve time in one outer iteration, s (a trust region on the controls).
const MAX_VALVE_STEP: f64 = 0.03;
/// A projection has converged when its total whitened error is below this: every constraint
/// within about 10 σ, i.e. 1 mN, 1 Pa, 1 µm — far below the model's accuracy. (A liftoff of
/// two feet merged into one knot leaves a few σ on the earlier foot's guard.)
const CONVERGED_ERROR: f64 = 100.0;
/// The plan is done when the graph's own apex is this close to the target, m.
pub const GOAL_TOLERANCE: f64 = 1e-3;
/// … and the torso's twist there is below this (rad/s, m/s).
const TWIST_TOLERANCE: f64 = 0.02;
/// The plan stops when this many converged iterates in a row bring the graph less than
/// [`STALL_GAIN`] closer to the goal (a target out of reach).
const STALL_ITERATIONS: usize = 3;
/// See [`STALL_ITERATIONS`]: the least relative gain of the merit (the miss and the twist in
/// their tolerances, combined).
const STALL_GAIN: f64 = 0.1;
/// … and, with the friction cone, a held foot's force is at most this far outside it, N.
const CONE_TOLERANCE: f64 = 0.1;
/// σ of the priors that hold the valve times during a projection, s.
const HOLD_SIGMA: f64 = 1e-6;
/// σ of the apex condition (zero vertical torso velocity), m/s: the apex height is second order
/// in it (0.01 m/s is 5 µm of height), and a tight σ makes the flight duration stiff.
pub const APEX_SIGMA: f64 = 1e-2;
/// σ of the goal's zero torso twist at the apex, rad/s and m/s: tight, like the height goal's,
/// so that the Gauss–Newton step meets the goal rather than trading it against the dynamics'
/// remaining fractions of their σ.
pub const TWIST_SIGMA: f64 = 1e-4;
/// Levenberg damping of the Gauss–Newton steps on the controls (whitened units): as little as
/// keeps the factorization positive definite.
const STEP_DAMPING: f64 = 1e-8;

/// A simulated jump cut into phases and knots: what a graph is filled from.
struct Seed {
    phases: Vec<Phase>,
    knots: Vec<KnotInit>,
    sim: JumpResult,
    /// The contact that touches down first after the flight, if the simulation ran that far.
    touchdown: Option<usize>,
}

fn seed(
    job: &PreparedJump,
    windows: &[(f64, f64)],
    settings: &PlanSettings,
    clock: &mut PlanTiming,
) -> Result<Seed, PlanError> {
    let t = Instant::now();
    let slots = settings.slots(job.robot.actuation.actuators.len());
    let (phases, knots, sim) = initial_knots(&job_with_slots(job, &slots, windows)?, settings.mesh())?;
    clock.simulate += t.elapsed();
    let touchdown = sim.flights.first().and_then(|f| {
        sim.events
            .iter()
            .find(|e| e.kind == ContactEventKind::Touchdown && e.time >= f.liftoff)
            .map(|e| e.contact)
    });
    Ok(Seed {
        phases,
        knots,
        sim,
        touchdown,
    })
}

/// Where a plan's last knot lies and what its goal asks there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Aim {
    /// The apex (zero vertical torso velocity) with the torso at `standing + height` m and no
    /// twist (thesis §5.2).
    Apex {
        /// Standing torso height, m.
        standing: f64,
        /// Target jump height above standing, m.
        height: f64,
    },
    /// The first touchdown (a foot's point on the ground) with the torso origin `travel` m
    /// along world x from where it started (a forward jump, [`super::forward`]) and, with a
    /// height goal, the flight's apex (a knot, the flight split there) at that jump height.
    Touchdown {
        /// The torso's start, world x, m.
        start: f64,
        /// Target travel, m.
        travel: f64,
        /// Standing torso height and the target jump height above it, m, if asked for.
        apex: Option<(f64, f64)>,
    },
}

impl Aim {
    /// The aim of `settings` for a robot standing `standing` m high at world x `start` m.
    pub fn of(settings: &PlanSettings, standing: f64, start: f64) -> Aim {
        match settings.travel {
            Some(travel) => Aim::Touchdown {
                start,
                travel,
                apex: settings.travel_height.map(|h| (standing, h)),
            },
            None => Aim::Apex {
                standing,
                height: settings.target_height,
            },
        }
    }

    /// The target: jump height or travel, m.
    pub fn target(self) -> f64 {
        match self {
            Aim::Apex { height, .. } => height,
            Aim::Touchdown { travel, .. } => travel,
        }
    }

    /// The goal's quantity at the last knot of `values`: the jump height above standing or
    /// the torso's travel, m.
    fn reached(self, tg: &TrajectoryGraph, values: &Values) -> Result<f64, PlanError> {
        let last = tg.knots.last().ok_or(PlanError::NoKnots)?;
        let torso = values.pose(last.rigid.pose[0]).map_err(PlanError::solving)?;
        Ok(match self {
            Aim::Apex { standing, .. } => torso.trans.z - standing,
            Aim::Touchdown { start, .. } => torso.trans.x - start,
        })
    }

    /// The jump height at a forward jump's split apex (the knot between its two flight
    /// phases) above standing, m, with its target; `None` without a height goal.
    fn split_apex(self, tg: &TrajectoryGraph, values: &Values) -> Result<Option<(f64, f64)>, PlanError> {
        let Aim::Touchdown {
            apex: Some((standing, height)),
            ..
        } = self
        else {
            return Ok(None);
        };
        let n = tg.last_boundary().ok_or(PlanError::NoKnots)?;
        let torso = values.pose(tg.knots[n].rigid.pose[0]).map_err(PlanError::solving)?;
        Ok(Some((torso.trans.z - standing, height)))
    }

    /// How far `values` is from the goal, in the goal's tolerances: the miss of the height or
    /// travel, and of a forward jump's apex height.
    fn miss(self, tg: &TrajectoryGraph, values: &Values) -> Result<f64, PlanError> {
        let miss = (self.reached(tg, values)? - self.target()).abs();
        Ok(match self.split_apex(tg, values)? {
            Some((h, target)) => miss.hypot(h - target),
            None => miss,
        })
    }

    /// The condition that ends the last phase: the apex, or the seed's first touchdown (and a
    /// forward jump's apex between its two flight phases, with a height goal).
    fn add_end(self, tg: &mut TrajectoryGraph, job: &PreparedJump, sd: &Seed, sigma: f64) -> Result<(), PlanError> {
        match self {
            Aim::Apex { .. } => tg.add_apex(APEX_SIGMA),
            Aim::Touchdown { apex, .. } => {
                let c = sd
                    .touchdown
                    .ok_or_else(|| PlanError::Initialization("the simulated jump never touches down again".into()))?;
                if apex.is_some() {
                    tg.add_apex_at(tg.last_boundary().ok_or(PlanError::NoKnots)?, APEX_SIGMA)?;
                }
                tg.add_touchdown(&job.robot.model, c, sigma)
            }
        }
    }

    /// The goal at the last knot, σ in m: the torso at the height with no twist, or at the
    /// travel.
    fn add_goal(self, tg: &mut TrajectoryGraph, sigma: f64) -> Result<(), PlanError> {
        match self {
            Aim::Apex { standing, height } => {
                tg.add_height_goal(standing + height, sigma)?;
                tg.add_still_torso(TWIST_SIGMA)
            }
            Aim::Touchdown { start, travel, apex } => {
                if let Some((standing, height)) = apex {
                    let n = tg.last_boundary().ok_or(PlanError::NoKnots)?;
                    tg.add_height_goal_at(n, standing + height, sigma)?;
                }
                tg.add_forward_goal(start + travel, sigma)
            }
        }
    }
}

/// The planning graph: the trajectory graph with the condition that ends it (apex or
/// touchdown) and the whole goal ([`Aim`]).
fn planning_graph(
    job: &PreparedJump,
    sd: &Seed,
    windows: &[(f64, f64)],
    settings: &PlanSettings,
    aim: Aim,
) -> Result<TrajectoryGraph, PlanError> {
    let mut tg = assemble(&job.robot, &sd.phases, &sd.knots, windows, settings)?;
    aim.add_end(&mut tg, job, sd, settings.constraint_sigma)?;
    aim.add_goal(&mut tg, settings.goal_sigma)?;
    if let Some(mu) = settings.friction_cone {
        tg.add_friction_cone(&job.robot.model, mu, settings.constraint_sigma)?;
    }
    Ok(tg)
}

/// A solver kept for one graph structure: its symbolic analysis is reused by every solve whose
/// graph has the same structure (the same seed's knots and factors), and redone otherwise.
#[derive(Default)]
struct Reused {
    solver: Option<LmSolver>,
    analyses: usize,
}

impl Reused {
    /// The solver for `graph` at `values`, rebuilt if the structure changed.
    fn for_graph(
        &mut self,
        graph: &Graph,
        values: &Values,
        lm: &LmParams,
        clock: &mut PlanTiming,
    ) -> Result<&mut LmSolver, PlanError> {
        let fits = self.solver.as_ref().is_some_and(|s| s.fits(graph, values));
        if !fits {
            let t = Instant::now();
            self.solver = Some(LmSolver::new(graph, values, lm.clone()).map_err(PlanError::solving)?);
            clock.build += t.elapsed();
            self.analyses += 1;
        }
        let solver = self.solver.as_mut().ok_or(PlanError::NoKnots)?;
        solver.set_params(lm.clone());
        Ok(solver)
    }
}

/// The solvers of a plan: projections and control steps.
#[derive(Default)]
struct Solvers {
    project: Reused,
    step: Reused,
}

/// Restore the discretized dynamics at `values` with the valve times held at `windows`, the
/// last knot at `aim`'s apex or touchdown.
#[allow(clippy::too_many_arguments)]
fn project(
    job: &PreparedJump,
    sd: &Seed,
    windows: &[(f64, f64)],
    values: &mut Values,
    (settings, aim): (&PlanSettings, Aim),
    lm: &LmParams,
    solvers: &mut Solvers,
    clock: &mut PlanTiming,
) -> Result<SolveReport, PlanError> {
    let t = Instant::now();
    let mut tg = assemble(&job.robot, &sd.phases, &sd.knots, windows, settings)?;
    tg.hold_valves(windows, HOLD_SIGMA)?;
    aim.add_end(&mut tg, job, sd, settings.constraint_sigma)?;
    clock.build += t.elapsed();
    let solver = solvers.project.for_graph(&tg.graph, values, lm, clock)?;
    let report = solver.solve(&tg.graph, values).map_err(PlanError::solving)?;
    clock.add_solve(&report);
    Ok(report)
}

/// Plan a jump of `settings.target_height` (thesis §5.2) on the goal-constrained trajectory
/// graph, by a feasible-path Gauss–Newton (SQP-like) method.
///
/// 1. As in the thesis, the jump is simulated with the scenario's valve times and every
///    variable of the graph is filled from that trajectory (the knots placed by mesh
///    refinement); a first solve with the valve times held makes it satisfy the discretized
///    dynamics exactly.
/// 2. Each outer iteration takes the Gauss–Newton step of the whole goal-constrained graph —
///    dynamics, apex, the torso at the target height with zero twist, valve-time bounds and
///    the tie-break priors — which moves the valve times and every state along the linearized
///    dynamics toward the goal (limited to 30 ms on any valve time), then *projects*: the
///    valve times are held and the graph solved again, so every iterate is a trajectory that
///    obeys the dynamics rather than a compromise between dynamics and goal. A projection
///    that fails re-seeds the graph by simulating the current valve times.
/// 3. The plan is done when the graph's own apex is within 1 mm of the target and the torso
///    is still there; the valve times are then simulated with hard valves, an independent
///    check the plan reports (Hermite–Simpson on the refined mesh agrees with it to about a
///    millimetre).
///
/// `lm` is used for the projections. The plan returned is the iterate whose graph came
/// closest to the goal; the caller decides whether that is close enough.
pub fn plan_jump(job: &PreparedJump, settings: &PlanSettings, lm: LmParams) -> Result<JumpPlan, PlanError> {
    plan_jump_with_progress(job, settings, lm, &mut |_| {})
}

/// One outer iteration of the planner, for progress reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanProgress {
    /// Outer iteration (1-based; at most [`MAX_OUTER`]).
    pub iteration: usize,
    /// The goal's quantity in the graph at this iterate, m: its own apex above standing, or a
    /// forward jump's travel at touchdown.
    pub planned: f64,
}

/// [`plan_jump`], calling `progress` after every outer iteration.
pub fn plan_jump_with_progress(
    job: &PreparedJump,
    settings: &PlanSettings,
    lm: LmParams,
    progress: &mut dyn FnMut(PlanProgress),
) -> Result<JumpPlan, PlanError> {
    check_target(settings)?;
    let settings = &with_scenario_windows(job, settings)?;
    let started = Instant::now();
    let landing;
    let job = match settings.travel {
        Some(_) => {
            landing = to_landing(job);
            &landing
        }
        None => job,
    };
    let mut clock = PlanTiming::default();
    let mut solvers = Solvers::default();
    let initial = timed_simulation(job, settings, &scenario_windows(job, settings)?, &mut clock)?;
    let standing = initial.max_root_height - initial.jump_height;
    let aim = Aim::of(settings, standing, job.y0[0]);
    let windows = match settings.travel {
        Some(travel) => super::forward::warm_start(job, settings, travel, &mut clock)?,
        None => warm_start(job, settings, &mut clock)?,
    };
    let mut it = feasible(job, windows, settings, aim, &lm, &mut solvers, &mut clock)?;
    let (mut iterations, mut solves) = (it.proj.iterations, 1);
    let mut best = Best::default();
    for outer in 0..MAX_OUTER {
        let converged = it.proj.final_error <= CONVERGED_ERROR;
        if converged {
            let planned = aim.reached(&it.tg, &it.values)?;
            progress(PlanProgress {
                iteration: outer + 1,
                planned,
            });
            let (merit, done) = merit(job, settings, aim, &it)?;
            let stalled = best.record(merit, &it);
            if done || stalled {
                break;
            }
        }
        let (next, moved) = control_step(
            job,
            &it.seed,
            (settings, aim),
            &it.values,
            &lm,
            &it.windows,
            &mut solvers,
            &mut clock,
        )?;
        solves += 1;
        if moved < 1e-6 && converged {
            // The bounds stop the controls (the target is out of reach): keep what we have.
            break;
        }
        let Some(next_it) = feasible_or_halved(job, next, &it.windows, (settings, aim), &lm, &mut solvers, &mut clock)?
        else {
            break;
        };
        it = next_it;
        iterations += it.proj.iterations;
        solves += 1;
    }
    // No projection converged: report where we are.
    let c = best.best.map_or_else(|| it.candidate(), |(_, c)| c);
    let analyses = solvers.project.analyses + solvers.step.analyses;
    finish_plan(
        job,
        (settings, aim),
        c,
        (standing, initial),
        (iterations, solves, analyses),
        (clock, started),
    )
}

/// A converged iterate's merit — the goal's miss, the apex twist and, with the friction cone,
/// the cone's violation, each in its tolerance, combined — and whether all three are within
/// their tolerances (the plan is done).
fn merit(job: &PreparedJump, settings: &PlanSettings, aim: Aim, it: &Iterate) -> Result<(f64, bool), PlanError> {
    let twist = match aim {
        Aim::Apex { .. } => twist_of(&it.tg, &it.values)?,
        Aim::Touchdown { .. } => 0.0,
    };
    let miss = aim.miss(&it.tg, &it.values)?;
    let slip = match settings.friction_cone {
        Some(mu) => cone_violation(&job.robot.model, &it.tg, &it.values, mu)?,
        None => 0.0,
    };
    let merit = (miss / GOAL_TOLERANCE)
        .hypot(twist / TWIST_TOLERANCE)
        .hypot(slip / CONE_TOLERANCE);
    Ok((
        merit,
        miss <= GOAL_TOLERANCE && twist <= TWIST_TOLERANCE && slip <= CONE_TOLERANCE,
    ))
}

/// An iterate of the planner: valve times, the seed simulated with them, the planning graph
/// and its values after the projection onto the dynamics.
struct Iterate {
    windows: Vec<(f64, f64)>,
    seed: Rc<Seed>,
    tg: TrajectoryGraph,
    values: Values,
    proj: SolveReport,
}

impl Iterate {
    fn candidate(&self) -> Candidate {
        Candidate {
            windows: self.windows.clone(),
            values: self.values.clone(),
            seed: Rc::clone(&self.seed),
            report: self.proj.clone(),
        }
    }
}

/// The feasible iterate at `windows`: the graph seeded from a simulation of them and projected
/// onto the dynamics. The graph's linearized state step is a far worse start for the projection
/// than the simulator's trajectory, which the refined mesh's collocation matches to a fraction
/// of a millimetre.
fn feasible(
    job: &PreparedJump,
    windows: Vec<(f64, f64)>,
    settings: &PlanSettings,
    aim: Aim,
    lm: &LmParams,
    solvers: &mut Solvers,
    clock: &mut PlanTiming,
) -> Result<Iterate, PlanError> {
    let seed = Rc::new(self::seed(job, &windows, settings, clock)?);
    let t = Instant::now();
    let tg = planning_graph(job, &seed, &windows, settings, aim)?;
    clock.build += t.elapsed();
    let mut values = tg.values.clone();
    let proj = project(job, &seed, &windows, &mut values, (settings, aim), lm, solvers, clock)?;
    Ok(Iterate {
        windows,
        seed,
        tg,
        values,
        proj,
    })
}

/// Add `step(key)` to each distinct valve-time key's window entry in `windows`; a key shared by
/// a symmetric pair moves both of its actuators' windows.
fn take_step(
    windows: &mut [(f64, f64)],
    tg: &TrajectoryGraph,
    keys: &[(ScalarKey, usize, bool)],
    step: &dyn Fn(ScalarKey) -> f64,
) {
    for &(k, i, close) in keys {
        if close {
            windows[i].1 += step(k);
        } else {
            windows[i].0 += step(k);
        }
    }
    for (i, &(o, c)) in tg.valves.iter().enumerate() {
        if let Some(&(_, j, _)) = keys.iter().find(|x| x.0 == o) {
            windows[i].0 = windows[j].0;
        }
        if let Some(&(_, j, _)) = keys.iter().find(|x| x.0 == c) {
            windows[i].1 = windows[j].1;
        }
    }
}

/// [`feasible`] at `next`, or, if its seed simulation is no jump (no liftoff or no apex), at the
/// valve times halfway back toward `current`, up to three times; `None` if none is a jump.
fn feasible_or_halved(
    job: &PreparedJump,
    next: Vec<(f64, f64)>,
    current: &[(f64, f64)],
    (settings, aim): (&PlanSettings, Aim),
    lm: &LmParams,
    solvers: &mut Solvers,
    clock: &mut PlanTiming,
) -> Result<Option<Iterate>, PlanError> {
    let mut trial = next;
    for _ in 0..4 {
        match feasible(job, trial.clone(), settings, aim, lm, solvers, clock) {
            Ok(it) => return Ok(Some(it)),
            Err(PlanError::Initialization(_)) => {
                trial = trial
                    .iter()
                    .zip(current)
                    .map(|(a, b)| (0.5 * (a.0 + b.0), 0.5 * (a.1 + b.1)))
                    .collect();
            }
            Err(e) => return Err(e),
        }
    }
    Ok(None)
}

/// The best converged iterate so far by its merit (the height miss and the twist in their
/// tolerances), and how many iterates in a row gained less than [`STALL_GAIN`] on it.
#[derive(Default)]
struct Best {
    best: Option<(f64, Candidate)>,
    stalled: usize,
}

impl Best {
    /// Record an iterate of merit `merit`; whether the plan has stalled.
    fn record(&mut self, merit: f64, it: &Iterate) -> bool {
        match &self.best {
            Some((m, _)) if merit > m * (1.0 - STALL_GAIN) => self.stalled += 1,
            _ => self.stalled = 0,
        }
        if self.best.as_ref().is_none_or(|(m, _)| merit < *m) {
            self.best = Some((merit, it.candidate()));
        }
        self.stalled >= STALL_ITERATIONS
    }
}

/// Bisection steps of the warm start on the common close time (400 ms / 2¹² ≈ 0.1 ms).
const WARM_START_STEPS: usize = 12;

/// The warm start ([`windowed_warm_start`] when a valve has several windows): every valve open
/// from the sink time (0 s for a squat jump) and closing
/// together at the time whose simulated jump is the target (bisection on hard-valve
/// simulations, about a millisecond each). The thesis seeds its graph with a simulated jump;
/// seeding it with one near the goal keeps the Gauss–Newton steps out of the plateau where
/// closing later adds nothing (the muscles are already full) and the graph's sensitivity to the
/// valve times vanishes.
fn warm_start(
    job: &PreparedJump,
    settings: &PlanSettings,
    clock: &mut PlanTiming,
) -> Result<Vec<(f64, f64)>, PlanError> {
    if !settings.valve_slots.is_empty() {
        return windowed_warm_start(job, settings, clock);
    }
    let t = Instant::now();
    let n = job.robot.actuation.actuators.len();
    let open = settings.sink;
    let height = |close: f64| simulate_windows(job, &vec![(open, close); n]).map(|r| r.jump_height);
    let close = close_for(open + 2e-3, settings.horizon, settings.target_height, &height)?;
    clock.simulate += t.elapsed();
    Ok(vec![(open, close); n])
}

/// The close time in `[lo, hi]` (s) whose simulated jump `height(close)` is `target` (m), by
/// bisection; an end of the range when the target is outside what it spans.
fn close_for(lo: f64, hi: f64, target: f64, height: &dyn Fn(f64) -> Result<f64, PlanError>) -> Result<f64, PlanError> {
    Ok(if lo >= hi || height(hi)? <= target {
        hi
    } else if height(lo)? >= target {
        lo
    } else {
        crate::bisect::bisect(lo, hi, WARM_START_STEPS, &mut |mid| {
            Ok::<_, PlanError>(height(mid)? < target)
        })?
    })
}

/// The warm start of several windows per muscle: the scenario's windows as the user laid them
/// out ([`warm_windows`]), every muscle's last inflate window closing at the common time whose
/// simulated jump is the target (bisection, as for one window); those windows as they are
/// when no muscle's last window inflates.
fn windowed_warm_start(
    job: &PreparedJump,
    settings: &PlanSettings,
    clock: &mut PlanTiming,
) -> Result<Vec<(f64, f64)>, PlanError> {
    let t = Instant::now();
    let slots = &settings.valve_slots;
    let n = job.robot.actuation.actuators.len();
    let last: Vec<usize> = (0..n)
        .filter_map(|i| slots.iter().rposition(|s| s.actuator == i))
        .filter(|&j| slots[j].action == ValveAction::Inflate)
        .collect();
    let windows = later_start(job, settings, &last, warm_windows(job, settings)?)?;
    let Some(lo) = last
        .iter()
        .map(|&j| windows[j].0 + valve_windows::MIN_WINDOW)
        .reduce(f64::max)
    else {
        return Ok(windows);
    };
    let with_close = |close: f64| {
        let mut w = windows.clone();
        for &j in &last {
            w[j].1 = close;
        }
        w
    };
    let height = |close: f64| simulate_slots(job, slots, &with_close(close)).map(|r| r.jump_height);
    let close = close_for(lo, settings.horizon, settings.target_height, &height)?;
    clock.simulate += t.elapsed();
    Ok(with_close(close))
}

/// Step of [`later_start`]'s scan, s.
const LATER_STEP: f64 = 0.01;

/// The scenario's windows for a squat jump whose target they cannot reach even with every
/// muscle's last inflate window (`last`) open to the horizon: moved together later in
/// [`LATER_STEP`]s, up to half the horizon, to the first start that reaches it (the robot
/// sinks from its crouch first, as the planner's own steps find), or the highest; unchanged
/// when they reach it, or for a countermovement, whose start is its sink.
fn later_start(
    job: &PreparedJump,
    settings: &PlanSettings,
    last: &[usize],
    windows: Vec<(f64, f64)>,
) -> Result<Vec<(f64, f64)>, PlanError> {
    let slots = &settings.valve_slots;
    let (horizon, latest) = (settings.horizon, settings.latest_opening);
    let open_to_horizon = |mut w: Vec<(f64, f64)>| {
        for &j in last {
            w[j].1 = horizon;
        }
        w
    };
    let height = |w: &[(f64, f64)]| simulate_slots(job, slots, w).map(|r| r.jump_height);
    if settings.sink > 0.0 || last.is_empty() || height(&open_to_horizon(windows.clone()))? >= settings.target_height {
        return Ok(windows);
    }
    let first = windows.iter().map(|w| w.0).fold(f64::INFINITY, f64::min);
    let mut best = (f64::NEG_INFINITY, windows.clone());
    for k in 1..=(0.5 * horizon / LATER_STEP).floor() as usize {
        let moved = valve_windows::starting_at(slots, &windows, first + LATER_STEP * k as f64, horizon, latest);
        let h = height(&open_to_horizon(moved.clone()))?;
        if h >= settings.target_height {
            return Ok(moved);
        }
        if h > best.0 {
            best = (h, moved);
        }
    }
    Ok(best.1)
}

/// [`simulate_slots`] with `settings`' windows, its time added to the clock's simulation share.
fn timed_simulation(
    job: &PreparedJump,
    settings: &PlanSettings,
    windows: &[(f64, f64)],
    clock: &mut PlanTiming,
) -> Result<JumpResult, PlanError> {
    let t = Instant::now();
    let run = simulate_slots(job, &settings.slots(job.robot.actuation.actuators.len()), windows);
    clock.simulate += t.elapsed();
    run
}

/// The target height must be positive and finite, the sink time inside the horizon with room
/// for a window, a forward jump's travel finite and not zero.
fn check_target(settings: &PlanSettings) -> Result<(), PlanError> {
    if !(settings.target_height.is_finite() && settings.target_height > 0.0) {
        return Err(PlanError::Setting {
            name: "target height",
            value: settings.target_height,
            unit: "m",
            expected: "a positive, finite height",
        });
    }
    if !(settings.sink >= 0.0 && settings.sink + 2e-3 < settings.horizon && settings.sink <= settings.latest_opening) {
        return Err(PlanError::Setting {
            name: "sink time",
            value: settings.sink,
            unit: "s",
            expected: "a time from 0 s to 2 ms before the valve horizon, and not after the latest opening",
        });
    }
    if let Some(travel) = settings.travel.filter(|d| !(d.is_finite() && *d != 0.0)) {
        return Err(PlanError::Setting {
            name: "travel",
            value: travel,
            unit: "m",
            expected: "a non-zero, finite distance along x (negative: toward −x)",
        });
    }
    Ok(())
}

/// σ of a free valve time in a control step's graph, s: no hold at all.
const FREE_SIGMA: f64 = 1e6;
/// Rounds of the control step's active set.
const ACTIVE_SET_ROUNDS: usize = 4;

/// The Gauss–Newton step of the whole goal-constrained graph at `values`, its valve-time part
/// scaled so no valve time moves more than [`MAX_VALVE_STEP`], then clamped to valid windows:
/// the new windows and how far they moved, s. The valve-time bounds are inequalities the
/// linearization does not see inside them, so the step is taken with an active set: a valve
/// time the step would push past its bound (0 ≤ t_o ≤ min(t_c − 2 ms, latest opening),
/// t_c ≤ horizon) is held by a
/// tight prior and the step recomputed, so the free times take the whole step.
#[allow(clippy::too_many_arguments)]
fn control_step(
    job: &PreparedJump,
    sd: &Seed,
    (settings, aim): (&PlanSettings, Aim),
    values: &Values,
    lm: &LmParams,
    windows: &[(f64, f64)],
    solvers: &mut Solvers,
    clock: &mut PlanTiming,
) -> Result<(Vec<(f64, f64)>, f64), PlanError> {
    let (horizon, latest) = (settings.horizon, settings.latest_opening);
    let mut active: Vec<ScalarKey> = Vec::new();
    let mut next = windows.to_vec();
    for round in 0..ACTIVE_SET_ROUNDS {
        let t = Instant::now();
        let mut tg = planning_graph(job, sd, windows, settings, aim)?;
        tg.hold_valves_each(windows, &mut |k| {
            if active.contains(&k) { HOLD_SIGMA } else { FREE_SIGMA }
        })?;
        clock.build += t.elapsed();
        let solver = solvers.step.for_graph(&tg.graph, values, lm, clock)?;
        let t = Instant::now();
        solver
            .gauss_newton_step(&tg.graph, values, STEP_DAMPING)
            .map_err(PlanError::solving)?;
        clock.factorize += t.elapsed();
        let keys = tg.valve_keys();
        let step = |k: ScalarKey| {
            if active.contains(&k) {
                0.0
            } else {
                solver.step_of(k).unwrap_or(0.0)
            }
        };
        let mut grew = Vec::new();
        for &(k, i, close) in &keys {
            let (o, c) = windows[i];
            let moved = if close { c } else { o } + step(k);
            let (lo, hi) = valve_windows::bounds(&tg.slots, windows, i, close, horizon, latest);
            if moved < lo || moved > hi {
                grew.push(k);
            }
        }
        let largest = keys.iter().fold(0.0, |m: f64, x| m.max(step(x.0).abs()));
        let scale = (MAX_VALVE_STEP / largest.max(1e-300)).min(1.0);
        if grew.is_empty() || round + 1 == ACTIVE_SET_ROUNDS {
            take_step(&mut next, &tg, &keys, &|k| scale * step(k));
            break;
        }
        active.extend(grew);
    }
    let next: Vec<(f64, f64)> = if settings.valve_slots.is_empty() {
        next.into_iter()
            .map(|(o, c)| {
                let close = c.clamp(2e-3, horizon);
                (o.clamp(0.0, (close - 2e-3).min(latest)), close)
            })
            .collect()
    } else {
        let mut w = next;
        valve_windows::clamp(&settings.valve_slots, &mut w, horizon, latest);
        w
    };
    let moved = next
        .iter()
        .zip(windows)
        .fold(0.0, |m: f64, (a, b)| m.max((a.0 - b.0).abs()).max((a.1 - b.1).abs()));
    Ok((next, moved))
}

/// The plan of the chosen candidate: its planning graph, the phase durations, the planned and
/// simulated heights (and a forward jump's travel), the check on the scenario's own feet, and
/// the totals `(LM iterations, solves, symbolic analyses)`.
fn finish_plan(
    job: &PreparedJump,
    (settings, aim): (&PlanSettings, Aim),
    c: Candidate,
    (standing, initial): (f64, JumpResult),
    (iterations, solves, analyses): (usize, usize, usize),
    (mut clock, started): (PlanTiming, Instant),
) -> Result<JumpPlan, PlanError> {
    let verification = timed_simulation(job, settings, &c.windows, &mut clock)?;
    let t = Instant::now();
    let planned_job = job_with_slots(job, &settings.slots(job.robot.actuation.actuators.len()), &c.windows)?;
    let mut sw = SimWorkspace::new(&job.robot);
    let on_scenario_feet = simulate(&planned_job, &mut sw, false).map_err(|source| PlanError::Simulation {
        stage: "scenario-feet check",
        source,
    })?;
    let landing = simulate(&to_rest(planned_job), &mut sw, false).map_err(|source| PlanError::Simulation {
        stage: "landing check",
        source,
    })?;
    let mut graph = planning_graph(job, &c.seed, &c.windows, settings, aim)?;
    graph.values = c.values;
    let travel = match aim {
        Aim::Apex { .. } => None,
        Aim::Touchdown { travel, .. } => Some(Travel {
            target: travel,
            planned: aim.reached(&graph, &graph.values)?,
            simulated: super::forward::travel_of(&verification),
        }),
    };
    let explanation = explain(job, settings, &graph, &c.windows, (verification.jump_height, travel))?;
    clock.simulate += t.elapsed();
    let mut report = c.report;
    let dynamics_satisfied = report.final_error <= CONVERGED_ERROR;
    report.iterations = iterations;
    report.time = started.elapsed();
    let mut phases = Vec::with_capacity(graph.phases.len());
    for (p, &d) in graph.phases.iter().zip(&graph.durations) {
        phases.push((p.held.clone(), graph.values.scalar(d).map_err(PlanError::solving)?));
    }
    clock.total = started.elapsed();
    Ok(JumpPlan {
        planned_height: match (aim, aim.split_apex(&graph, &graph.values)?) {
            (Aim::Apex { .. }, _) => aim.reached(&graph, &graph.values)?,
            (Aim::Touchdown { .. }, Some((h, _))) => h,
            (Aim::Touchdown { .. }, None) => highest_knot(&graph, standing)?,
        },
        simulated_height: verification.jump_height,
        travel,
        windows: c.windows,
        phases,
        target_height: match aim {
            Aim::Touchdown { apex: Some((_, h)), .. } => h,
            _ => settings.target_height,
        },
        report,
        size: (graph.values.len(), graph.graph.len()),
        solves,
        dynamics_satisfied,
        verification,
        on_scenario_feet,
        landing,
        initial,
        graph,
        explanation,
        timing: clock,
        symbolic_analyses: analyses,
        settings: settings.clone(),
    })
}

/// The error shares of the goal-constrained graph at the plan, and the limiting valve bound
/// (from hard-valve simulations at the bounds, or a forward jump's warm-start family).
fn explain(
    job: &PreparedJump,
    settings: &PlanSettings,
    tg: &TrajectoryGraph,
    windows: &[(f64, f64)],
    (simulated, travel): (f64, Option<Travel>),
) -> Result<Explanation, PlanError> {
    let evaluation = LmParams {
        max_iterations: 0,
        ..LmParams::default()
    };
    let by_kind = optimize(&tg.graph, &mut tg.values.clone(), evaluation)
        .map_err(PlanError::solving)?
        .by_kind;
    let limiting_bound = match travel {
        Some(t) => {
            let sign = t.target.signum();
            let best = t.simulated.map_or(0.0, |x| sign * x);
            // The family's scan only when the plan itself falls short.
            let farthest = if t.target.abs() > best {
                super::forward::farthest(job, settings, t.target)?
            } else {
                best
            };
            limiting_travel(t.target.abs(), farthest, best).map(|(x, why)| (sign * x, why))
        }
        // The family of every valve open over one window says nothing of a several-window plan.
        None if !settings.valve_slots.is_empty() => None,
        None => {
            let n = windows.len();
            let open = settings.sink;
            let at = |close: f64| simulate_windows(job, &vec![(open, close); n]).map_or(0.0, |r| r.jump_height);
            limiting_bound(
                settings.target_height,
                (at(settings.horizon), at(open + 2e-3), simulated),
                open,
                settings.horizon,
            )
        }
    };
    Ok(Explanation {
        shares: error_shares(&by_kind),
        limiting_bound,
    })
}

/// A converged iterate of the planner.
struct Candidate {
    windows: Vec<(f64, f64)>,
    values: Values,
    seed: Rc<Seed>,
    report: SolveReport,
}

/// The highest knot of `tg`'s torso, m above standing (a forward jump's planned height: its
/// last knot is the touchdown, not the apex).
fn highest_knot(tg: &TrajectoryGraph, standing: f64) -> Result<f64, PlanError> {
    let mut top = f64::NEG_INFINITY;
    for k in &tg.knots {
        top = top.max(tg.values.pose(k.rigid.pose[0]).map_err(PlanError::solving)?.trans.z);
    }
    Ok(top - standing)
}

/// The largest excess of a held foot's ground force over the friction cone at any knot, N:
/// `max(−F_n, |F_t| − μ F_n, 0)`.
fn cone_violation(
    model: &crate::multibody::Model,
    tg: &TrajectoryGraph,
    values: &Values,
    mu: f64,
) -> Result<f64, PlanError> {
    let mut worst: f64 = 0.0;
    for k in &tg.knots {
        for &c in &tg.phases[k.phase].held {
            let pose = values
                .pose(k.rigid.pose[model.contacts[c].link])
                .map_err(PlanError::solving)?;
            let w = values.vector(k.rigid.contact_wrench[c]).map_err(PlanError::solving)?;
            let f = pose.rot * nalgebra::Vector3::new(w[3], w[4], w[5]);
            worst = worst.max(-f.z).max(f.x.hypot(f.y) - mu * f.z);
        }
    }
    Ok(worst)
}

/// The largest component of the last knot's torso twist (rad/s, m/s).
fn twist_of(tg: &TrajectoryGraph, values: &Values) -> Result<f64, PlanError> {
    let last = tg.knots.last().ok_or(PlanError::NoKnots)?;
    let v = values.vector(last.rigid.twist[0]).map_err(PlanError::solving)?;
    Ok(v.iter().fold(0.0, |m: f64, x| m.max(x.abs())))
}

/// The valve windows of the scenario (per actuator, (open, close) s, closes capped at the
/// horizon): the thesis' default valve times the first solve starts from.
fn scenario_windows(job: &PreparedJump, settings: &PlanSettings) -> Result<Vec<(f64, f64)>, PlanError> {
    if !settings.valve_slots.is_empty() {
        return Ok(scenario_slots(job, settings.horizon)?.1);
    }
    job.robot
        .actuation
        .actuators
        .iter()
        .map(|a| {
            inflate_window(&a.valve)
                .map(|(o, c)| (o, c.min(settings.horizon)))
                .ok_or_else(|| {
                    PlanError::Initialization(format!("valve {}: the initial schedule never inflates", a.name))
                })
        })
        .collect()
}

/// The several windows a warm start lays out: the scenario's, moved together so the first
/// opening is a countermovement's sink ([`valve_windows::starting_at`]; the squat jump keeps
/// them where the scenario has them).
pub(super) fn warm_windows(job: &PreparedJump, settings: &PlanSettings) -> Result<Vec<(f64, f64)>, PlanError> {
    let windows = scenario_windows(job, settings)?;
    Ok(if settings.sink > 0.0 {
        valve_windows::starting_at(
            &settings.valve_slots,
            &windows,
            settings.sink,
            settings.horizon,
            settings.latest_opening,
        )
    } else {
        windows
    })
}

/// Every valve window of the scenario that opens before `horizon` (s), per actuator in time
/// order ([`valve_windows::from_schedules`]).
pub fn scenario_slots(job: &PreparedJump, horizon: f64) -> Result<valve_windows::SlotWindows, PlanError> {
    let act = &job.robot.actuation.actuators;
    valve_windows::from_schedules(act.iter().map(|a| (a.name.as_str(), &a.valve)), horizon)
}

/// `settings` planning every window the scenario's valves open before the horizon
/// ([`PlanSettings::valve_slots`]) when some valve has more than one or vents; else unchanged.
pub fn with_scenario_windows(job: &PreparedJump, settings: &PlanSettings) -> Result<PlanSettings, PlanError> {
    let n = job.robot.actuation.actuators.len();
    if !settings.valve_slots.is_empty() {
        valve_windows::check(&settings.valve_slots, n)?;
        return Ok(settings.clone());
    }
    let (slots, _) = scenario_slots(job, settings.horizon)?;
    if valve_windows::is_single(&slots, n) {
        return Ok(settings.clone());
    }
    if settings.symmetric {
        same_windows_in_groups(job, &slots)?;
    }
    Ok(PlanSettings {
        valve_slots: slots,
        ..settings.clone()
    })
}

/// With `--symmetric` the two muscles of a valve group share their windows' times, so they
/// must have the same windows: an error naming both otherwise.
fn same_windows_in_groups(job: &PreparedJump, slots: &[Slot]) -> Result<(), PlanError> {
    let act = &job.robot.actuation.actuators;
    let actions = |i: usize| -> Vec<&str> {
        slots
            .iter()
            .filter(|s| s.actuator == i)
            .map(|s| s.action.name())
            .collect()
    };
    for (i, a) in act.iter().enumerate() {
        let group = super::assemble::valve_group(&a.name, true);
        if let Some((j, b)) = act[..i]
            .iter()
            .enumerate()
            .find(|(j, b)| super::assemble::valve_group(&b.name, true) == group && actions(*j) != actions(i))
        {
            return Err(PlanError::Initialization(format!(
                "--symmetric shares the valve times of {} and {}, so they need the same windows before the horizon: {} has {}, {} has {}",
                b.name,
                a.name,
                b.name,
                actions(j).join(", "),
                a.name,
                actions(i).join(", ")
            )));
        }
    }
    Ok(())
}

/// The trajectory graph solved for consistency only (thesis §5.2's initialization made
/// exact): the jump is simulated with valves open over `windows` (the scenario's when `None`,
/// every window of a valve that has several),
/// the graph filled from it and solved with those valve times held and the last knot at the
/// apex, without a height goal, so the discretized dynamics are satisfied.
pub fn solve_consistent(
    job: &PreparedJump,
    settings: &PlanSettings,
    windows: Option<&[(f64, f64)]>,
    lm: LmParams,
) -> Result<Consistent, PlanError> {
    // Without windows given, the scenario's, all of them when a valve has several (as a plan).
    let resolved;
    let (settings, windows) = match windows {
        Some(w) => (settings, w.to_vec()),
        None => {
            resolved = with_scenario_windows(job, settings)?;
            let w = scenario_windows(job, &resolved)?;
            (&resolved, w)
        }
    };
    let mut clock = PlanTiming::default();
    let sd = seed(job, &windows, settings, &mut clock)?;
    let standing = sd.sim.max_root_height - sd.sim.jump_height;
    let mut tg = assemble(&job.robot, &sd.phases, &sd.knots, &windows, settings)?;
    let mut solvers = Solvers::default();
    let report = project(
        job,
        &sd,
        &windows,
        &mut tg.values,
        (settings, Aim::Apex { standing, height: 0.0 }),
        &lm,
        &mut solvers,
        &mut clock,
    )?;
    Ok(Consistent {
        graph: tg,
        report,
        standing,
        initial: sd.sim,
        phases: sd.phases,
        knots: sd.knots,
    })
}

/// A consistency solve and what it was built from (so later solves reuse the simulation).
pub struct Consistent {
    /// The solved graph.
    pub graph: TrajectoryGraph,
    /// The solver's report.
    pub report: SolveReport,
    /// Standing torso height, m.
    pub standing: f64,
    /// The initial simulation.
    pub initial: JumpResult,
    /// Its contact phases.
    pub phases: Vec<Phase>,
    /// The knots taken from it.
    pub knots: Vec<KnotInit>,
}

/// The planned apex: the last knot's torso height above standing, m.
pub fn apex_height(tg: &TrajectoryGraph, standing: f64) -> Result<f64, PlanError> {
    Aim::Apex { standing, height: 0.0 }.reached(tg, &tg.values)
}

/// The least time limit of a forward jump's simulations, s: a high jump (the bi-articular
/// robot's 0.5 m) touches down after more than the default scenario's 1 s.
const LANDING_TIME_LIMIT: f64 = 5.0;

/// The least time limit of a plan's landing check, s: a 0.15 m squat jump touches down after
/// about 0.9 s, and the landing goal asks for rest within 1.5 s.
pub const LANDING_CHECK_LIMIT: f64 = 3.0;

/// `job` run on through its landing to rest (or a fall), at least [`LANDING_CHECK_LIMIT`].
fn to_rest(mut job: PreparedJump) -> PreparedJump {
    job.scenario.end = EndCondition::Rest;
    job.scenario.time_limit = job.scenario.time_limit.max(LANDING_CHECK_LIMIT);
    job
}

/// The run of `plan`'s landing check ([`JumpPlan::landing`]): `job` (the scenario the plan was
/// made for) with the planned valves and the scenario's feet, run on to rest.
pub fn landing_job(job: &PreparedJump, plan: &JumpPlan) -> Result<PreparedJump, PlanError> {
    let base = match plan.settings.travel {
        Some(_) => to_landing(job),
        None => job.clone(),
    };
    let n = job.robot.actuation.actuators.len();
    Ok(to_rest(job_with_slots(&base, &plan.settings.slots(n), &plan.windows)?))
}

/// `job` simulated to its first touchdown after the flight (a forward jump's plan ends there).
fn to_landing(job: &PreparedJump) -> PreparedJump {
    let mut j = job.clone();
    j.scenario.end = EndCondition::Landing;
    j.scenario.time_limit = j.scenario.time_limit.max(LANDING_TIME_LIMIT);
    j
}

/// `job` with each actuator's valve open over `windows[i]` (hard valves).
pub fn job_with_windows(job: &PreparedJump, windows: &[(f64, f64)]) -> Result<PreparedJump, PlanError> {
    job_with_slots(job, &valve_windows::single(windows.len()), windows)
}

/// `job` with its valves open over `windows`, one per window of `slots` ([`valve_windows`];
/// hard valves); an actuator without a window keeps its schedule.
pub fn job_with_slots(job: &PreparedJump, slots: &[Slot], windows: &[(f64, f64)]) -> Result<PreparedJump, PlanError> {
    let mut j = job.clone();
    for (i, a) in j.robot.actuation.actuators.iter_mut().enumerate() {
        if !slots.iter().zip(windows).any(|(s, _)| s.actuator == i) {
            continue;
        }
        a.valve = valve_windows::schedule_of(slots, windows, i).map_err(|source| PlanError::ValveWindow {
            joint: a.name.clone(),
            source,
        })?;
    }
    Ok(j)
}

/// Simulate `job` with each actuator's valve open over `windows[i]` (hard valves) and the feet
/// pinned as the graph pins them (thesis Fig. 5.3): the planner's verification. Its feet's
/// friction demand ([`JumpResult::feet`]) is what the plan needs of the ground.
pub fn simulate_windows(job: &PreparedJump, windows: &[(f64, f64)]) -> Result<JumpResult, PlanError> {
    simulate_slots(job, &valve_windows::single(windows.len()), windows)
}

/// [`simulate_windows`] with the windows of `slots`.
pub fn simulate_slots(job: &PreparedJump, slots: &[Slot], windows: &[(f64, f64)]) -> Result<JumpResult, PlanError> {
    let mut j = job_with_slots(job, slots, windows)?;
    j.scenario.friction = Friction::Pinned;
    let mut sw = SimWorkspace::new(&j.robot);
    simulate(&j, &mut sw, true).map_err(|source| PlanError::Simulation {
        stage: "verification",
        source,
    })
}

/// Phases of a plan, for reports.
pub fn phase_names(phases: &[Phase], contact_names: &[&str]) -> Vec<String> {
    phases
        .iter()
        .map(|p| match p.held.len() {
            0 => "flight".to_string(),
            n if n == contact_names.len() => "double support".to_string(),
            _ => format!(
                "support on {}",
                p.held.iter().map(|&c| contact_names[c]).collect::<Vec<_>>().join(", ")
            ),
        })
        .collect()
}
