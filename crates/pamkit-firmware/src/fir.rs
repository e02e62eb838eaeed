//! The pressure low-pass filter: thesis §3.1.2 filters pressure through a 20th-order FIR with a
//! 10 Hz cutoff, sampled at 100 Hz.

/// Filter length (the thesis' "20th-order" filter, as 20 taps).
pub const FIR_TAPS: usize = 20;
/// The filter's cutoff, Hz (thesis §3.1.2: 10 Hz).
pub const FIR_CUTOFF_HZ: f32 = 10.0;

/// Windowed-sinc (Hamming) low-pass taps with unit gain at DC: cutoff `cutoff_hz` at sampling
/// rate `sample_hz`, the cutoff capped at 0.45 of the sampling rate. Thesis §3.1.2.
pub fn lowpass_taps(cutoff_hz: f32, sample_hz: f32) -> [f32; FIR_TAPS] {
    let fc = (cutoff_hz / sample_hz).clamp(1e-4, 0.45);
    let centre = (FIR_TAPS as f32 - 1.0) / 2.0;
    let mut taps = [0.0f32; FIR_TAPS];
    for (i, tap) in taps.iter_mut().enumerate() {
        let x = i as f32 - centre;
        let sinc = if x == 0.0 {
            2.0 * fc
        } else {
            libm::sinf(2.0 * core::f32::consts::PI * fc * x) / (core::f32::consts::PI * x)
        };
        let window = 0.54 - 0.46 * libm::cosf(2.0 * core::f32::consts::PI * i as f32 / (FIR_TAPS as f32 - 1.0));
        *tap = sinc * window;
    }
    let sum: f32 = taps.iter().sum();
    for tap in &mut taps {
        *tap /= sum;
    }
    taps
}

/// One channel's FIR state: the last [`FIR_TAPS`] inputs.
#[derive(Debug, Clone, Copy)]
pub struct Fir {
    history: [f32; FIR_TAPS],
    next: usize,
    primed: bool,
}

impl Default for Fir {
    fn default() -> Self {
        Self::new()
    }
}

impl Fir {
    /// An empty filter; its first input fills the whole history (no start-up transient).
    pub const fn new() -> Self {
        Fir {
            history: [0.0; FIR_TAPS],
            next: 0,
            primed: false,
        }
    }

    /// Forget the history.
    pub fn reset(&mut self) {
        *self = Self::new();
    }

    /// Filter one input with `taps`; returns the output.
    pub fn step(&mut self, taps: &[f32; FIR_TAPS], input: f32) -> f32 {
        if !self.primed {
            self.history = [input; FIR_TAPS];
            self.primed = true;
        }
        if let Some(slot) = self.history.get_mut(self.next) {
            *slot = input;
        }
        self.next = (self.next + 1) % FIR_TAPS;
        // history[next] is now the oldest input: walking back from the newest, taps[0] weighs
        // the newest input and taps[19] the oldest.
        let (older, newer) = self.history.split_at(self.next);
        newer.iter().chain(older).rev().zip(taps).map(|(x, t)| t * x).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Steady-state gain of `taps` at `f` (cycles per sample).
    fn gain(taps: &[f32; FIR_TAPS], f: f32) -> f32 {
        let (mut re, mut im) = (0.0f32, 0.0f32);
        for (k, t) in taps.iter().enumerate() {
            let w = 2.0 * core::f32::consts::PI * f * k as f32;
            re += t * libm::cosf(w);
            im -= t * libm::sinf(w);
        }
        libm::sqrtf(re * re + im * im)
    }

    #[test]
    fn the_thesis_filter_passes_dc_halves_near_its_cutoff_and_stops_high_frequencies() {
        let taps = lowpass_taps(10.0, 100.0);
        assert!((taps.iter().sum::<f32>() - 1.0).abs() < 1e-6);
        for i in 0..FIR_TAPS {
            assert!(
                (taps[i] - taps[FIR_TAPS - 1 - i]).abs() < 1e-7,
                "linear phase: symmetric taps"
            );
        }
        assert!(gain(&taps, 0.02) > 0.9, "2 Hz passes: {}", gain(&taps, 0.02));
        let at_cutoff = gain(&taps, 0.1);
        assert!((0.35..0.65).contains(&at_cutoff), "10 Hz: {at_cutoff}");
        for f in [0.25, 0.3, 0.4, 0.5] {
            assert!(gain(&taps, f) < 0.02, "{} Hz: {}", f * 100.0, gain(&taps, f));
        }
    }

    #[test]
    fn filtering_matches_the_convolution_and_a_constant_passes_unchanged() {
        let taps = lowpass_taps(10.0, 100.0);
        let mut fir = Fir::new();
        let input: std::vec::Vec<f32> = (0..60).map(|i| if i >= 5 { 100.0 + i as f32 } else { 50.0 }).collect();
        for (n, &x) in input.iter().enumerate() {
            let y = fir.step(&taps, x);
            // Direct convolution, with inputs before the first equal to it (the priming).
            let direct: f32 = (0..FIR_TAPS)
                .map(|k| taps[k] * if n >= k { input[n - k] } else { input[0] })
                .sum();
            assert!((y - direct).abs() < 1e-3, "sample {n}: {y} vs {direct}");
        }
        let mut flat = Fir::new();
        for _ in 0..50 {
            assert!((flat.step(&taps, 448_000.0) - 448_000.0).abs() < 0.5);
        }
    }
}
