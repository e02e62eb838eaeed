//! Errors between a measured and a simulated channel at an offset, and the thesis' summary
//! groups of them (Tables 5.2–5.3): muscle pressure RMS per muscle, joint angle RMS per joint,
//! torso location RMSE and jump height error.

use super::ChannelReport;
use super::align::{Knot, knots};
use super::table::TimeSeries;

/// The error of one channel at one offset, in the channel's unit (measured − simulated).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ErrorStats {
    /// Root mean square error.
    pub rms: f64,
    /// Mean error (the bias).
    pub mean: f64,
    /// The measured samples used: those inside the shifted simulated series.
    pub samples: usize,
}

/// The error of measured values `ym` (at times `tm`) against simulated values `ys` (at times
/// `ts`) shifted by `tau` (measured(t) ≈ simulated(t − τ)), over the measured samples inside
/// the shifted simulated series with a value on both sides (NaN is no value); `None` when
/// there is none.
pub fn error_stats(tm: &[f64], ym: &[f64], ts: &[f64], ys: &[f64], tau: f64) -> Option<ErrorStats> {
    let mut k: Vec<Knot> = Vec::new();
    knots(tm, ts, tau, &mut k);
    let (n, sum, sum_sq) = k
        .iter()
        .map(|knot| ym.get(knot.measured).copied().unwrap_or(f64::NAN) - knot.value(ys))
        .filter(|e| e.is_finite())
        .fold((0usize, 0.0, 0.0), |(n, s, q), e| (n + 1, s + e, q + e * e));
    (n > 0).then(|| ErrorStats {
        rms: (sum_sq / n as f64).sqrt(),
        mean: sum / n as f64,
        samples: n,
    })
}

/// One muscle's pressure RMS error (a `<muscle>_pressure_kPa` column other than the tank's).
#[derive(Debug, Clone, PartialEq)]
pub struct PressureRms {
    /// The muscle (the column name before `_pressure_kPa`), e.g. `knee_r`.
    pub muscle: String,
    /// The column compared.
    pub column: String,
    /// RMS error at the best offset, kPa.
    pub rms_kpa: f64,
}

/// One joint's angle RMS error (a `<joint>_angle_rad` or `<joint>_angle_deg` column).
#[derive(Debug, Clone, PartialEq)]
pub struct AngleRms {
    /// The joint, e.g. `hip_l`.
    pub joint: String,
    /// The column compared.
    pub column: String,
    /// RMS error at the best offset, rad.
    pub rms_rad: f64,
}

impl AngleRms {
    /// The RMS error in degrees, as the thesis reports it.
    pub fn rms_deg(&self) -> f64 {
        self.rms_rad.to_degrees()
    }
}

/// The torso location RMSE: the RMS distance between measured and simulated root-link
/// positions in the x–z plane, at the best offset.
#[derive(Debug, Clone, PartialEq)]
pub struct TorsoLocation {
    /// The x column, `<root>_x_m`.
    pub x_column: String,
    /// The z column, `<root>_z_m`.
    pub z_column: String,
    /// √(mean(Δx² + Δz²)), m.
    pub rmse_m: f64,
}

/// The jump height of each series: the highest root-link height minus its first value (the
/// thesis measures from the standing height instead, which neither series holds; when both
/// start from the same crouch the two errors agree, and the highest heights are kept too).
#[derive(Debug, Clone, PartialEq)]
pub struct JumpHeight {
    /// The height column, `<root>_z_m`.
    pub column: String,
    /// The measured series' jump height, m.
    pub measured_m: f64,
    /// The simulated series' jump height, m.
    pub simulated_m: f64,
    /// The measured series' highest root-link height, m.
    pub measured_highest_m: f64,
    /// The simulated series' highest root-link height, m.
    pub simulated_highest_m: f64,
}

impl JumpHeight {
    /// Measured minus simulated, m.
    pub fn error_m(&self) -> f64 {
        self.measured_m - self.simulated_m
    }
}

/// The thesis' summary of a comparison (Tables 5.2–5.3), from the compared channels.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ThesisGroups {
    /// Muscle pressure RMS per muscle, in column order.
    pub pressure: Vec<PressureRms>,
    /// Joint angle RMS per joint, in column order.
    pub angle: Vec<AngleRms>,
    /// Torso location RMSE, when both `<root>_x_m` and `<root>_z_m` were compared.
    pub torso_location: Option<TorsoLocation>,
    /// Jump heights, when `<root>_z_m` was compared.
    pub jump_height: Option<JumpHeight>,
}

impl ThesisGroups {
    /// The mean of the muscles' pressure RMS errors, kPa ("average muscle pressure RMS error").
    pub fn mean_pressure_rms_kpa(&self) -> Option<f64> {
        mean(self.pressure.iter().map(|p| p.rms_kpa))
    }

    /// The mean of the joints' angle RMS errors, deg.
    pub fn mean_angle_rms_deg(&self) -> Option<f64> {
        mean(self.angle.iter().map(AngleRms::rms_deg))
    }
}

/// The mean of `xs`, `None` when empty.
fn mean(xs: impl Iterator<Item = f64>) -> Option<f64> {
    let (n, s) = xs.fold((0usize, 0.0), |(n, s), x| (n + 1, s + x));
    (n > 0).then(|| s / n as f64)
}

/// The highest value.
fn highest(values: &[f64]) -> f64 {
    values.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

/// The highest value minus the first.
fn rise(values: &[f64]) -> f64 {
    values.first().map_or(0.0, |first| highest(values) - first)
}

/// The thesis groups of the compared `channels` of `measured` against `simulated`, with `root`
/// the link whose `<root>_x_m`, `<root>_z_m` columns are the torso location. Jump heights are
/// taken over each whole series (they do not depend on the offset).
pub fn thesis_groups(
    channels: &[ChannelReport],
    measured: &TimeSeries,
    simulated: &TimeSeries,
    root: &str,
) -> ThesisGroups {
    let mut groups = ThesisGroups::default();
    for c in channels {
        let name = c.column.as_str();
        if let Some(muscle) = name
            .strip_suffix("_pressure_kPa")
            .filter(|m| !m.is_empty() && *m != "tank")
        {
            groups.pressure.push(PressureRms {
                muscle: muscle.to_string(),
                column: name.to_string(),
                rms_kpa: c.at_offset.rms,
            });
        }
        let angle = name
            .strip_suffix("_angle_rad")
            .map(|j| (j, c.at_offset.rms))
            .or_else(|| {
                name.strip_suffix("_angle_deg")
                    .map(|j| (j, c.at_offset.rms.to_radians()))
            });
        if let Some((joint, rms_rad)) = angle.filter(|(j, _)| !j.is_empty()) {
            groups.angle.push(AngleRms {
                joint: joint.to_string(),
                column: name.to_string(),
                rms_rad,
            });
        }
    }
    let (x, z) = (format!("{root}_x_m"), format!("{root}_z_m"));
    let find = |n: &str| channels.iter().find(|c| c.column == n);
    if let (Some(cx), Some(cz)) = (find(&x), find(&z)) {
        groups.torso_location = Some(TorsoLocation {
            rmse_m: (cx.at_offset.rms.powi(2) + cz.at_offset.rms.powi(2)).sqrt(),
            x_column: x,
            z_column: z.clone(),
        });
    }
    if find(&z).is_some()
        && let (Some(m), Some(s)) = (measured.column(&z), simulated.column(&z))
    {
        groups.jump_height = Some(JumpHeight {
            measured_m: rise(&m.values),
            simulated_m: rise(&s.values),
            measured_highest_m: highest(&m.values),
            simulated_highest_m: highest(&s.values),
            column: z,
        });
    }
    groups
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_constant_bias_is_its_own_rms_and_mean() {
        let t: Vec<f64> = (0..200).map(|i| 1e-3 * f64::from(i)).collect();
        let ys: Vec<f64> = t.iter().map(|t| (20.0 * t).sin()).collect();
        for b in [1.0, -0.25, 3e3] {
            let ym: Vec<f64> = ys.iter().map(|y| y + b).collect();
            let e = error_stats(&t, &ym, &t, &ys, 0.0).unwrap();
            assert!((e.rms - f64::abs(b)).abs() <= 1e-12 * b.abs(), "{b}: {e:?}");
            assert!((e.mean - b).abs() <= 1e-12 * b.abs(), "{b}: {e:?}");
            assert_eq!(e.samples, 200);
        }
    }

    #[test]
    fn errors_use_only_the_samples_inside_the_shifted_series() {
        let t: Vec<f64> = (0..=10).map(f64::from).collect();
        let y: Vec<f64> = t.iter().map(|t| 2.0 * t).collect();
        // measured(t) = simulated(t − 2.5): a pure shift of a line is recovered exactly, on the
        // 8 measured samples from t = 3 to 10.
        let ym: Vec<f64> = t.iter().map(|t| 2.0 * (t - 2.5)).collect();
        let e = error_stats(&t, &ym, &t, &y, 2.5).unwrap();
        assert_eq!(e.samples, 8);
        assert!(e.rms < 1e-14, "{e:?}");
        // At zero offset every sample is 5 low.
        let e = error_stats(&t, &ym, &t, &y, 0.0).unwrap();
        assert_eq!((e.samples, e.rms, e.mean), (11, 5.0, -5.0));
        assert_eq!(error_stats(&t, &ym, &t, &y, 20.0), None);
        // Samples without a value on either side are left out.
        let mut gappy = ym.clone();
        gappy[4] = f64::NAN;
        let mut ys = y.clone();
        ys[7] = f64::NAN;
        let e = error_stats(&t, &gappy, &t, &ys, 0.0).unwrap();
        assert_eq!((e.samples, e.rms, e.mean), (9, 5.0, -5.0));
    }

    #[test]
    fn rise_is_the_highest_value_above_the_first() {
        assert!((rise(&[1.1, 1.0, 1.3, 1.2]) - 0.2).abs() < 1e-15);
        assert_eq!(rise(&[1.0, 0.5]), 0.0);
        assert_eq!(rise(&[]), 0.0);
        assert_eq!(highest(&[1.1, 1.0, 1.3, 1.2]), 1.3);
    }
}
