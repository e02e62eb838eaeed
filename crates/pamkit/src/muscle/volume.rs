//! Muscle air volume as a function of contraction (thesis Eq. 4.15, Table 4.1; Eq. 4.3).

use super::mckibben::McKibben;

/// A volume model (nominal length, without the supply tube's dead volume).
#[derive(Debug, Clone, PartialEq)]
pub enum MuscleVolume {
    /// Polynomial `V = Σ βₖ cᵏ` (SI coefficients, m³/mᵏ) valid on [0, `valid_to`]: held at
    /// V(valid_to) beyond (the fit's fictitious growth past maximum volume made the
    /// thesis' simulated pressures fall after valve closure, §5.2), and continued with
    /// the slope at 0 for a stretched muscle (c < 0), floored at 10 % of V(0).
    Polynomial {
        /// Coefficients βₖ, SI.
        coeffs: Vec<f64>,
        /// Last measured contraction, m.
        valid_to: f64,
    },
    /// Ideal cylinder, thesis Eq. 4.3.
    McKibben(McKibben),
}

impl MuscleVolume {
    /// A polynomial from coefficients in cm³ per cmᵏ (the thesis' units), converted to SI once.
    pub fn polynomial_cm(coeffs_cm: &[f64], valid_to: f64) -> Self {
        MuscleVolume::Polynomial {
            coeffs: coeffs_cm
                .iter()
                .enumerate()
                .map(|(k, b)| b * 1e-6 * 100f64.powi(k as i32))
                .collect(),
            valid_to,
        }
    }

    /// The mesh muscle of thesis Table 4.1: 42.43 + 31.41c − 3.25c² + 0.13c³ cm³, valid to 7 cm.
    pub fn mesh_table_4_1() -> Self {
        Self::polynomial_cm(&[42.43, 31.41, -3.25, 0.13], 0.07)
    }

    /// Volume (m³) and dV/dc (m³/m) at contraction `c` (m).
    #[inline]
    pub fn volume(&self, c: f64) -> (f64, f64) {
        match self {
            MuscleVolume::Polynomial { coeffs, valid_to } => {
                let eval = |x: f64| {
                    let (mut v, mut d) = (0.0, 0.0);
                    for &b in coeffs.iter().rev() {
                        d = d * x + v;
                        v = v * x + b;
                    }
                    (v, d)
                };
                if c > *valid_to {
                    (eval(*valid_to).0, 0.0)
                } else if c < 0.0 {
                    let (v0, d0) = eval(0.0);
                    let v = v0 + d0 * c;
                    if v > 0.1 * v0 { (v, d0) } else { (0.1 * v0, 0.0) }
                } else {
                    eval(c)
                }
            }
            MuscleVolume::McKibben(m) => m.volume(c),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn table_4_1_values_and_hold() {
        let v = MuscleVolume::mesh_table_4_1();
        for c_cm in [0.0f64, 1.0, 2.5, 4.0, 5.5, 7.0] {
            let expect = 42.43 + 31.41 * c_cm - 3.25 * c_cm.powi(2) + 0.13 * c_cm.powi(3);
            let (vol, dv) = v.volume(c_cm * 1e-2);
            assert_relative_eq!(vol, expect * 1e-6, max_relative = 1e-12);
            let d_expect = (31.41 - 6.5 * c_cm + 0.39 * c_cm * c_cm) * 1e-4; // m³/m
            assert_relative_eq!(dv, d_expect, max_relative = 1e-12);
        }
        // Beyond the last measured point the volume stays at its maximum.
        let vmax = v.volume(0.07).0;
        for c in [0.0701, 0.08, 0.2] {
            assert_eq!(v.volume(c), (vmax, 0.0));
        }
        // Monotone on the valid range; continuous at the ends.
        let mut prev = 0.0;
        for i in 0..=700 {
            let (vol, _) = v.volume(i as f64 * 1e-4);
            assert!(vol >= prev);
            prev = vol;
        }
        assert_relative_eq!(v.volume(-1e-9).0, v.volume(0.0).0, epsilon = 1e-11);
        assert_relative_eq!(v.volume(-1e-9).1, v.volume(0.0).1, max_relative = 1e-12);
    }
}
