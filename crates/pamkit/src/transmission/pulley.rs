//! Constant-radius pulley: the jumping robot's joints in thesis ch. 5.

use super::{TransmissionError, TransmissionState, require_positive};

/// A pulley of fixed radius: moment arm `r`, displacement `r·θ` (the wrap is never exhausted).
#[derive(Debug, Clone, PartialEq)]
pub struct Pulley {
    radius: f64,
}

impl Pulley {
    /// A pulley of radius `radius` (m, finite and > 0).
    pub fn new(radius: f64) -> Result<Self, TransmissionError> {
        require_positive("pulley radius", radius, "m")?;
        Ok(Self { radius })
    }

    /// Radius, m.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// Moment arm `r` and displacement `r·θ` at θ (rad, from the attach pose).
    /// Thesis Eqs. 5.17–5.18 (`r·Δθ = Δs − c`, `τ = f_m·r − c·θ̇`).
    pub fn state(&self, theta: f64) -> TransmissionState {
        TransmissionState {
            moment_arm: self.radius,
            d_moment_arm: 0.0,
            displacement: self.radius * theta,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::transmission::test_support::assert_virtual_work;

    #[test]
    fn pulley_state_is_radius_and_arc() {
        let p = Pulley::new(0.045).unwrap();
        for theta in [-2.0, -0.5, 0.0, 0.7] {
            let s = p.state(theta);
            assert_eq!(s.moment_arm, 0.045);
            assert_eq!(s.d_moment_arm, 0.0);
            assert!((s.displacement - 0.045 * theta).abs() < 1e-15);
        }
    }

    #[test]
    fn pulley_satisfies_virtual_work() {
        let p = Pulley::new(0.03).unwrap();
        for k in -20..=5 {
            assert_virtual_work(|t| p.state(t), 0.1 * k as f64, "pulley");
        }
    }

    #[test]
    fn pulley_rejects_bad_radius() {
        for r in [0.0, -0.02, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                Pulley::new(r),
                Err(TransmissionError::Parameter {
                    name: "pulley radius",
                    ..
                })
            ));
        }
    }
}
