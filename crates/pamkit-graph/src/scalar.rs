//! The scalar type residuals are written in: `f64` for values, dual numbers (num-dual) for
//! Jacobians. A factor's residual is written once, generic over [`AdScalar`].

use num_dual::DualNum;

/// A real number or a first-order dual number over `f64`: anything a residual may compute with.
///
/// Arithmetic (`+ − × ÷` between two `T`s or a `T` and an `f64`), `sqrt`, `sin`, `atan2`, … come
/// from [`num_dual::DualNum`]; [`num_dual::DualStruct::re`] gives the real part, which is what
/// branches must test so a residual takes the same path for a value and for its derivative.
pub trait AdScalar: DualNum<Primitive = f64> + Copy + Send + Sync {}

impl<T: DualNum<Primitive = f64> + Copy + Send + Sync> AdScalar for T {}

/// `T` from an `f64` constant.
#[inline]
pub fn c<T: AdScalar>(x: f64) -> T {
    T::from(x)
}
