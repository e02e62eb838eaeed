//! The controller's safety rules under arbitrary command sequences and clock jumps: no muscle
//! inflates unless a valid schedule was armed and fired and is running; a fault or the end of
//! a run leaves every muscle vented.

use pamkit_firmware::{Adc, Config, Controller, State, Timer, Valves};
use pamkit_wire::{CHUNK_EVENTS, Event, Message, PROTOCOL_VERSION, ValveState, schedule_crc};
use proptest::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Board {
    now: u64,
    valves: [ValveState; 4],
    pressure: i32,
}

impl Timer for Board {
    fn now_us(&self) -> u64 {
        self.now
    }
}
impl Valves for Board {
    fn set(&mut self, channel: u8, state: ValveState) {
        self.valves[usize::from(channel)] = state;
    }
}
impl Adc for Board {
    fn read_pa(&mut self, _: u8) -> i32 {
        self.pressure
    }
}

#[derive(Debug, Clone)]
enum Step {
    Send(Message),
    Upload(Vec<Event>),
    /// Hello, upload, arm at 100 Hz and fire: a run that usually starts.
    Run(Vec<Event>),
    Wait(u64),
    Pressure(i32),
}

fn event() -> impl Strategy<Value = Event> {
    (
        0u32..300_000,
        0u8..6,
        prop_oneof![
            Just(ValveState::Seal),
            Just(ValveState::Inflate),
            Just(ValveState::Vent)
        ],
    )
        .prop_map(|(t_us, channel, state)| Event { t_us, channel, state })
}

fn step() -> impl Strategy<Value = Step> {
    prop_oneof![
        Just(Step::Send(Message::Hello {
            protocol: PROTOCOL_VERSION
        })),
        (0u16..1200, any::<bool>()).prop_map(|(sample_hz, filter)| Step::Send(Message::Arm { sample_hz, filter })),
        (0u32..50_000).prop_map(|delay_us| Step::Send(Message::Fire { delay_us })),
        Just(Step::Send(Message::Abort)),
        Just(Step::Send(Message::Heartbeat)),
        (proptest::collection::vec(event(), 1..12), any::<bool>()).prop_map(|(mut e, sorted)| {
            if sorted {
                e.sort_by_key(|x| x.t_us);
            }
            Step::Upload(e)
        }),
        proptest::collection::vec(event(), 1..12).prop_map(|mut e| {
            e.sort_by_key(|x| x.t_us);
            for x in &mut e {
                x.channel %= 4;
            }
            Step::Run(e)
        }),
        (0u64..400_000).prop_map(Step::Wait),
        prop_oneof![Just(0), Just(300_000), Just(700_000)].prop_map(Step::Pressure),
    ]
}

/// Runs that started, over all cases (the property must not hold only because none did).
static RUNS: AtomicUsize = AtomicUsize::new(0);

fn upload(c: &mut Controller, hw: &mut Board, seq: &mut u16, events: &[Event]) {
    *seq += 1;
    c.handle(
        *seq,
        Message::ScheduleBegin {
            events: events.len() as u16,
            crc32: schedule_crc(events),
        },
        hw,
    );
    for (k, chunk) in events.chunks(CHUNK_EVENTS).enumerate() {
        let mut evs = [Event::EMPTY; CHUNK_EVENTS];
        evs[..chunk.len()].copy_from_slice(chunk);
        *seq += 1;
        c.handle(
            *seq,
            Message::ScheduleChunk {
                first: (k * CHUNK_EVENTS) as u16,
                count: chunk.len() as u8,
                events: evs,
            },
            hw,
        );
    }
}

proptest! {
    #[test]
    fn muscles_inflate_only_in_a_running_valid_schedule(steps in proptest::collection::vec(step(), 1..60)) {
        let mut hw = Board { now: 0, valves: [ValveState::Seal; 4], pressure: 0 };
        let mut c = Controller::new(Config::new(4));
        c.start(&mut hw);
        let mut seq = 0u16;
        let mut over_since: Option<u64> = None;
        for s in steps {
            match s {
                Step::Send(m) => {
                    seq += 1;
                    c.handle(seq, m, &mut hw);
                }
                Step::Upload(events) => upload(&mut c, &mut hw, &mut seq, &events),
                Step::Run(events) => {
                    seq += 1;
                    c.handle(seq, Message::Hello { protocol: PROTOCOL_VERSION }, &mut hw);
                    upload(&mut c, &mut hw, &mut seq, &events);
                    for m in [Message::Arm { sample_hz: 100, filter: true }, Message::Fire { delay_us: 1000 }] {
                        seq += 1;
                        c.handle(seq, m, &mut hw);
                    }
                    if c.state() == State::Running {
                        RUNS.fetch_add(1, Ordering::Relaxed);
                    }
                }
                Step::Wait(dt) => {
                    let until = hw.now + dt;
                    while hw.now < until {
                        hw.now = c.next_deadline_us().clamp(hw.now + 1, until);
                        c.poll(&mut hw);
                        let inflating = hw.valves.contains(&ValveState::Inflate);
                        prop_assert!(!inflating || c.state() == State::Running, "inflating in {:?}", c.state());
                        // The limit is checked at each sample: within one sampling period
                        // (at most 1 s, at 1 Hz) of the pressure going over it.
                        if let Some(t) = over_since
                            && hw.now > t + 1_000_000
                        {
                            prop_assert!(!inflating, "inflating above the pressure limit");
                        }
                    }
                }
                Step::Pressure(p) => {
                    hw.pressure = p;
                    over_since = (p > c.config().pressure_limit_pa).then_some(over_since.unwrap_or(hw.now));
                }
            }
            while let Some(m) = c.pop_outgoing() {
                // Samples and switches are only ever reported while running.
                if let Message::Samples(_) | Message::Switched { .. } = m {
                    prop_assert!(matches!(c.state(), State::Running | State::Done | State::Fault));
                }
            }
            let inflating = hw.valves.contains(&ValveState::Inflate);
            prop_assert!(!inflating || c.state() == State::Running, "inflating in {:?}", c.state());
            if matches!(c.state(), State::Fault | State::Done) {
                prop_assert!(hw.valves.iter().all(|v| *v == ValveState::Vent), "{:?}: {:?}", c.state(), hw.valves);
            }
        }
    }
}

#[test]
fn the_safety_property_is_exercised_by_running_schedules() {
    muscles_inflate_only_in_a_running_valid_schedule();
    assert!(
        RUNS.load(Ordering::Relaxed) > 50,
        "{} runs started",
        RUNS.load(Ordering::Relaxed)
    );
}
