//! Integrator health: a run whose state turns non-finite, whose pinned feet drift, or whose
//! air is not conserved is an error that names what failed and suggests a step, never a
//! plausible-looking result.

use super::result::{JumpResult, SimError};
use super::run::Run;
use crate::description::scenario::IntegratorChoice;
use crate::model::{Robot, StateLayout};

/// Largest drift of a stuck foot from where it was pinned before the run is refused, m.
pub const MAX_CONTACT_DRIFT: f64 = 1e-3;
/// Largest relative change of the total air mass (tank + muscles + vented) before the run is
/// refused: the flows move air without creating it, so any integrator conserves it to round-off.
pub const MAX_AIR_MASS_ERROR: f64 = 1e-9;

/// What entry `i` of the state vector holds, for messages (e.g. "joint knee_l velocity").
pub fn state_name(robot: &Robot, i: usize) -> String {
    let layout = StateLayout::new(&robot.model, robot.actuation.actuators.len());
    let q_names = robot.model.q_names();
    let joint = |k: usize| q_names.get(k).map_or("?".to_string(), |s| s.to_string());
    let muscle = |k: usize| robot.actuation.actuators.get(k).map_or("?", |a| a.name.as_str());
    match i {
        0..=2 => format!("torso position {}", ["x", "y", "z"][i]),
        3..=6 => "torso orientation".to_string(),
        _ if i < layout.v() => format!("joint {} angle", joint(i - layout.q())),
        _ if i < layout.v() + 6 && robot.model.is_floating() => "torso velocity".to_string(),
        _ if i < layout.muscles() => {
            let base = if robot.model.is_floating() { 6 } else { 0 };
            format!("joint {} velocity", joint(i - layout.v() - base))
        }
        _ if i < layout.tank() => format!("muscle {} air mass", muscle(i - layout.muscles())),
        _ if i == layout.tank() => "tank air mass".to_string(),
        _ => "vented air mass".to_string(),
    }
}

/// The first non-finite entry of the state `y` at time `t`, as an error naming it.
pub(super) fn check_finite(run: &Run, y: &[f64], t: f64) -> Result<(), SimError> {
    match y.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(i) => Err(SimError::NonFinite {
            quantity: state_name(run.robot, i),
            time: t,
            suggestion: suggestion(run),
        }),
    }
}

/// After a run: the pinned feet stayed within [`MAX_CONTACT_DRIFT`] and the air mass within
/// [`MAX_AIR_MASS_ERROR`] of its start.
pub(super) fn check_run(run: &Run, out: &JumpResult) -> Result<(), SimError> {
    if out.max_contact_drift > MAX_CONTACT_DRIFT {
        return Err(SimError::Inaccurate {
            check: format!(
                "a stuck foot drifted {:.3e} m from where it was pinned (at most {MAX_CONTACT_DRIFT} m)",
                out.max_contact_drift
            ),
            suggestion: suggestion(run),
        });
    }
    let (start, end) = out.air_mass;
    if (end - start).abs() > MAX_AIR_MASS_ERROR * start.abs() {
        return Err(SimError::Inaccurate {
            check: format!("the total air mass went from {start:.6e} kg to {end:.6e} kg"),
            suggestion: suggestion(run),
        });
    }
    Ok(())
}

/// The first summary number of `res` that is not finite, by its `summary.json` name: the
/// last check before a summary is written (serde_json would silently write it as null).
pub fn first_non_finite_summary(res: &JumpResult) -> Option<String> {
    let mut named: Vec<(String, f64)> = vec![
        ("end_time_s".into(), res.end_time),
        ("max_torso_height_m".into(), res.max_root_height),
        ("jump_height_m".into(), res.jump_height),
        ("com_rise_m".into(), res.com_rise),
        ("peak_com_power_W".into(), res.peak_com_power),
        ("air_used_kg".into(), res.air_used),
        ("air_mass_start_end_kg[0]".into(), res.air_mass.0),
        ("air_mass_start_end_kg[1]".into(), res.air_mass.1),
        ("max_contact_drift_m".into(), res.max_contact_drift),
    ];
    if let Some(t) = res.apex_time {
        named.push(("apex_time_s".into(), t));
    }
    for (i, p) in res.peaks.iter().enumerate() {
        for (k, v) in [
            ("peak_pressure_kPa", p.pressure_gauge),
            ("peak_force_N", p.force),
            ("peak_torque_N_m", p.torque),
            ("peak_contraction_cm", p.contraction),
        ] {
            named.push((format!("muscles[{i}].{k}"), v));
        }
    }
    for (i, f) in res.feet.iter().enumerate() {
        for (k, v) in [
            ("friction_demand", f.friction_demand),
            ("slip_distance_m", f.slip_distance),
            ("slip_time_s", f.slip_time),
            ("loaded_slip_time_s", f.loaded_slip_time),
        ] {
            named.push((format!("feet[{i}].{k}"), v));
        }
    }
    named
        .into_iter()
        .find(|(_, v)| !v.is_finite())
        .map(|(k, v)| format!("{k} = {v}"))
}

/// A finer integrator setting than the run's, as the scenario would spell it.
fn suggestion(run: &Run) -> String {
    match run.scenario.integrator {
        IntegratorChoice::Rk4 { step } => format!(
            "integrator.step = \"{} ms\" (a tenth of {} ms), or method = \"dopri5\"",
            step * 1e2,
            step * 1e3
        ),
        IntegratorChoice::Dopri5 { rtol, max_step } => format!(
            "integrator.rtol = {:e} and max_step = \"{} ms\"",
            rtol * 0.01,
            max_step * 1e2
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_non_finite_summary_number_is_named() {
        let mut res = JumpResult::empty();
        assert_eq!(first_non_finite_summary(&res), None);
        res.peaks = vec![Default::default(); 2];
        res.peaks[1].force = f64::NAN;
        assert_eq!(
            first_non_finite_summary(&res).as_deref(),
            Some("muscles[1].peak_force_N = NaN")
        );
        res.jump_height = f64::INFINITY;
        assert_eq!(first_non_finite_summary(&res).as_deref(), Some("jump_height_m = inf"));
    }

    #[test]
    fn state_entries_are_named_after_what_they_hold() {
        let robot = Robot::jumping_robot().unwrap();
        let l = StateLayout::new(&robot.model, robot.actuation.actuators.len());
        assert_eq!(state_name(&robot, 2), "torso position z");
        let first = robot.model.q_names()[0].to_string();
        assert_eq!(state_name(&robot, l.q()), format!("joint {first} angle"));
        assert_eq!(state_name(&robot, l.v()), "torso velocity");
        assert_eq!(state_name(&robot, l.v() + 6), format!("joint {first} velocity"));
        let m = &robot.actuation.actuators[1].joint;
        assert_eq!(state_name(&robot, l.muscles() + 1), format!("muscle {m} air mass"));
        assert_eq!(state_name(&robot, l.tank()), "tank air mass");
        assert_eq!(state_name(&robot, l.vented()), "vented air mass");
    }
}
