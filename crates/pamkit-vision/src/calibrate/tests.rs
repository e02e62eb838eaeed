//! Calibration on synthetic data: exact corners, noisy corners, and the full image pipeline.

use super::*;
use crate::checkerboard::detect::detect;
use crate::checkerboard::synth::{RenderOptions, corners_inside, reference_camera, render_set, view_poses};

fn board() -> Board {
    Board::new(9, 6, 0.025).unwrap()
}

fn check(cal: &Calibration, truth: &Camera, rms_max: f64) {
    let (c, t) = (&cal.camera.intrinsics, &truth.intrinsics);
    let efx = (c.fx_px / t.fx_px - 1.0).abs();
    let efy = (c.fy_px / t.fy_px - 1.0).abs();
    let epp = ((c.cx_px - t.cx_px).powi(2) + (c.cy_px - t.cy_px).powi(2)).sqrt();
    eprintln!(
        "fx {:.3} ({:.4} %), fy {:.3} ({:.4} %), pp error {:.3} px, rms {:.4} px, k1 {:.4} k2 {:.4} p1 {:.2e} p2 {:.2e}, {} iterations",
        c.fx_px,
        100.0 * efx,
        c.fy_px,
        100.0 * efy,
        epp,
        cal.rms_px,
        cal.camera.distortion.k1,
        cal.camera.distortion.k2,
        cal.camera.distortion.p1,
        cal.camera.distortion.p2,
        cal.iterations
    );
    assert!(efx < 0.005 && efy < 0.005, "fx/fy error {efx} {efy}");
    assert!(epp < 2.0, "principal point error {epp}");
    assert!(cal.rms_px < rms_max, "rms {}", cal.rms_px);
    assert!(cal.view_rms_px.iter().all(|r| r.is_finite() && *r < 2.0 * rms_max));
}

#[test]
fn exact_corners_recover_the_camera_exactly() {
    let (cam, b) = (reference_camera(), board());
    let views: Vec<Vec<[f64; 2]>> = view_poses(&cam, &b, 12, 1)
        .iter()
        .map(|p| corners_inside(&cam, &b, p, 0.0).unwrap())
        .collect();
    let cal = calibrate(&b, &views, 640, 480).unwrap();
    check(&cal, &cam, 1e-6);
    let d = cal.camera.distortion;
    assert!((d.k1 - cam.distortion.k1).abs() < 1e-6 && (d.k2 - cam.distortion.k2).abs() < 1e-6);
    assert!((d.p1 - cam.distortion.p1).abs() < 1e-8 && (d.p2 - cam.distortion.p2).abs() < 1e-8);
}

#[test]
fn rendered_board_set_meets_the_acceptance_bounds() {
    let (cam, b) = (reference_camera(), board());
    let poses = view_poses(&cam, &b, 15, 7);
    let views = render_set(&cam, &b, &poses, &RenderOptions::default(), 11).unwrap();
    let corners: Vec<Vec<[f64; 2]>> = views.iter().map(|v| detect(&v.image, &b).unwrap().corners_px).collect();
    let cal = calibrate(&b, &corners, 640, 480).unwrap();
    check(&cal, &cam, 0.2);
}

#[test]
fn too_few_or_parallel_views_are_errors() {
    let (cam, b) = (reference_camera(), board());
    let poses = view_poses(&cam, &b, 3, 1);
    let views: Vec<Vec<[f64; 2]>> = poses
        .iter()
        .map(|p| corners_inside(&cam, &b, p, 0.0).unwrap())
        .collect();
    assert!(matches!(
        calibrate(&b, &views[..2], 640, 480),
        Err(CalibrationError::TooFewViews(2))
    ));
    let mut short = views.clone();
    short[1].pop();
    let e = calibrate(&b, &short, 640, 480).unwrap_err().to_string();
    assert!(e.contains("view 1 has 53 corners"), "{e}");
    // Three fronto-parallel views at different distances: no constraint on the focal length.
    let flat: Vec<Vec<[f64; 2]>> = [0.4, 0.45, 0.5]
        .iter()
        .map(|&z| {
            corners_inside(
                &cam,
                &b,
                &Pose::from_rotation_vector([0.0, 0.0, 0.0], [-0.1, -0.06, z]),
                0.0,
            )
            .unwrap()
        })
        .collect();
    assert!(calibrate(&b, &flat, 640, 480).is_err());
}
