//! `pamkit.simulate` and `pamkit.simulate_batch`: jumps from valve schedules, one with every
//! output, or thousands in parallel on rayon without the GIL.

use crate::errors;
use crate::robot::Robot;
use crate::scenario::Scenario;
use numpy::PyArray1;
use pamkit::sim::health::first_non_finite_summary;
use pamkit::sim::outputs::{Column, summary_json, trajectory_table};
use pamkit::sim::{JumpResult, Observation, PreparedJump, SimWorkspace, budget, simulate as run_jump};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rayon::prelude::*;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// One simulated jump with everything `pamkit simulate` writes.
///
/// >>> res = pamkit.simulate(pamkit.Robot.builtin(), pamkit.Scenario())
/// >>> round(res.summary["jump_height_m"], 3)
/// 0.244
#[pyclass(frozen, module = "pamkit")]
pub struct Result {
    job: PreparedJump,
    res: JumpResult,
    obs: Vec<Observation>,
    seconds: f64,
    warnings: Vec<String>,
}

/// Emit each warning through Python's `warnings` module.
fn warn_all(py: Python<'_>, warnings: &[String]) -> PyResult<()> {
    let w = py.import("warnings")?;
    for m in warnings {
        w.call_method1("warn", (m.as_str(),))?;
    }
    Ok(())
}

/// The scenario argument: a Scenario, or None for the default jump.
fn scenario_or_default(scenario: Option<&Bound<'_, Scenario>>) -> PyResult<Py<Scenario>> {
    match scenario {
        Some(s) => Ok(s.clone().unbind()),
        None => Python::attach(|py| Py::new(py, Scenario::py_default()?)),
    }
}

/// Simulate one jump of `robot` (default: the built-in robot) in `scenario` (default: the
/// built-in default jump), recording the trajectory. Releases the GIL while it runs.
///
/// >>> res = pamkit.simulate(pamkit.Robot.builtin(), pamkit.Scenario(source="50 psi"))
/// >>> res.columns["time_s"][-1]  # the apex time, s
#[pyfunction]
#[pyo3(signature = (robot=None, scenario=None))]
pub fn simulate(
    py: Python<'_>,
    robot: Option<&Bound<'_, Robot>>,
    scenario: Option<&Bound<'_, Scenario>>,
) -> PyResult<Result> {
    let robot = match robot {
        Some(r) => r.get().inner.clone(),
        None => Arc::new(crate::robot::builtin_robot()?),
    };
    let scenario = scenario_or_default(scenario)?;
    let job = scenario.get().job(&robot)?;
    let mut warnings = budget::estimate(&job).check(true).map_err(errors::input)?;
    warnings.extend(job.warnings());
    warn_all(py, &warnings)?;
    let label = scenario.get().source_name.clone();
    let (res, seconds, obs) = py
        .detach(|| -> std::result::Result<_, String> {
            let mut sw = SimWorkspace::new(&job.robot);
            let started = Instant::now();
            let res = run_jump(&job, &mut sw, true).map_err(|e| format!("{label}: {e}"))?;
            let seconds = started.elapsed().as_secs_f64();
            if let Some(bad) = first_non_finite_summary(&res) {
                return Err(format!("{label}: the run's summary holds a non-finite number, {bad}"));
            }
            let obs = pamkit_outputs::observations(&job, &res)?;
            Ok((res, seconds, obs))
        })
        .map_err(errors::solver)?;
    Ok(Result {
        job,
        res,
        obs,
        seconds,
        warnings,
    })
}

#[pymethods]
impl Result {
    /// The summary, the same as the CLI's `summary.json` (a dict).
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = summary_json(&self.job.robot, &self.job, &self.res, self.seconds, &self.warnings);
        crate::json::to_python(py, &v)
    }

    /// The trajectory, one float64 array per column of the CLI's `trajectory.csv` (same names
    /// and units); the contact phase and contact modes are arrays of strings.
    #[getter]
    fn columns<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let np = py.import("numpy")?;
        for (name, col) in trajectory_table(&self.job.robot, &self.obs) {
            match col {
                Column::Numbers(v) => d.set_item(name, PyArray1::from_vec(py, v))?,
                Column::Names(v) => d.set_item(name, np.call_method1("array", (PyList::new(py, v)?,))?)?,
            }
        }
        Ok(d)
    }

    /// The trajectory as a pandas DataFrame, one column per `columns` entry (needs pandas).
    ///
    /// >>> df = pamkit.simulate(pamkit.Robot.builtin()).to_pandas()
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pd = py.import("pandas").map_err(|_| {
            pyo3::exceptions::PyImportError::new_err("Result.to_pandas needs pandas: pip install pandas")
        })?;
        pd.call_method1("DataFrame", (self.columns(py)?,))
    }

    /// Jump height, m: the highest torso height minus the standing height (thesis ch. 5).
    #[getter]
    fn jump_height(&self) -> f64 {
        self.res.jump_height
    }

    /// Warnings about the run (also in `summary["warnings"]`).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }

    /// Write the CLI's outputs into folder `dir`: trajectory.csv, summary.json, the SVG
    /// figures and animation.html; each file appears complete or not at all. Returns the paths.
    ///
    /// >>> res.write("out/jump")
    fn write(&self, py: Python<'_>, dir: PathBuf) -> PyResult<Vec<PathBuf>> {
        let files = pamkit_outputs::jump_files(&self.job, &self.res, &self.obs, self.seconds, &self.warnings);
        py.detach(|| crate::write::write_files(&dir, &files))
            .map_err(errors::file)
    }

    fn __repr__(&self) -> String {
        format!(
            "Result(jump height {:.3} m, ended at {} at {:.3} s, {} rows)",
            self.res.jump_height,
            self.res.end.name(),
            self.res.end_time,
            self.obs.len()
        )
    }
}

/// Robots or scenarios: one for every job, or one list element per job.
fn per_job<'py, T: pyo3::PyClass>(arg: &Bound<'py, PyAny>, what: &str) -> PyResult<Vec<Bound<'py, T>>> {
    if let Ok(one) = arg.cast::<T>() {
        return Ok(vec![one.clone()]);
    }
    let mut v = Vec::new();
    for (i, x) in arg.try_iter()?.enumerate() {
        let x = x?;
        let item = x.cast::<T>().map_err(|_| {
            errors::input(format!(
                "{what}[{i}]: expected a pamkit.{what}, got {}",
                x.get_type().name().map(|n| n.to_string()).unwrap_or_default()
            ))
        })?;
        v.push(item.clone());
    }
    Ok(v)
}

/// A worker thread's last prepared job and simulation workspace, kept for the (robot, scenario)
/// pair they were made for (by object identity), so a batch that repeats a pair prepares it once
/// per thread.
pub struct Worker {
    /// Addresses of the robot and the scenario object.
    key: (usize, usize),
    /// The prepared job.
    job: PreparedJump,
    /// Its workspace.
    sw: SimWorkspace,
}

/// A worker thread's scratch: its [`Worker`] once it has run a job.
type Scratch = Option<Worker>;

/// Run jobs `0..n` on `threads` threads (all cores when None), each with its thread's scratch,
/// checking for Ctrl-C every 20 ms.
pub fn run_parallel<T: Send>(
    py: Python<'_>,
    threads: Option<usize>,
    n: usize,
    work: impl Fn(&mut Scratch, usize) -> PyResult<T> + Sync,
) -> PyResult<Vec<T>> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(errors::input)?;
    let stop = AtomicBool::new(false);
    let mut interrupt: Option<PyErr> = None;
    let out = py.detach(|| {
        std::thread::scope(|s| {
            let handle = s.spawn(|| {
                pool.install(|| {
                    (0..n)
                        .into_par_iter()
                        .map_init(
                            || None,
                            |scratch, i| {
                                if stop.load(Ordering::Relaxed) {
                                    return Err(errors::solver("interrupted"));
                                }
                                work(scratch, i)
                            },
                        )
                        .collect::<PyResult<Vec<T>>>()
                })
            });
            while !handle.is_finished() {
                std::thread::sleep(Duration::from_millis(20));
                if interrupt.is_none()
                    && let Err(e) = Python::attach(|py| py.check_signals())
                {
                    stop.store(true, Ordering::Relaxed);
                    interrupt = Some(e);
                }
            }
            handle.join()
        })
    });
    if let Some(e) = interrupt {
        return Err(e);
    }
    match out {
        Ok(r) => r,
        Err(_) => Err(errors::solver("a worker thread panicked")),
    }
}

/// Simulate many jumps in parallel, without the GIL, deterministically for any thread count.
///
/// `robot` is one Robot or a list (one per scenario); `scenarios` one Scenario or a list.
/// Returns one summary dict per jump (as `Result.summary`), or, with `metrics` (numeric summary
/// keys such as "jump_height_m", nested ones with dots), a dict of float64 arrays. Each distinct
/// warning of the jobs is issued once through `warnings`. Ctrl-C stops it.
///
/// >>> scenarios = [pamkit.Scenario(source=f"{p} psi") for p in range(40, 70, 5)]
/// >>> h = pamkit.simulate_batch(pamkit.Robot.builtin(), scenarios, metrics=["jump_height_m"])
#[pyfunction]
#[pyo3(signature = (robot, scenarios, nthread=None, metrics=None))]
pub fn simulate_batch<'py>(
    py: Python<'py>,
    robot: &Bound<'py, PyAny>,
    scenarios: &Bound<'py, PyAny>,
    nthread: Option<usize>,
    metrics: Option<Vec<String>>,
) -> PyResult<Bound<'py, PyAny>> {
    let robots = per_job::<Robot>(robot, "Robot")?;
    let scen = per_job::<Scenario>(scenarios, "Scenario")?;
    let n = robots.len().max(scen.len());
    if (robots.len() != 1 && robots.len() != n) || (scen.len() != 1 && scen.len() != n) {
        return Err(errors::input(format!(
            "simulate_batch: {} robots for {} scenarios: give one robot, or one per scenario",
            robots.len(),
            scen.len()
        )));
    }
    if nthread == Some(0) {
        return Err(errors::input(
            "nthread: 0: expected at least 1 thread (or None for every core)",
        ));
    }
    let robots: Vec<Arc<pamkit::model::Robot>> = robots.iter().map(|r| r.get().inner.clone()).collect();
    let scen: Vec<Py<Scenario>> = scen.iter().map(|s| s.clone().unbind()).collect();
    let pick = |v: usize, i: usize| if v == 1 { 0 } else { i };
    // Preparing a job (start pose, valves) runs in the workers too, without the GIL.
    let outputs = run_parallel(py, nthread, n, |scratch, i| {
        let robot = &robots[pick(robots.len(), i)];
        let scenario = &scen[pick(scen.len(), i)];
        let key = (Arc::as_ptr(robot) as usize, scenario.as_ptr() as usize);
        let mut w = match scratch.take() {
            Some(w) if w.key == key => w,
            _ => {
                let job = scenario.get().job(robot)?;
                let sw = SimWorkspace::new(&job.robot);
                Worker { key, job, sw }
            }
        };
        let started = Instant::now();
        let res = run_jump(&w.job, &mut w.sw, false).map_err(|e| errors::solver(format!("scenario {i}: {e}")))?;
        let seconds = started.elapsed().as_secs_f64();
        let job = &w.job;
        let mut warnings = budget::estimate(job).check(true).unwrap_or_default();
        warnings.extend(job.warnings());
        let summary = summary_json(&job.robot, job, &res, seconds, &warnings);
        *scratch = Some(w);
        // The summary's text or its chosen numbers are made here, in parallel.
        let out = match &metrics {
            None => JobOut::Summary(summary),
            Some(keys) => JobOut::Numbers(keys.iter().map(|k| metric(&summary, k)).collect::<PyResult<_>>()?),
        };
        Ok((warnings, out))
    })?;
    let mut seen: Vec<&String> = Vec::new();
    for w in outputs.iter().flat_map(|(w, _)| w) {
        if !seen.contains(&w) {
            seen.push(w);
        }
    }
    warn_all(py, &seen.into_iter().cloned().collect::<Vec<_>>())?;
    match metrics {
        None => {
            let list = PyList::empty(py);
            for (_, o) in &outputs {
                if let JobOut::Summary(v) = o {
                    list.append(crate::json::to_python(py, v)?)?;
                }
            }
            Ok(list.into_any())
        }
        Some(keys) => {
            let d = PyDict::new(py);
            for (k, key) in keys.iter().enumerate() {
                let col: Vec<f64> = outputs
                    .iter()
                    .filter_map(|(_, o)| {
                        if let JobOut::Numbers(v) = o {
                            v.get(k).copied()
                        } else {
                            None
                        }
                    })
                    .collect();
                d.set_item(key, PyArray1::from_vec(py, col))?;
            }
            Ok(d.into_any())
        }
    }
}

/// What a batch job hands back: its summary, or the chosen metrics' values.
enum JobOut {
    /// The summary.
    Summary(serde_json::Value),
    /// One value per requested metric.
    Numbers(Vec<f64>),
}

/// A numeric summary entry (a number, true/false as 1/0, null as NaN); nested keys with dots.
fn metric(summary: &serde_json::Value, key: &str) -> PyResult<f64> {
    let mut v = summary;
    for part in key.split('.') {
        v = v.get(part).ok_or_else(|| {
            let known: Vec<&str> = summary
                .as_object()
                .map(|o| {
                    o.iter()
                        .filter(|(_, x)| x.is_number() || x.is_boolean())
                        .map(|(k, _)| k.as_str())
                        .collect()
                })
                .unwrap_or_default();
            errors::input(format!(
                "metrics: unknown key {key:?}: numeric keys are {}",
                known.join(", ")
            ))
        })?;
    }
    match v {
        serde_json::Value::Number(x) => Ok(x.as_f64().unwrap_or(f64::NAN)),
        serde_json::Value::Bool(b) => Ok(f64::from(u8::from(*b))),
        serde_json::Value::Null => Ok(f64::NAN),
        _ => Err(errors::input(format!(
            "metrics: {key:?} is not a number in the summary"
        ))),
    }
}
