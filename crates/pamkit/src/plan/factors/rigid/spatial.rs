//! The spatial-algebra operations of [`crate::spatial`] over a generic [`AdScalar`], on plain
//! `[T; 6]` twists/wrenches (angular part first), for the residuals of the rigid sub-graph.

use crate::plan::graph::AdScalar;
use crate::plan::graph::lie::{PoseT, Vec3, cross, mat_vec, transpose};
use crate::plan::graph::scalar::c;
use crate::spatial::SpatialInertia;
use nalgebra::{Vector3, Vector6};

/// A twist or wrench `(angular, linear)` of generic scalars.
pub type Six<T> = [T; 6];

/// Angular part.
#[inline]
pub fn ang<T: AdScalar>(x: &Six<T>) -> Vec3<T> {
    [x[0], x[1], x[2]]
}

/// Linear part.
#[inline]
pub fn lin<T: AdScalar>(x: &Six<T>) -> Vec3<T> {
    [x[3], x[4], x[5]]
}

/// Stack an angular and a linear part.
#[inline]
pub fn six<T: AdScalar>(a: &Vec3<T>, l: &Vec3<T>) -> Six<T> {
    [a[0], a[1], a[2], l[0], l[1], l[2]]
}

/// `a + b`.
#[inline]
pub fn add3<T: AdScalar>(a: &Vec3<T>, b: &Vec3<T>) -> Vec3<T> {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// `a − b`.
#[inline]
pub fn sub3<T: AdScalar>(a: &Vec3<T>, b: &Vec3<T>) -> Vec3<T> {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `a + b` of 6-vectors.
#[inline]
pub fn add6<T: AdScalar>(a: &Six<T>, b: &Six<T>) -> Six<T> {
    std::array::from_fn(|i| a[i] + b[i])
}

/// `a − b` of 6-vectors.
#[inline]
pub fn sub6<T: AdScalar>(a: &Six<T>, b: &Six<T>) -> Six<T> {
    std::array::from_fn(|i| a[i] - b[i])
}

/// `s · a` of a 6-vector.
#[inline]
pub fn scale6<T: AdScalar>(a: &Six<T>, s: T) -> Six<T> {
    std::array::from_fn(|i| a[i] * s)
}

/// Method form of [`add3`], for chains of sums.
pub trait Vec3Ext<T> {
    /// `self + other`.
    fn plus(&self, other: &Self) -> Self;
}

impl<T: AdScalar> Vec3Ext<T> for Vec3<T> {
    #[inline]
    fn plus(&self, other: &Self) -> Self {
        add3(self, other)
    }
}

/// A constant 3-vector lifted to `T`.
#[inline]
pub fn lift3<T: AdScalar>(v: &Vector3<f64>) -> Vec3<T> {
    [c(v[0]), c(v[1]), c(v[2])]
}

/// A constant 6-vector lifted to `T`.
#[inline]
pub fn lift6<T: AdScalar>(v: &Vector6<f64>) -> Six<T> {
    std::array::from_fn(|i| c(v[i]))
}

/// `[Ad_{T⁻¹}] V`: a twist given in the reference frame of `t`, expressed in its local frame
/// (the twin of [`crate::spatial::Pose::inv_act_twist`]).
#[inline]
pub fn inv_act_twist<T: AdScalar>(t: &PoseT<T>, v: &Six<T>) -> Six<T> {
    let rt = transpose(&t.rot);
    let w = ang(v);
    let l = sub3(&lin(v), &cross(&t.trans, &w));
    six(&mat_vec(&rt, &w), &mat_vec(&rt, &l))
}

/// `[Ad_{T⁻¹}]ᵀ F`: a wrench given in the local frame of `t`, expressed in its reference frame
/// (the twin of [`crate::spatial::Pose::inv_coadjoint_wrench`]).
#[inline]
pub fn inv_coadjoint_wrench<T: AdScalar>(t: &PoseT<T>, f: &Six<T>) -> Six<T> {
    let fl = mat_vec(&t.rot, &lin(f));
    let m = add3(&mat_vec(&t.rot, &ang(f)), &cross(&t.trans, &fl));
    six(&m, &fl)
}

/// Lie bracket `[ad_V] W` (thesis Eq. 4.19).
#[inline]
pub fn ad_twist<T: AdScalar>(v: &Six<T>, w: &Six<T>) -> Six<T> {
    let (vw, vv) = (ang(v), lin(v));
    let (ww, wv) = (ang(w), lin(w));
    six(&cross(&vw, &ww), &add3(&cross(&vv, &ww), &cross(&vw, &wv)))
}

/// `[ad_V]ᵀ F` (thesis Eq. 4.24).
#[inline]
pub fn ad_transpose_wrench<T: AdScalar>(v: &Six<T>, f: &Six<T>) -> Six<T> {
    let (vw, vv) = (ang(v), lin(v));
    let (m, fl) = (ang(f), lin(f));
    let a = add3(&cross(&vw, &m), &cross(&vv, &fl));
    let l = cross(&vw, &fl);
    [-a[0], -a[1], -a[2], -l[0], -l[1], -l[2]]
}

/// Momentum `G V` of a body with spatial inertia `g` (the twin of [`SpatialInertia::momentum`]).
#[inline]
pub fn momentum<T: AdScalar>(g: &SpatialInertia, v: &Six<T>) -> Six<T> {
    let w = ang(v);
    let com = lift3::<T>(&g.com);
    let vc = add3(&lin(v), &cross(&w, &com));
    let p = [vc[0] * g.mass, vc[1] * g.mass, vc[2] * g.mass];
    let i = &g.inertia_com;
    let iw: Vec3<T> = std::array::from_fn(|r| w[0] * i[(r, 0)] + w[1] * i[(r, 1)] + w[2] * i[(r, 2)]);
    six(&add3(&iw, &cross(&com, &p)), &p)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spatial::{Pose, Twist};

    fn to_vec(x: &Six<f64>) -> Twist {
        Twist::from_column_slice(x)
    }

    #[test]
    fn generic_ops_match_spatial() {
        let t = Pose::from_xyz_rpy(Vector3::new(0.3, -0.2, 1.0), Vector3::new(0.1, 0.4, -0.7));
        let tt = PoseT::<f64>::from_pose(&t);
        let v = Twist::new(0.3, -1.0, 0.2, 0.5, 0.7, -0.4);
        let w = Twist::new(-0.6, 0.1, 0.9, -0.2, 0.3, 1.1);
        let (vv, ww) = (lift6::<f64>(&v), lift6::<f64>(&w));
        assert!((to_vec(&inv_act_twist(&tt, &vv)) - t.inv_act_twist(&v)).norm() < 1e-14);
        assert!((to_vec(&inv_coadjoint_wrench(&tt, &vv)) - t.inv_coadjoint_wrench(&v)).norm() < 1e-14);
        assert!((to_vec(&ad_twist(&vv, &ww)) - crate::spatial::ad_twist(&v, &w)).norm() < 1e-14);
        assert!((to_vec(&ad_transpose_wrench(&vv, &ww)) - crate::spatial::ad_transpose_wrench(&v, &w)).norm() < 1e-14);
        let g = SpatialInertia::new(
            1.3,
            Vector3::new(0.1, -0.2, 0.3),
            nalgebra::Matrix3::new(0.1, 0.01, 0.0, 0.01, 0.2, 0.02, 0.0, 0.02, 0.25),
        );
        assert!((to_vec(&momentum(&g, &vv)) - g.momentum(&v)).norm() < 1e-14);
    }
}
