//! Design optimisation of muscle-driven robots (thesis ch. 6): design variables applied to
//! a prepared jump, objectives with an infeasibility penalty, a deterministic parallel
//! particle swarm and parallel parameter sweeps.

pub mod knee_exo;
pub mod landing;
pub mod objective;
pub mod problem;
pub mod pso;
pub mod studies;
pub mod sweep;
pub mod thesis_setup;
pub mod variables;

pub use knee_exo::*;
pub use objective::*;
pub use problem::*;
pub use pso::*;
pub use sweep::*;
pub use thesis_setup::*;
pub use variables::*;
