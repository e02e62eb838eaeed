//! Muscle air volume as a function of contraction (thesis Eq. 4.15, Table 4.1; Eq. 4.3), the
//! generic twin of [`crate::muscle::Muscle::volume`]: the polynomial held at its value beyond
//! `valid_to`, continued with its slope at 0 for a stretched muscle (floored at 10 % of V(0)),
//! or the ideal McKibben cylinder; scaled by the muscle's `length_scale` and plus the supply
//! tube's dead volume.

use super::{VOLUME_UNIT, require_positive};
use crate::muscle::{McKibben, Muscle, MuscleVolume};
use crate::plan::graph::factor_base;
use crate::plan::graph::factors::check_noise;
use crate::plan::graph::scalar::c as lift;
use crate::plan::graph::{AdScalar, Factor, GraphError, Inputs, Key, Noise, ScalarKey};
use std::f64::consts::PI;

/// Polynomial `Σ βₖ xᵏ` by Horner's rule, as the simulator evaluates it.
fn horner<T: AdScalar>(coeffs: &[f64], x: T) -> T {
    let mut v = lift::<T>(0.0);
    for &b in coeffs.iter().rev() {
        v = v * x + b;
    }
    v
}

/// f64 value and slope of the polynomial (the simulator's closure).
fn horner_f64(coeffs: &[f64], x: f64) -> (f64, f64) {
    let (mut v, mut d) = (0.0, 0.0);
    for &b in coeffs.iter().rev() {
        d = d * x + v;
        v = v * x + b;
    }
    (v, d)
}

/// Volume of the nominal-length model at contraction `c` (m), m³ ([`MuscleVolume::volume`]).
fn model_volume<T: AdScalar>(model: &MuscleVolume, c: T) -> T {
    match model {
        MuscleVolume::Polynomial { coeffs, valid_to } => {
            if c.re() > *valid_to {
                lift(horner_f64(coeffs, *valid_to).0)
            } else if c.re() < 0.0 {
                let (v0, d0) = horner_f64(coeffs, 0.0);
                let v = c * d0 + v0;
                if v.re() > 0.1 * v0 { v } else { lift(0.1 * v0) }
            } else {
                horner(coeffs, c)
            }
        }
        MuscleVolume::McKibben(m) => mckibben_volume(m, c),
    }
}

/// Ideal McKibben volume (thesis Eq. 4.3), m³.
fn mckibben_volume<T: AdScalar>(m: &McKibben, c: T) -> T {
    let (b, n) = (m.thread_length, m.turns);
    let l = lift::<T>(m.rest_length) - c;
    let k = 4.0 * PI * n * n;
    (l * (b * b) - l * l * l) / k
}

/// Total air volume (muscle + dead volume) at contraction `c` (m), m³: the generic
/// [`Muscle::volume`] (length scaling `V_s(c) = s·V(c/s)`).
pub fn muscle_volume<T: AdScalar>(muscle: &Muscle, c: T) -> T {
    let s = muscle.length_scale;
    model_volume(&muscle.volume, c / s) * s + muscle.dead_volume
}

/// Muscle volume factor (thesis Eq. 4.15 with pamkit's continuation, Table 4.1): keys `(V, c)`
/// — total air volume (m³, muscle plus dead volume) and contraction (m).
///
/// `r = (V − V_m(c) − V_dead) / 1 cm³`, in cm³.
#[derive(Debug, Clone)]
pub struct MuscleVolumeFactor {
    keys: [Key; 2],
    volume: ScalarKey,
    contraction: ScalarKey,
    muscle: Muscle,
    noise: Noise,
}

impl MuscleVolumeFactor {
    /// The volume of `muscle`; 1-D noise.
    pub fn new(volume: ScalarKey, contraction: ScalarKey, muscle: &Muscle, noise: Noise) -> Result<Self, GraphError> {
        check_noise("muscle_volume", &noise, 1)?;
        require_positive("muscle_volume", "length scale", muscle.length_scale)?;
        if !(muscle.dead_volume.is_finite() && muscle.dead_volume >= 0.0) {
            return Err(GraphError::InvalidParameter {
                factor: "muscle_volume",
                reason: format!("dead volume = {} m³ must be finite and ≥ 0", muscle.dead_volume),
            });
        }
        Ok(Self {
            keys: [volume.into(), contraction.into()],
            volume,
            contraction,
            muscle: muscle.clone(),
            noise,
        })
    }
}

factor_base!(MuscleVolumeFactor, "muscle_volume", 1);

impl Factor for MuscleVolumeFactor {
    const TANGENT_DIM: usize = 2;
    /// `(V − V(c)) / 1 cm³`.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        let v = x.scalar(self.volume)?;
        let model = muscle_volume(&self.muscle, x.scalar(self.contraction)?);
        r[0] = (v - model) / VOLUME_UNIT;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::factors::test_util::{Lcg, assert_jacobians_with_step, robot, sim_point};
    use crate::plan::graph::{Linearize, Values};
    use num_dual::Dual64;

    fn muscles() -> Vec<Muscle> {
        let mesh = Muscle::mesh_reference();
        let long = Muscle {
            length_scale: 2.5,
            ..mesh.clone()
        };
        let mck = Muscle {
            volume: MuscleVolume::McKibben(McKibben {
                thread_length: 0.25,
                turns: 3.0,
                rest_length: 0.21,
            }),
            ..mesh.clone()
        };
        vec![mesh, long, mck]
    }

    #[test]
    fn matches_muscle_volume_everywhere_including_its_continuations() {
        let mut rng = Lcg::new(31);
        for m in muscles() {
            for _ in 0..3000 {
                let c = rng.range(-0.1, 0.25);
                let (v, dv) = m.volume(c);
                assert!((muscle_volume(&m, c) - v).abs() <= 1e-15 * v.abs(), "c {c}");
                // The dual derivative is the simulator's dV/dc (the nominal model's slope, as
                // `Muscle::volume` reports it) wherever that is continuous.
                let d = muscle_volume(&m, Dual64::from_re(c).derivative());
                assert!(
                    (d.eps - dv).abs() <= 1e-12 * dv.abs().max(1e-6),
                    "c {c}: {} vs {dv}",
                    d.eps
                );
            }
        }
    }

    #[test]
    fn zero_on_simulated_states_and_jacobians_match() {
        let act = robot();
        let mut rng = Lcg::new(32);
        for _ in 0..40 {
            let s = sim_point(&act, &mut rng);
            for (i, o) in s.out.iter().enumerate() {
                let mut v = Values::new();
                let (vk, ck) = (v.add_scalar(o.balance.volume), v.add_scalar(o.balance.contraction));
                let f = MuscleVolumeFactor::new(vk, ck, &act.actuators[i].muscle, Noise::constraint(1)).unwrap();
                let mut r = [0.0];
                f.evaluate(&v, &mut r).unwrap();
                assert!(r[0].abs() <= 1e-13 * o.balance.volume / VOLUME_UNIT, "{}", r[0]);
            }
        }
        for m in muscles() {
            for _ in 0..40 {
                let c = rng.range(-0.1, 0.25);
                let mut v = Values::new();
                let (vk, ck) = (v.add_scalar(rng.range(0.0, 2e-4)), v.add_scalar(c));
                let f = MuscleVolumeFactor::new(vk, ck, &m, Noise::unit(1)).unwrap();
                assert_jacobians_with_step(&f, &v, 1e-9, 1e-5);
            }
        }
    }

    #[test]
    fn degenerate_and_bad_construction() {
        let m = Muscle::mesh_reference();
        let mut v = Values::new();
        let (vk, ck) = (v.add_scalar(0.0), v.add_scalar(-1e6));
        let f = MuscleVolumeFactor::new(vk, ck, &m, Noise::unit(1)).unwrap();
        let (mut r, mut j) = ([0.0], [0.0; 2]);
        f.linearize(&v, &mut r, &mut j).unwrap();
        assert!(r[0].is_finite() && j.iter().all(|x| x.is_finite()));
        let bad = Muscle {
            length_scale: 0.0,
            ..m.clone()
        };
        assert!(matches!(
            MuscleVolumeFactor::new(vk, ck, &bad, Noise::unit(1)),
            Err(GraphError::InvalidParameter { .. })
        ));
        assert!(MuscleVolumeFactor::new(vk, ck, &m, Noise::unit(2)).is_err());
    }
}
