//! Robot, pose, contact and joint-value arguments shared by the commands.

use anyhow::{Context, Result, anyhow, bail};
use pamkit::multibody::{
    Configuration, JointKind, Model, Workspace, ground_anchors, place_on_anchors, root_velocity_for_contacts,
};
use pamkit::robots::jumping;
use pamkit::units::{self, Dimension};
use std::path::Path;

/// A robot model and where it came from.
pub struct LoadedRobot {
    /// The model.
    pub model: Model,
    /// File name, or the built-in robot's name.
    pub source: String,
}

/// Load `file`, or the built-in jumping robot when none is given.
pub fn load_robot(file: Option<&Path>) -> Result<LoadedRobot> {
    match file {
        Some(path) => {
            let model = pamkit::description::load_robot_file(path)?;
            Ok(LoadedRobot {
                model,
                source: path.display().to_string(),
            })
        }
        None => Ok(LoadedRobot {
            model: jumping::model().context("the built-in jumping robot failed to load")?,
            source: jumping::SDF_NAME.to_string(),
        }),
    }
}

/// Which contacts are held: `both` (all), `left`/`right` (names ending `_l`/`_r`),
/// `none`, or a comma-separated list of contact names.
pub fn parse_contacts(model: &Model, spec: &str) -> Result<Vec<usize>> {
    let pick = |suffix: &str| -> Result<Vec<usize>> {
        let v: Vec<usize> = (0..model.contacts.len())
            .filter(|&c| model.contacts[c].name.ends_with(suffix))
            .collect();
        if v.is_empty() {
            bail!("--contact: this model has no contact whose name ends in \"{suffix}\"");
        }
        Ok(v)
    };
    match spec.trim() {
        "both" | "all" => Ok((0..model.contacts.len()).collect()),
        "none" | "flight" => Ok(Vec::new()),
        "left" => pick("_l"),
        "right" => pick("_r"),
        list => list
            .split(',')
            .map(|n| {
                let n = n.trim();
                model.contact_index(n).ok_or_else(|| {
                    anyhow!(
                        "--contact: \"{n}\" is neither both, left, right, none nor a contact of this model ({})",
                        model
                            .contacts
                            .iter()
                            .map(|c| c.name.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                })
            })
            .collect(),
    }
}

/// Parse `name=value,name=value` pairs with `parse_value` turning each value into SI.
pub fn parse_assignments(
    flag: &str,
    spec: &str,
    mut parse_value: impl FnMut(&str, &str) -> Result<f64>,
) -> Result<Vec<(String, f64)>> {
    let mut out = Vec::new();
    for item in spec.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let (name, value) = item
            .split_once('=')
            .ok_or_else(|| anyhow!("{flag}: \"{item}\" should be name=value, e.g. knee_r=30deg"))?;
        let (name, value) = (name.trim(), value.trim());
        let x = parse_value(name, value).with_context(|| format!("{flag}: {name}"))?;
        out.push((name.to_string(), x));
    }
    Ok(out)
}

/// Index in `Configuration::q` of the 1-DOF joint `name`, with a helpful error.
pub fn joint_q_index(model: &Model, flag: &str, name: &str) -> Result<usize> {
    model.joint_index(name).and_then(|j| model.q_index[j]).ok_or_else(|| {
        anyhow!(
            "{flag}: \"{name}\" is not a moving joint of this model (joints: {})",
            model.q_names().join(", ")
        )
    })
}

/// A joint rate or acceleration: a number in rad/s (m/s), or with a deg/s (deg/s²) suffix.
fn parse_rate(value: &str, order: i32) -> Result<f64> {
    let (unit_rad, unit_deg) = if order == 1 {
        ("rad/s", "deg/s")
    } else {
        ("rad/s^2", "deg/s^2")
    };
    let v = value.trim();
    let (num, scale) = if let Some(n) = v
        .strip_suffix(unit_deg)
        .or_else(|| v.strip_suffix(&unit_deg.replace("^2", "²")))
    {
        (n, std::f64::consts::PI / 180.0)
    } else if let Some(n) = v
        .strip_suffix(unit_rad)
        .or_else(|| v.strip_suffix(&unit_rad.replace("^2", "²")))
    {
        (n, 1.0)
    } else {
        (v, 1.0)
    };
    let x = units::parse(num.trim(), Dimension::Dimensionless).map_err(|_| {
        anyhow!("\"{value}\" is not a rate: expected a number in {unit_rad} (or m/s for a slider), or with {unit_deg}")
    })?;
    Ok(x * scale)
}

/// A robot state ready for dynamics: configuration, velocity and the held contacts.
pub struct State {
    /// Configuration (root placed on the ground anchors).
    pub config: Configuration,
    /// Velocity, root twist solved from the held contacts.
    pub v: Vec<f64>,
    /// Indices of held contacts.
    pub contacts: Vec<usize>,
    /// Human description of the pose.
    pub pose_label: String,
}

/// Build the state from `--pose`, `--contact` and `--velocities`.
pub fn build_state(
    model: &Model,
    ws: &mut Workspace,
    pose: &str,
    contact: &str,
    velocities: Option<&str>,
) -> Result<State> {
    let contacts = parse_contacts(model, contact)?;
    let pose = pose.trim();
    let (mut config, pose_label) =
        if let Some(angle) = pose.strip_prefix("crouch:").or_else(|| pose.strip_prefix("crouch=")) {
            let th = units::parse_angle(angle).with_context(|| "--pose crouch")?;
            (
                jumping::crouch(model, ws, th)?,
                format!("crouch {:.1}°", th.to_degrees()),
            )
        } else if pose == "home" || pose == "standing" {
            (model.neutral(), "home (all joints 0)".to_string())
        } else {
            let mut c = model.neutral();
            for (name, x) in parse_assignments("--pose", pose, |name, value| {
                joint_q_index(model, "--pose", name)?;
                let kind = model.joint_index(name).map(|j| model.joints[j].kind);
                Ok(match kind {
                    Some(JointKind::Prismatic) => units::parse_length(value)?,
                    _ => units::parse_angle(value)?,
                })
            })? {
                let k = joint_q_index(model, "--pose", &name)?;
                c.q[k] = x;
            }
            (c, pose.to_string())
        };
    if model.is_floating() && !model.contacts.is_empty() {
        let anchors = ground_anchors(model, ws);
        let place_on: Vec<usize> = if contacts.is_empty() {
            (0..model.contacts.len()).collect()
        } else {
            contacts.clone()
        };
        let miss = place_on_anchors(model, ws, &mut config, &place_on, &anchors);
        if !contacts.is_empty() && miss > 1e-6 {
            bail!(
                "--pose {pose}: with the torso level this pose leaves a held contact {miss:.4} m from its ground point; \
                 use a pose that keeps the held feet on the ground (e.g. crouch:60deg) or hold fewer contacts (--contact left|right|none)"
            );
        }
    }
    let mut v = vec![0.0; model.nv];
    if let Some(spec) = velocities {
        for (name, x) in parse_assignments("--velocities", spec, |_, value| parse_rate(value, 1))? {
            let k = joint_q_index(model, "--velocities", &name)?;
            v[model.v_of_q(k)] = x;
        }
    }
    let miss = root_velocity_for_contacts(model, ws, &config, &mut v, &contacts);
    if miss > 1e-9 * (1.0 + v.iter().fold(0.0_f64, |a, b| a.max(b.abs()))) {
        bail!(
            "--velocities: these joint rates move a held contact (by {miss:.3e} m/s) whatever the torso does; give rates the closed chain allows or hold fewer contacts"
        );
    }
    Ok(State {
        config,
        v,
        contacts,
        pose_label,
    })
}

/// Parse `--torques knee_r=2N·m,...` into a generalised-force vector (root entries 0).
pub fn parse_torques(model: &Model, spec: Option<&str>) -> Result<Vec<f64>> {
    let mut tau = vec![0.0; model.nv];
    if let Some(spec) = spec {
        for (name, x) in parse_assignments("--torques", spec, |_, value| {
            Ok(units::parse(value, Dimension::Torque)?)
        })? {
            let k = joint_q_index(model, "--torques", &name)?;
            tau[model.v_of_q(k)] = x;
        }
    }
    Ok(tau)
}

/// Parse `--accelerations knee_r=3,...` (rad/s², or deg/s²) into joint accelerations in q order.
pub fn parse_accelerations(model: &Model, spec: Option<&str>) -> Result<Vec<f64>> {
    let mut a = vec![0.0; model.nq];
    if let Some(spec) = spec {
        for (name, x) in parse_assignments("--accelerations", spec, |_, value| parse_rate(value, 2))? {
            let k = joint_q_index(model, "--accelerations", &name)?;
            a[k] = x;
        }
    }
    Ok(a)
}
