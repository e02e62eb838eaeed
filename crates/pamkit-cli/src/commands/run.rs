//! `pamkit run`: fire a valve schedule on the valve controller (the real robot, or `pamkit rig
//! emulate`) and record its pressure log (thesis §5.2, with the schedule on the controller's
//! own timer).

use crate::commands::compare::{report, write_comparison};
use crate::commands::simulate::{SimulateArgs, build_job};
use crate::output::{Csv, OutDir, stop_on_ctrl_c_saying, stop_requested, write_atomic, write_json};
use anyhow::{Context, Result, anyhow, bail};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use pamkit::compare::{Column, Comparison, Settings, TimeSeries, compare};
use pamkit::sim::outputs::{Column as TrajectoryColumn, trajectory_table};
use pamkit::sim::{PreparedJump, SimWorkspace, simulate};
use pamkit::units::{self, Dimension};
use pamkit_outputs::observations;
use pamkit_report::{LinePlot, LineStyle, Series};
use pamkit_rig::{ChannelMap, ControllerInfo, RunRecord, RunStatus, Session, schedule_events};
use pamkit_wire::{Event, MAX_SAMPLE_HZ};
use serde_json::json;
use std::io::BufRead;
use std::path::PathBuf;
use std::sync::mpsc;
use std::time::Duration;

/// `pamkit run`.
#[derive(Args)]
pub struct RunArgs {
    /// Serial port of the valve controller (e.g. /dev/ttyACM0, or the path `pamkit rig emulate` prints).
    #[arg(long)]
    pub port: String,
    /// Valve schedule (a `[valves]` table, e.g. `pamkit plan`'s schedule.toml).
    #[arg(long)]
    pub schedule: PathBuf,
    /// Scenario file naming the robot and actuation whose muscles the channels drive (channel i
    /// = actuator i); the built-in robot when omitted.
    pub scenario: Option<PathBuf>,
    /// Actuation file (TOML), overriding the scenario's.
    #[arg(long)]
    pub actuation: Option<PathBuf>,
    /// Robot file (SDF or URDF with the pamkit contact extension), overriding the scenario's.
    #[arg(long)]
    pub robot: Option<PathBuf>,
    /// Pressure sampling rate, Hz (the thesis samples at 100 Hz; at most 1000).
    #[arg(long, default_value_t = 100)]
    pub sample_rate: u16,
    /// Report raw pressures instead of the thesis' 20-tap low-pass FIR (10 Hz cutoff), which
    /// delays them by 9.5 samples (95 ms at 100 Hz).
    #[arg(long)]
    pub no_filter: bool,
    /// Delay between the fire command and the schedule's time zero (the log starts at fire).
    #[arg(long, default_value = "100 ms", allow_hyphen_values = true)]
    pub delay: String,
    /// Upload and arm (the controller validates the schedule), then disarm without firing.
    #[arg(long)]
    pub dry_run: bool,
    /// Fire without asking for confirmation.
    #[arg(long)]
    pub yes: bool,
    /// Baud rate (the emulator and USB CDC ignore it).
    #[arg(long, default_value_t = 115_200)]
    pub baud: u32,
    /// Output folder.
    #[arg(long, default_value = "pamkit-out/run")]
    pub out: PathBuf,
}

/// Run `pamkit run`.
pub fn run(a: &RunArgs) -> Result<()> {
    if a.sample_rate == 0 || a.sample_rate > MAX_SAMPLE_HZ {
        bail!("--sample-rate: {} Hz: expected 1 to {MAX_SAMPLE_HZ} Hz", a.sample_rate);
    }
    let delay = units::parse(&a.delay, Dimension::Time).map_err(|e| anyhow!("--delay: {e}"))?;
    if !(0.0..=10.0).contains(&delay) {
        bail!("--delay: {:?}: expected 0 to 10 s", a.delay);
    }
    let out = if a.dry_run {
        None
    } else {
        Some(OutDir::create("--out", &a.out)?)
    };
    let job = build_job(&SimulateArgs {
        robot: a.robot.clone(),
        scenario: a.scenario.clone(),
        valves: None,
        schedule: Some(a.schedule.clone()),
        source: None,
        actuation: a.actuation.clone(),
        out: a.out.clone(),
        force: true,
        end: None,
        time_limit: None,
    })?;
    let map = ChannelMap::of(&job.robot);
    let events = schedule_events(&job.robot).with_context(|| a.schedule.display().to_string())?;
    let port = serialport::new(&a.port, a.baud)
        .timeout(Duration::from_millis(10))
        .open()
        .with_context(|| format!("cannot open the serial port {}", a.port))?;
    let _ = port.clear(serialport::ClearBuffer::Input);
    let mut session = Session::new(port, a.port.clone());
    let info = session.hello()?;
    check_controller(&info, &map, &events)?;
    session.upload(&events)?;
    session.arm(a.sample_rate, !a.no_filter)?;
    print!("{}", schedule_text(&a.port, &info, &map, &events));
    let Some(out) = out else {
        session.hello()?;
        println!("dry run: the controller accepted and armed the schedule; disarmed without firing");
        return Ok(());
    };
    if !a.yes && !confirm(&mut session, &a.port)? {
        session.hello()?;
        bail!("not fired: the schedule was disarmed (answer y to fire, or pass --yes)");
    }
    stop_on_ctrl_c_saying("aborting: the controller vents every muscle");
    let pb = ProgressBar::new_spinner();
    pb.set_style(ProgressStyle::with_template("{spinner} {msg}").unwrap_or_else(|_| ProgressStyle::default_spinner()));
    let tank = map.joints.len();
    let record = session.fire(
        info,
        a.sample_rate,
        (delay * 1e6).round() as u32,
        &stop_requested,
        &mut |p| {
            pb.set_message(format!(
                "t = {:+.3} s · {} samples · tank {:.0} kPa",
                p.time_s,
                p.samples,
                f64::from(p.last.pressures_pa[tank]) * 1e-3
            ));
            pb.tick();
        },
    )?;
    pb.finish_and_clear();
    write_run(&record, &map, a, &out)?;
    let compared = compare_with_simulation(&job, &record, &map, &out);
    out.commit()?;
    println!("{}", record.status.describe());
    println!("{}", link_text(&record, a.baud));
    match compared {
        Ok(c) => print!("{}", report(&c, &a.out.join("compare"))),
        Err(e) => eprintln!("warning: the log was not compared with the simulation: {e:#}"),
    }
    match &record.status {
        RunStatus::Done { .. } => Ok(()),
        RunStatus::LostLink { .. } => bail!(
            "{}: {} (the controller vents every muscle {} ms after the last heartbeat by itself); what arrived is in {}",
            a.port,
            record.status.describe(),
            Session::<std::fs::File>::watchdog_ms(),
            a.out.display()
        ),
        _ => bail!(
            "the run did not finish ({}); what arrived is in {}",
            record.status.describe(),
            a.out.display()
        ),
    }
}

/// The run's share of the serial line, in words.
fn link_text(record: &RunRecord, baud: u32) -> String {
    let rate = record.run_bytes as f64 / record.run_seconds.max(1e-9);
    match record.link_utilisation(baud) {
        Some(u) => format!(
            "link: {} bytes in {:.2} s ({:.0} B/s, {:.0} % of {baud} baud 8N1)",
            record.run_bytes,
            record.run_seconds,
            rate,
            100.0 * u
        ),
        None => format!("link: {} bytes", record.run_bytes),
    }
}

/// The controller must drive every muscle and store the whole schedule.
fn check_controller(info: &ControllerInfo, map: &ChannelMap, events: &[Event]) -> Result<()> {
    let need = map.joints.len();
    if usize::from(info.valves) < need || usize::from(info.sensors) < need + 1 {
        bail!(
            "the controller drives {} valves with {} pressure sensors; the robot has {need} muscles (and a tank sensor)",
            info.valves,
            info.sensors
        );
    }
    if events.len() > usize::from(info.max_events) {
        bail!(
            "the schedule has {} valve events; the controller stores at most {}",
            events.len(),
            info.max_events
        );
    }
    Ok(())
}

/// What is about to be fired, one line per channel.
fn schedule_text(port: &str, info: &ControllerInfo, map: &ChannelMap, events: &[Event]) -> String {
    let mut s = format!(
        "controller on {port}: protocol {}, {} valves, {} sensors; schedule armed ({} events):\n",
        info.protocol,
        info.valves,
        info.sensors,
        events.len()
    );
    for (c, joint) in map.joints.iter().enumerate() {
        let list: Vec<String> = events
            .iter()
            .filter(|e| usize::from(e.channel) == c)
            .map(|e| {
                format!(
                    "{} at {:.3} ms",
                    pamkit_rig::channels::valve_action(e.state).name(),
                    f64::from(e.t_us) * 1e-3
                )
            })
            .collect();
        s.push_str(&format!("  channel {c} ({joint}): {}\n", list.join(", ")));
    }
    s
}

/// Ask on the terminal, keeping the controller's watchdog fed while the person decides.
fn confirm<P: std::io::Read + std::io::Write>(session: &mut Session<P>, port: &str) -> Result<bool> {
    eprint!("fire on {port}? The muscles inflate from the tank. Type y and Enter to fire: ");
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let mut line = String::new();
        let _ = std::io::stdin().lock().read_line(&mut line);
        let _ = tx.send(line);
    });
    let mut answer = None;
    session.keep_alive_until(&mut || {
        if let Ok(line) = rx.try_recv() {
            answer = Some(line);
        }
        answer.is_some()
    })?;
    Ok(answer.is_some_and(|l| matches!(l.trim(), "y" | "Y" | "yes")))
}

/// The log against a simulation of the same schedule (thesis Table 5.2: pressure RMS per
/// muscle, at the offset that aligns them best), written into `compare/`.
fn compare_with_simulation(
    job: &PreparedJump,
    record: &RunRecord,
    map: &ChannelMap,
    out: &OutDir,
) -> Result<Comparison> {
    let mut sw = SimWorkspace::new(&job.robot);
    let res = simulate(job, &mut sw, true).context("simulating the schedule")?;
    let obs = observations(job, &res).map_err(|e| anyhow!(e))?;
    let table = trajectory_table(&job.robot, &obs);
    let mut time = Vec::new();
    let mut columns = Vec::new();
    for (name, col) in table {
        match (name.as_str(), col) {
            ("time_s", TrajectoryColumn::Numbers(v)) => time = v,
            (_, TrajectoryColumn::Numbers(values)) => columns.push(Column { name, values }),
            _ => {}
        }
    }
    let simulated = TimeSeries::new("the simulation of the schedule", time, columns)?;
    let (header, rows) = record.log_table(map);
    let measured = TimeSeries::new(
        "pressure_log.csv",
        rows.iter().map(|r| r[0]).collect(),
        header
            .iter()
            .enumerate()
            .skip(1)
            .map(|(k, name)| Column {
                name: name.clone(),
                values: rows.iter().map(|r| r[k]).collect(),
            })
            .collect(),
    )?;
    let settings = Settings {
        columns: Some(vec!["*_pressure_kPa".into()]),
        ..Settings::default()
    };
    let c = compare(&measured, &simulated, &settings)?;
    write_comparison(&c, &measured, &simulated, out, "compare")?;
    Ok(c)
}

/// Write `pressure_log.csv`, `schedule.toml` (a copy of the fired schedule), `run.json` and
/// `pressure_log.svg` into `out`.
fn write_run(record: &RunRecord, map: &ChannelMap, a: &RunArgs, out: &OutDir) -> Result<()> {
    let (header, rows) = record.log_table(map);
    let mut csv = Csv::with_header(header.clone());
    for r in rows.iter().cloned() {
        csv.push(r);
    }
    csv.write(&out.path("pressure_log.csv"))?;
    // The schedule beside its log, so the folder is a jump `pamkit identify --jumps` reads.
    let schedule =
        std::fs::read(&a.schedule).with_context(|| format!("cannot read schedule {}", a.schedule.display()))?;
    write_atomic(&out.path("schedule.toml"), &schedule)?;
    let (samples, dropped) = match record.status {
        RunStatus::Done { samples, dropped } => (Some(samples), Some(dropped)),
        _ => (None, None),
    };
    let t0 = record.t0_us.unwrap_or(0) as i64;
    let switches: Vec<serde_json::Value> = record
        .switches
        .iter()
        .map(|s| {
            json!({
                "time_s": (s.t_us as i64 - t0) as f64 * 1e-6,
                "joint": map.joints.get(usize::from(s.channel)),
                "state": pamkit_rig::channels::valve_action(s.state).name(),
            })
        })
        .collect();
    write_json(
        &out.path("run.json"),
        &json!({
            "port": a.port,
            "schedule": a.schedule.display().to_string(),
            "status": record.status.name(),
            "status_text": record.status.describe(),
            "protocol": record.info.protocol,
            "valves": record.info.valves,
            "sensors": record.info.sensors,
            "sample_rate_Hz": record.sample_hz,
            "filtered": !a.no_filter,
            "t0_us": record.t0_us,
            "samples_received": record.samples.len(),
            "samples_taken": samples,
            "samples_dropped": dropped,
            "channels": map.joints,
            "pressure_step_Pa": f64::from(record.info.scale.step_mpa) * 1e-3,
            "valve_switches": switches,
            "link": {
                "bad_frames": record.link.bad_frames,
                "frames_lost": record.link.frames_lost,
                "retries": record.link.retries,
                "run_bytes": record.run_bytes,
                "run_s": record.run_seconds,
                "baud": a.baud,
                "utilisation": record.link_utilisation(a.baud),
            },
        }),
    )?;
    let mut plot = LinePlot::new(
        &format!("Measured pressures — {} ({})", a.port, record.status.name()),
        "time after the schedule's time zero (s, controller clock)",
        "pressure (kPa gauge)",
    );
    for (k, name) in map.pressure_columns().iter().enumerate() {
        let pts = rows.iter().map(|r| (r[0], r[k + 1])).collect();
        let series = Series::new(name.trim_end_matches("_pressure_kPa"), pts);
        plot = plot.series(if k == map.joints.len() {
            series.style(LineStyle::Dashed)
        } else {
            series
        });
    }
    write_atomic(&out.path("pressure_log.svg"), plot.to_svg().as_bytes())
}
