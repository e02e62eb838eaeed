//! Variable kinds, their keys and the [`Values`] container.
//!
//! Three kinds of variable exist: a scalar, a fixed-size vector of `N ≤ MAX_VECTOR_DIM`
//! components, and an SE(3) pose ([`Pose`], the convention of [`pamkit_spatial`]). Each has a
//! tangent space of dimension 1, `N` and 6, and a retraction `x ⊞ δ`:
//!
//! - scalars and vectors: `x ⊞ δ = x + δ`;
//! - poses: `T ⊞ δ = T · exp([δ])` with `δ = (ω, v)` a *body-frame* twist, angular part first
//!   (right perturbation; [`se3_exp`] of [`pamkit_spatial`], Lynch & Park Prop. 3.25).
//!
//! Keys are typed indices ([`ScalarKey`], [`VectorKey`], [`PoseKey`]) handed out by
//! [`Values`] when a variable is added; the untyped [`Key`] carries the kind with the index so
//! factors can list heterogeneous keys and every lookup checks the kind.

use std::fmt;

use super::error::GraphError;
use pamkit_spatial::{Pose, se3_exp};

/// Largest supported vector variable (components).
pub const MAX_VECTOR_DIM: usize = 12;

/// Which kind of variable a key refers to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum VarKind {
    /// A real number.
    Scalar,
    /// A vector with this many components.
    Vector(usize),
    /// An SE(3) pose.
    Pose,
}

impl VarKind {
    /// Dimension of the kind's tangent space (1, N or 6).
    pub fn tangent_dim(self) -> usize {
        match self {
            VarKind::Scalar => 1,
            VarKind::Vector(n) => n,
            VarKind::Pose => 6,
        }
    }
}

impl fmt::Display for VarKind {
    /// Human-readable kind name for error messages.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            VarKind::Scalar => write!(f, "scalar"),
            VarKind::Vector(n) => write!(f, "{n}-vector"),
            VarKind::Pose => write!(f, "SE(3) pose"),
        }
    }
}

/// An untyped key: the variable's index in its [`Values`] and the kind it must have.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Key {
    index: u32,
    kind: VarKind,
}

impl Key {
    /// Index of the variable in its [`Values`].
    pub fn index(self) -> usize {
        self.index as usize
    }

    /// Kind of the variable.
    pub fn kind(self) -> VarKind {
        self.kind
    }

    /// Tangent dimension of the variable.
    pub fn tangent_dim(self) -> usize {
        self.kind.tangent_dim()
    }
}

impl fmt::Display for Key {
    /// `s3`, `v3<2>` or `p3` for a scalar, 2-vector or pose at index 3.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.kind {
            VarKind::Scalar => write!(f, "s{}", self.index),
            VarKind::Vector(n) => write!(f, "v{}<{n}>", self.index),
            VarKind::Pose => write!(f, "p{}", self.index),
        }
    }
}

/// Key of a scalar variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ScalarKey(u32);

/// Key of an `N`-vector variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct VectorKey<const N: usize>(u32);

/// Key of an SE(3) pose variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct PoseKey(u32);

impl From<ScalarKey> for Key {
    /// The untyped form of a scalar key.
    fn from(k: ScalarKey) -> Key {
        Key {
            index: k.0,
            kind: VarKind::Scalar,
        }
    }
}

impl<const N: usize> From<VectorKey<N>> for Key {
    /// The untyped form of a vector key.
    fn from(k: VectorKey<N>) -> Key {
        Key {
            index: k.0,
            kind: VarKind::Vector(N),
        }
    }
}

impl From<PoseKey> for Key {
    /// The untyped form of a pose key.
    fn from(k: PoseKey) -> Key {
        Key {
            index: k.0,
            kind: VarKind::Pose,
        }
    }
}

impl fmt::Display for ScalarKey {
    /// Same as the untyped key.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        Key::from(*self).fmt(f)
    }
}

impl<const N: usize> fmt::Display for VectorKey<N> {
    /// Same as the untyped key.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        Key::from(*self).fmt(f)
    }
}

impl fmt::Display for PoseKey {
    /// Same as the untyped key.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        Key::from(*self).fmt(f)
    }
}

/// The value of one variable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Variable {
    /// A real number.
    Scalar(f64),
    /// A vector; only the first `dim` entries of `data` are meaningful.
    Vector {
        /// Number of components.
        dim: usize,
        /// Components, zero-padded.
        data: [f64; MAX_VECTOR_DIM],
    },
    /// An SE(3) pose.
    Pose(Pose),
}

impl Variable {
    /// Kind of this value.
    pub fn kind(&self) -> VarKind {
        match self {
            Variable::Scalar(_) => VarKind::Scalar,
            Variable::Vector { dim, .. } => VarKind::Vector(*dim),
            Variable::Pose(_) => VarKind::Pose,
        }
    }

    /// Tangent dimension of this value.
    pub fn tangent_dim(&self) -> usize {
        self.kind().tangent_dim()
    }

    /// Retraction `x ⊞ δ` (module docs): additive for scalars and vectors, `T·exp(δ)` for poses.
    pub fn retract(&self, delta: &[f64]) -> Result<Variable, GraphError> {
        if delta.len() != self.tangent_dim() {
            return Err(GraphError::DimensionMismatch {
                what: format!("retraction of a {} variable", self.kind()),
                expected: self.tangent_dim(),
                found: delta.len(),
            });
        }
        Ok(self.retract_unchecked(delta))
    }

    /// Retraction for a δ whose length the caller has checked.
    pub(crate) fn retract_unchecked(&self, delta: &[f64]) -> Variable {
        match *self {
            Variable::Scalar(x) => Variable::Scalar(x + delta[0]),
            Variable::Vector { dim, mut data } => {
                for i in 0..dim {
                    data[i] += delta[i];
                }
                Variable::Vector { dim, data }
            }
            Variable::Pose(t) => {
                let xi = nalgebra::Vector6::from_column_slice(&delta[..6]);
                Variable::Pose(t.compose(&se3_exp(&xi)))
            }
        }
    }

    /// Sum of squares of the stored parameters (rotation matrices count as 9 entries), for
    /// the solver's relative step tolerance.
    pub(crate) fn norm_squared(&self) -> f64 {
        match self {
            Variable::Scalar(x) => x * x,
            Variable::Vector { dim, data } => data[..*dim].iter().map(|v| v * v).sum(),
            Variable::Pose(t) => t.rot.norm_squared() + t.trans.norm_squared(),
        }
    }
}

/// The current value of every variable, indexed by the keys it hands out.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Values {
    vars: Vec<Variable>,
}

impl Values {
    /// An empty container.
    pub fn new() -> Self {
        Self::default()
    }

    /// An empty container with room for `n` variables.
    pub fn with_capacity(n: usize) -> Self {
        Self {
            vars: Vec::with_capacity(n),
        }
    }

    /// Number of variables.
    pub fn len(&self) -> usize {
        self.vars.len()
    }

    /// Whether there are no variables.
    pub fn is_empty(&self) -> bool {
        self.vars.is_empty()
    }

    /// Next free index, as a `u32` key index.
    fn next_index(&self) -> u32 {
        u32::try_from(self.vars.len()).unwrap_or(u32::MAX)
    }

    /// Add a scalar variable and return its key.
    pub fn add_scalar(&mut self, x: f64) -> ScalarKey {
        let k = ScalarKey(self.next_index());
        self.vars.push(Variable::Scalar(x));
        k
    }

    /// Add an `N`-vector variable (1 ≤ N ≤ [`MAX_VECTOR_DIM`], checked at compile time).
    pub fn add_vector<const N: usize>(&mut self, v: [f64; N]) -> VectorKey<N> {
        const {
            assert!(
                N >= 1 && N <= MAX_VECTOR_DIM,
                "vector variables have 1..=MAX_VECTOR_DIM components"
            )
        };
        let k = VectorKey(self.next_index());
        let mut data = [0.0; MAX_VECTOR_DIM];
        data[..N].copy_from_slice(&v);
        self.vars.push(Variable::Vector { dim: N, data });
        k
    }

    /// Add an SE(3) pose variable and return its key.
    pub fn add_pose(&mut self, t: Pose) -> PoseKey {
        let k = PoseKey(self.next_index());
        self.vars.push(Variable::Pose(t));
        k
    }

    /// The variable under an untyped key, checking that it exists and has the key's kind.
    pub fn get(&self, key: Key) -> Result<&Variable, GraphError> {
        let v = self.vars.get(key.index()).ok_or(GraphError::UnknownKey {
            key,
            len: self.vars.len(),
        })?;
        if v.kind() != key.kind() {
            return Err(GraphError::WrongKind {
                key,
                expected: key.kind(),
                found: v.kind(),
            });
        }
        Ok(v)
    }

    /// Mutable access under an untyped key, with the same checks as [`Values::get`].
    fn get_mut(&mut self, key: Key) -> Result<&mut Variable, GraphError> {
        let len = self.vars.len();
        let v = self
            .vars
            .get_mut(key.index())
            .ok_or(GraphError::UnknownKey { key, len })?;
        if v.kind() != key.kind() {
            return Err(GraphError::WrongKind {
                key,
                expected: key.kind(),
                found: v.kind(),
            });
        }
        Ok(v)
    }

    /// The value of a scalar variable.
    pub fn scalar(&self, key: ScalarKey) -> Result<f64, GraphError> {
        match self.get(key.into())? {
            Variable::Scalar(x) => Ok(*x),
            other => Err(GraphError::WrongKind {
                key: key.into(),
                expected: VarKind::Scalar,
                found: other.kind(),
            }),
        }
    }

    /// The value of an `N`-vector variable.
    pub fn vector<const N: usize>(&self, key: VectorKey<N>) -> Result<[f64; N], GraphError> {
        match self.get(key.into())? {
            Variable::Vector { data, .. } => {
                let mut out = [0.0; N];
                out.copy_from_slice(&data[..N]);
                Ok(out)
            }
            other => Err(GraphError::WrongKind {
                key: key.into(),
                expected: VarKind::Vector(N),
                found: other.kind(),
            }),
        }
    }

    /// The value of a pose variable.
    pub fn pose(&self, key: PoseKey) -> Result<Pose, GraphError> {
        match self.get(key.into())? {
            Variable::Pose(t) => Ok(*t),
            other => Err(GraphError::WrongKind {
                key: key.into(),
                expected: VarKind::Pose,
                found: other.kind(),
            }),
        }
    }

    /// Overwrite a scalar variable.
    pub fn set_scalar(&mut self, key: ScalarKey, x: f64) -> Result<(), GraphError> {
        *self.get_mut(key.into())? = Variable::Scalar(x);
        Ok(())
    }

    /// Overwrite an `N`-vector variable.
    pub fn set_vector<const N: usize>(&mut self, key: VectorKey<N>, v: [f64; N]) -> Result<(), GraphError> {
        let slot = self.get_mut(key.into())?;
        let mut data = [0.0; MAX_VECTOR_DIM];
        data[..N].copy_from_slice(&v);
        *slot = Variable::Vector { dim: N, data };
        Ok(())
    }

    /// Overwrite a pose variable.
    pub fn set_pose(&mut self, key: PoseKey, t: Pose) -> Result<(), GraphError> {
        *self.get_mut(key.into())? = Variable::Pose(t);
        Ok(())
    }

    /// Apply the retraction `x ⊞ δ` to one variable in place.
    pub fn retract(&mut self, key: Key, delta: &[f64]) -> Result<(), GraphError> {
        let slot = self.get_mut(key)?;
        *slot = slot.retract(delta)?;
        Ok(())
    }

    /// Every variable in index order, for the solver.
    pub(crate) fn variables(&self) -> &[Variable] {
        &self.vars
    }

    /// Retract variable `index` by a δ of the right length, for the solver.
    pub(crate) fn retract_index(&mut self, index: usize, delta: &[f64]) {
        if let Some(v) = self.vars.get_mut(index) {
            *v = v.retract_unchecked(delta);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Vector3, Vector6};
    use pamkit_spatial::se3_log;

    /// Typed keys find their values; unknown keys and kind mismatches are typed errors.
    #[test]
    fn keys_carry_kind_and_lookups_check_it() {
        let mut v = Values::new();
        let s = v.add_scalar(2.0);
        let x = v.add_vector([1.0, 2.0, 3.0]);
        let p = v.add_pose(Pose::from_translation(Vector3::new(1.0, 0.0, 0.0)));
        assert_eq!(v.len(), 3);
        assert_eq!(v.scalar(s).unwrap(), 2.0);
        assert_eq!(v.vector(x).unwrap(), [1.0, 2.0, 3.0]);
        assert_eq!(v.pose(p).unwrap().trans, Vector3::new(1.0, 0.0, 0.0));
        assert_eq!(Key::from(x).tangent_dim(), 3);
        assert_eq!(Key::from(p).tangent_dim(), 6);

        // A key from a bigger container is unknown here.
        let mut other = Values::new();
        for _ in 0..5 {
            other.add_scalar(0.0);
        }
        let far = other.add_scalar(0.0);
        assert!(matches!(v.scalar(far), Err(GraphError::UnknownKey { len: 3, .. })));

        // A key whose kind differs from what is stored at its index is refused, naming both.
        let mut mixed = Values::new();
        let wrong_kind = mixed.add_pose(Pose::identity());
        let err = v.pose(wrong_kind).unwrap_err();
        assert!(matches!(
            err,
            GraphError::WrongKind {
                expected: VarKind::Pose,
                found: VarKind::Scalar,
                ..
            }
        ));
        assert!(err.to_string().contains("p0"), "{err}");
    }

    /// Retraction: `T⁻¹(T ⊞ δ) = exp(δ)` for poses, `x + δ` for vectors, checked lengths.
    #[test]
    fn retraction_is_additive_or_right_multiplicative() {
        let t = Pose::from_xyz_rpy(Vector3::new(0.3, -0.2, 1.0), Vector3::new(0.1, 0.4, -0.7));
        let d = [0.01, -0.02, 0.03, 0.1, 0.2, -0.3];
        let moved = match Variable::Pose(t).retract(&d).unwrap() {
            Variable::Pose(m) => m,
            other => panic!("pose retract gave {other:?}"),
        };
        // T⁻¹·(T ⊞ δ) = exp(δ), so its log is δ itself.
        let back = se3_log(&t.inverse().compose(&moved));
        assert!((back - Vector6::from_column_slice(&d)).norm() < 1e-12);

        let mut v = Values::new();
        let k = v.add_vector([1.0, 2.0]);
        v.retract(k.into(), &[0.5, -1.0]).unwrap();
        assert_eq!(v.vector(k).unwrap(), [1.5, 1.0]);
        assert!(matches!(
            v.retract(k.into(), &[1.0]),
            Err(GraphError::DimensionMismatch {
                expected: 2,
                found: 1,
                ..
            })
        ));
    }
}
