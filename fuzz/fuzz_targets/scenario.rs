//! Fuzz target: the scenario file (parse_scenario, then schedule_toml read back). No panic; errors name the file; accepted values are finite.

#![no_main]

#[path = "check.rs"]
mod check;

use libfuzzer_sys::fuzz_target;
use pamkit::description::scenario::{parse_scenario, schedule_toml};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let name = "fuzz/scenario.toml";
    match parse_scenario(text, name) {
        Err(e) => check::names(&e, name),
        Ok(f) => {
            check::finite(&f);
            let back = parse_scenario(&schedule_toml("fuzz", &f.valves), "schedule.toml");
            assert_eq!(
                back.map(|b| b.valves).ok(),
                Some(f.valves),
                "written schedules read back"
            );
        }
    }
});
