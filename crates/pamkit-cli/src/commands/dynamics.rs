//! `pamkit dynamics forward|inverse`: accelerations, torques and ground reaction
//! forces of a robot in one pose.

use crate::robot_args::{State, build_state, load_robot, parse_accelerations, parse_torques};
use anyhow::Result;
use clap::{Args, Subcommand};
use pamkit::multibody::{
    ContactKind, Model, Workspace, com_acceleration, constrained_forward_dynamics, contact_inverse_dynamics,
    forward_acceleration, pin_normals, point_acceleration,
};
use pamkit::spatial::angular;
use serde_json::{Value, json};
use std::fmt::Write as _;
use std::path::PathBuf;

/// Forward or inverse dynamics.
#[derive(Subcommand)]
pub enum DynamicsCommand {
    /// Joint accelerations and ground reaction forces from joint torques.
    Forward(ForwardArgs),
    /// Joint torques and ground reaction forces that produce given joint accelerations.
    Inverse(InverseArgs),
}

/// Arguments shared by forward and inverse dynamics.
#[derive(Args)]
pub struct StateArgs {
    /// Robot description (SDF or URDF); the built-in jumping robot when omitted.
    pub file: Option<PathBuf>,
    /// Pose: `crouch:60deg`, `home`, or joint angles `knee_r=120deg,hip_r=-60deg,...` (unnamed joints 0, bare numbers in rad).
    #[arg(long, default_value = "crouch:60deg")]
    pub pose: String,
    /// Joint rates `knee_r=1.5,...` in rad/s (or `deg/s`); the torso's velocity follows from the held contacts.
    #[arg(long)]
    pub velocities: Option<String>,
    /// Held contacts: both, left, right, none, or contact names.
    #[arg(long, default_value = "both")]
    pub contact: String,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// `pamkit dynamics forward`.
#[derive(Args)]
pub struct ForwardArgs {
    #[command(flatten)]
    pub state: StateArgs,
    /// Joint torques `knee_r=2N·m,hip_r=-1,...` (bare numbers in N·m); unnamed joints 0.
    #[arg(long)]
    pub torques: Option<String>,
}

/// `pamkit dynamics inverse`.
#[derive(Args)]
pub struct InverseArgs {
    #[command(flatten)]
    pub state: StateArgs,
    /// Joint accelerations `knee_r=3,...` in rad/s² (or `deg/s^2`); unnamed joints 0.
    #[arg(long)]
    pub accelerations: Option<String>,
}

/// Run a dynamics command.
pub fn run(cmd: &DynamicsCommand) -> Result<()> {
    let (args, result) = match cmd {
        DynamicsCommand::Forward(a) => (&a.state, forward(&a.state, a.torques.as_deref())?),
        DynamicsCommand::Inverse(a) => (&a.state, inverse(&a.state, a.accelerations.as_deref())?),
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&result.json)?);
    } else {
        print!("{}", result.text);
    }
    Ok(())
}

/// A dynamics result as JSON and as a readable table.
pub struct DynamicsReport {
    /// Machine-readable result.
    pub json: Value,
    /// Human-readable result.
    pub text: String,
}

/// Forward dynamics of the state described by `args` under `torques`.
pub fn forward(args: &StateArgs, torques: Option<&str>) -> Result<DynamicsReport> {
    let robot = load_robot(args.file.as_deref())?;
    let model = &robot.model;
    let mut ws = Workspace::new(model);
    let state = build_state(model, &mut ws, &args.pose, &args.contact, args.velocities.as_deref())?;
    let tau = parse_torques(model, torques)?;
    forward_state(model, &mut ws, &state, &tau, &robot.source, &args.contact)
}

/// Forward dynamics of an already-built state.
pub fn forward_state(
    model: &Model,
    ws: &mut Workspace,
    state: &State,
    tau: &[f64],
    source: &str,
    contact: &str,
) -> Result<DynamicsReport> {
    let qdd = constrained_forward_dynamics(model, ws, &state.config, &state.v, tau, &state.contacts)?.clone();
    let lambda: Vec<f64> = ws.contact_force.iter().take(ws.contact_rows).copied().collect();
    Ok(report(
        model,
        ws,
        state,
        qdd.as_slice(),
        tau,
        &lambda,
        source,
        contact,
        "forward",
    ))
}

/// Inverse dynamics of the state described by `args` for `accelerations`.
pub fn inverse(args: &StateArgs, accelerations: Option<&str>) -> Result<DynamicsReport> {
    let robot = load_robot(args.file.as_deref())?;
    let model = &robot.model;
    let mut ws = Workspace::new(model);
    let state = build_state(model, &mut ws, &args.pose, &args.contact, args.velocities.as_deref())?;
    let acc = parse_accelerations(model, accelerations)?;
    inverse_state(model, &mut ws, &state, &acc, &robot.source, &args.contact)
}

/// Inverse dynamics of an already-built state.
pub fn inverse_state(
    model: &Model,
    ws: &mut Workspace,
    state: &State,
    acc: &[f64],
    source: &str,
    contact: &str,
) -> Result<DynamicsReport> {
    let sol = contact_inverse_dynamics(model, ws, &state.config, &state.v, acc, &state.contacts)?;
    let mut tau = vec![0.0; model.nv];
    for k in 0..model.nq {
        tau[model.v_of_q(k)] = sol.joint_torque[k];
    }
    Ok(report(
        model,
        ws,
        state,
        sol.qdd.as_slice(),
        &tau,
        sol.contact_force.as_slice(),
        source,
        contact,
        "inverse",
    ))
}

/// A value for a table: rounding noise below the printed precision shows as 0, not −0.
fn shown(x: f64) -> f64 {
    if x.abs() < 5e-5 { 0.0 } else { x }
}

#[allow(clippy::too_many_arguments)]
fn report(
    model: &Model,
    ws: &mut Workspace,
    state: &State,
    qdd: &[f64],
    tau: &[f64],
    lambda: &[f64],
    source: &str,
    contact: &str,
    kind: &str,
) -> DynamicsReport {
    forward_acceleration(model, ws, &state.config, &state.v, qdd);
    let root = 0;
    let root_name = &model.links[root].name;
    let com_root = model.links[root].inertia.com;
    let a_root = point_acceleration(&ws.pose[root], &ws.twist[root], &ws.accel[root], &com_root);
    let alpha_root = ws.pose[root].rot * angular(&ws.accel[root]);
    let a_com = com_acceleration(model, ws);
    let names = model.q_names();
    let mut joints = serde_json::Map::new();
    let mut text = String::new();
    let title = if kind == "forward" {
        "forward dynamics"
    } else {
        "inverse dynamics"
    };
    let _ = writeln!(text, "{title}: {} ({source})", model.name);
    let _ = writeln!(text, "pose: {}   held contacts: {contact}", state.pose_label);
    let _ = writeln!(
        text,
        "\n{:<12} {:>14} {:>16} {:>14}",
        "joint", "angle (deg)", "accel (rad/s²)", "torque (N·m)"
    );
    for (k, name) in names.iter().enumerate() {
        let iv = model.v_of_q(k);
        joints.insert(
            name.to_string(),
            json!({"angle_rad": state.config.q[k], "rate_rad_s": state.v[iv], "acceleration_rad_s2": qdd[iv], "torque_N_m": tau[iv]}),
        );
        let _ = writeln!(
            text,
            "{name:<12} {:>14.3} {:>16.4} {:>14.4}",
            shown(state.config.q[k].to_degrees()),
            shown(qdd[iv]),
            shown(tau[iv])
        );
    }
    let _ = writeln!(text, "\n{root_name} (root) acceleration, world frame:");
    let _ = writeln!(
        text,
        "  linear, at its centre of mass (m/s²): x {:>10.4}  y {:>10.4}  z {:>10.4}",
        shown(a_root.x),
        shown(a_root.y),
        shown(a_root.z)
    );
    let _ = writeln!(
        text,
        "  angular (rad/s²):                    x {:>10.4}  y {:>10.4}  z {:>10.4}",
        shown(alpha_root.x),
        shown(alpha_root.y),
        shown(alpha_root.z)
    );
    let _ = writeln!(
        text,
        "robot centre of mass acceleration (m/s²): x {:>10.4}  y {:>10.4}  z {:>10.4}",
        shown(a_com.x),
        shown(a_com.y),
        shown(a_com.z)
    );
    let mut grf = serde_json::Map::new();
    if !state.contacts.is_empty() {
        let _ = writeln!(
            text,
            "\nground reaction on the robot (N, world): {:>10} {:>12} {:>10} {:>10}",
            "normal z", "tangential x", "lateral y", "|t|/n"
        );
    }
    let mut r = 0;
    for &c in &state.contacts {
        let ct = &model.contacts[c];
        let f = [lambda[r], lambda[r + 1], lambda[r + 2]];
        let ratio = if f[2].abs() > 1e-12 {
            (f[0].hypot(f[1])) / f[2]
        } else {
            f64::INFINITY
        };
        let mut entry = json!({"normal_N": f[2], "tangential_x_N": f[0], "lateral_y_N": f[1]});
        if let ContactKind::Pin { axis } = ct.kind {
            let (e1, e2) = pin_normals(&axis);
            entry["pin_moments_N_m"] = json!([
                {"axis": [e1.x, e1.y, e1.z], "moment": lambda[r + 3]},
                {"axis": [e2.x, e2.y, e2.z], "moment": lambda[r + 4]}
            ]);
        }
        grf.insert(ct.name.clone(), entry);
        let _ = writeln!(
            text,
            "  {:<38} {:>10.4} {:>12.4} {:>10.4} {:>10.3}",
            ct.name,
            shown(f[2]),
            shown(f[0]),
            shown(f[1]),
            ratio
        );
        r += ct.kind.rows();
    }
    let json = json!({
        "command": format!("dynamics {kind}"),
        "model": model.name,
        "source": source,
        "pose": state.pose_label,
        "contact": contact,
        "joints": joints,
        "root_link": root_name,
        "root_com_acceleration_m_s2": [a_root.x, a_root.y, a_root.z],
        "root_angular_acceleration_rad_s2": [alpha_root.x, alpha_root.y, alpha_root.z],
        "com_acceleration_m_s2": [a_com.x, a_com.y, a_com.z],
        "ground_reaction_N": grf,
    });
    DynamicsReport { json, text }
}
