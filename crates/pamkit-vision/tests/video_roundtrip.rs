//! A synthetic marker sequence written as PNG frames, encoded by ffmpeg into a lossless video
//! (FFV1 in Matroska), read back through `frames` (ffprobe for the size, ffmpeg piping raw RGB)
//! and tracked within 0.25 px RMS of the truth. Skipped, saying so, when ffmpeg is not on PATH,
//! unless `PAMKIT_REQUIRE_FFMPEG=1` (set by `.ci/run`), which makes that a failure.

use nalgebra::Vector3;
use pamkit_vision::checkerboard::synth::reference_camera;
use pamkit_vision::frames::Frames;
use pamkit_vision::synth_video::*;
use pamkit_vision::track::{TrackOptions, Tracker, parse_markers};
use std::process::Command;

fn have_ffmpeg() -> bool {
    let ok = |p: &str| {
        Command::new(p)
            .arg("-version")
            .output()
            .is_ok_and(|o| o.status.success())
    };
    ok("ffmpeg") && ok("ffprobe")
}

#[test]
fn ffv1_video_round_trips_and_tracks_within_a_quarter_pixel() {
    if !have_ffmpeg() {
        assert!(
            std::env::var("PAMKIT_REQUIRE_FFMPEG").as_deref() != Ok("1"),
            "PAMKIT_REQUIRE_FFMPEG=1 but ffmpeg/ffprobe are not on PATH"
        );
        eprintln!("skipped: ffmpeg and ffprobe are not on PATH (install ffmpeg to run this test)");
        return;
    }
    let dir = std::env::temp_dir().join(format!("pamkit-video-roundtrip-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let cam = reference_camera();
    let torso: &(dyn Fn(f64) -> Vector3<f64> + Sync) = &demo_torso_path_m;
    let shank: &(dyn Fn(f64) -> Vector3<f64> + Sync) = &demo_shank_path_m;
    let markers = [
        SynthMarker {
            rgb: DEMO_RED_RGB,
            path_m: torso,
        },
        SynthMarker {
            rgb: DEMO_GREEN_RGB,
            path_m: shank,
        },
    ];
    let opts = VideoOptions::default();
    let n = 16;
    let video = render_video(&cam, &demo_pose(), &markers, &opts, n, 11).unwrap();
    for (k, f) in video.iter().enumerate() {
        f.image.save(dir.join(format!("frame_{k:03}.png"))).unwrap();
    }
    let mkv = dir.join("markers.mkv");
    let o = Command::new("ffmpeg")
        .args(["-nostdin", "-v", "error", "-y", "-framerate", "30", "-i"])
        .arg(dir.join("frame_%03d.png"))
        .args(["-c:v", "ffv1"])
        .arg(&mkv)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    // Read back at the capture rate (240 fps), not the file's 30 fps playback rate.
    let mut frames = Frames::open(&mkv, 240.0, None).unwrap();
    assert_eq!(frames.size_px(), Some((640, 480)));
    let mut tracker = Tracker::new(parse_markers(DEMO_MARKERS_TOML).unwrap(), TrackOptions::default());
    let mut tracks = Vec::new();
    let mut read = 0;
    loop {
        let batch = frames.next_batch(5).unwrap();
        if batch.is_empty() {
            break;
        }
        for f in &batch {
            // Lossless: the decoded frame is the PNG that was encoded.
            assert_eq!(f.image, video[f.index].image, "frame {}", f.index);
            assert!((f.time_s - f.index as f64 / 240.0).abs() < 1e-12);
        }
        read += batch.len();
        tracks.extend(tracker.track_batch(&batch));
    }
    assert_eq!(read, n);
    let (mut s, mut m) = (0.0, 0);
    for (t, f) in tracks.iter().zip(&video) {
        for (mk, c) in t.markers.iter().zip(&f.centroids_px) {
            assert!(mk.flag.is_none(), "frame {}: {:?}", t.index, mk.flag);
            let (a, b) = (mk.centroid_px.unwrap(), c.unwrap());
            s += (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2);
            m += 1;
        }
    }
    let rms = (s / m as f64).sqrt();
    eprintln!("ffv1 round trip: {n} frames, tracking rms {rms:.4} px over {m} centroids");
    assert!(rms < 0.25, "rms {rms} px");

    // The PNG folder reads the same, in natural order.
    let mut from_dir = Frames::open(&dir, 240.0, None).unwrap();
    assert_eq!(from_dir.len_hint(), Some(n));
    let first = from_dir.next_batch(3).unwrap();
    assert_eq!(first[2].image, video[2].image);
    let _ = std::fs::remove_dir_all(&dir);
}
