//! Synthetic marker video: spherical markers moving on caller-given world trajectories, seen
//! through a [`Camera`] (lens distortion included) at a fixed pose, drawn as anti-aliased discs
//! on a flat background with Gaussian blur and noise, with the true pixel centroid of every
//! marker. Independent of the simulator: the caller supplies the trajectories.

use crate::camera::{Camera, Pose};
use crate::filter::Plane;
use image::RgbImage;
use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

/// A marker's world trajectory: time (s) → centre (m).
pub type PathFn = dyn Fn(f64) -> Vector3<f64> + Sync;

/// One marker: its colour and its world trajectory, time (s) → centre (m).
pub struct SynthMarker<'a> {
    /// Its colour (8-bit RGB).
    pub rgb: [u8; 3],
    /// Its centre at a time (s → m, world frame).
    pub path_m: &'a PathFn,
}

/// How the frames are rendered.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VideoOptions {
    /// Capture rate (frames/s): frame `k` is at `k / fps` s.
    pub fps: f64,
    /// Marker radius (m).
    pub radius_m: f64,
    /// Background colour (8-bit RGB).
    pub background_rgb: [u8; 3],
    /// Sub-samples per pixel along each axis (anti-aliasing; 1 = none).
    pub supersample: usize,
    /// Standard deviation of the Gaussian blur (px; 0 = none), before the noise.
    pub blur_sigma_px: f64,
    /// Standard deviation of the additive Gaussian noise per channel (levels of 255; 0 = none).
    pub noise_sigma: f64,
}

impl Default for VideoOptions {
    fn default() -> Self {
        VideoOptions {
            fps: 240.0,
            radius_m: 0.02,
            background_rgb: [90, 90, 90],
            supersample: 4,
            blur_sigma_px: 0.7,
            noise_sigma: 2.0,
        }
    }
}

/// One rendered frame.
#[derive(Debug, Clone)]
pub struct SynthFrame {
    /// The image.
    pub image: RgbImage,
    /// Per marker, the true centroid (px), `None` when its disc is not wholly inside the image
    /// or it is behind the camera.
    pub centroids_px: Vec<Option<[f64; 2]>>,
}

/// Why frames cannot be rendered.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SynthVideoError {
    /// A setting is out of range.
    #[error("{0}")]
    Setting(String),
}

/// A marker's disc in the image.
struct Disc {
    centre_px: [f64; 2],
    radius_px: f64,
    depth_m: f64,
    rgb: [f64; 3],
}

/// Render frame `index` (time `index / fps`): each marker's centre is projected through the
/// camera and drawn as a disc of radius `f·r/depth` px (f the mean focal length), covered
/// share by `supersample²` sub-samples, far markers first; then blur and noise (seeded by
/// `seed`). Pinhole projection of a sphere's centre and apparent radius (Hartley & Zisserman
/// §6.1; the disc is round in the image, so its centre is the exact centroid).
pub fn render_frame(
    camera: &Camera,
    pose: &Pose,
    markers: &[SynthMarker<'_>],
    opts: &VideoOptions,
    index: usize,
    seed: u64,
) -> Result<SynthFrame, SynthVideoError> {
    check(camera, opts)?;
    let t = index as f64 / opts.fps;
    let (w, h) = (camera.width_px as usize, camera.height_px as usize);
    let f = 0.5 * (camera.intrinsics.fx_px + camera.intrinsics.fy_px);
    let mut discs = Vec::new();
    let mut centroids_px = Vec::with_capacity(markers.len());
    for m in markers {
        let p = (m.path_m)(t);
        let depth = pose.transform(&p).z;
        let seen = camera.project(pose, &p).ok().filter(|_| depth > 0.0);
        let Some(c) = seen else {
            centroids_px.push(None);
            continue;
        };
        let r = f * opts.radius_m / depth;
        let inside = c[0] - r >= 1.0 && c[1] - r >= 1.0 && c[0] + r <= w as f64 - 2.0 && c[1] + r <= h as f64 - 2.0;
        centroids_px.push(inside.then_some(c));
        discs.push(Disc {
            centre_px: c,
            radius_px: r,
            depth_m: depth,
            rgb: m.rgb.map(f64::from),
        });
    }
    discs.sort_by(|a, b| b.depth_m.total_cmp(&a.depth_m));
    let bg = opts.background_rgb.map(f32::from);
    let mut planes: Vec<Plane> = (0..3)
        .map(|c| Plane {
            width: w,
            height: h,
            data: vec![bg[c]; w * h],
        })
        .collect();
    let n = opts.supersample;
    for d in &discs {
        let x0 = (d.centre_px[0] - d.radius_px - 1.0).floor().max(0.0) as usize;
        let y0 = (d.centre_px[1] - d.radius_px - 1.0).floor().max(0.0) as usize;
        let x1 = ((d.centre_px[0] + d.radius_px + 1.0).ceil().max(0.0) as usize).min(w.saturating_sub(1));
        let y1 = ((d.centre_px[1] + d.radius_px + 1.0).ceil().max(0.0) as usize).min(h.saturating_sub(1));
        let r2 = d.radius_px * d.radius_px;
        for y in y0..=y1 {
            for x in x0..=x1 {
                let mut inside = 0usize;
                for sy in 0..n {
                    for sx in 0..n {
                        let du = x as f64 + (sx as f64 + 0.5) / n as f64 - 0.5 - d.centre_px[0];
                        let dv = y as f64 + (sy as f64 + 0.5) / n as f64 - 0.5 - d.centre_px[1];
                        if du * du + dv * dv <= r2 {
                            inside += 1;
                        }
                    }
                }
                if inside == 0 {
                    continue;
                }
                let a = inside as f64 / (n * n) as f64;
                for (c, pl) in planes.iter_mut().enumerate() {
                    let v = &mut pl.data[y * w + x];
                    *v = (a * d.rgb[c] + (1.0 - a) * f64::from(*v)) as f32;
                }
            }
        }
    }
    let planes: Vec<Plane> = planes.iter().map(|p| p.blurred(opts.blur_sigma_px)).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut bytes = Vec::with_capacity(w * h * 3);
    for i in 0..w * h {
        for pl in &planes {
            let noise = if opts.noise_sigma > 0.0 {
                opts.noise_sigma * gaussian(&mut rng)
            } else {
                0.0
            };
            bytes.push((f64::from(pl.data[i]) + noise).round().clamp(0.0, 255.0) as u8);
        }
    }
    let image = RgbImage::from_raw(camera.width_px, camera.height_px, bytes)
        .ok_or_else(|| SynthVideoError::Setting("image size overflows".into()))?;
    Ok(SynthFrame { image, centroids_px })
}

/// Render frames `0..n` in parallel; frame `k` takes noise seed `seed + k`.
pub fn render_video(
    camera: &Camera,
    pose: &Pose,
    markers: &[SynthMarker<'_>],
    opts: &VideoOptions,
    n: usize,
    seed: u64,
) -> Result<Vec<SynthFrame>, SynthVideoError> {
    (0..n)
        .into_par_iter()
        .map(|k| render_frame(camera, pose, markers, opts, k, seed.wrapping_add(k as u64)))
        .collect()
}

fn check(camera: &Camera, o: &VideoOptions) -> Result<(), SynthVideoError> {
    let bad = |s: &str| Err(SynthVideoError::Setting(s.to_string()));
    if !(o.fps.is_finite() && o.fps > 0.0) {
        return bad("fps: expected a capture rate above 0 frames/s");
    }
    if !(o.radius_m.is_finite() && o.radius_m > 0.0) {
        return bad("radius_m: expected a marker radius above 0 m");
    }
    if o.supersample == 0 || o.supersample > 16 {
        return bad("supersample: expected 1 to 16 sub-samples per pixel and axis");
    }
    if !(o.blur_sigma_px.is_finite() && (0.0..=10.0).contains(&o.blur_sigma_px)) {
        return bad("blur_sigma_px: expected 0 to 10 px");
    }
    if !(o.noise_sigma.is_finite() && (0.0..=100.0).contains(&o.noise_sigma)) {
        return bad("noise_sigma: expected 0 to 100 levels");
    }
    if camera.width_px == 0 || camera.height_px == 0 || camera.width_px > 1 << 14 || camera.height_px > 1 << 14 {
        return bad("camera: expected an image of 1 to 16384 px each way");
    }
    Ok(())
}

/// A standard normal deviate. Box–Muller transform (Box & Muller 1958).
fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = rng.random::<f64>().max(1e-300);
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

/// The demo scene of `pamkit video synth-markers` and the tests: the synthetic camera of the
/// checkerboard sets ([`crate::checkerboard::synth::reference_camera`], distortion on) 1.5 m in
/// front of the world x–z plane (z up), looking along +y at the origin.
pub fn demo_pose() -> Pose {
    let r = nalgebra::Rotation3::from_matrix_unchecked(nalgebra::Matrix3::new(
        1.0, 0.0, 0.0, //
        0.0, 0.0, -1.0, //
        0.0, 1.0, 0.0,
    ));
    Pose {
        rotation: r,
        translation: Vector3::new(0.0, 0.0, 1.5),
    }
}

/// Demo marker `torso_a` (red): a circle of radius 0.25 m about (0, 0, 0.1) m at 2 rev/s.
pub fn demo_torso_path_m(t_s: f64) -> Vector3<f64> {
    let a = 2.0 * std::f64::consts::TAU * t_s;
    Vector3::new(0.25 * a.cos(), 0.0, 0.1 + 0.25 * a.sin())
}

/// Demo marker `shank_a` (green): a ballistic arc (1 m/s across, 2 m/s up, g = 9.81 m/s²)
/// drifting out of the plane at 0.1 m/s.
pub fn demo_shank_path_m(t_s: f64) -> Vector3<f64> {
    Vector3::new(-0.3 + t_s, 0.1 * t_s, -0.2 + 2.0 * t_s - 0.5 * 9.81 * t_s * t_s)
}

/// Colour of the demo's `torso_a` marker (red, OpenCV hue ≈ 178).
pub const DEMO_RED_RGB: [u8; 3] = [220, 40, 50];
/// Colour of the demo's `shank_a` marker (green, OpenCV hue ≈ 69).
pub const DEMO_GREEN_RGB: [u8; 3] = [40, 200, 90];

/// The `markers.toml` of the demo scene.
pub const DEMO_MARKERS_TOML: &str = r#"# Marker colours in OpenCV HSV units: h 0-180 (from > to wraps through 180), s and v 0-255.
[[marker]]
name = "torso_a"
link = "torso"
h = [170, 10]
s = [100, 255]
v = [80, 255]

[[marker]]
name = "shank_a"
link = "shank_r"
h = [55, 85]
s = [100, 255]
v = [60, 255]
"#;
