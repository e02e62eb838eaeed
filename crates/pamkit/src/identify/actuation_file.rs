//! The fitted model as an actuation file: the input file with the fitted values in place, so
//! `pamkit simulate --actuation` runs the identified model.

use toml::{Table, Value};

use super::parameter::IdParameter;
use crate::sim::PreparedJump;

/// The actuation file `source` (TOML text, named `source_name` in errors) with every fitted
/// parameter of `params` set to `values`, for every actuator (`fitted` is the job with them
/// applied, for the springs). Comments are not kept; `header` starts the file as comments.
/// A valve delay is not part of an actuation file and is left out.
pub fn fitted_actuation_toml(
    source: &str,
    source_name: &str,
    params: &[IdParameter],
    values: &[f64],
    fitted: &PreparedJump,
    header: &str,
) -> Result<String, String> {
    let mut root: Table = source.parse().map_err(|e| format!("{source_name}: {e}"))?;
    for (&p, &x) in params.iter().zip(values) {
        match p {
            IdParameter::TendonStiffness => set_default(&mut root, "tendon_stiffness", format!("{x:.6e} N/m")),
            IdParameter::Damping => {
                // As `apply`: a second muscle on a joint keeps its own damping, written out.
                let mut seen: Vec<String> = Vec::new();
                for (a, fit) in actuators(&mut root).zip(&fitted.robot.actuation.actuators) {
                    let joint = a.get("joint").and_then(Value::as_str).unwrap_or("").to_string();
                    if seen.contains(&joint) {
                        let own = format!("{:.6e} N·m·s/rad", fit.loads.damping);
                        a.insert("damping".into(), Value::String(own));
                    } else {
                        seen.push(joint);
                    }
                }
                set_default_for_first(&mut root, "damping", format!("{x:.6e} N·m·s/rad"));
            }
            IdParameter::TubeDiameter => {
                if let Some(t) = table(&mut root, "tube") {
                    t.insert("inner_diameter".into(), Value::String(format!("{x:.6e} m")));
                }
                for a in actuators(&mut root) {
                    if let Some(Value::Table(t)) = a.get_mut("tube") {
                        t.remove("inner_diameter");
                    }
                }
            }
            IdParameter::SpringScale => {
                for act in &fitted.robot.actuation.actuators {
                    let k = act.loads.spring_stiffness;
                    for a in actuators(&mut root) {
                        let name = a.get("name").or_else(|| a.get("joint")).and_then(Value::as_str);
                        if name == Some(act.name.as_str())
                            && let Some(Value::Table(s)) = a.get_mut("spring")
                        {
                            s.insert("stiffness".into(), Value::String(format!("{k:.6e} N·m/rad")));
                        }
                    }
                }
                if let Some(Value::Table(d)) = root.get_mut("defaults")
                    && let Some(Value::Table(s)) = d.get_mut("spring")
                    && let Some(k) = fitted
                        .robot
                        .actuation
                        .actuators
                        .first()
                        .map(|a| a.loads.spring_stiffness)
                {
                    s.insert("stiffness".into(), Value::String(format!("{k:.6e} N·m/rad")));
                }
            }
            IdParameter::ValveDelay => {}
        }
    }
    let body = toml::to_string(&root).map_err(|e| format!("cannot write the fitted actuation: {e}"))?;
    let mut out: String = header.lines().map(|l| format!("# {l}\n")).collect();
    out.push('\n');
    out.push_str(&body);
    Ok(out)
}

/// `[defaults] key = value`, and no actuator overriding it but a joint's second and later ones.
fn set_default_for_first(root: &mut Table, key: &str, value: String) {
    if let Some(t) = table(root, "defaults") {
        t.insert(key.into(), Value::String(value));
    }
    let mut seen: Vec<String> = Vec::new();
    for a in actuators(root) {
        let joint = a.get("joint").and_then(Value::as_str).unwrap_or("").to_string();
        if !seen.contains(&joint) {
            a.remove(key);
            seen.push(joint);
        }
    }
}

/// `[defaults] key = value`, and no actuator overriding it.
fn set_default(root: &mut Table, key: &str, value: String) {
    if let Some(t) = table(root, "defaults") {
        t.insert(key.into(), Value::String(value));
    }
    for a in actuators(root) {
        a.remove(key);
    }
}

/// The table `key` of `root`, made (or replacing a non-table) if need be.
fn table<'a>(root: &'a mut Table, key: &str) -> Option<&'a mut Table> {
    let v = root
        .entry(key.to_string())
        .or_insert_with(|| Value::Table(Table::new()));
    if !v.is_table() {
        *v = Value::Table(Table::new());
    }
    v.as_table_mut()
}

fn actuators(root: &mut Table) -> impl Iterator<Item = &mut Table> {
    let list: &mut [Value] = match root.get_mut("actuator") {
        Some(Value::Array(a)) => a.as_mut_slice(),
        _ => &mut [],
    };
    list.iter_mut().filter_map(|v| match v {
        Value::Table(t) => Some(t),
        _ => None,
    })
}
