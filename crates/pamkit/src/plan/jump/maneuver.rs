//! Maneuvers the planner knows beyond the thesis' squat jump (§5.3 names the countermovement
//! as future work): a maneuver sets where the warm start opens the valves and where the
//! tie-break prior pulls the openings ([`PlanSettings::sink`]), and how late each valve's
//! first window may open ([`PlanSettings::latest_opening`]).
//!
//! In a **countermovement** the valves stay closed while the robot sinks from its crouch under
//! its weight (the antagonistic springs slow it), then open and push: the sinking muscles are
//! stretched further, so they start the push with more force and a longer stroke. The sink
//! time is the one whose jump, every valve open from then to the horizon, is the highest in a
//! simulation with the scenario's feet among those whose feet stay within [`FOOT_HOLD`] of
//! where they stood: a deeper sink splays the legs and the feet slide out (the graph's feet
//! are pinned, so such a plan would not be the robot's), so the friction limits it.

use super::PlanError;
use super::assemble::PlanSettings;
use crate::sim::{PreparedJump, SimWorkspace, simulate};

/// What the robot does before its flight.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Maneuver {
    /// The thesis' squat jump: the valves open from the crouch at once.
    Squat,
    /// Sink from the crouch with the valves closed, then push.
    Countermovement,
    /// One side's valves open later, so the robot travels; planned to the first touchdown
    /// ([`super::forward`]).
    Forward,
}

impl Maneuver {
    /// Every maneuver, in the order the docs list them.
    pub const ALL: [Maneuver; 3] = [Maneuver::Squat, Maneuver::Countermovement, Maneuver::Forward];

    /// Name as on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Maneuver::Squat => "squat",
            Maneuver::Countermovement => "countermovement",
            Maneuver::Forward => "forward",
        }
    }

    /// The maneuver named `name`, if any.
    pub fn parse(name: &str) -> Option<Maneuver> {
        Maneuver::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// A countermovement's sink: when the valves open, s, and the jump that gives with every valve
/// open from then to the horizon, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sink {
    /// Valve opening, s.
    pub time: f64,
    /// Jump height with every valve open from `time` to the horizon (the scenario's feet), m.
    pub height: f64,
    /// The same with the valves opening at once (the squat jump's), m.
    pub at_once: f64,
}

/// How far a foot may slide in a countermovement's sink search, m: every jump of the built-in
/// robot slides about 1–1.5 mm in its last milliseconds before liftoff (`liftoff_slip`
/// example); sliding beyond that is the sink's.
pub const FOOT_HOLD: f64 = 3e-3;

/// Coarse step of the sink search, s.
const COARSE: f64 = 0.01;
/// Fine step around the best coarse sink, s.
const FINE: f64 = 0.002;

/// The countermovement sink of `job` for `settings`' horizon: the highest jump with every valve
/// open from the sink to the horizon, by a 10 ms grid over the first half of the horizon and a
/// 2 ms one around its best, simulated with the scenario's feet (Coulomb unless pinned).
/// Runs that fall, or whose feet slide more than [`FOOT_HOLD`], count as no jump.
pub fn countermovement_sink(job: &PreparedJump, settings: &PlanSettings) -> Result<Sink, PlanError> {
    let mut j = job.clone();
    let mut sw = SimWorkspace::new(&j.robot);
    let horizon = settings.horizon;
    let mut height = |open: f64| -> Result<f64, PlanError> {
        for a in &mut j.robot.actuation.actuators {
            a.valve =
                crate::pneumatics::ValveSchedule::window(open, horizon).map_err(|source| PlanError::ValveWindow {
                    joint: a.name.clone(),
                    source,
                })?;
        }
        let r = simulate(&j, &mut sw, false).map_err(|source| PlanError::Simulation {
            stage: "countermovement sink",
            source,
        })?;
        let slid = r.feet.iter().any(|f| f.slip_distance > FOOT_HOLD);
        Ok(if r.end == crate::sim::EndReason::Fell || slid {
            f64::NEG_INFINITY
        } else {
            r.jump_height
        })
    };
    let at_once = height(0.0)?;
    let mut best = Sink {
        time: 0.0,
        height: at_once,
        at_once,
    };
    let mut scan = |from: f64, to: f64, step: f64, best: &mut Sink| -> Result<(), PlanError> {
        let n = ((to - from) / step).round() as usize;
        for k in 0..=n {
            let t = (from + step * k as f64).clamp(0.0, 0.5 * horizon);
            let h = height(t)?;
            if h > best.height {
                (best.time, best.height) = (t, h);
            }
        }
        Ok(())
    };
    scan(COARSE, 0.5 * horizon, COARSE, &mut best)?;
    let around = best.time;
    scan(around - COARSE + FINE, around + COARSE - FINE, FINE, &mut best)?;
    Ok(best)
}

/// `settings` with the sink of `maneuver` (unchanged for a squat or forward jump; a forward
/// jump's settings must carry its travel, the others' must not) — where the valves open
/// in the warm start, and the latest they may open: a deeper sink slides the feet out, which
/// the graph's pinned feet would not see — and the sink.
pub fn with_maneuver(
    job: &PreparedJump,
    settings: &PlanSettings,
    maneuver: Maneuver,
) -> Result<(PlanSettings, Option<Sink>), PlanError> {
    match (maneuver, settings.travel) {
        (Maneuver::Forward, None) => {
            return Err(PlanError::Maneuver {
                maneuver: maneuver.name(),
                reason:
                    "a forward jump's goal is a distance (the torso's travel at touchdown, e.g. 0.2 m); none was given"
                        .into(),
            });
        }
        (Maneuver::Squat | Maneuver::Countermovement, Some(d)) => {
            return Err(PlanError::Maneuver {
                maneuver: maneuver.name(),
                reason: format!(
                    "a distance goal ({d} m of travel) is a forward jump's; this maneuver's goal is a height"
                ),
            });
        }
        _ => {}
    }
    match maneuver {
        Maneuver::Squat | Maneuver::Forward => Ok((settings.clone(), None)),
        Maneuver::Countermovement => {
            let sink = countermovement_sink(job, settings)?;
            Ok((
                PlanSettings {
                    sink: sink.time,
                    latest_opening: sink.time,
                    ..settings.clone()
                },
                Some(sink),
            ))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Robot;
    use crate::sim::{Scenario, prepare};

    #[test]
    fn names_read_back() {
        for m in Maneuver::ALL {
            assert_eq!(Maneuver::parse(m.name()), Some(m));
        }
        assert_eq!(Maneuver::parse("backflip"), None);
        // A scenario's [plan] table accepts exactly these names, and the searched double jump.
        let mut names: Vec<&str> = Maneuver::ALL.map(Maneuver::name).into();
        names.push("double-jump");
        assert_eq!(names, crate::description::scenario::MANEUVERS);
    }

    #[test]
    fn the_countermovement_sink_beats_opening_at_once_and_later_sinks_slide_out() {
        let robot = Robot::jumping_robot().unwrap();
        let joints: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
        let job = prepare(&robot, &Scenario::default_jump(&joints)).unwrap();
        assert!(matches!(job.scenario.friction, crate::sim::Friction::Coulomb(_)));
        let settings = PlanSettings::default();
        let sink = countermovement_sink(&job, &settings).unwrap();
        // Against independent runs of the same windows.
        let open_at = |t: f64| {
            let mut j = job.clone();
            for a in &mut j.robot.actuation.actuators {
                a.valve = crate::pneumatics::ValveSchedule::window(t, settings.horizon).unwrap();
            }
            simulate(&j, &mut SimWorkspace::new(&j.robot), false).unwrap()
        };
        let squat = open_at(0.0);
        let best = open_at(sink.time);
        assert_eq!(best.jump_height, sink.height);
        assert_eq!(squat.jump_height, sink.at_once);
        assert!(sink.time > 0.05, "sinks for {} s", sink.time);
        assert!(
            sink.height > squat.jump_height + 0.05,
            "{} vs {} m",
            sink.height,
            squat.jump_height
        );
        // Its feet hold until the last milliseconds before liftoff; a 40 ms deeper sink slides
        // them out (tens of mm) and jumps lower.
        assert!(
            best.feet.iter().all(|f| f.slip_distance <= FOOT_HOLD),
            "{:?}",
            best.feet
        );
        let deeper = open_at(sink.time + 0.04);
        assert!(deeper.jump_height < sink.height);
        assert!(deeper.feet.iter().any(|f| f.slip_distance > 0.01), "{:?}", deeper.feet);
    }
}
