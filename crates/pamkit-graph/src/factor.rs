//! Factors: residuals on a few variables, and how they are linearized.
//!
//! Two traits sit on a shared [`FactorBase`] (kind name, keys, residual size, noise):
//!
//! - [`Factor`]: the residual is written **once**, generic over [`AdScalar`]. Its Jacobian
//!   comes from dual numbers (num-dual): all tangent directions at once with
//!   `DualSVec64<K>` when the factor declares its total tangent dimension
//!   `K = TANGENT_DIM ≤ MAX_STATIC_TANGENT`, else one `Dual64` pass per column. Pose inputs
//!   are evaluated at `T · exp(δ)` with δ the dual tangent, so the Jacobian is taken with
//!   respect to the right-perturbation tangent of [`super::variables`].
//! - [`Linearize`]: the object-safe interface the graph and solver use. Every [`Factor`] gets
//!   it by a blanket impl; a factor whose residual cannot be written generically (e.g. one
//!   that calls `f64`-only code) implements it directly with an analytic Jacobian, and must
//!   then be checked with [`super::testing::assert_jacobians_match_fd`] like any other.

use num_dual::{Dual64, DualSVec64};

use super::error::GraphError;
use super::lie::{PoseT, mat_mul, mat_vec, skew};
use super::noise::Noise;
use super::scalar::{AdScalar, c};
use super::variables::{Key, PoseKey, ScalarKey, Values, VectorKey};

/// Largest total tangent dimension differentiated in one pass with `DualSVec64<K>`.
pub const MAX_STATIC_TANGENT: usize = 12;

/// Residuals up to this length live in a stack buffer while differentiating.
const STACK_RESIDUALS: usize = 16;

/// What every factor tells the graph about itself.
pub trait FactorBase: Send + Sync {
    /// Short name of the factor type, for per-kind error reports (e.g. `"between_pose"`).
    fn kind(&self) -> &'static str;
    /// The variables the residual depends on; the Jacobian's columns follow this order.
    fn keys(&self) -> &[Key];
    /// Length of the residual vector.
    fn residual_dim(&self) -> usize;
    /// Noise model whitening the residual; its dimension must equal `residual_dim()`.
    fn noise(&self) -> &Noise;
}

/// `impl FactorBase` for a factor struct with fields `keys` (an array or `Vec` of [`Key`]) and
/// `noise: Noise`: `factor_base!(Type, "kind", dim)` for a fixed residual length, or
/// `factor_base!(Type, "kind", noise)` to take it from the noise model; an optional last
/// string documents the key order.
#[macro_export]
macro_rules! factor_base {
    ($ty:ty, $kind:literal, noise $(, $keys_doc:literal)?) => {
        $crate::factor_base!(@impl $ty, $kind, |f: &$ty| f.noise.dim() $(, $keys_doc)?);
    };
    ($ty:ty, $kind:literal, $dim:expr $(, $keys_doc:literal)?) => {
        $crate::factor_base!(@impl $ty, $kind, |_: &$ty| $dim $(, $keys_doc)?);
    };
    (@impl $ty:ty, $kind:literal, $dim:expr $(, $keys_doc:literal)?) => {
        impl $crate::FactorBase for $ty {
            fn kind(&self) -> &'static str {
                $kind
            }
            $(#[doc = $keys_doc])?
            fn keys(&self) -> &[$crate::Key] {
                &self.keys
            }
            fn residual_dim(&self) -> usize {
                ($dim)(self)
            }
            fn noise(&self) -> &$crate::Noise {
                &self.noise
            }
        }
    };
}

/// A factor whose residual is written once, generic over the scalar (see the module docs).
pub trait Factor: FactorBase {
    /// Sum of the tangent dimensions of `keys()` when fixed by the type (enables the one-pass
    /// `DualSVec64` Jacobian), or 0 when only known at run time (one `Dual64` pass per column).
    const TANGENT_DIM: usize;

    /// Write the unwhitened residual into `r` (length `residual_dim()`), reading the variables
    /// through `x` by their typed keys.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError>;
}

/// The object-safe factor interface used by the graph and the solver.
pub trait Linearize: FactorBase {
    /// Unwhitened residual at `values` into `r` (length `residual_dim()`).
    fn evaluate(&self, values: &Values, r: &mut [f64]) -> Result<(), GraphError>;

    /// Unwhitened residual into `r` and its Jacobian with respect to the tangent spaces of
    /// `keys()` (in order) into `jac`, row-major `residual_dim() × tangent_dim()`.
    fn linearize(&self, values: &Values, r: &mut [f64], jac: &mut [f64]) -> Result<(), GraphError>;

    /// Total tangent dimension of the factor's variables.
    fn tangent_dim(&self) -> usize {
        self.keys().iter().map(|k| k.tangent_dim()).sum()
    }
}

/// Which tangent directions carry a derivative seed while evaluating a residual.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Seeding {
    /// Plain evaluation: no derivatives.
    None,
    /// Every tangent direction of the factor (one `DualSVec64` pass).
    All,
    /// Only this tangent column (one `Dual64` pass).
    Column(usize),
}

/// Builds a seeded scalar from a real value and its tangent index.
type SeedFn<T> = fn(f64, usize, Seeding) -> T;

/// The variables of one factor as seen by its residual: typed lookups that return values
/// lifted to `T`, with derivative seeds on the tangent directions being differentiated.
pub struct Inputs<'a, T> {
    values: &'a Values,
    keys: &'a [Key],
    factor: &'static str,
    seeding: Seeding,
    seed: SeedFn<T>,
}

impl<'a, T: AdScalar> Inputs<'a, T> {
    /// Tangent offset of `key` within the factor, or an error if the factor did not declare it.
    fn offset(&self, key: Key) -> Result<usize, GraphError> {
        let mut off = 0;
        for k in self.keys {
            if *k == key {
                return Ok(off);
            }
            off += k.tangent_dim();
        }
        Err(GraphError::KeyNotInFactor {
            factor: self.factor,
            key,
        })
    }

    /// Whether any of tangent columns `off..off + dim` is being differentiated.
    fn active(&self, off: usize, dim: usize) -> bool {
        match self.seeding {
            Seeding::None => false,
            Seeding::All => true,
            Seeding::Column(col) => (off..off + dim).contains(&col),
        }
    }

    /// A scalar variable, `x + δ`.
    pub fn scalar(&self, key: ScalarKey) -> Result<T, GraphError> {
        let off = self.offset(key.into())?;
        let x = self.values.scalar(key)?;
        Ok(if self.active(off, 1) {
            (self.seed)(x, off, self.seeding)
        } else {
            c(x)
        })
    }

    /// An `N`-vector variable, `x + δ`.
    pub fn vector<const N: usize>(&self, key: VectorKey<N>) -> Result<[T; N], GraphError> {
        let off = self.offset(key.into())?;
        let x = self.values.vector(key)?;
        if self.active(off, N) {
            Ok(std::array::from_fn(|i| (self.seed)(x[i], off + i, self.seeding)))
        } else {
            Ok(std::array::from_fn(|i| c(x[i])))
        }
    }

    /// A pose variable, `T · exp([δ])` (right perturbation, δ = (ω, v)).
    ///
    /// While differentiating, δ is a pure dual number (zero real part, so δᵢδⱼ = 0 exactly in
    /// first-order dual arithmetic) and `exp([δ]) = (I + [ω], v)` holds exactly: the pose is
    /// lifted as `(R + R[ω], p + R v)` without evaluating the full exponential.
    pub fn pose(&self, key: PoseKey) -> Result<PoseT<T>, GraphError> {
        let off = self.offset(key.into())?;
        let base = PoseT::from_pose(&self.values.pose(key)?);
        if !self.active(off, 6) {
            return Ok(base);
        }
        let d: [T; 6] = std::array::from_fn(|j| (self.seed)(0.0, off + j, self.seeding));
        let rw = mat_mul(&base.rot, &skew(&[d[0], d[1], d[2]]));
        let rv = mat_vec(&base.rot, &[d[3], d[4], d[5]]);
        let mut out = base;
        for i in 0..3 {
            for j in 0..3 {
                out.rot[i][j] += rw[i][j];
            }
            out.trans[i] += rv[i];
        }
        Ok(out)
    }
}

/// Seed for plain `f64` evaluation: the value itself.
fn seed_value(re: f64, _index: usize, _s: Seeding) -> f64 {
    re
}

/// Seed for the one-pass Jacobian: unit derivative along tangent direction `index` of `K`.
fn seed_static<const K: usize>(re: f64, index: usize, _s: Seeding) -> DualSVec64<K> {
    DualSVec64::<K>::from_re(re).derivative(index)
}

/// Seed for the per-column Jacobian: unit derivative only on the active column.
fn seed_column(re: f64, index: usize, s: Seeding) -> Dual64 {
    let eps = if s == Seeding::Column(index) { 1.0 } else { 0.0 };
    Dual64::new(re, eps)
}

/// Check the buffers handed to `evaluate`/`linearize` against the factor's sizes.
fn check_len(factor: &'static str, what: &str, expected: usize, found: usize) -> Result<(), GraphError> {
    if expected == found {
        Ok(())
    } else {
        Err(GraphError::DimensionMismatch {
            what: format!("{what} of factor `{factor}`"),
            expected,
            found,
        })
    }
}

/// One-pass Jacobian with `DualSVec64<K>`: every tangent direction seeded at once.
fn jacobian_static<F: Factor, const K: usize>(
    f: &F,
    values: &Values,
    r: &mut [f64],
    jac: &mut [f64],
) -> Result<(), GraphError> {
    let x = Inputs {
        values,
        keys: f.keys(),
        factor: f.kind(),
        seeding: Seeding::All,
        seed: seed_static::<K>,
    };
    let zero = DualSVec64::<K>::from_re(0.0);
    let m = r.len();
    let mut stack = [zero; STACK_RESIDUALS];
    let mut heap = Vec::new();
    let out: &mut [DualSVec64<K>] = if m <= STACK_RESIDUALS {
        &mut stack[..m]
    } else {
        heap.resize(m, zero);
        &mut heap
    };
    f.residual(&x, out)?;
    for (i, d) in out.iter().enumerate() {
        r[i] = d.re;
        let row = &mut jac[i * K..(i + 1) * K];
        match &d.eps.0 {
            Some(e) => row.copy_from_slice(e.as_slice()),
            None => row.fill(0.0),
        }
    }
    Ok(())
}

/// Per-column Jacobian with `Dual64`: one residual pass per tangent column (any size).
fn jacobian_by_columns<F: Factor>(f: &F, values: &Values, r: &mut [f64], jac: &mut [f64]) -> Result<(), GraphError> {
    let plain = Inputs {
        values,
        keys: f.keys(),
        factor: f.kind(),
        seeding: Seeding::None,
        seed: seed_value,
    };
    f.residual(&plain, r)?;
    let m = r.len();
    let k = jac.len().checked_div(m).unwrap_or(0);
    let zero = Dual64::from_re(0.0);
    let mut stack = [zero; 4 * STACK_RESIDUALS];
    let mut heap = Vec::new();
    let out: &mut [Dual64] = if m <= stack.len() {
        &mut stack[..m]
    } else {
        heap.resize(m, zero);
        &mut heap
    };
    for col in 0..k {
        let x = Inputs {
            values,
            keys: f.keys(),
            factor: f.kind(),
            seeding: Seeding::Column(col),
            seed: seed_column,
        };
        f.residual(&x, out)?;
        for i in 0..m {
            jac[i * k + col] = out[i].eps;
        }
    }
    Ok(())
}

impl<F: Factor> Linearize for F {
    /// Plain `f64` evaluation of the generic residual.
    fn evaluate(&self, values: &Values, r: &mut [f64]) -> Result<(), GraphError> {
        check_len(self.kind(), "residual buffer", self.residual_dim(), r.len())?;
        let x = Inputs {
            values,
            keys: self.keys(),
            factor: self.kind(),
            seeding: Seeding::None,
            seed: seed_value,
        };
        self.residual(&x, r)
    }

    /// Dual-number Jacobian: one `DualSVec64<K>` pass for `K = TANGENT_DIM ≤ 12`, else per column.
    fn linearize(&self, values: &Values, r: &mut [f64], jac: &mut [f64]) -> Result<(), GraphError> {
        let k = Linearize::tangent_dim(self);
        if F::TANGENT_DIM != 0 {
            check_len(
                self.kind(),
                "declared TANGENT_DIM vs. its keys' tangent dimension",
                F::TANGENT_DIM,
                k,
            )?;
        }
        check_len(self.kind(), "residual buffer", self.residual_dim(), r.len())?;
        check_len(self.kind(), "Jacobian buffer", self.residual_dim() * k, jac.len())?;
        match F::TANGENT_DIM {
            1 => jacobian_static::<F, 1>(self, values, r, jac),
            2 => jacobian_static::<F, 2>(self, values, r, jac),
            3 => jacobian_static::<F, 3>(self, values, r, jac),
            4 => jacobian_static::<F, 4>(self, values, r, jac),
            5 => jacobian_static::<F, 5>(self, values, r, jac),
            6 => jacobian_static::<F, 6>(self, values, r, jac),
            7 => jacobian_static::<F, 7>(self, values, r, jac),
            8 => jacobian_static::<F, 8>(self, values, r, jac),
            9 => jacobian_static::<F, 9>(self, values, r, jac),
            10 => jacobian_static::<F, 10>(self, values, r, jac),
            11 => jacobian_static::<F, 11>(self, values, r, jac),
            12 => jacobian_static::<F, 12>(self, values, r, jac),
            _ => jacobian_by_columns(self, values, r, jac),
        }
    }
}
