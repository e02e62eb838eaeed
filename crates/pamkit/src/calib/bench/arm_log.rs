//! The arm experiments' log format (100 Hz, one row per sample): the columns the thesis'
//! Python logger would record (§3.1.2), with the header names the estimator reads.

use super::rig::Reading;
use super::{Column, Dataset, logged};

/// Arm log columns, in order (a `point` column follows for static points).
pub const ARM_COLUMNS: [&str; 14] = [
    "time_s",
    "trial",
    "m1_length_V",
    "m1_pressure_V",
    "m2_length_V",
    "m2_pressure_V",
    "m3_length_V",
    "m3_pressure_V",
    "m4_length_V",
    "m4_pressure_V",
    "encoder1_deg",
    "encoder2_deg",
    "fx_N",
    "fy_N",
];

/// Logger decimals per column (chosen: finer than each channel's resolution — 1 ms, 0.1 mV
/// against the 0.2-mV ADC step, 0.1 mdeg against the 0.043° encoder, 0.1 mN).
const DECIMALS: [i32; 15] = [3, 0, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 0];

/// Rows of an arm log, column by column.
#[derive(Debug, Clone, Default)]
pub(crate) struct ArmLog {
    columns: Vec<Vec<f64>>,
    with_point: bool,
}

impl ArmLog {
    pub(crate) fn new(with_point: bool) -> Self {
        Self {
            columns: vec![Vec::new(); ARM_COLUMNS.len() + usize::from(with_point)],
            with_point,
        }
    }

    /// Append one sample at trial time `t` (s) of trial `trial`, static point `point`.
    pub(crate) fn push(&mut self, t: f64, trial: usize, point: usize, r: &Reading) {
        let mut row = vec![t, trial as f64];
        for v in r.optical_v {
            row.extend(v);
        }
        row.extend(r.encoder.map(f64::to_degrees));
        row.extend(r.force);
        if self.with_point {
            row.push(point as f64);
        }
        for (col, x) in self.columns.iter_mut().zip(row) {
            col.push(x);
        }
    }

    pub(crate) fn into_dataset(self, stem: &str, description: String, decimals: bool) -> Dataset {
        let headers = ARM_COLUMNS.iter().copied().chain(self.with_point.then_some("point"));
        Dataset {
            file_stem: stem.to_string(),
            description,
            columns: headers
                .zip(self.columns)
                .zip(DECIMALS)
                .map(|((h, v), d)| Column {
                    header: h.to_string(),
                    values: logged(v, d, decimals),
                })
                .collect(),
        }
    }
}
