//! Camera calibration from checkerboard views: Zhang's closed form (homographies, intrinsics
//! from the image of the absolute conic, extrinsics per view), then Levenberg–Marquardt over
//! the intrinsics (skew held at 0), the distortion (k1, k2, p1, p2) and every board pose.

use crate::camera::{Camera, Distortion, Intrinsics, N_CAMERA_PARAMS, Pose, ProjectionError};
use crate::checkerboard::Board;
use crate::homography::{Homography, fit_homography};
use nalgebra::{DMatrix, DVector, Matrix3, Rotation3, Vector3};

/// Camera parameters the refinement adjusts: fx, fy, cx, cy, k1, k2, p1, p2 (skew stays 0).
const FREE: [usize; 8] = [0, 1, 3, 4, 5, 6, 7, 8];

/// The result of a calibration.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    /// The calibrated camera.
    pub camera: Camera,
    /// Each view's board pose (board frame → camera frame).
    pub poses: Vec<Pose>,
    /// Each view's RMS reprojection error (px).
    pub view_rms_px: Vec<f64>,
    /// RMS reprojection error over all corners (px): √(Σ‖r‖² / corners).
    pub rms_px: f64,
    /// Standard deviations of fx, fy, cx, cy (px), k1, k2, p1, p2 from s²(JᵀJ)⁻¹.
    pub std_dev: [f64; 8],
    /// Levenberg–Marquardt iterations taken.
    pub iterations: usize,
}

/// Why a calibration failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CalibrationError {
    /// Fewer than three views.
    #[error("calibration needs at least 3 views of the board, got {0}")]
    TooFewViews(usize),
    /// A view has the wrong number of corners.
    #[error("view {view} has {got} corners, the board has {expected}")]
    CornerCount {
        /// The view.
        view: usize,
        /// Corners given.
        got: usize,
        /// Corners of the board.
        expected: usize,
    },
    /// A view's homography could not be fitted.
    #[error("view {view}: {reason}")]
    Homography {
        /// The view.
        view: usize,
        /// What went wrong.
        reason: String,
    },
    /// The closed-form intrinsics are not physical (views too alike, e.g. all parallel).
    #[error("the closed-form intrinsics are degenerate ({0}); use views tilted in different directions")]
    Degenerate(String),
    /// A corner cannot be projected at the initial estimate.
    #[error("view {view}: {source}")]
    Projection {
        /// The view.
        view: usize,
        /// The projection's error.
        source: ProjectionError,
    },
}

/// Calibrate a camera of `width × height` px from views of `board`, each view's corners (px)
/// in board order.
pub fn calibrate(
    board: &Board,
    views: &[Vec<[f64; 2]>],
    width_px: u32,
    height_px: u32,
) -> Result<Calibration, CalibrationError> {
    if views.len() < 3 {
        return Err(CalibrationError::TooFewViews(views.len()));
    }
    let obj: Vec<[f64; 2]> = board.corners().iter().map(|p| [p.x, p.y]).collect();
    let mut homs = Vec::with_capacity(views.len());
    for (view, c) in views.iter().enumerate() {
        if c.len() != obj.len() {
            return Err(CalibrationError::CornerCount {
                view,
                got: c.len(),
                expected: obj.len(),
            });
        }
        homs.push(fit_homography(&obj, c).map_err(|e| CalibrationError::Homography {
            view,
            reason: e.to_string(),
        })?);
    }
    let k = zhang_intrinsics(&homs, width_px, height_px)?;
    let poses: Vec<Pose> = homs.iter().map(|h| extrinsics(&k, h)).collect::<Result<_, _>>()?;
    let camera = Camera {
        width_px,
        height_px,
        intrinsics: Intrinsics {
            fx_px: k[(0, 0)],
            fy_px: k[(1, 1)],
            skew_px: 0.0,
            cx_px: k[(0, 2)],
            cy_px: k[(1, 2)],
        },
        distortion: Distortion::default(),
    };
    refine(board, views, camera, poses)
}

/// Zhang's constraint vector v_ij of homography columns i, j. Zhang 2000, Eq. 7.
fn v_ij(h: &Matrix3<f64>, i: usize, j: usize) -> [f64; 6] {
    let (a, b) = (h.column(i), h.column(j));
    [
        a[0] * b[0],
        a[0] * b[1] + a[1] * b[0],
        a[1] * b[1],
        a[2] * b[0] + a[0] * b[2],
        a[2] * b[1] + a[1] * b[2],
        a[2] * b[2],
    ]
}

/// The camera matrix K from the homographies, with zero skew imposed, computed in image
/// coordinates scaled to about ±1 for conditioning. Zhang 2000, Eqs. 8–9 and Appendix B.
fn zhang_intrinsics(homs: &[Homography], width_px: u32, height_px: u32) -> Result<Matrix3<f64>, CalibrationError> {
    let s = 2.0 / f64::from(width_px.max(height_px).max(1));
    let (u0, v0) = (f64::from(width_px) / 2.0, f64::from(height_px) / 2.0);
    let t = Matrix3::new(s, 0.0, -s * u0, 0.0, s, -s * v0, 0.0, 0.0, 1.0);
    let mut v = DMatrix::<f64>::zeros(2 * homs.len() + 1, 6);
    for (k, h) in homs.iter().enumerate() {
        let hn = t * h.0;
        let hn = hn / hn.norm();
        let (a, b, c) = (v_ij(&hn, 0, 1), v_ij(&hn, 0, 0), v_ij(&hn, 1, 1));
        for col in 0..6 {
            v[(2 * k, col)] = a[col];
            v[(2 * k + 1, col)] = b[col] - c[col];
        }
    }
    // Zero skew: B12 = 0 (Zhang 2000, §3.1), weighted to hold.
    v[(2 * homs.len(), 1)] = 10.0;
    let svd = v.svd(false, true);
    let vt = svd.v_t.ok_or_else(|| CalibrationError::Degenerate("no SVD".into()))?;
    let (kmin, _) = svd
        .singular_values
        .iter()
        .enumerate()
        .fold((0, f64::MAX), |b, (k, &x)| if x < b.1 { (k, x) } else { b });
    let b: Vec<f64> = (0..6).map(|c| vt[(kmin, c)]).collect();
    let (b11, b12, b22, b13, b23, b33) = (b[0], b[1], b[2], b[3], b[4], b[5]);
    let den = b11 * b22 - b12 * b12;
    if den.abs() < 1e-300 || b11.abs() < 1e-300 {
        return Err(CalibrationError::Degenerate("B11·B22 − B12² = 0".into()));
    }
    let cy = (b12 * b13 - b11 * b23) / den;
    let lambda = b33 - (b13 * b13 + cy * (b12 * b13 - b11 * b23)) / b11;
    let fx2 = lambda / b11;
    let fy2 = lambda * b11 / den;
    if !(fx2 > 0.0 && fy2 > 0.0) {
        return Err(CalibrationError::Degenerate(format!("α² = {fx2:.3e}, β² = {fy2:.3e}")));
    }
    let (fx, fy) = (fx2.sqrt(), fy2.sqrt());
    let gamma = -b12 * fx * fx * fy / lambda;
    let cx = gamma * cy / fy - b13 * fx * fx / lambda;
    let kn = Matrix3::new(fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0);
    let ti = t
        .try_inverse()
        .ok_or_else(|| CalibrationError::Degenerate("image scaling".into()))?;
    let k = ti * kn;
    if k.iter().any(|x| !x.is_finite()) {
        return Err(CalibrationError::Degenerate("non-finite K".into()));
    }
    Ok(k)
}

/// A view's board pose from K and its homography: r1, r2, t = λK⁻¹h1,2,3, r3 = r1 × r2, the
/// rotation made orthonormal by SVD, the sign chosen so the board is in front of the camera.
/// Zhang 2000, §3.1 and Appendix C.
fn extrinsics(k: &Matrix3<f64>, h: &Homography) -> Result<Pose, CalibrationError> {
    let ki = k
        .try_inverse()
        .ok_or_else(|| CalibrationError::Degenerate("singular K".into()))?;
    let m = ki * h.0;
    let (c0, c1, c2) = (
        m.column(0).into_owned(),
        m.column(1).into_owned(),
        m.column(2).into_owned(),
    );
    let mut lambda = 1.0 / c0.norm();
    if c2.z * lambda < 0.0 {
        lambda = -lambda;
    }
    let (r1, r2, t) = (c0 * lambda, c1 * lambda, c2 * lambda);
    let r3 = r1.cross(&r2);
    let q = Matrix3::from_columns(&[r1, r2, r3]);
    let svd = q.svd(true, true);
    let (Some(u), Some(vt)) = (svd.u, svd.v_t) else {
        return Err(CalibrationError::Degenerate("rotation SVD".into()));
    };
    let mut r = u * vt;
    if r.determinant() < 0.0 {
        r = -r;
    }
    Ok(Pose {
        rotation: Rotation3::from_matrix_unchecked(r),
        translation: t,
    })
}

/// The stacked residuals (px) of all views, or the first view with a corner that cannot be
/// projected.
fn residuals(
    board: &Board,
    views: &[Vec<[f64; 2]>],
    cam: &Camera,
    poses: &[Pose],
) -> Result<Vec<f64>, CalibrationError> {
    let obj = board.corners();
    let mut r = Vec::with_capacity(2 * obj.len() * views.len());
    for (view, (c, pose)) in views.iter().zip(poses).enumerate() {
        for (p, m) in obj.iter().zip(c) {
            let uv = cam
                .project(pose, p)
                .map_err(|source| CalibrationError::Projection { view, source })?;
            r.push(uv[0] - m[0]);
            r.push(uv[1] - m[1]);
        }
    }
    Ok(r)
}

/// Joint refinement of the camera and all poses by Levenberg–Marquardt with Marquardt's
/// diagonal scaling on the normal equations, the poses updated on SO(3) × R³.
/// Levenberg 1944, Marquardt 1963; the bundle over one camera as in Zhang 2000, §3.3.
fn refine(
    board: &Board,
    views: &[Vec<[f64; 2]>],
    mut cam: Camera,
    mut poses: Vec<Pose>,
) -> Result<Calibration, CalibrationError> {
    let obj = board.corners();
    let nc = FREE.len();
    let n = nc + 6 * poses.len();
    let mut cost = sum_sq(&residuals(board, views, &cam, &poses)?);
    let mut lambda = 1e-3;
    let mut iterations = 0;
    let mut jtj = DMatrix::<f64>::zeros(n, n);
    for _ in 0..200 {
        iterations += 1;
        // Normal equations JᵀJ δ = −Jᵀr, assembled point by point.
        jtj.fill(0.0);
        let mut jtr = DVector::<f64>::zeros(n);
        for (view, (c, pose)) in views.iter().zip(&poses).enumerate() {
            let base = nc + 6 * view;
            for (p, m) in obj.iter().zip(c) {
                let pr = cam
                    .project_with_jacobians(pose, p)
                    .map_err(|source| CalibrationError::Projection { view, source })?;
                for (row, mv) in m.iter().enumerate() {
                    let res = pr.pixel[row] - mv;
                    let mut idx = [0usize; 14];
                    let mut val = [0.0f64; 14];
                    for (k, &f) in FREE.iter().enumerate() {
                        idx[k] = k;
                        val[k] = pr.d_camera[(row, f)];
                    }
                    for k in 0..6 {
                        idx[nc + k] = base + k;
                        val[nc + k] = pr.d_pose[(row, k)];
                    }
                    for a in 0..14 {
                        jtr[idx[a]] += val[a] * res;
                        for b in 0..14 {
                            jtj[(idx[a], idx[b])] += val[a] * val[b];
                        }
                    }
                }
            }
        }
        let mut improved = false;
        let mut small_step = false;
        for _ in 0..20 {
            let mut a = jtj.clone();
            for d in 0..n {
                a[(d, d)] += lambda * jtj[(d, d)].max(1e-12);
            }
            let Some(ch) = a.cholesky() else {
                lambda *= 10.0;
                continue;
            };
            let delta = ch.solve(&(-&jtr));
            let (tc, tp) = apply_step(&cam, &poses, &delta);
            let trial = residuals(board, views, &tc, &tp).map(|r| sum_sq(&r));
            match trial {
                Ok(c) if c.is_finite() && c < cost => {
                    small_step = (cost - c) <= 1e-12 * cost || delta.norm() < 1e-12;
                    (cam, poses, cost) = (tc, tp, c);
                    lambda = (lambda / 3.0).max(1e-12);
                    improved = true;
                    break;
                }
                // A worse step, or one that puts a corner behind the camera: damp more.
                _ => lambda *= 4.0,
            }
        }
        if !improved || small_step {
            break;
        }
    }
    let r = residuals(board, views, &cam, &poses)?;
    let per = 2 * obj.len();
    let view_rms_px = r.chunks(per).map(|c| (sum_sq(c) / obj.len() as f64).sqrt()).collect();
    let n_points = (r.len() / 2) as f64;
    let rms_px = (sum_sq(&r) / n_points).sqrt();
    let dof = r.len().saturating_sub(n).max(1) as f64;
    let s2 = sum_sq(&r) / dof;
    let mut std_dev = [f64::NAN; 8];
    if let Some(inv) = jtj.clone().cholesky().map(|c| c.inverse()) {
        for (k, s) in std_dev.iter_mut().enumerate() {
            *s = (s2 * inv[(k, k)]).sqrt();
        }
    }
    Ok(Calibration {
        camera: cam,
        poses,
        view_rms_px,
        rms_px,
        std_dev,
        iterations,
    })
}

/// The camera and poses moved by a step of the free parameters.
fn apply_step(cam: &Camera, poses: &[Pose], delta: &DVector<f64>) -> (Camera, Vec<Pose>) {
    let mut p: [f64; N_CAMERA_PARAMS] = cam.params();
    for (k, &f) in FREE.iter().enumerate() {
        p[f] += delta[k];
    }
    let c = Camera::from_params(cam.width_px, cam.height_px, &p);
    let nc = FREE.len();
    let poses = poses
        .iter()
        .enumerate()
        .map(|(v, pose)| {
            let d: [f64; 6] = std::array::from_fn(|k| delta[nc + 6 * v + k]);
            pose.retract(&d)
        })
        .collect();
    (c, poses)
}

fn sum_sq(r: &[f64]) -> f64 {
    r.iter().map(|x| x * x).sum()
}

/// The rotation vector of a pose's rotation as a plain vector (for reports).
pub fn rotation_vector(p: &Pose) -> Vector3<f64> {
    p.rotation.scaled_axis()
}

#[cfg(test)]
mod tests;
