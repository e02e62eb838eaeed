//! No-load characterization (thesis §3.1.3): the muscle hangs free and is pressurized from 0
//! to 55 kPa and vented back at the same rate over 32 s, 10 cycles, its length tracked by an
//! EM tracker (1.4 mm RMS). Virtual bench.

use super::acquisition;
use super::muscle::{BenchMuscle, P_GAUGE_FULL};
use super::noise::{Noise, gaussian};
use super::pressure_loop::PressureLoop;
use super::sensor::{SensorPair, SensorState};
use super::{Column, Dataset, SAMPLE_HZ, logged};
use rand_chacha::ChaCha8Rng;

/// Cycles (thesis §3.1.3).
pub const CHARACTERIZATION_CYCLES: usize = 10;
/// One inflation–deflation cycle, s (thesis §3.1.3).
pub const CYCLE_S: f64 = 32.0;
/// Columns of the characterization dataset.
pub const CHARACTERIZATION_COLUMNS: [&str; 6] = [
    "time_s",
    "cycle",
    "pressure_kPa",
    "contraction_mm",
    "length_sensor_V",
    "pressure_sensor_V",
];
/// Logger decimals (chosen: 1 ms, 0.01 kPa, 1 µm, 0.1 mV).
const DECIMALS: [i32; 6] = [3, 0, 2, 3, 4, 4];

/// Virtual bench: the `muscle1_characterization` dataset (any muscle; the stem names m1).
/// The muscle starts rested, so the first cycle shows the first-cycle offset.
pub fn characterization(muscle: &BenchMuscle, sensors: &SensorPair, noise: &Noise, rng: &mut ChaCha8Rng) -> Dataset {
    let mut state = SensorState::rested(&sensors.pressure);
    let mut pressure = PressureLoop::vented(noise.pressure_ripple_pa);
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); CHARACTERIZATION_COLUMNS.len()];
    let per_cycle = (CYCLE_S * SAMPLE_HZ).round() as usize;
    for cycle in 0..CHARACTERIZATION_CYCLES {
        let this_cycle = muscle.repeat(noise, rng);
        for k in 0..per_cycle {
            let phase = k as f64 / per_cycle as f64;
            let setpoint = P_GAUGE_FULL * (1.0 - (2.0 * phase - 1.0).abs());
            let p = pressure.step(setpoint, 1.0 / SAMPLE_HZ, rng);
            // No load: the muscle sits at its free contraction.
            let c = this_cycle.inflated(p).free_contraction;
            let v = state.step(sensors, c, p);
            let row = [
                (cycle * per_cycle + k + 1) as f64 / SAMPLE_HZ,
                (cycle + 1) as f64,
                (p + gaussian(rng, noise.transducer_pa)) * 1e-3,
                (c + gaussian(rng, noise.em_tracker_m)) * 1e3,
                acquisition::sample(v[0], 0.0, 0, noise, rng),
                acquisition::sample(v[1], 0.0, 1, noise, rng),
            ];
            for (col, x) in cols.iter_mut().zip(row) {
                col.push(x);
            }
        }
    }
    Dataset {
        file_stem: "muscle1_characterization".to_string(),
        description: format!(
            "Virtual bench (thesis §3.1.3 no-load characterization) of muscle 1: {CHARACTERIZATION_CYCLES} cycles \
             0 -> 55 -> 0 kPa over {CYCLE_S} s, 100 Hz, starting from a rested diaphragm (the first cycle reads higher \
             while inflating). pressure_kPa is gauge (transducer); contraction_mm is from the EM tracker \
             (1.4 mm RMS noise)."
        ),
        columns: CHARACTERIZATION_COLUMNS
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
