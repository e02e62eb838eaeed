//! Ideal-gas factors (thesis Eq. 5.11): absolute pressure, air mass and volume of the source
//! tank and of each muscle, isothermal as in [`crate::pneumatics::Gas::pressure`].
//!
//! Eq. 5.11 is printed as `p_s = m_s/(V_s R_s T)`, which is not dimensionally a pressure; the
//! ideal gas law it names, and the simulator, use `p = m R_s T / V`.

use super::{PRESSURE_UNIT, require_positive};
use crate::plan::graph::factor_base;
use crate::plan::graph::factors::check_noise;
use crate::plan::graph::{AdScalar, Factor, GraphError, Inputs, Key, Noise, ScalarKey};
use crate::pneumatics::{Gas, Tank};

/// Ideal gas in a variable volume (a muscle, thesis Eq. 5.11): keys `(p, m, V)` — absolute
/// pressure (Pa), air mass (kg), volume (m³).
///
/// `r = (p·V − m·R_s·T) / (V_ref · 1 kPa)`, in kPa: zero exactly where `p = m R_s T / V`
/// ([`Gas::pressure`]) and finite (no division by a variable) even at V = 0. `V_ref` is a fixed
/// volume of the order of the muscle's (e.g. its volume at zero contraction), so the residual
/// is ≈ `p − mRT/V` in kPa near the solution.
#[derive(Debug, Clone)]
pub struct IdealGas {
    keys: [Key; 3],
    pressure: ScalarKey,
    mass: ScalarKey,
    volume: ScalarKey,
    rt: f64,
    reference_volume: f64,
    noise: Noise,
}

impl IdealGas {
    /// Ideal gas `p V = m R_s T` for `gas`, scaled by `reference_volume` (m³, > 0); 1-D noise.
    pub fn new(
        pressure: ScalarKey,
        mass: ScalarKey,
        volume: ScalarKey,
        gas: &Gas,
        reference_volume: f64,
        noise: Noise,
    ) -> Result<Self, GraphError> {
        check_noise("ideal_gas", &noise, 1)?;
        require_positive("ideal_gas", "reference volume", reference_volume)?;
        require_positive("ideal_gas", "R_s·T", gas.rt())?;
        Ok(Self {
            keys: [pressure.into(), mass.into(), volume.into()],
            pressure,
            mass,
            volume,
            rt: gas.rt(),
            reference_volume,
            noise,
        })
    }
}

factor_base!(IdealGas, "ideal_gas", 1);

impl Factor for IdealGas {
    const TANGENT_DIM: usize = 3;
    /// `(p·V − m·R_s·T) / (V_ref · 1 kPa)`.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        let p = x.scalar(self.pressure)?;
        let m = x.scalar(self.mass)?;
        let v = x.scalar(self.volume)?;
        r[0] = (p * v - m * self.rt) / (self.reference_volume * PRESSURE_UNIT);
        Ok(())
    }
}

/// Ideal gas in the rigid source tank (thesis Eq. 5.11, `V_s` fixed): keys `(p_s, m_s)`.
///
/// `r = (p_s − m_s R_s T / V_s) / 1 kPa`, in kPa ([`Tank::pressure`]).
#[derive(Debug, Clone)]
pub struct TankGas {
    keys: [Key; 2],
    pressure: ScalarKey,
    mass: ScalarKey,
    rt: f64,
    volume: f64,
    noise: Noise,
}

impl TankGas {
    /// The tank's ideal gas for `gas`; 1-D noise.
    pub fn new(pressure: ScalarKey, mass: ScalarKey, tank: &Tank, gas: &Gas, noise: Noise) -> Result<Self, GraphError> {
        check_noise("tank_gas", &noise, 1)?;
        require_positive("tank_gas", "tank volume", tank.volume)?;
        require_positive("tank_gas", "R_s·T", gas.rt())?;
        Ok(Self {
            keys: [pressure.into(), mass.into()],
            pressure,
            mass,
            rt: gas.rt(),
            volume: tank.volume,
            noise,
        })
    }
}

factor_base!(TankGas, "tank_gas", 1);

impl Factor for TankGas {
    const TANGENT_DIM: usize = 2;
    /// `(p_s − m_s R_s T / V_s) / 1 kPa`.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        let p = x.scalar(self.pressure)?;
        let m = x.scalar(self.mass)?;
        r[0] = (p - m * self.rt / self.volume) / PRESSURE_UNIT;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::factors::test_util::{Lcg, robot, sim_point};
    use crate::plan::graph::{Linearize, Values, assert_jacobians_match_fd};

    #[test]
    fn zero_on_simulated_states_and_jacobians_match() {
        let act = robot();
        let mut rng = Lcg::new(11);
        for _ in 0..50 {
            let s = sim_point(&act, &mut rng);
            let mut v = Values::new();
            let (p, m) = (v.add_scalar(s.tank_pressure), v.add_scalar(s.tank_mass));
            let tank = TankGas::new(p, m, &act.tank, &act.gas, Noise::constraint(1)).unwrap();
            let mut r = [0.0];
            tank.evaluate(&v, &mut r).unwrap();
            assert!(r[0].abs() <= 1e-13 * s.tank_pressure / PRESSURE_UNIT, "tank: {}", r[0]);
            assert_jacobians_match_fd(&tank, &v, 1e-7);
            for (i, o) in s.out.iter().enumerate() {
                let b = &o.balance;
                let mut v = Values::new();
                let keys = (
                    v.add_scalar(b.pressure),
                    v.add_scalar(s.muscle_mass[i]),
                    v.add_scalar(b.volume),
                );
                let v_ref = act.actuators[i].muscle.volume(0.0).0;
                let f = IdealGas::new(keys.0, keys.1, keys.2, &act.gas, v_ref, Noise::unit(1)).unwrap();
                f.evaluate(&v, &mut r).unwrap();
                assert!(r[0].abs() <= 1e-13 * b.pressure / PRESSURE_UNIT, "muscle {i}: {}", r[0]);
                assert_jacobians_match_fd(&f, &v, 1e-7);
            }
        }
    }

    #[test]
    fn degenerate_volume_is_finite_and_bad_construction_is_typed() {
        let gas = Gas::default();
        let mut v = Values::new();
        let (p, m, vol) = (v.add_scalar(0.0), v.add_scalar(0.0), v.add_scalar(0.0));
        let f = IdealGas::new(p, m, vol, &gas, 1e-4, Noise::unit(1)).unwrap();
        let (mut r, mut j) = ([0.0], [0.0; 3]);
        f.linearize(&v, &mut r, &mut j).unwrap();
        assert!(r[0] == 0.0 && j.iter().all(|x| x.is_finite()));
        assert!(matches!(
            IdealGas::new(p, m, vol, &gas, 1e-4, Noise::unit(2)),
            Err(GraphError::DimensionMismatch {
                expected: 1,
                found: 2,
                ..
            })
        ));
        assert!(matches!(
            IdealGas::new(p, m, vol, &gas, 0.0, Noise::unit(1)),
            Err(GraphError::InvalidParameter {
                factor: "ideal_gas",
                ..
            })
        ));
        assert!(TankGas::new(p, m, &Tank { volume: -1.0 }, &gas, Noise::unit(1)).is_err());
    }
}
