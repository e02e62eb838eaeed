//! The controller against a mock board on a simulated clock.

use std::vec;
use std::vec::Vec;

use pamkit_wire::Sample;

use crate::outbox;

use super::*;

/// A board whose clock the test moves, with valve switches logged.
struct Mock {
    now: u64,
    valves: [ValveState; MAX_VALVES],
    switches: Vec<(u64, u8, ValveState)>,
    pressures: [i32; MAX_SENSORS],
    wake: u64,
}

impl Mock {
    fn new() -> Self {
        Mock {
            now: 1_000,
            valves: [ValveState::Seal; MAX_VALVES],
            switches: Vec::new(),
            pressures: [0; MAX_SENSORS],
            wake: 0,
        }
    }
}

impl Timer for Mock {
    fn now_us(&self) -> u64 {
        self.now
    }
    fn wake_at(&mut self, t_us: u64) {
        self.wake = t_us;
    }
}

impl Valves for Mock {
    fn set(&mut self, channel: u8, state: ValveState) {
        self.valves[usize::from(channel)] = state;
        self.switches.push((self.now, channel, state));
    }
}

impl Adc for Mock {
    fn read_pa(&mut self, sensor: u8) -> i32 {
        self.pressures[usize::from(sensor)]
    }
}

fn drain(c: &mut Controller) -> Vec<Message> {
    core::iter::from_fn(|| c.pop_outgoing()).collect()
}

/// The samples in a run's messages, rebuilt as the host does.
fn samples_of(out: &[Message], scale: SensorScale) -> Vec<Sample> {
    let mut u = pamkit_wire::Unpacker::new(scale);
    let mut samples = Vec::new();
    for m in out {
        match m {
            Message::Started { valves, .. } => u.started(*valves),
            Message::Switched { t_us, channel, state } => assert!(u.switched(*t_us, *channel, *state)),
            Message::Samples(b) => samples.extend((0..usize::from(b.count)).map(|i| u.sample(b, i).unwrap())),
            _ => {}
        }
    }
    samples
}

/// What a gauge pressure reads after the wire's 14-bit quantisation, Pa.
fn on_the_wire(scale: SensorScale, pa: i32) -> i32 {
    scale.pressure_pa(scale.code(pa as f32))
}

/// The jumping robot's default schedule: every valve inflates at 0 and seals at 150 ms.
fn default_schedule() -> Vec<Event> {
    let mut ev = Vec::new();
    for ch in 0..4 {
        ev.push(Event {
            t_us: 0,
            channel: ch,
            state: ValveState::Inflate,
        });
    }
    for ch in 0..4 {
        ev.push(Event {
            t_us: 150_000 + u32::from(ch) * 7,
            channel: ch,
            state: ValveState::Seal,
        });
    }
    ev
}

/// Send `events` in chunks, expecting an Ack for each.
fn upload(c: &mut Controller, hw: &mut Mock, events: &[Event], crc32: u32) -> Vec<Message> {
    let mut replies = Vec::new();
    c.handle(
        1,
        Message::ScheduleBegin {
            events: events.len() as u16,
            crc32,
        },
        hw,
    );
    replies.extend(drain(c));
    for (k, chunk) in events.chunks(CHUNK_EVENTS).enumerate() {
        let mut evs = [Event::EMPTY; CHUNK_EVENTS];
        evs[..chunk.len()].copy_from_slice(chunk);
        c.handle(
            2 + k as u16,
            Message::ScheduleChunk {
                first: (k * CHUNK_EVENTS) as u16,
                count: chunk.len() as u8,
                events: evs,
            },
            hw,
        );
        replies.extend(drain(c));
    }
    replies
}

fn session(valves: u8) -> (Controller, Mock) {
    let mut hw = Mock::new();
    let mut c = Controller::new(Config::new(valves));
    c.start(&mut hw);
    c.handle(
        0,
        Message::Hello {
            protocol: PROTOCOL_VERSION,
        },
        &mut hw,
    );
    assert_eq!(
        drain(&mut c),
        [Message::HelloAck {
            protocol: PROTOCOL_VERSION,
            valves,
            sensors: valves + 1,
            max_events: MAX_EVENTS as u16,
            scale: Config::new(valves).scale,
        }]
    );
    (c, hw)
}

/// A controller that has fired the default schedule now (no delay), sampling at `sample_hz`,
/// with its replies drained.
fn fired(sample_hz: u16) -> (Controller, Mock) {
    let (mut c, mut hw) = session(4);
    let ev = default_schedule();
    upload(&mut c, &mut hw, &ev, schedule_crc(&ev));
    c.handle(
        3,
        Message::Arm {
            sample_hz,
            filter: true,
        },
        &mut hw,
    );
    c.handle(4, Message::Fire { delay_us: 0 }, &mut hw);
    drain(&mut c);
    (c, hw)
}

/// Run the controller to `until` µs, polling exactly at each deadline it asks for (a board with
/// a compare interrupt), with a heartbeat every 50 ms.
fn run_until(c: &mut Controller, hw: &mut Mock, until: u64) -> Vec<Message> {
    let mut out = Vec::new();
    let mut next_beat = hw.now + 50_000;
    while hw.now < until {
        let next = c.next_deadline_us().min(next_beat).min(until);
        hw.now = next.max(hw.now);
        if hw.now >= next_beat {
            c.handle(999, Message::Heartbeat, hw);
            next_beat += 50_000;
        }
        c.poll(hw);
        out.extend(drain(c));
    }
    out
}

#[test]
fn boot_vents_every_muscle() {
    let mut hw = Mock::new();
    let mut c = Controller::new(Config::new(4));
    c.start(&mut hw);
    assert_eq!(hw.valves[..4], [ValveState::Vent; 4]);
    assert_eq!(c.state(), State::Idle);
}

#[test]
fn a_valid_schedule_runs_to_the_microsecond_and_samples_on_the_grid() {
    let (mut c, mut hw) = session(4);
    let ev = default_schedule();
    let replies = upload(&mut c, &mut hw, &ev, schedule_crc(&ev));
    assert_eq!(replies, [Message::Ack { seq: 1 }, Message::Ack { seq: 2 }]);
    assert_eq!(c.state(), State::Uploaded);
    c.handle(
        3,
        Message::Arm {
            sample_hz: 100,
            filter: true,
        },
        &mut hw,
    );
    assert_eq!(drain(&mut c), [Message::Ack { seq: 3 }]);
    assert_eq!(c.state(), State::Armed);
    hw.pressures = [1000, 2000, 3000, 4000, 448_000, 0, 0, 0, 0];
    hw.switches.clear();
    let fired = hw.now;
    c.handle(4, Message::Fire { delay_us: 20_000 }, &mut hw);
    assert_eq!(drain(&mut c), [Message::Ack { seq: 4 }]);
    let out = run_until(&mut c, &mut hw, fired + 1_000_000);
    let t0 = fired + 20_000;
    assert_eq!(out.iter().filter(|m| matches!(m, Message::Started { .. })).count(), 1);
    assert!(out.contains(&Message::Started {
        t0_us: t0,
        valves: ValveState::pack(&[ValveState::Vent; 4])
    }));
    // Every event at t0 + its time, exactly; then everything vents at the end.
    let expect: Vec<(u64, u8, ValveState)> = ev
        .iter()
        .map(|e| (t0 + u64::from(e.t_us), e.channel, e.state))
        .chain((0..4).map(|ch| (t0 + 150_021 + 500_000, ch, ValveState::Vent)))
        .collect();
    assert_eq!(hw.switches, expect);
    // The host is told of each switch, with its time.
    let told: Vec<(u64, u8, ValveState)> = out
        .iter()
        .filter_map(|m| match *m {
            Message::Switched { t_us, channel, state } => Some((t_us, channel, state)),
            _ => None,
        })
        .collect();
    assert_eq!(told, expect);
    let scale = c.config().scale;
    let samples = samples_of(&out, scale);
    // Sampling starts at Fire, every 10 ms, until the end (the tail after the last event).
    assert_eq!(samples[0].t_us, fired);
    assert!(samples.windows(2).all(|w| w[1].t_us - w[0].t_us == 10_000));
    assert_eq!(samples.len(), (20_000 + 150_021 + 500_000) / 10_000 + 1);
    // Constant pressures pass the filter unchanged (to the wire's 14-bit step); valve bits
    // follow the schedule.
    let wire = [1000, 2000, 3000, 4000, 448_000].map(|p| on_the_wire(scale, p));
    assert!(
        wire.iter()
            .zip([1000, 2000, 3000, 4000, 448_000])
            .all(|(w, p)| (w - p).abs() <= 27)
    );
    assert!(samples.iter().all(|s| s.count == 5 && s.pressures_pa[..5] == wire));
    // 100 Hz: a block goes every 100 ms (ten samples), so the host hears within a tenth of a
    // second.
    assert!(
        out.iter()
            .all(|m| !matches!(m, Message::Samples(b) if b.count > 10 || b.period_us != 10_000))
    );
    let at = |t: u64| samples.iter().find(|s| s.t_us == t).map(|s| s.valves);
    assert_eq!(at(fired), Some(ValveState::pack(&[ValveState::Vent; 4])));
    assert_eq!(at(t0 + 100_000), Some(ValveState::pack(&[ValveState::Inflate; 4])));
    assert_eq!(at(t0 + 160_000), Some(ValveState::pack(&[ValveState::Seal; 4])));
    assert_eq!(
        out.last(),
        Some(&Message::Done {
            samples: samples.len() as u32,
            dropped: 0
        })
    );
    assert_eq!(c.state(), State::Done);
    assert_eq!(hw.valves[..4], [ValveState::Vent; 4]);
}

#[test]
fn a_board_that_sends_nothing_drops_samples_and_counts_them() {
    let (mut c, mut hw) = fired(1000);
    let end = hw.now + 150_021 + 500_000;
    let mut beat = hw.now;
    while hw.now < end {
        hw.now = c.next_deadline_us().min(end);
        if hw.now >= beat + 50_000 {
            c.handle(9, Message::Heartbeat, &mut hw);
            beat = hw.now;
        }
        c.poll(&mut hw);
    }
    let out = drain(&mut c);
    let Some(Message::Done { samples, dropped }) = out.last().copied() else {
        panic!("{:?}", out.last());
    };
    // Blocks of 16 fill the slots short of the reserved ones, less those Started and the
    // eight valve switches took.
    assert_eq!(samples as usize, 16 * (outbox::CAPACITY - outbox::RESERVED - 9));
    assert_eq!(samples + dropped, 651);
}

#[test]
fn a_late_poll_skips_the_samples_it_missed_and_counts_them_dropped() {
    let (mut c, mut hw) = session(1);
    let ev = [Event {
        t_us: 0,
        channel: 0,
        state: ValveState::Inflate,
    }];
    upload(&mut c, &mut hw, &ev, schedule_crc(&ev));
    c.handle(
        3,
        Message::Arm {
            sample_hz: 100,
            filter: true,
        },
        &mut hw,
    );
    c.handle(4, Message::Fire { delay_us: 0 }, &mut hw);
    drain(&mut c);
    let start = hw.now;
    for t in [0, 45_000, 200_000, 400_000, 500_000] {
        hw.now = start + t;
        c.handle(9, Message::Heartbeat, &mut hw);
        if t % 45_000 == 0 || t == 500_000 {
            c.poll(&mut hw);
        }
    }
    let out = drain(&mut c);
    let times: Vec<u64> = samples_of(&out, c.config().scale)
        .iter()
        .map(|s| s.t_us - start)
        .collect();
    assert_eq!(times, [0, 40_000, 500_000]);
    // A late poll takes the latest grid slot it reached and skips the ones before: the grid
    // 0, 10, …, 500 ms has 51 slots, 3 sampled and 48 dropped.
    assert_eq!(
        out.last(),
        Some(&Message::Done {
            samples: 3,
            dropped: 48
        })
    );
}

#[test]
fn the_state_machine_refuses_commands_out_of_order() {
    let (mut c, mut hw) = session(4);
    c.handle(
        1,
        Message::Arm {
            sample_hz: 100,
            filter: true,
        },
        &mut hw,
    );
    c.handle(2, Message::Fire { delay_us: 0 }, &mut hw);
    let mut evs = [Event::EMPTY; CHUNK_EVENTS];
    evs[0].state = ValveState::Inflate;
    c.handle(
        3,
        Message::ScheduleChunk {
            first: 0,
            count: 1,
            events: evs,
        },
        &mut hw,
    );
    c.handle(4, Message::Samples(SampleBlock::new(0, 0, 0)), &mut hw);
    assert_eq!(
        drain(&mut c),
        [
            Message::Nack {
                seq: 1,
                reason: NackReason::State
            },
            Message::Nack {
                seq: 2,
                reason: NackReason::State
            },
            Message::Nack {
                seq: 3,
                reason: NackReason::State
            },
            Message::Nack {
                seq: 4,
                reason: NackReason::Unexpected
            },
        ]
    );
    assert_eq!(c.state(), State::Idle);
    // Uploaded but not armed: no fire.
    let ev = default_schedule();
    upload(&mut c, &mut hw, &ev, schedule_crc(&ev));
    c.handle(5, Message::Fire { delay_us: 0 }, &mut hw);
    assert_eq!(
        drain(&mut c),
        [Message::Nack {
            seq: 5,
            reason: NackReason::State
        }]
    );
    c.handle(
        6,
        Message::Arm {
            sample_hz: 100,
            filter: true,
        },
        &mut hw,
    );
    c.handle(7, Message::Fire { delay_us: 1_000 }, &mut hw);
    drain(&mut c);
    assert_eq!(c.state(), State::Running);
    // Running: no new schedule, no re-arm, no Hello.
    c.handle(8, Message::ScheduleBegin { events: 1, crc32: 0 }, &mut hw);
    c.handle(
        9,
        Message::Arm {
            sample_hz: 100,
            filter: true,
        },
        &mut hw,
    );
    c.handle(
        10,
        Message::Hello {
            protocol: PROTOCOL_VERSION,
        },
        &mut hw,
    );
    assert_eq!(
        drain(&mut c),
        [
            Message::Nack {
                seq: 8,
                reason: NackReason::State
            },
            Message::Nack {
                seq: 9,
                reason: NackReason::State
            },
            Message::Nack {
                seq: 10,
                reason: NackReason::State
            },
        ]
    );
    assert_eq!(c.state(), State::Running);
}

#[test]
fn invalid_schedules_are_refused_at_arm_with_the_reason() {
    let ev = default_schedule();
    let cases: Vec<(Vec<Event>, Option<u32>, u16, NackReason)> = {
        let mut backwards = ev.clone();
        backwards.swap(3, 5);
        let mut channel = ev.clone();
        channel[6].channel = 4;
        let mut long = ev.clone();
        long[7].t_us = 120_000_001;
        vec![
            (backwards, None, 100, NackReason::NotMonotone { index: 4 }),
            (channel, None, 100, NackReason::UnknownChannel { index: 6, channel: 4 }),
            (long, None, 100, NackReason::TooLong { max_us: 120_000_000 }),
            (
                ev.clone(),
                Some(schedule_crc(&ev) ^ 1),
                100,
                NackReason::Crc {
                    computed: schedule_crc(&ev),
                },
            ),
            (ev.clone(), None, 0, NackReason::SampleRate { max_hz: MAX_SAMPLE_HZ }),
            (ev.clone(), None, 1001, NackReason::SampleRate { max_hz: MAX_SAMPLE_HZ }),
        ]
    };
    for (events, crc, hz, reason) in cases {
        let (mut c, mut hw) = session(4);
        let replies = upload(&mut c, &mut hw, &events, crc.unwrap_or_else(|| schedule_crc(&events)));
        assert!(replies.iter().all(|m| matches!(m, Message::Ack { .. })), "{replies:?}");
        c.handle(
            30,
            Message::Arm {
                sample_hz: hz,
                filter: true,
            },
            &mut hw,
        );
        assert_eq!(drain(&mut c), [Message::Nack { seq: 30, reason }]);
        assert_eq!(c.state(), State::Uploaded, "{reason:?}");
        c.handle(31, Message::Fire { delay_us: 0 }, &mut hw);
        assert_eq!(
            drain(&mut c),
            [Message::Nack {
                seq: 31,
                reason: NackReason::State
            }]
        );
        assert!(hw.switches.iter().all(|s| s.2 == ValveState::Vent), "nothing inflated");
    }
}

#[test]
fn uploads_are_checked_chunk_by_chunk() {
    let (mut c, mut hw) = session(4);
    c.handle(1, Message::ScheduleBegin { events: 0, crc32: 0 }, &mut hw);
    c.handle(2, Message::ScheduleBegin { events: 65, crc32: 0 }, &mut hw);
    c.handle(3, Message::ScheduleBegin { events: 9, crc32: 0 }, &mut hw);
    let evs = [Event::EMPTY; CHUNK_EVENTS];
    // Out of order, empty, past the announced length.
    c.handle(
        4,
        Message::ScheduleChunk {
            first: 8,
            count: 1,
            events: evs,
        },
        &mut hw,
    );
    c.handle(
        5,
        Message::ScheduleChunk {
            first: 0,
            count: 0,
            events: evs,
        },
        &mut hw,
    );
    c.handle(
        6,
        Message::ScheduleChunk {
            first: 0,
            count: 8,
            events: evs,
        },
        &mut hw,
    );
    c.handle(
        7,
        Message::ScheduleChunk {
            first: 8,
            count: 2,
            events: evs,
        },
        &mut hw,
    );
    c.handle(
        8,
        Message::Arm {
            sample_hz: 100,
            filter: true,
        },
        &mut hw,
    );
    assert_eq!(
        drain(&mut c),
        [
            Message::Nack {
                seq: 1,
                reason: NackReason::Empty
            },
            Message::Nack {
                seq: 2,
                reason: NackReason::TooManyEvents { max: 64 }
            },
            Message::Ack { seq: 3 },
            Message::Nack {
                seq: 4,
                reason: NackReason::Chunk { expected: 0 }
            },
            Message::Nack {
                seq: 5,
                reason: NackReason::Chunk { expected: 0 }
            },
            Message::Ack { seq: 6 },
            Message::Nack {
                seq: 7,
                reason: NackReason::Chunk { expected: 8 }
            },
            Message::Nack {
                seq: 8,
                reason: NackReason::Incomplete { received: 8 }
            },
        ]
    );
}

#[test]
fn silence_from_the_host_vents_every_muscle_within_the_watchdog() {
    let (mut c, mut hw) = fired(100);
    let last_heard = hw.now;
    // Poll at every deadline, no heartbeats: the valves inflate, then the watchdog trips.
    let mut out = Vec::new();
    while c.state() == State::Running {
        hw.now = c.next_deadline_us();
        c.poll(&mut hw);
        out.extend(drain(&mut c));
    }
    assert_eq!(c.state(), State::Fault);
    assert_eq!(
        out.last(),
        Some(&Message::Fault {
            reason: FaultReason::HeartbeatLost
        })
    );
    let vented_at = hw.switches.last().map(|s| s.0).unwrap();
    assert_eq!(vented_at - last_heard, HEARTBEAT_TIMEOUT_US + 1);
    assert_eq!(hw.valves[..4], [ValveState::Vent; 4]);
    // After the fault nothing switches and nothing is sent: no second fault, no Done.
    let switched = hw.switches.len();
    hw.now += 1_000_000;
    c.poll(&mut hw);
    assert_eq!(hw.switches.len(), switched);
    assert!(drain(&mut c).is_empty());
    // A new Hello starts over.
    c.handle(
        5,
        Message::Hello {
            protocol: PROTOCOL_VERSION,
        },
        &mut hw,
    );
    assert!(matches!(drain(&mut c)[..], [Message::HelloAck { .. }]));
    assert_eq!(c.state(), State::Idle);
}

#[test]
fn over_pressure_and_abort_vent_every_muscle() {
    let (mut c, mut hw) = fired(100);
    let t = hw.now + 50_000;
    run_until(&mut c, &mut hw, t);
    assert_eq!(hw.valves[..4], [ValveState::Inflate; 4]);
    hw.pressures[2] = 620_001;
    let t = hw.now + 10_000;
    let out = run_until(&mut c, &mut hw, t);
    assert_eq!(
        out.last(),
        Some(&Message::Fault {
            reason: FaultReason::OverPressure {
                sensor: 2,
                pressure_pa: 620_001
            }
        })
    );
    assert_eq!(hw.valves[..4], [ValveState::Vent; 4]);
    assert_eq!(c.state(), State::Fault);

    let (mut c, mut hw) = fired(100);
    let t = hw.now + 50_000;
    run_until(&mut c, &mut hw, t);
    let aborted = hw.now;
    c.handle(5, Message::Abort, &mut hw);
    // Ack; each valve's vent; the samples not yet sent (0 … 50 ms at 100 Hz); the fault.
    let out = drain(&mut c);
    assert_eq!(out.len(), 7, "{out:?}");
    assert_eq!(out[0], Message::Ack { seq: 5 });
    for (ch, m) in out[1..5].iter().enumerate() {
        assert_eq!(
            *m,
            Message::Switched {
                t_us: aborted,
                channel: ch as u8,
                state: ValveState::Vent
            }
        );
    }
    assert!(matches!(out[5], Message::Samples(b) if b.count == 6 && b.t_us == aborted - 50_000));
    assert_eq!(
        out[6],
        Message::Fault {
            reason: FaultReason::Aborted
        }
    );
    assert_eq!(hw.valves[..4], [ValveState::Vent; 4]);
    assert_eq!(c.state(), State::Fault);
}

#[test]
fn a_wrong_protocol_version_and_an_overlong_delay_are_refused() {
    let mut hw = Mock::new();
    let mut c = Controller::new(Config::new(4));
    c.start(&mut hw);
    c.handle(
        0,
        Message::Hello {
            protocol: PROTOCOL_VERSION + 1,
        },
        &mut hw,
    );
    assert_eq!(
        drain(&mut c),
        [Message::Nack {
            seq: 0,
            reason: NackReason::Version {
                supported: PROTOCOL_VERSION
            }
        }]
    );
    let (mut c, mut hw) = session(4);
    let ev = default_schedule();
    upload(&mut c, &mut hw, &ev, schedule_crc(&ev));
    c.handle(
        3,
        Message::Arm {
            sample_hz: 100,
            filter: true,
        },
        &mut hw,
    );
    c.handle(4, Message::Fire { delay_us: 10_000_001 }, &mut hw);
    assert_eq!(
        drain(&mut c)[1],
        Message::Nack {
            seq: 4,
            reason: NackReason::Delay { max_us: 10_000_000 }
        }
    );
    assert_eq!(c.state(), State::Armed);
}

#[test]
fn a_resent_command_is_answered_again_not_done_twice_and_a_corrupt_frame_asks_for_it() {
    let (mut c, mut hw) = session(4);
    let ev = default_schedule();
    c.handle(
        1,
        Message::ScheduleBegin {
            events: 8,
            crc32: schedule_crc(&ev),
        },
        &mut hw,
    );
    let mut evs = [Event::EMPTY; CHUNK_EVENTS];
    evs.copy_from_slice(&ev);
    let chunk = Message::ScheduleChunk {
        first: 0,
        count: 8,
        events: evs,
    };
    c.handle(2, chunk, &mut hw);
    // The Ack was lost; the host resends the chunk with the same sequence number.
    c.handle(2, chunk, &mut hw);
    assert_eq!(
        drain(&mut c),
        [
            Message::Ack { seq: 1 },
            Message::Ack { seq: 2 },
            Message::Ack { seq: 2 }
        ]
    );
    assert_eq!(c.schedule().len(), 8, "the resent chunk was not stored twice");
    // A corrupted frame is answered with Nack (corrupt), guessing the next number.
    c.frame_error();
    assert_eq!(
        drain(&mut c),
        [Message::Nack {
            seq: 3,
            reason: NackReason::Corrupt
        }]
    );
    c.handle(
        3,
        Message::Arm {
            sample_hz: 100,
            filter: true,
        },
        &mut hw,
    );
    assert_eq!(drain(&mut c), [Message::Ack { seq: 3 }]);
    assert_eq!(c.state(), State::Armed);
    // The same number with another command (a new session) is a new command.
    c.handle(
        3,
        Message::Hello {
            protocol: PROTOCOL_VERSION,
        },
        &mut hw,
    );
    assert!(matches!(drain(&mut c)[..], [Message::HelloAck { .. }]));
    assert_eq!(c.state(), State::Idle);
}
