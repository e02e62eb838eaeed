//! The controller's state machine: upload, arm, fire, sample, finish, and vent on any fault.

use pamkit_wire::{
    CHUNK_EVENTS, DEFAULT_SAMPLE_HZ, Event, FaultReason, HEARTBEAT_TIMEOUT_US, MAX_SAMPLE_HZ, MAX_SENSORS, MAX_VALVES,
    Message, NackReason, PROTOCOL_VERSION, SampleBlock, SensorScale, ValveState, schedule_crc,
};

use crate::fir::{FIR_CUTOFF_HZ, FIR_TAPS, Fir, lowpass_taps};
use crate::hal::{Adc, Timer, Valves};
use crate::outbox::Outbox;

/// Most schedule events the controller stores.
pub const MAX_EVENTS: usize = 64;
/// A block of samples is sent once it is full or spans this long, µs (so that slow sampling
/// still reaches the host within a tenth of a second).
const BLOCK_SPAN_US: u64 = 100_000;
/// Full scale of the default pressure transducers, gauge Pa (100 psi).
const DEFAULT_FULL_SCALE_PA: i32 = 689_476;

/// Limits and settings of a controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Config {
    /// Valve channels driven (at most [`MAX_VALVES`]); one sensor each, plus the tank's.
    pub valves: u8,
    /// Any sensor above this gauge pressure vents every muscle, Pa.
    pub pressure_limit_pa: i32,
    /// Longest schedule accepted (its last event's time), µs.
    pub max_duration_us: u32,
    /// Longest delay between Fire and the schedule's time zero, µs.
    pub max_fire_delay_us: u32,
    /// Sampling goes on this long after the last event (the jump's flight), µs.
    pub tail_us: u32,
    /// Heartbeat watchdog, µs.
    pub heartbeat_timeout_us: u64,
    /// How pressures become the wire's 14-bit codes (and back, on the host).
    pub scale: SensorScale,
}

impl Config {
    /// Defaults for a robot with `valves` muscles: a 620 kPa (90 psi) gauge limit, schedules up
    /// to 120 s, fire delays up to 10 s, 500 ms of sampling after the last event, the 250 ms
    /// heartbeat watchdog, 0–100 psi transducers on a 14-bit ADC.
    pub const fn new(valves: u8) -> Self {
        Config {
            valves,
            pressure_limit_pa: 620_000,
            max_duration_us: 120_000_000,
            max_fire_delay_us: 10_000_000,
            tail_us: 500_000,
            heartbeat_timeout_us: HEARTBEAT_TIMEOUT_US,
            scale: SensorScale::transducer(DEFAULT_FULL_SCALE_PA),
        }
    }

    fn sensors(&self) -> usize {
        usize::from(self.valves).min(MAX_VALVES) + 1
    }
}

/// Where the controller is in a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    /// No schedule.
    Idle,
    /// A schedule is announced (and possibly partly received).
    Uploaded,
    /// The schedule is complete and valid: ready to fire.
    Armed,
    /// Firing (waiting for time zero, switching valves, sampling).
    Running,
    /// The run finished; every muscle vented.
    Done,
    /// Something went wrong; every muscle vented. A Hello starts over.
    Fault,
}

/// The firmware core: one per board.
pub struct Controller {
    config: Config,
    state: State,
    events: [Event; MAX_EVENTS],
    announced: u16,
    crc32: u32,
    received: u16,
    sample_period_us: u64,
    taps: [f32; FIR_TAPS],
    filter: bool,
    filters: [Fir; MAX_SENSORS],
    valve_states: [ValveState; MAX_VALVES],
    t0_us: u64,
    started: bool,
    next_event: usize,
    next_sample_us: u64,
    end_us: u64,
    last_heard_us: Option<u64>,
    /// The last answered command (sequence number, command, reply), to answer a resend again
    /// without doing it twice.
    last_answer: Option<(u16, Message, Message)>,
    samples: u32,
    dropped: u32,
    /// Samples not yet sent.
    block: SampleBlock,
    outbox: Outbox,
}

impl Controller {
    /// A controller in [`State::Idle`]; call [`Controller::start`] before anything else.
    pub fn new(config: Config) -> Self {
        let config = Config {
            valves: config.valves.min(MAX_VALVES as u8),
            ..config
        };
        Controller {
            config,
            state: State::Idle,
            events: [Event::EMPTY; MAX_EVENTS],
            announced: 0,
            crc32: 0,
            received: 0,
            sample_period_us: period_us(DEFAULT_SAMPLE_HZ),
            taps: lowpass_taps(FIR_CUTOFF_HZ, f32::from(DEFAULT_SAMPLE_HZ)),
            filter: false,
            filters: [Fir::new(); MAX_SENSORS],
            valve_states: [ValveState::Vent; MAX_VALVES],
            t0_us: 0,
            started: false,
            next_event: 0,
            next_sample_us: 0,
            end_us: 0,
            last_heard_us: None,
            last_answer: None,
            samples: 0,
            dropped: 0,
            block: SampleBlock::new(0, 0, 0),
            outbox: Outbox::new(),
        }
    }

    /// Boot: vent every muscle and start sampling (for the pressure limit).
    pub fn start<H: Timer + Valves>(&mut self, hw: &mut H) {
        let now = hw.now_us();
        self.vent_all(hw, now);
        self.next_sample_us = now;
    }

    /// The current state.
    pub fn state(&self) -> State {
        self.state
    }

    /// The configuration in force.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The schedule events received so far, in order.
    pub fn schedule(&self) -> &[Event] {
        self.events.get(..usize::from(self.received)).unwrap_or(&[])
    }

    /// Messages waiting to be sent.
    pub fn outgoing_len(&self) -> usize {
        self.outbox.len()
    }

    /// The next outgoing message, if any.
    pub fn pop_outgoing(&mut self) -> Option<Message> {
        self.outbox.pop()
    }

    /// A frame from the host failed its CRC or framing: ask for it again.
    pub fn frame_error(&mut self) {
        let seq = self.last_answer.map_or(0, |(s, _, _)| s.wrapping_add(1));
        self.outbox.push(Message::Nack {
            seq,
            reason: NackReason::Corrupt,
        });
    }

    /// Handle one decoded host frame (sequence number `seq`). The same command with the same
    /// sequence number as the last one answered is a resend (its reply was lost): it is
    /// answered again, not done twice.
    pub fn handle<H: Timer + Valves>(&mut self, seq: u16, message: Message, hw: &mut H) {
        let now = hw.now_us();
        self.last_heard_us = Some(now);
        if let Some((last, command, answer)) = self.last_answer
            && last == seq
            && command == message
            && !matches!(message, Message::Heartbeat)
        {
            self.outbox.push(answer);
            return;
        }
        let before = self.outbox.len();
        self.respond(seq, message, hw);
        if !matches!(message, Message::Heartbeat)
            && let Some(answer) = self.outbox.first_since(before)
        {
            self.last_answer = Some((seq, message, answer));
        }
    }

    fn respond<H: Timer + Valves>(&mut self, seq: u16, message: Message, hw: &mut H) {
        let now = hw.now_us();
        let reply = match message {
            Message::Hello { protocol } => self.hello(protocol, hw),
            Message::ScheduleBegin { events, crc32 } => self.begin(events, crc32),
            Message::ScheduleChunk { first, count, events } => self.chunk(first, count, &events),
            Message::Arm { sample_hz, filter } => self.arm(sample_hz, filter),
            Message::Fire { delay_us } => self.fire(delay_us, now),
            Message::Abort => {
                self.outbox.push(Message::Ack { seq });
                self.fault(FaultReason::Aborted, now, hw);
                return;
            }
            Message::Heartbeat => return,
            Message::HelloAck { .. }
            | Message::Started { .. }
            | Message::Switched { .. }
            | Message::Samples(_)
            | Message::Done { .. }
            | Message::Ack { .. }
            | Message::Nack { .. }
            | Message::Fault { .. } => Err(NackReason::Unexpected),
        };
        match reply {
            Ok(()) if matches!(message, Message::Hello { .. }) => {}
            Ok(()) => {
                self.outbox.push(Message::Ack { seq });
            }
            Err(reason) => {
                self.outbox.push(Message::Nack { seq, reason });
            }
        }
    }

    /// Do whatever is due: the watchdog, valve events, samples and the end of a run.
    pub fn poll<H: Timer + Valves + Adc>(&mut self, hw: &mut H) {
        let now = hw.now_us();
        if let Some(heard) = self.last_heard_us
            && now.saturating_sub(heard) > self.config.heartbeat_timeout_us
        {
            self.fault(FaultReason::HeartbeatLost, now, hw);
        }
        if self.state == State::Running && now >= self.t0_us {
            if !self.started {
                self.started = true;
                self.outbox.push(Message::Started {
                    t0_us: self.t0_us,
                    valves: self.valves_packed(),
                });
            }
            while self.next_event < usize::from(self.announced) {
                let Some(&e) = self.events.get(self.next_event) else {
                    break;
                };
                if self.t0_us + u64::from(e.t_us) > now {
                    break;
                }
                self.set_valve(hw, now, e.channel, e.state);
                self.next_event += 1;
            }
        }
        // The run's end vents before its last sample, as valve events switch before the sample
        // of their time: a switch at t is in force for a sample due at t.
        let ending = self.state == State::Running && now >= self.end_us;
        if ending {
            self.vent_all(hw, now);
        }
        if now >= self.next_sample_us {
            self.sample(now, hw);
        }
        if ending && self.state == State::Running {
            self.send_block();
            self.state = State::Done;
            self.outbox.push(Message::Done {
                samples: self.samples,
                dropped: self.dropped,
            });
        }
        let next = self.next_deadline_us();
        hw.wake_at(next);
    }

    /// When [`Controller::poll`] next has something to do, µs.
    pub fn next_deadline_us(&self) -> u64 {
        let mut next = self.next_sample_us;
        if let Some(heard) = self.last_heard_us {
            next = next.min(heard + self.config.heartbeat_timeout_us + 1);
        }
        if self.state == State::Running {
            next = next.min(self.end_us);
            if !self.started {
                next = next.min(self.t0_us);
            } else if self.next_event < usize::from(self.announced)
                && let Some(e) = self.events.get(self.next_event)
            {
                next = next.min(self.t0_us + u64::from(e.t_us));
            }
        }
        next
    }

    fn hello<H: Timer + Valves>(&mut self, protocol: u16, hw: &mut H) -> Result<(), NackReason> {
        if self.state == State::Running {
            return Err(NackReason::State);
        }
        if protocol != PROTOCOL_VERSION {
            return Err(NackReason::Version {
                supported: PROTOCOL_VERSION,
            });
        }
        self.vent_all(hw, hw.now_us());
        self.state = State::Idle;
        self.announced = 0;
        self.received = 0;
        self.outbox.push(Message::HelloAck {
            protocol: PROTOCOL_VERSION,
            valves: self.config.valves,
            sensors: self.config.sensors() as u8,
            max_events: MAX_EVENTS as u16,
            scale: self.config.scale,
        });
        Ok(())
    }

    fn begin(&mut self, events: u16, crc32: u32) -> Result<(), NackReason> {
        if !matches!(self.state, State::Idle | State::Uploaded) {
            return Err(NackReason::State);
        }
        if events == 0 {
            return Err(NackReason::Empty);
        }
        if usize::from(events) > MAX_EVENTS {
            return Err(NackReason::TooManyEvents { max: MAX_EVENTS as u16 });
        }
        self.announced = events;
        self.crc32 = crc32;
        self.received = 0;
        self.state = State::Uploaded;
        Ok(())
    }

    fn chunk(&mut self, first: u16, count: u8, events: &[Event; CHUNK_EVENTS]) -> Result<(), NackReason> {
        if self.state != State::Uploaded {
            return Err(NackReason::State);
        }
        let count = u16::from(count);
        if first != self.received || count == 0 || usize::from(count) > CHUNK_EVENTS || first + count > self.announced {
            return Err(NackReason::Chunk {
                expected: self.received,
            });
        }
        let at = usize::from(first);
        let n = usize::from(count);
        match (self.events.get_mut(at..at + n), events.get(..n)) {
            (Some(to), Some(from)) => to.copy_from_slice(from),
            _ => {
                return Err(NackReason::Chunk {
                    expected: self.received,
                });
            }
        }
        self.received += count;
        Ok(())
    }

    fn arm(&mut self, sample_hz: u16, filter: bool) -> Result<(), NackReason> {
        if self.state != State::Uploaded {
            return Err(NackReason::State);
        }
        if self.received != self.announced {
            return Err(NackReason::Incomplete {
                received: self.received,
            });
        }
        let events = self.events.get(..usize::from(self.announced)).unwrap_or(&[]);
        let computed = schedule_crc(events);
        if computed != self.crc32 {
            return Err(NackReason::Crc { computed });
        }
        let mut previous = 0;
        for (i, e) in events.iter().enumerate() {
            if e.channel >= self.config.valves {
                return Err(NackReason::UnknownChannel {
                    index: i as u16,
                    channel: e.channel,
                });
            }
            if e.t_us < previous {
                return Err(NackReason::NotMonotone { index: i as u16 });
            }
            previous = e.t_us;
            if e.t_us > self.config.max_duration_us {
                return Err(NackReason::TooLong {
                    max_us: self.config.max_duration_us,
                });
            }
        }
        if sample_hz == 0 || sample_hz > MAX_SAMPLE_HZ {
            return Err(NackReason::SampleRate { max_hz: MAX_SAMPLE_HZ });
        }
        self.sample_period_us = period_us(sample_hz);
        self.taps = lowpass_taps(FIR_CUTOFF_HZ, f32::from(sample_hz));
        self.filter = filter;
        self.state = State::Armed;
        Ok(())
    }

    fn fire(&mut self, delay_us: u32, now: u64) -> Result<(), NackReason> {
        if self.state != State::Armed {
            return Err(NackReason::State);
        }
        if delay_us > self.config.max_fire_delay_us {
            return Err(NackReason::Delay {
                max_us: self.config.max_fire_delay_us,
            });
        }
        let Some(last) = usize::from(self.announced)
            .checked_sub(1)
            .and_then(|i| self.events.get(i))
            .map(|e| e.t_us)
        else {
            return Err(NackReason::Empty);
        };
        self.t0_us = now + u64::from(delay_us);
        self.end_us = self.t0_us + u64::from(last) + u64::from(self.config.tail_us);
        self.started = false;
        self.next_event = 0;
        self.samples = 0;
        self.dropped = 0;
        self.block = SampleBlock::new(now, self.sample_period_us as u32, self.config.sensors() as u8);
        self.next_sample_us = now;
        for f in &mut self.filters {
            f.reset();
        }
        self.state = State::Running;
        Ok(())
    }

    /// Read every sensor, filter, enforce the limit and, while running, add the sample to the
    /// block (stamped with the time it was due on the sampling grid).
    fn sample<H: Timer + Valves + Adc>(&mut self, now: u64, hw: &mut H) {
        let sensors = self.config.sensors();
        // A poll later than a whole period takes the latest grid slot it reached and skips
        // the ones before (the stamp is then at most a period early).
        let late_slots = now.saturating_sub(self.next_sample_us) / self.sample_period_us.max(1);
        let due = self.next_sample_us + late_slots * self.sample_period_us;
        if self.state == State::Running {
            self.dropped = self.dropped.saturating_add(late_slots as u32);
        }
        let mut codes = [0u16; MAX_SENSORS];
        let mut over = None;
        for (s, out) in codes.iter_mut().enumerate().take(sensors) {
            let raw = hw.read_pa(s as u8);
            if raw > self.config.pressure_limit_pa && over.is_none() {
                over = Some((s as u8, raw));
            }
            // The safety limit checks the raw reading; the report may be filtered.
            let reported = match (self.filter, self.filters.get_mut(s)) {
                (true, Some(f)) => f.step(&self.taps, raw as f32),
                _ => raw as f32,
            };
            *out = self.config.scale.code(reported);
        }
        if self.state == State::Running {
            if self.block.count > 0 && self.block.next_time_us() != due {
                self.send_block();
            }
            if self.block.count == 0 {
                self.block = SampleBlock::new(due, self.sample_period_us as u32, sensors as u8);
            }
            self.block.push(codes.get(..sensors).unwrap_or(&[]));
            if self.block.is_full() || due + self.sample_period_us - self.block.t_us >= BLOCK_SPAN_US {
                self.send_block();
            }
        }
        self.next_sample_us = due + self.sample_period_us;
        if let Some((sensor, pressure_pa)) = over
            && self.state != State::Fault
        {
            self.fault(FaultReason::OverPressure { sensor, pressure_pa }, now, hw);
        }
    }

    /// Queue the samples not yet sent, or count them dropped when the link is behind.
    fn send_block(&mut self) {
        let n = u32::from(self.block.count);
        if n == 0 {
            return;
        }
        if self.outbox.push_sample(Message::Samples(self.block)) {
            self.samples += n;
        } else {
            self.dropped += n;
        }
        self.block.count = 0;
    }

    /// Vent every muscle, stop and tell the host why; the watchdog stops too (it is told once).
    fn fault<H: Valves>(&mut self, reason: FaultReason, now: u64, hw: &mut H) {
        let running = self.state == State::Running;
        self.vent_all(hw, now);
        if running {
            self.send_block();
        }
        self.state = State::Fault;
        self.last_heard_us = None;
        self.outbox.push(Message::Fault { reason });
    }

    fn vent_all<H: Valves>(&mut self, hw: &mut H, now: u64) {
        for c in 0..self.config.valves {
            self.set_valve(hw, now, c, ValveState::Vent);
        }
    }

    /// Switch a valve; during a run the host is told when (valve states are not in samples).
    fn set_valve<H: Valves>(&mut self, hw: &mut H, now: u64, channel: u8, state: ValveState) {
        hw.set(channel, state);
        if let Some(s) = self.valve_states.get_mut(usize::from(channel)) {
            let changed = *s != state;
            *s = state;
            if changed && self.state == State::Running {
                self.outbox.push(Message::Switched {
                    t_us: now,
                    channel,
                    state,
                });
            }
        }
    }

    fn valves_packed(&self) -> u16 {
        ValveState::pack(self.valve_states.get(..usize::from(self.config.valves)).unwrap_or(&[]))
    }
}

/// The sampling period of `hz`, µs (rounded to the nearest µs).
fn period_us(hz: u16) -> u64 {
    (1_000_000 + u64::from(hz) / 2) / u64::from(hz.max(1))
}

#[cfg(test)]
mod tests;
