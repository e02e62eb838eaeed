//! Finite-difference checks of every projection Jacobian, the behind-camera error and the
//! inverse of the distortion.

use super::*;
use approx::assert_relative_eq;

fn camera() -> Camera {
    Camera::from_params(640, 480, &[610.0, 604.0, 0.7, 318.0, 243.0, -0.28, 0.11, 1.2e-3, -8e-4])
}

fn pose() -> Pose {
    Pose::from_rotation_vector([0.12, -0.21, 0.31], [0.04, -0.03, 0.55])
}

fn points() -> Vec<Vector3<f64>> {
    vec![
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(0.11, 0.07, 0.02),
        Vector3::new(-0.15, 0.12, -0.05),
        Vector3::new(0.2, -0.14, 0.1),
    ]
}

/// Central difference of the projection along one direction, `f(+h)` and `f(-h)` given.
fn central(plus: [f64; 2], minus: [f64; 2], h: f64) -> [f64; 2] {
    [(plus[0] - minus[0]) / (2.0 * h), (plus[1] - minus[1]) / (2.0 * h)]
}

fn check(analytic: [f64; 2], numeric: [f64; 2], what: &str) {
    for r in 0..2 {
        let tol = 1e-5 * (1.0 + numeric[r].abs());
        assert!(
            (analytic[r] - numeric[r]).abs() < tol,
            "{what} row {r}: analytic {} vs numeric {}",
            analytic[r],
            numeric[r]
        );
    }
}

#[test]
fn camera_jacobian_matches_finite_differences_including_distortion() {
    let (cam, pose) = (camera(), pose());
    for p in points() {
        let j = cam.project_with_jacobians(&pose, &p).unwrap();
        let base = cam.params();
        for k in 0..N_CAMERA_PARAMS {
            let h = 1e-6 * base[k].abs().max(1e-3);
            let (mut a, mut b) = (base, base);
            a[k] += h;
            b[k] -= h;
            let fa = Camera::from_params(640, 480, &a).project(&pose, &p).unwrap();
            let fb = Camera::from_params(640, 480, &b).project(&pose, &p).unwrap();
            check(
                [j.d_camera[(0, k)], j.d_camera[(1, k)]],
                central(fa, fb, h),
                &format!("camera param {k}"),
            );
        }
    }
}

#[test]
fn pose_jacobian_matches_finite_differences() {
    let (cam, pose) = (camera(), pose());
    for p in points() {
        let j = cam.project_with_jacobians(&pose, &p).unwrap();
        for k in 0..6 {
            let h = 1e-6;
            let mut d = [0.0; 6];
            d[k] = h;
            let fa = cam.project(&pose.retract(&d), &p).unwrap();
            d[k] = -h;
            let fb = cam.project(&pose.retract(&d), &p).unwrap();
            check(
                [j.d_pose[(0, k)], j.d_pose[(1, k)]],
                central(fa, fb, h),
                &format!("pose dof {k}"),
            );
        }
    }
}

#[test]
fn point_jacobian_matches_finite_differences() {
    let (cam, pose) = (camera(), pose());
    for p in points() {
        let j = cam.project_with_jacobians(&pose, &p).unwrap();
        for k in 0..3 {
            let h = 1e-7;
            let (mut a, mut b) = (p, p);
            a[k] += h;
            b[k] -= h;
            let fa = cam.project(&pose, &a).unwrap();
            let fb = cam.project(&pose, &b).unwrap();
            check(
                [j.d_point[(0, k)], j.d_point[(1, k)]],
                central(fa, fb, h),
                &format!("point coord {k}"),
            );
        }
    }
}

#[test]
fn jacobian_pixel_equals_projection() {
    let (cam, pose) = (camera(), pose());
    for p in points() {
        let a = cam.project(&pose, &p).unwrap();
        let b = cam.project_with_jacobians(&pose, &p).unwrap().pixel;
        assert_eq!(a, b);
    }
}

#[test]
fn point_behind_the_camera_is_a_bounded_typed_error_not_nan() {
    let cam = camera();
    for z in [-1e300, -2.0, -1e-9, 0.0, 1e-9] {
        let p = Vector3::new(0.1, 0.2, z);
        for r in [
            cam.project(&Pose::identity(), &p),
            cam.project_with_jacobians(&Pose::identity(), &p).map(|j| j.pixel),
        ] {
            match r {
                Err(ProjectionError::BehindCamera { depth_m }) => {
                    assert!(depth_m.is_finite() && depth_m.abs() <= 1e12 && depth_m < MIN_DEPTH_M);
                }
                other => panic!("depth {z}: expected BehindCamera, got {other:?}"),
            }
        }
    }
    let nan = Vector3::new(f64::NAN, 0.0, 1.0);
    assert_eq!(cam.project(&Pose::identity(), &nan), Err(ProjectionError::NonFinite));
    let msg = cam
        .project(&Pose::identity(), &Vector3::new(0.0, 0.0, -1.0))
        .unwrap_err()
        .to_string();
    assert!(msg.contains("behind the camera"), "{msg}");
}

#[test]
fn unproject_inverts_project() {
    let cam = camera();
    for p in points() {
        let pc = pose().transform(&p);
        let [u, v] = cam.project_camera_frame(&pc).unwrap();
        let [x, y] = cam.unproject(u, v).unwrap();
        assert_relative_eq!(x, pc.x / pc.z, epsilon = 1e-10);
        assert_relative_eq!(y, pc.y / pc.z, epsilon = 1e-10);
    }
}

#[test]
fn known_projection_without_distortion() {
    let cam = Camera::from_params(640, 480, &[500.0, 500.0, 0.0, 320.0, 240.0, 0.0, 0.0, 0.0, 0.0]);
    let uv = cam.project(&Pose::identity(), &Vector3::new(0.1, -0.05, 1.0)).unwrap();
    assert_relative_eq!(uv[0], 370.0, epsilon = 1e-12);
    assert_relative_eq!(uv[1], 215.0, epsilon = 1e-12);
}
