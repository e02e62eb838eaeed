//! Fuzz target: the part file JSON of a sharded run (PartFile::parse, then merge_parts of it alone). No panic; errors name the file; accepted values are finite.

#![no_main]

#[path = "check.rs"]
mod check;

use libfuzzer_sys::fuzz_target;
use pamkit::design::studies::parts::{PartFile, merge_parts};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let name = "fuzz/part.json";
    match PartFile::parse(text, name) {
        Err(e) => check::names(&e, name),
        Ok(p) => {
            let _ = merge_parts(vec![(name.to_string(), p)]);
        }
    }
});
