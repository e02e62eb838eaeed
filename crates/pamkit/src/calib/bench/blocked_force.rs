//! Sensor calibration data (thesis §3.1.4): blocked-force tests of each muscle on the Instron
//! frame. At each fixed pressure (5 to 55 kPa in 5-kPa steps) the crosshead lets the muscle
//! contract at 80 mm/min from zero contraction, force sampled at 10 Hz, until the force falls
//! below 1 N. The 1-N preload only takes up slack in the setup: zero contraction is the
//! preloaded length, and the recorded force is the muscle's. Virtual bench.

use super::acquisition;
use super::muscle::{BenchMuscle, P_GAUGE_FULL};
use super::noise::{Noise, gaussian};
use super::pressure_loop::PressureLoop;
use super::sensor::{SensorPair, SensorState};
use super::{Column, Dataset, SAMPLE_HZ, logged};
use rand_chacha::ChaCha8Rng;

/// Test pressures, Pa gauge (thesis §3.1.4: 5–55 kPa in 5-kPa steps).
pub const BLOCKED_PRESSURES_PA: [f64; 11] = [5e3, 10e3, 15e3, 20e3, 25e3, 30e3, 35e3, 40e3, 45e3, 50e3, 55e3];
/// Crosshead speed, m/s (thesis §3.1.4: 80 mm/min).
pub const CROSSHEAD_SPEED: f64 = 0.08 / 60.0;
/// Force sampling rate, Hz (thesis §3.1.4).
pub const BLOCKED_SAMPLE_HZ: f64 = 10.0;
/// A test stops at the first sample below this force, N (thesis §3.1.4 preload: 1 N).
pub const STOP_FORCE_N: f64 = 1.0;
/// Columns of a blocked-force dataset.
pub const BLOCKED_COLUMNS: [&str; 6] = [
    "time_s",
    "pressure_kPa",
    "contraction_mm",
    "force_N",
    "length_sensor_V",
    "pressure_sensor_V",
];
/// Logger decimals (chosen: 1 ms, 0.01 kPa, 1 µm, 1 mN, 0.1 mV).
const DECIMALS: [i32; 6] = [3, 2, 3, 3, 4, 4];

/// Unlogged phases, s (chosen): conditioning to full pressure and back (as the thesis' arm
/// initialisation, so the first-cycle offset is gone); inflation ramp and settle before each
/// test; venting and rest after it.
const CONDITION_RAMP_S: f64 = 5.0;
const INFLATE_S: f64 = 3.0;
const SETTLE_S: f64 = 5.0;
const VENT_S: f64 = 3.0;
const REST_S: f64 = 5.0;
/// Safety stop of the crosshead, m (chosen; never reached: free contraction < 4 cm).
const MAX_TRAVEL: f64 = 0.06;

/// The test bench's state: one muscle (as on the current test), its sensors and its
/// pressure loop, with a clock.
struct Bench<'a> {
    muscle: BenchMuscle,
    sensors: &'a SensorPair,
    state: SensorState,
    pressure: PressureLoop,
    t: f64,
}

impl Bench<'_> {
    /// Advance one 100-Hz control step at crosshead contraction `c`; returns the true
    /// pressure and the noise-free voltages.
    fn step(&mut self, setpoint: f64, c: f64, rng: &mut ChaCha8Rng) -> (f64, [f64; 2]) {
        let p = self.pressure.step(setpoint, 1.0 / SAMPLE_HZ, rng);
        self.t += 1.0 / SAMPLE_HZ;
        (p, self.state.step(self.sensors, c, p))
    }

    fn ramp(&mut self, from: f64, to: f64, duration: f64, rng: &mut ChaCha8Rng) {
        let n = (duration * SAMPLE_HZ).round() as usize;
        for k in 1..=n {
            self.step(from + (to - from) * k as f64 / n as f64, 0.0, rng);
        }
    }
}

/// Virtual bench: the `muscleK_blocked_force` dataset of muscle `k` (0–3) from the given truth.
pub fn blocked_force(
    k: usize,
    muscle: &BenchMuscle,
    sensors: &SensorPair,
    noise: &Noise,
    rng: &mut ChaCha8Rng,
) -> Dataset {
    let mut bench = Bench {
        muscle: *muscle,
        sensors,
        state: SensorState::rested(&sensors.pressure),
        pressure: PressureLoop::vented(noise.pressure_ripple_pa),
        t: 0.0,
    };
    bench.ramp(0.0, P_GAUGE_FULL, CONDITION_RAMP_S, rng);
    bench.ramp(P_GAUGE_FULL, 0.0, CONDITION_RAMP_S, rng);
    bench.ramp(0.0, 0.0, REST_S, rng);
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); BLOCKED_COLUMNS.len()];
    let per_sample = (SAMPLE_HZ / BLOCKED_SAMPLE_HZ).round() as usize;
    for &p_set in &BLOCKED_PRESSURES_PA {
        bench.muscle = muscle.repeat(noise, rng);
        bench.ramp(0.0, p_set, INFLATE_S, rng);
        bench.ramp(p_set, p_set, SETTLE_S, rng);
        let mut c = 0.0;
        loop {
            let mut last = (0.0, [0.0; 2]);
            for _ in 0..per_sample {
                last = bench.step(p_set, c, rng);
                c += CROSSHEAD_SPEED / SAMPLE_HZ;
            }
            // The sample is taken at the end of the 0.1-s interval, at the current position.
            let c_sample = c;
            let (p, v) = last;
            let force = bench.muscle.force(p, c_sample) + gaussian(rng, noise.load_cell_n);
            let row = [
                bench.t,
                (p + gaussian(rng, noise.transducer_pa)) * 1e-3,
                c_sample * 1e3,
                force,
                acquisition::sample(v[0], 0.0, 0, noise, rng),
                acquisition::sample(v[1], 0.0, 1, noise, rng),
            ];
            for (col, x) in cols.iter_mut().zip(row) {
                col.push(x);
            }
            if force < STOP_FORCE_N || c > MAX_TRAVEL {
                break;
            }
        }
        bench.ramp(p_set, 0.0, VENT_S, rng);
        bench.ramp(0.0, 0.0, REST_S, rng);
    }
    Dataset {
        file_stem: format!("muscle{}_blocked_force", k + 1),
        description: format!(
            "Virtual bench (thesis §3.1.4 sensor calibration): blocked-force tests of muscle {} at fixed pressures \
             5-55 kPa in 5-kPa steps after a conditioning cycle to 55 kPa; crosshead contraction at 80 mm/min from \
             zero, sampled at 10 Hz, each test stopping at the first force below 1 N. pressure_kPa is gauge (pressure \
             transducer); force_N is the Instron load cell; time_s runs on through the unrecorded inflation, settle \
             and venting between tests.",
            k + 1
        ),
        columns: BLOCKED_COLUMNS
            .iter()
            .zip(cols)
            .zip(DECIMALS)
            .map(|((h, v), d)| Column {
                header: h.to_string(),
                values: logged(v, d, noise.logger_decimals),
            })
            .collect(),
    }
}
