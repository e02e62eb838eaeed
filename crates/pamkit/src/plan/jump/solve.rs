//! Planning one jump end to end (thesis §5.2): initialize from a simulated jump, solve the
//! trajectory graph by Levenberg–Marquardt, read off the valve times, and check them by
//! simulating with hard valves.

use std::rc::Rc;

use super::PlanError;
use super::assemble::{PlanSettings, TrajectoryGraph, assemble};
use super::explain::{Explanation, error_shares, limiting_bound};
use super::initial::{KnotInit, Phase, initial_knots};
use crate::plan::graph::{Damping, LmParams, LmSolver, SolveReport, Values, optimize};
use crate::pneumatics::{ValveAction, ValveSchedule};
use crate::sim::{Friction, JumpResult, PreparedJump, SimWorkspace, simulate};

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

/// A planned jump.
pub struct JumpPlan {
    /// Valve (open, close) times per actuator, s.
    pub windows: Vec<(f64, f64)>,
    /// Per phase: the contacts held and the duration, s.
    pub phases: Vec<(Vec<usize>, f64)>,
    /// Target jump height, m.
    pub target_height: f64,
    /// Jump height of the planned trajectory, m.
    pub planned_height: f64,
    /// Jump height when the plan's valve times are simulated with hard valves, m.
    pub simulated_height: f64,
    /// The last solve's report (remaining error by factor kind); its iteration count and time
    /// are the totals over all stages.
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
    /// The initial (default-valve) run.
    pub initial: JumpResult,
    /// The solved graph (for trajectories and plots).
    pub graph: TrajectoryGraph,
    /// Where the remaining error of the goal-constrained graph lies, and the bound that limits
    /// the jump (for plans that miss).
    pub explanation: Explanation,
}

/// The solver settings the planner uses: Marquardt damping (the graph mixes kPa, g/s, N,
/// rad and s, so scale-invariant damping converges where λI stalls).
pub fn planner_lm(max_iterations: usize) -> LmParams {
    LmParams {
        max_iterations,
        step_tol: 1e-14,
        initial_lambda: 1e-12,
        damping: Damping::Marquardt {
            min_diagonal: 1e-6,
            max_diagonal: 1e40,
        },
        ..LmParams::default()
    }
}

/// Most outer (Gauss–Newton step + projection) iterations of one plan.
pub const MAX_OUTER: usize = 16;
/// Largest change of any valve time in one outer iteration, s (a trust region on the controls).
const MAX_VALVE_STEP: f64 = 0.02;
/// A projection has converged when its total whitened error is below this (every constraint
/// within about one σ).
const CONVERGED_ERROR: f64 = 1.0;
/// The graph's goal is moved only when the bias correction changes it by more than this, m.
const GOAL_TOLERANCE: f64 = 5e-4;
/// A plan is accepted when its hard-valve simulation is this close to the target, m.
const ACCEPT_MISS: f64 = 3e-3;
/// The plan stops when this many verified iterates in a row bring the simulation less than
/// [`STALL_GAIN`] closer to the target (a target out of reach).
const STALL_ITERATIONS: usize = 3;
/// See [`STALL_ITERATIONS`], m.
const STALL_GAIN: f64 = 2e-3;
/// σ of the priors that hold the valve times during a projection, s.
const HOLD_SIGMA: f64 = 1e-6;
/// σ of the apex condition (zero vertical torso velocity), m/s: the apex height is second order
/// in it (0.01 m/s is 5 µm of height), and a tight σ makes the flight duration stiff.
const APEX_SIGMA: f64 = 1e-2;
/// Relative (Marquardt) damping of the Gauss–Newton steps on the controls: as little as keeps
/// the factorization positive definite (1e-10 already shortens the steps 30×, because the
/// controls act through thousands of stiffly constrained states).
const STEP_DAMPING: f64 = 1e-16;

/// A simulated jump cut into phases and knots: what a graph is filled from.
struct Seed {
    phases: Vec<Phase>,
    knots: Vec<KnotInit>,
    sim: JumpResult,
}

fn seed(job: &PreparedJump, windows: &[(f64, f64)], steps: usize) -> Result<Seed, PlanError> {
    let (phases, knots, sim) = initial_knots(&job_with_windows(job, windows)?, steps)?;
    Ok(Seed { phases, knots, sim })
}

/// The planning graph: the trajectory graph with the apex condition and the height goal.
fn planning_graph(
    job: &PreparedJump,
    sd: &Seed,
    windows: &[(f64, f64)],
    settings: &PlanSettings,
    apex_z: f64,
) -> Result<TrajectoryGraph, PlanError> {
    let mut tg = assemble(&job.robot, &sd.phases, &sd.knots, windows, settings)?;
    tg.add_apex(APEX_SIGMA)?;
    tg.add_height_goal(apex_z, settings.goal_sigma)?;
    Ok(tg)
}

/// Restore the discretized dynamics at `values` with the valve times held at `windows`.
fn project(
    job: &PreparedJump,
    sd: &Seed,
    windows: &[(f64, f64)],
    values: &mut Values,
    settings: &PlanSettings,
    lm: &LmParams,
) -> Result<SolveReport, PlanError> {
    let mut tg = assemble(&job.robot, &sd.phases, &sd.knots, windows, settings)?;
    tg.hold_valves(windows, HOLD_SIGMA)?;
    tg.add_apex(APEX_SIGMA)?;
    optimize(&tg.graph, values, lm.clone()).map_err(PlanError::solving)
}

/// Plan a jump of `settings.target_height` (thesis §5.2) by a feasible-path Gauss–Newton
/// method on the trajectory graph.
///
/// 1. As in the thesis, the jump is simulated with the scenario's valve times and every
///    variable of the graph is filled from that trajectory; a first solve with the valve
///    times held makes it satisfy the discretized dynamics exactly.
/// 2. Each outer iteration takes the Gauss–Newton step of the whole graph — dynamics, apex
///    and height goal, bounds and tie-breaks — which moves the valve times and every state
///    along the linearized dynamics toward the goal (limited to 20 ms on any valve time), then
///    *projects*: the valve times are held and the graph solved again, so every iterate is a
///    trajectory that obeys the dynamics rather than a compromise between dynamics and goal.
///    A projection that fails re-seeds the graph by simulating the current valve times.
/// 3. Every iterate that obeys the dynamics is simulated with hard valves. Trapezoidal
///    collocation on 10–20 ms steps biases the planned height (about 1 cm at 12 steps per
///    phase, falling as 1/n²), so the graph's goal is the target minus the bias measured at
///    the current valve times; the iteration stops when the simulation is within 3 mm.
///
/// `lm` is used for the projections. The plan returned is the one whose simulation came
/// closest to the target; the caller decides whether that is close enough.
pub fn plan_jump(job: &PreparedJump, settings: &PlanSettings, lm: LmParams) -> Result<JumpPlan, PlanError> {
    plan_jump_with_progress(job, settings, lm, &mut |_| {})
}

/// One outer iteration of the planner, for progress reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanProgress {
    /// Outer iteration (1-based; at most [`MAX_OUTER`]).
    pub iteration: usize,
    /// Hard-valve simulated jump of the current valve times, m.
    pub simulated_height: f64,
}

/// [`plan_jump`], calling `progress` after every outer iteration.
pub fn plan_jump_with_progress(
    job: &PreparedJump,
    settings: &PlanSettings,
    lm: LmParams,
    progress: &mut dyn FnMut(PlanProgress),
) -> Result<JumpPlan, PlanError> {
    check_target(settings)?;
    let started = std::time::Instant::now();
    let mut windows = scenario_windows(job, settings)?;
    let mut sd = Rc::new(seed(job, &windows, settings.steps_per_phase)?);
    let initial = sd.sim.clone();
    let standing = initial.max_root_height - initial.jump_height;
    let mut goal = settings.target_height;
    let mut tg = planning_graph(job, &sd, &windows, settings, standing + goal)?;
    let mut values = tg.values.clone();
    let mut proj = project(job, &sd, &windows, &mut values, settings, &lm)?;
    let mut iterations = proj.iterations;
    let mut solves = 1;
    let mut best: Option<(f64, Candidate)> = None;
    let mut stalled = 0;
    for outer in 0..MAX_OUTER {
        let converged = proj.final_error <= CONVERGED_ERROR;
        let height = apex_of(&tg, &values, standing)?;
        if converged {
            let it = Iterate {
                windows: &windows,
                values: &values,
                seed: &sd,
                goal,
                report: &proj,
                planned: height,
            };
            let (stop, next_goal) = record_converged(job, settings, it, &mut best, &mut stalled, outer, progress)?;
            if stop {
                break;
            }
            if (next_goal - goal).abs() > GOAL_TOLERANCE {
                goal = next_goal;
                tg = planning_graph(job, &sd, &windows, settings, standing + goal)?;
            }
        }
        let (next, moved) = control_step(&tg, &mut values, &lm, &windows, settings.horizon)?;
        solves += 1;
        windows = next;
        if moved < 1e-6 && converged {
            // The bounds stop the controls (the target is out of reach): keep what we have.
            break;
        }
        proj = project(job, &sd, &windows, &mut values, settings, &lm)?;
        iterations += proj.iterations;
        solves += 1;
        if proj.final_error > CONVERGED_ERROR {
            // Too far from the seed for the linearization: re-seed from a simulation.
            sd = Rc::new(seed(job, &windows, settings.steps_per_phase)?);
            tg = planning_graph(job, &sd, &windows, settings, standing + goal)?;
            values = tg.values.clone();
            proj = project(job, &sd, &windows, &mut values, settings, &lm)?;
            iterations += proj.iterations;
            solves += 1;
        }
    }
    let c = match best {
        Some((_, c)) => c,
        // The goal was never met (out of reach or not converged): report where we are.
        None => Candidate {
            verification: simulate_windows(job, &windows)?,
            windows,
            values,
            seed: sd,
            goal,
            report: proj,
        },
    };
    finish_plan(job, settings, c, standing, initial, (iterations, solves), started)
}

/// The target height must be positive and finite.
fn check_target(settings: &PlanSettings) -> Result<(), PlanError> {
    if settings.target_height.is_finite() && settings.target_height > 0.0 {
        Ok(())
    } else {
        Err(PlanError::Setting {
            name: "target height",
            value: settings.target_height,
            unit: "m",
            expected: "a positive, finite height",
        })
    }
}

/// A converged iterate of the planner, by reference.
struct Iterate<'a> {
    windows: &'a [(f64, f64)],
    values: &'a Values,
    seed: &'a Rc<Seed>,
    goal: f64,
    report: &'a SolveReport,
    /// Its planned jump height, m.
    planned: f64,
}

/// Every converged iterate is a plan: simulate it with hard valves (about a millisecond),
/// keep it if it misses the target least, count stalls, and aim the graph at the target
/// corrected by its discretization bias there, `goal = target − (simulated − planned)`.
/// Returns whether to stop, and that next goal.
fn record_converged(
    job: &PreparedJump,
    settings: &PlanSettings,
    it: Iterate<'_>,
    best: &mut Option<(f64, Candidate)>,
    stalled: &mut usize,
    outer: usize,
    progress: &mut dyn FnMut(PlanProgress),
) -> Result<(bool, f64), PlanError> {
    let verification = simulate_windows(job, it.windows)?;
    progress(PlanProgress {
        iteration: outer + 1,
        simulated_height: verification.jump_height,
    });
    let miss = verification.jump_height - settings.target_height;
    let next_goal = settings.target_height - (verification.jump_height - it.planned);
    let candidate = Candidate {
        windows: it.windows.to_vec(),
        values: it.values.clone(),
        seed: Rc::clone(it.seed),
        goal: it.goal,
        report: it.report.clone(),
        verification,
    };
    match best {
        Some((m, _)) if miss.abs() > m.abs() - STALL_GAIN => *stalled += 1,
        _ => *stalled = 0,
    }
    if best.as_ref().is_none_or(|(m, _)| miss.abs() < m.abs()) {
        *best = Some((miss, candidate));
    }
    Ok((miss.abs() <= ACCEPT_MISS || *stalled >= STALL_ITERATIONS, next_goal))
}

/// The Gauss–Newton step of the whole graph, scaled so no valve time moves more than
/// [`MAX_VALVE_STEP`], then clamped to valid windows: the new windows and how far they moved, s.
fn control_step(
    tg: &TrajectoryGraph,
    values: &mut Values,
    lm: &LmParams,
    windows: &[(f64, f64)],
    horizon: f64,
) -> Result<(Vec<(f64, f64)>, f64), PlanError> {
    let mut solver = LmSolver::new(&tg.graph, values, lm.clone()).map_err(PlanError::solving)?;
    solver
        .gauss_newton_step(&tg.graph, values, STEP_DAMPING)
        .map_err(PlanError::solving)?;
    let largest = tg
        .valves
        .iter()
        .flat_map(|&(o, c)| [solver.step_of(o), solver.step_of(c)])
        .flatten()
        .fold(0.0, |m: f64, d| m.max(d.abs()));
    let scale = (MAX_VALVE_STEP / largest.max(1e-300)).min(1.0);
    solver.apply_step(values, scale);
    let next = clamp_windows(tg, values, horizon)?;
    write_windows(tg, values, &next)?;
    let moved = next
        .iter()
        .zip(windows)
        .fold(0.0, |m: f64, (a, b)| m.max((a.0 - b.0).abs()).max((a.1 - b.1).abs()));
    Ok((next, moved))
}

/// The plan of the chosen candidate: its graph rebuilt at its goal, the phase durations, the
/// planned and simulated heights, and the totals `(LM iterations, solves)`.
fn finish_plan(
    job: &PreparedJump,
    settings: &PlanSettings,
    c: Candidate,
    standing: f64,
    initial: JumpResult,
    (iterations, solves): (usize, usize),
    started: std::time::Instant,
) -> Result<JumpPlan, PlanError> {
    let explanation = explain(job, settings, &c, standing)?;
    let mut graph = planning_graph(job, &c.seed, &c.windows, settings, standing + c.goal)?;
    graph.values = c.values;
    let mut report = c.report;
    let dynamics_satisfied = report.final_error <= CONVERGED_ERROR;
    report.iterations = iterations;
    report.time = started.elapsed();
    let mut phases = Vec::with_capacity(graph.phases.len());
    for (p, &d) in graph.phases.iter().zip(&graph.durations) {
        phases.push((p.held.clone(), graph.values.scalar(d).map_err(PlanError::solving)?));
    }
    Ok(JumpPlan {
        planned_height: apex_height(&graph, standing)?,
        simulated_height: c.verification.jump_height,
        windows: c.windows,
        phases,
        target_height: settings.target_height,
        report,
        size: (graph.values.len(), graph.graph.len()),
        solves,
        dynamics_satisfied,
        verification: c.verification,
        initial,
        graph,
        explanation,
    })
}

/// The error shares of the graph with its goal at the target itself (not the bias-shifted
/// goal the iterate solved for), and the limiting valve bound.
fn explain(
    job: &PreparedJump,
    settings: &PlanSettings,
    c: &Candidate,
    standing: f64,
) -> Result<Explanation, PlanError> {
    let tg = planning_graph(job, &c.seed, &c.windows, settings, standing + settings.target_height)?;
    let mut values = c.values.clone();
    let evaluation = LmParams {
        max_iterations: 0,
        ..LmParams::default()
    };
    let report = optimize(&tg.graph, &mut values, evaluation).map_err(PlanError::solving)?;
    let n = c.windows.len();
    let at = |close: f64| simulate_windows(job, &vec![(0.0, close); n]).map_or(0.0, |r| r.jump_height);
    Ok(Explanation {
        shares: error_shares(&report.by_kind),
        limiting_bound: limiting_bound(
            settings.target_height,
            (at(settings.horizon), at(2e-3), c.verification.jump_height),
            settings.horizon,
        ),
    })
}

/// A verified iterate of the planner.
struct Candidate {
    windows: Vec<(f64, f64)>,
    values: Values,
    seed: Rc<Seed>,
    goal: f64,
    report: SolveReport,
    verification: JumpResult,
}

/// The valve windows held in `values`, clamped to 0 ≤ t_o ≤ t_c − 2 ms, t_c ≤ `horizon`.
fn clamp_windows(tg: &TrajectoryGraph, values: &Values, horizon: f64) -> Result<Vec<(f64, f64)>, PlanError> {
    let get = |k| values.scalar(k).map_err(PlanError::solving);
    tg.valves
        .iter()
        .map(|&(o, c)| {
            let close = get(c)?.clamp(2e-3, horizon);
            Ok((get(o)?.clamp(0.0, close - 2e-3), close))
        })
        .collect()
}

/// Write `windows` into the valve-time variables.
fn write_windows(tg: &TrajectoryGraph, values: &mut Values, windows: &[(f64, f64)]) -> Result<(), PlanError> {
    for (&(o, c), &(wo, wc)) in tg.valves.iter().zip(windows) {
        values.set_scalar(o, wo).map_err(PlanError::solving)?;
        values.set_scalar(c, wc).map_err(PlanError::solving)?;
    }
    Ok(())
}

/// The apex height of `values` in `tg`'s layout, m above standing.
fn apex_of(tg: &TrajectoryGraph, values: &Values, standing: f64) -> Result<f64, PlanError> {
    let last = tg.knots.last().ok_or(PlanError::NoKnots)?;
    let torso = values.pose(last.rigid.pose[0]).map_err(PlanError::solving)?;
    Ok(torso.trans.z - standing)
}

/// The valve windows of the scenario (per actuator, (open, close) s, closes capped at the
/// horizon): the thesis' default valve times the first solve starts from.
fn scenario_windows(job: &PreparedJump, settings: &PlanSettings) -> Result<Vec<(f64, f64)>, PlanError> {
    job.robot
        .actuation
        .actuators
        .iter()
        .map(|a| {
            inflate_window(&a.valve)
                .map(|(o, c)| (o, c.min(settings.horizon)))
                .ok_or_else(|| {
                    PlanError::Initialization(format!("joint {}: the initial schedule never inflates", a.joint))
                })
        })
        .collect()
}

/// The trajectory graph solved for consistency only (thesis §5.2's initialization made
/// exact): the jump is simulated with valves open over `windows` (the scenario's when `None`),
/// the graph filled from it and solved with those valve times held and the last knot at the
/// apex, without a height goal, so the discretized dynamics are satisfied.
pub fn solve_consistent(
    job: &PreparedJump,
    settings: &PlanSettings,
    windows: Option<&[(f64, f64)]>,
    lm: LmParams,
) -> Result<Consistent, PlanError> {
    let windows = match windows {
        Some(w) => w.to_vec(),
        None => scenario_windows(job, settings)?,
    };
    let sd = seed(job, &windows, settings.steps_per_phase)?;
    let standing = sd.sim.max_root_height - sd.sim.jump_height;
    let mut tg = assemble(&job.robot, &sd.phases, &sd.knots, &windows, settings)?;
    let report = project(job, &sd, &windows, &mut tg.values, settings, &lm)?;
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
    apex_of(tg, &tg.values, standing)
}

/// `job` with each actuator's valve open over `windows[i]` (hard valves).
pub fn job_with_windows(job: &PreparedJump, windows: &[(f64, f64)]) -> Result<PreparedJump, PlanError> {
    let mut j = job.clone();
    for (a, &(o, c)) in j.robot.actuation.actuators.iter_mut().zip(windows) {
        a.valve =
            ValveSchedule::window(o.max(0.0), c.max(o.max(0.0) + 1e-4)).map_err(|source| PlanError::ValveWindow {
                joint: a.joint.clone(),
                source,
            })?;
    }
    Ok(j)
}

/// Simulate `job` with each actuator's valve open over `windows[i]` (hard valves) and the feet
/// pinned as the graph pins them (thesis Fig. 5.3): the planner's verification. Its feet's
/// friction demand ([`JumpResult::feet`]) is what the plan needs of the ground.
pub fn simulate_windows(job: &PreparedJump, windows: &[(f64, f64)]) -> Result<JumpResult, PlanError> {
    let mut j = job_with_windows(job, windows)?;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Robot;
    use crate::sim::{Scenario, prepare};

    fn default_job() -> PreparedJump {
        let robot = Robot::jumping_robot().unwrap();
        let joints: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.joint.as_str()).collect();
        prepare(&robot, &Scenario::default_jump(&joints)).unwrap()
    }

    fn lm() -> LmParams {
        planner_lm(300)
    }

    /// The default jump with each antagonistic spring engaging at the start pose (the
    /// pre-correction model), for the tests of the collocation method itself: its legs do not
    /// swing through hyperextension in flight, so 10–20 knots resolve the flight. On the
    /// built-in robot the springs engage only past straight, the knees swing 1.3 rad past it at
    /// 25 rad/s, and 12 knots bias the apex by 3.5 cm (20 knots: 1.6 cm) with consistency
    /// solves of 500–1000 iterations — the planner issue's to fix.
    fn resolved_flight_job() -> PreparedJump {
        let mut job = default_job();
        for a in &mut job.robot.actuation.actuators {
            a.loads.spring_engage_angle = a.attach_angle;
        }
        job
    }

    /// The largest whitened residual of each kind at the values as initialized.
    fn initial_residuals(steps: usize) -> Vec<(&'static str, f64)> {
        let job = default_job();
        let settings = PlanSettings {
            steps_per_phase: steps,
            ..PlanSettings::default()
        };
        let (phases, knots, _) = initial_knots(&job, steps).unwrap();
        let windows: Vec<(f64, f64)> = job
            .robot
            .actuation
            .actuators
            .iter()
            .map(|a| inflate_window(&a.valve).unwrap())
            .collect();
        let mut tg = assemble(&job.robot, &phases, &knots, &windows, &settings).unwrap();
        let r = optimize(
            &tg.graph,
            &mut tg.values,
            LmParams {
                max_iterations: 0,
                ..LmParams::default()
            },
        )
        .unwrap();
        r.by_kind
            .iter()
            .map(|k| (k.kind, k.max_abs_whitened * settings.constraint_sigma))
            .collect()
    }

    #[test]
    fn the_graph_on_a_simulated_jump_is_consistent_and_collocation_error_shrinks_with_knots() {
        let coarse = initial_residuals(10);
        let fine = initial_residuals(20);
        let get = |v: &[(&str, f64)], k: &str| v.iter().find(|x| x.0 == k).map(|x| x.1).expect(k);
        // Every algebraic physics factor holds on the simulator's own states (in its units).
        for kind in [
            "joint_pose",
            "joint_twist",
            "joint_acceleration",
            "link_wrench",
            "pin_moment",
            "aerial",
            "ideal_gas",
            "tank_gas",
            "tube_flow",
            "muscle_volume",
            "muscle_force",
            "tendon",
            "joint_torque",
            "foot_acceleration",
            "air_conservation",
        ] {
            assert!(get(&fine, kind) < 1e-6, "{kind}: {}", get(&fine, kind));
        }
        // Trapezoidal collocation error shrinks as knots are added (halving the step at least
        // halves it; the hard valve switches of the simulated jump keep it from full order).
        for kind in [
            "scalar_trapezoid",
            "vector_trapezoid",
            "pose_trapezoid",
            "valve_step_mass",
        ] {
            let (c, f) = (get(&coarse, kind), get(&fine, kind));
            assert!(f < c / 2.0, "{kind}: {c:e} at 10 steps, {f:e} at 20");
        }
    }

    #[test]
    fn the_consistent_trajectory_tracks_the_simulated_jump_and_its_valve_times() {
        let job = resolved_flight_job();
        let settings = PlanSettings {
            steps_per_phase: 20,
            ..PlanSettings::default()
        };
        let mut heights = Vec::new();
        for close in [0.15, 0.12] {
            let w = vec![(0.0, close); 4];
            let Consistent {
                graph: tg,
                report,
                standing,
                ..
            } = solve_consistent(&job, &settings, Some(&w), lm()).unwrap();
            assert!(report.converged() && report.final_error < 1e-3, "{report}");
            let planned = apex_height(&tg, standing).unwrap();
            let simulated = simulate_windows(&job, &w).unwrap().jump_height;
            assert!(
                (planned - simulated).abs() < 0.015,
                "close {close}: planned {planned} simulated {simulated}"
            );
            heights.push(planned);
        }
        // Closing the valves earlier lowers the planned jump, as it lowers the simulated one.
        assert!(heights[1] < heights[0] - 0.01, "{heights:?}");
    }

    #[test]
    fn a_lower_jump_is_planned_by_closing_the_valves_earlier_and_simulates_near_its_target() {
        let job = resolved_flight_job();
        let settings = PlanSettings {
            target_height: 0.12,
            ..PlanSettings::default()
        };
        let plan = plan_jump(&job, &settings, lm()).unwrap();
        // The default schedule (0–150 ms) jumps 0.153 m; 0.12 m needs less air.
        assert!(plan.windows.iter().all(|w| w.1 < 0.14), "{:?}", plan.windows);
        assert!(
            (plan.simulated_height - 0.12).abs() <= ACCEPT_MISS,
            "simulated {}",
            plan.simulated_height
        );
        // The tie-breaks: openings stay at 0 s, the groups close together.
        assert!(plan.windows.iter().all(|w| w.0 < 3e-3), "{:?}", plan.windows);
        let closes: Vec<f64> = plan.windows.iter().map(|w| w.1).collect();
        let spread = closes.iter().fold(0.0, |m: f64, c| m.max((c - closes[0]).abs()));
        assert!(spread < 5e-3, "{closes:?}");
        // The planned trajectory obeys the discretized dynamics and meets its (bias-shifted)
        // goal: 12 steps per phase plan about 1 cm low.
        assert!(plan.report.final_error < CONVERGED_ERROR, "{}", plan.report);
        let bias = plan.simulated_height - plan.planned_height;
        assert!(
            bias > 0.0 && bias < 0.02,
            "planned {} simulated {}",
            plan.planned_height,
            plan.simulated_height
        );
    }

    #[test]
    fn an_unreachable_target_returns_its_closest_plan_and_no_false_success() {
        let job = default_job();
        let settings = PlanSettings {
            target_height: 0.3,
            ..PlanSettings::default()
        };
        let plan = plan_jump(&job, &settings, lm()).unwrap();
        let open = simulate_windows(&job, &[(0.0, settings.horizon); 4])
            .unwrap()
            .jump_height;
        // No panic and no false success: the best plan found is reported, at least as high as
        // the valves held open to the horizon and far below the target.
        assert!(plan.simulated_height < 0.25, "{}", plan.simulated_height);
        assert!(plan.dynamics_satisfied, "the closest plan still obeys the dynamics");
        assert!(
            plan.simulated_height > open - 0.01,
            "best {} open to the horizon {open}",
            plan.simulated_height
        );
        // It explains itself: the closest reachable height is the valves held open to the
        // horizon (the bound), and the goal carries most of the remaining error.
        let e = &plan.explanation;
        let (closest, why) = e.limiting_bound.clone().expect("the horizon limits a 0.3 m jump");
        assert_eq!(
            closest,
            open.max(plan.simulated_height),
            "the better of the bound's and the plan's"
        );
        assert!(why.contains("whole planning horizon (0–400 ms)"), "{why}");
        assert_eq!(e.shares.first().map(|s| s.0), Some("goal"), "{e:?}");
        assert!(e.shares[0].1 > 0.5, "{e:?}");
    }

    #[test]
    fn the_planning_bias_falls_as_the_square_of_the_step() {
        // Planned against simulated height at the same valve times, from consistency solves.
        let job = resolved_flight_job();
        let w = vec![(0.0, 0.12); 4];
        let simulated = simulate_windows(&job, &w).unwrap().jump_height;
        let bias = |steps| {
            let settings = PlanSettings {
                steps_per_phase: steps,
                ..PlanSettings::default()
            };
            let c = solve_consistent(&job, &settings, Some(&w), lm()).unwrap();
            assert!(c.report.final_error < CONVERGED_ERROR, "{}", c.report);
            simulated - apex_height(&c.graph, c.standing).unwrap()
        };
        let (coarse, fine) = (bias(10), bias(20));
        assert!(coarse > 0.0 && fine > 0.0, "{coarse} {fine}");
        // Second order: halving the step divides the bias by about 4 (at least 3).
        assert!(coarse / fine > 3.0, "bias {coarse} at 10 steps, {fine} at 20");
    }
}
