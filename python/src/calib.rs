//! `pamkit.calib`: the force, volume and sensor fits of `pamkit calib` and the arm estimator of
//! `pamkit estimate arm`, on columns given from Python (a DataFrame's or a dict's).

use crate::errors;
use numpy::PyArray1;
use pamkit::calib::arm::Arm2Dof;
use pamkit::calib::arm_file::ARM_2DOF_TOML;
use pamkit::calib::blocked_force::{BlockedForceError, fit_blocked_force};
use pamkit::calib::calibration::{CalibrationEntry, calibration_entry, parse_calibration, write_calibration};
use pamkit::calib::estimate::{ArmLog, EstimateOptions, Smoothing, estimate_arm as run_estimate};
use pamkit::calib::export::{surface_terms_cm_kpa, volume_coefficients_cm};
use pamkit::calib::fit::{fit_curve, fit_surface};
use pamkit::calib::polynomial::Terms;
use pamkit::calib::quality::{AxisLabel, FitQuality};
use pamkit::calib::table::DataTable;
use pamkit::units::Dimension;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::fmt::Write as _;

/// A table's columns as Python passes them: (header, values) in order.
type Columns = Vec<(String, Vec<f64>)>;

/// Columns from Python as the CSV text a data file would hold: `{header: values}` in order;
/// numbers are written in their shortest round-trip form, so they read back exactly.
fn table(source_name: &str, columns: Vec<(String, Vec<f64>)>) -> PyResult<DataTable> {
    let rows = columns.first().map_or(0, |c| c.1.len());
    if let Some((name, v)) = columns.iter().find(|c| c.1.len() != rows) {
        return Err(errors::input(format!(
            "{source_name}: column {name} has {} values, the first column {rows}",
            v.len()
        )));
    }
    let mut text = columns.iter().map(|c| c.0.as_str()).collect::<Vec<_>>().join(",");
    text.push('\n');
    for r in 0..rows {
        for (k, c) in columns.iter().enumerate() {
            if k > 0 {
                text.push(',');
            }
            let _ = write!(text, "{}", c.1[r]);
        }
        text.push('\n');
    }
    DataTable::parse(&text, source_name).map_err(errors::input)
}

/// An axis label for warnings.
const fn axis(name: &'static str, unit: &'static str, scale: f64) -> AxisLabel {
    AxisLabel { name, unit, scale }
}

/// A fit's quality as a dict (SI), its warnings in words as the CLI prints them, with regions
/// in the units of `axes` (the inputs) and `out` (the output).
fn quality<'py>(py: Python<'py>, q: &FitQuality, axes: &[AxisLabel], out: &AxisLabel) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("points", q.points)?;
    d.set_item("parameters", q.parameters)?;
    d.set_item("r_squared", q.r_squared)?;
    d.set_item("rmse", q.rmse)?;
    d.set_item("max_abs_error", q.max_abs_error)?;
    d.set_item("condition", q.condition)?;
    d.set_item(
        "warnings",
        q.warnings.iter().map(|w| w.describe(axes, out)).collect::<Vec<_>>(),
    )?;
    Ok(d)
}

/// Terms from their text, as `--terms` reads them.
fn terms(text: &str) -> PyResult<Terms> {
    Terms::parse(text).map_err(|e| errors::input(format!("terms: {e}")))
}

/// Blocked-force surface F(c, p_gauge), as `pamkit calib fit-force`.
#[pyfunction]
#[pyo3(signature = (columns, terms_text="cubic", source_name="DataFrame"))]
fn fit_force<'py>(
    py: Python<'py>,
    columns: Vec<(String, Vec<f64>)>,
    terms_text: &str,
    source_name: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let t = table(source_name, columns)?;
    let terms = terms(terms_text)?;
    let f = fit_blocked_force(&t, &terms).map_err(|e| match e {
        BlockedForceError::Table(t) => errors::input(t),
        BlockedForceError::Fit(f) => errors::solver(format!("fitting {source_name}: {f}")),
    })?;
    let d = PyDict::new(py);
    d.set_item("terms", terms_text)?;
    d.set_item(
        "coefficients_SI",
        f.fit
            .polynomial
            .terms
            .iter()
            .map(|t| (t.0, t.1, t.2))
            .collect::<Vec<_>>(),
    )?;
    d.set_item("coefficients_cm_kPa_N", surface_terms_cm_kpa(&f.fit.polynomial))?;
    let axes = [axis("contraction", "mm", 1e3), axis("pressure", "kPa", 1e-3)];
    d.set_item("metrics", quality(py, &f.fit.quality, &axes, &axis("force", "N", 1.0))?)?;
    d.set_item("contraction_m", PyArray1::from_vec(py, f.contraction))?;
    d.set_item("pressure_Pa_gauge", PyArray1::from_vec(py, f.pressure_gauge))?;
    d.set_item("force_N", PyArray1::from_vec(py, f.force))?;
    Ok(d)
}

/// Volume curve V(c), as `pamkit calib fit-volume`.
#[pyfunction]
#[pyo3(signature = (columns, degree=3, source_name="DataFrame"))]
fn fit_volume<'py>(
    py: Python<'py>,
    columns: Vec<(String, Vec<f64>)>,
    degree: u32,
    source_name: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let t = table(source_name, columns)?;
    let c = t.values("contraction", Dimension::Length).map_err(errors::input)?;
    let v = t.values("volume", Dimension::Volume).map_err(errors::input)?;
    let fit = fit_curve(c, v, degree).map_err(|e| errors::solver(format!("fitting {source_name}: {e}")))?;
    let d = PyDict::new(py);
    d.set_item("degree", degree)?;
    d.set_item("coefficients_SI", fit.polynomial.coefficients.clone())?;
    d.set_item("coefficients_cm", volume_coefficients_cm(&fit.polynomial))?;
    d.set_item("valid_to_m", c.iter().fold(0.0f64, |m, &x| m.max(x)))?;
    let axes = [axis("contraction", "cm", 100.0)];
    d.set_item(
        "metrics",
        quality(py, &fit.quality, &axes, &axis("volume", "cm³", 1e6))?,
    )?;
    Ok(d)
}

/// Sensor surfaces of sensorized muscles, as `pamkit calib fit-sensor`: per muscle, contraction
/// and force from the length- and pressure-sensor voltages; returns the metrics and the
/// calibration file's text.
#[pyfunction]
#[pyo3(signature = (muscles, terms_text="3,3"))]
fn fit_sensor<'py>(py: Python<'py>, muscles: Vec<(String, Columns)>, terms_text: &str) -> PyResult<Bound<'py, PyDict>> {
    let terms = terms(terms_text)?;
    let mut entries = Vec::new();
    let out = PyDict::new(py);
    let per = PyDict::new(py);
    for (name, columns) in muscles {
        if entries.iter().any(|(m, _, _): &CalibrationEntry| m.name == name) {
            return Err(errors::input(format!("muscle name \"{name}\" is used twice")));
        }
        let label = format!("muscle {name}");
        let t = table(&label, columns)?;
        let col = |n: &str, dim| t.values(n, dim).map_err(errors::input);
        let (lv, pv) = (
            col("length_sensor", Dimension::Voltage)?,
            col("pressure_sensor", Dimension::Voltage)?,
        );
        let (c, f) = (col("contraction", Dimension::Length)?, col("force", Dimension::Force)?);
        let cfit = fit_surface(lv, pv, c, &terms)
            .map_err(|e| errors::solver(format!("fitting contraction of {label}: {e}")))?;
        let ffit =
            fit_surface(lv, pv, f, &terms).map_err(|e| errors::solver(format!("fitting force of {label}: {e}")))?;
        let m = PyDict::new(py);
        let axes = [axis("length sensor", "V", 1.0), axis("pressure sensor", "V", 1.0)];
        m.set_item(
            "contraction",
            quality(py, &cfit.quality, &axes, &axis("contraction", "mm", 1e3))?,
        )?;
        m.set_item("force", quality(py, &ffit.quality, &axes, &axis("force", "N", 1.0))?)?;
        per.set_item(&name, m)?;
        entries.push(calibration_entry(&name, cfit, ffit, String::new()));
    }
    out.set_item("terms", terms_text)?;
    out.set_item("muscles", per)?;
    out.set_item("calibration_toml", write_calibration(&entries))?;
    Ok(out)
}

/// The 2-DOF arm's joint angles, end-effector position, joint torques and end-effector forces
/// from its muscles' sensor voltages, as `pamkit estimate arm` (thesis §3.2).
#[pyfunction]
#[pyo3(signature = (columns, calibration_toml, arm_toml=None, baseline=5.0, smooth=100, baseline_forces=true))]
fn estimate_arm<'py>(
    py: Python<'py>,
    columns: Vec<(String, Vec<f64>)>,
    calibration_toml: &str,
    arm_toml: Option<&str>,
    baseline: f64,
    smooth: usize,
    baseline_forces: bool,
) -> PyResult<Bound<'py, PyDict>> {
    if baseline.is_nan() || baseline <= 0.0 {
        return Err(errors::input(format!("baseline: {baseline} s must be positive")));
    }
    let arm = Arm2Dof::from_toml_str(arm_toml.unwrap_or(ARM_2DOF_TOML), "arm").map_err(errors::input)?;
    let cals = parse_calibration(calibration_toml, "calibration").map_err(errors::input)?;
    let t = table("log", columns)?;
    let log = ArmLog::from_table(&t, &arm).map_err(errors::input)?;
    let opt = EstimateOptions {
        baseline,
        smoothing: Smoothing::MovingAverage(smooth),
        baseline_forces,
    };
    let est = py
        .detach(|| run_estimate(&arm, &cals, &log, &opt))
        .map_err(|e| errors::solver(format!("estimating the log: {e}")))?;
    let d = PyDict::new(py);
    let pair = |v: &[[f64; 2]], k: usize| v.iter().map(|x| x[k]).collect::<Vec<f64>>();
    let put2 = |name: &str, v: &[[f64; 2]], cols: [&str; 2]| -> PyResult<()> {
        for (k, c) in cols.iter().enumerate() {
            d.set_item(format!("{name}{c}"), PyArray1::from_vec(py, pair(v, k)))?;
        }
        Ok(())
    };
    put2("q", &est.angles, ["1_rad", "2_rad"])?;
    put2("", &est.position, ["x_m", "y_m"])?;
    put2("tau", &est.torque, ["1_N_m", "2_N_m"])?;
    put2("f", &est.force, ["x_N", "y_N"])?;
    if let Some(t) = &est.true_angles {
        put2("true_q", t, ["1_rad", "2_rad"])?;
    }
    if let Some(t) = &est.true_position {
        put2("true_", t, ["x_m", "y_m"])?;
    }
    for (k, name) in pamkit::calib::estimate::muscle_order(&arm).iter().enumerate() {
        d.set_item(
            format!("{name}_contraction_m"),
            PyArray1::from_vec(py, est.contraction.iter().map(|x| x[k]).collect()),
        )?;
        d.set_item(
            format!("{name}_force_N"),
            PyArray1::from_vec(py, est.muscle_force.iter().map(|x| x[k]).collect()),
        )?;
    }
    d.set_item("singular_samples", est.singular_samples.clone())?;
    Ok(d)
}

/// Add the calibration functions (the `pamkit.calib` module wraps them).
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(fit_force, m)?)?;
    m.add_function(wrap_pyfunction!(fit_volume, m)?)?;
    m.add_function(wrap_pyfunction!(fit_sensor, m)?)?;
    m.add_function(wrap_pyfunction!(estimate_arm, m)?)?;
    Ok(())
}
