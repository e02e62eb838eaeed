//! Hermite–Simpson collocation over one interval `a → m → b` of a phase (separated form, as in
//! Betts, *Practical Methods for Optimal Control*, §4.6, and Moco/PSOPT): the midpoint `m` is a
//! full knot with its own dynamics, and two defects tie the three knots,
//!
//! ```text
//! Hermite (midpoint): x_m = ½(x_a + x_b) + (h/8)(ẋ_a − ẋ_b)
//! Simpson (end):      x_b = x_a + (h/6)(ẋ_a + 4ẋ_m + ẋ_b),     h = Δt_p · fraction
//! ```
//!
//! fourth-order accurate where the trapezoid of thesis Eq. 5.5 is second-order. `fraction` is
//! the interval's share of the phase duration (1/n_p for n_p intervals).
//!
//! - [`ScalarHermiteSimpson`]: a scalar and its derivative (θ by θ̇, θ̇ by θ̈).
//! - [`VectorHermiteSimpson`]: a vector and its derivative (the floating base's body twist by
//!   its body acceleration).
//! - [`PoseHermiteSimpson`]: the floating base pose on SE(3), collocated in the exponential
//!   coordinates `ξ(t) = log(T_a⁻¹ T(t))` centred on `T_a`, whose rate is
//!   `ξ̇ = dexp⁻¹_{−ξ} V = V + ½[ξ, V] + (1/12)[ξ, [ξ, V]] + O(ξ⁴)` for the body twist V (Iserles
//!   et al., *Lie-group methods*, 2000, §2.4); the series to second order keeps the method's
//!   fourth order.

use super::collocation::check_fraction;
use super::knot::KnotKeys;
use super::spatial::{Six, ad_twist};
use super::{RigidError, check_noise, key_at};
use crate::multibody::Model;
use crate::plan::graph::factor_base;
use crate::plan::graph::scalar::c;
use crate::plan::graph::{AdScalar, Factor, Graph, GraphError, Inputs, Key, Noise, PoseKey, ScalarKey, VectorKey};

/// The two Hermite–Simpson defects of one component: `[midpoint, end]`.
#[inline]
pub fn defects<T: AdScalar>(x: [T; 3], d: [T; 3], h: T) -> [T; 2] {
    let [xa, xm, xb] = x;
    let [da, dm, db] = d;
    [
        xm - (xa + xb) * c::<T>(0.5) - (da - db) * h * c::<T>(0.125),
        xb - xa - (da + dm * c::<T>(4.0) + db) * h / c::<T>(6.0),
    ]
}

/// Keys of a knot triple and their derivatives plus the phase duration.
fn triple_keys<K: Into<Key> + Copy>(x: [K; 3], d: [K; 3], dt: ScalarKey) -> [Key; 7] {
    [
        x[0].into(),
        x[1].into(),
        x[2].into(),
        d[0].into(),
        d[1].into(),
        d[2].into(),
        dt.into(),
    ]
}

/// Hermite–Simpson for a scalar: residuals `[midpoint, end]` (2). Keys: x_a, x_m, x_b, ẋ_a,
/// ẋ_m, ẋ_b, Δt.
#[derive(Debug, Clone)]
pub struct ScalarHermiteSimpson {
    x: [ScalarKey; 3],
    xdot: [ScalarKey; 3],
    dt: ScalarKey,
    fraction: f64,
    keys: [Key; 7],
    noise: Noise,
}

impl ScalarHermiteSimpson {
    /// `x = [x_a, x_m, x_b]`, `xdot` their derivatives, phase duration `dt`, interval `fraction`.
    pub fn new(
        x: [ScalarKey; 3],
        xdot: [ScalarKey; 3],
        dt: ScalarKey,
        fraction: f64,
        noise: Noise,
    ) -> Result<Self, RigidError> {
        check_noise("scalar_hermite_simpson", &noise, 2)?;
        check_fraction("scalar_hermite_simpson", fraction)?;
        Ok(Self {
            x,
            xdot,
            dt,
            fraction,
            keys: triple_keys(x, xdot, dt),
            noise,
        })
    }
}

factor_base!(
    ScalarHermiteSimpson,
    "scalar_hermite_simpson",
    2,
    "x_a, x_m, x_b, ẋ_a, ẋ_m, ẋ_b, Δt."
);

impl Factor for ScalarHermiteSimpson {
    const TANGENT_DIM: usize = 7;
    /// The midpoint and end defects.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        let h = x.scalar(self.dt)? * self.fraction;
        let v = [x.scalar(self.x[0])?, x.scalar(self.x[1])?, x.scalar(self.x[2])?];
        let d = [
            x.scalar(self.xdot[0])?,
            x.scalar(self.xdot[1])?,
            x.scalar(self.xdot[2])?,
        ];
        r.copy_from_slice(&defects(v, d, h));
        Ok(())
    }
}

/// Hermite–Simpson for a 6-vector (a body twist by its body acceleration): residuals
/// `[midpoints (6), ends (6)]`. Keys: x_a, x_m, x_b, ẋ_a, ẋ_m, ẋ_b, Δt.
#[derive(Debug, Clone)]
pub struct VectorHermiteSimpson {
    x: [VectorKey<6>; 3],
    xdot: [VectorKey<6>; 3],
    dt: ScalarKey,
    fraction: f64,
    keys: [Key; 7],
    noise: Noise,
}

impl VectorHermiteSimpson {
    /// `x = [x_a, x_m, x_b]`, `xdot` their derivatives, phase duration `dt`, interval `fraction`.
    pub fn new(
        x: [VectorKey<6>; 3],
        xdot: [VectorKey<6>; 3],
        dt: ScalarKey,
        fraction: f64,
        noise: Noise,
    ) -> Result<Self, RigidError> {
        check_noise("vector_hermite_simpson", &noise, 12)?;
        check_fraction("vector_hermite_simpson", fraction)?;
        Ok(Self {
            x,
            xdot,
            dt,
            fraction,
            keys: triple_keys(x, xdot, dt),
            noise,
        })
    }
}

factor_base!(
    VectorHermiteSimpson,
    "vector_hermite_simpson",
    12,
    "x_a, x_m, x_b, ẋ_a, ẋ_m, ẋ_b, Δt."
);

impl Factor for VectorHermiteSimpson {
    const TANGENT_DIM: usize = 0;
    /// The midpoint defects, then the end defects.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        let h = x.scalar(self.dt)? * self.fraction;
        let v = [x.vector(self.x[0])?, x.vector(self.x[1])?, x.vector(self.x[2])?];
        let d = [
            x.vector(self.xdot[0])?,
            x.vector(self.xdot[1])?,
            x.vector(self.xdot[2])?,
        ];
        for i in 0..6 {
            let [mid, end] = defects([v[0][i], v[1][i], v[2][i]], [d[0][i], d[1][i], d[2][i]], h);
            r[i] = mid;
            r[6 + i] = end;
        }
        Ok(())
    }
}

/// `ξ̇ = V + ½[ξ, V] + (1/12)[ξ, [ξ, V]]`: the rate of the exponential coordinates
/// `ξ = log(T_a⁻¹ T)` for the body twist V (Iserles et al. 2000, §2.4; the series to second
/// order, enough for fourth-order collocation).
pub fn exp_coordinate_rate<T: AdScalar>(xi: &Six<T>, v: &Six<T>) -> Six<T> {
    let once = ad_twist(xi, v);
    let twice = ad_twist(xi, &once);
    std::array::from_fn(|i| v[i] + once[i] * c::<T>(0.5) + twice[i] / c::<T>(12.0))
}

/// Hermite–Simpson on SE(3) for the floating base, in exponential coordinates about `T_a`:
/// with `ξ_m = log(T_a⁻¹T_m)`, `ξ_b = log(T_a⁻¹T_b)` and their rates
/// [`exp_coordinate_rate`] (`ξ̇_a = V_a`), the Hermite and Simpson defects on `ξ` (12: midpoint,
/// then end). Body twists (ω, v). Keys: T_a, T_m, T_b, V_a, V_m, V_b, Δt.
#[derive(Debug, Clone)]
pub struct PoseHermiteSimpson {
    pose: [PoseKey; 3],
    twist: [VectorKey<6>; 3],
    dt: ScalarKey,
    fraction: f64,
    keys: [Key; 7],
    noise: Noise,
}

impl PoseHermiteSimpson {
    /// `pose = [T_a, T_m, T_b]`, `twist` their body twists, phase duration `dt`, interval
    /// `fraction`.
    pub fn new(
        pose: [PoseKey; 3],
        twist: [VectorKey<6>; 3],
        dt: ScalarKey,
        fraction: f64,
        noise: Noise,
    ) -> Result<Self, RigidError> {
        check_noise("pose_hermite_simpson", &noise, 12)?;
        check_fraction("pose_hermite_simpson", fraction)?;
        Ok(Self {
            pose,
            twist,
            dt,
            fraction,
            keys: [
                pose[0].into(),
                pose[1].into(),
                pose[2].into(),
                twist[0].into(),
                twist[1].into(),
                twist[2].into(),
                dt.into(),
            ],
            noise,
        })
    }
}

factor_base!(
    PoseHermiteSimpson,
    "pose_hermite_simpson",
    12,
    "T_a, T_m, T_b, V_a, V_m, V_b, Δt."
);

impl Factor for PoseHermiteSimpson {
    const TANGENT_DIM: usize = 0;
    /// The midpoint defects, then the end defects, in exponential coordinates about T_a.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        let h = x.scalar(self.dt)? * self.fraction;
        let inv_a = x.pose(self.pose[0])?.inverse();
        let xi_m = inv_a.compose(&x.pose(self.pose[1])?).log();
        let xi_b = inv_a.compose(&x.pose(self.pose[2])?).log();
        let va = x.vector(self.twist[0])?;
        let rate_m = exp_coordinate_rate(&xi_m, &x.vector(self.twist[1])?);
        let rate_b = exp_coordinate_rate(&xi_b, &x.vector(self.twist[2])?);
        let zero = c::<T>(0.0);
        for i in 0..6 {
            let [mid, end] = defects([zero, xi_m[i], xi_b[i]], [va[i], rate_m[i], rate_b[i]], h);
            r[i] = mid;
            r[6 + i] = end;
        }
        Ok(())
    }
}

/// Collocate one interval `a → m → b` of a phase by Hermite–Simpson with interval length
/// `Δt·fraction`: per 1-DOF joint θ by θ̇ and θ̇ by θ̈ ([`ScalarHermiteSimpson`]); for a
/// floating root its pose by its twist ([`PoseHermiteSimpson`]) and its twist by its
/// acceleration ([`VectorHermiteSimpson`]). The other links follow from each knot's joint
/// factors. Isotropic noise `sigma`; returns the number of factors added.
pub fn add_interval_collocation(
    graph: &mut Graph,
    model: &Model,
    knots: [&KnotKeys; 3],
    dt: ScalarKey,
    fraction: f64,
    sigma: f64,
) -> Result<usize, RigidError> {
    let noise = |d: usize| Noise::isotropic(d, sigma).map_err(RigidError::from);
    let before = graph.len();
    let at3 = |f: &dyn Fn(&KnotKeys) -> Result<ScalarKey, RigidError>| -> Result<[ScalarKey; 3], RigidError> {
        Ok([f(knots[0])?, f(knots[1])?, f(knots[2])?])
    };
    for k in 0..model.nq {
        let q = at3(&|n| key_at(&n.q, k, "knot joint angles"))?;
        let qd = at3(&|n| key_at(&n.qd, k, "knot joint rates"))?;
        let qdd = at3(&|n| key_at(&n.qdd, k, "knot joint accelerations"))?;
        graph.add(ScalarHermiteSimpson::new(q, qd, dt, fraction, noise(2)?)?);
        graph.add(ScalarHermiteSimpson::new(qd, qdd, dt, fraction, noise(2)?)?);
    }
    if model.is_floating() {
        let mut pose = Vec::with_capacity(3);
        let mut twist = Vec::with_capacity(3);
        let mut accel = Vec::with_capacity(3);
        for n in knots {
            pose.push(key_at(&n.pose, 0, "knot poses")?);
            twist.push(key_at(&n.twist, 0, "knot twists")?);
            accel.push(key_at(&n.accel, 0, "knot accelerations")?);
        }
        let twist = [twist[0], twist[1], twist[2]];
        graph.add(PoseHermiteSimpson::new(
            [pose[0], pose[1], pose[2]],
            twist,
            dt,
            fraction,
            noise(12)?,
        )?);
        graph.add(VectorHermiteSimpson::new(
            twist,
            [accel[0], accel[1], accel[2]],
            dt,
            fraction,
            noise(12)?,
        )?);
    }
    Ok(graph.len() - before)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::factors::rigid::collocation::{PoseTrapezoid, ScalarTrapezoid, VectorTrapezoid};
    use crate::plan::graph::{Linearize, Values, assert_jacobians_match_fd};
    use crate::spatial::{Pose, Twist, se3_exp};
    use nalgebra::Vector3;

    fn eval<L: Linearize>(f: &L, v: &Values) -> f64 {
        let mut r = vec![0.0; f.residual_dim()];
        f.evaluate(v, &mut r).unwrap();
        r.iter().fold(0.0f64, |a, x| a.max(x.abs()))
    }

    /// Largest |residual| of the midpoint half and of the end half of a Hermite–Simpson factor.
    fn halves<L: Linearize>(f: &L, v: &Values) -> [f64; 2] {
        let mut r = vec![0.0; f.residual_dim()];
        f.evaluate(v, &mut r).unwrap();
        let n = r.len() / 2;
        let max = |x: &[f64]| x.iter().fold(0.0f64, |a, y| a.max(y.abs()));
        [max(&r[..n]), max(&r[n..])]
    }

    fn arr(t: &Twist) -> [f64; 6] {
        std::array::from_fn(|i| t[i])
    }

    /// The body-twist motion V(t) = V₀ + A sin(2t), joint angle sin(3t), from t₀.
    fn twist(t: f64) -> Twist {
        Twist::new(0.4, -0.3, 0.9, 1.0, 0.2, -0.5) + Twist::new(1.1, 0.6, -0.4, -0.8, 1.5, 0.3) * (2.0 * t).sin()
    }

    fn accel(t: f64) -> Twist {
        Twist::new(1.1, 0.6, -0.4, -0.8, 1.5, 0.3) * (2.0 * (2.0 * t).cos())
    }

    /// The pose at `t0 + s` from `start` at `t0`, by 4000 midpoint exponential steps.
    fn pose_after(start: Pose, t0: f64, s: f64) -> Pose {
        let m = 4000;
        let d = s / m as f64;
        let mut end = start;
        for k in 0..m {
            end = end.compose(&se3_exp(&(twist(t0 + (k as f64 + 0.5) * d) * d)));
        }
        end
    }

    /// Defects of both methods on the smooth motion over one interval of length h: the
    /// trapezoid's fall as h³ (×8 per halving); Hermite–Simpson's end (Simpson) defect as h⁵
    /// (×32) and its midpoint (cubic Hermite interpolation) defect as h⁴ (×16), for the scalar,
    /// vector and SE(3) forms alike — fourth order globally against the trapezoid's second.
    #[test]
    fn local_defects_fall_at_each_methods_order() {
        let start = Pose::from_xyz_rpy(Vector3::new(0.0, 0.2, 0.5), Vector3::new(-0.3, 0.1, 0.6));
        let t0 = 0.3;
        let mut prev: Option<([[f64; 2]; 3], [f64; 3])> = None;
        for h in [0.1, 0.05, 0.025, 0.0125] {
            let mut v = Values::new();
            let dtk = v.add_scalar(h);
            let times = [t0, t0 + h / 2.0, t0 + h];
            let p = [
                v.add_pose(start),
                v.add_pose(pose_after(start, t0, h / 2.0)),
                v.add_pose(pose_after(start, t0, h)),
            ];
            let tw = times.map(|t| v.add_vector(arr(&twist(t))));
            let ac = times.map(|t| v.add_vector(arr(&accel(t))));
            let x = times.map(|t| v.add_scalar((3.0 * t).sin()));
            let xd = times.map(|t| v.add_scalar(3.0 * (3.0 * t).cos()));
            let hs = [
                halves(&PoseHermiteSimpson::new(p, tw, dtk, 1.0, Noise::unit(12)).unwrap(), &v),
                halves(
                    &VectorHermiteSimpson::new(tw, ac, dtk, 1.0, Noise::unit(12)).unwrap(),
                    &v,
                ),
                halves(&ScalarHermiteSimpson::new(x, xd, dtk, 1.0, Noise::unit(2)).unwrap(), &v),
            ];
            let (pe, te, xe) = ([p[0], p[2]], [tw[0], tw[2]], [x[0], x[2]]);
            let trap = [
                eval(&PoseTrapezoid::new(pe, te, dtk, 1.0, Noise::unit(6)).unwrap(), &v),
                eval(
                    &VectorTrapezoid::new(te, [ac[0], ac[2]], dtk, 1.0, Noise::unit(6)).unwrap(),
                    &v,
                ),
                eval(
                    &ScalarTrapezoid::new(xe, [xd[0], xd[2]], dtk, 1.0, Noise::unit(1)).unwrap(),
                    &v,
                ),
            ];
            if let Some((ph, pt)) = prev {
                for k in 0..3 {
                    let (mid, end, rt) = (ph[k][0] / hs[k][0], ph[k][1] / hs[k][1], pt[k] / trap[k]);
                    assert!(
                        mid > 12.0 && mid < 20.0,
                        "h = {h}, form {k}: midpoint ratio {mid} ({hs:?})"
                    );
                    assert!(
                        end > 24.0 && end < 40.0,
                        "h = {h}, form {k}: Simpson ratio {end} ({hs:?})"
                    );
                    assert!(
                        rt > 6.0 && rt < 10.0,
                        "h = {h}, form {k}: trapezoid ratio {rt} ({trap:?})"
                    );
                }
            }
            prev = Some((hs, trap));
        }
    }

    /// Cubic motions are integrated exactly (Simpson's degree of exactness), and the dual-number
    /// Jacobians match finite differences at a non-zero residual.
    #[test]
    fn exact_on_cubics_and_jacobians_match() {
        let (dt, fraction) = (0.24, 0.25);
        let h = dt * fraction;
        let x = |t: f64| 0.3 - 1.2 * t + 2.0 * t * t - 4.0 * t * t * t;
        let xd = |t: f64| -1.2 + 4.0 * t - 12.0 * t * t;
        let mut v = Values::new();
        let dtk = v.add_scalar(dt);
        let times = [0.1, 0.1 + h / 2.0, 0.1 + h];
        let xs = times.map(|t| v.add_scalar(x(t)));
        let ds = times.map(|t| v.add_scalar(xd(t)));
        let f = ScalarHermiteSimpson::new(xs, ds, dtk, fraction, Noise::unit(2)).unwrap();
        assert!(eval(&f, &v) < 1e-15, "{}", eval(&f, &v));
        assert_jacobians_match_fd(&f, &v, 1e-8);

        let start = Pose::from_xyz_rpy(Vector3::new(0.1, 0.0, 1.0), Vector3::new(0.2, -0.4, 0.3));
        let p = [0.0, h / 2.0, h].map(|s| v.add_pose(pose_after(start, 0.7, s)));
        let tw = [0.7, 0.7 + h / 2.0, 0.7 + h].map(|t| v.add_vector(arr(&(twist(t) * 1.3))));
        let ac = [0.7, 0.7 + h / 2.0, 0.7 + h].map(|t| v.add_vector(arr(&accel(t))));
        let fp = PoseHermiteSimpson::new(p, tw, dtk, fraction, Noise::unit(12)).unwrap();
        assert!(eval(&fp, &v) > 1e-3, "the scaled twists do not match the poses");
        assert_jacobians_match_fd(&fp, &v, 1e-6);
        let fv = VectorHermiteSimpson::new(tw, ac, dtk, fraction, Noise::unit(12)).unwrap();
        assert_jacobians_match_fd(&fv, &v, 1e-6);

        assert!(ScalarHermiteSimpson::new(xs, ds, dtk, 0.0, Noise::unit(2)).is_err());
        assert!(PoseHermiteSimpson::new(p, tw, dtk, 0.5, Noise::unit(6)).is_err());
    }
}
