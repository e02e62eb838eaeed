//! The force-model interface shared by every muscle model.

use super::mckibben::McKibben;
use super::mesh_smooth::MeshSmooth;
use super::surface::PolySurface;

/// Muscle force and its partial derivatives.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ForceEval {
    /// Contraction force, N (never negative).
    pub force: f64,
    /// ∂F/∂p (gauge), N/Pa.
    pub d_pressure: f64,
    /// ∂F/∂c, N/m.
    pub d_contraction: f64,
}

/// A force–pressure–contraction model: zero when slack, never negative.
pub trait ForceModel {
    /// Force at gauge pressure `p_gauge` (Pa) and contraction `c` (m), with partials.
    fn eval(&self, p_gauge: f64, c: f64) -> ForceEval;

    /// The free contraction at `p_gauge`: where the force first reaches zero, with its
    /// derivative with respect to pressure (m, m/Pa), when the model knows it in closed form.
    fn free_contraction(&self, _p_gauge: f64) -> Option<(f64, f64)> {
        None
    }
}

/// The available force models (an enum, so hot loops dispatch statically).
#[derive(Debug, Clone, PartialEq)]
pub enum MuscleForce {
    /// Smooth mesh-muscle model of the reference implementation (default).
    MeshSmooth(MeshSmooth),
    /// A polynomial surface in contraction and pressure (thesis Eq. 4.17, or a calibration fit).
    Surface(PolySurface),
    /// Ideal McKibben muscle from virtual work (thesis Eq. 4.16).
    McKibben(McKibben),
}

impl ForceModel for MuscleForce {
    #[inline]
    fn eval(&self, p_gauge: f64, c: f64) -> ForceEval {
        match self {
            MuscleForce::MeshSmooth(m) => m.eval(p_gauge, c),
            MuscleForce::Surface(m) => m.eval(p_gauge, c),
            MuscleForce::McKibben(m) => m.eval(p_gauge, c),
        }
    }

    #[inline]
    fn free_contraction(&self, p_gauge: f64) -> Option<(f64, f64)> {
        match self {
            MuscleForce::MeshSmooth(m) => m.free_contraction(p_gauge),
            MuscleForce::Surface(m) => m.free_contraction(p_gauge),
            MuscleForce::McKibben(m) => m.free_contraction(p_gauge),
        }
    }
}

#[cfg(test)]
pub(crate) mod checks {
    use super::*;

    /// Assert the partials of `m` match central differences at (p, c).
    pub fn partials_match_fd(m: &impl ForceModel, p: f64, c: f64) {
        let e = m.eval(p, c);
        let (hp, hc) = (1e-2, 1e-8);
        let dp = (m.eval(p + hp, c).force - m.eval(p - hp, c).force) / (2.0 * hp);
        let dc = (m.eval(p, c + hc).force - m.eval(p, c - hc).force) / (2.0 * hc);
        assert!(
            (e.d_pressure - dp).abs() <= 1e-6 * dp.abs().max(1e-6),
            "∂F/∂p at p={p}, c={c}: {} vs {dp}",
            e.d_pressure
        );
        assert!(
            (e.d_contraction - dc).abs() <= 1e-5 * dc.abs().max(1.0),
            "∂F/∂c at p={p}, c={c}: {} vs {dc}",
            e.d_contraction
        );
    }
}
