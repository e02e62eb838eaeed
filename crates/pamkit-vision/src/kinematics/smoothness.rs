//! Smoothness between frames: a white-noise acceleration prior. Three consecutive frames give
//! a finite-difference acceleration, which is zero with standard deviation σ (rad/s², m/s²).
//! It carries a marker through frames where it was hidden and damps pixel noise; σ large
//! enough for the jump's real accelerations keeps it from flattening them.

use pamkit::plan::graph::factors::check_noise;
use pamkit::plan::graph::{AdScalar, Factor, GraphError, Inputs, Key, Noise, PoseKey, ScalarKey, factor_base};

/// The three-point acceleration weights for frame gaps `h1 = t₁ − t₀` and `h2 = t₂ − t₁`:
/// `a ≈ w₀ x₀ + w₁ x₁ + w₂ x₂`, exact for quadratics.
fn weights(h1: f64, h2: f64, factor: &'static str) -> Result<[f64; 3], GraphError> {
    if !(h1.is_finite() && h2.is_finite() && h1 > 0.0 && h2 > 0.0) {
        return Err(GraphError::InvalidParameter {
            factor,
            reason: format!("frame gaps {h1} s and {h2} s: expected positive, finite times"),
        });
    }
    let s = 2.0 / (h1 + h2);
    Ok([s / h1, -s * (1.0 / h1 + 1.0 / h2), s / h2])
}

/// `r = θ̈ ≈ w₀θ₀ + w₁θ₁ + w₂θ₂` (1, rad/s²) on one joint over three frames.
///
/// Keys: the angle in the three frames, in time order.
#[derive(Debug, Clone)]
pub struct AngleAcceleration {
    q: [ScalarKey; 3],
    w: [f64; 3],
    keys: [Key; 3],
    noise: Noise,
}

impl AngleAcceleration {
    /// The factor on `q` at frames with gaps `h1`, `h2` (s), noise in rad/s².
    pub fn new(q: [ScalarKey; 3], h1: f64, h2: f64, noise: Noise) -> Result<Self, GraphError> {
        check_noise("angle_acceleration", &noise, 1)?;
        Ok(Self {
            q,
            w: weights(h1, h2, "angle_acceleration")?,
            keys: q.map(Key::from),
            noise,
        })
    }
}

factor_base!(AngleAcceleration, "angle_acceleration", 1, "The angle at three frames.");

impl Factor for AngleAcceleration {
    const TANGENT_DIM: usize = 3;
    /// The finite-difference acceleration.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        r[0] = x.scalar(self.q[0])? * self.w[0] + x.scalar(self.q[1])? * self.w[1] + x.scalar(self.q[2])? * self.w[2];
        Ok(())
    }
}

/// `r = (ξ₂ − ξ₁)·2/(h1 + h2)` (6; rad/s², m/s²) on a link pose over three frames, with the
/// body-frame velocities `ξ₁ = log(T₀⁻¹T₁)/h1` and `ξ₂ = log(T₁⁻¹T₂)/h2` (angular first).
///
/// Keys: the pose in the three frames, in time order.
#[derive(Debug, Clone)]
pub struct PoseAcceleration {
    pose: [PoseKey; 3],
    h: [f64; 2],
    keys: [Key; 3],
    noise: Noise,
}

impl PoseAcceleration {
    /// The factor on `pose` at frames with gaps `h1`, `h2` (s), noise (rad/s² ×3, m/s² ×3).
    pub fn new(pose: [PoseKey; 3], h1: f64, h2: f64, noise: Noise) -> Result<Self, GraphError> {
        check_noise("pose_acceleration", &noise, 6)?;
        weights(h1, h2, "pose_acceleration")?;
        Ok(Self {
            pose,
            h: [h1, h2],
            keys: pose.map(Key::from),
            noise,
        })
    }
}

factor_base!(PoseAcceleration, "pose_acceleration", 6, "The pose at three frames.");

impl Factor for PoseAcceleration {
    const TANGENT_DIM: usize = 18;
    /// The change of body velocity over the middle frame.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        let [a, b, c] = [x.pose(self.pose[0])?, x.pose(self.pose[1])?, x.pose(self.pose[2])?];
        let v1 = a.inverse().compose(&b).log();
        let v2 = b.inverse().compose(&c).log();
        let s = 2.0 / (self.h[0] + self.h[1]);
        for i in 0..6 {
            r[i] = (v2[i] * (1.0 / self.h[1]) - v1[i] * (1.0 / self.h[0])) * s;
        }
        Ok(())
    }
}
