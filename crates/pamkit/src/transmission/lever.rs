//! Rigid lever arm driven by a muscle from the other link: the knee exoskeleton of thesis §6.1
//! (Fig. 6.4), whose lever length and mounting angle shape the torque–angle curve.
//!
//! # Geometry (sagittal plane, knee at the origin, anterior +x, up +y at full extension)
//!
//! ```text
//!          thigh
//!            |
//!            o A   muscle anchor on the thigh axis, D above the knee
//!            |\
//!            | \   muscle (a knee extensor): flexion stretches it
//!            |  \
//!     knee   O---o T   lever tip: length b, fixed to the shank at α above the
//!            |         anterior horizontal when the knee is fully extended
//!          shank          anterior →
//! ```
//!
//! Knee flexion `q` turns the shank (and lever) clockwise in this picture, so the tip is
//! `T = b·(cos(α − q), sin(α − q))`, A = (0, D). The lever is perpendicular to the thigh at
//! `q = α` (peak moment arm `b·D/√(b² + D²)`); the thesis' chosen α = 0 puts it at full extension.
//! The transmission angle is `θ = q − q_attach` (the muscle is attached taut at zero contraction at
//! flexion `q_attach`, 90° for the exoskeleton so the wearer can sit); moment arm =
//! `dL/dθ = b·D·cos(α − q)/L` with `L = |T − A|`, the signed perpendicular distance from the
//! knee to the muscle line (negative once the lever has turned past the line through the knee).

use nalgebra::Vector2;
use std::f64::consts::FRAC_PI_2;

use super::{TransmissionError, TransmissionState, require_finite, require_positive};

/// A lever of length b at mounting angle α on the driven link, pulled by a muscle anchored at
/// distance D from the joint on the other link's axis (thesis §6.1; geometry in the module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct Lever {
    length: f64,
    mounting_angle: f64,
    anchor_distance: f64,
    attach_flexion: f64,
    attach_length: f64,
}

impl Lever {
    /// A lever of `length` b (m, > 0) at `mounting_angle` α (rad, above the anterior horizontal
    /// at full extension), muscle anchored at `anchor_distance` D (m, > b), attached taut at
    /// flexion `attach_flexion` (rad).
    pub fn new(
        length: f64,
        mounting_angle: f64,
        anchor_distance: f64,
        attach_flexion: f64,
    ) -> Result<Self, TransmissionError> {
        require_positive("lever length b", length, "m")?;
        require_finite("lever mounting angle α", mounting_angle, "rad")?;
        require_positive("lever anchor distance D", anchor_distance, "m")?;
        require_finite("lever attach flexion", attach_flexion, "rad")?;
        if anchor_distance <= length {
            return Err(TransmissionError::AnchorWithinLever {
                anchor_distance,
                lever_length: length,
            });
        }
        let mut lever = Self {
            length,
            mounting_angle,
            anchor_distance,
            attach_flexion,
            attach_length: 0.0,
        };
        lever.attach_length = lever.muscle_length(0.0);
        Ok(lever)
    }

    /// The thesis' knee exoskeleton lever (§6.1): b = 5 cm at α = 0°, attached at 90° flexion.
    /// The anchor distance D = 0.3 m is an assumption (the thesis does not print it): a
    /// thigh-length frame, with D ≫ b so the muscle runs roughly along the thigh.
    pub fn knee_exoskeleton() -> Self {
        let (b, d) = (0.05, 0.3);
        Self {
            length: b,
            mounting_angle: 0.0,
            anchor_distance: d,
            attach_flexion: FRAC_PI_2,
            attach_length: d + b,
        }
    }

    /// Lever length b, m.
    pub fn length(&self) -> f64 {
        self.length
    }

    /// Mounting angle α, rad: the lever's angle above the anterior horizontal at full extension.
    pub fn mounting_angle(&self) -> f64 {
        self.mounting_angle
    }

    /// Anchor distance D from the joint, m.
    pub fn anchor_distance(&self) -> f64 {
        self.anchor_distance
    }

    /// Joint flexion at which the muscle is attached (θ = 0), rad.
    pub fn attach_flexion(&self) -> f64 {
        self.attach_flexion
    }

    /// Free muscle length at the attach pose θ = 0, m (the displacement's reference).
    pub(crate) fn attach_length(&self) -> f64 {
        self.attach_length
    }

    /// Lever tip at θ (rad, from the attach pose) in the joint frame of the module doc, m.
    pub fn tip(&self, theta: f64) -> Vector2<f64> {
        let (s, c) = (self.mounting_angle - self.attach_flexion - theta).sin_cos();
        Vector2::new(self.length * c, self.length * s)
    }

    /// Muscle anchor in the joint frame, m.
    pub fn anchor(&self) -> Vector2<f64> {
        Vector2::new(0.0, self.anchor_distance)
    }

    /// Moment arm, its derivative and the displacement at θ (rad, from the attach pose).
    /// Thesis §6.1, Fig. 6.4 (lever geometry).
    pub fn state(&self, theta: f64) -> TransmissionState {
        let (b, d) = (self.length, self.anchor_distance);
        let (s, c) = (self.mounting_angle - self.attach_flexion - theta).sin_cos();
        let l = (b * c).hypot(b * s - d);
        let moment_arm = b * d * c / l;
        // d cos(α − q)/dθ = sin(α − q) and dL/dθ = a.
        let d_moment_arm = b * d * (s - c * moment_arm / l) / l;
        TransmissionState {
            moment_arm,
            d_moment_arm,
            displacement: l - self.attach_length,
        }
    }

    fn muscle_length(&self, theta: f64) -> f64 {
        (self.tip(theta) - self.anchor()).norm()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::transmission::test_support::assert_virtual_work;
    use std::f64::consts::PI;

    #[test]
    fn knee_exoskeleton_hand_computed() {
        let lever = Lever::knee_exoskeleton();
        assert_eq!(lever, Lever::new(0.05, 0.0, 0.3, FRAC_PI_2).unwrap());
        // Attach pose, 90° flexion: the lever points straight down, the muscle runs through the knee.
        let s = lever.state(0.0);
        assert!(s.moment_arm.abs() < 1e-15);
        assert!(s.displacement.abs() < 1e-15);
        // Full extension (θ = −90°): lever horizontal, muscle from (0, 0.3) to (0.05, 0).
        let s = lever.state(-FRAC_PI_2);
        let hyp = (0.05f64 * 0.05 + 0.3 * 0.3).sqrt(); // 0.304138 m
        assert!((s.moment_arm - 0.05 * 0.3 / hyp).abs() < 1e-12); // 0.049319 m
        assert!((s.displacement - (hyp - 0.35)).abs() < 1e-12); // −0.045862 m
        // 45° flexion (θ = −45°): tip (b/√2, −b/√2), L² = b² + D² + √2·b·D.
        let s = lever.state(-PI / 4.0);
        let l = (0.05f64.powi(2) + 0.09 + 2f64.sqrt() * 0.05 * 0.3).sqrt();
        assert!((s.moment_arm - 0.05 * 0.3 * (PI / 4.0).cos() / l).abs() < 1e-12);
    }

    #[test]
    fn lever_satisfies_virtual_work() {
        for alpha in [-0.5, 0.0, 0.4, 1.2] {
            for b in [0.03, 0.05, 0.08] {
                let lever = Lever::new(b, alpha, 0.3, FRAC_PI_2).unwrap();
                for k in 0..=40 {
                    let theta = 0.5 - 2.5 * k as f64 / 40.0;
                    assert_virtual_work(|t| lever.state(t), theta, &format!("{lever:?}"));
                }
            }
        }
    }

    #[test]
    fn moment_arm_is_distance_from_knee_to_muscle_line() {
        let lever = Lever::new(0.05, 0.3, 0.25, 1.4).unwrap();
        for k in 0..=30 {
            let theta = 0.3 - 2.0 * k as f64 / 30.0;
            let (a, t) = (lever.anchor(), lever.tip(theta));
            let dir = (t - a).normalize();
            // signed distance of the knee from the line A→T: (O − A) × dir
            let dist = (-a).perp(&dir);
            assert!((lever.state(theta).moment_arm - dist).abs() < 1e-12);
        }
    }

    #[test]
    fn mounting_angle_is_flexion_of_perpendicular_lever() {
        for alpha in [0.0, 0.35, 0.7] {
            let lever = Lever::new(0.05, alpha, 0.3, FRAC_PI_2).unwrap();
            let theta = alpha - FRAC_PI_2;
            let s = lever.state(theta);
            assert!((s.moment_arm - 0.05 * 0.3 / 0.05f64.hypot(0.3)).abs() < 1e-12);
            // the tip is horizontal: level with the knee
            assert!(lever.tip(theta).y.abs() < 1e-15);
        }
    }

    #[test]
    fn invalid_levers_are_rejected() {
        assert!(matches!(
            Lever::new(0.0, 0.0, 0.3, 1.0),
            Err(TransmissionError::Parameter {
                name: "lever length b",
                ..
            })
        ));
        assert!(matches!(
            Lever::new(0.05, f64::NAN, 0.3, 1.0),
            Err(TransmissionError::Parameter {
                name: "lever mounting angle α",
                ..
            })
        ));
        assert!(matches!(
            Lever::new(0.05, 0.0, -0.3, 1.0),
            Err(TransmissionError::Parameter {
                name: "lever anchor distance D",
                ..
            })
        ));
        assert!(matches!(
            Lever::new(0.05, 0.0, 0.3, f64::INFINITY),
            Err(TransmissionError::Parameter {
                name: "lever attach flexion",
                ..
            })
        ));
        let e = Lever::new(0.05, 0.0, 0.05, 1.0).unwrap_err();
        assert!(matches!(e, TransmissionError::AnchorWithinLever { .. }));
        assert!(e.to_string().contains("D = 0.05 m"), "{e}");
    }
}
