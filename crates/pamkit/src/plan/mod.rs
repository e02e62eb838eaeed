//! Motion planning (thesis ch. 5): jump trajectories for burst-inflation control are found by
//! optimizing a factor graph (§5.1.1) whose variables are robot, muscle and tank states and the
//! valve open/close times, and whose factors are the dynamics, collocation (Eq. 5.5), bound and
//! goal constraints.
//!
//! [`graph`] is the general nonlinear least-squares core those graphs are built on: variables
//! (scalars, small vectors, SE(3) poses), Gaussian noise models, factors with automatic
//! Jacobians from dual numbers, and a sparse Levenberg–Marquardt solver.
//!
//! [`factors`] holds the planner's physics factors: the joint-torque sub-graph of Fig. 5.4
//! (ideal gas, tube flow, sigmoid valve, muscle volume and force, tendon, joint torque) and
//! the trapezoidal collocation of Eqs. 5.5, 5.14 and 5.16, each residual the generic twin of
//! the `f64` model the simulator integrates.

pub mod factors;
/// The factor-graph core, the `pamkit-graph` crate: general sparse nonlinear least squares.
pub use pamkit_graph as graph;
pub mod jump;
