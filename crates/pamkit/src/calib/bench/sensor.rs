//! The two optical sensors of one muscle (thesis §3.1.1): noise-free voltage maps with their
//! cross-coupling (§3.1.4) and the pressure sensor's hysteresis and first-cycle offset
//! (§3.1.3). Virtual bench (chosen forms and numbers, see each map).

use super::hysteresis::{FirstCycle, Play};
use super::muscle::P_GAUGE_FULL;

/// Optical length sensor: diffuse reflection from the vented diaphragm, which the contracting
/// muscle carries toward the photodiode.
///
/// V = [V_base + G·((d0 / (d0 − δ(c)))² − 1)]·(1 − κ·p/p_full): the received light grows as
/// the inverse square of the diaphragm distance d0 − δ, and radial stretching of the
/// diaphragm under pressure lowers its reflectivity slightly (thesis §3.3.3). The diaphragm
/// travel δ(c) = λ[αc + (1 − α)(c − c_e·ln(1 + c/c_e))] starts at a fraction α of its full
/// rate λ: near the end cap the braid is held, so the end section contracts late. This is the
/// thesis' steep force-versus-length-voltage region at small contractions (§3.2.2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LengthSensorMap {
    /// Voltage at zero contraction and pressure, V.
    pub base_v: f64,
    /// Gain on the relative light increase, V.
    pub gain_v: f64,
    /// Diaphragm-to-photodiode distance at zero contraction, m.
    pub distance: f64,
    /// Diaphragm travel per muscle contraction (the 5-cm end section's share of 22 cm).
    pub travel_ratio: f64,
    /// Initial travel rate as a fraction α of the full rate.
    pub initial_travel: f64,
    /// Contraction c_e over which the travel rate builds up, m.
    pub travel_onset: f64,
    /// Relative voltage loss at full pressure (pressure coupling).
    pub pressure_coupling: f64,
}

/// Optical pressure sensor: specular reflection from the sealed diaphragm, whose ballooning
/// spreads the reflected rays away from the photodiode.
///
/// V = V_low + (V_high − V_low) / (1 + (p_h/p_half)^n) + k·c, with p_h the pressure after the
/// diaphragm's play hysteresis, plus the first-cycle offset; k·c is the slight length coupling.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PressureSensorMap {
    /// Voltage of the flat (unpressurized) diaphragm, V.
    pub high_v: f64,
    /// Voltage approached when the diaphragm reflects nothing back, V.
    pub low_v: f64,
    /// Pressure at which half the span is lost, Pa.
    pub half_pa: f64,
    /// Steepness exponent n.
    pub exponent: f64,
    /// Length coupling k, V/m.
    pub length_coupling_v_per_m: f64,
    /// Width of the hysteresis loop in pressure, Pa.
    pub play_width_pa: f64,
    /// Extra voltage of a rested diaphragm at zero pressure, V.
    pub first_cycle_v: f64,
}

/// Both sensor maps of one muscle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorPair {
    /// The length sensor.
    pub length: LengthSensorMap,
    /// The pressure sensor.
    pub pressure: PressureSensorMap,
}

/// Per-muscle relative spreads (chosen): length sensors agree better than pressure sensors
/// (thesis §3.1.3, Fig. 3.5d–e).
const LENGTH_GAIN: [f64; 4] = [1.0, 1.02, 0.98, 1.01];
const LENGTH_BASE: [f64; 4] = [0.0, 0.02, -0.015, 0.01];
const PRESSURE_HIGH: [f64; 4] = [1.0, 0.96, 1.03, 0.98];
const PRESSURE_HALF: [f64; 4] = [1.0, 1.08, 0.93, 1.05];

impl SensorPair {
    /// Virtual bench: the sensors of muscles m1–m4 (chosen numbers).
    ///
    /// Length: V_base 0.35 V, G 3.6 V, d0 4 cm, λ = 5/22 (the vented diaphragm sits 5 cm
    /// from the muscle end, §3.1.1), α 0.3, c_e 5 mm, κ 4 %: 0.35 V at rest to about 2.4 V
    /// at 4 cm, sensitivity 0.12 V/cm at zero and 0.75 V/cm at large contraction. Pressure: V_high 2.9 V, V_low
    /// 0.25 V, p_half 30 kPa, n 1.6 (about 1 V at 55 kPa; least sensitive near 0 kPa, §3.1.1),
    /// length coupling 2 V/m (0.08 V over 4 cm), hysteresis loop 2.5 kPa wide (about 0.1 V,
    /// 3.6 mm of free contraction at low pressure; thesis §3.1.3 reports a ~4-mm loop),
    /// first-cycle offset 0.06 V. The four sensors spread by a few percent in gain.
    pub fn four() -> [Self; 4] {
        [0, 1, 2, 3].map(|k| Self {
            length: LengthSensorMap {
                base_v: 0.35 + LENGTH_BASE[k],
                gain_v: 3.6 * LENGTH_GAIN[k],
                distance: 0.04,
                travel_ratio: 5.0 / 22.0,
                initial_travel: 0.3,
                travel_onset: 0.005,
                pressure_coupling: 0.04,
            },
            pressure: PressureSensorMap {
                high_v: 2.9 * PRESSURE_HIGH[k],
                low_v: 0.25,
                half_pa: 30e3 * PRESSURE_HALF[k],
                exponent: 1.6,
                length_coupling_v_per_m: 2.0,
                play_width_pa: 2.5e3,
                first_cycle_v: 0.06,
            },
        })
    }
}

impl LengthSensorMap {
    /// Virtual bench: noise-free voltage (V) at contraction `c` (m) and gauge pressure
    /// `p_gauge` (Pa).
    pub fn voltage(&self, c: f64, p_gauge: f64) -> f64 {
        let d = (self.distance - self.travel(c)).max(0.05 * self.distance);
        let light = (self.distance / d).powi(2) - 1.0;
        (self.base_v + self.gain_v * light) * (1.0 - self.pressure_coupling * p_gauge.max(0.0) / P_GAUGE_FULL)
    }
}

impl LengthSensorMap {
    /// Virtual bench: diaphragm travel δ (m) at contraction `c` (m); a stretched muscle
    /// (c < 0) moves it back at the initial rate.
    pub fn travel(&self, c: f64) -> f64 {
        let (a, ce) = (self.initial_travel, self.travel_onset);
        if c <= 0.0 || ce <= 0.0 {
            return self.travel_ratio * if c <= 0.0 { a * c } else { c };
        }
        self.travel_ratio * (a * c + (1.0 - a) * (c - ce * (c / ce).ln_1p()))
    }
}

impl PressureSensorMap {
    /// Virtual bench: noise-free voltage (V) at the hysteretic pressure `p_h` (Pa), contraction
    /// `c` (m) and remaining first-cycle fraction `first` (0–1).
    pub fn voltage(&self, p_h: f64, c: f64, first: f64) -> f64 {
        let x = (p_h.max(0.0) / self.half_pa).powf(self.exponent);
        self.low_v
            + (self.high_v - self.low_v) / (1.0 + x)
            + self.length_coupling_v_per_m * c
            + self.first_cycle_v * first
    }
}

/// The memory of one muscle's pressure sensor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorState {
    play: Play,
    first: FirstCycle,
}

impl SensorState {
    /// Virtual bench: a sensor after a long rest at zero pressure.
    pub fn rested(map: &PressureSensorMap) -> Self {
        Self {
            play: Play::new(map.play_width_pa, 0.0),
            first: FirstCycle::rested(P_GAUGE_FULL),
        }
    }

    /// Virtual bench: advance the memory with the true gauge pressure (Pa) and contraction
    /// (m); returns the noise-free [length, pressure] voltages.
    pub fn step(&mut self, sensors: &SensorPair, c: f64, p_gauge: f64) -> [f64; 2] {
        let p_h = self.play.update(p_gauge);
        let first = self.first.update(p_gauge);
        [
            sensors.length.voltage(c, p_gauge),
            sensors.pressure.voltage(p_h, c, first),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calib::bench::muscle::BenchMuscle;

    #[test]
    fn length_voltage_rises_with_contraction_and_pressure_voltage_falls_with_pressure() {
        for (s, m) in SensorPair::four().iter().zip(BenchMuscle::four()) {
            let mut prev = f64::MIN;
            for i in 0..=40 {
                let c = 1e-3 * i as f64;
                let v = s.length.voltage(c, 20e3);
                assert!(v > prev && v > 0.1 && v < 3.2, "length V {v} at c {c}");
                prev = v;
            }
            let mut prev = f64::MAX;
            for i in 0..=60 {
                let p = 1e3 * i as f64;
                let v = s.pressure.voltage(p, m.inflated(p).free_contraction, 0.0);
                assert!(v < prev && v > 0.1 && v < 3.2, "pressure V {v} at p {p}");
                prev = v;
            }
            // Couplings are small: under 5 % of each sensor's span.
            let dl = s.length.voltage(0.02, 0.0) - s.length.voltage(0.02, P_GAUGE_FULL);
            assert!(dl > 0.0 && dl < 0.05 * 2.5);
            let dp = s.pressure.voltage(20e3, 0.04, 0.0) - s.pressure.voltage(20e3, 0.0, 0.0);
            assert!(dp > 0.0 && dp < 0.05 * 2.0);
        }
    }

    #[test]
    fn inflation_reads_higher_than_deflation() {
        let s = SensorPair::four()[0];
        let mut st = SensorState::rested(&s.pressure);
        for i in 0..=550 {
            st.step(&s, 0.0, 100.0 * i as f64);
        }
        // After one full cycle: falling to 30 kPa from the top, rising to it from zero.
        let mut down = st;
        let v_down = (0..=250)
            .map(|i| down.step(&s, 0.0, 55e3 - 100.0 * i as f64))
            .last()
            .unwrap()[1];
        let mut up = down;
        for i in 0..=300 {
            up.step(&s, 0.0, 30e3 - 100.0 * i as f64);
        }
        let v_up = (0..=300).map(|i| up.step(&s, 0.0, 100.0 * i as f64)).last().unwrap()[1];
        assert!(v_up > v_down + 0.05, "{v_up} vs {v_down}");
    }
}
