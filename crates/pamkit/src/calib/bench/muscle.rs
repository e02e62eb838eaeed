//! The virtual sensorized muscle's true force law (thesis §3.1.1 muscle: 22 cm long, 2.2 cm
//! outer diameter; §3.1.3–3.1.4 numbers). Virtual bench (chosen where the thesis gives none).
//!
//! A McKibben-like law with a pressure-dependent free contraction: with p the gauge pressure,
//! c the contraction and u = c / c_free(p),
//!
//! - c_free(p) = c_sat·(1 − exp(−p/p_sat)): the silicone bladder lets the braid contract
//!   further as pressure rises, saturating (chosen form);
//! - F(p, c) = G·p·Φ(u), Φ(u) = ((1 − s·u)² − (1 − s)²) / (1 − (1 − s)²) on 0 ≤ u ≤ 1: the
//!   ideal McKibben law a(1 − ε)² − b rescaled to zero at the free contraction (s sets its
//!   convexity); Φ = 0 (slack) for u ≥ 1; a stretched muscle (c < 0) continues the line
//!   with the slope at u = 0.
//!
//! F rises with p and falls with c wherever it is positive, and is not a polynomial in
//! (p, c): c_free is exponential in p.

use super::noise::{Noise, gaussian};
use rand_chacha::ChaCha8Rng;

/// Muscle nominal length, m (thesis §3.1.1).
pub const MUSCLE_LENGTH: f64 = 0.22;
/// Muscle outer diameter, m (thesis §3.1.1).
pub const MUSCLE_DIAMETER: f64 = 0.022;
/// Top pressure of every bench protocol, Pa gauge (thesis §3.1.3–3.1.4: 55 kPa).
pub const P_GAUGE_FULL: f64 = 55e3;
/// Highest pressure the supply can give, Pa gauge (thesis §3.1.2: accumulator 12–14 psi).
pub const P_GAUGE_SUPPLY: f64 = 82.7e3;

/// Muscle 1's free contraction at 55 kPa, m (thesis §3.1.3: "approximately 3.8 cm").
const FREE_CONTRACTION_FULL: f64 = 0.038;
/// Muscle 1's force at zero contraction and 55 kPa, N (thesis §3.1.4: 120 N).
const FORCE_FULL: f64 = 120.0;
/// Pressure scale of the free-contraction curve, Pa (chosen: c_free(5 kPa) ≈ 6.6 mm).
const P_SAT: f64 = 32e3;
/// Convexity of Φ (chosen: initial slope −37 N/cm at 55 kPa, 25 N/cm at the free end).
const SHAPE: f64 = 0.6;
/// Force gains of muscles 1–4 relative to muscle 1 (chosen: a 7.7-N spread at 55 kPa and
/// zero contraction, thesis §3.1.4).
const GAIN: [f64; 4] = [1.0, 0.936, 0.965, 0.982];
/// Free-contraction scales of muscles 1–4 (chosen: ±2 %).
const SCALE: [f64; 4] = [1.0, 1.015, 0.985, 1.008];

/// One muscle's true force law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BenchMuscle {
    /// G, N/Pa: force per gauge pressure at zero contraction.
    pub force_gain: f64,
    /// c_sat, m: the free contraction approached at high pressure.
    pub free_contraction_max: f64,
    /// p_sat, Pa: pressure scale of the free-contraction curve.
    pub free_contraction_pressure: f64,
    /// s, 0 < s < 1: convexity of the force–contraction curve.
    pub shape: f64,
}

/// A muscle at one pressure: the pressure-dependent part of the law, evaluated once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inflated {
    /// G·p, N.
    pub blocked_force: f64,
    /// c_free(p), m.
    pub free_contraction: f64,
    shape: f64,
}

impl BenchMuscle {
    /// Virtual bench: the thesis' four muscles m1–m4 (chosen spread, see module docs).
    pub fn four() -> [Self; 4] {
        [0, 1, 2, 3].map(Self::muscle)
    }

    fn muscle(k: usize) -> Self {
        let c_sat = FREE_CONTRACTION_FULL / (1.0 - (-P_GAUGE_FULL / P_SAT).exp());
        Self {
            force_gain: GAIN[k] * FORCE_FULL / P_GAUGE_FULL,
            free_contraction_max: SCALE[k] * c_sat,
            free_contraction_pressure: P_SAT,
            shape: SHAPE,
        }
    }

    /// Virtual bench: the four muscles' average (gain 0.97, scale 1), the model the open-loop
    /// pressure commands are computed from (standing in for the thesis' third-order
    /// regression of blocked-force data, §3.2).
    pub fn nominal() -> Self {
        Self {
            force_gain: 0.97 * FORCE_FULL / P_GAUGE_FULL,
            ..Self::muscle(0)
        }
    }

    /// Virtual bench: the same muscle on another test, cycle or trial: force gain and
    /// free-contraction scale multiplied by 1 + N(0, σ) from `noise` (the muscle's
    /// repeatability, unseen by its sensors).
    pub fn repeat(&self, noise: &Noise, rng: &mut ChaCha8Rng) -> Self {
        Self {
            force_gain: self.force_gain * (1.0 + gaussian(rng, noise.muscle_gain_sd)),
            free_contraction_max: self.free_contraction_max * (1.0 + gaussian(rng, noise.muscle_free_contraction_sd)),
            ..*self
        }
    }

    /// Virtual bench: the pressure-dependent part of the law at `p_gauge` (Pa).
    pub fn inflated(&self, p_gauge: f64) -> Inflated {
        let p = p_gauge.max(0.0);
        Inflated {
            blocked_force: self.force_gain * p,
            free_contraction: self.free_contraction_max * (1.0 - (-p / self.free_contraction_pressure).exp()),
            shape: self.shape,
        }
    }

    /// Virtual bench: tension (N) at gauge pressure `p_gauge` (Pa) and contraction `c` (m).
    pub fn force(&self, p_gauge: f64, c: f64) -> f64 {
        self.inflated(p_gauge).force(c)
    }

    /// Virtual bench: the gauge pressure (Pa) at which the muscle pulls `tension` (N) at
    /// contraction `c` (m), by bisection on the monotone F(·, c); 0 for a tension ≤ 0, and the
    /// supply pressure when even that falls short (the controller saturates).
    pub fn pressure_for_tension(&self, tension: f64, c: f64) -> f64 {
        if tension.is_nan() || tension <= 0.0 {
            return 0.0;
        }
        let (mut lo, mut hi) = (0.0, P_GAUGE_SUPPLY);
        if self.force(hi, c) <= tension {
            return hi;
        }
        while hi - lo > 1e-9 {
            let mid = 0.5 * (lo + hi);
            if self.force(mid, c) < tension {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }
}

impl Inflated {
    /// Virtual bench: tension (N) at contraction `c` (m).
    pub fn force(&self, c: f64) -> f64 {
        self.force_and_slope(c).0
    }

    /// Virtual bench: tension (N) and dF/dc (N/m) at contraction `c` (m).
    pub fn force_and_slope(&self, c: f64) -> (f64, f64) {
        if self.free_contraction <= 0.0 || self.blocked_force <= 0.0 {
            return (0.0, 0.0);
        }
        let s = self.shape;
        let norm = 1.0 - (1.0 - s) * (1.0 - s);
        let u = c / self.free_contraction;
        let (phi, dphi) = if u >= 1.0 {
            (0.0, 0.0)
        } else if u < 0.0 {
            let slope = -2.0 * s / norm;
            (1.0 + slope * u, slope)
        } else {
            let a = 1.0 - s * u;
            ((a * a - (1.0 - s) * (1.0 - s)) / norm, -2.0 * s * a / norm)
        };
        (
            self.blocked_force * phi,
            self.blocked_force * dphi / self.free_contraction,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn thesis_numbers() {
        let m = BenchMuscle::four()[0];
        assert_relative_eq!(m.force(P_GAUGE_FULL, 0.0), 120.0, max_relative = 1e-12);
        assert_relative_eq!(m.inflated(P_GAUGE_FULL).free_contraction, 0.038, max_relative = 1e-12);
        let forces: Vec<f64> = BenchMuscle::four().iter().map(|m| m.force(P_GAUGE_FULL, 0.0)).collect();
        let spread = forces.iter().cloned().fold(f64::MIN, f64::max) - forces.iter().cloned().fold(f64::MAX, f64::min);
        assert!((spread - 7.7).abs() < 0.1, "spread {spread} N");
    }

    #[test]
    fn force_rises_with_pressure_falls_with_contraction_and_is_zero_when_slack() {
        for m in BenchMuscle::four() {
            for i in 0..=60 {
                let p = 1e3 * i as f64;
                let c_free = m.inflated(p).free_contraction;
                for j in 0..=90 {
                    let c = -0.005 + 0.0005 * j as f64;
                    let f = m.force(p, c);
                    assert!(f >= 0.0);
                    if c >= c_free {
                        assert_eq!(f, 0.0, "p {p} c {c}");
                    } else if p > 0.0 {
                        assert!(f > 0.0);
                        assert!(m.force(p + 500.0, c) > f, "not rising in p at p {p} c {c}");
                        assert!(m.force(p, c + 1e-4) < f, "not falling in c at p {p} c {c}");
                    }
                }
            }
        }
    }

    #[test]
    fn slope_matches_finite_differences() {
        let m = BenchMuscle::four()[2].inflated(31e3);
        let h = 1e-7;
        for c in [-0.004, 0.001, 0.01, 0.02, 0.025] {
            let fd = (m.force(c + h) - m.force(c - h)) / (2.0 * h);
            assert_relative_eq!(m.force_and_slope(c).1, fd, max_relative = 1e-6);
        }
    }

    #[test]
    fn not_a_low_order_polynomial() {
        // Along c = 0 the force is linear in p, but at fixed c > 0 the fourth and fifth
        // differences in p do not vanish (a cubic in p would make them zero).
        let m = BenchMuscle::four()[0];
        let f = |p: f64| m.force(p, 0.005);
        let h = 5e3;
        let p0 = 20e3;
        let d4 = f(p0) - 4.0 * f(p0 + h) + 6.0 * f(p0 + 2.0 * h) - 4.0 * f(p0 + 3.0 * h) + f(p0 + 4.0 * h);
        assert!(d4.abs() > 1e-3, "fourth difference {d4}");
    }

    #[test]
    fn pressure_for_tension_inverts_the_force() {
        let m = BenchMuscle::nominal();
        for c in [0.002, 0.0175, 0.03] {
            let p = m.pressure_for_tension(7.5, c);
            assert!(p > 0.0 && p < P_GAUGE_FULL, "p {p} at c {c}");
            assert_relative_eq!(m.force(p, c), 7.5, max_relative = 1e-9);
        }
        assert_eq!(m.pressure_for_tension(0.0, 0.01), 0.0);
        assert_eq!(m.pressure_for_tension(f64::NAN, 0.01), 0.0);
        assert_eq!(m.pressure_for_tension(1e4, 0.01), P_GAUGE_SUPPLY);
    }
}
