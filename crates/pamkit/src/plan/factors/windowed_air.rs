//! Air through a valve with several windows (issue 19: inflate, seal, vent, inflate…): thesis
//! Eqs. 5.13 + 5.16 with the window weight summed over the valve's windows. Each window
//! connects the muscle to one side, the tank (its open-valve flow in) or the atmosphere (its
//! vent flow out), and the windows of one valve do not overlap, so the weights add.
//!
//! One quantity `a` (a muscle's air mass, or the vented air) changes over a step by every term
//! `± ∫ w_j(t)·ṁ_j(t) dt`: the flow `ṁ_j` (its knot values) weighted by the sum of its
//! windows' sigmoid weights, integrated exactly as [`super::ValveStepMass`] (trapezoid step)
//! and [`super::ValveIntervalMass`] (Hermite–Simpson interval) integrate one window. With one
//! inflate window and no other term they are those factors.

use super::require_positive;
use super::valve_step::{interval_air, window_integral};
use crate::plan::graph::factor_base;
use crate::plan::graph::factors::check_noise;
use crate::plan::graph::scalar::c;
use crate::plan::graph::{AdScalar, Factor, GraphError, Inputs, Key, Noise, ScalarKey};

/// One flow through some of a valve's windows: its knot values (kg/s), its windows' (open,
/// close) time keys (s), and whether it adds to the quantity (+1) or drains it (−1).
#[derive(Debug, Clone)]
pub struct WindowedFlow<const N: usize> {
    /// The flow at the step's knots (2 for a step, 3 for an interval a, m, b), kg/s.
    pub flow: [ScalarKey; N],
    /// The windows it passes through, (open, close) s.
    pub windows: Vec<(ScalarKey, ScalarKey)>,
    /// +1: into the quantity; −1: out of it.
    pub sign: f64,
}

/// What both factors hold: the quantity at the knots, its flows, the end times and the
/// constants.
#[derive(Debug, Clone)]
struct Windows<const N: usize> {
    amount: [ScalarKey; N],
    flows: Vec<WindowedFlow<N>>,
    time: [ScalarKey; 2],
    time_constant: f64,
    scale: f64,
}

impl<const N: usize> Windows<N> {
    /// Checked: a `dim`-D noise, a positive time constant and scale, at least one flow, each with
    /// a window and a sign of ±1. Returns the distinct keys in order (quantity, then per flow
    /// its knot values and windows, then the times; a key two windows share once) with it.
    fn new(
        factor: &'static str,
        (amount, flows, time): ([ScalarKey; N], Vec<WindowedFlow<N>>, [ScalarKey; 2]),
        (time_constant, scale): (f64, f64),
        (noise, dim): (&Noise, usize),
    ) -> Result<(Vec<Key>, Self), GraphError> {
        check_noise(factor, noise, dim)?;
        require_positive(factor, "sigmoid time constant", time_constant)?;
        require_positive(factor, "scale", scale)?;
        if flows.is_empty() || flows.iter().any(|f| f.windows.is_empty() || f.sign.abs() != 1.0) {
            return Err(GraphError::InvalidParameter {
                factor,
                reason: "every flow needs at least one window and a sign of +1 or −1".to_string(),
            });
        }
        let mut all: Vec<ScalarKey> = amount.to_vec();
        for f in &flows {
            all.extend(f.flow);
            all.extend(f.windows.iter().flat_map(|&(o, cl)| [o, cl]));
        }
        all.extend(time);
        let mut keys: Vec<Key> = Vec::with_capacity(all.len());
        for k in all.into_iter().map(Key::from) {
            if !keys.contains(&k) {
                keys.push(k);
            }
        }
        let w = Self {
            amount,
            flows,
            time,
            time_constant,
            scale,
        };
        Ok((keys, w))
    }
}

/// A quantity over one trapezoidal step through several valve windows: keys
/// `(a_k, a_{k+1}, [ṁ_k, ṁ_{k+1}, (t_o, t_c)…]…, t_k, t_{k+1})`.
///
/// `r = (a_{k+1} − a_k − Σ_flows sign·Σ_windows W_j·½(ṁ_k + ṁ_{k+1})) / scale`.
#[derive(Debug, Clone)]
pub struct WindowedStepAir {
    keys: Vec<Key>,
    w: Windows<2>,
    noise: Noise,
}

impl WindowedStepAir {
    /// One step of `amount` (kg) at knot times `time` (s) through `flows`; sigmoid time
    /// constant `time_constant` (s, > 0); residual divided by `scale` (kg, > 0); 1-D noise.
    pub fn new(
        amount: [ScalarKey; 2],
        flows: Vec<WindowedFlow<2>>,
        time: [ScalarKey; 2],
        time_constant: f64,
        scale: f64,
        noise: Noise,
    ) -> Result<Self, GraphError> {
        let (keys, w) = Windows::new(
            "windowed_step_air",
            (amount, flows, time),
            (time_constant, scale),
            (&noise, 1),
        )?;
        Ok(Self { keys, w, noise })
    }
}

factor_base!(WindowedStepAir, "windowed_step_air", 1);

impl Factor for WindowedStepAir {
    const TANGENT_DIM: usize = 0;
    /// The quantity's change against its windowed flows.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        let w = &self.w;
        let (t0, t1) = (x.scalar(w.time[0])?, x.scalar(w.time[1])?);
        let mut change = x.scalar(w.amount[1])? - x.scalar(w.amount[0])?;
        for f in &w.flows {
            let mean = (x.scalar(f.flow[0])? + x.scalar(f.flow[1])?) * c::<T>(0.5);
            let mut open = c::<T>(0.0);
            for &(o, cl) in &f.windows {
                open += window_integral(t0, t1, x.scalar(o)?, x.scalar(cl)?, w.time_constant);
            }
            change -= open * mean * f.sign;
        }
        r[0] = change / w.scale;
        Ok(())
    }
}

/// A quantity over one Hermite–Simpson interval `a → m → b` through several valve windows:
/// keys `(a_a, a_m, a_b, [ṁ_a, ṁ_m, ṁ_b, (t_o, t_c)…]…, t_a, t_b)`, each flow the quadratic
/// through its three knot values integrated over each window's open part of `[t_a, t_m]` and of
/// `[t_a, t_b]`.
///
/// `r = [(a_m − a_a − Σ sign·∫_{t_a}^{t_m} w ṁ), (a_b − a_a − Σ sign·∫_{t_a}^{t_b} w ṁ)] / scale`.
#[derive(Debug, Clone)]
pub struct WindowedIntervalAir {
    keys: Vec<Key>,
    w: Windows<3>,
    noise: Noise,
}

impl WindowedIntervalAir {
    /// One interval of `amount` (kg) at the knots a, m, b with end times `time` (s) through
    /// `flows`; sigmoid time constant `time_constant` (s, > 0); residuals divided by `scale`
    /// (kg, > 0); 2-D noise.
    pub fn new(
        amount: [ScalarKey; 3],
        flows: Vec<WindowedFlow<3>>,
        time: [ScalarKey; 2],
        time_constant: f64,
        scale: f64,
        noise: Noise,
    ) -> Result<Self, GraphError> {
        let (keys, w) = Windows::new(
            "windowed_interval_air",
            (amount, flows, time),
            (time_constant, scale),
            (&noise, 2),
        )?;
        Ok(Self { keys, w, noise })
    }
}

factor_base!(WindowedIntervalAir, "windowed_interval_air", 2);

impl Factor for WindowedIntervalAir {
    const TANGENT_DIM: usize = 0;
    /// The air into the midpoint and into the end, each against the windowed flows.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        let w = &self.w;
        let (ta, tb) = (x.scalar(w.time[0])?, x.scalar(w.time[1])?);
        let big_h = tb - ta;
        let a0 = x.scalar(w.amount[0])?;
        let (mut half, mut whole) = (x.scalar(w.amount[1])? - a0, x.scalar(w.amount[2])? - a0);
        for f in &w.flows {
            let q = [x.scalar(f.flow[0])?, x.scalar(f.flow[1])?, x.scalar(f.flow[2])?];
            for &(o, cl) in &f.windows {
                let valve = (x.scalar(o)?, x.scalar(cl)?);
                half -= interval_air(q, ta, big_h, c::<T>(0.5), valve, w.time_constant) * f.sign;
                whole -= interval_air(q, ta, big_h, c::<T>(1.0), valve, w.time_constant) * f.sign;
            }
        }
        r[0] = half / w.scale;
        r[1] = whole / w.scale;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::factors::test_util::Lcg;
    use crate::plan::factors::{ValveIntervalMass, ValveStepMass};
    use crate::plan::graph::{Linearize, Values, assert_jacobians_match_fd};

    const K: f64 = 1e-3;

    /// With one inflate window and no other flow, the step is [`ValveStepMass`] to round-off.
    #[test]
    fn one_window_is_the_single_window_step_and_interval() {
        let mut rng = Lcg::new(21);
        for _ in 0..50 {
            let mut v = Values::new();
            let x = [
                rng.range(1e-4, 1e-3),
                rng.range(1e-4, 1e-3),
                rng.range(1e-4, 1e-3),
                rng.range(0.0, 3e-3),
                rng.range(0.0, 3e-3),
                rng.range(0.0, 3e-3),
                rng.range(0.0, 0.1),
                rng.range(0.1, 0.12),
                rng.range(0.0, 0.05),
                rng.range(0.06, 0.15),
            ];
            let k = x.map(|x| v.add_scalar(x));
            let one = |flow: [ScalarKey; 2]| WindowedFlow {
                flow,
                windows: vec![(k[8], k[9])],
                sign: 1.0,
            };
            let ours = WindowedStepAir::new(
                [k[0], k[1]],
                vec![one([k[3], k[4]])],
                [k[6], k[7]],
                K,
                1e-6,
                Noise::unit(1),
            )
            .unwrap();
            let theirs = ValveStepMass::new([k[0], k[1]], [k[3], k[4]], [k[6], k[7]], k[8], k[9], K, Noise::unit(1))
                .unwrap()
                .with_scale(1e-6)
                .unwrap();
            let (mut a, mut b) = ([0.0], [0.0]);
            ours.evaluate(&v, &mut a).unwrap();
            theirs.evaluate(&v, &mut b).unwrap();
            assert!((a[0] - b[0]).abs() <= 1e-12 * b[0].abs().max(1.0), "{a:?} vs {b:?}");
            let ours = WindowedIntervalAir::new(
                [k[0], k[1], k[2]],
                vec![WindowedFlow {
                    flow: [k[3], k[4], k[5]],
                    windows: vec![(k[8], k[9])],
                    sign: 1.0,
                }],
                [k[6], k[7]],
                K,
                1e-6,
                Noise::unit(2),
            )
            .unwrap();
            let theirs = ValveIntervalMass::new(
                [k[0], k[1], k[2]],
                [k[3], k[4], k[5]],
                [k[6], k[7]],
                k[8],
                k[9],
                K,
                Noise::unit(2),
            )
            .unwrap()
            .with_scale(1e-6)
            .unwrap();
            let (mut a, mut b) = ([0.0; 2], [0.0; 2]);
            ours.evaluate(&v, &mut a).unwrap();
            theirs.evaluate(&v, &mut b).unwrap();
            for i in 0..2 {
                assert!((a[i] - b[i]).abs() <= 1e-12 * b[i].abs().max(1.0), "{a:?} vs {b:?}");
            }
        }
    }

    /// Two windows of one flow pass the air of their union; a vent flow of the same size over
    /// the same windows cancels it; and with hard edges (c → 0) the step is the overlap length
    /// times the mean flow. The Jacobians match finite differences.
    #[test]
    fn windows_add_vents_drain_and_jacobians_match() {
        let mut v = Values::new();
        let (t0, t1) = (0.02, 0.05);
        let x = [1e-4, 0.0, 2e-3, 3e-3, 1e-3, 1.5e-3, t0, t1, 0.0, 0.03, 0.04, 0.2];
        let k = x.map(|x| v.add_scalar(x));
        let inflow = WindowedFlow {
            flow: [k[2], k[3]],
            windows: vec![(k[8], k[9]), (k[10], k[11])],
            sign: 1.0,
        };
        let vent = WindowedFlow {
            flow: [k[4], k[5]],
            windows: vec![(k[9], k[10])],
            sign: -1.0,
        };
        let sharp = 1e-7;
        let eval = |flows: Vec<WindowedFlow<2>>, c: f64| {
            let f = WindowedStepAir::new([k[0], k[1]], flows, [k[6], k[7]], c, 1.0, Noise::unit(1)).unwrap();
            let mut r = [0.0];
            f.evaluate(&v, &mut r).unwrap();
            r[0]
        };
        // Open over [0.02, 0.03] and [0.04, 0.05]: 20 ms of the 2.5 g/s mean.
        let inflow_only = eval(vec![inflow.clone()], sharp);
        assert!(
            (inflow_only - (0.0 - 1e-4 - 0.02 * 2.5e-3)).abs() < 1e-12,
            "{inflow_only}"
        );
        // The vent over [0.03, 0.04] at 1.25 g/s takes 12.5 mg back out.
        let both = eval(vec![inflow.clone(), vent.clone()], sharp);
        assert!((both - (inflow_only + 0.01 * 1.25e-3)).abs() < 1e-12, "{both}");
        let f = WindowedStepAir::new([k[0], k[1]], vec![inflow, vent], [k[6], k[7]], K, 1e-6, Noise::unit(1)).unwrap();
        assert_jacobians_match_fd(&f, &v, 1e-5);
        let kk = [k[0], k[1], k[0]];
        let interval = WindowedIntervalAir::new(
            kk,
            vec![WindowedFlow {
                flow: [k[2], k[3], k[4]],
                windows: vec![(k[8], k[9]), (k[10], k[11])],
                sign: -1.0,
            }],
            [k[6], k[7]],
            K,
            1e-6,
            Noise::unit(2),
        )
        .unwrap();
        assert_jacobians_match_fd(&interval, &v, 1e-4);
    }

    #[test]
    fn bad_parameters_are_errors() {
        let mut v = Values::new();
        let k = [0.0; 6].map(|x| v.add_scalar(x));
        let flow = |sign: f64, windows: Vec<(ScalarKey, ScalarKey)>| WindowedFlow {
            flow: [k[2], k[3]],
            windows,
            sign,
        };
        let make = |flows, c: f64, scale: f64, n: usize| {
            WindowedStepAir::new([k[0], k[1]], flows, [k[4], k[5]], c, scale, Noise::unit(n))
        };
        let good = || vec![flow(1.0, vec![(k[4], k[5])])];
        assert!(make(good(), 1e-3, 1e-6, 1).is_ok());
        assert!(matches!(
            make(good(), 0.0, 1e-6, 1),
            Err(GraphError::InvalidParameter { .. })
        ));
        assert!(matches!(
            make(good(), 1e-3, f64::NAN, 1),
            Err(GraphError::InvalidParameter { .. })
        ));
        assert!(matches!(
            make(good(), 1e-3, 1e-6, 2),
            Err(GraphError::DimensionMismatch { .. })
        ));
        assert!(matches!(
            make(vec![], 1e-3, 1e-6, 1),
            Err(GraphError::InvalidParameter { .. })
        ));
        assert!(matches!(
            make(vec![flow(0.5, vec![(k[4], k[5])])], 1e-3, 1e-6, 1),
            Err(GraphError::InvalidParameter { .. })
        ));
        assert!(matches!(
            make(vec![flow(1.0, vec![])], 1e-3, 1e-6, 1),
            Err(GraphError::InvalidParameter { .. })
        ));
    }
}
