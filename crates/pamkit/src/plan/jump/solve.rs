//! Planning one jump end to end (thesis §5.2): initialize from a simulated jump, solve the
//! trajectory graph by Levenberg–Marquardt, read off the valve times, and check them by
//! simulating with hard valves.

use super::PlanError;
use super::assemble::{PlanSettings, TrajectoryGraph, assemble};
use super::initial::{Phase, initial_knots};
use crate::pneumatics::{ValveAction, ValveSchedule};
use crate::plan::graph::{LmParams, SolveReport, optimize};
use crate::sim::{JumpResult, PreparedJump, SimWorkspace, simulate};

/// A planned jump.
pub struct JumpPlan {
    /// Valve (open, close) times per actuator, s.
    pub windows: Vec<(f64, f64)>,
    /// Phase durations, s, and the contacts held in each phase.
    pub phases: Vec<(Vec<usize>, f64)>,
    /// Target jump height, m.
    pub target_height: f64,
    /// Jump height of the planned trajectory, m.
    pub planned_height: f64,
    /// Jump height when the plan's valve times are simulated with hard valves, m.
    pub simulated_height: f64,
    /// The solver's report (errors, iterations, time, remaining error by factor kind).
    pub report: SolveReport,
    /// Graph size: variables and factors.
    pub size: (usize, usize),
    /// The verification run.
    pub verification: JumpResult,
    /// The initial (default-valve) run.
    pub initial: JumpResult,
    /// The solved graph (for trajectories and plots).
    pub graph: TrajectoryGraph,
}

/// The first inflate window of a valve schedule: (open, close) s.
pub fn inflate_window(v: &ValveSchedule) -> Option<(f64, f64)> {
    let ev = v.events();
    let open = ev.iter().position(|e| e.action == ValveAction::Inflate)?;
    let close = ev[open + 1..].iter().find(|e| e.action != ValveAction::Inflate).map_or(f64::INFINITY, |e| e.time);
    Some((ev[open].time, close))
}

/// Plan a jump of `settings.target_height` for `job` (its valve schedules give the initial guess).
pub fn plan_jump(job: &PreparedJump, settings: &PlanSettings, lm: LmParams) -> Result<JumpPlan, PlanError> {
    if !(settings.target_height.is_finite() && settings.target_height > 0.0) {
        return Err(PlanError::Build(format!(
            "target height {} m: expected a positive height",
            settings.target_height
        )));
    }
    let windows: Vec<(f64, f64)> = job
        .robot
        .actuation
        .actuators
        .iter()
        .map(|a| {
            inflate_window(&a.valve)
                .map(|(o, c)| (o, c.min(settings.horizon)))
                .ok_or_else(|| PlanError::Initialization(format!("joint {}: the initial schedule never inflates", a.joint)))
        })
        .collect::<Result<_, _>>()?;
    let (phases, knots, initial) = initial_knots(job, settings.steps_per_phase)?;
    let standing = initial.max_root_height - initial.jump_height;
    let mut tg = assemble(&job.robot, &phases, &knots, &windows, standing, settings)?;
    let size = (tg.values.len(), tg.graph.len());
    let report = optimize(&tg.graph, &mut tg.values, lm).map_err(|e| PlanError::Solve(e.to_string()))?;
    let get = |k| tg.values.scalar(k).map_err(|e| PlanError::Solve(e.to_string()));
    let mut out_windows = Vec::with_capacity(tg.valves.len());
    for &(o, c) in &tg.valves {
        out_windows.push((get(o)?, get(c)?));
    }
    let mut phase_out = Vec::with_capacity(phases.len());
    for (p, &d) in phases.iter().zip(&tg.durations) {
        phase_out.push((p.held.clone(), get(d)?));
    }
    let last = tg.knots.last().ok_or_else(|| PlanError::Solve("no knots".into()))?;
    let torso = tg.values.pose(last.rigid.pose[0]).map_err(|e| PlanError::Solve(e.to_string()))?;
    let planned_height = torso.trans.z - standing;
    let verification = simulate_windows(job, &out_windows)?;
    Ok(JumpPlan {
        simulated_height: verification.jump_height,
        windows: out_windows,
        phases: phase_out,
        target_height: settings.target_height,
        planned_height,
        report,
        size,
        verification,
        initial,
        graph: tg,
    })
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
            _ => format!("support on {}", p.held.iter().map(|&c| contact_names[c]).collect::<Vec<_>>().join(", ")),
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
        let scenario = Scenario::default_jump(&joints);
        prepare(&robot, &scenario).unwrap()
    }

    #[test]
    fn initial_graph_residuals_by_kind() {
        let job = default_job();
        let settings = PlanSettings::default();
        let (phases, knots, initial) = initial_knots(&job, settings.steps_per_phase).unwrap();
        let windows: Vec<(f64, f64)> =
            job.robot.actuation.actuators.iter().map(|a| inflate_window(&a.valve).unwrap()).collect();
        let standing = initial.max_root_height - initial.jump_height;
        let mut tg = assemble(&job.robot, &phases, &knots, &windows, standing, &settings).unwrap();
        let report = optimize(
            &tg.graph,
            &mut tg.values,
            LmParams {
                max_iterations: 0,
                ..LmParams::default()
            },
        )
        .unwrap();
        eprintln!("{report}");
        eprintln!("phases {:?}", phases.iter().map(|p| (p.held.clone(), p.span)).collect::<Vec<_>>());
    }
}
