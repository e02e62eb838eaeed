//! Muscle pressure step response at a fixed contraction (thesis Figs. 4.5–4.6): the
//! valve opens at t = 0 and the tank fills the muscle through the tube.

use super::gas::Gas;
use super::tank::Tank;
use super::tube_flow::{Tube, tube_mass_flow};

/// One sample of an inflation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InflationSample {
    /// Time since the valve opened, s.
    pub time: f64,
    /// Muscle pressure, Pa absolute.
    pub muscle_pressure: f64,
    /// Tank pressure, Pa absolute.
    pub tank_pressure: f64,
    /// Mass flow into the muscle, kg/s.
    pub mass_flow: f64,
    /// Muscle air mass, kg.
    pub muscle_mass: f64,
    /// Tank air mass, kg.
    pub tank_mass: f64,
}

/// Inputs of [`inflation_step_response`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InflationSetup {
    /// The working gas.
    pub gas: Gas,
    /// The source tank.
    pub tank: Tank,
    /// The valve-to-muscle tube.
    pub tube: Tube,
    /// Initial tank pressure, Pa absolute.
    pub source_pressure: f64,
    /// Muscle air volume (held fixed), m³.
    pub muscle_volume: f64,
    /// Initial muscle pressure, Pa absolute.
    pub muscle_pressure: f64,
}

/// Integrate the isothermal fill `ṁ = tube_flow(p_tank, p_muscle)` with classical RK4 at
/// step `dt`, sampling every `sample_every` steps, for `duration` seconds.
/// Air mass moves from tank to muscle, so their sum is conserved to round-off.
pub fn inflation_step_response(
    setup: &InflationSetup,
    duration: f64,
    dt: f64,
    sample_every: usize,
) -> Vec<InflationSample> {
    let InflationSetup {
        gas,
        tank,
        tube,
        muscle_volume,
        ..
    } = *setup;
    let mut ms = gas.mass(setup.muscle_pressure, muscle_volume);
    let mut mt = tank.mass_at(&gas, setup.source_pressure);
    let mut warm = 0.0;
    let flow = |mt: f64, ms: f64, warm: &mut f64| {
        let f = tube_mass_flow(
            &tube,
            &gas,
            tank.pressure(&gas, mt),
            gas.pressure(ms, muscle_volume),
            *warm,
        );
        *warm = f.reynolds;
        f.mass_flow
    };
    let steps = (duration / dt).ceil() as usize;
    let mut out = Vec::with_capacity(steps / sample_every.max(1) + 2);
    for i in 0..=steps {
        let f = flow(mt, ms, &mut warm);
        if i % sample_every.max(1) == 0 || i == steps {
            out.push(InflationSample {
                time: i as f64 * dt,
                muscle_pressure: gas.pressure(ms, muscle_volume),
                tank_pressure: tank.pressure(&gas, mt),
                mass_flow: f,
                muscle_mass: ms,
                tank_mass: mt,
            });
        }
        if i == steps {
            break;
        }
        // dm_muscle/dt = ṁ, dm_tank/dt = −ṁ (Eq. 5.14 with one muscle).
        let k1 = f;
        let k2 = flow(mt - 0.5 * dt * k1, ms + 0.5 * dt * k1, &mut warm);
        let k3 = flow(mt - 0.5 * dt * k2, ms + 0.5 * dt * k2, &mut warm);
        let k4 = flow(mt - dt * k3, ms + dt * k3, &mut warm);
        let dm = dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        ms += dm;
        mt -= dm;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn setup() -> InflationSetup {
        InflationSetup {
            gas: Gas::default(),
            tank: Tank { volume: 1.475e-3 },
            tube: Tube {
                length: 74.0 * 0.0254,
                diameter: 0.1575 * 0.0254,
                roughness: 1e-5,
            },
            source_pressure: 65.0 * 6894.757293168361 + 101_325.0,
            muscle_volume: 1.2e-4,
            muscle_pressure: 101_325.0,
        }
    }

    #[test]
    fn conserves_air_and_rises_monotonically_to_equilibrium() {
        let s = setup();
        let r = inflation_step_response(&s, 0.5, 5e-5, 10);
        let total0 = r[0].muscle_mass + r[0].tank_mass;
        let mut prev = 0.0;
        for x in &r {
            assert!(((x.muscle_mass + x.tank_mass) - total0).abs() < 1e-14 * total0 * 1e3);
            assert!(x.muscle_pressure >= prev - 1e-9, "muscle pressure must not fall");
            assert!(x.muscle_pressure <= x.tank_pressure + 1e-6);
            prev = x.muscle_pressure;
        }
        // Equilibrium: the common pressure of all the air in both volumes (Boyle).
        let end = r.last().unwrap();
        let p_eq = s.gas.pressure(total0, s.tank.volume + s.muscle_volume);
        assert!(
            (end.muscle_pressure - p_eq).abs() < 1e-3 * p_eq,
            "{} vs {p_eq}",
            end.muscle_pressure
        );
        assert!((end.tank_pressure - p_eq).abs() < 1e-3 * p_eq);
    }

    #[test]
    fn a_narrower_tube_fills_more_slowly() {
        let wide = setup();
        let mut narrow = setup();
        narrow.tube.diameter -= 0.03 * 0.0254;
        let pw = inflation_step_response(&wide, 0.03, 5e-5, 1000)
            .last()
            .unwrap()
            .muscle_pressure;
        let pn = inflation_step_response(&narrow, 0.03, 5e-5, 1000)
            .last()
            .unwrap()
            .muscle_pressure;
        assert!(pn < pw);
    }
}
