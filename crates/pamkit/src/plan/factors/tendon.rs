//! The series tendon (thesis Eq. 5.17 with Hooke's law; Eq. 6.12): the joint's path
//! displacement, the muscle contraction and the tendon force, with the conventions of
//! [`crate::muscle::tendon_balance`] and [`crate::transmission`]:
//!
//! - θ = s·(q − q_attach) is the transmission angle of joint angle q (θ > 0 stretches the
//!   muscle; [`crate::actuation::Actuator::transmission_angle`]);
//! - u(θ) is the transmission's path lengthening (pulley: r·θ, thesis Eq. 5.17's r·Δθ; cam,
//!   lever: their exact geometry);
//! - the tendon stretch is Δs = u + c (Eq. 5.17: r·Δθ = Δs − c) and it pulls `k·Δs` when taut,
//!   nothing when slack (Δs ≤ 0).
//!
//! [`TendonFactor`] is the two combined (keys F, c, q): the stretch Δs that Fig. 5.4 draws as
//! its own node is eliminated.

use super::kinematics::kinematics;
use super::require_positive;
use crate::actuation::Actuator;
use crate::plan::graph::factor_base;
use crate::plan::graph::factors::check_noise;
use crate::plan::graph::scalar::c as lift;
use crate::plan::graph::{AdScalar, Factor, GraphError, Inputs, Key, Noise, ScalarKey};
use crate::transmission::Transmission;

/// Check the tendon stiffness, attach angle and stretch sign of an actuator.
fn check_actuator(factor: &'static str, actuator: &Actuator) -> Result<(), GraphError> {
    require_positive(factor, "tendon stiffness", actuator.tendon_stiffness)?;
    super::require_finite(factor, "attach angle", actuator.attach_angle)?;
    if actuator.stretch_sign.abs() != 1.0 {
        return Err(GraphError::InvalidParameter {
            factor,
            reason: format!("stretch sign = {} must be +1 or −1", actuator.stretch_sign),
        });
    }
    Ok(())
}

/// Tendon factor (thesis Eq. 5.17 + Hooke's law, Fig. 5.4): keys `(F, c, q)` — muscle (=
/// tendon) force (N), muscle contraction (m) and the joint angle (rad).
///
/// `r = F − k·max(u(θ) + c, 0)`, θ = s·(q − q_attach), in N. Together with
/// [`super::MuscleForceFactor`] (and the muscle's volume and gas factors) its zero is the
/// simulator's muscle–tendon balance, slack states included (F = 0 with Δs ≤ 0).
#[derive(Debug, Clone)]
pub struct TendonFactor {
    keys: [Key; 3],
    force: ScalarKey,
    contraction: ScalarKey,
    angle: ScalarKey,
    stiffness: f64,
    stretch_sign: f64,
    attach_angle: f64,
    transmission: Transmission,
    noise: Noise,
}

impl TendonFactor {
    /// The tendon of `actuator` (its stiffness, transmission, stretch sign and attach angle); 1-D noise.
    pub fn new(
        force: ScalarKey,
        contraction: ScalarKey,
        angle: ScalarKey,
        actuator: &Actuator,
        noise: Noise,
    ) -> Result<Self, GraphError> {
        check_noise("tendon", &noise, 1)?;
        check_actuator("tendon", actuator)?;
        Ok(Self {
            keys: [force.into(), contraction.into(), angle.into()],
            force,
            contraction,
            angle,
            stiffness: actuator.tendon_stiffness,
            stretch_sign: actuator.stretch_sign,
            attach_angle: actuator.attach_angle,
            transmission: actuator.transmission.clone(),
            noise,
        })
    }
}

factor_base!(TendonFactor, "tendon", 1);

impl Factor for TendonFactor {
    const TANGENT_DIM: usize = 3;
    /// `F − k·max(u(θ) + c, 0)`.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        let theta = (x.scalar(self.angle)? - self.attach_angle) * self.stretch_sign;
        let u = kinematics(&self.transmission, theta).displacement;
        r[0] = x.scalar(self.force)? - tendon_pull(u + x.scalar(self.contraction)?, self.stiffness);
        Ok(())
    }
}

/// Hooke's law for a tendon that only pulls: `k·Δs` when taut (Δs > 0), else 0, N.
pub(super) fn tendon_pull<T: AdScalar>(stretch: T, stiffness: f64) -> T {
    if stretch.re() > 0.0 {
        stretch * stiffness
    } else {
        lift(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::factors::test_util::{Lcg, assert_jacobians_with_step, robot, sim_point, transmissions};
    use crate::plan::graph::{Linearize, Values};

    #[test]
    fn zero_on_simulated_states_with_every_transmission() {
        let mut rng = Lcg::new(61);
        let (mut taut, mut slack) = (0, 0);
        for tr in transmissions() {
            let mut act = robot();
            for a in &mut act.actuators {
                a.transmission = tr.clone();
                a.attach_angle = rng.range(-0.5, 0.5);
            }
            for _ in 0..25 {
                let s = sim_point(&act, &mut rng);
                for (i, o) in s.out.iter().enumerate() {
                    let b = &o.balance;
                    if b.taut {
                        taut += 1
                    } else {
                        slack += 1
                    }
                    let mut v = Values::new();
                    let k = [b.force, b.contraction, s.q[i]].map(|x| v.add_scalar(x));
                    let f = TendonFactor::new(k[0], k[1], k[2], &s.act.actuators[i], Noise::constraint(1)).unwrap();
                    let mut r = [0.0];
                    f.evaluate(&v, &mut r).unwrap();
                    // u is reproduced to 1e-12 m (cam and lever up to round-off): k·1e-12 m.
                    assert!(
                        r[0].abs() <= 1e-12 * b.force + 1e-8,
                        "{tr:?} actuator {i}: r = {}",
                        r[0]
                    );
                    if b.stretch.abs() > 1e-6 {
                        assert_jacobians_with_step(&f, &v, 1e-8, 1e-5);
                    }
                }
            }
        }
        assert!(taut > 100 && slack > 20, "taut {taut}, slack {slack}");
    }

    #[test]
    fn degenerate_and_bad_construction() {
        let act = robot();
        let mut v = Values::new();
        let k = [0.0, 0.0, act.actuators[0].attach_angle].map(|x| v.add_scalar(x));
        let f = TendonFactor::new(k[0], k[1], k[2], &act.actuators[0], Noise::unit(1)).unwrap();
        let (mut r, mut j) = ([0.0], [0.0; 3]);
        f.linearize(&v, &mut r, &mut j).unwrap();
        assert!(r[0] == 0.0 && j.iter().all(|x| x.is_finite()));
        let mut bad = act.actuators[0].clone();
        bad.tendon_stiffness = 0.0;
        assert!(matches!(
            TendonFactor::new(k[0], k[1], k[2], &bad, Noise::unit(1)),
            Err(GraphError::InvalidParameter { factor: "tendon", .. })
        ));
        assert!(TendonFactor::new(k[0], k[1], k[2], &act.actuators[0], Noise::unit(2)).is_err());
    }
}
