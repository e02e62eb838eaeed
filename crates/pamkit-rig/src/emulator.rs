//! The valve controller played in software: the firmware core on a simulated clock, with the
//! [`Plant`] behind its valves and ADC, speaking the protocol on any byte stream (a
//! pseudo-terminal, so `pamkit run --port` works end to end without hardware).

use std::io::{ErrorKind, Read, Write};
use std::time::Instant;

use pamkit_firmware::{Adc, Config, Controller, State, Timer, Valves};
use pamkit_wire::{FrameDecoder, MAX_FRAME, Message, ValveState, encode_frame};

use crate::plant::Plant;

/// How long `--once` keeps serving after its run ended, µs.
const LINGER_US: u64 = 1_000_000;

/// The board the core runs on: the simulated clock and the plant.
struct Board<'a> {
    now_us: u64,
    plant: &'a mut Plant,
    switches: &'a mut Vec<(u64, u8, ValveState)>,
}

impl Timer for Board<'_> {
    fn now_us(&self) -> u64 {
        self.now_us
    }
}

impl Valves for Board<'_> {
    fn set(&mut self, channel: u8, state: ValveState) {
        self.switches.push((self.now_us, channel, state));
        if state == ValveState::Vent {
            self.plant.vent(usize::from(channel), self.now_us);
        }
    }
}

impl Adc for Board<'_> {
    fn read_pa(&mut self, sensor: u8) -> i32 {
        self.plant.read(usize::from(sensor), self.now_us)
    }
}

/// A controller and its plant.
pub struct Emulator {
    controller: Controller,
    plant: Plant,
    now_us: u64,
    out_seq: u16,
    /// The serial line's rate, bits/s (10 bits a byte, 8N1); `None` is unlimited (USB CDC).
    baud: Option<u32>,
    /// The frame being sent and how much of it has gone.
    tx: ([u8; MAX_FRAME], usize, usize),
    /// Bytes the line may carry now (it fills at the baud rate, up to a 16-byte FIFO).
    tx_credit: f64,
    tx_clock_us: u64,
    /// Every valve switch the core made: (MCU µs, channel, state), for checks.
    pub switches: Vec<(u64, u8, ValveState)>,
    /// What happened, for the emulator's console (fire, done, faults, plant errors).
    pub log: Vec<String>,
}

impl Emulator {
    /// The firmware core with `config`, booted at MCU time 0, driving `plant`; its sensors are
    /// the plant's, so their scale replaces `config.scale`.
    pub fn new(config: Config, plant: Plant) -> Self {
        let config = Config {
            scale: plant.scale(),
            ..config
        };
        let mut em = Emulator {
            controller: Controller::new(config),
            plant,
            now_us: 0,
            out_seq: 0,
            baud: None,
            tx: ([0; MAX_FRAME], 0, 0),
            tx_credit: 0.0,
            tx_clock_us: 0,
            switches: Vec::new(),
            log: Vec::new(),
        };
        let mut board = Board {
            now_us: 0,
            plant: &mut em.plant,
            switches: &mut em.switches,
        };
        em.controller.start(&mut board);
        em
    }

    /// Send at most `baud` bits/s (8N1, as a UART; `None` unlimited): what the core cannot
    /// send waits in its outbox, and samples are dropped when that fills.
    pub fn with_baud(mut self, baud: Option<u32>) -> Self {
        self.baud = baud.filter(|&b| b > 0);
        self
    }

    /// The simulated MCU clock, µs.
    pub fn now_us(&self) -> u64 {
        self.now_us
    }

    /// The controller's state.
    pub fn state(&self) -> State {
        self.controller.state()
    }

    /// When the core next needs a poll, µs of MCU time.
    pub fn next_deadline_us(&self) -> u64 {
        self.controller.next_deadline_us()
    }

    fn advance(&mut self, t_us: u64) {
        self.now_us = self.now_us.max(t_us);
    }

    /// Hand the core one host frame at MCU time `t_us` (or now, if later).
    pub fn receive(&mut self, seq: u16, message: Message, t_us: u64) {
        self.advance(t_us);
        let armed = self.controller.state() == State::Armed;
        let mut board = Board {
            now_us: self.now_us,
            plant: &mut self.plant,
            switches: &mut self.switches,
        };
        self.controller.handle(seq, message, &mut board);
        if let (true, Message::Fire { delay_us }, State::Running) = (armed, message, self.controller.state()) {
            let t0 = self.now_us + u64::from(delay_us);
            let events = self.controller.schedule().to_vec();
            match self.plant.fire(t0, &events) {
                Ok(()) => self.log.push(format!(
                    "fired: {} events, time zero at {:.3} s MCU time",
                    events.len(),
                    t0 as f64 * 1e-6
                )),
                Err(e) => self.log.push(format!("the plant could not simulate the schedule: {e}")),
            }
        }
    }

    /// Poll the core at MCU time `t_us` (or now, if later).
    pub fn poll(&mut self, t_us: u64) {
        self.advance(t_us);
        let mut board = Board {
            now_us: self.now_us,
            plant: &mut self.plant,
            switches: &mut self.switches,
        };
        self.controller.poll(&mut board);
    }

    /// The core's next outgoing message.
    pub fn pop_outgoing(&mut self) -> Option<Message> {
        let m = self.controller.pop_outgoing()?;
        self.log_message(&m);
        Some(m)
    }

    /// Note a run's end on the console.
    fn log_message(&mut self, m: &Message) {
        match *m {
            Message::Done { samples, dropped } => self.log.push(format!("done: {samples} samples, {dropped} dropped")),
            Message::Fault { reason } => self
                .log
                .push(format!("fault: {}", crate::error::describe_fault(&reason))),
            _ => {}
        }
    }

    /// Serve the protocol on `port` (reads must time out after about a millisecond) until
    /// `stop` is set or, with `once`, until one fired run has ended (and its messages are
    /// sent). The MCU clock follows the wall clock, and the core is polled exactly at its
    /// deadlines on the MCU clock, as a timer interrupt would.
    pub fn serve<P: Read + Write>(
        &mut self,
        port: &mut P,
        stop: &dyn Fn() -> bool,
        once: bool,
        console: &mut dyn FnMut(&str),
    ) -> std::io::Result<()> {
        let start = Instant::now();
        let wall_us = |start: Instant| start.elapsed().as_micros() as u64;
        let mut decoder = FrameDecoder::new();
        let mut buf = [0u8; 512];
        let mut fired = false;
        let mut ended_at: Option<u64> = None;
        while !stop() {
            while self.next_deadline_us() <= wall_us(start) {
                let d = self.next_deadline_us();
                self.poll(d);
                self.flush(port)?;
            }
            match port.read(&mut buf) {
                Ok(n) => {
                    // Whatever fell due while the read waited happens first, at its deadline.
                    let t = wall_us(start);
                    while self.next_deadline_us() <= t {
                        let d = self.next_deadline_us();
                        self.poll(d);
                    }
                    for &b in &buf[..n] {
                        match decoder.push(b) {
                            Some(Ok((seq, m))) => {
                                fired |= matches!(m, Message::Fire { .. });
                                self.receive(seq, m, t);
                            }
                            Some(Err(_)) => self.controller.frame_error(),
                            None => {}
                        }
                    }
                    self.flush(port)?;
                }
                Err(e)
                    if matches!(
                        e.kind(),
                        ErrorKind::TimedOut | ErrorKind::WouldBlock | ErrorKind::Interrupted
                    ) => {}
                Err(e) => return Err(e),
            }
            // The line keeps sending between events (at its baud rate).
            let t = wall_us(start);
            while self.next_deadline_us() <= t {
                let d = self.next_deadline_us();
                self.poll(d);
                self.flush(port)?;
            }
            self.advance(t);
            self.flush(port)?;
            for line in self.log.drain(..) {
                console(&line);
            }
            let drained = self.tx.1 == self.tx.2 && self.controller.outgoing_len() == 0;
            if once && fired && drained && matches!(self.state(), State::Done | State::Fault) {
                // Linger, so the host reads the run's last frames before this side of the
                // pseudo-terminal closes (closing it discards what the host has not read).
                let ended = *ended_at.get_or_insert(t);
                if t.saturating_sub(ended) < LINGER_US {
                    continue;
                }
                return Ok(());
            }
        }
        Ok(())
    }

    /// Send what the line carries by now: every queued message when unlimited, else bytes at
    /// the baud rate. Bytes nobody reads are dropped, as on a UART.
    fn flush<P: Write>(&mut self, port: &mut P) -> std::io::Result<()> {
        let now = self.now_us;
        if let Some(baud) = self.baud {
            let dt = now.saturating_sub(self.tx_clock_us) as f64 * 1e-6;
            self.tx_credit = (self.tx_credit + dt * f64::from(baud) / 10.0).min(16.0);
        }
        self.tx_clock_us = now;
        loop {
            let (frame, len, sent) = &mut self.tx;
            if *sent == *len {
                let Some(m) = self.controller.pop_outgoing() else {
                    break;
                };
                self.log_message(&m);
                self.out_seq = self.out_seq.wrapping_add(1);
                let Ok(n) = encode_frame(self.out_seq, &m, &mut self.tx.0) else {
                    continue;
                };
                self.tx.1 = n;
                self.tx.2 = 0;
                continue;
            }
            let room = match self.baud {
                Some(_) => (self.tx_credit.floor() as usize).min(*len - *sent),
                None => *len - *sent,
            };
            if room == 0 {
                break;
            }
            match port.write_all(&frame[*sent..*sent + room]) {
                Ok(()) => {}
                Err(e) if matches!(e.kind(), ErrorKind::TimedOut | ErrorKind::WouldBlock) => {}
                Err(e) => return Err(e),
            }
            *sent += room;
            if self.baud.is_some() {
                self.tx_credit -= room as f64;
            }
        }
        port.flush().or_else(|e| {
            if e.kind() == ErrorKind::TimedOut {
                Ok(())
            } else {
                Err(e)
            }
        })
    }
}
