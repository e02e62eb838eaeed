//! Tracking on synthetic marker video: accuracy against the true centroids, and flags for
//! ambiguous and missing markers.

use super::*;
use crate::checkerboard::synth::reference_camera;
use crate::frames::Frame;
use crate::synth_video::*;
use nalgebra::Vector3;

fn specs() -> Vec<MarkerSpec> {
    parse_markers(DEMO_MARKERS_TOML).unwrap()
}

fn frames_of(s: &[SynthFrame]) -> Vec<Frame> {
    s.iter()
        .enumerate()
        .map(|(k, f)| Frame {
            index: k,
            time_s: k as f64 / 240.0,
            image: f.image.clone(),
        })
        .collect()
}

/// RMS distance (px) between tracked and true centroids, and how many were compared.
pub(crate) fn rms_px(tracks: &[FrameTrack], truth: &[SynthFrame]) -> (f64, usize) {
    let (mut s, mut n) = (0.0, 0);
    for (t, f) in tracks.iter().zip(truth) {
        for (m, c) in t.markers.iter().zip(&f.centroids_px) {
            let (Some(a), Some(b)) = (m.centroid_px, c) else {
                continue;
            };
            s += (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2);
            n += 1;
        }
    }
    ((s / n.max(1) as f64).sqrt(), n)
}

#[test]
fn tracks_noisy_blurred_markers_within_a_quarter_pixel_rms() {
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
    let opts = VideoOptions {
        noise_sigma: 3.0,
        blur_sigma_px: 1.0,
        ..VideoOptions::default()
    };
    let video = render_video(&cam, &demo_pose(), &markers, &opts, 24, 7).unwrap();
    let mut tracker = Tracker::new(specs(), TrackOptions::default());
    let tracks = tracker.track_batch(&frames_of(&video));
    for t in &tracks {
        for m in &t.markers {
            assert!(m.flag.is_none(), "frame {}: {:?}", t.index, m.flag);
        }
    }
    let (rms, n) = rms_px(&tracks, &video);
    assert_eq!(n, 48);
    eprintln!("tracking rms {rms:.4} px over {n} centroids");
    assert!(rms < 0.25, "rms {rms} px");
    // Later frames search a ROI around the previous position.
    assert!(tracks[0].markers[0].roi.is_none());
    assert!(tracks[1].markers[0].roi.is_some());
}

#[test]
fn two_blobs_of_one_colour_are_flagged_and_dropped() {
    let cam = reference_camera();
    let torso: &(dyn Fn(f64) -> Vector3<f64> + Sync) = &demo_torso_path_m;
    let shank: &(dyn Fn(f64) -> Vector3<f64> + Sync) = &demo_shank_path_m;
    // A second red blob 6 cm (≈ 24 px) from torso_a: inside its ROI.
    let twin = |t: f64| demo_torso_path_m(t) + Vector3::new(0.0, 0.0, 0.06);
    let twin: &(dyn Fn(f64) -> Vector3<f64> + Sync) = &twin;
    let one = [
        SynthMarker {
            rgb: DEMO_RED_RGB,
            path_m: torso,
        },
        SynthMarker {
            rgb: DEMO_GREEN_RGB,
            path_m: shank,
        },
    ];
    let two = [
        SynthMarker {
            rgb: DEMO_RED_RGB,
            path_m: torso,
        },
        SynthMarker {
            rgb: DEMO_RED_RGB,
            path_m: twin,
        },
        SynthMarker {
            rgb: DEMO_GREEN_RGB,
            path_m: shank,
        },
    ];
    let o = VideoOptions::default();
    let pose = demo_pose();
    let frames: Vec<SynthFrame> = (0..4)
        .map(|k| render_frame(&cam, &pose, if k == 2 { &two } else { &one }, &o, k, k as u64).unwrap())
        .collect();
    let mut tracker = Tracker::new(specs(), TrackOptions::default());
    let t = tracker.track_batch(&frames_of(&frames));
    let flag = t[2].markers[0].flag.as_deref().unwrap_or("");
    assert!(
        flag.starts_with("ambiguous: 2 blobs of its colour in the ROI"),
        "{flag}"
    );
    assert_eq!(t[2].markers[0].centroid_px, None);
    // The other marker is unaffected; the dropped one is found again (whole frame) next frame.
    assert!(t[2].markers[1].flag.is_none());
    assert!(t[3].markers[0].roi.is_none() && t[3].markers[0].centroid_px.is_some());
    // In the first frame (whole-frame search) two blobs are ambiguous too.
    let f0 = render_frame(&cam, &pose, &two, &o, 0, 1).unwrap();
    let mut tracker = Tracker::new(specs(), TrackOptions::default());
    let t = tracker.track_batch(&frames_of(&[f0]));
    let flag = t[0].markers[0].flag.as_deref().unwrap_or("");
    assert!(
        flag.starts_with("ambiguous: 2 blobs of its colour in the whole frame"),
        "{flag}"
    );
}

#[test]
fn a_missing_marker_is_flagged() {
    let cam = reference_camera();
    let torso: &(dyn Fn(f64) -> Vector3<f64> + Sync) = &demo_torso_path_m;
    let shank: &(dyn Fn(f64) -> Vector3<f64> + Sync) = &demo_shank_path_m;
    let both = [
        SynthMarker {
            rgb: DEMO_RED_RGB,
            path_m: torso,
        },
        SynthMarker {
            rgb: DEMO_GREEN_RGB,
            path_m: shank,
        },
    ];
    let green_only = [SynthMarker {
        rgb: DEMO_GREEN_RGB,
        path_m: shank,
    }];
    let o = VideoOptions::default();
    let pose = demo_pose();
    let frames: Vec<SynthFrame> = (0..3)
        .map(|k| render_frame(&cam, &pose, if k == 1 { &green_only } else { &both }, &o, k, 3).unwrap())
        .collect();
    let mut tracker = Tracker::new(specs(), TrackOptions::default());
    let t = tracker.track_batch(&frames_of(&frames));
    let flag = t[1].markers[0].flag.as_deref().unwrap_or("");
    assert!(flag.starts_with("missing: no blob of its colour in the ROI"), "{flag}");
    assert_eq!(t[1].markers[0].centroid_px, None);
    assert!(t[1].markers[1].centroid_px.is_some());
    assert!(t[2].markers[0].centroid_px.is_some());
}

#[test]
fn red_is_found_on_both_sides_of_the_hue_wrap() {
    let cam = reference_camera();
    let torso: &(dyn Fn(f64) -> Vector3<f64> + Sync) = &demo_torso_path_m;
    let o = VideoOptions::default();
    // Hue ≈ 177 (blue above green) and ≈ 3 (green above blue): both in h = [170, 10].
    for rgb in [[220, 40, 60], [220, 60, 40]] {
        let m = [SynthMarker { rgb, path_m: torso }];
        let f = render_frame(&cam, &demo_pose(), &m, &o, 0, 5).unwrap();
        let mut tracker = Tracker::new(specs(), TrackOptions::default());
        let t = tracker.track_batch(&frames_of(std::slice::from_ref(&f)));
        let (got, truth) = (t[0].markers[0].centroid_px.unwrap(), f.centroids_px[0].unwrap());
        assert!(
            (got[0] - truth[0]).hypot(got[1] - truth[1]) < 0.3,
            "{rgb:?}: {got:?} vs {truth:?}"
        );
        // The green marker's window finds nothing.
        assert!(t[0].markers[1].flag.as_deref().unwrap_or("").starts_with("missing"));
    }
}

#[test]
fn blobs_outside_the_area_limits_are_not_candidates() {
    let cam = reference_camera();
    let torso: &(dyn Fn(f64) -> Vector3<f64> + Sync) = &demo_torso_path_m;
    let m = [SynthMarker {
        rgb: DEMO_RED_RGB,
        path_m: torso,
    }];
    let f = render_frame(&cam, &demo_pose(), &m, &VideoOptions::default(), 0, 5).unwrap();
    let mut s = specs();
    s[0].max_area_px = 20;
    let mut tracker = Tracker::new(s, TrackOptions::default());
    let t = tracker.track_batch(&frames_of(&[f]));
    assert!(t[0].markers[0].flag.as_deref().unwrap_or("").starts_with("missing"));
}

#[test]
fn overlay_draws_on_a_copy() {
    let cam = reference_camera();
    let torso: &(dyn Fn(f64) -> Vector3<f64> + Sync) = &demo_torso_path_m;
    let m = [SynthMarker {
        rgb: DEMO_RED_RGB,
        path_m: torso,
    }];
    let o = VideoOptions::default();
    let v = render_video(&cam, &demo_pose(), &m, &o, 2, 1).unwrap();
    let mut tracker = Tracker::new(specs(), TrackOptions::default());
    let t = tracker.track_batch(&frames_of(&v));
    let img = overlay::draw_overlay(&v[1].image, &t[1]);
    let [u, v1] = t[1].markers[0].centroid_px.unwrap();
    assert_eq!(img.get_pixel(u.round() as u32, v1.round() as u32).0, [255, 230, 0]);
    assert_ne!(img, v[1].image);
}
