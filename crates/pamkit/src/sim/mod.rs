//! Hybrid simulation of a jump (thesis §5.1.2 contact phases): valve schedules in,
//! contact events (liftoff, touchdown, Coulomb slip and stick) located to sub-step accuracy,
//! trajectory and jump metrics out.

pub mod budget;
pub mod contact_state;
mod events;
pub mod health;
pub mod integrator;
mod metrics;
pub mod observe;
pub mod outputs;
pub mod prepare;
pub mod result;
pub mod run;
mod step;
mod switching;

pub use crate::description::scenario::{
    DEFAULT_FRICTION, EndCondition, Friction, IntegratorChoice, LOADED_FRACTION, RestRule, Scenario, StartPose,
};
pub use contact_state::*;
pub use integrator::*;
pub use observe::*;
pub use prepare::*;
pub use result::*;
pub use run::*;
