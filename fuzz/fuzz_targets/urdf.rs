//! Fuzz target: the URDF robot description (parse_urdf). No panic; errors name the file; accepted values are finite.

#![no_main]

#[path = "check.rs"]
mod check;

use libfuzzer_sys::fuzz_target;
use pamkit::description::parse_urdf;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let name = "fuzz/robot.urdf";
    match parse_urdf(text, name) {
        Err(e) => check::names(&e, name),
        Ok(m) => check::finite(&(&m.links, &m.screws, &m.contacts)),
    }
});
