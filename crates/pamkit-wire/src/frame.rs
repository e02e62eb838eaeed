//! Frames on a byte stream: `COBS(seq ‖ postcard(message) ‖ CRC-16) ‖ 0x00`.

use crate::message::Message;

/// Largest raw (un-stuffed) frame: sequence number, message (a full [`crate::SampleBlock`] at
/// its longest varints is 158 bytes), CRC.
const MAX_RAW: usize = 2 + 160 + 2;
/// Largest encoded frame including its zero delimiter, bytes: the size of a send buffer.
pub const MAX_FRAME: usize = cobs::max_encoding_length(MAX_RAW) + 1;

const CRC16: crc::Crc<u16> = crc::Crc::<u16>::new(&crc::CRC_16_IBM_SDLC);

/// Why a frame could not be encoded or decoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameError {
    /// The output buffer is too small (encoding), or a frame ran past [`MAX_FRAME`] bytes
    /// before its delimiter (decoding; the bytes up to the next delimiter are dropped).
    TooLong,
    /// The COBS stuffing is invalid.
    Cobs,
    /// Fewer bytes than a sequence number and a CRC.
    TooShort,
    /// The CRC-16 does not match the frame's contents.
    Crc {
        /// The CRC in the frame.
        received: u16,
        /// The CRC of its contents.
        computed: u16,
    },
    /// The message bytes are not a valid postcard [`Message`].
    Message,
}

impl core::fmt::Display for FrameError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            FrameError::TooLong => write!(f, "frame longer than {MAX_FRAME} bytes"),
            FrameError::Cobs => write!(f, "invalid COBS byte stuffing"),
            FrameError::TooShort => write!(f, "frame shorter than a sequence number and a CRC (4 bytes)"),
            FrameError::Crc { received, computed } => {
                write!(
                    f,
                    "CRC-16 mismatch: frame says {received:#06x}, contents give {computed:#06x}"
                )
            }
            FrameError::Message => write!(f, "not a valid message of this protocol version"),
        }
    }
}

/// Encode `message` with sequence number `seq` into `out` (at least [`MAX_FRAME`] bytes is
/// always enough), delimiter included; returns the frame's length.
pub fn encode_frame(seq: u16, message: &Message, out: &mut [u8]) -> Result<usize, FrameError> {
    let mut raw = [0u8; MAX_RAW];
    let (head, rest) = raw.split_at_mut(2);
    head.copy_from_slice(&seq.to_le_bytes());
    let (room, _) = rest.split_at_mut(MAX_RAW - 4);
    let body = postcard::to_slice(message, room)
        .map_err(|_| FrameError::TooLong)?
        .len();
    let n = 2 + body;
    let crc = CRC16.checksum(raw.get(..n).ok_or(FrameError::TooLong)?);
    raw.get_mut(n..n + 2)
        .ok_or(FrameError::TooLong)?
        .copy_from_slice(&crc.to_le_bytes());
    let encoded =
        cobs::try_encode(raw.get(..n + 2).ok_or(FrameError::TooLong)?, out).map_err(|_| FrameError::TooLong)?;
    let end = out.get_mut(encoded).ok_or(FrameError::TooLong)?;
    *end = 0;
    Ok(encoded + 1)
}

/// Decode one frame's stuffed bytes (without its delimiter) in place.
fn decode(stuffed: &mut [u8]) -> Result<(u16, Message), FrameError> {
    let n = cobs::decode_in_place(stuffed).map_err(|_| FrameError::Cobs)?;
    let raw = stuffed.get(..n).ok_or(FrameError::Cobs)?;
    let [s0, s1, middle @ .., c0, c1] = raw else {
        return Err(FrameError::TooShort);
    };
    let received = u16::from_le_bytes([*c0, *c1]);
    let computed = CRC16.checksum(raw.get(..n - 2).ok_or(FrameError::TooShort)?);
    if received != computed {
        return Err(FrameError::Crc { received, computed });
    }
    let seq = u16::from_le_bytes([*s0, *s1]);
    let (message, rest) = postcard::take_from_bytes(middle).map_err(|_| FrameError::Message)?;
    if !rest.is_empty() {
        return Err(FrameError::Message);
    }
    Ok((seq, message))
}

/// Splits a byte stream into frames: feed it bytes as they arrive.
pub struct FrameDecoder {
    buf: [u8; MAX_FRAME],
    len: usize,
    overflowed: bool,
}

impl Default for FrameDecoder {
    fn default() -> Self {
        Self::new()
    }
}

impl FrameDecoder {
    /// An empty decoder.
    pub const fn new() -> Self {
        FrameDecoder {
            buf: [0; MAX_FRAME],
            len: 0,
            overflowed: false,
        }
    }

    /// Feed one byte. At a delimiter, returns the frame it ends (`(seq, message)`) or why it is
    /// invalid; empty frames (consecutive delimiters) are skipped.
    pub fn push(&mut self, byte: u8) -> Option<Result<(u16, Message), FrameError>> {
        if byte != 0 {
            match self.buf.get_mut(self.len) {
                Some(slot) => {
                    *slot = byte;
                    self.len += 1;
                }
                None => self.overflowed = true,
            }
            return None;
        }
        let (len, overflowed) = (self.len, self.overflowed);
        self.len = 0;
        self.overflowed = false;
        if overflowed {
            return Some(Err(FrameError::TooLong));
        }
        if len == 0 {
            return None;
        }
        Some(self.buf.get_mut(..len).map_or(Err(FrameError::TooLong), decode))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::block::{BLOCK_BYTES, SampleBlock, SensorScale};
    use crate::message::{FaultReason, NackReason};
    use crate::schedule::{Event, ValveState};
    use crate::{CHUNK_EVENTS, MAX_SENSORS};

    fn full_block(t_us: u64, period_us: u32, sensors: u8) -> SampleBlock {
        let mut b = SampleBlock::new(t_us, period_us, sensors);
        let mut k = 0u32;
        while !b.is_full() {
            let codes: std::vec::Vec<u16> = (0..sensors)
                .map(|_| {
                    k = k.wrapping_mul(1_103_515_245).wrapping_add(12_345);
                    (k >> 8) as u16
                })
                .collect();
            assert!(b.push(&codes));
        }
        b
    }

    fn every_message() -> [Message; 15] {
        let e = Event {
            t_us: u32::MAX,
            channel: 7,
            state: ValveState::Vent,
        };
        [
            Message::Hello { protocol: 1 },
            Message::HelloAck {
                protocol: 1,
                valves: 4,
                sensors: 5,
                max_events: 64,
                scale: SensorScale {
                    zero_pa: i32::MIN,
                    step_mpa: u32::MAX,
                },
            },
            Message::ScheduleBegin {
                events: 8,
                crc32: 0xDEAD_BEEF,
            },
            Message::ScheduleChunk {
                first: 8,
                count: 8,
                events: [e; CHUNK_EVENTS],
            },
            Message::Arm {
                sample_hz: 1000,
                filter: true,
            },
            Message::Fire { delay_us: 500_000 },
            Message::Abort,
            Message::Heartbeat,
            Message::Started {
                t0_us: u64::MAX,
                valves: 0xFFFF,
            },
            Message::Switched {
                t_us: u64::MAX,
                channel: 7,
                state: ValveState::Inflate,
            },
            Message::Samples(full_block(u64::MAX, u32::MAX, MAX_SENSORS as u8)),
            Message::Done {
                samples: u32::MAX,
                dropped: 3,
            },
            Message::Ack { seq: 0 },
            Message::Nack {
                seq: u16::MAX,
                reason: NackReason::UnknownChannel { index: 3, channel: 9 },
            },
            Message::Fault {
                reason: FaultReason::OverPressure {
                    sensor: 4,
                    pressure_pa: i32::MAX,
                },
            },
        ]
    }

    type Decoded = std::vec::Vec<Result<(u16, Message), FrameError>>;

    fn decode_all(bytes: &[u8]) -> Decoded {
        let mut d = FrameDecoder::new();
        bytes.iter().filter_map(|&b| d.push(b)).collect()
    }

    #[test]
    fn every_message_round_trips_at_its_largest_and_the_frame_has_one_zero_at_its_end() {
        for (i, m) in every_message().iter().enumerate() {
            let mut buf = [0u8; MAX_FRAME];
            let n = encode_frame(i as u16 * 4099, m, &mut buf).unwrap();
            assert_eq!(buf[n - 1], 0);
            assert!(buf[..n - 1].iter().all(|&b| b != 0), "{m:?}");
            assert_eq!(decode_all(&buf[..n]), [Ok((i as u16 * 4099, *m))]);
        }
    }

    #[test]
    fn a_stream_of_frames_decodes_in_order_through_leading_zeros_and_garbage() {
        let mut stream = [0u8; 32 * MAX_FRAME];
        // Garbage before the first frame (a receiver started mid-frame) gives one error.
        stream[..3].copy_from_slice(&[0x13, 0x37, 0]);
        let mut n = 3;
        for (i, m) in every_message().iter().enumerate() {
            n += encode_frame(i as u16, m, &mut stream[n..]).unwrap();
        }
        let out = decode_all(&stream[..n]);
        assert_eq!(out.len(), 16);
        assert!(out[0].is_err());
        for (i, m) in every_message().iter().enumerate() {
            assert_eq!(out[i + 1], Ok((i as u16, *m)));
        }
    }

    #[test]
    fn any_single_corrupted_byte_is_detected_and_the_next_frame_still_decodes() {
        let m = Message::Samples(full_block(123_456_789, 1_000, 5));
        let mut good = [0u8; MAX_FRAME];
        let n = encode_frame(42, &m, &mut good).unwrap();
        for pos in 0..n - 1 {
            for flip in [0x01u8, 0x80, 0xFF] {
                let mut bad = [0u8; 2 * MAX_FRAME];
                bad[..n].copy_from_slice(&good[..n]);
                bad[pos] ^= flip;
                bad[n..2 * n].copy_from_slice(&good[..n]);
                let out = decode_all(&bad[..2 * n]);
                // A byte turned into 0 splits the frame in two: both halves are errors.
                let (last, corrupted) = out.split_last().unwrap();
                assert!(
                    !corrupted.is_empty() && corrupted.iter().all(Result::is_err),
                    "pos {pos} flip {flip:#x}: {out:?}"
                );
                assert_eq!(*last, Ok((42, m)));
            }
        }
    }

    #[test]
    fn a_block_of_sixteen_five_sensor_samples_is_a_155_byte_frame_so_1_khz_fits_115200_baud() {
        // An hour into the MCU's clock (a 5-byte varint), 1 kHz, four muscles and the tank.
        let m = Message::Samples(full_block(3_600_000_000, 1_000, 5));
        let mut buf = [0u8; MAX_FRAME];
        let n = encode_frame(9, &m, &mut buf).unwrap();
        // seq 2 + variant 1 + t 5 + period 2 + sensors 1 + count 1 + codes + CRC 2, + COBS 1 + 0.
        assert_eq!(n, 2 + 1 + 5 + 2 + 1 + 1 + BLOCK_BYTES + 2 + 1 + 1);
        let bytes_per_s = n as f64 * 1000.0 / 16.0;
        let line = 115_200.0 / 10.0;
        assert!(
            bytes_per_s / line < 0.85,
            "{:.1} % of the line",
            100.0 * bytes_per_s / line
        );
    }

    #[test]
    fn an_overlong_frame_is_one_error_and_small_buffers_are_refused() {
        let mut d = FrameDecoder::new();
        for _ in 0..3 * MAX_FRAME {
            assert_eq!(d.push(0x55), None);
        }
        assert_eq!(d.push(0), Some(Err(FrameError::TooLong)));
        // A heartbeat is 5 raw bytes (seq, variant, CRC): 6 stuffed plus the delimiter.
        let mut big = [0u8; MAX_FRAME];
        assert_eq!(encode_frame(0, &Message::Heartbeat, &mut big), Ok(7));
        for short in 0..7 {
            let mut buf = [0u8; 7];
            assert_eq!(
                encode_frame(0, &Message::Heartbeat, &mut buf[..short]),
                Err(FrameError::TooLong),
                "{short}"
            );
        }
        let mut exact = [0u8; 7];
        assert_eq!(encode_frame(0, &Message::Heartbeat, &mut exact), Ok(7));
    }

    #[test]
    fn a_valid_crc_over_a_foreign_payload_is_a_message_error() {
        // seq 1, then a variant index no Message has, then a correct CRC.
        let mut raw = [1u8, 0, 0x7F, 0, 0];
        let crc = CRC16.checksum(&raw[..3]).to_le_bytes();
        raw[3..].copy_from_slice(&crc);
        let mut buf = [0u8; 16];
        let n = cobs::try_encode(&raw, &mut buf).unwrap();
        let mut frame = std::vec::Vec::from(&buf[..n]);
        frame.push(0);
        assert_eq!(decode_all(&frame), [Err(FrameError::Message)]);
    }
}
