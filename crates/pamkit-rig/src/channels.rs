//! Which valve channel drives which muscle, and a robot's valve schedules as wire events.

use pamkit::model::Robot;
use pamkit::pneumatics::ValveAction;
use pamkit_wire::{Event, MAX_VALVES, ValveState};

use crate::error::RigError;

/// Channel `i` drives the robot's actuator `i`; sensor `i` reads its muscle, the last the tank.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ChannelMap {
    /// The driven joint of each channel, in channel order.
    pub joints: Vec<String>,
}

impl ChannelMap {
    /// The robot's actuators in order.
    pub fn of(robot: &Robot) -> Self {
        ChannelMap {
            joints: robot.actuation.actuators.iter().map(|a| a.name.clone()).collect(),
        }
    }

    /// The log's pressure columns, as `pamkit simulate`'s trajectory CSV names them.
    pub fn pressure_columns(&self) -> Vec<String> {
        self.joints
            .iter()
            .map(|j| format!("{j}_pressure_kPa"))
            .chain(["tank_pressure_kPa".to_string()])
            .collect()
    }
}

/// A pamkit valve action as a wire valve state.
pub fn wire_state(a: ValveAction) -> ValveState {
    match a {
        ValveAction::Inflate => ValveState::Inflate,
        ValveAction::Seal => ValveState::Seal,
        ValveAction::Vent => ValveState::Vent,
    }
}

/// A wire valve state as a pamkit valve action.
pub fn valve_action(s: ValveState) -> ValveAction {
    match s {
        ValveState::Inflate => ValveAction::Inflate,
        ValveState::Seal => ValveAction::Seal,
        ValveState::Vent => ValveAction::Vent,
    }
}

/// Every actuator's valve events (the robot's schedules, e.g. from `schedule.toml`) on one
/// timeline, in time order, times rounded to the microsecond. Events must lie in
/// 0 s … 4294 s (the wire's u32 µs).
pub fn schedule_events(robot: &Robot) -> Result<Vec<Event>, RigError> {
    let actuators = &robot.actuation.actuators;
    if actuators.len() > MAX_VALVES {
        return Err(RigError::Schedule(format!(
            "the robot has {} muscles; the protocol drives at most {MAX_VALVES}",
            actuators.len()
        )));
    }
    let mut events = Vec::new();
    for (channel, a) in actuators.iter().enumerate() {
        for e in a.valve.events() {
            let us = (e.time * 1e6).round();
            if !(0.0..=f64::from(u32::MAX)).contains(&us) {
                return Err(RigError::Schedule(format!(
                    "valve {}: an event at {} s; a controller runs events from 0 s to {:.0} s after firing",
                    a.name,
                    e.time,
                    f64::from(u32::MAX) * 1e-6
                )));
            }
            events.push(Event {
                t_us: us as u32,
                channel: channel as u8,
                state: wire_state(e.action),
            });
        }
    }
    if events.is_empty() {
        return Err(RigError::Schedule("no valve ever switches: nothing to run".into()));
    }
    // Stable: a channel's own events keep their order at equal times.
    events.sort_by_key(|e| e.t_us);
    Ok(events)
}

#[cfg(test)]
mod tests {
    use super::*;
    use pamkit::pneumatics::{ValveEvent, ValveSchedule};

    #[test]
    fn the_default_schedule_becomes_eight_events_in_time_order_on_the_actuator_channels() {
        let mut robot = Robot::jumping_robot().unwrap();
        let n = robot.actuation.actuators.len();
        for (i, a) in robot.actuation.actuators.iter_mut().enumerate() {
            a.valve = ValveSchedule::window(0.001 * i as f64, 0.15 - 0.0000004 * i as f64).unwrap();
        }
        let ev = schedule_events(&robot).unwrap();
        assert_eq!(ev.len(), 2 * n);
        assert!(ev.windows(2).all(|w| w[0].t_us <= w[1].t_us));
        for (i, a) in robot.actuation.actuators.iter().enumerate() {
            let mine: Vec<&Event> = ev.iter().filter(|e| usize::from(e.channel) == i).collect();
            assert_eq!(mine.len(), 2, "{}", a.name);
            assert_eq!((mine[0].t_us, mine[0].state), (1000 * i as u32, ValveState::Inflate));
            // 150 ms − 0.4 µs·i, rounded to the microsecond.
            let close = (150_000.0 - 0.4 * i as f64).round() as u32;
            assert_eq!((mine[1].t_us, mine[1].state), (close, ValveState::Seal));
        }
        assert_eq!(
            ChannelMap::of(&robot).pressure_columns().last().map(String::as_str),
            Some("tank_pressure_kPa")
        );
    }

    #[test]
    fn negative_times_and_empty_schedules_are_refused() {
        let mut robot = Robot::jumping_robot().unwrap();
        for a in &mut robot.actuation.actuators {
            a.valve = ValveSchedule::new(vec![]).unwrap();
        }
        assert!(
            schedule_events(&robot)
                .unwrap_err()
                .to_string()
                .contains("nothing to run")
        );
        robot.actuation.actuators[1].valve = ValveSchedule::new(vec![ValveEvent {
            time: -0.01,
            action: ValveAction::Inflate,
        }])
        .unwrap();
        let e = schedule_events(&robot).unwrap_err().to_string();
        assert!(
            e.contains(&robot.actuation.actuators[1].joint) && e.contains("-0.01 s"),
            "{e}"
        );
    }

    #[test]
    fn states_map_both_ways() {
        for a in [ValveAction::Inflate, ValveAction::Seal, ValveAction::Vent] {
            assert_eq!(valve_action(wire_state(a)), a);
        }
    }
}
