//! `pamkit rig emulate`: the valve controller in software on a pseudo-terminal, so `pamkit run`
//! works end to end without hardware.

use crate::commands::simulate::{SimulateArgs, build_job};
use crate::output::{stop_on_ctrl_c_saying, stop_requested};
use anyhow::{Context, Result, anyhow, bail};
use clap::{Args, Subcommand};
use pamkit::units::{self, ATMOSPHERIC_PRESSURE, Dimension};
use pamkit_firmware::Config;
use pamkit_rig::emulator::Emulator;
use pamkit_rig::plant::{Plant, SensorModel};
#[cfg(unix)]
use serialport::SerialPort;
use std::io::Write;
use std::path::PathBuf;
use std::time::Duration;

/// `pamkit rig`.
#[derive(Subcommand)]
pub enum RigCommand {
    /// Play the valve controller on a pseudo-terminal: the firmware core on a simulated clock,
    /// with the pamkit simulator as the plant. Prints the device path for `pamkit run --port`.
    Emulate(EmulateArgs),
}

/// `pamkit rig emulate`.
#[derive(Args)]
pub struct EmulateArgs {
    /// Scenario file: the robot, actuation, start pose, tank and friction the plant simulates;
    /// the built-in default when omitted.
    pub scenario: Option<PathBuf>,
    /// Actuation file (TOML), overriding the scenario's.
    #[arg(long)]
    pub actuation: Option<PathBuf>,
    /// Robot file (SDF or URDF with the pamkit contact extension), overriding the scenario's.
    #[arg(long)]
    pub robot: Option<PathBuf>,
    /// Standard deviation of the pressure sensors' noise (gauge).
    #[arg(long, default_value = "1 kPa", allow_hyphen_values = true)]
    pub noise: String,
    /// Seed of the sensor noise.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Any sensor above this gauge pressure vents every muscle.
    #[arg(long, default_value = "90 psi", allow_hyphen_values = true)]
    pub pressure_limit: String,
    /// The emulated serial line's rate, bits/s (8N1, like the board's UART; 0 for unlimited,
    /// like USB CDC). At 115,200 baud 1 kHz of five sensors uses about 84 % of the line; what
    /// a slower line cannot carry is dropped by the controller and counted.
    #[arg(long, default_value_t = 115_200)]
    pub baud: u32,
    /// Exit after one fired run has ended.
    #[arg(long)]
    pub once: bool,
}

/// Run `pamkit rig …`.
pub fn run(c: &RigCommand) -> Result<()> {
    match c {
        RigCommand::Emulate(a) => emulate(a),
    }
}

fn emulate(a: &EmulateArgs) -> Result<()> {
    let gauge = |flag: &str, s: &str| -> Result<f64> {
        let p = units::parse(s, Dimension::Pressure).map_err(|e| anyhow!("{flag}: {e}"))? - ATMOSPHERIC_PRESSURE;
        if p < 0.0 {
            bail!("{flag}: {s:?} is below zero gauge: expected a positive pressure such as \"1 kPa\"");
        }
        Ok(p)
    };
    let noise = gauge("--noise", &a.noise)?;
    let limit = gauge("--pressure-limit", &a.pressure_limit)?;
    let job = build_job(&SimulateArgs {
        robot: a.robot.clone(),
        scenario: a.scenario.clone(),
        valves: None,
        schedule: None,
        source: None,
        actuation: a.actuation.clone(),
        out: PathBuf::from("."),
        force: true,
        end: None,
        time_limit: None,
    })?;
    let valves = job.robot.actuation.actuators.len();
    let plant = Plant::new(
        job,
        SensorModel {
            noise_pa: noise,
            seed: a.seed,
            ..SensorModel::default()
        },
    )
    .map_err(|e| anyhow!(e))?;
    let config = Config {
        pressure_limit_pa: limit.round().min(f64::from(i32::MAX)) as i32,
        ..Config::new(valves as u8)
    };
    serve_on_pty(
        Emulator::new(config, plant).with_baud(Some(a.baud)),
        valves,
        noise,
        limit,
        a.once,
    )
}

/// Serve `emulator` on a new pseudo-terminal, printing its path first.
#[cfg(unix)]
fn serve_on_pty(mut emulator: Emulator, valves: usize, noise: f64, limit: f64, once: bool) -> Result<()> {
    let (mut master, slave) = serialport::TTYPort::pair().context("cannot create a pseudo-terminal")?;
    master
        .set_timeout(Duration::from_millis(1))
        .context("cannot set the pseudo-terminal's timeout")?;
    let path = slave
        .name()
        .ok_or_else(|| anyhow!("the pseudo-terminal has no device path"))?;
    println!("{path}");
    println!(
        "emulated valve controller: {valves} valves, {} sensors, noise {:.2} kPa, limit {:.0} kPa; Ctrl-C to stop",
        valves + 1,
        noise * 1e-3,
        limit * 1e-3
    );
    std::io::stdout().flush()?;
    stop_on_ctrl_c_saying("stopping the emulator");
    emulator
        .serve(&mut master, &stop_requested, once, &mut |line| {
            println!("{line}");
            let _ = std::io::stdout().flush();
        })
        .context("the emulator's pseudo-terminal")?;
    drop(slave);
    Ok(())
}

/// Pseudo-terminals are a Unix facility.
#[cfg(not(unix))]
fn serve_on_pty(_: Emulator, _: usize, _: f64, _: f64, _: bool) -> Result<()> {
    bail!("pamkit rig emulate needs a pseudo-terminal (Linux or macOS)")
}
