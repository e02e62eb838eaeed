//! `pamkit estimate arm`: a 2-DOF arm's joint angles, end-effector position, joint torques
//! and end-effector forces from its muscles' optical sensors (thesis §3.2), with error tables
//! in the form of Tables 3.2–3.3 where the log has ground truth.

use crate::commands::calib::read_table;
use crate::output::{Csv, OutDir, write_atomic, write_json};
use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand};
use pamkit::calib::arm::Arm2Dof;
use pamkit::calib::arm_file::ARM_2DOF_TOML;
use pamkit::calib::calibration::parse_calibration;
use pamkit::calib::estimate::{
    ArmErrors, ArmEstimate, ArmLog, EstimateOptions, Smoothing, error_statistics, estimate_arm,
};
use pamkit::calib::filter::FirLowPass;
use pamkit::calib::stats::ErrorStats;
use pamkit::units::{self, Dimension};
use pamkit_report::{LegendPos, LinePlot, LineStyle, Series};
use serde_json::json;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Estimation commands.
#[derive(Subcommand)]
pub enum EstimateCommand {
    /// Joint angles, end-effector position, joint torques and end-effector forces of the
    /// 2-DOF arm from its muscles' sensor voltages.
    Arm(ArmArgs),
}

/// `pamkit estimate arm`.
#[derive(Args)]
pub struct ArmArgs {
    /// Arm logs (CSV): time_<unit>, <muscle>_length_V and <muscle>_pressure_V for the four
    /// muscles; optional trial, point, encoder1_deg/encoder2_deg (truth) and fx_N/fy_N (F/T sensor).
    #[arg(required = true)]
    pub logs: Vec<PathBuf>,
    /// Calibration file written by `pamkit calib fit-sensor`.
    #[arg(long)]
    pub calibration: PathBuf,
    /// Arm file (default: the built-in models/arm_2dof.toml).
    #[arg(long)]
    pub arm: Option<PathBuf>,
    /// Nominal-pose window at the start of each trial, used for baselining.
    #[arg(long, default_value = "5 s")]
    pub baseline: String,
    /// Moving-average half width for torques and forces, in samples (thesis: ±100; 0 = none).
    #[arg(long, default_value_t = 100)]
    pub smooth: usize,
    /// Smooth with a zero-delay FIR low-pass at this cut-off instead (thesis §3.1.2: 20th
    /// order, 10 Hz at 100 Hz sampling), e.g. "10 Hz" or 10.
    #[arg(long)]
    pub lowpass: Option<String>,
    /// FIR order for --lowpass (even).
    #[arg(long, default_value_t = 20)]
    pub fir_order: usize,
    /// Do not offset force estimates to the pre-tension in the nominal window.
    #[arg(long)]
    pub no_force_baseline: bool,
    /// Output folder.
    #[arg(long, default_value = "pamkit-out/estimate-arm")]
    pub out: PathBuf,
}

/// Run an estimation command.
pub fn run(cmd: &EstimateCommand) -> Result<()> {
    match cmd {
        EstimateCommand::Arm(a) => arm(a),
    }
}

/// Load the arm file, or the built-in one.
pub fn load_arm(path: &Option<PathBuf>) -> Result<Arm2Dof> {
    Ok(match path {
        Some(p) => {
            let text = std::fs::read_to_string(p).with_context(|| format!("cannot read {}", p.display()))?;
            Arm2Dof::from_toml_str(&text, &p.display().to_string())?
        }
        None => Arm2Dof::from_toml_str(ARM_2DOF_TOML, "models/arm_2dof.toml (built in)")?,
    })
}

fn arm(a: &ArmArgs) -> Result<()> {
    let out = OutDir::create("--out", &a.out)?;
    let arm = load_arm(&a.arm)?;
    let cal_text = std::fs::read_to_string(&a.calibration)
        .with_context(|| format!("cannot read calibration {}", a.calibration.display()))?;
    let cals = parse_calibration(&cal_text, &a.calibration.display().to_string())?;
    let baseline = units::parse(&a.baseline, Dimension::Time).map_err(|e| anyhow::anyhow!("--baseline: {e}"))?;
    if baseline <= 0.0 {
        bail!("--baseline: {:?} must be positive", a.baseline);
    }
    let smoothing = match &a.lowpass {
        None => Smoothing::MovingAverage(a.smooth),
        Some(text) => {
            let cutoff: f64 = text
                .trim()
                .trim_end_matches("Hz")
                .trim()
                .parse()
                .map_err(|_| anyhow::anyhow!("--lowpass: {text:?} is not a frequency: expected e.g. \"10 Hz\""))?;
            let sample_hz = sample_rate(&a.logs)?;
            Smoothing::LowPass(
                FirLowPass::design(a.fir_order, cutoff, sample_hz).map_err(|e| anyhow::anyhow!("--lowpass: {e}"))?,
            )
        }
    };
    let opt = EstimateOptions {
        baseline,
        smoothing: smoothing.clone(),
        baseline_forces: !a.no_force_baseline,
    };
    let mut position_table = String::from(
        "Table 3.2 — end-effector position error (cm)\nlog                          samples   max     avg    std\n",
    );
    let mut force_table = String::from(
        "Table 3.3 — torque (N·m) and force (N) error\nlog                          τ1 max  τ1 avg  τ2 max  τ2 avg  fx max  fx avg  fy max  fy avg\n",
    );
    let mut angle_table =
        String::from("Joint angle error (deg)\nlog                          q1 max  q1 avg  q2 max  q2 avg\n");
    let mut any_force = false;
    let mut summary = Vec::new();
    for path in &a.logs {
        let table = read_table(path)?;
        let log = ArmLog::from_table(&table, &arm)?;
        let est = estimate_arm(&arm, &cals, &log, &opt).with_context(|| format!("estimating {}", path.display()))?;
        let errs = error_statistics(&est, &log);
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "log".into());
        write_outputs(&out, &stem, &log, &est)?;
        if !est.singular_samples.is_empty() {
            eprintln!(
                "warning: {}: {} samples with the elbow within 0.06° of straight or folded: no end-effector force there (Eq. 3.2 is singular)",
                path.display(),
                est.singular_samples.len()
            );
        }
        let cell = |s: &Option<ErrorStats>, scale: f64| -> (String, String) {
            s.map_or(("—".into(), "—".into()), |s| {
                (format!("{:.3}", s.max * scale), format!("{:.3}", s.mean * scale))
            })
        };
        if let Some(p) = errs.position {
            let _ = writeln!(
                position_table,
                "{stem:<28} {:>7} {:>6.2} {:>6.2} {:>6.2}",
                errs.samples,
                p.max * 100.0,
                p.mean * 100.0,
                p.std_dev * 100.0
            );
            let (a1, b1) = cell(&errs.angles[0], 180.0 / std::f64::consts::PI);
            let (a2, b2) = cell(&errs.angles[1], 180.0 / std::f64::consts::PI);
            let _ = writeln!(angle_table, "{stem:<28} {a1:>7} {b1:>7} {a2:>7} {b2:>7}");
        }
        if est.true_force.is_some() && has_contact(&log) {
            any_force = true;
            let c: Vec<(String, String)> = [&errs.torque[0], &errs.torque[1], &errs.force[0], &errs.force[1]]
                .iter()
                .map(|s| cell(s, 1.0))
                .collect();
            let _ = writeln!(
                force_table,
                "{stem:<28} {:>6} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7}",
                c[0].0, c[0].1, c[1].0, c[1].1, c[2].0, c[2].1, c[3].0, c[3].1
            );
        }
        summary.push(errors_json(&stem, &errs, &est));
    }
    let mut text = position_table;
    text.push('\n');
    text.push_str(&angle_table);
    if any_force {
        text.push('\n');
        text.push_str(&force_table);
        let how = match &smoothing {
            Smoothing::LowPass(f) => format!("a zero-delay order-{} FIR low-pass", f.order()),
            Smoothing::MovingAverage(0) | Smoothing::None => "nothing".to_string(),
            Smoothing::MovingAverage(n) => format!("a ±{n}-sample moving average, as thesis §3.2.2"),
        };
        let _ = writeln!(text, "(torques and forces smoothed by {how})");
    }
    write_atomic(&out.path("errors.txt"), text.as_bytes())?;
    write_json(
        &out.path("errors.json"),
        &json!({ "calibration": a.calibration.display().to_string(), "logs": summary }),
    )?;
    out.commit()?;
    print!("{text}");
    println!(
        "wrote {}: errors.txt, errors.json and per log <log>_estimates.csv, <log>_path.svg, <log>_angles.svg (+ <log>_forces.svg with F/T data)",
        a.out.display()
    );
    Ok(())
}

/// The sampling rate of the first log, Hz (median time step), for designing the FIR.
fn sample_rate(logs: &[PathBuf]) -> Result<f64> {
    let t = read_table(&logs[0])?;
    let time = t.values("time", Dimension::Time)?;
    let mut dt: Vec<f64> = time.windows(2).map(|w| w[1] - w[0]).filter(|d| *d > 0.0).collect();
    if dt.is_empty() {
        bail!(
            "{}: cannot tell the sampling rate: time_s never increases",
            t.source_name
        );
    }
    dt.sort_by(f64::total_cmp);
    Ok(1.0 / dt[dt.len() / 2])
}

/// Whether the F/T sensor ever reads a force (a log without contact has no force truth to compare).
fn has_contact(log: &ArmLog) -> bool {
    log.force
        .as_ref()
        .is_some_and(|f| f[0].iter().chain(&f[1]).any(|v| v.abs() > 0.05))
}

fn stats_json(s: &Option<ErrorStats>, scale: f64) -> serde_json::Value {
    match s {
        Some(s) => {
            json!({"max": s.max * scale, "mean": s.mean * scale, "std_dev": s.std_dev * scale, "rmse": s.rmse * scale})
        }
        None => serde_json::Value::Null,
    }
}

fn errors_json(stem: &str, e: &ArmErrors, est: &ArmEstimate) -> serde_json::Value {
    let deg = 180.0 / std::f64::consts::PI;
    json!({
        "log": stem,
        "samples_compared": e.samples,
        "singular_samples": est.singular_samples.len(),
        "position_error_cm": stats_json(&e.position, 100.0),
        "joint1_angle_error_deg": stats_json(&e.angles[0], deg),
        "joint2_angle_error_deg": stats_json(&e.angles[1], deg),
        "joint1_torque_error_Nm": stats_json(&e.torque[0], 1.0),
        "joint2_torque_error_Nm": stats_json(&e.torque[1], 1.0),
        "fx_error_N": stats_json(&e.force[0], 1.0),
        "fy_error_N": stats_json(&e.force[1], 1.0),
    })
}

/// At most `n` evenly spaced samples.
fn every(n_samples: usize, n: usize) -> Vec<usize> {
    let step = (n_samples / n.max(1)).max(1);
    (0..n_samples).step_by(step).collect()
}

/// Write one log's `<stem>_estimates.csv` and plots into the staged output folder.
fn write_outputs(out: &OutDir, stem: &str, log: &ArmLog, est: &ArmEstimate) -> Result<()> {
    let deg = 180.0 / std::f64::consts::PI;
    let nan = f64::NAN;
    let mut csv = Csv::new(&[
        "time_s",
        "trial",
        "q1_deg",
        "q2_deg",
        "q1_true_deg",
        "q2_true_deg",
        "x_cm",
        "y_cm",
        "x_true_cm",
        "y_true_cm",
        "tau1_Nm",
        "tau2_Nm",
        "tau1_true_Nm",
        "tau2_true_Nm",
        "fx_N",
        "fy_N",
        "fx_true_N",
        "fy_true_N",
        "m1_contraction_mm",
        "m2_contraction_mm",
        "m3_contraction_mm",
        "m4_contraction_mm",
        "m1_force_N",
        "m2_force_N",
        "m3_force_N",
        "m4_force_N",
    ])
    // No truth without encoders or the F/T sensor, and no force at a singular elbow.
    .optional(&[
        "q1_true_deg",
        "q2_true_deg",
        "x_true_cm",
        "y_true_cm",
        "tau1_true_Nm",
        "tau2_true_Nm",
        "fx_N",
        "fy_N",
        "fx_true_N",
        "fy_true_N",
    ]);
    let get = |v: &Option<Vec<[f64; 2]>>, i: usize, d: usize| v.as_ref().map_or(nan, |v| v[i][d]);
    for i in 0..log.len() {
        let mut row = vec![
            log.time[i],
            log.trial[i],
            est.angles[i][0] * deg,
            est.angles[i][1] * deg,
            get(&est.true_angles, i, 0) * deg,
            get(&est.true_angles, i, 1) * deg,
            est.position[i][0] * 100.0,
            est.position[i][1] * 100.0,
            get(&est.true_position, i, 0) * 100.0,
            get(&est.true_position, i, 1) * 100.0,
            est.torque[i][0],
            est.torque[i][1],
            get(&est.true_torque, i, 0),
            get(&est.true_torque, i, 1),
            est.force[i][0],
            est.force[i][1],
            get(&est.true_force, i, 0),
            get(&est.true_force, i, 1),
        ];
        row.extend(est.contraction[i].iter().map(|c| c * 1e3));
        row.extend(est.muscle_force[i]);
        csv.push(row);
    }
    csv.write(&out.path(format!("{stem}_estimates.csv")))?;
    let idx = every(log.len(), 4000);
    let xy = |v: &[[f64; 2]]| {
        idx.iter()
            .map(|&i| (v[i][0] * 100.0, v[i][1] * 100.0))
            .collect::<Vec<_>>()
    };
    let mut path = LinePlot::new(&format!("End-effector position — {stem}"), "x (cm)", "y (cm)")
        .series(Series::new("estimated", xy(&est.position)).style(LineStyle::Markers));
    if let Some(t) = &est.true_position {
        path = path.series(Series::new("true (encoders)", xy(t)).style(LineStyle::Markers));
    }
    write_atomic(
        &out.path(format!("{stem}_path.svg")),
        path.legend(LegendPos::Best).to_svg().as_bytes(),
    )?;
    // Time series: the trials laid end to end on a sample-time axis.
    let t0 = log.time.first().copied().unwrap_or(0.0);
    let mut clock = Vec::with_capacity(log.len());
    let mut acc = 0.0;
    for i in 0..log.len() {
        if i > 0 {
            let dt = log.time[i] - log.time[i - 1];
            acc += if log.trial[i] == log.trial[i - 1] && dt > 0.0 {
                dt
            } else {
                0.01
            };
        }
        clock.push(acc + t0);
    }
    let series = |v: &[[f64; 2]], d: usize, scale: f64, label: &str, style: LineStyle| {
        Series::new(label, idx.iter().map(|&i| (clock[i], v[i][d] * scale)).collect()).style(style)
    };
    let mut angles = LinePlot::new(&format!("Joint angles — {stem}"), "time (s)", "angle (deg)")
        .series(series(&est.angles, 0, deg, "q1 estimated", LineStyle::Solid))
        .series(series(&est.angles, 1, deg, "q2 estimated", LineStyle::Solid));
    if let Some(t) = &est.true_angles {
        angles = angles
            .series(series(t, 0, deg, "q1 encoder", LineStyle::Dashed))
            .series(series(t, 1, deg, "q2 encoder", LineStyle::Dashed));
    }
    write_atomic(
        &out.path(format!("{stem}_angles.svg")),
        angles.legend(LegendPos::OutsideRight).to_svg().as_bytes(),
    )?;
    if let (Some(tf), true) = (&est.true_force, has_contact(log)) {
        let forces = LinePlot::new(&format!("End-effector force — {stem}"), "time (s)", "force (N)")
            .series(series(&est.force, 0, 1.0, "fx estimated", LineStyle::Solid))
            .series(series(&est.force, 1, 1.0, "fy estimated", LineStyle::Solid))
            .series(series(tf, 0, 1.0, "fx F/T sensor", LineStyle::Dashed))
            .series(series(tf, 1, 1.0, "fy F/T sensor", LineStyle::Dashed))
            .legend(LegendPos::OutsideRight);
        write_atomic(&out.path(format!("{stem}_forces.svg")), forces.to_svg().as_bytes())?;
    }
    Ok(())
}
