//! The synthetic measured jump of issue 17's acceptance, end to end: a robot the model does not
//! know (the README's emulated robot: stiffer tendons, narrower tubes, more damping) jumps; its
//! pressure log (1 kPa noise) and its video (the camera turned out of the robot's plane) are
//! read back by marker tracking, marker kinematics and identification, and the fitted model is
//! simulated. Each stage is timed, for the benchmark.

use crate::checkerboard::synth::gaussian;
use crate::checkerboard::synth::reference_camera;
use crate::frames::Frame;
use crate::kinematics::{self, Kinematics, RobotMarker, Settings as KinematicsSettings, Tracks};
use crate::synth_jump::{JumpScene, markers_toml, nominal_placement, simulate_job, standard_layout, true_placement};
use crate::synth_video::VideoOptions;
use crate::track::{TrackOptions, Tracker, parse_markers};
use pamkit::compare::{Column as SeriesColumn, TimeSeries};
use pamkit::description::actuation::{JUMPING_ROBOT_ACTUATION, parse_actuation};
use pamkit::identify::{self, Fit, IdParameter, Jump};
use pamkit::model::{Robot, RobotWorkspace};
use pamkit::sim::outputs::{Column, trajectory_table};
use pamkit::sim::{IntegratorChoice, PreparedJump, Scenario, SimWorkspace, observe, prepare, simulate};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::time::{Duration, Instant};

/// The robot the measurement sees, as edits of the built-in actuation file: tendons
/// 10 kN/m (model 8.2), tubes 0.145 in (model 0.1575 in), damping 0.045 N·m·s/rad (model 0.03).
pub const TRUE_ROBOT_EDITS: [(&str, &str); 3] = [
    ("\"8.2 kN/m\"", "\"10 kN/m\""),
    ("\"0.1575 in\"", "\"0.145 in\""),
    ("\"0.03 N·m·s/rad\"", "\"0.045 N·m·s/rad\""),
];

/// What to make and how.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PipelineSettings {
    /// Capture rate (frames/s).
    pub fps: f64,
    /// Video length (s); `None`: to the apex.
    pub duration_s: Option<f64>,
    /// The true camera's turn out of the robot's plane (degrees).
    pub tilt_deg: f64,
    /// Pressure-log rate (Hz).
    pub log_rate_hz: f64,
    /// Pressure sensor noise, standard deviation (kPa).
    pub pressure_noise_kpa: f64,
    /// Seed of every noise.
    pub seed: u64,
}

impl Default for PipelineSettings {
    /// 1 s at 240 fps, 5° out of plane, pressures at 1 kHz with 1 kPa noise.
    fn default() -> Self {
        PipelineSettings {
            fps: 240.0,
            duration_s: Some(1.0),
            tilt_deg: 5.0,
            log_rate_hz: 1000.0,
            pressure_noise_kpa: 1.0,
            seed: 1,
        }
    }
}

/// What came out.
#[derive(Debug, Clone)]
pub struct PipelineResult {
    /// Frames rendered.
    pub frames: usize,
    /// Marker positions tracked (of frames × markers).
    pub tracked: usize,
    /// The true jump height (m, the simulation of the true robot).
    pub true_height_m: f64,
    /// The jump height read from the video (m).
    pub video_height_m: f64,
    /// The jump height of the fitted model's simulation (m).
    pub fitted_height_m: f64,
    /// The model's jump height before the fit (m).
    pub model_height_m: f64,
    /// The kinematics read from the video.
    pub kinematics: Kinematics,
    /// The identification.
    pub fit: Fit,
    /// Each stage and its wall time.
    pub stages: Vec<(&'static str, Duration)>,
}

/// The built-in robot with the true actuation.
pub fn true_robot() -> Result<Robot, String> {
    let mut text = JUMPING_ROBOT_ACTUATION.to_string();
    for (from, to) in TRUE_ROBOT_EDITS {
        if !text.contains(from) {
            return Err(format!("the built-in actuation file has no {from} to change to {to}"));
        }
        text = text.replace(from, to);
    }
    let actuation = parse_actuation(&text, "true robot").map_err(|e| e.to_string())?;
    Robot::new(pamkit::robots::jumping::model().map_err(|e| e.to_string())?, actuation).map_err(|e| e.to_string())
}

/// The default jump of `robot` at identification's integrator tolerance.
fn job_of(robot: &Robot) -> Result<PreparedJump, String> {
    let joints: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
    let mut job = prepare(robot, &Scenario::default_jump(&joints)).map_err(|e| e.to_string())?;
    if let IntegratorChoice::Dopri5 { max_step, .. } = job.scenario.integrator {
        job.scenario.integrator = IntegratorChoice::Dopri5 { rtol: 1e-8, max_step };
    }
    Ok(job)
}

/// The pressure log of a jump: every `*_pressure_kPa` column at `rate_hz`, with noise.
fn pressure_log(job: &PreparedJump, rate_hz: f64, noise_kpa: f64, seed: u64) -> Result<TimeSeries, String> {
    let mut job = job.clone();
    job.scenario.output_interval = 1.0 / rate_hz;
    let res = simulate(&job, &mut SimWorkspace::new(&job.robot), true).map_err(|e| e.to_string())?;
    let mut rw = RobotWorkspace::new(&job.robot);
    let obs: Vec<_> = res
        .samples
        .iter()
        .map(|s| observe(&job.robot, &mut rw, s, &job.scenario))
        .collect::<Result<_, _>>()
        .map_err(|e| e.to_string())?;
    let table = trajectory_table(&job.robot, &obs);
    let time = match table.iter().find(|(n, _)| n == "time_s") {
        Some((_, Column::Numbers(t))) => t.clone(),
        _ => return Err("the trajectory has no time_s".into()),
    };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let columns = table
        .iter()
        .filter(|(n, _)| n.ends_with("_pressure_kPa"))
        .filter_map(|(n, c)| match c {
            Column::Numbers(v) => Some(SeriesColumn {
                name: n.clone(),
                values: v.iter().map(|x| x + noise_kpa * gaussian(&mut rng)).collect(),
            }),
            Column::Names(_) => None,
        })
        .collect();
    TimeSeries::new("pressure_log.csv", time, columns).map_err(|e| e.to_string())
}

/// Run the pipeline: true jump → pressure log and video → tracking → kinematics →
/// identification (tendon stiffness, tube diameter, damping) → simulation of the fitted model.
pub fn run_pipeline(s: &PipelineSettings) -> Result<PipelineResult, String> {
    let mut stages = Vec::new();
    let mut clock = Instant::now();
    let mut lap = |name: &'static str, stages: &mut Vec<(&'static str, Duration)>| {
        stages.push((name, clock.elapsed()));
        clock = Instant::now();
    };
    let truth_robot = true_robot()?;
    let truth = job_of(&truth_robot)?;
    let true_height_m = simulate(&truth, &mut SimWorkspace::new(&truth.robot), false)
        .map_err(|e| e.to_string())?
        .jump_height;
    let log = pressure_log(&truth, s.log_rate_hz, s.pressure_noise_kpa, s.seed)?;
    lap("simulate the true jump and its pressure log", &mut stages);

    let layout = standard_layout();
    let motion = simulate_job(&truth, &layout, s.fps, s.duration_s).map_err(|e| e.to_string())?;
    let camera = reference_camera();
    let scene = JumpScene::new(
        &motion,
        &layout,
        &camera,
        &true_placement(s.tilt_deg).map_err(|e| e.to_string())?,
        &VideoOptions {
            fps: s.fps,
            ..VideoOptions::default()
        },
    )
    .map_err(|e| e.to_string())?;
    let rendered = scene.render_all(s.seed, &|| {}).map_err(|e| e.to_string())?;
    lap("render the video", &mut stages);

    let specs = parse_markers(&markers_toml(&layout))?;
    let mut tracker = Tracker::new(specs.clone(), TrackOptions { roi_half_px: 40.0 });
    let frames: Vec<Frame> = rendered
        .into_iter()
        .enumerate()
        .map(|(k, f)| Frame {
            index: k,
            time_s: k as f64 / s.fps,
            image: f.image,
        })
        .collect();
    let tracked_frames = tracker.track_batch(&frames);
    let tracks = Tracks {
        time_s: tracked_frames.iter().map(|t| t.time_s).collect(),
        pixels_px: tracked_frames
            .iter()
            .map(|t| t.markers.iter().map(|m| m.centroid_px).collect())
            .collect(),
    };
    let tracked = tracks.pixels_px.iter().flatten().filter(|p| p.is_some()).count();
    lap("track the markers", &mut stages);

    let model = &truth.robot.model;
    let markers: Vec<RobotMarker> = kinematics::robot_markers(model, &specs)?;
    let placement = nominal_placement().pose()?;
    let k = kinematics::estimate(
        model,
        &camera,
        &placement,
        &markers,
        &tracks,
        &KinematicsSettings::default(),
    )
    .map_err(|e| e.to_string())?;
    let video_height_m = kinematics::jump_height_m(model, &k);
    let kin = TimeSeries::parse(&kinematics::kinematics_csv(model, &k), "kinematics.csv").map_err(|e| e.to_string())?;
    lap("kinematics from the markers", &mut stages);

    let nominal = job_of(&Robot::jumping_robot().map_err(|e| e.to_string())?)?;
    let model_height_m = simulate(&nominal, &mut SimWorkspace::new(&nominal.robot), false)
        .map_err(|e| e.to_string())?
        .jump_height;
    let params = [
        IdParameter::TendonStiffness,
        IdParameter::TubeDiameter,
        IdParameter::Damping,
    ];
    let jumps = [Jump {
        name: "synthetic".into(),
        job: nominal.clone(),
        measured: vec![log, kin],
        pressure_filter: None,
    }];
    let fit = identify::identify(&jumps, &identify::Settings::new(&params), &mut |_, _| {})?;
    lap("identify", &mut stages);

    let mut fitted = nominal.clone();
    identify::apply(&nominal, &mut fitted, &params, &fit.values())?;
    let fitted_height_m = simulate(&fitted, &mut SimWorkspace::new(&fitted.robot), false)
        .map_err(|e| e.to_string())?
        .jump_height;
    lap("simulate the fitted model", &mut stages);
    Ok(PipelineResult {
        frames: tracks.time_s.len(),
        tracked,
        true_height_m,
        video_height_m,
        fitted_height_m,
        model_height_m,
        kinematics: k,
        fit,
        stages,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_video_and_pressure_log_of_an_unknown_robot_give_back_its_jump_height_within_a_centimetre() {
        let s = PipelineSettings {
            fps: 120.0,
            duration_s: None,
            ..PipelineSettings::default()
        };
        let r = run_pipeline(&s).unwrap();
        eprintln!(
            "true {:.4} m, video {:.4} m, model {:.4} m, fitted {:.4} m; {:?}; {:?}",
            r.true_height_m,
            r.video_height_m,
            r.model_height_m,
            r.fitted_height_m,
            r.fit
                .parameters
                .iter()
                .map(|p| (p.parameter.name(), p.value))
                .collect::<Vec<_>>(),
            r.stages
        );
        // The model before the fit misses by more than the centimetre the fit must reach.
        assert!((r.model_height_m - r.true_height_m).abs() > 0.01, "{r:?}");
        assert!((r.video_height_m - r.true_height_m).abs() < 0.005, "{r:?}");
        assert!((r.fitted_height_m - r.video_height_m).abs() < 0.01, "{r:?}");
        assert_eq!(r.tracked, r.frames * 10);
        let truth = [1.0e4, 0.145 * 0.0254, 0.045];
        for (p, t) in r.fit.parameters.iter().zip(truth) {
            let v = p.value.unwrap();
            assert!((v - t).abs() < 0.03 * t, "{} = {v}, truth {t}", p.parameter.name());
        }
    }
}
