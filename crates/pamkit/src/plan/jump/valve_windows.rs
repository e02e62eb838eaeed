//! Several valve windows per muscle in the plan (issue 19): a muscle's valve may inflate,
//! seal, vent and inflate again, and each window — inflate (to the tank) or vent (to the
//! atmosphere) — has its own open and close times in the graph. The thesis' plan is the case
//! of one inflate window per muscle. The planner's valve times are one `(open, close)` pair
//! per [`Slot`], the slots of one actuator in time order.

use super::PlanError;
use crate::pneumatics::{ValveAction, ValveError, ValveEvent, ValveSchedule};

/// One window of a planned valve: its muscle and what the open valve connects it to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Slot {
    /// Actuator index.
    pub actuator: usize,
    /// [`ValveAction::Inflate`] (the tank) or [`ValveAction::Vent`] (the atmosphere).
    pub action: ValveAction,
}

/// The thesis' layout: one inflate window per actuator.
pub fn single(n: usize) -> Vec<Slot> {
    (0..n)
        .map(|actuator| Slot {
            actuator,
            action: ValveAction::Inflate,
        })
        .collect()
}

/// Whether `slots` is the thesis' layout for `n` actuators.
pub fn is_single(slots: &[Slot], n: usize) -> bool {
    slots.len() == n
        && slots
            .iter()
            .enumerate()
            .all(|(i, s)| s.actuator == i && s.action == ValveAction::Inflate)
}

/// The windows of `schedule` that open before `horizon` (s): each inflate or vent event up to
/// the next event, a window still open at the horizon closing there.
pub fn windows_of(schedule: &ValveSchedule, horizon: f64) -> Vec<(ValveAction, f64, f64)> {
    let ev = schedule.events();
    let mut out = Vec::new();
    for (i, e) in ev.iter().enumerate() {
        if e.action == ValveAction::Seal || e.time >= horizon {
            continue;
        }
        let close = ev.get(i + 1).map_or(f64::INFINITY, |n| n.time).min(horizon);
        match out.last_mut() {
            // An event that repeats the action extends its window.
            Some((a, _, c)) if *a == e.action && *c == e.time => *c = close,
            _ => out.push((e.action, e.time, close)),
        }
    }
    out
}

/// Planned windows: their slots and `(open, close)` times, s.
pub type SlotWindows = (Vec<Slot>, Vec<(f64, f64)>);

/// Every actuator's windows of the scenario before `horizon`, as slots and `(open, close)`
/// times; an actuator with no window is an error naming it.
pub fn from_schedules<'a>(
    schedules: impl Iterator<Item = (&'a str, &'a ValveSchedule)>,
    horizon: f64,
) -> Result<SlotWindows, PlanError> {
    let (mut slots, mut times) = (Vec::new(), Vec::new());
    for (actuator, (name, schedule)) in schedules.enumerate() {
        let w = windows_of(schedule, horizon);
        if !w.iter().any(|x| x.0 == ValveAction::Inflate) {
            return Err(PlanError::Initialization(format!(
                "valve {name}: the initial schedule never inflates before the {:.0} ms valve horizon",
                horizon * 1e3
            )));
        }
        for (action, o, c) in w {
            slots.push(Slot { actuator, action });
            times.push((o, c));
        }
    }
    Ok((slots, times))
}

/// Slots a plan can use for `n` actuators: each window's actuator one of them and its action
/// inflate or vent, and every actuator with an inflate window.
pub fn check(slots: &[Slot], n: usize) -> Result<(), PlanError> {
    let bad = |reason: String| Err(PlanError::Initialization(format!("planned valve windows: {reason}")));
    if let Some(s) = slots.iter().find(|s| s.actuator >= n || s.action == ValveAction::Seal) {
        return bad(format!(
            "a {} window of actuator {}: expected an inflate or vent window of one of the {n} actuators",
            s.action.name(),
            s.actuator
        ));
    }
    match (0..n).find(|&i| {
        !slots
            .iter()
            .any(|s| s.actuator == i && s.action == ValveAction::Inflate)
    }) {
        Some(i) => bad(format!("actuator {i} has no inflate window")),
        None => Ok(()),
    }
}

/// Actuator `i`'s hard-valve schedule from its windows: each window's action at its opening
/// and a seal at its close, a window moved to start no earlier than the previous one's close and
/// to last at least 0.1 ms.
pub fn schedule_of(slots: &[Slot], windows: &[(f64, f64)], i: usize) -> Result<ValveSchedule, ValveError> {
    let mut events = Vec::new();
    let mut earliest: f64 = 0.0;
    for (s, &(o, c)) in slots.iter().zip(windows).filter(|(s, _)| s.actuator == i) {
        let open = o.max(earliest);
        let close = c.max(open + 1e-4);
        events.push(ValveEvent {
            time: open,
            action: s.action,
        });
        events.push(ValveEvent {
            time: close,
            action: ValveAction::Seal,
        });
        earliest = close;
    }
    ValveSchedule::new(events)
}

/// Least length of a planned window, s (the graph's ordering gap).
pub const MIN_WINDOW: f64 = 2e-3;

/// Clamp several-window valve times to valid windows: each window inside `[0, horizon]`, at
/// least [`MIN_WINDOW`] long and opening after its muscle's previous window has closed; a
/// muscle's first window opening no later than `latest` (a countermovement's sink: the later
/// windows follow the push).
pub fn clamp(slots: &[Slot], windows: &mut [(f64, f64)], horizon: f64, latest: f64) {
    let n = slots.iter().map(|s| s.actuator + 1).max().unwrap_or(0);
    for i in 0..n {
        let idx: Vec<usize> = (0..slots.len()).filter(|&j| slots[j].actuator == i).collect();
        let mut lo: f64 = 0.0;
        for (k, &j) in idx.iter().enumerate() {
            let (o, c) = windows[j];
            let open = if k == 0 { o.max(lo).min(latest) } else { o.max(lo) };
            windows[j] = (open, c.max(open + MIN_WINDOW));
            lo = windows[j].1;
        }
        let mut hi = horizon;
        for &j in idx.iter().rev() {
            let close = windows[j].1.min(hi);
            windows[j] = (windows[j].0.min(close - MIN_WINDOW), close);
            hi = windows[j].0;
        }
    }
}

/// `windows` moved together so the earliest first opening of any muscle is at `open` s (a
/// countermovement's sink, or a later start for a target beyond the windows' reach: the
/// scenario's pattern kept), then clamped ([`clamp`]).
pub fn starting_at(slots: &[Slot], windows: &[(f64, f64)], open: f64, horizon: f64, latest: f64) -> Vec<(f64, f64)> {
    let first = windows.iter().map(|w| w.0).fold(f64::INFINITY, f64::min);
    let by = if first.is_finite() { open - first } else { 0.0 };
    let mut w: Vec<(f64, f64)> = windows.iter().map(|&(o, c)| (o + by, c + by)).collect();
    clamp(slots, &mut w, horizon, latest);
    w
}

/// The bounds a step must keep valve time `close ? windows[j].1 : windows[j].0` in: after the
/// previous window of its muscle (or 0 s), before its own other end less [`MIN_WINDOW`], before
/// the next window (or the horizon), and a muscle's first opening not after `latest`.
pub fn bounds(slots: &[Slot], windows: &[(f64, f64)], j: usize, close: bool, horizon: f64, latest: f64) -> (f64, f64) {
    let a = slots[j].actuator;
    let prev = (0..j).rev().find(|&k| slots[k].actuator == a).map(|k| windows[k].1);
    let next = (j + 1..slots.len())
        .find(|&k| slots[k].actuator == a)
        .map_or(horizon, |k| windows[k].0);
    let (o, c) = windows[j];
    if close {
        (o + MIN_WINDOW, next)
    } else {
        let hi = c - MIN_WINDOW;
        match prev {
            Some(p) => (p, hi),
            None => (0.0, hi.min(latest)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sched(ev: &[(f64, &str)]) -> ValveSchedule {
        ValveSchedule::from_pairs(
            &ev.iter()
                .map(|&(t, a)| (t, ValveAction::parse(a).unwrap()))
                .collect::<Vec<_>>(),
        )
        .unwrap()
    }

    #[test]
    fn windows_are_read_up_to_the_horizon_and_rebuilt_to_the_same_valve() {
        let s = sched(&[
            (0.0, "inflate"),
            (0.03, "seal"),
            (0.05, "vent"),
            (0.08, "inflate"),
            (0.2, "seal"),
            (0.5, "vent"),
        ]);
        let w = windows_of(&s, 0.4);
        assert_eq!(
            w,
            vec![
                (ValveAction::Inflate, 0.0, 0.03),
                (ValveAction::Vent, 0.05, 0.08),
                (ValveAction::Inflate, 0.08, 0.2)
            ]
        );
        let (slots, times) = from_schedules([("knee", &s)].into_iter(), 0.4).unwrap();
        assert!(!is_single(&slots, 1));
        let back = schedule_of(&slots, &times, 0).unwrap();
        for t in [0.0, 0.01, 0.03, 0.04, 0.05, 0.07, 0.08, 0.1, 0.2, 0.3] {
            assert_eq!(back.state_at(t), s.state_at(t), "t = {t}");
        }
        // Still open at the horizon: closes there. Never inflating: an error naming the valve.
        assert_eq!(
            windows_of(&sched(&[(0.1, "inflate")]), 0.4),
            vec![(ValveAction::Inflate, 0.1, 0.4)]
        );
        let e = from_schedules([("hip_l", &sched(&[(0.0, "vent")]))].into_iter(), 0.4).unwrap_err();
        assert!(e.to_string().contains("hip_l"), "{e}");
        assert!(is_single(&single(3), 3));
        assert!(check(&slots, 1).is_ok());
        let e = check(&slots, 2).unwrap_err().to_string();
        assert!(e.contains("actuator 1 has no inflate window"), "{e}");
        let seal = [Slot {
            actuator: 0,
            action: ValveAction::Seal,
        }];
        assert!(check(&seal, 1).unwrap_err().to_string().contains("a seal window"));
        let beyond = [Slot {
            actuator: 3,
            action: ValveAction::Inflate,
        }];
        assert!(
            check(&beyond, 1)
                .unwrap_err()
                .to_string()
                .contains("of one of the 1 actuators")
        );
    }

    #[test]
    fn clamped_windows_are_ordered_long_enough_and_inside_the_horizon() {
        let slots = vec![
            Slot {
                actuator: 0,
                action: ValveAction::Inflate,
            },
            Slot {
                actuator: 0,
                action: ValveAction::Vent,
            },
            Slot {
                actuator: 1,
                action: ValveAction::Inflate,
            },
        ];
        let mut w = vec![(-0.01, 0.05), (0.04, 0.041), (0.39, 0.45)];
        clamp(&slots, &mut w, 0.4, f64::INFINITY);
        assert_eq!(w[0], (0.0, 0.05));
        assert_eq!(w[1], (0.05, 0.05 + MIN_WINDOW));
        assert!((w[2].1 - 0.4).abs() < 1e-15 && w[2].0 <= 0.4 - MIN_WINDOW);
        assert_eq!(bounds(&slots, &w, 1, false, 0.4, 1.0), (0.05, 0.05));
        assert_eq!(bounds(&slots, &w, 0, true, 0.4, 1.0), (MIN_WINDOW, 0.05));
        assert_eq!(bounds(&slots, &w, 1, true, 0.4, 1.0).1, 0.4);
        // `latest` (a countermovement's sink) bounds a muscle's first opening, not its later
        // windows'.
        assert_eq!(bounds(&slots, &w, 0, false, 0.4, 0.01), (0.0, 0.01));
        assert_eq!(bounds(&slots, &w, 1, false, 0.4, 0.01), (0.05, 0.05));
        let mut late = vec![(0.02, 0.05), (0.06, 0.08), (0.03, 0.2)];
        clamp(&slots, &mut late, 0.4, 0.01);
        assert_eq!(late, vec![(0.01, 0.05), (0.06, 0.08), (0.01, 0.2)]);
    }
}
