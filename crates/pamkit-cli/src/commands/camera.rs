//! `pamkit camera`: checkerboard calibration of a camera (Zhang's method refined by
//! Levenberg–Marquardt over intrinsics, k1 k2 p1 p2 and board poses), and synthetic board
//! image sets to test it on.

use crate::output::{OutDir, write_atomic};
use anyhow::{Context, Result, anyhow, bail};
use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use pamkit::units::{self, Dimension};
use pamkit_vision::calibrate::calibrate;
use pamkit_vision::camera_file::{CalibrationInfo, CameraFile, to_opencv_yaml, write_camera_toml};
use pamkit_vision::checkerboard::Board;
use pamkit_vision::checkerboard::detect::detect;
use pamkit_vision::checkerboard::synth::{RenderOptions, reference_camera, render, view_poses};
use pamkit_vision::image;
use rayon::prelude::*;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// `pamkit camera …`.
#[derive(Subcommand)]
pub enum CameraCommand {
    /// Calibrate a camera from a folder of checkerboard images (PNG/JPEG): camera TOML, an
    /// OpenCV YAML copy and the reprojection error of every image.
    Calibrate(CalibrateArgs),
    /// Render a synthetic checkerboard image set from a known camera (with distortion, blur
    /// and noise): PNG images, the true camera TOML and the true corner pixels.
    SynthBoard(SynthBoardArgs),
}

/// `pamkit camera calibrate`.
#[derive(Args)]
pub struct CalibrateArgs {
    /// Folder of checkerboard images (.png, .jpg, .jpeg), all of one size.
    pub images: PathBuf,
    /// Inner corners of the board, COLSxROWS (squares minus one each way).
    #[arg(long, default_value = "9x6")]
    pub board: String,
    /// Side of one square, e.g. "25mm" or "1 in".
    #[arg(long, default_value = "25mm", allow_hyphen_values = true)]
    pub square: String,
    /// Output folder.
    #[arg(long, default_value = "pamkit-out/camera", allow_hyphen_values = true)]
    pub out: PathBuf,
}

/// `pamkit camera synth-board`.
#[derive(Args)]
pub struct SynthBoardArgs {
    /// Output folder.
    #[arg(long, default_value = "pamkit-out/camera-synth", allow_hyphen_values = true)]
    pub out: PathBuf,
    /// Inner corners of the board, COLSxROWS.
    #[arg(long, default_value = "9x6")]
    pub board: String,
    /// Side of one square.
    #[arg(long, default_value = "25mm", allow_hyphen_values = true)]
    pub square: String,
    /// Number of views.
    #[arg(long, default_value_t = 15)]
    pub views: usize,
    /// Standard deviation of the image noise (grey levels of 255).
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub noise: f64,
    /// Standard deviation of the blur (px).
    #[arg(long, default_value_t = 0.6, allow_hyphen_values = true)]
    pub blur: f64,
    /// Seed of the poses and the noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

/// Run `pamkit camera …`.
pub fn run(c: &CameraCommand) -> Result<()> {
    match c {
        CameraCommand::Calibrate(a) => run_calibrate(a),
        CameraCommand::SynthBoard(a) => run_synth(a),
    }
}

/// The board of `--board` and `--square`.
fn board(size: &str, square: &str) -> Result<Board> {
    let (cols, rows) = Board::parse_size(size).map_err(|e| anyhow!("--board: {e}"))?;
    let sq = units::parse(square, Dimension::Length).map_err(|e| anyhow!("--square: {e}"))?;
    Board::new(cols, rows, sq).map_err(|e| anyhow!("--square: {square:?}: {e}"))
}

fn bar(len: u64, what: &str) -> ProgressBar {
    let pb = ProgressBar::new(len);
    pb.set_style(
        ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} images, ETA {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    pb.set_message(what.to_string());
    pb
}

/// The image files of a folder, sorted by name.
fn image_files(dir: &Path) -> Result<Vec<PathBuf>> {
    if !dir.is_dir() {
        bail!("IMAGES: {} is not a folder of images", dir.display());
    }
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("IMAGES: cannot read folder {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.is_file()
                && p.extension()
                    .and_then(|e| e.to_str())
                    .is_some_and(|e| matches!(e.to_ascii_lowercase().as_str(), "png" | "jpg" | "jpeg"))
        })
        .collect();
    files.sort();
    if files.is_empty() {
        bail!("IMAGES: {} holds no .png, .jpg or .jpeg images", dir.display());
    }
    Ok(files)
}

/// An image's size (px) and corners, or why it has none.
type Found = Result<((u32, u32), Vec<[f64; 2]>), String>;

fn file_name(p: &Path) -> String {
    p.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// Run `pamkit camera calibrate`.
fn run_calibrate(a: &CalibrateArgs) -> Result<()> {
    let board = board(&a.board, &a.square)?;
    let files = image_files(&a.images)?;
    let pb = bar(files.len() as u64, "finding corners");
    let found: Vec<(String, Found)> = files
        .par_iter()
        .map(|p| {
            let r = image::open(p)
                .map_err(|e| format!("cannot read image: {e}"))
                .and_then(|img| {
                    let g = img.to_luma8();
                    detect(&g, &board)
                        .map(|d| ((g.width(), g.height()), d.corners_px))
                        .map_err(|e| e.to_string())
                });
            pb.inc(1);
            (file_name(p), r)
        })
        .collect();
    pb.finish_and_clear();
    let mut size: Option<(u32, u32)> = None;
    let (mut names, mut views, mut skipped) = (Vec::new(), Vec::new(), Vec::new());
    for (name, r) in found {
        match r {
            Ok((wh, c)) => {
                if let Some(s) = size
                    && s != wh
                {
                    bail!(
                        "{name}: {}x{} px, but the images before it are {}x{} px",
                        wh.0,
                        wh.1,
                        s.0,
                        s.1
                    );
                }
                size = Some(wh);
                names.push(name);
                views.push(c);
            }
            Err(e) => skipped.push(format!("{name}: {e}")),
        }
    }
    if views.len() < 3 {
        bail!(
            "{} of {} images show the {}x{} board; calibration needs at least 3:\n  {}",
            views.len(),
            files.len(),
            board.cols,
            board.rows,
            skipped.join("\n  ")
        );
    }
    let (w, h) = size.unwrap_or((0, 0));
    let cal = calibrate(&board, &views, w, h).context("calibration")?;
    let out = OutDir::create("--out", &a.out)?;
    let info = CalibrationInfo {
        rms_px: cal.rms_px,
        images: views.len(),
        board: format!("{}x{}", board.cols, board.rows),
        square_m: board.square_m,
    };
    write_camera_toml(&out.path("camera.toml"), &CameraFile::new(&cal.camera, Some(info)))?;
    write_atomic(&out.path("camera_opencv.yml"), to_opencv_yaml(&cal.camera).as_bytes())?;
    let mut csv = String::from("image,corners,rms_px\n");
    for (n, r) in names.iter().zip(&cal.view_rms_px) {
        let _ = writeln!(csv, "{n},{},{r:.6}", board.n_corners());
    }
    write_atomic(&out.path("reprojection.csv"), csv.as_bytes())?;
    out.commit()?;

    println!(
        "{} of {} images show the {}x{} board ({} mm squares), {w}x{h} px",
        views.len(),
        files.len(),
        board.cols,
        board.rows,
        board.square_m * 1e3
    );
    for s in &skipped {
        println!("  skipped {s}");
    }
    for (n, r) in names.iter().zip(&cal.view_rms_px) {
        println!("  {n:<24} rms {r:.3} px");
    }
    let (i, d, s) = (&cal.camera.intrinsics, &cal.camera.distortion, &cal.std_dev);
    println!(
        "reprojection rms {:.3} px over {} corners ({} Levenberg-Marquardt iterations)",
        cal.rms_px,
        views.len() * board.n_corners(),
        cal.iterations
    );
    println!("fx {:.2} ± {:.2} px, fy {:.2} ± {:.2} px", i.fx_px, s[0], i.fy_px, s[1]);
    println!("cx {:.2} ± {:.2} px, cy {:.2} ± {:.2} px", i.cx_px, s[2], i.cy_px, s[3]);
    println!("k1 {:.4}, k2 {:.4}, p1 {:.2e}, p2 {:.2e}", d.k1, d.k2, d.p1, d.p2);
    println!(
        "wrote {}/camera.toml, camera_opencv.yml, reprojection.csv",
        a.out.display()
    );
    Ok(())
}

/// Run `pamkit camera synth-board`.
fn run_synth(a: &SynthBoardArgs) -> Result<()> {
    let board = board(&a.board, &a.square)?;
    if a.views < 3 || a.views > 200 {
        bail!("--views: {}: expected 3 to 200 views", a.views);
    }
    if !(a.noise.is_finite() && (0.0..=50.0).contains(&a.noise)) {
        bail!("--noise: {}: expected 0 to 50 grey levels", a.noise);
    }
    if !(a.blur.is_finite() && (0.0..=5.0).contains(&a.blur)) {
        bail!("--blur: {}: expected 0 to 5 px", a.blur);
    }
    let cam = reference_camera();
    let poses = view_poses(&cam, &board, a.views, a.seed);
    if poses.len() < a.views {
        bail!(
            "--board {} with --square {}: the board does not fit in the {}x{} px image from enough angles",
            a.board,
            a.square,
            cam.width_px,
            cam.height_px
        );
    }
    let opts = RenderOptions {
        noise_sigma: a.noise,
        blur_sigma_px: a.blur,
        ..RenderOptions::default()
    };
    let out = OutDir::create("--out", &a.out)?;
    let pb = bar(poses.len() as u64, "rendering");
    let mut corners = String::from("image,corner,u_px,v_px\n");
    for (k, p) in poses.iter().enumerate() {
        let v = render(&cam, &board, p, &opts, a.seed.wrapping_add(k as u64)).map_err(|e| anyhow!("view {k}: {e}"))?;
        let name = format!("view_{k:02}.png");
        v.image
            .save(out.path(&name))
            .with_context(|| format!("cannot write {name}"))?;
        for (c, uv) in v.corners_px.iter().enumerate() {
            let _ = writeln!(corners, "{name},{c},{:.6},{:.6}", uv[0], uv[1]);
        }
        pb.inc(1);
    }
    pb.finish_and_clear();
    write_camera_toml(&out.path("true_camera.toml"), &CameraFile::new(&cam, None))?;
    write_atomic(&out.path("true_corners.csv"), corners.as_bytes())?;
    out.commit()?;
    let (i, d) = (&cam.intrinsics, &cam.distortion);
    println!(
        "{} views of a {}x{} board ({} mm squares), {}x{} px, noise {} grey levels, blur {} px",
        poses.len(),
        board.cols,
        board.rows,
        board.square_m * 1e3,
        cam.width_px,
        cam.height_px,
        a.noise,
        a.blur
    );
    println!(
        "true camera: fx {} px, fy {} px, cx {} px, cy {} px, k1 {}, k2 {}, p1 {}, p2 {}",
        i.fx_px, i.fy_px, i.cx_px, i.cy_px, d.k1, d.k2, d.p1, d.p2
    );
    println!(
        "wrote {}/view_00.png … view_{:02}.png, true_camera.toml, true_corners.csv",
        a.out.display(),
        poses.len() - 1
    );
    Ok(())
}
