//! Valve schedules on the wire: timed valve-state changes and their CRC-32.

use serde::{Deserialize, Serialize};

/// The state of one valve channel (a three-way valve per muscle, thesis §5.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ValveState {
    /// Closed: the muscle's air is held.
    Seal,
    /// Open to the source tank.
    Inflate,
    /// Open to atmosphere.
    Vent,
}

impl ValveState {
    /// The two-bit code of this state in [`crate::Sample::valves`] and [`crate::Message::Started`].
    pub const fn code(self) -> u8 {
        match self {
            ValveState::Seal => 0,
            ValveState::Inflate => 1,
            ValveState::Vent => 2,
        }
    }

    /// The state of a two-bit code; `None` for the unused code 3.
    pub const fn from_code(code: u8) -> Option<Self> {
        match code {
            0 => Some(ValveState::Seal),
            1 => Some(ValveState::Inflate),
            2 => Some(ValveState::Vent),
            _ => None,
        }
    }

    /// The states of every channel packed two bits each, channel 0 in the lowest bits.
    pub fn pack(states: &[ValveState]) -> u16 {
        states
            .iter()
            .take(crate::MAX_VALVES)
            .enumerate()
            .fold(0, |bits, (i, s)| bits | (u16::from(s.code()) << (2 * i)))
    }

    /// Channel `channel`'s state in packed bits ([`ValveState::pack`]).
    pub fn unpack(bits: u16, channel: usize) -> Option<Self> {
        if channel >= crate::MAX_VALVES {
            return None;
        }
        Self::from_code(((bits >> (2 * channel)) & 0b11) as u8)
    }
}

/// One schedule event: at `t_us` after the fire time, set `channel` to `state`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Event {
    /// Time after the schedule starts, µs.
    pub t_us: u32,
    /// Valve channel (0-based; the robot's actuator order).
    pub channel: u8,
    /// The state the valve switches to.
    pub state: ValveState,
}

impl Event {
    /// A placeholder for unused slots of a chunk.
    pub const EMPTY: Event = Event {
        t_us: 0,
        channel: 0,
        state: ValveState::Seal,
    };

    /// The event's canonical bytes, as the schedule CRC covers them: time (u32 LE), channel,
    /// state code.
    pub fn canonical_bytes(&self) -> [u8; 6] {
        let t = self.t_us.to_le_bytes();
        [t[0], t[1], t[2], t[3], self.channel, self.state.code()]
    }
}

/// The CRC-32/ISO-HDLC of a schedule's events in order, over [`Event::canonical_bytes`]: what
/// [`crate::Message::ScheduleBegin`] announces and the controller checks before it arms.
pub fn schedule_crc(events: &[Event]) -> u32 {
    let crc = crc::Crc::<u32>::new(&crc::CRC_32_ISO_HDLC);
    let mut digest = crc.digest();
    for e in events {
        digest.update(&e.canonical_bytes());
    }
    digest.finalize()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn packing_round_trips_every_channel() {
        let states = [
            ValveState::Inflate,
            ValveState::Seal,
            ValveState::Vent,
            ValveState::Inflate,
            ValveState::Vent,
            ValveState::Seal,
            ValveState::Seal,
            ValveState::Vent,
        ];
        let bits = ValveState::pack(&states);
        for (i, s) in states.iter().enumerate() {
            assert_eq!(ValveState::unpack(bits, i), Some(*s));
        }
        assert_eq!(ValveState::unpack(bits, 8), None);
        assert_eq!(ValveState::from_code(3), None);
    }

    #[test]
    fn the_schedule_crc_is_crc32_of_the_canonical_bytes_and_sees_order_and_content() {
        // CRC-32/ISO-HDLC check value of "123456789".
        assert_eq!(
            crc::Crc::<u32>::new(&crc::CRC_32_ISO_HDLC).checksum(b"123456789"),
            0xCBF4_3926
        );
        let a = Event {
            t_us: 150_000,
            channel: 2,
            state: ValveState::Seal,
        };
        let b = Event {
            t_us: 0,
            channel: 2,
            state: ValveState::Inflate,
        };
        let bytes: [u8; 12] = {
            let (x, y) = (b.canonical_bytes(), a.canonical_bytes());
            core::array::from_fn(|i| if i < 6 { x[i] } else { y[i - 6] })
        };
        assert_eq!(
            schedule_crc(&[b, a]),
            crc::Crc::<u32>::new(&crc::CRC_32_ISO_HDLC).checksum(&bytes)
        );
        assert_ne!(schedule_crc(&[b, a]), schedule_crc(&[a, b]));
        let c = Event { t_us: 150_001, ..a };
        assert_ne!(schedule_crc(&[b, a]), schedule_crc(&[b, c]));
    }
}
