//! Synthetic checkerboard images: a board seen through a camera with lens distortion,
//! anti-aliased by supersampling, with optional Gaussian blur and noise, and the true pixel of
//! every inner corner. The test bench of the detector and the calibration.

use super::{Board, Surface};
use crate::camera::{Camera, Distortion, Intrinsics, Pose};
use crate::filter::Plane;
use image::GrayImage;
use nalgebra::{Rotation3, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

/// How the images are rendered.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderOptions {
    /// Sub-samples per pixel along each axis (anti-aliasing; 1 = none).
    pub supersample: usize,
    /// Standard deviation of the Gaussian blur (px; 0 = none), before the noise.
    pub blur_sigma_px: f64,
    /// Standard deviation of the additive Gaussian noise (grey levels of 255; 0 = none).
    pub noise_sigma: f64,
    /// Grey level of the black squares.
    pub black: f64,
    /// Grey level of the white squares and the margin.
    pub white: f64,
    /// Grey level of the background beyond the paper.
    pub background: f64,
    /// Width of the white margin around the squares (in squares).
    pub margin_squares: f64,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            supersample: 4,
            blur_sigma_px: 0.6,
            noise_sigma: 1.0,
            black: 30.0,
            white: 225.0,
            background: 100.0,
            margin_squares: 0.7,
        }
    }
}

/// One synthetic view.
#[derive(Debug, Clone)]
pub struct SynthView {
    /// The rendered image.
    pub image: GrayImage,
    /// The board's pose in the camera (board frame → camera frame).
    pub pose: Pose,
    /// The true pixel of every inner corner, in board order.
    pub corners_px: Vec<[f64; 2]>,
}

/// Why a view cannot be rendered.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SynthError {
    /// An inner corner does not project into the image (with a margin of `margin_px`).
    #[error("inner corner {corner} is not inside the image with a {margin_px} px margin")]
    CornerOutside {
        /// The corner's number.
        corner: usize,
        /// The margin required (px).
        margin_px: f64,
    },
    /// The supersampling factor is 0.
    #[error("supersampling must be at least 1")]
    Supersample,
}

/// The camera the synthetic sets use: 640 × 480 px, fx 600 px, fy 596 px, principal point
/// off-centre, barrel distortion (k1 −0.22, k2 0.07) and small tangential terms.
pub fn reference_camera() -> Camera {
    Camera {
        width_px: 640,
        height_px: 480,
        intrinsics: Intrinsics {
            fx_px: 600.0,
            fy_px: 596.0,
            skew_px: 0.0,
            cx_px: 323.5,
            cy_px: 236.8,
        },
        distortion: Distortion {
            k1: -0.22,
            k2: 0.07,
            p1: 8e-4,
            p2: -5e-4,
        },
    }
}

/// `n` board poses that fill much of the image from varied angles (tilts up to about 35°),
/// each with every corner at least 25 px inside the image. Deterministic in `seed`.
pub fn view_poses(camera: &Camera, board: &Board, n: usize, seed: u64) -> Vec<Pose> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let centre = Vector3::new(
        (board.cols - 1) as f64 * board.square_m / 2.0,
        (board.rows - 1) as f64 * board.square_m / 2.0,
        0.0,
    );
    // Distance at which the board's width spans about 70 % of the image.
    let width_m = (board.cols + 1) as f64 * board.square_m;
    let d0 = camera.intrinsics.fx_px * width_m / (0.7 * camera.width_px as f64);
    let mut poses = Vec::with_capacity(n);
    for k in 0..n {
        // Tilt directions go round the circle so every view is tilted a different way.
        let phi = 2.0 * std::f64::consts::PI * k as f64 / n.max(1) as f64 + rng.random::<f64>() * 0.5;
        let tilt = (15.0 + 20.0 * rng.random::<f64>()).to_radians();
        let roll = (rng.random::<f64>() - 0.5) * 0.6;
        let r = Rotation3::new(Vector3::new(tilt * phi.cos(), tilt * phi.sin(), roll));
        let mut dist = d0 * (0.95 + 0.25 * rng.random::<f64>());
        let off = [(rng.random::<f64>() - 0.5) * 0.15, (rng.random::<f64>() - 0.5) * 0.12];
        for _ in 0..40 {
            let t = Vector3::new(off[0] * dist, off[1] * dist, dist) - r * centre;
            let pose = Pose {
                rotation: r,
                translation: t,
            };
            if corners_inside(camera, board, &pose, 25.0).is_ok() {
                poses.push(pose);
                break;
            }
            dist *= 1.05;
        }
    }
    poses
}

/// The true corner pixels of `board` at `pose`, or the first corner outside the image.
pub fn corners_inside(
    camera: &Camera,
    board: &Board,
    pose: &Pose,
    margin_px: f64,
) -> Result<Vec<[f64; 2]>, SynthError> {
    let (w, h) = (camera.width_px as f64, camera.height_px as f64);
    board
        .corners()
        .iter()
        .enumerate()
        .map(|(k, p)| match camera.project(pose, p) {
            Ok([u, v]) if u >= margin_px && v >= margin_px && u <= w - 1.0 - margin_px && v <= h - 1.0 - margin_px => {
                Ok([u, v])
            }
            _ => Err(SynthError::CornerOutside { corner: k, margin_px }),
        })
        .collect()
}

/// Render `board` at `pose` through `camera`: each pixel averages `supersample²` rays, the
/// pixel centre's unprojected through the distortion (Newton), all intersected with the board
/// plane; then
/// blur and noise (seeded). Ray casting through the OpenCV calib3d camera model.
pub fn render(
    camera: &Camera,
    board: &Board,
    pose: &Pose,
    opts: &RenderOptions,
    seed: u64,
) -> Result<SynthView, SynthError> {
    if opts.supersample == 0 {
        return Err(SynthError::Supersample);
    }
    let corners_px = corners_inside(camera, board, pose, 5.0)?;
    let (w, h) = (camera.width_px as usize, camera.height_px as usize);
    let rt = pose.rotation.inverse();
    let centre_w = -(rt * pose.translation);
    let n = opts.supersample;
    let mut plane = Plane {
        width: w,
        height: h,
        data: vec![0.0f32; w * h],
    };
    plane.data.par_chunks_mut(w.max(1)).enumerate().for_each(|(y, row)| {
        for (x, px) in row.iter_mut().enumerate() {
            // The ray through the pixel centre, linearized across the pixel (the distortion
            // bends it by well under 1e-4 px within half a pixel).
            let Ok(([x0, y0], j)) = camera.unproject_with_jacobian(x as f64, y as f64) else {
                *px = opts.background as f32;
                continue;
            };
            let mut acc = 0.0;
            for sy in 0..n {
                for sx in 0..n {
                    let du = (sx as f64 + 0.5) / n as f64 - 0.5;
                    let dv = (sy as f64 + 0.5) / n as f64 - 0.5;
                    let xn = x0 + j[(0, 0)] * du + j[(0, 1)] * dv;
                    let yn = y0 + j[(1, 0)] * du + j[(1, 1)] * dv;
                    acc += shade(board, &rt, &centre_w, xn, yn, opts);
                }
            }
            *px = (acc / (n * n) as f64) as f32;
        }
    });
    let plane = plane.blurred(opts.blur_sigma_px);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut bytes = Vec::with_capacity(w * h);
    for v in &plane.data {
        let noise = if opts.noise_sigma > 0.0 {
            opts.noise_sigma * gaussian(&mut rng)
        } else {
            0.0
        };
        bytes.push((f64::from(*v) + noise).round().clamp(0.0, 255.0) as u8);
    }
    let image = GrayImage::from_raw(camera.width_px, camera.height_px, bytes).ok_or(SynthError::Supersample)?;
    Ok(SynthView {
        image,
        pose: *pose,
        corners_px,
    })
}

/// Render one view per pose, in parallel; view `k` takes noise seed `seed + k`.
pub fn render_set(
    camera: &Camera,
    board: &Board,
    poses: &[Pose],
    opts: &RenderOptions,
    seed: u64,
) -> Result<Vec<SynthView>, SynthError> {
    poses
        .iter()
        .enumerate()
        .map(|(k, p)| render(camera, board, p, opts, seed.wrapping_add(k as u64)))
        .collect()
}

/// The grey level seen along the ray with normalized image coordinates (x, y): the board
/// plane z = 0 hit by the ray from the camera centre. Ray–plane intersection.
fn shade(board: &Board, rt: &Rotation3<f64>, centre_w: &Vector3<f64>, x: f64, y: f64, o: &RenderOptions) -> f64 {
    let dir = rt * Vector3::new(x, y, 1.0);
    if dir.z.abs() < 1e-12 {
        return o.background;
    }
    let s = -centre_w.z / dir.z;
    if s <= 0.0 {
        return o.background;
    }
    let p = centre_w + dir * s;
    match board.surface_at(p.x, p.y, o.margin_squares) {
        Surface::Black => o.black,
        Surface::White => o.white,
        Surface::Off => o.background,
    }
}

/// A standard normal deviate. Box–Muller transform (Box & Muller 1958).
pub(crate) fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = rng.random::<f64>().max(1e-300);
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}
