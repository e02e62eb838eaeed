//! The jump planner (thesis §5.1–5.2): a target jump height in, valve open/close times out.
//!
//! The trajectory is transcribed by hybrid multi-phase direct collocation (§5.1.2): one phase
//! per contact mode of the initial (simulated) jump — both feet held, then flight — each with
//! its duration as a decision variable and its knots joined by trapezoidal collocation. Every
//! knot carries the rigid-body sub-graph of Fig. 5.3 ([`crate::plan::factors::rigid`]) and,
//! per muscle, the joint-torque sub-graph of Fig. 5.4 ([`crate::plan::factors`]), sharing the
//! source-tank nodes. Priors fix the start state; goal factors ask for the torso at the
//! standing height plus the target with zero vertical velocity (the apex, §5.2). Valve times
//! are bounded (0 ≤ t_o < t_c ≤ horizon) and a weak prior pulls each opening toward 0 s, the
//! tie-break for the freedom the goal leaves.

pub mod assemble;
pub mod goal;
pub mod initial;
pub mod solve;

/// Why a plan could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// The initial simulation could not seed the graph.
    #[error("initialization: {0}")]
    Initialization(String),
    /// Building the graph failed.
    #[error("building the trajectory graph: {0}")]
    Build(String),
    /// The solver failed.
    #[error("solving the trajectory graph: {0}")]
    Solve(String),
}
