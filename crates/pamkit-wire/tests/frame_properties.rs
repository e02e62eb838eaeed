//! Properties of the framing on arbitrary input: no panic, every frame found again, every
//! corruption of a frame rejected.

use pamkit_wire::{Event, FrameDecoder, MAX_FRAME, Message, SampleBlock, ValveState, encode_frame};
use proptest::prelude::*;

fn state() -> impl Strategy<Value = ValveState> {
    prop_oneof![
        Just(ValveState::Seal),
        Just(ValveState::Inflate),
        Just(ValveState::Vent)
    ]
}

fn message() -> impl Strategy<Value = Message> {
    let event = (any::<u32>(), any::<u8>(), state()).prop_map(|(t_us, channel, state)| Event { t_us, channel, state });
    prop_oneof![
        any::<u16>().prop_map(|protocol| Message::Hello { protocol }),
        (any::<u16>(), any::<u8>(), proptest::array::uniform8(event))
            .prop_map(|(first, count, events)| { Message::ScheduleChunk { first, count, events } }),
        (any::<u16>(), any::<bool>()).prop_map(|(sample_hz, filter)| Message::Arm { sample_hz, filter }),
        any::<u32>().prop_map(|delay_us| Message::Fire { delay_us }),
        Just(Message::Heartbeat),
        (
            any::<u64>(),
            any::<u32>(),
            1u8..=9,
            proptest::collection::vec(any::<u16>(), 0..80)
        )
            .prop_map(|(t_us, period_us, sensors, codes)| {
                let mut b = SampleBlock::new(t_us, period_us, sensors);
                for sample in codes.chunks_exact(usize::from(sensors)) {
                    b.push(sample);
                }
                Message::Samples(b)
            }),
        (any::<u64>(), any::<u8>(), state()).prop_map(|(t_us, channel, state)| Message::Switched {
            t_us,
            channel,
            state
        }),
        (any::<u32>(), any::<u32>()).prop_map(|(samples, dropped)| Message::Done { samples, dropped }),
    ]
}

proptest! {
    #[test]
    fn arbitrary_bytes_never_panic_the_decoder(bytes in proptest::collection::vec(any::<u8>(), 0..2000)) {
        let mut d = FrameDecoder::new();
        for b in bytes {
            let _ = d.push(b);
        }
    }

    #[test]
    fn frames_between_noise_decode_and_a_flipped_byte_is_rejected(
        messages in proptest::collection::vec((any::<u16>(), message()), 1..6),
        noise in proptest::collection::vec(1u8..=255, 0..40),
        flip in (any::<prop::sample::Index>(), 1u8..=255),
    ) {
        let mut stream = noise.clone();
        stream.push(0);
        for (seq, m) in &messages {
            let mut buf = [0u8; MAX_FRAME];
            let n = encode_frame(*seq, m, &mut buf).unwrap();
            stream.extend_from_slice(&buf[..n]);
        }
        let mut d = FrameDecoder::new();
        let decoded: Vec<_> = stream.iter().filter_map(|&b| d.push(b)).filter_map(Result::ok).collect();
        let want: Vec<_> = messages.iter().map(|(s, m)| (*s, *m)).collect();
        // Noise may by chance decode as a frame only if its CRC matches; the frames follow it.
        prop_assert!(decoded.ends_with(&want));

        let (seq, m) = messages[0];
        let mut buf = [0u8; MAX_FRAME];
        let n = encode_frame(seq, &m, &mut buf).unwrap();
        let at = flip.0.index(n - 1);
        buf[at] ^= flip.1;
        let mut d = FrameDecoder::new();
        let good: Vec<_> = buf[..n].iter().filter_map(|&b| d.push(b)).filter_map(Result::ok).collect();
        prop_assert!(good.is_empty(), "a corrupted frame decoded: {good:?}");
    }
}
