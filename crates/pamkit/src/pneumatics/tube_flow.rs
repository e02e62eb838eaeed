//! Isothermal compressible flow through the valve-to-muscle tube: Darcy–Weisbach with
//! the Haaland friction factor at constant viscosity and uniform mass flow (thesis
//! Eqs. 4.5–4.14).
//!
//! Eq. 4.14, `ṁ² = A²D (p_up² − p_down²) / (f_D L R_s T)`, is implicit in ṁ through
//! the Reynolds number `Re = 4ṁ/(π D μ)` (Eq. 4.12). Haaland's formula holds for
//! turbulent flow only (as Re → 0 it sends f_D → 0 and ṁ → ∞), so below Re = 2300 the
//! laminar factor 64/Re is used and the two are blended smoothly up to Re = 4000.
//! Laminar flow makes ṁ linear in p_up² − p_down², so the solution passes smoothly and
//! antisymmetrically through Δp = 0.

use super::gas::Gas;
use std::f64::consts::{LN_10, PI};

/// Reynolds number below which flow is laminar (f_D = 64/Re).
pub const LAMINAR_RE: f64 = 2300.0;
/// Reynolds number above which flow is turbulent (Haaland, Eq. 4.7).
pub const TURBULENT_RE: f64 = 4000.0;

/// A round tube.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tube {
    /// Length L, m.
    pub length: f64,
    /// Inner diameter D, m.
    pub diameter: f64,
    /// Wall roughness ε, m.
    pub roughness: f64,
}

impl Tube {
    /// Cross-section area A = πD²/4, m².
    #[inline]
    pub fn area(&self) -> f64 {
        PI * self.diameter * self.diameter / 4.0
    }

    /// Internal volume, m³ (dead volume between valve and muscle).
    #[inline]
    pub fn volume(&self) -> f64 {
        self.area() * self.length
    }
}

/// The solved flow and its sensitivities.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TubeFlow {
    /// Mass flow from the upstream to the downstream end, kg/s (negative when reversed).
    pub mass_flow: f64,
    /// Reynolds number |Re| of the flow.
    pub reynolds: f64,
    /// Darcy friction factor used.
    pub friction_factor: f64,
    /// ∂ṁ/∂p_up, kg/(s·Pa).
    pub d_mass_flow_d_up: f64,
    /// ∂ṁ/∂p_down, kg/(s·Pa).
    pub d_mass_flow_d_down: f64,
}

/// Haaland friction factor of thesis Eq. 4.7 and its derivative with respect to Re.
#[inline]
pub fn haaland_friction(re: f64, relative_roughness: f64) -> (f64, f64) {
    haaland_with_roughness_term(re, roughness_term(relative_roughness))
}

/// The roughness term (ε/3.7D)^1.11 of Eq. 4.7, constant for a tube.
#[inline]
fn roughness_term(relative_roughness: f64) -> f64 {
    (relative_roughness / 3.7).powf(1.11)
}

#[inline]
fn haaland_with_roughness_term(re: f64, rough: f64) -> (f64, f64) {
    let x = 6.9 / re + rough;
    let l = x.log10();
    let f = 1.0 / (1.8 * 1.8 * l * l);
    // df/dRe = −2/(1.8² l³) · dl/dRe, dl/dRe = (−6.9/Re²)/(x ln 10)
    let dl = -6.9 / (re * re) / (x * LN_10);
    (f, -2.0 / (1.8 * 1.8 * l * l * l) * dl)
}

/// Darcy friction factor over all Reynolds numbers (laminar, blended, Haaland) and df/dRe.
#[inline]
pub fn friction_factor(re: f64, relative_roughness: f64) -> (f64, f64) {
    blended_friction(re, roughness_term(relative_roughness))
}

#[inline]
fn blended_friction(re: f64, rough: f64) -> (f64, f64) {
    if re <= LAMINAR_RE {
        return (64.0 / re, -64.0 / (re * re));
    }
    let (fh, dfh) = haaland_with_roughness_term(re, rough);
    if re >= TURBULENT_RE {
        return (fh, dfh);
    }
    let s = (re - LAMINAR_RE) / (TURBULENT_RE - LAMINAR_RE);
    let w = s * s * (3.0 - 2.0 * s);
    let dw = 6.0 * s * (1.0 - s) / (TURBULENT_RE - LAMINAR_RE);
    let (fl, dfl) = (64.0 / re, -64.0 / (re * re));
    (fl + w * (fh - fl), dfl + w * (dfh - dfl) + dw * (fh - fl))
}

/// Solve Eq. 4.14 for the mass flow between absolute pressures `p_up` and `p_down`.
///
/// `warm_re` (a previous |Re|, or 0) starts the Newton iteration; it converges in a few
/// steps from anywhere because `ln(Re² f(Re))` is nearly linear in `ln Re`.
pub fn tube_mass_flow(tube: &Tube, gas: &Gas, p_up: f64, p_down: f64, warm_re: f64) -> TubeFlow {
    let dp2 = p_up * p_up - p_down * p_down;
    let sign = if dp2 < 0.0 { -1.0 } else { 1.0 };
    // ṁ = c·Re with c = πDμ/4; Re² f(Re) = K with K = A²D|Δp²|/(L R T c²).
    let c = PI * tube.diameter * gas.viscosity / 4.0;
    let big_c = tube.area().powi(2) * tube.diameter / (tube.length * gas.rt() * c * c);
    let k = big_c * dp2.abs();
    let rough = roughness_term(tube.roughness / tube.diameter);
    // Laminar closed form when it stays laminar: 64 Re = K.
    let (re, f, dk_dre) = if k <= 64.0 * LAMINAR_RE {
        let re = k / 64.0;
        (re, 64.0 / re.max(f64::MIN_POSITIVE), 64.0)
    } else {
        // Warm start: plain Newton on Re² f(Re) = K, which converges in two or three steps
        // from a nearby Re; it falls back to the log form when a step jumps far.
        let mut warm = None;
        if warm_re > LAMINAR_RE {
            let mut re = warm_re;
            for _ in 0..8 {
                let (f, df) = blended_friction(re, rough);
                let step = (re * re * f - k) / (2.0 * re * f + re * re * df);
                let next = re - step;
                if !(next > 0.5 * re && next < 2.0 * re) {
                    break;
                }
                re = next;
                if step.abs() < 1e-10 * re {
                    warm = Some(re);
                    break;
                }
            }
        }
        let mut u = warm.map_or_else(|| (k / 0.03).sqrt().ln(), f64::ln);
        if warm.is_none() {
            let ln_k = k.ln();
            for _ in 0..30 {
                let re = u.exp();
                let (f, df) = blended_friction(re, rough);
                let g = (re * re * f).ln() - ln_k;
                let dg = 2.0 + re * df / f;
                let step = g / dg;
                u -= step;
                // Newton converges quadratically: after a step below 1e-8 the error is ~1e-16.
                if step.abs() < 1e-8 {
                    break;
                }
            }
        }
        let re = warm.unwrap_or_else(|| u.exp()).max(LAMINAR_RE);
        let (f, df) = blended_friction(re, rough);
        (re, f, 2.0 * re * f + re * re * df)
    };
    // dṁ/dp = c · dRe/dK · dK/dp; the sign of Δp² cancels in the derivatives.
    let dre_dk = 1.0 / dk_dre;
    TubeFlow {
        mass_flow: sign * c * re,
        reynolds: re,
        friction_factor: f,
        d_mass_flow_d_up: c * dre_dk * big_c * 2.0 * p_up,
        d_mass_flow_d_down: -c * dre_dk * big_c * 2.0 * p_down,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn robot_tube() -> Tube {
        Tube {
            length: 74.0 * 0.0254,
            diameter: 0.1575 * 0.0254,
            roughness: 1e-5,
        }
    }

    const ATM: f64 = 101_325.0;

    #[test]
    fn zero_flow_at_equal_pressures_and_antisymmetric() {
        let (t, g) = (robot_tube(), Gas::default());
        let z = tube_mass_flow(&t, &g, 3e5, 3e5, 0.0);
        assert_eq!(z.mass_flow, 0.0);
        assert!(z.d_mass_flow_d_up.is_finite() && z.d_mass_flow_d_up > 0.0);
        for (a, b) in [(5.5e5, ATM), (2e5, 1.9e5), (3e5, 3e5 - 1.0), (1.2e5, 1.0e5)] {
            let f = tube_mass_flow(&t, &g, a, b, 0.0);
            let r = tube_mass_flow(&t, &g, b, a, 0.0);
            assert!(f.mass_flow > 0.0);
            assert_relative_eq!(f.mass_flow, -r.mass_flow, max_relative = 1e-12);
        }
    }

    #[test]
    fn monotone_in_pressure_difference_through_zero() {
        let (t, g) = (robot_tube(), Gas::default());
        let mut prev = -f64::INFINITY;
        for i in 0..2000 {
            let p_up = 0.5e5 + 300.0 * i as f64;
            let f = tube_mass_flow(&t, &g, p_up, 2e5, 0.0).mass_flow;
            assert!(f > prev, "ṁ must increase with p_up (at {p_up} Pa)");
            prev = f;
        }
    }

    #[test]
    fn satisfies_eq_4_14_when_turbulent() {
        let (t, g) = (robot_tube(), Gas::default());
        for (pu, pd) in [(549_484.0, ATM), (549_484.0, 4e5), (4e5, 3.9e5), (ATM, 549_484.0)] {
            let s = tube_mass_flow(&t, &g, pu, pd, 0.0);
            assert!(
                s.reynolds > TURBULENT_RE,
                "case should be turbulent: Re = {}",
                s.reynolds
            );
            let a = t.area();
            let rhs = a * a * t.diameter * (pu * pu - pd * pd) / (s.friction_factor * t.length * g.rt());
            assert_relative_eq!(s.mass_flow * s.mass_flow.abs(), rhs, max_relative = 1e-10);
            // Eq. 4.12: f_D from ṁ with constant viscosity.
            let re = 4.0 * s.mass_flow.abs() / (PI * t.diameter * g.viscosity);
            let (f, _) = haaland_friction(re, t.roughness / t.diameter);
            assert_relative_eq!(s.friction_factor, f, max_relative = 1e-10);
        }
    }

    #[test]
    fn laminar_flow_is_isothermal_poiseuille() {
        // With f = 64/Re, Eq. 4.14 solves in closed form: ṁ = π D⁴ Δ(p²) / (256 μ L R T).
        let (t, g) = (robot_tube(), Gas::default());
        let (pu, pd) = (1.0e5 + 50.0, 1.0e5);
        let s = tube_mass_flow(&t, &g, pu, pd, 0.0);
        assert!(s.reynolds < LAMINAR_RE);
        let expect = PI * t.diameter.powi(4) * (pu * pu - pd * pd) / (256.0 * g.viscosity * t.length * g.rt());
        assert_relative_eq!(s.mass_flow, expect, max_relative = 1e-12);
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let (t, g) = (robot_tube(), Gas::default());
        for (pu, pd) in [
            (549_484.0, ATM),
            (1.0e5 + 30.0, 1.0e5),
            (2.0e5, 1.995e5),
            (2.0e5, 2.0e5),
            (ATM, 4e5),
        ] {
            let s = tube_mass_flow(&t, &g, pu, pd, 0.0);
            let h = 1e-3 * (1.0 + (pu - pd).abs() * 1e-3);
            let du = (tube_mass_flow(&t, &g, pu + h, pd, 0.0).mass_flow
                - tube_mass_flow(&t, &g, pu - h, pd, 0.0).mass_flow)
                / (2.0 * h);
            let dd = (tube_mass_flow(&t, &g, pu, pd + h, 0.0).mass_flow
                - tube_mass_flow(&t, &g, pu, pd - h, 0.0).mass_flow)
                / (2.0 * h);
            assert_relative_eq!(s.d_mass_flow_d_up, du, max_relative = 1e-5);
            assert_relative_eq!(s.d_mass_flow_d_down, dd, max_relative = 1e-5);
        }
    }

    #[test]
    fn friction_factor_is_continuous_across_regimes() {
        for rel in [0.0, 2.5e-3, 0.05] {
            for re in [LAMINAR_RE, TURBULENT_RE] {
                let (a, _) = friction_factor(re * (1.0 - 1e-12), rel);
                let (b, _) = friction_factor(re * (1.0 + 1e-12), rel);
                assert_relative_eq!(a, b, max_relative = 1e-9);
            }
        }
    }

    #[test]
    fn haaland_is_within_two_percent_of_colebrook() {
        for rel in [0.0, 1e-6, 1e-4, 1e-3, 1e-2, 0.05] {
            for e in 0..=40 {
                let re = 4000.0 * 10f64.powf(e as f64 * 0.1); // 4e3 … 4e7
                // Colebrook–White: 1/√f = −2 log10(ε/(3.7D) + 2.51/(Re √f)), by fixed point.
                let mut x = 8.0; // 1/√f
                for _ in 0..100 {
                    x = -2.0 * (rel / 3.7 + 2.51 * x / re).log10();
                }
                let colebrook = 1.0 / (x * x);
                let (h, _) = haaland_friction(re, rel);
                assert!(
                    (h / colebrook - 1.0).abs() < 0.02,
                    "Re {re}, ε/D {rel}: Haaland {h}, Colebrook {colebrook}"
                );
            }
        }
    }

    #[test]
    fn warm_start_gives_the_same_answer() {
        let (t, g) = (robot_tube(), Gas::default());
        let cold = tube_mass_flow(&t, &g, 5e5, 2e5, 0.0);
        for warm in [1.0, 3000.0, cold.reynolds * 0.5, cold.reynolds * 3.0, 1e8] {
            let w = tube_mass_flow(&t, &g, 5e5, 2e5, warm);
            assert_relative_eq!(w.mass_flow, cold.mass_flow, max_relative = 1e-12);
        }
    }
}
