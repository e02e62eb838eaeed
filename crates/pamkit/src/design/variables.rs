//! Design variables of the jumping-robot studies (thesis §6.2–6.3) and how a design vector
//! is applied to a prepared jump, in place and without allocation.

use super::pso::Bound;
use crate::model::StateLayout;
use crate::sim::PreparedJump;
use crate::transmission::{LinearCam, Pulley, Transmission};

/// Which actuators (muscles, by [`crate::actuation::Actuator::name`]) a variable sets.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum JointGroup {
    /// Every actuator.
    All,
    /// Actuators whose names start with `hip`.
    Hips,
    /// Actuators whose names start with `knee`.
    Knees,
    /// One actuator by name.
    Joint(String),
    /// Actuators whose names start with this prefix (e.g. `bi` for `bi_r` and `bi_l`).
    Prefix(String),
}

impl JointGroup {
    /// Whether the group contains the actuator called `name`.
    pub fn contains(&self, name: &str) -> bool {
        match self {
            JointGroup::All => true,
            JointGroup::Hips => name.starts_with("hip"),
            JointGroup::Knees => name.starts_with("knee"),
            JointGroup::Joint(j) => j == name,
            JointGroup::Prefix(p) => name.starts_with(p.as_str()),
        }
    }

    /// Short name for column headers.
    pub fn name(&self) -> String {
        match self {
            JointGroup::All => "all".into(),
            JointGroup::Hips => "hip".into(),
            JointGroup::Knees => "knee".into(),
            JointGroup::Joint(j) | JointGroup::Prefix(j) => j.clone(),
        }
    }
}

/// What a variable changes (SI values).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Parameter {
    /// Linear cam initial radius r0, m (thesis Eq. 6.1).
    CamR0,
    /// Linear cam slope m, m/rad (thesis Eq. 6.1).
    CamSlope,
    /// Pulley radius, m.
    PulleyRadius,
    /// Series tendon stiffness, N/m (thesis Eq. 6.12).
    TendonStiffness,
    /// Valve opening time, s (the activation offset of thesis Fig. 6.10).
    ValveOpen,
    /// Inflation duration (valve open to seal), s.
    InflationDuration,
    /// Muscle length scale (thesis §6.3.2, Figs. 6.18–6.21).
    LengthScale,
    /// Source tank pressure, Pa absolute (group ignored).
    SourcePressure,
    /// Hip activation offset, s: hip valve opening minus knee valve opening; whichever
    /// group is first opens at 0 and each keeps its inflation duration (thesis Fig. 6.10;
    /// group ignored; actuators not named `hip…`, a bi-articular one included, open with the knees).
    HipOffset,
}

impl Parameter {
    /// snake_case name with SI unit, for CSV columns.
    pub fn column(self) -> &'static str {
        match self {
            Parameter::CamR0 => "cam_r0_m",
            Parameter::CamSlope => "cam_slope_m_per_rad",
            Parameter::PulleyRadius => "pulley_radius_m",
            Parameter::TendonStiffness => "tendon_stiffness_N_m",
            Parameter::ValveOpen => "valve_open_s",
            Parameter::InflationDuration => "inflation_duration_s",
            Parameter::LengthScale => "length_scale",
            Parameter::SourcePressure => "source_pressure_Pa_abs",
            Parameter::HipOffset => "hip_offset_s",
        }
    }
}

/// One design variable: a parameter, the joints it sets, and its search bounds.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignVariable {
    /// What it changes.
    pub parameter: Parameter,
    /// Which joints.
    pub group: JointGroup,
    /// Bounds (log-spaced for stiffness).
    pub bound: Bound,
}

impl DesignVariable {
    /// Column name, e.g. `knee_tendon_stiffness_N_m`.
    pub fn column(&self) -> String {
        if matches!(self.parameter, Parameter::SourcePressure | Parameter::HipOffset) {
            self.parameter.column().to_string()
        } else {
            format!("{}_{}", self.group.name(), self.parameter.column())
        }
    }
}

/// Why a design cannot be simulated (it is then scored with the infeasible penalty).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DesignError {
    /// The design vector has the wrong length.
    #[error("design has {got} values for {expected} variables")]
    Length {
        /// Values given.
        got: usize,
        /// Variables defined.
        expected: usize,
    },
    /// A transmission or valve value is impossible.
    #[error("{0}")]
    Invalid(String),
}

/// Reset `job` to `base` and apply `values` (one per variable), in place. Cams take r0 and
/// slope from the design where given and otherwise from the base transmission (a pulley
/// of radius r counts as r0 = r, m = 0); a cam uses the link length 0.55 m of the
/// jumping robot as the distance to the muscle's anchor.
pub fn apply_design(
    base: &PreparedJump,
    job: &mut PreparedJump,
    variables: &[DesignVariable],
    values: &[f64],
) -> Result<(), DesignError> {
    if values.len() != variables.len() {
        return Err(DesignError::Length {
            got: values.len(),
            expected: variables.len(),
        });
    }
    job.y0.copy_from_slice(&base.y0);
    job.robot.actuation.source_pressure = base.robot.actuation.source_pressure;
    for (i, a) in job.robot.actuation.actuators.iter_mut().enumerate() {
        let b = &base.robot.actuation.actuators[i];
        a.tendon_stiffness = b.tendon_stiffness;
        a.transmission = b.transmission.clone();
        a.valve.assign_from(&b.valve);
        a.muscle.length_scale = b.muscle.length_scale;
        let joint = a.name.as_str();
        let (mut r0, mut slope, mut cam) = match &b.transmission {
            Transmission::Pulley(p) => (p.radius(), 0.0, false),
            Transmission::Cam(c) => (c.initial_radius(), c.slope(), true),
            Transmission::Lever(_) => (0.0, 0.0, false),
        };
        let (mut open, mut duration, mut window) = match b.valve.events() {
            [o, c] => (o.time, c.time - o.time, false),
            _ => (0.0, 0.15, false),
        };
        for (v, &x) in variables.iter().zip(values) {
            if v.parameter == Parameter::HipOffset {
                open = if joint.starts_with("hip") {
                    x.max(0.0)
                } else {
                    (-x).max(0.0)
                };
                window = true;
                continue;
            }
            if v.parameter == Parameter::SourcePressure || !v.group.contains(joint) {
                continue;
            }
            match v.parameter {
                Parameter::CamR0 => {
                    r0 = x;
                    cam = true;
                }
                Parameter::CamSlope => {
                    slope = x;
                    cam = true;
                }
                Parameter::PulleyRadius => {
                    a.transmission = Pulley::new(x).map_err(|e| DesignError::Invalid(e.to_string()))?.into();
                }
                Parameter::TendonStiffness => a.tendon_stiffness = x,
                Parameter::ValveOpen => {
                    open = x;
                    window = true;
                }
                Parameter::InflationDuration => {
                    duration = x;
                    window = true;
                }
                Parameter::LengthScale => a.muscle.length_scale = x,
                Parameter::SourcePressure | Parameter::HipOffset => {}
            }
        }
        if cam {
            a.transmission = LinearCam::new(r0, slope, 0.55)
                .map_err(|e| DesignError::Invalid(e.to_string()))?
                .into();
        }
        if window {
            a.valve
                .set_window(open.max(0.0), open.max(0.0) + duration.max(0.0))
                .map_err(|e| DesignError::Invalid(e.to_string()))?;
        }
    }
    for (v, &x) in variables.iter().zip(values) {
        if v.parameter == Parameter::SourcePressure {
            job.robot.actuation.source_pressure = x;
        }
    }
    // Initial air: unpressurized muscles at their (possibly scaled) volume, the tank at its pressure.
    let l = StateLayout::new(&job.robot.model, job.robot.actuation.actuators.len());
    for i in 0..l.na {
        job.y0[l.muscles() + i] = job.robot.actuation.initial_muscle_mass(i);
    }
    job.y0[l.tank()] = job.robot.actuation.initial_tank_mass();
    Ok(())
}
