//! The smooth force model of the thesis robot's mesh muscle, with the values of the
//! public reference implementation (shared/reference/mesh-muscle.md).
//!
//! With g the gauge pressure in kPa and x the contraction in cm: the free (maximum)
//! contraction x0(g) is a quartic, f0 = 1.966409·g N is the force at zero contraction and
//! k = 0.35541599·g N/cm the initial slope. On 0 ≤ x ≤ x0 the force is the cubic
//! `f0 − kx + c2x² + c3x³` with F(x0) = 0 and F′(x0) = 0 (so it leaves zero smoothly);
//! stretched (x < 0) it continues the line `f0 − kx`; it is zero beyond x0 or at g ≤ 0.
//!
//! The quartic x0(g) peaks at about 290 kPa and then falls, reaching zero near 500 kPa,
//! which would leave a muscle at the thesis' 550 kPa source unable to pull at all. By
//! default x0 is therefore held at its peak value above the peak pressure (a muscle's
//! contraction range does not shrink with pressure); `hold_x0_beyond_peak = false`
//! reproduces the reference polynomial exactly.

use super::force::{ForceEval, ForceModel};

/// x0(g) coefficients, cm per kPaⁱ.
pub(crate) const X0: [f64; 5] = [3.05583930, 7.58361626e-2, -4.91579771e-4, 1.42792618e-6, -1.54817477e-9];
/// f0 = F0·g, N per kPa.
pub(crate) const F0: f64 = 1.966409;
/// k = K·g, N/cm per kPa.
pub(crate) const K: f64 = 0.35541599;

/// Smooth mesh-muscle force model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshSmooth {
    /// Hold x0 at its maximum for pressures above the quartic's peak (see module docs).
    pub hold_x0_beyond_peak: bool,
    /// Gauge pressure of the quartic's peak, kPa.
    peak_kpa: f64,
}

impl Default for MeshSmooth {
    fn default() -> Self {
        Self::new(true)
    }
}

impl MeshSmooth {
    /// The model, holding x0 beyond its peak or not.
    pub fn new(hold_x0_beyond_peak: bool) -> Self {
        // dx0/dg = 0 between 200 and 400 kPa: bisection on the derivative.
        let (mut lo, mut hi) = (200.0, 400.0);
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if Self::x0_poly(mid).1 > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Self {
            hold_x0_beyond_peak,
            peak_kpa: 0.5 * (lo + hi),
        }
    }

    /// Gauge pressure of the x0 quartic's peak, kPa (above it x0 is held when
    /// `hold_x0_beyond_peak`).
    pub fn peak_kpa(&self) -> f64 {
        self.peak_kpa
    }

    /// The quartic and its derivative, cm and cm/kPa.
    fn x0_poly(g: f64) -> (f64, f64) {
        let v = X0[0] + g * (X0[1] + g * (X0[2] + g * (X0[3] + g * X0[4])));
        let d = X0[1] + g * (2.0 * X0[2] + g * (3.0 * X0[3] + g * 4.0 * X0[4]));
        (v, d)
    }

    /// Free contraction x0 and dx0/dg at gauge pressure `g` kPa, in cm and cm/kPa.
    pub fn max_contraction_cm(&self, g: f64) -> (f64, f64) {
        if self.hold_x0_beyond_peak && g > self.peak_kpa {
            (Self::x0_poly(self.peak_kpa).0, 0.0)
        } else {
            Self::x0_poly(g)
        }
    }

    /// Force (N) and partials in the model's own units: per kPa and per cm.
    pub fn eval_kpa_cm(&self, g: f64, x: f64) -> (f64, f64, f64) {
        if g <= 0.0 {
            return (0.0, 0.0, 0.0);
        }
        let (f0, k) = (F0 * g, K * g);
        if x < 0.0 {
            return (f0 - k * x, F0 - K * x, -k);
        }
        let (x0, dx0) = self.max_contraction_cm(g);
        if x >= x0 || x0 <= 0.0 {
            return (0.0, 0.0, 0.0);
        }
        // F = (x − x0)² (αx + β), β = f0/x0², α = (2f0/x0 − k)/x0²: the cubic with F(x0) = F′(x0) = 0.
        let beta = f0 / (x0 * x0);
        let alpha = (2.0 * f0 / x0 - k) / (x0 * x0);
        let e = x - x0;
        let lin = alpha * x + beta;
        let force = e * e * lin;
        let dfdx = 2.0 * e * lin + e * e * alpha;
        // ∂/∂g through f0, k (∝ g) and x0(g).
        let dbeta = F0 / (x0 * x0) - 2.0 * f0 * dx0 / (x0 * x0 * x0);
        let dalpha = (2.0 * F0 / x0 - 2.0 * f0 * dx0 / (x0 * x0) - K) / (x0 * x0) - 2.0 * alpha * dx0 / x0;
        let dfdg = -2.0 * e * dx0 * lin + e * e * (dalpha * x + dbeta);
        (force, dfdg, dfdx)
    }
}

impl ForceModel for MeshSmooth {
    /// Smooth mesh-muscle force; reference implementation values (shared/reference/mesh-muscle.md).
    #[inline]
    fn eval(&self, p_gauge: f64, c: f64) -> ForceEval {
        let (f, dg, dx) = self.eval_kpa_cm(p_gauge * 1e-3, c * 1e2);
        ForceEval {
            force: f,
            d_pressure: dg * 1e-3,
            d_contraction: dx * 1e2,
        }
    }

    /// x0(g) in m, and dx0/dp in m/Pa.
    #[inline]
    fn free_contraction(&self, p_gauge: f64) -> Option<(f64, f64)> {
        if p_gauge <= 0.0 {
            return Some((0.0, 0.0));
        }
        let (x0, dx0) = self.max_contraction_cm(p_gauge * 1e-3);
        Some((x0.max(0.0) * 1e-2, if x0 > 0.0 { dx0 * 1e-5 } else { 0.0 }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::muscle::force::checks::partials_match_fd;
    use approx::assert_relative_eq;

    #[test]
    fn matches_the_reference_cubic() {
        // The printed form: c2 = (2k x0 − 3f0)/x0², c3 = (2f0 − k x0)/x0³.
        let m = MeshSmooth::new(false);
        for g in [50.0, 150.0, 250.0, 345.0, 448.0] {
            let (x0, _) = m.max_contraction_cm(g);
            let (f0, k) = (F0 * g, K * g);
            let c2 = (2.0 * k * x0 - 3.0 * f0) / (x0 * x0);
            let c3 = (2.0 * f0 - k * x0) / (x0 * x0 * x0);
            for i in 0..10 {
                let x = x0 * i as f64 / 10.0;
                let expect = f0 - k * x + c2 * x * x + c3 * x * x * x;
                assert_relative_eq!(m.eval_kpa_cm(g, x).0, expect, epsilon = 1e-9 * f0);
            }
        }
    }

    #[test]
    fn c1_at_zero_and_at_free_contraction() {
        let m = MeshSmooth::default();
        for g in [20.0, 100.0, 300.0, 448.0, 550.0] {
            let h = 1e-7;
            let (a, _, da) = m.eval_kpa_cm(g, -h);
            let (b, _, db) = m.eval_kpa_cm(g, h);
            // Values differ by the slope across 2h; slopes agree (C¹).
            assert!((a - b).abs() <= 2.0 * h * da.abs() * 1.001 + 1e-12);
            assert_relative_eq!(da, db, max_relative = 1e-6);
            let (x0, _) = m.max_contraction_cm(g);
            let (a, _, da) = m.eval_kpa_cm(g, x0 - h);
            let (b, _, db) = m.eval_kpa_cm(g, x0 + h);
            assert!(a.abs() < 1e-9 && b == 0.0 && da.abs() < 1e-4 && db == 0.0);
        }
    }

    #[test]
    fn never_negative_zero_when_slack_and_monotone() {
        let m = MeshSmooth::default();
        for gi in 0..60 {
            let g = -20.0 + 10.0 * gi as f64;
            let mut prev = f64::INFINITY;
            for xi in 0..100 {
                let x = -1.0 + 0.1 * xi as f64;
                let (f, _, _) = m.eval_kpa_cm(g, x);
                assert!(f >= 0.0);
                assert!(f <= prev + 1e-9, "force must not rise with contraction (g {g}, x {x})");
                prev = f;
                if g <= 0.0 || x >= m.max_contraction_cm(g).0 {
                    assert_eq!(f, 0.0);
                }
            }
        }
        // At zero contraction the force is f0 = 1.966409 N/kPa × g.
        assert_relative_eq!(m.eval_kpa_cm(300.0, 0.0).0, 1.966409 * 300.0, max_relative = 1e-12);
    }

    #[test]
    fn x0_is_held_beyond_its_peak() {
        let hold = MeshSmooth::default();
        let raw = MeshSmooth::new(false);
        let peak = hold.peak_kpa;
        assert!(peak > 250.0 && peak < 330.0, "peak at {peak} kPa");
        assert_relative_eq!(
            hold.max_contraction_cm(550.0).0,
            raw.max_contraction_cm(peak).0,
            max_relative = 1e-12
        );
        assert!(
            raw.max_contraction_cm(550.0).0 < 1.0,
            "the raw quartic collapses at 550 kPa"
        );
        assert_eq!(hold.max_contraction_cm(200.0), raw.max_contraction_cm(200.0));
    }

    #[test]
    fn partials_match_finite_differences() {
        let m = MeshSmooth::default();
        for p in [3e4, 1.5e5, 2.9e5, 4.48e5] {
            for c in [-0.004, 0.0035, 0.01, 0.03, 0.05] {
                if c * 100.0 < m.max_contraction_cm(p * 1e-3).0 - 0.01 {
                    partials_match_fd(&m, p, c);
                }
            }
        }
    }
}
