//! `pamkit video`: HSV marker tracking in a folder of frames or a video (through ffmpeg), with
//! a CSV of pixel positions, a CSV of flagged frames and QA overlays; and a synthetic marker
//! sequence with its true centroids and a matching markers file, to try the tracker on.

use crate::commands::video_kinematics::{self, KinematicsArgs};
use crate::commands::video_synth::{self, SynthJumpArgs};
use crate::output::{OutDir, write_atomic, write_csv_text};
use anyhow::{Context, Result, anyhow, bail};
use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use pamkit_vision::camera_file::{CameraFile, write_camera_toml};
use pamkit_vision::checkerboard::synth::reference_camera;
use pamkit_vision::frames::{DEFAULT_FPS, Frames};
use pamkit_vision::synth_video::{
    DEMO_GREEN_RGB, DEMO_MARKERS_TOML, DEMO_RED_RGB, PathFn, SynthMarker, VideoOptions, demo_pose, demo_shank_path_m,
    demo_torso_path_m, render_frame,
};
use pamkit_vision::track::overlay::draw_overlay;
use pamkit_vision::track::{TrackOptions, Tracker, read_markers};
use rayon::prelude::*;
use std::fmt::Write as _;
use std::path::PathBuf;

/// `pamkit video …`.
#[derive(Subcommand)]
pub enum VideoCommand {
    /// Track coloured markers through a folder of frames (PNG/JPEG, natural name order) or a
    /// video file (needs ffmpeg): tracks.csv, flags.csv and a QA overlay image every N frames.
    Track(TrackArgs),
    /// Render a short synthetic marker sequence (2 markers, known paths) with its true
    /// centroids and a matching markers.toml, to try `pamkit video track` on.
    SynthMarkers(SynthMarkersArgs),
    /// Render the built-in robot's simulated jump (10 markers, 2 per link) through the
    /// reference camera turned out of the robot's plane: PNG frames, markers.toml, the nominal
    /// and true camera files, the true kinematics and centroids, and checkerboard images.
    Synth(SynthJumpArgs),
    /// Joint angles and the torso's trajectory from tracked markers (thesis §5.2): the factor
    /// graph with the camera's pose and calibration, read with the projection model and with
    /// the planar assumption; kinematics.csv in `simulate`'s columns.
    Kinematics(KinematicsArgs),
}

/// `pamkit video track`.
#[derive(Args)]
pub struct TrackArgs {
    /// Folder of frames (.png, .jpg, .jpeg; natural name order) or a video file (read by ffmpeg).
    pub frames: PathBuf,
    /// The markers and their HSV windows (OpenCV units), a TOML file.
    #[arg(long)]
    pub markers: PathBuf,
    /// Capture rate (frames/s): frame k is at k/fps s. High-speed cameras often store a
    /// 30 fps playback rate in the file; give the rate the camera filmed at.
    #[arg(long, default_value_t = DEFAULT_FPS, allow_hyphen_values = true)]
    pub fps: f64,
    /// Write a QA overlay image every N frames (0: none).
    #[arg(long, default_value_t = 30)]
    pub qa_every: usize,
    /// Half-side of the search region around a marker's previous position (px).
    #[arg(long, default_value_t = 40.0, allow_hyphen_values = true)]
    pub roi: f64,
    /// Frame size of a video, WIDTHxHEIGHT px, when ffprobe is not installed.
    #[arg(long)]
    pub size: Option<String>,
    /// Output folder.
    #[arg(long, default_value = "pamkit-out/video-track", allow_hyphen_values = true)]
    pub out: PathBuf,
}

/// `pamkit video synth-markers`.
#[derive(Args)]
pub struct SynthMarkersArgs {
    /// Output folder.
    #[arg(long, default_value = "pamkit-out/video-synth", allow_hyphen_values = true)]
    pub out: PathBuf,
    /// Number of frames (at 240 fps).
    #[arg(long, default_value_t = 48)]
    pub frames: usize,
    /// Standard deviation of the image noise per channel (levels of 255).
    #[arg(long, default_value_t = 2.0, allow_hyphen_values = true)]
    pub noise: f64,
    /// Standard deviation of the blur (px).
    #[arg(long, default_value_t = 0.7, allow_hyphen_values = true)]
    pub blur: f64,
    /// Seed of the noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

/// Run `pamkit video …`.
pub fn run(c: &VideoCommand) -> Result<()> {
    match c {
        VideoCommand::Track(a) => run_track(a),
        VideoCommand::SynthMarkers(a) => run_synth(a),
        VideoCommand::Synth(a) => video_synth::run(a),
        VideoCommand::Kinematics(a) => video_kinematics::run(a),
    }
}

/// `WIDTHxHEIGHT` in pixels.
fn parse_size(s: &str) -> Result<(u32, u32)> {
    let bad = || anyhow!("--size {s:?}: expected WIDTHxHEIGHT in pixels, e.g. 1280x720");
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let w: u32 = w.trim().parse().map_err(|_| bad())?;
    let h: u32 = h.trim().parse().map_err(|_| bad())?;
    if w == 0 || h == 0 || w > 1 << 16 || h > 1 << 16 {
        return Err(bad());
    }
    Ok((w, h))
}

/// A CSV cell of text: quoted when it holds a comma, a quote or a line break.
fn text_cell(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn progress(len: Option<usize>) -> ProgressBar {
    match len {
        Some(n) => {
            let pb = ProgressBar::new(n as u64);
            pb.set_style(
                ProgressStyle::with_template("tracking [{bar:40}] {pos}/{len} frames, ETA {eta}")
                    .unwrap_or_else(|_| ProgressStyle::default_bar())
                    .progress_chars("=> "),
            );
            pb
        }
        None => {
            let pb = ProgressBar::new_spinner();
            pb.set_style(
                ProgressStyle::with_template("tracking {spinner} {pos} frames")
                    .unwrap_or_else(|_| ProgressStyle::default_spinner()),
            );
            pb
        }
    }
}

/// Run `pamkit video track`.
fn run_track(a: &TrackArgs) -> Result<()> {
    if !(a.roi.is_finite() && a.roi >= 2.0) {
        bail!("--roi {}: expected a half-side of at least 2 px", a.roi);
    }
    let size = a.size.as_deref().map(parse_size).transpose()?;
    let markers = read_markers(&a.markers).map_err(|e| anyhow!("--markers: {e}"))?;
    let mut frames = Frames::open(&a.frames, a.fps, size).map_err(|e| anyhow!("FRAMES: {e}"))?;
    let out = OutDir::create("--out", &a.out)?;
    let mut tracker = Tracker::new(markers, TrackOptions { roi_half_px: a.roi });
    let names: Vec<String> = tracker.markers().iter().map(|m| m.name.clone()).collect();
    let mut tracks = String::from("frame,time_s");
    for n in &names {
        let _ = write!(tracks, ",{n}_u_px,{n}_v_px");
    }
    tracks.push('\n');
    let mut flags = String::from("frame,marker,reason\n");
    let mut tracked = vec![0usize; names.len()];
    let (mut n_frames, mut n_flags, mut last_time_s) = (0usize, 0usize, 0.0);
    let mut qa = Vec::new();
    let pb = progress(frames.len_hint());
    loop {
        let batch = frames.next_batch(32).map_err(|e| anyhow!("FRAMES: {e}"))?;
        if batch.is_empty() {
            break;
        }
        let result = tracker.track_batch(&batch);
        for (f, t) in batch.iter().zip(&result) {
            let _ = write!(tracks, "{},{:.6}", t.index, t.time_s);
            for (k, m) in t.markers.iter().enumerate() {
                match (m.centroid_px, &m.flag) {
                    (Some([u, v]), _) => {
                        tracked[k] += 1;
                        let _ = write!(tracks, ",{u:.4},{v:.4}");
                    }
                    (None, flag) => {
                        tracks.push_str(",,");
                        n_flags += 1;
                        let reason = flag.as_deref().unwrap_or("dropped");
                        let _ = writeln!(flags, "{},{},{}", t.index, names[k], text_cell(reason));
                    }
                }
            }
            tracks.push('\n');
            if a.qa_every > 0 && t.index % a.qa_every == 0 {
                let name = format!("qa_{:04}.png", t.index);
                draw_overlay(&f.image, t)
                    .save(out.path(&name))
                    .with_context(|| format!("cannot write {}", out.final_path(&name).display()))?;
                qa.push(name);
            }
            n_frames += 1;
            last_time_s = t.time_s;
        }
        pb.inc(batch.len() as u64);
    }
    pb.finish_and_clear();
    write_csv_text(&out.path("tracks.csv"), &tracks)?;
    write_atomic(&out.path("flags.csv"), flags.as_bytes())?;
    out.commit()?;

    let (w, h) = frames.size_px().unwrap_or((0, 0));
    println!("{n_frames} frames, {w}x{h} px, at {} fps ({:.3} s)", a.fps, last_time_s);
    let width = names.iter().map(String::len).max().unwrap_or(0);
    for (k, m) in tracker.markers().iter().enumerate() {
        println!(
            "  {:<width$}  on {:<10} tracked in {} of {n_frames} frames",
            m.name, m.link, tracked[k]
        );
    }
    println!("{n_flags} markers flagged and dropped (see flags.csv)");
    let qa_text = match qa.as_slice() {
        [] => String::new(),
        [one] => format!(", {one}"),
        [first, .., last] => format!(", {first} … {last} ({} QA images)", qa.len()),
    };
    println!("wrote {}/tracks.csv, flags.csv{qa_text}", a.out.display());
    Ok(())
}

/// Run `pamkit video synth-markers`.
fn run_synth(a: &SynthMarkersArgs) -> Result<()> {
    if a.frames == 0 || a.frames > 10_000 {
        bail!("--frames {}: expected 1 to 10000 frames", a.frames);
    }
    if !(a.noise.is_finite() && (0.0..=50.0).contains(&a.noise)) {
        bail!("--noise {}: expected 0 to 50 levels", a.noise);
    }
    if !(a.blur.is_finite() && (0.0..=5.0).contains(&a.blur)) {
        bail!("--blur {}: expected 0 to 5 px", a.blur);
    }
    let cam = reference_camera();
    let pose = demo_pose();
    let torso: &PathFn = &demo_torso_path_m;
    let shank: &PathFn = &demo_shank_path_m;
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
        noise_sigma: a.noise,
        blur_sigma_px: a.blur,
        ..VideoOptions::default()
    };
    let out = OutDir::create("--out", &a.out)?;
    let rows: Vec<Result<String>> = (0..a.frames)
        .into_par_iter()
        .map(|k| {
            let f = render_frame(&cam, &pose, &markers, &opts, k, a.seed.wrapping_add(k as u64))
                .map_err(|e| anyhow!("frame {k}: {e}"))?;
            let name = format!("frame_{k:04}.png");
            f.image
                .save(out.path(&name))
                .with_context(|| format!("cannot write {}", out.final_path(&name).display()))?;
            let mut row = format!("{k},{:.6}", k as f64 / opts.fps);
            for c in &f.centroids_px {
                match c {
                    Some([u, v]) => {
                        let _ = write!(row, ",{u:.4},{v:.4}");
                    }
                    None => row.push_str(",,"),
                }
            }
            row.push('\n');
            Ok(row)
        })
        .collect();
    let mut csv = String::from("frame,time_s,torso_a_u_px,torso_a_v_px,shank_a_u_px,shank_a_v_px\n");
    for r in rows {
        csv.push_str(&r?);
    }
    write_csv_text(&out.path("true_centroids.csv"), &csv)?;
    write_atomic(&out.path("markers.toml"), DEMO_MARKERS_TOML.as_bytes())?;
    write_camera_toml(&out.path("true_camera.toml"), &CameraFile::new(&cam, None))?;
    out.commit()?;
    println!(
        "{} frames of 2 markers (torso_a red, shank_a green; {} mm radius), {}x{} px at {} fps, noise {} levels, blur {} px",
        a.frames,
        opts.radius_m * 1e3,
        cam.width_px,
        cam.height_px,
        opts.fps,
        a.noise,
        a.blur
    );
    println!(
        "wrote {}/frame_0000.png … frame_{:04}.png, true_centroids.csv, markers.toml, true_camera.toml",
        a.out.display(),
        a.frames - 1
    );
    Ok(())
}
