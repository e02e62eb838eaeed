//! Kinematics from markers, thesis §5.2: the kinematic part of the jumping-robot factor graph
//! with the camera's pose and calibration as variables, a marker-location variable per marker
//! and frame tied to its link's pose, a projection factor per tracked marker, the robot's
//! kinematic chain and ground contacts, and smoothness between frames. It corrects for
//! out-of-plane camera placement and lens distortion, which the thesis' earlier planar
//! reading of the video ([`CameraModel::Planar`]) cannot.
//!
//! The world frame is the robot's: the feet stand on their model anchors (z = 0) while in
//! contact, so positions come out in the frame `pamkit simulate` uses.

pub mod marker_on_link;
pub mod planar_root;
pub mod projection;
pub mod smoothness;

mod graph;
mod solve;
mod table;
#[cfg(test)]
mod tests;

pub use solve::estimate;
pub use table::{
    KinematicsErrors, differences, errors_against, jump_height_m, kinematics_columns, kinematics_csv, kinematics_json,
    standing_height_m,
};

use crate::camera::{Camera, Pose};
use crate::track::MarkerSpec;
use pamkit::compare::TimeSeries;
use pamkit::multibody::{Configuration, Model};
use pamkit::plan::graph::SolveReport;

/// A marker fixed to a robot link.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotMarker {
    /// Its name (tracks.csv column prefix).
    pub name: String,
    /// The link's index in the model.
    pub link: usize,
    /// Its centre in the link's frame (m).
    pub point_m: [f64; 3],
}

/// The markers of a `markers.toml` on `model`'s links; the error names the marker, the link
/// and what is missing.
pub fn robot_markers(model: &Model, specs: &[MarkerSpec]) -> Result<Vec<RobotMarker>, String> {
    specs
        .iter()
        .map(|s| {
            let link = model.link_index(&s.link).ok_or_else(|| {
                let names: Vec<&str> = model.links.iter().map(|l| l.name.as_str()).collect();
                format!(
                    "marker {:?}: link {:?} is not a link of the robot (it has {})",
                    s.name,
                    s.link,
                    names.join(", ")
                )
            })?;
            let point_m = s.point_m.ok_or_else(|| {
                format!(
                    "marker {:?}: no point_m: expected point_m = [x, y, z], its centre in the frame of link {:?} (m)",
                    s.name, s.link
                )
            })?;
            Ok(RobotMarker {
                name: s.name.clone(),
                link,
                point_m,
            })
        })
        .collect()
}

/// Tracked pixels: per frame its time and per marker its pixel, `None` where it was dropped.
#[derive(Debug, Clone, PartialEq)]
pub struct Tracks {
    /// Frame times (s), strictly increasing.
    pub time_s: Vec<f64>,
    /// `pixels_px[frame][marker]`, (u, v) in px.
    pub pixels_px: Vec<Vec<Option<[f64; 2]>>>,
}

impl Tracks {
    /// The tracks of `markers` in a `tracks.csv` (`time_s`, `{name}_u_px`, `{name}_v_px`; an
    /// empty cell is a dropped marker). Errors name the file, the line and the column.
    pub fn parse(text: &str, source_name: &str, markers: &[RobotMarker]) -> Result<Tracks, String> {
        let series = TimeSeries::parse(text, source_name).map_err(|e| e.to_string())?;
        let mut cols = Vec::with_capacity(markers.len());
        for m in markers {
            let get = |axis: &str| {
                let name = format!("{}_{axis}_px", m.name);
                series.column(&name).ok_or_else(|| {
                    format!(
                        "{source_name}: no column {name:?}: expected the pixel {axis} of marker {:?} (px), as `pamkit video track` writes",
                        m.name
                    )
                })
            };
            cols.push((get("u")?, get("v")?));
        }
        let pixels_px = (0..series.time.len())
            .map(|k| {
                cols.iter()
                    .map(|(u, v)| {
                        let (u, v) = (u.values[k], v.values[k]);
                        (u.is_finite() && v.is_finite()).then_some([u, v])
                    })
                    .collect()
            })
            .collect();
        Ok(Tracks {
            time_s: series.time,
            pixels_px,
        })
    }
}

/// How the video is read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CameraModel {
    /// The thesis' graph: camera pose and calibration estimated, distortion modelled.
    Projection,
    /// The planar assumption: the camera exactly at its nominal placement, no distortion, so
    /// a pixel maps linearly onto the robot's plane.
    Planar,
}

impl CameraModel {
    /// Its name in reports.
    pub fn name(self) -> &'static str {
        match self {
            CameraModel::Projection => "projection",
            CameraModel::Planar => "planar",
        }
    }
}

/// The noise models and thresholds of the graph (SI; px for pixels).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// How the camera is modelled.
    pub camera_model: CameraModel,
    /// σ of a tracked marker's pixel (px).
    pub pixel_sigma_px: f64,
    /// σ of a marker's placement on its link about its `point_m` (m).
    pub marker_sigma_m: f64,
    /// σ of the camera's position about its placement (m).
    pub camera_position_sigma_m: f64,
    /// σ of the camera's orientation about its placement (rad).
    pub camera_angle_sigma_rad: f64,
    /// σ of fx and fy about the calibration, as a fraction of each.
    pub focal_sigma_fraction: f64,
    /// σ of the principal point about the calibration (px).
    pub principal_sigma_px: f64,
    /// σ of k1 and k2 about the calibration.
    pub radial_sigma: f64,
    /// σ of p1 and p2 about the calibration.
    pub tangential_sigma: f64,
    /// σ of a planar robot's root off its plane (m) …
    pub plane_sigma_m: f64,
    /// … and of its tilt out of the plane (rad).
    pub plane_sigma_rad: f64,
    /// σ of a stance foot's distance from its anchor (m).
    pub pin_sigma_m: f64,
    /// σ of a joint's acceleration in the smoothness prior (rad/s²).
    pub joint_acceleration_sigma: f64,
    /// σ of the root's angular acceleration (rad/s²) …
    pub root_angular_acceleration_sigma: f64,
    /// … and its linear acceleration (m/s²) in the smoothness prior.
    pub root_acceleration_sigma: f64,
    /// A foot has lifted off once it rose this far above its first frame (m).
    pub liftoff_rise_m: f64,
    /// A tracked marker whose reprojection error exceeds this (px) or five times the median,
    /// after robust reweighting, is dropped (projection model only; `f64::INFINITY`: keep
    /// every one).
    pub outlier_px: f64,
    /// Most Levenberg–Marquardt iterations of each whole-video solve.
    pub max_iterations: usize,
}

impl Default for Settings {
    /// The projection model with σ for a 640×480 camera a few metres away and the accelerations
    /// of the built-in jump (joints up to about 400 rad/s², torso up to about 60 m/s²).
    fn default() -> Self {
        Settings {
            camera_model: CameraModel::Projection,
            pixel_sigma_px: 0.5,
            marker_sigma_m: 0.002,
            camera_position_sigma_m: 0.1,
            camera_angle_sigma_rad: 10f64.to_radians(),
            focal_sigma_fraction: 0.005,
            principal_sigma_px: 2.0,
            radial_sigma: 0.02,
            tangential_sigma: 0.002,
            plane_sigma_m: 0.005,
            plane_sigma_rad: 0.01,
            pin_sigma_m: 0.001,
            joint_acceleration_sigma: 2000.0,
            root_angular_acceleration_sigma: 2000.0,
            root_acceleration_sigma: 300.0,
            liftoff_rise_m: 0.003,
            outlier_px: 3.0,
            max_iterations: 100,
        }
    }
}

/// One frame's estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameEstimate {
    /// Its time (s).
    pub time_s: f64,
    /// The robot's configuration.
    pub config: Configuration,
    /// Whether each contact was pinned to the ground in this frame.
    pub stance: Vec<bool>,
    /// Markers with a projection factor in this frame.
    pub markers_seen: usize,
}

/// The kinematics read from a video.
#[derive(Debug, Clone)]
pub struct Kinematics {
    /// How the camera was modelled.
    pub camera_model: CameraModel,
    /// Per frame.
    pub frames: Vec<FrameEstimate>,
    /// The estimated camera (calibration refined within its priors).
    pub camera: Camera,
    /// The estimated world-to-camera pose.
    pub pose: Pose,
    /// Each marker's estimated centre on its link (m).
    pub marker_points_m: Vec<[f64; 3]>,
    /// RMS reprojection error over every tracked marker (px).
    pub reprojection_rms_px: f64,
    /// Per marker, its RMS reprojection error (px; NaN when never tracked).
    pub marker_rms_px: Vec<f64>,
    /// Per contact, the first frame it was off the ground (`None`: it never lifted).
    pub liftoff_frame: Vec<Option<usize>>,
    /// The whole-video solve.
    pub report: SolveReport,
    /// Variables and factors of the whole-video graph.
    pub size: (usize, usize),
    /// Whole-video solves run (the stance frames are settled between them).
    pub passes: usize,
    /// Tracked markers dropped as outliers: (frame, marker, reprojection error px) at the
    /// solve before the last.
    pub rejected: Vec<(usize, usize, f64)>,
}

/// Why kinematics cannot be estimated.
#[derive(Debug, thiserror::Error)]
pub enum KinematicsError {
    /// An input is unusable; the message names it.
    #[error("{0}")]
    Input(String),
    /// The graph could not be built or solved.
    #[error("factor graph: {0}")]
    Graph(#[from] pamkit::plan::graph::GraphError),
}
