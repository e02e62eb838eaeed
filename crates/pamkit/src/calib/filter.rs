//! Offline zero-phase-delay filters for logged 100 Hz sensor data (thesis ch. 3): the pressure
//! low-pass FIR and the centred moving average applied to torque and force estimates.
//!
//! Both filters are centred (non-causal) and symmetric, so they delay nothing, and both
//! treat the ends of a record so that constants and straight lines pass through unchanged.

use std::f64::consts::PI;
use std::iter::repeat_n;

/// Thesis §3.2.2: centred moving average over ±`half_width` samples, window shrinking near the ends.
///
/// At sample i the window is ±min(half_width, i, n−1−i), so it stays symmetric (zero phase),
/// the first and last samples are returned unchanged and constants and lines pass exactly.
/// O(n): window sums are differences of compensated prefix sums of `x − x[0]`, so long
/// records do not accumulate rounding drift. A centred window has an odd length, so the
/// dynamic test's 20-point window is best matched by `half_width = 10` (21 points).
pub fn moving_average(x: &[f64], half_width: usize) -> Vec<f64> {
    let Some(&base) = x.first() else {
        return Vec::new();
    };
    let n = x.len();
    // Prefix sums as (high, low) pairs: `high[k] + low[k]` is Σ_{j<k} (x[j] − base) to about eps².
    let mut high = Vec::with_capacity(n + 1);
    let mut low = Vec::with_capacity(n + 1);
    let (mut sum, mut compensation) = (0.0_f64, 0.0_f64);
    high.push(sum);
    low.push(compensation);
    for &v in x {
        let d = v - base;
        let t = sum + d;
        compensation += if sum.abs() >= d.abs() {
            (sum - t) + d
        } else {
            (d - t) + sum
        };
        sum = t;
        high.push(sum);
        low.push(compensation);
    }
    (0..n)
        .map(|i| {
            let w = half_width.min(i).min(n - 1 - i);
            if w == 0 {
                return x[i];
            }
            let (a, b) = (i - w, i + w + 1);
            let window_sum = (high[b] - high[a]) + (low[b] - low[a]);
            base + window_sum / (2 * w + 1) as f64
        })
        .collect()
}

/// Why a low-pass FIR design was rejected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FilterError {
    /// The order is odd, below 2 or above [`FirLowPass::MAX_ORDER`].
    #[error("FIR order {order} is invalid: expected an even order from 2 to {max} (order + 1 taps)")]
    Order {
        /// The rejected order.
        order: usize,
        /// Largest accepted order.
        max: usize,
    },
    /// The sample rate is not a finite positive frequency.
    #[error("sample rate {sample_hz} Hz is invalid: expected a finite rate > 0 Hz")]
    SampleRate {
        /// The rejected sample rate, Hz.
        sample_hz: f64,
    },
    /// The cut-off is not strictly between 0 Hz and the Nyquist frequency.
    #[error(
        "cut-off {cutoff_hz} Hz is invalid: expected 0 Hz < cut-off < {nyquist_hz} Hz \
         (half the {sample_hz} Hz sample rate)"
    )]
    Cutoff {
        /// The rejected cut-off, Hz.
        cutoff_hz: f64,
        /// The sample rate it was paired with, Hz.
        sample_hz: f64,
        /// Half the sample rate, Hz.
        nyquist_hz: f64,
    },
}

/// Linear-phase low-pass FIR filter (windowed sinc, Hamming window), applied offline without lag.
#[derive(Debug, Clone, PartialEq)]
pub struct FirLowPass {
    /// order + 1 symmetric taps summing to 1.
    taps: Vec<f64>,
}

impl FirLowPass {
    /// Largest accepted order: bounds the tap allocation; longer offline FIRs are a design mistake.
    pub const MAX_ORDER: usize = 1 << 16;

    /// Window method (Oppenheim & Schafer, Discrete-Time Signal Processing), Hamming window.
    ///
    /// Taps h\[n\] = w\[n\]·sin(2π f_c m/f_s)/(π m), m = n − order/2, normalised to sum 1 (unit
    /// DC gain); the gain at the cut-off is about 0.5 (−6 dB). Exactly symmetric by construction.
    pub fn design(order: usize, cutoff_hz: f64, sample_hz: f64) -> Result<Self, FilterError> {
        if order < 2 || !order.is_multiple_of(2) || order > Self::MAX_ORDER {
            return Err(FilterError::Order {
                order,
                max: Self::MAX_ORDER,
            });
        }
        if !(sample_hz.is_finite() && sample_hz > 0.0) {
            return Err(FilterError::SampleRate { sample_hz });
        }
        let nyquist_hz = sample_hz / 2.0;
        let ratio = cutoff_hz / sample_hz;
        if !(cutoff_hz > 0.0 && cutoff_hz < nyquist_hz && ratio > 0.0) {
            return Err(FilterError::Cutoff {
                cutoff_hz,
                sample_hz,
                nyquist_hz,
            });
        }
        Ok(Self::windowed_sinc(order, ratio))
    }

    /// Thesis §3.1.2: 20th-order FIR, 10 Hz cut-off at 100 Hz.
    ///
    /// Computed from its taps: |H| = 0.9984 at 1 Hz, 0.919 at 5 Hz, 0.497 (−6.1 dB) at 10 Hz, 0.078 at
    /// 15 Hz, 2.8·10⁻³ at 20 Hz, 6.7·10⁻⁴ at 30 Hz, 7.2·10⁻⁴ at 40 Hz. Guaranteed stop band (checked on
    /// a 1 mHz grid): |H| ≤ 2.8·10⁻³ (−51 dB) for f ≥ 20 Hz and |H| ≤ 7.3·10⁻⁴ (−62.7 dB) for f ≥ 25 Hz.
    pub fn thesis() -> Self {
        Self::windowed_sinc(20, 10.0 / 100.0)
    }

    /// Hamming-windowed sinc taps for a validated even `order` ≥ 2 and cut-off/sample ratio in (0, ½).
    fn windowed_sinc(order: usize, ratio: f64) -> Self {
        let half = order / 2;
        // One side m = 0..=half (window 0.54 + 0.46·cos(2πm/order) is Hamming centred on m = 0).
        let side: Vec<f64> = (0..=half)
            .map(|m| {
                let m = m as f64;
                let sinc = if m == 0.0 {
                    2.0 * ratio
                } else {
                    (2.0 * PI * ratio * m).sin() / (PI * m)
                };
                sinc * (0.54 + 0.46 * (2.0 * PI * m / order as f64).cos())
            })
            .collect();
        let mut taps: Vec<f64> = side.iter().rev().chain(&side[1..]).copied().collect();
        let total: f64 = taps.iter().sum();
        for h in &mut taps {
            *h /= total;
        }
        Self { taps }
    }

    /// The order + 1 symmetric taps, summing to 1.
    pub fn taps(&self) -> &[f64] {
        &self.taps
    }

    /// Filter order (number of taps − 1).
    pub fn order(&self) -> usize {
        self.taps.len() - 1
    }

    /// Delay of the causal filter, order/2 samples; [`FirLowPass::filter`] compensates it.
    pub fn group_delay_samples(&self) -> usize {
        self.order() / 2
    }

    /// Frequency response magnitude |H(e^{jω})|, ω = 2π f/f_s, summed exactly over the taps.
    pub fn magnitude(&self, f_hz: f64, sample_hz: f64) -> f64 {
        let omega = 2.0 * PI * f_hz / sample_hz;
        let centre = self.group_delay_samples() as f64;
        let (re, im) = self.taps.iter().enumerate().fold((0.0, 0.0), |(re, im), (n, &h)| {
            let phase = omega * (n as f64 - centre);
            (re + h * phase.cos(), im - h * phase.sin())
        });
        re.hypot(im)
    }

    /// Filter a record offline: group delay compensated (output aligned with input, no lag).
    ///
    /// Ends are padded by odd reflection about the end samples (x\[−k\] = 2x\[0\] − x\[k\], as
    /// scipy's filtfilt `padtype="odd"`), so constants and lines pass exactly at every sample.
    /// A record shorter than order/2 + 1 samples is reflected as far as it reaches and the
    /// last reflected value repeated beyond; constants still pass exactly, lines only nearly.
    pub fn filter(&self, x: &[f64]) -> Vec<f64> {
        if x.is_empty() {
            return Vec::new();
        }
        let padded = odd_reflect_pad(x, self.group_delay_samples());
        // Symmetric taps: y[i] = Σ_k h[k]·x[i + k − order/2], i.e. a window of the padded record.
        padded
            .windows(self.taps.len())
            .map(|window| self.taps.iter().zip(window).map(|(h, v)| h * v).sum())
            .collect()
    }
}

/// `x` (non-empty) extended by `pad` samples each side by odd reflection about its end samples.
fn odd_reflect_pad(x: &[f64], pad: usize) -> Vec<f64> {
    let n = x.len();
    let (first, last) = (x[0], x[n - 1]);
    let reach = pad.min(n - 1);
    let mut out = Vec::with_capacity(n + 2 * pad);
    out.extend(repeat_n(2.0 * first - x[reach], pad - reach));
    out.extend((1..=reach).rev().map(|k| 2.0 * first - x[k]));
    out.extend_from_slice(x);
    out.extend((1..=reach).map(|k| 2.0 * last - x[n - 1 - k]));
    out.extend(repeat_n(2.0 * last - x[n - 1 - reach], pad - reach));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const FS: f64 = 100.0;

    /// `a + b·k` for k = 0..n.
    fn line(n: usize, a: f64, b: f64) -> Vec<f64> {
        (0..n).map(|k| a + b * k as f64).collect()
    }

    /// sin(2π f k/FS + phase) for k = 0..n.
    fn sine(n: usize, f_hz: f64, phase: f64) -> Vec<f64> {
        (0..n)
            .map(|k| (2.0 * PI * f_hz * k as f64 / FS + phase).sin())
            .collect()
    }

    /// Largest |a − b| over the samples.
    fn max_diff(a: &[f64], b: &[f64]) -> f64 {
        assert_eq!(a.len(), b.len());
        a.iter().zip(b).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max)
    }

    /// Largest |H| on a 0.001 Hz grid from `from_hz` to Nyquist.
    fn max_magnitude_from(fir: &FirLowPass, from_hz: f64) -> f64 {
        let steps = ((FS / 2.0 - from_hz) / 1e-3).round() as usize;
        (0..=steps)
            .map(|k| fir.magnitude(from_hz + k as f64 * 1e-3, FS))
            .fold(0.0, f64::max)
    }

    #[test]
    fn thesis_filter_has_unit_dc_gain() {
        let fir = FirLowPass::thesis();
        assert_eq!(fir.order(), 20);
        assert_eq!(fir.taps().len(), 21);
        assert_eq!(fir.group_delay_samples(), 10);
        assert!((fir.taps().iter().sum::<f64>() - 1.0).abs() <= 1e-15);
        assert!((fir.magnitude(0.0, FS) - 1.0).abs() <= 1e-15);
    }

    #[test]
    fn thesis_is_the_20th_order_10_hz_design() {
        assert_eq!(FirLowPass::thesis(), FirLowPass::design(20, 10.0, 100.0).unwrap());
    }

    /// At the cut-off the windowed sinc sits at ½ plus the leakage of the two mirrored band
    /// edges, each at most Hamming's peak approximation error δ ≈ 0.0022 (−53 dB): |H − ½| ≤ 2δ.
    /// Holds once the cut-off is a transition width (≈ 3.3 f_s/order) from 0 Hz and Nyquist.
    #[test]
    fn gain_at_cutoff_is_one_half() {
        for order in (10..=200).step_by(10) {
            let width = 3.3 / order as f64;
            for k in 1..50 {
                let ratio = k as f64 / 100.0;
                if ratio < width || 0.5 - ratio < width {
                    continue;
                }
                let fir = FirLowPass::design(order, ratio * FS, FS).unwrap();
                let gain = fir.magnitude(ratio * FS, FS);
                assert!(
                    (gain - 0.5).abs() <= 0.0045,
                    "order {order}, cut-off {} Hz: |H| = {gain}",
                    ratio * FS
                );
            }
        }
    }

    #[test]
    fn thesis_stop_band_meets_documented_attenuation() {
        let fir = FirLowPass::thesis();
        assert!(max_magnitude_from(&fir, 20.0) <= 2.8e-3);
        assert!(max_magnitude_from(&fir, 25.0) <= 7.3e-4);
    }

    #[test]
    fn pass_band_sine_keeps_phase_and_is_scaled_by_gain() {
        let fir = FirLowPass::thesis();
        let x = sine(1000, 1.0, 0.3);
        let y = fir.filter(&x);
        let gain = fir.magnitude(1.0, FS);
        assert!(gain > 0.998);
        // Away from the padded ends the output is exactly |H|·x: no lag, no phase shift.
        let scaled: Vec<f64> = x.iter().map(|v| gain * v).collect();
        assert!(max_diff(&y[10..990], &scaled[10..990]) < 1e-12);
    }

    #[test]
    fn stop_band_sine_is_attenuated() {
        let fir = FirLowPass::thesis();
        let x = sine(1000, 40.0, 0.3);
        let y = fir.filter(&x);
        let gain = fir.magnitude(40.0, FS);
        assert!(gain <= 7.3e-4);
        // Symmetric taps give a real response, ±|H|: the sine comes out scaled by ±gain, up to
        // the ~1e-13 rounding of the samples' phase (broadband, so not attenuated).
        let interior = &y[10..990];
        let plus: Vec<f64> = x[10..990].iter().map(|v| gain * v).collect();
        let minus: Vec<f64> = plus.iter().map(|v| -v).collect();
        assert!(max_diff(interior, &plus).min(max_diff(interior, &minus)) < 1e-12);
        assert!(interior.iter().all(|v| v.abs() <= 7.3e-4));
    }

    #[test]
    fn fir_passes_constants_and_ramps_at_every_sample() {
        for fir in [FirLowPass::thesis(), FirLowPass::design(40, 3.0, FS).unwrap()] {
            // Full odd reflection needs order/2 + 1 samples.
            let shortest = fir.group_delay_samples() + 1;
            for n in [shortest, 2 * shortest, 50, 300] {
                for (a, b) in [(2.5, 0.0), (-1.0, 0.37), (1e3, -2.0)] {
                    let x = line(n, a, b);
                    let scale = a.abs() + (b * n as f64).abs();
                    assert!(
                        max_diff(&fir.filter(&x), &x) <= 1e-13 * scale,
                        "n = {n}, a = {a}, b = {b}"
                    );
                }
            }
        }
    }

    #[test]
    fn moving_average_passes_constants_and_ramps_at_every_sample() {
        for n in [1, 2, 3, 50, 1000] {
            for half_width in [0, 1, 5, 10, 100, usize::MAX] {
                let constant = vec![0.1; n];
                assert_eq!(moving_average(&constant, half_width), constant);
                let x = line(n, -3.0, 0.37);
                let scale = 3.0 + 0.37 * n as f64;
                assert!(max_diff(&moving_average(&x, half_width), &x) <= 1e-14 * scale);
            }
        }
    }

    #[test]
    fn moving_average_keeps_end_samples() {
        let x = sine(200, 3.0, 0.1);
        let y = moving_average(&x, 20);
        assert_eq!(y[0], x[0]);
        assert_eq!(y[199], x[199]);
        // One sample in, the window is ±1.
        assert!((y[1] - (x[0] + x[1] + x[2]) / 3.0).abs() < 1e-15);
    }

    /// Interior gain of a ±N mean on a sinusoid: Dirichlet kernel sin((2N+1)ωT/2)/((2N+1) sin(ωT/2)).
    #[test]
    fn moving_average_gain_is_dirichlet_kernel() {
        for (half_width, f_hz) in [(100, 0.3), (100, 0.07), (10, 2.0), (10, 7.3)] {
            let x = sine(3000, f_hz, 0.7);
            let y = moving_average(&x, half_width);
            let half_angle = PI * f_hz / FS;
            let span = (2 * half_width + 1) as f64;
            let gain = (span * half_angle).sin() / (span * half_angle.sin());
            let expected: Vec<f64> = x.iter().map(|v| gain * v).collect();
            let interior = half_width..3000 - half_width;
            assert!(
                max_diff(&y[interior.clone()], &expected[interior]) < 1e-12,
                "N = {half_width}, f = {f_hz} Hz"
            );
        }
    }

    #[test]
    fn design_rejects_bad_order() {
        for order in [0, 1, 21, FirLowPass::MAX_ORDER + 2] {
            let err = FirLowPass::design(order, 10.0, FS).unwrap_err();
            assert_eq!(
                err,
                FilterError::Order {
                    order,
                    max: FirLowPass::MAX_ORDER
                }
            );
            assert!(err.to_string().contains(&format!("order {order}")));
        }
    }

    #[test]
    fn design_rejects_cutoff_outside_open_band() {
        for cutoff_hz in [50.0, 60.0, 0.0, -1.0, f64::NAN, f64::INFINITY] {
            let err = FirLowPass::design(20, cutoff_hz, FS).unwrap_err();
            assert!(matches!(err, FilterError::Cutoff { nyquist_hz, .. } if nyquist_hz == 50.0));
            let message = err.to_string();
            assert!(
                message.contains(&format!("cut-off {cutoff_hz} Hz")) && message.contains("< 50 Hz"),
                "{message}"
            );
        }
    }

    #[test]
    fn design_rejects_bad_sample_rate() {
        for sample_hz in [0.0, -100.0, f64::NAN, f64::INFINITY] {
            let err = FirLowPass::design(20, 10.0, sample_hz).unwrap_err();
            assert!(matches!(err, FilterError::SampleRate { .. }));
            assert!(err.to_string().contains(&format!("sample rate {sample_hz} Hz")));
        }
    }

    #[test]
    fn short_signals_do_not_panic() {
        let fir = FirLowPass::thesis();
        assert!(fir.filter(&[]).is_empty());
        assert!(moving_average(&[], 100).is_empty());
        assert_eq!(fir.filter(&[4.2]), vec![4.2]);
        assert_eq!(moving_average(&[4.2], 100), vec![4.2]);
        let constant = [-1.5; 3];
        assert!(max_diff(&fir.filter(&constant), &constant) <= 1e-15);
        let x = [1.0, -2.0, 0.5];
        assert_eq!(fir.filter(&x).len(), 3);
        let y = moving_average(&x, 100);
        assert_eq!((y[0], y[2]), (1.0, 0.5));
        assert!((y[1] - (1.0 - 2.0 + 0.5) / 3.0).abs() < 1e-15);
    }

    /// Odd reflection: x[−k] = 2x[0] − x[k]; beyond the record the last reflected value repeats.
    #[test]
    fn padding_reflects_oddly_about_end_samples() {
        assert_eq!(
            odd_reflect_pad(&[1.0, 2.0, 4.0], 3),
            vec![-2.0, -2.0, 0.0, 1.0, 2.0, 4.0, 6.0, 7.0, 7.0]
        );
        assert_eq!(odd_reflect_pad(&[3.0], 2), vec![3.0; 5]);
    }

    proptest! {
        #[test]
        fn designs_are_symmetric_with_unit_dc_gain(half in 1usize..100, ratio in 1e-3..0.499_f64) {
            let fir = FirLowPass::design(2 * half, ratio * FS, FS).unwrap();
            let taps = fir.taps();
            prop_assert!(taps.iter().all(|h| h.is_finite()));
            for k in 0..taps.len() {
                prop_assert_eq!(taps[k], taps[taps.len() - 1 - k]);
            }
            prop_assert!((taps.iter().sum::<f64>() - 1.0).abs() <= 1e-14);
            prop_assert!((fir.magnitude(0.0, FS) - 1.0).abs() <= 1e-14);
        }

        #[test]
        fn both_filters_pass_lines(
            n in 2usize..400,
            a in -10.0..10.0_f64,
            b in -1.0..1.0_f64,
            half_width in 0usize..150,
        ) {
            let x = line(n, a, b);
            let scale = a.abs() + (b * n as f64).abs();
            prop_assert!(max_diff(&moving_average(&x, half_width), &x) <= 1e-13 * scale);
            if n > 10 {
                prop_assert!(max_diff(&FirLowPass::thesis().filter(&x), &x) <= 1e-13 * scale);
            }
        }
    }
}
