//! `pamkit video kinematics`: joint angles and the torso's trajectory from tracked markers
//! (thesis §5.2), read twice: with the projection model (camera pose and calibration
//! estimated, lens distortion modelled) and with the planar assumption, to show the difference.

use crate::output::{OutDir, write_atomic, write_csv_text};
use crate::robot_args::load_robot;
use anyhow::{Result, anyhow, bail};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use pamkit::compare::TimeSeries;
use pamkit_report::{LinePlot, LineStyle, Series};
use pamkit_vision::camera_file::read_camera_and_placement;
use pamkit_vision::kinematics::{
    CameraModel, Kinematics, Settings, Tracks, errors_against, estimate, jump_height_m, kinematics_csv,
    kinematics_json, robot_markers,
};
use pamkit_vision::placement::Placement;
use pamkit_vision::track::read_markers;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// `pamkit video kinematics`.
#[derive(Args)]
pub struct KinematicsArgs {
    /// Tracked pixels: the tracks.csv of `pamkit video track`.
    pub tracks: PathBuf,
    /// The markers (markers.toml), each with its link and `point_m` on it (m).
    #[arg(long)]
    pub markers: PathBuf,
    /// The camera: a pamkit camera TOML (its [placement] says where it stood) or an OpenCV
    /// calibration file (then give --camera-position and --look-at).
    #[arg(long)]
    pub camera: PathBuf,
    /// The camera's optical centre in the robot's world frame, X,Y,Z in m (overrides the
    /// camera file's placement).
    #[arg(long, allow_hyphen_values = true)]
    pub camera_position: Option<String>,
    /// A point on the camera's optical axis, X,Y,Z in m (with --camera-position).
    #[arg(long, allow_hyphen_values = true)]
    pub look_at: Option<String>,
    /// Robot description (SDF or URDF with the pamkit contact extension); default: built-in.
    #[arg(long)]
    pub robot: Option<PathBuf>,
    /// σ of a tracked pixel (px).
    #[arg(long, default_value_t = 0.5, allow_hyphen_values = true)]
    pub pixel_sigma: f64,
    /// σ of the camera's position about its placement (m).
    #[arg(long, default_value_t = 0.1, allow_hyphen_values = true)]
    pub camera_sigma: f64,
    /// σ of the camera's orientation about its placement (degrees).
    #[arg(long, default_value_t = 10.0, allow_hyphen_values = true)]
    pub camera_angle_sigma: f64,
    /// A known true trajectory (e.g. `truth.csv` of `pamkit video synth`, or a simulated
    /// trajectory.csv) to report each reading's errors against.
    #[arg(long)]
    pub truth: Option<PathBuf>,
    /// Output folder.
    #[arg(long, default_value = "pamkit-out/video-kinematics", allow_hyphen_values = true)]
    pub out: PathBuf,
}

/// `X,Y,Z` in metres.
fn parse_point(option: &str, s: &str) -> Result<[f64; 3]> {
    let bad = || anyhow!("{option} {s:?}: expected X,Y,Z in m, e.g. 0,-2.6,0.75");
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>().map_err(|_| bad()))
        .collect::<Result<_>>()?;
    match v.as_slice() {
        [x, y, z] if v.iter().all(|c| c.is_finite()) => Ok([*x, *y, *z]),
        _ => Err(bad()),
    }
}

fn spinner(what: &str) -> ProgressBar {
    let pb = ProgressBar::new_spinner();
    pb.set_style(
        ProgressStyle::with_template("{spinner} {msg} ({elapsed})")
            .unwrap_or_else(|_| ProgressStyle::default_spinner()),
    );
    pb.set_message(what.to_string());
    pb.enable_steady_tick(Duration::from_millis(120));
    pb
}

/// Run `pamkit video kinematics`.
pub fn run(a: &KinematicsArgs) -> Result<()> {
    for (name, v) in [
        ("--pixel-sigma", a.pixel_sigma),
        ("--camera-sigma", a.camera_sigma),
        ("--camera-angle-sigma", a.camera_angle_sigma),
    ] {
        if !(v.is_finite() && v > 0.0) {
            bail!("{name} {v}: expected a positive number");
        }
    }
    let robot = load_robot(a.robot.as_deref())?;
    let model = &robot.model;
    let specs = read_markers(&a.markers).map_err(|e| anyhow!("--markers: {e}"))?;
    let markers = robot_markers(model, &specs).map_err(|e| anyhow!("--markers {}: {e}", a.markers.display()))?;
    let (camera, file_placement) = read_camera_and_placement(&a.camera).map_err(|e| anyhow!("--camera: {e}"))?;
    let placement = match (&a.camera_position, &a.look_at) {
        (Some(p), Some(l)) => Placement {
            position_m: parse_point("--camera-position", p)?,
            look_at_m: parse_point("--look-at", l)?,
            up: [0.0, 0.0, 1.0],
        },
        (None, None) => file_placement.ok_or_else(|| {
            anyhow!(
                "--camera {}: no [placement]: expected position_m and look_at_m (m, the robot's world frame) in the camera TOML, or --camera-position and --look-at",
                a.camera.display()
            )
        })?,
        _ => bail!("--camera-position and --look-at go together: give both or neither"),
    };
    let pose = placement.pose().map_err(|e| anyhow!("camera {e}"))?;
    let text =
        std::fs::read_to_string(&a.tracks).map_err(|e| anyhow!("TRACKS {}: cannot read: {e}", a.tracks.display()))?;
    let tracks = Tracks::parse(&text, &a.tracks.display().to_string(), &markers).map_err(|e| anyhow!("TRACKS: {e}"))?;
    let truth = match &a.truth {
        Some(p) => {
            let text = std::fs::read_to_string(p).map_err(|e| anyhow!("--truth {}: cannot read: {e}", p.display()))?;
            Some(TimeSeries::parse(&text, &p.display().to_string()).map_err(|e| anyhow!("--truth: {e}"))?)
        }
        None => None,
    };
    let settings = Settings {
        pixel_sigma_px: a.pixel_sigma,
        camera_position_sigma_m: a.camera_sigma,
        camera_angle_sigma_rad: a.camera_angle_sigma.to_radians(),
        ..Settings::default()
    };
    let out = OutDir::create("--out", &a.out)?;

    let solve = |model_kind: CameraModel, what: &str| -> Result<(Kinematics, f64)> {
        let pb = spinner(what);
        let t0 = Instant::now();
        let s = Settings {
            camera_model: model_kind,
            ..settings
        };
        let k = estimate(model, &camera, &pose, &markers, &tracks, &s).map_err(|e| anyhow!("{e}"));
        pb.finish_and_clear();
        Ok((k?, t0.elapsed().as_secs_f64()))
    };
    let n = tracks.time_s.len();
    let (full, t_full) = solve(
        CameraModel::Projection,
        &format!("solving {n} frames with the projection model"),
    )?;
    let (planar, t_planar) = solve(CameraModel::Planar, "solving again with the planar assumption")?;
    let errors = match &truth {
        Some(t) => Some((
            errors_against(model, &full, t).map_err(|e| anyhow!("--truth: {e}"))?,
            errors_against(model, &planar, t).map_err(|e| anyhow!("--truth: {e}"))?,
        )),
        None => None,
    };

    write_csv_text(&out.path("kinematics.csv"), &kinematics_csv(model, &full))?;
    write_csv_text(&out.path("kinematics_planar.csv"), &kinematics_csv(model, &planar))?;
    let json = kinematics_json(model, &full, &planar, errors.as_ref().map(|(a, b)| (a, b)));
    write_atomic(&out.path("kinematics.json"), json.as_bytes())?;
    let root = &model.links[0].name;
    let series = |k: &Kinematics, f: &dyn Fn(&pamkit::multibody::Configuration) -> f64| -> Vec<(f64, f64)> {
        k.frames.iter().map(|fr| (fr.time_s, f(&fr.config))).collect()
    };
    let mut ws = pamkit::multibody::Workspace::new(model);
    let mut height = |c: &pamkit::multibody::Configuration| {
        pamkit::multibody::forward_kinematics(model, &mut ws, c);
        ws.pose[0].trans.z
    };
    let h_full: Vec<(f64, f64)> = full.frames.iter().map(|f| (f.time_s, height(&f.config))).collect();
    let h_planar: Vec<(f64, f64)> = planar.frames.iter().map(|f| (f.time_s, height(&f.config))).collect();
    let mut plot = LinePlot::new(&format!("{root} height from video"), "time (s)", &format!("{root}_z_m"))
        .series(Series::new("projection model", h_full))
        .series(Series::new("planar assumption", h_planar).style(LineStyle::Dashed));
    if let Some(t) = truth
        .as_ref()
        .and_then(|t| t.column(&format!("{root}_z_m")).map(|c| (t, c)))
    {
        plot = plot.series(Series::from_xy("truth", &t.0.time, &t.1.values).style(LineStyle::Dotted));
    }
    write_atomic(&out.path(format!("{root}_height.svg")), plot.to_svg().as_bytes())?;
    let mut joints = LinePlot::new("Joint angles from video (projection model)", "time (s)", "angle (deg)");
    for (k, name) in model.q_names().iter().enumerate() {
        joints = joints.series(Series::new(name, series(&full, &|c| c.q[k].to_degrees())));
    }
    write_atomic(&out.path("joint_angles.svg"), joints.to_svg().as_bytes())?;
    out.commit()?;

    let seen: usize = full.frames.iter().map(|f| f.markers_seen).sum();
    println!(
        "{n} frames, {} markers ({seen} tracked positions), robot {}",
        markers.len(),
        robot.source
    );
    let cam = Placement::of_pose(&full.pose);
    let turned = (full.pose.rotation * pose.rotation.inverse()).angle().to_degrees();
    let moved = (0..3)
        .map(|i| (cam.position_m[i] - placement.position_m[i]).powi(2))
        .sum::<f64>()
        .sqrt();
    if !full.rejected.is_empty() {
        println!(
            "{} tracked positions dropped as outliers (reprojection error over {} px; listed in kinematics.json)",
            full.rejected.len(),
            settings.outlier_px
        );
    }
    println!(
        "projection model: reprojection {:.3} px RMS, jump height {:.3} m; camera found {:.2}° and {:.1} mm from its placement ({} passes, {} iterations, {:.1} s)",
        full.reprojection_rms_px,
        jump_height_m(model, &full),
        turned,
        moved * 1e3,
        full.passes,
        full.report.iterations,
        t_full
    );
    println!(
        "planar assumption: reprojection {:.3} px RMS, jump height {:.3} m ({:.1} s)",
        planar.reprojection_rms_px,
        jump_height_m(model, &planar),
        t_planar
    );
    let (dq, dp) = pamkit_vision::kinematics::differences(model, &full, &planar);
    println!(
        "planar − projection: joints {:.2}° RMS, {root} {:.1} mm RMS",
        dq.to_degrees(),
        dp * 1e3
    );
    if let Some((e, p)) = &errors {
        println!(
            "against the truth: projection joints {:.2}° RMS, {root} {:.1} mm RMS; planar joints {:.2}°, {root} {:.1} mm",
            e.joints_rms_rad.to_degrees(),
            e.torso_rmse_m * 1e3,
            p.joints_rms_rad.to_degrees(),
            p.torso_rmse_m * 1e3
        );
    }
    println!(
        "wrote {}/kinematics.csv, kinematics_planar.csv, kinematics.json, {root}_height.svg, joint_angles.svg",
        a.out.display()
    );
    Ok(())
}
