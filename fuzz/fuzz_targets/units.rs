//! Fuzz target: the quantity strings (units::parse, every dimension). No panic; errors name the file; accepted values are finite.

#![no_main]

#[path = "check.rs"]
mod check;

use libfuzzer_sys::fuzz_target;
use pamkit::units::{self, Dimension};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    for dim in check::DIMENSIONS {
        match units::parse(text, dim) {
            Err(e) => assert!(
                e.to_string().contains(&format!("{text:?}")),
                "the error quotes the input: {e}"
            ),
            Ok(x) => assert!(
                x.is_finite() && (dim != Dimension::Pressure || x >= 0.0),
                "{text:?} gave {x}"
            ),
        }
    }
});
