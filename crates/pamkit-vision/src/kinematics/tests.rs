//! The marker-kinematics factors against finite differences and closed forms, and the whole
//! graph against a simulated jump seen by a camera 5° out of the robot's plane.

use super::graph::camera_in_world;
use super::marker_on_link::MarkerOnLink;
use super::planar_root::PlanarRoot;
use super::projection::{BEHIND_CAMERA_PX, Projection, project_in_camera};
use super::smoothness::{AngleAcceleration, PoseAcceleration};
use super::*;
use crate::camera::Pose;
use crate::checkerboard::synth::gaussian;
use crate::checkerboard::synth::reference_camera;
use crate::placement::Placement;
use nalgebra::{Rotation3, Vector3};
use pamkit::compare::Column as SeriesColumn;
use pamkit::model::{Robot, RobotWorkspace};
use pamkit::multibody::{Configuration, Workspace, forward_kinematics};
use pamkit::plan::graph::{Linearize, Noise, Values, assert_jacobians_match_fd};
use pamkit::sim::{Scenario, SimWorkspace, observe, prepare, simulate};
use pamkit::spatial::Pose as WorldPose;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn some_pose(seed: u64) -> WorldPose {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut r = || rng.random::<f64>() - 0.5;
    let rot = Rotation3::new(Vector3::new(r(), r(), r()));
    WorldPose {
        rot: *rot.matrix(),
        trans: Vector3::new(r(), r(), r()),
    }
}

#[test]
fn projection_matches_the_camera_model_and_its_jacobian_matches_finite_differences_with_distortion() {
    let cam = reference_camera();
    let pose = Pose::from_rotation_vector([0.1, -0.2, 0.05], [0.05, -0.02, 2.0]);
    let p = Vector3::new(0.3, -0.25, 0.4);
    let pc = pose.transform(&p);
    let expect = cam.project_camera_frame(&pc).unwrap();
    let got = project_in_camera(&cam.params(), &[pc.x, pc.y, pc.z]).unwrap();
    assert!((got[0] - expect[0]).abs() < 1e-9 && (got[1] - expect[1]).abs() < 1e-9);

    let mut values = Values::new();
    let camera = values.add_pose(camera_in_world(&pose));
    let k = values.add_vector(cam.params());
    let point = values.add_vector([p.x, p.y, p.z]);
    let f = Projection::new(camera, k, point, [300.0, 200.0], Noise::isotropic(2, 0.5).unwrap()).unwrap();
    let mut r = [0.0; 2];
    f.evaluate(&values, &mut r).unwrap();
    assert!((r[0] - (expect[0] - 300.0)).abs() < 1e-9 && (r[1] - (expect[1] - 200.0)).abs() < 1e-9);
    assert_jacobians_match_fd(&f, &values, 1e-6);
}

#[test]
fn a_marker_behind_the_camera_gives_a_bounded_finite_error() {
    let cam = reference_camera();
    let pose = Pose::from_rotation_vector([0.0, 0.0, 0.0], [0.0, 0.0, 2.0]);
    let mut values = Values::new();
    let camera = values.add_pose(camera_in_world(&pose));
    let k = values.add_vector(cam.params());
    for z in [-2.0, -5.0, -2.0 + 1e-9] {
        let point = values.add_vector([0.1, 0.1, z]);
        let f = Projection::new(camera, k, point, [300.0, 200.0], Noise::isotropic(2, 0.5).unwrap()).unwrap();
        let mut r = [0.0; 2];
        let mut jac = vec![0.0; 2 * f.tangent_dim()];
        f.linearize(&values, &mut r, &mut jac).unwrap();
        assert_eq!(r, [BEHIND_CAMERA_PX; 2], "z = {z}");
        assert!(jac.iter().all(|x| x.is_finite()));
    }
}

#[test]
fn marker_plane_and_smoothness_factors_match_finite_differences() {
    let mut values = Values::new();
    let poses: Vec<_> = (0..3).map(|i| values.add_pose(some_pose(i))).collect();
    let local = values.add_vector([0.1, -0.05, -0.3]);
    let world = values.add_vector([0.2, 0.1, 0.5]);
    let q: Vec<_> = [0.3, 0.5, 0.4].iter().map(|&x| values.add_scalar(x)).collect();
    let tol = 1e-6;
    assert_jacobians_match_fd(
        &MarkerOnLink::new(poses[0], local, world, Noise::isotropic(3, 1e-3).unwrap()).unwrap(),
        &values,
        tol,
    );
    assert_jacobians_match_fd(
        &PlanarRoot::new(poses[1], [0.0, 1.0, 0.0], Noise::isotropic(3, 1e-3).unwrap()).unwrap(),
        &values,
        tol,
    );
    assert_jacobians_match_fd(
        &AngleAcceleration::new([q[0], q[1], q[2]], 0.004, 0.005, Noise::isotropic(1, 1.0).unwrap()).unwrap(),
        &values,
        tol,
    );
    assert_jacobians_match_fd(
        &PoseAcceleration::new(
            [poses[0], poses[1], poses[2]],
            0.004,
            0.005,
            Noise::isotropic(6, 1.0).unwrap(),
        )
        .unwrap(),
        &values,
        1e-5,
    );
}

#[test]
fn smoothness_is_the_acceleration_of_a_uniformly_accelerated_motion() {
    // θ(t) = 2 + 3t + 40t² at uneven frames: θ̈ = 80 rad/s² exactly.
    let th = |t: f64| 2.0 + 3.0 * t + 40.0 * t * t;
    let (t0, t1, t2) = (0.1, 0.104, 0.1095);
    let mut values = Values::new();
    let q = [th(t0), th(t1), th(t2)].map(|x| values.add_scalar(x));
    let f = AngleAcceleration::new(q, t1 - t0, t2 - t1, Noise::isotropic(1, 1.0).unwrap()).unwrap();
    let mut r = [0.0];
    f.evaluate(&values, &mut r).unwrap();
    assert!((r[0] - 80.0).abs() < 1e-6, "{}", r[0]);
    // A pose falling freely along z with no rotation: linear acceleration (0, 0, −9.81) m/s².
    let at = |t: f64| WorldPose {
        rot: nalgebra::Matrix3::identity(),
        trans: Vector3::new(1.0, 0.0, 2.0 + 1.5 * t - 4.905 * t * t),
    };
    let p = [at(t0), at(t1), at(t2)].map(|x| values.add_pose(x));
    let f = PoseAcceleration::new(p, t1 - t0, t2 - t1, Noise::isotropic(6, 1.0).unwrap()).unwrap();
    let mut r = [0.0; 6];
    f.evaluate(&values, &mut r).unwrap();
    assert!(
        r[..5].iter().all(|x| x.abs() < 1e-6) && (r[5] + 9.81).abs() < 1e-6,
        "{r:?}"
    );
    // A plane normal of zero length is refused.
    assert!(PlanarRoot::new(p[0], [0.0; 3], Noise::isotropic(3, 1.0).unwrap()).is_err());
}

/// Two markers per link of the built-in robot (m, link frames: the torso's at its centre, the
/// legs' at their upper joints, running down −z).
pub(super) fn layout(model: &Model) -> Vec<RobotMarker> {
    let mut out = Vec::new();
    for (link, points) in [
        ("torso", [[-0.15, 0.0, 0.0], [0.15, 0.0, 0.0]]),
        ("thigh_r", [[0.0, 0.0, -0.15], [0.0, 0.0, -0.4]]),
        ("shank_r", [[0.0, 0.0, -0.15], [0.0, 0.0, -0.4]]),
        ("thigh_l", [[0.0, 0.0, -0.15], [0.0, 0.0, -0.4]]),
        ("shank_l", [[0.0, 0.0, -0.15], [0.0, 0.0, -0.4]]),
    ] {
        for (i, p) in points.iter().enumerate() {
            out.push(RobotMarker {
                name: format!("{link}_{i}"),
                link: model.link_index(link).unwrap(),
                point_m: *p,
            });
        }
    }
    out
}

/// The nominal camera: 2.6 m in front of the robot's x–z plane, level, looking at 0.75 m.
fn nominal_placement() -> Placement {
    Placement {
        position_m: [0.0, -2.6, 0.75],
        look_at_m: [0.0, 0.0, 0.75],
        up: [0.0, 0.0, 1.0],
    }
}

/// The true camera: the nominal one turned `deg` about the vertical (out of the plane) and
/// 2 cm off.
fn tilted(deg: f64) -> Pose {
    let nominal = nominal_placement().pose().unwrap();
    let c = Vector3::new(0.02, -2.6, 0.74);
    let yaw = Rotation3::from_axis_angle(&Vector3::z_axis(), deg.to_radians());
    let rot = nominal.rotation * yaw.inverse();
    Pose {
        rotation: rot,
        translation: -(rot * c),
    }
}

/// The simulated built-in jump at 240 fps up to its apex: per frame its time, configuration
/// and the truth as `simulate`'s columns.
pub(super) fn simulated_jump(fps: f64) -> (Model, Vec<f64>, Vec<Configuration>, TimeSeries) {
    let robot = Robot::jumping_robot().unwrap();
    let joints: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
    let mut scenario = Scenario::default_jump(&joints);
    scenario.output_interval = 1.0 / fps;
    let job = prepare(&robot, &scenario).unwrap();
    let res = simulate(&job, &mut SimWorkspace::new(&job.robot), true).unwrap();
    let mut rw = RobotWorkspace::new(&job.robot);
    let model = job.robot.model.clone();
    let (mut times, mut configs) = (Vec::new(), Vec::new());
    for s in &res.samples {
        let k = (s.time * fps).round();
        if (s.time - k / fps).abs() > 1e-9 || times.last().is_some_and(|&t: &f64| t >= s.time - 1e-9) {
            continue;
        }
        let o = observe(&job.robot, &mut rw, s, &job.scenario).unwrap();
        let mut c = model.neutral();
        c.base = WorldPose {
            rot: *Rotation3::from_euler_angles(o.root_rpy.x, o.root_rpy.y, o.root_rpy.z).matrix(),
            trans: o.root_position,
        };
        c.q = o.joints.iter().map(|j| j[0]).collect();
        times.push(s.time);
        configs.push(c);
    }
    let mut ws = Workspace::new(&model);
    let mut cols: Vec<SeriesColumn> = kinematics_columns(&model)[1..1 + model.nq + 6]
        .iter()
        .map(|n| SeriesColumn {
            name: n.clone(),
            values: Vec::new(),
        })
        .collect();
    for c in &configs {
        forward_kinematics(&model, &mut ws, c);
        let rpy = pamkit::sim::roll_pitch_yaw(&ws.pose[0]);
        let p = ws.pose[0].trans;
        let row: Vec<f64> =
            c.q.iter()
                .copied()
                .chain([p.x, p.y, p.z, rpy.x, rpy.y, rpy.z])
                .collect();
        for (col, x) in cols.iter_mut().zip(row) {
            col.values.push(x);
        }
    }
    let truth = TimeSeries::new("truth", times.clone(), cols).unwrap();
    (model, times, configs, truth)
}

/// The markers' pixels through `pose` with Gaussian noise of `sigma_px`.
fn observed(
    model: &Model,
    markers: &[RobotMarker],
    configs: &[Configuration],
    times: &[f64],
    pose: &Pose,
    sigma_px: f64,
    seed: u64,
) -> Tracks {
    let cam = reference_camera();
    let mut ws = Workspace::new(model);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let pixels_px = configs
        .iter()
        .map(|c| {
            forward_kinematics(model, &mut ws, c);
            markers
                .iter()
                .map(|m| {
                    let w = ws.pose[m.link].transform_point(&Vector3::from(m.point_m));
                    let [u, v] = cam.project(pose, &w).unwrap();
                    assert!(
                        u > 5.0 && v > 5.0 && u < 635.0 && v < 475.0,
                        "marker {} leaves the image",
                        m.name
                    );
                    Some([u + sigma_px * gaussian(&mut rng), v + sigma_px * gaussian(&mut rng)])
                })
                .collect()
        })
        .collect();
    Tracks {
        time_s: times.to_vec(),
        pixels_px,
    }
}

#[test]
fn a_jump_seen_five_degrees_out_of_plane_comes_out_within_a_degree_and_five_millimetres_and_the_planar_reading_is_worse()
 {
    let (model, times, configs, truth) = simulated_jump(240.0);
    assert!(times.len() > 60, "{} frames", times.len());
    let markers = layout(&model);
    let mut tracks = observed(&model, &markers, &configs, &times, &tilted(5.0), 0.3, 7);
    // A marker lost for a few frames is carried by the others and the smoothness.
    for row in tracks.pixels_px.iter_mut().skip(30).take(4) {
        row[5] = None;
    }
    // Three wild detections (a reflection, a half-hidden marker) are found and dropped.
    let wild = [(12, 2), (50, 7), (90, 9)];
    for &(f, m) in &wild {
        if let Some(p) = tracks.pixels_px[f][m].as_mut() {
            p[0] += 15.0;
            p[1] -= 8.0;
        }
    }
    let cam = reference_camera();
    let nominal = nominal_placement().pose().unwrap();
    let full = estimate(&model, &cam, &nominal, &markers, &tracks, &Settings::default()).unwrap();
    let e = errors_against(&model, &full, &truth).unwrap();
    let planar_settings = Settings {
        camera_model: CameraModel::Planar,
        ..Settings::default()
    };
    let planar = estimate(&model, &cam, &nominal, &markers, &tracks, &planar_settings).unwrap();
    let p = errors_against(&model, &planar, &truth).unwrap();
    eprintln!(
        "projection: joints {:.3}° RMS, torso {:.2} mm, reprojection {:.3} px; planar: joints {:.3}°, torso {:.2} mm, reprojection {:.3} px",
        e.joints_rms_rad.to_degrees(),
        e.torso_rmse_m * 1e3,
        full.reprojection_rms_px,
        p.joints_rms_rad.to_degrees(),
        p.torso_rmse_m * 1e3,
        planar.reprojection_rms_px
    );
    assert_eq!(e.frames, times.len());
    let dropped: Vec<(usize, usize)> = full.rejected.iter().map(|&(f, m, _)| (f, m)).collect();
    assert_eq!(dropped, wild, "{:?}", full.rejected);
    assert!(e.joints_rms_rad.to_degrees() < 1.0, "{e:?}");
    assert!(e.joint_rms_rad.iter().all(|(_, r)| r.to_degrees() < 1.0), "{e:?}");
    assert!(e.torso_rmse_m < 0.005, "{e:?}");
    // The reprojection error is the pixel noise: 0.3 px per axis, √2·0.3 in the image.
    assert!(full.reprojection_rms_px < 0.6, "{}", full.reprojection_rms_px);
    // The camera's 5° turn is found.
    let turn = (full.pose.rotation * nominal.rotation.inverse()).angle().to_degrees();
    assert!((turn - 5.0).abs() < 1.0, "camera turned {turn}°");
    // Both feet stand until liftoff, and lift off.
    assert!(
        full.liftoff_frame.iter().all(|f| f.is_some_and(|k| k > 10)),
        "{:?}",
        full.liftoff_frame
    );
    // The planar reading is measurably worse.
    assert!(p.torso_rmse_m > 3.0 * e.torso_rmse_m, "planar {p:?} vs {e:?}");
    assert!(p.joints_rms_rad > 1.5 * e.joints_rms_rad, "planar {p:?} vs {e:?}");
    assert!(planar.reprojection_rms_px > 3.0 * full.reprojection_rms_px);
}

#[test]
fn markers_and_tracks_that_cannot_be_used_are_named() {
    let model = pamkit::robots::jumping::model().unwrap();
    let spec = |link: &str, point| crate::track::MarkerSpec {
        name: "m1".into(),
        link: link.into(),
        window: crate::track::hsv::HsvWindow {
            h: [0.0, 10.0],
            s: [0.0, 255.0],
            v: [0.0, 255.0],
        },
        min_area_px: 5,
        max_area_px: usize::MAX,
        point_m: point,
    };
    let e = robot_markers(&model, &[spec("tail", Some([0.0; 3]))]).unwrap_err();
    assert!(e.contains("\"tail\"") && e.contains("torso"), "{e}");
    let e = robot_markers(&model, &[spec("torso", None)]).unwrap_err();
    assert!(e.contains("no point_m"), "{e}");
    let m = robot_markers(&model, &[spec("torso", Some([0.1, 0.0, 0.0]))]).unwrap();
    let t = Tracks::parse("frame,time_s,m1_u_px,m1_v_px\n0,0,1,2\n1,0.1,,\n", "tracks.csv", &m).unwrap();
    assert_eq!(t.pixels_px, vec![vec![Some([1.0, 2.0])], vec![None]]);
    let e = Tracks::parse("frame,time_s,m2_u_px,m2_v_px\n0,0,1,2\n1,0.1,3,4\n", "tracks.csv", &m).unwrap_err();
    assert!(e.contains("tracks.csv") && e.contains("m1_u_px"), "{e}");
    let few = Tracks {
        time_s: vec![0.0, 0.1],
        pixels_px: vec![vec![Some([1.0, 2.0])]; 2],
    };
    let cam = reference_camera();
    let pose = nominal_placement().pose().unwrap();
    let e = estimate(&model, &cam, &pose, &m, &few, &Settings::default()).unwrap_err();
    assert!(e.to_string().contains("at least 3"), "{e}");
}
