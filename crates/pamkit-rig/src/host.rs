//! The host's side of a session: hello, upload, arm, fire, record; heartbeats throughout.

use std::collections::VecDeque;
use std::io::{ErrorKind, Read, Write};
use std::time::{Duration, Instant};

use pamkit_wire::{
    CHUNK_EVENTS, Event, FrameDecoder, HEARTBEAT_TIMEOUT_US, MAX_FRAME, MAX_SENSORS, Message, NackReason,
    PROTOCOL_VERSION, Sample, SampleBlock, SensorScale, Unpacker, encode_frame, schedule_crc,
};

use crate::error::RigError;
use crate::record::{RunRecord, RunStatus, Switch};

/// How long a request waits for its Ack.
const REPLY_TIMEOUT: Duration = Duration::from_millis(500);
/// Heartbeat interval (a fifth of the controller's watchdog).
const HEARTBEAT_EVERY: Duration = Duration::from_millis(50);
/// Silence while running that ends the run as a lost link, at least.
const LINK_TIMEOUT: Duration = Duration::from_millis(500);

/// How many tries a command gets (a corrupted or lost frame is resent with the same sequence
/// number; the controller answers a resend without doing it twice).
const ATTEMPTS: usize = 4;

/// The link's health over a session.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LinkStats {
    /// Frames from the controller that failed their CRC or framing.
    pub bad_frames: u64,
    /// Frames from the controller missing from its sequence numbers (lost or corrupted).
    pub frames_lost: u64,
    /// Commands sent again (no answer in time, or the controller saw a corrupted frame).
    pub retries: u64,
    /// Bytes received from the controller.
    pub bytes_received: u64,
}

/// What the controller said of itself.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ControllerInfo {
    /// Protocol version.
    pub protocol: u16,
    /// Valve channels.
    pub valves: u8,
    /// Pressure sensors per sample (muscles, then the tank).
    pub sensors: u8,
    /// Most schedule events it stores.
    pub max_events: u16,
    /// How its sensors' codes map to gauge pressure.
    pub scale: SensorScale,
}

/// A run in progress, for a progress display.
pub struct Progress<'a> {
    /// Seconds since the schedule's time zero (MCU clock; negative before it).
    pub time_s: f64,
    /// Samples received.
    pub samples: usize,
    /// The newest sample.
    pub last: &'a Sample,
}

/// One connection to a controller over a byte stream whose reads time out (a serial port with
/// a short timeout).
pub struct Session<P> {
    port: P,
    name: String,
    seq: u16,
    decoder: FrameDecoder,
    inbox: VecDeque<Message>,
    last_heartbeat: Instant,
    last_received: Instant,
    last_rx_seq: Option<u16>,
    /// The link's health so far.
    pub link: LinkStats,
}

impl<P: Read + Write> Session<P> {
    /// A session on `port`, called `name` in errors.
    pub fn new(port: P, name: impl Into<String>) -> Self {
        Session {
            port,
            name: name.into(),
            seq: 0,
            decoder: FrameDecoder::new(),
            inbox: VecDeque::new(),
            last_heartbeat: Instant::now(),
            last_received: Instant::now(),
            last_rx_seq: None,
            link: LinkStats::default(),
        }
    }

    fn io(&self, source: std::io::Error) -> RigError {
        RigError::Io {
            port: self.name.clone(),
            source,
        }
    }

    fn send(&mut self, m: &Message) -> Result<u16, RigError> {
        self.seq = self.seq.wrapping_add(1);
        self.send_as(self.seq, m)?;
        Ok(self.seq)
    }

    /// Send `m` with sequence number `seq` (a resend keeps its first number).
    fn send_as(&mut self, seq: u16, m: &Message) -> Result<(), RigError> {
        let mut buf = [0u8; MAX_FRAME];
        let n = encode_frame(seq, m, &mut buf).map_err(|e| RigError::Schedule(format!("cannot encode {m:?}: {e}")))?;
        self.port.write_all(&buf[..n]).map_err(|e| self.io(e))?;
        self.port.flush().map_err(|e| self.io(e))?;
        // The controller takes any frame as a sign of life.
        self.last_heartbeat = Instant::now();
        Ok(())
    }

    /// One read from the port (it returns after its timeout when nothing comes).
    fn read_some(&mut self) -> Result<(), RigError> {
        let mut buf = [0u8; 512];
        match self.port.read(&mut buf) {
            Ok(0) => Ok(()),
            Ok(n) => {
                self.last_received = Instant::now();
                self.link.bytes_received += n as u64;
                for &b in &buf[..n] {
                    match self.decoder.push(b) {
                        Some(Ok((seq, m))) => {
                            if let Some(prev) = self.last_rx_seq {
                                let gap = seq.wrapping_sub(prev).wrapping_sub(1);
                                if gap < 0x8000 {
                                    self.link.frames_lost += u64::from(gap);
                                }
                            }
                            self.last_rx_seq = Some(seq);
                            self.inbox.push_back(m);
                        }
                        Some(Err(_)) => self.link.bad_frames += 1,
                        None => {}
                    }
                }
                Ok(())
            }
            Err(e)
                if matches!(
                    e.kind(),
                    ErrorKind::TimedOut | ErrorKind::WouldBlock | ErrorKind::Interrupted
                ) =>
            {
                Ok(())
            }
            Err(e) => Err(self.io(e)),
        }
    }

    /// Send a heartbeat if one is due.
    fn heartbeat(&mut self) -> Result<(), RigError> {
        if self.last_heartbeat.elapsed() >= HEARTBEAT_EVERY {
            self.send(&Message::Heartbeat)?;
        }
        Ok(())
    }

    /// The next message, waiting until `deadline` (heartbeats continue meanwhile).
    fn next_message(&mut self, deadline: Instant) -> Result<Option<Message>, RigError> {
        loop {
            if let Some(m) = self.inbox.pop_front() {
                return Ok(Some(m));
            }
            if Instant::now() >= deadline {
                return Ok(None);
            }
            self.heartbeat()?;
            self.read_some()?;
        }
    }

    /// Send `m` and wait for its Ack, resending it (same sequence number) when no answer comes
    /// in time or the controller reports a corrupted frame.
    fn request(&mut self, what: &'static str, m: &Message) -> Result<(), RigError> {
        self.seq = self.seq.wrapping_add(1);
        let seq = self.seq;
        for attempt in 0..ATTEMPTS {
            if attempt > 0 {
                self.link.retries += 1;
            }
            self.send_as(seq, m)?;
            let deadline = Instant::now() + REPLY_TIMEOUT;
            while let Some(reply) = self.next_message(deadline)? {
                match reply {
                    Message::Ack { seq: s } if s == seq => return Ok(()),
                    Message::Nack {
                        reason: NackReason::Corrupt,
                        ..
                    } => break,
                    Message::Nack { seq: s, reason } if s == seq => return Err(RigError::Refused { what, reason }),
                    Message::Fault { reason } => return Err(RigError::Fault { reason }),
                    _ => {}
                }
            }
        }
        Err(self.no_reply(what))
    }

    fn no_reply(&self, what: &'static str) -> RigError {
        RigError::NoReply {
            port: self.name.clone(),
            what,
            ms: REPLY_TIMEOUT.as_millis() as u64,
        }
    }

    /// Open the session (four tries, for a controller that is still booting or a line with
    /// stale or corrupted bytes); resets the controller to idle with every muscle vented.
    pub fn hello(&mut self) -> Result<ControllerInfo, RigError> {
        // A lone delimiter ends whatever partial frame the controller holds.
        self.port.write_all(&[0]).map_err(|e| self.io(e))?;
        for attempt in 0..ATTEMPTS {
            if attempt > 0 {
                self.link.retries += 1;
            }
            let seq = self.send(&Message::Hello {
                protocol: PROTOCOL_VERSION,
            })?;
            let deadline = Instant::now() + REPLY_TIMEOUT;
            while let Some(reply) = self.next_message(deadline)? {
                match reply {
                    Message::HelloAck {
                        protocol,
                        valves,
                        sensors,
                        max_events,
                        scale,
                    } => {
                        if sensors == 0 || usize::from(sensors) > MAX_SENSORS || scale.step_mpa == 0 {
                            return Err(RigError::Protocol(format!(
                                "the controller on {} reports {sensors} sensors and a {} mPa code step: \
                                 expected 1 to {MAX_SENSORS} sensors and a nonzero step",
                                self.name, scale.step_mpa
                            )));
                        }
                        return Ok(ControllerInfo {
                            protocol,
                            valves,
                            sensors,
                            max_events,
                            scale,
                        });
                    }
                    Message::Nack {
                        reason: NackReason::Corrupt,
                        ..
                    } => break,
                    Message::Nack { seq: s, reason } if s == seq => {
                        return Err(RigError::Refused { what: "hello", reason });
                    }
                    _ => {}
                }
            }
        }
        Err(self.no_reply("hello"))
    }

    /// Upload `events` (announced with their CRC-32, then in chunks).
    pub fn upload(&mut self, events: &[Event]) -> Result<(), RigError> {
        self.request(
            "the schedule",
            &Message::ScheduleBegin {
                events: u16::try_from(events.len())
                    .map_err(|_| RigError::Schedule(format!("{} events is too many", events.len())))?,
                crc32: schedule_crc(events),
            },
        )?;
        for (k, chunk) in events.chunks(CHUNK_EVENTS).enumerate() {
            let mut evs = [Event::EMPTY; CHUNK_EVENTS];
            evs[..chunk.len()].copy_from_slice(chunk);
            self.request(
                "a schedule chunk",
                &Message::ScheduleChunk {
                    first: (k * CHUNK_EVENTS) as u16,
                    count: chunk.len() as u8,
                    events: evs,
                },
            )?;
        }
        Ok(())
    }

    /// Arm: the controller validates the schedule.
    pub fn arm(&mut self, sample_hz: u16, filter: bool) -> Result<(), RigError> {
        self.request("arming", &Message::Arm { sample_hz, filter })
    }

    /// Keep the session alive (heartbeats) until `done` says so, e.g. while a person confirms.
    pub fn keep_alive_until(&mut self, done: &mut dyn FnMut() -> bool) -> Result<(), RigError> {
        while !done() {
            self.heartbeat()?;
            self.read_some()?;
            if let Some(Message::Fault { reason }) = self.inbox.iter().find(|m| matches!(m, Message::Fault { .. })) {
                return Err(RigError::Fault { reason: *reason });
            }
        }
        Ok(())
    }

    /// Abort: every muscle vents.
    pub fn abort(&mut self) -> Result<(), RigError> {
        self.request("abort", &Message::Abort)
    }

    /// Fire the armed schedule after `delay_us` and record until it ends. When `abort` says so
    /// (Ctrl-C), Abort is sent. The record is returned however the run ended.
    pub fn fire(
        &mut self,
        info: ControllerInfo,
        sample_hz: u16,
        delay_us: u32,
        abort: &dyn Fn() -> bool,
        progress: &mut dyn FnMut(Progress<'_>),
    ) -> Result<RunRecord, RigError> {
        self.request("fire", &Message::Fire { delay_us })?;
        let link_timeout = LINK_TIMEOUT.max(Duration::from_micros(3_000_000 / u64::from(sample_hz.max(1))));
        let mut record = RunRecord {
            info,
            sample_hz,
            t0_us: None,
            samples: Vec::new(),
            switches: Vec::new(),
            status: RunStatus::Aborted,
            link: LinkStats::default(),
            run_bytes: 0,
            run_seconds: 0.0,
        };
        let mut unpacker = Unpacker::new(info.scale);
        let started = Instant::now();
        let bytes_before = self.link.bytes_received;
        self.last_received = started;
        let result = self.record_run(&mut record, &mut unpacker, link_timeout, abort, progress);
        record.link = self.link;
        record.run_bytes = self.link.bytes_received - bytes_before;
        record.run_seconds = started.elapsed().as_secs_f64();
        result.map(|()| record)
    }

    /// Receive the run's messages into `record` until it ends; its status says how.
    fn record_run(
        &mut self,
        record: &mut RunRecord,
        unpacker: &mut Unpacker,
        link_timeout: Duration,
        abort: &dyn Fn() -> bool,
        progress: &mut dyn FnMut(Progress<'_>),
    ) -> Result<(), RigError> {
        loop {
            if abort() {
                // Best effort: the controller's watchdog vents anyway if this is lost.
                let _ = self.abort();
                record.status = RunStatus::Aborted;
                return Ok(());
            }
            let silent = self.last_received.elapsed();
            if silent > link_timeout {
                record.status = RunStatus::LostLink {
                    silent_ms: silent.as_millis() as u64,
                    error: None,
                };
                return Ok(());
            }
            let m = match self.next_message(Instant::now() + Duration::from_millis(20)) {
                Ok(Some(m)) => m,
                Ok(None) => continue,
                Err(e) => {
                    record.status = RunStatus::LostLink {
                        silent_ms: self.last_received.elapsed().as_millis() as u64,
                        error: Some(e.to_string()),
                    };
                    return Ok(());
                }
            };
            match m {
                Message::Started { t0_us, valves } => {
                    record.t0_us = Some(t0_us);
                    unpacker.started(valves);
                }
                Message::Switched { t_us, channel, state } => {
                    if !unpacker.switched(t_us, channel, state) {
                        return Err(RigError::Protocol(format!(
                            "the controller on {} reported more than {} valve switches ahead of its samples",
                            self.name,
                            pamkit_wire::unpack::PENDING_SWITCHES
                        )));
                    }
                    record.switches.push(Switch { t_us, channel, state });
                }
                Message::Samples(block) => {
                    self.add_block(record, unpacker, &block)?;
                    if let Some(last) = record.samples.last() {
                        let t0 = record.t0_us.unwrap_or(last.t_us);
                        progress(Progress {
                            time_s: (last.t_us as f64 - t0 as f64) * 1e-6,
                            samples: record.samples.len(),
                            last,
                        });
                    }
                }
                Message::Done { samples, dropped } => {
                    record.status = RunStatus::Done { samples, dropped };
                    return Ok(());
                }
                Message::Fault { reason } => {
                    record.status = RunStatus::Fault(reason);
                    return Ok(());
                }
                _ => {}
            }
        }
    }

    /// Unpack a block of samples into the record, checking it against the controller's
    /// sensor count.
    fn add_block(&self, record: &mut RunRecord, unpacker: &mut Unpacker, block: &SampleBlock) -> Result<(), RigError> {
        let n = usize::from(block.count);
        if block.sensors != record.info.sensors || n > SampleBlock::capacity(block.sensors) || block.period_us == 0 {
            return Err(RigError::Protocol(format!(
                "the controller on {} sent a block of {n} samples of {} sensors every {} µs: expected {} sensors, \
                 at most {} samples, a nonzero period",
                self.name,
                block.sensors,
                block.period_us,
                record.info.sensors,
                SampleBlock::capacity(record.info.sensors)
            )));
        }
        record.samples.extend((0..n).filter_map(|i| unpacker.sample(block, i)));
        Ok(())
    }

    /// The controller's watchdog, ms.
    pub fn watchdog_ms() -> u64 {
        HEARTBEAT_TIMEOUT_US / 1000
    }
}
