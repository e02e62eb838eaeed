//! Hybrid simulation of a jump (thesis §5.1.2 contact phases): valve schedules in,
//! contact events located to sub-step accuracy, trajectory and jump metrics out.

pub mod integrator;
pub mod observe;
pub mod run;
pub mod scenario;

pub use integrator::*;
pub use observe::*;
pub use run::*;
pub use scenario::*;
