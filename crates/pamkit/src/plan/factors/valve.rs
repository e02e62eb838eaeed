//! Sigmoid valve factors (thesis Eqs. 5.12–5.13): the muscle's inflow is the open-valve flow
//! weighted by a smooth window between the valve open and close times, which are decision
//! variables. This is [`crate::pneumatics::ValveSchedule::blended_opening`] of the schedule
//! "inflate at t_o, seal at t_c" (and, for [`VentValve`], "vent at t_v") with the actuation's
//! sigmoid time constant ([`crate::actuation::Actuation::valve_time_constant`]), which
//! [`crate::actuation::actuation_update`] uses with [`crate::actuation::Switching::Sigmoid`].
//!
//! pamkit's valves can also vent to atmosphere (the muscle's mass rate is then
//! `ṁ_fill − ṁ_vent` while the tank only loses `ṁ_fill`): [`VentValve`] weights the
//! open vent flow ([`super::VentFlow`]) by `S((t − t_v)/c)`, the weight of a final vent event.
//! The thesis' jump plans only inflate and seal, which [`ValveFlow`] alone models.
//!
//! Eq. 5.13 is printed as `S(·) − S(·)·ṁ_open`; the window multiplies the whole difference,
//! `[S((t − t_o)/c_o) − S((t − t_c)/c_c)]·ṁ_open` (Fig. 5.5), and pamkit uses one time constant
//! c = c_o = c_c.

use super::{FLOW_UNIT, require_positive};
use crate::plan::graph::factor_base;
use crate::plan::graph::factors::check_noise;
use crate::plan::graph::scalar::c;
use crate::plan::graph::{AdScalar, Factor, GraphError, Inputs, Key, Noise, ScalarKey};

/// The logistic sigmoid `S(x) = 1/(1 + e^−x)` (thesis Eq. 5.12), evaluated as
/// [`crate::pneumatics::sigmoid`] does (no overflow for large |x|).
#[inline]
pub fn sigmoid<T: AdScalar>(x: T) -> T {
    if x.re() >= 0.0 {
        c::<T>(1.0) / (c::<T>(1.0) + (-x).exp())
    } else {
        let e = x.exp();
        e / (c::<T>(1.0) + e)
    }
}

/// Valve-window flow (thesis Eq. 5.13): keys `(ṁ, ṁ_open, t, t_o, t_c)` — the flow into the
/// muscle (kg/s), the open-valve flow from the tank (kg/s, [`super::TubeFlow`]), the knot time,
/// and the valve open and close times (s).
///
/// `r = (ṁ − [S((t − t_o)/c) − S((t − t_c)/c)]·ṁ_open) / 1 g/s`, in g/s.
#[derive(Debug, Clone)]
pub struct ValveFlow {
    keys: [Key; 5],
    flow: ScalarKey,
    open_flow: ScalarKey,
    time: ScalarKey,
    t_open: ScalarKey,
    t_close: ScalarKey,
    time_constant: f64,
    noise: Noise,
}

impl ValveFlow {
    /// Eq. 5.13 with sigmoid time constant `time_constant` (s, > 0; the actuation's
    /// `valve_time_constant`); 1-D noise.
    pub fn new(
        flow: ScalarKey,
        open_flow: ScalarKey,
        time: ScalarKey,
        t_open: ScalarKey,
        t_close: ScalarKey,
        time_constant: f64,
        noise: Noise,
    ) -> Result<Self, GraphError> {
        check_noise("valve_flow", &noise, 1)?;
        require_positive("valve_flow", "sigmoid time constant", time_constant)?;
        Ok(Self {
            keys: [
                flow.into(),
                open_flow.into(),
                time.into(),
                t_open.into(),
                t_close.into(),
            ],
            flow,
            open_flow,
            time,
            t_open,
            t_close,
            time_constant,
            noise,
        })
    }
}

factor_base!(ValveFlow, "valve_flow", 1);

impl Factor for ValveFlow {
    const TANGENT_DIM: usize = 5;
    /// `(ṁ − [S((t − t_o)/c) − S((t − t_c)/c)]·ṁ_open) / 1 g/s`.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        let t = x.scalar(self.time)?;
        let start = sigmoid((t - x.scalar(self.t_open)?) / self.time_constant);
        let end = sigmoid((t - x.scalar(self.t_close)?) / self.time_constant);
        let w = start - end;
        r[0] = (x.scalar(self.flow)? - w * x.scalar(self.open_flow)?) / FLOW_UNIT;
        Ok(())
    }
}

/// Vent flow after a final vent event at `t_v`: keys `(ṁ_vent, ṁ_vent_open, t, t_v)` — the
/// flow from the muscle to atmosphere (kg/s), the open-vent flow ([`super::VentFlow`]), the
/// knot time and the vent time (s).
///
/// `r = (ṁ_vent − S((t − t_v)/c)·ṁ_vent_open) / 1 g/s`, in g/s.
#[derive(Debug, Clone)]
pub struct VentValve {
    keys: [Key; 4],
    flow: ScalarKey,
    open_flow: ScalarKey,
    time: ScalarKey,
    t_vent: ScalarKey,
    time_constant: f64,
    noise: Noise,
}

impl VentValve {
    /// The vent weight with sigmoid time constant `time_constant` (s, > 0); 1-D noise.
    pub fn new(
        flow: ScalarKey,
        open_flow: ScalarKey,
        time: ScalarKey,
        t_vent: ScalarKey,
        time_constant: f64,
        noise: Noise,
    ) -> Result<Self, GraphError> {
        check_noise("vent_valve", &noise, 1)?;
        require_positive("vent_valve", "sigmoid time constant", time_constant)?;
        Ok(Self {
            keys: [flow.into(), open_flow.into(), time.into(), t_vent.into()],
            flow,
            open_flow,
            time,
            t_vent,
            time_constant,
            noise,
        })
    }
}

factor_base!(VentValve, "vent_valve", 1);

impl Factor for VentValve {
    const TANGENT_DIM: usize = 4;
    /// `(ṁ_vent − S((t − t_v)/c)·ṁ_vent_open) / 1 g/s`.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        let t = x.scalar(self.time)?;
        let w = sigmoid((t - x.scalar(self.t_vent)?) / self.time_constant);
        r[0] = (x.scalar(self.flow)? - w * x.scalar(self.open_flow)?) / FLOW_UNIT;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::actuation::{Switching, actuation_update};
    use crate::plan::factors::test_util::{Lcg, robot, sim_point};
    use crate::plan::graph::{Linearize, Values, assert_jacobians_match_fd};
    use crate::pneumatics::{ValveAction, ValveEvent, ValveSchedule, tube_mass_flow};

    #[test]
    fn sigmoid_matches_pneumatics_bit_for_bit() {
        let mut rng = Lcg::new(3);
        for _ in 0..1000 {
            let x = rng.range(-900.0, 900.0) * rng.next().powi(4);
            assert_eq!(sigmoid(x), crate::pneumatics::sigmoid(x));
        }
        assert_eq!(sigmoid(-1e4), 0.0);
        assert_eq!(sigmoid(1e4), 1.0);
    }

    #[test]
    fn zero_on_simulated_states_and_jacobians_match() {
        let act = robot();
        let mut rng = Lcg::new(5);
        for _ in 0..60 {
            let s = sim_point(&act, &mut rng);
            for (i, o) in s.out.iter().enumerate() {
                let a = &s.act.actuators[i];
                let open = tube_mass_flow(&a.tube, &act.gas, s.tank_pressure, o.balance.pressure, 0.0).mass_flow;
                let mut v = Values::new();
                let flow = v.add_scalar(o.flow_from_tank);
                let keys = [open, s.t, s.t_open, s.t_close].map(|x| v.add_scalar(x));
                let f = ValveFlow::new(
                    flow,
                    keys[0],
                    keys[1],
                    keys[2],
                    keys[3],
                    act.valve_time_constant,
                    Noise::constraint(1),
                )
                .unwrap();
                let mut r = [0.0];
                f.evaluate(&v, &mut r).unwrap();
                assert!(
                    r[0].abs() <= 1e-10 * (open.abs() / FLOW_UNIT).max(1e-9),
                    "actuator {i}: r = {}",
                    r[0]
                );
                // FD truncation is O((h/c)²) with h = 1e-5 s against c = 1 ms.
                assert_jacobians_match_fd(&f, &v, 1e-4);
            }
        }
    }

    #[test]
    fn vent_matches_the_simulator_vent_path() {
        let mut act = robot();
        let mut rng = Lcg::new(8);
        for _ in 0..40 {
            let (to, tc) = (rng.range(0.0, 0.02), rng.range(0.03, 0.1));
            let tv = tc + rng.range(0.0, 0.1);
            let t = rng.range(0.0, 0.3);
            let ev = |time, action| ValveEvent { time, action };
            for a in &mut act.actuators {
                a.valve = ValveSchedule::new(vec![
                    ev(to, ValveAction::Inflate),
                    ev(tc, ValveAction::Seal),
                    ev(tv, ValveAction::Vent),
                ])
                .unwrap();
            }
            let m: Vec<f64> = (0..4)
                .map(|i| act.initial_muscle_mass(i) * rng.range(1.0, 5.0))
                .collect();
            let mut out = vec![Default::default(); 4];
            let q = [0.0; 4];
            actuation_update(
                &act,
                t,
                Switching::Sigmoid,
                act.initial_tank_mass(),
                &m,
                &q,
                &q,
                &mut out,
            );
            for (i, o) in out.iter().enumerate() {
                let a = &act.actuators[i];
                let open = tube_mass_flow(&a.tube, &act.gas, o.balance.pressure, act.gas.atmosphere, 0.0).mass_flow;
                let mut v = Values::new();
                let k = [o.flow_to_vent, open, t, tv].map(|x| v.add_scalar(x));
                let f = VentValve::new(k[0], k[1], k[2], k[3], act.valve_time_constant, Noise::unit(1)).unwrap();
                let mut r = [0.0];
                f.evaluate(&v, &mut r).unwrap();
                assert!(r[0].abs() <= 1e-10 * (open / FLOW_UNIT).max(1e-9), "{}", r[0]);
                // FD truncation is O((h/c)²) with h = 1e-5 s against c = 1 ms.
                assert_jacobians_match_fd(&f, &v, 1e-4);
            }
        }
    }

    #[test]
    fn jacobians_are_tight_with_a_slow_sigmoid() {
        // With c ≫ the FD step the truncation error vanishes: check the time derivatives tightly.
        let mut rng = Lcg::new(9);
        for _ in 0..50 {
            let mut v = Values::new();
            let k = [
                rng.range(0.0, 2e-3),
                rng.range(0.0, 3e-3),
                rng.range(-0.1, 0.4),
                rng.range(0.0, 0.1),
                rng.range(0.1, 0.3),
            ]
            .map(|x| v.add_scalar(x));
            let f = ValveFlow::new(k[0], k[1], k[2], k[3], k[4], 0.05, Noise::unit(1)).unwrap();
            assert_jacobians_match_fd(&f, &v, 1e-7);
            let g = VentValve::new(k[0], k[1], k[2], k[4], 0.05, Noise::unit(1)).unwrap();
            assert_jacobians_match_fd(&g, &v, 1e-7);
        }
    }

    #[test]
    fn far_from_switches_and_bad_parameters() {
        let mut v = Values::new();
        let k = [0.0, 1e-3, 50.0, 0.0, 0.1].map(|x| v.add_scalar(x));
        let f = ValveFlow::new(k[0], k[1], k[2], k[3], k[4], 1e-3, Noise::unit(1)).unwrap();
        let (mut r, mut j) = ([0.0], [0.0; 5]);
        f.linearize(&v, &mut r, &mut j).unwrap();
        assert!(r[0].is_finite() && j.iter().all(|x| x.is_finite()));
        assert!(matches!(
            ValveFlow::new(k[0], k[1], k[2], k[3], k[4], 0.0, Noise::unit(1)),
            Err(GraphError::InvalidParameter { .. })
        ));
        assert!(matches!(
            VentValve::new(k[0], k[1], k[2], k[3], 1e-3, Noise::unit(3)),
            Err(GraphError::DimensionMismatch { .. })
        ));
    }
}
