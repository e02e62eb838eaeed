//! The pinhole camera with radial and tangential lens distortion: GTSAM's `Cal3DS2`, the
//! same model as OpenCV's `calib3d` with distortion coefficients (k1, k2, p1, p2).
//!
//! Units: points and translations in metres, pixel coordinates in pixels (x right, y down,
//! origin at the centre of the top-left pixel), focal lengths, skew and principal point in
//! pixels, distortion coefficients dimensionless (they act on normalized image coordinates).
//!
//! A [`Pose`] maps world points into the camera frame, `X_c = R·X_w + t`, with the camera's z
//! axis along the optical axis. Every projection can also return its analytic Jacobians with
//! respect to the nine camera parameters, the camera pose (six degrees of freedom) and the
//! world point, so a factor graph or the calibration's Levenberg–Marquardt can use them.

use nalgebra::{Matrix2, Matrix3, Rotation3, SMatrix, Vector3};
use serde::{Deserialize, Serialize};

/// Smallest depth (m, along the optical axis) a point may have to be projected.
pub const MIN_DEPTH_M: f64 = 1e-6;

/// Number of camera parameters in [`Camera::params`]: fx, fy, s, cx, cy, k1, k2, p1, p2.
pub const N_CAMERA_PARAMS: usize = 9;

/// Focal lengths, skew and principal point, all in pixels.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Intrinsics {
    /// Focal length along x (px).
    pub fx_px: f64,
    /// Focal length along y (px).
    pub fy_px: f64,
    /// Skew (px); 0 for every modern sensor.
    pub skew_px: f64,
    /// Principal point x (px).
    pub cx_px: f64,
    /// Principal point y (px).
    pub cy_px: f64,
}

/// Radial (k1, k2) and tangential (p1, p2) distortion coefficients, dimensionless.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Distortion {
    /// Radial coefficient of r².
    pub k1: f64,
    /// Radial coefficient of r⁴.
    pub k2: f64,
    /// First tangential coefficient.
    pub p1: f64,
    /// Second tangential coefficient.
    pub p2: f64,
}

/// A calibrated camera: image size, intrinsics and distortion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Image width (px).
    pub width_px: u32,
    /// Image height (px).
    pub height_px: u32,
    /// Focal lengths, skew, principal point.
    pub intrinsics: Intrinsics,
    /// Lens distortion.
    pub distortion: Distortion,
}

/// Where a world point is seen from: the world-to-camera transform `X_c = R·X_w + t`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Rotation world → camera.
    pub rotation: Rotation3<f64>,
    /// Translation world → camera (m): the world origin in the camera frame.
    pub translation: Vector3<f64>,
}

/// Why a point has no image.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum ProjectionError {
    /// The point is on or behind the camera's image plane (depth below [`MIN_DEPTH_M`]).
    #[error("point is behind the camera (depth {depth_m:.3e} m, must be at least {MIN_DEPTH_M:e} m)")]
    BehindCamera {
        /// The point's depth along the optical axis (m), clamped to ±1e12 so it stays finite.
        depth_m: f64,
    },
    /// A coordinate, pose or camera parameter is NaN or infinite, or the result overflowed.
    #[error("projection is not finite (a NaN or infinite input, or an overflow)")]
    NonFinite,
}

/// Why a pixel has no ray.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum UnprojectionError {
    /// The Newton inversion of the distortion did not converge for this pixel.
    #[error("lens distortion cannot be inverted at pixel ({u_px:.2}, {v_px:.2})")]
    NotInvertible {
        /// Pixel x.
        u_px: f64,
        /// Pixel y.
        v_px: f64,
    },
}

/// A projection with its analytic Jacobians (row 0: u, row 1: v; all in px per unit).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Projection {
    /// The pixel (u, v).
    pub pixel: [f64; 2],
    /// ∂(u,v)/∂(fx, fy, s, cx, cy, k1, k2, p1, p2).
    pub d_camera: SMatrix<f64, 2, N_CAMERA_PARAMS>,
    /// ∂(u,v)/∂(δω, δt) for the pose perturbation `R ← Exp(δω)·R`, `t ← t + δt` (rad, m).
    pub d_pose: SMatrix<f64, 2, 6>,
    /// ∂(u,v)/∂X_w (px/m).
    pub d_point: SMatrix<f64, 2, 3>,
}

impl Pose {
    /// The identity pose (camera frame = world frame).
    pub fn identity() -> Pose {
        Pose {
            rotation: Rotation3::identity(),
            translation: Vector3::zeros(),
        }
    }

    /// A pose from a rotation vector (axis × angle, rad) and a translation (m).
    pub fn from_rotation_vector(rvec: [f64; 3], t_m: [f64; 3]) -> Pose {
        Pose {
            rotation: Rotation3::new(Vector3::from(rvec)),
            translation: Vector3::from(t_m),
        }
    }

    /// The rotation vector (axis × angle, rad) of the rotation.
    pub fn rotation_vector(&self) -> [f64; 3] {
        let v = self.rotation.scaled_axis();
        [v.x, v.y, v.z]
    }

    /// The pose moved by `delta = (δω, δt)`: `R ← Exp(δω)·R`, `t ← t + δt` (the perturbation
    /// that [`Projection::d_pose`] differentiates). Lie-group retraction on SO(3) × R³.
    pub fn retract(&self, delta: &[f64; 6]) -> Pose {
        let dr = Rotation3::new(Vector3::new(delta[0], delta[1], delta[2]));
        Pose {
            rotation: dr * self.rotation,
            translation: self.translation + Vector3::new(delta[3], delta[4], delta[5]),
        }
    }

    /// A world point in the camera frame (m).
    pub fn transform(&self, point_world: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * point_world + self.translation
    }
}

/// Apply the distortion to normalized coordinates (x, y): the distorted (xd, yd) and
/// ∂(xd, yd)/∂(x, y). OpenCV calib3d distortion model (Brown–Conrady, k1 k2 p1 p2).
fn distort(d: &Distortion, x: f64, y: f64) -> ([f64; 2], Matrix2<f64>) {
    let r2 = x * x + y * y;
    let radial = 1.0 + d.k1 * r2 + d.k2 * r2 * r2;
    let xd = x * radial + 2.0 * d.p1 * x * y + d.p2 * (r2 + 2.0 * x * x);
    let yd = y * radial + d.p1 * (r2 + 2.0 * y * y) + 2.0 * d.p2 * x * y;
    // ∂radial/∂x = (k1 + 2 k2 r²)·2x, likewise for y.
    let dr = d.k1 + 2.0 * d.k2 * r2;
    let j = Matrix2::new(
        radial + 2.0 * x * x * dr + 2.0 * d.p1 * y + 6.0 * d.p2 * x,
        2.0 * x * y * dr + 2.0 * d.p1 * x + 2.0 * d.p2 * y,
        2.0 * x * y * dr + 2.0 * d.p1 * x + 2.0 * d.p2 * y,
        radial + 2.0 * y * y * dr + 6.0 * d.p1 * y + 2.0 * d.p2 * x,
    );
    ([xd, yd], j)
}

/// Skew-symmetric (cross-product) matrix of `v`: `[v]× w = v × w`.
fn hat(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

impl Camera {
    /// The nine parameters in the order of [`Projection::d_camera`]:
    /// fx, fy, s, cx, cy (px), k1, k2, p1, p2.
    pub fn params(&self) -> [f64; N_CAMERA_PARAMS] {
        let (i, d) = (&self.intrinsics, &self.distortion);
        [i.fx_px, i.fy_px, i.skew_px, i.cx_px, i.cy_px, d.k1, d.k2, d.p1, d.p2]
    }

    /// A camera of the given image size from the nine parameters of [`Camera::params`].
    pub fn from_params(width_px: u32, height_px: u32, p: &[f64; N_CAMERA_PARAMS]) -> Camera {
        Camera {
            width_px,
            height_px,
            intrinsics: Intrinsics {
                fx_px: p[0],
                fy_px: p[1],
                skew_px: p[2],
                cx_px: p[3],
                cy_px: p[4],
            },
            distortion: Distortion {
                k1: p[5],
                k2: p[6],
                p1: p[7],
                p2: p[8],
            },
        }
    }

    /// The pixel of a world point (m) seen from `pose`. Pinhole projection with OpenCV calib3d
    /// distortion (Cal3DS2): u = fx·xd + s·yd + cx, v = fy·yd + cy.
    pub fn project(&self, pose: &Pose, point_world: &Vector3<f64>) -> Result<[f64; 2], ProjectionError> {
        self.project_camera_frame(&pose.transform(point_world))
    }

    /// The pixel of a point already in the camera frame (m). OpenCV calib3d projection model.
    pub fn project_camera_frame(&self, pc: &Vector3<f64>) -> Result<[f64; 2], ProjectionError> {
        let [x, y] = normalize(pc)?;
        let ([xd, yd], _) = distort(&self.distortion, x, y);
        let i = &self.intrinsics;
        finite([i.fx_px * xd + i.skew_px * yd + i.cx_px, i.fy_px * yd + i.cy_px])
    }

    /// [`Camera::project`] with its analytic Jacobians with respect to the camera parameters,
    /// the pose and the point. Chain rule through the OpenCV calib3d / Cal3DS2 model.
    pub fn project_with_jacobians(
        &self,
        pose: &Pose,
        point_world: &Vector3<f64>,
    ) -> Result<Projection, ProjectionError> {
        let pc = pose.transform(point_world);
        let [x, y] = normalize(&pc)?;
        let d = &self.distortion;
        let i = &self.intrinsics;
        let ([xd, yd], jd) = distort(d, x, y);
        let pixel = finite([i.fx_px * xd + i.skew_px * yd + i.cx_px, i.fy_px * yd + i.cy_px])?;

        // ∂(u,v)/∂(xd,yd).
        let jk = Matrix2::new(i.fx_px, i.skew_px, 0.0, i.fy_px);
        // ∂(xd,yd)/∂(k1,k2,p1,p2).
        let r2 = x * x + y * y;
        let jdist = SMatrix::<f64, 2, 4>::new(
            x * r2,
            x * r2 * r2,
            2.0 * x * y,
            r2 + 2.0 * x * x,
            y * r2,
            y * r2 * r2,
            r2 + 2.0 * y * y,
            2.0 * x * y,
        );
        let mut d_camera = SMatrix::<f64, 2, N_CAMERA_PARAMS>::zeros();
        d_camera[(0, 0)] = xd;
        d_camera[(0, 2)] = yd;
        d_camera[(0, 3)] = 1.0;
        d_camera[(1, 1)] = yd;
        d_camera[(1, 4)] = 1.0;
        d_camera.fixed_view_mut::<2, 4>(0, 5).copy_from(&(jk * jdist));

        // ∂(x,y)/∂X_c.
        let z_inv = 1.0 / pc.z;
        let jn = SMatrix::<f64, 2, 3>::new(z_inv, 0.0, -x * z_inv, 0.0, z_inv, -y * z_inv);
        let j_pc = jk * jd * jn;
        let d_point = j_pc * pose.rotation.matrix();
        let mut d_pose = SMatrix::<f64, 2, 6>::zeros();
        let rx = pose.rotation * point_world;
        d_pose.fixed_view_mut::<2, 3>(0, 0).copy_from(&(j_pc * (-hat(&rx))));
        d_pose.fixed_view_mut::<2, 3>(0, 3).copy_from(&j_pc);
        if d_camera
            .iter()
            .chain(d_pose.iter())
            .chain(d_point.iter())
            .any(|v| !v.is_finite())
        {
            return Err(ProjectionError::NonFinite);
        }
        Ok(Projection {
            pixel,
            d_camera,
            d_pose,
            d_point,
        })
    }

    /// The normalized image coordinates (x, y) = (X/Z, Y/Z) of the ray through pixel (u, v):
    /// the inverse of [`Camera::project_camera_frame`]. Newton iteration on the OpenCV calib3d
    /// distortion model (as `cv::undistortPoints`, with the analytic Jacobian).
    pub fn unproject(&self, u_px: f64, v_px: f64) -> Result<[f64; 2], UnprojectionError> {
        let i = &self.intrinsics;
        let fail = UnprojectionError::NotInvertible { u_px, v_px };
        if i.fx_px == 0.0 || i.fy_px == 0.0 {
            return Err(fail);
        }
        let yd = (v_px - i.cy_px) / i.fy_px;
        let xd = (u_px - i.cx_px - i.skew_px * yd) / i.fx_px;
        let (mut x, mut y) = (xd, yd);
        for _ in 0..30 {
            let ([fx, fy], j) = distort(&self.distortion, x, y);
            let (ex, ey) = (fx - xd, fy - yd);
            if ex.abs() < 1e-13 && ey.abs() < 1e-13 {
                return Ok([x, y]);
            }
            let Some(ji) = j.try_inverse() else {
                return Err(fail);
            };
            x -= ji[(0, 0)] * ex + ji[(0, 1)] * ey;
            y -= ji[(1, 0)] * ex + ji[(1, 1)] * ey;
            if !(x.is_finite() && y.is_finite()) {
                return Err(fail);
            }
        }
        let ([fx, fy], _) = distort(&self.distortion, x, y);
        if (fx - xd).abs() < 1e-9 && (fy - yd).abs() < 1e-9 {
            Ok([x, y])
        } else {
            Err(fail)
        }
    }

    /// [`Camera::unproject`] and its Jacobian ∂(x, y)/∂(u, v) (per px): the inverse of the
    /// distortion's Jacobian times the inverse camera matrix. Inverse function theorem on the
    /// OpenCV calib3d model.
    pub fn unproject_with_jacobian(&self, u_px: f64, v_px: f64) -> Result<([f64; 2], Matrix2<f64>), UnprojectionError> {
        let [x, y] = self.unproject(u_px, v_px)?;
        let (_, jd) = distort(&self.distortion, x, y);
        let i = &self.intrinsics;
        let k = Matrix2::new(i.fx_px, i.skew_px, 0.0, i.fy_px);
        let j = (k * jd)
            .try_inverse()
            .ok_or(UnprojectionError::NotInvertible { u_px, v_px })?;
        Ok(([x, y], j))
    }
}

/// Perspective division with the depth check. Pinhole model (Hartley & Zisserman, Eq. 6.1).
fn normalize(pc: &Vector3<f64>) -> Result<[f64; 2], ProjectionError> {
    if !(pc.x.is_finite() && pc.y.is_finite() && pc.z.is_finite()) {
        return Err(ProjectionError::NonFinite);
    }
    if pc.z < MIN_DEPTH_M {
        return Err(ProjectionError::BehindCamera {
            depth_m: pc.z.clamp(-1e12, 1e12),
        });
    }
    Ok([pc.x / pc.z, pc.y / pc.z])
}

/// The pixel, or [`ProjectionError::NonFinite`] if it overflowed.
fn finite(p: [f64; 2]) -> Result<[f64; 2], ProjectionError> {
    if p[0].is_finite() && p[1].is_finite() {
        Ok(p)
    } else {
        Err(ProjectionError::NonFinite)
    }
}

#[cfg(test)]
mod tests;
