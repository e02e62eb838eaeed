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
    let muscle = |k: usize| robot.actuation.actuators.get(k).map_or("?", |a| a.joint.as_str());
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
