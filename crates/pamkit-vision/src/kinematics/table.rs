//! The kinematics as `pamkit simulate`'s trajectory columns, and their errors against a known
//! truth (a synthetic jump's), the joint-angle and torso-location rows of thesis Table 5.3.

use super::Kinematics;
use pamkit::compare::TimeSeries;
use pamkit::compare::align::interpolate;
use pamkit::multibody::{Model, Workspace, forward_kinematics};
use pamkit::sim::roll_pitch_yaw;
use std::fmt::Write as _;

/// Column names: `time_s`, each joint's `{joint}_angle_rad`, the root's position and
/// roll–pitch–yaw (`simulate`'s names), and the markers tracked in the frame.
pub fn kinematics_columns(model: &Model) -> Vec<String> {
    let mut h = vec!["time_s".to_string()];
    h.extend(model.q_names().iter().map(|j| format!("{j}_angle_rad")));
    let root = &model.links[0].name;
    for s in ["x_m", "y_m", "z_m", "roll_rad", "pitch_rad", "yaw_rad"] {
        h.push(format!("{root}_{s}"));
    }
    h.push("markers_seen".into());
    h
}

/// One row of numbers per frame, in [`kinematics_columns`] order.
fn rows(model: &Model, k: &Kinematics) -> Vec<Vec<f64>> {
    let mut ws = Workspace::new(model);
    k.frames
        .iter()
        .map(|f| {
            forward_kinematics(model, &mut ws, &f.config);
            let root = ws.pose[0];
            let rpy = roll_pitch_yaw(&root);
            let mut row = vec![f.time_s];
            row.extend(&f.config.q);
            row.extend([root.trans.x, root.trans.y, root.trans.z, rpy.x, rpy.y, rpy.z]);
            row.push(f.markers_seen as f64);
            row
        })
        .collect()
}

/// The kinematics CSV: a header of [`kinematics_columns`], then one row per frame.
pub fn kinematics_csv(model: &Model, k: &Kinematics) -> String {
    let mut s = kinematics_columns(model).join(",");
    s.push('\n');
    for row in rows(model, k) {
        let cells: Vec<String> = row.iter().map(|x| format!("{x}")).collect();
        let _ = writeln!(s, "{}", cells.join(","));
    }
    s
}

/// Errors of estimated kinematics against a truth sampled at (or around) the same times.
#[derive(Debug, Clone, PartialEq)]
pub struct KinematicsErrors {
    /// Per joint, its RMS angle error (rad).
    pub joint_rms_rad: Vec<(String, f64)>,
    /// RMS over all joints and frames (rad).
    pub joints_rms_rad: f64,
    /// RMS distance of the root's position from the truth (m).
    pub torso_rmse_m: f64,
    /// Estimated minus true apex root height (m).
    pub apex_error_m: f64,
    /// Frames compared.
    pub frames: usize,
}

/// The errors of `k` against `truth` (columns named as [`kinematics_columns`]), interpolated
/// linearly to each frame's time; frames outside the truth's time span are left out.
pub fn errors_against(model: &Model, k: &Kinematics, truth: &TimeSeries) -> Result<KinematicsErrors, String> {
    let names = kinematics_columns(model);
    let root = &model.links[0].name;
    let col = |name: &str| {
        truth.column(name).map(|c| c.values.as_slice()).ok_or_else(|| {
            format!(
                "{}: no column {name:?}: expected the truth in `pamkit simulate`'s columns",
                truth.source_name
            )
        })
    };
    let joints: Vec<&str> = model.q_names();
    let joint_cols: Vec<&[f64]> = joints
        .iter()
        .map(|j| col(&format!("{j}_angle_rad")))
        .collect::<Result<_, _>>()?;
    let pos_cols: Vec<&[f64]> = ["x_m", "y_m", "z_m"]
        .iter()
        .map(|s| col(&format!("{root}_{s}")))
        .collect::<Result<_, _>>()?;
    let rows = rows(model, k);
    let nq = joints.len();
    let (mut sq, mut pos2, mut n) = (vec![0.0; nq], 0.0, 0usize);
    let (mut apex_est, mut apex_true) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    for row in &rows {
        let t = row[0];
        let truth_q: Option<Vec<f64>> = joint_cols.iter().map(|c| interpolate(&truth.time, c, t)).collect();
        let truth_p: Option<Vec<f64>> = pos_cols.iter().map(|c| interpolate(&truth.time, c, t)).collect();
        let (Some(tq), Some(tp)) = (truth_q, truth_p) else {
            continue;
        };
        for j in 0..nq {
            sq[j] += (row[1 + j] - tq[j]).powi(2);
        }
        pos2 += (0..3).map(|d| (row[1 + nq + d] - tp[d]).powi(2)).sum::<f64>();
        apex_est = apex_est.max(row[1 + nq + 2]);
        apex_true = apex_true.max(tp[2]);
        n += 1;
    }
    if n == 0 {
        return Err(format!(
            "{}: no frame time lies within the truth's times ({} columns compared)",
            truth.source_name,
            names.len()
        ));
    }
    let joint_rms_rad: Vec<(String, f64)> = joints
        .iter()
        .zip(&sq)
        .map(|(j, s)| (j.to_string(), (s / n as f64).sqrt()))
        .collect();
    Ok(KinematicsErrors {
        joints_rms_rad: (sq.iter().sum::<f64>() / (n * nq.max(1)) as f64).sqrt(),
        joint_rms_rad,
        torso_rmse_m: (pos2 / n as f64).sqrt(),
        apex_error_m: apex_est - apex_true,
        frames: n,
    })
}

/// The root's standing height (m): its height above the lowest contact at the neutral pose,
/// the reference of `simulate`'s jump height.
pub fn standing_height_m(model: &Model) -> f64 {
    let mut ws = Workspace::new(model);
    forward_kinematics(model, &mut ws, &model.neutral());
    let lowest = model
        .contacts
        .iter()
        .map(|c| ws.pose[c.link].transform_point(&c.point).z)
        .fold(f64::INFINITY, f64::min);
    ws.pose[0].trans.z - if lowest.is_finite() { lowest } else { 0.0 }
}

/// The jump height read from the video: the highest root height over the standing height (m).
pub fn jump_height_m(model: &Model, k: &Kinematics) -> f64 {
    let mut ws = Workspace::new(model);
    let top = k
        .frames
        .iter()
        .map(|f| {
            forward_kinematics(model, &mut ws, &f.config);
            ws.pose[0].trans.z
        })
        .fold(f64::NEG_INFINITY, f64::max);
    top - standing_height_m(model)
}

/// RMS differences between two readings of the same frames: all joints (rad) and the root's
/// position (m).
pub fn differences(model: &Model, a: &Kinematics, b: &Kinematics) -> (f64, f64) {
    let (ra, rb) = (rows(model, a), rows(model, b));
    let nq = model.nq;
    let (mut q2, mut p2, mut n) = (0.0, 0.0, 0usize);
    for (x, y) in ra.iter().zip(&rb) {
        q2 += (1..1 + nq).map(|i| (x[i] - y[i]).powi(2)).sum::<f64>();
        p2 += (1 + nq..4 + nq).map(|i| (x[i] - y[i]).powi(2)).sum::<f64>();
        n += 1;
    }
    let n = n.max(1) as f64;
    ((q2 / (n * nq.max(1) as f64)).sqrt(), (p2 / n).sqrt())
}

/// One reading's summary for the report.
fn reading_json(model: &Model, k: &Kinematics, truth: Option<&KinematicsErrors>) -> serde_json::Value {
    let placement = crate::placement::Placement::of_pose(&k.pose);
    let names: Vec<&str> = model.contacts.iter().map(|c| c.name.as_str()).collect();
    let liftoff: serde_json::Map<String, serde_json::Value> = names
        .iter()
        .zip(&k.liftoff_frame)
        .map(|(n, f)| {
            let v = f.map_or(serde_json::Value::Null, |f| serde_json::json!(k.frames[f].time_s));
            (n.to_string(), v)
        })
        .collect();
    let mut v = serde_json::json!({
        "camera_model": k.camera_model.name(),
        "reprojection_rms_px": k.reprojection_rms_px,
        "jump_height_m": jump_height_m(model, k),
        "liftoff_time_s": liftoff,
        "camera_placement": {
            "position_m": placement.position_m,
            "look_at_m": placement.look_at_m,
            "up": placement.up,
        },
        "camera_params_fx_fy_s_cx_cy_k1_k2_p1_p2": k.camera.params(),
        "outliers_dropped": k.rejected.len(),
        "outliers": k.rejected.iter().map(|&(f, m, e)| serde_json::json!({"frame": f, "marker_index": m, "error_px": e})).collect::<Vec<_>>(),
        "solve": {
            "passes": k.passes,
            "iterations": k.report.iterations,
            "termination": k.report.termination.to_string(),
            "final_error": k.report.final_error,
            "time_s": k.report.time.as_secs_f64(),
            "variables": k.size.0,
            "factors": k.size.1,
        },
    });
    if let Some(e) = truth {
        v["against_truth"] = serde_json::json!({
            "frames": e.frames,
            "joints_rms_deg": e.joints_rms_rad.to_degrees(),
            "joint_rms_deg": e.joint_rms_rad.iter().map(|(j, r)| (j.clone(), serde_json::json!(r.to_degrees()))).collect::<serde_json::Map<_, _>>(),
            "torso_rmse_mm": e.torso_rmse_m * 1e3,
            "apex_error_mm": e.apex_error_m * 1e3,
        });
    }
    v
}

/// `kinematics.json`: both readings (the projection model and the planar assumption), how far
/// apart they are, and with a truth each one's errors (thesis Table 5.3's kinematic rows).
pub fn kinematics_json(
    model: &Model,
    projection: &Kinematics,
    planar: &Kinematics,
    truth: Option<(&KinematicsErrors, &KinematicsErrors)>,
) -> String {
    let (dq, dp) = differences(model, projection, planar);
    let v = serde_json::json!({
        "frames": projection.frames.len(),
        "standing_height_m": standing_height_m(model),
        "projection": reading_json(model, projection, truth.map(|t| t.0)),
        "planar": reading_json(model, planar, truth.map(|t| t.1)),
        "planar_minus_projection": {
            "joints_rms_deg": dq.to_degrees(),
            "torso_rms_mm": dp * 1e3,
        },
    });
    serde_json::to_string_pretty(&v).unwrap_or_default() + "\n"
}
