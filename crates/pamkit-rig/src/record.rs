//! What one run recorded, and its pressure log in `pamkit simulate`'s column names and units.

use pamkit_wire::{FaultReason, Sample, ValveState};

use crate::channels::ChannelMap;
use crate::error::describe_fault;
use crate::host::{ControllerInfo, LinkStats};

/// How a run ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RunStatus {
    /// The schedule and its sampling window finished.
    Done {
        /// Samples the controller took.
        samples: u32,
        /// Samples it dropped (link too slow).
        dropped: u32,
    },
    /// The controller vented every muscle and stopped.
    Fault(FaultReason),
    /// The host aborted (Ctrl-C); the controller vented.
    Aborted,
    /// The link failed: nothing arrived for `silent_ms`, or the port itself failed (`error`).
    /// The controller vents by itself when its heartbeats stop.
    LostLink {
        /// Time since the last byte from the controller, ms.
        silent_ms: u64,
        /// The port's error, if it failed.
        error: Option<String>,
    },
}

impl RunStatus {
    /// One line for people.
    pub fn describe(&self) -> String {
        match self {
            RunStatus::Done { samples, dropped } => format!("done: {samples} samples, {dropped} dropped"),
            RunStatus::Fault(r) => format!("fault: {}", describe_fault(r)),
            RunStatus::Aborted => "aborted by the host (Ctrl-C); the controller vented every muscle".into(),
            RunStatus::LostLink { silent_ms, error: None } => {
                format!("lost the link: nothing received for {silent_ms} ms")
            }
            RunStatus::LostLink {
                silent_ms,
                error: Some(e),
            } => format!("lost the link: {e} ({silent_ms} ms after the last byte received)"),
        }
    }

    /// A short machine-readable name.
    pub fn name(&self) -> &'static str {
        match self {
            RunStatus::Done { .. } => "done",
            RunStatus::Fault(_) => "fault",
            RunStatus::Aborted => "aborted",
            RunStatus::LostLink { .. } => "lost_link",
        }
    }
}

/// A valve switch the controller reported during a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Switch {
    /// MCU clock, µs.
    pub t_us: u64,
    /// The channel.
    pub channel: u8,
    /// Its new state.
    pub state: ValveState,
}

/// One run: the controller, its samples on its own clock, and how it ended.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRecord {
    /// The controller's Hello answer.
    pub info: ControllerInfo,
    /// The sampling rate asked for, Hz.
    pub sample_hz: u16,
    /// MCU time of the schedule's time zero, µs (None if the run ended before it).
    pub t0_us: Option<u64>,
    /// The samples, in order.
    pub samples: Vec<Sample>,
    /// The valve switches, in order.
    pub switches: Vec<Switch>,
    /// How it ended.
    pub status: RunStatus,
    /// The link's health over the session up to the end of the run.
    pub link: LinkStats,
    /// Bytes received from Fire's acknowledgement to the run's end.
    pub run_bytes: u64,
    /// How long that took on the host's clock, s.
    pub run_seconds: f64,
}

/// The numeric code of a valve state in the log's `valve_*` columns: 1 inflate, 0 seal, −1 vent.
pub fn valve_code(s: ValveState) -> f64 {
    match s {
        ValveState::Inflate => 1.0,
        ValveState::Seal => 0.0,
        ValveState::Vent => -1.0,
    }
}

impl RunRecord {
    /// The share of a UART's capacity at `baud` (8N1: ten bits a byte) the run's stream used.
    pub fn link_utilisation(&self, baud: u32) -> Option<f64> {
        (self.run_seconds > 0.0 && baud > 0)
            .then(|| self.run_bytes as f64 * 10.0 / (f64::from(baud) * self.run_seconds))
    }

    /// The pressure log: `time_s` (s after the schedule's time zero, MCU clock; negative before
    /// it), one `<joint>_pressure_kPa` per muscle and `tank_pressure_kPa` (gauge kPa), then one
    /// `valve_<joint>` per muscle ([`valve_code`]). Returns the header and the rows.
    pub fn log_table(&self, map: &ChannelMap) -> (Vec<String>, Vec<Vec<f64>>) {
        let mut header = vec!["time_s".to_string()];
        header.extend(map.pressure_columns());
        header.extend(map.joints.iter().map(|j| format!("valve_{j}")));
        let t0 = self.t0_us.or_else(|| self.samples.first().map(|s| s.t_us)).unwrap_or(0);
        let muscles = map.joints.len();
        let rows = self
            .samples
            .iter()
            .map(|s| {
                let mut row = Vec::with_capacity(header.len());
                row.push((s.t_us as i64 - t0 as i64) as f64 / 1e6);
                // The robot's muscles are the first channels; the tank is the controller's last
                // sensor, whatever number of channels it has.
                let kpa = |i: usize| s.pressures_pa.get(i).map_or(f64::NAN, |&p| f64::from(p) * 1e-3);
                row.extend((0..muscles).map(kpa));
                row.push(kpa(usize::from(s.count).saturating_sub(1)));
                row.extend((0..map.joints.len()).map(|c| ValveState::unpack(s.valves, c).map_or(f64::NAN, valve_code)));
                row
            })
            .collect();
        (header, rows)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pamkit_wire::MAX_SENSORS;

    #[test]
    fn the_log_uses_simulate_s_names_gauge_kpa_and_seconds_from_time_zero() {
        let map = ChannelMap {
            joints: vec!["knee_r".into(), "hip_r".into()],
        };
        let mut p = [0i32; MAX_SENSORS];
        p[..3].copy_from_slice(&[312_500, -250, 448_159]);
        let rec = RunRecord {
            info: ControllerInfo {
                protocol: 1,
                valves: 2,
                sensors: 3,
                max_events: 64,
                scale: pamkit_wire::SensorScale::transducer(689_476),
            },
            sample_hz: 100,
            t0_us: Some(2_000_000),
            samples: vec![
                Sample {
                    t_us: 1_990_000,
                    valves: ValveState::pack(&[ValveState::Vent, ValveState::Vent]),
                    count: 3,
                    pressures_pa: p,
                },
                Sample {
                    t_us: 2_010_000,
                    valves: ValveState::pack(&[ValveState::Inflate, ValveState::Seal]),
                    count: 3,
                    pressures_pa: p,
                },
            ],
            switches: Vec::new(),
            status: RunStatus::Done { samples: 2, dropped: 0 },
            link: LinkStats::default(),
            run_bytes: 0,
            run_seconds: 0.0,
        };
        let (h, rows) = rec.log_table(&map);
        assert_eq!(
            h,
            [
                "time_s",
                "knee_r_pressure_kPa",
                "hip_r_pressure_kPa",
                "tank_pressure_kPa",
                "valve_knee_r",
                "valve_hip_r"
            ]
        );
        assert_eq!(rows[0], [-0.01, 312.5, -0.25, 448.159, -1.0, -1.0]);
        assert_eq!(rows[1], [0.01, 312.5, -0.25, 448.159, 1.0, 0.0]);

        // A controller with more channels than the robot has muscles: the tank is its last
        // sensor, not the first unused channel.
        let mut wide = rec.clone();
        for s in &mut wide.samples {
            s.count = 5;
            s.pressures_pa[2] = 7_000;
            s.pressures_pa[4] = 448_159;
        }
        let (_, rows) = wide.log_table(&map);
        assert_eq!(rows[0][..4], [-0.01, 312.5, -0.25, 448.159]);
    }
}
