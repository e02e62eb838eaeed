//! SE(3) over a generic scalar, so pose residuals can be differentiated with dual numbers.
//!
//! Mirrors [`pamkit_spatial`] (Lynch & Park; twists `(ω, v)`, angular part first) with plain
//! arrays of [`AdScalar`]: a row-major 3×3 rotation and a translation. Every branch (small
//! angle, angle near π) tests the *real part* only, so a value and its derivative follow the
//! same formula; the small-angle series avoid `sqrt(0)`, whose derivative is infinite.

use super::scalar::{AdScalar, c};
use pamkit_spatial::Pose;

/// A 3-vector of generic scalars.
pub type Vec3<T> = [T; 3];
/// A row-major 3×3 matrix of generic scalars: `m[row][col]`.
pub type Mat3<T> = [[T; 3]; 3];

/// A rigid transform `(R, p)` with generic-scalar entries.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseT<T> {
    /// Rotation matrix, row-major.
    pub rot: Mat3<T>,
    /// Translation.
    pub trans: Vec3<T>,
}

/// Dot product `a·b`.
#[inline]
pub fn dot<T: AdScalar>(a: &Vec3<T>, b: &Vec3<T>) -> T {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Cross product `a × b`.
#[inline]
pub fn cross<T: AdScalar>(a: &Vec3<T>, b: &Vec3<T>) -> Vec3<T> {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Matrix product `a·b`.
#[inline]
pub fn mat_mul<T: AdScalar>(a: &Mat3<T>, b: &Mat3<T>) -> Mat3<T> {
    let mut out = [[c::<T>(0.0); 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            out[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        }
    }
    out
}

/// Matrix–vector product `a·x`.
#[inline]
pub fn mat_vec<T: AdScalar>(a: &Mat3<T>, x: &Vec3<T>) -> Vec3<T> {
    [
        a[0][0] * x[0] + a[0][1] * x[1] + a[0][2] * x[2],
        a[1][0] * x[0] + a[1][1] * x[1] + a[1][2] * x[2],
        a[2][0] * x[0] + a[2][1] * x[1] + a[2][2] * x[2],
    ]
}

/// Transpose `aᵀ`.
#[inline]
pub fn transpose<T: AdScalar>(a: &Mat3<T>) -> Mat3<T> {
    [
        [a[0][0], a[1][0], a[2][0]],
        [a[0][1], a[1][1], a[2][1]],
        [a[0][2], a[1][2], a[2][2]],
    ]
}

/// Skew-symmetric matrix `[w]` with `[w] x = w × x`.
#[inline]
pub fn skew<T: AdScalar>(w: &Vec3<T>) -> Mat3<T> {
    let z = c::<T>(0.0);
    [[z, -w[2], w[1]], [w[2], z, -w[0]], [-w[1], w[0], z]]
}

/// `I + a·K + b·K²`, the shape of Rodrigues-type formulas (Lynch & Park Eqs. 3.51, 3.88).
#[inline]
fn i_plus<T: AdScalar>(k: &Mat3<T>, a: T, b: T) -> Mat3<T> {
    let k2 = mat_mul(k, k);
    let mut out = [[c::<T>(0.0); 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            let id = if i == j { c::<T>(1.0) } else { c::<T>(0.0) };
            out[i][j] = id + k[i][j] * a + k2[i][j] * b;
        }
    }
    out
}

/// Rodrigues' formula `exp([ω])` (Lynch & Park Eq. 3.51), series below θ² = 1e-12.
pub fn so3_exp<T: AdScalar>(w: &Vec3<T>) -> Mat3<T> {
    let theta2 = dot(w, w);
    let k = skew(w);
    let (a, b) = if theta2.re() < 1e-12 {
        (c::<T>(1.0) - theta2 / 6.0, c::<T>(0.5) - theta2 / 24.0)
    } else {
        let t = theta2.sqrt();
        let (s, co) = t.sin_cos();
        (s / t, (c::<T>(1.0) - co) / theta2)
    };
    i_plus(&k, a, b)
}

/// Rotation vector ω = log(R) with |ω| ∈ [0, π], the generic twin of [`pamkit_spatial::so3_log`].
pub fn so3_log<T: AdScalar>(r: &Mat3<T>) -> Vec3<T> {
    let vee = [r[2][1] - r[1][2], r[0][2] - r[2][0], r[1][0] - r[0][1]];
    // |vee|² = 4 sin²θ; cos θ = (tr R − 1)/2.
    let s2 = dot(&vee, &vee);
    let cos_t = (r[0][0] + r[1][1] + r[2][2] - 1.0) * 0.5;
    let theta_re = (0.5 * s2.re().sqrt()).atan2(cos_t.re().clamp(-1.0, 1.0));
    if theta_re < 1e-6 {
        // θ/(2 sin θ) ≈ ½(1 + θ²/6) with θ² ≈ sin²θ = |vee|²/4: no sqrt, smooth at R = I.
        let f = (s2 / 24.0 + 1.0) * 0.5;
        return [vee[0] * f, vee[1] * f, vee[2] * f];
    }
    if std::f64::consts::PI - theta_re < 1e-3 {
        // Near π the antisymmetric part vanishes: nnᵀ = ((R + Rᵀ)/2 − cos θ I)/(1 − cos θ).
        let cos_t = if cos_t.re() < -1.0 { c::<T>(-1.0) } else { cos_t };
        let sin_t = if s2.re() > 0.0 { s2.sqrt() * 0.5 } else { c::<T>(0.0) };
        let theta = sin_t.atan2(cos_t);
        let denom = c::<T>(1.0) - cos_t;
        let nn = |i: usize, j: usize| {
            let id = if i == j { cos_t } else { c::<T>(0.0) };
            ((r[i][j] + r[j][i]) * 0.5 - id) / denom
        };
        let mut i = 0;
        for k in 1..3 {
            if nn(k, k).re() > nn(i, i).re() {
                i = k;
            }
        }
        let scale = if nn(i, i).re() > 1e-300 {
            nn(i, i).sqrt()
        } else {
            c::<T>(1e-150)
        };
        let mut n = [nn(0, i) / scale, nn(1, i) / scale, nn(2, i) / scale];
        let norm = dot(&n, &n).sqrt();
        n = [n[0] / norm, n[1] / norm, n[2] / norm];
        // The small antisymmetric part still fixes the sign of the axis.
        if n[0].re() * vee[0].re() + n[1].re() * vee[1].re() + n[2].re() * vee[2].re() < 0.0 {
            n = [-n[0], -n[1], -n[2]];
        }
        return [n[0] * theta, n[1] * theta, n[2] * theta];
    }
    let sin_t = s2.sqrt() * 0.5;
    let theta = sin_t.atan2(cos_t);
    let f = theta / (sin_t * 2.0);
    [vee[0] * f, vee[1] * f, vee[2] * f]
}

impl<T: AdScalar> PoseT<T> {
    /// The identity transform.
    pub fn identity() -> Self {
        let (o, z) = (c::<T>(1.0), c::<T>(0.0));
        Self {
            rot: [[o, z, z], [z, o, z], [z, z, o]],
            trans: [z; 3],
        }
    }

    /// A constant pose lifted from an `f64` [`Pose`].
    pub fn from_pose(t: &Pose) -> Self {
        let mut rot = [[c::<T>(0.0); 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                rot[i][j] = c(t.rot[(i, j)]);
            }
        }
        Self {
            rot,
            trans: [c(t.trans[0]), c(t.trans[1]), c(t.trans[2])],
        }
    }

    /// The real part as an `f64` [`Pose`].
    pub fn to_pose(&self) -> Pose {
        let rot = nalgebra::Matrix3::from_fn(|i, j| self.rot[i][j].re());
        Pose::new(
            rot,
            nalgebra::Vector3::new(self.trans[0].re(), self.trans[1].re(), self.trans[2].re()),
        )
    }

    /// Composition `self · other`.
    pub fn compose(&self, other: &Self) -> Self {
        let p = mat_vec(&self.rot, &other.trans);
        Self {
            rot: mat_mul(&self.rot, &other.rot),
            trans: [p[0] + self.trans[0], p[1] + self.trans[1], p[2] + self.trans[2]],
        }
    }

    /// The inverse `(Rᵀ, −Rᵀp)`.
    pub fn inverse(&self) -> Self {
        let rt = transpose(&self.rot);
        let p = mat_vec(&rt, &self.trans);
        Self {
            rot: rt,
            trans: [-p[0], -p[1], -p[2]],
        }
    }

    /// Map a point from the local frame to the reference frame, `R x + p`.
    pub fn transform_point(&self, x: &Vec3<T>) -> Vec3<T> {
        let p = mat_vec(&self.rot, x);
        [p[0] + self.trans[0], p[1] + self.trans[1], p[2] + self.trans[2]]
    }

    /// `exp([ξ])` for a twist ξ = (ω, v) (Lynch & Park Prop. 3.25), series below θ² = 1e-12.
    pub fn exp(xi: &[T; 6]) -> Self {
        let w = [xi[0], xi[1], xi[2]];
        let v = [xi[3], xi[4], xi[5]];
        let theta2 = dot(&w, &w);
        let k = skew(&w);
        let (b, cc) = if theta2.re() < 1e-12 {
            (c::<T>(0.5) - theta2 / 24.0, c::<T>(1.0 / 6.0) - theta2 / 120.0)
        } else {
            let t = theta2.sqrt();
            let (s, co) = t.sin_cos();
            ((c::<T>(1.0) - co) / theta2, (t - s) / (theta2 * t))
        };
        let g = i_plus(&k, b, cc);
        Self {
            rot: so3_exp(&w),
            trans: mat_vec(&g, &v),
        }
    }

    /// Twist ξ = (ω, v) with `exp([ξ]) = self`, |ω| ≤ π: the generic twin of [`pamkit_spatial::se3_log`].
    pub fn log(&self) -> [T; 6] {
        let w = so3_log(&self.rot);
        let theta2 = dot(&w, &w);
        let k = skew(&w);
        // G⁻¹ = I − ½[ω] + (1/θ² − (1+cos θ)/(2θ sin θ)) [ω]²
        let cc = if theta2.re() < 1e-10 {
            c::<T>(1.0 / 12.0) + theta2 / 720.0
        } else {
            let th = theta2.sqrt();
            let (s, co) = th.sin_cos();
            theta2.recip() - (co + 1.0) / (th * s * 2.0)
        };
        let ginv = i_plus(&k, c(-0.5), cc);
        let v = mat_vec(&ginv, &self.trans);
        [w[0], w[1], w[2], v[0], v[1], v[2]]
    }

    /// Right retraction `self · exp([δ])` (the pose convention of [`super::variables`]).
    pub fn retract(&self, delta: &[T; 6]) -> Self {
        self.compose(&Self::exp(delta))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Vector3, Vector6};
    use num_dual::Dual64;
    use pamkit_spatial::{se3_exp, se3_log};

    /// Test poses: identity, generic, near π (both branches) and a tiny rotation.
    fn poses() -> Vec<Pose> {
        vec![
            Pose::identity(),
            Pose::from_xyz_rpy(Vector3::new(0.3, -0.2, 1.0), Vector3::new(0.1, 0.4, -0.7)),
            Pose::from_xyz_rpy(Vector3::new(-1.0, 2.0, 0.5), Vector3::new(1.2, -0.3, 2.0)),
            se3_exp(&Vector6::new(0.0, 0.0, 3.1405, 1.0, 0.5, -0.2)),
            {
                // Rotation angle 3.1412: within 1e-3 of π, the near-π branch of the log.
                let w = Vector3::new(0.3, -0.2, 0.9).normalize() * 3.1412;
                se3_exp(&Vector6::new(w.x, w.y, w.z, 1.0, 0.5, -0.2))
            },
            se3_exp(&Vector6::new(1e-8, -2e-8, 3e-8, 0.4, 0.0, 0.1)),
        ]
    }

    /// The f64 instantiation agrees with `pamkit_spatial` on exp, log and inverse.
    #[test]
    fn f64_instantiation_matches_spatial() {
        for t in poses() {
            let g = PoseT::<f64>::from_pose(&t);
            let log_g = g.log();
            let log_s = se3_log(&t);
            for i in 0..6 {
                assert!((log_g[i] - log_s[i]).abs() < 1e-10, "log mismatch {log_g:?} vs {log_s}");
            }
            let xi: [f64; 6] = std::array::from_fn(|i| log_s[i]);
            let back = PoseT::<f64>::exp(&xi).to_pose();
            let e = se3_exp(&log_s);
            assert!((back.rot - e.rot).norm() < 1e-12 && (back.trans - e.trans).norm() < 1e-12);
            let id = g.compose(&g.inverse()).to_pose();
            assert!((id.rot - nalgebra::Matrix3::identity()).norm() < 1e-12 && id.trans.norm() < 1e-12);
        }
    }

    /// d/dt log(exp(t eₖ)) = eₖ at t = 0, with no NaN from sqrt(0).
    #[test]
    fn derivative_of_log_at_identity_is_finite_and_unit() {
        // d/dt log(exp(t e_k)) = e_k at t = 0: the small-angle branch must not hit sqrt(0).
        for k in 0..6 {
            let mut xi = [Dual64::from_re(0.0); 6];
            xi[k] = Dual64::from_re(0.0).derivative();
            let l = PoseT::exp(&xi).log();
            for i in 0..6 {
                let want = if i == k { 1.0 } else { 0.0 };
                assert!(
                    l[i].eps.is_finite() && (l[i].eps - want).abs() < 1e-12,
                    "k={k} i={i}: {:?}",
                    l[i]
                );
            }
        }
    }

    /// Dual-number derivatives of `log(T·exp(δ))` match central differences.
    #[test]
    fn dual_derivatives_of_log_match_finite_differences() {
        for t in poses() {
            let base = PoseT::<f64>::from_pose(&t);
            for k in 0..6 {
                let mut xi = [Dual64::from_re(0.0); 6];
                xi[k] = Dual64::from_re(0.0).derivative();
                let l = PoseT::<Dual64>::from_pose(&t).retract(&xi).log();
                let h = 1e-6;
                let mut dp = [0.0; 6];
                dp[k] = h;
                let mut dm = [0.0; 6];
                dm[k] = -h;
                let (lp, lm) = (base.retract(&dp).log(), base.retract(&dm).log());
                for i in 0..6 {
                    let fd = (lp[i] - lm[i]) / (2.0 * h);
                    assert!(
                        (l[i].eps - fd).abs() < 1e-6 * (1.0 + fd.abs()),
                        "k={k} i={i}: {} vs {fd}",
                        l[i].eps
                    );
                }
            }
        }
    }
}
