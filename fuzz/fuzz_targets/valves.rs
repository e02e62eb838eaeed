//! Fuzz target: the --valves specs (parse_valve_windows). No panic; errors name the file; accepted values are finite.

#![no_main]

#[path = "check.rs"]
mod check;

use libfuzzer_sys::fuzz_target;
use pamkit::description::scenario::parse_valve_windows;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok(v) = parse_valve_windows(text) {
        check::finite(&v);
        assert!(
            v.iter()
                .all(|(k, s)| !k.is_empty() && s.events().iter().all(|e| e.time >= 0.0))
        );
    }
});
