//! `pamkit`: the command-line face of the pamkit library.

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
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Demo(a) => commands::demo::run(&a),
        Command::Model(c) => commands::model::run(&c),
        Command::Dynamics(c) => commands::dynamics::run(&c),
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
