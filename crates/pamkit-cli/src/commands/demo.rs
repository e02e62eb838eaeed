//! `pamkit demo`: the main job on the built-in jumping robot, no arguments needed.
//!
//! Simulates the default jump (60° crouch, valves open 0–150 ms from a 65 psi tank) and
//! writes its trajectory, summary, plots and animation, plus the robot's description and
//! the static torques that hold the start crouch.

use super::dynamics::inverse_state;
use super::model::describe;
use super::simulate::{SimulateArgs, build_job, run_and_write};
use crate::output::write_json;
use crate::robot_args::{build_state, load_robot};
use anyhow::Result;
use clap::Args;
use pamkit::multibody::Workspace;
use std::path::PathBuf;

/// `pamkit demo`.
#[derive(Args)]
pub struct DemoArgs {
    /// Output folder.
    #[arg(long, default_value = "pamkit-out")]
    pub out: PathBuf,
}

/// Run the demo.
pub fn run(args: &DemoArgs) -> Result<()> {
    let robot = load_robot(None)?;
    let model = &robot.model;
    let mut ws = Workspace::new(model);
    let (model_json, _) = describe(model, &robot.source);
    let state = build_state(model, &mut ws, "crouch:60deg", "both", None)?;
    let hold = inverse_state(model, &mut ws, &state, &vec![0.0; model.nq], &robot.source, "both")?;
    let job = build_job(&SimulateArgs {
        scenario: None,
        valves: None,
        schedule: None,
        source: None,
        actuation: None,
        out: args.out.clone(),
    })?;
    println!(
        "pamkit demo — the built-in jumping robot ({} links, {:.3} kg) jumps from a 60° crouch,\nevery valve open from 0 to 150 ms, tank at {:.0} kPa gauge\n",
        model.n_links(),
        model.total_mass(),
        (job.robot.actuation.source_pressure - job.robot.actuation.gas.atmosphere) * 1e-3
    );
    let text = run_and_write(&job, &args.out)?;
    write_json(&args.out.join("model.json"), &model_json)?;
    write_json(&args.out.join("crouch_hold.json"), &hold.json)?;
    print!("{text}");
    println!(
        "also wrote {0}/model.json and {0}/crouch_hold.json (torques that hold the start crouch)",
        args.out.display()
    );
    println!(
        "open {}/animation.html in a browser to watch the jump",
        args.out.display()
    );
    Ok(())
}
