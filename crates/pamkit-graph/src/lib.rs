#![doc = include_str!("../README.md")]
#![forbid(unsafe_code)]
#![deny(missing_docs)]
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]
// Dense kernels index several arrays with one counter; iterators would obscure the maths.
#![allow(clippy::needless_range_loop)]

pub mod error;
pub mod factor;
pub mod factor_graph;
pub mod factors;
pub mod lie;
pub mod lm;
pub mod noise;
pub mod problems;
pub mod report;
pub mod scalar;
mod sparse;
pub mod testing;
pub mod variables;

/// SE(3) poses and twists (the `pamkit-spatial` crate) used by pose variables.
pub use pamkit_spatial as spatial;

#[cfg(test)]
mod solver_tests;

pub use error::GraphError;
pub use factor::{Factor, FactorBase, Inputs, Linearize, MAX_STATIC_TANGENT};
pub use factor_graph::Graph;
pub use lie::PoseT;
pub use lm::{Damping, LmParams, LmSolver, optimize};
pub use noise::{CONSTRAINT_SIGMA, Noise};
pub use report::{KindSummary, SolveReport, StepRecord, Termination};
pub use scalar::AdScalar;
pub use testing::{JacobianCheck, assert_jacobians_match_fd, check_jacobians};
pub use variables::{Key, MAX_VECTOR_DIM, PoseKey, ScalarKey, Values, VarKind, Variable, VectorKey};
