//! A whole robot: multibody tree + one actuator per muscle-driven joint + the shared
//! source tank; its state and its continuous dynamics in each contact mode.

pub mod dynamics;
pub mod robot;
pub mod state;

pub use dynamics::*;
pub use robot::*;
pub use state::*;
