//! `pamkit.design`: the thesis' design studies (ch. 6) and particle swarms over study files,
//! as `pamkit design` runs them, with a progress callback and Ctrl-C between batches.

use crate::errors;
use crate::scenario::toml_value;
use pamkit::design::studies::{
    CombinedStudy, PulleyStudy, StiffnessStudy, StudyFile, SweepJobs, TimingStudy, cam, evaluate_jobs, evaluation_csv,
    findings_json, run_swarm,
};
use pamkit::design::{DesignProblem, PsoSettings, StudySetup};
use pamkit::model::Robot;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use serde_json::json;
use std::sync::atomic::{AtomicBool, Ordering};

/// Jobs per batch between progress reports and Ctrl-C checks.
const BATCH: usize = 256;

/// The thesis' study set-up on the built-in robot.
fn setup() -> PyResult<StudySetup> {
    Ok(StudySetup::thesis(&Robot::jumping_robot().map_err(errors::input)?))
}

/// Call `progress(done, total)` and check for Ctrl-C, from inside a GIL-free section.
fn report(progress: &Option<Py<PyAny>>, done: usize, total: usize, interrupt: &mut Option<PyErr>) -> bool {
    Python::attach(|py| {
        if let Some(cb) = progress
            && let Err(e) = cb.call1(py, (done, total))
        {
            *interrupt = Some(e);
            return false;
        }
        if let Err(e) = py.check_signals() {
            *interrupt = Some(e);
            return false;
        }
        true
    })
}

/// Evaluate a sweep's jobs in batches without the GIL, reporting after each.
fn evaluate(
    py: Python<'_>,
    sweep: &SweepJobs,
    progress: &Option<Py<PyAny>>,
) -> PyResult<Vec<pamkit::design::Evaluation>> {
    let mut interrupt = None;
    let evals = py.detach(|| {
        let mut out = Vec::with_capacity(sweep.jobs.len());
        for chunk in sweep.jobs.chunks(BATCH) {
            out.extend(evaluate_jobs(&sweep.problems, chunk, &mut |_| {}));
            if !report(progress, out.len(), sweep.jobs.len(), &mut interrupt) {
                break;
            }
        }
        out
    });
    match interrupt {
        Some(e) => Err(e),
        None => Ok(evals),
    }
}

/// A built-in sweep study: "stiffness" (Fig. 6.7), "timing" (Fig. 6.10) or "pulley" (Fig. 6.15).
/// Returns the evaluation table as CSV text (the CLI's `<study>.csv`) and the findings.
#[pyfunction]
#[pyo3(signature = (study, points=21, progress=None))]
fn design_sweep<'py>(
    py: Python<'py>,
    study: &str,
    points: usize,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let setup = setup()?;
    let jobs = match study {
        "stiffness" => StiffnessStudy::jobs(&setup, points),
        "timing" => TimingStudy::jobs(&setup, points),
        "pulley" => PulleyStudy::jobs(&setup, points),
        other => {
            return Err(errors::input(format!(
                "study: {other:?}: expected \"stiffness\", \"timing\" or \"pulley\" (swarms: pamkit.design.pso)"
            )));
        }
    }
    .map_err(errors::input)?;
    let evals = evaluate(py, &jobs, &progress)?;
    let problem = &jobs.problems[0];
    let csv = evaluation_csv(problem, &jobs.jobs, &evals);
    let findings = match study {
        "stiffness" => StiffnessStudy::analyze(&setup, &jobs, evals).findings(),
        "timing" => TimingStudy::analyze(&setup, &jobs, evals).findings(),
        _ => PulleyStudy::analyze(&setup, &jobs, evals).findings(),
    };
    let out = json!({"study": study, "points": points, "csv": csv, "findings": findings_json(&findings)});
    crate::json::to_python(py, &out)
}

/// A particle swarm: a study file (path or TOML text), a dict in the study file's form, or the
/// built-in "cam" (Table 6.1) or "combined" (§6.3.3) study. Returns the best design, its jump
/// and the best objective per iteration.
#[pyfunction]
#[pyo3(signature = (study, particles=None, iterations=None, seed=None, progress=None))]
fn design_pso<'py>(
    py: Python<'py>,
    study: &Bound<'py, PyAny>,
    particles: Option<usize>,
    iterations: Option<usize>,
    seed: Option<u64>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let setup = setup()?;
    let (name, mut settings, problem, objective): (String, PsoSettings, DesignProblem, String) =
        if let Ok(s) = study.cast::<PyString>() {
            let s = s.to_string();
            match s.as_str() {
                "cam" => (
                    "cam".into(),
                    PsoSettings::default(),
                    cam::CamStudy::problem(&setup).map_err(errors::input)?,
                    "jump_height".into(),
                ),
                "combined" => (
                    "combined".into(),
                    PsoSettings::default(),
                    CombinedStudy::problem(&setup).map_err(errors::input)?,
                    "jump_height".into(),
                ),
                _ => {
                    let path = std::path::Path::new(&s);
                    let (file, setup) = if path.exists() {
                        StudyFile::read_with_setup(path, &setup).map_err(errors::file)?
                    } else if s.contains('[') || s.contains('=') {
                        let t: toml::Table = s.parse().map_err(|e: toml::de::Error| {
                            errors::input(format!("study: toml: {}", e.to_string().trim().replace('\n', " ")))
                        })?;
                        StudyFile::from_table_with_setup(&t, "study", std::path::Path::new("."), &setup)
                            .map_err(errors::input)?
                    } else {
                        return Err(errors::file(format!(
                            "study: {s:?}: no such file, and not \"cam\", \"combined\" or study TOML text"
                        )));
                    };
                    let p = file.problem(&setup).map_err(errors::input)?;
                    (file.name.clone(), file.settings, p, file.objective.name().to_string())
                }
            }
        } else if let Ok(d) = study.cast::<PyDict>() {
            let toml::Value::Table(t) = toml_value("study", d.as_any())? else {
                return Err(errors::input("study: expected a dict"));
            };
            let (file, setup) = StudyFile::from_table_with_setup(&t, "study", std::path::Path::new("."), &setup)
                .map_err(errors::input)?;
            let p = file.problem(&setup).map_err(errors::input)?;
            (file.name.clone(), file.settings, p, file.objective.name().to_string())
        } else {
            return Err(errors::input(
                "study: expected a path, study TOML text, a dict, \"cam\" or \"combined\"",
            ));
        };
    if let Some(n) = particles {
        settings.particles = n;
    }
    if let Some(n) = iterations {
        settings.iterations = n;
    }
    if let Some(s) = seed {
        settings.seed = s;
    }
    let stop = AtomicBool::new(false);
    let mut interrupt = None;
    let total = settings.iterations;
    let outcome = py.detach(|| {
        run_swarm(&problem, &settings, None, |st| {
            let go = report(&progress, st.iteration, total, &mut interrupt);
            if !go {
                stop.store(true, Ordering::Relaxed);
            }
            go
        })
    });
    if let Some(e) = interrupt {
        return Err(e);
    }
    let o = outcome.map_err(errors::solver)?;
    let design: serde_json::Map<String, serde_json::Value> = problem
        .variables
        .iter()
        .zip(&o.best)
        .map(|(v, x)| (v.column(), json!(x)))
        .collect();
    let e = &o.eval;
    let out = json!({
        "study": name, "objective": objective, "particles": settings.particles, "iterations": settings.iterations,
        "seed": settings.seed, "evaluations": o.evaluations, "best_design": design,
        "best": {"cost": e.cost, "feasible": e.feasible, "jump_height_m": e.jump_height, "com_rise_m": e.com_rise,
                 "liftoff_time_s": e.liftoff_time, "air_used_kg": e.air_used, "peak_pressure_kPa": e.peak_pressure_gauge * 1e-3},
        "history": o.history.iter().map(|(i, h)| json!([i, h])).collect::<Vec<_>>(),
    });
    crate::json::to_python(py, &out)
}

/// The knee-exoskeleton lever study (thesis §6.1, Fig. 6.4) at a muscle pressure (a unit string).
#[pyfunction]
#[pyo3(signature = (pressure="150 kPa"))]
fn design_knee_exo<'py>(py: Python<'py>, pressure: &str) -> PyResult<Bound<'py, PyAny>> {
    use pamkit::design::{ExoCurve, knee_exo_study};
    let p = pamkit::units::parse(pressure, pamkit::units::Dimension::Pressure)
        .map_err(|e| errors::unit(format!("pressure: {pressure:?}: {e}")))?;
    let g = pamkit::units::abs_to_gauge(p);
    if g <= 0.0 {
        return Err(errors::input(format!(
            "pressure: {pressure:?} must be above atmospheric"
        )));
    }
    let st = py.detach(|| knee_exo_study(g)).map_err(errors::solver)?;
    let row = |c: &ExoCurve| {
        json!({"design": c.label, "flexion_deg": c.flexion_deg, "torque_N_m": c.torque,
               "mean_torque_20_to_0_N_m": c.mean_torque_20_to_0, "peak_torque_N_m": c.peak_torque,
               "peak_flexion_deg": c.peak_flexion_deg, "muscles_never_stretched": c.keeps_muscle_unstretched()})
    };
    let out = json!({
        "study": "knee-exo", "pressure_kPa_gauge": g * 1e-3,
        "pulley": row(&st.pulley), "by_angle": st.by_angle.iter().map(row).collect::<Vec<_>>(),
        "by_length": st.by_length.iter().map(row).collect::<Vec<_>>(), "best": row(&st.best),
        "best_if_muscles_may_stretch": row(&st.best_unconstrained),
        "findings": findings_json(&pamkit::design::studies::knee_exo_findings(&st)),
    });
    crate::json::to_python(py, &out)
}

/// Add the design functions (the `pamkit.design` module wraps them).
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(design_sweep, m)?)?;
    m.add_function(wrap_pyfunction!(design_pso, m)?)?;
    m.add_function(wrap_pyfunction!(design_knee_exo, m)?)?;
    Ok(())
}
