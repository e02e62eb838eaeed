//! `pamkit demo`: the main job on the built-in jumping robot, no arguments needed.
//!
//! Until the simulator exists this shows the robot and the dynamics of its crouch:
//! the collapse with no muscle torque, and the torques that hold the crouch still.

use super::dynamics::{forward_state, inverse_state};
use super::model::describe;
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
    #[arg(long, default_value = "pamkit-out/demo")]
    pub out: PathBuf,
    /// Crouch angle of the example pose.
    #[arg(long, default_value = "60deg")]
    pub crouch: String,
}

/// Run the demo.
pub fn run(args: &DemoArgs) -> Result<()> {
    let robot = load_robot(None)?;
    let model = &robot.model;
    let mut ws = Workspace::new(model);
    let (model_json, model_text) = describe(model, &robot.source);
    println!("{model_text}");
    let pose = format!("crouch:{}", args.crouch);
    let state = build_state(model, &mut ws, &pose, "both", None)?;
    let collapse = forward_state(model, &mut ws, &state, &vec![0.0; model.nv], &robot.source, "both")?;
    println!("— With no muscle torque the crouch collapses —\n{}", collapse.text);
    let hold = inverse_state(model, &mut ws, &state, &vec![0.0; model.nq], &robot.source, "both")?;
    println!(
        "— Minimum-norm joint torques that hold the crouch still —\n{}",
        hold.text
    );
    write_json(&args.out.join("model.json"), &model_json)?;
    write_json(&args.out.join("crouch_collapse.json"), &collapse.json)?;
    write_json(&args.out.join("crouch_hold.json"), &hold.json)?;
    println!(
        "wrote {}/{{model,crouch_collapse,crouch_hold}}.json",
        args.out.display()
    );
    Ok(())
}
