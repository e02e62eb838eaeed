//! Polynomial force surfaces F(c, p): the thesis' Eq. 4.17, the reference 10-term cubic,
//! and any degrees a calibration fit produces. Coefficients are stored in SI.

use super::force::{ForceEval, ForceModel};

/// One term `coef · cⁱ · pʲ` (c in m, p gauge in Pa, F in N).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceTerm {
    /// Power of contraction.
    pub c_power: u32,
    /// Power of gauge pressure.
    pub p_power: u32,
    /// Coefficient in N/(mⁱ·Paʲ).
    pub coef: f64,
}

/// A polynomial surface, clipped at zero force, with a linear stretch branch for c < 0:
/// `F(c < 0, p) = F(0, p) + stretch_stiffness·(−c)` (as the reference implementation).
#[derive(Debug, Clone, PartialEq)]
pub struct PolySurface {
    /// The terms, SI.
    pub terms: Vec<SurfaceTerm>,
    /// Stiffness of a stretched muscle, N/m (reference: 200 N/cm).
    pub stretch_stiffness: f64,
}

/// Default stretch stiffness of the reference implementation, N/m (200 N/cm).
pub const REFERENCE_STRETCH_STIFFNESS: f64 = 2.0e4;

impl PolySurface {
    /// From coefficients in the thesis' units — contraction in cm, gauge pressure in kPa —
    /// as (c power, p power, coefficient) triples; converted to SI once here.
    pub fn from_cm_kpa(terms: &[(u32, u32, f64)], stretch_stiffness: f64) -> Self {
        Self {
            terms: terms
                .iter()
                .map(|&(i, j, coef)| SurfaceTerm {
                    c_power: i,
                    p_power: j,
                    coef: coef * 100f64.powi(i as i32) * 1e-3f64.powi(j as i32),
                })
                .collect(),
            stretch_stiffness,
        }
    }

    /// Thesis Eq. 4.17: β00 + β10 c + β01 p + β20 c² + β11 c p + β30 c³ + β21 c² p (cm, kPa).
    pub fn eq_4_17(beta: [f64; 7]) -> Self {
        let powers = [(0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (3, 0), (2, 1)];
        let terms: Vec<(u32, u32, f64)> = powers.iter().zip(beta).map(|(&(i, j), b)| (i, j, b)).collect();
        Self::from_cm_kpa(&terms, REFERENCE_STRETCH_STIFFNESS)
    }

    /// The reference implementation's 10-term full cubic fit (shared/reference/mesh-muscle.md).
    pub fn mesh_reference_cubic() -> Self {
        Self::from_cm_kpa(
            &[
                (0, 0, -17.39),
                (1, 0, 1.11),
                (0, 1, 2.22),
                (2, 0, -0.9486),
                (1, 1, -0.4481),
                (0, 2, -0.0003159),
                (3, 0, 0.1745),
                (2, 1, 0.01601),
                (1, 2, 0.0001081),
                (0, 3, -7.703e-07),
            ],
            REFERENCE_STRETCH_STIFFNESS,
        )
    }

    /// The raw polynomial and its partials (no clipping).
    #[inline]
    pub fn raw(&self, p: f64, c: f64) -> (f64, f64, f64) {
        let (mut f, mut dp, mut dc) = (0.0, 0.0, 0.0);
        for t in &self.terms {
            let ci = c.powi(t.c_power as i32);
            let pj = p.powi(t.p_power as i32);
            f += t.coef * ci * pj;
            if t.p_power > 0 {
                dp += t.coef * ci * t.p_power as f64 * p.powi(t.p_power as i32 - 1);
            }
            if t.c_power > 0 {
                dc += t.coef * t.c_power as f64 * c.powi(t.c_power as i32 - 1) * pj;
            }
        }
        (f, dp, dc)
    }
}

impl ForceModel for PolySurface {
    /// Polynomial surface (thesis Eq. 4.17 form), clipped at zero, linear when stretched.
    #[inline]
    fn eval(&self, p_gauge: f64, c: f64) -> ForceEval {
        let (cc, stretch) = if c < 0.0 { (0.0, -c) } else { (c, 0.0) };
        let (f, dp, dc) = self.raw(p_gauge, cc);
        let (f, dp, dc) = if f > 0.0 {
            (f, dp, if stretch > 0.0 { 0.0 } else { dc })
        } else {
            (0.0, 0.0, 0.0)
        };
        if stretch > 0.0 {
            ForceEval {
                force: f + self.stretch_stiffness * stretch,
                d_pressure: dp,
                d_contraction: -self.stretch_stiffness,
            }
        } else {
            ForceEval {
                force: f,
                d_pressure: dp,
                d_contraction: dc,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::muscle::force::checks::partials_match_fd;
    use approx::assert_relative_eq;

    #[test]
    fn unit_conversion_is_exact() {
        let s = PolySurface::mesh_reference_cubic();
        // At x = 3 cm, y = 200 kPa by hand from the printed table.
        let (x, y) = (3.0, 200.0);
        let t = [
            -17.39, 1.11, 2.22, -0.9486, -0.4481, -0.0003159, 0.1745, 0.01601, 0.0001081, -7.703e-07,
        ];
        let expect = t[0]
            + t[1] * x
            + t[2] * y
            + t[3] * x * x
            + t[4] * x * y
            + t[5] * y * y
            + t[6] * x * x * x
            + t[7] * x * x * y
            + t[8] * x * y * y
            + t[9] * y * y * y;
        assert_relative_eq!(s.eval(2e5, 0.03).force, expect, max_relative = 1e-12);
    }

    #[test]
    fn eq_4_17_has_its_seven_terms() {
        let b = [1.0, -2.0, 3.0, -4.0, 5.0, -6.0, 7.0];
        let s = PolySurface::eq_4_17(b);
        let (c, p) = (2.0, 100.0); // cm, kPa
        let expect = b[0] + b[1] * c + b[2] * p + b[3] * c * c + b[4] * c * p + b[5] * c * c * c + b[6] * c * c * p;
        assert_relative_eq!(s.raw(p * 1e3, c * 1e-2).0, expect, max_relative = 1e-12);
    }

    #[test]
    fn clipped_stretched_and_smooth_where_positive() {
        let s = PolySurface::mesh_reference_cubic();
        for pi in 0..40 {
            for ci in 0..40 {
                let f = s.eval(pi as f64 * 1e4, -0.01 + ci as f64 * 0.0025).force;
                assert!(f >= 0.0);
            }
        }
        let f0 = s.eval(2e5, 0.0).force;
        assert_relative_eq!(s.eval(2e5, -0.001).force, f0 + 20.0, max_relative = 1e-12);
        partials_match_fd(&s, 2e5, 0.02);
        partials_match_fd(&s, 3e5, -0.005);
    }
}
