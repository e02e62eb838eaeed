//! `pamkit.plan`: valve open/close times for a target jump height by factor-graph trajectory
//! optimization (thesis §5.1), verified by simulation, as `pamkit plan` does.

use crate::errors;
use crate::robot::Robot;
use crate::scenario::Scenario;
use pamkit::plan::jump::assemble::PlanSettings;
use pamkit::plan::jump::explain::miss_message;
use pamkit::plan::jump::maneuver::{Maneuver, with_maneuver};
use pamkit::plan::jump::outputs::plan_json;
use pamkit::plan::jump::solve::{plan_jump_with_progress, planner_lm};
use pamkit::pneumatics::ValveAction;
use pamkit::units::Dimension;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Arc;

/// Tolerance on the simulated height for a plan to count as reaching its target, m (the CLI's).
const HEIGHT_TOLERANCE: f64 = 0.01;

/// A planned jump: valve times, the graph's and the simulation's heights, the solver report.
#[pyclass(frozen, module = "pamkit")]
pub struct Plan {
    joints: Vec<String>,
    windows: Vec<Vec<(ValveAction, f64, f64)>>,
    target: f64,
    planned: f64,
    simulated: f64,
    travel: Option<pamkit::plan::jump::solve::Travel>,
    report: serde_json::Value,
    miss: Option<String>,
    schedule: Py<Scenario>,
}

#[pymethods]
impl Plan {
    /// Valve window per muscle-driven joint: `{joint: (open_s, close_s)}` (its first window
    /// when it has several; see `windows`).
    #[getter]
    fn valves<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (j, w) in self.joints.iter().zip(&self.windows) {
            if let Some(&(_, o, c)) = w.first() {
                d.set_item(j, (o, c))?;
            }
        }
        Ok(d)
    }

    /// Every planned window per muscle-driven joint, in time order:
    /// `{joint: [(action, open_s, close_s), ...]}`, action `"inflate"` or `"vent"`.
    #[getter]
    fn windows<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (j, w) in self.joints.iter().zip(&self.windows) {
            let list: Vec<(&str, f64, f64)> = w.iter().map(|&(a, o, c)| (a.name(), o, c)).collect();
            d.set_item(j, list)?;
        }
        Ok(d)
    }

    /// Target jump height, m.
    #[getter]
    fn target_height(&self) -> f64 {
        self.target
    }

    /// The factor graph's own apex height, m.
    #[getter]
    fn planned_height(&self) -> f64 {
        self.planned
    }

    /// The verifying simulation's jump height, m.
    #[getter]
    fn simulated_height(&self) -> f64 {
        self.simulated
    }

    /// A forward jump's target travel (torso along x at the first touchdown), m; None otherwise.
    #[getter]
    fn target_distance(&self) -> Option<f64> {
        self.travel.map(|t| t.target)
    }

    /// A forward jump's travel in the factor graph (its last knot, the touchdown), m.
    #[getter]
    fn planned_distance(&self) -> Option<f64> {
        self.travel.map(|t| t.planned)
    }

    /// A forward jump's travel in the verifying simulation, m.
    #[getter]
    fn simulated_distance(&self) -> Option<f64> {
        self.travel.and_then(|t| t.simulated)
    }

    /// Whether the simulated jump (or a forward jump's travel) is within 1 cm of the target.
    #[getter]
    fn reached(&self) -> bool {
        self.miss.is_none()
    }

    /// Why the plan misses its target (the CLI's message), or None.
    #[getter]
    fn miss(&self) -> Option<String> {
        self.miss.clone()
    }

    /// The solver report, the same as the CLI's `plan.json` (a dict).
    #[getter]
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::json::to_python(py, &self.report)
    }

    /// The planning scenario with the planned valve windows: `pamkit.simulate(robot, plan.schedule)`.
    #[getter]
    fn schedule(&self, py: Python<'_>) -> Py<Scenario> {
        self.schedule.clone_ref(py)
    }

    fn __repr__(&self) -> String {
        match self.travel {
            Some(t) => format!(
                "Plan(forward {:.3} m, planned {:.3} m, simulated {})",
                t.target,
                t.planned,
                t.simulated.map_or("no touchdown".into(), |x| format!("{x:.3} m"))
            ),
            None => format!(
                "Plan(target {:.3} m, planned {:.3} m, simulated {:.3} m)",
                self.target, self.planned, self.simulated
            ),
        }
    }
}

/// Plan the valve times for a jump of `height` (m, or a string with a unit) from `scenario`'s
/// crouch and tank. Releases the GIL while it runs; `progress(iteration, planned_m)` (the graph's own apex, or a
/// forward jump's travel) is called after each outer iteration. With `strict` (default) a plan whose simulated jump misses
/// the target by more than 1 cm raises `pamkit.SolverError` with the CLI's explanation; otherwise
/// the plan is returned with `.reached` False and `.miss` set. `maneuver="countermovement"`
/// lets the robot sink from its crouch before the valves open (`pamkit plan --maneuver`);
/// `maneuver="forward"` (the default when `distance` is given) plans a jump whose torso travels
/// `distance` m along x by its first touchdown (negative: toward −x), and a `height` too if
/// given, with 30 intervals per phase unless `intervals_per_phase` says otherwise.
///
/// >>> p = pamkit.plan(pamkit.Robot.builtin(), height=0.15)
/// >>> res = pamkit.simulate(pamkit.Robot.builtin(), p.schedule)
#[pyfunction]
#[pyo3(signature = (robot=None, height=None, scenario=None, intervals_per_phase=None, symmetric=false, max_iterations=40, progress=None, strict=true, maneuver=None, distance=None))]
#[allow(clippy::too_many_arguments)]
pub fn plan(
    py: Python<'_>,
    robot: Option<&Bound<'_, Robot>>,
    height: Option<&Bound<'_, PyAny>>,
    scenario: Option<&Bound<'_, Scenario>>,
    intervals_per_phase: Option<usize>,
    symmetric: bool,
    max_iterations: usize,
    progress: Option<Py<PyAny>>,
    strict: bool,
    maneuver: Option<&str>,
    distance: Option<&Bound<'_, PyAny>>,
) -> PyResult<Plan> {
    let travel = distance.map(|d| length("distance", d)).transpose()?;
    let named = maneuver.unwrap_or(if travel.is_some() { "forward" } else { "squat" });
    let maneuver = Maneuver::parse(named).ok_or_else(|| {
        errors::input(format!(
            "maneuver: {named:?}: expected one of {}",
            Maneuver::ALL.map(|m| format!("{:?}", m.name())).join(", ")
        ))
    })?;
    let forward = maneuver == Maneuver::Forward;
    let target = match (forward, height) {
        (true, Some(h)) => length("height", h)?,
        (true, None) => PlanSettings::default().target_height,
        (false, _) if travel.is_some() => {
            return Err(errors::input(format!(
                "plan: a distance is a forward jump's goal: use maneuver=\"forward\" (the {named} jump's goal is a height)"
            )));
        }
        (false, None) => {
            return Err(errors::input(
                "plan: give height, the target jump height (e.g. 0.15 or \"15 cm\"), or distance for a forward jump",
            ));
        }
        (false, Some(h)) => length("height", h)?,
    };
    if !(target > 0.0 && target.is_finite()) {
        return Err(errors::input(format!("height: {target} m must be positive")));
    }
    if travel.is_some_and(|d| !(d != 0.0 && d.is_finite())) {
        return Err(errors::input(
            "distance: must be a non-zero length (negative: toward −x)",
        ));
    }
    let intervals_per_phase = intervals_per_phase.unwrap_or(if forward {
        pamkit::plan::jump::forward::INTERVALS
    } else {
        10
    });
    if intervals_per_phase < 2 {
        return Err(errors::input(format!(
            "intervals_per_phase: {intervals_per_phase} is too few: expected at least 2"
        )));
    }
    let robot = match robot {
        Some(r) => r.get().inner.clone(),
        None => Arc::new(crate::robot::builtin_robot()?),
    };
    let scenario: Py<Scenario> = match scenario {
        Some(s) => s.clone().unbind(),
        None => Py::new(py, Scenario::py_default()?)?,
    };
    let job = scenario.get().job(&robot)?;
    let settings = PlanSettings {
        target_height: target,
        travel,
        travel_height: (forward && height.is_some()).then_some(target),
        steps_per_phase: intervals_per_phase,
        mesh_passes: if forward {
            pamkit::plan::jump::forward::MESH_PASSES
        } else {
            PlanSettings::default().mesh_passes
        },
        symmetric,
        ..PlanSettings::default()
    };
    let (settings, _) =
        with_maneuver(&job, &settings, maneuver).map_err(|e| errors::solver(format!("planning: {e}")))?;
    let planned = py
        .detach(|| {
            plan_jump_with_progress(&job, &settings, planner_lm(max_iterations), &mut |p| {
                if let Some(cb) = &progress {
                    Python::attach(|py| {
                        if let Err(e) = cb.call1(py, (p.iteration, p.planned)) {
                            e.print(py);
                        }
                    });
                }
            })
        })
        .map_err(|e| errors::solver(format!("planning: {e}")))?;
    let joints: Vec<String> = job.robot.actuation.actuators.iter().map(|x| x.name.clone()).collect();
    let miss = miss_message(&planned, HEIGHT_TOLERANCE);
    if strict && let Some(m) = &miss {
        return Err(errors::solver(m));
    }
    let schedules = planned
        .schedules()
        .map_err(|e| errors::solver(format!("planning: {e}")))?;
    let schedule = Py::new(py, scenario.get().with_schedules(&joints, &schedules)?)?;
    Ok(Plan {
        report: plan_json(&planned, &joints, &job),
        joints,
        windows: planned.valve_windows(),
        target,
        planned: planned.planned_height,
        simulated: planned.simulated_height,
        travel: planned.travel,
        miss,
        schedule,
    })
}

/// A length argument `name`: metres, or a string with a unit ([`crate::robot::quantity`]).
pub(crate) fn length(name: &str, v: &Bound<'_, PyAny>) -> PyResult<f64> {
    crate::robot::quantity(name, v, Dimension::Length, None)
}
