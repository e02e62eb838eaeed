//! `pamkit calib`: fit muscle force, volume and sensor models to bench data (thesis ch. 2–3,
//! Eqs. 4.15, 4.17), and generate bench data from the virtual test bench.

use crate::output::{Csv, OutDir, write_atomic, write_json};
use anyhow::{Context, Result, anyhow, bail};
use clap::{Args, Subcommand};
use pamkit::calib::blocked_force::{self, BlockedForceError, BlockedForceFit};
use pamkit::calib::calibration::{calibration_entry, write_calibration};
use pamkit::calib::export::{MuscleExport, actuation_with_muscle, surface_terms_cm_kpa, volume_coefficients_cm};
use pamkit::calib::fit::{SurfaceFit, fit_curve, fit_surface};
use pamkit::calib::polynomial::Terms;
use pamkit::calib::quality::{AxisLabel as Axis, FitQuality, FitWarning};
use pamkit::calib::setpoint::pressure_for_tension;
use pamkit::calib::table::{DataTable, TableColumn};
use pamkit::description::actuation::JUMPING_ROBOT_ACTUATION;
use pamkit::units::{self, Dimension};
use pamkit_report::{LegendPos, LinePlot, LineStyle, Series};
use serde_json::json;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Calibration commands.
#[derive(Subcommand)]
pub enum CalibCommand {
    /// Fit a force–pressure–contraction surface to blocked-force data (thesis Eq. 4.17) and
    /// write it into an actuation file for `pamkit simulate`.
    FitForce(FitForceArgs),
    /// Fit a volume–contraction polynomial to volume (water-fill) data (thesis Eq. 4.15) and
    /// write it into an actuation file.
    FitVolume(FitVolumeArgs),
    /// Fit contraction and force surfaces of the two optical-sensor voltages (thesis §3.1.4,
    /// Table 3.1), one data file per muscle, and write a calibration file.
    FitSensor(FitSensorArgs),
    /// Fit any column against another with a polynomial (thesis Fig. 2.7: cubic sensor
    /// curves such as contraction against axial-sensor voltage).
    FitCurve(FitCurveArgs),
    /// Open-loop pressure set-points from blocked-force data: the pressure that gives a
    /// target tension at each contraction (thesis §3.2, the 7.5 N length–pressure curves).
    Setpoints(SetpointsArgs),
    /// Generate bench data from the virtual sensorized muscles and 2-DOF arm.
    Synth(SynthArgs),
}

/// `pamkit calib fit-curve`.
#[derive(Args)]
pub struct FitCurveArgs {
    /// CSV with both columns (units in the headers).
    pub data: PathBuf,
    /// The input column's name without its unit, e.g. length_sensor (for length_sensor_V in `calib synth`'s characterization files).
    #[arg(long)]
    pub x: String,
    /// The output column's name without its unit, e.g. contraction (for contraction_mm).
    #[arg(long)]
    pub y: String,
    /// Polynomial degree (thesis Fig. 2.7: cubic).
    #[arg(long, default_value_t = 3)]
    pub degree: u32,
    /// Output folder.
    #[arg(long, default_value = "pamkit-out/fit-curve")]
    pub out: PathBuf,
}

/// `pamkit calib setpoints`.
#[derive(Args)]
pub struct SetpointsArgs {
    /// Blocked-force CSV (pressure_<unit>, contraction_<unit>, force_<unit>).
    pub data: PathBuf,
    /// Tension the muscle should pull.
    #[arg(long, default_value = "7.5 N")]
    pub tension: String,
    /// Contractions, comma-separated (default: 0 to the largest tested contraction in 1 mm steps).
    #[arg(long)]
    pub contractions: Option<String>,
    /// Surface terms, as for fit-force (thesis §3.2: a third-order regression).
    #[arg(long, default_value = "cubic")]
    pub terms: String,
    /// Output folder.
    #[arg(long, default_value = "pamkit-out/setpoints")]
    pub out: PathBuf,
}

/// `pamkit calib fit-force`.
#[derive(Args)]
pub struct FitForceArgs {
    /// Blocked-force CSV with columns pressure_<unit> (plain kPa/psi are gauge),
    /// contraction_<unit> and force_<unit>.
    pub data: PathBuf,
    /// Terms in contraction c and gauge pressure p: "cubic" (all cⁱpʲ with i+j ≤ 3, the
    /// reference implementation's form), "eq4.17" (thesis: 1, c, p, c², cp, c³, c²p),
    /// "I,J" (degree I in c and J in p), "tensor I,J", or digit pairs "00 10 01 …".
    #[arg(long, default_value = "cubic")]
    pub terms: String,
    /// Actuation file whose [muscle] table receives the fit (default: the built-in robot's).
    #[arg(long)]
    pub actuation: Option<PathBuf>,
    /// Output folder.
    #[arg(long, default_value = "pamkit-out/fit-force")]
    pub out: PathBuf,
}

/// `pamkit calib fit-volume`.
#[derive(Args)]
pub struct FitVolumeArgs {
    /// Volume CSV with columns contraction_<unit> and volume_<unit> (e.g. contraction_cm, volume_cm3).
    pub data: PathBuf,
    /// Polynomial degree (thesis Table 4.1: cubic).
    #[arg(long, default_value_t = 3)]
    pub degree: u32,
    /// Actuation file whose [muscle] table receives the fit (default: the built-in robot's).
    #[arg(long)]
    pub actuation: Option<PathBuf>,
    /// Output folder.
    #[arg(long, default_value = "pamkit-out/fit-volume")]
    pub out: PathBuf,
}

/// `pamkit calib fit-sensor`.
#[derive(Args)]
pub struct FitSensorArgs {
    /// One CSV per muscle with columns length_sensor_V, pressure_sensor_V, contraction_<unit>
    /// and force_<unit> (a blocked-force test with the sensors recorded).
    #[arg(required = true)]
    pub data: Vec<PathBuf>,
    /// Muscle names, comma-separated, one per file (default: "muscleK…" files become "mK",
    /// others the file name up to the first "_").
    #[arg(long)]
    pub names: Option<String>,
    /// Surface terms in the two voltages (default: degree three in both, §3.1.4).
    #[arg(long, default_value = "3,3")]
    pub terms: String,
    /// Output folder.
    #[arg(long, default_value = "pamkit-out/fit-sensor")]
    pub out: PathBuf,
}

/// `pamkit calib synth`.
#[derive(Args)]
pub struct SynthArgs {
    /// Output folder.
    #[arg(long, default_value = "pamkit-out/bench-data")]
    pub out: PathBuf,
    /// Random seed (same seed, same data).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

/// Run a calibration command.
pub fn run(cmd: &CalibCommand) -> Result<()> {
    match cmd {
        CalibCommand::FitForce(a) => fit_force(a),
        CalibCommand::FitVolume(a) => fit_volume(a),
        CalibCommand::FitSensor(a) => fit_sensor(a),
        CalibCommand::FitCurve(a) => fit_curve_command(a),
        CalibCommand::Setpoints(a) => setpoints(a),
        CalibCommand::Synth(a) => synth(a),
    }
}

/// Read a data file into SI columns.
pub fn read_table(path: &Path) -> Result<DataTable> {
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    Ok(DataTable::parse(&text, &path.display().to_string())?)
}

/// The base actuation file's text and name.
fn base_actuation(path: &Option<PathBuf>) -> Result<(String, String)> {
    match path {
        Some(p) => Ok((
            std::fs::read_to_string(p).with_context(|| format!("cannot read {}", p.display()))?,
            p.display().to_string(),
        )),
        None => Ok((
            JUMPING_ROBOT_ACTUATION.to_string(),
            "models/jumping_robot.toml (built in)".into(),
        )),
    }
}

fn metrics_json(q: &FitQuality, axes: &[Axis], out: &Axis) -> serde_json::Value {
    json!({
        "points": q.points,
        "coefficients": q.parameters,
        "r_squared": q.r_squared,
        format!("rmse_{}", out.unit): q.rmse * out.scale,
        format!("max_error_{}", out.unit): q.max_abs_error * out.scale,
        "condition_number": q.condition,
        "warnings": q.warnings.iter().map(|w| w.describe(axes, out)).collect::<Vec<_>>(),
    })
}

fn metrics_text(label: &str, q: &FitQuality, axes: &[Axis], out: &Axis) -> String {
    let mut s = format!(
        "{label}: R² = {:.5}, RMSE = {:.4} {u}, max error = {:.4} {u}, {} points, {} coefficients, condition {:.2e}\n",
        q.r_squared,
        q.rmse * out.scale,
        q.max_abs_error * out.scale,
        q.points,
        q.parameters,
        q.condition,
        u = out.unit
    );
    for w in &q.warnings {
        let _ = writeln!(s, "  warning: {}", w.describe(axes, out));
    }
    s
}

/// At most `n` evenly spaced points of a scatter, so SVGs stay small.
fn thin(points: Vec<(f64, f64)>, n: usize) -> Vec<(f64, f64)> {
    if points.len() <= n {
        return points;
    }
    let step = points.len() as f64 / n as f64;
    (0..n).map(|k| points[(k as f64 * step) as usize]).collect()
}

/// Distinct levels of a stepped quantity (e.g. the test pressures), at most `max` of them.
fn levels(values: &[f64], resolution: f64, max: usize) -> Vec<f64> {
    let mut v: Vec<f64> = values.iter().map(|x| (x / resolution).round() * resolution).collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    if v.len() > max {
        let step = (v.len() - 1) as f64 / (max - 1) as f64;
        v = (0..max).map(|k| v[(k as f64 * step).round() as usize]).collect();
    }
    v
}

/// A blocked-force test (SI, gauge pressure) and its fitted surface F(c, p).
/// Read a blocked-force CSV and fit F(c, p_gauge) over `terms`.
fn fit_blocked_force(data: &Path, terms: &str) -> Result<BlockedForceFit> {
    let table = read_table(data)?;
    let terms = Terms::parse(terms).map_err(|e| anyhow!("--terms: {e}"))?;
    blocked_force::fit_blocked_force(&table, &terms).map_err(|e| match e {
        BlockedForceError::Table(t) => anyhow!(t),
        BlockedForceError::Fit(f) => anyhow!(f).context(format!("fitting {}", data.display())),
    })
}

fn fit_force(a: &FitForceArgs) -> Result<()> {
    let out = OutDir::create("--out", &a.out)?;
    let BlockedForceFit {
        contraction: c,
        pressure_gauge: p,
        force: f,
        fit,
    } = fit_blocked_force(&a.data, &a.terms)?;
    let (c, f) = (&c[..], &f[..]);
    let axes = [
        Axis {
            name: "contraction",
            unit: "mm",
            scale: 1e3,
        },
        Axis {
            name: "pressure",
            unit: "kPa",
            scale: 1e-3,
        },
    ];
    let out_axis = Axis {
        name: "force",
        unit: "N",
        scale: 1.0,
    };
    let (base, base_name) = base_actuation(&a.actuation)?;
    let q = &fit.quality;
    let comment = format!(
        "Force surface fitted by `pamkit calib fit-force` to {} ({} points): R² = {:.5}, RMSE = {:.3} N",
        a.data.display(),
        q.points,
        q.r_squared,
        q.rmse
    );
    let toml = actuation_with_muscle(
        &base,
        &base_name,
        &MuscleExport {
            force: Some(&fit.polynomial),
            comment,
            ..Default::default()
        },
    )?;
    write_atomic(&out.path("actuation.toml"), toml.as_bytes())?;
    let mut csv = Csv::new(&[
        "pressure_kPa",
        "contraction_mm",
        "force_N",
        "fitted_force_N",
        "residual_N",
    ]);
    for i in 0..c.len() {
        let model = fit.polynomial.eval(c[i], p[i]);
        csv.push(vec![p[i] * 1e-3, c[i] * 1e3, f[i], model, f[i] - model]);
    }
    csv.write(&out.path("force_fit.csv"))?;
    write_json(
        &out.path("force_fit.json"),
        &json!({
            "data": a.data.display().to_string(),
            "model": "F = Σ coefficient · cⁱ · pʲ, c contraction, p gauge pressure",
            "terms": a.terms,
            "coefficients_cm_kPa_N": surface_terms_cm_kpa(&fit.polynomial).iter().map(|t| json!([t.0, t.1, t.2])).collect::<Vec<_>>(),
            "coefficients_SI": fit.polynomial.terms.iter().map(|t| json!([t.0, t.1, t.2])).collect::<Vec<_>>(),
            "metrics": metrics_json(q, &axes, &out_axis),
        }),
    )?;
    write_atomic(&out.path("force_fit.svg"), force_plot(&fit, c, &p, f).as_bytes())?;
    write_atomic(
        &out.path("force_residuals.svg"),
        residual_plot(
            "Force fit residuals",
            "contraction (mm)",
            "residual (N)",
            c,
            1e3,
            &fit_residuals(&fit, c, &p, f),
        )
        .as_bytes(),
    )?;
    out.commit()?;
    print!("{}", metrics_text("force surface", q, &axes, &out_axis));
    println!(
        "wrote {}: actuation.toml (use with `pamkit simulate` via a scenario's actuation key or --actuation), force_fit.json, force_fit.csv, force_fit.svg, force_residuals.svg",
        a.out.display()
    );
    Ok(())
}

fn fit_residuals(fit: &SurfaceFit, x: &[f64], y: &[f64], z: &[f64]) -> Vec<f64> {
    (0..x.len()).map(|i| z[i] - fit.polynomial.eval(x[i], y[i])).collect()
}

fn residual_plot(title: &str, x_label: &str, y_label: &str, x: &[f64], x_scale: f64, r: &[f64]) -> String {
    let pts: Vec<(f64, f64)> = x.iter().zip(r).map(|(a, b)| (a * x_scale, *b)).collect();
    let (lo, hi) = pts
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| (l.min(p.0), h.max(p.0)));
    LinePlot::new(title, x_label, y_label)
        .series(Series::new("residual", thin(pts, 3000)).style(LineStyle::Markers))
        .series(Series::new("", vec![(lo, 0.0), (hi, 0.0)]).style(LineStyle::Dashed))
        .legend(LegendPos::Best)
        .to_svg()
}

fn force_plot(fit: &SurfaceFit, c: &[f64], p: &[f64], f: &[f64]) -> String {
    let lv = levels(p, 1e3, 8);
    let mut plot = LinePlot::new(
        "Blocked force: data and fitted surface",
        "contraction (mm)",
        "force (N)",
    )
    .legend(LegendPos::OutsideRight);
    let c_max = c.iter().fold(0.0f64, |m, &x| m.max(x));
    for &level in &lv {
        let near: Vec<usize> = (0..c.len()).filter(|&i| (p[i] - level).abs() <= 0.5e3).collect();
        let data: Vec<(f64, f64)> = near.iter().map(|&i| (c[i] * 1e3, f[i])).collect();
        let top = near.iter().fold(0.0f64, |m, &i| m.max(c[i])).max(0.05 * c_max);
        let curve: Vec<(f64, f64)> = (0..=80)
            .map(|k| {
                let cc = top * k as f64 / 80.0;
                (cc * 1e3, fit.polynomial.eval(cc, level))
            })
            .collect();
        plot = plot
            .series(Series::new("", thin(data, 400)).style(LineStyle::Markers))
            .series(Series::new(&format!("{:.0} kPa", level * 1e-3), curve));
    }
    plot.to_svg()
}

fn fit_volume(a: &FitVolumeArgs) -> Result<()> {
    let out = OutDir::create("--out", &a.out)?;
    let table = read_table(&a.data)?;
    let c = table.values("contraction", Dimension::Length)?;
    let v = table.values("volume", Dimension::Volume)?;
    let fit = fit_curve(c, v, a.degree).with_context(|| format!("fitting {}", a.data.display()))?;
    let axes = [Axis {
        name: "contraction",
        unit: "cm",
        scale: 100.0,
    }];
    let out_axis = Axis {
        name: "volume",
        unit: "cm³",
        scale: 1e6,
    };
    let valid_to = c.iter().fold(0.0f64, |m, &x| m.max(x));
    let (base, base_name) = base_actuation(&a.actuation)?;
    let q = &fit.quality;
    let comment = format!(
        "Volume curve fitted by `pamkit calib fit-volume` to {} ({} points): R² = {:.5}, RMSE = {:.3} cm³",
        a.data.display(),
        q.points,
        q.r_squared,
        q.rmse * 1e6
    );
    let toml = actuation_with_muscle(
        &base,
        &base_name,
        &MuscleExport {
            volume: Some((&fit.polynomial, valid_to)),
            comment,
            ..Default::default()
        },
    )?;
    write_atomic(&out.path("actuation.toml"), toml.as_bytes())?;
    let residual: Vec<f64> = c
        .iter()
        .zip(v)
        .map(|(&x, &y)| (y - fit.polynomial.eval(x)) * 1e6)
        .collect();
    let mut csv = Csv::new(&["contraction_cm", "volume_cm3", "fitted_volume_cm3", "residual_cm3"]);
    for i in 0..c.len() {
        csv.push(vec![
            c[i] * 100.0,
            v[i] * 1e6,
            fit.polynomial.eval(c[i]) * 1e6,
            residual[i],
        ]);
    }
    csv.write(&out.path("volume_fit.csv"))?;
    write_json(
        &out.path("volume_fit.json"),
        &json!({
            "data": a.data.display().to_string(),
            "model": "V = Σ coefficient · cᵏ (thesis Eq. 4.15)",
            "degree": a.degree,
            "coefficients_cm3_per_cm_k": volume_coefficients_cm(&fit.polynomial),
            "coefficients_SI": fit.polynomial.coefficients,
            "valid_to_cm": valid_to * 100.0,
            "metrics": metrics_json(q, &axes, &out_axis),
        }),
    )?;
    let data: Vec<(f64, f64)> = c.iter().zip(v).map(|(x, y)| (x * 100.0, y * 1e6)).collect();
    let curve: Vec<(f64, f64)> = (0..=100)
        .map(|k| {
            let x = valid_to * k as f64 / 100.0;
            (x * 100.0, fit.polynomial.eval(x) * 1e6)
        })
        .collect();
    let svg = LinePlot::new(
        "Muscle volume: data and fitted polynomial",
        "contraction (cm)",
        "volume (cm³)",
    )
    .series(Series::new("data", thin(data, 3000)).style(LineStyle::Markers))
    .series(Series::new(&format!("degree-{} fit", a.degree), curve))
    .legend(LegendPos::Best)
    .to_svg();
    write_atomic(&out.path("volume_fit.svg"), svg.as_bytes())?;
    write_atomic(
        &out.path("volume_residuals.svg"),
        residual_plot(
            "Volume fit residuals",
            "contraction (cm)",
            "residual (cm³)",
            c,
            100.0,
            &residual,
        )
        .as_bytes(),
    )?;
    out.commit()?;
    print!("{}", metrics_text("volume curve", q, &axes, &out_axis));
    println!(
        "wrote {}: actuation.toml, volume_fit.json, volume_fit.csv, volume_fit.svg, volume_residuals.svg",
        a.out.display()
    );
    Ok(())
}

/// "muscle3_blocked_force" → "m3"; "left_biceps.csv" → "left".
fn default_muscle_name(path: &Path) -> String {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let first = stem.split('_').next().unwrap_or(&stem).to_string();
    match first.strip_prefix("muscle") {
        Some(k) if !k.is_empty() && k.chars().all(|c| c.is_ascii_digit()) => format!("m{k}"),
        _ => first,
    }
}

fn fit_sensor(a: &FitSensorArgs) -> Result<()> {
    let out = OutDir::create("--out", &a.out)?;
    let names: Vec<String> = match &a.names {
        Some(s) => s.split(',').map(|x| x.trim().to_string()).collect(),
        None => a.data.iter().map(|p| default_muscle_name(p)).collect(),
    };
    if names.len() != a.data.len() {
        bail!("--names: {} names for {} data files", names.len(), a.data.len());
    }
    if let Some(n) = names
        .iter()
        .enumerate()
        .find_map(|(i, n)| names[..i].contains(n).then_some(n))
    {
        bail!("muscle name \"{n}\" is used twice: give distinct names with --names");
    }
    let terms = Terms::parse(&a.terms).map_err(|e| anyhow!("--terms: {e}"))?;
    let axes = [
        Axis {
            name: "length sensor",
            unit: "V",
            scale: 1.0,
        },
        Axis {
            name: "pressure sensor",
            unit: "V",
            scale: 1.0,
        },
    ];
    let (len_axis, force_axis) = (
        Axis {
            name: "contraction",
            unit: "mm",
            scale: 1e3,
        },
        Axis {
            name: "force",
            unit: "N",
            scale: 1.0,
        },
    );
    let mut entries = Vec::new();
    let mut report =
        String::from("Table 3.1 — surface fit metrics\nmuscle   length R²   RMSE (mm)   force R²   RMSE (N)\n");
    let mut warnings = String::new();
    let mut json_muscles = Vec::new();
    let (mut parity_c, mut parity_f) = (
        LinePlot::new(
            "Contraction from the optical sensors",
            "measured contraction (mm)",
            "fitted (mm)",
        ),
        LinePlot::new("Force from the optical sensors", "measured force (N)", "fitted (N)"),
    );
    let (mut cmax, mut fmax) = (0.0f64, 0.0f64);
    for (path, name) in a.data.iter().zip(&names) {
        let t = read_table(path)?;
        let lv = t.values("length_sensor", Dimension::Voltage)?;
        let pv = t.values("pressure_sensor", Dimension::Voltage)?;
        let c = t.values("contraction", Dimension::Length)?;
        let f = t.values("force", Dimension::Force)?;
        let cfit =
            fit_surface(lv, pv, c, &terms).with_context(|| format!("fitting contraction in {}", path.display()))?;
        let ffit = fit_surface(lv, pv, f, &terms).with_context(|| format!("fitting force in {}", path.display()))?;
        let (qc, qf) = (&cfit.quality, &ffit.quality);
        let _ = writeln!(
            report,
            "{name:<8} {:>9.4} {:>11.3} {:>10.4} {:>10.3}",
            qc.r_squared,
            qc.rmse * 1e3,
            qf.r_squared,
            qf.rmse
        );
        for (label, q, out) in [("contraction", qc, &len_axis), ("force", qf, &force_axis)] {
            for w in &q.warnings {
                let _ = writeln!(warnings, "  warning ({name}, {label}): {}", w.describe(&axes, out));
            }
        }
        json_muscles.push(json!({
            "name": name,
            "data": path.display().to_string(),
            "contraction": metrics_json(qc, &axes, &len_axis),
            "force": metrics_json(qf, &axes, &force_axis),
        }));
        let pc: Vec<(f64, f64)> = (0..c.len())
            .map(|i| (c[i] * 1e3, cfit.polynomial.eval(lv[i], pv[i]) * 1e3))
            .collect();
        let pf: Vec<(f64, f64)> = (0..f.len())
            .map(|i| (f[i], ffit.polynomial.eval(lv[i], pv[i])))
            .collect();
        cmax = c.iter().fold(cmax, |m, &x| m.max(x * 1e3));
        fmax = f.iter().fold(fmax, |m, &x| m.max(x));
        parity_c = parity_c.series(Series::new(name, thin(pc, 1500)).style(LineStyle::Markers));
        parity_f = parity_f.series(Series::new(name, thin(pf, 1500)).style(LineStyle::Markers));
        entries.push(calibration_entry(name, cfit, ffit, path.display().to_string()));
    }
    parity_c = parity_c
        .series(Series::new("y = x", vec![(0.0, 0.0), (cmax, cmax)]).style(LineStyle::Dashed))
        .legend(LegendPos::TopLeft);
    parity_f = parity_f
        .series(Series::new("y = x", vec![(0.0, 0.0), (fmax, fmax)]).style(LineStyle::Dashed))
        .legend(LegendPos::TopLeft);
    write_atomic(&out.path("calibration.toml"), write_calibration(&entries).as_bytes())?;
    write_json(
        &out.path("sensor_fit.json"),
        &json!({ "terms": a.terms, "muscles": json_muscles }),
    )?;
    write_atomic(&out.path("fit_metrics.txt"), report.as_bytes())?;
    write_atomic(&out.path("contraction_parity.svg"), parity_c.to_svg().as_bytes())?;
    write_atomic(&out.path("force_parity.svg"), parity_f.to_svg().as_bytes())?;
    out.commit()?;
    print!("{report}{warnings}");
    println!(
        "wrote {}: calibration.toml (for `pamkit estimate arm --calibration`), sensor_fit.json, fit_metrics.txt, contraction_parity.svg, force_parity.svg",
        a.out.display()
    );
    Ok(())
}

/// A column by name (any dimension), with its header for messages.
fn named_column<'t>(t: &'t DataTable, name: &str, flag: &str) -> Result<&'t TableColumn> {
    t.columns.iter().find(|c| c.name == name).ok_or_else(|| {
        anyhow!(
            "{flag}: {}: no column named \"{name}\" (the file has: {})",
            t.source_name,
            t.headers().join(", ")
        )
    })
}

fn fit_curve_command(a: &FitCurveArgs) -> Result<()> {
    let out = OutDir::create("--out", &a.out)?;
    let t = read_table(&a.data)?;
    let (xc, yc) = (named_column(&t, &a.x, "--x")?, named_column(&t, &a.y, "--y")?);
    let fit = fit_curve(&xc.values, &yc.values, a.degree).with_context(|| format!("fitting {}", a.data.display()))?;
    // Report in the file's units: x_file = (x_SI − offset)/scale.
    let unit_of = |c: &TableColumn| {
        (
            c.conversion.map_or(1.0, |u| u.scale),
            c.conversion.map_or(0.0, |u| u.offset),
        )
    };
    let ((sx, ox), (sy, oy)) = (unit_of(xc), unit_of(yc));
    let axes = [Axis {
        name: "input",
        unit: "SI",
        scale: 1.0,
    }];
    let out_axis = Axis {
        name: "output",
        unit: "SI",
        scale: 1.0,
    };
    let q = &fit.quality;
    let mut csv = Csv::new(&[
        &xc.header,
        &yc.header,
        &format!("fitted_{}", yc.header),
        &format!("residual_{}", yc.header),
    ]);
    for (x, y) in xc.values.iter().zip(&yc.values) {
        let m = fit.polynomial.eval(*x);
        csv.push(vec![(x - ox) / sx, (y - oy) / sy, (m - oy) / sy, (y - m) / sy]);
    }
    csv.write(&out.path("curve_fit.csv"))?;
    write_json(
        &out.path("curve_fit.json"),
        &json!({
            "data": a.data.display().to_string(),
            "model": format!("{} = Σ coefficient · {}ᵏ, in SI units ({} and {})", a.y, a.x,
                yc.dimension().si_unit(), xc.dimension().si_unit()),
            "degree": a.degree,
            "coefficients_SI": fit.polynomial.coefficients,
            "metrics": metrics_json(q, &axes, &out_axis),
        }),
    )?;
    let (lo, hi) = xc
        .values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| (l.min(v), h.max(v)));
    let data: Vec<(f64, f64)> = xc
        .values
        .iter()
        .zip(&yc.values)
        .map(|(x, y)| ((x - ox) / sx, (y - oy) / sy))
        .collect();
    let curve: Vec<(f64, f64)> = (0..=100)
        .map(|k| {
            let x = lo + (hi - lo) * k as f64 / 100.0;
            ((x - ox) / sx, (fit.polynomial.eval(x) - oy) / sy)
        })
        .collect();
    let svg = LinePlot::new(&format!("{} against {}", a.y, a.x), &xc.header, &yc.header)
        .series(Series::new("data", thin(data, 3000)).style(LineStyle::Markers))
        .series(Series::new(&format!("degree-{} fit", a.degree), curve))
        .legend(LegendPos::Best)
        .to_svg();
    write_atomic(&out.path("curve_fit.svg"), svg.as_bytes())?;
    out.commit()?;
    println!(
        "{} against {}: R² = {:.5}, RMSE = {:.4} {u}, max error = {:.4} {u}, {} points",
        yc.header,
        xc.header,
        q.r_squared,
        q.rmse / sy,
        q.max_abs_error / sy,
        q.points,
        u = if yc.unit.is_empty() { "" } else { yc.unit.as_str() }
    );
    for w in &q.warnings {
        if let FitWarning::IllConditioned { .. } | FitWarning::FewPoints { .. } = w {
            println!("  warning: {}", w.describe(&axes, &out_axis));
        }
    }
    println!(
        "wrote {}: curve_fit.json (SI coefficients), curve_fit.csv, curve_fit.svg",
        a.out.display()
    );
    Ok(())
}

fn setpoints(a: &SetpointsArgs) -> Result<()> {
    let out = OutDir::create("--out", &a.out)?;
    let BlockedForceFit {
        contraction: c,
        pressure_gauge: p,
        fit,
        ..
    } = fit_blocked_force(&a.data, &a.terms)?;
    let tension = units::parse(&a.tension, Dimension::Force).map_err(|e| anyhow!("--tension: {e}"))?;
    if tension <= 0.0 {
        bail!("--tension: {:?} must be positive", a.tension);
    }
    let p_max = p.iter().fold(0.0f64, |m, &x| m.max(x));
    let c_max = c.iter().fold(0.0f64, |m, &x| m.max(x));
    let targets: Vec<f64> = match &a.contractions {
        Some(list) => list
            .split(',')
            .map(|s| units::parse(s.trim(), Dimension::Length).map_err(|e| anyhow!("--contractions: {e}")))
            .collect::<Result<_>>()?,
        None => (0..=(c_max * 1e3).floor() as usize).map(|k| k as f64 * 1e-3).collect(),
    };
    // No pressure where none within the tested range pulls the tension.
    let mut csv = Csv::new(&["contraction_mm", "pressure_kPa"]).optional(&["pressure_kPa"]);
    let mut curve = Vec::new();
    let mut text = format!(
        "pressure for {tension:.2} N (fit of {} within the tested 0–{:.1} kPa)\ncontraction (mm)  pressure (kPa gauge)\n",
        a.data.display(),
        p_max * 1e-3
    );
    for &cc in &targets {
        match pressure_for_tension(&fit.polynomial, cc, tension, p_max) {
            Ok(pp) => {
                csv.push(vec![cc * 1e3, pp * 1e-3]);
                curve.push((cc * 1e3, pp * 1e-3));
                let _ = writeln!(text, "{:>16.2}  {:>20.2}", cc * 1e3, pp * 1e-3);
            }
            Err(e) => {
                csv.push(vec![cc * 1e3, f64::NAN]);
                let _ = writeln!(text, "{:>16.2}  none: {e}", cc * 1e3);
            }
        }
    }
    if curve.is_empty() {
        bail!(
            "no contraction in the list can pull {tension:.2} N within the tested pressures (0–{:.1} kPa)",
            p_max * 1e-3
        );
    }
    csv.write(&out.path("setpoints.csv"))?;
    let svg = LinePlot::new(
        &format!("Pressure for {tension:.2} N tension"),
        "contraction (mm)",
        "pressure (kPa gauge)",
    )
    .series(Series::new("set-point", curve).style(LineStyle::LineAndMarkers))
    .legend(LegendPos::Best)
    .to_svg();
    write_atomic(&out.path("setpoints.svg"), svg.as_bytes())?;
    out.commit()?;
    print!("{text}");
    println!("wrote {}: setpoints.csv, setpoints.svg", a.out.display());
    Ok(())
}

fn synth(a: &SynthArgs) -> Result<()> {
    let out = OutDir::create("--out", &a.out)?;
    let start = std::time::Instant::now();
    let sets = pamkit::calib::bench::synthesize_all(a.seed);
    let mut manifest = Vec::new();
    let mut listing = String::new();
    for d in &sets {
        let header: Vec<&str> = d.columns.iter().map(|c| c.header.as_str()).collect();
        let mut csv = Csv::new(&header);
        for i in 0..d.rows() {
            csv.push(d.columns.iter().map(|c| c.values[i]).collect());
        }
        let name = format!("{}.csv", d.file_stem);
        csv.write(&out.path(&name))?;
        let _ = writeln!(listing, "  {name:<34} {:>7} rows  {}", d.rows(), header.join(", "));
        manifest.push(json!({ "file": name, "rows": d.rows(), "columns": header, "description": d.description }));
    }
    write_json(
        &out.path("datasets.json"),
        &json!({
            "seed": a.seed,
            "source": "pamkit virtual test bench (no lab data): see pamkit::calib::bench for every modelled effect",
            "datasets": manifest,
        }),
    )?;
    out.commit()?;
    print!("{listing}");
    println!(
        "wrote {} datasets to {} in {:.1} s (seed {}); datasets.json describes each. Next:\n  pamkit calib fit-sensor {d}/muscle1_blocked_force.csv {d}/muscle2_blocked_force.csv {d}/muscle3_blocked_force.csv {d}/muscle4_blocked_force.csv\n  pamkit estimate arm {d}/arm_*.csv --calibration pamkit-out/fit-sensor/calibration.toml",
        sets.len(),
        a.out.display(),
        start.elapsed().as_secs_f64(),
        a.seed,
        d = a.out.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp_dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("pamkit-calib-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn fit_volume_writes_an_actuation_file_the_simulator_loads() {
        let dir = temp_dir("volume");
        let mut text = String::from("contraction_cm,volume_cm3\n");
        for k in 0..=35 {
            let c = k as f64 * 0.2;
            text += &format!("{c},{}\n", 42.43 + 31.41 * c - 3.25 * c * c + 0.13 * c * c * c);
        }
        std::fs::write(dir.join("v.csv"), text).unwrap();
        fit_volume(&FitVolumeArgs {
            data: dir.join("v.csv"),
            degree: 3,
            actuation: None,
            out: dir.join("out"),
        })
        .unwrap();
        let a = pamkit::description::actuation::load_actuation_file(&dir.join("out/actuation.toml")).unwrap();
        let reference = pamkit::muscle::MuscleVolume::mesh_table_4_1();
        for c in [0.0, 0.013, 0.05, 0.07] {
            let got = a.actuators[0].muscle.volume.volume(c).0;
            assert!((got / reference.volume(c).0 - 1.0).abs() < 1e-9, "{c}: {got}");
        }
        for f in [
            "volume_fit.json",
            "volume_fit.csv",
            "volume_fit.svg",
            "volume_residuals.svg",
        ] {
            assert!(dir.join("out").join(f).exists(), "{f}");
        }
    }

    #[test]
    fn fit_force_and_setpoints_reproduce_an_exact_surface() {
        let dir = temp_dir("force");
        // F = 2.2 N/kPa·p − 10 N/mm·c·(1 + p/100 kPa)/2 (within the cubic term set).
        let law = |p: f64, c: f64| 2.2 * p - 5.0 * c * (1.0 + p / 100.0);
        let mut text = String::from("pressure_kPa,contraction_mm,force_N\n");
        for p in (5..=55).step_by(5) {
            for c in 0..=30 {
                text += &format!("{p},{c},{}\n", law(p as f64, c as f64));
            }
        }
        std::fs::write(dir.join("bf.csv"), text).unwrap();
        fit_force(&FitForceArgs {
            data: dir.join("bf.csv"),
            terms: "cubic".into(),
            actuation: None,
            out: dir.join("out"),
        })
        .unwrap();
        let a = pamkit::description::actuation::load_actuation_file(&dir.join("out/actuation.toml")).unwrap();
        use pamkit::muscle::ForceModel;
        let m = &a.actuators[2].muscle.force;
        for (p, c) in [(10.0, 3.0), (40.0, 12.0), (55.0, 10.0)] {
            let got = m.eval(p * 1e3, c * 1e-3).force;
            assert!((got / law(p, c) - 1.0).abs() < 1e-9, "{p} kPa {c} mm: {got}");
        }
        setpoints(&SetpointsArgs {
            data: dir.join("bf.csv"),
            tension: "7.5 N".into(),
            contractions: Some("5 mm, 17.5 mm".into()),
            terms: "cubic".into(),
            out: dir.join("sp"),
        })
        .unwrap();
        let sp = std::fs::read_to_string(dir.join("sp/setpoints.csv")).unwrap();
        let rows: Vec<Vec<f64>> = sp
            .lines()
            .skip(1)
            .map(|l| {
                l.split(',')
                    .map(|x| if x.is_empty() { f64::NAN } else { x.parse().unwrap() })
                    .collect()
            })
            .collect();
        // 7.5 = 2.2p − 25(1 + p/100) → p = 32.5/1.95 kPa; at 17.5 mm it would need 71.7 kPa,
        // beyond the tested 55 kPa, so there is no set-point: an empty cell, never "NaN".
        assert!((rows[0][1] - 32.5 / 1.95).abs() < 1e-6, "{sp}");
        assert!(rows[1][1].is_nan() && sp.lines().nth(2).unwrap().ends_with(','), "{sp}");
    }

    #[test]
    fn fit_curve_recovers_a_cubic_sensor_curve_in_file_units() {
        let dir = temp_dir("curve");
        let mut text = String::from("axial_sensor_V,contraction_mm\n");
        for k in 0..40 {
            let v = 0.5 + k as f64 * 0.05;
            text += &format!("{v},{}\n", 1.0 + 2.0 * v - 0.5 * v * v + 0.25 * v * v * v);
        }
        std::fs::write(dir.join("c.csv"), text).unwrap();
        fit_curve_command(&FitCurveArgs {
            data: dir.join("c.csv"),
            x: "axial_sensor".into(),
            y: "contraction".into(),
            degree: 3,
            out: dir.join("out"),
        })
        .unwrap();
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("out/curve_fit.json")).unwrap()).unwrap();
        let got: Vec<f64> = v["coefficients_SI"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        for (g, want) in got.iter().zip([1e-3, 2e-3, -0.5e-3, 0.25e-3]) {
            assert!((g - want).abs() < 1e-12, "{got:?}");
        }
        let e = fit_curve_command(&FitCurveArgs {
            data: dir.join("c.csv"),
            x: "radial".into(),
            y: "contraction".into(),
            degree: 3,
            out: dir.join("out"),
        })
        .unwrap_err();
        assert!(e.to_string().contains("axial_sensor_V"), "{e}");
    }

    #[test]
    fn malformed_data_fails_with_line_and_column() {
        let dir = temp_dir("bad");
        let cases = [
            ("pressure_kPa,force_N\n5,1\n", "missing column \"contraction_<unit>\""),
            ("pressure_kPa,contraction_mm,force_N\n5,1,2\n5,x,2\n", ":3:2:"),
            ("pressure_kPa,contraction_furlong,force_N\n5,1,2\n", ":1:2:"),
        ];
        for (k, (text, want)) in cases.iter().enumerate() {
            let f = dir.join(format!("bad{k}.csv"));
            std::fs::write(&f, text).unwrap();
            let e = fit_force(&FitForceArgs {
                data: f.clone(),
                terms: "cubic".into(),
                actuation: None,
                out: dir.join("out"),
            })
            .unwrap_err();
            let msg = format!("{e:#}");
            assert!(msg.contains(want) && msg.contains(&f.display().to_string()), "{msg}");
        }
    }

    #[test]
    fn muscle_names_from_file_names() {
        assert_eq!(default_muscle_name(Path::new("data/muscle3_blocked_force.csv")), "m3");
        assert_eq!(default_muscle_name(Path::new("left_biceps.csv")), "left");
        assert_eq!(default_muscle_name(Path::new("muscle.csv")), "muscle");
    }

    #[test]
    fn levels_are_distinct_and_capped() {
        let v: Vec<f64> = (0..100).map(|k| (k % 11) as f64 * 5e3 + 1.0).collect();
        let l = levels(&v, 1e3, 8);
        assert_eq!(l.len(), 8);
        assert_eq!(l[0], 0.0);
        assert_eq!(*l.last().unwrap(), 50e3);
    }
}
