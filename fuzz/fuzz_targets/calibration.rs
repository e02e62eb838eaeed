//! Fuzz target: the sensor calibration file (parse_calibration). No panic; errors name the file; accepted values are finite.

#![no_main]

#[path = "check.rs"]
mod check;

use libfuzzer_sys::fuzz_target;
use pamkit::calib::calibration::parse_calibration;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let name = "fuzz/calibration.toml";
    match parse_calibration(text, name) {
        Err(e) => check::names(&e, name),
        Ok(c) => check::finite(&c),
    }
});
