//! The synthetic jump: its markers file, its colours, the camera's view of the whole jump, its
//! pixels against the camera model, and its truth against the simulator's own table.

use super::*;
use crate::checkerboard::synth::reference_camera;
use crate::track::hsv::rgb_to_hsv;
use crate::track::parse_markers;
use pamkit::sim::outputs::{Column, trajectory_table};
use std::sync::OnceLock;

const FPS: f64 = 240.0;

/// The default jump at 240 fps, simulated once for every test.
fn motion() -> &'static JumpMotion {
    static M: OnceLock<JumpMotion> = OnceLock::new();
    M.get_or_init(|| simulate_jump(&standard_layout(), FPS, None).unwrap())
}

#[test]
fn markers_toml_parses_back_to_the_layout() {
    let layout = standard_layout();
    assert_eq!(layout.len(), 10);
    let specs = parse_markers(&markers_toml(&layout)).unwrap();
    assert_eq!(specs.len(), layout.len());
    for (s, m) in specs.iter().zip(&layout) {
        assert_eq!(s.name, m.name);
        assert_eq!(s.link, m.link);
        assert_eq!(s.point_m, Some(m.point_m));
        assert_eq!(s.window, m.window());
    }
    // Two markers on each of the five links.
    for link in ["torso", "thigh_r", "shank_r", "thigh_l", "shank_l"] {
        assert_eq!(layout.iter().filter(|m| m.link == link).count(), 2, "{link}");
    }
}

#[test]
fn every_colour_falls_in_its_own_window_and_no_other() {
    let layout = standard_layout();
    for m in &layout {
        let c = rgb_to_hsv(m.rgb);
        // The rounded paint keeps its hue well inside the ±7 window.
        let off = (c.h - m.hue + 90.0).rem_euclid(180.0) - 90.0;
        assert!(off.abs() < 1.0, "{}: hue {} for {}", m.name, c.h, m.hue);
        for o in &layout {
            assert_eq!(
                o.window().contains(c),
                o.name == m.name,
                "{} in {}'s window",
                m.name,
                o.name
            );
        }
    }
}

/// The smallest distance (px) from any marker's disc edge to the image border over the jump.
fn min_margin_px(placement: &Placement) -> f64 {
    let cam = reference_camera();
    let pose = placement.pose().unwrap();
    let f = 0.5 * (cam.intrinsics.fx_px + cam.intrinsics.fy_px);
    let r = VideoOptions::default().radius_m;
    let (w, h) = (cam.width_px as f64, cam.height_px as f64);
    let mut margin = f64::INFINITY;
    for track in &motion().markers_m {
        for p in track {
            let [u, v] = cam.project(&pose, p).unwrap();
            let depth = pose.transform(p).z;
            assert!(depth > 0.5, "{p:?} at depth {depth}");
            let edge = [u, v, w - 1.0 - u, h - 1.0 - v]
                .into_iter()
                .fold(f64::INFINITY, f64::min)
                - f * r / depth;
            margin = margin.min(edge);
        }
    }
    margin
}

#[test]
fn every_marker_stays_at_least_10_px_inside_the_image_through_the_jump_in_both_placements() {
    let nominal = min_margin_px(&nominal_placement());
    let tilted = min_margin_px(&true_placement(DEFAULT_TILT_DEG).unwrap());
    println!("smallest margin of a marker's disc: nominal {nominal:.1} px, tilted {tilted:.1} px");
    assert!(nominal >= 10.0 && tilted >= 10.0, "{nominal} {tilted}");
    // Both ends of the tilt range still see the whole jump.
    for t in [-MAX_TILT_DEG, MAX_TILT_DEG] {
        let m = min_margin_px(&true_placement(t).unwrap());
        println!("tilt {t}°: {m:.1} px");
        assert!(m >= 10.0, "tilt {t}: {m}");
    }
}

#[test]
fn the_true_placement_is_turned_out_of_the_robots_plane() {
    let n = nominal_placement().pose().unwrap();
    let t = true_placement(DEFAULT_TILT_DEG).unwrap();
    assert_eq!(t.position_m, nominal_placement().position_m);
    let pose = t.pose().unwrap();
    // The optical axes differ by the tilt, about the vertical.
    let za = n.rotation.inverse() * Vector3::z();
    let zb = pose.rotation.inverse() * Vector3::z();
    assert!((za.angle(&zb).to_degrees() - DEFAULT_TILT_DEG).abs() < 1e-9);
    assert!(za.cross(&zb).normalize().z.abs() > 1.0 - 1e-12);
    assert!(true_placement(95.0).unwrap_err().to_string().contains("tilt = 95"));
}

#[test]
fn no_two_markers_come_close_enough_to_hide_one_another() {
    let m = motion();
    let l = standard_layout();
    for i in 0..l.len() {
        for j in i + 1..l.len() {
            let d = (0..m.frames())
                .map(|k| (m.markers_m[i][k] - m.markers_m[j][k]).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(d > 0.07, "{} and {} come within {d} m", l[i].name, l[j].name);
        }
    }
}

#[test]
fn a_markers_true_pixel_is_its_world_point_projected_through_the_true_pose() {
    let m = motion();
    let layout = standard_layout();
    let cam = reference_camera();
    let placement = true_placement(DEFAULT_TILT_DEG).unwrap();
    let scene = JumpScene::new(m, &layout, &cam, &placement, &VideoOptions::default()).unwrap();
    let pose = placement.pose().unwrap();
    let n = m.frames();
    for k in [0, n / 3, n - 1] {
        let f = scene.render(k, 1).unwrap();
        assert_eq!((f.image.width(), f.image.height()), (640, 480));
        for (i, c) in f.centroids_px.iter().enumerate() {
            let c = c.unwrap_or_else(|| panic!("frame {k}: {} hidden", layout[i].name));
            let p = cam.project(&pose, &m.markers_m[i][k]).unwrap();
            assert!((c[0] - p[0]).abs() < 1e-9 && (c[1] - p[1]).abs() < 1e-9, "{c:?} {p:?}");
        }
    }
}

#[test]
fn the_truth_table_is_the_simulators_own_at_the_frame_times_and_the_robot_jumps() {
    let m = motion();
    assert!(m.frames() > 20, "{} frames", m.frames());
    let col = |name: &str| m.truth_columns.iter().position(|c| c == name).unwrap();
    let z: Vec<f64> = m.truth.iter().map(|r| r[col("torso_z_m")]).collect();
    assert!(
        z[z.len() - 1] > z[0] + 0.3,
        "torso from {} m to {} m",
        z[0],
        z[z.len() - 1]
    );
    // The same jump through the simulator's own trajectory table.
    let robot = Robot::jumping_robot().unwrap();
    let joints: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
    let mut sc = Scenario::default_jump(&joints);
    sc.output_interval = 1.0 / FPS;
    let job = prepare(&robot, &sc).unwrap();
    let res = simulate(&job, &mut SimWorkspace::new(&job.robot), true).unwrap();
    let mut rw = RobotWorkspace::new(&job.robot);
    let obs: Vec<_> = res
        .samples
        .iter()
        .map(|s| observe(&job.robot, &mut rw, s, &job.scenario).unwrap())
        .collect();
    let table = trajectory_table(&job.robot, &obs);
    assert_eq!(m.frames(), obs.len());
    for name in &m.truth_columns {
        let Some((_, Column::Numbers(v))) = table.iter().find(|(n, _)| n == name) else {
            panic!("{name} is not a trajectory.csv column");
        };
        let c = col(name);
        for (k, row) in m.truth.iter().enumerate() {
            assert!(
                (row[c] - v[k]).abs() < 1e-9,
                "{name} at frame {k}: {} vs {}",
                row[c],
                v[k]
            );
        }
    }
    assert!(m.truth_columns.iter().any(|c| c == "knee_r_angle_rad"));
    // The world points are the link poses applied to point_m: at the start, the torso markers
    // sit level either side of the torso's centre.
    let layout = standard_layout();
    let [a, b] = [0, 1].map(|i| m.markers_m[i][0]);
    assert_eq!(
        (layout[0].name.as_str(), layout[1].name.as_str()),
        ("torso_a", "torso_b")
    );
    assert!(((b - a).norm() - 0.3).abs() < 1e-9 && (a.z - z[0]).abs() < 1e-9);
    let csv = m.truth_csv();
    assert!(csv.starts_with("time_s,") && csv.lines().count() == m.frames() + 1);
}

#[test]
fn bad_settings_are_refused_with_the_range() {
    let l = standard_layout();
    let e = simulate_jump(&l, 0.0, None).unwrap_err().to_string();
    assert!(e.contains("fps = 0") && e.contains("frames/s"), "{e}");
    let e = simulate_jump(&l, 60.0, Some(-1.0)).unwrap_err().to_string();
    assert!(e.contains("duration = -1 s"), "{e}");
    let mut bad = l.clone();
    bad[0].link = "tail".into();
    assert!(
        simulate_jump(&bad, 60.0, None)
            .unwrap_err()
            .to_string()
            .contains("\"tail\"")
    );
}
