//! Planning one jump end to end (thesis §5.2): initialize from a simulated jump, solve the
//! trajectory graph by Levenberg–Marquardt, read off the valve times, and check them by
//! simulating with hard valves.

use super::PlanError;
use super::assemble::{PlanSettings, TrajectoryGraph, assemble};
use super::initial::{KnotInit, Phase, initial_knots};
use crate::plan::graph::factors::PriorScalar;
use crate::plan::graph::{Damping, LmParams, Noise, SolveReport, optimize};
use crate::pneumatics::{ValveAction, ValveSchedule};
use crate::sim::{JumpResult, PreparedJump, SimWorkspace, simulate};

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
    /// Solves run (consistency, continuation stages, correction).
    pub solves: usize,
    /// The verification run.
    pub verification: JumpResult,
    /// The initial (default-valve) run.
    pub initial: JumpResult,
    /// The solved graph (for trajectories and plots).
    pub graph: TrajectoryGraph,
}

/// The solver settings the planner uses: Marquardt damping (the graph mixes kPa, g/s, N,
/// rad and s, so scale-invariant damping converges where λI stalls).
pub fn planner_lm(max_iterations: usize) -> LmParams {
    LmParams {
        max_iterations,
        step_tol: 1e-14,
        damping: Damping::Marquardt {
            min_diagonal: 1e-6,
            max_diagonal: 1e40,
        },
        ..LmParams::default()
    }
}

/// Plan a jump of `settings.target_height` (thesis §5.2). The graph is first solved without
/// goals, which makes the simulated initial jump consistent with the discretized dynamics;
/// the apex goal is then moved from that height to the target in 1 cm stages, each solve
/// starting from the last (continuation). Finally, if the hard-valve simulation of the plan
/// misses the target by more than 5 mm, the goal is shifted by the miss and solved once more
/// (the sigmoid valves and the trapezoidal discretization bias the planned height by about
/// 1 cm).
pub fn plan_jump(job: &PreparedJump, settings: &PlanSettings, lm: LmParams) -> Result<JumpPlan, PlanError> {
    if !(settings.target_height.is_finite() && settings.target_height > 0.0) {
        return Err(PlanError::Build(format!(
            "target height {} m: expected a positive height",
            settings.target_height
        )));
    }
    let Consistent {
        graph: mut tg,
        report: first,
        standing,
        initial,
        phases,
        knots,
    } = solve_consistent(job, settings, None, lm.clone())?;
    let size = (tg.values.len(), tg.graph.len());
    let windows_of = |tg: &TrajectoryGraph| -> Result<Vec<(f64, f64)>, PlanError> {
        let get = |k| tg.values.scalar(k).map_err(|e| PlanError::Solve(e.to_string()));
        tg.valves
            .iter()
            .map(|&(o, c)| Ok((get(o)?.max(0.0), get(c)?)))
            .collect()
    };
    let initial_windows = windows_of(&tg)?;
    let mut time = first.time;
    let mut iterations = first.iterations;
    let mut solves = 1;
    let mut report = first;
    let h0 = apex_height(&tg, standing)?;
    let stages = (((settings.target_height - h0).abs() / 0.01).ceil() as usize).clamp(1, 6);
    let goal = |tg: &mut TrajectoryGraph, height: f64| -> Result<SolveReport, PlanError> {
        let s = PlanSettings {
            target_height: height,
            ..settings.clone()
        };
        let mut next = assemble(&job.robot, &phases, &knots, &initial_windows, standing, &s)?;
        next.values = tg.values.clone();
        let r = optimize(&next.graph, &mut next.values, lm.clone()).map_err(|e| PlanError::Solve(e.to_string()))?;
        *tg = next;
        Ok(r)
    };
    for k in 1..=stages {
        report = goal(&mut tg, h0 + (settings.target_height - h0) * k as f64 / stages as f64)?;
        time += report.time;
        iterations += report.iterations;
        solves += 1;
    }
    let mut windows = windows_of(&tg)?;
    let mut verification = simulate_windows(job, &windows)?;
    let miss = verification.jump_height - apex_height(&tg, standing)?;
    if (verification.jump_height - settings.target_height).abs() > 5e-3 && miss.abs() < 0.05 {
        report = goal(&mut tg, settings.target_height - miss)?;
        time += report.time;
        iterations += report.iterations;
        solves += 1;
        windows = windows_of(&tg)?;
        verification = simulate_windows(job, &windows)?;
    }
    report.time = time;
    report.iterations = iterations;
    let mut phase_out = Vec::with_capacity(tg.phases.len());
    for (p, &d) in tg.phases.iter().zip(&tg.durations) {
        phase_out.push((
            p.held.clone(),
            tg.values.scalar(d).map_err(|e| PlanError::Solve(e.to_string()))?,
        ));
    }
    Ok(JumpPlan {
        planned_height: apex_height(&tg, standing)?,
        simulated_height: verification.jump_height,
        windows,
        phases: phase_out,
        target_height: settings.target_height,
        report,
        size,
        solves,
        verification,
        initial,
        graph: tg,
    })
}

/// The trajectory graph of `job` solved for consistency only (thesis §5.2's initialization
/// made exact): no goals, the valve close times held at `closes` (per actuator) when given,
/// the openings kept near 0 s by their tie-break prior, so the discretized dynamics are
/// satisfied.
pub fn solve_consistent(
    job: &PreparedJump,
    settings: &PlanSettings,
    closes: Option<&[f64]>,
    lm: LmParams,
) -> Result<Consistent, PlanError> {
    let initial_windows: Vec<(f64, f64)> = job
        .robot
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
        .collect::<Result<_, _>>()?;
    let (phases, knots, initial) = initial_knots(job, settings.steps_per_phase)?;
    let standing = initial.max_root_height - initial.jump_height;
    let quiet = PlanSettings {
        goal_sigma: 1e6,
        ..settings.clone()
    };
    let mut tg = assemble(&job.robot, &phases, &knots, &initial_windows, standing, &quiet)?;
    if let Some(w) = closes {
        for (&(_, c), &wc) in tg.valves.iter().zip(w) {
            tg.graph
                .add(PriorScalar::new(c, wc, Noise::isotropic(1, 1e-7).map_err(err)?).map_err(err)?);
        }
    }
    let report = optimize(&tg.graph, &mut tg.values, lm).map_err(|e| PlanError::Solve(e.to_string()))?;
    Ok(Consistent {
        graph: tg,
        report,
        standing,
        initial,
        phases,
        knots,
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

fn err<E: std::fmt::Display>(e: E) -> PlanError {
    PlanError::Build(e.to_string())
}

/// The planned apex: the last knot's torso height above standing, m.
pub fn apex_height(tg: &TrajectoryGraph, standing: f64) -> Result<f64, PlanError> {
    let last = tg.knots.last().ok_or_else(|| PlanError::Solve("no knots".into()))?;
    let torso = tg
        .values
        .pose(last.rigid.pose[0])
        .map_err(|e| PlanError::Solve(e.to_string()))?;
    Ok(torso.trans.z - standing)
}

/// Simulate `job` with each actuator's valve open over `windows[i]` (hard valves).
pub fn simulate_windows(job: &PreparedJump, windows: &[(f64, f64)]) -> Result<JumpResult, PlanError> {
    let mut j = job.clone();
    for (a, &(o, c)) in j.robot.actuation.actuators.iter_mut().zip(windows) {
        a.valve = ValveSchedule::window(o.max(0.0), c.max(o.max(0.0) + 1e-4))
            .map_err(|e| PlanError::Solve(format!("joint {}: planned valve window: {e}", a.joint)))?;
    }
    let mut sw = SimWorkspace::new(&j.robot);
    simulate(&j, &mut sw, true).map_err(|e| PlanError::Solve(format!("verification simulation: {e}")))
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

    /// The largest whitened residual of each kind at the values as initialized.
    fn initial_residuals(steps: usize) -> Vec<(&'static str, f64)> {
        let job = default_job();
        let settings = PlanSettings {
            steps_per_phase: steps,
            ..PlanSettings::default()
        };
        let (phases, knots, initial) = initial_knots(&job, steps).unwrap();
        let windows: Vec<(f64, f64)> = job
            .robot
            .actuation
            .actuators
            .iter()
            .map(|a| inflate_window(&a.valve).unwrap())
            .collect();
        let standing = initial.max_root_height - initial.jump_height;
        let mut tg = assemble(&job.robot, &phases, &knots, &windows, standing, &settings).unwrap();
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
        let get = |v: &[(&str, f64)], k: &str| v.iter().find(|x| x.0 == k).map_or(0.0, |x| x.1);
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
        ] {
            assert!(get(&fine, kind) < 1e-6, "{kind}: {}", get(&fine, kind));
        }
        // Trapezoidal collocation error shrinks as knots are added (halving the step at least
        // halves it; the hard valve switches of the simulated jump keep it from full order).
        for kind in ["scalar_trapezoid", "vector_trapezoid", "pose_trapezoid"] {
            let (c, f) = (get(&coarse, kind), get(&fine, kind));
            assert!(f < c / 2.0, "{kind}: {c:e} at 10 steps, {f:e} at 20");
        }
    }

    #[test]
    fn the_consistent_trajectory_tracks_the_simulated_jump_and_its_valve_times() {
        let job = default_job();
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
            } = solve_consistent(&job, &settings, Some(&[close; 4]), lm()).unwrap();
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
        let job = default_job();
        let settings = PlanSettings {
            target_height: 0.13,
            steps_per_phase: 20,
            ..PlanSettings::default()
        };
        let plan = plan_jump(&job, &settings, planner_lm(150)).unwrap();
        // The default schedule (0–150 ms) jumps 0.153 m; 0.13 m needs less air.
        assert!(plan.windows.iter().all(|w| w.1 < 0.148), "{:?}", plan.windows);
        assert!(
            (plan.simulated_height - 0.13).abs() < 0.02,
            "simulated {}",
            plan.simulated_height
        );
        assert!(
            (plan.planned_height - 0.13).abs() < 0.01,
            "planned {}",
            plan.planned_height
        );
    }
}
