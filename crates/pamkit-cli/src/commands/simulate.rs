//! `pamkit simulate`: one jump from a scenario — trajectory CSV, summary JSON, plots in
//! the style of thesis Figs. 5.7–5.8 and 6.8–6.9, and a self-contained animation.

use crate::output::{OutDir, write_atomic, write_csv_text};
use anyhow::{Context, Result, anyhow, bail};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use pamkit::description::actuation::{
    JUMPING_ROBOT_ACTUATION, builtin_actuation, load_actuation_file, parse_actuation,
};
use pamkit::description::scenario::{
    DEFAULT_SCENARIO, FileRef, PlanRequest, parse_scenario, parse_schedule_file, parse_valve_windows, resolve_valves,
};
use pamkit::description::{load_robot_file, parse_sdf};
use pamkit::model::Robot;
use pamkit::plausibility::{self, Quantity};
use pamkit::robots::jumping;
use pamkit::sim::{
    EndCondition, Friction, JumpResult, LOADED_FRACTION, PreparedJump, SimWorkspace, budget, prepare, simulate_into,
    simulate_with_progress,
};
use pamkit::units::{self, Dimension};
use pamkit_outputs::{FileKind, jump_files, observations};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// `pamkit simulate`.
#[derive(Args)]
pub struct SimulateArgs {
    /// Scenario file (TOML); the built-in default jump when omitted.
    pub scenario: Option<PathBuf>,
    /// Valve windows `group=open:close`, e.g. `knee=0:0.15,hip=20ms:150ms` (group: a joint,
    /// a joint-name prefix or `all`; bare times in s). Overrides the scenario's valves.
    #[arg(long, allow_hyphen_values = true)]
    pub valves: Option<String>,
    /// A file with a `[valves]` table (same format as in scenarios), applied before `--valves`.
    #[arg(long)]
    pub schedule: Option<PathBuf>,
    /// Source tank pressure (plain kPa/psi are gauge), overriding the scenario.
    #[arg(long, allow_hyphen_values = true)]
    pub source: Option<String>,
    /// Actuation file (TOML), overriding the scenario's, e.g. one written by `pamkit calib fit-force`;
    /// or a built-in one: `builtin:jumping_robot`, `builtin:jumping_biarticular`, `builtin:jumping_stops`.
    #[arg(long)]
    pub actuation: Option<PathBuf>,
    /// Robot file (SDF or URDF with the pamkit contact extension), overriding the scenario's.
    #[arg(long)]
    pub robot: Option<PathBuf>,
    /// When the run stops: apex, landing (first touchdown), rest (at rest on its feet, fallen
    /// or the time limit) or time; overrides the scenario's `[end] condition`.
    #[arg(long)]
    pub end: Option<String>,
    /// Time limit, e.g. `1.5s` (bare numbers in s); overrides the scenario's.
    #[arg(long)]
    pub time_limit: Option<String>,
    /// Output folder.
    #[arg(long, default_value = "pamkit-out/simulate")]
    pub out: PathBuf,
    /// Run even when the run-size guard refuses it (more than 10⁷ steps or 1 GB of output).
    #[arg(long)]
    pub force: bool,
}

/// Run `pamkit simulate`.
pub fn run(a: &SimulateArgs) -> Result<()> {
    let job = build_job(a)?;
    let out = OutDir::create("--out", &a.out)?;
    let text = run_and_write(&job, &out).with_context(|| scenario_label(a))?;
    out.commit()?;
    print!("{text}");
    Ok(())
}

/// The scenario's name in messages: its path, or the built-in default's label.
fn scenario_label(a: &SimulateArgs) -> String {
    a.scenario
        .as_ref()
        .map_or("default scenario (built in)".to_string(), |p| p.display().to_string())
}

/// Read the scenario, robot and actuation, apply the command-line overrides, prepare, and
/// check the run's size (refused past the guard's limits unless `--force`).
pub fn build_job(a: &SimulateArgs) -> Result<PreparedJump> {
    Ok(build_job_and_request(a)?.0)
}

/// [`build_job`], with the scenario's `[plan]` request (for `pamkit plan`).
pub fn build_job_and_request(a: &SimulateArgs) -> Result<(PreparedJump, PlanRequest)> {
    let (text, name, dir) = scenario_source(a.scenario.as_deref())?;
    let file = parse_scenario(&text, &name)?;
    let resolve = |p: &Path| if p.is_relative() { dir.join(p) } else { p.to_path_buf() };
    let model = match (&a.robot, &file.robot) {
        (Some(p), _) => load_robot_file(p)?,
        (None, FileRef::Builtin) => parse_sdf(jumping::SDF, jumping::SDF_NAME)?,
        (None, FileRef::Path(p)) => load_robot_file(&resolve(p))?,
    };
    let actuation = match (&a.actuation, &file.actuation) {
        (Some(p), _) => match p.to_str().and_then(|s| s.strip_prefix("builtin:")) {
            Some(name) => builtin_actuation(name)?,
            None => load_actuation_file(p)?,
        },
        (None, FileRef::Builtin) => parse_actuation(JUMPING_ROBOT_ACTUATION, "models/jumping_robot.toml (built in)")?,
        (None, FileRef::Path(p)) => load_actuation_file(&resolve(p))?,
    };
    let robot = Robot::new(model, actuation).context("the robot file and the actuation file do not fit together")?;
    let mut keys = file.valves.clone();
    if let Some(path) = &a.schedule {
        let t = std::fs::read_to_string(path).with_context(|| format!("cannot read schedule {}", path.display()))?;
        keys.extend(parse_schedule_file(&t, &path.display().to_string())?);
    }
    if let Some(spec) = &a.valves {
        keys.extend(parse_valve_windows(spec).map_err(|e| anyhow!("--valves: {e}"))?);
    }
    let joints: Vec<&str> = robot.actuation.actuators.iter().map(|x| x.name.as_str()).collect();
    let mut scenario = file.scenario;
    scenario.valves = resolve_valves(&keys, &joints).map_err(|e| anyhow!("{name}: {e}"))?;
    if let Some(s) = &a.source {
        let p = units::parse(s, Dimension::Pressure).map_err(|e| anyhow!("--source: {e}"))?;
        if p < units::ATMOSPHERIC_PRESSURE {
            bail!("--source: {s:?} is below atmospheric pressure");
        }
        let p = plausibility::check(Quantity::SourcePressure, p).map_err(|e| anyhow!("--source: {s:?}: {e}"))?;
        scenario.source_pressure = Some(p);
    }
    if let Some(e) = &a.end {
        scenario.end =
            EndCondition::parse(e).ok_or_else(|| anyhow!("--end: {e:?}: expected apex, landing, rest or time"))?;
    }
    if let Some(t) = &a.time_limit {
        let limit = units::parse(t, Dimension::Time).map_err(|e| anyhow!("--time-limit: {e}"))?;
        if !(limit > 0.0 && limit.is_finite()) {
            bail!("--time-limit: {t:?} must be a positive time, e.g. 1.5s");
        }
        scenario.time_limit = limit;
    }
    let job = prepare(&robot, &scenario).with_context(|| name.clone())?;
    budget::estimate(&job)
        .check(a.force)
        .with_context(|| scenario_label(a))?;
    Ok((job, file.plan))
}

/// The scenario file's text, its name for messages and the folder its relative paths start
/// from (the built-in default scenario when `scenario` is `None`).
pub fn scenario_source(scenario: Option<&Path>) -> Result<(String, String, PathBuf)> {
    Ok(match scenario {
        Some(p) => (
            std::fs::read_to_string(p).with_context(|| format!("cannot read scenario {}", p.display()))?,
            p.display().to_string(),
            p.parent().map(Path::to_path_buf).unwrap_or_default(),
        ),
        None => (
            DEFAULT_SCENARIO.to_string(),
            "default scenario (built in)".to_string(),
            PathBuf::new(),
        ),
    })
}

/// Simulate, write every output into `out` (committed by the caller), and return the text
/// summary. The run's size is only warned about here: [`build_job`] has refused what the
/// guard refuses.
pub fn run_and_write(job: &PreparedJump, out: &OutDir) -> Result<String> {
    let robot = &job.robot;
    let size = budget::estimate(job);
    let mut warnings = size.check(true)?;
    warnings.extend(job.warnings());
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    let mut sw = SimWorkspace::new(robot);
    let started = std::time::Instant::now();
    let res = simulate_with_bar(job, &mut sw, size.is_slow())?;
    let elapsed = started.elapsed();
    if let Some(bad) = pamkit::sim::health::first_non_finite_summary(&res) {
        bail!("the run's summary holds a non-finite number, {bad}: nothing is written");
    }
    write_run(job, &res, elapsed.as_secs_f64(), &warnings, &|name| out.path(name))?;
    Ok(summary_text(robot, job, &res, out.target(), elapsed.as_secs_f64()))
}

/// Write a recorded run's files (trajectory.csv, summary.json, animation.html, plots) to
/// `path(name)`; `seconds` is its wall time.
pub fn write_run(
    job: &PreparedJump,
    res: &JumpResult,
    seconds: f64,
    warnings: &[String],
    path: &dyn Fn(&str) -> PathBuf,
) -> Result<()> {
    let obs = observations(job, res).map_err(|e| anyhow!("{e}"))?;
    for f in jump_files(job, res, &obs, seconds, warnings) {
        match f.kind {
            FileKind::Csv => write_csv_text(&path(f.name), &f.text)?,
            FileKind::Json | FileKind::Svg | FileKind::Html => write_atomic(&path(f.name), f.text.as_bytes())?,
        }
    }
    Ok(())
}

/// Simulate with recorded samples, behind a progress bar over simulated time when `slow`.
fn simulate_with_bar(job: &PreparedJump, sw: &mut SimWorkspace, slow: bool) -> Result<JumpResult> {
    let mut res = JumpResult::empty();
    if !slow {
        simulate_into(job, sw, true, &mut res)?;
        return Ok(res);
    }
    let limit_ms = (job.scenario.time_limit * 1e3).ceil() as u64;
    let pb = ProgressBar::new(limit_ms);
    pb.set_style(
        ProgressStyle::with_template("simulating [{bar:40}] {pos}/{len} ms simulated, ETA {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    let run = simulate_with_progress(job, sw, true, &mut res, &mut |t| pb.set_position((t * 1e3) as u64));
    pb.finish_and_clear();
    run?;
    Ok(res)
}

fn summary_text(robot: &Robot, job: &PreparedJump, res: &JumpResult, out: &Path, seconds: f64) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "jump of {} — ended at {} ({:.3} s)",
        robot.model.name,
        res.end.name(),
        res.end_time
    );
    if res.liftoff_time().is_none() {
        let _ = writeln!(s, "no liftoff");
    }
    for e in &res.events {
        let _ = writeln!(
            s,
            "  {} {} at {:.1} ms",
            robot.model.contacts[e.contact].name,
            e.kind.name(),
            e.time * 1e3
        );
    }
    if let Some(t) = res.apex_time {
        let _ = writeln!(s, "  apex at {:.1} ms", t * 1e3);
    }
    let _ = writeln!(
        s,
        "jump height {:.3} m (torso {:.3} m at its highest, standing {:.3} m); centre of mass rose {:.3} m",
        res.jump_height, res.max_root_height, robot.standing_height, res.com_rise
    );
    let _ = writeln!(
        s,
        "{:<8} {:>14} {:>12} {:>14}",
        "muscle", "peak kPa gauge", "peak force N", "peak torque N·m"
    );
    for (a, p) in robot.actuation.actuators.iter().zip(&res.peaks) {
        let _ = writeln!(
            s,
            "{:<8} {:>14.1} {:>12.1} {:>14.2}",
            a.name,
            p.pressure_gauge * 1e-3,
            p.force,
            p.torque
        );
    }
    let _ = writeln!(
        s,
        "air used {:.3} g of {:.3} g",
        res.air_used * 1e3,
        res.air_mass.0 * 1e3
    );
    friction_text(&mut s, robot, job, res);
    landing_text(&mut s, robot, res);
    let _ = writeln!(
        s,
        "integrator: {} steps ({} rejected), {} evaluations, {:.2} ms; pinned feet drifted at most {:.1e} m",
        res.stats.steps,
        res.stats.rejected,
        res.stats.evaluations,
        seconds * 1e3,
        res.max_contact_drift
    );
    let _ = writeln!(
        s,
        "wrote {0}/trajectory.csv, summary.json, animation.html and plots ({0}/*.svg)",
        out.display()
    );
    s
}

/// `x` (m) as printed to the millimetre, without a sign on a zero ("+0.000", not "-0.000").
fn shown_mm(x: f64) -> f64 {
    if x.abs() < 5e-4 { 0.0 } else { x }
}

/// Landing lines of the text summary: each flight (when one landed), each touchdown's impulse
/// and energy taken, and how the run ended once down.
fn landing_text(s: &mut String, robot: &Robot, res: &JumpResult) {
    if res.flights.iter().any(|f| f.touchdown.is_some()) {
        for (k, f) in res.flights.iter().enumerate() {
            let _ = write!(
                s,
                "flight {}: lifted off at {:.1} ms, highest at {:.1} ms (jump height {:.3} m)",
                k + 1,
                f.liftoff * 1e3,
                f.apex_time * 1e3,
                f.apex_height
            );
            let _ = match (f.touchdown, f.travel) {
                (Some(t), Some([x, y])) => writeln!(
                    s,
                    ", touched down at {:.1} ms with the torso {:+.3} m along x and {:+.3} m along y from its start",
                    t * 1e3,
                    shown_mm(x),
                    shown_mm(y)
                ),
                _ => writeln!(s, ", still in the air at the end"),
            };
        }
    }
    for i in &res.impacts {
        let _ = writeln!(
            s,
            "touchdown of {} at {:.1} ms: normal impulse {:.3} N·s, tangential {:.3} N·s{}; the impact took {:.3} J",
            robot.model.contacts[i.contact].name,
            i.time * 1e3,
            i.normal_impulse,
            i.tangential_impulse,
            if i.sliding { " (lands sliding)" } else { "" },
            i.energy_lost
        );
    }
    if let Some(outcome) = res.landing() {
        let _ = writeln!(
            s,
            "landing: {} at {:.3} s (torso {:.3} m high, tilted {:.1}°); peak normal force on a foot after touchdown {:.1} N",
            outcome.name(),
            res.end_time,
            res.end_root_height,
            res.end_tilt.to_degrees(),
            res.peak_landing_force
        );
    }
}

/// Friction lines of the text summary: the μ each foot needed while stuck and loaded, and how
/// far it slid (Coulomb), or the μ the pinned run would need.
fn friction_text(s: &mut String, robot: &Robot, job: &PreparedJump, res: &JumpResult) {
    let loaded = LOADED_FRACTION * 100.0;
    for (c, f) in robot.model.contacts.iter().zip(&res.feet) {
        let demand = if f.friction_demand > 0.0 {
            format!(
                "|F_t|/F_n up to {:.3} while stuck (at {:.1} ms, normal force above {loaded} % of the weight)",
                f.friction_demand,
                f.friction_demand_time * 1e3
            )
        } else {
            format!("never carried {loaded} % of the weight while stuck")
        };
        let _ = match job.scenario.friction {
            Friction::Pinned => {
                let warn = if f.slips(job.scenario.friction.check_coefficient()) {
                    " — more than the reference's μ = 0.9: a real foot would slide"
                } else {
                    ""
                };
                writeln!(s, "friction (pinned feet): {} {demand}{warn}", c.name)
            }
            Friction::Coulomb(mu) => writeln!(
                s,
                "friction (Coulomb μ = {mu}): {} {demand}; slid {:.2} mm in {:.1} ms ({:.1} ms while loaded)",
                c.name,
                f.slip_distance * 1e3,
                f.slip_time * 1e3,
                f.loaded_slip_time * 1e3
            ),
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pamkit_report::browser_test::{chromium_available, load};

    /// End to end: the real default jump's animation, opened in headless Chromium, draws
    /// the five links, and moving the scrubber changes the frame drawn, with no script errors.
    #[test]
    fn simulated_jump_animation_draws_and_scrubs_in_chromium() {
        if !chromium_available("simulated_jump_animation_draws_and_scrubs_in_chromium") {
            return;
        }
        let dir = std::env::temp_dir().join(format!("pamkit-e2e-anim-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let job = build_job(&SimulateArgs {
            robot: None,
            scenario: None,
            valves: None,
            schedule: None,
            source: None,
            actuation: None,
            out: dir.clone(),
            force: false,
            end: None,
            time_limit: None,
        })
        .unwrap();
        let out = OutDir::create("--out", &dir).unwrap();
        run_and_write(&job, &out).unwrap();
        out.commit().unwrap();
        let page = dir.join("animation.html");
        let start = load(&dir, &page, "e2e-start", "frame=0");
        let scrubbed = load(&dir, &page, "e2e-scrub", "scrub=300");
        assert_eq!(start["data-segments"], "5", "{start:?}");
        assert_eq!(scrubbed["data-frame"], "300", "{scrubbed:?}");
        assert_ne!(
            start["data-checksum"], scrubbed["data-checksum"],
            "the scrubbed frame must differ"
        );
        std::fs::remove_dir_all(&dir).ok();
    }
}
