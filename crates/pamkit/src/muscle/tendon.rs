//! The series tendon between muscle and transmission (thesis Eqs. 5.17, 6.12).
//!
//! The muscle is attached taut at zero contraction and zero stretch. When the joint
//! lengthens the muscle-side path by `u` (transmission displacement), the tendon stretch
//! is `δ = u + c` (thesis Eq. 5.17: r Δθ = Δs − c), and equilibrium of the massless
//! muscle–tendon pair is
//!
//! `F_muscle(p(m, V(c)) − p_atm, c) = k · max(δ, 0)`.
//!
//! The left side never rises with c (less force and, as the volume grows, less pressure)
//! and the right side rises strictly once the tendon is taut, so the root is unique. If
//! the muscle cannot pull at the contraction that makes the tendon taut, it is slack: it
//! sits at its free contraction (where its force first reaches zero), the tendon carries
//! nothing, and the result is continuous into that state.

use super::Muscle;
use crate::pneumatics::Gas;

/// The solved muscle–tendon state and its sensitivities.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TendonBalance {
    /// Muscle contraction c, m.
    pub contraction: f64,
    /// Muscle pressure, Pa absolute.
    pub pressure: f64,
    /// Total air volume (muscle + dead volume), m³.
    pub volume: f64,
    /// Muscle force = tendon force, N.
    pub force: f64,
    /// Tendon stretch δ = u + c, m (≤ 0 when slack).
    pub stretch: f64,
    /// True when the tendon carries the muscle's pull.
    pub taut: bool,
    /// ∂c/∂m (air mass), m/kg.
    pub d_contraction_d_mass: f64,
    /// ∂c/∂u (transmission displacement).
    pub d_contraction_d_displacement: f64,
    /// ∂F/∂m, N/kg.
    pub d_force_d_mass: f64,
    /// ∂F/∂u, N/m.
    pub d_force_d_displacement: f64,
}

/// Residual h(c) = F − k·max(u + c, 0) and ∂h/∂c, with the pressure and volume at c.
#[inline]
fn residual(m: &Muscle, gas: &Gas, k: f64, mass: f64, u: f64, c: f64) -> (f64, f64, f64, f64, f64, f64) {
    let (v, dv) = m.volume(c);
    let p = gas.pressure(mass, v);
    let f = m.force(p - gas.atmosphere, c);
    let dp_dc = -p * dv / v;
    let df_dc = f.d_pressure * dp_dc + f.d_contraction;
    let taut = u + c > 0.0;
    let h = f.force - if taut { k * (u + c) } else { 0.0 };
    let dh = df_dc - if taut { k } else { 0.0 };
    (h, dh, p, v, f.force, f.d_pressure)
}

/// Solve the muscle–tendon balance for air mass `mass` (kg) and transmission
/// displacement `u` (m) with tendon stiffness `k` (N/m). `warm` is a starting guess for
/// c (e.g. the previous step's contraction).
pub fn tendon_balance(muscle: &Muscle, gas: &Gas, k: f64, mass: f64, u: f64, warm: f64) -> TendonBalance {
    let lo = -u;
    let (h_lo, _, p_lo, v_lo, f_lo, _) = residual(muscle, gas, k, mass, u, lo);
    if h_lo <= 0.0 {
        // The muscle cannot pull where the tendon becomes taut.
        if lo <= 0.0 {
            // Stretched (or at rest) with no force: it simply follows the path.
            return slack_state(lo, p_lo, v_lo, f_lo, u);
        }
        // Slack: find the free contraction c_free ∈ [0, lo] where its force reaches zero.
        let (h0, _, p0, v0, _, _) = residual(muscle, gas, k, mass, u, 0.0);
        if h0 <= 0.0 {
            return slack_state(0.0, p0, v0, 0.0, u);
        }
        let b = free_contraction(muscle, gas, k, mass, u, lo, warm);
        let (_, _, p, v, _, _) = residual(muscle, gas, k, mass, u, b);
        return slack_state(b, p, v, 0.0, u);
    }
    // Taut: h(lo) > 0 and h(lo + F(lo)/k) ≤ 0 bracket the unique root.
    let (mut a, mut b) = (lo, lo + f_lo / k);
    let mut c = warm.clamp(a, b);
    let mut last = residual(muscle, gas, k, mass, u, c);
    for _ in 0..60 {
        let (h, dh, ..) = last;
        if h > 0.0 {
            a = c;
        } else {
            b = c;
        }
        let newton = c - h / dh;
        // Converged when the Newton step is below round-off: keep c (its residual is known).
        if dh < 0.0 && (newton - c).abs() <= 1e-13 + 1e-12 * c.abs() {
            break;
        }
        c = if dh < 0.0 && newton > a && newton < b {
            newton
        } else {
            0.5 * (a + b)
        };
        last = residual(muscle, gas, k, mass, u, c);
        if b - a < 1e-14 {
            break;
        }
    }
    let (_, dh, p, v, _, df_dp) = last;
    // Implicit differentiation of h(c; m, u) = 0.
    let dh_dm = df_dp * gas.rt() / v;
    let dc_dm = -dh_dm / dh;
    let dc_du = k / dh;
    let stretch = u + c;
    TendonBalance {
        contraction: c,
        pressure: p,
        volume: v,
        force: k * stretch,
        stretch,
        taut: true,
        d_contraction_d_mass: dc_dm,
        d_contraction_d_displacement: dc_du,
        d_force_d_mass: k * dc_dm,
        d_force_d_displacement: k * (1.0 + dc_du),
    }
}

/// The free contraction in [0, hi] (F > 0 at 0, F ≤ 0 at hi). With a closed-form x0(p) it
/// solves the simple root of φ(c) = c − x0(p(c)) (φ′ ≥ 1) by safeguarded Newton; otherwise
/// it bisects F(c) = 0, whose root may be double (the smooth model leaves zero with zero slope).
fn free_contraction(muscle: &Muscle, gas: &Gas, k: f64, mass: f64, u: f64, hi: f64, warm: f64) -> f64 {
    let (mut a, mut b) = (0.0, hi);
    let closed_form = muscle.free_contraction(0.0).is_some();
    if closed_form {
        let mut c = warm.clamp(a, b);
        for _ in 0..30 {
            let (v, dv) = muscle.volume(c);
            let p = gas.pressure(mass, v);
            let Some((x0, dx0)) = muscle.free_contraction(p - gas.atmosphere) else {
                break;
            };
            let phi = c - x0;
            if phi < 0.0 {
                a = c;
            } else {
                b = c;
            }
            let dphi = 1.0 + dx0 * p * dv / v;
            let newton = c - phi / dphi;
            let next = if newton > a && newton < b {
                newton
            } else {
                0.5 * (a + b)
            };
            if (next - c).abs() < 1e-13 || b - a < 1e-13 {
                return next;
            }
            c = next;
        }
        return 0.5 * (a + b);
    }
    for _ in 0..60 {
        let mid = 0.5 * (a + b);
        if residual(muscle, gas, k, mass, u, mid).4 > 0.0 {
            a = mid;
        } else {
            b = mid;
        }
        if b - a < 1e-12 {
            break;
        }
    }
    b
}

fn slack_state(c: f64, p: f64, v: f64, f: f64, u: f64) -> TendonBalance {
    TendonBalance {
        contraction: c,
        pressure: p,
        volume: v,
        force: f.max(0.0),
        stretch: u + c,
        taut: false,
        ..TendonBalance::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    const K: f64 = 8200.0;

    fn setup() -> (Muscle, Gas) {
        (Muscle::mesh_reference(), Gas::default())
    }

    /// Air mass that gives gauge pressure `g` (Pa) at contraction c.
    fn mass_for(m: &Muscle, gas: &Gas, g: f64, c: f64) -> f64 {
        gas.mass(g + gas.atmosphere, m.volume(c).0)
    }

    #[test]
    fn balance_holds_and_is_unique() {
        let (m, gas) = setup();
        for g in [5e4, 2e5, 4.48e5] {
            let mass = mass_for(&m, &gas, g, 0.02);
            for u in [-0.03, -0.01, 0.0, 0.01, 0.05] {
                let s = tendon_balance(&m, &gas, K, mass, u, 0.0);
                let f = m.force(s.pressure - gas.atmosphere, s.contraction).force;
                if s.taut {
                    assert_relative_eq!(f, K * s.stretch, max_relative = 1e-9, epsilon = 1e-9);
                    assert!(s.stretch > 0.0);
                } else {
                    assert!(f <= 1e-9 && s.force == 0.0);
                }
                assert_relative_eq!(
                    s.pressure,
                    gas.pressure(mass, m.volume(s.contraction).0),
                    max_relative = 1e-12
                );
                // Unique: a dense scan finds one sign change of h on the taut side.
                let mut changes = 0;
                let mut prev = None;
                for i in 0..4000 {
                    let c = -u + 1e-9 + i as f64 * 2.5e-5;
                    let h = residual(&m, &gas, K, mass, u, c).0;
                    if let Some(p) = prev
                        && (p > 0.0) != (h > 0.0)
                    {
                        changes += 1;
                    }
                    prev = Some(h);
                }
                assert!(changes <= 1, "{changes} roots for g {g}, u {u}");
                // Any warm start gives the same answer.
                for warm in [-0.1, 0.0, 0.03, 0.5] {
                    let w = tendon_balance(&m, &gas, K, mass, u, warm);
                    assert_relative_eq!(w.contraction, s.contraction, epsilon = 1e-11);
                }
            }
        }
    }

    #[test]
    fn continuous_through_slack() {
        let (m, gas) = setup();
        let mass = mass_for(&m, &gas, 3e5, 0.0);
        let mut prev: Option<TendonBalance> = None;
        let mut saw = (false, false);
        for i in 0..2000 {
            let u = -0.09 + i as f64 * 5e-5;
            let s = tendon_balance(&m, &gas, K, mass, u, 0.0);
            if s.taut {
                saw.0 = true
            } else {
                saw.1 = true
            }
            if let Some(p) = prev {
                assert!((s.contraction - p.contraction).abs() < 2e-4, "jump in c at u = {u}");
                assert!(
                    (s.force - p.force).abs() < 2.0,
                    "jump in F at u = {u}: {} → {}",
                    p.force,
                    s.force
                );
            }
            prev = Some(s);
        }
        assert!(saw.0 && saw.1, "the sweep must cross from slack to taut");
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let (m, gas) = setup();
        for (g, u) in [(2e5, 0.0), (4.48e5, -0.02), (1e5, 0.01)] {
            let mass = mass_for(&m, &gas, g, 0.01);
            let s = tendon_balance(&m, &gas, K, mass, u, 0.0);
            assert!(s.taut);
            let hm = mass * 1e-6;
            let hu = 1e-7;
            let cp = tendon_balance(&m, &gas, K, mass + hm, u, s.contraction);
            let cm = tendon_balance(&m, &gas, K, mass - hm, u, s.contraction);
            assert_relative_eq!(
                s.d_contraction_d_mass,
                (cp.contraction - cm.contraction) / (2.0 * hm),
                max_relative = 1e-4
            );
            assert_relative_eq!(
                s.d_force_d_mass,
                (cp.force - cm.force) / (2.0 * hm),
                max_relative = 1e-4
            );
            let up = tendon_balance(&m, &gas, K, mass, u + hu, s.contraction);
            let um = tendon_balance(&m, &gas, K, mass, u - hu, s.contraction);
            assert_relative_eq!(
                s.d_contraction_d_displacement,
                (up.contraction - um.contraction) / (2.0 * hu),
                max_relative = 1e-4
            );
            assert_relative_eq!(
                s.d_force_d_displacement,
                (up.force - um.force) / (2.0 * hu),
                max_relative = 1e-4
            );
        }
    }

    #[test]
    fn slack_muscle_sits_at_its_free_contraction() {
        let (m, gas) = setup();
        for g in [5e4, 2e5, 4.48e5] {
            let mass = mass_for(&m, &gas, g, 0.0);
            let s = tendon_balance(&m, &gas, K, mass, -0.12, 0.0);
            assert!(!s.taut && s.force == 0.0);
            // Force is positive just short of the free contraction and zero at it.
            let f = |c: f64| m.force(gas.pressure(mass, m.volume(c).0) - gas.atmosphere, c).force;
            assert!(f(s.contraction - 1e-6) > 0.0, "g {g}: not the first zero of F");
            assert!(f(s.contraction + 1e-9) == 0.0, "g {g}: F not zero past c_free");
        }
    }

    #[test]
    fn stiff_tendon_approaches_the_blocked_muscle() {
        // With a very stiff tendon the muscle barely contracts: F → F_muscle(p, −u).
        let (m, gas) = setup();
        let mass = mass_for(&m, &gas, 3e5, 0.01);
        let s = tendon_balance(&m, &gas, 1e9, mass, -0.01, 0.0);
        assert_relative_eq!(s.contraction, 0.01, epsilon = 1e-6);
        let blocked = m
            .force(gas.pressure(mass, m.volume(0.01).0) - gas.atmosphere, 0.01)
            .force;
        assert_relative_eq!(s.force, blocked, max_relative = 1e-3);
    }
}
