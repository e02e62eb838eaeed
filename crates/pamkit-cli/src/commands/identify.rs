//! `pamkit identify`: fit model parameters (tendon stiffness, tube diameter, damping, springs,
//! valve delay) to measured jumps by bounded least squares over simulations, with confidence
//! intervals, and write the fitted actuation file.

use crate::commands::simulate::{SimulateArgs, build_job, scenario_source};
use crate::output::{OutDir, write_atomic, write_json};
use anyhow::{Context, Result, anyhow, bail};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use pamkit::compare::TimeSeries;
use pamkit::description::actuation::JUMPING_ROBOT_ACTUATION;
use pamkit::description::scenario::{FileRef, parse_scenario};
use pamkit::identify::{
    Fit, IdParameter, Jump, Settings, SignalTerm, apply, fitted_actuation_toml, identify, numbers, simulated_table,
};
use pamkit::sim::outputs::Column;
use pamkit::sim::{PreparedJump, SimWorkspace};
use pamkit_firmware::FIR_CUTOFF_HZ;
use pamkit_report::{LinePlot, LineStyle, Series};
use pamkit_rig::filter::logged_filter;
use serde_json::json;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Measurement files a jump folder may hold, in `simulate`'s column names.
const MEASURED_FILES: [&str; 3] = ["pressure_log.csv", "kinematics.csv", "trajectory.csv"];

/// `pamkit identify`.
#[derive(Args)]
pub struct IdentifyArgs {
    /// Jump folders, each holding measurements on the schedule's clock (`pressure_log.csv` from
    /// `pamkit run`, `kinematics.csv`, or a `trajectory.csv`) and the `schedule.toml` it fired
    /// (else `--schedule`, else the scenario's valves).
    #[arg(long, num_args = 1.., required = true)]
    pub jumps: Vec<PathBuf>,
    /// Parameters to fit, comma-separated: tendon_stiffness, tube_diameter, damping,
    /// spring_stiffness (a scale on every spring), valve_delay.
    #[arg(long, default_value = "tendon_stiffness,tube_diameter,damping")]
    pub params: String,
    /// Search intervals, e.g. `tendon_stiffness=2kN/m:40kN/m,valve_delay=-5ms:20ms` (default:
    /// a factor of four around the model's value, ±20 ms for the delay).
    #[arg(long, allow_hyphen_values = true)]
    pub bounds: Option<String>,
    /// Measured columns to fit, comma-separated, `*` matching any text.
    #[arg(long, default_value = "*_pressure_kPa,*_angle_rad,torso_z_m")]
    pub channels: String,
    /// Per-signal corrections fitted for every channel, comma-separated: delay (s, ±20 ms),
    /// gain (0.5–2×) and/or bias (± the channel's spread): measured ≈ gain · model(t − delay)
    /// + bias. None by default.
    #[arg(long)]
    pub signals: Option<String>,
    /// Scenario file (robot, actuation, start pose, tank); the built-in one when omitted.
    pub scenario: Option<PathBuf>,
    /// Actuation file (TOML), overriding the scenario's: the model the fit starts from.
    #[arg(long)]
    pub actuation: Option<PathBuf>,
    /// Robot file (SDF or URDF), overriding the scenario's.
    #[arg(long)]
    pub robot: Option<PathBuf>,
    /// Schedule for jump folders without a schedule.toml.
    #[arg(long)]
    pub schedule: Option<PathBuf>,
    /// Output folder.
    #[arg(long, default_value = "pamkit-out/identify")]
    pub out: PathBuf,
}

/// Run `pamkit identify`.
pub fn run(a: &IdentifyArgs) -> Result<()> {
    let params = a
        .params
        .split(',')
        .filter(|s| !s.trim().is_empty())
        .map(|s| IdParameter::parse(s).map_err(|e| anyhow!("--params: {e}")))
        .collect::<Result<Vec<_>>>()?;
    let mut settings = Settings::new(&params);
    settings.channels = a
        .channels
        .split(',')
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .collect();
    if let Some(spec) = &a.signals {
        settings.signal_terms = spec
            .split(',')
            .filter(|s| !s.trim().is_empty())
            .map(|s| SignalTerm::parse(s).map_err(|e| anyhow!("--signals: {e}")))
            .collect::<Result<Vec<_>>>()?;
    }
    if let Some(spec) = &a.bounds {
        for (p, b) in parse_bounds(spec)? {
            match settings.params.iter_mut().find(|(q, _)| *q == p) {
                Some(slot) => slot.1 = Some(b),
                None => bail!("--bounds: {} is not among --params {}", p.name(), a.params),
            }
        }
    }
    let mut jumps = Vec::new();
    let mut notes = Vec::new();
    for dir in &a.jumps {
        let (jump, n) = load_jump(a, dir)?;
        jumps.push(jump);
        notes.extend(n);
    }
    let mut warnings = Vec::new();
    let out = OutDir::create("--out", &a.out)?;
    let pb = ProgressBar::new_spinner();
    pb.set_style(ProgressStyle::with_template("{spinner} {msg}").unwrap_or_else(|_| ProgressStyle::default_spinner()));
    let fit = identify(&jumps, &settings, &mut |it, cost| {
        pb.set_message(format!("iteration {it} · cost {cost:.6e}"));
        pb.tick();
    })
    .map_err(|e| anyhow!("identify: {e}"))?;
    pb.finish_and_clear();
    warnings.extend(fit.warnings.iter().cloned());
    let values = fit.values();
    let mut fitted = jumps[0].job.clone();
    apply(&jumps[0].job, &mut fitted, &params, &values).map_err(|e| anyhow!(e))?;
    let (source, source_name) = actuation_source(a)?;
    let header = format!(
        "Fitted by pamkit identify to {} from {source_name}.\nParameters: {}.",
        a.jumps
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", "),
        fit.parameters
            .iter()
            .map(|p| match p.value {
                Some(v) => format!("{} = {v:.6e} {}", p.parameter.name(), p.parameter.unit()),
                None => format!("{} not identifiable (kept)", p.parameter.name()),
            })
            .collect::<Vec<_>>()
            .join(", ")
    );
    let toml =
        fitted_actuation_toml(&source, &source_name, &params, &values, &fitted, &header).map_err(|e| anyhow!(e))?;
    write_atomic(&out.path("fitted_actuation.toml"), toml.as_bytes())?;
    write_json(&out.path("identify.json"), &fit_json(&fit, &notes, &warnings))?;
    let plots = write_plots(&fit, &jumps[0], &fitted, &out)?;
    out.commit()?;
    for n in &notes {
        println!("note: {n}");
    }
    print!("{}", report(&fit, &warnings));
    println!(
        "wrote {0}/identify.json, {0}/fitted_actuation.toml (simulate --actuation reads it) and {plots} plots ({0}/fit_*.svg)",
        a.out.display()
    );
    Ok(())
}

/// `name=lo:hi` pairs, in each parameter's unit (a bare number is SI).
fn parse_bounds(spec: &str) -> Result<Vec<(IdParameter, (f64, f64))>> {
    use pamkit::units::{self, Dimension};
    spec.split(',')
        .filter(|s| !s.trim().is_empty())
        .map(|item| {
            let (name, range) = item
                .split_once('=')
                .ok_or_else(|| anyhow!("--bounds: {item:?}: expected name=low:high"))?;
            let p = IdParameter::parse(name).map_err(|e| anyhow!("--bounds: {e}"))?;
            let (lo, hi) = range
                .split_once(':')
                .ok_or_else(|| anyhow!("--bounds: {item:?}: expected name=low:high"))?;
            let dim = match p {
                IdParameter::TendonStiffness => Some(Dimension::Stiffness),
                IdParameter::TubeDiameter => Some(Dimension::Length),
                IdParameter::Damping => Some(Dimension::Damping),
                IdParameter::SpringScale => None,
                IdParameter::ValveDelay => Some(Dimension::Time),
            };
            let value = |s: &str| -> Result<f64> {
                match dim {
                    Some(d) => units::parse(s, d).map_err(|e| anyhow!("--bounds: {}: {e}", p.name())),
                    None => s
                        .trim()
                        .parse()
                        .map_err(|_| anyhow!("--bounds: {}: {s:?} is not a number", p.name())),
                }
            };
            Ok((p, (value(lo)?, value(hi)?)))
        })
        .collect()
}

/// One jump folder: its job (the scenario with the folder's schedule), its measurements, the
/// controller's filter when its `run.json` says the pressures were filtered, and notes.
fn load_jump(a: &IdentifyArgs, dir: &Path) -> Result<(Jump, Vec<String>)> {
    if !dir.is_dir() {
        bail!("--jumps: {} is not a folder", dir.display());
    }
    let own = dir.join("schedule.toml");
    let schedule = if own.is_file() { Some(own) } else { a.schedule.clone() };
    let job = build_job(&SimulateArgs {
        robot: a.robot.clone(),
        scenario: a.scenario.clone(),
        valves: None,
        schedule,
        source: None,
        actuation: a.actuation.clone(),
        out: a.out.clone(),
        force: true,
        end: None,
        time_limit: None,
    })
    .with_context(|| format!("the model of {}", dir.display()))?;
    let mut measured = Vec::new();
    for name in MEASURED_FILES {
        let path = dir.join(name);
        if path.is_file() {
            let text = std::fs::read_to_string(&path).with_context(|| format!("cannot read {}", path.display()))?;
            measured.push(TimeSeries::parse(&text, &path.display().to_string())?);
        }
    }
    if measured.is_empty() {
        bail!(
            "{}: no measurements: expected one of {}",
            dir.display(),
            MEASURED_FILES.join(", ")
        );
    }
    let mut notes = Vec::new();
    let run_json = dir.join("run.json");
    let pressure_filter = match std::fs::read_to_string(&run_json) {
        Ok(text) => logged_filter(&text, &run_json.display().to_string()).map_err(|e| anyhow!(e))?,
        Err(_) => None,
    };
    if let Some(f) = &pressure_filter {
        notes.push(format!(
            "{}: the controller low-pass filtered these pressures ({}-tap FIR, {FIR_CUTOFF_HZ} Hz at {:.0} Hz): the simulated pressures pass through the same filter",
            dir.display(),
            f.taps.len(),
            1.0 / f.period_s
        ));
    }
    Ok((
        Jump {
            name: dir.display().to_string(),
            job,
            measured,
            pressure_filter,
        },
        notes,
    ))
}

/// The text and name of the actuation file the model starts from (as `build_job` picks it).
fn actuation_source(a: &IdentifyArgs) -> Result<(String, String)> {
    let read = |p: &Path| -> Result<(String, String)> {
        let t = std::fs::read_to_string(p).with_context(|| format!("cannot read actuation {}", p.display()))?;
        Ok((t, p.display().to_string()))
    };
    if let Some(p) = &a.actuation {
        return read(p);
    }
    let (text, name, dir) = scenario_source(a.scenario.as_deref())?;
    match parse_scenario(&text, &name)?.actuation {
        FileRef::Builtin => Ok((
            JUMPING_ROBOT_ACTUATION.to_string(),
            "models/jumping_robot.toml (built in)".into(),
        )),
        FileRef::Path(p) if p.is_relative() => read(&dir.join(p)),
        FileRef::Path(p) => read(&p),
    }
}

fn fit_json(fit: &Fit, notes: &[String], warnings: &[String]) -> serde_json::Value {
    json!({
        "parameters": fit.parameters.iter().map(|p| json!({
            "name": p.parameter.name(),
            "unit": p.parameter.unit(),
            "start": p.start,
            "bounds": [p.bounds.0, p.bounds.1],
            "value": p.value,
            "std": p.std,
            "ci95": p.ci95().map(|(lo, hi)| [lo, hi]),
            "at_bound": p.at_bound,
            "identifiable": p.value.is_some(),
        })).collect::<Vec<_>>(),
        "channels": fit.channels.iter().map(|c| json!({
            "jump": c.jump,
            "column": c.column,
            "samples": c.samples,
            "rms_start": c.rms_start,
            "rms_fit": c.rms_fit,
            "sigma": c.sigma,
            "normalised_rms_fit": c.rms_fit / c.sigma,
        })).collect::<Vec<_>>(),
        "signals": fit.signals.iter().map(|g| json!({
            "jump": g.jump,
            "column": g.column,
            "term": g.term.name(),
            "unit": g.term.unit(pamkit::compare::unit_of(&g.column)),
            "bounds": [g.bounds.0, g.bounds.1],
            "value": g.value,
            "std": g.std,
            "ci95": g.ci95().map(|(lo, hi)| [lo, hi]),
            "at_bound": g.at_bound,
        })).collect::<Vec<_>>(),
        "condition_JtJ": if fit.condition.is_finite() { json!(fit.condition) } else { json!(null) },
        "residual_variance": fit.residual_variance,
        "iterations": fit.iterations,
        "simulations": fit.simulations,
        "unidentifiable": fit.unidentifiable.iter().map(|p| p.name()).collect::<Vec<_>>(),
        "notes": notes,
        "warnings": warnings,
    })
}

fn report(fit: &Fit, warnings: &[String]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<17} {:>12} {:>12} {:>25}  unit",
        "parameter", "start", "fitted", "95 % interval"
    );
    for p in &fit.parameters {
        let value = p.value.map_or("—".to_string(), |v| format!("{v:.5e}"));
        let ci = match (p.ci95(), p.value) {
            (Some((lo, hi)), _) => format!("{lo:.5e} … {hi:.5e}"),
            (None, Some(_)) => "at its bound".to_string(),
            (None, None) => "not identifiable".to_string(),
        };
        let _ = writeln!(
            s,
            "{:<17} {:>12.5e} {:>12} {:>25}  {}",
            p.parameter.name(),
            p.start,
            value,
            ci,
            p.parameter.unit()
        );
    }
    let _ = writeln!(
        s,
        "{:<22} {:>8} {:>12} {:>12} {:>10}",
        "channel", "samples", "RMS start", "RMS fit", "RMS/σ"
    );
    for c in &fit.channels {
        let _ = writeln!(
            s,
            "{:<22} {:>8} {:>12.4} {:>12.4} {:>10.3}",
            c.column,
            c.samples,
            c.rms_start,
            c.rms_fit,
            c.rms_fit / c.sigma
        );
    }
    if !fit.signals.is_empty() {
        let _ = writeln!(
            s,
            "{:<22} {:<6} {:>12} {:>25}  unit",
            "signal", "term", "fitted", "95 % interval"
        );
    }
    for g in &fit.signals {
        let value = g.value.map_or("—".to_string(), |v| format!("{v:.4e}"));
        let ci = match (g.ci95(), g.value) {
            (Some((lo, hi)), _) => format!("{lo:.4e} … {hi:.4e}"),
            (None, Some(_)) => "at its bound".to_string(),
            (None, None) => "not identifiable".to_string(),
        };
        let _ = writeln!(
            s,
            "{:<22} {:<6} {:>12} {:>25}  {}",
            g.column,
            g.term.name(),
            value,
            ci,
            g.term.unit(pamkit::compare::unit_of(&g.column))
        );
    }
    let _ = writeln!(
        s,
        "{} iterations, {} simulations; cond(JᵀJ) {:.3e}, s² {:.4}",
        fit.iterations, fit.simulations, fit.condition, fit.residual_variance
    );
    for w in warnings {
        let _ = writeln!(s, "warning: {w}");
    }
    s
}

/// One overlay per fitted channel of the first jump: measured, the model before and after.
fn write_plots(fit: &Fit, jump: &Jump, fitted: &PreparedJump, out: &OutDir) -> Result<usize> {
    let table = |job: &PreparedJump| -> Result<Vec<(String, Column)>> {
        simulated_table(job, &mut SimWorkspace::new(&job.robot)).map_err(|e| anyhow!("simulating the model: {e}"))
    };
    let (before, after) = (table(&jump.job)?, table(fitted)?);
    let (tb, ta) = (
        numbers(&before, "time_s").unwrap_or(&[]),
        numbers(&after, "time_s").unwrap_or(&[]),
    );
    let mut n = 0;
    for series in &jump.measured {
        for col in &series.columns {
            let fitted_column = fit
                .channels
                .iter()
                .any(|c| c.column == col.name && c.jump.ends_with(&format!("({})", series.source_name)));
            if !fitted_column {
                continue;
            }
            let (Ok(b), Ok(f)) = (numbers(&before, &col.name), numbers(&after, &col.name)) else {
                continue;
            };
            let t_end = ta.last().copied().unwrap_or(0.0);
            let meas: Vec<(f64, f64)> = series
                .time
                .iter()
                .zip(&col.values)
                .filter(|(t, v)| **t >= 0.0 && **t <= t_end && v.is_finite())
                .map(|(&t, &v)| (t, v))
                .collect();
            if meas.is_empty() {
                continue;
            }
            let plot = LinePlot::new(&format!("{} — identification", col.name), "time (s)", &col.name)
                .series(Series::new("measured", meas))
                .series(
                    Series::new("model before", tb.iter().copied().zip(b.iter().copied()).collect())
                        .style(LineStyle::Dashed),
                )
                .series(Series::new(
                    "fitted model",
                    ta.iter().copied().zip(f.iter().copied()).collect(),
                ));
            write_atomic(&out.path(format!("fit_{}.svg", col.name)), plot.to_svg().as_bytes())?;
            n += 1;
        }
    }
    Ok(n)
}
