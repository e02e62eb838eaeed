//! Solving the marker-kinematics graph: each frame alone from its predecessor (the camera held
//! at its placement), the stance frames found from those, then the whole video at once with
//! the camera, its calibration and the markers' placement free within their priors.

use super::graph::{
    FrameInputs, FrameKeys, SharedKeys, add_frame_factors, add_shared_priors, add_smoothness, assign_frame,
    camera_in_world, insert_frame, insert_shared, plane_normal, read_frame, start_calibration, world_to_camera,
};
use super::projection::project_in_camera;
use super::{CameraModel, FrameEstimate, Kinematics, KinematicsError, RobotMarker, Settings, Tracks};
use crate::camera::{Camera, N_CAMERA_PARAMS, Pose};
use nalgebra::Vector3;
use pamkit::multibody::{Configuration, Model, Workspace, forward_kinematics, ground_anchors, place_on_anchors};
use pamkit::plan::factors::rigid::PinnedFoot;
use pamkit::plan::graph::factors::{PriorPose, PriorScalar};
use pamkit::plan::graph::{Damping, Graph, LmParams, Noise, Values, optimize};
use pamkit::robots::jumping;

/// Fewest tracked markers a frame needs for its own start estimate; frames with fewer start
/// from their predecessor.
const MIN_MARKERS_PER_FRAME: usize = 3;

/// Most whole-video solves: the first with only the first frame's feet pinned, then until the
/// stance frames settle.
const MAX_PASSES: usize = 4;

/// Robust reweighting rounds before outliers are dropped.
const ROBUST_ROUNDS: usize = 3;

/// The outlier limit is at least this many times the median reprojection error (so a reading
/// whose errors are all large, such as the planar one, keeps its pixels).
const OUTLIER_MEDIANS: f64 = 5.0;

/// Estimate the robot's kinematics over a video (thesis §5.2).
///
/// `placement` is the camera's nominal world-to-camera pose (its `[placement]`), `camera` its
/// calibration, `markers` the markers on the robot and `tracks` their pixels per frame.
pub fn estimate(
    model: &Model,
    camera: &Camera,
    placement: &Pose,
    markers: &[RobotMarker],
    tracks: &Tracks,
    s: &Settings,
) -> Result<Kinematics, KinematicsError> {
    check_inputs(model, markers, tracks, s)?;
    let mut ws = Workspace::new(model);
    let camera_wc = camera_in_world(placement);
    let calibration = start_calibration(camera, s.camera_model);
    let local: Vec<[f64; 3]> = markers.iter().map(|m| m.point_m).collect();
    let plane = plane_normal(model, &mut ws);

    let anchors = ground_anchors(model, &mut ws);
    let pins: Vec<PinnedFoot> = (0..model.contacts.len())
        .map(|c| {
            // A planar robot's feet turn about the plane normal; any orientation in the plane
            // gives the same pin axis in the link frame.
            PinnedFoot::new(model, c, anchors[c], &nalgebra::Matrix3::identity())
                .map_err(|e| KinematicsError::Input(e.to_string()))
        })
        .collect::<Result<_, _>>()?;
    if tracks.pixels_px[0].iter().filter(|p| p.is_some()).count() < MIN_MARKERS_PER_FRAME {
        return Err(KinematicsError::Input(format!(
            "the first frame ({} s) has fewer than {MIN_MARKERS_PER_FRAME} tracked markers: it places the camera, so it needs them",
            tracks.time_s[0]
        )));
    }
    let fit = FrameFit {
        model,
        calibration,
        markers,
        plane,
        s,
    };
    let (first, camera_start) = match s.camera_model {
        CameraModel::Projection => camera_from_first_frame(&fit, &mut ws, &camera_wc, &tracks.pixels_px[0], &pins)?,
        CameraModel::Planar => {
            let (first, _) = camera_from_first_frame(&fit, &mut ws, &camera_wc, &tracks.pixels_px[0], &[])?;
            (first, camera_wc)
        }
    };
    let starts = frame_starts(&fit, &mut ws, &camera_start, first, tracks)?;
    let priors = Priors { camera_wc, calibration };
    let params = lm_params(s.max_iterations);
    // Pass 1: the feet pinned in the first frame only, which fixes the world; the camera and
    // the motion come out well enough to see when each foot leaves the ground.
    let first_only = vec![Some(1); model.contacts.len()];
    let start = Start {
        camera_wc: camera_start,
        calibration,
        local: local.clone(),
        configs: starts,
    };
    let mut pass = Pass::build(
        model,
        &mut ws,
        &priors,
        &start,
        &pins,
        &first_only,
        markers,
        tracks,
        None,
        plane,
        s,
    )?;
    optimize(&pass.graph, &mut pass.values, params.clone())?;
    let mut passes = 1;
    // A marker seen where the solution cannot put it (a blob of a half-hidden marker, a
    // reflection) would drag its link: when any reprojection error exceeds the limit, the
    // pixels are reweighted (Cauchy, k = a third of the limit) until the outliers stand out,
    // then those above the limit are dropped for every later solve (projection model only).
    let limit = |e: &[Vec<f64>]| {
        let mut all: Vec<f64> = e
            .iter()
            .flatten()
            .copied()
            .filter(|x| x.is_finite() && *x > 0.0)
            .collect();
        all.sort_by(f64::total_cmp);
        let median = all.get(all.len() / 2).copied().unwrap_or(0.0);
        s.outlier_px.max(OUTLIER_MEDIANS * median)
    };
    let mut errors = reprojection_errors(&pass, tracks)?;
    let mut rejected = Vec::new();
    let cleaned;
    // The planar reading keeps every pixel: its large errors are the model's, not the tracker's.
    let clean = s.camera_model == CameraModel::Planar || errors.iter().flatten().all(|&e| e <= limit(&errors));
    let tracks = if clean {
        tracks
    } else {
        let from = pass.read(model)?;
        for _ in 0..ROBUST_ROUNDS {
            let k = limit(&errors) / 3.0;
            let scales: Vec<Vec<f64>> = errors
                .iter()
                .map(|row| row.iter().map(|&e| (1.0 + (e / k).powi(2)).sqrt().min(1e6)).collect())
                .collect();
            pass = Pass::build(
                model,
                &mut ws,
                &priors,
                &from,
                &pins,
                &first_only,
                markers,
                tracks,
                Some(&scales),
                plane,
                s,
            )?;
            optimize(&pass.graph, &mut pass.values, params.clone())?;
            passes += 1;
            errors = reprojection_errors(&pass, tracks)?;
        }
        let lim = limit(&errors);
        let mut t = tracks.clone();
        for (f, row) in errors.iter().enumerate() {
            for (m, &e) in row.iter().enumerate() {
                if e > lim {
                    t.pixels_px[f][m] = None;
                    rejected.push((f, m, e));
                }
            }
        }
        cleaned = t;
        &cleaned
    };
    let mut start = pass.read(model)?;
    let mut liftoff = liftoff_frames(model, &mut ws, &start.configs, s);
    // Then every stance frame pinned, until the liftoffs seen in the result are those it was
    // solved with: a foot released too early shows it stood on.
    let report = loop {
        let mut pass = Pass::build(
            model, &mut ws, &priors, &start, &pins, &liftoff, markers, tracks, None, plane, s,
        )?;
        let report = optimize(&pass.graph, &mut pass.values, params.clone())?;
        start = pass.read(model)?;
        passes += 1;
        let seen = liftoff_frames(model, &mut ws, &start.configs, s);
        if seen == liftoff || passes >= MAX_PASSES + ROBUST_ROUNDS {
            break (report, pass);
        }
        liftoff = seen;
    };
    let (report, pass) = report;
    let (values, graph, shared) = (&pass.values, &pass.graph, &pass.shared);
    let end = pass.read(model)?;
    let estimates: Vec<FrameEstimate> = end
        .configs
        .into_iter()
        .enumerate()
        .map(|(k, config)| FrameEstimate {
            time_s: tracks.time_s[k],
            config,
            stance: stance_at(&liftoff, k),
            markers_seen: tracks.pixels_px[k].iter().filter(|p| p.is_some()).count(),
        })
        .collect();
    let k = values.vector(shared.calibration)?;
    let camera_est = Camera::from_params(camera.width_px, camera.height_px, &k);
    let pose = world_to_camera(&values.pose(shared.camera)?);
    let (reprojection_rms_px, marker_rms_px) = reprojection(&pass, tracks)?;
    let marker_points_m = end.local;
    Ok(Kinematics {
        camera_model: s.camera_model,
        frames: estimates,
        camera: camera_est,
        pose,
        marker_points_m,
        reprojection_rms_px,
        marker_rms_px,
        liftoff_frame: liftoff,
        report,
        size: (values.len(), graph.len()),
        passes,
        rejected,
    })
}

/// Every tracked marker's reprojection error at a pass's solution (px; 0 where untracked,
/// infinite behind the camera), `[frame][marker]`.
fn reprojection_errors(pass: &Pass, tracks: &Tracks) -> Result<Vec<Vec<f64>>, KinematicsError> {
    let values = &pass.values;
    let k = values.vector(pass.shared.calibration)?;
    let inv = values.pose(pass.shared.camera)?.inverse();
    pass.frames
        .iter()
        .zip(&tracks.pixels_px)
        .map(|(keys, row)| {
            row.iter()
                .enumerate()
                .map(|(m, px)| {
                    let Some(px) = px else { return Ok(0.0) };
                    let pc = inv.transform_point(&Vector3::from(values.vector(keys.points[m])?));
                    Ok(match project_in_camera(&k, &[pc.x, pc.y, pc.z]) {
                        Some(uv) => ((uv[0] - px[0]).powi(2) + (uv[1] - px[1]).powi(2)).sqrt(),
                        None => f64::INFINITY,
                    })
                })
                .collect()
        })
        .collect()
}

/// Whether each contact is pinned in frame `k`: before its liftoff frame.
fn stance_at(liftoff: &[Option<usize>], k: usize) -> Vec<bool> {
    liftoff.iter().map(|l| l.is_none_or(|f| k < f)).collect()
}

/// The camera the priors are about.
struct Priors {
    camera_wc: pamkit::spatial::Pose,
    calibration: [f64; N_CAMERA_PARAMS],
}

/// Where a solve starts: the camera, its calibration, the markers on their links, each frame.
struct Start {
    camera_wc: pamkit::spatial::Pose,
    calibration: [f64; N_CAMERA_PARAMS],
    local: Vec<[f64; 3]>,
    configs: Vec<Configuration>,
}

/// One whole-video graph and its values.
struct Pass {
    graph: Graph,
    values: Values,
    shared: SharedKeys,
    frames: Vec<FrameKeys>,
}

impl Pass {
    /// The graph with each contact pinned before its `pinned_until` frame (`None`: always).
    #[allow(clippy::too_many_arguments)]
    fn build(
        model: &Model,
        ws: &mut Workspace,
        priors: &Priors,
        start: &Start,
        pins: &[PinnedFoot],
        pinned_until: &[Option<usize>],
        markers: &[RobotMarker],
        tracks: &Tracks,
        sigma_scale: Option<&[Vec<f64>]>,
        plane: Option<[f64; 3]>,
        s: &Settings,
    ) -> Result<Pass, KinematicsError> {
        let mut values = Values::new();
        let mut graph = Graph::new();
        let shared = insert_shared(&mut values, &start.camera_wc, start.calibration, &start.local);
        add_shared_priors(
            &mut graph,
            &shared,
            &priors.camera_wc,
            priors.calibration,
            markers,
            s,
            false,
        )?;
        let mut frames: Vec<FrameKeys> = Vec::with_capacity(start.configs.len());
        for (k, config) in start.configs.iter().enumerate() {
            let keys = insert_frame(&mut values, model, ws, config, markers, &start.local);
            let stance = stance_at(pinned_until, k);
            let frame_pins: Vec<PinnedFoot> = pins.iter().zip(&stance).filter(|(_, s)| **s).map(|(p, _)| *p).collect();
            let inputs = FrameInputs {
                pixels_px: &tracks.pixels_px[k],
                pins: &frame_pins,
                plane,
                sigma_scale: sigma_scale.map(|w| w[k].as_slice()),
            };
            add_frame_factors(&mut graph, model, &shared, &keys, markers, &inputs, s)?;
            frames.push(keys);
        }
        for k in 1..frames.len().saturating_sub(1) {
            let t = &tracks.time_s;
            let h = [t[k] - t[k - 1], t[k + 1] - t[k]];
            add_smoothness(&mut graph, model, [&frames[k - 1], &frames[k], &frames[k + 1]], h, s)?;
        }
        Ok(Pass {
            graph,
            values,
            shared,
            frames,
        })
    }

    /// The values as a start for another pass.
    fn read(&self, model: &Model) -> Result<Start, KinematicsError> {
        Ok(Start {
            camera_wc: self.values.pose(self.shared.camera)?,
            calibration: self.values.vector(self.shared.calibration)?,
            local: self
                .shared
                .local
                .iter()
                .map(|key| self.values.vector(*key))
                .collect::<Result<_, _>>()?,
            configs: self
                .frames
                .iter()
                .map(|keys| read_frame(&self.values, keys, model))
                .collect::<Result<_, _>>()?,
        })
    }
}

/// Marquardt damping: the graph mixes pixels, metres and radians with constraint-tight joint
/// and marker ties, where λI stalls.
fn lm_params(max_iterations: usize) -> LmParams {
    LmParams {
        max_iterations,
        initial_lambda: 1e-6,
        relative_error_tol: 1e-9,
        damping: Damping::Marquardt {
            min_diagonal: 1e-6,
            max_diagonal: 1e40,
        },
        ..LmParams::default()
    }
}

/// Refuse inputs the graph cannot use, naming what is wrong.
fn check_inputs(model: &Model, markers: &[RobotMarker], tracks: &Tracks, s: &Settings) -> Result<(), KinematicsError> {
    let bad = |m: String| Err(KinematicsError::Input(m));
    if markers.is_empty() {
        return bad("no markers: expected at least one marker on the robot".into());
    }
    if let Some(m) = markers.iter().find(|m| m.link >= model.n_links()) {
        return bad(format!(
            "marker {:?}: link index {} is not in the robot",
            m.name, m.link
        ));
    }
    if tracks.time_s.len() < 3 {
        return bad(format!(
            "{} frames: expected at least 3 (smoothness spans three frames)",
            tracks.time_s.len()
        ));
    }
    if tracks
        .time_s
        .windows(2)
        .any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
    {
        return bad("frame times must increase strictly (s)".into());
    }
    if let Some(k) = tracks.pixels_px.iter().position(|row| row.len() != markers.len()) {
        return bad(format!(
            "frame {k} has {} pixels: expected one per marker ({})",
            tracks.pixels_px[k].len(),
            markers.len()
        ));
    }
    if tracks.pixels_px.len() != tracks.time_s.len() {
        return bad("the tracks have a different number of times and pixel rows".into());
    }
    for (name, v) in [
        ("pixel σ (px)", s.pixel_sigma_px),
        ("marker σ (m)", s.marker_sigma_m),
        ("camera position σ (m)", s.camera_position_sigma_m),
        ("camera angle σ (rad)", s.camera_angle_sigma_rad),
        ("joint acceleration σ (rad/s²)", s.joint_acceleration_sigma),
        ("root acceleration σ (m/s²)", s.root_acceleration_sigma),
        ("liftoff rise (m)", s.liftoff_rise_m),
        ("outlier limit (px)", s.outlier_px),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return bad(format!("{name} = {v}: expected a positive number"));
        }
    }
    Ok(())
}

/// Candidate starting poses for the first frame: the neutral pose, and for the built-in robot
/// its crouches from 15° to 75°.
fn first_frame_candidates(model: &Model, ws: &mut Workspace) -> Vec<Configuration> {
    let mut out = vec![model.neutral()];
    for deg in [15.0f64, 30.0, 45.0, 60.0, 75.0] {
        if let Ok(c) = jumping::crouch(model, ws, deg.to_radians()) {
            out.push(c);
        }
    }
    out
}

/// What a single-frame fit holds fixed and what it starts from.
struct FrameFit<'a> {
    model: &'a Model,
    calibration: [f64; N_CAMERA_PARAMS],
    markers: &'a [RobotMarker],
    plane: Option<[f64; 3]>,
    s: &'a Settings,
}

impl FrameFit<'_> {
    /// Fit one frame from `start`: its final error, configuration and camera pose. The camera
    /// is held at `camera_wc` unless `free_camera` (then within its priors about
    /// `prior_wc`); weak priors (1 rad, 1 m) about the start keep a link whose markers were
    /// both lost determined.
    #[allow(clippy::too_many_arguments)]
    fn fit(
        &self,
        ws: &mut Workspace,
        camera_wc: &pamkit::spatial::Pose,
        prior_wc: &pamkit::spatial::Pose,
        free_camera: bool,
        pixels: &[Option<[f64; 2]>],
        pins: &[PinnedFoot],
        start: &Configuration,
    ) -> Result<(f64, Configuration, pamkit::spatial::Pose), KinematicsError> {
        let (model, s) = (self.model, self.s);
        let local: Vec<[f64; 3]> = self.markers.iter().map(|m| m.point_m).collect();
        let mut values = Values::new();
        let mut graph = Graph::new();
        let shared = insert_shared(&mut values, camera_wc, self.calibration, &local);
        let prior = if free_camera { prior_wc } else { camera_wc };
        add_shared_priors(
            &mut graph,
            &shared,
            prior,
            self.calibration,
            self.markers,
            s,
            !free_camera,
        )?;
        let keys = insert_frame(&mut values, model, ws, start, self.markers, &local);
        let inputs = FrameInputs {
            pixels_px: pixels,
            pins,
            plane: self.plane,
            sigma_scale: None,
        };
        add_frame_factors(&mut graph, model, &shared, &keys, self.markers, &inputs, s)?;
        for (key, x) in keys.q.iter().zip(&start.q) {
            graph.add(PriorScalar::new(*key, *x, Noise::isotropic(1, 1.0)?)?);
        }
        if model.is_floating() {
            graph.add(PriorPose::new(keys.pose[0], start.base, Noise::isotropic(6, 1.0)?)?);
        }
        assign_frame(&mut values, &keys, model, ws, start, self.markers, &local)?;
        let report = optimize(&graph, &mut values, lm_params(50))?;
        Ok((
            report.final_error,
            read_frame(&values, &keys, model)?,
            values.pose(shared.camera)?,
        ))
    }
}

/// The camera's pose from the first frame: the robot's shape fitted with the camera at its
/// placement, set on its ground anchors, then the camera freed (within its priors) with the
/// feet pinned, so a camera turned well off its placement starts close.
fn camera_from_first_frame(
    fit: &FrameFit<'_>,
    ws: &mut Workspace,
    placement_wc: &pamkit::spatial::Pose,
    pixels: &[Option<[f64; 2]>],
    pins: &[PinnedFoot],
) -> Result<(Configuration, pamkit::spatial::Pose), KinematicsError> {
    let model = fit.model;
    let mut best: Option<(f64, Configuration)> = None;
    for start in first_frame_candidates(model, ws) {
        let (e, c, _) = fit.fit(ws, placement_wc, placement_wc, false, pixels, &[], &start)?;
        if best.as_ref().is_none_or(|(b, _)| e < *b) {
            best = Some((e, c));
        }
    }
    let Some((_, mut shape)) = best else {
        return Err(KinematicsError::Input("no starting pose for the first frame".into()));
    };
    let contacts: Vec<usize> = pins.iter().map(|p| p.contact).collect();
    let anchors: Vec<Vector3<f64>> = pins.iter().map(|p| p.anchor).collect();
    place_on_anchors(model, ws, &mut shape, &contacts, &anchors);
    let (_, config, camera) = fit.fit(ws, placement_wc, placement_wc, true, pixels, pins, &shape)?;
    Ok((config, camera))
}

/// Each frame fitted alone with the camera at `camera_wc`, each from its predecessor; frames
/// with fewer than [`MIN_MARKERS_PER_FRAME`] markers keep their predecessor's pose.
fn frame_starts(
    fit: &FrameFit<'_>,
    ws: &mut Workspace,
    camera_wc: &pamkit::spatial::Pose,
    first: Configuration,
    tracks: &Tracks,
) -> Result<Vec<Configuration>, KinematicsError> {
    let mut out: Vec<Configuration> = Vec::with_capacity(tracks.time_s.len());
    out.push(first);
    for pixels in &tracks.pixels_px[1..] {
        let prev = out[out.len() - 1].clone();
        let seen = pixels.iter().filter(|p| p.is_some()).count();
        if seen < MIN_MARKERS_PER_FRAME {
            out.push(prev);
            continue;
        }
        let (_, c, _) = fit.fit(ws, camera_wc, camera_wc, false, pixels, &[], &prev)?;
        out.push(c);
    }
    Ok(out)
}

/// Frames a foot must stay risen for its liftoff to count (noise does not lift a foot).
const LIFTOFF_PERSISTENCE: usize = 3;

/// Per contact, the first frame from which its contact point stays more than the liftoff
/// rise above its standing height (the median over the first frames) for
/// [`LIFTOFF_PERSISTENCE`] frames; `None` when it never does.
fn liftoff_frames(model: &Model, ws: &mut Workspace, starts: &[Configuration], s: &Settings) -> Vec<Option<usize>> {
    (0..model.contacts.len())
        .map(|c| {
            let contact = &model.contacts[c];
            let z: Vec<f64> = starts
                .iter()
                .map(|config| {
                    forward_kinematics(model, ws, config);
                    ws.pose[contact.link].transform_point(&contact.point).z
                })
                .collect();
            let mut first: Vec<f64> = z.iter().take(6).copied().collect();
            first.sort_by(f64::total_cmp);
            let standing = first[first.len() / 2];
            (1..z.len()).find(|&k| {
                z[k..(k + LIFTOFF_PERSISTENCE).min(z.len())]
                    .iter()
                    .all(|&h| h - standing > s.liftoff_rise_m)
            })
        })
        .collect()
}

/// RMS reprojection error over every tracked marker and per marker (px; NaN for a marker
/// never tracked), from [`reprojection_errors`].
fn reprojection(pass: &Pass, tracks: &Tracks) -> Result<(f64, Vec<f64>), KinematicsError> {
    let errors = reprojection_errors(pass, tracks)?;
    let n_markers = tracks.pixels_px.first().map_or(0, Vec::len);
    let (mut sum, mut n) = (vec![0.0; n_markers], vec![0usize; n_markers]);
    for (e_row, row) in errors.iter().zip(&tracks.pixels_px) {
        for (m, (e, px)) in e_row.iter().zip(row).enumerate() {
            if px.is_some() {
                sum[m] += e * e;
                n[m] += 1;
            }
        }
    }
    let total = (sum.iter().sum::<f64>() / n.iter().sum::<usize>().max(1) as f64).sqrt();
    let per = sum
        .iter()
        .zip(&n)
        .map(|(s, &c)| if c == 0 { f64::NAN } else { (s / c as f64).sqrt() })
        .collect();
    Ok((total, per))
}
