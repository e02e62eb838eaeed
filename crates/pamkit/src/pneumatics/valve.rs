//! Burst-inflation valve schedules (thesis §4.1): each muscle's valve connects it to the
//! tank (inflate), closes (seal) or opens to atmosphere (vent) at given times.
//!
//! Two switching models: hard switching for simulation, and the sigmoid blend of thesis
//! Eqs. 5.12–5.13 for planning, where every switch at time tᵢ is smoothed as
//! S((t − tᵢ)/c) with time constant c.

/// What the valve does from an event on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ValveAction {
    /// Connect the muscle to the source tank.
    Inflate,
    /// Close: the muscle's air mass is held.
    Seal,
    /// Connect the muscle to atmosphere.
    Vent,
}

impl ValveAction {
    /// Lower-case name as written in schedule files.
    pub fn name(self) -> &'static str {
        match self {
            ValveAction::Inflate => "inflate",
            ValveAction::Seal => "seal",
            ValveAction::Vent => "vent",
        }
    }

    /// Parse "inflate" / "open", "seal" / "close", "vent".
    pub fn parse(s: &str) -> Option<Self> {
        match s.trim() {
            "inflate" | "open" => Some(ValveAction::Inflate),
            "seal" | "close" => Some(ValveAction::Seal),
            "vent" | "exhaust" => Some(ValveAction::Vent),
            _ => None,
        }
    }
}

/// One switch of a valve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ValveEvent {
    /// Time of the switch, s.
    pub time: f64,
    /// State from this time on.
    pub action: ValveAction,
}

/// Why a schedule is invalid.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ValveError {
    /// A time is NaN or infinite.
    #[error("valve event {index}: time {time} s is not finite")]
    NotFinite {
        /// Event index.
        index: usize,
        /// The time.
        time: f64,
    },
    /// Events out of order.
    #[error(
        "valve events must be in time order: event {index} at {time} s comes before the previous one at {previous} s"
    )]
    OutOfOrder {
        /// Event index.
        index: usize,
        /// Its time, s.
        time: f64,
        /// The previous event's time, s.
        previous: f64,
    },
    /// A window that closes before it opens.
    #[error("valve closes at {close} s before it opens at {open} s")]
    ClosesBeforeOpening {
        /// Opening time, s.
        open: f64,
        /// Closing time, s.
        close: f64,
    },
}

/// A valve's events in time order; the valve is sealed before the first event.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ValveSchedule {
    events: Vec<ValveEvent>,
}

/// The logistic sigmoid S(x) = 1/(1 + e^−x), thesis Eq. 5.12.
#[inline]
pub fn sigmoid(x: f64) -> f64 {
    if x >= 0.0 {
        1.0 / (1.0 + (-x).exp())
    } else {
        let e = x.exp();
        e / (1.0 + e)
    }
}

/// Valve opening weights at one instant: how much the muscle is connected to each side (0…1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ValveOpening {
    /// Weight of the tank connection.
    pub inflate: f64,
    /// Weight of the atmosphere connection.
    pub vent: f64,
}

impl ValveSchedule {
    /// A schedule from events, checked for finite times in non-decreasing order.
    pub fn new(events: Vec<ValveEvent>) -> Result<Self, ValveError> {
        for (i, e) in events.iter().enumerate() {
            if !e.time.is_finite() {
                return Err(ValveError::NotFinite { index: i, time: e.time });
            }
            if i > 0 && e.time < events[i - 1].time {
                return Err(ValveError::OutOfOrder {
                    index: i,
                    time: e.time,
                    previous: events[i - 1].time,
                });
            }
        }
        Ok(Self { events })
    }

    /// A schedule from `(time s, action)` pairs, checked as [`Self::new`] checks events.
    pub fn from_pairs(pairs: &[(f64, ValveAction)]) -> Result<Self, ValveError> {
        Self::new(
            pairs
                .iter()
                .map(|&(time, action)| ValveEvent { time, action })
                .collect(),
        )
    }

    /// The thesis' single window: inflate at `open`, seal at `close` (both s).
    pub fn window(open: f64, close: f64) -> Result<Self, ValveError> {
        if close < open {
            return Err(ValveError::ClosesBeforeOpening { open, close });
        }
        Self::new(vec![
            ValveEvent {
                time: open,
                action: ValveAction::Inflate,
            },
            ValveEvent {
                time: close,
                action: ValveAction::Seal,
            },
        ])
    }

    /// Replace the schedule by the single window inflate at `open`, seal at `close`,
    /// reusing its storage (no allocation once it has held two events).
    pub fn set_window(&mut self, open: f64, close: f64) -> Result<(), ValveError> {
        if !(open.is_finite() && close.is_finite()) {
            return Err(ValveError::NotFinite {
                index: 0,
                time: if open.is_finite() { close } else { open },
            });
        }
        if close < open {
            return Err(ValveError::ClosesBeforeOpening { open, close });
        }
        self.events.clear();
        self.events.push(ValveEvent {
            time: open,
            action: ValveAction::Inflate,
        });
        self.events.push(ValveEvent {
            time: close,
            action: ValveAction::Seal,
        });
        Ok(())
    }

    /// Become a copy of `other`, reusing this schedule's storage.
    pub fn assign_from(&mut self, other: &ValveSchedule) {
        self.events.clear();
        self.events.extend_from_slice(&other.events);
    }

    /// The events, in time order.
    pub fn events(&self) -> &[ValveEvent] {
        &self.events
    }

    /// Hard switching: the valve state at time `t` (an event takes effect at its own time).
    pub fn state_at(&self, t: f64) -> ValveAction {
        self.events
            .iter()
            .take_while(|e| e.time <= t)
            .last()
            .map_or(ValveAction::Seal, |e| e.action)
    }

    /// The first switch strictly after `t`, s (for splitting integration steps).
    pub fn next_switch_after(&self, t: f64) -> Option<f64> {
        self.events.iter().map(|e| e.time).find(|&s| s > t)
    }

    /// Hard-switched opening at `t`.
    pub fn opening(&self, t: f64) -> ValveOpening {
        match self.state_at(t) {
            ValveAction::Inflate => ValveOpening {
                inflate: 1.0,
                vent: 0.0,
            },
            ValveAction::Vent => ValveOpening {
                inflate: 0.0,
                vent: 1.0,
            },
            ValveAction::Seal => ValveOpening {
                inflate: 0.0,
                vent: 0.0,
            },
        }
    }

    /// Sigmoid-blended opening at `t` with time constant `c` (s), thesis Eqs. 5.12–5.13:
    /// each interval [tᵢ, tᵢ₊₁) weighs S((t − tᵢ)/c) − S((t − tᵢ₊₁)/c); the weights of
    /// all intervals (and of the sealed start) add up to one.
    pub fn blended_opening(&self, t: f64, c: f64) -> ValveOpening {
        let mut out = ValveOpening {
            inflate: 0.0,
            vent: 0.0,
        };
        let n = self.events.len();
        for (i, e) in self.events.iter().enumerate() {
            let start = sigmoid((t - e.time) / c);
            let end = if i + 1 < n {
                sigmoid((t - self.events[i + 1].time) / c)
            } else {
                0.0
            };
            let w = start - end;
            match e.action {
                ValveAction::Inflate => out.inflate += w,
                ValveAction::Vent => out.vent += w,
                ValveAction::Seal => {}
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn schedule() -> ValveSchedule {
        ValveSchedule::new(vec![
            ValveEvent {
                time: 0.0,
                action: ValveAction::Inflate,
            },
            ValveEvent {
                time: 0.15,
                action: ValveAction::Seal,
            },
            ValveEvent {
                time: 0.4,
                action: ValveAction::Vent,
            },
        ])
        .unwrap()
    }

    #[test]
    fn hard_switching_follows_events() {
        let s = schedule();
        assert_eq!(s.state_at(-0.1), ValveAction::Seal);
        assert_eq!(s.state_at(0.0), ValveAction::Inflate);
        assert_eq!(s.state_at(0.149), ValveAction::Inflate);
        assert_eq!(s.state_at(0.15), ValveAction::Seal);
        assert_eq!(s.state_at(1.0), ValveAction::Vent);
        assert_eq!(s.next_switch_after(0.0), Some(0.15));
        assert_eq!(s.next_switch_after(0.4), None);
    }

    #[test]
    fn sigmoid_blend_is_a_partition_and_tends_to_hard_switching() {
        let s = schedule();
        for i in 0..200 {
            let t = -0.05 + 0.003 * i as f64;
            let b = s.blended_opening(t, 1e-3);
            assert!(b.inflate >= 0.0 && b.vent >= 0.0 && b.inflate + b.vent <= 1.0 + 1e-12);
            // 5 time constants from a switch the blend equals hard switching to 1 %.
            let near = s.events().iter().any(|e| (e.time - t).abs() < 5e-3);
            if !near {
                let h = s.opening(t);
                assert!(
                    (b.inflate - h.inflate).abs() < 1e-2 && (b.vent - h.vent).abs() < 1e-2,
                    "t = {t}"
                );
            }
        }
        // At a switch time the blend is half way.
        let b = s.blended_opening(0.15, 1e-3);
        assert!((b.inflate - 0.5).abs() < 1e-9);
    }

    #[test]
    fn thesis_window_matches_eq_5_13() {
        let (to, tc, c) = (0.02, 0.15, 1e-3);
        let s = ValveSchedule::window(to, tc).unwrap();
        for i in 0..100 {
            let t = 0.002 * i as f64;
            let eq = sigmoid((t - to) / c) - sigmoid((t - tc) / c);
            assert!((s.blended_opening(t, c).inflate - eq).abs() < 1e-15);
        }
    }

    #[test]
    fn set_window_and_assign_reuse_the_schedule() {
        let mut s = schedule();
        s.set_window(0.02, 0.17).unwrap();
        assert_eq!(s, ValveSchedule::window(0.02, 0.17).unwrap());
        assert!(s.set_window(0.2, 0.1).is_err());
        let other = schedule();
        s.assign_from(&other);
        assert_eq!(s, other);
    }

    #[test]
    fn bad_schedules_are_rejected() {
        assert!(matches!(
            ValveSchedule::window(0.2, 0.1),
            Err(ValveError::ClosesBeforeOpening { .. })
        ));
        let e = ValveSchedule::new(vec![
            ValveEvent {
                time: 0.2,
                action: ValveAction::Inflate,
            },
            ValveEvent {
                time: 0.1,
                action: ValveAction::Seal,
            },
        ]);
        assert!(e.unwrap_err().to_string().contains("0.1 s"));
        assert!(
            ValveSchedule::new(vec![ValveEvent {
                time: f64::NAN,
                action: ValveAction::Vent
            }])
            .is_err()
        );
        assert!(sigmoid(-800.0) >= 0.0 && sigmoid(800.0) <= 1.0);
    }
}
