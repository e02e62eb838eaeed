//! Motion planning (thesis ch. 5): jump trajectories for burst-inflation control are found by
//! optimizing a factor graph (§5.1.1) whose variables are robot, muscle and tank states and the
//! valve open/close times, and whose factors are the dynamics, collocation (Eq. 5.5), bound and
//! goal constraints.
//!
//! [`graph`] is the general nonlinear least-squares core those graphs are built on: variables
//! (scalars, small vectors, SE(3) poses), Gaussian noise models, factors with automatic
//! Jacobians from dual numbers, and a sparse Levenberg–Marquardt solver.

pub mod factors;
pub mod graph;
pub mod jump;
