//! `pamkit video synth`: the built-in jump rendered through the real binary, its files, its
//! frames tracked by `pamkit video track` within 0.25 px RMS of the true centroids of every
//! marker with no frame flagged, and bad options refused with clear errors.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

mod common;
use common::{arg, pamkit, text};

/// A fresh, empty folder for one test.
fn sandbox(name: &str) -> PathBuf {
    common::sandbox("video-synth", name)
}

/// A CSV file's header and rows (after the header) as cells.
fn rows(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let t = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = t.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    (
        header,
        lines.map(|l| l.split(',').map(String::from).collect()).collect(),
    )
}

#[test]
fn the_synthetic_jump_tracks_within_a_quarter_pixel_rms_for_every_marker() {
    let d = sandbox("track");
    let synth = d.join("synth");
    let o = pamkit(&["video", "synth", "--out", arg(&synth), "--fps", "60", "--boards", "2"]);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("10 markers") && t.contains("at 60 fps"), "{t}");
    for f in [
        "markers.toml",
        "camera.toml",
        "true_camera.toml",
        "truth.csv",
        "true_centroids.csv",
        "frames/frame_0000.png",
        "boards/board_00.png",
        "boards/board_01.png",
    ] {
        assert!(synth.join(f).is_file(), "{f} missing: {t}");
    }
    assert!(!synth.join("boards/board_02.png").exists());
    let camera = std::fs::read_to_string(synth.join("camera.toml")).unwrap();
    let true_camera = std::fs::read_to_string(synth.join("true_camera.toml")).unwrap();
    assert!(camera.contains("[placement]") && true_camera.contains("[placement]"));
    assert_ne!(camera, true_camera);
    let (truth_header, truth) = rows(&synth.join("truth.csv"));
    for c in [
        "time_s",
        "knee_r_angle_rad",
        "hip_l_angle_rad",
        "torso_z_m",
        "torso_pitch_rad",
    ] {
        assert!(truth_header.iter().any(|h| h == c), "{c} not in {truth_header:?}");
    }
    let frames = std::fs::read_dir(synth.join("frames")).unwrap().count();
    assert_eq!(frames, truth.len());
    assert!(frames > 10, "{frames} frames");

    let tracked = d.join("tracked");
    let o = pamkit(&[
        "video",
        "track",
        arg(&synth.join("frames")),
        "--markers",
        arg(&synth.join("markers.toml")),
        "--fps",
        "60",
        "--out",
        arg(&tracked),
    ]);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    let (_, flags) = rows(&tracked.join("flags.csv"));
    assert!(flags.is_empty(), "flagged: {flags:?}");
    let (h1, a) = rows(&tracked.join("tracks.csv"));
    let (h2, b) = rows(&synth.join("true_centroids.csv"));
    assert_eq!(h1, h2);
    assert_eq!(h1.len(), 2 + 2 * 10);
    assert_eq!((a.len(), b.len()), (frames, frames));
    let mut sums: HashMap<String, (f64, usize)> = HashMap::new();
    for (ra, rb) in a.iter().zip(&b) {
        assert_eq!(ra[0], rb[0]);
        for c in 2..h1.len() {
            let (x, y): (f64, f64) = (ra[c].parse().unwrap(), rb[c].parse().unwrap());
            let marker = h1[c].trim_end_matches("_u_px").trim_end_matches("_v_px").to_string();
            let e = sums.entry(marker).or_default();
            e.0 += (x - y).powi(2);
            e.1 += 1;
        }
    }
    assert_eq!(sums.len(), 10);
    for (m, (s, n)) in &sums {
        // Each centroid is two cells.
        let rms = (2.0 * s / *n as f64).sqrt();
        println!("{m}: {rms:.3} px RMS over {} frames", n / 2);
        assert!(rms < 0.25, "{m}: {rms} px RMS");
    }
}

#[test]
fn bad_options_are_refused_with_the_option_value_and_range() {
    let d = sandbox("bad");
    let out = d.join("out");
    for (args, needles) in [
        (vec!["--fps", "0"], vec!["--fps 0", "1 to", "frames/s"]),
        (vec!["--tilt", "95"], vec!["--tilt 95", "degrees"]),
        (vec!["--noise", "-1"], vec!["--noise -1", "0 to 50"]),
        (vec!["--blur", "9"], vec!["--blur 9", "0 to 5 px"]),
        (vec!["--boards", "500"], vec!["--boards 500", "0 to 200"]),
        (vec!["--duration", "-2 s"], vec!["--duration", "at most 2 s"]),
    ] {
        let mut all = vec!["video", "synth", "--out", arg(&out)];
        all.extend(&args);
        let o = pamkit(&all);
        let t = text(&o);
        assert!(!o.status.success(), "{args:?}: {t}");
        assert!(!t.contains("panicked"), "{args:?}: {t}");
        assert!(!out.exists(), "{args:?} made an output folder");
        for n in needles {
            assert!(t.contains(n), "{args:?}: expected {n:?} in: {t}");
        }
    }
}
