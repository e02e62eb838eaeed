//! `pamkit.plan_land`: a squat jump of a target height — or, with `second`, a double jump; with
//! `distance`, a forward jump — at rest and upright by a deadline, searched by simulation as
//! `pamkit plan --goal land` and `--maneuver double-jump` do (`pamkit::design::landing`).

use crate::errors;
use crate::robot::Robot;
use crate::scenario::Scenario;
use pamkit::design::landing::{LandGoal, LandSearch, OVERRUN, land_json, plan_landing};
use pamkit::units::Dimension;
use pyo3::prelude::*;
use std::sync::Arc;

/// A land plan: whether the goal is met, the best run, its schedule and the report.
#[pyclass(frozen, module = "pamkit")]
pub struct LandPlan {
    met: bool,
    jump_height: Option<f64>,
    flight_heights: Vec<f64>,
    rest_time: Option<f64>,
    report: serde_json::Value,
    schedule: Py<Scenario>,
}

#[pymethods]
impl LandPlan {
    /// Whether the best run jumps the target height (± 1 cm; a double jump each flight ± 2 cm)
    /// and is at rest and upright by the deadline.
    #[getter]
    fn met(&self) -> bool {
        self.met
    }

    /// The best run's first flight's jump height, m (None without a flight).
    #[getter]
    fn jump_height(&self) -> Option<f64> {
        self.jump_height
    }

    /// Every flight's jump height of the best run, m (a double jump's two first).
    #[getter]
    fn flight_heights(&self) -> Vec<f64> {
        self.flight_heights.clone()
    }

    /// When the best run came to rest, s (None if it fell or was still moving).
    #[getter]
    fn rest_time(&self) -> Option<f64> {
        self.rest_time
    }

    /// The report, the same as the CLI's `plan.json` for `--goal land` (a dict).
    #[getter]
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::json::to_python(py, &self.report)
    }

    /// The scenario with the found schedule, run to rest: `pamkit.simulate(robot, p.schedule)`.
    #[getter]
    fn schedule(&self, py: Python<'_>) -> Py<Scenario> {
        self.schedule.clone_ref(py)
    }

    fn __repr__(&self) -> String {
        format!(
            "LandPlan(met {}, jump {}, at rest {})",
            self.met,
            self.jump_height.map_or("none".into(), |h| format!("{h:.3} m")),
            self.rest_time.map_or("never".into(), |t| format!("at {t:.3} s"))
        )
    }
}

/// Search a squat jump of `height` (m, or a string with a unit) that is at rest and upright by
/// `rest_by` (s or a string; default 1.5 s, 3 s for a double jump) from `scenario`'s crouch, tank
/// and feet — with `second`, a double jump whose second flight jumps that high; with `distance`,
/// a forward jump whose torso travels that far by its touchdown (and jumps `height` if given):
/// the push (its seal time bisected to the first flight; a forward push's windows swarmed),
/// then per flight the swarm of thesis §6.2 (`particles` × at most `iterations`) over a vent,
/// re-inflation and seal per joint group, each candidate simulated to rest. Releases the GIL
/// while it runs. With `strict` (default) a missed goal raises `pamkit.SolverError` naming the
/// closest run; otherwise the plan is returned with `.met` False.
///
/// >>> p = pamkit.plan_land(pamkit.Robot.builtin("jumping_stops"), height=0.15)
#[pyfunction]
#[pyo3(signature = (robot=None, height=None, rest_by=None, scenario=None, particles=64, iterations=40, seed=3, strict=true, second=None, distance=None))]
#[allow(clippy::too_many_arguments)]
pub fn plan_land(
    py: Python<'_>,
    robot: Option<&Bound<'_, Robot>>,
    height: Option<&Bound<'_, PyAny>>,
    rest_by: Option<&Bound<'_, PyAny>>,
    scenario: Option<&Bound<'_, Scenario>>,
    particles: usize,
    iterations: usize,
    seed: u64,
    strict: bool,
    second: Option<&Bound<'_, PyAny>>,
    distance: Option<&Bound<'_, PyAny>>,
) -> PyResult<LandPlan> {
    let height = height.map(|h| quantity("height", h, Dimension::Length)).transpose()?;
    let distance = match distance.map(|d| crate::plan::length("distance", d)).transpose()? {
        Some(d) if !(d != 0.0 && d.is_finite()) => {
            return Err(errors::input(format!(
                "distance: {d} m must be a non-zero length (negative: toward −x)"
            )));
        }
        d => d,
    };
    let second = second.map(|h| quantity("second", h, Dimension::Length)).transpose()?;
    let default_rest_by = if second.is_some() { 3.0 } else { 1.5 };
    let rest_by = rest_by.map_or(Ok(default_rest_by), |t| quantity("rest_by", t, Dimension::Time))?;
    let robot = match robot {
        Some(r) => r.get().inner.clone(),
        None => Arc::new(crate::robot::builtin_robot()?),
    };
    let scenario: Py<Scenario> = match scenario {
        Some(s) => s.clone().unbind(),
        None => Py::new(py, Scenario::py_default()?)?,
    };
    let job = scenario.get().job(&robot)?;
    let goal = match (height, second, distance) {
        (_, Some(_), Some(_)) => {
            return Err(errors::input(
                "plan_land: a forward jump (distance) lands once: give second or distance, not both",
            ));
        }
        (h, None, Some(d)) => LandGoal::forward(d, h, rest_by),
        (Some(h), Some(second), None) => LandGoal::double(h, second, rest_by),
        (Some(h), None, None) => LandGoal::new(h, rest_by),
        (None, _, None) => {
            return Err(errors::input(
                "plan_land: give height, the target jump height (e.g. 0.15), or distance, a forward jump's travel (e.g. 0.2)",
            ));
        }
    };
    let search = LandSearch {
        particles,
        iterations,
        seed,
    };
    let started = std::time::Instant::now();
    let plan = py
        .detach(|| plan_landing(&job, &goal, &search, |_| true))
        .map_err(|e| errors::solver(format!("plan_land: {e}")))?;
    let report = land_json(&job, &plan, started.elapsed().as_secs_f64());
    if strict && !plan.met {
        return Err(errors::solver(format!(
            "plan_land: no schedule found lands {} at rest and upright by {rest_by:.2} s; the closest jumps {} and ends {} at {:.3} s",
            match goal.distance {
                Some(d) => format!("a {d:.3} m forward jump"),
                None => heights_text(&goal.heights, " then "),
            },
            match plan.result.flights.len() {
                0 => "no flight".to_string(),
                _ => heights_text(
                    &plan.result.flights.iter().map(|f| f.apex_height).collect::<Vec<_>>(),
                    ", then "
                ),
            },
            plan.result.end.name(),
            plan.result.end_time
        )));
    }
    let joints: Vec<String> = job.robot.actuation.actuators.iter().map(|a| a.name.clone()).collect();
    let schedule = scenario
        .get()
        .with_schedules(&joints, &plan.schedules)?
        .to_rest(rest_by + OVERRUN)?;
    let r = &plan.result;
    Ok(LandPlan {
        met: plan.met,
        jump_height: r.flights.first().map(|f| f.apex_height),
        flight_heights: r.flights.iter().map(|f| f.apex_height).collect(),
        rest_time: (r.end == pamkit::sim::EndReason::Rest).then_some(r.end_time),
        report,
        schedule: Py::new(py, schedule)?,
    })
}

/// Heights as "0.150 m then 0.100 m" (joined by `sep`).
fn heights_text(heights: &[f64], sep: &str) -> String {
    let h: Vec<String> = heights.iter().map(|h| format!("{h:.3} m")).collect();
    h.join(sep)
}

/// A positive quantity argument `name` of dimension `dim`: SI, or a string with a unit
/// ([`crate::robot::quantity`]).
fn quantity(name: &str, v: &Bound<'_, PyAny>, dim: Dimension) -> PyResult<f64> {
    let x = crate::robot::quantity(name, v, dim, None)?;
    if x > 0.0 && x.is_finite() {
        Ok(x)
    } else {
        Err(errors::input(format!("{name}: {x} {} must be positive", dim.si_unit())))
    }
}
