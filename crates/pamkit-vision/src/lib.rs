//! Camera calibration and marker tracking for pamkit: the Cal3DS2 / OpenCV pinhole camera with
//! lens distortion and its analytic Jacobians, synthetic checkerboard images, checkerboard
//! corner detection, Zhang's calibration refined by Levenberg–Marquardt, camera files (pamkit's
//! TOML, and OpenCV's YAML and JSON calibration files), frames from a folder or a video (through
//! ffmpeg), HSV marker tracking, and synthetic marker video.
//!
//! Units: metres for every length in the world, pixels for everything in the image.

#![forbid(unsafe_code)]
#![deny(missing_docs)]
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

pub mod calibrate;
pub mod camera;
pub mod camera_file;
pub mod checkerboard;
pub mod filter;
pub mod frames;
pub mod homography;
pub mod kinematics;
pub mod placement;
pub mod synth_jump;
pub mod synth_pipeline;
pub mod synth_video;
pub mod track;

/// The `image` crate, for reading and writing the images this crate works on.
pub use image;

pub use camera::{Camera, Distortion, Intrinsics, Pose, Projection, ProjectionError};
