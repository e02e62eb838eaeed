//! Fuzz target: the valve controller's byte stream (raw bytes, not UTF-8). The frame decoder
//! never panics, and every frame it accepts, fed to the firmware core, leaves no muscle
//! inflating outside a running schedule.

#![no_main]

use libfuzzer_sys::fuzz_target;
use pamkit_firmware::{Adc, Config, Controller, State, Timer, Valves};
use pamkit_wire::{FrameDecoder, ValveState};

struct Board {
    now: u64,
    valves: [ValveState; 8],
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
        0
    }
}

fuzz_target!(|data: &[u8]| {
    let mut hw = Board {
        now: 0,
        valves: [ValveState::Seal; 8],
    };
    let mut c = Controller::new(Config::new(4));
    c.start(&mut hw);
    let mut d = FrameDecoder::new();
    for &b in data {
        hw.now += 997;
        if let Some(Ok((seq, m))) = d.push(b) {
            c.handle(seq, m, &mut hw);
        }
        c.poll(&mut hw);
        while c.pop_outgoing().is_some() {}
        assert!(
            !hw.valves.contains(&ValveState::Inflate) || c.state() == State::Running,
            "inflating in {:?}",
            c.state()
        );
    }
});
