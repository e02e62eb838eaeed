//! `pamkit`: the command-line face of the pamkit library.

#![forbid(unsafe_code)]

mod commands;
mod output;
mod robot_args;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Model, simulate, plan and design robots driven by pneumatic artificial muscles.
#[derive(Parser)]
#[command(name = "pamkit", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run the main job on the built-in jumping robot and write the results to a folder.
    Demo(commands::demo::DemoArgs),
    /// Inspect robot descriptions (SDF/URDF).
    #[command(subcommand)]
    Model(commands::model::ModelCommand),
    /// Rigid-body dynamics of a robot in one pose.
    #[command(subcommand)]
    Dynamics(commands::dynamics::DynamicsCommand),
    /// Simulate one jump from a scenario: trajectory CSV, summary JSON, plots, animation.
    Simulate(commands::simulate::SimulateArgs),
    /// Plan a jump: a target height in, valve open/close times out (factor-graph trajectory
    /// optimization, thesis ch. 5), checked by simulation.
    Plan(commands::plan::PlanArgs),
    /// Design studies of the jumping robot (thesis ch. 6): sweeps and particle swarms.
    #[command(subcommand)]
    Design(commands::design::DesignCommand),
    /// Steady mass flow through the valve-to-muscle tube between two pressures.
    Flow(commands::flow::FlowArgs),
    /// Muscle pressure step response after the valve opens: CSV and SVG.
    Inflate(commands::inflate::InflateArgs),
    /// Linear cam moment arm and muscle displacement against joint angle: CSV and SVG.
    Cam(commands::cam::CamArgs),
    /// Camera calibration from checkerboard images; synthetic board sets.
    #[command(subcommand)]
    Camera(commands::camera::CameraCommand),
    /// Muscle force models.
    #[command(subcommand)]
    Muscle(commands::muscle::MuscleCommand),
    /// Calibration: fit force, volume and sensor models to bench data; the virtual bench.
    #[command(subcommand)]
    Calib(commands::calib::CalibCommand),
    /// Fire a valve schedule on the valve controller (the robot, or `pamkit rig emulate`) and
    /// record its pressure log.
    Run(commands::run::RunArgs),
    /// The valve controller's rig: its emulator.
    #[command(subcommand)]
    Rig(commands::rig::RigCommand),
    /// Estimation from muscle sensors: the 2-DOF arm's angles, torques and forces.
    #[command(subcommand)]
    Estimate(commands::estimate::EstimateCommand),
    /// Compare a measured time series with a simulated one: time offset, RMS errors, plots.
    Compare(commands::compare::CompareArgs),
    /// Fit model parameters (tendon stiffness, tube diameter, damping, …) to measured jumps,
    /// with confidence intervals; write the fitted actuation file.
    Identify(commands::identify::IdentifyArgs),
    /// Video: marker tracking (HSV windows, sub-pixel centroids), kinematics from the tracked
    /// markers (thesis §5.2), and synthetic videos of markers and of a simulated jump.
    #[command(subcommand)]
    Video(commands::video::VideoCommand),
}

/// Exit status of a program whose output pipe was closed: 128 + SIGPIPE, what a shell shows
/// for a writer the pipe stopped.
const BROKEN_PIPE_STATUS: i32 = 141;

/// A closed standard output (`pamkit … | head`) ends the program quietly, as it does any Unix
/// tool, instead of with the panic `println!` raises on a broken pipe.
fn quiet_on_broken_pipe() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let payload = info.payload();
        let message = payload
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| payload.downcast_ref::<&str>().copied())
            .unwrap_or("");
        if message.contains("Broken pipe") || message.contains("os error 32") {
            std::process::exit(BROKEN_PIPE_STATUS);
        }
        default(info);
    }));
}

fn main() -> ExitCode {
    quiet_on_broken_pipe();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Demo(a) => commands::demo::run(&a),
        Command::Model(c) => commands::model::run(&c),
        Command::Dynamics(c) => commands::dynamics::run(&c),
        Command::Flow(a) => commands::flow::run(&a),
        Command::Design(c) => commands::design::run(&c),
        Command::Simulate(a) => commands::simulate::run(&a),
        Command::Plan(a) => commands::plan::run(&a),
        Command::Inflate(a) => commands::inflate::run(&a),
        Command::Muscle(c) => commands::muscle::run(&c),
        Command::Cam(a) => commands::cam::run(&a),
        Command::Camera(c) => commands::camera::run(&c),
        Command::Calib(c) => commands::calib::run(&c),
        Command::Estimate(c) => commands::estimate::run(&c),
        Command::Run(a) => commands::run::run(&a),
        Command::Rig(c) => commands::rig::run(&c),
        Command::Compare(a) => commands::compare::run(&a),
        Command::Identify(a) => commands::identify::run(&a),
        Command::Video(c) => commands::video::run(&c),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let chain: Vec<String> = e.chain().map(|c| c.to_string()).collect();
            eprintln!("error: {}", chain.join(": "));
            ExitCode::from(2)
        }
    }
}
