//! The joint-torque sub-graph of the jump planner (thesis §5.1.4, Fig. 5.4) and the
//! collocation factors that chain its nodes in time (§5.1.2, Eqs. 5.5, 5.14, 5.16).
//!
//! Every residual reproduces, generically over [`AdScalar`](crate::plan::graph::AdScalar),
//! the `f64` model the simulator integrates ([`crate::actuation::actuation_update`] and the
//! functions it calls), so a simulated trajectory written into the graph's variables has
//! near-zero residuals:
//!
//! | factor | equation | keys | residual unit |
//! |---|---|---|---|
//! | [`IdealGas`], [`TankGas`] | Eq. 5.11 | p, m (, V) | kPa |
//! | [`TubeFlow`] | Eq. 4.14 | ṁ, p_up, p_down | g/s |
//! | [`MuscleVolumeFactor`] | Eq. 4.15, Table 4.1 | V, c | cm³ |
//! | [`MuscleForceFactor`] | Eq. 4.17 / mesh model | F, p, c | N |
//! | [`TendonFactor`] | Eq. 5.17 + Hooke | F, c, q | N |
//! | [`JointTorque`] | Eq. 5.18 | τ, F, q, q̇ | N·m |
//! | [`BiarticularTendon`] | Eq. 5.17 at two joints + Hooke | F, c, q₁, q₂ | N |
//! | [`JointTorqueSum`] | Eq. 5.18 per muscle span | τ, q, q̇, F₁…Fₙ | N·m |
//! | [`ValveStepMass`] | Eqs. 5.13 + 5.16, window integrated over the step | m, ṁ_open, t, t_o, t_c | mg (scale) |
//! | [`WindowedStepAir`], [`WindowedIntervalAir`] | the same over several windows (inflate and vent) | a, ṁ…, t, t_o, t_c… | mg (scale) |
//! | [`AirConservation`] | Eq. 5.14, flows integrated as the muscles' gain | m_s, m | mg (scale) |
//! | [`KnotTime`] | §5.1.2 | t, Δt_p | s (scale) |
//!
//! Pressures are **absolute** Pa in the graph (the force models take the gauge pressure
//! `p − p_atm` internally, as the simulator does). Joint variables are the robot's joint
//! angle `q` and rate `q̇`; the factors apply the actuator's `stretch_sign` and
//! `attach_angle` exactly as [`crate::actuation::Actuator::transmission_angle`] does.
//!
//! The residual units are chosen so that a hard constraint ([`Noise::constraint`], σ = 1e-6)
//! enforces each equation far below the model's accuracy but well above round-off: 1e-6 kPa,
//! 1e-6 g/s, 1e-6 cm³, 1e-6 N.
//!
//! [`Noise::constraint`]: crate::plan::graph::Noise::constraint

pub mod biarticular;
pub mod collocation;
pub mod ideal_gas;
pub mod joint_torque;
mod kinematics;
pub mod muscle_force;
pub mod muscle_volume;
pub mod rigid;
pub mod tendon;
pub mod tube_flow;
pub mod valve_step;
pub mod windowed_air;

#[cfg(test)]
mod subgraph_tests;
#[cfg(test)]
pub(crate) mod test_util;

pub use biarticular::{BiarticularTendon, JointTorqueSum, TorqueTerm};
pub use collocation::{AirConservation, KnotTime};
pub use ideal_gas::{IdealGas, TankGas};
pub use joint_torque::JointTorque;
pub use muscle_force::{MuscleForceFactor, muscle_force};
pub use muscle_volume::{MuscleVolumeFactor, muscle_volume};
pub use tendon::TendonFactor;
pub use tube_flow::TubeFlow;
pub use valve_step::{ValveIntervalMass, ValveStepMass, sigmoid, softplus, window_integral};
pub use windowed_air::{WindowedFlow, WindowedIntervalAir, WindowedStepAir};

use crate::plan::graph::GraphError;

/// Residual pressures are in kPa.
pub const PRESSURE_UNIT: f64 = 1e3;
/// Residual mass flows are in g/s.
pub const FLOW_UNIT: f64 = 1e-3;
/// Residual volumes are in cm³.
pub const VOLUME_UNIT: f64 = 1e-6;

/// A parameter that must be finite and > 0.
pub(crate) fn require_positive(factor: &'static str, name: &str, value: f64) -> Result<(), GraphError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(GraphError::InvalidParameter {
            factor,
            reason: format!("{name} = {value} must be finite and > 0"),
        })
    }
}

/// A parameter that must be finite.
pub(crate) fn require_finite(factor: &'static str, name: &str, value: f64) -> Result<(), GraphError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(GraphError::InvalidParameter {
            factor,
            reason: format!("{name} = {value} must be finite"),
        })
    }
}
