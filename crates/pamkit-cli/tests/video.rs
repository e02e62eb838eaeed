//! `pamkit video`: the synthetic marker sequence tracked through the real binary within
//! 0.25 px RMS of its true centroids (issue 17's tracking bound), a marker that is not in the
//! frames flagged in flags.csv with empty cells in tracks.csv, bad markers files and a missing
//! ffmpeg refused with clear errors, and (when ffmpeg is installed) a video file tracked.

use std::path::{Path, PathBuf};
use std::process::Command;

mod common;
use common::{pamkit_in as pamkit, text};

/// A fresh, empty folder for one test.
fn sandbox(name: &str) -> PathBuf {
    common::sandbox("video", name)
}

/// `args` must fail with exit 2, no panic, no `out` folder, and an error containing every needle.
fn refused(dir: &Path, args: &[&str], needles: &[&str]) {
    let o = pamkit(dir, args);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {t}");
    assert!(!t.contains("panicked"), "{args:?}: {t}");
    assert!(!dir.join("out").exists(), "{args:?} made an output folder");
    for n in needles {
        assert!(t.contains(n), "{args:?}: expected {n:?} in: {t}");
    }
}

/// A CSV file's rows (after the header) as cells.
fn rows(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let t = std::fs::read_to_string(path).unwrap();
    let mut lines = t.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    (
        header,
        lines.map(|l| l.split(',').map(String::from).collect()).collect(),
    )
}

/// RMS (px) of tracks.csv against true_centroids.csv over the columns u/v of both markers.
fn rms_px(tracks: &Path, truth: &Path) -> (f64, usize) {
    let (h1, a) = rows(tracks);
    let (h2, b) = rows(truth);
    assert_eq!(h1, h2);
    assert_eq!(a.len(), b.len());
    let (mut s, mut n) = (0.0, 0);
    for (ra, rb) in a.iter().zip(&b) {
        assert_eq!(ra[0], rb[0]);
        for c in 2..ra.len() {
            let (x, y): (f64, f64) = (ra[c].parse().unwrap(), rb[c].parse().unwrap());
            s += (x - y).powi(2);
            n += 1;
        }
    }
    // Each centroid is two cells.
    ((2.0 * s / n as f64).sqrt(), n / 2)
}

#[test]
fn synthetic_markers_track_within_a_quarter_pixel_rms() {
    let d = sandbox("track");
    let o = pamkit(&d, &["video", "synth-markers", "--out", "synth"]);
    assert!(o.status.success(), "{}", text(&o));
    let o = pamkit(
        &d,
        &[
            "video",
            "track",
            "synth",
            "--markers",
            "synth/markers.toml",
            "--qa-every",
            "16",
            "--out",
            "out",
        ],
    );
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("48 frames, 640x480 px, at 240 fps (0.196 s)"), "{t}");
    assert!(t.contains("0 markers flagged"), "{t}");
    let (rms, n) = rms_px(&d.join("out/tracks.csv"), &d.join("synth/true_centroids.csv"));
    eprintln!("CLI tracking rms {rms:.4} px over {n} centroids");
    assert_eq!(n, 96);
    assert!(rms < 0.25, "rms {rms} px");
    for q in ["qa_0000.png", "qa_0016.png", "qa_0032.png"] {
        assert!(d.join("out").join(q).is_file(), "{q}");
    }
    assert_eq!(
        std::fs::read_to_string(d.join("out/flags.csv")).unwrap(),
        "frame,marker,reason\n"
    );
    // No staging folder is left behind.
    let left: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with('.'))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn a_marker_not_in_the_frames_is_flagged_with_empty_cells() {
    let d = sandbox("missing");
    let o = pamkit(&d, &["video", "synth-markers", "--out", "synth", "--frames", "6"]);
    assert!(o.status.success(), "{}", text(&o));
    let mut m = std::fs::read_to_string(d.join("synth/markers.toml")).unwrap();
    m.push_str("\n[[marker]]\nname = \"blue\"\nlink = \"thigh_r\"\nh = [100, 130]\ns = [100, 255]\nv = [60, 255]\n");
    std::fs::write(d.join("markers.toml"), m).unwrap();
    let o = pamkit(
        &d,
        &["video", "track", "synth", "--markers", "markers.toml", "--out", "out"],
    );
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(
        t.contains("tracked in 0 of 6 frames") && t.contains("6 markers flagged"),
        "{t}"
    );
    let (h, r) = rows(&d.join("out/tracks.csv"));
    assert_eq!(h[6..], ["blue_u_px", "blue_v_px"]);
    assert!(
        r.iter()
            .all(|row| row[6].is_empty() && row[7].is_empty() && !row[2].is_empty())
    );
    let flags = std::fs::read_to_string(d.join("out/flags.csv")).unwrap();
    assert_eq!(flags.lines().count(), 7, "{flags}");
    assert!(
        flags.contains("\n0,blue,missing: no blob of its colour in the whole frame\n"),
        "{flags}"
    );
}

#[test]
fn bad_markers_files_are_refused_naming_file_key_value_and_range() {
    let d = sandbox("bad");
    let o = pamkit(&d, &["video", "synth-markers", "--out", "synth", "--frames", "2"]);
    assert!(o.status.success(), "{}", text(&o));
    let good = std::fs::read_to_string(d.join("synth/markers.toml")).unwrap();
    std::fs::write(d.join("no_s.toml"), good.replacen("s = [100, 255]\n", "", 1)).unwrap();
    refused(
        &d,
        &["video", "track", "synth", "--markers", "no_s.toml", "--out", "out"],
        &["no_s.toml", "marker[0]", "missing key `s`", "saturation in 0 to 255"],
    );
    std::fs::write(d.join("hue.toml"), good.replace("h = [55, 85]", "h = [55, 185]")).unwrap();
    refused(
        &d,
        &["video", "track", "synth", "--markers", "hue.toml", "--out", "out"],
        &["hue.toml", "marker[1].h = [55, 185]", "hue in 0 to 180"],
    );
    std::fs::write(d.join("broken.toml"), "[[marker]\n").unwrap();
    refused(
        &d,
        &["video", "track", "synth", "--markers", "broken.toml", "--out", "out"],
        &["broken.toml", "not valid TOML"],
    );
    refused(
        &d,
        &["video", "track", "synth", "--markers", "absent.toml", "--out", "out"],
        &["absent.toml", "cannot read"],
    );
    refused(
        &d,
        &[
            "video",
            "track",
            "nowhere",
            "--markers",
            "synth/markers.toml",
            "--out",
            "out",
        ],
        &["nowhere", "no such folder or video file"],
    );
    refused(
        &d,
        &[
            "video",
            "track",
            "synth",
            "--markers",
            "synth/markers.toml",
            "--fps",
            "0",
            "--out",
            "out",
        ],
        &["--fps 0", "above 0 frames/s"],
    );
    refused(
        &d,
        &[
            "video",
            "track",
            "synth",
            "--markers",
            "synth/markers.toml",
            "--size",
            "big",
            "--out",
            "out",
        ],
        &["--size \"big\"", "WIDTHxHEIGHT"],
    );
}

#[test]
fn a_video_without_ffmpeg_names_the_missing_tool() {
    let d = sandbox("noffmpeg");
    std::fs::write(d.join("clip.mp4"), b"not really a video").unwrap();
    std::fs::write(
        d.join("markers.toml"),
        "[[marker]]\nname = \"a\"\nlink = \"torso\"\nh = [170, 10]\ns = [100, 255]\nv = [80, 255]\n",
    )
    .unwrap();
    let empty = d.join("empty-path");
    std::fs::create_dir_all(&empty).unwrap();
    for (extra, needle) in [
        (&[][..], "ffprobe is not installed"),
        (
            &["--size", "640x480"][..],
            "needs the `ffmpeg` command-line tool, which is not installed",
        ),
    ] {
        let mut args = vec![
            "video",
            "track",
            "clip.mp4",
            "--markers",
            "markers.toml",
            "--out",
            "out",
        ];
        args.extend_from_slice(extra);
        let o = Command::new(env!("CARGO_BIN_EXE_pamkit"))
            .current_dir(&d)
            .env("PATH", &empty)
            .args(&args)
            .output()
            .unwrap();
        let t = text(&o);
        assert_eq!(o.status.code(), Some(2), "{t}");
        assert!(t.contains("clip.mp4") && t.contains(needle), "{t}");
        assert!(!d.join("out").exists());
    }
}

#[test]
fn a_video_file_is_tracked_at_the_capture_rate() {
    let ok = |p: &str| {
        Command::new(p)
            .arg("-version")
            .output()
            .is_ok_and(|o| o.status.success())
    };
    if !(ok("ffmpeg") && ok("ffprobe")) {
        assert!(
            std::env::var("PAMKIT_REQUIRE_FFMPEG").as_deref() != Ok("1"),
            "PAMKIT_REQUIRE_FFMPEG=1 but ffmpeg/ffprobe are not on PATH"
        );
        eprintln!("skipped: ffmpeg and ffprobe are not on PATH (install ffmpeg to run this test)");
        return;
    }
    let d = sandbox("ffmpeg");
    let o = pamkit(&d, &["video", "synth-markers", "--out", "synth", "--frames", "12"]);
    assert!(o.status.success(), "{}", text(&o));
    let o = Command::new("ffmpeg")
        .current_dir(&d)
        .args([
            "-nostdin",
            "-v",
            "error",
            "-framerate",
            "30",
            "-i",
            "synth/frame_%04d.png",
            "-c:v",
            "ffv1",
            "clip.mkv",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = pamkit(
        &d,
        &[
            "video",
            "track",
            "clip.mkv",
            "--markers",
            "synth/markers.toml",
            "--out",
            "out",
        ],
    );
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("12 frames, 640x480 px, at 240 fps (0.046 s)"), "{t}");
    let (rms, n) = rms_px(&d.join("out/tracks.csv"), &d.join("synth/true_centroids.csv"));
    eprintln!("CLI video tracking rms {rms:.4} px over {n} centroids");
    assert!(n == 24 && rms < 0.25, "rms {rms} px over {n}");
}
