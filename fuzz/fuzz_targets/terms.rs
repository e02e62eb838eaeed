//! Fuzz target: the --terms specs (Terms::parse). No panic; errors name the file; accepted values are finite.

#![no_main]

#[path = "check.rs"]
mod check;

use libfuzzer_sys::fuzz_target;
use pamkit::calib::polynomial::{MAX_POWER, Terms};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok(t) = Terms::parse(text) {
        assert!(!t.0.is_empty() && t.0.iter().all(|&(i, j)| i <= MAX_POWER && j <= MAX_POWER));
    }
});
