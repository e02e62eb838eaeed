//! Open-loop pressure set-points by inverting a blocked-force fit: the gauge pressure that
//! makes a muscle pull `tension` at `contraction` (thesis §3.2: the arm's static points and
//! elliptical trajectories were run from 7.5 N length–pressure curves).

use super::polynomial::Polynomial2;

/// Why no set-point exists.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SetpointError {
    /// Even the highest allowed pressure pulls less than the tension asked for.
    #[error(
        "{tension:.3} N at {contraction_mm:.2} mm contraction is out of reach: the fit gives at most {max_force:.3} N at {p_max_kpa:.1} kPa gauge"
    )]
    Unreachable {
        /// Tension asked for, N.
        tension: f64,
        /// Contraction, mm.
        contraction_mm: f64,
        /// Force at the highest pressure, N.
        max_force: f64,
        /// Highest pressure, kPa gauge.
        p_max_kpa: f64,
    },
    /// Zero gauge pressure already pulls more than asked: the muscle is stretched too far.
    #[error(
        "{tension:.3} N at {contraction_mm:.2} mm contraction needs less than 0 kPa gauge: the fit already gives {force_at_zero:.3} N unpressurized"
    )]
    BelowAtmosphere {
        /// Tension asked for, N.
        tension: f64,
        /// Contraction, mm.
        contraction_mm: f64,
        /// Force at zero gauge pressure, N.
        force_at_zero: f64,
    },
    /// A non-finite or negative input.
    #[error("{what} = {value}: expected a finite, non-negative value")]
    BadInput {
        /// Which input.
        what: &'static str,
        /// The value.
        value: f64,
    },
}

/// Scan steps before bisection; a polynomial fit need not be monotone, so the lowest crossing
/// is bracketed first.
const SCAN_STEPS: usize = 200;

/// The lowest gauge pressure in [0, `p_max`] (Pa) at which `force` — x = contraction (m),
/// y = gauge pressure (Pa), value N — equals `tension` (N) at `contraction` (m).
pub fn pressure_for_tension(
    force: &Polynomial2,
    contraction: f64,
    tension: f64,
    p_max: f64,
) -> Result<f64, SetpointError> {
    for (what, value) in [
        ("contraction", contraction),
        ("tension", tension),
        ("maximum pressure", p_max),
    ] {
        if !value.is_finite() || value < 0.0 {
            return Err(SetpointError::BadInput { what, value });
        }
    }
    let g = |p: f64| force.eval(contraction, p) - tension;
    let f0 = g(0.0);
    if f0 > 0.0 {
        return Err(SetpointError::BelowAtmosphere {
            tension,
            contraction_mm: contraction * 1e3,
            force_at_zero: f0 + tension,
        });
    }
    if f0 == 0.0 {
        return Ok(0.0);
    }
    let mut lo = 0.0;
    for k in 1..=SCAN_STEPS {
        let hi = p_max * k as f64 / SCAN_STEPS as f64;
        if g(hi) >= 0.0 {
            let (mut a, mut b) = (lo, hi);
            for _ in 0..200 {
                let m = 0.5 * (a + b);
                if g(m) >= 0.0 {
                    b = m
                } else {
                    a = m
                }
                if b - a <= 1e-12 * p_max.max(1.0) {
                    break;
                }
            }
            return Ok(0.5 * (a + b));
        }
        lo = hi;
    }
    Err(SetpointError::Unreachable {
        tension,
        contraction_mm: contraction * 1e3,
        max_force: g(p_max) + tension,
        p_max_kpa: p_max * 1e-3,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// F = 120·p/55 kPa − 3000·c: closed-form inverse p = 55 kPa·(T + 3000c)/120.
    fn linear() -> Polynomial2 {
        Polynomial2 {
            terms: vec![(0, 1, 120.0 / 55e3), (1, 0, -3000.0)],
        }
    }

    #[test]
    fn inverts_a_linear_law_exactly() {
        let p = pressure_for_tension(&linear(), 0.0175, 7.5, 100e3).unwrap();
        assert_relative_eq!(p, 55e3 * (7.5 + 3000.0 * 0.0175) / 120.0, max_relative = 1e-10);
        assert_relative_eq!(linear().eval(0.0175, p), 7.5, max_relative = 1e-9);
    }

    #[test]
    fn the_lowest_crossing_is_taken_on_a_non_monotone_fit() {
        // F = (p/1e4)·(3 − p/1e4)·... rises then falls: crossing F = 1 at p = 1e4·(3 − √5)/2.
        let f = Polynomial2 {
            terms: vec![(0, 1, 3e-4), (0, 2, -1e-8)],
        };
        let p = pressure_for_tension(&f, 0.0, 1.0, 4e4).unwrap();
        assert_relative_eq!(p, 1e4 * (3.0 - 5f64.sqrt()) / 2.0, max_relative = 1e-9);
    }

    #[test]
    fn unreachable_and_negative_setpoints_are_explained() {
        let e = pressure_for_tension(&linear(), 0.0, 200.0, 55e3).unwrap_err();
        assert!(
            matches!(e, SetpointError::Unreachable { .. }) && e.to_string().contains("at most 120.000 N"),
            "{e}"
        );
        let f = Polynomial2 {
            terms: vec![(0, 0, 10.0), (0, 1, 1e-3)],
        };
        let e = pressure_for_tension(&f, 0.0, 5.0, 55e3).unwrap_err();
        assert!(matches!(e, SetpointError::BelowAtmosphere { .. }), "{e}");
        assert!(matches!(
            pressure_for_tension(&f, f64::NAN, 5.0, 55e3),
            Err(SetpointError::BadInput { .. })
        ));
    }
}
