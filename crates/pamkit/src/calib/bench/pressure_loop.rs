//! The closed-loop pressure controller of one muscle as the bench sees it (thesis §3.1.2: PI
//! plus feed-forward at 100 Hz on PWM solenoid valves, pressure filtered at 10 Hz): a
//! first-order lag toward the setpoint plus ripple. Virtual bench (chosen model).

use super::noise::gaussian;
use rand_chacha::ChaCha8Rng;

/// Time constant of the pressure response to a setpoint change, s (chosen).
pub const PRESSURE_TIME_CONSTANT_S: f64 = 0.15;
/// Correlation time of the valve ripple, s (chosen: the 10-Hz filter passes slow ripple).
pub const RIPPLE_TIME_S: f64 = 0.15;
/// Pressure below which the ripple fades out (a vented muscle sits at 0 gauge), Pa (chosen).
pub const RIPPLE_FADE_PA: f64 = 5e3;

/// One muscle's pressure loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PressureLoop {
    /// Filtered pressure (without ripple), Pa gauge.
    pub filtered_pa: f64,
    /// σ of the ripple, Pa.
    pub ripple_sigma_pa: f64,
    ripple: f64,
}

impl PressureLoop {
    /// Virtual bench: a vented muscle (0 Pa gauge).
    pub fn vented(ripple_sigma_pa: f64) -> Self {
        Self {
            filtered_pa: 0.0,
            ripple_sigma_pa,
            ripple: 0.0,
        }
    }

    /// Virtual bench: advance `dt` (s) toward `setpoint_pa`; returns the muscle's gauge
    /// pressure (Pa, ≥ 0). The lag is integrated exactly; the ripple is an
    /// Ornstein–Uhlenbeck process (exact discretisation) scaled by min(1, p/5 kPa).
    pub fn step(&mut self, setpoint_pa: f64, dt: f64, rng: &mut ChaCha8Rng) -> f64 {
        let a = (-dt / PRESSURE_TIME_CONSTANT_S).exp();
        self.filtered_pa = setpoint_pa + (self.filtered_pa - setpoint_pa) * a;
        let b = (-dt / RIPPLE_TIME_S).exp();
        self.ripple = b * self.ripple + gaussian(rng, self.ripple_sigma_pa * (1.0 - b * b).sqrt());
        let fade = (self.filtered_pa / RIPPLE_FADE_PA).clamp(0.0, 1.0);
        (self.filtered_pa + fade * self.ripple).max(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn without_ripple_the_step_response_is_first_order() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut lp = PressureLoop::vented(0.0);
        let dt = 0.01;
        for k in 1..=100 {
            let p = lp.step(20e3, dt, &mut rng);
            let expect = 20e3 * (1.0 - (-(k as f64) * dt / PRESSURE_TIME_CONSTANT_S).exp());
            assert!((p - expect).abs() < 1e-8, "{p} vs {expect}");
        }
    }

    #[test]
    fn ripple_has_the_configured_spread() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let mut lp = PressureLoop::vented(300.0);
        lp.filtered_pa = 30e3;
        let xs: Vec<f64> = (0..200_000).map(|_| lp.step(30e3, 0.01, &mut rng) - 30e3).collect();
        let rms = (xs.iter().map(|x| x * x).sum::<f64>() / xs.len() as f64).sqrt();
        assert!((rms - 300.0).abs() < 20.0, "ripple rms {rms}");
    }
}
