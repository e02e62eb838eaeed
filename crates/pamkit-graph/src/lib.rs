//! A small, general nonlinear least-squares factor-graph library (thesis §5.1.1; the thesis
//! used GTSAM, this is the crate's own core).
//!
//! - [`variables`]: scalar, small-vector and SE(3) pose variables with typed keys and the
//!   retraction `x ⊞ δ` (poses: `T·exp([δ])`, δ = (ω, v) body twist, as in [`crate::spatial`]).
//! - [`noise`]: isotropic/diagonal σ whitening; constraints are factors with σ ≈ 1e-6.
//! - [`factor`]: the [`Factor`] trait (residual written once, generic over [`AdScalar`],
//!   Jacobians from num-dual dual numbers) and the object-safe [`Linearize`] trait (also for
//!   analytic Jacobians).
//! - [`factors`]: priors, between factors, polynomial/range/linear residuals, bound and
//!   ordering penalties.
//! - [`factor_graph`]: the [`Graph`] and its error `½ Σ ‖r/σ‖²`.
//! - [`lm`]: sparse Levenberg–Marquardt with faer's sparse Cholesky (symbolic analysis once),
//!   reporting a [`SolveReport`].
//! - [`testing`]: the finite-difference Jacobian check every factor test uses.
//! - [`problems`]: seeded synthetic problems (smoothing chain, pose loop) for tests and benches.
//!
//! ```
//! use pamkit::plan::graph::{Graph, LmParams, Noise, Values, optimize};
//! use pamkit::plan::graph::factors::{Bounds, Ordering, PriorScalar};
//!
//! // Valve times that would like to be (0.3, 0.2) but must satisfy 0 ≤ t_o < t_c ≤ 0.25.
//! let mut values = Values::new();
//! let t_open = values.add_scalar(0.3);
//! let t_close = values.add_scalar(0.2);
//! let mut graph = Graph::new();
//! graph.add(PriorScalar::new(t_open, 0.3, Noise::isotropic(1, 0.1)?)?);
//! graph.add(PriorScalar::new(t_close, 0.2, Noise::isotropic(1, 0.1)?)?);
//! for t in [t_open, t_close] {
//!     graph.add(Bounds::new(t, 0.0, 0.25, Noise::constraint(1))?);
//! }
//! graph.add(Ordering::new(t_open, t_close, 0.01, Noise::constraint(1))?);
//! let report = optimize(&graph, &mut values, LmParams::default())?;
//! assert!(report.converged(), "{report}");
//! let (o, c) = (values.scalar(t_open)?, values.scalar(t_close)?);
//! assert!(o >= -1e-6 && c <= 0.25 + 1e-6 && c - o >= 0.01 - 1e-6);
//! # Ok::<(), pamkit::plan::graph::GraphError>(())
//! ```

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
