//! Estimating a 2-DOF arm's joint angles, end-effector position, joint torques and
//! end-effector forces from its muscles' own optical sensors (thesis §3.2), with the
//! baselining of §3.2 "Arm initialization" and §3.3.1.
//!
//! Per trial (rows sharing a `trial` value; the whole log if there is none), the first
//! `baseline` seconds are the nominal-pose window: each muscle's initial contraction is the
//! mean estimate there, the reference angles are the mean encoder angles there (the arm's
//! nominal angles without encoders), and each muscle's force estimate is offset so its mean
//! there equals the known pre-tension (7.5 N in the thesis).

use super::arm::{Arm2Dof, ArmError};
use super::calibration::MuscleCalibration;
use super::filter::{FirLowPass, moving_average};
use super::stats::{ErrorStats, of_planar_errors, of_scalar_errors};
use super::table::{DataTable, TableError};
use crate::units::Dimension;

/// An arm log: per sample, both sensor voltages of all four muscles, and where recorded,
/// encoder angles and the force/torque sensor's end-effector force (ground truth).
#[derive(Debug, Clone, PartialEq)]
pub struct ArmLog {
    /// Time, s.
    pub time: Vec<f64>,
    /// Trial number of each sample (0 for every sample if the log has no `trial` column).
    pub trial: Vec<f64>,
    /// Static-point number (0 = nominal window), if the log has a `point` column.
    pub point: Option<Vec<f64>>,
    /// `[muscle][sample]` length-sensor and pressure-sensor voltages, V, muscles in the order
    /// joint 1 left, joint 1 right, joint 2 left, joint 2 right.
    pub voltages: [[Vec<f64>; 2]; 4],
    /// Encoder angles `[joint][sample]`, rad.
    pub encoders: Option<[Vec<f64>; 2]>,
    /// Measured end-effector force `[axis][sample]`, N (the force the arm exerts).
    pub force: Option<[Vec<f64>; 2]>,
}

impl ArmLog {
    /// Read a log whose voltage columns are `<muscle>_length_V`, `<muscle>_pressure_V` for the
    /// arm's muscle names, with optional `time_s`, `trial`, `point`, `encoder1_deg`,
    /// `encoder2_deg`, `fx_N`, `fy_N` (any units of the same dimension).
    pub fn from_table(t: &DataTable, arm: &Arm2Dof) -> Result<Self, TableError> {
        let n = t.rows();
        let get = |name: &str, dim: Dimension| -> Result<Option<Vec<f64>>, TableError> {
            if t.has(name) {
                Ok(Some(t.values(name, dim)?.to_vec()))
            } else {
                Ok(None)
            }
        };
        let time = match get("time", Dimension::Time)? {
            Some(v) => v,
            None => return Err(t.error("missing column \"time_<unit>\" (a time, e.g. time_s)".into())),
        };
        let names = muscle_order(arm);
        let mut voltages: [[Vec<f64>; 2]; 4] = Default::default();
        for (k, name) in names.iter().enumerate() {
            voltages[k] = [
                t.values(&format!("{name}_length"), Dimension::Voltage)?.to_vec(),
                t.values(&format!("{name}_pressure"), Dimension::Voltage)?.to_vec(),
            ];
        }
        let encoders = match (get("encoder1", Dimension::Angle)?, get("encoder2", Dimension::Angle)?) {
            (Some(a), Some(b)) => Some([a, b]),
            (None, None) => None,
            _ => {
                return Err(
                    t.error("only one encoder column: expected both encoder1_<unit> and encoder2_<unit>".into())
                );
            }
        };
        let force = match (get("fx", Dimension::Force)?, get("fy", Dimension::Force)?) {
            (Some(a), Some(b)) => Some([a, b]),
            (None, None) => None,
            _ => return Err(t.error("only one force column: expected both fx_<unit> and fy_<unit>".into())),
        };
        Ok(Self {
            time,
            trial: get("trial", Dimension::Dimensionless)?.unwrap_or_else(|| vec![0.0; n]),
            point: get("point", Dimension::Dimensionless)?,
            voltages,
            encoders,
            force,
        })
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// Whether the log is empty.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// Sample ranges of consecutive rows with the same trial number.
    pub fn trials(&self) -> Vec<std::ops::Range<usize>> {
        let mut out = Vec::new();
        let mut start = 0;
        for i in 1..=self.len() {
            if i == self.len() || self.trial[i] != self.trial[start] {
                out.push(start..i);
                start = i;
            }
        }
        out
    }
}

/// The arm's muscles as joint 1 left, joint 1 right, joint 2 left, joint 2 right.
pub fn muscle_order(arm: &Arm2Dof) -> [&str; 4] {
    [
        &arm.muscles[0][0],
        &arm.muscles[0][1],
        &arm.muscles[1][0],
        &arm.muscles[1][1],
    ]
    .map(String::as_str)
}

/// Offline smoothing of torque and force estimates, applied within each trial.
#[derive(Debug, Clone, PartialEq)]
pub enum Smoothing {
    /// None.
    None,
    /// Centred moving average over ±N samples (thesis §3.2.2: ±100; dynamic test: 20 points).
    MovingAverage(usize),
    /// A zero-delay linear-phase FIR low-pass (thesis §3.1.2: 20th order, 10 Hz at 100 Hz).
    LowPass(FirLowPass),
}

/// Settings of the estimator.
#[derive(Debug, Clone, PartialEq)]
pub struct EstimateOptions {
    /// Length of the nominal-pose window at the start of each trial, s (thesis: 5 s).
    pub baseline: f64,
    /// How torques and forces are smoothed (thesis: a ±100-sample moving average, §3.2.2).
    pub smoothing: Smoothing,
    /// Offset force estimates to the pre-tension in the nominal window (thesis §3.3.1).
    pub baseline_forces: bool,
}

impl Default for EstimateOptions {
    fn default() -> Self {
        Self {
            baseline: 5.0,
            smoothing: Smoothing::MovingAverage(100),
            baseline_forces: true,
        }
    }
}

/// Estimates per sample, beside the ground truth where the log has it.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmEstimate {
    /// Whether the sample is in its trial's nominal-pose window.
    pub in_baseline: Vec<bool>,
    /// Estimated contraction of each muscle, m.
    pub contraction: Vec<[f64; 4]>,
    /// Estimated (baselined) force of each muscle, N.
    pub muscle_force: Vec<[f64; 4]>,
    /// Estimated joint angles, rad (§3.2.1).
    pub angles: Vec<[f64; 2]>,
    /// Encoder angles, rad.
    pub true_angles: Option<Vec<[f64; 2]>>,
    /// Estimated end-effector position, m.
    pub position: Vec<[f64; 2]>,
    /// End-effector position from the encoders, m.
    pub true_position: Option<Vec<[f64; 2]>>,
    /// Estimated joint torques (Eq. 3.1), smoothed, N·m.
    pub torque: Vec<[f64; 2]>,
    /// Torques from the measured end-effector force, τ = Jᵀf, smoothed, N·m.
    pub true_torque: Option<Vec<[f64; 2]>>,
    /// Estimated end-effector force (Eq. 3.2), smoothed, N; NaN where J is singular.
    pub force: Vec<[f64; 2]>,
    /// Measured end-effector force, smoothed the same way, N.
    pub true_force: Option<Vec<[f64; 2]>>,
    /// Samples where Eq. 3.2 was refused (elbow within 0.06° of straight or folded).
    pub singular_samples: Vec<usize>,
}

/// Why an arm log could not be estimated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EstimateError {
    /// A muscle of the arm has no calibration.
    #[error("no calibration for muscle \"{0}\": the calibration file must have a [[muscle]] with this name")]
    MissingCalibration(String),
    /// A trial without samples in its nominal window.
    #[error("trial {trial} has no samples in its first {baseline} s: the nominal-pose window is needed for baselining")]
    EmptyBaseline {
        /// Trial number.
        trial: f64,
        /// Window length, s.
        baseline: f64,
    },
    /// A nominal-pose window that holds a whole trial: nothing would be left to estimate.
    #[error(
        "baseline {baseline} s covers all of trial {trial} ({duration:.3} s of samples): the nominal-pose window must end before the motion it baselines"
    )]
    BaselineCoversTrial {
        /// Trial number.
        trial: f64,
        /// Window length, s.
        baseline: f64,
        /// The trial's duration, s.
        duration: f64,
    },
    /// An arm computation failed.
    #[error(transparent)]
    Arm(#[from] ArmError),
}

/// Estimate the arm's state from `log` with the muscles' `calibrations` (thesis §3.2).
pub fn estimate_arm(
    arm: &Arm2Dof,
    calibrations: &[MuscleCalibration],
    log: &ArmLog,
    opt: &EstimateOptions,
) -> Result<ArmEstimate, EstimateError> {
    let order = muscle_order(arm);
    let mut cal = Vec::with_capacity(4);
    for name in order {
        cal.push(
            calibrations
                .iter()
                .find(|c| c.name == name)
                .ok_or_else(|| EstimateError::MissingCalibration(name.to_string()))?,
        );
    }
    let n = log.len();
    let mut contraction = vec![[0.0; 4]; n];
    let mut muscle_force = vec![[0.0; 4]; n];
    for i in 0..n {
        for k in 0..4 {
            let (c, f) = cal[k].estimate(log.voltages[k][0][i], log.voltages[k][1][i]);
            contraction[i][k] = c;
            muscle_force[i][k] = f;
        }
    }
    let true_angles: Option<Vec<[f64; 2]>> = log
        .encoders
        .as_ref()
        .map(|e| (0..n).map(|i| [e[0][i], e[1][i]]).collect());
    let mut in_baseline = vec![false; n];
    let mut angles = vec![[0.0; 2]; n];
    let mut raw_torque = vec![[0.0; 2]; n];
    for range in log.trials() {
        let t0 = log.time[range.start];
        let window: Vec<usize> = range.clone().filter(|&i| log.time[i] - t0 < opt.baseline).collect();
        if window.is_empty() {
            return Err(EstimateError::EmptyBaseline {
                trial: log.trial[range.start],
                baseline: opt.baseline,
            });
        }
        if window.len() == range.len() {
            return Err(EstimateError::BaselineCoversTrial {
                trial: log.trial[range.start],
                baseline: opt.baseline,
                duration: log.time[range.end - 1] - t0,
            });
        }
        let mean = |f: &dyn Fn(usize) -> f64| window.iter().map(|&i| f(i)).sum::<f64>() / window.len() as f64;
        let c0: [f64; 4] = std::array::from_fn(|k| mean(&|i| contraction[i][k]));
        let q0: [f64; 2] = match &true_angles {
            Some(q) => std::array::from_fn(|j| mean(&|i| q[i][j])),
            None => arm.nominal_angles,
        };
        let offset: [f64; 4] = std::array::from_fn(|k| {
            if opt.baseline_forces {
                arm.pretension - mean(&|i| muscle_force[i][k])
            } else {
                0.0
            }
        });
        for &i in &window {
            in_baseline[i] = true;
        }
        for i in range {
            for k in 0..4 {
                muscle_force[i][k] += offset[k];
            }
            for j in 0..2 {
                let (l, r) = (2 * j, 2 * j + 1);
                angles[i][j] = arm.joint_angle_from_contractions(
                    j,
                    [contraction[i][l], contraction[i][r]],
                    [c0[l], c0[r]],
                    q0[j],
                )?;
                raw_torque[i][j] = Arm2Dof::joint_torque(muscle_force[i][l], muscle_force[i][r], arm.pulley_radius[j]);
            }
        }
    }
    let position: Vec<[f64; 2]> = angles.iter().map(|&q| arm.end_effector(q)).collect();
    let true_position = true_angles
        .as_ref()
        .map(|q| q.iter().map(|&q| arm.end_effector(q)).collect());
    // Eq. 3.2 with the encoder angles where there are encoders (thesis §3.3.1).
    let jac_q = true_angles.as_ref().unwrap_or(&angles);
    let torque = smooth(log, &raw_torque, &opt.smoothing);
    let mut force = vec![[f64::NAN; 2]; n];
    let mut singular_samples = Vec::new();
    for i in 0..n {
        match arm.end_effector_force(jac_q[i], torque[i]) {
            Ok(f) => force[i] = f,
            Err(ArmError::NearSingular { .. }) => singular_samples.push(i),
            Err(e) => return Err(e.into()),
        }
    }
    let (true_torque, true_force) = match &log.force {
        Some(f) => {
            let measured: Vec<[f64; 2]> = (0..n).map(|i| [f[0][i], f[1][i]]).collect();
            let tau: Vec<[f64; 2]> = (0..n)
                .map(|i| {
                    let j = arm.jacobian(jac_q[i]);
                    let (fx, fy) = (measured[i][0], measured[i][1]);
                    [j[0][0] * fx + j[1][0] * fy, j[0][1] * fx + j[1][1] * fy]
                })
                .collect();
            (
                Some(smooth(log, &tau, &opt.smoothing)),
                Some(smooth(log, &measured, &opt.smoothing)),
            )
        }
        None => (None, None),
    };
    Ok(ArmEstimate {
        in_baseline,
        contraction,
        muscle_force,
        angles,
        true_angles,
        position,
        true_position,
        torque,
        true_torque,
        force,
        true_force,
        singular_samples,
    })
}

/// Estimation errors against the ground truth, as in thesis Tables 3.2–3.3 (SI: m, rad,
/// N·m, N), over the samples outside the nominal-pose windows (and, for static-point logs,
/// the held points only).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ArmErrors {
    /// Samples compared.
    pub samples: usize,
    /// End-effector position (Euclidean), m.
    pub position: Option<ErrorStats>,
    /// Joint angles, rad.
    pub angles: [Option<ErrorStats>; 2],
    /// Joint torques, N·m.
    pub torque: [Option<ErrorStats>; 2],
    /// End-effector force components x, y, N.
    pub force: [Option<ErrorStats>; 2],
}

/// Thesis Tables 3.2–3.3: max, mean and standard deviation of each estimate's error.
pub fn error_statistics(est: &ArmEstimate, log: &ArmLog) -> ArmErrors {
    let keep: Vec<usize> = (0..log.len())
        .filter(|&i| !est.in_baseline[i] && log.point.as_ref().is_none_or(|p| p[i] > 0.0))
        .collect();
    let pick2 = |v: &[[f64; 2]], d: usize| keep.iter().map(|&i| v[i][d]).collect::<Vec<f64>>();
    let scalar = |e: &[[f64; 2]], t: &Option<Vec<[f64; 2]>>, d: usize| {
        t.as_ref().and_then(|t| {
            let pairs: Vec<(f64, f64)> = pick2(e, d)
                .into_iter()
                .zip(pick2(t, d))
                .filter(|(a, b)| a.is_finite() && b.is_finite())
                .collect();
            let (a, b): (Vec<f64>, Vec<f64>) = pairs.into_iter().unzip();
            of_scalar_errors(&a, &b).ok()
        })
    };
    let position = est.true_position.as_ref().and_then(|t| {
        let e: Vec<[f64; 2]> = keep.iter().map(|&i| est.position[i]).collect();
        let t: Vec<[f64; 2]> = keep.iter().map(|&i| t[i]).collect();
        of_planar_errors(&e, &t).ok()
    });
    ArmErrors {
        samples: keep.len(),
        position,
        angles: [0, 1].map(|d| scalar(&est.angles, &est.true_angles, d)),
        torque: [0, 1].map(|d| scalar(&est.torque, &est.true_torque, d)),
        force: [0, 1].map(|d| scalar(&est.force, &est.true_force, d)),
    }
}

/// Moving average of both components within each trial.
fn smooth(log: &ArmLog, v: &[[f64; 2]], how: &Smoothing) -> Vec<[f64; 2]> {
    let mut out = v.to_vec();
    if matches!(how, Smoothing::None | Smoothing::MovingAverage(0)) {
        return out;
    }
    for range in log.trials() {
        for d in 0..2 {
            let x: Vec<f64> = range.clone().map(|i| v[i][d]).collect();
            let y = match how {
                Smoothing::MovingAverage(n) => moving_average(&x, *n),
                Smoothing::LowPass(f) => f.filter(&x),
                Smoothing::None => x,
            };
            for (k, y) in y.into_iter().enumerate() {
                out[range.start + k][d] = y;
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calib::polynomial::Polynomial2;
    use approx::assert_relative_eq;

    /// Contraction = L·1 cm/V + P·0.5 mm/V, force = 20 N/V·P − 4 N/V·L: a calibration that
    /// is exact on data made from the same maps.
    fn linear_calibration(name: &str) -> MuscleCalibration {
        MuscleCalibration {
            name: name.into(),
            contraction: Polynomial2 {
                terms: vec![(1, 0, 0.01), (0, 1, 0.0005)],
            },
            force: Polynomial2 {
                terms: vec![(0, 1, 20.0), (1, 0, -4.0)],
            },
        }
    }

    /// Voltages that make the linear calibration return contraction `c` and force `f`.
    fn voltages(c: f64, f: f64) -> [f64; 2] {
        // c = 0.01 L + 0.0005 P, f = 20 P − 4 L.
        let det = 0.01 * 20.0 + 0.0005 * 4.0;
        [(20.0 * c - 0.0005 * f) / det, (0.01 * f + 4.0 * c) / det]
    }

    /// A noise-free log: the arm held at nominal for 5 s, then swept through `q(t)`, with the
    /// muscles pulling `tension(t)` and an F/T sensor reading (Jᵀ)⁻¹τ.
    fn log(arm: &Arm2Dof, tension: impl Fn(f64, usize) -> f64) -> ArmLog {
        let dt = 0.01;
        let n = 1500;
        let mut l = ArmLog {
            time: vec![],
            trial: vec![],
            point: None,
            voltages: Default::default(),
            encoders: Some([vec![], vec![]]),
            force: Some([vec![], vec![]]),
        };
        for i in 0..n {
            let t = i as f64 * dt;
            let s = if t < 5.0 { 0.0 } else { ((t - 5.0) * 0.7).sin() };
            let q = [arm.nominal_angles[0] + 0.4 * s, arm.nominal_angles[1] - 0.3 * s];
            let mut f = [0.0; 4];
            for k in 0..4 {
                f[k] = if t < 5.0 { arm.pretension } else { tension(t, k) };
            }
            let tau = [
                Arm2Dof::joint_torque(f[0], f[1], arm.pulley_radius[0]),
                Arm2Dof::joint_torque(f[2], f[3], arm.pulley_radius[1]),
            ];
            let fee = arm.end_effector_force(q, tau).unwrap();
            l.time.push(t);
            l.trial.push(1.0);
            for j in 0..2 {
                let c = arm.muscle_contractions(j, q[j]).unwrap();
                for side in 0..2 {
                    let v = voltages(c[side], f[2 * j + side]);
                    l.voltages[2 * j + side][0].push(v[0]);
                    l.voltages[2 * j + side][1].push(v[1]);
                }
                l.encoders.as_mut().unwrap()[j].push(q[j]);
                l.force.as_mut().unwrap()[j].push(fee[j]);
            }
        }
        l
    }

    fn cals() -> Vec<MuscleCalibration> {
        ["m1", "m2", "m3", "m4"].iter().map(|n| linear_calibration(n)).collect()
    }

    #[test]
    fn noise_free_angles_positions_torques_and_forces_equal_the_truth() {
        let arm = Arm2Dof::thesis();
        let l = log(&arm, |t, k| 7.5 + (k as f64 + 1.0) * (t * 0.3).sin().abs());
        let opt = EstimateOptions {
            smoothing: Smoothing::None,
            ..Default::default()
        };
        let e = estimate_arm(&arm, &cals(), &l, &opt).unwrap();
        let tq = e.true_angles.as_ref().unwrap();
        let tp = e.true_position.as_ref().unwrap();
        let (tt, tf) = (e.true_torque.as_ref().unwrap(), e.true_force.as_ref().unwrap());
        for i in 0..l.len() {
            for d in 0..2 {
                assert_relative_eq!(e.angles[i][d], tq[i][d], epsilon = 1e-9);
                assert_relative_eq!(e.position[i][d], tp[i][d], epsilon = 1e-9);
                assert_relative_eq!(e.torque[i][d], tt[i][d], epsilon = 1e-9);
                assert_relative_eq!(e.force[i][d], tf[i][d], epsilon = 1e-8);
            }
        }
        assert!(e.in_baseline[0] && e.in_baseline[499] && !e.in_baseline[500]);
        assert!(e.singular_samples.is_empty());
        let errs = error_statistics(&e, &l);
        assert_eq!(errs.samples, 1000);
        assert!(errs.position.unwrap().max < 1e-9 && errs.force[1].unwrap().max < 1e-8);
    }

    #[test]
    fn baselining_removes_a_constant_force_offset() {
        let arm = Arm2Dof::thesis();
        let l = log(&arm, |t, k| 7.5 + k as f64 * t.sin().abs());
        let mut shifted = cals();
        for c in &mut shifted {
            c.force.terms.push((0, 0, 3.0));
        }
        let opt = EstimateOptions {
            smoothing: Smoothing::None,
            ..Default::default()
        };
        let e = estimate_arm(&arm, &shifted, &l, &opt).unwrap();
        let tt = e.true_torque.unwrap();
        for i in 0..l.len() {
            assert_relative_eq!(e.torque[i][0], tt[i][0], epsilon = 1e-9);
        }
        let raw = estimate_arm(
            &arm,
            &shifted,
            &l,
            &EstimateOptions {
                baseline_forces: false,
                ..opt
            },
        )
        .unwrap();
        assert_relative_eq!(raw.muscle_force[0][0], 10.5, epsilon = 1e-9);
    }

    #[test]
    fn missing_calibration_and_empty_window_are_errors() {
        let arm = Arm2Dof::thesis();
        let l = log(&arm, |_, _| 7.5);
        let e = estimate_arm(&arm, &cals()[..3], &l, &EstimateOptions::default()).unwrap_err();
        assert_eq!(e, EstimateError::MissingCalibration("m4".into()));
        let e = estimate_arm(
            &arm,
            &cals(),
            &l,
            &EstimateOptions {
                baseline: 0.0,
                ..Default::default()
            },
        )
        .unwrap_err();
        assert!(matches!(e, EstimateError::EmptyBaseline { .. }));
        // A window longer than the trial leaves nothing to estimate (it wrote empty tables).
        let e = estimate_arm(
            &arm,
            &cals(),
            &l,
            &EstimateOptions {
                baseline: 1e9,
                ..Default::default()
            },
        )
        .unwrap_err();
        assert!(matches!(e, EstimateError::BaselineCoversTrial { .. }), "{e}");
        assert!(e.to_string().contains("covers all of trial"), "{e}");
    }

    #[test]
    fn logs_are_read_from_tables_with_units() {
        let arm = Arm2Dof::thesis();
        let mut text = String::from("time_ms,trial,");
        for m in ["m1", "m2", "m3", "m4"] {
            text += &format!("{m}_length_mV,{m}_pressure_V,");
        }
        text += "encoder1_deg,encoder2_deg\n";
        text += "0,1,1000,2,1000,2,1000,2,1000,2,-22.5,45\n10,2,1000,2,1000,2,1000,2,1000,2,-22.5,45\n";
        let t = DataTable::parse(&text, "log.csv").unwrap();
        let l = ArmLog::from_table(&t, &arm).unwrap();
        assert_relative_eq!(l.time[1], 0.01);
        assert_relative_eq!(l.voltages[3][0][0], 1.0);
        assert_relative_eq!(l.encoders.as_ref().unwrap()[0][0], (-22.5f64).to_radians());
        assert!(l.force.is_none());
        assert_eq!(l.trials(), vec![0..1, 1..2]);
        let bad = DataTable::parse("time_s,m1_length_V\n0,1\n", "log.csv").unwrap();
        let e = ArmLog::from_table(&bad, &arm).unwrap_err().to_string();
        assert!(e.contains("m1_pressure"), "{e}");
    }
}
