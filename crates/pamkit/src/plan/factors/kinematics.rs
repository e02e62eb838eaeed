//! Transmission kinematics generic over the scalar: the moment arm `a(θ)` and path
//! displacement `u(θ)` of [`Transmission::state`] (thesis Eq. 5.17 generalised; §6.1–6.2).
//!
//! The pulley and lever are closed forms. The linear cam's leaving point φ*(θ) is the root of
//! its tangency condition, solved in `f64` at the real part of θ by [`LinearCam::contact`]; the
//! generic part then evaluates the path with φ held at φ*. That is exact to first order (all a
//! dual number carries): the displacement is stationary in φ at the tangent point (Eq. 6.11,
//! `∂L/∂φ = 0`) and the moment arm — the distance from the joint to the muscle line — does not
//! change as the leaving point slides along that line; at the profile clamps φ is constant.

use crate::plan::graph::AdScalar;
use crate::plan::graph::scalar::c as lift;
use crate::transmission::{Lever, LinearCam, Transmission, cam_profile_length};

/// Moment arm (m) and displacement (m) at transmission angle θ (rad, from the attach pose).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Kinematics<T> {
    pub arm: T,
    pub displacement: T,
}

/// [`Transmission::state`]'s moment arm and displacement, generic in θ.
pub(crate) fn kinematics<T: AdScalar>(tr: &Transmission, theta: T) -> Kinematics<T> {
    match tr {
        Transmission::Pulley(p) => Kinematics {
            arm: lift(p.radius()),
            displacement: theta * p.radius(),
        },
        Transmission::Lever(l) => lever(l, theta),
        Transmission::Cam(c) => cam(c, theta),
    }
}

/// The lever of thesis §6.1: `a = b·D·cos(α − q)/L`, `u = L − L(0)`.
fn lever<T: AdScalar>(l: &Lever, theta: T) -> Kinematics<T> {
    let (b, d) = (l.length(), l.anchor_distance());
    let (s, c) = (lift::<T>(l.mounting_angle() - l.attach_flexion()) - theta).sin_cos();
    let (bc, bs) = (c * b, s * b - d);
    let len = (bc * bc + bs * bs).sqrt();
    Kinematics {
        arm: c * (b * d) / len,
        displacement: len - l.attach_length(),
    }
}

/// The linear cam of thesis §6.2.1 with the leaving point held at its `f64` solution.
fn cam<T: AdScalar>(cam: &LinearCam, theta: T) -> Kinematics<T> {
    let phi = cam.contact(theta.re()).phi;
    let d = cam.link_length();
    let beta = lift::<T>(cam.beta_attach()) - theta;
    let r = cam.radius(phi);
    let (s, c) = (lift::<T>(phi) - beta).sin_cos();
    let (x, y) = (s * r, c * r);
    let len = ((x + d) * (x + d) + y * y).sqrt();
    Kinematics {
        arm: y * d / len,
        displacement: (len - cam.attach_length()) - cam_profile_length(cam.initial_radius(), cam.slope(), phi),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::factors::test_util::{Lcg, transmissions};
    use num_dual::Dual64;

    #[test]
    fn matches_transmission_state_and_its_derivatives() {
        let mut rng = Lcg::new(51);
        for tr in transmissions() {
            for _ in 0..2000 {
                let theta = rng.range(-4.5, 0.8);
                let s = tr.state(theta);
                let k = kinematics(&tr, Dual64::from_re(theta).derivative());
                let scale = 1e-12;
                assert!((k.displacement.re - s.displacement).abs() <= scale, "{tr:?} θ {theta}");
                assert!((k.arm.re - s.moment_arm).abs() <= scale, "{tr:?} θ {theta}");
                // du/dθ = a (virtual work) and da/dθ = the state's d_moment_arm.
                assert!((k.displacement.eps - s.moment_arm).abs() <= 1e-9, "{tr:?} θ {theta}");
                assert!((k.arm.eps - s.d_moment_arm).abs() <= 1e-9, "{tr:?} θ {theta}");
            }
        }
    }
}
