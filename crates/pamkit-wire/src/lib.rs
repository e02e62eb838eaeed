//! The valve-controller protocol (the hardware loop of thesis §5.2, run on the
//! microcontroller's own timer): messages between the pamkit host and the firmware, and their
//! framing on a byte stream (UART or USB CDC).
//!
//! A frame is `COBS(seq ‖ postcard(message) ‖ CRC-16) ‖ 0x00`: a 16-bit little-endian sequence
//! number, the postcard encoding of a [`Message`], and a CRC-16/IBM-SDLC of both, little-endian.
//! The zero byte delimits frames, so a receiver resynchronises after any corrupted byte.
//!
//! Units on the wire are integers: times in microseconds of the microcontroller's clock,
//! pressures in gauge pascals (above atmosphere).

#![no_std]
#![forbid(unsafe_code)]
#![deny(missing_docs)]
#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::indexing_slicing,
        clippy::unreachable,
        clippy::todo,
        clippy::unimplemented
    )
)]

#[cfg(test)]
extern crate std;

pub mod block;
pub mod frame;
pub mod message;
pub mod schedule;
pub mod unpack;

pub use block::{BLOCK_BYTES, CODE_BITS, CODE_MAX, SampleBlock, SensorScale};
pub use frame::{FrameDecoder, FrameError, MAX_FRAME, encode_frame};
pub use message::{FaultReason, Message, NackReason, Sample};
pub use schedule::{Event, ValveState, schedule_crc};
pub use unpack::Unpacker;

/// Protocol version, exchanged in [`Message::Hello`] / [`Message::HelloAck`].
pub const PROTOCOL_VERSION: u16 = 2;
/// Most valve channels a controller can drive.
pub const MAX_VALVES: usize = 8;
/// Most pressure sensors in a [`SampleBlock`] (one per muscle plus the source tank).
pub const MAX_SENSORS: usize = MAX_VALVES + 1;
/// Schedule events carried by one [`Message::ScheduleChunk`].
pub const CHUNK_EVENTS: usize = 8;
/// Default pressure sampling rate, Hz (thesis §5.2: 100 Hz).
pub const DEFAULT_SAMPLE_HZ: u16 = 100;
/// Highest sampling rate a controller accepts, Hz.
pub const MAX_SAMPLE_HZ: u16 = 1000;
/// A controller vents every muscle when no heartbeat arrives for this long, µs.
pub const HEARTBEAT_TIMEOUT_US: u64 = 250_000;
