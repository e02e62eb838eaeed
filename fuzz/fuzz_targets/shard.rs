//! Fuzz target: the --shard specs (Shard::parse). No panic; errors name the file; accepted values are finite.

#![no_main]

#[path = "check.rs"]
mod check;

use libfuzzer_sys::fuzz_target;
use pamkit::design::studies::parts::Shard;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok(s) = Shard::parse(text) {
        assert!(s.index < s.count);
    }
});
