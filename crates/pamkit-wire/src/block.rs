//! Pressure samples on the wire: blocks of 14-bit ADC codes, bit-packed, so that 1 kHz of five
//! sensors fits a 115,200-baud UART (one sample per frame needs about 30 bytes; a block of 16
//! needs about 9.7 bytes a sample).

use serde::{Deserialize, Serialize};

use crate::MAX_SENSORS;

/// Bits of one ADC code (thesis §3.1.2: a 14-bit ADC).
pub const CODE_BITS: usize = 14;
/// The largest code.
pub const CODE_MAX: u16 = (1 << CODE_BITS) - 1;
/// Bytes of codes in one block: serde derives arrays of at most 32, so they are rows.
const ROW: usize = 28;
const ROWS: usize = 5;
/// Bytes of packed codes a block carries.
pub const BLOCK_BYTES: usize = ROW * ROWS;

/// How a code maps to gauge pressure: `zero_pa + code · step_mpa / 1000`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct SensorScale {
    /// Gauge pressure of code 0, Pa.
    pub zero_pa: i32,
    /// Pressure step of one code, mPa.
    pub step_mpa: u32,
}

impl SensorScale {
    /// A 0.5–4.5 V gauge transducer of `full_scale_pa` on a 0–5 V, 14-bit ADC: code 0 reads
    /// −⅛ of full scale, the top code 9⁄8 (the span of the MPX-style sensors of thesis §5.2).
    pub const fn transducer(full_scale_pa: i32) -> Self {
        let fs = full_scale_pa as i64;
        let span_mpa = fs * 1250;
        SensorScale {
            zero_pa: -(full_scale_pa / 8),
            step_mpa: ((span_mpa + CODE_MAX as i64 / 2) / CODE_MAX as i64) as u32,
        }
    }

    /// The code nearest gauge pressure `pa` (Pa), clamped to the ADC's span.
    pub fn code(&self, pa: f32) -> u16 {
        let step = self.step_mpa.max(1) as f32 * 1e-3;
        let c = (pa - self.zero_pa as f32) / step + 0.5;
        if c.is_nan() || c < 1.0 {
            0
        } else if c >= f32::from(CODE_MAX) {
            CODE_MAX
        } else {
            // Truncating c = x + ½ rounds x ≥ ½ to the nearest code.
            c as u16
        }
    }

    /// The gauge pressure of `code`, Pa (rounded to the pascal).
    pub fn pressure_pa(&self, code: u16) -> i32 {
        let mpa = i64::from(self.zero_pa) * 1000 + i64::from(code) * i64::from(self.step_mpa);
        let rounded = if mpa >= 0 { mpa + 500 } else { mpa - 500 };
        (rounded / 1000) as i32
    }
}

/// Consecutive samples on the controller's sampling grid: sample `i` was due at
/// `t_us + i · period_us`, and holds `sensors` codes (the muscles in channel order, then the
/// tank), packed little-endian at bit `(i · sensors + s) · 14`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct SampleBlock {
    /// MCU time the first sample was due, µs.
    pub t_us: u64,
    /// Sampling period, µs.
    pub period_us: u32,
    /// Codes per sample.
    pub sensors: u8,
    /// Samples in the block.
    pub count: u8,
    /// The packed codes (unused bits are zero).
    pub codes: [[u8; ROW]; ROWS],
}

impl SampleBlock {
    /// Most samples of `sensors` codes one block holds (16 for five sensors); 0 for none.
    pub const fn capacity(sensors: u8) -> usize {
        if sensors == 0 || sensors as usize > MAX_SENSORS {
            return 0;
        }
        let n = BLOCK_BYTES * 8 / (CODE_BITS * sensors as usize);
        if n > u8::MAX as usize { u8::MAX as usize } else { n }
    }

    /// An empty block starting at `t_us`.
    pub const fn new(t_us: u64, period_us: u32, sensors: u8) -> Self {
        SampleBlock {
            t_us,
            period_us,
            sensors,
            count: 0,
            codes: [[0; ROW]; ROWS],
        }
    }

    /// Whether another sample fits.
    pub fn is_full(&self) -> bool {
        usize::from(self.count) >= Self::capacity(self.sensors)
    }

    /// When sample `i` was due, MCU µs.
    pub fn time_us(&self, i: usize) -> u64 {
        self.t_us + i as u64 * u64::from(self.period_us)
    }

    /// When the next sample is due if it continues this block, MCU µs.
    pub fn next_time_us(&self) -> u64 {
        self.time_us(usize::from(self.count))
    }

    /// Append one sample's codes (`codes.len()` must be `sensors`; codes above [`CODE_MAX`]
    /// clamp); false if the block is full or the length is wrong.
    pub fn push(&mut self, codes: &[u16]) -> bool {
        if self.is_full() || codes.len() != usize::from(self.sensors) {
            return false;
        }
        let base = usize::from(self.count) * usize::from(self.sensors);
        for (s, &c) in codes.iter().enumerate() {
            self.put((base + s) * CODE_BITS, c.min(CODE_MAX));
        }
        self.count += 1;
        true
    }

    /// Code `sensor` of sample `i`, if the block holds it.
    pub fn code(&self, i: usize, sensor: usize) -> Option<u16> {
        let sensors = usize::from(self.sensors);
        if i >= usize::from(self.count) || sensor >= sensors || usize::from(self.count) > Self::capacity(self.sensors) {
            return None;
        }
        let at = (i * sensors + sensor) * CODE_BITS;
        let mut c = 0u16;
        for k in 0..CODE_BITS {
            if self.bit(at + k)? {
                c |= 1 << k;
            }
        }
        Some(c)
    }

    /// Sample `i`'s gauge pressures, Pa (muscles, then the tank; zero past `sensors`).
    pub fn pressures_pa(&self, i: usize, scale: &SensorScale) -> Option<[i32; MAX_SENSORS]> {
        let mut out = [0i32; MAX_SENSORS];
        for (s, p) in out.iter_mut().enumerate().take(usize::from(self.sensors)) {
            *p = scale.pressure_pa(self.code(i, s)?);
        }
        Some(out)
    }

    fn bit(&self, bit: usize) -> Option<bool> {
        let byte = bit / 8;
        let b = self.codes.get(byte / ROW)?.get(byte % ROW)?;
        Some(b >> (bit % 8) & 1 == 1)
    }

    fn put(&mut self, at: usize, code: u16) {
        for k in 0..CODE_BITS {
            let bit = at + k;
            let byte = bit / 8;
            if let Some(b) = self.codes.get_mut(byte / ROW).and_then(|r| r.get_mut(byte % ROW)) {
                let mask = 1u8 << (bit % 8);
                if code >> k & 1 == 1 {
                    *b |= mask;
                } else {
                    *b &= !mask;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn five_sensors_fit_sixteen_samples_and_every_code_survives_the_packing() {
        assert_eq!(SampleBlock::capacity(5), 16);
        assert_eq!(SampleBlock::capacity(9), 8);
        assert_eq!(SampleBlock::capacity(1), 80);
        assert_eq!(SampleBlock::capacity(0), 0);
        let mut b = SampleBlock::new(1_000, 1_000, 5);
        let code = |i: usize, s: usize| ((i * 7919 + s * 104_729) % (usize::from(CODE_MAX) + 1)) as u16;
        for i in 0..16 {
            let codes: [u16; 5] = core::array::from_fn(|s| code(i, s));
            assert!(b.push(&codes));
        }
        assert!(b.is_full());
        assert!(!b.push(&[0; 5]), "a full block takes no more");
        for i in 0..16 {
            for s in 0..5 {
                assert_eq!(b.code(i, s), Some(code(i, s)), "sample {i} sensor {s}");
            }
        }
        assert_eq!(b.code(16, 0), None);
        assert_eq!(b.code(0, 5), None);
        assert_eq!(b.time_us(3), 4_000);
        assert!(!SampleBlock::new(0, 1, 5).push(&[0; 4]), "wrong sensor count");
    }

    #[test]
    fn extreme_codes_clamp_and_neighbours_are_untouched() {
        let mut b = SampleBlock::new(0, 1, 3);
        assert!(b.push(&[u16::MAX, 0, CODE_MAX]));
        assert!(b.push(&[0, CODE_MAX, 0]));
        assert_eq!(
            [b.code(0, 0), b.code(0, 1), b.code(0, 2)],
            [Some(CODE_MAX), Some(0), Some(CODE_MAX)]
        );
        assert_eq!(
            [b.code(1, 0), b.code(1, 1), b.code(1, 2)],
            [Some(0), Some(CODE_MAX), Some(0)]
        );
    }

    #[test]
    fn the_transducer_scale_spans_minus_an_eighth_to_nine_eighths_of_full_scale() {
        let s = SensorScale::transducer(689_476);
        assert_eq!(s.zero_pa, -86_184);
        assert_eq!(s.pressure_pa(0), -86_184);
        let top = s.pressure_pa(CODE_MAX);
        assert!((top - 775_660).abs() <= 2, "top code reads {top} Pa");
        for pa in [-86_184, -250, 0, 1, 52, 53, 312_500, 620_000, 775_000] {
            let back = s.pressure_pa(s.code(pa as f32));
            assert!(
                (back - pa).abs() as f64 <= f64::from(s.step_mpa) * 5e-4 + 1.0,
                "{pa} Pa -> {back} Pa"
            );
        }
        assert_eq!(s.code(-1e9), 0);
        assert_eq!(s.code(1e9), CODE_MAX);
        assert_eq!(s.code(f32::NAN), 0);
    }
}
