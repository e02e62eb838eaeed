//! `pamkit demo`: the main job on the built-in jumping robot, no arguments needed.
//!
//! The full pipeline of thesis ch. 5: plan the valve times for the thesis' 0.2 m jump — or, if
//! the robot cannot jump that high, the largest whole centimetre it can — by factor-graph
//! trajectory optimization, simulate the plan with hard valves, and write the plan, the
//! simulated trajectory, summary, plots and animation, plus the robot's description and the
//! static torques that hold the start crouch.

use super::dynamics::inverse_state;
use super::model::describe;
use super::plan::{HEIGHT_TOLERANCE, plan_with_bar, summary, write_plan};
use super::simulate::{SimulateArgs, build_job, run_and_write};
use crate::output::{OutDir, write_json};
use crate::robot_args::{build_state, load_robot};
use anyhow::{Context, Result, bail};
use clap::Args;
use pamkit::multibody::Workspace;
use pamkit::plan::jump::assemble::PlanSettings;
use pamkit::plan::jump::solve::{job_with_slots, planner_lm, simulate_windows};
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
    let out = OutDir::create("--out", &args.out)?;
    let robot = load_robot(None)?;
    let model = &robot.model;
    let mut ws = Workspace::new(model);
    let (model_json, _) = describe(model, &robot.source);
    let state = build_state(model, &mut ws, "crouch:60deg", "both", None)?;
    let hold = inverse_state(model, &mut ws, &state, &vec![0.0; model.nq], &robot.source, "both")?;
    let job = build_job(&SimulateArgs {
        robot: None,
        scenario: None,
        valves: None,
        schedule: None,
        source: None,
        actuation: None,
        out: args.out.clone(),
        force: false,
        end: None,
        time_limit: None,
    })?;
    println!(
        "pamkit demo — the built-in jumping robot ({} links, {:.3} kg), 60° crouch, tank at {:.0} kPa gauge",
        model.n_links(),
        model.total_mass(),
        (job.robot.actuation.source_pressure - job.robot.actuation.gas.atmosphere) * 1e-3
    );
    // The target: the thesis' 0.2 m jump (Figs. 5.6–5.8) if within 90 % of the jump with every
    // valve held open to the planning horizon, else the largest whole centimetre within it.
    let defaults = PlanSettings::default();
    let joints: Vec<String> = job.robot.actuation.actuators.iter().map(|a| a.name.clone()).collect();
    let open = simulate_windows(&job, &vec![(0.0, defaults.horizon); joints.len()])
        .context("simulating the valves held open")?
        .jump_height;
    let wanted = defaults.target_height;
    let target = if wanted <= 0.9 * open {
        println!(
            "planning the thesis' {wanted} m jump (Figs. 5.6–5.8; valves held open to {:.0} ms jump {open:.3} m)",
            defaults.horizon * 1e3
        );
        wanted
    } else {
        let t = (0.9 * open * 100.0).floor() / 100.0;
        println!(
            "a {wanted} m jump is out of reach (valves held open to {:.0} ms jump {open:.3} m): planning {t:.2} m instead",
            defaults.horizon * 1e3
        );
        t
    };
    let settings = PlanSettings {
        target_height: target,
        ..defaults
    };
    let plan = plan_with_bar(&job, &settings, planner_lm(40))?;
    let plan_dir = args.out.join("plan");
    write_plan(&plan, &joints, &job, &out.path("plan"))?;
    println!();
    print!("{}", summary(&plan, &joints, &job));
    if (plan.simulated_height - target).abs() > HEIGHT_TOLERANCE {
        bail!(
            "the plan for {target:.3} m simulates to {:.3} m: the planner did not converge",
            plan.simulated_height
        );
    }
    println!(
        "the plan goes to {}/ (plan.json, schedule.toml, planned_trajectory.csv, plots, and landing/: the plan run on to rest)\n\nsimulating the planned valve times with hard valves and the scenario's feet ({}):",
        plan_dir.display(),
        job.scenario.friction.describe()
    );
    let text = run_and_write(&job_with_slots(&job, &plan.graph.slots, &plan.windows)?, &out)?;
    write_json(&out.path("model.json"), &model_json)?;
    write_json(&out.path("crouch_hold.json"), &hold.json)?;
    out.commit()?;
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
