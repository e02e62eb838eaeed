//! Muscles that span two joints, and joints driven by more than one muscle (issue 19): the
//! bi-articular tendon, whose path lengthening is the sum over its two joints (thesis
//! Eq. 5.17 at each), and a joint's torque as the sum of every muscle span acting on it
//! (thesis Eq. 5.18 per span), as [`crate::actuation::actuation_update`] computes them.

use super::kinematics::kinematics;
use super::require_positive;
use crate::actuation::{Actuator, JointSpan};
use crate::plan::graph::factor_base;
use crate::plan::graph::factors::check_noise;
use crate::plan::graph::scalar::c as lift;
use crate::plan::graph::{AdScalar, Factor, GraphError, Inputs, Key, Noise, ScalarKey};
use crate::transmission::{JointLoads, Transmission};

/// One joint's transmission of a muscle: direction, attach angle and geometry.
#[derive(Debug, Clone)]
struct Span {
    stretch_sign: f64,
    attach_angle: f64,
    transmission: Transmission,
}

impl Span {
    fn new(factor: &'static str, stretch_sign: f64, attach_angle: f64, tr: &Transmission) -> Result<Self, GraphError> {
        super::require_finite(factor, "attach angle", attach_angle)?;
        if stretch_sign.abs() != 1.0 {
            return Err(GraphError::InvalidParameter {
                factor,
                reason: format!("stretch sign = {stretch_sign} must be +1 or −1"),
            });
        }
        Ok(Self {
            stretch_sign,
            attach_angle,
            transmission: tr.clone(),
        })
    }

    /// The transmission angle θ = s·(q − q_attach) at joint angle `q`.
    fn theta<T: AdScalar>(&self, q: T) -> T {
        (q - self.attach_angle) * self.stretch_sign
    }
}

/// Bi-articular tendon factor (thesis Eq. 5.17 summed over two joints + Hooke's law): keys
/// `(F, c, q₁, q₂)` — muscle force (N), contraction (m) and the two joint angles (rad).
///
/// `r = F − k·max(u₁(θ₁) + u₂(θ₂) + c, 0)`, in N; with one joint it is
/// [`super::TendonFactor`].
#[derive(Debug, Clone)]
pub struct BiarticularTendon {
    keys: [Key; 4],
    force: ScalarKey,
    contraction: ScalarKey,
    angles: [ScalarKey; 2],
    stiffness: f64,
    spans: [Span; 2],
    noise: Noise,
}

impl BiarticularTendon {
    /// The tendon of the bi-articular `actuator` (`actuator.second` must be set); 1-D noise.
    pub fn new(
        force: ScalarKey,
        contraction: ScalarKey,
        angles: [ScalarKey; 2],
        actuator: &Actuator,
        noise: Noise,
    ) -> Result<Self, GraphError> {
        const F: &str = "biarticular_tendon";
        check_noise(F, &noise, 1)?;
        require_positive(F, "tendon stiffness", actuator.tendon_stiffness)?;
        let second = actuator.second.as_ref().ok_or_else(|| GraphError::InvalidParameter {
            factor: F,
            reason: format!("actuator {} spans one joint", actuator.name),
        })?;
        Ok(Self {
            keys: [force.into(), contraction.into(), angles[0].into(), angles[1].into()],
            force,
            contraction,
            angles,
            stiffness: actuator.tendon_stiffness,
            spans: [
                Span::new(F, actuator.stretch_sign, actuator.attach_angle, &actuator.transmission)?,
                Span::new(F, second.stretch_sign, second.attach_angle, &second.transmission)?,
            ],
            noise,
        })
    }
}

factor_base!(BiarticularTendon, "biarticular_tendon", 1);

impl Factor for BiarticularTendon {
    const TANGENT_DIM: usize = 4;
    /// `F − k·max(u₁ + u₂ + c, 0)`.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        let mut stretch = x.scalar(self.contraction)?;
        for (span, &key) in self.spans.iter().zip(&self.angles) {
            stretch += kinematics(&span.transmission, span.theta(x.scalar(key)?)).displacement;
        }
        r[0] = x.scalar(self.force)? - super::tendon::tendon_pull(stretch, self.stiffness);
        Ok(())
    }
}

/// One muscle span acting on a joint: its force key, transmission and (for the actuator's
/// first joint) the joint's passive loads.
#[derive(Debug, Clone)]
pub struct TorqueTerm {
    span: Span,
    loads: Option<JointLoads>,
}

impl TorqueTerm {
    /// The term of `actuator` on its first joint, with its damping, spring and stop.
    pub fn first(actuator: &Actuator) -> Result<Self, GraphError> {
        Ok(Self {
            span: Span::new(
                "joint_torque_sum",
                actuator.stretch_sign,
                actuator.attach_angle,
                &actuator.transmission,
            )?,
            loads: Some(actuator.loads),
        })
    }

    /// The term of a bi-articular muscle on its second joint (no passive loads).
    pub fn second(span: &JointSpan) -> Result<Self, GraphError> {
        Ok(Self {
            span: Span::new(
                "joint_torque_sum",
                span.stretch_sign,
                span.attach_angle,
                &span.transmission,
            )?,
            loads: None,
        })
    }
}

/// Joint-torque sum factor (thesis Eq. 5.18 per muscle span): keys `(τ, q, q̇, F₁, …, Fₙ)` —
/// the joint's torque (N·m, joint convention), angle, rate and the tension of each muscle
/// acting on it.
///
/// `r = τ − Σᵢ (−sᵢ·aᵢ(θᵢ)·Fᵢ + τ_passive,i(q, q̇))`, in N·m; only first-joint terms carry
/// the passive torque (damping, spring and stop). With one first-joint term it is [`super::JointTorque`].
#[derive(Debug, Clone)]
pub struct JointTorqueSum {
    keys: Vec<Key>,
    torque: ScalarKey,
    angle: ScalarKey,
    rate: ScalarKey,
    terms: Vec<(ScalarKey, TorqueTerm)>,
    noise: Noise,
}

impl JointTorqueSum {
    /// The torque of joint (`angle`, `rate`) from each `(force, term)`; 1-D noise.
    pub fn new(
        torque: ScalarKey,
        angle: ScalarKey,
        rate: ScalarKey,
        terms: Vec<(ScalarKey, TorqueTerm)>,
        noise: Noise,
    ) -> Result<Self, GraphError> {
        check_noise("joint_torque_sum", &noise, 1)?;
        if terms.is_empty() {
            return Err(GraphError::InvalidParameter {
                factor: "joint_torque_sum",
                reason: "no muscle acts on the joint".into(),
            });
        }
        let mut keys = vec![torque.into(), angle.into(), rate.into()];
        keys.extend(terms.iter().map(|(f, _)| Key::from(*f)));
        Ok(Self {
            keys,
            torque,
            angle,
            rate,
            terms,
            noise,
        })
    }
}

factor_base!(JointTorqueSum, "joint_torque_sum", 1);

impl Factor for JointTorqueSum {
    const TANGENT_DIM: usize = 0;
    /// `τ − Σ (−s·a(θ)·F + τ_passive(q, q̇))`.
    fn residual<T: AdScalar>(&self, x: &Inputs<'_, T>, r: &mut [T]) -> Result<(), GraphError> {
        let q = x.scalar(self.angle)?;
        let qd = x.scalar(self.rate)?;
        let mut tau = lift::<T>(0.0);
        for (force, term) in &self.terms {
            let s = term.span.stretch_sign;
            let arm = kinematics(&term.span.transmission, term.span.theta(q)).arm;
            tau -= arm * x.scalar(*force)? * s;
            if let Some(l) = &term.loads {
                tau = super::joint_torque::with_passive_torque(tau, l, q, qd, s);
            }
        }
        r[0] = x.scalar(self.torque)? - tau;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::actuation::{ActuatorOutput, Switching, actuation_update};
    use crate::description::actuation::{JUMPING_BIARTICULAR_ACTUATION, parse_actuation};
    use crate::plan::factors::test_util::{Lcg, assert_jacobians_with_step, transmissions};
    use crate::plan::graph::{Linearize, Values};
    use crate::pneumatics::ValveSchedule;

    /// The bi-articular robot's actuation at a random state: joint angles per joint
    /// (knee_r, hip_r, hip_l, knee_l), rates, and the outputs.
    fn point(
        tr: &Transmission,
        rng: &mut Lcg,
    ) -> (crate::actuation::Actuation, [f64; 4], [f64; 4], Vec<ActuatorOutput>) {
        let mut act = parse_actuation(JUMPING_BIARTICULAR_ACTUATION, "bi").unwrap();
        let names = ["knee_r", "hip_r", "hip_l", "knee_l"];
        let (mut q, mut qd) = ([0.0; 4], [0.0; 4]);
        for k in 0..4 {
            q[k] = rng.range(-1.2, 2.0);
            qd[k] = rng.range(-10.0, 10.0);
        }
        let joint = |n: &str| names.iter().position(|j| *j == n).unwrap();
        let mut qa = Vec::new();
        let mut qda = Vec::new();
        let mut q2 = Vec::new();
        for a in &mut act.actuators {
            a.attach_angle = rng.range(-0.5, 0.5);
            a.loads.spring_engage_angle = rng.range(-0.6, 0.1);
            a.valve = ValveSchedule::window(0.0, 0.1).unwrap();
            if let Some(s) = a.second.as_mut() {
                s.transmission = tr.clone();
                s.attach_angle = rng.range(-0.5, 0.5);
                q2.push(q[joint(&s.joint)]);
            } else {
                q2.push(0.0);
            }
            qa.push(q[joint(&a.joint)]);
            qda.push(qd[joint(&a.joint)]);
        }
        let m: Vec<f64> = act
            .actuators
            .iter()
            .map(|a| {
                act.gas
                    .mass(act.gas.atmosphere + rng.range(0.0, 4e5), a.muscle.volume(0.02).0)
            })
            .collect();
        let mut out = vec![ActuatorOutput::default(); act.actuators.len()];
        let tank = act.initial_tank_mass();
        actuation_update(&act, 0.05, Switching::Sigmoid, tank, &m, &qa, &qda, &q2, &mut out);
        (act, q, qd, out)
    }

    #[test]
    fn zero_on_simulated_states_and_exact_jacobians() {
        let mut rng = Lcg::new(191);
        let names = ["knee_r", "hip_r", "hip_l", "knee_l"];
        let mut taut = 0;
        for tr in transmissions() {
            for _ in 0..20 {
                let (act, q, qd, out) = point(&tr, &mut rng);
                for (i, a) in act.actuators.iter().enumerate() {
                    let Some(s) = &a.second else { continue };
                    let b = &out[i].balance;
                    let j1 = names.iter().position(|n| *n == a.joint).unwrap();
                    let j2 = names.iter().position(|n| *n == s.joint).unwrap();
                    let mut v = Values::new();
                    let k = [b.force, b.contraction, q[j1], q[j2]].map(|x| v.add_scalar(x));
                    let f = BiarticularTendon::new(k[0], k[1], [k[2], k[3]], a, Noise::constraint(1)).unwrap();
                    let mut r = [0.0];
                    f.evaluate(&v, &mut r).unwrap();
                    assert!(r[0].abs() <= 1e-12 * b.force + 1e-8, "{tr:?} {}: r = {}", a.name, r[0]);
                    if b.stretch.abs() > 1e-6 {
                        taut += 1;
                        assert_jacobians_with_step(&f, &v, 1e-8, 1e-5);
                    }
                }
                // Each joint's torque: every actuator's first-joint torque there plus every
                // bi-articular muscle's second-joint torque there.
                for (j, name) in names.iter().enumerate() {
                    let mut v = Values::new();
                    let (tau, qk, qdk) = (v.add_scalar(0.0), v.add_scalar(q[j]), v.add_scalar(qd[j]));
                    let mut terms = Vec::new();
                    let mut total = 0.0;
                    for (i, a) in act.actuators.iter().enumerate() {
                        if a.joint == *name {
                            terms.push((v.add_scalar(out[i].balance.force), TorqueTerm::first(a).unwrap()));
                            total += out[i].joint_torque;
                        }
                        if let Some(s) = a.second.as_ref().filter(|s| s.joint == *name) {
                            terms.push((v.add_scalar(out[i].balance.force), TorqueTerm::second(s).unwrap()));
                            total += out[i].second_joint_torque;
                        }
                    }
                    assert_eq!(terms.len(), 2, "{name}: a mono-articular muscle and a bi-articular one");
                    v.set_scalar(tau, total).unwrap();
                    let f = JointTorqueSum::new(tau, qk, qdk, terms, Noise::constraint(1)).unwrap();
                    let mut r = [0.0];
                    f.evaluate(&v, &mut r).unwrap();
                    assert!(
                        r[0].abs() <= 1e-12 * total.abs().max(1.0),
                        "{tr:?} {name}: r = {}",
                        r[0]
                    );
                    assert_jacobians_with_step(&f, &v, 1e-7, 1e-6);
                }
            }
        }
        assert!(taut > 40, "only {taut} taut bi-articular tendons");
    }

    #[test]
    fn bad_construction_is_an_error() {
        let act = parse_actuation(JUMPING_BIARTICULAR_ACTUATION, "bi").unwrap();
        let mut v = Values::new();
        let k = [0.0; 4].map(|x| v.add_scalar(x));
        assert!(BiarticularTendon::new(k[0], k[1], [k[2], k[3]], &act.actuators[0], Noise::unit(1)).is_err());
        assert!(BiarticularTendon::new(k[0], k[1], [k[2], k[3]], &act.actuators[4], Noise::unit(2)).is_err());
        assert!(JointTorqueSum::new(k[0], k[1], k[2], Vec::new(), Noise::unit(1)).is_err());
    }
}
