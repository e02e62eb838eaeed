//! The projection factor of thesis §5.2: a marker's world point seen by the camera, with the
//! camera's pose and its Cal3DS2 calibration as variables (GTSAM's `GeneralSFMFactor2`).

use crate::camera::MIN_DEPTH_M;
use pamkit::plan::graph::factors::check_noise;
use pamkit::plan::graph::lie::PoseT;
use pamkit::plan::graph::scalar::c;
use pamkit::plan::graph::{AdScalar, Factor, GraphError, Inputs, Key, Noise, PoseKey, VectorKey, factor_base};

/// Residual (px) of a marker behind or on the camera's image plane, in both image axes: a
/// bounded, finite penalty instead of a division by a vanishing depth.
pub const BEHIND_CAMERA_PX: f64 = 1.0e4;

/// The nine Cal3DS2 parameters in [`crate::Camera::params`] order: fx, fy, s, cx, cy (px),
/// k1, k2, p1, p2.
pub type CalibrationKey = VectorKey<9>;

/// Pinhole projection with OpenCV/Cal3DS2 distortion of a point already in the camera frame (m)
/// to pixels, generic over the scalar; `None` when the point is not in front of the camera.
pub fn project_in_camera<T: AdScalar>(k: &[T; 9], p: &[T; 3]) -> Option<[T; 2]> {
    if p[2].re().is_nan() || p[2].re() < MIN_DEPTH_M {
        return None;
    }
    let inv = p[2].recip();
    let (x, y) = (p[0] * inv, p[1] * inv);
    let r2 = x * x + y * y;
    let radial = c::<T>(1.0) + k[5] * r2 + k[6] * r2 * r2;
    let xd = x * radial + k[7] * x * y * 2.0 + k[8] * (r2 + x * x * 2.0);
    let yd = y * radial + k[7] * (r2 + y * y * 2.0) + k[8] * x * y * 2.0;
    Some([k[0] * xd + k[2] * yd + k[3], k[1] * yd + k[4]])
}

/// Thesis §5.2 projection factor: `r = π(K, T_wc⁻¹ · X) − z` (2, px), where `T_wc` is the
/// camera's pose in the world, `K` its calibration and `X` the marker's world point (m).
///
/// Keys: camera pose, calibration, marker point. A point behind the camera gives the bounded
/// residual [`BEHIND_CAMERA_PX`] in each axis (and no gradient), never a NaN.
#[derive(Debug, Clone)]
pub struct Projection {
    camera: PoseKey,
    calibration: CalibrationKey,
    point: VectorKey<3>,
    measured_px: [f64; 2],
    keys: [Key; 3],
    noise: Noise,
}

impl Projection {
    /// The factor for one tracked pixel `measured_px` with its noise (2-D, px).
    pub fn new(
        camera: PoseKey,
        calibration: CalibrationKey,
        point: VectorKey<3>,
        measured_px: [f64; 2],
        noise: Noise,
    ) -> Result<Self, GraphError> {
        check_noise("projection", &noise, 2)?;
        Ok(Self {
            camera,
            calibration,
            point,
            measured_px,
            keys: [camera.into(), calibration.into(), point.into()],
            noise,
        })
    }
}

factor_base!(
    Projection,
    "projection",
    2,
    "Camera pose, calibration, marker world point."
);

impl Factor for Projection {
    const TANGENT_DIM: usize = 0;
    /// `π(K, T_wc⁻¹ X) − z`.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        let cam: PoseT<T> = x.pose(self.camera)?;
        let k = x.vector(self.calibration)?;
        let p = x.vector(self.point)?;
        let pc = cam.inverse().transform_point(&p);
        match project_in_camera(&k, &pc) {
            Some(uv) => {
                r[0] = uv[0] - self.measured_px[0];
                r[1] = uv[1] - self.measured_px[1];
            }
            None => {
                r[0] = c(BEHIND_CAMERA_PX);
                r[1] = c(BEHIND_CAMERA_PX);
            }
        }
        Ok(())
    }
}
