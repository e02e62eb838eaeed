//! A synthetic video of the built-in jumping robot's simulated jump: the standard marker layout
//! (two coloured markers per link), the markers' true world trajectories from the simulator
//! (forward kinematics of each frame's configuration), a camera placement in front of the
//! robot's plane and the same placement turned out of it, and the frames rendered through the
//! reference camera ([`crate::synth_video`]) with the true centroid of every marker. The test
//! bench of marker-based kinematics: every quantity the images encode is known exactly.

use crate::camera::{Camera, Pose};
use crate::placement::Placement;
use crate::synth_video::{PathFn, SynthFrame, SynthMarker, VideoOptions, render_frame};
use crate::track::hsv::HsvWindow;
use nalgebra::Vector3;
use pamkit::model::{Robot, RobotWorkspace};
use pamkit::multibody::{Configuration, Workspace, forward_kinematics};
use pamkit::sim::{EndCondition, PreparedJump, Scenario, SimWorkspace, observe, prepare, simulate};
use pamkit::spatial::Pose as LinkPose;
use rayon::prelude::*;
use std::fmt::Write as _;

/// Half-width of every marker's hue window (OpenCV hue units, 0–180).
pub const HUE_HALF_WIDTH: f64 = 7.0;
/// Saturation window of every marker (OpenCV units, 0–255).
pub const SATURATION_WINDOW: [f64; 2] = [100.0, 255.0];
/// Value window of every marker (OpenCV units, 0–255).
pub const VALUE_WINDOW: [f64; 2] = [80.0, 255.0];
/// Saturation of the markers' paint (0–1).
const PAINT_SATURATION: f64 = 0.85;
/// Value of the markers' paint (0–255).
const PAINT_VALUE: f64 = 230.0;
/// Default tilt of the true camera out of the robot's plane (degrees).
pub const DEFAULT_TILT_DEG: f64 = 5.0;
/// Largest tilt [`true_placement`] accepts (degrees).
pub const MAX_TILT_DEG: f64 = 10.0;
/// Highest capture rate [`simulate_jump`] accepts (frames/s).
pub const MAX_FPS: f64 = 10_000.0;
/// Longest duration [`simulate_jump`] accepts (s).
pub const MAX_DURATION_S: f64 = 2.0;

/// One marker of the layout: a coloured sphere fixed to a link of the built-in robot.
#[derive(Debug, Clone, PartialEq)]
pub struct JumpMarker {
    /// Its name (a CSV column prefix).
    pub name: String,
    /// The link it is fixed to.
    pub link: String,
    /// Its centre in the link's frame (m).
    pub point_m: [f64; 3],
    /// Its paint's hue (OpenCV units, 0–180).
    pub hue: f64,
    /// Its paint (8-bit RGB).
    pub rgb: [u8; 3],
}

impl JumpMarker {
    /// Its HSV window in OpenCV units: hue ± [`HUE_HALF_WIDTH`] (wrapping through 180),
    /// saturation [`SATURATION_WINDOW`], value [`VALUE_WINDOW`].
    pub fn window(&self) -> HsvWindow {
        let lo = (self.hue - HUE_HALF_WIDTH).rem_euclid(180.0);
        let hi = (self.hue + HUE_HALF_WIDTH).rem_euclid(180.0);
        HsvWindow {
            h: [lo, hi],
            s: SATURATION_WINDOW,
            v: VALUE_WINDOW,
        }
    }
}

/// An 8-bit RGB colour of an OpenCV hue (0–180), saturation (0–1) and value (0–255). The
/// hexcone model (Smith 1978), the inverse of [`crate::track::hsv::rgb_to_hsv`].
fn hsv_to_rgb(hue: f64, s: f64, v: f64) -> [u8; 3] {
    let deg = (2.0 * hue).rem_euclid(360.0);
    let c = v * s;
    let x = c * (1.0 - ((deg / 60.0).rem_euclid(2.0) - 1.0).abs());
    let m = v - c;
    let (r, g, b) = match (deg / 60.0) as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    [r, g, b].map(|u| (u + m).round().clamp(0.0, 255.0) as u8)
}

/// The standard marker layout of the built-in robot: two markers on each of its five links,
/// in the link's frame (m) — the torso at (∓0.15, 0, 0) (`_a` on the right, −x, side); the
/// right thigh and shank at (0, 0, −0.15) (`_a`) and (0, 0, −0.40) (`_b`) below their upper
/// joint; the left ones 0.10 m lower, at −0.25 and −0.50, because in flight the legs of the
/// planar model cross in the x–z plane, where mirror-image markers would meet (this way no two
/// markers come within 0.07 m of each other during the default jump) — with ten hues spaced
/// evenly round OpenCV's hue circle (0, 18, …, 162), each inside its own window only.
pub fn standard_layout() -> Vec<JumpMarker> {
    let mut spots: Vec<(String, &str, [f64; 3])> = vec![
        ("torso_a".into(), "torso", [-0.15, 0.0, 0.0]),
        ("torso_b".into(), "torso", [0.15, 0.0, 0.0]),
    ];
    for (link, a, b) in [
        ("thigh_r", 0.15, 0.40),
        ("shank_r", 0.15, 0.40),
        ("thigh_l", 0.25, 0.50),
        ("shank_l", 0.25, 0.50),
    ] {
        spots.push((format!("{link}_a"), link, [0.0, 0.0, -a]));
        spots.push((format!("{link}_b"), link, [0.0, 0.0, -b]));
    }
    let n = spots.len();
    spots
        .into_iter()
        .enumerate()
        .map(|(k, (name, link, point_m))| {
            let hue = 180.0 * k as f64 / n as f64;
            JumpMarker {
                name,
                link: link.into(),
                point_m,
                hue,
                rgb: hsv_to_rgb(hue, PAINT_SATURATION, PAINT_VALUE),
            }
        })
        .collect()
}

/// The `markers.toml` of a layout (names, links, HSV windows, `point_m`), as
/// [`crate::track::parse_markers`] reads it.
pub fn markers_toml(layout: &[JumpMarker]) -> String {
    let mut t = String::from(
        "# Markers of the built-in jumping robot's synthetic jump (pamkit video synth).\n\
         # Colours in OpenCV HSV units: h 0-180 (from > to wraps through 180), s and v 0-255;\n\
         # point_m is the marker's centre in its link's frame (m).\n",
    );
    for m in layout {
        let w = m.window();
        let _ = write!(
            t,
            "\n[[marker]]\nname = \"{}\"\nlink = \"{}\"\nh = [{:?}, {:?}]\ns = [{:?}, {:?}]\nv = [{:?}, {:?}]\npoint_m = [{:?}, {:?}, {:?}]\n",
            m.name, m.link, w.h[0], w.h[1], w.s[0], w.s[1], w.v[0], w.v[1], m.point_m[0], m.point_m[1], m.point_m[2]
        );
    }
    t
}

/// Why the synthetic jump cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SynthJumpError {
    /// A setting is out of range: the setting, its value and the range expected.
    #[error("{0}")]
    Setting(String),
    /// The built-in robot or its simulation failed.
    #[error("simulating the built-in jump: {0}")]
    Simulation(String),
    /// A frame could not be rendered.
    #[error("frame {frame}: {message}")]
    Render {
        /// The frame.
        frame: usize,
        /// Why.
        message: String,
    },
}

/// The simulated jump at the frame times: the true kinematics and every marker's world centre.
#[derive(Debug, Clone, PartialEq)]
pub struct JumpMotion {
    /// Capture rate (frames/s): frame `k` is at `k / fps` s.
    pub fps: f64,
    /// Time of every frame (s).
    pub times_s: Vec<f64>,
    /// Columns of the truth table, as `pamkit simulate`'s trajectory.csv names them: `time_s`,
    /// each joint's `{joint}_angle_rad`, then `torso_x_m`, `torso_y_m`, `torso_z_m`,
    /// `torso_roll_rad`, `torso_pitch_rad`, `torso_yaw_rad`.
    pub truth_columns: Vec<String>,
    /// Per frame, the truth table's row (SI: s, rad, m).
    pub truth: Vec<Vec<f64>>,
    /// Per marker (layout order), its world centre in every frame (m).
    pub markers_m: Vec<Vec<Vector3<f64>>>,
    /// When the simulation ended (s): the apex, unless a duration was given.
    pub end_time_s: f64,
}

impl JumpMotion {
    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.times_s.len()
    }

    /// The truth table as CSV text (one header row, one row per frame; 9 decimals).
    pub fn truth_csv(&self) -> String {
        let mut t = self.truth_columns.join(",");
        t.push('\n');
        for row in &self.truth {
            let cells: Vec<String> = row
                .iter()
                .map(|v| {
                    let c = format!("{v:.9}");
                    // No "-0.000000000": a value that rounds to zero is written as zero.
                    if c.trim_start_matches('-').trim_start_matches(['0', '.']).is_empty() {
                        "0.000000000".to_string()
                    } else {
                        c
                    }
                })
                .collect();
            t.push_str(&cells.join(","));
            t.push('\n');
        }
        t
    }
}

/// One recorded instant, reduced to what the camera sees: root position (m), root
/// roll–pitch–yaw (rad) and joint angles (rad, `Configuration::q` order).
struct Instant {
    time: f64,
    position: Vector3<f64>,
    rpy: Vector3<f64>,
    q: Vec<f64>,
}

/// Simulate the built-in robot's default jump (the default scenario: 60° crouch, every valve
/// open 0–0.15 s, to the apex; or to `duration_s` when given, landing included), sampled every
/// `1/fps` s, and sample it at the frame times `k / fps`: root position, roll–pitch–yaw and
/// joint angles interpolated linearly between samples (samples fall on the frame times up to
/// rounding), the configuration's forward kinematics, and each marker's world centre
/// `T_world,link · point_m`.
pub fn simulate_jump(layout: &[JumpMarker], fps: f64, duration_s: Option<f64>) -> Result<JumpMotion, SynthJumpError> {
    let sim = |e: String| SynthJumpError::Simulation(e);
    let robot = Robot::jumping_robot().map_err(|e| sim(e.to_string()))?;
    let joints: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
    let scenario = Scenario::default_jump(&joints);
    let job = prepare(&robot, &scenario).map_err(|e| sim(e.to_string()))?;
    simulate_job(&job, layout, fps, duration_s)
}

/// [`simulate_jump`] of any prepared jump of the built-in robot (another actuation file or
/// valve schedule: the robot a measurement saw); its output interval is set to `1/fps`.
pub fn simulate_job(
    job: &PreparedJump,
    layout: &[JumpMarker],
    fps: f64,
    duration_s: Option<f64>,
) -> Result<JumpMotion, SynthJumpError> {
    if !(fps.is_finite() && (1.0..=MAX_FPS).contains(&fps)) {
        return Err(SynthJumpError::Setting(format!(
            "fps = {fps}: expected a capture rate of 1 to {MAX_FPS} frames/s"
        )));
    }
    if let Some(d) = duration_s
        && !(d.is_finite() && d > 0.0 && d <= MAX_DURATION_S)
    {
        return Err(SynthJumpError::Setting(format!(
            "duration = {d} s: expected above 0 and at most {MAX_DURATION_S} s"
        )));
    }
    let sim = |e: String| SynthJumpError::Simulation(e);
    let model = &job.robot.model;
    let links: Vec<usize> = layout
        .iter()
        .map(|m| {
            model.link_index(&m.link).ok_or_else(|| {
                SynthJumpError::Setting(format!(
                    "marker {}: link {:?}: expected a link of the built-in robot (torso, thigh_r, shank_r, thigh_l, shank_l)",
                    m.name, m.link
                ))
            })
        })
        .collect::<Result<_, _>>()?;
    let mut job = job.clone();
    job.scenario.output_interval = 1.0 / fps;
    if let Some(d) = duration_s {
        job.scenario.end = EndCondition::TimeLimit;
        job.scenario.time_limit = d;
    }
    let res = simulate(&job, &mut SimWorkspace::new(&job.robot), true).map_err(|e| sim(e.to_string()))?;
    let mut rw = RobotWorkspace::new(&job.robot);
    let instants: Vec<Instant> = res
        .samples
        .iter()
        .map(|s| {
            observe(&job.robot, &mut rw, s, &job.scenario).map(|o| Instant {
                time: o.time,
                position: o.root_position,
                rpy: o.root_rpy,
                q: o.joints.iter().map(|j| j[0]).collect(),
            })
        })
        .collect::<Result<_, _>>()
        .map_err(|e| sim(e.to_string()))?;
    let last = instants
        .last()
        .ok_or_else(|| sim("the simulation recorded no samples".into()))?
        .time;
    let end = duration_s.map_or(last, |d| d.min(last));
    let n = (end * fps + 1e-6).floor() as usize + 1;

    let root = model.links[0].name.clone();
    let mut truth_columns = vec!["time_s".to_string()];
    truth_columns.extend(model.q_names().iter().map(|j| format!("{j}_angle_rad")));
    for s in ["x_m", "y_m", "z_m", "roll_rad", "pitch_rad", "yaw_rad"] {
        truth_columns.push(format!("{root}_{s}"));
    }
    let mut ws = Workspace::new(model);
    let mut config: Configuration = model.neutral();
    let (mut times_s, mut truth) = (Vec::with_capacity(n), Vec::with_capacity(n));
    let mut markers_m = vec![Vec::with_capacity(n); layout.len()];
    for k in 0..n {
        let t = k as f64 / fps;
        let at = interpolate(&instants, t);
        config.base = LinkPose::from_xyz_rpy(at.position, at.rpy);
        config.q.copy_from_slice(&at.q);
        forward_kinematics(model, &mut ws, &config);
        for ((m, &l), track) in layout.iter().zip(&links).zip(markers_m.iter_mut()) {
            track.push(ws.pose[l].transform_point(&Vector3::from(m.point_m)));
        }
        let mut row = vec![t];
        row.extend_from_slice(&at.q);
        row.extend(at.position.iter().chain(at.rpy.iter()));
        truth.push(row);
        times_s.push(t);
    }
    Ok(JumpMotion {
        fps,
        times_s,
        truth_columns,
        truth,
        markers_m,
        end_time_s: res.end_time,
    })
}

/// The recorded state at `t`, linear between the two samples around it (angles along the
/// shorter way round), clamped to the first and last.
fn interpolate(s: &[Instant], t: f64) -> Instant {
    let i = s.partition_point(|x| x.time <= t);
    let (a, b) = match i {
        0 => (&s[0], &s[0]),
        i if i >= s.len() => (&s[s.len() - 1], &s[s.len() - 1]),
        i => (&s[i - 1], &s[i]),
    };
    let span = b.time - a.time;
    let w = if span > 0.0 {
        ((t - a.time) / span).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let lerp = |x: f64, y: f64| x + w * (y - x);
    let angle = |x: f64, y: f64| {
        let d = (y - x + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
        x + w * d
    };
    Instant {
        time: t,
        position: a.position.zip_map(&b.position, lerp),
        rpy: a.rpy.zip_map(&b.rpy, angle),
        q: a.q.iter().zip(&b.q).map(|(&x, &y)| lerp(x, y)).collect(),
    }
}

/// The nominal camera placement: 2.4 m in front of the robot's x–z plane (on the −y side),
/// 0.75 m up, looking straight at the plane along +y, world +z up in the image. Through the
/// reference camera every marker of the default jump stays more than 55 px inside the image
/// (more than 25 px when turned by up to ±[`MAX_TILT_DEG`]).
pub fn nominal_placement() -> Placement {
    Placement {
        position_m: [0.0, -2.4, 0.75],
        look_at_m: [0.0, 0.0, 0.75],
        up: [0.0, 0.0, 1.0],
    }
}

/// `placement` turned `tilt_deg` about the world vertical through its optical centre (a yaw
/// of the view direction, positive counter-clockwise seen from above), so the image plane is
/// no longer parallel to the robot's plane. Rotation of the look-at point about the z axis.
pub fn yawed(placement: &Placement, tilt_deg: f64) -> Placement {
    let (s, c) = tilt_deg.to_radians().sin_cos();
    let p = placement.position_m;
    let d = [
        placement.look_at_m[0] - p[0],
        placement.look_at_m[1] - p[1],
        placement.look_at_m[2] - p[2],
    ];
    Placement {
        look_at_m: [p[0] + c * d[0] - s * d[1], p[1] + s * d[0] + c * d[1], p[2] + d[2]],
        ..*placement
    }
}

/// The true camera placement: [`nominal_placement`] turned `tilt_deg` out of the robot's
/// plane ([`yawed`]); `tilt_deg` within ±[`MAX_TILT_DEG`].
pub fn true_placement(tilt_deg: f64) -> Result<Placement, SynthJumpError> {
    if !(tilt_deg.is_finite() && tilt_deg.abs() <= MAX_TILT_DEG) {
        return Err(SynthJumpError::Setting(format!(
            "tilt = {tilt_deg}°: expected −{MAX_TILT_DEG}° to {MAX_TILT_DEG}°"
        )));
    }
    Ok(yawed(&nominal_placement(), tilt_deg))
}

/// The jump as one camera sees it: the markers' paths and colours, the camera and its pose.
pub struct JumpScene {
    camera: Camera,
    pose: Pose,
    opts: VideoOptions,
    rgb: Vec<[u8; 3]>,
    paths: Vec<Box<PathFn>>,
    frames: usize,
}

impl JumpScene {
    /// The scene of `motion`'s markers (painted as `layout`) seen by `camera` at `placement`,
    /// rendered with `opts` (its `fps` is replaced by the motion's).
    pub fn new(
        motion: &JumpMotion,
        layout: &[JumpMarker],
        camera: &Camera,
        placement: &Placement,
        opts: &VideoOptions,
    ) -> Result<JumpScene, SynthJumpError> {
        if layout.len() != motion.markers_m.len() {
            return Err(SynthJumpError::Setting(format!(
                "layout: {} markers, but the motion has {}",
                layout.len(),
                motion.markers_m.len()
            )));
        }
        let pose = placement.pose().map_err(SynthJumpError::Setting)?;
        let fps = motion.fps;
        let paths: Vec<Box<PathFn>> = motion
            .markers_m
            .iter()
            .map(|track| {
                let track = track.clone();
                let path: Box<PathFn> = Box::new(move |t: f64| along(&track, t * fps));
                path
            })
            .collect();
        Ok(JumpScene {
            camera: *camera,
            pose,
            opts: VideoOptions { fps, ..*opts },
            rgb: layout.iter().map(|m| m.rgb).collect(),
            paths,
            frames: motion.frames(),
        })
    }

    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// The world-to-camera pose.
    pub fn pose(&self) -> &Pose {
        &self.pose
    }

    /// Render frame `k` with noise seed `seed + k`. A marker's centroid is `None` when its disc
    /// is not wholly inside the image, it is behind the camera, or a nearer marker's disc
    /// overlaps it (hidden, at least in part).
    pub fn render(&self, k: usize, seed: u64) -> Result<SynthFrame, SynthJumpError> {
        let markers: Vec<SynthMarker<'_>> = self
            .rgb
            .iter()
            .zip(&self.paths)
            .map(|(&rgb, p)| SynthMarker { rgb, path_m: &**p })
            .collect();
        let mut f = render_frame(
            &self.camera,
            &self.pose,
            &markers,
            &self.opts,
            k,
            seed.wrapping_add(k as u64),
        )
        .map_err(|e| SynthJumpError::Render {
            frame: k,
            message: e.to_string(),
        })?;
        let t = k as f64 / self.opts.fps;
        let focal = 0.5 * (self.camera.intrinsics.fx_px + self.camera.intrinsics.fy_px);
        let discs: Vec<Option<([f64; 2], f64, f64)>> = self
            .paths
            .iter()
            .map(|p| {
                let w = p(t);
                let depth = self.pose.transform(&w).z;
                let c = self.camera.project(&self.pose, &w).ok().filter(|_| depth > 0.0)?;
                Some((c, focal * self.opts.radius_m / depth, depth))
            })
            .collect();
        for (i, c) in f.centroids_px.iter_mut().enumerate() {
            let Some((ci, ri, di)) = discs[i] else { continue };
            let hidden = discs.iter().enumerate().any(|(j, d)| {
                d.is_some_and(|(cj, rj, dj)| j != i && dj < di && (ci[0] - cj[0]).hypot(ci[1] - cj[1]) < ri + rj + 1.0)
            });
            if hidden {
                *c = None;
            }
        }
        Ok(f)
    }

    /// Render every frame in parallel (frame `k` with noise seed `seed + k`), calling
    /// `progress` once per frame rendered.
    pub fn render_all(&self, seed: u64, progress: &(dyn Fn() + Sync)) -> Result<Vec<SynthFrame>, SynthJumpError> {
        (0..self.frames)
            .into_par_iter()
            .map(|k| {
                let f = self.render(k, seed);
                progress();
                f
            })
            .collect()
    }
}

/// The point at fractional frame `x` of a track, linear between frames, clamped to its ends.
fn along(track: &[Vector3<f64>], x: f64) -> Vector3<f64> {
    let Some(last) = track.len().checked_sub(1) else {
        return Vector3::zeros();
    };
    let x = x.clamp(0.0, last as f64);
    let i = (x.floor() as usize).min(last);
    let j = (i + 1).min(last);
    let w = x - i as f64;
    track[i] + (track[j] - track[i]) * w
}

/// The true centroids as CSV text: `frame,time_s,{marker}_u_px,{marker}_v_px,…`, empty cells
/// where a marker is hidden or outside the image.
pub fn centroids_csv(layout: &[JumpMarker], fps: f64, centroids_px: &[Vec<Option<[f64; 2]>>]) -> String {
    let mut t = String::from("frame,time_s");
    for m in layout {
        let _ = write!(t, ",{0}_u_px,{0}_v_px", m.name);
    }
    t.push('\n');
    for (k, row) in centroids_px.iter().enumerate() {
        let _ = write!(t, "{k},{:.6}", k as f64 / fps);
        for c in row {
            match c {
                Some([u, v]) => {
                    let _ = write!(t, ",{u:.4},{v:.4}");
                }
                None => t.push_str(",,"),
            }
        }
        t.push('\n');
    }
    t
}

#[cfg(test)]
mod tests;
