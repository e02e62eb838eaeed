//! Trapezoidal collocation between consecutive knots, thesis Eq. 5.5:
//! `x_{k+1} = x_k + ½(f_k + f_{k+1}) Δt_p / n_p`, with the phase duration `Δt_p` a scalar
//! decision variable and `fraction = 1/n_p` the knot spacing as a share of it.
//!
//! - [`ScalarTrapezoid`]: a scalar and its derivative (θ and θ̇, or θ̇ and θ̈).
//! - [`VectorTrapezoid`]: a vector and its derivative, e.g. the floating base's body twist and
//!   body acceleration, `V_{k+1} = V_k + ½(V̇_k + V̇_{k+1}) h`. For body-frame quantities `V̇` is
//!   the derivative of the body twist's components (pamkit's `a[0..6]`), so this is exact for a
//!   constant body acceleration.
//! - [`PoseTrapezoid`]: the floating base pose on SE(3), `T_{k+1} = T_k · exp([½(V_k + V_{k+1}) h])`
//!   with body twists (pamkit's [`integrate_configuration`](crate::multibody::integrate_configuration)
//!   with the mean twist); exact for a constant twist, second-order accurate otherwise.

use super::knot::KnotKeys;
use super::spatial::{add6, scale6};
use super::{RigidError, check_noise, key_at};
use crate::multibody::Model;
use crate::plan::graph::factor_base;
use crate::plan::graph::scalar::c;
use crate::plan::graph::{
    AdScalar, Factor, FactorBase, Graph, GraphError, Inputs, Key, Noise, PoseKey, PoseT, ScalarKey, VectorKey,
};

/// Check the knot spacing `fraction = 1/n_p` (a step's or an interval's share of its phase).
pub(super) fn check_fraction(factor: &'static str, fraction: f64) -> Result<(), RigidError> {
    if fraction.is_finite() && fraction > 0.0 {
        Ok(())
    } else {
        Err(RigidError::Graph(GraphError::InvalidParameter {
            factor,
            reason: format!("knot spacing fraction {fraction} must be finite and > 0 (it is 1/n_p)"),
        }))
    }
}

/// Eq. 5.5 for a scalar: `r = x₁ − x₀ − ½(ẋ₀ + ẋ₁) · Δt · fraction` (1).
/// Keys: x₀, x₁, ẋ₀, ẋ₁, Δt.
#[derive(Debug, Clone)]
pub struct ScalarTrapezoid {
    x: [ScalarKey; 2],
    xdot: [ScalarKey; 2],
    dt: ScalarKey,
    fraction: f64,
    keys: [Key; 5],
    noise: Noise,
}

impl ScalarTrapezoid {
    /// `x = [x_k, x_{k+1}]`, `xdot = [ẋ_k, ẋ_{k+1}]`, phase duration `dt`, step `fraction` of it.
    pub fn new(
        x: [ScalarKey; 2],
        xdot: [ScalarKey; 2],
        dt: ScalarKey,
        fraction: f64,
        noise: Noise,
    ) -> Result<Self, RigidError> {
        check_noise("scalar_trapezoid", &noise, 1)?;
        check_fraction("scalar_trapezoid", fraction)?;
        Ok(Self {
            x,
            xdot,
            dt,
            fraction,
            keys: [x[0].into(), x[1].into(), xdot[0].into(), xdot[1].into(), dt.into()],
            noise,
        })
    }
}

factor_base!(ScalarTrapezoid, "scalar_trapezoid", 1, "x₀, x₁, ẋ₀, ẋ₁, Δt.");

impl Factor for ScalarTrapezoid {
    const TANGENT_DIM: usize = 5;
    /// `r = x₁ − x₀ − ½(ẋ₀ + ẋ₁) h`.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        let h = x.scalar(self.dt)? * self.fraction;
        let mean = (x.scalar(self.xdot[0])? + x.scalar(self.xdot[1])?) * 0.5;
        r[0] = x.scalar(self.x[1])? - x.scalar(self.x[0])? - mean * h;
        Ok(())
    }
}

/// Eq. 5.5 for an `N`-vector: `r = x₁ − x₀ − ½(ẋ₀ + ẋ₁) · Δt · fraction` (N).
/// Keys: x₀, x₁, ẋ₀, ẋ₁, Δt.
#[derive(Debug, Clone)]
pub struct VectorTrapezoid<const N: usize> {
    x: [VectorKey<N>; 2],
    xdot: [VectorKey<N>; 2],
    dt: ScalarKey,
    fraction: f64,
    keys: [Key; 5],
    noise: Noise,
}

impl<const N: usize> VectorTrapezoid<N> {
    /// `x = [x_k, x_{k+1}]`, `xdot = [ẋ_k, ẋ_{k+1}]`, phase duration `dt`, step `fraction` of it.
    pub fn new(
        x: [VectorKey<N>; 2],
        xdot: [VectorKey<N>; 2],
        dt: ScalarKey,
        fraction: f64,
        noise: Noise,
    ) -> Result<Self, RigidError> {
        check_noise("vector_trapezoid", &noise, N)?;
        check_fraction("vector_trapezoid", fraction)?;
        Ok(Self {
            x,
            xdot,
            dt,
            fraction,
            keys: [x[0].into(), x[1].into(), xdot[0].into(), xdot[1].into(), dt.into()],
            noise,
        })
    }
}

impl<const N: usize> FactorBase for VectorTrapezoid<N> {
    /// Kind name for reports.
    fn kind(&self) -> &'static str {
        "vector_trapezoid"
    }
    /// x₀, x₁, ẋ₀, ẋ₁, Δt.
    fn keys(&self) -> &[Key] {
        &self.keys
    }
    /// N residuals.
    fn residual_dim(&self) -> usize {
        N
    }
    /// The factor's noise.
    fn noise(&self) -> &Noise {
        &self.noise
    }
}

impl<const N: usize> Factor for VectorTrapezoid<N> {
    const TANGENT_DIM: usize = if 4 * N < 12 { 4 * N + 1 } else { 0 };
    /// `r = x₁ − x₀ − ½(ẋ₀ + ẋ₁) h`.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        let h = x.scalar(self.dt)? * self.fraction;
        let (x0, x1) = (x.vector(self.x[0])?, x.vector(self.x[1])?);
        let (d0, d1) = (x.vector(self.xdot[0])?, x.vector(self.xdot[1])?);
        for i in 0..N {
            r[i] = x1[i] - x0[i] - (d0[i] + d1[i]) * h * 0.5;
        }
        Ok(())
    }
}

/// Eq. 5.5 on SE(3) for the floating base: `r = log((T₀ · exp([½(V₀ + V₁) h]))⁻¹ · T₁)` (6),
/// body twists (ω, v), `h = Δt · fraction`. Keys: T₀, T₁, V₀, V₁, Δt.
#[derive(Debug, Clone)]
pub struct PoseTrapezoid {
    pose: [PoseKey; 2],
    twist: [VectorKey<6>; 2],
    dt: ScalarKey,
    fraction: f64,
    keys: [Key; 5],
    noise: Noise,
}

impl PoseTrapezoid {
    /// `pose = [T_k, T_{k+1}]`, `twist = [V_k, V_{k+1}]`, phase duration `dt`, step `fraction` of it.
    pub fn new(
        pose: [PoseKey; 2],
        twist: [VectorKey<6>; 2],
        dt: ScalarKey,
        fraction: f64,
        noise: Noise,
    ) -> Result<Self, RigidError> {
        check_noise("pose_trapezoid", &noise, 6)?;
        check_fraction("pose_trapezoid", fraction)?;
        Ok(Self {
            pose,
            twist,
            dt,
            fraction,
            keys: [
                pose[0].into(),
                pose[1].into(),
                twist[0].into(),
                twist[1].into(),
                dt.into(),
            ],
            noise,
        })
    }
}

factor_base!(PoseTrapezoid, "pose_trapezoid", 6, "T₀, T₁, V₀, V₁, Δt.");

impl Factor for PoseTrapezoid {
    const TANGENT_DIM: usize = 0;
    /// `r = log((T₀ exp(½(V₀ + V₁) h))⁻¹ T₁)`.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        let h = x.scalar(self.dt)? * self.fraction;
        let mean = scale6(&add6(&x.vector(self.twist[0])?, &x.vector(self.twist[1])?), c::<T>(0.5));
        let step = PoseT::exp(&scale6(&mean, h));
        let predicted = x.pose(self.pose[0])?.compose(&step);
        let e = predicted.inverse().compose(&x.pose(self.pose[1])?).log();
        r.copy_from_slice(&e);
        Ok(())
    }
}

/// Collocate two consecutive knots `k0 → k1` of a phase (Eq. 5.5) with step `Δt·fraction`:
/// per 1-DOF joint θ by θ̇ and θ̇ by θ̈ ([`ScalarTrapezoid`]); for a floating root its pose by its
/// twist ([`PoseTrapezoid`]) and its twist by its acceleration ([`VectorTrapezoid`]). The other
/// links' poses, twists and accelerations follow from the joint factors of each knot, so they
/// are not collocated again. Isotropic noise `sigma`; returns the number of factors added.
pub fn add_knot_collocation(
    graph: &mut Graph,
    model: &Model,
    [k0, k1]: [&KnotKeys; 2],
    dt: ScalarKey,
    fraction: f64,
    sigma: f64,
) -> Result<usize, RigidError> {
    let noise = |d: usize| Noise::isotropic(d, sigma).map_err(RigidError::from);
    let before = graph.len();
    for k in 0..model.nq {
        let q = [
            key_at(&k0.q, k, "knot joint angles")?,
            key_at(&k1.q, k, "knot joint angles")?,
        ];
        let qd = [
            key_at(&k0.qd, k, "knot joint rates")?,
            key_at(&k1.qd, k, "knot joint rates")?,
        ];
        let qdd = [
            key_at(&k0.qdd, k, "knot joint accelerations")?,
            key_at(&k1.qdd, k, "knot joint accelerations")?,
        ];
        graph.add(ScalarTrapezoid::new(q, qd, dt, fraction, noise(1)?)?);
        graph.add(ScalarTrapezoid::new(qd, qdd, dt, fraction, noise(1)?)?);
    }
    if model.is_floating() {
        let pose = [key_at(&k0.pose, 0, "knot poses")?, key_at(&k1.pose, 0, "knot poses")?];
        let twist = [
            key_at(&k0.twist, 0, "knot twists")?,
            key_at(&k1.twist, 0, "knot twists")?,
        ];
        let accel = [
            key_at(&k0.accel, 0, "knot accelerations")?,
            key_at(&k1.accel, 0, "knot accelerations")?,
        ];
        graph.add(PoseTrapezoid::new(pose, twist, dt, fraction, noise(6)?)?);
        graph.add(VectorTrapezoid::new(twist, accel, dt, fraction, noise(6)?)?);
    }
    Ok(graph.len() - before)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::graph::{Linearize, Values, assert_jacobians_match_fd};
    use crate::spatial::{Pose, Twist, se3_exp};
    use nalgebra::Vector3;

    fn eval<L: Linearize>(f: &L, v: &Values) -> f64 {
        let mut r = vec![0.0; f.residual_dim()];
        f.evaluate(v, &mut r).unwrap();
        r.iter().fold(0.0f64, |a, x| a.max(x.abs()))
    }

    fn arr(t: &Twist) -> [f64; 6] {
        std::array::from_fn(|i| t[i])
    }

    /// Constant-acceleration joint and twist motions, and a constant-twist pose motion, over a
    /// phase of duration `dt` split in `n` steps: the trapezoid is exact on them.
    #[test]
    fn exact_on_constant_acceleration() {
        let (dt, n) = (0.3, 4.0);
        let h = dt / n;
        let (th0, w0, alpha) = (0.4, -1.2, 3.5);
        let theta = |t: f64| th0 + w0 * t + 0.5 * alpha * t * t;
        let rate = |t: f64| w0 + alpha * t;
        let mut v = Values::new();
        let dtk = v.add_scalar(dt);
        let t1 = 0.7;
        let x = [v.add_scalar(theta(t1)), v.add_scalar(theta(t1 + h))];
        let xd = [v.add_scalar(rate(t1)), v.add_scalar(rate(t1 + h))];
        let xdd = [v.add_scalar(alpha), v.add_scalar(alpha)];
        let f = ScalarTrapezoid::new(x, xd, dtk, 1.0 / n, Noise::unit(1)).unwrap();
        let g = ScalarTrapezoid::new(xd, xdd, dtk, 1.0 / n, Noise::unit(1)).unwrap();
        assert!(eval(&f, &v) < 1e-14 && eval(&g, &v) < 1e-14);
        assert_jacobians_match_fd(&f, &v, 1e-8);

        let v0 = Twist::new(0.3, -0.5, 0.8, 1.0, -0.2, 0.4);
        let acc = Twist::new(-1.0, 0.4, 0.2, 0.5, 2.0, -9.0);
        let tw = [
            v.add_vector(arr(&(v0 + acc * t1))),
            v.add_vector(arr(&(v0 + acc * (t1 + h)))),
        ];
        let ac = [v.add_vector(arr(&acc)), v.add_vector(arr(&acc))];
        let fv = VectorTrapezoid::new(tw, ac, dtk, 1.0 / n, Noise::unit(6)).unwrap();
        assert!(eval(&fv, &v) < 1e-14);
        assert_jacobians_match_fd(&fv, &v, 1e-8);

        let start = Pose::from_xyz_rpy(Vector3::new(0.1, 0.0, 1.0), Vector3::new(0.2, -0.4, 0.3));
        let p = [v.add_pose(start), v.add_pose(start.compose(&se3_exp(&(v0 * h))))];
        let same = [v.add_vector(arr(&v0)), v.add_vector(arr(&v0))];
        let fp = PoseTrapezoid::new(p, same, dtk, 1.0 / n, Noise::unit(6)).unwrap();
        assert!(eval(&fp, &v) < 1e-13, "{}", eval(&fp, &v));
        assert_jacobians_match_fd(&fp, &v, 1e-6);
        // A moving twist too, for the Jacobian at a non-zero residual.
        let fp2 = PoseTrapezoid::new(p, tw, dtk, 1.0 / n, Noise::unit(6)).unwrap();
        assert!(eval(&fp2, &v) > 1e-4);
        assert_jacobians_match_fd(&fp2, &v, 1e-6);

        assert!(ScalarTrapezoid::new(x, xd, dtk, 0.0, Noise::unit(1)).is_err());
        assert!(PoseTrapezoid::new(p, tw, dtk, 0.5, Noise::unit(3)).is_err());
    }

    /// A smooth motion: body twist V(t) = V₀ + A sin(2t) (integrated finely on SE(3)), joint
    /// angle sin(3t). The local trapezoid error is O(h³), so halving h divides it by ~8.
    #[test]
    fn error_shrinks_on_smooth_motion() {
        let v0 = Twist::new(0.4, -0.3, 0.9, 1.0, 0.2, -0.5);
        let amp = Twist::new(1.1, 0.6, -0.4, -0.8, 1.5, 0.3);
        let twist = |t: f64| v0 + amp * (2.0 * t).sin();
        let accel = |t: f64| amp * (2.0 * (2.0 * t).cos());
        let start = Pose::from_xyz_rpy(Vector3::new(0.0, 0.2, 0.5), Vector3::new(-0.3, 0.1, 0.6));
        let t0 = 0.3;
        let mut prev: Option<[f64; 3]> = None;
        for h in [0.1, 0.05, 0.025, 0.0125] {
            // Midpoint exponential steps, 2nd order in a step 4000× smaller than h.
            let m = 4000;
            let d = h / m as f64;
            let mut end = start;
            for s in 0..m {
                end = end.compose(&se3_exp(&(twist(t0 + (s as f64 + 0.5) * d) * d)));
            }
            let mut v = Values::new();
            let dtk = v.add_scalar(h);
            let p = [v.add_pose(start), v.add_pose(end)];
            let tw = [v.add_vector(arr(&twist(t0))), v.add_vector(arr(&twist(t0 + h)))];
            let ac = [v.add_vector(arr(&accel(t0))), v.add_vector(arr(&accel(t0 + h)))];
            let x = [v.add_scalar((3.0 * t0).sin()), v.add_scalar((3.0 * (t0 + h)).sin())];
            let xd = [
                v.add_scalar(3.0 * (3.0 * t0).cos()),
                v.add_scalar(3.0 * (3.0 * (t0 + h)).cos()),
            ];
            let errs = [
                eval(&PoseTrapezoid::new(p, tw, dtk, 1.0, Noise::unit(6)).unwrap(), &v),
                eval(&VectorTrapezoid::new(tw, ac, dtk, 1.0, Noise::unit(6)).unwrap(), &v),
                eval(&ScalarTrapezoid::new(x, xd, dtk, 1.0, Noise::unit(1)).unwrap(), &v),
            ];
            if let Some(pe) = prev {
                for k in 0..3 {
                    let ratio = pe[k] / errs[k];
                    assert!(
                        ratio > 6.0 && ratio < 10.0,
                        "h = {h}, factor {k}: ratio {ratio} ({errs:?})"
                    );
                }
            }
            prev = Some(errs);
        }
    }
}
