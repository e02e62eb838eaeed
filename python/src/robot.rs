//! `pamkit.Robot`: an immutable robot (multibody + muscles + pneumatic network).

use crate::errors;
use pamkit::description::actuation::{JUMPING_ROBOT_ACTUATION, load_actuation_file, parse_actuation};
use pamkit::description::{load_robot_file, parse_sdf};
use pamkit::plausibility::{self, Quantity};
use pamkit::robots::jumping;
use pamkit::transmission::{Pulley, Transmission};
use pamkit::units::{self, Dimension};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::PathBuf;
use std::sync::Arc;

/// A robot: its links and joints (SDF/URDF), muscles, tendons, transmissions and tank (actuation
/// TOML). Immutable; `with_tendon_stiffness` returns a changed copy.
///
/// >>> import pamkit
/// >>> robot = pamkit.Robot.builtin()
/// >>> robot.name, round(robot.mass, 2)
/// ('jumping_robot', 2.31)
#[pyclass(frozen, module = "pamkit")]
pub struct Robot {
    /// The library's robot, shared by the jobs made from it.
    pub inner: Arc<pamkit::model::Robot>,
}

impl Robot {
    /// A copy with `set` applied to the actuators each keyword names (a joint, a prefix or
    /// `all`), with the keyword's value as a quantity of `dim`, checked against `range`.
    fn with_each(
        &self,
        groups: Option<&Bound<'_, PyDict>>,
        dim: Dimension,
        range: Quantity,
        mut set: impl FnMut(&mut pamkit::actuation::Actuator, f64) -> PyResult<()>,
    ) -> PyResult<Self> {
        let mut r = (*self.inner).clone();
        let Some(groups) = groups else {
            return Ok(Self::wrap(r));
        };
        for (k, v) in groups.iter() {
            let name: String = k.extract()?;
            let x = quantity(&name, &v, dim, Some(range))?;
            let mut hit = false;
            for a in r
                .actuation
                .actuators
                .iter_mut()
                .filter(|a| name == "all" || a.name.starts_with(&name))
            {
                set(a, x).map_err(|e| errors::input(format!("{name}: {e}")))?;
                hit = true;
            }
            if !hit {
                let joints: Vec<&str> = r.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
                return Err(errors::input(format!(
                    "{name}: no actuator matches: expected an actuator's name (its joint's, unless it has its own), a prefix of one or \"all\" ({})",
                    joints.join(", ")
                )));
            }
        }
        Ok(Self::wrap(r))
    }

    /// Wrap a library robot.
    pub fn wrap(inner: pamkit::model::Robot) -> Self {
        Self { inner: Arc::new(inner) }
    }
}

/// The built-in jumping robot (thesis ch. 5), as `pamkit simulate` loads it.
pub fn builtin_robot() -> PyResult<pamkit::model::Robot> {
    let model = parse_sdf(jumping::SDF, jumping::SDF_NAME).map_err(errors::file)?;
    let actuation =
        parse_actuation(JUMPING_ROBOT_ACTUATION, "models/jumping_robot.toml (built in)").map_err(errors::file)?;
    pamkit::model::Robot::new(model, actuation).map_err(errors::input)
}

/// A quantity given as a number (SI) or a unit string, checked against its plausible range.
pub fn quantity(key: &str, value: &Bound<'_, PyAny>, dim: Dimension, range: Option<Quantity>) -> PyResult<f64> {
    let x = if let Ok(s) = value.extract::<String>() {
        units::parse(&s, dim).map_err(|e| errors::unit(format!("{key}: {s:?}: {e}")))?
    } else if let Ok(x) = value.extract::<f64>() {
        if dim == Dimension::Pressure {
            return Err(errors::unit(format!(
                "{key}: {x}: give a unit (\"65 psi\" is gauge, \"448 kPa abs\" is absolute)"
            )));
        }
        x
    } else {
        return Err(errors::input(format!(
            "{key}: expected a number (SI) or a string with a unit, got {}",
            value.get_type().name()?
        )));
    };
    match range {
        Some(q) => plausibility::check(q, x).map_err(|e| errors::unit(format!("{key}: {e}"))),
        None => Ok(x),
    }
}

#[pymethods]
impl Robot {
    /// The built-in planar two-legged jumping robot of thesis ch. 5 (65 psi tank), with the
    /// built-in actuation `actuation`: `"jumping_robot"` (as built), `"jumping_biarticular"`
    /// (one bi-articular hip–knee muscle per leg added) or `"jumping_stops"` (a stop at the
    /// straight pose on every joint, so the legs neither hyperextend nor cross in the air).
    ///
    /// >>> pamkit.Robot.builtin().joints
    /// ['hip_r', 'knee_r', 'hip_l', 'knee_l']
    #[staticmethod]
    #[pyo3(signature = (actuation = "jumping_robot"))]
    fn builtin(actuation: &str) -> PyResult<Self> {
        if actuation == "jumping_robot" {
            return Ok(Self::wrap(builtin_robot()?));
        }
        let model = parse_sdf(jumping::SDF, jumping::SDF_NAME).map_err(errors::file)?;
        let act = pamkit::description::actuation::builtin_actuation(actuation)
            .map_err(|e| errors::input(format!("actuation: {e}")))?;
        Ok(Self::wrap(
            pamkit::model::Robot::new(model, act).map_err(errors::input)?,
        ))
    }

    /// A robot from a description file (`.sdf` or `.urdf` with pamkit's contact extension) and
    /// an actuation file (`.toml`), as `pamkit simulate` reads them.
    ///
    /// >>> robot = pamkit.Robot.from_files("models/jumping_robot.urdf", "models/jumping_robot.toml")
    #[staticmethod]
    fn from_files(description: PathBuf, actuation: PathBuf) -> PyResult<Self> {
        let model = load_robot_file(&description).map_err(errors::file)?;
        let act = load_actuation_file(&actuation).map_err(errors::file)?;
        let robot = pamkit::model::Robot::new(model, act).map_err(|e| {
            errors::file(format!(
                "{} and {} do not fit together: {e}",
                description.display(),
                actuation.display()
            ))
        })?;
        Ok(Self::wrap(robot))
    }

    /// The robot's name (from its description file).
    #[getter]
    fn name(&self) -> String {
        self.inner.model.name.clone()
    }

    /// The moving joints' names, in the order of the trajectory columns.
    #[getter]
    fn joints(&self) -> Vec<String> {
        self.inner.model.q_names().into_iter().map(String::from).collect()
    }

    /// The actuators' names (a muscle's joint, unless the file names it), in file order.
    #[getter]
    fn actuators(&self) -> Vec<String> {
        self.inner.actuation.actuators.iter().map(|a| a.name.clone()).collect()
    }

    /// Total mass, kg.
    #[getter]
    fn mass(&self) -> f64 {
        self.inner.model.total_mass()
    }

    /// Torso height standing straight, m (jump heights are measured from it).
    #[getter]
    fn standing_height(&self) -> f64 {
        self.inner.standing_height
    }

    /// Everything readable about the robot as plain Python data, SI units (names say them).
    ///
    /// >>> [a["tendon_stiffness_N_m"] for a in pamkit.Robot.builtin().to_dict()["actuators"]]
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let r = &self.inner;
        let d = PyDict::new(py);
        d.set_item("name", &r.model.name)?;
        d.set_item("mass_kg", r.model.total_mass())?;
        d.set_item("standing_height_m", r.standing_height)?;
        let links = PyList::empty(py);
        for l in &r.model.links {
            let x = PyDict::new(py);
            x.set_item("name", &l.name)?;
            x.set_item("mass_kg", l.inertia.mass)?;
            links.append(x)?;
        }
        d.set_item("links", links)?;
        let joints = PyList::empty(py);
        for j in &r.model.joints {
            let x = PyDict::new(py);
            x.set_item("name", &j.name)?;
            x.set_item("kind", j.kind.name())?;
            joints.append(x)?;
        }
        d.set_item("joints", joints)?;
        let atm = r.actuation.gas.atmosphere;
        d.set_item("source_pressure_kPa_gauge", (r.actuation.source_pressure - atm) * 1e-3)?;
        d.set_item("tank_volume_m3", r.actuation.tank.volume)?;
        let acts = PyList::empty(py);
        for a in &r.actuation.actuators {
            let x = PyDict::new(py);
            x.set_item("name", &a.name)?;
            x.set_item("joint", &a.joint)?;
            x.set_item("second_joint", a.second.as_ref().map(|s| s.joint.as_str()))?;
            x.set_item("tendon_stiffness_N_m", a.tendon_stiffness)?;
            x.set_item("muscle_length_scale", a.muscle.length_scale)?;
            x.set_item("dead_volume_m3", a.muscle.dead_volume)?;
            let t = PyDict::new(py);
            match &a.transmission {
                Transmission::Pulley(p) => {
                    t.set_item("kind", "pulley")?;
                    t.set_item("radius_m", p.radius())?;
                }
                Transmission::Cam(c) => {
                    t.set_item("kind", "cam")?;
                    t.set_item("initial_radius_m", c.initial_radius())?;
                    t.set_item("slope_m_per_rad", c.slope())?;
                }
                Transmission::Lever(l) => {
                    t.set_item("kind", "lever")?;
                    t.set_item("length_m", l.length())?;
                }
            }
            x.set_item("transmission", t)?;
            acts.append(x)?;
        }
        d.set_item("actuators", acts)?;
        Ok(d)
    }

    /// A copy with other series-tendon stiffnesses: keywords are a joint, a joint-name prefix
    /// (`hip`, `knee`) or `all`; values N/m or unit strings.
    ///
    /// >>> stiff = robot.with_tendon_stiffness(hip="100 N/cm", knee=2e4)
    #[pyo3(signature = (**groups))]
    fn with_tendon_stiffness(&self, groups: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        self.with_each(groups, Dimension::Stiffness, Quantity::TendonStiffness, |a, k| {
            a.tendon_stiffness = k;
            Ok(())
        })
    }

    /// A copy with pulleys of other radii (a cam or lever becomes a pulley): keywords as for
    /// `with_tendon_stiffness`; values m or unit strings.
    ///
    /// >>> big = robot.with_pulley_radius(all="4.5 cm")
    #[pyo3(signature = (**groups))]
    fn with_pulley_radius(&self, groups: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        self.with_each(groups, Dimension::Length, Quantity::PartLength, |a, r| {
            a.transmission = Transmission::Pulley(Pulley::new(r).map_err(errors::input)?);
            Ok(())
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "Robot({:?}, {} links, actuators {:?}, {:.3} kg)",
            self.inner.model.name,
            self.inner.model.links.len(),
            self.actuators(),
            self.inner.model.total_mass()
        )
    }
}
