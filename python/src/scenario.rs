//! `pamkit.Scenario`: what to simulate (start pose, tank, valves, contact, integrator, end),
//! held as the scenario file's TOML table, so keywords and files go through one reader and give
//! the CLI's messages.

use crate::errors;
use crate::robot::Robot;
use pamkit::description::actuation::{JUMPING_ROBOT_ACTUATION, load_actuation_file, parse_actuation};
use pamkit::description::scenario::{DEFAULT_SCENARIO, FileRef, ScenarioFile, resolve_valves, scenario_from_table};
use pamkit::description::{load_robot_file, parse_sdf};
use pamkit::pneumatics::ValveSchedule;
use pamkit::robots::jumping;
use pamkit::sim::{PreparedJump, budget, prepare};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use std::path::{Path, PathBuf};
use toml::{Table, Value};

/// A jump to simulate: a scenario file's contents, changed by keywords.
///
/// Keywords (values are numbers in SI or strings with units, as in scenario files):
/// `crouch` (start.crouch), `joints` (start.joints, a dict of angles), `source`
/// (source.pressure; plain "psi"/"kPa" are gauge), `valves` (a dict group → (open, close) or a
/// list of `{"at": …, "action": …}` events; it adds to and overrides the file's groups),
/// `friction` (contact.friction: μ or "pinned"), `end` (end.condition), `time_limit`,
/// `rest_speed`, `rest_rate`, `rest_dwell`, `fall_height` (when a run to rest is at rest or
/// fallen), `integrator` ("dopri5" or "rk4"), `rtol`, `max_step`, `step`, `output_interval`.
///
/// >>> s = pamkit.Scenario(crouch="60 deg", source="65 psi",
/// ...                     valves={"knee": (0.0, 0.15), "hip": ("20 ms", "150 ms")}, friction=0.9)
#[pyclass(frozen, module = "pamkit")]
pub struct Scenario {
    /// The scenario's TOML table (the file's, with the keywords applied).
    pub table: Table,
    /// Where it came from, for messages: the file's path or `Scenario`.
    pub source_name: String,
    /// The folder relative robot and actuation paths are read from.
    pub dir: PathBuf,
    /// The parsed scenario (checked when the object is made).
    pub file: ScenarioFile,
}

/// Keyword → (table, key) of the scenario file.
const KEYWORDS: [(&str, &str, &str); 17] = [
    ("crouch", "start", "crouch"),
    ("joints", "start", "joints"),
    ("source", "source", "pressure"),
    ("valves", "valves", ""),
    ("friction", "contact", "friction"),
    ("end", "end", "condition"),
    ("time_limit", "end", "time_limit"),
    ("rest_speed", "end", "rest_speed"),
    ("rest_rate", "end", "rest_rate"),
    ("rest_dwell", "end", "rest_dwell"),
    ("fall_height", "end", "fall_height"),
    ("integrator", "integrator", "method"),
    ("rtol", "integrator", "rtol"),
    ("max_step", "integrator", "max_step"),
    ("step", "integrator", "step"),
    ("output_interval", "output", "interval"),
    ("robot", "", "robot"),
];

/// A Python value as a TOML value (numbers, strings, booleans, dicts, lists and tuples).
pub fn toml_value(key: &str, v: &Bound<'_, PyAny>) -> PyResult<Value> {
    if v.is_instance_of::<PyBool>() {
        return Ok(Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        return Ok(Value::Integer(v.extract()?));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(Value::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(Value::String(v.extract()?));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut t = Table::new();
        for (k, x) in d.iter() {
            let k: String = k.extract()?;
            let value = toml_value(&format!("{key}.{k}"), &x)?;
            t.insert(k, value);
        }
        return Ok(Value::Table(t));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let mut a = Vec::new();
        for (i, x) in v.try_iter()?.enumerate() {
            a.push(toml_value(&format!("{key}[{i}]"), &x?)?);
        }
        return Ok(Value::Array(a));
    }
    if let Ok(x) = v.extract::<f64>() {
        return Ok(Value::Float(x));
    }
    Err(errors::input(format!(
        "{key}: expected a number, a string, a dict or a list, got {}",
        v.get_type().name()?
    )))
}

/// One valve group's schedule: `(open, close)` becomes an inflate and a seal event.
fn valve_value(group: &str, v: &Bound<'_, PyAny>) -> PyResult<Value> {
    if let Ok(t) = v.cast::<PyTuple>()
        && t.len() == 2
    {
        let event = |x: Bound<'_, PyAny>, action: &str| -> PyResult<Value> {
            let mut e = Table::new();
            e.insert("at".into(), toml_value(&format!("valves.{group}"), &x)?);
            e.insert("action".into(), Value::String(action.into()));
            Ok(Value::Table(e))
        };
        return Ok(Value::Array(vec![
            event(t.get_item(0)?, "inflate")?,
            event(t.get_item(1)?, "seal")?,
        ]));
    }
    toml_value(&format!("valves.{group}"), v)
}

/// Apply keyword overrides to a scenario table.
fn apply(table: &mut Table, kw: &Bound<'_, PyDict>) -> PyResult<()> {
    for (k, v) in kw.iter() {
        let name: String = k.extract()?;
        let Some(&(_, section, key)) = KEYWORDS.iter().find(|(n, ..)| *n == name) else {
            let known: Vec<&str> = KEYWORDS.iter().map(|k| k.0).collect();
            return Err(errors::input(format!(
                "Scenario: unknown keyword {name:?}: expected one of {}",
                known.join(", ")
            )));
        };
        if v.is_none() {
            continue;
        }
        if section.is_empty() {
            table.insert(key.into(), toml_value(&name, &v)?);
            continue;
        }
        let sub = table
            .entry(section.to_string())
            .or_insert_with(|| Value::Table(Table::new()));
        let Value::Table(sub) = sub else {
            return Err(errors::input(format!("Scenario: {section} must be a table")));
        };
        match name.as_str() {
            "valves" => {
                let groups = v
                    .cast::<PyDict>()
                    .map_err(|_| errors::input("valves: expected a dict of group → (open, close)"))?;
                for (g, w) in groups.iter() {
                    let g: String = g.extract()?;
                    let value = valve_value(&g, &w)?;
                    sub.insert(g, value);
                }
            }
            "crouch" => {
                sub.remove("joints");
                sub.insert(key.into(), toml_value(&name, &v)?);
            }
            "joints" => {
                sub.remove("crouch");
                sub.insert(key.into(), toml_value(&name, &v)?);
            }
            _ => {
                sub.insert(key.into(), toml_value(&name, &v)?);
            }
        }
    }
    Ok(())
}

/// Whether a scenario key holds a quantity with a unit (its errors are unit errors).
fn is_quantity_key(key: &str) -> bool {
    key == "start.crouch"
        || key.starts_with("start.joints")
        || key == "source.pressure"
        || (key.starts_with("valves.") && key.ends_with(".at"))
        || [
            "integrator.max_step",
            "integrator.step",
            "end.time_limit",
            "end.rest_speed",
            "end.rest_rate",
            "end.rest_dwell",
            "end.fall_height",
            "output.interval",
        ]
        .contains(&key)
}

impl Scenario {
    /// Check and build a scenario from its table.
    fn build(table: Table, source_name: String, dir: PathBuf, from_keywords: bool) -> PyResult<Self> {
        let file = scenario_from_table(&table, &source_name).map_err(|e| {
            if from_keywords && is_quantity_key(&e.key) {
                errors::unit(&e)
            } else if from_keywords {
                errors::input(&e)
            } else {
                errors::file(&e)
            }
        })?;
        Ok(Self {
            table,
            source_name,
            dir,
            file,
        })
    }

    /// The scenario with its valve groups resolved for `robot`, prepared and size-checked.
    pub fn job(&self, robot: &pamkit::model::Robot) -> PyResult<PreparedJump> {
        let joints: Vec<&str> = robot.actuation.actuators.iter().map(|x| x.name.as_str()).collect();
        let mut scenario = self.file.scenario.clone();
        scenario.valves = resolve_valves(&self.file.valves, &joints)
            .map_err(|e| errors::input(format!("{}: {e}", self.source_name)))?;
        let job = prepare(robot, &scenario).map_err(|e| errors::input(format!("{}: {e}", self.source_name)))?;
        budget::estimate(&job)
            .check(false)
            .map_err(|e| errors::input(format!("{}: {e}", self.source_name)))?;
        Ok(job)
    }

    /// A copy with other valve schedules, one per actuated joint (its events, s).
    pub fn with_schedules(&self, joints: &[String], schedules: &[ValveSchedule]) -> PyResult<Self> {
        let mut table = self.table.clone();
        let mut valves = Table::new();
        for (j, sched) in joints.iter().zip(schedules) {
            let events = sched
                .events()
                .iter()
                .map(|e| {
                    let mut t = Table::new();
                    t.insert("at".into(), Value::Float(e.time));
                    t.insert("action".into(), Value::String(e.action.name().into()));
                    Value::Table(t)
                })
                .collect();
            valves.insert(j.clone(), Value::Array(events));
        }
        table.insert("valves".into(), Value::Table(valves));
        Self::build(table, self.source_name.clone(), self.dir.clone(), true)
    }

    /// A copy that runs to rest (or a fall) with the time limit `time_limit` s.
    pub fn to_rest(&self, time_limit: f64) -> PyResult<Self> {
        let mut table = self.table.clone();
        let mut end = match table.get("end") {
            Some(Value::Table(t)) => t.clone(),
            _ => Table::new(),
        };
        end.insert("condition".into(), Value::String("rest".into()));
        end.insert("time_limit".into(), Value::Float(time_limit));
        table.insert("end".into(), Value::Table(end));
        Self::build(table, self.source_name.clone(), self.dir.clone(), true)
    }
}

/// Resolve a scenario file reference against the scenario's folder.
fn resolve(dir: &Path, p: &Path) -> PathBuf {
    if p.is_relative() { dir.join(p) } else { p.to_path_buf() }
}

/// The built-in default scenario's table.
fn default_table() -> PyResult<Table> {
    DEFAULT_SCENARIO
        .parse()
        .map_err(|e: toml::de::Error| errors::file(format!("default scenario (built in): {e}")))
}

#[pymethods]
impl Scenario {
    /// The built-in default jump (60° crouch, every valve open 0–150 ms, 65 psi, to the apex),
    /// changed by keywords.
    ///
    /// >>> pamkit.Scenario(source="50 psi", friction="pinned")
    #[new]
    #[pyo3(signature = (**kw))]
    fn new(kw: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut table = default_table()?;
        if let Some(kw) = kw {
            apply(&mut table, kw)?;
        }
        Self::build(table, "Scenario".into(), PathBuf::new(), true)
    }

    /// A scenario file (TOML), changed by keywords.
    ///
    /// >>> s = pamkit.Scenario.from_toml("models/default_scenario.toml", source="50 psi")
    #[staticmethod]
    #[pyo3(signature = (path, **kw))]
    fn from_toml(path: PathBuf, kw: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let name = path.display().to_string();
        let text =
            std::fs::read_to_string(&path).map_err(|e| errors::file(format!("cannot read scenario {name}: {e}")))?;
        let mut table: Table = text
            .parse()
            .map_err(|e: toml::de::Error| errors::file(format!("{name}: toml: {}", e.to_string().trim())))?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        // The file is checked as written first, so its own mistakes are file errors.
        Self::build(table.clone(), name.clone(), dir.clone(), false)?;
        let Some(kw) = kw else {
            return Self::build(table, name, dir, false);
        };
        apply(&mut table, kw)?;
        Self::build(table, name, dir, true)
    }

    /// A copy with keywords applied (the same keywords as the constructor).
    ///
    /// >>> s.replace(source="40 psi")
    #[pyo3(signature = (**kw))]
    fn replace(&self, kw: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut table = self.table.clone();
        if let Some(kw) = kw {
            apply(&mut table, kw)?;
        }
        Self::build(table, self.source_name.clone(), self.dir.clone(), true)
    }

    /// The robot the scenario names (its `robot` and `actuation` keys: built in or files).
    ///
    /// >>> s = pamkit.Scenario.from_toml("my_jump.toml"); res = pamkit.simulate(s.robot(), s)
    fn robot(&self) -> PyResult<Robot> {
        let model = match &self.file.robot {
            FileRef::Builtin => parse_sdf(jumping::SDF, jumping::SDF_NAME).map_err(errors::file)?,
            FileRef::Path(p) => load_robot_file(&resolve(&self.dir, p)).map_err(errors::file)?,
        };
        let actuation = match &self.file.actuation {
            FileRef::Builtin => parse_actuation(JUMPING_ROBOT_ACTUATION, "models/jumping_robot.toml (built in)")
                .map_err(errors::file)?,
            FileRef::Path(p) => load_actuation_file(&resolve(&self.dir, p)).map_err(errors::file)?,
        };
        let robot = pamkit::model::Robot::new(model, actuation).map_err(|e| {
            errors::file(format!(
                "{}: the robot and actuation files do not fit together: {e}",
                self.source_name
            ))
        })?;
        Ok(Robot::wrap(robot))
    }

    /// The scenario as a scenario file's table (plain Python data).
    ///
    /// >>> pamkit.Scenario(crouch="50 deg").to_dict()["start"]
    /// {'crouch': '50 deg'}
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let json = serde_json::to_value(&self.table).map_err(errors::input)?;
        crate::json::to_python(py, &json)
    }

    fn __repr__(&self) -> String {
        format!("Scenario({:?})", self.source_name)
    }
}

impl Scenario {
    /// The built-in default jump, unchanged.
    pub fn py_default() -> PyResult<Self> {
        Self::build(default_table()?, "Scenario".into(), PathBuf::new(), true)
    }
}
