//! The study file (TOML) of the general particle swarm: its variables with bounds, the
//! objective, the constraints and the swarm's settings. Quantities are strings with units
//! ("4 cm", "450 kPa") or bare SI numbers; pressures in limits are gauge unless marked absolute.

use super::format_error::{FormatError, read_text};
use super::var;
use crate::design::objective::{Constraints, Objective};
use crate::design::problem::DesignProblem;
use crate::design::pso::{Bound, PsoSettings};
use crate::design::thesis_setup::StudySetup;
use crate::design::variables::{DesignVariable, JointGroup, Parameter};
use crate::keys::unknown_key;
use crate::plausibility::{Quantity, check};
use crate::sim::SimError;
use crate::units::{self, Dimension};
use toml::{Table, Value};

/// The top-level keys of a study file.
const KEYS: [&str; 7] = [
    "name",
    "actuation",
    "tendon_stiffness",
    "objective",
    "constraints",
    "swarm",
    "variable",
];

/// A parsed study file.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyFile {
    /// The study's name (default `pso`): names the output folder and files.
    pub name: String,
    /// Tendon stiffness of every joint, N/m (default: the robot's own).
    pub tendon_stiffness: f64,
    /// What the swarm optimises.
    pub objective: Objective,
    /// Limits a design must respect.
    pub constraints: Constraints,
    /// Particles, iterations and seed (the rest as the thesis §6.2 swarm).
    pub settings: PsoSettings,
    /// The design variables with their bounds, in file order.
    pub variables: Vec<DesignVariable>,
}

impl StudyFile {
    /// Read and parse a study file (errors name the path).
    pub fn read(path: &std::path::Path, setup: &StudySetup) -> Result<Self, FormatError> {
        Self::parse(&read_text(path)?, &path.display().to_string(), setup)
    }

    /// Read a study file with the set-up it asks for: `default` on the robot of its
    /// `actuation` file (a path relative to the study file, e.g. the bi-articular robot's),
    /// or `default` itself without one.
    pub fn read_with_setup(path: &std::path::Path, default: &StudySetup) -> Result<(Self, StudySetup), FormatError> {
        let name = path.display().to_string();
        let root: Table = read_text(path)?
            .parse()
            .map_err(|e: toml::de::Error| FormatError::new(&name, "toml", e.to_string().trim().replace('\n', " ")))?;
        let dir = path.parent().unwrap_or(std::path::Path::new("."));
        Self::from_table_with_setup(&root, &name, dir, default)
    }

    /// [`StudyFile::from_table`] with the set-up of its `actuation` key (a path relative to
    /// `dir`), as [`StudyFile::read_with_setup`].
    pub fn from_table_with_setup(
        root: &Table,
        source_name: &str,
        dir: &std::path::Path,
        default: &StudySetup,
    ) -> Result<(Self, StudySetup), FormatError> {
        let setup = match root.get("actuation") {
            None => default.clone(),
            Some(Value::String(f)) => {
                let err = |m: String| FormatError::new(source_name, "actuation", m);
                let path = dir.join(f);
                let act = crate::description::actuation::load_actuation_file(&path).map_err(|e| err(e.to_string()))?;
                let model = default.robot.model.clone();
                let robot = crate::model::Robot::new(model, act).map_err(|e| err(e.to_string()))?;
                StudySetup {
                    robot,
                    ..default.clone()
                }
            }
            Some(v) => {
                return Err(FormatError::new(
                    source_name,
                    "actuation",
                    format!("{}: expected the path of an actuation file", shown(v)),
                ));
            }
        };
        Ok((Self::from_table(root, source_name, &setup)?, setup))
    }

    /// Parse a study file's text; `setup` supplies the robot (its joints and tendon stiffness).
    pub fn parse(text: &str, source_name: &str, setup: &StudySetup) -> Result<Self, FormatError> {
        let root: Table = text.parse().map_err(|e: toml::de::Error| {
            FormatError::new(source_name, "toml", e.to_string().trim().replace('\n', " "))
        })?;
        Self::from_table(&root, source_name, setup)
    }

    /// A study from its TOML table, as [`StudyFile::parse`] reads it (for front ends that build
    /// the table themselves, such as the Python API's dicts).
    pub fn from_table(root: &Table, source_name: &str, setup: &StudySetup) -> Result<Self, FormatError> {
        let err = |key: &str, msg: String| FormatError::new(source_name, key, msg);
        if let Some(k) = root.keys().find(|k| !KEYS.contains(&k.as_str())) {
            return Err(err(k, unknown_key(k, &KEYS)));
        }
        let name = match root.get("name") {
            None => "pso".to_string(),
            Some(Value::String(s)) if !s.trim().is_empty() && !s.contains(['/', '\\']) => s.clone(),
            Some(v) => {
                return Err(err(
                    "name",
                    format!("{}: expected a non-empty name without slashes", shown(v)),
                ));
            }
        };
        let tendon_stiffness = match root.get("tendon_stiffness") {
            Some(v) => units::toml_quantity(v, Dimension::Stiffness).map_err(|m| err("tendon_stiffness", m))?,
            None => setup.true_stiffness(),
        };
        Ok(Self {
            name,
            tendon_stiffness,
            objective: objective(root.get("objective")).map_err(|m| err("objective", m))?,
            constraints: constraints(root.get("constraints"), &err)?,
            settings: settings(root.get("swarm"), &err)?,
            variables: variables(root.get("variable"), setup, &err)?,
        })
    }

    /// The design problem: the study jump with this file's stiffness, variables, objective and
    /// constraints.
    pub fn problem(&self, setup: &StudySetup) -> Result<DesignProblem, SimError> {
        Ok(DesignProblem {
            objective: self.objective,
            constraints: self.constraints,
            ..setup.problem(self.tendon_stiffness, self.variables.clone())?
        })
    }
}

/// A value as it is written in the file (strings quoted), or its type for tables and arrays.
fn shown(v: &Value) -> String {
    match v {
        Value::String(s) => format!("{s:?}"),
        Value::Integer(i) => i.to_string(),
        Value::Float(f) => f.to_string(),
        Value::Boolean(b) => b.to_string(),
        other => format!("a {}", other.type_str()),
    }
}

fn objective(v: Option<&Value>) -> Result<Objective, String> {
    const NAMES: &str = "jump_height, com_rise, liftoff_time, peak_power or air_used";
    let Some(v) = v else {
        return Ok(Objective::JumpHeight);
    };
    match v.as_str() {
        Some("jump_height") => Ok(Objective::JumpHeight),
        Some("com_rise") => Ok(Objective::ComRise),
        Some("liftoff_time") => Ok(Objective::LiftoffTime),
        Some("peak_power") => Ok(Objective::PeakPower),
        Some("air_used") => Ok(Objective::AirUsed),
        _ => Err(format!("{}: expected {NAMES}", shown(v))),
    }
}

fn constraints(v: Option<&Value>, err: &dyn Fn(&str, String) -> FormatError) -> Result<Constraints, FormatError> {
    let mut c = Constraints::default();
    let Some(v) = v else {
        return Ok(c);
    };
    let t = v.as_table().ok_or_else(|| {
        err(
            "constraints",
            "expected a table with max_pressure, no_slip, max_slide".into(),
        )
    })?;
    for (key, v) in t {
        match key.as_str() {
            "max_pressure" => {
                let p = units::toml_quantity(v, Dimension::Pressure)
                    .and_then(|p| check(Quantity::SourcePressure, p))
                    .map_err(|m| err("constraints.max_pressure", m))?;
                c.max_pressure_gauge = Some(units::abs_to_gauge(p));
            }
            "no_slip" => {
                c.no_slip = v
                    .as_bool()
                    .ok_or_else(|| err("constraints.no_slip", format!("{}: expected true or false", shown(v))))?;
            }
            "max_slide" => {
                let d = units::toml_quantity(v, Dimension::Length)
                    .ok()
                    .filter(|d| *d >= 0.0 && d.is_finite())
                    .ok_or_else(|| {
                        err(
                            "constraints.max_slide",
                            format!("{}: expected a length ≥ 0 such as \"3 mm\"", shown(v)),
                        )
                    })?;
                c.max_slide = Some(d);
            }
            other => {
                return Err(err(
                    &format!("constraints.{other}"),
                    unknown_key(other, &["max_pressure", "no_slip", "max_slide"]),
                ));
            }
        }
    }
    Ok(c)
}

fn settings(v: Option<&Value>, err: &dyn Fn(&str, String) -> FormatError) -> Result<PsoSettings, FormatError> {
    let empty = Table::new();
    let t = match v {
        None => &empty,
        Some(Value::Table(t)) => t,
        Some(_) => return Err(err("swarm", "expected a table with particles, iterations, seed".into())),
    };
    const SWARM: [&str; 3] = ["particles", "iterations", "seed"];
    if let Some(k) = t.keys().find(|k| !SWARM.contains(&k.as_str())) {
        return Err(err(&format!("swarm.{k}"), unknown_key(k, &SWARM)));
    }
    let int = |key: &str, default: u64| -> Result<u64, FormatError> {
        match t.get(key) {
            None => Ok(default),
            Some(v) => v.as_integer().filter(|&i| i > 0).map(|i| i as u64).ok_or_else(|| {
                err(
                    &format!("swarm.{key}"),
                    format!("{}: expected a positive whole number", shown(v)),
                )
            }),
        }
    };
    Ok(PsoSettings {
        particles: int("particles", 5000)? as usize,
        iterations: int("iterations", 50)? as usize,
        seed: int("seed", 1)?,
        ..PsoSettings::default()
    })
}

/// A study parameter's name → the parameter, its dimension and the plausible range its bounds
/// must lie in (none for times, slopes and scales, which the bound checks cover).
fn parameter(name: &str) -> Option<(Parameter, Dimension, Option<Quantity>)> {
    Some(match name {
        "cam_r0" => (Parameter::CamR0, Dimension::Length, None),
        "cam_slope" => (Parameter::CamSlope, Dimension::Slope, None),
        "pulley_radius" => (Parameter::PulleyRadius, Dimension::Length, Some(Quantity::PartLength)),
        "tendon_stiffness" => (
            Parameter::TendonStiffness,
            Dimension::Stiffness,
            Some(Quantity::TendonStiffness),
        ),
        "valve_open" => (Parameter::ValveOpen, Dimension::Time, None),
        "inflation_duration" => (Parameter::InflationDuration, Dimension::Time, None),
        "hip_offset" => (Parameter::HipOffset, Dimension::Time, None),
        "length_scale" => (Parameter::LengthScale, Dimension::Dimensionless, None),
        "source_pressure" => (
            Parameter::SourcePressure,
            Dimension::Pressure,
            Some(Quantity::SourcePressure),
        ),
        _ => return None,
    })
}

fn variables(
    v: Option<&Value>,
    setup: &StudySetup,
    err: &dyn Fn(&str, String) -> FormatError,
) -> Result<Vec<DesignVariable>, FormatError> {
    let list = v
        .and_then(Value::as_array)
        .filter(|l| !l.is_empty())
        .ok_or_else(|| err("variable", "missing: expected [[variable]] entries".into()))?;
    list.iter()
        .enumerate()
        .map(|(i, v)| variable(i, v, setup, err))
        .collect()
}

fn variable(
    i: usize,
    v: &Value,
    setup: &StudySetup,
    err: &dyn Fn(&str, String) -> FormatError,
) -> Result<DesignVariable, FormatError> {
    let key = format!("variable[{i}]");
    let at = |k: &str| format!("{key}.{k}");
    let t = v.as_table().ok_or_else(|| err(&key, "expected a table".into()))?;
    const VARIABLE: [&str; 5] = ["parameter", "joints", "min", "max", "log"];
    if let Some(k) = t.keys().find(|k| !VARIABLE.contains(&k.as_str())) {
        return Err(err(&at(k), unknown_key(k, &VARIABLE)));
    }
    let name = t.get("parameter").and_then(Value::as_str).unwrap_or("");
    let (parameter, dim, range) = parameter(name).ok_or_else(|| {
        err(
            &at("parameter"),
            format!(
                "{name:?}: expected cam_r0, cam_slope, pulley_radius, tendon_stiffness, valve_open, inflation_duration, hip_offset, length_scale or source_pressure"
            ),
        )
    })?;
    let group = match t.get("joints").and_then(Value::as_str).unwrap_or("all") {
        "all" => JointGroup::All,
        "hips" => JointGroup::Hips,
        "knees" => JointGroup::Knees,
        j if setup.robot.actuation.actuators.iter().any(|x| x.name == j) => JointGroup::Joint(j.to_string()),
        p if !p.is_empty() && setup.robot.actuation.actuators.iter().any(|x| x.name.starts_with(p)) => {
            JointGroup::Prefix(p.to_string())
        }
        other => {
            return Err(err(
                &at("joints"),
                format!("{other:?}: expected all, hips, knees, an actuator's name or the start of one"),
            ));
        }
    };
    let bound_of = |k: &str| {
        t.get(k)
            .ok_or_else(|| err(&at(k), format!("missing: expected a {}", dim.name())))
            .and_then(|x| units::toml_quantity(x, dim).map_err(|m| err(&at(k), m)))
            .and_then(|x| match range {
                Some(q) => check(q, x).map_err(|m| err(&at(k), m)),
                None => Ok(x),
            })
    };
    let (lo, hi) = (bound_of("min")?, bound_of("max")?);
    let log = match t.get("log") {
        None => false,
        Some(v) => v
            .as_bool()
            .ok_or_else(|| err(&at("log"), format!("{}: expected true or false", shown(v))))?,
    };
    let bound = if log { Bound::log(lo, hi) } else { Bound::linear(lo, hi) };
    bound.validate(i).map_err(|e| err(&key, e.to_string()))?;
    Ok(var(parameter, group, bound))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Robot;

    const EXAMPLE: &str = include_str!("../../../../../models/example_study.toml");

    fn setup() -> StudySetup {
        StudySetup::thesis(&Robot::jumping_robot().unwrap())
    }

    #[test]
    fn a_study_on_the_biarticular_robot_reads_its_actuation_and_groups_by_prefix() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/biarticular_study.toml");
        let (f, bi) = StudyFile::read_with_setup(&path, &setup()).unwrap();
        assert_eq!(bi.robot.actuation.actuators.len(), 6);
        assert_eq!(f.variables[2].group, JointGroup::Prefix("bi".into()));
        // The study jump puts the set-up's pulley at both joints of a bi-articular muscle.
        let job = f.problem(&bi).unwrap().base;
        let a = &job.robot.actuation.actuators[4];
        let radius = |t: &crate::transmission::Transmission| t.state(-0.1).moment_arm;
        assert_eq!(radius(&a.transmission), crate::design::STUDY_PULLEY_RADIUS);
        assert_eq!(
            radius(&a.second.as_ref().unwrap().transmission),
            crate::design::STUDY_PULLEY_RADIUS
        );
        // The robot as built has no "bi" actuators, and a missing actuation file is named.
        let text = std::fs::read_to_string(&path).unwrap();
        let plain = text.replace("actuation = \"jumping_biarticular.toml\"", "");
        let e = StudyFile::parse(&plain, "s.toml", &setup()).unwrap_err().to_string();
        assert!(e.contains("variable[2].joints") && e.contains("\"bi\""), "{e}");
        let root: Table = text
            .replace("jumping_biarticular.toml", "nothing.toml")
            .parse()
            .unwrap();
        let dir = path.parent().unwrap();
        let e = StudyFile::from_table_with_setup(&root, "s.toml", dir, &setup())
            .unwrap_err()
            .to_string();
        assert!(e.contains("s.toml: actuation") && e.contains("nothing.toml"), "{e}");
    }

    #[test]
    fn the_example_study_reads_in_si() {
        let s = setup();
        let f = StudyFile::parse(EXAMPLE, "example_study.toml", &s).unwrap();
        assert_eq!(f.objective, Objective::JumpHeight);
        assert_eq!((f.settings.particles, f.settings.iterations), (200, 20));
        assert!(f.variables.iter().any(|v| v.bound.lo == 0.02), "2 cm is 0.02 m");
        let p = f.problem(&s).unwrap();
        assert_eq!(p.variables.len(), f.variables.len());
    }

    #[test]
    fn defaults_come_from_the_model() {
        let s = setup();
        let text = "[[variable]]\nparameter = \"pulley_radius\"\nmin = \"2 cm\"\nmax = \"8 cm\"\n";
        let f = StudyFile::parse(text, "t.toml", &s).unwrap();
        assert_eq!(f.name, "pso");
        assert_eq!(f.tendon_stiffness, s.true_stiffness());
        assert_eq!(
            (f.settings.particles, f.settings.iterations, f.settings.seed),
            (5000, 50, 1)
        );
        assert_eq!(f.constraints, Constraints::default());
        assert_eq!(f.variables[0].group, JointGroup::All);
    }

    #[test]
    fn limits_are_gauge_and_stiffness_converts() {
        let text = "tendon_stiffness = \"82 N/cm\"\n[constraints]\nmax_pressure = \"450 kPa\"\nno_slip = true\n\
                    max_slide = \"3 mm\"\n[[variable]]\nparameter = \"hip_offset\"\nmin = \"-50 ms\"\nmax = \"50 ms\"\n";
        let f = StudyFile::parse(text, "t.toml", &setup()).unwrap();
        assert!((f.tendon_stiffness - 8200.0).abs() < 1e-9);
        assert_eq!(f.constraints.max_pressure_gauge, Some(450e3));
        assert!(f.constraints.no_slip);
        assert_eq!(f.constraints.max_slide, Some(0.003));
        assert_eq!((f.variables[0].bound.lo, f.variables[0].bound.hi), (-0.05, 0.05));
    }

    #[test]
    fn bad_input_names_the_key_and_value() {
        let s = setup();
        let bad = |from: &str, to: &str| {
            let e = StudyFile::parse(&EXAMPLE.replace(from, to), "s.toml", &s).unwrap_err();
            assert_eq!(e.source_name, "s.toml");
            e.to_string()
        };
        assert!(bad("\"pulley_radius\"", "\"gear_ratio\"").contains("variable[0].parameter: \"gear_ratio\""));
        assert!(bad("min = \"2 cm\"", "min = \"2 furlong\"").contains("furlong"));
        assert!(bad("joints = \"knees\"", "joints = \"elbows\"").contains("elbows"));
        assert!(bad("objective = \"jump_height\"", "objective = \"fun\"").contains("objective"));
        assert!(bad("[swarm]", "[swarm]\nparticle = 3").contains(
            "swarm.particle: unknown key: expected one of particles, iterations, seed — did you mean `particles`?"
        ));
        assert!(bad("min = \"2 cm\"", "mn = \"2 cm\"").contains(
            "variable[0].mn: unknown key: expected one of parameter, joints, min, max, log — did you mean `min`?"
        ));
        assert!(
            bad("min = \"2 cm\"", "min = \"9 cm\"").contains("variable[0]"),
            "min above max"
        );
        let e = StudyFile::parse("[[variable]\n", "s.toml", &s).unwrap_err();
        assert_eq!(e.key, "toml");
        let e = StudyFile::parse("name = \"x\"\n", "s.toml", &s).unwrap_err();
        assert_eq!(e.key, "variable");
        let e = StudyFile::read(std::path::Path::new("/nonexistent/study.toml"), &s).unwrap_err();
        assert_eq!(
            (e.key.as_str(), e.source_name.as_str()),
            ("file", "/nonexistent/study.toml")
        );
    }
}
