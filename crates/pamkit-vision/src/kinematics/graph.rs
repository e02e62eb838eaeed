//! Assembling the marker-kinematics graph: the variables of the camera and of each frame, and
//! the factors between them (the kinematic part of thesis Fig. 5.3 plus §5.2's camera).

use super::marker_on_link::MarkerOnLink;
use super::planar_root::PlanarRoot;
use super::projection::{CalibrationKey, Projection};
use super::smoothness::{AngleAcceleration, PoseAcceleration};
use super::{CameraModel, KinematicsError, RobotMarker, Settings};
use crate::camera::{Camera, N_CAMERA_PARAMS, Pose};
use nalgebra::{Rotation3, Vector3};
use pamkit::multibody::{Configuration, JointKind, Model, Workspace, forward_kinematics};
use pamkit::plan::factors::rigid::{FootPose, JointModel, JointPose, PinnedFoot};
use pamkit::plan::graph::factors::{PriorPose, PriorVector};
use pamkit::plan::graph::{CONSTRAINT_SIGMA, Graph, Noise, PoseKey, ScalarKey, Values, VectorKey};
use pamkit::spatial::Pose as WorldPose;

/// Variables shared by every frame.
#[derive(Debug, Clone)]
pub(super) struct SharedKeys {
    /// The camera's pose in the world, `T_wc`.
    pub camera: PoseKey,
    /// Its nine Cal3DS2 parameters.
    pub calibration: CalibrationKey,
    /// Each marker's point on its link (m).
    pub local: Vec<VectorKey<3>>,
}

/// Variables of one frame.
#[derive(Debug, Clone)]
pub(super) struct FrameKeys {
    /// Each link's pose in the world.
    pub pose: Vec<PoseKey>,
    /// Each 1-DOF joint's position, in `Configuration::q` order.
    pub q: Vec<ScalarKey>,
    /// Each marker's world point (m).
    pub points: Vec<VectorKey<3>>,
}

/// The camera's pose in the world from its world-to-camera pose.
pub(super) fn camera_in_world(pose: &Pose) -> WorldPose {
    let rt = pose.rotation.inverse();
    WorldPose {
        rot: *rt.matrix(),
        trans: -(rt * pose.translation),
    }
}

/// The world-to-camera pose of a camera pose in the world.
pub(super) fn world_to_camera(t: &WorldPose) -> Pose {
    let r = Rotation3::from_matrix(&t.rot.transpose());
    Pose {
        rotation: r,
        translation: -(r * t.trans),
    }
}

/// The calibration the graph starts from: the camera's, or without distortion for the planar
/// reading.
pub(super) fn start_calibration(camera: &Camera, model: CameraModel) -> [f64; N_CAMERA_PARAMS] {
    let mut p = camera.params();
    if model == CameraModel::Planar {
        p[5..].fill(0.0);
    }
    p
}

/// Insert the shared variables.
pub(super) fn insert_shared(
    values: &mut Values,
    camera_wc: &WorldPose,
    calibration: [f64; N_CAMERA_PARAMS],
    local_m: &[[f64; 3]],
) -> SharedKeys {
    SharedKeys {
        camera: values.add_pose(*camera_wc),
        calibration: values.add_vector(calibration),
        local: local_m.iter().map(|p| values.add_vector(*p)).collect(),
    }
}

/// Priors on the camera (its placement, its calibration) and on each marker's placement.
/// `fixed` holds all of them at their means (the per-frame start, and the planar reading's
/// camera).
pub(super) fn add_shared_priors(
    graph: &mut Graph,
    keys: &SharedKeys,
    camera_wc: &WorldPose,
    calibration: [f64; N_CAMERA_PARAMS],
    markers: &[RobotMarker],
    s: &Settings,
    fixed: bool,
) -> Result<(), KinematicsError> {
    let camera_fixed = fixed || s.camera_model == CameraModel::Planar;
    let pose_sigma: [f64; 6] = if camera_fixed {
        [CONSTRAINT_SIGMA; 6]
    } else {
        let (a, p) = (s.camera_angle_sigma_rad, s.camera_position_sigma_m);
        [a, a, a, p, p, p]
    };
    graph.add(PriorPose::new(keys.camera, *camera_wc, Noise::diagonal(&pose_sigma)?)?);
    let k = calibration;
    let cal_sigma: [f64; N_CAMERA_PARAMS] = if camera_fixed {
        [CONSTRAINT_SIGMA; N_CAMERA_PARAMS]
    } else {
        let (f, c) = (s.focal_sigma_fraction, s.principal_sigma_px);
        let (r, t) = (s.radial_sigma, s.tangential_sigma);
        [f * k[0], f * k[1], CONSTRAINT_SIGMA, c, c, r, r, t, t]
    };
    graph.add(PriorVector::new(keys.calibration, k, Noise::diagonal(&cal_sigma)?)?);
    let m_sigma = if fixed { CONSTRAINT_SIGMA } else { s.marker_sigma_m };
    for (key, m) in keys.local.iter().zip(markers) {
        graph.add(PriorVector::new(*key, m.point_m, Noise::isotropic(3, m_sigma)?)?);
    }
    Ok(())
}

/// Insert one frame's variables at `config` (link poses by forward kinematics, marker points
/// from `local_m`).
pub(super) fn insert_frame(
    values: &mut Values,
    model: &Model,
    ws: &mut Workspace,
    config: &Configuration,
    markers: &[RobotMarker],
    local_m: &[[f64; 3]],
) -> FrameKeys {
    forward_kinematics(model, ws, config);
    let pose = ws.pose.iter().map(|p| values.add_pose(*p)).collect();
    let q = config.q.iter().map(|&x| values.add_scalar(x)).collect();
    let points = markers
        .iter()
        .zip(local_m)
        .map(|(m, p)| {
            let w = ws.pose[m.link].transform_point(&Vector3::from(*p));
            values.add_vector([w.x, w.y, w.z])
        })
        .collect();
    FrameKeys { pose, q, points }
}

/// Set one frame's variables to `config`.
pub(super) fn assign_frame(
    values: &mut Values,
    keys: &FrameKeys,
    model: &Model,
    ws: &mut Workspace,
    config: &Configuration,
    markers: &[RobotMarker],
    local_m: &[[f64; 3]],
) -> Result<(), KinematicsError> {
    forward_kinematics(model, ws, config);
    for (k, p) in keys.pose.iter().zip(&ws.pose) {
        values.set_pose(*k, *p)?;
    }
    for (k, x) in keys.q.iter().zip(&config.q) {
        values.set_scalar(*k, *x)?;
    }
    for ((k, m), p) in keys.points.iter().zip(markers).zip(local_m) {
        let w = ws.pose[m.link].transform_point(&Vector3::from(*p));
        values.set_vector(*k, [w.x, w.y, w.z])?;
    }
    Ok(())
}

/// The configuration a frame's variables hold.
pub(super) fn read_frame(values: &Values, keys: &FrameKeys, model: &Model) -> Result<Configuration, KinematicsError> {
    let mut config = model.neutral();
    if model.is_floating() {
        config.base = values.pose(keys.pose[0])?;
    }
    for (x, k) in config.q.iter_mut().zip(&keys.q) {
        *x = values.scalar(*k)?;
    }
    Ok(config)
}

/// What one frame's factors need besides its keys.
pub(super) struct FrameInputs<'a> {
    /// Each marker's pixel in this frame.
    pub pixels_px: &'a [Option<[f64; 2]>],
    /// The feet pinned in this frame.
    pub pins: &'a [PinnedFoot],
    /// A planar robot's plane normal.
    pub plane: Option<[f64; 3]>,
    /// Per marker, a factor on its pixel σ (robust reweighting; `None`: all 1).
    pub sigma_scale: Option<&'a [f64]>,
}

/// The kinematic chain, the plane, the pinned feet, the marker-on-link ties and a projection
/// per tracked marker of one frame. Returns the number of projections.
pub(super) fn add_frame_factors(
    graph: &mut Graph,
    model: &Model,
    shared: &SharedKeys,
    frame: &FrameKeys,
    markers: &[RobotMarker],
    inputs: &FrameInputs<'_>,
    s: &Settings,
) -> Result<usize, KinematicsError> {
    let input = |e: pamkit::plan::factors::rigid::RigidError| KinematicsError::Input(e.to_string());
    for (i, joint) in model.joints.iter().enumerate() {
        if joint.kind == JointKind::Floating {
            continue;
        }
        let j = JointModel::from_model(model, i).map_err(input)?;
        let parent = j.parent.map(|p| frame.pose[p]);
        let theta = j.q_index.map(|k| frame.q[k]);
        graph.add(JointPose::new(j, parent, frame.pose[i], theta, Noise::constraint(6)).map_err(input)?);
    }
    if let (Some(n), true) = (inputs.plane, model.is_floating()) {
        let sigma = [s.plane_sigma_m, s.plane_sigma_rad, s.plane_sigma_rad];
        graph.add(PlanarRoot::new(frame.pose[0], n, Noise::diagonal(&sigma)?)?);
    }
    for pin in inputs.pins {
        let sigma: Vec<f64> = (0..pin.rows())
            .map(|r| if r < 3 { s.pin_sigma_m } else { s.plane_sigma_rad })
            .collect();
        graph.add(FootPose::new(*pin, frame.pose[pin.link], Noise::diagonal(&sigma)?).map_err(input)?);
    }
    let mut seen = 0;
    for (k, (m, px)) in markers.iter().zip(inputs.pixels_px).enumerate() {
        let point = frame.points[k];
        graph.add(MarkerOnLink::new(
            frame.pose[m.link],
            shared.local[k],
            point,
            Noise::constraint(3),
        )?);
        if let Some(px) = px {
            graph.add(Projection::new(
                shared.camera,
                shared.calibration,
                point,
                *px,
                Noise::isotropic(2, s.pixel_sigma_px * inputs.sigma_scale.map_or(1.0, |w| w[k]))?,
            )?);
            seen += 1;
        }
    }
    Ok(seen)
}

/// Smoothness over frames `a`, `b`, `c` with gaps `h1`, `h2` (s): every joint's acceleration
/// and a floating root's.
pub(super) fn add_smoothness(
    graph: &mut Graph,
    model: &Model,
    frames: [&FrameKeys; 3],
    h: [f64; 2],
    s: &Settings,
) -> Result<(), KinematicsError> {
    let [a, b, c] = frames;
    for k in 0..a.q.len() {
        graph.add(AngleAcceleration::new(
            [a.q[k], b.q[k], c.q[k]],
            h[0],
            h[1],
            Noise::isotropic(1, s.joint_acceleration_sigma)?,
        )?);
    }
    if model.is_floating() {
        let (w, v) = (s.root_angular_acceleration_sigma, s.root_acceleration_sigma);
        graph.add(PoseAcceleration::new(
            [a.pose[0], b.pose[0], c.pose[0]],
            h[0],
            h[1],
            Noise::diagonal(&[w, w, w, v, v, v])?,
        )?);
    }
    Ok(())
}

/// The normal of the plane a floating robot moves in: the common world axis of its revolute
/// joints at the neutral pose, when they are all parallel.
pub(super) fn plane_normal(model: &Model, ws: &mut Workspace) -> Option<[f64; 3]> {
    if !model.is_floating() {
        return None;
    }
    forward_kinematics(model, ws, &model.neutral());
    let mut normal: Option<Vector3<f64>> = None;
    for (i, j) in model.joints.iter().enumerate() {
        if j.kind != JointKind::Revolute {
            continue;
        }
        let a = (ws.pose[i].rot * j.axis).normalize();
        match normal {
            None => normal = Some(a),
            Some(n) if n.cross(&a).norm() < 1e-9 => {}
            Some(_) => return None,
        }
    }
    normal.map(|n| [n.x, n.y, n.z])
}
