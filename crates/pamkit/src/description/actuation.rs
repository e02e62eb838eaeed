//! The actuation file (TOML): source tank, tubes, valves, muscles and one entry per
//! muscle (an actuator drives one joint, or two for a bi-articular muscle). Quantities are strings with units ("74 in", "65 psi", "8.2 kN/m");
//! a bare number is SI. Errors name the file, the key and the value.

use crate::actuation::{Actuation, Actuator, JointSpan};
use crate::muscle::{MeshSmooth, Muscle, MuscleForce, MuscleVolume, PolySurface, REFERENCE_STRETCH_STIFFNESS};
use crate::plausibility::{self, Quantity};
use crate::pneumatics::{Gas, Tank, Tube, ValveSchedule};
use crate::transmission::{JointLoads, JointStop, Lever, LinearCam, Pulley, Transmission};
use crate::units::{self, Dimension};
use toml::{Table, Value};

/// A problem in an actuation file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{source_name}: {key}: {message}")]
pub struct ActuationError {
    /// File name or label.
    pub source_name: String,
    /// Dotted key, e.g. `actuator[2].transmission.radius`, or `toml` for syntax errors.
    pub key: String,
    /// What is wrong and what was expected.
    pub message: String,
}

/// The built-in jumping robot's actuation (`models/jumping_robot.toml`).
pub const JUMPING_ROBOT_ACTUATION: &str = include_str!("../../../../models/jumping_robot.toml");

/// The jumping robot with a bi-articular hip–knee muscle per leg (`models/jumping_biarticular.toml`).
pub const JUMPING_BIARTICULAR_ACTUATION: &str = include_str!("../../../../models/jumping_biarticular.toml");

/// The jumping robot with a stop at the straight pose on every joint (`models/jumping_stops.toml`).
pub const JUMPING_STOPS_ACTUATION: &str = include_str!("../../../../models/jumping_stops.toml");

/// The built-in actuation files by name (`builtin:NAME` on the command line): their text and
/// the label errors use.
pub const BUILTIN_ACTUATIONS: [(&str, &str, &str); 3] = [
    (
        "jumping_robot",
        JUMPING_ROBOT_ACTUATION,
        "models/jumping_robot.toml (built in)",
    ),
    (
        "jumping_biarticular",
        JUMPING_BIARTICULAR_ACTUATION,
        "models/jumping_biarticular.toml (built in)",
    ),
    (
        "jumping_stops",
        JUMPING_STOPS_ACTUATION,
        "models/jumping_stops.toml (built in)",
    ),
];

/// The built-in actuation called `name`, parsed; the error lists the names.
pub fn builtin_actuation(name: &str) -> Result<Actuation, ActuationError> {
    match BUILTIN_ACTUATIONS.iter().find(|(n, _, _)| *n == name) {
        Some((_, text, label)) => parse_actuation(text, label),
        None => Err(ActuationError {
            source_name: format!("builtin:{name}"),
            key: "file".into(),
            message: format!(
                "no built-in actuation of that name: expected {}",
                BUILTIN_ACTUATIONS.map(|(n, _, _)| format!("builtin:{n}")).join(" or ")
            ),
        }),
    }
}

/// Read an actuation file from disk (the error names the path).
pub fn load_actuation_file(path: &std::path::Path) -> Result<Actuation, ActuationError> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| ActuationError {
        source_name: name.clone(),
        key: "file".into(),
        message: format!("cannot read the file: {e}"),
    })?;
    parse_actuation(&text, &name)
}

/// Parse an actuation file. Attach angles are 0 and valves sealed until a scenario sets them.
pub fn parse_actuation(text: &str, source_name: &str) -> Result<Actuation, ActuationError> {
    let root: Table = text.parse().map_err(|e: toml::de::Error| ActuationError {
        source_name: source_name.into(),
        key: "toml".into(),
        message: e.to_string().trim().replace('\n', " "),
    })?;
    let r = Reader { source_name };
    r.only(
        &root,
        "",
        &["gas", "source", "tube", "valves", "muscle", "defaults", "actuator"],
    )?;
    let empty = Table::new();
    let gas_t = r.table(&root, "", "gas")?.unwrap_or(&empty);
    r.only(
        gas_t,
        "gas",
        &["gas_constant", "temperature", "viscosity", "atmosphere"],
    )?;
    let d = Gas::default();
    let gas = Gas {
        gas_constant: r.positive(
            gas_t,
            "gas",
            "gas_constant",
            Dimension::GasConstant,
            Some(d.gas_constant),
        )?,
        temperature: r.positive(gas_t, "gas", "temperature", Dimension::Temperature, Some(d.temperature))?,
        viscosity: r.positive(gas_t, "gas", "viscosity", Dimension::Viscosity, Some(d.viscosity))?,
        atmosphere: r.positive(gas_t, "gas", "atmosphere", Dimension::Pressure, Some(d.atmosphere))?,
    };
    let src = r
        .table(&root, "", "source")?
        .ok_or_else(|| r.err("source", "missing: expected [source] with volume and pressure"))?;
    r.only(src, "source", &["volume", "pressure"])?;
    let tank = Tank {
        volume: r.plausible(src, "source", "volume", Dimension::Volume, None, Quantity::TankVolume)?,
    };
    let source_pressure = r.plausible(
        src,
        "source",
        "pressure",
        Dimension::Pressure,
        None,
        Quantity::SourcePressure,
    )?;
    if source_pressure < gas.atmosphere {
        return Err(r.err(
            "source.pressure",
            "is below atmospheric pressure: expected a gauge pressure ≥ 0 such as \"65 psi\"",
        ));
    }
    let tube_t = r
        .table(&root, "", "tube")?
        .ok_or_else(|| r.err("tube", "missing: expected [tube] with length and inner_diameter"))?;
    let tube = r.tube(tube_t, "tube", None)?;
    let valves = r.table(&root, "", "valves")?.unwrap_or(&empty);
    r.only(valves, "valves", &["sigmoid_time_constant"])?;
    let valve_time_constant = r.positive(valves, "valves", "sigmoid_time_constant", Dimension::Time, Some(1e-3))?;
    let muscle_t = r.table(&root, "", "muscle")?.unwrap_or(&empty);
    let defaults = r.table(&root, "", "defaults")?.unwrap_or(&empty);
    r.only(defaults, "defaults", &ACTUATOR_KEYS[..SHARED_KEYS])?;
    let list = match root.get("actuator") {
        None => {
            return Err(r.err("actuator", "missing: expected one [[actuator]] entry per muscle"));
        }
        Some(Value::Array(a)) => a,
        Some(_) => return Err(r.err("actuator", "must be an array of tables: write [[actuator]]")),
    };
    let mut actuators = Vec::new();
    for (i, v) in list.iter().enumerate() {
        let path = format!("actuator[{i}]");
        let t = v.as_table().ok_or_else(|| r.err(&path, "must be a table"))?;
        r.only(t, &path, ACTUATOR_KEYS)?;
        let get = |key: &str| t.get(key).or_else(|| defaults.get(key));
        // Where a value came from, for messages: this actuator's table, or [defaults].
        let at = |key: &str| {
            if t.contains_key(key) || !defaults.contains_key(key) {
                path.clone()
            } else {
                "defaults".to_string()
            }
        };
        let joint = match t.get("joint") {
            Some(Value::String(s)) => s.clone(),
            _ => {
                return Err(r.err(
                    &format!("{path}.joint"),
                    "missing: expected the name of the driven joint, e.g. \"knee_r\"",
                ));
            }
        };
        let name = match t.get("name") {
            None => joint.clone(),
            Some(Value::String(s)) if !s.trim().is_empty() && !s.contains(['=', ',', ':', ' ']) => s.clone(),
            Some(v) => {
                return Err(r.err(
                    &format!("{path}.name"),
                    &format!("{v}: expected a name without spaces, '=', ',' or ':', e.g. \"bi_r\""),
                ));
            }
        };
        if let Some(other) = actuators.iter().find(|a: &&Actuator| a.name == name) {
            let hint = if other.joint == joint {
                format!(": a second muscle on joint \"{joint}\" needs its own name = \"...\"")
            } else {
                String::new()
            };
            return Err(r.err(
                &format!("{path}.name"),
                &format!("\"{name}\" is already an actuator's name{hint}"),
            ));
        }
        let merged = |key: &str| -> Table {
            let mut m = Table::new();
            if let Some(x) = get(key) {
                m.insert(key.into(), x.clone());
            }
            m
        };
        let stretch_sign = r.drives(get("drives"), &format!("{}.drives", at("drives")))?;
        let transmission = r.transmission(get("transmission"), &format!("{}.transmission", at("transmission")))?;
        let second = match t.get("second") {
            None => None,
            Some(Value::Table(st)) => Some(r.second_joint(st, &format!("{path}.second"), &joint, &transmission)?),
            Some(_) => {
                return Err(r.err(
                    &format!("{path}.second"),
                    "expected a table { joint = \"knee_r\", drives = \"negative\" } (the second joint a bi-articular muscle spans)",
                ));
            }
        };
        let tendon_stiffness = r.plausible(
            &merged("tendon_stiffness"),
            &at("tendon_stiffness"),
            "tendon_stiffness",
            Dimension::Stiffness,
            None,
            Quantity::TendonStiffness,
        )?;
        let damping = r.plausible(
            &merged("damping"),
            &at("damping"),
            "damping",
            Dimension::Damping,
            Some(0.0),
            Quantity::Damping,
        )?;
        let (spring_k, spring_engage) = match get("spring") {
            None => (0.0, 0.0),
            Some(Value::Table(s)) => r.spring(s, &format!("{}.spring", at("spring")))?,
            Some(_) => {
                return Err(r.err(
                    &format!("{}.spring", at("spring")),
                    "expected a table { stiffness = \"2.1 N·m/rad\", engage_angle = \"0 deg\" }",
                ));
            }
        };
        let mut loads = JointLoads::new(spring_k, spring_engage, damping).map_err(|e| r.err(&path, &e.to_string()))?;
        match get("stop") {
            None => {}
            Some(Value::Table(st)) => loads = loads.with_stop(r.stop(st, &format!("{}.stop", at("stop")))?),
            Some(_) => {
                return Err(r.err(
                    &format!("{}.stop", at("stop")),
                    "expected a table { angle = \"0 deg\", stiffness = \"100 N·m/rad\", damping = \"3 s/rad\" }",
                ));
            }
        }
        let tube = match get("tube") {
            Some(Value::Table(tt)) => r.tube(tt, &format!("{}.tube", at("tube")), Some(&tube))?,
            Some(_) => return Err(r.err(&format!("{path}.tube"), "expected a table like [tube]")),
            None => tube,
        };
        let mut muscle = r.muscle(muscle_t, "muscle", &tube)?;
        if let Some(v) = get("length_scale") {
            let mut m = Table::new();
            m.insert("length_scale".into(), v.clone());
            muscle.length_scale =
                r.positive(&m, &at("length_scale"), "length_scale", Dimension::Dimensionless, None)?;
        }
        actuators.push(Actuator {
            name,
            joint,
            muscle,
            tendon_stiffness,
            transmission,
            loads,
            stretch_sign,
            attach_angle: 0.0,
            tube,
            valve: ValveSchedule::default(),
            second,
        });
    }
    Ok(Actuation {
        gas,
        tank,
        source_pressure,
        valve_time_constant,
        actuators,
    })
}

/// Keys of an `[[actuator]]`; the first [`SHARED_KEYS`] may also stand in `[defaults]`.
const ACTUATOR_KEYS: &[&str] = &[
    "joint",
    "drives",
    "transmission",
    "tendon_stiffness",
    "damping",
    "spring",
    "stop",
    "tube",
    "length_scale",
    "name",
    "second",
];

/// How many of [`ACTUATOR_KEYS`] `[defaults]` accepts (not `name` or `second`).
const SHARED_KEYS: usize = 9;

struct Reader<'a> {
    source_name: &'a str,
}

impl Reader<'_> {
    fn err(&self, key: &str, message: &str) -> ActuationError {
        ActuationError {
            source_name: self.source_name.into(),
            key: key.into(),
            message: message.into(),
        }
    }

    fn join(path: &str, key: &str) -> String {
        if path.is_empty() {
            key.to_string()
        } else {
            format!("{path}.{key}")
        }
    }

    /// Reject keys outside `allowed` (catches typos such as "lenght").
    fn only(&self, t: &Table, path: &str, allowed: &[&str]) -> Result<(), ActuationError> {
        for k in t.keys() {
            if !allowed.contains(&k.as_str()) {
                return Err(self.err(&Self::join(path, k), &crate::keys::unknown_key(k, allowed)));
            }
        }
        Ok(())
    }

    fn table<'t>(&self, t: &'t Table, path: &str, key: &str) -> Result<Option<&'t Table>, ActuationError> {
        match t.get(key) {
            None => Ok(None),
            Some(Value::Table(x)) => Ok(Some(x)),
            Some(_) => Err(self.err(&Self::join(path, key), "must be a table")),
        }
    }

    /// A quantity: a string with units, or a bare number in SI (not for pressures).
    fn quantity(
        &self,
        t: &Table,
        path: &str,
        key: &str,
        dim: Dimension,
        default: Option<f64>,
    ) -> Result<f64, ActuationError> {
        let full = Self::join(path, key);
        match t.get(key) {
            None => default.ok_or_else(|| {
                self.err(
                    &full,
                    &format!("missing: expected {} such as {}", dim.name(), example(dim)),
                )
            }),
            Some(v) => units::toml_quantity(v, dim).map_err(|m| self.err(&full, &m)),
        }
    }

    /// A quantity inside the plausible range of `q` ([`crate::plausibility::RULES`]).
    fn plausible(
        &self,
        t: &Table,
        path: &str,
        key: &str,
        dim: Dimension,
        default: Option<f64>,
        q: Quantity,
    ) -> Result<f64, ActuationError> {
        let v = self.quantity(t, path, key, dim, default)?;
        plausibility::check(q, v).map_err(|m| self.err(&Self::join(path, key), &m))
    }

    fn positive(
        &self,
        t: &Table,
        path: &str,
        key: &str,
        dim: Dimension,
        default: Option<f64>,
    ) -> Result<f64, ActuationError> {
        let v = self.quantity(t, path, key, dim, default)?;
        if v <= 0.0 {
            return Err(self.err(
                &Self::join(path, key),
                &format!("{v} {} must be positive", dim.si_unit()),
            ));
        }
        Ok(v)
    }

    /// The direction a muscle pulls its joint: its stretch sign (+1 toward negative angles).
    fn drives(&self, v: Option<&Value>, path: &str) -> Result<f64, ActuationError> {
        const EXPECTED: &str = "expected \"negative\" or \"positive\" (the joint direction the muscle pulls toward)";
        match v.and_then(Value::as_str) {
            Some("negative") => Ok(1.0),
            Some("positive") => Ok(-1.0),
            Some(other) => Err(self.err(path, &format!("\"{other}\": {EXPECTED}"))),
            None => Err(self.err(path, &format!("missing: {EXPECTED}"))),
        }
    }

    /// The second joint of a bi-articular muscle; its transmission defaults to the first's.
    fn second_joint(
        &self,
        t: &Table,
        path: &str,
        first: &str,
        first_transmission: &Transmission,
    ) -> Result<JointSpan, ActuationError> {
        self.only(t, path, &["joint", "drives", "transmission"])?;
        let joint = match t.get("joint") {
            Some(Value::String(j)) if j != first => j.clone(),
            Some(Value::String(j)) => {
                return Err(self.err(
                    &Self::join(path, "joint"),
                    &format!("\"{j}\" is the muscle's first joint: expected another joint it spans"),
                ));
            }
            _ => {
                return Err(self.err(
                    &Self::join(path, "joint"),
                    "missing: expected the name of the second joint the muscle spans, e.g. \"knee_r\"",
                ));
            }
        };
        let transmission = match t.get("transmission") {
            None => first_transmission.clone(),
            v => self.transmission(v, &Self::join(path, "transmission"))?,
        };
        Ok(JointSpan {
            joint,
            transmission,
            stretch_sign: self.drives(t.get("drives"), &Self::join(path, "drives"))?,
            attach_angle: 0.0,
        })
    }

    /// An antagonistic spring: stiffness (N·m/rad) and the absolute joint angle it engages at (rad).
    fn spring(&self, t: &Table, path: &str) -> Result<(f64, f64), ActuationError> {
        if t.contains_key("engage") {
            return Err(self.err(
                &Self::join(path, "engage"),
                "was renamed engage_angle and now means the absolute joint angle at which the spring \
                 engages, in the robot file's own convention (e.g. engage_angle = \"0 deg\" for the \
                 straight pose), no longer an angle relative to the start pose",
            ));
        }
        self.only(t, path, &["stiffness", "engage_angle"])?;
        let k = self.plausible(
            t,
            path,
            "stiffness",
            Dimension::TorsionalStiffness,
            None,
            Quantity::SpringStiffness,
        )?;
        let engage = self.quantity(t, path, "engage_angle", Dimension::Angle, None)?;
        Ok((k, engage))
    }

    /// A mechanical stop: the absolute joint angle beyond which the joint cannot swing in the
    /// muscle's pulling direction (rad), its stiffness (N·m/rad) and Hunt–Crossley damping (s/rad).
    fn stop(&self, t: &Table, path: &str) -> Result<JointStop, ActuationError> {
        self.only(t, path, &["angle", "stiffness", "damping"])?;
        let angle = self.quantity(t, path, "angle", Dimension::Angle, None)?;
        let stiffness = self.positive(t, path, "stiffness", Dimension::TorsionalStiffness, None)?;
        let damping = self.quantity(t, path, "damping", Dimension::PerAngularRate, Some(0.0))?;
        JointStop::new(angle, stiffness, damping).map_err(|e| self.err(path, &e.to_string()))
    }

    fn tube(&self, t: &Table, path: &str, base: Option<&Tube>) -> Result<Tube, ActuationError> {
        self.only(t, path, &["length", "inner_diameter", "roughness"])?;
        let tube = Tube {
            length: self.plausible(
                t,
                path,
                "length",
                Dimension::Length,
                base.map(|b| b.length),
                Quantity::PartLength,
            )?,
            diameter: self.plausible(
                t,
                path,
                "inner_diameter",
                Dimension::Length,
                base.map(|b| b.diameter),
                Quantity::TubeDiameter,
            )?,
            roughness: self.plausible(
                t,
                path,
                "roughness",
                Dimension::Length,
                Some(base.map_or(1e-5, |b| b.roughness)),
                Quantity::Roughness,
            )?,
        };
        Ok(tube)
    }

    fn transmission(&self, v: Option<&Value>, path: &str) -> Result<Transmission, ActuationError> {
        let t = match v {
            Some(Value::Table(t)) => t,
            None => return Err(self.err(path, "missing: expected e.g. { type = \"pulley\", radius = \"4 cm\" }")),
            Some(_) => {
                return Err(self.err(
                    path,
                    "expected a table such as { type = \"pulley\", radius = \"4 cm\" }",
                ));
            }
        };
        let kind = t.get("type").and_then(Value::as_str).unwrap_or("");
        let bad = |e: crate::transmission::TransmissionError| self.err(path, &e.to_string());
        match kind {
            "pulley" => {
                self.only(t, path, &["type", "radius"])?;
                Ok(
                    Pulley::new(self.plausible(t, path, "radius", Dimension::Length, None, Quantity::PartLength)?)
                        .map_err(bad)?
                        .into(),
                )
            }
            "cam" => {
                self.only(t, path, &["type", "r0", "slope", "link_length"])?;
                let r0 = self.plausible(t, path, "r0", Dimension::Length, None, Quantity::PartLength)?;
                let m = self.quantity(t, path, "slope", Dimension::Slope, None)?;
                let d = self.plausible(
                    t,
                    path,
                    "link_length",
                    Dimension::Length,
                    Some(0.55),
                    Quantity::PartLength,
                )?;
                Ok(LinearCam::new(r0, m, d).map_err(bad)?.into())
            }
            "lever" => {
                self.only(
                    t,
                    path,
                    &["type", "length", "mounting_angle", "anchor_distance", "attach_flexion"],
                )?;
                let b = self.plausible(t, path, "length", Dimension::Length, None, Quantity::PartLength)?;
                let a = self.quantity(t, path, "mounting_angle", Dimension::Angle, Some(0.0))?;
                let dd = self.plausible(
                    t,
                    path,
                    "anchor_distance",
                    Dimension::Length,
                    Some(0.3),
                    Quantity::PartLength,
                )?;
                let f = self.quantity(
                    t,
                    path,
                    "attach_flexion",
                    Dimension::Angle,
                    Some(std::f64::consts::FRAC_PI_2),
                )?;
                Ok(Lever::new(b, a, dd, f).map_err(bad)?.into())
            }
            other => Err(self.err(
                &format!("{path}.type"),
                &format!("\"{other}\": expected \"pulley\", \"cam\" or \"lever\""),
            )),
        }
    }

    fn muscle(&self, t: &Table, path: &str, tube: &Tube) -> Result<Muscle, ActuationError> {
        self.only(
            t,
            path,
            &[
                "force_model",
                "surface_terms_cm_kPa",
                "stretch_stiffness",
                "volume_cm3",
                "volume_valid_to",
                "dead_volume",
                "length_scale",
            ],
        )?;
        let stretch = self.positive(
            t,
            path,
            "stretch_stiffness",
            Dimension::Stiffness,
            Some(REFERENCE_STRETCH_STIFFNESS),
        )?;
        let force = match t.get("force_model").and_then(Value::as_str).unwrap_or("mesh_smooth") {
            "mesh_smooth" => MuscleForce::MeshSmooth(MeshSmooth::new(true)),
            "mesh_smooth_raw" => MuscleForce::MeshSmooth(MeshSmooth::new(false)),
            "reference_cubic" => MuscleForce::Surface(PolySurface {
                stretch_stiffness: stretch,
                ..PolySurface::mesh_reference_cubic()
            }),
            "surface" => {
                let key = Self::join(path, "surface_terms_cm_kPa");
                let terms = t.get("surface_terms_cm_kPa").and_then(Value::as_array).ok_or_else(|| {
                    self.err(
                        &key,
                        "missing: expected [[c_power, p_power, coefficient], ...] with c in cm, p in kPa gauge, F in N",
                    )
                })?;
                let mut out = Vec::new();
                for (k, term) in terms.iter().enumerate() {
                    let triple = term.as_array().filter(|a| a.len() == 3);
                    let parsed = triple.and_then(|a| {
                        let i = a[0].as_integer().filter(|&x| (0..=9).contains(&x))?;
                        let j = a[1].as_integer().filter(|&x| (0..=9).contains(&x))?;
                        let c = a[2].as_float().or_else(|| a[2].as_integer().map(|x| x as f64))?;
                        // Finite in SI too (c in m, p in Pa): NaN or 1e308 at c⁹ would not be.
                        let si = c * 100f64.powi(i as i32) * 1e-3f64.powi(j as i32);
                        si.is_finite().then_some((i as u32, j as u32, c))
                    });
                    out.push(parsed.ok_or_else(|| {
                        self.err(
                            &format!("{key}[{k}]"),
                            "expected [c_power, p_power, coefficient] with powers 0–9 and a finite coefficient",
                        )
                    })?);
                }
                MuscleForce::Surface(PolySurface::from_cm_kpa(&out, stretch))
            }
            other => {
                return Err(self.err(
                    &Self::join(path, "force_model"),
                    &format!("\"{other}\": expected mesh_smooth, mesh_smooth_raw, reference_cubic or surface"),
                ));
            }
        };
        let volume = match t.get("volume_cm3") {
            None => MuscleVolume::mesh_table_4_1(),
            Some(Value::Array(a)) => {
                let coeffs: Option<Vec<f64>> = a
                    .iter()
                    .map(|x| x.as_float().or_else(|| x.as_integer().map(|i| i as f64)))
                    .collect();
                // Finite in SI too (m³ per mᵏ): NaN, or 0 × 100ᵏ overflowing for k > 153, would not be.
                let finite = |c: &Vec<f64>| {
                    c.iter()
                        .enumerate()
                        .all(|(k, b)| (b * 1e-6 * 100f64.powi(k as i32)).is_finite())
                };
                let coeffs = coeffs.filter(|c| !c.is_empty() && finite(c)).ok_or_else(|| {
                    self.err(
                        &Self::join(path, "volume_cm3"),
                        "expected finite polynomial coefficients [β0, β1, ...] in cm³ per cmᵏ",
                    )
                })?;
                MuscleVolume::polynomial_cm(
                    &coeffs,
                    self.positive(t, path, "volume_valid_to", Dimension::Length, Some(0.07))?,
                )
            }
            Some(_) => return Err(self.err(&Self::join(path, "volume_cm3"), "expected an array of numbers")),
        };
        let dead_volume = match t.get("dead_volume") {
            None => tube.volume(),
            Some(Value::String(s)) if s == "tube" => tube.volume(),
            Some(_) => self.plausible(t, path, "dead_volume", Dimension::Volume, None, Quantity::DeadVolume)?,
        };
        Ok(Muscle {
            force,
            volume,
            dead_volume,
            length_scale: self.positive(t, path, "length_scale", Dimension::Dimensionless, Some(1.0))?,
        })
    }
}

fn example(dim: Dimension) -> &'static str {
    match dim {
        Dimension::Length => "\"4 cm\"",
        Dimension::Pressure => "\"65 psi\"",
        Dimension::Stiffness => "\"8.2 kN/m\"",
        Dimension::Volume => "\"1.475 L\"",
        Dimension::Time => "\"1 ms\"",
        Dimension::Angle => "\"10 deg\"",
        _ => "\"<number> <unit>\"",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn built_in_actuation_has_the_thesis_values() {
        let a = parse_actuation(JUMPING_ROBOT_ACTUATION, "jumping_robot.toml").unwrap();
        assert_relative_eq!(a.tank.volume, 1.475e-3, max_relative = 1e-12);
        assert_relative_eq!(
            a.source_pressure,
            65.0 * 6894.757293168361 + 101_325.0,
            max_relative = 1e-12
        );
        assert_relative_eq!(a.valve_time_constant, 1e-3);
        let names: Vec<&str> = a.actuators.iter().map(|x| x.joint.as_str()).collect();
        assert_eq!(names, ["knee_r", "hip_r", "hip_l", "knee_l"]);
        for x in &a.actuators {
            assert_relative_eq!(x.tube.length, 74.0 * 0.0254, max_relative = 1e-12);
            assert_relative_eq!(x.tube.diameter, 0.1575 * 0.0254, max_relative = 1e-12);
            assert_relative_eq!(x.tendon_stiffness, 8200.0);
            assert_relative_eq!(x.muscle.dead_volume, x.tube.volume(), max_relative = 1e-12);
            assert_relative_eq!(x.transmission.state(-0.1).moment_arm, 0.04, max_relative = 1e-12);
            assert_relative_eq!(x.loads.damping, 0.03);
            let k = if x.joint.starts_with("knee") { 2.1 } else { 2.5 };
            assert_relative_eq!(x.loads.spring_stiffness, k);
            assert_eq!(x.stretch_sign, if x.joint.starts_with("knee") { 1.0 } else { -1.0 });
        }
        // The unpressurized muscle holds the reference air mass (shared/reference/mesh-muscle.md).
        assert_relative_eq!(a.initial_muscle_mass(0), 7.873e-5, max_relative = 5e-4);
    }

    fn err(text: &str) -> String {
        parse_actuation(text, "t.toml").unwrap_err().to_string()
    }

    const BASE: &str = r#"
[source]
volume = "1.5 L"
pressure = "550 kPa"
[tube]
length = "74 in"
inner_diameter = "0.1575 in"
[[actuator]]
joint = "knee_r"
drives = "negative"
tendon_stiffness = "80 N/cm"
transmission = { type = "pulley", radius = "4.5 cm" }
"#;

    #[test]
    fn minimal_file_with_defaults() {
        let a = parse_actuation(BASE, "t.toml").unwrap();
        assert_relative_eq!(a.actuators[0].tendon_stiffness, 8000.0);
        assert_relative_eq!(a.source_pressure, 651_325.0);
        assert_eq!(a.gas, Gas::default());
    }

    #[test]
    fn errors_name_the_key_and_value() {
        let e = err(&BASE.replace("length = \"74 in\"", "lenght = \"74 in\""));
        assert!(e.contains("t.toml: tube.lenght: unknown key"), "{e}");
        assert!(e.contains("did you mean `length`?"), "{e}");
        let e = err(&BASE.replace("\"4.5 cm\"", "\"4.5 furlong\""));
        assert!(
            e.contains("actuator[0].transmission.radius") && e.contains("furlong"),
            "{e}"
        );
        let e = err(&BASE.replace("\"pulley\"", "\"gear\""));
        assert!(e.contains("actuator[0].transmission.type") && e.contains("gear"), "{e}");
        let e = err(&BASE.replace("\"negative\"", "\"inward\""));
        assert!(e.contains("actuator[0].drives") && e.contains("inward"), "{e}");
        let e = err(&BASE.replace("length = \"74 in\"", "length = \"-74 in\""));
        assert!(e.contains("tube.length") && e.contains("0.0001 to 10 m"), "{e}");
        let e = err(&BASE.replace(
            "{ type = \"pulley\", radius = \"4.5 cm\" }",
            "{ type = \"cam\", r0 = \"0 cm\", slope = \"-2 cm/rad\" }",
        ));
        assert!(e.contains("actuator[0].transmission") && e.contains("cam"), "{e}");
        // A bad value in [defaults] is reported there, not at the first actuator using it.
        let e = err(&BASE.replace("[[actuator]]", "[defaults]\ndamping = \"3 furlong\"\n\n[[actuator]]"));
        assert!(e.contains("defaults.damping") && !e.contains("actuator[0]"), "{e}");
        let e = err("[source\nvolume = 1");
        assert!(e.starts_with("t.toml: toml:"), "{e}");
        let e = err(&BASE.replace("pressure = \"550 kPa\"", "pressure = \"50 kPa abs\""));
        assert!(e.contains("source.pressure") && e.contains("below atmospheric"), "{e}");
        // Found by the fuzz tests: coefficients that are not finite (in SI) are refused.
        let e = err(&format!("{BASE}[muscle]\nvolume_cm3 = [42.43, nan]\n"));
        assert!(e.contains("muscle.volume_cm3") && e.contains("finite"), "{e}");
        let zeros = vec!["0"; 160].join(", ");
        assert!(err(&format!("{BASE}[muscle]\nvolume_cm3 = [{zeros}]\n")).contains("muscle.volume_cm3"));
        let e = err(&format!(
            "{BASE}[muscle]\nforce_model = \"surface\"\nsurface_terms_cm_kPa = [[0, 0, 1.0], [9, 0, 1e300]]\n"
        ));
        assert!(
            e.contains("muscle.surface_terms_cm_kPa[1]") && e.contains("finite"),
            "{e}"
        );
        assert!(
            err(&format!(
                "{BASE}[muscle]\nforce_model = \"surface\"\nsurface_terms_cm_kPa = [[0, 0, nan]]\n"
            ))
            .contains("finite")
        );
        let e = err(&BASE.replace("inner_diameter = \"0.1575 in\"", "inner_diameter = 1e308"));
        assert!(
            e.contains("tube.inner_diameter") && e.contains("plausible tube inner diameter"),
            "{e}"
        );
        let e = err(&format!("{BASE}[muscle]\ndead_volume = -1\n"));
        assert!(
            e.contains("muscle.dead_volume") && e.contains("plausible dead volume"),
            "{e}"
        );
        // Found by the fuzz tests: a bad value from [defaults] is reported there, not at an
        // actuator entry that does not hold it.
        let e = err(&BASE.replace(
            "transmission = { type = \"pulley\", radius = \"4.5 cm\" }",
            "[defaults]\ntransmission = { type = \"pulley\", radius = \"4.5 cm\", x = 1 }",
        ));
        assert!(e.contains("t.toml: defaults.transmission.x: unknown key"), "{e}");
        let e = err(&BASE.replace(
            "tendon_stiffness = \"80 N/cm\"",
            "[defaults]\ntendon_stiffness = \"-80 N/cm\"",
        ));
        assert!(
            e.contains("defaults.tendon_stiffness") && e.contains("plausible tendon stiffness"),
            "{e}"
        );
        let twice = format!("{BASE}\n[[actuator]]\njoint = \"knee_r\"\ndrives = \"negative\"\n");
        assert!(err(&twice).contains("a second muscle on joint \"knee_r\" needs its own name"));
    }

    #[test]
    fn springs_engage_at_an_absolute_angle_and_the_old_key_is_refused() {
        let with = |spring: &str| format!("{BASE}spring = {spring}\n");
        let a = parse_actuation(
            &with(r#"{ stiffness = "2.1 N·m/rad", engage_angle = "-10 deg" }"#),
            "t.toml",
        )
        .unwrap();
        assert_relative_eq!(a.actuators[0].loads.spring_stiffness, 2.1);
        assert_relative_eq!(a.actuators[0].loads.spring_engage_angle, (-10f64).to_radians());
        let e = err(&with(r#"{ stiffness = "2.1 N·m/rad", engage = "0 deg" }"#));
        assert!(
            e.contains("actuator[0].spring.engage") && e.contains("engage_angle") && e.contains("absolute"),
            "{e}"
        );
        let e = err(&with(r#"{ stiffness = "2.1 N·m/rad" }"#));
        assert!(
            e.contains("actuator[0].spring.engage_angle") && e.contains("missing"),
            "{e}"
        );
        // The ch. 6 text's stiffness unit parses.
        let k = parse_actuation(&BASE.replace("\"80 N/cm\"", "\"80 kN/cm\""), "t.toml").unwrap();
        assert_relative_eq!(k.actuators[0].tendon_stiffness, 8e6);
    }
    #[test]
    fn a_stop_reads_its_angle_stiffness_and_damping_and_names_a_bad_key() {
        let with = |stop: &str| format!("{BASE}stop = {stop}\n");
        let a = parse_actuation(
            &with(r#"{ angle = "-5 deg", stiffness = "100 N·m/rad", damping = "0.05 s/deg" }"#),
            "t.toml",
        )
        .unwrap();
        let st = a.actuators[0].loads.stop.expect("the stop");
        assert_relative_eq!(st.angle, (-5f64).to_radians());
        assert_relative_eq!(st.stiffness, 100.0);
        assert_relative_eq!(st.damping, 0.05 * 180.0 / std::f64::consts::PI);
        let free = parse_actuation(&with(r#"{ angle = "0 deg", stiffness = "1 N·m/rad" }"#), "t.toml").unwrap();
        assert_eq!(
            free.actuators[0].loads.stop.unwrap().damping,
            0.0,
            "damping defaults to 0"
        );
        assert!(
            parse_actuation(BASE, "t.toml").unwrap().actuators[0]
                .loads
                .stop
                .is_none()
        );
        for (stop, words) in [
            (
                r#"{ stiffness = "100 N·m/rad" }"#,
                &["actuator[0].stop.angle", "missing"][..],
            ),
            (r#"{ angle = "0 deg" }"#, &["actuator[0].stop.stiffness", "missing"]),
            (
                r#"{ angle = "0 deg", stiffness = "0 N·m/rad" }"#,
                &["actuator[0].stop.stiffness", "positive"],
            ),
            (
                r#"{ angle = "0 deg", stiffness = "1 N·m/rad", damping = "-1 s/rad" }"#,
                &["stop damping", "-1"],
            ),
            (
                r#"{ angle = "0 deg", stiffness = "1 N·m/rad", damping = "1 s" }"#,
                &["actuator[0].stop.damping", "s/rad"],
            ),
            (
                r#"{ angle = "0 deg", stiffness = "1 N·m/rad", limit = 1 }"#,
                &["actuator[0].stop.limit", "unknown key"],
            ),
            ("\"0 deg\"", &["actuator[0].stop", "expected a table"]),
        ] {
            let e = err(&with(stop));
            assert!(words.iter().all(|w| e.contains(w)), "{stop}: {e}");
        }
    }
}
