//! The forward jump (beyond the thesis, which plans straight-up jumps; its §5.3 names other
//! objectives as future work): one side's valves open later than the other's, so the legs push
//! unevenly, the robot leans and travels. The plan runs through the flight to the first
//! touchdown ([`super::solve::Aim::Touchdown`]), where the torso must have travelled the target
//! distance along world x.
//!
//! The warm start is a one-parameter family: the leading side's valves open at the sink time
//! (0 s for a jump from the crouch), the trailing side's a delay later, all open to the
//! horizon; a scenario with several windows per muscle keeps them, the trailing side's moved by
//! the delay. Delaying the left side sends the robot toward +x, the right side toward −x; the
//! delay whose simulated travel is the target is found by a scan and a bisection.

use super::PlanError;
use super::assemble::{PlanSettings, is_left};
use super::solve::{PlanTiming, simulate_slots, warm_windows};
use super::valve_windows;
use crate::bisect::bisect;
use crate::pneumatics::ValveAction;
use crate::sim::{JumpResult, PreparedJump};
use std::time::Instant;

/// Collocation intervals per phase for a forward jump (the front ends' default): its flight
/// runs on to the touchdown (about 0.68 s, 2.7 times the stance) and swings the legs on the
/// sealed muscles' springs. At 20 the graph's travel is 1–2.4 mm off the simulation's and a
/// 0.30 m plan stalls there (15 solves); at 30 it is within 0.5 mm and plans in one or two.
pub const INTERVALS: usize = 30;

/// Mesh refinement passes for a forward jump (the front ends' default; 3 for the others): the
/// long flight to the touchdown needs more passes to equidistribute its collocation error. At 3
/// the bi-articular robot's 0.81 s flight is not there yet: two of the six projections of its
/// 0.2 m plan stop short of the dynamics (24 s, 11 solves); at 8 each of 0.1, 0.2 and 0.3 m
/// plans in one solve (1.8–2.3 s), the built-in robot's as before (one solve, within 0.6 mm).
pub const MESH_PASSES: usize = 8;

/// Step of the warm start's delay scan, s.
const SCAN_STEP: f64 = 0.01;
/// Bisection steps of the warm start on the delay (10 ms / 2¹⁰ ≈ 0.01 ms).
const BISECTION_STEPS: usize = 10;

/// The torso's travel along world x from its start to the first touchdown after a flight, m
/// (`None` if the run never touched down).
pub fn travel_of(r: &JumpResult) -> Option<f64> {
    r.flights.first().and_then(|f| f.travel).map(|t| t[0])
}

/// The warm-start family at `delay` s: per valve window (open, close), the side that trails
/// the target's direction (`toward_plus_x`: the left) opening `delay` later, each muscle's last
/// window closing at `close` s if it inflates. With one window per muscle, every valve opens at
/// the sink; with several, the scenario's windows ([`warm_windows`]) are the leading side's and,
/// moved `delay` later, the trailing side's (clamped to valid windows).
fn family(
    job: &PreparedJump,
    settings: &PlanSettings,
    toward_plus_x: bool,
    (delay, close): (f64, f64),
) -> Result<Vec<(f64, f64)>, PlanError> {
    let act = &job.robot.actuation.actuators;
    let slots = settings.slots(act.len());
    let mut w = if settings.valve_slots.is_empty() {
        vec![(settings.sink, close); act.len()]
    } else {
        warm_windows(job, settings)?
    };
    for (j, s) in slots.iter().enumerate() {
        if is_left(&act[s.actuator].name) == Some(toward_plus_x) {
            w[j].0 += delay;
            w[j].1 += delay;
        }
        let last = !slots[j + 1..].iter().any(|x| x.actuator == s.actuator);
        if last && s.action == ValveAction::Inflate {
            w[j].1 = close;
        }
    }
    if !settings.valve_slots.is_empty() {
        valve_windows::clamp(&slots, &mut w, settings.horizon, settings.latest_opening);
    }
    Ok(w)
}

/// [`simulate_slots`] of the family's windows.
fn simulate_family(
    job: &PreparedJump,
    settings: &PlanSettings,
    toward_plus_x: bool,
    (delay, close): (f64, f64),
) -> Result<JumpResult, PlanError> {
    let w = family(job, settings, toward_plus_x, (delay, close))?;
    simulate_slots(job, &settings.slots(job.robot.actuation.actuators.len()), &w)
}

/// The delays of the warm start's scan, s: 0 to half the horizon (and 2 ms short of it) in
/// [`SCAN_STEP`]s.
fn delays(settings: &PlanSettings) -> Vec<f64> {
    let last = (0.5 * settings.horizon).min(settings.horizon - settings.sink - 2e-3);
    let n = (last / SCAN_STEP).floor().max(0.0) as usize;
    (0..=n).map(|k| k as f64 * SCAN_STEP).collect()
}

/// A forward jump needs muscles on both sides (names ending in `_l` and `_r`) with their own
/// valve times.
fn check_sides(job: &PreparedJump, settings: &PlanSettings) -> Result<(), PlanError> {
    let sides: Vec<Option<bool>> = job.robot.actuation.actuators.iter().map(|a| is_left(&a.name)).collect();
    let refuse = |reason: &str| {
        Err(PlanError::Maneuver {
            maneuver: "forward",
            reason: reason.into(),
        })
    };
    if !(sides.contains(&Some(true)) && sides.contains(&Some(false))) {
        return refuse("a forward jump delays one side's valves: it needs muscles whose names end in _l and _r");
    }
    if settings.symmetric {
        return refuse("a forward jump needs each side's valves on their own: drop the symmetric valve windows");
    }
    Ok(())
}

/// The travel toward the target's side (m; −∞ for a run that never lands) at `delay`, the
/// valves closing at `close`.
fn travel_at(
    job: &PreparedJump,
    settings: &PlanSettings,
    toward_plus_x: bool,
    (delay, close): (f64, f64),
) -> Result<f64, PlanError> {
    let run = simulate_family(job, settings, toward_plus_x, (delay, close))?;
    let sign = if toward_plus_x { 1.0 } else { -1.0 };
    Ok(travel_of(&run).map_or(f64::NEG_INFINITY, |x| sign * x))
}

/// Rounds of the warm start's alternation between the delay (for the travel) and the common
/// close time (for a height goal).
const HEIGHT_ROUNDS: usize = 3;

/// The warm start for a forward jump of `travel` m (`job` simulated to its touchdown): the
/// family's windows at the first delay whose simulated travel reaches the target (bisected to
/// 0.01 ms), or at the farthest-travelling delay if none does. With a height goal the common
/// close time is bisected for the first flight's height too, alternating with the delay.
pub fn warm_start(
    job: &PreparedJump,
    settings: &PlanSettings,
    travel: f64,
    clock: &mut PlanTiming,
) -> Result<Vec<(f64, f64)>, PlanError> {
    check_sides(job, settings)?;
    let t = Instant::now();
    let plus = travel >= 0.0;
    let mut close = settings.horizon;
    let mut delay = delay_for(job, settings, (plus, travel.abs()), close)?;
    if let Some(height) = settings.travel_height {
        for _ in 0..HEIGHT_ROUNDS {
            close = close_for(job, settings, (plus, delay), height)?;
            delay = delay_for(job, settings, (plus, travel.abs()), close)?;
        }
    }
    clock.simulate += t.elapsed();
    family(job, settings, plus, (delay, close))
}

/// The family's first delay whose travel toward the side `plus` reaches `target` m (scan, then
/// bisection), or its farthest-travelling one, the valves closing at `close`.
fn delay_for(
    job: &PreparedJump,
    settings: &PlanSettings,
    (plus, target): (bool, f64),
    close: f64,
) -> Result<f64, PlanError> {
    let grid = delays(settings);
    let mut best = (0.0, f64::NEG_INFINITY);
    for (k, &d) in grid.iter().enumerate() {
        let x = travel_at(job, settings, plus, (d, close))?;
        if x > best.1 {
            best = (d, x);
        }
        if x >= target {
            let lo = if k == 0 { d } else { grid[k - 1] };
            return bisect(lo, d, BISECTION_STEPS, &mut |mid| {
                Ok(travel_at(job, settings, plus, (mid, close))? < target)
            });
        }
    }
    Ok(best.0)
}

/// The common close time whose first flight reaches `height` m above standing (bisection
/// between the trailing side's opening + 2 ms and the horizon; the nearer end when out of
/// reach), at `delay`.
fn close_for(
    job: &PreparedJump,
    settings: &PlanSettings,
    (plus, delay): (bool, f64),
    height: f64,
) -> Result<f64, PlanError> {
    let jump = |close: f64| -> Result<f64, PlanError> {
        let run = simulate_family(job, settings, plus, (delay, close))?;
        Ok(run.flights.first().map_or(f64::NEG_INFINITY, |f| f.apex_height))
    };
    let (lo, hi) = (settings.sink + delay + 2e-3, settings.horizon);
    if jump(hi)? <= height {
        return Ok(hi);
    }
    if jump(lo)? >= height {
        return Ok(lo);
    }
    bisect(lo, hi, 2 * BISECTION_STEPS, &mut |mid| Ok(jump(mid)? < height))
}

/// The farthest travel of the warm start's family toward the target's side, m (the scan's
/// best; for the explanation of a forward jump out of reach).
pub fn farthest(job: &PreparedJump, settings: &PlanSettings, travel: f64) -> Result<f64, PlanError> {
    let mut far = f64::NEG_INFINITY;
    for d in delays(settings) {
        far = far.max(travel_at(job, settings, travel >= 0.0, (d, settings.horizon))?);
    }
    Ok(far)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Robot;
    use crate::sim::{EndCondition, Scenario, prepare};

    fn landing_job() -> PreparedJump {
        let robot = Robot::jumping_robot().unwrap();
        let joints: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
        let mut sc = Scenario::default_jump(&joints);
        sc.end = EndCondition::Landing;
        prepare(&robot, &sc).unwrap()
    }

    #[test]
    fn delaying_the_left_side_travels_toward_plus_x_and_the_right_side_mirrors_it() {
        let job = landing_job();
        let s = PlanSettings::default();
        // The symmetric robot's family is mirror-symmetric: the same delay on the other side
        // travels the same distance the other way.
        let plus = travel_of(&simulate_family(&job, &s, true, (0.03, s.horizon)).unwrap()).unwrap();
        let minus = travel_of(&simulate_family(&job, &s, false, (0.03, s.horizon)).unwrap()).unwrap();
        assert!(plus > 0.05, "{plus} m");
        assert!((plus + minus).abs() < 1e-6 * plus, "{plus} vs {minus} m");
        let straight = travel_of(&simulate_family(&job, &s, true, (0.0, s.horizon)).unwrap()).unwrap();
        assert!(straight.abs() < 1e-9, "{straight} m");
        // The warm start brackets the target: its delay's run travels it.
        let w = warm_start(&job, &s, 0.1, &mut PlanTiming::default()).unwrap();
        let x = travel_of(&super::super::solve::simulate_windows(&job, &w).unwrap()).unwrap();
        assert!((x - 0.1).abs() < 1e-3, "{x} m");
        assert!(
            w.iter()
                .zip(&job.robot.actuation.actuators)
                .all(|(&(o, _), a)| { (is_left(&a.name) == Some(true)) == (o > 0.0) })
        );
    }

    #[test]
    fn a_forward_jump_needs_two_sides_with_their_own_valves() {
        let job = landing_job();
        let s = PlanSettings {
            symmetric: true,
            ..PlanSettings::default()
        };
        let e = warm_start(&job, &s, 0.1, &mut PlanTiming::default()).unwrap_err();
        assert!(e.to_string().contains("symmetric"), "{e}");
        let mut one_sided = job.clone();
        for a in &mut one_sided.robot.actuation.actuators {
            a.name = a.name.replace("_l", "_x");
        }
        let e = warm_start(&one_sided, &PlanSettings::default(), 0.1, &mut PlanTiming::default()).unwrap_err();
        assert!(e.to_string().contains("_l and _r"), "{e}");
    }
}
