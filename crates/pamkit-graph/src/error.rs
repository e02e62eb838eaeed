//! Typed errors of the factor-graph core: every one names the key, factor or quantity at fault.

use super::variables::{Key, VarKind};

/// Why a graph could not be built, evaluated or solved.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GraphError {
    /// A key does not refer to any variable of the [`Values`](super::Values) it was looked up in.
    #[error("unknown key {key}: the values hold only {len} variables (was the key made by another `Values`?)")]
    UnknownKey {
        /// The key looked up.
        key: Key,
        /// Number of variables in the container.
        len: usize,
    },
    /// A key names a variable of another kind than the one stored under its index.
    #[error("key {key} expects a {expected} variable, but a {found} variable is stored there")]
    WrongKind {
        /// The key looked up.
        key: Key,
        /// The kind the key claims.
        expected: VarKind,
        /// The kind actually stored.
        found: VarKind,
    },
    /// A length, dimension or size does not match what it must be.
    #[error("dimension mismatch in {what}: expected {expected}, found {found}")]
    DimensionMismatch {
        /// What was being sized, naming the factor or key involved.
        what: String,
        /// The required size.
        expected: usize,
        /// The size given.
        found: usize,
    },
    /// A factor's residual asked for a key it did not declare in `keys()`.
    #[error("factor `{factor}` read key {key}, which is not among its declared keys")]
    KeyNotInFactor {
        /// The factor's kind.
        factor: &'static str,
        /// The undeclared key.
        key: Key,
    },
    /// A factor lists the same key twice.
    #[error("factor `{factor}` lists key {key} more than once")]
    DuplicateKey {
        /// The factor's kind.
        factor: &'static str,
        /// The repeated key.
        key: Key,
    },
    /// A noise model was given a standard deviation that is not finite and positive.
    #[error("noise σ[{index}] = {sigma} must be finite and > 0")]
    InvalidSigma {
        /// Position of the offending σ.
        index: usize,
        /// The value given.
        sigma: f64,
    },
    /// A factor was built from an invalid parameter.
    #[error("invalid parameter for factor `{factor}`: {reason}")]
    InvalidParameter {
        /// The factor's kind.
        factor: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// A solver was reused on a graph or values whose structure differs from the one it was built for.
    #[error("solver structure mismatch: {reason}")]
    StructureMismatch {
        /// What changed.
        reason: String,
    },
    /// The sparse linear algebra could not analyse the normal equations.
    #[error("sparse symbolic analysis failed: {reason}")]
    Symbolic {
        /// The linear-algebra library's message.
        reason: String,
    },
}
