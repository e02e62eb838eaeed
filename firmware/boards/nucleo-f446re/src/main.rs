//! pamkit valve controller on an ST Nucleo-F446RE (STM32F446RE, Cortex-M4F).
//!
//! The board side of `pamkit-firmware`: a 1 MHz clock on the 32-bit TIM2 (extended to 64 bits in
//! software), two GPIO outputs per valve channel (inflate line, vent line), ADC1 single
//! conversions of 0.5–4.5 V pressure transducers, and the protocol on USART2, which the
//! Nucleo's ST-LINK bridges to the host as a USB virtual COM port. Pin map and transducer
//! assumptions: README.md beside this crate.
//!
//! The main loop busy-polls: it drains the UART receiver into the frame decoder, feeds decoded
//! frames to the controller, calls `Controller::poll` whenever its deadline has passed, and
//! moves queued replies to the UART transmitter one byte at a time without waiting for the
//! line, so a slow link makes the core drop samples (it counts them) instead of stalling the
//! schedule. `Timer::wake_at` is therefore a no-op; no interrupt is used.
//!
//! Safety: every channel is vented as soon as its pins are outputs, again by
//! `Controller::start`, on any later init failure (then the board halts), and by the panic
//! handler (the one `unsafe` block of this crate, which writes the GPIO set/reset registers
//! directly because it cannot reach the pins owned by the main loop).

#![no_std]
#![no_main]
#![deny(unsafe_op_in_unsafe_fn)]
#![deny(clippy::unwrap_used, clippy::expect_used)]

use core::cell::Cell;

use cortex_m_rt::entry;
use pamkit_firmware::{Adc, Config, Controller, Timer, Valves};
use pamkit_wire::{FrameDecoder, MAX_FRAME, MAX_VALVES, ValveState, encode_frame};
use stm32f4xx_hal::{
    adc::{
        Adc as Adc1,
        config::{AdcConfig, Clock as AdcClock, Resolution, SampleTime},
    },
    gpio::{Analog, AnyPin, Output, PA0, PA1, PA4, PB0, PC0, PC1, PC2, PC3, PC4, PinExt, PushPull},
    nb, pac,
    prelude::*,
    rcc::Config as RccConfig,
    serial::{Rx, Serial, Tx, config::Config as SerialConfig},
    timer::CounterUs,
};

/// Valve channels this board drives (one muscle sensor each, plus the tank). Up to
/// [`BOARD_CHANNELS`]; the pins of every channel are in [`VALVE_PINS`] and [`Sensors::read_code`].
const VALVES: u8 = 4;
/// Channels the pin map below provides (the protocol's maximum).
const BOARD_CHANNELS: usize = MAX_VALVES;
const _: () = assert!(VALVES >= 1 && VALVES as usize <= BOARD_CHANNELS);

/// UART baud rate of the ST-LINK virtual COM port.
const BAUD: u32 = 115_200;

/// The valve pin map as (port, pin) pairs, port 0 = GPIOA: `[inflate, vent]` per channel.
/// The HAL pins built in `main` are checked against this table at start-up, and the panic
/// handler vents through it.
const VALVE_PINS: [[(u8, u8); 2]; BOARD_CHANNELS] = [
    [(PORT_A, 10), (PORT_B, 3)],  // ch 0: D2 / D3
    [(PORT_B, 5), (PORT_B, 4)],   // ch 1: D4 / D5
    [(PORT_B, 10), (PORT_A, 8)],  // ch 2: D6 / D7
    [(PORT_A, 9), (PORT_C, 7)],   // ch 3: D8 / D9
    [(PORT_C, 8), (PORT_C, 6)],   // ch 4: morpho CN10
    [(PORT_C, 5), (PORT_B, 12)],  // ch 5: morpho CN10
    [(PORT_B, 13), (PORT_B, 14)], // ch 6: morpho CN10
    [(PORT_B, 15), (PORT_B, 1)],  // ch 7: morpho CN10
];
/// Every pin in [`VALVE_PINS`] is on port A, B or C (the ports the panic handler writes) and
/// numbered 0–15, and no pin is named twice.
const PIN_TABLE_OK: bool = {
    let mut ok = true;
    let mut i = 0;
    while i < 2 * BOARD_CHANNELS {
        let (port, pin) = VALVE_PINS[i / 2][i % 2];
        ok &= port <= PORT_C && pin < 16;
        let mut j = i + 1;
        while j < 2 * BOARD_CHANNELS {
            let (p2, n2) = VALVE_PINS[j / 2][j % 2];
            ok &= !(p2 == port && n2 == pin);
            j += 1;
        }
        i += 1;
    }
    ok
};
const _: () = assert!(PIN_TABLE_OK);
const PORT_A: u8 = 0;
const PORT_B: u8 = 1;
const PORT_C: u8 = 2;

// ---------------------------------------------------------------------------------------------
// Pressure transducers.
//
// Assumed: a ratiometric 0.5–4.5 V transducer for 0–100 psi gauge on a 5 V supply (e.g. the
// common three-wire automotive/industrial kind), its output through a divider of 10 kΩ (top)
// and 20 kΩ (bottom) to the ADC pin, so 4.5 V reads 3.0 V and a 5 V fault still stays at the
// 3.3 V rail. The ADC's reference is VDDA (3.3 V on the Nucleo), measured at start-up against
// the internal reference by the HAL.

/// Transducer output at zero gauge pressure, µV.
const SENSOR_ZERO_UV: i64 = 500_000;
/// Transducer output span over its range (4.5 V − 0.5 V), µV.
const SENSOR_SPAN_UV: i64 = 4_000_000;
/// Full-scale gauge pressure: 100 psi, Pa.
const SENSOR_FULL_SCALE_PA: i64 = 689_476;
/// The divider: transducer volts = pin volts × NUM / DEN (20 kΩ / (10 kΩ + 20 kΩ) inverted).
const DIVIDER_NUM: i64 = 3;
const DIVIDER_DEN: i64 = 2;
/// 12-bit conversions: codes 0..4096 span 0..VDDA.
const ADC_FULL_SCALE: i64 = 1 << 12;
/// Sampling time per conversion: (112 + 12) ADC clocks at 21 MHz ≈ 5.9 µs, ample for the
/// divider's 6.7 kΩ source; all nine inputs take < 60 µs, shorter than one UART byte (87 µs),
/// so a sample does not overrun the receiver.
const SAMPLE_TIME: SampleTime = SampleTime::Cycles_112;

/// Gauge pressure, Pa, of an ADC code, with VDDA in mV. Below 0.5 V (a disconnected sensor
/// reads 0 V) this is negative; above 4.5 V it exceeds full scale. Both are reported as read;
/// the controller's pressure limit acts on the high side.
fn code_to_pa(code: u16, vdda_mv: u32) -> i32 {
    let pin_uv = i64::from(code) * i64::from(vdda_mv) * 1000 / ADC_FULL_SCALE;
    let sensor_uv = pin_uv * DIVIDER_NUM / DIVIDER_DEN;
    let pa = (sensor_uv - SENSOR_ZERO_UV) * SENSOR_FULL_SCALE_PA / SENSOR_SPAN_UV;
    // In range for any code and any VDDA up to 3.6 V; clamp anyway rather than wrap.
    i32::try_from(pa).unwrap_or(if pa < 0 { i32::MIN } else { i32::MAX })
}

// ---------------------------------------------------------------------------------------------
// The board.

/// TIM2 counts at 1 MHz from 0 to `u32::MAX - 1` (the HAL's `Counter::start` loads the
/// auto-reload register with ticks − 1), so it wraps every `TIM2_PERIOD` µs, ≈ 71.6 minutes.
const TIM2_PERIOD: u64 = u32::MAX as u64;

/// A 64-bit microsecond clock from the 32-bit TIM2: each read compares the counter with the
/// previous read and adds a period when it went backwards. Correct as long as it is read at
/// least once per period, which the busy main loop does thousands of times a second.
struct Clock {
    counter: CounterUs<pac::TIM2>,
    last_raw: Cell<u32>,
    base_us: Cell<u64>,
}

impl Clock {
    fn now(&self) -> u64 {
        let raw = self.counter.now().ticks();
        if raw < self.last_raw.get() {
            self.base_us.set(self.base_us.get() + TIM2_PERIOD);
        }
        self.last_raw.set(raw);
        self.base_us.get() + u64::from(raw)
    }
}

/// Two push-pull outputs per channel: `[inflate, vent]`.
struct ValvePins {
    pins: [[AnyPin<Output<PushPull>>; 2]; BOARD_CHANNELS],
}

impl ValvePins {
    /// Drive `channel` to `state`. The line being switched off goes low before the other goes
    /// high, so the two are never high together.
    fn set(&mut self, channel: u8, state: ValveState) {
        let Some([inflate, vent]) = self.pins.get_mut(usize::from(channel)) else {
            return;
        };
        match state {
            ValveState::Seal => {
                inflate.set_low();
                vent.set_low();
            }
            ValveState::Inflate => {
                vent.set_low();
                inflate.set_high();
            }
            ValveState::Vent => {
                inflate.set_low();
                vent.set_high();
            }
        }
    }

    fn vent_all(&mut self) {
        for c in 0..VALVES {
            self.set(c, ValveState::Vent);
        }
    }

    /// Whether the pins are the ones [`VALVE_PINS`] names (the panic handler relies on it).
    fn match_table(&self) -> bool {
        self.pins.iter().zip(VALVE_PINS.iter()).all(|(pins, table)| {
            pins.iter()
                .zip(table.iter())
                .all(|(p, &(port, pin))| p.port_id() == port && p.pin_id() == pin)
        })
    }
}

/// ADC1 and its analog inputs: muscles 0–7, then the tank.
struct Sensors {
    adc: Adc1<pac::ADC1>,
    vdda_mv: u32,
    m0: PA0<Analog>,
    m1: PA1<Analog>,
    m2: PA4<Analog>,
    m3: PB0<Analog>,
    m4: PC0<Analog>,
    m5: PC2<Analog>,
    m6: PC3<Analog>,
    m7: PC4<Analog>,
    tank: PC1<Analog>,
}

impl Sensors {
    /// One conversion of `sensor` (muscles in channel order, then the tank); `None` for a
    /// sensor this board does not have.
    fn read_code(&mut self, sensor: u8) -> Option<u16> {
        if sensor == VALVES {
            return Some(self.adc.convert(&self.tank, SAMPLE_TIME));
        }
        if sensor > VALVES {
            return None;
        }
        let a = &mut self.adc;
        Some(match sensor {
            0 => a.convert(&self.m0, SAMPLE_TIME),
            1 => a.convert(&self.m1, SAMPLE_TIME),
            2 => a.convert(&self.m2, SAMPLE_TIME),
            3 => a.convert(&self.m3, SAMPLE_TIME),
            4 => a.convert(&self.m4, SAMPLE_TIME),
            5 => a.convert(&self.m5, SAMPLE_TIME),
            6 => a.convert(&self.m6, SAMPLE_TIME),
            7 => a.convert(&self.m7, SAMPLE_TIME),
            _ => return None,
        })
    }
}

/// Everything the controller drives.
struct Board {
    clock: Clock,
    valves: ValvePins,
    sensors: Sensors,
}

impl Timer for Board {
    fn now_us(&self) -> u64 {
        self.clock.now()
    }
    // `wake_at` keeps the trait's no-op: the main loop busy-polls `next_deadline_us`.
}

impl Valves for Board {
    fn set(&mut self, channel: u8, state: ValveState) {
        self.valves.set(channel, state);
    }
}

impl Adc for Board {
    fn read_pa(&mut self, sensor: u8) -> i32 {
        match self.sensors.read_code(sensor) {
            Some(code) => code_to_pa(code, self.sensors.vdda_mv),
            // The core only asks for sensors 0..=VALVES; anything else reads as over the
            // limit, so a mismatch vents rather than passing silently.
            None => i32::MAX,
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The UART link.

/// Outgoing frames, one at a time: the encoded bytes and how many are sent.
struct TxQueue {
    buf: [u8; MAX_FRAME],
    len: usize,
    sent: usize,
}

impl TxQueue {
    const fn new() -> Self {
        TxQueue {
            buf: [0; MAX_FRAME],
            len: 0,
            sent: 0,
        }
    }

    /// Move bytes to the transmitter while its data register is free, taking the next
    /// message from the controller when the current frame is done. Never waits.
    fn service(&mut self, tx: &mut Tx<pac::USART2>, controller: &mut Controller, seq: &mut u16) {
        loop {
            if self.sent == self.len {
                let Some(message) = controller.pop_outgoing() else {
                    return;
                };
                match encode_frame(*seq, &message, &mut self.buf) {
                    Ok(n) => {
                        self.len = n;
                        self.sent = 0;
                        *seq = seq.wrapping_add(1);
                    }
                    // MAX_FRAME always fits a message; drop it if that ever fails.
                    Err(_) => continue,
                }
            }
            match tx.write(self.buf[self.sent]) {
                Ok(()) => self.sent += 1,
                // A transmit error cannot happen on this UART; either way, try again later.
                Err(nb::Error::WouldBlock | nb::Error::Other(_)) => return,
            }
        }
    }
}

/// Feed every byte the receiver holds to the decoder and every complete frame to the
/// controller. A receive error (overrun, framing, noise) loses that byte; the frame it was in
/// then fails its CRC, the controller answers Nack (corrupt) and the host resends.
fn service_rx(rx: &mut Rx<pac::USART2>, decoder: &mut FrameDecoder, controller: &mut Controller, board: &mut Board) {
    loop {
        match rx.read() {
            Ok(byte) => {
                match decoder.push(byte) {
                    Some(Ok((seq, message))) => controller.handle(seq, message, board),
                    // A corrupted frame: the controller asks the host to resend.
                    Some(Err(_)) => controller.frame_error(),
                    None => {}
                }
            }
            Err(nb::Error::Other(_)) => {}
            Err(nb::Error::WouldBlock) => return,
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Start-up and the main loop.

/// Vent every channel and stop: the end of an init failure. The outputs keep their level.
fn halt_vented(valves: &mut ValvePins) -> ! {
    valves.vent_all();
    loop {
        cortex_m::asm::nop();
    }
}

#[entry]
fn main() -> ! {
    // `take` is None only if called twice; then nothing can be driven at all.
    let Some(dp) = pac::Peripherals::take() else {
        loop {
            cortex_m::asm::nop();
        }
    };

    // 16 MHz HSI through the PLL: SYSCLK = HCLK = 168 MHz, APB1 42 MHz (TIM2 at 84 MHz),
    // APB2 84 MHz (ADC at 84 / 4 = 21 MHz, under its 36 MHz limit). HSI needs no solder bridge
    // for the ST-LINK's 8 MHz MCO; the UART and the timers do not need crystal accuracy.
    let mut rcc = dp
        .RCC
        .freeze(RccConfig::hsi().sysclk(168.MHz()).pclk1(42.MHz()).pclk2(84.MHz()));

    let gpioa = dp.GPIOA.split(&mut rcc);
    let gpiob = dp.GPIOB.split(&mut rcc);
    let gpioc = dp.GPIOC.split(&mut rcc);

    // Valves first, and vented at once: everything below may fail.
    let mut valves = ValvePins {
        pins: [
            [
                gpioa.pa10.into_push_pull_output().erase(),
                gpiob.pb3.into_push_pull_output().erase(),
            ],
            [
                gpiob.pb5.into_push_pull_output().erase(),
                gpiob.pb4.into_push_pull_output().erase(),
            ],
            [
                gpiob.pb10.into_push_pull_output().erase(),
                gpioa.pa8.into_push_pull_output().erase(),
            ],
            [
                gpioa.pa9.into_push_pull_output().erase(),
                gpioc.pc7.into_push_pull_output().erase(),
            ],
            [
                gpioc.pc8.into_push_pull_output().erase(),
                gpioc.pc6.into_push_pull_output().erase(),
            ],
            [
                gpioc.pc5.into_push_pull_output().erase(),
                gpiob.pb12.into_push_pull_output().erase(),
            ],
            [
                gpiob.pb13.into_push_pull_output().erase(),
                gpiob.pb14.into_push_pull_output().erase(),
            ],
            [
                gpiob.pb15.into_push_pull_output().erase(),
                gpiob.pb1.into_push_pull_output().erase(),
            ],
        ],
    };
    valves.vent_all();
    if !valves.match_table() {
        halt_vented(&mut valves);
    }

    // TIM2 at 1 MHz. The HAL asserts that the timer clock is a whole number of MHz: check
    // first, so a clock change vents and halts instead of panicking.
    if rcc.clocks.timclk1().raw() % 1_000_000 != 0 {
        halt_vented(&mut valves);
    }
    let mut counter = dp.TIM2.counter_us(&mut rcc);
    if counter.start(u32::MAX.micros()).is_err() {
        halt_vented(&mut valves);
    }
    let clock = Clock {
        counter,
        last_raw: Cell::new(0),
        base_us: Cell::new(0),
    };

    // USART2 on PA2 (TX) / PA3 (RX), AF7: the ST-LINK virtual COM port.
    let serial: Serial<pac::USART2> = match Serial::new(
        dp.USART2,
        (gpioa.pa2, gpioa.pa3),
        SerialConfig::default().baudrate(BAUD.bps()),
        &mut rcc,
    ) {
        Ok(s) => s,
        Err(_) => halt_vented(&mut valves),
    };
    let (mut tx, mut rx) = serial.split();

    // ADC1, 12-bit single conversions; VDDA measured against VREFINT by `Adc::new`.
    let adc_config = AdcConfig::default()
        .clock(AdcClock::Pclk2_div_4)
        .resolution(Resolution::Twelve)
        .default_sample_time(SAMPLE_TIME);
    let adc = Adc1::new(dp.ADC1, true, adc_config, &mut rcc);
    let vdda_mv = adc.reference_voltage();
    if !(2_400..=3_600).contains(&vdda_mv) {
        // Outside the STM32F446's VDDA range: the calibration failed, pressures would be wrong.
        halt_vented(&mut valves);
    }
    let sensors = Sensors {
        adc,
        vdda_mv,
        m0: gpioa.pa0.into_analog(),
        m1: gpioa.pa1.into_analog(),
        m2: gpioa.pa4.into_analog(),
        m3: gpiob.pb0.into_analog(),
        m4: gpioc.pc0.into_analog(),
        m5: gpioc.pc2.into_analog(),
        m6: gpioc.pc3.into_analog(),
        m7: gpioc.pc4.into_analog(),
        tank: gpioc.pc1.into_analog(),
    };

    let mut board = Board { clock, valves, sensors };
    let mut controller = Controller::new(Config::new(VALVES));
    controller.start(&mut board);

    let mut decoder = FrameDecoder::new();
    let mut outgoing = TxQueue::new();
    let mut tx_seq: u16 = 0;
    loop {
        service_rx(&mut rx, &mut decoder, &mut controller, &mut board);
        if board.now_us() >= controller.next_deadline_us() {
            controller.poll(&mut board);
        }
        outgoing.service(&mut tx, &mut controller, &mut tx_seq);
    }
}

// ---------------------------------------------------------------------------------------------
// Panics.

/// On a panic, vent every channel and stop. The main loop owns the pins, so this writes the
/// GPIO bit set/reset registers directly, from [`VALVE_PINS`] (checked against the HAL's pins
/// at start-up): inflate lines low first, then vent lines high. A panic before the pins are
/// outputs only presets their output latches, which is harmless.
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    cortex_m::interrupt::disable();
    let mut reset = [0u32; 3];
    let mut set = [0u32; 3];
    for [(ip, ipin), (vp, vpin)] in VALVE_PINS.iter().take(usize::from(VALVES)).copied() {
        // In range by `PIN_TABLE_OK`; `get_mut` so that nothing here can panic again.
        if let Some(r) = reset.get_mut(usize::from(ip)) {
            *r |= 1 << (16 + u32::from(ipin));
        }
        if let Some(s) = set.get_mut(usize::from(vp)) {
            *s |= 1 << u32::from(vpin);
        }
    }
    for bits in [reset, set] {
        // SAFETY: BSRR is write-only and acts per bit: a write changes only the outputs of the
        // pins whose bits are set, whatever else owns the port (a zero word changes nothing).
        // The pointers are the PAC's register blocks.
        unsafe {
            (*pac::GPIOA::ptr()).bsrr().write(|w| w.bits(bits[0]));
            (*pac::GPIOB::ptr()).bsrr().write(|w| w.bits(bits[1]));
            (*pac::GPIOC::ptr()).bsrr().write(|w| w.bits(bits[2]));
        }
    }
    loop {
        cortex_m::asm::nop();
    }
}
