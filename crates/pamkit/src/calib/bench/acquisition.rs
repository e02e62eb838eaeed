//! The analog front end and ADC that turn a sensor's noise-free voltage into a sample:
//! white noise, rare spikes (thesis §3.2.1), clipping and 14-bit quantisation over 3.3 V
//! (thesis §3.1.2, MSP432).

use super::noise::{Noise, gaussian};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// ADC resolution, bits (thesis §3.1.2).
pub const ADC_BITS: u32 = 14;
/// ADC full scale, V (MSP432 3.3-V reference).
pub const ADC_FULL_SCALE_V: f64 = 3.3;
/// One ADC step, V (full scale / 2¹⁴).
pub const ADC_LSB_V: f64 = ADC_FULL_SCALE_V / (1u32 << ADC_BITS) as f64;

/// Virtual bench: the ADC's reading of voltage `v`: clipped to [0, 3.3 V] and rounded to
/// the nearest of its 2¹⁴ levels (codes 0 … 2¹⁴ − 1).
pub fn quantise(v: f64) -> f64 {
    let top = ((1u32 << ADC_BITS) - 1) as f64;
    (v / ADC_LSB_V).round().clamp(0.0, top) * ADC_LSB_V
}

/// Virtual bench: a spike to add to one sample, V: zero with probability 1 − `rate`, else a
/// size drawn uniformly from `noise.spike_v` with a random sign.
pub fn spike(noise: &Noise, rng: &mut ChaCha8Rng) -> f64 {
    if noise.spike_rate <= 0.0 || rng.random::<f64>() >= noise.spike_rate {
        return 0.0;
    }
    let [lo, hi] = noise.spike_v;
    let size = lo + (hi - lo) * rng.random::<f64>();
    if rng.random_bool(0.5) { size } else { -size }
}

/// Virtual bench: one recorded sample of optical channel `channel` (0 length, 1 pressure)
/// from the noise-free voltage `v_clean` (V) plus a baseline offset `offset_v` (V): white
/// noise, spike, then the ADC (when enabled).
pub fn sample(v_clean: f64, offset_v: f64, channel: usize, noise: &Noise, rng: &mut ChaCha8Rng) -> f64 {
    let sigma = noise.optical_white_v[channel.min(1)];
    let v = v_clean + offset_v + gaussian(rng, sigma) + spike(noise, rng);
    if noise.adc { quantise(v) } else { v }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn quantisation_rounds_to_the_nearest_step_and_clips() {
        for v in [0.0, 0.1, 1.23456, 2.5, 3.29] {
            let q = quantise(v);
            assert!((q - v).abs() <= 0.5 * ADC_LSB_V + 1e-15, "{v} -> {q}");
            assert!(((q / ADC_LSB_V) - (q / ADC_LSB_V).round()).abs() < 1e-9);
        }
        assert_eq!(quantise(-0.4), 0.0);
        assert_eq!(quantise(5.0), ((1 << 14) - 1) as f64 * ADC_LSB_V);
        assert!(quantise(5.0) < ADC_FULL_SCALE_V);
    }

    #[test]
    fn spike_rate_matches_the_configured_rate() {
        let noise = Noise {
            spike_rate: 1e-3,
            spike_v: [0.2, 1.0],
            ..Noise::none()
        };
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let n = 400_000;
        let spikes = (0..n).filter(|_| spike(&noise, &mut rng) != 0.0).count() as f64;
        // Binomial: mean n·r, σ = √(n·r·(1 − r)); allow 4σ.
        let (mean, sd) = (n as f64 * 1e-3, (n as f64 * 1e-3 * (1.0 - 1e-3)).sqrt());
        assert!(
            (spikes - mean).abs() < 4.0 * sd,
            "{spikes} spikes, expected {mean} ± {sd}"
        );
        let none = Noise::none();
        assert!((0..10_000).all(|_| spike(&none, &mut rng) == 0.0));
    }

    #[test]
    fn spike_sizes_lie_in_the_configured_range() {
        let noise = Noise {
            spike_rate: 1.0,
            spike_v: [0.2, 1.0],
            ..Noise::none()
        };
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        let sizes: Vec<f64> = (0..10_000).map(|_| spike(&noise, &mut rng)).collect();
        assert!(sizes.iter().all(|s| (0.2..=1.0).contains(&s.abs())));
        let positive = sizes.iter().filter(|s| **s > 0.0).count() as f64;
        assert!((positive - 5000.0).abs() < 4.0 * 50.0);
    }
}
