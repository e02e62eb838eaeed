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
