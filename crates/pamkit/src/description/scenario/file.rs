//! The scenario file (TOML): which robot, its start pose, the valve schedules, the source
//! pressure, the integrator and when to stop. Quantities are strings with units; a bare
//! number is SI. Errors name the file, the key and the value.

use super::{DEFAULT_FRICTION, EndCondition, Friction, IntegratorChoice, Scenario, StartPose};
use crate::plausibility::{Quantity, check};
use crate::pneumatics::{ValveAction, ValveEvent, ValveSchedule};
use crate::units::{self, Dimension};
use toml::{Table, Value};

/// The built-in default scenario (`models/default_scenario.toml`).
pub const DEFAULT_SCENARIO: &str = include_str!("../../../../../models/default_scenario.toml");

/// Most trajectory rows a scenario may ask for (time limit / output interval).
pub const MAX_OUTPUT_ROWS: f64 = 1e6;

/// A problem in a scenario file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{source_name}: {key}: {message}")]
pub struct ScenarioError {
    /// File name or label.
    pub source_name: String,
    /// Dotted key, e.g. `valves.knee_r[1].at`.
    pub key: String,
    /// What is wrong and what was expected.
    pub message: String,
}

/// Where a robot or actuation file comes from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FileRef {
    /// The built-in jumping robot's file.
    Builtin,
    /// A path (relative paths are relative to the scenario file's folder).
    Path(std::path::PathBuf),
}

/// A parsed scenario: files, valve schedules by key (joint name, joint-name prefix such as
/// `knee`, or `all`), and the rest of the settings.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioFile {
    /// Robot description (SDF/URDF).
    pub robot: FileRef,
    /// Actuation file (TOML).
    pub actuation: FileRef,
    /// Valve schedules as written, resolved against the robot by [`resolve_valves`].
    pub valves: Vec<(String, ValveSchedule)>,
    /// Everything else; its `valves` are filled by [`resolve_valves`].
    pub scenario: Scenario,
    /// What `pamkit plan` plans from this scenario when its options do not say (`[plan]`).
    pub plan: PlanRequest,
}

/// A scenario's `[plan]` table: the target and maneuver `pamkit plan` uses when its command
/// line gives none.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PlanRequest {
    /// Target jump height (apex torso height above standing), m.
    pub height: Option<f64>,
    /// Maneuver name, one of [`MANEUVERS`].
    pub maneuver: Option<String>,
    /// A forward jump's horizontal torso travel from its start to the first touchdown, m
    /// (world +x; negative toward −x).
    pub distance: Option<f64>,
    /// A land goal's deadline: the jump at rest and upright by this time, s (`land = "1.5 s"`).
    pub land: Option<f64>,
    /// A double jump's second flight height, m (`second = "0.1 m"`).
    pub second: Option<f64>,
}

/// The maneuvers a `[plan]` table may name (those of `pamkit plan --maneuver`): the factor
/// graph's, then the double jump, which is searched by simulation.
pub const MANEUVERS: [&str; 4] = ["squat", "countermovement", "forward", "double-jump"];

/// The `[plan]` table (absent: nothing requested).
fn plan_request(v: Option<&Value>, source_name: &str) -> Result<PlanRequest, ScenarioError> {
    let err = |key: &str, message: String| error_at(source_name, key, message);
    let Some(v) = v else {
        return Ok(PlanRequest::default());
    };
    let t = v.as_table().ok_or_else(|| err("plan", "must be a table".into()))?;
    let keys = ["height", "maneuver", "distance", "land", "second"];
    if let Some(k) = t.keys().find(|k| !keys.contains(&k.as_str())) {
        return Err(err(&format!("plan.{k}"), crate::keys::unknown_key(k, &keys)));
    }
    let positive_height = |key: &str| -> Result<Option<f64>, ScenarioError> {
        let Some(v) = t.get(key) else {
            return Ok(None);
        };
        let at = format!("plan.{key}");
        let h = units::toml_quantity(v, Dimension::Length).map_err(|m| err(&at, m))?;
        if !(h > 0.0 && h.is_finite()) {
            return Err(err(
                &at,
                format!("{h} m: expected a positive jump height such as \"0.2 m\""),
            ));
        }
        Ok(Some(h))
    };
    let height = positive_height("height")?;
    let second = positive_height("second")?;
    let distance = match t.get("distance") {
        None => None,
        Some(v) => {
            let d = units::toml_quantity(v, Dimension::Length).map_err(|m| err("plan.distance", m))?;
            if !(d != 0.0 && d.is_finite()) {
                return Err(err(
                    "plan.distance",
                    format!("{d} m: expected a non-zero travel such as \"0.2 m\" (negative: toward −x)"),
                ));
            }
            Some(d)
        }
    };
    let land = match t.get("land") {
        None => None,
        Some(v) => {
            let t = units::toml_quantity(v, Dimension::Time).map_err(|m| err("plan.land", m))?;
            if !(t > 0.0 && t.is_finite()) {
                return Err(err(
                    "plan.land",
                    format!("{t} s: expected a positive deadline such as \"1.5 s\""),
                ));
            }
            Some(t)
        }
    };
    let maneuver = match t.get("maneuver") {
        None => None,
        Some(Value::String(m)) if MANEUVERS.contains(&m.as_str()) => Some(m.clone()),
        Some(v) => {
            return Err(err(
                "plan.maneuver",
                format!(
                    "{v}: expected one of {}",
                    MANEUVERS.map(|m| format!("\"{m}\"")).join(", ")
                ),
            ));
        }
    };
    Ok(PlanRequest {
        height,
        maneuver,
        distance,
        land,
        second,
    })
}

/// A command-line valve spec, `knee=0:0.15,hip=20ms:150ms`: one inflate-then-seal window per
/// group (a joint, a joint-name prefix or `all`; bare times in s). Empty, repeated and
/// malformed groups are errors naming the group.
pub fn parse_valve_windows(spec: &str) -> Result<Vec<(String, ValveSchedule)>, String> {
    let mut out: Vec<(String, ValveSchedule)> = Vec::new();
    for item in spec.split(',').map(str::trim) {
        if item.is_empty() {
            return Err(format!(
                "{spec:?} has an empty entry: expected group=open:close, e.g. knee=0:0.15"
            ));
        }
        let (key, window) = item
            .split_once('=')
            .map(|(k, w)| (k.trim(), w.trim()))
            .ok_or_else(|| format!("\"{item}\" should be group=open:close, e.g. knee=0:0.15"))?;
        if key.is_empty() {
            return Err(format!(
                "\"{item}\" names no group: put a joint, a prefix such as knee, or all before '='"
            ));
        }
        if out.iter().any(|(k, _)| k == key) {
            return Err(format!(
                "{key}: given twice; one window per group (use a scenario's event list for more)"
            ));
        }
        let times: Vec<&str> = window.split(':').map(str::trim).collect();
        let [open, close] = times[..] else {
            return Err(format!(
                "{key}: \"{window}\" should be open:close, two times in s or with units (0ms:150ms)"
            ));
        };
        let t = |s: &str| units::parse(s, Dimension::Time).map_err(|e| format!("{key}: {e}"));
        let (o, c) = (t(open)?, t(close)?);
        if o < 0.0 || c < 0.0 {
            return Err(format!("{key}: times must not be negative (got {o} s to {c} s)"));
        }
        out.push((
            key.to_string(),
            ValveSchedule::window(o, c).map_err(|e| format!("{key}: {e}"))?,
        ));
    }
    Ok(out)
}

/// Turn valve keys into one schedule per driven joint: an exact joint name wins over a
/// prefix (`knee` → knee_r, knee_l), which wins over `all`. Unknown keys are errors.
pub fn resolve_valves(
    keys: &[(String, ValveSchedule)],
    joints: &[&str],
) -> Result<Vec<(String, ValveSchedule)>, String> {
    let mut out: Vec<(String, ValveSchedule, u8)> = Vec::new();
    for (key, sched) in keys {
        if key.trim().is_empty() {
            return Err("valves: an empty group name: put a joint, a prefix such as knee, or all".into());
        }
        let (targets, rank): (Vec<&str>, u8) = if key == "all" {
            (joints.to_vec(), 0)
        } else if joints.contains(&key.as_str()) {
            (vec![key.as_str()], 2)
        } else {
            let m: Vec<&str> = joints.iter().copied().filter(|j| j.starts_with(key.as_str())).collect();
            if m.is_empty() {
                return Err(format!(
                    "valves.{key}: no actuator is called \"{key}\" or starts with it (actuators: {}; or \"all\")",
                    joints.join(", ")
                ));
            }
            (m, 1)
        };
        for j in targets {
            match out.iter_mut().find(|(n, _, _)| n == j) {
                Some(entry) if entry.2 <= rank => {
                    entry.1 = sched.clone();
                    entry.2 = rank;
                }
                Some(_) => {}
                None => out.push((j.to_string(), sched.clone(), rank)),
            }
        }
    }
    Ok(out.into_iter().map(|(j, s, _)| (j, s)).collect())
}

/// An error at `key` of the file `source_name`.
fn error_at(source_name: &str, key: &str, message: String) -> ScenarioError {
    ScenarioError {
        source_name: source_name.into(),
        key: key.into(),
        message,
    }
}

/// The file's top-level TOML table; a syntax error is reported at the key `toml`.
fn toml_root(text: &str, source_name: &str) -> Result<Table, ScenarioError> {
    text.parse()
        .map_err(|e: toml::de::Error| error_at(source_name, "toml", e.to_string().trim().replace('\n', " ")))
}

/// Parse a scenario file.
pub fn parse_scenario(text: &str, source_name: &str) -> Result<ScenarioFile, ScenarioError> {
    scenario_from_table(&toml_root(text, source_name)?, source_name)
}

/// A scenario from its TOML table, as [`parse_scenario`] reads it (for front ends that build
/// the table themselves, such as the Python API's keyword arguments).
pub fn scenario_from_table(root: &Table, source_name: &str) -> Result<ScenarioFile, ScenarioError> {
    let err = |key: &str, message: String| error_at(source_name, key, message);
    let allowed = [
        "robot",
        "actuation",
        "start",
        "source",
        "valves",
        "integrator",
        "output",
        "end",
        "contact",
        "plan",
    ];
    for k in root.keys() {
        if !allowed.contains(&k.as_str()) {
            return Err(err(k, crate::keys::unknown_key(k, &allowed)));
        }
    }
    let file = |key: &str| -> Result<FileRef, ScenarioError> {
        match root.get(key) {
            None => Ok(FileRef::Builtin),
            Some(Value::String(s)) if s == "builtin" => Ok(FileRef::Builtin),
            Some(Value::String(s)) => Ok(FileRef::Path(s.into())),
            Some(_) => Err(err(key, "expected \"builtin\" or a file path".into())),
        }
    };
    let empty = Table::new();
    let table = |key: &str| -> Result<&Table, ScenarioError> {
        match root.get(key) {
            None => Ok(&empty),
            Some(Value::Table(t)) => Ok(t),
            Some(_) => Err(err(key, "must be a table".into())),
        }
    };
    let only = |t: &Table, path: &str, keys: &[&str]| -> Result<(), ScenarioError> {
        for k in t.keys() {
            if !keys.contains(&k.as_str()) {
                return Err(err(&format!("{path}.{k}"), crate::keys::unknown_key(k, keys)));
            }
        }
        Ok(())
    };
    let quantity = |v: &Value, key: &str, dim: Dimension| -> Result<f64, ScenarioError> {
        units::toml_quantity(v, dim).map_err(|m| err(key, m))
    };
    let get = |t: &Table, path: &str, key: &str, dim: Dimension, default: f64| -> Result<f64, ScenarioError> {
        t.get(key)
            .map_or(Ok(default), |v| quantity(v, &format!("{path}.{key}"), dim))
    };
    let positive = |x: f64, key: &str, unit: &str| -> Result<f64, ScenarioError> {
        if x > 0.0 {
            Ok(x)
        } else {
            Err(err(key, format!("{x} {unit} must be positive")))
        }
    };

    let start_t = table("start")?;
    only(start_t, "start", &["crouch", "joints"])?;
    let start = match (start_t.get("crouch"), start_t.get("joints")) {
        (Some(_), Some(_)) => return Err(err("start", "give either crouch or joints, not both".into())),
        (Some(v), None) => StartPose::Crouch(quantity(v, "start.crouch", Dimension::Angle)?),
        (None, Some(Value::Table(j))) => {
            let mut list = Vec::new();
            for (name, v) in j {
                list.push((
                    name.clone(),
                    quantity(v, &format!("start.joints.{name}"), Dimension::Angle)?,
                ));
            }
            StartPose::Joints(list)
        }
        (None, Some(_)) => return Err(err("start.joints", "expected a table of joint = angle".into())),
        (None, None) => StartPose::Crouch(60f64.to_radians()),
    };
    let src_t = table("source")?;
    only(src_t, "source", &["pressure"])?;
    let source_pressure = match src_t.get("pressure") {
        Some(v) => Some(
            quantity(v, "source.pressure", Dimension::Pressure)
                .and_then(|p| check(Quantity::SourcePressure, p).map_err(|m| err("source.pressure", m)))
                .and_then(|p| {
                    if p < units::ATMOSPHERIC_PRESSURE {
                        Err(err(
                            "source.pressure",
                            format!(
                                "{} kPa abs is below atmospheric pressure: the muscles would not inflate",
                                p * 1e-3
                            ),
                        ))
                    } else {
                        Ok(p)
                    }
                })?,
        ),
        None => None,
    };
    let mut valves = Vec::new();
    for (key, v) in table("valves")? {
        valves.push((
            key.clone(),
            parse_schedule(v, &format!("valves.{key}"), &err, &quantity)?,
        ));
    }
    let int_t = table("integrator")?;
    only(int_t, "integrator", &["method", "rtol", "max_step", "step"])?;
    let integrator = match int_t.get("method").and_then(Value::as_str).unwrap_or("dopri5") {
        "dopri5" => IntegratorChoice::Dopri5 {
            rtol: positive(
                get(int_t, "integrator", "rtol", Dimension::Dimensionless, 1e-5)?,
                "integrator.rtol",
                "",
            )?,
            max_step: positive(
                get(int_t, "integrator", "max_step", Dimension::Time, 0.02)?,
                "integrator.max_step",
                "s",
            )?,
        },
        "rk4" => IntegratorChoice::Rk4 {
            step: positive(
                get(int_t, "integrator", "step", Dimension::Time, 2.5e-4)?,
                "integrator.step",
                "s",
            )?,
        },
        other => {
            return Err(err(
                "integrator.method",
                format!("\"{other}\": expected \"dopri5\" or \"rk4\""),
            ));
        }
    };
    let out_t = table("output")?;
    only(out_t, "output", &["interval"])?;
    let output_interval = positive(
        get(out_t, "output", "interval", Dimension::Time, 1e-3)?,
        "output.interval",
        "s",
    )?;
    let end_t = table("end")?;
    only(
        end_t,
        "end",
        &[
            "condition",
            "time_limit",
            "rest_speed",
            "rest_rate",
            "rest_dwell",
            "fall_height",
        ],
    )?;
    let condition = end_t.get("condition").and_then(Value::as_str).unwrap_or("apex");
    let end = EndCondition::parse(condition).ok_or_else(|| {
        err(
            "end.condition",
            format!("\"{condition}\": expected apex, landing, rest or time"),
        )
    })?;
    let time_limit = positive(
        get(end_t, "end", "time_limit", Dimension::Time, 1.0)?,
        "end.time_limit",
        "s",
    )?;
    let defaults = super::RestRule::default();
    let rest = super::RestRule {
        speed: positive(
            get(end_t, "end", "rest_speed", Dimension::Speed, defaults.speed)?,
            "end.rest_speed",
            "m/s",
        )?,
        rate: positive(
            get(end_t, "end", "rest_rate", Dimension::AngularRate, defaults.rate)?,
            "end.rest_rate",
            "rad/s",
        )?,
        dwell: positive(
            get(end_t, "end", "rest_dwell", Dimension::Time, defaults.dwell)?,
            "end.rest_dwell",
            "s",
        )?,
        fall_height: match end_t.get("fall_height") {
            None => None,
            Some(v) => Some(positive(
                quantity(v, "end.fall_height", Dimension::Length)?,
                "end.fall_height",
                "m",
            )?),
        },
    };
    // A recorded run keeps one row per interval: a tiny interval never finished (below the
    // time's resolution the output time stopped advancing) or filled the memory.
    if time_limit / output_interval > MAX_OUTPUT_ROWS {
        return Err(err(
            "output.interval",
            format!(
                "{output_interval} s gives {:.3e} rows over the {time_limit} s time limit: expected at most {MAX_OUTPUT_ROWS:.0} rows (an interval ≥ {:e} s)",
                time_limit / output_interval,
                time_limit / MAX_OUTPUT_ROWS
            ),
        ));
    }
    let contact_t = table("contact")?;
    only(contact_t, "contact", &["friction"])?;
    let friction = match contact_t.get("friction") {
        Some(Value::String(s)) if s.trim() == "pinned" => Friction::Pinned,
        _ => {
            let mu = get(
                contact_t,
                "contact",
                "friction",
                Dimension::Dimensionless,
                DEFAULT_FRICTION,
            )
            .map_err(|e| ScenarioError {
                message: format!(
                    "{} (or \"pinned\": feet held whatever the force, as in the thesis)",
                    e.message
                ),
                ..e
            })?;
            if !(mu >= 0.0 && mu.is_finite()) {
                return Err(err(
                    "contact.friction",
                    format!("{mu} must be a finite Coulomb coefficient ≥ 0, or \"pinned\""),
                ));
            }
            Friction::Coulomb(mu)
        }
    };
    Ok(ScenarioFile {
        robot: file("robot")?,
        actuation: file("actuation")?,
        valves,
        scenario: Scenario {
            start,
            valves: Vec::new(),
            source_pressure,
            integrator,
            end,
            time_limit,
            friction,
            valve_switching: crate::actuation::Switching::Hard,
            output_interval,
            rest,
        },
        plan: plan_request(root.get("plan"), source_name)?,
    })
}

/// A schedule file (`pamkit simulate --schedule`, `pamkit plan`'s `schedule.toml`): only a
/// `[valves]` table, as in a scenario; any other table is an error, since a schedule file
/// cannot set the start pose, the source or the integrator.
pub fn parse_schedule_file(text: &str, source_name: &str) -> Result<Vec<(String, ValveSchedule)>, ScenarioError> {
    let err = |key: &str, message: String| error_at(source_name, key, message);
    let root = toml_root(text, source_name)?;
    if let Some(k) = root.keys().find(|k| k.as_str() != "valves") {
        return Err(err(
            k,
            format!(
                "{}; a schedule file holds only a [valves] table (put other settings in a scenario file)",
                crate::keys::unknown_key(k, &["valves"])
            ),
        ));
    }
    if !root.contains_key("valves") {
        return Err(err("valves", "missing: a schedule file holds a [valves] table".into()));
    }
    Ok(parse_scenario(text, source_name)?.valves)
}

/// A `[valves]` table that [`parse_scenario`] reads back (e.g. as `pamkit simulate --schedule`):
/// one line per joint, `{ open, close }` for a single inflate-and-seal window, else the event
/// list. Times in s, in the shortest form that parses back to the same bits.
pub fn schedule_toml(comment: &str, schedules: &[(String, ValveSchedule)]) -> String {
    let secs = |t: f64| format!("\"{t} s\"");
    let mut out = String::new();
    for line in comment.lines() {
        out.push_str(&format!("# {line}\n"));
    }
    out.push_str("[valves]\n");
    for (joint, s) in schedules {
        let line = match s.events() {
            [o, c] if o.action == ValveAction::Inflate && c.action == ValveAction::Seal => {
                format!("{{ open = {}, close = {} }}", secs(o.time), secs(c.time))
            }
            events => {
                let list: Vec<String> = events
                    .iter()
                    .map(|e| format!("{{ at = {}, action = \"{}\" }}", secs(e.time), e.action.name()))
                    .collect();
                format!("[{}]", list.join(", "))
            }
        };
        out.push_str(&format!("{} = {line}\n", toml_key(joint)));
    }
    out
}

/// A TOML key: bare when it can be, else a quoted basic string (joint names come from robot
/// files and may hold spaces, dots or quotes).
fn toml_key(k: &str) -> String {
    if !k.is_empty() && k.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-') {
        return k.to_string();
    }
    let mut q = String::from("\"");
    for c in k.chars() {
        match c {
            '"' => q.push_str("\\\""),
            '\\' => q.push_str("\\\\"),
            c if c.is_control() => q.push_str(&format!("\\u{:04X}", c as u32)),
            c => q.push(c),
        }
    }
    q.push('"');
    q
}

/// A schedule: an array of `{ at = "150 ms", action = "seal" }`, or `{ open = .., close = .. }`.
fn parse_schedule(
    v: &Value,
    path: &str,
    err: &impl Fn(&str, String) -> ScenarioError,
    quantity: &impl Fn(&Value, &str, Dimension) -> Result<f64, ScenarioError>,
) -> Result<ValveSchedule, ScenarioError> {
    let events = match v {
        Value::Table(t) if t.contains_key("open") => {
            for k in t.keys() {
                if k != "open" && k != "close" {
                    return Err(err(
                        &format!("{path}.{k}"),
                        crate::keys::unknown_key(k, &["open", "close"]),
                    ));
                }
            }
            let open = quantity(&t["open"], &format!("{path}.open"), Dimension::Time)?;
            let mut ev = vec![ValveEvent {
                time: open,
                action: ValveAction::Inflate,
            }];
            if let Some(c) = t.get("close") {
                ev.push(ValveEvent {
                    time: quantity(c, &format!("{path}.close"), Dimension::Time)?,
                    action: ValveAction::Seal,
                });
            }
            ev
        }
        Value::Array(list) => {
            let mut ev = Vec::new();
            for (i, e) in list.iter().enumerate() {
                let p = format!("{path}[{i}]");
                let t = e
                    .as_table()
                    .ok_or_else(|| err(&p, "expected { at = \"0 s\", action = \"inflate\" }".into()))?;
                for k in t.keys() {
                    if k != "at" && k != "action" {
                        return Err(err(&format!("{p}.{k}"), crate::keys::unknown_key(k, &["at", "action"])));
                    }
                }
                let at = t.get("at").ok_or_else(|| {
                    err(
                        &format!("{p}.at"),
                        "missing: expected the event time, e.g. \"150 ms\"".into(),
                    )
                })?;
                let time = quantity(at, &format!("{p}.at"), Dimension::Time)?;
                let action = t
                    .get("action")
                    .and_then(Value::as_str)
                    .and_then(ValveAction::parse)
                    .ok_or_else(|| {
                        err(
                            &format!("{p}.action"),
                            "expected \"inflate\", \"seal\" or \"vent\"".into(),
                        )
                    })?;
                ev.push(ValveEvent { time, action });
            }
            ev
        }
        _ => {
            return Err(err(
                path,
                "expected [{ at = \"0 s\", action = \"inflate\" }, ...] or { open = \"0 s\", close = \"150 ms\" }"
                    .into(),
            ));
        }
    };
    for (i, e) in events.iter().enumerate() {
        if e.time < 0.0 {
            return Err(err(
                &format!("{path}[{i}]"),
                format!("time {} s is negative: valve events start at t = 0", e.time),
            ));
        }
    }
    ValveSchedule::new(events).map_err(|e| err(path, e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn valve_specs_are_strict() {
        let v = parse_valve_windows("knee=0:0.15, hip = 20ms:150ms").unwrap();
        assert_eq!(v.len(), 2);
        assert_eq!(
            (v[1].0.as_str(), v[1].1.events()[0].time, v[1].1.events()[1].time),
            ("hip", 0.02, 0.15)
        );
        let e = |s: &str| parse_valve_windows(s).unwrap_err();
        assert!(e("=0:0.1").contains("names no group"));
        assert!(e("knee=0:0.15,knee=0.2:0.3").contains("knee: given twice"));
        assert!(e("knee=0:0.15:0.2").contains("should be open:close"));
        assert!(e("knee=0:0.15,,hip=0:0.1").contains("empty entry"));
        assert!(e("knee=0.2:0.1").contains("knee"));
        assert!(e("knee=-1:0.1").contains("negative"));
        let w = ValveSchedule::window(0.0, 0.1).unwrap();
        assert!(
            resolve_valves(&[(" ".into(), w)], &["knee_r"])
                .unwrap_err()
                .contains("empty group")
        );
    }

    #[test]
    fn a_plan_table_states_the_target_and_maneuver() {
        let f = parse_scenario("[plan]\nheight = \"35 cm\"\nmaneuver = \"countermovement\"\n", "s.toml").unwrap();
        assert!((f.plan.height.unwrap() - 0.35).abs() < 1e-15);
        assert_eq!(f.plan.maneuver.as_deref(), Some("countermovement"));
        assert_eq!(parse_scenario("", "s.toml").unwrap().plan, PlanRequest::default());
        let e = |text: &str| parse_scenario(text, "s.toml").unwrap_err();
        let f = parse_scenario(
            "[plan]\nmaneuver = \"double-jump\"\nheight = 0.15\nsecond = \"10 cm\"\n",
            "s.toml",
        )
        .unwrap();
        assert_eq!(f.plan.maneuver.as_deref(), Some("double-jump"));
        assert!((f.plan.second.unwrap() - 0.10).abs() < 1e-15);
        assert_eq!(e("[plan]\nsecond = \"-1 cm\"\n").key, "plan.second");
        let bad = e("[plan]\nmaneuver = \"double\"\n");
        assert_eq!(bad.key, "plan.maneuver", "{bad}");
        assert!(bad.message.contains("countermovement"), "{bad}");
        assert_eq!(e("[plan]\nheight = \"-2 cm\"\n").key, "plan.height");
        assert_eq!(e("[plan]\nheight = \"2 kg\"\n").key, "plan.height");
        assert_eq!(e("[plan]\nheigth = 0.2\n").key, "plan.heigth");
        let f = parse_scenario("[plan]\nmaneuver = \"forward\"\ndistance = \"-15 cm\"\n", "s.toml").unwrap();
        assert!((f.plan.distance.unwrap() + 0.15).abs() < 1e-15);
        assert_eq!(e("[plan]\ndistance = 0\n").key, "plan.distance");
        assert_eq!(e("[plan]\ndistance = \"3 s\"\n").key, "plan.distance");
        assert_eq!(e("plan = 3\n").key, "plan");
        let f = parse_scenario("[plan]\nheight = \"15 cm\"\nland = \"1200 ms\"\n", "s.toml").unwrap();
        assert!((f.plan.land.unwrap() - 1.2).abs() < 1e-15);
        assert_eq!(e("[plan]\nland = \"0 s\"\n").key, "plan.land");
        assert_eq!(e("[plan]\nland = \"1 m\"\n").key, "plan.land");
    }

    #[test]
    fn a_schedule_file_holds_only_valves() {
        let ok = "[valves]\nall = { open = \"0 s\", close = \"150 ms\" }\n";
        assert_eq!(parse_schedule_file(ok, "s.toml").unwrap().len(), 1);
        let e = parse_schedule_file(&format!("{ok}[start]\ncrouch = \"50 deg\"\n"), "s.toml").unwrap_err();
        assert_eq!((e.source_name.as_str(), e.key.as_str()), ("s.toml", "start"), "{e}");
        assert!(e.message.contains("only a [valves] table"), "{e}");
        let e = parse_schedule_file("[valve]\n", "s.toml").unwrap_err();
        assert!(e.message.contains("did you mean `valves`"), "{e}");
        assert_eq!(parse_schedule_file("", "s.toml").unwrap_err().key, "valves");
    }

    #[test]
    fn written_schedules_read_back_to_the_same_events() {
        let vent = ValveSchedule::new(vec![
            ValveEvent {
                time: 0.0,
                action: ValveAction::Inflate,
            },
            ValveEvent {
                time: 0.1234567891,
                action: ValveAction::Seal,
            },
            ValveEvent {
                time: 0.3,
                action: ValveAction::Vent,
            },
        ])
        .unwrap();
        let written = vec![
            ("knee_r".to_string(), ValveSchedule::window(0.0123456789, 0.15).unwrap()),
            ("hip_l".to_string(), vent),
        ];
        // Found by the fuzz tests: joint names that are not bare TOML keys are quoted.
        let odd = vec![("knee r.\"x\"\\\t".to_string(), ValveSchedule::window(0.0, 0.1).unwrap())];
        let back = parse_scenario(&schedule_toml("", &odd), "odd.toml").unwrap().valves;
        assert_eq!(back, odd);
        let text = schedule_toml("planned\nby a test", &written);
        assert!(text.starts_with("# planned\n# by a test\n[valves]\n"));
        assert!(
            text.contains("knee_r = { open = "),
            "a window is written as open/close: {text}"
        );
        let back = parse_scenario(&text, "schedule.toml").unwrap().valves;
        assert_eq!(back.len(), 2);
        for (j, a) in &written {
            let b = &back.iter().find(|(k, _)| k == j).unwrap().1;
            assert_eq!(a, b, "{j} came back changed: {text}");
        }
        // Every time reads back to the same bits, however many digits it needs.
        let times = [0.062406692504882816, 1.4755888527751367, 1e-7, 2.0 / 3.0];
        let pairs: Vec<(f64, ValveAction)> = times.iter().map(|&t| (t, ValveAction::Vent)).collect();
        let mut sorted = pairs.clone();
        sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
        let many = vec![("k".to_string(), ValveSchedule::from_pairs(&sorted).unwrap())];
        let back = parse_scenario(&schedule_toml("", &many), "many.toml").unwrap().valves;
        assert_eq!(back, many);
    }

    #[test]
    fn default_scenario_parses() {
        let s = parse_scenario(DEFAULT_SCENARIO, "default").unwrap();
        assert_eq!(s.robot, FileRef::Builtin);
        assert_eq!(s.scenario.start, StartPose::Crouch(60f64.to_radians()));
        assert_eq!(s.scenario.end, EndCondition::Apex);
        let v = resolve_valves(&s.valves, &["knee_r", "hip_r", "hip_l", "knee_l"]).unwrap();
        assert_eq!(v.len(), 4);
        for (_, sched) in &v {
            assert_eq!(sched.events().len(), 2);
            assert_eq!(sched.events()[1].time, 0.15);
        }
    }

    #[test]
    fn valve_keys_resolve_by_precedence() {
        let w = |o: f64| ValveSchedule::window(o, 0.15).unwrap();
        let keys = vec![
            ("all".to_string(), w(0.0)),
            ("hip".to_string(), w(0.02)),
            ("hip_l".to_string(), w(0.05)),
        ];
        let v = resolve_valves(&keys, &["knee_r", "hip_r", "hip_l", "knee_l"]).unwrap();
        let open = |j: &str| v.iter().find(|(n, _)| n == j).unwrap().1.events()[0].time;
        assert_eq!((open("knee_r"), open("hip_r"), open("hip_l")), (0.0, 0.02, 0.05));
        assert!(
            resolve_valves(&[("elbow".into(), w(0.0))], &["knee_r"])
                .unwrap_err()
                .contains("elbow")
        );
    }

    #[test]
    fn errors_name_key_and_value() {
        let e = |t: &str| parse_scenario(t, "s.toml").unwrap_err().to_string();
        assert!(e("[start]\ncrouch = \"60 furlong\"").contains("start.crouch"));
        assert!(e("[start]\ncrouch = \"60 furlong\"").contains("furlong"));
        assert!(e("[valves]\nknee = [{ at = \"-5 ms\", action = \"inflate\" }]").contains("negative"));
        assert!(e("[valves]\nknee = [{ action = \"inflate\" }]").contains("valves.knee[0].at"));
        assert!(e("[valves]\nknee = [{ at = \"0 s\", action = \"blow\" }]").contains("valves.knee[0].action"));
        assert!(e("[integrator]\nmethod = \"euler\"").contains("euler"));
        assert!(e("[end]\ntimelimit = \"1 s\"").contains("end.timelimit"));
        assert!(e("[sauce]\npressure = 1").contains("sauce"));
        assert!(e("[source]\npressure = \"65 psx\"").contains("psx"));
        let bad = e("[contact]\nfriction = \"slippery\"");
        assert!(bad.contains("contact.friction") && bad.contains("pinned"), "{bad}");
        assert!(e("[contact]\nfriction = -0.1").contains("≥ 0"));
        // Found while writing the fuzz tests: a recorded run with a 1e-20 s interval never finished.
        let tiny = e("[output]\ninterval = \"1e-20 s\"");
        assert!(tiny.contains("output.interval") && tiny.contains("rows"), "{tiny}");
        assert!(parse_scenario("[output]\ninterval = \"5e-7 s\"\n[end]\ntime_limit = \"1 s\"", "s").is_err());
        assert!(parse_scenario("[output]\ninterval = \"1 ms\"\n[end]\ntime_limit = \"1000 s\"", "s").is_ok());
    }

    #[test]
    fn contact_is_coulomb_by_default_or_pinned() {
        let f = |t: &str| parse_scenario(t, "s.toml").unwrap().scenario.friction;
        assert_eq!(f(""), Friction::Coulomb(DEFAULT_FRICTION));
        assert_eq!(f("[contact]\nfriction = 0.4"), Friction::Coulomb(0.4));
        assert_eq!(f("[contact]\nfriction = \"pinned\""), Friction::Pinned);
    }

    #[test]
    fn every_end_condition_reads_back_by_its_name() {
        let end = |t: &str| parse_scenario(&format!("[end]\ncondition = \"{t}\""), "s.toml").map(|s| s.scenario.end);
        for c in EndCondition::ALL {
            assert_eq!(end(c.name()).unwrap(), c);
        }
        let e = end("asleep").unwrap_err().to_string();
        assert!(
            e.contains("end.condition") && e.contains("asleep") && e.contains("rest"),
            "{e}"
        );
    }

    #[test]
    fn the_rest_and_fall_bounds_read_with_their_units() {
        let rest = |t: &str| parse_scenario(&format!("[end]\ncondition = \"rest\"\n{t}"), "s.toml");
        assert_eq!(rest("").unwrap().scenario.rest, super::super::RestRule::default());
        let r = rest(
            "rest_speed = \"5 cm/s\"\nrest_rate = \"90 deg/s\"\nrest_dwell = \"0.2 s\"\nfall_height = \"70 cm\"\n",
        )
        .unwrap()
        .scenario
        .rest;
        assert!((r.speed - 0.05).abs() < 1e-15 && (r.rate - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert!((r.dwell - 0.2).abs() < 1e-15 && (r.fall_height.unwrap() - 0.7).abs() < 1e-15);
        for (text, key) in [
            ("rest_speed = \"5 cm\"", "end.rest_speed"),
            ("rest_rate = \"5 m/s\"", "end.rest_rate"),
            ("rest_dwell = \"-1 s\"", "end.rest_dwell"),
            ("fall_height = 0", "end.fall_height"),
            ("rest_sped = \"1 m/s\"", "end.rest_sped"),
        ] {
            let e = rest(text).unwrap_err();
            assert_eq!(e.key, key, "{e}");
        }
    }
}
