//! What a board provides: a microsecond timer, the valve drivers and the pressure ADC.

use pamkit_wire::ValveState;

/// A free-running microsecond clock (e.g. the RP2040's 64-bit 1 MHz timer).
pub trait Timer {
    /// Microseconds since boot; never decreases.
    fn now_us(&self) -> u64;
    /// Ask to be polled again at `t_us` (arm a compare interrupt). A board that polls in a
    /// busy loop may ignore it.
    fn wake_at(&mut self, t_us: u64) {
        let _ = t_us;
    }
}

/// The valve drivers (an H-bridge per three-way valve, thesis §5.2).
pub trait Valves {
    /// Switch `channel` to `state` now.
    fn set(&mut self, channel: u8, state: ValveState);
}

/// The pressure transducers behind the ADC.
pub trait Adc {
    /// Read sensor `sensor` (muscles in channel order, then the tank): gauge pressure, Pa.
    fn read_pa(&mut self, sensor: u8) -> i32;
}
