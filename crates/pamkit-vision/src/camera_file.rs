//! Camera files: pamkit's camera TOML (written and read), OpenCV's `cv::FileStorage` YAML
//! and JSON calibration files (read, and written for OpenCV to read).
//!
//! The TOML, all in pixels except the dimensionless distortion:
//!
//! ```toml
//! [image]
//! width_px = 640
//! height_px = 480
//!
//! [intrinsics]
//! fx_px = 600.0
//! fy_px = 596.0
//! skew_px = 0.0
//! cx_px = 323.5
//! cy_px = 236.8
//!
//! [distortion]   # OpenCV / Cal3DS2 on normalized coordinates
//! k1 = -0.22
//! k2 = 0.07
//! p1 = 0.0008
//! p2 = -0.0005
//!
//! [calibration]  # optional: how the camera was calibrated
//! rms_px = 0.051
//! images = 15
//! board = "9x6"
//! square_m = 0.025
//! ```

use crate::camera::{Camera, Distortion, Intrinsics};
use crate::placement::Placement;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

mod opencv;

pub use opencv::{parse_opencv_json, parse_opencv_yaml, to_opencv_yaml};

/// Why a camera file could not be read or written.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}: {message}", path.display())]
pub struct CameraFileError {
    /// The file.
    pub path: PathBuf,
    /// What is wrong, naming the key, the value found and what was expected.
    pub message: String,
}

/// Image size section.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImageSize {
    /// Width (px).
    pub width_px: u32,
    /// Height (px).
    pub height_px: u32,
}

/// How the camera was calibrated (informative).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrationInfo {
    /// Overall RMS reprojection error (px).
    pub rms_px: f64,
    /// Images used.
    pub images: usize,
    /// Board inner corners, "COLSxROWS".
    pub board: String,
    /// Square side (m).
    pub square_m: f64,
}

/// The camera TOML.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraFile {
    /// Image size.
    pub image: ImageSize,
    /// Focal lengths, skew, principal point (px).
    pub intrinsics: Intrinsics,
    /// Distortion coefficients.
    pub distortion: Distortion,
    /// How it was calibrated, if known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub calibration: Option<CalibrationInfo>,
    /// Where the camera stood in the robot's world frame, if known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub placement: Option<Placement>,
}

impl CameraFile {
    /// The file of a camera.
    pub fn new(camera: &Camera, calibration: Option<CalibrationInfo>) -> CameraFile {
        CameraFile {
            image: ImageSize {
                width_px: camera.width_px,
                height_px: camera.height_px,
            },
            intrinsics: camera.intrinsics,
            distortion: camera.distortion,
            calibration,
            placement: None,
        }
    }

    /// The camera it describes.
    pub fn camera(&self) -> Camera {
        Camera {
            width_px: self.image.width_px,
            height_px: self.image.height_px,
            intrinsics: self.intrinsics,
            distortion: self.distortion,
        }
    }

    /// The TOML text, with a header naming the model and units.
    pub fn to_toml(&self) -> Result<String, String> {
        let body = toml::to_string(self).map_err(|e| e.to_string())?;
        Ok(format!(
            "# pamkit camera: pinhole with OpenCV / Cal3DS2 distortion (k1 k2 p1 p2, on normalized\n# image coordinates); pixel quantities in px, lengths in m.\n{body}"
        ))
    }
}

/// Check a camera's values: positive focal lengths and image size, everything finite.
pub fn validate(camera: &Camera) -> Result<(), String> {
    let i = &camera.intrinsics;
    let d = &camera.distortion;
    for (key, v) in [("fx_px", i.fx_px), ("fy_px", i.fy_px)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(format!("{key} = {v}: expected a positive focal length in px"));
        }
    }
    for (key, v) in [
        ("skew_px", i.skew_px),
        ("cx_px", i.cx_px),
        ("cy_px", i.cy_px),
        ("k1", d.k1),
        ("k2", d.k2),
        ("p1", d.p1),
        ("p2", d.p2),
    ] {
        if !v.is_finite() {
            return Err(format!("{key} = {v}: expected a finite number"));
        }
    }
    if camera.width_px == 0 || camera.height_px == 0 {
        return Err(format!(
            "image size {}x{}: expected a positive width and height in px",
            camera.width_px, camera.height_px
        ));
    }
    Ok(())
}

/// Parse a camera TOML text.
pub fn parse_camera_toml(text: &str) -> Result<CameraFile, String> {
    let f: CameraFile = toml::from_str(text).map_err(|e| e.to_string())?;
    validate(&f.camera())?;
    if let Some(p) = &f.placement {
        p.pose()?;
    }
    Ok(f)
}

/// Read a camera and its placement, if the file has one (only pamkit's TOML can).
pub fn read_camera_and_placement(path: &Path) -> Result<(Camera, Option<Placement>), CameraFileError> {
    let is_toml = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("toml"));
    if !is_toml {
        return read_camera(path).map(|c| (c, None));
    }
    let text = std::fs::read_to_string(path).map_err(|e| CameraFileError {
        path: path.to_path_buf(),
        message: format!("cannot read: {e}"),
    })?;
    let f = parse_camera_toml(&text).map_err(|message| CameraFileError {
        path: path.to_path_buf(),
        message,
    })?;
    Ok((f.camera(), f.placement))
}

/// Read a camera from a file: pamkit's TOML (`.toml`), or an OpenCV calibration file
/// (`.yml`/`.yaml` in `cv::FileStorage` YAML, `.json` in its JSON).
pub fn read_camera(path: &Path) -> Result<Camera, CameraFileError> {
    let err = |message: String| CameraFileError {
        path: path.to_path_buf(),
        message,
    };
    let text = std::fs::read_to_string(path).map_err(|e| err(format!("cannot read: {e}")))?;
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("toml") => parse_camera_toml(&text).map(|f| f.camera()),
        Some("yml" | "yaml") => parse_opencv_yaml(&text),
        Some("json") => parse_opencv_json(&text),
        _ => Err(format!(
            "unknown camera file type {:?}: expected .toml, .yml, .yaml or .json",
            ext.unwrap_or_default()
        )),
    }
    .map_err(err)
}

/// Write `text` to `path` through a temporary file beside it, renamed into place, so a
/// reader never sees half a file.
pub fn write_atomic(path: &Path, text: &str) -> Result<(), CameraFileError> {
    let err = |message: String| CameraFileError {
        path: path.to_path_buf(),
        message,
    };
    let name = path.file_name().ok_or_else(|| err("not a file name".into()))?;
    let tmp = path.with_file_name(format!(".{}.tmp-{}", name.to_string_lossy(), std::process::id()));
    std::fs::write(&tmp, text).map_err(|e| err(format!("cannot write {}: {e}", tmp.display())))?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        err(format!("cannot rename {} into place: {e}", tmp.display()))
    })
}

/// Write a camera TOML (atomically).
pub fn write_camera_toml(path: &Path, file: &CameraFile) -> Result<(), CameraFileError> {
    let text = file.to_toml().map_err(|message| CameraFileError {
        path: path.to_path_buf(),
        message,
    })?;
    write_atomic(path, &text)
}

#[cfg(test)]
mod tests;
