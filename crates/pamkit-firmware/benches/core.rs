//! What the controller spends per sample (on the host; a Cortex-M4F at 168 MHz is slower): a
//! poll that reads five sensors, filters them and queues the sample, and the sample's frame
//! encoded and decoded.

use criterion::{Criterion, criterion_group, criterion_main};
use pamkit_firmware::{Adc, Config, Controller, Timer, Valves};
use pamkit_wire::{
    CHUNK_EVENTS, Event, FrameDecoder, MAX_FRAME, Message, PROTOCOL_VERSION, ValveState, encode_frame, schedule_crc,
};
use std::hint::black_box;

struct Board {
    now: u64,
}
impl Timer for Board {
    fn now_us(&self) -> u64 {
        self.now
    }
}
impl Valves for Board {
    fn set(&mut self, _: u8, _: ValveState) {}
}
impl Adc for Board {
    fn read_pa(&mut self, sensor: u8) -> i32 {
        300_000 + i32::from(sensor) * 1000 + (self.now % 97) as i32
    }
}

/// A controller running a long schedule at 1 kHz, its outbox drained by the caller.
fn running() -> (Controller, Board) {
    let mut hw = Board { now: 0 };
    let mut c = Controller::new(Config::new(4));
    c.start(&mut hw);
    let events: Vec<Event> = (0..4)
        .map(|ch| Event {
            t_us: 1_900_000,
            channel: ch,
            state: ValveState::Seal,
        })
        .collect();
    let mut evs = [Event::EMPTY; CHUNK_EVENTS];
    evs[..4].copy_from_slice(&events);
    for m in [
        Message::Hello {
            protocol: PROTOCOL_VERSION,
        },
        Message::ScheduleBegin {
            events: 4,
            crc32: schedule_crc(&events),
        },
        Message::ScheduleChunk {
            first: 0,
            count: 4,
            events: evs,
        },
        Message::Arm {
            sample_hz: 1000,
            filter: true,
        },
        Message::Fire { delay_us: 0 },
    ] {
        c.handle(1, m, &mut hw);
    }
    (c, hw)
}

fn bench(c: &mut Criterion) {
    c.bench_function("controller_poll_sample_5_sensors_fir", |b| {
        let (mut ctl, mut hw) = running();
        b.iter(|| {
            hw.now = ctl.next_deadline_us();
            ctl.handle(2, Message::Heartbeat, &mut hw);
            ctl.poll(&mut hw);
            while let Some(m) = ctl.pop_outgoing() {
                black_box(m);
            }
            if hw.now > 1_800_000 {
                (ctl, hw) = running();
            }
        })
    });
    // A full block: sixteen 1 kHz samples of five sensors.
    let (mut ctl, mut hw) = running();
    let mut block = None;
    while block.is_none() && hw.now < 1_000_000 {
        hw.now = ctl.next_deadline_us();
        ctl.handle(2, Message::Heartbeat, &mut hw);
        ctl.poll(&mut hw);
        block = core::iter::from_fn(|| ctl.pop_outgoing()).find(|m| matches!(m, Message::Samples(_)));
    }
    let sample = block.expect("a block of samples");
    c.bench_function("encode_sample_block_frame", |b| {
        let mut buf = [0u8; MAX_FRAME];
        b.iter(|| encode_frame(black_box(7), black_box(&sample), &mut buf))
    });
    let mut buf = [0u8; MAX_FRAME];
    let n = encode_frame(7, &sample, &mut buf).expect("encodes");
    c.bench_function("decode_sample_block_frame", |b| {
        b.iter(|| {
            let mut d = FrameDecoder::new();
            let mut out = None;
            for &byte in &buf[..n] {
                if let Some(r) = d.push(byte) {
                    out = Some(r);
                }
            }
            black_box(out)
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
