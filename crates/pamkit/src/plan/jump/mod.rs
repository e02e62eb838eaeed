//! The jump planner (thesis §5.1–5.2): a target jump height in, valve open/close times out.
//!
//! The trajectory is transcribed by hybrid multi-phase direct collocation (§5.1.2): one phase
//! per contact mode of the initial (simulated) jump — both feet held, then flight — each with
//! its duration as a decision variable and its knots joined by trapezoidal collocation. Every
//! knot carries the rigid-body sub-graph of Fig. 5.3 ([`crate::plan::factors::rigid`]) and,
//! per muscle, the joint-torque sub-graph of Fig. 5.4 ([`crate::plan::factors`]), sharing the
//! source-tank nodes; the valve window of Eq. 5.13 is integrated over each step
//! ([`crate::plan::factors::ValveStepMass`]). Priors fix the start state; the last knot is the
//! apex (zero vertical torso velocity) and the goal puts the torso there at the standing
//! height plus the target (§5.2). Valve times are bounded (0 ≤ t_o < t_c ≤ horizon); weak
//! priors pull each opening toward 0 s and the valve groups' close times together, the
//! tie-breaks for the freedom the goal leaves.
//!
//! [`solve::plan_jump`] solves it by a feasible-path Gauss–Newton method (the graph's own
//! step, then a projection back onto the dynamics) and checks every iterate by simulation.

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
