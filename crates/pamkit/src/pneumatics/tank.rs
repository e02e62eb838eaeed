//! The pressurized source tank that feeds every muscle (thesis Fig. 5.4, Eq. 5.14).

use super::gas::Gas;

/// A rigid source tank of fixed volume.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tank {
    /// Internal volume, m³.
    pub volume: f64,
}

impl Tank {
    /// Absolute pressure for air mass `mass` in the tank, Pa (thesis Eq. 5.11).
    #[inline]
    pub fn pressure(&self, gas: &Gas, mass: f64) -> f64 {
        gas.pressure(mass, self.volume)
    }

    /// Air mass that fills the tank to absolute pressure `p`, kg.
    #[inline]
    pub fn mass_at(&self, gas: &Gas, p: f64) -> f64 {
        gas.mass(p, self.volume)
    }

    /// Rate of change of tank air mass: minus the sum of the flows it feeds to muscles (thesis Eq. 5.14).
    #[inline]
    pub fn mass_rate(flows_from_tank: &[f64]) -> f64 {
        -flows_from_tank.iter().sum::<f64>()
    }
}
