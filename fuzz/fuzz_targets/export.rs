//! Fuzz target: the fitted-muscle export into a base actuation file (actuation_with_muscle). No panic; errors name the file; accepted values are finite.

#![no_main]

#[path = "check.rs"]
mod check;

use libfuzzer_sys::fuzz_target;
use pamkit::calib::export::{MuscleExport, actuation_with_muscle};
use pamkit::calib::polynomial::{Polynomial1, Polynomial2};
use pamkit::description::actuation::parse_actuation;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let force = Polynomial2 {
        terms: vec![(0, 0, 1.0), (1, 0, -2.0e3), (0, 1, 1.0e-3)],
    };
    let volume = Polynomial1 {
        coefficients: vec![1e-5, 2e-4, -1e-3],
    };
    let m = MuscleExport {
        force: Some(&force),
        volume: Some((&volume, 0.05)),
        comment: "fuzz".into(),
    };
    let name = "fuzz/base.toml";
    match actuation_with_muscle(text, name, &m) {
        Err(e) => check::names(&e, name),
        Ok(out) => assert!(parse_actuation(&out, "exported").is_ok(), "the export loads"),
    }
});
