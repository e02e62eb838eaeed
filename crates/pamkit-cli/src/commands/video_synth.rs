//! `pamkit video synth`: the built-in robot's simulated jump seen by the reference camera
//! (distortion, blur, noise) as PNG frames, with its markers file, the nominal and the true
//! camera files, the true kinematics and centroids, and a checkerboard image set through the
//! same camera — a test set for marker-based kinematics.

use crate::commands::simulate::{SimulateArgs, build_job};
use crate::output::{OutDir, write_atomic, write_csv_text};
use anyhow::{Context, Result, anyhow, bail};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use pamkit::units::{self, Dimension};
use pamkit_vision::camera_file::{CameraFile, write_camera_toml};
use pamkit_vision::checkerboard::Board;
use pamkit_vision::checkerboard::synth::{RenderOptions, reference_camera, render, view_poses};
use pamkit_vision::synth_jump::{
    DEFAULT_TILT_DEG, JumpScene, MAX_DURATION_S, MAX_FPS, MAX_TILT_DEG, centroids_csv, markers_toml, nominal_placement,
    simulate_job, simulate_jump, standard_layout, true_placement,
};
use pamkit_vision::synth_video::VideoOptions;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// Largest number of checkerboard images.
const MAX_BOARDS: usize = 200;

/// `pamkit video synth`.
#[derive(Args)]
pub struct SynthJumpArgs {
    /// Output folder: frames/, boards/, markers.toml, camera.toml, true_camera.toml,
    /// truth.csv, true_centroids.csv.
    #[arg(long, default_value = "pamkit-out/video-synth-jump", allow_hyphen_values = true)]
    pub out: PathBuf,
    /// Capture rate (frames/s): frame k is at k/fps s.
    #[arg(long, default_value_t = 240.0, allow_hyphen_values = true)]
    pub fps: f64,
    /// The true camera's turn out of the robot's plane (degrees, about the vertical); the
    /// nominal camera (camera.toml) looks straight at the plane.
    #[arg(long, default_value_t = DEFAULT_TILT_DEG, allow_hyphen_values = true)]
    pub tilt: f64,
    /// Standard deviation of the image noise per channel (levels of 255).
    #[arg(long, default_value_t = 2.0, allow_hyphen_values = true)]
    pub noise: f64,
    /// Standard deviation of the blur (px).
    #[arg(long, default_value_t = 0.7, allow_hyphen_values = true)]
    pub blur: f64,
    /// Seed of the noise and the board poses.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Number of checkerboard images (9x6 inner corners, 25 mm squares) through the same
    /// camera (0: none).
    #[arg(long, default_value_t = 12)]
    pub boards: usize,
    /// Length of the video, e.g. "0.3 s" (default: to the apex of the jump).
    #[arg(long, allow_hyphen_values = true)]
    pub duration: Option<String>,
    /// Actuation file of the robot filmed (default: the built-in one), e.g. the robot an
    /// emulated run played, so its video and its pressure log show the same jump.
    #[arg(long)]
    pub actuation: Option<PathBuf>,
    /// Valve schedule fired (a `[valves]` TOML such as `pamkit plan`'s schedule.toml; default:
    /// the built-in scenario's valves).
    #[arg(long)]
    pub schedule: Option<PathBuf>,
}

/// Run `pamkit video synth`.
pub fn run(a: &SynthJumpArgs) -> Result<()> {
    if !(a.fps.is_finite() && (1.0..=MAX_FPS).contains(&a.fps)) {
        bail!("--fps {}: expected a capture rate of 1 to {MAX_FPS} frames/s", a.fps);
    }
    if !(a.tilt.is_finite() && a.tilt.abs() <= MAX_TILT_DEG) {
        bail!(
            "--tilt {}: expected −{MAX_TILT_DEG} to {MAX_TILT_DEG} degrees (beyond, markers leave the image)",
            a.tilt
        );
    }
    if !(a.noise.is_finite() && (0.0..=50.0).contains(&a.noise)) {
        bail!("--noise {}: expected 0 to 50 levels of 255", a.noise);
    }
    if !(a.blur.is_finite() && (0.0..=5.0).contains(&a.blur)) {
        bail!("--blur {}: expected 0 to 5 px", a.blur);
    }
    if a.boards > MAX_BOARDS {
        bail!("--boards {}: expected 0 to {MAX_BOARDS} images", a.boards);
    }
    let duration_s = match &a.duration {
        None => None,
        Some(s) => {
            let d = units::parse(s, Dimension::Time).map_err(|e| anyhow!("--duration: {e}"))?;
            if !(d.is_finite() && d > 0.0 && d <= MAX_DURATION_S) {
                bail!("--duration {s:?}: expected above 0 s and at most {MAX_DURATION_S} s");
            }
            Some(d)
        }
    };

    let layout = standard_layout();
    let motion = if a.actuation.is_none() && a.schedule.is_none() {
        simulate_jump(&layout, a.fps, duration_s).map_err(|e| anyhow!("{e}"))?
    } else {
        let job = build_job(&SimulateArgs {
            robot: None,
            scenario: None,
            valves: None,
            schedule: a.schedule.clone(),
            source: None,
            actuation: a.actuation.clone(),
            out: a.out.clone(),
            force: true,
            end: None,
            time_limit: None,
        })?;
        simulate_job(&job, &layout, a.fps, duration_s).map_err(|e| anyhow!("{e}"))?
    };
    let cam = reference_camera();
    let nominal = nominal_placement();
    let truth = true_placement(a.tilt).map_err(|e| anyhow!("--tilt: {e}"))?;
    let opts = VideoOptions {
        fps: a.fps,
        noise_sigma: a.noise,
        blur_sigma_px: a.blur,
        ..VideoOptions::default()
    };
    let scene = JumpScene::new(&motion, &layout, &cam, &truth, &opts).map_err(|e| anyhow!("{e}"))?;
    let n = scene.frames();
    refuse_stale(&a.out, "frames", "frame_", 4, n)?;
    let board = Board::new(9, 6, 0.025).map_err(|e| anyhow!("board: {e}"))?;
    let poses = view_poses(&cam, &board, a.boards, a.seed);
    if poses.len() < a.boards {
        bail!(
            "--boards {}: only {} board views fit in the {}x{} px image",
            a.boards,
            poses.len(),
            cam.width_px,
            cam.height_px
        );
    }

    refuse_stale(&a.out, "boards", "board_", 2, poses.len())?;
    let out = OutDir::create("--out", &a.out)?;
    for dir in ["frames", "boards"] {
        std::fs::create_dir_all(out.path(dir))
            .with_context(|| format!("cannot create folder {}", out.final_path(dir).display()))?;
    }
    let pb = bar(n as u64, "rendering", "frames");
    let centroids: Vec<Result<Vec<Option<[f64; 2]>>>> = (0..n)
        .into_par_iter()
        .map(|k| {
            let f = scene.render(k, a.seed).map_err(|e| anyhow!("{e}"))?;
            let name = format!("frames/frame_{k:04}.png");
            f.image
                .save(out.path(&name))
                .with_context(|| format!("cannot write {}", out.final_path(&name).display()))?;
            pb.inc(1);
            Ok(f.centroids_px)
        })
        .collect();
    pb.finish_and_clear();
    let centroids: Vec<Vec<Option<[f64; 2]>>> = centroids.into_iter().collect::<Result<_>>()?;
    let hidden = centroids.iter().flatten().filter(|c| c.is_none()).count();

    if !poses.is_empty() {
        let pb = bar(poses.len() as u64, "rendering boards", "images");
        let board_opts = RenderOptions {
            noise_sigma: a.noise,
            blur_sigma_px: a.blur,
            ..RenderOptions::default()
        };
        for (k, p) in poses.iter().enumerate() {
            let v = render(&cam, &board, p, &board_opts, a.seed.wrapping_add(k as u64))
                .map_err(|e| anyhow!("board view {k}: {e}"))?;
            let name = format!("boards/board_{k:02}.png");
            v.image
                .save(out.path(&name))
                .with_context(|| format!("cannot write {}", out.final_path(&name).display()))?;
            pb.inc(1);
        }
        pb.finish_and_clear();
    }

    write_atomic(&out.path("markers.toml"), markers_toml(&layout).as_bytes())?;
    let camera_file = |placement| CameraFile {
        placement: Some(placement),
        ..CameraFile::new(&cam, None)
    };
    write_camera_toml(&out.path("camera.toml"), &camera_file(nominal))?;
    write_camera_toml(&out.path("true_camera.toml"), &camera_file(truth))?;
    write_csv_text(&out.path("truth.csv"), &motion.truth_csv())?;
    write_csv_text(
        &out.path("true_centroids.csv"),
        &centroids_csv(&layout, a.fps, &centroids),
    )?;
    out.commit()?;

    let last_s = motion.times_s.last().copied().unwrap_or(0.0);
    println!(
        "{n} frames of the built-in jump, 0 to {last_s:.3} s at {} fps ({}), {}x{} px, noise {} levels, blur {} px",
        a.fps,
        if duration_s.is_some() {
            "the given duration"
        } else {
            "to the apex"
        },
        cam.width_px,
        cam.height_px,
        a.noise,
        a.blur
    );
    let names: Vec<&str> = layout.iter().map(|m| m.name.as_str()).collect();
    println!(
        "{} markers ({} mm radius): {}",
        layout.len(),
        opts.radius_m * 1e3,
        names.join(", ")
    );
    if hidden > 0 {
        println!("{hidden} marker images hidden or outside the image (empty cells in true_centroids.csv)");
    }
    let p = nominal.position_m;
    println!(
        "camera at ({}, {}, {}) m looking along +y; the true camera turned {}° out of the robot's plane",
        p[0], p[1], p[2], a.tilt
    );
    let boards = if poses.is_empty() {
        String::new()
    } else {
        format!(
            ", boards/board_00.png … board_{:02}.png (9x6, 25 mm squares)",
            poses.len() - 1
        )
    };
    println!(
        "wrote {}/frames/frame_0000.png … frame_{:04}.png{boards}, markers.toml, camera.toml (nominal), true_camera.toml, truth.csv, true_centroids.csv",
        a.out.display(),
        n.saturating_sub(1)
    );
    Ok(())
}

/// Refuse an `--out` whose `folder` already holds images other than `{prefix}{k}.png` for
/// k < `n` (numbered with `digits` digits): they would stay behind and be read as part of the
/// new set (`pamkit video track` and `pamkit camera calibrate` read every image of a folder).
fn refuse_stale(out: &Path, folder: &str, prefix: &str, digits: usize, n: usize) -> Result<()> {
    let Ok(entries) = std::fs::read_dir(out.join(folder)) else {
        return Ok(());
    };
    let mut stale: Vec<String> = entries
        .filter_map(|e| e.ok())
        .filter_map(|e| e.file_name().into_string().ok())
        .filter(|name| {
            let lower = name.to_ascii_lowercase();
            let image = [".png", ".jpg", ".jpeg"].iter().any(|x| lower.ends_with(x));
            let ours = name
                .strip_prefix(prefix)
                .and_then(|s| s.strip_suffix(".png"))
                .filter(|s| s.len() == digits)
                .and_then(|s| s.parse::<usize>().ok())
                .is_some_and(|k| k < n);
            image && !ours
        })
        .collect();
    stale.sort();
    if let Some(first) = stale.first() {
        bail!(
            "--out {}: {folder}/ already holds {first}{}, which this run ({n} images there) would not replace: remove it or choose another --out",
            out.display(),
            if stale.len() > 1 {
                format!(" and {} more images", stale.len() - 1)
            } else {
                String::new()
            }
        );
    }
    Ok(())
}

fn bar(len: u64, what: &str, unit: &str) -> ProgressBar {
    let pb = ProgressBar::new(len);
    pb.set_style(
        ProgressStyle::with_template(&format!("{{msg}} [{{bar:40}}] {{pos}}/{{len}} {unit}, ETA {{eta}}"))
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    pb.set_message(what.to_string());
    pb
}
