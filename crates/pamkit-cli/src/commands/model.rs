//! `pamkit model show`: what a robot description contains.

use crate::robot_args::load_robot;
use anyhow::Result;
use clap::{Args, Subcommand};
use pamkit::multibody::{ContactKind, JointKind, Model, Workspace, contact_mobility, forward_kinematics};
use serde_json::{Value, json};
use std::fmt::Write as _;
use std::path::PathBuf;

/// Model inspection commands.
#[derive(Subcommand)]
pub enum ModelCommand {
    /// Links, joints, masses, total mass, standing height and degrees of freedom.
    Show(ShowArgs),
}

/// `pamkit model show`.
#[derive(Args)]
pub struct ShowArgs {
    /// Robot description (SDF or URDF); the built-in jumping robot when omitted.
    pub file: Option<PathBuf>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Run a model command.
pub fn run(cmd: &ModelCommand) -> Result<()> {
    match cmd {
        ModelCommand::Show(a) => {
            let robot = load_robot(a.file.as_deref())?;
            let (json, text) = describe(&robot.model, &robot.source);
            if a.json {
                println!("{}", serde_json::to_string_pretty(&json)?);
            } else {
                print!("{text}");
            }
            Ok(())
        }
    }
}

/// A description of `model` as JSON and as a readable listing.
pub fn describe(model: &Model, source: &str) -> (Value, String) {
    let mut ws = Workspace::new(model);
    let home = model.neutral();
    forward_kinematics(model, &mut ws, &home);
    let mut t = String::new();
    let _ = writeln!(t, "model {} ({source})", model.name);
    let _ = writeln!(
        t,
        "\n{:<10} {:>9} {:>26} {:>34}",
        "link", "mass (kg)", "centre of mass (m, link)", "inertia diag at COM (kg·m²)"
    );
    let mut links = Vec::new();
    for l in &model.links {
        let c = l.inertia.com;
        let i = l.inertia.inertia_com;
        let _ = writeln!(
            t,
            "{:<10} {:>9.4} {:>8.4} {:>8.4} {:>8.4}   {:>10.3e} {:>10.3e} {:>10.3e}",
            l.name,
            l.inertia.mass,
            c.x,
            c.y,
            c.z,
            i[(0, 0)],
            i[(1, 1)],
            i[(2, 2)]
        );
        links.push(json!({"name": l.name, "mass_kg": l.inertia.mass, "com_m": [c.x, c.y, c.z],
            "inertia_kg_m2": [[i[(0,0)], i[(0,1)], i[(0,2)]], [i[(1,0)], i[(1,1)], i[(1,2)]], [i[(2,0)], i[(2,1)], i[(2,2)]]]}));
    }
    let _ = writeln!(
        t,
        "\n{:<14} {:<10} {:<18} {:>18} {:>22}",
        "joint", "type", "parent → child", "axis (child)", "limits"
    );
    let mut joints = Vec::new();
    for (i, j) in model.joints.iter().enumerate() {
        let parent = model.parent[i].map_or("world", |p| model.links[p].name.as_str());
        let child = &model.links[i].name;
        let axis = if matches!(j.kind, JointKind::Revolute | JointKind::Prismatic) {
            format!("({:.0}, {:.0}, {:.0})", j.axis.x, j.axis.y, j.axis.z)
        } else {
            "-".into()
        };
        let unit = if j.kind == JointKind::Prismatic { "m" } else { "°" };
        let conv = |x: f64| {
            if j.kind == JointKind::Prismatic {
                x
            } else {
                x.to_degrees()
            }
        };
        let limits = j.limits.map_or("-".to_string(), |l| {
            format!("[{:.1}, {:.1}] {unit}", conv(l.lower), conv(l.upper))
        });
        let _ = writeln!(
            t,
            "{:<14} {:<10} {:<18} {:>18} {:>22}",
            j.name,
            j.kind.name(),
            format!("{parent} → {child}"),
            axis,
            limits
        );
        joints.push(json!({"name": j.name, "type": j.kind.name(), "parent": parent, "child": child,
            "axis": [j.axis.x, j.axis.y, j.axis.z],
            "limits": j.limits.map(|l| json!({"lower": l.lower, "upper": l.upper, "effort": if l.effort.is_finite() { json!(l.effort) } else { Value::Null }, "velocity": if l.velocity.is_finite() { json!(l.velocity) } else { Value::Null }}))}));
    }
    let mut contacts = Vec::new();
    if !model.contacts.is_empty() {
        let _ = writeln!(
            t,
            "\n{:<10} {:<10} {:<6} {:>26}",
            "contact", "link", "type", "point (m, link)"
        );
    }
    for c in &model.contacts {
        let kind = match c.kind {
            ContactKind::Point => "point",
            ContactKind::Pin { .. } => "pin",
        };
        let _ = writeln!(
            t,
            "{:<10} {:<10} {:<6} {:>8.4} {:>8.4} {:>8.4}",
            c.name, model.links[c.link].name, kind, c.point.x, c.point.y, c.point.z
        );
        contacts.push(json!({"name": c.name, "link": model.links[c.link].name, "type": kind, "point_m": [c.point.x, c.point.y, c.point.z]}));
    }
    let total = model.total_mass();
    let root = &model.links[0].name;
    // Height of the root above the lowest contact in the home pose (the standing height).
    let ground = model
        .contacts
        .iter()
        .map(|c| ws.pose[c.link].transform_point(&c.point).z)
        .fold(f64::INFINITY, f64::min);
    let standing = if ground.is_finite() {
        Some(ws.pose[0].trans.z - ground)
    } else {
        None
    };
    let all: Vec<usize> = (0..model.contacts.len()).collect();
    let held_dof = contact_mobility(model, &mut ws, &home, &all);
    let _ = writeln!(t, "\ntotal mass: {total:.3} kg");
    if let Some(h) = standing {
        let _ = writeln!(t, "standing {root} height (home pose, above the contacts): {h:.3} m");
    }
    let base = if model.is_floating() { "6 floating base + " } else { "" };
    let _ = writeln!(t, "degrees of freedom: {} ({base}{} joints)", model.nv, model.nq);
    if !all.is_empty() {
        let _ = writeln!(t, "degrees of freedom with every contact held: {held_dof}");
    }
    let json = json!({
        "model": model.name, "source": source, "links": links, "joints": joints, "contacts": contacts,
        "total_mass_kg": total, "standing_root_height_m": standing, "root_link": root,
        "floating_base": model.is_floating(), "dof": model.nv, "dof_all_contacts_held": held_dof,
    });
    (json, t)
}
