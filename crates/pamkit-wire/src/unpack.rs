//! The receiving end of a run's stream: [`SampleBlock`]s back into [`Sample`]s, each with the
//! valve states in force when it was due (from Started and the Switched messages).

use crate::block::{SampleBlock, SensorScale};
use crate::message::Sample;
use crate::schedule::ValveState;

/// Valve switches held until the samples after them arrive: a run switches each of its
/// schedule's events (at most 64 on pamkit's controller) and vents up to eight valves.
pub const PENDING_SWITCHES: usize = 128;

/// A switch: MCU µs, channel, new state.
type Switch = (u64, u8, ValveState);

/// Rebuilds samples from one run's messages, in the order they arrive.
pub struct Unpacker {
    scale: SensorScale,
    valves: u16,
    pending: [Switch; PENDING_SWITCHES],
    head: usize,
    len: usize,
}

impl Unpacker {
    /// An unpacker for a controller whose codes map to pressure by `scale`; every valve vented
    /// (code 2 in every two bits) until [`Unpacker::started`] says otherwise.
    pub const fn new(scale: SensorScale) -> Self {
        Unpacker {
            scale,
            valves: 0xAAAA,
            pending: [(0, 0, ValveState::Vent); PENDING_SWITCHES],
            head: 0,
            len: 0,
        }
    }

    /// The run started with the valve states `valves` ([`ValveState::pack`]).
    pub fn started(&mut self, valves: u16) {
        self.valves = valves;
    }

    /// A valve switched; false if more switches wait than [`PENDING_SWITCHES`] (it is lost).
    pub fn switched(&mut self, t_us: u64, channel: u8, state: ValveState) -> bool {
        if self.len == PENDING_SWITCHES {
            return false;
        }
        match self.pending.get_mut((self.head + self.len) % PENDING_SWITCHES) {
            Some(slot) => *slot = (t_us, channel, state),
            None => return false,
        }
        self.len += 1;
        true
    }

    /// The valve states now (after every switch applied so far).
    pub fn valves(&self) -> u16 {
        self.valves
    }

    /// Apply the waiting switches made at or before `t_us`.
    fn advance(&mut self, t_us: u64) {
        while self.len > 0 {
            let Some(&(t, channel, state)) = self.pending.get(self.head) else {
                break;
            };
            if t > t_us {
                break;
            }
            let shift = 2 * u32::from(channel);
            if shift < 16 {
                self.valves = (self.valves & !(0b11 << shift)) | (u16::from(state.code()) << shift);
            }
            self.head = (self.head + 1) % PENDING_SWITCHES;
            self.len -= 1;
        }
    }

    /// Sample `i` of `block`, with the valve states at its time (call in time order); None past
    /// the block's samples or for a block inconsistent with its own sensor count.
    pub fn sample(&mut self, block: &SampleBlock, i: usize) -> Option<Sample> {
        let pressures_pa = block.pressures_pa(i, &self.scale)?;
        let t_us = block.time_us(i);
        self.advance(t_us);
        Some(Sample {
            t_us,
            valves: self.valves,
            count: block.sensors,
            pressures_pa,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn switches_that_arrive_before_their_samples_apply_from_their_own_time() {
        let scale = SensorScale::transducer(689_476);
        let mut u = Unpacker::new(scale);
        u.started(ValveState::pack(&[ValveState::Vent, ValveState::Vent]));
        // The controller reports a switch at once and the block of samples around it later.
        assert!(u.switched(3_000, 1, ValveState::Inflate));
        assert!(u.switched(5_000, 0, ValveState::Seal));
        let mut b = SampleBlock::new(1_000, 1_000, 3);
        for k in 0..6u16 {
            assert!(b.push(&[k, 100 + k, 6_000]));
        }
        let got: std::vec::Vec<Sample> = (0..6).map_while(|i| u.sample(&b, i)).collect();
        assert_eq!(got.len(), 6);
        let vent = ValveState::Vent;
        let want = [
            [vent, vent],
            [vent, vent],
            [vent, ValveState::Inflate],
            [vent, ValveState::Inflate],
            [ValveState::Seal, ValveState::Inflate],
            [ValveState::Seal, ValveState::Inflate],
        ];
        for (i, (s, w)) in got.iter().zip(want).enumerate() {
            assert_eq!(s.t_us, 1_000 * (i as u64 + 1));
            assert_eq!(s.valves, ValveState::pack(&w), "sample {i}");
            assert_eq!(s.pressures_pa[1], scale.pressure_pa(100 + i as u16));
            assert_eq!(s.count, 3);
        }
        assert_eq!(u.sample(&b, 6), None);
    }

    #[test]
    fn too_many_waiting_switches_are_refused_not_overwritten() {
        let mut u = Unpacker::new(SensorScale::transducer(1_000_000));
        for k in 0..PENDING_SWITCHES {
            assert!(u.switched(k as u64, 0, ValveState::Seal));
        }
        assert!(!u.switched(9_999, 0, ValveState::Inflate));
    }
}
