//! The knee exoskeleton's findings (thesis §6.1, Fig. 6.4), from [`crate::design::ExoStudy`].

use super::finding::Finding;
use crate::design::knee_exo::{ExoCurve, ExoStudy, ExoTransmission};

fn lever(c: &ExoCurve) -> Option<(f64, f64)> {
    match c.transmission {
        ExoTransmission::Lever {
            length, mounting_angle, ..
        } => Some((length, mounting_angle)),
        ExoTransmission::Pulley { .. } => None,
    }
}

/// The three findings of Fig. 6.4.
pub fn knee_exo_findings(st: &ExoStudy) -> Vec<Finding> {
    let best_angle = st
        .by_angle
        .iter()
        .filter(|c| c.keeps_muscle_unstretched())
        .max_by(|x, y| x.mean_torque_20_to_0.total_cmp(&y.mean_torque_20_to_0));
    vec![
        Finding {
            study: "knee-exo",
            finding: "with a pulley the torque follows the force–contraction curve, largest at 90°",
            thesis: "largest at 90° (Fig. 6.4)".into(),
            ours: format!("largest at {:.0}°", st.pulley.peak_flexion_deg),
            value: Some(st.pulley.peak_flexion_deg),
            agrees: st.pulley.peak_flexion_deg >= 89.0,
        },
        Finding {
            study: "knee-exo",
            finding: "mounting angle that maximises the 20–0° mean for a 5 cm lever",
            thesis: "0° (Fig. 6.4a)".into(),
            ours: best_angle.map_or_else(|| "none".into(), |c| c.label.clone()),
            value: best_angle.and_then(lever).map(|(_, a)| a.to_degrees()),
            agrees: best_angle.and_then(lever).is_some_and(|(_, a)| a.abs() < 1e-9),
        },
        Finding {
            study: "knee-exo",
            finding: "best lever length for the 20–0° mean at 0°",
            thesis: "4–5 cm (Fig. 6.4b)".into(),
            ours: st.best.label.clone(),
            value: lever(&st.best).map(|(b, _)| b * 100.0),
            agrees: lever(&st.best).is_some_and(|(b, _)| (0.04..=0.05).contains(&b)),
        },
    ]
}
