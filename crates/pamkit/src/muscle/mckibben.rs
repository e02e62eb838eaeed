//! The ideal McKibben muscle from virtual work (thesis Eqs. 4.3, 4.16): a cylinder wound
//! by threads of length b making n turns. With L the muscle length,
//! `V = (b²L − L³)/(4πn²)` and `F = −p dV/dL = p(3L² − b²)/(4πn²)`.

use super::force::{ForceEval, ForceModel};
use std::f64::consts::PI;

/// Ideal McKibben geometry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct McKibben {
    /// Thread length b, m.
    pub thread_length: f64,
    /// Number of thread turns n.
    pub turns: f64,
    /// Nominal (rest) length L0, m; contraction c = L0 − L.
    pub rest_length: f64,
}

impl McKibben {
    /// Volume (m³) and dV/dc at contraction `c` (thesis Eq. 4.3).
    #[inline]
    pub fn volume(&self, c: f64) -> (f64, f64) {
        let (b, n) = (self.thread_length, self.turns);
        let l = self.rest_length - c;
        let k = 4.0 * PI * n * n;
        ((b * b * l - l * l * l) / k, -(b * b - 3.0 * l * l) / k)
    }

    /// Contraction at which the force vanishes, L = b/√3, m.
    pub fn max_contraction(&self) -> f64 {
        self.rest_length - self.thread_length / 3f64.sqrt()
    }
}

impl ForceModel for McKibben {
    /// Ideal McKibben force, thesis Eq. 4.16 (zero when slack or unpressurized).
    #[inline]
    fn eval(&self, p_gauge: f64, c: f64) -> ForceEval {
        let (b, n) = (self.thread_length, self.turns);
        let l = self.rest_length - c;
        let k = 4.0 * PI * n * n;
        let shape = (3.0 * l * l - b * b) / k;
        if p_gauge <= 0.0 || shape <= 0.0 {
            return ForceEval::default();
        }
        ForceEval {
            force: p_gauge * shape,
            d_pressure: shape,
            d_contraction: -p_gauge * 6.0 * l / k,
        }
    }

    /// L = b/√3 whatever the pressure (zero force when unpressurized: slack at rest).
    fn free_contraction(&self, p_gauge: f64) -> Option<(f64, f64)> {
        Some((
            if p_gauge > 0.0 {
                self.max_contraction().max(0.0)
            } else {
                0.0
            },
            0.0,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::muscle::force::checks::partials_match_fd;
    use approx::assert_relative_eq;

    fn muscle() -> McKibben {
        McKibben {
            thread_length: 0.25,
            turns: 3.0,
            rest_length: 0.21,
        }
    }

    #[test]
    fn virtual_work_identity() {
        // F = −p dV/dL: with L = L0 − c, dV/dL = −dV/dc, so F = p dV/dc.
        let m = muscle();
        let p = 3e5;
        for i in 0..20 {
            let c = i as f64 * 0.003;
            let h = 1e-7;
            let dv_dc = (m.volume(c + h).0 - m.volume(c - h).0) / (2.0 * h);
            let f = m.eval(p, c).force;
            if c < m.max_contraction() {
                assert_relative_eq!(f, p * dv_dc, max_relative = 1e-6);
                assert_relative_eq!(m.volume(c).1, dv_dc, max_relative = 1e-6);
            } else {
                assert_eq!(f, 0.0);
            }
        }
    }

    #[test]
    fn force_partials() {
        partials_match_fd(&muscle(), 2e5, 0.02);
        assert_eq!(muscle().eval(-1.0, 0.0).force, 0.0);
    }
}
