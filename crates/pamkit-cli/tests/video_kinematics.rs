//! `pamkit video kinematics` through the real binary: a synthetic jump rendered by `pamkit
//! video synth` (camera 5° out of the robot's plane), tracked by `pamkit video track`, read
//! back within 1° and 5 mm of the truth, the planar reading measurably worse, and bad input
//! refused with a message that names it.

use std::path::PathBuf;

mod common;
use common::{arg, pamkit, text};

fn sandbox(name: &str) -> PathBuf {
    common::sandbox("video-kinematics", name)
}

#[test]
fn a_synthetic_jump_read_from_its_video_matches_the_truth_and_beats_the_planar_reading() {
    let d = sandbox("pipeline");
    let (synth, tracked, out) = (d.join("synth"), d.join("tracked"), d.join("kinematics"));
    let o = pamkit(&["video", "synth", "--out", arg(&synth), "--fps", "120", "--boards", "0"]);
    assert!(o.status.success(), "{}", text(&o));
    let markers = synth.join("markers.toml");
    let o = pamkit(&[
        "video",
        "track",
        arg(&synth.join("frames")),
        "--markers",
        arg(&markers),
        "--fps",
        "120",
        "--qa-every",
        "0",
        "--out",
        arg(&tracked),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let o = pamkit(&[
        "video",
        "kinematics",
        arg(&tracked.join("tracks.csv")),
        "--markers",
        arg(&markers),
        "--camera",
        arg(&synth.join("camera.toml")),
        "--truth",
        arg(&synth.join("truth.csv")),
        "--out",
        arg(&out),
    ]);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(
        t.contains("projection model: reprojection") && t.contains("planar − projection"),
        "{t}"
    );
    let csv = std::fs::read_to_string(out.join("kinematics.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    for col in [
        "time_s",
        "knee_r_angle_rad",
        "hip_l_angle_rad",
        "torso_x_m",
        "torso_z_m",
        "torso_pitch_rad",
    ] {
        assert!(header.split(',').any(|c| c == col), "{col} missing from {header}");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("kinematics.json")).unwrap()).unwrap();
    let full = &json["projection"]["against_truth"];
    let planar = &json["planar"]["against_truth"];
    let (jf, tf) = (
        full["joints_rms_deg"].as_f64().unwrap(),
        full["torso_rmse_mm"].as_f64().unwrap(),
    );
    let (jp, tp) = (
        planar["joints_rms_deg"].as_f64().unwrap(),
        planar["torso_rmse_mm"].as_f64().unwrap(),
    );
    assert!(jf < 1.0 && tf < 5.0, "projection: {jf}° {tf} mm\n{t}");
    assert!(
        jp > 2.0 * jf && tp > 3.0 * tf,
        "planar {jp}° {tp} mm vs projection {jf}° {tf} mm"
    );
    assert!(json["planar_minus_projection"]["torso_rms_mm"].as_f64().unwrap() > 10.0);
    for f in ["kinematics_planar.csv", "torso_height.svg", "joint_angles.svg"] {
        assert!(out.join(f).is_file(), "{f}");
    }
}

#[test]
fn a_camera_without_a_placement_and_markers_without_points_are_refused_by_name() {
    let d = sandbox("bad");
    std::fs::create_dir_all(&d).unwrap();
    let camera = d.join("camera.toml");
    std::fs::write(
        &camera,
        "[image]\nwidth_px = 640\nheight_px = 480\n[intrinsics]\nfx_px = 600.0\nfy_px = 600.0\nskew_px = 0.0\ncx_px = 320.0\ncy_px = 240.0\n[distortion]\nk1 = 0.0\nk2 = 0.0\np1 = 0.0\np2 = 0.0\n",
    )
    .unwrap();
    let markers = d.join("markers.toml");
    std::fs::write(&markers, "[[marker]]\nname = \"a\"\nlink = \"torso\"\nh = [0, 10]\ns = [100, 255]\nv = [80, 255]\npoint_m = [0.1, 0, 0]\n").unwrap();
    let tracks = d.join("tracks.csv");
    std::fs::write(
        &tracks,
        "frame,time_s,a_u_px,a_v_px\n0,0,300,200\n1,0.01,301,200\n2,0.02,302,200\n",
    )
    .unwrap();
    let run = |extra: &[&str]| {
        let mut args = vec![
            "video",
            "kinematics",
            arg(&tracks),
            "--markers",
            arg(&markers),
            "--camera",
            arg(&camera),
        ];
        args.extend_from_slice(extra);
        let o = pamkit(&args);
        (o.status.success(), text(&o))
    };
    let (ok, t) = run(&[]);
    assert!(
        !ok && t.contains("no [placement]") && t.contains("--camera-position"),
        "{t}"
    );
    let (ok, t) = run(&["--camera-position", "0,-2", "--look-at", "0,0,0.7"]);
    assert!(
        !ok && t.contains("--camera-position \"0,-2\"") && t.contains("X,Y,Z in m"),
        "{t}"
    );
    let (ok, t) = run(&["--camera-position", "0,-2,0.7"]);
    assert!(!ok && t.contains("go together"), "{t}");
    std::fs::write(
        &markers,
        "[[marker]]\nname = \"a\"\nlink = \"torso\"\nh = [0, 10]\ns = [100, 255]\nv = [80, 255]\n",
    )
    .unwrap();
    let (ok, t) = run(&["--camera-position", "0,-2,0.7", "--look-at", "0,0,0.7"]);
    assert!(!ok && t.contains("no point_m") && !t.contains("panicked"), "{t}");
}
