//! Pneumatic artificial muscles (thesis §4.2–4.3, §5.1.4, §6.2.2): volume and
//! force–pressure–contraction models, length scaling, and the series-tendon balance.
//!
//! Contraction `c` (m) is measured from the muscle's nominal (rest) length, positive
//! when shorter; pressures given to force models are **gauge** Pa.

pub mod force;
pub mod mckibben;
pub mod mesh_smooth;
pub mod surface;
pub mod tendon;
pub mod volume;

pub use force::*;
pub use mckibben::*;
pub use mesh_smooth::*;
pub use surface::*;
pub use tendon::*;
pub use volume::*;

/// A muscle: how its force and volume depend on pressure and contraction.
///
/// Length scaling (thesis §6.3.2 studies 1.5×–5× longer muscles): a muscle `s` times the
/// nominal length contracts `s` times as far and holds `s` times the volume at the same
/// *relative* contraction, with the same force: `V_s(c) = s·V(c/s)`, `F_s(p, c) = F(p, c/s)`.
/// The dead volume of the supply tube does not scale.
#[derive(Debug, Clone, PartialEq)]
pub struct Muscle {
    /// Force model (nominal length).
    pub force: MuscleForce,
    /// Volume model (nominal length, without the supply tube).
    pub volume: MuscleVolume,
    /// Dead volume of the valve-to-muscle tube, m³.
    pub dead_volume: f64,
    /// Length scale s relative to the nominal muscle (1 = as measured).
    pub length_scale: f64,
}

impl Muscle {
    /// Total air volume (muscle + dead volume) and dV/dc at contraction `c`, m³ and m³/m.
    #[inline]
    pub fn volume(&self, c: f64) -> (f64, f64) {
        let s = self.length_scale;
        let (v, dv) = self.volume.volume(c / s);
        (s * v + self.dead_volume, dv)
    }

    /// Force and its partials at gauge pressure `p_gauge` (Pa) and contraction `c` (m).
    #[inline]
    pub fn force(&self, p_gauge: f64, c: f64) -> ForceEval {
        let s = self.length_scale;
        let f = self.force.eval(p_gauge, c / s);
        ForceEval {
            force: f.force,
            d_pressure: f.d_pressure,
            d_contraction: f.d_contraction / s,
        }
    }

    /// Free contraction (m) and its pressure derivative (m/Pa) at gauge pressure `p_gauge`,
    /// when the force model has it in closed form.
    #[inline]
    pub fn free_contraction(&self, p_gauge: f64) -> Option<(f64, f64)> {
        let s = self.length_scale;
        self.force.free_contraction(p_gauge).map(|(c, d)| (s * c, s * d))
    }

    /// The thesis robot's mesh muscle: smooth force model, Table 4.1 volume, and the dead
    /// volume of its 74 in × 0.1575 in supply tube (shared/reference/mesh-muscle.md).
    pub fn mesh_reference() -> Self {
        let tube = 74.0 * 0.0254 * std::f64::consts::PI * (0.1575 * 0.0254f64).powi(2) / 4.0;
        Self {
            force: MuscleForce::MeshSmooth(MeshSmooth::default()),
            volume: MuscleVolume::mesh_table_4_1(),
            dead_volume: tube,
            length_scale: 1.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn length_scaling_rule() {
        let m1 = Muscle::mesh_reference();
        let m2 = Muscle {
            length_scale: 2.0,
            ..m1.clone()
        };
        for c in [0.0, 0.01, 0.03, 0.05] {
            // Same relative contraction: same force, twice the muscle volume.
            let (v1, _) = m1.volume(c);
            let (v2, _) = m2.volume(2.0 * c);
            assert_relative_eq!(v2 - m2.dead_volume, 2.0 * (v1 - m1.dead_volume), max_relative = 1e-12);
            assert_relative_eq!(
                m2.force(2e5, 2.0 * c).force,
                m1.force(2e5, c).force,
                max_relative = 1e-12
            );
        }
    }

    #[test]
    fn reference_muscle_holds_reference_air_mass() {
        let m = Muscle::mesh_reference();
        let (v, _) = m.volume(0.0);
        let air = crate::pneumatics::Gas::default().mass(101_325.0, v);
        assert_relative_eq!(air, 7.873e-5, max_relative = 5e-4);
    }
}
