//! Isothermal ideal gas (thesis Eqs. 4.1, 4.9, 5.11).

use crate::units::ATMOSPHERIC_PRESSURE;

/// Specific gas constant of dry air, J/(kg·K).
pub const AIR_GAS_CONSTANT: f64 = 287.055;
/// Room temperature used by the thesis robot, K (23 °C).
pub const ROOM_TEMPERATURE: f64 = 296.15;
/// Dynamic viscosity of air at room temperature, Pa·s (held constant, thesis §4.2).
pub const AIR_VISCOSITY: f64 = 1.8377e-5;

/// The working gas: constant temperature and viscosity (thesis §4.2 assumptions).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gas {
    /// Specific gas constant R_s, J/(kg·K).
    pub gas_constant: f64,
    /// Temperature T, K.
    pub temperature: f64,
    /// Dynamic viscosity μ, Pa·s.
    pub viscosity: f64,
    /// Ambient (vent) pressure, Pa absolute.
    pub atmosphere: f64,
}

impl Default for Gas {
    fn default() -> Self {
        Self {
            gas_constant: AIR_GAS_CONSTANT,
            temperature: ROOM_TEMPERATURE,
            viscosity: AIR_VISCOSITY,
            atmosphere: ATMOSPHERIC_PRESSURE,
        }
    }
}

impl Gas {
    /// R_s·T, J/kg: the isothermal pressure/density ratio (thesis Eq. 4.9).
    #[inline]
    pub fn rt(&self) -> f64 {
        self.gas_constant * self.temperature
    }

    /// Absolute pressure of air mass `mass` (kg) in volume `volume` (m³): p = m R_s T / V (thesis Eq. 5.11).
    #[inline]
    pub fn pressure(&self, mass: f64, volume: f64) -> f64 {
        mass * self.rt() / volume
    }

    /// Air mass (kg) at absolute pressure `p` (Pa) in `volume` (m³): m = p V / (R_s T).
    #[inline]
    pub fn mass(&self, p: f64, volume: f64) -> f64 {
        p * volume / self.rt()
    }

    /// Density ρ = p / (R_s T), kg/m³ (thesis Eq. 4.9).
    #[inline]
    pub fn density(&self, p: f64) -> f64 {
        p / self.rt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn ideal_gas_round_trips() {
        let g = Gas::default();
        for (p, v) in [(101_325.0, 6.6e-5), (549_484.0, 1.475e-3), (2e5, 1e-6)] {
            assert_relative_eq!(g.pressure(g.mass(p, v), v), p, max_relative = 1e-14);
            assert_relative_eq!(g.density(p) * v, g.mass(p, v), max_relative = 1e-14);
        }
    }

    #[test]
    fn reference_muscle_air_mass() {
        // shared/reference/mesh-muscle.md: 42.43 cm³ + 74 in of 0.1575 in tube holds
        // 7.873e-5 kg of air at 101.325 kPa and 296.15 K.
        let tube = 74.0 * 0.0254 * std::f64::consts::PI * (0.1575 * 0.0254f64).powi(2) / 4.0;
        let m = Gas::default().mass(101_325.0, 42.43e-6 + tube);
        assert_relative_eq!(m, 7.873e-5, max_relative = 5e-4);
    }
}
