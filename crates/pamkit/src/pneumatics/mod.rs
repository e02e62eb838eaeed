//! Pneumatics of burst inflation (thesis §4.1–4.2, §5.1.4): isothermal ideal gas,
//! the shared source tank, valve-to-muscle tube flow and valve schedules.
//!
//! Pressures are **absolute** Pa unless a name says `gauge`.

pub mod gas;
pub mod step_response;
pub mod tank;
pub mod tube_flow;
pub mod valve;

pub use gas::*;
pub use step_response::*;
pub use tank::*;
pub use tube_flow::*;
pub use valve::*;
