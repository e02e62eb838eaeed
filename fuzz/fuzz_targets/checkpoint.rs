//! Fuzz target: the swarm checkpoint JSON (parse_checkpoint). No panic; errors name the file; accepted values are finite.

#![no_main]

#[path = "check.rs"]
mod check;

use libfuzzer_sys::fuzz_target;
use pamkit::design::PsoSettings;
use pamkit::design::studies::parse_checkpoint;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let settings = PsoSettings {
        particles: 3,
        iterations: 4,
        seed: 7,
        ..PsoSettings::default()
    };
    let name = "fuzz/cam.checkpoint.json";
    match parse_checkpoint(text, name, "cam", &settings) {
        Err(e) => check::names(&e, name),
        Ok(st) => check::finite(&(&st.positions, &st.velocities, &st.best_positions, &st.global_best)),
    }
});
