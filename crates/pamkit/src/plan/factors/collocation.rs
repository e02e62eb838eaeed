//! Collocation between consecutive knots of a phase (thesis §5.1.2): each phase p lasts Δt_p
//! (a decision variable) split into n_p equal steps.
//!
//! - [`KnotTime`]: `t_{k+1} = t_k + Δt_p/n_p`, the knot times the valve windows read.
//! - [`AirConservation`]: the source tank loses what the muscles gain (Eq. 5.14).
//!
//! A muscle's air mass is chained by [`super::ValveStepMass`] (Eqs. 5.13 + 5.16 with the valve
//! window integrated exactly over the step) and the rigid-body states by
//! [`super::rigid::add_knot_collocation`] (Eq. 5.5). Residuals are divided by a `scale` in the
//! state's unit (1 by default; e.g. 1e-6 for air masses in kg, so that the residual is in mg).

use super::require_positive;
use crate::plan::graph::factor_base;
use crate::plan::graph::factors::check_noise;
use crate::plan::graph::{AdScalar, Factor, GraphError, Inputs, Key, Noise, ScalarKey};

/// Check a step count.
fn check_steps(factor: &'static str, steps: usize) -> Result<f64, GraphError> {
    if steps == 0 {
        Err(GraphError::InvalidParameter {
            factor,
            reason: "a phase needs at least one step (n_p ≥ 1)".into(),
        })
    } else {
        Ok(steps as f64)
    }
}

/// Knot times of a phase: keys `(t_k, t_{k+1}, Δt_p)`; `r = (t_{k+1} − t_k − s_k Δt_p) / scale`
/// with the step's share `s_k` of the phase (`1/n_p` for equal steps; scale in s, default 1).
#[derive(Debug, Clone)]
pub struct KnotTime {
    keys: [Key; 3],
    t: [ScalarKey; 2],
    duration: ScalarKey,
    share: f64,
    scale: f64,
    noise: Noise,
}

impl KnotTime {
    /// Consecutive knot times of a phase of duration `duration` split into `steps` (≥ 1); 1-D noise.
    pub fn new(t: [ScalarKey; 2], duration: ScalarKey, steps: usize, noise: Noise) -> Result<Self, GraphError> {
        check_noise("knot_time", &noise, 1)?;
        let steps = check_steps("knot_time", steps)?;
        Self::with_share(t, duration, 1.0 / steps, noise)
    }

    /// Consecutive knot times `share` (finite, in (0, 1]) of a phase of duration `duration`
    /// apart (a non-uniform mesh); 1-D noise.
    pub fn with_share(t: [ScalarKey; 2], duration: ScalarKey, share: f64, noise: Noise) -> Result<Self, GraphError> {
        check_noise("knot_time", &noise, 1)?;
        if !(share.is_finite() && share > 0.0 && share <= 1.0) {
            return Err(GraphError::InvalidParameter {
                factor: "knot_time",
                reason: format!("step share {share} of the phase must be in (0, 1]"),
            });
        }
        Ok(Self {
            keys: [t[0].into(), t[1].into(), duration.into()],
            t,
            duration,
            share,
            scale: 1.0,
            noise,
        })
    }

    /// Divide the residual by `scale` (s, finite, > 0; e.g. 1e-3 for ms).
    pub fn with_scale(mut self, scale: f64) -> Result<Self, GraphError> {
        require_positive("knot_time", "scale", scale)?;
        self.scale = scale;
        Ok(self)
    }
}

factor_base!(KnotTime, "knot_time", 1);

impl Factor for KnotTime {
    const TANGENT_DIM: usize = 3;
    /// `(t_{k+1} − t_k − s_k Δt_p) / scale`.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        let (t0, t1) = (x.scalar(self.t[0])?, x.scalar(self.t[1])?);
        r[0] = (t1 - t0 - x.scalar(self.duration)? * self.share) / self.scale;
        Ok(())
    }
}

/// Air conservation between knots (thesis Eq. 5.14 with the flow integral written as the
/// muscles' mass gain): keys `(m_{s,k}, m_{s,k+1}, m_{1,k}, m_{1,k+1}, …)`. With no venting, the
/// tank loses exactly what the muscles gain, whatever valve model fills them
/// ([`super::ValveStepMass`]).
///
/// `r = (m_{s,k+1} − m_{s,k} + Σᵢ (m_{i,k+1} − m_{i,k})) / scale`.
#[derive(Debug, Clone)]
pub struct AirConservation {
    keys: Vec<Key>,
    tank: [ScalarKey; 2],
    muscles: Vec<[ScalarKey; 2]>,
    scale: f64,
    noise: Noise,
}

impl AirConservation {
    /// Tank masses at knots k, k+1 and each muscle's (at least one) masses there; 1-D noise.
    pub fn new(tank: [ScalarKey; 2], muscles: &[[ScalarKey; 2]], noise: Noise) -> Result<Self, GraphError> {
        check_noise("air_conservation", &noise, 1)?;
        if muscles.is_empty() {
            return Err(GraphError::InvalidParameter {
                factor: "air_conservation",
                reason: "needs the air mass of at least one muscle".into(),
            });
        }
        let mut keys: Vec<Key> = vec![tank[0].into(), tank[1].into()];
        for m in muscles {
            keys.push(m[0].into());
            keys.push(m[1].into());
        }
        Ok(Self {
            keys,
            tank,
            muscles: muscles.to_vec(),
            scale: 1.0,
            noise,
        })
    }

    /// Divide the residual by `scale` (kg, finite, > 0; e.g. 1e-6 for mg).
    pub fn with_scale(mut self, scale: f64) -> Result<Self, GraphError> {
        require_positive("air_conservation", "scale", scale)?;
        self.scale = scale;
        Ok(self)
    }
}

factor_base!(AirConservation, "air_conservation", 1);

impl Factor for AirConservation {
    const TANGENT_DIM: usize = 0;
    /// `(m_{s,k+1} − m_{s,k} + Σᵢ (m_{i,k+1} − m_{i,k})) / scale`.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        let mut out = x.scalar(self.tank[1])? - x.scalar(self.tank[0])?;
        for m in &self.muscles {
            out += x.scalar(m[1])? - x.scalar(m[0])?;
        }
        r[0] = out / self.scale;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::actuation::{ActuatorOutput, Switching, actuation_update};
    use crate::plan::factors::test_util::{Lcg, robot};
    use crate::plan::graph::{Linearize, Values, assert_jacobians_match_fd};
    use crate::pneumatics::ValveSchedule;

    /// Trapezoid-integrate the simulator over one phase (the tank by its outflows, each muscle
    /// by its net mass rate); with no venting the knot times and the air masses then satisfy
    /// [`KnotTime`] and [`AirConservation`] to round-off.
    #[test]
    fn simulated_phase_satisfies_knot_time_and_air_conservation() {
        let mut act = robot();
        for a in &mut act.actuators {
            a.valve = ValveSchedule::window(0.005, 0.08).unwrap();
        }
        let n = act.actuators.len();
        let (duration, steps) = (0.12, 60);
        let h = duration / steps as f64;
        let q = vec![0.0; n];
        let mut out = vec![ActuatorOutput::default(); n];
        // Knot k state and rates.
        let mut tank = act.initial_tank_mass();
        let mut m: Vec<f64> = (0..n).map(|i| act.initial_muscle_mass(i)).collect();
        let mut t = 0.0;
        actuation_update(&act, t, Switching::Sigmoid, tank, &m, &q, &q, &q, &mut out);
        let mut prev: Vec<ActuatorOutput> = out.clone();
        let mut max_r: f64 = 0.0;
        for _ in 0..steps {
            // Heun's predictor, then a fixed-point corrector to make the trapezoid rule exact.
            let (t1, mut tank1, mut m1) = (t + h, tank, m.clone());
            for _ in 0..60 {
                actuation_update(&act, t1, Switching::Sigmoid, tank1, &m1, &q, &q, &q, &mut out);
                let into: Vec<f64> = (0..n).map(|i| prev[i].flow_from_tank + out[i].flow_from_tank).collect();
                tank1 = tank - 0.5 * h * into.iter().sum::<f64>();
                for i in 0..n {
                    m1[i] = m[i] + 0.5 * h * (prev[i].mass_rate + out[i].mass_rate);
                }
            }
            actuation_update(&act, t1, Switching::Sigmoid, tank1, &m1, &q, &q, &q, &mut out);
            let mut v = Values::new();
            let dur = v.add_scalar(duration);
            let tk = [v.add_scalar(t), v.add_scalar(t1)];
            let tanks = [v.add_scalar(tank), v.add_scalar(tank1)];
            let masses: Vec<[ScalarKey; 2]> = (0..n).map(|i| [v.add_scalar(m[i]), v.add_scalar(m1[i])]).collect();
            let ac = AirConservation::new(tanks, &masses, Noise::constraint(1)).unwrap();
            let factors: Vec<Box<dyn Linearize>> = vec![
                Box::new(ac.with_scale(1e-6).unwrap()),
                Box::new(KnotTime::new(tk, dur, steps, Noise::constraint(1)).unwrap()),
            ];
            for f in &factors {
                let mut r = [0.0];
                f.evaluate(&v, &mut r).unwrap();
                max_r = max_r.max(r[0].abs());
                assert_jacobians_match_fd(f.as_ref(), &v, 1e-6);
            }
            (t, tank, m) = (t1, tank1, m1);
            prev.clone_from(&out);
        }
        // Residuals in mg (masses ~0.1–4 g) and s: round-off only.
        assert!(max_r < 1e-9, "largest residual {max_r}");
        assert!(m[0] > 2.0 * act.initial_muscle_mass(0), "the muscles inflated");
    }

    #[test]
    fn random_points_and_bad_construction() {
        let mut rng = Lcg::new(21);
        for _ in 0..20 {
            let mut v = Values::new();
            let k: Vec<ScalarKey> = (0..7).map(|_| v.add_scalar(rng.range(-2.0, 2.0))).collect();
            let kt = KnotTime::new([k[5], k[6]], k[4], 4, Noise::unit(1)).unwrap();
            assert_jacobians_match_fd(&kt, &v, 1e-8);
            let ac = AirConservation::new([k[0], k[1]], &[[k[2], k[3]], [k[5], k[6]]], Noise::unit(1)).unwrap();
            assert_jacobians_match_fd(&ac, &v, 1e-8);
            // Moving mass from the tank into a muscle conserves it.
            let mut w = v.clone();
            w.set_scalar(k[1], v.scalar(k[0]).unwrap() - 0.3).unwrap();
            w.set_scalar(k[3], v.scalar(k[2]).unwrap() + 0.1).unwrap();
            w.set_scalar(k[6], v.scalar(k[5]).unwrap() + 0.2).unwrap();
            let mut r = [1.0];
            ac.evaluate(&w, &mut r).unwrap();
            assert!(r[0].abs() < 1e-12, "{}", r[0]);
        }
        let mut v = Values::new();
        let k: Vec<ScalarKey> = (0..5).map(|_| v.add_scalar(0.0)).collect();
        assert!(matches!(
            KnotTime::new([k[0], k[1]], k[4], 0, Noise::unit(1)),
            Err(GraphError::InvalidParameter {
                factor: "knot_time",
                ..
            })
        ));
        assert!(matches!(
            KnotTime::new([k[0], k[1]], k[4], 2, Noise::unit(2)),
            Err(GraphError::DimensionMismatch { .. })
        ));
        assert!(AirConservation::new([k[0], k[1]], &[], Noise::unit(1)).is_err());
        let kt = KnotTime::new([k[0], k[1]], k[4], 1, Noise::unit(1)).unwrap();
        assert!(kt.with_scale(0.0).is_err());
        let ac = AirConservation::new([k[0], k[1]], &[[k[2], k[3]]], Noise::unit(1)).unwrap();
        assert!(ac.with_scale(f64::NAN).is_err());
    }
}
