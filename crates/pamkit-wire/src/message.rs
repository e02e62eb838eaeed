//! The protocol's messages. The host sends Hello, the schedule (Begin then chunks), Arm, Fire,
//! Abort and Heartbeat; the controller answers each with Ack or Nack and streams Started,
//! Switched, Samples, Done and Fault.

use serde::{Deserialize, Serialize};

use crate::block::{SampleBlock, SensorScale};
use crate::schedule::{Event, ValveState};
use crate::{CHUNK_EVENTS, MAX_SENSORS};

/// One message of the protocol.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Message {
    /// Host → controller: open a session.
    Hello {
        /// The host's [`crate::PROTOCOL_VERSION`].
        protocol: u16,
    },
    /// Controller → host: the session is open.
    HelloAck {
        /// The controller's [`crate::PROTOCOL_VERSION`].
        protocol: u16,
        /// Valve channels it drives.
        valves: u8,
        /// Pressure sensors in each sample: one per valve channel, then the source tank.
        sensors: u8,
        /// Most schedule events it stores.
        max_events: u16,
        /// How its sensors' codes map to gauge pressure.
        scale: SensorScale,
    },
    /// Host → controller: a schedule of `events` events follows in chunks; its
    /// [`crate::schedule_crc`] is `crc32`. Discards any earlier schedule.
    ScheduleBegin {
        /// Number of events.
        events: u16,
        /// CRC-32 of the whole schedule.
        crc32: u32,
    },
    /// Host → controller: events `first .. first + count` of the schedule.
    ScheduleChunk {
        /// Index of the first event in this chunk.
        first: u16,
        /// Events used in `events` (the rest are padding).
        count: u8,
        /// The events.
        events: [Event; CHUNK_EVENTS],
    },
    /// Host → controller: validate the uploaded schedule and get ready to fire.
    Arm {
        /// Pressure sampling rate for the run, Hz (1 to [`crate::MAX_SAMPLE_HZ`]).
        sample_hz: u16,
        /// Low-pass filter the reported pressures (the thesis' 20-tap FIR, 10 Hz cutoff).
        filter: bool,
    },
    /// Host → controller: run the armed schedule `delay_us` from now.
    Fire {
        /// Delay before the schedule's time zero, µs.
        delay_us: u32,
    },
    /// Host → controller: stop and vent every muscle.
    Abort,
    /// Host → controller: the host is alive (at least every 100 ms; see
    /// [`crate::HEARTBEAT_TIMEOUT_US`]). Not acknowledged; any other host message also counts.
    Heartbeat,
    /// Controller → host: the schedule started at MCU time `t0_us`.
    Started {
        /// MCU clock at the schedule's time zero, µs.
        t0_us: u64,
        /// Every valve channel's state then, two bits each ([`ValveState::pack`]).
        valves: u16,
    },
    /// Controller → host: during a run, valve `channel` switched to `state` at MCU time `t_us`.
    Switched {
        /// MCU clock, µs.
        t_us: u64,
        /// The channel.
        channel: u8,
        /// Its new state.
        state: ValveState,
    },
    /// Controller → host: consecutive pressure samples of the run.
    Samples(SampleBlock),
    /// Controller → host: the schedule and its sampling window ended.
    Done {
        /// Samples taken.
        samples: u32,
        /// Samples that could not be sent (link too slow) and were dropped.
        dropped: u32,
    },
    /// Controller → host: the command with sequence number `seq` was accepted.
    Ack {
        /// The command's sequence number.
        seq: u16,
    },
    /// Controller → host: the command with sequence number `seq` was refused.
    Nack {
        /// The command's sequence number.
        seq: u16,
        /// Why.
        reason: NackReason,
    },
    /// Controller → host: the controller vented every muscle and stopped.
    Fault {
        /// Why.
        reason: FaultReason,
    },
}

/// One pressure sample as the host records it (decoded from a [`SampleBlock`], with the valve
/// states the [`Message::Switched`] messages give at its time).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Sample {
    /// MCU clock when it was due, µs.
    pub t_us: u64,
    /// Every valve channel's state, two bits each ([`crate::ValveState::pack`]).
    pub valves: u16,
    /// Sensors used in `pressures_pa`.
    pub count: u8,
    /// Gauge pressures (above atmosphere), Pa: the muscles in channel order, then the tank.
    pub pressures_pa: [i32; MAX_SENSORS],
}

/// Why a command was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum NackReason {
    /// The protocol versions differ.
    Version {
        /// The controller's version.
        supported: u16,
    },
    /// The command is not allowed in the controller's current state.
    State,
    /// The schedule holds more events than the controller stores.
    TooManyEvents {
        /// The most it stores.
        max: u16,
    },
    /// A chunk is out of order or past the announced length.
    Chunk {
        /// The event index the controller expected next.
        expected: u16,
    },
    /// Arm before every announced event arrived.
    Incomplete {
        /// Events received.
        received: u16,
    },
    /// The schedule's CRC-32 differs from the announced one.
    Crc {
        /// The CRC-32 the controller computed.
        computed: u32,
    },
    /// Event times go backwards.
    NotMonotone {
        /// Index of the first event earlier than its predecessor.
        index: u16,
    },
    /// The schedule runs longer than the controller allows.
    TooLong {
        /// The longest schedule allowed, µs.
        max_us: u32,
    },
    /// An event names a channel the controller does not drive.
    UnknownChannel {
        /// Index of the event.
        index: u16,
        /// The channel it names.
        channel: u8,
    },
    /// The sampling rate is out of range.
    SampleRate {
        /// The highest rate allowed, Hz.
        max_hz: u16,
    },
    /// The schedule is empty.
    Empty,
    /// The fire delay is longer than the controller allows.
    Delay {
        /// The longest delay allowed, µs.
        max_us: u32,
    },
    /// The message is one the controller sends, not one it takes.
    Unexpected,
    /// A frame failed its CRC or its framing; `seq` is the controller's guess (the one after
    /// the last command it answered). The host resends its pending command.
    Corrupt,
}

/// Why the controller vented every muscle and stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum FaultReason {
    /// No heartbeat for [`crate::HEARTBEAT_TIMEOUT_US`].
    HeartbeatLost,
    /// A sensor read above the configured limit.
    OverPressure {
        /// The sensor (channel order, the tank last).
        sensor: u8,
        /// What it read, gauge Pa.
        pressure_pa: i32,
    },
    /// The host sent Abort.
    Aborted,
}
