//! Fuzz target: the actuation file (parse_actuation). No panic; errors name the file; accepted values are finite.

#![no_main]

#[path = "check.rs"]
mod check;

use libfuzzer_sys::fuzz_target;
use pamkit::description::actuation::parse_actuation;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let name = "fuzz/actuation.toml";
    match parse_actuation(text, name) {
        Err(e) => check::names(&e, name),
        Ok(a) => check::finite(&a),
    }
});
